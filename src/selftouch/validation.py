"""Parameter validation for configs: constraints declared as data next to the fields.

Every config is a ``@dataclass(frozen=True, kw_only=True)`` whose fields are declared with
:func:`param`, which stores a constraint in the field's metadata. :func:`validate_fields` (called from
``__post_init__``) checks every field and raises :class:`ParameterError` with one wording::

    The 'eps' parameter of DiscretizedProgressConfig must be a float in the range [0.0, 1.0].
    Got 1.5 instead.

:func:`from_dict` builds a (nested) config from plain data and suggests close matches for unknown
names. :func:`to_dict` is its inverse.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Generic, TypeVar, overload

__all__ = [
    "ParameterError",
    "Interval",
    "Options",
    "Sequence_",
    "Anything",
    "param",
    "validate_fields",
    "to_dict",
    "from_dict",
    "flat",
    "flat_fields",
    "flat_init",
    "build_named",
    "Forward",
]


class ParameterError(ValueError):
    """A config parameter or command-line option has a value outside its allowed range."""


class Constraint:
    """A rule a parameter value must satisfy."""

    def check(self, value: Any) -> bool:  # pragma: no cover - interface
        """Whether ``value`` satisfies the rule."""
        raise NotImplementedError

    def describe(self) -> str:  # pragma: no cover - interface
        """The rule in words, as it follows 'must be'."""
        raise NotImplementedError


@dataclass(frozen=True)
class Interval(Constraint):
    """A number in ``[low, high]`` (bounds optional, each closed or open)."""

    kind: type
    low: float | None = None
    high: float | None = None
    closed: typing.Literal["both", "left", "right", "neither"] = "both"
    allow_none: bool = False

    def check(self, value: Any) -> bool:
        """Whether ``value`` is a number of the right kind within the interval."""
        if value is None:
            return self.allow_none
        if isinstance(value, bool):
            return False
        if self.kind is int and not isinstance(value, int):
            return False
        if self.kind is float and not isinstance(value, int | float):
            return False
        if isinstance(value, float) and not math.isfinite(value):
            return False
        if self.low is not None:
            if self.closed in ("both", "left"):
                if value < self.low:
                    return False
            elif value <= self.low:
                return False
        if self.high is not None:
            if self.closed in ("both", "right"):
                if value > self.high:
                    return False
            elif value >= self.high:
                return False
        return True

    def describe(self) -> str:
        """E.g. 'a float in the range [0.0, 1.0]'."""
        name = "an int" if self.kind is int else "a float"
        lo = "-inf" if self.low is None else repr(self.kind(self.low))
        hi = "inf" if self.high is None else repr(self.kind(self.high))
        left = "[" if self.closed in ("both", "left") and self.low is not None else "("
        right = "]" if self.closed in ("both", "right") and self.high is not None else ")"
        text = f"{name} in the range {left}{lo}, {hi}{right}"
        return text + (" or None" if self.allow_none else "")


@dataclass(frozen=True)
class Options(Constraint):
    """One of a fixed set of values."""

    values: tuple[Any, ...]

    def check(self, value: Any) -> bool:
        """Whether ``value`` is one of the options."""
        return any(value == v and type(value) is type(v) for v in self.values)

    def describe(self) -> str:
        """E.g. "one of ['fast', 'physical']"."""
        return f"one of {list(self.values)}"


@dataclass(frozen=True)
class Sequence_(Constraint):
    """A tuple whose every item satisfies ``item``; length within ``[min_len, max_len]``."""

    item: Constraint
    min_len: int = 0
    max_len: int | None = None

    def check(self, value: Any) -> bool:
        """Whether ``value`` is a tuple of valid items of an allowed length."""
        if not isinstance(value, tuple):
            return False
        if len(value) < self.min_len or (self.max_len is not None and len(value) > self.max_len):
            return False
        return all(self.item.check(v) for v in value)

    def describe(self) -> str:
        """E.g. 'a tuple of at least 1 items, each a float in the range ...'."""
        size = (
            f"at least {self.min_len}"
            if self.max_len is None
            else (
                f"{self.min_len} to {self.max_len}"
                if self.min_len != self.max_len
                else f"{self.min_len}"
            )
        )
        return f"a tuple of {size} items, each {self.item.describe()}"


@dataclass(frozen=True)
class Anything(Constraint):
    """Any value of the given type (used for nested configs, checked by their own class)."""

    kind: type | tuple[type, ...]
    allow_none: bool = False

    def check(self, value: Any) -> bool:
        """Whether ``value`` is an instance of ``kind``."""
        return (value is None and self.allow_none) or isinstance(value, self.kind)

    def describe(self) -> str:
        """E.g. 'an instance of BootstrapConfig'."""
        kinds = self.kind if isinstance(self.kind, tuple) else (self.kind,)
        text = " or ".join(f"an instance of {k.__name__}" for k in kinds)
        return text + (" or None" if self.allow_none else "")


T = TypeVar("T")


def param(default: Any = dataclasses.MISSING, *, constraint: Constraint, doc: str = "") -> Any:
    """Declare a config field with its constraint (and a one-line description)."""
    metadata = {"constraint": constraint, "doc": doc}
    if default is dataclasses.MISSING:
        return dataclasses.field(metadata=metadata)
    if isinstance(default, list | dict | set):
        raise TypeError("Config defaults must be immutable (use a tuple).")
    return dataclasses.field(default=default, metadata=metadata)


def flat(kind: type, *, factory: Any = None, doc: str = "") -> Any:
    """Declare a nested config field whose own fields are flat in plain data (and in ``__init__``).

    ``to_dict`` inlines the nested fields; ``from_dict`` and :func:`flat_init` take them by name.
    The default is ``factory()`` (``kind()`` if None).
    """
    metadata = {"constraint": Anything(kind), "doc": doc, "flat": True}
    return dataclasses.field(default_factory=factory or kind, metadata=metadata)


def _is_flat(f: dataclasses.Field[Any]) -> bool:
    return bool(f.metadata.get("flat"))


def _flat_kind(f: dataclasses.Field[Any]) -> type:
    kind: type = f.metadata["constraint"].kind
    return kind


def flat_fields(cls: Any) -> tuple[dataclasses.Field[Any], ...]:
    """The fields of a config as plain data sees them: nested flat configs' fields inlined."""
    out: list[dataclasses.Field[Any]] = []
    for f in dataclasses.fields(cls):
        out.extend(flat_fields(_flat_kind(f)) if _is_flat(f) else (f,))
    return tuple(out)


def flat_init(instance: Any, values: Mapping[str, Any]) -> None:
    """Set the fields of a frozen config from keyword ``values`` (its own and its flat nests').

    A nested flat config is given whole (``task=TaskSpec(...)``), by its fields' names
    (``hand="left"``) or both (the names replace the whole's fields); its ``ParameterError`` names
    the outer config. Unknown names raise ``TypeError``, as a dataclass ``__init__`` does.
    """
    cls = type(instance)
    values = dict(values)
    for f in dataclasses.fields(cls):
        if _is_flat(f):
            kind = _flat_kind(f)
            own = {g.name for g in dataclasses.fields(kind)}
            given = {k: values.pop(k) for k in list(values) if k in own}
            value = values.pop(f.name, None)
            if value is not None and not isinstance(value, kind):
                raise ParameterError(
                    f"The {f.name!r} parameter of {cls.__name__} must be an instance of "
                    f"{kind.__name__}. Got {value!r} instead."
                )
            if value is None:
                factory: Any = f.default_factory
                value = factory()
            if given:
                base = {g: getattr(value, g) for g in own}
                value = build_named(kind, {**base, **given}, cls.__name__)
        elif f.name in values:
            value = values.pop(f.name)
        elif f.default is not dataclasses.MISSING:
            value = f.default
        elif f.default_factory is not dataclasses.MISSING:
            value = f.default_factory()
        else:
            raise TypeError(f"{cls.__name__}.__init__() missing keyword argument {f.name!r}")
        object.__setattr__(instance, f.name, value)
    if values:
        name = next(iter(values))
        raise TypeError(f"{cls.__name__}.__init__() got an unexpected keyword argument {name!r}")


def build_named(kind: type[T], values: Mapping[str, Any], owner: str) -> T:
    """``kind(**values)``, its ``ParameterError`` naming ``owner`` (what the user built or called)."""
    try:
        return kind(**values)
    except ParameterError as error:
        text = str(error).replace(f" of {kind.__name__} ", f" of {owner} ", 1)
        raise ParameterError(text) from None


class Forward(Generic[T]):
    """A read-only attribute that forwards to the same-named field of a nested config.

    ``hand = Forward[str]("task")`` in a class body makes ``config.hand`` read ``config.task.hand``.
    """

    def __init__(self, nest: str) -> None:
        self._nest = nest
        self._name = ""

    def __set_name__(self, owner: type, name: str) -> None:
        self._name = name

    @overload
    def __get__(self, instance: None, owner: type | None = None) -> Forward[T]: ...

    @overload
    def __get__(self, instance: object, owner: type | None = None) -> T: ...

    def __get__(self, instance: object | None, owner: type | None = None) -> Any:
        if instance is None:
            return self
        return getattr(getattr(instance, self._nest), self._name)


def validate_fields(instance: Any) -> None:
    """Check every declared field of a config instance; raise :class:`ParameterError` if one fails."""
    cls_name = type(instance).__name__
    for f in dataclasses.fields(instance):
        constraint = f.metadata.get("constraint")
        if constraint is None:
            raise TypeError(f"Field {cls_name}.{f.name} has no declared constraint.")
        value = getattr(instance, f.name)
        if not constraint.check(value):
            raise ParameterError(
                f"The {f.name!r} parameter of {cls_name} must be {constraint.describe()}. "
                f"Got {value!r} instead."
            )


def to_dict(config: Any) -> dict[str, Any]:
    """Plain nested data (dicts, lists, numbers, strings) of a config, for TOML/YAML/JSON."""

    def convert(value: Any) -> Any:
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            out: dict[str, Any] = {}
            for f in dataclasses.fields(value):
                item = convert(getattr(value, f.name))
                if _is_flat(f):
                    out.update(item)
                else:
                    out[f.name] = item
            return out
        if isinstance(value, tuple | list):
            return [convert(v) for v in value]
        if isinstance(value, Mapping) and not isinstance(value, dict):  # a read-only table
            return dict(value)
        return value

    result = convert(config)
    assert isinstance(result, dict)
    return result


def _suggest(name: str, allowed: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, allowed, n=1)
    return f" Did you mean {close[0]!r}?" if close else ""


def _dataclass_type(annotation: Any) -> type | None:
    """The dataclass type inside an annotation like ``FooConfig | None``, if any."""
    if dataclasses.is_dataclass(annotation):
        return annotation  # type: ignore[return-value]
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        for arg in typing.get_args(annotation):
            if dataclasses.is_dataclass(arg):
                return arg  # type: ignore[return-value]
    return None


def _flat_hints(cls: Any) -> dict[str, Any]:
    """The type hints of a config's fields, nested flat configs' fields inlined."""
    hints = dict(typing.get_type_hints(cls))
    for f in dataclasses.fields(cls):
        if _is_flat(f):
            hints.update(_flat_hints(_flat_kind(f)))
    return hints


def from_dict(cls: type[T], data: Mapping[str, Any], *, where: str = "") -> T:
    """Build config ``cls`` from plain data; unknown names raise with a close-match suggestion."""
    if not isinstance(data, Mapping):
        raise ParameterError(
            f"{where or cls.__name__} must be a table of parameters; got {type(data).__name__}."
        )
    hints = _flat_hints(cls)
    names = [f.name for f in flat_fields(cls)]
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        if key not in names:
            raise ParameterError(
                f"Unknown parameter {key!r} for {cls.__name__}{' in ' + where if where else ''}."
                f"{_suggest(str(key), names)} Allowed: {names}."
            )
        sub = _dataclass_type(hints[key])
        if sub is not None and isinstance(value, Mapping):
            value = from_dict(sub, value, where=f"{where + '.' if where else ''}{key}")
        elif isinstance(value, list):
            value = tuple(value)
        kwargs[key] = value
    try:
        return cls(**kwargs)
    except TypeError as error:  # a missing required field
        raise ParameterError(f"{cls.__name__}: {error}") from None
