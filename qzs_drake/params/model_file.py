"""The model document ``qzs-model/1``, written and read by one generic code, and the older formats.

A ``qzs-model/1`` document (JSON, strict; units in every key)::

    {"schema": "qzs-model/1", "name": "two-mass-isolator", "description": "...", "citations": [...],
     "gravity_m_s2": 9.81,
     "bodies": [{"name": "mass", "mass_kg": 10.7}, {"name": "frame", "mass_kg": 4.0}],
     "excitation": {"node": "base"},
     "elements": [{"type": "disk_stack", "name": "stack", "between": ["mass", "frame"],
                   "force_form": "seed", "springs": [{...meta.json's disk keys...}, ...]},
                  {"type": "viscous", "name": "damper", "between": ["mass", "frame"], "c_n_s_per_mm": 0.05},
                  {"type": "linear_spring", "name": "mount", "between": ["frame", "base"], "k_n_per_mm": 150}],
     "sensors": [{"name": "base_accelerometer", "node": "base", "quantity": "acceleration"},
                 {"name": "mass_accelerometer", "node": "mass", "quantity": "acceleration",
                  "terms": [{"type": "sensor_gain", "gain": 1.0}]}],
     "transmissibility": {"input": "base_accelerometer", "output": "mass_accelerometer"},
     "provenance": {...}}          # optional: where it comes from (a calibration's model.json)

Each element object is its class's own (``qzs_drake.elements``, found by ``type``): its
parameters in file units (``Parameter.file_key``).  The older formats still load, read into
the same description: ``qzs-disk-stack/1`` (``seed-000.json``), ``qzs-quarter-car/1``
(``dmax.json``) and a calibration's ``qzs-calibrated-model/1``; :data:`READERS` holds one
reader per schema.
"""

from __future__ import annotations

import json
from pathlib import Path

from qzs_drake.checks import ParameterError, check_bounds
from qzs_drake.elements.registry import element_from_document, make_element, sensor_term_from_document
from qzs_drake.params.calibrated_model import parse_calibrated_model
from qzs_drake.params.disk_stack_params import parse_disk_stack_document
from qzs_drake.params.loading import (check_keys, check_schema, number, read_json, resolve_named_file,
                                      shipped_parameter_sets, string)
from qzs_drake.params.model import QUANTITIES, Body, Excitation, RigModel, Sensor
from qzs_drake.params.quarter_car_params import parse_quarter_car, quarter_car_model
from qzs_drake.params.quarter_car_params import with_overrides as quarter_car_overrides

SCHEMA = "qzs-model/1"
TEXT_KEYS = ("description", "citations", "notes", "derivation")


# ------------------------------------------------------------------ qzs-model/1
def parse_model_document(data: dict, where: str, source_path: str = "") -> RigModel:
    """A parsed ``qzs-model/1`` document -> RigModel; every message starts with ``where``."""
    check_keys(data, where, required=("schema", "name", "bodies", "elements"),
               optional=TEXT_KEYS + ("gravity_m_s2", "excitation", "sensors", "transmissibility", "provenance"))
    if data["schema"] != SCHEMA:
        raise ParameterError(f"{where}: schema must be {SCHEMA!r}, got {data['schema']!r}")
    bodies = data["bodies"]
    if not isinstance(bodies, list) or not bodies:
        raise ParameterError(f"{where}.bodies: expected a non-empty list of bodies")
    parsed_bodies = []
    for i, b in enumerate(bodies):
        at = f"{where}.bodies[{i}]"
        check_keys(b, at, required=("name", "mass_kg"), optional=("notes",))
        parsed_bodies.append(Body(string(b, "name", at), number(b, "mass_kg", at, low=0.0, high=1e6)))
    elements = data["elements"]
    if not isinstance(elements, list) or not elements:
        raise ParameterError(f"{where}.elements: expected a non-empty list of elements")
    parsed_elements = [element_from_document(e, f"{where}.elements[{i}]") for i, e in enumerate(elements)]
    excitation = data.get("excitation", {"node": "base"})
    check_keys(excitation, f"{where}.excitation", required=("node",), optional=("description",))
    sensors = []
    sensor_list = data.get("sensors", [])
    if not isinstance(sensor_list, list):
        raise ParameterError(f"{where}.sensors: expected a list of sensors, got {sensor_list!r}")
    for i, s in enumerate(sensor_list):
        at = f"{where}.sensors[{i}]"
        check_keys(s, at, required=("name", "node"), optional=("quantity", "terms", "notes"))
        quantity = s.get("quantity", "acceleration")
        if not isinstance(quantity, str) or quantity not in QUANTITIES:
            raise ParameterError(f"{at}.quantity: must be one of {list(QUANTITIES)}, got {quantity!r}")
        terms = s.get("terms", [])
        if not isinstance(terms, list):
            raise ParameterError(f"{at}.terms: expected a list of sensor terms")
        sensors.append(Sensor(string(s, "name", at), string(s, "node", at), quantity,
                              tuple(sensor_term_from_document(t, f"{at}.terms[{j}]") for j, t in enumerate(terms))))
    trans = ()
    if "transmissibility" in data:
        t = data["transmissibility"]
        check_keys(t, f"{where}.transmissibility", required=("input", "output"))
        trans = (string(t, "input", f"{where}.transmissibility"), string(t, "output", f"{where}.transmissibility"))
    if "excitation" in data and "description" in excitation and not isinstance(excitation["description"], str):
        raise ParameterError(f"{where}.excitation.description: expected a text")
    description = data.get("description", "")
    citations = data.get("citations", [])
    if not isinstance(description, str) or not (isinstance(citations, list) and all(isinstance(c, str)
                                                                                    for c in citations)):
        raise ParameterError(f"{where}: description is a text and citations a list of texts")
    provenance = data.get("provenance", {})
    if not isinstance(provenance, dict):
        raise ParameterError(f"{where}.provenance: expected an object")
    try:
        model = RigModel(string(data, "name", where), tuple(parsed_bodies), tuple(parsed_elements),
                         Excitation(string(excitation, "node", f"{where}.excitation"), excitation.get("description", "")),
                         tuple(sensors), trans, number(data, "gravity_m_s2", where, low=0.0, low_inclusive=True,
                                                       high=100.0, default=9.81),
                         description, tuple(citations), dict(provenance), str(source_path), SCHEMA)
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None
    check_schema(data, SCHEMA, where, source_path or None)
    return model


def model_document(model: RigModel, provenance: dict | None = None) -> dict:
    """The ``qzs-model/1`` document of ``model`` (file units); ``provenance`` replaces the model's."""
    doc = {"schema": SCHEMA, "name": model.name}
    if model.description:
        doc["description"] = model.description
    if model.citations:
        doc["citations"] = list(model.citations)
    doc["gravity_m_s2"] = model.gravity_m_s2
    doc["bodies"] = [{"name": b.name, "mass_kg": b.mass_kg} for b in model.bodies]
    doc["excitation"] = {"node": model.excitation.node}
    if model.excitation.description:
        doc["excitation"]["description"] = model.excitation.description
    doc["elements"] = [e.to_document() for e in model.elements]
    doc["sensors"] = []
    for s in model.sensors:
        entry = {"name": s.name, "node": s.node, "quantity": s.quantity}
        if s.terms:
            entry["terms"] = [t.to_document() for t in s.terms]
        doc["sensors"].append(entry)
    if model.transmissibility:
        doc["transmissibility"] = {"input": model.transmissibility[0], "output": model.transmissibility[1]}
    prov = model.provenance if provenance is None else provenance
    if prov:
        doc["provenance"] = dict(prov)
    return doc


def dumps_document(doc: dict) -> str:
    """A model document as JSON text a person can read: a top-level key per line, one line per body,
    element, sensor (a disk stack's disks one per line)."""
    def inline(value):
        return json.dumps(value, allow_nan=False)

    lines = ["{"]
    items = list(doc.items())
    for k, (key, value) in enumerate(items):
        end = "," if k < len(items) - 1 else ""
        if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            rows = []
            for v in value:
                if isinstance(v.get("springs"), list):
                    head = {kk: vv for kk, vv in v.items() if kk != "springs"}
                    text = inline(head)[:-1] + ', "springs": [\n' + ",\n".join(
                        "      " + inline(s) for s in v["springs"]) + "]}"
                    rows.append("  " + text)
                else:
                    rows.append("  " + inline(v))
            lines.append(f"  {json.dumps(key)}: [\n" + ",\n".join("  " + r for r in rows) + f"]{end}")
        elif isinstance(value, list) and all(isinstance(v, str) for v in value) and value:
            lines.append(f"  {json.dumps(key)}: [\n" + ",\n".join("    " + inline(v) for v in value) + f"]{end}")
        else:
            lines.append(f"  {json.dumps(key)}: {inline(value)}{end}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_model(model: RigModel, path, provenance: dict | None = None) -> None:
    """Write ``model`` as a ``qzs-model/1`` file (:func:`dumps_document`)."""
    Path(path).write_text(dumps_document(model_document(model, provenance)))


# ------------------------------------------------------------------ every format
def _read_model_file(data, where, path, **overrides):
    return with_overrides(parse_model_document(data, where, path), **overrides)


def _read_disk_stack_file(data, where, path, **overrides):
    return with_overrides(parse_disk_stack_document(data, where, path), **overrides)


def _read_quarter_car_file(data, where, path, **overrides):
    keys = ("sprung_mass_kg", "unsprung_mass_kg", "tyre_stiffness_n_per_m", "tyre_damping_n_s_per_m",
            "motion_ratio", "damping_n_s_per_m", "name", "constant_motion_ratio")
    params = parse_quarter_car(data, where, path)
    car_changes = {k: v for k, v in overrides.items() if k in keys and v is not None}
    rest = {k: v for k, v in overrides.items() if k not in keys}
    if car_changes:
        params = quarter_car_overrides(params, **car_changes)
    return with_overrides(quarter_car_model(params), **rest)


def _read_calibrated_file(data, where, path, **overrides):
    return with_overrides(parse_calibrated_model(data, where, path), **overrides)


#: schema -> reader(data, where, path, **overrides) -> RigModel.
READERS = {SCHEMA: _read_model_file, "qzs-disk-stack/1": _read_disk_stack_file,
           "qzs-quarter-car/1": _read_quarter_car_file, "qzs-calibrated-model/1": _read_calibrated_file}


def shipped_models() -> dict:
    """{name: path} of every shipped model file (any schema of :data:`READERS`)."""
    out = {}
    for schema in READERS:
        out.update(shipped_parameter_sets(schema))
    return dict(sorted(out.items()))


def resolve_model_file(name_or_path) -> Path:
    """A shipped model's name or a path to a model file (any known schema)."""
    shipped = shipped_models()
    return resolve_named_file(name_or_path, shipped, "model file", f"unknown model {str(name_or_path)!r}; shipped "
                              f"models are {sorted(shipped)} (or give a path to a .json file)")


def load_model(name_or_path, **overrides) -> RigModel:
    """A shipped model by name (``"seed-000"``, ``"dmax"``, ``"two-mass-isolator"``, ...) or a model
    file of any known schema, as a :class:`~qzs_drake.params.model.RigModel`.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped name (:func:`shipped_models`) or a JSON file of schema ``qzs-model/1``,
        ``qzs-disk-stack/1``, ``qzs-quarter-car/1`` or ``qzs-calibrated-model/1``.
    **overrides
        ``mass_kg`` (the suspended mass, kg), ``c_n_s_per_m`` (the isolator's viscous damping,
        N s/m), ``mu`` (its Coulomb friction, force mu m g); for a quarter-car file also
        ``sprung_mass_kg``, ``damping_n_s_per_m``, ... (``quarter_car_params.with_overrides``).
        None values are ignored.

    Returns
    -------
    RigModel

    Raises
    ------
    ParameterError
        An unknown name, a file of no known schema, or any departure from its format: the
        message names the file, the line (where JSON gives it) and the key.

    Examples
    --------
    >>> m = load_model("seed-000", mass_kg=11.2)
    >>> m.mass_kg, m.element("damper").p["c_n_s_per_m"]
    (11.2, 50.0)
    """
    path = resolve_model_file(name_or_path)
    data = read_json(path)
    schema = data.get("schema")
    reader = READERS.get(schema) if isinstance(schema, str) else None
    if reader is None:
        raise ParameterError(f"{path}: schema {schema!r} is not a model format; known: {sorted(READERS)}")
    overrides = {k: v for k, v in overrides.items() if v is not None}
    return reader(data, str(path), str(path), **overrides)


# ------------------------------------------------------------------ overrides
def with_overrides(model: RigModel, mass_kg: float | None = None, c_n_s_per_m: float | None = None,
                   mu: float | None = None) -> RigModel:
    """A copy with the suspended mass and/or the isolator's damping replaced, each checked.

    ``mass_kg``: the mass of :attr:`RigModel.output_body`; ``c_n_s_per_m``: the viscous element
    beside that body's spring (between the body and the node its first spring stands on: the
    base of an isolator, the frame of a two-mass one; named ``damper``, added when absent);
    ``mu``: Coulomb friction of force mu m g there (``friction``; added when absent).

    Examples
    --------
    >>> m = with_overrides(load_model("seed-000"), mu=0.01)
    >>> round(m.element("friction").p["friction_force_n"], 6)
    1.04967
    """
    body = model.output_body
    if mass_kg is not None:
        check_bounds(mass_kg, "mass_kg", low=0.0, high=1e6)
        model = model.with_body_mass(body, float(mass_kg))
    between = (body, support_node(model, body))
    if c_n_s_per_m is not None:
        check_bounds(c_n_s_per_m, "c_n_s_per_m", low=0.0, low_inclusive=True)
        model = _replace_between(model, "viscous", "damper", between, c_n_s_per_m=float(c_n_s_per_m))
    if mu is not None:
        check_bounds(mu, "mu", low=0.0, low_inclusive=True, high=10.0)
        force = float(mu) * model.mass_kg * model.gravity_m_s2
        existing = [e for e in model.elements_between(*between) if e.TYPE == "coulomb"]
        vs = existing[0].p["velocity_scale_m_s"] if existing else 1e-3
        model = _replace_between(model, "coulomb", "friction", between, friction_force_n=force,
                                 velocity_scale_m_s=vs)
    return model


def support_node(model: RigModel, body: str) -> str:
    """The node ``body``'s first spring stands on (the excitation node when it has none)."""
    for e in model.elements:
        if e.ROLE == "spring" and e.between[0] == body:
            return e.between[1]
    return model.excitation.node


def _replace_between(model, type_name, default_name, between, **values):
    existing = [e for e in model.elements_between(*between) if e.TYPE == type_name]
    if existing:
        return model.with_element(existing[0].with_values(**values))
    name = default_name if default_name not in model.elements_by_name() else f"{default_name}_{len(model.elements)}"
    return model.with_element(make_element(type_name, name, between, **values))


def shipped_model_documents() -> dict:
    """{name: schema} of the shipped model files."""
    return {name: json.loads(path.read_text()).get("schema") for name, path in shipped_models().items()}

