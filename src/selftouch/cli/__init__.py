"""The ``selftouch`` command line, one module per concern.

:mod:`~selftouch.cli.app` (the parser, ``run``, ``study``, ``check``, :func:`main`),
:mod:`~selftouch.cli.execution` (running a study: checks, failures, signals),
:mod:`~selftouch.cli.spec` (writes ``table.json``, what the parser needs from the registries),
:mod:`~selftouch.cli.plots` (``plot``, ``report``), :mod:`~selftouch.cli.replay` (``replay``'s
options) and :mod:`~selftouch.cli.body` (``skin``, ``reach``, ``show``, ``view``). This package is
the top layer: it imports everything below it, nothing imports it. Importing it imports nothing.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

__all__ = ["main", "build_parser"]


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``selftouch`` command; returns the exit code."""
    from selftouch.cli.app import main as run

    return run(argv)


def build_parser() -> argparse.ArgumentParser:
    """The ``selftouch`` parser with every subcommand."""
    from selftouch.cli.app import build_parser as build

    return build()
