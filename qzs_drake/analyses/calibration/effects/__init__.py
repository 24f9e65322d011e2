"""The effect registry: one class per effect, one file per effect (issue 7 point 8).

Each :class:`base.Effect` holds its parameters (units in the keys, bounds, scan ranges:
``base.Param``), how it enters the Drake model (``system``), its dynamic and static
candidates (``dynamic_candidates`` / ``static_candidates``), its report parameters and its
evidence text.  The pipeline iterates over ``REGISTRY``; adding an effect is one file here
plus its tests.

Names: the contract's vocabulary (../shared/spec/measurement-format.md, with its
additions ``nonlinear_stiffness``, ``backlash``, ``sensor_gain``) and two this project
adds: ``viscous_damping`` (viscous damping the declared model lacks, or acting on the
absolute motion) and ``bottoming_contact`` (the spring's end stop, static tests).

Each effect is an element of the one model (docs/one_model.md): ``Effect.elements`` names
the element it adds or refits (by acts_on), and every element class names its effect
(``Element.CALIBRATION``; :func:`effect_names` is what they may name).
"""

from __future__ import annotations

import math

from qzs_drake.analyses.calibration.effects.backlash import Backlash
from qzs_drake.analyses.calibration.effects.base import (Candidate, DynamicContext, Effect, ElementRef,  # noqa: F401
                                                         EvidenceContext, Param, StaticContext, cone_height_candidate,
                                                         coulomb_candidate, edge_friction_candidate, element_value,
                                                         mismatch_candidate, modulus_candidate, velocity_scale_param)
from qzs_drake.analyses.calibration.effects.bottoming_contact import BottomingContact
from qzs_drake.analyses.calibration.effects.coulomb_friction import CoulombFriction
from qzs_drake.analyses.calibration.effects.mass_offset import MassOffset
from qzs_drake.analyses.calibration.effects.nonlinear_stiffness import NonlinearStiffness
from qzs_drake.analyses.calibration.effects.quadratic_damping import QuadraticDamping
from qzs_drake.analyses.calibration.effects.sensor_delay import SensorDelay
from qzs_drake.analyses.calibration.effects.sensor_gain import SensorGain
from qzs_drake.analyses.calibration.effects.spring_edge_friction import SpringEdgeFriction
from qzs_drake.analyses.calibration.effects.spring_geometry import DeclaredStiffness, SpringMismatch
from qzs_drake.analyses.calibration.effects.viscous_damping import ViscousDamping
from qzs_drake.analyses.calibration.model_forces import static_deflection_m, tangent_stiffness_n_per_m

# order: the static candidates are tried in this order on ties, the dynamic ones ranked by the data
REGISTRY = (DeclaredStiffness(), SpringMismatch(), NonlinearStiffness(), ViscousDamping(), CoulombFriction(),
            SpringEdgeFriction(), QuadraticDamping(), Backlash(), BottomingContact(), MassOffset(), SensorGain(),
            SensorDelay())

VOCABULARY = ("coulomb_friction", "spring_edge_friction", "quadratic_damping", "mass_offset", "spring_mismatch",
              "sensor_delay", "nonlinear_stiffness", "backlash", "sensor_gain")
ADDED_NAMES = tuple(e.name for e in REGISTRY if e.vocabulary == "project")


def effect_names() -> tuple:
    """Every effect of the registry by name: what ``Element.CALIBRATION`` may name."""
    return tuple(e.name for e in REGISTRY)


def effect_of(candidate) -> Effect:
    """The registry entry that proposes ``candidate`` (by its name, or the refit it belongs to)."""
    for e in REGISTRY:
        if e.name == candidate.name:
            return e
    owners = {"c_n_s_per_mm": ViscousDamping, "mu": CoulombFriction, "k_n_per_mm": DeclaredStiffness,
              "cone_height_mm": DeclaredStiffness, "youngs_modulus_gpa": DeclaredStiffness}
    cls = owners.get(candidate.name)
    return next(e for e in REGISTRY if isinstance(e, cls)) if cls else Effect()


def candidates_for(declared, declared_damping_model: str, velocity_scale_m_s: float,
                   include_geometry: bool = True, include_edge_friction: bool = True,
                   declared_velocity_scale_m_s: float = 1e-3) -> list:
    """Every dynamic candidate of the registry for the declared RigModel (relative ones first).

    ``velocity_scale_m_s``: typical relative velocity amplitude of the runs (m/s).
    ``include_geometry``: stack/spring refits and spring_mismatch (False when a static test
    has settled the stack); ``include_edge_friction``: False when a static test shows no
    loading/unloading split; ``declared_velocity_scale_m_s``: the smoothed sgn's v_s of
    meta.json's declared_damping (what a friction element the loop adds starts at).
    """
    m = declared.mass_kg
    c_ref = max(element_value(declared, "damper", "c_n_s_per_m"), 2.0 * 0.02 * math.sqrt(m * max(
        tangent_stiffness_n_per_m(declared, static_deflection_m(declared)), 1.0)))
    ctx = DynamicContext(declared, declared_damping_model, velocity_scale_m_s, c_ref, include_geometry,
                         include_edge_friction, declared_velocity_scale_m_s)
    out = [c for e in REGISTRY for c in e.dynamic_candidates(ctx)]
    return [c for c in out if c.acts_on == "relative"] + [c for c in out if c.acts_on != "relative"]


def static_candidates(state, d_max_m: float, force_scale_n: float, both_directions: bool = True,
                      d_min_m: float = 0.0) -> list:
    """Every static candidate of the registry for the declared static ``state``."""
    ctx = StaticContext(state, d_min_m, d_max_m, force_scale_n, both_directions)
    return [c for e in REGISTRY for c in e.static_candidates(ctx)]


def evidence_text(candidate_or_name, acts_on="relative", decision=None, diagnostics=None, static=None) -> str:
    """The evidence sentence(s) of an accepted effect, from its registry entry."""
    cand = candidate_or_name if isinstance(candidate_or_name, Candidate) else Candidate(candidate_or_name, "", ())
    ctx = EvidenceContext(decision, diagnostics or {}, static, acts_on, cand.name)
    parts = effect_of(cand).evidence(ctx)
    return ("; ".join(parts) + ".") if parts else ""


def report_parameters(name, params: dict, model_after, model_declared) -> dict:
    return effect_of(Candidate(name, "", ())).report_parameters(params, model_after, model_declared)
