"""Running studies: results against the seed, executors agree exactly, resume recomputes
nothing it had, a failing design is recorded, output folders are safe, CLI exit codes."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from qzs_drake.analyses.study import parse_study, run_study
from qzs_drake.analyses.study import runner as runner_module
from qzs_drake.analyses.study.executors import DaskStudyExecutor, ProcessPoolStudyExecutor, SerialExecutor
from qzs_drake.analyses.study.frequency_response import register_frequency_response_backend
from qzs_drake.apps.study import main
from qzs_drake.params.quarter_car_params import load_quarter_car_parameters

from linkage_exact import wheel_rate_at_rest

ROOT = Path(__file__).resolve().parents[1]


def grid_study(masses, outputs=None, path="my.json", targets=()):
    return parse_study(json.dumps({
        "schema": "qzs-study/1", "name": "t", "model": "seed-000",
        "variables": [{"path": "mass_kg", "values": list(masses)}], "sampling": {"method": "grid"},
        "outputs": outputs or {"statics": {"n_points": 201}}, "targets": list(targets)}, indent=1), path)


@pytest.fixture
def count_evaluations(monkeypatch):
    """Counts the designs evaluated in this process (serial executor)."""
    calls = []
    real = runner_module.evaluate_design

    def counting(task):
        calls.append(task["index"])
        return real(task)

    monkeypatch.setattr(runner_module, "evaluate_design", counting)
    return calls


def test_results_reproduce_the_seed_digest():
    # seed digest: 10.7 kg -> 24.53 N/mm, 7.620 Hz; 11.2 kg -> 9.34 N/mm, 4.60 Hz (seed force form)
    study = grid_study([10.7, 11.2], {"statics": {"n_points": 201}, "linear": {}})
    t = run_study(study).table.set_index("mass_kg")
    assert list(t["status"]) == ["ok", "ok"]
    assert t.loc[10.7, "statics.tangent_stiffness_n_per_mm"] == pytest.approx(24.53, abs=0.01)
    assert t.loc[10.7, "linear.undamped_natural_frequency_hz"] == pytest.approx(7.620, abs=0.002)
    assert t.loc[11.2, "linear.tangent_stiffness_n_per_mm"] == pytest.approx(9.34, abs=0.01)
    assert t.loc[11.2, "linear.undamped_natural_frequency_hz"] == pytest.approx(4.60, abs=0.01)
    # load 10.7 g = 104.97 N: one stable equilibrium, no snap-through for h/t 1.41 (< 1.4164, seed form)
    assert t.loc[10.7, "statics.load_n"] == pytest.approx(10.7 * 9.81)
    assert t.loc[10.7, "statics.n_stable_equilibria"] == 1 and t.loc[10.7, "statics.n_snap_through"] == 0


def test_a_failing_design_is_recorded_and_the_study_goes_on():
    def backend(model, params, options):
        if params.mass_kg > 11.0:
            raise RuntimeError("test backend: diverged")
        f = np.array(options["frequencies_hz"])
        return f, -20.0 * np.log10(f)

    register_frequency_response_backend("test_failing", backend)
    study = grid_study([10.7, 11.2, 10.9], {"statics": {"n_points": 101}, "frequency_response": {
        "backend": "test_failing", "frequencies_hz": [0.5, 1.0, 2.0, 4.0], "amplitude_mm_pk_pk": 0.1,
        "t_at_hz": [2.0]}}, targets=[
        {"label": "statics", "conditions": [{"output": "statics.load_n", "min": 0}]},
        {"label": "response", "conditions": [{"output": "frequency_response.peak_transmissibility_db", "min": 0}]}])
    res = run_study(study, executor=SerialExecutor())
    t = res.table.set_index("mass_kg")
    assert list(res.table["status"]) == ["ok", "failed", "ok"]
    assert "frequency_response: RuntimeError: test backend: diverged" in t.loc[11.2, "error"]
    # T = 1/f: 0 dB at 1 Hz; peak at the first frequency (0.5 Hz, +6.02 dB); T(2 Hz) = -6.02 dB
    assert t.loc[10.7, "frequency_response.isolation_start_frequency_hz"] == pytest.approx(1.0)
    assert t.loc[10.7, "frequency_response.transmissibility_db_at_2hz"] == pytest.approx(-6.0206, abs=1e-4)
    assert res.summary["status_counts"] == {"ok": 2, "failed": 1}
    # the failed design's statics were computed before its frequency response failed: they count
    assert t.loc[11.2, "groups_computed"] == "statics" and t.loc[11.2, "statics.load_n"] > 0
    statics_target, response_target = res.summary["targets"]
    assert (statics_target["n_ok"], statics_target["n_meeting"]) == (3, 3)
    assert (response_target["n_ok"], response_target["n_not_ok"]) == (2, 1)


def test_interrupted_study_resumes_and_recomputes_nothing_it_had(tmp_path, count_evaluations):
    study = grid_study([10.6, 10.7, 10.8, 10.9, 11.0, 11.1, 11.2])
    out = tmp_path / "out"

    def stop_after_three(done, total, record):
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(study, out, progress=stop_after_three)
    assert len(count_evaluations) == 3
    again = run_study(study, out)
    assert (again.computed, again.from_cache) == (4, 3)
    assert len(count_evaluations) == 7 and sorted(count_evaluations) == list(range(7))
    fresh = run_study(study)
    cols = study.output_columns()
    assert again.table[cols].equals(fresh.table[cols])
    assert (out / "results.csv").is_file() and (out / "summary.json").is_file()
    before = len(count_evaluations)  # the fresh run evaluated its own 7
    third = run_study(study, out)
    assert (third.computed, third.from_cache) == (0, 7) and len(count_evaluations) == before


def _start_cli(path, out):
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    return subprocess.Popen([sys.executable, "-m", "qzs_drake.study", str(path), "--out", str(out), "--workers", "1",
                             "--quiet", "--no-plots"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _wait_for_cache(out, n, timeout_s=60):
    deadline = time.time() + timeout_s
    while time.time() < deadline and len(list(out.glob("cache/*/*.json"))) < n:
        time.sleep(0.05)


def test_interrupted_and_killed_studies_resume(tmp_path, count_evaluations):
    masses = [round(10.0 + 0.05 * k, 2) for k in range(30)]
    path = tmp_path / "grid.json"
    path.write_text(json.dumps({"schema": "qzs-study/1", "name": "kill", "model": "seed-000",
                                "variables": [{"path": "mass_kg", "values": masses}],
                                "sampling": {"method": "grid"}, "outputs": {"statics": {"n_points": 801}}}))
    out = tmp_path / "out"
    proc = _start_cli(path, out)  # Ctrl-C: exit 130, finished designs kept
    _wait_for_cache(out, 3)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and b"interrupted" in err
    first = len(list(out.glob("cache/*/*.json")))
    proc = _start_cli(path, out)  # killed outright, mid-study
    try:
        _wait_for_cache(out, first + 3)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.communicate()
    had = len(list(out.glob("cache/*/*.json")))
    assert first + 3 <= had < len(masses), "the study finished before it could be killed: make it longer"
    again = run_study(path, out)
    assert again.from_cache >= had and len(count_evaluations) == len(masses) - again.from_cache
    assert (again.table["status"] == "ok").all()


def test_dask_local_cluster_gives_exactly_the_local_pool_results():
    study = grid_study([10.7, 10.9, 11.1, 11.2], {"statics": {"n_points": 201}, "linear": {}})
    with ProcessPoolStudyExecutor(2) as pool:
        local = run_study(study, executor=pool).table
    with DaskStudyExecutor(local_workers=2) as dask:
        assert dask.workers == 2
        remote = run_study(study, executor=dask).table
        batched = run_study(study, executor=dask, batch_size=3).table  # 2 tasks: 3 designs and 1
        with DaskStudyExecutor(address=dask.client.scheduler.address) as remote_client:  # --scheduler tcp://...
            by_address = run_study(study, executor=remote_client).table
    cols = study.output_columns() + ["status", "key"]
    assert local[cols].equals(remote[cols])
    assert local[cols].equals(batched[cols])
    assert local[cols].equals(by_address[cols])
    assert (local["status"] == "ok").all()


def test_output_folder_safety_and_exit_codes(tmp_path, capsys):
    study_file = tmp_path / "s.json"
    study_file.write_text(json.dumps({"schema": "qzs-study/1", "name": "cli", "model": "seed-000",
                                      "variables": [{"path": "mass_kg", "values": [10.7]}],
                                      "sampling": {"method": "grid"}, "outputs": {"statics": {"n_points": 101}}},
                                     indent=1))
    user = tmp_path / "mine"
    user.mkdir()
    (user / "thesis.tex").write_text("precious")
    assert main([str(study_file), "--out", str(user), "--workers", "1"]) == 2
    assert "not a study output folder" in capsys.readouterr().err
    assert sorted(p.name for p in user.iterdir()) == ["thesis.tex"]
    assert main([str(tmp_path / "none.json"), "--out", str(tmp_path / "o")]) == 2
    bad = tmp_path / "bad.json"
    bad.write_text('{"schema": "qzs-study/1",\n "name": 3, "model": "seed-000", "variables": [], "sampling": {},'
                   ' "outputs": {}}')
    assert main([str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "bad.json: line 2: name" in capsys.readouterr().err
    out = tmp_path / "ok"
    assert main([str(study_file), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    assert {"results.csv", "summary.json", "study-manifest.json"} <= {p.name for p in out.iterdir()}
    assert list((out / "plots").glob("*.png"))
    capsys.readouterr()
    # --json -: the summary on stdout, the same as the summary.json written beside the results
    assert main([str(study_file), "--out", str(out), "--workers", "1", "--quiet", "--no-plots", "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["study"] == "cli" and doc["summary"] == json.loads((out / "summary.json").read_text())
    assert main([str(study_file), "--out", str(tmp_path / "o2"), "--json", str(tmp_path / "nodir" / "s.json")]) == 2
    assert "--json" in capsys.readouterr().err and not (tmp_path / "o2").exists()


def test_stepped_sine_backend_reproduces_the_seed_digest():
    # seed digest: 11.2 kg, c 0.2 N s/mm, 0.5 mm pk-pk: first-harmonic T = +3.4 dB at 4 Hz
    study = parse_study(json.dumps({
        "schema": "qzs-study/1", "name": "fr", "model": "seed-000",
        "variables": [{"path": "damping.c_n_s_per_mm", "values": [0.2]}, {"path": "mass_kg", "values": [11.2]}],
        "sampling": {"method": "grid"},
        "outputs": {"frequency_response": {"backend": "stepped_sine", "frequencies_hz": [4.0, 8.0, 12.0],
                                           "amplitude_mm_pk_pk": 0.5, "t_at_hz": [4.0]}}}), "fr.json")
    row = run_study(study).table.iloc[0]
    assert row["status"] == "ok" and row["frequency_response.backend"] == "stepped_sine"
    assert row["frequency_response.transmissibility_db_at_4hz"] == pytest.approx(3.37, abs=0.05)
    assert 4.0 < row["frequency_response.isolation_start_frequency_hz"] < 12.0


def test_quarter_car_k_h_reaches_the_mechanism():
    # dMax strut stiffness where the oblique springs are horizontal, closed form (seed 001 digest):
    # K_min = K_v - 4 K_h (L0 / a - 1), K_v 14.24 N/mm, L0 110.227 mm, a 60 mm
    study = parse_study(json.dumps({
        "schema": "qzs-study/1", "name": "kh", "model": "dmax",
        "variables": [{"path": "suspension.oblique_stiffness_n_per_mm", "values": [4.2, 4.3]}],
        "sampling": {"method": "grid"}, "outputs": {"statics": {}, "linear": {}}}), "kh.json")
    t = run_study(study).table.set_index("suspension.oblique_stiffness_n_per_mm")
    for k_h in (4.2, 4.3):
        expected = 14.24 - 4 * k_h * (110.227 / 60.0 - 1.0)
        assert t.loc[k_h, "statics.minimum_strut_stiffness_n_per_mm"] == pytest.approx(expected, abs=1e-6)
    # at rest through the linkage's MR(z) (issue 19): MR^2 K(s) + MR' f from the exact kinematics
    rate = wheel_rate_at_rest(load_quarter_car_parameters("dmax")) * 1e-3
    assert t.loc[4.3, "statics.equilibrium_wheel_rate_n_per_mm"] == pytest.approx(rate, rel=1e-3)
    assert (t["status"] == "ok").all() and (t["linear.f1_hz"] > 0).all()
