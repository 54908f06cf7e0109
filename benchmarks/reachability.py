"""Which taxels the acting hand can touch: regenerates the shipped reachability table.

Usage: python benchmarks/reachability.py [--movements 5000] [--directed 10000] [--block 500]
       [--seed 0] [--collisions hand all] [--parts torso-low ...] [--reuse-static] [--out FILE]
       [--from-table]

For the right hand on torso and head, low and high resolution, under each collision rule, every
taxel gets one class (``selftouch.simulation.reachability_table``): ``pen-rest`` (some posture
held still makes the pen touch it), ``other-link-rest`` (another geom of the hand, at rest),
``movement`` (touched by movements only) or ``never``. The static search is
``simulation.reachability.static_search`` (sampling, refinement and inverse kinematics of the pen
tip; no geom of the arm more than 7 mm deep); the movement search is
``simulation.reachability.movement_search``: ``--movements`` noisy physical movements (motor noise
0.01 rad, the default) in blocks of ``--block``, to targets uniform over the joint limits, within
1 rad of home, and steps of 0.15 rad from commands that touched, then ``--directed`` movements
searching as goal babbling would for the taxels not found yet (the stored touch nearest to a
missing taxel plus 0.02-0.4 rad of noise, ``DIRECTED_SIGMAS``). The table is written to
``src/selftouch/simulation/data/reachability.json`` with, per block, the taxels first touched in
it and how many of them no posture at rest reaches (the budget is enough when the last blocks add
none). ``--from-table`` prints the shipped
table without computing. The LAST line is one JSON object: ``{"torso-low": {"taxels",
"reachable", "never_touched", "classes"}, ..., "collisions": "hand", "collisions-all": {...},
"task_version": ...}`` (the top-level settings are the default collision rule, ``hand``).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from selftouch.simulation import TASK_VERSION, make_nao_task
from selftouch.simulation.reachability import DIRECTED_SIGMAS, movement_search, static_search
from selftouch.simulation.reachability_table import TABLE_FILE, load_table, setting_key

OUT = Path(__file__).resolve().parents[1] / "src" / "selftouch" / "simulation" / "data" / TABLE_FILE
SETTINGS = [(p, r) for p in ("torso", "head") for r in ("low", "high")]


def classify(
    task: Any,
    static_rng: np.random.Generator,
    movement_rng: np.random.Generator,
    args: argparse.Namespace,
    at_rest: tuple[np.ndarray, np.ndarray] | None = None,
) -> dict[str, Any]:
    """Per taxel of ``task``'s part: its class, movement touches and saturation curve, and the
    seconds; ``at_rest`` (pen, other link) replaces the static search."""
    start = time.perf_counter()
    if at_rest is None:
        samples = {k: getattr(args, k) for k in ("n_samples", "n_refine") if hasattr(args, k)}
        at_rest = static_search(task, rng=static_rng, **samples)
    by_pen, by_other = at_rest
    static_s = time.perf_counter() - start
    counts, first = movement_search(
        task,
        rng=movement_rng,
        n_movements=args.movements,
        block=args.block,
        directed=args.directed,
        known=by_pen | by_other,
    )
    blocks = -(-(args.movements + args.directed) // args.block)
    rest = by_pen | by_other
    # saturation: per block, the taxels first touched in it, and those among them no static
    # posture reaches (the ones the movement search adds to the table)
    classes = np.where(
        by_pen,
        "pen-rest",
        np.where(by_other, "other-link-rest", np.where(counts > 0, "movement", "never")),
    )
    return {
        "classes": [str(c) for c in classes],
        "movement_touches": [int(c) for c in counts],
        "new_per_block": [int((first == b).sum()) for b in range(blocks)],
        "new_beyond_rest_per_block": [int(((first == b) & ~rest).sum()) for b in range(blocks)],
        "movements": args.movements,
        "directed": args.directed,
        "static_seconds": round(static_s, 1),
        "movement_seconds": round(time.perf_counter() - start - static_s, 1),
    }


def measure(
    part: str, resolution: str, collisions: str, args: argparse.Namespace, old: dict[str, Any]
) -> dict[str, Any]:
    """One setting's classes, saturation curve and seconds."""
    task = make_nao_task(part=part, resolution=resolution, collisions=collisions)
    static_rng, movement_rng = np.random.default_rng(args.seed).spawn(2)
    entry = old.get(setting_key("right", part, resolution, collisions))
    at_rest = None
    if args.reuse_static and entry is not None:  # the static search is deterministic given seed
        at_rest = (
            np.array([c == "pen-rest" for c in entry["classes"]]),
            np.array([c == "other-link-rest" for c in entry["classes"]]),
        )
    found = classify(task, static_rng, movement_rng, args, at_rest)
    return {
        "hand": "right",
        "part": part,
        "resolution": resolution,
        "collisions": collisions,
        **found,
    }


def write(table: dict[str, Any], out: Path) -> None:
    """Write the table atomically."""
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps(table, indent=1) + "\n", encoding="utf-8")
    os.replace(tmp, out)


def summary(entry: dict[str, Any]) -> dict[str, Any]:
    """``taxels``, ``reachable``, ``never_touched`` and the count per class of one setting."""
    classes = entry["classes"]
    never = [i for i, c in enumerate(classes) if c == "never"]
    counts = {c: classes.count(c) for c in ("pen-rest", "other-link-rest", "movement", "never")}
    return {
        "taxels": len(classes),
        "reachable": len(classes) - len(never),
        "never_touched": never,
        "classes": counts,
    }


def main() -> None:
    """Regenerate (or read) the table and print it with the JSON line."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--movements", type=int, default=5000)
    parser.add_argument("--block", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--collisions", nargs="+", choices=("hand", "all"), default=["hand", "all"])
    parser.add_argument("--directed", type=int, default=10000)
    parser.add_argument("--parts", nargs="+", default=[f"{p}-{r}" for p, r in SETTINGS])
    parser.add_argument(
        "--reuse-static",
        action="store_true",
        help="take the at-rest classes from the current table (same seed: the same result)",
    )
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--from-table", action="store_true", help="print the shipped table")
    args = parser.parse_args()
    try:
        old = json.loads(OUT.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        old = {}
    if old.get("task_version") != TASK_VERSION:
        old = {}
    if args.from_table:
        table = load_table()
    else:
        table = {
            "task_version": TASK_VERSION,
            "method": (
                "static_search(seed spawn 0: 1000 samples, 4 refinements, IK of the pen tip) + "
                f"movement_search(seed spawn 1: {args.movements} noisy physical movements, then "
                f"{args.directed} directed ones at noise {DIRECTED_SIGMAS} rad in turn, blocks of "
                f"{args.block}); "
                f"benchmarks/reachability.py --seed {args.seed}; each setting records its own "
                "budget (movements, directed)"
            ),
            # settings not measured now (--parts, --collisions) keep their current entries
            "settings": dict(old.get("settings", {})),
        }
        for collisions in args.collisions:
            for part, resolution in SETTINGS:
                if f"{part}-{resolution}" not in args.parts:
                    continue
                entry = measure(part, resolution, collisions, args, old.get("settings", {}))
                table["settings"][setting_key("right", part, resolution, collisions)] = entry
                write(table, args.out)  # after each setting: a long run keeps what it measured
                print(
                    f"{part}-{resolution} @{collisions}: static {entry['static_seconds']} s, "
                    f"movements {entry['movement_seconds']} s; newly touched per block "
                    f"{entry['new_per_block']}, of them not found at rest "
                    f"{entry['new_beyond_rest_per_block']}",
                    flush=True,
                )
    print(f"task version {table['task_version']}")
    print(
        f"{'setting':>18} {'taxels':>6} {'pen':>4} {'other':>5} {'moves':>5} {'never':>5}  "
        "never-touched taxels"
    )
    result: dict[str, Any] = {}
    for key, entry in table["settings"].items():
        s = summary(entry)
        c = s["classes"]
        shown = " ".join(map(str, s["never_touched"][:24])) + (
            " ..." if len(s["never_touched"]) > 24 else ""
        )
        print(
            f"{key:>18} {s['taxels']:6d} {c['pen-rest']:4d} {c['other-link-rest']:5d} "
            f"{c['movement']:5d} {c['never']:5d}  {shown}"
        )
        name = f"{entry['part']}-{entry['resolution']}"
        if entry["collisions"] == "hand":
            result[name] = s
        else:
            result.setdefault(f"collisions-{entry['collisions']}", {})[name] = s
    result["collisions"] = "hand"
    result["task_version"] = table["task_version"]
    print(json.dumps(result))


if __name__ == "__main__":
    main()
