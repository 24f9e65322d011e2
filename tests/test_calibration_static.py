"""The stack's static model against force-deflection tests: the real IITB curve (a copy in
tests/data, see its README) and synthetic curves with known friction and mismatch."""

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import calibration_truth as truth
from qzs_drake.analyses.calibration.measurement import read_static_file
from qzs_drake.analyses.calibration.static_fit import fit_static, hysteresis_split
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack

DATA = Path(__file__).parent / "data" / "iitb_static_stack.csv"
# The seed's nominal stack: De 34.5, Di 22.4, t 0.5 mm, h/t 1.41, E 200 GPa (../shared/data/README.md)
NOMINAL = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200.0, 0.3, "din")


@pytest.fixture(scope="module")
def iitb_fit():
    return fit_static(read_static_file(DATA, DATA.name), DiskStack([NOMINAL, NOMINAL]), progress=None)


def test_iitb_file_is_read_with_its_direction_column():
    st = read_static_file(DATA, DATA.name)
    raw = np.genfromtxt(DATA, delimiter=",", names=True, dtype=None, encoding=None)
    assert st.force_n.tolist() == raw["force_n"].tolist()
    assert st.loading.tolist() == (raw["direction"] == "loading").tolist()


def test_iitb_split_between_loading_and_unloading_is_the_data_s_own():
    st = read_static_file(DATA, DATA.name)
    h = hysteresis_split(st.deflection_m, st.force_n, st.loading)
    # by hand from the file: 111 - 106 N at 1.0 mm, 116 - 110 N at 1.5 mm, 123 - 118 N at 2.0 mm
    by_d = dict(zip(np.round(h["deflection_m"] * 1e3, 3), h["split_n"]))
    assert by_d[1.0] == pytest.approx(5.0) and by_d[1.5] == pytest.approx(6.0) and by_d[2.0] == pytest.approx(5.0)
    assert by_d[1.0] / (111.0 + 106.0) == pytest.approx(h["w"][list(by_d).index(1.0)])


def test_iitb_fit_adds_friction_for_the_split_and_the_bottoming_stop(iitb_fit):
    fit = iitb_fit
    assert "bottoming_contact" in fit.accepted
    # the force climbs past ~2.2 mm (the data's own 123 N at 2.0 mm, 148 N at 2.27 mm, 198 N at 2.5 mm)
    assert 2.0 < fit.params_final["contact_deflection_mm"] < 2.5
    # the split (4.5-6 N at every load from 40 to 195 N) is friction: a constant force
    # F_c = split / 2, or a force-proportional one w = split / (2 F); the data's split is
    # nearly constant, and the fit must say when the two cannot be told apart
    friction = [n for n in fit.accepted if n in ("coulomb_friction", "spring_edge_friction")]
    assert len(friction) == 1
    if friction[0] == "coulomb_friction":
        assert 2.0 < fit.params_final["friction_force_n"] < 3.2
    else:
        assert 0.01 < fit.params_final["w"] < 0.035
    step = next(s for s in fit.steps if s.candidate == friction[0])
    other = ({"coulomb_friction", "spring_edge_friction"} - {friction[0]}).pop()
    assert other in step.alternatives
    if (step.alternatives[other] - step.ssr_after) / step.sigma2 < step.threshold:
        assert "do not tell them apart" in step.note
    assert fit.rms_n() < 0.35 * fit.rms_n(fit.baseline)
    # the seed tuned h/t and E: the fit re-estimates both, h/t stays near the nominal 1.41
    assert {"cone_height_mm", "youngs_modulus_gpa"} <= set(fit.accepted)
    ht = fit.final.stack.disks[0].cone_height_m / fit.final.stack.disks[0].thickness_m
    assert 1.25 < ht < 1.5
    assert 150 < fit.params_final["youngs_modulus_gpa"] < 250


def test_synthetic_static_curve_recovers_edge_friction_and_zero_offset():
    case = truth.cases()["spring_edge_friction"]
    case.static_zero_offset_mm = 0.08
    D, F = truth.static_curve(case)
    from qzs_drake.analyses.calibration.measurement import StaticTest

    n = D.size // 2
    st = StaticTest("synthetic", D * 1e-3, F, np.arange(D.size) < n)
    disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.65, 200.0)
    fit = fit_static(st, DiskStack([disk, disk]), progress=None)
    assert fit.accepted == ["spring_edge_friction"]
    assert fit.params_final["w"] == pytest.approx(case.truth.w_edge, rel=0.05)
    assert fit.params_final["zero_offset_mm"] == pytest.approx(0.08, abs=0.01)
    h = hysteresis_split(st.deflection_m, st.force_n, st.loading)
    assert np.median(h["w"]) == pytest.approx(case.truth.w_edge, rel=0.1)


def test_static_only_measurement_through_the_command_line(tmp_path):
    folder = tmp_path / "iitb"
    folder.mkdir()
    shutil.copy(DATA, folder / "static.csv")
    disk = {"outer_diameter_mm": 34.5, "inner_diameter_mm": 22.4, "thickness_mm": 0.5, "cone_height_mm": 0.705,
            "youngs_modulus_gpa": 200.0, "poisson_ratio": 0.3}
    meta = {"format": "qzs-measurement/1", "description": "IITB static test of the seed-000 stack",
            "sample_rate_hz": 2000.0, "mass_kg": 11.2, "stack": {"arrangement": "series", "springs": [disk, disk]},
            "declared_damping": {"model": "viscous", "c_n_s_per_mm": 0.05}, "runs": [],
            "static_test": {"file": "static.csv", "note": "loading then unloading"}}
    (folder / "meta.json").write_text(json.dumps(meta, indent=2))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "qzs_drake.calibrate", str(folder), "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    report = json.loads((out / "report.json").read_text())
    names = [e["effect"] for e in report["effects_added"]]
    assert "bottoming_contact" in names
    assert {"spring_edge_friction", "coulomb_friction"} & set(names)
    assert {"cone_height_mm", "youngs_modulus_gpa"} <= set(report["parameters_refit"])
    assert report["error_before"]["waveform_nrmse"] is None and report["runs"] == []
    st = report["static_test"]
    assert st["rms_residual_final_n"] < st["rms_residual_declared_n"]
    assert len(st["largest_residuals"]) == 3 and math.isfinite(st["largest_residuals"][0]["residual_n"])
    assert (out / "static.png").stat().st_size > 10_000


def test_synthetic_static_curve_of_a_hardening_spring_declared_linear_is_nonlinear_stiffness():
    """The truth: k D + k3 D^3 (k 1.19 N/mm, k3 0.01 N/mm^3), loading then unloading, no
    friction; declared: the linear k.  The static fit must add nonlinear_stiffness with k3
    within 5 %, and no friction (the two branches coincide)."""
    from qzs_drake.analyses.calibration.measurement import StaticTest, motion_direction

    case = truth._linear_case("hardening", {"k3_n_per_mm3": 0.01})
    case.static_noise_n = 0.01
    D, F = truth.static_curve(case, n_points=60)
    st = StaticTest("synthetic", D * 1e-3, F, motion_direction(D * 1e-3) > 0, "", motion_direction(D * 1e-3))
    fit = fit_static(st, None, progress=None, linear_stiffness_n_per_m=truth.LINEAR_K * 1e3)
    assert "nonlinear_stiffness" in fit.accepted
    assert not {"coulomb_friction", "spring_edge_friction", "backlash"} & set(fit.accepted)
    assert fit.params_final["k3_n_per_mm3"] == pytest.approx(0.01, rel=0.05)
    assert fit.error()["rms_residual_n"] < 0.1 * fit.error(fit.baseline)["rms_residual_n"]


def test_synthetic_backlash_loop_is_coulomb_friction_with_backlash():
    """A friction device written here from its description (not the code under test): a
    slider of 500 N reached through a 2 mm gap with 1000 N/mm contacts, driven through two
    triangle cycles of +-10 mm; no spring (declared k 1 N/mm)."""
    from qzs_drake.analyses.calibration.measurement import StaticTest, motion_direction

    x = np.concatenate([np.linspace(-10, 10, 200), np.linspace(10, -10, 200), np.linspace(-10, 10, 200),
                        np.linspace(10, -10, 200)])
    Fc, half_gap, k = 500.0, 1.0, 1000.0
    p, force = x[0] + half_gap + Fc / k, []  # start just reversed: in slip downwards
    for xi in x:
        u = xi - p
        f = k * (u - half_gap) if u > half_gap else (k * (u + half_gap) if u < -half_gap else 0.0)
        if f > Fc:
            p, f = xi - half_gap - Fc / k, Fc
        elif f < -Fc:
            p, f = xi + half_gap + Fc / k, -Fc
        force.append(f)
    F = np.array(force) + np.random.default_rng(3).normal(0, 5.0, x.size)
    direction = motion_direction(x * 1e-3)
    st = StaticTest("synthetic", x * 1e-3, F, direction > 0, "", direction)
    fit = fit_static(st, None, progress=None, linear_stiffness_n_per_m=1e3)
    assert fit.accepted[:2] == ["coulomb_friction", "backlash"]
    assert fit.params_final["friction_force_n"] == pytest.approx(Fc, rel=0.03)
    assert fit.params_final["backlash_mm"] == pytest.approx(2.0, rel=0.1)
    assert fit.params_final["engagement_stiffness_n_per_mm"] == pytest.approx(k, rel=0.2)
