"""Cross-check with Drake: start the Drake time domain from a harmonic-balance state and watch it.

:func:`crosscheck` builds the model's stepped-sine rig (the same Drake diagram the stepped
sine uses: ``disk_stack_rig`` or ``quarter_car_rig``), puts the plant in the HB orbit's state at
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


def drake_rig(params, model):
    """The Drake stepped-sine rig of the same system as ``model`` (built from ``params``)."""
    from qzs_drake.analyses.hbm.quarter_car_model import HubDrivenModel, RoadDrivenModel

    if isinstance(model, (HubDrivenModel, RoadDrivenModel)):
        from qzs_drake.analyses.quarter_car_rig import quarter_car_rig

        return quarter_car_rig(params, excitation="hub" if isinstance(model, HubDrivenModel) else "road",
                               signal=model.output_signal.name.split("_", 1)[1])
    from qzs_drake.analyses.disk_stack_rig import disk_stack_rig

    return disk_stack_rig(params, accuracy=1e-9, max_step_s=2e-3)


def drake_sweep_settings(model):
    """The stepped-sine settings the apps use for this kind of model (``compare``'s for a quarter car)."""
    from qzs_drake.analyses.hbm.quarter_car_model import HubDrivenModel, RoadDrivenModel
    from qzs_drake.analyses.stepped_sine import SweepSettings

    if isinstance(model, (HubDrivenModel, RoadDrivenModel)):
        from qzs_drake.analyses.quarter_car_rig import QUARTER_CAR_SWEEP_SETTINGS

        return QUARTER_CAR_SWEEP_SETTINGS
    return SweepSettings()


def crosscheck(params, hb, y, lam, periods: int = 20, samples_per_period: int = 64,
               perturbation: float = 0.0, rig=None) -> dict:
    """Run Drake from the HB state (y, lambda) of ``hb`` (see the module docstring)."""
    model = hb.model
    rig = rig or drake_rig(params, model)
    rig.initialize()
    built = rig.parts
    ctx = built.plant.GetMyMutableContextFromRoot(rig.context)
    q, qd, _, _ = hb.orbit(y, lam, np.zeros(1))
    x0 = np.concatenate([q[0], qd[0]])
    x0[0] += perturbation * hb.amplitude_m
    ctx.SetContinuousState(x0)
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
