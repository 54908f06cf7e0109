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

The iCub (``robot="icub"``, the ``icub`` extra) has its own ids, ``selftouch/IcubSelfTouch-vN``
(:data:`ICUB_ENV_VERSIONS`), tied to the iCub task's revision
(``simulation.icub_task.ICUB_TASK_REVISION``; its full task version, in the env's
``metadata["task_version"]``, also names the iCub model and the installed ``icub-models``):

==============================  ===================================================
id                              iCub task revision
==============================  ===================================================
``selftouch/IcubSelfTouch-v0``  ``icub-task-1`` (the right hand on the chest or the
                                left forearm, physical mode, motor noise)
==============================  ===================================================

Registration is Gymnasium's usual one: importing :mod:`selftouch.gym` registers the ids (cheaply:
MuJoCo is loaded on the first ``make``), so ``import selftouch.gym`` or
``gymnasium.register_envs(selftouch.gym)`` (a no-op that keeps linters from dropping the import), or
the module form ``gymnasium.make("selftouch.gym:selftouch/SelfTouch-v1")``. The ids are registered with
``max_episode_steps`` = :data:`DEFAULT_MAX_STEPS`, so ``gymnasium.make`` wraps a ``TimeLimit``.
"""

from __future__ import annotations

import gymnasium as gym

__all__ = [
    "ENV_VERSIONS",
    "ENV_NAME",
    "env_id",
    "ENV_ID",
    "ICUB_ENV_VERSIONS",
    "ICUB_ENV_NAME",
    "ICUB_ENV_ID",
    "register_envs",
    "DEFAULT_MAX_STEPS",
]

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
#: Environment version of each iCub task revision (append a line when ``ICUB_TASK_REVISION``
#: changes).
ICUB_ENV_VERSIONS: dict[str, int] = {"icub-task-1": 0}
#: Namespace/name of the iCub's environment, without its version.
ICUB_ENV_NAME = "selftouch/IcubSelfTouch"


def env_id(task_version: str | None = None) -> str:
    """The Gymnasium id of the environment for a task version (default: the Nao's current one).

    An iCub task version (``icub:<model>@icub-models-<version>/<revision>``) or revision gives
    the iCub's id.
    """
    revision = None if task_version is None else task_version.rpartition("/")[2]
    if revision in ICUB_ENV_VERSIONS or str(task_version).startswith("icub:"):
        if revision not in ICUB_ENV_VERSIONS:
            raise KeyError(
                f"No environment version for iCub task revision {revision!r}; add it to "
                f"selftouch.gym.registration.ICUB_ENV_VERSIONS. "
                f"Known: {sorted(ICUB_ENV_VERSIONS)}."
            )
        return f"{ICUB_ENV_NAME}-v{ICUB_ENV_VERSIONS[revision]}"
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
#: The id of the newest iCub environment (the one registered; ``robot="icub"``).
ICUB_ENV_ID = f"{ICUB_ENV_NAME}-v{max(ICUB_ENV_VERSIONS.values())}"


def register_envs() -> None:
    """Register the current ids with Gymnasium (single and vector entry points, TimeLimit)."""
    for name, kwargs in ((ENV_ID, {}), (ICUB_ENV_ID, {"robot": "icub"})):
        if name in gym.registry:
            continue
        gym.register(
            id=name,
            entry_point="selftouch.gym.env:SelfTouchEnv",
            vector_entry_point="selftouch.gym.vector:SelfTouchVectorEnv",
            max_episode_steps=DEFAULT_MAX_STEPS,
            disable_env_checker=False,
            kwargs=kwargs,
        )
