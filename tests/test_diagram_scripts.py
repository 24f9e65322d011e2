"""The render scripts in diagrams/ (render_<name>.py) build every diagram with the builders of
qzs_drake.diagrams and render it to SVG (needs Graphviz dot)."""

import runpy
import shutil
from pathlib import Path

import pytest

DIAGRAMS_DIR = Path(__file__).resolve().parents[1] / "diagrams"
SCRIPTS = sorted(DIAGRAMS_DIR.glob("render_*.py"))


def test_every_script_in_diagrams_is_a_render_script():
    """The names say which is which: diagrams/ renders, qzs_drake/diagrams builds."""
    assert SCRIPTS and sorted(DIAGRAMS_DIR.glob("*.py")) == SCRIPTS
    assert "render" in (DIAGRAMS_DIR / "README.md").read_text()
    import qzs_drake.diagrams

    assert "builders" in qzs_drake.diagrams.__doc__


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' is not installed (apt-get install graphviz)")
@pytest.mark.parametrize("script", SCRIPTS, ids=[p.name for p in SCRIPTS])
def test_diagram_script_renders_svg(script, tmp_path):
    module = runpy.run_path(str(script))
    paths = module["main"](tmp_path)
    assert paths
    for p in paths:
        text = Path(p).read_text()
        assert text.lstrip().startswith("<?xml") and "<svg" in text
        assert "disk_stack" in text or "quarter_car" in text or "suspension" in text


def test_system_names_are_readable():
    from qzs_drake.diagrams.disk_stack import build_disk_stack_diagram
    from qzs_drake.params.disk_stack_params import load_disk_stack_parameters
    from qzs_drake.systems.dampers import SpringEdgeFriction, ViscousDamper

    built = build_disk_stack_diagram(load_disk_stack_parameters("seed-000"),
                                     dampers=[ViscousDamper(10.0), ViscousDamper(5.0), SpringEdgeFriction(0.02)])
    names = {s.get_name() for s in built.diagram.GetSystems()}
    assert {"base_excitation", "disk_stack", "viscous_damper", "viscous_damper_2",
            "spring_edge_friction", "damping_sum", "log_mass_acceleration"} <= names
