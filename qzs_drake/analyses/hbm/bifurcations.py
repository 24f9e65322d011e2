"""Bifurcations of a continued HB curve: detection, classification, location, branch switching.

Detection (Seydel, Ch. 5 and 7; Detroux et al., CMAME 296, 2015): the number of Floquet
multipliers outside the unit circle changes between two neighbouring points.  The
multiplier that crossed says which bifurcation it is:

* real, +1: a fold (limit point; the frequency turns: the tangent's lambda component changes sign);
* real, -1: a period doubling (the f/2 sub-harmonic response is born);
* a complex pair: Neimark-Sacker (a quasi-periodic response is born); if it crosses at
  exp(+-2 pi i / 3), the f/3 sub-harmonic response (a period tripling);
* real, +1 where the curve does not turn: a branch point (symmetry-breaking pitchfork).

Folds are detected from the curve itself (the tangent's lambda component changes sign, exact
for the HB equations); the others from the multipliers.

Location: regula falsi (Illinois) on the secant between the two points (each trial point
corrected onto the curve in the hyperplane orthogonal to the secant), on the test function
(fold: the tangent's lambda component; period doubling: det(Phi + I); branch point:
det(Phi - I); Neimark-Sacker: max |mu| - 1), until the bracket is narrower than
``tolerance_hz`` (default 1e-4 Hz; the issue asks 1e-3 Hz).

Branch switching at a period doubling (or tripling) of the period-nu curve: the solution is
embedded in the basis of base frequency omega / (m nu) (harmonic k becomes m k, m = 2 or 3,
:func:`~qzs_drake.analyses.hbm.fourier.embed`).  The linearised HB operator splits into the
block of harmonics that are multiples of m and the rest (``HarmonicBalance.odd_indices``: of Q
and, for a model with internal states, of Z); the bifurcation is where the rest
becomes singular, and its null vector phi is the new branch's direction (a symmetry-breaking
pitchfork of the embedded problem).  The new branch is started with the predictor
z* + ds [phi, 0] and continued; it is stopped when its sub-harmonic content vanishes again
(it has reached the other period-doubling point) or it leaves the frequency range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.hbm.continuation import correct, tangent
from qzs_drake.analyses.hbm.floquet import floquet
from qzs_drake.analyses.hbm.harmonic_balance import HarmonicBalance, NewtonFailure

KINDS = ("fold", "period_doubling", "neimark_sacker", "period_tripling", "branch_point")


@dataclass
class Bifurcation:
    kind: str
    frequency_hz: float
    branch_id: int
    y: np.ndarray
    lam: float
    multiplier: complex  # the critical multiplier at the located point
    bracket_hz: float  # width of the final bracket

    def as_dict(self) -> dict:
        finite = bool(np.isfinite(abs(self.multiplier)))
        return {"kind": self.kind, "frequency_hz": self.frequency_hz, "branch_id": self.branch_id,
                "critical_multiplier": [self.multiplier.real, self.multiplier.imag] if finite else None,
                "located_within_hz": self.bracket_hz}


def n_unstable(mu, tolerance=1e-6) -> int:
    return int(np.sum(np.abs(mu) > 1.0 + tolerance))


def classify(mu_before, mu_after) -> str:
    """Kind of bifurcation between two multiplier sets that differ in the number outside the circle."""
    unstable = mu_after if n_unstable(mu_after) > n_unstable(mu_before) else mu_before
    crit = unstable[np.argmax(np.abs(unstable))]
    if abs(crit.imag) > 1e-6 * max(1.0, abs(crit)):
        angle = abs(math.atan2(crit.imag, crit.real))
        return "period_tripling" if abs(angle - 2.0 * math.pi / 3.0) < 0.05 else "neimark_sacker"
    return "fold" if crit.real > 0 else "period_doubling"


def test_function(kind, hb, y, lam, t=None, steps=None):
    fr = floquet(hb, y, lam) if steps is None else floquet(hb, y, lam, steps)
    if kind == "fold":
        return t[-1], fr
    if kind == "period_doubling":
        return float(np.real(np.linalg.det(fr.monodromy + np.eye(fr.monodromy.shape[0])))), fr
    if kind == "branch_point":
        return float(np.real(np.linalg.det(fr.monodromy - np.eye(fr.monodromy.shape[0])))), fr
    return fr.largest_modulus - 1.0, fr


def locate(hb: HarmonicBalance, z0, z1, kind, branch_id, tolerance_hz=1e-4, max_iterations=40,
           t0=None, t1=None) -> Bifurcation:
    """Between the curve points z0 and z1 (z = [y, lambda]), the zero of the test function of ``kind``
    by the Illinois variant of regula falsi on the secant parameter (each trial point corrected onto
    the curve orthogonally to the secant), until the bracket is narrower than ``tolerance_hz``."""
    secant = z1 - z0
    d = secant / np.linalg.norm(secant)
    t_ref = t0 if t0 is not None else d

    def value(z):
        t = tangent(hb, z[:-1], z[-1], t_ref) if kind == "fold" else None
        return test_function(kind, hb, z[:-1], z[-1], t)[0]

    lo, hi, z_lo, z_hi = 0.0, 1.0, z0, z1
    g_lo, g_hi = value(z0), value(z1)
    if np.sign(g_lo) == np.sign(g_hi):  # no sign change of the smooth test function: bisect on it anyway
        g_hi = -g_lo if g_lo != 0 else 1.0
    side = 0
    for _ in range(max_iterations):
        # at a fold the frequency is stationary: both ends can have the same frequency far from it,
        # so a fold also needs the bracket itself small (1e-4 in the scaled unknowns)
        if abs(hb.frequency_hz(z_hi[-1]) - hb.frequency_hz(z_lo[-1])) < tolerance_hz and \
                (kind != "fold" or np.linalg.norm(z_hi - z_lo) < 1e-4):
            break
        mid = hi - g_hi * (hi - lo) / (g_hi - g_lo) if g_hi != g_lo else 0.5 * (lo + hi)
        if not (lo < mid < hi) or hi - lo < 1e-12:
            mid = 0.5 * (lo + hi)
        try:
            z, _ = correct(hb, z0 + mid * secant, d)
        except NewtonFailure:
            break
        g = value(z)
        if np.sign(g) == np.sign(g_lo):
            lo, z_lo, g_lo = mid, z, g
            if side == -1:
                g_hi *= 0.5  # Illinois: halve the stale end's value
            side = -1
        else:
            hi, z_hi, g_hi = mid, z, g
            if side == 1:
                g_lo *= 0.5
            side = 1
    z = z_lo if abs(g_lo) < abs(g_hi) else z_hi
    crit = None
    for steps in CHECK_STEPS:  # the located point's multipliers, finer where they do not show its kind
        mu = floquet(hb, z[:-1], z[-1], steps).multipliers
        crit = critical_multiplier(kind, mu)
        if consistent(kind, crit):
            break
    return Bifurcation(kind, hb.frequency_hz(z[-1]), branch_id, z[:-1].copy(), float(z[-1]), complex(crit),
                       abs(hb.frequency_hz(z_hi[-1]) - hb.frequency_hz(z_lo[-1])))


CHECK_STEPS = (64, 512)  # Magnus steps of the located point's monodromy: the default, then finer
CONSISTENT = 0.05  # largest distance of the critical multiplier from where its kind puts it


def critical_multiplier(kind, mu) -> complex:
    """The multiplier of ``mu`` that ``kind`` is about: the one nearest -1 (period doubling), +1 (fold,
    branch point), exp(+-2 pi i / 3) (period tripling), or the complex one nearest the unit circle
    (Neimark-Sacker; any nearest the circle if none is complex)."""
    mu = np.asarray(mu, dtype=complex)
    finite = mu[np.isfinite(mu)]
    if finite.size == 0:
        return complex(mu[0])
    target = {"period_doubling": -1.0, "fold": 1.0, "branch_point": 1.0,
              "period_tripling": complex(math.cos(2 * math.pi / 3), math.sin(2 * math.pi / 3))}.get(kind)
    if target is not None:
        distance = np.abs(finite - target)
        if kind == "period_tripling":  # either of the pair exp(+-2 pi i / 3)
            distance = np.minimum(distance, np.abs(finite - np.conj(target)))
        return complex(finite[np.argmin(distance)])
    pool = finite[np.abs(finite.imag) > 1e-6 * np.maximum(1.0, np.abs(finite))]
    pool = pool if pool.size else finite
    return complex(pool[np.argmin(np.abs(np.abs(pool) - 1.0))])


def consistent(kind, crit) -> bool:
    """The critical multiplier is where a bifurcation of ``kind`` puts it (within ``CONSISTENT``): -1 for a
    period doubling, +1 for a fold or branch point, on the unit circle and complex for Neimark-Sacker,
    at exp(+-2 pi i / 3) for a period tripling (Seydel 2010, Sec. 7.4)."""
    crit = complex(crit)
    if not np.isfinite(abs(crit)):
        return False
    if kind == "period_doubling":
        return abs(crit + 1.0) < CONSISTENT
    if kind in ("fold", "branch_point"):
        return abs(crit - 1.0) < CONSISTENT
    on_circle = abs(abs(crit) - 1.0) < CONSISTENT and abs(crit.imag) > CONSISTENT
    if kind == "period_tripling":
        return on_circle and abs(abs(math.atan2(crit.imag, crit.real)) - 2.0 * math.pi / 3.0) < 0.1
    return on_circle


def switch_direction(hb_sub: HarmonicBalance, y_embedded, lam):
    """Unit null vector (in the unknowns of ``hb_sub``) of the sub-harmonic block of dr/dy at the
    embedded solution: the direction of the branch born at the bifurcation."""
    _, J, _ = hb_sub.residual(y_embedded, lam)
    idx = hb_sub.odd_indices
    _, sv, vt = np.linalg.svd(J[np.ix_(idx, idx)])
    phi = np.zeros(hb_sub.size)
    phi[idx] = vt[-1]
    return phi / np.linalg.norm(phi), float(sv[-1] / sv[0])


def subharmonic_norm(hb_sub: HarmonicBalance, y) -> float:
    return float(np.linalg.norm(np.asarray(y)[hb_sub.odd_indices]))
