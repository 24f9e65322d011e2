"""JSON Schemas (Draft 2020-12) of the project's file formats, shipped with the package.

==============================  ===================================  =================================
format (``schema``/``format``)  file                                 what
==============================  ===================================  =================================
``qzs-disk-stack/1``            ``disk-stack.schema.json``           disk-stack parameter files
``qzs-quarter-car/1``           ``quarter-car.schema.json``          quarter-car parameter files
``qzs-wishbone/1``              ``wishbone.schema.json``             double-wishbone hardpoint files
``qzs-measurement/1``           ``measurement.schema.json``          a measurement's ``meta.json``
``qzs-study/1``                 ``study.schema.json``                study files
``qzs-calibration-report/1``    ``calibration-report.schema.json``   a calibration's ``report.json``
``qzs-calibrated-model/1``      ``calibrated-model.schema.json``     an older calibration's ``model.json``
``qzs-model/1``                 ``model.schema.json``                one model of a rig (every model file)
``qzs-sweep/2``                 ``sweep-result.schema.json``         ``sweep --json`` (and the blocks
                                                                     every command's document shares)
``qzs-frf/2``                   ``frf-result.schema.json``           ``frf --json``
``qzs-linearize/1``             ``linearize-result.schema.json``     ``linearize --json``
``qzs-kinematics/1``            ``kinematics-result.schema.json``    ``linearize LINKAGE --json``
``qzs-compare/1``               ``compare-result.schema.json``       ``compare --json``
``qzs-synthesize/1``            ``synthesize-result.schema.json``    ``synthesize --json``
``qzs-study-summary/1``         ``study-summary.schema.json``        a study's ``summary.json``
==============================  ===================================  =================================

The command documents (``*-result``) share one shape: ``format``, the ``model`` block (name,
source, schema, the elements as ``qzs-model/1`` objects: ``qzs-sweep/2``'s
``#/$defs/model_block``), ``excitation``, ``signals``, rows with ``frequency_hz`` and
``amplitude_mm`` / ``amplitude_mm_pk_pk``, ``unanswered``; the results' ``to_dataframe()`` use
the same names.  Schemas refer to each other by ``$id`` (every schema here is registered).

``common.schema.json`` holds the definitions they share (a coned disk, damping, a linear
spring, error summaries).  Each schema's ``$id`` is ``urn:qzs-drake:schema:<format>``.

The parsers (``qzs_drake.params``, ``analyses.calibration.measurement``,
``analyses.study.spec``) run their own checks first, whose messages name the file, the line
and the key, then :func:`first_problem` against the schema, whose result they turn into an
error of the same form.  A schema cannot say everything a parser checks (an outer diameter
above the inner one, a frequency below Nyquist, a run file that exists); what it says, the
parser enforces.  Other tools can validate the files with these schemas directly:

>>> from qzs_drake.schemas import FORMATS, first_problem
>>> sorted(FORMATS)[:2]
['qzs-calibrated-model/1', 'qzs-calibration-report/1']
>>> first_problem({"schema": "qzs-disk-stack/1", "name": "x", "mass_kg": -1.0,
...                "stack": {"springs": []}}, "qzs-disk-stack/1")
Problem(keypath=('mass_kg',), message='must be > 0, got -1.0')
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

FORMATS = {
    "qzs-disk-stack/1": "disk-stack.schema.json",
    "qzs-quarter-car/1": "quarter-car.schema.json",
    "qzs-wishbone/1": "wishbone.schema.json",
    "qzs-measurement/1": "measurement.schema.json",
    "qzs-study/1": "study.schema.json",
    "qzs-calibration-report/1": "calibration-report.schema.json",
    "qzs-calibrated-model/1": "calibrated-model.schema.json",
    "qzs-model/1": "model.schema.json",
    "qzs-sweep/2": "sweep-result.schema.json",
    "qzs-frf/2": "frf-result.schema.json",
    "qzs-linearize/1": "linearize-result.schema.json",
    "qzs-kinematics/1": "kinematics-result.schema.json",
    "qzs-compare/1": "compare-result.schema.json",
    "qzs-synthesize/1": "synthesize-result.schema.json",
    "qzs-study-summary/1": "study-summary.schema.json",
}
COMMON = "common.schema.json"


@dataclass(frozen=True)
class Problem:
    """Where a document departs from its schema: ``keypath`` (keys and list indices, as in
    ``('stack', 'springs', 0, 'thickness_mm')``) and a ``message`` that names the key."""

    keypath: tuple
    message: str


def _read(file_name: str) -> dict:
    return json.loads(resources.files(__name__).joinpath(file_name).read_text(encoding="utf-8"))


def schema(format_name: str) -> dict:
    """The JSON Schema of a format, as a dict.

    Parameters
    ----------
    format_name : str
        A key of :data:`FORMATS`, e.g. ``"qzs-measurement/1"``.

    Returns
    -------
    dict
        The schema document (Draft 2020-12).

    Raises
    ------
    KeyError
        For a format that has no schema here.

    Examples
    --------
    >>> schema("qzs-quarter-car/1")["$id"]
    'urn:qzs-drake:schema:qzs-quarter-car/1'
    """
    if format_name not in FORMATS:
        raise KeyError(f"no schema for {format_name!r}; known: {sorted(FORMATS)}")
    return _read(FORMATS[format_name])


@lru_cache(maxsize=None)
def validator(format_name: str):
    """A ``jsonschema.Draft202012Validator`` of the format, with the shared definitions
    (``common.schema.json``) and every other format's schema registered, so that one may refer to
    another by ``$id`` (cached per format)."""
    import jsonschema
    from referencing import Registry, Resource

    common = _read(COMMON)
    registry = Registry().with_resource(common["$id"], Resource.from_contents(common))
    for other in FORMATS:
        if other != format_name:
            doc = schema(other)
            registry = registry.with_resource(doc["$id"], Resource.from_contents(doc))
    doc = schema(format_name)
    jsonschema.Draft202012Validator.check_schema(doc)
    return jsonschema.Draft202012Validator(doc, registry=registry)


def problems(data, format_name: str) -> list[Problem]:
    """Every departure of ``data`` from the format's schema, most relevant first.

    Parameters
    ----------
    data : object
        A parsed JSON document.
    format_name : str
        A key of :data:`FORMATS`.

    Returns
    -------
    list of Problem
        Empty when ``data`` is valid.

    Examples
    --------
    >>> problems({"schema": "qzs-quarter-car/1"}, "qzs-quarter-car/1")[0].message
    "missing required key 'name'"
    """
    from jsonschema.exceptions import relevance

    errors = sorted(validator(format_name).iter_errors(data), key=relevance, reverse=True)
    return [_problem(_leaf(e)) for e in errors]


def first_problem(data, format_name: str) -> Problem | None:
    """The most relevant departure of ``data`` from the format's schema, or None if valid."""
    from jsonschema.exceptions import best_match

    error = best_match(validator(format_name).iter_errors(data))
    return None if error is None else _problem(_leaf(error))


def _leaf(error):
    """Descend into a composite failure (anyOf / oneOf / allOf) to its deepest error, unless
    the schema gives its own message for it (``errorMessage``)."""
    while error.context and error.validator in ("allOf",):
        error = max(error.context, key=lambda e: len(e.absolute_path))
    return error


def _describe_value(value) -> str:
    return repr(value) if isinstance(value, (int, float, bool, type(None))) else json.dumps(value)[:80]


_TYPES = {"number": "a number", "integer": "an integer", "string": "text", "object": "a JSON object",
          "array": "a list", "boolean": "true or false", "null": "null"}


def _problem(error) -> Problem:
    path = tuple(error.absolute_path)
    v, arg, inst = error.validator, error.validator_value, error.instance
    custom = error.schema.get("errorMessage") if isinstance(error.schema, dict) else None
    if isinstance(custom, dict) and v in custom:
        return Problem(path, custom[v])
    if v == "required":
        missing = [k for k in arg if isinstance(inst, dict) and k not in inst]
        key = missing[0] if missing else arg[0]
        return Problem(path, f"missing required key {key!r}")
    if v == "additionalProperties" and isinstance(inst, dict):
        known = set(error.schema.get("properties", {}))
        extra = sorted(k for k in inst if k not in known)
        if extra:
            return Problem(path + (extra[0],), f"unknown key {extra[0]!r}; allowed keys are {sorted(known)}")
    if v == "type":
        kinds = [arg] if isinstance(arg, str) else list(arg)
        want = " or ".join(_TYPES.get(k, k) for k in kinds)
        return Problem(path, f"expected {want}, got {_describe_value(inst)}")
    if v == "const":
        return Problem(path, f"must be {arg!r}, got {_describe_value(inst)}")
    if v == "enum":
        return Problem(path, f"must be one of {list(arg)}, got {_describe_value(inst)}")
    bounds = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=", "exclusiveMaximum": "<"}
    if v in bounds:
        return Problem(path, f"must be {bounds[v]} {arg:g}, got {inst!r}")
    if v in ("minItems", "maxItems"):
        return Problem(path, f"expected a list of {'at least' if v == 'minItems' else 'at most'} {arg} item(s), "
                             f"got {len(inst)}")
    if v == "minProperties":
        return Problem(path, f"expected at least {arg} key(s)")
    if v in ("minLength", "pattern"):
        return Problem(path, f"expected a non-empty text, got {_describe_value(inst)}")
    return Problem(path, error.message)


__all__ = ["FORMATS", "Problem", "schema", "validator", "problems", "first_problem"]
