"""``python -m qzs_drake.synthesize CONFIG.json --out DIR [--overwrite] [--json PATH|-] [--quiet]``

Write a synthetic qzs-measurement/1 folder (meta.json with the DECLARED model, one CSV per
run, static.csv if configured, and truth.json with what the data really hold) from a JSON
configuration (qzs_drake.analyses.synthetic.config).  It simulates with the project's own
Drake diagrams, so it is data of known content for testing a pipeline, not an independent
truth.  Progress goes to stderr.  Exit status: 0 written, 2 bad configuration or output
folder (nothing written), 3 a simulation failed (nothing written).

example:
  python -m qzs_drake.synthesize my-config.json --out my-synthetic-rig
"""

from __future__ import annotations

import argparse
import sys

from qzs_drake.analyses.documents import model_block
from qzs_drake.apps.cli import add_common_flags, add_output_flags, probe_output_flags, run_command, write_json_flag

FORMAT = "qzs-synthesize/1"  # synthesize-result.schema.json


def build_parser():
    p = argparse.ArgumentParser(prog="python -m qzs_drake.synthesize", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", help="JSON configuration (model, effects, runs, sensors, hum, shaker, ...)")
    p.add_argument("--out", required=True, help="measurement folder to write (must be absent or empty)")
    p.add_argument("--overwrite", action="store_true", help="replace a non-empty output folder")
    add_output_flags(p, json_what="what was written (qzs-synthesize/1: the declared model, folder, runs, static "
                                   "test, truth file)", quiet_help="no progress messages, no summary")
    add_common_flags(p)
    return p


def _main(argv) -> int:
    from qzs_drake.analyses.synthetic import load_config, write_synthetic_measurement

    args = build_parser().parse_args(argv)
    probe_output_flags(args, inputs=[args.config])
    progress = None if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    result = write_synthetic_measurement(load_config(args.config), args.out, overwrite=args.overwrite,
                                         progress=progress)
    write_json_flag(args, {"format": FORMAT, "model": model_block(result.config.declared.model, args.config),
                           "folder": str(result.folder),
                           "runs": [{"file": r.file, "frequency_hz": r.frequency_hz} for r in result.runs],
                           "static_test": result.static is not None, "truth": str(result.folder / "truth.json")})
    if args.json == "-" or args.quiet:
        return 0
    print(f"wrote {result.folder}: {len(result.runs)} run(s)"
          f"{', static test' if result.static is not None else ''}; truth in {result.folder / 'truth.json'}")
    return 0


def main(argv=None) -> int:
    return run_command(_main, argv, prog="python -m qzs_drake.synthesize")
