"""Plots of harmonic-balance frequency responses: stable branches solid, unstable dashed,
bifurcations marked, stepped-sine (or sweep) rows as points.

Inputs are the JSON-able structures of :mod:`qzs_drake.analyses.hbm.rows` (``branch_curves``,
``Bifurcation.as_dict``, rows), so the command line and notebooks draw the same figure.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.plotting.figures import new_axes

KIND_LABELS = {"first_harmonic": "first harmonic", "peak_to_peak": "peak-to-peak", "rms": "RMS"}
BIFURCATION_MARKERS = {"fold": ("o", "k"), "period_doubling": ("s", "C3"), "neimark_sacker": ("D", "C4"),
                       "period_tripling": ("^", "C5")}


def _runs(mask):
    """(start, stop) index runs of equal values, each run extended by one point so the pieces join."""
    mask = np.asarray(mask, bool)
    edges = np.flatnonzero(np.diff(mask.astype(int))) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [mask.size]])
    return [(s, min(e + 1, mask.size), bool(mask[s])) for s, e in zip(starts, stops)]


def plot_branches(curves, bifurcations=(), ax=None, kind: str = "first_harmonic", colours=None,
                  label_prefix: str = ""):
    """Draw each branch of ``curves`` (``branch_curves``: ``branch_id``, ``branch_kind``,
    ``frequency_hz``, ``transmissibility_db``, ``stable``): solid where stable, dashed where unstable;
    mark each bifurcation (``as_dict`` form) at its frequency on its branch.  Returns ``ax``."""
    if ax is None:
        _, ax = new_axes(figsize=(8, 5))
    for i, c in enumerate(curves):
        colour = (colours or {}).get(c["branch_id"], f"C{i % 10}")
        f = np.asarray(c["frequency_hz"])
        v = np.asarray(c["transmissibility_db"][kind])
        first = True
        for s, e, stable in _runs(c["stable"]):
            ax.plot(f[s:e], v[s:e], "-" if stable else "--", color=colour, lw=1.6 if stable else 1.0,
                    label=f"{label_prefix}branch {c['branch_id']} ({c['branch_kind']})" if first else None)
            first = False
    seen = set()
    for b in bifurcations:
        c = next((c for c in curves if c["branch_id"] == b["branch_id"]), None)
        if c is None:
            continue
        f = np.asarray(c["frequency_hz"])
        v = np.asarray(c["transmissibility_db"][kind])
        k = int(np.argmin(np.abs(f - b["frequency_hz"])))
        marker, colour = BIFURCATION_MARKERS.get(b["kind"], ("x", "k"))
        ax.plot([b["frequency_hz"]], [v[k]], marker, mfc="none", mec=colour, ms=8,
                label=None if b["kind"] in seen else b["kind"].replace("_", " "))
        seen.add(b["kind"])
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"transmissibility, {KIND_LABELS.get(kind, kind)} (dB)")
    ax.grid(True, alpha=0.3)
    return ax


def plot_rows(rows, ax, kind: str = "first_harmonic", label: str = "stepped sine", **style):
    """Sweep rows (stepped sine or HB) as points; open red circles where not periodic at f."""
    f = [r["frequency_hz"] for r in rows]
    v = [r["transmissibility_db"][kind] for r in rows]
    ax.plot(f, v, style.pop("marker", "x"), label=label, **style)
    return ax
