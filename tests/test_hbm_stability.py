"""Floquet stability on stiff and friction orbits (issue 16, point 2): the verdicts against closed forms.

A linear base-excited isolator's multipliers are exp(lambda_i T), lambda_i the eigenvalues of
[[0, 1], [-k/m, -c/m]] (a linear ODE with constant coefficients: Floquet's theorem with a constant
matrix), whatever the orbit; a mass stuck to its base by tanh-smoothed Coulomb friction (relative
velocity far below the velocity scale v_s) is the same linear system with c = F_c / v_s.  Explicit RK4
with 64 steps overflows on all three (h |lambda| of 70 to 3000: multipliers of 1e174 before the fix).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from qzs_drake.analyses.hbm.floquet import expm_batch, floquet, monodromy, monodromy_rk4
from qzs_drake.analyses.hbm.harmonic_balance import HarmonicBalance, solve_from_rest
from qzs_drake.analyses.hbm.models import hb_model
from qzs_drake.analyses.hbm.sweep import hbm_frequency_response
from qzs_drake.elements.registry import make_element
from qzs_drake.params.model import isolator
from qzs_drake.params.model_file import load_model


def _linear_rig(mass_kg, k_n_per_m, c_n_s_per_m):
    return isolator("linear", mass_kg, [make_element("linear_spring", "spring", ("mass", "base"),
                                                     stiffness_n_per_m=k_n_per_m),
                                        make_element("viscous", "damper", ("mass", "base"), c_n_s_per_m=c_n_s_per_m)])


def _closed_form_log_moduli(m, k, c, frequency_hz):
    """ln |mu_i| = Re(lambda_i) T, largest first."""
    lam = np.linalg.eigvals(np.array([[0.0, 1.0], [-k / m, -c / m]]))
    return np.sort(lam.real / frequency_hz)[::-1]


def _solve(model, amplitude_m, frequency_hz, n_harmonics=5):
    hb = HarmonicBalance(model, amplitude_m, n_harmonics)
    lam = hb.lam(frequency_hz)
    y, _ = solve_from_rest(hb, lam)
    return hb, y, lam


@pytest.mark.parametrize("m, k, c, f", [
    (1.0, 1e4, 100.0, 0.0217),  # quasi-static, damped: |mu| = exp(-c T / 2 m) = exp(-2300)
    (1e-6, 1e3, 1.0, 5.0),  # an overdamped 1e-6 kg mass: exp(-200) and exp(-2e5)
])
def test_stiff_linear_orbits_are_stable_with_the_closed_form_multipliers(m, k, c, f):
    model = hb_model(_linear_rig(m, k, c))
    hb, y, lam = _solve(model, 1e-3, f)
    fl = floquet(hb, y, lam)
    assert fl.stable()
    bound = math.exp(_closed_form_log_moduli(m, k, c, f)[0])  # 0.0 where it underflows
    assert fl.largest_modulus <= max(1e-300, 10.0 * bound)
    # the explicit scheme this replaced is unstable here (what the test guards against)
    with np.errstate(all="ignore"):
        rk4 = np.abs(np.linalg.eigvals(monodromy_rk4(hb, y, lam))) if np.all(np.isfinite(
            monodromy_rk4(hb, y, lam))) else np.array([np.inf])
    assert np.max(rk4) > 1.0


def test_a_stuck_tanh_friction_orbit_is_stable():
    """1 kg on a 1e4 N/m spring and F_c = 200 N Coulomb friction (v_s 1 mm/s) to a base moving 0.01 mm at
    2 Hz: the friction (200 N) far exceeds the spring and inertia forces (< 1 N): the mass moves with the base,
    the friction acts as a damper of F_c / v_s = 2e5 N s/m: multipliers exp(lambda T) of m s^2 + c s + k,
    ~exp(-k T / c) = 0.975 and ~exp(-c T / m) = exp(-1e5)."""
    rig = isolator("stuck", 1.0, [make_element("linear_spring", "spring", ("mass", "base"), stiffness_n_per_m=1e4),
                                  make_element("coulomb", "friction", ("mass", "base"), friction_force_n=200.0,
                                               velocity_scale_m_s=1e-3)])
    hb, y, lam = _solve(hb_model(rig), 1e-5, 2.0, n_harmonics=7)
    q, qd, xb, vb = hb.orbit(y, lam, hb.basis.tau)
    assert np.max(np.abs(qd[:, 0] - vb)) < 1e-2 * 1e-3  # stuck: relative velocity << v_s
    fl = floquet(hb, y, lam)
    expected = math.exp(_closed_form_log_moduli(1.0, 1e4, 200.0 / 1e-3, 2.0)[0])
    assert fl.stable() and abs(fl.largest_modulus - expected) < 1e-4 and abs(fl.multipliers[1]) < 1e-6


def test_magnus_monodromy_matches_rk4_on_a_smooth_orbit():
    """Where RK4 is accurate (h |lambda| small) the two integrators agree: 1e-6 at 256 steps."""
    model = hb_model(_linear_rig(1.0, 1000.0, 2.0))
    hb, y, lam = _solve(model, 1e-3, 4.0)
    a = np.sort_complex(np.linalg.eigvals(monodromy(hb, y, lam, 256)))
    b = np.sort_complex(np.linalg.eigvals(monodromy_rk4(hb, y, lam, 256)))
    exact = np.sort_complex(np.exp(np.linalg.eigvals(np.array([[0.0, 1.0], [-1000.0, -2.0]])) / 4.0))
    assert np.max(np.abs(a - b)) < 1e-6 and np.max(np.abs(a - exact)) < 1e-6


def test_expm_batch_against_the_eigen_decomposition():
    rng = np.random.default_rng(3)
    V = rng.normal(size=(5, 3, 3))
    lam = np.stack([rng.normal(size=3) * s for s in (1e-3, 0.3, 3.0, 30.0, 300.0)])
    X = V @ (lam[:, :, None] * np.linalg.inv(V))
    ref = V @ (np.exp(lam)[:, :, None] * np.linalg.inv(V))
    got = expm_batch(X)
    assert np.allclose(got, ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())


def _where_the_kind_puts_it(kind, mu) -> bool:
    """Seydel 2010, Sec. 7.4: a period doubling has a multiplier at -1, a fold or branch point one at +1, a
    Neimark-Sacker a complex pair on the unit circle (0.05 slack)."""
    mu = complex(*mu)
    if kind == "period_doubling":
        return abs(mu + 1.0) < 0.05
    if kind in ("fold", "branch_point"):
        return abs(mu - 1.0) < 0.05
    return abs(abs(mu) - 1.0) < 0.05 and abs(mu.imag) > 0.05


def test_every_reported_bifurcation_has_the_multiplier_its_kind_says():
    """Seed 000 at 10.7 kg, 1 mm pk-pk, c 0.2 N s/mm over 4-22 Hz: before the check a 'branch_point' at 9.02 Hz
    with multiplier 0 and one at 20.99 Hz with -0.10+0.63j were reported (and, elsewhere, 'period_doubling'
    with -0.068, 'fold' with -0.79+0.34j)."""
    fr = hbm_frequency_response(load_model("seed-000", mass_kg=10.7, c_n_s_per_m=200.0), [4.0, 22.0], 0.5e-3)
    assert fr.bifurcations
    for b in fr.bifurcations:
        d = b.as_dict()
        assert d["critical_multiplier"] is not None and _where_the_kind_puts_it(d["kind"], d["critical_multiplier"]), d
