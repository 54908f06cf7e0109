"""SelfTouchEnv on the iCub (robot="icub"): the checker, episodes and info, seeding, the tip,
rendering, pickling, the vector env, the registered id and the missing extra's message."""

import copy
import pickle
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")  # part of the test extra: always installed in CI

from gymnasium.utils.env_checker import check_env  # noqa: E402

from selftouch.gym import (  # noqa: E402
    ENV_ID,
    ICUB_ENV_ID,
    ICUB_ENV_VERSIONS,
    SelfTouchEnv,
    SelfTouchVectorEnv,
    env_id,
)
from selftouch.gym.goal import XYZ  # noqa: E402
from selftouch.robot import icub as icub_robot  # noqa: E402
from selftouch.robot.icub import HOME_TARGET  # noqa: E402
from selftouch.simulation import icub_task  # noqa: E402
from selftouch.simulation.spec import TaskSpec  # noqa: E402
from selftouch.simulation.task import TASK_VERSION  # noqa: E402
from selftouch.validation import ParameterError  # noqa: E402

NOISELESS = {"task_options": {"motor_noise": 0.0}}


@pytest.fixture(scope="module")
def torso():
    """The chest, absolute actions, noiseless, physical mode (the default), rendering."""
    env = SelfTouchEnv(
        robot="icub",
        part="torso",
        action="absolute",
        observe_tip=True,
        observe_taxels=True,
        render_mode="rgb_array",
        width=160,
        height=120,
        **NOISELESS,
    )
    yield env
    env.close()


@pytest.fixture(scope="module")
def forearm():
    """The left forearm, delta actions (the default), the default motor noise, fast mode."""
    return SelfTouchEnv(robot="icub", part="forearm", mode="fast")


def _colour_pixels(image, role):
    """Pixels of a palette role's hue (lit or shaded): its strongest channel leads by a margin."""
    from selftouch.palette import RGBA

    rgb = np.asarray(RGBA[role][:3])
    pixels = image.reshape(-1, 3).astype(float)
    top = int(np.argmax(rgb))
    others = [c for c in range(3) if c != top]
    margin = 0.6 * 255 * (rgb[top] - rgb[others])
    return int(np.sum(np.all(pixels[:, [top]] - pixels[:, others] > margin, axis=1)))


@pytest.mark.filterwarnings("ignore:.*symmetric and normalized")  # absolute joint targets in rad
@pytest.mark.parametrize(
    "options",
    [
        {"mode": "fast"},
        {"part": "forearm", "action": "absolute", "reward_type": "dense", "observe_tip": True},
        {"part": "forearm", "render_mode": "rgb_array", "width": 64, "height": 48},
    ],
    ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()),
)
def test_the_registered_icub_env_passes_the_gymnasium_checker(options):
    env = gym.make(ICUB_ENV_ID, **options).unwrapped  # with its spec: the render modes checked
    assert isinstance(env, SelfTouchEnv) and env.robot == "icub"
    assert env.metadata["render_modes"] == ["rgb_array"]  # no viewer window for the iCub
    with warnings.catch_warnings():
        if options.get("action", "delta") == "delta":
            warnings.simplefilter("error")  # the default env warns of nothing
        check_env(env, skip_render_check="render_mode" not in options)
    env.close()


def test_the_env_runs_the_icub_task_with_its_spaces(torso, forearm):
    assert torso.task_spec == TaskSpec(body="icub", part="torso", motor_noise=0.0)
    assert forearm.task.part == "l_forearm" and forearm.task_spec.part == "forearm"
    for env, n_taxels in ((torso, 430), (forearm, 240)):
        assert env.task.observation_space.n_taxels == n_taxels and env.goals.shape == (n_taxels, 5)
        assert env.task.action_space.names == icub_robot.ARM_JOINTS["right"]
        assert env.metadata["task_version"] == env.task.version != TASK_VERSION
        assert env.metadata["task_version"].endswith(f"/{icub_task.ICUB_TASK_REVISION}")
    assert forearm.action_space == gym.spaces.Box(-1.0, 1.0, (7,), np.float32)
    assert torso.observation_space["observation"].shape == (7 + 3 + 430 + 1,)
    assert SelfTouchEnv.metadata["task_version"] == TASK_VERSION  # the class stays the Nao's


def test_an_episode_touches_and_misses_with_consistent_info(torso):
    rng = np.random.default_rng(2)
    space, joints = torso.task.observation_space, torso.task.action_space
    touched = 0
    for i in range(24):
        obs, info = torso.reset(seed=i)
        assert info["taxel"] == -1 and info["error"] == torso.miss_error and not info["touched"]
        q = (
            joints.home + rng.normal(0.0, 0.03, 7)
            if i % 3
            else rng.uniform(joints.low, joints.high)
        )
        obs, reward, terminated, truncated, info = torso.step(np.clip(q, joints.low, joints.high))
        assert terminated and not truncated and info["steps"] == 1
        assert info["touched"] == (info["taxel"] != -1) == (obs["observation"][-1] == 1.0)
        assert info["error"] >= 0.0 and torso.observation_space.contains(obs)
        if info["touched"]:
            touched += 1
            assert 0 <= info["taxel"] < space.n_taxels
            assert info["error"] == space.taxel_error(info["target_taxel"], info["taxel"])
            assert info["error"] < torso.miss_error
            np.testing.assert_array_equal(obs["achieved_goal"][:2], space.taxels[info["taxel"]])
        else:
            assert info["error"] == torso.miss_error
        # the default threshold: success is exactly "touched the target taxel"
        assert info["is_success"] == (info["taxel"] == info["target_taxel"])
        assert reward == (0.0 if info["is_success"] else -1.0)
        active = np.flatnonzero(obs["observation"][10:-1]).tolist()
        assert active == list(torso.last_outcome.activated.get("torso", ()))
    assert 0 < touched < 24  # touches and misses


def test_home_touches_its_taxel_and_the_hand_tip_rests_on_it(torso):
    home_taxel = HOME_TARGET["torso"]
    dense = SelfTouchEnv(task=torso.task, action="absolute", reward_type="dense", observe_tip=True)
    for env in (torso, dense):
        env.reset(seed=0, options={"target": home_taxel})
        obs, reward, _, _, info = env.step(env.task.action_space.home)
        assert info["taxel"] == home_taxel and info["is_success"] and info["error"] == 0.0
        np.testing.assert_array_equal(obs["observation"][7:10], obs["achieved_goal"][XYZ])
        if env is torso:
            assert reward == 0.0
        else:  # the hand's touch point rests on the taxel: within 5 mm (physical mode)
            assert -0.005 < reward < 0.0


def test_the_tip_is_the_hand_touch_point_not_the_fingertip(forearm):
    import mujoco

    tip = forearm._tip
    assert tip.radius == icub_task.HAND_CONTACT_RADIUS
    rng = np.random.default_rng(0)
    task = forearm.task.with_rng(rng)  # the default motor noise
    body = task.body
    data, site = mujoco.MjData(body.model), body.model.site("r_tip").id
    low, high = task.action_space.low, task.action_space.high
    gaps, fingertip = [], []
    for _ in range(60):  # where the hand touches, the tip is near the touched taxel's rest point
        outcome = task.reach(np.clip(task.action_space.home + rng.normal(0, 0.1, 7), low, high))
        touch = task.touch_of(outcome)
        if touch is None:
            continue
        gaps.append(np.linalg.norm(tip.position(outcome.final_q) - forearm.goals[touch.taxel, 2:]))
        data.qpos[body._qadr] = outcome.final_q
        mujoco.mj_kinematics(body.model, data)
        taxel = body.taxel_world_positions(task.part, outcome.final_q)[touch.taxel]
        fingertip.append(np.linalg.norm(data.site_xpos[site] - taxel))
    assert len(gaps) > 10 and np.median(gaps) < 0.015  # the Nao's pen: a few mm
    assert np.min(fingertip) > 0.04  # the fingertip site never comes near the touched taxel


def test_delta_episodes_through_make_accumulate_and_are_truncated(forearm):
    env = gym.make(ICUB_ENV_ID, part="forearm", mode="fast")
    assert isinstance(env, gym.wrappers.TimeLimit) and env.spec.max_episode_steps == 5
    obs, info = env.reset(seed=1)
    home = env.unwrapped.task.action_space.home
    np.testing.assert_array_equal(obs["observation"][:7], home)
    step = np.array([0.5, -0.5, 0.0, 0.0, 0.0, 0.0, 2.0], dtype=np.float32)
    for k in range(1, 6):
        obs, _, terminated, truncated, info = env.step(step)
        assert not terminated and truncated == (k == 5) and info["steps"] == k
        assert info["clipped"] == ("r_wrist_yaw",)
    low, high = env.unwrapped.task.action_space.low, env.unwrapped.task.action_space.high
    expected = np.clip(home, low, high)
    for _ in range(5):
        expected = np.clip(expected + 0.25 * np.clip(step, -1, 1), low, high)
    np.testing.assert_allclose(obs["observation"][:7], expected)
    env.close()


def test_same_seed_same_episode_with_motor_noise(forearm):
    other = SelfTouchEnv(robot="icub", part="forearm", mode="fast")
    actions = np.random.default_rng(5).uniform(-1, 1, (5, 7)).astype(np.float32)

    def episode(env, seed):
        obs, info = env.reset(seed=seed)
        out = [(obs["desired_goal"], info["target_taxel"])]
        for action in actions:
            obs, reward, _, _, info = env.step(action)
            out.append((obs["observation"], obs["achieved_goal"], reward, info["taxel"]))
        return out

    first, again, elsewhere = episode(forearm, 11), episode(other, 11), episode(forearm, 12)
    for a, b in zip(first, again, strict=True):
        for x, y in zip(a, b, strict=True):
            np.testing.assert_array_equal(x, y)
    assert any(
        not np.array_equal(x, y)
        for a, b in zip(first, elsewhere, strict=True)
        for x, y in zip(a, b, strict=True)
    )


def test_targets_test_draws_from_the_test_taxels():
    env = SelfTouchEnv(robot="icub", part="forearm", targets="test", mode="fast")
    drawn = {env.reset(seed=s)[1]["target_taxel"] for s in range(40)}
    assert drawn <= set(env.task.observation_space.test_taxels) and len(drawn) > 8


def test_rgb_array_draws_the_icub_with_the_goal_and_the_touched_taxel(torso):
    goal = 240
    torso.reset(seed=0, options={"target": goal})
    before = torso.render()
    assert before.shape == (120, 160, 3) and before.dtype == np.uint8
    assert before.std() > 20 and len(np.unique(before.reshape(-1, 3), axis=0)) > 500  # not blank
    _, _, _, _, info = torso.step(torso.task.action_space.home)
    after = torso.render()
    assert info["taxel"] == HOME_TARGET["torso"] != goal
    assert _colour_pixels(before, "touched") == 0  # nothing touched yet
    assert _colour_pixels(after, "touched") > 3  # the touched taxel, enlarged
    assert _colour_pixels(before, "goal") > 3 and _colour_pixels(after, "goal") > 3
    framed = torso._scene.render(width=160, height=120, legend=True)
    assert framed.shape == (120, 160, 3) and np.mean(framed[-8:]) > 200  # the white legend band
    assert _colour_pixels(framed[:-20], "touched") > 0


def test_human_rendering_and_foreign_values_are_refused_in_one_line():
    cases = [
        (
            {"robot": "icub", "render_mode": "human"},
            "'render_mode' parameter of SelfTouchEnv must be None or 'rgb_array' with robot='icub'",
        ),
        (
            {"robot": "pepper"},
            "The 'robot' parameter of SelfTouchEnv must be one of [None, 'nao', ",
        ),
        (
            {"robot": "icub", "part": "head"},
            "The 'part' parameter of SelfTouchEnv must be one of "
            "['torso', 'forearm'] for body 'icub'",
        ),
        (
            {"robot": "icub", "hand": "left"},
            "The 'hand' parameter of SelfTouchEnv must be one of ['right'] for body 'icub'",
        ),
        (
            {"robot": "nao", "task_spec": TaskSpec(body="icub")},
            "The 'robot' parameter of "
            "SelfTouchEnv must be 'icub' or None with a task_spec of body 'icub'. Got 'nao'",
        ),
        (
            {"task_spec": TaskSpec(body="toy")},
            "The 'task_spec' parameter of SelfTouchEnv must be of a body in ['nao', 'icub']",
        ),
        (
            {"robot": "icub", "task_options": {"body": "nao"}},
            "The 'body' task option of SelfTouchEnv must be 'icub'",
        ),
    ]
    import re

    for kwargs, message in cases:
        with pytest.raises(ParameterError, match=re.escape(message)) as caught:
            SelfTouchEnv(**kwargs)
        assert "\n" not in str(caught.value)


def test_an_icub_task_spec_and_a_shared_task_give_the_icub_env(forearm):
    env = SelfTouchEnv(task_spec=TaskSpec(body="icub", part="forearm", mode="fast"))
    assert env.robot == "icub" and env.task.part == "l_forearm"
    shared = SelfTouchEnv(task=forearm.task)
    assert shared.robot == "icub" and shared.task is forearm.task


def test_the_icub_env_pickles_and_copies_and_the_copies_step_identically(forearm):
    forearm.reset(seed=3)
    action = np.full(7, 0.3, dtype=np.float32)
    forearm.step(action)
    copies = [copy.deepcopy(forearm), pickle.loads(pickle.dumps(forearm))]
    steps = [e.step(action) for e in (forearm, *copies)]
    for obs, reward, terminated, truncated, info in steps[1:]:
        np.testing.assert_array_equal(obs["observation"], steps[0][0]["observation"])
        np.testing.assert_array_equal(obs["achieved_goal"], steps[0][0]["achieved_goal"])
        assert (reward, terminated, truncated) == steps[0][1:4]
        assert info == steps[0][4] and info["steps"] == 2
    assert all(c.robot == "icub" for c in copies)


def test_the_vector_env_shares_one_icub_and_is_seeded():
    vec = gym.make_vec(ICUB_ENV_ID, num_envs=2, part="forearm", mode="fast")
    assert isinstance(vec, SelfTouchVectorEnv) and len({id(e.task.body) for e in vec.envs}) == 1
    assert all(e.robot == "icub" for e in vec.envs)
    obs, info = vec.reset(seed=7)
    again, _ = SelfTouchVectorEnv(2, robot="icub", part="forearm", mode="fast").reset(seed=7)
    np.testing.assert_array_equal(obs["desired_goal"], again["desired_goal"])
    obs, reward, *_ = vec.step(vec.action_space.sample())
    assert reward.shape == (2,) and obs["observation"].shape == (2, 7 + 1)
    vec.close()


def test_the_icub_id_follows_its_task_revision(forearm):
    assert ICUB_ENV_ID == "selftouch/IcubSelfTouch-v0" and ENV_ID == "selftouch/SelfTouch-v1"
    assert ICUB_ENV_VERSIONS[icub_task.ICUB_TASK_REVISION] == max(ICUB_ENV_VERSIONS.values())
    assert env_id(forearm.task.version) == ICUB_ENV_ID == env_id(icub_task.ICUB_TASK_REVISION)
    assert env_id() == ENV_ID
    with pytest.raises(KeyError, match="No environment version for iCub task revision 'icub-old'"):
        env_id("icub:iCubGazeboV2_5@icub-models-3.2.0/icub-old")


def test_without_icub_models_the_env_raises_the_commands_one_line_message(
    monkeypatch, no_icub_models
):
    uncached = icub_robot.load_icub.__wrapped__  # the cached iCub of the fixtures stays
    monkeypatch.setattr(icub_task, "load_icub", uncached)
    expected = f"icub-models is not installed: {icub_robot.EXTRA_HINT}."
    for make in (lambda: SelfTouchEnv(robot="icub"), lambda: gym.make(ICUB_ENV_ID)):
        with pytest.raises(icub_robot.IcubModelsMissing) as caught:
            make()
        assert str(caught.value) == expected and 'pip install "selftouch[icub]"' in expected


@pytest.mark.rl
def test_the_icub_env_passes_the_sb3_checker():
    sb3_checker = pytest.importorskip(
        "stable_baselines3.common.env_checker",
        reason="needs the rl extra: pip install 'selftouch[rl]'",
    )
    sb3_checker.check_env(SelfTouchEnv(robot="icub", part="forearm", mode="fast"), warn=True)
