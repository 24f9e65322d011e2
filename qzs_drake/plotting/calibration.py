"""Calibration plots from a report (``report.json``, :mod:`qzs_drake.analyses.calibration`).

The calibration command writes its own PNG files (``analyses.calibration.report``); these
functions draw on the axes they are given, for notebooks and scripts, and return them.
"""

from __future__ import annotations

from qzs_drake.plotting.figures import new_axes


def plot_run_errors(report, ax=None):
    """Each run's transmissibility error (dB, model over measured) against its frequency:
    the declared model (before) and the calibrated one (after); zero is a perfect model.
    ``report``: the calibration report (a mapping).  Draws into ``ax`` (a new Figure without
    pyplot if None); returns the Axes."""
    if ax is None:
        _, ax = new_axes(figsize=(6.4, 4.0))
    runs = sorted(report.get("runs") or [], key=lambda r: r["frequency_hz"])
    f = [r["frequency_hz"] for r in runs]
    ax.plot(f, [r["error_before_db"] for r in runs], "s--", color="tab:red", label="declared model (before)")
    ax.plot(f, [r["error_after_db"] for r in runs], "^-", color="tab:blue", label="calibrated model (after)")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("transmissibility error, model / measured (dB)")
    ax.set_title(str(report.get("measurement", "")))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax
