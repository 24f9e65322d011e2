"""Where a drawing goes when no Axes are given.

* :func:`new_axes` -- a ``matplotlib.figure.Figure`` made without pyplot: no backend is chosen or
  switched and nothing is left open (the library's plotting functions and the apps, which write
  files);
* :func:`pyplot_axes` -- pyplot's current figure, for a result's ``.plot()`` called without Axes, as
  pandas (``DataFrame.plot``) and python-control (``bode_plot``) do: in Jupyter the figure shows,
  in a script ``plt.show()`` shows it.  pyplot is imported there, in the call, only when no Axes are
  given; no backend is set (matplotlib's own choice: inline in Jupyter, Agg without a display).
"""

from __future__ import annotations


def new_axes(nrows: int = 1, ncols: int = 1, figsize=(6.4, 4.0), **kw):
    """(Figure, axes) of a new ``matplotlib.figure.Figure`` (``subplots`` keywords in ``kw``)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kw)


def pyplot_axes(nrows: int = 1, ncols: int = 1, figsize=None, **kw):
    """Axes on pyplot's current figure (what a result's ``.plot()`` draws on without ``ax``).

    One panel: the current Axes (``plt.gca()``, made on the current figure if it has none; a second
    call draws over the first, as pandas does).  Several panels (``subplots`` keywords in ``kw``):
    the current figure's, when it has no Axes yet, else a new pyplot figure of ``figsize``.

    ``tests/test_plot_current_figure.py`` shows it for every result.
    """
    import matplotlib.pyplot as plt  # here, not at import: only a call without Axes uses pyplot

    if nrows == 1 and ncols == 1 and not kw:
        return plt.gca()
    fig = plt.gcf()
    if fig.axes:
        fig = plt.figure(figsize=figsize)
    return fig.subplots(nrows, ncols, **kw)
