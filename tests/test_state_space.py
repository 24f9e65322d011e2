"""Issue 11 point 3: the whole linear model (A, B, C, D, named), its transfer function
against the closed-form SDOF base-excitation transmissibility, scipy / python-control
exports, the JSON keys and the Bode plot."""

import json
import math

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
    assert linearize_main(["seed-000", "--json"]) == 0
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
