"""``viscous``: a linear dashpot, F = c dD/dt (seed 000 Fig. 5: F_d = c (x_b' - x')).

Between a body and the base it is the isolator's own damping; between a body and
``ground`` it is damping to the lab (air, a bearing: F = -c v on the body).
"""

from __future__ import annotations

import numpy as np

from qzs_drake.elements.base import Element, Parameter
from qzs_drake.elements.registry import register


@register
class Viscous(Element):
    TYPE = "viscous"
    ROLE = "damper"
    DESCRIPTION = "linear viscous damper F = c dD/dt"
    CITATION = "seed 000, Fig. 5"
    CALIBRATION = "viscous_damping"
    LINEAR_IN_RATE = True
    PARAMETERS = (Parameter("c_n_s_per_m", "N s/m", "c_n_s_per_mm", 1e3, low=0.0, high=1e9),)

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        return p[0] * Ddot

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        shape = np.shape(Ddot)
        return {"D": np.zeros(shape), "Ddot": np.full(shape, p[0])}
