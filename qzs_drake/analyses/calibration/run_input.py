"""A run prepared for simulation: harmonic fits of both channels, the sensor part of each
(mains lines, drift: noise_model), and the extended base motion to play back (see
simulation for how it is used)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.calibration.signals import Periodic, fit_periodic, n_harmonics, uniform_times

from qzs_drake.analyses.calibration.model import MAX_RUN_IN_S  # noqa: E402

@dataclass(frozen=True)
class RunInput:
    """One run, prepared for simulation.  SI.  Times are the record's own."""

    file: str
    frequency_hz: float
    quantity: str  # "acceleration" | "displacement"
    time_s: np.ndarray  # the record's sample times (predictions are made here)
    ext_time_s: np.ndarray  # uniform grid: run-in, record, tail
    ext_base_disp_m: np.ndarray
    ext_base_vel_m_s: np.ndarray
    relative: Periodic  # periodic z = x_b - x (m), for the initial state
    base: Periodic  # periodic part of the measured base signal (m/s^2 or m)
    mass: Periodic  # periodic part of the measured mass signal
    n_harmonics: int


def _with_noise_of_full_fit(periodic: Periodic, t, y, f, fs) -> Periodic:
    """The noise of a signal is what is not periodic at f with *every* harmonic up to 0.45 fs:
    a stick-slip response has content above the K harmonics kept for analysis, and it must
    not count as noise."""
    n_all = n_harmonics(f, fs, max_order=10 ** 6, max_frequency_hz=math.inf)
    if n_all <= periodic.coefficients.size or t.size <= 2 * n_all + 10:
        return periodic
    noise = fit_periodic(t, y, f, n_all).noise_rms
    return Periodic(periodic.frequency_hz, periodic.coefficients, periodic.mean, noise, periodic.n_samples)


def prepare_run(run, sample_rate_hz: float) -> RunInput:
    """Harmonic fits of both channels, and the extended base motion to play back."""
    from qzs_drake.systems.base_excitation import integrate_measured_acceleration

    f = run.frequency_hz
    K = n_harmonics(f, sample_rate_hz)
    t = run.time_s
    base = _with_noise_of_full_fit(fit_periodic(t, run.base, f, K), t, run.base, f, sample_rate_hz)
    mass = _with_noise_of_full_fit(fit_periodic(t, run.mass, f, K), t, run.mass, f, sample_rate_hz)
    if run.quantity == "acceleration":
        relative = (base - mass).derivative(-2)
    else:
        rel = base - mass
        relative = rel.without_mean()
    t0, dt = uniform_times(t, sample_rate_hz)
    n_pre = int(math.ceil((MAX_RUN_IN_S + 1.0 / f) / dt)) + 2
    n_post = int(math.ceil(0.05 / dt)) + 2
    k = np.arange(-n_pre, t.size + n_post)
    ext_t = t0 + k * dt
    if run.quantity == "acceleration":
        acc = np.concatenate([base(ext_t[:n_pre]), run.base, base(ext_t[n_pre + t.size:])])
        x, v, _ = integrate_measured_acceleration(ext_t - ext_t[0], acc)
    else:
        x = base(ext_t) - base.mean
        v = base(ext_t, 1)
    return RunInput(run.file, f, run.quantity, np.asarray(t, dtype=float), ext_t, x, v, relative, base, mass, K)
