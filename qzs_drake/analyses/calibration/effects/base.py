"""Parameters, candidates and the Effect base class of the registry (effects/__init__.py).

The vocabulary: effects a declared model may lack, and declared parameters that may be wrong.
Each is an element of the one model (docs/one_model.md): an effect *adds* an element of the
:class:`~qzs_drake.params.model.RigModel` (or a term of its mass sensor), a refit *re-estimates*
a declared element's parameter; the candidate names that element (``Candidate.element``, an
:class:`ElementRef`), and its parameters read and write it.

Each candidate is a ``Candidate`` of one or more ``Param``: a value in report units (the
key says the unit), how to read it from a RigModel and how to set it (a new model).
``kind`` is "effect" (reported under effects_added) or "refit" (a declared parameter
re-estimated, reported under parameters_refit).

Element names (the calibration's; ``params.calibrated_model`` reads the older files into
the same ones): ``stack`` / ``spring`` (the declared spring), ``nonlinear_stiffness``
(polynomial_spring beside a linear ``spring``), ``damper`` (viscous), ``friction``
(coulomb, F_c = mu m g), ``edge_friction`` (DIN EN 16984, on the ``stack``),
``quadratic_damping``, all between the mass and the base; ``ground_damper``,
``ground_friction``, ``ground_quadratic_damping`` between the mass and the ground; the
``sensor_delay`` and ``sensor_gain`` terms of ``mass_accelerometer``.

Every friction law shares one velocity scale v_s of its smoothed sgn (tanh(dD/dt / v_s)):
setting it sets every friction element's (seed 000 writes one sgn; the data of a rig see
one stick-slip transition, and two scales of two friction laws are not identifiable from
the same records).  A friction element the loop adds starts at the shared value.

The same stack parameters work on a RigModel and on a static test's state
(``static_fit.StaticState``, which has the same ``element`` / ``with_element``): the
dynamic and the static fits share them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from qzs_drake.analyses.calibration.model_forces import ABSOLUTE, MASS_SENSOR, RELATIVE, sensor_delay_s, sensor_gain
from qzs_drake.elements.registry import make_element
from qzs_drake.elements.sensor_delay import SensorDelay
from qzs_drake.elements.sensor_gain import SensorGain

FRICTION_TYPES = ("coulomb", "edge_friction")  # the laws that share the smoothed sgn's v_s


@dataclass(frozen=True)
class ElementRef:
    """The element a candidate adds or refits: its ``type``, ``name`` and nodes ``between``
    (a sensor term: ``type`` the term's, ``name`` the sensor's, no nodes)."""

    type: str
    name: str
    between: tuple = ()

    def as_dict(self) -> dict:
        out = {"type": self.type, "name": self.name}
        if self.between:
            out["between"] = list(self.between)
        return out


STACK = ElementRef("disk_stack", "stack", RELATIVE)
SPRING = ElementRef("linear_spring", "spring", RELATIVE)
NONLINEAR = ElementRef("polynomial_spring", "nonlinear_stiffness", RELATIVE)
DAMPER = ElementRef("viscous", "damper", RELATIVE)
FRICTION = ElementRef("coulomb", "friction", RELATIVE)
EDGE_FRICTION = ElementRef("edge_friction", "edge_friction", RELATIVE)
QUADRATIC = ElementRef("quadratic_damping", "quadratic_damping", RELATIVE)
GROUND_DAMPER = ElementRef("viscous", "ground_damper", ABSOLUTE)
GROUND_FRICTION = ElementRef("coulomb", "ground_friction", ABSOLUTE)
GROUND_QUADRATIC = ElementRef("quadratic_damping", "ground_quadratic_damping", ABSOLUTE)
DELAY = ElementRef("sensor_delay", MASS_SENSOR)
GAIN = ElementRef("sensor_gain", MASS_SENSOR)
MASS_BODY = ElementRef("body", "mass")


@dataclass(frozen=True)
class Param:
    """One parameter in report units.  ``get(model)``/``set(model, value)``; bounds; FD step;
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
    element: ElementRef | None = None  # what it adds or refits (None: the static model only)

    @property
    def key(self) -> str:
        """Unique among the candidates: the name, with "(absolute)" for a ground-fixed one."""
        return self.name if self.acts_on == "relative" else f"{self.name} (absolute)"

    def values(self, model) -> list:
        return [p.get(model) for p in self.params]

    def apply(self, model, values):
        for p, v in zip(self.params, values):
            model = p.set(model, float(v))
        return model

    def signature_spec(self, model):
        """(model moved by one step of the first parameter, step) for signature regression."""
        p = self.params[0]
        v = p.get(model)
        step = p.step if v + p.step <= p.upper else -p.step
        return p.set(model, v + step), step


# ------------------------------------------------------------------ reading and writing elements
#: per element type, "its force is zero": the loop removes an element it added once it is inert
_INERT = {"viscous": lambda p: p["c_n_s_per_m"] == 0.0,
          "coulomb": lambda p: p["friction_force_n"] == 0.0,
          "edge_friction": lambda p: p["friction_coefficient"] == 0.0,
          "quadratic_damping": lambda p: p["c2_n_s2_per_m2"] == 0.0,
          "polynomial_spring": lambda p: p["stiffness_n_per_m"] == 0.0 and p["k2_n_per_m2"] == 0.0
          and p["k3_n_per_m3"] == 0.0}


def element_value(model, name: str, parameter: str, default: float = 0.0) -> float:
    """Element ``name``'s parameter (SI), or ``default`` when the model has no such element."""
    e = model.elements_by_name().get(name)
    return default if e is None else e.value(parameter)


def shared_velocity_scale_m_s(model, default_m_s: float) -> float:
    """The v_s every friction law shares: the first friction element's, or ``default_m_s`` (the
    declared one) when the model has none yet."""
    for e in model.elements:
        if e.TYPE in FRICTION_TYPES:
            return e.value("velocity_scale_m_s")
    return default_m_s


def with_velocity_scale(model, velocity_scale_m_s: float):
    """Every friction element's v_s set to ``velocity_scale_m_s`` (m/s)."""
    for e in model.elements:
        if e.TYPE in FRICTION_TYPES and e.value("velocity_scale_m_s") != velocity_scale_m_s:
            model = model.with_element(e.with_values(velocity_scale_m_s=velocity_scale_m_s))
    return model


def with_element_value(model, ref: ElementRef, parameter: str, value: float, keep=(), **new_values):
    """``model`` with element ``ref.name``'s ``parameter`` (SI) set to ``value``.

    Absent, the element is added (type ``ref.type`` between ``ref.between``, its other values
    and options from ``new_values``) unless the value leaves it inert; an element that
    becomes inert (zero force) is removed unless it is in ``keep`` (the declared ones), so
    a model the loop puts back to a candidate's null value is the model it started from.
    """
    e = model.elements_by_name().get(ref.name)
    if e is None:
        e = make_element(ref.type, ref.name, ref.between, **{**new_values, parameter: value})
    else:
        e = e.with_values(**{parameter: value})
    inert = _INERT.get(e.TYPE)
    if inert is not None and inert(e.p) and ref.name not in keep:
        return model.without_element(ref.name) if ref.name in model.elements_by_name() else model
    return model.with_element(e)


# ------------------------------------------------------------------ the declared spring (RigModel or StaticState)
def _stack_disks(model):
    return model.element(STACK.name).stack.disks


def _with_disk_values(model, values: dict):
    return model.with_element(model.element(STACK.name).with_values(**values))


def _mean_cone_height_mm(model):
    disks = _stack_disks(model)
    return 1e3 * sum(d.cone_height_m for d in disks) / len(disks)


def _set_cone_height_mm(model, value):
    disks = _stack_disks(model)
    shift = value * 1e-3 - _mean_cone_height_mm(model) * 1e-3
    return _with_disk_values(model, {f"disk{i + 1}_cone_height_m": d.cone_height_m + shift
                                     for i, d in enumerate(disks)})


def _mean_modulus_gpa(model):
    disks = _stack_disks(model)
    return 1e-9 * sum(d.youngs_modulus_pa for d in disks) / len(disks)


def _set_modulus_gpa(model, value):
    disks = _stack_disks(model)
    scale = value / _mean_modulus_gpa(model)
    return _with_disk_values(model, {f"disk{i + 1}_youngs_modulus_pa": d.youngs_modulus_pa * scale
                                     for i, d in enumerate(disks)})


def _last_disk_height_mm(model):
    return _stack_disks(model)[-1].cone_height_m * 1e3


def _set_last_disk_height(model, value):
    return _with_disk_values(model, {f"disk{len(_stack_disks(model))}_cone_height_m": value * 1e-3})


def _all_disks_candidate(key, getter, setter, lower, upper, step, span, what):
    """A factory: candidate(declared) refitting one parameter of every disk of ``stack``, scanned +-span."""
    return lambda declared: Candidate(key, "refit", (Param(key, getter, setter, lower, upper, step=step, scan=(
        (1 - span) * getter(declared), (1 + span) * getter(declared))),), f"declared {what} of every disk re-estimated",
        element=STACK)


cone_height_candidate = _all_disks_candidate("cone_height_mm", _mean_cone_height_mm, _set_cone_height_mm, 0.05, 10.0,
                                             0.002, 0.2, "cone height h0")
modulus_candidate = _all_disks_candidate("youngs_modulus_gpa", _mean_modulus_gpa, _set_modulus_gpa, 20.0, 400.0,
                                         1.0, 0.3, "Young's modulus E")


def mismatch_candidate(declared) -> Candidate:
    n = len(_stack_disks(declared))
    hn = _last_disk_height_mm(declared)
    return Candidate("spring_mismatch", "effect",
                     (Param(f"disk{n}_cone_height_mm", _last_disk_height_mm, _set_last_disk_height, 0.05, 10.0,
                            step=0.002, scan=(0.8 * hn, 1.2 * hn)),),
                     "one disk's cone height differs from the others (disk-to-disk variation; in a "
                     "series stack the order is not identifiable: reported on the bottom disk)", element=STACK)


# ------------------------------------------------------------------ friction (dynamic model)
def velocity_scale_param(velocity_scale_m_s: float = 0.04, declared_m_s: float = 1e-3) -> Param:
    """v_s of the smoothed sgn, tanh(dD/dt / v_s), in mm/s, of every friction element.  Part of
    every friction effect: while the rig sticks, the smoothed law behaves like a stiff dashpot
    F_c / v_s, so the data (not a default) must set it.  It is kept below a quarter of the
    typical relative velocity amplitude ``velocity_scale_m_s``: the law then saturates over most
    of a cycle (it is friction), and cannot stand in for viscous damping (tanh(v/v_s) ~ v/v_s).
    ``declared_m_s``: the value read while the model has no friction element yet."""
    top = max(0.25 * velocity_scale_m_s * 1e3, 0.05)
    return Param("velocity_scale_mm_s", lambda s: shared_velocity_scale_m_s(s, declared_m_s) * 1e3,
                 lambda s, v: with_velocity_scale(s, min(max(v, 0.02), top) * 1e-3), 0.02, top, step=0.02)


def mu_param(declared_m_s: float = 1e-3, keep=()) -> Param:
    """mu of the relative Coulomb element ``friction``: F_c = mu m g (seed 000 Fig. 5), with the
    model's own mass (a mass change moves F_c with it: mass_param)."""
    def get(s):
        return element_value(s, FRICTION.name, "friction_force_n") / (s.mass_kg * s.gravity_m_s2)

    def set_(s, v):
        return with_element_value(s, FRICTION, "friction_force_n", max(v, 0.0) * s.mass_kg * s.gravity_m_s2, keep,
                                  velocity_scale_m_s=shared_velocity_scale_m_s(s, declared_m_s))

    return Param("mu", get, set_, 0.0, 1.0, step=1e-3, scan=(0.0, 0.08))


def coulomb_candidate(velocity_scale_m_s: float = 0.04, declared_m_s: float = 1e-3, keep=()) -> Candidate:
    return Candidate("coulomb_friction", "effect", (mu_param(declared_m_s, keep),
                                                    velocity_scale_param(velocity_scale_m_s, declared_m_s)),
                     "Coulomb friction F = mu m g tanh(dD/dt / v_s) (seed 000 Fig. 5)", signature="friction",
                     element=FRICTION)


def edge_friction_candidate(velocity_scale_m_s: float = 0.04, declared_m_s: float = 1e-3, keep=()) -> Candidate:
    """DIN EN 16984 friction in the disks: the ``edge_friction`` element on the ``stack``'s force."""
    def set_w(s, v):
        return with_element_value(s, EDGE_FRICTION, "friction_coefficient", min(max(v, 0.0), 0.5), keep,
                                  spring=STACK.name, velocity_scale_m_s=shared_velocity_scale_m_s(s, declared_m_s))

    w = Param("w", lambda s: element_value(s, EDGE_FRICTION.name, "friction_coefficient"), set_w, 0.0, 0.5,
              step=1e-3, scan=(0.0, 0.08))
    return Candidate("spring_edge_friction", "effect", (w, velocity_scale_param(velocity_scale_m_s, declared_m_s)),
                     "friction in the disks (DIN EN 16984): F/(1 - w) loading, F/(1 + w) unloading, "
                     "sgn smoothed as tanh(dD/dt / v_s)", element=EDGE_FRICTION)


# ------------------------------------------------------------------ sensor terms
def delay_param(upper_s: float) -> Param:
    return Param("delay_ms", lambda s: sensor_delay_s(s) * 1e3,
                 lambda s, v: s.with_sensor_term(MASS_SENSOR, SensorDelay({"delay_s": max(v, 0.0) * 1e-3})),
                 0.0, upper_s * 1e3, step=0.05, scan=(0.0, upper_s * 1e3))


def gain_param() -> Param:
    return Param("gain", sensor_gain, lambda s, v: s.with_sensor_term(MASS_SENSOR, SensorGain({"gain": v})),
                 0.5, 2.0, step=1e-3, scan=(0.8, 1.25))


def mass_param(m0: float) -> Param:
    """The mass offset (kg) from the declared mass m0: the body's mass; the relative Coulomb
    friction keeps its mu (F_c = mu m g moves with the mass)."""
    def set_(s, v):
        m_new, m_old = m0 + v, s.mass_kg
        out = s.with_body_mass("mass", m_new)
        if FRICTION.name in s.elements_by_name() and m_new != m_old:
            f = s.element(FRICTION.name)
            out = out.with_element(f.with_values(friction_force_n=f.value("friction_force_n") * m_new / m_old))
        return out

    return Param("mass_offset_kg", lambda s: s.mass_kg - m0, set_, -0.5 * m0, m0, step=0.002 * m0,
                 scan=(-0.25 * m0, 0.25 * m0))


# ------------------------------------------------------------------ registry
@dataclass(frozen=True)
class DynamicContext:
    """What an effect needs to propose its dynamic candidates."""

    declared: object  # the declared RigModel
    damping_model: str  # declared_damping.model
    velocity_scale_m_s: float  # typical relative velocity amplitude of the runs
    c_ref_n_s_per_m: float  # a damping scale (the declared c, or 2 zeta sqrt(k m) at zeta 0.02)
    include_geometry: bool = True
    include_edge_friction: bool = True
    declared_velocity_scale_m_s: float = 1e-3  # the smoothed sgn's v_s meta.json declares (or its default)

    @property
    def keep(self) -> frozenset:
        """The declared elements: never removed when a refit takes them to zero."""
        return frozenset(e.name for e in self.declared.elements)

    @property
    def has_stack(self) -> bool:
        return bool(self.declared.elements_of_type("disk_stack"))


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
    ``elements``: the elements (:class:`ElementRef`) it adds or refits, by ``acts_on`` (or by
    the declared spring it works on; ``{}``: the static model only).
    """

    name = ""
    kind = "effect"
    vocabulary = "contract"
    velocity_dependent = False
    elements: dict = {}
    description = ""

    @property
    def system(self) -> str:
        """How it enters the Drake model, in words (the element it adds or refits)."""
        if not self.elements:
            return "static model only (no element of the dynamic model)"
        return " / ".join(f"{ref.type} {ref.name!r}" + (f" ({acts_on})" if self.velocity_dependent else "")
                          for acts_on, ref in self.elements.items())

    def dynamic_candidates(self, ctx: DynamicContext) -> list:
        return []

    def static_candidates(self, ctx: StaticContext) -> list:
        return []

    def report_parameters(self, params: dict, model_after, model_declared) -> dict:
        return dict(params)

    def evidence(self, ctx: EvidenceContext) -> list:
        """Sentences (no final full stop) on the residual signature that pointed here."""
        return []
