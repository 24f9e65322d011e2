"""The systems the calibration adds (linear-spring plant, combined damper, sensor delay), and
the calibration's fast prediction path against the same diagram logged sample by sample."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, Sine

from qzs_drake.analyses.calibration.measurement import read_measurement
from qzs_drake.analyses.calibration.model import ModelSpec
from qzs_drake.analyses.calibration.run_input import prepare_run
from qzs_drake.analyses.calibration.simulation import (base_trajectory, build_model_diagram, set_initial_state,
                                                       simulate_run, simulation_window)
from qzs_drake.analyses.calibration.stack_force import stack_force_n
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack
from qzs_drake.systems.combined_damper import CombinedDamper
from qzs_drake.systems.dampers import CoulombDamper, QuadraticDamper, SpringEdgeFriction, ViscousDamper
from qzs_drake.systems.linear_spring_plant import LinearSpringPlant, LinearSpringPlant_
from qzs_drake.systems.sensor_delay import SensorDelay

from test_calibration_measurement import write_small


def test_combined_damper_is_the_sum_of_the_single_effect_dampers():
    rng = np.random.default_rng(3)
    combined = CombinedDamper(120.0, 1.3, 0.025, 900.0, 4e-4)
    parts = [ViscousDamper(120.0), CoulombDamper(1.3, 4e-4), SpringEdgeFriction(0.025, 4e-4), QuadraticDamper(900.0)]
    for _ in range(20):
        D, Dd, F = rng.uniform(0, 2e-3), rng.normal(0, 5e-3), rng.uniform(0, 150)
        assert combined.force_n(D, Dd, F) == pytest.approx(sum(p.force_n(D, Dd, F) for p in parts), rel=1e-12)
    ctx = combined.CreateDefaultContext()
    combined.get_input_port().FixValue(ctx, [1e-3, -2e-3, 100.0])
    assert combined.get_output_port().Eval(ctx)[0] == pytest.approx(combined.force_n(1e-3, -2e-3, 100.0))


def test_linear_spring_plant_equations_ports_and_linearisation():
    k, m = 1190.0, 1.0
    plant = LinearSpringPlant(k, m)
    x_eq, D_eq = plant.static_equilibrium()
    assert D_eq == pytest.approx(m * 9.81 / k) and x_eq == pytest.approx(-D_eq)
    ctx = plant.CreateDefaultContext()
    ctx.SetContinuousState([-0.01, 0.02])
    plant.GetInputPort("base_motion").FixValue(ctx, [0.001, 0.0, 0.0])
    plant.GetInputPort("external_force").FixValue(ctx, [0.5])
    D, Dd = 0.011, -0.02
    assert plant.GetOutputPort("stack_kinematics").Eval(ctx) == pytest.approx([D, Dd, k * D])
    deriv = plant.EvalTimeDerivatives(ctx).CopyToVector()
    assert deriv == pytest.approx([0.02, (k * D + 0.5) / m - 9.81])
    assert plant.GetOutputPort("mass_acceleration").Eval(ctx)[0] == pytest.approx(deriv[1])
    assert plant.GetOutputPort("node_positions").size() == 0
    # AutoDiff: the plant converts, and Drake's Linearize gives f_n = sqrt(k/m)/(2 pi)
    from pydrake.systems.primitives import Linearize

    ad = LinearSpringPlant_[None](k, m).ToAutoDiffXd()
    assert ad is not None
    lin_ctx = plant.CreateDefaultContext()
    lin_ctx.SetContinuousState([x_eq, 0.0])
    plant.GetInputPort("base_motion").FixValue(lin_ctx, [0.0, 0.0, 0.0])
    plant.GetInputPort("external_force").FixValue(lin_ctx, [0.0])
    lin = Linearize(plant, lin_ctx, input_port_index=plant.GetInputPort("external_force").get_index(),
                    output_port_index=plant.GetOutputPort("mass_state").get_index())
    w = np.abs(np.linalg.eigvals(lin.A())).max()  # undamped: eigenvalues +-i w
    assert w / (2 * math.pi) == pytest.approx(math.sqrt(k / m) / (2 * math.pi), rel=1e-9)


def test_sensor_delay_outputs_the_input_delay_seconds_ago():
    f, tau, period = 7.0, 1.3e-3, 1e-3
    builder = DiagramBuilder()
    src = builder.AddSystem(Sine(1.0, 2 * math.pi * f, 0.0, 1))
    delay = builder.AddSystem(SensorDelay(tau, period))
    builder.Connect(src.get_output_port(0), delay.get_input_port())
    log = LogVectorOutput(delay.get_output_port(), builder, period)
    sim = Simulator(builder.Build())
    sim.AdvanceTo(0.5)
    data = log.FindLog(sim.get_context())
    t, y = data.sample_times(), data.data()[0]
    sel = t > 0.01
    expected = np.sin(2 * math.pi * f * (t[sel] - tau))
    # linear interpolation between 1 ms samples of a 7 Hz sine: error <= (w dt)^2 / 8
    assert np.max(np.abs(y[sel] - expected)) < (2 * math.pi * f * period) ** 2 / 8 + 1e-9
    assert np.max(np.abs(y[sel] - np.sin(2 * math.pi * f * t[sel]))) > 0.03  # it is delayed


def test_sensor_delay_of_zero_passes_the_input_through():
    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource([2.5]))
    delay = builder.AddSystem(SensorDelay(0.0, 1e-3))
    builder.Connect(src.get_output_port(), delay.get_input_port())
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    assert delay.get_output_port().Eval(delay.GetMyContextFromRoot(ctx))[0] == 2.5


def _logged_prediction(spec, ri, delay_block):
    """The same model diagram, simulated with a logger at every record sample (slow path)."""
    traj = base_trajectory(ri)
    inner, plant, _ = build_model_diagram(spec.with_(delay_s=0.0), traj)
    builder = DiagramBuilder()
    builder.AddSystem(inner)
    port = inner.GetOutputPort("mass_acceleration")
    dt = float(ri.time_s[1] - ri.time_s[0])
    if delay_block:
        delay = builder.AddSystem(SensorDelay(spec.delay_s, dt / 4))
        builder.Connect(port, delay.get_input_port())
        port = delay.get_output_port()
    log = LogVectorOutput(port, builder, dt)
    diagram = builder.Build()
    first, t_start, t_end, query = simulation_window(spec, ri)
    sim = make_simulator(diagram, "runge_kutta5", 1e-9, max_step_s=dt / 4)
    ctx = sim.get_mutable_context()
    set_initial_state(spec.with_(delay_s=0.0), ri, plant, ctx, traj, t_start)
    sim.AdvanceTo(float(ri.time_s[-1]) + 1e-9)
    data = log.FindLog(ctx)
    return np.interp(ri.time_s, data.sample_times(), data.data()[0])


@pytest.fixture(scope="module")
def linear_run(tmp_path_factory):
    m = read_measurement(write_small(tmp_path_factory.mktemp("lin") / "m", spring="linear"))
    return prepare_run(m.runs[1], m.sample_rate_hz)


def test_fast_prediction_path_equals_the_logged_diagram_with_a_sensor_delay_block(linear_run):
    spec = ModelSpec(mass_kg=1.0, linear_stiffness_n_per_m=1190.0, c_n_s_per_m=6.0, delay_s=1.5e-3)
    fast = simulate_run(spec, linear_run).values
    slow = _logged_prediction(spec, linear_run, delay_block=True)
    sel = linear_run.time_s > linear_run.time_s[0] + 0.05
    scale = np.sqrt(np.mean(fast ** 2))
    assert np.max(np.abs(fast[sel] - slow[sel])) < 5e-4 * scale


def test_fast_prediction_path_equals_the_plant_output_port_with_friction(tmp_path):
    m = read_measurement(write_small(tmp_path / "m"))
    ri = prepare_run(m.runs[0], m.sample_rate_hz)
    disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.65, 200.0)
    spec = ModelSpec(mass_kg=11.0, stack=DiskStack([disk, disk]), c_n_s_per_m=150.0, mu=0.005,
                     edge_friction=0.02, c2_n_s2_per_m2=2000.0, velocity_scale_m_s=5e-4)
    fast = simulate_run(spec, ri).values
    slow = _logged_prediction(spec, ri, delay_block=False)
    scale = np.sqrt(np.mean(fast ** 2))
    assert np.max(np.abs(fast - slow)) < 5e-4 * scale


def test_vectorised_stack_force_matches_the_stack_physics():
    a = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.65, 200.0)
    b = a.with_changes(cone_height_m=0.60e-3)
    stack = DiskStack([a, b])
    D = np.linspace(0.0, 1.6e-3, 41)
    F, k = stack_force_n(stack, D, with_stiffness=True)
    states = stack.track_path(D)
    assert F == pytest.approx([s.force_n for s in states], rel=1e-9, abs=1e-9)
    assert k == pytest.approx([s.stack_stiffness_n_per_m for s in states], rel=1e-6)


@pytest.mark.parametrize("h0_mm", [0.715, 0.75])
def test_vectorised_stack_force_follows_the_loading_path_of_snapping_disks(h0_mm):
    """h0/t above the zero-stiffness ratio: the tabulated-branch path, against track_path."""
    a = ConedDisk.from_mm(34.5, 22.4, 0.5, h0_mm, 200.0)
    assert a.stationary_deflections_m()  # the disk has a falling branch
    stack = DiskStack([a, a.with_changes(cone_height_m=(h0_mm - 0.02) * 1e-3)])
    D = np.linspace(0.0, 2.2e-3, 111)
    assert stack_force_n(stack, D) == pytest.approx([s.force_n for s in stack.track_path(D)], abs=1e-9)


@pytest.mark.parametrize("h0_mm, second_mm", [(0.65, 0.60), (0.75, 0.73), (0.705, 0.705)])
def test_vectorised_stack_force_is_the_stack_tracking_at_many_points_past_the_seats(h0_mm, second_mm):
    """One solver source: the calibration's vectorised force is DiskStack.track_path's
    (the physics layer's node solver, end stops included) from unloaded to past both seats."""
    a = ConedDisk.from_mm(34.5, 22.4, 0.5, h0_mm, 200.0)
    stack = DiskStack([a, a.with_changes(cone_height_m=second_mm * 1e-3)])
    stops = sum(d.stop_deflection_m for d in stack.disks)
    D = np.linspace(0.0, 1.02 * stops, 601)
    states = stack.track_path(D)
    F, k = stack_force_n(stack, D, with_stiffness=True)
    scale = max(s.force_n for s in states[:300])
    assert F == pytest.approx([s.force_n for s in states], rel=1e-9, abs=1e-9 * scale)
    assert k == pytest.approx([s.stack_stiffness_n_per_m for s in states], rel=1e-6, abs=1e-6)


def test_single_disk_stack_force_includes_the_seat():
    disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.65, 200.0)
    D = np.linspace(0.0, 1.05 * disk.stop_deflection_m, 50)
    F = stack_force_n(DiskStack([disk]), D)
    assert F == pytest.approx([s.force_n for s in DiskStack([disk]).track_path(D)], rel=1e-12)


def test_a_model_that_cannot_be_simulated_says_which_run_and_why(linear_run):
    from qzs_drake.analyses.calibration.model import SimulationError

    disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.65, 200.0)
    spec = ModelSpec(mass_kg=60.0, stack=DiskStack([disk, disk]), c_n_s_per_m=150.0)
    with pytest.raises(SimulationError, match=r"sine_10Hz\.csv: the model has no static equilibrium"):
        simulate_run(spec, linear_run)


def test_calibrated_model_file_round_trips_every_parameter(tmp_path):
    """model.json (qzs_drake.params.calibrated_model) written from a ModelSpec and read back."""
    import json
    import math

    from qzs_drake.params.calibrated_model import load_model_spec, model_document

    spec = ModelSpec(mass_kg=1.3, linear_stiffness_n_per_m=1190.0, c_n_s_per_m=6.0, mu=0.01, edge_friction=0.0,
                     c2_n_s2_per_m2=40.0, delay_s=1.5e-3, c_abs_n_s_per_m=2.0, friction_abs_n=0.03,
                     c2_abs_n_s2_per_m2=5.0, sensor_gain=1.08, k3_n_per_m3=2e7, velocity_scale_m_s=5e-4)
    path = tmp_path / "model.json"
    path.write_text(json.dumps(model_document(spec, "x")))
    back = load_model_spec(path)
    for name in ("mass_kg", "linear_stiffness_n_per_m", "c_n_s_per_m", "mu", "c2_n_s2_per_m2", "delay_s",
                 "c_abs_n_s_per_m", "friction_abs_n", "c2_abs_n_s2_per_m2", "sensor_gain", "k3_n_per_m3",
                 "velocity_scale_m_s"):
        assert math.isclose(getattr(back, name), getattr(spec, name), rel_tol=1e-12), name


def test_absolute_damper_opposes_the_mass_velocity():
    """F = -(c v + F_a tanh(v / v_s) + c2 v |v|): by hand at v = 0.1 m/s."""
    import math

    from qzs_drake.systems.absolute_damper import AbsoluteDamper

    d = AbsoluteDamper(2.0, 0.5, 3.0, 0.01)
    v = 0.1
    assert d.force_n(v) == pytest.approx(-(2.0 * v + 0.5 * math.tanh(v / 0.01) + 3.0 * v * v))
    assert d.force_n(-v) == pytest.approx(-d.force_n(v))


def test_damper_parameters_live_in_the_context():
    """Drake numeric parameters: one system, several parameter sets, each in its own context;
    the force output is recomputed when they change (its cache depends on them)."""
    damper = CombinedDamper(120.0, 1.3, 0.025, 900.0, 4e-4)
    ctx = damper.CreateDefaultContext()
    damper.get_input_port().FixValue(ctx, [1e-3, -2e-3, 100.0])
    assert damper.parameters_in(ctx) == pytest.approx((120.0, 1.3, 0.025, 900.0, 4e-4))
    before = damper.get_output_port().Eval(ctx)[0]
    damper.set_parameters(ctx, (60.0, 0.0, 0.0, 0.0, 4e-4))
    assert damper.get_output_port().Eval(ctx)[0] == pytest.approx(60.0 * -2e-3, rel=1e-12) != before
    assert CombinedDamper(60.0).force_n(1e-3, -2e-3, 100.0) == pytest.approx(60.0 * -2e-3)
    with pytest.raises(ValueError, match="c_n_s_per_m"):
        damper.set_parameters(ctx, (-1.0, 0.0, 0.0, 0.0, 4e-4))
    from qzs_drake.systems.absolute_damper import AbsoluteDamper

    ground = AbsoluteDamper(10.0, 0.0, 0.0, 1e-3)
    gctx = ground.CreateDefaultContext()
    ground.get_input_port().FixValue(gctx, [0.0, 0.02])
    assert ground.get_output_port().Eval(gctx)[0] == pytest.approx(-0.2)
    ground.set_parameters(gctx, (30.0, 0.0, 0.0, 1e-3))
    assert ground.get_output_port().Eval(gctx)[0] == pytest.approx(-0.6)
    assert damper.ToAutoDiffXd() is not None and ground.ToAutoDiffXd() is not None


def test_a_reused_run_engine_predicts_exactly_what_a_fresh_diagram_does(tmp_path):
    """One diagram and Simulator per run, reused (parameters in the context): every
    prediction is bit-identical to a fresh build, whatever was simulated before, and the
    diagram is rebuilt only when the plant or the set of dampers changes."""
    from qzs_drake.analyses.calibration.simulation import RunEngine

    m = read_measurement(write_small(tmp_path / "m"))
    ri = prepare_run(m.runs[0], m.sample_rate_hz)
    disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.65, 200.0)
    base = ModelSpec(mass_kg=11.0, stack=DiskStack([disk, disk]), c_n_s_per_m=150.0)
    specs = [base, base.with_(mu=0.005, velocity_scale_m_s=5e-4), base.with_(c_n_s_per_m=90.0, c2_n_s2_per_m2=2000.0),
             base.with_(c_abs_n_s_per_m=30.0, friction_abs_n=0.2), base.with_(mass_kg=11.3), base.with_(delay_s=1e-3),
             base.with_(mu=0.005, velocity_scale_m_s=5e-4)]
    engine = RunEngine(ri)
    for spec in specs:
        for window in (None, 0.3):
            fresh = simulate_run(spec, ri, window_s=window)
            again = engine.simulate(spec, window_s=window)
            assert np.array_equal(fresh.values, again.values)
            assert (fresh.steps, fresh.derivative_evaluations) == (again.steps, again.derivative_evaluations)
    # damping changes reuse the diagram; the ground damper (structure) and the mass (plant)
    # rebuild it, and so does the return from them
    assert engine.builds == 4
