"""The deep-RL baselines: Stable-Baselines3 algorithms with fixed settings, as named presets.

Each preset fixes the environment's setting and the algorithm's hyperparameters (plain data, saved
with results); all normalise observations and desired goals (``VecNormalize``) and use 64 x 64
networks; SAC uses a fixed entropy coefficient of 0.05. The two benchmark presets are the settings under which each algorithm learned best on
the low-res torso within a few thousand movements (docs/gym.md lists what was tried):

- ``sac-her``: SAC with hindsight experience replay (future strategy, 4 relabelled goals per
  transition) on the sparse reward, delta actions (5 movements per episode from the home posture,
  where the pen rests on the skin), the pen tip observed.
- ``ppo``: PPO on the dense reward with absolute joint targets (one movement per episode, as goal
  babbling's); PPO cannot relabel goals, and on the sparse reward it sees a success too rarely.

Variants: ``sac-her-dense`` (delta, dense), ``sac-her-absolute`` (absolute, sparse: it starts
from the middle of the joint box, touches almost never, so HER has no touch to relabel),
``ppo-delta`` (delta, dense).
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

from selftouch.validation import (
    Anything,
    Interval,
    Options,
    ParameterError,
    Sequence_,
    param,
    validate_fields,
)

__all__ = ["RLMethod", "METHODS", "ENV_OPTIONS", "get_method", "method_names"]

#: The :class:`~selftouch.gym.SelfTouchEnv` options a preset may fix (the task comes from the
#: experiment).
ENV_OPTIONS = ("action", "reward_type", "observe_tip", "observe_taxels", "max_steps", "max_delta")


def _frozen(value: Mapping[str, Any] | None) -> Mapping[str, Any] | None:
    """A read-only copy of a table of plain values (None stays None)."""
    return None if value is None else MappingProxyType(dict(value))


@dataclass(frozen=True, kw_only=True)
class RLMethod:
    """A deep-RL baseline: an algorithm, its hyperparameters, and the environment setting.

    Validated when built; its tables are read-only copies.

    Args:
        name: preset name.
        algorithm: ``"sac"`` or ``"ppo"`` (Stable-Baselines3).
        her: SAC only: keyword arguments of hindsight experience replay (``HerReplayBuffer``), or
            ``None`` for none.
        env: :class:`~selftouch.gym.SelfTouchEnv` options (``action``, ``reward_type`` ...; the
            names in :data:`ENV_OPTIONS`).
        hyperparameters: keyword arguments of the Stable-Baselines3 algorithm.
        net_arch: hidden layer sizes of the policy and value networks.
        normalize: normalise ``observation`` and ``desired_goal`` by running means and variances
            (Stable-Baselines3's ``VecNormalize``; goals differ by centimetres, in m, without it).
    """

    name: str = param(constraint=Anything(str), doc="Preset name.")
    algorithm: Literal["sac", "ppo"] = param(
        constraint=Options(("sac", "ppo")), doc="Stable-Baselines3 algorithm."
    )
    her: Mapping[str, Any] | None = param(
        None, constraint=Anything(Mapping, allow_none=True), doc="HER keyword arguments (SAC)."
    )
    env: Mapping[str, Any] = field(
        default_factory=dict, metadata={"constraint": Anything(Mapping), "doc": "Env options."}
    )
    hyperparameters: Mapping[str, Any] = field(
        default_factory=dict, metadata={"constraint": Anything(Mapping), "doc": "SB3 arguments."}
    )
    net_arch: tuple[int, ...] = param(
        (64, 64), constraint=Sequence_(Interval(int, 1, 65536), 1, 16), doc="Hidden layer sizes."
    )
    normalize: bool = param(True, constraint=Options((True, False)), doc="VecNormalize.")

    def __post_init__(self) -> None:
        if isinstance(self.net_arch, list):
            object.__setattr__(self, "net_arch", tuple(self.net_arch))
        validate_fields(self)
        if not self.name.strip():
            raise ParameterError(
                f"The 'name' parameter of RLMethod must be a non-empty string. Got {self.name!r} "
                f"instead."
            )
        if self.her is not None and self.algorithm != "sac":
            raise ParameterError(
                f"The 'her' parameter of RLMethod must be None for algorithm {self.algorithm!r} "
                f"(hindsight replay is SAC's). Got {dict(self.her)!r} instead."
            )
        unknown = [k for k in self.env if k not in ENV_OPTIONS]
        if unknown:
            raise ParameterError(
                f"The 'env' parameter of RLMethod may set only {list(ENV_OPTIONS)}. Got "
                f"{unknown[0]!r} instead."
            )
        for name in ("her", "env", "hyperparameters"):
            table = getattr(self, name)
            if table is not None and not all(isinstance(k, str) for k in table):
                raise ParameterError(
                    f"The {name!r} parameter of RLMethod must be a table with string keys. Got "
                    f"{dict(table)!r} instead."
                )
            object.__setattr__(self, name, _frozen(table))

    def to_dict(self) -> dict[str, Any]:
        """Plain data of this preset (for records)."""
        return {
            "name": self.name,
            "algorithm": self.algorithm,
            "her": None if self.her is None else dict(self.her),
            "env": dict(self.env),
            "hyperparameters": dict(self.hyperparameters),
            "net_arch": list(self.net_arch),
            "normalize": self.normalize,
        }


_SAC = {
    "learning_rate": 1e-3,
    "buffer_size": 200_000,
    "learning_starts": 200,
    "batch_size": 256,
    "tau": 0.05,
    "gamma": 0.95,
    "train_freq": 1,
    "gradient_steps": 1,
    "ent_coef": 0.05,  # automatic tuning drove the policy off the skin (docs/gym.md)
}
_HER = {"n_sampled_goal": 4, "goal_selection_strategy": "future"}
_PPO = {
    "learning_rate": 3e-4,
    "n_steps": 256,
    "batch_size": 64,
    "n_epochs": 10,
    "gamma": 0.95,
    "gae_lambda": 0.95,
    "ent_coef": 0.0,
}
_ABSOLUTE = {"action": "absolute"}
_DELTA = {"action": "delta"}


def _presets() -> dict[str, RLMethod]:
    delta_tip = {**_DELTA, "observe_tip": True}
    return {
        "sac-her": RLMethod(
            name="sac-her",
            algorithm="sac",
            her=dict(_HER),
            env={**delta_tip, "reward_type": "sparse"},
            hyperparameters=dict(_SAC),
        ),
        "sac-her-dense": RLMethod(
            name="sac-her-dense",
            algorithm="sac",
            her=dict(_HER),
            env={**delta_tip, "reward_type": "dense"},
            hyperparameters=dict(_SAC),
        ),
        "sac-her-absolute": RLMethod(
            name="sac-her-absolute",
            algorithm="sac",
            her=dict(_HER),
            env={**_ABSOLUTE, "reward_type": "sparse"},
            hyperparameters=dict(_SAC),
        ),
        "ppo": RLMethod(
            name="ppo",
            algorithm="ppo",
            env={**_ABSOLUTE, "reward_type": "dense"},
            hyperparameters=dict(_PPO),
        ),
        "ppo-delta": RLMethod(
            name="ppo-delta",
            algorithm="ppo",
            env={**delta_tip, "reward_type": "dense"},
            hyperparameters=dict(_PPO),
        ),
    }


METHODS: Mapping[str, RLMethod] = MappingProxyType(_presets())
"""The named RL presets (read-only; the one place to add a new one)."""


def method_names() -> tuple[str, ...]:
    """Names of the RL presets."""
    return tuple(METHODS)


def get_method(name: str) -> RLMethod:
    """The RL preset called ``name``."""
    if name not in METHODS:
        close = difflib.get_close_matches(str(name), list(METHODS), n=1)
        hint = f" Did you mean {close[0]!r}?" if close else ""
        raise ValueError(
            f"The 'method' parameter must be one of {list(METHODS)}. Got {name!r} instead.{hint}"
        )
    return METHODS[name]
