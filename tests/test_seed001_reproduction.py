"""Seed 001 reproduced: the targets of issue 3 point 6, checked against the seed's numbers.

Where this model and the seed's MSC Adams model disagree (dMax's resonance at 5 mm), the
test states the seed's number and is an expected failure with the measured reason; the
README explains it.
"""

import numpy as np
import pytest

from qzs_drake.analyses.quarter_car_rig import resonance, transmissibility_curves
from qzs_drake.analyses.ride_metrics import bump_test, linear_modes, ride_metrics, simulate_ride
from qzs_drake.params.model_file import load_model
from qzs_drake.physics.road_profiles import band_limited_road


@pytest.fixture(scope="module")
def models():
    # The seed's MSC Adams models have no bump or rebound stops; the shipped sets do (their
    # "end_stops"), and at 50 mm the hub-driven dMax reaches them at resonance.  The seed is
    # reproduced without them.
    return {n: load_model(n).without_element("end_stops") for n in ("traditional", "dmax", "paper")}


def _peak(params, amplitude_mm, f_lo, f_hi, n, direction="up"):
    return resonance(transmissibility_curves(params, amplitude_mm, np.geomspace(f_lo, f_hi, n), direction))


def test_traditional_natural_frequency_about_1p3_hz(models):
    f1 = linear_modes(models["traditional"]).undamped_frequencies_hz[0]
    assert f1 == pytest.approx(1.3, abs=0.15)  # seed Sec. 6: "around 1.3 Hz"
    peak = _peak(models["traditional"], 5.0, 0.7, 2.2, 9)
    assert peak["frequency_hz"] == pytest.approx(1.3, abs=0.15)


@pytest.fixture(scope="module")
def dmax_peak_5mm(models):
    return _peak(models["dmax"], 5.0, 0.12, 2.0, 14)


def test_dmax_resonance_below_traditional(models, dmax_peak_5mm):
    trad = _peak(models["traditional"], 5.0, 0.7, 2.2, 9)
    assert dmax_peak_5mm["frequency_hz"] < trad["frequency_hz"]
    assert dmax_peak_5mm["peak"] < trad["peak"]  # seed: lower transmissibility at resonance


@pytest.mark.xfail(strict=True, reason=(
    "seed 001 (MSC Adams, full double wishbone) puts dMax's 5 mm resonance at about 1 Hz; "
    "with the exact oblique-spring law through the wishbone-seed001 linkage's MR(z) (issue 19) the car "
    "rests 9.7 mm below the linkage's design position, the equilibrium wheel rate is 0.47 N/mm and the "
    "5 mm peak is at 0.24 Hz (0.66 N/mm and 0.30 Hz with the constant ratio).  About 1 Hz is reached only "
    "at 50 mm, where the hardening of the law lifts it (next test).  See docs/quarter_car.md."))
def test_dmax_resonance_at_5_mm_about_1_hz(dmax_peak_5mm):
    assert dmax_peak_5mm["frequency_hz"] == pytest.approx(1.0, abs=0.2)


def test_dmax_resonance_at_50_mm_about_1_hz(models):
    peak = _peak(models["dmax"], 50.0, 0.6, 1.6, 9)
    assert peak["frequency_hz"] == pytest.approx(1.0, abs=0.2)


@pytest.fixture(scope="module")
def bumps(models):
    return {n: bump_test(p, 0.05) for n, p in models.items()}


def test_dmax_bump_attenuation_better_than_traditional(bumps):
    trad, dmax = bumps["traditional"].attenuation, bumps["dmax"].attenuation
    assert dmax < trad
    # seed Fig. 33: 67 % -> 86 %, read as 1 - a_rms chassis / a_rms wheel
    assert 1 - trad == pytest.approx(0.67, abs=0.05)
    assert 1 - dmax == pytest.approx(0.86, abs=0.05)


def test_paper_fails_to_return_dmax_returns(bumps):
    assert bumps["dmax"].returns_to_equilibrium
    assert not bumps["paper"].returns_to_equilibrium
    assert bumps["traditional"].returns_to_equilibrium


def test_qzs_better_on_the_1_to_3p5_hz_road(models):
    road = band_limited_road(1.0, 3.5, "E", 15.0, 150.0, seed=0)
    att = {n: ride_metrics(simulate_ride(p, road), 2.0).attenuation for n, p in models.items()}
    assert att["dmax"] < att["traditional"]
    assert att["paper"] < att["traditional"]


def test_table_2_stiffness_signs(models):
    # Adams: dMax slightly negative at equilibrium (-0.456 N/mm); reference model -4.42 N/mm minimum
    assert -0.456e3 < models["dmax"].element("suspension").mechanism.minimum_stiffness_n_per_m < 0
    assert models["paper"].element("suspension").mechanism.minimum_stiffness_n_per_m == pytest.approx(-4.42e3, rel=0.01)
