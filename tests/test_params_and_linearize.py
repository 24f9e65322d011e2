"""Parameter files (strict, errors name the culprit) and the linearize app."""

import json
import subprocess
import sys

import pytest

from qzs_drake.analyses.linearization import linearize_disk_stack
from qzs_drake.apps.linearize import main as linearize_main
from qzs_drake.params.loading import ParameterError, PARAMS_DIR
from qzs_drake.params.model_file import load_model


def _write(tmp_path, mutate):
    data = json.loads((PARAMS_DIR / "seed-000.json").read_text())
    mutate(data)
    path = tmp_path / "my.json"
    path.write_text(json.dumps(data, indent=1))
    return path


def test_shipped_set_loads_with_the_digest_geometry():
    p = load_model("seed-000")
    assert p.mass_kg == 10.7
    assert [d.height_to_thickness for d in p.stack.disks] == pytest.approx([1.41, 1.41])
    assert p.stack.disks[0].force_form == "seed"
    assert p.element("damper").p["c_n_s_per_m"] == pytest.approx(50.0)  # 0.05 N s/mm


@pytest.mark.parametrize("mutate,match", [
    (lambda d: d.update(colour="red"), r"unknown key\(s\) \['colour'\]"),
    (lambda d: d["stack"]["springs"][1].update(spring_rate=3), r"springs\[1\]: unknown key"),
    (lambda d: d.update(mass_kg=0), r"mass_kg: must be > 0"),
    (lambda d: d.update(mass_kg=-2.0), r"mass_kg: must be > 0"),
    (lambda d: d["stack"]["springs"][0].update(thickness_mm=0), r"springs\[0\]\.thickness_mm: must be > 0"),
    (lambda d: d["stack"]["springs"][0].update(youngs_modulus_gpa=-200), r"youngs_modulus_gpa: must be > 0"),
    (lambda d: d["stack"]["springs"][0].update(inner_diameter_mm=40.0),
     r"outer_diameter_mm .* must exceed inner_diameter_mm"),
    (lambda d: d.update(force_form="dinn"), r"force_form"),
    (lambda d: d["damping"].update(model="magic"), r"damping\.model"),
])
def test_bad_parameter_files_name_the_culprit(tmp_path, mutate, match):
    path = _write(tmp_path, mutate)
    with pytest.raises(ParameterError, match=match) as info:
        load_model(path)
    assert str(path) in str(info.value)


def test_invalid_json_names_line_and_column(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{\n  "schema": "qzs-disk-stack/1",\n  "mass_kg": 10.7,,\n}')
    with pytest.raises(ParameterError, match=r"broken.json: line 3, column"):
        load_model(path)


def test_unknown_set_lists_the_known_ones():
    with pytest.raises(ParameterError, match=r"seed-000"):
        load_model("seed-999")


def test_load_beyond_capacity_is_a_clear_error():
    from qzs_drake.physics.disk_stack import NoEquilibriumError
    with pytest.raises(NoEquilibriumError, match=r"load 196\.2 N.*carries at most"):
        linearize_disk_stack(load_model("seed-000", mass_kg=20.0))


def test_linearize_app_json_matches_seed(capsys):
    assert linearize_main(["seed-000", "--mass-kg", "10.7", "--json", "-"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["tangent_stiffness_n_per_mm"] == pytest.approx(24.5, rel=0.01)
    assert report["equilibrium_deflection_mm"] == pytest.approx(0.956, abs=2e-3)
    assert report["modes"][0]["frequency_hz"] == pytest.approx(7.62, rel=0.01)
    # c = 0.05 N s/mm: zeta = c / (2 sqrt(k m))
    zeta = 50.0 / (2 * (24.53e3 * 10.7) ** 0.5)
    assert report["modes"][0]["damping_ratio"] == pytest.approx(zeta, rel=1e-3)


def test_linearize_app_qzs_side_has_the_lower_frequency(capsys):
    linearize_main(["seed-000", "--mass-kg", "11.1", "--json", "-"])
    f_qzs = json.loads(capsys.readouterr().out)["modes"][0]["frequency_hz"]
    assert f_qzs == pytest.approx(1.26, rel=0.02)  # digest table


def test_linearize_runs_as_a_module_and_refuses_bad_mass():
    out = subprocess.run([sys.executable, "-m", "qzs_drake.linearize", "seed-000", "--mass-kg", "-1"],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert "--mass-kg" in out.stderr and "Traceback" not in out.stderr
