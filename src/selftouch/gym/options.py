"""The options of :class:`~selftouch.gym.env.SelfTouchEnv`: the env's own, checked here, and its task's
(a :class:`~selftouch.simulation.spec.TaskSpec`, checked there)."""

from __future__ import annotations

import dataclasses
import os
import sys
from typing import Any

from gymnasium import error as gym_error

from selftouch.simulation.spec import TaskSpec, single_part_spec
from selftouch.simulation.task import SelfTouchTask
from selftouch.validation import Interval, Options, ParameterError

__all__ = [
    "display_available",
    "build_task_spec",
    "check_env_options",
    "env_robot",
    "TASK_ARGUMENTS",
    "ROBOTS",
]


def display_available() -> bool:
    """Whether an interactive window can be opened (a display on Linux; assumed elsewhere)."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _check(name: str, value: Any, constraint: Interval | Options) -> None:
    if not constraint.check(value):
        raise ParameterError(
            f"The {name!r} parameter of SelfTouchEnv must be {constraint.describe()}. "
            f"Got {value!r} instead."
        )


#: The env's task arguments and their defaults (``task_spec`` replaces them all).
TASK_ARGUMENTS = {"hand": "right", "part": "torso", "resolution": "low", "mode": None}
#: The bodies the env runs: the Nao (its pen) and the iCub (its right hand, the ``icub`` extra).
ROBOTS = ("nao", "icub")


def env_robot(init: dict[str, Any]) -> str:
    """The env's body: ``robot``, else the ``task_spec``'s or the ``task``'s, else the Nao."""
    if init.get("robot") is not None:
        return str(init["robot"])
    for source in (init.get("task_spec"), getattr(init.get("task"), "spec", None)):
        if isinstance(source, TaskSpec):
            return source.body
    return "nao"


def build_task_spec(init: dict[str, Any]) -> TaskSpec:
    """The env's task: ``task_spec``, or one hand and part with ``task_options`` for the rest."""
    spec = init.get("task_spec")
    robot = env_robot(init)
    if spec is None:
        values: dict[str, Any] = {**(init.get("task_options") or {})}
        for name, default in TASK_ARGUMENTS.items():
            value = init.get(name, default)
            if name != "mode" or value is not None:  # mode None: the task's default
                values[name] = value
        if robot == "icub":
            return _icub_spec(values)
        return single_part_spec("SelfTouchEnv", **values)
    if not isinstance(spec, TaskSpec):
        raise ParameterError(
            f"The 'task_spec' parameter of SelfTouchEnv must be a TaskSpec or None. "
            f"Got {type(spec).__name__} instead."
        )
    for name, default in {**TASK_ARGUMENTS, "task_options": None}.items():
        if init.get(name, default) not in (default, {}):
            raise ParameterError(
                f"The {name!r} parameter of SelfTouchEnv must be {default!r} with a task_spec (the "
                f"spec holds the whole task). Got {init[name]!r} instead."
            )
    if spec.body == "icub":
        return TaskSpec.build("SelfTouchEnv", **dataclasses.asdict(spec))
    return single_part_spec("SelfTouchEnv", **dataclasses.asdict(spec))


def _icub_spec(values: dict[str, Any]) -> TaskSpec:
    """The iCub task of the env's arguments (its parts and hand checked by the spec)."""
    if values.get("body", "icub") != "icub":
        raise ParameterError(
            f"The 'body' task option of SelfTouchEnv must be 'icub' with robot='icub' (or left "
            f"out). Got {values['body']!r} instead."
        )
    return TaskSpec.build("SelfTouchEnv", **{**values, "body": "icub"})


def _check_robot(init: dict[str, Any], render_modes: list[str]) -> None:
    """Refuse a body the env does not run, and a ``robot`` that contradicts the task given."""
    _check("robot", init.get("robot"), Options((None, *ROBOTS)))
    robot = env_robot(init)
    for name in ("task_spec", "task"):
        source = init.get(name)
        spec = source if name == "task_spec" else getattr(source, "spec", None)
        if not isinstance(spec, TaskSpec):
            continue
        if spec.body not in ROBOTS:
            raise ParameterError(
                f"The {name!r} parameter of SelfTouchEnv must be of a body in {list(ROBOTS)}. "
                f"Got one of body {spec.body!r} instead."
            )
        if spec.body != robot:
            raise ParameterError(
                f"The 'robot' parameter of SelfTouchEnv must be {spec.body!r} or None with a "
                f"{name} of body {spec.body!r}. Got {init.get('robot')!r} instead."
            )
    if robot == "icub" and init.get("render_mode") == "human":
        raise ParameterError(
            "The 'render_mode' parameter of SelfTouchEnv must be None or 'rgb_array' with "
            "robot='icub' (the interactive viewer draws the Nao only). Got 'human' instead."
        )


def check_env_options(init: dict[str, Any], render_modes: list[str]) -> None:
    """Refuse a bad option of the env itself (the task's are checked by its TaskSpec)."""
    _check_robot(init, render_modes)
    _check("mode", init["mode"], Options((None, "fast", "physical")))
    _check("targets", init["targets"], Options(("all", "test")))
    _check("action", init["action"], Options(("absolute", "delta")))
    _check("reward_type", init["reward_type"], Options(("sparse", "dense")))
    threshold = Interval(float, 0, None, "neither", True)
    _check("distance_threshold", init["distance_threshold"], threshold)
    _check("max_steps", init["max_steps"], Interval(int, 1, 1000, allow_none=True))
    if init["action"] == "absolute" and init["max_steps"] not in (None, 1):
        raise ParameterError(
            f"The 'max_steps' parameter of SelfTouchEnv must be 1 or None with "
            f"action='absolute' (an episode is one movement). Got {init['max_steps']!r} instead."
        )
    _check("max_delta", init["max_delta"], Interval(float, 0, 10, "right"))
    _check("observe_tip", init["observe_tip"], Options((False, True)))
    _check("observe_taxels", init["observe_taxels"], Options((False, True)))
    if init["render_mode"] == "human" and not display_available():
        raise gym_error.DependencyNotInstalled(
            "render_mode='human' opens a MuJoCo viewer window and needs a display (DISPLAY "
            "is not set); on a machine without a screen use render_mode='rgb_array'."
        )
    _check("render_mode", init["render_mode"], Options((None, *render_modes)))
    _check("width", init["width"], Interval(int, 1, 1600))
    _check("height", init["height"], Interval(int, 1, 1200))
    _check("legend", init["legend"], Options((False, True)))
    if init["legend"] and init["height"] < 120:
        raise ParameterError(
            f"The 'height' parameter of SelfTouchEnv must be at least 120 with legend=True "
            f"(room for the legend band). Got {init['height']!r} instead."
        )
    task, options = init["task"], init["task_options"]
    if task is not None and not isinstance(task, SelfTouchTask):
        raise ParameterError(
            f"The 'task' parameter of SelfTouchEnv must be a SelfTouchTask or None. "
            f"Got {type(task).__name__} instead."
        )
    if options is not None and not isinstance(options, dict):
        raise ParameterError(
            f"The 'task_options' parameter of SelfTouchEnv must be a dict or None. "
            f"Got {type(options).__name__} instead."
        )
