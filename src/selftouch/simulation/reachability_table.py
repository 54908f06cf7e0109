"""The shipped reachability table: per task setting and taxel, how the acting hand can touch it.

``data/reachability.json`` is computed once by ``benchmarks/reachability.py`` (a thorough static
search and a large noisy physical movement search, :mod:`selftouch.simulation.reachability`) and
read by every run (``taxels.csv``'s ``reachable`` column), the report and the figures. Per
(task version, collision rule, hand, part, resolution), each taxel has one class:

- ``pen-rest``: some posture held still makes the pen (its tip or shaft) touch it;
- ``other-link-rest``: not the pen, but some posture held still makes another geom of the hand
  (the hand, the wrist casing, its skin) touch it;
- ``movement``: no posture found at rest, but movements touched it;
- ``never``: never touched by the whole search (counted unreachable).

A setting missing from the table (the left hand, the wrists) or a table made for another task
version gives ``None``: reachability unknown.
"""

from __future__ import annotations

import functools
import json
from importlib import resources
from typing import Any

__all__ = [
    "TAXEL_CLASSES",
    "REACHABLE_CLASSES",
    "TABLE_FILE",
    "load_table",
    "setting_key",
    "taxel_classes",
    "table_reachable",
]

#: The classes of a taxel, from the easiest to touch to never touched.
TAXEL_CLASSES = ("pen-rest", "other-link-rest", "movement", "never")
#: The classes counted reachable.
REACHABLE_CLASSES = frozenset(TAXEL_CLASSES[:3])
#: The table's file name in the package's ``simulation/data``.
TABLE_FILE = "reachability.json"


@functools.cache
def load_table() -> dict[str, Any]:
    """The shipped table: ``{"task_version", "method", "settings": {key: {..., "classes"}}}``."""
    text = resources.files("selftouch.simulation").joinpath("data", TABLE_FILE).read_text("utf-8")
    data: dict[str, Any] = json.loads(text)
    return data


def setting_key(hand: str, part: str, resolution: str, collisions: str) -> str:
    """The table's key of a setting: ``"right-torso-low@hand"``."""
    return f"{hand}-{part}-{resolution}@{collisions}"


def taxel_classes(hand: str, part: str, resolution: str, collisions: str) -> tuple[str, ...] | None:
    """Per taxel its class (:data:`TAXEL_CLASSES`), or ``None`` when the table has no such
    setting or was made for another task version."""
    from selftouch.simulation.task import TASK_VERSION

    table = load_table()
    if table.get("task_version") != TASK_VERSION:
        return None
    entry = table.get("settings", {}).get(setting_key(hand, part, resolution, collisions))
    return None if entry is None else tuple(entry["classes"])


def table_reachable(hand: str, part: str, resolution: str, collisions: str) -> list[bool] | None:
    """Per taxel whether the table counts it reachable (not ``never``), or ``None`` (unknown)."""
    classes = taxel_classes(hand, part, resolution, collisions)
    return None if classes is None else [c in REACHABLE_CLASSES for c in classes]
