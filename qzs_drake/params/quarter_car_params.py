"""Loader for quarter-car parameter files (schema ``qzs-quarter-car/1``).

Shipped sets (``qzs_drake/params/{traditional,dmax,paper}.json``) carry their derivation
and citations in the file.  Keys (units in every name):

    schema, name, description, citations, derivation, notes   (text)
    sprung_mass_kg, unsprung_mass_kg, gravity_m_s2
    tyre: {stiffness_n_per_mm, damping_n_s_per_m}
    motion_ratio              strut compression per unit wheel travel, dL/dz (see below)
    wheel_travel_limit_mm     usable wheel travel either side of static (seed 001: +/-80 mm)
    end_stops: {bump_clearance_mm, bump_rate_n_per_mm, bump_progressive_n_per_mm3,
                bump_usable_compression_mm, rebound_clearance_mm, rebound_rate_n_per_mm,
                rebound_progressive_n_per_mm3, rebound_usable_compression_mm, source}
                              optional progressive bump / rebound stops at the wheel
                              (qzs_drake.physics.end_stops); absent: no stops
    suspension: {"type": "linear", stiffness_n_per_mm, damping_n_s_per_mm, preload_n}
             or {"type": "oblique_spring", vertical_stiffness_n_per_mm, vertical_preload_n,
                 oblique_stiffness_n_per_mm, oblique_free_length_mm, half_span_mm,
                 n_oblique, damping_n_s_per_mm}
    linkage                   optional: a qzs-wishbone/1 linkage (a shipped name such as
                              "wishbone-seed001", or a path relative to this file): the strut
                              reaches the wheel through its exact motion ratio MR(z)
                              (qzs_drake.params.wishbone_params); motion_ratio must then be its
                              value at the linkage's design position (within 0.5 %)

Motion-ratio convention (one for both suspension types): ``motion_ratio`` = dL/dz, the
strut (link) compression per unit of wheel travel relative to the body.  Strut
compression = MR x wheel travel; wheel force = MR x strut force (virtual work); so wheel
rate = MR^2 x strut stiffness and wheel damping = MR^2 x strut damping (seed 001 Eq. 24,
c_t = c (dL/dz)^2).  Every stiffness, damping and preload in a file is a *strut* value,
as in seed 001's Tables 2-4.

With a ``linkage`` the ratio is a function of the wheel travel z from the linkage's design
position: strut compression s(z), MR(z) = ds/dz, wheel force MR(z) f(s) (virtual work), wheel
damping MR(z)^2 c.  The linkage's design position is the car's design ride height: a linear strut
is preloaded so that the car rests there; the QZS strut has its oblique springs horizontal there
(seed 001 Sec. 3: the QZS point at the design position) and the car rests where
MR(z) f(s(z)) = m_s g (the first stable root from full extension).  ``constant_motion_ratio=True``
(:func:`with_overrides`, ``load_model(..., constant_motion_ratio=True)``) gives the car with the
constant ``motion_ratio`` instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from qzs_drake.elements.end_stops import EndStops as EndStopsElement
from qzs_drake.elements.linkage_strut import LinkageStrut
from qzs_drake.elements.oblique_spring import ObliqueSpring
from qzs_drake.elements.registry import make_element
from qzs_drake.params.loading import (ParameterError, check_keys, check_schema, number, read_json, string,
                                      resolve_parameter_file, shipped_parameter_sets)
from qzs_drake.params.model import Body, Excitation, RigModel, Sensor
from qzs_drake.physics.end_stops import EndStops, StopSide
from qzs_drake.params.wishbone_params import WishboneLinkage, load_wishbone
from qzs_drake.physics.oblique_spring import NoEquilibriumError, ObliqueSpringMechanism

SCHEMA = "qzs-quarter-car/1"
SUSPENSION_TYPES = ("linear", "oblique_spring")
TEXT_KEYS = ("description", "citations", "derivation", "notes")
#: how far a file's motion_ratio may differ from its linkage's at design (relative)
LINKAGE_RATIO_TOLERANCE = 5e-3


@dataclass(frozen=True)
class LinearSuspensionSpec:
    """Traditional strut: linear spring + linear damper (strut values, SI)."""

    stiffness_n_per_m: float
    damping_n_s_per_m: float
    preload_n: float | None = None  # seed's P_v, for reference; the static state follows the load

    type: str = "linear"


@dataclass(frozen=True)
class ObliqueSuspensionSpec:
    """QZS strut: the oblique-spring mechanism + a linear damper along the strut."""

    mechanism: ObliqueSpringMechanism
    damping_n_s_per_m: float

    type: str = "oblique_spring"


@dataclass(frozen=True)
class QuarterCarParameters:
    """A quarter car: two masses, tyre, motion ratio and one suspension (SI inside)."""

    name: str
    sprung_mass_kg: float
    unsprung_mass_kg: float
    tyre_stiffness_n_per_m: float
    tyre_damping_n_s_per_m: float
    motion_ratio: float
    wheel_travel_limit_m: float
    suspension: object  # LinearSuspensionSpec | ObliqueSuspensionSpec
    gravity_m_s2: float = 9.81
    description: str = ""
    citations: tuple = ()
    derivation: tuple = ()
    source_path: str = ""
    extras: dict = field(default_factory=dict)
    end_stops: EndStops | None = None  # bump and rebound stops at the wheel; None: none modelled
    linkage: WishboneLinkage | None = None  # the strut's transmission MR(z); None: the constant motion_ratio

    @property
    def static_wheel_load_n(self) -> float:
        """Suspension force at the wheel in static equilibrium: m_s g (N)."""
        return self.sprung_mass_kg * self.gravity_m_s2

    @property
    def static_strut_load_n(self) -> float:
        """Strut force in static equilibrium: m_s g / MR (N) (seed 001 Table 3: K_pyld m g)."""
        return self.static_wheel_load_n / self.motion_ratio

    @property
    def is_qzs(self) -> bool:
        return self.suspension.type == "oblique_spring"


def _text(value, where):
    if isinstance(value, str):
        return (value,)
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return tuple(value)
    if isinstance(value, dict) and all(isinstance(v, str) for v in value.values()):
        return tuple(f"{k}: {v}" for k, v in value.items())
    raise ParameterError(f"{where}: expected text, a list of strings or an object of strings")


def parse_suspension(obj: dict, where: str, motion_ratio: float, wheel_travel_limit_m: float):
    if not isinstance(obj, dict) or "type" not in obj:
        raise ParameterError(f"{where}: expected an object with a 'type' of {SUSPENSION_TYPES}")
    kind = obj["type"]
    if kind == "linear":
        check_keys(obj, where, required=("type", "stiffness_n_per_mm", "damping_n_s_per_mm"),
                   optional=("preload_n", "notes"))
        return LinearSuspensionSpec(
            stiffness_n_per_m=number(obj, "stiffness_n_per_mm", where, low=0.0, high=1e4) * 1e3,
            damping_n_s_per_m=number(obj, "damping_n_s_per_mm", where, low=0.0, low_inclusive=True,
                                     high=1e3) * 1e3,
            preload_n=(number(obj, "preload_n", where, low=0.0, low_inclusive=True, high=1e7)
                       if "preload_n" in obj else None))
    if kind == "oblique_spring":
        check_keys(obj, where,
                   required=("type", "vertical_stiffness_n_per_mm", "vertical_preload_n",
                             "oblique_stiffness_n_per_mm", "oblique_free_length_mm", "half_span_mm",
                             "damping_n_s_per_mm"),
                   optional=("n_oblique", "notes"))
        L0 = number(obj, "oblique_free_length_mm", where, low=0.0, high=1e4)
        a = number(obj, "half_span_mm", where, low=0.0, high=1e4)
        if L0 <= a:
            raise ParameterError(
                f"{where}.oblique_free_length_mm: must exceed half_span_mm ({L0} <= {a}); otherwise the "
                "oblique springs are not compressed when horizontal and give no negative stiffness")
        n_obl = obj.get("n_oblique", 4)
        if isinstance(n_obl, bool) or not isinstance(n_obl, int) or not 1 <= n_obl <= 64:
            raise ParameterError(f"{where}.n_oblique: must be an integer in 1..64, got {n_obl!r}")
        mech = ObliqueSpringMechanism(
            vertical_stiffness_n_per_m=number(obj, "vertical_stiffness_n_per_mm", where, low=0.0, high=1e4) * 1e3,
            vertical_preload_n=number(obj, "vertical_preload_n", where, low=0.0, low_inclusive=True, high=1e7),
            oblique_stiffness_n_per_m=number(obj, "oblique_stiffness_n_per_mm", where, low=0.0, high=1e4) * 1e3,
            oblique_free_length_m=L0 * 1e-3, half_span_m=a * 1e-3, n_oblique=n_obl,
            stroke_limit_m=motion_ratio * wheel_travel_limit_m)
        damping = number(obj, "damping_n_s_per_mm", where, low=0.0, low_inclusive=True, high=1e3) * 1e3
        return ObliqueSuspensionSpec(mech, damping)
    raise ParameterError(f"{where}.type: must be one of {SUSPENSION_TYPES}, got {kind!r}")


STOP_KEYS = tuple(f"{side}_{k}" for side in ("bump", "rebound")
                  for k in ("clearance_mm", "rate_n_per_mm", "progressive_n_per_mm3", "usable_compression_mm"))


def parse_end_stops(obj: dict, where: str) -> EndStops:
    """The ``end_stops`` object (mm, N/mm, N/mm^3 at the wheel) -> EndStops (SI)."""
    check_keys(obj, where, required=STOP_KEYS, optional=("source", "notes"))
    sides = {}
    for side in ("bump", "rebound"):
        sides[side] = StopSide(
            clearance_m=number(obj, f"{side}_clearance_mm", where, low=0.0, high=1e4) * 1e-3,
            rate_n_per_m=number(obj, f"{side}_rate_n_per_mm", where, low=0.0, high=1e6) * 1e3,
            progressive_n_per_m3=number(obj, f"{side}_progressive_n_per_mm3", where, low=0.0,
                                        low_inclusive=True, high=1e6) * 1e9,
            usable_compression_m=number(obj, f"{side}_usable_compression_mm", where, low=0.0, high=1e4) * 1e-3)
    source = obj.get("source", "")
    if not isinstance(source, str):
        raise ParameterError(f"{where}.source: expected text, got {source!r}")
    return EndStops(sides["bump"], sides["rebound"], source)


def check_static_equilibrium(params: QuarterCarParameters, where: str = "") -> None:
    """Refuse a QZS geometry that has no stable static equilibrium under the load (with a linkage:
    MR(z) f(s(z)) = m_s g somewhere in the linkage's range)."""
    if not params.is_qzs:
        return
    if params.linkage is not None:
        try:
            _linkage_suspension(params)
        except ParameterError as exc:
            prefix = f"{where}: " if where else ""
            raise ParameterError(f"{prefix}suspension.vertical_preload_n: {exc} (sprung_mass_kg "
                                 f"{params.sprung_mass_kg:g}, linkage {params.linkage.name})") from None
        return
    try:
        params.suspension.mechanism.static_equilibrium(params.static_strut_load_n)
    except NoEquilibriumError as exc:
        prefix = f"{where}: " if where else ""
        raise ParameterError(
            f"{prefix}suspension.vertical_preload_n: {exc} (sprung_mass_kg {params.sprung_mass_kg:g}, "
            f"motion_ratio {params.motion_ratio:g}, wheel_travel_limit_mm "
            f"{params.wheel_travel_limit_m * 1e3:g})") from None


def _parse_linkage(data: dict, where: str, source_path: str, motion_ratio: float) -> WishboneLinkage:
    """The file's ``linkage`` (a shipped name or a path, relative to the file first), read and checked
    against its ``motion_ratio`` (the ratio at the linkage's design position)."""
    name = data["linkage"]
    if not isinstance(name, str) or not name.strip():
        raise ParameterError(f"{where}.linkage: expected the name or path of a qzs-wishbone/1 file, got {name!r}")
    try:
        link = load_wishbone(name, relative_to=source_path or None)
    except ParameterError as exc:
        raise ParameterError(f"{where}.linkage: {exc}") from None
    mr0 = link.design_motion_ratio
    if abs(mr0 - motion_ratio) > LINKAGE_RATIO_TOLERANCE * motion_ratio:
        raise ParameterError(f"{where}.motion_ratio: {motion_ratio:g} is not the linkage's motion ratio at its design "
                             f"position ({mr0:.6g}, linkage {name!r}); they must agree within "
                             f"{LINKAGE_RATIO_TOLERANCE * 100:g} %")
    return link


def parse_quarter_car(data: dict, where: str, source_path: str = "") -> QuarterCarParameters:
    """A parsed qzs-quarter-car/1 document -> QuarterCarParameters (``where`` starts every
    message; ``source_path``, the file, gives the schema check its lines).  What
    :func:`load_quarter_car_parameters` does after reading the file."""
    check_keys(data, where,
               required=("schema", "name", "sprung_mass_kg", "unsprung_mass_kg", "tyre", "motion_ratio",
                         "suspension"),
               optional=TEXT_KEYS + ("gravity_m_s2", "wheel_travel_limit_mm", "end_stops", "linkage"))
    if data["schema"] != SCHEMA:
        raise ParameterError(f"{where}: schema must be {SCHEMA!r}, got {data['schema']!r}")
    tyre = data["tyre"]
    if not isinstance(tyre, dict):
        raise ParameterError(f"{where}: tyre: expected an object, got {tyre!r}")
    check_keys(tyre, f"{where}: tyre", required=("stiffness_n_per_mm",), optional=("damping_n_s_per_m", "notes"))
    mr = number(data, "motion_ratio", where, low=0.0, high=3.0)
    travel = number(data, "wheel_travel_limit_mm", where, low=0.0, high=1e4, default=80.0) * 1e-3
    params = QuarterCarParameters(
        name=string(data, "name", where),
        sprung_mass_kg=number(data, "sprung_mass_kg", where, low=0.0, high=1e5),
        unsprung_mass_kg=number(data, "unsprung_mass_kg", where, low=0.0, high=1e5),
        tyre_stiffness_n_per_m=number(tyre, "stiffness_n_per_mm", f"{where}: tyre", low=0.0, high=1e5) * 1e3,
        tyre_damping_n_s_per_m=number(tyre, "damping_n_s_per_m", f"{where}: tyre", low=0.0,
                                      low_inclusive=True, high=1e6, default=0.0),
        motion_ratio=mr,
        wheel_travel_limit_m=travel,
        suspension=parse_suspension(data["suspension"], f"{where}: suspension", mr, travel),
        gravity_m_s2=number(data, "gravity_m_s2", where, low=0.0, high=100.0, default=9.81),
        description=" ".join(_text(data.get("description", ""), f"{where}: description")),
        citations=_text(data.get("citations", []), f"{where}: citations"),
        derivation=_text(data.get("derivation", []), f"{where}: derivation"),
        source_path=source_path,
        end_stops=parse_end_stops(data["end_stops"], f"{where}: end_stops") if "end_stops" in data else None,
        linkage=_parse_linkage(data, where, source_path, mr) if "linkage" in data else None,
    )
    check_static_equilibrium(params, where)
    check_schema(data, SCHEMA, where, source_path or None)  # after the checks above, whose messages come first
    return params


def load_quarter_car_parameters(name_or_path: str | Path, **overrides) -> QuarterCarParameters:
    """A shipped set by name ("traditional", "dmax", "paper") or any qzs-quarter-car/1 file.

    ``overrides`` (SI): see :func:`with_overrides`.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped set (:func:`shipped_quarter_car_sets`) or a JSON file.
    **overrides
        ``sprung_mass_kg``, ``unsprung_mass_kg``, ``tyre_stiffness_n_per_m``,
        ``tyre_damping_n_s_per_m``, ``motion_ratio``, ``damping_n_s_per_m``, ``name``.

    Returns
    -------
    QuarterCarParameters
        SI inside (strut values for the suspension; see the module docstring).

    Raises
    ------
    ParameterError
        Bad JSON, an unknown or missing key, a value out of its bound, a QZS strut with no
        stable equilibrium under the load, or a departure from
        ``qzs_drake/schemas/quarter-car.schema.json``: the message names file, line and key.

    Examples
    --------
    >>> car = load_quarter_car_parameters("dmax")
    >>> car.is_qzs, car.suspension.mechanism.n_oblique
    (True, 4)
    >>> bool(abs(car.static_wheel_load_n - car.sprung_mass_kg * car.gravity_m_s2) < 1e-12)
    True
    """
    path = resolve_parameter_file(name_or_path, SCHEMA)
    params = parse_quarter_car(read_json(path), str(path), str(path))
    return with_overrides(params, **overrides) if overrides else params


def shipped_quarter_car_sets() -> list[str]:
    """Names of the shipped qzs-quarter-car/1 sets.

    Examples
    --------
    >>> shipped_quarter_car_sets()
    ['dmax', 'paper', 'traditional']
    """
    return sorted(shipped_parameter_sets(SCHEMA))


def with_overrides(params: QuarterCarParameters, *, sprung_mass_kg: float | None = None,
                   unsprung_mass_kg: float | None = None, tyre_stiffness_n_per_m: float | None = None,
                   tyre_damping_n_s_per_m: float | None = None, motion_ratio: float | None = None,
                   damping_n_s_per_m: float | None = None, name: str | None = None,
                   constant_motion_ratio: bool | None = None) -> QuarterCarParameters:
    """A copy with numbers replaced (SI), each checked; a QZS set is re-checked for equilibrium.

    Parameters
    ----------
    params : QuarterCarParameters
    sprung_mass_kg, unsprung_mass_kg : float, optional
        Masses, kg (> 0).
    tyre_stiffness_n_per_m : float, optional
        N/m (> 0).
    tyre_damping_n_s_per_m : float, optional
        N s/m (>= 0).
    motion_ratio : float, optional
        dL/dz (> 0); a QZS strut's stroke limit follows it.
    damping_n_s_per_m : float, optional
        The strut's damping, N s/m (>= 0).
    name : str, optional
    constant_motion_ratio : bool, optional
        True: drop the file's ``linkage`` (the strut reaches the wheel through the constant
        ``motion_ratio``, the reduction of issue 15).  A ``motion_ratio`` override needs it when the
        set has a linkage (the linkage fixes the ratio).

    Returns
    -------
    QuarterCarParameters

    Raises
    ------
    ParameterError
        A value out of its range, or a QZS strut left with no stable equilibrium.

    Examples
    --------
    >>> car = with_overrides(load_quarter_car_parameters("traditional"), sprung_mass_kg=120.0)
    >>> car.sprung_mass_kg, car.name
    (120.0, 'traditional')
    >>> with_overrides(car, motion_ratio=-1.0)
    Traceback (most recent call last):
    ...
    qzs_drake.checks.ParameterError: motion_ratio: must be a finite number > 0, got -1.0
    """
    if constant_motion_ratio is not None and not isinstance(constant_motion_ratio, bool):
        raise ParameterError(f"constant_motion_ratio: must be True or False, got {constant_motion_ratio!r}")
    if constant_motion_ratio:
        params = replace(params, linkage=None)
    changes = {}
    for key, value, low_inclusive in (("sprung_mass_kg", sprung_mass_kg, False),
                                      ("unsprung_mass_kg", unsprung_mass_kg, False),
                                      ("tyre_stiffness_n_per_m", tyre_stiffness_n_per_m, False),
                                      ("tyre_damping_n_s_per_m", tyre_damping_n_s_per_m, True),
                                      ("motion_ratio", motion_ratio, False)):
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                or value < 0 or (value == 0 and not low_inclusive):
            raise ParameterError(f"{key}: must be a finite number {'>=' if low_inclusive else '>'} 0, got {value!r}")
        changes[key] = float(value)
    if "motion_ratio" in changes and params.linkage is not None:
        raise ParameterError(f"motion_ratio: {params.name!r} reaches the wheel through the linkage "
                             f"{params.linkage.name!r}, whose geometry fixes the ratio; give "
                             f"constant_motion_ratio=True "
                             f"to override it with a constant")
    suspension = params.suspension
    if "motion_ratio" in changes and params.is_qzs:
        suspension = replace(suspension, mechanism=replace(
            suspension.mechanism, stroke_limit_m=changes["motion_ratio"] * params.wheel_travel_limit_m))
    if damping_n_s_per_m is not None:
        if isinstance(damping_n_s_per_m, bool) or not isinstance(damping_n_s_per_m, (int, float)) \
                or not math.isfinite(damping_n_s_per_m) or damping_n_s_per_m < 0:
            raise ParameterError(f"damping_n_s_per_m: must be a finite number >= 0, got {damping_n_s_per_m!r}")
        suspension = replace(suspension, damping_n_s_per_m=float(damping_n_s_per_m))
    out = replace(params, suspension=suspension, **changes)
    if name is not None:
        out = replace(out, name=str(name))
    check_static_equilibrium(out)
    return out


# ------------------------------------------------------------------ the quarter car as a rig model
def _linkage_suspension(p: QuarterCarParameters):
    """The suspension spring through the linkage (``linkage_strut``) with its reference at the static
    equilibrium: (element, wheel travel of the linkage from design at rest)."""
    link = p.linkage
    tr = link.transmission
    between = ("sprung", "unsprung")
    if p.suspension.type == "linear":
        k = p.suspension.stiffness_n_per_m
        law = {"stiffness_n_per_m": k, "preload_compression_m": p.static_wheel_load_n / (tr.ratio(0.0) * k)}
        return LinkageStrut.from_transmission("suspension", between, "linear_spring", law, tr, 0.0, link.name), 0.0
    m = p.suspension.mechanism
    law = {"vertical_stiffness_n_per_m": m.vertical_stiffness_n_per_m, "vertical_preload_n": m.vertical_preload_n,
           "oblique_stiffness_n_per_m": m.oblique_stiffness_n_per_m, "oblique_free_length_m": m.oblique_free_length_m,
           "half_span_m": m.half_span_m, "n_oblique": float(m.n_oblique), "stroke_limit_m": m.stroke_limit_m,
           "motion_ratio": 1.0, "reference_compression_m": 0.0}
    trial = LinkageStrut.from_transmission("suspension", between, "oblique_spring", law, tr, 0.0, link.name)
    z_rest = trial.static_deflections(p.static_wheel_load_n)[0]  # lowered from full extension: the first root
    s_rest = float(trial.strut_compression(z_rest))
    if abs(s_rest) > m.stroke_limit_m:  # as the constant-ratio reduction (ObliqueSpringMechanism.static_equilibrium)
        raise ParameterError(f"no stable static equilibrium under a wheel load of {p.static_wheel_load_n:.1f} N "
                             f"within the stroke limit +/-{m.stroke_limit_m * 1e3:.1f} mm (the first is at a strut "
                             f"compression of {s_rest * 1e3:.1f} mm from the horizontal position, wheel travel "
                             f"{z_rest * 1e3:.1f} mm from design); vertical_preload_n = {m.vertical_preload_n:.1f} N "
                             f"is too far from the load")
    return trial.with_values(reference_travel_m=z_rest), z_rest


def quarter_car_model(params: QuarterCarParameters) -> RigModel:
    """The quarter car as a network (seed 001 Eq. 10): bodies ``sprung`` and ``unsprung``, the
    excitation node ``road``, and the elements

    * ``suspension`` between sprung and unsprung: the strut's spring at the wheel, through the
      motion ratio MR (``linear_spring`` of rate MR^2 K, or the ``oblique_spring`` mechanism with
      MR); with a ``linkage``, a ``linkage_strut`` (the strut's law through the linkage's MR(z));
      positions from the static equilibrium, so its compression there is the static one;
    * ``strut_damper``: the strut's damper at the wheel, MR^2 c (seed 001 Eq. 24); with a linkage
      a ``linkage_strut`` of law ``viscous``: MR(z)^2 c;
    * ``end_stops`` (when the file has them), at the wheel;
    * ``tyre`` between unsprung and road: unilateral, its static compression (m_s + m_u) g / k_t,
      the lift-off kink smoothed by 1e-3 of the static tyre load on arrays (harmonic balance).

    Sensors: ``road``, ``wheel`` and ``chassis`` displacements, ``chassis_accelerometer``;
    transmissibility wheel -> chassis displacement.  The hub-driven car of seed 001 Sec. 6 is
    ``model.with_prescribed_body("unsprung")``.
    """
    p = params
    mr = p.motion_ratio
    between = ("sprung", "unsprung")
    z_rest = 0.0
    if p.linkage is not None:
        suspension, z_rest = _linkage_suspension(p)
        damper = LinkageStrut.from_transmission("strut_damper", between, "viscous",
                                                {"c_n_s_per_m": p.suspension.damping_n_s_per_m},
                                                p.linkage.transmission, z_rest, p.linkage.name)
    elif p.suspension.type == "linear":
        k_wheel = mr * mr * p.suspension.stiffness_n_per_m
        suspension = make_element("linear_spring", "suspension", between, stiffness_n_per_m=k_wheel,
                                  preload_compression_m=p.static_wheel_load_n / k_wheel)
    else:
        mech = p.suspension.mechanism
        delta = mech.static_equilibrium(p.static_strut_load_n).compression_m
        suspension = ObliqueSpring.from_mechanism("suspension", between, mech, mr, delta)
    if p.linkage is None:
        damper = make_element("viscous", "strut_damper", between, c_n_s_per_m=mr * mr * p.suspension.damping_n_s_per_m)
    elements = [suspension, damper]
    if p.end_stops is not None:
        s = p.end_stops
        values = {}
        for side, stop in (("bump", s.bump), ("rebound", s.rebound)):
            values.update({f"{side}_clearance_m": stop.clearance_m, f"{side}_rate_n_per_m": stop.rate_n_per_m,
                           f"{side}_progressive_n_per_m3": stop.progressive_n_per_m3,
                           f"{side}_usable_compression_m": stop.usable_compression_m})
        elements.append(EndStopsElement("end_stops", between, values, {"source": s.source} if s.source else {}))
    tyre_load = (p.sprung_mass_kg + p.unsprung_mass_kg) * p.gravity_m_s2
    elements.append(make_element("tyre", "tyre", ("unsprung", "road"), stiffness_n_per_m=p.tyre_stiffness_n_per_m,
                                 damping_n_s_per_m=p.tyre_damping_n_s_per_m,
                                 preload_compression_m=tyre_load / p.tyre_stiffness_n_per_m,
                                 smoothing_n=1e-3 * tyre_load))
    sensors = (Sensor("road", "road", "displacement"), Sensor("wheel", "unsprung", "displacement"),
               Sensor("chassis", "sprung", "displacement"), Sensor("chassis_accelerometer", "sprung", "acceleration"))
    provenance = {"quarter_car": {"motion_ratio": mr, "wheel_travel_limit_mm": p.wheel_travel_limit_m * 1e3,
                                  "suspension_type": p.suspension.type,
                                  "strut_damping_n_s_per_mm": p.suspension.damping_n_s_per_m * 1e-3}}
    if p.linkage is not None:
        provenance["quarter_car"].update({"linkage": p.linkage.name, "rest_travel_from_design_mm": z_rest * 1e3,
                                          "motion_ratio_at_rest": float(suspension.motion_ratio(0.0))})
    return RigModel(p.name, (Body("sprung", p.sprung_mass_kg), Body("unsprung", p.unsprung_mass_kg)),
                    tuple(elements), Excitation("road"), sensors, ("wheel", "chassis"), p.gravity_m_s2,
                    p.description, tuple(p.citations) + tuple(p.derivation), provenance, p.source_path, SCHEMA)
