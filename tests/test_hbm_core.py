"""Harmonic balance core against closed forms: Duffing FRF (single harmonic) and backbone, the
Mathieu tongue (a known period doubling), Jacobians and Floquet multipliers against independent
numerics.  No Drake time-domain runs here (those are in test_hbm_seed000 / test_hbm_quarter_car)."""

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from qzs_drake.analyses.hbm.backbone import backbone
from qzs_drake.analyses.hbm.branches import frequency_response
from qzs_drake.analyses.hbm.continuation import ContinuationSettings
from qzs_drake.analyses.hbm.duffing import (DuffingModel, backbone_frequency_rad_s,
                                            single_harmonic_amplitude_residual)
from qzs_drake.analyses.hbm.floquet import floquet, tree_product
from qzs_drake.analyses.hbm.fourier import FourierBasis
from qzs_drake.analyses.hbm.harmonic_balance import HarmonicBalance, solve_at
from qzs_drake.analyses.hbm.model import ForceSamples, OrbitCheck, Signal

TWO_PI = 2.0 * math.pi
DUFFING = dict(mass_kg=1.0, damping_n_s_per_m=0.05, stiffness_n_per_m=1.0, cubic_n_per_m3=1.0, force_amplitude_n=0.1)


def test_fourier_basis_round_trip_and_derivative():
    b = FourierBasis(5, 32)
    c = np.random.default_rng(1).normal(size=b.size)
    assert np.allclose(b.E_plus @ (b.E @ c), c, atol=1e-13)
    tau = b.tau
    q = b.E @ c
    dq = sum(k * (-c[2 * k - 1] * np.sin(k * tau) + c[2 * k] * np.cos(k * tau)) for k in range(1, 6))
    assert np.allclose(b.E_nabla @ c, dq, atol=1e-12)
    assert q.shape == (32,)


def test_tree_product_is_the_ordered_product():
    P = np.random.default_rng(2).normal(size=(7, 3, 3))
    ref = np.eye(3)
    for M in P:
        ref = M @ ref
    assert np.allclose(tree_product(P), ref, rtol=1e-12, atol=1e-12)


def test_jacobians_equal_finite_differences():
    hb = HarmonicBalance(DuffingModel(**DUFFING), 1.0, n_harmonics=5, omega_ref_rad_s=1.0)
    y = np.random.default_rng(0).normal(size=hb.size) * 0.3
    r, J, rl = hb.residual(y, 1.1)
    eps = 1e-6
    Jfd = np.column_stack([(hb.residual(y + eps * e, 1.1, False) - hb.residual(y - eps * e, 1.1, False)) / (2 * eps)
                           for e in np.eye(hb.size)])
    rlfd = (hb.residual(y, 1.1 + eps, False) - hb.residual(y, 1.1 - eps, False)) / (2 * eps)
    assert np.max(np.abs(J - Jfd)) < 1e-7 * np.max(np.abs(J))
    assert np.max(np.abs(rl - rlfd)) < 1e-7 * np.max(np.abs(rl))


def _single_harmonic_folds_hz(m, c, k, k3, F0):
    """Fold frequencies (Hz) of the single-harmonic Duffing curve from its closed form (Nayfeh & Mook
    1979, Sec. 4.1): for each amplitude a the amplitude equation is a quadratic in W = omega^2; on its
    larger root omega_+(a) the folds are the interior local minimum (jump up) and maximum (jump down)."""
    def omega_plus(a):
        K = k + 0.75 * k3 * a * a
        A, B, C = m * m, c * c - 2 * m * K, K * K - F0 * F0 / (a * a)
        disc = B * B - 4 * A * C
        return math.sqrt((-B + math.sqrt(disc)) / (2 * A)) if disc >= 0 else float("nan")

    grid = np.linspace(0.01, 3.0, 30001)
    w = np.array([omega_plus(a) for a in grid])
    folds = []
    for i in range(1, len(grid) - 1):
        if np.all(np.isfinite(w[i - 1:i + 2])) and (w[i] - w[i - 1]) * (w[i + 1] - w[i]) < 0:
            sign = 1.0 if w[i] < w[i - 1] else -1.0  # minimum or maximum
            res = minimize_scalar(lambda a: sign * omega_plus(a), bounds=(grid[i - 1], grid[i + 1]),
                                  method="bounded", options={"xatol": 1e-13})
            folds.append(sign * res.fun / TWO_PI)
    return sorted(folds)


def test_duffing_single_harmonic_frf_and_folds_match_the_closed_form():
    """H = 1 HB solves the classical amplitude equation exactly (relative residual < 1e-9 at every
    continuation point), and the two folds are located within 1e-4 Hz of the closed form's."""
    model = DuffingModel(**DUFFING)
    fr = frequency_response(model, 1.0, 0.5 / TWO_PI, 2.0 / TWO_PI, n_harmonics=1, switch_branches=False,
                            settings=ContinuationSettings(tolerance=1e-11, max_dlam=0.05, quadratic_step=None))
    br = fr.branches[0]
    worst = 0.0
    for y, lam in zip(br.y, br.lam):
        Q = br.hb.coefficients(y)
        a = math.hypot(Q[1, 0], Q[2, 0])
        w = br.hb.omega(lam)
        worst = max(worst, abs(single_harmonic_amplitude_residual(a, w, 1.0, 0.05, 1.0, 1.0, 0.1)) / 0.1 ** 2)
    assert worst < 1e-9  # the continuation's Newton tolerance (1e-11 in the scaled residual)
    folds = sorted(b.frequency_hz for b in fr.bifurcations if b.kind == "fold")
    expected = _single_harmonic_folds_hz(1.0, 0.05, 1.0, 1.0, 0.1)
    assert len(folds) == 2
    assert np.allclose(folds, expected, atol=1e-4), (folds, expected)
    # between the folds the middle (unstable) branch exists: three solutions at one frequency
    f_mid = 0.5 * sum(expected)
    assert len(br.solutions_at(f_mid)) == 3


def test_duffing_backbone_matches_the_elliptic_closed_form():
    """Free undamped Duffing: HB (H = 15) frequency against the exact elliptic-integral backbone,
    relative error < 1e-10 up to amplitudes where the cubic term is 4 x the linear one."""
    model = DuffingModel(**{**DUFFING, "damping_n_s_per_m": 0.0, "force_amplitude_n": 0.0})
    bb = backbone(model, np.linspace(0.05, 2.0, 12), n_harmonics=15)
    peak = np.array([c[0] + np.sum(c[1:]) for c in bb.coefficients])  # even orbit: maximum at tau = 0
    exact = backbone_frequency_rad_s(peak, 1.0, 1.0, 1.0) / TWO_PI
    assert np.max(np.abs(bb.frequency_hz / exact - 1.0)) < 1e-10


def _direct_monodromy(model, hb, y, lam):
    """Monodromy by scipy DOP853 (rtol 1e-12) on the nonlinear and variational equations together,
    from the HB state at phase 0 (independent of the HB Floquet code)."""
    w = hb.omega(lam)
    T = TWO_PI / w
    A = hb.amplitude_m

    def rhs(t, z):
        q, v = z[0], z[1]
        xb, vb = A * np.sin(w * t), A * w * np.cos(w * t)
        fs = model.forces(np.array([[q]]), np.array([[v]]), np.array([xb]), np.array([vb]))
        Phi = z[2:].reshape(2, 2)
        Am = np.array([[0.0, 1.0], [fs.d_q[0, 0, 0] / model.mass_kg, fs.d_qdot[0, 0, 0] / model.mass_kg]])
        return np.concatenate([[v, fs.force[0, 0] / model.mass_kg], (Am @ Phi).ravel()])

    q, qd, _, _ = hb.orbit(y, lam, np.zeros(1))
    sol = solve_ivp(rhs, (0.0, T), np.concatenate([[q[0, 0], qd[0, 0]], np.eye(2).ravel()]), method="DOP853",
                    rtol=1e-12, atol=1e-14)
    return sol.y[2:, -1].reshape(2, 2)


def test_floquet_multipliers_equal_direct_integration():
    """Monodromy by vectorised RK4 along the HB orbit against scipy DOP853 on the variational
    equations: 1e-6 with 256 steps, 5e-5 with the default 64."""
    model = DuffingModel(**DUFFING)
    hb = HarmonicBalance(model, 1.0, n_harmonics=15, omega_ref_rad_s=1.0)
    for lam in (0.8, 1.3):
        y, _ = solve_at(hb, hb.initial_unknowns(lam), lam)
        ref = np.sort_complex(np.linalg.eigvals(_direct_monodromy(model, hb, y, lam)))
        fine = np.sort_complex(floquet(hb, y, lam, steps=256).multipliers)
        assert np.max(np.abs(fine - ref)) < 1e-6, (fine, ref)  # RK4: error ~ steps^-4
        default = np.sort_complex(floquet(hb, y, lam).multipliers)  # 64 steps, the default
        assert np.max(np.abs(default - ref)) < 5e-5, (default, ref)


@dataclass
class MathieuModel:
    """q'' + 2 lambda q' + w0^2 (1 + h sin(Omega t)) q = 0, as an HB model (excitation amplitude 1)."""

    w0: float = 1.0
    h: float = 0.02
    lam: float = 0.002
    name: str = "mathieu"
    n_dof: int = 1
    input_signal: Signal = Signal("excitation", 0, 0, "x")
    output_signal: Signal = Signal("dof", 0, 0, "q")

    @property
    def mass_matrix(self):
        return np.array([[1.0]])

    def forces(self, q, qd, xb, vb):
        x, N = q[:, 0], len(q)
        k = self.w0 ** 2 * (1.0 + self.h * xb)
        return ForceSamples((-k * x - 2 * self.lam * qd[:, 0])[:, None], (-k)[:, None, None],
                            np.full((N, 1, 1), -2 * self.lam), (-self.w0 ** 2 * self.h * x)[:, None], np.zeros((N, 1)))

    def static_state(self):
        return np.zeros(1)

    def check_orbit(self, *args):
        return OrbitCheck()


def _mathieu_pd_direct(m, omega):
    """Largest-modulus multiplier minus -1 test: det(Phi + I) of the Mathieu equation by scipy."""
    T = TWO_PI / omega

    def rhs(t, z):
        Phi = z.reshape(2, 2)
        A = np.array([[0.0, 1.0], [-m.w0 ** 2 * (1 + m.h * np.sin(omega * t)), -2 * m.lam]])
        return (A @ Phi).ravel()

    Phi = solve_ivp(rhs, (0, T), np.eye(2).ravel(), method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1].reshape(2, 2)
    return float(np.linalg.det(Phi + np.eye(2)))


def test_mathieu_principal_tongue_is_found_as_two_period_doublings():
    """The trivial solution of the damped Mathieu equation loses stability by period doubling at the
    edges of the principal tongue.  Landau & Lifshitz, Mechanics, Sec. 27 (Eq. 27.13, with friction
    Sec. 29): |Omega - 2 w0| < sqrt((h w0 / 2)^2 - 4 lambda^2), first order in h, so within h^2 w0
    (4e-4 rad/s here); and within 1e-6 rad/s of an independent scipy Floquet bisection."""
    m = MathieuModel()
    fr = frequency_response(m, 1.0, 1.9 / TWO_PI, 2.1 / TWO_PI, n_harmonics=3, switch_branches=False,
                            tolerance_hz=1e-8)
    pd = sorted(TWO_PI * b.frequency_hz for b in fr.bifurcations if b.kind == "period_doubling")
    assert len(pd) == 2
    half = math.sqrt((m.h * m.w0 / 2) ** 2 - 4 * m.lam ** 2)
    assert abs(pd[0] - (2 - half)) < m.h ** 2 * m.w0
    assert abs(pd[1] - (2 + half)) < m.h ** 2 * m.w0
    exact = [brentq(lambda w: _mathieu_pd_direct(m, w), a, b, xtol=1e-12) for a, b in ((1.98, 2.0), (2.0, 2.02))]
    assert np.allclose(pd, exact, atol=1e-6), (pd, exact)


def test_one_third_subharmonic_branch_of_the_duffing_oscillator_is_found_and_stays_in_the_time_domain():
    """Hardening Duffing forced near 3 w0 (Nayfeh & Mook 1979, Sec. 4.1.4: the 1/3 sub-harmonic exists
    above a threshold forcing, born in a fold, not on the period-1 branch).  The period-3 branch is
    found from guesses, has a fold at its low-frequency end, and a stable orbit on it, integrated by
    scipy (DOP853, rtol 1e-11) from the HB state for 30 forcing periods, stays on it: deviation below
    1e-6 of its amplitude, f/3 line within 1e-6 relative."""
    from qzs_drake.analyses.hbm.branches import add_subharmonic_branch

    model = DuffingModel(damping_n_s_per_m=0.02, force_amplitude_n=3.0)
    fr = frequency_response(model, 1.0, 2.5 / TWO_PI, 4.5 / TWO_PI, n_harmonics=5)
    br = add_subharmonic_branch(fr, 3, 3.3 / TWO_PI)
    assert br is not None and br.kind == "period-3"
    assert any(b.kind == "fold" and b.branch_id == br.id for b in fr.bifurcations)
    (y, lam, _), *_ = [s for s in br.solutions_at(3.6 / TWO_PI)
                       if floquet(br.hb, s[0], s[1]).stable()]
    w = br.hb.omega(lam)
    q, qd, _, _ = br.hb.orbit(y, lam, np.zeros(1))
    T3 = 3 * TWO_PI / w
    t_eval = np.linspace(0.0, 10 * T3, 10 * 64 + 1)
    sol = solve_ivp(lambda t, z: [z[1], -0.02 * z[1] - z[0] - z[0] ** 3 + 3.0 * np.sin(w * t)], (0.0, 10 * T3),
                    [q[0, 0], qd[0, 0]], method="DOP853", rtol=1e-11, atol=1e-13, t_eval=t_eval)
    predicted = br.hb.basis.synthesis(w / 3 * t_eval) @ br.hb.coefficients(y)[:, 0]
    amp = np.ptp(predicted)
    assert np.max(np.abs(sol.y[0] - predicted)) < 1e-6 * amp
    c = br.hb.coefficients(y)[:, 0]
    last = slice(len(t_eval) - 65, len(t_eval) - 1)
    a1 = 2 * np.mean(sol.y[0][last] * np.exp(-1j * w / 3 * t_eval[last]))
    assert abs(abs(a1) - math.hypot(c[1], c[2])) < 1e-6 * math.hypot(c[1], c[2])


def test_the_crossing_multiplier_names_the_bifurcation():
    """Seydel, Ch. 7: +1 fold (or branch point), -1 period doubling, a complex pair Neimark-Sacker,
    at exp(+-2 pi i / 3) a period tripling."""
    from qzs_drake.analyses.hbm.bifurcations import classify

    inside = np.array([0.3 + 0.0j, 0.2 + 0.0j])
    assert classify(inside, np.array([1.02 + 0j, 0.2 + 0j])) == "fold"
    assert classify(np.array([-1.02 + 0j, 0.2 + 0j]), inside) == "period_doubling"
    z = 1.01 * np.exp(1j * 1.0)
    assert classify(inside, np.array([z, np.conj(z)])) == "neimark_sacker"
    z = 1.01 * np.exp(2j * np.pi / 3)
    assert classify(inside, np.array([z, np.conj(z)])) == "period_tripling"


def test_up_and_down_sweeps_follow_the_stable_branch_and_jump_at_the_folds():
    """Hardening Duffing: between its two folds three periodic solutions coexist (two stable).  The up
    sweep stays on the resonant (large) branch up to the upper fold and drops after it; the down sweep
    stays on the small branch down to the lower fold and jumps up after it; outside the folds both
    sweeps give the one solution there is."""
    from qzs_drake.analyses.hbm.rows import sweep_rows

    model = DuffingModel(**DUFFING)
    fr = frequency_response(model, 1.0, 0.5 / TWO_PI, 2.0 / TWO_PI, n_harmonics=5, switch_branches=False)
    f_up, f_down = sorted(b.frequency_hz for b in fr.bifurcations if b.kind == "fold")
    freqs = np.linspace(f_up - 0.02, f_down + 0.02, 25)
    up = sweep_rows(fr, freqs, "up")
    down = sweep_rows(fr, freqs, "down")[::-1]
    for f, u, d in zip(freqs, up, down):
        a_up, a_down = u["output_first_harmonic_m"], d["output_first_harmonic_m"]
        assert u["stability"] == d["stability"] == "stable"
        if f_up < f < f_down:
            assert a_up > 1.5 * a_down, f  # hysteresis: the two stable branches
        else:
            assert abs(a_up - a_down) < 1e-9 * a_up, f
