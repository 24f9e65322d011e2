"""Loader for disk-stack isolator parameter files (schema ``qzs-disk-stack/1``).

The ``stack`` and ``damping`` objects use the same keys as ``meta.json`` of the
``qzs-measurement/1`` format (../shared/spec/measurement-format.md), so one parser
serves both.  Example: ``qzs_drake/params/seed-000.json``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from qzs_drake.physics.coned_disk import FORCE_FORMS, ConedDisk
from qzs_drake.physics.disk_stack import DiskStack
from qzs_drake.params.loading import (ParameterError, check_keys, check_schema, number, read_json, string,
                                      resolve_parameter_file)

SCHEMA = "qzs-disk-stack/1"
DAMPING_MODELS = ("none", "viscous", "coulomb", "viscous+coulomb")
SPRING_KEYS = ("outer_diameter_mm", "inner_diameter_mm", "thickness_mm", "cone_height_mm",
               "youngs_modulus_gpa", "poisson_ratio")


@dataclass(frozen=True)
class DampingSpec:
    """Declared damping.  ``mu``: Coulomb friction force = mu * mass * g (seed 000, Fig. 5)."""

    model: str = "viscous"
    c_n_s_per_m: float = 0.0
    mu: float = 0.0
    velocity_scale_m_s: float = 1e-3  # tanh smoothing of sgn(v): tanh(v / velocity_scale)


@dataclass(frozen=True)
class DiskStackParameters:
    name: str
    mass_kg: float
    stack: DiskStack
    damping: DampingSpec = field(default_factory=DampingSpec)
    gravity_m_s2: float = 9.81
    description: str = ""
    citations: tuple = ()


def parse_spring(obj: dict, where: str, force_form: str) -> ConedDisk:
    """One coned disk, bounded physically (not only > 0): 0 < Di < De; the thickness and the
    cone height each smaller than the annulus width (De - Di)/2 (a disk thicker than it is
    wide, or a cone steeper than 45 degrees, is not a coned disk spring: Almen-Laszlo's
    thin-plate theory does not apply; DIN EN 16983 disks have De/t 16-40, h0/t <= 1.3);
    h0 > 0, E in (0, 1000] GPa, nu in [0, 0.5).  Messages name ``where``, the key and bound."""
    check_keys(obj, where, required=SPRING_KEYS[:5], optional=("poisson_ratio",))
    De = number(obj, "outer_diameter_mm", where, low=0.0, high=1e4)
    Di = number(obj, "inner_diameter_mm", where, low=0.0)
    if De <= Di:
        raise ParameterError(f"{where}: outer_diameter_mm ({De}) must exceed inner_diameter_mm ({Di})")
    width = 0.5 * (De - Di)
    t = number(obj, "thickness_mm", where, low=0.0)
    if t >= width:
        raise ParameterError(f"{where}.thickness_mm: {t:g} mm must be smaller than the annulus width "
                             f"(outer_diameter_mm - inner_diameter_mm)/2 = {width:g} mm: not a disk spring")
    h0 = number(obj, "cone_height_mm", where, low=0.0)
    if h0 >= width:
        raise ParameterError(f"{where}.cone_height_mm: {h0:g} mm must be smaller than the annulus width "
                             f"(outer_diameter_mm - inner_diameter_mm)/2 = {width:g} mm (a cone steeper than "
                             f"45 degrees is not a disk spring)")
    return ConedDisk.from_mm(
        De, Di, t, h0,
        number(obj, "youngs_modulus_gpa", where, low=0.0, high=1000.0),
        number(obj, "poisson_ratio", where, low=0.0, low_inclusive=True, high=0.5,
               high_inclusive=False, default=0.3),
        force_form)


def parse_stack(obj: dict, where: str, force_form: str = "din") -> DiskStack:
    """``{"arrangement": "series", "springs": [...]}``, top (mass side) first."""
    if force_form not in FORCE_FORMS:
        raise ParameterError(f"{where}: force_form must be one of {FORCE_FORMS}, got {force_form!r}")
    check_keys(obj, where, required=("springs",), optional=("arrangement",))
    if obj.get("arrangement", "series") != "series":
        raise ParameterError(f"{where}.arrangement: only 'series' is supported, got {obj['arrangement']!r}")
    springs = obj["springs"]
    if not isinstance(springs, list) or not springs:
        raise ParameterError(f"{where}.springs: expected a non-empty list of disks")
    return DiskStack([parse_spring(s, f"{where}.springs[{i}]", force_form) for i, s in enumerate(springs)])


def parse_damping(obj: dict, where: str) -> DampingSpec:
    """``{"model": "viscous", "c_n_s_per_mm": 0.05, "mu": 0.0, "velocity_scale_mm_s": 1.0}``."""
    check_keys(obj, where, required=("model",), optional=("c_n_s_per_mm", "mu", "velocity_scale_mm_s"))
    model = obj["model"]
    if model not in DAMPING_MODELS:
        raise ParameterError(f"{where}.model: must be one of {DAMPING_MODELS}, got {model!r}")
    c = number(obj, "c_n_s_per_mm", where, low=0.0, low_inclusive=True, high=1e3, default=0.0)
    mu = number(obj, "mu", where, low=0.0, low_inclusive=True, high=10.0, default=0.0)
    vs = number(obj, "velocity_scale_mm_s", where, low=0.0, high=1e4, default=1.0)
    if model in ("viscous", "viscous+coulomb") and "c_n_s_per_mm" not in obj:
        raise ParameterError(f"{where}: model {model!r} needs c_n_s_per_mm")
    if model in ("coulomb", "viscous+coulomb") and "mu" not in obj:
        raise ParameterError(f"{where}: model {model!r} needs mu")
    return DampingSpec(model=model, c_n_s_per_m=c * 1e3, mu=mu, velocity_scale_m_s=vs * 1e-3)


def load_disk_stack_parameters(name_or_path: str | Path, **overrides) -> DiskStackParameters:
    """Load a shipped set by name (``"seed-000"``) or any file of schema qzs-disk-stack/1.

    ``overrides`` replace top-level fields after validation, e.g. ``mass_kg=11.2``.
    A calibration's ``model.json`` (schema qzs-calibrated-model/1) is read too
    (:func:`qzs_drake.params.calibrated_model.as_disk_stack_parameters`).

    Parameters
    ----------
    name_or_path : str or Path
        A shipped set (``shipped_parameter_sets("qzs-disk-stack/1")``) or a JSON file.
    **overrides
        ``mass_kg`` (kg), ``c_n_s_per_m`` (N s/m), ``mu`` (-): see :func:`with_overrides`.

    Returns
    -------
    DiskStackParameters
        SI inside: ``mass_kg``, ``stack`` (a DiskStack, top first), ``damping``
        (DampingSpec, N s/m), ``gravity_m_s2``.

    Raises
    ------
    ParameterError
        An unknown name, bad JSON, an unknown or missing key, a value out of its bound, or a
        departure from ``qzs_drake/schemas/disk-stack.schema.json``: the message names the
        file, the line (where JSON gives it) and the key path.

    Examples
    --------
    >>> p = load_disk_stack_parameters("seed-000", mass_kg=11.2)
    >>> p.mass_kg, len(p.stack.disks), p.damping.model, round(p.damping.c_n_s_per_m, 9)
    (11.2, 2, 'viscous', 50.0)
    >>> load_disk_stack_parameters("seed-001")
    Traceback (most recent call last):
    ...
    qzs_drake.checks.ParameterError: unknown parameter set 'seed-001'; shipped qzs-disk-stack/1 sets are ['seed-000'] (or give a path to a .json file)
    """
    path = resolve_parameter_file(name_or_path, SCHEMA)
    from qzs_drake.params import calibrated_model  # a calibration's OUT_DIR/model.json

    if calibrated_model.is_calibrated_model(path):
        return with_overrides(calibrated_model.as_disk_stack_parameters(path), **overrides)
    data = read_json(path)
    where = str(path)
    check_keys(data, where, required=("schema", "name", "mass_kg", "stack"),
               optional=("description", "citations", "gravity_m_s2", "force_form", "damping", "notes"))
    if data["schema"] != SCHEMA:
        raise ParameterError(f"{where}: schema must be {SCHEMA!r}, got {data['schema']!r}")
    force_form = data.get("force_form", "din")
    if not isinstance(data["schema"], str):
        raise ParameterError(f"{where}.schema: expected {SCHEMA!r}, got {data['schema']!r}")
    params = DiskStackParameters(
        name=string(data, "name", where),
        mass_kg=number(data, "mass_kg", where, low=0.0, high=1e5),
        stack=parse_stack(data["stack"], f"{where}: stack", force_form),
        damping=parse_damping(data["damping"], f"{where}: damping") if "damping" in data else DampingSpec("none"),
        gravity_m_s2=number(data, "gravity_m_s2", where, low=0.0, high=100.0, default=9.81),
        description=string(data, "description", where, default=""),
        citations=_citations(data, where),
    )
    check_schema(data, SCHEMA, where)  # after the checks above, whose messages come first
    return with_overrides(params, **overrides)


def _citations(data, where) -> tuple:
    value = data.get("citations", [])
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ParameterError(f"{where}.citations: expected a list of texts, got {value!r}")
    return tuple(value)


def with_overrides(params: DiskStackParameters, mass_kg: float | None = None, c_n_s_per_m: float | None = None,
                   mu: float | None = None) -> DiskStackParameters:
    """A copy with the mass and/or damping numbers replaced, each checked.

    Parameters
    ----------
    params : DiskStackParameters
    mass_kg : float, optional
        The mass, kg (> 0).
    c_n_s_per_m : float, optional
        Viscous damping, N s/m (>= 0); the damping model gains "viscous".
    mu : float, optional
        Coulomb friction coefficient (>= 0; force mu m g); the model gains "coulomb".

    Returns
    -------
    DiskStackParameters

    Raises
    ------
    ParameterError
        A value that is not a finite number in its range (naming it).

    Examples
    --------
    >>> p = with_overrides(load_disk_stack_parameters("seed-000"), mu=0.01)
    >>> p.damping.model, p.damping.mu
    ('viscous+coulomb', 0.01)
    """
    from dataclasses import replace

    if mass_kg is not None:
        if isinstance(mass_kg, bool) or not (isinstance(mass_kg, (int, float)) and math.isfinite(mass_kg)
                                             and mass_kg > 0):
            raise ParameterError(f"mass_kg: must be a finite number > 0, got {mass_kg!r}")
        params = replace(params, mass_kg=float(mass_kg))
    damping = params.damping
    if c_n_s_per_m is not None:
        if isinstance(c_n_s_per_m, bool) or not (isinstance(c_n_s_per_m, (int, float))
                                                 and math.isfinite(c_n_s_per_m) and c_n_s_per_m >= 0):
            raise ParameterError(f"c_n_s_per_m: must be a finite number >= 0, got {c_n_s_per_m!r}")
        model = "viscous+coulomb" if damping.model in ("coulomb", "viscous+coulomb") else "viscous"
        damping = replace(damping, model=model, c_n_s_per_m=float(c_n_s_per_m))
    if mu is not None:
        if isinstance(mu, bool) or not (isinstance(mu, (int, float)) and math.isfinite(mu) and mu >= 0):
            raise ParameterError(f"mu: must be a finite number >= 0, got {mu!r}")
        model = "viscous+coulomb" if damping.model in ("viscous", "viscous+coulomb") else "coulomb"
        damping = replace(damping, model=model, mu=float(mu))
    return replace(params, damping=damping)
