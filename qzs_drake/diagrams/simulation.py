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
"""

from __future__ import annotations

from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator

DEFAULT_INTEGRATOR = "runge_kutta5"
DEFAULT_ACCURACY = 1e-8
DEFAULT_MAX_STEP_S = 1e-2
FIXED_STEP_INTEGRATORS = ("explicit_euler", "runge_kutta2", "semi_explicit_euler", "symplectic_euler")


def make_simulator(diagram, integrator: str = DEFAULT_INTEGRATOR, accuracy: float = DEFAULT_ACCURACY,
                   max_step_s: float = DEFAULT_MAX_STEP_S, context=None) -> Simulator:
    """A Simulator for ``diagram`` with the named integrator and target accuracy.

    ``accuracy`` is set both on the integrator and on the context (``SetAccuracy``),
    which error-controlled integrators with witness functions need.
    """
    if not (isinstance(accuracy, (int, float)) and 0 < accuracy < 1):
        raise ValueError(f"make_simulator: accuracy must be in (0, 1), got {accuracy!r}")
    if not (isinstance(max_step_s, (int, float)) and max_step_s > 0):
        raise ValueError(f"make_simulator: max_step_s must be > 0, got {max_step_s!r}")
    simulator = Simulator(diagram, context) if context is not None else Simulator(diagram)
    try:
        ResetIntegratorFromFlags(simulator, integrator, max_step_s)
    except Exception as exc:  # Drake raises RuntimeError with the list of names
        raise ValueError(f"make_simulator: unknown integrator {integrator!r}: {exc}") from None
    integ = simulator.get_mutable_integrator()
    if integrator not in FIXED_STEP_INTEGRATORS:
        integ.set_target_accuracy(accuracy)
    simulator.get_mutable_context().SetAccuracy(accuracy)
    return simulator
