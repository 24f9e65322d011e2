"""Damper terms for harmonic balance: the force laws of ``qzs_drake.systems.dampers``, vectorised,
with their partial derivatives.  A small registry, so new damper kinds slot in.

A term's force law is the *same function* the Drake damper systems evaluate (one physics
source): ``law(np.tanh, params, D, Ddot, F_spring)``.  Next to it sits its analytic
partial derivatives.  Each term says which kinematic variables it reads; the relative ones
are the stack compression D (m), its rate dD/dt (m/s) and the spring force F_spring (N);
an absolute-motion variant (a damper to ground, added by the calibration work) reads the
mass velocity ``v`` (m/s) and returns a partial under that key; the models chain the
partials into dF/dq, dF/dq', dF/dx_b, dF/dv_b.

Register a new kind with :func:`register` (a name, the parameter names, the law, the
partials) and map a Drake damper class to it in ``SYSTEM_KINDS``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qzs_drake.systems import dampers as drake_dampers
from qzs_drake.systems.combined_damper import PARAMETER_NAMES as COMBINED_PARAMETERS
from qzs_drake.systems.combined_damper import combined_force_law

KINEMATIC_KEYS = ("D", "Ddot", "F_spring", "v")


@dataclass(frozen=True)
class DamperKind:
    name: str
    parameter_names: tuple
    law: object  # law(tanh, params, D, Ddot, F_spring) -> force (N, on the mass, upward)
    partials: object  # partials(params, kin) -> {key: dF/dkey}


@dataclass(frozen=True)
class DamperTerm:
    """One damper with its parameters (SI, in ``kind.parameter_names`` order)."""

    kind: DamperKind
    params: tuple

    def evaluate(self, kin: dict):
        """(force (N), {key: partial}) at the sampled kinematics ``kin`` (arrays, keys KINEMATIC_KEYS)."""
        force = self.kind.law(np.tanh, self.params, kin["D"], kin["Ddot"], kin["F_spring"])
        return force, self.kind.partials(self.params, kin)


REGISTRY: dict = {}


def register(name, parameter_names, law, partials) -> DamperKind:
    kind = DamperKind(name, tuple(parameter_names), law, partials)
    REGISTRY[name] = kind
    return kind


def term(name: str, **params) -> DamperTerm:
    """A term of the registered kind ``name`` with its parameters by name (SI)."""
    if name not in REGISTRY:
        raise ValueError(f"damper kind: must be one of {sorted(REGISTRY)}, got {name!r}")
    kind = REGISTRY[name]
    missing = [p for p in kind.parameter_names if p not in params]
    extra = sorted(set(params) - set(kind.parameter_names))
    if missing or extra:
        raise ValueError(f"damper {name!r}: parameters are {kind.parameter_names}; missing {missing}, "
                         f"unexpected {extra}")
    return DamperTerm(kind, tuple(float(params[p]) for p in kind.parameter_names))


def _sigma(Ddot, vs):
    s = np.tanh(Ddot / vs)
    return s, (1.0 - s * s) / vs


def _viscous_partials(p, kin):
    (c,) = p
    return {"Ddot": np.full(np.shape(kin["Ddot"]), c)}


def _coulomb_partials(p, kin):
    friction_force, vs = p
    return {"Ddot": friction_force * _sigma(kin["Ddot"], vs)[1]}


def _viscous_coulomb_partials(p, kin):
    c, friction_force, vs = p
    return {"Ddot": c + friction_force * _sigma(kin["Ddot"], vs)[1]}


def _quadratic_partials(p, kin):
    (c2,) = p
    return {"Ddot": 2.0 * c2 * np.abs(kin["Ddot"])}


def _edge_partials(p, kin):
    w, vs = p
    s, ds = _sigma(kin["Ddot"], vs)
    return {"F_spring": 1.0 / (1.0 - w * s) - 1.0,
            "Ddot": kin["F_spring"] * w / (1.0 - w * s) ** 2 * ds}


def _combined_partials(p, kin):
    c, friction_force, w, c2, vs = p
    s, ds = _sigma(kin["Ddot"], vs)
    F = kin["F_spring"]
    return {"Ddot": c + friction_force * ds + F * w / (1.0 - w * s) ** 2 * ds + 2.0 * c2 * np.abs(kin["Ddot"]),
            "F_spring": 1.0 / (1.0 - w * s) - 1.0}


# The laws are the Drake dampers' own functions (qzs_drake.systems.dampers / combined_damper).
register("viscous", ("c_n_s_per_m",), drake_dampers._viscous, _viscous_partials)
register("coulomb", ("friction_force_n", "velocity_scale_m_s"), drake_dampers._coulomb, _coulomb_partials)
register("viscous+coulomb", ("c_n_s_per_m", "friction_force_n", "velocity_scale_m_s"),
         drake_dampers._viscous_coulomb, _viscous_coulomb_partials)
register("quadratic", ("c2_n_s2_per_m2",), drake_dampers._quadratic, _quadratic_partials)
register("edge_friction", ("friction_coefficient", "velocity_scale_m_s"), drake_dampers._edge_friction,
         _edge_partials)
register("combined", COMBINED_PARAMETERS, combined_force_law, _combined_partials)

# Drake damper class name -> registered kind (the class's ``parameters`` dict has the names).
SYSTEM_KINDS = {"ViscousDamper": "viscous", "CoulombDamper": "coulomb", "ViscousCoulombDamper": "viscous+coulomb",
                "QuadraticDamper": "quadratic", "SpringEdgeFriction": "edge_friction", "CombinedDamper": "combined"}


def term_from_system(system) -> DamperTerm:
    """The term of a Drake damper system of ``qzs_drake.systems.dampers`` (or ``CombinedDamper``)."""
    cls = type(system).__name__.split("_")[0]
    if cls not in SYSTEM_KINDS or not hasattr(system, "parameters"):
        raise ValueError(f"damper {system.get_name()!r} ({type(system).__name__}): no harmonic-balance term "
                         f"for it; known kinds: {sorted(SYSTEM_KINDS)} (qzs_drake.analyses.hbm.damper_terms)")
    return DamperTerm(REGISTRY[SYSTEM_KINDS[cls]], tuple(system.parameters.values()))


def terms_from_spec(damping, mass_kg: float, gravity_m_s2: float) -> list:
    """Terms for a declared ``DampingSpec`` (params.disk_stack_params): the same laws as
    ``qzs_drake.systems.dampers.dampers_from_spec`` (Coulomb force mu m g, seed 000 Fig. 5)."""
    friction_force = damping.mu * mass_kg * gravity_m_s2
    if damping.model == "none":
        return []
    if damping.model == "viscous":
        return [term("viscous", c_n_s_per_m=damping.c_n_s_per_m)]
    if damping.model == "coulomb":
        return [term("coulomb", friction_force_n=friction_force, velocity_scale_m_s=damping.velocity_scale_m_s)]
    if damping.model == "viscous+coulomb":
        return [term("viscous+coulomb", c_n_s_per_m=damping.c_n_s_per_m, friction_force_n=friction_force,
                     velocity_scale_m_s=damping.velocity_scale_m_s)]
    raise ValueError(f"damping.model: unknown {damping.model!r}")
