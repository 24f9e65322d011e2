"""Issue 7's effects and records on the independent truth simulator (tests/calibration_truth.py):
friction between the mass and the ground driven below resonance, a wrong sensor gain, mains
hum with drift on both channels, a single-run measurement, and an undeclared mass at a
quasi-zero-stiffness operating point.

Tolerances (relative to the truth's value): absolute friction force 10 %, gain 1 %, Coulomb
mu 10 %; waveform NRMSE after <= 1.25 x the NRMSE of the truth's own noise-free model
against the record (the floor a perfect model reaches on the raw signal, hum included).
"""

import math

import pytest

import calibration_truth as truth
from qzs_drake.analyses.calibration import calibrate

CASES = truth.effect_cases()
_RESULTS = {}


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("calibration_effects")


def run_case(name, workdir):
    if name not in _RESULTS:
        folder, runs = truth.write_measurement(CASES[name], workdir / name)
        _RESULTS[name] = (calibrate(folder, None, progress=None).report, runs)
    return _RESULTS[name]


def _floor(name, runs):
    return truth.noise_floor_nrmse(runs, CASES[name].rig.quantity)


def test_every_element_names_an_effect_that_exists_and_every_effect_names_its_element():
    """docs/one_model.md: an element's CALIBRATION is the effect that adds or refits it (or None:
    prediction-only), and each dynamic effect of the registry names the element it sets."""
    from qzs_drake.analyses.calibration.effects import REGISTRY, effect_names
    from qzs_drake.elements.registry import ELEMENTS, SENSOR_TERMS, discover

    discover()
    for cls in list(ELEMENTS.values()) + list(SENSOR_TERMS.values()):
        assert cls.CALIBRATION is None or cls.CALIBRATION in effect_names(), (cls.TYPE, cls.CALIBRATION)
    named = {ref.type for e in REGISTRY for ref in e.elements.values()}
    for cls in list(ELEMENTS.values()) + list(SENSOR_TERMS.values()):
        if cls.CALIBRATION is not None:
            assert cls.TYPE in named, cls.TYPE


def test_absolute_friction_below_resonance_is_found_on_the_mass(workdir):
    report, runs = run_case("absolute_friction", workdir)
    effects = [(e["effect"], e.get("acts_on")) for e in report["effects_added"]]
    assert effects == [("coulomb_friction", "absolute")], report["effects_added"]
    force = report["effects_added"][0]["parameters"]["force_n"]
    assert force == pytest.approx(CASES["absolute_friction"].truth.friction_abs_n, rel=0.10)
    assert report["effects_added"][0]["element"] == {"type": "coulomb", "name": "ground_friction",
                                                     "between": ["mass", "ground"]}
    assert report["error_after"]["waveform_nrmse"] <= 1.25 * _floor("absolute_friction", runs)
    assert report["error_before"]["waveform_nrmse"] > 2.0 * _floor("absolute_friction", runs)


@pytest.mark.slow
def test_sensor_gain_is_found(workdir):
    report, runs = run_case("sensor_gain", workdir)
    assert [e["effect"] for e in report["effects_added"]] == ["sensor_gain"]
    assert report["effects_added"][0]["parameters"]["gain"] == pytest.approx(1.08, rel=0.01)
    assert report["effects_added"][0]["element"] == {"type": "sensor_gain", "name": "mass_accelerometer"}
    assert report["parameters_refit"] == {}
    assert report["error_after"]["waveform_nrmse"] <= 1.25 * _floor("sensor_gain", runs)


def test_mains_hum_and_drift_are_measurement_noise_not_model(workdir):
    report, runs = run_case("mains_hum", workdir)
    assert report["effects_added"] == [] and report["parameters_refit"] == {}
    noise = report["noise_floor"]
    assert noise["mains_hz"] == 50.0
    shares = noise["mean_variance_shares_mass"]
    # the truth's hum: 0.05 m/s^2 at 50 Hz and 0.02 at 150 Hz against the mass's own signal
    assert shares["mains"] > 0.01 and shares["model"] > 0.8
    for row, f in zip(noise["treated_as_measurement_noise"], CASES["mains_hum"].frequencies_hz):
        for line in (50.0, 150.0):  # a line on a forcing harmonic k f is left to the model
            on_harmonic = abs(line / f - round(line / f)) < 1e-9
            assert (line in row["mass"]["mains_lines_hz"]) != on_harmonic, (f, row["mass"]["mains_lines_hz"])
    # the raw NRMSE after is the truth's own floor (hum and noise), and the loop knew it
    assert report["error_after"]["waveform_nrmse"] <= 1.1 * _floor("mains_hum", runs)
    assert noise["broadband_waveform_nrmse"] < 0.5 * noise["waveform_nrmse"]


def test_single_run_measurement(workdir):
    report, runs = run_case("single_run", workdir)
    assert [e["effect"] for e in report["effects_added"]] == ["coulomb_friction"]
    p = report["effects_added"][0]["parameters"]
    assert p["mu"] == pytest.approx(0.01, rel=0.10)
    assert p["force_n"] == pytest.approx(0.01 * truth.STACK_MASS_KG * truth.G, rel=0.10)
    assert report["effects_added"][0]["acts_on"] == "relative"
    assert report["error_after"]["waveform_nrmse"] <= 1.25 * _floor("single_run", runs)
    # one run: the data held out are blocks of time, in the equation error and in the frequency domain
    held = report["diagnostics"]["held_out"]
    assert held["equation_error"].startswith("alternate blocks of time (4 blocks")
    # issue 17: the refit is judged on the record's blocks of whole periods after its start-up, in the
    # frequency domain (held-out evidence never comes from the start-up transient)
    assert "cross-validation by blocks of the record" in held["simulation"]
    # a delay cannot be tested across runs with one run: it is never added
    assert all(e["effect"] != "sensor_delay" for e in report["effects_added"])
    assert math.isfinite(report["error_after"]["transmissibility_error_db"])


def test_undeclared_mass_at_a_quasi_zero_stiffness_point_reaches_the_floor(workdir):
    """Issue 7: the loop found 0.595 of 0.6 kg and stopped at 4x its floor.  The cause: a
    simulation started on the static compression, not on the orbit's mean (an asymmetric
    spring drifts), kicked a free mode that near the 2:1 resonance outlived the run-in."""
    report, runs = run_case("qzs_mass_offset", workdir)
    case = CASES["qzs_mass_offset"]
    assert [e["effect"] for e in report["effects_added"]] == ["mass_offset"], report["effects_added"]
    assert report["parameters_refit"] == {}
    offset = report["effects_added"][0]["parameters"]["mass_offset_kg"]
    assert offset == pytest.approx(case.truth.mass_kg - case.declared_mass_kg, rel=0.01)
    floor = _floor("qzs_mass_offset", runs)
    assert report["error_after"]["waveform_nrmse"] <= 1.25 * floor
    assert report["error_before"]["waveform_nrmse"] > 10 * floor
    assert report["unexplained"] == [], report["unexplained"]


def test_a_hardening_spring_declared_linear_is_found_in_the_dynamics_alone(workdir):
    """No static test: the orbit at 2 mm pk-pk spans enough of F = k D + k3 D^3 to tell a cubic
    term from a wrong linear k (the same tangent stiffness at the operating point)."""
    report, runs = run_case("nonlinear_stiffness", workdir)
    assert [e["effect"] for e in report["effects_added"]] == ["nonlinear_stiffness"], report["effects_added"]
    assert report["parameters_refit"] == {}
    k3 = report["effects_added"][0]["parameters"]["k3_n_per_mm3"]
    assert k3 == pytest.approx(CASES["nonlinear_stiffness"].truth.k3_n_per_mm3, rel=0.05)
    floor = _floor("nonlinear_stiffness", runs)
    assert report["error_after"]["waveform_nrmse"] <= 1.25 * floor
    assert report["error_before"]["waveform_nrmse"] > 10 * floor
    # the wrong linear k was the rival, and the simulation told them apart
    rival = {d["candidate"]: d for d in report["effects_not_added"]}["k_n_per_mm"]
    assert rival["tested_in_simulation"] and rival["output_error_after"] > 100 * report["solver"]["samples"]


def test_ground_friction_and_a_wrong_c_under_hum_and_drift(workdir):
    """Two things missing at once, on records whose sensors hum (50 and 150 Hz, on forcing
    harmonics of three runs) and drift: the loop must find the ground friction and the c,
    keep no stand-in for them (an absolute viscous damping it tried first), and reach the floor."""
    report, runs = run_case("ground_friction_hum_drift", workdir)
    truth_rig = CASES["ground_friction_hum_drift"].truth
    effects = [(e["effect"], e.get("acts_on")) for e in report["effects_added"]]
    assert effects == [("coulomb_friction", "absolute")], report["effects_added"]
    force = report["effects_added"][0]["parameters"]["force_n"]
    assert force == pytest.approx(truth_rig.friction_abs_n, rel=0.05)
    assert report["parameters_refit"]["c_n_s_per_mm"] == pytest.approx(truth_rig.c_n_s_per_mm, rel=0.05)
    assert report["error_after"]["waveform_nrmse"] <= 1.1 * _floor("ground_friction_hum_drift", runs)
    masked = [r["mass"]["mains_lines_on_forcing_harmonics_masked_hz"]
              for r in report["noise_floor"]["treated_as_measurement_noise"]]
    assert 50.0 in masked[0] and 50.0 in masked[3] and 50.0 in masked[5]  # 2, 5 and 10 Hz
