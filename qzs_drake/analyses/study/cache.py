"""Per-design result cache: one JSON file per design, named by the hash of its inputs.

``<out>/cache/<key[:2]>/<key>.json``, written by the process that runs the study (never by
a remote worker) as each result arrives, atomically (a temporary file, then
``os.replace``; the temporary is removed if that is interrupted), so a study killed at any
moment leaves only whole entries and a rerun recomputes nothing that it had.

An entry is trusted only when it verifies: a JSON object with the design's key, a known
status, outputs that are plain finite values, and the SHA-256 of its own content
(``sha256``), so a truncated, empty, edited or hand-made entry is never taken for a result.
:meth:`ResultCache.lookup` says what is wrong with one that does not (the runner recomputes
it and warns, counting them).  :meth:`ResultCache.check_writable` refuses, before anything
is computed, a cache that could not take the results (a folder that is a file or cannot be
written, an entry that is a folder), naming the path.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path

from qzs_drake.analyses.study.evaluate import STATUSES
from qzs_drake.errors import InputError
from qzs_drake.output_paths import check_writable

CHECKSUM = "sha256"


def record_checksum(record: dict) -> str:
    """SHA-256 (hex) of ``record`` without its checksum, as canonical JSON (sorted keys, no NaN)."""
    body = {k: v for k, v in record.items() if k != CHECKSUM}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
                          .encode()).hexdigest()


def record_problem(rec, key: str) -> str | None:
    """What makes ``rec`` (a parsed entry) not a verified result of design ``key``; None if it is one."""
    if not isinstance(rec, dict):
        return f"not a JSON object ({type(rec).__name__})"
    if rec.get("key") != key:
        return "written for another design" if "key" in rec else "no key"
    missing = [k for k in ("status", "outputs", CHECKSUM) if k not in rec]
    if missing:
        return f"no {', '.join(missing)}"
    if rec["status"] not in STATUSES:
        return f"status {rec['status']!r} is not one of {list(STATUSES)}"
    if not isinstance(rec["outputs"], dict):
        return "outputs is not an object"
    for name, v in rec["outputs"].items():
        if isinstance(v, float) and not math.isfinite(v):
            return f"output {name} is {v!r}"
        if not (v is None or isinstance(v, (bool, int, float, str))):
            return f"output {name} is not a number, text or null"
    try:
        ok = rec[CHECKSUM] == record_checksum(rec)
    except ValueError as exc:  # a NaN elsewhere in it
        return f"not plain JSON ({exc})"
    return None if ok else "its checksum does not match its content (edited or damaged)"


class ResultCache:
    def __init__(self, root):
        self.root = Path(root)

    def path(self, key: str) -> Path:
        """The entry of design ``key``."""
        return self.root / key[:2] / f"{key}.json"

    _path = path

    def lookup(self, key: str) -> tuple:
        """(record, None) for a verified entry (the record as it was put, without its checksum);
        (None, None) if there is none; (None, what is wrong) for an entry that does not verify
        (:func:`record_problem`) or cannot be read."""
        path = self.path(key)
        try:
            text = path.read_text()
        except (FileNotFoundError, NotADirectoryError):  # no entry (a subfolder that is a file: check_writable)
            return None, None
        except IsADirectoryError:
            return None, "a folder, not a cache entry"
        except (OSError, UnicodeDecodeError) as exc:
            return None, f"unreadable ({getattr(exc, 'strerror', None) or exc})"
        if not text.strip():
            return None, "empty"
        try:
            rec = json.loads(text)
        except ValueError:
            return None, "not valid JSON (truncated?)"
        problem = record_problem(rec, key)
        if problem is not None:
            return None, problem
        del rec[CHECKSUM]
        return rec, None

    def get(self, key: str):
        """The verified record of design ``key``, or None."""
        return self.lookup(key)[0]

    def put(self, record: dict) -> None:
        """Write ``record`` (with its checksum) whole, or not at all."""
        path = self.path(record["key"])
        path.parent.mkdir(parents=True, exist_ok=True)
        text = json.dumps(dict(record, **{CHECKSUM: record_checksum(record)}), allow_nan=False)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        try:
            tmp.write_text(text)
            os.replace(tmp, path)
        except BaseException:  # an error, an interrupt or SIGTERM: no temporary left behind
            try:
                tmp.unlink()
            except OSError:
                pass
            raise

    def check_writable(self, keys) -> None:
        """Refuse (InputError naming the path), before anything is computed, a cache that could
        not take the entries of ``keys``: the cache folder or one of its subfolders a file, an
        entry a folder, a folder that cannot be written.  No keys: nothing to write, nothing
        checked (a read-only cache of a finished study is read)."""
        keys = list(keys)
        if not keys:
            return
        fix = "(nothing was computed or changed)"
        if self.root.exists() and not self.root.is_dir():
            raise InputError(f"study cache {self.root}: is a file, not a folder; move it away {fix}")
        folders = {self.root}
        for key in keys:
            sub, entry = self.root / key[:2], self.path(key)
            if sub.exists() and not sub.is_dir():
                raise InputError(f"study cache {sub}: is a file, not a folder; move it away {fix}")
            if entry.is_dir():
                raise InputError(f"study cache entry {entry}: is a folder, not a cache entry; move it away {fix}")
            if sub.is_dir():
                folders.add(sub)
        try:
            self.root.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"study cache {self.root}: cannot create it ({exc.strerror or exc}) {fix}") from None
        for folder in sorted(folders):
            check_writable(folder, f"study cache {folder}: cannot write there", fix)

    def __len__(self):
        return sum(1 for _ in self.root.glob("*/*.json")) if self.root.exists() else 0
