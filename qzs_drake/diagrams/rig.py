"""One diagram builder from a rig's description (as Drake's ``MakeHardwareStation`` builds a
station from one scenario):

    source --excitation--> element_forces --generalized_forces--> bodies
                                  ^                                  |
                                  +------------ body_state ----------+

``build_rig_diagram(model)`` wires a :class:`~qzs_drake.systems.element_forces.ElementForces`
for every element of the :class:`~qzs_drake.params.model.RigModel`, a
:class:`~qzs_drake.systems.body_plant.BodyPlant` for its bodies, an excitation source and
loggers.  Every system is named; loggers (C++ VectorLogSink) are ``log_<signal>``.

The returned :class:`RigDiagram` sets the static equilibrium of the parameters in a Context
(:meth:`RigDiagram.set_static_equilibrium`), reads the sensors' ports
(:meth:`RigDiagram.sensor_port`) and changes masses and element parameters in a Context
without a rebuild.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, LogVectorOutput

from qzs_drake.checks import ParameterError
from qzs_drake.systems.base_excitation import SineBaseExcitation
from qzs_drake.systems.body_plant import BodyPlant
from qzs_drake.systems.element_forces import ElementForces

PLANT_SIGNALS = ("body_state", "body_accelerations")
FORCE_SIGNALS = ("generalized_forces", "element_forces", "element_deflections", "element_rates")
DEFAULT_LOGGED = ("excitation", "body_state", "body_accelerations")


@dataclass
class RigDiagram:
    """The built diagram and handles to its parts."""

    diagram: object
    model: object
    plant: object
    forces: object
    source: object = None
    loggers: dict = field(default_factory=dict)

    # ------------------------------------------------------------ signals
    def log(self, root_context, name):
        """(times_s, data) of logger ``name`` (e.g. "body_accelerations") in ``root_context``."""
        log = self.loggers[name].FindLog(root_context)
        return log.sample_times(), log.data()

    def clear_logs(self, root_context):
        for logger in self.loggers.values():
            logger.FindMutableLog(root_context).Clear()

    def sensor_port(self, sensor_name: str):
        """(output port, index) of what sensor ``sensor_name`` reads (before its terms): a body's
        position / velocity (``body_state``) or acceleration (``body_accelerations``), or the
        excitation's (the source's output)."""
        sensor = self.model.sensor(sensor_name)
        model = self.model
        if model.is_body(sensor.node):
            i = model.body_index(sensor.node)
            if sensor.quantity == "acceleration":
                return self.plant.GetOutputPort("body_accelerations"), i
            return self.plant.GetOutputPort("body_state"), i + (model.n_bodies if sensor.quantity == "velocity" else 0)
        if self.source is None:
            raise ParameterError(f"sensor {sensor_name!r} reads the excitation, and this diagram has no source")
        port = self.source.get_output_port(0)
        index = sensor.derivative
        if index >= port.size():
            raise ParameterError(f"sensor {sensor_name!r}: the source gives {port.size()} signals, not the "
                                 f"{sensor.quantity}")
        return port, index

    def body_port(self, body: str, quantity: str = "displacement"):
        i = self.model.body_index(body)
        if quantity == "acceleration":
            return self.plant.GetOutputPort("body_accelerations"), i
        return self.plant.GetOutputPort("body_state"), i + (self.model.n_bodies if quantity == "velocity" else 0)

    # ------------------------------------------------------------ parameters in a context
    def set_masses(self, root_context, masses_kg) -> None:
        self.plant.set_masses(self.plant.GetMyMutableContextFromRoot(root_context), masses_kg)

    def set_element_values(self, root_context, name: str, values) -> None:
        self.forces.set_element_values(self.forces.GetMyMutableContextFromRoot(root_context), name, values)

    def model_in(self, root_context):
        """The description with the masses and element parameters of ``root_context``."""
        model = self.model
        plant_ctx = self.plant.GetMyContextFromRoot(root_context)
        forces_ctx = self.forces.GetMyContextFromRoot(root_context)
        for body, mass in zip(model.body_names, self.plant.masses_in(plant_ctx)):
            if mass != model.bodies[model.body_index(body)].mass_kg:
                model = model.with_body_mass(body, mass)
        for e in self.forces.elements:
            values = self.forces.element_values_in(forces_ctx, e.name)
            if values != e.values:
                model = model.with_element(model.element(e.name).with_vector(values))
        return model

    # ------------------------------------------------------------ states
    def set_static_equilibrium(self, root_context, excitation_position_m: float = 0.0, which="lowest"):
        """Every body at rest at its static equilibrium (of the context's parameters), the internal
        states and the stacks' branches there; returns the :class:`~qzs_drake.params.statics.StaticState`."""
        state = self.model_in(root_context).static_equilibrium(excitation_position_m, which)
        self.set_state(root_context, state.positions_m, None, state.internal_states, state.splits)
        return state

    def set_state(self, root_context, positions_m, velocities_m_s=None, internal_states=None, splits=None):
        """Bodies at ``positions_m`` (and ``velocities_m_s``, default at rest); internal states and
        stack branches (by element name) when given."""
        import numpy as np

        n = self.model.n_bodies
        q = np.asarray(positions_m, dtype=float).reshape(n)
        v = np.zeros(n) if velocities_m_s is None else np.asarray(velocities_m_s, dtype=float).reshape(n)
        self.plant.GetMyMutableContextFromRoot(root_context).SetContinuousState(np.concatenate([q, v]))
        forces_ctx = self.forces.GetMyMutableContextFromRoot(root_context)
        if internal_states is not None:
            self.forces.set_internal_states(forces_ctx, internal_states)
        if splits is not None:
            self.forces.set_branches(forces_ctx, splits)

    def snap_times_s(self, root_context) -> list:
        return self.forces.snap_times_s(self.forces.GetMyContextFromRoot(root_context))


def build_rig_diagram(model, *, source=None, export_excitation_input: bool = False, frozen_splits=None,
                      log_signals=DEFAULT_LOGGED, log_period_s: float | None = None,
                      export_force_input: bool = False, export_outputs=()) -> RigDiagram:
    """Wire a rig's bodies, its elements, an excitation source and loggers.

    Parameters
    ----------
    model : RigModel
        The rig (``qzs_drake.params.model_file.load_model("seed-000")``).
    source : pydrake System, optional
        The excitation: a system whose first output is [x (m), v (m/s)(, a (m/s^2))] of the
        excitation node (``SineBaseExcitation``, a road source, a ``TrajectorySource`` with
        ``output_derivative_order=2``).  Default: a ``SineBaseExcitation`` of zero amplitude,
        set per context (``set_sine``).
    export_excitation_input : bool
        No source: the force system's ``excitation`` input [x, v, a] becomes the diagram's input
        ``excitation`` (for ``Linearize`` about a fixed base, or driving from outside).
    frozen_splits : dict, optional
        {disk-stack name: disk deflections (m)} fixing those stacks' branches (no abstract state).
    log_signals : tuple of str
        Signals to log: ``excitation``, the plant's ``body_state`` / ``body_accelerations``, the
        force system's ``element_forces`` / ``element_deflections`` / ``element_rates`` /
        ``<stack>_disk_deflections``.
    log_period_s : float, optional
        Logging period, s (None: every integrator step).
    export_force_input : bool
        A diagram input ``external_forces`` (N per body, upward) summed with the elements'.
    export_outputs : tuple of str
        Plant or force-system outputs exported as diagram outputs of the same names.

    Returns
    -------
    RigDiagram

    Examples
    --------
    Seed 000's isolator at rest in its static equilibrium: the stack carries m g, nothing moves.

    >>> from qzs_drake.params.model_file import load_model
    >>> from qzs_drake.diagrams.simulation import make_simulator
    >>> built = build_rig_diagram(load_model("seed-000"), log_signals=("body_accelerations",))
    >>> simulator = make_simulator(built.diagram)
    >>> context = simulator.get_mutable_context()
    >>> state = built.set_static_equilibrium(context)
    >>> bool(abs(state.forces_n["stack"] - 10.7 * 9.81) < 1e-9)
    True
    >>> _ = simulator.AdvanceTo(0.2)
    >>> t_s, acc_m_s2 = built.log(context, "body_accelerations")
    >>> bool(abs(acc_m_s2).max() < 1e-9)
    True
    """
    builder = DiagramBuilder()
    if export_excitation_input and source is not None:
        raise ParameterError("build_rig_diagram: give either source or export_excitation_input=True")
    if not export_excitation_input:
        source = source if source is not None else SineBaseExcitation(0.0, 1.0)
        size = source.get_output_port(0).size()
    else:
        size = 3
    plant = builder.AddNamedSystem("bodies", BodyPlant(model.masses_kg, model.gravity_m_s2, model.body_names))
    forces = builder.AddNamedSystem("element_forces", ElementForces(model, frozen_splits, excitation_size=size))
    builder.Connect(plant.GetOutputPort("body_state"), forces.GetInputPort("body_state"))
    if export_force_input:
        adder = builder.AddNamedSystem("force_sum", Adder(2, model.n_bodies))
        builder.Connect(forces.GetOutputPort("generalized_forces"), adder.get_input_port(0))
        builder.ExportInput(adder.get_input_port(1), "external_forces")
        builder.Connect(adder.get_output_port(), plant.GetInputPort("generalized_forces"))
    else:
        builder.Connect(forces.GetOutputPort("generalized_forces"), plant.GetInputPort("generalized_forces"))
    if export_excitation_input:
        builder.ExportInput(forces.GetInputPort("excitation"), "excitation")
    else:
        builder.AddNamedSystem("excitation_source", source)
        builder.Connect(source.get_output_port(0), forces.GetInputPort("excitation"))
    for name in export_outputs:
        system = plant if plant.HasOutputPort(name) else forces
        builder.ExportOutput(system.GetOutputPort(name), name)
    loggers = {}
    for signal in log_signals:
        if signal == "excitation":
            if source is None:
                continue
            port = source.get_output_port(0)
        elif plant.HasOutputPort(signal):
            port = plant.GetOutputPort(signal)
        elif forces.HasOutputPort(signal):
            port = forces.GetOutputPort(signal)
        else:
            raise ParameterError(f"build_rig_diagram: no signal {signal!r} to log")
        logger = LogVectorOutput(port, builder, log_period_s) if log_period_s else LogVectorOutput(port, builder)
        logger.set_name(f"log_{signal}")
        loggers[signal] = logger
    diagram = builder.Build()
    diagram.set_name(f"rig_{model.name}")
    return RigDiagram(diagram, model, plant, forces, source, loggers)
