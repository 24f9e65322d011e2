"""Builders for disk-stack isolator diagrams: source -> plant <- dampers, with loggers.

    base_excitation --base_motion--> disk_stack --stack_kinematics--> damper(s)
                                         ^                               |
                                         +--external_force-- [damping_sum] <-+

Every system is named.  Loggers (C++ VectorLogSink) are named ``log_<signal>``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, LogVectorOutput

from qzs_drake.systems.base_excitation import SineBaseExcitation
from qzs_drake.systems.dampers import dampers_from_spec
from qzs_drake.systems.disk_stack_plant import DiskStackPlant

LOGGED_SIGNALS = ("base_motion", "mass_state", "mass_acceleration", "stack_kinematics", "node_positions")


@dataclass
class DiskStackDiagram:
    """The built diagram and handles to its parts."""

    diagram: object
    plant: object
    source: object
    dampers: list = field(default_factory=list)
    loggers: dict = field(default_factory=dict)

    def log(self, root_context, name):
        """(times_s, data) of logger ``name`` (e.g. "mass_acceleration") in ``root_context``."""
        logger = self.loggers[name]
        log = logger.FindLog(root_context)
        return log.sample_times(), log.data()

    def clear_logs(self, root_context):
        for logger in self.loggers.values():
            logger.FindMutableLog(root_context).Clear()


def build_disk_stack_diagram(params=None, *, stack=None, mass_kg=None, gravity_m_s2=None,
                             source=None, dampers=None, extra_dampers=(), log_signals=LOGGED_SIGNALS,
                             log_period_s=None, export_base_input=False, frozen_split=None,
                             export_force_input=False, export_outputs=(), plant=None) -> DiskStackDiagram:
    """Wire a base-excitation source, the disk-stack plant, damper(s) and loggers.

    ``params``: a ``DiskStackParameters`` (``load_disk_stack_parameters("seed-000")``);
    or give ``stack`` and ``mass_kg`` directly.  ``source``: any system with a
    ``base_motion`` output or a single output, e.g. a ``TrajectorySource`` with
    ``output_derivative_order=2`` (default: a ``SineBaseExcitation`` of zero amplitude, whose
    amplitude/frequency can be set per context).  ``dampers``: a list of damper systems
    (default: those of ``params.damping``); ``extra_dampers`` are added to them; a damper
    with a ``mass_state`` input and no ``base_motion`` one (``AbsoluteDamper``) reads the
    plant's ``mass_state``.
    ``log_signals``: which plant/source signals to log; ``log_period_s``: logging period
    (None logs every integrator step).  ``export_base_input=True`` builds no source:
    the plant's ``base_motion`` input becomes the diagram's input port of that name (for
    ``Linearize`` about a fixed base, or for driving the diagram from outside).
    ``frozen_split`` (disk deflections, m) fixes the node's branch: the plant then has no
    branch state, as ``Linearize`` needs (``DiskStackPlant`` docstring).
    ``export_force_input=True`` adds a diagram input ``external_force`` (N, upward on the
    mass) summed with the dampers' forces; ``export_outputs`` names plant outputs to export
    as diagram outputs of the same names (for ``analyses.linearization``).
    ``plant``: any plant with the ``DiskStackPlant`` ports, e.g. a
    ``LinearSpringPlant``, used instead of building one from ``stack`` and ``mass_kg``.

    Parameters
    ----------
    params : DiskStackParameters, optional
        The isolator (mass, stack, declared damping, gravity).
    stack : DiskStack, optional
        Replaces ``params.stack`` (or is the stack when no ``params``).
    mass_kg, gravity_m_s2 : float, optional
        Replace those of ``params`` (kg, m/s^2; gravity defaults to 9.81).
    source : pydrake System, optional
        Base excitation with a ``base_motion`` output [x_b (m), v_b (m/s), a_b (m/s^2)].
    dampers, extra_dampers : list of pydrake System
        Damper systems (``qzs_drake.systems.dampers``), each with input ``stack_kinematics``
        and output ``force`` (N, upward on the mass).
    log_signals : tuple of str
        Signals to log, of ``LOGGED_SIGNALS``; read them back with ``DiskStackDiagram.log``.
    log_period_s : float, optional
        Logging period, s (None: every integrator step).
    export_base_input, export_force_input : bool
        Export the plant's ``base_motion`` input / an ``external_force`` input (N).
    frozen_split : sequence of float, optional
        Disk deflections (m) that fix the node's branch (for ``Linearize``).
    export_outputs : tuple of str
        Plant outputs exported as diagram outputs of the same names.
    plant : pydrake System, optional
        A plant with the ``DiskStackPlant`` ports, used as is.

    Returns
    -------
    DiskStackDiagram
        ``diagram`` (named ``disk_stack_isolator``), ``plant``, ``source``, ``dampers`` and
        ``loggers`` by signal name.

    Raises
    ------
    ValueError
        Neither ``params`` nor ``stack`` and ``mass_kg`` nor ``plant``; an unknown signal.

    Examples
    --------
    Seed 000's isolator at rest in its static equilibrium: the stack carries the weight m g,
    and with no excitation the mass does not move.

    >>> from qzs_drake.params.disk_stack_params import load_disk_stack_parameters
    >>> from qzs_drake.diagrams.simulation import make_simulator
    >>> params = load_disk_stack_parameters("seed-000")
    >>> built = build_disk_stack_diagram(params, log_signals=("mass_acceleration",))
    >>> sorted(s.get_name() for s in built.diagram.GetSystems())
    ['base_excitation', 'disk_stack', 'log_mass_acceleration', 'viscous_damper']
    >>> simulator = make_simulator(built.diagram)
    >>> context = simulator.get_mutable_context()
    >>> x_m = built.plant.set_static_equilibrium(context)  # the mass position, m (below 0: sunk)
    >>> force_n = built.plant.GetOutputPort("stack_force").Eval(built.plant.GetMyContextFromRoot(context))[0]
    >>> bool(abs(force_n - params.mass_kg * params.gravity_m_s2) < 1e-9), bool(x_m < 0)
    (True, True)
    >>> simulator.AdvanceTo(0.2)  # doctest: +ELLIPSIS
    <pydrake.systems.analysis.SimulatorStatus object at ...>
    >>> t_s, acc_m_s2 = built.log(context, "mass_acceleration")
    >>> bool(abs(acc_m_s2).max() < 1e-9)
    True
    """
    if params is not None:
        stack = stack or params.stack
        mass_kg = mass_kg if mass_kg is not None else params.mass_kg
        gravity_m_s2 = gravity_m_s2 if gravity_m_s2 is not None else params.gravity_m_s2
        if dampers is None:
            dampers = dampers_from_spec(params.damping, mass_kg, gravity_m_s2)
    if plant is None and (stack is None or mass_kg is None):
        raise ValueError("build_disk_stack_diagram: give params, or stack and mass_kg, or plant")
    gravity_m_s2 = 9.81 if gravity_m_s2 is None else gravity_m_s2
    dampers = list(dampers or []) + list(extra_dampers)

    builder = DiagramBuilder()
    if plant is None:
        plant = DiskStackPlant(stack, mass_kg, gravity_m_s2, frozen_split=frozen_split)
    plant = builder.AddNamedSystem("disk_stack", plant)
    if export_base_input:
        if source is not None:
            raise ValueError("build_disk_stack_diagram: give either source or export_base_input=True")
        builder.ExportInput(plant.GetInputPort("base_motion"), "base_motion")
    else:
        source = source if source is not None else SineBaseExcitation(0.0, 1.0)
        builder.AddNamedSystem("base_excitation", source)
        builder.Connect(_port(source, "output", "base_motion"), plant.GetInputPort("base_motion"))

    used = set()
    for damper in dampers:
        name = _system_name(damper, used)
        used.add(name)
        builder.AddNamedSystem(name, damper)
        if damper.HasInputPort("base_motion") and damper.HasInputPort("mass_state"):
            # C++ dampers (ViscousDamperCpp) read the motions directly
            builder.Connect(plant.GetOutputPort("mass_state"), damper.GetInputPort("mass_state"))
            if export_base_input:
                builder.ConnectInput("base_motion", damper.GetInputPort("base_motion"))
            else:
                builder.Connect(_port(source, "output", "base_motion"), damper.GetInputPort("base_motion"))
        elif damper.HasInputPort("mass_state"):
            # ground-fixed dampers (AbsoluteDamper, acts_on "absolute") read the mass's own motion
            builder.Connect(plant.GetOutputPort("mass_state"), damper.GetInputPort("mass_state"))
        else:
            builder.Connect(plant.GetOutputPort("stack_kinematics"), _port(damper, "input", "stack_kinematics"))
    forces = [_port(damper, "output", "force") for damper in dampers]
    n_forces = len(forces) + (1 if export_force_input else 0)
    if n_forces == 1 and forces:
        builder.Connect(forces[0], plant.GetInputPort("external_force"))
    elif n_forces == 1:
        builder.ExportInput(plant.GetInputPort("external_force"), "external_force")
    elif n_forces > 1:
        adder = builder.AddNamedSystem("damping_sum", Adder(n_forces, 1))
        for i, port in enumerate(forces):
            builder.Connect(port, adder.get_input_port(i))
        if export_force_input:
            builder.ExportInput(adder.get_input_port(len(forces)), "external_force")
        builder.Connect(adder.get_output_port(), plant.GetInputPort("external_force"))
    for name in export_outputs:
        builder.ExportOutput(plant.GetOutputPort(name), name)

    loggers = {}
    for signal in log_signals:
        if (signal == "node_positions" and plant.GetOutputPort(signal).size() == 0) or (signal == "base_motion" and source is None):
            continue
        port = _port(source, "output", signal) if signal == "base_motion" else plant.GetOutputPort(signal)
        logger = LogVectorOutput(port, builder, log_period_s) if log_period_s else LogVectorOutput(port, builder)
        logger.set_name(f"log_{signal}")
        loggers[signal] = logger
    diagram = builder.Build()
    diagram.set_name("disk_stack_isolator")
    return DiskStackDiagram(diagram, plant, source, dampers, loggers)


def _system_name(system, used) -> str:
    """A readable, unique name: the one the user set, else the class name in snake case."""
    import re

    name = system.get_name()
    if not name or name.startswith("_") or "::" in name:  # Drake's default names
        base = type(system).__name__.split("_\U0001d4e3")[0].split("_")[0]
        name = re.sub(r"(?<!^)(?=[A-Z])", "_", base).lower()
    candidate, k = name, 2
    while candidate in used:
        candidate, k = f"{name}_{k}", k + 1
    return candidate


def _port(system, kind, name):
    """The named port, or the only one (e.g. a C++ MatrixGain used as a damper)."""
    has = system.HasInputPort if kind == "input" else system.HasOutputPort
    if has(name):
        return system.GetInputPort(name) if kind == "input" else system.GetOutputPort(name)
    count = system.num_input_ports() if kind == "input" else system.num_output_ports()
    if count != 1:
        raise ValueError(f"damper {system.get_name()!r}: needs an {kind} port named {name!r}")
    return system.get_input_port(0) if kind == "input" else system.get_output_port(0)
