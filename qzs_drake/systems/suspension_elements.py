"""Suspension elements of the quarter car, each its own system: wheel travel in, force out.

Ports (both elements):
  input  ``suspension_motion`` [d (m), d_dot (m/s)]: wheel travel relative to the body,
         positive in compression (wheel towards body), measured from the static
         equilibrium (the quarter-car plant's output of the same name);
  output ``force`` [N]: the suspension force at the wheel, pushing the sprung mass up and
         the unsprung mass down; ``m_s g`` in static equilibrium;
  output ``strut`` [s (m), s_dot (m/s), F_strut (N)]: the strut's own compression
         (from its reference: the spring's free length for the linear strut, the
         horizontal position for the oblique-spring mechanism), rate and force.

Motion ratio (:class:`MotionRatio`, one convention for both): MR = dL/dz, strut
compression per unit of wheel travel.  s = s_static + MR d, s_dot = MR d_dot, and by
virtual work F_wheel = MR F_strut; hence wheel rate MR^2 K and wheel damping MR^2 c
(seed 001 Eq. 24, c_t = c (dL/dz)^2).

The static strut compression ``s_static`` is found at construction from the static
wheel load (m_s g): the linear strut from F = K s, the oblique-spring strut from
``ObliqueSpringMechanism.static_equilibrium`` (quasi-static loading from full extension;
raises NoEquilibriumError when no stable equilibrium lies within the stroke).

End stops (``end_stops``, a :class:`qzs_drake.physics.end_stops.EndStops`, optional): the
bump and rebound stops' force, a function of the wheel travel, is added to ``force``
(not to ``strut``: the stops act between body and wheel beside the strut).

Both are TemplateSystems (float and AutoDiffXd), so quarter-car diagrams linearise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.checks import ParameterError, check_bounds
from qzs_drake.physics.oblique_spring import ObliqueSpringMechanism


@dataclass(frozen=True)
class MotionRatio:
    """Constant link-to-wheel motion ratio MR = dL/dz (strut compression per wheel travel)."""

    ratio: float = 1.0

    def __post_init__(self):
        check_bounds(self.ratio, "motion_ratio", low=0.0, high=3.0)

    def strut_motion(self, travel_m, travel_rate_m_s):
        """(strut compression change, rate) for a wheel travel and rate (m, m/s)."""
        return self.ratio * travel_m, self.ratio * travel_rate_m_s

    def wheel_force(self, strut_force_n):
        """Force at the wheel (N) for a strut force (N): MR F_strut (virtual work)."""
        return self.ratio * strut_force_n

    def strut_force(self, wheel_force_n):
        return wheel_force_n / self.ratio

    def wheel_rate(self, strut_stiffness_n_per_m):
        """MR^2 K (N/m)."""
        return self.ratio ** 2 * strut_stiffness_n_per_m

    def wheel_damping(self, strut_damping_n_s_per_m):
        """MR^2 c (N s/m), seed 001 Eq. 24."""
        return self.ratio ** 2 * strut_damping_n_s_per_m


class _SuspensionMixin:
    """Shared API of the two suspension elements (float-side helpers for plots and tests)."""

    def static_strut_compression_m(self) -> float:
        return self._s_static

    def strut_force_n(self, strut_compression_m, strut_rate_m_s=0.0):
        return self._spring(strut_compression_m) + self.damping_n_s_per_m * strut_rate_m_s

    def strut_stiffness_n_per_m(self, strut_compression_m):
        """Tangent stiffness of the strut's spring (N/m) at a strut compression (m)."""
        return self._spring_stiffness(strut_compression_m)

    def wheel_force_n(self, travel_m, travel_rate_m_s=0.0):
        """Suspension force at the wheel (N) for wheel travel d and rate from static (m, m/s),
        the end stops' force included."""
        mr = self.motion_ratio.ratio
        d = np.asarray(travel_m, dtype=float)
        f = mr * self.strut_force_n(self._s_static + mr * d, mr * np.asarray(travel_rate_m_s, dtype=float))
        if self.end_stops is not None:
            f = f + self.end_stops.force_n(d if d.ndim else float(d))
        return f

    def wheel_rate_n_per_m(self, travel_m=0.0):
        """Tangent stiffness at the wheel, MR^2 K(s) plus the end stops' (N/m), at wheel travel
        d (m) from static: the derivative of :meth:`wheel_force_n`."""
        mr = self.motion_ratio.ratio
        d = np.asarray(travel_m, dtype=float)
        k = mr * mr * self._spring_stiffness(self._s_static + mr * d)
        if self.end_stops is not None:
            k = k + self.end_stops.stiffness_n_per_m(d)
        return k

    @property
    def equilibrium_wheel_rate_n_per_m(self) -> float:
        return float(self.wheel_rate_n_per_m(0.0))

    @property
    def wheel_damping_n_s_per_m(self) -> float:
        return self.motion_ratio.wheel_damping(self.damping_n_s_per_m)

    def _declare_ports(self):
        self._mr = self.motion_ratio.ratio
        self._input = self.DeclareVectorInputPort("suspension_motion", 2)
        deps = {self._input.ticket()}
        self.DeclareVectorOutputPort("force", 1, self._calc_force, prerequisites_of_calc=deps)
        self.DeclareVectorOutputPort("strut", 3, self._calc_strut, prerequisites_of_calc=deps)

    def _strut(self, context):
        u = self._input.EvalBasicVector(context)  # GetAtIndex: no numpy copy (float speed)
        mr = self._mr
        s = self._s_static + mr * u.GetAtIndex(0)
        s_dot = mr * u.GetAtIndex(1)
        return s, s_dot, self._spring(s) + self.damping_n_s_per_m * s_dot

    def _calc_force(self, context, output):
        f = self._mr * self._strut(context)[2]
        if self.end_stops is not None:
            f = f + self.end_stops.force_n(self._input.EvalBasicVector(context).GetAtIndex(0))
        output.SetAtIndex(0, f)

    def _calc_strut(self, context, output):
        s, s_dot, f = self._strut(context)
        output.SetAtIndex(0, s)
        output.SetAtIndex(1, s_dot)
        output.SetAtIndex(2, f)


def _check_load(static_wheel_load_n):
    return check_bounds(static_wheel_load_n, "static_wheel_load_n", low=0.0, low_inclusive=True)


@TemplateSystem.define("LinearSuspension_", T_list=(float, AutoDiffXd))
def LinearSuspension_(T):
    class Impl(_SuspensionMixin, LeafSystem_[T]):
        """Traditional strut: linear spring K (N/m) and damper c (N s/m) along the strut.

        F_strut = K s + c s_dot with s from the spring's free length;
        s_static = m_s g / (MR K).
        """

        def _construct(self, stiffness_n_per_m, damping_n_s_per_m, motion_ratio=1.0,
                       static_wheel_load_n=0.0, end_stops=None, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.end_stops = end_stops
            check_bounds(stiffness_n_per_m, "stiffness_n_per_m", low=0.0)
            check_bounds(damping_n_s_per_m, "damping_n_s_per_m", low=0.0, low_inclusive=True)
            self.motion_ratio = motion_ratio if isinstance(motion_ratio, MotionRatio) else MotionRatio(motion_ratio)
            self.stiffness_n_per_m = float(stiffness_n_per_m)
            self.damping_n_s_per_m = float(damping_n_s_per_m)
            self.static_wheel_load_n = float(_check_load(static_wheel_load_n))
            self._s_static = self.motion_ratio.strut_force(self.static_wheel_load_n) / self.stiffness_n_per_m
            self._declare_ports()

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.stiffness_n_per_m, other.damping_n_s_per_m, other.motion_ratio,
                            other.static_wheel_load_n, other.end_stops, converter=converter)

        def _spring(self, s):
            return self.stiffness_n_per_m * s

        def _spring_stiffness(self, s):
            return self.stiffness_n_per_m + 0.0 * s

    return Impl


@TemplateSystem.define("ObliqueSpringSuspension_", T_list=(float, AutoDiffXd))
def ObliqueSpringSuspension_(T):
    class Impl(_SuspensionMixin, LeafSystem_[T]):
        """QZS strut: the oblique-spring mechanism (exact geometry) plus a damper c (N s/m).

        F_strut = f(delta) + c delta_dot, f from ``ObliqueSpringMechanism.force_n``
        (delta from the horizontal position); delta_static from the static load.
        """

        def _construct(self, mechanism, damping_n_s_per_m, motion_ratio=1.0, static_wheel_load_n=0.0,
                       end_stops=None, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.end_stops = end_stops
            if not isinstance(mechanism, ObliqueSpringMechanism):
                raise ParameterError(f"ObliqueSpringSuspension: mechanism must be an ObliqueSpringMechanism, "
                                     f"got {type(mechanism).__name__}")
            check_bounds(damping_n_s_per_m, "damping_n_s_per_m", low=0.0, low_inclusive=True)
            self.mechanism = mechanism
            self.motion_ratio = motion_ratio if isinstance(motion_ratio, MotionRatio) else MotionRatio(motion_ratio)
            self.damping_n_s_per_m = float(damping_n_s_per_m)
            self.static_wheel_load_n = float(_check_load(static_wheel_load_n))
            self.static_equilibrium = mechanism.static_equilibrium(
                self.motion_ratio.strut_force(self.static_wheel_load_n))
            self._s_static = self.static_equilibrium.compression_m
            m = mechanism
            self._consts = (m.vertical_preload_n, m.vertical_stiffness_n_per_m,
                            m.n_oblique * m.oblique_stiffness_n_per_m, m.oblique_free_length_m,
                            m.half_span_m ** 2)
            self._declare_ports()

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.mechanism, other.damping_n_s_per_m, other.motion_ratio,
                            other.static_wheel_load_n, other.end_stops, converter=converter)

        def _spring(self, s):
            # Exact law, ObliqueSpringMechanism.force_n (Eq. 1), inlined for speed:
            # f = P_v + K_v s - n K_h (L0 / L - 1) s,  L = sqrt(s^2 + a^2)
            P_v, K_v, nk, L0, a2 = self._consts
            if isinstance(s, float):
                L = math.sqrt(s * s + a2)
            else:
                L = (s * s + a2) ** 0.5
            return P_v + K_v * s - nk * (L0 / L - 1.0) * s

        def _spring_stiffness(self, s):
            return self.mechanism.stiffness_n_per_m(s)

        @property
        def other_stable_equilibria_m(self) -> list[float]:
            """Wheel travels (m, from this static state) of any other stable equilibrium."""
            load = self.motion_ratio.strut_force(self.static_wheel_load_n)
            return [(e.compression_m - self._s_static) / self.motion_ratio.ratio
                    for e in self.mechanism.equilibria_for_load(load)
                    if e.stable and abs(e.compression_m - self._s_static) > 1e-9]

    return Impl


LinearSuspension = LinearSuspension_[None]
ObliqueSpringSuspension = ObliqueSpringSuspension_[None]


def suspension_from_params(params):
    """The suspension element of a ``QuarterCarParameters`` (params.quarter_car_params)."""
    spec = params.suspension
    mr = MotionRatio(params.motion_ratio)
    if spec.type == "linear":
        return LinearSuspension(spec.stiffness_n_per_m, spec.damping_n_s_per_m, mr, params.static_wheel_load_n,
                                params.end_stops)
    if spec.type == "oblique_spring":
        return ObliqueSpringSuspension(spec.mechanism, spec.damping_n_s_per_m, mr, params.static_wheel_load_n,
                                       params.end_stops)
    raise ParameterError(f"suspension.type: unknown {spec.type!r}")
