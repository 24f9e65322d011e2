"""The effects a synthetic measurement's TRUE model may hold beyond the declared one.

One class per effect, found by name in :data:`EFFECTS` (``effect_from_dict``); no string
switches elsewhere.  The names are the measurement format's vocabulary
(../shared/spec/measurement-format.md), plus ``viscous_damping`` (an extra viscous term:
a declared c that is wrong).  Every effect is realised by a system the project already
has, so the truth shares the project's physics:

========================  ================================================  ======================
name                      parameters (units in the name)                    realised by
========================  ================================================  ======================
``viscous_damping``       ``c_n_s_per_mm``, ``acts_on``                     ``ViscousDamper``
``coulomb_friction``      ``force_n`` or ``mu``, ``velocity_scale_mm_s``,   ``CoulombDamper``
                          ``acts_on``
``quadratic_damping``     ``c2_n_s2_per_m2``, ``acts_on``                   ``QuadraticDamper``
``spring_edge_friction``  ``w``, ``velocity_scale_mm_s``                    ``SpringEdgeFriction``
``mass_offset``           ``mass_kg`` (added to the declared mass)          the plant's mass
``spring_mismatch``       ``disk`` (index, top first) and the TRUE values   the plant's stack
                          of any of meta.json's disk keys
``sensor_delay``          ``delay_s`` (the mass channel lags)               sampling at t - delay
``sensor_gain``           ``channel`` ("base" or "mass"), ``gain``          the channel's scale
========================  ================================================  ======================

Build one with :func:`make_effect` (``make_effect("coulomb_friction", force_n=1.0)``) or
:func:`effect_from_dict` (the JSON form ``{"effect": NAME, "parameters": {...}}``).

``acts_on``: "relative" (default: inside the isolator, on dD/dt) or "absolute" (between
the mass and the ground, on the mass's own velocity), as in the format's Additions.
Coulomb ``mu`` means a friction force mu * m_true * g.  In the static test the friction
effects acting inside the isolator (relative) take their sliding value (sgn, not tanh:
a quasi-static test moves much faster than the smoothing scale); viscous and quadratic
damping vanish there.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, ClassVar

import numpy as np

from qzs_drake.params.disk_stack_params import SPRING_KEYS
from qzs_drake.params.loading import ParameterError, check_keys, number
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack

ACTS_ON = ("relative", "absolute")
CHANNELS = ("base", "mass")
#: dD/dt used for friction laws in the static test, in velocity scales: tanh(1000) == 1
STATIC_VELOCITY_SCALES = 1e3


@dataclass(frozen=True)
class ForceTerm:
    """One force on the mass of the true model (N, upward).

    ``make_system()``: a fresh Drake damper (input ``stack_kinematics``, output ``force``);
    ``acts_on``: "relative" or "absolute"; ``static_force_n(D_m, F_spring_n, direction)``:
    its force along a quasi-static path (direction +1 loading, -1 unloading), or None
    when it has none.
    """

    name: str
    make_system: Callable
    acts_on: str = "relative"
    static_force_n: Callable | None = None


@dataclass(frozen=True)
class TrueModel:
    """The model that makes the data.  SI.  Exactly one of ``stack`` / ``linear_stiffness_n_per_m``.

    ``sensor_gains``: (base, mass) factors on every reading of that channel;
    ``sensor_delay_s``: the mass channel reads the mass's motion delay_s late.
    """

    mass_kg: float
    gravity_m_s2: float
    stack: DiskStack | None = None
    linear_stiffness_n_per_m: float | None = None
    forces: tuple = ()
    sensor_delay_s: float = 0.0
    sensor_gains: tuple = (1.0, 1.0)

    def as_dict(self) -> dict:
        """JSON-ready summary (file units) for truth.json."""
        from qzs_drake.analyses.synthetic.declared import spring_entries

        out = {"mass_kg": self.mass_kg, "gravity_m_s2": self.gravity_m_s2}
        out.update(spring_entries(self.stack, self.linear_stiffness_n_per_m))
        out["force_terms"] = [{"name": f.name, "acts_on": f.acts_on} for f in self.forces]
        out["sensor_delay_s"] = self.sensor_delay_s
        out["sensor_gain"] = dict(zip(CHANNELS, self.sensor_gains))
        return out


@dataclass(frozen=True)
class Effect:
    """Base class: an effect with validated parameters (``PARAMETERS``: key -> bounds).

    Subclasses set ``NAME``, ``PARAMETERS`` = {key: (low, high, default or None,
    low_inclusive)} for numbers, and override ``change`` (mass, stack, sensors) and/or
    ``force_terms`` (forces, built after every ``change``).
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

    def change(self, model: TrueModel, where: str) -> TrueModel:
        return model

    def force_terms(self, model: TrueModel) -> list:
        return []

    def as_dict(self) -> dict:
        return {"effect": self.NAME, "parameters": dict(self.parameters)}


def _damper_term(name, make_damper, acts_on, static=None) -> ForceTerm:
    if acts_on == "absolute":
        return ForceTerm(name, lambda: absolute_velocity_damper(make_damper()), acts_on, None)
    return ForceTerm(name, make_damper, acts_on, static)


def _friction_static(make_damper, velocity_scale_m_s):
    def static_force_n(D_m, F_spring_n, direction):
        damper = make_damper()
        v = np.asarray(direction, dtype=float) * STATIC_VELOCITY_SCALES * velocity_scale_m_s
        return np.array([damper.force_n(float(d), float(u), float(f))  # the float law is scalar
                         for d, u, f in zip(np.asarray(D_m), v, np.asarray(F_spring_n))])
    return static_force_n


class _OneParameterDamper(Effect):
    """An effect realised by one damper of ``systems.dampers`` of one parameter (SI =
    file value * ``SCALE``), acting on the relative or the absolute motion."""

    CHOICES = {"acts_on": ACTS_ON}
    SCALE: ClassVar[float] = 1.0

    @staticmethod
    def damper(value_si: float):
        raise NotImplementedError

    def force_terms(self, model):
        (key,) = self.REQUIRED
        value = self.parameters[key] * self.SCALE
        return [_damper_term(self.NAME, lambda: self.damper(value), self.parameters["acts_on"])]


class ViscousDamping(_OneParameterDamper):
    """Extra viscous damping, F = c dD/dt (seed 000 Fig. 5): the declared c is wrong."""

    NAME = "viscous_damping"
    PARAMETERS = {"c_n_s_per_mm": (0.0, 1e3, None, False)}
    REQUIRED = ("c_n_s_per_mm",)
    SCALE = 1e3  # N s/mm -> N s/m

    @staticmethod
    def damper(value_si):
        from qzs_drake.systems.dampers import ViscousDamper

        return ViscousDamper(value_si)


class CoulombFriction(Effect):
    """Coulomb friction F_c tanh(v / v_s) (seed 000 Fig. 5); F_c = ``force_n`` or mu m g."""

    NAME = "coulomb_friction"
    PARAMETERS = {"force_n": (0.0, 1e5, None, False), "mu": (0.0, 10.0, None, False),
                  "velocity_scale_mm_s": (0.0, 1e4, 1.0, False)}
    CHOICES = {"acts_on": ACTS_ON}

    def check(self, where):
        if ("force_n" in self.parameters) == ("mu" in self.parameters):
            raise ParameterError(f"{where}: give exactly one of 'force_n' (N) or 'mu' (force = mu m g)")

    def friction_force_n(self, model: TrueModel) -> float:
        if "force_n" in self.parameters:
            return self.parameters["force_n"]
        return self.parameters["mu"] * model.mass_kg * model.gravity_m_s2

    def force_terms(self, model):
        from qzs_drake.systems.dampers import CoulombDamper

        force, vs = self.friction_force_n(model), self.parameters["velocity_scale_mm_s"] * 1e-3

        def make():
            return CoulombDamper(force, vs)
        return [_damper_term(self.NAME, make, self.parameters["acts_on"], _friction_static(make, vs))]


class QuadraticDamping(_OneParameterDamper):
    """Velocity-squared damping, F = c2 v |v| (N; c2 in N s^2/m^2)."""

    NAME = "quadratic_damping"
    PARAMETERS = {"c2_n_s2_per_m2": (0.0, 1e7, None, False)}
    REQUIRED = ("c2_n_s2_per_m2",)

    @staticmethod
    def damper(value_si):
        from qzs_drake.systems.dampers import QuadraticDamper

        return QuadraticDamper(value_si)


class SpringEdgeFriction(Effect):
    """Friction in the disks (DIN EN 16984): F/(1 - w) loading, F/(1 + w) unloading."""

    NAME = "spring_edge_friction"
    PARAMETERS = {"w": (0.0, 0.5, None, False), "velocity_scale_mm_s": (0.0, 1e4, 1.0, False)}
    REQUIRED = ("w",)

    def force_terms(self, model):
        from qzs_drake.systems.dampers import SpringEdgeFriction as Friction

        w, vs = self.parameters["w"], self.parameters["velocity_scale_mm_s"] * 1e-3

        def make():
            return Friction(w, vs)
        return [ForceTerm(self.NAME, make, "relative", _friction_static(make, vs))]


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
        return replace(model, mass_kg=mass)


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
        if model.stack is None:
            raise ParameterError(f"{where}: spring_mismatch needs a disk stack; the declared model is a linear spring")
        i = int(self.parameters["disk"])
        disks = list(model.stack.disks)
        if i >= len(disks):
            raise ParameterError(f"{where}.disk: must be < {len(disks)} (the stack's disks), got {i}")
        old = disks[i]
        mm = {"outer_diameter_mm": old.outer_diameter_m * 1e3, "inner_diameter_mm": old.inner_diameter_m * 1e3,
              "thickness_mm": old.thickness_m * 1e3, "cone_height_mm": old.cone_height_m * 1e3,
              "youngs_modulus_gpa": old.youngs_modulus_pa * 1e-9, "poisson_ratio": old.poisson_ratio}
        mm.update({k: v for k, v in self.parameters.items() if k in mm})
        try:
            disks[i] = ConedDisk.from_mm(**mm, force_form=old.force_form,
                                         stop_clearance_mm=None if old.stop_clearance_m is None
                                         else old.stop_clearance_m * 1e3)
        except ValueError as exc:
            raise ParameterError(f"{where}: {exc}") from None
        return replace(model, stack=DiskStack(disks))


class SensorDelay(Effect):
    """A time skew: the mass channel reads the motion ``delay_s`` late (s, 0 <= delay < 0.1)."""

    NAME = "sensor_delay"
    PARAMETERS = {"delay_s": (0.0, 0.1, None, True)}
    REQUIRED = ("delay_s",)

    def change(self, model, where):
        return replace(model, sensor_delay_s=model.sensor_delay_s + self.parameters["delay_s"])


class SensorGain(Effect):
    """One channel reads a constant factor off: reading = ``gain`` * truth (0.1 < gain <= 10)."""

    NAME = "sensor_gain"
    PARAMETERS = {"gain": (0.1, 10.0, None, False)}
    CHOICES = {"channel": CHANNELS}
    REQUIRED = ("gain",)

    def change(self, model, where):
        gains = list(model.sensor_gains)
        gains[CHANNELS.index(self.parameters["channel"])] *= self.parameters["gain"]
        return replace(model, sensor_gains=tuple(gains))


#: Every effect by name.
EFFECTS = {cls.NAME: cls for cls in (ViscousDamping, CoulombFriction, QuadraticDamping, SpringEdgeFriction,
                                     MassOffset, SpringMismatch, SensorDelay, SensorGain)}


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
    """
    return effect_from_dict({"effect": name, "parameters": parameters}, name)


def effect_from_dict(obj, where: str) -> Effect:
    """``{"effect": NAME, "parameters": {...}}`` -> the Effect; InputError naming key and bound."""
    check_keys(obj, where, required=("effect",), optional=("parameters",))
    name = obj["effect"]
    if name not in EFFECTS:
        raise ParameterError(f"{where}.effect: unknown effect {name!r}; known effects are {sorted(EFFECTS)}")
    return EFFECTS[name].from_parameters(obj.get("parameters", {}), f"{where}.parameters")


def true_model(base: TrueModel, declared_terms, effects, where: str = "effects") -> TrueModel:
    """The declared model with ``effects`` applied: every ``change`` first, then the forces."""
    model = base
    for i, effect in enumerate(effects):
        model = effect.change(model, f"{where}[{i}].parameters")
    forces = list(declared_terms)
    for effect in effects:
        forces.extend(effect.force_terms(model))
    return replace(model, forces=tuple(forces))


def absolute_velocity_damper(damper):
    """Wrap ``damper`` (input ``stack_kinematics``) to act on the mass's absolute velocity.

    A Diagram with inputs ``base_motion`` and ``mass_state`` (so the diagram builder
    connects both) feeding the damper [-x, -v, 0]: its force opposes the mass's own
    motion, F = f(-v), as a guide or wall fixed to the ground does.
    """
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import MatrixGain, Multiplexer

    builder = DiagramBuilder()
    mux = builder.AddNamedSystem("base_and_mass", Multiplexer([3, 2]))
    select = np.zeros((3, 5))
    select[0, 3], select[1, 4] = -1.0, -1.0
    gain = builder.AddNamedSystem("absolute_kinematics", MatrixGain(select))
    inner = builder.AddNamedSystem("damper", damper)
    builder.Connect(mux.get_output_port(0), gain.get_input_port())
    builder.Connect(gain.get_output_port(), inner.GetInputPort("stack_kinematics"))
    builder.ExportInput(mux.get_input_port(0), "base_motion")
    builder.ExportInput(mux.get_input_port(1), "mass_state")
    builder.ExportOutput(inner.GetOutputPort("force"), "force")
    diagram = builder.Build()
    diagram.set_name(f"absolute_{damper.get_name() or 'damper'}")
    return diagram


def declared_force_terms(damping, mass_kg: float, gravity_m_s2: float) -> list:
    """Force terms of a declared ``DampingSpec`` (the dampers ``dampers_from_spec`` builds).

    A declared ``mu`` means F_c = mu m g with the DECLARED mass (meta.json's meaning).
    """
    from qzs_drake.systems.dampers import dampers_from_spec

    if damping.model == "none" or (damping.c_n_s_per_m == 0.0 and damping.mu == 0.0):
        return []

    def make():
        (system,) = dampers_from_spec(damping, mass_kg, gravity_m_s2)
        return system
    static = None
    if damping.mu > 0.0:
        from qzs_drake.systems.dampers import CoulombDamper

        vs = damping.velocity_scale_m_s
        static = _friction_static(lambda: CoulombDamper(damping.mu * mass_kg * gravity_m_s2, vs), vs)
    return [ForceTerm(f"declared_{damping.model}", make, "relative", static)]

