"""Headless pictures of the iCub with its skin and the touched taxel (``MUJOCO_GL=egl``).

The Nao's :class:`~selftouch.simulation.render.SkinView` builds its picture model from the Nao's
robot description, so the iCub gets its own small picture function with the same taxel colours
(:data:`~selftouch.simulation.render.TAXEL_COLOURS`) and the same caption-and-legend frame
(:class:`~selftouch.simulation.render.Overlay`): :func:`render_icub_outcome` draws a movement's
final posture, the part's skin pale, the activated taxels orange and the touched one green
(enlarged), the right arm and hand see-through so the contact stays in sight.
:class:`IcubView` draws the frames of ``selftouch replay``'s videos (``viewer.video``) with the
same model, the same see-through arm and the same cameras, one renderer for every frame.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import mujoco
import numpy as np

from selftouch import palette
from selftouch.atomic import atomic_file
from selftouch.robot.icub import HAND_LINK
from selftouch.simulation.contacts import ReachOutcome
from selftouch.simulation.icub_model import build_icub_spec
from selftouch.simulation.icub_task import IcubSimBody
from selftouch.simulation.model import taxel_geom_name
from selftouch.simulation.overlay import Overlay
from selftouch.simulation.render import TAXEL_COLOURS, Ring, add_ring_geoms

__all__ = [
    "ICUB_VIEWS",
    "ICUB_VIDEO_VIEWS",
    "IcubView",
    "aim_camera",
    "icub_visual_model",
    "render_icub_outcome",
]

#: Camera presets per skin part: ``lookat`` (m, world), ``distance`` (m), angles (deg).
ICUB_VIEWS: dict[str, dict[str, object]] = {
    "torso": {"lookat": (0.04, 0.0, 0.13), "distance": 0.5, "azimuth": 200.0, "elevation": -8.0},
    "l_forearm": {
        "lookat": (0.12, 0.05, 0.10),
        "distance": 0.62,
        "azimuth": 215.0,
        "elevation": -30.0,
    },
}
#: The cameras of :class:`IcubView` (videos), closer than :data:`ICUB_VIEWS`: the chest and the
#: approaching right arm; the left forearm held out, seen from the right hand's side and a little
#: below, where the hand touches it (the reachable taxels face down and to the robot's right).
ICUB_VIDEO_VIEWS: dict[str, dict[str, object]] = {
    "torso": {"lookat": (0.04, -0.02, 0.12), "distance": 0.42, "azimuth": 200.0, "elevation": -8.0},
    "l_forearm": {
        "lookat": (0.22, 0.13, 0.10),
        "distance": 0.45,
        "azimuth": 160.0,
        "elevation": 15.0,
    },
}
#: The rings' glow in :class:`IcubView`: the Nao's 0.8 washes the iCub's front-lit rings out to one
#: cyan (the target's blue and the touch's green then look alike).
_RING_EMISSION = 0.3
_LABELS = {
    "touched": "reported (touched) taxel",
    "activated": "other activated taxels",
    "idle": "taxels",
}


def icub_visual_model(body: IcubSimBody) -> mujoco.MjModel:
    """A copy of ``body``'s model with a visible, non-colliding geom per taxel."""
    options = dataclasses.replace(body.model_options, taxel_visuals=True)
    spec = build_icub_spec(body.icub, options)  # type: ignore[arg-type]
    spec.add_texture(  # a light background
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[1.0, 1.0, 1.0],
        rgb2=[0.86, 0.88, 0.9],
        width=64,
        height=64,
    )
    return spec.compile()


def _taxel_geoms(model: mujoco.MjModel, body: IcubSimBody) -> dict[str, np.ndarray]:
    """The geom ids of every skin part's taxels in a visual model, in taxel order."""
    return {
        name: np.array([model.geom(taxel_geom_name(name, i)).id for i in range(s.n_taxels)])
        for name, s in body.skin.items()
    }


def _see_through_right_arm(
    model: mujoco.MjModel, body: IcubSimBody, arm_alpha: float, hand_alpha: float
) -> None:
    """Draw the right arm's geoms at most ``arm_alpha`` opaque, its hand ``hand_alpha``."""
    for gid in range(model.ngeom):
        b = int(model.geom_bodyid[gid])
        name = model.body(b).name
        while name not in body.icub.links and b > 0:
            b = int(model.body_parentid[b])
            name = model.body(b).name
        if body.icub.group(name) == "r_arm":
            alpha = hand_alpha if name == HAND_LINK["right"] else arm_alpha
            model.geom_rgba[gid, 3] = min(model.geom_rgba[gid, 3], alpha)


def _paint(
    model: mujoco.MjModel,
    body: IcubSimBody,
    outcome: ReachOutcome,
    arm_alpha: float,
    hand_alpha: float,
) -> None:
    """The right arm see-through; taxels idle, activated (enlarged) and touched (more so)."""
    taxels = _taxel_geoms(model, body)
    _see_through_right_arm(model, body, arm_alpha, hand_alpha)
    for name, geoms in taxels.items():
        model.geom_rgba[geoms] = TAXEL_COLOURS["idle"]
        for i in outcome.activated.get(name, ()):
            model.geom_rgba[geoms[i]] = TAXEL_COLOURS["active"]
            model.geom_size[geoms[i], 0] *= 1.5
    if outcome.part is not None and outcome.taxel is not None:
        gid = taxels[outcome.part][outcome.taxel]
        model.geom_rgba[gid] = TAXEL_COLOURS["touched"]
        model.geom_size[gid, 0] *= 2.2
        model.geom_size[gid, 1] *= 2.0  # drawn over the hand's see-through hull


def _preset_camera(
    part: str, views: Mapping[str, Mapping[str, object]] = ICUB_VIEWS
) -> mujoco.MjvCamera:
    """The camera of ``views`` framing ``part`` (the chest's for another part)."""
    camera = mujoco.MjvCamera()
    view = views.get(part, views["torso"])
    camera.lookat[:] = view["lookat"]
    camera.distance = float(view["distance"])  # type: ignore[arg-type]
    camera.azimuth = float(view["azimuth"])  # type: ignore[arg-type]
    camera.elevation = float(view["elevation"])  # type: ignore[arg-type]
    return camera


def aim_camera(
    camera: mujoco.MjvCamera, body: IcubSimBody, part: str, taxel: int, q: np.ndarray
) -> None:
    """Turn ``camera`` onto ``taxel`` of ``part`` at posture ``q``, 0.4 m away, looking half
    along the taxel's normal and half from the camera's current direction."""
    where = body.taxel_world_positions(part, q)[taxel]
    normal = body.taxel_world_normals(part, q)[taxel]
    az, el = np.radians(camera.azimuth), np.radians(camera.elevation)
    preset = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    forward = 0.5 * preset - 0.5 * normal
    forward /= np.linalg.norm(forward)
    camera.lookat[:] = where
    camera.distance = 0.4
    camera.azimuth = float(np.degrees(np.arctan2(forward[1], forward[0])))
    camera.elevation = float(np.degrees(np.arcsin(np.clip(forward[2], -1.0, 1.0))))


def _camera(body: IcubSimBody, outcome: ReachOutcome, part: str) -> mujoco.MjvCamera:
    """The part's preset camera; off the torso, turned onto the touched taxel."""
    camera = _preset_camera(part)
    if outcome.part is not None and outcome.taxel is not None and outcome.part != "torso":
        aim_camera(camera, body, outcome.part, outcome.taxel, outcome.final_q)
    return camera


def render_icub_outcome(
    body: IcubSimBody,
    outcome: ReachOutcome,
    path: str | Path,
    *,
    part: str = "torso",
    width: int = 1200,
    height: int = 900,
    arm_alpha: float = 0.3,
    hand_alpha: float = 0.55,
) -> Path:
    """A ``width x height`` PNG of the outcome's final posture: taxels by role, caption, legend."""
    from PIL import Image

    os.environ.setdefault("MUJOCO_GL", "egl")
    model = icub_visual_model(body)
    _paint(model, body, outcome, arm_alpha, hand_alpha)
    model.site_rgba[:, 3] = 0.0  # the fingertip marks do not touch: not drawn
    data = mujoco.MjData(model)
    qadr = [model.jnt_qposadr[model.joint(n).id] for n in body.joint_names]
    data.qpos[qadr] = outcome.final_q
    mujoco.mj_forward(model, data)
    n_active = sum(len(v) for v in outcome.activated.values())
    if outcome.touched:
        title = (
            f"iCub ({body.version}), {outcome.mode} reach: the right {outcome.contact_geom} "
            f"touched {outcome.part} taxel {outcome.taxel}; {n_active} taxel"
            f"{'s' if n_active != 1 else ''} activated. The right arm and hand are drawn see-through, the marked taxels enlarged."
        )
    else:
        title = f"iCub ({body.version}), {outcome.mode} reach: no taxel touched."
    others = n_active > (1 if outcome.touched else 0)
    roles = ("touched",) * outcome.touched + ("activated",) * others + ("idle",)
    overlay = Overlay(width, height, caption=title, legend=palette.legend_items(roles, _LABELS))
    view_width, view_height = overlay.picture_size
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, view_width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, view_height)
    camera = _camera(body, outcome, part)
    with mujoco.Renderer(model, height=view_height, width=view_width) as renderer:
        renderer.update_scene(data, camera)
        picture = renderer.render()
    pixels = overlay.frame(picture)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path) as handle:
        Image.fromarray(pixels).save(handle, format="PNG")
    return path


class IcubView:
    """Offscreen frames of the iCub for videos: one picture model and renderer reused for every
    frame (close it, or use ``with``); the interface ``viewer.video`` draws with, as the Nao's
    :class:`~selftouch.simulation.render.SkinView`.

    Args:
        body: the simulated iCub.
        part: the skin part the camera frames (:data:`ICUB_VIDEO_VIEWS`: ``torso``,
            ``l_forearm``).
        width: picture width in pixels.
        height: picture height in pixels.
        fast: draw without shadows or multisampling, with coarser round geoms (video frames).
        arm_alpha: opacity of the right arm (drawn see-through, so that the contact stays in
            sight).
        hand_alpha: opacity of the right hand.
        arm_skin_alpha: opacity of the taxels the right arm carries (0: not drawn, as the Nao
            video's nearly invisible arm skin; it also halves the drawing time).
    """

    def __init__(  # noqa: PLR0913 - the picture's options
        self,
        body: IcubSimBody,
        *,
        part: str = "torso",
        width: int = 640,
        height: int = 480,
        fast: bool = True,
        arm_alpha: float = 0.3,
        hand_alpha: float = 0.55,
        arm_skin_alpha: float = 0.0,
    ) -> None:
        os.environ.setdefault("MUJOCO_GL", "egl")
        self.body, self.width, self.height, self._fast = body, width, height, fast
        self.model = icub_visual_model(body)
        if fast:  # the pads are flat cylinders: 8 facets and 4 stacks, not 28 and 16
            self.model.vis.quality.offsamples = 0
            self.model.vis.quality.numslices = 8
            self.model.vis.quality.numstacks = 4
        self.model.site_rgba[:, 3] = 0.0  # the fingertip marks do not touch: not drawn
        self.model.vis.global_.offwidth = max(self.model.vis.global_.offwidth, width)
        self.model.vis.global_.offheight = max(self.model.vis.global_.offheight, height)
        self._taxel_geoms = _taxel_geoms(self.model, body)
        self._taxel_size = self.model.geom_size.copy()
        _see_through_right_arm(self.model, body, arm_alpha, hand_alpha)
        self._alpha = self.model.geom_rgba[:, 3].copy()
        for name, geoms in self._taxel_geoms.items():
            if body.icub.group(body.skin[name].link) == "r_arm":
                self._alpha[geoms] = arm_skin_alpha
        self.camera = _preset_camera(part, ICUB_VIDEO_VIEWS)
        self.data = mujoco.MjData(self.model)
        self._qadr = np.array(
            [self.model.jnt_qposadr[self.model.joint(n).id] for n in body.joint_names], dtype=int
        )
        self._q = np.zeros(body.n_joints)
        self._renderer: mujoco.Renderer | None = None  # made on the first render
        self.paint()
        self.pose(self._q)

    def paint(
        self,
        colours: Mapping[str, np.ndarray] | None = None,
        *,
        default: Sequence[float] = TAXEL_COLOURS["idle"],
        enlarge: Mapping[str, Sequence[int]] | None = None,
        scale: float = 1.6,
    ) -> None:
        """Colour the taxels: ``colours[part]`` is ``(n_taxels, 4)`` RGBA, others ``default``;
        ``enlarge[part]`` lists taxels drawn ``scale`` times wider."""
        colours, enlarge = colours or {}, enlarge or {}
        for part, geoms in self._taxel_geoms.items():
            rgba = np.asarray(colours.get(part, np.tile(default, (len(geoms), 1))), dtype=float)
            if rgba.shape != (len(geoms), 4):
                raise ValueError(f"colours[{part!r}] must have shape ({len(geoms)}, 4).")
            self.model.geom_rgba[geoms] = rgba
            self.model.geom_rgba[geoms, 3] = np.minimum(self._alpha[geoms], rgba[:, 3])
            self.model.geom_size[geoms] = self._taxel_size[geoms]
            marked = np.asarray(list(enlarge.get(part, ())), dtype=int)
            self.model.geom_size[geoms[marked], 0] *= scale  # the pad's radius

    def pose(self, q: np.ndarray) -> None:
        """Put the iCub in posture ``q`` (rad, ``(n_joints,)`` in ``body.joint_names`` order)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.body.n_joints,):
            raise ValueError(
                f"A posture must have shape ({self.body.n_joints},); got shape {q.shape}."
            )
        self._q = q.copy()
        self.data.qpos[:] = 0.0
        self.data.qpos[self._qadr] = self._q
        mujoco.mj_forward(self.model, self.data)

    def render(self, rings: Sequence[Ring] = ()) -> np.ndarray:
        """``(height, width, 3)`` uint8 picture of the current posture, with ``rings`` drawn."""
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, height=self.height, width=self.width)
            if self._fast:
                self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        self._renderer.update_scene(self.data, camera=self.camera)
        for ring in rings:
            centre = self.body.taxel_world_positions(ring.part, self._q)[ring.taxel]
            normal = self.body.taxel_world_normals(ring.part, self._q)[ring.taxel]
            add_ring_geoms(self._renderer.scene, centre, normal, ring, _RING_EMISSION)
        return self._renderer.render()

    def close(self) -> None:
        """Free the renderer's OpenGL context."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> IcubView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
