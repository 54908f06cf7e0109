"""The small explicit interface between a body and a learner.

A *body task* is a body (the Nao in MuJoCo, or a toy arm) together with one target skin part and its
2-D observation space. The learner sees only this interface:

- :class:`ActionSpace`: joint names, bounds (rad) and the home posture;
- :class:`ObservationSpace`: the 2-D goal space of the target part: goal bounds, the projected taxel
  positions, the test taxels used for evaluation and the metric between taxels;
- :meth:`Environment.execute`: run one movement to a joint target and return a :class:`Touch` on the
  target part, or ``None`` for a *miss* (a movement that touched no taxel of the target part);
  :attr:`Environment.version`: the version of the task's behaviour, saved with every result.

A body with several goal spaces (the whole body: each hand on each part) is a
:class:`ModularEnvironment` of :class:`GoalModule` s, as the modular learner
(``selftouch.exploration.modular``) sees it.

Nothing here imports MuJoCo: exploration code depends on this module only.
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

import numpy as np

__all__ = [
    "ActionSpace",
    "ObservationSpace",
    "Touch",
    "Environment",
    "GoalModule",
    "ModularEnvironment",
    "Metric",
    "real_array",
]

Metric = Literal["euclidean", "graph"]


def _kind_of(array: np.ndarray) -> str | None:
    """What a non-real array holds, in words (None for ints and floats)."""
    kinds = {"b": "booleans", "c": "complex numbers", "U": "strings", "S": "bytes"}
    if array.dtype.kind in "iuf":
        return None
    return f"{kinds.get(array.dtype.kind, 'values')} (dtype {array.dtype})"


def _has_bool(values: object) -> bool:
    """Whether a (nested) list or tuple holds a bool, which NumPy would turn into 0 or 1."""
    if isinstance(values, bool | np.bool_):
        return True
    if isinstance(values, list | tuple):
        return any(_has_bool(v) for v in values)
    return False


def real_array(values: object, *, name: str, shape: str) -> np.ndarray:
    """``values`` as a float64 array if it holds only real numbers (int or float), else raise.

    Booleans, complex numbers, strings (even numeric ones) and other objects raise ``TypeError``
    naming ``name`` and the expected ``shape`` (e.g. ``"(5,)"``); the shape is not checked here.
    """
    if isinstance(values, np.ndarray) and values.dtype.kind in "fiu":  # the usual, fast case
        return np.asarray(values, dtype=np.float64)
    if isinstance(values, str | bytes):
        raise TypeError(
            f"{name} must be real numbers (int or float) of shape {shape}; got a string."
        )
    try:
        array = values if isinstance(values, np.ndarray) else np.asarray(values)
    except (ValueError, TypeError) as error:  # e.g. a ragged list
        raise ValueError(f"{name} must be real numbers of shape {shape}; got {error}") from None
    if array.dtype.kind == "O":
        items = array.ravel().tolist()
        bad = [v for v in items if isinstance(v, bool) or not isinstance(v, numbers.Real)]
        if bad or not items:
            found = type(bad[0]).__name__ if bad else "objects"
            raise TypeError(
                f"{name} must be real numbers (int or float) of shape {shape}; got {found}."
            )
        array = array.astype(np.float64)
    what = _kind_of(array)
    if what is None and not isinstance(values, np.ndarray) and _has_bool(values):
        what = "booleans"
    if what is not None:
        raise TypeError(f"{name} must be real numbers (int or float) of shape {shape}; got {what}.")
    return np.asarray(array, dtype=np.float64)


def _frozen_array(values: object, *, name: str, ndim: int) -> np.ndarray:
    """Return a read-only float64 copy of ``values`` with ``ndim`` dimensions."""
    shape = "(n,)" if ndim == 1 else "(n, d)"
    array = np.array(real_array(values, name=name, shape=shape), dtype=np.float64)
    if array.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s); got shape {array.shape}.")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite; got {array}.")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class ActionSpace:
    """Joint-space box of a body task.

    Args:
        names: joint names, in the order of the command vector.
        low: ``(motor_dim,)`` lower joint limits in rad.
        high: ``(motor_dim,)`` upper joint limits in rad.
        home: ``(motor_dim,)`` home posture in rad (the centre of constrained motor babbling).
    """

    names: tuple[str, ...]
    low: np.ndarray
    high: np.ndarray
    home: np.ndarray

    def __post_init__(self) -> None:
        for attr in ("low", "high", "home"):
            object.__setattr__(self, attr, _frozen_array(getattr(self, attr), name=attr, ndim=1))
        n = len(self.names)
        if not (self.low.shape == self.high.shape == self.home.shape == (n,)):
            raise ValueError(
                f"ActionSpace: names has {n} entries but low, high, home have shapes "
                f"{self.low.shape}, {self.high.shape}, {self.home.shape}."
            )
        if np.any(self.low >= self.high):
            raise ValueError("ActionSpace: every low bound must be below its high bound.")

    @property
    def motor_dim(self) -> int:
        """Number of joints commanded."""
        return len(self.names)

    @property
    def range(self) -> np.ndarray:
        """``(motor_dim,)`` joint ranges ``high - low`` in rad."""
        return self.high - self.low

    def validate(self, q: object, *, name: str = "The joint target q") -> np.ndarray:
        """Return ``q`` as a float array, or raise for non-real values, a wrong shape or NaN/inf.

        Raises:
            TypeError: ``q`` holds booleans, complex numbers, strings or other objects.
            ValueError: ``q`` does not have shape ``(motor_dim,)`` or is not finite.
        """
        shape = f"({self.motor_dim},)"
        array = real_array(q, name=name, shape=f"{shape} in rad")
        if array.shape != (self.motor_dim,):
            raise ValueError(
                f"{name} must have shape {shape} for joints {list(self.names)}; got shape "
                f"{array.shape}."
            )
        if not np.all(np.isfinite(array)):
            bad = [self.names[i] for i in np.flatnonzero(~np.isfinite(array))]
            raise ValueError(f"{name} must be finite; got NaN/inf for {bad}.")
        return array

    def clip(self, q: np.ndarray) -> tuple[np.ndarray, tuple[str, ...]]:
        """Clip ``q`` to the joint limits; return the clipped array and the names that were clipped."""
        clipped = np.clip(q, self.low, self.high)
        names = tuple(self.names[i] for i in np.flatnonzero(clipped != q))
        return clipped, names

    def contains(self, q: np.ndarray) -> bool:
        """Whether ``q`` lies within the joint limits (inclusive)."""
        return bool(np.all(q >= self.low) and np.all(q <= self.high))


@dataclass(frozen=True, eq=False)
class ObservationSpace:
    """The 2-D observation (goal) space of one target skin part.

    Args:
        part: name of the target skin part.
        taxels: ``(n_taxels, obs_dim)`` projected taxel positions in m.
        low: ``(obs_dim,)`` lower goal-space bound in m (taxel box, possibly padded).
        high: ``(obs_dim,)`` upper goal-space bound in m.
        test_taxels: indices (into ``taxels``) of the evaluation targets.
        metric: how reaching errors between taxels are measured: ``"euclidean"`` in the projection,
            or ``"graph"`` (geodesic over the taxel neighbour graph, in m).
        taxel_distances: ``(n_taxels, n_taxels)`` graph distances in m; required for ``"graph"``.
        projection: name of the projection that produced ``taxels`` (for records only).
    """

    part: str
    taxels: np.ndarray
    low: np.ndarray
    high: np.ndarray
    test_taxels: tuple[int, ...]
    metric: Metric = "euclidean"
    taxel_distances: np.ndarray | None = None
    projection: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "taxels", _frozen_array(self.taxels, name="taxels", ndim=2))
        object.__setattr__(self, "low", _frozen_array(self.low, name="low", ndim=1))
        object.__setattr__(self, "high", _frozen_array(self.high, name="high", ndim=1))
        object.__setattr__(self, "test_taxels", tuple(int(i) for i in self.test_taxels))
        if self.low.shape != (self.obs_dim,) or self.high.shape != (self.obs_dim,):
            raise ValueError(
                f"ObservationSpace: low/high must have shape ({self.obs_dim},); got "
                f"{self.low.shape} and {self.high.shape}."
            )
        if np.any(self.low >= self.high):
            raise ValueError("ObservationSpace: every low bound must be below its high bound.")
        n = len(self.taxels)
        if any(not 0 <= i < n for i in self.test_taxels):
            raise ValueError(f"ObservationSpace: test_taxels must be indices in [0, {n}).")
        if self.metric not in ("euclidean", "graph"):
            raise ValueError(
                f"The 'metric' parameter of ObservationSpace must be one of "
                f"['euclidean', 'graph']. Got {self.metric!r} instead."
            )
        if self.metric == "graph":
            if self.taxel_distances is None:
                raise ValueError("ObservationSpace: metric 'graph' needs taxel_distances.")
        if self.taxel_distances is not None:
            dist = np.array(self.taxel_distances, dtype=np.float64)
            if dist.shape != (n, n):
                raise ValueError(
                    f"ObservationSpace: taxel_distances must have shape ({n}, {n}); "
                    f"got {dist.shape}."
                )
            dist.setflags(write=False)
            object.__setattr__(self, "taxel_distances", dist)

    @property
    def obs_dim(self) -> int:
        """Dimension of the observation space (2 for skin projections)."""
        return int(self.taxels.shape[1])

    def validate(self, x: object, *, batch: bool = False, name: str = "The goal") -> np.ndarray:
        """Return goal(s) ``x`` as a float array: ``(obs_dim,)``, or ``(n, obs_dim)`` if ``batch``.

        Raises:
            TypeError: ``x`` holds booleans, complex numbers, strings or other objects.
            ValueError: ``x`` has another shape or is not finite.
        """
        want = f"(n, {self.obs_dim})" if batch else f"({self.obs_dim},)"
        array = real_array(x, name=name, shape=f"{want} in m")
        ok = array.ndim == 2 and array.shape[1] == self.obs_dim if batch else array.ndim == 1
        if not ok or (not batch and array.shape != (self.obs_dim,)):
            raise ValueError(f"{name} must have shape {want}; got shape {array.shape}.")
        if not np.all(np.isfinite(array)):
            raise ValueError(f"{name} must be finite; got NaN/inf.")
        return array

    @property
    def n_taxels(self) -> int:
        """Number of taxels of the target part."""
        return int(self.taxels.shape[0])

    @property
    def taxel_low(self) -> np.ndarray:
        """``(obs_dim,)`` lower corner of the taxels' bounding box (no padding)."""
        return self.taxels.min(axis=0)

    @property
    def taxel_high(self) -> np.ndarray:
        """``(obs_dim,)`` upper corner of the taxels' bounding box (no padding)."""
        return self.taxels.max(axis=0)

    def taxel_error(self, target: int, reached: int) -> float:
        """Reaching error in m between a target taxel and the taxel reached, in this metric."""
        if self.metric == "graph":
            assert self.taxel_distances is not None
            return float(self.taxel_distances[target, reached])
        return float(np.linalg.norm(self.taxels[target] - self.taxels[reached]))


@dataclass(frozen=True, eq=False)
class Touch:
    """A touch on the target part.

    Args:
        x: ``(obs_dim,)`` projected position of the touched taxel in m (the observation).
        taxel: index of the touched taxel within the target part.
    """

    x: np.ndarray
    taxel: int


@runtime_checkable
class Environment(Protocol):
    """A body task as the learner sees it."""

    action_space: ActionSpace
    observation_space: ObservationSpace

    @property
    def version(self) -> str | int:
        """Version of the task's behaviour, saved with every result (bumped when it changes)."""
        ...

    def execute(self, q: np.ndarray) -> Touch | None:
        """Run one movement to joint target ``q`` (rad); return the touch or ``None`` (a miss)."""
        ...

    def execute_batch(self, qs: np.ndarray) -> list[Touch | None]:
        """Run ``(n, motor_dim)`` movements, independent of each other; one result per row."""
        ...


@dataclass(frozen=True, order=True)
class GoalModule:
    """One goal space: a skin part as reached by one hand.

    Args:
        hand: the acting hand (its arm, and the neck if the task moves it, make the command).
        part: the target skin part.
    """

    hand: str
    part: str

    @property
    def name(self) -> str:
        """``"<hand>-<part>"``, e.g. ``"right-l_wrist"``."""
        return f"{self.hand}-{self.part}"


@runtime_checkable
class ModularEnvironment(Protocol):
    """A body with several goal spaces, as the modular learner sees it."""

    modules: tuple[GoalModule, ...]

    def action_space(self, module: GoalModule) -> ActionSpace:
        """The command space of the module's hand; ``home`` is the module's own home posture."""
        ...

    def observation_space(self, module: GoalModule) -> ObservationSpace:
        """The goal space of the module's part."""
        ...

    def execute(self, hand: str, q: np.ndarray) -> Mapping[str, Touch]:
        """One movement of ``hand`` to ``q`` (rad): the touch it made on every part it touched."""
        ...

    def execute_batch(self, hand: str, qs: np.ndarray) -> list[Mapping[str, Touch]]:
        """``(n, motor_dim)`` independent movements of ``hand``; one result per row."""
        ...
