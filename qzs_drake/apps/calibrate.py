"""``python -m qzs_drake.calibrate MEASUREMENT_DIR --out OUT_DIR [--jobs N] [--no-plots] [--quiet]``

Calibrate a qzs-measurement/1 folder (../shared/spec/measurement-format.md): simulate the
declared model driven by the measured base motion (error_before), trace the residual to the
missing physics, add the effects the data support, refit with the Drake simulation in the
loop (error_after), and write OUT_DIR/report.json, the final predictions (OUT_DIR/<run
file>), the declared model's predictions (OUT_DIR/before/<run file>) and PNG plots.
Progress goes to stderr.  Exit status: 0 done, 2 bad input (nothing written), 3 the model
could not be simulated (nothing written).
"""

from __future__ import annotations

import argparse
import sys


def build_parser():
    p = argparse.ArgumentParser(prog="python -m qzs_drake.calibrate", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("measurement_dir", help="folder with meta.json and the run files")
    p.add_argument("--out", required=True, help="output folder (created; a previous calibration output is replaced)")
    p.add_argument("--jobs", type=int, default=None, help="worker processes for the simulations (default: cores)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--quiet", action="store_true", help="no progress messages")
    return p


def main(argv=None):
    from qzs_drake.analyses.calibration.measurement import MeasurementError
    from qzs_drake.analyses.calibration.model import SimulationError
    from qzs_drake.analyses.calibration.pipeline import calibrate
    from qzs_drake.analyses.calibration.report import OutputError
    from qzs_drake.params.loading import ParameterError

    args = build_parser().parse_args(argv)
    if args.jobs is not None and args.jobs < 1:
        print("error: --jobs must be >= 1", file=sys.stderr)
        return 2
    progress = None if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    try:
        result = calibrate(args.measurement_dir, args.out, jobs=args.jobs, progress=progress, plots=not args.no_plots)
    except (MeasurementError, OutputError, ParameterError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 3
    r = result.report
    print(f"{r['measurement']}: error before {r['error_before']}, after {r['error_after']}")
    print(f"  parameters refit: {r['parameters_refit']}")
    print(f"  effects added: {[e['effect'] for e in r['effects_added']] or 'none'}")
    print(f"  written to {args.out}")
    return 0
