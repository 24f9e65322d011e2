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

* the user's scipy loop (issue 16, ``work/shared/notes/peers.md``: "what a user writes without us"):
  solve_ivp DOP853, rtol 1e-9, atol 1e-13, 3 s of settling and 2 s of record (whole periods of 2/f)
  per frequency, the state carried from frequency to frequency, the first harmonic (and the f/2
  line) by least squares on cos, sin and 1 -- ``ratio`` is against this one (issue 16's target
  >= 100x); ``ratio_settled_loop`` against the first scipy run (qzs_drake's settle-and-check loop,
  which stops as soon as the record is steady: the cheaper reference).

Checks: the same answers within 0.05 dB (all three transmissibilities against the settled loop,
the first harmonic against the user's loop), the same frequencies answered as period-2 by all
three (the user's loop: an f/2 line above ``F2_LINE`` of the f line), and every row pure harmonic
balance (both cases stay inside [0, seat stops]: no seat contact, no lift-off, no time-domain
fallback row).  Floor 20x against the settled loop, 100x against the user's loop.  CPU times
on a shared machine are noisy: re-run with ``nice -n 0`` on an idle machine.

    python benchmarks/hbm_seed000.py [--repeat 7] [--json] [--no-user-loop]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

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


SETTLE_S, RECORD_S = 3.0, 2.0  # the user's loop (peers.md)
SAMPLES_PER_PERIOD = 64
# an f/2 line above this fraction of the f line is a period-2 answer (a 3 s settle leaves ~3e-3 of it at 4 Hz,
# 11.2 kg, where every other method finds period 1; the period-2 answers carry 5-60 %)
F2_LINE = 1e-2


def user_scipy_sweep(scipy_mod):
    """The user's stepped sine (module docstring): per frequency (first-harmonic dB, f/2-line ratio)."""
    rig = scipy_mod.ScipyRig(rtol=1e-9, atol=1e-13)
    rig.initialize()
    out = []
    for f in FREQUENCIES_HZ:
        rig.set_excitation(f, AMPLITUDE_M, rig.t)
        t0 = rig.t
        rig.advance_to(t0 + SETTLE_S)
        periods = 2 * math.ceil(RECORD_S * f / 2.0)  # whole periods of the f/2 line
        times = t0 + SETTLE_S + np.arange(periods * SAMPLES_PER_PERIOD + 1) / (SAMPLES_PER_PERIOD * f)
        u, y = rig.sample(times)
        w = 2.0 * math.pi * f
        tt = times - times[0]
        X = np.column_stack([np.cos(w * tt), np.sin(w * tt), np.cos(0.5 * w * tt), np.sin(0.5 * w * tt),
                             np.ones_like(tt)])
        cu = np.linalg.lstsq(X, u, rcond=None)[0]
        cy = np.linalg.lstsq(X, y, rcond=None)[0]
        h1 = math.hypot(cy[0], cy[1])
        out.append((20.0 * math.log10(h1 / math.hypot(cu[0], cu[1])), math.hypot(cy[2], cy[3]) / h1))
    return out


def run_case(mass_kg, repeat, scipy_mod, user_loop=True):
    scipy_mod.MASS_KG = mass_kg  # ScipyRig reads the module constant
    t_user, user = None, None
    if user_loop:
        t0 = time.process_time()
        user = user_scipy_sweep(scipy_mod)
        t_user = time.process_time() - t0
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
    case = {}
    if user is not None:
        case = {"user_scipy_dop853_s": t_user, "ratio": t_user / t_hbm,
                "user_max_difference_db": max(abs(r["transmissibility_db"]["first_harmonic"] - u[0])
                                              for r, u in zip(rows, user)),
                "user_period_2_hz": [f for f, u in zip(FREQUENCIES_HZ, user) if u[1] > F2_LINE],
                "user_f2_line_ratio": [u[1] for u in user]}
        periods_agree = periods_agree and all((r["period_multiple"] == 2) == (u[1] > F2_LINE)
                                              for r, u in zip(rows, user))
    return {"mass_kg": mass_kg, "scipy_dop853_s": t_scipy, "hbm_s": t_hbm, "hbm_runs_s": times,
            "ratio_settled_loop": t_scipy / t_hbm, **case, "max_difference_db": diff, "periods_agree": periods_agree,
            "hbm_fallback_rows": sum(1 for r in rows if r.get("fallback")),
            "period_2_hz": [r["frequency_hz"] for r in rows if r["period_multiple"] == 2]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--no-user-loop", action="store_true", help="skip the user's 3 s + 2 s scipy loop")
    args = ap.parse_args(argv)
    mod = _scipy_module()
    user = not args.no_user_loop
    cases = [run_case(m, args.repeat, mod, user) for m in MASSES_KG]
    out = {"benchmark": "hbm_seed000", "frequencies_hz": FREQUENCIES_HZ, "amplitude_mm_pk_pk": 2e3 * AMPLITUDE_M,
           "cases": cases, "ratio_settled_loop": min(c["ratio_settled_loop"] for c in cases),
           "scipy_dop853_s": sum(c["scipy_dop853_s"] for c in cases), "hbm_s": sum(c["hbm_s"] for c in cases),
           "max_difference_db": max(c["max_difference_db"] for c in cases),
           "ok": all(c["max_difference_db"] < 0.05 and c["periods_agree"] and c["ratio_settled_loop"] >= 20
                     and c["hbm_fallback_rows"] == 0 for c in cases)}
    if user:
        out.update(ratio=min(c["ratio"] for c in cases),
                   user_scipy_dop853_s=sum(c["user_scipy_dop853_s"] for c in cases),
                   user_max_difference_db=max(c["user_max_difference_db"] for c in cases))
        out["ok"] = out["ok"] and all(c["user_max_difference_db"] < 0.05 and c["ratio"] >= 100 for c in cases)
    if args.json:
        print(json.dumps(out))
    else:
        for c in cases:
            user = (f", user's loop {c['user_scipy_dop853_s']:.3f} s (ratio {c['ratio']:.1f}x, max |dB| "
                    f"{c['user_max_difference_db']:.4f}, period-2 at {c['user_period_2_hz']})") if user else ""
            print(f"{c['mass_kg']:5.1f} kg: settled scipy loop {c['scipy_dop853_s']:.3f} s, HBM {c['hbm_s']:.4f} s, "
                  f"ratio {c['ratio_settled_loop']:.1f}x, max |dB| {c['max_difference_db']:.4f}, period-2 at "
                  f"{c['period_2_hz']}, fallback rows {c['hbm_fallback_rows']}{user}")
        print(f"worst ratio {out['ratio_settled_loop']:.1f}x against the settled loop (floor 20x)"
              + (f", {out['ratio']:.1f}x against the user's loop (target 100x)" if user else "") + f"; ok: {out['ok']}")
    return 0 if out["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
