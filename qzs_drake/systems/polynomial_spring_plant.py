"""A mass on a spring whose force law is a polynomial: the ``nonlinear_stiffness`` effect of a
rig declared with a linear spring (``"spring": {"model": "linear", ...}``) whose spring is
really a QZS linkage, a hardening spring or a magnet pair.

    F(D) = k D + k2 D^2 + k3 D^3           D = x_b - x (compression, m)
    m x'' = -m g + F(D) + F_ext

Same ports and conventions as :class:`qzs_drake.systems.linear_spring_plant.LinearSpringPlant`
(inputs ``base_motion``, ``external_force``; outputs ``mass_state``, ``mass_acceleration``,
``stack_kinematics`` [D, dD/dt, F], ``stack_force``, ``node_positions`` (size 0)), so the
calibration's diagram uses either.  k2 = k3 = 0 is the linear plant.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.params.loading import check_bounds


def polynomial_spring_force(coefficients, D):
    """k D + k2 D^2 + k3 D^3 (N) for ``coefficients`` = (k N/m, k2 N/m^2, k3 N/m^3), any scalar type."""
    k, k2, k3 = coefficients
    return ((k3 * D + k2) * D + k) * D


@TemplateSystem.define("PolynomialSpringPlant_")
def PolynomialSpringPlant_(T):
    class Impl(LeafSystem_[T]):
        """Mass ``mass_kg`` on the spring F = k D + k2 D^2 + k3 D^3 (SI)."""

        def _construct(self, stiffness_n_per_m, k2_n_per_m2, k3_n_per_m3, mass_kg, gravity_m_s2=9.81,
                       converter=None):
            LeafSystem_[T].__init__(self, converter)
            check_bounds(mass_kg, "mass_kg", low=0.0)
            check_bounds(gravity_m_s2, "gravity_m_s2", low=0.0, low_inclusive=True)
            self.coefficients = (float(stiffness_n_per_m), float(k2_n_per_m2), float(k3_n_per_m3))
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
            Impl._construct(self, *other.coefficients, other.mass_kg, other.gravity_m_s2, converter=converter)

        def _deflection(self, context):
            xc = context.get_continuous_state_vector()
            base = self._base_port.Eval(context)
            return base[0] - xc.GetAtIndex(0), base[1] - xc.GetAtIndex(1)

        def _acceleration(self, context):
            D, _ = self._deflection(context)
            force = polynomial_spring_force(self.coefficients, D)
            if self._force_port.HasValue(context):
                force = force + self._force_port.Eval(context)[0]
            return force / self.mass_kg - self.gravity_m_s2

        def _calc_acceleration(self, context, output):
            output.SetAtIndex(0, self._acceleration(context))

        def _calc_kinematics(self, context, output):
            D, Ddot = self._deflection(context)
            output.SetFromVector(np.array([D, Ddot, polynomial_spring_force(self.coefficients, D)]))

        def _calc_force(self, context, output):
            D, _ = self._deflection(context)
            output.SetAtIndex(0, polynomial_spring_force(self.coefficients, D))

        def DoCalcTimeDerivatives(self, context, derivatives):
            vec = derivatives.get_mutable_vector()
            vec.SetAtIndex(0, context.get_continuous_state_vector().GetAtIndex(1))
            vec.SetAtIndex(1, self._acceleration(context))

    Impl.__name__ = "PolynomialSpringPlant"
    return Impl


PolynomialSpringPlant = PolynomialSpringPlant_[None]
