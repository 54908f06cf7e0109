"""Issue 8: the env refuses nonsense with one clear error naming the argument (pinned by message)."""

import re

import numpy as np
import pytest

pytest.importorskip("gymnasium")  # part of the test extra: always installed in CI

from gymnasium.error import DependencyNotInstalled  # noqa: E402

from selftouch.gym import ResetNeeded, SelfTouchEnv  # noqa: E402
from selftouch.validation import ParameterError  # noqa: E402

JOINTS = "['RShoulderPitch', 'RShoulderRoll', 'RElbowYaw', 'RElbowRoll', 'RWristYaw']"


@pytest.fixture(scope="module")
def env():
    return SelfTouchEnv(part="torso", action="absolute")


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"part": None}, "The 'part' parameter of SelfTouchEnv must be one of ['torso', 'head', "),
        ({"part": "elbow"}, "'part' parameter of SelfTouchEnv must be one of ['torso', 'head', "),
        ({"hand": "middle"}, "The 'hand' parameter of SelfTouchEnv must be one of ['right', "),
        (
            {"part": "r_wrist"},
            "The 'part' parameter of SelfTouchEnv cannot be 'r_wrist' with hand 'right' (a hand "
            "cannot touch its own wrist)",
        ),
        ({"resolution": "medium"}, "'resolution' parameter of SelfTouchEnv must be one of ['low',"),
        ({"mode": "slow"}, "The 'mode' parameter of SelfTouchEnv must be one of [None, 'fast', "),
        ({"targets": "some"}, "The 'targets' parameter of SelfTouchEnv must be one of ['all', "),
        ({"action": "velocity"}, "'action' parameter of SelfTouchEnv must be one of ['absolute', "),
        ({"reward_type": "shaped"}, "'reward_type' parameter of SelfTouchEnv must be one of ['spa"),
        (
            {"distance_threshold": -0.01},
            "The 'distance_threshold' parameter of SelfTouchEnv must be a float in the range "
            "(0.0, inf) or None. Got -0.01 instead.",
        ),
        (
            {"action": "delta", "max_steps": 0},
            "The 'max_steps' parameter of SelfTouchEnv must be an int in the range [1, 1000] or "
            "None. Got 0 instead.",
        ),
        (
            {"action": "absolute", "max_steps": 3},
            "The 'max_steps' parameter of SelfTouchEnv must be 1 or None with action='absolute'",
        ),
        (
            {"max_delta": 0},
            "The 'max_delta' parameter of SelfTouchEnv must be a float in the range (0.0, 10.0]. "
            "Got 0 instead.",
        ),
        ({"observe_tip": "yes"}, "The 'observe_tip' parameter of SelfTouchEnv must be one of"),
        (
            {"render_mode": "ascii"},
            "'render_mode' parameter of SelfTouchEnv must be one of [None, ",
        ),
        (
            {"width": 0},
            "The 'width' parameter of SelfTouchEnv must be an int in the range [1, 1600]",
        ),
        ({"height": 2.5}, "The 'height' parameter of SelfTouchEnv must be an int in the range [1,"),
        (
            {"task": "torso"},
            "The 'task' parameter of SelfTouchEnv must be a SelfTouchTask or None.",
        ),
    ],
)
def test_bad_constructor_arguments_name_themselves(kwargs, message):
    with pytest.raises(ParameterError, match=re.escape(message)):
        SelfTouchEnv(**kwargs)


@pytest.mark.parametrize(
    "action, error, message",
    [
        (
            np.zeros(5, dtype=complex),
            TypeError,
            "must be an array of real numbers (int or float); ",
        ),
        (np.ones(5, dtype=bool), TypeError, "real numbers (int or float); got dtype bool"),
        (["0.1"] * 5, TypeError, "must be an array of real numbers (int or float); got dtype <U3"),
        ("0.5", TypeError, "An action of SelfTouchEnv must be an array of real numbers"),
        (None, TypeError, "got dtype object (NoneType)"),
        (np.zeros(3), ValueError, f"must have shape (5,) for joints {JOINTS}; got shape (3,)."),
        (np.zeros((1, 5)), ValueError, "An action of SelfTouchEnv must have shape (5,) for joints"),
        (
            np.array([0.0, np.nan, 0.0, np.inf, 0.0]),
            ValueError,
            "An action of SelfTouchEnv must be finite; got NaN/inf for ['RShoulderRoll', 'RElbowRoll'].",
        ),
    ],
)
def test_bad_actions_are_refused(env, action, error, message):
    env.reset(seed=0)
    with pytest.raises(error, match=re.escape(message)):
        env.step(action)
    env.step(env.task.action_space.home)  # the episode is intact after a refused action


@pytest.mark.parametrize(
    "options, error, message",
    [
        (
            {"targett": 3},
            ParameterError,
            "Unknown option 'targett' of SelfTouchEnv.reset. Did you ",
        ),
        ({"seed": 3}, ParameterError, "Unknown option 'seed' of SelfTouchEnv.reset. Allowed: ['t"),
        (
            {"target": 2.7},
            ParameterError,
            "an int in the range [0, 24] (a taxel of 'torso'). Got 2",
        ),
        (
            {"target": 25},
            ParameterError,
            "The 'target' option of SelfTouchEnv.reset must be an int",
        ),
        (
            {"target": -1},
            ParameterError,
            "must be an int in the range [0, 24] (a taxel of 'torso').",
        ),
        ({"target": True}, ParameterError, "(a taxel of 'torso'). Got True instead."),
        ({"target": "3"}, ParameterError, "(a taxel of 'torso'). Got '3' instead."),
        ([("target", 3)], TypeError, "The 'options' of SelfTouchEnv.reset must be a dict or None"),
    ],
)
def test_bad_reset_options_are_refused(env, options, error, message):
    with pytest.raises(error, match=re.escape(message)):
        env.reset(seed=0, options=options)


def test_integer_like_targets_are_accepted(env):
    assert env.reset(options={"target": np.int64(4)})[1]["target_taxel"] == 4


def test_step_outside_an_episode_raises_reset_needed():
    env = SelfTouchEnv(action="absolute")
    with pytest.raises(ResetNeeded, match=re.escape("step() called before reset().")):
        env.step(np.zeros(5))
    env.reset(seed=0)
    env.step(env.task.action_space.home)  # terminated: one movement per episode
    message = "step() called after the episode ended (terminated or truncated); call reset() first."
    with pytest.raises(ResetNeeded, match=re.escape(message)):
        env.step(env.task.action_space.home)
    assert issubclass(ResetNeeded, RuntimeError)
    delta = SelfTouchEnv(action="delta", max_steps=2)
    delta.reset(seed=0)
    delta.step(np.zeros(5))
    delta.step(np.zeros(5))  # truncated
    with pytest.raises(ResetNeeded, match=re.escape(message)):
        delta.step(np.zeros(5))
    delta.reset()
    delta.step(np.zeros(5))


def test_human_rendering_without_a_display_says_so(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    message = "render_mode='human' opens a MuJoCo viewer window and needs a display (DISPLAY is"
    with pytest.raises(DependencyNotInstalled, match=re.escape(message)):
        SelfTouchEnv(render_mode="human")


def test_render_without_render_mode_warns_and_returns_none(env):
    env.reset(seed=0)
    with pytest.warns(UserWarning, match=re.escape("render() called on SelfTouchEnv without a")):
        assert env.render() is None


def test_the_env_pickles_and_deep_copies_and_the_copies_step_identically():
    import copy
    import pickle

    env = SelfTouchEnv(action="delta", task_options={"motor_noise": 0.01})
    env.reset(seed=3)
    action = np.full(env.action_space.shape, 0.3, dtype=np.float32)
    env.step(action)
    copies = [copy.deepcopy(env), pickle.loads(pickle.dumps(env))]
    steps = [e.step(action) for e in (env, *copies)]
    for obs, reward, terminated, truncated, info in steps[1:]:
        np.testing.assert_array_equal(obs["observation"], steps[0][0]["observation"])
        np.testing.assert_array_equal(obs["achieved_goal"], steps[0][0]["achieved_goal"])
        assert (reward, terminated, truncated) == steps[0][1:4]
        assert info["steps"] == steps[0][4]["steps"] == 2
    assert copies[0].np_random is not env.np_random  # an independent generator, same state
