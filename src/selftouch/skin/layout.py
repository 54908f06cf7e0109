"""Taxels generated from triangle modules: the iCub skin module layout, at two resolutions.

- ``low``: one sensor per triangle module, a 15 x 15 x 1 mm box at the module centre whose z axis
  is the module normal.
- ``high``: 10 taxels per module in the iCub pad layout (pads 6 and 10 are thermal and absent), each a
  disc of radius 2.2 mm, 1 mm thick.

A :class:`SkinPart` carries its taxels' shape as data (:class:`TaxelFootprint`): the model builder
draws the taxels from it and the contact rule measures against it, instead of each deciding from
the resolution's name.

Pad placement (reproduces the original simulator to 1e-7 m):
``p_k = c + R_box [q_y, q_x, 0]^T`` with ``q = Rot2D(-theta) d_k``, ``R_box = Rz(yaw) Ry(pitch)``,
``pitch = -arccos(nz)``, ``yaw = atan2(nx, -ny) + 1.57`` (the original's figures, x/y swap and 1.57
included).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

__all__ = [
    "Resolution",
    "TriangleModule",
    "SkinMount",
    "PAD_ORDER",
    "PAD_OFFSETS_MM",
    "LOWRES_HALF_SIZE",
    "HIGHRES_RADIUS",
    "TAXEL_THICKNESS",
    "TaxelFootprint",
    "FOOTPRINTS",
    "SkinPart",
    "module_frames",
    "build_skin_part",
]


@dataclass(frozen=True)
class TriangleModule:
    """One triangular skin module, in its casing frame.

    Args:
        centre: module centre (m).
        normal: outward unit normal.
        theta: in-plane rotation of the pad layout (rad).
    """

    centre: tuple[float, float, float]
    normal: tuple[float, float, float]
    theta: float


class SkinMount(Protocol):
    """Where a skin part sits: ``selftouch.robot.description.SkinPartSpec`` is one."""

    @property
    def name(self) -> str:
        """Skin part name (e.g. ``torso``)."""
        ...

    @property
    def link(self) -> str:
        """The link that carries the casing."""
        ...

    @property
    def casing_offset(self) -> tuple[float, float, float]:
        """Casing frame origin in the link frame (m)."""
        ...

    @property
    def modules(self) -> tuple[TriangleModule, ...]:
        """The triangle modules, in the casing frame."""
        ...


Resolution = Literal["low", "high"]

#: Pads present on an iCub triangle module, in the order taxels are numbered.
PAD_ORDER: tuple[int, ...] = (0, 1, 2, 3, 4, 5, 7, 8, 9, 11)
#: Pad offsets in the module plane (mm). Pad 11's 3.627 is the original's typo for 3.267, kept so
#: that the generated taxels coincide with the original simulator's.
PAD_OFFSETS_MM: dict[int, tuple[float, float]] = {
    0: (6.533, 0.0),
    1: (9.8, -5.66),
    2: (3.267, -5.66),
    3: (0.0, 0.0),
    4: (-3.267, -5.66),
    5: (-9.8, -5.66),
    7: (-6.533, 0.0),
    8: (-3.267, 5.66),
    9: (0.0, 11.317),
    11: (3.627, 5.66),
}
#: Low-res sensor: a 15 x 15 x 1 mm box (half-sizes in m).
LOWRES_HALF_SIZE: float = 0.0075
#: High-res taxel: a disc of radius 2.2 mm.
HIGHRES_RADIUS: float = 0.0022
#: Taxel thickness above the casing (m).
TAXEL_THICKNESS: float = 0.001


@dataclass(frozen=True, kw_only=True)
class TaxelFootprint:
    """The shape of one taxel: a raised pad on its module's face.

    Args:
        shape: ``"square"`` (side ``2 * half_size``, axes along the module frame) or ``"disc"``
            (radius ``half_size``).
        half_size: half the square's side, or the disc's radius (m).
        thickness: height of the pad above the module face (m).
    """

    shape: Literal["square", "disc"]
    half_size: float
    thickness: float = TAXEL_THICKNESS

    def gap(self, offset: np.ndarray) -> np.ndarray:
        """``(n,)`` in-plane distance (m) from a point to each pad's edge (0 on the pad).

        Args:
            offset: ``(n, 2)`` pad centres minus the point, in the module plane frame (m).
        """
        if self.shape == "square":
            excess = np.maximum(np.abs(offset) - self.half_size, 0.0)
            return np.linalg.norm(excess, axis=1)
        return np.maximum(np.linalg.norm(offset, axis=1) - self.half_size, 0.0)


#: The taxel footprint of each resolution.
FOOTPRINTS: dict[Resolution, TaxelFootprint] = {
    "low": TaxelFootprint(shape="square", half_size=LOWRES_HALF_SIZE),
    "high": TaxelFootprint(shape="disc", half_size=HIGHRES_RADIUS),
}


def _rot_z(angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(angle.shape + (3, 3))
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c, -s, s, c
    out[..., 2, 2] = 1.0
    return out


def _rot_y(angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(angle.shape + (3, 3))
    out[..., 0, 0], out[..., 0, 2], out[..., 2, 0], out[..., 2, 2] = c, s, -s, c
    out[..., 1, 1] = 1.0
    return out


def module_frames(normals: np.ndarray) -> np.ndarray:
    """``(n, 3, 3)`` rotation ``R_box`` of each module (columns: in-plane x, y and ~normal)."""
    normals = np.asarray(normals, dtype=np.float64)
    pitch = -np.arccos(np.clip(normals[:, 2], -1.0, 1.0))
    yaw = np.arctan2(normals[:, 0], -normals[:, 1]) + 1.57
    return _rot_z(yaw) @ _rot_y(pitch)


@dataclass(frozen=True, eq=False)
class SkinPart:
    """The taxels of one skin part, in its casing frame.

    Args:
        name: part name.
        link: the link carrying the casing.
        casing_offset: ``(3,)`` casing origin in the link frame (m).
        resolution: ``"low"`` or ``"high"``.
        positions: ``(n_taxels, 3)`` taxel centres in the casing frame (m).
        normals: ``(n_taxels, 3)`` outward unit normals.
        triangle: ``(n_taxels,)`` index of the module each taxel belongs to.
        pad: ``(n_taxels,)`` iCub pad id (-1 for low-res sensors).
        module_centres: ``(n_modules, 3)`` module centres in the casing frame (m).
        module_rotations: ``(n_modules, 3, 3)`` module frames ``R_box``.
        module_thetas: ``(n_modules,)`` in-plane rotation of each module's pad layout (rad).
        module_side: side length (m) of the equilateral module outline.
        footprint: the shape of every taxel of the part.
    """

    name: str
    link: str
    casing_offset: np.ndarray
    resolution: Resolution
    positions: np.ndarray
    normals: np.ndarray
    triangle: np.ndarray
    pad: np.ndarray
    module_centres: np.ndarray
    module_rotations: np.ndarray
    module_thetas: np.ndarray
    module_side: float
    footprint: TaxelFootprint

    @property
    def n_taxels(self) -> int:
        """Number of taxels."""
        return int(self.positions.shape[0])

    @property
    def n_modules(self) -> int:
        """Number of triangle modules."""
        return int(self.module_centres.shape[0])

    @property
    def ids(self) -> np.ndarray:
        """``(n_taxels,)`` taxel ids: 0-based indices within the part."""
        return np.arange(self.n_taxels)

    def positions_in_link(self) -> np.ndarray:
        """``(n_taxels, 3)`` taxel centres in the parent link frame (m)."""
        return self.positions + self.casing_offset

    def positions_in_world(self, link_pos: np.ndarray, link_rot: np.ndarray) -> np.ndarray:
        """``(n_taxels, 3)`` taxel centres in the world, given the link pose (pos ``(3,)``, rot ``(3, 3)``)."""
        return self.positions_in_link() @ np.asarray(link_rot).T + np.asarray(link_pos)

    def normals_in_world(self, link_rot: np.ndarray) -> np.ndarray:
        """``(n_taxels, 3)`` taxel normals in the world, given the link rotation ``(3, 3)``."""
        return self.normals @ np.asarray(link_rot).T

    def pad_plane_coordinates(self) -> np.ndarray:
        """``(n_taxels, 2)`` taxel centres in their module's plane frame (m)."""
        rel = self.positions - self.module_centres[self.triangle]
        return np.einsum("nji,nj->ni", self.module_rotations[self.triangle], rel)[:, :2]

    def module_outline(self) -> np.ndarray:
        """``(n_modules, 3, 3)`` corners of each module's equilateral outline, casing frame (m)."""
        circumradius = self.module_side / np.sqrt(3.0)
        # Corners in the pad frame lie in the directions of pads 9, 1 and 5 (90, -30, 210 degrees).
        angles = np.deg2rad([90.0, -30.0, 210.0])
        d = circumradius * np.stack([np.cos(angles), np.sin(angles)], axis=1)  # (3, 2) pad frame
        corners = []
        for c, rot, theta in zip(
            self.module_centres, self.module_rotations, self.module_thetas, strict=True
        ):
            q = _rot2d(-theta) @ d.T  # (2, 3)
            local = np.stack([q[1], q[0], np.zeros(3)], axis=0)  # x/y swap as the pads
            corners.append(c + (rot @ local).T)
        return np.array(corners)


def _rot2d(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def _module_side(centres: np.ndarray) -> float:
    """Side of the equilateral modules from the tessellation: sqrt(3) x median nearest centre distance."""
    if len(centres) < 2:
        return 0.030
    d = np.linalg.norm(centres[:, None] - centres[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    return float(np.sqrt(3.0) * np.median(d.min(axis=1)))


def build_skin_part(spec: SkinMount, resolution: Resolution) -> SkinPart:
    """Generate the taxels of a skin part at the given resolution."""
    if resolution not in ("low", "high"):
        raise ValueError(
            f"The 'resolution' parameter must be one of ['low', 'high']. Got {resolution!r} instead."
        )
    centres = np.array([m.centre for m in spec.modules], dtype=np.float64)
    normals = np.array([m.normal for m in spec.modules], dtype=np.float64)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    thetas = np.array([m.theta for m in spec.modules], dtype=np.float64)
    rotations = module_frames(normals)
    n_mod = len(centres)
    if resolution == "low":
        positions = centres.copy()
        taxel_normals = normals.copy()
        triangle = np.arange(n_mod)
        pad = np.full(n_mod, -1)
    else:
        offsets = np.array([PAD_OFFSETS_MM[p] for p in PAD_ORDER]) / 1000.0  # (10, 2)
        c, s = np.cos(-thetas), np.sin(-thetas)
        # q = Rot2D(-theta) d_k for every module and pad: (n_mod, 10, 2)
        qx = c[:, None] * offsets[None, :, 0] - s[:, None] * offsets[None, :, 1]
        qy = s[:, None] * offsets[None, :, 0] + c[:, None] * offsets[None, :, 1]
        local = np.stack([qy, qx, np.zeros_like(qx)], axis=-1)  # (n_mod, 10, 3)
        positions = (centres[:, None, :] + np.einsum("mij,mkj->mki", rotations, local)).reshape(
            -1, 3
        )
        taxel_normals = np.repeat(normals, len(PAD_ORDER), axis=0)
        triangle = np.repeat(np.arange(n_mod), len(PAD_ORDER))
        pad = np.tile(np.array(PAD_ORDER), n_mod)
    for array in (positions, taxel_normals, triangle, pad, centres, rotations, thetas):
        array.setflags(write=False)
    offset = np.array(spec.casing_offset, dtype=np.float64)
    offset.setflags(write=False)
    return SkinPart(
        name=spec.name,
        link=spec.link,
        casing_offset=offset,
        resolution=resolution,
        positions=positions,
        normals=taxel_normals,
        triangle=triangle,
        pad=pad,
        module_centres=centres,
        module_rotations=rotations,
        module_thetas=thetas,
        module_side=_module_side(centres),
        footprint=FOOTPRINTS[resolution],
    )
