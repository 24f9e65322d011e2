"""Benchmark: seed-000 sweeps by harmonic balance against a scipy DOP853 stepped sine (rtol 1e-9).

Cases (issue 9): the 12-frequency sweep 4:26:2 Hz, up, base 0.5 mm pk-pk, c 0.2 N s/mm, at
11.2 kg (the QZS operating point) and at 10.7 kg (period-2 responses between ~9 and ~16.5 Hz).

* scipy: the stepped sine of ``benchmarks/sweep_seed000.py`` (``ScipyRig``: solve_ivp DOP853,
  rtol 1e-9, the seed's equations written out independently of qzs_drake), run through
  ``stepped_sine_sweep``; its module constant MASS_KG is set per case;
* HBM: ``hbm_sweep_rows`` of ``load_model("seed-000", ...)`` (the rig's NetworkModel; continuation
  over the range, Floquet stability, period-2 branch switching, one row per frequency with its own
  convergence check in H), the best of ``--repeat`` runs (default 7; CPU time,
  ``time.process_time``; the first run includes numpy's warm-up).

Checks: the same answers within 0.05 dB (all three transmissibilities, every frequency), the
same frequencies answered as period-2, and every row pure harmonic balance (both cases stay
inside [0, seat stops]: no seat contact, no lift-off, no time-domain fallback row).  Floor 20x,
aim 50x.  CPU times on a shared machine are noisy: re-run with ``nice -n 0`` on an idle machine.

    python benchmarks/hbm_seed000.py [--repeat 7] [--json]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from pathlib import Path

from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows
from qzs_drake.analyses.stepped_sine import stepped_sine_sweep
from qzs_drake.params.model_file import load_model

FREQUENCIES_HZ = [float(f) for f in range(4, 27, 2)]
AMPLITUDE_M = 0.25e-3
C_N_S_PER_M = 200.0
MASSES_KG = (11.2, 10.7)
KEYS = ("first_harmonic", "peak_to_peak", "rms")


def _scipy_module():
    spec = importlib.util.spec_from_file_location("sweep_seed000", Path(__file__).with_name("sweep_seed000.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def run_case(mass_kg, repeat, scipy_mod):
    scipy_mod.MASS_KG = mass_kg  # ScipyRig reads the module constant
    t0 = time.process_time()
    ref = stepped_sine_sweep(scipy_mod.ScipyRig(rtol=1e-9), FREQUENCIES_HZ, AMPLITUDE_M, "up").as_dicts()
    t_scipy = time.process_time() - t0
    model = load_model("seed-000", mass_kg=mass_kg, c_n_s_per_m=C_N_S_PER_M)
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        rows = hbm_sweep_rows(model, FREQUENCIES_HZ, AMPLITUDE_M, "up")
        times.append(time.process_time() - t0)
    t_hbm = min(times)
    diff = max(abs(r["transmissibility_db"][k] - s["transmissibility_db"][k]) for r, s in zip(rows, ref) for k in KEYS)
    # the same frequencies are period-2 (the scipy loop's loose default atol sometimes calls a slowly
    # settled period-1 record "periodic at 3 periods": that is not a period-2 answer either)
    periods_agree = all((r["period_multiple"] == 2) == (s["period_multiple"] == 2) for r, s in zip(rows, ref))
    return {"mass_kg": mass_kg, "scipy_dop853_s": t_scipy, "hbm_s": t_hbm, "hbm_runs_s": times,
            "ratio": t_scipy / t_hbm, "max_difference_db": diff, "periods_agree": periods_agree,
            "hbm_fallback_rows": sum(1 for r in rows if r.get("fallback")),
            "period_2_hz": [r["frequency_hz"] for r in rows if r["period_multiple"] == 2]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args(argv)
    mod = _scipy_module()
    cases = [run_case(m, args.repeat, mod) for m in MASSES_KG]
    out = {"benchmark": "hbm_seed000", "frequencies_hz": FREQUENCIES_HZ, "amplitude_mm_pk_pk": 2e3 * AMPLITUDE_M,
           "cases": cases, "ratio": min(c["ratio"] for c in cases),
           "scipy_dop853_s": sum(c["scipy_dop853_s"] for c in cases), "hbm_s": sum(c["hbm_s"] for c in cases),
           "max_difference_db": max(c["max_difference_db"] for c in cases),
           "ok": all(c["max_difference_db"] < 0.05 and c["periods_agree"] and c["ratio"] >= 20
                     and c["hbm_fallback_rows"] == 0 for c in cases)}
    if args.json:
        print(json.dumps(out))
    else:
        for c in cases:
            print(f"{c['mass_kg']:5.1f} kg: scipy {c['scipy_dop853_s']:.3f} s, HBM {c['hbm_s']:.4f} s, "
                  f"ratio {c['ratio']:.1f}x, max |dB| {c['max_difference_db']:.4f}, period-2 at {c['period_2_hz']}, "
                  f"fallback rows {c['hbm_fallback_rows']}")
        print(f"worst ratio {out['ratio']:.1f}x (floor 20x, aim 50x); ok: {out['ok']}")
    return 0 if out["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
