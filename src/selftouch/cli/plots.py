"""``selftouch plot`` and ``selftouch report``: the CLI hook of the plots package.

The main CLI (``selftouch.cli``) calls :func:`add_commands` with its sub-parser collection; each
sub-command stores its handler as ``func`` in the parsed namespace, and the handler returns the exit
code (0 success, 2 bad results directory or argument). This module also runs on its own:
``python -m selftouch.cli.plots plot RESULTS``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from selftouch.plots.load import Results

__all__ = ["add_commands", "plot_command", "report_command", "main"]

_FORMATS = {"png": ("png",), "pdf": ("pdf",), "both": ("png", "pdf")}


def _error(message: str) -> int:
    print(f"selftouch: error: {message}", file=sys.stderr)
    return 2


def _print_notes(results: Results) -> None:
    """One line per skipped trial or missing file, then the count of skipped trials."""
    for w in results.warnings:
        print(f"selftouch: note: {w}", file=sys.stderr)
    counts = results.skipped_counts
    if counts:
        parts = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
        print(
            f"selftouch: note: {sum(counts.values())} trial(s) skipped ({parts}); "
            f"{results.n_trials} complete trial(s) used.",
            file=sys.stderr,
        )


def plot_command(args: argparse.Namespace) -> int:
    """Draw every figure of ``args.results`` into ``RESULTS/figures/``; print the paths."""
    from selftouch.plots.draw import plot_results
    from selftouch.plots.load import ResultsError, load_results

    try:
        results = load_results(args.results)
        paths = plot_results(Path(args.results), formats=_FORMATS[args.format], results=results)
    except ResultsError as exc:
        return _error(str(exc))
    except OSError as exc:
        return _error(f"cannot write the figures: {exc}")
    _print_notes(results)
    for p in paths:
        print(p)
    return 0


def report_command(args: argparse.Namespace) -> int:
    """Write the report of ``args.results`` (drawing missing figures); print its path."""
    from selftouch.plots.load import ResultsError, load_results
    from selftouch.plots.report import write_report

    out = args.out
    if out is not None and Path(out).is_dir():
        return _error(
            f"--out '{out}' is a directory; give a file name, e.g. {out}/report.{args.format}."
        )
    try:
        results = load_results(args.results)
        path = write_report(
            Path(args.results), args.format, out=out, redraw=args.redraw, results=results
        )
    except ResultsError as exc:
        return _error(str(exc))
    except OSError as exc:
        return _error(f"cannot write the report: {exc}")
    _print_notes(results)
    print(path)
    return 0


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``plot``, ``report`` and ``replay`` sub-commands to the main CLI's sub-parsers."""
    from selftouch.cli.replay import add_commands as add_replay_commands

    add_replay_commands(subparsers)
    p = subparsers.add_parser(
        "plot",
        help="draw the figures of a results directory (PNG and PDF)",
        description=(
            "Draw every figure of a study, experiment or trial directory into RESULTS/figures/: "
            "MRE vs iterations and vs movements, touches per 100 iterations, a summary of the "
            "final evaluation, the observation space after the last iteration and the DGB "
            "interest maps; for whole-body experiments the module-choice proportions over "
            "iterations, per module the test taxels reached exactly and the MRE against "
            "iterations and against the iterations spent on the module, and every module's goal "
            "space per strategy. "
            "Only complete trials are used (every file listed in meta.json present with its "
            "checksum); a damaged or unfinished trial is skipped with a note."
        ),
    )
    p.add_argument("results", metavar="RESULTS", help="the directory printed by `selftouch run`")
    p.add_argument(
        "--format",
        choices=sorted(_FORMATS),
        default="both",
        help="file format(s) of the figures: png (200 dpi), pdf or both (default: both)",
    )
    p.set_defaults(func=plot_command)

    r = subparsers.add_parser(
        "report",
        help="write a Markdown, HTML or JSON report of a results directory",
        description=(
            "Write a report: first the paper's findings (its six and its MRE claims), the ablation studies' and the "
            "whole-body study's findings checked on the data (each with its rule, statistic, "
            "p-value Holm-corrected over all of them together, and n; 'too few trials' below 5 "
            "trials per group), then the figures and per setting the final MRE, test taxels "
            "reached (exact / with error / unreached), exact and touch rates, touches and "
            "movements per strategy with bootstrap 95 % CIs and Welch t-tests against the best "
            "strategy; per whole-body setting the module the agent turned to first, AMB against "
            "random and fixed module choice, a per-module table and figures. html is one "
            "self-contained file (figures embedded); json writes the findings as a list of "
            "records. Missing figures are drawn first (not for json)."
        ),
    )
    r.add_argument("results", metavar="RESULTS", help="the directory printed by `selftouch run`")
    r.add_argument(
        "--format",
        choices=["md", "html", "json"],
        default="md",
        help="report format: md, html (self-contained) or json (the findings) (default: md)",
    )
    r.add_argument(
        "--out",
        metavar="FILE",
        default=None,
        help="report file (default: RESULTS/report.<format>)",
    )
    r.add_argument(
        "--redraw", action="store_true", help="redraw the figures even if they already exist"
    )
    r.set_defaults(func=report_command)


def main(argv: Sequence[str] | None = None) -> int:
    """Stand-alone entry point with only the ``plot`` and ``report`` commands."""
    parser = argparse.ArgumentParser(prog="selftouch")
    sub = parser.add_subparsers(dest="command", required=True)
    add_commands(sub)
    args = parser.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
