"""Friction and damping between the mass and the ground (``acts_on: absolute``).

A guide, a wall, a bearing or air fixed to the lab floor (not to the shaker table) acts
on the mass's own velocity v = dx/dt, not on the stack's relative motion:

    F = -(c_a v + F_a tanh(v / v_s) + c2_a v |v|)      N, on the mass, upward

the same viscous, Coulomb (smoothed sgn, velocity scale v_s) and quadratic laws as
:mod:`qzs_drake.systems.combined_damper` (its ``combined_force_law`` evaluates them), with
the mass velocity in place of dD/dt and the opposite sign (dD/dt = v_b - v: a relative
damper pushes the mass up when the base moves up; a ground-fixed one opposes v).

Ports: input ``"mass_state"`` [x m, v m/s] (the plant's ``mass_state`` output), output
``"force"`` [N].  ``T_list=(float, AutoDiffXd)`` so the diagram linearises.
"""

from __future__ import annotations

from pydrake.systems.framework import BasicVector_, LeafSystem_, NumericParameterIndex
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.params.loading import check_bounds
from qzs_drake.systems.combined_damper import combined_force_law
from qzs_drake.systems.dampers import _as_T, _floats, _tanh

PARAMETER_NAMES = ("c_n_s_per_m", "friction_force_n", "c2_n_s2_per_m2", "velocity_scale_m_s")


def absolute_force_law(tanh, p, v):
    """Force (N, upward) for parameters ``p`` in the order of PARAMETER_NAMES at mass velocity v."""
    c, friction_force, c2, vs = p
    return -combined_force_law(tanh, (c, friction_force, 0.0, c2, vs), 0.0, v, 0.0)


@TemplateSystem.define("AbsoluteDamper_")
def AbsoluteDamper_(T):
    class Impl(LeafSystem_[T]):
        """Ground-fixed viscous + Coulomb + quadratic damping on the mass velocity (see module)."""

        def _construct(self, c_n_s_per_m=0.0, friction_force_n=0.0, c2_n_s2_per_m2=0.0, velocity_scale_m_s=1e-3,
                       converter=None):
            LeafSystem_[T].__init__(self, converter)
            values = (c_n_s_per_m, friction_force_n, c2_n_s2_per_m2, velocity_scale_m_s)
            for n, v in zip(PARAMETER_NAMES, values):
                check_bounds(v, f"AbsoluteDamper.{n}", low=0.0, low_inclusive=n != "velocity_scale_m_s")
            self._values = tuple(float(v) for v in values)
            self._tanh = _tanh(T)
            self._input = self.DeclareVectorInputPort("mass_state", 2)
            # parameters in the context (default: these values): one diagram, many parameter sets
            self._param_index = self.DeclareNumericParameter(BasicVector_[T](_as_T(T, self._values)))
            self._floats = _floats(T)
            self.DeclareVectorOutputPort("force", 1, self._calc, prerequisites_of_calc={
                self._input.ticket(), self.numeric_parameter_ticket(NumericParameterIndex(self._param_index))})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._values, converter=converter)

        def force_n(self, velocity_m_s):
            return absolute_force_law(self._tanh, self._values, velocity_m_s)

        def set_parameters(self, context, values):
            """Put ``values`` (PARAMETER_NAMES order, SI) in this system's own ``context``."""
            values = tuple(float(v) for v in values)
            if len(values) != len(PARAMETER_NAMES):
                raise ValueError(f"AbsoluteDamper.set_parameters: needs {len(PARAMETER_NAMES)} values "
                                 f"{PARAMETER_NAMES}, got {len(values)}")
            for n, v in zip(PARAMETER_NAMES, values):
                check_bounds(v, f"AbsoluteDamper.{n}", low=0.0, low_inclusive=n != "velocity_scale_m_s")
            context.get_mutable_numeric_parameter(self._param_index).SetFromVector(_as_T(T, values))

        def parameters_in(self, context) -> tuple:
            """The parameter values (floats, SI) in this system's ``context``."""
            return self._floats(context.get_numeric_parameter(self._param_index))

        def _calc(self, context, output):
            u = self._input.Eval(context)
            p = self._floats(context.get_numeric_parameter(self._param_index))
            output.SetAtIndex(0, absolute_force_law(self._tanh, p, u[1]))

    Impl.__name__ = "AbsoluteDamper"
    return Impl


AbsoluteDamper = AbsoluteDamper_[None]
