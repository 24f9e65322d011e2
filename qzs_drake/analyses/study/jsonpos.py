"""Strict JSON that remembers where each value is: ``loads_with_lines(text)`` returns the
parsed object and ``{key_path: line}``, so an error can name the file, the line and the key.

Strict: RFC 8259 only (no NaN or Infinity, no trailing commas, no comments) and no key
twice in one object.  Key paths read ``outputs.statics.threshold_n_per_mm`` and
``variables[2].path``.
"""

from __future__ import annotations

import bisect
import json
import re
from json.decoder import scanstring

_NUMBER = re.compile(r"-?(?:0|[1-9]\d*)(?:\.\d+)?(?:[eE][-+]?\d+)?")
_WS = re.compile(r"[ \t\n\r]*")


class JsonSyntaxError(ValueError):
    """Bad JSON; ``line`` and ``column`` (1-based) say where."""

    def __init__(self, msg, line, column):
        super().__init__(f"line {line}, column {column}: {msg}")
        self.msg, self.line, self.column = msg, line, column


def join_path(base: str, key) -> str:
    """``join_path("a", "b") == "a.b"``, ``join_path("a", 2) == "a[2]"``, ``join_path("", "b") == "b"``."""
    if isinstance(key, int):
        return f"{base}[{key}]"
    return f"{base}.{key}" if base else str(key)


class _Parser:
    def __init__(self, text: str):
        self.s = text
        self.lines: dict[str, int] = {}
        self._line_starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def where(self, pos):
        i = bisect.bisect_right(self._line_starts, pos) - 1
        return i + 1, pos - self._line_starts[i] + 1

    def fail(self, msg, pos):
        raise JsonSyntaxError(msg, *self.where(pos))

    def ws(self, pos):
        return _WS.match(self.s, pos).end()

    def value(self, pos, path):
        pos = self.ws(pos)
        self.lines[path] = self.where(pos)[0]
        if pos >= len(self.s):
            self.fail("unexpected end of file", pos)
        c = self.s[pos]
        if c == "{":
            return self.obj(pos + 1, path)
        if c == "[":
            return self.arr(pos + 1, path)
        if c == '"':
            try:
                return scanstring(self.s, pos + 1, True)
            except json.JSONDecodeError as exc:
                self.fail(exc.msg, exc.pos)
        for word, val in (("true", True), ("false", False), ("null", None)):
            if self.s.startswith(word, pos):
                return val, pos + len(word)
        m = _NUMBER.match(self.s, pos)
        if m and m.end() > pos:
            text = m.group(0)
            is_float = any(ch in text for ch in ".eE")
            return (float(text) if is_float else int(text)), m.end()
        self.fail(f"expected a value, got {self.s[pos:pos + 12]!r}", pos)

    def obj(self, pos, path):
        out = {}
        pos = self.ws(pos)
        if self.s.startswith("}", pos):
            return out, pos + 1
        while True:
            pos = self.ws(pos)
            if not self.s.startswith('"', pos):
                self.fail("expected a key in double quotes", pos)
            key_pos = pos
            try:
                key, pos = scanstring(self.s, pos + 1, True)
            except json.JSONDecodeError as exc:
                self.fail(exc.msg, exc.pos)
            if key in out:
                self.fail(f"key {join_path(path, key)!r} appears twice", key_pos)
            pos = self.ws(pos)
            if not self.s.startswith(":", pos):
                self.fail("expected ':' after a key", pos)
            child = join_path(path, key)
            out[key], pos = self.value(pos + 1, child)
            self.lines[child] = self.where(key_pos)[0]
            pos = self.ws(pos)
            if self.s.startswith(",", pos):
                pos += 1
                continue
            if self.s.startswith("}", pos):
                return out, pos + 1
            self.fail("expected ',' or '}'", pos)

    def arr(self, pos, path):
        out = []
        pos = self.ws(pos)
        if self.s.startswith("]", pos):
            return out, pos + 1
        while True:
            item, pos = self.value(pos, join_path(path, len(out)))
            out.append(item)
            pos = self.ws(pos)
            if self.s.startswith(",", pos):
                pos += 1
                continue
            if self.s.startswith("]", pos):
                return out, pos + 1
            self.fail("expected ',' or ']'", pos)


def loads_with_lines(text: str):
    """``(object, {key_path: line})``; raises :class:`JsonSyntaxError` with line and column."""
    p = _Parser(text)
    value, pos = p.value(0, "")
    pos = p.ws(pos)
    if pos != len(text):
        p.fail("extra data after the JSON value", pos)
    return value, p.lines
