"""A Figure without pyplot: no backend is chosen or switched and nothing is left open."""

from __future__ import annotations


def new_axes(nrows: int = 1, ncols: int = 1, figsize=(6.4, 4.0), **kw):
    """(Figure, axes) of a new ``matplotlib.figure.Figure`` (``subplots`` keywords in ``kw``)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kw)
