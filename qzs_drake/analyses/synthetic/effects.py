"""The effects a synthetic measurement's TRUE model may hold beyond the declared one.

The truth is a :class:`~qzs_drake.params.model.RigModel`: the declared isolator
(:mod:`~qzs_drake.analyses.synthetic.declared`: body ``mass``, the spring ``stack`` or
``spring`` and the declared damping between ``mass`` and ``base``) changed by each effect.
One class per effect, found by name in :data:`EFFECTS` (``effect_from_dict``); no string
switches elsewhere.  The names are the measurement format's vocabulary
(../shared/spec/measurement-format.md), plus ``viscous_damping`` (an extra viscous term:
a declared c that is wrong) and ``hysteresis`` (a Bouc-Wen element):

========================  ================================================  ==============================
name                      parameters (units in the name)                    change of the RigModel
========================  ================================================  ==============================
``viscous_damping``       ``c_n_s_per_mm``, ``acts_on``                     adds a ``viscous`` element
``coulomb_friction``      ``force_n`` or ``mu``, ``velocity_scale_mm_s``,   adds a ``coulomb`` element
                          ``acts_on``
``quadratic_damping``     ``c2_n_s2_per_m2``, ``acts_on``                   adds a ``quadratic_damping``
``spring_edge_friction``  ``w``, ``velocity_scale_mm_s``                    adds an ``edge_friction``
                                                                            reading the spring's force
``hysteresis``            ``k_n_per_mm``, ``yield_displacement_mm``,        adds a ``bouc_wen`` element
                          ``alpha``, ``shape_fraction``, ``exponent``,
                          ``acts_on``
``mass_offset``           ``mass_kg`` (added to the declared mass)          the body ``mass``'s mass
``spring_mismatch``       ``disk`` (index, top first) and the TRUE values   that disk of element ``stack``
                          of any of meta.json's disk keys
``sensor_delay``          ``delay_s`` (the mass channel lags)               a ``sensor_delay`` term on
                                                                            every sensor of the mass
``sensor_gain``           ``channel`` ("base" or "mass"), ``gain``          a ``sensor_gain`` term on
                                                                            every sensor of that node
========================  ================================================  ==============================

Build one with :func:`make_effect` (``make_effect("coulomb_friction", force_n=1.0)``) or
:func:`effect_from_dict` (the JSON form ``{"effect": NAME, "parameters": {...}}``);
:func:`true_model` applies a list of them to the declared RigModel.

``acts_on``: "relative" (default: inside the isolator, the element between ``mass`` and
``base``, on dD/dt) or "absolute" (the element between ``mass`` and ``ground``, on the
mass's own motion), as in the format's Additions.  Coulomb ``mu`` means a friction force
mu * m_true * g (the mass after every ``mass_offset``).  The elements an effect adds are
named after it (``coulomb_friction``; ``coulomb_friction_2`` for a second one).

``hysteresis`` (Bouc 1967; Wen 1976; Ismail, Ikhouane & Rodellar 2009, Eqs. 1-2, as
:mod:`qzs_drake.elements.bouc_wen`): F = alpha k D + (1 - alpha) k z with one internal
state z, loaded steadily saturating at the ``yield_displacement_mm`` z_u, so the largest
hysteretic force is (1 - alpha) k z_u.  Parameters in file units: ``k_n_per_mm`` (k, N/mm,
required), ``yield_displacement_mm`` (z_u, mm, required), ``alpha`` (post- to pre-yield
stiffness ratio, default 0), ``shape_fraction`` (beta / (beta + gamma), default 0.5),
``exponent`` (n, 1-20, default 1), ``acts_on``.  At rest the hysteresis is relaxed (z = 0);
between ``mass`` and ``ground`` its elastic part alpha k D acts on the mass's position from
the unloaded configuration.

The static test (:mod:`~qzs_drake.analyses.synthetic.static_test`) sees the elements between
the mass and the base: friction at its sliding value (``quasi_static_force``), viscous and
quadratic damping nothing, the Bouc-Wen element along its loop (``hysteretic_path``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from qzs_drake.elements.base import NODE_GROUND
from qzs_drake.elements.disk_stack import DISK_FIELDS, SPRING_KEYS
from qzs_drake.elements.registry import make_element, sensor_term_class
from qzs_drake.params.loading import ParameterError, check_keys, number
from qzs_drake.params.model import RigModel

ACTS_ON = ("relative", "absolute")
CHANNELS = ("base", "mass")
BODY = "mass"
BASE = "base"


def acts_between(acts_on: str) -> tuple:
    """The nodes of an element acting on the ``"relative"`` (mass, base) or ``"absolute"``
    (mass, ground) motion."""
    return (BODY, BASE) if acts_on == "relative" else (BODY, NODE_GROUND)


def spring_of(model: RigModel):
    """The isolator's spring element (``disk_stack`` or ``linear_spring`` between mass and base)."""
    springs = [e for e in model.elements_between(BODY, BASE) if e.TYPE in ("disk_stack", "linear_spring")]
    if len(springs) != 1:
        raise ParameterError(f"model {model.name!r}: expected one spring between mass and base, got "
                             f"{[e.name for e in springs]}")
    return springs[0]


def unique_name(model: RigModel, base: str) -> str:
    """``base``, or ``base_2``, ``base_3``, ... when an element of the model has that name."""
    names = set(model.elements_by_name())
    if base not in names:
        return base
    i = 2
    while f"{base}_{i}" in names:
        i += 1
    return f"{base}_{i}"


@dataclass(frozen=True)
class Effect:
    """Base class: an effect with validated parameters (``PARAMETERS``: key -> bounds).

    Subclasses set ``NAME``, ``PARAMETERS`` = {key: (low, high, default or None,
    low_inclusive)} for numbers, and override ``change`` (the body's mass, the stack, the
    sensors: a new RigModel) and/or ``elements`` (the elements it adds, built after every
    ``change`` from the changed model).
    """

    parameters: dict = field(default_factory=dict)
    NAME: ClassVar[str] = ""
    PARAMETERS: ClassVar[dict] = {}
    CHOICES: ClassVar[dict] = {}  # key -> allowed strings, with the first as default
    REQUIRED: ClassVar[tuple] = ()  # keys that must be given

    @classmethod
    def from_parameters(cls, parameters: dict, where: str) -> "Effect":
        keys = tuple(cls.PARAMETERS) + tuple(cls.CHOICES)
        check_keys(parameters, where, optional=keys)
        values = {}
        for key, (low, high, default, low_inclusive) in cls.PARAMETERS.items():
            if key in parameters or default is not None:
                values[key] = number(parameters, key, where, low=low, high=high, default=default,
                                     low_inclusive=low_inclusive)
        missing = [key for key in cls.REQUIRED if key not in parameters]
        if missing:
            raise ParameterError(f"{where}: missing required key(s) {missing} of effect {cls.NAME!r}")
        for key, allowed in cls.CHOICES.items():
            value = parameters.get(key, allowed[0])
            if value not in allowed:
                raise ParameterError(f"{where}.{key}: must be one of {list(allowed)}, got {value!r}")
            values[key] = value
        effect = cls(values)
        effect.check(where)
        return effect

    def check(self, where: str) -> None:
        """Checks across parameters (e.g. exactly one of two keys)."""

    def change(self, model: RigModel, where: str) -> RigModel:
        """The model with this effect's change of mass, stack or sensors (default: none)."""
        return model

    def elements(self, model: RigModel, where: str) -> list:
        """The elements this effect adds to ``model`` (SI; default: none)."""
        return []

    def as_dict(self) -> dict:
        return {"effect": self.NAME, "parameters": dict(self.parameters)}


def _element(model, type_name, name, acts_on, where, **values):
    try:
        return make_element(type_name, unique_name(model, name), acts_between(acts_on), **values)
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None


class _OneParameterDamper(Effect):
    """An effect that adds one element of one parameter (SI = file value * ``SCALE``), acting on
    the relative or the absolute motion."""

    CHOICES = {"acts_on": ACTS_ON}
    SCALE: ClassVar[float] = 1.0
    ELEMENT: ClassVar[str] = ""
    ELEMENT_PARAMETER: ClassVar[str] = ""

    def elements(self, model, where):
        (key,) = self.REQUIRED
        value = self.parameters[key] * self.SCALE
        return [_element(model, self.ELEMENT, self.NAME, self.parameters["acts_on"], where,
                         **{self.ELEMENT_PARAMETER: value})]


class ViscousDamping(_OneParameterDamper):
    """Extra viscous damping, F = c dD/dt (seed 000 Fig. 5): the declared c is wrong."""

    NAME = "viscous_damping"
    PARAMETERS = {"c_n_s_per_mm": (0.0, 1e3, None, False)}
    REQUIRED = ("c_n_s_per_mm",)
    SCALE = 1e3  # N s/mm -> N s/m
    ELEMENT, ELEMENT_PARAMETER = "viscous", "c_n_s_per_m"


class CoulombFriction(Effect):
    """Coulomb friction F_c tanh(v / v_s) (seed 000 Fig. 5); F_c = ``force_n`` or mu m g."""

    NAME = "coulomb_friction"
    PARAMETERS = {"force_n": (0.0, 1e5, None, False), "mu": (0.0, 10.0, None, False),
                  "velocity_scale_mm_s": (0.0, 1e4, 1.0, False)}
    CHOICES = {"acts_on": ACTS_ON}

    def check(self, where):
        if ("force_n" in self.parameters) == ("mu" in self.parameters):
            raise ParameterError(f"{where}: give exactly one of 'force_n' (N) or 'mu' (force = mu m g)")

    def friction_force_n(self, model: RigModel) -> float:
        """F_c (N): ``force_n``, or mu m g with the model's (true) mass."""
        if "force_n" in self.parameters:
            return self.parameters["force_n"]
        return self.parameters["mu"] * model.mass_kg * model.gravity_m_s2

    def elements(self, model, where):
        return [_element(model, "coulomb", self.NAME, self.parameters["acts_on"], where,
                         friction_force_n=self.friction_force_n(model),
                         velocity_scale_m_s=self.parameters["velocity_scale_mm_s"] * 1e-3)]


class QuadraticDamping(_OneParameterDamper):
    """Velocity-squared damping, F = c2 v |v| (N; c2 in N s^2/m^2)."""

    NAME = "quadratic_damping"
    PARAMETERS = {"c2_n_s2_per_m2": (0.0, 1e7, None, False)}
    REQUIRED = ("c2_n_s2_per_m2",)
    ELEMENT, ELEMENT_PARAMETER = "quadratic_damping", "c2_n_s2_per_m2"


class SpringEdgeFriction(Effect):
    """Friction in the disks (DIN EN 16984): F/(1 - w) loading, F/(1 + w) unloading; an
    ``edge_friction`` element reading the force of the isolator's spring."""

    NAME = "spring_edge_friction"
    PARAMETERS = {"w": (0.0, 0.5, None, False), "velocity_scale_mm_s": (0.0, 1e4, 1.0, False)}
    REQUIRED = ("w",)

    def elements(self, model, where):
        return [_element(model, "edge_friction", self.NAME, "relative", where, spring=spring_of(model).name,
                         friction_coefficient=self.parameters["w"],
                         velocity_scale_m_s=self.parameters["velocity_scale_mm_s"] * 1e-3)]


class Hysteresis(Effect):
    """Bouc-Wen hysteresis (module docstring): a ``bouc_wen`` element, parameters in file units."""

    NAME = "hysteresis"
    PARAMETERS = {"k_n_per_mm": (0.0, 1e9, None, False), "yield_displacement_mm": (0.0, 1e4, None, False),
                  "alpha": (0.0, 1.0, 0.0, True), "shape_fraction": (0.0, 1.0, 0.5, True),
                  "exponent": (1.0, 20.0, 1.0, True)}
    CHOICES = {"acts_on": ACTS_ON}
    REQUIRED = ("k_n_per_mm", "yield_displacement_mm")

    def elements(self, model, where):
        p = self.parameters
        return [_element(model, "bouc_wen", self.NAME, p["acts_on"], where, stiffness_n_per_m=p["k_n_per_mm"] * 1e3,
                         alpha=p["alpha"], yield_displacement_m=p["yield_displacement_mm"] * 1e-3,
                         shape_fraction=p["shape_fraction"], exponent=p["exponent"])]


class MassOffset(Effect):
    """Undeclared mass: m_true = m_declared + ``mass_kg`` (may be negative; m_true > 0)."""

    NAME = "mass_offset"
    PARAMETERS = {"mass_kg": (-1e4, 1e4, None, False)}
    REQUIRED = ("mass_kg",)

    def change(self, model, where):
        mass = model.mass_kg + self.parameters["mass_kg"]
        if mass <= 0.0:
            raise ParameterError(f"{where}.mass_kg: the true mass {model.mass_kg:g} + "
                                 f"{self.parameters['mass_kg']:g} kg must be > 0")
        try:
            return model.with_body_mass(BODY, mass)
        except ParameterError as exc:
            raise ParameterError(f"{where}.mass_kg: {exc}") from None


class SpringMismatch(Effect):
    """One disk differs from nominal: ``disk`` (0-based, top first) and its TRUE values of
    any of the meta.json disk keys (``cone_height_mm``, ``thickness_mm``, ...)."""

    NAME = "spring_mismatch"
    PARAMETERS = {"disk": (0.0, 1e3, None, True),
                  "outer_diameter_mm": (0.0, 1e4, None, False), "inner_diameter_mm": (0.0, 1e4, None, False),
                  "thickness_mm": (0.0, 1e3, None, False), "cone_height_mm": (0.0, 1e3, None, False),
                  "youngs_modulus_gpa": (0.0, 1e3, None, False), "poisson_ratio": (0.0, 0.5, None, True)}

    def check(self, where):
        disk = self.parameters.get("disk")
        if disk is None or disk != int(disk):
            raise ParameterError(f"{where}.disk: an integer index >= 0 (top disk 0) is required, got {disk!r}")
        self.parameters["disk"] = int(disk)
        if not any(k in self.parameters for k in SPRING_KEYS):
            raise ParameterError(f"{where}: give at least one true disk value of {list(SPRING_KEYS)}")

    def change(self, model, where):
        spring = spring_of(model)
        if spring.TYPE != "disk_stack":
            raise ParameterError(f"{where}: spring_mismatch needs a disk stack; the declared model is a linear spring")
        i = int(self.parameters["disk"])
        if i >= spring.n_disks:
            raise ParameterError(f"{where}.disk: must be < {spring.n_disks} (the stack's disks), got {i}")
        values = {f"disk{i + 1}_{suffix}": self.parameters[key] * scale
                  for suffix, _, key, scale in DISK_FIELDS if key in self.parameters}
        try:
            return model.with_element(spring.with_values(**values))
        except ParameterError as exc:
            raise ParameterError(f"{where}: {exc}") from None


class _SensorTermEffect(Effect):
    """An effect that puts a sensor term on every sensor of one node."""

    TERM: ClassVar[str] = ""

    def node(self) -> str:
        raise NotImplementedError

    def term_values(self, sensor) -> dict:
        raise NotImplementedError

    def change(self, model, where):
        node = self.node()
        sensors = [s for s in model.sensors if s.node == node]
        if not sensors:
            raise ParameterError(f"{where}: effect {self.NAME!r} acts on the sensors of {node!r}, and the model has "
                                 f"none (sensors: {[s.name for s in model.sensors]})")
        term_class = sensor_term_class(self.TERM)
        for sensor in sensors:
            try:
                term = term_class(self.term_values(sensor), f"{where} (sensor {sensor.name!r})")
            except ParameterError as exc:
                raise ParameterError(f"{where}: {exc}") from None
            model = model.with_sensor_term(sensor.name, term)
        return model


class SensorDelay(_SensorTermEffect):
    """A time skew: the mass channel reads the motion ``delay_s`` late (s, 0 <= delay < 0.1)."""

    NAME = "sensor_delay"
    PARAMETERS = {"delay_s": (0.0, 0.1, None, True)}
    REQUIRED = ("delay_s",)
    TERM = "sensor_delay"

    def node(self):
        return BODY

    def term_values(self, sensor):
        return {"delay_s": sensor.delay_s + self.parameters["delay_s"]}


class SensorGain(_SensorTermEffect):
    """One channel reads a constant factor off: reading = ``gain`` * truth (0.1 < gain <= 10)."""

    NAME = "sensor_gain"
    PARAMETERS = {"gain": (0.1, 10.0, None, False)}
    CHOICES = {"channel": CHANNELS}
    REQUIRED = ("gain",)
    TERM = "sensor_gain"

    def node(self):
        return BODY if self.parameters["channel"] == "mass" else BASE

    def term_values(self, sensor):
        return {"gain": sensor.gain * self.parameters["gain"]}


#: Every effect by name.
EFFECTS = {cls.NAME: cls for cls in (ViscousDamping, CoulombFriction, QuadraticDamping, SpringEdgeFriction,
                                     MassOffset, SpringMismatch, SensorDelay, SensorGain, Hysteresis)}


def make_effect(name: str, **parameters) -> Effect:
    """The effect ``name`` with ``parameters`` (units in their names), checked.

    Parameters
    ----------
    name : str
        A key of :data:`EFFECTS`.
    **parameters
        The effect's parameters (module docstring); defaults filled in.

    Returns
    -------
    Effect

    Raises
    ------
    qzs_drake.errors.InputError
        An unknown name or key, or a value out of its bound (the message names both).

    Examples
    --------
    >>> make_effect("coulomb_friction", force_n=1.0).as_dict()
    {'effect': 'coulomb_friction', 'parameters': {'force_n': 1.0, 'velocity_scale_mm_s': 1.0, 'acts_on': 'relative'}}
    >>> make_effect("spring_edge_friction", w=0.7)
    Traceback (most recent call last):
    ...
    qzs_drake.checks.ParameterError: spring_edge_friction.parameters.w: must be <= 0.5, got 0.7
    >>> make_effect("hysteresis", k_n_per_mm=20.0, yield_displacement_mm=0.05).as_dict()["parameters"]
    {'k_n_per_mm': 20.0, 'yield_displacement_mm': 0.05, 'alpha': 0.0, 'shape_fraction': 0.5, 'exponent': 1.0, \
'acts_on': 'relative'}
    """
    return effect_from_dict({"effect": name, "parameters": parameters}, name)


def effect_from_dict(obj, where: str) -> Effect:
    """``{"effect": NAME, "parameters": {...}}`` -> the Effect; InputError naming key and bound."""
    check_keys(obj, where, required=("effect",), optional=("parameters",))
    name = obj["effect"]
    if name not in EFFECTS:
        raise ParameterError(f"{where}.effect: unknown effect {name!r}; known effects are {sorted(EFFECTS)}")
    return EFFECTS[name].from_parameters(obj.get("parameters", {}), f"{where}.parameters")


def true_model(declared: RigModel, effects, where: str = "effects") -> RigModel:
    """The declared RigModel with ``effects`` applied: every ``change`` first (mass, stack,
    sensors), then the elements of each effect, in order, built from the changed model (so a
    Coulomb ``mu`` takes the true mass)."""
    model = declared
    for i, effect in enumerate(effects):
        model = effect.change(model, f"{where}[{i}].parameters")
    for i, effect in enumerate(effects):
        for element in effect.elements(model, f"{where}[{i}].parameters"):
            model = model.with_element(element)
    return model
