"""A study's plots as PNG files: each output against each variable, a scatter matrix, the
targets' distributions with their probabilities, the Sobol' indices (the drawing is
:mod:`qzs_drake.plotting.study`'s; this module knows a ``StudyResult``)."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from qzs_drake.analyses.study.results import sample_rows
from qzs_drake.output_paths import OutputTransaction
from qzs_drake.plotting.study import (numeric_columns, plot_output_distribution, plot_outputs_vs_variables,
                                      plot_scatter_matrix, plot_sobol_indices)


def write_study_plots(result, folder) -> list:
    """Every plot of a ``StudyResult`` as PNG files in ``folder`` (matplotlib Figures without
    pyplot, so no backend is needed or chosen), written as one unit: an interrupt leaves no
    half-written PNG (``output_paths.OutputTransaction``)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with OutputTransaction() as tx:
        return _draw(result, folder, tx)


def _draw(result, folder: Path, tx) -> list:
    study, table = result.study, result.table
    variables = [v.column for v in study.variables]
    outputs = numeric_columns(table, study.output_columns())
    files = []

    def save(fig, name):
        files.append(folder / name)
        fig.savefig(tx.path(files[-1]), dpi=100)

    nv = len(numeric_columns(table, variables))
    for k in range(0, len(outputs) if nv else 0, 6):
        chunk = outputs[k:k + 6]
        fig = Figure(figsize=(2.6 * max(1, nv) + 0.8, 2.2 * len(chunk) + 0.6), layout="constrained")
        save(plot_outputs_vs_variables(table, variables, chunk, fig=fig), f"outputs_vs_variables_{k // 6}.png")
    if outputs and nv:
        cols = (variables[:5] + outputs[:5])
        n = len(numeric_columns(table, cols))
        save(plot_scatter_matrix(table, cols, fig=Figure(figsize=(1.9 * n + 0.5, 1.9 * n + 0.5), layout="constrained")),
             "scatter_matrix.png")
    if study.method in ("monte_carlo", "lhs", "sobol", "saltelli"):
        rows = sample_rows(study, table)
        for k, (t, tp) in enumerate(zip(study.targets, result.summary.get("targets", []))):
            fig = Figure(figsize=(4.5 * len(t.conditions), 3.6), layout="constrained")
            axes = fig.subplots(1, len(t.conditions), squeeze=False)[0]
            for ax, c in zip(axes, t.conditions):
                plot_output_distribution(rows, c.output, c, tp["probability"], ax=ax)
            fig.suptitle(f"{t.label}: P = {tp['probability']:.3f} (95 % {tp['ci95'][0]:.3f}-{tp['ci95'][1]:.3f}, "
                         f"n = {tp['n_ok']})", fontsize=9)
            save(fig, f"target_{k}.png")
        for j, out in enumerate(outputs):
            fig = Figure(figsize=(5, 3.6), layout="constrained")
            plot_output_distribution(rows, out, ax=fig.add_subplot())
            save(fig, f"distribution_{out.replace('.', '_')}.png")
    for out, entry in result.summary.get("sobol_indices", {}).items():
        fig = Figure(figsize=(6, 4), layout="constrained")
        plot_sobol_indices(entry, ax=fig.add_subplot(), title=f"{out} (n = {entry['n']})")
        save(fig, f"sobol_{out.replace('.', '_')}.png")
    return files
