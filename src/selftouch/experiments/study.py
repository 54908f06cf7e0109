"""Studies: named lists of experiments run into one results directory, and study files.

A study file holds ``name``, an optional ``base`` table (fields shared by every experiment), an
optional ``grid`` table (field -> list of values; the cartesian product is taken, in the order
written) and an optional ``experiments`` list (each a table merged over ``base``)::

    name = "my-study"
    [base]
    n_trials = 5
    [grid]
    part = ["torso", "head"]
    strategy = ["rgb", "dgb-32x32"]
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from selftouch.experiments.config import ExperimentConfig, _Name
from selftouch.experiments.variants import config_hash
from selftouch.validation import (
    Anything,
    ParameterError,
    Sequence_,
    _suggest,
    param,
    to_dict,
    validate_fields,
)

__all__ = ["StudyConfig"]


@dataclass(frozen=True, kw_only=True)
class StudyConfig:
    """A named list of experiments run together into one results directory."""

    name: str = param(constraint=_Name(), doc="Study name.")
    """Study name (used for the default results directory)."""
    experiments: tuple[ExperimentConfig, ...] = param(
        constraint=Sequence_(Anything(ExperimentConfig), min_len=1),
        doc="The experiments; their names must be distinct.",
    )
    """The experiments; their names (``ExperimentConfig.name``) must be distinct."""

    def __post_init__(self) -> None:
        if isinstance(self.experiments, list):
            object.__setattr__(self, "experiments", tuple(self.experiments))
        validate_fields(self)
        seen: set[str] = set()
        for experiment in self.experiments:
            if experiment.name in seen:
                raise ParameterError(
                    f"StudyConfig {self.name!r}: two experiments are named {experiment.name!r}; "
                    f"give them distinct 'label's."
                )
            seen.add(experiment.name)

    def to_dict(self) -> dict[str, Any]:
        """Plain data of this study (the expanded list of experiments)."""
        return to_dict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> StudyConfig:
        """Build from plain data: ``name``, ``base``, ``grid``, ``experiments`` (see module doc)."""
        return _study_from_dict(data)

    @property
    def hash(self) -> str:
        """Stable sha256 (hex) of the study's name and its experiments' hashes."""
        return config_hash(self)

    @property
    def n_trials(self) -> int:
        """Total number of trials over all experiments."""
        return sum(e.n_trials for e in self.experiments)

    def replace_all(self, **changes: Any) -> StudyConfig:
        """A copy with ``changes`` applied to every experiment (e.g. ``n_trials=2``)."""
        return dataclasses.replace(
            self, experiments=tuple(dataclasses.replace(e, **changes) for e in self.experiments)
        )


_STUDY_KEYS = ("name", "base", "grid", "experiments")


def _study_from_dict(data: Mapping[str, Any]) -> StudyConfig:
    """Expand a study table (name, base, grid, experiments) into a :class:`StudyConfig`."""
    if not isinstance(data, Mapping):
        raise ParameterError(f"A study must be a table of parameters; got {type(data).__name__}.")
    for key in data:
        if key not in _STUDY_KEYS:
            raise ParameterError(
                f"Unknown study key {key!r}.{_suggest(str(key), _STUDY_KEYS)} "
                f"Allowed: {list(_STUDY_KEYS)}."
            )
    if "name" not in data:
        raise ParameterError("A study needs a 'name'.")
    base = dict(data.get("base", {}))
    grid = data.get("grid", {})
    listed = data.get("experiments", [])
    if not isinstance(grid, Mapping):
        raise ParameterError("The study 'grid' must be a table of field -> list of values.")
    if not isinstance(listed, list | tuple):
        raise ParameterError("The study 'experiments' must be a list of tables.")
    if "experiments" in data and not listed:
        raise ParameterError(
            "The study 'experiments' list is empty; list at least one experiment, or leave the "
            "key out (a study of 'base' and 'grid' only)."
        )
    entries: list[dict[str, Any]] = []
    if grid:
        keys = list(grid)
        for key in keys:
            if not isinstance(grid[key], list | tuple) or not grid[key]:
                raise ParameterError(f"The study grid entry {key!r} must be a non-empty list.")
        for values in itertools.product(*(grid[k] for k in keys)):
            entries.append({**base, **dict(zip(keys, values, strict=True))})
    for i, entry in enumerate(listed):
        if not isinstance(entry, Mapping):
            raise ParameterError(f"experiments[{i}] must be a table of parameters.")
        entries.append({**base, **entry})
    if not entries:
        entries.append(base)
    experiments = tuple(
        ExperimentConfig.from_dict(entry, where=f"experiments[{i}]")
        for i, entry in enumerate(entries)
    )
    return StudyConfig(name=data["name"], experiments=experiments)
