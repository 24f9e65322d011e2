"""The calibration's model on the one model of the rig (RigModel, ElementForces, BodyPlant): its
forces on arrays against the Drake force system, the linear-spring rig's equations, the mass
sensor's delay, the fast prediction path against the same diagram logged sample by sample,
the stack on its loading path, model.json's round trip, and the reused run engine."""

import math

import numpy as np
import pytest
from pydrake.systems.primitives import Linearize, TrajectorySource

from qzs_drake.analyses.calibration import model_forces as mf
from qzs_drake.analyses.calibration.measurement import read_measurement
from qzs_drake.analyses.calibration.run_input import prepare_run
from qzs_drake.analyses.calibration.simulation import (RunEngine, SimulationError, base_trajectory, set_initial_state,
                                                       simulate_run, simulation_window)
from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack

from calibration_models import isolator_model
from test_calibration_measurement import write_small

DISK = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.65, 200.0)


def test_the_models_forces_on_arrays_are_the_drake_force_systems():
    """One physics source: model_forces.restoring_force_n (the elements' laws on arrays, the
    stack on its loading path) equals ElementForces' generalized force on the mass, and is the
    sum of the single elements' laws, at random states of a model with every damping law."""
    rng = np.random.default_rng(3)
    model = isolator_model(11.0, stack=DiskStack([DISK, DISK]), c_n_s_per_m=120.0, mu=0.012, edge_friction=0.025,
                           c2_n_s2_per_m2=900.0, velocity_scale_m_s=4e-4, c_abs_n_s_per_m=7.0, friction_abs_n=0.3,
                           c2_abs_n_s2_per_m2=40.0)
    built = build_rig_diagram(model, export_excitation_input=True, log_signals=())
    ctx = built.diagram.CreateDefaultContext()
    fctx = built.forces.GetMyContextFromRoot(ctx)
    for _ in range(20):
        x, v = rng.uniform(-1.5e-3, -0.5e-3), rng.normal(0, 5e-3)
        xb, vb = rng.normal(0, 1e-4), rng.normal(0, 5e-3)
        built.plant.GetMyMutableContextFromRoot(ctx).SetContinuousState([x, v])
        built.diagram.get_input_port(0).FixValue(ctx, [xb, vb, 0.0])
        drake = built.forces.GetOutputPort("generalized_forces").Eval(fctx)[0]
        D, Dd = np.array([xb - x]), np.array([vb - v])
        ours = mf.restoring_force_n(model, D, Dd, np.array([v]))[0]
        assert ours == pytest.approx(drake, rel=1e-12, abs=1e-12)
        stack_force = model.element("stack").loading_path_force(D)[0]
        sigma = math.tanh(Dd[0] / 4e-4)
        by_hand = (stack_force + 120.0 * Dd[0] + 0.012 * 11.0 * 9.81 * sigma
                   + stack_force * (1.0 / (1.0 - 0.025 * sigma) - 1.0) + 900.0 * Dd[0] * abs(Dd[0])
                   - (7.0 * v + 0.3 * math.tanh(v / 4e-4) + 40.0 * v * abs(v)))
        assert ours == pytest.approx(by_hand, rel=1e-12)


def test_linear_spring_rig_equations_statics_and_linearisation():
    k, m = 1190.0, 1.0
    model = isolator_model(m, linear_stiffness_n_per_m=k)
    D_eq = mf.static_deflection_m(model)
    assert D_eq == pytest.approx(m * 9.81 / k)
    assert mf.tangent_stiffness_n_per_m(model, D_eq) == pytest.approx(k)
    built = build_rig_diagram(model, export_excitation_input=True, log_signals=(), export_outputs=("body_state",))
    ctx = built.diagram.CreateDefaultContext()
    built.set_state(ctx, [-0.01], [0.02])
    built.diagram.get_input_port(0).FixValue(ctx, [0.001, 0.0, 0.0])
    D = 0.011
    deriv = built.diagram.EvalTimeDerivatives(ctx).CopyToVector()
    assert deriv == pytest.approx([0.02, k * D / m - 9.81])
    assert mf.restoring_force_n(model, np.array([D]), np.array([-0.02]))[0] / m - 9.81 == pytest.approx(deriv[1])
    # Drake's Linearize of the same diagram about the static equilibrium: f_n = sqrt(k/m)/(2 pi)
    lin_ctx = built.diagram.CreateDefaultContext()
    built.set_state(lin_ctx, [-D_eq], [0.0])
    built.diagram.get_input_port(0).FixValue(lin_ctx, [0.0, 0.0, 0.0])
    lin = Linearize(built.diagram, lin_ctx, input_port_index=built.diagram.get_input_port(0).get_index(),
                    output_port_index=built.diagram.GetOutputPort("body_state").get_index())
    w = np.abs(np.linalg.eigvals(lin.A())).max()  # undamped: eigenvalues +-i w
    assert w / (2 * math.pi) == pytest.approx(math.sqrt(k / m) / (2 * math.pi), rel=1e-9)


def _logged_prediction(model, ri):
    """The same model's diagram, simulated with a logger of the mass acceleration four times
    per record sample (slow path); the mass sensor's delay applied by interpolating that log
    at t - delay, its gain as a factor."""
    traj = base_trajectory(ri)
    source = TrajectorySource(traj, output_derivative_order=2)
    dt = float(ri.time_s[1] - ri.time_s[0])
    built = build_rig_diagram(model, source=source, log_signals=("body_accelerations",), log_period_s=dt / 4)
    first, t_start, t_end, query = simulation_window(model, ri)
    sim = make_simulator(built.diagram, "runge_kutta5", 1e-9, max_step_s=dt / 4)
    ctx = sim.get_mutable_context()
    set_initial_state(model, ri, built, ctx, traj, t_start)
    sim.AdvanceTo(float(ri.time_s[-1]) + 1e-9)
    t, a = built.log(ctx, "body_accelerations")
    return np.interp(ri.time_s - mf.sensor_delay_s(model), t, a[0]) * mf.sensor_gain(model)


@pytest.fixture(scope="module")
def linear_run(tmp_path_factory):
    m = read_measurement(write_small(tmp_path_factory.mktemp("lin") / "m", spring="linear"))
    return prepare_run(m.runs[1], m.sample_rate_hz)


def test_fast_prediction_path_equals_the_logged_diagram_with_a_sensor_delay(linear_run):
    model = isolator_model(1.0, linear_stiffness_n_per_m=1190.0, c_n_s_per_m=6.0, delay_s=1.5e-3)
    fast = simulate_run(model, linear_run).values
    slow = _logged_prediction(model, linear_run)
    sel = linear_run.time_s > linear_run.time_s[0] + 0.05
    scale = np.sqrt(np.mean(fast ** 2))
    assert np.max(np.abs(fast[sel] - slow[sel])) < 5e-4 * scale


def test_the_mass_sensors_delay_shifts_the_prediction_by_its_frequency_factor(linear_run):
    """The ``sensor_delay`` term of ``mass_accelerometer``: the prediction with delay tau is the
    one without, late by tau; on the first harmonic, its factor exp(-i w tau) (the element's
    frequency_factor)."""
    tau = 1.3e-3
    plain = isolator_model(1.0, linear_stiffness_n_per_m=1190.0, c_n_s_per_m=6.0)
    late = isolator_model(1.0, linear_stiffness_n_per_m=1190.0, c_n_s_per_m=6.0, delay_s=tau, sensor_gain=1.05)
    t = linear_run.time_s
    y0, y1 = simulate_run(plain, linear_run).values, simulate_run(late, linear_run).values
    w = 2 * math.pi * linear_run.frequency_hz
    h0 = 2 * np.mean(y0 * np.exp(-1j * w * t))
    h1 = 2 * np.mean(y1 * np.exp(-1j * w * t))
    factor = late.sensor("mass_accelerometer").frequency_factor(w)
    assert factor == pytest.approx(1.05 * np.exp(-1j * w * tau))
    assert h1 / h0 == pytest.approx(factor, rel=2e-3)
    assert abs(h1 / h0 - 1.05) > 0.005  # it is delayed


def test_fast_prediction_path_equals_the_logged_diagram_with_friction(tmp_path):
    m = read_measurement(write_small(tmp_path / "m"))
    ri = prepare_run(m.runs[0], m.sample_rate_hz)
    model = isolator_model(11.0, stack=DiskStack([DISK, DISK]), c_n_s_per_m=150.0, mu=0.005, edge_friction=0.02,
                           c2_n_s2_per_m2=2000.0, velocity_scale_m_s=5e-4)
    fast = simulate_run(model, ri).values
    slow = _logged_prediction(model, ri)
    scale = np.sqrt(np.mean(fast ** 2))
    assert np.max(np.abs(fast - slow)) < 5e-4 * scale


def _elastic(stack, D, with_stiffness=False):
    """The calibration's elastic force of a stack model on arrays (model_forces.spring_force_n)."""
    return mf.spring_force_n(isolator_model(1.0, stack=stack), D, with_stiffness)


def test_vectorised_stack_force_matches_the_stack_physics():
    a = DISK
    b = a.with_changes(cone_height_m=0.60e-3)
    stack = DiskStack([a, b])
    D = np.linspace(0.0, 1.6e-3, 41)
    F, k = _elastic(stack, D, with_stiffness=True)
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
    assert _elastic(stack, D) == pytest.approx([s.force_n for s in stack.track_path(D)], abs=1e-9)


@pytest.mark.parametrize("h0_mm, second_mm", [(0.65, 0.60), (0.75, 0.73), (0.705, 0.705)])
def test_vectorised_stack_force_is_the_stack_tracking_at_many_points_past_the_seats(h0_mm, second_mm):
    """One solver source: the calibration's vectorised force is DiskStack.track_path's
    (the physics layer's node solver, end stops included) from unloaded to past both seats."""
    a = ConedDisk.from_mm(34.5, 22.4, 0.5, h0_mm, 200.0)
    stack = DiskStack([a, a.with_changes(cone_height_m=second_mm * 1e-3)])
    stops = sum(d.stop_deflection_m for d in stack.disks)
    D = np.linspace(0.0, 1.02 * stops, 601)
    states = stack.track_path(D)
    F, k = _elastic(stack, D, with_stiffness=True)
    scale = max(s.force_n for s in states[:300])
    assert F == pytest.approx([s.force_n for s in states], rel=1e-9, abs=1e-9 * scale)
    assert k == pytest.approx([s.stack_stiffness_n_per_m for s in states], rel=1e-6, abs=1e-6)


def test_single_disk_stack_force_includes_the_seat():
    D = np.linspace(0.0, 1.05 * DISK.stop_deflection_m, 50)
    F = _elastic(DiskStack([DISK]), D)
    assert F == pytest.approx([s.force_n for s in DiskStack([DISK]).track_path(D)], rel=1e-12)


def test_a_model_that_cannot_be_simulated_says_which_run_and_why(linear_run):
    model = isolator_model(60.0, stack=DiskStack([DISK, DISK]), c_n_s_per_m=150.0)
    with pytest.raises(SimulationError, match=r"sine_10Hz\.csv: the model has no static equilibrium"):
        simulate_run(model, linear_run)


def test_an_element_the_calibration_cannot_evaluate_is_refused_by_name():
    from qzs_drake.elements.registry import make_element
    from qzs_drake.errors import InputError

    model = isolator_model(1.0, linear_stiffness_n_per_m=1190.0)
    hysteretic = model.with_element(make_element("bouc_wen", "wire_rope", ("mass", "base"), stiffness_n_per_m=500.0,
                                                 yield_displacement_m=1e-4))
    with pytest.raises(InputError, match=r"'wire_rope' of type 'bouc_wen'"):
        mf.check_calibratable(hysteretic)
    grounded = model.with_element(make_element("linear_spring", "wall", ("mass", "ground"), stiffness_n_per_m=10.0))
    with pytest.raises(InputError, match=r"'wall' of type 'linear_spring' between the mass and the ground"):
        mf.check_calibratable(grounded)


def test_calibrated_model_file_round_trips_every_parameter(tmp_path):
    """model.json (a qzs-model/1 document, params.model_file.model_document) of a model with every
    effect the calibration adds, read back by load_model: every element and sensor term."""
    import json

    from qzs_drake.params.model_file import load_model, model_document

    model = isolator_model(1.3, linear_stiffness_n_per_m=1190.0, c_n_s_per_m=6.0, mu=0.01, c2_n_s2_per_m2=40.0,
                           delay_s=1.5e-3, c_abs_n_s_per_m=2.0, friction_abs_n=0.03, c2_abs_n_s2_per_m2=5.0,
                           sensor_gain=1.08, k3_n_per_m3=2e7, velocity_scale_m_s=5e-4)
    path = tmp_path / "model.json"
    path.write_text(json.dumps(model_document(model, provenance={"calibration": {"measurement": "x"}})))
    back = load_model(path)
    assert back.provenance == {"calibration": {"measurement": "x"}}
    assert [e.name for e in back.elements] == [e.name for e in model.elements]
    for e in model.elements:
        for name, value in e.p.items():
            assert math.isclose(back.element(e.name).value(name), value, rel_tol=1e-12, abs_tol=1e-300), (e.name, name)
    assert back.mass_kg == model.mass_kg
    assert mf.sensor_delay_s(back) == pytest.approx(1.5e-3, rel=1e-12)
    assert mf.sensor_gain(back) == pytest.approx(1.08, rel=1e-12)


def test_damping_to_the_ground_opposes_the_mass_velocity():
    """F = -(c v + F_a tanh(v / v_s) + c2 v |v|): by hand at v = 0.1 m/s (elements between the
    mass and ``ground``: D = -x, dD/dt = -v)."""
    model = isolator_model(1.0, linear_stiffness_n_per_m=1.0, c_abs_n_s_per_m=2.0, friction_abs_n=0.5,
                           c2_abs_n_s2_per_m2=3.0, velocity_scale_m_s=0.01, damper=False)
    v = np.array([0.1, -0.1])
    F = mf.damping_force_n(model, np.zeros(2), np.zeros(2), {}, v)
    assert F[0] == pytest.approx(-(2.0 * 0.1 + 0.5 * math.tanh(0.1 / 0.01) + 3.0 * 0.1 * 0.1))
    assert F[1] == pytest.approx(-F[0])
    with pytest.raises(ValueError, match="mass velocity"):
        mf.damping_force_n(model, np.zeros(2), np.zeros(2), {})


def test_element_parameters_live_in_the_context():
    """Drake numeric parameters: one force system, several parameter sets, each in its own
    context; the force output is recomputed when they change (its cache depends on them)."""
    model = isolator_model(1.0, linear_stiffness_n_per_m=1000.0, c_n_s_per_m=120.0, mu=0.13 / 9.81,
                           velocity_scale_m_s=4e-4)
    built = build_rig_diagram(model, export_excitation_input=True, log_signals=())
    ctx = built.diagram.CreateDefaultContext()
    built.set_state(ctx, [-1e-3], [2e-3])
    built.diagram.get_input_port(0).FixValue(ctx, [0.0, 0.0, 0.0])
    fctx = built.forces.GetMyMutableContextFromRoot(ctx)
    assert built.forces.element_values_in(fctx, "damper") == pytest.approx((120.0,))
    port = built.forces.GetOutputPort("generalized_forces")
    before = port.Eval(fctx)[0]
    values = [v for e in model.elements for v in e.values]
    values[2] = 60.0  # the damper's c (after the spring's k and preload)
    values[3] = 0.0  # no friction
    built.forces.set_parameter_vector(fctx, values)
    assert port.Eval(fctx)[0] == pytest.approx(1000.0 * 1e-3 + 60.0 * -2e-3, rel=1e-12) != before
    with pytest.raises(ValueError, match="c_n_s_per_m"):
        built.set_element_values(ctx, "damper", [-1.0])
    built.set_masses(ctx, [1.7])
    assert built.plant.masses_in(built.plant.GetMyContextFromRoot(ctx)) == (1.7,)


def test_a_reused_run_engine_predicts_exactly_what_a_fresh_diagram_does(tmp_path):
    """Built diagrams and Simulators per run, reused (parameters in the context): every
    prediction is bit-identical to a fresh build, whatever was simulated before, and a diagram
    is built only for a new structure (an element added): the mass and the sensor delay
    reuse the declared model's, and the return to a structure reuses its diagram."""
    m = read_measurement(write_small(tmp_path / "m"))
    ri = prepare_run(m.runs[0], m.sample_rate_hz)
    stack = DiskStack([DISK, DISK])
    base = isolator_model(11.0, stack=stack, c_n_s_per_m=150.0)
    models = [base, isolator_model(11.0, stack=stack, c_n_s_per_m=150.0, mu=0.005, velocity_scale_m_s=5e-4),
              isolator_model(11.0, stack=stack, c_n_s_per_m=90.0, c2_n_s2_per_m2=2000.0),
              isolator_model(11.0, stack=stack, c_n_s_per_m=150.0, c_abs_n_s_per_m=30.0, friction_abs_n=0.2),
              isolator_model(11.3, stack=stack, c_n_s_per_m=150.0),
              isolator_model(11.0, stack=stack, c_n_s_per_m=150.0, delay_s=1e-3),
              isolator_model(11.0, stack=stack, c_n_s_per_m=150.0, mu=0.005, velocity_scale_m_s=5e-4)]
    engine = RunEngine(ri)
    for model in models:
        for window in (None, 0.3):
            fresh = simulate_run(model, ri, window_s=window)
            again = engine.simulate(model, window_s=window)
            assert np.array_equal(fresh.values, again.values)
            assert (fresh.steps, fresh.derivative_evaluations) == (again.steps, again.derivative_evaluations)
    assert engine.builds == 4  # declared, + friction, + quadratic damping, + the two ground elements
