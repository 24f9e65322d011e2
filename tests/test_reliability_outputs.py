"""Nothing half-written, input never touched (issue 8 points 1, 3, 4 and 9): every output
location is probed before anything is computed, outputs are written as one unit, and a
calibration never deletes what it did not write."""

import json
import os
import stat

import pytest

from qzs_drake.analyses.calibration import report as rep
from qzs_drake.apps import calibrate as calibrate_app
from qzs_drake.apps import compare, sweep
from qzs_drake.errors import InputError
from qzs_drake.output_paths import (MANIFEST, OutputTransaction, probe_output_dir, probe_output_file,
                                    replace_folder)

from test_calibration_measurement import write_small

FAST = ["--freqs-hz", "20", "--settle-periods", "2", "--record-periods", "3", "--max-periods", "10", "--quiet"]


def _listing(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


# ------------------------------------------------------------- probing (point 4)
def test_probe_names_the_flag_and_the_problem(tmp_path):
    (tmp_path / "afile").write_text("x")
    cases = [(lambda: probe_output_file(tmp_path / "missing" / "x.json", "--json"), "does not exist"),
             (lambda: probe_output_file(tmp_path / "afile" / "x.json", "--json"), "is a file, not a folder"),
             (lambda: probe_output_file(tmp_path, "--json"), "is a folder"),
             (lambda: probe_output_file(tmp_path / "x.qqq", "--plot", plot=True), "unknown plot format"),
             (lambda: probe_output_file("/proc/qzs-x.json", "--json"), "cannot write"),
             (lambda: probe_output_file(tmp_path / "afile", "--json", inputs=[tmp_path / "afile"]), "is an input"),
             (lambda: probe_output_dir(tmp_path / "afile", "--out"), "is a file"),
             (lambda: probe_output_dir(tmp_path, "--out", inputs=[tmp_path / "afile"]), "holds the input")]
    for call, text in cases:
        with pytest.raises(InputError, match=text) as info:
            call()
        assert str(info.value).startswith(("--json", "--plot", "--out"))
    assert probe_output_file(tmp_path / "fine.svg", "--plot", plot=True).name == "fine.svg"


@pytest.mark.parametrize("flag, value, match", [
    ("--json", "{tmp}", "is a folder"),
    ("--json", "{tmp}/missing_dir/x.json", "does not exist"),
    ("--plot", "{tmp}/missing_dir/x.png", "does not exist"),
    ("--plot", "{tmp}/x.qqq", "unknown plot format"),
])
def test_sweep_refuses_a_bad_output_before_computing(tmp_path, capsys, monkeypatch, flag, value, match):
    monkeypatch.setattr(sweep, "stepped_sine_sweep", lambda *a, **k: pytest.fail("computed before the probe"))
    assert sweep.main(["seed-000", *FAST, flag, value.format(tmp=tmp_path)]) == 2
    assert match in capsys.readouterr().err
    assert _listing(tmp_path) == []


def test_sweep_writes_json_and_plot_as_one_unit(tmp_path, monkeypatch):
    def broken_plot(doc, path, ax=None):
        open(path, "w").write("half a plot")
        raise RuntimeError("plot failed")

    monkeypatch.setattr(sweep, "plot", broken_plot)
    js, png = tmp_path / "s.json", tmp_path / "s.png"
    assert sweep.main(["seed-000", *FAST, "--json", str(js), "--plot", str(png)]) == 3
    assert _listing(tmp_path) == []  # the JSON was not written either, no temporaries left


def test_outputs_get_normal_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        with OutputTransaction() as tx:
            tx.write_text(tmp_path / "a.json", "{}")
        out = replace_folder(tmp_path / "cal", lambda tmp: (tmp / "report.json").write_text("{}"), "calibrate")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.json").stat().st_mode) == 0o644
    assert stat.S_IMODE(out.stat().st_mode) == 0o755


def test_transaction_leaves_nothing_on_error(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        with OutputTransaction() as tx:
            tx.write_text(tmp_path / "a.json", "{}")
            tx.path(tmp_path / "b.png").write_text("x")
            raise KeyboardInterrupt
    assert _listing(tmp_path) == []


@pytest.mark.parametrize("args, match", [(["--json", "{tmp}"], "--json"), (["--out", "{tmp}/afile"], "--out")])
def test_compare_refuses_a_bad_output_before_computing(tmp_path, capsys, monkeypatch, args, match):
    (tmp_path / "afile").write_text("x")
    monkeypatch.setattr(compare, "compare_models", lambda *a, **k: pytest.fail("computed before the probe"))
    assert compare.main(["dmax", "--quiet", *[a.format(tmp=tmp_path) for a in args]]) == 2
    assert match in capsys.readouterr().err
    assert _listing(tmp_path) == ["afile"]


# ------------------------------------------------------- calibrate (points 1, 4)
def _earlier_output(folder):
    return replace_folder(folder, lambda tmp: (tmp / "report.json").write_text(
        json.dumps({"format": rep.REPORT_FORMAT})), "calibrate")


def test_calibrate_never_deletes_a_measurement_inside_its_out_folder(tmp_path, capsys):
    # issue 8 point 1: MEAS inside an earlier output X, then calibrate MEAS --out X deleted MEAS
    x = _earlier_output(tmp_path / "X")
    meas = write_small(x / "MEAS")
    before = _listing(meas)
    assert calibrate_app.main([str(meas), "--out", str(x), "--quiet"]) == 2
    assert "holds the input" in capsys.readouterr().err
    assert _listing(meas) == before
    # the library's writer refuses too (meta.json is not a calibration file), before any swap
    with pytest.raises(InputError, match="MEAS/meta.json"):
        rep.write_atomically(x, lambda tmp: None)
    assert _listing(meas) == before


@pytest.mark.parametrize("where", ["inside", "same", "parent-is-file", "cwd"])
def test_calibrate_refuses_overlapping_or_unusable_out(tmp_path, capsys, monkeypatch, where):
    meas = write_small(tmp_path / "m")
    (tmp_path / "afile").write_text("x")
    out = {"inside": meas / "out", "same": meas, "parent-is-file": tmp_path / "afile" / "out",
           "cwd": tmp_path / "work"}[where]
    if where == "cwd":
        out.mkdir()
        monkeypatch.chdir(out)
        out = "."
    assert calibrate_app.main([str(meas), "--out", str(out), "--quiet"]) == 2
    assert "--out" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["m", "afile"] + (["work"] if where == "cwd" else []))


def test_calibrate_replaces_only_its_own_files(tmp_path):
    x = _earlier_output(tmp_path / "X")
    assert json.loads((x / MANIFEST).read_text())["files"] == ["report.json"]
    replace_folder(x, lambda tmp: (tmp / "report.json").write_text("{}"), "calibrate")  # its own: replaced
    (x / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="notes.txt"):
        replace_folder(x, lambda tmp: None, "calibrate")
    assert (x / "notes.txt").read_text() == "mine"


# --------------------------------------------------- run names that collide (point 3)
@pytest.mark.parametrize("names, match", [
    (["x.csv", "before/x.csv"], "folder named 'before'"),
    (["b.csv", "waveforms.png"], "writes a file of this name"),
    (["b.csv", "report.json"], "must be a file name inside the measurement folder"),
    (["b.csv", "model.json"], "writes a file of this name"),
    (["b.csv", "static.csv"], "writes a file of this name"),
    (["X.csv", "x.csv"], "same file as 'X.csv' once normalised"),
    (["./a.csv", "a.csv"], "listed twice"),
    (["A/x.csv", "a/x.csv"], "same file as 'A/x.csv' once normalised"),
])
def test_run_names_that_collide_in_the_output_are_refused(tmp_path, names, match):
    from qzs_drake.analyses.calibration.measurement import MeasurementError, read_measurement

    folder = write_small(tmp_path / "m")
    meta = json.loads((folder / "meta.json").read_text())
    src = [folder / r["file"] for r in meta["runs"]]
    for run, name, path in zip(meta["runs"], names, src):
        target = folder / name
        target.parent.mkdir(parents=True, exist_ok=True)
        if not target.exists():
            target.write_bytes(path.read_bytes())
        run["file"] = name
    (folder / "meta.json").write_text(json.dumps(meta, indent=1))
    with pytest.raises(MeasurementError, match=match) as info:
        read_measurement(folder)
    assert "meta.json: line" in str(info.value) and "runs[1].file" in str(info.value)


# ------------------------------------------------------ --json PATH or - (issue 11.5)
def test_json_to_a_path_or_stdout_in_every_command(tmp_path, capsys):
    from qzs_drake.apps import linearize

    assert linearize.main(["seed-000", "--json", str(tmp_path / "lin.json")]) == 0
    assert json.loads((tmp_path / "lin.json").read_text())["mass_kg"] == 10.7
    assert linearize.main(["seed-000", "--json", "-"]) == 0
    assert json.loads(capsys.readouterr().out)["mass_kg"] == 10.7
    assert compare.main(["dmax", "--no-sweep", "--no-roads", "--no-bump", "--no-plots", "--json", "-", "--quiet"]) == 0
    assert "dmax" in json.loads(capsys.readouterr().out)["models"]
    meas = write_small(tmp_path / "m")
    for where in (meas / "r.json", tmp_path / "out" / "r.json"):
        assert calibrate_app.main([str(meas), "--out", str(tmp_path / "out"), "--json", str(where), "--quiet"]) == 2
        assert "--json" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lin.json", "m"]


def test_library_calibrate_refuses_an_overlapping_out_dir_before_computing(tmp_path, monkeypatch):
    """calibrate(MEAS, OUT) from Python, with MEAS inside an earlier output OUT: refused up front
    (InputError naming out_dir) and MEAS is untouched, as from the command line."""
    import pytest

    from qzs_drake.analyses.calibration import pipeline
    from qzs_drake.errors import InputError
    from test_calibration_measurement import write_small

    out = tmp_path / "out"
    meas = write_small(out / "meas")
    before = _listing(meas)
    monkeypatch.setattr(pipeline, "declared_spec", lambda m: (_ for _ in ()).throw(AssertionError("computed")))
    with pytest.raises(InputError, match="out_dir"):
        pipeline.calibrate(meas, out)
    assert _listing(meas) == before
