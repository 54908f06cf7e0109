"""Results on disk: trials, experiment and study directories, resume, provenance.

Files are named, written and checked by :mod:`selftouch.experiments.results` (the results format);
this module decides what goes into them. A study directory holds ``study.json`` and one directory
per experiment; an existing directory is reused only for the same study (the same hash, which
covers every parameter that changes a result), so results are never filed under another config.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.preparation import task_records
from selftouch.experiments.recording import TrialRecord, trial_seed, versions
from selftouch.experiments.results import (
    EXPERIMENT_FILE,
    LOCK_FILE,
    MODULE_TAXELS_FILE,
    SPACE_FILE,
    STUDY_FILE,
    TAXELS_FILE,
    ResultsConflictError,
    ResultsError,
    TrialCheck,
    TrialExpectation,
    atomic_write,
    csv_bytes,
    json_bytes,
    read_experiment,
    read_json,
    read_meta,
    trial_dir,
    trial_dirs,
    verify_trial,
    write_trial_files,
)
from selftouch.experiments.study import StudyConfig
from selftouch.experiments.variants import config_hash, hashed_data

__all__ = [
    "write_trial",
    "prepare_study_dir",
    "default_results_dir",
    "study_trials",
    "TrialState",
    "expectation",
    "only_ours",
    "running_versions",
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


def write_trial(result: TrialRecord, directory: str | Path) -> Path:
    """Write a trial's files into ``directory`` (cleared first), ``meta.json`` last."""
    config = result.config
    seed = trial_seed(config, result.trial)
    seed_data = {"entropy": seed.entropy, "spawn_key": list(seed.spawn_key)}
    files = {
        "config": json_bytes(
            {"config": config.to_dict(), "trial": result.trial, "seed": seed_data}
        ),
        **result.files(),
    }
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
    """An existing JSON record, None if absent; a one-line error if unreadable (also when it is
    not a regular file or is too large: it is never read without bounds)."""
    if not os.path.lexists(path):
        return None
    try:
        data = read_json(path)
        if what == "experiment":
            data = read_experiment(path.parent)
    except ResultsError:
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
    data = hashed_data(config)
    record_bytes = json_bytes(
        {
            "name": config.name,
            "hash": digest,
            "config": data["config"],
            "strategy": data["strategy"],
            "task_version": data["task_version"],
        }
    )
    try:
        old = _read_existing(record, "experiment")
    except ResultsConflictError:
        if _trials_belong(directory, digest):  # a damaged record of this very experiment
            _remove(record)
            old = None
        elif not force_new:
            raise
        else:
            old = None
            shutil.rmtree(directory)
    if old is not None and old.get("hash") == digest and _files_present(directory):
        if record.read_bytes() != record_bytes:  # e.g. an edited n_trials: rewrite it
            atomic_write(record, record_bytes)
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
    tables = task_records(config)
    if tables.module_taxels is not None:
        atomic_write(directory / MODULE_TAXELS_FILE, csv_bytes(tables.module_taxels))
    atomic_write(directory / TAXELS_FILE, csv_bytes(tables.taxels))
    atomic_write(directory / SPACE_FILE, json_bytes(tables.space))
    atomic_write(record, record_bytes)


def _remove(path: Path) -> None:
    """Remove a file, link, FIFO or directory at ``path`` (a damaged record)."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif os.path.lexists(path):
        path.unlink()


def _trials_belong(directory: Path, digest: str) -> bool:
    """Whether every trial of ``directory`` whose ``meta.json`` is readable names config hash
    ``digest`` (so an unreadable ``experiment.json`` there can be rewritten: no trial of another
    experiment is lost)."""
    if not directory.is_dir() or directory.is_symlink():
        return False
    for trial in trial_dirs(directory):
        try:
            meta = read_meta(trial)
        except ResultsError:
            continue  # damaged: redone anyway
        if meta.get("config_hash") != digest:
            return False
    return True


def _files_present(directory: Path) -> bool:
    """Whether an experiment directory has its taxel table and space record."""
    return (directory / TAXELS_FILE).is_file() and (directory / SPACE_FILE).is_file()


def default_results_dir(study: StudyConfig, root: str | Path = "results") -> Path:
    """``<root>/<study name>-<first 8 hex of the study hash>``: re-running resumes the same one."""
    return Path(root) / f"{study.name}-{study.hash[:8]}"


def prepare_study_dir(
    study: StudyConfig,
    out: str | Path,
    *,
    force_new: bool = False,
    allow_version_mix: bool = False,
    replaces: tuple[str, ...] = (),
    record: dict[str, Any] | None = None,
) -> Path:
    """Create ``out`` with ``study.json`` and every experiment's files; refuse a different study,
    and a study written by another selftouch or MuJoCo version unless ``allow_version_mix``.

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
        if only_ours(out, study):  # a damaged study.json of this very study: rewritten below
            _remove(study_file)
            old = None
        elif not force_new:
            raise
        else:
            old = None
    if old is not None and old.get("hash") != study.hash and old.get("hash") not in replaces:
        if not force_new:
            raise ResultsConflictError(
                f"{out} holds a different study ({old.get('name')!r}, hash "
                f"{str(old.get('hash'))[:12]}; now {study.name!r}, {study.hash[:12]}); use another "
                f"--out, rerun with --force-new to replace it, or delete {out}."
            )
        old = None
    now = running_versions()
    mixed: list[str] = []
    if old is not None:
        created = old.get("created", created)
        then = {"selftouch": old.get("package_version"), "mujoco": old.get("mujoco_version")}
        differ = [k for k in now if then[k] is not None and then[k] != now[k]]
        if differ and not allow_version_mix:
            raise ResultsConflictError(
                f"{out} was written by {_versions_text(then)}, this is {_versions_text(now)}: "
                f"resuming would mix trials of two versions; rerun with --allow-version-mix to "
                f"do it anyway (the report then lists each trial's versions), or use another --out."
            )
        seen = old.get("mixed_versions") or []
        if differ or seen:
            mixed = sorted({*map(str, seen), _versions_text(then), _versions_text(now)})
    for experiment in study.experiments:
        directory = out / experiment.name
        if directory.is_symlink():
            raise ResultsConflictError(
                f"{directory} is a symbolic link; an experiment directory must be a directory "
                f"inside {out} (remove the link)."
            )
        _experiment_files(experiment, directory, force_new=force_new)

    seeds = {e.name: e.seed for e in study.experiments}
    common = set(seeds.values())
    entry = {
        "name": study.name,
        "experiments": [e.name for e in study.experiments],
        "seed": next(iter(common)) if len(common) == 1 else None,
        "seeds": seeds,
        "hash": study.hash,
        "created": created,
        "package_version": now["selftouch"],
        "mujoco_version": now["mujoco"],
        "config": study.to_dict(),
        **(record or {}),
    }
    if mixed:
        entry["mixed_versions"] = mixed
    atomic_write(study_file, json_bytes(entry))
    return out


def running_versions() -> dict[str, str | None]:
    """The selftouch and MuJoCo versions of this process (what a resume must match)."""
    found = versions()
    return {"selftouch": found["selftouch"], "mujoco": found["mujoco"]}


def _versions_text(versions: dict[str, Any]) -> str:
    """``selftouch 0.6.0 (MuJoCo 3.3.0)``."""
    return f"selftouch {versions.get('selftouch')} (MuJoCo {versions.get('mujoco') or '?'})"


#: Entries a results directory may hold besides its experiments before its ``study.json`` exists.
_LOCK_ENTRIES = (LOCK_FILE, LOCK_FILE + ".pid")


def only_ours(out: Path, study: StudyConfig) -> bool:
    """Whether ``out`` holds nothing but what a run of ``study`` writes (its experiment
    directories, its lock, ``study.json``, figures and reports, hidden temporary files)."""
    names = {e.name for e in study.experiments}
    for entry in out.iterdir():
        name = entry.name
        if name in names or name in _LOCK_ENTRIES or name == STUDY_FILE:
            continue
        if name.startswith(".") and name.endswith(".tmp"):
            continue
        return False
    return True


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
        TrialState(e, t, verify_trial(trial_dir(out / e.name, t), expectation(e)))
        for e in study.experiments
        for t in range(e.n_trials)
    ]


def expectation(config: ExperimentConfig) -> TrialExpectation:
    """What every trial of ``config`` must record in its ``meta.json`` to belong to it."""
    return TrialExpectation(config_hash(config), config.n_trials, config.seed)
