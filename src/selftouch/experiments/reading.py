"""Reading results files with bounds: regular files only, sizes checked before reading.

Every file is read only if it is a regular file (``lstat``: no FIFO, device or symbolic link) of at
most the bound of its kind (:data:`~selftouch.experiments.layout.MAX_META_BYTES`, ``MAX_RECORD_BYTES``,
``MAX_DATA_BYTES``), compared before reading; JSON may nest at most ``MAX_JSON_DEPTH`` deep and may
not repeat a key. A file that breaks these rules is unreadable (:class:`ResultsError`).
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path
from typing import IO, Any

import numpy as np
import pandas as pd

from selftouch.experiments.layout import (
    DATASET_ARRAYS,
    EXPERIMENT_FILE,
    EXPERIMENT_NAME_RE,
    INTEREST_ARRAYS,
    MAX_DATA_BYTES,
    MAX_JSON_DEPTH,
    MAX_META_BYTES,
    MAX_RECORD_BYTES,
    METRICS_COLUMNS,
    MODULE_TAXELS_COLUMNS,
    MODULE_TAXELS_FILE,
    MODULE_TESTS_COLUMNS,
    MODULES_COLUMNS,
    SPACE_FILE,
    STUDY_FILE,
    TAXELS_COLUMNS,
    TAXELS_FILE,
    TESTS_COLUMNS,
    TRIAL_FILES,
    ResultsError,
    expectation_of,
)

_O_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_O_CLOEXEC = getattr(os, "O_CLOEXEC", 0)
_O_NONBLOCK = getattr(os, "O_NONBLOCK", 0)


def file_kind(mode: int) -> str:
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
            raise ResultsError(f"{path} is {file_kind(before.st_mode)}, not a regular file.")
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
