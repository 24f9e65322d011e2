"""Design variables as paths into a model file's JSON document.

A path is keys and list indices: ``mass_kg``, ``stack.springs[1].cone_height_mm``,
``suspension.oblique_stiffness_n_per_mm`` (seed 001's K_h), and in a ``qzs-model/1`` document
``bodies[0].mass_kg``, ``elements[0].springs[1].cone_height_mm``.  ``[name=stack]`` picks the
object of a list whose ``"name"`` is ``stack`` (exactly one must be), so a path into a
``qzs-model/1`` document can name the element or body instead of counting:
``elements[name=stack].springs[1].cone_height_mm``, ``bodies[name=frame].mass_kg`` (names of
letters, digits, ``_`` and ``-``; the concrete path keeps the name).  ``[*]`` stands for every
element of a list (``expand`` lists the concrete paths).  Two derived keys exist:

* ``<list>.count`` (e.g. ``stack.springs.count``): the number of elements; setting it
  repeats the last element or drops from the end (a stack of 1, 2, 3 ... equal disks);
* ``free_height_mm`` of a disk (an object with ``thickness_mm`` and ``cone_height_mm``):
  l0 = h0 + t, DIN EN 16983's toleranced height; setting it sets
  ``cone_height_mm = free_height_mm - thickness_mm`` with the thickness of the same design.

``apply_values`` applies counts first, then plain keys, then free heights, so the order of
the variables in a study file does not matter.  The parameter parser re-checks the result.
"""

from __future__ import annotations

import copy
import re
from dataclasses import dataclass

from qzs_drake.errors import InputError

_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+|\*)\]|\[name=([A-Za-z0-9_-]+)\]")
COUNT_KEY = "count"
FREE_HEIGHT_KEY = "free_height_mm"
NAME_KEY = "name"


@dataclass(frozen=True)
class Named:
    """The token ``[name=<name>]``: the object of a list whose ``"name"`` is ``name``."""

    name: str

    def __str__(self):
        return f"[{NAME_KEY}={self.name}]"


def parse_path(path: str) -> list:
    """``"a.b[2].c"`` -> ``["a", "b", 2, "c"]``; ``[*]`` -> ``"*"``; ``[name=x]`` -> ``Named("x")``.
    InputError if malformed."""
    if not isinstance(path, str) or not path:
        raise InputError(f"a design variable's path must be a non-empty string, got {path!r}")
    tokens, pos = [], 0
    while pos < len(path):
        if tokens and path[pos] == ".":
            pos += 1
        m = _TOKEN.match(path, pos) if pos < len(path) else None
        if not m or (m.group(1) and tokens and path[pos - 1] not in ".") or (not m.group(1) and not tokens):
            raise InputError(f"path {path!r}: cannot read it at character {pos + 1} "
                             "(write keys, [index] and [name=...], e.g. stack.springs[1].cone_height_mm or "
                             "elements[name=stack].springs[1].cone_height_mm)")
        if m.group(1):
            tokens.append(m.group(1))
        elif m.group(3):
            tokens.append(Named(m.group(3)))
        else:
            tokens.append("*" if m.group(2) == "*" else int(m.group(2)))
        pos = m.end()
    return tokens


def _is_key(t) -> bool:
    return isinstance(t, str) and t != "*"


def format_path(tokens) -> str:
    out = ""
    for t in tokens:
        if _is_key(t):
            out += ("." if out else "") + t
        else:
            out += f"[{t}]" if not isinstance(t, Named) else str(t)
    return out


def expand(path: str, data: dict) -> list[str]:
    """The concrete paths that ``path`` names in ``data`` (``[*]`` expanded); each must exist."""
    tokens = parse_path(path)
    out = []

    def walk(node, i, done):
        if i == len(tokens):
            out.append(format_path(done))
            return
        t = tokens[i]
        if t == "*":
            if not isinstance(node, list) or not node:
                raise InputError(f"path {path!r}: {format_path(done) or 'the top level'} is not a non-empty list")
            for k in range(len(node)):
                walk(node[k], i + 1, done + [k])
            return
        if i == len(tokens) - 1 and _is_key(t):
            if t == COUNT_KEY and isinstance(node, list):
                out.append(format_path(done + [t]))
                return
            if t == FREE_HEIGHT_KEY and isinstance(node, dict) and {"thickness_mm", "cone_height_mm"} <= set(node):
                out.append(format_path(done + [t]))
                return
        walk(_child(node, t, path, done), i + 1, done + [t])

    walk(data, 0, [])
    return out


def _child(node, t, path, done):
    here = format_path(done) or "the top level"
    if isinstance(t, Named):
        if not isinstance(node, list):
            raise InputError(f"path {path!r}: {here} is not a list")
        found = [x for x in node if isinstance(x, dict) and x.get(NAME_KEY) == t.name]
        if len(found) != 1:
            names = [x.get(NAME_KEY) for x in node if isinstance(x, dict) and NAME_KEY in x]
            raise InputError(f"path {path!r}: {here} has {len(found) or 'no'} "
                             f"object{'s' if len(found) > 1 else ''} named {t.name!r} (names: {names})")
        return found[0]
    if isinstance(t, int):
        if not isinstance(node, list):
            raise InputError(f"path {path!r}: {here} is not a list")
        if not 0 <= t < len(node):
            raise InputError(f"path {path!r}: index [{t}] is out of range ({here} has {len(node)} elements)")
        return node[t]
    if not isinstance(node, dict) or t not in node:
        keys = sorted(node) if isinstance(node, dict) else []
        raise InputError(f"path {path!r}: no key {t!r} in {here}" + (f" (keys: {keys})" if keys else ""))
    return node[t]


def get_value(data: dict, path: str):
    """The value at a concrete ``path`` (derived keys included)."""
    tokens = parse_path(path)
    node = data
    for i, t in enumerate(tokens):
        last = i == len(tokens) - 1
        if last and t == COUNT_KEY and isinstance(node, list):
            return len(node)
        if last and t == FREE_HEIGHT_KEY and isinstance(node, dict) and "cone_height_mm" in node:
            return node["cone_height_mm"] + node["thickness_mm"]
        node = _child(node, t, path, tokens[:i])
    return node


def _kind(path: str) -> int:
    last = parse_path(path)[-1]
    return 0 if last == COUNT_KEY else (2 if last == FREE_HEIGHT_KEY else 1)


def apply_values(data: dict, values: dict) -> dict:
    """A deep copy of ``data`` with ``{path: value}`` set: counts first, then plain keys, then
    free heights.  A path with ``[*]`` is expanded after the counts are applied, so a tied
    value reaches every element of a list whose length is itself a design variable."""
    out = copy.deepcopy(data)
    for pattern in sorted(values, key=_kind):
        value = values[pattern]
        for path in (expand(pattern, out) if "[*]" in pattern else [pattern]):
            _set_one(out, path, value)
    return out


def _set_one(out, path, value):
    tokens = parse_path(path)
    parent = out
    for i, t in enumerate(tokens[:-1]):
        parent = _child(parent, t, path, tokens[:i])
    last = tokens[-1]
    if last == COUNT_KEY and isinstance(parent, list):
        n = int(value)
        if n != value or n < 1:
            raise InputError(f"{path}: a count must be a whole number >= 1, got {value!r}")
        parent[:] = (parent + [copy.deepcopy(parent[-1]) for _ in range(max(0, n - len(parent)))])[:n]
    elif last == FREE_HEIGHT_KEY and isinstance(parent, dict) and "thickness_mm" in parent:
        parent["cone_height_mm"] = float(value) - float(parent["thickness_mm"])
    else:
        _child(parent, last, path, tokens[:-1])  # must exist: a design sets values, it adds no keys
        parent[last] = value


def list_prefix(path: str):
    """The list a ``.count`` path counts (``"stack.springs"``), else None."""
    tokens = parse_path(path)
    return format_path(tokens[:-1]) if tokens[-1] == COUNT_KEY else None
