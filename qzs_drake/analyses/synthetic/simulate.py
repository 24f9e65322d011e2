"""One stepped-sine run of a true model, simulated with the project's Drake diagram.

The diagram is ``diagrams.disk_stack.build_disk_stack_diagram`` with the true plant (a
``DiskStackPlant`` of the true stack and mass, or a ``LinearSpringPlant``), the true
force terms as dampers, and a ``HarmonicBaseExcitation`` source (the shaker's
fundamental and its harmonics).  The mass starts at its static equilibrium under the
base's initial position, moving with the base (no relative motion), at t = 0; the
record is sampled from ``settle_s`` on at the sample rate by advancing the simulator
to each sample time and reading the ports (so the samples are the continuous solution,
not an interpolation).  A sensor delay is realised exactly: the mass channel is read at
t_k - delay (the ``SensorDelay`` system would interpolate between its samples; reading
the continuous solution at the shifted times needs no interpolation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.synthetic.effects import TrueModel
from qzs_drake.errors import ComputationError, InputError
from qzs_drake.physics.disk_stack import NoEquilibriumError


@dataclass(frozen=True)
class BaseMotion:
    """The shaker's actual base motion: sines of (0-pk amplitude m, frequency Hz, phase rad)."""

    components: tuple

    def evaluate(self, t_s):
        """(x m, v m/s, a m/s^2) at times ``t_s``."""
        t = np.asarray(t_s, dtype=float)
        x, v, a = np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)
        for amp, f, phase in self.components:
            w = 2.0 * math.pi * f
            s, c = np.sin(w * t + phase), np.cos(w * t + phase)
            x, v, a = x + amp * s, v + amp * w * c, a - amp * w * w * s
        return x, v, a


@dataclass(frozen=True)
class SimulatedRun:
    """Noise-free signals at the record's sample times (SI).

    ``mass_*``: the mass as its sensor sees it (delayed by the sensor delay, if any);
    ``true_mass_acc_m_s2``: without the delay.  Positions from the unloaded configuration.
    """

    time_s: np.ndarray
    base_disp_m: np.ndarray
    base_acc_m_s2: np.ndarray
    mass_disp_m: np.ndarray
    mass_acc_m_s2: np.ndarray
    true_mass_acc_m_s2: np.ndarray
    steps: int


def build_true_diagram(model: TrueModel, base: BaseMotion):
    """The Drake diagram of ``model`` driven by ``base`` (a ``DiskStackDiagram``)."""
    from qzs_drake.diagrams.disk_stack import build_disk_stack_diagram
    from qzs_drake.systems.disk_stack_plant import DiskStackPlant
    from qzs_drake.systems.harmonic_base_excitation import HarmonicBaseExcitation
    from qzs_drake.systems.linear_spring_plant import LinearSpringPlant

    if model.stack is not None:
        plant = DiskStackPlant(model.stack, model.mass_kg, model.gravity_m_s2)
    else:
        plant = LinearSpringPlant(model.linear_stiffness_n_per_m, model.mass_kg, model.gravity_m_s2)
    amps, freqs, phases = zip(*base.components)
    source = HarmonicBaseExcitation(amps, freqs, phases)
    return build_disk_stack_diagram(plant=plant, source=source,
                                    dampers=[term.make_system() for term in model.forces], log_signals=())


def simulate_run(model: TrueModel, base: BaseMotion, settle_s: float, record_s: float,
                 sample_rate_hz: float, accuracy: float) -> SimulatedRun:
    """Simulate and sample one run (module docstring).  ComputationError if it fails."""
    from qzs_drake.diagrams.simulation import make_simulator

    n = int(round(record_s * sample_rate_hz))
    t_rec = settle_s + np.arange(n) / sample_rate_hz
    delay = model.sensor_delay_s
    if delay > settle_s:
        raise ComputationError(f"sensor delay {delay:g} s exceeds settle_s {settle_s:g} s: the delayed "
                               "mass channel would start before the simulation")
    built = build_true_diagram(model, base)
    simulator = make_simulator(built.diagram, accuracy=accuracy, max_step_s=1e-2)
    root = simulator.get_mutable_context()
    plant, source = built.plant, built.source
    xb0, vb0, _ = base.evaluate(np.array([0.0]))
    try:
        x0 = plant.set_static_equilibrium(root, base_position_m=float(xb0[0]))
    except NoEquilibriumError as exc:
        raise InputError(f"true model (mass_kg {model.mass_kg:g} with the effects): {exc}") from None
    plant.GetMyMutableContextFromRoot(root).SetContinuousState(np.array([x0, float(vb0[0])]))

    base_port, base_ctx = source.GetOutputPort("base_motion"), source.GetMyContextFromRoot(root)
    acc_port, state_port = plant.GetOutputPort("mass_acceleration"), plant.GetOutputPort("mass_state")
    plant_ctx = plant.GetMyContextFromRoot(root)
    # every time to stop at: the record's times (base, true mass) and t - delay (mass channel)
    times = np.unique(np.concatenate([t_rec, t_rec - delay]))
    at = {float(t): i for i, t in enumerate(times)}
    acc = np.empty(times.size)
    pos = np.empty(times.size)
    xb = np.empty(times.size)
    ab = np.empty(times.size)
    try:
        simulator.Initialize()
        for i, t in enumerate(times):
            simulator.AdvanceTo(float(t))
            acc[i] = acc_port.Eval(plant_ctx)[0]
            pos[i] = state_port.Eval(plant_ctx)[0]
            motion = base_port.Eval(base_ctx)
            xb[i], ab[i] = motion[0], motion[2]
    except RuntimeError as exc:
        state = root.get_continuous_state_vector().CopyToVector()
        raise ComputationError(f"synthetic run at {base.components[0][1]:g} Hz: simulation failed at "
                               f"t = {root.get_time():.6f} s, state [x m, v m/s] = {state.tolist()}: {exc}") from None
    rec = np.array([at[float(t)] for t in t_rec])
    late = np.array([at[float(t)] for t in t_rec - delay])
    out = SimulatedRun(t_rec, xb[rec], ab[rec], pos[late], acc[late], acc[rec],
                       simulator.get_integrator().get_num_steps_taken())
    for name in ("base_disp_m", "base_acc_m_s2", "mass_disp_m", "mass_acc_m_s2"):
        values = getattr(out, name)
        if not np.all(np.isfinite(values)):
            k = int(np.flatnonzero(~np.isfinite(values))[0])
            raise ComputationError(f"synthetic run at {base.components[0][1]:g} Hz: {name} is not finite at "
                                   f"t = {t_rec[k]:.6f} s")
    return out
