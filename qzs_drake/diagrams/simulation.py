"""Simulator set-up with a documented default integrator and accuracy.

Default: Drake's error-controlled 5th-order Runge-Kutta ("runge_kutta5") at target
accuracy 1e-8.  RK5 takes about 10x fewer steps than RK3 on these smooth problems.
Drake measures the error of each state relative to max(|x_i|, 1), so on metre-scale
states of a sub-millimetre motion the accuracy is effectively absolute (metres, m/s):
1e-8 keeps first-harmonic transmissibility within 0.01 dB of a DOP853 rtol 1e-9
reference on the seed-000 sweep (benchmarks/sweep_seed000.py).

Any Drake scheme name works: "runge_kutta2", "runge_kutta3", "runge_kutta5",
"bogacki_shampine3", "radau1", "radau3", "implicit_euler", "velocity_implicit_euler",
"explicit_euler" (the last one fixed-step: give ``max_step_s``).

Budget.  Every simulator made here carries a :class:`SimulationBudget` (a Drake monitor,
called after each step): it stops a simulation whose steps have become so small that it
would run for hours (more than ``max_steps_per_simulated_s`` steps per simulated second,
judged over windows of ``window_steps`` steps), whose state is no longer finite, or that
has run longer than ``wall_s`` seconds of wall time.  :func:`advance_to` turns such a
stop (or any integrator failure) into a :class:`~qzs_drake.errors.ComputationError` that
says what gave up, the simulation time and the state there.
"""

from __future__ import annotations

import contextlib
import math
import signal
import threading
import time
import weakref
from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import EventStatus

from qzs_drake.errors import ComputationError

DEFAULT_INTEGRATOR = "runge_kutta5"
DEFAULT_ACCURACY = 1e-8
DEFAULT_MAX_STEP_S = 1e-2
FIXED_STEP_INTEGRATORS = ("explicit_euler", "runge_kutta2", "semi_explicit_euler", "symplectic_euler")


@dataclass
class SimulationBudget:
    """Limits that stop a simulation that would never finish (see the module docstring).

    ``max_steps_per_simulated_s``: mean steps per simulated second allowed over any window of
    ``window_steps`` steps (default 2e5: a mean step of 5 us; the shipped models take
    100-3000 steps per simulated second).  ``wall_s``: wall-clock seconds for the whole life
    of the simulator (None: no limit).  ``stalled_s``: wall seconds without one successful
    step (while the integrator keeps evaluating) after which :func:`advance_to` gives up.
    """

    max_steps_per_simulated_s: float = 2e5
    window_steps: int = 20000
    wall_s: float | None = None
    stalled_s: float = 3.0

    def __post_init__(self):
        if not (math.isfinite(self.max_steps_per_simulated_s) and self.max_steps_per_simulated_s > 0):
            raise ValueError(f"max_steps_per_simulated_s: must be finite and > 0, got {self.max_steps_per_simulated_s!r}")
        if self.wall_s is not None and not (math.isfinite(self.wall_s) and self.wall_s > 0):
            raise ValueError(f"wall_s: must be finite and > 0 (or None), got {self.wall_s!r}")


_MONITORS = weakref.WeakValueDictionary()


class _BudgetMonitor:
    """The per-step Drake monitor that enforces a SimulationBudget; remembers why it stopped."""

    def __init__(self, diagram, budget: SimulationBudget):
        self.diagram, self.budget = diagram, budget
        self.steps = 0
        self.window_start = None  # simulated time at the start of the window
        self.wall_start = time.perf_counter()
        self.reason = None
        self.last_good = None  # (t, x) of a recent accepted step with a finite state

    def __call__(self, context):
        self.steps += 1
        b = self.budget
        t = context.get_time()
        if self.window_start is None:
            self.window_start = t
            self.last_good = (t, context.get_continuous_state_vector().CopyToVector())
        if self.steps % 64 == 0 or self.steps % b.window_steps == 0:
            x = context.get_continuous_state_vector().CopyToVector()
            if not np.all(np.isfinite(x)):
                return self._fail(context, "the state is no longer finite (the simulation diverged)")
            self.last_good = (t, x)
            if b.wall_s is not None and time.perf_counter() - self.wall_start > b.wall_s:
                return self._fail(context, f"wall-clock budget of {b.wall_s:g} s used up")
            if self.steps % b.window_steps == 0:
                advanced = t - self.window_start
                if advanced * b.max_steps_per_simulated_s < b.window_steps:
                    return self._fail(context, f"step budget exceeded: {b.window_steps} steps advanced the "
                                      f"simulation only {advanced:.3g} s (limit "
                                      f"{b.max_steps_per_simulated_s:g} steps per simulated second); the model "
                                      f"is too stiff for this integrator or its parameters are extreme")
                self.window_start = t
        return EventStatus.Succeeded()

    def note(self, context, why):
        t, x = context.get_time(), context.get_continuous_state_vector().CopyToVector()
        if not np.all(np.isfinite(x)) and self.last_good is not None:
            why += f" (state no longer finite; last finite state shown, at t = {self.last_good[0]:.6g} s)"
            t, x = self.last_good
        self.reason = (why, t, x)

    def _fail(self, context, why):
        self.note(context, why)
        return EventStatus.Failed(self.diagram, why)


def state_text(x) -> str:
    """A short text of a state vector for error messages."""
    return "[" + ", ".join(f"{float(v):.6g}" for v in np.ravel(x)) + "]"


class _Stopped(Exception):
    """Raised by the watchdog inside a simulation callback to stop it."""


@contextlib.contextmanager
def _watchdog(simulator, monitor):
    """While a simulation advances: once a second check the wall budget and whether the
    integrator still takes steps (a step size that collapses on a non-finite error estimate
    can make Drake retry one step for ever); stop it by raising inside the next callback."""
    if monitor is None or threading.current_thread() is not threading.main_thread() \
            or not hasattr(signal, "setitimer"):
        yield
        return
    integrator = simulator.get_integrator()
    last = {"steps": monitor.steps, "evals": integrator.get_num_derivative_evaluations(), "stalled": 0}

    def tick(signum, frame):
        b = monitor.budget
        if b.wall_s is not None and time.perf_counter() - monitor.wall_start > b.wall_s:
            monitor.note(simulator.get_context(), f"wall-clock budget of {b.wall_s:g} s used up")
            raise _Stopped
        evals = integrator.get_num_derivative_evaluations()
        if monitor.steps == last["steps"] and evals - last["evals"] > 1000:
            last["stalled"] += 1
            if last["stalled"] >= b.stalled_s:
                monitor.note(simulator.get_context(),
                             f"the integrator made no step in {b.stalled_s:g} s of wall time "
                             f"({evals - last['evals']} derivative evaluations in the last second): the "
                             f"step size collapsed (the model is too stiff, diverging or leaves its valid "
                             f"range)")
                raise _Stopped
        else:
            last["stalled"] = 0
        last["steps"], last["evals"] = monitor.steps, evals

    previous = signal.signal(signal.SIGALRM, tick)
    signal.setitimer(signal.ITIMER_REAL, 1.0, 1.0)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0, 0.0)
        signal.signal(signal.SIGALRM, previous)


@contextlib.contextmanager
def guarded(simulator, what: str = "simulation", target_s: float | None = None):
    """Run the ``simulator.AdvanceTo`` calls inside the block under the simulator's budget
    (one watchdog for the whole block); a budget stop, an integrator failure or an exception
    raised by the model becomes a ComputationError naming ``what``, the time reached and the
    state there (the last finite one if the state is no longer finite)."""
    monitor = _MONITORS.get(id(simulator))
    try:
        with _watchdog(simulator, monitor):
            yield
    except (RuntimeError, ValueError, ArithmeticError, _Stopped) as exc:
        if isinstance(exc, ComputationError):
            raise
        reason = getattr(monitor, "reason", None)
        if reason is not None:
            why, t, x = reason
            monitor.reason = None
        else:
            context = simulator.get_context()
            why = str(exc) if isinstance(exc, RuntimeError) else f"the model raised {type(exc).__name__}: {exc}"
            t, x = context.get_time(), context.get_continuous_state_vector().CopyToVector()
            if monitor is not None and monitor.last_good is not None:
                if not np.all(np.isfinite(x)):
                    why += f" (state no longer finite; last finite state shown, at t = {monitor.last_good[0]:.6g} s)"
                    t, x = monitor.last_good
                else:  # the state of a trial step; say where the last accepted step was too
                    why += (f" (last accepted step: t = {monitor.last_good[0]:.6g} s, state "
                            f"{state_text(monitor.last_good[1])})")
        target = "" if target_s is None else f" (target {target_s:.6g} s)"
        raise ComputationError(f"{what}: gave up at t = {t:.6g} s{target}, state {state_text(x)}: {why}") from None


def advance_to(simulator, t_s: float, what: str = "simulation") -> None:
    """``simulator.AdvanceTo(t_s)`` under its budget (see :func:`guarded`).

    Parameters
    ----------
    simulator : pydrake.systems.analysis.Simulator
        From :func:`make_simulator` (its budget applies).
    t_s : float
        Simulation time to reach, s.
    what : str
        What the error message calls this simulation.

    Raises
    ------
    qzs_drake.errors.ComputationError
        A budget stop, an integrator failure or an exception in the model: what, when
        (the time reached) and the state there.
    """
    with guarded(simulator, what, t_s):
        simulator.AdvanceTo(t_s)


def reset_budget(simulator) -> None:
    """A fresh budget monitor (same budget) for a simulator that is reused for a new
    simulation from an earlier time (its step window and wall clock start again)."""
    old = _MONITORS.get(id(simulator))
    budget = old.budget if old is not None else SimulationBudget()
    diagram = old.diagram if old is not None else simulator.get_system()
    monitor = _BudgetMonitor(diagram, budget)
    simulator.set_monitor(monitor)
    _MONITORS[id(simulator)] = monitor


def make_simulator(diagram, integrator: str = DEFAULT_INTEGRATOR, accuracy: float = DEFAULT_ACCURACY,
                   max_step_s: float = DEFAULT_MAX_STEP_S, context=None,
                   budget: SimulationBudget | None = None) -> Simulator:
    """A Simulator for ``diagram`` with the named integrator and target accuracy.

    ``accuracy`` is set both on the integrator and on the context (``SetAccuracy``),
    which error-controlled integrators with witness functions need.  ``budget``
    (default ``SimulationBudget()``) is installed as the simulator's monitor; advance with
    :func:`advance_to` to get its stops as ComputationError.

    Parameters
    ----------
    diagram : pydrake System
        What to simulate (any Drake system or diagram).
    integrator : str
        A Drake integrator scheme name (see the module docstring; default ``"runge_kutta5"``).
    accuracy : float
        Target accuracy, in (0, 1) (default 1e-8; ignored by fixed-step schemes).
    max_step_s : float
        Largest step, s (the step of a fixed-step scheme).
    context : pydrake Context, optional
        A context of ``diagram`` to simulate in (default: a new one).
    budget : SimulationBudget, optional
        Limits on steps per simulated second and wall time (default ``SimulationBudget()``).

    Returns
    -------
    pydrake.systems.analysis.Simulator

    Raises
    ------
    ValueError
        An accuracy outside (0, 1), a step that is not finite and > 0, an unknown scheme.

    Examples
    --------
    A Drake integrator fed a constant 2: x(t) = 2 t.

    >>> from pydrake.systems.framework import DiagramBuilder
    >>> from pydrake.systems.primitives import ConstantVectorSource, Integrator
    >>> builder = DiagramBuilder()
    >>> source = builder.AddSystem(ConstantVectorSource([2.0]))
    >>> integ = builder.AddSystem(Integrator(1))
    >>> _ = builder.Connect(source.get_output_port(), integ.get_input_port())
    >>> simulator = make_simulator(builder.Build())
    >>> advance_to(simulator, 1.5, "integrator demo")
    >>> float(simulator.get_context().get_continuous_state_vector()[0])
    3.0
    >>> make_simulator(integ, accuracy=2.0)
    Traceback (most recent call last):
    ...
    ValueError: make_simulator: accuracy must be in (0, 1), got 2.0
    """
    if isinstance(accuracy, bool) or not (isinstance(accuracy, (int, float)) and 0 < accuracy < 1):
        raise ValueError(f"make_simulator: accuracy must be in (0, 1), got {accuracy!r}")
    if isinstance(max_step_s, bool) or not (isinstance(max_step_s, (int, float)) and math.isfinite(max_step_s)
                                            and max_step_s > 0):
        raise ValueError(f"make_simulator: max_step_s must be finite and > 0, got {max_step_s!r}")
    simulator = Simulator(diagram, context) if context is not None else Simulator(diagram)
    try:
        ResetIntegratorFromFlags(simulator, integrator, max_step_s)
    except Exception as exc:  # Drake raises RuntimeError with the list of names
        raise ValueError(f"make_simulator: unknown integrator {integrator!r}: {exc}") from None
    integ = simulator.get_mutable_integrator()
    if integrator not in FIXED_STEP_INTEGRATORS:
        integ.set_target_accuracy(accuracy)
    simulator.get_mutable_context().SetAccuracy(accuracy)
    monitor = _BudgetMonitor(diagram, budget or SimulationBudget())
    simulator.set_monitor(monitor)
    _MONITORS[id(simulator)] = monitor  # weak: gone with the simulator
    return simulator
