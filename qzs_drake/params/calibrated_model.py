"""A calibrated model as a parameter file (schema ``qzs-calibrated-model/1``): ``OUT_DIR/model.json``.

``python -m qzs_drake.calibrate`` writes the final model -- the declared values, every
refit parameter and every added effect -- so that it can be used for prediction directly:
``sweep`` and ``linearize`` accept it as their model argument (through
:func:`qzs_drake.params.disk_stack_params.load_disk_stack_parameters`, which hands files of
this schema to :func:`as_disk_stack_parameters`).

Schema (units in every key; the ``stack``/``spring`` objects are those of meta.json)::

    {"schema": "qzs-calibrated-model/1", "name": ..., "description": ...,
     "mass_kg": ..., "gravity_m_s2": ..., "force_form": "din",
     "stack": {"arrangement": "series", "springs": [...]}    or  "spring": {"model": "linear", "k_n_per_mm": ...},
     "damping": {"model": "viscous+coulomb", "c_n_s_per_mm": ..., "mu": ..., "velocity_scale_mm_s": ...},
     "effects": {"spring_edge_friction": {"w": ...}, "quadratic_damping": {"c2_n_s2_per_m2": ...},
                 "absolute": {"c_n_s_per_mm": ..., "friction_force_n": ..., "c2_n_s2_per_m2": ...},
                 "sensor_delay": {"delay_ms": ...}, "sensor_gain": {"gain": ...},
                 "nonlinear_stiffness": {"k2_n_per_mm2": ..., "k3_n_per_mm3": ...}},
     "static_model": {...},        # the static test's fitted parameters (report units), if any
     "calibration": {"measurement": ..., "error_after": {...}, "static_error_after": {...}}}

What the disk-stack analyses (sweep, linearize) can represent: a disk stack with viscous
and Coulomb (relative) damping.  Sensor effects (delay, gain) describe the acquisition,
not the rig, and are dropped for them; dynamic effects the disk-stack rig has no system
for (edge friction, quadratic or absolute damping) are dropped with a warning naming
them, so a prediction without them says so.  A linear-spring model is refused by them
(ParameterError) but read by :func:`load_model_spec`.
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # for the annotations only (imported lazily at run time)
    from qzs_drake.analyses.calibration.model import ModelSpec
    from qzs_drake.params.disk_stack_params import DiskStackParameters

SCHEMA = "qzs-calibrated-model/1"


def model_document(spec: "ModelSpec", name: str, description: str = "", force_form: str = "din",
                   static_params: dict | None = None, calibration: dict | None = None) -> dict:
    """The model.json document of a calibration ModelSpec (analyses.calibration.model).

    Parameters
    ----------
    spec : ModelSpec
        The model (SI): spring (stack or linear), damping and every added effect.
    name, description : str
        For the document.
    force_form : {"din", "seed"}
        The stack's force form.
    static_params : dict, optional
        The static test's fitted parameters (report units), kept as ``static_model``.
    calibration : dict, optional
        Where it comes from (measurement, errors after), kept as ``calibration``.

    Returns
    -------
    dict
        A ``qzs-calibrated-model/1`` document (file units: mm, N/mm, N s/mm, ms), valid
        against ``qzs_drake/schemas/calibrated-model.schema.json``.

    Examples
    --------
    Written and read back (:func:`load_model_spec`):

    >>> import json, tempfile, pathlib
    >>> from qzs_drake.analyses.calibration.model import ModelSpec
    >>> spec = ModelSpec(mass_kg=1.3, linear_stiffness_n_per_m=1190.0, c_n_s_per_m=6.0, delay_s=1.5e-3)
    >>> doc = model_document(spec, "demo")
    >>> doc["spring"], sorted(doc["effects"])
    ({'model': 'linear', 'k_n_per_mm': 1.19}, ['sensor_delay'])
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "model.json"
    >>> _ = path.write_text(json.dumps(doc))
    >>> back = load_model_spec(path)
    >>> bool(abs(back.delay_s - 1.5e-3) < 1e-15 and abs(back.linear_stiffness_n_per_m - 1190.0) < 1e-9)
    True
    """
    doc = {"schema": SCHEMA, "name": name, "description": description, "mass_kg": spec.mass_kg,
           "gravity_m_s2": spec.gravity_m_s2, "force_form": force_form}
    if spec.stack is not None:
        doc["stack"] = {"arrangement": "series", "springs": [
            {"outer_diameter_mm": d.outer_diameter_m * 1e3, "inner_diameter_mm": d.inner_diameter_m * 1e3,
             "thickness_mm": d.thickness_m * 1e3, "cone_height_mm": d.cone_height_m * 1e3,
             "youngs_modulus_gpa": d.youngs_modulus_pa * 1e-9, "poisson_ratio": d.poisson_ratio}
            for d in spec.stack.disks]}
    else:
        doc["spring"] = {"model": "linear", "k_n_per_mm": spec.linear_stiffness_n_per_m * 1e-3}
    doc["damping"] = {"model": "viscous+coulomb", "c_n_s_per_mm": spec.c_n_s_per_m * 1e-3, "mu": spec.mu,
                      "velocity_scale_mm_s": spec.velocity_scale_m_s * 1e3}
    effects = {}
    if spec.edge_friction:
        effects["spring_edge_friction"] = {"w": spec.edge_friction}
    if spec.c2_n_s2_per_m2:
        effects["quadratic_damping"] = {"c2_n_s2_per_m2": spec.c2_n_s2_per_m2}
    if spec.has_absolute_damping:
        effects["absolute"] = {"c_n_s_per_mm": spec.c_abs_n_s_per_m * 1e-3, "friction_force_n": spec.friction_abs_n,
                               "c2_n_s2_per_m2": spec.c2_abs_n_s2_per_m2}
    if spec.delay_s:
        effects["sensor_delay"] = {"delay_ms": spec.delay_s * 1e3}
    if spec.k2_n_per_m2 or spec.k3_n_per_m3:
        effects["nonlinear_stiffness"] = {"k2_n_per_mm2": spec.k2_n_per_m2 * 1e-6, "k3_n_per_mm3": spec.k3_n_per_m3 * 1e-9}
    if spec.sensor_gain != 1.0:
        effects["sensor_gain"] = {"gain": spec.sensor_gain}
    doc["effects"] = effects
    if static_params:
        doc["static_model"] = dict(static_params)
    if calibration:
        doc["calibration"] = dict(calibration)
    return doc


def _read(path):
    from qzs_drake.params.loading import ParameterError, check_schema, read_json

    data = read_json(path)
    if data.get("schema") != SCHEMA:
        raise ParameterError(f"{path}: schema must be {SCHEMA!r}, got {data.get('schema')!r}")
    for key in ("name", "mass_kg", "damping"):
        if key not in data:
            raise ParameterError(f"{path}: missing required key {key!r}")
    if ("stack" in data) == ("spring" in data):
        raise ParameterError(f"{path}: give exactly one of 'stack' or 'spring'")
    check_schema(data, SCHEMA, path)  # before the loose reads of the callers: every value typed and bounded
    return data


def is_calibrated_model(path: str | Path) -> bool:
    """True when ``path`` is a JSON file of this schema (False for anything unreadable)."""
    try:
        return json.loads(Path(path).read_text()).get("schema") == SCHEMA
    except (OSError, ValueError, AttributeError):
        return False


def load_model_spec(path: str | Path) -> "ModelSpec":
    """The full calibrated ModelSpec (every effect), for the calibration's own simulation.

    Parameters
    ----------
    path : str or Path
        A ``qzs-calibrated-model/1`` file (a calibration's ``OUT_DIR/model.json``).

    Returns
    -------
    ModelSpec
        SI (see :func:`model_document` for an example).

    Raises
    ------
    ParameterError
        Not of this schema, a missing key, or a departure from its JSON Schema: the message
        names the file, the line and the key path.
    """
    from qzs_drake.analyses.calibration.model import ModelSpec
    from qzs_drake.params.disk_stack_params import parse_stack
    from qzs_drake.params.loading import number

    data = _read(path)
    where = str(path)
    stack = parse_stack(data["stack"], f"{where}: stack", data.get("force_form", "din")) if "stack" in data else None
    k = None if stack is not None else number(data["spring"], "k_n_per_mm", f"{where}: spring", low=0.0) * 1e3
    d = data["damping"]
    e = data.get("effects", {})
    ab = e.get("absolute", {})
    return ModelSpec(mass_kg=number(data, "mass_kg", where, low=0.0), gravity_m_s2=float(data.get("gravity_m_s2", 9.81)),
                     stack=stack, linear_stiffness_n_per_m=k, c_n_s_per_m=float(d.get("c_n_s_per_mm", 0.0)) * 1e3,
                     mu=float(d.get("mu", 0.0)), velocity_scale_m_s=float(d.get("velocity_scale_mm_s", 1.0)) * 1e-3,
                     edge_friction=float(e.get("spring_edge_friction", {}).get("w", 0.0)),
                     c2_n_s2_per_m2=float(e.get("quadratic_damping", {}).get("c2_n_s2_per_m2", 0.0)),
                     c_abs_n_s_per_m=float(ab.get("c_n_s_per_mm", 0.0)) * 1e3,
                     friction_abs_n=float(ab.get("friction_force_n", 0.0)),
                     c2_abs_n_s2_per_m2=float(ab.get("c2_n_s2_per_m2", 0.0)),
                     delay_s=float(e.get("sensor_delay", {}).get("delay_ms", 0.0)) * 1e-3,
                     sensor_gain=float(e.get("sensor_gain", {}).get("gain", 1.0)),
                     k2_n_per_m2=float(e.get("nonlinear_stiffness", {}).get("k2_n_per_mm2", 0.0)) * 1e6,
                     k3_n_per_m3=float(e.get("nonlinear_stiffness", {}).get("k3_n_per_mm3", 0.0)) * 1e9)


def as_disk_stack_parameters(path: str | Path) -> "DiskStackParameters":
    """DiskStackParameters for the disk-stack analyses (sweep, linearize): see the module.

    Parameters
    ----------
    path : str or Path
        A ``qzs-calibrated-model/1`` file with a ``stack``.

    Returns
    -------
    DiskStackParameters
        The stack, the mass and the relative viscous / Coulomb damping; effects the
        disk-stack rig has no system for are dropped with a warning naming them.

    Raises
    ------
    ParameterError
        A linear-spring model, or a file :func:`load_model_spec` would refuse.
    """
    from qzs_drake.params.disk_stack_params import DampingSpec, DiskStackParameters, parse_stack
    from qzs_drake.params.loading import ParameterError, number

    data = _read(path)
    where = str(path)
    if "stack" not in data:
        raise ParameterError(f"{where}: a linear-spring calibrated model; the disk-stack analyses need a 'stack' "
                             f"(use qzs_drake.params.calibrated_model.load_model_spec)")
    d = data["damping"]
    c = float(d.get("c_n_s_per_mm", 0.0))
    mu = float(d.get("mu", 0.0))
    model = {(False, False): "none", (True, False): "viscous", (False, True): "coulomb",
             (True, True): "viscous+coulomb"}[(c > 0, mu > 0)]
    dropped = [k for k in data.get("effects", {}) if k not in ("sensor_delay", "sensor_gain")]
    if dropped:
        warnings.warn(f"{where}: the disk-stack model has no system for {', '.join(sorted(dropped))}; "
                      "predictions leave them out", stacklevel=2)
    vs = float(d.get("velocity_scale_mm_s", 1.0)) * 1e-3
    if not (math.isfinite(vs) and vs > 0):
        raise ParameterError(f"{where}: damping.velocity_scale_mm_s must be > 0")
    return DiskStackParameters(
        name=str(data["name"]), mass_kg=number(data, "mass_kg", where, low=0.0, high=1e5),
        stack=parse_stack(data["stack"], f"{where}: stack", data.get("force_form", "din")),
        damping=DampingSpec(model=model, c_n_s_per_m=c * 1e3, mu=mu, velocity_scale_m_s=vs),
        gravity_m_s2=float(data.get("gravity_m_s2", 9.81)), description=str(data.get("description", "")))
