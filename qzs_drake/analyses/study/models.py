"""A study's model: a model file of any format, and each design read from it as a RigModel.

The study names a shipped model (``seed-000``, ``dmax``, ``two-mass-isolator``, ...) or a model
file of any schema :data:`qzs_drake.params.model_file.READERS` reads (``qzs-model/1``, including
a calibration's ``model.json`` with its ``provenance``; ``qzs-disk-stack/1``;
``qzs-quarter-car/1``; ``qzs-calibrated-model/1``).  Design variables are paths into that
file's document (``paths.py``); a design is the document with its values set, read by the
file's own reader (:func:`read_design`), so every design is re-checked exactly as a file would
be, and is a :class:`~qzs_drake.params.model.RigModel` whatever the format.  What the study
computes for it depends on what that model has (``outputs.py``), not on the format.

The design's document, with its schema, defines the design: the reader turns it into the
RigModel and nothing else goes in.  Only its top-level text (:data:`TEXT_KEYS`: name,
description, citations, notes, derivation) is left out of a design's hash (``evaluate.py``);
everything below the top level -- element names, their nodes, a quarter car's recorded motion
ratio in ``provenance`` -- is in it.
"""

from __future__ import annotations

import os

from qzs_drake.errors import InputError
from qzs_drake.params.loading import read_json
from qzs_drake.params.model_file import READERS, shipped_models

#: top-level keys of a model document that change no number (left out of a design's hash)
TEXT_KEYS = ("name", "description", "citations", "notes", "derivation")


def model_formats() -> list:
    """The schemas a study's model file may have."""
    return sorted(READERS)


def resolve_model(name_or_path: str, base_dir) -> tuple:
    """(path, document, schema) of a shipped model's name or a model file (relative to ``base_dir``
    first, then to the current folder)."""
    shipped = shipped_models()
    if name_or_path in shipped:
        path = shipped[name_or_path]
        data = read_json(path)
        return path, data, data.get("schema")
    candidates = [os.path.join(base_dir, name_or_path), name_or_path] if base_dir else [name_or_path]
    for c in candidates:
        if os.path.isfile(c):
            data = read_json(c)
            if not isinstance(data, dict):
                raise InputError(f"{c}: a model file holds a JSON object, got {type(data).__name__}")
            return c, data, data.get("schema")
    raise InputError(f"model {name_or_path!r}: neither a shipped model ({sorted(shipped)}) nor a file "
                     f"(looked in {candidates})")


def read_design(data: dict, schema: str, where: str, path: str = ""):
    """The RigModel of a model document of ``schema`` (the format's own reader); ``where`` starts
    every message, ``path`` is the file to find a line in (none for a design)."""
    reader = READERS.get(schema)
    if reader is None:
        raise InputError(f"{where}: schema {schema!r} is not a model format; a study reads {model_formats()}")
    return reader(data, where, path)


def without_text(data: dict, keep=()) -> dict:
    """``data`` without its top-level :data:`TEXT_KEYS` (but ``keep``)."""
    return {k: v for k, v in data.items() if k not in TEXT_KEYS or k in keep}
