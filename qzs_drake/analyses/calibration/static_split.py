"""The static test's loading/unloading split: what friction leaves in a quasi-static loop.

Arrays only (no model): shared by the static fit (static_fit), the report and the evidence
text of the friction effects (effects/), so that none of them imports the other.
"""

from __future__ import annotations

import numpy as np


def hysteresis_split(deflection_m, force_n, loading) -> dict:
    """Loading minus unloading force at the deflections both branches cover.

    Returns the deflections (m), the split (N), the mean force (N) and the edge-friction
    factor each point implies under DIN EN 16984: F_load / F_unload = (1 + w)/(1 - w), so
    w = (F_load - F_unload) / (F_load + F_unload).
    """
    d = np.asarray(deflection_m, dtype=float)
    F = np.asarray(force_n, dtype=float)
    up = np.asarray(loading, dtype=bool)
    du, Fu = d[up], F[up]
    dd, Fd = d[~up], F[~up]
    if du.size < 2 or dd.size < 2:
        return {"deflection_m": np.array([]), "split_n": np.array([]), "w": np.array([]), "mean_n": np.array([])}
    order = np.argsort(dd)
    dd, Fd = dd[order], Fd[order]
    lo, hi = max(du.min(), dd.min()), min(du.max(), dd.max())
    sel = (du > lo) & (du < hi) & (Fu > 0.05 * np.max(F))
    x = du[sel]
    f_up = Fu[sel]
    f_down = np.interp(x, dd, Fd)
    return {"deflection_m": x, "split_n": f_up - f_down, "mean_n": 0.5 * (f_up + f_down),
            "w": (f_up - f_down) / (f_up + f_down)}
