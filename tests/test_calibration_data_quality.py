"""Data-quality checks before any model is fitted (issue 18, item 8): a clipped channel, base
and mass columns swapped, a base channel that is not the excitation or not at the declared
amplitude, and a static test with no spread or one direction where both are claimed.  The
format's refusals exit 2 naming file and column; what it allows but is suspicious is warned,
naming the file, the line where it applies and the column.

The data: a clean synthetic measurement (qzs_drake.analyses.synthetic) of the format's
linear-spring rig, then each corruption applied to a copy.  What a test expects (which
runs lie well above the resonance, where the first clipped sample is) is computed here from
the rig's numbers and the corrupted arrays, not taken from the code under test.
"""

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qzs_drake.analyses.calibration import data_quality as dq
from qzs_drake.analyses.calibration.measurement import MeasurementError, read_measurement
from qzs_drake.analyses.calibration.pipeline import missing_resonances
from qzs_drake.analyses.synthetic import SyntheticMeasurementConfig, write_synthetic_measurement
from qzs_drake.apps import calibrate as calibrate_app
from qzs_drake.schemas import first_problem

MASS_KG = 1.0
K_N_PER_MM = 1.19
F_N_HZ = math.sqrt(K_N_PER_MM * 1e3 / MASS_KG) / (2 * math.pi)  # 5.49 Hz, the declared resonance
FREQS = (3.0, 5.0, 12.0, 18.0)
AMPLITUDE_MM = 1.0
REAL = Path(__file__).parent / "data" / "real"


def config(channels="acceleration", freqs=FREQS, record_s=2.0, static=True):
    return SyntheticMeasurementConfig.from_dict({
        "model": {"mass_kg": MASS_KG, "spring": {"model": "linear", "k_n_per_mm": K_N_PER_MM},
                  "declared_damping": {"model": "viscous", "c_n_s_per_mm": 0.02}},
        "runs": {"frequencies_hz": list(freqs), "amplitude_mm_pk_pk": AMPLITUDE_MM, "record_s": record_s,
                 "settle_s": 1.0},
        "sensors": {"channels": channels, "acc_noise_rms_m_s2": 0.003, "disp_noise_rms_mm": 0.0005},
        **({"static_test": {"points_per_branch": 24, "noise_rms_n": 0.01}} if static else {}),
        "sample_rate_hz": 1000.0, "seed": 3})


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    return write_synthetic_measurement(config(), tmp_path_factory.mktemp("dq") / "clean").folder


@pytest.fixture(scope="module")
def clean_both(tmp_path_factory):
    return write_synthetic_measurement(config("both"), tmp_path_factory.mktemp("dq") / "clean_both").folder


def copy(src, tmp_path, name="meas"):
    dst = tmp_path / name
    shutil.copytree(src, dst)
    return dst


def read_csv(path):
    lines = path.read_text().splitlines()
    return lines[0].split(","), np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def write_csv(path, header, data, fmt="%.10g"):
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt=fmt)


def run_file(f_hz):
    return f"sine_{int(round(f_hz * 10)):04d}dHz.csv"


def findings(m, check=None):
    return [f for f in m.data_quality if check is None or f.check == check]


# ------------------------------------------------------------------ clean data
def test_clean_synthetic_measurements_raise_no_doubt(clean, clean_both):
    for folder in (clean, clean_both):
        m = read_measurement(folder)
        assert m.data_quality == () and m.warnings == ()


def test_the_real_rigs_raise_no_doubt():
    """The linkage set has 50 Hz hum as large as the excitation in the base channel at its
    higher runs, and a force that is quantised and flat at its peak: neither is clipping nor
    a base channel that is not the excitation."""
    for name in ("qzs_linkage_isolator", "friction_damper_static"):
        m = read_measurement(REAL / name)
        assert m.data_quality == (), [f.text() for f in m.data_quality]


# ------------------------------------------------------------------ clipping
def first_flat_line(y, level):
    """File line of the first run of >= 3 samples at +-level that does not start the record."""
    at = np.isclose(np.abs(y), level, rtol=0, atol=1e-9 * level)
    i = 1
    while i < y.size:
        if at[i] and not at[i - 1]:
            j = i
            while j < y.size and at[j]:
                j += 1
            if j - i >= 3 and j < y.size:
                return i + 2
            i = j
        i += 1
    raise AssertionError("no flat run")


@pytest.mark.parametrize("column, fraction", [("mass_acc_m_s2", 0.4), ("base_acc_m_s2", 0.4),
                                              ("mass_acc_m_s2", 0.8)])
def test_a_clipped_acceleration_channel_is_warned_naming_file_line_and_column(clean, tmp_path, column, fraction):
    folder = copy(clean, tmp_path)
    path = folder / run_file(5.0)
    header, data = read_csv(path)
    j = header.index(column)
    level = fraction * np.max(np.abs(data[:, j]))
    data[:, j] = np.clip(data[:, j], -level, level)
    write_csv(path, header, data, fmt=["%.9f"] + ["%.10g"] * (len(header) - 1))
    level = float(f"{level:.10g}")
    m = read_measurement(folder)
    clip = findings(m, "clipping")
    assert [(f.file, f.column) for f in clip] == [(path.name, column)]
    assert clip[0].line == first_flat_line(data[:, j], level)
    text = clip[0].text()
    assert text.startswith(f"{path.name}: line {clip[0].line}, column {column}: clipped?")
    assert text in m.warnings


def test_a_clipped_displacement_channel_is_warned(clean_both, tmp_path):
    folder = copy(clean_both, tmp_path)
    path = folder / run_file(12.0)
    header, data = read_csv(path)
    j = header.index("mass_disp_mm")
    mid = 0.5 * (data[:, j].max() + data[:, j].min())
    half = 0.5 * np.ptp(data[:, j])
    data[:, j] = np.clip(data[:, j], mid - 0.5 * half, mid + 0.5 * half)
    write_csv(path, header, data, fmt=["%.9f"] + ["%.10g"] * (len(header) - 1))
    clip = findings(read_measurement(folder), "clipping")
    assert [(f.file, f.column) for f in clip] == [(path.name, "mass_disp_mm")]


def smooth_signal(draw_values):
    """(t, y, amplitude) of a sampled periodic signal: a fundamental and two harmonics."""
    n_per_period, periods, a2, a3, p2, p3, phase = draw_values
    n = int(n_per_period * periods)
    x = 2 * math.pi * np.arange(n) / n_per_period + phase
    y = np.sin(x) + a2 * np.sin(2 * x + p2) + a3 * np.sin(3 * x + p3)
    return y


SIGNALS = st.tuples(st.integers(25, 200), st.integers(2, 6), st.floats(0, 0.3), st.floats(0, 0.3),
                    st.floats(0, 2 * math.pi), st.floats(0, 2 * math.pi), st.floats(0, 2 * math.pi))
QUIET = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@QUIET
@given(values=SIGNALS, lsb_exponent=st.integers(-9, -3), noise=st.sampled_from([0.0, 1.0, 5.0]),
       seed=st.integers(0, 2 ** 16))
def test_a_smooth_quantised_signal_is_never_clipped(values, lsb_exponent, noise, seed):
    """Any smooth extreme (parabolic, or flattened by the harmonics), noise-free or with
    noise, on an ADC of any resolution, is not taken for clipping."""
    y = smooth_signal(values)
    lsb = 10.0 ** lsb_exponent
    y = y + noise * lsb * np.random.default_rng(seed).standard_normal(y.size)
    y = np.round(y / lsb) * lsb
    assert dq.clipped_runs(y, lsb) == []


@QUIET
@given(values=SIGNALS, lsb_exponent=st.integers(-9, -3), fraction=st.floats(0.3, 0.8), seed=st.integers(0, 2 ** 16))
def test_a_signal_clipped_by_its_adc_is_found(values, lsb_exponent, fraction, seed):
    y = smooth_signal(values)
    lsb = 10.0 ** lsb_exponent
    y = y + 0.01 * np.random.default_rng(seed).standard_normal(y.size)
    top, bottom = fraction * y.max(), fraction * y.min()
    y = np.round(np.clip(y, bottom, top) / lsb) * lsb  # the ADC clips, then quantises
    runs = dq.clipped_runs(y, lsb)
    assert {r.extreme for r in runs} == {"maximum", "minimum"}


# ------------------------------------------------------------------ channel roles
def test_swapped_base_and_mass_columns_are_warned_where_physics_tells(clean, tmp_path):
    """Well above the declared resonance (f >= 2 f_n: 12 and 18 Hz) an isolator's mass moves
    less than its base; with the columns swapped the "mass" moves more, and its amplitude is
    the declared one.  Below, the swap shows only where the "base" is off the declared
    amplitude (the resonance, 5 Hz: T ~ 2)."""
    folder = copy(clean, tmp_path)
    for f in FREQS:
        path = folder / run_file(f)
        lines = path.read_text().splitlines()
        lines[0] = "time_s,mass_acc_m_s2,base_acc_m_s2"
        path.write_text("\n".join(lines) + "\n")
    m = read_measurement(folder)
    roles = findings(m, "channel_roles")
    assert [f.file for f in roles] == [run_file(f) for f in FREQS if f >= 2 * F_N_HZ]
    for f in roles:
        assert "base_acc_m_s2" in f.text() and "mass_acc_m_s2" in f.text() and "swapped" in f.text()
    off = {f.file for f in findings(m, "base_amplitude")}
    assert {run_file(f) for f in FREQS if f >= 2 * F_N_HZ} <= off


def test_a_declared_amplitude_far_from_the_measured_one_is_warned_with_its_line(clean, tmp_path):
    folder = copy(clean, tmp_path)
    meta = json.loads((folder / "meta.json").read_text())
    meta["runs"][2]["excitation"]["amplitude_mm_pk_pk"] = AMPLITUDE_MM / 2  # a 0-pk amplitude declared as pk-pk
    meta["runs"][1]["excitation"]["amplitude_mm_pk_pk"] = AMPLITUDE_MM * 1.2  # within what a shaker does
    text = json.dumps(meta, indent=2)
    (folder / "meta.json").write_text(text)
    off = findings(read_measurement(folder), "base_amplitude")
    assert [f.file for f in off] == [meta["runs"][2]["file"]]
    line = next(i + 1 for i, ln in enumerate(text.splitlines())
                if meta["runs"][2]["file"] in ln) + 4  # the amplitude's line in that run's object
    assert "amplitude_mm_pk_pk" in off[0].message and f"meta.json line {line}" in off[0].message
    assert "factor 2" in off[0].message and off[0].column == "base_acc_m_s2"


def test_a_base_channel_that_is_not_the_excitation_is_warned(clean, tmp_path):
    folder = copy(clean, tmp_path)
    path = folder / run_file(12.0)
    header, data = read_csv(path)
    j = header.index("base_acc_m_s2")
    rms = np.std(data[:, j])
    data[:, j] = data[:, j] + 2.0 * rms * np.random.default_rng(0).standard_normal(data.shape[0])  # 1/5 of the power
    write_csv(path, header, data, fmt=["%.9f"] + ["%.10g"] * (len(header) - 1))
    spectrum = findings(read_measurement(folder), "base_spectrum")
    assert [(f.file, f.column) for f in spectrum] == [(path.name, "base_acc_m_s2")]


# ------------------------------------------------------------------ static test
def rewrite_static(folder, d, F):
    np.savetxt(folder / "static.csv", np.column_stack([d, F]), delimiter=",", header="deflection_mm,force_n",
               comments="", fmt="%.10g")


@pytest.mark.parametrize("kind", ["constant_deflection", "deflection_scatter", "constant_force"])
def test_a_static_test_with_no_spread_is_refused_naming_its_column(clean, tmp_path, capsys, kind):
    folder = copy(clean, tmp_path)
    rng = np.random.default_rng(1)
    n = 47
    d, F = np.full(n, 0.5), 0.595 + 0.01 * rng.standard_normal(n)
    if kind == "deflection_scatter":
        d = d + 1e-4 * rng.standard_normal(n)
    if kind == "constant_force":
        d, F = np.linspace(0, 1.0, n), np.full(n, 12.0)
    rewrite_static(folder, d, F)
    with pytest.raises(MeasurementError) as info:
        read_measurement(folder)
    column = "force_n" if kind == "constant_force" else "deflection_mm"
    assert info.value.path.endswith("static.csv") and info.value.column == column
    assert "no spread" in str(info.value)
    out = tmp_path / "out"
    assert calibrate_app.main([str(folder), "--out", str(out), "--quiet", "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "static.csv" in err and f"column {column}" in err and not out.exists()


def test_fit_static_refuses_a_test_with_no_spread_from_the_python_api():
    from qzs_drake.analyses.calibration.measurement import StaticTest
    from qzs_drake.analyses.calibration.static_fit import fit_static
    from qzs_drake.errors import InputError

    n = 10
    st_ = StaticTest("by-hand.csv", np.full(n, 0.5e-3), np.linspace(1.0, 2.0, n), np.ones(n, dtype=bool))
    with pytest.raises(InputError, match="by-hand.csv.*deflection_mm.*no spread"):
        fit_static(st_, linear_stiffness_n_per_m=1190.0)


def test_a_one_way_static_test_claimed_to_load_and_unload_is_warned(clean, tmp_path):
    folder = copy(clean, tmp_path)
    d = np.linspace(0.0, 1.5, 30)
    rewrite_static(folder, d, K_N_PER_MM * d)
    meta = json.loads((folder / "meta.json").read_text())
    assert "unloading" in meta["static_test"]["note"]  # the generator's note: "loading then unloading"
    m = read_measurement(folder)
    assert [(f.file, f.check, f.column) for f in m.data_quality] == [("static.csv", "static_directions",
                                                                      "deflection_mm")]
    # the same file with a note that says it is loading only, as the real linkage set's does
    meta["static_test"]["note"] = "loading only (no unloading branch was recorded)"
    (folder / "meta.json").write_text(json.dumps(meta))
    assert read_measurement(folder).data_quality == ()
    # a direction column that claims both
    labels = ["loading"] * 15 + ["unloading"] * 15
    (folder / "static.csv").write_text("deflection_mm,force_n,direction\n" + "".join(
        f"{x:.6g},{K_N_PER_MM * x:.6g},{lab}\n" for x, lab in zip(d, labels)))
    directions = findings(read_measurement(folder), "static_directions")
    assert [f.column for f in directions] == ["direction"]


# ------------------------------------------------------------------ time column
def test_a_clock_jump_after_line_49_is_refused_at_its_line(clean, tmp_path):
    """Times printed short where they are exact (2.0, 2.001, ...: a writer that drops trailing
    zeros); a 0.3-sample jump after line 49 makes the later times print 4 decimals.  Every
    line's resolution counts, not the first 49 lines'."""
    folder = copy(clean, tmp_path)
    path = folder / run_file(5.0)
    header, data = read_csv(path)
    jump_row = 60  # file line 62
    t = np.round(data[:, 0], 6) + np.where(np.arange(data.shape[0]) >= jump_row, 0.3e-3, 0.0)
    path.write_text(",".join(header) + "\n" + "".join(
        f"{round(float(ti), 6)!r},{b:.10g},{a:.10g}\n" for ti, b, a in zip(t, data[:, 1], data[:, 2])))
    assert len(path.read_text().splitlines()[jump_row].split(",")[0].split(".")[1]) == 3  # short before the jump
    with pytest.raises(MeasurementError) as info:
        read_measurement(folder)
    assert (info.value.line, info.value.column) == (jump_row + 2, "time_s")
    assert info.value.path.endswith(path.name)


# ------------------------------------------------------------------ the report
def test_a_suspect_run_is_not_read_as_a_resonance_the_model_lacks():
    class Run:
        def __init__(self, f):
            self.frequency_hz, self.file = f, f"r{f:g}.csv"

    class E:
        def __init__(self, t, e):
            self.transmissibility_measured, self.error_db = t, e

    runs = [Run(3.0), Run(5.0), Run(8.0)]
    before = [E(1.2, 0.0), E(2.0, 6.0), E(0.9, 0.0)]
    plain = missing_resonances(runs, before, before)
    assert any("a resonance the single-degree-of-freedom model lacks" in s for s in plain)
    suspect = missing_resonances(runs, before, before, suspect={"r5.csv": "clipping in mass_acc_m_s2"})
    assert not any("lacks" in s for s in suspect)
    assert any("r5.csv" in s and "clipping in mass_acc_m_s2" in s for s in suspect)


@pytest.mark.slow
def test_calibrate_carries_the_doubts_into_the_report_and_onto_stderr(tmp_path):
    """End to end, as a user runs it: a clipped mass channel at the resonance is warned on
    stderr and in report.json (warnings, data_quality), and not blamed on the model."""
    folder = write_synthetic_measurement(config(freqs=(3.0, 5.0, 12.0), record_s=1.0, static=False),
                                         tmp_path / "meas").folder
    path = folder / run_file(5.0)
    header, data = read_csv(path)
    level = 0.4 * np.max(np.abs(data[:, 2]))
    data[:, 2] = np.clip(data[:, 2], -level, level)
    write_csv(path, header, data, fmt=["%.9f", "%.10g", "%.10g"])
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "qzs_drake.calibrate", str(folder), "--out", str(out), "--quiet",
                           "--no-plots", "--jobs", "1"], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    assert f"{path.name}: line" in proc.stderr and "column mass_acc_m_s2: clipped?" in proc.stderr
    report = json.loads((out / "report.json").read_text())
    assert first_problem(report, "qzs-calibration-report/1") is None
    assert [(d["check"], d["file"], d["column"]) for d in report["data_quality"]] == [
        ("clipping", path.name, "mass_acc_m_s2")]
    assert any(w.startswith(f"{path.name}: line") for w in report["warnings"])
    assert not any("lacks" in s for s in report["unexplained"])
