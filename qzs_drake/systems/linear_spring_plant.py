"""A mass on an ordinary linear spring, base-excited: the linear-spring rig of the
measurement format (meta.json ``"spring": {"model": "linear", "k_n_per_mm": ...}``).

Same ports and conventions as :class:`qzs_drake.systems.disk_stack_plant.DiskStackPlant`
(x upward from the unloaded position, compression D = x_b - x):

    m x'' = -m g + k D + F_ext

or, with the polynomial terms of the ``nonlinear_stiffness`` effect (a spring declared
linear that is really a QZS linkage, a hardening spring or a magnet pair),
F(D) = k D + k2 D^2 + k3 D^3 in place of k D (``PolynomialSpringPlant``).

Ports:
  inputs  ``base_motion`` [x_b m, v_b m/s, a_b m/s^2], ``external_force`` [N, upward]
          (unconnected = 0)
  outputs ``mass_state`` [x m, v m/s], ``mass_acceleration`` [m/s^2] (kinematic,
          gravity-free), ``stack_kinematics`` [D m, dD/dt m/s, F_spring N],
          ``stack_force`` [N], ``node_positions`` (size 0: a spring has no nodes).
"""

from __future__ import annotations

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.params.loading import check_bounds


@TemplateSystem.define("LinearSpringPlant_", T_list=(float, AutoDiffXd))
def LinearSpringPlant_(T):
    class Impl(LeafSystem_[T]):
        """Mass ``mass_kg`` on a linear spring of stiffness ``stiffness_n_per_m`` (N/m)."""

        def _construct(self, stiffness_n_per_m, mass_kg, gravity_m_s2=9.81, k2_n_per_m2=0.0, k3_n_per_m3=0.0,
                       converter=None):
            LeafSystem_[T].__init__(self, converter)
            check_bounds(stiffness_n_per_m, "stiffness_n_per_m", low=0.0)
            check_bounds(mass_kg, "mass_kg", low=0.0)
            check_bounds(gravity_m_s2, "gravity_m_s2", low=0.0, low_inclusive=True)
            self.stiffness_n_per_m = float(stiffness_n_per_m)
            self.coefficients = (self.stiffness_n_per_m, float(k2_n_per_m2), float(k3_n_per_m3))
            self.mass_kg = float(mass_kg)
            self.gravity_m_s2 = float(gravity_m_s2)
            self._state_index = self.DeclareContinuousState(1, 1, 0)
            self._base_port = self.DeclareVectorInputPort("base_motion", 3)
            self._force_port = self.DeclareVectorInputPort("external_force", 1)
            state_and_base = {self.xc_ticket(), self._base_port.ticket()}
            self.DeclareStateOutputPort("mass_state", self._state_index)
            self.DeclareVectorOutputPort("mass_acceleration", 1, self._calc_acceleration,
                                         prerequisites_of_calc=state_and_base | {self._force_port.ticket()})
            self.DeclareVectorOutputPort("stack_kinematics", 3, self._calc_kinematics,
                                         prerequisites_of_calc=state_and_base)
            self.DeclareVectorOutputPort("stack_force", 1, self._calc_force, prerequisites_of_calc=state_and_base)
            self.DeclareVectorOutputPort("node_positions", 0, lambda context, output: None,
                                         prerequisites_of_calc={self.nothing_ticket()})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.stiffness_n_per_m, other.mass_kg, other.gravity_m_s2, *other.coefficients[1:],
                            converter=converter)

        def _spring(self, D):
            return polynomial_spring_force(self.coefficients, D)

        def _deflection(self, context):
            xc = context.get_continuous_state_vector()
            base = self._base_port.Eval(context)
            return base[0] - xc.GetAtIndex(0), base[1] - xc.GetAtIndex(1)

        def _acceleration(self, context):
            D, _ = self._deflection(context)
            force = self._spring(D)
            if self._force_port.HasValue(context):
                force = force + self._force_port.Eval(context)[0]
            return force / self.mass_kg - self.gravity_m_s2

        def _calc_acceleration(self, context, output):
            output.SetAtIndex(0, self._acceleration(context))

        def _calc_kinematics(self, context, output):
            D, Ddot = self._deflection(context)
            output.SetFromVector(np.array([D, Ddot, self._spring(D)]))

        def _calc_force(self, context, output):
            D, _ = self._deflection(context)
            output.SetAtIndex(0, self._spring(D))

        def DoCalcTimeDerivatives(self, context, derivatives):
            vec = derivatives.get_mutable_vector()
            vec.SetAtIndex(0, context.get_continuous_state_vector().GetAtIndex(1))
            vec.SetAtIndex(1, self._acceleration(context))

        def static_equilibrium(self, base_position_m=0.0, extra_force_n=0.0):
            """(mass position m, static compression m) under gravity: D = (m g - F) / k (linear spring)."""
            if any(self.coefficients[1:]):
                raise NotImplementedError("static_equilibrium: a polynomial spring (use ModelSpec.static_deflection_m)")
            D = (self.mass_kg * self.gravity_m_s2 - extra_force_n) / self.stiffness_n_per_m
            return base_position_m - D, D

        def set_static_equilibrium(self, root_context, base_position_m=0.0):
            """Put the mass at rest at its static equilibrium in ``root_context``; returns x (m)."""
            x, _ = self.static_equilibrium(base_position_m)
            self.GetMyMutableContextFromRoot(root_context).SetContinuousState(np.array([x, 0.0]))
            return x

    return Impl


LinearSpringPlant = LinearSpringPlant_[None]


def polynomial_spring_force(coefficients, D):
    """k D + k2 D^2 + k3 D^3 (N) for ``coefficients`` = (k N/m, k2 N/m^2, k3 N/m^3), any scalar type."""
    k, k2, k3 = coefficients
    return ((k3 * D + k2) * D + k) * D


def PolynomialSpringPlant(stiffness_n_per_m, k2_n_per_m2, k3_n_per_m3, mass_kg, gravity_m_s2=9.81):
    """The plant of a spring F = k D + k2 D^2 + k3 D^3 (nonlinear_stiffness): a LinearSpringPlant
    with its polynomial terms (same ports)."""
    return LinearSpringPlant(stiffness_n_per_m, mass_kg, gravity_m_s2, k2_n_per_m2, k3_n_per_m3)
