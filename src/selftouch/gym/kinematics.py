"""Where the acting hand's tip is, in the frame of the link that carries a skin part.

The tip is the point of the acting hand that touches: the Nao's pen tip (a sphere geom of the
pen, :class:`PenTip`) or the iCub hand's touch point (:class:`HandTip`). :func:`task_tip` picks the
one of a task.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from selftouch.simulation.body import Body

__all__ = ["PenTip", "HandTip", "task_tip"]


class PenTip:
    """Pen-tip positions of one hand in the frame of one skin part's link (forward kinematics).

    Args:
        body: the simulated body.
        limb: the acting arm's link group (a key of ``body.robot.arm_groups``, e.g. ``"r_arm"``).
        part: the skin part whose link frame is used.
    """

    def __init__(self, body: Body, *, limb: str, part: str) -> None:
        tips = [
            geom
            for link in body.robot.links
            if link.group == limb
            for geom in link.geoms
            if geom.role == "tip"
        ]
        if len(tips) != 1:
            raise ValueError(f"Limb {limb!r} must carry exactly one pen tip; found {len(tips)}.")
        self._setup(body, part, radius=float(tips[0].size[0]))
        self._tip = body.model.geom(tips[0].name).id

    def _setup(self, body: Body, part: str, *, radius: float) -> None:
        """The kinematics workspace, the part's link and the rest points of a tip of ``radius``."""
        model = body.model
        self._model = model
        self._data = mujoco.MjData(model)
        self._qadr = np.array(
            [model.jnt_qposadr[model.joint(n).id] for n in body.joint_names], dtype=int
        )
        self._link = model.body(body.skin[part].link).id
        #: radius (m) of the tip sphere
        self.radius = radius
        skin = body.skin[part]
        #: ``(n_taxels, 3)`` where the tip's centre is when it rests on each taxel (link frame, m)
        self.rest_points = skin.positions_in_link() + self.radius * np.asarray(skin.normals)

    def _world_tip(self, data: mujoco.MjData) -> np.ndarray:
        return data.geom_xpos[self._tip]

    def _pose(self, q: np.ndarray) -> mujoco.MjData:
        """The kinematics workspace at body posture ``q`` (other joints at 0)."""
        data = self._data
        data.qpos[:] = 0.0
        data.qpos[self._qadr] = q
        mujoco.mj_kinematics(self._model, data)
        return data

    def position(self, q: np.ndarray) -> np.ndarray:
        """``(3,)`` the tip centre (m, link frame) at body posture ``q`` (``(n_joints,)``, rad)."""
        data = self._pose(q)
        rotation = data.xmat[self._link].reshape(3, 3)
        return rotation.T @ (self._world_tip(data) - data.xpos[self._link])


class HandTip(PenTip):
    """The iCub hand's touch point in the frame of the task's skin part's link.

    The iCub touches with its hand's hull (``simulation.icub_task``: given the curvature radius
    ``HAND_CONTACT_RADIUS``), not with its fingertip site, which stays about 11 cm from every
    touched taxel. Its tip is therefore the centre of that curvature where the hull touches at the
    task's home posture: the point fixed in the hand frame that lies ``HAND_CONTACT_RADIUS`` out of
    the home target taxel (``robot.icub.HOME_TARGET``) along its normal at the home posture. At
    home the tip rests on that taxel, as the Nao's pen tip rests on its home taxel.

    Args:
        task: the iCub task (:class:`~selftouch.simulation.icub_task.IcubSelfTouchTask`).
    """

    def __init__(self, task: Any) -> None:  # noqa: D107
        from selftouch.robot.icub import HAND_LINK, HOME_TARGET
        from selftouch.simulation.icub_task import HAND_CONTACT_RADIUS

        body = task.body
        self._setup(body, task.part, radius=HAND_CONTACT_RADIUS)
        self._hand = body.model.body(HAND_LINK[task.hand]).id
        data = self._pose(task.body_posture(task.action_space.home))
        link, hand = self._link, self._hand
        rest = self.rest_points[HOME_TARGET[task.part]]  # link frame
        world = data.xpos[link] + data.xmat[link].reshape(3, 3) @ rest
        #: ``(3,)`` the tip in the hand link's frame (m)
        self.local = data.xmat[hand].reshape(3, 3).T @ (world - data.xpos[hand])

    def _world_tip(self, data: mujoco.MjData) -> np.ndarray:
        return data.xpos[self._hand] + data.xmat[self._hand].reshape(3, 3) @ self.local


def task_tip(task: Any) -> PenTip:
    """The tip of a task's acting hand in its target part's link frame (pen or hand)."""
    if task.spec.body == "icub":
        return HandTip(task)
    return PenTip(task.body, limb=f"{task.hand[0]}_arm", part=task.part)
