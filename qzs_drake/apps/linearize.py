"""``python -m qzs_drake.linearize MODEL [--mass-kg M] [--json PATH|-] [-q]``

Static equilibrium, Drake ``Linearize`` and the natural frequencies and damping ratios of
a rig.  MODEL is a shipped model (``seed-000``, ...) or a model file of any schema
(qzs-model/1, qzs-disk-stack/1, qzs-quarter-car/1, qzs-calibrated-model/1); every element
of it is linearised (``qzs_drake.analyses.linearization``).  A one-body isolator on a disk
stack keeps the isolator's signal names in ``A``..``outputs``; ``full_state_space`` has
every body, sensor and element of any model.  ``--json PATH`` writes the report as a
``qzs-linearize/1`` document (``qzs_drake/schemas/linearize-result.schema.json``: ``format``, the
``model`` block every command's document has, and the report's keys); ``--json -`` prints it.

MODEL may also be a double-wishbone linkage (``wishbone-seed001`` or any ``qzs-wishbone/1`` file,
issue 19): then the command prints its kinematic curves against wheel travel from the design
position (bump +): motion ratio MR = ds/dz, dMR/dz, strut length, camber, toe and track change
(``qzs_drake.physics.double_wishbone.DoubleWishbone.curves``, exact in minimal coordinates), over
``--travel-mm REBOUND BUMP`` (default -80 80, seed 001's stroke) every ``--step-mm`` (default 10);
``--json`` writes them as a ``qzs-kinematics/1`` document (``kinematics-result.schema.json``).
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from qzs_drake.analyses.documents import model_block
from qzs_drake.analyses.linearization import has_isolator_view, linearize, linearize_disk_stack
from qzs_drake.apps.cli import (add_common_flags, add_output_flags, finite_float, probe_output_flags, run_command,
                                write_json_flag)
from qzs_drake.apps.disk_stack_options import add_model_flags, load_model
from qzs_drake.errors import InputError
from qzs_drake.params.model_file import resolve_model_file
from qzs_drake.params.wishbone_params import is_wishbone_file, load_wishbone, resolve_wishbone_file
from qzs_drake.physics.double_wishbone import LinkageError

PROG = "python -m qzs_drake.linearize"
FORMAT = "qzs-linearize/1"  # linearize-result.schema.json
KINEMATICS_FORMAT = "qzs-kinematics/1"  # kinematics-result.schema.json
#: the kinematic curves' columns: (row key, header, format)
KINEMATIC_COLUMNS = (("wheel_travel_mm", "travel mm", "{:9.1f}"), ("motion_ratio", "MR", "{:8.5f}"),
                     ("motion_ratio_slope_per_m", "dMR/dz 1/m", "{:10.4f}"),
                     ("strut_length_mm", "strut mm", "{:9.3f}"), ("strut_compression_mm", "strut s mm", "{:10.3f}"),
                     ("camber_deg", "camber deg", "{:10.3f}"), ("toe_deg", "toe deg", "{:8.4f}"),
                     ("track_change_mm", "track mm", "{:9.3f}"))


def build_parser():
    p = argparse.ArgumentParser(prog=PROG, description=__doc__,
                                epilog="example: python -m qzs_drake.linearize seed-000 --mass-kg 10.7 --json -\n"
                                       "exit status: 0 done, 2 bad input, 3 the computation failed, 130 interrupted",
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("params", help="shipped model (e.g. seed-000) or path to a model .json file (any schema)")
    add_model_flags(p, group_title=None)
    k = p.add_argument_group("a linkage (qzs-wishbone/1): its kinematic curves")
    k.add_argument("--travel-mm", nargs=2, type=finite_float(low=-1e3, high=1e3), metavar=("REBOUND", "BUMP"),
                   help="wheel travel from the design position, mm (default -80 80)")
    k.add_argument("--step-mm", type=finite_float(low=0.0, high=1e3), help="spacing of the rows, mm (default 10)")
    add_output_flags(p, json_what="the report (qzs-linearize/1; qzs-kinematics/1 for a linkage)",
                     quiet_help="no report text")
    add_common_flags(p)
    return p


def kinematic_curves(args):
    """The linkage's curves (``KinematicCurves``) over ``args.travel_mm`` every ``args.step_mm``."""
    for flag in ("mass_kg", "c_n_s_per_mm", "mu"):
        if getattr(args, flag, None) is not None:
            raise InputError(f"--{flag.replace('_', '-')}: {args.params!r} is a linkage (qzs-wishbone/1), not a model")
    lo, hi = args.travel_mm if args.travel_mm else (-80.0, 80.0)
    step = args.step_mm if args.step_mm is not None else 10.0
    if not lo < hi:
        raise InputError(f"--travel-mm: rebound {lo:g} mm must be below bump {hi:g} mm")
    if (hi - lo) / step > 10000:
        raise InputError(f"--step-mm: {step:g} mm gives more than 10000 rows over {lo:g}..{hi:g} mm")
    link = load_wishbone(args.params)
    n = int(math.floor((hi - lo) / step + 1e-9)) + 1
    travel_mm = lo + step * np.arange(n)
    try:
        return link, link.linkage.curves(travel_mm * 1e-3)
    except LinkageError as exc:
        raise InputError(f"--travel-mm: {exc}") from None


def _kinematics_main(args):
    link, curves = kinematic_curves(args)
    probe_output_flags(args, [resolve_wishbone_file(args.params)])
    rows = curves.rows()
    if args.json:
        write_json_flag(args, {"format": KINEMATICS_FORMAT,
                               "linkage": {"name": link.name, "source": link.source_path,
                                           "design_motion_ratio": link.design_motion_ratio},
                               "rows": rows}, indent=2)
        return 0
    if args.quiet:
        return 0
    print(f"{link.name}: kinematic curves against wheel travel from the design position (bump +), "
          f"MR = ds/dz {link.design_motion_ratio:.5f} at design")
    print("  " + " ".join(f"{h:>{len(f.format(0.0))}}" for _, h, f in KINEMATIC_COLUMNS))
    for r in rows:
        print("  " + " ".join(f.format(r[key]) for key, _, f in KINEMATIC_COLUMNS))
    return 0


def _main(argv):
    args = build_parser().parse_args(argv)
    if is_wishbone_file(args.params):
        return _kinematics_main(args)
    if args.travel_mm is not None or args.step_mm is not None:
        raise InputError(f"--travel-mm / --step-mm: only for a linkage (qzs-wishbone/1); {args.params!r} is a model")
    model, equilibrium = load_model(args, args.params)
    probe_output_flags(args, [resolve_model_file(args.params)])
    if has_isolator_view(model):
        report = linearize_disk_stack(model, which=equilibrium)
    else:
        report = linearize(model, equilibrium)
    if args.json:  # the document instead of the text
        write_json_flag(args, document(report, model, args.params), indent=2)
        return 0
    if args.quiet:
        return 0
    print(f"{report.parameter_set}: m = {report.mass_kg:g} kg"
          + (f" ({', '.join(report.bodies)}: {', '.join(f'{m:g}' for m in model.masses_kg)} kg)"
             if len(report.bodies) > 1 else ""))
    if report.support_element:
        disks = (f" (disks {', '.join(f'{s:.4f}' for s in report.disk_deflections_mm)} mm)"
                 if report.disk_deflections_mm else "")
        print(f"  equilibrium deflection ({report.support_element}) {report.equilibrium_deflection_mm:10.4f} mm{disks}")
        print(f"  support force                 {report.stack_force_n:10.3f} N")
    for body, x in report.positions_mm.items():
        print(f"  {body} position {x:10.4f} mm")
    print(f"  tangent stiffness (Linearize) {report.tangent_stiffness_n_per_mm:10.4f} N/mm "
          f"(statics {report.static_stiffness_n_per_mm:.4f})")
    print(f"  damping (Linearize)           {report.damping_n_s_per_mm:10.4f} N s/mm")
    for i, mode in enumerate(report.modes):
        print(f"  mode {i + 1}: f = {mode['frequency_hz']:.4f} Hz, zeta = {mode['damping_ratio']:.4f}")
    for other in report.other_equilibria:
        print(f"  other equilibrium: {other['deflection_mm']:.4f} mm, k {other['tangent_stiffness_n_per_mm']:.3f} N/mm "
              f"({other['classification']})")
    for note in report.notes:
        print(f"  note: {note}")
    return 0


def document(report, model, given: str) -> dict:
    """The ``qzs-linearize/1`` document: ``format``, the ``model`` block
    (:func:`qzs_drake.analyses.documents.model_block`) and the report's keys (``to_dict``)."""
    return {"format": FORMAT, "model": model_block(model, given), **report.to_dict()}


def main(argv=None) -> int:
    """The command line (see ``--help``); returns the exit status (qzs_drake.apps.cli)."""
    return run_command(_main, argv, prog=PROG)


if __name__ == "__main__":
    sys.exit(main())
