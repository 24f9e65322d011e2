"""``python -m qzs_drake.linearize MODEL [--mass-kg M] [--json PATH|-] [-q]``

Static equilibrium, Drake ``Linearize`` and the natural frequencies and damping ratios of
a rig.  MODEL is a shipped model (``seed-000``, ...) or a model file of any schema
(qzs-model/1, qzs-disk-stack/1, qzs-quarter-car/1, qzs-calibrated-model/1); every element
of it is linearised (``qzs_drake.analyses.linearization``).  A one-body isolator on a disk
stack keeps the isolator's signal names in ``A``..``outputs``; ``full_state_space`` has
every body, sensor and element of any model.  ``--json PATH`` writes the report as a
``qzs-linearize/1`` document (``qzs_drake/schemas/linearize-result.schema.json``: ``format``, the
``model`` block every command's document has, and the report's keys); ``--json -`` prints it.
"""

from __future__ import annotations

import argparse
import sys

from qzs_drake.analyses.documents import model_block
from qzs_drake.analyses.linearization import has_isolator_view, linearize, linearize_disk_stack
from qzs_drake.apps.cli import add_common_flags, add_output_flags, probe_output_flags, run_command, write_json_flag
from qzs_drake.apps.disk_stack_options import add_model_flags, load_model
from qzs_drake.params.model_file import resolve_model_file

PROG = "python -m qzs_drake.linearize"
FORMAT = "qzs-linearize/1"  # linearize-result.schema.json


def build_parser():
    p = argparse.ArgumentParser(prog=PROG, description=__doc__,
                                epilog="example: python -m qzs_drake.linearize seed-000 --mass-kg 10.7 --json -\n"
                                       "exit status: 0 done, 2 bad input, 3 the computation failed, 130 interrupted",
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("params", help="shipped model (e.g. seed-000) or path to a model .json file (any schema)")
    add_model_flags(p, group_title=None)
    add_output_flags(p, json_what="the report (qzs-linearize/1)", quiet_help="no report text")
    add_common_flags(p)
    return p


def _main(argv):
    args = build_parser().parse_args(argv)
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
