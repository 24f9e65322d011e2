"""Builders for quarter-car diagrams: the quarter car of seed 001 as a rig, built by the one builder
:func:`qzs_drake.diagrams.rig.build_rig_diagram`.

The quarter car is a :class:`~qzs_drake.params.model.RigModel`
(``qzs_drake.params.quarter_car_params.quarter_car_model``, or ``load_model("dmax")``): bodies
``sprung`` and ``unsprung``, the excitation node ``road``, the suspension's elements between
sprung and unsprung (the strut's spring at the wheel, its damper MR^2 c, the end stops) and the
tyre between unsprung and road (seed 001 Eq. 10), positions from the static equilibrium.

Road-driven quarter car (:func:`build_quarter_car_diagram`):

    road_source --excitation [z_r, z_r']--> element_forces --generalized_forces--> bodies
                                                 ^                                   |
                                                 +------------ body_state -----------+

Hub-driven sprung mass (:func:`build_hub_driven_diagram`, seed 001 Sec. 6: "a sinusoidal
translational motion applied to the wheel hub"): the same model with the unsprung body's motion
prescribed (``model.with_prescribed_body("unsprung")``: node ``hub``; the strut, damper and stops
then join ``sprung`` to ``hub``; the tyre is dropped), driven by a ``SineBaseExcitation``
[y, y', y''].

Two Python systems run per derivative evaluation (``BodyPlant`` and ``ElementForces``); the
road sources (TrajectorySource, MatrixGain) and the loggers (VectorLogSink) are C++, the sine
is Python (with an empty ``DoCalcTimeDerivatives``).  Loggers are named ``log_<signal>``.

:func:`quarter_car_layout` reads which body is which and which elements are the suspension and
the tyre from any quarter-car ``RigModel`` (a ``qzs-model/1`` file too), and refuses one it
cannot read, naming the culprit.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain

from qzs_drake.errors import InputError
from qzs_drake.params.model import RigModel
from qzs_drake.params.quarter_car_params import QuarterCarParameters, quarter_car_model
from qzs_drake.params.statics import element_deflection
from qzs_drake.physics.road_profiles import RoadProfile
from qzs_drake.diagrams.rig import RigDiagram, build_rig_diagram
from qzs_drake.systems.base_excitation import SineBaseExcitation
from qzs_drake.systems.road_sources import make_harmonic_road_source, make_road_source

#: what a quarter-car diagram logs by default: the road [z_r, z_r'], the bodies' state and
#: accelerations, and every element's force (the tyre load among them)
QUARTER_CAR_SIGNALS = ("excitation", "body_state", "body_accelerations", "element_forces")
HUB_SIGNALS = QUARTER_CAR_SIGNALS
KNOWN_SIGNALS = ("excitation", "body_state", "body_accelerations", "element_forces", "element_deflections",
                 "element_rates")
#: wheel travel either side of static when a model states none (seed 001 Sec. 5: +/-80 mm)
DEFAULT_WHEEL_TRAVEL_LIMIT_M = 0.08
HUB_NODE = "hub"
ROAD_NODE = "road"
#: body positions (m) within this of the reference are the reference itself (see :func:`rest_state`)
REST_SNAP_M = 1e-12


# ------------------------------------------------------------------ reading a quarter car
@dataclass(frozen=True)
class QuarterCarLayout:
    """Which parts of a quarter-car model are which (see :func:`quarter_car_layout`).

    ``sprung`` / ``unsprung`` body names (``unsprung`` None when the hub is driven); ``wheel``:
    the node under the suspension (the unsprung body, or the hub node); ``road``: the excitation
    node under the tyre (None when the hub is driven); ``suspension`` and ``tyre``: the elements
    between sprung and wheel and between wheel and road (model order); ``motion_ratio``
    MR = d(strut)/d(wheel) (strut values are wheel values / MR, rates / MR^2, seed 001 Eq. 24;
    with a ``linkage_strut`` spring, its MR(z) at rest: ``linkage`` is that element, MR(z) its
    ``motion_ratio(D)``);
    ``wheel_travel_limit_m`` (m, either side of static); ``end_stops``: the
    ``qzs_drake.physics.end_stops.EndStops`` law of the suspension's stops, or None;
    ``suspension_type``: "linear", "oblique_spring" or the spring types joined by "+".
    """

    model: RigModel
    sprung: str
    unsprung: str | None
    wheel: str
    road: str | None
    suspension: tuple
    tyre: tuple
    motion_ratio: float
    wheel_travel_limit_m: float
    end_stops: object
    suspension_type: str

    @property
    def hub_driven(self) -> bool:
        return self.unsprung is None

    def indices(self, elements) -> tuple:
        """Indices of ``elements`` in the model's element order (the ``element_*`` outputs' order)."""
        names = [e.name for e in self.model.elements]
        return tuple(names.index(e.name) for e in elements)

    @property
    def suspension_indices(self) -> tuple:
        return self.indices(self.suspension)

    @property
    def tyre_indices(self) -> tuple:
        return self.indices(self.tyre)

    @property
    def suspension_springs(self) -> tuple:
        """The suspension's elastic elements (springs, contacts, hysteresis): its static curve."""
        return tuple(e for e in self.suspension if e.ROLE != "damper")

    @property
    def oblique_spring(self):
        """The suspension's one ``oblique_spring`` element (seed 001's QZS mechanism), or None."""
        found = [e for e in self.suspension if e.TYPE == "oblique_spring"]
        return found[0] if len(found) == 1 else None

    @property
    def linkage(self):
        """The suspension's one spring reaching the wheel through a linkage (``linkage_strut``), or None."""
        found = [e for e in self.suspension if e.TYPE == "linkage_strut" and e.ROLE == "spring"]
        return found[0] if len(found) == 1 else None


def as_quarter_car_model(model_or_params) -> RigModel:
    """A ``RigModel`` from a ``RigModel`` (itself) or a ``QuarterCarParameters``
    (``quarter_car_model``); InputError otherwise."""
    if isinstance(model_or_params, RigModel):
        return model_or_params
    if isinstance(model_or_params, QuarterCarParameters):
        return quarter_car_model(model_or_params)
    raise InputError(f"a quarter car must be a RigModel (qzs_drake.params.model_file.load_model) or "
                     f"QuarterCarParameters, got {type(model_or_params).__name__}")


def _sprung_body(model: RigModel) -> str:
    if model.is_body("sprung"):
        return "sprung"
    if model.transmissibility and model.is_body(model.output_sensor.node):
        return model.output_sensor.node
    if model.n_bodies == 1:
        return model.body_names[0]
    raise InputError(f"model {model.name!r}: cannot tell the sprung body: name it 'sprung' or give a "
                     f"transmissibility whose output sensor reads it (bodies {list(model.body_names)})")


def _recorded(model: RigModel, where: str) -> dict:
    """What the quarter-car reader recorded in ``provenance["quarter_car"]`` (motion ratio, travel limit,
    suspension type), checked: a ``qzs-model/1`` file may carry it, written by hand."""
    record = model.provenance.get("quarter_car", {}) if isinstance(model.provenance, dict) else {}
    if not isinstance(record, dict):
        raise InputError(f"{where}: provenance.quarter_car must be an object, got {record!r}")
    out = dict(record)
    for key, low, high in (("motion_ratio", 0.0, 3.0), ("wheel_travel_limit_mm", 0.0, 1e4)):
        if key in out:
            v = out[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not low < v <= high:
                raise InputError(f"{where}: provenance.quarter_car.{key} must be a number in ({low:g}, {high:g}], "
                                 f"got {v!r}")
            out[key] = float(v)
    return out


def quarter_car_layout(model_or_params) -> QuarterCarLayout:
    """Read a quarter car: its bodies, suspension, tyre, motion ratio, travel and stops.

    A quarter car has two bodies (the sprung one named ``sprung`` or read by the transmissibility's
    output sensor; the other is the unsprung one) and the excitation node ``road``, every element
    written ``[sprung, unsprung]`` (the suspension: compression = wheel travel towards the body) or
    ``[unsprung, road]`` (the tyre); or one body on its suspension to the driven node ``hub``
    (``model.with_prescribed_body("unsprung")``).  The motion ratio is the oblique spring's own,
    else the one the quarter-car reader recorded (``provenance["quarter_car"]``), else 1 (strut
    = wheel); the travel limit is the recorded one, else the oblique spring's stroke / MR, else
    the end stops' smaller clearance, else 80 mm (seed 001 Sec. 5).

    Raises
    ------
    InputError
        A model of another shape, naming the body or the element (and its type) it cannot place.
    """
    model = as_quarter_car_model(model_or_params)
    where = f"model {model.name!r}"
    if model.n_bodies not in (1, 2):
        raise InputError(f"{where}: a quarter car has two bodies (sprung, unsprung), or one with the hub driven; "
                         f"it has {model.n_bodies} ({list(model.body_names)})")
    node = model.excitation.node
    expected_node = ROAD_NODE if model.n_bodies == 2 else HUB_NODE
    if node != expected_node:
        raise InputError(f"{where}: a quarter car with {model.n_bodies} bod{'ies' if model.n_bodies == 2 else 'y'} "
                         f"is excited at the node {expected_node!r} (the road under the tyre, or the driven hub); "
                         f"this one at {node!r}")
    sprung = _sprung_body(model)
    if model.n_bodies == 2:
        unsprung = next(b for b in model.body_names if b != sprung)
        wheel, road = unsprung, node
    else:
        unsprung, wheel, road = None, node, None
    suspension, tyre = [], []
    for e in model.elements:
        if e.between == (sprung, wheel):
            suspension.append(e)
        elif road is not None and e.between == (wheel, road):
            tyre.append(e)
        else:
            expected = f"[{sprung!r}, {wheel!r}] (suspension)" + (f" or [{wheel!r}, {road!r}] (tyre)" if road else "")
            raise InputError(f"{where}: element {e.name!r} ({e.TYPE}) joins {list(e.between)}; the quarter-car "
                             f"analyses read elements between {expected}, top first")
    if not suspension:
        raise InputError(f"{where}: no suspension element between {sprung!r} and {wheel!r}")
    if road is not None and not tyre:
        raise InputError(f"{where}: no tyre element between {wheel!r} and the road node {road!r}")
    record = _recorded(model, where)
    obliques = [e for e in suspension if e.TYPE == "oblique_spring"]
    linked = [e for e in suspension if e.TYPE == "linkage_strut" and e.ROLE == "spring"]
    if len(obliques) == 1:
        mr = obliques[0].p["motion_ratio"]
    elif len(linked) == 1:
        mr = float(linked[0].motion_ratio(0.0))
    else:
        mr = record.get("motion_ratio", 1.0)
    stops = [e for e in suspension if e.TYPE == "end_stops"]
    if len(stops) > 1:
        raise InputError(f"{where}: {len(stops)} end_stops elements ({', '.join(e.name for e in stops)}); the "
                         f"quarter-car range checks read one")
    law = stops[0].law if stops else None
    if "wheel_travel_limit_mm" in record:
        travel = record["wheel_travel_limit_mm"] * 1e-3
    elif len(obliques) == 1:
        travel = obliques[0].p["stroke_limit_m"] / mr
    elif law is not None:
        travel = min(law.bump.clearance_m, law.rebound.clearance_m)
    else:
        travel = DEFAULT_WHEEL_TRAVEL_LIMIT_M
    springs = [e for e in suspension if e.ROLE == "spring"]
    if "suspension_type" in record:
        kind = str(record["suspension_type"])
    elif obliques:
        kind = "oblique_spring"
    elif linked:
        kind = {"oblique_spring": "oblique_spring", "linear_spring": "linear"}.get(linked[0].law.TYPE,
                                                                                linked[0].law.TYPE)
    elif springs and all(e.TYPE == "linear_spring" for e in springs):
        kind = "linear"
    else:
        kind = "+".join(sorted({e.TYPE for e in springs})) or "none"
    return QuarterCarLayout(model, sprung, unsprung, wheel, road, tuple(suspension), tuple(tyre), float(mr),
                            float(travel), law, kind)


def hub_driven_model(model_or_params) -> RigModel:
    """The model with the wheel hub's motion prescribed (seed 001 Sec. 6): the unsprung body becomes
    the excitation node ``hub``, the tyre is dropped (``RigModel.with_prescribed_body``)."""
    layout = quarter_car_layout(model_or_params)
    if layout.hub_driven:
        return layout.model
    return layout.model.with_prescribed_body(layout.unsprung, HUB_NODE)


def rest_state(model_or_params):
    """The static equilibrium (``RigModel.static_equilibrium``) of a quarter car, with body positions
    within :data:`REST_SNAP_M` of the reference taken as exactly the reference: a car written from its
    static equilibrium (``quarter_car_model``) rests at q = 0, and the statics' root finding leaves
    about 1e-16 m, which would put a wheel travel of +/-80 mm a rounding error past an end stop's
    first contact.  Deflections, forces and internal states follow the snapped positions."""
    model = as_quarter_car_model(model_or_params)
    rest = model.static_equilibrium()
    q = np.asarray(rest.positions_m, dtype=float)
    if not (np.any(q != 0.0) and np.all(np.abs(q) < REST_SNAP_M)):
        return rest
    zero = np.zeros_like(q)
    deflections = {e.name: element_deflection(model, e, zero, rest.excitation_position_m) for e in model.elements}
    forces = {e.name: float(e.rest_force(np.array([deflections[e.name]]))[0]) for e in model.elements}
    internal = {e.name: tuple(e.initial_states(deflections[e.name])) for e in model.elements if e.N_STATES}
    return replace(rest, positions_m=zero, deflections_m=deflections, forces_n=forces, internal_states=internal)


# ------------------------------------------------------------------ the diagrams
@dataclass
class QuarterCarDiagram(RigDiagram):
    """A :class:`~qzs_drake.diagrams.rig.RigDiagram` of a quarter car, with its ``layout``
    (:class:`QuarterCarLayout`) and ``static_state`` (the static equilibrium of the model's
    parameters, :func:`rest_state`).  ``diagram`` is the outer diagram
    (with ``export_road_input`` it wraps the rig so that its input is the road [z_r, z_r'])."""

    layout: QuarterCarLayout = None
    static_state: object = None

    @property
    def params(self) -> RigModel:
        """The model (the name the older builders used)."""
        return self.model


def _check_signals(signals):
    unknown = [s for s in signals if s not in KNOWN_SIGNALS]
    if unknown:
        raise InputError(f"log_signals: unknown signal(s) {unknown}; known are {list(KNOWN_SIGNALS)}")


def _build(model, layout, source, log_signals, log_period_s, export_input):
    _check_signals(log_signals)
    rest = rest_state(model)
    frozen = None
    if export_input:  # Linearize refuses abstract state: a stack's branch is frozen at rest
        frozen = {e.name: rest.splits[e.name] for e in model.elements if e.has_branch_state} or None
    rig = build_rig_diagram(model, source=source, export_excitation_input=export_input, frozen_splits=frozen,
                            log_signals=tuple(log_signals), log_period_s=log_period_s)
    rig.diagram.set_name(f"quarter_car_{model.name}" + ("_hub_driven" if layout.hub_driven else ""))
    diagram = rig.diagram
    if export_input:
        builder = DiagramBuilder()
        inner = builder.AddSystem(rig.diagram)
        road = builder.AddNamedSystem("road_to_excitation", MatrixGain(np.eye(3, 2)))
        builder.Connect(road.get_output_port(), inner.get_input_port(0))
        builder.ExportInput(road.get_input_port(), "road")
        diagram = builder.Build()
        diagram.set_name(f"{rig.diagram.get_name()}_road_input")
    return QuarterCarDiagram(diagram, model, rig.plant, rig.forces, rig.source, rig.loggers, layout, rest)


def build_quarter_car_diagram(model_or_params, road=None, *, source=None, log_signals=QUARTER_CAR_SIGNALS,
                              log_period_s=None, export_road_input=False, road_dt_s=None) -> QuarterCarDiagram:
    """The quarter car driven by a road (``build_rig_diagram`` of its model).

    Parameters
    ----------
    model_or_params : RigModel or QuarterCarParameters
        ``load_model("dmax")``, a ``qzs-model/1`` quarter car, or ``load_quarter_car_parameters(..)``.
    road : RoadProfile, optional
        A road profile (``qzs_drake.physics.road_profiles``), played by a C++ TrajectorySource.
    source : pydrake System, optional
        Any system whose first output is [z_r (m), z_r' (m/s)(, z_r'' (m/s^2))] (a
        ``SineBaseExcitation`` too).  Neither: a harmonic road of zero amplitude
        (``make_harmonic_road_source``; ``harmonic_road_sine(built.source).set_sine``).
    log_signals : tuple of str
        Of ``KNOWN_SIGNALS``: ``excitation`` (the road), ``body_state``, ``body_accelerations``,
        ``element_forces``, ``element_deflections``, ``element_rates``.
    log_period_s : float, optional
        Logging period, s (None: every integrator step).
    export_road_input : bool
        No source: the diagram's input port ``road`` [z_r, z_r'] drives it (for ``Linearize``).
    road_dt_s : float, optional
        Sample period of the played road profile, s.

    Returns
    -------
    QuarterCarDiagram

    Raises
    ------
    InputError
        Not a road-driven quarter car (:func:`quarter_car_layout`), both a road and a source, a
        source with ``export_road_input``, a road that is not a RoadProfile, an unknown signal.

    Examples
    --------
    At rest (:func:`set_rest`) the tyre carries both masses and the suspension the sprung one:

    >>> from qzs_drake.params.model_file import load_model
    >>> car = load_model("dmax")
    >>> built = build_quarter_car_diagram(car)
    >>> context = built.diagram.CreateDefaultContext()
    >>> set_rest(built, context)
    >>> forces = built.forces.GetOutputPort("element_forces").Eval(built.forces.GetMyContextFromRoot(context))
    >>> tyre_n, wheel_n = forces[built.layout.tyre_indices[0]], forces[built.layout.suspension_indices[0]]
    >>> g = car.gravity_m_s2
    >>> bool(abs(tyre_n - sum(car.masses_kg) * g) < 1e-6), bool(abs(wheel_n - 100.0 * g) < 1e-6)
    (True, True)
    """
    model = as_quarter_car_model(model_or_params)
    layout = quarter_car_layout(model)
    if layout.hub_driven:
        raise InputError(f"model {model.name!r} has its hub driven (no tyre): use build_hub_driven_diagram")
    if export_road_input:
        if road is not None or source is not None:
            raise InputError("build_quarter_car_diagram: give a road/source or export_road_input=True, not both")
    else:
        if road is not None and source is not None:
            raise InputError("build_quarter_car_diagram: give road or source, not both")
        if road is not None:
            if not isinstance(road, RoadProfile):
                raise InputError(f"road: expected a RoadProfile, got {type(road).__name__}")
            source = make_road_source(road, dt_s=road_dt_s)
        elif source is None:
            source = make_harmonic_road_source(0.0, 1.0)
    built = _build(model, layout, source, log_signals, log_period_s, export_road_input)
    return built


def build_hub_driven_diagram(model_or_params, source=None, *, log_signals=HUB_SIGNALS,
                             log_period_s=None) -> QuarterCarDiagram:
    """The sprung mass on its suspension with the wheel hub's motion imposed (seed 001 Sec. 6).

    Parameters
    ----------
    model_or_params : RigModel or QuarterCarParameters
        The car (road-driven: :func:`hub_driven_model` prescribes its unsprung body), or a model
        already hub-driven.
    source : pydrake System, optional
        Hub motion [y (m), y' (m/s), y'' (m/s^2)] as its first output (default a
        ``SineBaseExcitation`` of zero amplitude, settable per context with ``set_sine``).
    log_signals : tuple of str
        Of ``KNOWN_SIGNALS``.
    log_period_s : float, optional
        Logging period, s.

    Returns
    -------
    QuarterCarDiagram
        ``plant`` the one-body ``BodyPlant`` (state [z_s, v_s]), ``source`` the hub excitation.

    Examples
    --------
    >>> from qzs_drake.params.model_file import load_model
    >>> built = build_hub_driven_diagram(load_model("traditional"))
    >>> built.model.excitation.node, [e.name for e in built.model.elements]
    ('hub', ['suspension', 'strut_damper', 'end_stops'])
    >>> context = built.diagram.CreateDefaultContext()
    >>> set_rest(built, context)
    >>> acc = built.plant.GetOutputPort("body_accelerations").Eval(built.plant.GetMyContextFromRoot(context))
    >>> bool(abs(acc).max() < 1e-9)
    True
    """
    model = hub_driven_model(model_or_params)
    layout = quarter_car_layout(model)
    source = source if source is not None else SineBaseExcitation(0.0, 1.0)
    return _build(model, layout, source, log_signals, log_period_s, False)


def set_rest(built: QuarterCarDiagram, root_context) -> None:
    """Put the car at rest in its static equilibrium (``built.static_state``: the bodies there at
    rest, internal states and stack branches as at rest).

    The quarter cars written from their static equilibrium (``quarter_car_model``) rest at the
    zero state (to rounding).

    Parameters
    ----------
    built : QuarterCarDiagram
        From :func:`build_quarter_car_diagram` or :func:`build_hub_driven_diagram`.
    root_context : pydrake Context
        The diagram's context (changed in place).
    """
    rest = built.static_state
    built.set_state(root_context, rest.positions_m, None, rest.internal_states, rest.splits)
