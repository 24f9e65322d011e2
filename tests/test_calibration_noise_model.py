"""What the sensors add, and what the comparison is blind to (noise_model, run_input, refit).

Closed-form records: a forcing sinusoid and its harmonics, plus a cubic drift, plus mains hum,
plus white noise; every expected number is the record's own construction."""

import math

import numpy as np
import pytest

from qzs_drake.analyses.calibration.measurement import Run
from qzs_drake.analyses.calibration.noise_model import Basis, decompose
from qzs_drake.analyses.calibration.refit import nuisance_basis
from qzs_drake.analyses.calibration.run_input import HUM_RATIO, prepare_runs

FS = 1000.0


def _times(seconds=2.0):
    return 17.3 + np.arange(int(seconds * FS)) / FS


def test_the_whole_drift_is_recovered_on_a_short_record():
    # 2 Hz over 2 s: four periods, where a cubic and the low harmonics share much of their shape
    t = _times()
    x = 2 * (t - t[0]) / (t[-1] - t[0]) - 1
    drift = 0.03 * (0.4 * x - 0.7 * x ** 2 + 0.9 * x ** 3) - 0.03 * (-0.7 / 3)  # zero-mean cubic
    w = 2 * math.pi * 2.0
    response = 0.16 * np.sin(w * t) + 0.02 * np.cos(2 * w * t)
    rng = np.random.default_rng(1)
    y = response + drift + 0.004 * rng.standard_normal(t.size)
    basis = Basis(t, 2.0, FS)
    d = decompose(basis, y, None)
    assert np.sqrt(np.mean((d.drift - (drift - drift.mean())) ** 2)) < 0.05 * np.std(drift)
    # the model part is the response, up to the noise its p columns take in: sigma sqrt(p / N)
    p = len(basis.index["mean"]) + len(basis.index["harmonics"])
    assert np.sqrt(np.mean((d.model - d.model.mean() - response) ** 2)) < 1.5 * 0.004 * math.sqrt(p / t.size)


def test_the_residual_is_blind_to_offset_drift_and_masked_harmonics_only():
    t = _times()
    Q = nuisance_basis(t, 10.0, masked_orders=(5,))
    assert np.allclose(Q.T @ Q, np.eye(Q.shape[1]), atol=1e-10) and Q.shape[1] == 1 + 3 + 2
    x = 2 * (t - t[0]) / (t[-1] - t[0]) - 1
    blind = 0.3 + 0.2 * x ** 3 + 0.05 * np.sin(2 * math.pi * 50.0 * t + 0.4)
    assert np.linalg.norm(blind - Q @ (Q.T @ blind)) < 1e-9 * np.linalg.norm(blind)
    seen = np.sin(2 * math.pi * 10.0 * t + 1.0) + 0.1 * np.sin(2 * math.pi * 20.0 * t)
    kept = seen - Q @ (Q.T @ seen)
    assert np.linalg.norm(kept) == pytest.approx(np.linalg.norm(seen), rel=1e-3)


def _run(name, f, hum, fifth=0.0, seed=0):
    t = _times()
    rng = np.random.default_rng(seed)
    w = 2 * math.pi * f
    ph = rng.uniform(0, 2 * math.pi, 2)
    base = 0.5 * np.sin(w * t) + hum * np.sin(2 * math.pi * 50.0 * t + ph[0]) + 0.004 * rng.standard_normal(t.size)
    mass = (0.2 * np.sin(w * t - 0.5) + fifth * np.sin(5 * w * t) + hum * np.sin(2 * math.pi * 50.0 * t + ph[1])
            + 0.004 * rng.standard_normal(t.size))
    return Run(name, f, 0.2, t, "acceleration", base, mass)


def test_hum_on_a_forcing_harmonic_is_masked_where_the_other_runs_show_hum_of_its_size():
    # 50 Hz is the 5th harmonic of 10 Hz; the runs at 7 and 9 Hz show the hum (0.05) off the harmonics
    runs = [_run("a", 7.0, 0.05, seed=1), _run("b", 9.0, 0.05, seed=2), _run("c", 10.0, 0.05, seed=3)]
    ri = prepare_runs(runs, FS)
    assert ri[0].masked_orders == () and ri[1].masked_orders == ()
    assert 5 in ri[2].masked_orders
    assert 50.0 in ri[2].mass_noise.masked_lines_hz
    assert abs(ri[2].mass.coefficients[4]) == 0.0  # the harmonic fit no longer holds hum as response


def test_a_real_response_on_the_mains_line_is_left_to_the_model():
    # the 10 Hz run's 5th harmonic is a response 10x the hum: above HUM_RATIO x the hum seen elsewhere
    runs = [_run("a", 7.0, 0.05, seed=1), _run("b", 9.0, 0.05, seed=2), _run("c", 10.0, 0.05, fifth=0.5, seed=3)]
    assert 0.5 > HUM_RATIO * 0.05
    ri = prepare_runs(runs, FS)
    assert 5 not in ri[2].masked_orders
    assert abs(ri[2].mass.coefficients[4]) == pytest.approx(0.5, rel=0.2)


def test_a_single_run_has_no_prior_and_masks_nothing():
    ri = prepare_runs([_run("c", 10.0, 0.05, seed=3)], FS)
    assert ri[0].masked_orders == ()
