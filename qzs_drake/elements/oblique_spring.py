"""``oblique_spring``: seed 001's QZS mechanism, one vertical spring plus n oblique springs.

The exact law of :mod:`qzs_drake.physics.oblique_spring` (seed 001 Sec. 3.1, Fig. 9, with
the seed digest's corrections), on the strut coordinate delta (from the horizontal
position of the oblique springs, compression positive):

    f(delta) = P_v + K_v delta - n K_h (L0 / L - 1) delta,   L = sqrt(delta^2 + a^2)
    K(delta) = K_v + n K_h - n K_h L0 a^2 / L^3

Between two nodes through a motion ratio MR = d(strut)/d(wheel) (seed 001 Eq. 24): the
strut compression is delta = delta_0 + MR D, and by virtual work the force at the nodes is
F = MR f(delta), the rate MR^2 K(delta).  ``reference_compression_m`` (delta_0) is the
strut's delta when the nodes sit at their reference positions.  Past the stroke limit
(+/- ``stroke_limit_m`` of delta) the result carries a warning.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.checks import ParameterError
from qzs_drake.elements.base import ARRAY, Element, Parameter
from qzs_drake.elements.registry import register
from qzs_drake.physics.oblique_spring import NoEquilibriumError, ObliqueSpringMechanism


@register
class ObliqueSpring(Element):
    TYPE = "oblique_spring"
    ROLE = "spring"
    DESCRIPTION = "QZS oblique-spring mechanism (exact geometry) through a motion ratio"
    CITATION = "seed 001, Sec. 3.1, Eqs. 1-2 and 24"
    PARAMETERS = (
        Parameter("vertical_stiffness_n_per_m", "N/m", "vertical_stiffness_n_per_mm", 1e3, low=0.0,
                  low_inclusive=False, high=1e10),
        Parameter("vertical_preload_n", "N", "vertical_preload_n", 1.0, low=-1e8, high=1e8),
        Parameter("oblique_stiffness_n_per_m", "N/m", "oblique_stiffness_n_per_mm", 1e3, low=0.0,
                  low_inclusive=False, high=1e10),
        Parameter("oblique_free_length_m", "m", "oblique_free_length_mm", 1e-3, low=0.0, low_inclusive=False,
                  high=10.0),
        Parameter("half_span_m", "m", "half_span_mm", 1e-3, low=0.0, low_inclusive=False, high=10.0),
        Parameter("n_oblique", "-", "n_oblique", 1.0, low=1.0, high=64.0, default=4.0),
        Parameter("stroke_limit_m", "m", "stroke_limit_mm", 1e-3, low=0.0, low_inclusive=False, high=10.0,
                  default=0.1),
        Parameter("motion_ratio", "-", "motion_ratio", 1.0, low=0.0, low_inclusive=False, high=3.0, default=1.0),
        Parameter("reference_compression_m", "m", "reference_compression_mm", 1e-3, low=-10.0, high=10.0,
                  default=0.0, description="strut compression delta (from horizontal) at the reference positions"),
    )

    def check(self, where):
        p = self.p
        if p["n_oblique"] != int(p["n_oblique"]):
            raise ParameterError(f"{where}.n_oblique: must be an integer in 1..64, got {p['n_oblique']!r}")
        if p["oblique_free_length_m"] <= p["half_span_m"]:
            raise ParameterError(
                f"{where}.oblique_free_length_mm: must exceed half_span_mm ({p['oblique_free_length_m'] * 1e3:g} <= "
                f"{p['half_span_m'] * 1e3:g}); otherwise the oblique springs are not compressed when horizontal and "
                f"give no negative stiffness")
        self.mechanism = ObliqueSpringMechanism(
            p["vertical_stiffness_n_per_m"], p["vertical_preload_n"], p["oblique_stiffness_n_per_m"],
            p["oblique_free_length_m"], p["half_span_m"], int(p["n_oblique"]), p["stroke_limit_m"])

    @classmethod
    def from_mechanism(cls, name, between, mechanism: ObliqueSpringMechanism, motion_ratio=1.0,
                       reference_compression_m=0.0):
        m = mechanism
        return cls(name, between, {
            "vertical_stiffness_n_per_m": m.vertical_stiffness_n_per_m, "vertical_preload_n": m.vertical_preload_n,
            "oblique_stiffness_n_per_m": m.oblique_stiffness_n_per_m, "oblique_free_length_m": m.oblique_free_length_m,
            "half_span_m": m.half_span_m, "n_oblique": float(m.n_oblique), "stroke_limit_m": m.stroke_limit_m,
            "motion_ratio": motion_ratio, "reference_compression_m": reference_compression_m})

    def strut_compression(self, D, p=None):
        p = self.values if p is None else p
        return p[8] + p[7] * D

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        Kv, Pv, Kh, L0, a, n, mr, d0 = p[0], p[1], p[2], p[3], p[4], p[5], p[7], p[8]
        delta = d0 + mr * D
        L = ops.sqrt(delta * delta + a * a)
        return mr * (Pv + Kv * delta - n * Kh * (L0 / L - 1.0) * delta)

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        Kv, _, Kh, L0, a, n, _, mr, d0 = p
        delta = d0 + mr * np.asarray(D, dtype=float)
        L = np.sqrt(delta * delta + a * a)
        return {"D": mr * mr * (Kv + n * Kh - n * Kh * L0 * a * a / L ** 3), "Ddot": np.zeros(delta.shape)}

    def force_and_partials(self, D, Ddot, z=None, F_ref=None, p=None):
        """:meth:`force` and :meth:`partials` on arrays at once, L computed once (harmonic balance's inner
        loop); the same expressions, so the same floats."""
        Kv, Pv, Kh, L0, a, n, _, mr, d0 = self.values if p is None else p
        delta = d0 + mr * np.asarray(D, dtype=float)
        L = np.sqrt(delta * delta + a * a)
        F = mr * (Pv + Kv * delta - n * Kh * (L0 / L - 1.0) * delta)
        return F, {"D": mr * mr * (Kv + n * Kh - n * Kh * L0 * a * a / L ** 3), "Ddot": np.zeros(delta.shape)}

    def quasi_static_force(self, D, direction=1):
        return self.force(ARRAY, self.values, np.asarray(D, dtype=float), 0.0)

    def static_deflections(self, load_n):
        """The mechanism's static equilibrium under the strut load F / MR (quasi-static loading from
        full extension; NoEquilibriumError when none lies within the stroke)."""
        mr, d0 = self.values[7], self.values[8]
        try:
            eq = self.mechanism.static_equilibrium(load_n / mr)
        except NoEquilibriumError as exc:
            raise ParameterError(f"{self.name}: {exc}") from None
        return [(eq.compression_m - d0) / mr]

    def range_warnings(self, D):
        delta = self.strut_compression(np.asarray(D, dtype=float))
        limit = self.values[6]
        if delta.size and np.max(np.abs(delta)) > limit:
            return [f"{self.name}: strut compression {np.max(np.abs(delta)) * 1e3:.4g} mm from the horizontal "
                    f"position, beyond the stroke limit +/-{limit * 1e3:.4g} mm: outside the model"]
        return []
