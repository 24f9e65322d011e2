"""Benchmark: calibrate a 12-run, 2 kHz, 4 s-per-run measurement (issue 4, point 9).

    python benchmarks/calibrate_12runs.py [--jobs N] [--keep DIR]

The measurement is the seed-000 experiment's shape: a two-disk stack under 11 kg, runs at
4:2:26 Hz (12 runs), 0.2 mm pk-pk, accelerometers at 2 kHz, 4 s records, with a static
test.  The truth (tests/calibration_truth.py, independent of the model) has Coulomb
friction (mu 0.01) that the declared model lacks, and the declared c is half the true
one -- so the loop must refit c and add one effect.  Generating the data is not timed;
the calibration is timed end to end as a user runs it (``python -m qzs_drake.calibrate``
in a fresh process: imports, worker start-up, simulations, plots, files).
Target (issue 17 point 1): under 5 s wall on 2 cores (issue 7's was 60 s), with the same
answers: mu and c within 1 % of the time-domain loop's (mu 0.010002, c 0.149999 N s/mm).  It
also prints the user + sys CPU time of the command and its worker processes, which other load
on the machine disturbs less.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import calibration_truth as truth  # noqa: E402

TARGET_S = 5.0  # issue 17 point 1: the whole command under 5 s wall on 2 cores (issue 7: 60 s)
REFERENCE = {"mu": 0.010002, "c_n_s_per_mm": 0.149999}  # the time-domain loop's answers (README, issue 7)


def benchmark_case():
    base = truth._stack_case("benchmark_12runs", {"mu_coulomb": 0.01},
                             declared_damping={"model": "viscous", "c_n_s_per_mm": truth.C_TRUE / 2},
                             static_test=True)
    rig = replace(base.rig, sample_rate_hz=2000.0, record_s=4.0, settle_s=3.0)
    return replace(base, rig=rig, frequencies_hz=tuple(float(f) for f in range(4, 27, 2)))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--jobs", type=int, default=None)
    p.add_argument("--keep", help="keep the measurement and the output in this folder")
    args = p.parse_args(argv)
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="qzs-bench-"))
    meas = work / "measurement"
    out = work / "calibration"
    t0 = time.perf_counter()
    truth.write_measurement(benchmark_case(), meas)  # (folder, runs)
    print(f"generated {meas} in {time.perf_counter() - t0:.1f} s (not timed)")
    cmd = [sys.executable, "-m", "qzs_drake.calibrate", str(meas), "--out", str(out)]
    if args.jobs:
        cmd += ["--jobs", str(args.jobs)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    elapsed = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)  # the command and its worker processes
    cpu_s = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode != 0:
        print(proc.stderr[-4000:])
        raise SystemExit(f"calibration failed with exit status {proc.returncode}")
    report = json.loads((out / "report.json").read_text())
    print(proc.stderr.splitlines()[-3] if proc.stderr else "")
    print(f"calibration of 12 runs x 4 s at 2 kHz: {elapsed:.1f} s wall on {os.cpu_count()} core(s) "
          f"({report['solver']['simulations']} simulations in {report['solver']['processes']} process(es))")
    print(f"  CPU time (user + sys) of the command and its workers: {cpu_s:.1f} s (less sensitive to other load "
          f"than the wall time)")
    print(f"  error before {report['error_before']}")
    print(f"  error after  {report['error_after']} (noise floor NRMSE {report['noise_floor']['waveform_nrmse']:.4g})")
    print(f"  parameters refit {report['parameters_refit']}")
    print(f"  effects added {[(e['effect'], e['parameters']) for e in report['effects_added']]}")
    mu = next((e["parameters"].get("mu") for e in report["effects_added"] if e["effect"] == "coulomb_friction"), None)
    c = report["parameters_refit"].get("c_n_s_per_mm")
    for name, v in (("mu", mu), ("c_n_s_per_mm", c)):
        off = None if v is None else 100.0 * (v / REFERENCE[name] - 1.0)
        print(f"  {name} {v} against the time-domain loop's {REFERENCE[name]}: "
              + ("missing" if off is None else f"{off:+.3f} % ({'within' if abs(off) <= 1.0 else 'NOT within'} 1 %)"))
    val = report.get("validation", {}).get("total", {})
    print(f"  output error S/N: declared {val.get('declared_output_error')}, fit {val.get('fit_output_error')}, "
          f"held out {val.get('held_out_output_error')}")
    print(f"  target (issue 17): < {TARGET_S:g} s on 2 cores -> {'met' if elapsed < TARGET_S else 'NOT met'}")
    return 0 if elapsed < TARGET_S else 1


if __name__ == "__main__":
    sys.exit(main())
