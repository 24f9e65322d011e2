"""The harmonic-balance equations with AFT, analytic Jacobians (also in omega), scaled unknowns.

For a model M q'' = F(q, q', x_b, v_b) (:mod:`qzs_drake.analyses.hbm.model`) excited at
x_b = A sin(omega t), a periodic response of period nu 2 pi / omega (nu = 1; nu = 2 or 3
for the f/2 and f/3 sub-harmonic responses) is sought in the phase tau = omega_b t,
omega_b = omega / nu, as real Fourier coefficients Q (2 H + 1, n)
(:class:`~qzs_drake.analyses.hbm.fourier.FourierBasis`).  The residual (Krack & Gross
2019, Eq. 3.5, AFT Sec. 3.3)

    R(Q, omega) = omega_b^2 Nabla^2 Q M^T - E+ F(E Q, omega_b E Nabla Q, x_b(tau), v_b(tau))

with x_b = A sin(nu tau), v_b = A omega cos(nu tau).  Its Jacobians, exact:

    dR/dQ     = omega_b^2 Nabla^2 (x) M - E+ [dF/dq E + omega_b dF/dq' E Nabla]
    dR/domega = (1/nu) [2 omega_b Nabla^2 Q M^T - E+ (dF/dq' . E Nabla Q)] - E+ (dF/dv_b A cos nu tau)

Scaling (Krack & Gross Sec. 4.3): the unknowns are y = Q / L with L the excitation
amplitude (m) and lambda = omega / omega_ref; the residual of coordinate i is divided
by M_ii omega_ref^2 L.  Everything the continuation sees is O(1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from qzs_drake.analyses.hbm.fourier import basis as shared_basis
from qzs_drake.errors import ComputationError


def default_samples(n_harmonics: int) -> int:
    """AFT samples per period: 4 H + 2, alias-free for a cubic force (N >= (p + 1) H + 1, Krack &
    Gross Sec. 3.3); the matrix DFT needs no power of two."""
    return 4 * n_harmonics + 2


@dataclass
class HarmonicBalance:
    """The HB problem of ``model`` at excitation amplitude ``amplitude_m`` (0-pk, m).

    ``n_harmonics``: H, harmonics of the base frequency omega / ``subharmonic`` kept;
    ``omega_ref_rad_s`` scales the frequency unknown.
    """

    model: object
    amplitude_m: float
    n_harmonics: int = 9
    subharmonic: int = 1
    omega_ref_rad_s: float = 2.0 * math.pi * 10.0
    n_samples: int | None = None
    evaluations: int = field(default=0, init=False)

    def __post_init__(self):
        if not (math.isfinite(self.amplitude_m) and self.amplitude_m > 0):
            raise ValueError(f"amplitude_m: must be a finite number > 0, got {self.amplitude_m!r}")
        if self.subharmonic not in (1, 2, 3):
            raise ValueError(f"subharmonic: 1, 2 or 3, got {self.subharmonic!r}")
        if self.n_samples is None:
            self.n_samples = default_samples(self.n_harmonics)
        self.basis = shared_basis(self.n_harmonics, self.n_samples)
        self.n = int(self.model.n_dof)
        M = np.asarray(self.model.mass_matrix, dtype=float)
        self.M = M
        self.Minv = np.linalg.inv(M)
        self.length_scale = float(self.amplitude_m)
        self.residual_scale = np.diag(M) * self.omega_ref_rad_s ** 2 * self.length_scale  # (n,)
        b = self.basis
        self._nabla2 = b.nabla @ b.nabla
        nu = self.subharmonic
        self._sin = np.sin(nu * b.tau)
        self._cos = np.cos(nu * b.tau)
        self._jacobian_scale = (self.length_scale / np.tile(self.residual_scale, b.size))[:, None]

    # ------------------------------------------------------------ layout
    @property
    def size(self) -> int:
        return self.basis.size * self.n

    def coefficients(self, y) -> np.ndarray:
        """Q (2 H + 1, n) in m from the scaled unknowns y."""
        return np.asarray(y, dtype=float).reshape(self.basis.size, self.n) * self.length_scale

    def unknowns(self, Q) -> np.ndarray:
        return (np.asarray(Q, dtype=float) / self.length_scale).reshape(-1)

    def omega(self, lam) -> float:
        """Excitation frequency (rad/s) of the scaled parameter lambda."""
        return float(lam) * self.omega_ref_rad_s

    def lam(self, frequency_hz) -> float:
        return 2.0 * math.pi * float(frequency_hz) / self.omega_ref_rad_s

    def frequency_hz(self, lam) -> float:
        return self.omega(lam) / (2.0 * math.pi)

    def initial_unknowns(self, lam=None) -> np.ndarray:
        """The static state as harmonic 0 plus, at ``lam``, the linearised response about it as the
        forcing harmonic: a start for Newton."""
        Q = np.zeros((self.basis.size, self.n))
        q0 = np.asarray(self.model.static_state(), dtype=float)
        Q[0] = q0
        if lam is not None:
            w = self.omega(lam)
            fs = self.model.forces(q0[None, :], np.zeros((1, self.n)), np.zeros(1), np.zeros(1))
            K, C = -fs.d_q[0], -fs.d_qdot[0]
            Z = K - w * w * self.M + 1j * w * C  # (K - w^2 M + i w C) X = (dF/dxb + i w dF/dvb) U
            rhs = (fs.d_xb[0] + 1j * w * fs.d_vb[0]) * (-1j * self.amplitude_m)  # x_b = A sin = Re(-i A e^{iwt})
            X = np.linalg.solve(Z, rhs)
            nu = self.subharmonic
            Q[2 * nu - 1] = X.real
            Q[2 * nu] = -X.imag
        return self.unknowns(Q)

    # ------------------------------------------------------------ excitation
    def excitation(self, omega, tau=None):
        """(x_b, v_b) at the AFT phases (or at ``tau``) for excitation frequency omega (rad/s)."""
        A, nu = self.amplitude_m, self.subharmonic
        if tau is None:
            return A * self._sin, A * omega * self._cos
        return A * np.sin(nu * tau), A * omega * np.cos(nu * tau)

    # ------------------------------------------------------------ residual
    def residual(self, y, lam, jacobian: bool = True):
        """Scaled residual r, and (``jacobian``) dr/dy, dr/dlambda."""
        self.evaluations += 1
        if self.n == 1:
            return self._residual_1dof(y, lam, jacobian)
        b, n = self.basis, self.n
        Q = self.coefficients(y)
        omega = self.omega(lam)
        wb = omega / self.subharmonic
        q = b.E @ Q
        dQ = b.nabla @ Q
        qd = wb * (b.E @ dQ)
        xb, vb = self.excitation(omega)
        fs = self.model.forces(q, qd, xb, vb)
        R = wb * wb * (self._nabla2 @ Q) @ self.M.T - b.E_plus @ fs.force
        r = (R / self.residual_scale).reshape(-1)
        if not jacobian:
            return r
        # dR/dQ, block (i, j) = omega_b^2 M_ij Nabla^2 - E+ [dF_i/dq_j E + omega_b dF_i/dq'_j E Nabla]
        size, scale = b.size, self._jacobian_scale
        if n == 1:
            J = wb * wb * self.M[0, 0] * self._nabla2 - b.E_plus @ (fs.d_q[:, 0, 0, None] * b.E
                                                                   + wb * fs.d_qdot[:, 0, 0, None] * b.E_nabla)
        else:
            J4 = np.empty((size, n, size, n))
            for i in range(n):
                for j in range(n):
                    J4[:, i, :, j] = wb * wb * self.M[i, j] * self._nabla2 - b.E_plus @ (
                        fs.d_q[:, i, j, None] * b.E + wb * fs.d_qdot[:, i, j, None] * b.E_nabla)
            J = J4.reshape(self.size, self.size)
        J = J * scale
        # dR/domega
        Edq = b.E @ dQ  # dq/dtau samples (N, n)
        dF_dw = (fs.d_qdot @ Edq[:, :, None])[:, :, 0] / self.subharmonic \
            + fs.d_vb * (self.amplitude_m * self._cos)[:, None]
        dR_dw = (2.0 * wb / self.subharmonic) * (self._nabla2 @ Q) @ self.M.T - b.E_plus @ dF_dw
        r_lam = (dR_dw * self.omega_ref_rad_s / self.residual_scale).reshape(-1)
        return r, J, r_lam

    def _residual_1dof(self, y, lam, jacobian):
        """The same residual and Jacobians for n = 1 on 1-D arrays (fewer numpy calls: this is the
        inner loop; tests check it against finite differences)."""
        b = self.basis
        L = self.length_scale
        c = np.asarray(y, dtype=float) * L
        omega = lam * self.omega_ref_rad_s
        nu = self.subharmonic
        wb = omega / nu
        m = self.M[0, 0]
        q = b.E @ c
        dq_dtau = b.E_nabla @ c
        xb, vb = self.excitation(omega)
        fs = self.model.forces(q[:, None], (wb * dq_dtau)[:, None], xb, vb)
        n2c = self._nabla2 @ c
        s_r = self.residual_scale[0]
        r = (wb * wb * m * n2c - b.E_plus @ fs.force[:, 0]) / s_r
        if not jacobian:
            return r
        kq, kv = fs.d_q[:, 0, 0], fs.d_qdot[:, 0, 0]
        J = (wb * wb * m) * self._nabla2 - b.E_plus @ (kq[:, None] * b.E + (wb * kv)[:, None] * b.E_nabla)
        J *= L / s_r
        dF_dw = kv * dq_dtau / nu + fs.d_vb[:, 0] * (self.amplitude_m * self._cos)
        r_lam = ((2.0 * wb * m / nu) * n2c - b.E_plus @ dF_dw) * (self.omega_ref_rad_s / s_r)
        return r, J, r_lam

    # ------------------------------------------------------------ the orbit in time
    def orbit(self, y, lam, tau, E=None):
        """(q, qdot, x_b, v_b) at phases ``tau`` (rad of the base frequency), exact trigonometric
        interpolation of the coefficients (``E``: the synthesis matrix at ``tau``, if at hand)."""
        Q = self.coefficients(y)
        omega = self.omega(lam)
        wb = omega / self.subharmonic
        E = self.basis.synthesis(tau) if E is None else E
        q = E @ Q
        qd = wb * (E @ (self.basis.nabla @ Q))
        xb, vb = self.excitation(omega, tau)
        return q, qd, xb, vb

    def signal_coefficients(self, signal, y, lam) -> np.ndarray:
        """Fourier coefficients (2 H + 1,) of a model :class:`~qzs_drake.analyses.hbm.model.Signal`."""
        b = self.basis
        omega = self.omega(lam)
        wb = omega / self.subharmonic
        if signal.source == "dof":
            c = self.coefficients(y)[:, signal.index].copy()
        else:
            c = np.zeros(b.size)
            nu = self.subharmonic
            c[2 * nu] = self.amplitude_m  # A sin(nu tau)
        D = np.linalg.matrix_power(wb * b.nabla, signal.derivative) if signal.derivative else np.eye(b.size)
        return D @ c

    @cached_property
    def odd_indices(self) -> np.ndarray:
        """Unknown indices of harmonics that are not multiples of ``subharmonic`` (the sub-harmonic block)."""
        k = np.repeat(self.basis.harmonic_of_index, self.n)
        return np.flatnonzero(k % self.subharmonic != 0)


class NewtonFailure(ComputationError):
    """Newton did not converge (the caller decides: smaller step, fallback, error; escaping to a
    command line it is a computation failure, exit 3)."""


def newton(fun, z0, tol: float = 1e-10, max_iterations: int = 12, residual_tol: float | None = None,
           quadratic_step: float | None = None):
    """Plain Newton on ``fun(z) -> (g, dg/dz)``; returns (z, iterations).  Converged when the
    residual is below ``residual_tol`` (default ``tol``; scaled units) -- checked before a step, so
    quadratic convergence costs no extra solve -- or when a step is below ``tol`` relative to z and
    the residual below 1e3 ``tol``.  Raises NewtonFailure.  ``newton.last_jacobian`` keeps the last
    Jacobian evaluated (the continuation's tangent reuses it).  ``quadratic_step``: also accept the
    iterate after a step smaller than this (relative), without evaluating it: Newton converges
    quadratically, so its error is about the step squared (the continuation uses 1e-5)."""
    z = np.array(z0, dtype=float)
    rtol = tol if residual_tol is None else residual_tol
    dz = np.zeros_like(z)
    for it in range(1, max_iterations + 1):
        g, Jg = fun(z)
        newton.last_jacobian = Jg
        gmax = np.abs(g).max()
        if not np.isfinite(gmax):
            raise NewtonFailure(f"non-finite residual at iteration {it}")
        if gmax <= rtol and it > 1:
            return z, it - 1
        try:
            dz = np.linalg.solve(Jg, -g)
        except np.linalg.LinAlgError:
            raise NewtonFailure(f"singular Jacobian at iteration {it}") from None
        z += dz
        step = np.abs(dz).max() / max(1.0, np.abs(z).max())
        if (step <= tol and gmax <= 1e3 * tol) or (quadratic_step is not None and step <= quadratic_step):
            return z, it
    raise NewtonFailure(f"no convergence in {max_iterations} iterations (last step {np.max(np.abs(dz)):.3g})")


def solve_at(hb: HarmonicBalance, y0, lam, tol: float = 1e-10, max_iterations: int = 30):
    """The HB solution at fixed lambda by Newton from ``y0``; returns (y, iterations)."""

    def fun(y):
        r, J, _ = hb.residual(y, lam)
        return r, J

    return newton(fun, y0, tol, max_iterations)


def solve_from_rest(hb: HarmonicBalance, lam, ramp_steps: int = 8, tol: float = 1e-10):
    """The HB solution at ``lam`` from the static state: Newton from the linearised response; if
    that fails, the excitation amplitude is ramped up from a tenth in ``ramp_steps`` steps
    (natural continuation in amplitude).  Returns (y, iterations)."""
    try:
        return solve_at(hb, hb.initial_unknowns(lam), lam, tol)
    except NewtonFailure:
        pass
    from dataclasses import replace

    A = hb.amplitude_m
    prev_Q = None  # the previous amplitude's solution: each step starts from it
    total = 0
    for a in np.linspace(0.1 * A, A, ramp_steps):
        sub = replace(hb, amplitude_m=float(a))
        Q = sub.coefficients(sub.initial_unknowns(lam)) if prev_Q is None else prev_Q
        y_sub, it = solve_at(sub, sub.unknowns(Q), lam, tol)
        prev_Q = sub.coefficients(y_sub)
        total += it
    return hb.unknowns(prev_Q), total
