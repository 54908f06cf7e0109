"""``selftouch view``: MuJoCo's interactive viewer on the body after a movement (needs a screen)."""

from __future__ import annotations

import os
import sys
import time

from selftouch.robot.nao import camera_view
from selftouch.simulation.body import Body, ReachOutcome
from selftouch.simulation.render import visual_model

__all__ = ["viewer_problem", "run_viewer"]


def viewer_problem() -> str | None:
    """Why the interactive viewer cannot open here (one line), or ``None`` if it can."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return (
            "no display (DISPLAY and WAYLAND_DISPLAY are unset): the interactive viewer needs "
            "a screen; 'selftouch show' and 'selftouch replay' render headless."
        )
    try:
        import mujoco.viewer  # noqa: F401
    except Exception as error:  # noqa: BLE001 - e.g. no GLFW: reported, not traced
        return f"the MuJoCo viewer is not available ({error})."
    problem = _window_problem()
    if problem is not None:  # the viewer would print GLFW errors and end the process itself
        return f"the MuJoCo viewer cannot open a window: {problem}."
    return None


def run_viewer(body: Body, outcome: ReachOutcome, part: str) -> str | None:
    """Show ``outcome``'s final posture, the servos holding its target, until the window closes;
    why the viewer failed to start, or ``None``."""
    import mujoco
    import mujoco.viewer

    model = visual_model(body)
    data = mujoco.MjData(model)
    qadr = [model.jnt_qposadr[model.joint(n).id] for n in body.joint_names]
    data.qpos[qadr] = outcome.final_q
    data.ctrl[:] = outcome.target_q  # the servos hold the target
    mujoco.mj_forward(model, data)
    try:
        viewer = mujoco.viewer.launch_passive(model, data)
    except Exception as error:  # noqa: BLE001 - no OpenGL context, a remote display, ...
        return f"the MuJoCo viewer failed to start ({error})."
    print("selftouch view: close the window (or press Ctrl-C) to end.", file=sys.stderr)
    view = camera_view(part)
    try:
        with viewer.lock():
            viewer.cam.lookat[:] = view["lookat"]
            viewer.cam.distance = view["distance"]
            viewer.cam.azimuth = view["azimuth"]
            viewer.cam.elevation = view["elevation"]
        while viewer.is_running():  # the simulation goes on in real time
            begin = time.perf_counter()
            with viewer.lock():
                mujoco.mj_step(model, data, nstep=10)
            viewer.sync()
            time.sleep(max(0.0, 10 * model.opt.timestep - (time.perf_counter() - begin)))
    except KeyboardInterrupt:
        pass
    finally:  # let the viewer's thread end before the interpreter (and GLFW) does
        viewer.close()
        deadline = time.perf_counter() + 5.0
        while viewer.m is not None and time.perf_counter() < deadline:
            time.sleep(0.05)
    return None


def _window_problem() -> str | None:
    """Why GLFW cannot open an OpenGL window on this display, or ``None`` if it can."""
    import glfw

    display = os.environ.get("WAYLAND_DISPLAY") or os.environ.get("DISPLAY")
    reporting = glfw.ERROR_REPORTING
    glfw.ERROR_REPORTING = "ignore"
    try:
        if not glfw.init():
            return f"GLFW cannot connect to display {display!r}"
        glfw.window_hint(glfw.VISIBLE, glfw.FALSE)
        window = glfw.create_window(64, 64, "selftouch", None, None)
        if not window:
            return f"no OpenGL window on display {display!r}"
        glfw.destroy_window(window)
        return None
    finally:
        glfw.terminate()
        glfw.ERROR_REPORTING = reporting
