"""The one checked reader of nested dicts: scenario files, env configs, layout settings,
planner settings and training recipes.

A :class:`Section` wraps one mapping together with its key path and source, hands
out typed, range-checked values and, on :meth:`Section.done`, rejects any key that
nobody asked for (saying which allowed key it probably meant). :func:`read_dataclass`
reads a whole frozen dataclass from a section by its fields' types and metadata, so a
config is declared once, as a dataclass. Every failure is a
:class:`~fovgym.core.errors.ConfigError` (or the subclass the section was made with, such as
:class:`~fovgym.core.errors.ScenarioError`) naming the source, the key path and what is allowed.
"""

from __future__ import annotations

import copy
import difflib
import math
import types
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, is_dataclass, replace
from enum import Enum
from typing import Any, Callable

import numpy as np

from fovgym.core.errors import ConfigError, ScenarioError

_MISSING = object()


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


class Section:
    """One mapping of a nested document, read key by key.

    Args:
        data: the mapping to read.
        source: the file name (or ``<dict>``) used in error messages.
        path: the key path of this mapping inside the document ("" for the root).
        error: the :class:`ConfigError` subclass raised (default :class:`ScenarioError`,
            which scenario and env-config users catch).
    """

    def __init__(self, data: Any, source: str, path: str = "", error: type[ConfigError] = ScenarioError):
        if not isinstance(data, Mapping):
            raise error(source, path or "<root>",
                        f"expected a mapping of keys to values, got {type(data).__name__}")
        self.data = data
        self.source = source
        self.path = path
        self.error = error
        self._used: set[str] = set()

    # ------------------------------------------------------------------ helpers
    def key_path(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str, problem: str) -> ConfigError:
        return self.error(self.source, self.key_path(key), problem)

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        self._used.add(key)
        if key not in self.data:
            if default is _MISSING:
                close = difflib.get_close_matches(key, [str(k) for k in self.data], n=1, cutoff=0.6)
                hint = f" (found {close[0]!r}: did you mean {key!r}?)" if close else ""
                raise self.fail(key, f"missing required key{hint}")
            return default
        return self.data[key]

    def done(self) -> None:
        """Raise for every key that was not read (misspelled or unsupported)."""
        unknown = [str(k) for k in self.data if k not in self._used]
        if unknown:
            allowed = ", ".join(sorted(self._used))
            close = difflib.get_close_matches(unknown[0], sorted(self._used), n=1, cutoff=0.6)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise self.fail(unknown[0], f"unknown key {unknown[0]!r}{hint}; allowed keys here: {allowed}")

    # ------------------------------------------------------------------ typed readers
    def number(self, key: str, default: Any = _MISSING, *, lo: float | None = None,
               hi: float | None = None, lo_open: bool = False, hi_open: bool = False) -> float:
        """A finite float within [lo, hi] (open ends when ``*_open``)."""
        value = self.raw(key, default)
        return check_number(value, self.source, self.key_path(key), lo=lo, hi=hi,
                            lo_open=lo_open, hi_open=hi_open, error=self.error)

    def integer(self, key: str, default: Any = _MISSING, *, lo: int | None = None,
                hi: int | None = None) -> int:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise self.fail(key, f"expected an integer, got {value!r}")
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            allowed = f"in [{lo}, {hi}]" if lo is not None and hi is not None else \
                (f">= {lo}" if lo is not None else f"<= {hi}")
            raise self.fail(key, f"expected an integer {allowed}, got {value}")
        return int(value)

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, (bool, np.bool_)):
            raise self.fail(key, f"expected true or false, got {value!r}")
        return bool(value)

    def string(self, key: str, default: Any = _MISSING, *, choices: Sequence[str] | None = None) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise self.fail(key, f"expected a string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.fail(key, f"expected one of {', '.join(map(repr, choices))}, got {value!r}")
        return value

    def vector(self, key: str, length: int, default: Any = _MISSING, **bounds: Any) -> np.ndarray:
        """A list of ``length`` finite numbers as float64 array."""
        value = self.raw(key, default)
        return check_vector(value, length, self.source, self.key_path(key), error=self.error, **bounds)

    def section(self, key: str, default: Any = _MISSING) -> "Section":
        value = self.raw(key, default)
        return Section(value, self.source, self.key_path(key), self.error)

    def sequence(self, key: str, default: Any = _MISSING) -> list:
        value = self.raw(key, default)
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
            raise self.fail(key, f"expected a list, got {type(value).__name__}")
        return list(value)


def check_number(value: Any, source: str, path: str, *, lo: float | None = None,
                 hi: float | None = None, lo_open: bool = False, hi_open: bool = False,
                 error: type[ConfigError] = ScenarioError) -> float:
    if not _is_number(value):
        raise error(source, path, f"expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise error(source, path, f"expected a finite number, got {value}")
    below = lo is not None and (value <= lo if lo_open else value < lo)
    above = hi is not None and (value >= hi if hi_open else value > hi)
    if below or above:
        left = "(" if lo_open or lo is None else "["  # infinite ends are never included
        right = ")" if hi_open or hi is None else "]"
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        raise error(source, path, f"expected a number in {left}{lo_s}, {hi_s}{right}, got {value:g}")
    return value


def check_vector(value: Any, length: int, source: str, path: str, error: type[ConfigError] = ScenarioError,
                 **bounds: Any) -> np.ndarray:
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise error(source, path, f"expected a list of {length} numbers, got {value!r}")
    if len(value) != length:
        raise error(source, path, f"expected a list of {length} numbers, got {len(value)}")
    return np.array([check_number(v, source, f"{path}[{i}]", error=error, **bounds) for i, v in enumerate(value)],
                    dtype=np.float64)


# ---------------------------------------------------------------------------- dataclasses
FieldReader = Callable[[Section, str, Any], Any]
"""Custom reader of one field: ``(section, key, default) -> value``."""


def option(default: Any = None, doc: str = "", *, factory: Callable[[], Any] | None = None,
           reader: FieldReader | None = None, **checks: Any) -> Any:
    """A config dataclass field: its default, a one-line doc and the reader's checks
    (``lo``, ``hi``, ``lo_open``, ``hi_open``, ``choices``; ``reader`` for a custom one)."""
    meta = {"doc": doc, **checks}
    if reader is not None:
        meta["reader"] = reader
    if factory is not None:
        return field(default_factory=factory, metadata=meta)
    return field(default=default, metadata=meta)


def _unwrap_optional(kind: Any) -> tuple[Any, bool]:
    """(X, True) for ``X | None``, else (kind, False)."""
    if typing.get_origin(kind) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(kind) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(kind)) == 2:
            return args[0], True
    return kind, False


def _read_value(sec: Section, key: str, default: Any, kind: Any, meta: Mapping[str, Any]) -> Any:
    kind, optional = _unwrap_optional(kind)
    if optional:
        if sec.raw(key, default) is None:
            return None
        default = sec.raw(key, default)
    bounds = {k: meta[k] for k in ("lo", "hi", "lo_open", "hi_open") if k in meta}
    origin = typing.get_origin(kind)
    if isinstance(kind, type) and issubclass(kind, Enum):
        value = sec.string(key, default.value if isinstance(default, Enum) else default,
                           choices=[m.value for m in kind])
        return kind(value)
    if kind is bool:
        return sec.boolean(key, default)
    if kind is int:
        return sec.integer(key, default, lo=meta.get("lo"), hi=meta.get("hi"))
    if kind is float:
        return sec.number(key, default, **bounds)
    if kind is str:
        return sec.string(key, default, choices=meta.get("choices"))
    if origin is tuple:
        return _read_tuple(sec, key, default, typing.get_args(kind), meta)
    if kind is dict or origin is dict:
        value = sec.raw(key, default)
        if not isinstance(value, Mapping):
            raise sec.fail(key, f"expected a mapping, got {type(value).__name__}")
        return copy.deepcopy(dict(value))
    if isinstance(kind, type) and is_dataclass(kind):
        base = default if is_dataclass(default) else kind()
        return read_dataclass(sec.section(key, {}), base)
    raise TypeError(f"read_dataclass: no reader for {key!r} of type {kind!r}; give it reader=")


def _read_tuple(sec: Section, key: str, default: Any, args: tuple, meta: Mapping[str, Any]) -> tuple:
    """``tuple[float, float]`` (fixed length) or ``tuple[int, ...]`` (non-empty, any length), of
    numbers or (``tuple[str, ...]``) strings."""
    item = args[0] if args else float
    value = sec.raw(key, list(default) if default is not None else _MISSING)
    variable = len(args) == 2 and args[1] is Ellipsis
    length = None if variable else len(args)
    noun = "integers" if item is int else "numbers"
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)) or \
            (length is not None and len(value) != length) or (length is None and not len(value)):
        want = f"a list of {length} {noun}" if length is not None else f"a non-empty list of {noun}"
        raise sec.fail(key, f"expected {want}, got {value!r}")
    if item is str:
        choices = meta.get("choices")
        for i, v in enumerate(value):
            if not isinstance(v, str) or (choices is not None and v not in choices):
                allowed = f"one of {', '.join(map(repr, choices))}" if choices is not None else "a string"
                raise sec.error(sec.source, f"{sec.key_path(key)}[{i}]", f"expected {allowed}, got {v!r}")
        return tuple(value)
    bounds = {k: meta[k] for k in ("lo", "hi", "lo_open", "hi_open") if k in meta}
    numbers = [check_number(v, sec.source, f"{sec.key_path(key)}[{i}]", error=sec.error, **bounds)
               for i, v in enumerate(value)]
    if item is int:
        if any(isinstance(raw, bool) or not v.is_integer() for raw, v in zip(value, numbers)):
            raise sec.fail(key, f"expected a list of integers, got {list(value)!r}")
        return tuple(int(v) for v in numbers)
    return tuple(numbers)


def read_dataclass(sec: Section, base: Any) -> Any:
    """A copy of the frozen dataclass ``base`` with every key present in ``sec`` read and
    checked by its field's type (bool, int, float, str, Enum, ``tuple[...]``, dict, a
    nested dataclass, ``X | None``) and metadata (see :func:`option`); unknown keys raise.
    Errors raised while building the dataclass (its ``__post_init__`` checks, as
    ConfigError naming a field) are re-raised with the section's source and key path."""
    hints = typing.get_type_hints(type(base))
    values = {}
    for f in fields(base):
        if not f.init:
            continue
        default = getattr(base, f.name)
        reader = f.metadata.get("reader")
        values[f.name] = (reader(sec, f.name, default) if reader is not None
                          else _read_value(sec, f.name, default, hints[f.name], f.metadata))
    sec.done()
    try:
        return replace(base, **values)
    except ConfigError as exc:
        if exc.source == sec.source and exc.key.startswith(sec.path):
            raise
        raise sec.error(sec.source, sec.key_path(exc.key) if exc.key else sec.path, exc.problem) from None


@dataclass(frozen=True)
class Rule:
    """A check across fields of a config dataclass: ``holds(config)`` must be true, else
    ``problem(config)`` says what is wrong with the field ``key``."""

    key: str
    holds: Callable[[Any], bool]
    problem: Callable[[Any], str]


def check_fields(config: Any, source: str, rules: Sequence[Rule] = (),
                 error: type[ConfigError] = ScenarioError) -> None:
    """Check a config dataclass made in code as :func:`read_dataclass` checks one read from a
    document: every number (and every element of a tuple) against its field's ``lo``/``hi``
    bounds, ``choices``, ``ordered`` tuples (min <= max), then each of ``rules``.

    Raises:
        error: naming ``source``, the field and what is allowed.
    """
    for f in fields(config):
        meta, value = f.metadata, getattr(config, f.name)
        if value is None or isinstance(value, (bool, str, Enum)) or is_dataclass(value):
            if isinstance(value, str) and meta.get("choices") and value not in meta["choices"]:
                raise error(source, f.name, f"expected one of {', '.join(map(repr, meta['choices']))}, got {value!r}")
            continue
        bounds = {k: meta[k] for k in ("lo", "hi", "lo_open", "hi_open") if k in meta}
        items = list(value) if isinstance(value, tuple) else [value]
        for i, item in enumerate(items):
            path = f"{f.name}[{i}]" if isinstance(value, tuple) else f.name
            if isinstance(item, str):
                if meta.get("choices") and item not in meta["choices"]:
                    raise error(source, path, f"expected one of {', '.join(map(repr, meta['choices']))}, "
                                              f"got {item!r}")
                continue
            if meta.get("choices") and item not in meta["choices"]:
                raise error(source, path, f"expected one of {', '.join(map(str, meta['choices']))}, got {item}")
            check_number(item, source, path, error=error, **bounds)
        if meta.get("ordered") and any(a > b for a, b in zip(items, items[1:])):
            raise error(source, f.name, f"expected [min, max] with min <= max, got {items}")
    for rule in rules:
        if not rule.holds(config):
            raise error(source, rule.key, rule.problem(config))


def config_docs(cls: type) -> dict[str, str]:
    """One-line doc of every field of config dataclass ``cls`` (for help texts)."""
    return {f.name: f.metadata.get("doc", "") for f in fields(cls)}


def plain(value: Any) -> Any:
    """A config value as plain YAML/JSON data: dataclasses as dicts, enums as their values,
    tuples as lists (what :func:`read_dataclass` reads back)."""
    if is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in fields(value) if f.init}
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, Mapping):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


__all__ = ["Rule", "Section", "check_fields", "check_number", "check_vector", "config_docs", "option", "plain",
           "read_dataclass"]
