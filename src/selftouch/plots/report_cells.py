"""Cells of the report's tables: verdict classes, mean \u00b1 sd, figure sources."""

from __future__ import annotations

import base64
import os
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["verdict_class", "pm", "image_src"]


def verdict_class(verdict: str) -> str:
    """The CSS class of a verdict: holds, weak, nothold or na."""
    if verdict == "holds":
        return "holds"
    if verdict.startswith("holds"):
        return "weak"
    return "nothold" if verdict == "does not hold" else "na"


def pm(row: pd.Series, col: str, nd: int) -> str:
    """``mean \u00b1 sd`` of ``col`` in a summary row, ``nd`` decimals (n/a when missing)."""
    mean, sd = row.get(f"{col}_mean", np.nan), row.get(f"{col}_sd", np.nan)
    if not np.isfinite(mean):
        return "n/a"
    return f"{mean:.{nd}f} \u00b1 {sd:.{nd}f}" if np.isfinite(sd) else f"{mean:.{nd}f}"


def image_src(path: Path, fmt: str, out: Path) -> str:
    """A figure as the report refers to it: embedded (html) or a path relative to the report."""
    if fmt == "html":
        from selftouch.experiments.results import MAX_DATA_BYTES, read_bounded

        data = read_bounded(path, MAX_DATA_BYTES)  # a regular file, never a FIFO or a device
        return "data:image/png;base64," + base64.b64encode(data).decode("ascii")
    return Path(os.path.relpath(path, out.parent)).as_posix()
