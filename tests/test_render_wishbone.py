"""diagrams/render_wishbone.py (issue 19 item 2): the double wishbone drawn headless to a PNG, and the
MultibodyPlant model it shows in Meshcat puts every hardpoint where the exact linkage solution does."""

import os
import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np

from qzs_drake.params.wishbone_params import load_wishbone

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "diagrams" / "render_wishbone.py"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_the_script_runs_headless_and_writes_a_png(tmp_path):
    env = {**os.environ, "MPLBACKEND": "Agg", "DISPLAY": ""}
    res = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path)], cwd=ROOT, env=env, capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    png = tmp_path / "wishbone-seed001.png"
    assert res.stdout.strip() == str(png)
    data = png.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 20_000  # a picture, not an empty canvas
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert width > 800 and height > 400


def test_the_plant_puts_the_hardpoints_where_the_exact_linkage_does():
    """The Meshcat view draws the MultibodyPlant's bodies: at -80, 0, +80 mm every hardpoint on its
    body agrees with the minimal-coordinate solution (the lower ball joint, HP4 closing the ball
    constraint and HP5 the tie rod's length)."""
    module = runpy.run_path(str(SCRIPT))
    linkage = load_wishbone("wishbone-seed001").linkage
    for z_mm, pts in module["plant_points"]("traditional").items():
        exact = linkage.pose_at_travel(z_mm * 1e-3).points
        for name, p in pts.items():
            assert np.allclose(p, exact[name], atol=1e-9), (z_mm, name, p, exact[name])
        assert abs(pts["wheel_centre"][2] - linkage.hardpoints.wheel_centre[2] - z_mm * 1e-3) < 1e-9
