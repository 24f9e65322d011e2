"""``bouc_wen``: smooth hysteresis with one internal state (Bouc 1967; Wen 1976).

    F  = alpha k D + (1 - alpha) k z
    z' = A D' - beta |D'| |z|^(n-1) z - gamma D' |z|^n

(Ismail, Ikhouane & Rodellar, "The hysteresis Bouc-Wen model, a survey", Arch. Comput.
Methods Eng. 16:161, 2009, Eq. 1-2.)  z is a displacement-like hysteretic state; loaded
steadily it saturates at z_u = (A / (beta + gamma))^(1/n), so (1 - alpha) k z_u is the
largest hysteretic force.  Parametrised here by that ultimate displacement z_u
(``yield_displacement_m``), with A = 1, beta = b / z_u^n and gamma = (1 - b) / z_u^n for a
shape fraction b = beta / (beta + gamma) in [0, 1] (b = 0.5: the classic loop; b = 1:
linear unloading).  Rate-independent: a loop's shape depends on the path, not the speed.
Dry friction with elastic pre-sliding, wire-rope and elastomer isolators, the stick-slip of
a guide.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.elements.base import Element, Parameter, value_of
from qzs_drake.elements.registry import register


@register
class BoucWen(Element):
    TYPE = "bouc_wen"
    ROLE = "hysteresis"
    DESCRIPTION = "Bouc-Wen hysteresis F = alpha k D + (1 - alpha) k z, one internal state z"
    CITATION = "Wen 1976; Ismail, Ikhouane & Rodellar 2009, Eqs. 1-2"
    CALIBRATION = None  # prediction-only: the calibration has no hysteresis effect yet (docs/calibration.md)
    N_STATES = 1
    STATE_NAMES = ("z_m",)
    PARAMETERS = (
        Parameter("stiffness_n_per_m", "N/m", "k_n_per_mm", 1e3, low=0.0, low_inclusive=False, high=1e12),
        Parameter("alpha", "-", "alpha", 1.0, low=0.0, high=1.0, default=0.0,
                  description="post-yield to pre-yield stiffness ratio"),
        Parameter("yield_displacement_m", "m", "yield_displacement_mm", 1e-3, low=0.0, low_inclusive=False,
                  high=10.0, description="ultimate hysteretic displacement z_u"),
        Parameter("shape_fraction", "-", "shape_fraction", 1.0, low=0.0, high=1.0, default=0.5,
                  description="beta / (beta + gamma)"),
        Parameter("exponent", "-", "exponent", 1.0, low=1.0, high=20.0, default=1.0, description="n"),
    )

    def _coefficients(self, p):
        zu, b, n = p[2], p[3], value_of(p[4])  # the exponent is a float (AutoDiffXd has no AD ** AD)
        scale = 1.0 / zu ** n
        return b * scale, (1.0 - b) * scale, n

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        k, alpha = p[0], p[1]
        return alpha * k * D + (1.0 - alpha) * k * z[0]

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        k, alpha = p[0], p[1]
        shape = np.shape(D)
        return {"D": np.full(shape, alpha * k), "Ddot": np.zeros(shape), "z": np.full(shape + (1,), (1.0 - alpha) * k)}

    def state_rates(self, ops, p, D, Ddot, z):
        beta, gamma, n = self._coefficients(p)
        zz = z[0]
        az = ops.abs(zz)
        if n == 1.0:
            return (Ddot - beta * ops.abs(Ddot) * zz - gamma * Ddot * az,)
        return (Ddot - beta * ops.abs(Ddot) * az ** (n - 1.0) * zz - gamma * Ddot * az ** n,)

    def state_partials(self, p, D, Ddot, z):
        beta, gamma, n = self._coefficients(p)
        Ddot = np.asarray(Ddot, dtype=float)
        zz = np.asarray(z[0], dtype=float)
        az = np.abs(zz)
        azn1 = np.ones_like(az) if n == 1.0 else az ** (n - 1.0)
        d_Ddot = 1.0 - beta * np.sign(Ddot) * azn1 * zz - gamma * az * azn1
        d_z = -n * azn1 * (beta * np.abs(Ddot) + gamma * Ddot * np.sign(zz))
        return {"D": np.zeros(Ddot.shape + (1,)), "Ddot": d_Ddot[..., None], "z": d_z[..., None, None]}

    def hysteretic_path(self, D_path, z0: float = 0.0):
        """z (m) along a quasi-static path of compressions ``D_path`` (arrays, in order) from z0:
        the rate-independent law dz = (1 - beta sgn(dD) |z|^(n-1) z - gamma |z|^n) dD, integrated
        by RK4 in sub-steps of at most z_u / 50, a sub-step that crosses z = 0 (the kink of |z|)
        split there (error below 1e-7 z_u)."""
        beta, gamma, n = self._coefficients(self.values)
        D_path = np.asarray(D_path, dtype=float).reshape(-1)
        z = np.empty(D_path.shape)
        zz = float(z0)

        def slope(zv, s):
            az = abs(zv)
            return 1.0 - beta * s * az ** (n - 1.0) * zv - gamma * az ** n

        def rk4(zv, h, s):
            k1 = slope(zv, s)
            k2 = slope(zv + 0.5 * h * k1, s)
            k3 = slope(zv + 0.5 * h * k2, s)
            k4 = slope(zv + h * k3, s)
            return zv + h * (k1 + 2.0 * (k2 + k3) + k4) / 6.0

        zu = self.values[2]
        prev = D_path[0] if D_path.size else 0.0
        for i, Di in enumerate(D_path):
            steps = max(1, int(np.ceil(abs(Di - prev) / (0.02 * zu))))
            dD = (Di - prev) / steps
            s = np.sign(dD)
            for _ in range(steps):
                new = rk4(zz, dD, s)
                if zz != 0.0 and new != 0.0 and (new > 0.0) != (zz > 0.0):
                    # |z| has a kink at z = 0: step to it (the secant's share of dD), then on
                    share = zz / (zz - new)
                    zz = rk4(zz, share * dD, s)
                    new = rk4(zz, (1.0 - share) * dD, s)
                zz = new
            z[i] = zz
            prev = Di
        return z

    def quasi_static_force(self, D, direction=1):
        """Along a monotone path from D = 0 (the rest state) to each D."""
        D = np.asarray(D, dtype=float)
        k, alpha = self.values[0], self.values[1]
        flat = D.reshape(-1)
        order = np.argsort(flat)
        z = np.empty(flat.shape)
        # from 0 upward for D >= 0 and from 0 downward for D < 0
        pos = order[flat[order] >= 0.0]
        neg = order[flat[order] < 0.0][::-1]
        for idx in (pos, neg):
            if idx.size:
                path = np.concatenate([[0.0], flat[idx]])
                z[idx] = self.hysteretic_path(path)[1:]
        return (alpha * k * flat + (1.0 - alpha) * k * z).reshape(D.shape)

    def rest_force(self, D):
        """At rest the hysteresis is relaxed (z = 0: a rig loaded and shaken settles so, as its
        friction does): the elastic part alpha k D."""
        return self.values[1] * self.values[0] * np.asarray(D, dtype=float)

    def initial_states(self, D_static):
        """z = 0 at rest (relaxed; see :meth:`rest_force`): z' = D' there to first order, so the
        rest state linearises smoothly."""
        return (0.0,)

    def largest_force_n(self) -> float:
        return (1.0 - self.values[1]) * self.values[0] * self.values[2]
