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
    """Put the plant at rest in its static equilibrium (zero state)."""
    ctx = built.plant.GetMyMutableContextFromRoot(root_context)
    ctx.SetContinuousState(np.zeros(ctx.num_continuous_states()))
