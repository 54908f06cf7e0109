"""Rendering with highlighted taxels; registration by entry point; the vector entry point."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")  # part of the test extra: always installed in CI

from selftouch.gym import ENV_ID, ENV_VERSIONS, SelfTouchEnv, SelfTouchVectorEnv, env_id  # noqa: E402
from selftouch.robot.nao import camera_view  # noqa: E402
from selftouch.simulation.task import TASK_VERSION  # noqa: E402


def _colour_pixels(image, role):
    """Pixels of a palette role's hue (lit or shaded): its strongest channel leads by a margin."""
    from selftouch.palette import RGBA

    rgb = np.asarray(RGBA[role][:3])
    pixels = image.reshape(-1, 3).astype(float)
    top = int(np.argmax(rgb))
    others = [c for c in range(3) if c != top]
    margin = 0.6 * 255 * (rgb[top] - rgb[others])  # per channel: most of the colour's own lead
    return int(np.sum(np.all(pixels[:, [top]] - pixels[:, others] > margin, axis=1)))


def test_rgb_array_shows_the_touched_and_goal_taxels():
    env = SelfTouchEnv(
        part="torso",
        action="absolute",
        render_mode="rgb_array",
        width=320,
        height=240,
        task_options={"motor_noise": 0.0},
    )
    home = env.task.action_space.home
    goal = 20
    env.reset(seed=0, options={"target": goal})
    before = env.render()
    assert before.shape == (240, 320, 3) and before.dtype == np.uint8
    _, _, _, _, info = env.step(home)
    after = env.render()
    assert info["taxel"] != goal
    green, blue = "touched", "goal"
    assert _colour_pixels(before, green) == 0  # nothing touched yet
    assert _colour_pixels(after, green) > 50  # the touched taxel, enlarged
    assert _colour_pixels(before, blue) > 50 and _colour_pixels(after, blue) > 50  # the goal
    env.reset(seed=0, options={"target": info["taxel"]})
    env.step(home)
    assert _colour_pixels(env.render(), blue) < _colour_pixels(after, blue)  # green over the goal
    env.close()


def test_the_camera_follows_the_head_and_the_legend_fits_in_the_picture():
    env = SelfTouchEnv(part="head", render_mode="rgb_array", width=240, height=200, legend=True)
    env.reset(seed=0, options={"target": 5})
    turn = np.zeros(7, dtype=np.float32)
    turn[5], turn[6] = 1.0, -0.5  # HeadYaw, HeadPitch: the face turns away from the preset view
    for _ in range(4):
        env.step(turn)
    assert abs(env.posture[5]) > 0.7
    frame = env.render()
    assert frame.shape == (200, 240, 3)
    assert _colour_pixels(frame[:-30], "goal") > 20  # the goal taxel still faces the camera
    assert np.all(frame[-8:] >= 0) and np.mean(frame[-20:]) > 200  # the white legend band
    fixed = env._scene.view
    fixed._track = None  # the same pose seen by the fixed preset camera: the goal is gone
    fixed.camera.lookat[:] = camera_view("head")["lookat"]
    fixed.camera.azimuth, fixed.camera.elevation = 190.0, camera_view("head")["elevation"]
    assert _colour_pixels(env.render()[:-30], "goal") < _colour_pixels(frame[:-30], "goal") / 4
    env.close()


def test_render_outcome_still_writes_a_png(tmp_path):
    from selftouch.gym.scene import SkinScene
    from selftouch.simulation import make_nao_task
    from selftouch.viewer.show import render_outcome

    task = make_nao_task(part="head", rng=np.random.default_rng(0))
    outcome = task.reach(task.action_space.home)
    path = render_outcome(
        task.body, outcome, tmp_path / "a.png", part="head", width=200, height=150
    )
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    scene = SkinScene(task.body, part="head")
    with pytest.raises(ValueError, match=r"A posture must have shape \(7,\)"):
        scene.pose(np.zeros(3))
    with pytest.raises(ValueError, match=r"The picture size must be within 1\.\.1600 x 1\.\.1200"):
        scene.render(width=2000, height=100)
    scene.close()


def test_env_ids_follow_the_task_version():
    assert env_id() == ENV_ID == "selftouch/SelfTouch-v1"
    assert ENV_VERSIONS[TASK_VERSION] == max(ENV_VERSIONS.values())  # add a line on a bump
    assert SelfTouchEnv.metadata["task_version"] == TASK_VERSION
    with pytest.raises(KeyError, match="No environment version for task version 'old'"):
        env_id("old")


def test_registration_as_gymnasium_packages_do_it_in_a_fresh_process():
    code = textwrap.dedent(
        f"""
        import json, sys
        import gymnasium as gym
        module_form = gym.make("selftouch.gym:{ENV_ID}", width=64, height=48)  # imports selftouch.gym
        env_loaded = "selftouch.gym.env" in sys.modules
        import selftouch.gym
        gym.register_envs(selftouch.gym)
        env = gym.make({ENV_ID!r}, render_mode="rgb_array", width=64, height=48)
        env.reset(seed=0)
        print(json.dumps([type(module_form).__name__, env_loaded, list(env.render().shape)]))
        """
    )
    environment = {k: v for k, v in os.environ.items() if k != "PYTHONSTARTUP"}
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=environment, timeout=120
    )
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout.strip().splitlines()[-1]) == ["TimeLimit", True, [48, 64, 3]]


def test_no_interpreter_start_hook_is_shipped():
    root = Path(__file__).resolve().parents[2]
    assert not (root / "setup.py").exists() and not list((root / "src").glob("*.py"))
    assert "gymnasium.envs" not in (root / "pyproject.toml").read_text(encoding="utf-8")


def test_vector_entry_point_shares_one_body_and_is_seeded():
    vec = gym.make_vec(ENV_ID, num_envs=3, part="head", action="delta")
    assert isinstance(vec, SelfTouchVectorEnv)
    bodies = {id(e.task.body) for e in vec.envs}
    assert len(bodies) == 1
    obs, info = vec.reset(seed=7)
    again, _ = SelfTouchVectorEnv(3, part="head", action="delta").reset(seed=7)
    np.testing.assert_array_equal(obs["desired_goal"], again["desired_goal"])
    assert obs["desired_goal"].shape == (3, 5) and len(set(info["target_taxel"])) > 1
    assert vec.envs[0].max_steps == 5  # the registered time limit
    assert gym.make_vec(ENV_ID, num_envs=1, max_episode_steps=3).envs[0].max_steps == 3
    for _ in range(6):  # past the end of the 5-step episodes: autoreset
        obs, reward, terminated, truncated, info = vec.step(vec.action_space.sample())
    assert reward.shape == (3,)
    vec.close()
    with pytest.raises(
        ValueError, match=r"'num_envs' parameter of SelfTouchVectorEnv must be an int"
    ):
        SelfTouchVectorEnv(0)
