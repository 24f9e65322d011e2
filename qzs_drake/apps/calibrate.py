"""``python -m qzs_drake.calibrate MEASUREMENT_DIR --out OUT_DIR [--jobs N] [--no-plots] [--quiet]``

Calibrate a qzs-measurement/1 folder (the measurement format of the qzs_drake project):
simulate the declared model driven by the measured base motion (error_before), trace the
residual to the missing physics, add the effects the data support, refit with the Drake
simulation in the loop (error_after), and write OUT_DIR/report.json, the final predictions
(OUT_DIR/<run file>), the declared model's predictions (OUT_DIR/before/<run file>), the
static test's predictions (OUT_DIR/static.csv, OUT_DIR/before/static.csv), the calibrated
model (OUT_DIR/model.json, a qzs-model/1 document: every effect added is an element of it;
sweep, frf, linearize and study take it as their model argument) and PNG plots.  A
static-only measurement ("runs": []) is calibrated on its static test alone.
Progress goes to stderr.  The format is documented in the project's
docs/measurement-format.md (the qzs_drake repository).

OUT_DIR must not be, hold or sit inside the measurement folder.  An existing OUT_DIR is
replaced only if it holds nothing but an earlier calibration's files; nothing is written
until the whole calibration has succeeded, and then all at once.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from pathlib import Path

from qzs_drake.apps.cli import add_common_flags, add_output_flags, positive_int, progress_bar, run_command
from qzs_drake.errors import InputError
from qzs_drake.output_paths import OutputTransaction, check_no_overlap, check_replaceable_folder, probe_output_file

PROG = "python -m qzs_drake.calibrate"


def build_parser():
    p = argparse.ArgumentParser(prog=PROG, description=__doc__,
                                epilog="example: python -m qzs_drake.calibrate my-rig-2026-03/ --out my-rig-cal/\n"
                                       "exit status: 0 done, 2 bad input or output folder (nothing written), "
                                       "3 the model could not be simulated (nothing written), 130 interrupted",
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("measurement_dir", help="folder with meta.json and the run files")
    p.add_argument("--out", required=True,
                   help="output folder (created; an earlier calibration output is replaced, anything else refused)")
    p.add_argument("--jobs", type=positive_int(1), default=None,
                   help="worker processes for the simulations (default: the available cores)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    add_output_flags(p, json_what="the report too (qzs-calibration-report/1; '-': instead of the summary)",
                     quiet_help="no progress messages or bar, no summary")
    add_common_flags(p, progress=True)
    return p


def check_output_folder(out_dir, measurement_dir):
    """Refuse (InputError, naming --out) an OUT_DIR that overlaps the measurement, is the
    current folder, has no writable parent, or holds files a calibration did not write."""
    from qzs_drake.analyses.calibration.report import CALIBRATION_OUTPUT_PATTERNS, REPORT_FORMAT

    return check_replaceable_folder(out_dir, "calibrate", flag="--out", inputs=[measurement_dir],
                                    legacy_report_format=REPORT_FORMAT, legacy_patterns=CALIBRATION_OUTPUT_PATTERNS)


def _main(argv):
    from qzs_drake.analyses.calibration.pipeline import calibrate
    from qzs_drake.analyses.calibration.pool import limit_blas_threads
    from qzs_drake.analyses.calibration.report import json_ready

    args = build_parser().parse_args(argv)
    limit_blas_threads(1)  # the calibration's own process pool is its parallelism (pool.limit_blas_threads)
    check_output_folder(args.out, args.measurement_dir)
    if args.json and args.json != "-":
        probe_output_file(args.json, "--json", inputs=[args.measurement_dir])
        check_no_overlap(args.json, [args.measurement_dir], "--json")
        if Path(args.json).resolve().is_relative_to(Path(args.out).resolve()):
            raise InputError(f"--json {args.json}: inside --out {args.out}, which is replaced as a whole; "
                             f"the report is there already (report.json)")
    bar = progress_bar(args, unit="step", desc="calibrate")
    if bar is None:
        progress = None if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    else:
        progress = _bar_progress(bar)
    with bar or contextlib.nullcontext():
        result = calibrate(args.measurement_dir, args.out, jobs=args.jobs, progress=progress, plots=not args.no_plots)
    r = result.report
    if args.json:
        text = json.dumps(json_ready(r), indent=2, allow_nan=False)
        if args.json == "-":
            print(text)
            return 0
        with OutputTransaction() as tx:
            tx.write_text(args.json, text + "\n")
    if not args.quiet:
        print(summary_text(r, args.out))
    return 0


def _bar_progress(bar):
    """Calibration messages on a :class:`~qzs_drake.apps.cli.ProgressBar`: each message a line above
    the bar, which counts the steps, shows the elapsed time and the stage the pipeline is in (its
    last top-level message; the pipeline states no total, so no ETA)."""
    steps = 0
    stage = ""

    def progress(msg: str) -> None:
        nonlocal steps, stage
        steps += 1
        bar.write(msg)
        text = _stage(msg)
        stage = text or stage
        bar(steps, None, stage)

    return progress


def _stage(msg: str) -> str:
    """The stage a pipeline message starts (a top-level message, its time stamp dropped), or ''
    for a detail line (indented)."""
    text = msg.split("] ", 1)[1] if msg.startswith("[") and "] " in msg else msg
    if text.startswith(" "):
        return ""
    return text if len(text) <= 60 else text[:57] + "..."


def _number(v, fmt="{:.4g}") -> str:
    return "-" if v is None else fmt.format(v)


def summary_text(report: dict, out_dir) -> str:
    """The report in a few lines of text (the JSON is ``report.json``; ``--json -`` prints it)."""
    lines = [f"{report['measurement']}:"]
    b, a = report.get("error_before") or {}, report.get("error_after") or {}
    if b.get("waveform_nrmse") is not None or a.get("waveform_nrmse") is not None:
        lines.append(f"  runs: transmissibility error {_number(b.get('transmissibility_error_db'))} dB -> "
                     f"{_number(a.get('transmissibility_error_db'))} dB, waveform NRMSE "
                     f"{_number(b.get('waveform_nrmse'))} -> {_number(a.get('waveform_nrmse'))}")
    sb, sa = report.get("static_error_before"), report.get("static_error_after")
    if sb is not None:
        lines.append(f"  static test: rms residual {_number(sb.get('rms_residual_n'))} N -> "
                     f"{_number((sa or {}).get('rms_residual_n'))} N (NRMSE {_number(sb.get('nrmse'))} -> "
                     f"{_number((sa or {}).get('nrmse'))})")
    refit = report.get("parameters_refit") or {}
    lines.append("  parameters refit: " + (", ".join(f"{k} {_number(v)}" for k, v in refit.items()) or "none"))
    added = report.get("effects_added") or []
    lines.append("  effects added: " + ("; ".join(
        f"{e['effect']}" + (f" ({e['acts_on']})" if e.get("acts_on") else "") + " "
        + ", ".join(f"{k} {_number(v)}" for k, v in (e.get("parameters") or {}).items())
        + (f" [{e['element']['type']} {e['element']['name']!r}]" if e.get("element") else "") for e in added)
        or "none"))
    val = report.get("validation") or {}
    tot = val.get("total") or {}
    if tot.get("fit_output_error") is not None:
        lines.append(f"  output error S/N (1 = noise floor): declared {_number(tot.get('declared_output_error'))}, fit "
                     f"{_number(tot.get('fit_output_error'))}, held out {_number(tot.get('held_out_output_error'))} "
                     f"({val.get('method', '')})")
    for w in val.get("made_worse_by_refit") or []:
        lines.append(f"  made worse by the refit: {w['file']} ({w['note']})")
    lines.append(f"  written to {out_dir} (report.json, model.json, predictions, plots)")
    return "\n".join(lines)


def main(argv=None) -> int:
    """The command line (see ``--help``); returns the exit status (qzs_drake.apps.cli)."""
    return run_command(_main, argv, prog=PROG)
