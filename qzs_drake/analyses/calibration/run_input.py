"""A run prepared for simulation: harmonic fits of both channels, the sensor part of each
(mains lines, drift: noise_model), and the extended base motion to play back (see
simulation for how it is used)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.calibration.noise_model import Basis, decompose, detect_mains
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
    mass_target: np.ndarray | None = None  # the mass signal without its sensor part (mains, drift), SI
    base_noise: object = None  # noise_model.Decomposition of each channel
    mass_noise: object = None

    @property
    def target(self) -> np.ndarray:
        return self.mass_target


def prepare_runs(runs, sample_rate_hz: float, mains_hz="detect") -> list:
    """Every run prepared (prepare_run), the mains family detected once from all channels of
    all runs (noise_model.detect_mains; ``mains_hz`` None for none, or 50.0 / 60.0)."""
    bases = [Basis(r.time_s, r.frequency_hz, sample_rate_hz) for r in runs]
    if mains_hz == "detect":
        mains_hz = detect_mains([(b, r.mass) for b, r in zip(bases, runs)]
                                + [(b, r.base) for b, r in zip(bases, runs)])
    return [prepare_run(r, sample_rate_hz, mains_hz, b) for r, b in zip(runs, bases)]


def _with_noise(periodic: Periodic, noise_rms: float) -> Periodic:
    return Periodic(periodic.frequency_hz, periodic.coefficients, periodic.mean, noise_rms, periodic.n_samples)


def prepare_run(run, sample_rate_hz: float, mains_hz: float | None = None, basis=None) -> RunInput:
    """Both channels split into model and sensor parts (noise_model.decompose: mains lines,
    drift, broadband), harmonic fits of their cleaned signals (noise: the broadband part),
    and the extended base motion to play back (the measured base acceleration without its
    mains lines and drift)."""
    from qzs_drake.systems.base_excitation import integrate_measured_acceleration

    f = run.frequency_hz
    K = n_harmonics(f, sample_rate_hz)
    t = run.time_s
    basis = Basis(t, f, sample_rate_hz) if basis is None else basis
    base_noise = decompose(basis, run.base, mains_hz)
    mass_noise = decompose(basis, run.mass, mains_hz)
    base_clean = run.base - base_noise.sensor
    mass_clean = run.mass - mass_noise.sensor
    base = _with_noise(fit_periodic(t, base_clean, f, K), base_noise.broadband_rms)
    mass = _with_noise(fit_periodic(t, mass_clean, f, K), mass_noise.broadband_rms)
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
        acc = np.concatenate([base(ext_t[:n_pre]), base_clean, base(ext_t[n_pre + t.size:])])
        x, v, _ = integrate_measured_acceleration(ext_t - ext_t[0], acc)
    else:
        x = base(ext_t) - base.mean
        v = base(ext_t, 1)
    return RunInput(run.file, f, run.quantity, np.asarray(t, dtype=float), ext_t, x, v, relative, base, mass, K,
                    mass_clean, base_noise, mass_noise)
