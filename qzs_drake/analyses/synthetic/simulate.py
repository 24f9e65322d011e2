"""One stepped-sine run of a true model, simulated with the project's Drake diagram.

The diagram is :func:`qzs_drake.diagrams.rig.build_rig_diagram` of the true RigModel (its
bodies, every element, ``ElementForces`` + ``BodyPlant``) driven by a
``HarmonicBaseExcitation`` source (the shaker's fundamental and its harmonics).  The mass
starts at its static equilibrium under the base's initial position
(``RigDiagram.set_static_equilibrium``: friction and hysteresis relaxed, the stacks' branches
there), moving with the base (no relative motion), at t = 0; the record is sampled from
``settle_s`` on at the sample rate by advancing the simulator to each sample time and reading
the ports (so the samples are the continuous solution, not an interpolation).

Each sensor of the model (:class:`~qzs_drake.params.model.Sensor`) reads its node's
quantity through its terms: a ``sensor_delay`` is realised exactly, the port read at
t_k - delay (the ``SensorDelay`` system would interpolate between its samples; reading the
continuous solution at the shifted times needs no interpolation), and a ``sensor_gain``
multiplies the reading.  A sensor term of another type is refused (InputError naming it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.errors import ComputationError, InputError
from qzs_drake.params.model import RigModel
from qzs_drake.physics.disk_stack import NoEquilibriumError
from qzs_drake.systems.harmonic_base_excitation import HarmonicBaseExcitation

#: the sensor terms a reading applies (the others are refused)
READ_TERMS = ("sensor_gain", "sensor_delay")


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

    ``readings``: every sensor's reading by sensor name (its terms applied: gain, delay);
    ``base_*`` / ``mass_*``: the readings of the base's and the mass's acceleration and
    displacement sensors (None when the model has none); ``true_mass_acc_m_s2``: the mass's
    acceleration without any sensor term.  Positions from the unloaded configuration.
    """

    time_s: np.ndarray
    base_disp_m: np.ndarray | None
    base_acc_m_s2: np.ndarray | None
    mass_disp_m: np.ndarray | None
    mass_acc_m_s2: np.ndarray | None
    true_mass_acc_m_s2: np.ndarray
    steps: int
    readings: dict = field(default_factory=dict)


def _check_sensors(model: RigModel) -> None:
    for s in model.sensors:
        for term in s.terms:
            if term.TYPE not in READ_TERMS:
                raise InputError(f"true model: sensor {s.name!r} has a term of type {term.TYPE!r}, which the "
                                 f"synthetic readings do not apply (they apply {list(READ_TERMS)})")
        if s.quantity == "velocity":
            raise InputError(f"true model: sensor {s.name!r} reads velocity; the measurement format has "
                             "acceleration and displacement channels only")


def build_true_diagram(model: RigModel, base: BaseMotion):
    """The Drake diagram of ``model`` driven by ``base`` (a ``RigDiagram``, nothing logged)."""
    amps, freqs, phases = zip(*base.components)
    return build_rig_diagram(model, source=HarmonicBaseExcitation(amps, freqs, phases), log_signals=())


def simulate_run(model: RigModel, base: BaseMotion, settle_s: float, record_s: float,
                 sample_rate_hz: float, accuracy: float) -> SimulatedRun:
    """Simulate and sample one run (module docstring).  ComputationError if it fails; InputError
    for a true model that has no static equilibrium or a sensor it cannot read."""
    _check_sensors(model)
    n = int(round(record_s * sample_rate_hz))
    t_rec = settle_s + np.arange(n) / sample_rate_hz
    delays = {s.name: s.delay_s for s in model.sensors}
    delay = max(delays.values(), default=0.0)
    if delay > settle_s:
        raise ComputationError(f"sensor delay {delay:g} s exceeds settle_s {settle_s:g} s: the delayed "
                               "channel would start before the simulation")
    built = build_true_diagram(model, base)
    simulator = make_simulator(built.diagram, accuracy=accuracy, max_step_s=1e-2)
    root = simulator.get_mutable_context()
    xb0, vb0, _ = base.evaluate(np.array([0.0]))
    try:
        state = built.set_static_equilibrium(root, excitation_position_m=float(xb0[0]))
    except NoEquilibriumError as exc:
        raise InputError(f"true model (mass_kg {model.mass_kg:g} with the effects): {exc}") from None
    built.set_state(root, state.positions_m, np.full(model.n_bodies, float(vb0[0])), state.internal_states,
                    state.splits)

    # what to read at each stop: every sensor's port, and the mass's acceleration without terms
    reads = {s.name: built.sensor_port(s.name) for s in model.sensors}
    reads["_true_mass_acc"] = built.body_port("mass", "acceleration")
    contexts = {name: port.get_system().GetMyContextFromRoot(root) for name, (port, _) in reads.items()}
    # every time to stop at: the record's times and, for each delay, t - delay
    shifts = {name: delays.get(name, 0.0) for name in reads}
    times = np.unique(np.concatenate([t_rec - d for d in sorted(set(shifts.values()))] + [t_rec]))
    at = {float(t): i for i, t in enumerate(times)}
    values = {name: np.empty(times.size) for name in reads}
    try:
        simulator.Initialize()
        for i, t in enumerate(times):
            simulator.AdvanceTo(float(t))
            for name, (port, index) in reads.items():
                values[name][i] = port.Eval(contexts[name])[index]
    except RuntimeError as exc:
        state_now = root.get_continuous_state_vector().CopyToVector()
        raise ComputationError(f"synthetic run at {base.components[0][1]:g} Hz: simulation failed at "
                               f"t = {root.get_time():.6f} s, state [x m, v m/s, internal states] = "
                               f"{state_now.tolist()}: {exc}") from None
    readings = {}
    for s in model.sensors:
        late = np.array([at[float(t)] for t in t_rec - shifts[s.name]])
        readings[s.name] = s.gain * values[s.name][late] if s.gain != 1.0 else values[s.name][late]
    rec = np.array([at[float(t)] for t in t_rec])

    def reading(node, quantity):
        for s in model.sensors:
            if s.node == node and s.quantity == quantity:
                return readings[s.name]
        return None

    out = SimulatedRun(t_rec, reading("base", "displacement"), reading("base", "acceleration"),
                       reading("mass", "displacement"), reading("mass", "acceleration"),
                       values["_true_mass_acc"][rec], simulator.get_integrator().get_num_steps_taken(), readings)
    for name, signal in readings.items():
        if not np.all(np.isfinite(signal)):
            k = int(np.flatnonzero(~np.isfinite(signal))[0])
            raise ComputationError(f"synthetic run at {base.components[0][1]:g} Hz: sensor {name!r} is not finite "
                                   f"at t = {t_rec[k]:.6f} s")
    return out
