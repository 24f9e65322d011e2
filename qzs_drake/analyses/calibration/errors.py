"""Errors a calibration report states, exactly as ../shared/spec/measurement-format.md defines them.

For each run, with the excitation frequency f known:

* first-harmonic amplitude = amplitude of the least-squares fit of
  ``a cos(2 pi f t) + b sin(2 pi f t) + c`` over the whole record
  (:func:`qzs_drake.analyses.harmonics.first_harmonic`);
* transmissibility T = first-harmonic amplitude of the mass signal / that of the base signal
  (accelerations; for displacement records, displacements);
* run error (dB) = ``20 log10(T_model / T_measured)``;
* run NRMSE = ``rms(y_model - y_measured) / rms(y_measured - mean(y_measured))``, the
  model sampled at the record's own times; for displacement records each displacement
  has its mean removed first.

Summaries: ``transmissibility_error_db`` = RMS of the run errors (dB);
``waveform_nrmse`` = mean of the run NRMSEs.

The model's transmissibility uses the *measured* base signal as its denominator: the model
is driven by the measured base motion, so model and measurement share the input.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.harmonics import first_harmonic


@dataclass(frozen=True)
class RunError:
    file: str
    transmissibility_measured: float
    transmissibility_model: float
    error_db: float
    nrmse: float

    def as_dict(self, suffix: str) -> dict:
        return {f"error_{suffix}_db": self.error_db, f"nrmse_{suffix}": self.nrmse}


def run_error(file: str, time_s, base, mass_measured, mass_model, frequency_hz, quantity: str) -> RunError:
    """Errors of one run (contract definitions).  Signals in any one consistent unit.

    ``quantity``: "acceleration" or "displacement" (displacements: means removed for NRMSE).
    Raises ValueError naming the run if the model prediction is not finite or a
    first-harmonic amplitude is zero.
    """
    t = np.asarray(time_s, dtype=float)
    y_meas = np.asarray(mass_measured, dtype=float)
    y_model = np.asarray(mass_model, dtype=float)
    if y_model.shape != t.shape:
        raise ValueError(f"{file}: prediction has {y_model.size} samples, the record {t.size}")
    bad = np.flatnonzero(~np.isfinite(y_model))
    if bad.size:
        raise ValueError(f"{file}: model prediction is not finite at t = {float(t[bad[0]])!r} s")
    f = float(frequency_hz)
    base_amp = first_harmonic(t, base, f).amplitude
    meas_amp = first_harmonic(t, y_meas, f).amplitude
    model_amp = first_harmonic(t, y_model, f).amplitude
    if base_amp <= 0 or meas_amp <= 0 or model_amp <= 0:
        raise ValueError(f"{file}: a first-harmonic amplitude at {f:g} Hz is zero (base {base_amp!r}, "
                         f"measured {meas_amp!r}, model {model_amp!r}); transmissibility undefined")
    T_meas = meas_amp / base_amp
    T_model = model_amp / base_amp
    ac_meas = y_meas - y_meas.mean()
    if quantity == "displacement":
        diff = (y_model - y_model.mean()) - ac_meas
    elif quantity == "acceleration":
        diff = y_model - y_meas
    else:
        raise ValueError(f"quantity must be 'acceleration' or 'displacement', got {quantity!r}")
    nrmse = math.sqrt(float(np.mean(diff ** 2))) / math.sqrt(float(np.mean(ac_meas ** 2)))
    return RunError(file, T_meas, T_model, 20.0 * math.log10(T_model / T_meas), nrmse)


def summary(run_errors) -> dict:
    """``{"transmissibility_error_db": RMS of run dB errors, "waveform_nrmse": mean NRMSE}``."""
    errs = list(run_errors)
    if not errs:
        return {"transmissibility_error_db": None, "waveform_nrmse": None}
    db = np.array([e.error_db for e in errs])
    return {"transmissibility_error_db": float(math.sqrt(float(np.mean(db ** 2)))),
            "waveform_nrmse": float(np.mean([e.nrmse for e in errs]))}


def noise_floor_nrmse(time_s, mass_measured, frequency_hz, n_harmonics: int) -> float:
    """The NRMSE a perfect model would still show: the part of the measured mass signal that
    is not periodic at f (sensor noise, unforced content), from a least-squares fit of
    the mean and harmonics 1..n_harmonics, divided by the signal's AC RMS.

    The fit's degrees of freedom are accounted for (residual sum / (N - 2K - 1)).
    """
    t = np.asarray(time_s, dtype=float)
    y = np.asarray(mass_measured, dtype=float)
    wt = 2.0 * math.pi * float(frequency_hz) * (t - t[0])
    cols = [np.ones_like(t)]
    for k in range(1, n_harmonics + 1):
        cols += [np.cos(k * wt), np.sin(k * wt)]
    A = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - A @ coef
    dof = max(t.size - A.shape[1], 1)
    return math.sqrt(float(resid @ resid) / dof) / math.sqrt(float(np.mean((y - y.mean()) ** 2)))
