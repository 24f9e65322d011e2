"""The DECLARED model of a synthetic measurement: what its meta.json tells the loop.

A shipped parameter set or parameter file (schema qzs-disk-stack/1), or an explicit disk
stack or linear spring with a mass and declared damping, in meta.json's own keys
(../shared/spec/measurement-format.md), so one parser serves both.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from qzs_drake.params.disk_stack_params import (DampingSpec, load_disk_stack_parameters, parse_damping,
                                                parse_stack)
from qzs_drake.params.loading import ParameterError, check_keys, number
from qzs_drake.physics.disk_stack import DiskStack


@dataclass(frozen=True)
class DeclaredModel:
    """Mass (kg), damping (``DampingSpec``, SI) and exactly one of ``stack`` (a
    ``DiskStack``, top first) or ``linear_stiffness_n_per_mm`` (N/mm)."""

    mass_kg: float
    damping: DampingSpec = field(default_factory=lambda: DampingSpec("none"))
    stack: DiskStack | None = None
    linear_stiffness_n_per_mm: float | None = None
    gravity_m_s2: float = 9.81
    name: str = ""

    def __post_init__(self):
        if (self.stack is None) == (self.linear_stiffness_n_per_mm is None):
            raise ParameterError("model: give exactly one of 'stack' (coned disks) or 'spring' (linear)")
        if not (isinstance(self.mass_kg, (int, float)) and 0.0 < self.mass_kg <= 1e4):
            raise ParameterError(f"model.mass_kg: must be in (0, 1e4] kg, got {self.mass_kg!r}")
        k = self.linear_stiffness_n_per_mm
        if k is not None and not (isinstance(k, (int, float)) and 0.0 < k <= 1e6):
            raise ParameterError(f"model.spring.k_n_per_mm: must be in (0, 1e6] N/mm, got {k!r}")
        if self.stack is not None:
            forms = {d.force_form for d in self.stack.disks}
            if len(forms) > 1 or any(d.stop_clearance_m is not None for d in self.stack.disks):
                raise ParameterError("model.stack: qzs-measurement/1 holds one force_form for the stack and "
                                     "the default end stops only")

    @property
    def linear_stiffness_n_per_m(self) -> float | None:
        return None if self.linear_stiffness_n_per_mm is None else self.linear_stiffness_n_per_mm * 1e3

    @classmethod
    def from_parameters(cls, name_or_path, mass_kg: float | None = None) -> "DeclaredModel":
        """From a shipped set (``"seed-000"``) or a qzs-disk-stack/1 file; ``mass_kg`` overrides."""
        p = load_disk_stack_parameters(name_or_path, mass_kg=mass_kg)
        return cls(p.mass_kg, p.damping, stack=p.stack, gravity_m_s2=p.gravity_m_s2, name=p.name)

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
        stack, k = None, None
        if "stack" in obj:
            s = dict(obj["stack"]) if isinstance(obj["stack"], dict) else obj["stack"]
            form = s.pop("force_form", obj.get("force_form", "din")) if isinstance(s, dict) else "din"
            stack = parse_stack(s, f"{where}.stack", form)
        else:
            check_keys(obj["spring"], f"{where}.spring", required=("model", "k_n_per_mm"))
            if obj["spring"]["model"] != "linear":
                raise ParameterError(f"{where}.spring.model: only 'linear' is supported, got {obj['spring']['model']!r}")
            k = number(obj["spring"], "k_n_per_mm", f"{where}.spring", low=0.0, high=1e6)
        damping = (parse_damping(obj["declared_damping"], f"{where}.declared_damping")
                   if "declared_damping" in obj else DampingSpec("none"))
        return cls(number(obj, "mass_kg", where, low=0.0, high=1e4), damping, stack=stack,
                   linear_stiffness_n_per_mm=k,
                   gravity_m_s2=number(obj, "gravity_m_s2", where, low=0.0, high=100.0, default=9.81),
                   name=str(obj.get("name", "")))

    def meta_entries(self) -> dict:
        """meta.json's ``mass_kg``, ``gravity_m_s2``, ``stack``/``spring`` and ``declared_damping``."""
        out = {"mass_kg": self.mass_kg, "gravity_m_s2": self.gravity_m_s2}
        out.update(spring_entries(self.stack, self.linear_stiffness_n_per_m))
        out["declared_damping"] = damping_entry(self.damping)
        return out


def _mm(value_m: float) -> float:
    return round(value_m * 1e3, 12)


def spring_entries(stack: DiskStack | None, linear_stiffness_n_per_m: float | None) -> dict:
    """``{"stack": {...}}`` (meta.json keys, mm and GPa) or ``{"spring": {...}}``."""
    if stack is None:
        return {"spring": {"model": "linear", "k_n_per_mm": round(linear_stiffness_n_per_m * 1e-3, 12)}}
    springs = [{"outer_diameter_mm": _mm(d.outer_diameter_m), "inner_diameter_mm": _mm(d.inner_diameter_m),
                "thickness_mm": _mm(d.thickness_m), "cone_height_mm": _mm(d.cone_height_m),
                "youngs_modulus_gpa": round(d.youngs_modulus_pa * 1e-9, 12), "poisson_ratio": d.poisson_ratio}
               for d in stack.disks]
    entry = {"arrangement": "series", "springs": springs}
    if stack.disks[0].force_form != "din":
        entry["force_form"] = stack.disks[0].force_form
    return {"stack": entry}


def damping_entry(damping: DampingSpec) -> dict:
    """meta.json's ``declared_damping`` (no damping is written as viscous with c = 0)."""
    if damping.model == "none":
        return {"model": "viscous", "c_n_s_per_mm": 0.0}
    out = {"model": damping.model}
    if damping.model in ("viscous", "viscous+coulomb"):
        out["c_n_s_per_mm"] = round(damping.c_n_s_per_m * 1e-3, 12)
    if damping.model in ("coulomb", "viscous+coulomb"):
        out["mu"] = damping.mu
        out["velocity_scale_mm_s"] = round(damping.velocity_scale_m_s * 1e3, 12)
    return out
