"""The Drake simulation of a ModelSpec driven by a run's measured base motion (see model)."""

from __future__ import annotations

import numpy as np
from dataclasses import dataclass

from qzs_drake.analyses.calibration.model import DEFAULT_ACCURACY, ModelSpec, SimulationError
from qzs_drake.analyses.calibration.run_input import RunInput

MAX_STEP_S = 0.01  # the integrator's largest step (RK5, error-controlled at the accuracy asked for)


def build_model_diagram(spec: ModelSpec, base_trajectory):
    """(diagram, plant, damper or None) for ``spec`` driven by a base PiecewisePolynomial (m)."""
    diagram, plant, damper, _ = _build(spec, base_trajectory)
    return diagram, plant, damper


def _build(spec: ModelSpec, base_trajectory):
    """(diagram, plant, damper or None, ground damper or None), wired by the disk-stack
    builder (``diagrams.disk_stack.build_disk_stack_diagram``): no loggers (the dense output
    is read instead), ``mass_acceleration`` and ``mass_state`` exported."""
    from pydrake.systems.primitives import TrajectorySource

    from qzs_drake.diagrams.disk_stack import build_disk_stack_diagram
    from qzs_drake.systems.absolute_damper import AbsoluteDamper
    from qzs_drake.systems.combined_damper import CombinedDamper
    from qzs_drake.systems.disk_stack_plant import DiskStackPlant
    from qzs_drake.systems.linear_spring_plant import LinearSpringPlant, PolynomialSpringPlant

    source = TrajectorySource(base_trajectory, output_derivative_order=2)
    source.set_name("measured_base_motion")
    if spec.stack is not None:
        plant = DiskStackPlant(spec.stack, spec.mass_kg, spec.gravity_m_s2)
    elif spec.k2_n_per_m2 or spec.k3_n_per_m3:
        plant = PolynomialSpringPlant(spec.linear_stiffness_n_per_m, spec.k2_n_per_m2, spec.k3_n_per_m3, spec.mass_kg,
                                      spec.gravity_m_s2)
    else:
        plant = LinearSpringPlant(spec.linear_stiffness_n_per_m, spec.mass_kg, spec.gravity_m_s2)
    # (ViscousDamperCpp would take the damper out of Python for viscous-only models, but
    # measured on these records it makes RK5 take ~40 % more steps and is slower overall)
    damper = ground = None
    if spec.has_damping:
        damper = CombinedDamper(*spec.damper_parameters)
        damper.set_name("damper")
    if spec.has_absolute_damping:  # acts_on "absolute": reads the mass state, not the stack kinematics
        ground = AbsoluteDamper(*spec.absolute_damper_parameters)
        ground.set_name("ground_damper")
    built = build_disk_stack_diagram(plant=plant, source=source, dampers=[d for d in (damper, ground) if d is not None],
                                     log_signals=(), export_outputs=("mass_acceleration", "mass_state"))
    return built.diagram, plant, damper, ground


def base_trajectory(run_input: RunInput):
    from pydrake.trajectories import PiecewisePolynomial

    return PiecewisePolynomial.CubicHermite(run_input.ext_time_s, run_input.ext_base_disp_m[None, :],
                                            run_input.ext_base_vel_m_s[None, :])


@dataclass(frozen=True)
class Prediction:
    """The model's mass signal at the record's times (SI: m/s^2 or m) and solver statistics.

    ``first_index``: the prediction covers the record's samples from this index on (0 for
    the whole record; a refit may simulate only the record's last part).
    """

    file: str
    values: np.ndarray
    steps: int
    derivative_evaluations: int
    first_index: int = 0


def window_start(run_input: RunInput, window_s: float | None) -> int:
    """First sample of the last max(window_s, 4 periods) of the record (0: all of it)."""
    if window_s is None:
        return 0
    t = run_input.time_s
    span = max(window_s, 4.0 / run_input.frequency_hz)
    return int(max(0, np.searchsorted(t, t[-1] - span)))


def simulation_window(spec: ModelSpec, ri: RunInput, window_s=None, run_in_s=None):
    """(first predicted sample, start time, end time, query times) of a simulation.

    The model's output at record time t_k is its mass signal at t_k - delay (sensor delay:
    the mass channel is late), so the queries are shifted and the run-in starts earlier.
    """
    first = window_start(ri, window_s)
    query = ri.time_s[first:] - spec.delay_s
    run_in = spec.run_in_s(ri.frequency_hz) if run_in_s is None else run_in_s
    t_start = max(float(ri.time_s[first] - run_in - max(spec.delay_s, 0.0)), float(ri.ext_time_s[0]))
    t_end = min(float(query[-1]) + 1e-6, float(ri.ext_time_s[-1]))
    if query[0] < t_start or query[-1] > ri.ext_time_s[-1]:
        raise SimulationError(f"{ri.file}: delay {spec.delay_s!r} s reaches outside the prepared input")
    return first, t_start, t_end, query


def orbit_mean_deflection_m(spec: ModelSpec, ri: RunInput) -> float:
    """The model's mean compression (m) on the run's measured periodic relative motion."""
    from qzs_drake.analyses.calibration.residuals import Cycle, mean_deflection_m

    z, zd, _, v = Cycle(ri.file, ri.frequency_hz, ri.quantity, ri.base, ri.mass).relative_state(
        spec.delay_s, gain=spec.sensor_gain)
    D0 = float(mean_deflection_m(spec, z, zd, v)[0])
    if not np.isfinite(D0):
        raise ValueError(f"no mean compression for the orbit (Newton gave {D0})")
    return D0


def set_initial_state(spec: ModelSpec, ri: RunInput, plant, context, traj, t_start: float):
    """Time t_start; the mass at the model's mean compression of the orbit plus the record's
    periodic relative motion there (z, dz/dt from the harmonic fits), the stack's node on its
    loading branch.  The mean is not the static compression: an asymmetric spring drifts
    (residuals.mean_deflection_m); starting the orbit off its mean kicks the free mode, which
    near a quasi-zero-stiffness point (or a 2:1 parametric resonance) outlives any run-in."""
    context.SetTime(t_start)
    xb = float(traj.value(t_start)[0, 0])
    vb = float(traj.EvalDerivative(t_start, 1)[0, 0])
    try:
        D_static = orbit_mean_deflection_m(spec, ri)
    except ValueError as exc:
        raise SimulationError(f"{ri.file}: the model has no static equilibrium: {exc}") from None
    if spec.stack is not None:
        plant.set_static_equilibrium(context, base_position_m=xb)
    plant.GetMyMutableContextFromRoot(context).SetContinuousState(
        np.array([xb - (D_static + float(ri.relative(t_start))), vb - float(ri.relative(t_start, 1))]))


def simulate_run(spec: ModelSpec, run_input: RunInput, accuracy: float = DEFAULT_ACCURACY,
                 window_s: float | None = None, run_in_s: float | None = None) -> Prediction:
    """Simulate ``spec`` driven by the run's measured base motion; predict the mass channel.

    ``window_s``: predict only the record's last max(window_s, 4 periods) (refits);
    ``run_in_s``: run-in before the first predicted sample (default ``spec.run_in_s``).
    One simulation; to simulate many models on the same run, keep a :class:`RunEngine`.
    """
    return RunEngine(run_input).simulate(spec, accuracy, window_s, run_in_s)


def structure_key(spec: ModelSpec) -> tuple:
    """What a built diagram fixes: the plant (stack or spring, mass, gravity) and which
    dampers exist.  Everything else of a ModelSpec is set per simulation (damping in the
    context's numeric parameters; delay and gain act on the output)."""
    stack = None if spec.stack is None else tuple(spec.stack.disks)
    return (stack, spec.mass_kg, spec.gravity_m_s2, spec.linear_stiffness_n_per_m, spec.k2_n_per_m2,
            spec.k3_n_per_m3, spec.has_damping, spec.has_absolute_damping)


class RunEngine:
    """Simulates models on one run with one built diagram and Simulator, reused.

    Parameters live in the Context, as in Drake's pendulum and rimless-wheel examples:
    the dampers' parameters are numeric parameters set before each simulation, so models
    that differ only in damping (c, Coulomb mu and v_s, edge friction, c2, the absolute
    terms) share the diagram, and the sensor delay and gain act on the output.  A model
    with another :func:`structure_key` (mass, stack, spring, a damper appearing) rebuilds
    it.  The base trajectory (a cubic Hermite through the prepared input) and its
    derivative are built once.  Not thread-safe: one engine per run per process.
    """

    def __init__(self, run_input: RunInput):
        self.run_input = run_input
        self.trajectory = base_trajectory(run_input)
        self.trajectory_rate = self.trajectory.derivative(1)
        self.builds = 0
        self._key = None
        self._built = None

    def _engine(self, spec: ModelSpec):
        from qzs_drake.diagrams.simulation import make_simulator

        key = structure_key(spec)
        if self._built is None or key != self._key:
            self._built = None
            diagram, plant, damper, ground = _build(spec, self.trajectory)
            simulator = make_simulator(diagram, "runge_kutta5", DEFAULT_ACCURACY, max_step_s=MAX_STEP_S)
            self._built, self._key = (plant, damper, ground, simulator), key
            self.builds += 1
        return self._built

    def simulate(self, spec: ModelSpec, accuracy: float = DEFAULT_ACCURACY, window_s: float | None = None,
                 run_in_s: float | None = None) -> Prediction:
        """As :func:`simulate_run`, on this engine's run."""
        from pydrake.systems.analysis import ResetIntegratorFromFlags

        from qzs_drake.diagrams.simulation import reset_budget

        ri, traj = self.run_input, self.trajectory
        first, t_start, t_end, query = simulation_window(spec, ri, window_s, run_in_s)
        plant, damper, ground, simulator = self._engine(spec)
        context = simulator.get_mutable_context()
        if damper is not None:
            damper.set_parameters(damper.GetMyMutableContextFromRoot(context), spec.damper_parameters)
        if ground is not None:
            ground.set_parameters(ground.GetMyMutableContextFromRoot(context), spec.absolute_damper_parameters)
        # a new integrator each time: a reused one would start from the last simulation's step
        # size, and a prediction must not depend on what the process simulated before
        ResetIntegratorFromFlags(simulator, "runge_kutta5", MAX_STEP_S)
        integrator = simulator.get_mutable_integrator()
        integrator.set_target_accuracy(accuracy)
        context.SetAccuracy(accuracy)
        reset_budget(simulator)
        set_initial_state(spec, ri, plant, context, traj, t_start)
        try:
            simulator.Initialize()
            integrator.StartDenseIntegration()
            simulator.AdvanceTo(t_end)
            dense = integrator.StopDenseIntegration()
        except RuntimeError as exc:
            self._built = None  # an interrupted simulator is not reused
            raise SimulationError(f"{ri.file}: simulation failed at t = {context.get_time():.6f} s "
                                  f"(record starts at {ri.time_s[0]:.6f} s): {exc}") from None
        except BaseException:
            self._built = None
            raise
        state = dense.vector_values(query)
        if ri.quantity == "displacement":
            values = state[0] * spec.sensor_gain
        else:
            xbq = traj.vector_values(query)[0]
            vbq = self.trajectory_rate.vector_values(query)[0]
            D = xbq - state[0]
            Ddot = vbq - state[1]
            F = spec.spring_force_n(D)
            values = ((F + spec.damping_force_n(D, Ddot, F, state[1])) / spec.mass_kg
                      - spec.gravity_m_s2) * spec.sensor_gain
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise SimulationError(f"{ri.file}: the prediction is not finite at t = {ri.time_s[first + bad[0]]:.6f} s")
        return Prediction(ri.file, values, integrator.get_num_steps_taken(),
                          integrator.get_num_derivative_evaluations(), first)
