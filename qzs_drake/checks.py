"""Value checks for every layer (bottom layer, beside :mod:`qzs_drake.errors`).

Systems and physics check their constructor arguments with :func:`check_bounds` and raise
:class:`ParameterError` without importing the parameter-file loaders
(``qzs_drake.params.loading`` re-exports both for the loaders' API).
"""

from __future__ import annotations

import math

from qzs_drake.errors import InputError


class ParameterError(InputError):
    """A parameter file or value that is not acceptable.  The message names the culprit."""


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
