"""The results format: the one module that names, writes and reads every results file.

Every writer (the trial runner, the study directory) and every reader (resume, ``selftouch check``,
``load_results``, ``plot``, ``report``) goes through this module, so that the reader reads exactly what
the writer wrote. The layout (``docs/results-format.md``)::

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
import re
import shutil
import stat
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Literal

import numpy as np
import pandas as pd

from selftouch.atomic import atomic_file, atomic_write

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
    "sha256_of",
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
]

#: Version of this format, recorded in every ``meta.json``; a trial of another version is redone.
FORMAT_VERSION = 2

#: The files of a trial directory, by role.
TRIAL_FILES: dict[str, str] = {
    "config": "config.json",
    "metrics": "metrics.csv",
    "tests": "tests.csv",
    "dataset": "dataset.npz",
    "interest": "interest.npz",
    "modules": "modules.csv",
    "module_tests": "module_tests.csv",
    "choices": "choices.csv",
    "meta": "meta.json",
}
#: Roles every complete trial has (``interest`` only for interest-map strategies; ``modules``,
#: ``module_tests`` and ``choices`` only for modular (whole-body) strategies).
REQUIRED_TRIAL_FILES = ("config", "metrics", "tests", "dataset")

STUDY_FILE = "study.json"
EXPERIMENT_FILE = "experiment.json"
TAXELS_FILE = "taxels.csv"
MODULE_TAXELS_FILE = "module_taxels.csv"
SPACE_FILE = "space.json"
LOCK_FILE = ".lock"

#: Columns of ``metrics.csv``: one row per evaluation checkpoint.
METRICS_COLUMNS = (
    "iteration",
    "movements",
    "touches",
    "cumulative_touches",
    "mre_cm",
    "mre_all_cm",
    "reached_exact",
    "reached_error",
    "unreached",
    "n_targets",
    "eval_repeats",
    "exact_rate",
    "touch_rate",
    "coverage_error_cm",
    "grid_mre_cm",
    "grid_unreached",
    "database_size",
)
#: Columns of ``tests.csv``: one row per checkpoint x test target x try.
TESTS_COLUMNS = (
    "iteration",
    "target",
    "try",
    "target_u",
    "target_v",
    "reached",
    "reached_u",
    "reached_v",
    "error_m",
)
#: Columns of ``modules.csv`` (modular strategies): the metrics of every goal-space module.
MODULES_COLUMNS = ("module", *METRICS_COLUMNS)
#: Columns of ``module_tests.csv`` (modular strategies): the test reaches of every module.
MODULE_TESTS_COLUMNS = ("module", *TESTS_COLUMNS)
#: Columns of a whole-body experiment's ``module_taxels.csv``.
MODULE_TAXELS_COLUMNS = ("module", "taxel", "u", "v", "is_test")
#: Columns of an experiment's ``taxels.csv``.
TAXELS_COLUMNS = ("taxel", "u", "v", "is_test", "reachable")
#: Arrays of ``dataset.npz``.
DATASET_ARRAYS = ("q", "x", "taxel", "goals", "step_touches", "step_movements")
#: Arrays of ``interest.npz``.
INTEREST_ARRAYS = ("iterations", "maps", "low", "high")

_TRIAL_RE = re.compile(r"^trial-(\d{3,})$")

#: The largest ``meta.json`` read (1 MiB; one is about 2 KiB).
MAX_META_BYTES = 1 << 20
#: The largest other JSON record read: ``study.json``, ``experiment.json``, ``space.json``, a
#: trial's ``config.json`` (64 MiB; the paper's study.json is about 100 KiB).
MAX_RECORD_BYTES = 64 << 20
#: The largest CSV table or ``.npz`` archive read (8 GiB; a trial of the largest allowed budget,
#: 10 million iterations of about 120 bytes, writes about 1.2 GiB).
MAX_DATA_BYTES = 8 << 30
#: The deepest nesting of a JSON record (ours nest at most 6 deep).
MAX_JSON_DEPTH = 32
#: The largest ``n_trials`` an experiment record may ask for (``config.MAX_TRIALS``).
MAX_RECORD_TRIALS = 10_000
#: An experiment's directory name as ``study.json`` lists it: one path component, no '..'.
EXPERIMENT_NAME_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.@-]{0,254}")


class ResultsError(Exception):
    """A results file or directory cannot be read or written (the message is one line)."""


class ResultsConflictError(ResultsError):
    """A results directory already holds a different experiment or study."""


class ResultsLockedError(ResultsError):
    """Another process is writing into the same results directory."""


# ------------------------------------------------------------------------------------ writing


_O_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_O_CLOEXEC = getattr(os, "O_CLOEXEC", 0)
_O_NONBLOCK = getattr(os, "O_NONBLOCK", 0)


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


def trial_dir(experiment_dir: str | Path, trial: int) -> Path:
    """The directory of trial ``trial``: ``<experiment_dir>/trial-000``."""
    return Path(experiment_dir) / f"trial-{trial:03d}"


def trial_index(directory: str | Path) -> int | None:
    """The trial index of a ``trial-NNN`` directory name, or None for another name."""
    match = _TRIAL_RE.match(Path(directory).name)
    return int(match.group(1)) if match else None


def trial_dirs(experiment_dir: str | Path) -> list[Path]:
    """The ``trial-NNN`` sub-directories of an experiment directory, by trial index."""
    directory = Path(experiment_dir)
    if not directory.is_dir():
        return []
    found = [(trial_index(p), p) for p in directory.iterdir() if p.is_dir() or p.is_symlink()]
    return [p for i, p in sorted((i, p) for i, p in found if i is not None)]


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


@dataclass(frozen=True)
class TrialExpectation:
    """What a trial of an experiment must record to belong to it.

    Args:
        config_hash: the experiment's config hash (``experiment.json``'s ``hash``).
        n_trials: the experiment's number of trials; seed: its root seed (trial ``i``'s seed is
            ``SeedSequence(seed).spawn(n_trials)[i]``: entropy ``seed``, spawn key ``(i,)``).
    """

    config_hash: str
    n_trials: int
    seed: int


def _record_int(value: Any, name: str, low: int, high: int | None) -> int:
    """An integer field of a record within [low, high]; ResultsError otherwise."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ResultsError(f"its {name} is {value!r}, not an integer")
    if value < low or (high is not None and value > high):
        top = "" if high is None else f" and {high}"
        raise ResultsError(f"its {name} {value} is not between {low}{top}")
    return value


def expectation_of(record: Mapping[str, Any]) -> TrialExpectation:
    """The :class:`TrialExpectation` of an ``experiment.json`` record; ResultsError if malformed."""
    config = record.get("config")
    digest = record.get("hash")
    if not isinstance(config, Mapping) or not isinstance(digest, str):
        raise ResultsError("it lacks a hash or a config table")
    return TrialExpectation(
        config_hash=digest,
        n_trials=_record_int(config.get("n_trials"), "n_trials", 1, MAX_RECORD_TRIALS),
        seed=_record_int(config.get("seed"), "seed", 0, None),
    )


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
        return f"{name} is {_kind(info.st_mode)}, not a regular file"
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


# ----------------------------------------------------------------------------------- reading


def _kind(mode: int) -> str:
    """What a non-regular file is, for a message."""
    for test, what in (
        (stat.S_ISLNK, "a symbolic link"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
        (stat.S_ISDIR, "a directory"),
    ):
        if test(mode):
            return what
    return "not a regular file"


def open_regular(path: str | Path, limit: int) -> IO[bytes]:
    """Open ``path`` for reading if it is a regular file (not a link, FIFO or device) of at most
    ``limit`` bytes, checked before a byte is read; :class:`ResultsError` otherwise."""
    path = Path(path)
    try:
        before = os.lstat(path)
        if not stat.S_ISREG(before.st_mode):
            raise ResultsError(f"{path} is {_kind(before.st_mode)}, not a regular file.")
        fd = os.open(path, os.O_RDONLY | _O_NOFOLLOW | _O_NONBLOCK | _O_CLOEXEC)
    except FileNotFoundError:
        raise ResultsError(f"{path} does not exist.") from None
    except OSError as error:
        raise ResultsError(f"{path} cannot be read ({error.strerror or error}).") from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode) or (info.st_dev, info.st_ino) != (
        before.st_dev,
        before.st_ino,
    ):
        os.close(fd)
        raise ResultsError(f"{path} changed while it was opened; it is not a regular file.")
    if info.st_size > limit:
        os.close(fd)
        raise ResultsError(
            f"{path} has {info.st_size} bytes, more than the {limit} bytes a file of its kind may "
            f"have."
        )
    os.set_blocking(fd, True)
    return os.fdopen(fd, "rb")


def read_bounded(path: str | Path, limit: int) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes (:func:`open_regular`)."""
    with open_regular(path, limit) as handle:
        try:
            data = handle.read(limit + 1)
        except OSError as error:
            raise ResultsError(f"{path} cannot be read ({error.strerror or error}).") from None
    if len(data) > limit:
        raise ResultsError(f"{path} grew past the {limit} bytes a file of its kind may have.")
    return data


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """A JSON object's pairs as a dict; a repeated key is an error."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"the key {key!r} is repeated")
        out[key] = value
    return out


def _depth(value: Any) -> int:
    """How deep lists and tables nest in parsed JSON (iteratively: no recursion limit)."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict | list):
            deepest = max(deepest, depth)
            if depth <= MAX_JSON_DEPTH:
                children = item.values() if isinstance(item, dict) else item
                stack.extend((child, depth + 1) for child in children)
    return deepest


def read_json(path: str | Path, limit: int = MAX_RECORD_BYTES) -> Any:
    """Parse a JSON results file of at most ``limit`` bytes, nesting at most
    :data:`MAX_JSON_DEPTH` deep, without repeated keys; :class:`ResultsError` names the file."""
    path = Path(path)
    data = read_bounded(path, limit)
    try:
        value = json.loads(data.decode("utf-8"), object_pairs_hook=_no_duplicates)
    except RecursionError:
        raise ResultsError(f"{path} nests deeper than {MAX_JSON_DEPTH} levels.") from None
    except (UnicodeDecodeError, ValueError) as error:
        raise ResultsError(f"{path} is not readable JSON ({error}).") from None
    if _depth(value) > MAX_JSON_DEPTH:
        raise ResultsError(f"{path} nests deeper than {MAX_JSON_DEPTH} levels.")
    return value


def _read_csv(path: Path, columns: tuple[str, ...]) -> pd.DataFrame:
    try:
        with open_regular(path, MAX_DATA_BYTES) as handle:
            frame = pd.read_csv(handle)
    except (OSError, ValueError, pd.errors.ParserError) as error:
        raise ResultsError(f"{path} is not a readable CSV file ({error}).") from None
    if tuple(frame.columns) != columns:
        raise ResultsError(
            f"{path} has columns {list(frame.columns)}; this selftouch expects {list(columns)}."
        )
    return frame


def _read_npz(path: Path, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    try:
        with (
            open_regular(path, MAX_DATA_BYTES) as handle,
            np.load(handle, allow_pickle=False) as data,
        ):
            arrays = {name: np.asarray(data[name]) for name in data.files}
    except (OSError, ValueError, KeyError) as error:
        raise ResultsError(f"{path} is not a readable .npz file ({error}).") from None
    except Exception as error:  # zipfile.BadZipFile and relatives of a truncated archive
        raise ResultsError(f"{path} is not a readable .npz file ({error}).") from None
    missing = [n for n in names if n not in arrays]
    if missing:
        raise ResultsError(f"{path} lacks the arrays {missing}.")
    return arrays


def read_meta(directory: str | Path) -> dict[str, Any]:
    """A trial's ``meta.json``."""
    data = read_json(Path(directory) / TRIAL_FILES["meta"], MAX_META_BYTES)
    if not isinstance(data, dict):
        raise ResultsError(f"{Path(directory) / TRIAL_FILES['meta']} is not a table.")
    return data


def read_metrics(directory: str | Path) -> pd.DataFrame:
    """A trial's ``metrics.csv`` (columns :data:`METRICS_COLUMNS`)."""
    return _read_csv(Path(directory) / TRIAL_FILES["metrics"], METRICS_COLUMNS)


def read_tests(directory: str | Path) -> pd.DataFrame:
    """A trial's ``tests.csv`` (columns :data:`TESTS_COLUMNS`)."""
    return _read_csv(Path(directory) / TRIAL_FILES["tests"], TESTS_COLUMNS)


def read_dataset(directory: str | Path) -> dict[str, np.ndarray]:
    """A trial's ``dataset.npz`` (arrays :data:`DATASET_ARRAYS`)."""
    return _read_npz(Path(directory) / TRIAL_FILES["dataset"], DATASET_ARRAYS)


def read_interest(directory: str | Path) -> dict[str, np.ndarray] | None:
    """A trial's ``interest.npz`` (arrays :data:`INTEREST_ARRAYS`), or None if it has none."""
    path = Path(directory) / TRIAL_FILES["interest"]
    if not path.exists():
        return None
    return _read_npz(path, INTEREST_ARRAYS)


def read_modules(directory: str | Path) -> pd.DataFrame | None:
    """A modular trial's ``modules.csv`` (columns :data:`MODULES_COLUMNS`), or None."""
    path = Path(directory) / TRIAL_FILES["modules"]
    return _read_csv(path, MODULES_COLUMNS) if path.exists() else None


def read_module_tests(directory: str | Path) -> pd.DataFrame | None:
    """A modular trial's ``module_tests.csv`` (columns :data:`MODULE_TESTS_COLUMNS`), or None."""
    path = Path(directory) / TRIAL_FILES["module_tests"]
    return _read_csv(path, MODULE_TESTS_COLUMNS) if path.exists() else None


def read_choices(directory: str | Path) -> pd.DataFrame | None:
    """A modular trial's ``choices.csv`` (one row per iteration: the module chosen), or None."""
    path = Path(directory) / TRIAL_FILES["choices"]
    if not path.exists():
        return None
    try:
        with open_regular(path, MAX_DATA_BYTES) as handle:
            frame = pd.read_csv(handle)
    except (OSError, ValueError, pd.errors.ParserError) as error:
        raise ResultsError(f"{path} is not a readable CSV file ({error}).") from None
    if "iteration" not in frame.columns or "module" not in frame.columns:
        raise ResultsError(f"{path} lacks the columns iteration and module.")
    return frame


def read_experiment(directory: str | Path) -> dict[str, Any]:
    """An experiment's ``experiment.json``: name, hash, config, strategy (resolved)."""
    path = Path(directory) / EXPERIMENT_FILE
    data = read_json(path)
    if not isinstance(data, dict) or not {"name", "hash", "config"} <= set(data):
        raise ResultsError(f"{path} lacks name, hash or config.")
    try:
        expectation_of(data)  # n_trials and seed are integers in range, the hash a string
    except ResultsError as error:
        raise ResultsError(f"{path}: {error}.") from None
    return data


def read_space(directory: str | Path) -> dict[str, Any]:
    """An experiment's ``space.json`` (goal space, taxel box, projection, joints)."""
    data = read_json(Path(directory) / SPACE_FILE)
    if not isinstance(data, dict):
        raise ResultsError(f"{Path(directory) / SPACE_FILE} is not a table.")
    return data


def read_taxels(directory: str | Path) -> pd.DataFrame:
    """An experiment's ``taxels.csv`` (columns :data:`TAXELS_COLUMNS`)."""
    return _read_csv(Path(directory) / TAXELS_FILE, TAXELS_COLUMNS)


def read_module_taxels(directory: str | Path) -> pd.DataFrame:
    """A whole-body experiment's ``module_taxels.csv`` (columns :data:`MODULE_TAXELS_COLUMNS`)."""
    return _read_csv(Path(directory) / MODULE_TAXELS_FILE, MODULE_TAXELS_COLUMNS)


def read_study(directory: str | Path) -> dict[str, Any]:
    """A study's ``study.json``: name, experiments, hash, config."""
    path = Path(directory) / STUDY_FILE
    data = read_json(path)
    if not isinstance(data, dict) or not {"name", "experiments", "hash"} <= set(data):
        raise ResultsError(f"{path} lacks name, experiments or hash.")
    names = data["experiments"]
    if not isinstance(names, list):
        raise ResultsError(f"{path}: 'experiments' is not a list of names.")
    for name in names:
        if not isinstance(name, str) or not EXPERIMENT_NAME_RE.fullmatch(name):
            raise ResultsError(
                f"{path}: the experiment {name!r} is not a directory name inside the results "
                f"directory (one path component of letters, digits, '_', '.', '@', '-'; no '..', "
                f"'/' or absolute path)."
            )
    return data
