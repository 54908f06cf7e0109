"""A tiny pure-NumPy body for fast tests: a planar 3-link arm touching a curved skin band.

The arm's base is at the origin of the plane; its three revolute joints have parallel axes, so the
tip is at ``sum_i l_i (cos a_i, sin a_i)`` with ``a_i = q_0 + ... + q_i``. The skin is a band of
``rows x columns`` taxels on an arc of radius ``skin_radius`` around the base (a curved patch of the
body, like the chest in front of the shoulder). A movement touches the taxel nearest to the tip if
the tip is within ``touch_radius`` of it (``touch_radius`` below half the taxel spacing leaves gaps,
like the casing between the Nao's taxels); otherwise it is a miss. The observation of a touch is the
taxel's position in the plane (m); the goal space is the taxels' bounding box padded by ``padding``
times its own extent on each side (``padding = 1``: 3x per axis, as the original scripts).

The home posture puts the tip on the band's middle taxel. With ``motor_noise`` > 0 every executed
command gets Gaussian noise (std in rad per joint, clipped to the limits) drawn from the arm's own
generator, like the Nao body; with 0 (the default) it is deterministic. ``execute`` costs ~10 us.
It implements :class:`selftouch.interface.Environment`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from selftouch.interface import ActionSpace, ObservationSpace, Touch
from selftouch.simulation.spec import NOISE
from selftouch.validation import Interval, ParameterError, Sequence_, param, validate_fields

__all__ = ["ToyArmConfig", "ToyArm", "TOY_VERSION"]

TOY_VERSION = 2
"""Bumped whenever the toy body's behaviour changes."""


@dataclass(frozen=True, kw_only=True)
class ToyArmConfig:
    """Geometry of the toy arm and its skin band."""

    link_lengths: tuple[float, ...] = param(
        (0.35, 0.30, 0.20),
        constraint=Sequence_(Interval(float, 0.0, None, closed="neither"), min_len=3, max_len=3),
        doc="link lengths, m",
    )
    """Lengths of the three links in m."""

    joint_low: tuple[float, ...] = param(
        (-1.6, -0.2, -0.2),
        constraint=Sequence_(Interval(float, -math.pi, math.pi), min_len=3, max_len=3),
        doc="lower joint limits, rad",
    )
    """Lower joint limits in rad."""

    joint_high: tuple[float, ...] = param(
        (1.6, 2.2, 2.2),
        constraint=Sequence_(Interval(float, -math.pi, math.pi), min_len=3, max_len=3),
        doc="upper joint limits, rad",
    )
    """Upper joint limits in rad."""

    skin_radius: float = param(
        0.55, constraint=Interval(float, 0.0, None, closed="neither"), doc="band radius, m"
    )
    """Radius in m of the arc through the middle row of the skin band."""

    skin_angle: float = param(
        1.4, constraint=Interval(float, 0.0, math.pi, closed="right"), doc="half-angle, rad"
    )
    """The band spans polar angles ``[-skin_angle, skin_angle]`` (rad)."""

    rows: int = param(3, constraint=Interval(int, 1, 100), doc="taxel rows")
    """Number of taxel rows across the band (1: a 1-D skin along a curve)."""

    taxel_spacing: float = param(
        0.02, constraint=Interval(float, 0.0, None, closed="neither"), doc="spacing, m"
    )
    """Distance in m between neighbouring taxels, along and across the band."""

    touch_radius: float = param(
        0.0095, constraint=Interval(float, 0.0, None, closed="neither"), doc="contact radius, m"
    )
    """A tip within this distance (m) of a taxel touches it."""

    padding: float = param(1.0, constraint=Interval(float, 0.0, None), doc="goal-space padding")
    """Goal bounds: the taxel box padded by ``padding`` times its extent on each side."""

    def __post_init__(self) -> None:
        validate_fields(self)

    @classmethod
    def for_resolution(cls, resolution: str, *, padding: float = 1.0) -> ToyArmConfig:
        """The toy skin at a resolution: ``"low"`` (3 rows, 20 mm) or ``"high"`` (5 rows, 10 mm)."""
        if resolution == "high":
            return cls(rows=5, taxel_spacing=0.01, touch_radius=0.00475, padding=padding)
        if resolution == "low":
            return cls(padding=padding)
        raise ParameterError(
            f"The 'resolution' parameter of ToyArmConfig.for_resolution must be one of "
            f"['low', 'high']. Got {resolution!r} instead."
        )


class ToyArm:
    """Planar 3-link arm with a curved skin band (implements ``Environment``).

    Args:
        config: geometry (defaults: 231 taxels in 3 rows of 77).
        motor_noise: std (rad) of the execution noise per joint; 0: deterministic.
        rng: the generator of the execution noise (required when ``motor_noise`` > 0).

    Attributes:
        action_space: the three joints (``shoulder``, ``elbow``, ``wrist``), limits and home.
        observation_space: the band's taxels, goal bounds, test taxels (every 4th taxel).
        version: :data:`TOY_VERSION`.
    """

    version = TOY_VERSION

    def __init__(
        self,
        config: ToyArmConfig | None = None,
        *,
        motor_noise: float = 0.0,
        rng: np.random.Generator | None = None,
    ) -> None:
        if not NOISE.check(motor_noise):
            raise ParameterError(
                f"The 'motor_noise' parameter of ToyArm must be {NOISE.describe()}. "
                f"Got {motor_noise!r} instead."
            )
        if motor_noise > 0 and not isinstance(rng, np.random.Generator):
            raise ParameterError(
                "The 'rng' parameter of ToyArm must be a numpy.random.Generator when motor_noise "
                f"> 0 (e.g. np.random.default_rng(seed)). Got {rng!r} instead."
            )
        self.motor_noise = float(motor_noise)
        self.rng = rng
        self.config = config if config is not None else ToyArmConfig()
        cfg = self.config
        self._lengths = tuple(float(v) for v in cfg.link_lengths)
        low = np.array(cfg.joint_low, dtype=np.float64)
        high = np.array(cfg.joint_high, dtype=np.float64)
        if np.any(low >= high):
            raise ValueError("ToyArmConfig: every joint_low must be below its joint_high.")
        self.taxels = self._make_taxels()
        self._tree = cKDTree(self.taxels)
        self._touches = [Touch(x=self._frozen(p), taxel=i) for i, p in enumerate(self.taxels)]
        home = self._home(low, high)
        self.action_space = ActionSpace(
            names=("shoulder", "elbow", "wrist"), low=low, high=high, home=home
        )
        box_low, box_high = self.taxels.min(axis=0), self.taxels.max(axis=0)
        extent = box_high - box_low
        self.observation_space = ObservationSpace(
            part="band",
            taxels=self.taxels,
            low=box_low - cfg.padding * extent,
            high=box_high + cfg.padding * extent,
            test_taxels=tuple(range(0, len(self.taxels), 4)),
            projection="plane",
        )

    @staticmethod
    def _frozen(p: np.ndarray) -> np.ndarray:
        a = np.array(p, dtype=np.float64)
        a.setflags(write=False)
        return a

    def _make_taxels(self) -> np.ndarray:
        cfg = self.config
        points = []
        for row in range(cfg.rows):
            radius = cfg.skin_radius + (row - (cfg.rows - 1) / 2.0) * cfg.taxel_spacing
            n = int(round(cfg.skin_angle * cfg.skin_radius / cfg.taxel_spacing))
            n = 2 * n + 1  # odd: a taxel at angle 0, under the home posture
            for angle in np.linspace(-cfg.skin_angle, cfg.skin_angle, n):
                points.append((radius * math.cos(angle), radius * math.sin(angle)))
        return np.array(points)

    def _home(self, low: np.ndarray, high: np.ndarray) -> np.ndarray:
        """Elbow and wrist bent equally so that the tip is at skin_radius, on the x axis."""
        target = self.config.skin_radius
        lo_b, hi_b = 0.0, float(min(high[1], high[2]))
        l1, l2, l3 = self._lengths

        def reach(b: float) -> float:
            x = l1 + l2 * math.cos(b) + l3 * math.cos(2 * b)
            y = l2 * math.sin(b) + l3 * math.sin(2 * b)
            return math.hypot(x, y)

        if not reach(hi_b) <= target <= reach(lo_b):
            raise ValueError(
                f"ToyArmConfig: skin_radius {target} is out of the arm's reach "
                f"[{reach(hi_b):.3f}, {reach(lo_b):.3f}] m."
            )
        for _ in range(80):  # bisection: reach decreases with the bend
            mid = 0.5 * (lo_b + hi_b)
            if reach(mid) > target:
                lo_b = mid
            else:
                hi_b = mid
        b = 0.5 * (lo_b + hi_b)
        x = l1 + l2 * math.cos(b) + l3 * math.cos(2 * b)
        y = l2 * math.sin(b) + l3 * math.sin(2 * b)
        home = np.array([-math.atan2(y, x), b, b])
        return np.clip(home, low, high)

    # ------------------------------------------------------------------ kinematics
    def tip(self, q: np.ndarray) -> np.ndarray:
        """Tip position ``(2,)`` in m for joint angles ``q (3,)`` in rad."""
        return self.tips(np.asarray(q, dtype=np.float64).reshape(1, 3))[0]

    def tips(self, qs: np.ndarray) -> np.ndarray:
        """Tip positions ``(n, 2)`` for joint angles ``qs (n, 3)``."""
        angles = np.cumsum(np.asarray(qs, dtype=np.float64), axis=1)
        lengths = np.array(self._lengths)
        return np.stack(
            [(lengths * np.cos(angles)).sum(axis=1), (lengths * np.sin(angles)).sum(axis=1)],
            axis=1,
        )

    # ------------------------------------------------------------------ Environment
    def with_rng(self, rng: np.random.Generator) -> ToyArm:
        """The same arm drawing its execution noise from ``rng`` (shares everything else)."""
        view = object.__new__(ToyArm)
        view.__dict__.update(self.__dict__)
        view.rng = rng
        return view

    def _noisy(self, qs: np.ndarray) -> np.ndarray:
        """``qs (n, 3)`` with execution noise (clipped to the limits); unchanged without noise."""
        if self.motor_noise == 0.0:
            return qs
        assert self.rng is not None
        noisy = qs + self.rng.standard_normal(qs.shape) * self.motor_noise
        return np.clip(noisy, self.action_space.low, self.action_space.high)

    def execute(self, q: np.ndarray) -> Touch | None:
        """Move to ``q (3,)`` rad; return the touched taxel or ``None`` (a miss).

        Raises:
            ValueError: wrong shape, NaN, or ``q`` outside the joint limits.
        """
        q = self.action_space.validate(q)
        if not self.action_space.contains(q):
            raise ValueError(f"Joint target {q} is outside the joint limits; clip it first.")
        q = self._noisy(q[None, :])[0]
        a1 = float(q[0])
        a2 = a1 + float(q[1])
        a3 = a2 + float(q[2])
        l1, l2, l3 = self._lengths
        x = l1 * math.cos(a1) + l2 * math.cos(a2) + l3 * math.cos(a3)
        y = l1 * math.sin(a1) + l2 * math.sin(a2) + l3 * math.sin(a3)
        _, i = self._tree.query((x, y), distance_upper_bound=self.config.touch_radius)
        i = int(i)
        return self._touches[i] if i < len(self._touches) else None

    def execute_batch(self, qs: np.ndarray) -> list[Touch | None]:
        """Move to each row of ``qs (n, 3)``; one result per row."""
        qs = np.asarray(qs, dtype=np.float64).reshape(-1, 3)
        bad = ~np.all((qs >= self.action_space.low) & (qs <= self.action_space.high), axis=1)
        if np.any(bad) or not np.all(np.isfinite(qs)):
            raise ValueError("Every joint target must be finite and within the joint limits.")
        qs = self._noisy(qs)
        _, idx = self._tree.query(self.tips(qs), distance_upper_bound=self.config.touch_radius)
        n = len(self._touches)
        return [self._touches[int(i)] if i < n else None for i in idx]
