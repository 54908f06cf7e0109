"""Direct optimization (DO): CMA-ES on top of goal babbling, with an exact trial budget.

Per goal (PROTOCOL sec. 4): start at the nearest-neighbour inverse prediction ``q0``, fit a local
LWLR forward model (``lwlr_k`` neighbours, Gaussian weights ``lwlr_sigma``), run CMA-ES (pycma
ask/tell, ``sigma0`` = 0.2 rad) for exactly ``trials`` evaluations. pycma's ``maxfevals`` finishes
the running generation and so overshoots; here every generation is asked in full and only as many
of its candidates are evaluated as the budget allows. A generation cut short by the budget is
evaluated but not told (pycma's update needs a full population); its candidates still compete for
the best. The ``"scripts"`` budget reproduces what the original scripts' ``cma.fmin(maxfevals=k)``
did instead (``x0`` evaluated first, whole generations until ``k`` evaluations are passed, then the
best command executed once more): 18 movements per iteration at 5 joints, 20 at 7.

Modes:

- ``"real"`` (the original scripts): every candidate is executed on the body (one movement each,
  a generation at a time through ``execute_batch``) and every touch goes to the database. The
  fitness of a touch is ``|g - x|``. A miss has no observation; its fitness is
  ``D + |g - f(q)|`` with ``D`` the goal-space diagonal (larger than any touch's distance, so every
  touch ranks above every miss) and ``f`` the LWLR forward prediction (so CMA-ES still has a
  direction among misses). The iteration's result is the touch closest to the goal (or, with no
  touch at all, the best miss). What the main model keeps is ``memory``: only that result
  (``"best"``, the paper) or every touching evaluation (``"all"``, the scripts); the agent's
  ``execute`` callback does the storing.
- ``"surrogate"``: candidates are scored on the LWLR model only, ``|g - f(q)|``; the best one is
  executed (one movement per iteration). LWLR cannot predict misses, so a candidate predicted on
  the goal may still miss.

pycma draws its samples through the option ``randn`` from the generator passed in (never the
global ``numpy.random``); its ``seed`` option is set to NaN so that pycma does not reseed the global
generator. Candidates come from pycma's ``BoundTransform`` (inside the joint limits) and are clipped
again before execution. The budget is the only stopping rule (pycma's ``stop()`` is not consulted).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import cma
import numpy as np

from selftouch.interface import ActionSpace, ObservationSpace, Touch
from selftouch.validation import Interval, Options, param, validate_fields

from .database import Database
from .sensorimotor import LWLRForward

__all__ = ["DirectOptimizationConfig", "DirectOptimization", "DirectOptimizationResult"]


@dataclass(frozen=True, kw_only=True)
class DirectOptimizationConfig:
    """CMA-ES direct optimization per goal."""

    trials: int = param(10, constraint=Interval(int, 1, None), doc="evaluations per goal")
    """Exact number of CMA-ES evaluations per goal (PROTOCOL: k = 10)."""

    sigma0: float = param(
        0.2, constraint=Interval(float, 0.0, None, closed="neither"), doc="initial step, rad"
    )
    """Initial CMA-ES step size in rad, in raw joint coordinates (PROTOCOL: 0.2)."""

    mode: Literal["real", "surrogate"] = param(
        "real", constraint=Options(("real", "surrogate")), doc="where trials are scored"
    )
    """``"real"``: every trial executed on the body (scripts). ``"surrogate"``: trials scored on
    LWLR, only the best executed."""

    lwlr_k: int = param(10, constraint=Interval(int, 1, None), doc="LWLR neighbours")
    """Neighbours of the local LWLR forward model (PROTOCOL: 10)."""

    lwlr_sigma: float = param(
        0.1, constraint=Interval(float, 0.0, None, closed="neither"), doc="LWLR kernel width, rad"
    )
    """Width in rad of the LWLR Gaussian weights (PROTOCOL: 0.1)."""

    popsize: int | None = param(
        None, constraint=Interval(int, 2, None, allow_none=True), doc="CMA-ES population"
    )
    """CMA-ES population size; ``None``: pycma's default ``4 + floor(3 ln motor_dim)``."""

    budget: Literal["exact", "scripts"] = param(
        "exact", constraint=Options(("exact", "scripts")), doc="how trials are counted"
    )
    """``"exact"``: exactly ``trials`` evaluations per goal (the paper's k). ``"scripts"``: what the
    original scripts' ``cma.fmin(maxfevals=trials)`` did: ``x0`` is evaluated, then whole
    generations until ``trials`` evaluations are reached or passed (17 evaluations at 5 joints, 19
    at 7 with the default population), and in real mode the best command is executed once more
    (18 / 20 movements per iteration)."""

    x0_noise: bool = param(False, constraint=Options((False, True)), doc="noisy start point")
    """Start CMA-ES at the inverse model's explore-mode command (nearest neighbour + exploration
    noise), as the original scripts did (their model was left in explore mode); ``False``: the
    noise-free nearest neighbour."""

    memory: Literal["best", "all"] = param(
        "all", constraint=Options(("best", "all")), doc="what the main model keeps"
    )
    """What the main model (the database) keeps of a real-mode iteration: ``"best"`` (the paper:
    "the motor command with the observation closest to the goal is used to improve the main model,
    replacing the prediction": only the result's touch) or ``"all"`` (the original scripts: every
    evaluation that touched). In surrogate mode only the best command is executed, so both keep
    the same."""

    def __post_init__(self) -> None:
        validate_fields(self)


@dataclass(frozen=True)
class DirectOptimizationResult:
    """Outcome of one direct optimization.

    Attributes:
        q: ``(motor_dim,)`` the best command in rad (real: best trial; surrogate: to be executed).
        touch: the touch of ``q`` (real mode), ``None`` for a miss or when not executed yet.
        fitness: the best fitness (m).
        candidates: ``(trials, motor_dim)`` every evaluated command, in order.
        fitnesses: ``(trials,)`` their fitness values (m).
        movements: movements executed during the optimization (real: the evaluations, plus the
            re-execution under the ``"scripts"`` budget; surrogate: 0).
        touches: how many of those movements touched.
    """

    q: np.ndarray
    touch: Touch | None
    fitness: float
    candidates: np.ndarray
    fitnesses: np.ndarray
    movements: int
    touches: int


class DirectOptimization:
    """CMA-ES around the nearest-neighbour inverse, with an exact evaluation budget.

    Args:
        action_space: joints and their limits (rad).
        observation_space: goal space (its diagonal sets the miss penalty).
        database: the sensorimotor database (LWLR neighbours; real-mode touches are added to it by
            the ``execute`` callback, not here).
        config: budget, step size, mode, LWLR parameters.
        rng: generator for every CMA-ES sample.
    """

    def __init__(
        self,
        action_space: ActionSpace,
        observation_space: ObservationSpace,
        database: Database,
        *,
        config: DirectOptimizationConfig | None = None,
        rng: np.random.Generator,
    ) -> None:
        self.config = config if config is not None else DirectOptimizationConfig()
        self.action_space = action_space
        self.database = database
        self.forward = LWLRForward(database, k=self.config.lwlr_k, sigma=self.config.lwlr_sigma)
        self.rng = rng
        self.miss_penalty = float(np.linalg.norm(observation_space.high - observation_space.low))
        self._low = np.asarray(action_space.low)
        self._high = np.asarray(action_space.high)

    def _options(self) -> dict[str, object]:
        rng = self.rng
        opts: dict[str, object] = {
            "randn": lambda *size: rng.standard_normal(size),
            "seed": math.nan,
            "verbose": -9,
            "verb_log": 0,
            "verb_disp": 0,
            "bounds": [self._low.tolist(), self._high.tolist()],
        }
        if self.config.popsize is not None:
            opts["popsize"] = self.config.popsize
        return opts

    def _real_fitness(
        self, goal: np.ndarray, batch: np.ndarray, outcome: list[Touch | None]
    ) -> list[float]:
        """Fitness of executed commands: the distance of the touch to the goal, or for a miss the
        penalty plus the forward model's predicted distance."""
        values = []
        for q, touch in zip(batch, outcome, strict=True):
            if touch is not None:
                values.append(math.dist(goal, touch.x))
            else:
                values.append(self.miss_penalty + math.dist(goal, self.forward.predict(q)))
        return values

    def optimize(
        self,
        goal: np.ndarray,
        q0: np.ndarray,
        *,
        execute: Callable[[np.ndarray], list[Touch | None]] | None = None,
    ) -> DirectOptimizationResult:
        """Optimize the command for ``goal (obs_dim,)`` starting at ``q0 (motor_dim,)``.

        Args:
            goal: the goal in m.
            q0: the start command in rad (the nearest-neighbour inverse prediction).
            execute: real mode only: runs ``(n, motor_dim)`` commands on the body and returns one
                result per row (the agent's callback also stores touches and counts movements).

        Raises:
            ValueError: real mode without ``execute``.
        """
        real = self.config.mode == "real"
        if real and execute is None:
            raise ValueError("DirectOptimization in mode 'real' needs an execute callback.")
        goal = np.asarray(goal, dtype=np.float64)
        x0 = np.minimum(np.maximum(np.asarray(q0, dtype=np.float64), self._low), self._high)
        es = cma.CMAEvolutionStrategy(x0.tolist(), self.config.sigma0, self._options())
        scripts = self.config.budget == "scripts"
        remaining = self.config.trials
        candidates: list[np.ndarray] = []
        fitnesses: list[float] = []
        results: list[Touch | None] = []
        touches = 0
        movements = 0

        def score(batch: np.ndarray) -> list[float]:
            nonlocal touches, movements
            if real:
                assert execute is not None
                outcome = execute(batch)
                movements += len(batch)
                values = self._real_fitness(goal, batch, outcome)
                touches += sum(touch is not None for touch in outcome)
                results.extend(outcome)
            else:
                predicted = self.forward.predict_batch(batch)
                values = np.sqrt(((predicted - goal) ** 2).sum(axis=1)).tolist()
                results.extend([None] * len(batch))
            candidates.extend(batch)
            fitnesses.extend(values)
            return values

        if scripts:  # cma.fmin evaluates x0 first, outside the maxfevals count
            score(x0[None, :])
        while remaining > 0:
            population = es.ask()
            n = len(population) if scripts else min(len(population), remaining)
            batch = np.minimum(np.maximum(np.array(population[:n]), self._low), self._high)
            values = score(batch)
            if n == len(population):
                es.tell(population, values)
            remaining -= n
        f = np.array(fitnesses)
        best = int(np.argmin(f))
        touch = results[best]
        if real and scripts:  # the scripts executed the best command once more
            assert execute is not None
            touch = execute(candidates[best][None, :].copy())[0]
            movements += 1
            touches += touch is not None
        return DirectOptimizationResult(
            q=candidates[best].copy(),
            touch=touch,
            fitness=float(f[best]),
            candidates=np.array(candidates),
            fitnesses=f,
            movements=movements,
            touches=touches,
        )
