"""Benchmark: designs per second of a study, by output kind, on 1 and 2 local workers
(and a 2-worker Dask LocalCluster), with the same design function in every mode.

Cases (a Monte Carlo over the mass, no cache, so every design is computed):

* ``statics``: seed-000 statics (equilibria, loading path of 801 points, QZS band);
* ``linear``: seed-000 Drake ``Linearize`` at the static equilibrium;
* ``frequency_response``: seed-000 stepped sine, 11.2 kg +/- 0.2 kg, c 0.05 N s/mm,
  0.5 mm pk-pk, 8 frequencies 4-26 Hz, sweep up;
* ``frequency_response_small`` and ``frequency_response_hbm``: the same designs and
  outputs by the stepped sine and by harmonic balance (the ``harmonic_balance`` backend,
  what ``auto`` picks): 10.7-11.2 kg, 0.1 mm pk-pk, 13 frequencies 3-15 Hz, sweep up (at
  0.5 mm pk-pk harmonic balance finds no orbit from rest and the backend falls back to
  the stepped sine, so that case would time the stepped sine twice);
* ``time_domain``: the dMax quarter car over seed 001's 50 mm bump (10 s, RK5) and an
  ISO 8608 class E road at 15 m/s, 60 m (``ride``).

"CPU in the worker" is the worker process's CPU time per design (``cpu_s``): the work,
independent of how loaded the machine is; wall time per design above it means the
worker waited for a core.  Each executor is warmed up first (its workers spawned, Drake imported,
a diagram built) with two designs per worker that are not timed; the timed run is then
``DEFAULT_N[case]`` designs.  The machine these numbers were measured on is shared (2 cores,
other jobs running): numbers are noisy; re-run with

    python benchmarks/study_throughput.py [--cases statics linear frequency_response
                                           frequency_response_small frequency_response_hbm time_domain]
                                          [--scale 1] [--no-dask]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from qzs_drake.analyses.study import DaskStudyExecutor, ProcessPoolStudyExecutor, SerialExecutor, parse_study, run_study

CASES = {
    "statics": ("seed-000", {"path": "mass_kg", "range": [10.7, 11.2]}, {"statics": {"n_points": 801}}),
    "linear": ("seed-000", {"path": "mass_kg", "range": [10.7, 11.2]}, {"linear": {}}),
    "frequency_response": ("seed-000", {"path": "mass_kg", "range": [11.0, 11.4]}, {"frequency_response": {
        "backend": "stepped_sine", "frequencies_hz": {"start": 4, "stop": 26, "num": 8},
        "amplitude_mm_pk_pk": 0.5, "direction": "up"}}),
    "frequency_response_small": ("seed-000", {"path": "mass_kg", "range": [10.7, 11.2]}, {"frequency_response": {
        "backend": "stepped_sine", "frequencies_hz": {"start": 3, "stop": 15, "num": 13},
        "amplitude_mm_pk_pk": 0.1, "direction": "up"}}),
    "frequency_response_hbm": ("seed-000", {"path": "mass_kg", "range": [10.7, 11.2]}, {"frequency_response": {
        "backend": "harmonic_balance", "frequencies_hz": {"start": 3, "stop": 15, "num": 13},
        "amplitude_mm_pk_pk": 0.1, "direction": "up"}}),
    "time_domain": ("dmax", {"path": "sprung_mass_kg", "range": [98.0, 100.0]}, {"ride": {
        "roads": [{"iso_class": "E", "speed_m_s": 15}], "road_length_m": 80, "bump_amplitude_mm": 50}}),
}


def study_for(case, n, seed=0):
    model, variable, outputs = CASES[case]
    return parse_study(json.dumps({"schema": "qzs-study/1", "name": f"bench-{case}", "model": model,
                                   "variables": [variable], "sampling": {"method": "monte_carlo", "n": n,
                                                                         "seed": seed},
                                   "outputs": outputs}), f"<benchmark {case}>")


DEFAULT_N = {"statics": 64, "linear": 128, "frequency_response": 8, "frequency_response_small": 8,
             "frequency_response_hbm": 32, "time_domain": 8}


def timed(case, n, executor, batch_size=1):
    # warm-up, not timed: 2 designs per worker, so every worker has spawned, imported Drake and built once
    run_study(study_for(case, 2 * executor.workers, seed=99), executor=executor)
    t0 = time.perf_counter()
    res = run_study(study_for(case, n), executor=executor, batch_size=batch_size)
    wall = time.perf_counter() - t0
    ok = int((res.table["status"] == "ok").sum())
    return {"designs": n, "ok": ok, "wall_s": wall, "designs_per_s": n / wall,
            "mean_design_s": float(res.table["time_s"].mean()), "mean_design_cpu_s": float(res.table["cpu_s"].mean())}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cases", nargs="+", choices=list(CASES), default=list(CASES))
    p.add_argument("--scale", type=float, default=1.0,
                   help=f"multiply the designs per timed run (default {DEFAULT_N}) by this")
    p.add_argument("--no-dask", action="store_true", help="skip the Dask LocalCluster")
    args = p.parse_args(argv)
    executors = [("1 worker (this process)", SerialExecutor, 1)]
    executors.append(("local pool, 1 process", lambda: ProcessPoolStudyExecutor(1), 1))
    executors.append(("local pool, 2 processes", lambda: ProcessPoolStudyExecutor(2), 1))
    if not args.no_dask:
        executors.append(("Dask LocalCluster, 2 workers", lambda: DaskStudyExecutor(local_workers=2), 1))
        executors.append(("Dask LocalCluster, 2 workers, batch 16", lambda: DaskStudyExecutor(local_workers=2), 16))
    rows = []
    for label, make, batch in executors:
        with make() as ex:
            for case in args.cases:
                if batch > 1 and case not in ("statics", "linear"):
                    continue  # batching is for cheap designs
                r = timed(case, max(2, round(DEFAULT_N[case] * args.scale)), ex, batch)
                rows.append(dict(r, case=case, executor=label))
                print(f"{case:20s} {label:40s} {r['designs_per_s']:8.2f} designs/s  ({r['wall_s']:.1f} s for "
                      f"{r['designs']}; per design {r['mean_design_s'] * 1e3:.0f} ms wall, "
                      f"{r['mean_design_cpu_s'] * 1e3:.0f} ms CPU in the worker; ok {r['ok']})", flush=True)
    print(json.dumps(rows, indent=1), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
