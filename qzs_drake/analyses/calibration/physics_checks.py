"""Is a candidate's physics in the data, not only its numbers? (issue 7 point 3)

An effect lowers the misfit because it has free parameters; it is accepted only when the
residual it removes has the signature its physics predicts, the same in every run:

* ``at_bound``: a refit parameter that ends on a finite bound of its physical range (a
  stiffness driven to its floor, a friction factor to its cap) is not a fit of that
  physics: the data push it past where the effect holds.  A bound that is the
  parameter's null value (no effect: zero friction, zero delay) does not count.
* ``delay_signature``: a sensor delay tau shifts every harmonic's phase by 2 pi f tau:
  across runs the first-harmonic phase error of the model *without* the delay must lie
  on a line through the origin, dphi_r = 2 pi f_r tau (R^2 of the through-origin line
  >= DELAY_MIN_R2), each run's own tau_r = dphi_r / (2 pi f_r) must agree with it (spread
  <= DELAY_MAX_SPREAD of tau, or 0.05 ms), and tau is within [0, DELAY_MAX_S] (a late
  mass channel; an anti-aliasing filter or a sample-and-hold skew is a few samples).
  With one run a delay cannot be told from a phase error of the model: not testable.
* ``friction_signature``: dry friction's equivalent viscous damping is 4 F_c / (pi w |Z|)
  (equivalent linearisation, Worden & Tomlinson 2001 ch. 2): it falls as the relative
  velocity amplitude grows.  Across at least three runs of different amplitude, the
  damping error of the current model must follow 1/(w|Z|) at least as well as a constant
  (viscous) does.
* ``resonance_signature``: a mass error moves the resonance.  Under base excitation without
  a force sensor the data fix the apparent natural frequency of every run, w_a^2 =
  Re(A_1 / Z_1) (A_1, Z_1 the first harmonics of the mass acceleration and of the
  compression); a model's w_a^2 is K_eq / m (its equivalent stiffness over its mass).  An
  undeclared mass changes the operating point on a nonlinear spring and the inertia: the
  declared model's error is in phase with the compression (a stiffness-like error, not a
  damping or phase one: |Delta K_eq| >= |w Delta C_eq| summed over runs), it has one sign in
  at least RESONANCE_MIN_SIGN_SHARE of the runs, and the fitted mass must remove at least
  RESONANCE_MIN_REMOVED of that frequency error (RMS over runs).  (For a linear spring a
  mass error is a k/m error and cannot be told from a stiffness error: the loop offers a
  mass offset only on a nonlinear spring.)
"""

from __future__ import annotations

import math

import numpy as np

from qzs_drake.analyses.harmonics import first_harmonic

DELAY_MAX_S = 5e-3
DELAY_MIN_R2 = 0.8
DELAY_MAX_SPREAD = 0.3
FRICTION_R2_MARGIN = 0.05
FRICTION_R2_EVIDENCE = 0.5  # below this for both laws the amplitude test is inconclusive (no veto)


RESONANCE_MIN_SIGN_SHARE = 0.75
RESONANCE_MIN_REMOVED = 0.5
REGULARISATION_KEYS = ("velocity_scale_mm_s",)  # the smoothed sgn's scale: a numerical choice, not physics
GAIN_MAX_SPREAD = 0.05


def at_bound(params, values, null_values) -> list:
    """Keys of parameters that end on a finite bound other than their null value (the smoothed
    sgn's velocity scale is a regularisation, bounded on purpose: not checked)."""
    out = []
    for p, v, v0 in zip(params, values, null_values):
        if p.key in REGULARISATION_KEYS:
            continue
        for bound in (p.lower, p.upper):
            if math.isfinite(bound) and abs(v - bound) <= 1e-6 * max(abs(bound), abs(p.step), 1e-12) \
                    and abs(bound - v0) > 1e-12 * max(abs(bound), 1.0):
                out.append(p.key)
    return out


def first_harmonics(runs, predictions) -> list:
    """Per prediction (frequency Hz, measured and model first-harmonic complex amplitudes): a
    frequency-domain prediction (harmonic_cost.HarmonicPrediction) carries its observation's
    measured line; a time-domain one is fitted on its window of the run."""
    out = []
    if predictions and hasattr(predictions[0], "observation"):
        for p in predictions:
            o = p.observation
            hit = np.flatnonzero(o.orders == o.nu)
            if hit.size:
                out.append((o.frequency_hz, complex(o.measured[hit[0]]), p.first_harmonic()))
        return out
    for run, p in zip(runs, predictions):
        t = run.time_s[p.first_index:]
        hm = first_harmonic(t, run.mass[p.first_index:], run.frequency_hz)
        hp = first_harmonic(t, p.values, run.frequency_hz)
        out.append((run.frequency_hz, hm.amplitude * np.exp(1j * hm.phase_rad), hp.amplitude * np.exp(1j * hp.phase_rad)))
    return out


def phase_errors(runs, predictions, quantity_scale=None):
    """Per run (frequency Hz, model-minus-measured first-harmonic phase rad)."""
    return [(f, math.remainder(float(np.angle(p)) - float(np.angle(m)), 2.0 * math.pi))
            for f, m, p in first_harmonics(runs, predictions)]


def delay_signature(freqs_hz, dphi_rad, delay_s: float) -> tuple:
    """(passes, note, statistics) of the cross-run test for a sensor delay (module)."""
    f = np.asarray(freqs_hz, dtype=float)
    p = np.asarray(dphi_rad, dtype=float)
    if f.size < 2 or np.ptp(f) <= 0:
        return False, "one frequency only: a delay cannot be told from a phase error of the model", {}
    w = 2.0 * math.pi * f
    tau = float(w @ p / (w @ w))
    ss = float(p @ p)
    r2 = 1.0 - float(np.sum((p - w * tau) ** 2)) / ss if ss > 0 else 0.0
    per_run = p / w
    spread = float(np.std(per_run))
    stats = {"delay_from_phase_ms": tau * 1e3, "r2_through_origin": r2, "per_run_delay_ms": (per_run * 1e3).tolist(),
             "spread_ms": spread * 1e3, "fitted_delay_ms": delay_s * 1e3}
    if not 0.0 <= delay_s <= DELAY_MAX_S:
        return False, f"delay {delay_s * 1e3:.3g} ms outside the physical range [0, {DELAY_MAX_S * 1e3:g}] ms", stats
    if r2 < DELAY_MIN_R2:
        return False, (f"the phase error without the delay is not a line through the origin in frequency (R^2 "
                       f"{r2:.2f} < {DELAY_MIN_R2}): a model error, not a time skew"), stats
    if spread > max(DELAY_MAX_SPREAD * abs(tau), 5e-5):
        return False, (f"the runs' own delays disagree (spread {spread * 1e3:.3g} ms about {tau * 1e3:.3g} ms): "
                       "not the same skew in every run"), stats
    return True, (f"the phase error without it is 2 pi f tau across {f.size} runs (R^2 {r2:.2f} through the origin, "
                  f"runs' delays {np.min(per_run) * 1e3:.3g}-{np.max(per_run) * 1e3:.3g} ms)"), stats


def gain_signature(runs, predictions_without_gain, gain: float) -> tuple:
    """(passes, note): a wrong sensitivity scales every run's first harmonic by the same factor:
    the measured / model first-harmonic amplitude ratios of the model without the gain agree
    (relative spread <= GAIN_MAX_SPREAD) and their mean is the fitted gain within that spread."""
    if len(runs) < 2:
        return False, "one run only: a gain cannot be told from a model error"
    ratios = [abs(m) / abs(p) if abs(p) > 0 else math.inf
              for _, m, p in first_harmonics(runs, predictions_without_gain)]
    r = np.asarray(ratios)
    spread = float(np.std(r) / np.mean(r)) if np.all(np.isfinite(r)) else math.inf
    if spread > GAIN_MAX_SPREAD:
        return False, (f"the runs' amplitude ratios disagree ({np.min(r):.3g}-{np.max(r):.3g}, spread {spread:.1%}): "
                       "not one sensitivity error")
    return True, f"every run's first harmonic is off by the same factor ({np.mean(r):.4g}, spread {spread:.1%})"


def friction_signature(law: dict, n_runs: int, amplitude_spread: float) -> tuple:
    """(passes, note) for dry friction from residuals.damping_law_fit of the model before it."""
    if n_runs < 3 or amplitude_spread < 1.2:
        return True, "too few runs or amplitudes to test the amplitude dependence (not tested)"
    fr, vi = law["friction"]["r2"], law["viscous"]["r2"]
    if max(fr, vi) < FRICTION_R2_EVIDENCE:
        # neither law explains how the damping error varies across runs: the check has no evidence
        # either way (real rigs with one amplitude per frequency, a second mode, hum), so it must not
        # veto; the simulation against its rivals decides
        return True, (f"inconclusive: neither 1/(w|Z|) (R^2 {fr:.2f}) nor a constant (R^2 {vi:.2f}) explains the "
                      f"damping error across runs; decided by the simulation")
    if fr + FRICTION_R2_MARGIN < vi:
        return False, (f"the damping error does not fall with amplitude as friction's does (1/(w|Z|) R^2 {fr:.2f} "
                       f"against constant {vi:.2f})")
    return True, f"the damping error falls with amplitude as 1/(w|Z|) (R^2 {fr:.2f}; constant {vi:.2f})"


def apparent_natural_frequencies_hz(rows, mass_kg: float) -> tuple:
    """(measured, model) apparent natural frequency per run (Hz) from residuals.describing_functions
    rows: f_a = sqrt(K_eq / m) / (2 pi), signed (a negative K_eq gives -sqrt(-K_eq / m))."""
    def f(k):
        return math.copysign(math.sqrt(abs(k) / mass_kg), k) / (2.0 * math.pi)
    return (np.array([f(r["k_eq_measured_n_per_m"]) for r in rows]),
            np.array([f(r["k_eq_model_n_per_m"]) for r in rows]))


def resonance_signature(rows_before, rows_after, mass_before_kg: float, mass_after_kg: float) -> tuple:
    """(passes, note, statistics) for a mass error (module).  ``rows_*``:
    residuals.describing_functions of the model without and with the candidate."""
    if not rows_before:
        return False, "no run to test how the mass moves the resonance", {}
    dk = np.array([r["k_eq_measured_n_per_m"] - r["k_eq_model_n_per_m"] for r in rows_before])
    wdc = np.array([2.0 * math.pi * r["frequency_hz"] * (r["c_eq_measured_n_s_per_m"] - r["c_eq_model_n_s_per_m"])
                    for r in rows_before])
    f_meas, f_before = apparent_natural_frequencies_hz(rows_before, mass_before_kg)
    _, f_after = apparent_natural_frequencies_hz(rows_after, mass_after_kg)
    err_before = f_before - f_meas
    err_after = f_after - f_meas
    rms_before = float(np.sqrt(np.mean(err_before ** 2)))
    rms_after = float(np.sqrt(np.mean(err_after ** 2)))
    sign_share = float(max(np.mean(err_before > 0), np.mean(err_before < 0)))
    in_phase = float(np.sum(np.abs(dk)))
    quadrature = float(np.sum(np.abs(wdc)))
    stats = {"apparent_natural_frequency_measured_hz": f_meas.tolist(),
             "apparent_natural_frequency_before_hz": f_before.tolist(),
             "apparent_natural_frequency_after_hz": f_after.tolist(),
             "frequency_error_rms_before_hz": rms_before, "frequency_error_rms_after_hz": rms_after,
             "same_sign_share": sign_share, "in_phase_n_per_m": in_phase, "quadrature_n_per_m": quadrature}
    if in_phase < quadrature:
        return False, (f"the declared model's error is mostly out of phase with the compression (damping-like: "
                       f"sum |w dC_eq| {quadrature:.4g} N/m against sum |dK_eq| {in_phase:.4g} N/m): "
                       "a mass error would be in phase"), stats
    if sign_share < RESONANCE_MIN_SIGN_SHARE:
        return False, (f"the declared model's apparent natural frequency is too high in some runs and too low in "
                       f"others ({sign_share:.0%} of one sign): not one mass error"), stats
    if rms_after > (1.0 - RESONANCE_MIN_REMOVED) * rms_before:
        return False, (f"the fitted mass does not move the resonance to the data's (apparent natural frequency "
                       f"error {rms_before:.3g} Hz rms before, {rms_after:.3g} Hz after)"), stats
    return True, (f"the mass moves the resonance to the data's: apparent natural frequency error "
                  f"{rms_before:.3g} Hz rms before, {rms_after:.3g} Hz after, one sign in {sign_share:.0%} of the runs, "
                  f"in phase with the compression"), stats
