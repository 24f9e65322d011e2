"""The calibration loop on data from an independent truth simulator (tests/calibration_truth.py).

One case per vocabulary effect, one with no undeclared effect and one where only a declared
parameter (c) is wrong.  Every case has sensor noise and shaker harmonic distortion.  Each
test asserts that the right effect is named (and nothing else), that its parameter is
recovered within the stated tolerance of the truth's value, and that error_after is at the
noise floor -- the floor computed from the truth's noise-free signal, not by the code under
test.

Tolerances (relative to the truth's value unless stated):
  c 5 %, Coulomb mu 10 %, edge friction w 10 %, quadratic c2 15 %, mass offset 10 %,
  mismatched cone height 0.01 mm (20 % of the 0.05 mm mismatch), delay 0.1 ms;
  waveform NRMSE after <= 1.25 x the truth's noise floor; transmissibility error after
  <= 0.1 dB RMS.
"""

import json
import math

import numpy as np
import pytest

import calibration_truth as truth
from qzs_drake.analyses.calibration import calibrate

CASES = truth.cases()
_RESULTS = {}


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("calibration_cases")


def run_case(name, workdir):
    """Generate and calibrate one case once per module; (report, runs, folders)."""
    if name not in _RESULTS:
        folder, runs = truth.write_measurement(CASES[name], workdir / name)
        out = workdir / f"{name}_out"
        result = calibrate(folder, out, progress=None)
        _RESULTS[name] = (result.report, runs, folder, out)
    return _RESULTS[name]


def expected(name):
    """{effect or refit key: (truth value, tolerance, relative?)} from the truth's own definition."""
    c = CASES[name]
    t = c.truth
    table = {
        "none": lambda: {},
        "c_wrong": lambda: {"c_n_s_per_mm": (t.c_n_s_per_mm, 0.05, True)},
        "coulomb_friction": lambda: {"coulomb_friction": {"mu": (t.mu_coulomb, 0.10, True)}},
        "spring_edge_friction": lambda: {"spring_edge_friction": {"w": (t.w_edge, 0.10, True)}},
        "quadratic_damping": lambda: {"quadratic_damping": {"c2_n_s2_per_m2": (t.c2_n_s2_per_m2, 0.15, True)}},
        "mass_offset": lambda: {"mass_offset": {"mass_offset_kg": (t.mass_kg - c.declared_mass_kg, 0.10, True)}},
        "spring_mismatch": lambda: {"spring_mismatch": {"disk2_cone_height_mm": (t.disks[1].h0_mm, 0.01, False)}},
        "sensor_delay": lambda: {"sensor_delay": {"delay_ms": (t.delay_s * 1e3, 0.1, False)}},
    }
    return table[name]()


def close(value, target, tol, relative):
    return abs(value - target) <= (tol * abs(target) if relative else tol)


SLOW = {"coulomb_friction", "spring_edge_friction", "c_wrong", "spring_mismatch", "mass_offset"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n for n in CASES])
def test_names_the_effect_recovers_its_parameter_and_reaches_the_noise_floor(name, workdir):
    report, runs, _, _ = run_case(name, workdir)
    want = expected(name)
    effects = {e["effect"]: e for e in report["effects_added"]}
    refit = report["parameters_refit"]
    want_effects = {k: v for k, v in want.items() if isinstance(v, dict)}
    want_refit = {k: v for k, v in want.items() if not isinstance(v, dict)}
    assert sorted(effects) == sorted(want_effects), report["effects_added"]
    assert sorted(refit) == sorted(want_refit), refit
    model = json.loads((run_case(name, workdir)[3] / "model.json").read_text())
    for effect, params in want_effects.items():
        for key, (target, tol, rel) in params.items():
            got = effects[effect]["parameters"][key]
            assert close(got, target, tol, rel), f"{effect}.{key} = {got}, truth {target}"
        assert effects[effect]["evidence"]
        # the effect names the element of model.json it added (a sensor term: of that sensor; a mass: the body)
        element = effects[effect]["element"]
        where = {"body": model["bodies"], "sensor_delay": model["sensors"], "sensor_gain": model["sensors"]}
        found = [e for e in where.get(element["type"], model["elements"]) if e["name"] == element["name"]]
        assert found, (element, model)
        if element["type"] not in where:
            assert found[0]["type"] == element["type"] and found[0]["between"] == element["between"]
    for key, (target, tol, rel) in want_refit.items():
        assert close(refit[key], target, tol, rel), f"{key} = {refit[key]}, truth {target}"
    floor = truth.noise_floor_nrmse(runs, CASES[name].rig.quantity)
    assert report["error_after"]["waveform_nrmse"] <= 1.25 * floor
    assert report["error_after"]["transmissibility_error_db"] <= 0.1
    if name != "none":  # the data really hold the effect: the declared model is off the floor
        assert report["error_before"]["waveform_nrmse"] > 1.5 * floor


def test_no_undeclared_effect_leaves_the_model_alone_and_says_why(workdir):
    report, runs, _, _ = run_case("none", workdir)
    assert report["effects_added"] == [] and report["parameters_refit"] == {}
    assert report["error_after"] == report["error_before"]
    notes = {d["candidate"]: d["note"] for d in report["effects_not_added"]}
    assert {"coulomb_friction", "quadratic_damping", "sensor_delay", "mass_offset"} <= set(notes)
    assert all(n.startswith("not added") for n in notes.values())


def test_gain_within_the_noise_is_refused_in_simulation(workdir, monkeypatch):
    """A linear rig with no undeclared effect; the selection is kept from stopping early (at
    the noise floor, by the equation-error ranking or by the screen), so its candidates are
    refit in simulation: every gain must fall below the noise threshold, and each decision
    must say so."""
    from qzs_drake.analyses.calibration import selection

    folder, _ = truth.write_measurement(truth._linear_case("linear_none"), workdir / "linear_none")
    monkeypatch.setattr(selection, "STOP_AT_NOISE_FLOOR", False)
    monkeypatch.setattr(selection, "MIN_HELD_OUT_SHARE", -math.inf)
    monkeypatch.setattr(selection, "SCREEN_FRACTION", 0.0)
    report = calibrate(folder, None, progress=None).report
    assert report["effects_added"] == [] and report["parameters_refit"] == {}
    tested = [d for d in report["effects_not_added"] if d["tested_in_simulation"]]
    assert tested
    for d in tested:
        assert d["gain"] < d["threshold"] and "within the noise" in d["note"]


def _contract_errors(meas, pred_dir, meta):
    """The contract's definitions, written again here: (dB errors, NRMSEs) per run."""
    def amp(t, y, f):
        A = np.column_stack([np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t), np.ones_like(t)])
        a, b, _ = np.linalg.lstsq(A, y, rcond=None)[0]
        return math.hypot(a, b)

    dbs, nrmses = [], []
    for run in meta["runs"]:
        with open(meas / run["file"]) as fh:
            header = fh.readline().strip().split(",")
        data = np.loadtxt(meas / run["file"], delimiter=",", skiprows=1)
        with open(pred_dir / run["file"]) as fh:
            pheader = fh.readline().strip().split(",")
        pred = np.loadtxt(pred_dir / run["file"], delimiter=",", skiprows=1)
        t = data[:, 0]
        assert np.allclose(pred[:, 0], t, rtol=0, atol=1e-9)
        acc = "mass_acc_m_s2" in header
        base = data[:, header.index("base_acc_m_s2" if acc else "base_disp_mm")]
        mass = data[:, header.index("mass_acc_m_s2" if acc else "mass_disp_mm")]
        model = pred[:, pheader.index("mass_acc_m_s2" if acc else "mass_disp_mm")]
        f = run["excitation"]["frequency_hz"]
        dbs.append(20 * math.log10((amp(t, model, f) / amp(t, base, f)) / (amp(t, mass, f) / amp(t, base, f))))
        diff = model - mass if acc else (model - model.mean()) - (mass - mass.mean())
        nrmses.append(math.sqrt(np.mean(diff ** 2)) / math.sqrt(np.mean((mass - mass.mean()) ** 2)))
    return np.array(dbs), np.array(nrmses)


@pytest.mark.parametrize("name", ["c_wrong", "quadratic_damping"])
def test_report_errors_recompute_from_the_prediction_files(name, workdir):
    report, _, meas, out = run_case(name, workdir)
    meta = json.loads((meas / "meta.json").read_text())
    for folder, key, suffix in ((out / "before", "error_before", "before"), (out, "error_after", "after")):
        dbs, nrmses = _contract_errors(meas, folder, meta)
        assert report[key]["transmissibility_error_db"] == pytest.approx(math.sqrt(np.mean(dbs ** 2)), rel=1e-9, abs=1e-12)
        assert report[key]["waveform_nrmse"] == pytest.approx(np.mean(nrmses), rel=1e-9)
        for r, db, e in zip(report["runs"], dbs, nrmses):
            assert r[f"error_{suffix}_db"] == pytest.approx(db, rel=1e-9, abs=1e-12)
            assert r[f"nrmse_{suffix}"] == pytest.approx(e, rel=1e-9)


def test_output_folder_has_everything_the_contract_asks_for(workdir):
    report, _, meas, out = run_case("mass_offset", workdir)
    assert report["format"] == "qzs-calibration-report/1" and report["measurement"] == "mass_offset"
    for key in ("error_before", "parameters_refit", "effects_added", "error_after", "runs"):
        assert key in report
    meta = json.loads((meas / "meta.json").read_text())
    assert [r["file"] for r in report["runs"]] == [r["file"] for r in meta["runs"]]
    for run in meta["runs"]:
        for folder in (out, out / "before"):
            assert (folder / run["file"]).read_text().splitlines()[0] == "time_s,mass_acc_m_s2"
    for png in ("transmissibility.png", "residual_signatures.png", "restoring_force_surface.png", "waveforms.png",
                "static.png"):
        assert (out / png).stat().st_size > 10_000
    assert not [p for p in out.parent.iterdir() if ".partial-" in p.name]


@pytest.mark.slow
def test_calibrated_model_json_is_a_model_the_sweep_accepts_and_it_reproduces_the_error_after(workdir):
    """OUT_DIR/model.json, swept with ``python -m qzs_drake.sweep`` at the runs' frequencies and
    amplitude, gives the calibrated model's transmissibility: its error against the measured
    first-harmonic transmissibility is the report's error after (the sweep drives a pure sine,
    the runs the measured, distorted base motion: 0.3 dB allowed)."""
    import subprocess
    import sys

    report, _, meas, out = run_case("c_wrong", workdir)
    doc = json.loads((out / "model.json").read_text())
    assert doc["schema"] == "qzs-model/1"
    damper = next(e for e in doc["elements"] if e["name"] == "damper")
    assert damper["type"] == "viscous" and report["elements_refit"]["c_n_s_per_mm"]["name"] == "damper"
    assert damper["c_n_s_per_mm"] == pytest.approx(report["parameters_refit"]["c_n_s_per_mm"])
    meta = json.loads((meas / "meta.json").read_text())
    freqs = [r["excitation"]["frequency_hz"] for r in meta["runs"]]
    proc = subprocess.run([sys.executable, "-m", "qzs_drake.sweep", str(out / "model.json"), "--freqs-hz",
                           ",".join(f"{f:g}" for f in freqs), "--amplitude-mm-pk-pk",
                           f"{CASES['c_wrong'].amplitude_mm_pk_pk:g}", "--json", "-", "--quiet"],
                          capture_output=True, text=True, timeout=110)
    assert proc.returncode == 0, proc.stderr
    rows = {r["frequency_hz"]: r["transmissibility_db"]["first_harmonic"] for r in json.loads(proc.stdout)["rows"]}

    def amp(t, y, f):
        A = np.column_stack([np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t), np.ones_like(t)])
        a, b, _ = np.linalg.lstsq(A, y, rcond=None)[0]
        return math.hypot(a, b)

    for run, row in zip(meta["runs"], report["runs"]):
        data = np.loadtxt(meas / run["file"], delimiter=",", skiprows=1)
        f = run["excitation"]["frequency_hz"]
        t_meas_db = 20 * math.log10(amp(data[:, 0], data[:, 2], f) / amp(data[:, 0], data[:, 1], f))
        assert rows[f] - t_meas_db == pytest.approx(row["error_after_db"], abs=0.3), f
