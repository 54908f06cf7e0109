"""The Gymnasium environment's scene for the iCub: its body and skin, posed and rendered per step.

The iCub's counterpart of :class:`selftouch.gym.scene.SkinScene`: the picture model is
``simulation.icub_render.icub_visual_model`` (a visible disc per taxel), the camera the part's preset
of ``simulation.icub_render.ICUB_VIEWS`` for the chest; the left forearm, a sleeve whose taxels
face every way, is seen from its goal taxel's side (half along its normal, half from the preset's
direction, as ``selftouch show`` looks at a touched forearm taxel). Both parts stay still during
the task, so the camera is fixed within an episode. The colours are those of ``selftouch show
--robot icub`` (:data:`~selftouch.simulation.render.TAXEL_COLOURS`): idle pale sand, other
activated taxels orange, the touched taxel green, the goal taxel blue (green when it is the one
touched), all marked ones enlarged (more than ``show`` does: the env's pictures are smaller);
the right arm and hand see-through, so that the contact stays in sight. Drawn without shadows
(:data:`_SLICES`).
Set ``MUJOCO_GL=egl`` on a machine without a screen.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from selftouch import palette
from selftouch.robot.icub import HAND_LINK
from selftouch.simulation.body import ReachOutcome
from selftouch.simulation.icub_render import ICUB_VIEWS, aim_camera, icub_visual_model
from selftouch.simulation.icub_task import IcubSimBody
from selftouch.simulation.model import taxel_geom_name
from selftouch.simulation.overlay import Overlay
from selftouch.simulation.render import TAXEL_COLOURS

__all__ = ["IcubScene"]

_LABELS = {"touched": "touched taxel", "activated": "other activated", "goal": "goal taxel"}
#: In-plane size factors of the marked taxels (those of ``selftouch show --robot icub``).
_SCALES = {"active": 2.0, "touched": 3.2, "goal": 3.2}
#: The largest picture (pixels), as the Nao's scene.
_MAX_SIZE = (1600, 1200)
#: Facets of a taxel disc. With them and without shadows a frame takes about a seventh of the
#: time at full quality (the iCub's meshes have 150 000 faces; the discs look the same).
_SLICES = 12


class IcubScene:
    """The iCub with visible taxels in a MuJoCo scene, posed and coloured frame by frame.

    Args:
        body: the simulated iCub.
        part: the skin part the camera looks at (``torso`` or ``l_forearm``).
        arm_alpha: opacity of the right arm (the hand: ``hand_alpha``).
        hand_alpha: opacity of the right hand.
    """

    def __init__(
        self,
        body: IcubSimBody,
        *,
        part: str = "torso",
        arm_alpha: float = 0.3,
        hand_alpha: float = 0.55,
    ) -> None:
        os.environ.setdefault("MUJOCO_GL", "egl")
        self.body = body
        model = self.model = icub_visual_model(body)
        model.vis.global_.offwidth, model.vis.global_.offheight = _MAX_SIZE
        model.site_rgba[:, 3] = 0.0  # the fingertip marks do not touch: not drawn
        model.vis.quality.numslices = _SLICES  # 1600 taxel discs: 12 facets each, not 28
        self._see_through(arm_alpha, hand_alpha)
        self._taxels = {
            name: np.array([model.geom(taxel_geom_name(name, i)).id for i in range(s.n_taxels)])
            for name, s in body.skin.items()
        }
        self._rgba = model.geom_rgba.copy()
        self._size = model.geom_size.copy()
        self.data = mujoco.MjData(model)
        self._qadr = [model.jnt_qposadr[model.joint(n).id] for n in body.joint_names]
        self.part = part
        self.camera = mujoco.MjvCamera()
        self._preset()
        self._renderer: mujoco.Renderer | None = None

    def _see_through(self, arm_alpha: float, hand_alpha: float) -> None:
        """Draw the right arm (and its hand) see-through."""
        model, icub = self.model, self.body.icub
        for gid in range(model.ngeom):
            b = int(model.geom_bodyid[gid])
            while model.body(b).name not in icub.links and b > 0:
                b = int(model.body_parentid[b])
            name = model.body(b).name
            if icub.group(name) == "r_arm":
                alpha = hand_alpha if name == HAND_LINK["right"] else arm_alpha
                model.geom_rgba[gid, 3] = min(model.geom_rgba[gid, 3], alpha)

    def _preset(self) -> None:
        """The part's preset camera (``ICUB_VIEWS``)."""
        view = ICUB_VIEWS.get(self.part, ICUB_VIEWS["torso"])
        self.camera.lookat[:] = view["lookat"]
        self.camera.distance = float(view["distance"])  # type: ignore[arg-type]
        self.camera.azimuth = float(view["azimuth"])  # type: ignore[arg-type]
        self.camera.elevation = float(view["elevation"])  # type: ignore[arg-type]

    def _aim(self, taxel: int, q: np.ndarray) -> None:
        """Off the chest: look at ``taxel`` of the part, half along its normal, half as preset."""
        self._preset()
        aim_camera(self.camera, self.body, self.part, taxel, q)

    def _mark(self, part: str, taxel: int, role: str) -> None:
        gid = self._taxels[part][taxel]
        self.model.geom_rgba[gid] = TAXEL_COLOURS[role]
        self.model.geom_size[gid, 0] = self._size[gid, 0] * _SCALES[role]
        if role != "active":  # drawn over the hand's see-through hull
            self.model.geom_size[gid, 1] = self._size[gid, 1] * 2.0

    def pose(
        self,
        q: np.ndarray,
        *,
        activated: Mapping[str, Sequence[int]] | None = None,
        touched: tuple[str, int] | None = None,
        goal: tuple[str, int] | None = None,
    ) -> None:
        """Set the posture ``(n_joints,)`` (rad, ``Body.joint_names``) and the taxel colours."""
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (len(self._qadr),):
            raise ValueError(f"A posture must have shape ({len(self._qadr)},); got {q.shape}.")
        self.model.geom_rgba[:] = self._rgba
        self.model.geom_size[:] = self._size
        for geoms in self._taxels.values():
            self.model.geom_rgba[geoms] = TAXEL_COLOURS["idle"]
        for part, taxels in (activated or {}).items():
            for i in taxels:
                self._mark(part, i, "active")
        if goal is not None:
            self._mark(*goal, "goal")
        if touched is not None:
            self._mark(*touched, "touched")
        self.data.qpos[self._qadr] = q
        mujoco.mj_forward(self.model, self.data)
        if self.part != "torso" and goal is not None and goal[0] == self.part:
            self._aim(goal[1], q)

    def pose_outcome(self, outcome: ReachOutcome, *, goal: tuple[str, int] | None = None) -> None:
        """Pose the scene at a movement's final posture with its activated and touched taxels."""
        touched = None
        if outcome.part is not None and outcome.taxel is not None:
            touched = (outcome.part, outcome.taxel)
        self.pose(outcome.final_q, activated=outcome.activated, touched=touched, goal=goal)

    def render(self, *, width: int = 640, height: int = 480, legend: bool = False) -> np.ndarray:
        """An offscreen ``(height, width, 3)`` uint8 RGB picture of the current pose.

        ``legend``: a band under the picture naming the colours (inside ``width x height``).
        """
        if not legend:
            return self._picture(width, height)
        roles = ("touched", "activated", "goal", "idle")
        overlay = Overlay(width, height, legend=palette.legend_items(roles, _LABELS))
        return overlay.frame(self._picture(*overlay.picture_size))

    def _picture(self, width: int, height: int) -> np.ndarray:
        if not (1 <= width <= _MAX_SIZE[0] and 1 <= height <= _MAX_SIZE[1]):
            raise ValueError(
                f"The picture size must be within 1..{_MAX_SIZE[0]} x 1..{_MAX_SIZE[1]}; "
                f"got {width} x {height}."
            )
        renderer = self._renderer
        if renderer is None or (renderer.width, renderer.height) != (width, height):
            if renderer is not None:
                renderer.close()
            renderer = self._renderer = mujoco.Renderer(self.model, height=height, width=width)
        renderer.update_scene(self.data, camera=self.camera)
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        return renderer.render()

    def close(self) -> None:
        """Release the offscreen renderer (its OpenGL context)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
