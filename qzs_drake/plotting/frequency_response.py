"""Frequency-response plots: transmissibility against frequency from a sweep document."""

from __future__ import annotations

from qzs_drake.plotting.figures import new_axes
from qzs_drake.plotting.marks import UNCLASSIFIED, warning_causes

KINDS = ("first_harmonic", "peak_to_peak", "rms")


def plot_sweep(doc: dict, ax=None):
    """Transmissibility (dB) against frequency: three definitions, up solid, down dashed;
    open red circles mark responses that were not periodic at the forcing period, black
    triangles the rows whose record left the model's valid range, the legend naming the causes
    (``"outside the model's range: stack on its seats, stack lift-off"``;
    :func:`qzs_drake.plotting.marks.warning_causes` of the rows' ``warnings``).
    ``doc``: the ``qzs-sweep/2`` document (``qzs_drake.apps.sweep.run``), or just ``{"rows": rows}``
    (no title then; ``SweepResult.plot``, ``SweepRows.plot``).  Draws into ``ax``
    (a new Figure without pyplot if None); returns the Axes."""
    fig = None
    if ax is None:
        fig, ax = new_axes(figsize=(8, 5))
    colours = {"first_harmonic": "C0", "peak_to_peak": "C1", "rms": "C2"}
    labels = {"first_harmonic": "first harmonic", "peak_to_peak": "peak-to-peak", "rms": "RMS"}
    flagged = warned = False
    out_label = _range_label([w for r in doc["rows"] for w in r.get("warnings") or []])
    for way, style in (("up", "-"), ("down", "--")):
        rows = sorted((r for r in doc["rows"] if r["direction"] == way), key=lambda r: r["frequency_hz"])
        if not rows:
            continue
        f = [r["frequency_hz"] for r in rows]
        for kind in KINDS:
            ax.plot(f, [r["transmissibility_db"][kind] for r in rows], style, marker="o", ms=3,
                    color=colours[kind], label=f"{labels[kind]} ({way})")
        bad = [r for r in rows if not r["periodic_at_forcing_period"]]
        if bad:
            ax.plot([r["frequency_hz"] for r in bad], [r["transmissibility_db"]["first_harmonic"] for r in bad],
                    "o", mfc="none", mec="red", ms=9, label=None if flagged else "not periodic at f")
            flagged = True
        out = [r for r in rows if r.get("warnings")]
        if out:
            ax.plot([r["frequency_hz"] for r in out], [r["transmissibility_db"]["first_harmonic"] for r in out],
                    "^", mfc="none", mec="k", ms=11, label=None if warned else out_label)
            warned = True
    ax.axhline(0.0, color="0.6", lw=0.8)
    if "model" in doc and "excitation" in doc:
        p, e = doc["model"], doc["excitation"]
        ax.set_title(f"{p['name']}: m {p['mass_kg']:g} kg, c {p['c_n_s_per_mm']:g} N s/mm, mu {p['mu']:g}, "
                     f"{e['amplitude_mm_pk_pk']:g} mm pk-pk" + ("" if doc.get("complete", True) else " (incomplete)"))
    elif not doc.get("complete", True):
        ax.set_title("incomplete sweep")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("transmissibility, base -> mass acceleration (dB)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if fig is not None:
        fig.tight_layout()
    return ax


def _range_label(warnings) -> str:
    """The legend label of the rows outside the model's range, naming the causes."""
    causes = [c for c in warning_causes(warnings) if c != UNCLASSIFIED]
    return UNCLASSIFIED + (f": {', '.join(causes)}" if causes else "")
