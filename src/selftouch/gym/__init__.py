"""The self-touch task for reinforcement learning: a goal-conditioned Gymnasium environment.

``pip install "selftouch[gym]"``; then ``gymnasium.make("selftouch/SelfTouch-v1")`` (registered on
``import gymnasium`` by the installed hook, or by importing this package); the iCub's,
``gymnasium.make("selftouch/IcubSelfTouch-v0", part="forearm")``, needs the ``icub`` extra too. See
:mod:`selftouch.gym.env` for the episode, :mod:`selftouch.gym.goal` for goals and rewards,
:mod:`selftouch.gym.registration` for the ids and their task versions. Importing this package only
registers the ids; the environment (and MuJoCo) is imported on first use of a name.
"""

from __future__ import annotations

import importlib
from typing import Any

try:
    import gymnasium  # noqa: F401
except ModuleNotFoundError as error:  # pragma: no cover - depends on the extra
    if error.name != "gymnasium":
        raise
    raise ModuleNotFoundError(
        'selftouch.gym needs Gymnasium: pip install "selftouch[gym]"', name="gymnasium"
    ) from None

from selftouch.gym.registration import (
    ENV_ID,
    ENV_VERSIONS,
    ICUB_ENV_ID,
    ICUB_ENV_VERSIONS,
    env_id,
    register_envs,
)

_EXPORTS = {
    "SelfTouchEnv": "env",
    "ResetNeeded": "env",
    "DEFAULT_MAX_DELTA": "env",
    "DEFAULT_MAX_STEPS": "env",
    "GoalRule": "goal",
    "GOAL_DIM": "goal",
    "SelfTouchVectorEnv": "vector",
}

__all__ = [
    *_EXPORTS,
    "ENV_ID",
    "ENV_VERSIONS",
    "ICUB_ENV_ID",
    "ICUB_ENV_VERSIONS",
    "env_id",
    "register_envs",
]


def __getattr__(name: str) -> Any:
    """Import an exported name from its module on first use."""
    if name not in _EXPORTS:
        raise AttributeError(f"module 'selftouch.gym' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"selftouch.gym.{_EXPORTS[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)


register_envs()
