"""Plotting helpers (matplotlib; each takes ``ax=``; none calls ``matplotlib.use``)."""
