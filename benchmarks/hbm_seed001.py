"""Benchmark: the seed-001 quarter-car sweeps by harmonic balance against the Drake stepped sine
that ``python -m qzs_drake.compare`` runs.

Cases: 3 models (traditional, dmax, paper) x 3 hub amplitudes (5, 25, 50 mm) x 50 log-spaced
frequencies 0.1-15 Hz, up then down (``compare``'s defaults: ``transmissibility_curves`` with
``QUARTER_CAR_SWEEP_SETTINGS``, hub-driven, chassis/wheel displacement, RMS ratio).  HBM:
``hbm_sweep_rows(load_model(name), freqs, amplitude, "both", excitation="hub")``.  Reported per case
and in total: CPU times (``time.process_time``), their ratio, and the largest RMS-transmissibility
difference in dB, over all rows and over the rows where the stepped sine's response is periodic at
f (paper at 25 and 50 mm has a period-doubling cascade on its period-2 branch, where neither answer
is periodic: HBM rows there fall back to the Drake stepped sine, and two time-domain runs of a
non-periodic response from different states need not agree).
CPU times on a shared machine are noisy; re-run on an idle one.

    python benchmarks/hbm_seed001.py [--models dmax] [--amplitudes-mm 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows
from qzs_drake.analyses.quarter_car_rig import SEED_AMPLITUDES_MM, default_frequencies_hz, transmissibility_curves
from qzs_drake.params.model_file import load_model

MODELS = ("traditional", "dmax", "paper")


def run_case(name, amplitude_mm, freqs):
    model = load_model(name)
    t0 = time.process_time()
    curves = transmissibility_curves(model, amplitude_mm, freqs, "both")
    t_drake = time.process_time() - t0
    t0 = time.process_time()
    rows = hbm_sweep_rows(model, freqs, amplitude_mm * 1e-3, "both", excitation="hub")
    t_hbm = time.process_time() - t0
    worst, where, worst_periodic = 0.0, None, 0.0
    for c in curves:
        hb = sorted((r for r in rows if r["direction"] == c.direction), key=lambda r: r["frequency_hz"])
        d = np.abs(np.array([r["transmissibility_db"]["rms"] for r in hb]) - 20 * np.log10(c.ratio))
        k = int(np.argmax(d))
        if d[k] > worst:
            worst, where = float(d[k]), (c.direction, float(c.frequency_hz[k]))
        # rows where the stepped sine found a response periodic at the forcing period and the HB row is
        # not a time-domain fallback: compare's short records (4 periods, at most 60) cannot settle a
        # slowly decaying or sub-harmonic response, and a non-periodic one has no unique RMS
        both = np.array([bool(p) for p in c.periodic]) & np.array([not r.get("fallback") for r in hb])
        if np.any(both):
            worst_periodic = max(worst_periodic, float(np.max(d[both])))
    return {"model": name, "amplitude_mm": amplitude_mm, "drake_stepped_sine_s": t_drake, "hbm_s": t_hbm,
            "ratio": t_drake / t_hbm, "max_difference_db": worst, "worst_at": where,
            "max_difference_db_periodic_rows": worst_periodic,
            "hbm_fallback_rows": sum(1 for r in rows if r.get("fallback")),
            "hbm_warnings": sorted({w.split(":")[0] for r in rows for w in r["warnings"]})}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", nargs="+", default=list(MODELS))
    ap.add_argument("--amplitudes-mm", nargs="+", type=float, default=list(SEED_AMPLITUDES_MM))
    ap.add_argument("--n-frequencies", type=int, default=50)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args(argv)
    freqs = default_frequencies_hz(n=args.n_frequencies)
    cases = [run_case(m, a, freqs) for m in args.models for a in args.amplitudes_mm]
    t_d = sum(c["drake_stepped_sine_s"] for c in cases)
    t_h = sum(c["hbm_s"] for c in cases)
    out = {"benchmark": "hbm_seed001", "n_frequencies": len(freqs), "directions": "both", "cases": cases,
           "drake_stepped_sine_s": t_d, "hbm_s": t_h, "ratio": t_d / t_h,
           "max_difference_db": max(c["max_difference_db"] for c in cases),
           "max_difference_db_periodic_rows": max(c["max_difference_db_periodic_rows"] for c in cases)}
    if args.json:
        print(json.dumps(out))
    else:
        for c in cases:
            print(f"{c['model']:>12} {c['amplitude_mm']:5g} mm: Drake {c['drake_stepped_sine_s']:7.2f} s, HBM "
                  f"{c['hbm_s']:6.3f} s, ratio {c['ratio']:6.1f}x, max |dB| {c['max_difference_db']:.4f} at "
                  f"{c['worst_at']} ({c['max_difference_db_periodic_rows']:.4f} over periodic rows), fallback rows "
                  f"{c['hbm_fallback_rows']}")
        print(f"total: Drake {t_d:.1f} s, HBM {t_h:.2f} s, ratio {out['ratio']:.1f}x, max |dB| "
              f"{out['max_difference_db']:.4f} ({out['max_difference_db_periodic_rows']:.4f} over periodic rows)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
