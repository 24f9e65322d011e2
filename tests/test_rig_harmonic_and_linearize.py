"""Issue 15: the time domain (``analyses.rig_harmonic.harmonic_rig``) and the linearisation
(``analyses.linearization.linearize``) of ANY rig model, and the ``sweep`` / ``linearize``
commands on them.

* a two-body isolator (seed 000's mass on its stack on a 4 kg frame on a 150 N/mm mount):
  the linearisation against a hand-written 2-DOF M, C, K state space, the stepped sine at a
  small amplitude against the linear closed form;
* seed 000 with a Bouc-Wen element: linearised about z = 0 (dz/dt = dD/dt), swept;
* Drake's ``Linearize`` against central finite differences of the diagram's own derivatives
  and outputs, for several models (every element type that can sit at rest);
* sensor gain and delay applied by the rig and by the linear model alike; a calibrated model
  with edge friction, quadratic and absolute damping, gain and delay, and a qzs-model/1 file
  with a polynomial spring besides: through both commands, no element dropped.
"""

import json
import math

import numpy as np
import pytest
from pydrake.systems.primitives import Linearize

from qzs_drake.analyses.linearization import linearize, linearize_disk_stack, operating_point
from qzs_drake.analyses.rig_harmonic import harmonic_rig
from qzs_drake.analyses.stepped_sine import SweepSettings, stepped_sine_sweep
from qzs_drake.apps.linearize import main as linearize_main
from qzs_drake.apps.sweep import main as sweep_main
from qzs_drake.elements.base import SensorTerm
from qzs_drake.elements.registry import make_element
from qzs_drake.elements.sensor_delay import SensorDelay
from qzs_drake.elements.sensor_gain import SensorGain
from qzs_drake.errors import InputError
from qzs_drake.params.model import ISOLATOR_SENSORS, Body, Excitation, RigModel
from qzs_drake.params.model_file import load_model, write_model
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack

from rig_models import stack_isolator

FRAME_KG, MOUNT_N_PER_M, MOUNT_N_S_PER_M = 4.0, 150e3, 500.0  # 150 N/mm, 0.5 N s/mm


def two_body_model():
    """Seed 000's mass (10.7 kg) on its stack and damper, on a frame body on a linear mount to the base."""
    seed = load_model("seed-000")
    elements = (seed.element("stack").renamed(between=("mass", "frame")),
                seed.element("damper").renamed(between=("mass", "frame")),
                make_element("linear_spring", "mount", ("frame", "base"), stiffness_n_per_m=MOUNT_N_PER_M),
                make_element("viscous", "mount_damper", ("frame", "base"), c_n_s_per_m=MOUNT_N_S_PER_M))
    return RigModel("two-body", (Body("mass", 10.7), Body("frame", FRAME_KG)), elements, Excitation("base"),
                    ISOLATOR_SENSORS, ("base_accelerometer", "mass_accelerometer"))


def hand_written_2dof():
    """(M, C, K, base force vector (k, c)) of the two-body rig, written out: the stack's tangent from
    the stack's own statics (it carries the mass alone)."""
    m = 10.7
    k_s = DiskStack(load_model("seed-000").stack.disks).stable_equilibria_for_load(m * 9.81)[0].stack_stiffness_n_per_m
    c_s = 50.0  # seed-000's 0.05 N s/mm
    M = np.diag([m, FRAME_KG])
    K = np.array([[k_s, -k_s], [-k_s, k_s + MOUNT_N_PER_M]])
    C = np.array([[c_s, -c_s], [-c_s, c_s + MOUNT_N_S_PER_M]])
    return M, C, K


def bouc_wen_model():
    return load_model("seed-000").with_element(make_element("bouc_wen", "hysteresis", ("mass", "base"),
                                                            stiffness_n_per_m=2e4, yield_displacement_m=2e-5))


# ------------------------------------------------------------------ two bodies
def test_two_body_linearisation_is_the_hand_written_2dof_model():
    rep = linearize(two_body_model())
    ss = rep.state_space
    assert ss.state_names == ("mass_position_m", "frame_position_m", "mass_velocity_m_s", "frame_velocity_m_s")
    assert ss.input_names == ("base_position_m", "base_velocity_m_s", "base_acceleration_m_s2",
                              "mass_external_force_n", "frame_external_force_n")
    M, C, K = hand_written_2dof()
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    got, want = np.linalg.eigvals(ss.A), np.linalg.eigvals(A)
    got, want = got[np.argsort(np.abs(got))], want[np.argsort(np.abs(want))]
    np.testing.assert_allclose(np.abs(got), np.abs(want), rtol=1e-9)  # the damped eigenfrequencies
    np.testing.assert_allclose(got, want, rtol=1e-9)
    undamped = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * math.pi)
    np.testing.assert_allclose(rep.natural_frequencies_hz, undamped, rtol=1e-9)
    np.testing.assert_allclose(rep.stiffness_matrix_n_per_m, K, rtol=1e-9)
    np.testing.assert_allclose(rep.damping_matrix_n_s_per_m, C, rtol=1e-12, atol=1e-9)
    # the base enters on the frame through the mount: k_f x_b + c_f v_b
    np.testing.assert_allclose(ss.B[3, :2], [MOUNT_N_PER_M / FRAME_KG, MOUNT_N_S_PER_M / FRAME_KG], rtol=1e-12)
    np.testing.assert_allclose(ss.B[2:, 3:], np.diag([1 / 10.7, 1 / FRAME_KG]), rtol=1e-12)
    # statics: the mount carries both weights, the stack the mass's
    assert rep.forces_n["mount"] == pytest.approx((10.7 + FRAME_KG) * 9.81, rel=1e-12)
    assert rep.forces_n["stack"] == pytest.approx(10.7 * 9.81, rel=1e-9)


def _closed_form(f_hz):
    """Mass over base acceleration of the linear 2-DOF rig: (K - w^2 M + i w C) X = (k_f + i w c_f) e_2 X_b."""
    M, C, K = hand_written_2dof()
    out = []
    for f in np.atleast_1d(f_hz):
        w = 2 * math.pi * f
        X = np.linalg.solve(K - w * w * M + 1j * w * C, [0.0, MOUNT_N_PER_M + 1j * w * MOUNT_N_S_PER_M])
        out.append(X[0])
    return np.array(out)


def test_two_body_sweep_at_small_amplitude_is_the_linear_closed_form():
    freqs = [3.0, 15.0, 60.0]  # below, between and above the two modes (7.2, 34 Hz)
    res = stepped_sine_sweep(harmonic_rig(two_body_model()), freqs, 1e-6, "up",
                             SweepSettings(settle_periods=40, record_periods=8))
    H = _closed_form(freqs)
    linear = linearize(two_body_model()).state_space.transmissibility(freqs)
    np.testing.assert_allclose(linear, H, rtol=1e-8)
    for p, h in zip(res.points, H):
        assert p.transmissibility.first_harmonic_db == pytest.approx(20 * math.log10(abs(h)), abs=0.01), p.frequency_hz
        assert p.transmissibility.phase_deg == pytest.approx(math.degrees(np.angle(h)), abs=0.2)
        assert p.periodic_at_forcing_period and p.warnings == ()


def test_two_body_model_runs_through_both_commands(tmp_path, capsys):
    path = tmp_path / "two-body.json"
    write_model(two_body_model(), path)
    out = tmp_path / "lin.json"
    assert linearize_main([str(path), "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["bodies"] == ["mass", "frame"] and len(doc["natural_frequencies_hz"]) == 2
    assert doc["states"] == ["mass_position_m", "frame_position_m", "mass_velocity_m_s", "frame_velocity_m_s"]
    assert doc["full_state_space"]["outputs"] == doc["outputs"]
    M, C, K = hand_written_2dof()
    undamped = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * math.pi)
    np.testing.assert_allclose(doc["natural_frequencies_hz"], undamped, rtol=1e-9)
    sweep_out = tmp_path / "sweep.json"
    assert sweep_main([str(path), "--amplitude-mm", "0.001", "--freqs-hz", "15", "--settle-periods", "40",
                       "--record-periods", "8", "--json", str(sweep_out), "--quiet"]) == 0
    sweep = json.loads(sweep_out.read_text())
    assert [b["name"] for b in sweep["model"]["bodies"]] == ["mass", "frame"]
    assert sweep["model"]["schema"] == "qzs-model/1"
    row = sweep["rows"][0]
    assert row["transmissibility_db"]["first_harmonic"] == pytest.approx(20 * math.log10(abs(_closed_form(15.0)[0])),
                                                                        abs=0.01)
    assert "leave" not in capsys.readouterr().err


# ------------------------------------------------------------------ Bouc-Wen
def test_bouc_wen_linearises_about_z_zero_as_a_spring_through_its_state():
    model = bouc_wen_model()
    rep = linearize_disk_stack(model)
    ss = rep.state_space
    assert ss.state_names == ("mass_position_m", "mass_velocity_m_s", "hysteresis_z_m")
    m, k = 10.7, 2e4
    z = ss.state_names.index("hysteresis_z_m")
    np.testing.assert_allclose(ss.A[z], [0.0, -1.0, 0.0], atol=1e-12)  # dz/dt = dD/dt = v_b - v
    np.testing.assert_allclose(ss.B[z], [0.0, 1.0, 0.0, 0.0], atol=1e-12)
    assert ss.A[1, z] == pytest.approx(k / m, rel=1e-12)  # (1 - alpha) k z on the mass, alpha = 0
    # with the base held: z = -x + const, a spring k beside the stack (the constant: a zero eigenvalue)
    k_s = load_model("seed-000").stack.stable_equilibria_for_load(m * 9.81)[0].stack_stiffness_n_per_m
    assert rep.modes[0]["frequency_hz"] == pytest.approx(math.sqrt((k_s + k) / m) / (2 * math.pi), rel=1e-9)
    assert len(rep.modes) == 1 and any("zero eigenvalue" in n for n in rep.notes)
    assert rep.tangent_stiffness_n_per_mm * 1e3 == pytest.approx(k_s, rel=1e-9)  # alpha k D: 0 at fixed z


def test_bouc_wen_model_sweeps_and_its_hysteresis_shows():
    freqs = [4.0, 12.0]
    settings = SweepSettings(settle_periods=8, record_periods=8)
    with_bw = stepped_sine_sweep(harmonic_rig(bouc_wen_model()), freqs, 0.25e-3, "up", settings)
    without = stepped_sine_sweep(harmonic_rig(load_model("seed-000")), freqs, 0.25e-3, "up", settings)
    for a, b in zip(with_bw.points, without.points):
        assert math.isfinite(a.transmissibility.first_harmonic_db)
        assert abs(a.transmissibility.first_harmonic_db - b.transmissibility.first_harmonic_db) > 0.1


def test_bouc_wen_model_runs_through_both_commands(tmp_path):
    path = tmp_path / "bw.json"
    write_model(bouc_wen_model(), path)
    out = tmp_path / "lin.json"
    assert linearize_main([str(path), "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["states"] == ["mass_position_m", "mass_velocity_m_s", "hysteresis_z_m"]
    assert doc["outputs"] == ["mass_acceleration_m_s2", "stack_force_n", "travel_m"]
    assert "hysteresis_force_n" in doc["full_state_space"]["outputs"]
    assert sweep_main([str(path), "--freqs-hz", "6", "--json", str(tmp_path / "s.json"), "--quiet"]) == 0
    assert json.loads((tmp_path / "s.json").read_text())["model"]["damping_model"] == "viscous+bouc_wen"


# ------------------------------------------------------------------ Linearize = finite differences
def all_effects_model():
    """Seed 000 with every dissipative law, a polynomial spring beside the stack, end stops out of
    contact, and a gain and a delay on the mass accelerometer."""
    return (load_model("seed-000", mu=0.01)
            .with_element(make_element("edge_friction", "edge_friction", ("mass", "base"), friction_coefficient=0.03,
                                       spring="stack"))
            .with_element(make_element("quadratic_damping", "quadratic", ("mass", "base"), c2_n_s2_per_m2=30.0))
            .with_element(make_element("viscous", "ground_damper", ("mass", "ground"), c_n_s_per_m=20.0))
            .with_element(make_element("coulomb", "ground_friction", ("mass", "ground"), friction_force_n=0.2))
            .with_element(make_element("polynomial_spring", "cubic", ("mass", "base"), stiffness_n_per_m=2e3,
                                       k3_n_per_m3=1e9))
            .with_sensor_term("mass_accelerometer", SensorGain({"gain": 1.05}))
            .with_sensor_term("mass_accelerometer", SensorDelay({"delay_s": 2e-3})))


SNAP_STACK = DiskStack([ConedDisk.from_mm(34.5, 22.4, 0.5, 1.3, 200.0), ConedDisk.from_mm(34.5, 22.4, 0.5, 0.4, 200.0)])
FD_MODELS = {
    "seed-000": lambda: load_model("seed-000"),
    "bouc-wen": bouc_wen_model,
    "two-body": two_body_model,
    "branching-stack": lambda: stack_isolator(SNAP_STACK, 5.0),
    "all-effects": all_effects_model,
    "quarter-car-dmax": lambda: load_model("dmax"),
}


def _central_differences(system, context, steps_x, steps_u):
    """(A, B, C, D) of x' = f(x, u), y = g(x, u) by central differences about ``context``."""
    x0 = context.get_continuous_state_vector().CopyToVector()
    u0 = system.get_input_port(0).Eval(context)

    def f_and_g(x, u):
        ctx = context.Clone()
        ctx.SetContinuousState(x)
        system.get_input_port(0).FixValue(ctx, u)
        return (system.EvalTimeDerivatives(ctx).CopyToVector(), system.get_output_port(0).Eval(ctx).copy())

    cols = {"x": [], "u": []}
    for kind, base, steps in (("x", x0, steps_x), ("u", u0, steps_u)):
        for i, h in enumerate(steps):
            plus, minus = base.copy(), base.copy()
            plus[i] += h
            minus[i] -= h
            fp, gp = f_and_g(plus, u0) if kind == "x" else f_and_g(x0, plus)
            fm, gm = f_and_g(minus, u0) if kind == "x" else f_and_g(x0, minus)
            cols[kind].append(((fp - fm) / (2 * h), (gp - gm) / (2 * h)))
    A = np.array([c[0] for c in cols["x"]]).T
    C = np.array([c[1] for c in cols["x"]]).T
    B = np.array([c[0] for c in cols["u"]]).T
    D = np.array([c[1] for c in cols["u"]]).T
    return A, B, C, D


@pytest.mark.parametrize("name", list(FD_MODELS))
def test_linearize_agrees_with_central_differences_of_the_diagram(name):
    model = FD_MODELS[name]()
    system, context, _, _ = operating_point(model)
    lin = Linearize(system, context)
    n = model.n_bodies
    steps_x = [1e-8] * (2 * n) + [1e-10] * model.n_internal_states  # m, m/s; z (m, z_u = 20 um)
    steps_u = [1e-8, 1e-8, 1e-3] + [1e-3] * n  # m, m/s, m/s^2, N
    fd = _central_differences(system, context, steps_x, steps_u)
    for what, exact, numeric in zip("ABCD", (lin.A(), lin.B(), lin.C(), lin.D()), fd):
        exact = np.asarray(exact)
        scale = max(1.0, float(np.max(np.abs(exact))))
        np.testing.assert_allclose(exact, numeric, rtol=1e-6, atol=1e-6 * scale, err_msg=f"{name}: {what}")
    # and the report's state space is that linearisation, rows named
    rep = linearize(model)
    np.testing.assert_allclose(rep.full_state_space.A, lin.A(), rtol=1e-12, atol=0)


# ------------------------------------------------------------------ sensors
def test_sensor_gain_and_delay_are_applied_by_the_rig_and_the_linear_model():
    gain, delay = 1.1, 3e-3
    plain = load_model("seed-000")
    sensed = (plain.with_sensor_term("mass_accelerometer", SensorGain({"gain": gain}))
              .with_sensor_term("mass_accelerometer", SensorDelay({"delay_s": delay})))
    freqs = [4.0, 20.0]
    settings = SweepSettings(settle_periods=40, record_periods=8)
    a = stepped_sine_sweep(harmonic_rig(plain), freqs, 1e-7, "up", settings)
    b = stepped_sine_sweep(harmonic_rig(sensed), freqs, 1e-7, "up", settings)
    for pa, pb, f in zip(a.points, b.points, freqs):
        ta, tb = pa.transmissibility, pb.transmissibility
        for kind in ("first_harmonic_db", "peak_to_peak_db", "rms_db"):  # a delay changes no amplitude
            assert getattr(tb, kind) - getattr(ta, kind) == pytest.approx(20 * math.log10(gain), abs=1e-9)
        lag = (ta.phase_deg - tb.phase_deg) % 360.0
        assert lag == pytest.approx(360.0 * f * delay, abs=1e-9)
    # the linear model applies the same: its transmissibility is the sweep's at this small amplitude
    for rep in (linearize(sensed), linearize_disk_stack(sensed)):
        T = rep.state_space.transmissibility(freqs)
        for p, t in zip(b.points, T):
            assert p.transmissibility.first_harmonic_db == pytest.approx(20 * math.log10(abs(t)), abs=0.01)
            assert p.transmissibility.phase_deg == pytest.approx(math.degrees(np.angle(t)), abs=0.2)
        assert any("no finite state space" in n for n in rep.notes)
    assert linearize(sensed).full_state_space.output_delays_s == {"mass_accelerometer_m_s2": delay}


class _Filter(SensorTerm):
    TYPE = "made_up_filter"


def test_a_sensor_term_the_rig_cannot_apply_is_refused_by_name():
    model = load_model("seed-000")
    sensor = model.sensor("mass_accelerometer")
    model = model.with_sensor(sensor.__class__(sensor.name, sensor.node, sensor.quantity, (_Filter(),)))
    with pytest.raises(InputError, match=r"mass_accelerometer.*made_up_filter"):
        harmonic_rig(model)


# ------------------------------------------------------------------ a calibrated model
CALIBRATED = {
    "schema": "qzs-calibrated-model/1", "name": "calibrated-with-effects", "mass_kg": 11.2, "force_form": "seed",
    "stack": None,  # seed 000's, filled in below
    "damping": {"model": "viscous+coulomb", "c_n_s_per_mm": 0.2, "mu": 0.002, "velocity_scale_mm_s": 1.0},
    "effects": {"spring_edge_friction": {"w": 0.02}, "quadratic_damping": {"c2_n_s2_per_m2": 40.0},
                "absolute": {"c_n_s_per_mm": 0.02, "friction_force_n": 0.1, "c2_n_s2_per_m2": 5.0},
                "sensor_delay": {"delay_ms": 1.0}, "sensor_gain": {"gain": 1.03}},
}


def _calibrated_file(tmp_path):
    seed = json.loads(open(load_model("seed-000").source).read())
    data = json.loads(json.dumps(CALIBRATED))
    data["stack"] = seed["stack"]
    path = tmp_path / "model.json"
    path.write_text(json.dumps(data, indent=1))
    return path


def test_a_calibrated_model_with_every_effect_goes_through_sweep_and_linearize(tmp_path, capsys):
    path = _calibrated_file(tmp_path)
    model = load_model(path)
    types = sorted(e.TYPE for e in model.elements)
    assert types == ["coulomb", "coulomb", "disk_stack", "edge_friction", "quadratic_damping", "quadratic_damping",
                     "viscous", "viscous"]
    out = tmp_path / "sweep.json"
    assert sweep_main([str(path), "--freqs-hz", "4,20", "--json", str(out), "--quiet"]) == 0
    assert "leave" not in capsys.readouterr().err
    doc = json.loads(out.read_text())
    assert [e["type"] for e in doc["model"]["elements"]] == [e.TYPE for e in model.elements]
    assert doc["signals"]["output_gain"] == pytest.approx(1.03)
    assert doc["signals"]["phase_delay_s"] == pytest.approx(1e-3)
    # the same rig without the effects answers differently
    bare = tmp_path / "bare.json"
    assert sweep_main(["seed-000", "--mass-kg", "11.2", "--c-n-s-per-mm", "0.2", "--freqs-hz", "4,20", "--json",
                       str(bare), "--quiet"]) == 0
    t_eff = [r["transmissibility_db"]["first_harmonic"] for r in doc["rows"]]
    t_bare = [r["transmissibility_db"]["first_harmonic"] for r in json.loads(bare.read_text())["rows"]]
    assert all(abs(a - b) > 0.05 for a, b in zip(t_eff, t_bare))
    lin = tmp_path / "lin.json"
    assert linearize_main([str(path), "--json", str(lin)]) == 0
    rep = json.loads(lin.read_text())
    outputs = rep["full_state_space"]["outputs"]
    for e in model.elements:
        assert f"{e.name}_force_n" in outputs
    notes = " ".join(rep["notes"])
    for text in ("F_c / v_s", "w F_ref / v_s", "linearises to 0 at rest", "no finite state space", "gain 1.03"):
        assert text in notes
    assert "leave" not in capsys.readouterr().err


def test_a_model_file_with_a_polynomial_spring_beside_the_stack(tmp_path):
    path = tmp_path / "all.json"
    write_model(all_effects_model(), path)
    rep = linearize(load_model(path))
    direct = linearize(all_effects_model())
    np.testing.assert_allclose(rep.full_state_space.A, direct.full_state_space.A, rtol=1e-12)
    # the tangent is the stack's plus the cubic's, k + 3 k3 D^2, at the shared static compression
    D = rep.deflections_mm["stack"] * 1e-3
    (st,) = [s for s in load_model("seed-000").stack.enumerate_states(D) if s.internally_stable]
    assert rep.tangent_stiffness_n_per_mm * 1e3 == pytest.approx(st.stack_stiffness_n_per_m + 2e3 + 3e9 * D * D,
                                                                 rel=1e-8)
    assert sweep_main([str(path), "--freqs-hz", "10", "--json", str(tmp_path / "s.json"), "--quiet"]) == 0


def test_a_calibrated_linear_spring_model_with_nonlinear_stiffness_through_both_commands(tmp_path, capsys):
    data = {"schema": "qzs-calibrated-model/1", "name": "calibrated-linear", "mass_kg": 10.0,
            "spring": {"model": "linear", "k_n_per_mm": 20.0},
            "damping": {"model": "viscous", "c_n_s_per_mm": 0.1},
            "effects": {"nonlinear_stiffness": {"k2_n_per_mm2": 0.5, "k3_n_per_mm3": 2.0},
                        "absolute": {"c_n_s_per_mm": 0.01}, "sensor_gain": {"gain": 0.98}}}
    path = tmp_path / "model.json"
    path.write_text(json.dumps(data))
    model = load_model(path)
    assert sorted(e.TYPE for e in model.elements) == ["linear_spring", "polynomial_spring", "viscous", "viscous"]
    lin = tmp_path / "lin.json"
    assert linearize_main([str(path), "--json", str(lin)]) == 0
    rep = json.loads(lin.read_text())
    D = rep["deflections_mm"]["spring"] * 1e-3
    k = 20e3 + 2 * 0.5e6 * D + 3 * 2e9 * D * D  # the spring's k plus the polynomial's tangent, at rest
    assert rep["tangent_stiffness_n_per_mm"] * 1e3 == pytest.approx(k, rel=1e-9)
    assert rep["damping_n_s_per_mm"] == pytest.approx(0.11, rel=1e-12)  # viscous to the base and to ground
    out = tmp_path / "sweep.json"
    assert sweep_main([str(path), "--freqs-hz", "5", "--json", str(out), "--quiet"]) == 0
    assert json.loads(out.read_text())["signals"]["output_gain"] == pytest.approx(0.98)
    assert "leave" not in capsys.readouterr().err


def test_a_quarter_car_model_sweeps_road_to_its_transmissibility_sensors(tmp_path):
    out = tmp_path / "qc.json"
    assert sweep_main(["dmax", "--amplitude-mm", "0.1", "--freqs-hz", "4,10", "--settle-periods", "30",
                       "--record-periods", "8", "--json", str(out), "--quiet"]) == 0
    doc = json.loads(out.read_text())
    assert doc["excitation"]["node"] == "road" and doc["excitation"]["kind"] == "sine road displacement"
    assert (doc["signals"]["input_sensor"], doc["signals"]["output_sensor"]) == load_model("dmax").transmissibility
    # wheel -> chassis displacement at a small road amplitude: the linear model's
    T = linearize(load_model("dmax")).state_space.transmissibility([4.0, 10.0])
    for row, t in zip(doc["rows"], T):
        assert row["transmissibility_db"]["first_harmonic"] == pytest.approx(20 * math.log10(abs(t)), abs=0.01)
        assert row["phase_deg"] == pytest.approx(math.degrees(np.angle(t)), abs=0.2)
