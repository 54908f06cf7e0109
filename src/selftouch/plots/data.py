"""Data work behind the figures and findings: final checkpoints, best tries, the 60 % rule, curves.

Everything here turns :class:`~selftouch.plots.load.Results` frames into smaller frames; nothing
draws. Lengths stay in m (the figures convert to cm).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from .analysis import mean_ci
from .load import Experiment, Results

__all__ = [
    "MIN_REACHED_FRACTION",
    "EXACT_TOLERANCE_M",
    "SUBSAMPLE_SEED",
    "all_notes",
    "final_metrics",
    "final_tests",
    "tests_at_movements",
    "best_tries",
    "classify_targets",
    "taxel_exact_rates",
    "curve",
    "subsample_goals",
    "pick_checkpoints",
    "interest_means",
]

#: A test taxel's error is shown only if it was reached in at least this fraction of trials.
MIN_REACHED_FRACTION = 0.6
#: Errors up to this (m) count as "reached without error".
EXACT_TOLERANCE_M = 1e-6
#: Seed of every subsampling and jitter of the figures (fixed so figures are redrawn identically).
SUBSAMPLE_SEED = 20200831


def all_notes(results: Results) -> list[str]:
    """Every setting's stand-in notes (whole-body ones too); a note not shared by all settings
    names its settings."""
    by_note: dict[str, list[str]] = {}
    settings = [*results.settings, *results.whole_body_settings]
    for s in settings:
        for n in results.notes_of(s):
            by_note.setdefault(n, []).append(results.setting_label(s))
    every = len(settings)
    return [
        n if len(where) == every else f"{', '.join(where)}: {n}" for n, where in by_note.items()
    ]


def final_metrics(results: Results) -> pd.DataFrame:
    """The last checkpoint of every trial, with ``reached = reached_exact + reached_error``."""
    m = results.metrics
    last = m.groupby(["experiment", "trial"])["iteration"].transform("max")
    f = m[m["iteration"] == last].copy()
    f["reached"] = f["reached_exact"] + f["reached_error"]
    f["touches_per_100_movements"] = (
        100 * f["cumulative_touches"] / f["movements"].where(f["movements"] > 0)
    )
    return f.reset_index(drop=True)


def final_tests(results: Results, experiment: Experiment) -> pd.DataFrame:
    """The rows of ``tests.csv`` (every try) at the last checkpoint of every trial of ``experiment``."""
    t = results.tests[results.tests["experiment"] == experiment.name]
    last = t.groupby("trial")["iteration"].transform("max")
    return t[t["iteration"] == last]


def tests_at_movements(results: Results, experiment: Experiment, movements: float) -> pd.DataFrame:
    """The rows of ``tests.csv`` at each trial's last checkpoint with at most ``movements`` movements.

    Trials whose first checkpoint already exceeds ``movements`` contribute no rows.
    """
    m = results.metrics[results.metrics["experiment"] == experiment.name]
    ok = m[m["movements"] <= movements + 1e-9]
    chosen = ok.groupby("trial")["iteration"].max()
    t = results.tests[results.tests["experiment"] == experiment.name]
    keep = t["iteration"].to_numpy() == t["trial"].map(chosen).to_numpy()
    return t[keep]


def best_tries(tests: pd.DataFrame) -> pd.DataFrame:
    """Per trial, checkpoint and target, its best try (the lowest error of the tries that touched).

    Returns:
        One row per ``(trial, iteration, target)``: ``target_u, target_v, n_tries, reached`` (any
        try touched), ``exact`` (some try touched the target taxel itself), ``n_exact`` (tries
        that did) and ``error_m`` (the best try's error; NaN when no try touched).
    """
    keys = ["trial", "iteration", "target"]
    df = tests.assign(
        _hit=tests["reached"].astype(int) >= 0,
        _exact=tests["reached"].astype(int) == tests["target"].astype(int),
        _err=tests["error_m"].where(tests["reached"].astype(int) >= 0),
    )
    g = df.groupby(keys, sort=True)
    out = pd.DataFrame(
        {
            "target_u": g["target_u"].first(),
            "target_v": g["target_v"].first(),
            "n_tries": g.size(),
            "reached": g["_hit"].any(),
            "exact": g["_exact"].any(),
            "n_exact": g["_exact"].sum().astype(int),
            "error_m": g["_err"].min(),
        }
    )
    return out.reset_index()


def classify_targets(
    tests: pd.DataFrame,
    *,
    min_fraction: float = MIN_REACHED_FRACTION,
    tolerance_m: float = EXACT_TOLERANCE_M,
    statistic: str = "mean",
) -> pd.DataFrame:
    """Outcome of every test target over trials: the paper's observation-space rule.

    Per trial a target counts by its best try. A target's error is the mean (the paper's "average
    error"; ``statistic="median"`` for a robust variant) of its best-try error over the trials
    in which some try touched the skin. A target reached in at least ``min_fraction`` of the
    trials is ``"exact"`` if its best try was exact (error at most ``tolerance_m``) in at least
    ``min_fraction`` of the trials, else ``"error"``; the others are ``"unreached"`` and their
    error is not shown (NaN).

    Deviation from the paper, whose "reached with no error" is an average error of 0: with the
    body's motor noise almost no target is exact in every trial, so an average of 0 would leave
    no taxel marked exact however well the learner reaches; the same 60 % rule that decides "reached"
    decides "exact" here (with a deterministic body the two rules agree).

    Args:
        tests: rows of ``tests.csv`` (one checkpoint per trial; one or more trials and tries).
        min_fraction: the fraction of trials a target must be reached in for its error to be shown.
        tolerance_m: errors up to this (m) count as none.
        statistic: ``"mean"`` (the paper) or ``"median"``.

    Returns:
        One row per target: ``target, target_u, target_v, n_trials, n_reached, fraction,
        n_exact`` (trials whose best try was exact), ``error_m`` (NaN when unreached), ``status``.
    """
    if statistic not in ("median", "mean"):
        raise ValueError(f"statistic must be 'mean' or 'median'; got {statistic!r}.")
    cols = [
        "target",
        "target_u",
        "target_v",
        "n_trials",
        "n_reached",
        "fraction",
        "n_exact",
        "error_m",
        "status",
    ]
    if tests.empty:
        return pd.DataFrame(columns=cols)
    best = best_tries(tests)
    g = best.groupby("target", sort=True)
    out = pd.DataFrame(
        {
            "target_u": g["target_u"].first(),
            "target_v": g["target_v"].first(),
            "n_trials": g.size(),
            "n_reached": g["reached"].sum().astype(int),
            "n_exact": g["exact"].sum().astype(int),
        }
    )
    out["fraction"] = out["n_reached"] / out["n_trials"]
    out["error_m"] = best[best["reached"]].groupby("target")["error_m"].agg(statistic)
    shown = out["fraction"] >= min_fraction - 1e-12
    out.loc[~shown, "error_m"] = np.nan
    exact = out["n_exact"] / out["n_trials"] >= min_fraction - 1e-12
    exact |= out["error_m"] <= tolerance_m
    out["status"] = np.where(~shown, "unreached", np.where(exact, "exact", "error"))
    return out.reset_index()[cols]


def taxel_exact_rates(tests: pd.DataFrame, taxels: pd.DataFrame) -> pd.DataFrame:
    """Per test target, the fraction of all tries (over trials and repeats) that touched it exactly.

    Returns:
        One row per target: ``target, u, v, abs_u, n_tries, exact_rate, reachable`` (from
        ``taxels``; ``<NA>`` when unknown).
    """
    df = tests.assign(_exact=tests["reached"].astype(int) == tests["target"].astype(int))
    g = df.groupby("target", sort=True)
    out = pd.DataFrame(
        {
            "u": g["target_u"].first(),
            "v": g["target_v"].first(),
            "n_tries": g.size(),
            "exact_rate": g["_exact"].mean(),
        }
    ).reset_index()
    out["abs_u"] = out["u"].abs()
    if not taxels.empty:
        reach = taxels.drop_duplicates("taxel").set_index("taxel")["reachable"]
        out["reachable"] = out["target"].map(reach).astype("boolean")
    else:
        out["reachable"] = pd.array([pd.NA] * len(out), dtype="boolean")
    return out


def curve(df: pd.DataFrame, y: str, x: str = "iteration") -> pd.DataFrame:
    """Mean and 95 % t interval of ``y`` over trials at each checkpoint; ``x`` is its mean there."""
    rows = []
    for _, g in df.groupby("iteration", sort=True):
        ci = mean_ci(g[y])
        rows.append(
            {"x": float(g[x].mean()), "mean": ci.mean, "low": ci.low, "high": ci.high, "n": ci.n}
        )
    return pd.DataFrame(rows, columns=["x", "mean", "low", "high", "n"])


def subsample_goals(goals: pd.DataFrame, n: int) -> pd.DataFrame:
    """At most ``n`` goals, a uniform seeded subsample."""
    if len(goals) <= n:
        return goals
    rng = np.random.default_rng(SUBSAMPLE_SEED)
    return goals.iloc[np.sort(rng.choice(len(goals), size=n, replace=False))]


def pick_checkpoints(
    available: Sequence[int] | np.ndarray, wanted: Sequence[int] | None
) -> list[int]:
    """The checkpoints nearest ``wanted`` (default: first, middle, last) among ``available``."""
    avail = np.unique(np.asarray(available, dtype=int))
    if wanted is None:
        if avail.size <= 3:
            return avail.tolist()
        mid = avail[np.argmin(np.abs(avail - avail.max() / 2))]
        wanted = [int(avail[0]), int(mid), int(avail[-1])]
    picked = [int(avail[np.argmin(np.abs(avail - w))]) for w in wanted]
    return list(dict.fromkeys(picked))


def interest_means(
    results: Results, setting: str, checkpoints: Sequence[int] | None = None
) -> tuple[
    list[int], list[tuple[Experiment, dict[int, tuple[np.ndarray, int]], np.ndarray, np.ndarray]]
]:
    """Mean interest map over trials of every experiment of a setting that saved ``interest.npz``.

    Returns:
        The checkpoints shown, and per experiment ``(experiment, {checkpoint: (mean map (m, n),
        trials averaged)}, low (2,), high (2,))``; empty when no experiment saved maps.
    """
    rows = [(e, d) for e in results.experiments_of(setting) if (d := results.interest(e))]
    if not rows:
        return [], []
    common = set.intersection(
        *(set(np.asarray(x["iterations"]).astype(int).tolist()) for _, d in rows for x in d)
    ) or set(np.asarray(rows[0][1][0]["iterations"]).astype(int).tolist())
    cps = pick_checkpoints(sorted(common), checkpoints)
    out = []
    for e, data in rows:
        means: dict[int, tuple[np.ndarray, int]] = {}
        for c in cps:
            stack = [
                np.asarray(d["maps"][hit[0]], dtype=float)
                for d in data
                if (hit := np.flatnonzero(np.asarray(d["iterations"]).astype(int) == c)).size
            ]
            if stack:
                means[c] = (np.mean(stack, axis=0), len(stack))
        low = np.asarray(data[0]["low"], dtype=float)
        high = np.asarray(data[0]["high"], dtype=float)
        out.append((e, means, low, high))
    return cps, out
