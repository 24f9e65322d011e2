"""``maxwell``: a spring in series with a dashpot, one internal state (a Maxwell element).

    F = k (D - z),      c z' = F   =>   z' = (k / c) (D - z)

with z the dashpot's compression (m).  The simplest viscoelastic law: an elastomer mount's
frequency-dependent stiffness and loss, a hydraulic mount's relaxation.  On a harmonic of
omega its complex stiffness is k i omega tau / (1 + i omega tau), tau = c / k: a dashpot c
at low frequency, a spring k at high.  At rest the dashpot has relaxed (z = D, no force).
(Ferry, Viscoelastic Properties of Polymers, 3rd ed., Wiley 1980, Ch. 3.)
"""

from __future__ import annotations

import numpy as np

from qzs_drake.elements.base import Element, Parameter
from qzs_drake.elements.registry import register


@register
class Maxwell(Element):
    TYPE = "maxwell"
    ROLE = "damper"
    DESCRIPTION = "Maxwell element: spring k in series with dashpot c, F = k (D - z), z' = (k / c)(D - z)"
    CITATION = "Ferry 1980, Ch. 3"
    N_STATES = 1
    STATE_NAMES = ("z_m",)
    PARAMETERS = (
        Parameter("stiffness_n_per_m", "N/m", "k_n_per_mm", 1e3, low=0.0, low_inclusive=False, high=1e12),
        Parameter("c_n_s_per_m", "N s/m", "c_n_s_per_mm", 1e3, low=0.0, low_inclusive=False, high=1e9),
    )

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        return p[0] * (D - z[0])

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        shape = np.shape(D)
        return {"D": np.full(shape, p[0]), "Ddot": np.zeros(shape), "z": np.full(shape + (1,), -p[0])}

    def state_rates(self, ops, p, D, Ddot, z):
        return (p[0] / p[1] * (D - z[0]),)

    def state_partials(self, p, D, Ddot, z):
        shape = np.shape(D)
        rate = p[0] / p[1]
        return {"D": np.full(shape + (1,), rate), "Ddot": np.zeros(shape + (1,)), "z": np.full(shape + (1, 1), -rate)}

    def initial_states(self, D_static):
        """Relaxed at rest: the dashpot has taken up the whole compression."""
        return (float(D_static),)
