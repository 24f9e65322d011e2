"""Harmonic balance with internal first-order states z (Maxwell element, Bouc-Wen hysteresis, a smooth
nonlinear relaxation), against closed forms and independent numerics (scipy time integration):

* a Maxwell element's transmissibility against its complex stiffness, to 1e-9;
* dR/dy and dR/dlambda against central finite differences;
* Floquet multipliers on [q, q', z] against scipy DOP853 on the variational equations;
* Bouc-Wen: HB first harmonic against a DOP853 run to steady state, within 0.05 dB;
* the damped Mathieu equation with a Maxwell element: its period doublings against a scipy Floquet
  bisection, and the sub-harmonic block (with Z) singular there;
* a model without internal states takes the old path, bit for bit.

The test model (a chain of masses with elements between neighbours) is written here, independent
of ``qzs_drake.elements``."""

import math
from dataclasses import dataclass, field

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from qzs_drake.analyses.hbm.bifurcations import switch_direction
from qzs_drake.analyses.hbm.branches import frequency_response
from qzs_drake.analyses.hbm.floquet import floquet
from qzs_drake.analyses.hbm.harmonic_balance import HarmonicBalance, solve_at, solve_from_rest
from qzs_drake.analyses.hbm.model import ForceSamples, OrbitCheck, RateSamples, Signal
from qzs_drake.analyses.hbm.rows import solution_row, transmissibility

TWO_PI = 2.0 * math.pi


# ---------------------------------------------------------------- the test model
def _law(kind, p, D, Dd, z):
    """Element force f (N) and internal rate g (m/s) with partials in D, D' and z (compression D = x_a - x_b
    of the element from node a to node b); g terms None without an internal state."""
    zero, one = np.zeros_like(D), np.ones_like(D)
    if kind == "spring":  # f = k D + c D' + k3 D^3
        k, c, k3 = p
        return (k * D + c * Dd + k3 * D ** 3, k + 3 * k3 * D * D, c * one, None), None
    if kind == "maxwell":  # spring k2 in series with a dashpot c2, z the dashpot's elongation
        k2, c2 = p
        f = k2 * (D - z)
        return (f, k2 * one, zero, -k2 * one), (f / c2, k2 / c2 * one, zero, -k2 / c2 * one)
    if kind == "relax":  # f = k2 (D - z), z' = (D - z) / tau - eps z^3 (smooth, nonlinear)
        k2, tau, eps = p
        g = (D - z) / tau - eps * z ** 3
        return (k2 * (D - z), k2 * one, zero, -k2 * one), (g, one / tau, zero, -1.0 / tau - 3 * eps * z * z)
    if kind == "bouc_wen":  # f = alpha k D + (1 - alpha) k z, z' = D' - beta |D'| z - gamma D' |z|
        k, alpha, beta, gamma = p
        g = Dd - beta * np.abs(Dd) * z - gamma * Dd * np.abs(z)
        g_Dd = 1.0 - beta * np.sign(Dd) * z - gamma * np.abs(z)
        g_z = -beta * np.abs(Dd) - gamma * Dd * np.sign(z)
        return (alpha * k * D + (1 - alpha) * k * z, alpha * k * one, zero, (1 - alpha) * k * one), (g, zero, g_Dd, g_z)
    raise ValueError(kind)


@dataclass
class ChainModel:
    """Masses ``masses_kg`` in a chain; each element (kind, a, b, params) acts between node a (-1: the
    base, displaced by x_b) and node b; the internal states are those of the elements that have one,
    in order.  The output is the last mass's displacement, the input the base displacement."""

    masses_kg: tuple = (1.0,)
    elements: list = field(default_factory=list)
    name: str = "chain"
    input_signal: Signal = Signal("excitation", 0, 0, "base_m")

    @property
    def n_dof(self):
        return len(self.masses_kg)

    @property
    def mass_matrix(self):
        return np.diag(self.masses_kg)

    @property
    def output_signal(self):
        return Signal("dof", self.n_dof - 1, 0, "mass_m")

    @property
    def n_internal(self):
        return sum(kind != "spring" for kind, *_ in self.elements)

    def static_state(self):
        return np.zeros(self.n_dof)

    def static_internal_state(self):
        return np.zeros(self.n_internal)

    def _evaluate(self, q, qd, xb, vb, z):
        N, n, s = q.shape[0], self.n_dof, self.n_internal
        out = dict(force=np.zeros((N, n)), d_q=np.zeros((N, n, n)), d_qdot=np.zeros((N, n, n)),
                   d_xb=np.zeros((N, n)), d_vb=np.zeros((N, n)), d_z=np.zeros((N, n, s)))
        rate = dict(rate=np.zeros((N, s)), d_q=np.zeros((N, s, n)), d_qdot=np.zeros((N, s, n)),
                    d_z=np.zeros((N, s, s)), d_xb=np.zeros((N, s)), d_vb=np.zeros((N, s)))
        iz = 0
        for kind, a, b, p in self.elements:
            c = np.zeros(n)  # dD/dq
            c[b] = -1.0
            if a >= 0:
                c[a] = 1.0
            base = 1.0 if a < 0 else 0.0  # dD/dx_b
            D = q @ c + base * xb
            Dd = qd @ c + base * vb
            zz = z[:, iz] if kind != "spring" else np.zeros(N)
            (f, f_D, f_Dd, f_z), g = _law(kind, p, D, Dd, zz)
            P = -c  # force f pushes node b, reacts on node a
            out["force"] += f[:, None] * P
            out["d_q"] += f_D[:, None, None] * np.outer(P, c)
            out["d_qdot"] += f_Dd[:, None, None] * np.outer(P, c)
            out["d_xb"] += base * f_D[:, None] * P
            out["d_vb"] += base * f_Dd[:, None] * P
            if g is not None:
                out["d_z"][:, :, iz] += f_z[:, None] * P
                gg, g_D, g_Dd, g_z = g
                rate["rate"][:, iz] = gg
                rate["d_q"][:, iz, :] = g_D[:, None] * c
                rate["d_qdot"][:, iz, :] = g_Dd[:, None] * c
                rate["d_z"][:, iz, iz] = g_z
                rate["d_xb"][:, iz] = base * g_D
                rate["d_vb"][:, iz] = base * g_Dd
                iz += 1
        return out, rate

    def forces(self, q, qdot, xb, vb, z=None):
        if (z is None) != (self.n_internal == 0):
            raise AssertionError("z passed to a model without internal states, or missing")
        s = self.n_internal
        out, _ = self._evaluate(q, qdot, xb, vb, np.zeros((q.shape[0], 0)) if z is None else z)
        if s == 0:
            out.pop("d_z")
        return ForceSamples(**out)

    def internal_rates(self, q, qdot, xb, vb, z):
        return RateSamples(**self._evaluate(q, qdot, xb, vb, z)[1])

    def check_orbit(self, q, qdot, xb, vb):
        return OrbitCheck()

    def rhs(self, t, x, omega, A):
        """The full nonlinear ODE in time, state [q, q', z], excitation x_b = A sin(omega t)."""
        n, s = self.n_dof, self.n_internal
        q, v, z = x[None, :n], x[None, n:2 * n], x[None, 2 * n:]
        xb, vb = np.array([A * math.sin(omega * t)]), np.array([A * omega * math.cos(omega * t)])
        out, rate = self._evaluate(q, v, xb, vb, z)
        return np.concatenate([v[0], out["force"][0] / np.asarray(self.masses_kg), rate["rate"][0]])

    def jacobian(self, t, x, omega, A):
        """d(rhs)/dx on [q, q', z] (for the variational equations)."""
        n, s = self.n_dof, self.n_internal
        q, v, z = x[None, :n], x[None, n:2 * n], x[None, 2 * n:]
        xb, vb = np.array([A * math.sin(omega * t)]), np.array([A * omega * math.cos(omega * t)])
        out, rate = self._evaluate(q, v, xb, vb, z)
        m = np.asarray(self.masses_kg)[:, None]
        J = np.zeros((2 * n + s, 2 * n + s))
        J[:n, n:2 * n] = np.eye(n)
        J[n:2 * n] = np.hstack([out["d_q"][0], out["d_qdot"][0], out["d_z"][0]]) / m
        J[2 * n:] = np.hstack([rate["d_q"][0], rate["d_qdot"][0], rate["d_z"][0]])
        return J


class WithoutAttribute:
    """The same model object seen through a wrapper that has no ``n_internal`` at all."""

    def __init__(self, model):
        self._m = model
        self.name, self.n_dof, self.mass_matrix = model.name, model.n_dof, model.mass_matrix
        self.input_signal, self.output_signal = model.input_signal, model.output_signal

    def forces(self, q, qdot, xb, vb):
        return self._m.forces(q, qdot, xb, vb)

    def static_state(self):
        return self._m.static_state()

    def check_orbit(self, *args):
        return self._m.check_orbit(*args)


M1, K1 = 1.0, 1000.0  # kg, N/m: f_n = 5.03 Hz on the linear spring alone
K2, C2 = 500.0, 20.0  # the Maxwell element: N/m, N s/m (relaxation 25 1/s)


def maxwell_model(c1=0.0):
    return ChainModel((M1,), [("spring", -1, 0, (K1, c1, 0.0)), ("maxwell", -1, 0, (K2, C2))])


def bouc_wen_model():
    """Linear spring 1000 N/m, 3 N s/m, and a Bouc-Wen element (k 600 N/m, alpha 0.2, z_u = 0.5 mm,
    beta = gamma = 1 / (2 z_u)) between base and a 1 kg mass."""
    return ChainModel((M1,), [("spring", -1, 0, (K1, 3.0, 0.0)), ("bouc_wen", -1, 0, (600.0, 0.2, 1000.0, 1000.0))])


def two_dof_model():
    """Two masses, a hardening spring and a smooth nonlinear relaxation element on each: n = 2, s = 2."""
    return ChainModel((1.0, 0.5), [("spring", -1, 0, (800.0, 1.0, 4e8)), ("relax", -1, 0, (300.0, 0.02, 1e7)),
                                   ("spring", 0, 1, (400.0, 0.5, 0.0)), ("relax", 0, 1, (200.0, 0.05, 5e6))])


# ---------------------------------------------------------------- 1. Maxwell: closed form
@pytest.mark.parametrize("f_hz", [2.0, 5.5, 9.0])
def test_maxwell_element_transmissibility_equals_the_complex_stiffness_closed_form(f_hz):
    """m x'' = k1 (x_b - x) + F_maxwell: X / X_b = K* / (K* - m w^2), K* = k1 + k2 i w c2 / (k2 + i w c2)
    (a spring and a dashpot in series).  The system is linear, so the first harmonic is exact for any H."""
    model = maxwell_model()
    A = 1e-3
    hb = HarmonicBalance(model, A, n_harmonics=3, omega_ref_rad_s=TWO_PI * 5.0)
    lam = hb.lam(f_hz)
    y, _ = solve_at(hb, hb.initial_unknowns(lam), lam, tol=1e-13)
    w = TWO_PI * f_hz
    K = K1 + K2 * 1j * w * C2 / (K2 + 1j * w * C2)
    T = K / (K - M1 * w * w)
    Q = hb.coefficients(y)
    X = complex(Q[1, 0], -Q[2, 0])  # x = Re(X e^{i w t}), X = a_1 - i b_1
    assert abs(X / (-1j * A) - T) < 1e-9 * abs(T)  # x_b = A sin = Re(-i A e^{i w t})
    # the dashpot elongation: z' = (k2 / c2)(D - z), D = x_b - x -> Z = k2 (U - X) / (k2 + i w c2)
    Zc = hb.internal_coefficients(y)
    Zh = complex(Zc[1, 0], -Zc[2, 0])
    Z_exact = K2 * (-1j * A - X) / (K2 + 1j * w * C2)
    assert abs(Zh - Z_exact) < 1e-9 * abs(Z_exact)
    assert np.abs(Q[3:]).max() < 1e-12 * A and np.abs(Zc[3:]).max() < 1e-12 * A  # no higher harmonics
    assert transmissibility(hb, y, lam)["first_harmonic"] == pytest.approx(20 * math.log10(abs(T)), abs=1e-8)


def test_maxwell_linearised_start_is_the_solution_and_solve_from_rest_works():
    model = maxwell_model(c1=1.0)
    hb = HarmonicBalance(model, 1e-3, n_harmonics=4, subharmonic=1, omega_ref_rad_s=30.0)
    lam = hb.lam(4.0)
    y0 = hb.initial_unknowns(lam)
    assert np.abs(hb.residual(y0, lam, False)).max() < 1e-12  # linear: the linearised response is exact
    y, _ = solve_from_rest(hb, lam)
    assert np.allclose(y, y0, atol=1e-12)
    assert hb.size == 9 * 2 and y.size == hb.size
    assert np.allclose(hb.unknowns(hb.coefficients(y), hb.internal_coefficients(y)), y, rtol=1e-15, atol=0)
    with pytest.raises(ValueError):
        hb.unknowns(hb.coefficients(y))  # Z is required with internal states


def test_bouc_wen_linearised_start_is_the_pre_yield_elastic_response():
    """About rest Bouc-Wen linearises to z' = D' (z = D: pre-yield, stiffness k): the start is the linear
    response on k1 + k with c1, X = (K + i w c1) U / (K + i w c1 - m w^2), Z = U - X."""
    model = bouc_wen_model()
    A = 1e-3
    hb = HarmonicBalance(model, A, n_harmonics=5, subharmonic=2, omega_ref_rad_s=TWO_PI * 5.0)
    lam = hb.lam(4.0)
    y0 = hb.initial_unknowns(lam)
    w = hb.omega(lam)
    K = K1 + 600.0 + 1j * w * 3.0
    U = -1j * A
    X = K * U / (K - M1 * w * w)
    Q, Zc = hb.coefficients(y0), hb.internal_coefficients(y0)
    assert abs(complex(Q[3, 0], -Q[4, 0]) - X) < 1e-12 * abs(X)  # the forcing harmonic: 2 of omega / 2
    assert abs(complex(Zc[3, 0], -Zc[4, 0]) - (U - X)) < 1e-12 * abs(U - X)
    assert np.count_nonzero(np.delete(y0, [3, 4, 14, 15])) == 0


# ---------------------------------------------------------------- 2. Jacobians
@pytest.mark.parametrize("which,subharmonic", [("two_dof", 1), ("two_dof", 2), ("bouc_wen", 1), ("maxwell", 3)])
def test_jacobians_with_internal_states_equal_central_finite_differences(which, subharmonic):
    model = {"two_dof": two_dof_model, "bouc_wen": bouc_wen_model, "maxwell": maxwell_model}[which]()
    hb = HarmonicBalance(model, 1e-3, n_harmonics=5, subharmonic=subharmonic, omega_ref_rad_s=TWO_PI * 5.0)
    rng = np.random.default_rng(3)
    lam = 1.1
    y = hb.initial_unknowns(lam) + 0.3 * rng.normal(size=hb.size)
    r, J, rl = hb.residual(y, lam)
    assert r.shape == (hb.size,) and J.shape == (hb.size, hb.size)
    eps = 1e-6
    Jfd = np.column_stack([(hb.residual(y + eps * e, lam, False) - hb.residual(y - eps * e, lam, False)) / (2 * eps)
                           for e in np.eye(hb.size)])
    rlfd = (hb.residual(y, lam + eps, False) - hb.residual(y, lam - eps, False)) / (2 * eps)
    assert np.max(np.abs(J - Jfd)) < 1e-6 * np.max(np.abs(J))
    assert np.max(np.abs(rl - rlfd)) < 1e-6 * np.max(np.abs(rl))
    nq = hb.basis.size * hb.n
    assert np.max(np.abs(J[nq:, nq:])) > 0.1 and np.max(np.abs(J[:nq, nq:])) > 0.1  # the z blocks are O(1)


# ---------------------------------------------------------------- 3. Floquet
def _direct_monodromy(model, hb, y, lam, rtol=1e-12):
    """Monodromy over one base period by scipy DOP853 on the nonlinear and variational equations on
    [q, q', z] together, from the HB state at phase 0 (independent of the HB code)."""
    w = hb.omega(lam)
    T = hb.subharmonic * TWO_PI / w
    A = hb.amplitude_m
    d = 2 * model.n_dof + model.n_internal

    def rhs(t, x):
        Phi = x[d:].reshape(d, d)
        return np.concatenate([model.rhs(t, x[:d], w, A), (model.jacobian(t, x[:d], w, A) @ Phi).ravel()])

    q, qd, _, _ = hb.orbit(y, lam, np.zeros(1))
    z = hb.internal_orbit(y, lam, np.zeros(1))
    x0 = np.concatenate([q[0], qd[0], z[0], np.eye(d).ravel()])
    sol = solve_ivp(rhs, (0.0, T), x0, method="DOP853", rtol=rtol, atol=1e-14 * max(1.0, np.abs(x0).max()))
    return sol.y[d:, -1].reshape(d, d), sol.y[:d, -1] - x0[:d]


def test_floquet_multipliers_with_internal_states_equal_direct_integration():
    """n = 2, s = 2 (smooth relaxation elements): the 6 multipliers by RK4 along the HB orbit (256 steps)
    against DOP853 (rtol 1e-12) on the variational equations, within 1e-5.  With the default 64 steps
    within 1e-3: the fast relaxation (20 ms, 17 time constants per period at 3 Hz) is stiff for RK4."""
    model = two_dof_model()
    hb = HarmonicBalance(model, 2e-3, n_harmonics=25, omega_ref_rad_s=TWO_PI * 5.0)
    for f_hz, default_tol in ((3.0, 1e-3), (7.0, 1e-4)):
        lam = hb.lam(f_hz)
        y, _ = solve_from_rest(hb, lam)
        Phi, drift = _direct_monodromy(model, hb, y, lam)
        assert np.abs(drift).max() < 1e-9  # the HB orbit is periodic in the time domain too
        ref = np.linalg.eigvals(Phi)
        fine = floquet(hb, y, lam, steps=256).multipliers
        assert fine.shape == (6,)
        assert np.max(np.abs(np.sort_complex(fine) - np.sort_complex(ref))) < 1e-5, (fine, ref)
        default = floquet(hb, y, lam).multipliers
        assert np.max(np.abs(np.sort_complex(default) - np.sort_complex(ref))) < default_tol, (default, ref)


def test_floquet_multipliers_of_a_bouc_wen_orbit_equal_direct_integration():
    """1-DOF Bouc-Wen: 3 multipliers against DOP853 on the variational equations.  Its rate law has
    kinks (|D'| at the velocity reversals, |z| where z changes sign): the vector field is continuous,
    so there are no saltation jumps, but its Jacobian jumps there and fixed-step RK4 converges only
    about linearly -- 3e-4 with 4096 steps, 5e-3 with the default 64.  The orbit is stable, every
    multiplier strictly inside the circle."""
    model = bouc_wen_model()
    hb = HarmonicBalance(model, 1e-3, n_harmonics=40, omega_ref_rad_s=TWO_PI * 5.0)
    lam = hb.lam(4.0)
    y, _ = solve_from_rest(hb, lam)
    Phi, _ = _direct_monodromy(model, hb, y, lam, rtol=1e-11)
    ref = np.sort_complex(np.linalg.eigvals(Phi))
    fine = floquet(hb, y, lam, steps=4096)
    assert np.max(np.abs(np.sort_complex(fine.multipliers) - ref)) < 3e-4, (fine.multipliers, ref)
    default = floquet(hb, y, lam)
    assert np.max(np.abs(np.sort_complex(default.multipliers) - ref)) < 5e-3, (default.multipliers, ref)
    assert default.stable() and default.largest_modulus < 0.5


def _bouc_wen_rhs(t, x, omega, A):
    """bouc_wen_model() written out: m x'' = k1 D + c1 D' + alpha k D + (1 - alpha) k z, D = x_b - x,
    z' = D' - beta |D'| z - gamma D' |z| (Wen 1976)."""
    xb, vb = A * math.sin(omega * t), A * omega * math.cos(omega * t)
    D, Dd, z = xb - x[0], vb - x[1], x[2]
    F = K1 * D + 3.0 * Dd + 0.2 * 600.0 * D + 0.8 * 600.0 * z
    return [x[1], F / M1, Dd - 1000.0 * abs(Dd) * z - 1000.0 * Dd * abs(z)]


# ---------------------------------------------------------------- 4. Bouc-Wen against the time domain
@pytest.mark.parametrize("f_hz", [3.0, 5.0, 8.0])
def test_bouc_wen_first_harmonic_equals_a_dop853_run_to_steady_state(f_hz):
    """HB (H = 25) against scipy DOP853 (rtol 1e-10, the equations written out) from rest for 40 periods
    (the largest multiplier is below 0.75: the start is forgotten to 1e-5): the last period's first
    harmonic of the mass displacement within 0.05 dB, and the HB orbit stable (Floquet)."""
    model = bouc_wen_model()
    A = 1e-3
    hb = HarmonicBalance(model, A, n_harmonics=25, omega_ref_rad_s=TWO_PI * 5.0)
    lam = hb.lam(f_hz)
    y, _ = solve_from_rest(hb, lam)
    fl = floquet(hb, y, lam)
    assert fl.stable() and fl.largest_modulus < 0.75
    Q = hb.coefficients(y)
    hb_db = 20 * math.log10(math.hypot(Q[1, 0], Q[2, 0]) / A)
    w = TWO_PI * f_hz
    T, periods, per = TWO_PI / w, 40, 256
    t_eval = (periods - 1) * T + np.arange(per) * (T / per)
    sol = solve_ivp(_bouc_wen_rhs, (0.0, periods * T), np.zeros(3), method="DOP853", args=(w, A),
                    rtol=1e-10, atol=1e-14, t_eval=t_eval)
    x = sol.y[0]
    a1 = 2.0 * np.mean(x * np.exp(-1j * w * t_eval))
    td_db = 20 * math.log10(abs(a1) / A)
    assert abs(hb_db - td_db) < 0.05, (hb_db, td_db)
    # the hysteresis matters here: the response differs from the linear spring's alone by > 1 dB
    lin_db = 20 * math.log10(abs((K1 + 1j * w * 3.0 + 0.2 * 600.0) / (K1 + 0.2 * 600.0 - M1 * w * w + 1j * w * 3.0)))
    assert abs(td_db - lin_db) > 1.0


def test_bouc_wen_frequency_response_and_rows():
    """The whole pipeline with an internal state: continuation over 2-9 Hz, Floquet at every point
    (3 multipliers), rows with their own H check."""
    model = bouc_wen_model()
    fr = frequency_response(model, 1e-3, 2.0, 9.0, n_harmonics=9)
    br = fr.branches[0]
    assert br.y.shape[1] == 19 * 2
    assert all(len(m) == 3 for m in br.multipliers)
    assert br.stable.all()
    y, lam, _ = br.solutions_at(5.0)[0]
    row = solution_row(br.hb, y, lam)
    assert row["stability"] == "stable" and row["n_harmonics"] == 13
    assert row["h_change_db"] < 0.05


# ---------------------------------------------------------------- Mathieu with a Maxwell element
@dataclass
class MaxwellMathieu:
    """q'' + 2 zeta q' + w0^2 (1 + h x_b) q + k2 (q - z) = 0, z' = (k2 / c2)(q - z): the damped Mathieu
    equation (excitation x_b = sin(Omega t), amplitude 1) with a Maxwell element to ground."""

    w0: float = 1.0
    h: float = 0.12
    zeta: float = 0.002
    k2: float = 0.05
    c2: float = 0.05
    name: str = "maxwell_mathieu"
    n_dof: int = 1
    n_internal: int = 1
    input_signal: Signal = Signal("excitation", 0, 0, "x")
    output_signal: Signal = Signal("dof", 0, 0, "q")

    @property
    def mass_matrix(self):
        return np.array([[1.0]])

    def static_state(self):
        return np.zeros(1)

    def static_internal_state(self):
        return np.zeros(1)

    def forces(self, q, qd, xb, vb, z):
        x, zz, N = q[:, 0], z[:, 0], len(q)
        k = self.w0 ** 2 * (1.0 + self.h * xb)
        F = -k * x - 2 * self.zeta * qd[:, 0] - self.k2 * (x - zz)
        return ForceSamples(F[:, None], (-k - self.k2)[:, None, None], np.full((N, 1, 1), -2 * self.zeta),
                            (-self.w0 ** 2 * self.h * x)[:, None], np.zeros((N, 1)), np.full((N, 1, 1), self.k2))

    def internal_rates(self, q, qd, xb, vb, z):
        N, r = len(q), self.k2 / self.c2
        return RateSamples((r * (q[:, 0] - z[:, 0]))[:, None], np.full((N, 1, 1), r), np.zeros((N, 1, 1)),
                           np.full((N, 1, 1), -r), np.zeros((N, 1)), np.zeros((N, 1)))

    def check_orbit(self, *args):
        return OrbitCheck()


def _pd_test_direct(m, omega):
    """det(Phi + I) of the 3-dimensional linear system by scipy DOP853 (rtol 1e-12)."""
    r = m.k2 / m.c2

    def rhs(t, x):
        A = np.array([[0.0, 1.0, 0.0], [-m.w0 ** 2 * (1 + m.h * math.sin(omega * t)) - m.k2, -2 * m.zeta, m.k2],
                      [r, 0.0, -r]])
        return (A @ x.reshape(3, 3)).ravel()

    Phi = solve_ivp(rhs, (0, TWO_PI / omega), np.eye(3).ravel(), method="DOP853", rtol=1e-12,
                    atol=1e-14).y[:, -1].reshape(3, 3)
    return float(np.linalg.det(Phi + np.eye(3)))


def test_period_doublings_with_an_internal_state_and_the_subharmonic_block_includes_z():
    """The principal tongue of the Maxwell-Mathieu equation: both edges found as period doublings, within
    1e-6 rad/s of a scipy Floquet bisection; at each, the sub-harmonic block of the embedded problem
    (harmonics of omega/2, Q and Z) is singular and its null vector has a z part."""
    m = MaxwellMathieu()
    fr = frequency_response(m, 1.0, 1.8 / TWO_PI, 2.3 / TWO_PI, n_harmonics=3, switch_branches=False,
                            tolerance_hz=1e-8)
    pd = [b for b in fr.bifurcations if b.kind == "period_doubling"]
    assert len(pd) == 2
    w_pd = sorted(TWO_PI * b.frequency_hz for b in pd)
    grid = np.linspace(1.8, 2.3, 51)
    g = [_pd_test_direct(m, w) for w in grid]
    exact = [brentq(lambda w: _pd_test_direct(m, w), grid[i], grid[i + 1], xtol=1e-12)
             for i in range(50) if g[i] * g[i + 1] < 0]
    assert len(exact) == 2
    assert np.allclose(w_pd, exact, atol=1e-6), (w_pd, exact)
    parent = fr.branches[0].hb
    for b in pd:
        hb_sub = HarmonicBalance(m, 1.0, 6, 2, parent.omega_ref_rad_s)
        y_star = hb_sub.unknowns_from(parent, b.y, 2)
        idx = hb_sub.odd_indices
        assert idx.size == 6 * 2  # harmonics 1, 3, 5 (cos, sin) of q and of z
        phi, ratio = switch_direction(hb_sub, y_star, b.lam)
        assert ratio < 1e-6
        nq = hb_sub.basis.size
        assert np.linalg.norm(phi[nq:]) > 0.1  # z takes part in the period-2 mode
        _, J, _ = hb_sub.residual(y_star, b.lam)
        iq = idx[idx < nq]
        sv = np.linalg.svd(J[np.ix_(iq, iq)], compute_uv=False)
        assert sv[-1] / sv[0] > 1e-5  # without the Z rows and columns the block is not singular


@dataclass
class MaxwellMathieuDuffing(MaxwellMathieu):
    """The same with a hardening cubic k3 q^3 (the period-2 branches born at the tongue's edges bend right)."""

    k3: float = 1.0

    def forces(self, q, qd, xb, vb, z):
        fs = super().forces(q, qd, xb, vb, z)
        x = q[:, 0]
        fs.force[:, 0] -= self.k3 * x ** 3
        fs.d_q[:, 0, 0] -= 3 * self.k3 * x * x
        return fs


def test_period_two_branches_with_an_internal_state_are_switched_onto_and_stay_in_the_time_domain():
    """Branch switching with Z (w0 = 2 pi 5 rad/s): a period-2 branch is followed from each period
    doubling; a stable period-2 orbit on it, integrated by scipy (DOP853, rtol 1e-11) from its HB state
    [q, q', z] for 10 response periods, stays on it (q and z within 1e-8 of their ranges), and its z has
    the f/2 line."""
    w0 = TWO_PI * 5.0
    m = MaxwellMathieuDuffing(w0=w0, zeta=0.002 * w0, k2=0.05 * w0 ** 2, c2=0.05 * w0, k3=w0 ** 2)
    fr = frequency_response(m, 1.0, 9.0, 11.5, n_harmonics=7)
    assert sum(b.kind == "period_doubling" for b in fr.bifurcations) == 2
    subs = [b for b in fr.branches if b.kind == "period-2"]
    assert len(subs) == 2 and all(b.born_at is not None for b in subs)
    br = min(subs, key=lambda b: b.frequency_hz[0])  # born at the left edge: stable
    (y, lam, _), *_ = [s for s in br.solutions_at(10.8) if floquet(br.hb, s[0], s[1]).stable()]
    hb = br.hb
    w = hb.omega(lam)
    Zc = hb.internal_coefficients(y)[:, 0]
    assert math.hypot(Zc[1], Zc[2]) > 0.1  # z oscillates at omega / 2
    q, qd, _, _ = hb.orbit(y, lam, np.zeros(1))
    z = hb.internal_orbit(y, lam, np.zeros(1))
    r = m.k2 / m.c2

    def rhs(t, x):
        k = m.w0 ** 2 * (1 + m.h * math.sin(w * t))
        return [x[1], -k * x[0] - 2 * m.zeta * x[1] - m.k2 * (x[0] - x[2]) - m.k3 * x[0] ** 3, r * (x[0] - x[2])]

    T2 = 2 * TWO_PI / w
    t_eval = np.linspace(0.0, 10 * T2, 641)
    sol = solve_ivp(rhs, (0.0, 10 * T2), [q[0, 0], qd[0, 0], z[0, 0]], method="DOP853", rtol=1e-11, atol=1e-13,
                    t_eval=t_eval)
    E = hb.basis.synthesis(w / 2 * t_eval)
    pq, pz = E @ hb.coefficients(y)[:, 0], E @ Zc
    assert np.max(np.abs(sol.y[0] - pq)) < 1e-8 * np.ptp(pq)
    assert np.max(np.abs(sol.y[2] - pz)) < 1e-8 * np.ptp(pz)


# ---------------------------------------------------------------- 5. no internal states: the old path
def test_a_model_without_internal_states_takes_the_old_path_bit_for_bit():
    """n_internal = 0 and no n_internal attribute at all give the same floats (residual, Jacobians,
    start, Floquet); the model is never passed z (it asserts so).  And the internal-state path with a
    decoupled state (k2 = 0) gives the old path's q residual to rounding."""
    for masses, elements in [((1.0,), [("spring", -1, 0, (1000.0, 2.0, 3e8))]),
                             ((1.0, 0.5), [("spring", -1, 0, (800.0, 1.0, 4e8)), ("spring", 0, 1, (400.0, 0.5, 0.0))])]:
        model = ChainModel(masses, elements)
        assert model.n_internal == 0
        for nu in (1, 2):
            a = HarmonicBalance(model, 1e-3, 7, nu, TWO_PI * 5.0)
            b = HarmonicBalance(WithoutAttribute(model), 1e-3, 7, nu, TWO_PI * 5.0)
            assert a.s == b.s == 0 and a.size == b.size == 15 * len(masses)
            y = a.initial_unknowns(1.2)
            assert np.array_equal(y, b.initial_unknowns(1.2))
            y = y + 0.1 * np.random.default_rng(5).normal(size=a.size)
            for ra, rb in zip(a.residual(y, 1.2), b.residual(y, 1.2)):
                assert np.array_equal(ra, rb)
            assert np.array_equal(floquet(a, y, 1.2).multipliers, floquet(b, y, 1.2).multipliers)
            assert a.internal_coefficients(y).shape == (15, 0)
            assert np.array_equal(a.odd_indices, b.odd_indices)
        # the same springs plus a Maxwell element of zero stiffness (decoupled z): the q rows agree
        coupled = ChainModel(masses, elements + [("maxwell", -1, 0, (0.0, 1.0))])
        c = HarmonicBalance(coupled, 1e-3, 7, 1, TWO_PI * 5.0)
        a = HarmonicBalance(model, 1e-3, 7, 1, TWO_PI * 5.0)
        y = a.initial_unknowns(1.2) + 0.1 * np.random.default_rng(6).normal(size=a.size)
        yc = np.concatenate([y, 0.1 * np.ones(15)])
        ra, Ja, la = a.residual(y, 1.2)
        rc, Jc, lc = c.residual(yc, 1.2)
        nq = a.size
        assert np.allclose(rc[:nq], ra, rtol=0, atol=1e-13 * np.abs(ra).max())
        assert np.allclose(Jc[:nq, :nq], Ja, rtol=0, atol=1e-13 * np.abs(Ja).max())
        assert np.allclose(lc[:nq], la, rtol=0, atol=1e-13 * np.abs(la).max())
        assert np.abs(Jc[:nq, nq:]).max() == 0.0
