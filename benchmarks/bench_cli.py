"""Start-up time of the command line: ``selftouch --version`` and ``selftouch <command> --help``.

Runs each command ``--runs`` times as a fresh subprocess (the installed ``selftouch`` script next
to this interpreter, else ``python -m selftouch``; one untimed warm-up run each, which also writes
the bytecode caches an installed package has) and times it on the wall clock. Targets (issue 16): ``--version`` <= 0.3 s, every ``<command> --help`` <= 0.6 s on
2 cores. Prints a table (median, min, max per command, the ratio median / target), then as its
LAST line one JSON object ``{"version_s": median, "help_s": max over commands of the median,
"version_ratio": version_s / 0.3, "help_ratio": help_s / 0.6, "help_by_command": {...}, "runs": N,
"load_average": ...}``; a ratio <= 1 meets its target.

    python benchmarks/bench_cli.py             # 15 runs per command (~15 s)
    python benchmarks/bench_cli.py --runs 5
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

VERSION_TARGET_S = 0.3
HELP_TARGET_S = 0.6


def _selftouch() -> list[str]:
    """The command that starts the CLI: the console script beside this Python, else ``-m``."""
    script = Path(sys.executable).with_name("selftouch")
    return [str(script)] if script.exists() else [sys.executable, "-m", "selftouch"]


def _commands() -> list[str]:
    """Every subcommand of the parser."""
    from selftouch.cli import build_parser

    parser = build_parser()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return list(action.choices)
    return []


def _time(argv: list[str], runs: int) -> list[float]:
    """Wall-clock seconds of ``runs`` runs of ``argv`` (after one untimed warm-up run)."""
    # Bytecode caches as an installed package has them (pip compiles them at install).
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    subprocess.run(argv, capture_output=True, check=True, env=env)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(argv, capture_output=True, check=True, env=env)
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    """Time the commands, print the table and the JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15, help="timed runs per command (default 15)")
    args = parser.parse_args()
    base = _selftouch()
    rows = [("--version", base + ["--version"], VERSION_TARGET_S)]
    rows += [(f"{c} --help", base + [c, "--help"], HELP_TARGET_S) for c in _commands()]
    medians: dict[str, float] = {}
    print(f"{' '.join(base)}: {args.runs} runs per command, wall clock, {os.cpu_count()} cores")
    print(f"{'command':<18} {'median s':>9} {'min s':>7} {'max s':>7} {'target s':>9} {'ratio':>6}")
    for name, argv, target in rows:
        times = _time(argv, args.runs)
        medians[name] = median = statistics.median(times)
        print(
            f"{name:<18} {median:>9.3f} {min(times):>7.3f} {max(times):>7.3f} {target:>9.1f} "
            f"{median / target:>6.2f}"
        )
    version_s = medians.pop("--version")
    help_s = max(medians.values())
    print(
        json.dumps(
            {
                "version_s": round(version_s, 3),
                "help_s": round(help_s, 3),
                "version_ratio": round(version_s / VERSION_TARGET_S, 2),
                "help_ratio": round(help_s / HELP_TARGET_S, 2),
                "help_by_command": {k.split()[0]: round(v, 3) for k, v in medians.items()},
                "runs": args.runs,
                "load_average": [round(x, 2) for x in os.getloadavg()],
            }
        )
    )


if __name__ == "__main__":
    main()
