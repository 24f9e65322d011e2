"""Writing a calibration's outputs: report.json, prediction CSVs, before/, PNG plots.

Atomic: everything is written into a hidden temporary folder next to OUT_DIR and renamed
into place at the end, so an error at any point leaves no OUT_DIR (or the previous one,
untouched).  An existing OUT_DIR is replaced only if it is itself a calibration output
(holds a report.json of format qzs-calibration-report/1); anything else is refused.

Numbers in the prediction files are written with ``VALUE_FORMAT`` and the report's errors
are computed from the values *as written* (``format_values`` / ``parse``), so anyone
recomputing the errors from the files gets the report's numbers to the last digit.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from qzs_drake.json_data import json_ready  # noqa: F401  (re-exported: the report's converter)
from qzs_drake.output_paths import check_replaceable_folder, replace_folder

REPORT_FORMAT = "qzs-calibration-report/1"
TIME_FORMAT = "{:.12g}"
VALUE_FORMAT = "{:.10g}"


def check_out_dir(out_dir, measurement_dir) -> Path:
    """Refuse, before anything is computed, an OUT_DIR that would overwrite data (an
    :class:`~qzs_drake.errors.InputError` naming it): the same check as the command line's
    ``--out`` (:func:`qzs_drake.output_paths.check_replaceable_folder`: no overlap with the
    measurement, not the current folder, a writable parent, and an existing folder only if it
    holds nothing but a calibration's files).  Returns it as a Path (not created)."""
    return check_replaceable_folder(out_dir, "calibrate", flag="out_dir", inputs=[measurement_dir],
                                    legacy_report_format=REPORT_FORMAT, legacy_patterns=CALIBRATION_OUTPUT_PATTERNS)


def format_values(values) -> list:
    return [VALUE_FORMAT.format(float(v)) for v in values]


def round_trip(values) -> np.ndarray:
    """The values as they will read back from a prediction file."""
    return np.array([float(s) for s in format_values(values)])


def prediction_csv(time_s, values, column: str) -> str:
    lines = [f"time_s,{column}"]
    lines += [f"{TIME_FORMAT.format(float(t))},{v}" for t, v in zip(time_s, format_values(values))]
    return "\n".join(lines) + "\n"


# What a calibration writes (relative to OUT_DIR); an older OUT_DIR without the manifest
# (qzs_drake.output_paths.MANIFEST) may hold only these, so that replacing it loses nothing else.
CALIBRATION_OUTPUT_PATTERNS = ("report.json", "model.json", "static.csv", "*.png", "*.csv", "*/*.csv",
                               "before/*", "before/*/*")


def static_csv(deflection_mm, force_n) -> str:
    """``deflection_mm,force_n`` at the measured points, in the measured order."""
    lines = ["deflection_mm,force_n"]
    lines += [f"{TIME_FORMAT.format(float(d))},{v}" for d, v in zip(deflection_mm, format_values(force_n))]
    return "\n".join(lines) + "\n"


def write_atomically(out_dir: Path, writer) -> Path:
    """Call ``writer(tmp_folder)`` and swap the folder in as ``out_dir``; on error remove it.

    Delegates to :func:`qzs_drake.output_paths.replace_folder`: an existing ``out_dir`` is
    replaced only if every file in it is a calibration's (its manifest, or for an older
    output a report of REPORT_FORMAT and only CALIBRATION_OUTPUT_PATTERNS files); anything
    else (a measurement, user files) is refused with an InputError naming it, before the
    swap, so nothing is lost.  Folders get the normal mode under the umask.
    """
    return replace_folder(out_dir, writer, "calibrate", flag="--out", legacy_report_format=REPORT_FORMAT,
                          legacy_patterns=CALIBRATION_OUTPUT_PATTERNS)




# ------------------------------------------------------------------ plots
def _subplots(nrows=1, ncols=1, figsize=(6.4, 4.0), squeeze=True):
    """A Figure and its axes without pyplot: no global backend switch, nothing left open
    (a notebook that calls calibrate keeps its own inline backend)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, squeeze=squeeze)


def _finish(fig, axes, path, dpi=110, grid_layout=False):
    """Grid on every axis, the layout, write the PNG.  ``grid_layout``: a grid of small panels gets
    fixed margins (tight_layout measures every label of every panel: seconds for a 12-run grid)."""
    for a in np.ravel(axes):
        a.grid(True, alpha=0.3)
    if grid_layout:
        rows, cols = np.shape(axes) if np.ndim(axes) == 2 else (1, np.size(axes))
        w, h = fig.get_size_inches()
        fig.subplots_adjust(left=0.75 / w, right=1.0 - 0.15 / w, bottom=0.55 / h, top=1.0 - 0.35 / h,
                            wspace=0.9 / (w / cols), hspace=1.05 / (h / rows))
    else:
        fig.tight_layout()
    fig.savefig(path, dpi=dpi)


def _plain_log_labels(ax):
    """Log-axis tick labels as plain text (the default's mathtext costs most of a spectrum grid's time)."""
    from matplotlib.ticker import LogFormatter

    ax.yaxis.set_major_formatter(LogFormatter(labelOnlyBase=True))


def plot_transmissibility(path, freqs, T_meas, T_before, T_after, quantity):
    fig, ax = _subplots(figsize=(6.4, 4.0))
    o = np.argsort(freqs)
    f = np.asarray(freqs)[o]
    ax.plot(f, 20 * np.log10(np.asarray(T_meas)[o]), "ko", label="measured")
    ax.plot(f, 20 * np.log10(np.asarray(T_before)[o]), "s--", color="tab:red", label="declared model (before)")
    ax.plot(f, 20 * np.log10(np.asarray(T_after)[o]), "^-", color="tab:blue", label="calibrated model (after)")
    ax.set_xlabel("excitation frequency (Hz)")
    ax.set_ylabel(f"first-harmonic transmissibility of {quantity} (dB)")
    ax.legend()
    _finish(fig, ax, path)


def plot_signatures(path, regression, describing, phase):
    """Residual signatures: held-out shares, Delta C_eq vs relative velocity, phase error vs f."""
    fig, axes = _subplots(1, 3, figsize=(13, 4.0))
    ax = axes[0]
    names = [r["candidate"] for r in regression]
    ax.barh(range(len(names)), [r["held_out_share"] for r in regression], color="tab:gray")
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels(names, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("share of held-out residual explained\n(linear signature regression, declared model)")
    ax.axvline(0.0, color="k", lw=0.5)
    ax = axes[1]
    v = np.array([r["relative_velocity_amplitude_m_s"] for r in describing]) * 1e3
    dc = np.array([r["c_eq_measured_n_s_per_m"] - r["c_eq_model_n_s_per_m"] for r in describing]) * 1e-3
    dk = np.array([r["k_eq_measured_n_per_m"] - r["k_eq_model_n_per_m"] for r in describing]) * 1e-3
    ax.plot(v, dc, "o", label="Delta C_eq (N s/mm)")
    ax.plot(v, dk / 100.0, "x", label="Delta K_eq / 100 (N/mm)")
    for r, vi, ci in zip(describing, v, dc):
        ax.annotate(f"{r['frequency_hz']:g} Hz", (vi, ci), fontsize=7)
    ax.set_xlabel("relative velocity amplitude (mm/s)")
    ax.set_ylabel("measured minus declared model")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.legend(fontsize=8)
    ax.set_title("describing functions", fontsize=9)
    ax = axes[2]
    f = np.asarray(phase["frequency_hz"])
    ax.plot(f, np.degrees(phase["phase_error_rad"]), "o", label="model minus measured")
    ff = np.linspace(0, f.max() * 1.05, 50)
    ax.plot(ff, np.degrees(2 * math.pi * ff * phase["fit"]["delay_s"] + phase["fit"]["intercept_rad"]), "-",
            label=f"line: delay {phase['fit']['delay_s'] * 1e3:.3g} ms (R^2 {phase['fit']['r2']:.2f})")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("first-harmonic phase error (deg)")
    ax.legend(fontsize=8)
    ax.set_title("cross-channel delay", fontsize=9)
    _finish(fig, axes, path)


def plot_restoring_force(path, surface_before, surface_after, files):
    """Masri-Caughey restoring-force surface: measured m a against (z, dz/dt), with models."""
    fig, axes = _subplots(1, 2, figsize=(12, 4.4))
    z, zd, measured, model_before = surface_before
    _, _, _, model_after = surface_after
    ax = axes[0]
    sc = None
    for i in range(z.shape[0]):
        sc = ax.scatter(z[i] * 1e3, measured[i], c=zd[i] * 1e3, s=3, cmap="coolwarm")
        ax.plot(z[i] * 1e3, model_after[i], "k-", lw=0.5)
    if sc is not None:
        fig.colorbar(sc, ax=ax, label="dz/dt (mm/s)")
    ax.set_xlabel("relative compression z = D - mean D (mm)")
    ax.set_ylabel("restoring force m a (N)")
    ax.set_title("measured (dots, colour = velocity) and calibrated model (lines)", fontsize=9)
    ax = axes[1]
    for i in range(z.shape[0]):
        ax.plot(zd[i] * 1e3, measured[i] - model_before[i], ".", ms=2, label=files[i])
    ax.set_xlabel("relative velocity dz/dt (mm/s)")
    ax.set_ylabel("residual force, measured - declared model (N)")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.legend(fontsize=6, markerscale=4, ncol=2)
    ax.set_title("residual against velocity: its shape names the damping law", fontsize=9)
    _finish(fig, axes, path)


def draw_static_loops(fit, ax_loops, ax_residual=None):
    """Static loops along the measured path: measured, declared (before) and calibrated
    (after) forces against deflection; and the residuals (model - measured) in measured order."""
    d = fit.deflection_m * 1e3
    ax_loops.plot(d, fit.force_n, "k.", ms=2, label="measured")
    before = fit.model_force_n(fit.baseline)
    after = fit.model_force_n()
    ax_loops.plot(d, before, "-", color="tab:red", lw=1, label="declared (before; zero fitted)")
    ax_loops.plot(d, after, "-", color="tab:blue", lw=1, label="calibrated (after)")
    ax_loops.set_xlabel("deflection (mm, rig zero)")
    ax_loops.set_ylabel("force (N)")
    ax_loops.legend(fontsize=7)
    if ax_residual is not None:
        i = np.arange(d.size)
        ax_residual.plot(i, before - fit.force_n, "-", color="tab:red", lw=1, label="before")
        ax_residual.plot(i, after - fit.force_n, "-", color="tab:blue", lw=1, label="after")
        ax_residual.axhline(0, color="k", lw=0.5)
        ax_residual.set_xlabel("point, in measured order")
        ax_residual.set_ylabel("model - measured (N)")
        ax_residual.legend(fontsize=8)


def plot_static(path, fit):
    fig, axes = _subplots(1, 2, figsize=(12, 4.2))
    draw_static_loops(fit, axes[0], axes[1])
    _finish(fig, axes, path)


def residual_spectrum(time_s, residual):
    """(frequencies Hz, amplitude spectrum) of a residual: Hann window, amplitude-corrected."""
    t = np.asarray(time_s, dtype=float)
    r = np.asarray(residual, dtype=float) - np.mean(residual)
    w = np.hanning(r.size)
    return np.fft.rfftfreq(r.size, d=float(np.median(np.diff(t)))), np.abs(np.fft.rfft(r * w)) * 2.0 / np.sum(w)


def draw_residual_spectrum(ax, time_s, residual, frequency_hz, mains_lines_hz=(), max_hz=None, title="",
                           before=None):
    """Amplitude spectrum (Hann window, amplitude-corrected) of a residual (black; ``before``: the
    declared model's residual too, red), with the forcing harmonics k f (grey dashed) and the mains
    lines treated as sensor noise (red dotted)."""
    fr, spec = residual_spectrum(time_s, residual)
    top = max_hz or min(fr[-1], 12.0 * frequency_hz, 1000.0)
    sel = fr <= top
    if before is not None:
        _, spec_b = residual_spectrum(time_s, before)
        ax.semilogy(fr[sel], np.maximum(spec_b[sel], 1e-12), "-", color="tab:red", lw=0.6, alpha=0.8,
                    label="before (declared model)")
    ax.semilogy(fr[sel], np.maximum(spec[sel], 1e-12), "-", color="k", lw=0.7,
                label="after (calibrated model)" if before is not None else None)
    _plain_log_labels(ax)
    k = np.arange(1, int(top / frequency_hz) + 1)
    for i, fk in enumerate(k * frequency_hz):
        ax.axvline(fk, color="0.6", ls="--", lw=0.6, label="forcing harmonics k f" if i == 0 else None)
    for i, fm in enumerate(x for x in mains_lines_hz if x <= top):
        ax.axvline(fm, color="tab:red", ls=":", lw=1.0, label="mains lines (sensor noise)" if i == 0 else None)
    ax.set_xlabel("frequency (Hz)", fontsize=7)
    ax.set_ylabel("residual amplitude", fontsize=7)
    ax.tick_params(labelsize=7)
    if title:
        ax.set_title(title, fontsize=8)


def plot_residual_spectra(path, runs, predictions_after, noise_rows, scale, predictions_before=None):
    """Per run, the amplitude spectrum of the residual (model - measured) after, and before when
    ``predictions_before`` are given (issue 17 point 7)."""
    n = len(runs)
    cols = min(3, n)
    rows = int(math.ceil(n / cols))
    fig, axes = _subplots(rows, cols, figsize=(4.2 * cols, 2.6 * rows), squeeze=False)
    for k, (run, pred, noise) in enumerate(zip(runs, predictions_after, noise_rows)):
        ax = axes[k // cols][k % cols]
        y = run.mass * scale
        before = None if predictions_before is None else np.asarray(predictions_before[k]) - y
        draw_residual_spectrum(ax, run.time_s, np.asarray(pred) - y, run.frequency_hz,
                               noise["mass"]["mains_lines_hz"], title=f"{run.file}: model - measured", before=before)
        if k == 0:
            ax.legend(fontsize=6)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].axis("off")
    _finish(fig, axes, path, dpi=100, grid_layout=n > 3)


def plot_waveforms(path, runs, before, after, scale, unit, targets=None):
    """Measured against before and after, last two periods of each run; ``targets``: the
    measured signals without their sensor part (mains, drift), drawn in grey when given."""
    n = len(runs)
    cols = min(3, n)
    rows = int(math.ceil(n / cols))
    fig, axes = _subplots(rows, cols, figsize=(4.2 * cols, 2.6 * rows), squeeze=False)
    for k, run in enumerate(runs):
        ax = axes[k // cols][k % cols]
        t = run.time_s
        T = 1.0 / run.frequency_hz
        sel = t >= t[-1] - 2.0 * T
        y = run.mass * scale
        b, a = before[k], after[k]
        if run.quantity == "displacement":
            y, b, a = y - y.mean(), b - b.mean(), a - a.mean()
        ax.plot(t[sel] - t[sel][0], y[sel], "k.", ms=2, label="measured")
        if targets is not None:
            c = targets[k] * scale
            c = c - c.mean() if run.quantity == "displacement" else c
            ax.plot(t[sel] - t[sel][0], c[sel], "-", color="0.6", lw=1.5, label="measured - mains - drift")
        ax.plot(t[sel] - t[sel][0], b[sel], "-", color="tab:red", lw=1, label="before")
        ax.plot(t[sel] - t[sel][0], a[sel], "-", color="tab:blue", lw=1, label="after")
        ax.set_title(f"{run.file} ({run.frequency_hz:g} Hz)", fontsize=8)
        ax.set_xlabel("time in the last two periods (s)", fontsize=7)
        ax.set_ylabel(unit, fontsize=7)
        ax.tick_params(labelsize=7)
        if k == 0:
            ax.legend(fontsize=7)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].axis("off")
    _finish(fig, axes, path, dpi=100, grid_layout=n > 3)
