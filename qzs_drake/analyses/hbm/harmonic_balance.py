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

Internal first-order states (a model with ``n_internal`` = s > 0, :mod:`~qzs_drake.analyses.hbm.model`):
M q'' = F(q, q', x_b, v_b, z), z' = G(q, q', z, x_b, v_b).  Their Fourier coefficients Z (2 H + 1, s)
are unknowns too, balanced as the first-order system they are (Krack & Gross 2019, Ch. 2):

    R_q = omega_b^2 Nabla^2 Q M^T - E+ F(E Q, omega_b E Nabla Q, x_b, v_b, E Z)
    R_z = omega_b Nabla Z - E+ G(E Q, omega_b E Nabla Q, E Z, x_b, v_b)

with the Jacobians, exact (the z columns and rows of the above; (x) the Kronecker product):

    dR_q/dZ = - E+ dF/dz E,   dR_z/dQ = - E+ [dG/dq E + omega_b dG/dq' E Nabla],
    dR_z/dZ = omega_b Nabla (x) I - E+ dG/dz E,
    dR_z/domega = (1/nu) [Nabla Z - E+ (dG/dq' . E Nabla Q)] - E+ (dG/dv_b A cos nu tau).

z is a displacement-like state here: Z is scaled by the same L, and the R_z rows are divided by
omega_ref L.  The unknown vector is

    y = [Q.reshape(-1) / L, Z.reshape(-1) / L]     (size (2 H + 1) (n + s); harmonic-major in each part)

so for s = 0 it is y = Q / L as before; :meth:`HarmonicBalance.coefficients` gives Q,
:meth:`HarmonicBalance.internal_coefficients` Z.  A model without internal states takes exactly the
code path it always did (same floats).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from qzs_drake.analyses.hbm.fourier import basis as shared_basis
from qzs_drake.analyses.hbm.fourier import embed
from qzs_drake.analyses.hbm.model import internal_state_count
from qzs_drake.errors import ComputationError


def default_samples(n_harmonics: int) -> int:
    """AFT samples per period: 4 H + 2, alias-free for a cubic force (N >= (p + 1) H + 1, Krack &
    Gross Sec. 3.3); the matrix DFT needs no power of two."""
    return 4 * n_harmonics + 2


@dataclass
class HarmonicBalance:
    """The HB problem of ``model`` at excitation amplitude ``amplitude_m`` (0-pk, m).

    ``n_harmonics``: H, harmonics of the base frequency omega / ``subharmonic`` kept;
    ``omega_ref_rad_s`` scales the frequency unknown.  ``n``: the model's coordinates, ``s``: its
    internal states (0 unless the model has ``n_internal``).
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
        self.s = internal_state_count(self.model)
        if self.s:
            s = self.s
            self.internal_residual_scale = self.omega_ref_rad_s * self.length_scale  # of the R_z rows, m/s
            rows = np.concatenate([np.tile(self.residual_scale, b.size),
                                   np.full(b.size * s, self.internal_residual_scale)])
            self._jacobian_scale = (self.length_scale / rows)[:, None]
            self._kron_nabla2_M = np.kron(self._nabla2, M)  # [k n + i, m n + j] = (Nabla^2)_km M_ij
            self._kron_nabla_I = np.kron(b.nabla, np.eye(s))

    # ------------------------------------------------------------ layout
    @property
    def size(self) -> int:
        """Number of unknowns, (2 H + 1) (n + s)."""
        return self.basis.size * (self.n + self.s)

    def coefficients(self, y) -> np.ndarray:
        """Q (2 H + 1, n) in m from the scaled unknowns y."""
        if self.s:
            return np.asarray(y, dtype=float)[:self.basis.size * self.n].reshape(self.basis.size, self.n) \
                * self.length_scale
        return np.asarray(y, dtype=float).reshape(self.basis.size, self.n) * self.length_scale

    def internal_coefficients(self, y) -> np.ndarray:
        """Z (2 H + 1, s) in m, the internal states' coefficients, from the scaled unknowns y
        ((2 H + 1, 0) for a model without internal states)."""
        y = np.asarray(y, dtype=float)
        return y[self.basis.size * self.n:].reshape(self.basis.size, self.s) * self.length_scale

    def unknowns(self, Q, Z=None) -> np.ndarray:
        """The scaled unknowns y of the coefficients Q (2 H + 1, n) and, for a model with internal states,
        Z (2 H + 1, s) (m; required then)."""
        if not self.s:
            return (np.asarray(Q, dtype=float) / self.length_scale).reshape(-1)
        if Z is None:
            raise ValueError(f"unknowns: the model has {self.s} internal state(s): pass their coefficients Z too")
        return np.concatenate([(np.asarray(Q, dtype=float) / self.length_scale).reshape(-1),
                               (np.asarray(Z, dtype=float) / self.length_scale).reshape(-1)])

    def unknowns_from(self, other: HarmonicBalance, y, factor: int = 1) -> np.ndarray:
        """This problem's unknowns for the solution y of ``other`` (the same model; base frequency
        ``factor`` times this one's, e.g. 2 for a period doubling), embedded or truncated
        (:func:`~qzs_drake.analyses.hbm.fourier.embed`), Z with Q."""
        Q = embed(other.coefficients(y), factor, self.n_harmonics)
        if not self.s:
            return self.unknowns(Q)
        return self.unknowns(Q, embed(other.internal_coefficients(y), factor, self.n_harmonics))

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
        if self.s:
            return self._initial_unknowns_internal(lam)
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

    def _initial_unknowns_internal(self, lam):
        """``initial_unknowns`` with internal states: (q0, z0) as harmonic 0 and the linearised response
        of the coupled second- and first-order equations about it, with q = q0 + Re(X e^{i w t}),
        z = z0 + Re(W e^{i w t}), x_b = Re(U e^{i w t}), U = -i A:

            [[K - w^2 M + i w C, -F_z], [-G_q - i w G_q', i w I - G_z]] [X; W]
                = [(F_xb + i w F_vb) U; (G_xb + i w G_vb) U]     (K = -F_q, C = -F_q')."""
        n, s, size = self.n, self.s, self.basis.size
        Q, Zc = np.zeros((size, n)), np.zeros((size, s))
        q0 = np.asarray(self.model.static_state(), dtype=float)
        get_z0 = getattr(self.model, "static_internal_state", None)
        z0 = np.zeros(s) if get_z0 is None else np.asarray(get_z0(), dtype=float).reshape(s)
        Q[0], Zc[0] = q0, z0
        if lam is not None:
            w = self.omega(lam)
            fs, gs = self.internal_samples(q0[None, :], np.zeros((1, n)), np.zeros(1), np.zeros(1), z0[None, :])
            S = np.empty((n + s, n + s), dtype=complex)
            S[:n, :n] = -fs.d_q[0] - w * w * self.M - 1j * w * fs.d_qdot[0]
            S[:n, n:] = -fs.d_z[0]
            S[n:, :n] = -gs.d_q[0] - 1j * w * gs.d_qdot[0]
            S[n:, n:] = 1j * w * np.eye(s) - gs.d_z[0]
            U = -1j * self.amplitude_m  # x_b = A sin = Re(-i A e^{iwt})
            rhs = np.concatenate([fs.d_xb[0] + 1j * w * fs.d_vb[0], gs.d_xb[0] + 1j * w * gs.d_vb[0]]) * U
            X = np.linalg.solve(S, rhs)
            nu = self.subharmonic
            Q[2 * nu - 1], Q[2 * nu] = X[:n].real, -X[:n].imag
            Zc[2 * nu - 1], Zc[2 * nu] = X[n:].real, -X[n:].imag
        return self.unknowns(Q, Zc)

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
        if self.s:
            return self._residual_internal(y, lam, jacobian)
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

    def internal_samples(self, q, qdot, xb, vb, z):
        """(ForceSamples, RateSamples) of a model with internal states at the samples (z: (N, s)),
        checked for the z partials the protocol asks (``ForceSamples.d_z``)."""
        fs = self.model.forces(q, qdot, xb, vb, z)
        if fs.d_z is None:
            raise TypeError(f"{getattr(self.model, 'name', 'the model')}: n_internal = {self.s} but forces(..., z) "
                            "returned no d_z (N, n, s)")
        return fs, self.model.internal_rates(q, qdot, xb, vb, z)

    def _sample_block(self, pairs) -> np.ndarray:
        """The Jacobian block of -E+ g(samples) in coefficients c: -E+ [sum_p D_p S_p], with ``pairs``
        [(D_p (N, a, b), S_p (N, 2 H + 1))] the partials of g (a components) in the samples S_p c of
        the b columns; (2 H + 1) a x (2 H + 1) b, harmonic-major on both sides.  One matrix product."""
        b = self.basis
        D0, S0 = pairs[0]
        X = D0[:, :, :, None] * S0[:, None, None, :]
        for D, S in pairs[1:]:
            X = X + D[:, :, :, None] * S[:, None, None, :]
        N, na, nb, size = X.shape
        B = (b.E_plus @ X.reshape(N, -1)).reshape(size, na, nb, size)
        return -B.transpose(0, 1, 3, 2).reshape(size * na, size * nb)

    def _residual_internal(self, y, lam, jacobian):
        """The residual and Jacobians with internal states (module docstring): rows [R_q, R_z],
        columns [Q, Z], both harmonic-major."""
        b, n, s, nu = self.basis, self.n, self.s, self.subharmonic
        L = self.length_scale
        y = np.asarray(y, dtype=float)
        Q = y[:b.size * n].reshape(b.size, n) * L
        Zc = y[b.size * n:].reshape(b.size, s) * L
        omega = self.omega(lam)
        wb = omega / nu
        q = b.E @ Q
        Edq = b.E_nabla @ Q  # dq/dtau samples (N, n)
        qd = wb * Edq
        z = b.E @ Zc
        xb, vb = self.excitation(omega)
        fs, gs = self.internal_samples(q, qd, xb, vb, z)
        n2Q = self._nabla2 @ Q
        nZ = b.nabla @ Zc
        Rq = wb * wb * n2Q @ self.M.T - b.E_plus @ fs.force
        Rz = wb * nZ - b.E_plus @ gs.rate
        zs = self.internal_residual_scale
        r = np.concatenate([(Rq / self.residual_scale).reshape(-1), (Rz / zs).reshape(-1)])
        if not jacobian:
            return r
        E, En = b.E, b.E_nabla
        J_qq = (wb * wb) * self._kron_nabla2_M + self._sample_block([(fs.d_q, E), (wb * fs.d_qdot, En)])
        J_qz = self._sample_block([(fs.d_z, E)])
        J_zq = self._sample_block([(gs.d_q, E), (wb * gs.d_qdot, En)])
        J_zz = wb * self._kron_nabla_I + self._sample_block([(gs.d_z, E)])
        J = np.block([[J_qq, J_qz], [J_zq, J_zz]]) * self._jacobian_scale
        cos = self.amplitude_m * self._cos  # dv_b/domega
        dF_dw = (fs.d_qdot @ Edq[:, :, None])[:, :, 0] / nu + fs.d_vb * cos[:, None]
        dG_dw = (gs.d_qdot @ Edq[:, :, None])[:, :, 0] / nu + gs.d_vb * cos[:, None]
        dRq = (2.0 * wb / nu) * n2Q @ self.M.T - b.E_plus @ dF_dw
        dRz = nZ / nu - b.E_plus @ dG_dw
        w_ref = self.omega_ref_rad_s
        r_lam = np.concatenate([(dRq * w_ref / self.residual_scale).reshape(-1), (dRz * (w_ref / zs)).reshape(-1)])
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

    def internal_orbit(self, y, lam, tau, E=None) -> np.ndarray:
        """z (len(tau), s) in m at phases ``tau``, as :meth:`orbit` gives q ((len(tau), 0) for s = 0);
        ``lam`` for symmetry with it (z's coefficients do not depend on it)."""
        E = self.basis.synthesis(tau) if E is None else E
        return E @ self.internal_coefficients(y)

    def signal_coefficients(self, signal, y, lam) -> np.ndarray:
        """Fourier coefficients (2 H + 1,) of a model :class:`~qzs_drake.analyses.hbm.model.Signal`."""
        b = self.basis
        omega = self.omega(lam)
        wb = omega / self.subharmonic
        if signal.source == "dof":
            c = self.coefficients(y)[:, signal.index].copy()
        elif signal.source == "internal":
            c = self.internal_coefficients(y)[:, signal.index].copy()
        else:
            c = np.zeros(b.size)
            nu = self.subharmonic
            c[2 * nu] = self.amplitude_m  # A sin(nu tau)
        D = np.linalg.matrix_power(wb * b.nabla, signal.derivative) if signal.derivative else np.eye(b.size)
        return D @ c

    @cached_property
    def odd_indices(self) -> np.ndarray:
        """Unknown indices of harmonics that are not multiples of ``subharmonic`` (the sub-harmonic block),
        of Q and of Z."""
        k = np.repeat(self.basis.harmonic_of_index, self.n)
        if self.s:
            k = np.concatenate([k, np.repeat(self.basis.harmonic_of_index, self.s)])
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
    prev_Q = prev_Z = None  # the previous amplitude's solution (Q, and Z with internal states): each step starts there
    total = 0
    for a in np.linspace(0.1 * A, A, ramp_steps):
        sub = replace(hb, amplitude_m=float(a))
        if prev_Q is None:
            y_init = sub.initial_unknowns(lam)
            Q = sub.coefficients(y_init)
            Z = sub.internal_coefficients(y_init) if sub.s else None
        else:
            Q, Z = prev_Q, prev_Z
        y_sub, it = solve_at(sub, sub.unknowns(Q, Z), lam, tol)
        prev_Q = sub.coefficients(y_sub)
        prev_Z = sub.internal_coefficients(y_sub) if sub.s else None
        total += it
    return hb.unknowns(prev_Q, prev_Z), total
