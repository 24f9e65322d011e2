"""Quarter-car plots: static curves, transmissibility, road and bump time histories.

Inputs are the comparison's results as data (``qzs_drake.analyses.quarter_car_comparison.run_comparison``,
``ComparisonResult.raw()``:
``raw[model]["static"]``, ``["sweep"][amplitude_mm]``, ``["road"][key]``, ``["bump"]``).
Each function draws into the axes it is given (new ones without pyplot if None) and
returns them; ``marks`` appends a text to a model's legend label (e.g. a warning mark).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from qzs_drake.plotting.figures import new_axes
from qzs_drake.plotting.marks import UNCLASSIFIED, mark_text, warning_causes

#: the legend mark of a curve whose model left its range for no cause :mod:`~qzs_drake.plotting.marks` names
WARNING_MARK = " [!] outside the model's range (see warnings)"


def warning_mark(result, key, subject) -> str:
    """The legend mark of a curve whose run left the model's range, naming the causes
    (``" [!] tyre lift-off"``; :mod:`qzs_drake.plotting.marks`): the ``marks`` of model ``key``'s
    row for ``subject`` (``"sweep 5 mm"``, ``"road iso_E_15mps"``, ``"bump"``); ``result``: a
    comparison result (``summaries[key]``, ``qzs_drake.analyses.quarter_car_comparison_result.ComparisonResult``)
    or its JSON document (``["models"][key]``); a row without ``marks`` is read from its warnings
    (those starting with the subject).  None, or no cause: no mark."""
    if result is None:
        return ""
    if subject.startswith("sweep at "):  # the warnings' spelling of a subject is the marks' too
        subject = "sweep " + subject[len("sweep at "):]
    summaries = getattr(result, "summaries", None)
    if summaries is not None:
        row = summaries[key].to_json_dict() if key in summaries else {}
    else:
        row = result["models"].get(key, {})
    if "marks" in row:
        causes = row["marks"].get(subject, [])
    else:
        prefix = subject.replace("sweep ", "sweep at ", 1) if subject.startswith("sweep ") else subject
        causes = warning_causes([w for w in row.get("warnings", []) if w.startswith(prefix)])
    if causes == [UNCLASSIFIED]:
        return WARNING_MARK
    return mark_text(causes)


def model_colours(models) -> dict:
    """One colour per model, in matplotlib's default cycle."""
    import matplotlib

    return dict(zip(models, matplotlib.rcParams["axes.prop_cycle"].by_key()["color"] * 4))


def plot_static_curves(models, raw, colours=None, axes=None):
    """Force and wheel rate against wheel travel from static; returns (ax_force, ax_rate)."""
    colours = colours or model_colours(models)
    fig = None
    if axes is None:
        fig, axes = new_axes(1, 2, figsize=(11, 4.2))
    ax1, ax2 = axes
    for key in models:
        st = raw[key]["static"]["static"]
        d = np.array(st["wheel_travel_m"]) * 1e3
        ax1.plot(d, np.array(st["wheel_force_n"]), color=colours[key], label=key)
        ax2.plot(d, np.array(st["wheel_rate_n_per_m"]) * 1e-3, color=colours[key], label=key)
    ax1.set(xlabel="wheel travel from static, compression + (mm)", ylabel="suspension force at the wheel (N)",
            title="static force-deflection")
    ax2.axhline(0.0, color="k", lw=0.6)
    ax2.set(xlabel="wheel travel from static, compression + (mm)", ylabel="wheel rate (N/mm)",
            title="tangent stiffness")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend()
    if fig is not None:
        fig.tight_layout()
    return ax1, ax2


#: the key suffix of a model compared without its end stops (qzs_drake.analyses.quarter_car_comparison.NO_STOPS)
NO_STOPS_LABEL = " (no stops)"


def plot_transmissibility(models, raw, amplitude_mm, excitation="hub", colours=None, ax=None, marks=None):
    """RMS chassis / RMS wheel against frequency (log-log) at one amplitude; returns the Axes."""
    colours = colours or model_colours(models)
    marks = marks or {}
    fig = None
    if ax is None:
        fig, ax = new_axes(figsize=(7, 4.5))
    paired = {k for k in models if f"{k}{NO_STOPS_LABEL}" in models}  # the real car beside the seed's setting
    for key in models:
        name = f"{key} (with stops)" if key in paired else key  # say which is which (issue 19)
        for c in raw[key]["sweep"].get(amplitude_mm, {}).get("curves", []):
            ax.loglog(c["frequency_hz"], c["rms_ratio"], ls="-" if c["direction"] == "up" else "--",
                      color=colours[key], label=f"{name} {c['direction']}" + marks.get(key, ""))
    ax.axhline(1.0, color="k", lw=0.6)
    ax.set(xlabel="frequency (Hz)", ylabel="RMS chassis / RMS wheel",
           title=f"transmissibility, {amplitude_mm:g} mm {'hub' if excitation == 'hub' else 'road'} amplitude")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    if fig is not None:
        fig.tight_layout()
    return ax


def plot_time_histories(histories, title, colours=None, axes=None, marks=None):
    """Chassis and wheel acceleration and wheel travel against time, one curve per model
    (``histories[model]``: dict of ``t_s``, ``a_s_m_s2``, ``a_u_m_s2``, ``travel_m``);
    returns the three Axes."""
    colours = colours or model_colours(histories)
    marks = marks or {}
    fig = None
    if axes is None:
        fig, axes = new_axes(3, 1, figsize=(9, 7.5), sharex=True)
    for key, h in histories.items():
        t = np.array(h["t_s"])
        axes[0].plot(t, np.array(h["a_s_m_s2"]), color=colours[key], lw=0.9, label=f"{key} chassis")
        axes[1].plot(t, np.array(h["a_u_m_s2"]), color=colours[key], lw=0.7, label=f"{key} wheel")
        axes[2].plot(t, np.array(h["travel_m"]) * 1e3, color=colours[key], lw=0.9, label=key + marks.get(key, ""))
    axes[0].set_ylabel("chassis acc. (m/s^2)")
    axes[1].set_ylabel("wheel acc. (m/s^2)")
    axes[2].set_ylabel("wheel travel (mm)")
    axes[2].set_xlabel("time (s)")
    axes[0].set_title(title)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    if fig is not None:
        fig.tight_layout()
    return axes


def write_comparison_plots(result, out_dir, path_for=None) -> list:
    """Every plot of a quarter-car comparison (``ComparisonResult``,
    ``qzs_drake.analyses.quarter_car_comparison.compare_models``) as PNG files in ``out_dir``:
    static curves, transmissibility per amplitude, each road's and the bump's time histories.
    ``path_for(final_path)`` gives the path to save each one to (an OutputTransaction's
    temporary; default the final path).  A curve whose run left the model's range is marked
    in the legend with the causes (:func:`warning_mark`).  Figures without pyplot (no backend
    chosen).  Returns the final paths."""
    out_dir = Path(out_dir)
    path_for = path_for or (lambda final: final)
    models, settings, raw = result.models, result.settings, result.raw()
    files = []

    def save(fig, name):
        files.append(out_dir / name)
        fig.savefig(path_for(files[-1]), dpi=110, format="png")

    colours = model_colours(models)
    save(plot_static_curves(models, raw, colours)[0].figure, "static_curves.png")
    for a in settings.amplitudes_mm:
        if any(a in raw[k]["sweep"] for k in models):
            ax = plot_transmissibility(models, raw, a, settings.excitation, colours,
                                       marks={k: warning_mark(result, k, f"sweep {a:g} mm") for k in models})
            save(ax.figure, f"transmissibility_{a:g}mm.png")
    for kind, keys in (("road", [k for k in settings.roads if settings.run_roads]),
                       ("bump", ["bump"] if settings.bump else [])):
        for rk in keys:
            histories = {key: (raw[key]["road"].get(rk) if kind == "road" else raw[key].get("bump"))
                         for key in models}
            subject = f"road {rk}" if kind == "road" else "bump"
            title = (f"{rk}: time histories" if kind == "road"
                     else f"bump {settings.bump_amplitude_mm:g} mm: time histories")
            axes = plot_time_histories({k: v["history"] for k, v in histories.items() if v is not None}, title,
                                       colours, marks={k: warning_mark(result, k, subject) for k in models})
            save(axes[0].figure, f"road_{rk}.png" if kind == "road" else "bump.png")
    return files
