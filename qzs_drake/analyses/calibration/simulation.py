"""The Drake simulation of a RigModel driven by a run's measured base motion.

The diagram is the one every analysis builds (:func:`qzs_drake.diagrams.rig.build_rig_diagram`):

    TrajectorySource (measured base motion, C++) --excitation--> ElementForces --> BodyPlant
                                                                       ^--- body_state ---+

with no loggers, integrated with Drake's error-controlled RK5.  One diagram and Simulator
per run and model structure are reused across simulations (:class:`RunEngine`): the masses
and every element's parameters are Drake numeric parameters in the Context
(``BodyPlant.set_masses``, ``ElementForces.set_parameter_vector``), so only a change of
structure (an element added or removed, a stack's disk count or its branch state) builds
another.  The record's samples are not logged (that would force a step per sample); the
integrator's dense output (Hermite) gives the state at the record's own times, and the
model's outputs there follow algebraically from the model's own forces on arrays
(:func:`~qzs_drake.analyses.calibration.model_forces.restoring_force_n`: the elements' laws,
the disk stack on its loading path): ``mass_acceleration = F / m - g``.  The mass sensor's
terms act on that output: its delay as y(t_k) = u(t_k - delay) on the dense trajectory, its
gain as a factor.

Input.  Acceleration records: the measured base acceleration is played back
(``integrate_measured_acceleration``: exact integration of the piecewise-linear samples,
drift removed), preceded by a run-in of the record's periodic part (its harmonic fit).
Displacement records: the base displacement's harmonic fit (differentiating laser noise
twice would swamp the input with noise; what is not periodic at f is dropped).

Initial state.  The record's periodic relative motion z = x_b - x (harmonic fits of the
measured channels) gives the relative position and velocity at the start of the
run-in; the mean compression is the model's own on that orbit (residuals.mean_deflection_m).
The run-in (five viscous time constants 2 m / c, 1 to 3 s, whole periods) then lets the
model settle into its own periodic steady state under the measured input's periodic part,
so the prediction starts in steady state whether or not the model matches the data.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import ResetIntegratorFromFlags
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from qzs_drake.analyses.calibration.model_forces import (check_calibratable, restoring_force_n, sensor_delay_s,
                                                         sensor_gain)
from qzs_drake.analyses.calibration.model_forces import run_in_s as default_run_in_s
from qzs_drake.analyses.calibration.residuals import Cycle, mean_deflection_m
from qzs_drake.analyses.calibration.run_input import RunInput
from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.diagrams.simulation import make_simulator, reset_budget
from qzs_drake.errors import ComputationError

DEFAULT_ACCURACY = 1e-8
MAX_STEP_S = 0.01  # the integrator's largest step (RK5, error-controlled at the accuracy asked for)
MAX_BUILT = 6  # diagrams kept per run (one per model structure, least recently used dropped)


class SimulationError(ComputationError):
    """The model could not be simulated for a run: the message says which run, when and why."""


def base_trajectory(run_input: RunInput):
    """The prepared base motion (m) as a cubic Hermite PiecewisePolynomial."""
    return PiecewisePolynomial.CubicHermite(run_input.ext_time_s, run_input.ext_base_disp_m[None, :],
                                            run_input.ext_base_vel_m_s[None, :])


def build_model_diagram(model, trajectory):
    """The :class:`~qzs_drake.diagrams.rig.RigDiagram` of ``model`` driven by a base trajectory
    (a PiecewisePolynomial, m): ``build_rig_diagram`` with a ``TrajectorySource`` of it
    (position, velocity, acceleration) and no loggers."""
    check_calibratable(model)
    source = TrajectorySource(trajectory, output_derivative_order=2)
    source.set_name("measured_base_motion")
    return build_rig_diagram(model, source=source, log_signals=())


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


def simulation_window(model, ri: RunInput, window_s=None, run_in_s=None):
    """(first predicted sample, start time, end time, query times) of a simulation.

    The model's output at record time t_k is its mass signal at t_k - delay (the mass
    sensor's delay: the channel is late), so the queries are shifted and the run-in starts
    earlier.  ``run_in_s``: run-in before the first predicted sample (default model_forces.run_in_s).
    """
    delay = sensor_delay_s(model)
    first = window_start(ri, window_s)
    query = ri.time_s[first:] - delay
    run_in = default_run_in_s(model, ri.frequency_hz) if run_in_s is None else run_in_s
    t_start = max(float(ri.time_s[first] - run_in - max(delay, 0.0)), float(ri.ext_time_s[0]))
    t_end = min(float(query[-1]) + 1e-6, float(ri.ext_time_s[-1]))
    if query[0] < t_start or query[-1] > ri.ext_time_s[-1]:
        raise SimulationError(f"{ri.file}: delay {delay!r} s reaches outside the prepared input")
    return first, t_start, t_end, query


def orbit_mean_deflection_m(model, ri: RunInput) -> float:
    """The model's mean compression (m) on the run's measured periodic relative motion."""
    z, zd, _, v = Cycle(ri.file, ri.frequency_hz, ri.quantity, ri.base, ri.mass).relative_state(
        sensor_delay_s(model), gain=sensor_gain(model))
    D0 = float(mean_deflection_m(model, z, zd, v)[0])
    if not np.isfinite(D0):
        raise ValueError(f"no mean compression for the orbit (Newton gave {D0})")
    return D0


def initial_state(model, ri: RunInput, traj, t_start: float, branching: bool = False):
    """(positions, velocities, stack splits or None) at t_start: the mass at the model's mean
    compression of the orbit plus the record's periodic relative motion there (z, dz/dt from
    the harmonic fits); a stack with branches starts on the branch of its static equilibrium
    (``branching``).  The mean is not the static compression: an asymmetric spring drifts
    (residuals.mean_deflection_m); starting the orbit off its mean kicks the free mode, which
    near a quasi-zero-stiffness point (or a 2:1 parametric resonance) outlives any run-in."""
    xb = float(traj.value(t_start)[0, 0])
    vb = float(traj.EvalDerivative(t_start, 1)[0, 0])
    try:
        D_mean = orbit_mean_deflection_m(model, ri)
        splits = model.static_equilibrium(xb).splits if branching else None
    except ValueError as exc:
        raise SimulationError(f"{ri.file}: the model has no static equilibrium: {exc}") from None
    q = np.array([xb - (D_mean + float(ri.relative(t_start)))])
    v = np.array([vb - float(ri.relative(t_start, 1))])
    return q, v, splits


@dataclass(frozen=True)
class OrbitStart:
    """A periodic orbit to start a simulation on, without a run-in (the frequency domain's answer:
    harmonic_cost.HarmonicPrediction.orbit_start): the real Fourier coefficients
    [a0, a1, b1, ...] in the phase 2 pi ``base_frequency_hz`` t of every body's position
    (``positions``, (2 H + 1, bodies), m), of the base motion it was solved for (``base``,
    (2 H + 1,)) and of the internal states (``internal``, (2 H + 1, s), or None)."""

    base_frequency_hz: float
    positions: np.ndarray
    base: np.ndarray
    internal: np.ndarray | None = None

    def _synthesis(self, t: float):
        H = (self.base.size - 1) // 2
        k = np.arange(1, H + 1)
        w = 2.0 * np.pi * self.base_frequency_hz
        E = np.concatenate([[1.0], np.ravel(np.column_stack([np.cos(k * w * t), np.sin(k * w * t)]))])
        dE = np.concatenate([[0.0], np.ravel(np.column_stack([-k * w * np.sin(k * w * t), k * w * np.cos(k * w * t)]))])
        return E, dE

    def state(self, t: float):
        """(positions (n,), velocities (n,), x_b, v_b, internal states (s,) or None) at time t."""
        E, dE = self._synthesis(t)
        z = None if self.internal is None else E @ self.internal
        return E @ self.positions, dE @ self.positions, float(E @ self.base), float(dE @ self.base), z


def internal_states_by_element(model, z) -> dict:
    """{element name: its internal states} of a state vector (model order of the elements)."""
    out, i = {}, 0
    for e in model.elements:
        if e.N_STATES:
            out[e.name] = tuple(float(v) for v in z[i:i + e.N_STATES])
            i += e.N_STATES
    return out


def orbit_initial_state(model, start: OrbitStart, traj, t_start: float, branching: bool = False):
    """(positions, velocities, internal states by element or None, splits or None) at t_start on the
    orbit ``start``: the bodies where the orbit has them relative to the base, the played-back base
    being where ``traj`` has it (its offset from the orbit's base is the integrated record's constant)."""
    x, v, xb_o, vb_o, z = start.state(t_start)
    xb = float(traj.value(t_start)[0, 0])
    vb = float(traj.EvalDerivative(t_start, 1)[0, 0])
    try:
        splits = model.static_equilibrium(xb - xb_o).splits if branching else None
    except ValueError as exc:
        raise SimulationError(f"the model has no static equilibrium: {exc}") from None
    internal = None if z is None else internal_states_by_element(model, z)
    return x + (xb - xb_o), v + (vb - vb_o), internal, splits


def set_initial_state(model, ri: RunInput, built, context, traj, t_start: float, start: OrbitStart | None = None):
    """Time t_start and :func:`initial_state` (or, on an orbit ``start``, :func:`orbit_initial_state`)
    in the root ``context`` of ``built`` (a RigDiagram)."""
    context.SetTime(t_start)
    if start is not None:
        q, v, internal, splits = orbit_initial_state(model, start, traj, t_start, built.forces.has_branch_state)
        built.set_state(context, q, v, internal, splits)
        return
    q, v, splits = initial_state(model, ri, traj, t_start, built.forces.has_branch_state)
    built.set_state(context, q, v, None, splits)


def structure_key(model) -> tuple:
    """What a built diagram fixes: the bodies, the excitation node, and each element's type,
    name, nodes, options, parameter count (a stack's disk count) and whether it keeps a
    branch in abstract state.  The masses, g and every parameter value are set per
    simulation (numeric parameters in the context); the sensor terms act on the output."""
    return (model.body_names, model.excitation.node,
            tuple((e.TYPE, e.name, e.between, len(e.values), tuple(sorted(e.options.items())), e.has_branch_state)
                  for e in model.elements))


def simulate_run(model, run_input: RunInput, accuracy: float = DEFAULT_ACCURACY, window_s: float | None = None,
                 run_in_s: float | None = None, start=None) -> Prediction:
    """Simulate ``model`` driven by the run's measured base motion; predict the mass channel.

    ``window_s``: predict only the record's last max(window_s, 4 periods) (refits);
    ``run_in_s``: run-in before the first predicted sample (default model_forces.run_in_s).
    One simulation; to simulate many models on the same run, keep a :class:`RunEngine`.
    """
    return RunEngine(run_input).simulate(model, accuracy, window_s, run_in_s, start)


class RunEngine:
    """Simulates models on one run with built diagrams and Simulators, reused.

    Parameters live in the Context, as in Drake's pendulum and rimless-wheel examples: the
    masses, g and every element's parameters are set before each simulation, so models that
    differ only in values share a diagram, and the mass sensor's delay and gain act on the
    output.  A model of another :func:`structure_key` (an element added or removed) builds
    another, kept with the last MAX_BUILT (a selection goes back and forth between a model
    and the model with a candidate).  The base trajectory (a cubic Hermite through the
    prepared input) and its derivative are built once.  Not thread-safe: one engine per run
    per process.
    """

    def __init__(self, run_input: RunInput):
        self.run_input = run_input
        self.trajectory = base_trajectory(run_input)
        self.trajectory_rate = self.trajectory.derivative(1)
        self.builds = 0
        self._built = OrderedDict()  # structure key -> (RigDiagram, Simulator)

    def _engine(self, model, key):
        found = self._built.get(key)
        if found is not None:
            self._built.move_to_end(key)
            return found
        built = build_model_diagram(model, self.trajectory)
        simulator = make_simulator(built.diagram, "runge_kutta5", DEFAULT_ACCURACY, max_step_s=MAX_STEP_S)
        self._built[key] = (built, simulator)
        self.builds += 1
        while len(self._built) > MAX_BUILT:
            self._built.popitem(last=False)
        return built, simulator

    def simulate(self, model, accuracy: float = DEFAULT_ACCURACY, window_s: float | None = None,
                 run_in_s: float | None = None, start: OrbitStart | None = None) -> Prediction:
        """As :func:`simulate_run`, on this engine's run; ``start``: begin on that periodic orbit
        (no run-in unless ``run_in_s`` asks for one)."""
        ri, traj = self.run_input, self.trajectory
        if start is not None and run_in_s is None:
            run_in_s = 0.0
        first, t_start, t_end, query = simulation_window(model, ri, window_s, run_in_s)
        key = structure_key(model)
        built, simulator = self._engine(model, key)
        context = simulator.get_mutable_context()
        built.plant.set_masses(built.plant.GetMyMutableContextFromRoot(context), model.masses_kg, model.gravity_m_s2)
        built.forces.set_parameter_vector(built.forces.GetMyMutableContextFromRoot(context),
                                          [v for e in model.elements for v in e.values])
        # a new integrator each time: a reused one would start from the last simulation's step
        # size, and a prediction must not depend on what the process simulated before
        ResetIntegratorFromFlags(simulator, "runge_kutta5", MAX_STEP_S)
        integrator = simulator.get_mutable_integrator()
        integrator.set_target_accuracy(accuracy)
        context.SetAccuracy(accuracy)
        reset_budget(simulator)
        set_initial_state(model, ri, built, context, traj, t_start, start)
        try:
            simulator.Initialize()
            integrator.StartDenseIntegration()
            simulator.AdvanceTo(t_end)
            dense = integrator.StopDenseIntegration()
        except RuntimeError as exc:
            self._built.pop(key, None)  # an interrupted simulator is not reused
            raise SimulationError(f"{ri.file}: simulation failed at t = {context.get_time():.6f} s "
                                  f"(record starts at {ri.time_s[0]:.6f} s): {exc}") from None
        except BaseException:
            self._built.pop(key, None)
            raise
        state = dense.vector_values(query)  # the bodies' [q, v] come first in the diagram's state
        gain = sensor_gain(model)
        if ri.quantity == "displacement":
            values = state[0] * gain
        else:
            xbq = traj.vector_values(query)[0]
            vbq = self.trajectory_rate.vector_values(query)[0]
            F = restoring_force_n(model, xbq - state[0], vbq - state[1], state[1])
            values = (F / model.mass_kg - model.gravity_m_s2) * gain
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise SimulationError(f"{ri.file}: the prediction is not finite at t = {ri.time_s[first + bad[0]]:.6f} s")
        return Prediction(ri.file, values, integrator.get_num_steps_taken(),
                          integrator.get_num_derivative_evaluations(), first)
