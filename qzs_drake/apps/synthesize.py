"""``python -m qzs_drake.synthesize CONFIG.json --out DIR [--overwrite] [--quiet]``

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


def build_parser():
    p = argparse.ArgumentParser(prog="python -m qzs_drake.synthesize", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", help="JSON configuration (model, effects, runs, sensors, hum, shaker, ...)")
    p.add_argument("--out", required=True, help="measurement folder to write (must be absent or empty)")
    p.add_argument("--overwrite", action="store_true", help="replace a non-empty output folder")
    p.add_argument("--quiet", action="store_true", help="no progress messages")
    return p


def main(argv=None):
    from qzs_drake.analyses.synthetic import load_config, write_synthetic_measurement
    from qzs_drake.errors import QzsError

    args = build_parser().parse_args(argv)
    progress = None if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    try:
        result = write_synthetic_measurement(load_config(args.config), args.out, overwrite=args.overwrite,
                                             progress=progress)
    except QzsError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    print(f"wrote {result.folder}: {len(result.runs)} run(s)"
          f"{', static test' if result.static is not None else ''}; truth in {result.folder / 'truth.json'}")
    return 0
