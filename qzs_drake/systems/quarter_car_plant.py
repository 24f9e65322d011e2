"""Quarter-car plants: sprung and unsprung mass on a tyre that can lose contact.

Equations (seed 001 Eq. 10, the standard 2-DOF quarter car, with gravity and a general
suspension force), positions upward and measured from the static equilibrium on a flat
road (so the state is zero at rest):

    m_s z_s'' = F_susp - m_s g
    m_u z_u'' = F_tyre - F_susp - m_u g
    F_tyre    = max(0, k_t c + c_t c'),  c = c_0 + z_r - z_u,  if c > 0;  0 otherwise

with c_0 = (m_s + m_u) g / k_t the static tyre compression.  The tyre never pulls: when
its compression c is used up the wheel leaves the road, and a damped tyre cannot pull
while it is recovering either.  ``F_susp`` (input ``suspension_force``) is the suspension
force at the wheel (``m_s g`` at rest); the suspension systems compute it from the
plant's ``suspension_motion`` output, which depends on the state only, so the feedback
loop has no algebraic part.

Linear check.  For F_susp = m_s g + k (z_u - z_s) + c (z_u' - z_s') the undamped modes
are the roots of seed 001 Eq. 16,
    f_1(W^2) = m_s m_n W^4 - [(p + k) m_s + k m_n] W^2 + p k = 0,
and, when m_n << m_s and k << p, Eq. 18 (corrected, seed digest):
    w_1^2 = p k / (m_s (p + k)),   w_2^2 = (p + k) / m_n.
``two_dof_natural_frequencies_hz`` and ``two_dof_approximate_frequencies_hz`` give both.

``HubDrivenSprungMass`` is the seed's own harmonic test (Sec. 6: "a sinusoidal
translational motion applied to the wheel hub"): the wheel motion is imposed, only the
sprung mass moves.  Its input ``base_motion`` [y, y', y''] is the lead's base-excitation
format, so ``SineBaseExcitation`` drives it directly.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.checks import check_bounds


def _value(x):
    return x if isinstance(x, float) else x.value()


@TemplateSystem.define("QuarterCarPlant_", T_list=(float, AutoDiffXd))
def QuarterCarPlant_(T):
    class Impl(LeafSystem_[T]):
        """Two-mass quarter car with a unilateral tyre.  See the module docstring.

        State [z_s (m), z_u (m), v_s (m/s), v_u (m/s)], from static equilibrium, upward.
        Inputs:
          ``road`` [z_r (m), z_r' (m/s)] ground under the tyre (0 = the static road level)
          ``suspension_force`` [N] at the wheel, up on the sprung mass, down on the wheel
        Outputs:
          ``state`` (4); ``accelerations`` [z_s'', z_u''] (m/s^2, kinematic: 0 at rest);
          ``suspension_motion`` [d, d'] with d = z_u - z_s (m, m/s, compression positive);
          ``suspension_travel`` [d] (m); ``dynamic_tyre_load`` [F_tyre - F_tyre,static] (N);
          ``tyre_force`` [F_tyre] (N).
        """

        def _construct(self, sprung_mass_kg, unsprung_mass_kg, tyre_stiffness_n_per_m,
                       tyre_damping_n_s_per_m=0.0, gravity_m_s2=9.81, converter=None):
            LeafSystem_[T].__init__(self, converter)
            check_bounds(sprung_mass_kg, "sprung_mass_kg", low=0.0)
            check_bounds(unsprung_mass_kg, "unsprung_mass_kg", low=0.0)
            check_bounds(tyre_stiffness_n_per_m, "tyre_stiffness_n_per_m", low=0.0)
            check_bounds(tyre_damping_n_s_per_m, "tyre_damping_n_s_per_m", low=0.0, low_inclusive=True)
            check_bounds(gravity_m_s2, "gravity_m_s2", low=0.0, low_inclusive=True)
            self._args = (float(sprung_mass_kg), float(unsprung_mass_kg), float(tyre_stiffness_n_per_m),
                          float(tyre_damping_n_s_per_m), float(gravity_m_s2))
            self.sprung_mass_kg, self.unsprung_mass_kg, self.tyre_stiffness_n_per_m, \
                self.tyre_damping_n_s_per_m, self.gravity_m_s2 = self._args
            self.static_tyre_compression_m = ((self.sprung_mass_kg + self.unsprung_mass_kg)
                                              * self.gravity_m_s2 / self.tyre_stiffness_n_per_m)
            self.static_tyre_force_n = (self.sprung_mass_kg + self.unsprung_mass_kg) * self.gravity_m_s2
            self.static_suspension_force_n = self.sprung_mass_kg * self.gravity_m_s2
            self._state_index = self.DeclareContinuousState(2, 2, 0)
            self._road = self.DeclareVectorInputPort("road", 2)
            self._force = self.DeclareVectorInputPort("suspension_force", 1)
            xc = {self.xc_ticket()}
            road = xc | {self._road.ticket()}
            self.DeclareStateOutputPort("state", self._state_index)
            self.DeclareVectorOutputPort("accelerations", 2, self._calc_accelerations,
                                         prerequisites_of_calc=road | {self._force.ticket()})
            self.DeclareVectorOutputPort("suspension_motion", 2, self._calc_motion, prerequisites_of_calc=xc)
            self.DeclareVectorOutputPort("suspension_travel", 1, self._calc_travel, prerequisites_of_calc=xc)
            self.DeclareVectorOutputPort("dynamic_tyre_load", 1, self._calc_dynamic_tyre_load,
                                         prerequisites_of_calc=road)
            self.DeclareVectorOutputPort("tyre_force", 1, self._calc_tyre_force, prerequisites_of_calc=road)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        # -------------------------------------------------------------- physics
        def tyre_force_n(self, road_m, road_rate_m_s, z_u_m, v_u_m_s):
            """Unilateral tyre force (N), >= 0: no contact, no pull."""
            c = self.static_tyre_compression_m + road_m - z_u_m
            if _value(c) <= 0.0:
                return 0.0 * c
            f = self.tyre_stiffness_n_per_m * c + self.tyre_damping_n_s_per_m * (road_rate_m_s - v_u_m_s)
            return f if _value(f) > 0.0 else 0.0 * f

        # Float speed: GetAtIndex / EvalBasicVector avoid the numpy copies of
        # CopyToVector / Eval (about 3-5 us each per call); both work for AutoDiffXd.
        def _accelerations(self, context, x=None):
            x = context.get_continuous_state_vector() if x is None else x
            road = self._road.EvalBasicVector(context)
            F = self._force.EvalBasicVector(context).GetAtIndex(0)
            Ft = self.tyre_force_n(road.GetAtIndex(0), road.GetAtIndex(1), x.GetAtIndex(1), x.GetAtIndex(3))
            g = self.gravity_m_s2
            return ((F - self.sprung_mass_kg * g) / self.sprung_mass_kg,
                    (Ft - F - self.unsprung_mass_kg * g) / self.unsprung_mass_kg)

        def DoCalcTimeDerivatives(self, context, derivatives):
            x = context.get_continuous_state_vector()
            a_s, a_u = self._accelerations(context, x)
            out = derivatives.get_mutable_vector()
            out.SetAtIndex(0, x.GetAtIndex(2))
            out.SetAtIndex(1, x.GetAtIndex(3))
            out.SetAtIndex(2, a_s)
            out.SetAtIndex(3, a_u)

        def _calc_accelerations(self, context, output):
            a_s, a_u = self._accelerations(context)
            output.SetAtIndex(0, a_s)
            output.SetAtIndex(1, a_u)

        def _calc_motion(self, context, output):
            x = context.get_continuous_state_vector()
            output.SetAtIndex(0, x.GetAtIndex(1) - x.GetAtIndex(0))
            output.SetAtIndex(1, x.GetAtIndex(3) - x.GetAtIndex(2))

        def _calc_travel(self, context, output):
            x = context.get_continuous_state_vector()
            output.SetAtIndex(0, x.GetAtIndex(1) - x.GetAtIndex(0))

        def _tyre(self, context):
            x = context.get_continuous_state_vector()
            road = self._road.EvalBasicVector(context)
            return self.tyre_force_n(road.GetAtIndex(0), road.GetAtIndex(1), x.GetAtIndex(1), x.GetAtIndex(3))

        def _calc_dynamic_tyre_load(self, context, output):
            output.SetAtIndex(0, self._tyre(context) - self.static_tyre_force_n)

        def _calc_tyre_force(self, context, output):
            output.SetAtIndex(0, self._tyre(context))

    return Impl


@TemplateSystem.define("HubDrivenSprungMass_", T_list=(float, AutoDiffXd))
def HubDrivenSprungMass_(T):
    class Impl(LeafSystem_[T]):
        """The sprung mass alone on its suspension, the wheel hub's motion imposed (seed 001 Sec. 6).

            m_s z_s'' = F_susp - m_s g

        State [z_s (m), v_s (m/s)] from static equilibrium.  Inputs ``base_motion``
        [y (m), y' (m/s), y'' (m/s^2)] (the hub, e.g. ``SineBaseExcitation``) and
        ``suspension_force`` [N].  Outputs ``state`` (2), ``accelerations`` [z_s'', y'']
        (same layout as QuarterCarPlant), ``suspension_motion`` [y - z_s, y' - v_s],
        ``suspension_travel`` [y - z_s].
        """

        def _construct(self, sprung_mass_kg, gravity_m_s2=9.81, converter=None):
            LeafSystem_[T].__init__(self, converter)
            check_bounds(sprung_mass_kg, "sprung_mass_kg", low=0.0)
            check_bounds(gravity_m_s2, "gravity_m_s2", low=0.0, low_inclusive=True)
            self._args = (float(sprung_mass_kg), float(gravity_m_s2))
            self.sprung_mass_kg, self.gravity_m_s2 = self._args
            self.static_suspension_force_n = self.sprung_mass_kg * self.gravity_m_s2
            self._state_index = self.DeclareContinuousState(1, 1, 0)
            self._hub = self.DeclareVectorInputPort("base_motion", 3)
            self._force = self.DeclareVectorInputPort("suspension_force", 1)
            hub = {self.xc_ticket(), self._hub.ticket()}
            self.DeclareStateOutputPort("state", self._state_index)
            self.DeclareVectorOutputPort("accelerations", 2, self._calc_accelerations,
                                         prerequisites_of_calc=hub | {self._force.ticket()})
            self.DeclareVectorOutputPort("suspension_motion", 2, self._calc_motion, prerequisites_of_calc=hub)
            self.DeclareVectorOutputPort("suspension_travel", 1, self._calc_travel, prerequisites_of_calc=hub)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        def _acc(self, context):
            F = self._force.EvalBasicVector(context).GetAtIndex(0)
            return (F - self.static_suspension_force_n) / self.sprung_mass_kg

        def DoCalcTimeDerivatives(self, context, derivatives):
            out = derivatives.get_mutable_vector()
            out.SetAtIndex(0, context.get_continuous_state_vector().GetAtIndex(1))
            out.SetAtIndex(1, self._acc(context))

        def _calc_accelerations(self, context, output):
            output.SetAtIndex(0, self._acc(context))
            output.SetAtIndex(1, self._hub.EvalBasicVector(context).GetAtIndex(2))

        def _calc_motion(self, context, output):
            x = context.get_continuous_state_vector()
            hub = self._hub.EvalBasicVector(context)
            output.SetAtIndex(0, hub.GetAtIndex(0) - x.GetAtIndex(0))
            output.SetAtIndex(1, hub.GetAtIndex(1) - x.GetAtIndex(1))

        def _calc_travel(self, context, output):
            x = context.get_continuous_state_vector()
            output.SetAtIndex(0, self._hub.EvalBasicVector(context).GetAtIndex(0) - x.GetAtIndex(0))

    return Impl


QuarterCarPlant = QuarterCarPlant_[None]
HubDrivenSprungMass = HubDrivenSprungMass_[None]


def two_dof_natural_frequencies_hz(sprung_mass_kg, unsprung_mass_kg, suspension_rate_n_per_m,
                                   tyre_stiffness_n_per_m):
    """Undamped modes (Hz, ascending) of the 2-DOF quarter car: roots of seed 001 Eq. 16,
    f_1(W^2) = m_s m_n W^4 - [(p + k) m_s + k m_n] W^2 + p k = 0 (exact, closed form)."""
    ms, mn, k, p = (float(sprung_mass_kg), float(unsprung_mass_kg), float(suspension_rate_n_per_m),
                    float(tyre_stiffness_n_per_m))
    a, b, c = ms * mn, -((p + k) * ms + k * mn), p * k
    disc = math.sqrt(b * b - 4.0 * a * c)
    w2 = sorted(((-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)))
    return tuple(math.sqrt(max(v, 0.0)) / (2.0 * math.pi) if v >= 0 else float("nan") for v in w2)


def two_dof_approximate_frequencies_hz(sprung_mass_kg, unsprung_mass_kg, suspension_rate_n_per_m,
                                       tyre_stiffness_n_per_m):
    """Seed 001 Eq. 18 with the digest's correction (Hz): w_1^2 = p k / (m_s (p + k)),
    w_2^2 = (p + k) / m_n.  Valid for m_n << m_s and k << p."""
    ms, mn, k, p = (float(sprung_mass_kg), float(unsprung_mass_kg), float(suspension_rate_n_per_m),
                    float(tyre_stiffness_n_per_m))
    return (math.sqrt(p * k / (ms * (p + k))) / (2.0 * math.pi), math.sqrt((p + k) / mn) / (2.0 * math.pi))
