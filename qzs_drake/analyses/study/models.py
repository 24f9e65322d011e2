"""The models a study can run, by parameter-file schema (a registry), and the output groups
each offers.

A model kind is registered with its schema, a parser from the parameter file's JSON to the
parameter object (the project's own loaders, so every design is re-checked exactly as a
file would be) and its output groups.  ``register_model_kind`` adds another (e.g. a
calibrated model's schema).
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from typing import Callable

from qzs_drake.errors import InputError
from qzs_drake.params.loading import resolve_parameter_file, shipped_parameter_sets


@dataclass(frozen=True)
class OutputGroup:
    """One group of outputs.  ``parse(obj, where, path) -> options`` (JSON-able, part of a
    design's hash); ``columns(options) -> [name]``; ``evaluate(params, options) -> {name: value}``
    (values: float, int, bool, str or None for "not defined")."""

    name: str
    parse: Callable
    columns: Callable
    evaluate: Callable
    description: str = ""


@dataclass(frozen=True)
class ModelKind:
    schema: str
    name: str
    parse: Callable  # (data: dict, where: str) -> parameters
    groups: dict = field(default_factory=dict)  # name -> OutputGroup
    text_keys: tuple = ("description", "citations", "derivation", "notes", "name")


MODEL_KINDS: dict[str, ModelKind] = {}
CALIBRATED_SCHEMA = "qzs-calibrated-model/1"


def register_model_kind(kind: ModelKind) -> None:
    MODEL_KINDS[kind.schema] = kind


def model_kind(schema: str) -> ModelKind:
    _load_builtin()
    if schema not in MODEL_KINDS:
        raise InputError(f"model schema {schema!r} has no study support; known: {sorted(MODEL_KINDS)}")
    return MODEL_KINDS[schema]


def _parse_disk_stack(data: dict, where: str):
    """Through ``load_disk_stack_parameters`` itself (it reads files), so a design is checked
    exactly as a parameter file; the temporary file's name is replaced by ``where``."""
    from qzs_drake.params.disk_stack_params import load_disk_stack_parameters

    fd, tmp = tempfile.mkstemp(suffix=".json", prefix="qzs_study_")
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(data, fh)
        try:
            return load_disk_stack_parameters(tmp)
        except InputError as exc:
            raise type(exc)(str(exc).replace(tmp, where)) from None
    finally:
        os.unlink(tmp)


def _parse_quarter_car(data: dict, where: str):
    from qzs_drake.params.quarter_car_params import parse_quarter_car

    return parse_quarter_car(data, where, where)


_BUILTIN_DONE = False


def _load_builtin():
    global _BUILTIN_DONE
    if _BUILTIN_DONE:
        return
    _BUILTIN_DONE = True
    from qzs_drake.analyses.study import outputs_disk_stack, outputs_quarter_car

    register_model_kind(ModelKind("qzs-disk-stack/1", "disk stack", _parse_disk_stack, outputs_disk_stack.GROUPS))
    # A calibration's OUT_DIR/model.json: load_disk_stack_parameters reads it (dropping what a
    # disk-stack rig cannot represent, with a warning), so it is a disk stack here too.
    register_model_kind(ModelKind(CALIBRATED_SCHEMA, "disk stack (calibrated model.json)", _parse_disk_stack,
                                  outputs_disk_stack.GROUPS, text_keys=ModelKind.text_keys + ("calibration",)))
    register_model_kind(ModelKind("qzs-quarter-car/1", "quarter car", _parse_quarter_car, outputs_quarter_car.GROUPS))


def resolve_model(name_or_path: str, base_dir) -> tuple:
    """(path, data, schema) of a shipped parameter set's name or a file (relative to ``base_dir``)."""
    from qzs_drake.params.loading import read_json

    _load_builtin()
    for schema in MODEL_KINDS:
        if name_or_path in shipped_parameter_sets(schema):
            path = resolve_parameter_file(name_or_path, schema)
            return path, read_json(path), schema
    candidates = [os.path.join(base_dir, name_or_path), name_or_path] if base_dir else [name_or_path]
    for c in candidates:
        if os.path.isfile(c):
            data = read_json(c)
            return c, data, data.get("schema")
    shipped = sorted(n for s in MODEL_KINDS for n in shipped_parameter_sets(s))
    raise InputError(f"model {name_or_path!r}: neither a shipped parameter set ({shipped}) nor a file "
                     f"(looked in {candidates})")
