"""Parameters, candidates and the Effect base class of the registry (effects/__init__.py).

The vocabulary: effects a declared model may lack, and declared parameters that may be wrong.

Each candidate is a ``Candidate`` of one or more ``Param``: a value in report units (the
key says the unit), how to read it from a ModelSpec and how to set it.  ``kind`` is
"effect" (reported under effects_added) or "refit" (a declared parameter re-estimated,
reported under parameters_refit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from qzs_drake.analyses.calibration.model import ModelSpec  # noqa: F401  (the specs these act on)
from qzs_drake.physics.disk_stack import DiskStack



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
    signature: str = ""  # physics check on acceptance: "delay", "gain", "friction", "resonance" or "" (physics_checks)
    acts_on: str = "relative"  # velocity-dependent forces: "relative" (stack) or "absolute" (ground)
    available: object = field(default=None, compare=False, repr=False)  # state -> bool: may it be tried now?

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


# ------------------------------------------------------------------ registry
@dataclass(frozen=True)
class DynamicContext:
    """What an effect needs to propose its dynamic candidates."""

    declared: object  # ModelSpec
    damping_model: str  # declared_damping.model
    velocity_scale_m_s: float  # typical relative velocity amplitude of the runs
    c_ref_n_s_per_m: float  # a damping scale (the declared c, or 2 zeta sqrt(k m) at zeta 0.02)
    include_geometry: bool = True
    include_edge_friction: bool = True


@dataclass(frozen=True)
class StaticContext:
    """What an effect needs to propose its static candidates."""

    state: object  # static_fit.StaticState (declared)
    d_min_m: float
    d_max_m: float
    force_scale_n: float
    both_directions: bool


@dataclass
class EvidenceContext:
    """What an effect's evidence text may cite."""

    decision: object = None  # selection.Decision (dynamic runs) or None
    diagnostics: dict = field(default_factory=dict)
    static: object = None  # static_fit.StaticFit or None
    acts_on: str = "relative"
    candidate_name: str = ""  # the candidate's own name (an Effect may propose several)


class Effect:
    """One effect of the vocabulary (or one declared parameter that may be wrong).

    ``name``: the report's name; ``kind``: "effect" (effects_added) or "refit"
    (parameters_refit); ``vocabulary``: "contract" or "project" (a name this project adds,
    documented in its README); ``velocity_dependent``: it has an ``acts_on``;
    ``system``: how it enters the Drake model.
    """

    name = ""
    kind = "effect"
    vocabulary = "contract"
    velocity_dependent = False
    system = ""
    description = ""

    def dynamic_candidates(self, ctx: DynamicContext) -> list:
        return []

    def static_candidates(self, ctx: StaticContext) -> list:
        return []

    def report_parameters(self, params: dict, spec_after, spec_declared) -> dict:
        return dict(params)

    def evidence(self, ctx: EvidenceContext) -> list:
        """Sentences (no final full stop) on the residual signature that pointed here."""
        return []
