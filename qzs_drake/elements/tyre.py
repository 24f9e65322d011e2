"""``tyre``: a tyre on the road, a unilateral spring and damper (seed 001 Eq. 10).

    F = max(0, k_t c + c_t c'),  c = c_0 + D,   if c > 0;  0 otherwise

with D = z_road - z_wheel from the reference positions and c_0 (``preload_compression_m``)
the tyre's compression there (the static one, for a quarter car written from its static
equilibrium).  The tyre never pulls: when c is used up the wheel leaves the road, and a
damped tyre cannot pull while it recovers either.

On arrays (harmonic balance) the kink at lift-off is smoothed,
F = (u + sqrt(u^2 + eps^2)) / 2 with u = k_t c + c_t c' and eps = ``smoothing_n``, so
Newton and the Floquet analysis see a smooth law; in contact it equals the exact law to
eps^2 / (4 u).  A lift-off converges slowly in H: the orbit check says so.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.elements.base import ARRAY, Element, OrbitVerdict, Parameter
from qzs_drake.elements.registry import register


@register
class Tyre(Element):
    TYPE = "tyre"
    ROLE = "contact"
    DESCRIPTION = "unilateral tyre: max(0, k_t c + c_t c'), c = c_0 + D"
    CITATION = "seed 001, Eq. 10"
    PARAMETERS = (
        Parameter("stiffness_n_per_m", "N/m", "stiffness_n_per_mm", 1e3, low=0.0, low_inclusive=False, high=1e10),
        Parameter("damping_n_s_per_m", "N s/m", "damping_n_s_per_m", 1.0, low=0.0, high=1e7, default=0.0),
        Parameter("preload_compression_m", "m", "preload_compression_mm", 1e-3, low=-10.0, high=10.0, default=0.0),
        Parameter("smoothing_n", "N", "smoothing_n", 1.0, low=0.0, high=1e6, default=0.0,
                  description="harmonic balance's smoothing of the lift-off kink"),
    )

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        k, c, c0, eps = p[0], p[1], p[2], p[3]
        if ops is ARRAY:
            u = k * (c0 + D) + c * Ddot
            if eps > 0.0:
                return 0.5 * (u + np.sqrt(u * u + eps * eps))
            return np.where((c0 + D > 0.0) & (u > 0.0), u, 0.0)
        comp = c0 + D
        if comp <= 0.0:
            return 0.0 * comp
        f = k * comp + c * Ddot
        return f if f > 0.0 else 0.0 * f

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        k, c, c0, eps = p
        D = np.asarray(D, dtype=float)
        u = k * (c0 + D) + c * np.asarray(Ddot, dtype=float)
        if eps > 0.0:
            slope = 0.5 * (1.0 + u / np.sqrt(u * u + eps * eps))
        else:
            slope = ((c0 + D > 0.0) & (u > 0.0)).astype(float)
        return {"D": k * slope, "Ddot": c * slope}

    def quasi_static_force(self, D, direction=1):
        k, _, c0, _ = self.values
        return np.maximum(k * (c0 + np.asarray(D, dtype=float)), 0.0)

    def static_deflections(self, load_n):
        k, _, c0, _ = self.values
        return [load_n / k - c0] if load_n > 0 else None

    def lift_off_fraction(self, D, Ddot) -> float:
        k, c, c0, _ = self.values
        u = k * (c0 + np.asarray(D, dtype=float)) + c * np.asarray(Ddot, dtype=float)
        return float(np.mean(u < 0.0)) if u.size else 0.0

    def orbit_verdict(self, D, Ddot):
        share = self.lift_off_fraction(D, Ddot)
        if share > 0.0:
            return OrbitVerdict((f"the tyre lifts off ({share * 100:.3g} % of the period; smoothed contact): "
                                 f"harmonics converge slowly here, see h_change_db",))
        return OrbitVerdict()
