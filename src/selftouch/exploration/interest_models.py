"""Every interest model by its config: :data:`InterestConfig` and :func:`make_interest_model`.

Above the models (:mod:`~selftouch.exploration.interest`'s base class and random models,
:mod:`~selftouch.exploration.discretized_progress`, :mod:`~selftouch.exploration.sagg_riac`), so
that none of them imports another's module.
"""

from __future__ import annotations

import numpy as np

from selftouch.interface import ActionSpace, ObservationSpace

from .discretized_progress import DiscretizedProgress, DiscretizedProgressConfig
from .interest import (
    InterestModel,
    RandomGoalBabbling,
    RandomGoalConfig,
    RandomMotorBabbling,
    RandomMotorConfig,
)
from .sagg_riac import SaggRiac, SaggRiacConfig

__all__ = ["InterestConfig", "make_interest_model"]

InterestConfig = RandomMotorConfig | RandomGoalConfig | DiscretizedProgressConfig | SaggRiacConfig
"""Any interest-model config."""


def make_interest_model(
    config: InterestConfig,
    action_space: ActionSpace,
    observation_space: ObservationSpace,
    *,
    rng: np.random.Generator,
) -> InterestModel:
    """Build the interest model a config describes, for a body task's spaces."""
    if isinstance(config, RandomMotorConfig):
        return RandomMotorBabbling(action_space, config=config, rng=rng)
    low, high = observation_space.low, observation_space.high
    if isinstance(config, RandomGoalConfig):
        return RandomGoalBabbling(low, high, config=config, rng=rng)
    if isinstance(config, DiscretizedProgressConfig):
        return DiscretizedProgress(low, high, config=config, rng=rng)
    if isinstance(config, SaggRiacConfig):
        return SaggRiac(low, high, config=config, rng=rng)
    raise TypeError(f"Unknown interest-model config {type(config).__name__}.")
