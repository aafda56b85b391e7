"""Checked reading of nested dicts (scenario files, env configs).

A :class:`Section` wraps one mapping together with its key path and source, hands
out typed, range-checked values and, on :meth:`Section.done`, rejects any key that
nobody asked for. Every failure is a :class:`~fovgym.errors.ScenarioError` naming the
source, the key path and what is allowed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from fovgym.errors import ScenarioError

_MISSING = object()


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


class Section:
    """One mapping of a nested document, read key by key.

    Args:
        data: the mapping to read.
        source: the file name (or ``<dict>``) used in error messages.
        path: the key path of this mapping inside the document ("" for the root).
    """

    def __init__(self, data: Any, source: str, path: str = ""):
        if not isinstance(data, Mapping):
            raise ScenarioError(source, path or "<root>",
                                f"expected a mapping of keys to values, got {type(data).__name__}")
        self.data = data
        self.source = source
        self.path = path
        self._used: set[str] = set()

    # ------------------------------------------------------------------ helpers
    def key_path(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str, problem: str) -> ScenarioError:
        return ScenarioError(self.source, self.key_path(key), problem)

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        self._used.add(key)
        if key not in self.data:
            if default is _MISSING:
                raise self.fail(key, "missing required key")
            return default
        return self.data[key]

    def done(self) -> None:
        """Raise for every key that was not read (misspelled or unsupported)."""
        unknown = [str(k) for k in self.data if k not in self._used]
        if unknown:
            allowed = ", ".join(sorted(self._used))
            raise ScenarioError(self.source, self.key_path(unknown[0]),
                                f"unknown key {unknown[0]!r}; allowed keys here: {allowed}")

    # ------------------------------------------------------------------ typed readers
    def number(self, key: str, default: Any = _MISSING, *, lo: float | None = None,
               hi: float | None = None, lo_open: bool = False, hi_open: bool = False) -> float:
        """A finite float within [lo, hi] (open ends when ``*_open``)."""
        value = self.raw(key, default)
        return check_number(value, self.source, self.key_path(key), lo=lo, hi=hi,
                            lo_open=lo_open, hi_open=hi_open)

    def integer(self, key: str, default: Any = _MISSING, *, lo: int | None = None,
                hi: int | None = None) -> int:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise self.fail(key, f"expected an integer, got {value!r}")
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise self.fail(key, f"expected an integer in [{lo}, {hi}], got {value}")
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
        return check_vector(value, length, self.source, self.key_path(key), **bounds)

    def section(self, key: str, default: Any = _MISSING) -> "Section":
        value = self.raw(key, default)
        return Section(value, self.source, self.key_path(key))

    def sequence(self, key: str, default: Any = _MISSING) -> list:
        value = self.raw(key, default)
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
            raise self.fail(key, f"expected a list, got {type(value).__name__}")
        return list(value)


def check_number(value: Any, source: str, path: str, *, lo: float | None = None,
                 hi: float | None = None, lo_open: bool = False, hi_open: bool = False) -> float:
    if not _is_number(value):
        raise ScenarioError(source, path, f"expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ScenarioError(source, path, f"expected a finite number, got {value}")
    below = lo is not None and (value <= lo if lo_open else value < lo)
    above = hi is not None and (value >= hi if hi_open else value > hi)
    if below or above:
        left = "(" if lo_open or lo is None else "["  # infinite ends are never included
        right = ")" if hi_open or hi is None else "]"
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        raise ScenarioError(source, path, f"expected a number in {left}{lo_s}, {hi_s}{right}, got {value:g}")
    return value


def check_vector(value: Any, length: int, source: str, path: str, **bounds: Any) -> np.ndarray:
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise ScenarioError(source, path, f"expected a list of {length} numbers, got {value!r}")
    if len(value) != length:
        raise ScenarioError(source, path, f"expected a list of {length} numbers, got {len(value)}")
    return np.array([check_number(v, source, f"{path}[{i}]", **bounds) for i, v in enumerate(value)],
                    dtype=np.float64)
