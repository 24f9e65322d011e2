"""``coulomb``: dry friction of constant size, F = F_c tanh(dD/dt / v_s) (seed 000 Fig. 5).

Seed 000 writes F_c = mu m g sgn(x_b' - x'); sgn is smoothed by tanh with a stated
velocity scale v_s (the force reaches 76 % of F_c at v_s, 99.9 % at 4 v_s).  ``F_c`` is a
force (N): a file may give ``mu`` instead, which the model turns into mu m g with the mass
of the body above (``qzs_drake.params.model``).  In a quasi-static test the friction
slides: F = +-F_c.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.elements.base import Element, Parameter
from qzs_drake.elements.registry import register


@register
class Coulomb(Element):
    TYPE = "coulomb"
    ROLE = "damper"
    DESCRIPTION = "tanh-smoothed Coulomb friction F = F_c tanh(dD/dt / v_s)"
    CITATION = "seed 000, Fig. 5"
    CALIBRATION = "coulomb_friction"
    PARAMETERS = (
        Parameter("friction_force_n", "N", "friction_force_n", 1.0, low=0.0, high=1e7),
        Parameter("velocity_scale_m_s", "m/s", "velocity_scale_mm_s", 1e-3, low=0.0, low_inclusive=False,
                  high=10.0, default=1e-3),
    )

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        return p[0] * ops.tanh(Ddot / p[1])

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        Fc, vs = p
        s = np.tanh(np.asarray(Ddot, dtype=float) / vs)
        return {"D": np.zeros(s.shape), "Ddot": Fc * (1.0 - s * s) / vs}

    def quasi_static_force(self, D, direction=1):
        return np.full(np.shape(D), self.values[0] * float(np.sign(direction)))
