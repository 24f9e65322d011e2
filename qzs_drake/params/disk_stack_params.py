"""The disk-stack isolator format ``qzs-disk-stack/1`` (``seed-000.json``), read into a RigModel.

The ``stack`` and ``damping`` objects use the same keys as ``meta.json`` of the
``qzs-measurement/1`` format (../shared/spec/measurement-format.md: ``stack`` and
``declared_damping``), so one parser serves both:

* :func:`parse_stack_element` -> a ``disk_stack`` element (:mod:`qzs_drake.elements.disk_stack`);
* :func:`parse_damping_elements` -> the declared damping as elements: ``viscous`` (c) and
  ``coulomb`` (F_c = mu m g, seed 000 Fig. 5), between the mass and the base.

A file of this format is a base-excited isolator (:func:`qzs_drake.params.model.isolator`):
body ``mass``, elements ``stack``, ``damper``, ``friction`` to ``base``.
"""

from __future__ import annotations

from qzs_drake.checks import ParameterError
from qzs_drake.elements.disk_stack import SPRING_KEYS, DiskStackElement  # noqa: F401  (SPRING_KEYS: meta.json's)
from qzs_drake.elements.registry import make_element
from qzs_drake.params.loading import check_keys, check_schema, number, string
from qzs_drake.params.model import RigModel, isolator
from qzs_drake.physics.coned_disk import FORCE_FORMS

SCHEMA = "qzs-disk-stack/1"
DAMPING_MODELS = ("none", "viscous", "coulomb", "viscous+coulomb")
ISOLATOR_BETWEEN = ("mass", "base")


def parse_stack_element(obj: dict, where: str, force_form: str = "din", name: str = "stack",
                        between=ISOLATOR_BETWEEN) -> DiskStackElement:
    """``{"arrangement": "series", "springs": [...]}`` (top, mass side, first) -> a disk_stack element."""
    if force_form not in FORCE_FORMS:
        raise ParameterError(f"{where}: force_form must be one of {FORCE_FORMS}, got {force_form!r}")
    check_keys(obj, where, required=("springs",), optional=("arrangement",))
    doc = {"type": "disk_stack", "name": name, "between": list(between), "force_form": force_form, **obj}
    return DiskStackElement.from_document(doc, where)


def parse_stack(obj: dict, where: str, force_form: str = "din"):
    """The physics ``DiskStack`` of a stack object (see :func:`parse_stack_element`)."""
    return parse_stack_element(obj, where, force_form).stack


def parse_damping_elements(obj: dict, where: str, mass_kg: float, gravity_m_s2: float,
                           between=ISOLATOR_BETWEEN) -> list:
    """``{"model": "viscous", "c_n_s_per_mm": 0.05, "mu": 0.0, "velocity_scale_mm_s": 1.0}`` -> the
    elements ``damper`` (viscous) and ``friction`` (coulomb, F_c = mu m g with the declared mass,
    seed 000 Fig. 5); none for ``"none"``.

    Examples
    --------
    >>> [e.summary() for e in parse_damping_elements({"model": "viscous+coulomb", "c_n_s_per_mm": 0.05,
    ...                                                "mu": 0.01}, "meta.json: declared_damping", 10.0, 9.81)]
    ["viscous 'damper' between mass and base", "coulomb 'friction' between mass and base"]
    >>> parse_damping_elements({"model": "viscous"}, "meta.json: declared_damping", 10.0, 9.81)
    Traceback (most recent call last):
    ...
    qzs_drake.checks.ParameterError: meta.json: declared_damping: model 'viscous' needs c_n_s_per_mm
    """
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
    out = []
    if model in ("viscous", "viscous+coulomb"):
        out.append(make_element("viscous", "damper", between, c_n_s_per_m=c * 1e3))
    if model in ("coulomb", "viscous+coulomb"):
        out.append(make_element("coulomb", "friction", between, friction_force_n=mu * mass_kg * gravity_m_s2,
                                velocity_scale_m_s=vs * 1e-3))
    return out


def parse_disk_stack_document(data: dict, where: str, source_path: str = "") -> RigModel:
    """A parsed ``qzs-disk-stack/1`` document -> the isolator's RigModel."""
    check_keys(data, where, required=("schema", "name", "mass_kg", "stack"),
               optional=("description", "citations", "gravity_m_s2", "force_form", "damping", "notes"))
    if not isinstance(data["schema"], str) or data["schema"] != SCHEMA:
        raise ParameterError(f"{where}: schema must be {SCHEMA!r}, got {data['schema']!r}")
    citations = data.get("citations", [])
    if not isinstance(citations, list) or not all(isinstance(v, str) for v in citations):
        raise ParameterError(f"{where}.citations: expected a list of texts, got {citations!r}")
    mass = number(data, "mass_kg", where, low=0.0, high=1e5)
    g = number(data, "gravity_m_s2", where, low=0.0, high=100.0, default=9.81)
    stack = parse_stack_element(data["stack"], f"{where}: stack", data.get("force_form", "din"))
    damping = parse_damping_elements(data["damping"], f"{where}: damping", mass, g) if "damping" in data else []
    model = isolator(string(data, "name", where), mass, [stack] + damping, g,
                     string(data, "description", where, default=""), tuple(citations), str(source_path), SCHEMA)
    check_schema(data, SCHEMA, where, source_path or None)  # after the checks above, whose messages come first
    return model
