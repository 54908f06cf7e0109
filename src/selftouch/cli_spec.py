"""Writes ``cli_table.json``: what the ``selftouch`` parser needs from the heavy modules, as data.

Building the parser must not import the experiment config, the strategy registries or the body
(they pull in NumPy, MuJoCo, cma and SciPy: seconds before ``--help`` answers). So the parser reads
``selftouch/cli_table.json``, which this module computes from the real registries: every
ExperimentConfig field's option (flags, group, type, choices, help), the strategy and study preset
names, the Nao's skin parts and projections and the execution defaults. A test checks that the file
equals what :func:`compute` gives; after changing a config field, a strategy or a preset, run::

    python -m selftouch.cli_spec    # rewrites src/selftouch/cli_table.json
"""

from __future__ import annotations

import dataclasses
import functools
import json
import sys
from pathlib import Path
from typing import Any

__all__ = ["TABLE_PATH", "load_table", "option_name", "compute", "render", "main"]

#: The generated table, read by ``selftouch.cli`` (package data).
TABLE_PATH = Path(__file__).with_name("cli_table.json")

#: ExperimentConfig fields whose option is not ``--<field-name>``.
RENAMED = {"n_trials": "--trials", "n_iterations": "--iterations"}
#: Further options of a field: an RL strategy's budget is its number of movements.
ALIASES = {"n_iterations": ("--budget",)}
#: The option groups of ``run`` / ``study`` (the strategy group is the strategy and its overrides,
#: ``budget`` every other field).
GROUPS = {
    "task": (
        "label",
        "body",
        "hand",
        "part",
        "resolution",
        "projection",
        "metric",
        "goal_padding",
        "neck",
    ),
    "body": ("mode", "collisions", "motor_noise", "start_jitter"),
}


@functools.cache
def load_table() -> dict[str, Any]:
    """The table written by :func:`main` (read once; imports nothing heavy)."""
    return json.loads(TABLE_PATH.read_text(encoding="utf-8"))


def option_name(field: str) -> str:
    """The CLI option of an ExperimentConfig field, e.g. ``--motor-noise``, ``--trials``."""
    return RENAMED.get(field, "--" + field.replace("_", "-"))


def _option_kwargs(field: dataclasses.Field, strategies: list[str]) -> dict[str, Any]:
    """argparse keyword arguments of an ExperimentConfig field, from its constraint and doc; the
    type is a name (``int``, ``float``, ``bool``, ``cells``) that ``selftouch.cli`` maps."""
    from selftouch.validation import Interval, Options

    constraint = field.metadata["constraint"]
    default = field.default
    shown = "the strategy's" if default is None and field.name != "label" else repr(default)
    if field.name == "label":
        shown = "<task>__<strategy>[@variant]"
    doc = str(field.metadata.get("doc", "")).rstrip(".")
    doc = doc.split("; None = ")[0]
    kwargs: dict[str, Any] = {"help": f"{doc} (default: {shown})".replace("%", "%%")}
    if field.name == "cells":
        kwargs.update(type="cells", metavar="MxN")
    elif isinstance(constraint, Interval):
        kwargs.update(type=constraint.kind.__name__, metavar="N" if constraint.kind is int else "X")
    elif isinstance(constraint, Options):
        values = [v for v in constraint.values if v is not None]
        if values and all(isinstance(v, bool) for v in values):
            kwargs.update(type="bool", metavar="true|false")
        elif field.name == "strategy":
            kwargs.update(metavar="STRATEGY")
        else:
            kwargs.update(choices=values)
    elif field.name == "strategy":
        kwargs.update(choices=strategies, metavar="STRATEGY")
        kwargs["help"] += "; one of: " + ", ".join(strategies)
    else:
        kwargs.update(metavar="NAME")
    return kwargs


def compute() -> dict[str, Any]:
    """The table, from the real config, registries, presets and body (imports them all)."""
    from selftouch.experiments.config import STRATEGY_OVERRIDES, ExperimentConfig
    from selftouch.experiments.parallel import DEFAULT_SCHEDULER_TIMEOUT, DEFAULT_WORKER_TIMEOUT
    from selftouch.experiments.presets import study_preset_names
    from selftouch.exploration import strategy_names
    from selftouch.exploration.modular_configs import modular_strategy_names
    from selftouch.rl.methods import method_names
    from selftouch.robot.nao import DEFAULT_MOTOR_NOISE, NAO, PROJECTIONS
    from selftouch.validation import flat_fields

    strategies = [*strategy_names(), *modular_strategy_names(), *method_names()]
    fields = {f.name: f for f in flat_fields(ExperimentConfig)}
    named = {**GROUPS, "strategy": ("strategy", *STRATEGY_OVERRIDES)}
    placed = {name for names in named.values() for name in names}
    groups = {**named, "budget": tuple(n for n in fields if n not in placed)}
    options = [
        {
            "group": group,
            "field": name,
            "flags": [option_name(name), *ALIASES.get(name, ())],
            "kwargs": _option_kwargs(fields[name], strategies),
        }
        for group, names in groups.items()
        for name in names
    ]
    return {
        "experiment_options": options,
        "strategies": strategies,
        "study_presets": study_preset_names(),
        "scheduler_timeout": DEFAULT_SCHEDULER_TIMEOUT,
        "worker_timeout": DEFAULT_WORKER_TIMEOUT,
        "nao_parts": list(NAO.part_names),
        "projections": {part: list(names) for part, names in PROJECTIONS.items()},
        "default_motor_noise": DEFAULT_MOTOR_NOISE,
    }


def render(table: dict[str, Any]) -> str:
    """The table as the text of ``cli_table.json``."""
    return json.dumps(table, indent=1, ensure_ascii=False) + "\n"


def main() -> int:
    """Rewrite ``cli_table.json`` from the registries; print whether it changed."""
    text = render(compute())
    old = TABLE_PATH.read_text(encoding="utf-8") if TABLE_PATH.exists() else None
    if old == text:
        print(f"{TABLE_PATH} is up to date")
        return 0
    TABLE_PATH.write_text(text, encoding="utf-8")
    print(f"wrote {TABLE_PATH}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
