"""Headless pictures of the body with its skin (set ``MUJOCO_GL=egl`` on a machine without a screen).

:class:`SkinView` is the one place that turns a :class:`~selftouch.simulation.body.Body` into
pictures: a copy of its model with visible taxels, the arms drawn see-through (so the pen tip on
the skin stays in sight), a camera framing the target part, per-taxel colours and rings of dots
around chosen taxels (the pen tip covers the taxel it touches, so the ring marks it from outside).
Taxel colours (:data:`TAXEL_COLOURS`): idle yellow, activated red, the touched taxel green,
enlarged and ringed, a goal taxel blue and enlarged. ``show`` (:func:`render_outcome`), ``replay``
(``simulation.replay``) and the Gymnasium env's ``render()`` (``selftouch.gym.scene``) draw with it.
"""

from __future__ import annotations

import dataclasses
import os
import textwrap
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

import mujoco
import numpy as np

from selftouch.atomic import atomic_file
from selftouch.simulation.body import Body, ReachOutcome
from selftouch.simulation.model import build_model, taxel_geom_name

__all__ = ["Ring", "SkinView", "TAXEL_COLOURS", "render_outcome", "visual_model", "camera_view"]

#: RGBA of the taxel states.
TAXEL_COLOURS: dict[str, tuple[float, float, float, float]] = {
    "idle": (0.93, 0.80, 0.25, 1.0),
    "active": (0.85, 0.10, 0.10, 1.0),
    "touched": (0.10, 0.75, 0.20, 1.0),
    "goal": (0.15, 0.35, 0.95, 1.0),
}
_VIEWS = {
    "torso": {"lookat": (0.06, 0.0, 0.07), "distance": 0.45, "azimuth": 195.0, "elevation": -12.0},
    "head": {"lookat": (0.05, 0.0, 0.17), "distance": 0.38, "azimuth": 160.0, "elevation": -8.0},
    "r_wrist": {
        "lookat": (0.12, 0.0, 0.06),
        "distance": 0.55,
        "azimuth": 210.0,
        "elevation": -25.0,
    },
    "l_wrist": {
        "lookat": (0.12, 0.0, 0.06),
        "distance": 0.55,
        "azimuth": 150.0,
        "elevation": -25.0,
    },
}


def visual_model(body: Body) -> mujoco.MjModel:
    """A copy of ``body``'s MuJoCo model with a visible, non-colliding geom per taxel."""
    options = dataclasses.replace(body.model_options, taxel_visuals=True)
    return build_model(body.robot, options)


def camera_view(part: str) -> dict[str, Any]:
    """The camera preset framing a skin part: ``lookat`` (m), ``distance`` (m), angles (deg)."""
    return dict(_VIEWS.get(part, _VIEWS["torso"]))


@dataclass(frozen=True)
class Ring:
    """A ring of glowing dots drawn around a taxel, outside the pen tip's silhouette.

    Args:
        part: the skin part.
        taxel: the taxel index.
        rgba: ``(4,)`` colour in [0, 1].
        radius: ring radius in m.
    """

    part: str
    taxel: int
    rgba: tuple[float, float, float, float]
    radius: float = 0.015


class SkinView:
    """Offscreen pictures of ``body``: one renderer reused for every frame (close it, or use ``with``).

    Args:
        body: the simulated body (its joints, skin and geometry roles).
        part: the skin part the camera frames (``torso``, ``head``, ``r_wrist``, ``l_wrist``).
        width: picture width in pixels (at most 1600, the model's offscreen buffer); ``render``
            can ask for another size.
        height: picture height in pixels (at most 1200).
        fast: draw without shadows, without multisampling and with coarser round geoms (5-10x
            faster with software OpenGL; for video frames).
        arm_alpha: opacity of the arms' links (the arms are drawn see-through).
        arm_skin_alpha: opacity of the skin the arms carry (modules, casings, taxels).
        pen_alpha: opacity of the pens and their tips.
        view: the camera (``lookat`` (3,) m, ``distance`` m, ``azimuth`` and ``elevation`` in
            degrees); default: a preset framing ``part``.
    """

    def __init__(
        self,
        body: Body,
        *,
        part: str = "torso",
        width: int = 1200,
        height: int = 900,
        fast: bool = False,
        arm_alpha: float = 0.2,
        arm_skin_alpha: float = 0.2,
        pen_alpha: float = 0.45,
        view: Mapping[str, Any] | None = None,
    ) -> None:
        os.environ.setdefault("MUJOCO_GL", "egl")
        self.body = body
        self.model = visual_model(body)
        if fast:
            self.model.vis.quality.offsamples = 0
            self.model.vis.quality.numslices = 8  # round geoms: 8 facets, not 28
        self._check_size(width, height)
        self.width, self.height, self._fast = width, height, fast
        self.data = mujoco.MjData(self.model)
        self._qadr = np.array(
            [self.model.jnt_qposadr[self.model.joint(n).id] for n in body.joint_names], dtype=int
        )
        self._q = np.zeros(body.n_joints)
        self._taxel_geoms = {
            name: np.array(
                [self.model.geom(taxel_geom_name(name, i)).id for i in range(skin.n_taxels)],
                dtype=int,
            )
            for name, skin in body.skin.items()
        }
        self._taxel_size = self.model.geom_size.copy()
        self._see_through_arms(arm_alpha, arm_skin_alpha, pen_alpha)
        self._alpha = self.model.geom_rgba[:, 3].copy()
        self.paint()
        self.camera = mujoco.MjvCamera()
        view = {**_VIEWS.get(part, _VIEWS["torso"]), **(view or {})}
        self.camera.lookat[:] = view["lookat"]
        self.camera.distance = view["distance"]
        self.camera.azimuth = view["azimuth"]
        self.camera.elevation = view["elevation"]
        self._renderer: mujoco.Renderer | None = None  # made on the first render, at its size
        self.pose(self._q)

    def _check_size(self, width: int, height: int) -> None:
        global_ = self.model.vis.global_
        if not (0 < width <= global_.offwidth and 0 < height <= global_.offheight):
            raise ValueError(
                f"The picture size must be within 1..{global_.offwidth} x 1..{global_.offheight} "
                f"pixels. Got {width} x {height} instead."
            )

    def _see_through_arms(self, link: float, skin: float, pen: float) -> None:
        """Draw the arms see-through: their links, the skin they carry, their pens."""
        body = self.body
        arms = set(body.robot.arm_groups)
        arm_parts = [spec.name for spec in body.robot.skin if spec.group in arms]
        arm_taxels = {int(g) for p in arm_parts for g in self._taxel_geoms[p]}
        limb = {body.model.geom(g).name: body.contacts.limb[g] for g in range(body.model.ngeom)}
        role = {body.model.geom(g).name: body.contacts.role[g] for g in range(body.model.ngeom)}
        for gid in range(self.model.ngeom):
            name = self.model.geom(gid).name
            if gid in arm_taxels:
                self.model.geom_rgba[gid, 3] = skin
            elif limb.get(name) in arms:
                kind = role.get(name)
                alpha = (
                    pen if kind in ("pen", "tip") else skin if kind in ("skin", "casing") else link
                )
                self.model.geom_rgba[gid, 3] = alpha

    def paint(
        self,
        colours: dict[str, np.ndarray] | None = None,
        *,
        default: Sequence[float] = TAXEL_COLOURS["idle"],
        enlarge: Mapping[str, Sequence[int]] | None = None,
        scale: float = 1.6,
    ) -> None:
        """Colour the taxels: ``colours[part]`` is ``(n_taxels, 4)`` RGBA; others get ``default``.

        ``enlarge[part]`` lists taxels drawn ``scale`` times larger in the skin's plane. Arm skin
        keeps its see-through alpha.
        """
        colours = colours or {}
        enlarge = enlarge or {}
        for part, geoms in self._taxel_geoms.items():
            rgba = np.asarray(colours.get(part, np.tile(default, (len(geoms), 1))), dtype=float)
            if rgba.shape != (len(geoms), 4):
                raise ValueError(f"colours[{part!r}] must have shape ({len(geoms)}, 4).")
            self.model.geom_rgba[geoms] = rgba
            self.model.geom_rgba[geoms, 3] = np.minimum(self._alpha[geoms], rgba[:, 3])
            self.model.geom_size[geoms] = self._taxel_size[geoms]
            for i in enlarge.get(part, ()):
                gid = geoms[i]
                in_plane = 2 if self.model.geom_type[gid] == mujoco.mjtGeom.mjGEOM_BOX else 1
                self.model.geom_size[gid, :in_plane] = scale * self._taxel_size[gid, :in_plane]

    def highlight(
        self,
        *,
        activated: Mapping[str, Sequence[int]] | None = None,
        touched: tuple[str, int] | None = None,
        goal: tuple[str, int] | None = None,
        scale: float = 1.6,
    ) -> list[Ring]:
        """Paint taxels by state (:data:`TAXEL_COLOURS`); the rings that mark the touched taxel.

        ``activated[part]`` lists taxels drawn red; ``touched`` and ``goal`` are ``(part, taxel)``
        drawn green and blue, ``scale`` times larger (green over blue when they are the same).
        """
        activated = activated or {}
        colours = {}
        for part, geoms in self._taxel_geoms.items():
            colours[part] = np.tile(TAXEL_COLOURS["idle"], (len(geoms), 1))
            colours[part][np.asarray(list(activated.get(part, ())), dtype=int)] = TAXEL_COLOURS[
                "active"
            ]
        enlarge: dict[str, list[int]] = {}
        for state, mark in (("goal", goal), ("touched", touched)):  # touched drawn over the goal
            if mark is not None and mark[0] in colours:
                colours[mark[0]][mark[1]] = TAXEL_COLOURS[state]
                enlarge.setdefault(mark[0], []).append(mark[1])
        self.paint(colours, enlarge=enlarge, scale=scale)
        if touched is None or touched[0] not in colours:
            return []
        return [Ring(touched[0], touched[1], TAXEL_COLOURS["touched"])]

    def show_outcome(
        self, outcome: ReachOutcome, *, goal: tuple[str, int] | None = None, scale: float = 1.6
    ) -> list[Ring]:
        """Pose at a movement's final posture, its taxels highlighted; the rings to draw."""
        self.pose(outcome.final_q)
        touched = None
        if outcome.part is not None and outcome.taxel is not None:
            touched = (outcome.part, outcome.taxel)
        return self.highlight(activated=outcome.activated, touched=touched, goal=goal, scale=scale)

    def pose(self, q: np.ndarray) -> None:
        """Put the body in posture ``q`` (rad, ``(n_joints,)`` in ``body.joint_names`` order)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.body.n_joints,):
            raise ValueError(
                f"A posture must have shape ({self.body.n_joints},) for joints "
                f"{list(self.body.joint_names)}; got shape {q.shape}."
            )
        self._q = q.copy()
        self.data.qpos[:] = 0.0
        self.data.qpos[self._qadr] = self._q
        mujoco.mj_forward(self.model, self.data)

    def render(
        self, rings: Sequence[Ring] = (), *, width: int | None = None, height: int | None = None
    ) -> np.ndarray:
        """``(height, width, 3)`` uint8 picture of the current posture, with ``rings`` drawn.

        ``width`` and ``height`` (pixels) default to the view's.
        """
        width = self.width if width is None else width
        height = self.height if height is None else height
        renderer = self._renderer
        if renderer is None or (renderer.width, renderer.height) != (width, height):
            self._check_size(width, height)
            if renderer is not None:
                renderer.close()
            renderer = self._renderer = mujoco.Renderer(self.model, height=height, width=width)
            if self._fast:
                renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        renderer.update_scene(self.data, camera=self.camera)
        for ring in rings:
            self._add_ring(renderer.scene, ring)
        return renderer.render()

    def launch_viewer(self) -> Any:
        """An interactive passive viewer on this view (needs a display); call ``.sync()`` per frame."""
        import mujoco.viewer

        handle = mujoco.viewer.launch_passive(
            self.model, self.data, show_left_ui=False, show_right_ui=False
        )
        with handle.lock():
            handle.cam.lookat[:] = self.camera.lookat
            handle.cam.distance = self.camera.distance
            handle.cam.azimuth = self.camera.azimuth
            handle.cam.elevation = self.camera.elevation
        return handle

    def _add_ring(self, scene: mujoco.MjvScene, ring: Ring) -> None:
        centre = self.body.taxel_world_positions(ring.part, self._q)[ring.taxel]
        normal = self.body.taxel_world_normals(ring.part, self._q)[ring.taxel]
        side = np.cross(normal, [0.0, 0.0, 1.0] if abs(normal[2]) < 0.9 else [1.0, 0.0, 0.0])
        side /= np.linalg.norm(side)
        up = np.cross(normal, side)
        for angle in np.linspace(0.0, 2 * np.pi, 16, endpoint=False):
            if scene.ngeom >= scene.maxgeom:
                return
            pos = (
                centre + 0.002 * normal + ring.radius * (np.cos(angle) * side + np.sin(angle) * up)
            )
            geom = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(
                geom,
                int(mujoco.mjtGeom.mjGEOM_SPHERE),
                np.array([0.0025, 0.0, 0.0]),
                pos,
                np.eye(3).ravel(),
                np.asarray(ring.rgba, dtype=np.float32),
            )
            geom.emission = 0.8
            scene.ngeom += 1

    def close(self) -> None:
        """Free the renderer's OpenGL context."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> SkinView:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close()


def render_outcome(
    body: Body,
    outcome: ReachOutcome,
    path: str | Path,
    *,
    part: str = "torso",
    width: int = 1200,
    height: int = 900,
) -> Path:
    """Render ``body`` at the outcome's final posture, activated taxels highlighted, to a PNG file."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    with SkinView(body, part=part, width=width, height=height) as view:
        pixels = view.render(view.show_outcome(outcome))
    if outcome.touched:
        title = (
            f"{outcome.mode} reach: touched {outcome.part} taxel {outcome.taxel} with the "
            f"{outcome.contact_geom}; {sum(len(v) for v in outcome.activated.values())} taxels "
            f"activated (green, ringed: the reported taxel, red: the other activated ones)"
        )
    else:
        title = f"{outcome.mode} reach: no taxel touched"
    lines = textwrap.wrap(title, width=max(30, int(width / 200 * 72 / 3.9)))
    header = 12 + 30 * len(lines)  # pixels above the picture
    figure = Figure(figsize=(width / 200, (height + header) / 200), dpi=200)
    axes = figure.add_axes((0, 0, 1, height / (height + header)))
    axes.imshow(pixels)
    axes.set_axis_off()
    figure.text(0.5, 1 - 6 / (height + header), "\n".join(lines), ha="center", va="top", fontsize=7)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path) as handle:  # unique temporary name, never through a link
        figure.savefig(handle, dpi=200, format=path.suffix.lstrip(".").lower() or "png")
    return path
