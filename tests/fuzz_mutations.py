"""Mutations of JSON text for the fuzz tests (tests/test_fuzz_*.py): each returns the mutated
text and what the refusal must name."""

import json
import re

MUTATIONS = ("drop", "nan", "inf", "overflow", "duplicate", "wrong_type", "truncate", "bad_encoding", "unknown_key")


def leaves(obj, path=()):
    """Every (key path, value) of numbers inside dicts (not list indices at the end)."""
    out = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += leaves(v, path + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += leaves(v, path + (i,))
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        out.append((path, obj))
    return out


def _get(obj, path):
    for k in path:
        obj = obj[k]
    return obj


def _copy(data):
    return json.loads(json.dumps(data))


def mutate(data: dict, kind: str, draw_index, required_paths) -> tuple:
    """(bytes of the mutated file, text the error message must contain)."""
    if kind == "drop":
        path = required_paths[draw_index(len(required_paths))]
        d = _copy(data)
        del _get(d, path[:-1])[path[-1]]
        return json.dumps(d, indent=1).encode(), path[-1]
    nums = leaves(data)
    path, _ = nums[draw_index(len(nums))]
    key = str(path[-1])
    if kind in ("nan", "inf", "overflow", "wrong_type"):
        marker = "__MUTATED__"
        d = _copy(data)
        _get(d, path[:-1])[path[-1]] = marker
        token = {"nan": "NaN", "inf": "-Infinity", "overflow": "1e400", "wrong_type": '"12"'}[kind]
        return json.dumps(d, indent=1).replace(f'"{marker}"', token).encode(), key
    if kind == "duplicate":
        text = json.dumps(data, indent=1)
        # repeat the first key of the top-level object
        first = next(iter(data))
        line = f' "{first}": {json.dumps(data[first])},\n'
        return text.replace("{\n", "{\n" + line, 1).encode(), "duplicate key"
    if kind == "truncate":
        text = json.dumps(data, indent=1)
        cut = 1 + draw_index(len(text) - 2)  # always before the final brace
        return text[:cut].encode(), "line"
    if kind == "bad_encoding":
        d = _copy(data)
        d[next(k for k in d if isinstance(d[k], str) and k != "schema" and k != "format")] = "caf\u00e9 \u00b0C"
        return json.dumps(d, ensure_ascii=False).encode("latin-1"), "UTF-8"
    if kind == "unknown_key":
        d = _copy(data)
        parent = _get(d, path[:-1])
        parent[key + "x"] = 1.0  # a misspelt key next to a real one
        return json.dumps(d, indent=1).encode(), key + "x"
    raise ValueError(kind)


def names_culprit(message: str, file_name: str, what: str) -> bool:
    return file_name in message and what in message


def line_of(message: str) -> int | None:
    m = re.search(r"line (\d+)", message)
    return int(m.group(1)) if m else None
