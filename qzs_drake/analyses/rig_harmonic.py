"""Any rig as a :class:`~qzs_drake.analyses.stepped_sine.DrakeHarmonicRig`: a sine displacement
of its excitation node in, its transmissibility sensors out.

The rig is the :class:`~qzs_drake.params.model.RigModel`'s own Drake diagram
(:func:`qzs_drake.diagrams.rig.build_rig_diagram`: every element in one ``ElementForces``,
the bodies in one ``BodyPlant``) driven by a :class:`~qzs_drake.systems.base_excitation.
SineBaseExcitation` of the excitation node (``model.excitation.node``: an isolator's
``base``, a quarter car's ``road`` or ``hub``).  Seed 000's x_base = A sin(2 pi f t): the
sweep amplitude is that displacement amplitude in m (0-pk).

Signals: the model's ``transmissibility = (input sensor, output sensor)`` (seed 000: base
and mass accelerometers, so the transmissibility is the seed's acceleration ratio; the
mass's acceleration is kinematic, gravity-free like an AC-coupled accelerometer).  Each
sensor's terms are applied:

* ``sensor_gain``: multiplies that sensor's samples (input and output alike);
* ``sensor_delay``: applied **on the first-harmonic phase** (``DrakeHarmonicRig.phase_delay_s``
  = output delay - input delay: the phase loses 360 f tau degrees).  A delay leaves the
  amplitude of every harmonic, the peak-to-peak and the RMS value of a steady periodic
  response unchanged, so this is exact for the three transmissibilities and the phase of a
  steady point; the records (``keep_records``) and the spectral components are those of the
  undelayed signals.

A sensor term of any other type is refused (:class:`~qzs_drake.errors.InputError` naming the
sensor and the term): no analysis drops part of a model.

Validity: every record is checked by each element's own ``range_warnings`` on the element's
compressions over the record (from the sampled ``body_state`` and excitation, D = x_bottom -
x_top), a disk stack's with its disks' deflections (its ``<stack>_disk_deflections`` port,
or D / n for a stack of identical monotone disks, whose split is exactly that): the same
texts as before this module (``qzs_drake.elements.disk_stack.disk_stack_warnings``).
"""

from __future__ import annotations

import math

import numpy as np

from qzs_drake.analyses.stepped_sine import DrakeHarmonicRig
from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.elements.base import NODE_GROUND
from qzs_drake.errors import InputError
from qzs_drake.systems.base_excitation import SineBaseExcitation

# Sweep defaults, measured with benchmarks/sweep_seed000.py (seed 000, 11.2 kg,
# c 0.2 N s/mm, 0.5 mm pk-pk, 4:26:2 Hz).  Drake weighs each state's error against
# max(|x_i|, 1), so for sub-millimetre motion the accuracy acts as an absolute tolerance
# in m and m/s.  At 1e-6 with a 10 ms step cap the sweep's error against a tight
# reference (scipy DOP853 rtol 1e-12, atol 1e-15) is 0.0002 dB first harmonic, 0.0017 dB
# peak-to-peak: better than the scipy DOP853 rtol 1e-9 loop (0.0015 / 0.014 dB), in
# less CPU time.  1e-7 costs about 30 % more evaluations for no useful gain.
SWEEP_INTEGRATOR = "runge_kutta5"
SWEEP_ACCURACY = 1e-6
SWEEP_MAX_STEP_S = 1e-2

#: the sensor terms a rig applies (see the module docstring)
APPLIED_SENSOR_TERMS = ("sensor_gain", "sensor_delay")

_SIGNAL_SUFFIX = {"displacement": "disp_m", "velocity": "vel_m_s", "acceleration": "acc_m_s2"}
_UNIT = {"displacement": "m", "velocity": "m/s", "acceleration": "m/s^2"}


def _check_sensor(model, sensor) -> None:
    for term in sensor.terms:
        if term.TYPE not in APPLIED_SENSOR_TERMS:
            raise InputError(f"model {model.name!r}: sensor {sensor.name!r} has a term of type {term.TYPE!r}, which "
                             f"the time-domain rig cannot apply (it applies {list(APPLIED_SENSOR_TERMS)})")


def transmissibility_sensors(model):
    """(input sensor, output sensor) of ``model``, checked: both named, the same quantity (a
    transmissibility is a ratio of like signals), every term one the rig applies."""
    if not model.transmissibility:
        raise InputError(f"model {model.name!r}: names no transmissibility (input and output sensors)")
    sin, sout = model.input_sensor, model.output_sensor
    if sin.quantity != sout.quantity:
        raise InputError(f"model {model.name!r}: the transmissibility's sensors read different quantities "
                         f"({sin.name!r} {sin.quantity}, {sout.name!r} {sout.quantity})")
    for s in (sin, sout):
        _check_sensor(model, s)
    return sin, sout


def harmonic_rig(model, *, integrator: str = SWEEP_INTEGRATOR, accuracy: float = SWEEP_ACCURACY,
                 max_step_s: float = SWEEP_MAX_STEP_S, equilibrium="lowest", budget=None) -> DrakeHarmonicRig:
    """A rig for stepped-sine sweeps of any :class:`~qzs_drake.params.model.RigModel`.

    Parameters
    ----------
    model : RigModel
        The rig (``qzs_drake.params.model_file.load_model("seed-000", mass_kg=11.2)``); its
        excitation node is driven by a sine displacement, its ``transmissibility`` sensors are
        the input and output signals.
    integrator, accuracy, max_step_s
        The Drake integrator (``qzs_drake.diagrams.simulation.make_simulator``); defaults
        :data:`SWEEP_INTEGRATOR`, :data:`SWEEP_ACCURACY`, :data:`SWEEP_MAX_STEP_S`.
    equilibrium : "lowest", "highest" or int
        The static equilibrium the sweep starts from, at rest with the excitation node at 0
        (``RigModel.static_equilibrium``).
    budget : SimulationBudget, optional
        The simulator's budget (default ``SimulationBudget()``).

    Returns
    -------
    DrakeHarmonicRig
        ``parts`` is the :class:`~qzs_drake.diagrams.rig.RigDiagram`; the amplitude unit is m
        (0-pk displacement of the excitation node); ``input_name`` / ``output_name`` are the
        sensors' signals (``base_acc_m_s2`` / ``mass_acc_m_s2`` for seed 000).

    Raises
    ------
    InputError
        No transmissibility, sensors of different quantities, or a sensor term the rig cannot
        apply (naming it).

    Examples
    --------
    Seed 000 (11.2 kg, c 0.2 N s/mm, 0.5 mm pk-pk): +3.37 dB at 4 Hz (seed digest +3.4 dB).

    >>> from qzs_drake.analyses.stepped_sine import stepped_sine_sweep
    >>> from qzs_drake.params.model_file import load_model
    >>> rig = harmonic_rig(load_model("seed-000", mass_kg=11.2, c_n_s_per_m=200.0))
    >>> point = stepped_sine_sweep(rig, [4.0], 0.25e-3).points[0]
    >>> round(point.transmissibility.first_harmonic_db, 2), rig.input_name, rig.output_name
    (3.37, 'base_acc_m_s2', 'mass_acc_m_s2')
    """
    sin, sout = transmissibility_sensors(model)
    built = build_rig_diagram(model, source=SineBaseExcitation(0.0, 1.0), log_signals=())
    simulator = make_simulator(built.diagram, integrator=integrator, accuracy=accuracy,
                               max_step_s=max_step_s, budget=budget)
    source = built.source
    in_port, in_index = built.sensor_port(sin.name)
    out_port, out_index = built.sensor_port(sout.name)

    def set_excitation(context, frequency_hz, amplitude_m, phase_zero_time_s):
        # x = A sin(2 pi f t + phi) with 2 pi f t0 + phi = 0: a cycle starts at t0
        phase = math.fmod(-2.0 * math.pi * frequency_hz * phase_zero_time_s, 2.0 * math.pi)
        source.set_sine(context, amplitude_m=amplitude_m, frequency_hz=frequency_hz, phase_rad=phase)

    def initialize(context):
        built.set_static_equilibrium(context, 0.0, which=equilibrium)

    monitored, range_check = _range_monitor(model, built)
    return DrakeHarmonicRig(
        simulator=simulator, set_excitation_in_context=set_excitation,
        input_port=in_port, input_index=in_index, output_port=out_port, output_index=out_index,
        initialize_context=initialize, input_name=f"{sin.node}_{_SIGNAL_SUFFIX[sin.quantity]}",
        output_name=f"{sout.node}_{_SIGNAL_SUFFIX[sout.quantity]}", signal_unit=_UNIT[sout.quantity],
        amplitude_unit=f"m (0-pk {model.excitation.node} displacement)",
        description=f"{model.name}: {sin.name} -> {sout.name}", parts=built, monitored_ports=monitored,
        range_check=range_check, input_gain=sin.gain, output_gain=sout.gain,
        phase_delay_s=sout.delay_s - sin.delay_s)


def _range_monitor(model, built):
    """({name: (port, index)} sampled with every record, range_check(signals) -> warnings)."""
    monitored = {"body_state": (built.plant.GetOutputPort("body_state"), None),
                 "excitation": (built.source.get_output_port(0), None)}
    index = {b: i for i, b in enumerate(model.body_names)}
    stacks = {}
    for e in model.elements:
        if e.TYPE == "disk_stack" and e.n_disks > 1 and not e.symmetric:
            port = f"{e.name}_disk_deflections"
            monitored[port] = (built.forces.GetOutputPort(port), None)
            stacks[e.name] = port

    def position(node, signals):
        if node == NODE_GROUND:
            return np.zeros(len(signals["excitation"]))
        if node == model.excitation.node:
            return signals["excitation"][:, 0]
        return signals["body_state"][:, index[node]]

    def range_check(signals):
        out = []
        for e in model.elements:
            D = position(e.between[1], signals) - position(e.between[0], signals)
            if e.TYPE == "disk_stack":
                if e.name in stacks:
                    disks = signals[stacks[e.name]]
                else:  # one disk, or identical monotone disks: s_i = D / n exactly
                    disks = np.repeat(np.maximum(D, 0.0)[:, None] / e.n_disks, e.n_disks, axis=1)
                out.extend(e.range_warnings(D, disks if e.n_disks > 1 else None))
            else:
                out.extend(e.range_warnings(D))
        return out

    return monitored, range_check
