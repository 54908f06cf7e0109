"""Which taxels the iCub's right hand can touch: regenerates the shipped iCub reachability table.

Usage: nice -n 19 python benchmarks/icub_reachability.py [--samples 2000] [--refine 6]
       [--movements 6000] [--directed 4000] [--block 500] [--seed 0] [--parts torso forearm]
       [--out FILE] [--from-table]

For the iCub tasks (``simulation.icub_task.make_icub_task``: the right hand on the chest, and on
the left forearm held at its home posture; collision rule ``hand``, motor noise 0.01 rad), every
taxel gets a class of ``simulation.reachability_table.TAXEL_CLASSES``: ``other-link-rest`` (some
posture held still makes the hand touch it: ``simulation.reachability.static_search``, sampling
and refinement only, the hand having no pen for its inverse kinematics), ``movement`` (touched by
``simulation.reachability.movement_search``'s noisy physical movements only) or ``never``. The
table is written to ``src/selftouch/simulation/data/icub_reachability.json`` with, per block,
the taxels first touched in it (the budget is enough when the last blocks add none); the parts
not run (``--parts``) are kept from the existing table when it has the same task version and
budget. A lower
bound: a taxel never touched may still be reachable. The LAST line is one JSON object:
``{"torso": {"taxels", "reachable", "test_reachable", "classes"}, ..., "task_version"}``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
from reachability import classify, write  # the Nao table's search and writer (this folder)

from selftouch.simulation.icub_reachability import ICUB_TABLE_FILE, icub_setting_key
from selftouch.simulation.icub_task import make_icub_task

OUT = (
    Path(__file__).resolve().parents[1]
    / "src"
    / "selftouch"
    / "simulation"
    / "data"
    / ICUB_TABLE_FILE
)


def measure(part: str, args: argparse.Namespace) -> tuple[dict[str, Any], str]:
    """One part's classes, saturation curve and seconds; and the task version."""
    task = make_icub_task(part=part)
    static_rng, movement_rng = np.random.default_rng(args.seed).spawn(2)
    found = classify(task, static_rng, movement_rng, args)
    entry = {
        "hand": "right",
        "part": part,
        "skin_part": task.part,
        "collisions": "hand",
        **{k: found[k] for k in ("classes", "movement_touches", "new_per_block")},
        "new_beyond_rest_per_block": found["new_beyond_rest_per_block"],
        "test_taxels": list(task.observation_space.test_taxels),
        "samples": args.n_samples,
        "refine": args.n_refine,
        **{k: found[k] for k in ("movements", "directed", "static_seconds", "movement_seconds")},
    }
    return entry, task.version


def summary(entry: dict[str, Any]) -> dict[str, Any]:
    """``taxels``, ``reachable``, ``test_reachable`` and the count per class of one setting."""
    classes = entry["classes"]
    reach = [c != "never" for c in classes]
    tests = entry["test_taxels"]
    return {
        "taxels": len(classes),
        "reachable": sum(reach),
        "test_reachable": f"{sum(reach[t] for t in tests)}/{len(tests)}",
        "classes": {c: classes.count(c) for c in ("other-link-rest", "movement", "never")},
    }


def main() -> None:
    """Regenerate (or read) the table and print it with the JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", dest="n_samples", type=int, default=2000)
    parser.add_argument("--refine", dest="n_refine", type=int, default=6)
    parser.add_argument("--movements", type=int, default=6000)
    parser.add_argument("--directed", type=int, default=4000)
    parser.add_argument("--block", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--parts", nargs="+", choices=("torso", "forearm"), default=["torso", "forearm"]
    )
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--from-table", action="store_true", help="print the shipped table")
    args = parser.parse_args()
    if args.from_table:
        table = json.loads(OUT.read_text(encoding="utf-8"))
    else:
        settings: dict[str, Any] = {}
        version = ""
        for part in args.parts:
            entry, version = measure(part, args)
            settings[icub_setting_key(part)] = entry
            print(
                f"{part}: {summary(entry)} ({entry['static_seconds']} s static, "
                f"{entry['movement_seconds']} s movements); new per block "
                f"{entry['new_per_block']}",
                flush=True,
            )
        try:  # the parts not run now are kept from the table if it has this version and budget
            old = json.loads(args.out.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            old = {}
        if old.get("task_version") == version:
            budget = {"samples": "n_samples", "refine": "n_refine", "movements": "movements"}
            budget["directed"] = "directed"
            for key, entry in old.get("settings", {}).items():
                same = all(entry.get(b) == getattr(args, a) for b, a in budget.items())
                if key not in settings and same:
                    settings[key] = entry
        settings = dict(sorted(settings.items(), key=lambda item: item[0] != "right-torso@hand"))
        table = {
            "task_version": version,
            "method": (
                f"static_search(n_samples={args.n_samples}, n_refine={args.n_refine}) and "
                f"movement_search(n_movements={args.movements}, block={args.block}, "
                f"directed={args.directed}), seed {args.seed}"
            ),
            "settings": settings,
        }
        write(table, args.out)
    line: dict[str, Any] = {e["part"]: summary(e) for e in table["settings"].values()}
    line["task_version"] = table["task_version"]
    print(json.dumps(line))


if __name__ == "__main__":
    main()
