"""Synthetic results directories written in the results format (docs/results-format.md).

Files are written through the results-format module's own writer (meta.json with the checksums),
configs are full experiment configs and the resolved strategies are the real presets'. Two kinds:

- :func:`write_study`: seeded random data that mimic the paper qualitatively (RMB touches rarely,
  goal babbling more, DGB reaches the most taxels, the sides of the torso are harder, the head is
  easier, motor noise hurts, two outer torso taxels are unreachable);
- :func:`write_handmade`: experiments whose final metrics are given number by number, for
  findings whose verdict is known in advance.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from selftouch.experiments import results as results_format
from selftouch.exploration.strategies import get_strategy, strategy_to_dict

#: Touch probability per movement, skill (probability of reaching a test taxel exactly), moves per
#: iteration.
PROFILES = {
    "rmb": {"p_touch": 0.02, "skill": 0.25, "moves": 1},
    "rgb": {"p_touch": 0.30, "skill": 0.55, "moves": 1},
    "dgb-15x15": {"p_touch": 0.45, "skill": 0.75, "moves": 1},
    "dgb-32x32": {"p_touch": 0.50, "skill": 0.80, "moves": 1},
    "rgb-do": {"p_touch": 0.30, "skill": 0.60, "moves": 11},
    "dgb-do": {"p_touch": 0.50, "skill": 0.82, "moves": 11},
}
#: Low-res torso taxels no static posture reaches (outer columns), as taxels.csv says.
UNREACHABLE_TORSO = (0, 4)

#: The experiment config's defaults (ExperimentConfig.to_dict() of the new format).
BASE_CONFIG: dict[str, Any] = {
    "label": None,
    "body": "nao",
    "hand": "right",
    "part": "torso",
    "resolution": "low",
    "mode": "physical",
    "collisions": "hand",
    "motor_noise": 0.01,
    "start_jitter": 0.0,
    "projection": None,
    "metric": "euclidean",
    "goal_padding": 1.0,
    "strategy": "dgb-32x32",
    "inverse_sigma": None,
    "inverse_sigma_unit": None,
    "eps": None,
    "cells": None,
    "do_trials": None,
    "do_budget": None,
    "do_x0_noise": None,
    "do_memory": None,
    "bootstrap_until": None,
    "bootstrap_touches": None,
    "bootstrap_moves": None,
    "bootstrap_radius": None,
    "n_trials": 3,
    "n_iterations": 1000,
    "eval_every": 100,
    "eval_repeats": 2,
    "seed": 0,
    "grid_size": 10,
    "grid_tries": 2,
    "grid_retry_sigma": 0.05,
}


def lowres_torso_taxels() -> np.ndarray:
    """(25, 2) taxel positions in m: rows of 4-5-5-4-4-3 triangles spanning the paper's bounds."""
    rows = [4, 5, 5, 4, 4, 3]
    v_levels = np.linspace(0.0666, -0.0012, len(rows))
    half = [0.050, 0.0616, 0.0616, 0.050, 0.045, 0.030]
    pts = [
        (u, v) for n, v, h in zip(rows, v_levels, half, strict=True) for u in np.linspace(-h, h, n)
    ]
    return np.array(pts)


def highres_taxels(centres: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """10 pads around each low-res centre (a wider map) and the test indices (centre pads)."""
    pads_mm = np.array(
        [
            [6.533, 0],
            [9.8, -5.66],
            [3.267, -5.66],
            [0, 0],
            [-3.267, -5.66],
            [-9.8, -5.66],
            [-6.533, 0],
            [-3.267, 5.66],
            [0, 11.317],
            [3.627, 5.66],
        ]
    )
    pts = (1.6 * centres[:, None, :] + 0.85e-3 * pads_mm[None] - [0, 3e-3]).reshape(-1, 2)
    return pts, np.arange(len(centres)) * 10 + 3


def head_taxels() -> np.ndarray:
    """(24, 2) low-res head taxels: two mirrored halves of 12."""
    half = np.array([(u, v) for v in np.linspace(0.02, 0.09, 4) for u in (0.012, 0.027, 0.045)])
    return np.vstack([half, half * [-1, 1]])


def task_taxels(part: str, resolution: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Taxels (n, 2), test indices, reachable flags of a synthetic part."""
    low = lowres_torso_taxels() if part == "torso" else head_taxels()
    reachable_low = np.ones(len(low), dtype=bool)
    if part == "torso":
        reachable_low[list(UNREACHABLE_TORSO)] = False
    if resolution == "low":
        return low, np.arange(len(low)), reachable_low
    pts, test = highres_taxels(low)
    return pts, test, np.repeat(reachable_low, 10)


def strategy_data(name: str, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The resolved strategy of a preset as plain data, with inverse-noise overrides applied."""
    cfg = get_strategy(name)
    o = dict(overrides or {})
    if o.get("inverse_sigma") is not None:
        inverse = dataclasses.replace(
            cfg.inverse, sigma=o["inverse_sigma"], sigma_unit=o["inverse_sigma_unit"]
        )
        cfg = dataclasses.replace(cfg, inverse=inverse)
    return strategy_to_dict(cfg)


def _meta(tdir: Path) -> dict[str, Any]:
    """A meta.json that belongs where it is: its experiment's hash, its index, its seed."""
    k = results_format.trial_index(tdir)
    assert k is not None
    record = results_format.read_experiment(tdir.parent)
    seed = np.random.SeedSequence(record["config"]["seed"]).spawn(record["config"]["n_trials"])[k]
    return {
        "experiment": "x",
        "trial": k,
        "config_hash": record["hash"],
        "seed": {"entropy": seed.entropy, "spawn_key": list(seed.spawn_key)},
        "timings": {"seconds": 1.5},
    }


def write_experiment_files(
    exp: Path,
    config: dict[str, Any],
    taxels: np.ndarray,
    test: np.ndarray,
    reachable: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    """experiment.json, taxels.csv, space.json; returns the goal-space bounds."""
    exp.mkdir(parents=True)
    is_test = np.zeros(len(taxels), dtype=bool)
    is_test[test] = True
    t_low, t_high = taxels.min(axis=0), taxels.max(axis=0)
    g_low, g_high = t_low - (t_high - t_low), t_high + (t_high - t_low)
    data = {
        "name": exp.name,
        "hash": "abc123",
        "config": config,
        "strategy": strategy_data(config["strategy"], config),
    }
    results_format.atomic_write(exp / "experiment.json", results_format.json_bytes(data))
    frame = pd.DataFrame(
        {
            "taxel": np.arange(len(taxels)),
            "u": taxels[:, 0],
            "v": taxels[:, 1],
            "is_test": is_test,
            "reachable": reachable if reachable is not None else [None] * len(taxels),
        }
    )
    results_format.atomic_write(exp / "taxels.csv", results_format.csv_bytes(frame))
    space = {
        "part": config["part"],
        "resolution": config["resolution"],
        "projection": "planar",
        "metric": "euclidean",
        "low": g_low.tolist(),
        "high": g_high.tolist(),
        "taxel_low": t_low.tolist(),
        "taxel_high": t_high.tolist(),
        "n_taxels": len(taxels),
        "test_taxels": test.tolist(),
        "body": config["body"],
        "hand": config["hand"],
    }
    results_format.atomic_write(exp / "space.json", results_format.json_bytes(space))
    return g_low, g_high


def write_trial(
    tdir: Path,
    metrics: pd.DataFrame,
    tests: pd.DataFrame,
    dataset: dict[str, np.ndarray],
    interest: dict[str, np.ndarray] | None,
    *,
    finished: bool = True,
) -> None:
    """A trial directory through the format's writer (meta.json last), or an unfinished one."""
    files = {
        "config": results_format.json_bytes({"trial": results_format.trial_index(tdir)}),
        "metrics": results_format.csv_bytes(metrics[list(results_format.METRICS_COLUMNS)]),
        "tests": results_format.csv_bytes(tests[list(results_format.TESTS_COLUMNS)]),
        "dataset": results_format.npz_bytes(dataset),
    }
    if interest is not None:
        files["interest"] = results_format.npz_bytes(interest)
    if finished:
        results_format.write_trial_files(tdir, files, _meta(tdir))
    else:
        tdir.mkdir(parents=True)
        results_format.atomic_write(tdir / "metrics.csv", files["metrics"])


def _synthetic_trial(
    rng: np.random.Generator,
    prof: dict[str, float],
    taxels: np.ndarray,
    test: np.ndarray,
    reachable: np.ndarray,
    config: dict[str, Any],
    g_low: np.ndarray,
    g_high: np.ndarray,
) -> tuple:
    n_it, every, repeats = config["n_iterations"], config["eval_every"], config["eval_repeats"]
    checkpoints = np.arange(every, n_it + 1, every)
    moves = np.full(n_it, int(prof["moves"]))
    moves[:30] = 1  # the bootstrap makes one movement per iteration
    step_touches = rng.binomial(moves, prof["p_touch"])
    touched = [rng.integers(len(taxels), size=n) for n in step_touches]
    side = np.abs(taxels[:, 0]) / np.abs(taxels[:, 0]).max()
    rows, trows = [], []
    for c in checkpoints:
        seen = np.concatenate(touched[:c]).astype(int)
        learn = 1 - np.exp(-len(seen) / 60.0)
        best_err, exact_tries, touch_tries, all_errs = [], 0, 0, []
        n_exact = n_error = n_un = 0
        for tgt in test:
            errs = []
            for k in range(repeats):
                p_reach = (0.15 + 0.85 * learn) * (1 - 0.5 * side[tgt] * (1 - prof["skill"]))
                if len(seen) == 0 or rng.random() > p_reach:
                    reached = -1
                elif reachable[tgt] and rng.random() < prof["skill"] * learn * (
                    1 - 0.6 * side[tgt]
                ):
                    reached = int(tgt)
                else:
                    d = np.linalg.norm(taxels - taxels[tgt], axis=1)
                    near = [j for j in np.argsort(d)[1:] if reachable[j]][
                        :5
                    ]  # never the unreachable
                    reached = int(rng.choice(near))
                err = (
                    float(np.linalg.norm(taxels[reached] - taxels[tgt])) if reached >= 0 else np.nan
                )
                trows.append(
                    {
                        "iteration": c,
                        "target": int(tgt),
                        "try": k,
                        "target_u": taxels[tgt, 0],
                        "target_v": taxels[tgt, 1],
                        "reached": reached,
                        "reached_u": taxels[reached, 0] if reached >= 0 else np.nan,
                        "reached_v": taxels[reached, 1] if reached >= 0 else np.nan,
                        "error_m": err,
                    }
                )
                if reached >= 0:
                    errs.append(err)
                    all_errs.append(err)
                    touch_tries += 1
                    exact_tries += reached == tgt
            if not errs:
                n_un += 1
            elif min(errs) == 0:
                n_exact += 1
                best_err.append(0.0)
            else:
                n_error += 1
                best_err.append(min(errs))
        if len(seen):
            cov = np.linalg.norm(taxels[test][:, None] - taxels[np.unique(seen)][None], axis=2).min(
                axis=1
            )
            cov_cm = float(cov.mean() * 100)
        else:
            cov_cm = np.nan
        tries = len(test) * repeats
        rows.append(
            {
                "iteration": c,
                "movements": int(moves[:c].sum()),
                "touches": int(step_touches[c - every : c].sum()),
                "cumulative_touches": int(step_touches[:c].sum()),
                "mre_cm": float(np.mean(best_err) * 100) if best_err else np.nan,
                "mre_all_cm": float(np.mean(all_errs) * 100) if all_errs else np.nan,
                "reached_exact": n_exact,
                "reached_error": n_error,
                "unreached": n_un,
                "n_targets": len(test),
                "eval_repeats": repeats,
                "exact_rate": exact_tries / tries,
                "touch_rate": touch_tries / tries,
                "coverage_error_cm": cov_cm,
                "grid_mre_cm": float(np.mean(best_err) * 120) if best_err else np.nan,
                "grid_unreached": n_un * 4,
                "database_size": len(seen),
            }
        )
    seen = np.concatenate(touched).astype(int)
    goals = np.full((n_it, 2), np.nan)
    if config["strategy"] != "rmb":
        uni = rng.uniform(g_low, g_high, size=(n_it, 2))
        if config["strategy"].startswith("dgb"):
            near = taxels[rng.integers(len(taxels), size=n_it)] + rng.normal(
                0, 0.01, size=(n_it, 2)
            )
            pick = rng.random(n_it) < np.linspace(0.2, 0.8, n_it)
            uni[pick] = near[pick]
        goals[30:] = uni[30:]  # the first steps are bootstrap motor babbling
    dataset = {
        "q": rng.normal(size=(len(seen), 5)),
        "x": taxels[seen].reshape(-1, 2),
        "taxel": seen,
        "goals": goals,
        "step_touches": step_touches,
        "step_movements": moves,
    }
    interest = None
    if config["strategy"].startswith("dgb"):
        cu = (np.arange(32) + 0.5) / 32 * (g_high[0] - g_low[0]) + g_low[0]
        cv = (np.arange(32) + 0.5) / 32 * (g_high[1] - g_low[1]) + g_low[1]
        uu, vv = np.meshgrid(cu, cv, indexing="ij")  # maps[i, j]: cell i along u, j along v
        dist = np.min(np.hypot(uu[..., None] - taxels[:, 0], vv[..., None] - taxels[:, 1]), axis=-1)
        maps = [
            np.clip(
                np.exp(-((dist / 0.012) ** 2)) * (0.6 * np.exp(-i / 4) + 0.1)
                + rng.normal(0, 0.02, size=dist.shape),
                0,
                None,
            )
            for i in range(len(checkpoints))
        ]
        interest = {"iterations": checkpoints, "maps": np.array(maps), "low": g_low, "high": g_high}
    return pd.DataFrame(rows), pd.DataFrame(trows), dataset, interest


def write_experiment(
    root: Path,
    *,
    rng: np.random.Generator,
    strategy: str,
    n_trials: int = 3,
    incomplete_trials: int = 0,
    profile: dict | None = None,
    label: str | None = None,
    **config: Any,
) -> Path:
    """Write one synthetic experiment directory and return it."""
    cfg = {**BASE_CONFIG, "strategy": strategy, "n_trials": n_trials, **config}
    prof = {**PROFILES[strategy], **(profile or {})}
    quality = (1.25 if cfg["part"] == "head" else 1.0) * (1 - 12 * cfg["motor_noise"])
    quality *= 0.8 if cfg["collisions"] == "all" else 1.0
    prof["skill"] = min(0.98, prof["skill"] * quality)
    task = f"{cfg['hand']}-{cfg['part']}-{cfg['resolution']}"
    exp = root / (label or f"{task}__{strategy}")
    taxels, test, reachable = task_taxels(cfg["part"], cfg["resolution"])
    g_low, g_high = write_experiment_files(exp, cfg, taxels, test, reachable)
    for k in range(n_trials + incomplete_trials):
        parts = _synthetic_trial(rng, prof, taxels, test, reachable, cfg, g_low, g_high)
        write_trial(exp / f"trial-{k:03d}", *parts, finished=k < n_trials)
    return exp


def write_study_json(root: Path, names: Sequence[str], name: str = "test") -> None:
    """study.json listing the experiments."""
    data = {"name": name, "experiments": list(names), "hash": "def456", "seed": 7}
    results_format.atomic_write(root / "study.json", results_format.json_bytes(data))


def write_study(
    root: Path,
    *,
    seed: int = 7,
    n_trials: int = 3,
    settings: tuple[str, ...] = ("right-torso-low", "right-torso-high"),
    strategies: tuple[str, ...] = ("rmb", "rgb", "dgb-32x32"),
    n_iterations: int = 1000,
    incomplete_trials: int = 0,
    profiles: dict[str, dict] | None = None,
    variants: Sequence[dict[str, Any]] = ({},),
    **config: Any,
) -> Path:
    """A study directory with every (setting, variant, strategy) experiment; returns it."""
    rng = np.random.default_rng(seed)
    root.mkdir(parents=True, exist_ok=True)
    names = []
    for s in settings:
        hand, part, res = s.split("-")
        for variant in variants:
            tag = "".join(f"@{k}{v}" for k, v in variant.items() if k != "inverse_sigma_unit")
            for strat in strategies:
                e = write_experiment(
                    root,
                    rng=rng,
                    strategy=strat,
                    n_trials=n_trials,
                    incomplete_trials=incomplete_trials,
                    label=f"{s}__{strat}{tag}",
                    profile=(profiles or {}).get(strat),
                    hand=hand,
                    part=part,
                    resolution=res,
                    n_iterations=n_iterations,
                    **{**config, **variant},
                )
                names.append(e.name)
    write_study_json(root, names)
    return root


def handmade_metrics(
    final: Mapping[str, float],
    *,
    moves: int = 1,
    n_iterations: int = 1000,
    every: int = 100,
    n_targets: int = 25,
    first: Mapping[str, float] | None = None,
) -> pd.DataFrame:
    """A metrics.csv whose last row holds ``final``; earlier rows grow linearly towards it (a
    column in ``first`` goes linearly from its value at the first checkpoint to ``final``)."""
    its = np.arange(every, n_iterations + 1, every)
    frac = its / n_iterations
    base = {
        "touches": 10,
        "cumulative_touches": 100,
        "mre_cm": 1.0,
        "mre_all_cm": 1.2,
        "reached_exact": 10,
        "reached_error": 10,
        "unreached": 5,
        "exact_rate": 0.4,
        "touch_rate": 0.8,
        "coverage_error_cm": 0.5,
        "grid_mre_cm": 1.0,
        "grid_unreached": 0,
        "database_size": 100,
    }
    base.update(final)
    cols = {"iteration": its, "movements": its * moves, "n_targets": n_targets, "eval_repeats": 2}
    for k, v in base.items():
        grows = k in (
            "cumulative_touches",
            "reached_exact",
            "exact_rate",
            "database_size",
            "touch_rate",
        )
        cols[k] = v * frac if grows else np.full(len(its), v, dtype=float)
    for k, v in (first or {}).items():
        cols[k] = np.linspace(v, base[k], len(its))
    return pd.DataFrame(cols)


def handmade_tests(
    taxels: np.ndarray,
    test: np.ndarray,
    exact_rate: np.ndarray,
    *,
    n_iterations: int = 1000,
    repeats: int = 2,
    trial: int = 0,
    reachable: Any = None,
) -> pd.DataFrame:
    """tests.csv at the last checkpoint: target i touched exactly by round(rate_i * tries) tries.

    A taxel marked unreachable (``reachable`` False; None: unknown) is never touched: its target's
    tries touch the next reachable test taxel instead.
    """
    can = [
        r is None or bool(r) for r in (reachable if reachable is not None else [None] * len(taxels))
    ]
    rows = []
    for i, tgt in enumerate(test):
        hits = int(round(exact_rate[i] * repeats)) if can[int(tgt)] else 0
        for k in range(repeats):
            exact = k < hits
            j = i + 1
            while not can[int(test[j % len(test)])]:
                j += 1
            other = int(test[j % len(test)])
            reached = int(tgt) if exact else other
            rows.append(
                {
                    "iteration": n_iterations,
                    "target": int(tgt),
                    "try": k,
                    "target_u": taxels[tgt, 0],
                    "target_v": taxels[tgt, 1],
                    "reached": reached,
                    "reached_u": taxels[reached, 0],
                    "reached_v": taxels[reached, 1],
                    "error_m": float(np.linalg.norm(taxels[reached] - taxels[tgt])),
                }
            )
    return pd.DataFrame(rows)


def write_handmade(root: Path, spec: Mapping[str, Mapping[str, Any]]) -> Path:
    """A study of experiments with hand-set final metrics.

    ``spec``: experiment name -> ``{"strategy": ..., "final": {column: [one value per trial]},
    "first": {column: [one value per trial at the first checkpoint]} (optional), "moves": int, "rates": [per-test-taxel exact rate] (optional; quantized to the config's
    eval_repeats tries), **config fields}``.
    """
    root.mkdir(parents=True, exist_ok=True)
    for name, e in spec.items():
        cfg = {**BASE_CONFIG, **{k: v for k, v in e.items() if k in BASE_CONFIG}}
        finals = e["final"]
        n_trials = len(next(iter(finals.values())))
        cfg["n_trials"] = n_trials
        taxels, test, reachable = task_taxels(cfg["part"], cfg["resolution"])
        reachable = e.get("reachable", reachable)
        write_experiment_files(root / name, cfg, taxels, test, reachable)
        for k in range(n_trials):
            final = {c: v[k] for c, v in finals.items()}
            metrics = handmade_metrics(
                final,
                first={c: v[k] for c, v in e.get("first", {}).items()},
                moves=e.get("moves", 1),
                n_iterations=cfg["n_iterations"],
                every=cfg["eval_every"],
                n_targets=len(test),
            )
            rates = np.asarray(e.get("rates", np.full(len(test), 0.5)), dtype=float)
            tests = handmade_tests(
                taxels,
                test,
                rates,
                n_iterations=cfg["n_iterations"],
                repeats=cfg["eval_repeats"],
                reachable=list(reachable),
            )
            dataset = {
                "q": np.zeros((0, 5)),
                "x": np.zeros((0, 2)),
                "taxel": np.zeros(0, int),
                "goals": np.full((cfg["n_iterations"], 2), np.nan),
                "step_touches": np.zeros(cfg["n_iterations"], int),
                "step_movements": np.ones(cfg["n_iterations"], int),
            }
            write_trial(root / name / f"trial-{k:03d}", metrics, tests, dataset, None)
    write_study_json(root, list(spec))
    return root
