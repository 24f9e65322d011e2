"""The older calibrated-model format ``qzs-calibrated-model/1``, read into a RigModel.

A calibration now writes its ``OUT_DIR/model.json`` as a ``qzs-model/1`` document (the
description plus the calibration's provenance, :mod:`qzs_drake.params.model_file`).  Files of
the older format still load, every effect as the element it is::

    {"schema": "qzs-calibrated-model/1", "name": ..., "description": ...,
     "mass_kg": ..., "gravity_m_s2": ..., "force_form": "din",
     "stack": {"arrangement": "series", "springs": [...]}    or  "spring": {"model": "linear", "k_n_per_mm": ...},
     "damping": {"model": "viscous+coulomb", "c_n_s_per_mm": ..., "mu": ..., "velocity_scale_mm_s": ...},
     "effects": {"spring_edge_friction": {"w": ...}, "quadratic_damping": {"c2_n_s2_per_m2": ...},
                 "absolute": {"c_n_s_per_mm": ..., "friction_force_n": ..., "c2_n_s2_per_m2": ...},
                 "sensor_delay": {"delay_ms": ...}, "sensor_gain": {"gain": ...},
                 "nonlinear_stiffness": {"k2_n_per_mm2": ..., "k3_n_per_mm3": ...}},
     "static_model": {...}, "calibration": {...}}

``spring_edge_friction`` -> ``edge_friction`` on the stack; ``quadratic_damping`` ->
``quadratic_damping``; ``absolute`` -> ``viscous``, ``coulomb`` and ``quadratic_damping``
between the mass and ``ground``; ``nonlinear_stiffness`` -> ``polynomial_spring`` beside the
linear spring; ``sensor_delay`` and ``sensor_gain`` -> terms of the mass accelerometer.
Every friction law shares the file's ``velocity_scale_mm_s``.
"""

from __future__ import annotations

from qzs_drake.checks import ParameterError
from qzs_drake.elements.registry import make_element
from qzs_drake.elements.sensor_delay import SensorDelay
from qzs_drake.elements.sensor_gain import SensorGain
from qzs_drake.params.disk_stack_params import ISOLATOR_BETWEEN, parse_stack_element
from qzs_drake.params.loading import check_schema, number
from qzs_drake.params.model import RigModel, isolator

SCHEMA = "qzs-calibrated-model/1"
GROUND_BETWEEN = ("mass", "ground")


def parse_calibrated_model(data: dict, where: str, source_path: str = "") -> RigModel:
    """A parsed ``qzs-calibrated-model/1`` document -> RigModel (see the module docstring).

    Examples
    --------
    >>> m = parse_calibrated_model({"schema": SCHEMA, "name": "rig", "mass_kg": 1.3,
    ...                             "spring": {"model": "linear", "k_n_per_mm": 1.19},
    ...                             "damping": {"model": "viscous", "c_n_s_per_mm": 0.006},
    ...                             "effects": {"sensor_delay": {"delay_ms": 1.5}}}, "model.json")
    >>> [e.TYPE for e in m.elements], round(m.sensor("mass_accelerometer").delay_s * 1e3, 9)
    (['linear_spring', 'viscous'], 1.5)
    """
    if data.get("schema") != SCHEMA:
        raise ParameterError(f"{where}: schema must be {SCHEMA!r}, got {data.get('schema')!r}")
    for key in ("name", "mass_kg", "damping"):
        if key not in data:
            raise ParameterError(f"{where}: missing required key {key!r}")
    if ("stack" in data) == ("spring" in data):
        raise ParameterError(f"{where}: give exactly one of 'stack' or 'spring'")
    check_schema(data, SCHEMA, where, source_path or None)  # every value typed and bounded before the reads
    mass = number(data, "mass_kg", where, low=0.0, high=1e5)
    g = float(data.get("gravity_m_s2", 9.81))
    d = data["damping"]
    vs = float(d.get("velocity_scale_mm_s", 1.0)) * 1e-3
    if not vs > 0:
        raise ParameterError(f"{where}: damping.velocity_scale_mm_s must be > 0")
    effects = data.get("effects", {})
    elements = []
    if "stack" in data:
        elements.append(parse_stack_element(data["stack"], f"{where}: stack", data.get("force_form", "din")))
    else:
        k = number(data["spring"], "k_n_per_mm", f"{where}: spring", low=0.0) * 1e3
        elements.append(make_element("linear_spring", "spring", ISOLATOR_BETWEEN, stiffness_n_per_m=k))
    nonlinear = effects.get("nonlinear_stiffness", {})
    k2 = float(nonlinear.get("k2_n_per_mm2", 0.0)) * 1e6
    k3 = float(nonlinear.get("k3_n_per_mm3", 0.0)) * 1e9
    if k2 or k3:
        if "stack" in data:
            raise ParameterError(f"{where}: effects.nonlinear_stiffness applies to a linear spring, not a stack")
        elements.append(make_element("polynomial_spring", "nonlinear_stiffness", ISOLATOR_BETWEEN,
                                     k2_n_per_m2=k2, k3_n_per_m3=k3))
    c = float(d.get("c_n_s_per_mm", 0.0)) * 1e3
    mu = float(d.get("mu", 0.0))
    if c > 0:
        elements.append(make_element("viscous", "damper", ISOLATOR_BETWEEN, c_n_s_per_m=c))
    if mu > 0:
        elements.append(make_element("coulomb", "friction", ISOLATOR_BETWEEN, friction_force_n=mu * mass * g,
                                     velocity_scale_m_s=vs))
    w = float(effects.get("spring_edge_friction", {}).get("w", 0.0))
    if w > 0:
        if "stack" not in data:
            raise ParameterError(f"{where}: effects.spring_edge_friction needs a disk stack")
        elements.append(make_element("edge_friction", "edge_friction", ISOLATOR_BETWEEN, friction_coefficient=w,
                                     velocity_scale_m_s=vs, spring="stack"))
    c2 = float(effects.get("quadratic_damping", {}).get("c2_n_s2_per_m2", 0.0))
    if c2 > 0:
        elements.append(make_element("quadratic_damping", "quadratic_damping", ISOLATOR_BETWEEN, c2_n_s2_per_m2=c2))
    ab = effects.get("absolute", {})
    if float(ab.get("c_n_s_per_mm", 0.0)) > 0:
        elements.append(make_element("viscous", "ground_damper", GROUND_BETWEEN,
                                     c_n_s_per_m=float(ab["c_n_s_per_mm"]) * 1e3))
    if float(ab.get("friction_force_n", 0.0)) > 0:
        elements.append(make_element("coulomb", "ground_friction", GROUND_BETWEEN,
                                     friction_force_n=float(ab["friction_force_n"]), velocity_scale_m_s=vs))
    if float(ab.get("c2_n_s2_per_m2", 0.0)) > 0:
        elements.append(make_element("quadratic_damping", "ground_quadratic_damping", GROUND_BETWEEN,
                                     c2_n_s2_per_m2=float(ab["c2_n_s2_per_m2"])))
    model = isolator(str(data["name"]), mass, elements, g, str(data.get("description", "")), (), str(source_path),
                     SCHEMA, {k: data[k] for k in ("static_model", "calibration") if k in data})
    delay_s = float(effects.get("sensor_delay", {}).get("delay_ms", 0.0)) * 1e-3
    gain = float(effects.get("sensor_gain", {}).get("gain", 1.0))
    if delay_s:
        model = model.with_sensor_term("mass_accelerometer", SensorDelay({"delay_s": delay_s}, where))
    if gain != 1.0:
        model = model.with_sensor_term("mass_accelerometer", SensorGain({"gain": gain}, where))
    return model
