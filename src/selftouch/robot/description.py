"""Generic, simulator-independent description of a robot body with skin.

A :class:`RobotDescription` is a kinematic tree of :class:`Link` s joined by revolute :class:`Joint` s,
each link carrying collision :class:`Geom` s, plus :class:`SkinPartSpec` s: skin made of triangle
modules mounted on a casing frame attached to a link. The MuJoCo model is generated from this
description (``selftouch.simulation.model``); nothing here names a particular robot. A module's
geometry (:class:`~selftouch.skin.layout.TriangleModule`) is the skin package's, re-exported here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from selftouch.skin.layout import TriangleModule

__all__ = [
    "Geom",
    "Joint",
    "Link",
    "TriangleModule",
    "SkinPartSpec",
    "RobotDescription",
    "GeomRole",
]

GeomRole = Literal["body", "casing", "pen", "tip", "hand", "forearm", "upper_arm"]


@dataclass(frozen=True)
class Geom:
    """A collision primitive in its link's frame (m, rad).

    Args:
        name: unique geom name.
        kind: ``"capsule"``, ``"cylinder"``, ``"sphere"`` or ``"box"``.
        size: MuJoCo size: sphere (r,), capsule/cylinder (r,) with ``fromto``, or (r, half_length)
            with ``pos``/``zaxis``; box half-sizes (hx, hy, hz).
        pos: centre (x, y, z) in the link frame.
        fromto: segment end points (x1, y1, z1, x2, y2, z2) for capsules and cylinders.
        zaxis: direction of the geom z axis (cylinders given by ``pos``).
        role: what the geom is, for contact reports (``pen``, ``tip``, ``hand`` ...).
    """

    name: str
    kind: Literal["capsule", "cylinder", "sphere", "box"]
    size: tuple[float, ...]
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    fromto: tuple[float, float, float, float, float, float] | None = None
    zaxis: tuple[float, float, float] | None = None
    role: GeomRole = "body"


@dataclass(frozen=True)
class Joint:
    """A revolute joint between ``parent`` and ``child`` links.

    Args:
        name: joint name.
        parent: parent link name.
        child: child link name.
        origin: child frame origin in the parent frame (m); all frames are aligned at q = 0.
        axis: rotation axis in the child frame.
        low: lower limit (rad).
        high: upper limit (rad).
        kp: position-servo stiffness (N m / rad).
        kv: position-servo damping (N m s / rad).
    """

    name: str
    parent: str
    child: str
    origin: tuple[float, float, float]
    axis: tuple[float, float, float]
    low: float
    high: float
    kp: float = 10.0
    kv: float = 0.1


@dataclass(frozen=True)
class Link:
    """A rigid link: its mass (kg) and collision geoms; ``group`` names the limb it belongs to."""

    name: str
    mass: float
    geoms: tuple[Geom, ...] = ()
    group: str = "body"


@dataclass(frozen=True)
class SkinPartSpec:
    """A skin part: triangle modules on a casing frame rigidly attached to a link.

    Args:
        name: skin part name (e.g. ``torso``).
        link: the link that carries the casing.
        casing_offset: casing frame origin in the link frame (m); axes aligned with the link.
        modules: the triangle modules, in the casing frame.
        backing: extra collision geoms of the casing (in the link frame) behind the skin.
        group: the limb the casing moves with (for collision filtering), like :attr:`Link.group`.
    """

    name: str
    link: str
    casing_offset: tuple[float, float, float]
    modules: tuple[TriangleModule, ...]
    backing: tuple[Geom, ...] = ()
    group: str = "body"


@dataclass(frozen=True)
class RobotDescription:
    """A robot: a root link fixed to the world, joints, links and skin parts.

    Args:
        name: robot name.
        root: name of the link fixed to the world.
        links: every link, the root included.
        joints: the revolute joints, parents before children.
        skin: the skin parts.
        arm_groups: link groups that act (touch) and their end-effector ("hand") link.
        limbs: joint names of each limb that can be actuated (e.g. ``{"right": (...), "head": (...)}``).
        contact_excludes: link pairs that never collide (e.g. a joint's casing around its root).
    """

    name: str
    root: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    skin: tuple[SkinPartSpec, ...]
    arm_groups: dict[str, str] = field(default_factory=dict)
    limbs: dict[str, tuple[str, ...]] = field(default_factory=dict)
    contact_excludes: tuple[tuple[str, str], ...] = ()

    def link(self, name: str) -> Link:
        """The link called ``name``."""
        for link in self.links:
            if link.name == name:
                return link
        raise KeyError(f"Unknown link {name!r}. Available links: {[x.name for x in self.links]}")

    def joint(self, name: str) -> Joint:
        """The joint called ``name``."""
        for joint in self.joints:
            if joint.name == name:
                return joint
        raise KeyError(f"Unknown joint {name!r}. Available joints: {[j.name for j in self.joints]}")

    def skin_part(self, name: str) -> SkinPartSpec:
        """The skin part called ``name``."""
        for part in self.skin:
            if part.name == name:
                return part
        raise KeyError(
            f"Unknown skin part {name!r}. Available parts: {', '.join(p.name for p in self.skin)}"
        )

    @property
    def part_names(self) -> tuple[str, ...]:
        """Names of the skin parts."""
        return tuple(p.name for p in self.skin)

    def joint_limits(self, names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
        """``(low, high)`` limit arrays (rad) of the named joints."""
        joints = [self.joint(n) for n in names]
        return np.array([j.low for j in joints]), np.array([j.high for j in joints])
