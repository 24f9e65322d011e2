"""Build the seed-000 disk-stack isolator diagrams and render them to SVG.

    python diagrams/render_disk_stack_isolator.py [OUT_DIR]     (default: diagrams/)

Both are ``qzs_drake.diagrams.rig.build_rig_diagram`` of the seed-000 model: one force system
for every element (``element_forces``), one plant for the bodies (``bodies``), the sine source.
"""

import sys
from pathlib import Path

from qzs_drake.diagrams.render import render_all
from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.elements.registry import make_element
from qzs_drake.params.model_file import load_model
from qzs_drake.systems.base_excitation import SineBaseExcitation


def main(out_dir=None):
    out = Path(out_dir) if out_dir else Path(__file__).resolve().parent
    model = load_model("seed-000")
    # 1. the seed's forced case: commanded sine, viscous damping (seed 000, Fig. 8)
    viscous = build_rig_diagram(model, source=SineBaseExcitation(0.05e-3, 7.0))
    viscous.diagram.set_name("disk_stack_viscous")
    # 2. the mixed damping model the seed proposes (viscous + Coulomb), plus friction inside the disks
    # (DIN EN 16984 edge friction on the stack's force)
    mixed_model = (load_model("seed-000", c_n_s_per_m=200.0)
                   .with_element(make_element("coulomb", "friction", ("mass", "base"), friction_force_n=0.5,
                                              velocity_scale_m_s=1e-3))
                   .with_element(make_element("edge_friction", "edge_friction", ("mass", "base"),
                                              friction_coefficient=0.03, velocity_scale_m_s=1e-3, spring="stack")))
    mixed = build_rig_diagram(mixed_model, source=SineBaseExcitation(0.25e-3, 10.0))
    mixed.diagram.set_name("disk_stack_mixed_damping")
    return render_all({"disk_stack_viscous.svg": viscous.diagram,
                       "disk_stack_mixed_damping.svg": mixed.diagram}, out)


if __name__ == "__main__":
    for path in main(sys.argv[1] if len(sys.argv) > 1 else None):
        print(path)
