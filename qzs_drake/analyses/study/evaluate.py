"""One design, evaluated: the same function in every execution mode (serial, process pool,
Dask).  It never raises: a design the parameter parser refuses is ``invalid``, one whose
computation fails is ``failed``; both carry the error, and the study goes on.

Output groups run in order; ``groups_computed`` lists those that finished, so the outputs
of a design whose later group failed are still usable (``results.valid_rows``).

A task is plain data (JSON-able): the design's model document (its model file's JSON with the
design's values set, top-level text left out), its schema, and the output groups' options; its
``key`` is the SHA-256 of exactly that (without the model's name) plus ``CACHE_VERSION``, so
the cache is keyed by everything that defines the design: the document and its schema are the
design's RigModel (``models.read_design``, the format's own reader, parses it in the worker).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
import traceback
from dataclasses import dataclass

from qzs_drake.analyses.study.models import read_design, without_text
from qzs_drake.analyses.study.outputs import output_group
from qzs_drake.errors import InputError
from qzs_drake.physics.disk_stack import NoEquilibriumError

CACHE_VERSION = "qzs-study-result/3"
STATUSES = ("ok", "invalid", "failed")


@dataclass(frozen=True)
class DesignTask:
    index: int
    key: str
    schema: str
    where: str  # names the design in error messages
    parameters: dict  # the model file's JSON with the design's values (top-level text left out)
    outputs: dict  # group -> options

    def as_dict(self):
        return dict(self.__dict__)


def design_key(schema: str, document: dict, outputs: dict) -> str:
    """SHA-256 (hex) of the inputs that decide a design's result: the model document with its
    schema (``models.without_text``: all but the top-level text) and the output options."""
    blob = json.dumps({"version": CACHE_VERSION, "schema": schema, "model": without_text(document),
                       "outputs": outputs}, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(blob.encode()).hexdigest()


def _clean(value, name):
    """JSON-safe output value; a non-finite float is an error (nothing escapes as NaN)."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, int):
        return int(value)
    v = float(value)
    if not math.isfinite(v):
        raise FloatingPointError(f"output {name} is {v!r}")
    return v


def evaluate_design(task) -> dict:
    """Evaluate ``task`` (a DesignTask or its dict); returns the result record (JSON-able)."""
    t = task if isinstance(task, DesignTask) else DesignTask(**task)
    t0, c0 = time.perf_counter(), time.process_time()
    record = {"index": t.index, "key": t.key, "status": "ok", "error": None, "outputs": {}, "groups_computed": []}
    try:
        model = read_design(t.parameters, t.schema, t.where)
    except (InputError, NoEquilibriumError) as exc:  # the format's reader refuses the design
        record.update(status="invalid", error=f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # noqa: BLE001 - a reader that fails otherwise fails one design
        record.update(status="failed", error=f"model: {type(exc).__name__}: {exc}")
    else:
        group = None
        try:
            for group, options in t.outputs.items():
                values = output_group(group).evaluate(model, options)
                record["outputs"].update({f"{group}.{name}": _clean(v, f"{group}.{name}")
                                          for name, v in values.items()})
                record["groups_computed"].append(group)
        except Exception as exc:  # noqa: BLE001 - a failed design is recorded, not fatal
            tb = traceback.extract_tb(exc.__traceback__)
            at = f" (at {tb[-1].filename.rsplit('/', 1)[-1]}:{tb[-1].lineno})" if tb else ""
            record.update(status="failed", error=f"{group}: {type(exc).__name__}: {exc}{at}")
    record["time_s"] = time.perf_counter() - t0
    record["cpu_s"] = time.process_time() - c0  # this process's CPU time: the work, whatever the machine's load
    return record


def evaluate_batch(batch: dict) -> list:
    """Several designs in one task (``{"index", "key", "tasks": [task, ...]}``): for cheap
    designs on a cluster, where each task's scheduling overhead (about 1 ms with Dask) would
    otherwise be a large share of the work.  Returns their records, in order."""
    return [evaluate_design(t) for t in batch["tasks"]]
