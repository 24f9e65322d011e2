"""The disk-stack isolator as a :class:`~qzs_drake.analyses.stepped_sine.DrakeHarmonicRig`:
sine base displacement in, base and mass accelerations out (as the seed's accelerometers)."""

from __future__ import annotations

import math

from qzs_drake.analyses.stepped_sine import DrakeHarmonicRig
from qzs_drake.analyses.validity import disk_deflections_from_positions, disk_stack_warnings
from qzs_drake.diagrams.disk_stack import build_disk_stack_diagram
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.systems.base_excitation import SineBaseExcitation

# Sweep defaults, measured with benchmarks/sweep_seed000.py (seed 000, 11.2 kg,
# c 0.2 N s/mm, 0.5 mm pk-pk, 4:26:2 Hz).  Drake weighs each state's error against
# max(|x_i|, 1), so for sub-millimetre motion the accuracy acts as an absolute tolerance
# in m and m/s.  At 1e-6 with a 10 ms step cap the sweep's error against a tight
# reference (scipy DOP853 rtol 1e-12, atol 1e-15) is 0.0002 dB first harmonic, 0.0017 dB
# peak-to-peak: better than the scipy DOP853 rtol 1e-9 loop (0.0015 / 0.014 dB), in
# 0.81 x its CPU time.  1e-7 costs about 30 % more evaluations for no useful gain.
SWEEP_INTEGRATOR = "runge_kutta5"
SWEEP_ACCURACY = 1e-6
SWEEP_MAX_STEP_S = 1e-2


def disk_stack_rig(params, *, dampers=None, extra_dampers=(), integrator: str = SWEEP_INTEGRATOR,
                   accuracy: float = SWEEP_ACCURACY, max_step_s: float = SWEEP_MAX_STEP_S,
                   equilibrium: str = "lowest", budget=None) -> DrakeHarmonicRig:
    """A rig for stepped-sine sweeps of a disk-stack isolator.

    ``params``: ``DiskStackParameters`` (``load_disk_stack_parameters``); ``dampers``
    replaces the declared damping, ``extra_dampers`` add to it.  The excitation amplitude
    is the base displacement amplitude in m (0-pk; seed 000's x_base = A sin(2 pi f t)).
    Input signal: base acceleration (m/s^2); output: the mass's kinematic acceleration
    (m/s^2, gravity-free like an AC-coupled accelerometer), so the transmissibility is
    seed 000's acceleration ratio.  The sweep starts at rest at the static equilibrium
    (``equilibrium``: "lowest", "highest" or an index, see
    ``DiskStackPlant.static_equilibrium``), base at 0.  ``budget``: the simulator's
    ``SimulationBudget`` (default: ``qzs_drake.diagrams.simulation.SimulationBudget()``).
    Each record also logs the stack's deflections; a point whose record left the stack's
    valid range carries warnings (``qzs_drake.analyses.validity.disk_stack_warnings``).
    """
    built = build_disk_stack_diagram(params, source=SineBaseExcitation(0.0, 1.0), dampers=dampers,
                                     extra_dampers=extra_dampers, log_signals=())
    simulator = make_simulator(built.diagram, integrator=integrator, accuracy=accuracy,
                               max_step_s=max_step_s, budget=budget)
    source, plant = built.source, built.plant

    def set_excitation(context, frequency_hz, amplitude_m, phase_zero_time_s):
        # x_b = A sin(2 pi f t + phi) with 2 pi f t0 + phi = 0: a cycle starts at t0
        phase = math.fmod(-2.0 * math.pi * frequency_hz * phase_zero_time_s, 2.0 * math.pi)
        source.set_sine(context, amplitude_m=amplitude_m, frequency_hz=frequency_hz, phase_rad=phase)

    def initialize(context):
        plant.set_static_equilibrium(context, base_position_m=0.0, which=equilibrium)

    monitored = {"deflection_m": (plant.GetOutputPort("stack_kinematics"), 0),
                 "mass_position_m": (plant.GetOutputPort("mass_state"), 0),
                 "base_position_m": (source.GetOutputPort("base_motion"), 0)}
    n_disks = len(params.stack.disks)
    if n_disks > 1:
        monitored["node_positions_m"] = (plant.GetOutputPort("node_positions"), None)

    def range_check(signals):
        disks = None
        if n_disks > 1:
            disks = disk_deflections_from_positions(signals["mass_position_m"], signals["node_positions_m"],
                                                    signals["base_position_m"])
        return disk_stack_warnings(params.stack, signals["deflection_m"], disks)

    return DrakeHarmonicRig(
        simulator=simulator, set_excitation_in_context=set_excitation,
        input_port=source.GetOutputPort("base_motion"), input_index=2,
        output_port=plant.GetOutputPort("mass_acceleration"), output_index=0,
        initialize_context=initialize, input_name="base_acc_m_s2", output_name="mass_acc_m_s2",
        signal_unit="m/s^2", amplitude_unit="m (0-pk base displacement)",
        description=f"{getattr(params, 'name', 'disk stack')}: base acceleration -> mass acceleration",
        parts=built, monitored_ports=monitored, range_check=range_check)
