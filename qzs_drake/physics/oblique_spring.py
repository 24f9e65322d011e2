"""Exact force law of the oblique-spring QZS mechanism: one vertical spring plus n oblique springs.

Geometry (seed 001, Sec. 3.1, Fig. 9; four oblique springs per the seed digest).  The
mechanism sits between the strut's upper and lower bodies.  ``n`` identical oblique
springs (stiffness K_h each, free length L0) join the upper body at the strut axis to the
lower body at a horizontal half-span ``a``.  Coordinate used here:

    delta = strut compression measured from the *horizontal position* (m),

positive when the strut is shortened (the wheel moves up towards the body).  At
``delta = 0`` the oblique springs are horizontal with length ``a``; their length is
``L = sqrt(delta^2 + a^2)``.  They are compressed (L < L0) and push outwards, so along the
strut axis they add a negative stiffness.  The vertical spring (stiffness K_v) carries
the force ``P_v`` at the horizontal position (its preload there).

Resisting (strut-extending) force, the exact vector sum of the springs (no small-angle
or cubic approximation):

    f(delta) = P_v + K_v delta - n K_h (L0 / L - 1) delta                     (1)
    K(delta) = df/ddelta = K_v + n K_h - n K_h L0 a^2 / L^3                     (2)

so the stiffness is smallest at the horizontal position,

    K_min = K(0) = K_v - n K_h (L0 / a - 1),                                   (3)

and ``f - P_v`` is odd in ``delta``: the law is symmetric about the horizontal position.
(It becomes asymmetric about the *equilibrium* when the load differs from P_v.)

Seed form.  Seed 001 measures ``x`` from the configuration where the oblique springs are
at their free length, ``x = h0 + delta`` with ``h0 = sqrt(L0^2 - a^2)``, and sizes the
vertical spring so that it is unloaded there, i.e. ``P_v = K_v h0``.  With
``x_hat = x / L0``, ``gamma = a / L0`` and (digest correction) ``alpha = K_h / K_v``:

    f_hat = x_hat + 4 alpha (sqrt(1-gamma^2) - x_hat) ([x_hat^2 - 2 x_hat sqrt(1-gamma^2) + 1]^(-1/2) - 1)   (Eq. 9)
    K_hat = 1 + 4 alpha (1 - gamma^2 / (x_hat^2 - 2 x_hat sqrt(1-gamma^2) + 1)^(3/2))                      (Eq. 5)
    gamma_QZS = 4 alpha / (4 alpha + 1)                                                                  (Eq. 6)
    alpha_QZS = gamma / (4 (1 - gamma))                                                                  (Eq. 7)
    d_hat = gamma sqrt([1 / (1 - K0_hat (1 - gamma))]^(2/3) - 1)  (at alpha = alpha_QZS)                 (Eq. 8)

The seed writes alpha = K_v/K_h (its own Table 2, K_h/K_v = 4.3/14.24, needs K_h/K_v) and
drops the alpha in Eq. 4 that Eq. 9 has; both are corrected here (seed digest).  The "4"
is the number of oblique springs; ``n_oblique`` generalises it.  These forms are for
checking (tests compare them with Eqs. 1-2); the systems use Eqs. 1-2.

All quantities are SI (m, N, N/m).  ``force_n`` and ``stiffness_n_per_m`` accept floats,
numpy arrays and Drake's AutoDiffXd.
"""

from __future__ import annotations

from qzs_drake.checks import ParameterError

import math
from dataclasses import dataclass

import numpy as np


class NoEquilibriumError(ParameterError):
    """A load that the mechanism cannot carry in a stable configuration within its stroke.  A ParameterError (an InputError, exit 2: the
    load or the geometry asked for is not one the rig can take), and so a ValueError."""


@dataclass(frozen=True)
class Equilibrium:
    """One static equilibrium under a given strut load."""

    compression_m: float  # delta, from the horizontal position, positive = compressed
    stiffness_n_per_m: float
    stable: bool  # positive tangent stiffness (a dead load is statically stable)


def _finite_positive(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ValueError(f"ObliqueSpringMechanism: {name} must be a finite number > 0, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class ObliqueSpringMechanism:
    """One vertical spring plus ``n_oblique`` identical oblique springs (exact geometry).

    Parameters (SI):
      vertical_stiffness_n_per_m  K_v
      vertical_preload_n          P_v, the vertical spring's force at the horizontal position
      oblique_stiffness_n_per_m   K_h, of each oblique spring
      oblique_free_length_m       L0, free length of each oblique spring
      half_span_m                 a, horizontal distance of the oblique springs' lower ends
                                  from the strut axis (their length when horizontal)
      n_oblique                   number of oblique springs (seed 001: 4)
      stroke_limit_m              usable stroke either side of the horizontal position
    """

    vertical_stiffness_n_per_m: float
    vertical_preload_n: float
    oblique_stiffness_n_per_m: float
    oblique_free_length_m: float
    half_span_m: float
    n_oblique: int = 4
    stroke_limit_m: float = 0.1

    def __post_init__(self):
        _finite_positive("vertical_stiffness_n_per_m", self.vertical_stiffness_n_per_m)
        _finite_positive("oblique_stiffness_n_per_m", self.oblique_stiffness_n_per_m)
        _finite_positive("oblique_free_length_m", self.oblique_free_length_m)
        _finite_positive("half_span_m", self.half_span_m)
        _finite_positive("stroke_limit_m", self.stroke_limit_m)
        if not isinstance(self.vertical_preload_n, (int, float)) or not math.isfinite(self.vertical_preload_n):
            raise ValueError(
                f"ObliqueSpringMechanism: vertical_preload_n must be finite, got {self.vertical_preload_n!r}")
        if not isinstance(self.n_oblique, int) or isinstance(self.n_oblique, bool) or self.n_oblique < 1:
            raise ValueError(f"ObliqueSpringMechanism: n_oblique must be an integer >= 1, got {self.n_oblique!r}")
        if self.oblique_free_length_m <= self.half_span_m:
            raise ValueError(
                "ObliqueSpringMechanism: oblique_free_length_m must exceed half_span_m (otherwise the "
                f"oblique springs are not compressed when horizontal and give no negative stiffness); "
                f"got L0 {self.oblique_free_length_m!r} <= a {self.half_span_m!r}")

    # ------------------------------------------------------------ constructors
    @classmethod
    def from_seed_table(cls, K_v_n_per_mm, K_h_n_per_mm, L0_mm, a_mm, P_v_n=None, n_oblique=4,
                        stroke_limit_mm=100.0):
        """From seed-style numbers (N/mm, mm, N).  ``P_v_n=None``: P_v = K_v h0 (seed sizing)."""
        K_v = K_v_n_per_mm * 1e3
        L0, a = L0_mm * 1e-3, a_mm * 1e-3
        if P_v_n is None:
            P_v_n = K_v * math.sqrt(max(L0 * L0 - a * a, 0.0))
        return cls(K_v, float(P_v_n), K_h_n_per_mm * 1e3, L0, a, n_oblique, stroke_limit_mm * 1e-3)

    @classmethod
    def from_dimensionless(cls, alpha, gamma, L0_m, K_v_n_per_m, n_oblique=4, stroke_limit_m=0.1):
        """Seed 001 sizing: alpha = K_h/K_v, gamma = a/L0, vertical spring free where L = L0."""
        a = gamma * L0_m
        return cls(K_v_n_per_m, K_v_n_per_m * L0_m * math.sqrt(1.0 - gamma * gamma),
                   alpha * K_v_n_per_m, L0_m, a, n_oblique, stroke_limit_m)

    # ------------------------------------------------------------------ shape
    @property
    def alpha(self) -> float:
        """K_h / K_v (seed 001's alpha, corrected per the digest)."""
        return self.oblique_stiffness_n_per_m / self.vertical_stiffness_n_per_m

    @property
    def gamma(self) -> float:
        """a / L0 = cos(theta) of the oblique springs at their free length."""
        return self.half_span_m / self.oblique_free_length_m

    @property
    def free_height_m(self) -> float:
        """h0 = sqrt(L0^2 - a^2): offset from horizontal at which the oblique springs are free."""
        L0, a = self.oblique_free_length_m, self.half_span_m
        return math.sqrt(L0 * L0 - a * a)

    @property
    def oblique_preload_n(self) -> float:
        """P_h = K_h (L0 - a): compression force of each oblique spring when horizontal."""
        return self.oblique_stiffness_n_per_m * (self.oblique_free_length_m - self.half_span_m)

    @property
    def minimum_stiffness_n_per_m(self) -> float:
        """K_min = K_v - n K_h (L0/a - 1), at the horizontal position (Eq. 3)."""
        return (self.vertical_stiffness_n_per_m
                - self.n_oblique * self.oblique_stiffness_n_per_m
                * (self.oblique_free_length_m / self.half_span_m - 1.0))

    # ------------------------------------------------------------------ law
    def oblique_force_n(self, compression_m):
        """Axial (strut-extending) force of the n oblique springs together (N); float/array/AutoDiffXd."""
        d = compression_m
        a, L0 = self.half_span_m, self.oblique_free_length_m
        L = (d * d + a * a) ** 0.5
        return -self.n_oblique * self.oblique_stiffness_n_per_m * (L0 / L - 1.0) * d

    def vertical_force_n(self, compression_m):
        """Force of the vertical spring (N)."""
        return self.vertical_preload_n + self.vertical_stiffness_n_per_m * compression_m

    def force_n(self, compression_m):
        """Total strut-extending force f(delta) (N), Eq. 1; float, numpy array or AutoDiffXd."""
        return self.vertical_force_n(compression_m) + self.oblique_force_n(compression_m)

    def stiffness_n_per_m(self, compression_m):
        """Tangent stiffness K(delta) = df/ddelta (N/m), Eq. 2."""
        d = compression_m
        a, L0 = self.half_span_m, self.oblique_free_length_m
        L2 = d * d + a * a
        nk = self.n_oblique * self.oblique_stiffness_n_per_m
        return self.vertical_stiffness_n_per_m + nk - nk * L0 * a * a / (L2 * L2 ** 0.5)

    # ------------------------------------------------------------- equilibria
    def equilibria_for_load(self, load_n: float, within_stroke: bool = True) -> list[Equilibrium]:
        """Every delta with f(delta) = load_n, ascending (1 or 3 of them).

        Exact: f = F  <=>  [(P_v - F) + (K_v + n K_h) delta] L = n K_h L0 delta, squared into a
        quartic in delta; the squaring's spurious roots are discarded and the rest polished.
        """
        F = float(load_n)
        if not math.isfinite(F):
            raise ValueError(f"equilibria_for_load: load_n must be finite, got {load_n!r}")
        a, L0 = self.half_span_m, self.oblique_free_length_m
        nk = self.n_oblique * self.oblique_stiffness_n_per_m
        A = self.vertical_preload_n - F
        B = self.vertical_stiffness_n_per_m + nk
        C = nk * L0
        # (A + B d)^2 (d^2 + a^2) - C^2 d^2 = 0
        p = np.polynomial.polynomial
        lhs = p.polymul(p.polymul([A, B], [A, B]), [a * a, 0.0, 1.0])
        lhs = p.polysub(lhs, [0.0, 0.0, C * C])
        roots = p.polyroots(lhs)
        scale = max(a, L0)
        force_scale = max(abs(F), abs(self.vertical_preload_n), nk * a, 1.0)
        found = []
        for r in roots:
            if abs(r.imag) > 1e-6 * scale:
                continue
            d = float(r.real)
            for _ in range(6):  # Newton on the unsquared law
                k = self.stiffness_n_per_m(d)
                if k == 0.0:
                    break
                d -= (self.force_n(d) - F) / k
            if abs(self.force_n(d) - F) > 1e-8 * force_scale:
                continue  # spurious root of the squared equation
            if within_stroke and abs(d) > self.stroke_limit_m:
                continue
            if any(abs(d - e) < 1e-9 * scale for e in found):
                continue
            found.append(d)
        return [Equilibrium(d, float(self.stiffness_n_per_m(d)), bool(self.stiffness_n_per_m(d) > 0.0))
                for d in sorted(found)]

    def static_equilibrium(self, load_n: float) -> Equilibrium:
        """The equilibrium reached by loading the strut quasi-statically from full extension.

        f rises from -inf, so the first root in ascending delta is where the slowly growing
        load first meets the force law: a stable configuration (or a fold).  If the load lies
        in a negative-stiffness dip there may be a second, more compressed stable
        equilibrium as well (see ``equilibria_for_load``): that is the bistable case.

        Raises NoEquilibriumError naming the parameters when no stable equilibrium lies
        within +/- stroke_limit_m.
        """
        eqs = [e for e in self.equilibria_for_load(load_n, within_stroke=False) if e.stable]
        if not eqs or abs(eqs[0].compression_m) > self.stroke_limit_m:
            where = f"{eqs[0].compression_m * 1e3:.1f} mm" if eqs else "nowhere"
            raise NoEquilibriumError(
                f"oblique-spring mechanism: no stable static equilibrium under a strut load of "
                f"{load_n:.1f} N within the stroke limit +/-{self.stroke_limit_m * 1e3:.1f} mm "
                f"(the first stable equilibrium is at {where} from the horizontal position); "
                f"vertical_preload_n = {self.vertical_preload_n:.1f} N is too far from the load "
                f"(or vertical_stiffness_n_per_m / stroke_limit_m too small)")
        return eqs[0]

    def qzs_band(self, threshold_n_per_m: float) -> tuple[float, float]:
        """(delta_lo, delta_hi): the contiguous range about the horizontal position where
        K(delta) < threshold_n_per_m.  Exact, from Eq. 2: L^3 < n K_h L0 a^2 / (K_v + n K_h - K_thr).
        Returns (0, 0) if even K_min is not below the threshold; the band is not clipped to the
        stroke limit."""
        nk = self.n_oblique * self.oblique_stiffness_n_per_m
        if self.minimum_stiffness_n_per_m >= threshold_n_per_m:
            return (0.0, 0.0)
        denom = self.vertical_stiffness_n_per_m + nk - threshold_n_per_m
        if denom <= 0.0:
            return (-math.inf, math.inf)
        L = (nk * self.oblique_free_length_m * self.half_span_m ** 2 / denom) ** (1.0 / 3.0)
        half = math.sqrt(max(L * L - self.half_span_m ** 2, 0.0))
        return (-half, half)

    def negative_stiffness_band(self) -> tuple[float, float]:
        """Range of delta with K < 0 (empty (0, 0) if K_min >= 0)."""
        return self.qzs_band(0.0)

    def force_deflection_curve(self, n_points: int = 401, stroke_m=None):
        """(delta, force, stiffness) arrays over +/- stroke (default the stroke limit)."""
        s = self.stroke_limit_m if stroke_m is None else float(stroke_m)
        d = np.linspace(-s, s, int(n_points))
        return d, self.force_n(d), self.stiffness_n_per_m(d)


# ---------------------------------------------------------------------------------------
# Seed 001's dimensionless forms (with alpha = K_h/K_v), kept for checking the exact law.
def seed_dimensionless_force(x_hat, alpha, gamma, n_oblique=4):
    """f_hat(x_hat) of seed 001 Eq. 9 (= Eq. 4 with the alpha the seed dropped)."""
    c = math.sqrt(1.0 - gamma * gamma)
    x = np.asarray(x_hat, dtype=float)
    return x + n_oblique * alpha * (c - x) * ((x * x - 2.0 * x * c + 1.0) ** -0.5 - 1.0)


def seed_dimensionless_stiffness(x_hat, alpha, gamma, n_oblique=4):
    """K_hat(x_hat) of seed 001 Eq. 5."""
    c = math.sqrt(1.0 - gamma * gamma)
    x = np.asarray(x_hat, dtype=float)
    return 1.0 + n_oblique * alpha * (1.0 - gamma * gamma / (x * x - 2.0 * x * c + 1.0) ** 1.5)


def gamma_qzs(alpha, n_oblique=4):
    """gamma_QZS = 4 alpha / (4 alpha + 1), seed 001 Eq. 6: zero stiffness at the horizontal position."""
    return n_oblique * alpha / (n_oblique * alpha + 1.0)


def alpha_qzs(gamma, n_oblique=4):
    """alpha_QZS = gamma / (4 (1 - gamma)), seed 001 Eq. 7."""
    return gamma / (n_oblique * (1.0 - gamma))


def seed_qzs_travel(K0_hat, gamma):
    """d_hat of seed 001 Eq. 8: half-width (over L0) of the band where K_hat < K0_hat, at alpha_QZS."""
    return gamma * math.sqrt((1.0 / (1.0 - K0_hat * (1.0 - gamma))) ** (2.0 / 3.0) - 1.0)


GAMMA_OPT = (2.0 / 3.0) ** 1.5  # seed 001 Sec. 3.1: maximiser of Eq. 8 for K0_hat = 1 only (digest)
