"""The vocabulary: effects a declared model may lack, and declared parameters that may be wrong.

Names from ../shared/spec/measurement-format.md (``coulomb_friction``,
``spring_edge_friction``, ``quadratic_damping``, ``mass_offset``, ``spring_mismatch``,
``sensor_delay``) plus two this project adds (documented in the README):

* ``viscous_damping`` -- viscous damping when the declared model has none (declared
  ``coulomb``);
* ``bottoming_contact`` -- the stiff end stop where the disks bottom out against each
  other or the seats (static tests only: F_c = k_c max(0, D - D_c)^2, a contact
  stiffening that grows with penetration).

Each candidate is a ``Candidate`` of one or more ``Param``: a value in report units (the
key says the unit), how to read it from a ModelSpec and how to set it.  ``kind`` is
"effect" (reported under effects_added) or "refit" (a declared parameter re-estimated,
reported under parameters_refit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from qzs_drake.analyses.calibration.model import ModelSpec  # noqa: F401  (the specs these act on)
from qzs_drake.analyses.calibration.physics_checks import DELAY_MAX_S
from qzs_drake.physics.disk_stack import DiskStack

VOCABULARY = ("coulomb_friction", "spring_edge_friction", "quadratic_damping", "mass_offset",
              "spring_mismatch", "sensor_delay")
ADDED_NAMES = ("viscous_damping", "bottoming_contact")


@dataclass(frozen=True)
class Param:
    """One parameter in report units.  ``get(spec)``/``set(spec, value)``; bounds; FD step;
    ``scan``: the (low, high) range searched on a grid before a local fit (the
    equation-error landscape of some parameters, e.g. a mass that moves the operating
    point across the flat of the stack, has more than one valley)."""

    key: str
    get: object = field(repr=False)
    set: object = field(repr=False)
    lower: float = -math.inf
    upper: float = math.inf
    step: float = 1e-3
    scan: tuple = ()


@dataclass(frozen=True)
class Candidate:
    name: str
    kind: str  # "effect" | "refit"
    params: tuple
    description: str = ""
    signature: str = ""  # physics check on acceptance: "delay", "friction" or "" (physics_checks)
    acts_on: str = "relative"  # velocity-dependent forces: "relative" (stack) or "absolute" (ground)

    @property
    def key(self) -> str:
        """Unique among the candidates: the name, with "(absolute)" for a ground-fixed one."""
        return self.name if self.acts_on == "relative" else f"{self.name} (absolute)"

    def values(self, spec: ModelSpec) -> list:
        return [p.get(spec) for p in self.params]

    def apply(self, spec: ModelSpec, values) -> ModelSpec:
        for p, v in zip(self.params, values):
            spec = p.set(spec, float(v))
        return spec

    def signature_spec(self, spec: ModelSpec):
        """(spec moved by one step of the first parameter, step) for signature regression."""
        p = self.params[0]
        v = p.get(spec)
        step = p.step if v + p.step <= p.upper else -p.step
        return p.set(spec, v + step), step


def _with_disks(spec, change):
    disks = [change(i, d) for i, d in enumerate(spec.stack.disks)]
    return spec.with_(stack=DiskStack(disks))


def _mean_cone_height_mm(spec):
    return 1e3 * sum(d.cone_height_m for d in spec.stack.disks) / len(spec.stack.disks)


def _set_cone_height_mm(spec, value):
    shift = value * 1e-3 - _mean_cone_height_mm(spec) * 1e-3
    return _with_disks(spec, lambda i, d: d.with_changes(cone_height_m=d.cone_height_m + shift))


def _mean_modulus_gpa(spec):
    return 1e-9 * sum(d.youngs_modulus_pa for d in spec.stack.disks) / len(spec.stack.disks)


def _set_modulus_gpa(spec, value):
    scale = value / _mean_modulus_gpa(spec)
    return _with_disks(spec, lambda i, d: d.with_changes(youngs_modulus_pa=d.youngs_modulus_pa * scale))


def _set_last_disk_height(spec, value):
    n = len(spec.stack.disks)
    return _with_disks(spec, lambda i, d: d.with_changes(cone_height_m=value * 1e-3) if i == n - 1 else d)


# Stack candidates work on anything with a ``stack`` and ``with_(...)`` (a ModelSpec, or
# static_fit.StaticState): the dynamic and the static fits share them.
def _all_disks_candidate(key, getter, setter, lower, upper, step, span, what):
    """A factory: candidate(declared) refitting one parameter of every disk, scanned +-span."""
    return lambda declared: Candidate(key, "refit", (Param(key, getter, setter, lower, upper, step=step, scan=(
        (1 - span) * getter(declared), (1 + span) * getter(declared))),), f"declared {what} of every disk re-estimated")


cone_height_candidate = _all_disks_candidate("cone_height_mm", _mean_cone_height_mm, _set_cone_height_mm, 0.05, 10.0,
                                             0.002, 0.2, "cone height h0")
modulus_candidate = _all_disks_candidate("youngs_modulus_gpa", _mean_modulus_gpa, _set_modulus_gpa, 20.0, 400.0,
                                         1.0, 0.3, "Young's modulus E")


def mismatch_candidate(declared) -> Candidate:
    n = len(declared.stack.disks)
    hn = declared.stack.disks[-1].cone_height_m * 1e3
    return Candidate("spring_mismatch", "effect",
                     (Param(f"disk{n}_cone_height_mm", lambda s: s.stack.disks[-1].cone_height_m * 1e3,
                            _set_last_disk_height, 0.05, 10.0, step=0.002, scan=(0.8 * hn, 1.2 * hn)),),
                     "one disk's cone height differs from the others (disk-to-disk variation; in a "
                     "series stack the order is not identifiable: reported on the bottom disk)")


def velocity_scale_param(velocity_scale_m_s: float = 0.04) -> Param:
    """v_s of the smoothed sgn, tanh(dD/dt / v_s), in mm/s.  Part of every friction effect:
    while the rig sticks, the smoothed law behaves like a stiff dashpot F_c / v_s, so the
    data (not a default) must set it.  It is kept below a quarter of the typical relative
    velocity amplitude ``velocity_scale_m_s``: the law then saturates over most of a cycle
    (it is friction), and cannot stand in for viscous damping (tanh(v/v_s) ~ v/v_s)."""
    top = max(0.25 * velocity_scale_m_s * 1e3, 0.05)
    return Param("velocity_scale_mm_s", lambda s: s.velocity_scale_m_s * 1e3,
                 lambda s, v: s.with_(velocity_scale_m_s=min(max(v, 0.02), top) * 1e-3), 0.02, top, step=0.02)


def mu_param() -> Param:
    return Param("mu", lambda s: s.mu, lambda s, v: s.with_(mu=max(v, 0.0)), 0.0, 1.0, step=1e-3, scan=(0.0, 0.08))


def coulomb_candidate(velocity_scale_m_s: float = 0.04) -> Candidate:
    return Candidate("coulomb_friction", "effect", (mu_param(), velocity_scale_param(velocity_scale_m_s)),
                     "Coulomb friction F = mu m g tanh(dD/dt / v_s) (seed 000 Fig. 5)", signature="friction")


def edge_friction_candidate(static_only: bool = False, velocity_scale_m_s: float = 0.04) -> Candidate:
    """``static_only``: w alone (a quasi-static test has no velocity to set v_s)."""
    w = Param("w", lambda s: s.edge_friction, lambda s, v: s.with_(edge_friction=min(max(v, 0.0), 0.5)),
              0.0, 0.5, step=1e-3, scan=(0.0, 0.08))
    return Candidate("spring_edge_friction", "effect",
                     (w,) if static_only else (w, velocity_scale_param(velocity_scale_m_s)),
                     "friction in the disks (DIN EN 16984): F/(1 - w) loading, F/(1 + w) unloading, "
                     "sgn smoothed as tanh(dD/dt / v_s)")


def absolute_candidates(declared, velocity_scale_m_s: float, c_ref: float) -> list:
    """Viscous, Coulomb and quadratic damping between the mass and the ground (acts_on
    absolute: on the mass velocity, systems.absolute_damper).  The Coulomb force is in N
    (a guide's friction does not scale with the mass)."""
    load = declared.mass_kg * declared.gravity_m_s2
    c2_step = 0.02 * c_ref / max(velocity_scale_m_s, 1e-6)
    return [
        Candidate("viscous_damping", "effect",
                  (Param("c_abs_n_s_per_mm", lambda s: s.c_abs_n_s_per_m * 1e-3,
                         lambda s, v: s.with_(c_abs_n_s_per_m=max(v, 0.0) * 1e3), 0.0, 1e3, step=0.02 * c_ref * 1e-3,
                         scan=(0.0, 6.0 * c_ref * 1e-3)),),
                  "viscous damping between the mass and the ground (air, a bearing): c_a v", acts_on="absolute"),
        Candidate("coulomb_friction", "effect",
                  (Param("force_n", lambda s: s.friction_abs_n, lambda s, v: s.with_(friction_abs_n=max(v, 0.0)),
                         0.0, 2.0 * load, step=1e-3 * load, scan=(0.0, 0.1 * load)),
                   velocity_scale_param(velocity_scale_m_s)),
                  "dry friction between the mass and the ground (a guide, a wall): F_a tanh(v / v_s) against the "
                  "mass velocity", acts_on="absolute"),
        Candidate("quadratic_damping", "effect",
                  (Param("c2_abs_n_s2_per_m2", lambda s: s.c2_abs_n_s2_per_m2,
                         lambda s, v: s.with_(c2_abs_n_s2_per_m2=max(v, 0.0)), 0.0, math.inf, step=c2_step,
                         scan=(0.0, 400.0 * c2_step)),),
                  "velocity-squared drag on the mass (air): c2_a v |v|", acts_on="absolute"),
    ]


def candidates_for(declared: ModelSpec, declared_damping_model: str, velocity_scale_m_s: float,
                   include_geometry: bool = True, include_edge_friction: bool = True) -> list:
    """Every candidate for a dynamic calibration of ``declared``.

    ``velocity_scale_m_s``: typical relative velocity amplitude of the runs (m/s), for
    the scale of the quadratic coefficient's step.  ``include_geometry``: stack/spring
    refits and spring_mismatch (False when a static test has settled the stack);
    ``include_edge_friction``: False when a static test shows no loading/unloading split.
    """
    m = declared.mass_kg
    c_ref = max(declared.c_n_s_per_m, 2.0 * 0.02 * math.sqrt(m * max(declared.tangent_stiffness_n_per_m(
        declared.static_deflection_m()), 1.0)))
    out = []
    c_param = Param("c_n_s_per_mm", lambda s: s.c_n_s_per_m * 1e-3,
                    lambda s, v: s.with_(c_n_s_per_m=max(v, 0.0) * 1e3), 0.0, 1e3, step=0.02 * c_ref * 1e-3,
                    scan=(0.0, 6.0 * c_ref * 1e-3))
    if declared_damping_model in ("viscous", "viscous+coulomb"):
        out.append(Candidate("c_n_s_per_mm", "refit", (c_param,), "declared viscous c re-estimated"))
    else:
        out.append(Candidate("viscous_damping", "effect", (c_param,), "viscous damping the declared model lacks"))
    if declared_damping_model in ("coulomb", "viscous+coulomb"):
        out.append(Candidate("mu", "refit", (mu_param(),), "declared Coulomb mu re-estimated"))
    else:
        out.append(coulomb_candidate(velocity_scale_m_s))
    if declared.stack is not None and include_edge_friction:
        out.append(edge_friction_candidate(velocity_scale_m_s=velocity_scale_m_s))
    c2_step = 0.02 * c_ref / max(velocity_scale_m_s, 1e-6)
    out.append(Candidate("quadratic_damping", "effect",
                         (Param("c2_n_s2_per_m2", lambda s: s.c2_n_s2_per_m2,
                                lambda s, v: s.with_(c2_n_s2_per_m2=max(v, 0.0)), 0.0, math.inf, step=c2_step,
                                scan=(0.0, 400.0 * c2_step)),),
                         "velocity-squared damping c2 dD/dt |dD/dt|"))
    if declared.stack is not None:
        m0 = declared.mass_kg
        out.append(Candidate("mass_offset", "effect",
                             (Param("mass_offset_kg", lambda s, m0=m0: s.mass_kg - m0,
                                    lambda s, v, m0=m0: s.with_(mass_kg=m0 + v), -0.5 * m0, m0, step=0.002 * m0,
                                    scan=(-0.25 * m0, 0.25 * m0)),),
                             "undeclared mass on the stack (changes the operating point and the inertia)"))
    if include_geometry:
        if declared.stack is not None:
            out += [cone_height_candidate(declared), modulus_candidate(declared)]
            if len(declared.stack.disks) > 1:
                out.append(mismatch_candidate(declared))
        else:
            out.append(Candidate("k_n_per_mm", "refit",
                                 (Param("k_n_per_mm", lambda s: s.linear_stiffness_n_per_m * 1e-3,
                                        lambda s, v: s.with_(linear_stiffness_n_per_m=max(v, 1e-6) * 1e3),
                                        1e-6, 1e6, step=0.002 * declared.linear_stiffness_n_per_m * 1e-3,
                                        scan=(0.7e-3 * declared.linear_stiffness_n_per_m,
                                              1.3e-3 * declared.linear_stiffness_n_per_m)),),
                                 "declared spring stiffness re-estimated"))
    out += absolute_candidates(declared, velocity_scale_m_s, c_ref)
    out.append(Candidate("sensor_gain", "effect",
                         (Param("gain", lambda s: s.sensor_gain, lambda s, v: s.with_(sensor_gain=v), 0.5, 2.0,
                                step=1e-3, scan=(0.8, 1.25)),),
                         "the mass channel reads a constant factor off (a wrong sensitivity in the acquisition)"))
    out.append(Candidate("sensor_delay", "effect",
                         (Param("delay_ms", lambda s: s.delay_s * 1e3, lambda s, v: s.with_(delay_s=v * 1e-3),
                                0.0, DELAY_MAX_S * 1e3, step=0.05, scan=(0.0, DELAY_MAX_S * 1e3)),),
                         "time skew between the channels (mass channel late; physically bounded to "
                         f"[0, {DELAY_MAX_S * 1e3:g}] ms)", signature="delay"))
    return out
