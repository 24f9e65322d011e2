"""Cross-check with Drake: start the Drake time domain from a harmonic-balance state and watch it.

:func:`crosscheck` builds the model's stepped-sine rig (the same Drake diagram the stepped
sine uses: ``harmonic_rig``), puts the plant in the HB orbit's state at
phase 0 (optionally displaced by ``perturbation`` x the excitation amplitude in position),
excites it at the HB frequency with phase zero at that instant, and samples the rig's output
for ``periods`` response periods.  It reports

* ``deviation``: per response period, the RMS of (Drake output - HB output waveform) over the
  RMS of the HB output: a stable orbit stays at its starting level or decays, an unstable
  one grows by about the largest Floquet multiplier's modulus per period;
* ``growth_per_period``: the growth of the deviation per period, a log-linear fit over the second
  half of the record where it is between 1e-6 (HB's own truncation error) and 1e-1 (None: fewer
  than 3 such periods);
* ``transmissibility_db``: of the last response period of the Drake record (the stepped
  sine's definitions), and ``difference_db`` against the HB row.
"""

from __future__ import annotations

import math

import numpy as np

from qzs_drake.analyses.harmonics import transmissibility_db
from qzs_drake.analyses.hbm.floquet import floquet
from qzs_drake.analyses.hbm.rows import transmissibility
from qzs_drake.analyses.quarter_car_rig import QUARTER_CAR_SWEEP_SETTINGS
from qzs_drake.analyses.rig_harmonic import harmonic_rig
from qzs_drake.analyses.stepped_sine import SweepSettings


def drake_rig(rig_model, model=None):
    """The Drake stepped-sine rig of the same system as the HB ``model`` (its RigModel, hub- or
    road-driven as the HB model is): :func:`~qzs_drake.analyses.rig_harmonic.harmonic_rig`, tight."""
    return harmonic_rig(rig_model, accuracy=1e-9, max_step_s=2e-3)


def drake_sweep_settings(model):
    """The stepped-sine settings the apps use for this kind of model (``compare``'s for a quarter car,
    hub- or road-driven)."""
    rig_model = getattr(model, "model", None)
    if rig_model is not None and rig_model.excitation.node in ("road", "hub") and rig_model.is_body("sprung"):
        return QUARTER_CAR_SWEEP_SETTINGS
    return SweepSettings()


def crosscheck(rig_model, hb, y, lam, periods: int = 20, samples_per_period: int = 64,
               perturbation: float = 0.0, rig=None) -> dict:
    """Run Drake from the HB state (y, lambda) of ``hb`` (see the module docstring); ``rig_model``:
    the RigModel the HB model was built from (``hb.model.model``)."""
    model = hb.model
    rig = rig or drake_rig(rig_model, model)
    rig.initialize()
    built = rig.parts
    q, qd, _, _ = hb.orbit(y, lam, np.zeros(1))
    q0 = np.array(q[0], dtype=float)
    q0[0] += perturbation * hb.amplitude_m
    internal = None
    if getattr(hb, "s", 0):  # the elements' internal states (Bouc-Wen's z) on the orbit too
        internal = model.internal_states_by_element(hb.internal_orbit(y, lam, np.zeros(1))[0])
    built.set_state(rig.context, q0, qd[0], internal_states=internal)
    f = hb.frequency_hz(lam)
    t0 = rig.time_s()
    rig.set_excitation(f, hb.amplitude_m, t0)
    nu = hb.subharmonic
    n_per = samples_per_period * nu
    T = nu / f
    times = t0 + np.arange(periods * n_per + 1) * (T / n_per)
    u, out = rig.sample(times)
    cy = hb.signal_coefficients(model.output_signal, y, lam)
    wb = 2.0 * math.pi * f / nu
    predicted = hb.basis.synthesis(wb * (times - t0)) @ cy
    scale = math.sqrt(np.mean((predicted - predicted.mean()) ** 2))
    err = (out - predicted)[:-1].reshape(periods, n_per)
    deviation = np.sqrt(np.mean(err ** 2, axis=1)) / scale
    # the second half of the record (the transient of the other multipliers has died out), where
    # the deviation is above HB's own truncation error (~1e-6) and below the nonlinear range
    half = np.arange(periods // 2, periods)
    band = half[(deviation[half] > 1e-6) & (deviation[half] < 1e-1)]
    growth = None
    if band.size >= 3:
        growth = float(np.exp(np.polyfit(band, np.log(deviation[band]), 1)[0]))
    last = slice(len(times) - 1 - n_per, len(times) - 1)
    tr = transmissibility_db(times[last], u[last], out[last], f, peak_upsample=8)
    hbt = transmissibility(hb, y, lam)
    diff = {"first_harmonic": tr.first_harmonic_db - hbt["first_harmonic"],
            "peak_to_peak": tr.peak_to_peak_db - hbt["peak_to_peak"], "rms": tr.rms_db - hbt["rms"]}
    fl = floquet(hb, y, lam)
    return {"frequency_hz": f, "period_multiple": nu, "deviation": deviation, "growth_per_period": growth,
            "largest_multiplier": fl.largest_modulus, "stable": fl.stable(),
            "transmissibility_db": tr.as_dict(), "difference_db": diff}
