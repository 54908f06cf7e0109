"""Headless pictures of the iCub with its skin and the touched taxel (``MUJOCO_GL=egl``).

The Nao's :class:`~selftouch.simulation.render.SkinView` builds its picture model from the Nao's
robot description, so the iCub gets its own small picture function with the same taxel colours
(:data:`~selftouch.simulation.render.TAXEL_COLOURS`) and the same caption-and-legend frame
(:class:`~selftouch.simulation.render.Overlay`): :func:`render_icub_outcome` draws a movement's
final posture, the part's skin pale, the activated taxels orange and the touched one green
(enlarged), the right arm and hand see-through so the contact stays in sight.
"""

from __future__ import annotations

import dataclasses
import os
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
from selftouch.simulation.render import TAXEL_COLOURS, Overlay

__all__ = ["ICUB_VIEWS", "icub_visual_model", "render_icub_outcome"]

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
    taxels = {
        name: np.array([model.geom(taxel_geom_name(name, i)).id for i in range(s.n_taxels)])
        for name, s in body.skin.items()
    }
    arm = {"r_arm"}
    for gid in range(model.ngeom):  # the right arm see-through
        b = int(model.geom_bodyid[gid])
        name = model.body(b).name
        while name not in body.icub.links and b > 0:
            b = int(model.body_parentid[b])
            name = model.body(b).name
        if body.icub.group(name) in arm:
            alpha = hand_alpha if name == HAND_LINK["right"] else arm_alpha
            model.geom_rgba[gid, 3] = min(model.geom_rgba[gid, 3], alpha)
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
    camera = mujoco.MjvCamera()
    view = ICUB_VIEWS.get(part, ICUB_VIEWS["torso"])
    camera.lookat[:] = view["lookat"]
    camera.distance = float(view["distance"])  # type: ignore[arg-type]
    camera.azimuth = float(view["azimuth"])  # type: ignore[arg-type]
    camera.elevation = float(view["elevation"])  # type: ignore[arg-type]
    if outcome.part is not None and outcome.taxel is not None and outcome.part != "torso":
        # look at the touched taxel, half along its normal, half from the preset's direction
        where = body.taxel_world_positions(outcome.part, outcome.final_q)[outcome.taxel]
        normal = body.taxel_world_normals(outcome.part, outcome.final_q)[outcome.taxel]
        az, el = np.radians(camera.azimuth), np.radians(camera.elevation)
        preset = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        forward = 0.5 * preset - 0.5 * normal
        forward /= np.linalg.norm(forward)
        camera.lookat[:] = where
        camera.distance = 0.4
        camera.azimuth = float(np.degrees(np.arctan2(forward[1], forward[0])))
        camera.elevation = float(np.degrees(np.arcsin(np.clip(forward[2], -1.0, 1.0))))
    with mujoco.Renderer(model, height=view_height, width=view_width) as renderer:
        renderer.update_scene(data, camera)
        picture = renderer.render()
    pixels = overlay.frame(picture)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path) as handle:
        Image.fromarray(pixels).save(handle, format="PNG")
    return path
