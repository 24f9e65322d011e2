"""DIN EN 16983 (2016, ex DIN 2093:2006) dimensional tolerances of disc springs (mm).

The standard's tolerance tables, as reproduced by manufacturers that build to it (the
standard itself is not free; values checked against two independent copies:
vinscospring.com/support/tolerance and discspringsparts.com "General tolerances", both
citing DIN 2093 / EN 16983; DIN 2093:2006 clause 6):

* thickness t (clause 6.2):  0.2 <= t <= 0.6: +0.02/-0.06;  0.6 < t < 1.25: +0.03/-0.09;
  1.25 <= t <= 3.8: +0.04/-0.12;  3.8 < t <= 6.0: +0.05/-0.15;  6.0 < t <= 14: +/-0.10;
* free overall height l0 = h0 + t (clause 6.3), by thickness group: group 1 (t < 1.25):
  +0.10/-0.05;  group 2: 1.25 <= t <= 2.0: +0.15/-0.08;  2.0 < t <= 3.0: +0.20/-0.10;
  3.0 < t <= 6.0: +0.30/-0.15;  group 3 (6.0 < t <= 14): +/-0.30;
* outside diameter De: h12, inside diameter Di: H12 (clause 6.1, ISO 286-2 grade IT12):
  over 3-6: 0.12, 6-10: 0.15, 10-18: 0.18, 18-30: 0.21, 30-50: 0.25, 50-80: 0.30,
  80-120: 0.35, 120-180: 0.40, 180-250: 0.46, 250-315: 0.52, 315-400: 0.57, 400-500: 0.63;
  h12 is 0/-IT12 on De, H12 is +IT12/0 on Di.

The cone height is not toleranced itself: a disk is blanked from strip of thickness t and
formed to a free height l0, so t and l0 vary independently and h0 = l0 - t follows.  That
is why the study samples ``free_height_mm`` (see ``paths.py``), not ``cone_height_mm``.
Young's modulus is not in the standard: a study gives its spread explicitly.
"""

from __future__ import annotations

from qzs_drake.errors import InputError

STANDARD = "DIN EN 16983"
DIMENSIONS = ("thickness_mm", "free_height_mm", "outer_diameter_mm", "inner_diameter_mm")

# (upper bound of t inclusive?, upper bound, +dev, -dev)
_THICKNESS = ((0.2, 0.6, True, 0.02, 0.06), (0.6, 1.25, False, 0.03, 0.09), (1.25, 3.8, True, 0.04, 0.12),
              (3.8, 6.0, True, 0.05, 0.15), (6.0, 14.0, True, 0.10, 0.10))
_FREE_HEIGHT = ((0.2, 1.25, False, 0.10, 0.05), (1.25, 2.0, True, 0.15, 0.08), (2.0, 3.0, True, 0.20, 0.10),
                (3.0, 6.0, True, 0.30, 0.15), (6.0, 14.0, True, 0.30, 0.30))
_IT12 = ((3, 6, 0.12), (6, 10, 0.15), (10, 18, 0.18), (18, 30, 0.21), (30, 50, 0.25), (50, 80, 0.30),
         (80, 120, 0.35), (120, 180, 0.40), (180, 250, 0.46), (250, 315, 0.52), (315, 400, 0.57),
         (400, 500, 0.63))


def _by_thickness(table, t_mm, what):
    for i, (lo, hi, hi_inclusive, plus, minus) in enumerate(table):
        low_ok = t_mm >= lo if i == 0 else t_mm > lo or (t_mm == lo and not table[i - 1][2])
        high_ok = t_mm <= hi if hi_inclusive else t_mm < hi
        if low_ok and high_ok:
            return plus, -minus
    raise InputError(f"{STANDARD} {what}: thickness {t_mm:g} mm is outside the standard's 0.2-14 mm")


def _it12(d_mm, what):
    for lo, hi, it in _IT12:
        if lo < d_mm <= hi:
            return it
    raise InputError(f"{STANDARD} {what}: diameter {d_mm:g} mm is outside the table's 3-500 mm")


def deviation_mm(dimension: str, nominal_mm: float, thickness_mm: float) -> tuple[float, float]:
    """(upper, lower) permitted deviation (mm) of ``dimension`` of a disk of ``thickness_mm``.

    ``dimension``: one of ``DIMENSIONS``.  Lower is <= 0 <= upper.
    """
    if dimension == "thickness_mm":
        return _by_thickness(_THICKNESS, thickness_mm, "thickness")
    if dimension == "free_height_mm":
        return _by_thickness(_FREE_HEIGHT, thickness_mm, "free height")
    if dimension == "outer_diameter_mm":
        return 0.0, -_it12(nominal_mm, "outer diameter (h12)")
    if dimension == "inner_diameter_mm":
        return _it12(nominal_mm, "inner diameter (H12)"), 0.0
    raise InputError(f"{STANDARD} tolerances exist for {DIMENSIONS}, not {dimension!r}")


def tolerance_band_mm(dimension: str, nominal_mm: float, thickness_mm: float) -> tuple[float, float]:
    """(low, high) limits of ``dimension`` (mm): nominal plus the permitted deviations."""
    upper, lower = deviation_mm(dimension, nominal_mm, thickness_mm)
    return nominal_mm + lower, nominal_mm + upper
