"""Headless pictures of the body with its skin (set ``MUJOCO_GL=egl`` on a machine without a screen).

:class:`SkinView` is the one place that turns a :class:`~selftouch.simulation.body.Body` into
pictures: a copy of its model with visible taxels, the arms drawn see-through (so the pen tip on
the skin stays in sight), a camera framing the target part, per-taxel colours and rings of dots
around chosen taxels (the pen tip covers the taxel it touches, so the ring marks it from outside).
Taxel colours (:data:`TAXEL_COLOURS`) are the roles of :mod:`selftouch.palette`: idle pale sand,
other activated taxels orange, the touched taxel green, a goal taxel blue; every marked taxel is
drawn opaque (also on the see-through arms) and enlarged, the touched one most, and ringed.
:class:`~selftouch.simulation.overlay.Overlay` puts the caption and a colour legend inside the
requested picture size. ``show`` (:func:`selftouch.viewer.show.render_outcome`), ``replay``
(``selftouch.viewer.video``) and the Gymnasium env's ``render()`` (``selftouch.gym.scene``) draw
with it; it stays below them all (the gym env is a lower layer than the viewer). The cameras are
the robot's (:func:`selftouch.robot.nao.camera_view`).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import TracebackType
from typing import Any

import mujoco
import numpy as np

from selftouch import palette
from selftouch.robot.nao import camera_view
from selftouch.simulation.body import Body, ReachOutcome
from selftouch.simulation.contacts import geom_roles
from selftouch.simulation.model import build_model, taxel_geom_name

__all__ = ["Ring", "SkinView", "TAXEL_COLOURS", "add_ring_geoms", "visual_model"]

#: RGBA of the taxel states (the roles of :mod:`selftouch.palette`).
TAXEL_COLOURS: dict[str, tuple[float, float, float, float]] = {
    "idle": palette.RGBA["idle"],
    "active": palette.RGBA["activated"],
    "touched": palette.RGBA["touched"],
    "goal": palette.RGBA["goal"],
}


def visual_model(body: Body) -> mujoco.MjModel:
    """A copy of ``body``'s MuJoCo model with a visible, non-colliding geom per taxel."""
    options = dataclasses.replace(body.model_options, taxel_visuals=True, prune=False)
    return build_model(body.robot, options)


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


def add_ring_geoms(
    scene: mujoco.MjvScene,
    centre: np.ndarray,
    normal: np.ndarray,
    ring: Ring,
    emission: float = 0.8,
) -> None:
    """Add ``ring``'s 16 glowing dots to ``scene``, around ``centre`` (m, world) across ``normal``."""
    side = np.cross(normal, [0.0, 0.0, 1.0] if abs(normal[2]) < 0.9 else [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    up = np.cross(normal, side)
    for angle in np.linspace(0.0, 2 * np.pi, 16, endpoint=False):
        if scene.ngeom >= scene.maxgeom:
            return
        pos = centre + 0.002 * normal + ring.radius * (np.cos(angle) * side + np.sin(angle) * up)
        geom = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(
            geom,
            int(mujoco.mjtGeom.mjGEOM_SPHERE),
            np.array([0.0025, 0.0, 0.0]),
            pos,
            np.eye(3).ravel(),
            np.asarray(ring.rgba, dtype=np.float32),
        )
        geom.emission = emission
        scene.ngeom += 1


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
        track: move the camera with the link that carries ``part`` (the view is the one at the
            zero posture, carried along by the link's motion): the part stays in view whatever
            the head or arm does.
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
        track: bool = False,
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
        view = {**camera_view(part), **(view or {})}
        self.camera.lookat[:] = view["lookat"]
        self.camera.distance = view["distance"]
        self.camera.azimuth = view["azimuth"]
        self.camera.elevation = view["elevation"]
        self._track: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        if track and part in body.skin:
            az, el = np.radians(view["azimuth"]), np.radians(view["elevation"])
            forward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
            pos, rot = body.link_pose(part, np.zeros(body.n_joints))
            offset = rot.T @ (np.asarray(view["lookat"], dtype=float) - pos)
            self._track = (offset, rot.T @ forward, pos, rot)
            self._track_part = part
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
        roles = geom_roles(body.robot)  # the full body's, also where the physics model is pruned
        limb = {name: group for name, (_, group) in roles.items()}
        role = {name: kind for name, (kind, _) in roles.items()}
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
        enlarge: Mapping[str, Sequence[int] | Mapping[int, float]] | None = None,
        scale: float = 1.6,
        opaque: Mapping[str, Sequence[int]] | None = None,
    ) -> None:
        """Colour the taxels: ``colours[part]`` is ``(n_taxels, 4)`` RGBA; others get ``default``.

        ``enlarge[part]`` lists taxels drawn ``scale`` times larger in the skin's plane (a mapping
        of taxel to its own factor is allowed too). Arm skin keeps its see-through alpha, except
        the taxels listed in ``opaque[part]``.
        """
        colours = colours or {}
        enlarge = enlarge or {}
        opaque = opaque or {}
        for part, geoms in self._taxel_geoms.items():
            rgba = np.asarray(colours.get(part, np.tile(default, (len(geoms), 1))), dtype=float)
            if rgba.shape != (len(geoms), 4):
                raise ValueError(f"colours[{part!r}] must have shape ({len(geoms)}, 4).")
            self.model.geom_rgba[geoms] = rgba
            self.model.geom_rgba[geoms, 3] = np.minimum(self._alpha[geoms], rgba[:, 3])
            shown = np.asarray(list(opaque.get(part, ())), dtype=int)
            self.model.geom_rgba[geoms[shown], 3] = rgba[shown, 3]
            self.model.geom_size[geoms] = self._taxel_size[geoms]
            marked = enlarge.get(part, ())
            factors = marked if isinstance(marked, Mapping) else dict.fromkeys(marked, scale)
            for i, factor in factors.items():
                gid = geoms[i]
                in_plane = 2 if self.model.geom_type[gid] == mujoco.mjtGeom.mjGEOM_BOX else 1
                self.model.geom_size[gid, :in_plane] = factor * self._taxel_size[gid, :in_plane]

    def highlight(
        self,
        *,
        activated: Mapping[str, Sequence[int]] | None = None,
        touched: tuple[str, int] | None = None,
        goal: tuple[str, int] | None = None,
        scale: float = 1.6,
    ) -> list[Ring]:
        """Paint taxels by state (:data:`TAXEL_COLOURS`); the rings that mark the touched taxel.

        ``activated[part]`` lists taxels drawn orange, ``sqrt(scale)`` times larger; ``touched``
        and ``goal`` are ``(part, taxel)`` drawn green and blue, ``scale`` times larger (green over
        blue when they are the same). Every marked taxel is opaque, also on a see-through arm.
        """
        activated = activated or {}
        colours = {}
        enlarge: dict[str, dict[int, float]] = {}
        for part, geoms in self._taxel_geoms.items():
            colours[part] = np.tile(TAXEL_COLOURS["idle"], (len(geoms), 1))
            active = [int(i) for i in activated.get(part, ())]
            colours[part][np.asarray(active, dtype=int)] = TAXEL_COLOURS["active"]
            if active:
                enlarge[part] = dict.fromkeys(active, float(np.sqrt(scale)))
        for state, mark in (("goal", goal), ("touched", touched)):  # touched drawn over the goal
            if mark is not None and mark[0] in colours:
                colours[mark[0]][mark[1]] = TAXEL_COLOURS[state]
                enlarge.setdefault(mark[0], {})[mark[1]] = scale
        opaque = {part: list(marks) for part, marks in enlarge.items()}
        self.paint(colours, enlarge=enlarge, scale=scale, opaque=opaque)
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
        if self._track is not None:
            offset, forward, _, _ = self._track
            pos, rot = self.body.link_pose(self._track_part, self._q)
            f = rot @ forward
            self.camera.lookat[:] = pos + rot @ offset
            self.camera.azimuth = float(np.degrees(np.arctan2(f[1], f[0])))
            self.camera.elevation = float(np.degrees(np.arcsin(np.clip(f[2], -1.0, 1.0))))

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

    def render_closeup(
        self,
        part: str,
        taxel: int,
        *,
        width: int,
        height: int,
        distance: float = 0.06,
        rings: Sequence[Ring] = (),
    ) -> np.ndarray:
        """A close-up of a taxel seen along its normal, the arms hidden: what the pen covers."""
        centre = self.body.taxel_world_positions(part, self._q)[taxel]
        normal = self.body.taxel_world_normals(part, self._q)[taxel]
        arms = self._arm_geoms()
        alpha = self.model.geom_rgba[arms, 3].copy()
        saved = (self.camera.lookat.copy(), self.camera.distance, self.camera.azimuth)
        elevation = self.camera.elevation
        self.model.geom_rgba[arms, 3] = 0.0
        light = self.model.vis.headlight  # face-on: softer light, or colours wash out to white
        lit = (light.ambient.copy(), light.diffuse.copy(), light.specular.copy())
        lamps = (self.model.light_diffuse.copy(), self.model.light_specular.copy())
        light.ambient[:], light.diffuse[:], light.specular[:] = 0.35, 0.25, 0.0
        self.model.light_diffuse[:] *= 0.35
        self.model.light_specular[:] = 0.0
        self.camera.lookat[:] = centre
        self.camera.distance = distance
        self.camera.azimuth = float(np.degrees(np.arctan2(-normal[1], -normal[0])))
        self.camera.elevation = float(np.degrees(np.arcsin(np.clip(-normal[2], -1.0, 1.0))))
        try:
            return self.render(rings, width=width, height=height)
        finally:
            self.model.geom_rgba[arms, 3] = alpha
            light.ambient[:], light.diffuse[:], light.specular[:] = lit
            self.model.light_diffuse[:], self.model.light_specular[:] = lamps
            self.camera.lookat[:], self.camera.distance, self.camera.azimuth = saved
            self.camera.elevation = elevation

    def _arm_geoms(self) -> np.ndarray:
        """Ids of every geom the arms carry (links, skin, taxels, pens) in the visual model."""
        body = self.body
        arms = set(body.robot.arm_groups)
        arm_parts = [spec.name for spec in body.robot.skin if spec.group in arms]
        ids = {int(g) for p in arm_parts for g in self._taxel_geoms[p]}
        names = {name for name, (_, group) in geom_roles(body.robot).items() if group in arms}
        ids |= {g for g in range(self.model.ngeom) if self.model.geom(g).name in names}
        return np.array(sorted(ids), dtype=int)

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
        add_ring_geoms(scene, centre, normal, ring)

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
