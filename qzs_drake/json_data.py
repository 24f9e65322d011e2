"""Plain JSON data from results: one converter for every document the package writes."""

from __future__ import annotations

import math

import numpy as np


def json_ready(obj):
    """``obj`` as plain JSON data: string keys, lists (from tuples and numpy arrays), Python
    floats, ints and bools (from numpy scalars); a non-finite float becomes None (JSON has
    no NaN or inf), so ``json.dumps(json_ready(x), allow_nan=False)`` never fails on a number.

    >>> json_ready({1: (np.float64(0.5), np.nan), "k": np.array([1, 2])})
    {'1': [0.5, None], 'k': [1, 2]}
    """
    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_ready(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj
