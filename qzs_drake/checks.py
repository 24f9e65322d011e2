"""Value checks for every layer (bottom layer, beside :mod:`qzs_drake.errors`): the one home of them.

Systems and physics check their constructor arguments with :func:`check_bounds` and raise
:class:`ParameterError` without importing the parameter-file loaders
(``qzs_drake.params.loading`` re-exports both for the loaders' API).

The public entry points of the physics and analyses layers check their arguments here, at the
boundary only (the inner loops that Drake and the solvers run millions of times call the unchecked
laws, e.g. ``ConedDisk.law``):

* :func:`finite_number` -- one finite real number (not a string, a bool, NaN or inf), in bounds;
* :func:`finite_values` -- the same for a number or an array_like of them (a list is accepted
  where the law is vectorised), naming the first bad element as ``name[i]``;
* :func:`check_physical_range` -- values a law answers but no physical part reaches (or the model
  leaves out): refused (:class:`ParameterError`) or warned (:class:`RangeWarning`), naming the
  argument, the value and the bound;
* :func:`is_autodiff` -- Drake's AutoDiffXd (and arrays of it) pass unchecked: they come from the
  systems' own paths.

Every message names the argument, the value and the violated bound with its unit.
"""

from __future__ import annotations

import math
import numbers
import warnings

import numpy as np

from qzs_drake.errors import InputError


class ParameterError(InputError):
    """A parameter file or value that is not acceptable.  The message names the culprit."""


class RangeWarning(UserWarning):
    """A value the law accepts but outside the range the model describes (the message names the
    argument, the value and the bound)."""


def check_bounds(value: float, name: str, *, low=None, high=None, low_inclusive=False,
                 high_inclusive=True) -> float:
    """Raise ParameterError naming ``name`` and the violated bound; return value."""
    if value is None or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"{name}: must be a finite number, got {value!r}")
    if low is not None:
        bad = value < low if low_inclusive else value <= low
        if bad:
            raise ParameterError(f"{name}: must be {'>=' if low_inclusive else '>'} {low}, got {value!r}")
    if high is not None:
        bad = value > high if high_inclusive else value >= high
        if bad:
            raise ParameterError(f"{name}: must be {'<=' if high_inclusive else '<'} {high}, got {value!r}")
    return value


def is_autodiff(value) -> bool:
    """True for a Drake AutoDiffXd, or an object array of them (the systems' own values)."""
    if isinstance(value, np.ndarray):
        return value.dtype == object and value.size > 0 and _is_autodiff_scalar(value.flat[0])
    return _is_autodiff_scalar(value)


def _is_autodiff_scalar(value) -> bool:
    return hasattr(value, "derivatives") and hasattr(value, "value")


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def _describe(value) -> str:
    return f"{value!r} ({type(value).__name__})"


def _bounds_problem(v: float, low, high, low_inclusive, high_inclusive, unit) -> str | None:
    if low is not None and (v < low if low_inclusive else v <= low):
        return f"must be {'>=' if low_inclusive else '>'} {low:g}{_unit(unit)}, got {v:.6g}{_unit(unit)}"
    if high is not None and (v > high if high_inclusive else v >= high):
        return f"must be {'<=' if high_inclusive else '<'} {high:g}{_unit(unit)}, got {v:.6g}{_unit(unit)}"
    return None


def finite_number(value, name: str, *, low=None, high=None, low_inclusive=False, high_inclusive=True,
                  unit: str = "") -> float:
    """``value`` as a float: one finite real number within the bounds, else ParameterError naming
    ``name``, the value and the bound (``unit`` is how the value is shown).

    Strings, bools, None, complex numbers, NaN and inf are refused (a numpy scalar is a number).

    Examples
    --------
    >>> finite_number(7, "frequency_hz", low=0.0, unit="Hz")
    7.0
    >>> finite_number("7", "frequency_hz")
    Traceback (most recent call last):
    ...
    qzs_drake.checks.ParameterError: frequency_hz: must be a finite number, got '7' (str)
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
            value = value.item()
        else:
            raise ParameterError(f"{name}: must be a finite number, got {_describe(value)}")
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(f"{name}: must be a finite number, got {v!r}")
    problem = _bounds_problem(v, low, high, low_inclusive, high_inclusive, unit)
    if problem:
        raise ParameterError(f"{name}: {problem}")
    return v


def finite_values(value, name: str, *, low=None, high=None, low_inclusive=False, high_inclusive=True,
                  unit: str = ""):
    """A number -> float, an array_like of numbers (list, tuple, ndarray) -> float ndarray of its
    shape; every element finite and within the bounds, else ParameterError naming ``name`` (the
    first bad element as ``name[i]``), the value and the bound.

    Examples
    --------
    >>> finite_values([1e-4, 2e-4], "deflection_m").tolist()
    [0.0001, 0.0002]
    >>> finite_values([1.0, float("nan")], "frequency_hz")
    Traceback (most recent call last):
    ...
    qzs_drake.checks.ParameterError: frequency_hz[1]: must be a finite number, got nan
    """
    if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):
        return finite_number(value, name, low=low, high=high, low_inclusive=low_inclusive,
                             high_inclusive=high_inclusive, unit=unit)
    if isinstance(value, (str, bytes, bool, np.bool_)) or value is None or isinstance(value, dict):
        raise ParameterError(f"{name}: must be a finite number or an array of them, got {_describe(value)}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:  # ragged nesting
        raise ParameterError(f"{name}: must be a finite number or an array of them ({exc})") from None
    if arr.dtype.kind not in "iuf":
        bad = next((x for x in arr.reshape(-1)
                    if not isinstance(x, numbers.Real) or isinstance(x, (bool, np.bool_))), None)
        what = _describe(bad) if bad is not None else f"an array of {arr.dtype}"
        raise ParameterError(f"{name}: must be a finite number or an array of them, got {what}")
    arr = arr.astype(float)
    if arr.ndim == 0:
        return finite_number(arr.item(), name, low=low, high=high, low_inclusive=low_inclusive,
                             high_inclusive=high_inclusive, unit=unit)
    flat = arr.reshape(-1)
    finite = np.isfinite(flat)
    if not finite.all():
        i = int(np.flatnonzero(~finite)[0])
        raise ParameterError(f"{name}[{_index(arr, i)}]: must be a finite number, got {float(flat[i])!r}")
    if low is not None or high is not None:
        bad = np.zeros(flat.shape, dtype=bool)
        if low is not None:
            bad |= flat < low if low_inclusive else flat <= low
        if high is not None:
            bad |= flat > high if high_inclusive else flat >= high
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            problem = _bounds_problem(float(flat[i]), low, high, low_inclusive, high_inclusive, unit)
            raise ParameterError(f"{name}[{_index(arr, i)}]: {problem}")
    return arr


def _index(arr: np.ndarray, flat_index: int) -> str:
    return ", ".join(str(int(k)) for k in np.unravel_index(flat_index, arr.shape))


def check_physical_range(values, name: str, low: float, high: float, *, unit: str = "m", what: str = "",
                         action: str = "raise", hint: str = "", tolerance: float = 0.0, stacklevel: int = 3) -> bool:
    """Refuse (``action="raise"``: ParameterError) or warn (``"warn"``: RangeWarning) when a checked
    value (float or float ndarray, from :func:`finite_values`) lies outside [low, high] by more than
    ``tolerance``, naming ``name``, the first value outside, the bound and ``what`` the range is;
    ``hint`` is added to the message.  Lengths shown in mm and m when ``unit`` is "m".  Returns True when
    every value is within the range (False after a warning).

    Examples
    --------
    >>> check_physical_range(0.675, "deflection_m", -5.3e-3, 6.8e-3, what="the disk's geometric range")
    Traceback (most recent call last):
    ...
    qzs_drake.checks.ParameterError: deflection_m: 0.675 m (675 mm) is above the disk's geometric range -5.3 .. 6.8 mm
    """
    arr = np.asarray(values, dtype=float)
    outside = (arr < low - tolerance) | (arr > high + tolerance)
    if not outside.any():
        return True
    flat = arr.reshape(-1)
    i = int(np.flatnonzero(outside.reshape(-1))[0])
    where = name if arr.ndim == 0 else f"{name}[{_index(arr, i)}]"
    v = float(flat[i])
    if unit == "m":
        shown = f"{v:.6g} m ({v * 1e3:.6g} mm)"
        bound = f"{low * 1e3:.6g} .. {high * 1e3:.6g} mm"
    else:
        shown = f"{v:.6g}{_unit(unit)}"
        bound = f"{low:.6g} .. {high:.6g}{_unit(unit)}"
    side = "below" if v < low else "above"
    message = f"{where}: {shown} is {side} {what or 'the physical range'} {bound}"
    if hint:
        message += f"; {hint}"
    if action == "raise":
        raise ParameterError(message)
    warnings.warn(message, RangeWarning, stacklevel=stacklevel)
    return False
