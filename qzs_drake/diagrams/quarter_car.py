"""Builders for quarter-car diagrams, every system named, with C++ loggers.

Road-driven quarter car (``build_quarter_car_diagram``):

    road_source --road--> quarter_car --suspension_motion--> suspension
                               ^                                 |
                               +------- suspension_force --------+

Hub-driven sprung mass (``build_hub_driven_diagram``, seed 001's harmonic test: the
wheel hub's motion imposed):

    hub_excitation --base_motion--> sprung_mass --suspension_motion--> suspension
                                        ^                                  |
                                        +-------- suspension_force --------+

Two Python systems run per derivative evaluation (plant and suspension); sources
(TrajectorySource / SineBaseExcitation + MatrixGain) and loggers (VectorLogSink) are
C++ except the sine.  Loggers are named ``log_<signal>``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from qzs_drake.physics.road_profiles import RoadProfile
from qzs_drake.systems.base_excitation import SineBaseExcitation
from qzs_drake.systems.quarter_car_plant import HubDrivenSprungMass, QuarterCarPlant
from qzs_drake.systems.road_sources import make_harmonic_road_source, make_road_source
from qzs_drake.systems.suspension_elements import suspension_from_params

QUARTER_CAR_SIGNALS = ("road", "state", "accelerations", "suspension_travel", "dynamic_tyre_load",
                       "suspension_force", "strut")
HUB_SIGNALS = ("base_motion", "state", "accelerations", "suspension_travel", "suspension_force", "strut")


@dataclass
class QuarterCarDiagram:
    """The built diagram and handles to its parts."""

    diagram: object
    plant: object
    suspension: object
    source: object
    params: object
    loggers: dict = field(default_factory=dict)

    def log(self, root_context, name):
        """(times_s, data) of logger ``name`` (e.g. "accelerations") in ``root_context``."""
        if name not in self.loggers:
            raise KeyError(f"no logger {name!r}; logged signals are {sorted(self.loggers)}")
        log = self.loggers[name].FindLog(root_context)
        return log.sample_times(), log.data()

    def clear_logs(self, root_context):
        for logger in self.loggers.values():
            logger.FindMutableLog(root_context).Clear()


def _log(builder, port, name, period_s):
    logger = LogVectorOutput(port, builder, period_s) if period_s else LogVectorOutput(port, builder)
    logger.set_name(f"log_{name}")
    return logger


def _check_signals(signals, known):
    unknown = [s for s in signals if s not in known]
    if unknown:
        raise ValueError(f"log_signals: unknown signal(s) {unknown}; known are {list(known)}")


def build_quarter_car_diagram(params, road=None, *, source=None, suspension=None,
                              log_signals=QUARTER_CAR_SIGNALS, log_period_s=None,
                              export_road_input=False, road_dt_s=None) -> QuarterCarDiagram:
    """Quarter car (plant + suspension element) driven by a road.

    ``params``: ``QuarterCarParameters``.  ``road``: a ``RoadProfile`` (played by a C++
    TrajectorySource), or ``source``: any system with a ``road`` output [z_r, z_r'];
    neither: a harmonic road of zero amplitude (settable per context through
    ``harmonic_road_sine(built.source).set_sine``).  ``suspension`` replaces the element built from
    ``params``.  ``export_road_input=True`` builds no source: the plant's ``road`` input
    becomes the diagram's input port (for ``Linearize``).

    Parameters
    ----------
    params : QuarterCarParameters
        ``load_quarter_car_parameters("traditional")`` etc.
    road : RoadProfile, optional
        A road profile (``qzs_drake.physics.road_profiles``), played by a C++ source.
    source : pydrake System, optional
        Any system with a ``road`` output [z_r (m), z_r' (m/s)].
    suspension : pydrake System, optional
        Replaces the element built from ``params`` (``suspension_from_params``).
    log_signals : tuple of str
        Signals to log, of ``QUARTER_CAR_SIGNALS``.
    log_period_s : float, optional
        Logging period, s (None: every integrator step).
    export_road_input : bool
        Export the plant's ``road`` input instead of building a source.
    road_dt_s : float, optional
        Sample period of the played road profile, s.

    Returns
    -------
    QuarterCarDiagram
        ``diagram``, ``plant``, ``suspension``, ``source``, ``params`` and ``loggers``.

    Raises
    ------
    ValueError
        Both a road and a source, or a source with ``export_road_input``; an unknown signal.
    TypeError
        ``road`` that is not a RoadProfile.

    Examples
    --------
    At rest (:func:`set_rest`) the tyre carries both masses and the suspension the sprung one:

    >>> from qzs_drake.params.quarter_car_params import load_quarter_car_parameters
    >>> car = load_quarter_car_parameters("dmax")
    >>> built = build_quarter_car_diagram(car)
    >>> context = built.diagram.CreateDefaultContext()
    >>> set_rest(built, context)
    >>> plant_context = built.plant.GetMyContextFromRoot(context)
    >>> tyre_n = built.plant.GetOutputPort("tyre_force").Eval(plant_context)[0]
    >>> bool(abs(tyre_n - (car.sprung_mass_kg + car.unsprung_mass_kg) * car.gravity_m_s2) < 1e-6)
    True
    >>> wheel_n = built.suspension.GetOutputPort("force").Eval(built.suspension.GetMyContextFromRoot(context))[0]
    >>> bool(abs(wheel_n - car.static_wheel_load_n) < 1e-6)
    True
    """
    _check_signals(log_signals, QUARTER_CAR_SIGNALS)
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("quarter_car", QuarterCarPlant(
        params.sprung_mass_kg, params.unsprung_mass_kg, params.tyre_stiffness_n_per_m,
        params.tyre_damping_n_s_per_m, params.gravity_m_s2))
    suspension = suspension if suspension is not None else suspension_from_params(params)
    builder.AddNamedSystem("suspension", suspension)
    builder.Connect(plant.GetOutputPort("suspension_motion"), suspension.GetInputPort("suspension_motion"))
    builder.Connect(suspension.GetOutputPort("force"), plant.GetInputPort("suspension_force"))
    if export_road_input:
        if road is not None or source is not None:
            raise ValueError("build_quarter_car_diagram: give a road/source or export_road_input=True, not both")
        builder.ExportInput(plant.GetInputPort("road"), "road")
        source = None
    else:
        if road is not None and source is not None:
            raise ValueError("build_quarter_car_diagram: give road or source, not both")
        if road is not None:
            if not isinstance(road, RoadProfile):
                raise TypeError(f"road: expected a RoadProfile, got {type(road).__name__}")
            source = make_road_source(road, dt_s=road_dt_s)
        elif source is None:
            source = make_harmonic_road_source(0.0, 1.0)
        builder.AddNamedSystem("road_source", source)
        builder.Connect(source.GetOutputPort("road"), plant.GetInputPort("road"))
    loggers = {}
    for signal in log_signals:
        if signal == "road":
            if source is None:
                continue
            port = source.GetOutputPort("road")
        elif signal == "suspension_force":
            port = suspension.GetOutputPort("force")
        elif signal == "strut":
            port = suspension.GetOutputPort("strut")
        else:
            port = plant.GetOutputPort(signal)
        loggers[signal] = _log(builder, port, signal, log_period_s)
    diagram = builder.Build()
    diagram.set_name(f"quarter_car_{params.name}")
    return QuarterCarDiagram(diagram, plant, suspension, source, params, loggers)


def build_hub_driven_diagram(params, source=None, *, suspension=None, log_signals=HUB_SIGNALS,
                             log_period_s=None) -> QuarterCarDiagram:
    """The sprung mass on its suspension with the wheel hub's motion imposed (seed 001 Sec. 6).

    ``source``: any system with a ``base_motion`` output [y, y', y''] (default a
    ``SineBaseExcitation`` of zero amplitude, settable per context with ``set_sine``).

    Parameters
    ----------
    params : QuarterCarParameters
        The car (its sprung mass and suspension; the wheel's motion is imposed).
    source : pydrake System, optional
        Hub motion [y (m), y' (m/s), y'' (m/s^2)] on a ``base_motion`` output.
    suspension : pydrake System, optional
        Replaces the element built from ``params``.
    log_signals : tuple of str
        Signals to log, of ``HUB_SIGNALS``.
    log_period_s : float, optional
        Logging period, s.

    Returns
    -------
    QuarterCarDiagram
        With ``plant`` the ``HubDrivenSprungMass`` and ``source`` the hub excitation.

    Examples
    --------
    >>> from qzs_drake.params.quarter_car_params import load_quarter_car_parameters
    >>> built = build_hub_driven_diagram(load_quarter_car_parameters("traditional"))
    >>> built.diagram.get_name(), sorted(built.loggers)[:3]
    ('hub_driven_traditional', ['accelerations', 'base_motion', 'state'])
    >>> context = built.diagram.CreateDefaultContext()
    >>> set_rest(built, context)
    >>> acc = built.plant.GetOutputPort("accelerations").Eval(built.plant.GetMyContextFromRoot(context))
    >>> bool(abs(acc).max() < 1e-9)
    True
    """
    _check_signals(log_signals, HUB_SIGNALS)
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("sprung_mass", HubDrivenSprungMass(params.sprung_mass_kg, params.gravity_m_s2))
    suspension = suspension if suspension is not None else suspension_from_params(params)
    builder.AddNamedSystem("suspension", suspension)
    source = source if source is not None else SineBaseExcitation(0.0, 1.0)
    builder.AddNamedSystem("hub_excitation", source)
    builder.Connect(source.GetOutputPort("base_motion"), plant.GetInputPort("base_motion"))
    builder.Connect(plant.GetOutputPort("suspension_motion"), suspension.GetInputPort("suspension_motion"))
    builder.Connect(suspension.GetOutputPort("force"), plant.GetInputPort("suspension_force"))
    loggers = {}
    for signal in log_signals:
        port = {"base_motion": source.GetOutputPort("base_motion") if signal == "base_motion" else None,
                "suspension_force": suspension.GetOutputPort("force") if signal == "suspension_force" else None,
                "strut": suspension.GetOutputPort("strut") if signal == "strut" else None}.get(signal)
        port = port if port is not None else plant.GetOutputPort(signal)
        loggers[signal] = _log(builder, port, signal, log_period_s)
    diagram = builder.Build()
    diagram.set_name(f"hub_driven_{params.name}")
    return QuarterCarDiagram(diagram, plant, suspension, source, params, loggers)


def set_rest(built: QuarterCarDiagram, root_context) -> None:
    """Put the plant at rest in its static equilibrium (zero state).

    The quarter-car plants measure their states from the static equilibrium, so rest is
    the zero state (see :func:`build_quarter_car_diagram` for an example).

    Parameters
    ----------
    built : QuarterCarDiagram
        From :func:`build_quarter_car_diagram` or :func:`build_hub_driven_diagram`.
    root_context : pydrake Context
        The diagram's context (changed in place).
    """
    ctx = built.plant.GetMyMutableContextFromRoot(root_context)
    ctx.SetContinuousState(np.zeros(ctx.num_continuous_states()))
