"""Strict reading of JSON parameter files: unknown keys, wrong types and bounds are refused
with a message that names the file, the key path and (where JSON gives it) the line."""

from __future__ import annotations

from qzs_drake.checks import ParameterError, check_bounds  # noqa: F401  (re-exported: the loaders' API)

import json
import math
import re
from pathlib import Path

from qzs_drake.schemas import first_problem

PARAMS_DIR = Path(__file__).resolve().parent


def read_json(path: str | Path) -> dict:
    """Parse a JSON file (UTF-8, a byte-order mark allowed); syntax errors, duplicate keys
    and non-finite numbers (NaN, Infinity, 1e400) name file, line and key path.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    dict
        The top-level object.

    Raises
    ------
    ParameterError
        No such file, not UTF-8, invalid JSON, a duplicate key, a non-finite number, or a
        top level that is not an object.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "p.json"
    >>> _ = path.write_text('{"a": 1,\\n "b": {"c": NaN}}')
    >>> read_json(path)
    Traceback (most recent call last):
    ...
    qzs_drake.checks.ParameterError: .../p.json: line 2: b.c: must be a finite number, got NaN
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise ParameterError(f"{path}: no such parameter file") from None
    except IsADirectoryError:
        raise ParameterError(f"{path}: is a folder, not a parameter file") from None
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{path}: not UTF-8 text (byte {exc.start}: {exc.reason})") from None
    except OSError as exc:
        raise ParameterError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    try:
        data = loads_strict(text)
    except json.JSONDecodeError as exc:
        raise ParameterError(f"{path}: line {exc.lineno}, column {exc.colno}: invalid JSON: {exc.msg}") from None
    except JsonContentError as exc:
        raise ParameterError(f"{path}: line {exc.line}: {exc.key_name}: {exc.problem}") from None
    if not isinstance(data, dict):
        raise ParameterError(f"{path}: top level must be a JSON object, got {type(data).__name__}")
    return data


class JsonContentError(ValueError):
    """Syntactically valid JSON this project refuses: a duplicate key or a non-finite number.

    ``keypath`` (tuple of keys and list indices), ``line`` (1-based), ``problem``."""

    def __init__(self, keypath, line, problem):
        self.keypath, self.line, self.problem = tuple(keypath), line, problem
        super().__init__(f"line {line}: {self.key_name}: {problem}")

    @property
    def key_name(self) -> str:
        return keypath_name(self.keypath) or "(top level)"


def keypath_name(keypath: tuple) -> str:
    """('stack', 'springs', 1, 'thickness_mm') -> 'stack.springs[1].thickness_mm'.

    Examples
    --------
    >>> keypath_name(("stack", "springs", 1, "thickness_mm"))
    'stack.springs[1].thickness_mm'
    """
    out = ""
    for k in keypath:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else str(k))
    return out


def loads_strict(text: str):
    """``json.loads`` that refuses duplicate keys and NaN / Infinity / overflowing numbers
    (:class:`JsonContentError` with the key path and line); a leading BOM is dropped.

    Examples
    --------
    >>> loads_strict('{"a": [1, 2.5]}')
    {'a': [1, 2.5]}
    >>> loads_strict('{"a": 1,\\n "a": 2}')
    Traceback (most recent call last):
    ...
    qzs_drake.params.loading.JsonContentError: line 2: a: duplicate key (each key may appear once)
    """
    text = text[1:] if text.startswith("\ufeff") else text
    flagged = []

    def pairs(items):
        keys = [k for k, _ in items]
        if len(set(keys)) != len(keys):
            flagged.append("duplicate")
        return dict(items)

    def constant(name):
        flagged.append("constant")
        return float(name.replace("Infinity", "inf"))

    def big(s):
        v = float(s)
        if not math.isfinite(v):
            flagged.append("overflow")
        return v

    data = json.loads(text, object_pairs_hook=pairs, parse_constant=constant, parse_float=big)
    if flagged:
        raise _locate_problem(text)
    return data


_WS = re.compile(r"[ \t\n\r]*")


def json_value_positions(text: str, check: bool = False) -> dict:
    """Map each value's key path (tuple of keys / list indices) to its character offset in
    ``text`` (JSON that ``json.loads`` accepted; used to give errors a line number).

    ``check``: raise :class:`JsonContentError` at the first duplicate key or non-finite number.
    """
    decoder = json.JSONDecoder()
    positions = {}

    def line(i):
        return text.count("\n", 0, i) + 1

    def skip(i):
        return _WS.match(text, i).end()

    def value(i, path):
        i = skip(i)
        positions[path] = i
        c = text[i]
        if c == "{":
            i = skip(i + 1)
            if text[i] == "}":
                return i + 1
            seen = set()
            while True:
                i = skip(i)
                start = i
                key, i = json.decoder.scanstring(text, i + 1)
                if check and key in seen:
                    raise JsonContentError(path + (key,), line(start), "duplicate key (each key may appear once)")
                seen.add(key)
                i = skip(i) + 1  # ':'
                i = skip(value(i, path + (key,)))
                if text[i] == ",":
                    i += 1
                    continue
                return i + 1  # '}'
        if c == "[":
            i = skip(i + 1)
            if text[i] == "]":
                return i + 1
            k = 0
            while True:
                i = skip(value(i, path + (k,)))
                k += 1
                if text[i] == ",":
                    i += 1
                    continue
                return i + 1  # ']'
        v, end = decoder.raw_decode(text, i)
        if check and isinstance(v, float) and not math.isfinite(v):
            raise JsonContentError(path, line(i), f"must be a finite number, got {text[i:end]}")
        return end

    value(0, ())
    return positions


def _locate_problem(text: str) -> JsonContentError:
    """The first duplicate key or non-finite number of already-valid JSON text."""
    try:
        json_value_positions(text, check=True)
    except JsonContentError as exc:
        return exc
    return JsonContentError((), 1, "refused")  # pragma: no cover - flagged but not found


def check_keys(obj: dict, where: str, required: tuple = (), optional: tuple = ()) -> None:
    """Refuse unknown keys and missing required keys; ``where`` is e.g. 'file.json: stack.springs[1]'.

    Examples
    --------
    >>> check_keys({"a": 1, "bb": 2}, "f.json: x", required=("a",), optional=("b",))
    Traceback (most recent call last):
    ...
    qzs_drake.checks.ParameterError: f.json: x: unknown key(s) ['bb']; allowed keys are ['a', 'b']
    """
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
    """A finite number within (low, high]; the message names ``where.key`` and the bound.

    Examples
    --------
    >>> number({"mass_kg": 2}, "mass_kg", "f.json", low=0.0)
    2.0
    >>> number({"mass_kg": 0}, "mass_kg", "f.json", low=0.0)
    Traceback (most recent call last):
    ...
    qzs_drake.checks.ParameterError: f.json.mass_kg: must be > 0.0, got 0.0
    """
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


def string(obj: dict, key: str, where: str, default=None) -> str:
    """A non-empty text value; the message names ``where.key``."""
    if key not in obj:
        if default is not None:
            return default
        raise ParameterError(f"{where}: missing required key {key!r}")
    value = obj[key]
    if not isinstance(value, str) or not value.strip():
        raise ParameterError(f"{where}.{key}: expected a non-empty text, got {value!r}")
    return value


def shipped_parameter_sets(schema: str) -> dict[str, Path]:
    """Names of shipped parameter files (params/*.json) whose "schema" is ``schema``.

    Examples
    --------
    >>> sorted(shipped_parameter_sets("qzs-quarter-car/1"))
    ['dmax', 'paper', 'traditional']
    """
    out = {}
    for p in sorted(PARAMS_DIR.glob("*.json")):
        try:
            if json.loads(p.read_text(encoding="utf-8-sig")).get("schema") == schema:
                out[p.stem] = p
        except (OSError, json.JSONDecodeError):
            continue
    return out


def resolve_parameter_file(name_or_path: str | Path, schema: str) -> Path:
    """A shipped set's name (e.g. 'seed-000') or a path to a JSON file of that schema.

    Raises
    ------
    ParameterError
        A ``.json`` path that does not exist, or a name that is no shipped set (listing them).

    Examples
    --------
    >>> resolve_parameter_file("seed-000", "qzs-disk-stack/1").name
    'seed-000.json'
    """
    shipped = shipped_parameter_sets(schema)
    return resolve_named_file(name_or_path, shipped, "parameter file", f"unknown parameter set {str(name_or_path)!r}; "
                              f"shipped {schema} sets are {sorted(shipped)} (or give a path to a .json file)")


def resolve_named_file(name_or_path, shipped: dict, what: str, unknown_message: str) -> Path:
    """``shipped[name]`` for a shipped name, else an existing file's path (a folder refused); a ``.json``
    path that does not exist, or another name, is a ParameterError (``unknown_message`` for a name)."""
    if str(name_or_path) in shipped:
        return shipped[str(name_or_path)]
    path = Path(name_or_path)
    if path.suffix == ".json" or path.exists():
        if not path.exists():
            raise ParameterError(f"{path}: no such {what}")
        if path.is_dir():
            raise ParameterError(f"{path}: is a folder, not a {what}")
        return path
    raise ParameterError(unknown_message)


def line_of(positions: dict, text: str, keypath: tuple) -> int | None:
    """The 1-based line of ``keypath`` (or of its nearest enclosing value) in ``text``, from
    :func:`json_value_positions`; None when nothing of it is there."""
    keypath = tuple(keypath)
    while keypath not in positions and keypath:
        keypath = keypath[:-1]
    pos = positions.get(keypath)
    return None if pos is None else text.count("\n", 0, pos) + 1


def check_schema(data: dict, format_name: str, where: str | Path, path: str | Path | None = None) -> None:
    """Validate a parsed parameter file against its shipped JSON Schema (:mod:`qzs_drake.schemas`).

    Runs after a parser's own checks, so that their messages come first; a departure they
    missed is refused the same way: ParameterError naming the file, the line and the key path.

    Parameters
    ----------
    data : dict
        The parsed document.
    format_name : str
        Its format, e.g. ``"qzs-disk-stack/1"``.
    where : str or Path
        What the message names first: the file.
    path : str or Path, optional
        The file to find the line in (default ``where``); one that cannot be read back
        gives a message without a line.

    Raises
    ------
    ParameterError
        ``"<file>: line <n>: <key path>: <what is wrong>"``.
    """
    problem = first_problem(data, format_name)
    if problem is None:
        return
    line = None
    try:
        text = Path(where if path is None else path).read_text(encoding="utf-8-sig")
        line = line_of(json_value_positions(text), text, problem.keypath)
    except (OSError, ValueError, IndexError):
        pass
    at = f"line {line}: " if line else ""
    raise ParameterError(f"{where}: {at}{keypath_name(problem.keypath) or '(top level)'}: {problem.message} "
                         f"(schema {format_name})")
