"""One model of a rig: bodies, the elements between nodes, the excitation and the sensors.

Every analysis reads this description (the Drake time domain, harmonic balance,
linearisation, the synthetic truth, calibration, studies) and none keeps a vocabulary of
its own; :mod:`qzs_drake.params.model_file` writes and reads it as one versioned JSON
document (``qzs-model/1``), and reads the older formats into it.

* **Bodies** (:class:`Body`): a name and a mass (kg), moving vertically (x up, m).
* **Nodes**: every body, ``"ground"`` (fixed) and the excitation node (:class:`Excitation`:
  ``"base"`` of an isolator, ``"road"`` under a tyre), whose motion is prescribed.
* **Elements** (:mod:`qzs_drake.elements`): each joins two nodes (``between = (top,
  bottom)``), with compression D = x_bottom - x_top (+ its own offset) and a force F,
  compression positive, +F on ``top``, -F on ``bottom``.
* **Sensors** (:class:`Sensor`): what a channel reads -- a node's displacement, velocity or
  acceleration -- through its terms (gain, delay).  ``transmissibility`` names the input and
  output sensors of the frequency response (base acceleration -> mass acceleration for
  seed 000's accelerometers; wheel -> chassis displacement for a quarter car).

Positions are measured from the rig's reference configuration (the unloaded rig for a
disk stack; the static equilibrium for a quarter car written that way); the static
equilibrium under gravity is solved by :mod:`qzs_drake.params.statics`.

Examples
--------
>>> from qzs_drake.params.model_file import load_model
>>> m = load_model("seed-000")
>>> [b.name for b in m.bodies], [e.TYPE for e in m.elements], m.transmissibility
(['mass'], ['disk_stack', 'viscous'], ('base_accelerometer', 'mass_accelerometer'))
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from qzs_drake.checks import ParameterError
from qzs_drake.elements.base import NODE_GROUND, Element, SensorTerm
from qzs_drake.params.statics import static_equilibrium

QUANTITIES = ("displacement", "velocity", "acceleration")
DERIVATIVE = {"displacement": 0, "velocity": 1, "acceleration": 2}
UNIT = {"displacement": "m", "velocity": "m/s", "acceleration": "m/s^2"}


@dataclass(frozen=True)
class Body:
    """A rigid body moving vertically: ``name`` and ``mass_kg`` (> 0)."""

    name: str
    mass_kg: float

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError(f"body: name must be a non-empty text, got {self.name!r}")
        if isinstance(self.mass_kg, bool) or not isinstance(self.mass_kg, (int, float)) \
                or not math.isfinite(self.mass_kg) or not 0.0 < self.mass_kg <= 1e6:
            raise ParameterError(f"body {self.name!r}: mass_kg must be a finite number in (0, 1e6], "
                                 f"got {self.mass_kg!r}")


@dataclass(frozen=True)
class Excitation:
    """The node whose motion is prescribed (``node``: "base", "road", "hub", ...)."""

    node: str = "base"
    description: str = ""


@dataclass(frozen=True)
class Sensor:
    """A channel: the ``quantity`` ("displacement", "velocity", "acceleration") of ``node``, read
    through ``terms`` (:class:`~qzs_drake.elements.base.SensorTerm`: gain, delay)."""

    name: str
    node: str
    quantity: str = "acceleration"
    terms: tuple = ()

    def __post_init__(self):
        if self.quantity not in QUANTITIES:
            raise ParameterError(f"sensor {self.name!r}: quantity must be one of {QUANTITIES}, got {self.quantity!r}")
        for t in self.terms:
            if not isinstance(t, SensorTerm):
                raise ParameterError(f"sensor {self.name!r}: terms must be sensor terms, got {t!r}")

    @property
    def derivative(self) -> int:
        return DERIVATIVE[self.quantity]

    @property
    def unit(self) -> str:
        return UNIT[self.quantity]

    @property
    def signal_name(self) -> str:
        """E.g. ``mass_acc_m_s2`` / ``chassis_displacement``-style row labels."""
        short = {"displacement": "disp_m", "velocity": "vel_m_s", "acceleration": "acc_m_s2"}[self.quantity]
        return f"{self.node}_{short}"

    def term(self, type_name: str):
        return next((t for t in self.terms if t.TYPE == type_name), None)

    @property
    def gain(self) -> float:
        g = 1.0
        for t in self.terms:
            if t.TYPE == "sensor_gain":
                g *= t.value("gain")
        return g

    @property
    def delay_s(self) -> float:
        return sum(t.value("delay_s") for t in self.terms if t.TYPE == "sensor_delay")

    def frequency_factor(self, omega_rad_s) -> complex:
        """The product of the terms' factors on a harmonic of omega (rad/s)."""
        out = 1.0 + 0.0j
        for t in self.terms:
            out *= t.frequency_factor(omega_rad_s)
        return out

    def with_term(self, term: SensorTerm) -> "Sensor":
        """This sensor with ``term`` replacing the one of its type (or added)."""
        terms = [t for t in self.terms if t.TYPE != term.TYPE]
        if not term.is_identity():
            terms.append(term)
        return replace(self, terms=tuple(terms))


@dataclass(frozen=True)
class RigModel:
    """The description of a rig (see the module docstring).  Immutable: ``with_*`` return copies."""

    name: str
    bodies: tuple
    elements: tuple
    excitation: Excitation = field(default_factory=Excitation)
    sensors: tuple = ()
    transmissibility: tuple = ()
    gravity_m_s2: float = 9.81
    description: str = ""
    citations: tuple = ()
    provenance: dict = field(default_factory=dict, compare=False)
    source: str = field(default="", compare=False)
    #: which file format it came from (``qzs-model/1``, ``qzs-disk-stack/1``, ...)
    source_schema: str = field(default="qzs-model/1", compare=False)

    def __post_init__(self):
        object.__setattr__(self, "bodies", tuple(self.bodies))
        object.__setattr__(self, "elements", tuple(self.elements))
        object.__setattr__(self, "sensors", tuple(self.sensors))
        object.__setattr__(self, "transmissibility", tuple(self.transmissibility))
        object.__setattr__(self, "citations", tuple(self.citations))
        self.validate()

    # -------------------------------------------------------------- structure
    def validate(self) -> None:
        """Refuse a description whose names do not fit together (naming the culprit)."""
        where = f"model {self.name!r}"
        if not self.bodies:
            raise ParameterError(f"{where}: needs at least one body")
        if not (isinstance(self.gravity_m_s2, (int, float)) and math.isfinite(self.gravity_m_s2)
                and 0.0 <= self.gravity_m_s2 <= 100.0):
            raise ParameterError(f"{where}: gravity_m_s2 must be in [0, 100], got {self.gravity_m_s2!r}")
        names = [b.name for b in self.bodies]
        fixed = {NODE_GROUND, self.excitation.node}
        if len(set(names)) != len(names) or fixed & set(names):
            raise ParameterError(f"{where}: body names must be unique and differ from {sorted(fixed)}; got {names}")
        nodes = set(names) | fixed
        seen = set()
        for e in self.elements:
            if not isinstance(e, Element):
                raise ParameterError(f"{where}: elements must be Element instances, got {e!r}")
            if e.name in seen:
                raise ParameterError(f"{where}: two elements named {e.name!r}")
            seen.add(e.name)
            for node in e.between:
                if node not in nodes:
                    raise ParameterError(f"{where}: element {e.name!r} joins unknown node {node!r}; nodes are "
                                         f"{sorted(nodes)}")
            if e.between[0] in fixed and e.between[1] in fixed:
                raise ParameterError(f"{where}: element {e.name!r} joins two fixed nodes {list(e.between)}")
        for e in self.elements:
            if e.REFERENCE:
                ref = self.elements_by_name().get(e.options["spring"])
                if ref is None:
                    raise ParameterError(f"{where}: element {e.name!r} reads the force of {e.options['spring']!r}, "
                                         f"which is not an element of the model")
                if ref.REFERENCE or ref.between != e.between:
                    raise ParameterError(f"{where}: element {e.name!r} must sit between the same nodes as "
                                         f"{ref.name!r} ({list(ref.between)}), got {list(e.between)}")
        for b in names:
            if not any(b in e.between for e in self.elements):
                raise ParameterError(f"{where}: body {b!r} is joined to nothing")
        snames = [s.name for s in self.sensors]
        if len(set(snames)) != len(snames):
            raise ParameterError(f"{where}: sensor names must be unique, got {snames}")
        for s in self.sensors:
            if s.node not in nodes - {NODE_GROUND}:
                raise ParameterError(f"{where}: sensor {s.name!r} reads unknown node {s.node!r}")
        if self.transmissibility:
            if len(self.transmissibility) != 2 or not all(t in snames for t in self.transmissibility):
                raise ParameterError(f"{where}: transmissibility names two sensors (input, output) of {snames}, "
                                     f"got {list(self.transmissibility)}")

    @property
    def body_names(self) -> tuple:
        return tuple(b.name for b in self.bodies)

    @property
    def n_bodies(self) -> int:
        return len(self.bodies)

    @property
    def masses_kg(self) -> tuple:
        return tuple(b.mass_kg for b in self.bodies)

    @property
    def n_internal_states(self) -> int:
        return sum(e.N_STATES for e in self.elements)

    def body_index(self, name: str) -> int:
        try:
            return self.body_names.index(name)
        except ValueError:
            raise ParameterError(f"model {self.name!r}: no body {name!r}; bodies are {list(self.body_names)}") from None

    def is_body(self, node: str) -> bool:
        return node in self.body_names

    def elements_by_name(self) -> dict:
        return {e.name: e for e in self.elements}

    def element(self, name: str) -> Element:
        found = self.elements_by_name().get(name)
        if found is None:
            raise ParameterError(f"model {self.name!r}: no element {name!r}; elements are "
                                 f"{[e.name for e in self.elements]}")
        return found

    def elements_of_type(self, type_name: str) -> list:
        return [e for e in self.elements if e.TYPE == type_name]

    def sensor(self, name: str) -> Sensor:
        for s in self.sensors:
            if s.name == name:
                return s
        raise ParameterError(f"model {self.name!r}: no sensor {name!r}; sensors are {[s.name for s in self.sensors]}")

    @property
    def input_sensor(self) -> Sensor:
        return self.sensor(self.transmissibility[0])

    @property
    def output_sensor(self) -> Sensor:
        return self.sensor(self.transmissibility[1])

    # -------------------------------------------------------------- conveniences of a one-body rig
    @property
    def output_body(self) -> str:
        """The body the output sensor reads (the isolated mass, the chassis)."""
        node = self.output_sensor.node if self.transmissibility else self.bodies[0].name
        return node if self.is_body(node) else self.bodies[0].name

    @property
    def mass_kg(self) -> float:
        """The mass (kg) of :attr:`output_body` (the suspended mass of an isolator)."""
        return self.bodies[self.body_index(self.output_body)].mass_kg

    @property
    def stack(self):
        """The ``DiskStack`` of the model's only disk-stack element (ParameterError otherwise)."""
        stacks = self.elements_of_type("disk_stack")
        if len(stacks) != 1:
            raise ParameterError(f"model {self.name!r}: has {len(stacks)} disk stacks, not one")
        return stacks[0].stack

    def elements_between(self, a: str, b: str) -> list:
        return [e for e in self.elements if set(e.between) == {a, b}]

    # -------------------------------------------------------------- changes (copies)
    def with_element(self, element: Element) -> "RigModel":
        """The element of the same name replaced by ``element``, or ``element`` added."""
        names = [e.name for e in self.elements]
        if element.name in names:
            elements = tuple(element if e.name == element.name else e for e in self.elements)
        else:
            elements = self.elements + (element,)
        return replace(self, elements=elements)

    def without_element(self, name: str) -> "RigModel":
        self.element(name)
        return replace(self, elements=tuple(e for e in self.elements if e.name != name))

    def with_element_values(self, name: str, **values) -> "RigModel":
        return self.with_element(self.element(name).with_values(**values))

    def with_body_mass(self, name: str, mass_kg: float) -> "RigModel":
        self.body_index(name)
        return replace(self, bodies=tuple(Body(b.name, mass_kg) if b.name == name else b for b in self.bodies))

    def with_sensor(self, sensor: Sensor) -> "RigModel":
        if sensor.name in [s.name for s in self.sensors]:
            sensors = tuple(sensor if s.name == sensor.name else s for s in self.sensors)
        else:
            sensors = self.sensors + (sensor,)
        return replace(self, sensors=sensors)

    def with_sensor_term(self, sensor_name: str, term: SensorTerm) -> "RigModel":
        return self.with_sensor(self.sensor(sensor_name).with_term(term))

    def with_(self, **changes) -> "RigModel":
        return replace(self, **changes)

    def with_prescribed_body(self, body: str, node: str = "hub") -> "RigModel":
        """The model with ``body``'s motion prescribed: it becomes the excitation node ``node``; the
        elements between it and the old excitation node are dropped (a quarter car's tyre when the
        hub is driven, seed 001 Sec. 6), the rest rewired, its sensors read ``node``."""
        self.body_index(body)
        old = self.excitation.node
        elements = []
        for e in self.elements:
            if set(e.between) == {body, old}:
                continue
            if body in e.between:
                e = e.renamed(between=tuple(node if n == body else n for n in e.between))
            elements.append(e)
        sensors = tuple(replace(s, node=node) if s.node == body else s for s in self.sensors
                        if s.node != old)
        names = {s.name for s in sensors}
        trans = self.transmissibility if all(t in names for t in self.transmissibility) else ()
        return replace(self, bodies=tuple(b for b in self.bodies if b.name != body), elements=tuple(elements),
                       excitation=Excitation(node, f"{body} driven"), sensors=sensors, transmissibility=trans)

    # -------------------------------------------------------------- describing
    def summary(self) -> str:
        bodies = ", ".join(f"{b.name} {b.mass_kg:g} kg" for b in self.bodies)
        elements = "; ".join(e.summary() for e in self.elements)
        return f"{self.name}: bodies {bodies}; excitation at {self.excitation.node}; {elements}"

    def static_equilibrium(self, excitation_position_m: float = 0.0, which="lowest"):
        """The static equilibrium under gravity (:func:`qzs_drake.params.statics.static_equilibrium`)."""
        return static_equilibrium(self, excitation_position_m, which)


#: The standard sensors of a base-excited isolator: accelerometers on the base and on the mass.
ISOLATOR_SENSORS = (Sensor("base_accelerometer", "base", "acceleration"),
                    Sensor("mass_accelerometer", "mass", "acceleration"))


def isolator(name: str, mass_kg: float, elements, gravity_m_s2: float = 9.81, description: str = "",
             citations=(), source: str = "", source_schema: str = "qzs-model/1", provenance=None,
             sensors=ISOLATOR_SENSORS) -> RigModel:
    """A base-excited isolator: one body ``mass`` on ``elements`` (joining it to ``base``), the base
    and mass accelerometers, transmissibility base acceleration -> mass acceleration (seed 000)."""
    return RigModel(name, (Body("mass", float(mass_kg)),), tuple(elements), Excitation("base"), tuple(sensors),
                    ("base_accelerometer", "mass_accelerometer"), float(gravity_m_s2), description, tuple(citations),
                    dict(provenance or {}), source, source_schema)
