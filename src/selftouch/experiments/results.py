"""The results format: the one entry point that names, writes and reads every results file.

Every writer (the trial runner, the study directory) and every reader (resume, ``selftouch check``,
``load_results``, ``plot``, ``report``) goes through this module, so that the reader reads exactly what
the writer wrote. It writes and verifies; its floors name the files (:mod:`~selftouch.experiments.layout`:
file names, columns, bounds, errors) and read them with bounds (:mod:`~selftouch.experiments.reading`),
and every name of both is re-exported here. The layout (``docs/results-format.md``)::

    RESULTS/study.json, RESULTS/.lock
    RESULTS/<experiment>/experiment.json, taxels.csv, space.json
    RESULTS/<experiment>/trial-000/config.json, metrics.csv, tests.csv, dataset.npz,
                                   [interest.npz], meta.json

Every file is written through one writer (:func:`atomic_file` / :func:`atomic_write`): a unique
temporary name in its directory, created with ``O_CREAT | O_EXCL | O_NOFOLLOW`` (so a planted file or
link is never written through), flushed, fsync'ed and renamed into place. Files get mode
``0o666 & ~umask`` (0644 under the usual umask 022): the kernel applies the process umask when it
creates the temporary file, so the umask is never read or changed (``os.umask`` would set it for every
thread of the process).

A trial's ``meta.json`` is written last and lists the size and sha256 of every other file of the
trial; a trial is *complete* only when every listed file exists with its checksum and the trial
proves it belongs where it is: its config hash is its experiment's, its index is its directory's and
its seed is the study's derivation for that index (:func:`verify_trial`). A damaged trial is redone on
resume and skipped (with a message) by readers.

Every file is read only if it is a regular file (``lstat``: no FIFO, device or symbolic link) of at
most the bound of its kind (:data:`MAX_META_BYTES`, :data:`MAX_RECORD_BYTES`,
:data:`MAX_DATA_BYTES`), compared before reading; JSON may nest at most :data:`MAX_JSON_DEPTH` deep
and may not repeat a key. A file that breaks these rules is unreadable (:class:`ResultsError`): its
trial is damaged.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import shutil
import stat
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pandas as pd

from selftouch.atomic import atomic_file, atomic_write
from selftouch.experiments.layout import (
    DATASET_ARRAYS,
    EXPERIMENT_FILE,
    EXPERIMENT_NAME_RE,
    FORMAT_VERSION,
    INTEREST_ARRAYS,
    LOCK_FILE,
    MAX_DATA_BYTES,
    MAX_JSON_DEPTH,
    MAX_META_BYTES,
    MAX_RECORD_BYTES,
    MAX_RECORD_TRIALS,
    METRICS_COLUMNS,
    MODULE_TAXELS_COLUMNS,
    MODULE_TAXELS_FILE,
    MODULE_TESTS_COLUMNS,
    MODULES_COLUMNS,
    REQUIRED_TRIAL_FILES,
    SPACE_FILE,
    STUDY_FILE,
    TAXELS_COLUMNS,
    TAXELS_FILE,
    TESTS_COLUMNS,
    TRIAL_FILES,
    ResultsConflictError,
    ResultsError,
    ResultsLockedError,
    TrialExpectation,
    expectation_of,
    trial_dir,
    trial_dirs,
    trial_index,
)
from selftouch.experiments.reading import (
    file_kind,
    open_regular,
    read_bounded,
    read_choices,
    read_dataset,
    read_experiment,
    read_interest,
    read_json,
    read_meta,
    read_metrics,
    read_module_taxels,
    read_module_tests,
    read_modules,
    read_space,
    read_study,
    read_taxels,
    read_tests,
)

__all__ = [
    "FORMAT_VERSION",
    "TRIAL_FILES",
    "REQUIRED_TRIAL_FILES",
    "METRICS_COLUMNS",
    "TESTS_COLUMNS",
    "TAXELS_COLUMNS",
    "MODULES_COLUMNS",
    "MODULE_TESTS_COLUMNS",
    "DATASET_ARRAYS",
    "INTEREST_ARRAYS",
    "ResultsError",
    "ResultsConflictError",
    "ResultsLockedError",
    "TrialCheck",
    "TrialExpectation",
    "MAX_META_BYTES",
    "MAX_RECORD_BYTES",
    "MAX_DATA_BYTES",
    "MAX_JSON_DEPTH",
    "EXPERIMENT_NAME_RE",
    "atomic_file",
    "atomic_write",
    "open_regular",
    "read_bounded",
    "experiment_expectation",
    "json_bytes",
    "csv_bytes",
    "npz_bytes",
    "trial_dir",
    "trial_dirs",
    "trial_index",
    "write_trial_files",
    "verify_trial",
    "read_json",
    "read_meta",
    "read_metrics",
    "read_tests",
    "read_dataset",
    "read_interest",
    "read_modules",
    "read_module_tests",
    "read_choices",
    "read_experiment",
    "read_space",
    "read_taxels",
    "read_module_taxels",
    "read_study",
    "STUDY_FILE",
    "EXPERIMENT_FILE",
    "TAXELS_FILE",
    "MODULE_TAXELS_FILE",
    "SPACE_FILE",
    "LOCK_FILE",
    "MODULE_TAXELS_COLUMNS",
    "MAX_RECORD_TRIALS",
    "expectation_of",
]

# ------------------------------------------------------------------------------------ writing


def _clean_json(value: Any) -> Any:
    """Replace non-finite floats by None and numpy scalars by Python numbers, recursively."""
    if isinstance(value, Mapping):
        return {str(k): _clean_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean_json(v) for v in value]
    if isinstance(value, np.ndarray):
        return _clean_json(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_bytes(data: Any) -> bytes:
    """Indented JSON (NaN written as null) as UTF-8 bytes."""
    return (json.dumps(_clean_json(data), indent=2, allow_nan=False) + "\n").encode("utf-8")


def csv_bytes(frame: pd.DataFrame) -> bytes:
    """CSV bytes of a frame: no index, floats written exactly (shortest round-trip repr)."""
    return frame.to_csv(index=False, lineterminator="\n").encode("utf-8")


def npz_bytes(arrays: Mapping[str, np.ndarray]) -> bytes:
    """Uncompressed ``.npz`` bytes of named arrays."""
    buffer = io.BytesIO()
    np.savez(buffer, **dict(arrays))  # type: ignore[arg-type]
    return buffer.getvalue()


def sha256_of(data: bytes) -> str:
    """Hex sha256 of ``data``."""
    return hashlib.sha256(data).hexdigest()


def write_trial_files(
    directory: str | Path, files: Mapping[str, bytes], meta: Mapping[str, Any]
) -> Path:
    """Write a trial's files (role -> bytes) atomically, then ``meta.json`` with their checksums.

    The directory is cleared first. ``meta`` is completed with ``format_version``, ``status`` and
    ``files`` (name -> size and sha256).
    """
    directory = Path(directory)
    unknown = set(files) - set(TRIAL_FILES) - {"meta"}
    missing = set(REQUIRED_TRIAL_FILES) - set(files)
    if unknown or missing or "meta" in files:
        raise ValueError(f"write_trial_files: bad roles (unknown {unknown}, missing {missing}).")
    if directory.is_symlink() or (directory.exists() and not directory.is_dir()):
        directory.unlink()  # never write through a link (or into a FIFO) planted as the trial
    if directory.exists():
        for child in directory.iterdir():
            if child.is_symlink() or not child.is_dir():
                child.unlink()
            else:  # nothing of a trial is a directory
                shutil.rmtree(child)
    directory.mkdir(parents=True, exist_ok=True)
    listed: dict[str, dict[str, Any]] = {}
    for role, data in files.items():
        name = TRIAL_FILES[role]
        atomic_write(directory / name, data)
        listed[name] = {"size": len(data), "sha256": sha256_of(data)}
    record = {
        **dict(meta),
        "format_version": FORMAT_VERSION,
        "status": "done",
        "files": listed,
    }
    atomic_write(directory / TRIAL_FILES["meta"], json_bytes(record))
    return directory


# ---------------------------------------------------------------------------------- checking


@dataclass(frozen=True)
class TrialCheck:
    """Whether a trial directory is usable.

    Args:
        directory: the trial directory.
        status: ``"complete"`` (every listed file present with its checksum), ``"damaged"`` (a
            finished trial whose files were changed, truncated or removed) or ``"incomplete"``
            (never finished: no ``meta.json``, or one of another format version).
        problems: one line per problem found (empty when complete).
    """

    directory: Path
    status: Literal["complete", "damaged", "incomplete"]
    problems: tuple[str, ...] = ()

    @property
    def complete(self) -> bool:
        """Whether the trial is complete."""
        return self.status == "complete"

    def describe(self) -> str:
        """One line: the directory, the status and the first problem."""
        if self.complete:
            return f"{self.directory}: complete"
        return f"{self.directory}: {self.status} ({'; '.join(self.problems)})"


def experiment_expectation(experiment_dir: str | Path) -> TrialExpectation | None:
    """What the trials of an experiment directory must record; None without a readable record."""
    try:
        return expectation_of(read_experiment(experiment_dir))
    except ResultsError:
        return None


def _seed_record(seed: int, trial: int) -> dict[str, Any]:
    """``meta.json``'s seed of trial ``trial`` of an experiment of root seed ``seed``."""
    child = np.random.SeedSequence(seed, spawn_key=(trial,))  # = SeedSequence(seed).spawn(n)[trial]
    return {"entropy": child.entropy, "spawn_key": list(child.spawn_key)}


def _belonging(
    directory: Path, meta: Mapping[str, Any], expected: TrialExpectation | None
) -> list[str]:
    """Why the trial in ``directory`` (its ``meta.json``) is not trial ``NNN`` of its experiment."""
    problems: list[str] = []
    index = trial_index(directory)
    recorded = meta.get("trial")
    if index is not None and recorded != index:
        problems.append(
            f"meta.json is of trial {recorded!r}, the directory is {directory.name} (a copied trial)"
        )
    if expected is None:
        return problems
    digest = meta.get("config_hash")
    if digest != expected.config_hash:
        shown = str(digest)[:16] if isinstance(digest, str) else repr(digest)
        problems.append(
            f"meta.json's config hash {shown!r} is not its experiment's "
            f"({expected.config_hash[:12]}): a trial of another experiment or a forged one"
        )
    if index is not None and index >= expected.n_trials:
        problems.append(f"trial {index} is beyond the experiment's {expected.n_trials} trials")
    elif index is not None and meta.get("seed") != _seed_record(expected.seed, index):
        problems.append(
            f"meta.json's seed is not trial {index}'s (SeedSequence({expected.seed})"
            f".spawn({expected.n_trials})[{index}])"
        )
    return problems


def _file_problem(path: Path, record: Mapping[str, Any]) -> str | None:
    """Why the trial file ``path`` does not match its ``meta.json`` record (None when it does)."""
    name = path.name
    size = record.get("size")
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return f"{name} is missing"
    except OSError as error:
        return f"{name} cannot be read ({error.strerror or error})"
    if not stat.S_ISREG(info.st_mode):
        return f"{name} is {file_kind(info.st_mode)}, not a regular file"
    if isinstance(size, bool) or not isinstance(size, int) or not 0 <= size <= MAX_DATA_BYTES:
        return f"meta.json's size of {name} is {size!r}, not a size up to {MAX_DATA_BYTES} bytes"
    if info.st_size != size:
        return f"{name} has {info.st_size} bytes, meta.json says {size}"
    digest = hashlib.sha256()
    try:
        with open_regular(path, MAX_DATA_BYTES) as handle:
            while chunk := handle.read(1 << 20):
                digest.update(chunk)
    except (OSError, ResultsError) as error:
        return f"{name} cannot be read ({error})"
    if digest.hexdigest() != record.get("sha256"):
        return f"{name} does not match its sha256 in meta.json"
    return None


def _config_problems(directory: Path, meta: Mapping[str, Any]) -> list[str]:
    """Whether the trial's ``config.json`` names the same trial and seed as its ``meta.json``."""
    try:
        config = read_json(directory / TRIAL_FILES["config"], MAX_RECORD_BYTES)
    except ResultsError as error:
        return [str(error)]
    if not isinstance(config, dict):
        return ["config.json is not a table"]
    problems = []
    for key in ("trial", "seed"):
        if key in config and config[key] != meta.get(key):
            problems.append(f"config.json's {key} {config[key]!r} is not meta.json's")
    return problems


def verify_trial(
    directory: str | Path, expected: TrialExpectation | None | Literal["read"] = "read"
) -> TrialCheck:
    """Check a trial directory: its files against the checksums its ``meta.json`` lists, and that
    it belongs where it is (config hash, trial index and seed; see :func:`_belonging`).

    ``expected`` is what its experiment asks for; by default it is read from the parent's
    ``experiment.json`` (None: check the checksums and the trial index only).
    """
    directory = Path(directory)
    if directory.is_symlink():
        return TrialCheck(directory, "damaged", ("the trial directory is a symbolic link",))
    if expected == "read":
        expected = experiment_expectation(directory.parent)
    meta_path = directory / TRIAL_FILES["meta"]
    if not os.path.lexists(meta_path):
        return TrialCheck(directory, "incomplete", ("no meta.json (the trial never finished)",))
    try:
        meta = read_json(meta_path, MAX_META_BYTES)
    except ResultsError as error:
        return TrialCheck(directory, "damaged", (f"meta.json unreadable: {error}",))
    if not isinstance(meta, dict) or meta.get("status") != "done":
        return TrialCheck(directory, "damaged", ("meta.json has no status 'done'",))
    version = meta.get("format_version")
    if version != FORMAT_VERSION:
        return TrialCheck(
            directory,
            "incomplete",
            (f"results format {version!r}, this selftouch writes {FORMAT_VERSION}",),
        )
    listed = meta.get("files")
    if not isinstance(listed, dict):
        return TrialCheck(directory, "damaged", ("meta.json lists no files",))
    problems: list[str] = []
    for role in REQUIRED_TRIAL_FILES:
        if TRIAL_FILES[role] not in listed:
            problems.append(f"meta.json does not list {TRIAL_FILES[role]}")
    for name, record in sorted(listed.items()):
        if not isinstance(record, dict) or Path(str(name)).name != name or name in ("", ".", ".."):
            problems.append(f"meta.json entry {name!r} is malformed")
            continue
        problem = _file_problem(directory / name, record)
        if problem is not None:
            problems.append(problem)
    if not problems:
        problems.extend(_belonging(directory, meta, expected))
        if not problems:
            problems.extend(_config_problems(directory, meta))
    if problems:
        return TrialCheck(directory, "damaged", tuple(problems))
    return TrialCheck(directory, "complete")
