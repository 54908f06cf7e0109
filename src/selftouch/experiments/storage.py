"""Results on disk: trials, experiment and study directories, resume, provenance.

Files are named, written and checked by :mod:`selftouch.experiments.results` (the results format);
this module decides what goes into them. A study directory holds ``study.json`` and one directory
per experiment; an existing directory is reused only for the same study (the same hash, which
covers every parameter that changes a result), so results are never filed under another config.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.results import (
    EXPERIMENT_FILE,
    MODULE_TAXELS_FILE,
    SPACE_FILE,
    STUDY_FILE,
    TAXELS_COLUMNS,
    TAXELS_FILE,
    ResultsConflictError,
    TrialCheck,
    atomic_write,
    csv_bytes,
    json_bytes,
    npz_bytes,
    trial_dir,
    verify_trial,
    write_trial_files,
)
from selftouch.experiments.study import StudyConfig
from selftouch.experiments.trial import TrialResult, make_environment, trial_seed
from selftouch.experiments.variants import config_hash, hashed_data, task_version

__all__ = [
    "write_trial",
    "prepare_study_dir",
    "default_results_dir",
    "study_trials",
    "TrialState",
    "provenance",
]


def provenance() -> dict[str, Any]:
    """Where the running selftouch came from: git commit and dirty flag, or the install record."""
    if "info" in _CACHE:
        return _CACHE["info"]
    root = Path(__file__).resolve().parent
    info: dict[str, Any] = {"commit": None, "dirty": None, "source": None}
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, timeout=10
        )
        if commit.returncode == 0:
            status = subprocess.run(
                ["git", "status", "--porcelain", "--untracked-files=no"],
                cwd=root,
                capture_output=True,
                text=True,
                timeout=10,
            )
            info = {
                "commit": commit.stdout.strip(),
                "dirty": bool(status.stdout.strip()),
                "source": "git checkout",
            }
    except (OSError, subprocess.SubprocessError):
        pass
    if info["commit"] is None:
        info.update(_install_record())
    _CACHE["info"] = info
    return info


_CACHE: dict[str, Any] = {}


def _install_record() -> dict[str, Any]:
    """The commit pip recorded for an installed selftouch (direct_url.json), if any."""
    from importlib import metadata

    try:
        text = metadata.distribution("selftouch").read_text("direct_url.json")
    except metadata.PackageNotFoundError:
        return {"source": "not installed"}
    if not text:
        return {"source": "installed from an index"}
    try:
        record = json.loads(text)
    except ValueError:
        return {"source": "installed (unreadable direct_url.json)"}
    vcs = record.get("vcs_info") or {}
    if vcs.get("commit_id"):
        return {"commit": vcs["commit_id"], "source": f"installed from {record.get('url')}"}
    return {"source": f"installed from {record.get('url')} (no commit recorded)"}


def write_trial(result: TrialResult, directory: str | Path) -> Path:
    """Write a trial's files into ``directory`` (cleared first), ``meta.json`` last."""
    config = result.config
    seed = trial_seed(config, result.trial)
    seed_data = {"entropy": seed.entropy, "spawn_key": list(seed.spawn_key)}
    files = {
        "config": json_bytes(
            {"config": config.to_dict(), "trial": result.trial, "seed": seed_data}
        ),
        "metrics": csv_bytes(result.metrics),
        "tests": csv_bytes(result.tests),
        "dataset": npz_bytes(result.dataset),
    }
    if result.interest is not None:
        files["interest"] = npz_bytes(result.interest)
    for role, table in result.tables.items():
        files[role] = csv_bytes(table)
    info = result.info
    meta = {
        "experiment": config.name,
        "trial": result.trial,
        "config_hash": config_hash(config),
        "seed": seed_data,
        "versions": info["worker_versions"],
        "env_version": info["env_version"],
        "git": provenance(),
        "worker": info["worker"],
        "timings": {
            "seconds": info["seconds"],
            "eval_seconds": info["eval_seconds"],
            "movements": info["movements"],
            "movements_per_second": info["movements_per_second"],
            "eval_movements": info["eval_movements"],
        },
        "touches": info["touches"],
        "database_size": info["database_size"],
        "written": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    if "rl" in info:  # a deep-RL strategy: its preset and the env it trained on
        meta["rl"] = info["rl"]
    return write_trial_files(directory, files, meta)


def _read_existing(path: Path, what: str) -> dict[str, Any] | None:
    """An existing JSON record, None if absent; a one-line error if unreadable."""
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_bytes().decode("utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        data = None
    if not isinstance(data, dict) or "hash" not in data:
        raise ResultsConflictError(
            f"{path} is not a readable {what} record; rerun with --force-new to start this "
            f"{what} over, or delete {path.parent}."
        )
    return data


def _experiment_files(config: ExperimentConfig, directory: Path, *, force_new: bool) -> None:
    """Write (or check) ``experiment.json``, ``taxels.csv`` and ``space.json`` of an experiment."""
    digest = config_hash(config)
    record = directory / EXPERIMENT_FILE
    try:
        old = _read_existing(record, "experiment")
    except ResultsConflictError:
        if not force_new:
            raise
        old = None
        shutil.rmtree(directory)
    if old is not None and old.get("hash") == digest and _files_present(directory):
        return  # resuming: the experiment's files are already there
    if old is not None and old.get("hash") != digest:
        if not force_new:
            raise ResultsConflictError(
                f"{directory} holds experiment {old.get('name')!r} with a different config (hash "
                f"{str(old.get('hash'))[:12]}, now {digest[:12]}); use another --out, rerun with "
                f"--force-new to replace it, or delete {directory}."
            )
        shutil.rmtree(directory)
    directory.mkdir(parents=True, exist_ok=True)
    if config.whole_body:
        _whole_body_files(config, directory)
    else:
        _task_files(config, directory)
    data = hashed_data(config)
    atomic_write(
        record,
        json_bytes(
            {
                "name": config.name,
                "hash": digest,
                "config": data["config"],
                "strategy": data["strategy"],
                "task_version": data["task_version"],
            }
        ),
    )


def _files_present(directory: Path) -> bool:
    """Whether an experiment directory has its taxel table and space record."""
    return (directory / TAXELS_FILE).is_file() and (directory / SPACE_FILE).is_file()


def _whole_body_files(config: ExperimentConfig, directory: Path) -> None:
    """A whole-body experiment's ``module_taxels.csv`` and ``space.json`` (no single part)."""
    from selftouch.experiments.whole_body import module_taxels

    env: Any = make_environment(config, rng=np.random.default_rng(0))
    taxels = module_taxels(env, env.modules)
    atomic_write(directory / MODULE_TAXELS_FILE, csv_bytes(taxels))
    atomic_write(directory / TAXELS_FILE, csv_bytes(pd.DataFrame(columns=list(TAXELS_COLUMNS))))
    space_data = {
        "part": config.part,
        "resolution": config.resolution,
        "body": config.body,
        "mode": config.mode,
        "modules": [m.name for m in env.modules],
        "env_version": str(getattr(env, "version", "")),
    }
    atomic_write(directory / SPACE_FILE, json_bytes(space_data))


def _task_files(config: ExperimentConfig, directory: Path) -> None:
    """A single-part experiment's ``taxels.csv`` (with reachability) and ``space.json``."""
    env = make_environment(config, rng=np.random.default_rng(0))
    space = env.observation_space
    action = env.action_space
    is_test = np.zeros(space.n_taxels, dtype=bool)
    is_test[list(space.test_taxels)] = True
    reachable = _reachability(config, env, space.n_taxels)
    taxels = pd.DataFrame(
        {
            "taxel": np.arange(space.n_taxels),
            "u": space.taxels[:, 0],
            "v": space.taxels[:, 1],
            "is_test": is_test,
            "reachable": reachable,
        },
        columns=list(TAXELS_COLUMNS),
    )
    space_data = {
        "part": space.part,
        "resolution": config.resolution,
        "projection": space.projection,
        "metric": space.metric,
        "low": space.low.tolist(),
        "high": space.high.tolist(),
        "taxel_low": space.taxel_low.tolist(),
        "taxel_high": space.taxel_high.tolist(),
        "n_taxels": space.n_taxels,
        "test_taxels": list(space.test_taxels),
        "body": config.body,
        "hand": config.hand,
        "mode": config.mode,
        "env_version": str(getattr(env, "version", "")),
        "joints": list(action.names),
        "joint_low": action.low.tolist(),
        "joint_high": action.high.tolist(),
        "home": action.home.tolist(),
    }
    atomic_write(directory / TAXELS_FILE, csv_bytes(taxels))
    atomic_write(directory / SPACE_FILE, json_bytes(space_data))


def _reachability(config: ExperimentConfig, env: Any, n_taxels: int) -> list[Any]:
    """Per taxel: whether some static posture makes the acting hand touch it (None: unknown).

    Measured once per (hand, part, resolution, collision rule, task version) in a process, with a
    fixed seed, so every experiment of a task gets the same table.
    """
    if config.body != "nao":
        return [None] * n_taxels
    key = (config.hand, config.part, config.resolution, config.collisions, task_version("nao"))
    if key not in _REACHABLE:
        from selftouch.simulation.reachability import reachable_taxels

        _REACHABLE[key] = [bool(v) for v in reachable_taxels(env, rng=np.random.default_rng(0))]
    return list(_REACHABLE[key])


_REACHABLE: dict[tuple[str, ...], list[bool]] = {}


def default_results_dir(study: StudyConfig, root: str | Path = "results") -> Path:
    """``<root>/<study name>-<first 8 hex of the study hash>``: re-running resumes the same one."""
    return Path(root) / f"{study.name}-{study.hash[:8]}"


def prepare_study_dir(
    study: StudyConfig,
    out: str | Path,
    *,
    force_new: bool = False,
    replaces: tuple[str, ...] = (),
    record: dict[str, Any] | None = None,
) -> Path:
    """Create ``out`` with ``study.json`` and every experiment's files; refuse a different study.

    ``replaces``: hashes of a staged study's earlier stages, whose ``study.json`` this one may
    overwrite; ``record``: extra ``study.json`` entries (e.g. the ``sensitivity`` table).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    study_file = out / STUDY_FILE
    created = datetime.now(UTC).isoformat(timespec="seconds")
    try:
        old = _read_existing(study_file, "study")
    except ResultsConflictError:
        if not force_new:
            raise
        old = None
    if old is not None and old.get("hash") != study.hash and old.get("hash") not in replaces:
        if not force_new:
            raise ResultsConflictError(
                f"{out} holds a different study ({old.get('name')!r}, hash "
                f"{str(old.get('hash'))[:12]}; now {study.name!r}, {study.hash[:12]}); use another "
                f"--out, rerun with --force-new to replace it, or delete {out}."
            )
        old = None
    if old is not None:
        created = old.get("created", created)
    for experiment in study.experiments:
        _experiment_files(experiment, out / experiment.name, force_new=force_new)
    import selftouch

    seeds = {e.name: e.seed for e in study.experiments}
    common = set(seeds.values())
    atomic_write(
        study_file,
        json_bytes(
            {
                "name": study.name,
                "experiments": [e.name for e in study.experiments],
                "seed": next(iter(common)) if len(common) == 1 else None,
                "seeds": seeds,
                "hash": study.hash,
                "created": created,
                "package_version": selftouch.__version__,
                "config": study.to_dict(),
                **(record or {}),
            }
        ),
    )
    return out


@dataclass(frozen=True)
class TrialState:
    """A trial of a study and the state of its directory."""

    config: ExperimentConfig
    trial: int
    check: TrialCheck


def study_trials(study: StudyConfig, out: str | Path) -> list[TrialState]:
    """Every trial of ``study`` with the state of its directory under ``out``."""
    out = Path(out)
    return [
        TrialState(e, t, verify_trial(trial_dir(out / e.name, t)))
        for e in study.experiments
        for t in range(e.n_trials)
    ]
