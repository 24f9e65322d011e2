"""``python -m qzs_drake.linearize PARAMS [--mass-kg M] [--json]``

Static equilibrium, Drake ``Linearize`` and the natural frequencies and damping ratios
of a disk-stack isolator.  PARAMS is a shipped set (``seed-000``) or a JSON file of
schema qzs-disk-stack/1.
"""

from __future__ import annotations

import argparse
import json
import sys

from qzs_drake.params.loading import ParameterError


def build_parser():
    p = argparse.ArgumentParser(prog="python -m qzs_drake.linearize", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("params", help="shipped parameter set (e.g. seed-000) or path to a .json file")
    p.add_argument("--mass-kg", type=float, help="override the suspended mass (kg)")
    p.add_argument("--c-n-s-per-mm", type=float, help="override the viscous damping (N s/mm)")
    p.add_argument("--mu", type=float, help="override the Coulomb coefficient (friction force = mu m g)")
    p.add_argument("--equilibrium", default="lowest",
                   help="which stable equilibrium when there are several: lowest, highest or an index")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    return p


def main(argv=None):
    from qzs_drake.analyses.linearization import linearize_disk_stack
    from qzs_drake.params.disk_stack_params import load_disk_stack_parameters

    args = build_parser().parse_args(argv)
    try:
        params = load_disk_stack_parameters(
            args.params, mass_kg=args.mass_kg,
            c_n_s_per_m=None if args.c_n_s_per_mm is None else args.c_n_s_per_mm * 1e3, mu=args.mu)
        report = linearize_disk_stack(params, which=args.equilibrium)
    except ParameterError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
        return 0
    print(f"{report.parameter_set}: m = {report.mass_kg:g} kg")
    print(f"  equilibrium stack deflection  {report.equilibrium_deflection_mm:10.4f} mm "
          f"(disks {', '.join(f'{s:.4f}' for s in report.disk_deflections_mm)} mm)")
    print(f"  stack force                   {report.stack_force_n:10.3f} N")
    print(f"  tangent stiffness (Linearize) {report.tangent_stiffness_n_per_mm:10.4f} N/mm "
          f"(statics {report.static_stiffness_n_per_mm:.4f})")
    print(f"  damping (Linearize)           {report.damping_n_s_per_mm:10.4f} N s/mm")
    for i, mode in enumerate(report.modes):
        print(f"  mode {i + 1}: f = {mode['frequency_hz']:.4f} Hz, zeta = {mode['damping_ratio']:.4f}")
    for other in report.other_equilibria:
        print(f"  other equilibrium: {other['deflection_mm']:.4f} mm, k {other['tangent_stiffness_n_per_mm']:.3f} N/mm "
              f"({other['classification']})")
    return 0
