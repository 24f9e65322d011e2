"""The report's validation on unseen runs (issue 17 point 2): per run and in total, the
frequency-domain output error of the declared model, of the calibrated model on the runs it
was fitted to, and of the calibrated model held out (its free parameters refit without the
run's fold: cross_validation); the runs the refit made worse, with how much; each run judged
against its own noise floor.

Errors are S / N (harmonic_cost: the chi-square of a run's measured harmonics against harmonic
balance plus what its noise outside the lines adds, over its samples N): 1 at the noise floor,
1 + (model error / noise)^2 above it.  A run is at its floor when S - N is within
max(ln N, KAPPA N) (selection.gain_threshold for one parameter): a noisy run cannot hide
one that is off, since each is judged on its own N and its own noise.
"""

from __future__ import annotations

import math

from qzs_drake.analyses.calibration.selection import gain_threshold

WORSE_SHARE = 0.005  # a run's error is named "worse" when it rose by more than this share


def _per_run(observations, values) -> dict:
    """{run index: (sum of the values, samples)} over observations (a single run's blocks add up)."""
    out = {}
    for o, v in zip(observations, values):
        s, n = out.get(o.run_index, (0.0, 0))
        out[o.run_index] = (s + v, n + o.n_samples)
    return out


def _ratio(s, n):
    return None if not (n and math.isfinite(s)) else float(s / n)


def validation_table(cost, cv, S_declared, S_fit, S_held, runs, td_rows) -> dict:
    """report["validation"]: ``cost`` the HarmonicCost (its observations), ``cv`` its
    CrossValidation (or None), ``S_declared``/``S_fit``/``S_held`` per observation (None: not
    available), ``runs`` the measurement's runs, ``td_rows`` the report's per-run rows (time
    domain, the whole records: nrmse_before, nrmse_after)."""
    obs = cost.observations
    dec = _per_run(obs, S_declared)
    fit = _per_run(obs, S_fit)
    held = _per_run(obs, S_held) if S_held is not None else {}
    folds = {}
    if cv is not None and cv.available:
        for o, f in zip(obs, cv.folds):
            folds.setdefault(o.run_index, set()).add(f)
    rows, worse = [], []
    for i, run in enumerate(runs):
        if i not in fit:
            continue
        s_dec, n = dec[i]
        s_fit, _ = fit[i]
        s_held = held.get(i, (math.nan, n))[0]
        thr = gain_threshold(n, 1)
        row = {"file": run.file, "frequency_hz": run.frequency_hz, "amplitude_mm_pk_pk": run.amplitude_mm_pk_pk,
               "samples": n, "folds": sorted(folds.get(i, ())),
               "declared_output_error": _ratio(s_dec, n), "fit_output_error": _ratio(s_fit, n),
               "held_out_output_error": _ratio(s_held, n) if held else None,
               "at_noise_floor": bool(math.isfinite(s_fit) and s_fit - n <= thr)}
        if held:
            row["held_out_at_noise_floor"] = bool(math.isfinite(s_held) and s_held - n <= thr)
        rows.append(row)
        td = td_rows[i] if i < len(td_rows) else {}
        nb, na = td.get("nrmse_before"), td.get("nrmse_after")
        why = []
        if math.isfinite(s_fit) and s_fit > (1.0 + WORSE_SHARE) * s_dec:
            why.append(f"frequency-domain output error S/N {s_dec / n:.4g} -> {s_fit / n:.4g} "
                       f"({100.0 * (s_fit / s_dec - 1.0):+.1f} %)")
        if nb is not None and na is not None and na > (1.0 + WORSE_SHARE) * nb:
            why.append(f"waveform NRMSE {nb:.4g} -> {na:.4g} ({100.0 * (na / nb - 1.0):+.1f} %)")
        if why:
            worse.append({"file": run.file, "frequency_hz": run.frequency_hz,
                          "worse_by_percent": max(100.0 * (s_fit / s_dec - 1.0) if s_dec else 0.0,
                                                  100.0 * (na / nb - 1.0) if (nb and na is not None) else 0.0),
                          "note": "the refit made this run worse: " + "; ".join(why)})
    n_all = sum(r["samples"] for r in rows)
    total = {"samples": n_all,
             "declared_output_error": _ratio(sum(v for v, _ in dec.values()), n_all),
             "fit_output_error": _ratio(sum(v for v, _ in fit.values()), n_all),
             "held_out_output_error": _ratio(sum(v for v, _ in held.values()), n_all) if held else None}
    return {"method": cv.describe() if cv is not None else "no held-out data",
            "folds": cv.k if cv is not None and cv.available else 0,
            "output_error_unit": "S / N: each run's measured harmonics against harmonic balance, normalised by "
                                 "their noise, plus the noise outside the lines, over the run's samples N; 1 is "
                                 "the noise floor",
            "at_noise_floor_rule": "S - N <= max(ln N, 0.01 N), each run on its own N and noise",
            "total": total, "runs": rows, "made_worse_by_refit": worse,
            "runs_above_noise_floor": [r["file"] for r in rows if not r["at_noise_floor"]]}
