"""The stepped harmonic-balance sweep (issue 16): answers as a stepped sine would, checked against closed forms
and against the continued branches."""

from __future__ import annotations

import math

import numpy as np

from qzs_drake.analyses.hbm.duffing import DuffingModel
from qzs_drake.analyses.hbm.rows import RowSettings
from qzs_drake.analyses.hbm.stepping import stepped_sweep_rows
from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows
from qzs_drake.params.model_file import load_model

M, C, K, K3, F0 = 1.0, 0.05, 1.0, 1.0, 0.1  # the hardening Duffing oscillator of tests/test_hbm_core.py


def _single_harmonic_amplitudes(frequency_hz):
    """Every amplitude a of m x'' + c x' + k x + k3 x^3 = F0 cos(w t) at one harmonic (Nayfeh & Mook 1979,
    Sec. 4.1): [(k - m w^2 + 3/4 k3 a^2)^2 + (c w)^2] a^2 = F0^2, a cubic in a^2; ascending."""
    w = 2.0 * math.pi * frequency_hz
    d = K - M * w * w
    # (0.5625 k3^2) X^3 + (1.5 k3 d) X^2 + (d^2 + (c w)^2) X - F0^2 = 0
    X = np.roots([0.5625 * K3 * K3, 1.5 * K3 * d, d * d + (C * w) ** 2, -F0 * F0])
    X = np.sort(X[(np.abs(X.imag) < 1e-12) & (X.real > 0)].real)
    return np.sqrt(X)


def test_up_and_down_sweeps_jump_at_the_folds_as_a_stepped_sine():
    """H = 1 is exact for the single-harmonic equation: up, the sweep stays on the resonant (largest) branch until
    it ends at the upper fold and then drops to the only one left; down, it stays on the smallest until the lower
    fold.  Frequencies with three roots are the test (the sweep must go through a fold to answer them)."""
    freqs = np.round(np.arange(0.10, 0.36, 0.01), 3).tolist()
    rows = stepped_sweep_rows(DuffingModel(), freqs, 1.0, "both", n_harmonics=1,
                              settings=RowSettings(h_check_extra=0))  # rows at H = 1, the closed form's
    assert rows is not None
    three = 0
    for way in ("up", "down"):
        jumped = False
        for r in (r for r in rows if r["direction"] == way):
            roots = _single_harmonic_amplitudes(r["frequency_hz"])
            a = 10.0 ** (r["transmissibility_db"]["first_harmonic"] / 20.0)  # |U| = 1
            if len(roots) == 3:
                three += 1
                expected = roots[-1] if way == "up" else roots[0]
                assert not jumped and abs(a / expected - 1.0) < 1e-6, (way, r["frequency_hz"], a, roots)
            else:
                jumped = jumped or (way == "up" and r["frequency_hz"] > 0.2)
                assert abs(a / roots[0] - 1.0) < 1e-6, (way, r["frequency_hz"], a, roots)
            assert r["stability"] == "stable"
    assert three >= 6


def test_stepped_rows_equal_the_branches_rows_with_period_two():
    """Seed 000 at 10.7 kg (0.5 mm pk-pk, 4:26:2 Hz up: period 2 at 10-16 Hz, seed 000's doublings at 8.977 and
    16.500 Hz): the stepped sweep and the continued branches give the same rows, to 1e-6 dB."""
    model = load_model("seed-000", mass_kg=10.7, c_n_s_per_m=200.0)
    freqs = [float(f) for f in range(4, 27, 2)]
    a = hbm_sweep_rows(model, freqs, 0.25e-3, "up")
    b = hbm_sweep_rows(model, freqs, 0.25e-3, "up", stepped=False)
    expected = [1, 1, 1, 2, 2, 2, 2, 1, 1, 1, 1, 1]
    assert [r["period_multiple"] for r in a] == [r["period_multiple"] for r in b] == expected
    for r, s in zip(a, b):
        for k in ("first_harmonic", "peak_to_peak", "rms"):
            assert abs(r["transmissibility_db"][k] - s["transmissibility_db"][k]) < 1e-6
        assert r["stability"] == s["stability"] == "stable"
