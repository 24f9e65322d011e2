"""The calibration's rig, a :class:`~qzs_drake.params.model.RigModel`, on arrays (no simulation).

The calibration works on the base-excited isolator of the measurement format
(:func:`qzs_drake.params.model.isolator`): one body ``mass`` on elements joining it to the
excitation node ``base`` (the declared stack or spring, its damping, and what the loop adds)
or to ``ground`` (damping on the mass's own velocity), read by the sensor
``mass_accelerometer`` through its terms (gain, delay).  Compression D = x_base - x_mass, its
rate dD/dt = v_base - v_mass (docs/one_model.md: +F on the mass); an element to ``ground``
sees D = -x_mass, dD/dt = -v_mass.

These are the functions the restoring-force equation error (residuals), the simulation's
outputs on the record (simulation) and the report evaluate, vectorised over samples, with
the elements' own laws (``Element.force(ARRAY, ...)``, the disk stack's
``DiskStackElement.loading_path_force``): one physics source with the Drake systems.

* :func:`check_calibratable` -- refuse (InputError, naming the element and its type) a
  model with an element the calibration cannot evaluate on a record;
* :func:`spring_force_n` -- the elastic force (N) at compressions D, and its stiffness;
* :func:`restoring_force_n` -- every element's force on the mass (N, upward);
* :func:`static_deflection_m`, :func:`tangent_stiffness_n_per_m`, :func:`run_in_s`;
* :func:`sensor_delay_s`, :func:`sensor_gain` -- the mass channel's terms.
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np

from qzs_drake.elements.base import ARRAY, NODE_GROUND
from qzs_drake.errors import InputError
from qzs_drake.params.statics import group_static_deflections

MASS = "mass"
BASE = "base"
RELATIVE = (MASS, BASE)  # between the mass (top) and the base (bottom): D = x_base - x_mass
ABSOLUTE = (MASS, NODE_GROUND)  # between the mass and the lab: D = -x_mass
MASS_SENSOR = "mass_accelerometer"
BASE_SENSOR = "base_accelerometer"
ELASTIC_ROLES = ("spring", "contact")
#: what may act between the mass and the ground: laws of the mass velocity alone (the
#: equation error knows the mass's velocity, not its absolute position)
GROUND_TYPES = ("viscous", "coulomb", "quadratic_damping")
SENSOR_TERMS = ("sensor_gain", "sensor_delay")
MAX_RUN_IN_S = 3.0
MIN_RUN_IN_S = 1.0


# ------------------------------------------------------------------ structure
def check_calibratable(model) -> None:
    """Refuse a model the calibration cannot evaluate, naming the element and its type.

    Allowed: the isolator's one body ``mass`` excited at ``base``; between the mass and the
    base any element without internal states (springs on their loading path, dampers,
    friction); between the mass and ``ground`` only the velocity laws of GROUND_TYPES; the
    mass sensor's gain and delay.  Raises :class:`~qzs_drake.errors.InputError`.
    """
    where = f"model {model.name!r}"
    if model.body_names != (MASS,) or model.excitation.node != BASE:
        raise InputError(f"{where}: the calibration takes a base-excited isolator (one body 'mass', excitation "
                         f"node 'base'); got bodies {list(model.body_names)} excited at {model.excitation.node!r}")
    for e in model.elements:
        if set(e.between) == set(RELATIVE):
            if e.N_STATES:
                raise InputError(f"{where}: element {e.name!r} of type {e.TYPE!r} has internal states, which the "
                                 f"calibration does not evaluate along a record")
        elif set(e.between) == set(ABSOLUTE):
            if e.TYPE not in GROUND_TYPES:
                raise InputError(f"{where}: element {e.name!r} of type {e.TYPE!r} between the mass and the ground: "
                                 f"the calibration takes only {list(GROUND_TYPES)} there (laws of the mass velocity)")
        else:
            raise InputError(f"{where}: element {e.name!r} of type {e.TYPE!r} joins {list(e.between)}; the "
                             f"calibration takes elements between the mass and the base or the ground only")
    for s in model.sensors:
        for t in s.terms:
            if t.TYPE not in SENSOR_TERMS:
                raise InputError(f"{where}: sensor {s.name!r} has a term of type {t.TYPE!r}; the calibration "
                                 f"takes {list(SENSOR_TERMS)}")
    mass_sensor(model)


def mass_sensor(model):
    """The sensor the prediction is made for (``mass_accelerometer``, reading the mass)."""
    sensor = model.sensor(MASS_SENSOR)
    if sensor.node != MASS:
        raise InputError(f"model {model.name!r}: sensor {MASS_SENSOR!r} must read the mass, not {sensor.node!r}")
    return sensor


def sensor_delay_s(model) -> float:
    """The mass channel's delay (s): it reads the mass signal this late."""
    return mass_sensor(model).delay_s


def sensor_gain(model) -> float:
    """The mass channel's gain: it reads this factor times the mass signal."""
    return mass_sensor(model).gain


def _sign_on_mass(element) -> float:
    """+1 when the mass is the element's top node (its force pushes the mass up), -1 when the bottom."""
    return 1.0 if element.between[0] == MASS else -1.0


def relative_elements(model) -> list:
    return [e for e in model.elements if set(e.between) == set(RELATIVE)]


def ground_elements(model) -> list:
    return [e for e in model.elements if set(e.between) == set(ABSOLUTE)]


def stack_of(model):
    """The ``DiskStack`` of the model's disk-stack element (a RigModel or a static test's state), or None."""
    stacks = [e for e in model.elements if e.TYPE == "disk_stack"]
    return stacks[0].stack if stacks else None


def elastic_elements(model) -> list:
    """The elastic elements between the mass and the base (stack, spring, nonlinear terms, contacts)."""
    return [e for e in relative_elements(model) if e.ROLE in ELASTIC_ROLES]


# ------------------------------------------------------------------ forces
TABLE_POINTS = 2049  # a stack's loading path tabulated on this many compressions ...
TABLE_TOLERANCE = 1e-12  # ... interpolated (cubic Hermite, exact slopes) where that is this close (of the local |F|)
_TABLES = OrderedDict()  # element -> _LoadingPathTable
MAX_TABLES = 32
# where in each interval the interpolant is checked: the midpoint, where a cubic Hermite's error in F
# peaks, and 1/2 -+ 1/(2 sqrt 3), where its error in the slope peaks (that error vanishes at the midpoint)
CHECK_POINTS = (0.5 - 0.5 / math.sqrt(3.0), 0.5, 0.5 + 0.5 / math.sqrt(3.0))


class _LoadingPathTable:
    """A disk stack's loading-path force on a grid of compressions, with its exact stiffness, as a
    cubic Hermite interpolant: the node solve runs once per grid point instead of once per sample
    and evaluation (the equation error evaluates the same stack thousands of times).  Every grid
    interval is checked at its midpoint against the exact law; an interval where the interpolant
    is off by more than TABLE_TOLERANCE of the largest force (a snap of the node, a seat) is
    evaluated exactly."""

    def __init__(self, element, lo: float, hi: float):
        self.element = element
        self.lo, self.hi = float(lo), float(hi)
        x = np.linspace(self.lo, self.hi, TABLE_POINTS)
        F, K = element.loading_path_force(x, True)
        self.x, self.F, self.K = x, np.asarray(F, dtype=float), np.asarray(K, dtype=float)
        self.h = float(x[1] - x[0])
        f_floor = 1e-3 * max(float(np.max(np.abs(self.F))), 1e-12)
        k_floor = 1e-12 * max(float(np.max(np.abs(self.K))), 1e-12)
        self.exact = np.zeros(x.size - 1, dtype=bool)
        for share in CHECK_POINTS:
            probe = x[:-1] + share * self.h
            Fm, Km = element.loading_path_force(probe, True)
            Fi, Ki = self._interpolate(probe)
            self.exact |= (np.abs(Fi - Fm) > TABLE_TOLERANCE * np.maximum(np.abs(Fm), f_floor)) | ~np.isfinite(Fi) \
                | (np.abs(Ki - Km) > 1e4 * TABLE_TOLERANCE * np.maximum(np.abs(Km), k_floor))

    def covers(self, D) -> bool:
        return bool(D.size == 0 or (np.min(D) >= self.lo and np.max(D) <= self.hi))

    def _interpolate(self, D):
        i = np.clip(((D - self.lo) / self.h).astype(int), 0, self.x.size - 2)
        t = (D - self.x[i]) / self.h
        t2, t3 = t * t, t * t * t
        F0, F1, K0, K1, h = self.F[i], self.F[i + 1], self.K[i], self.K[i + 1], self.h
        F = (2 * t3 - 3 * t2 + 1) * F0 + (t3 - 2 * t2 + t) * h * K0 + (-2 * t3 + 3 * t2) * F1 + (t3 - t2) * h * K1
        K = ((6 * t2 - 6 * t) * F0 + (-6 * t2 + 6 * t) * F1) / h + (3 * t2 - 4 * t + 1) * K0 + (3 * t2 - 2 * t) * K1
        return F, K

    def __call__(self, D, with_stiffness: bool):
        flat = D.reshape(-1)
        F, K = self._interpolate(flat)
        i = np.clip(((flat - self.lo) / self.h).astype(int), 0, self.x.size - 2)
        bad = self.exact[i]
        if np.any(bad):
            Fe, Ke = self.element.loading_path_force(flat[bad], True)
            F[bad], K[bad] = Fe, Ke
        F, K = F.reshape(D.shape), K.reshape(D.shape)
        return (F, K) if with_stiffness else F


def stack_loading_path_force(element, D, with_stiffness: bool = False):
    """``element.loading_path_force(D, with_stiffness)`` through its table (_LoadingPathTable), built
    over the compressions asked for and widened when a later call reaches outside."""
    D = np.asarray(D, dtype=float)
    if D.size < 64 or not np.all(np.isfinite(D)):
        return element.loading_path_force(D, with_stiffness)
    table = _TABLES.get(element)
    if table is None or not table.covers(D):
        lo, hi = float(np.min(D)), float(np.max(D))
        if table is not None:
            lo, hi = min(lo, table.lo), max(hi, table.hi)
        width = max(hi - lo, 1e-5)
        table = _LoadingPathTable(element, lo - 0.25 * width, hi + 0.25 * width)
        _TABLES[element] = table
        while len(_TABLES) > MAX_TABLES:
            _TABLES.popitem(last=False)
    else:
        _TABLES.move_to_end(element)
    return table(D, with_stiffness)


def element_elastic_force(element, D, with_stiffness: bool = False):
    """An elastic element's force (N) at its compressions D (m), compression positive, and its
    stiffness dF/dD (N/m): a disk stack on its loading path (``loading_path_force``: the disks'
    own force, tension negative, no lift-off; through its table, stack_loading_path_force), any
    other element by its law on arrays."""
    D = np.asarray(D, dtype=float)
    if element.TYPE == "disk_stack":
        return stack_loading_path_force(element, D, with_stiffness)
    zero = np.zeros(D.shape)
    F = element.force(ARRAY, element.values, D, zero)
    if not with_stiffness:
        return F
    return F, np.asarray(element.partials(element.values, D, zero)["D"], dtype=float)


def _springs(model, D, with_stiffness: bool):
    """({name: force (N, compression positive)}, force on the mass (N), stiffness (N/m) or None)."""
    forces = {}
    F = np.zeros(D.shape)
    K = np.zeros(D.shape) if with_stiffness else None
    for e in elastic_elements(model):
        s = _sign_on_mass(e)  # an element joined upside down sees -D
        if with_stiffness:
            f, k = element_elastic_force(e, s * D, True)
            K = K + k
        else:
            f = element_elastic_force(e, s * D)
        forces[e.name] = f
        F = F + s * f
    return forces, F, K


def spring_force_n(model, D_m, with_stiffness: bool = False):
    """Elastic force on the mass (N, upward) at compressions D (m), vectorised; ``with_stiffness``:
    also its stiffness dF/dD (N/m)."""
    _, F, K = _springs(model, np.asarray(D_m, dtype=float), with_stiffness)
    return (F, K) if with_stiffness else F


def damping_force_n(model, D_m, Ddot_m_s, spring_forces: dict, mass_velocity_m_s=None):
    """Force of every dissipative element on the mass (N, upward), vectorised: those between the
    mass and the base on (D, dD/dt) (edge friction on the force of its ``spring``,
    ``spring_forces`` by element name), those to the ground on the mass velocity (needed
    then: ``mass_velocity_m_s``)."""
    D = np.asarray(D_m, dtype=float)
    Dd = np.asarray(Ddot_m_s, dtype=float)
    F = np.zeros(np.broadcast(D, Dd).shape)
    for e in relative_elements(model):
        if e.ROLE in ELASTIC_ROLES:
            continue
        s = _sign_on_mass(e)
        ref = spring_forces[e.options["spring"]] if e.REFERENCE else None
        F = F + s * e.force(ARRAY, e.values, s * D, s * Dd, None, ref)
    ground = ground_elements(model)
    if ground:
        if mass_velocity_m_s is None:
            raise ValueError(f"model {model.name!r}: damping to the ground needs the mass velocity")
        v = np.asarray(mass_velocity_m_s, dtype=float)
        for e in ground:  # D = -x (unused by these laws), dD/dt = -v
            s = _sign_on_mass(e)
            F = F + s * e.force(ARRAY, e.values, np.zeros(v.shape), -s * v)
    return F


def restoring_force_n(model, D_m, Ddot_m_s, mass_velocity_m_s=None, with_stiffness: bool = False):
    """Every element's force on the mass (N, upward; gravity excluded) at compressions D (m),
    rates dD/dt (m/s) and mass velocities (m/s, for elements to the ground), vectorised;
    ``with_stiffness``: also the elastic stiffness dF/dD (N/m), the springs evaluated once."""
    D = np.asarray(D_m, dtype=float)
    springs, F, K = _springs(model, D, with_stiffness)
    F = F + damping_force_n(model, D, Ddot_m_s, springs, mass_velocity_m_s)
    return (F, K) if with_stiffness else F


# ------------------------------------------------------------------ statics
_STATIC_MEMO: dict = {}


def static_deflection_m(model) -> float:
    """Compression (m) at the static equilibrium under m g: the lowest stable one (the one a
    slowly loaded rig reaches first).  One elastic element with an exact solver (a disk stack:
    ``DiskStack.stable_equilibria_for_load``; a linear spring) gives it; several springs (a
    linear spring with nonlinear terms) Newton from the linear answer on a rising branch;
    anything else ``params.statics.group_static_deflections``.  ValueError when none exists."""
    load = model.mass_kg * model.gravity_m_s2
    springs = tuple(elastic_elements(model))
    key = (springs, load)
    found = _STATIC_MEMO.get(key)
    if found is not None:
        return found
    if not springs:
        raise ValueError(f"model {model.name!r}: no spring carries the mass")
    D = None
    if len(springs) == 1 and springs[0].between[0] == MASS:
        exact = springs[0].static_deflections(load)
        if exact is not None:
            if not exact:
                raise ValueError(f"model {model.name!r}: {springs[0].name!r} has no stable equilibrium under "
                                 f"{load:.4g} N")
            D = float(exact[0])
    if D is None and all(e.TYPE in ("linear_spring", "polynomial_spring") and e.between[0] == MASS for e in springs):
        D = _polynomial_equilibrium(model, springs, load)
    if D is None:
        D = float(group_static_deflections(list(springs), load, f"model {model.name!r}")[0])
    if len(_STATIC_MEMO) > 256:
        _STATIC_MEMO.clear()
    _STATIC_MEMO[key] = D
    return D


def _polynomial_equilibrium(model, springs, load: float) -> float:
    """Newton on sum F(D) = load from the linear springs' answer (a rising branch)."""
    k_lin = sum(e.value("stiffness_n_per_m") for e in springs)
    if not k_lin > 0:
        raise ValueError(f"model {model.name!r}: the springs have no positive linear stiffness to carry {load:.4g} N")
    D = load / k_lin - sum(e.p.get("preload_compression_m", 0.0) for e in springs)
    for _ in range(60):
        F, k = spring_force_n(model, np.array([D]), with_stiffness=True)
        if not k[0] > 0:
            raise ValueError(f"the polynomial spring has no stable equilibrium under {load:.4g} N")
        step = (F[0] - load) / k[0]
        D -= step
        if abs(step) < 1e-15 + 1e-12 * abs(D):
            return float(D)
    raise ValueError(f"the polynomial spring has no equilibrium under {load:.4g} N")


def tangent_stiffness_n_per_m(model, D_m: float) -> float:
    """dF/dD (N/m) of the elastic elements at compression D (m)."""
    return float(spring_force_n(model, np.array([D_m]), with_stiffness=True)[1][0])


def viscous_c_n_s_per_m(model) -> float:
    """Every viscous coefficient acting on the mass (N s/m), relative and to the ground."""
    return float(sum(e.value("c_n_s_per_m") for e in relative_elements(model) + ground_elements(model)
                     if e.TYPE == "viscous"))


def run_in_s(model, frequency_hz: float) -> float:
    """Five viscous time constants 2 m / c, within [1, 3] s, rounded up to whole periods."""
    c = viscous_c_n_s_per_m(model)
    tau = 2.0 * model.mass_kg / c if c > 0 else math.inf
    seconds = min(MAX_RUN_IN_S, max(MIN_RUN_IN_S, 5.0 * tau))
    return math.ceil(seconds * frequency_hz - 1e-9) / frequency_hz
