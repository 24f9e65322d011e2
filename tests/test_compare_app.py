"""``python -m qzs_drake.compare``: table, JSON shape, plots, flags, errors."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

import numpy as np

from qzs_drake.analyses.quarter_car_comparison import Settings, _tasks, comparison_models
from qzs_drake.analyses.quarter_car_comparison_result import resonance_cell, stroke_cell
from qzs_drake.analyses.quarter_car_rig import TransmissibilityCurve, resonance
from qzs_drake.apps.compare import main, parse_road_key
from qzs_drake.params.model_file import load_model, model_document
from qzs_drake.params.quarter_car_params import load_quarter_car_parameters

from linkage_exact import wheel_rate_at_rest

SMALL = ["--n-frequencies", "5", "--f-min-hz", "0.5", "--f-max-hz", "3", "--amplitudes-mm", "5", "25",
         "--roads", "band_1_3p5hz", "iso_C_25mps", "--road-length-m", "130", "--jobs", "2",
         "--road-seeds", "1"]  # one realisation per road: tests/test_road_realisations.py runs several


def test_small_run_writes_table_json_and_plots(tmp_path, capsys):
    user = tmp_path / "softer.json"
    data = json.loads(Path(load_model("dmax").source).read_text())
    data["name"] = "softer"
    data["suspension"]["damping_n_s_per_mm"] = 0.6
    user.write_text(json.dumps(data))
    out, js = tmp_path / "plots", tmp_path / "table.json"
    assert main(["traditional", "dmax", str(user), *SMALL, "--out", str(out), "--json", str(js)]) == 0
    captured = capsys.readouterr()
    assert "traditional" in captured.out and "softer" in captured.out and "bump attenuation" in captured.out
    assert "/ static tyre load" in captured.out and "working space" in captured.out and "VDV" in captured.out
    assert "[" in captured.err and "done in" in captured.err  # progress lines
    table = json.loads(js.read_text())
    assert set(table["models"]) == {"traditional", "dmax", "softer"}
    for name, m in table["models"].items():
        assert isinstance(m["equilibrium_stiffness_n_per_mm"], float)
        f = m["linear_frequencies_hz"]
        assert len(f) == 2 and f == sorted(f)
        assert set(m["resonance"]) == {"5", "25"}
        for r in m["resonance"].values():  # issue 19: also the sweep's edge, stop contact, travel used, a note
            assert set(r) == {"frequency_hz", "peak", "direction", "edge_hz", "stop_contact_from_hz", "travel_used_mm",
                              "note"} and r["direction"] in ("up", "down")
        assert set(m["road_attenuation"]) == {"band_1_3p5hz", "iso_C_25mps"}
        assert isinstance(m["bump_attenuation"], float)
        assert isinstance(m["returns_to_equilibrium_after_bump"], bool)
        for key in ("comfort_wk_rms_m_s2", "suspension_travel_rms_mm", "tyre_load_rms_n"):
            assert isinstance(m[key], float) and m[key] > 0
        # issue 19 item 5: the dynamic tyre load over the static one, (m_s + m_u) g, and the working space
        assert m["dynamic_tyre_load_ratio"] == pytest.approx(m["tyre_load_rms_n"] / ((100.0 + 15.0) * 9.81))
        assert m["suspension_travel_max_mm"] == m["roads"][m["primary_road"]]["suspension_travel_max_mm"]
        assert m["wheel_travel_limit_mm"] == pytest.approx(80.0)
    # the wheel rate at rest through the linkage (issue 19): MR^2 K + MR' f, from the exact kinematics
    assert table["models"]["traditional"]["equilibrium_stiffness_n_per_mm"] == pytest.approx(
        wheel_rate_at_rest(load_quarter_car_parameters("traditional")) * 1e-3, rel=1e-5)
    names = {p.name for p in out.glob("*.png")}
    assert {"static_curves.png", "transmissibility_5mm.png", "transmissibility_25mm.png", "bump.png",
            "road_band_1_3p5hz.png", "road_iso_C_25mps.png"} <= names


def test_a_users_qzs_model_quarter_car_runs_compare(tmp_path, capsys):
    """A quarter car written as a ``qzs-model/1`` document (dmax's model, saved and loaded back under
    another name) runs ``compare`` and gives dmax's numbers exactly: one description, one answer."""
    doc = model_document(load_model("dmax"))
    assert doc["schema"] == "qzs-model/1"
    doc["name"] = "dmax-as-model"
    path = tmp_path / "car.json"
    path.write_text(json.dumps(doc))
    assert load_model(path).source_schema == "qzs-model/1"
    js = tmp_path / "t.json"
    assert main(["dmax", str(path), "--n-frequencies", "4", "--f-min-hz", "0.3", "--f-max-hz", "2",
                 "--amplitudes-mm", "5", "--roads", "band_1_3p5hz", "--road-length-m", "75", "--no-plots",
                 "--road-seeds", "1", "--json", str(js), "--quiet", "--out", str(tmp_path / "none")]) == 0
    models = json.loads(js.read_text())["models"]
    a, b = models["dmax"], models["dmax-as-model"]
    assert b["source"] == str(path) and b["suspension_type"] == "oblique_spring"
    for key in ("equilibrium_stiffness_n_per_mm", "equilibrium_strut_stiffness_n_per_mm",
                "minimum_strut_stiffness_n_per_mm", "qzs_band_wheel_travel_mm", "linear_frequencies_hz",
                "resonance", "road_attenuation", "bump_attenuation", "returns_to_equilibrium_after_bump",
                "comfort_wk_rms_m_s2", "suspension_travel_rms_mm", "tyre_load_rms_n", "transmissibility", "warnings"):
        assert a[key] == b[key], key
    assert a["bump_attenuation"] > 0 and a["resonance"]["5"]["peak"] > 1.0
    # a model that is not a quarter car is refused, naming it
    assert main(["dmax", "seed-000", "--no-plots", "--quiet"]) == 2
    assert "seed-000" in capsys.readouterr().err


def test_flags_pick_what_runs(tmp_path, capsys):
    js = tmp_path / "t.json"
    assert main(["dmax", "--no-sweep", "--no-roads", "--no-plots", "--json", str(js), "--quiet",
                 "--out", str(tmp_path / "none")]) == 0
    m = json.loads(js.read_text())["models"]["dmax"]
    assert m["resonance"] == {} and m["road_attenuation"] == {} and m["comfort_wk_rms_m_s2"] is None
    assert isinstance(m["returns_to_equilibrium_after_bump"], bool)
    assert not (tmp_path / "none").exists()
    assert capsys.readouterr().err == ""


def test_unknown_model_lists_the_known_ones(capsys):
    assert main(["traditional", "dmin", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "dmin" in err and "dmax" in err and "paper" in err and "traditional" in err


@pytest.mark.parametrize("args, match", [
    (["--roads", "iso_E_0mps"], "speed must be > 0"),
    (["--roads", "iso_Z_15mps"], "unknown road"),
    (["--band-class", "Q"], "road_class"),
    (["--amplitudes-mm", "-5"], "amplitudes-mm"),
    (["--band-speed-mps", "0"], "band-speed-mps"),
    (["--road-length-m", "50"], "road-length-m"),
])
def test_bad_flags_are_explained(args, match, capsys):
    assert main(["dmax", *args]) == 2
    assert match in capsys.readouterr().err


def test_road_keys():
    assert parse_road_key("iso_E_15mps") == {"kind": "iso", "road_class": "E", "speed_m_s": 15.0}
    assert parse_road_key("iso_c_22p5mps")["speed_m_s"] == 22.5
    assert parse_road_key("band_1_3p5hz") == {"kind": "band", "f_min_hz": 1.0, "f_max_hz": 3.5}


def test_module_entry_point_help():
    res = subprocess.run([sys.executable, "-m", "qzs_drake.compare", "--help"], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0
    assert "--no-sweep" in res.stdout and "--json" in res.stdout and "traditional" in res.stdout


def test_table_marks_a_resonance_found_outside_the_models_range():
    """A resonance whose sweep point carries warnings (e.g. the stops beyond their usable
    compression) is marked in the table, with a footnote; a clean one is not."""
    from qzs_drake.apps.compare import OUT_OF_RANGE_MARK, format_table

    def model(warn):
        return {"equilibrium_stiffness_n_per_mm": 1.0, "equilibrium_strut_stiffness_n_per_mm": 1.0,
                "minimum_strut_stiffness_n_per_mm": 1.0, "qzs_band_wheel_travel_mm": None,
                "other_stable_equilibria_wheel_travel_mm": [], "linear_frequencies_hz": [1.0],
                "resonance": {"50": {"frequency_hz": 14.9, "peak": 4.0, "direction": "up"}},
                "transmissibility": [{"amplitude_mm": 50.0, "direction": "up", "frequency_hz": [1.0, 15.0],
                                      "warnings": [[], ["stop beyond its usable compression"] if warn else []]}],
                "road_attenuation": {}, "bump_attenuation": None, "returns_to_equilibrium_after_bump": None,
                "bump": None, "comfort_wk_rms_m_s2": None, "comfort_class": None,
                "suspension_travel_rms_mm": None, "tyre_load_rms_n": None, "primary_road": None}

    marked = format_table({"models": {"a": model(True)}})
    clean = format_table({"models": {"a": model(False)}})
    assert OUT_OF_RANGE_MARK in marked and "left the model's range" in marked
    assert OUT_OF_RANGE_MARK not in clean and "left the model's range" not in clean


def _curve(f, ratio, travel_mm=None, direction="up"):
    travel = None if travel_mm is None else [(lo * 1e-3, hi * 1e-3) for lo, hi in travel_mm]
    return TransmissibilityCurve("car", 50.0, direction, np.asarray(f, float), np.asarray(ratio, float),
                                 np.asarray(ratio, float), np.ones(len(f), bool), [[] for _ in f], travel)


def test_the_resonance_column_never_reports_the_sweeps_edge():
    """Issue 19 item 4: a ratio rising to the sweep's last frequency (dMax at 50 mm in its stops) is no
    resonance: frequency None and the note says so and from where the stops are reached; an interior
    peak is the resonance (the parabola through it and its neighbours is exact for a parabola)."""
    f = [0.1, 0.5, 1.0, 5.0, 15.0]
    travel = [(-10, 10), (-20, 30), (-50, 79), (-60, 85), (-70, 95)]  # bump stop at 80 mm from 5 Hz
    r = resonance([_curve(f, [1.0, 1.2, 1.5, 2.5, 4.05], travel)], clearances_m=(0.08, 0.08))
    assert r["frequency_hz"] is None and r["edge_hz"] == 15.0 and r["peak"] == pytest.approx(4.05)
    assert r["note"] == "no peak in 0.1-15 Hz (highest 4.05 at 15 Hz, the sweep's edge); stop contact from 5 Hz"
    assert r["stop_contact_from_hz"] == 5.0 and r["travel_used_mm"] == pytest.approx([-70.0, 95.0])
    assert resonance_cell(r).startswith("no peak in 0.1-15 Hz") and stroke_cell(r, 80.0) == "-70.0 .. +95.0 of +/-80"
    # an interior peak y = 2 - (ln f)^2 (peak 2 at 1 Hz), and the edge above it is named beside it
    fp = np.exp([-1.0, -0.5, 0.0, 0.5, 1.0, 3.0])
    yp = list(2.0 - np.log(fp[:5]) ** 2) + [3.0]
    r = resonance([_curve(fp, yp)])
    assert r["frequency_hz"] == pytest.approx(1.0) and r["peak"] == pytest.approx(2.0)
    assert r["edge_hz"] == pytest.approx(fp[-1]) and "the sweep's edge" in r["note"]
    assert r["stop_contact_from_hz"] is None
    assert resonance_cell(r).startswith("1.000 / 2.000 up; rises to 3")
    # a falling ratio (the resonance below the sweep): no peak either
    assert resonance([_curve(f, [3.0, 2.0, 1.0, 0.5, 0.1])])["frequency_hz"] is None


def test_no_stops_and_the_default_pair_at_50_mm():
    """--no-stops strips every model's stops; by default each model with stops is also swept without them at
    50 mm, as "<model> (no stops)" (statics and that sweep only)."""
    models = {"dmax": load_model("dmax")}
    default = comparison_models(models, Settings())
    assert list(default) == ["dmax", "dmax (no stops)"]
    assert [e.name for e in default["dmax (no stops)"].elements if e.TYPE == "end_stops"] == []
    kinds = sorted((t[0], t[1]) for t in _tasks(default, Settings()) if t[1][0] == "dmax (no stops)")
    assert kinds == [("static", ("dmax (no stops)",)), ("sweep", ("dmax (no stops)", 50.0))]
    seed = comparison_models(models, Settings(no_stops=True))
    assert list(seed) == ["dmax (no stops)"] and len(_tasks(seed, Settings(no_stops=True))) == len(
        _tasks({"dmax": load_model("dmax")}, Settings(no_stops_amplitudes_mm=())))
    assert list(comparison_models(models, Settings(amplitudes_mm=(5.0,)))) == ["dmax"]
