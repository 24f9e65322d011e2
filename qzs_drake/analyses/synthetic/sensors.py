"""What the sensors and the shaker add to the true motion.

Reading of each channel (base, mass) and quantity (acceleration m/s^2, displacement mm):

    reading(t) = gain * truth(t) + offset + drift_rate * (t - t_0) + hum(t) + noise(t)

* ``gain``: the ``sensor_gain`` term of the channel's sensor in the true model (a wrong
  sensitivity; applied with its delay by ``simulate``), 1 otherwise;
* ``offset``: displacement channels only (a laser's zero), ``SensorSpec.*_disp_offset_mm``;
  accelerometers are AC-coupled (no gravity, no offset);
* ``hum``: sum over the hum lines of a_l sin(2 pi f_l t + phi_l), phases uniform random,
  drawn per channel and quantity;
* ``noise``: white Gaussian, ``SensorSpec.*_noise_rms_*`` rms.

The shaker's base motion (:func:`shaker_motion`): the fundamental at the commanded
frequency with amplitude error and a random phase, plus 2nd and 3rd harmonics given as
fractions of the fundamental's acceleration.
"""

from __future__ import annotations

import math

import numpy as np

from qzs_drake.analyses.synthetic.config import SyntheticMeasurementConfig
from qzs_drake.analyses.synthetic.simulate import BaseMotion, SimulatedRun
from qzs_drake.errors import InputError


def shaker_motion(frequency_hz: float, config: SyntheticMeasurementConfig, rng) -> BaseMotion:
    """The actual base motion for a commanded sine at ``frequency_hz`` (random draws from ``rng``)."""
    sh = config.shaker
    amplitude = 0.5 * config.runs.amplitude_mm_pk_pk * 1e-3 * (1.0 + sh.gain_error
                                                                + sh.gain_error_rms * rng.standard_normal())
    if amplitude <= 0.0:
        raise InputError(f"shaker: the drawn fundamental amplitude at {frequency_hz:g} Hz is <= 0 "
                         f"(gain_error {sh.gain_error:g}, gain_error_rms {sh.gain_error_rms:g}): lower them")
    components = [(amplitude, frequency_hz, float(rng.uniform(0.0, 2.0 * math.pi)))]
    for k, fraction in ((2, sh.second_harmonic_fraction), (3, sh.third_harmonic_fraction)):
        phase = float(rng.uniform(0.0, 2.0 * math.pi)) if sh.random_harmonic_phases else 0.0
        if fraction > 0.0:
            components.append((amplitude * fraction / k ** 2, k * frequency_hz, phase))
    return BaseMotion(tuple(components))


def _hum(t, amplitude, config, rng):
    out = np.zeros_like(t)
    if config.hum is None:
        return out
    for f, rel in config.hum.lines():
        phase = rng.uniform(0.0, 2.0 * math.pi)
        out += amplitude * rel * np.sin(2.0 * math.pi * f * t + phase)
    return out


def sensor_readings(sim: SimulatedRun, config: SyntheticMeasurementConfig, rng):
    """(columns, clean): the run file's columns (file units) and the same without hum,
    drift and noise (``clean``, same keys), for noise-floor checks.  ``sim`` holds the
    sensors' readings with their terms (gain, delay)."""
    s, d, hum = config.sensors, config.drift, config.hum
    t = sim.time_s
    tau = t - t[0]
    columns, clean = {"time_s": t}, {"time_s": t}
    specs = []
    if s.acceleration:
        specs += [("base_acc_m_s2", sim.base_acc_m_s2, 0.0, d.base_acc_m_s2_per_s),
                  ("mass_acc_m_s2", sim.mass_acc_m_s2, 0.0, d.mass_acc_m_s2_per_s)]
    if s.displacement:
        specs += [("base_disp_mm", sim.base_disp_m, s.base_disp_offset_mm, d.base_disp_mm_per_s),
                  ("mass_disp_mm", sim.mass_disp_m, s.mass_disp_offset_mm, d.mass_disp_mm_per_s)]
    for column, reading, offset, drift in specs:
        if reading is None:
            raise InputError(f"true model: no sensor gives the column {column!r}")
        is_acc = column.endswith("_acc_m_s2")
        noise_rms = s.acc_noise_rms_m_s2 if is_acc else s.disp_noise_rms_mm
        hum_amp = 0.0 if hum is None else (hum.acc_amplitude_m_s2 if is_acc else hum.disp_amplitude_mm)
        seen = (reading if is_acc else 1e3 * reading) + offset
        clean[column] = seen
        columns[column] = (seen + drift * tau + _hum(t, hum_amp, config, rng)
                           + noise_rms * rng.standard_normal(t.size))
    return columns, clean
