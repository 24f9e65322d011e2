"""Results as data (issue 11 point 2): to_dataframe() (tidy, units in the column names, the JSON's
values), plot(ax=None) (draws on the given Axes, returns what it drew, no pyplot state), and the
library's progress callbacks (point 5).  Expected values come from the JSON forms (as_dicts,
to_json_dict, the command's JSON), never from numbers the code computed."""

import json
import math
import sys

import numpy as np
import pytest
from matplotlib.figure import Figure

from qzs_drake.analyses.rig_harmonic import harmonic_rig
from qzs_drake.analyses.stepped_sine import SweepSettings, stepped_sine_sweep
from qzs_drake.params.model_file import load_model

FAST = SweepSettings(settle_periods=4, record_periods=6)
AMPLITUDE_M = 0.25e-3


def _axes():
    return Figure().add_subplot()


def _pyplot_figures():
    plt = sys.modules.get("matplotlib.pyplot")
    return None if plt is None else list(plt.get_fignums())


def _same(a, b):
    """Equal, NaN equal to NaN and to None (the JSON's non-finite numbers)."""
    if isinstance(a, float) and math.isnan(a):
        return b is None or (isinstance(b, float) and math.isnan(b))
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        return list(a) == list(b)
    return a == b


@pytest.fixture(scope="module")
def params():
    return load_model("seed-000", mass_kg=11.2, c_n_s_per_m=200.0)


@pytest.fixture(scope="module")
def sweep(params):
    calls = []
    result = stepped_sine_sweep(harmonic_rig(params), [6.0, 10.0], AMPLITUDE_M, "both", FAST,
                                progress=lambda done, total, point: calls.append((done, total, point.frequency_hz)))
    return result, calls


# ------------------------------------------------------------------ stepped sine
def test_sweep_dataframe_is_the_json_rows(sweep):
    result, _ = sweep
    df = result.to_dataframe()
    rows = result.as_dicts()
    assert len(df) == len(rows) == 4
    for col in ("frequency_hz", "direction", "transmissibility_db", "transmissibility_peak_to_peak_db",
                "transmissibility_rms_db", "phase_deg", "amplitude_mm", "amplitude_mm_pk_pk",
                "input_first_harmonic_m_s2", "output_first_harmonic_m_s2", "components", "warnings"):
        assert col in df.columns, col
    for (_, rec), row in zip(df.iterrows(), rows):
        assert rec["frequency_hz"] == row["frequency_hz"] and rec["direction"] == row["direction"]
        assert rec["transmissibility_db"] == row["transmissibility_db"]["first_harmonic"]
        assert rec["transmissibility_peak_to_peak_db"] == row["transmissibility_db"]["peak_to_peak"]
        assert rec["transmissibility_rms_db"] == row["transmissibility_db"]["rms"]
        assert rec["phase_deg"] == row["phase_deg"]
        # the row's amplitude is 0-pk mm, the column's too
        assert rec["amplitude_mm"] == pytest.approx(AMPLITUDE_M * 1e3, rel=1e-15) == row["amplitude_mm"]
        assert rec["amplitude_mm_pk_pk"] == pytest.approx(2 * AMPLITUDE_M * 1e3, rel=1e-15)
        assert rec["output_first_harmonic_m_s2"] == row["output_first_harmonic_m_s2"]
        assert list(rec["components"]) == [c["label"] for c in row["components"]]
        assert list(rec["warnings"]) == row["warnings"]
        assert rec["periodic_at_forcing_period"] == row["periodic_at_forcing_period"]


def test_sweep_progress_is_called_once_per_frequency_and_direction(sweep):
    _, calls = sweep
    assert [(d, t) for d, t, _ in calls] == [(1, 4), (2, 4), (3, 4), (4, 4)]
    assert [f for _, _, f in calls] == [6.0, 10.0, 10.0, 6.0]  # up, then down


def test_sweep_plot_draws_on_the_given_axes(sweep):
    result, _ = sweep
    before = _pyplot_figures()
    ax = _axes()
    assert result.plot(ax=ax) is ax
    # three definitions x two directions
    assert len([ln for ln in ax.get_lines() if ln.get_label().startswith(("first", "peak", "RMS"))]) == 6
    assert _pyplot_figures() == before
    assert result.plot().figure is not ax.figure  # a new Figure without pyplot


# ------------------------------------------------------------- harmonic balance
@pytest.fixture(scope="module")
def hbm_rows(params):
    from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows

    return hbm_sweep_rows(params, [6.0, 10.0], AMPLITUDE_M, "up")


def test_hbm_rows_are_the_same_list_with_a_dataframe(hbm_rows):
    assert isinstance(hbm_rows, list)
    assert json.dumps(hbm_rows) == json.dumps([dict(r) for r in hbm_rows])
    df = hbm_rows.to_dataframe()
    assert len(df) == len(hbm_rows) == 2
    for col in ("method", "stability", "branch_id", "largest_multiplier", "converged_in_h", "h_change_db",
                "output_first_harmonic_m_s2"):
        assert col in df.columns, col
    for (_, rec), row in zip(df.iterrows(), hbm_rows):
        assert rec["frequency_hz"] == row["frequency_hz"]
        assert rec["transmissibility_db"] == row["transmissibility_db"]["first_harmonic"]
        assert _same(rec["largest_multiplier"], row["largest_multiplier"])
        assert rec["stability"] == row["stability"] and list(rec["warnings"]) == row["warnings"]
    ax = _axes()
    assert hbm_rows.plot(ax=ax) is ax and ax.get_lines()


def test_frequency_response_dataframe_is_the_frf_json(tmp_path):
    from qzs_drake.analyses.hbm.models import hb_model
    from qzs_drake.analyses.hbm.sweep import hbm_frequency_response
    from qzs_drake.apps.frf import main

    out = tmp_path / "frf.json"
    args = ["seed-000", "--mass-kg", "11.2", "--c-n-s-per-mm", "0.2", "--freqs-hz", "6:10:2", "--json", str(out), "-q"]
    assert main(args) == 0
    doc = json.loads(out.read_text())
    model = hb_model(load_model("seed-000", mass_kg=11.2, c_n_s_per_m=200.0))
    fr = hbm_frequency_response(model, [6.0, 8.0, 10.0], doc["excitation"]["amplitude_mm"] * 1e-3, 9)
    df = fr.to_dataframe()
    assert list(df.columns) == ["branch_id", "branch_kind", "frequency_hz", "transmissibility_db",
                                "transmissibility_peak_to_peak_db", "transmissibility_rms_db", "stable",
                                "largest_multiplier"]
    assert len(df) == sum(len(b["frequency_hz"]) for b in doc["branches"])
    expected = [(b["branch_id"], b["branch_kind"], f, b["transmissibility_db"]["first_harmonic"][i],
                 b["transmissibility_db"]["rms"][i], b["stable"][i], b["largest_multiplier"][i])
                for b in doc["branches"] for i, f in enumerate(b["frequency_hz"])]
    got = list(zip(df.branch_id, df.branch_kind, df.frequency_hz, df.transmissibility_db, df.transmissibility_rms_db,
                   df.stable, df.largest_multiplier))
    assert len(got) == len(expected)
    for g, e in zip(got, expected):
        assert all(_same(x, y) for x, y in zip(g, e)), (g, e)
    bif = fr.bifurcations_dataframe()
    assert list(bif.kind) == [b["kind"] for b in doc["bifurcations"]]
    assert list(bif.frequency_hz) == [b["frequency_hz"] for b in doc["bifurcations"]]
    ax = _axes()
    assert fr.plot(ax=ax) is ax and len(ax.get_lines()) >= len(doc["branches"])


# ------------------------------------------------------------------- the comparison
COMPARE_ARGS = ["traditional", "dmax", "--amplitudes-mm", "5", "--n-frequencies", "3", "--f-min-hz", "1",
                "--f-max-hz", "3", "--direction", "up", "--roads", "iso_E_15mps", "--road-length-m", "75",
                "--jobs", "1", "--no-plots", "--road-seeds", "1"]  # several: tests/test_road_realisations.py


@pytest.fixture(scope="module")
def comparison():
    from qzs_drake.analyses.quarter_car_comparison import _tasks, compare_models
    from qzs_drake.apps.compare import prepare

    _, settings, models = prepare(COMPARE_ARGS)
    calls = []
    result = compare_models(models, settings, jobs=1, progress=lambda d, t, msg: calls.append((d, t, msg)))
    return result, calls, len(_tasks(models, settings))


def test_comparison_json_is_the_commands(comparison, tmp_path):
    from qzs_drake.apps.compare import main

    result, _, _ = comparison
    out = tmp_path / "c.json"
    assert main([*COMPARE_ARGS, "--json", str(out), "-q"]) == 0
    assert out.read_text() == json.dumps(result.to_json_dict(), indent=1, allow_nan=False)


def test_comparison_stays_typed(comparison):
    from qzs_drake.analyses.quarter_car_comparison_result import ModelRuns, ModelSummary
    from qzs_drake.analyses.quarter_car_rig import TransmissibilityCurve
    from qzs_drake.analyses.ride_metrics import RideMetrics

    result, _, _ = comparison
    assert list(result.runs) == ["traditional", "dmax"]
    for runs in result.runs.values():
        assert isinstance(runs, ModelRuns)
        assert all(isinstance(c, TransmissibilityCurve) for c in runs.sweep[5.0].curves)
        assert isinstance(runs.road["iso_E_15mps"].metrics, RideMetrics) and isinstance(runs.bump.metrics, RideMetrics)
    assert all(isinstance(s, ModelSummary) for s in result.summaries.values())


def test_comparison_progress_once_per_task(comparison):
    _, calls, n_tasks = comparison
    assert [(d, t) for d, t, _ in calls] == [(k, n_tasks) for k in range(1, n_tasks + 1)]


def test_comparison_dataframes_hold_the_json_values(comparison):
    result, _, _ = comparison
    doc = json.loads(json.dumps(result.to_json_dict()))["models"]
    summary = result.to_dataframe()
    assert list(summary.model) == list(doc) and len(summary) == 2
    for _, rec in summary.iterrows():
        m = doc[rec["model"]]
        for col in ("equilibrium_stiffness_n_per_mm", "comfort_wk_rms_m_s2", "suspension_travel_rms_mm",
                    "tyre_load_rms_n", "bump_attenuation", "comfort_class", "warnings"):
            assert _same(rec[col], m[col]), col
        band = m["qzs_band_wheel_travel_mm"]
        assert _same(rec["qzs_band_low_wheel_travel_mm"], None if band is None else band[0])
    tr = result.to_dataframe("transmissibility")
    assert set(tr.columns) >= {"model", "amplitude_mm", "direction", "frequency_hz", "rms_ratio",
                               "first_harmonic_ratio",
                               "periodic", "warnings"}
    assert len(tr) == sum(len(c["frequency_hz"]) for m in doc.values() for c in m["transmissibility"]) == 2 * 3
    for (name, a, f, ratio) in zip(tr.model, tr.amplitude_mm, tr.frequency_hz, tr.rms_ratio):
        curve = next(c for c in doc[name]["transmissibility"] if c["amplitude_mm"] == a)
        assert ratio == curve["rms_ratio"][curve["frequency_hz"].index(f)]
    res = result.to_dataframe("resonance")
    assert list(res.frequency_hz) == [doc[n]["resonance"]["5"]["frequency_hz"] for n in res.model]
    roads = result.to_dataframe("roads")
    assert len(roads) == 2 and "comfort_wk_rms_m_s2" in roads.columns and "window_start_s" in roads.columns
    assert list(roads.attenuation) == [doc[n]["roads"]["iso_E_15mps"]["attenuation"] for n in roads.model]
    with pytest.raises(ValueError, match="table"):
        result.to_dataframe("nope")


def test_comparison_plot_and_text(comparison):
    from qzs_drake.analyses.quarter_car_comparison_result import format_table

    result, _, _ = comparison
    ax = _axes()
    assert result.plot(ax=ax) is ax
    assert {ln.get_label() for ln in ax.get_lines()} >= {"traditional up", "dmax up"}
    assert format_table(result) == format_table(result.to_json_dict())


# ------------------------------------------------------------------ ride metrics
@pytest.fixture(scope="module")
def bump():
    from qzs_drake.analyses.ride_metrics import bump_test
    return bump_test(load_model("traditional"), 0.02, duration_s=2.0)


def test_ride_record_dataframe_and_plot(bump):
    rec = bump.record
    df = rec.to_dataframe()
    assert list(df.columns) == ["t_s", "road_m", "z_s_m", "z_u_m", "v_s_m_s", "a_s_m_s2", "a_u_m_s2", "travel_m",
                                "dynamic_tyre_load_n"]
    assert len(df) == len(rec.t_s)
    np.testing.assert_array_equal(df.a_s_m_s2.to_numpy(), rec.a_s_m_s2)
    part = rec.to_dataframe(0.5, 1.0)
    assert part.t_s.min() >= 0.5 - 1e-9 and part.t_s.max() <= 1.0 + 1e-9 and len(part) == int(rec.window(0.5, 1.0).sum())
    fig = Figure()
    axes = fig.subplots(3, 1)
    assert list(rec.plot(axes)) == list(axes) and all(ax.get_lines() for ax in axes)
    assert list(bump.plot(axes)) == list(axes)


def test_ride_metrics_and_bump_dataframes_hold_the_dict_values(bump):
    d = bump.metrics.as_dict()
    df = bump.metrics.to_dataframe()
    assert len(df) == 1
    rec = df.iloc[0]
    for k, v in d.items():
        if k == "window_s":
            assert (rec["window_start_s"], rec["window_end_s"]) == tuple(v)
        else:
            assert _same(rec[k], v), k
    b = bump.to_dataframe().iloc[0]
    assert b["returns_to_equilibrium"] == bump.returns_to_equilibrium
    assert b["final_travel_mm"] == bump.final_travel_mm and b["attenuation"] == d["attenuation"]


def test_comfort_metrics_dataframe():
    from qzs_drake.analyses.iso2631 import comfort_metrics

    fs = 200.0
    t = np.arange(0.0, 20.0, 1.0 / fs)
    m = comfort_metrics(np.sin(2 * np.pi * 4.0 * t), fs)
    df = m.to_dataframe()
    assert len(df) == 1 and {"weighted_rms_m_s2", "vdv_m_s1_75", "mtvv_m_s2", "crest_factor"} <= set(df.columns)
    for k, v in m.to_dict().items():
        assert _same(df.iloc[0][k], v), k


# ------------------------------------------------------------------- calibration
REPORT = {  # the shape of report.json (a hand-written example, not computed)
    "format": "qzs-calibration-report/1", "measurement": "example",
    "error_before": {"transmissibility_error_db": 3.0, "waveform_nrmse": 0.5},
    "error_after": {"transmissibility_error_db": 0.1, "waveform_nrmse": 0.05},
    "runs": [{"file": "a.csv", "error_before_db": 2.0, "error_after_db": 0.1, "nrmse_before": 0.4, "nrmse_after": 0.05,
              "noise_floor_nrmse": 0.04, "broadband_floor_nrmse": 0.03, "frequency_hz": 8.0},
             {"file": "b.csv", "error_before_db": -4.0, "error_after_db": 0.2, "nrmse_before": 0.6,
              "nrmse_after": 0.06, "noise_floor_nrmse": 0.05, "broadband_floor_nrmse": 0.04, "frequency_hz": 4.0}],
    "static_error_before": {"rms_residual_n": 3.0, "nrmse": 0.1},
    "static_error_after": {"rms_residual_n": 0.5, "nrmse": 0.02},
    "static_test": {"file": "static.csv"},
}


def test_calibration_result_dataframe_mapping_and_plot():
    from qzs_drake.analyses.calibration import pipeline
    from qzs_drake.analyses.calibration.result import CalibrationResult

    result = CalibrationResult(REPORT)
    assert result["measurement"] == "example" and set(result) == set(REPORT) and dict(result) == REPORT
    df = result.to_dataframe()
    assert list(df.columns) == ["kind", "file", "f_hz", "phase", "transmissibility_error_db", "nrmse",
                                "noise_floor_nrmse", "broadband_floor_nrmse", "rms_residual_n"]
    assert len(df) == 2 * len(REPORT["runs"]) + 2
    runs = df[df.kind == "run"]
    for run in REPORT["runs"]:
        for phase in ("before", "after"):
            (row,) = runs[(runs.file == run["file"]) & (runs.phase == phase)].itertuples()
            assert row.f_hz == run["frequency_hz"]
            assert row.transmissibility_error_db == run[f"error_{phase}_db"] and row.nrmse == run[f"nrmse_{phase}"]
    static = df[df.kind == "static_test"].set_index("phase")
    assert static.loc["after", "rms_residual_n"] == REPORT["static_error_after"]["rms_residual_n"]
    assert set(static.file) == {"static.csv"} and static.f_hz.isna().all()
    ax = _axes()
    assert result.plot(ax=ax) is ax and len(ax.get_lines()) == 3  # before, after, the zero line
    assert list(ax.get_lines()[0].get_xdata()) == [4.0, 8.0]
    # what calibrate() returns is one (the report's mapping access kept)
    full = pipeline.CalibrationResult(REPORT, None, None, None)
    assert isinstance(full, CalibrationResult) and full["error_after"] == REPORT["error_after"]
    assert full.report is REPORT and len(full.to_dataframe()) == len(df)


# ---------------------------------------------------------------- progress (apps)
def test_progress_bar_rules(monkeypatch):
    from argparse import Namespace

    from qzs_drake.apps import cli

    monkeypatch.setattr(cli, "_stderr_is_terminal", lambda: False)
    assert not cli.show_progress_bar(Namespace(quiet=False, progress=False))
    assert not cli.show_progress_bar(Namespace(quiet=True, progress=True))
    monkeypatch.setattr(cli, "_stderr_is_terminal", lambda: True)
    assert cli.show_progress_bar(Namespace(quiet=False, progress=False)) == (cli._tqdm() is not None)
    assert not cli.show_progress_bar(Namespace(quiet=True, progress=False))
    monkeypatch.setattr(cli, "_tqdm", lambda: None)  # tqdm not installed: no bar, no error
    assert not cli.show_progress_bar(Namespace(quiet=False, progress=True))
    assert cli.progress_bar(Namespace(quiet=False, progress=True)) is None


def test_sweep_command_with_and_without_tqdm(monkeypatch, capsys, tmp_path):
    from qzs_drake.apps import cli
    from qzs_drake.apps.sweep import main

    args = ["seed-000", "--mass-kg", "11.2", "--freqs-hz", "6", "--settle-periods", "2", "--record-periods", "4",
            "--progress", "--json", str(tmp_path / "s.json")]
    pytest.importorskip("tqdm")
    assert main(args) == 0
    err = capsys.readouterr().err
    assert "1/1" in err and "frequency/s" in err  # the tqdm bar, with its rate
    monkeypatch.setattr(cli, "_tqdm", lambda: None)
    assert main(args) == 0
    err = capsys.readouterr().err
    assert "[  1/1]" in err and "frequency/s" not in err  # the command's own progress line


def test_compare_command_progress_bar_and_quiet(capsys, tmp_path):
    from qzs_drake.apps.compare import main

    pytest.importorskip("tqdm")
    args = ["dmax", "traditional", "--no-sweep", "--no-roads", "--no-bump", "--no-plots", "--json", str(tmp_path / "c.json")]
    assert main([*args, "--progress"]) == 0
    err = capsys.readouterr().err
    assert "2/2" in err and "task/s" in err
    assert main([*args, "--progress", "-q"]) == 0
    assert capsys.readouterr().err == ""  # -q: no bar, no lines


def test_calibrate_messages_on_a_bar_count_steps_without_a_total():
    from qzs_drake.apps.calibrate import _bar_progress

    class FakeBar:
        def __init__(self):
            self.calls, self.lines = [], []

        def __call__(self, done, total=None, text=""):
            self.calls.append((done, total))

        def write(self, line):
            self.lines.append(line)

    bar = FakeBar()
    progress = _bar_progress(bar)
    for msg in ("read", "static test", "wrote"):
        progress(msg)
    assert bar.calls == [(1, None), (2, None), (3, None)] and bar.lines == ["read", "static test", "wrote"]


def test_empty_sweep_rows_have_the_columns():
    from qzs_drake.analyses.sweep_rows import SweepRows

    df = SweepRows([], signal_unit="m/s^2").to_dataframe()
    assert len(df) == 0
    assert {"frequency_hz", "transmissibility_db", "output_first_harmonic_m_s2", "warnings"} <= set(df.columns)
