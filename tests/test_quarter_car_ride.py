"""Ride metrics: attenuation definition, bump return, road runs, integrator agreement."""

import numpy as np
import pytest

from qzs_drake.analyses.ride_metrics import (attenuation, bump_test, returned_to_equilibrium, ride_metrics,
                                             simulate_ride)
from qzs_drake.params.model_file import load_model
from qzs_drake.physics.road_profiles import BumpRoad, HarmonicRoad, band_limited_road


def test_attenuation_is_the_ratio_of_rms_with_means_removed():
    t = np.linspace(0, 10, 10001)
    a_wheel = 3.0 * np.sin(2 * np.pi * 2 * t) + 5.0
    a_chassis = 0.6 * np.sin(2 * np.pi * 2 * t + 1.0) - 2.0
    assert attenuation(a_chassis, a_wheel) == pytest.approx(0.2, rel=1e-3)


def test_linear_car_on_a_harmonic_road_has_the_linear_steady_state():
    """Traditional quarter car, 2 Hz road of 5 mm: the chassis/road amplitude ratio equals the
    closed-form |Z/H| of seed 001 Eq. 15 with the tyre damping zero: the constant-ratio car (linear; the
    shipped one's MR(z) makes it slightly nonlinear, issue 19)."""
    p = load_model("traditional", constant_motion_ratio=True)
    f, H = 2.0, 0.005
    rec = simulate_ride(p, HarmonicRoad(H, f, duration_s=20.0))
    w = rec.window(12.0, 20.0)
    ms, mn, k, c, pt = 100.0, 15.0, 14200.0 * 0.74627 ** 2, 1312.0 * 0.74627 ** 2, 80000.0
    W = 2 * np.pi * f
    f1 = ms * mn * W ** 4 - ((pt + k) * ms + k * mn) * W ** 2 + pt * k
    f2 = pt - (ms + mn) * W ** 2
    Z_over_H = abs(pt * (k + 1j * c * W) / (f1 + 1j * c * W * f2))  # Eq. 15 (its sign of i is immaterial)
    amp = 0.5 * np.ptp(rec.z_s_m[w])
    assert amp / H == pytest.approx(Z_over_H, rel=2e-3)


@pytest.mark.parametrize("name, returns", [("traditional", True), ("dmax", True), ("paper", False)])
def test_bump_return_to_equilibrium(name, returns):
    b = bump_test(load_model(name), 0.05)
    assert b.returns_to_equilibrium is returns
    if not returns:  # it settled in the other well, at rest
        assert b.other_stable_equilibria_mm
        assert b.final_travel_mm == pytest.approx(b.other_stable_equilibria_mm[0], abs=0.1)
        assert abs(b.final_body_speed_m_s) < 1e-3
    assert 0.0 < b.attenuation < 1.0


def test_small_bump_does_not_move_paper_between_wells():
    assert bump_test(load_model("paper"), 0.005, duration_s=6.0).returns_to_equilibrium


def test_returned_to_equilibrium_reads_the_record_end():
    rec = simulate_ride(load_model("dmax"), BumpRoad(0.02, duration_s=1.0))
    assert not returned_to_equilibrium(rec)  # still moving 0.2 s after the bump
    assert returned_to_equilibrium(rec, tolerance_m=1.0, speed_tolerance_m_s=10.0)


def test_integrators_agree_on_a_road_run():
    p = load_model("dmax")
    road = band_limited_road(1.0, 3.5, "E", 15.0, 90.0, seed=5)
    a = ride_metrics(simulate_ride(p, road), 2.0)
    b = ride_metrics(simulate_ride(p, road, integrator="runge_kutta3", accuracy=1e-7), 2.0)
    assert a.attenuation == pytest.approx(b.attenuation, rel=1e-3)
    assert a.comfort_wk_rms_m_s2 == pytest.approx(b.comfort_wk_rms_m_s2, rel=1e-3)
    assert a.tyre_load_rms_n == pytest.approx(b.tyre_load_rms_n, rel=1e-3)
    assert a.tyre_off_road_fraction == 0.0


def test_ride_metrics_carry_the_iso2631_clause_6_3_measures():
    """A ride's metrics give VDV, MTVV and the crest factor of the Wk-weighted chassis acceleration,
    and the standard's verdict on the r.m.s.; they equal iso2631.comfort_metrics on the same window."""
    from qzs_drake.analyses.iso2631 import comfort_metrics
    from qzs_drake.analyses.ride_metrics import bump_test

    result = bump_test(load_model("traditional"), 0.05)
    m, rec = result.metrics, result.record
    w = rec.window(*m.window_s)
    ref = comfort_metrics(rec.a_s_m_s2[w], rec.sample_rate_hz)
    assert m.comfort_wk_rms_m_s2 == ref.weighted_rms_m_s2
    assert (m.comfort_vdv_m_s1_75, m.comfort_mtvv_m_s2, m.comfort_crest_factor) == (
        ref.vdv_m_s1_75, ref.mtvv_m_s2, ref.crest_factor)
    # a bump is a shock: the r.m.s. alone does not describe it (ISO 2631-1 clause 6.3.3)
    assert m.comfort_rms_sufficient is False and m.comfort_rms_insufficient_reasons
    assert m.comfort_crest_factor > 1.0 and m.comfort_vdv_m_s1_75 > 0.0
