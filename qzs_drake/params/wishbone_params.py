"""Loader for double-wishbone linkage files (schema ``qzs-wishbone/1``).

The shipped ``wishbone-seed001.json`` carries its derivation (every hardpoint is this
project's choice; seed 001 gives only Table 3's c, b, b' and K_pyld).  Keys (units in every
name; frame: x forward, y outboard, z up):

    schema, name, description, citations, derivation, notes     (text)
    hardpoints_mm: {hp1_lower_arm_pivot, hp2_upper_arm_pivot, hp3_lower_ball_joint,
                    hp4_upper_ball_joint, hp5_tie_rod_outer, hp6_tie_rod_inner,
                    strut_lower_mount, strut_upper_mount, wheel_centre}   each [x, y, z] mm
    lower_arm_axis, upper_arm_axis    the arms' revolute axes (any non-zero length)
    spin_axis                         the wheel's spin axis, outboard
    wheel_radius_mm
    travel_range_mm: [rebound < 0, bump > 0]   wheel travel from design the linkage is used over
    fit_degree                        optional (default 13): the strut transmission's polynomial

:func:`load_wishbone` returns a :class:`WishboneLinkage`: the exact solver
(``qzs_drake.physics.double_wishbone.DoubleWishbone``) and its fitted
``StrutTransmission`` (the form the ``linkage_strut`` element evaluates), with the file's name
and text.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from qzs_drake.params.loading import (ParameterError, check_keys, check_schema, number, read_json,
                                      resolve_parameter_file, shipped_parameter_sets, string)
from qzs_drake.physics.double_wishbone import DoubleWishbone, Hardpoints, LinkageError, StrutTransmission

SCHEMA = "qzs-wishbone/1"
POINT_KEYS = {"hp1_lower_arm_pivot": "lower_pivot", "hp2_upper_arm_pivot": "upper_pivot",
              "hp3_lower_ball_joint": "lower_ball", "hp4_upper_ball_joint": "upper_ball",
              "hp5_tie_rod_outer": "tie_rod_outer", "hp6_tie_rod_inner": "tie_rod_inner",
              "strut_lower_mount": "strut_lower", "strut_upper_mount": "strut_upper", "wheel_centre": "wheel_centre"}
AXIS_KEYS = {"lower_arm_axis": "lower_axis", "upper_arm_axis": "upper_axis", "spin_axis": "spin_axis"}
TEXT_KEYS = ("description", "citations", "derivation", "notes")
DEFAULT_FIT_DEGREE = 13
MAX_COORDINATE_MM = 1e4


@dataclass(frozen=True)
class WishboneLinkage:
    """A linkage file read: ``linkage`` (the exact solver), ``transmission`` (its fitted strut
    compression against wheel travel), ``name``, ``description``, ``source_path``."""

    name: str
    linkage: DoubleWishbone
    transmission: StrutTransmission
    description: str = ""
    source_path: str = ""

    @property
    def design_motion_ratio(self) -> float:
        return self.linkage.pose(0.0).motion_ratio


def _triple(obj, key: str, where: str, axis: bool = False):
    value = obj[key]
    if (not isinstance(value, list) or len(value) != 3
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
        raise ParameterError(f"{where}.{key}: expected [x, y, z] (three numbers{'' if axis else ', mm'}), "
                             f"got {value!r}")
    for v in value:
        if not abs(float(v)) <= MAX_COORDINATE_MM:
            raise ParameterError(f"{where}.{key}: coordinates must be finite and within +/-{MAX_COORDINATE_MM:g}"
                                 f"{'' if axis else ' mm'}, got {value!r}")
    if axis and not any(float(v) != 0.0 for v in value):
        raise ParameterError(f"{where}.{key}: an axis must have a non-zero length, got {value!r}")
    return [float(v) * (1.0 if axis else 1e-3) for v in value]


def parse_wishbone(data: dict, where: str, source_path: str = "") -> WishboneLinkage:
    """A parsed ``qzs-wishbone/1`` document -> :class:`WishboneLinkage` (``where`` starts every message).

    Raises
    ------
    ParameterError
        An unknown or missing key, a bad number, or a linkage that does not close or folds back
        inside its travel range (the message names the key or the travel).
    """
    check_keys(data, where, required=("schema", "name", "hardpoints_mm", "wheel_radius_mm", "travel_range_mm"),
               optional=TEXT_KEYS + tuple(AXIS_KEYS) + ("fit_degree",))
    if data["schema"] != SCHEMA:
        raise ParameterError(f"{where}: schema must be {SCHEMA!r}, got {data['schema']!r}")
    name = string(data, "name", where)
    points = data["hardpoints_mm"]
    check_keys(points, f"{where}: hardpoints_mm", required=tuple(POINT_KEYS))
    values = {POINT_KEYS[k]: _triple(points, k, f"{where}: hardpoints_mm") for k in POINT_KEYS}
    for key, field_name in AXIS_KEYS.items():
        if key in data:
            values[field_name] = _triple(data, key, where, axis=True)
    values["wheel_radius_m"] = number(data, "wheel_radius_mm", where, low=0.0, high=1e4) * 1e-3
    travel = data["travel_range_mm"]
    if (not isinstance(travel, list) or len(travel) != 2
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in travel)
            or not (-1e3 <= travel[0] < 0.0 < travel[1] <= 1e3)):
        raise ParameterError(f"{where}.travel_range_mm: expected [rebound, bump] mm with -1000 <= rebound < 0 < bump "
                             f"<= 1000, got {travel!r}")
    degree = data.get("fit_degree", DEFAULT_FIT_DEGREE)
    if isinstance(degree, bool) or not isinstance(degree, int) or not 3 <= degree <= 25:
        raise ParameterError(f"{where}.fit_degree: must be an integer in 3..25, got {degree!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ParameterError(f"{where}.description: expected a text, got {description!r}")
    try:
        linkage = DoubleWishbone(Hardpoints(**values), (travel[0] * 1e-3, travel[1] * 1e-3), name)
        transmission = linkage.strut_transmission(degree)
    except LinkageError as exc:
        raise ParameterError(f"{where}: hardpoints_mm: {exc}") from None
    check_schema(data, SCHEMA, where, source_path or None)  # after the checks above, whose messages come first
    return WishboneLinkage(name, linkage, transmission, description, source_path)


def shipped_wishbones() -> list[str]:
    """Names of the shipped ``qzs-wishbone/1`` files.

    Examples
    --------
    >>> shipped_wishbones()
    ['wishbone-seed001']
    """
    return sorted(shipped_parameter_sets(SCHEMA))


def resolve_wishbone_file(name_or_path, relative_to: str | Path | None = None) -> Path:
    """A shipped linkage's name or a path to a ``qzs-wishbone/1`` file (a relative path is tried
    next to ``relative_to``, the file that names it, first)."""
    if relative_to is not None and str(name_or_path) not in shipped_parameter_sets(SCHEMA):
        candidate = Path(relative_to).resolve().parent / str(name_or_path)
        if candidate.is_file():
            return candidate
    return resolve_parameter_file(name_or_path, SCHEMA)


def is_wishbone_file(name_or_path) -> bool:
    """True when ``name_or_path`` names a shipped linkage or a readable file of schema ``qzs-wishbone/1``."""
    if str(name_or_path) in shipped_parameter_sets(SCHEMA):
        return True
    path = Path(str(name_or_path))
    if not path.is_file():
        return False
    try:
        return read_json(path).get("schema") == SCHEMA
    except ParameterError:
        return False


@lru_cache(maxsize=32)
def _load(path: str, mtime_ns: int) -> WishboneLinkage:
    return parse_wishbone(read_json(path), path, path)


def load_wishbone(name_or_path, relative_to: str | Path | None = None) -> WishboneLinkage:
    """A shipped linkage (``"wishbone-seed001"``) or any ``qzs-wishbone/1`` file, solved and fitted.

    Examples
    --------
    >>> link = load_wishbone("wishbone-seed001")
    >>> round(link.design_motion_ratio * 1.34, 5)  # 1/K_pyld at design (seed 001 Table 3)
    1.0
    >>> round(link.linkage.hardpoints.lower_ball[1] * 1e3, 1)  # c = 305 mm
    305.0
    """
    path = resolve_wishbone_file(name_or_path, relative_to)
    try:
        mtime = path.stat().st_mtime_ns
    except OSError:
        raise ParameterError(f"{path}: no such linkage file") from None
    return _load(str(path), mtime)
