"""Harmonic analysis against analytic signals: known amplitudes, phases, harmonic content."""

import math
from fractions import Fraction

import numpy as np
import pytest

from qzs_drake.analyses.harmonics import (amplitude_spectrum, first_harmonic, harmonic_fit,
                                          harmonic_orders, identify_components, steady_state,
                                          transmissibility_db, whole_period_slice)

FS = 2000.0


def record(duration_s, fs=FS, t0=0.0):
    return t0 + np.arange(int(round(duration_s * fs))) / fs


# ------------------------------------------------------------ first harmonic
def test_first_harmonic_recovers_amplitude_phase_mean_on_a_non_whole_record():
    f = 7.3
    t = record(1.234, t0=0.37)  # 9.0 periods and a bit, odd start
    y = 0.8 + 2.5 * np.cos(2 * math.pi * f * t + 0.6)
    amp, phase, mean = first_harmonic(t, y, f)
    assert amp == pytest.approx(2.5, rel=1e-10)
    assert phase == pytest.approx(0.6, abs=1e-10)
    assert mean == pytest.approx(0.8, rel=1e-10)


def test_first_harmonic_is_the_least_squares_definition_of_the_measurement_format():
    # Same numbers as an independent solve of [cos, sin, 1] normal equations.
    rng = np.random.default_rng(1)
    f = 11.0
    t = record(0.77)
    y = np.sin(2 * math.pi * f * t) + 0.3 * np.sin(2 * math.pi * 3 * f * t) + 0.05 * rng.standard_normal(t.size)
    A = np.column_stack([np.cos(2 * math.pi * f * t), np.sin(2 * math.pi * f * t), np.ones_like(t)])
    a, b, c = np.linalg.solve(A.T @ A, A.T @ y)
    h = first_harmonic(t, y, f)
    assert h.amplitude == pytest.approx(math.hypot(a, b), rel=1e-9)
    assert h.mean == pytest.approx(c, abs=1e-12)
    assert h.phase_rad == pytest.approx(math.atan2(-b, a), abs=1e-9)


def test_first_harmonic_sine_phase_convention():
    # sin(wt) = cos(wt - pi/2)
    f = 5.0
    t = record(1.0)
    assert first_harmonic(t, np.sin(2 * math.pi * f * t), f).phase_rad == pytest.approx(-math.pi / 2, abs=1e-10)


def test_first_harmonic_is_not_fooled_by_harmonics_over_whole_periods():
    f = 4.0
    t = record(2.0)  # 8 periods exactly
    y = 1.0 * np.cos(2 * math.pi * f * t) + 0.5 * np.cos(2 * math.pi * 2 * f * t) + 0.2 * np.sin(2 * math.pi * 5 * f * t)
    assert first_harmonic(t, y, f).amplitude == pytest.approx(1.0, rel=1e-10)


@pytest.mark.parametrize("bad, match", [
    (dict(frequency_hz=0.0), "frequency_hz"),
    (dict(frequency_hz=-3.0), "frequency_hz"),
    (dict(frequency_hz=float("nan")), "frequency_hz"),
    (dict(frequency_hz=0.5), "at least one"),  # 1 s record < 1 period of 0.5 Hz... is 0.5 period
])
def test_first_harmonic_refuses_bad_frequency(bad, match):
    t = record(1.0)
    with pytest.raises(ValueError, match=match):
        first_harmonic(t, np.sin(t), **bad)


def test_first_harmonic_refuses_nan_and_mismatched_and_non_increasing_input():
    t = record(1.0)
    y = np.sin(2 * math.pi * 5 * t)
    y[17] = np.nan
    with pytest.raises(ValueError, match="index 17"):
        first_harmonic(t, y, 5.0)
    with pytest.raises(ValueError, match="shape"):
        first_harmonic(t, y[:-1], 5.0)
    t2 = t.copy()
    t2[40] = t2[39]
    with pytest.raises(ValueError, match="increase"):
        first_harmonic(t2, np.zeros_like(t), 5.0)


# ------------------------------------------------------------- several orders
def test_harmonic_orders_lists_super_and_sub_harmonics():
    assert harmonic_orders(3) == (1, 2, 3)
    assert harmonic_orders(2, (2,)) == (Fraction(1, 2), 1, Fraction(3, 2), 2)
    assert Fraction(2, 3) in harmonic_orders(2, (3,)) and Fraction(3, 3) == 1
    with pytest.raises(ValueError, match="subharmonic_denominators"):
        harmonic_orders(3, (1,))


def test_harmonic_fit_recovers_super_and_sub_harmonics_jointly():
    f = 6.0
    t = record(2.0)  # 12 periods: f/2 and f/3 periodic over it as well
    truth = {Fraction(1, 3): (0.07, 1.0), Fraction(1, 2): (0.2, -0.4), Fraction(1): (1.5, 0.3),
             Fraction(2): (0.4, 2.0), Fraction(3): (0.1, -2.5)}
    y = 0.25 + sum(a * np.cos(2 * math.pi * float(o) * f * t + p) for o, (a, p) in truth.items())
    fit = harmonic_fit(t, y, f, harmonic_orders(4, (2, 3)))
    for o, (a, p) in truth.items():
        assert fit.amplitude(o) == pytest.approx(a, rel=1e-9)
        i = [float(x) for x in fit.orders].index(float(o))
        assert fit.phases_rad[i] == pytest.approx(p, abs=1e-8)
    assert fit.amplitude(Fraction(5, 2)) == pytest.approx(0.0, abs=1e-10)
    assert fit.mean == pytest.approx(0.25)
    assert fit.residual_rms < 1e-10
    assert fit.total_harmonic_distortion == pytest.approx(math.hypot(0.4, 0.1) / 1.5, rel=1e-9)


def test_harmonic_fit_refuses_orders_the_record_cannot_separate():
    t = record(0.2)
    with pytest.raises(ValueError, match="cannot separate|Nyquist"):
        harmonic_fit(t, np.sin(2 * math.pi * 5 * t), 5.0, orders=(1, 1.001))
    with pytest.raises(ValueError, match="Nyquist"):
        harmonic_fit(t, np.sin(2 * math.pi * 5 * t), 5.0, orders=(1, 400))
    with pytest.raises(ValueError, match="orders"):
        harmonic_fit(t, np.sin(2 * math.pi * 5 * t), 5.0, orders=(1, -2))


def test_whole_period_slice_keeps_the_end_and_whole_periods():
    f = 26.0
    t = record(1.03)
    s = whole_period_slice(t, f)
    kept = t[s]
    assert kept[-1] == t[-1]
    periods = kept.size / FS * f
    assert periods == pytest.approx(round(periods), abs=0.5 * f / FS)
    assert round(periods) == int(1.03 * f)


# -------------------------------------------------------------- steady state
def test_steady_state_finds_when_a_decaying_transient_dies_out():
    f, fn, zeta = 8.0, 13.0, 0.1
    t = record(4.0)
    decay = 2 * math.pi * fn * zeta
    y = np.sin(2 * math.pi * f * t) + 2.0 * np.exp(-decay * t) * np.cos(2 * math.pi * fn * t)
    ss = steady_state(t, y, f, tolerance=1e-3)
    assert ss.steady and ss.period_multiple == 1 and ss.periodic_at_forcing_period
    # The transient's RMS over the period starting at t_p is about sqrt(2) e^{-decay (t_p + T/2)};
    # the record's AC RMS is sqrt(1/2 + 4 / (4 * 2 decay) / 4 s).  Settled at the first period
    # start where their ratio is within the tolerance.
    ac = math.sqrt(0.5 + 4.0 / (4 * 2 * decay) / 4.0)
    t_limit = math.log(math.sqrt(2) / (1e-3 * ac)) / decay - 0.5 / f
    assert ss.settled_time_s == pytest.approx(math.ceil(t_limit * f) / f, abs=1.01 / f)
    # and it is not steady if we only look at the early part
    early = t < 0.8
    assert not steady_state(t[early], y[early], f).steady


def test_steady_state_catches_a_slow_transient_that_changes_little_per_period():
    # 30 Hz forcing, the mean creeping back at 1/s: successive periods differ by
    # 0.01 (1 - e^{-1/30}) e^{-t} < 3.3e-4 < tolerance x AC RMS, but the record's start
    # differs from its end by 0.01 (1 - e^{-1}) = 6.3e-3.
    f = 30.0
    t = record(1.0)
    y = np.sin(2 * math.pi * f * t) + 0.01 * np.exp(-1.0 * t)
    ss = steady_state(t, y, f, tolerance=1e-3)
    # steady only from where 0.01 (e^{-t} - e^{-29/30}) / sqrt(1/2) <= 1e-3, t = 0.796 s
    t_limit = -math.log(1e-3 * math.sqrt(0.5) / 0.01 + math.exp(-29 / 30))
    assert ss.steady and ss.settled_time_s == pytest.approx(math.ceil(t_limit * f) / f, abs=1.01 / f)
    assert ss.settled_period > 20
    assert ss.waveform_change[0] == pytest.approx(0.01 * (1 - math.exp(-29 / 30)) / math.sqrt(0.5), rel=0.03)


def test_steady_state_recognises_a_period_doubled_response():
    f = 10.0
    t = record(2.0)
    y = np.sin(2 * math.pi * f * t) + 0.3 * np.sin(2 * math.pi * f / 2 * t + 0.2)
    ss = steady_state(t, y, f)
    assert ss.steady and ss.period_multiple == 2 and not ss.periodic_at_forcing_period
    assert np.all(ss.waveform_change < 1e-6) and ss.settled_period == 0  # at lag 2
    y3 = np.sin(2 * math.pi * f * t) + 0.3 * np.sin(2 * math.pi * f / 3 * t)
    assert steady_state(t, y3, f).period_multiple == 3


def test_steady_state_says_no_to_quasi_periodic_content():
    f = 10.0
    t = record(3.0)
    y = np.sin(2 * math.pi * f * t) + 0.2 * np.sin(2 * math.pi * f * math.sqrt(2) / 3 * t)
    ss = steady_state(t, y, f)
    assert not ss.steady and ss.period_multiple is None and ss.settled_time_s is None


def test_steady_state_waveform_change_sees_a_growing_harmonic_with_constant_first_harmonic():
    f = 5.0
    t = record(3.0)
    y = np.sin(2 * math.pi * f * t) + 0.05 * (t / 3.0) * np.sin(2 * math.pi * 3 * f * t)
    ss = steady_state(t, y, f, tolerance=1e-3)
    assert not ss.steady
    assert np.max(np.abs(np.diff(ss.period_amplitudes))) < 1e-9  # first harmonic constant
    assert np.min(ss.waveform_change) > 1e-3


def test_steady_state_refuses_too_short_records():
    t = record(0.15)
    with pytest.raises(ValueError, match="at least 2"):
        steady_state(t, np.sin(2 * math.pi * 10 * t), 10.0)
    with pytest.raises(ValueError, match="tolerance"):
        steady_state(record(1.0), np.zeros(2000), 10.0, tolerance=0)


# ------------------------------------------------------------------ spectrum
def test_spectrum_amplitude_is_corrected_for_the_window_on_and_off_bin():
    f = 9.0
    t = record(2.0 + 0.013)  # not whole periods until trimmed
    y = 1.7 * np.sin(2 * math.pi * f * t) + 0.4 * np.cos(2 * math.pi * 3 * f * t)
    for window in ("hann", "rectangular"):
        spec = amplitude_spectrum(t, y, f, window=window)
        assert spec.periods == 18
        for fk, ak in ((f, 1.7), (3 * f, 0.4)):
            j = int(np.argmin(np.abs(spec.frequency_hz - fk)))
            assert spec.frequency_hz[j] == pytest.approx(fk, abs=1e-9)
            assert spec.amplitude[j] == pytest.approx(ak, rel=2e-3)
    # a line half-way between bins: Hann reads it 1.42 dB low at most, rectangular 3.9 dB
    spec = amplitude_spectrum(t, y, f, window="hann")
    t2 = t[-int(round(spec.duration_s * FS)):]
    y2 = np.sin(2 * math.pi * (f + 0.5 / spec.duration_s) * t2)
    s2 = amplitude_spectrum(t2, y2, window="hann", whole_periods=False)
    assert 20 * math.log10(s2.amplitude.max()) == pytest.approx(-1.42, abs=0.02)


def test_spectrum_whole_periods_removes_leakage_that_the_rectangular_window_shows():
    f = 9.0
    t = record(2.0 + 0.04)
    y = np.sin(2 * math.pi * f * t)
    far = lambda s: s.amplitude[np.abs(s.frequency_hz - f) > 5.0].max()
    assert far(amplitude_spectrum(t, y, f, window="rectangular", whole_periods=True)) < 1e-9
    assert far(amplitude_spectrum(t, y, f, window="rectangular", whole_periods=False)) > 1e-2
    assert far(amplitude_spectrum(t, y, f, window="hann", whole_periods=False)) < 1e-3


def test_spectrum_refuses_non_uniform_time_and_unknown_window():
    t = record(1.0)
    t[10] += 1e-5
    with pytest.raises(ValueError, match="uniform"):
        amplitude_spectrum(t, np.sin(t), 5.0)
    with pytest.raises(ValueError, match="window"):
        amplitude_spectrum(record(1.0), np.zeros(2000), 5.0, window="kaiser")
    with pytest.raises(ValueError, match="frequency_hz"):
        amplitude_spectrum(record(1.0), np.zeros(2000))


# ----------------------------------------------------------------- components
def test_identify_components_classifies_harmonic_subharmonic_and_other_lines():
    f = 6.0
    fn = 7.9  # a free vibration at a natural frequency: neither k f nor m f / n
    t = record(4.0 + 0.01)
    y = (0.3 + 1.0 * np.cos(2 * math.pi * f * t + 0.1) + 0.2 * np.cos(2 * math.pi * 3 * f * t - 1.0)
         + 0.05 * np.cos(2 * math.pi * 5 * f * t) + 0.1 * np.cos(2 * math.pi * f / 2 * t + 0.5)
         + 0.03 * np.cos(2 * math.pi * 2 * f / 3 * t) + 0.08 * np.cos(2 * math.pi * fn * t + 2.0))
    res = identify_components(t, y, f)
    by_label = {c.label: c for c in res.components}
    assert set(by_label) == {"f", "3f", "5f", "f/2", "2f/3", f"other {fn:.4g} Hz"}
    assert by_label["f"].amplitude == pytest.approx(1.0, rel=1e-6)
    assert by_label["f"].phase_rad == pytest.approx(0.1, abs=1e-5)
    assert by_label["3f"].amplitude == pytest.approx(0.2, rel=1e-5)
    assert by_label["5f"].amplitude == pytest.approx(0.05, rel=1e-4)
    assert by_label["f/2"].kind == "subharmonic" and by_label["f/2"].amplitude == pytest.approx(0.1, rel=1e-4)
    assert by_label["2f/3"].order == Fraction(2, 3)
    others = res.of_kind("other")
    assert len(others) == 1
    assert others[0].frequency_hz == pytest.approx(fn, abs=1e-3)
    assert others[0].amplitude == pytest.approx(0.08, rel=1e-3)
    assert res.mean == pytest.approx(0.3, abs=1e-6)
    assert not res.periodic_at_forcing_period
    assert res.residual_rms < 1e-4


def test_identify_components_of_a_periodic_response_lists_only_harmonics_above_threshold():
    f = 20.0
    t = record(1.0)
    y = np.sin(2 * math.pi * f * t) + 0.1 * np.sin(2 * math.pi * 2 * f * t) + 1e-5 * np.sin(2 * math.pi * 3 * f * t)
    res = identify_components(t, y, f, relative_threshold=1e-3)
    assert [c.label for c in res.components] == ["f", "2f"]
    assert res.periodic_at_forcing_period
    res = identify_components(t, y, f, relative_threshold=1e-6)
    assert [c.label for c in res.components] == ["f", "2f", "3f"]
    assert res.components[2].as_dict()["order"] == "3"


# ---------------------------------------------------------- transmissibility
def test_transmissibility_first_harmonic_peak_to_peak_and_rms_of_known_signals():
    f = 12.0
    t = record(1.0 + 0.021)
    u = 2.0 * np.sin(2 * math.pi * f * t) + 5.0  # a mean that RMS must ignore
    y = 0.5 * np.sin(2 * math.pi * f * t - 0.7) + 0.25 * np.sin(2 * math.pi * 2 * f * t)
    tr = transmissibility_db(t, u, y, f)
    assert tr.first_harmonic_db == pytest.approx(20 * math.log10(0.5 / 2.0), abs=1e-9)
    # RMS of a two-tone signal: sqrt((0.5^2 + 0.25^2) / 2); of the input 2 / sqrt(2)
    assert tr.rms_db == pytest.approx(20 * math.log10(math.sqrt((0.25 + 0.0625) / 2) / math.sqrt(2.0)), abs=1e-6)
    # peak-to-peak of the output, from a dense evaluation of the same waveform
    tt = np.linspace(0, 1 / f, 200001)
    yy = 0.5 * np.sin(2 * math.pi * f * tt - 0.7) + 0.25 * np.sin(2 * math.pi * 2 * f * tt)
    assert tr.peak_to_peak_db == pytest.approx(20 * math.log10(np.ptp(yy) / 4.0), abs=0.01)
    assert tr.phase_deg == pytest.approx(-math.degrees(0.7), abs=1e-6)
    assert tr.periods == 12
    assert set(tr.as_dict()) == {"first_harmonic", "peak_to_peak", "rms"}


def test_transmissibility_refuses_a_dead_input_and_names_it():
    f = 5.0
    t = record(1.0)
    with pytest.raises(ValueError, match="input_signal"):
        transmissibility_db(t, np.zeros_like(t), np.sin(2 * math.pi * f * t), f)
    with pytest.raises(ValueError, match="output_signal"):
        transmissibility_db(t, np.sin(2 * math.pi * f * t), np.zeros_like(t), f)
    bad = np.sin(2 * math.pi * f * t)
    bad[3] = np.inf
    with pytest.raises(ValueError, match="output_signal"):
        transmissibility_db(t, np.sin(2 * math.pi * f * t), bad, f)
