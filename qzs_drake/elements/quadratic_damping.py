"""``quadratic_damping``: velocity-squared damping, F = c2 dD/dt |dD/dt| (c2 in N s^2/m^2).

Turbulent flow through an orifice, air drag on a plate (a calibration effect of the
measurement format's vocabulary).
"""

from __future__ import annotations

import numpy as np

from qzs_drake.elements.base import Element, Parameter
from qzs_drake.elements.registry import register


@register
class QuadraticDamping(Element):
    TYPE = "quadratic_damping"
    ROLE = "damper"
    DESCRIPTION = "quadratic damper F = c2 dD/dt |dD/dt|"
    CALIBRATION = "quadratic_damping"
    PARAMETERS = (Parameter("c2_n_s2_per_m2", "N s^2/m^2", "c2_n_s2_per_m2", 1.0, low=0.0, high=1e9),)

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        return p[0] * Ddot * ops.abs(Ddot)

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        Ddot = np.asarray(Ddot, dtype=float)
        return {"D": np.zeros(Ddot.shape), "Ddot": 2.0 * p[0] * np.abs(Ddot)}
