"""A tiny pure-NumPy body with several goal spaces, for fast tests of the modular agent.

Each hand is the planar 3-link arm of :mod:`selftouch.simulation.toy` (every hand has the same
geometry and base; the hands only separate the memories). Two skin bands surround the base: the
``outer`` band (arc radius 0.55 m, the toy arm's band) and the ``inner`` band (0.45 m). A movement
touches a band when the tip, or else the elbow (the end of the second link), is within
``touch_radius`` of one of its taxels: one movement can touch both bands (e.g. the elbow on the
inner band and the tip on the outer one). The modules are ``(hand, "outer")`` and
``(hand, "inner")`` for every hand; a module's home posture puts the tip on the middle taxel of its
band. With ``motor_noise`` > 0 every executed command gets Gaussian noise (std in rad per joint,
clipped to the limits) from the body's own generator. It implements
:class:`selftouch.exploration.modular.ModularEnvironment` without importing it (no MuJoCo either).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np
from scipy.spatial import cKDTree

from selftouch.interface import ActionSpace, ObservationSpace, Touch
from selftouch.simulation.spec import NOISE
from selftouch.simulation.toy import ToyArm, ToyArmConfig
from selftouch.validation import ParameterError

__all__ = ["ToyModularBody", "TOY_MODULES_VERSION", "TOY_PARTS"]

TOY_MODULES_VERSION = 1
"""Bumped whenever the toy modular body's behaviour changes."""

TOY_PARTS: dict[str, float] = {"outer": 0.55, "inner": 0.45}
"""The bands and their arc radii (m)."""


class ToyModularBody:
    """Planar toy arms reaching two skin bands (implements ``ModularEnvironment``).

    Args:
        hands: names of the hands (each an identical 3-link arm).
        resolution: ``"low"`` (3 rows, 20 mm) or ``"high"`` (5 rows, 10 mm) bands.
        motor_noise: std (rad) of the execution noise per joint; 0: deterministic.
        rng: the generator of the execution noise (required when ``motor_noise`` > 0).

    Attributes:
        modules: ``(hand, part)`` for every hand and band, hands first.
        version: :data:`TOY_MODULES_VERSION`.
    """

    version = TOY_MODULES_VERSION

    def __init__(
        self,
        *,
        hands: tuple[str, ...] = ("arm",),
        resolution: str = "low",
        motor_noise: float = 0.0,
        rng: np.random.Generator | None = None,
    ) -> None:
        from selftouch.exploration.modular import GoalModule

        if not hands or len(set(hands)) != len(hands) or not all(isinstance(h, str) for h in hands):
            raise ParameterError(
                f"The 'hands' parameter of ToyModularBody must be a tuple of distinct names. "
                f"Got {hands!r} instead."
            )
        if not NOISE.check(motor_noise):
            raise ParameterError(
                f"The 'motor_noise' parameter of ToyModularBody must be {NOISE.describe()}. "
                f"Got {motor_noise!r} instead."
            )
        if motor_noise > 0 and not isinstance(rng, np.random.Generator):
            raise ParameterError(
                "The 'rng' parameter of ToyModularBody must be a numpy.random.Generator when "
                f"motor_noise > 0 (e.g. np.random.default_rng(seed)). Got {rng!r} instead."
            )
        self.hands = tuple(hands)
        self.motor_noise = float(motor_noise)
        self.rng = rng
        self._arms: dict[str, ToyArm] = {}
        self._spaces: dict[str, ObservationSpace] = {}
        self._homes: dict[str, np.ndarray] = {}
        self._trees: dict[str, cKDTree] = {}
        for part, radius in TOY_PARTS.items():
            base = ToyArmConfig.for_resolution(resolution)
            arm = ToyArm(dataclasses.replace(base, skin_radius=radius))
            self._arms[part] = arm
            self._spaces[part] = dataclasses.replace(arm.observation_space, part=part)
            self._homes[part] = arm.action_space.home
            self._trees[part] = cKDTree(arm.taxels)
        self._touch_radius = self._arms["outer"].config.touch_radius
        self._joints = self._arms["outer"].action_space
        self._touches = {
            part: [
                Touch(x=self._spaces[part].taxels[i].copy(), taxel=i) for i in range(len(t.data))
            ]
            for part, t in self._trees.items()
        }
        self.modules = tuple(GoalModule(hand, part) for hand in self.hands for part in TOY_PARTS)

    # ------------------------------------------------------------------ spaces
    def action_space(self, module: object) -> ActionSpace:
        """The three joints; ``home`` puts the tip on the middle taxel of the module's band."""
        part = self._part_of(module)
        j = self._joints
        return ActionSpace(names=j.names, low=j.low, high=j.high, home=self._homes[part])

    def observation_space(self, module: object) -> ObservationSpace:
        """The module's band: taxels, goal bounds (padded), test taxels (every 4th)."""
        return self._spaces[self._part_of(module)]

    def _part_of(self, module: object) -> str:
        hand, part = getattr(module, "hand", None), getattr(module, "part", None)
        if hand not in self.hands or part not in TOY_PARTS:
            raise ValueError(
                f"Unknown module {module!r}. Available: {', '.join(m.name for m in self.modules)}."
            )
        return str(part)

    # ------------------------------------------------------------------ movements
    def with_rng(self, rng: np.random.Generator) -> ToyModularBody:
        """The same body drawing its execution noise from ``rng`` (shares everything else)."""
        view = object.__new__(ToyModularBody)
        view.__dict__.update(self.__dict__)
        view.rng = rng
        return view

    def _check(self, hand: str, qs: np.ndarray) -> np.ndarray:
        if hand not in self.hands:
            raise ValueError(f"Unknown hand {hand!r}. Available: {', '.join(self.hands)}.")
        qs = np.asarray(qs, dtype=np.float64).reshape(-1, 3)
        low, high = self._joints.low, self._joints.high
        if not np.all(np.isfinite(qs)) or np.any((qs < low) | (qs > high)):
            raise ValueError("Every joint target must be finite and within the joint limits.")
        if self.motor_noise > 0:
            assert self.rng is not None
            qs = np.clip(qs + self.rng.standard_normal(qs.shape) * self.motor_noise, low, high)
        return qs

    def points(self, qs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tip and elbow positions ``(n, 2)`` each (m) for joint angles ``qs (n, 3)`` (rad)."""
        qs = np.asarray(qs, dtype=np.float64).reshape(-1, 3)
        angles = np.cumsum(qs, axis=1)
        lengths = np.array(self._arms["outer"].config.link_lengths)
        steps = lengths * np.stack([np.cos(angles), np.sin(angles)], axis=2).transpose(0, 2, 1)
        elbow = steps[:, :, :2].sum(axis=2)
        return elbow + steps[:, :, 2], elbow

    def execute(self, hand: str, q: np.ndarray) -> Mapping[str, Touch]:
        """One movement of ``hand`` to ``q (3,)`` rad: ``{part: touch}`` for every band touched."""
        return self.execute_batch(hand, np.asarray(q, dtype=np.float64)[None, :])[0]

    def execute_batch(self, hand: str, qs: np.ndarray) -> list[Mapping[str, Touch]]:
        """Movements of ``hand`` to each row of ``qs (n, 3)``; one ``{part: touch}`` per row."""
        qs = self._check(hand, qs)
        tip, elbow = self.points(qs)
        out: list[dict[str, Touch]] = [{} for _ in range(len(qs))]
        for part, tree in self._trees.items():
            n = len(self._touches[part])
            for point in (elbow, tip):  # the tip wins: it is written last
                _, idx = tree.query(point, distance_upper_bound=self._touch_radius)
                for row in np.flatnonzero(idx < n):
                    out[int(row)][part] = self._touches[part][int(idx[row])]
        return [touches for touches in out]
