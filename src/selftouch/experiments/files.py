"""Config files: read and write experiment and study configs as TOML, YAML or JSON.

Reading is guarded, so that a bad file is one clear :class:`~selftouch.validation.ParameterError`
naming it: a file over :data:`MAX_CONFIG_BYTES` is refused before it is parsed, text must be
UTF-8 (a UTF-8 byte-order mark is accepted), and YAML anchors and aliases (``&name`` / ``*name``)
are refused, since a config never needs them and a few nested aliases can expand into gigabytes
(an "alias bomb"). A key given twice in one table is refused (naming it) in every format, rather
than the last one winning. TOML is written with the maintained ``tomli-w`` package.
"""

from __future__ import annotations

import json
import os
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from selftouch.validation import ParameterError, to_dict

if TYPE_CHECKING:
    from selftouch.experiments.config import ExperimentConfig
    from selftouch.experiments.study import StudyConfig

__all__ = [
    "MAX_CONFIG_BYTES",
    "load_experiment",
    "load_study",
    "dumps_toml",
    "dumps_yaml",
]

#: The largest config file read (1 MiB; the largest study preset written out is ~40 KiB).
MAX_CONFIG_BYTES = 1 << 20

_SUFFIXES = (".toml", ".yaml", ".yml", ".json")


def _read_text(path: Path) -> str:
    """The UTF-8 text of a config file of at most :data:`MAX_CONFIG_BYTES` bytes."""
    name = repr(str(path))
    try:
        if not path.is_file():
            what = "is a directory, not a file" if path.is_dir() else "does not exist"
            if os.path.lexists(path) and not path.is_dir():
                what = "is not a regular file (a FIFO, a device or a broken link)"
            raise ParameterError(f"Config file {name} {what}.")
        with path.open("rb") as handle:
            data = handle.read(MAX_CONFIG_BYTES + 1)
    except OSError as error:
        raise ParameterError(
            f"Config file {name} could not be read: {error.strerror or error}."
        ) from None
    if len(data) > MAX_CONFIG_BYTES:
        raise ParameterError(
            f"Config file {name} is larger than the limit of {MAX_CONFIG_BYTES} bytes (1 MiB); "
            f"a config is a few tables of parameters."
        )
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise ParameterError(
            f"Config file {name} is not UTF-8 text (byte 0x{data[error.start]:02x} at position "
            f"{error.start}); save it with the UTF-8 encoding."
        ) from None


def _no_duplicate_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """A JSON object as a dict; a repeated key is an error naming it."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"the key {key!r} is given twice")
        out[key] = value
    return out


def _toml_duplicate(text: str, error: Exception) -> str | None:
    """The key a TOML "Cannot overwrite a value" / "Cannot declare" error is about, if found."""
    import re

    found = re.search(r"line (\d+)", str(error))
    if not found or not re.search(r"overwrite|declare|defined|already", str(error), re.I):
        return None
    lines = text.splitlines()
    number = int(found.group(1))
    if not 1 <= number <= len(lines):
        return None
    line = lines[number - 1].strip()
    key = re.match(r"\[*\s*([^=\]]+?)\s*(\]|=)", line)
    return key.group(1).strip().strip("\"'") if key else None


def _yaml_loader() -> type:
    """A ``yaml.SafeLoader`` that refuses anchors, aliases and repeated keys."""
    import yaml

    class NoAliasLoader(yaml.SafeLoader):
        """SafeLoader without anchors and aliases (no alias bombs) or repeated keys."""

        def construct_mapping(self, node: Any, deep: bool = False) -> Any:
            seen: set[Any] = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                if key in seen:
                    raise yaml.YAMLError(
                        f"the key {key!r} is given twice (line {key_node.start_mark.line + 1})"
                    )
                seen.add(key)
            return super().construct_mapping(node, deep=deep)

        def compose_node(self, parent: Any, index: Any) -> Any:
            event = self.peek_event()
            if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None:
                mark = event.start_mark
                raise yaml.YAMLError(
                    f"YAML anchors and aliases ('&' / '*') are not allowed in a config (line "
                    f"{mark.line + 1}); write the values out"
                )
            return super().compose_node(parent, index)

    return NoAliasLoader


def _read_table(path: str | Path) -> dict[str, Any]:
    """Read a TOML (.toml) or YAML (.yaml, .yml) or JSON (.json) file into plain data."""
    path = Path(path)
    suffix = path.suffix.lower()
    text = _read_text(path)
    if suffix not in _SUFFIXES:
        raise ParameterError(
            f"Config file {str(path)!r}: unknown format {suffix!r}; use .toml, .yaml/.yml or .json."
        )
    try:
        if suffix == ".toml":
            try:
                data: Any = tomllib.loads(text)
            except tomllib.TOMLDecodeError as error:
                key = _toml_duplicate(text, error)
                if key is None:
                    raise
                raise ValueError(f"the key {key!r} is given twice ({error})") from None
        elif suffix in (".yaml", ".yml"):
            import yaml

            data = yaml.load(text, Loader=_yaml_loader()) or {}  # a SafeLoader
        else:
            data = json.loads(text, object_pairs_hook=_no_duplicate_pairs)
    except RecursionError:
        raise ParameterError(f"Config file {str(path)!r} is nested too deeply.") from None
    except Exception as error:  # a syntax error of the file format
        message = " ".join(str(error).split())
        raise ParameterError(f"Config file {str(path)!r} could not be parsed: {message}") from None
    if not isinstance(data, dict):
        raise ParameterError(f"Config file {str(path)!r} must hold a table of parameters.")
    return data


def load_experiment(path: str | Path) -> ExperimentConfig:
    """Load an :class:`ExperimentConfig` from a TOML, YAML or JSON file (a flat table of fields).

    A results file ``experiment.json`` (``{"config": ..., "hash": ...}``) is accepted too.
    """
    from selftouch.experiments.config import ExperimentConfig

    data = _read_table(path)
    if "config" in data and "hash" in data:
        data = data["config"]
    return ExperimentConfig.from_dict(data, where=str(path))


def load_study(path: str | Path) -> StudyConfig:
    """Load a :class:`StudyConfig` from a TOML, YAML or JSON study file (see ``experiments.study``)."""
    from selftouch.experiments.study import StudyConfig

    data: Mapping[str, Any] = _read_table(path)
    if "config" in data and "hash" in data and isinstance(data["config"], Mapping):
        data = data["config"]
    return StudyConfig.from_dict(data)


def _without_none(value: Any) -> Any:
    """Plain data with every None table entry left out (TOML has no null; None is the default)."""
    if isinstance(value, Mapping):
        return {k: _without_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, list | tuple):
        return [_without_none(v) for v in value]
    return value


def dumps_toml(config: ExperimentConfig | StudyConfig) -> str:
    """TOML text of a config, loadable by :func:`load_experiment` / :func:`load_study`."""
    import tomli_w

    from selftouch.experiments.config import ExperimentConfig

    data = _without_none(to_dict(config))
    if not isinstance(config, ExperimentConfig):  # a study: its name, then [[experiments]]
        data = {"name": data["name"], "experiments": data["experiments"]}
    return tomli_w.dumps(data)


def dumps_yaml(config: ExperimentConfig | StudyConfig) -> str:
    """YAML text of a config, loadable by :func:`load_experiment` / :func:`load_study`."""
    import yaml

    return yaml.safe_dump(to_dict(config), sort_keys=False)
