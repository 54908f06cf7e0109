"""A vector of self-touch environments sharing one simulated body (Gymnasium's vector entry point)."""

from __future__ import annotations

from typing import Any

from gymnasium.vector import AutoresetMode, SyncVectorEnv

from selftouch.gym.env import SelfTouchEnv
from selftouch.gym.options import build_task_spec
from selftouch.simulation.factory import make_task

__all__ = ["SelfTouchVectorEnv"]


class SelfTouchVectorEnv(SyncVectorEnv):
    """``num_envs`` :class:`SelfTouchEnv` s stepped in turn, all on one body (one MuJoCo model).

    Sub-environment ``i`` is seeded with ``seed + i`` by ``reset(seed=seed)`` and draws its targets
    (and any motor noise) from its own generator, so the vector is reproducible per seed.

    Args:
        num_envs: number of sub-environments.
        autoreset_mode: Gymnasium's autoreset mode (default: next step).
        max_episode_steps: the time limit ``gymnasium.make_vec`` passes (the registered 5): the
            episode length in delta mode unless ``max_steps`` is given (absolute mode: 1 anyway).
        **kwargs: options of :class:`SelfTouchEnv` (``robot``, ``hand``, ``part``, ``action`` ...).
    """

    def __init__(
        self,
        num_envs: int = 1,
        *,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
        **kwargs: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(
                f"The 'num_envs' parameter of SelfTouchVectorEnv must be an int in the range "
                f"[1, inf). Got {num_envs!r} instead."
            )
        if "task" in kwargs:
            raise ValueError("SelfTouchVectorEnv builds its own task; do not pass 'task'.")
        if max_episode_steps is not None and kwargs.get("action", "delta") == "delta":
            kwargs.setdefault("max_steps", max_episode_steps)
        SelfTouchEnv(**kwargs).close()  # validate the options (clear errors) before building
        spec = build_task_spec(kwargs)
        self.task = make_task(spec)
        env_kwargs = {
            k: v
            for k, v in kwargs.items()
            if k not in ("hand", "part", "resolution", "mode", "task_options", "task_spec", "robot")
        }
        super().__init__(
            [lambda: SelfTouchEnv(task=self.task, **env_kwargs) for _ in range(num_envs)],
            autoreset_mode=autoreset_mode,
        )
