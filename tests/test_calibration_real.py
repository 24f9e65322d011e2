"""The calibration loop on real records from rigs nobody in this project built (copies in
tests/data/real, see tests/data/README.md; provenance and licence beside each copy).

friction_damper_static: a band-brake friction damper driven by a hydraulic actuator, a
static-only measurement (runs: []).  Its PROVENANCE.md gives, from the raw records: the
loading and unloading branches split by about 2 x 9.3 kN (half-split 9.1-9.7 kN at 30 lb
band tension, independent of rate), a constant friction force halves the linear fit's
residual (7.7 -> 3.9 kN), and a dead band of about 8-10 mm after each reversal (backlash).
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from qzs_drake.analyses.calibration import calibrate

REAL = Path(__file__).parent / "data" / "real"


@pytest.fixture(scope="module")
def friction_damper(tmp_path_factory):
    out = tmp_path_factory.mktemp("fd") / "out"
    return calibrate(REAL / "friction_damper_static", out, progress=None).report, out


def test_friction_damper_is_coulomb_friction_of_the_size_its_provenance_gives(friction_damper):
    report, _ = friction_damper
    effects = {e["effect"]: e for e in report["effects_added"]}
    assert "coulomb_friction" in effects
    force = effects["coulomb_friction"]["parameters"]["force_n"]
    assert 8.0e3 < force < 11.0e3  # PROVENANCE: half-split 9.1-9.7 kN at the rates of this band tension
    # constant, not force-proportional, friction
    assert "spring_edge_friction" not in effects
    before, after = report["static_error_before"], report["static_error_after"]
    # PROVENANCE: the declared line leaves 7.7 kN rms
    assert before["rms_residual_n"] == pytest.approx(7.7e3, rel=0.02)
    assert after["rms_residual_n"] <= 0.5 * before["rms_residual_n"]
    assert report["runs"] == [] and report["error_before"]["waveform_nrmse"] is None


def test_friction_damper_backlash_dead_band_is_found(friction_damper):
    report, _ = friction_damper
    effects = {e["effect"]: e for e in report["effects_added"]}
    assert "backlash" in effects
    p = effects["backlash"]["parameters"]
    # the dead band seen after a reversal: the gap plus the two ramps F_c / k_e either side;
    # PROVENANCE reads about 8-10 mm off the loops
    band = p["backlash_mm"] + 2.0 * effects["coulomb_friction"]["parameters"]["force_n"] / p[
        "engagement_stiffness_n_per_mm"]
    assert 5.0 < band < 11.0


def test_static_predictions_are_written_and_recompute_the_errors(friction_damper):
    report, out = friction_damper
    measured = np.loadtxt(REAL / "friction_damper_static" / "static.csv", delimiter=",", skiprows=1)
    for folder, key in ((out, "static_error_after"), (out / "before", "static_error_before")):
        assert (folder / "static.csv").read_text().splitlines()[0] == "deflection_mm,force_n"
        pred = np.loadtxt(folder / "static.csv", delimiter=",", skiprows=1)
        assert np.allclose(pred[:, 0], measured[:, 0], atol=1e-9)
        r = pred[:, 1] - measured[:, 1]
        rms = math.sqrt(np.mean(r ** 2))
        ac = math.sqrt(np.mean((measured[:, 1] - measured[:, 1].mean()) ** 2))
        assert report[key]["rms_residual_n"] == pytest.approx(rms, rel=1e-9)
        assert report[key]["nrmse"] == pytest.approx(rms / ac, rel=1e-9)
    assert json.loads((out / "report.json").read_text())["format"] == "qzs-calibration-report/1"


# ---------------------------------------------------------------- QZS linkage isolator
# A linkage-type QZS isolator on a shaker (MIT, Wang 2026), a trimmed copy (4 runs, 0.8 s
# each; tests/data/README.md).  No answer key (PROVENANCE: "treat as a robustness case"):
# the declared model (a light-damped 3 Hz linear isolator) predicts ~27 dB too little
# transmission; 50 Hz mains hum carries about half of the mass channel's variance; a
# second mode near 30 Hz; the static test (loading only) is a QZS curve, not a line.

@pytest.fixture(scope="module")
def qzs_linkage(tmp_path_factory):
    out = tmp_path_factory.mktemp("qzs") / "out"
    # accuracy 1e-6 (not the default 1e-8): this case tests robustness and honesty, not digits
    return calibrate(REAL / "qzs_linkage_isolator", out, progress=None, plots=False, jobs=2, accuracy=1e-6).report


@pytest.mark.slow
def test_qzs_linkage_hum_is_measurement_noise_and_the_floor_is_not_fooled(qzs_linkage):
    report = qzs_linkage
    noise = report["noise_floor"]
    assert noise["mains_hz"] == 50.0
    # PROVENANCE: 50 Hz hum in both channels, strong; the floor the loop stops on is the broadband part
    assert noise["mean_variance_shares_mass"]["mains"] > 0.3
    assert noise["broadband_waveform_nrmse"] < 0.2 < noise["waveform_nrmse"]
    assert report["error_after"]["transmissibility_error_db"] < 0.3 * report["error_before"]["transmissibility_error_db"]


@pytest.mark.slow
def test_qzs_linkage_delay_only_with_its_cross_run_signature_and_the_unexplained_is_named(qzs_linkage):
    report = qzs_linkage
    for e in report["effects_added"]:
        if e["effect"] == "sensor_delay":
            assert 0.0 <= e["parameters"]["delay_ms"] <= 5.0
            assert "2 pi f tau across" in e["evidence"]
    for d in report["effects_not_added"]:
        if d.get("candidate") == "sensor_delay" and d.get("tested_in_simulation"):
            assert d["parameters"]["delay_ms"] >= 0.0
    text = " ".join(report["unexplained"])
    assert "resonance" in text and "30 Hz" in text  # the second mode near 30 Hz
    assert "not the declared linear spring" in text  # the QZS linkage is not linear
    static = {e["effect"]: e for e in report["effects_added"] if e.get("source") == "static test"}
    assert "nonlinear_stiffness" in static and "coulomb_friction" not in static  # loading only: no friction
