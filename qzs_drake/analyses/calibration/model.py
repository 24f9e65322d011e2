"""The model being calibrated, and its Drake simulation driven by the measured base motion.

``ModelSpec`` is everything the loop can change: mass, stack (or linear spring), viscous c,
Coulomb mu (F_c = mu m g, seed 000 Fig. 5), DIN EN 16984 edge friction w, quadratic c2,
and the sensor delay.  ``simulate_run`` builds the diagram

    TrajectorySource (measured base motion, C++) --base_motion--> DiskStackPlant | LinearSpringPlant
          plant --stack_kinematics--> CombinedDamper --force--> plant.external_force

(two Python blocks: the plant and one damper) and integrates it with Drake's
error-controlled RK5.  The record's samples are not logged (that would force a step per
sample); the integrator's dense output (Hermite) gives the state at the record's own
times, and the model's outputs there follow algebraically (the plant's own equations:
``mass_acceleration = (F_spring + F_damper) / m - g``).  The sensor delay is the
relation of :class:`qzs_drake.systems.sensor_delay.SensorDelay`, y(t_k) = u(t_k - delay),
evaluated on that trajectory.

Input.  Acceleration records: the measured base acceleration is played back
(``integrate_measured_acceleration``: exact integration of the piecewise-linear samples,
drift removed), preceded by a run-in of the record's periodic part (its harmonic fit).
Displacement records: the base displacement's harmonic fit (differentiating laser noise
twice would swamp the input with noise; what is not periodic at f is dropped).

Initial state.  The record's periodic relative motion z = x_b - x (harmonic fits of the
measured channels) gives the relative position and velocity at the start of the
run-in; the mean compression is the model's static deflection.  The run-in (five
viscous time constants 2 m / c, 1 to 3 s, whole periods) then lets the model settle into
its own periodic steady state under the measured input's periodic part, so the
prediction starts in steady state whether or not the model matches the data.
"""

from __future__ import annotations

from qzs_drake.errors import ComputationError

import math
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
import multiprocessing

import numpy as np

from qzs_drake.analyses.calibration.signals import Periodic, fit_periodic, n_harmonics, uniform_times
from qzs_drake.physics.disk_stack import DiskStack
from qzs_drake.systems.combined_damper import combined_force_law
from qzs_drake.systems.dampers import DEFAULT_VELOCITY_SCALE_M_S

MAX_RUN_IN_S = 3.0
MIN_RUN_IN_S = 1.0
DEFAULT_ACCURACY = 1e-8


class SimulationError(ComputationError):
    """The model could not be simulated for a run: the message says which run, when and why."""


# --------------------------------------------------------------------- model
@dataclass(frozen=True)
class ModelSpec:
    """A model of the rig.  SI: kg, m/s^2, N/m, N s/m, N s^2/m^2, s."""

    mass_kg: float
    gravity_m_s2: float = 9.81
    stack: DiskStack | None = None
    linear_stiffness_n_per_m: float | None = None
    c_n_s_per_m: float = 0.0
    mu: float = 0.0  # Coulomb: friction force = mu * mass * g
    edge_friction: float = 0.0  # DIN EN 16984 edge friction factor w
    c2_n_s2_per_m2: float = 0.0
    delay_s: float = 0.0  # the mass channel lags the base channel by this
    velocity_scale_m_s: float = DEFAULT_VELOCITY_SCALE_M_S
    _cache: dict = field(default_factory=dict, compare=False, repr=False, hash=False)

    def __post_init__(self):
        if (self.stack is None) == (self.linear_stiffness_n_per_m is None):
            raise ValueError("ModelSpec: give exactly one of stack or linear_stiffness_n_per_m")
        for name in ("mass_kg", "velocity_scale_m_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"ModelSpec.{name}: must be finite and > 0, got {float(v)!r}")
        for name in ("c_n_s_per_m", "mu", "edge_friction", "c2_n_s2_per_m2"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"ModelSpec.{name}: must be finite and >= 0, got {float(v)!r}")
        if self.edge_friction >= 1.0:
            raise ValueError(f"ModelSpec.edge_friction: must be < 1, got {self.edge_friction!r}")
        if not math.isfinite(self.delay_s):
            raise ValueError(f"ModelSpec.delay_s: must be finite, got {self.delay_s!r}")

    def with_(self, **changes) -> "ModelSpec":
        # the stack's tabulated loading path depends on the stack only: keep it if unchanged
        keep = {"table": self._cache["table"]} if "stack" not in changes and "table" in self._cache else {}
        return replace(self, _cache=keep, **changes)

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_cache"] = {}
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)

    @property
    def coulomb_force_n(self) -> float:
        return self.mu * self.mass_kg * self.gravity_m_s2

    @property
    def damper_parameters(self) -> tuple:
        """Parameters of CombinedDamper / combined_force_law, in its order."""
        return (self.c_n_s_per_m, self.coulomb_force_n, self.edge_friction, self.c2_n_s2_per_m2,
                self.velocity_scale_m_s)

    @property
    def has_damping(self) -> bool:
        return any(self.damper_parameters[:4])

    # ----------------------------------------------------------- forces
    def spring_force_n(self, D_m, with_stiffness: bool = False):
        """Elastic force of the stack / spring (N) at compressions D (m), vectorised.

        ``with_stiffness``: (force, tangent stiffness N/m).
        """
        D = np.asarray(D_m, dtype=float)
        if self.stack is None:
            F = self.linear_stiffness_n_per_m * D
            return (F, np.full(D.shape, self.linear_stiffness_n_per_m)) if with_stiffness else F
        return stack_force_n(self.stack, D, self._cache, with_stiffness)

    def damping_force_n(self, D_m, Ddot_m_s, spring_force_n) -> np.ndarray:
        """Force of the CombinedDamper (N, on the mass, upward), vectorised."""
        return combined_force_law(np.tanh, self.damper_parameters, np.asarray(D_m), np.asarray(Ddot_m_s),
                                  np.asarray(spring_force_n))

    def static_deflection_m(self) -> float:
        """Compression at static equilibrium under gravity (lowest stable one for a stack)."""
        load = self.mass_kg * self.gravity_m_s2
        if self.stack is None:
            return load / self.linear_stiffness_n_per_m
        if "static" not in self._cache:
            self._cache["static"] = self.stack.stable_equilibria_for_load(load)[0].total_deflection_m
        return self._cache["static"]

    def tangent_stiffness_n_per_m(self, D_m: float) -> float:
        return float(self.spring_force_n(np.array([D_m]), with_stiffness=True)[1][0])

    def run_in_s(self, frequency_hz: float) -> float:
        """Five viscous time constants 2 m / c, within [1, 3] s, rounded up to whole periods."""
        tau = 2.0 * self.mass_kg / self.c_n_s_per_m if self.c_n_s_per_m > 0 else math.inf
        seconds = min(MAX_RUN_IN_S, max(MIN_RUN_IN_S, 5.0 * tau))
        return math.ceil(seconds * frequency_hz - 1e-9) / frequency_hz


def stack_force_n(stack: DiskStack, D, cache=None, with_stiffness: bool = False):
    """Force (N) of a series stack at compressions D (m), on the loading-path branch.

    One disk: its polynomial.  Two disks: Newton on the bottom-disk deflection u,
    P_top(D - u) = P_bottom(u) (seed 000 Fig. 6), vectorised, started from the loading
    path tabulated by ``DiskStack.track_path``.  More disks: ``DiskStack.track_state``
    point by point from the tabulated split.  ``with_stiffness``: also return the stack
    stiffness dF/dD = 1 / sum(1/k_i) (N/m).
    """
    D = np.asarray(D, dtype=float)
    disks = stack.disks
    if len(disks) == 1:
        F = disks[0].force_n(D)
        return (F, disks[0].stiffness_n_per_m(D)) if with_stiffness else F
    cache = {} if cache is None else cache
    if len(disks) == 2 and not any(d.stationary_deflections_m() for d in disks):
        return _monotone_pair_force(disks, D, with_stiffness)
    if "table" not in cache:
        h_sum = sum(d.cone_height_m for d in disks)
        grid = np.linspace(-0.5 * h_sum, 3.0 * h_sum, 71)
        states = stack.track_path(grid)
        cache["table"] = (grid, np.array([st.disk_deflections_m for st in states]))
    grid, splits = cache["table"]
    if len(disks) == 2:
        top, bottom = disks
        a3, a2, a1, _ = top.polynomial_coefficients()
        b3, b2, b1, _ = bottom.polynomial_coefficients()
        tol = 1e-12 * max(d.cone_height_m for d in disks)
        u = np.interp(D, grid, splits[:, 1])
        for _ in range(30):
            w = D - u
            kt = (3.0 * a3 * w + 2.0 * a2) * w + a1
            kb = (3.0 * b3 * u + 2.0 * b2) * u + b1
            step = (((a3 * w + a2) * w + a1) * w - ((b3 * u + b2) * u + b1) * u) / (kt + kb)
            u = u + step
            if np.max(np.abs(step), initial=0.0) < tol:
                break
        if np.all(np.isfinite(u)) and np.all(kt + kb > 0.0):
            return _pair_result(top, bottom, D, u, with_stiffness)
    F = np.empty(D.shape)
    K = np.empty(D.shape)
    for i, Di in enumerate(D.reshape(-1)):
        guess = [np.interp(Di, grid, splits[:, j]) for j in range(len(disks))]
        st, _ = stack.track_state(float(Di), guess)
        F.reshape(-1)[i] = st.force_n
        K.reshape(-1)[i] = st.stack_stiffness_n_per_m
    return (F, K) if with_stiffness else F


def _monotone_pair_force(disks, D, with_stiffness):
    """Two disks whose forces rise monotonically (h0/t below the zero-stiffness ratio): the
    split P_top(D - u) = P_bottom(u) is unique, g(u) = P_top(D - u) - P_bottom(u) falls
    monotonically, and Newton safeguarded by bisection on [min(0, D), max(0, D)] finds it."""
    top, bottom = disks
    a3, a2, a1, _ = top.polynomial_coefficients()
    b3, b2, b1, _ = bottom.polynomial_coefficients()
    lo, hi = np.minimum(D, 0.0), np.maximum(D, 0.0)
    u = 0.5 * D
    tol = 1e-13 * max(d.cone_height_m for d in disks)
    for _ in range(60):
        w = D - u
        g = ((a3 * w + a2) * w + a1) * w - ((b3 * u + b2) * u + b1) * u
        lo = np.where(g > 0, u, lo)  # g > 0: the root is above u
        hi = np.where(g > 0, hi, u)
        J = (3.0 * a3 * w + 2.0 * a2) * w + a1 + (3.0 * b3 * u + 2.0 * b2) * u + b1
        new = u + g / J
        new = np.where((new > lo) & (new < hi), new, 0.5 * (lo + hi))
        done = np.max(np.abs(new - u), initial=0.0) < tol
        u = new
        if done:
            break
    return _pair_result(top, bottom, D, u, with_stiffness)


def _pair_result(top, bottom, D, u, with_stiffness):
    """Force (and series stiffness k_t k_b / (k_t + k_b)) of a two-disk stack split at u."""
    F = bottom.force_n(u)
    if not with_stiffness:
        return F
    kt = top.stiffness_n_per_m(D - u)
    kb = bottom.stiffness_n_per_m(u)
    return F, kt * kb / (kt + kb)


# ------------------------------------------------------------------- input
@dataclass(frozen=True)
class RunInput:
    """One run, prepared for simulation.  SI.  Times are the record's own."""

    file: str
    frequency_hz: float
    quantity: str  # "acceleration" | "displacement"
    time_s: np.ndarray  # the record's sample times (predictions are made here)
    ext_time_s: np.ndarray  # uniform grid: run-in, record, tail
    ext_base_disp_m: np.ndarray
    ext_base_vel_m_s: np.ndarray
    relative: Periodic  # periodic z = x_b - x (m), for the initial state
    base: Periodic  # periodic part of the measured base signal (m/s^2 or m)
    mass: Periodic  # periodic part of the measured mass signal
    n_harmonics: int


def _with_noise_of_full_fit(periodic: Periodic, t, y, f, fs) -> Periodic:
    """The noise of a signal is what is not periodic at f with *every* harmonic up to 0.45 fs:
    a stick-slip response has content above the K harmonics kept for analysis, and it must
    not count as noise."""
    n_all = n_harmonics(f, fs, max_order=10 ** 6, max_frequency_hz=math.inf)
    if n_all <= periodic.coefficients.size or t.size <= 2 * n_all + 10:
        return periodic
    noise = fit_periodic(t, y, f, n_all).noise_rms
    return Periodic(periodic.frequency_hz, periodic.coefficients, periodic.mean, noise, periodic.n_samples)


def prepare_run(run, sample_rate_hz: float) -> RunInput:
    """Harmonic fits of both channels, and the extended base motion to play back."""
    from qzs_drake.systems.base_excitation import integrate_measured_acceleration

    f = run.frequency_hz
    K = n_harmonics(f, sample_rate_hz)
    t = run.time_s
    base = _with_noise_of_full_fit(fit_periodic(t, run.base, f, K), t, run.base, f, sample_rate_hz)
    mass = _with_noise_of_full_fit(fit_periodic(t, run.mass, f, K), t, run.mass, f, sample_rate_hz)
    if run.quantity == "acceleration":
        relative = (base - mass).derivative(-2)
    else:
        rel = base - mass
        relative = rel.without_mean()
    t0, dt = uniform_times(t, sample_rate_hz)
    n_pre = int(math.ceil((MAX_RUN_IN_S + 1.0 / f) / dt)) + 2
    n_post = int(math.ceil(0.05 / dt)) + 2
    k = np.arange(-n_pre, t.size + n_post)
    ext_t = t0 + k * dt
    if run.quantity == "acceleration":
        acc = np.concatenate([base(ext_t[:n_pre]), run.base, base(ext_t[n_pre + t.size:])])
        x, v, _ = integrate_measured_acceleration(ext_t - ext_t[0], acc)
    else:
        x = base(ext_t) - base.mean
        v = base(ext_t, 1)
    return RunInput(run.file, f, run.quantity, np.asarray(t, dtype=float), ext_t, x, v, relative, base, mass, K)


# -------------------------------------------------------------- simulation
def build_model_diagram(spec: ModelSpec, base_trajectory):
    """(diagram, plant, damper or None) for ``spec`` driven by a base PiecewisePolynomial (m)."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import TrajectorySource

    from qzs_drake.systems.combined_damper import CombinedDamper
    from qzs_drake.systems.disk_stack_plant import DiskStackPlant
    from qzs_drake.systems.linear_spring_plant import LinearSpringPlant

    builder = DiagramBuilder()
    source = builder.AddNamedSystem("measured_base_motion", TrajectorySource(base_trajectory, output_derivative_order=2))
    if spec.stack is not None:
        plant = DiskStackPlant(spec.stack, spec.mass_kg, spec.gravity_m_s2)
    else:
        plant = LinearSpringPlant(spec.linear_stiffness_n_per_m, spec.mass_kg, spec.gravity_m_s2)
    builder.AddNamedSystem("plant", plant)
    builder.Connect(source.get_output_port(), plant.GetInputPort("base_motion"))
    damper = None
    # (ViscousDamperCpp would take the damper out of Python for viscous-only models, but
    # measured on these records it makes RK5 take ~40 % more steps and is slower overall)
    if spec.has_damping:
        damper = builder.AddNamedSystem("damper", CombinedDamper(*spec.damper_parameters))
        builder.Connect(plant.GetOutputPort("stack_kinematics"), damper.get_input_port())
        builder.Connect(damper.get_output_port(), plant.GetInputPort("external_force"))
    builder.ExportOutput(plant.GetOutputPort("mass_acceleration"), "mass_acceleration")
    builder.ExportOutput(plant.GetOutputPort("mass_state"), "mass_state")
    return builder.Build(), plant, damper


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


def set_initial_state(spec: ModelSpec, ri: RunInput, plant, context, traj, t_start: float):
    """Time t_start; the mass at the static compression plus the record's periodic relative
    motion there (z, dz/dt from the harmonic fits), the stack's node on its loading branch."""
    context.SetTime(t_start)
    xb = float(traj.value(t_start)[0, 0])
    vb = float(traj.EvalDerivative(t_start, 1)[0, 0])
    try:
        D_static = spec.static_deflection_m()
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
    """
    from qzs_drake.diagrams.simulation import make_simulator

    ri = run_input
    traj = base_trajectory(ri)
    diagram, plant, _ = build_model_diagram(spec, traj)
    first, t_start, t_end, query = simulation_window(spec, ri, window_s, run_in_s)
    simulator = make_simulator(diagram, "runge_kutta5", accuracy, max_step_s=0.01)
    context = simulator.get_mutable_context()
    set_initial_state(spec, ri, plant, context, traj, t_start)
    integrator = simulator.get_mutable_integrator()
    try:
        simulator.Initialize()
        integrator.StartDenseIntegration()
        simulator.AdvanceTo(t_end)
        dense = integrator.StopDenseIntegration()
    except RuntimeError as exc:
        raise SimulationError(f"{ri.file}: simulation failed at t = {context.get_time():.6f} s "
                              f"(record starts at {ri.time_s[0]:.6f} s): {exc}") from None
    state = dense.vector_values(query)
    if ri.quantity == "displacement":
        values = state[0]
    else:
        xbq = traj.vector_values(query)[0]
        vbq = traj.derivative(1).vector_values(query)[0]
        D = xbq - state[0]
        Ddot = vbq - state[1]
        F = spec.spring_force_n(D)
        values = (F + spec.damping_force_n(D, Ddot, F)) / spec.mass_kg - spec.gravity_m_s2
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise SimulationError(f"{ri.file}: the prediction is not finite at t = {ri.time_s[first + bad[0]]:.6f} s")
    return Prediction(ri.file, values, integrator.get_num_steps_taken(), integrator.get_num_derivative_evaluations(),
                      first)


# ------------------------------------------------------------ parallel
_WORKER_RUNS = None


def _init_worker(run_inputs):
    global _WORKER_RUNS
    _WORKER_RUNS = run_inputs
    import pydrake.systems.analysis  # noqa: F401  (import once per worker, not per task)


def _worker_task(args):
    return _simulate_local(_WORKER_RUNS, args)


def _mp_context():
    """fork where the platform has it (workers start at once, inherit the imports, and a
    caller's script needs no ``if __name__ == "__main__"`` guard); spawn elsewhere."""
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def available_cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


class Predictor:
    """Simulates a model on every run, in parallel processes (independent runs).

    ``jobs``: worker processes (default: the available cores, at most the number of runs);
    1 simulates in this process.  Use as a context manager so the workers are shut down.
    """

    def __init__(self, run_inputs, jobs: int | None = None, accuracy: float = DEFAULT_ACCURACY):
        self.run_inputs = list(run_inputs)
        self.accuracy = accuracy
        n = available_cores() if jobs is None else int(jobs)
        self.jobs = max(1, min(n, len(self.run_inputs)))
        self._pool = None
        self.simulations = 0
        if self.jobs > 1:
            self._pool = ProcessPoolExecutor(self.jobs, mp_context=_mp_context(),
                                             initializer=_init_worker, initargs=(self.run_inputs,))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None

    def predict_many(self, specs_and_runs, accuracy: float | None = None, window_s=None, run_in_s=None):
        """Predictions for a list of (spec, run index) pairs, in order (see simulate_run).

        A simulation that fails gives its SimulationError in its place (not raised)."""
        acc = self.accuracy if accuracy is None else accuracy
        tasks = [(spec, i, acc, window_s, run_in_s) for spec, i in specs_and_runs]
        self.simulations += len(tasks)
        if self._pool is None:
            return [_simulate_local(self.run_inputs, t) for t in tasks]
        return list(self._pool.map(_worker_task, tasks))

    def predict(self, spec: ModelSpec, runs=None, accuracy: float | None = None):
        """Predictions of ``spec`` for the runs (indices; default all); raises the first failure."""
        idx = range(len(self.run_inputs)) if runs is None else runs
        out = self.predict_many([(spec, i) for i in idx], accuracy)
        for p in out:
            if isinstance(p, SimulationError):
                raise p
        return out


def _simulate_local(run_inputs, task):
    """A Prediction, or the SimulationError (returned, not raised: the caller decides)."""
    spec, index, accuracy, window_s, run_in_s = task
    try:
        return simulate_run(spec, run_inputs[index], accuracy, window_s, run_in_s)
    except SimulationError as exc:
        return exc
