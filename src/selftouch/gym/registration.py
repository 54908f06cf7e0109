"""Gymnasium ids of the self-touch environments, tied to the task version.

Every behaviour change of the body or the task bumps ``TASK_VERSION``; the environment id then gets
a new version number, so that a result obtained with ``selftouch/SelfTouch-vN`` always refers to one
behaviour. :data:`ENV_VERSIONS` is the mapping; the newest id is the one registered (a test checks
that it is the current ``TASK_VERSION``'s, and this module imports nothing of the simulation, so
that ``import selftouch.gym`` stays cheap). v1's defaults changed before its first release
(0.2.0: delta actions, a TimeLimit), so the id did not change with them:

============================  =====================================================
id                            task version
============================  =====================================================
``selftouch/SelfTouch-v0``    ``nao-skin-2/task-1`` (no longer registered)
``selftouch/SelfTouch-v1``    ``nao-skin-3/task-1`` (physical mode by default, motor noise),
============================  =====================================================

Registration is Gymnasium's usual one: importing :mod:`selftouch.gym` registers the ids (cheaply:
MuJoCo is loaded on the first ``make``), so ``import selftouch.gym`` or
``gymnasium.register_envs(selftouch.gym)`` (a no-op that keeps linters from dropping the import), or
the module form ``gymnasium.make("selftouch.gym:selftouch/SelfTouch-v1")``. The id is registered with
``max_episode_steps`` = :data:`DEFAULT_MAX_STEPS`, so ``gymnasium.make`` wraps a ``TimeLimit``.
"""

from __future__ import annotations

import gymnasium as gym

__all__ = ["ENV_VERSIONS", "ENV_NAME", "env_id", "ENV_ID", "register_envs", "DEFAULT_MAX_STEPS"]

#: Movements per episode in delta mode, and the registered ``max_episode_steps`` (the TimeLimit).
DEFAULT_MAX_STEPS = 5

#: Environment version of each task version (append a line when ``TASK_VERSION`` changes).
#: A task version whose movements are bit-identical to the previous one's keeps its id.
ENV_VERSIONS: dict[str, int] = {
    "nao-skin-2/task-1": 0,
    "nao-skin-3/task-1": 1,
}
#: Namespace/name of the environment, without its version.
ENV_NAME = "selftouch/SelfTouch"


def env_id(task_version: str | None = None) -> str:
    """The Gymnasium id of the environment for a task version (default: the current one)."""
    if task_version is None:
        from selftouch.simulation.task import TASK_VERSION

        task_version = TASK_VERSION
    if task_version not in ENV_VERSIONS:
        raise KeyError(
            f"No environment version for task version {task_version!r}; add it to "
            f"selftouch.gym.registration.ENV_VERSIONS. Known: {sorted(ENV_VERSIONS)}."
        )
    return f"{ENV_NAME}-v{ENV_VERSIONS[task_version]}"


#: The id of the newest environment (the one registered).
ENV_ID = f"{ENV_NAME}-v{max(ENV_VERSIONS.values())}"


def register_envs() -> None:
    """Register the current environment id with Gymnasium (single and vector entry points, TimeLimit)."""
    if ENV_ID in gym.registry:
        return
    gym.register(
        id=ENV_ID,
        entry_point="selftouch.gym.env:SelfTouchEnv",
        vector_entry_point="selftouch.gym.vector:SelfTouchVectorEnv",
        max_episode_steps=DEFAULT_MAX_STEPS,
        disable_env_checker=False,
    )
