"""The public synthetic-measurement generator (qzs_drake.analyses.synthetic).

Checked against what does not come from the generator: the contract's reader, the Drake
stepped sine (analyses.stepped_sine), closed forms of the linear base-excited oscillator
(m z'' + c z' + k z = m a_b: relative motion in quadrature with the base acceleration at
omega = sqrt(k/m); absolute damping T = k / (k - m w^2 + i c_a w)), and the static test's
closed forms (k D +- F_c; DIN EN 16984's F/(1 -+ w)).
"""

import json
import math

import numpy as np
import pytest

from qzs_drake.analyses.calibration.measurement import read_measurement
from qzs_drake.analyses.harmonics import first_harmonic
from qzs_drake.analyses.synthetic import SyntheticMeasurementConfig, write_synthetic_measurement
from qzs_drake.elements.registry import element_from_document
from qzs_drake.errors import InputError

K_N_PER_MM = 1.19
MASS_KG = 1.0


def linear_dict(c_n_s_per_mm=0.1, **sections):
    """The JSON config of the linear-spring rig (the format's example spring), noise-free by default."""
    cfg = {"model": {"mass_kg": MASS_KG, "spring": {"model": "linear", "k_n_per_mm": K_N_PER_MM},
                     "declared_damping": {"model": "viscous", "c_n_s_per_mm": c_n_s_per_mm}},
           "runs": {"frequencies_hz": [7.0], "amplitude_mm_pk_pk": 1.0, "record_s": 1.0, "settle_s": 1.0},
           "sample_rate_hz": 1000.0}
    cfg.update(sections)
    return cfg


def linear(c_n_s_per_mm=0.1, **sections):
    return SyntheticMeasurementConfig.from_dict(linear_dict(c_n_s_per_mm, **sections))


def harmonic(run, column, f):
    h = first_harmonic(run.time_s, run_column(run, column), f)
    return h.amplitude, h.phase_rad


def run_column(run, column):
    return {"base_acc_m_s2": run.base, "mass_acc_m_s2": run.mass}[column] if column.endswith("acc_m_s2") \
        else {"base_disp_mm": run.base_disp_m, "mass_disp_mm": run.mass_disp_m}[column] * 1e3


def wrap_deg(x):
    return (x + 180.0) % 360.0 - 180.0


# ------------------------------------------------------------------ contract
def test_folder_is_read_by_read_measurement(tmp_path):
    cfg = SyntheticMeasurementConfig.from_dict({
        "model": {"parameters": "seed-000"},
        "effects": [{"effect": "coulomb_friction", "parameters": {"force_n": 1.0, "acts_on": "absolute"}},
                    {"effect": "spring_edge_friction", "parameters": {"w": 0.02}},
                    {"effect": "mass_offset", "parameters": {"mass_kg": 0.3}},
                    {"effect": "spring_mismatch", "parameters": {"disk": 1, "cone_height_mm": 0.69}},
                    {"effect": "sensor_delay", "parameters": {"delay_s": 0.0015}},
                    {"effect": "sensor_gain", "parameters": {"channel": "mass", "gain": 1.02}}],
        "runs": {"frequencies_hz": [5.0, 11.0], "amplitude_mm_pk_pk": 0.4, "record_s": 0.5, "settle_s": 0.5},
        "sensors": {"channels": "both", "acc_noise_rms_m_s2": 0.004, "disp_noise_rms_mm": 0.0005,
                    "mass_disp_offset_mm": 7.5},
        "hum": {"frequency_hz": 60.0, "acc_amplitude_m_s2": 0.01, "harmonic_fractions": [0.3]},
        "drift": {"mass_disp_mm_per_s": 0.001},
        "shaker": {"gain_error_rms": 0.03, "second_harmonic_fraction": 0.05, "third_harmonic_fraction": 0.03},
        "static_test": {"noise_rms_n": 0.3, "cycles": 2}, "seed": 3})
    messages = []
    out = write_synthetic_measurement(cfg, tmp_path / "rig", progress=messages.append)
    m = read_measurement(tmp_path / "rig")
    assert m.warnings == ()
    assert m.mass_kg == 10.7  # the DECLARED mass, not the true 11.0
    assert [d.cone_height_m for d in m.stack.disks] == [0.705e-3, 0.705e-3]  # declared geometry
    assert [r.file for r in m.runs] == ["sine_0050dHz.csv", "sine_0110dHz.csv"]
    assert all(r.quantity == "acceleration" and r.mass_disp_m is not None for r in m.runs)
    assert m.static_test is not None and m.static_test.force_n.size == 24 + 3 * 23
    truth = json.loads((tmp_path / "rig" / "truth.json").read_text())
    assert truth["true_model"]["mass_kg"] == pytest.approx(11.0)
    assert truth["true_model"]["stack"]["springs"][1]["cone_height_mm"] == 0.69
    assert [e["effect"] for e in truth["effects"]][:2] == ["coulomb_friction", "spring_edge_friction"]
    assert len(messages) == 4 and out.folder == tmp_path / "rig"
    assert not [p for p in tmp_path.iterdir() if p.name != "rig"]  # no temporary folder left
    # truth.json's elements are the true RigModel's (the absolute friction between the mass and the ground)
    elements = [element_from_document(e, f"elements[{i}]") for i, e in enumerate(truth["true_model"]["elements"])]
    assert elements == list(out.true_model.elements)
    assert [(e.TYPE, e.between) for e in elements if e.TYPE in ("coulomb", "edge_friction")] == [
        ("coulomb", ("mass", "ground")), ("edge_friction", ("mass", "base"))]


def test_transmissibility_equals_drake_stepped_sine(tmp_path):
    """Noise, hum and distortion off: the generated run's first-harmonic transmissibility
    is the Drake stepped sine's at that frequency (seed-000 with c = 0.2 N s/mm, 0.2 mm pk-pk).

    The response is nonlinear (2nd harmonic 30 % of the first at 7.5 Hz), so the record
    holds whole periods (2 s), as the stepped sine's does.  Tolerance 0.005 dB: 25 times
    the measured difference (0.0002 dB, the stepped sine's accuracy, harmonic_rig)."""
    from qzs_drake.analyses.rig_harmonic import harmonic_rig
    from qzs_drake.analyses.stepped_sine import stepped_sine_sweep
    from qzs_drake.params.model_file import load_model

    freqs = [7.5, 12.0]  # f_n = 7.62 Hz (python -m qzs_drake.linearize seed-000 --c-n-s-per-mm 0.2)
    cfg = SyntheticMeasurementConfig.from_dict({
        "model": {"parameters": "seed-000"},
        "effects": [{"effect": "viscous_damping", "parameters": {"c_n_s_per_mm": 0.15}}],  # 0.05 + 0.15
        "runs": {"frequencies_hz": freqs, "amplitude_mm_pk_pk": 0.2, "record_s": 2.0, "settle_s": 1.0}})
    write_synthetic_measurement(cfg, tmp_path / "rig")
    m = read_measurement(tmp_path / "rig")
    params = load_model("seed-000", c_n_s_per_m=200.0)
    sweep = stepped_sine_sweep(harmonic_rig(params), freqs, 0.1e-3, analyse_components=False)
    for run, point in zip(m.runs, sweep.points):
        t_db = 20.0 * math.log10(harmonic(run, "mass_acc_m_s2", run.frequency_hz)[0]
                                 / harmonic(run, "base_acc_m_s2", run.frequency_hz)[0])
        assert t_db == pytest.approx(point.transmissibility.first_harmonic_db, abs=0.005), run.file
    assert abs(sweep.points[0].transmissibility.first_harmonic_db) > 5.0  # near resonance: a sharp test


def test_hum_line_at_its_frequency_with_its_amplitude(tmp_path):
    hum = {"frequency_hz": 50.0, "acc_amplitude_m_s2": 0.02, "disp_amplitude_mm": 0.001,
           "harmonic_fractions": [0.5]}
    cfg = linear(sensors={"channels": "both"}, hum=hum, runs={"frequencies_hz": [7.0], "amplitude_mm_pk_pk": 1.0,
                                                              "record_s": 2.0, "settle_s": 0.5})
    write_synthetic_measurement(cfg, tmp_path / "hum")
    write_synthetic_measurement(linear(sensors={"channels": "both"}, runs=cfg.as_dict()["runs"]), tmp_path / "quiet")
    (run,) = read_measurement(tmp_path / "hum").runs
    (quiet,) = read_measurement(tmp_path / "quiet").runs
    # 2 s at 1 kHz: 7, 50 and 100 Hz are exact DFT bins, so the fits do not see each other
    for column, amplitude in (("base_acc_m_s2", 0.02), ("mass_acc_m_s2", 0.02),
                              ("base_disp_mm", 0.001), ("mass_disp_mm", 0.001)):
        assert harmonic(run, column, 50.0)[0] == pytest.approx(amplitude, rel=1e-3), column
        assert harmonic(run, column, 100.0)[0] == pytest.approx(0.5 * amplitude, rel=1e-3), column
        assert harmonic(quiet, column, 50.0)[0] < 1e-3 * amplitude, column
        assert harmonic(run, column, 7.0)[0] == pytest.approx(harmonic(quiet, column, 7.0)[0], rel=1e-6)


def test_seed_makes_outputs_reproducible(tmp_path):
    sections = dict(sensors={"channels": "both", "acc_noise_rms_m_s2": 0.01, "disp_noise_rms_mm": 0.001},
                    hum={"frequency_hz": 60.0, "acc_amplitude_m_s2": 0.01},
                    shaker={"gain_error_rms": 0.05, "second_harmonic_fraction": 0.05},
                    static_test={"noise_rms_n": 0.5},
                    runs={"frequencies_hz": [7.0, 9.0], "amplitude_mm_pk_pk": 1.0, "record_s": 0.3, "settle_s": 0.2})
    for name, seed in (("a", 5), ("b", 5), ("c", 6)):
        write_synthetic_measurement(linear(seed=seed, **sections), tmp_path / name)
    files = sorted(p.name for p in (tmp_path / "a").iterdir())
    assert files == ["meta.json", "sine_0070dHz.csv", "sine_0090dHz.csv", "static.csv", "truth.json"]
    for name in files:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    for name in ("sine_0070dHz.csv", "sine_0090dHz.csv", "static.csv"):
        assert (tmp_path / "a" / name).read_bytes() != (tmp_path / "c" / name).read_bytes(), name
    more = dict(sections, runs={**sections["runs"], "frequencies_hz": [7.0, 9.0, 11.0]})
    write_synthetic_measurement(linear(seed=5, **more), tmp_path / "d")  # a run appended: the others keep their draws
    for name in ("sine_0070dHz.csv", "sine_0090dHz.csv", "static.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "d" / name).read_bytes(), name


def test_mass_offset_moves_the_resonance_as_sqrt_k_over_m(tmp_path):
    """m z'' + c z' + k z = m a_b (z = x_b - x): z lags a_b by exactly 90 degrees at
    omega = sqrt(k/m), whatever c.  With 0.44 kg undeclared the quadrature point moves
    from sqrt(k/m) to sqrt(k/(m + 0.44)), 0.833 times lower."""
    k = K_N_PER_MM * 1e3
    f_declared = math.sqrt(k / MASS_KG) / (2 * math.pi)
    f_true = math.sqrt(k / (MASS_KG + 0.44)) / (2 * math.pi)
    cfg = linear(c_n_s_per_mm=0.02, effects=[{"effect": "mass_offset", "parameters": {"mass_kg": 0.44}}],
                 sensors={"channels": "both"},
                 runs={"frequencies_hz": [f_true, f_declared], "amplitude_mm_pk_pk": 1.0, "record_s": 1.0,
                       "settle_s": 2.0})
    write_synthetic_measurement(cfg, tmp_path / "rig")
    at_true, at_declared = read_measurement(tmp_path / "rig").runs
    phases = []
    for run in (at_true, at_declared):
        f = run.frequency_hz
        z = first_harmonic(run.time_s, run.base_disp_m - run.mass_disp_m, f)
        a = first_harmonic(run.time_s, run.base, f)
        phases.append(wrap_deg(math.degrees(z.phase_rad - a.phase_rad)))
    assert phases[0] == pytest.approx(-90.0, abs=0.1)  # 1 % off in frequency is 2.4 degrees here
    assert abs(phases[1] + 90.0) > 20.0  # the declared mass's resonance is far from quadrature


# --------------------------------------------------------------- effects
def test_sensor_delay_and_gain_act_on_the_mass_channel_only(tmp_path):
    """Same seed, so the same base motion: the mass channel is gain times the undelayed
    one and lags it by 360 f delay degrees; the base channel is unchanged."""
    runs = {"frequencies_hz": [9.0], "amplitude_mm_pk_pk": 1.0, "record_s": 1.0, "settle_s": 0.5}
    shaker = {"gain_error_rms": 0.05, "second_harmonic_fraction": 0.05}
    write_synthetic_measurement(linear(runs=runs, shaker=shaker), tmp_path / "plain")
    effects = [{"effect": "sensor_delay", "parameters": {"delay_s": 0.004}},
               {"effect": "sensor_gain", "parameters": {"channel": "mass", "gain": 1.05}}]
    write_synthetic_measurement(linear(runs=runs, shaker=shaker, effects=effects), tmp_path / "skewed")
    (plain,), (skewed,) = read_measurement(tmp_path / "plain").runs, read_measurement(tmp_path / "skewed").runs
    np.testing.assert_array_equal(plain.base, skewed.base)
    a0, p0 = harmonic(plain, "mass_acc_m_s2", 9.0)
    a1, p1 = harmonic(skewed, "mass_acc_m_s2", 9.0)
    assert a1 / a0 == pytest.approx(1.05, rel=1e-5)
    assert wrap_deg(math.degrees(p1 - p0)) == pytest.approx(-360.0 * 9.0 * 0.004, abs=0.01)


def test_absolute_viscous_damping_matches_its_closed_form(tmp_path):
    """A damper to the ground: m x'' + c_a x' + k x = k x_b, |T| = k / |k - m w^2 + i c_a w|."""
    c_a = 2.0  # N s/m
    f = 4.0
    cfg = linear(c_n_s_per_mm=0.0, effects=[{"effect": "viscous_damping",
                                             "parameters": {"c_n_s_per_mm": c_a * 1e-3, "acts_on": "absolute"}},
                                            {"effect": "viscous_damping", "parameters": {"c_n_s_per_mm": 0.02}}],
                 runs={"frequencies_hz": [f], "amplitude_mm_pk_pk": 1.0, "record_s": 1.0, "settle_s": 2.0})
    write_synthetic_measurement(cfg, tmp_path / "rig")
    (run,) = read_measurement(tmp_path / "rig").runs
    k, m, c, w = K_N_PER_MM * 1e3, MASS_KG, 20.0, 2 * math.pi * f
    expected = abs((k + 1j * c * w) / (k - m * w * w + 1j * (c + c_a) * w))
    measured = harmonic(run, "mass_acc_m_s2", f)[0] / harmonic(run, "base_acc_m_s2", f)[0]
    assert measured == pytest.approx(expected, rel=2e-4)
    relative_only = abs((k + 1j * (c + c_a) * w) / (k - m * w * w + 1j * (c + c_a) * w))
    assert abs(measured / relative_only - 1.0) > 0.01


def test_static_test_closed_forms(tmp_path):
    """Static only (runs empty, as the format's Additions allow): a linear spring with
    Coulomb friction gives k D + F_c loading and k D - F_c unloading (signed); a disk
    stack with edge friction F/(1 - w) loading and F/(1 + w) unloading."""
    cfg = linear(effects=[{"effect": "coulomb_friction", "parameters": {"force_n": 2.0}}],
                 runs={"frequencies_hz": []},
                 static_test={"max_deflection_mm": 4.0, "points_per_branch": 9, "zero_offset_mm": 0.3})
    write_synthetic_measurement(cfg, tmp_path / "linear")
    m = read_measurement(tmp_path / "linear")
    st = m.static_test
    assert m.runs == () and st.force_n.size == 17
    D = st.deflection_m - 0.3e-3
    expected = K_N_PER_MM * 1e3 * D + np.where(st.loading, 2.0, -2.0)
    np.testing.assert_allclose(st.force_n, expected, atol=1e-8)
    assert st.force_n[-1] == pytest.approx(-2.0)  # signed: friction pulls while unloading at D = 0

    stack = SyntheticMeasurementConfig.from_dict({
        "model": {"parameters": "seed-000"}, "runs": {"frequencies_hz": []},
        "effects": [{"effect": "spring_edge_friction", "parameters": {"w": 0.03}}],
        "static_test": {"max_deflection_mm": 1.2, "points_per_branch": 7}})
    write_synthetic_measurement(stack, tmp_path / "stack")
    st = read_measurement(tmp_path / "stack").static_test
    up, down = st.force_n[:7], st.force_n[6:][::-1]  # down[0] is D = 0 ... down[6] the turning point
    np.testing.assert_allclose(down[1:6] / up[1:6], (1 - 0.03) / (1 + 0.03), rtol=1e-8)


def test_hysteresis_static_loop_closed_form(tmp_path):
    """Bouc-Wen with n = 1 and shape fraction 0.5 (Ismail et al. 2009, Eqs. 1-2; A = 1,
    beta = gamma = 1 / (2 z_u)), on a linear spring: from rest z = z_u (1 - exp(-D / z_u))
    while loading; unloading dz/dD = 1 while z > 0, then |z| = z_u (1 - exp(-s / z_u)) with s
    the travel since z = 0.  F = k D + k_h z (alpha = 0), signed."""
    k_h, z_u, d_max = 2e3, 0.5e-3, 3e-3  # N/m, m, m
    cfg = linear(effects=[{"effect": "hysteresis", "parameters": {"k_n_per_mm": k_h * 1e-3,
                                                                  "yield_displacement_mm": z_u * 1e3}}],
                 runs={"frequencies_hz": []}, static_test={"max_deflection_mm": d_max * 1e3, "points_per_branch": 31})
    write_synthetic_measurement(cfg, tmp_path / "rig")
    st = read_measurement(tmp_path / "rig").static_test
    D = st.deflection_m
    z_max = z_u * (1.0 - math.exp(-d_max / z_u))
    D_zero = d_max - z_max  # z returns to 0 here while unloading
    z = np.where(st.loading, z_u * (1.0 - np.exp(-D / z_u)),
                 np.where(D >= D_zero, z_max - (d_max - D), -z_u * (1.0 - np.exp(-(D_zero - D) / z_u))))
    expected = K_N_PER_MM * 1e3 * D + k_h * z
    before = st.loading | (D >= D_zero)
    np.testing.assert_allclose(st.force_n[before], expected[before], rtol=0, atol=1e-8)
    # past z = 0 the element's RK4 (hysteretic_path) steps across the kink of |z|: 4.4e-6 N measured
    np.testing.assert_allclose(st.force_n[~before], expected[~before], rtol=0, atol=2e-5)
    assert np.sum(~before) > 10
    assert st.force_n[-1] < -0.5  # signed: the hysteresis pulls back at D = 0


@pytest.mark.parametrize("acts_on", ["relative", "absolute"])
def test_hysteresis_far_from_yield_is_a_spring(tmp_path, acts_on):
    """A Bouc-Wen element whose yield displacement (10 m) is 2e4 times the motion is a linear
    spring k_h about the rest state (z = D - D_rest): in the isolator
    |T| = |k + k_h + i c w| / |k + k_h - m w^2 + i c w|; to the ground |k + i c w| / |k + k_h - m w^2 + i c w|."""
    k_h, f = 500.0, 4.0
    cfg = linear(c_n_s_per_mm=0.02, effects=[{"effect": "hysteresis", "parameters": {
        "k_n_per_mm": k_h * 1e-3, "yield_displacement_mm": 1e4, "acts_on": acts_on}}],
        runs={"frequencies_hz": [f], "amplitude_mm_pk_pk": 1.0, "record_s": 1.0, "settle_s": 2.0})
    result = write_synthetic_measurement(cfg, tmp_path / "rig")
    (run,) = read_measurement(tmp_path / "rig").runs
    k, m, c, w = K_N_PER_MM * 1e3, MASS_KG, 20.0, 2 * math.pi * f
    top = k + k_h if acts_on == "relative" else k
    expected = abs((top + 1j * c * w) / (k + k_h - m * w * w + 1j * c * w))
    measured = harmonic(run, "mass_acc_m_s2", f)[0] / harmonic(run, "base_acc_m_s2", f)[0]
    assert measured == pytest.approx(expected, rel=2e-4)  # nonlinearity ~ motion / z_u = 5e-5
    (bouc_wen,) = result.true_model.elements_of_type("bouc_wen")
    assert bouc_wen.between == ("mass", "base" if acts_on == "relative" else "ground")


# ----------------------------------------------------------------- errors
@pytest.mark.parametrize("change, words", [
    ({"effects": [{"effect": "magic_friction"}]}, ["effects[0].effect", "magic_friction", "coulomb_friction"]),
    ({"effects": [{"effect": "coulomb_friction", "parameters": {"force_n": -1.0}}]}, ["force_n", "> 0.0"]),
    ({"effects": [{"effect": "viscous_damping"}]}, ["effects[0].parameters", "missing", "c_n_s_per_mm"]),
    ({"effects": [{"effect": "hysteresis", "parameters": {"k_n_per_mm": 1.0}}]},
     ["effects[0].parameters", "missing", "yield_displacement_mm"]),
    ({"effects": [{"effect": "hysteresis", "parameters": {"k_n_per_mm": 1.0, "yield_displacement_mm": 0.1,
                                                          "shape_fraction": 1.5}}]}, ["shape_fraction", "<= 1.0"]),
    ({"effects": [{"effect": "coulomb_friction", "parameters": {"force_n": 1.0, "mu": 0.1}}]}, ["exactly one"]),
    ({"effects": [{"effect": "spring_edge_friction", "parameters": {"w": 0.7}}]}, ["w", "<= 0.5"]),
    ({"effects": [{"effect": "spring_mismatch", "parameters": {"disk": 0, "cone_height_mm": 0.6}}]},
     ["spring_mismatch needs a disk stack"]),
    ({"effects": [{"effect": "sensor_gain", "parameters": {"channel": "wheel", "gain": 1.1}}]}, ["channel", "wheel"]),
    ({"effects": [{"effect": "mass_offset", "parameters": {"mass_kg": -2.0}}]}, ["mass_kg", "must be > 0"]),
    ({"runs": {"frequencies_hz": [200.0]}}, ["frequencies_hz[0]", "Nyquist"]),
    ({"runs": {"frequencies_hz": [7.0], "record_s": 0.1}}, ["runs.record_s", "one period"]),
    ({"hum": {"frequency_hz": 50.0, "harmonic_fractions": [0.1] * 20}}, ["hum", "Nyquist"]),
    ({"sensors": {"channels": "laser"}}, ["sensors.channels", "laser"]),
    ({"sensors": {"acc_noise_rms_m_s2": -0.1}}, ["acc_noise_rms_m_s2", ">= 0.0"]),
    ({"shaker": {"second_harmonic_fraction": 2.0}}, ["second_harmonic_fraction", "<= 1.0"]),
    ({"colour": "red"}, ["unknown key", "colour"]),
])
def test_bad_input_is_an_input_error_naming_key_and_bound(tmp_path, change, words):
    with pytest.raises(InputError) as info:
        cfg = SyntheticMeasurementConfig.from_dict({**linear_dict(), **change})
        write_synthetic_measurement(cfg, tmp_path / "out")
    for w in words:
        assert w in str(info.value)
    assert not (tmp_path / "out").exists()


def test_a_config_file_error_names_the_file_and_key(tmp_path):
    from qzs_drake.analyses.synthetic import load_config

    path = tmp_path / "config.json"
    path.write_text(json.dumps(linear_dict(hum={"frequency_hz": 50.0, "acc_amplitude_m_s2": -1.0})))
    with pytest.raises(InputError, match=r"config.json: hum.acc_amplitude_m_s2: must be >= 0.0, got -1.0"):
        load_config(path)


def test_refuses_a_non_empty_folder_unless_told(tmp_path):
    cfg = linear(runs={"frequencies_hz": [7.0], "record_s": 0.2, "settle_s": 0.1})
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    with pytest.raises(InputError, match="not empty"):
        write_synthetic_measurement(cfg, out)
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    write_synthetic_measurement(cfg, out, overwrite=True)
    assert not (out / "keep.txt").exists() and (out / "meta.json").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_config_round_trips_through_json():
    cfg = linear(effects=[{"effect": "quadratic_damping", "parameters": {"c2_n_s2_per_m2": 40.0}}],
                 hum={"frequency_hz": 60.0, "acc_amplitude_m_s2": 0.01}, static_test={"cycles": 2})
    again = SyntheticMeasurementConfig.from_dict(json.loads(json.dumps(cfg.as_dict())))
    assert again.as_dict() == cfg.as_dict()


def test_cli_writes_and_reports_errors_with_exit_codes(tmp_path, capsys):
    from qzs_drake.apps.synthesize import main

    config = tmp_path / "config.json"
    config.write_text(json.dumps(linear_dict(runs={"frequencies_hz": [7.0], "record_s": 0.2, "settle_s": 0.1})))
    assert main([str(config), "--out", str(tmp_path / "rig")]) == 0  # -q prints nothing (issue 18 item 11)
    assert "wrote" in capsys.readouterr().out
    assert read_measurement(tmp_path / "rig").runs[0].file == "sine_0070dHz.csv"
    assert main([str(config), "--out", str(tmp_path / "rig"), "--quiet"]) == 2  # not empty
    assert "error:" in capsys.readouterr().err
    assert main([str(config), "--out", str(tmp_path / "rig"), "--quiet", "--overwrite", "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["runs"] == [{"file": "sine_0070dHz.csv", "frequency_hz": 7.0}] and doc["truth"].endswith("truth.json")
    too_heavy = linear_dict(effects=[{"effect": "mass_offset", "parameters": {"mass_kg": 1e3}}])
    too_heavy["model"] = {"parameters": "seed-000"}
    config.write_text(json.dumps(too_heavy))
    assert main([str(config), "--out", str(tmp_path / "heavy"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "error: true model (mass_kg 1010.7" in err and "Traceback" not in err and "no stable equilibrium" in err
    config.write_text("{")
    assert main([str(config), "--out", str(tmp_path / "broken")]) == 2
    assert "line 1" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["config.json", "rig"]


def test_typed_config_writes_the_same_files_as_its_json_form(tmp_path):
    from qzs_drake.analyses.synthetic import DeclaredModel, RunPlan, SensorSpec, make_effect

    typed = SyntheticMeasurementConfig(
        declared=DeclaredModel.build(MASS_KG, {"model": "viscous", "c_n_s_per_mm": 0.1},
                                     linear_stiffness_n_per_mm=K_N_PER_MM),
        effects=(make_effect("quadratic_damping", c2_n_s2_per_m2=40.0),),
        runs=RunPlan(frequencies_hz=(7.0,), amplitude_mm_pk_pk=1.0, record_s=0.2, settle_s=0.1),
        sensors=SensorSpec(acc_noise_rms_m_s2=0.01), seed=4)
    write_synthetic_measurement(typed, tmp_path / "typed")
    write_synthetic_measurement(SyntheticMeasurementConfig.from_dict(typed.as_dict()), tmp_path / "json")
    for name in ("meta.json", "sine_0070dHz.csv", "truth.json"):
        assert (tmp_path / "typed" / name).read_bytes() == (tmp_path / "json" / name).read_bytes(), name


def test_noise_and_drift_as_configured(tmp_path):
    """White noise of the stated rms (the noise floor NRMSE is sigma / rms of the signal)
    and a linear drift of the stated rate, seen against the clean channel."""
    sigma, rate = 0.05, 0.02
    cfg = linear(sensors={"acc_noise_rms_m_s2": sigma}, drift={"mass_acc_m_s2_per_s": rate},
                 runs={"frequencies_hz": [7.0], "amplitude_mm_pk_pk": 1.0, "record_s": 4.0, "settle_s": 0.5})
    result = write_synthetic_measurement(cfg, tmp_path / "rig")
    (run,) = result.runs
    t = run.columns["time_s"]
    residual = run.columns["mass_acc_m_s2"] - run.clean["mass_acc_m_s2"]
    slope, _ = np.polyfit(t - t[0], residual, 1)
    assert slope == pytest.approx(rate, rel=0.05)  # 4000 samples: slope std 0.05 / (4 s sqrt(4000 / 12)) = 0.0007
    base_noise = run.columns["base_acc_m_s2"] - run.clean["base_acc_m_s2"]
    assert np.std(base_noise) == pytest.approx(sigma, rel=0.05)  # std of 4000 draws: 1.1 %
    signal = run.columns["mass_acc_m_s2"]
    assert result.noise_floor_nrmse() == pytest.approx(np.sqrt(np.mean(residual ** 2)) / np.std(signal))
