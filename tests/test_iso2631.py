"""ISO 2631-1 Wk weighting and comfort, against the standard's tabulated values (seed digest)."""

import math

import numpy as np
import pytest

from qzs_drake.analyses.iso2631 import comfort_class, comfort_classes, weighted_rms, wk_weighting


@pytest.mark.parametrize("f_hz, wk", [(1.0, 0.482), (6.3, 1.054), (80.0, 0.132)])
def test_wk_matches_the_standard(f_hz, wk):
    assert abs(wk_weighting(f_hz)) == pytest.approx(wk, abs=1.5e-3)


def test_wk_band_limits():
    assert abs(wk_weighting(0.01)) < 1e-3  # 0.4 Hz high-pass
    assert abs(wk_weighting(1000.0)) < 0.01  # 100 Hz low-pass
    f = np.geomspace(0.5, 80, 200)
    assert np.argmax(np.abs(wk_weighting(f))) == pytest.approx(np.argmin(np.abs(f - 6.3)), abs=25)


def test_weighted_rms_of_sines():
    fs = 1000.0
    t = np.arange(0, 20.0, 1 / fs)
    for f, wk in ((1.0, 0.482), (6.3, 1.054)):
        a = 2.0 * np.sin(2 * math.pi * f * t)
        assert weighted_rms(a, fs) == pytest.approx(2.0 / math.sqrt(2) * wk, rel=3e-3)
    two = np.sin(2 * math.pi * 1.0 * t) + np.sin(2 * math.pi * 6.3 * t)
    assert weighted_rms(two, fs) == pytest.approx(math.sqrt((0.482 ** 2 + 1.054 ** 2) / 2), rel=3e-3)


def test_comfort_classes():
    assert comfort_class(0.2) == "not uncomfortable"
    assert comfort_class(0.4) == "a little uncomfortable"
    assert comfort_class(0.9) == "fairly uncomfortable"
    assert comfort_class(1.2) == "uncomfortable"
    assert comfort_class(2.2) == "very uncomfortable"
    assert comfort_class(3.0) == "extremely uncomfortable"
    assert comfort_classes(0.55) == ["a little uncomfortable", "fairly uncomfortable"]
    with pytest.raises(ValueError, match="a_w_m_s2"):
        comfort_class(-1.0)


# ---------------------------------------------- VDV, MTVV, crest factor (clause 6.3)
from qzs_drake.analyses.iso2631 import (assess_rms_sufficiency, comfort_metrics, crest_factor,  # noqa: E402
                                        maximum_transient_vibration_value, running_rms, vibration_dose_value)


def test_pure_sine_closed_forms():
    # a = A sin(w t) over whole periods: rms A/sqrt2, crest sqrt2, VDV = A (3T/8)^(1/4), MTVV = A/sqrt2
    fs, A, T = 2000.0, 1.3, 10.0
    t = np.arange(0, T, 1 / fs)
    a = A * np.sin(2 * math.pi * 4.0 * t)
    assert crest_factor(a) == pytest.approx(math.sqrt(2), rel=1e-6)
    assert vibration_dose_value(a, fs) == pytest.approx(A * (3 * T / 8) ** 0.25, rel=1e-9)
    assert maximum_transient_vibration_value(a, fs) == pytest.approx(A / math.sqrt(2), rel=1e-9)
    assert np.ptp(running_rms(a, fs)) < 1e-9  # stationary: every 1 s window the same
    m = comfort_metrics(a, fs, weighted=True)
    assert m.rms_sufficient and m.reasons == ()
    assert m.vdv_ratio == pytest.approx((3 / 8) ** 0.25 * math.sqrt(2), rel=1e-6)  # 1.107
    assert m.mtvv_ratio == pytest.approx(1.0, rel=1e-6)
    # weighting first: a 6.3 Hz sine is scaled by |Wk| = 1.054 in every measure
    w = comfort_metrics(A * np.sin(2 * math.pi * 6.3 * t), fs)
    assert w.weighted_rms_m_s2 == pytest.approx(A / math.sqrt(2) * 1.054, rel=3e-3)
    assert w.vdv_m_s1_75 == pytest.approx(A * 1.054 * (3 * T / 8) ** 0.25, rel=3e-3)


def test_shocks_make_rms_insufficient():
    # a rectangular pulse of height P and width d on a quiet record of length T:
    # rms = P sqrt(d/T), VDV = P d^(1/4), crest sqrt(T/d), MTVV (tau 1 s >= d) = P sqrt(d/tau)
    fs, T, d, P = 1000.0, 20.0, 0.05, 10.0
    a = np.zeros(int(T * fs))
    a[5000:5000 + int(d * fs)] = P
    m = comfort_metrics(a, fs, weighted=True)
    assert m.weighted_rms_m_s2 == pytest.approx(P * math.sqrt(d / T))
    assert m.vdv_m_s1_75 == pytest.approx(P * d ** 0.25)
    assert m.crest_factor == pytest.approx(math.sqrt(T / d))  # 20 > 9
    assert m.mtvv_m_s2 == pytest.approx(P * math.sqrt(d / 1.0))
    assert not m.rms_sufficient
    assert len(m.reasons) == 3 and "crest factor" in m.reasons[0]
    assert m.to_dict()["reasons"] == list(m.reasons)


def test_each_criterion_alone():
    ok, reasons, *_ = assess_rms_sufficiency(1.0, 1.0, 1.0, 9.5, 1.0)
    assert not ok and reasons == ("crest factor 9.5 > 9",)
    ok, reasons, ratio, _ = assess_rms_sufficiency(1.0, 1.0, 1.6, 2.0, 1.0)
    assert not ok and ratio == pytest.approx(1.6)
    ok, reasons, _, ratio = assess_rms_sufficiency(1.0, 1.8 * 16 ** 0.25, 1.0, 2.0, 16.0)
    assert not ok and ratio == pytest.approx(1.8)
    assert assess_rms_sufficiency(1.0, 1.0, 1.0, 9.0, 1.0)[0]  # limits are inclusive-ok


def test_bad_signals_are_refused():
    with pytest.raises(ValueError, match="NaN or inf"):
        vibration_dose_value([0.0, np.nan, 1.0], 100.0)
    with pytest.raises(ValueError, match="sample_rate_hz"):
        vibration_dose_value([0.0, 1.0], -1.0)
    with pytest.raises(ValueError, match="no longer than the record"):
        running_rms(np.ones(50), 100.0)  # 0.5 s record, 1 s window
