"""``edge_friction``: friction inside coned disks, proportional to their force (DIN EN 16984).

DIN EN 16984 (friction of a single disc spring, edge friction factor w_R): the force while
loading is F/(1 - w), while unloading F/(1 + w).  This element is the part beyond the
frictionless spring force F_ref of the spring it names (option ``spring``), with sgn
smoothed by tanh:

    F_R - F_ref = F_ref (1 / (1 - w sigma) - 1),   sigma = tanh(dD/dt / v_s).

It sits between the same nodes as that spring.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.checks import ParameterError
from qzs_drake.elements.base import Element, Parameter
from qzs_drake.elements.registry import register


@register
class EdgeFriction(Element):
    TYPE = "edge_friction"
    ROLE = "damper"
    DESCRIPTION = "DIN EN 16984 edge friction: F_ref (1/(1 - w tanh(dD/dt / v_s)) - 1)"
    CITATION = "DIN EN 16984:2017, friction of disc springs"
    CALIBRATION = "spring_edge_friction"
    REFERENCE = True
    OPTIONS = {"spring": None}
    PARAMETERS = (
        Parameter("friction_coefficient", "-", "w", 1.0, low=0.0, high=0.5),
        Parameter("velocity_scale_m_s", "m/s", "velocity_scale_mm_s", 1e-3, low=0.0, low_inclusive=False,
                  high=10.0, default=1e-3),
    )

    def check(self, where):
        if not self.options.get("spring"):
            raise ParameterError(f"{where}.spring: edge_friction names the spring whose force it reads")

    @property
    def spring(self) -> str:
        return self.options["spring"]

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        w, vs = p[0], p[1]
        return F_ref * (1.0 / (1.0 - w * ops.tanh(Ddot / vs)) - 1.0)

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        w, vs = p
        s = np.tanh(np.asarray(Ddot, dtype=float) / vs)
        ds = (1.0 - s * s) / vs
        F = np.asarray(F_ref, dtype=float)
        return {"D": np.zeros(s.shape), "Ddot": F * w / (1.0 - w * s) ** 2 * ds, "F_ref": 1.0 / (1.0 - w * s) - 1.0}

    def quasi_static_force_on(self, F_ref, direction=1):
        """The sliding value F_ref (1/(1 -+ w) - 1) along a quasi-static path (arrays)."""
        w = self.values[0]
        return np.asarray(F_ref, dtype=float) * (1.0 / (1.0 - w * float(np.sign(direction))) - 1.0)
