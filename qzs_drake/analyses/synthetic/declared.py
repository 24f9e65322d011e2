"""The DECLARED model of a synthetic measurement: what its meta.json tells the loop.

A shipped parameter set or parameter file, or an explicit disk stack or linear spring with
a mass and declared damping, in meta.json's own keys (../shared/spec/measurement-format.md),
so one parser serves both.  The declared model is a
:class:`~qzs_drake.params.model.RigModel`, the standard base-excited isolator
(:func:`qzs_drake.params.model.isolator`: body ``mass``, node ``base``, the base and mass
accelerometers) with these elements between ``mass`` and ``base``:

* ``stack`` (``disk_stack``, :func:`~qzs_drake.params.disk_stack_params.parse_stack_element`)
  or ``spring`` (``linear_spring``, k in N/m);
* the declared damping (:func:`~qzs_drake.params.disk_stack_params.parse_damping_elements`):
  ``damper`` (``viscous``, c) and ``friction`` (``coulomb``, F_c = mu m g with the DECLARED
  mass, seed 000 Fig. 5); a term whose value is 0 is not an element (it has no force).

:class:`DeclaredModel` holds that RigModel and meta.json's ``declared_damping`` object as
meta.json writes it (``mu`` is the file's: the element holds the force mu m g, and a
quotient would not give the written number back exactly).
"""

from __future__ import annotations

from dataclasses import dataclass

from qzs_drake.elements.disk_stack import DiskStackElement
from qzs_drake.elements.registry import make_element
from qzs_drake.params.disk_stack_params import SCHEMA as DISK_STACK_SCHEMA
from qzs_drake.params.disk_stack_params import parse_damping_elements, parse_stack_element
from qzs_drake.params.loading import ParameterError, check_keys, number, read_json
from qzs_drake.params.model import RigModel, isolator
from qzs_drake.params.model_file import load_model, resolve_model_file
from qzs_drake.physics.disk_stack import DiskStack

BODY = "mass"
BASE = "base"
ISOLATOR = (BODY, BASE)
STACK = "stack"
SPRING = "spring"
#: the element types meta.json can declare between the mass and the base, with the names they get
DECLARED_TYPES = {"disk_stack": STACK, "linear_spring": SPRING, "viscous": "damper", "coulomb": "friction"}


@dataclass(frozen=True)
class DeclaredModel:
    """``model``: the declared RigModel (module docstring); ``declared_damping``: meta.json's
    ``declared_damping`` object (file units) as written.

    Build one with :meth:`build` (mass, damping and a stack or a linear spring),
    :meth:`from_dict` (meta.json's keys or ``{"parameters": NAME}``), :meth:`from_parameters`
    or :meth:`from_model` (any RigModel that meta.json can declare).
    """

    model: RigModel
    declared_damping: dict

    def __post_init__(self):
        model = self.model
        if not isinstance(model, RigModel):
            raise ParameterError(f"model: expected a RigModel, got {model!r}")
        if model.body_names != (BODY,) or model.excitation.node != BASE:
            raise ParameterError(f"model {model.name!r}: qzs-measurement/1 declares one body 'mass' on the base; "
                                 f"got bodies {list(model.body_names)} and excitation node {model.excitation.node!r}")
        springs = [e for e in model.elements if e.TYPE in ("disk_stack", "linear_spring")]
        if len(springs) != 1:
            raise ParameterError("model: give exactly one of 'stack' (coned disks) or 'spring' (linear)")
        for e in model.elements:
            if e.TYPE not in DECLARED_TYPES or e.between != ISOLATOR:
                raise ParameterError(f"model {model.name!r}: element {e.name!r} (type {e.TYPE!r} between "
                                     f"{list(e.between)}) cannot be declared in meta.json (qzs-measurement/1 holds a "
                                     f"stack or a linear spring and viscous / Coulomb damping between mass and base)")
        if not 0.0 < self.mass_kg <= 1e4:
            raise ParameterError(f"model.mass_kg: must be in (0, 1e4] kg, got {self.mass_kg!r}")
        k = self.linear_stiffness_n_per_mm
        if k is not None and not 0.0 < k <= 1e6:
            raise ParameterError(f"model.spring.k_n_per_mm: must be in (0, 1e6] N/mm, got {k!r}")
        if not isinstance(self.declared_damping, dict) or "model" not in self.declared_damping:
            raise ParameterError(f"model.declared_damping: expected meta.json's object, got {self.declared_damping!r}")

    # ------------------------------------------------------------------ reading
    @property
    def mass_kg(self) -> float:
        return self.model.mass_kg

    @property
    def gravity_m_s2(self) -> float:
        return self.model.gravity_m_s2

    @property
    def name(self) -> str:
        return self.model.name

    @property
    def spring(self):
        """The spring element: ``stack`` (disk_stack) or ``spring`` (linear_spring)."""
        return next(e for e in self.model.elements if e.TYPE in ("disk_stack", "linear_spring"))

    @property
    def stack(self) -> DiskStack | None:
        spring = self.spring
        return spring.stack if spring.TYPE == "disk_stack" else None

    @property
    def linear_stiffness_n_per_m(self) -> float | None:
        spring = self.spring
        return spring.value("stiffness_n_per_m") if spring.TYPE == "linear_spring" else None

    @property
    def linear_stiffness_n_per_mm(self) -> float | None:
        k = self.linear_stiffness_n_per_m
        return None if k is None else k * 1e-3

    # ------------------------------------------------------------------ building
    @classmethod
    def build(cls, mass_kg: float, declared_damping: dict | None = None, *, stack=None,
              linear_stiffness_n_per_mm: float | None = None, gravity_m_s2: float = 9.81,
              name: str = "") -> "DeclaredModel":
        """From a mass (kg), meta.json's ``declared_damping`` object (None: no damping) and exactly
        one of ``stack`` (a ``DiskStack``, top first, or a ``disk_stack`` element) or
        ``linear_stiffness_n_per_mm`` (N/mm).

        Examples
        --------
        >>> d = DeclaredModel.build(1.0, {"model": "viscous", "c_n_s_per_mm": 0.1}, linear_stiffness_n_per_mm=1.19)
        >>> [(e.name, e.TYPE) for e in d.model.elements], d.meta_entries()["declared_damping"]
        ([('spring', 'linear_spring'), ('damper', 'viscous')], {'model': 'viscous', 'c_n_s_per_mm': 0.1})
        """
        if (stack is None) == (linear_stiffness_n_per_mm is None):
            raise ParameterError("model: give exactly one of 'stack' (coned disks) or 'spring' (linear)")
        if isinstance(mass_kg, bool) or not isinstance(mass_kg, (int, float)) or not 0.0 < mass_kg <= 1e4:
            raise ParameterError(f"model.mass_kg: must be in (0, 1e4] kg, got {mass_kg!r}")
        if stack is not None:
            spring = (stack.renamed(STACK, ISOLATOR) if isinstance(stack, DiskStackElement)
                      else DiskStackElement.from_stack(STACK, ISOLATOR, stack))
        else:
            k = linear_stiffness_n_per_mm
            if isinstance(k, bool) or not isinstance(k, (int, float)) or not 0.0 < k <= 1e6:
                raise ParameterError(f"model.spring.k_n_per_mm: must be in (0, 1e6] N/mm, got {k!r}")
            spring = make_element("linear_spring", SPRING, ISOLATOR, stiffness_n_per_m=k * 1e3)
        entry, elements = declared_damping_elements(declared_damping or {"model": "none"}, "model.declared_damping",
                                                    float(mass_kg), float(gravity_m_s2))
        return cls(isolator(name, float(mass_kg), [spring] + elements, gravity_m_s2), entry)

    @classmethod
    def from_model(cls, model: RigModel, where: str = "model") -> "DeclaredModel":
        """From a RigModel that meta.json can declare (module docstring), its elements renamed to
        meta.json's (``stack`` / ``spring``, ``damper``, ``friction``).  A Coulomb element's
        ``mu`` is written as F_c / (m g)."""
        elements = []
        for e in model.elements:
            if e.TYPE not in DECLARED_TYPES or e.between != ISOLATOR or model.body_names != (BODY,):
                raise ParameterError(f"{where}: element {e.name!r} (type {e.TYPE!r} between {list(e.between)}) of "
                                     f"model {model.name!r} cannot be declared in meta.json (qzs-measurement/1 holds "
                                     f"a stack or a linear spring and viscous / Coulomb damping between mass and base; "
                                     f"the truth adds the rest as effects)")
            elements.append(e.renamed(DECLARED_TYPES[e.TYPE]))
        names = [e.name for e in elements]
        if len(set(names)) != len(names):
            raise ParameterError(f"{where}: model {model.name!r} has two elements of one type {names}: meta.json "
                                 "declares one of each")
        c = sum(e.value("c_n_s_per_m") for e in elements if e.TYPE == "viscous")
        friction = [e for e in elements if e.TYPE == "coulomb"]
        m, g = model.mass_kg, model.gravity_m_s2
        mu = friction[0].value("friction_force_n") / (m * g) if friction and m * g > 0.0 else 0.0
        vs = friction[0].value("velocity_scale_m_s") if friction else 1e-3
        kind = {(False, False): "none", (True, False): "viscous", (False, True): "coulomb",
                (True, True): "viscous+coulomb"}[(any(e.TYPE == "viscous" for e in elements), bool(friction))]
        entry = damping_entry(kind, c, mu, vs)
        _, damping = declared_damping_elements(entry, f"{where}.declared_damping", m, g)
        spring = next(e for e in elements if e.TYPE in ("disk_stack", "linear_spring"))
        return cls(isolator(model.name, m, [spring] + damping, g, model.description, model.citations,
                            model.source, model.source_schema), entry)

    @classmethod
    def from_parameters(cls, name_or_path, mass_kg: float | None = None) -> "DeclaredModel":
        """From a shipped set (``"seed-000"``) or a model file; ``mass_kg`` overrides.

        A ``qzs-disk-stack/1`` file is read through meta.json's own keys (its ``stack`` and
        ``damping`` objects are meta.json's ``stack`` and ``declared_damping``), so ``mu`` is the
        file's and the friction force mu m g takes the overriding mass; any other model file
        through :meth:`from_model`."""
        path = resolve_model_file(name_or_path)
        data = read_json(path)
        if data.get("schema") == DISK_STACK_SCHEMA:
            load_model(path)  # the file's own checks (schema, bounds), messages naming it
            obj = {"mass_kg": data["mass_kg"] if mass_kg is None else mass_kg, "stack": data["stack"],
                   "force_form": data.get("force_form", "din"), "name": data["name"]}
            for key in ("gravity_m_s2",):
                if key in data:
                    obj[key] = data[key]
            if "damping" in data:
                obj["declared_damping"] = data["damping"]
            return cls.from_dict(obj, str(path))
        return cls.from_model(load_model(path, mass_kg=mass_kg), str(path))

    @classmethod
    def from_dict(cls, obj: dict, where: str = "model") -> "DeclaredModel":
        """``{"parameters": NAME_OR_PATH, "mass_kg": ...}`` or meta.json's keys:
        ``{"mass_kg", "gravity_m_s2", "stack" | "spring", "declared_damping", "force_form"}``."""
        if isinstance(obj, dict) and "parameters" in obj:
            check_keys(obj, where, required=("parameters",), optional=("mass_kg",))
            mass = number(obj, "mass_kg", where, low=0.0, high=1e4) if "mass_kg" in obj else None
            return cls.from_parameters(obj["parameters"], mass)
        check_keys(obj, where, required=("mass_kg",),
                   optional=("gravity_m_s2", "stack", "spring", "declared_damping", "force_form", "name"))
        if ("stack" in obj) == ("spring" in obj):
            raise ParameterError(f"{where}: give exactly one of 'parameters', 'stack' or 'spring'")
        mass = number(obj, "mass_kg", where, low=0.0, high=1e4)
        g = number(obj, "gravity_m_s2", where, low=0.0, high=100.0, default=9.81)
        if "stack" in obj:
            s = dict(obj["stack"]) if isinstance(obj["stack"], dict) else obj["stack"]
            form = s.pop("force_form", obj.get("force_form", "din")) if isinstance(s, dict) else "din"
            spring = parse_stack_element(s, f"{where}.stack", form, STACK, ISOLATOR)
        else:
            check_keys(obj["spring"], f"{where}.spring", required=("model", "k_n_per_mm"))
            if obj["spring"]["model"] != "linear":
                raise ParameterError(f"{where}.spring.model: only 'linear' is supported, "
                                     f"got {obj['spring']['model']!r}")
            k = number(obj["spring"], "k_n_per_mm", f"{where}.spring", low=0.0, high=1e6)
            spring = make_element("linear_spring", SPRING, ISOLATOR, stiffness_n_per_m=k * 1e3)
        entry, damping = declared_damping_elements(obj.get("declared_damping", {"model": "none"}),
                                                   f"{where}.declared_damping", mass, g)
        return cls(isolator(str(obj.get("name", "")), mass, [spring] + damping, g), entry)

    # ------------------------------------------------------------------ writing
    def meta_entries(self) -> dict:
        """meta.json's ``mass_kg``, ``gravity_m_s2``, ``stack``/``spring`` and ``declared_damping``."""
        out = {"mass_kg": self.mass_kg, "gravity_m_s2": self.gravity_m_s2}
        out.update(spring_entries(self.spring))
        out["declared_damping"] = dict(self.declared_damping)
        return out


def declared_damping_elements(obj: dict, where: str, mass_kg: float, gravity_m_s2: float):
    """(meta.json's ``declared_damping`` as written, the declared damping elements) of a
    ``declared_damping`` object: :func:`parse_damping_elements` (F_c = mu m g with the declared
    mass), the terms of value 0 left out (they have no force)."""
    elements = parse_damping_elements(obj, where, mass_kg, gravity_m_s2, ISOLATOR)
    c = number(obj, "c_n_s_per_mm", where, low=0.0, low_inclusive=True, high=1e3, default=0.0) * 1e3
    mu = number(obj, "mu", where, low=0.0, low_inclusive=True, high=10.0, default=0.0)
    vs = number(obj, "velocity_scale_mm_s", where, low=0.0, high=1e4, default=1.0) * 1e-3
    force = {"viscous": "c_n_s_per_m", "coulomb": "friction_force_n"}
    return damping_entry(obj["model"], c, mu, vs), [e for e in elements if e.value(force[e.TYPE]) != 0.0]


def _mm(value_m: float) -> float:
    return round(value_m * 1e3, 12)


def spring_entries(spring) -> dict:
    """``{"stack": {...}}`` (meta.json keys, mm and GPa) of a ``disk_stack`` element, or
    ``{"spring": {...}}`` of a ``linear_spring``."""
    if spring.TYPE == "linear_spring":
        return {"spring": {"model": "linear", "k_n_per_mm": round(spring.value("stiffness_n_per_m") * 1e-3, 12)}}
    stack = spring.stack
    springs = [{"outer_diameter_mm": _mm(d.outer_diameter_m), "inner_diameter_mm": _mm(d.inner_diameter_m),
                "thickness_mm": _mm(d.thickness_m), "cone_height_mm": _mm(d.cone_height_m),
                "youngs_modulus_gpa": round(d.youngs_modulus_pa * 1e-9, 12), "poisson_ratio": d.poisson_ratio}
               for d in stack.disks]
    entry = {"arrangement": "series", "springs": springs}
    if stack.disks[0].force_form != "din":
        entry["force_form"] = stack.disks[0].force_form
    return {"stack": entry}


def damping_entry(model: str, c_n_s_per_m: float, mu: float, velocity_scale_m_s: float) -> dict:
    """meta.json's ``declared_damping`` (SI in; no damping is written as viscous with c = 0)."""
    if model == "none":
        return {"model": "viscous", "c_n_s_per_mm": 0.0}
    out = {"model": model}
    if model in ("viscous", "viscous+coulomb"):
        out["c_n_s_per_mm"] = round(c_n_s_per_m * 1e-3, 12)
    if model in ("coulomb", "viscous+coulomb"):
        out["mu"] = mu
        out["velocity_scale_mm_s"] = round(velocity_scale_m_s * 1e3, 12)
    return out
