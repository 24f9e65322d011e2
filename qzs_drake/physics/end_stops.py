"""Bump and rebound stops of a suspension: progressive elastomer springs at the travel ends.

Law (at the wheel, wheel travel d from static, compression positive):

    F(d) = +(k1 e + k3 e^3),  e = d - c_bump     for d > c_bump      (bump stop pushes the body up)
    F(d) = -(k1 e + k3 e^3),  e = -d - c_rebound for d < -c_rebound  (rebound stop pulls it down)
    F(d) = 0                                      in between

with the rate rising from k1 at first contact (k1 + 3 k3 e^2 further in): the progressive
curve of a microcellular polyurethane (MPU) jounce bumper or a rubber rebound buffer.
Beyond ``usable_compression_m`` the elastomer is nearly solid; the law is not valid there
and results carry a warning (``qzs_drake.analyses.validity``).

Works on floats, numpy arrays and AutoDiffXd (no branch on the derivative part).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _value(x):
    return x if isinstance(x, (float, int, np.floating)) else x.value()


@dataclass(frozen=True)
class StopSide:
    """One stop: contact at ``clearance_m`` of wheel travel from static; rate k1 (N/m) and
    progressive term k3 (N/m^3); usable compression (m) before the elastomer is solid."""

    clearance_m: float
    rate_n_per_m: float
    progressive_n_per_m3: float
    usable_compression_m: float

    def force_n(self, penetration_m):
        """k1 e + k3 e^3 for e > 0, else 0 (N; e in m)."""
        e = penetration_m
        if isinstance(e, np.ndarray):
            e = np.maximum(e, 0.0)
            return self.rate_n_per_m * e + self.progressive_n_per_m3 * e ** 3
        if _value(e) <= 0.0:
            return 0.0 * e
        return self.rate_n_per_m * e + self.progressive_n_per_m3 * e * e * e

    def stiffness_n_per_m(self, penetration_m):
        """d(force)/d(penetration) = k1 + 3 k3 e^2 for e > 0, else 0 (N/m; e in m, arrays too)."""
        e = np.maximum(np.asarray(penetration_m, dtype=float), 0.0)
        return np.where(e > 0.0, self.rate_n_per_m + 3.0 * self.progressive_n_per_m3 * e * e, 0.0)


@dataclass(frozen=True)
class EndStops:
    """Bump (compression) and rebound (extension) stops, at the wheel (see the module docstring)."""

    bump: StopSide
    rebound: StopSide
    source: str = ""

    def force_n(self, travel_m):
        """Stop force at the wheel (N), up on the body in bump, down in rebound."""
        if isinstance(travel_m, np.ndarray) or isinstance(travel_m, (list, tuple)):
            d = np.asarray(travel_m, dtype=float)
            return self.bump.force_n(d - self.bump.clearance_m) - self.rebound.force_n(-d - self.rebound.clearance_m)
        v = _value(travel_m)
        if v > self.bump.clearance_m:
            return self.bump.force_n(travel_m - self.bump.clearance_m)
        if v < -self.rebound.clearance_m:
            return -self.rebound.force_n(-travel_m - self.rebound.clearance_m)
        return 0.0 * travel_m

    def stiffness_n_per_m(self, travel_m):
        """Tangent stiffness of the stops at the wheel, d(force_n)/d(travel) (N/m; arrays too)."""
        d = np.asarray(travel_m, dtype=float)
        return self.bump.stiffness_n_per_m(d - self.bump.clearance_m) \
            + self.rebound.stiffness_n_per_m(-d - self.rebound.clearance_m)
