"""Floquet multipliers from the monodromy matrix along a harmonic-balance orbit.

The variational equation of the first-order form y = [q, q'] along the HB orbit, in the
phase tau = omega_b t,

    dPhi/dtau = A(tau) Phi,   A = (1/omega_b) [[0, I], [M^-1 dF/dq, M^-1 dF/dq']],   Phi(0) = I,

is integrated over one base period (tau: 0 -> 2 pi) with the classical RK4 scheme.  All
step matrices are formed at once (A at the 2 m + 1 stage phases, vectorised), and their
product is taken pairwise in a log-depth tree.  The eigenvalues of Phi(2 pi) are the
Floquet multipliers (Peletan et al., Nonlinear Dyn 72:671, 2013; Krack & Gross 2019
Sec. 5.3; the notes' comparison with Hill's method: no eigenvalue sorting, a multiplier
at -1 shows directly).  The orbit is stable when every multiplier lies inside the unit
circle.

With internal first-order states z (a model with ``n_internal`` = s > 0, z' = G(q, q', z, x_b, v_b))
the variational equation is on [q, q', z], of dimension 2 n + s:

    A = (1/omega_b) [[0, I, 0], [M^-1 dF/dq, M^-1 dF/dq', M^-1 dF/dz], [dG/dq, dG/dq', dG/dz]].

The stability tolerance is the same (|mu| <= 1 + 1e-6 counts as stable).  A multiplier exactly 1
would mean a periodic solution of the variational equation, i.e. a singular HB Jacobian (a
fold or branch point, or a neutral internal state as z' = D' without decay, which harmonic
balance cannot solve for either); on a regular HB solution the internal states' multipliers lie
strictly inside (for Bouc-Wen a z perturbation alone changes by exp(int dG/dz dt) per period,
dG/dz = -beta |D'| - gamma D' sgn z: close to 1 for small loops, not on the circle).  Fast or
non-smooth internal states (a relaxation time short against the period; Bouc-Wen's kinks at the
velocity reversals, where A jumps and RK4 converges only about linearly) make the default 64 steps
less accurate, ~1e-3 in the multipliers (tests/test_hbm_internal_states.py): pass ``steps``
where that matters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

DEFAULT_STEPS = 64  # multiplier error ~3e-7 (seed 000) to ~4e-6 (road quarter car) against 2048 steps


@dataclass(frozen=True)
class FloquetResult:
    multipliers: np.ndarray  # complex, sorted by modulus, largest first
    monodromy: np.ndarray

    @property
    def largest_modulus(self) -> float:
        return float(np.abs(self.multipliers[0]))

    @property
    def largest(self) -> complex:
        return complex(self.multipliers[0])

    def stable(self, tolerance: float = 1e-6) -> bool:
        return self.largest_modulus < 1.0 + tolerance


def state_matrices(hb, y, lam, tau, E=None) -> np.ndarray:
    """A(tau) (len(tau), 2n, 2n) of the variational equation along the HB orbit ((len(tau), 2n + s,
    2n + s) with internal states)."""
    if getattr(hb, "s", 0):
        return _state_matrices_internal(hb, y, lam, tau, E)
    n = hb.n
    q, qd, xb, vb = hb.orbit(y, lam, tau, E)
    fs = hb.model.forces(q, qd, xb, vb)
    wb = hb.omega(lam) / hb.subharmonic
    A = np.zeros((len(tau), 2 * n, 2 * n))
    if n == 1:
        A[:, 0, 1] = 1.0 / wb
        A[:, 1, 0] = fs.d_q[:, 0, 0] * (hb.Minv[0, 0] / wb)
        A[:, 1, 1] = fs.d_qdot[:, 0, 0] * (hb.Minv[0, 0] / wb)
        return A
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = np.einsum("ij,tjk->tik", hb.Minv, fs.d_q)
    A[:, n:, n:] = np.einsum("ij,tjk->tik", hb.Minv, fs.d_qdot)
    return A / wb


def _state_matrices_internal(hb, y, lam, tau, E=None) -> np.ndarray:
    """A(tau) on [q, q', z] (module docstring)."""
    n, s = hb.n, hb.s
    E = hb.basis.synthesis(tau) if E is None else E
    q, qd, xb, vb = hb.orbit(y, lam, tau, E)
    z = hb.internal_orbit(y, lam, tau, E)
    fs, gs = hb.internal_samples(q, qd, xb, vb, z)
    wb = hb.omega(lam) / hb.subharmonic
    A = np.zeros((len(tau), 2 * n + s, 2 * n + s))
    A[:, :n, n:2 * n] = np.eye(n)
    A[:, n:2 * n, :n] = np.einsum("ij,tjk->tik", hb.Minv, fs.d_q)
    A[:, n:2 * n, n:2 * n] = np.einsum("ij,tjk->tik", hb.Minv, fs.d_qdot)
    A[:, n:2 * n, 2 * n:] = np.einsum("ij,tjk->tik", hb.Minv, fs.d_z)
    A[:, 2 * n:, :n] = gs.d_q
    A[:, 2 * n:, n:2 * n] = gs.d_qdot
    A[:, 2 * n:, 2 * n:] = gs.d_z
    return A / wb


def tree_product(P: np.ndarray) -> np.ndarray:
    """P[m-1] @ ... @ P[1] @ P[0] by pairwise products (log2 m batched matmuls)."""
    while P.shape[0] > 1:
        if P.shape[0] % 2:
            P = np.concatenate([P, np.eye(P.shape[1])[None]], axis=0)
        P = P[1::2] @ P[0::2]
    return P[0]


def monodromy(hb, y, lam, steps: int = DEFAULT_STEPS) -> np.ndarray:
    """Phi(2 pi) by RK4 with ``steps`` uniform steps in tau."""
    h = 2.0 * math.pi / steps
    tau = np.arange(2 * steps + 1) * (0.5 * h)
    A = state_matrices(hb, y, lam, tau, hb.basis.uniform_synthesis(2 * steps, half_steps=True))
    A0, Am, A1 = A[0:-1:2], A[1::2], A[2::2]
    d = A.shape[1]
    I = np.eye(d)
    # RK4 step matrix, expanded: P = I + h A0/6 + h Am (2 I + h A0)/3 ... written as the stages
    K2 = Am + (0.5 * h) * (Am @ A0)
    K3 = Am + (0.5 * h) * (Am @ K2)
    K4 = A1 + h * (A1 @ K3)
    P = (h / 6.0) * (A0 + 2.0 * (K2 + K3) + K4)
    P += I
    return tree_product(P)


def floquet(hb, y, lam, steps: int = DEFAULT_STEPS) -> FloquetResult:
    """Floquet multipliers of the HB orbit (y, lambda) over its base period."""
    with np.errstate(over="ignore", invalid="ignore"):
        Phi = monodromy(hb, y, lam, steps)
        mu = None
        if Phi.shape == (2, 2):  # closed form (numpy's eigvals costs ~100 us of overhead for a 2 x 2)
            half_tr = 0.5 * (Phi[0, 0] + Phi[1, 1])
            root = np.sqrt(complex(half_tr * half_tr - (Phi[0, 0] * Phi[1, 1] - Phi[0, 1] * Phi[1, 0])))
            mu = np.array([half_tr + root, half_tr - root])
    if not np.all(np.isfinite(Phi)):
        # so unstable that the monodromy overflows: report the multipliers as infinite (unstable)
        mu = np.full(Phi.shape[0], np.inf + 0j)
    elif mu is None or not np.all(np.isfinite(mu)):
        mu = np.linalg.eigvals(Phi)
    order = np.argsort(-np.abs(mu), kind="stable")
    return FloquetResult(mu[order], Phi)
