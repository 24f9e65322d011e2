"""Build the seed-001 quarter-car diagrams (the quarter car's RigModel through ``build_rig_diagram``)
and render them to SVG.

    python diagrams/render_quarter_car_suspension.py [OUT_DIR]     (default: diagrams/)
"""

import sys
from pathlib import Path

from qzs_drake.diagrams.quarter_car import build_hub_driven_diagram, build_quarter_car_diagram
from qzs_drake.diagrams.render import render_all
from qzs_drake.params.model_file import load_model
from qzs_drake.physics.road_profiles import BumpRoad


def main(out_dir=None):
    out = Path(out_dir) if out_dir else Path(__file__).resolve().parent
    dmax = load_model("dmax")
    # 1. quarter car on the seed's bump road, QZS oblique-spring strut (seed 001 Sec. 6)
    road = build_quarter_car_diagram(dmax, BumpRoad(0.05))
    # 2. the seed's harmonic test: wheel hub motion imposed, traditional strut
    hub = build_hub_driven_diagram(load_model("traditional"))
    return render_all({"quarter_car_dmax_bump.svg": road.diagram,
                       "quarter_car_traditional_hub_driven.svg": hub.diagram}, out)


if __name__ == "__main__":
    for path in main(sys.argv[1] if len(sys.argv) > 1 else None):
        print(path)
