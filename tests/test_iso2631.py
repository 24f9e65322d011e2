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


# ------------------------------------ issue 18 item 15: Wk in the time domain (ISO 8041 test signals)
def _fft_weighting(a, fs):
    """What weighted_signal did before: the FFT of the (mean-removed) record times Wk (a periodic record)."""
    spectrum = np.fft.rfft(a - np.mean(a))
    return np.fft.irfft(spectrum * wk_weighting(np.fft.rfftfreq(len(a), 1.0 / fs)), n=len(a))


ANNEX_A = [(1.0, 0.482), (6.3, 1.054), (80.0, 0.132)]  # ISO 2631-1 Annex A |Wk| (seed digest)


@pytest.mark.parametrize("fs", [4000.0, 8000.0])
def test_the_digital_filter_has_the_annex_a_magnitudes(fs):
    from scipy.signal import sosfreqz

    from qzs_drake.analyses.iso2631 import wk_filter_sos

    _, h = sosfreqz(wk_filter_sos(fs), worN=[f for f, _ in ANNEX_A], fs=fs)
    np.testing.assert_allclose(np.abs(h), [w for _, w in ANNEX_A], atol=1.5e-3)


@pytest.mark.parametrize("fs", [300.0, 500.0, 1000.0, 2000.0, 5000.0])
@pytest.mark.parametrize("f_hz, wk", ANNEX_A + [(15.915, None)])
def test_weighted_sines_have_the_annex_a_magnitudes_at_every_rate(fs, f_hz, wk):
    """Steady sines, and the ISO 8041 reference signal (15.915 Hz, omega 100 rad/s, 1 m/s^2 r.m.s.)
    against the analog Wk of ISO 2631-1 Annex A: within 0.1 % from 500 Hz sampling up, 0.2 % at 300 Hz."""
    from qzs_drake.analyses.iso2631 import weighted_signal

    t = np.arange(0.0, 12.0, 1.0 / fs)
    a = math.sqrt(2.0) * np.sin(2 * math.pi * f_hz * t)  # 1 m/s^2 r.m.s.
    aw = weighted_signal(a, fs)[int(4.0 * fs):]  # the meter settled
    rms = float(np.sqrt(np.mean(aw * aw)))
    if wk is not None:
        assert rms == pytest.approx(wk, abs=1.5e-3)
    assert rms == pytest.approx(abs(wk_weighting(f_hz)), rel=2e-3 if fs < 500.0 else 1e-3)


def test_a_burst_at_the_end_of_a_short_record_does_not_wrap_around():
    """An ISO 8041 tone burst (the reference frequency, 1 m/s^2 r.m.s., 8 cycles) at the end of a 2 s
    record: the FFT product rings at the record's start, before the burst; the filter is causal."""
    from qzs_drake.analyses.iso2631 import weighted_signal

    fs = 1000.0
    a = np.zeros(2000)
    n = int(round(8 / 15.915 * fs))
    a[-n:] = math.sqrt(2.0) * np.sin(2 * math.pi * 15.915 * np.arange(n) / fs)
    before = slice(0, len(a) - n)
    fft = _fft_weighting(a, fs)
    peak = float(np.max(np.abs(fft)))
    assert float(np.max(np.abs(fft[:200]))) > 0.02 * peak  # the burst's ringing wrapped onto the start
    for initial in ("reflect", "rest"):
        aw = weighted_signal(a, fs, initial=initial)
        assert float(np.max(np.abs(aw[before]))) == 0.0  # nothing before the burst
        assert float(np.max(np.abs(aw))) == pytest.approx(peak, rel=0.25)  # the burst itself is weighted alike


def test_a_shock_at_the_end_changes_the_dose_only_after_it():
    """A half-sine shock (10 m/s^2, 20 ms) at the end of a 3 s record: the running r.m.s. before it is 0
    with the filter; the FFT product spreads the shock over the whole record."""
    from qzs_drake.analyses.iso2631 import running_rms, weighted_signal

    fs = 1000.0
    a = np.zeros(3000)
    a[-40:-20] = 10.0 * np.sin(np.pi * np.arange(20) / 20)
    rr = running_rms(weighted_signal(a, fs), fs)
    assert float(np.max(rr[:len(rr) - 60])) == 0.0
    assert float(np.max(running_rms(_fft_weighting(a, fs), fs)[:len(rr) - 60])) > 0.0


def test_a_constant_offset_weighs_nothing_and_a_meter_at_rest_settles():
    from qzs_drake.analyses.iso2631 import weighted_signal

    fs = 500.0
    a = np.full(5000, 3.0)
    # reflected lead-in, steady states: nothing but the oversampling's image residue (< 1e-6 of the offset)
    assert float(np.max(np.abs(weighted_signal(a, fs, initial="reflect")))) < 3e-6
    assert float(np.max(np.abs(weighted_signal(a, 5000.0, initial="reflect")))) < 1e-9  # no oversampling: ~nothing
    rest = weighted_signal(a, fs, initial="rest")  # switched on under 3 m/s^2: a start-up transient that decays
    assert float(np.max(np.abs(rest[:500]))) > 0.1 and float(np.max(np.abs(rest[-500:]))) < 1e-3


def test_weighting_arguments_are_checked():
    from qzs_drake.analyses.iso2631 import weighted_signal, wk_filter_sos
    from qzs_drake.checks import ParameterError, RangeWarning

    with pytest.raises(ParameterError, match="NaN or inf.*acceleration_m_s2\\[1\\]"):
        weighted_signal([0.0, np.nan, 1.0, 2.0], 1000.0)
    with pytest.raises(ParameterError, match="sample_rate_hz"):
        weighted_signal(np.zeros(10), float("nan"))
    with pytest.raises(ParameterError, match="must be an array of numbers"):
        weighted_signal("1,2,3,4", 1000.0)
    with pytest.raises(ParameterError, match="initial"):
        weighted_signal(np.zeros(10), 1000.0, initial="warm")
    with pytest.raises(ParameterError, match="Nyquist"):
        wk_filter_sos(150.0)
    with pytest.warns(RangeWarning, match="^sample_rate_hz: 200 Hz is below"):
        weighted_signal(np.zeros(1000), 200.0)


def test_the_meter_at_rest_is_causal_and_the_comfort_measures_use_it():
    """Silence before a record changes nothing of a_w on it (a meter at rest); a record that starts with
    its event (a bump from rest) is weighted as the whole ride would be, where a reflected lead-in
    would mirror the event before the record."""
    from qzs_drake.analyses.iso2631 import vibration_dose_value, weighted_signal

    fs = 500.0
    t = np.arange(0.0, 4.0, 1.0 / fs)
    a = 5.0 * np.exp(-1.5 * t) * np.sin(2 * math.pi * 1.3 * t) + 2.0 * np.exp(-4.0 * t) * np.sin(2 * math.pi * 9 * t)
    aw = weighted_signal(a, fs)
    later = weighted_signal(np.concatenate([np.zeros(1500), a]), fs)[1500:]
    np.testing.assert_allclose(aw, later, rtol=0, atol=1e-12 * float(np.max(np.abs(aw))))
    m = comfort_metrics(a, fs)
    assert m.vdv_m_s1_75 == pytest.approx(vibration_dose_value(aw, fs), rel=1e-12)
    mirrored = comfort_metrics(a, fs, initial="reflect")
    assert abs(mirrored.weighted_rms_m_s2 / m.weighted_rms_m_s2 - 1.0) > 0.01
