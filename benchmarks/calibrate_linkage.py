"""Benchmark: calibrate the real QZS linkage isolator's stepped-sine runs (issue 17 point 1).

    python benchmarks/calibrate_linkage.py [--jobs N] [--folder DIR] [--keep DIR]

The folder (default ../shared/data/real/qzs_linkage_isolator, 11 runs at 5 kHz, else the
4-run copy in tests/data/real) is calibrated as a user runs it (``python -m
qzs_drake.calibrate`` in a fresh process, plots included) and timed end to end.  Target
(issue 17): under 30 s wall on 2 cores (the time-domain loop took 334-477 s on the idle
machine).  It prints the errors before and after, the output error fit and held out, and the
user + sys CPU time of the command and its workers (less disturbed by other load).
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
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data" / "real" / "qzs_linkage_isolator"
COPY = ROOT / "tests" / "data" / "real" / "qzs_linkage_isolator"
TARGET_S = 30.0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--jobs", type=int, default=None)
    p.add_argument("--folder", help="the measurement folder (default: the shared 11-run set, else the 4-run copy)")
    p.add_argument("--keep", help="keep the output in this folder")
    args = p.parse_args(argv)
    folder = Path(args.folder) if args.folder else (SHARED if SHARED.is_dir() else COPY)
    out = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="qzs-bench-linkage-")) / "calibration"
    cmd = [sys.executable, "-m", "qzs_drake.calibrate", str(folder), "--out", str(out)]
    if args.jobs:
        cmd += ["--jobs", str(args.jobs)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, env={**os.environ, "MPLBACKEND": "Agg"})
    elapsed = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_s = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode != 0:
        print(proc.stderr[-4000:])
        raise SystemExit(f"calibration failed with exit status {proc.returncode}")
    report = json.loads((out / "report.json").read_text())
    val = report.get("validation", {}).get("total", {})
    print(f"calibration of {folder} ({len(report['runs'])} runs): {elapsed:.1f} s wall on {os.cpu_count()} core(s), "
          f"CPU (user + sys, command and workers) {cpu_s:.1f} s")
    print(f"  error before {report['error_before']}")
    print(f"  error after  {report['error_after']}")
    print(f"  output error S/N: declared {val.get('declared_output_error')}, fit {val.get('fit_output_error')}, "
          f"held out {val.get('held_out_output_error')}")
    print(f"  parameters refit {report['parameters_refit']}")
    print(f"  effects added {[(e['effect'], e['parameters']) for e in report['effects_added']]}")
    print(f"  target (issue 17): < {TARGET_S:g} s on 2 cores -> {'met' if elapsed < TARGET_S else 'NOT met'}")
    return 0 if elapsed < TARGET_S else 1


if __name__ == "__main__":
    sys.exit(main())
