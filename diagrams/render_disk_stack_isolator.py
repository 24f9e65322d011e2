"""Build the seed-000 disk-stack isolator diagrams and render them to SVG.

    python diagrams/render_disk_stack_isolator.py [OUT_DIR]     (default: diagrams/)
"""

import sys
from pathlib import Path

from qzs_drake.diagrams.disk_stack import build_disk_stack_diagram
from qzs_drake.diagrams.render import render_all
from qzs_drake.params.disk_stack_params import load_disk_stack_parameters
from qzs_drake.systems.base_excitation import SineBaseExcitation
from qzs_drake.systems.dampers import SpringEdgeFriction, ViscousCoulombDamper


def main(out_dir=None):
    out = Path(out_dir) if out_dir else Path(__file__).resolve().parent
    params = load_disk_stack_parameters("seed-000")
    # 1. the seed's forced case: commanded sine, viscous damping (seed 000, Fig. 8)
    viscous = build_disk_stack_diagram(params, source=SineBaseExcitation(0.05e-3, 7.0))
    # 2. the mixed damping model the seed proposes, plus friction inside the disks
    mixed = build_disk_stack_diagram(
        params, source=SineBaseExcitation(0.25e-3, 10.0),
        dampers=[ViscousCoulombDamper(200.0, 0.5, 1e-3), SpringEdgeFriction(0.03, 1e-3)])
    return render_all({"disk_stack_viscous.svg": viscous.diagram,
                       "disk_stack_mixed_damping.svg": mixed.diagram}, out)


if __name__ == "__main__":
    for path in main(sys.argv[1] if len(sys.argv) > 1 else None):
        print(path)
