"""Issue 17: the frequency-domain cost weights every line of a record as the time domain's output error
weights it (harmonic_cost.line_sigma), checked against Parseval's theorem, not against the code."""

import math

import numpy as np

from qzs_drake.analyses.calibration.harmonic_cost import line_sigma


def test_line_sigma_is_the_white_noise_least_squares_sigma():
    # +a, -a, ... has mean 0 and variance a^2: sigma^2 = 2 a^2 / N (closed form)
    a, n = 0.7, 1000
    b = a * (-1.0) ** np.arange(n) + 3.0  # an offset is not noise
    assert math.isclose(line_sigma(b), math.sqrt(2.0 * a * a / n), rel_tol=1e-12)
    assert line_sigma(np.zeros(0)) == 0.0


def test_chi_square_of_lines_equals_the_time_domain_output_error_of_a_periodic_misfit():
    # a periodic error e(t) = Re sum E_k exp(i k w t) over whole periods: sum_n e_n^2 / s^2 (time domain,
    # every sample alike, s^2 the noise variance) = sum_k |E_k|^2 / sigma^2 with sigma^2 = 2 s^2 / N (Parseval)
    rng = np.random.default_rng(17)
    fs, f, periods = 2000.0, 16.0, 20
    n = int(round(periods * fs / f))
    t = np.arange(n) / fs
    E = np.array([0.3 - 0.1j, 0.05 + 0.02j, 0.004j])
    e = np.real(np.exp(1j * np.multiply.outer(t, 2 * math.pi * f * np.arange(1, 4))) @ E)
    noise = rng.normal(0.0, 0.01, n)
    s2 = float(np.var(noise))
    sigma = line_sigma(noise)
    time_domain = float(np.sum(e * e)) / s2
    lines = float(np.sum(np.abs(E) ** 2)) / sigma ** 2
    assert math.isclose(lines, time_domain, rel_tol=1e-9)
