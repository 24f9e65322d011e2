"""Plots of a study's table (``qzs_drake.analyses.study``): each output against each
variable, a scatter matrix, the distribution of an output with a target's probability,
and Sobol' indices.  Functions take ``ax=`` or ``fig=`` and return what they drew on."""

from __future__ import annotations

import math

import numpy as np


def valid_rows(table, columns):
    """Boolean mask: rows whose output groups of ``columns`` were all computed (status aside); the
    table's ``groups_computed`` column names them (``qzs_drake.analyses.study.results``)."""
    groups = {c.split(".", 1)[0] for c in columns}
    done = table["groups_computed"].fillna("").str.split()
    return done.map(lambda g: groups <= set(g)).to_numpy(dtype=bool)


def _valid(table, columns):
    """Rows whose output groups among ``columns`` were computed (variables need nothing)."""
    groups = set(" ".join(table["groups_computed"].fillna("")).split())
    outs = [c for c in columns if c.split(".", 1)[0] in groups]
    return table[valid_rows(table, outs)] if outs else table[table["status"] == "ok"]


def _fig(fig, figsize):
    if fig is not None:
        return fig
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def _ax(ax):
    if ax is not None:
        return ax
    from matplotlib.figure import Figure

    return Figure(figsize=(6, 4), layout="constrained").add_subplot()


def short_label(column: str) -> str:
    """'stack.springs[0].thickness_mm' -> 'springs[0].thickness_mm'; 'statics.qzs_load_n' stays."""
    return column.replace("stack.", "")


def numeric_columns(table, columns):
    return [c for c in columns if c in table and table[c].dtype.kind in "fiu" and table[c].notna().any()]


def plot_outputs_vs_variables(table, variables, outputs, fig=None):
    """A grid of scatter plots: each output (rows) against each variable (columns), ok designs."""
    outputs = numeric_columns(table, outputs)
    variables = numeric_columns(table, variables)
    fig = _fig(fig, (2.6 * max(1, len(variables)), 2.2 * max(1, len(outputs))))
    ok = _valid(table, outputs)
    axes = fig.subplots(max(1, len(outputs)), max(1, len(variables)), squeeze=False)
    for i, out in enumerate(outputs):
        for j, var in enumerate(variables):
            ax = axes[i][j]
            ax.plot(ok[var], ok[out], ".", ms=3, alpha=0.6)
            if i == len(outputs) - 1:
                ax.set_xlabel(short_label(var), fontsize=8)
            if j == 0:
                ax.set_ylabel(short_label(out), fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(True, alpha=0.3)
    return fig


def plot_scatter_matrix(table, columns, fig=None):
    """Pairwise scatter of ``columns`` (ok designs), histograms on the diagonal."""
    cols = numeric_columns(table, columns)
    n = max(1, len(cols))
    fig = _fig(fig, (1.9 * n, 1.9 * n))
    ok = _valid(table, cols)
    axes = fig.subplots(n, n, squeeze=False)
    for i, yc in enumerate(cols):
        for j, xc in enumerate(cols):
            ax = axes[i][j]
            if i == j:
                ax.hist(ok[xc].dropna(), bins=20, color="0.5")
            else:
                ax.plot(ok[xc], ok[yc], ".", ms=2, alpha=0.5)
            ax.tick_params(labelsize=6)
            if i == n - 1:
                ax.set_xlabel(short_label(xc), fontsize=7)
            if j == 0:
                ax.set_ylabel(short_label(yc), fontsize=7)
    return fig


def plot_output_distribution(table, output, condition=None, probability=None, ax=None, bins=30, label=None,
                             value_range=None):
    """Histogram of ``output`` over the designs that computed it; ``condition`` (a
    ``spec.Condition`` or (low, high)) is shaded and ``probability`` (of the whole target)
    written on the plot; ``value_range`` (low, high) limits the bins (the count outside is
    written on the plot)."""
    ax = _ax(ax)
    v = _valid(table, [output])[output].dropna().to_numpy(dtype=float)
    ax.hist(v, bins=bins, range=value_range, color="C0", alpha=0.8)
    if value_range is not None:
        outside = int(np.count_nonzero((v < value_range[0]) | (v > value_range[1])))
        if outside:
            ax.text(0.02, 0.95, f"{outside} outside", transform=ax.transAxes, ha="left", va="top", fontsize=8)
    if condition is not None:
        lo, hi = (condition.low, condition.high) if hasattr(condition, "low") else condition
        x0, x1 = ax.get_xlim()
        ax.axvspan(x0 if lo is None else lo, x1 if hi is None else hi, color="C2", alpha=0.2,
                   label="target" if label is None else label)
        ax.set_xlim(x0, x1)
        ax.legend(fontsize=8)
    if probability is not None and math.isfinite(probability):
        ax.text(0.98, 0.95, f"P = {probability:.3f}", transform=ax.transAxes, ha="right", va="top", fontsize=9)
    ax.set_xlabel(short_label(output))
    ax.set_ylabel("designs")
    ax.grid(True, alpha=0.3)
    return ax


def plot_sobol_indices(entry, ax=None, title=None):
    """Bars of the first-order and total indices of one output (``summary["sobol_indices"][col]``)."""
    ax = _ax(ax)
    names = list(entry["first_order"])
    x = np.arange(len(names))
    for shift, key, label in ((-0.2, "first_order", "first order S_i"), (0.2, "total", "total S_Ti")):
        vals = np.array([entry[key][k] for k in names])
        ci = entry.get(f"{key}_ci95")
        err = None if ci is None else np.abs(np.array([[ci[k][0] for k in names], [ci[k][1] for k in names]]) - vals)
        ax.bar(x + shift, vals, 0.4, yerr=err, capsize=2, label=label + (" (95 % bootstrap)" if ci else ""))
    ax.set_xticks(x)
    ax.set_xticklabels([short_label(k) for k in names], rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("Sobol' index")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    if title:
        ax.set_title(title, fontsize=9)
    return ax
