"""Issue 11 point 3: the whole linear model (A, B, C, D, named), its transfer function
against the closed-form SDOF base-excitation transmissibility, scipy / python-control
exports, the JSON keys and the Bode plot."""

import json
import math
import warnings

import numpy as np
import pytest

from qzs_drake.analyses.linearization import INPUT_NAMES, OUTPUT_NAMES, linearize_disk_stack
from qzs_drake.apps.linearize import main as linearize_main
from qzs_drake.params.model_file import load_model

from rig_models import stack_isolator


@pytest.fixture(scope="module")
def report():
    return linearize_disk_stack(load_model("seed-000"))  # 10.7 kg, c 0.05 N s/mm


def _sdof(f_hz, k, c, m):
    """Closed form, base-excited SDOF: |a_m / a_b| = sqrt(k^2 + (c w)^2) / sqrt((k - m w^2)^2 + (c w)^2)."""
    w = 2 * np.pi * np.asarray(f_hz)
    return np.sqrt(k ** 2 + (c * w) ** 2) / np.sqrt((k - m * w ** 2) ** 2 + (c * w) ** 2)


def test_transmissibility_is_the_closed_form_sdof(report):
    params = load_model("seed-000")
    state = params.stack.stable_equilibria_for_load(params.mass_kg * params.gravity_m_s2)[0]
    k = state.stack_stiffness_n_per_m  # statics: 1 / sum(1/k_i), independent of Linearize
    c = params.element("damper").p["c_n_s_per_m"]
    f = np.geomspace(0.5, 100.0, 60)
    T = np.abs(report.state_space.transmissibility(f))
    np.testing.assert_allclose(T, _sdof(f, k, c, params.mass_kg), rtol=1e-9)
    # peak at the damped resonance, ~ 1/(2 zeta) = 10.25 at 7.62 Hz; -40 dB/decade roll-off region
    zeta = c / (2 * math.sqrt(k * params.mass_kg))
    assert np.abs(report.state_space.transmissibility(7.6204)) == pytest.approx(
        math.sqrt(1 + 4 * zeta ** 2) / (2 * zeta), rel=1e-3)


def test_named_channels_and_matrices(report):
    ss = report.state_space
    assert ss.input_names == INPUT_NAMES and ss.output_names == OUTPUT_NAMES
    assert ss.A.shape == (2, 2) and ss.B.shape == (2, 4) and ss.C.shape == (3, 2) and ss.D.shape == (3, 4)
    m = 10.7
    # external force enters as 1/m on the acceleration; the stack force carries -k on x
    assert ss.B[1, INPUT_NAMES.index("external_force_n")] == pytest.approx(1 / m)
    assert -ss.C[1, 0] * 1e-3 == pytest.approx(report.tangent_stiffness_n_per_mm)
    assert ss.C[2].tolist() == [-1.0, 0.0] and ss.D[2, 0] == 1.0  # travel D = x_b - x
    # static compliance: a force F lifts the mass by F / k
    G0 = ss.frequency_response(1e-6, "external_force_n", "travel_m")
    assert G0.real == pytest.approx(-1 / (report.tangent_stiffness_n_per_mm * 1e3), rel=1e-6)
    with pytest.raises(ValueError, match="unknown output"):
        ss.frequency_response(1.0, "external_force_n", "nope")


def test_scipy_and_control_exports(report):
    from scipy import signal

    sys = report.state_space.to_scipy()
    f = np.array([2.0, 7.0, 20.0])
    single = signal.StateSpace(sys.A, sys.B[:, [3]], sys.C[[0]], sys.D[[0], [3]])  # F_ext -> mass acc
    _, H = signal.freqresp(single, w=2 * np.pi * f)
    np.testing.assert_allclose(H, report.state_space.frequency_response(f, "external_force_n"), rtol=1e-10)
    control = pytest.importorskip("control")
    ctl = report.state_space.to_control()
    assert list(ctl.input_labels) == list(INPUT_NAMES)
    assert isinstance(ctl, control.StateSpace)


def test_linearize_json_has_the_state_space(capsys):
    assert linearize_main(["seed-000", "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("A", "B", "C", "D", "inputs", "outputs"):
        assert key in doc
    assert doc["inputs"] == list(INPUT_NAMES) and doc["outputs"] == list(OUTPUT_NAMES)
    assert np.array(doc["D"]).shape == (3, 4)


def test_branching_stack_linearises_on_its_frozen_branch():
    # a stack with branches keeps its branch in abstract state; Linearize gets the frozen variant
    from qzs_drake.physics.coned_disk import ConedDisk
    from qzs_drake.physics.disk_stack import DiskStack

    stack = DiskStack([ConedDisk.from_mm(34.5, 22.4, 0.5, 1.3, 200.0), ConedDisk.from_mm(34.5, 22.4, 0.5, 0.4, 200.0)])
    assert not stack.has_unique_split
    rep = linearize_disk_stack(stack_isolator(stack, 5.0))
    assert rep.tangent_stiffness_n_per_mm == pytest.approx(rep.static_stiffness_n_per_mm, rel=1e-9)


def test_bode_plot_draws_model_and_overlay(report):
    import matplotlib.pyplot as plt  # the test run selects Agg (MPLBACKEND); the library never does

    from qzs_drake.plotting.linear import plot_bode

    fig, (ax, pax) = plt.subplots(2, 1)
    f = np.geomspace(1, 50, 40)
    out_ax, out_pax = plot_bode(report.state_space, f, ax=ax, phase_ax=pax,
                                overlay_frequency_hz=[4.0, 8.0], overlay_db=[3.0, -5.0])
    assert out_ax is ax and out_pax is pax
    model_line, overlay = ax.get_lines()
    np.testing.assert_allclose(model_line.get_ydata(), report.state_space.transmissibility_db(f))
    assert overlay.get_xdata().tolist() == [4.0, 8.0]
    plt.close(fig)


# ---------------------------------------------------------------- issue 18 item 1: the transmissibility as a system
_SHIPPED = ("seed-000", "bouc-wen-isolator", "oblique-spring-isolator", "two-mass-isolator", "traditional", "dmax",
            "paper")


def _grid(ss):
    """Frequencies (Hz) from a tenth of the slowest mode to ten times the fastest."""
    lam = np.abs(np.linalg.eigvals(ss.A))
    lam = lam[lam > 1e-6 * max(1.0, lam.max())]
    return np.geomspace(lam.min() / (2 * np.pi) / 10, lam.max() / (2 * np.pi) * 10, 80)


def test_the_dead_input_is_said_and_the_transmissibility_is_one_siso_system(report):
    ss = report.state_space
    col = INPUT_NAMES.index("base_acceleration_m_s2")
    # the force system reads the base acceleration, no element uses it: the report says so
    assert not ss.B[:, col].any() and not ss.D[:, col].any()
    assert any("base_acceleration_m_s2" in n and "transmissibility_system" in n for n in report.notes)
    siso = ss.transmissibility_system()
    assert siso.input_names == ("base_acceleration_m_s2",) and siso.output_names == ("mass_acceleration_m_s2",)
    assert siso.B.shape[1] == 1 and siso.C.shape[0] == 1
    f = np.geomspace(0.5, 100.0, 60)
    np.testing.assert_allclose(siso.frequency_response(f, "base_acceleration_m_s2", "mass_acceleration_m_s2"),
                               ss.transmissibility(f), rtol=1e-9)
    np.testing.assert_allclose(siso.transmissibility(f), ss.transmissibility(f), rtol=1e-9)
    # minimal: the two poles of the SDOF, none at 0 (the base's integrators cancelled exactly)
    assert siso.A.shape == (2, 2)
    params = load_model("seed-000")
    k = params.stack.stable_equilibria_for_load(params.mass_kg * params.gravity_m_s2)[0].stack_stiffness_n_per_m
    c = params.element("damper").p["c_n_s_per_m"]
    np.testing.assert_allclose(np.abs(siso.transmissibility(f)), _sdof(f, k, c, params.mass_kg), rtol=1e-9)
    disp = ss.transmissibility_system("displacement")
    assert disp.input_names == ("base_position_m",) and disp.output_names == ("mass_position_m",)
    np.testing.assert_allclose(disp.frequency_response(f, "base_position_m", "mass_position_m"),
                               ss.transmissibility(f), rtol=1e-9)


def test_transmissibility_system_with_scipy_and_python_control(report):
    from scipy import signal

    ss = report.state_space
    f = np.geomspace(0.5, 100.0, 40)
    w = 2 * np.pi * f
    for quantity in ("acceleration", "displacement"):
        siso = ss.transmissibility_system(quantity)
        with warnings.catch_warnings():  # scipy's freqresp goes through a transfer function and warns on the
            warnings.simplefilter("ignore", signal.BadCoefficients)  # exact leading 0 of a strictly proper one
            _, H = signal.freqresp(siso.to_scipy(), w=w)
        np.testing.assert_allclose(H, ss.transmissibility(f), rtol=1e-9)
        sc = siso.to_scipy()
        assert (sc.C @ np.linalg.solve(-sc.A, sc.B) + sc.D).item() == pytest.approx(1.0, rel=1e-9)  # static gain 1
    control = pytest.importorskip("control")
    G = ss.transmissibility_system().to_control()
    assert list(G.input_labels) == ["base_acceleration_m_s2"] and list(G.output_labels) == ["mass_acceleration_m_s2"]
    assert control.dcgain(G) == pytest.approx(1.0, rel=1e-9)  # was -inf through (G[0,0] + s G[0,1]) / s^2
    assert np.all(np.abs(G.poles()) > 1.0)
    resp = control.frequency_response(G, w)
    np.testing.assert_allclose(resp.magnitude.reshape(-1), np.abs(ss.transmissibility(f)), rtol=1e-9)
    Gd = ss.transmissibility_system("displacement").to_control()
    assert control.dcgain(Gd) == pytest.approx(1.0, rel=1e-9)


@pytest.mark.parametrize("name", _SHIPPED)
def test_transmissibility_system_of_every_shipped_model(name):
    from qzs_drake.analyses.linearization import linearize

    model = load_model(name)
    ss = linearize(model).state_space
    siso = ss.transmissibility_system()
    s_in, s_out = model.input_sensor, model.output_sensor
    assert siso.input_names == (f"{s_in.name}_{ {'displacement': 'm', 'acceleration': 'm_s2'}[s_in.quantity]}",)
    f = _grid(ss)
    np.testing.assert_allclose(siso.transmissibility(f), ss.transmissibility(f), rtol=1e-7)
    lam = np.linalg.eigvals(siso.A)
    assert np.all(np.abs(lam) > 1e-6 * np.abs(lam).max())  # no integrator left: a finite static gain
    T0 = (siso.C @ np.linalg.solve(-siso.A, siso.B) + siso.D).item()
    assert T0 == pytest.approx(1.0, rel=1e-6)  # a rigid rig moves with its input at rest
    disp = ss.transmissibility_system("displacement")
    assert disp.input_names == (f"{s_in.node}_position_m",) and disp.output_names == (f"{s_out.node}_position_m",)
    np.testing.assert_allclose(disp.transmissibility(f), ss.transmissibility(f), rtol=1e-7)


def test_transmissibility_system_keeps_gain_and_delay():
    from qzs_drake.analyses.linearization import linearize
    from qzs_drake.elements.sensor_delay import SensorDelay
    from qzs_drake.elements.sensor_gain import SensorGain

    model = load_model("seed-000").with_sensor_term("mass_accelerometer", SensorGain({"gain": 1.1}, "test"))
    model = model.with_sensor_term("mass_accelerometer", SensorDelay({"delay_s": 2e-3}, "test"))
    for ss in (linearize(model).state_space, linearize_disk_stack(model).state_space):
        siso = ss.transmissibility_system()
        f = np.geomspace(1.0, 80.0, 30)
        np.testing.assert_allclose(siso.transmissibility(f), ss.transmissibility(f), rtol=1e-9)
        assert list(siso.output_delays_s.values()) == [pytest.approx(2e-3)]
        assert np.abs(siso.transmissibility(1e-3)) == pytest.approx(1.1, rel=1e-6)


def test_transmissibility_system_matches_harmonic_balance_at_small_amplitude(report):
    from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows

    f = [4.0, 7.0, 10.0, 20.0]
    rows = hbm_sweep_rows(load_model("seed-000"), f, 1e-6, n_harmonics=3)  # 1 um: the linear limit
    siso = report.state_space.transmissibility_system()
    db = 20 * np.log10(np.abs(siso.transmissibility(np.array(f))))
    np.testing.assert_allclose([r["transmissibility_db"]["first_harmonic"] for r in rows], db, atol=0.01)


def test_bode_plot_of_the_siso_system(report):
    import matplotlib.pyplot as plt

    from qzs_drake.plotting.linear import plot_bode

    fig, ax = plt.subplots()
    f = np.geomspace(1, 50, 40)
    plot_bode(report.state_space.transmissibility_system(), f, ax=ax)
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), report.state_space.transmissibility_db(f), rtol=1e-9)
    plt.close(fig)


def test_transmissibility_system_refuses_what_no_system_realises(report):
    import dataclasses

    from qzs_drake.errors import InputError

    with pytest.raises(InputError, match="quantity"):
        report.state_space.transmissibility_system("jerk")
    # mass acceleration over base displacement grows as w^2: improper
    odd = dataclasses.replace(report.state_space, transmissibility_input="base_position_m")
    with pytest.raises(InputError, match="improper"):
        odd.transmissibility_system()
