"""One JSON document shape for every command (issue 18 item 10): each command's ``--json`` has a
``format`` and validates against its schema in ``qzs_drake/schemas``; the ``model`` block is the
same everywhere (and is a model file again); rows say ``frequency_hz`` and ``amplitude_mm``; and
every result's ``to_dataframe()`` uses the JSON's names.  Expected values come from the documents
and the model files, never from numbers the code under test computed."""

import json
from pathlib import Path

import pytest

from qzs_drake import schemas
from qzs_drake.params.model_file import load_model, model_document, parse_model_document

DATA = Path(__file__).resolve().parent / "data"
FAST_SWEEP = ["--freqs-hz", "6,20", "--settle-periods", "2", "--record-periods", "4", "--max-periods", "20"]
RESULT_FORMATS = {"sweep": "qzs-sweep/2", "frf": "qzs-frf/2", "linearize": "qzs-linearize/1",
                  "compare": "qzs-compare/1", "synthesize": "qzs-synthesize/1", "calibrate": "qzs-calibration-report/1",
                  "study": "qzs-study-summary/1"}


def _run(main, argv):
    assert main(argv) == 0, argv


def _sweep(tmp_path, *extra):
    from qzs_drake.apps.sweep import main

    out = tmp_path / "sweep.json"
    _run(main, ["seed-000", "--mass-kg", "11.2", "--c-n-s-per-mm", "0.2", *FAST_SWEEP, "--json", str(out), "-q",
                *extra])
    return json.loads(out.read_text())


def _frf(tmp_path, *extra):
    from qzs_drake.apps.frf import main

    out = tmp_path / "frf.json"
    _run(main, ["seed-000", "--mass-kg", "11.2", "--c-n-s-per-mm", "0.2", "--freqs-hz", "6,12,20", "--json",
                str(out), "-q", *extra])
    return json.loads(out.read_text())


def _linearize(tmp_path):
    from qzs_drake.apps.linearize import main

    out = tmp_path / "lin.json"
    _run(main, ["seed-000", "--mass-kg", "11.2", "--c-n-s-per-mm", "0.2", "--json", str(out)])
    return json.loads(out.read_text())


def _compare(tmp_path):
    from qzs_drake.apps.compare import main

    out = tmp_path / "cmp.json"
    _run(main, ["dmax", "--amplitudes-mm", "5", "--n-frequencies", "3", "--f-min-hz", "1", "--f-max-hz", "3",
                "--direction", "up", "--roads", "band_1_3p5hz", "--road-length-m", "75", "--no-plots", "--jobs", "1",
                "--json", str(out), "-q"])
    return json.loads(out.read_text())


def _synthesize(tmp_path):
    from qzs_drake.apps.synthesize import main

    config = tmp_path / "config.json"
    config.write_text(json.dumps({
        "model": {"mass_kg": 1.0, "spring": {"model": "linear", "k_n_per_mm": 1.19},
                  "declared_damping": {"model": "viscous", "c_n_s_per_mm": 0.1}},
        "runs": {"frequencies_hz": [7.0], "amplitude_mm_pk_pk": 1.0, "record_s": 0.2, "settle_s": 0.1},
        "sample_rate_hz": 1000.0}))
    out = tmp_path / "syn.json"
    _run(main, [str(config), "--out", str(tmp_path / "rig"), "--json", str(out), "-q"])
    return json.loads(out.read_text())


def _calibrate(tmp_path):
    from qzs_drake.apps.calibrate import main

    out = tmp_path / "cal.json"
    _run(main, [str(DATA / "real" / "friction_damper_static"), "--out", str(tmp_path / "cal"), "--no-plots",
                "--json", str(out), "-q"])
    return json.loads(out.read_text())


def _study(tmp_path):
    from qzs_drake.apps.study import main

    spec = tmp_path / "tiny.json"
    spec.write_text(json.dumps({"schema": "qzs-study/1", "name": "tiny", "model": "seed-000",
                                "variables": [{"path": "mass_kg", "values": [10.0, 11.0]}],
                                "sampling": {"method": "grid"}, "outputs": {"statics": {"n_points": 101}}}))
    _run(main, [str(spec), "--out", str(tmp_path / "st"), "--workers", "1", "--no-plots", "-q"])
    return json.loads((tmp_path / "st" / "summary.json").read_text())


DOCUMENTS = {"sweep": _sweep, "sweep --method hbm": lambda t: _sweep(t, "--method", "hbm"), "frf": _frf,
             "frf --direction up": lambda t: _frf(t, "--direction", "up"), "linearize": _linearize,
             "compare": _compare, "synthesize": _synthesize, "calibrate": _calibrate, "study": _study}


@pytest.mark.parametrize("command", sorted(DOCUMENTS))
def test_every_commands_document_validates_against_its_schema(command, tmp_path):
    doc = DOCUMENTS[command](tmp_path)
    fmt = RESULT_FORMATS[command.split()[0]]
    assert doc["format"] == fmt
    assert fmt in schemas.FORMATS
    assert schemas.problems(doc, fmt) == []


def test_the_result_schemas_catch_the_old_names(tmp_path):
    """The schemas say what the names are: a qzs-sweep/1 row (amplitude in m, no unit on the first
    harmonics) or a document saying 'parameters' does not validate."""
    doc = _sweep(tmp_path)
    old = json.loads(json.dumps(doc))
    row = old["rows"][0]
    row["amplitude"] = row.pop("amplitude_mm") * 1e-3
    assert any(p.keypath[:2] == ("rows", 0) for p in schemas.problems(old, "qzs-sweep/2"))
    old = json.loads(json.dumps(doc))
    old["parameters"] = old.pop("model")
    assert schemas.problems(old, "qzs-sweep/2")


def test_the_model_block_is_the_same_in_every_command_and_is_a_model_file_again(tmp_path):
    from qzs_drake.analyses.documents import model_document_of_block

    blocks = {"sweep": _sweep(tmp_path)["model"], "frf": _frf(tmp_path)["model"],
              "linearize": _linearize(tmp_path)["model"]}
    assert blocks["sweep"] == blocks["frf"] == blocks["linearize"]
    block = blocks["sweep"]
    model = load_model("seed-000", mass_kg=11.2, c_n_s_per_m=200.0)
    assert block["name"] == model.name and block["source"] == str(model.source)
    assert block["schema"] == "qzs-disk-stack/1"  # the file it was read from
    assert block["mass_kg"] == 11.2 and block["c_n_s_per_mm"] == pytest.approx(0.2)
    assert [e["type"] for e in block["elements"]] == [e.TYPE for e in model.elements]
    again = parse_model_document(model_document_of_block(block), "the sweep's model block")
    same = ("gravity_m_s2", "bodies", "excitation", "elements", "sensors", "transmissibility")  # not its prose
    assert {k: model_document(again)[k] for k in same} == {k: model_document(model)[k] for k in same}


def test_rows_name_their_units_as_the_excitation_does(tmp_path):
    for doc in (_sweep(tmp_path), _frf(tmp_path)):
        e = doc["excitation"]
        for r in doc["rows"]:
            assert "amplitude" not in r and "input_first_harmonic" not in r
            assert r["amplitude_mm"] == pytest.approx(e["amplitude_mm"], rel=1e-12)
            assert r["amplitude_mm_pk_pk"] == pytest.approx(e["amplitude_mm_pk_pk"], rel=1e-12)
            assert "output_first_harmonic_m_s2" in r  # seed 000's output: the mass accelerometer


def test_linearize_json_takes_a_path_as_every_command_does(capsys):
    from qzs_drake.apps.linearize import main

    assert main(["seed-000", "--json"]) == 2
    assert "--json" in capsys.readouterr().err
    assert main(["seed-000", "--json", "-"]) == 0
    assert json.loads(capsys.readouterr().out)["format"] == "qzs-linearize/1"


def _flat_names(row: dict) -> set:
    """A JSON row's names as the DataFrame has them (the documented flattening of
    transmissibility_db; components as their labels)."""
    names = set(row) - {"transmissibility_db", "largest_multiplier_complex", "sensor_terms"}
    return names | {"transmissibility_db", "transmissibility_peak_to_peak_db", "transmissibility_rms_db"}


def test_dataframes_use_the_json_names():
    from qzs_drake.analyses.hbm.models import hb_model
    from qzs_drake.analyses.hbm.sweep import hbm_frequency_response, hbm_sweep_rows
    from qzs_drake.analyses.rig_harmonic import harmonic_rig
    from qzs_drake.analyses.stepped_sine import SweepSettings, stepped_sine_sweep

    model = load_model("seed-000", mass_kg=11.2, c_n_s_per_m=200.0)
    result = stepped_sine_sweep(harmonic_rig(model), [6.0], 0.25e-3, "up", SweepSettings(settle_periods=2,
                                                                                          record_periods=4))
    hbm_rows = hbm_sweep_rows(model, [6.0], 0.25e-3)
    for rows, df in ((result.as_dicts(), result.to_dataframe()), (hbm_rows, hbm_rows.to_dataframe())):
        assert set(df.columns) == _flat_names(rows[0])
        assert "f_hz" not in df.columns and df["frequency_hz"].tolist() == [r["frequency_hz"] for r in rows]
        assert df["amplitude_mm"].tolist() == [r["amplitude_mm"] for r in rows]
    fr = hbm_frequency_response(hb_model(model), [4.0, 20.0], 0.25e-3, 5)
    curves = fr.curves()
    df = fr.to_dataframe()
    assert {"branch_id", "branch_kind", "frequency_hz", "stable", "largest_multiplier"} <= set(df.columns)
    assert {"branch_id", "branch_kind", "frequency_hz", "stable", "largest_multiplier"} <= set(curves[0])
    assert fr.bifurcations  # seed 000 folds and doubles its period in 4-20 Hz
    assert set(fr.bifurcations_dataframe().columns) <= set(fr.bifurcations[0].as_dict())


def test_comparison_dataframes_use_the_json_names(tmp_path):
    from qzs_drake.analyses.quarter_car_comparison import compare_models
    from qzs_drake.apps.compare import prepare

    _, settings, models = prepare(["dmax", "--amplitudes-mm", "5", "--n-frequencies", "3", "--f-min-hz", "1",
                                   "--f-max-hz", "3", "--direction", "up", "--no-roads", "--no-bump", "--jobs", "1"])
    result = compare_models(models, settings, jobs=1)
    doc = result.to_json_dict()
    assert doc["format"] == "qzs-compare/1"
    curve = doc["models"]["dmax"]["transmissibility"][0]
    tr = result.to_dataframe("transmissibility")
    assert set(tr.columns) == {"model"} | set(curve)
    res = result.to_dataframe("resonance")
    assert set(res.columns) == {"model", "amplitude_mm"} | set(doc["models"]["dmax"]["resonance"]["5"])
