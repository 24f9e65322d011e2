"""Property-based tests of the qzs-measurement/1 reader (meta.json, run CSVs, static.csv):
generated valid folders are accepted; every mutation (a dropped column, NaN, inf, reordered
or duplicated lines, a wrong type, truncation, bad encoding, an unknown or misspelt key) is
refused naming the file and the culprit, and ``calibrate`` writes nothing.  The time column
is checked on every line, whatever its printing: a jump of a fraction of a sample anywhere,
or a sample rate that is off, is refused naming the line and ``time_s``."""

import json
import math
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from fuzz_mutations import MUTATIONS, mutate
from qzs_drake.analyses.calibration.measurement import MeasurementError, read_measurement
from qzs_drake.apps import calibrate as calibrate_app

FUZZ = settings(max_examples=30, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


@st.composite
def measurement(draw):
    """A valid folder, described as {name: text} (meta.json, run CSVs, optional static.csv)."""
    fs = draw(st.sampled_from([200.0, 500.0, 1000.0]))
    n = draw(st.integers(64, 200))
    t0 = draw(st.floats(0.0, 100.0))
    quantity = draw(st.sampled_from(["acceleration", "displacement"]))
    freqs = draw(st.lists(st.sampled_from([2.0, 4.0, 5.0, 8.0, 10.0, 20.0]), min_size=1, max_size=3, unique=True))
    n += int(math.ceil(fs / min(freqs)))  # every record spans at least one period
    files = {}
    runs = []
    for f in freqs:
        t = t0 + np.arange(n) / fs
        w = 2 * math.pi * f
        if quantity == "acceleration":
            header, a, b = "time_s,base_acc_m_s2,mass_acc_m_s2", np.sin(w * t), 0.5 * np.sin(w * t - 0.3)
        else:
            header, a, b = "time_s,base_disp_mm,mass_disp_mm", 1 + 0.1 * np.sin(w * t), 2 + 0.05 * np.sin(w * t - 0.3)
        name = f"run_{int(f):02d}Hz.csv"
        files[name] = header + "\n" + "\n".join(f"{ti:.6f},{ai:.8g},{bi:.8g}" for ti, ai, bi in zip(t, a, b)) + "\n"
        runs.append({"file": name, "excitation": {"kind": "sine", "frequency_hz": f, "amplitude_mm_pk_pk": 0.2},
                     "source_file": f"rig.zip:{name}"})  # free bookkeeping keys are kept
    meta = {"format": "qzs-measurement/1", "description": "generated", "sample_rate_hz": fs, "mass_kg": 1.0,
            "gravity_m_s2": 9.81, "spring": {"model": "linear", "k_n_per_mm": draw(st.floats(0.1, 100.0))},
            "declared_damping": {"model": "viscous", "c_n_s_per_mm": 0.01}, "runs": runs}
    if draw(st.booleans()):
        d = np.concatenate([np.linspace(0, 1.5, 6), np.linspace(1.5, 0, 6)])
        files["static.csv"] = "deflection_mm,force_n\n" + "\n".join(f"{x:.5f},{80 * x:.5f}" for x in d) + "\n"
        meta["static_test"] = {"file": "static.csv", "note": "generated"}
    files["meta.json"] = json.dumps(meta, indent=1)
    return files


def _folder(files) -> Path:
    root = Path(tempfile.mkdtemp(prefix="qzs-fuzz-")) / "meas"
    root.mkdir()
    for name, text in files.items():
        (root / name).write_bytes(text if isinstance(text, bytes) else text.encode())
    return root


def _refused(root, must_name, capsys):
    with pytest.raises(MeasurementError) as info:
        read_measurement(root)
    message = str(info.value)
    for text in must_name:
        assert text in message, (must_name, message)
    out = root.parent / "out"
    assert calibrate_app.main([str(root), "--out", str(out), "--quiet", "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and must_name[0] in err
    assert sorted(p.name for p in root.parent.iterdir()) == ["meas"]  # nothing written
    shutil.rmtree(root.parent)
    return message


@FUZZ
@given(files=measurement(), bom=st.booleans(), swap_columns=st.booleans())
def test_valid_folders_are_accepted(files, bom, swap_columns):
    files = dict(files)
    if swap_columns:  # column order does not matter
        name = next(k for k in files if k.startswith("run_"))
        rows = [line.split(",") for line in files[name].splitlines()]
        files[name] = "\n".join(",".join([r[0], r[2], r[1]]) for r in rows) + "\n"
    if bom:
        files = {k: b"\xef\xbb\xbf" + v.encode() for k, v in files.items()}
    m = read_measurement(_folder(files))
    meta = json.loads(files["meta.json"][3:] if bom else files["meta.json"])
    assert len(m.runs) == len(meta["runs"]) and (m.static_test is not None) == ("static_test" in meta)
    assert any("source_file" in w for w in m.warnings)


CSV_MUTATIONS = ("drop_column", "nan", "inf", "swap_rows", "duplicate_row", "duplicate_column", "wrong_type",
                 "truncate", "bad_encoding")


def _mutate_csv(text, kind, draw):
    lines = text.splitlines()
    header = lines[0].split(",")
    k = draw(st.integers(2, len(lines) - 2))  # a data line (1-based line k + 1 in the file)
    col = draw(st.integers(0 if kind != "drop_column" else 1, len(header) - 1))
    cells = lines[k].split(",")
    if kind == "drop_column":
        lines = [",".join(c for j, c in enumerate(line.split(",")) if j != col) for line in lines]
        return "\n".join(lines) + "\n", [header[col], "line 1"]
    if kind in ("nan", "inf", "wrong_type"):
        cells[col] = {"nan": "nan", "inf": "-inf", "wrong_type": "12,5".replace(",", ";")}[kind]
        lines[k] = ",".join(cells)
        return "\n".join(lines) + "\n", [f"line {k + 1}", header[col]]
    if kind == "swap_rows":
        lines[k], lines[k + 1] = lines[k + 1], lines[k]
        first = header[0]
        return "\n".join(lines) + "\n", [f"line {k + 2}" if first == "time_s" else "line"]
    if kind == "duplicate_row":
        lines.insert(k, lines[k])
        return "\n".join(lines) + "\n", [f"line {k + 2}" if header[0] == "time_s" else "line"]
    if kind == "duplicate_column":
        lines[0] = lines[0] + "," + header[1]
        return "\n".join(lines) + "\n", ["appears twice", "line 1"]
    if kind == "truncate":
        cut = lines[k].index(",") + 1
        return "\n".join(lines[:k] + [lines[k][:cut]]) + "\n", [f"line {k + 1}"]
    if kind == "bad_encoding":
        return ("\n".join(lines) + "\n").encode("utf-16"), ["UTF-8"]
    raise ValueError(kind)


@FUZZ
@given(files=measurement(), kind=st.sampled_from(CSV_MUTATIONS), pick=st.data())
def test_every_mutation_of_a_run_csv_is_refused_naming_file_line_and_column(files, kind, pick, capsys):
    name = pick.draw(st.sampled_from(sorted(k for k in files if k.startswith("run_"))))
    files = dict(files)
    files[name], must = _mutate_csv(files[name], kind, pick.draw)
    if kind == "swap_rows" or kind == "duplicate_row":
        must = must + ["time_s"]
    _refused(_folder(files), [name] + must, capsys)


@FUZZ
@given(files=measurement(), kind=st.sampled_from(("drop_column", "nan", "inf", "wrong_type", "truncate",
                                                  "duplicate_column", "bad_encoding")), pick=st.data())
def test_every_mutation_of_static_csv_is_refused(files, kind, pick, capsys):
    if "static.csv" not in files:
        return
    files = dict(files)
    files["static.csv"], must = _mutate_csv(files["static.csv"], kind, pick.draw)
    _refused(_folder(files), ["static.csv"] + must, capsys)


META_REQUIRED = [("format",), ("sample_rate_hz",), ("mass_kg",), ("runs", 0, "file"), ("runs", 0, "excitation"),
                 ("runs", 0, "excitation", "frequency_hz"), ("spring", "k_n_per_mm")]


@FUZZ
@given(files=measurement(), kind=st.sampled_from(MUTATIONS), pick=st.data())
def test_every_mutation_of_meta_json_is_refused_naming_the_key(files, kind, pick, capsys):
    meta = json.loads(files["meta.json"])
    content, what = mutate(meta, kind, lambda n: pick.draw(st.integers(0, n - 1)), META_REQUIRED)
    files = dict(files, **{"meta.json": content})
    _refused(_folder(files), ["meta.json", what], capsys)


@pytest.mark.parametrize("entry, key, match", [
    ("run", "amplitude_mm_pkpk", "did you mean 'amplitude_mm_pk_pk'"),
    ("run", "Frequency-Hz", "did you mean 'frequency_hz'"),
    ("run", "phase_deg", "unknown key 'phase_deg'; allowed keys are"),
    ("entry", "files", "did you mean 'file'"),
    ("static", "fiel", "did you mean 'file'"),
])
def test_misspelt_and_unknown_keys_are_refused_free_keys_kept(entry, key, match, tmp_path):
    from test_calibration_measurement import write_small

    folder = write_small(tmp_path / "m", static=True)
    meta = json.loads((folder / "meta.json").read_text())
    target = {"run": meta["runs"][0]["excitation"], "entry": meta["runs"][0], "static": meta["static_test"]}[entry]
    target[key] = 0.5
    (folder / "meta.json").write_text(json.dumps(meta, indent=1))
    with pytest.raises(MeasurementError, match=match) as info:
        read_measurement(folder)
    assert "meta.json: line" in str(info.value)


# ------------------------------------------------------------------ the time column, every line
TIME_STYLES = ("fixed", "short", "exponent")


@st.composite
def time_column(draw):
    """(sample rate, times, printing style): a uniform grid starting anywhere, printed with
    enough digits to resolve 1 % of a step -- fixed decimals, shortest (trailing zeros
    dropped: exact times print short), or exponent notation."""
    fs = draw(st.sampled_from([100.0, 200.0, 250.0, 500.0, 1000.0, 2000.0, 5000.0]))
    n = draw(st.integers(60, 400))
    t0 = draw(st.one_of(st.just(0.0), st.integers(0, 10 ** 5).map(lambda k: k / fs), st.floats(0.0, 1000.0)))
    style = draw(st.sampled_from(TIME_STYLES))
    return fs, t0 + np.arange(n) / fs, style


def _print_times(t, fs, style):
    decimals = int(math.ceil(-math.log10(0.01 / fs))) + 1  # resolves 1 % of a step
    if style == "fixed":
        return [f"{x:.{decimals}f}" for x in t]
    if style == "short":
        return [repr(round(float(x), decimals)) for x in t]
    digits = decimals + 4  # |t| < 10^4 s: exponent notation with as many decimals as fixed would have
    return [f"{x:.{digits}e}" for x in t]


def _frequency_hz(t):
    """Two periods over the record (a record must span one)."""
    return 2.0 / (t[-1] - t[0])


def _run_text(cells, t):
    w = 2 * math.pi * _frequency_hz(t)
    return "time_s,base_acc_m_s2,mass_acc_m_s2\n" + "".join(
        f"{c},{math.sin(w * x):.8g},{0.5 * math.sin(w * x - 0.3):.8g}\n" for c, x in zip(cells, t))


def _read_times(tmp_dir, text, fs, t):
    from qzs_drake.analyses.calibration.measurement import read_run_file

    path = Path(tmp_dir) / "run.csv"
    path.write_text(text)
    return read_run_file(path, "run.csv", _frequency_hz(t), None, fs)


@settings(max_examples=80, deadline=None)
@given(column=time_column())
def test_uniform_time_in_any_printing_is_accepted(column):
    fs, t, style = column
    with tempfile.TemporaryDirectory() as tmp:
        run = _read_times(tmp, _run_text(_print_times(t, fs, style), t), fs, t)
    assert run.time_s.size == t.size


@settings(max_examples=80, deadline=None)
@given(column=time_column(), where=st.floats(0.0, 1.0), jump=st.floats(0.05, 0.95), sign=st.sampled_from([1, -1]))
@example(column=(1000.0, np.arange(400) / 1000.0, "short"), where=0.13, jump=0.3, sign=1)  # issue 18: line 53
@example(column=(5000.0, 2.0 + np.arange(300) / 5000.0, "short"), where=0.5, jump=0.4, sign=-1)
def test_a_clock_jump_anywhere_is_refused_at_its_line(column, where, jump, sign):
    """A jump of a fraction of a sample, at any line (not only the first 49), in any printing:
    refused naming that line and the time column.  The examples: times printed short where
    they are exact (0.001, 0.002, ...), so the lines before the jump print fewer decimals
    than the jumped ones."""
    fs, t, style = column
    k = 1 + int(where * (t.size - 2))  # data index of the first jumped time (file line k + 2)
    jumped = t + np.where(np.arange(t.size) >= k, sign * jump / fs, 0.0)
    with tempfile.TemporaryDirectory() as tmp:
        with pytest.raises(MeasurementError) as info:
            _read_times(tmp, _run_text(_print_times(jumped, fs, style), jumped), fs, t)
    assert (info.value.line, info.value.column) == (k + 2, "time_s"), str(info.value)


@settings(max_examples=40, deadline=None)
@given(column=time_column(), error=st.floats(0.002, 0.02))
def test_a_sample_rate_that_is_off_is_refused_naming_the_time_column(column, error):
    """Times uniform at a rate 0.2-2 % off meta.json's: over >= 60 samples they drift more
    than 5 % of a step (>= 0.12 steps), wherever that happens."""
    fs, t, style = column
    t = t[0] + (t - t[0]) * (1.0 + error)
    with tempfile.TemporaryDirectory() as tmp:
        with pytest.raises(MeasurementError) as info:
            _read_times(tmp, _run_text(_print_times(t, fs, style), t), fs, t)
    assert info.value.column == "time_s" and "non-uniform time" in str(info.value)
