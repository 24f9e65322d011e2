"""Strict reading of JSON parameter files: unknown keys, wrong types and bounds are refused
with a message that names the file, the key path and (where JSON gives it) the line."""

from __future__ import annotations

from qzs_drake.errors import InputError

import json
import math
from pathlib import Path

PARAMS_DIR = Path(__file__).resolve().parent


class ParameterError(InputError):
    """A parameter file or value that is not acceptable.  The message names the culprit."""


def read_json(path) -> dict:
    """Parse a JSON file; syntax errors name file, line and column."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ParameterError(f"{path}: no such parameter file") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ParameterError(f"{path}: line {exc.lineno}, column {exc.colno}: invalid JSON: {exc.msg}") from None
    if not isinstance(data, dict):
        raise ParameterError(f"{path}: top level must be a JSON object, got {type(data).__name__}")
    return data


def check_keys(obj: dict, where: str, required=(), optional=()) -> None:
    """Refuse unknown keys and missing required keys; ``where`` is e.g. 'file.json: stack.springs[1]'."""
    if not isinstance(obj, dict):
        raise ParameterError(f"{where}: expected a JSON object, got {type(obj).__name__}")
    allowed = set(required) | set(optional)
    unknown = sorted(k for k in obj if k not in allowed)
    if unknown:
        raise ParameterError(f"{where}: unknown key(s) {unknown}; allowed keys are {sorted(allowed)}")
    missing = [k for k in required if k not in obj]
    if missing:
        raise ParameterError(f"{where}: missing required key(s) {missing}")


def number(obj: dict, key: str, where: str, *, low=None, high=None, low_inclusive=False,
           high_inclusive=True, default=None) -> float:
    """A finite number within (low, high]; the message names ``where.key`` and the bound."""
    if key not in obj:
        if default is not None:
            return float(default)
        raise ParameterError(f"{where}: missing required key {key!r}")
    value = obj[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{where}.{key}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(f"{where}.{key}: must be finite, got {value!r}")
    check_bounds(value, f"{where}.{key}", low=low, high=high,
                 low_inclusive=low_inclusive, high_inclusive=high_inclusive)
    return value


def check_bounds(value: float, name: str, *, low=None, high=None, low_inclusive=False,
                 high_inclusive=True) -> float:
    """Raise ParameterError naming ``name`` and the violated bound; return value."""
    if value is None or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"{name}: must be a finite number, got {value!r}")
    if low is not None:
        bad = value < low if low_inclusive else value <= low
        if bad:
            raise ParameterError(f"{name}: must be {'>=' if low_inclusive else '>'} {low}, got {value!r}")
    if high is not None:
        bad = value > high if high_inclusive else value >= high
        if bad:
            raise ParameterError(f"{name}: must be {'<=' if high_inclusive else '<'} {high}, got {value!r}")
    return value


def shipped_parameter_sets(schema: str) -> dict[str, Path]:
    """Names of shipped parameter files (params/*.json) whose "schema" is ``schema``."""
    out = {}
    for p in sorted(PARAMS_DIR.glob("*.json")):
        try:
            if json.loads(p.read_text()).get("schema") == schema:
                out[p.stem] = p
        except (OSError, json.JSONDecodeError):
            continue
    return out


def resolve_parameter_file(name_or_path, schema: str) -> Path:
    """A shipped set's name (e.g. 'seed-000') or a path to a JSON file of that schema."""
    shipped = shipped_parameter_sets(schema)
    if str(name_or_path) in shipped:
        return shipped[str(name_or_path)]
    path = Path(name_or_path)
    if path.suffix == ".json" or path.exists():
        if not path.exists():
            raise ParameterError(f"{path}: no such parameter file")
        return path
    raise ParameterError(
        f"unknown parameter set {str(name_or_path)!r}; shipped {schema} sets are "
        f"{sorted(shipped)} (or give a path to a .json file)")
