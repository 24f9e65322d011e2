"""``polynomial_spring``: F = k D + k2 D^2 + k3 D^3, a spring whose law departs from linear.

A hardening or softening coil, a magnet pair, a QZS linkage declared linear: the
calibration's ``nonlinear_stiffness`` effect adds it beside a ``linear_spring`` (with k = 0)
to carry the k2 and k3 terms (measurement format, Additions).
"""

from __future__ import annotations

import numpy as np

from qzs_drake.elements.base import ARRAY, Element, Parameter
from qzs_drake.elements.registry import register


@register
class PolynomialSpring(Element):
    TYPE = "polynomial_spring"
    ROLE = "spring"
    DESCRIPTION = "polynomial spring F = k D + k2 D^2 + k3 D^3"
    CALIBRATION = "nonlinear_stiffness"
    PARAMETERS = (
        Parameter("stiffness_n_per_m", "N/m", "k_n_per_mm", 1e3, low=-1e12, high=1e12, default=0.0),
        Parameter("k2_n_per_m2", "N/m^2", "k2_n_per_mm2", 1e6, low=-1e18, high=1e18, default=0.0),
        Parameter("k3_n_per_m3", "N/m^3", "k3_n_per_mm3", 1e9, low=-1e24, high=1e24, default=0.0),
    )

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        k, k2, k3 = p[0], p[1], p[2]
        return ((k3 * D + k2) * D + k) * D

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        k, k2, k3 = p
        D = np.asarray(D, dtype=float)
        return {"D": k + (2.0 * k2 + 3.0 * k3 * D) * D, "Ddot": np.zeros(D.shape)}

    def quasi_static_force(self, D, direction=1):
        return self.force(ARRAY, self.values, np.asarray(D, dtype=float), 0.0)
