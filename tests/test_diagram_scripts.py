"""The render scripts in diagrams/ (render_<name>.py) build every diagram with the builders of
qzs_drake.diagrams and render it to SVG (needs Graphviz dot); render_wishbone.py draws the linkage to a PNG."""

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
        if Path(p).suffix == ".png":  # a picture drawn with matplotlib (render_wishbone.py: the linkage)
            assert Path(p).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
            continue
        text = Path(p).read_text()
        assert text.lstrip().startswith("<?xml") and "<svg" in text
        assert "disk_stack" in text or "quarter_car" in text or "suspension" in text


def test_system_names_are_readable():
    # One force system for every element (the damper systems are gone: elements are named in it)
    from qzs_drake.diagrams.rig import build_rig_diagram
    from qzs_drake.elements.registry import make_element
    from qzs_drake.params.model_file import load_model

    model = (load_model("seed-000", c_n_s_per_m=10.0)
             .with_element(make_element("viscous", "damper_2", ("mass", "base"), c_n_s_per_m=5.0))
             .with_element(make_element("edge_friction", "spring_edge_friction", ("mass", "base"),
                                        friction_coefficient=0.02, spring="stack")))
    built = build_rig_diagram(model, log_signals=("body_accelerations",))
    names = {s.get_name() for s in built.diagram.GetSystems()}
    assert {"excitation_source", "bodies", "element_forces", "log_body_accelerations"} <= names
    assert built.diagram.get_name() == "rig_seed-000"
    assert [e.name for e in built.forces.elements] == ["stack", "damper", "damper_2", "spring_edge_friction"]
