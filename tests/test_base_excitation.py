"""Base-excitation sources: consistency of x, v, a; drift-free playback of measured data."""

import math

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd

from qzs_drake.systems.base_excitation import (MeasuredBaseAcceleration, SineBaseExcitation,
                                               SweptSineBaseExcitation, integrate_measured_acceleration)


def _motion(system, t):
    ctx = system.CreateDefaultContext()
    ctx.SetTime(t)
    return system.GetOutputPort("base_motion").Eval(ctx)


def _check_derivatives(system, times, rtol=1e-6):
    h = 1e-6
    for t in times:
        x0, v0, a0 = _motion(system, t)[:3]
        xp, vp = _motion(system, t + h)[:2]
        xm, vm = _motion(system, t - h)[:2]
        scale_v = max(1e-9, abs(v0), np.max(np.abs([vp, vm])))
        assert (xp - xm) / (2 * h) == pytest.approx(v0, rel=rtol, abs=rtol * scale_v)
        scale_a = max(1e-9, abs(a0), abs(vp - vm) / (2 * h))
        assert (vp - vm) / (2 * h) == pytest.approx(a0, rel=1e-5, abs=1e-5 * scale_a)


def test_sine_values_and_derivatives():
    src = SineBaseExcitation(0.05e-3, 7.0)  # seed 000: x_b = 0.05 sin(2 pi 7 t) mm
    x, v, a = _motion(src, 0.01)[:3]
    w = 2 * math.pi * 7.0
    assert x == pytest.approx(0.05e-3 * math.sin(w * 0.01), rel=1e-12)
    assert v == pytest.approx(0.05e-3 * w * math.cos(w * 0.01), rel=1e-12)
    assert a == pytest.approx(-0.05e-3 * w * w * math.sin(w * 0.01), rel=1e-12)


def test_sine_parameters_change_in_context():
    src = SineBaseExcitation(1e-3, 2.0)
    ctx = src.CreateDefaultContext()
    src.set_sine(ctx, frequency_hz=5.0, amplitude_m=2e-3)
    assert src.get_sine(ctx) == (2e-3, 5.0, 0.0)
    ctx.SetTime(0.05)
    assert src.GetOutputPort("base_motion").Eval(ctx)[0] == pytest.approx(2e-3 * math.sin(2 * math.pi * 5 * 0.05))
    with pytest.raises(ValueError, match="frequency_hz"):
        src.set_sine(ctx, frequency_hz=0.0)


@pytest.mark.parametrize("law", ["linear", "log"])
def test_swept_sine_is_consistent_and_sweeps(law):
    src = SweptSineBaseExcitation(1e-3, 2.0, 20.0, 4.0, law=law)
    _check_derivatives(src, [0.1, 1.3, 3.9, 4.537])
    # instantaneous frequency from the phase rate
    _, w0, _ = src.phase_and_rates(0.0)
    _, w1, _ = src.phase_and_rates(4.0)
    assert w0 / (2 * math.pi) == pytest.approx(2.0)
    assert w1 / (2 * math.pi) == pytest.approx(20.0)


def test_sources_convert_to_autodiff():
    for src in (SineBaseExcitation(1e-3, 3.0), SweptSineBaseExcitation(1e-3, 1.0, 5.0, 2.0)):
        ad = src.ToAutoDiffXd()
        ctx = ad.CreateDefaultContext()
        ctx.SetTime(AutoDiffXd(0.3, [1.0]))
        x, v, a = list(ad.GetOutputPort("base_motion").Eval(ctx))
        assert x.derivatives()[0] == pytest.approx(v.value(), rel=1e-9)
        assert v.derivatives()[0] == pytest.approx(a.value(), rel=1e-9)


def test_playback_of_a_sampled_sine_recovers_displacement_without_drift():
    fs, f, A = 2000.0, 8.0, 0.25e-3
    t = 1.37 + np.arange(int(4.3 * fs)) / fs  # starts anywhere, not whole periods
    w = 2 * math.pi * f
    acc = -A * w * w * np.sin(w * t) + 0.2  # AC-coupling offset
    x, v, a = integrate_measured_acceleration(t, acc)
    true_x = A * np.sin(w * t)
    assert np.max(np.abs(x - true_x)) < 0.06 * A
    inner = slice(int(fs), -int(fs))
    assert np.max(np.abs(x[inner] - true_x[inner])) < 0.015 * A
    assert np.max(np.abs(v - A * w * np.cos(w * t))) < 0.06 * A * w


def test_playback_of_a_noisy_record_stays_bounded():
    fs, f, A = 2000.0, 8.0, 0.25e-3
    t = np.arange(int(4.0 * fs)) / fs
    w = 2 * math.pi * f
    rng = np.random.default_rng(7)
    acc = -A * w * w * np.sin(w * t) + 0.01 * rng.standard_normal(t.size)
    x, _, _ = integrate_measured_acceleration(t, acc)
    assert np.max(np.abs(x)) < 2.0 * A  # the random walk is held by the baseline fit


def test_playback_outputs_are_exact_derivatives_between_samples():
    fs = 1000.0
    t = np.arange(2000) / fs
    acc = np.sin(2 * math.pi * 5 * t) + 0.3 * np.sin(2 * math.pi * 17 * t)
    src = MeasuredBaseAcceleration(t, acc)
    _check_derivatives(src, [0.1003, 0.5555, 1.2345])
    ctx = src.CreateDefaultContext()
    _, _, _, a_s = src.samples
    ctx.SetTime(t[700])
    assert src.GetOutputPort("base_motion").Eval(ctx)[2] == pytest.approx(a_s[700], abs=1e-12)


@pytest.mark.parametrize("bad,match", [
    (lambda t, a: (t, np.where(np.arange(a.size) == 5, np.nan, a)), "sample 5"),
    (lambda t, a: (np.where(np.arange(t.size) == 9, t[8], t), a), "not increasing at sample 9"),
    (lambda t, a: (t * (1 + 0.01 * (np.arange(t.size) > 50)), a), "not uniform"),
])
def test_playback_refuses_bad_records(bad, match):
    t = np.arange(100) / 100.0
    a = np.sin(t)
    tt, aa = bad(t, a)
    with pytest.raises(ValueError, match=match):
        integrate_measured_acceleration(tt, aa)
