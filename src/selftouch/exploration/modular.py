"""Modular goal exploration: several goal spaces, one module chosen per iteration.

A *module* is one ``(hand, part)`` pair: the goal space of one skin part as reached by one hand
(:class:`GoalModule`). A :class:`ModularAgent` explores every module of a
:class:`ModularEnvironment` (e.g. :class:`selftouch.simulation.whole_body.WholeBodyTask`). One
iteration is:

1. **module choice** by the strategy's policy: ``"random"`` (uniform), ``"fixed"`` (one module at a
   time: iterations ``[floor(k N / M), floor((k + 1) N / M))`` of a budget of ``N`` go to module
   ``k`` of ``M``) or ``"amb"`` (Active Model Babbling, below);
2. the module's **bootstrap** move (motor babbling around the module's own home posture) while its
   part's memory holds fewer than ``bootstrap.touches`` touches, by any module's movements (rule
   ``"moves"``: for the module's first ``bootstrap.moves`` choices and until its part has a
   touch), else a **goal** from the module's
   own interest model and a command from the nearest-neighbour inverse over the module's memory,
   plus the exploration noise of the module strategy;
3. **one movement** of the module's hand; every touch it made is stored in the hand's memory of
   the part touched, whichever module chose the movement (one sensorimotor memory per hand: a
   :class:`~selftouch.exploration.database.Database` of ``(q_hand, x)`` per part), so modules learn
   from each other's movements; the module's interest model and progress tracker are told the
   goal and the touch of the module's own part (or ``None``: a miss).

**AMB** (Forestier, Mollard and Oudeyer 2017, "Intrinsically Motivated Goal Exploration Processes
with Automatic Curriculum Learning", arXiv:1708.02190; the rule of their code, Explauto's
``MiscRandomInterest`` and ``prop_choice``), implemented exactly as follows. The competence of a
goal ``g`` reached at ``x`` is ``c(g, x) = -min(|g - x|, d_max) / d_max``, ``d_max`` the diagonal
of the module's goal box (deviation: Explauto's ``competence_dist`` does not divide by ``d_max``;
with goal spaces of different sizes, 12 cm for the torso and 20 cm for a wrist sleeve, raw
distances would make the larger spaces look more interesting). For a goal ``g_t`` of module ``m`` (a goal-babbling iteration that touched
``m``'s part), let ``g'`` be the nearest earlier goal of ``m`` with a touch and ``x'`` the outcome
it reached; the progress is ``p_t = c(g_t, x_t) - c(g_t, x')`` (0 for ``m``'s first goal): the
competence on ``g_t`` now minus what the outcome of the nearest earlier goal gave for it. The
module's running progress is ``P <- P + (p_t - P) / window`` and its interest is ``|P|``: the
absolute value of a running mean of the signed progress (Forestier et al.'s code; their 2016 IROS
variant took the absolute value before the mean), so that exploration-noise fluctuations cancel
and only a trend remains. The module is drawn uniformly with probability ``eps``, otherwise with
probability proportional to its interest (uniformly while every interest is 0). Misses add nothing
(as in the single-goal-space strategies) unless ``misses="worst"``, where a miss has competence
``-1`` and outcome "nowhere". Deviation: Forestier et al. measured progress only on a fraction
of noise-free movements; here every goal-babbling movement of the module counts.

Only the modules' own goals reach their interest and progress models (per-module isolation); the
touches of every movement reach every part's memory (sharing). Every random draw comes from the
generator given to the agent, split once (``rng.spawn``) into a stream for the module choice and
three per module (bootstrap, interest model, inverse noise). Depends on :mod:`selftouch.interface`
and the exploration library only (never on MuJoCo).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from selftouch.interface import (
    ActionSpace,
    GoalModule,
    ModularEnvironment,
    ObservationSpace,
    Touch,
)

from .agent import run_steps
from .bootstrap import Bootstrap
from .database import Database
from .interest import InterestModel
from .interest_models import make_interest_model
from .modular_configs import (
    ModularStrategyConfig,
    get_modular_strategy,
    modular_strategy_names,
)
from .module_choice import CompetenceProgress, ModuleChoice, fixed_schedule
from .sensorimotor import NearestNeighborInverse

__all__ = [
    "GoalModule",
    "ModularEnvironment",
    "CompetenceProgress",
    "fixed_schedule",
    "ModuleChoice",
    "ModularStepRecord",
    "ModularAgent",
    "ModuleLearner",
    "ModuleEnvironment",
    "ModularStrategyConfig",
    "get_modular_strategy",
    "modular_strategy_names",
]


@dataclass(frozen=True, eq=False)
class ModularStepRecord:
    """What one iteration of a :class:`ModularAgent` did.

    Attributes:
        iteration: 1-based iteration number.
        module: index of the chosen module (into ``agent.modules``).
        phase: ``"bootstrap"`` or ``"explore"``.
        goal: ``(obs_dim,)`` the goal in m, ``None`` for a bootstrap move.
        q: ``(motor_dim,)`` the command executed (rad, clipped).
        touches: the touch of the movement on every part of the hand's modules it touched.
        progress: AMB progress of the goal (``None``: bootstrap, or a miss that adds nothing).
        clipped: names of the joints of ``q`` that were clipped to their limits.
    """

    iteration: int
    module: int
    phase: Literal["bootstrap", "explore"]
    goal: np.ndarray | None
    q: np.ndarray
    touches: dict[str, Touch] = field(default_factory=dict)
    progress: float | None = None
    clipped: tuple[str, ...] = ()


class _ModuleState:
    """Everything one module owns: its spaces, bootstrap, interest model, progress, inverse."""

    def __init__(
        self,
        module: GoalModule,
        action_space: ActionSpace,
        observation_space: ObservationSpace,
        memory: Database,
        config: ModularStrategyConfig,
        rngs: list[np.random.Generator],
    ) -> None:
        rng_bootstrap, rng_interest, rng_noise = rngs
        strategy = config.module_strategy
        assert strategy.bootstrap is not None  # checked by StrategyConfig for goal babbling
        self.module = module
        self.action_space = action_space
        self.observation_space = observation_space
        self.memory = memory
        self.bootstrap_config = strategy.bootstrap
        self.bootstrap = Bootstrap(action_space, config=strategy.bootstrap, rng=rng_bootstrap)
        self.interest: InterestModel = make_interest_model(
            strategy.interest, action_space, observation_space, rng=rng_interest
        )
        self.inverse = NearestNeighborInverse(memory, action_space, config=strategy.inverse)
        self.rng_noise = rng_noise
        self.progress = CompetenceProgress(
            observation_space.low,
            observation_space.high,
            window=config.window,
            misses=config.misses,
        )

    @property
    def bootstrapping(self) -> bool:
        """Whether the module's next move is a bootstrap move (shared memory counts)."""
        stored = len(self.memory)
        if self.bootstrap_config.until == "touches":
            return stored < self.bootstrap_config.touches
        return self.bootstrap.moves < self.bootstrap_config.moves or stored == 0


def _same_space(a: ActionSpace, b: ActionSpace) -> bool:
    return a.names == b.names and np.array_equal(a.low, b.low) and np.array_equal(a.high, b.high)


def _split(rng: np.random.Generator, n: int) -> list[np.random.Generator]:
    try:
        return list(rng.spawn(n))
    except (TypeError, ValueError):  # a generator without a SeedSequence
        return [np.random.default_rng(int(s)) for s in rng.integers(0, 2**63 - 1, size=n)]


class ModularAgent:
    """Explores every module of a modular body, choosing one module per iteration.

    Args:
        env: the body (:class:`ModularEnvironment`).
        strategy: module selection and the strategy inside every module.
        rng: the generator of every random draw of this agent.
        n_iterations: the budget (required by ``selection="fixed"``, which splits it evenly).

    Attributes:
        modules: the modules, in the environment's order.
        memory: ``{hand: {part: Database}}``, the hand's touching movements per part.
        iteration: iterations done.
        movements: movements executed (one per iteration).
        touches: ``{module name: movements that touched the module's part by its hand}``.
    """

    def __init__(
        self,
        env: ModularEnvironment,
        strategy: ModularStrategyConfig,
        *,
        rng: np.random.Generator,
        n_iterations: int | None = None,
    ) -> None:
        if not isinstance(strategy, ModularStrategyConfig):
            raise TypeError(
                "ModularAgent needs a ModularStrategyConfig (e.g. get_modular_strategy('amb-dgb'))"
                f"; got {type(strategy).__name__}."
            )
        if not isinstance(rng, np.random.Generator):
            raise TypeError(
                "ModularAgent needs rng=np.random.Generator (e.g. np.random.default_rng(seed)); "
                f"got {type(rng).__name__}."
            )
        if not isinstance(env, ModularEnvironment):
            raise TypeError(
                "ModularAgent needs a selftouch.exploration.modular.ModularEnvironment (modules, "
                f"action_space, observation_space, execute, execute_batch); got "
                f"{type(env).__name__}."
            )
        modules = tuple(env.modules)
        if not modules or len({m.name for m in modules}) != len(modules):
            raise ValueError(f"The environment must list distinct modules; got {modules!r}.")
        self.env = env
        self.strategy = strategy
        self.modules = modules
        rngs = _split(rng, 1 + len(modules))
        self.choice = ModuleChoice(len(modules), strategy, n_iterations=n_iterations, rng=rngs[0])
        self.memory: dict[str, dict[str, Database]] = {}
        self._hand_space: dict[str, ActionSpace] = {}
        self._states: list[_ModuleState] = []
        for module, module_rng in zip(modules, rngs[1:], strict=True):
            action = env.action_space(module)
            space = env.observation_space(module)
            hand_space = self._hand_space.setdefault(module.hand, action)
            if not _same_space(hand_space, action):
                raise ValueError(
                    f"Every module of hand {module.hand!r} must command the same joints and "
                    f"limits (one memory per hand); {module.name!r} differs."
                )
            parts = self.memory.setdefault(module.hand, {})
            if module.part not in parts:
                parts[module.part] = Database(action.motor_dim, space.obs_dim)
            self._states.append(
                _ModuleState(
                    module, action, space, parts[module.part], strategy, _split(module_rng, 3)
                )
            )
        self.iteration = 0
        self.movements = 0
        self.touches = {m.name: 0 for m in modules}

    # ------------------------------------------------------------------ inspection
    def interests(self) -> np.ndarray:
        """``(n_modules,)`` AMB interest of each module (``|running progress|``)."""
        return np.array([s.progress.interest for s in self._states])

    def selection_probabilities(self) -> np.ndarray:
        """``(n_modules,)`` probability of each module being chosen at the next iteration."""
        return self.choice.probabilities(self.interests(), self.iteration)

    def interest_model(self, module: int) -> InterestModel:
        """The interest model of module ``module`` (index into :attr:`modules`)."""
        return self._states[module].interest

    def progress_tracker(self, module: int) -> CompetenceProgress:
        """The AMB progress tracker of module ``module``."""
        return self._states[module].progress

    def database(self, module: int) -> Database:
        """The memory of module ``module``'s part, shared by every module of its hand."""
        return self._states[module].memory

    def bootstrapping(self, module: int) -> bool:
        """Whether module ``module``'s next move would be a bootstrap move."""
        return self._states[module].bootstrapping

    def learner(self, module: int) -> ModuleLearner:
        """The exploit inverse model of module ``module`` (for the evaluation)."""
        state = self._states[module]
        return ModuleLearner(state.inverse, state.observation_space.obs_dim)

    # ------------------------------------------------------------------ loop
    def step(self) -> ModularStepRecord:
        """Run one iteration and return its record."""
        index = self.choice.choose(self.interests(), self.iteration)
        state = self._states[index]
        module = state.module
        self.iteration += 1
        goal: np.ndarray | None = None
        phase: Literal["bootstrap", "explore"]
        if state.bootstrapping:
            phase = "bootstrap"
            proposal = state.bootstrap.propose()
        else:
            phase = "explore"
            goal = state.interest.ask()
            proposal = state.inverse.explore(goal, rng=state.rng_noise)
        action = state.action_space
        q = np.minimum(np.maximum(proposal, action.low), action.high)
        clipped = tuple(action.names[i] for i in np.flatnonzero(q != proposal))
        touches = self.env.execute(module.hand, q)
        self.movements += 1
        kept: dict[str, Touch] = {}
        memories = self.memory[module.hand]
        for part, touch in touches.items():
            if part in memories:
                memories[part].add(q, touch.x, touch.taxel)
                kept[part] = touch
        for other in self._states:
            if other.module.hand == module.hand and other.module.part in kept:
                self.touches[other.module.name] += 1
        own = kept.get(module.part)
        progress = None
        if goal is None:
            state.bootstrap.record(own)
        else:
            outcome = None if own is None else own.x
            state.interest.tell(goal, outcome)
            progress = state.progress.update(goal, outcome)
        return ModularStepRecord(
            iteration=self.iteration,
            module=index,
            phase=phase,
            goal=goal,
            q=q,
            touches=kept,
            progress=progress,
            clipped=clipped,
        )

    def run(
        self, n_iterations: int, callback: Callable[[ModularStepRecord], object] | None = None
    ) -> list[ModularStepRecord]:
        """Run ``n_iterations`` more iterations; call ``callback(record)`` after each one."""
        return run_steps(self.step, n_iterations, callback)


class ModuleLearner:
    """One module's exploit inverse model, as :func:`selftouch.experiments.evaluation.evaluate`
    needs it (``inverse_batch`` and ``database``).

    Args:
        inverse: the module's nearest-neighbour inverse model (over the shared memory).
        obs_dim: dimension of the module's goal space.
    """

    def __init__(self, inverse: NearestNeighborInverse, obs_dim: int) -> None:
        self._inverse = inverse
        self._obs_dim = int(obs_dim)

    @property
    def database(self) -> Database:
        """The memory of the module's part (shared by the hand's modules)."""
        return self._inverse.database

    def inverse(self, goal: np.ndarray) -> np.ndarray:
        """Exploit command ``(motor_dim,)`` for ``goal (obs_dim,)``."""
        return self._inverse.exploit(np.asarray(goal, dtype=np.float64).reshape(self._obs_dim))

    def inverse_batch(self, goals: np.ndarray) -> np.ndarray:
        """Exploit commands ``(n, motor_dim)`` for ``goals (n, obs_dim)``."""
        goals = np.asarray(goals, dtype=np.float64).reshape(-1, self._obs_dim)
        return self._inverse.exploit_batch(goals)


class ModuleEnvironment:
    """One module of a modular body as a single-goal-space ``Environment`` (for the evaluation).

    ``execute(q)`` is the touch of the module's hand on the module's part, or ``None``.

    Args:
        env: the modular body.
        module: the module.
    """

    def __init__(self, env: ModularEnvironment, module: GoalModule) -> None:
        self.env = env
        self.module = module
        self.action_space = env.action_space(module)
        self.observation_space = env.observation_space(module)
        self.version = str(getattr(env, "version", ""))

    def execute(self, q: np.ndarray) -> Touch | None:
        """One movement; the touch of the module's part, or ``None`` (a miss)."""
        return self.env.execute(self.module.hand, q).get(self.module.part)

    def execute_batch(self, qs: np.ndarray) -> list[Touch | None]:
        """``(n, motor_dim)`` independent movements; one result per row."""
        results = self.env.execute_batch(self.module.hand, qs)
        return [r.get(self.module.part) for r in results]
