"""Reading qzs-measurement/1 folders: what is accepted, and every refusal the contract lists
(missing columns, non-uniform or non-increasing time, NaN, a run file that meta.json names
but that is absent, units out of physical range), each naming file and line/column, with
nothing written."""

import json
import math
import shutil
import subprocess
import sys

import numpy as np
import pytest

from qzs_drake.analyses.calibration.measurement import MeasurementError, json_value_positions, read_measurement

FS = 500.0


def write_small(folder, quantity="acceleration", n=400, static=False, spring="stack"):
    """A valid two-run measurement written by hand (no simulation): sines with a phase."""
    folder.mkdir(parents=True, exist_ok=True)
    meta = {"format": "qzs-measurement/1", "description": "hand-written", "sample_rate_hz": FS,
            "mass_kg": 11.0, "gravity_m_s2": 9.81,
            "declared_damping": {"model": "viscous", "c_n_s_per_mm": 0.15}, "runs": []}
    if spring == "stack":
        disk = {"outer_diameter_mm": 34.5, "inner_diameter_mm": 22.4, "thickness_mm": 0.5,
                "cone_height_mm": 0.65, "youngs_modulus_gpa": 200.0, "poisson_ratio": 0.3}
        meta["stack"] = {"arrangement": "series", "springs": [disk, dict(disk)]}
    else:
        meta["spring"] = {"model": "linear", "k_n_per_mm": 1.19}
    for f in (5.0, 10.0):
        t = 12.5 + np.arange(n) / FS
        w = 2 * math.pi * f
        name = f"sine_{int(f):02d}Hz.csv"
        if quantity == "acceleration":
            cols = "time_s,base_acc_m_s2,mass_acc_m_s2"
            data = np.column_stack([t, np.sin(w * t), 0.5 * np.sin(w * t - 0.3)])
        else:
            cols = "time_s,base_disp_mm,mass_disp_mm"
            data = np.column_stack([t, 1.0 + 0.1 * np.sin(w * t), 2.0 + 0.05 * np.sin(w * t - 0.3)])
        np.savetxt(folder / name, data, delimiter=",", header=cols, comments="", fmt=["%.6f", "%.8g", "%.8g"])
        meta["runs"].append({"file": name, "excitation": {"kind": "sine", "frequency_hz": f,
                                                          "amplitude_mm_pk_pk": 0.2}})
    if static:
        d = np.concatenate([np.linspace(0, 1.5, 8), np.linspace(1.5, 0, 8)])
        F = 80 * d - 10 * d ** 2
        np.savetxt(folder / "static.csv", np.column_stack([d, F]), delimiter=",", header="deflection_mm,force_n",
                   comments="", fmt="%.5f")
        meta["static_test"] = {"file": "static.csv"}
    (folder / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    return folder


def replace_line(path, line_no, new_text):
    lines = path.read_text().splitlines()
    lines[line_no - 1] = new_text
    path.write_text("\n".join(lines) + "\n")


def set_cell(path, line_no, column, text):
    """Replace one comma-separated cell (column index) of a file's line (1-based)."""
    cells = path.read_text().splitlines()[line_no - 1].split(",")
    cells[column] = text(cells) if callable(text) else text
    replace_line(path, line_no, ",".join(cells))


def refusal(folder):
    with pytest.raises(MeasurementError) as info:
        read_measurement(folder)
    return info.value


# ------------------------------------------------------------------ accepted
def test_reads_acceleration_records_of_a_disk_stack_rig_in_si(tmp_path):
    m = read_measurement(write_small(tmp_path / "m", static=True))
    assert m.rig == "disk_stack" and len(m.stack) == 2
    assert m.stack.disks[0].cone_height_m == pytest.approx(0.65e-3)
    assert m.model.element("damper").value("c_n_s_per_m") == pytest.approx(150.0)
    assert [r.quantity for r in m.runs] == ["acceleration", "acceleration"]
    assert m.runs[0].time_s[0] == pytest.approx(12.5)
    assert m.runs[1].frequency_hz == 10.0
    assert m.static_test.deflection_m.max() == pytest.approx(1.5e-3)
    assert m.static_test.loading.tolist() == [True] * 8 + [False] * 8


def test_reads_displacement_records_of_a_linear_spring_rig_in_metres(tmp_path):
    m = read_measurement(write_small(tmp_path / "m", quantity="displacement", spring="linear"))
    assert m.rig == "linear_spring" and m.linear_stiffness_n_per_m == pytest.approx(1190.0)
    run = m.runs[0]
    assert run.quantity == "displacement" and run.output_column == "mass_disp_mm"
    assert run.base.mean() == pytest.approx(1.0e-3, rel=1e-3)  # mm -> m, offset kept


def test_file_with_both_pairs_states_errors_on_acceleration(tmp_path):
    folder = write_small(tmp_path / "m")
    path = folder / "sine_05Hz.csv"
    lines = path.read_text().splitlines()
    out = [lines[0] + ",base_disp_mm,mass_disp_mm"] + [ln + ",1.0,2.0" for ln in lines[1:]]
    path.write_text("\n".join(out) + "\n")
    run = read_measurement(folder).runs[0]
    assert run.quantity == "acceleration" and run.base_disp_m is not None


def test_json_positions_give_line_numbers_of_nested_values():
    text = '{\n  "a": 1,\n  "b": [\n    {"c": 2},\n    {"c": 3}\n  ]\n}\n'
    pos = json_value_positions(text)
    line = {k: text.count("\n", 0, v) + 1 for k, v in pos.items()}
    assert line[("a",)] == 2 and line[("b", 1, "c")] == 5


# ------------------------------------------------------------------ refused
def test_missing_column_names_file_line_and_column(tmp_path):
    folder = write_small(tmp_path / "m")
    replace_line(folder / "sine_05Hz.csv", 1, "time_s,base_acc_m_s2,mass_accel")
    err = refusal(folder)
    assert "sine_05Hz.csv" in str(err) and err.line == 1 and "mass_acc_m_s2" in str(err)


def test_non_increasing_time_names_the_line(tmp_path):
    folder = write_small(tmp_path / "m")
    path = folder / "sine_05Hz.csv"
    set_cell(path, 10, 0, path.read_text().splitlines()[8].split(",")[0])
    err = refusal(folder)
    assert err.line == 10 and err.column == "time_s" and "does not increase" in str(err)


def test_non_uniform_time_names_the_line(tmp_path):
    folder = write_small(tmp_path / "m")
    set_cell(folder / "sine_10Hz.csv", 21, 0, lambda cells: f"{float(cells[0]) + 0.3 / FS:.6f}")
    err = refusal(folder)
    assert "sine_10Hz.csv" in str(err) and err.line == 21 and "non-uniform" in str(err)


def test_nan_names_line_and_column(tmp_path):
    folder = write_small(tmp_path / "m")
    set_cell(folder / "sine_05Hz.csv", 7, 2, "nan")
    err = refusal(folder)
    assert err.line == 7 and err.column == "mass_acc_m_s2" and "NaN" in str(err)


def test_empty_cell_is_not_a_number(tmp_path):
    folder = write_small(tmp_path / "m")
    set_cell(folder / "sine_05Hz.csv", 4, 1, "")
    err = refusal(folder)
    assert err.line == 4 and err.column == "base_acc_m_s2"


def test_absent_run_file_named_by_meta_json(tmp_path):
    folder = write_small(tmp_path / "m")
    (folder / "sine_10Hz.csv").unlink()
    err = refusal(folder)
    assert "sine_10Hz.csv" in err.path and "runs[1].file" in str(err) and "does not exist" in str(err)


def test_units_out_of_physical_range(tmp_path):
    folder = write_small(tmp_path / "m")
    set_cell(folder / "sine_05Hz.csv", 12, 2, "12345.0")  # mm/s^2 written as m/s^2
    err = refusal(folder)
    assert err.line == 12 and err.column == "mass_acc_m_s2" and "physical range" in str(err)


def test_meta_values_out_of_range_name_the_line_and_key(tmp_path):
    folder = write_small(tmp_path / "m")
    meta = json.loads((folder / "meta.json").read_text())
    meta["runs"][1]["excitation"]["frequency_hz"] = -4.0
    (folder / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    err = refusal(folder)
    text = (folder / "meta.json").read_text().splitlines()
    assert "runs[1].excitation.frequency_hz" in str(err) and "-4.0" in text[err.line - 1]


def test_meta_json_syntax_error_names_line_and_column(tmp_path):
    folder = write_small(tmp_path / "m")
    (folder / "meta.json").write_text('{\n  "format": "qzs-measurement/1",\n  "mass_kg": 11.0,,\n}\n')
    err = refusal(folder)
    assert err.line == 3 and err.column is not None and "invalid JSON" in str(err)


def test_wrong_format_and_missing_stack_are_refused(tmp_path):
    folder = write_small(tmp_path / "m")
    meta = json.loads((folder / "meta.json").read_text())
    meta["format"] = "qzs-measurement/0"
    (folder / "meta.json").write_text(json.dumps(meta))
    assert "qzs-measurement/1" in str(refusal(folder))
    meta["format"] = "qzs-measurement/1"
    del meta["stack"]
    (folder / "meta.json").write_text(json.dumps(meta))
    assert "'stack'" in str(refusal(folder))


def test_bad_disk_is_refused_with_its_line(tmp_path):
    folder = write_small(tmp_path / "m")
    meta = json.loads((folder / "meta.json").read_text())
    meta["stack"]["springs"][1]["inner_diameter_mm"] = 40.0
    (folder / "meta.json").write_text(json.dumps(meta, indent=2))
    err = refusal(folder)
    assert "springs[1]" in str(err) and err.line is not None


def test_record_shorter_than_a_period_is_refused(tmp_path):
    folder = write_small(tmp_path / "m", n=60)  # 0.12 s: less than one 5 Hz period
    err = refusal(folder)
    assert "one period" in str(err) and "sine_05Hz.csv" in str(err)


def test_sample_rate_that_does_not_match_the_file(tmp_path):
    folder = write_small(tmp_path / "m")
    meta = json.loads((folder / "meta.json").read_text())
    meta["sample_rate_hz"] = 1000.0
    (folder / "meta.json").write_text(json.dumps(meta))
    err = refusal(folder)
    assert err.column == "time_s" and "sample_rate_hz" in str(err)


def test_static_file_direction_column_is_checked(tmp_path):
    folder = write_small(tmp_path / "m", static=True)
    path = folder / "static.csv"
    lines = path.read_text().splitlines()
    n = len(lines) - 1
    dirs = ["loading"] * 8 + ["unloading"] * 8
    dirs[12] = "up"
    path.write_text("\n".join([lines[0] + ",direction"] + [f"{ln},{d}" for ln, d in zip(lines[1:], dirs)]) + "\n")
    err = refusal(folder)
    assert n == 16 and err.line == 14 and err.column == "direction"


def test_run_file_outside_the_folder_is_refused(tmp_path):
    folder = write_small(tmp_path / "m")
    meta = json.loads((folder / "meta.json").read_text())
    meta["runs"][0]["file"] = "../elsewhere.csv"
    (folder / "meta.json").write_text(json.dumps(meta))
    assert "inside the measurement folder" in str(refusal(folder))


# ------------------------------------------------------- nothing half-written
def _cli(*args):
    return subprocess.run([sys.executable, "-m", "qzs_drake.calibrate", *map(str, args)], capture_output=True,
                          text=True, timeout=300)


def test_cli_refuses_bad_input_and_writes_nothing(tmp_path):
    folder = write_small(tmp_path / "m")
    set_cell(folder / "sine_05Hz.csv", 7, 2, "nan")
    out = tmp_path / "out"
    proc = _cli(folder, "--out", out)
    assert proc.returncode == 2
    assert "sine_05Hz.csv: line 7, column mass_acc_m_s2" in proc.stderr
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["m"]  # no temporary folder left either


def test_cli_refuses_to_overwrite_a_folder_that_is_not_a_calibration_output(tmp_path):
    folder = write_small(tmp_path / "m")
    out = tmp_path / "precious"
    out.mkdir()
    (out / "thesis.tex").write_text("do not delete")
    proc = _cli(folder, "--out", out)
    assert proc.returncode == 2 and "refusing to overwrite" in proc.stderr
    assert (out / "thesis.tex").read_text() == "do not delete"


def test_error_while_writing_leaves_no_output(tmp_path, monkeypatch):
    from qzs_drake.analyses.calibration import report as rep

    def broken(tmp):
        (tmp / "report.json").write_text("{}")
        raise RuntimeError("disk full")

    out = tmp_path / "out"
    with pytest.raises(RuntimeError, match="disk full"):
        rep.write_atomically(out, broken)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_error_while_writing_keeps_the_previous_output(tmp_path):
    from qzs_drake.analyses.calibration import report as rep

    out = tmp_path / "out"
    rep.write_atomically(out, lambda tmp: (tmp / "report.json").write_text(json.dumps({"format": rep.REPORT_FORMAT})))

    def broken(tmp):
        raise ValueError("plot failed")

    with pytest.raises(ValueError):
        rep.write_atomically(out, broken)
    assert json.loads((out / "report.json").read_text())["format"] == rep.REPORT_FORMAT
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    shutil.rmtree(out)


def test_declared_mass_the_stack_cannot_carry_is_refused_before_anything_runs(tmp_path):
    folder = write_small(tmp_path / "m")
    meta = json.loads((folder / "meta.json").read_text())
    meta["mass_kg"] = 60.0  # the stack carries about 111 N at most near flat
    (folder / "meta.json").write_text(json.dumps(meta))
    proc = _cli(folder, "--out", tmp_path / "out")
    assert proc.returncode == 2 and "meta.json" in proc.stderr and "cannot carry" in proc.stderr
    assert not (tmp_path / "out").exists()
