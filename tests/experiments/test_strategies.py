"""The one strategy registry: every name, its kind, its frozen preset, and how overrides apply."""

from __future__ import annotations

import dataclasses

import pytest

from selftouch.experiments import strategies
from selftouch.exploration import get_strategy, strategy_names
from selftouch.exploration.modular import get_modular_strategy, modular_strategy_names
from selftouch.rl import METHODS, RLMethod, get_method, method_names
from selftouch.validation import ParameterError


def test_every_name_once_with_its_kind() -> None:
    assert strategies.names("single-part") == strategy_names()
    assert strategies.names("modular") == modular_strategy_names()
    assert strategies.names("rl") == method_names()
    assert strategies.names() == (*strategy_names(), *modular_strategy_names(), *method_names())
    assert strategies.get("dgb-32x32").preset is get_strategy("dgb-32x32")
    assert strategies.get("amb-dgb").preset is get_modular_strategy("amb-dgb")
    assert strategies.get("sac-her").preset is get_method("sac-her")


def test_overrides_apply_to_single_part_only() -> None:
    resolved = strategies.resolve("dgb-32x32", {"eps": 0.3, "cells": (8, 8)})
    assert resolved.interest.eps == 0.3 and resolved.interest.cells == (8, 8)
    assert strategies.resolve("rgb", {}) is get_strategy("rgb")
    with pytest.raises(ParameterError, match=r"'eps' parameter .* strategy 'rgb' has none"):
        strategies.resolve("rgb", {"eps": 0.3})
    with pytest.raises(ParameterError, match=r"'do_trials' parameter .* direct optimization"):
        strategies.resolve("dgb-32x32", {"do_trials": 3})
    with pytest.raises(ParameterError, match=r"'eps' parameter .* must be None for the rl"):
        strategies.resolve("ppo", {"eps": 0.3})
    with pytest.raises(ParameterError, match=r"Unknown strategy 'dgb-23x23'\. Did you mean"):
        strategies.get("dgb-23x23")


def test_rl_presets_are_validated_and_read_only() -> None:
    preset = METHODS["sac-her"]
    with pytest.raises(TypeError):
        preset.env["action"] = "absolute"  # type: ignore[index]
    with pytest.raises(TypeError):
        METHODS["mine"] = preset  # type: ignore[index]
    with pytest.raises(ParameterError, match=r"'her' parameter of RLMethod must be None"):
        dataclasses.replace(METHODS["ppo"], her={"n_sampled_goal": 4})
    with pytest.raises(ParameterError, match=r"'env' parameter of RLMethod may set only"):
        dataclasses.replace(preset, env={"hand": "left"})
    with pytest.raises(ParameterError, match=r"'algorithm' parameter of RLMethod"):
        RLMethod(name="x", algorithm="dqn")  # type: ignore[arg-type]
    assert preset.to_dict()["env"] == {
        "action": "delta",
        "observe_tip": True,
        "reward_type": "sparse",
    }
