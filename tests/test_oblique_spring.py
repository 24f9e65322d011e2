"""Oblique-spring QZS mechanism: exact law against an independent 3-D vector sum, the seed's
dimensionless forms (Eqs. 5-9) and Table 2, equilibria, QZS band, errors."""

import math

import numpy as np
import pytest

from qzs_drake.physics.oblique_spring import (GAMMA_OPT, NoEquilibriumError, ObliqueSpringMechanism,
                                              alpha_qzs, gamma_qzs, seed_dimensionless_force,
                                              seed_dimensionless_stiffness, seed_qzs_travel)

# Seed 001 Table 2 (dMax)
K_V, K_H, L0_MM, A_MM, P_V = 14.24, 4.3, 110.227, 60.0, 1317.6


def vector_sum_force(delta_m, K_v, P_v, K_h, L0, a, n=4):
    """Independent check: n springs from the strut axis (height -delta above the lower body)
    to points at radius a, 360/n degrees apart, summed as 3-D vectors; plus the vertical spring."""
    fz = P_v + K_v * delta_m
    top = np.array([0.0, 0.0, -delta_m])
    for k in range(n):
        phi = 2 * math.pi * k / n
        bottom = np.array([a * math.cos(phi), a * math.sin(phi), 0.0])
        vec = top - bottom
        length = np.linalg.norm(vec)
        force_on_top = K_h * (L0 - length) * vec / length  # compressed spring pushes the ends apart
        fz += force_on_top[2]
    return fz


@pytest.fixture
def dmax():
    return ObliqueSpringMechanism.from_seed_table(K_V, K_H, L0_MM, A_MM, P_v_n=P_V, stroke_limit_mm=80.0)


def test_exact_law_is_the_vector_sum_of_the_springs(dmax):
    for d in np.linspace(-0.09, 0.09, 19):
        expected = vector_sum_force(d, 14240.0, P_V, 4300.0, 0.110227, 0.06)
        assert dmax.force_n(d) == pytest.approx(expected, rel=1e-12, abs=1e-9)


def test_stiffness_is_the_derivative_of_the_force(dmax):
    h = 1e-7
    for d in np.linspace(-0.08, 0.08, 17):
        fd = (dmax.force_n(d + h) - dmax.force_n(d - h)) / (2 * h)
        assert dmax.stiffness_n_per_m(d) == pytest.approx(fd, rel=1e-6, abs=1e-3)


def test_autodiff_gives_the_stiffness(dmax):
    from pydrake.autodiffutils import AutoDiffXd

    for d in (-0.03, 0.0, 0.012):
        f = dmax.force_n(AutoDiffXd(d, [1.0]))
        assert f.value() == pytest.approx(dmax.force_n(d))
        assert f.derivatives()[0] == pytest.approx(dmax.stiffness_n_per_m(d), rel=1e-12)


def test_matches_the_seed_dimensionless_forms_eqs_5_and_9():
    # Seed sizing: vertical spring free where the oblique springs are free (P_v = K_v h0).
    alpha, gamma, L0, K_v = 0.3, 0.52, 0.11, 14000.0
    mech = ObliqueSpringMechanism.from_dimensionless(alpha, gamma, L0, K_v)
    h0 = mech.free_height_m
    x_hat = np.linspace(0.05, 1.6, 40)
    delta = x_hat * L0 - h0  # seed x from the free configuration
    assert mech.force_n(delta) / (K_v * L0) == pytest.approx(seed_dimensionless_force(x_hat, alpha, gamma), rel=1e-10)
    assert mech.stiffness_n_per_m(delta) / K_v == pytest.approx(
        seed_dimensionless_stiffness(x_hat, alpha, gamma), rel=1e-10)


def test_table_2_geometry_and_preloads(dmax):
    assert dmax.gamma == pytest.approx(0.544, abs=5e-4)  # Table 2 gamma_QZS
    assert dmax.free_height_m * 1e3 == pytest.approx(92.5, abs=0.05)  # h0
    assert dmax.free_height_m / dmax.oblique_free_length_m == pytest.approx(0.839, abs=5e-4)  # f_adim
    assert K_V * dmax.free_height_m * 1e3 == pytest.approx(P_V, rel=1e-3)  # P_v = K_v h0
    # Table 2 prints P_h = 213.7 N with K_h = alpha K_v = 0.298 x 14.24 = 4.24 N/mm (K_h rounded to 4.3)
    assert 0.298 * K_V * (L0_MM - A_MM) == pytest.approx(213.7, rel=0.01)
    assert dmax.alpha == pytest.approx(0.298, abs=0.005)


def test_minimum_stiffness_is_slightly_negative_at_the_horizontal_position(dmax):
    # finite-difference slope of the independent vector sum at delta = 0
    h = 1e-6
    slope = (vector_sum_force(h, 14240.0, P_V, 4300.0, 0.110227, 0.06)
             - vector_sum_force(-h, 14240.0, P_V, 4300.0, 0.110227, 0.06)) / (2 * h)
    assert dmax.minimum_stiffness_n_per_m == pytest.approx(slope, rel=1e-6)
    # same sign as the seed's Adams result (-0.456 N/mm), much closer to zero
    assert -0.456e3 < dmax.minimum_stiffness_n_per_m < 0.0
    grid = np.linspace(-0.08, 0.08, 1601)
    assert np.argmin(dmax.stiffness_n_per_m(grid)) == 800


def test_gamma_qzs_gives_zero_stiffness_at_the_horizontal_position():
    assert gamma_qzs(0.3) == pytest.approx(0.545, abs=1e-3)  # seed Sec. 3.1: "gamma_QZS ~ 0.545"
    for gamma in (0.4, 0.544, 0.7):
        alpha = alpha_qzs(gamma)
        assert gamma_qzs(alpha) == pytest.approx(gamma)
        mech = ObliqueSpringMechanism.from_dimensionless(alpha, gamma, 0.1, 1e4)
        assert mech.minimum_stiffness_n_per_m == pytest.approx(0.0, abs=1e-8)


def test_gamma_opt_maximises_the_qzs_travel_of_eq_8():
    assert GAMMA_OPT == pytest.approx(0.544, abs=1e-3)
    assert alpha_qzs(GAMMA_OPT) == pytest.approx(0.3, abs=0.005)  # seed: alpha ~ 0.3
    grid = np.linspace(0.2, 0.9, 7001)
    travel = [seed_qzs_travel(1.0, g) for g in grid]
    assert grid[int(np.argmax(travel))] == pytest.approx(GAMMA_OPT, abs=2e-4)


@pytest.mark.parametrize("K0_hat", [0.25, 0.5, 1.0])
def test_qzs_band_matches_eq_8(K0_hat):
    gamma, L0, K_v = 0.544, 0.110227, 14240.0
    mech = ObliqueSpringMechanism.from_dimensionless(alpha_qzs(gamma), gamma, L0, K_v)
    lo, hi = mech.qzs_band(K0_hat * K_v)
    assert hi == pytest.approx(-lo)
    assert hi / L0 == pytest.approx(seed_qzs_travel(K0_hat, gamma), rel=1e-9)
    assert mech.stiffness_n_per_m(hi) == pytest.approx(K0_hat * K_v, rel=1e-9)


def test_dmax_qzs_band_below_k_v(dmax):
    lo, hi = dmax.qzs_band(dmax.vertical_stiffness_n_per_m)
    # K < K_v <=> L^3 < L0 a^2 (Eq. 2): half-width = L0 d_hat(K0_hat = 1, gamma) of Eq. 8
    assert hi == pytest.approx(dmax.oblique_free_length_m * seed_qzs_travel(1.0, dmax.gamma), rel=1e-9)
    assert hi * 1e3 == pytest.approx(42.4, abs=0.1)
    assert dmax.negative_stiffness_band()[1] > 0  # K_min < 0: a small negative-stiffness band


def test_equilibria_monostable_under_the_table_3_load(dmax):
    load = 1.34 * 100 * 9.81  # K_pyld m g, Table 3
    eqs = dmax.equilibria_for_load(load)
    assert len(eqs) == 1 and eqs[0].stable
    assert dmax.force_n(eqs[0].compression_m) == pytest.approx(load, rel=1e-12)
    assert eqs[0].compression_m < 0  # load below P_v: less compressed than horizontal
    assert dmax.static_equilibrium(load).compression_m == eqs[0].compression_m


def test_bistable_when_the_load_equals_the_preload(dmax):
    eqs = dmax.equilibria_for_load(P_V)
    assert [e.stable for e in eqs] == [True, False, True]
    assert eqs[1].compression_m == pytest.approx(0.0, abs=1e-12)
    assert eqs[0].compression_m == pytest.approx(-eqs[2].compression_m)
    for e in eqs:
        assert vector_sum_force(e.compression_m, 14240.0, P_V, 4300.0, 0.110227, 0.06) == pytest.approx(P_V, rel=1e-12)
    # first equilibrium reached by quasi-static loading is the less compressed well
    assert dmax.static_equilibrium(P_V).compression_m == eqs[0].compression_m


def test_no_equilibrium_within_the_stroke_is_refused():
    mech = ObliqueSpringMechanism.from_seed_table(K_V, K_H, L0_MM, A_MM, P_v_n=P_V, stroke_limit_mm=40.0)
    with pytest.raises(NoEquilibriumError, match="vertical_preload_n"):
        mech.static_equilibrium(P_V + 1500.0)


def test_non_physical_parameters_are_refused():
    with pytest.raises(ValueError, match="oblique_free_length_m"):
        ObliqueSpringMechanism(14240.0, 1300.0, 4300.0, 0.05, 0.06)
    with pytest.raises(ValueError, match="vertical_stiffness_n_per_m"):
        ObliqueSpringMechanism(-1.0, 1300.0, 4300.0, 0.11, 0.06)
    with pytest.raises(ValueError, match="n_oblique"):
        ObliqueSpringMechanism(14240.0, 1300.0, 4300.0, 0.11, 0.06, n_oblique=0)
