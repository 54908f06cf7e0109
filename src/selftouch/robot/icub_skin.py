"""The iCub's skin: every taxel of the chest, upper arms and forearms from the calibration figures.

The figures (``robot/data/icub_skin.csv``) are the iCub skin calibration files (robotology's
``positions/*.txt`` format: 768 rows per part, 12 per triangle module, pads 6 and 10 thermal and
zero) as shipped by pyCub in the frames of the iCub URDF links (sources, commit and licence in the
file's header and in docs/icub.md). This module reads them unchanged and derives what the files
do not hold:

- **triangles**: row ``index`` belongs to triangle ``index // 12`` and pad ``index % 12``; every
  triangle has the 10 tactile pads of the iCub module (``skin.layout.PAD_ORDER``), thermal pads
  dropped. Taxel ids are 0-based within the part, ordered by source row.
- **normals** (the files' normal columns are placeholders): per triangle, the normal of the plane
  fitted to its 10 taxels (least squares), oriented away from the part's axis (see below).
- **the part's axis** (:class:`PartFrame`): a line along the limb (arms, distal direction) or the
  vertical (chest), stated per part in the link frame, through the least-squares circle centre of
  the taxels' cross-section. Its *casing frame* has the Nao's conventions: for the chest x forward
  (out of the skin), y left, z up; for the arm parts x along the limb (distal), and the sleeve's
  seam (``v = +-pi R``) in the middle of the widest angular gap between taxels.
- **triangle modules** (for drawing and collision prisms): the centre is pad 3's position (the
  module centre of the iCub layout), the frame ``skin.layout.module_frames`` of the normal, the
  in-plane angle ``theta`` the least-squares rotation of the iCub pad layout onto the taxels (the
  files number the pads in the mirror image of ``skin.layout``'s numbering, see
  :func:`_pad_layout`); :attr:`IcubSkinPart.layout_residual` says how well the layout fits.
- **test taxels**: :data:`TEST_TAXEL_COUNT` triangle centres (pad 3) per part, chosen by
  farthest-point sampling of their projected ``(u, v)`` positions, starting from the one nearest the
  centroid (``skin.graph.farthest_point_subset``).

Everything here is NumPy: the skin does not need ``icub-models`` (the body does, see
``selftouch.robot.icub``).
"""

from __future__ import annotations

import csv
import functools
from dataclasses import dataclass
from importlib import resources

import numpy as np

from selftouch.skin.graph import farthest_point_subset, neighbour_graph
from selftouch.skin.layout import (
    FOOTPRINTS,
    PAD_OFFSETS_MM,
    PAD_ORDER,
    SkinPart,
    module_frames,
)
from selftouch.skin.projection import ProjectionConfig, project

__all__ = [
    "ICUB_PARTS",
    "PART_LINK",
    "PART_AXIS",
    "TEST_TAXEL_COUNT",
    "SkinFigures",
    "PartFrame",
    "part_frame",
    "IcubSkinPart",
    "skin_figures",
    "icub_skin_part",
    "TAXEL_COLUMNS",
    "taxel_table",
]

#: The iCub skin parts, in the order of the data file.
ICUB_PARTS: tuple[str, ...] = ("torso", "r_upper_arm", "l_upper_arm", "r_forearm", "l_forearm")
#: The URDF link whose frame the figures of each part are expressed in.
PART_LINK: dict[str, str] = {
    "torso": "chest",
    "r_upper_arm": "r_upper_arm",
    "l_upper_arm": "l_upper_arm",
    "r_forearm": "r_forearm",
    "l_forearm": "l_forearm",
}
_C15, _S15 = float(np.cos(np.pi / 12.0)), float(np.sin(np.pi / 12.0))
#: Each part's axis in its link frame: the vertical (chest) or the distal direction along the limb
#: (in the iCub V2 URDF the upper arm's link z points to the elbow; the forearm frames are rotated
#: 15 degrees about y from the pronosupination axis).
PART_AXIS: dict[str, tuple[float, float, float]] = {
    "torso": (0.0, 1.0, 0.0),
    "r_upper_arm": (0.0, 0.0, 1.0),
    "l_upper_arm": (0.0, 0.0, 1.0),
    "r_forearm": (-_C15, 0.0, _S15),
    "l_forearm": (_C15, 0.0, _S15),
}
#: The chest's forward (out of the skin) direction in the chest link frame.
_CHEST_FORWARD = np.array([0.0, 0.0, 1.0])
#: Number of test taxels per part (the Nao's torso grid has 25).
TEST_TAXEL_COUNT: int = 25
#: Pads per triangle module in the files (10 tactile + 2 thermal).
_ROWS_PER_TRIANGLE = 12


@dataclass(frozen=True, eq=False)
class SkinFigures:
    """The calibration figures of one part, as read from the data file.

    Args:
        part: skin part name.
        link: URDF link of the figures' frame.
        index: ``(n,)`` 0-based rows of the source file's ``[calibration]`` section.
        positions: ``(n, 3)`` taxel positions in the link frame (m).
    """

    part: str
    link: str
    index: np.ndarray
    positions: np.ndarray


@functools.cache
def _read_table() -> dict[str, SkinFigures]:
    text = resources.files("selftouch.robot").joinpath("data/icub_skin.csv").read_text("utf-8")
    rows = list(csv.DictReader(line for line in text.splitlines() if not line.startswith("#")))
    out: dict[str, SkinFigures] = {}
    for part in ICUB_PARTS:
        mine = [r for r in rows if r["part"] == part]
        index = np.array([int(r["index"]) for r in mine], dtype=np.int64)
        positions = np.array([[float(r[k]) for k in "xyz"] for r in mine], dtype=np.float64)
        for array in (index, positions):
            array.setflags(write=False)
        out[part] = SkinFigures(part, mine[0]["link"], index, positions)
    return out


def skin_figures(part: str) -> SkinFigures:
    """The calibration figures of skin part ``part`` (one of :data:`ICUB_PARTS`)."""
    _check_part(part)
    return _read_table()[part]


def _check_part(part: str) -> None:
    if part not in ICUB_PARTS:
        raise ValueError(
            f"The 'part' parameter must be one of {list(ICUB_PARTS)} for the iCub. "
            f"Got {part!r} instead."
        )


@dataclass(frozen=True, eq=False)
class PartFrame:
    """A part's casing frame in its link frame: ``p_casing = rotation @ (p_link - origin)``.

    Args:
        origin: ``(3,)`` a point on the part's axis (m, link frame).
        rotation: ``(3, 3)`` rows: the casing x, y, z axes in link coordinates.
        axis: ``(3,)`` unit vector of the part's axis (link frame): casing z for the chest, casing x
            for the arm parts.
        planar: whether the part is observed by a planar projection (the chest) or a sleeve.
        radius: mean distance of the taxels to the axis (m).
        min_radius: smallest distance of a taxel to the axis (m).
        extent: ``(2,)`` lowest and highest taxel coordinate along the axis (m, from ``origin``).
    """

    origin: np.ndarray
    rotation: np.ndarray
    axis: np.ndarray
    planar: bool
    radius: float
    min_radius: float
    extent: np.ndarray

    def to_casing(self, points: np.ndarray) -> np.ndarray:
        """``(n, 3)`` link-frame points in the casing frame."""
        return (np.atleast_2d(points) - self.origin) @ self.rotation.T


@dataclass(frozen=True, eq=False)
class IcubSkinPart:
    """An iCub skin part: its taxels (a :class:`~selftouch.skin.layout.SkinPart`) and what goes with it.

    Args:
        skin: the taxels, in the link frame (``casing_offset`` 0): ids, triangles, pads, normals,
            modules, at the ``"high"`` footprint (discs of 2.2 mm).
        source_index: ``(n,)`` the source file's row of each taxel.
        frame: the part's axis and casing frame.
        projection: the part's 2-D projection of casing-frame points.
        edges: ``(n_edges, 2)`` taxel neighbour graph (``skin.graph.neighbour_graph``).
        test_taxels: the test taxel ids (module docstring).
        layout_residual: ``(n_modules,)`` rms distance (m) of each triangle's taxels to the iCub pad
            layout placed by the fitted centre, normal and angle.
    """

    skin: SkinPart
    source_index: np.ndarray
    frame: PartFrame
    projection: ProjectionConfig
    edges: np.ndarray
    test_taxels: tuple[int, ...]
    layout_residual: np.ndarray

    def project(self, link_points: np.ndarray) -> np.ndarray:
        """``(n, 2)`` projection (m) of link-frame points."""
        return project(self.frame.to_casing(link_points), self.projection)

    def taxels_2d(self) -> np.ndarray:
        """``(n_taxels, 2)`` the projected taxel positions (m)."""
        return self.project(self.skin.positions)


def _circle_centre(points_2d: np.ndarray) -> np.ndarray:
    """Least-squares (Kasa) circle centre of 2-D points."""
    a = np.column_stack([2.0 * points_2d, np.ones(len(points_2d))])
    b = (points_2d**2).sum(axis=1)
    solution, *_ = np.linalg.lstsq(a, b, rcond=None)
    return solution[:2]


def _perpendicular_basis(axis: np.ndarray, hint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors ``(e1, e2)`` with ``(axis, e1, e2)`` right-handed, ``e1`` nearest ``hint``."""
    e1 = hint - (hint @ axis) * axis
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def part_frame(part: str, positions: np.ndarray) -> PartFrame:
    """The casing frame of ``part`` from its taxel positions (module docstring)."""
    axis = np.asarray(PART_AXIS[part], dtype=np.float64)
    axis /= np.linalg.norm(axis)
    hint = _CHEST_FORWARD if part == "torso" else np.array([1.0, 0.0, 0.0])
    if abs(hint @ axis) > 0.9:
        hint = np.array([0.0, 1.0, 0.0])
    e1, e2 = _perpendicular_basis(axis, hint)
    section = np.column_stack([positions @ e1, positions @ e2])
    c = _circle_centre(section)
    origin = c[0] * e1 + c[1] * e2
    rel = positions - origin
    along = rel @ axis
    radial = rel - np.outer(along, axis)
    rho = np.linalg.norm(radial, axis=1)
    if part == "torso":
        forward = _CHEST_FORWARD - (_CHEST_FORWARD @ axis) * axis
        forward /= np.linalg.norm(forward)
        rotation = np.stack([forward, np.cross(axis, forward), axis])
    else:
        # Seam (v = +-pi R, i.e. the casing +y direction) in the middle of the widest angular gap.
        phi = np.sort(np.arctan2(radial @ e2, radial @ e1))
        gaps = np.diff(np.concatenate([phi, phi[:1] + 2.0 * np.pi]))
        k = int(np.argmax(gaps))
        seam = phi[k] + gaps[k] / 2.0
        y = np.cos(seam) * e1 + np.sin(seam) * e2
        rotation = np.stack([axis, y, np.cross(axis, y)])
    extent = np.array([along.min(), along.max()])
    for array in (origin, rotation, axis, extent):
        array.setflags(write=False)
    return PartFrame(
        origin=origin,
        rotation=rotation,
        axis=axis,
        planar=part == "torso",
        radius=float(rho.mean()),
        min_radius=float(rho.min()),
        extent=extent,
    )


def _pad_layout() -> np.ndarray:
    """``(10, 2)`` pad offsets ``d_k`` of the iCub files' numbering (m): ``skin.layout``'s mirrored.

    Seen from outside, the files number the pads in the mirror image of the layout of
    ``skin.layout`` (pads 0/7, 1/5, 2/4 and 8/11 swap places); the pad positions as a set, and the
    module outline, are the same. Pad 11 sits at x = 3.267 mm (``skin.layout`` keeps the Nao
    simulator's typo 3.627).
    """
    offsets = {**PAD_OFFSETS_MM, 11: (3.267, 5.66)}
    return np.array([offsets[p] for p in PAD_ORDER]) / 1000.0 * np.array([-1.0, 1.0])


def _fit_theta(in_plane: np.ndarray) -> float:
    """In-plane angle theta whose pad layout ``[q_y, q_x]`` with ``q = Rot2D(-theta) d`` fits best."""
    d = _pad_layout()
    # Observed (a, b) = (q_y, q_x); so q = (b, a), and q = Rot2D(-theta) d: fit the 2-D rotation.
    q = np.column_stack([in_plane[:, 1], in_plane[:, 0]])
    h = d.T @ q
    angle = np.arctan2(h[0, 1] - h[1, 0], h[0, 0] + h[1, 1])  # rotation d -> q
    return float(-angle)


def _place(centre: np.ndarray, rotation: np.ndarray, theta: float) -> np.ndarray:
    """``(10, 3)`` pad positions of a module (as ``skin.layout.build_skin_part`` places them)."""
    d = _pad_layout()
    c, s = np.cos(-theta), np.sin(-theta)
    qx = c * d[:, 0] - s * d[:, 1]
    qy = s * d[:, 0] + c * d[:, 1]
    local = np.stack([qy, qx, np.zeros_like(qx)], axis=1)
    return centre + local @ rotation.T


@functools.cache
def icub_skin_part(part: str) -> IcubSkinPart:
    """The iCub skin part ``part`` (one of :data:`ICUB_PARTS`) built from the calibration figures."""
    figures = skin_figures(part)
    positions = figures.positions
    frame = part_frame(part, positions)
    source_triangle = figures.index // _ROWS_PER_TRIANGLE
    pad = figures.index % _ROWS_PER_TRIANGLE
    triangles = np.unique(source_triangle)
    triangle = np.searchsorted(triangles, source_triangle)
    n_mod = len(triangles)
    normals_mod = np.zeros((n_mod, 3))
    centres = np.zeros((n_mod, 3))
    for m in range(n_mod):
        sel = triangle == m
        pts = positions[sel]
        if sorted(pad[sel].tolist()) != sorted(PAD_ORDER):
            raise ValueError(f"iCub skin {part}: triangle {triangles[m]} lacks pads.")
        _, _, vt = np.linalg.svd(pts - pts.mean(axis=0))
        n = vt[2]
        rel = pts.mean(axis=0) - frame.origin
        outward = rel - (rel @ frame.axis) * frame.axis
        normals_mod[m] = n if n @ outward > 0 else -n
        centres[m] = pts[pad[sel] == 3][0]
    rotations = module_frames(normals_mod)
    thetas = np.zeros(n_mod)
    residual = np.zeros(n_mod)
    for m in range(n_mod):
        sel = np.flatnonzero(triangle == m)
        order = sel[np.argsort([PAD_ORDER.index(int(p)) for p in pad[sel]])]
        in_plane = (positions[order] - centres[m]) @ rotations[m]
        thetas[m] = _fit_theta(in_plane[:, :2])
        placed = _place(centres[m], rotations[m], thetas[m])
        residual[m] = float(np.sqrt(np.mean(np.sum((placed - positions[order]) ** 2, axis=1))))
    normals = normals_mod[triangle]
    d = np.linalg.norm(centres[:, None] - centres[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    side = float(np.sqrt(3.0) * np.median(d.min(axis=1)))
    offset = np.zeros(3)
    for array in (positions, normals, triangle, pad, centres, rotations, thetas, offset, residual):
        array.setflags(write=False)
    skin = SkinPart(
        name=part,
        link=figures.link,
        casing_offset=offset,
        resolution="high",
        positions=positions,
        normals=normals,
        triangle=triangle,
        pad=pad,
        module_centres=centres,
        module_rotations=rotations,
        module_thetas=thetas,
        module_side=side,
        footprint=FOOTPRINTS["high"],
    )
    if frame.planar:
        projection = ProjectionConfig(kind="planar")
    else:
        projection = ProjectionConfig(kind="sleeve", radius=round(frame.radius, 4))
    centre_ids = np.flatnonzero(pad == 3)
    casing = frame.to_casing(positions)
    chosen = farthest_point_subset(
        project(casing[centre_ids], projection), min(TEST_TAXEL_COUNT, len(centre_ids))
    )
    return IcubSkinPart(
        skin=skin,
        source_index=figures.index,
        frame=frame,
        projection=projection,
        edges=neighbour_graph(positions),
        test_taxels=tuple(sorted(int(centre_ids[i]) for i in chosen)),
        layout_residual=residual,
    )


#: Columns of the taxel table (as ``selftouch skin`` prints for the Nao).
TAXEL_COLUMNS: tuple[str, ...] = ("id", "triangle", "x", "y", "z", "nx", "ny", "nz", "u", "v")


def taxel_table(part: str) -> list[dict[str, float | int]]:
    """The taxel table of ``part``: one record per taxel, link-frame position (m), normal, ``(u, v)`` (m)."""
    p = icub_skin_part(part)
    uv = p.taxels_2d()
    s = p.skin
    return [
        {
            "id": int(i),
            "triangle": int(s.triangle[i]),
            "x": float(s.positions[i, 0]),
            "y": float(s.positions[i, 1]),
            "z": float(s.positions[i, 2]),
            "nx": float(s.normals[i, 0]),
            "ny": float(s.normals[i, 1]),
            "nz": float(s.normals[i, 2]),
            "u": float(uv[i, 0]),
            "v": float(uv[i, 1]),
        }
        for i in range(s.n_taxels)
    ]
