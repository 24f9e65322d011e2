"""Strict checks of a study file's values; every message names the file, the line and the key."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from qzs_drake.errors import InputError
from qzs_drake.analyses.study.jsonpos import join_path


@dataclass
class Where:
    """A study file and the line of every key path in it (``jsonpos.loads_with_lines``)."""

    file: str
    lines: dict = field(default_factory=dict)

    def error(self, path: str, msg: str) -> InputError:
        line = self.lines.get(path)
        at = f"line {line}: " if line else ""
        return InputError(f"{self.file}: {at}{path or 'top level'}: {msg}")

    def keys(self, obj, path, required=(), optional=()):
        if not isinstance(obj, dict):
            raise self.error(path, f"expected a JSON object, got {type(obj).__name__}")
        allowed = set(required) | set(optional)
        for k in obj:
            if k not in allowed:
                raise self.error(join_path(path, k), f"unknown key {k!r}; allowed keys are {sorted(allowed)}")
        for k in required:
            if k not in obj:
                raise self.error(path, f"missing required key {k!r}")
        return obj

    def _value(self, obj, key, path, default):
        """(True, value) when ``key`` is given, (False, default) when not and a default
        exists; a missing required key is an error naming ``path``."""
        if key in obj:
            return True, obj[key]
        if default is not None:
            return False, default
        raise self.error(path, f"missing required key {key!r}")

    def number(self, obj, key, path, *, low=None, high=None, low_inclusive=True, default=None,
               integer=False):
        p = join_path(path, key)
        given, v = self._value(obj, key, path, default)
        if not given:
            return v
        ok = not isinstance(v, bool) and isinstance(v, (int, float)) and (not integer or isinstance(v, int))
        if not ok:
            raise self.error(p, f"expected {'an integer' if integer else 'a number'}, got {v!r}")
        return self.bounded(float(v) if not integer else v, p, low=low, high=high, low_inclusive=low_inclusive)

    def bounded(self, v, p, *, low=None, high=None, low_inclusive=True):
        if not math.isfinite(v):
            raise self.error(p, f"must be finite, got {v!r}")
        if low is not None and (v < low if low_inclusive else v <= low):
            raise self.error(p, f"must be {'>=' if low_inclusive else '>'} {low:g}, got {v!r}")
        if high is not None and v > high:
            raise self.error(p, f"must be <= {high:g}, got {v!r}")
        return v

    def numbers(self, obj, key, path, *, low=None, high=None, low_inclusive=True, min_len=1):
        p = join_path(path, key)
        v = obj.get(key)
        if not isinstance(v, list) or len(v) < min_len:
            raise self.error(p, f"expected a list of at least {min_len} number(s), got {v!r}")
        return [self.number({i: x}, i, p, low=low, high=high, low_inclusive=low_inclusive) for i, x in enumerate(v)]

    def choice(self, obj, key, path, choices, default=None):
        p = join_path(path, key)
        given, v = self._value(obj, key, path, default)
        if given and v not in choices:
            raise self.error(p, f"must be one of {list(choices)}, got {v!r}")
        return v

    def text(self, obj, key, path, default=""):
        v = obj.get(key, default)
        if isinstance(v, str):
            return v
        if isinstance(v, list) and all(isinstance(x, str) for x in v):
            return "\n".join(v)
        raise self.error(join_path(path, key), "expected text or a list of strings")
