"""What every element of a rig declares: its parameters, its nodes, its force law.

A rig is a lumped network (NLvib's "M, D, K plus a list of nonlinear elements"; Krack &
Gross 2019, Sec. 2): bodies with masses, and elements between two nodes.  A node is a
body, ``"ground"`` (fixed) or the excitation node (the base of an isolator, the road
under a tyre, whose motion is prescribed).

Conventions (one for every element, every analysis):

* ``between = (top, bottom)``: the element joins node ``top`` (above) to node ``bottom``.
  Positions x are upward.  Its **compression** is D = offset + x_bottom - x_top (m; the
  offset is part of the element's own law, e.g. a tyre's static compression), its rate
  dD/dt = v_bottom - v_top (m/s).
* Its **force** F (N) is positive in compression: it pushes ``top`` up (+F) and
  ``bottom`` down (-F).  A dashpot resists compression: F = c dD/dt.  An element to
  ``ground`` under a body acts on the body's own motion (D = -x, dD/dt = -v).

The force law is written once for every scalar type: ``force(ops, p, D, Ddot, z, F_ref)``
with ``ops`` the math of the scalar type (:data:`FLOAT`, :data:`ARRAY` for numpy arrays
over the samples of a period, :data:`AUTODIFF` for Drake's AutoDiffXd) and ``p`` the
parameter values (SI, in :attr:`Element.PARAMETERS` order; from a Drake Context they may be
AutoDiffXd).  ``partials`` gives dF/dD, dF/dDdot (and dF/dz, dF/dF_ref) on arrays, for
harmonic balance's Jacobians and its Floquet analysis; a contract test checks them against
finite differences.

Internal states (``N_STATES``, Bouc-Wen's z): z' = ``state_rates(ops, p, D, Ddot, z)``;
they are continuous states of the Drake force system and extra unknowns of harmonic
balance.  ``REFERENCE``: an element whose law reads another element's force (DIN EN 16984
edge friction reads the disk stack's) names it in its option ``"spring"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from qzs_drake.checks import ParameterError, check_bounds


# ------------------------------------------------------------------ the math of a scalar type
@dataclass(frozen=True)
class Ops:
    """The functions a force law may call, for one scalar type."""

    tanh: object
    abs: object
    sqrt: object
    exp: object
    where: object  # where(condition, a, b)
    maximum: object
    name: str


def _scalar_where(condition, a, b):
    return a if condition else b


def _scalar_max(a, b):
    return a if a >= b else b


#: Python floats (the Drake float loop: math is ~5x faster than numpy on a scalar).
FLOAT = Ops(math.tanh, abs, math.sqrt, math.exp, _scalar_where, _scalar_max, "float")
#: numpy arrays (harmonic balance's samples, the calibration's records).
ARRAY = Ops(np.tanh, np.abs, np.sqrt, np.exp, np.where, np.maximum, "array")
#: Drake's AutoDiffXd scalars (``Linearize``); numpy's ufuncs call AutoDiffXd's own methods.
AUTODIFF = Ops(np.tanh, abs, np.sqrt, np.exp, _scalar_where, _scalar_max, "autodiff")


def ops_for(T) -> Ops:
    """The :class:`Ops` of a Drake scalar type (``float`` or ``AutoDiffXd``)."""
    return FLOAT if T is float else AUTODIFF


def value_of(x) -> float:
    """The float value of a float or an AutoDiffXd."""
    return x.value() if hasattr(x, "value") else float(x)


# ------------------------------------------------------------------ parameters
@dataclass(frozen=True)
class Parameter:
    """One parameter of an element.

    ``name``: the SI key (``c_n_s_per_m``); ``unit``: its SI unit; ``file_key`` and
    ``file_scale``: its key in a ``qzs-model/1`` document and the SI value per file unit
    (``c_n_s_per_mm``, 1e3); bounds (``low``/``high``, inclusive or not) in SI;
    ``default`` (None: required).  :meth:`check` is the one home of the bound checks.
    """

    name: str
    unit: str
    file_key: str = ""
    file_scale: float = 1.0
    low: float | None = None
    high: float | None = None
    low_inclusive: bool = True
    high_inclusive: bool = True
    default: float | None = None
    description: str = ""

    @property
    def key(self) -> str:
        return self.file_key or self.name

    def check(self, value, where: str) -> float:
        """``value`` (SI) as a float, or ParameterError naming ``where``, the key and the bound."""
        if isinstance(value, bool):
            raise ParameterError(f"{where}.{self.name}: must be a finite number, got {value!r}")
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"{where}.{self.name}: must be a finite number, got {value!r}") from None
        check_bounds(value, f"{where}.{self.name}", low=self.low, high=self.high,
                     low_inclusive=self.low_inclusive, high_inclusive=self.high_inclusive)
        return self.representable(value)

    def representable(self, value_si: float) -> float:
        """``value_si`` moved (by at most an ulp) to the nearest value a document can hold exactly in
        file units (f * file_scale == value): so model -> document -> model is exact."""
        if self.file_scale == 1.0:
            return float(value_si)
        return file_value(value_si, self.file_scale) * self.file_scale

    def from_file(self, obj: dict, where: str) -> float:
        """The SI value of this parameter in a document object (its file key, file units), checked
        in file units so the message shows the number the user wrote."""
        key = self.key
        if key not in obj:
            if self.default is None:
                raise ParameterError(f"{where}: missing required key {key!r} ({self.description or self.unit})")
            return float(self.default)
        raw = obj[key]
        if isinstance(raw, bool) or not isinstance(raw, (int, float)) or not math.isfinite(raw):
            raise ParameterError(f"{where}.{key}: must be a finite number, got {raw!r}")
        s = self.file_scale
        check_bounds(float(raw), f"{where}.{key}",
                     low=None if self.low is None else self.low / s, high=None if self.high is None else self.high / s,
                     low_inclusive=self.low_inclusive, high_inclusive=self.high_inclusive)
        return float(raw) * s

    def to_file(self, value_si: float) -> float:
        """The file value (file units) that reads back to exactly ``value_si``."""
        return file_value(value_si, self.file_scale)


def checked_values(parameters, values, where: str, what: str) -> tuple:
    """The SI values of ``parameters`` from ``values`` (by SI name; a missing one takes its default),
    each checked (:meth:`Parameter.check`); ParameterError naming an unknown or missing one."""
    values = dict(values or {})
    unknown = sorted(set(values) - {p.name for p in parameters})
    if unknown:
        raise ParameterError(f"{where}: unknown parameter(s) {unknown} of {what}; known: {[p.name for p in parameters]}")
    out = []
    for p in parameters:
        if p.name in values:
            out.append(p.check(values[p.name], where))
        elif p.default is not None:
            out.append(float(p.default))
        else:
            raise ParameterError(f"{where}: missing parameter {p.name!r} ({p.unit}) of {what}")
    return tuple(out)


@dataclass(frozen=True)
class OrbitVerdict:
    """What an element says about a periodic orbit of its compression: ``warnings``;
    ``fallback`` (harmonic balance is the wrong tool: use the time domain); ``converges_in_h``
    (False: too stiff or non-smooth here for the Fourier series to converge in H)."""

    warnings: tuple = ()
    fallback: bool = False
    converges_in_h: bool = True


NODE_GROUND = "ground"


def check_document_keys(obj: dict, where: str, keys, required_identity=("type", "name", "between")) -> None:
    """Refuse keys that are neither the identity keys, ``notes`` nor ``keys`` (naming them)."""
    allowed = set(required_identity) | {"notes"} | set(keys)
    unknown = sorted(set(obj) - allowed)
    if unknown:
        raise ParameterError(f"{where}: unknown key(s) {unknown}; allowed: {sorted(allowed)}")


# ------------------------------------------------------------------ the element
class Element:
    """Base class of every element (see the module docstring).

    Subclasses set the class attributes and write :meth:`force` and :meth:`partials`;
    anything else has a default.  Instances are immutable: ``with_values`` returns a new,
    checked one.
    """

    TYPE: ClassVar[str] = ""
    ROLE: ClassVar[str] = "spring"  # "spring" (elastic), "damper" (dissipative), "hysteresis", "contact"
    DESCRIPTION: ClassVar[str] = ""
    CITATION: ClassVar[str] = ""
    PARAMETERS: ClassVar[tuple] = ()
    OPTIONS: ClassVar[dict] = {}  # option name -> allowed values (first: default), or None: any text
    N_STATES: ClassVar[int] = 0
    STATE_NAMES: ClassVar[tuple] = ()
    REFERENCE: ClassVar[bool] = False  # its law reads the force of the element named by option "spring"
    #: the calibration effect that adds or refits this element, or None: prediction-only
    CALIBRATION: ClassVar[str | None] = None
    #: the time-domain drives it in the velocity dD/dt (dampers) -- purely informative
    LINEAR_IN_RATE: ClassVar[bool] = False

    #: keeps a branch in Drake abstract state (a disk stack with branches; per instance)
    has_branch_state = False

    def __init__(self, name: str, between, values: dict | None = None, options: dict | None = None,
                 where: str | None = None):
        where = where or f"element {name!r}"
        if not isinstance(name, str) or not name:
            raise ParameterError(f"{where}: name must be a non-empty text, got {name!r}")
        if isinstance(between, (str, bytes)) or not isinstance(between, (list, tuple)):
            raise ParameterError(f"{where}.between: two node names [top, bottom], got {between!r}")
        between = tuple(between)
        if len(between) != 2 or not all(isinstance(b, str) and b for b in between):
            raise ParameterError(f"{where}.between: two node names [top, bottom], got {list(between)!r}")
        if between[0] == between[1]:
            raise ParameterError(f"{where}.between: an element joins two different nodes, got {list(between)!r}")
        self.name = name
        self.between = between
        self.values = checked_values(self.parameters(), values, where, f"element type {self.TYPE!r}")
        self.options = self._check_options(dict(options or {}), where)
        self.check(where)

    # -------------------------------------------------------------- parameters
    def parameters(self) -> tuple:
        """The :class:`Parameter` list of this instance (a disk stack's depends on its disk count)."""
        return self.PARAMETERS

    def parameter_names(self) -> tuple:
        return tuple(p.name for p in self.parameters())

    @property
    def p(self) -> dict:
        """Parameter values by SI name."""
        return dict(zip(self.parameter_names(), self.values))

    def value(self, name: str) -> float:
        return self.values[self.parameter_names().index(name)]

    def _check_options(self, options: dict, where: str) -> dict:
        out = {}
        for key, allowed in self.OPTIONS.items():
            if allowed is None:
                if key in options and not isinstance(options[key], str):
                    raise ParameterError(f"{where}.{key}: expected a text, got {options[key]!r}")
                if key in options:
                    out[key] = options[key]
                continue
            value = options.get(key, allowed[0])
            if value not in allowed:
                raise ParameterError(f"{where}.{key}: must be one of {list(allowed)}, got {value!r}")
            out[key] = value
        unknown = sorted(set(options) - set(self.OPTIONS))
        if unknown:
            raise ParameterError(f"{where}: unknown option(s) {unknown} of element type {self.TYPE!r}")
        return out

    def check(self, where: str) -> None:
        """Checks across parameters (override)."""

    def with_values(self, **changes) -> "Element":
        """A new element with parameters replaced (SI, checked)."""
        values = self.p
        values.update(changes)
        return type(self)(self.name, self.between, values, self.options)

    def with_vector(self, vector) -> "Element":
        """A new element from a parameter vector (SI, in ``parameter_names`` order)."""
        return self.with_values(**dict(zip(self.parameter_names(), (float(v) for v in vector))))

    def renamed(self, name: str | None = None, between=None) -> "Element":
        return type(self)(name or self.name, between or self.between, self.p, self.options)

    # -------------------------------------------------------------- document
    @classmethod
    def from_document(cls, obj: dict, where: str) -> "Element":
        """From its ``qzs-model/1`` object: ``type``, ``name``, ``between`` and the parameters in
        file units (``Parameter.file_key``), options as texts."""
        keys = [p.key for p in cls.PARAMETERS] + list(cls.OPTIONS)
        check_document_keys(obj, where, keys)
        values = {p.name: p.from_file(obj, where) for p in cls.PARAMETERS if p.key in obj or p.default is not None}
        options = {k: obj[k] for k in cls.OPTIONS if k in obj}
        return cls(obj["name"], obj["between"], values, options, where=where)

    def to_document(self) -> dict:
        """Its ``qzs-model/1`` object (file units)."""
        doc = {"type": self.TYPE, "name": self.name, "between": list(self.between)}
        for p, v in zip(self.parameters(), self.values):
            doc[p.key] = p.to_file(v)
        doc.update(self.options)
        return doc

    def __eq__(self, other):
        return (type(other) is type(self) and other.name == self.name and other.between == self.between
                and other.values == self.values and other.options == self.options)

    def __hash__(self):
        return hash((type(self).__name__, self.name, self.between, self.values))

    def __repr__(self):
        inner = ", ".join(f"{k}={v:.6g}" for k, v in self.p.items())
        return f"{type(self).__name__}({self.name!r}, {list(self.between)}, {inner})"

    # -------------------------------------------------------------- the law
    def force(self, ops: Ops, p, D, Ddot, z=None, F_ref=None):
        """Force (N, compression positive) at compression D (m) and rate Ddot (m/s)."""
        raise NotImplementedError

    def partials(self, p, D, Ddot, z=None, F_ref=None) -> dict:
        """{"D": dF/dD, "Ddot": dF/dDdot[, "z": (N, n_states) dF/dz][, "F_ref": dF/dF_ref]} on arrays."""
        raise NotImplementedError

    def force_and_partials(self, D, Ddot, z=None, F_ref=None, p=None):
        """(F, partials) on arrays with this element's own parameters (or ``p``)."""
        p = self.values if p is None else p
        return self.force(ARRAY, p, D, Ddot, z, F_ref), self.partials(p, D, Ddot, z, F_ref)

    # internal states
    def state_rates(self, ops: Ops, p, D, Ddot, z):
        """z' (a sequence of N_STATES values) for elements with internal states."""
        raise NotImplementedError

    def state_partials(self, p, D, Ddot, z) -> dict:
        """{"D": (N, s), "Ddot": (N, s), "z": (N, s, s)} of z' on arrays."""
        raise NotImplementedError

    def initial_states(self, D_static: float) -> tuple:
        """Internal states at the static equilibrium reached by loading from rest to D_static."""
        return ()

    # statics
    def quasi_static_force(self, D, direction: int = 1):
        """Force along a quasi-static path (arrays; ``direction`` +1 loading, -1 unloading): the
        elastic law for springs, the sliding value for friction, 0 for rate laws."""
        D = np.asarray(D, dtype=float)
        return np.zeros(D.shape)

    def rest_force(self, D):
        """Force at rest (arrays), for the static equilibrium: the elastic law for springs; friction and
        hysteresis relaxed (a rig loaded and shaken settles with them unstressed: 0 for friction, the
        elastic part for hysteresis)."""
        return self.quasi_static_force(D, 1) if self.ROLE in ("spring", "contact") else np.zeros(np.shape(D))

    def static_deflections(self, load_n: float):
        """Every stable static compression (m, smallest first) under ``load_n`` when this element
        carries it alone, or None (no exact solver: the statics solve numerically)."""
        return None

    # validity
    def range_warnings(self, D) -> list:
        """Warnings for a record of compressions D (m) outside the law's valid range."""
        return []

    def orbit_verdict(self, D, Ddot) -> OrbitVerdict:
        """What this element says about a periodic orbit (harmonic balance's check)."""
        return OrbitVerdict(tuple(self.range_warnings(D)))

    # describing the element
    def summary(self) -> str:
        return f"{self.TYPE} {self.name!r} between {self.between[0]} and {self.between[1]}"


def _tidy(value: float):
    """A file value without float noise from the unit conversion (12 significant digits) when that
    still reads back to the same SI value; else the exact quotient."""
    if value == 0.0:
        return 0.0
    return float(f"{value:.12g}")


def file_value(value_si: float, scale: float) -> float:
    """The file value f of an SI value x with f * scale == x exactly (the round trip SI -> file -> SI
    is exact), written with the fewest digits that do that."""
    x = float(value_si)
    f = x / scale
    for digits in (12, 15, 17):
        candidate = float(f"{f:.{digits}g}")
        if candidate * scale == x:
            return candidate
    for candidate in (f, np.nextafter(f, np.inf), np.nextafter(f, -np.inf)):
        if float(candidate) * scale == x:
            return float(candidate)
    return f


# ------------------------------------------------------------------ sensors
class SensorTerm:
    """A term of a sensor's reading of a signal u: y = term(u).  Subclasses: gain, delay.

    ``frequency_factor(omega)``: its complex factor at omega (rad/s) on a harmonic;
    ``apply(t, u)``: on a sampled record (arrays), where it can."""

    TYPE: ClassVar[str] = ""
    DESCRIPTION: ClassVar[str] = ""
    PARAMETERS: ClassVar[tuple] = ()
    CALIBRATION: ClassVar[str | None] = None

    def __init__(self, values: dict | None = None, where: str = "sensor term"):
        self.values = checked_values(self.PARAMETERS, values, where, f"sensor term {self.TYPE!r}")

    @property
    def p(self) -> dict:
        return dict(zip((q.name for q in self.PARAMETERS), self.values))

    def value(self, name):
        return self.p[name]

    @classmethod
    def from_document(cls, obj: dict, where: str) -> "SensorTerm":
        check_document_keys(obj, where, [p.key for p in cls.PARAMETERS], required_identity=("type",))
        return cls({p.name: p.from_file(obj, where) for p in cls.PARAMETERS if p.key in obj or p.default is not None},
                   where)

    def to_document(self) -> dict:
        doc = {"type": self.TYPE}
        for p, v in zip(self.PARAMETERS, self.values):
            doc[p.key] = p.to_file(v)
        return doc

    def with_values(self, **changes) -> "SensorTerm":
        values = self.p
        values.update(changes)
        return type(self)(values)

    def is_identity(self) -> bool:
        return False

    def frequency_factor(self, omega_rad_s):
        raise NotImplementedError

    def __eq__(self, other):
        return type(other) is type(self) and other.values == self.values

    def __hash__(self):
        return hash((self.TYPE, self.values))

    def __repr__(self):
        return f"{type(self).__name__}({', '.join(f'{k}={v:.6g}' for k, v in self.p.items())})"
