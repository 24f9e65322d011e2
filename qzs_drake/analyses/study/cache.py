"""Per-design result cache: one JSON file per design, named by the hash of its inputs.

``<out>/cache/<key[:2]>/<key>.json``, written by the process that runs the study (never by
a remote worker) as each result arrives, atomically (a temporary file, then
``os.replace``), so a study killed at any moment leaves only whole entries and a rerun
recomputes nothing that it had.  An unreadable entry is treated as missing.
"""

from __future__ import annotations

import json
import os
from pathlib import Path


class ResultCache:
    def __init__(self, root):
        self.root = Path(root)

    def _path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.json"

    def get(self, key: str):
        try:
            rec = json.loads(self._path(key).read_text())
        except (OSError, ValueError):
            return None
        return rec if isinstance(rec, dict) and rec.get("key") == key else None

    def put(self, record: dict) -> None:
        path = self._path(record["key"])
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(json.dumps(record, allow_nan=False))
        os.replace(tmp, path)

    def __len__(self):
        return sum(1 for _ in self.root.glob("*/*.json")) if self.root.exists() else 0
