"""A run prepared for simulation: harmonic fits of both channels, the sensor part of each
(mains lines, drift: noise_model), and the extended base motion to play back (see
simulation for how it is used)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from dataclasses import replace as _replace

import numpy as np

from qzs_drake.analyses.calibration.model_forces import MAX_RUN_IN_S
from qzs_drake.analyses.calibration.noise_model import LINE_SIGMAS, Basis, _top, decompose, detect_mains
from qzs_drake.analyses.calibration.signals import Periodic, fit_periodic, n_harmonics, uniform_times
from qzs_drake.analyses.harmonics import harmonic_fit
from qzs_drake.systems.base_excitation import integrate_measured_acceleration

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
    masked_orders: tuple = ()  # harmonic orders k of the mass channel that hum owns (not scored)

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
    prepared = [prepare_run(r, sample_rate_hz, mains_hz, b) for r, b in zip(runs, bases)]
    return mask_hum_on_harmonics(prepared, mains_hz, sample_rate_hz) if mains_hz else prepared


HUM_RATIO = 3.0  # a forcing harmonic on a mains line is hum's when below this many times hum's own size


def _hum_prior(decompositions, line_hz: float) -> float | None:
    """Median amplitude of the mains line ``line_hz`` in the runs where it was fitted (None: none)."""
    amps = [a for d in decompositions for x, a in d.mains_line_amplitudes.items() if abs(x - line_hz) < 1e-6]
    return float(np.median(amps)) if amps else None


def _line_amplitude(time_s, y, line_hz: float) -> float:
    """Amplitude of the sinusoid at ``line_hz`` in ``y`` (least squares with a mean)."""
    return float(harmonic_fit(time_s, y, line_hz, orders=(1,)).amplitudes[0])


def mask_hum_on_harmonics(run_inputs, mains_hz: float, sample_rate_hz: float) -> list:
    """Where a mains line falls on a forcing harmonic k f, frequency cannot tell hum from the
    response.  The other runs can: hum's amplitude at that line is what they fitted there
    (its median, if above the record's 5-sigma line detection level).  If the run's own
    harmonic k is below HUM_RATIO times that, hum owns it:
    order k is zeroed in both channels' harmonic fits (the equation error, the initial
    state) and masked in the output error (refit.OutputErrorCost), in the model and the
    measurement alike.  Larger, the response owns it and it stays (the noise model's rule).
    A single run, or a line no other run fits, has no prior: nothing is masked."""
    out = []
    for ri in run_inputs:
        f = ri.frequency_hz
        resolution = 1.0 / max(float(ri.time_s[-1] - ri.time_s[0]), 1e-9)
        top = _top(sample_rate_hz)
        masked, lines, variance = [], [], 0.0
        for m in range(1, int(top / mains_hz) + 1):
            line = m * mains_hz
            k = int(round(line / f))
            if k < 2 or abs(k * f - line) > resolution:
                continue  # the fundamental always belongs to the model
            others = [o.mass_noise for o in run_inputs if o is not ri]
            prior = _hum_prior(others, line)
            # only hum that is there: above the 5-sigma detection level of a line in this record
            detectable = LINE_SIGMAS * ri.mass_noise.broadband_rms * math.sqrt(2.0 / ri.time_s.size)
            amplitude = _line_amplitude(ri.time_s, ri.mass_target, line)
            if prior is not None and prior > detectable and amplitude < HUM_RATIO * prior:
                masked.append(k)
                lines.append(line)
                variance += 0.5 * amplitude ** 2
        if not masked:
            out.append(ri)
            continue
        idx = np.array(masked) - 1

        def zeroed(periodic):
            c = periodic.coefficients.copy()
            c[idx[idx < c.size]] = 0.0
            return Periodic(periodic.frequency_hz, c, periodic.mean, periodic.noise_rms, periodic.n_samples)

        base, mass = zeroed(ri.base), zeroed(ri.mass)
        relative = (base - mass).derivative(-2) if ri.quantity == "acceleration" else (base - mass).without_mean()
        out.append(_replace(ri, base=base, mass=mass, relative=relative, masked_orders=tuple(masked),
                            mass_noise=_replace(ri.mass_noise, masked_lines_hz=tuple(lines),
                                                masked_variance=variance)))
    return out


def _with_noise(periodic: Periodic, noise_rms: float) -> Periodic:
    return Periodic(periodic.frequency_hz, periodic.coefficients, periodic.mean, noise_rms, periodic.n_samples)


def prepare_run(run, sample_rate_hz: float, mains_hz: float | None = None, basis=None) -> RunInput:
    """Both channels split into model and sensor parts (noise_model.decompose: mains lines,
    drift, broadband), harmonic fits of their cleaned signals (noise: the broadband part),
    and the extended base motion to play back (the measured base acceleration without its
    mains lines and drift)."""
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
