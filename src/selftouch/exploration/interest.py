"""Interest models: what to try next.

Every model follows the ask/tell protocol (pyribs style): :meth:`InterestModel.ask` proposes one
point (a joint command for :class:`RandomMotorBabbling`, a goal in the observation space for the
others), :meth:`InterestModel.tell` receives that proposal back with its outcome (the observation,
or ``None`` for a miss). The base class enforces the call order. :meth:`InterestModel.update`
applies a model's learning rule directly, without the call-order check (for hand-made sequences in
tests).

A miss adds nothing to any interest model (PROTOCOL sec. 4: "otherwise the step counts toward the
iteration budget but adds nothing to the model"); ``tell(proposal, None)`` only closes the ask/tell
pair.

Models:

- :class:`RandomMotorBabbling`: commands uniform within ``radius`` of home (the scripts: +-0.5 rad),
  clipped to the joint limits, or uniform over the whole action space.
- :class:`RandomGoalBabbling`: goals uniform over the goal-space bounds.
- :class:`~selftouch.exploration.discretized_progress.DiscretizedProgress`: Explauto 1.4
  ``discretized_progress`` exactly (see the class; its config beside it).
- :class:`~selftouch.exploration.sagg_riac.SaggRiac`: the SAGG-RIAC interest tree of Explauto's
  ``tree`` model (softmax over leaves), without Explauto's bug where the fallback permanently
  changed the sampling mode (its config beside it).

This module holds the base class and the two random models with their configs;
:mod:`~selftouch.exploration.interest_models` holds :data:`InterestConfig` (any of the four) and
the factory :func:`make_interest_model`, above every model.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np

from selftouch.interface import ActionSpace
from selftouch.validation import (
    Interval,
    Options,
    param,
    validate_fields,
)

__all__ = [
    "InterestModel",
    "RandomMotorConfig",
    "RandomGoalConfig",
    "RandomMotorBabbling",
    "RandomGoalBabbling",
]


# ---------------------------------------------------------------------------------------- configs
@dataclass(frozen=True, kw_only=True)
class RandomMotorConfig:
    """Random motor babbling (RMB)."""

    kind: Literal["random_motor"] = param(
        "random_motor", constraint=Options(("random_motor",)), doc="model tag"
    )
    """Tag naming the interest model (used to read configs back from plain data)."""

    mode: Literal["home", "uniform"] = param(
        "home", constraint=Options(("home", "uniform")), doc="sampling region"
    )
    """``"home"``: each joint uniform in ``home +- radius``, then clipped to the joint limits (the
    original scripts). ``"uniform"``: uniform over the whole action space (the paper's wording)."""

    radius: float = param(
        0.5, constraint=Interval(float, 0.0, None, closed="neither"), doc="half-width, rad"
    )
    """Half-width in rad of the box around home used by mode ``"home"`` (scripts: 0.5)."""

    def __post_init__(self) -> None:
        validate_fields(self)


@dataclass(frozen=True, kw_only=True)
class RandomGoalConfig:
    """Random goal babbling (RGB): goals uniform over the goal-space bounds."""

    kind: Literal["random_goal"] = param(
        "random_goal", constraint=Options(("random_goal",)), doc="model tag"
    )
    """Tag naming the interest model (used to read configs back from plain data)."""

    def __post_init__(self) -> None:
        validate_fields(self)


# ---------------------------------------------------------------------------------------- base
class InterestModel(abc.ABC):
    """Base class: the ask/tell protocol with call-order and shape checks.

    Args:
        low: ``(dim,)`` lower bound of the proposal space (rad or m).
        high: ``(dim,)`` upper bound of the proposal space.
        rng: the model's random generator.
    """

    space: ClassVar[Literal["motor", "goal"]] = "goal"
    """``"motor"``: proposals are joint commands; ``"goal"``: goals in the observation space."""

    def __init__(self, low: np.ndarray, high: np.ndarray, *, rng: np.random.Generator) -> None:
        if not isinstance(rng, np.random.Generator):
            raise TypeError(
                f"{type(self).__name__} needs rng=np.random.Generator (e.g. "
                f"np.random.default_rng(seed)); got {type(rng).__name__}."
            )
        self.low = np.array(low, dtype=np.float64).reshape(-1)
        self.high = np.array(high, dtype=np.float64).reshape(-1)
        if self.low.shape != self.high.shape or np.any(self.low >= self.high):
            raise ValueError(
                f"{type(self).__name__}: low and high must have one shape with low < high; got "
                f"{self.low} and {self.high}."
            )
        self.low.setflags(write=False)
        self.high.setflags(write=False)
        self.dim = len(self.low)
        self.rng = rng
        self._pending: np.ndarray | None = None

    @abc.abstractmethod
    def _propose(self) -> np.ndarray:
        """One new proposal ``(dim,)``."""

    def update(self, proposal: np.ndarray, outcome: np.ndarray) -> None:  # noqa: B027
        """Apply the learning rule for ``proposal`` that produced observation ``outcome``."""

    def ask(self) -> np.ndarray:
        """Propose the next point ``(dim,)`` (a command in rad or a goal in m).

        Raises:
            RuntimeError: the previous proposal was not told yet.
        """
        if self._pending is not None:
            raise RuntimeError(
                "ask() called twice without tell(): tell() the outcome of the last proposal first."
            )
        proposal = self._propose()
        self._pending = proposal
        return proposal.copy()

    def tell(self, proposal: np.ndarray, outcome: np.ndarray | None) -> None:
        """Report the outcome of the last proposal.

        Args:
            proposal: ``(dim,)`` the proposal returned by :meth:`ask`.
            outcome: ``(obs_dim,)`` the observation in m, or ``None`` for a miss (ignored).

        Raises:
            RuntimeError: no proposal is pending.
            ValueError: ``proposal`` or ``outcome`` has the wrong length.
        """
        if self._pending is None:
            raise RuntimeError("tell() called before ask()")
        proposal = np.asarray(proposal, dtype=np.float64)
        if proposal.shape != (self.dim,):
            raise ValueError(
                f"tell() got a proposal of shape {proposal.shape} but ask() proposes points of "
                f"shape ({self.dim},)."
            )
        if outcome is not None:
            outcome = np.asarray(outcome, dtype=np.float64)
            expected = self.obs_dim
            if outcome.ndim != 1 or (expected is not None and len(outcome) != expected):
                raise ValueError(
                    f"tell() got an outcome of shape {outcome.shape} but the observation space "
                    f"has {expected} dimensions."
                )
        self._pending = None
        if outcome is not None:
            self.update(proposal, outcome)

    @property
    def obs_dim(self) -> int | None:
        """Dimension of the outcomes told (``None`` when not checked)."""
        return self.dim if self.space == "goal" else None

    def interest_map(self) -> np.ndarray | None:
        """Interest per cell for grid models, else ``None``."""
        return None


# ---------------------------------------------------------------------------------------- random
class RandomMotorBabbling(InterestModel):
    """Random motor babbling: proposes joint commands directly.

    Args:
        action_space: the body's joints (bounds and home, rad).
        config: sampling region.
        rng: random generator.
    """

    space = "motor"

    def __init__(
        self,
        action_space: ActionSpace,
        *,
        config: RandomMotorConfig | None = None,
        rng: np.random.Generator,
    ) -> None:
        super().__init__(action_space.low, action_space.high, rng=rng)
        self.config = config if config is not None else RandomMotorConfig()
        self.home = np.array(action_space.home, dtype=np.float64)
        if self.config.mode == "home":
            r = float(self.config.radius)
            self._sample_low = self.home - r
            self._sample_width = np.full(self.dim, 2.0 * r)
        else:
            self._sample_low = self.low.copy()
            self._sample_width = self.high - self.low

    def _propose(self) -> np.ndarray:
        q = self._sample_low + self.rng.random(self.dim) * self._sample_width
        return np.minimum(np.maximum(q, self.low), self.high)


class RandomGoalBabbling(InterestModel):
    """Random goal babbling: goals uniform over ``[low, high]``.

    Args:
        low: ``(obs_dim,)`` lower goal bound in m.
        high: ``(obs_dim,)`` upper goal bound in m.
        config: (no parameters; kept for symmetry).
        rng: random generator.
    """

    def __init__(
        self,
        low: np.ndarray,
        high: np.ndarray,
        *,
        config: RandomGoalConfig | None = None,
        rng: np.random.Generator,
    ) -> None:
        super().__init__(low, high, rng=rng)
        self.config = config if config is not None else RandomGoalConfig()
        self._width = self.high - self.low

    def _propose(self) -> np.ndarray:
        goal = self.rng.random(self.dim)
        goal *= self._width
        goal += self.low  # low + u * width, in place
        return goal
