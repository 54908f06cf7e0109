"""The shipped reachability table of the iCub tasks: per part and taxel, how the right hand touches it.

``data/icub_reachability.json`` is computed by ``benchmarks/icub_reachability.py`` (the sampling
static search and the noisy physical movement search of :mod:`selftouch.simulation.reachability`
on :func:`~selftouch.simulation.icub_task.make_icub_task`'s tasks) and read with
:func:`icub_taxel_classes`. The classes are the Nao table's
(:data:`~selftouch.simulation.reachability_table.TAXEL_CLASSES`); the iCub's hand has no pen, so
``pen-rest`` does not occur and ``other-link-rest`` means "the hand, held still". A table made for
another iCub task version (model, ``icub-models`` version, revision) gives ``None``: unknown.
"""

from __future__ import annotations

import functools
import json
from importlib import resources
from typing import Any

from selftouch.simulation.reachability_table import REACHABLE_CLASSES

__all__ = [
    "ICUB_TABLE_FILE",
    "load_icub_table",
    "icub_setting_key",
    "icub_taxel_classes",
    "icub_table_reachable",
]

#: The table's file name in the package's ``simulation/data``.
ICUB_TABLE_FILE = "icub_reachability.json"


@functools.cache
def load_icub_table() -> dict[str, Any]:
    """The shipped table: ``{"task_version", "method", "settings": {key: {..., "classes"}}}``."""
    files = resources.files("selftouch.simulation").joinpath("data", ICUB_TABLE_FILE)
    data: dict[str, Any] = json.loads(files.read_text("utf-8"))
    return data


def icub_setting_key(part: str, collisions: str = "hand") -> str:
    """The table's key of an iCub task setting: ``"right-torso@hand"``."""
    return f"right-{part}@{collisions}"


def icub_taxel_classes(
    part: str, task_version: str, collisions: str = "hand"
) -> tuple[str, ...] | None:
    """Per taxel its class, or ``None`` when the table lacks the setting or ``task_version``."""
    table = load_icub_table()
    if table.get("task_version") != task_version:
        return None
    entry = table.get("settings", {}).get(icub_setting_key(part, collisions))
    return None if entry is None else tuple(entry["classes"])


def icub_table_reachable(
    part: str, task_version: str, collisions: str = "hand"
) -> list[bool] | None:
    """Per taxel whether the table counts it reachable (not ``never``), or ``None`` (unknown)."""
    classes = icub_taxel_classes(part, task_version, collisions)
    return None if classes is None else [c in REACHABLE_CLASSES for c in classes]
