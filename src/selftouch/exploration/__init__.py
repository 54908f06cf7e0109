"""Exploration: interest models, sensorimotor models, direct optimization and the learning loop.

Data flow of one iteration (see :class:`Agent`)::

    interest model --goal--> inverse model (+ noise | CMA-ES) --q--> body --touch--> database
          ^                                                                             |
          +------------------------------- tell(goal, x) ------------------------------+

Depends on :mod:`selftouch.interface` only (never on MuJoCo).
"""

from .agent import Agent, StepRecord
from .bootstrap import Bootstrap, BootstrapConfig
from .database import Database
from .discretized_progress import DiscretizedProgress, DiscretizedProgressConfig
from .interest import (
    InterestModel,
    RandomGoalBabbling,
    RandomGoalConfig,
    RandomMotorBabbling,
    RandomMotorConfig,
)
from .interest_models import InterestConfig, make_interest_model
from .modular import ModularAgent as ModularAgent
from .optimization import DirectOptimization, DirectOptimizationConfig, DirectOptimizationResult
from .sagg_riac import SaggRiac, SaggRiacConfig
from .sensorimotor import LWLRForward, NearestNeighborInverse, NearestNeighborInverseConfig
from .strategies import (
    INTEREST_CONFIGS,
    PRESETS,
    StrategyConfig,
    get_strategy,
    strategy_from_dict,
    strategy_names,
    strategy_to_dict,
)

__all__ = [
    "Agent",
    "StepRecord",
    "Bootstrap",
    "BootstrapConfig",
    "Database",
    "InterestModel",
    "InterestConfig",
    "RandomMotorBabbling",
    "RandomMotorConfig",
    "RandomGoalBabbling",
    "RandomGoalConfig",
    "DiscretizedProgress",
    "DiscretizedProgressConfig",
    "SaggRiac",
    "SaggRiacConfig",
    "make_interest_model",
    "DirectOptimization",
    "DirectOptimizationConfig",
    "DirectOptimizationResult",
    "NearestNeighborInverse",
    "NearestNeighborInverseConfig",
    "LWLRForward",
    "StrategyConfig",
    "PRESETS",
    "INTEREST_CONFIGS",
    "get_strategy",
    "strategy_names",
    "strategy_to_dict",
    "strategy_from_dict",
]
