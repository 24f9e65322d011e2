"""Damping variants, each its own system.

Every damper has one input ``"stack_kinematics"`` = [D (m), dD/dt (m/s), F_spring (N)]
(the plant's output of the same name; D is the stack compression, positive when the mass
moves down relative to the base) and one output ``"force"`` [N]: the force on the mass,
upward positive.  Compression (dD/dt > 0) is resisted, so every force has the sign of
dD/dt.  Several dampers in one diagram are summed by an Adder.

Seed 000 Fig. 5: F_d = c (x_b' - x') + mu m g sgn(x_b' - x'), with x_b' - x' = dD/dt.
sgn is smoothed as tanh(v / v_s) with a stated velocity scale v_s (default 1 mm/s):
the force reaches 76 % of its Coulomb value at v = v_s and 99.9 % at 4 v_s.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector_, LeafSystem_, NumericParameterIndex
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.params.loading import check_bounds

DEFAULT_VELOCITY_SCALE_M_S = 1e-3


def _tanh(T):
    return math.tanh if T is float else np.tanh


def _as_T(T, values):
    """Float parameter values as a vector of T (constants for AutoDiffXd)."""
    if T is float:
        return np.array(values, dtype=float)
    return np.array([T(float(v)) for v in values], dtype=object)


def _floats(T):
    """A numeric parameter (BasicVector of T) as a tuple of floats (the force laws branch on
    which terms are present; derivatives with respect to damping parameters are not needed)."""
    if T is float:
        return lambda vec: tuple(vec.get_value().tolist())
    return lambda vec: tuple(float(v.value()) for v in vec.CopyToVector())  # object arrays are copied


def damper_template(class_name: str, parameter_names: tuple, force_law, doc: str):
    """Build a TemplateSystem damper from ``force_law(tanh, params, D, Ddot, F_spring)``."""

    @TemplateSystem.define(class_name + "_", T_list=(float, AutoDiffXd))
    def Template(T):
        class Impl(LeafSystem_[T]):
            __doc__ = doc

            def _construct(self, *args, converter=None, **kwargs):
                LeafSystem_[T].__init__(self, converter)
                values = list(args) + [kwargs.pop(n) for n in parameter_names[len(args):] if n in kwargs]
                if kwargs:
                    raise TypeError(f"{class_name}: unexpected argument(s) {sorted(kwargs)}")
                if len(values) < len(parameter_names):
                    defaults = {"velocity_scale_m_s": DEFAULT_VELOCITY_SCALE_M_S}
                    for n in parameter_names[len(values):]:
                        if n not in defaults:
                            raise TypeError(f"{class_name}: missing argument {n!r}")
                        values.append(defaults[n])
                for n, v in zip(parameter_names, values):
                    strict = n == "velocity_scale_m_s"
                    check_bounds(v, f"{class_name}.{n}", low=0.0, low_inclusive=not strict,
                                 high=0.999 if n == "friction_coefficient" else None)
                self.parameters = dict(zip(parameter_names, (float(v) for v in values)))
                self._values = tuple(self.parameters[n] for n in parameter_names)
                self._tanh = _tanh(T)
                self._input = self.DeclareVectorInputPort("stack_kinematics", 3)
                # the parameters live in the context (default: the constructor's values), so one
                # built diagram serves many parameter sets (``set_parameters``)
                self._param_index = self.DeclareNumericParameter(BasicVector_[T](_as_T(T, self._values)))
                self._floats = _floats(T)
                parameters = self.numeric_parameter_ticket(NumericParameterIndex(self._param_index))
                self.DeclareVectorOutputPort("force", 1, self._calc,
                                             prerequisites_of_calc={self._input.ticket(), parameters})

            def _construct_copy(self, other, converter=None):
                Impl._construct(self, *other._values, converter=converter)

            def force_n(self, deflection_m, deflection_rate_m_s, spring_force_n):
                """The force law itself (N), for plots and tests."""
                return force_law(self._tanh, self._values, deflection_m, deflection_rate_m_s, spring_force_n)

            def set_parameters(self, context, values):
                """Put ``values`` (in the order of the parameter names, SI) in this system's
                ``context`` (its own, e.g. ``GetMyMutableContextFromRoot``).  Bounds as the constructor's."""
                values = tuple(float(v) for v in values)
                if len(values) != len(parameter_names):
                    raise ValueError(f"{class_name}.set_parameters: needs {len(parameter_names)} values "
                                     f"{parameter_names}, got {len(values)}")
                for n, v in zip(parameter_names, values):
                    check_bounds(v, f"{class_name}.{n}", low=0.0, low_inclusive=n != "velocity_scale_m_s",
                                 high=0.999 if n == "friction_coefficient" else None)
                context.get_mutable_numeric_parameter(self._param_index).SetFromVector(_as_T(T, values))

            def parameters_in(self, context) -> tuple:
                """The parameter values (floats, SI) in this system's ``context``."""
                return self._floats(context.get_numeric_parameter(self._param_index))

            def _calc(self, context, output):
                u = self._input.Eval(context)
                p = self._floats(context.get_numeric_parameter(self._param_index))
                output.SetAtIndex(0, force_law(self._tanh, p, u[0], u[1], u[2]))

        Impl.__name__ = class_name
        return Impl

    return Template


def _viscous(tanh, p, D, Ddot, F):
    (c,) = p
    return c * Ddot


def _coulomb(tanh, p, D, Ddot, F):
    friction_force, vs = p
    return friction_force * tanh(Ddot / vs)


def _viscous_coulomb(tanh, p, D, Ddot, F):
    c, friction_force, vs = p
    return c * Ddot + friction_force * tanh(Ddot / vs)


def _quadratic(tanh, p, D, Ddot, F):
    (c2,) = p
    return c2 * Ddot * abs(Ddot)


def _edge_friction(tanh, p, D, Ddot, F):
    # DIN EN 16984 (friction of a single disc spring, edge friction factor w_R):
    #   F_R = F / (1 -+ w_R)   (upper sign while loading, lower while unloading).
    # The part beyond the frictionless spring force, with sgn smoothed by tanh:
    #   F_R - F = F (1 / (1 - w sigma) - 1),  sigma = tanh(dD/dt / v_s).
    w, vs = p
    sigma = tanh(Ddot / vs)
    return F * (1.0 / (1.0 - w * sigma) - 1.0)


ViscousDamper_ = damper_template(
    "ViscousDamper", ("c_n_s_per_m",), _viscous,
    "Linear viscous damper, F = c dD/dt (N); c in N s/m (seed 000 Fig. 5).")
CoulombDamper_ = damper_template(
    "CoulombDamper", ("friction_force_n", "velocity_scale_m_s"), _coulomb,
    "Coulomb friction smoothed by tanh, F = F_c tanh(dD/dt / v_s) (N).  F_c = mu m g "
    "(seed 000 Fig. 5); v_s (m/s) is the smoothing velocity scale.")
ViscousCoulombDamper_ = damper_template(
    "ViscousCoulombDamper", ("c_n_s_per_m", "friction_force_n", "velocity_scale_m_s"), _viscous_coulomb,
    "Viscous plus smoothed Coulomb, F = c dD/dt + F_c tanh(dD/dt / v_s) (N) (seed 000 Fig. 5).")
QuadraticDamper_ = damper_template(
    "QuadraticDamper", ("c2_n_s2_per_m2",), _quadratic,
    "Quadratic (velocity-squared) damper, F = c2 dD/dt |dD/dt| (N); c2 in N s^2/m^2.")
SpringEdgeFriction_ = damper_template(
    "SpringEdgeFriction", ("friction_coefficient", "velocity_scale_m_s"), _edge_friction,
    "Friction inside the disks, proportional to the spring force (DIN EN 16984): the stack "
    "force while loading is F/(1 - w), while unloading F/(1 + w).  Output is the "
    "friction part F (1/(1 - w tanh(dD/dt / v_s)) - 1) (N); w is the edge-friction factor "
    "(typically 0.02-0.05), v_s (m/s) the smoothing velocity scale.")

ViscousDamper = ViscousDamper_[None]
CoulombDamper = CoulombDamper_[None]
ViscousCoulombDamper = ViscousCoulombDamper_[None]
QuadraticDamper = QuadraticDamper_[None]
SpringEdgeFriction = SpringEdgeFriction_[None]


def dampers_from_spec(damping, mass_kg: float, gravity_m_s2: float):
    """Damper systems for a declared ``DampingSpec`` (params.disk_stack_params).

    ``coulomb`` uses F_c = mu m g (seed 000 Fig. 5).  Returns a list (empty for "none").
    """
    model = damping.model
    friction_force = damping.mu * mass_kg * gravity_m_s2
    if model == "none":
        return []
    if model == "viscous":
        return [ViscousDamperCpp(damping.c_n_s_per_m)]
    if model == "coulomb":
        return [CoulombDamper(friction_force, damping.velocity_scale_m_s)]
    if model == "viscous+coulomb":
        return [ViscousCoulombDamper(damping.c_n_s_per_m, friction_force, damping.velocity_scale_m_s)]
    raise ValueError(f"dampers_from_spec: unknown damping model {model!r}")


def ViscousDamperCpp(c_n_s_per_m: float):
    """The same law as ``ViscousDamper``, F = c (v_b - v) (N), built from C++ blocks.

    A Drake Diagram of a Multiplexer and a MatrixGain, with input ports ``base_motion``
    [x_b, v_b, a_b] and ``mass_state`` [x, v] and output ``force``: it reads the source's
    and the plant's state outputs directly, so no Python callback runs for damping in the
    simulation loop (measured: about a third of the cost of a derivative evaluation;
    benchmarks/sweep_seed000.py).  Scalar-convertible (AutoDiffXd), so ``Linearize``
    works.  ``build_disk_stack_diagram`` wires it; ``dampers_from_spec`` uses it for
    "viscous".
    """
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import MatrixGain, Multiplexer

    check_bounds(c_n_s_per_m, "ViscousDamperCpp.c_n_s_per_m", low=0.0, low_inclusive=True)
    builder = DiagramBuilder()
    mux = builder.AddNamedSystem("relative_motion_inputs", Multiplexer([3, 2]))
    gain = builder.AddNamedSystem("c_times_relative_velocity",
                                  MatrixGain(np.array([[0.0, c_n_s_per_m, 0.0, 0.0, -c_n_s_per_m]])))
    builder.Connect(mux.get_output_port(0), gain.get_input_port())
    builder.ExportInput(mux.get_input_port(0), "base_motion")
    builder.ExportInput(mux.get_input_port(1), "mass_state")
    builder.ExportOutput(gain.get_output_port(), "force")
    diagram = builder.Build()
    diagram.set_name("viscous_damper")
    return diagram
