"""SelfTouchEnv: the Gymnasium and Stable-Baselines3 checkers, goals, rewards, episodes, seeding."""

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")  # part of the test extra: always installed in CI

from gymnasium.utils.env_checker import check_env  # noqa: E402

from selftouch.gym import ENV_ID, SelfTouchEnv  # noqa: E402
from selftouch.gym.goal import GOAL_DIM, UV, XYZ  # noqa: E402

NOISELESS = {"task_options": {"motor_noise": 0.0}}  # movements exactly repeatable

MODES = [
    {},
    {"reward_type": "dense"},
    {"action": "absolute"},
    {"action": "delta", "reward_type": "dense", "observe_tip": True, "observe_taxels": True},
    {"part": "head", "observe_taxels": True, "render_mode": "rgb_array", "width": 64, "height": 48},
    {"hand": "left", "part": "torso", "targets": "test", "distance_threshold": 0.05},
    {"action": "absolute", "reward_type": "dense", "observe_tip": True},
]


@pytest.mark.filterwarnings("ignore:.*symmetric and normalized")  # absolute joint targets in rad
@pytest.mark.parametrize("options", MODES, ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()))
def test_passes_the_gymnasium_checker(options):
    import gymnasium as gym

    import selftouch.gym

    gym.register_envs(selftouch.gym)
    env = gym.make("selftouch/SelfTouch-v1", **options).unwrapped  # with its spec: render checked
    assert isinstance(env, SelfTouchEnv)
    with warnings.catch_warnings():
        if "action" not in options or options["action"] == "delta":
            warnings.simplefilter("error")  # the default env warns of nothing
        check_env(env, skip_render_check="render_mode" not in options)


@pytest.mark.rl
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized")
@pytest.mark.parametrize("options", MODES, ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()))
def test_passes_the_sb3_checker(options):
    sb3_checker = pytest.importorskip(
        "stable_baselines3.common.env_checker",
        reason="needs the rl extra: pip install 'selftouch[rl]'",
    )
    sb3_checker.check_env(SelfTouchEnv(**options), warn=True)


def _rollout(env, n, rng):
    """``n`` transitions with actions around home and uniform ones: touches and misses."""
    achieved, desired, rewards, infos = [], [], [], []
    home = env.task.action_space.home
    low, high = env.action_space.low, env.action_space.high
    obs, _ = env.reset(seed=0)
    for i in range(n):
        if env.action_mode == "absolute":
            action = home + rng.normal(0, 0.15, home.shape) if i % 2 else rng.uniform(low, high)
            action = np.clip(action, low, high)
        else:
            action = rng.uniform(-1, 1, env.action_space.shape)
        obs, reward, terminated, truncated, info = env.step(action)
        achieved.append(obs["achieved_goal"])
        desired.append(obs["desired_goal"])
        rewards.append(reward)
        infos.append(info)
        if terminated or truncated:
            obs, _ = env.reset()
    return np.array(achieved), np.array(desired), np.array(rewards), np.array(infos)


@pytest.mark.parametrize("action", ["absolute", "delta"])
@pytest.mark.parametrize("reward_type", ["sparse", "dense"])
def test_compute_reward_equals_step_rewards_vectorised(action, reward_type):
    env = SelfTouchEnv(action=action, reward_type=reward_type, distance_threshold=0.03)
    achieved, desired, rewards, infos = _rollout(env, 256, np.random.default_rng(1))
    touched = np.array([i["touched"] for i in infos])
    assert 10 < touched.sum() < 246  # the batch holds touches and misses
    batch = env.compute_reward(achieved, desired, infos)
    assert batch.shape == (256,) and batch.dtype == np.float64
    np.testing.assert_array_equal(batch, rewards)
    if reward_type == "sparse":
        assert set(np.unique(rewards)) == {-1.0, 0.0}
        assert np.array_equal(rewards == 0.0, [i["is_success"] for i in infos])
    else:
        tip = np.linalg.norm(achieved[:, XYZ] - desired[:, XYZ], axis=1)
        np.testing.assert_allclose(rewards, -tip)
    # Hindsight relabelling: a touch reaches itself, a miss reaches nothing, not even a miss.
    relabelled = SelfTouchEnv(action=action).compute_reward(achieved, achieved, infos)
    np.testing.assert_array_equal(relabelled, np.where(touched, 0.0, -1.0))
    # 2-D batches too (Stable-Baselines3's HER passes (batch, n_envs, goal_dim) sometimes)
    grid = env.compute_reward(achieved.reshape(16, 16, GOAL_DIM), desired.reshape(16, 16, -1), {})
    np.testing.assert_array_equal(grid.ravel(), rewards)


def test_a_miss_is_flagged_and_its_goal_is_no_real_goal():
    env = SelfTouchEnv(part="torso", action="absolute")
    obs, info = env.reset(seed=0)
    assert info["error"] == env.miss_error and not info["is_success"]  # numeric at reset too
    obs, reward, terminated, truncated, info = env.step(np.zeros(5))  # arm down: a miss
    assert not info["touched"] and info["taxel"] == -1 and not info["is_success"]
    space = env.task.observation_space
    worst = max(space.taxel_error(i, j) for i in range(space.n_taxels) for j in range(i))
    assert info["error"] == env.miss_error > worst  # numeric, worse than any touch
    assert env.miss_error == pytest.approx(np.linalg.norm(space.high - space.low))
    assert obs["observation"][-1] == 0.0 and reward == -1.0
    miss = obs["achieved_goal"][UV]
    np.testing.assert_array_equal(miss, env.task.observation_space.low - 1.0)
    assert np.min(np.linalg.norm(env.goals[:, UV] - miss, axis=1)) > 1.0
    assert env.observation_space.contains(obs)


def test_home_reach_succeeds_on_its_own_taxel_with_near_zero_dense_reward():
    task = SelfTouchEnv(**NOISELESS).task
    home_taxel = task.execute(task.action_space.home).taxel
    for reward_type, expected in (("sparse", 0.0), ("dense", None)):
        env = SelfTouchEnv(reward_type=reward_type, action="absolute", **NOISELESS)
        obs, _ = env.reset(seed=0, options={"target": home_taxel})
        obs, reward, terminated, truncated, info = env.step(env.task.action_space.home)
        assert terminated and not truncated
        assert info == {
            "target_taxel": home_taxel,
            "taxel": home_taxel,
            "touched": True,
            "is_success": True,
            "error": 0.0,
            "clipped": (),
            "steps": 1,
        }
        assert obs["observation"][-1] == 1.0
        if expected is not None:
            assert reward == expected
        else:  # the tip rests on the taxel: within 2 cm of its goal point (physical mode)
            assert -0.02 < reward < 0.0


def test_delta_episode_accumulates_the_posture_and_is_truncated():
    env = SelfTouchEnv(action="delta", max_steps=3, max_delta=0.1, **NOISELESS)
    obs, _ = env.reset(seed=0)
    home = env.task.action_space.home
    np.testing.assert_array_equal(obs["observation"][:5], home)
    step = np.array([1.0, -1.0, 0.5, 0.0, 2.0])  # the last is clipped to 1.0
    for k in range(1, 4):
        obs, _, terminated, truncated, info = env.step(step)
        expected = np.clip(
            home + k * 0.1 * np.clip(step, -1, 1),
            env.task.action_space.low,
            env.task.action_space.high,
        )
        np.testing.assert_allclose(obs["observation"][:5], expected)
        assert not terminated and truncated == (k == 3) and info["steps"] == k
        assert info["clipped"] == (env.task.action_space.names[4],)
    assert env.compute_truncated(None, None, [info, {**info, "steps": 1}]).tolist() == [True, False]


def test_observation_options_add_the_tip_and_the_activated_taxels():
    env = SelfTouchEnv(observe_tip=True, observe_taxels=True, **NOISELESS)
    n = env.task.observation_space.n_taxels
    assert env.observation_space["observation"].shape == (5 + 3 + n + 1,)
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step(env.task.action_space.home)
    np.testing.assert_array_equal(obs["observation"][5:8], obs["achieved_goal"][XYZ])
    active = np.flatnonzero(obs["observation"][8 : 8 + n])
    assert active.tolist() == list(env.last_outcome.activated["torso"])


def test_reset_seed_reproducible_and_targets_drawn_from_the_candidates():
    env = SelfTouchEnv(part="head", targets="test")
    first = [env.reset(seed=s)[1]["target_taxel"] for s in range(30)]
    again = [env.reset(seed=s)[1]["target_taxel"] for s in range(30)]
    assert first == again and len(set(first)) > 10
    assert set(first) <= set(env.task.observation_space.test_taxels)


def test_the_task_draws_from_the_env_generator_when_it_can():
    """A task with ``with_rng`` (a noisy body) is viewed through ``np_random`` after every reset."""
    from selftouch.simulation.task import SelfTouchTask, make_nao_task

    base = make_nao_task(part="torso")
    seen = []

    class NoisyTask(SelfTouchTask):
        def with_rng(self, rng):
            seen.append(rng)
            return self

    task = NoisyTask(base.body, hand="right", part="torso", rng=np.random.default_rng(0))
    env = SelfTouchEnv(task=task)
    env.reset(seed=4)
    assert seen == [env.np_random]
    env.reset(seed=5)
    assert seen[-1] is env.np_random and len(seen) == 2


def test_registered_id_makes_the_env_with_kwargs():
    env = gym.make(ENV_ID, part="head", action="absolute", reward_type="dense")
    assert isinstance(env.unwrapped, SelfTouchEnv)
    assert env.unwrapped.action_mode == "absolute" and env.unwrapped.task.part == "head"
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    env.close()


def test_make_gives_fetch_conventions_delta_actions_a_time_limit_and_info_every_step():
    env = gym.make(ENV_ID)
    assert isinstance(env, gym.wrappers.TimeLimit) and env.spec.max_episode_steps == 5
    assert env.unwrapped.action_mode == "delta"
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (5,), np.float32)
    _, info = env.reset(seed=0)
    infos = [info]
    done, steps = False, 0
    while not done:
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        infos.append(info)
        done, steps = terminated or truncated, steps + 1
    assert steps == 5 and truncated and not terminated
    for info in infos:
        assert isinstance(info["is_success"], bool)
        assert isinstance(info["error"], float) and np.isfinite(info["error"])
    env.close()


def test_check_env_on_the_registered_env_raises_no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(ENV_ID).unwrapped)
