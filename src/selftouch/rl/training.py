"""Training a deep-RL preset on a self-touch env with Stable-Baselines3, stopping at a budget.

:func:`train` runs one preset (:data:`~selftouch.rl.methods.METHODS`) for exactly ``budget`` env
steps (movements on the body) and hands the caller every step's ``info`` and, at the checkpoints,
the current deterministic policy. It knows nothing of results or evaluation: the experiments
layer (``selftouch.experiments.rl_trial``) turns checkpoints into the goal-babbling metrics.

Torch runs on one CPU thread during training (restored afterwards): a trial is then reproducible
in one process, and parallel trials do not oversubscribe the cores.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping
from typing import Any

import numpy as np

from selftouch.rl.methods import RLMethod

__all__ = ["Policy", "RLMissingError", "require_stable_baselines3", "train"]

#: A policy as the evaluation calls it: the env's observation dict -> an action.
Policy = Callable[[dict[str, np.ndarray]], np.ndarray]


class RLMissingError(ImportError):
    """Stable-Baselines3 or torch is needed for an RL strategy but is not installed."""


def require_stable_baselines3(what: str = "The RL strategies") -> None:
    """Raise :class:`RLMissingError` when Stable-Baselines3 or torch is not installed."""
    try:
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError as error:
        raise RLMissingError(
            f"{what} need Stable-Baselines3 and torch: pip install 'selftouch[rl]' (install a "
            f"CPU build of torch first where the default is a CUDA one). ({error})"
        ) from None


def _vector_env(method: RLMethod, env: Any) -> Any:
    """The training env as Stable-Baselines3 sees it (monitored, observations normalised)."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    vec = DummyVecEnv([lambda: Monitor(env)])
    if not method.normalize:
        return vec
    return VecNormalize(
        vec,
        norm_obs=True,
        norm_reward=False,
        norm_obs_keys=["observation", "desired_goal"],
        clip_obs=10.0,
        gamma=float(method.hyperparameters.get("gamma", 0.99)),
    )


def _make_model(method: RLMethod, env: Any, seed: int) -> Any:
    from stable_baselines3 import PPO, SAC, HerReplayBuffer

    kwargs = dict(method.hyperparameters)
    common: dict[str, Any] = {
        "seed": seed,
        "device": "cpu",
        "policy_kwargs": {"net_arch": list(method.net_arch)},
        "verbose": 0,
    }
    if method.algorithm == "sac":
        if method.her is not None:
            kwargs["replay_buffer_class"] = HerReplayBuffer
            kwargs["replay_buffer_kwargs"] = dict(method.her)
        return SAC("MultiInputPolicy", env, **common, **kwargs)
    return PPO("MultiInputPolicy", env, **common, **kwargs)


def train(
    method: RLMethod,
    env: Any,
    budget: int,
    seed: int,
    *,
    checkpoints: Collection[int],
    on_step: Callable[[Mapping[str, Any]], None],
    on_checkpoint: Callable[[int, Policy], None],
) -> None:
    """Train ``method`` on ``env`` for ``budget`` steps, reporting steps and checkpoint policies.

    Args:
        method: the preset (algorithm, hyperparameters; its env options are the caller's).
        env: the training :class:`~selftouch.gym.SelfTouchEnv`, already seeded.
        budget: env steps (movements) to train for; training stops there exactly (PPO would
            otherwise finish its rollout).
        seed: the learner's seed (Stable-Baselines3 seeds Python, NumPy and torch from it).
        checkpoints: step counts after which ``on_checkpoint`` is called.
        on_step: called with every step's ``info``.
        on_checkpoint: called with (steps so far, the deterministic policy) at each checkpoint.
    """
    require_stable_baselines3()
    import torch
    from stable_baselines3.common.callbacks import BaseCallback

    points = set(checkpoints)

    class _Callback(BaseCallback):
        def _on_step(self) -> bool:
            for info in self.locals["infos"]:
                on_step(info)
            steps = int(self.num_timesteps)
            if steps in points:
                model = self.model
                normalize = getattr(model.get_env(), "normalize_obs", lambda obs: obs)

                def policy(observation: dict[str, np.ndarray]) -> np.ndarray:
                    return model.predict(normalize(observation), deterministic=True)[0]

                on_checkpoint(steps, policy)
            return steps < budget

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        model = _make_model(method, _vector_env(method, env), seed)
        model.learn(total_timesteps=budget, callback=_Callback())
    finally:
        torch.set_num_threads(threads)
