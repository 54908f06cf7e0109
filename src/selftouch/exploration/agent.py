"""The learning loop: goal -> command -> execute -> update, one iteration at a time.

An :class:`Agent` is a pure function of ``(env, strategy, rng)``: the same body, config and seed
give identical :class:`StepRecord` sequences. The generator is split once, with ``rng.spawn(4)``,
into independent streams for the bootstrap, the interest model, the inverse model's noise and
CMA-ES, so that e.g. changing the noise does not shift the goals drawn.

One iteration is:

- ``bootstrap`` phase (goal babbling, until the bootstrap is over): one command uniform around
  home, executed; a touch is stored.
- ``explore`` phase, motor babbling: the interest model proposes the command.
- ``explore`` phase, goal babbling: the interest model proposes a goal; the nearest-neighbour
  inverse plus exploration noise gives the command (or direct optimization runs, see
  :mod:`~selftouch.exploration.optimization`); the interest model is told the goal and the outcome.

Every command is clipped to the joint limits before execution (the clipped joints are listed in
:attr:`StepRecord.clipped`); the database stores the command executed. Iterations and movements are
counted separately: a miss counts toward both and adds nothing to any model; direct optimization in
``real`` mode makes ``trials`` movements in one iteration.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, TypeVar

import numpy as np

from selftouch.interface import Environment, Touch

from .bootstrap import Bootstrap
from .database import Database
from .interest import InterestModel
from .interest_models import make_interest_model
from .optimization import DirectOptimization
from .sensorimotor import NearestNeighborInverse
from .strategies import StrategyConfig

__all__ = ["Agent", "StepRecord"]


@dataclass(frozen=True, eq=False, init=False)
class StepRecord:
    """What one iteration did.

    Attributes:
        iteration: 1-based iteration number.
        phase: ``"bootstrap"`` or ``"explore"``.
        goal: ``(obs_dim,)`` the goal in m, ``None`` for motor babbling and bootstrap moves.
        q: ``(motor_dim,)`` the command (rad, clipped) whose result updated the model.
        touch: the touch that command produced, ``None`` for a miss.
        movements: movements executed in this iteration.
        touches: movements of this iteration that touched the target part.
        total_movements: movements executed since the start, this iteration included.
        clipped: names of the joints of ``q`` that were clipped to their limits.
    """

    iteration: int
    phase: Literal["bootstrap", "explore"]
    goal: np.ndarray | None
    q: np.ndarray
    touch: Touch | None
    movements: int
    touches: int
    total_movements: int
    clipped: tuple[str, ...] = ()

    def __init__(
        self,
        iteration: int,
        phase: Literal["bootstrap", "explore"],
        goal: np.ndarray | None,
        q: np.ndarray,
        touch: Touch | None,
        movements: int,
        touches: int,
        total_movements: int,
        clipped: tuple[str, ...] = (),
    ) -> None:
        # one dict update instead of a frozen dataclass's nine object.__setattr__ calls
        self.__dict__.update(
            iteration=iteration,
            phase=phase,
            goal=goal,
            q=q,
            touch=touch,
            movements=movements,
            touches=touches,
            total_movements=total_movements,
            clipped=clipped,
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, StepRecord):
            return NotImplemented
        if (self.goal is None) != (other.goal is None):
            return False
        if (
            self.goal is not None
            and other.goal is not None
            and not np.array_equal(self.goal, other.goal)
        ):
            return False
        if (self.touch is None) != (other.touch is None):
            return False
        if self.touch is not None and other.touch is not None:
            if self.touch.taxel != other.touch.taxel or not np.array_equal(
                self.touch.x, other.touch.x
            ):
                return False
        return (
            self.iteration == other.iteration
            and self.phase == other.phase
            and np.array_equal(self.q, other.q)
            and self.movements == other.movements
            and self.touches == other.touches
            and self.total_movements == other.total_movements
            and self.clipped == other.clipped
        )

    __hash__ = None  # type: ignore[assignment]


R = TypeVar("R")


def run_steps(
    step: Callable[[], R], n_iterations: int, callback: Callable[[R], object] | None
) -> list[R]:
    """Call ``step`` ``n_iterations`` times (and ``callback`` on each record); the records."""
    if isinstance(n_iterations, bool) or not isinstance(n_iterations, int | np.integer):
        raise TypeError(f"n_iterations must be an int; got {type(n_iterations).__name__}.")
    if n_iterations < 0:
        raise ValueError(f"n_iterations must be >= 0; got {n_iterations}.")
    records = []
    for _ in range(int(n_iterations)):
        record = step()
        records.append(record)
        if callback is not None:
            callback(record)
    return records


def _split_rng(rng: np.random.Generator, n: int) -> list[np.random.Generator]:
    try:
        return list(rng.spawn(n))
    except (TypeError, ValueError):  # a generator without a SeedSequence
        seeds = rng.integers(0, 2**63 - 1, size=n)
        return [np.random.default_rng(int(s)) for s in seeds]


class Agent:
    """Explores a body task with one strategy.

    Args:
        env: the body task (:class:`selftouch.interface.Environment`).
        strategy: the exploration strategy.
        rng: the generator of every random draw of this agent.

    Attributes:
        database: the sensorimotor database (every touching movement).
        interest_model: the strategy's interest model.
        inverse_model: the nearest-neighbour inverse model.
        iteration: iterations done (bootstrap moves included).
        movements: movements executed on the body.
        touches: movements that touched the target part.
    """

    def __init__(
        self, env: Environment, strategy: StrategyConfig, *, rng: np.random.Generator
    ) -> None:
        if not isinstance(strategy, StrategyConfig):
            raise TypeError(
                f"Agent needs a StrategyConfig (e.g. get_strategy('dgb-32x32')); got "
                f"{type(strategy).__name__}."
            )
        if not isinstance(rng, np.random.Generator):
            raise TypeError(
                "Agent needs rng=np.random.Generator (e.g. np.random.default_rng(seed)); got "
                f"{type(rng).__name__}."
            )
        if not isinstance(env, Environment):
            raise TypeError(
                f"Agent needs a selftouch.interface.Environment (action_space, observation_space, "
                f"version, execute, execute_batch); got {type(env).__name__}."
            )
        self.env = env
        self.strategy = strategy
        self.action_space = env.action_space
        self.observation_space = env.observation_space
        rng_bootstrap, rng_interest, rng_noise, rng_optimizer = _split_rng(rng, 4)
        self._rng_noise = rng_noise
        self.database = Database(self.action_space.motor_dim, self.observation_space.obs_dim)
        self.interest_model: InterestModel = make_interest_model(
            strategy.interest, self.action_space, self.observation_space, rng=rng_interest
        )
        self.inverse_model = NearestNeighborInverse(
            self.database, self.action_space, config=strategy.inverse
        )
        self.bootstrap = (
            Bootstrap(self.action_space, config=strategy.bootstrap, rng=rng_bootstrap)
            if strategy.bootstrap is not None
            else None
        )
        self.direct_optimization = (
            DirectOptimization(
                self.action_space,
                self.observation_space,
                self.database,
                config=strategy.direct_optimization,
                rng=rng_optimizer,
            )
            if strategy.direct_optimization is not None
            else None
        )
        self.iteration = 0
        self.movements = 0
        self.touches = 0
        self._low = np.asarray(self.action_space.low)
        self._high = np.asarray(self.action_space.high)
        self._names = self.action_space.names
        self._bounds = list(zip(self._low.tolist(), self._high.tolist(), strict=True))
        self._motor = self.interest_model.space == "motor"
        self._bootstrapped = False

    # ------------------------------------------------------------------ execution
    def _clip(self, q: np.ndarray) -> tuple[np.ndarray, tuple[str, ...]]:
        """``q`` (a fresh array) clipped to the joint limits, and the names of the clipped joints."""
        values = q.tolist()
        for v, (lo, hi) in zip(values, self._bounds, strict=True):
            if not lo < v < hi:  # NaN too; on a limit, NumPy's result takes the limit's zero sign
                break
        else:
            return q, ()
        names = tuple(  # as NumPy's (clipped != q)
            name
            for name, v, (lo, hi) in zip(self._names, values, self._bounds, strict=True)
            if not lo <= v <= hi
        )
        return np.minimum(np.maximum(q, self._low), self._high), names

    def _execute(self, q: np.ndarray) -> Touch | None:
        touch = self.env.execute(q)
        self.movements += 1
        if touch is not None:
            self.touches += 1
            self.database.add(q, touch.x, touch.taxel)
        return touch

    def _execute_batch(self, qs: np.ndarray, *, store: bool = True) -> list[Touch | None]:
        results = list(self.env.execute_batch(qs))
        if len(results) != len(qs):
            raise RuntimeError(
                f"execute_batch returned {len(results)} results for {len(qs)} commands."
            )
        self.movements += len(qs)
        for q, touch in zip(qs, results, strict=True):
            if touch is not None:
                self.touches += 1
                if store:
                    self.database.add(q, touch.x, touch.taxel)
        return results

    def _execute_batch_unstored(self, qs: np.ndarray) -> list[Touch | None]:
        return self._execute_batch(qs, store=False)

    # ------------------------------------------------------------------ loop
    @property
    def bootstrapping(self) -> bool:
        """Whether the next iteration is a bootstrap move."""
        if self._bootstrapped or self.bootstrap is None:
            return False
        busy = not self.bootstrap.done or (not self._motor and len(self.database) == 0)
        self._bootstrapped = not busy  # for good: the counts and the database only grow
        return busy

    def step(self) -> StepRecord:
        """Run one iteration and return its record."""
        self.iteration += 1
        movements0, touches0 = self.movements, self.touches
        goal: np.ndarray | None = None
        if self.bootstrapping:
            assert self.bootstrap is not None
            phase: Literal["bootstrap", "explore"] = "bootstrap"
            q, clipped = self._clip(self.bootstrap.propose())
            touch = self._execute(q)
            self.bootstrap.record(touch)
        else:
            phase = "explore"
            interest = self.interest_model
            if self._motor:
                proposal = interest.ask()
                q, clipped = self._clip(proposal)
                touch = self._execute(q)
                interest.tell(proposal, None if touch is None else touch.x)
            elif self.direct_optimization is None:
                goal = interest.ask()
                q, clipped = self._clip(self.inverse_model.explore(goal, rng=self._rng_noise))
                touch = self._execute(q)
                interest.tell(goal, None if touch is None else touch.x)
            else:
                goal = interest.ask()
                optimizer = self.direct_optimization
                if optimizer.config.x0_noise:
                    q0 = self.inverse_model.explore(goal, rng=self._rng_noise)
                else:
                    q0 = self.inverse_model.exploit(goal)
                if optimizer.config.mode == "real":
                    keep_all = optimizer.config.memory == "all"
                    execute = self._execute_batch if keep_all else self._execute_batch_unstored
                    result = optimizer.optimize(goal, q0, execute=execute)
                    q, clipped = self._clip(result.q)
                    touch = result.touch
                    if not keep_all and touch is not None:  # the paper: only the best is kept
                        self.database.add(q, touch.x, touch.taxel)
                else:
                    result = optimizer.optimize(goal, q0)
                    q, clipped = self._clip(result.q)
                    touch = self._execute(q)
                interest.tell(goal, None if touch is None else touch.x)
        return StepRecord(
            iteration=self.iteration,
            phase=phase,
            goal=goal,
            q=q,
            touch=touch,
            movements=self.movements - movements0,
            touches=self.touches - touches0,
            total_movements=self.movements,
            clipped=clipped,
        )

    def run(
        self, n_iterations: int, callback: Callable[[StepRecord], object] | None = None
    ) -> list[StepRecord]:
        """Run ``n_iterations`` more iterations; call ``callback(record)`` after each one."""
        return run_steps(self.step, n_iterations, callback)

    # ------------------------------------------------------------------ exploitation
    def _check_goals(self, goals: np.ndarray, batch: bool) -> np.ndarray:
        return self.observation_space.validate(goals, batch=batch, name="Goals")

    def inverse(self, goal: np.ndarray) -> np.ndarray:
        """Exploit-mode command ``(motor_dim,)`` in rad for ``goal (obs_dim,)`` (no noise).

        Raises:
            RuntimeError: the database is empty.
        """
        return self.inverse_model.exploit(self._check_goals(goal, batch=False))

    def inverse_batch(self, goals: np.ndarray) -> np.ndarray:
        """Exploit-mode commands ``(n, motor_dim)`` for ``goals (n, obs_dim)``."""
        return self.inverse_model.exploit_batch(self._check_goals(goals, batch=True))

    def interest_map(self) -> np.ndarray | None:
        """``(m, n)`` interest per cell for discretized progress (``[i, j]``: cell i along
        observation axis 0, j along axis 1), else ``None``."""
        return self.interest_model.interest_map()
