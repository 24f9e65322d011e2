"""The bodies of a rig: N masses moving vertically under gravity and the forces on them.

    m_i q_i'' = F_i - m_i g,       i = 1..N

(x upward; F from :class:`~qzs_drake.systems.element_forces.ElementForces`, gravity
excluded).  The masses and g are Drake numeric parameters in the Context (default: the
model's), so a mass change needs no new diagram (:meth:`set_masses`).

Ports:
  input   ``generalized_forces`` (N, N)
  outputs ``body_state`` [q (N, m), v (N, m/s)] (the state);
          ``body_accelerations`` (N, m/s^2): kinematic, q'' -- what an AC-coupled
          accelerometer on the body reads.

A TemplateSystem with ``T_list=(float, AutoDiffXd)``.
"""

from __future__ import annotations

from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector_, LeafSystem_, NumericParameterIndex
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.checks import check_bounds
from qzs_drake.systems.element_forces import as_scalar_array, vector_values


@TemplateSystem.define("BodyPlant_", T_list=(float, AutoDiffXd))
def BodyPlant_(T):
    class Impl(LeafSystem_[T]):
        """N bodies under gravity (see the module docstring); ``body_names`` label them."""

        def _construct(self, masses_kg, gravity_m_s2=9.81, body_names=None, converter=None):
            LeafSystem_[T].__init__(self, converter)
            masses = tuple(float(check_bounds(m, "mass_kg", low=0.0)) for m in masses_kg)
            check_bounds(gravity_m_s2, "gravity_m_s2", low=0.0, low_inclusive=True)
            self.masses_kg = masses
            self.gravity_m_s2 = float(gravity_m_s2)
            self.body_names = tuple(body_names or (f"body{i}" for i in range(len(masses))))
            n = self.n = len(masses)
            self._state_index = self.DeclareContinuousState(n, n, 0)
            self._force_port = self.DeclareVectorInputPort("generalized_forces", n)
            self._param_index = self.DeclareNumericParameter(BasicVector_[T](as_scalar_array(
                T, masses + (self.gravity_m_s2,))))
            params = self.numeric_parameter_ticket(NumericParameterIndex(self._param_index))
            # body_state depends on time as well as on the state: after a rejected step Drake's
            # error-controlled integrators restore the state through a reference taken before the
            # trial stages were evaluated, so a cache keyed on the state alone keeps the trial's
            # state (measured: RK5 then rejected 3x more steps and was 40x less accurate at
            # accuracy 1e-8); every derivative evaluation has its own time, so nothing is lost
            self.DeclareVectorOutputPort("body_state", 2 * n, self._calc_state,
                                         prerequisites_of_calc={self.time_ticket(), self.xc_ticket()})
            self.DeclareVectorOutputPort("body_accelerations", n, self._calc_accelerations,
                                         prerequisites_of_calc={self._force_port.ticket(), params})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.masses_kg, other.gravity_m_s2, other.body_names, converter=converter)

        def _calc_state(self, context, output):
            output.SetFrom(context.get_continuous_state_vector())

        # Float speed: EvalBasicVector / GetAtIndex avoid the numpy copies of Eval / CopyToVector
        # (about 3-5 us each per call); both work for AutoDiffXd.
        def _accelerations(self, context):
            F = self._force_port.EvalBasicVector(context)
            p = context.get_numeric_parameter(self._param_index)
            n = self.n
            if n == 1:
                return [F.GetAtIndex(0) / p.GetAtIndex(0) - p.GetAtIndex(1)]
            g = p.GetAtIndex(n)
            return [F.GetAtIndex(i) / p.GetAtIndex(i) - g for i in range(n)]

        def _calc_accelerations(self, context, output):
            for i, a in enumerate(self._accelerations(context)):
                output.SetAtIndex(i, a)

        def DoCalcTimeDerivatives(self, context, derivatives):
            n = self.n
            x = context.get_continuous_state_vector()
            out = derivatives.get_mutable_vector()
            for i in range(n):
                out.SetAtIndex(i, x.GetAtIndex(n + i))
            for i, a in enumerate(self._accelerations(context)):
                out.SetAtIndex(n + i, a)

        def set_masses(self, context, masses_kg=None, gravity_m_s2=None) -> None:
            """New masses (kg, model order) and/or g in this system's own ``context``."""
            p = [float(v) if T is float else v.value()
                 for v in vector_values(context.get_numeric_parameter(self._param_index), T)]
            if masses_kg is not None:
                masses = [float(check_bounds(m, "mass_kg", low=0.0)) for m in masses_kg]
                if len(masses) != self.n:
                    raise ValueError(f"BodyPlant.set_masses: needs {self.n} masses, got {len(masses)}")
                p[:self.n] = masses
            if gravity_m_s2 is not None:
                p[self.n] = float(check_bounds(gravity_m_s2, "gravity_m_s2", low=0.0, low_inclusive=True))
            context.get_mutable_numeric_parameter(self._param_index).SetFromVector(as_scalar_array(T, p))

        def masses_in(self, context) -> tuple:
            p = vector_values(context.get_numeric_parameter(self._param_index), T)
            return tuple(float(v) if T is float else v.value() for v in p[:self.n])

        def gravity_in(self, context) -> float:
            v = vector_values(context.get_numeric_parameter(self._param_index), T)[self.n]
            return float(v) if T is float else v.value()

    return Impl


BodyPlant = BodyPlant_[None]
