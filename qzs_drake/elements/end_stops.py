"""``end_stops``: a suspension's bump and rebound stops, progressive elastomer springs.

    F(D) = +(k1 e + k3 e^3),  e = D - c_bump        for D > c_bump      (bump)
    F(D) = -(k1 e + k3 e^3),  e = -D - c_rebound    for D < -c_rebound  (rebound)
    F(D) = 0 in between

(``qzs_drake.physics.end_stops``: the rate rises from k1 at first contact, as a
microcellular polyurethane jounce bumper or a rubber rebound buffer does.)  D is the
element's compression from its reference (a quarter car's static position).  Past a
stop's usable compression the elastomer is solid: a warning.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.elements.base import ARRAY, Element, OrbitVerdict, Parameter
from qzs_drake.elements.registry import register
from qzs_drake.physics.end_stops import EndStops as EndStopsLaw
from qzs_drake.physics.end_stops import StopSide


def _side_parameters(side):
    return (
        Parameter(f"{side}_clearance_m", "m", f"{side}_clearance_mm", 1e-3, low=0.0, low_inclusive=False, high=10.0),
        Parameter(f"{side}_rate_n_per_m", "N/m", f"{side}_rate_n_per_mm", 1e3, low=0.0, low_inclusive=False,
                  high=1e9),
        Parameter(f"{side}_progressive_n_per_m3", "N/m^3", f"{side}_progressive_n_per_mm3", 1e9, low=0.0,
                  high=1e15),
        Parameter(f"{side}_usable_compression_m", "m", f"{side}_usable_compression_mm", 1e-3, low=0.0,
                  low_inclusive=False, high=10.0),
    )


@register
class EndStops(Element):
    TYPE = "end_stops"
    ROLE = "contact"
    DESCRIPTION = "bump and rebound stops: progressive elastomer springs past a clearance"
    PARAMETERS = _side_parameters("bump") + _side_parameters("rebound")
    OPTIONS = {"source": None}

    @property
    def law(self) -> EndStopsLaw:
        v = self.values
        return EndStopsLaw(StopSide(*v[0:4]), StopSide(*v[4:8]), self.options.get("source", ""))

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        cb, kb, k3b = p[0], p[1], p[2]
        cr, kr, k3r = p[4], p[5], p[6]
        if ops is ARRAY:
            eb = np.maximum(D - cb, 0.0)
            er = np.maximum(-D - cr, 0.0)
            return (kb * eb + k3b * eb ** 3) - (kr * er + k3r * er ** 3)
        eb, er = D - cb, -D - cr
        if eb > 0.0:
            return kb * eb + k3b * eb * eb * eb
        if er > 0.0:
            return -(kr * er + k3r * er * er * er)
        return 0.0 * D

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        D = np.asarray(D, dtype=float)
        eb = np.maximum(D - p[0], 0.0)
        er = np.maximum(-D - p[4], 0.0)
        k = np.where(eb > 0.0, p[1] + 3.0 * p[2] * eb * eb, 0.0) + np.where(er > 0.0, p[5] + 3.0 * p[6] * er * er, 0.0)
        return {"D": k, "Ddot": np.zeros(D.shape)}

    def force_and_partials(self, D, Ddot, z=None, F_ref=None, p=None):
        """:meth:`force` and :meth:`partials` on arrays at once (harmonic balance's inner loop): where no
        sample touches a stop both are exactly 0, without evaluating the laws."""
        p = self.values if p is None else p
        D = np.asarray(D, dtype=float)
        if D.size and float(np.max(D)) <= p[0] and float(np.min(D)) >= -p[4]:
            return np.zeros(D.shape), {"D": np.zeros(D.shape), "Ddot": np.zeros(D.shape)}
        return self.force(ARRAY, p, D, Ddot), self.partials(p, D, Ddot)

    def quasi_static_force(self, D, direction=1):
        return self.force(ARRAY, self.values, np.asarray(D, dtype=float), 0.0)

    def range_warnings(self, D):
        D = np.asarray(D, dtype=float)
        out = []
        if not D.size:
            return out
        for side, value, (c, usable) in (("bump (compression)", float(D.max()), (self.values[0], self.values[3])),
                                         ("rebound (extension)", -float(D.min()), (self.values[4], self.values[7]))):
            past = value - c
            if past > usable:
                out.append(f"{self.name}: travel reaches {value * 1e3:.4g} mm in {side}, {past * 1e3:.3g} mm into "
                           f"the stop, beyond its usable compression of {usable * 1e3:.3g} mm (the elastomer would be "
                           f"solid; outside the model's range)")
        return out

    def contact_fraction(self, D) -> float:
        """Share of the samples in contact with a stop."""
        D = np.asarray(D, dtype=float)
        return float(np.mean((D > self.values[0]) | (D < -self.values[4]))) if D.size else 0.0

    def orbit_verdict(self, D, Ddot):
        return OrbitVerdict(tuple(self.range_warnings(D)))
