"""Floquet multipliers from the monodromy matrix along a harmonic-balance orbit.

The variational equation of the first-order form y = [q, q'] along the HB orbit, in the
phase tau = omega_b t,

    dPhi/dtau = A(tau) Phi,   A = (1/omega_b) [[0, I], [M^-1 dF/dq, M^-1 dF/dq']],   Phi(0) = I,

is integrated over one base period (tau: 0 -> 2 pi) with the fourth-order Magnus integrator
(each step an exact matrix exponential: stable on stiff orbits, where explicit RK4 overflows;
:func:`monodromy`).  All step matrices are formed at once (A at the 2 m + 1 half-step phases,
vectorised), and their product is taken pairwise in a log-depth tree.  The eigenvalues of Phi(2 pi) are the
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
velocity reversals, where A jumps and the integrator converges only about linearly) make the default 64 steps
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


# Pade [6/6] coefficients of exp (Higham 2005, SIAM J. Matrix Anal. Appl. 26:1179, Table 2.1 / Eq. 2.3)
_PADE6 = (1.0, 0.5, 5.0 / 44.0, 1.0 / 66.0, 1.0 / 792.0, 1.0 / 15840.0, 1.0 / 665280.0)


def expm_batch(X: np.ndarray) -> np.ndarray:
    """exp(X_k) for a stack X (m, d, d): scaling and squaring with the [6/6] Pade approximant, each
    matrix scaled to a 1-norm <= 1/2 (truncation error below 1e-16 there; Higham 2005) and squared back
    on its own.  Vectorised over the stack (scipy's expm costs ~15 ms for 64 small matrices)."""
    X = np.asarray(X, dtype=float)
    m, d, _ = X.shape
    norm = np.abs(X).sum(axis=1).max(axis=1)
    if not np.all(np.isfinite(norm)):
        return np.full(X.shape, np.nan)
    with np.errstate(divide="ignore"):
        s = np.where(norm > 0.5, np.ceil(np.log2(np.maximum(norm, 1e-300) / 0.5)), 0.0).astype(int)
    Xs = X * np.exp2(-s.astype(float))[:, None, None]
    c = _PADE6
    I = np.eye(d)
    X2 = Xs @ Xs
    X4 = X2 @ X2
    X6 = X4 @ X2
    U = Xs @ (c[1] * I + c[3] * X2 + c[5] * X4)
    V = c[0] * I + c[2] * X2 + c[4] * X4 + c[6] * X6
    R = np.linalg.solve(V - U, V + U)
    for i in range(int(s.max()) if m else 0):
        sel = s > i
        R[sel] = R[sel] @ R[sel]
    return R


def step_matrices(hb, y, lam, steps: int = DEFAULT_STEPS) -> tuple:
    """(A at the 2 ``steps`` + 1 half-step phases, h) of the variational equation over one base period."""
    h = 2.0 * math.pi / steps
    tau = np.arange(2 * steps + 1) * (0.5 * h)
    return state_matrices(hb, y, lam, tau, hb.basis.uniform_synthesis(2 * steps, half_steps=True)), h


def monodromy(hb, y, lam, steps: int = DEFAULT_STEPS) -> np.ndarray:
    """Phi(2 pi) by the fourth-order Magnus integrator with Simpson's rule, ``steps`` uniform steps in tau:

        Phi_k = exp(h/6 (A_0 + 4 A_1/2 + A_1) - h^2/12 [A_0, A_1])

    (Blanes, Casas, Oteo & Ros, Phys. Rep. 470:151, 2009, Sec. 5.3; Iserles & Norsett 1999).  Each step
    is an exact exponential, so a stiff orbit (a strongly damped quasi-static motion with multipliers
    ~exp(-2300), a 1e-6 kg mass on a damper, a stuck tanh-friction contact) gives multipliers that decay
    (to 0 when they underflow) instead of the explicit RK4 step's growth |1 + z + ... + z^4/24| >> 1
    (:func:`monodromy_rk4`, kept for the tests' cross-check).  Same sampling of A as RK4: 2 steps + 1
    force evaluations."""
    A, h = step_matrices(hb, y, lam, steps)
    A0, Am, A1 = A[0:-1:2], A[1::2], A[2::2]
    Omega = (h / 6.0) * (A0 + 4.0 * Am + A1) - (h * h / 12.0) * (A0 @ A1 - A1 @ A0)
    return tree_product(expm_batch(Omega))


def monodromy_rk4(hb, y, lam, steps: int = DEFAULT_STEPS) -> np.ndarray:
    """Phi(2 pi) by the classical RK4 scheme, ``steps`` uniform steps (explicit: unstable on stiff orbits,
    h |lambda| > 2.8; the reference the tests hold :func:`monodromy` to on smooth orbits)."""
    A, h = step_matrices(hb, y, lam, steps)
    A0, Am, A1 = A[0:-1:2], A[1::2], A[2::2]
    d = A.shape[1]
    K2 = Am + (0.5 * h) * (Am @ A0)
    K3 = Am + (0.5 * h) * (Am @ K2)
    K4 = A1 + h * (A1 @ K3)
    P = (h / 6.0) * (A0 + 2.0 * (K2 + K3) + K4)
    P += np.eye(d)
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
