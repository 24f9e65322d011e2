"""``python -m qzs_drake.frf``: rows in the sweep's schema, bifurcations, plot, exit codes."""

import json

import pytest

from qzs_drake.analyses.rig_harmonic import harmonic_rig
from qzs_drake.analyses.stepped_sine import SweepSettings, stepped_sine_sweep
from qzs_drake.apps.frf import main
from qzs_drake.errors import EXIT_INPUT
from qzs_drake.params.model_file import load_model

SWEEP_KEYS = {"frequency_hz", "direction", "transmissibility_db", "phase_deg", "periodic_at_forcing_period",
              "steady", "period_multiple", "steady_tolerance", "periods_simulated", "periods_analysed",
              "amplitude_mm", "amplitude_mm_pk_pk", "input_first_harmonic_m_s2", "output_first_harmonic_m_s2",
              "components"}


def test_frf_writes_rows_bifurcations_and_a_plot(tmp_path, capsys):
    out, png = tmp_path / "frf.json", tmp_path / "frf.png"
    assert main(["seed-000", "--mass-kg", "10.7", "--c-n-s-per-mm", "0.2", "--amplitude-mm-pk-pk", "0.5",
                 "--freqs-hz", "6,12,20", "--json", str(out), "--plot", str(png), "--quiet"]) == 0
    doc = json.loads(out.read_text())
    assert doc["format"] == "qzs-frf/2"
    rows = doc["rows"]
    assert all(SWEEP_KEYS <= set(r) for r in rows)
    assert all({"stability", "branch_id", "largest_multiplier", "warnings"} <= set(r) for r in rows)
    at12 = [r for r in rows if r["frequency_hz"] == 12.0]
    assert {r["branch_kind"] for r in at12} == {"period-1", "period-2"}  # both, with their stability
    assert {r["stability"] for r in at12} == {"stable", "unstable"}
    assert [b["kind"] for b in doc["bifurcations"]].count("period_doubling") == 2
    assert png.stat().st_size > 10_000


def test_frf_sweep_direction_gives_the_stable_answer(tmp_path):
    out = tmp_path / "up.json"
    assert main(["dmax", "--amplitude-mm", "5", "--freqs-hz", "0.5,1,2", "--direction", "up", "--json", str(out),
                 "--quiet"]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [r["direction"] for r in rows] == ["up"] * 3 and all(r["stability"] == "stable" for r in rows)


@pytest.mark.parametrize("argv, culprit", [
    (["no-such-model"], "no-such-model"),
    (["seed-000", "--freqs-hz", "4:2:1"], "--freqs-hz"),
    (["seed-000", "--mass-kg", "-1"], "--mass-kg"),
    (["seed-000", "--json", "/no/such/dir/out.json"], "--json"),
])
def test_bad_input_exits_2_naming_the_culprit(argv, culprit, capsys):
    assert main(argv) == EXIT_INPUT  # the shared runner: exit status returned, no traceback
    err = capsys.readouterr().err
    assert culprit in err and "Traceback" not in err


SEED_SPRINGS = [{"outer_diameter_mm": 34.5, "inner_diameter_mm": 22.4, "thickness_mm": 0.5, "cone_height_mm": 0.705,
                 "youngs_modulus_gpa": 200.0, "poisson_ratio": 0.3}] * 2


def _calibrated_model_file(tmp_path):
    """A calibration's model.json of the older format with every effect it can hold on a stack: edge
    friction, quadratic damping, absolute (to ground) viscous and quadratic damping, Coulomb friction,
    the mass accelerometer's gain and delay."""
    doc = {"schema": "qzs-calibrated-model/1", "name": "calibrated seed", "mass_kg": 11.2, "force_form": "seed",
           "stack": {"arrangement": "series", "springs": SEED_SPRINGS},
           "damping": {"model": "viscous+coulomb", "c_n_s_per_mm": 0.15, "mu": 0.002, "velocity_scale_mm_s": 2.0},
           "effects": {"spring_edge_friction": {"w": 0.02}, "quadratic_damping": {"c2_n_s2_per_m2": 300.0},
                       "absolute": {"c_n_s_per_mm": 0.02, "c2_n_s2_per_m2": 50.0},
                       "sensor_gain": {"gain": 1.04}, "sensor_delay": {"delay_ms": 1.5}}}
    path = tmp_path / "model.json"
    path.write_text(json.dumps(doc))
    return path


def _network_model_file(tmp_path, with_effects=True):
    """A qzs-model/1 model.json: the seed stack with a cubic spring beside it, viscous damping, edge
    friction, quadratic and absolute damping, the output sensor's gain and delay (or only the stack and
    the viscous damper)."""
    between = ["mass", "base"]
    elements = [{"type": "disk_stack", "name": "stack", "between": between, "force_form": "seed",
                 "springs": SEED_SPRINGS},
                {"type": "viscous", "name": "damper", "between": between, "c_n_s_per_mm": 0.15}]
    sensor = {"name": "mass_accelerometer", "node": "mass", "quantity": "acceleration"}
    if with_effects:
        elements += [{"type": "polynomial_spring", "name": "cubic", "between": between, "k3_n_per_mm3": 2.0},
                     {"type": "edge_friction", "name": "edge", "between": between, "w": 0.02, "spring": "stack"},
                     {"type": "quadratic_damping", "name": "quadratic", "between": between, "c2_n_s2_per_m2": 300.0},
                     {"type": "viscous", "name": "ground_damper", "between": ["mass", "ground"], "c_n_s_per_mm": 0.02}]
        sensor["terms"] = [{"type": "sensor_gain", "gain": 1.04}, {"type": "sensor_delay", "delay_ms": 1.5}]
    doc = {"schema": "qzs-model/1", "name": "network seed" if with_effects else "plain seed",
           "bodies": [{"name": "mass", "mass_kg": 11.2}], "excitation": {"node": "base"}, "elements": elements,
           "sensors": [{"name": "base_accelerometer", "node": "base", "quantity": "acceleration"}, sensor],
           "transmissibility": {"input": "base_accelerometer", "output": "mass_accelerometer"}}
    path = tmp_path / f"{'effects' if with_effects else 'plain'}.json"
    path.write_text(json.dumps(doc))
    return path


FREQS = [4.0, 9.0, 20.0]


def _frf_up(path, tmp_path, harmonics=9):
    out = tmp_path / f"{path.stem}_frf.json"
    assert main([str(path), "--amplitude-mm-pk-pk", "0.5", "--freqs-hz", ",".join(map(str, FREQS)), "--direction",
                 "up", "--harmonics", str(harmonics), "--json", str(out), "--quiet"]) == 0
    return json.loads(out.read_text())


@pytest.mark.parametrize("which", ["calibrated", "network"])
def test_frf_keeps_every_element_and_sensor_term_and_agrees_with_the_stepped_sine(which, tmp_path):
    """A model.json with edge friction, quadratic and absolute damping (and, in qzs-model/1, a cubic
    spring term) and the output sensor's gain and delay: the document names every element, says the
    sensor terms were applied, and its stable period-1 rows equal the Drake stepped sine of the same
    model (the one ``sweep`` runs; 128 samples per period, as the friction's sharp acceleration peaks
    need for the peak-to-peak value) within 0.1 dB; the answer differs from the plain seed stack's.
    H = 40: the friction's corners converge slowly in H (at H = 9 the rows say "not converged in H")."""
    path = _calibrated_model_file(tmp_path) if which == "calibrated" else _network_model_file(tmp_path)
    doc = _frf_up(path, tmp_path, harmonics=40)
    model = load_model(path)
    assert doc["model"]["source"] == str(path) and doc["model"]["name"] == model.name
    assert [e["name"] for e in doc["model"]["elements"]] == [e.name for e in model.elements]
    assert {e["type"] for e in doc["model"]["elements"]} >= {"disk_stack", "edge_friction", "quadratic_damping",
                                                             "viscous"}
    assert any(e["between"] == ["mass", "ground"] for e in doc["model"]["elements"])  # the absolute damping
    assert doc["signals"]["sensor_terms_applied"] is True
    assert doc["signals"]["sensor_terms"]["output"] == {"sensor": "mass_accelerometer", "gain": 1.04,
                                                        "delay_s": 1.5e-3}
    td = stepped_sine_sweep(harmonic_rig(model), FREQS, 0.25e-3, "up",
                            SweepSettings(samples_per_period=128)).as_dicts()
    plain = _frf_up(_network_model_file(tmp_path, with_effects=False), tmp_path)
    for r, t, p in zip(doc["rows"], td, plain["rows"]):
        assert r["sensor_terms"]["output"]["gain"] == 1.04
        assert r["stability"] == "stable" and r["branch_kind"] == "period-1" and r["converged_in_h"]
        for k in ("first_harmonic", "peak_to_peak", "rms"):
            assert abs(r["transmissibility_db"][k] - t["transmissibility_db"][k]) < 0.1, (r["frequency_hz"], k)
        assert abs(((r["phase_deg"] - t["phase_deg"]) + 180.0) % 360.0 - 180.0) < 1.0
    assert max(abs(r["transmissibility_db"]["first_harmonic"] - p["transmissibility_db"]["first_harmonic"])
               for r, p in zip(doc["rows"], plain["rows"])) > 0.3


def test_frf_refuses_an_excitation_flag_a_disk_stack_cannot_take(capsys):
    assert main(["seed-000", "--excitation", "road", "--freqs-hz", "6,8"]) == EXIT_INPUT
    err = capsys.readouterr().err
    assert "--excitation" in err and "not a quarter car" in err and "Traceback" not in err


def test_frf_reads_the_shipped_two_mass_isolator(tmp_path):
    out = tmp_path / "two.json"
    assert main(["two-mass-isolator", "--freqs-hz", "20,25,40", "--direction", "up", "--json", str(out),
                 "--quiet"]) == 0
    doc = json.loads(out.read_text())
    assert [b["name"] for b in doc["model"]["bodies"]] == ["mass", "frame"]
    assert [r["frequency_hz"] for r in doc["rows"]] == [20.0, 25.0, 40.0]
