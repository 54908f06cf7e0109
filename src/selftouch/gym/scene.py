"""The Gymnasium environment's scene: the body with its skin, posed and rendered per step.

A thin layer over :class:`selftouch.simulation.render.SkinView` (which ``selftouch show`` and
``replay`` draw with too): it keeps the highlight of the current pose and the env's camera, which
follows the target part's link (the face stays in view after a head action). Set
``MUJOCO_GL=egl`` on a machine without a screen. Taxel colours are :mod:`selftouch.palette`'s
roles (:data:`TAXEL_COLOURS`): idle pale sand, other activated taxels orange, the reported
(touched) taxel green, enlarged and ringed, a goal taxel blue and enlarged (green when it is the
one touched); ``legend=True`` draws them in a band under the picture. The acting arms are drawn
see-through so that the pen on the skin stays visible.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from selftouch import palette
from selftouch.robot.nao import camera_view
from selftouch.simulation.body import Body, ReachOutcome
from selftouch.simulation.overlay import Overlay
from selftouch.simulation.render import TAXEL_COLOURS, Ring, SkinView

__all__ = ["SkinScene", "TAXEL_COLOURS"]

_LABELS = {"touched": "touched taxel", "activated": "other activated", "goal": "goal taxel"}


class SkinScene:
    """The body with visible taxels in a MuJoCo scene, posed and coloured frame by frame.

    Args:
        body: the simulated body (its robot, skin and actuated joints are drawn).
        part: the skin part the camera looks at (``torso``, ``head``, ``r_wrist``, ``l_wrist``).
        highlight_scale: in-plane size factor of the touched and goal taxels.
        pen_alpha: opacity of the pens and pen tips (the rest of the arms: 0.2).
        zoom: camera distance factor (below 1: closer to the part).
        view: camera settings (``lookat``, ``distance``, ``azimuth``, ``elevation``) replacing the
            part's defaults.
    """

    def __init__(
        self,
        body: Body,
        *,
        part: str = "torso",
        highlight_scale: float = 1.6,
        pen_alpha: float = 0.45,
        zoom: float = 1.0,
        view: Mapping[str, Any] | None = None,
    ) -> None:
        self.body = body
        self.highlight_scale = highlight_scale
        camera = {**camera_view(part), **(view or {})}
        camera["distance"] = zoom * camera["distance"]
        self.view = SkinView(
            body, part=part, width=640, height=480, pen_alpha=pen_alpha, view=camera, track=True
        )
        self._rings: list[Ring] = []

    def pose(
        self,
        q: np.ndarray,
        *,
        activated: Mapping[str, Sequence[int]] | None = None,
        touched: tuple[str, int] | None = None,
        goal: tuple[str, int] | None = None,
    ) -> None:
        """Set the posture ``(n_joints,)`` (rad, ``Body.joint_names``) and the taxel colours."""
        self.view.pose(q)
        self._rings = self.view.highlight(
            activated=activated, touched=touched, goal=goal, scale=self.highlight_scale
        )

    def pose_outcome(self, outcome: ReachOutcome, *, goal: tuple[str, int] | None = None) -> None:
        """Pose the scene at a movement's final posture with its activated and touched taxels."""
        self._rings = self.view.show_outcome(outcome, goal=goal, scale=self.highlight_scale)

    def render(self, *, width: int = 640, height: int = 480, legend: bool = False) -> np.ndarray:
        """An offscreen ``(height, width, 3)`` uint8 RGB picture of the current pose.

        ``legend``: a band under the picture naming the colours (inside ``width x height``).
        """
        if not legend:
            return self.view.render(self._rings, width=width, height=height)
        roles = ("touched", "activated", "goal", "idle")
        overlay = Overlay(width, height, legend=palette.legend_items(roles, _LABELS))
        inner_width, inner_height = overlay.picture_size
        return overlay.frame(self.view.render(self._rings, width=inner_width, height=inner_height))

    def launch_viewer(self) -> Any:
        """An interactive passive viewer on this scene (needs a display); call ``.sync()`` per frame."""
        return self.view.launch_viewer()

    def close(self) -> None:
        """Release the offscreen renderer (its OpenGL context)."""
        self.view.close()
