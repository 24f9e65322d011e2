"""Marginal distributions and samplers: a sampler makes points in the unit hypercube, each
variable's marginal maps its coordinate to a value by the inverse CDF.

Samplers (``SAMPLERS``, a registry):

* ``grid``: the full Cartesian product of every variable's ``values`` (no unit points);
* ``monte_carlo``: independent pseudo-random points (numpy ``default_rng(seed)``);
* ``lhs``: Latin hypercube (``scipy.stats.qmc.LatinHypercube``, McKay, Beckman & Conover 1979);
* ``sobol``: scrambled Sobol' points (``scipy.stats.qmc.Sobol``);
* ``saltelli``: the Saltelli (2002) design for first-order and total Sobol' indices: two
  independent N x d matrices A and B (the first and last d columns of one scrambled
  Sobol' sequence in 2d dimensions) and, for each variable i, AB_i = A with column i from
  B; N (d + 2) designs (or per group of variables, N (G + 2)).  Every A and B row is a
  valid Monte Carlo sample of the inputs.
"""

from __future__ import annotations

import itertools
import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.stats import qmc


@dataclass(frozen=True)
class Marginal:
    """A variable's distribution: ``uniform`` (low, high), ``normal`` (mean, std, optional
    truncation low/high), ``triangular`` (low, mode, high), or ``values`` (a grid)."""

    kind: str
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    std: float | None = None
    mode: float | None = None
    values: tuple = ()

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """Inverse CDF at ``u`` in (0, 1)."""
        u = np.asarray(u, dtype=float)
        if self.kind == "uniform":
            return self.low + u * (self.high - self.low)
        if self.kind == "normal":
            lo = -np.inf if self.low is None else (self.low - self.mean) / self.std
            hi = np.inf if self.high is None else (self.high - self.mean) / self.std
            return stats.truncnorm.ppf(u, lo, hi, loc=self.mean, scale=self.std)
        if self.kind == "triangular":
            c = (self.mode - self.low) / (self.high - self.low)
            return stats.triang.ppf(u, c, loc=self.low, scale=self.high - self.low)
        raise ValueError(f"marginal {self.kind!r} has no inverse CDF (a grid variable)")

    def describe(self) -> str:
        if self.kind == "uniform":
            return f"uniform {self.low:g} .. {self.high:g}"
        if self.kind == "normal":
            cut = "" if self.low is None and self.high is None else f", truncated to {self.low:g} .. {self.high:g}"
            return f"normal mean {self.mean:g}, std {self.std:g}{cut}"
        if self.kind == "triangular":
            return f"triangular {self.low:g} / {self.mode:g} / {self.high:g}"
        return f"values {list(self.values)}"


@dataclass(frozen=True)
class SampledPoint:
    """One design's variable values (by variable index) and its role in the design."""

    values: tuple
    block: str = ""  # saltelli: "A", "B" or "AB<i>"
    row: int = -1  # saltelli: row j of the A/B matrices


def _unit_points(method, n, d, seed):
    if method == "monte_carlo":
        return np.random.default_rng(seed).random((n, d))
    if method == "lhs":
        return qmc.LatinHypercube(d=d, seed=seed).random(n)
    if method == "sobol":
        with warnings.catch_warnings():  # n need not be a power of 2 (balance is then lost)
            warnings.simplefilter("ignore", UserWarning)
            return qmc.Sobol(d=d, scramble=True, seed=seed).random(n)
    raise ValueError(method)


def sample(method: str, marginals, n: int | None = None, seed: int = 0, groups=None) -> list[SampledPoint]:
    """The designs of ``method`` for ``marginals`` (a list of :class:`Marginal`).

    ``groups`` (saltelli only): lists of variable indices; AB_g takes every column of group g
    from B, so the indices are those of the groups (closed indices, Saltelli 2002 Sec. 4),
    at N (G + 2) designs.  Default: one group per variable."""
    d = len(marginals)
    if method == "grid":
        return [SampledPoint(tuple(combo)) for combo in itertools.product(*(m.values for m in marginals))]
    if method == "saltelli":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            base = qmc.Sobol(d=2 * d, scramble=True, seed=seed).random(n)
        A, B = base[:, :d], base[:, d:]
        blocks = [("A", A), ("B", B)]
        for g, cols in enumerate(groups if groups is not None else [[i] for i in range(d)]):
            ABg = A.copy()
            ABg[:, cols] = B[:, cols]
            blocks.append((f"AB{g}", ABg))
        return [SampledPoint(values, name, j) for name, U in blocks
                for j, values in enumerate(_to_values(U, marginals))]
    return [SampledPoint(v) for v in _to_values(_unit_points(method, n, d, seed), marginals)]


def _to_values(U, marginals):
    cols = [m.ppf(np.clip(U[:, i], 1e-12, 1 - 1e-12)) for i, m in enumerate(marginals)]
    return [tuple(float(c[j]) for c in cols) for j in range(U.shape[0])]


SAMPLERS = ("grid", "monte_carlo", "lhs", "sobol", "saltelli")


def sobol_indices(f_A, f_B, f_AB, n_bootstrap: int = 200, seed: int = 0) -> dict:
    """First-order and total Sobol' indices from a Saltelli design.

    ``f_A``, ``f_B``: (N,) outputs at A and B; ``f_AB``: (d, N) outputs at AB_i.  Rows
    where any of them is not finite are dropped.  Estimators of Saltelli et al. (2010),
    Comput. Phys. Commun. 181, 259-270, Table 2: first order (b)
    S_i = mean(f_B (f_ABi - f_A)) / V, total (f) Jansen ST_i = mean((f_A - f_ABi)^2) / (2 V),
    V the variance of [f_A, f_B].  The outputs are centred on the mean of [f_A, f_B] first:
    the estimators are unchanged in expectation, but (b)'s variance grows with the square of
    the output's mean otherwise.  95 % intervals by bootstrap over the rows (``n_bootstrap``
    resamples).  Returns ``{"first_order", "total", "first_order_ci95", "total_ci95", "n"}``.

    These are the estimators, and the centring, of ``scipy.stats.sobol_indices`` (``method=
    "saltelli_2010"``): given the same outputs both give the same indices to rounding
    (``tests/test_study_sampling.py`` checks it on the Ishigami function, against the closed
    form too).  This one is the study's because it takes any n and drops the rows that
    failed, where scipy's needs n a power of 2 and every row finite, and its bootstrap is
    seeded (the intervals in a summary are reproducible), where scipy's is not.
    """
    f_A, f_B, f_AB = (np.asarray(x, dtype=float) for x in (f_A, f_B, f_AB))
    ok = np.isfinite(f_A) & np.isfinite(f_B) & np.all(np.isfinite(f_AB), axis=0)
    n = int(np.count_nonzero(ok))
    d = f_AB.shape[0]
    nan = [math.nan] * d
    if n < 2:
        return {"first_order": nan, "total": nan, "first_order_ci95": [nan, nan], "total_ci95": [nan, nan], "n": n}
    a, b, ab = f_A[ok], f_B[ok], f_AB[:, ok]
    mean = float(np.mean(np.concatenate([a, b])))
    a, b, ab = a - mean, b - mean, ab - mean

    def estimate(rows):
        aa, bb, abab = a[rows], b[rows], ab[:, rows]
        var = float(np.var(np.concatenate([aa, bb])))
        if var == 0.0:
            return np.zeros(d), np.zeros(d)
        return (np.mean(bb * (abab - aa), axis=1) / var, 0.5 * np.mean((aa - abab) ** 2, axis=1) / var)

    first, total = estimate(np.arange(n))
    rng = np.random.default_rng(seed)
    boot = [estimate(rng.integers(0, n, n)) for _ in range(n_bootstrap)]
    fb, tb = np.array([x[0] for x in boot]), np.array([x[1] for x in boot])
    return {"first_order": first.tolist(), "total": total.tolist(),
            "first_order_ci95": [np.quantile(fb, 0.025, axis=0).tolist(), np.quantile(fb, 0.975, axis=0).tolist()],
            "total_ci95": [np.quantile(tb, 0.025, axis=0).tolist(), np.quantile(tb, 0.975, axis=0).tolist()],
            "n": n}


SOBOL_HALF_WIDTH = 0.1  # the median 95 % half-width at which a study's indices are read as resolved


def sobol_resolution(indices: dict, n: int, target_half_width: float = SOBOL_HALF_WIDTH) -> dict:
    """Whether a study's Sobol' indices are resolved by its sample, from their own intervals.

    ``indices``: ``results.sensitivity``'s ``{output: {"first_order": {name: S}, "total": ...,
    "first_order_ci95": {name: [lo, hi]}, "total_ci95": ..., "n": rows}}``; ``n``: the study's
    N (rows of A).  The indices are resolved when the median half-width of their 95 %
    bootstrap intervals (those that are not a point: an output that does not change with a
    variable has exact indices) is at most ``target_half_width`` and none is below
    ``-target_half_width`` (a share of variance cannot be negative: an index that far below 0
    is the sampling noise showing).  An interval narrows as 1 / sqrt(n), so the N that would
    bring the median to the target is about N (median / target)^2, given as the next power of
    2 (the Sobol' points keep their balance) and at least 2 N.  The median, not the widest:
    at small n a few outputs (defined on a few rows, or with a heavy tail) get bootstrap
    intervals that no sensible n would fix; the widest is reported as well.

    Returns
    -------
    dict
        ``resolved``, ``n``, ``target_half_width``, ``median_half_width``, ``widest_half_width``,
        ``widest`` and ``most_negative`` (``[output, order, variable, estimate, [lo, hi]]``),
        ``n_negative`` and ``n_indices``, ``n_needed`` (None when resolved) and ``warning``
        (its text, None when resolved).

    Examples
    --------
    >>> entry = {"first_order": {"a": -0.15, "b": 0.5}, "total": {"a": 0.2, "b": 0.6},
    ...          "first_order_ci95": {"a": [-0.55, 0.25], "b": [0.2, 0.8]},
    ...          "total_ci95": {"a": [0.0, 0.4], "b": [0.4, 0.8]}, "n": 16}
    >>> r = sobol_resolution({"y": entry}, 16)
    >>> r["resolved"], r["median_half_width"], r["n_needed"]
    (False, 0.25, 128)
    """
    found = []  # (half-width, output, order, variable, estimate, [lo, hi])
    for out, e in indices.items():
        for order in ("first_order", "total"):
            for name, est in e[order].items():
                lo, hi = e[f"{order}_ci95"][name]
                if math.isfinite(est) and math.isfinite(lo) and math.isfinite(hi):
                    found.append((0.5 * (hi - lo), out, order, name, est, [lo, hi]))
    res = {"resolved": True, "n": n, "target_half_width": target_half_width, "median_half_width": None,
           "widest_half_width": None, "widest": None, "most_negative": None, "n_negative": 0,
           "n_indices": len(found), "n_needed": None, "warning": None}
    if not found:
        return res
    spread = [f[0] for f in found if f[0] > 1e-12]  # a point interval is an exact index (0 or 1): not a sample's
    median = float(np.median(spread)) if spread else 0.0
    widest = max(found, key=lambda f: f[0])
    negative = sorted((f for f in found if f[4] < -1e-9), key=lambda f: f[4])
    res.update(median_half_width=round(median, 12), widest_half_width=round(widest[0], 12),
               widest=list(widest[1:]), most_negative=list(negative[0][1:]) if negative else None,
               n_negative=len(negative))
    if median <= target_half_width and not (negative and negative[0][4] < -target_half_width):
        return res
    need = max(n * (median / target_half_width) ** 2, 2 * n)
    n_needed = 1 << max(0, math.ceil(need) - 1).bit_length()

    def show(f):
        return f"{f[1]} {f[2].replace('_', '-')} index of {f[3]}: {f[4]:.2f} [{f[5][0]:.2f}, {f[5][1]:.2f}]"

    neg = ""
    if negative:
        neg = (f"{len(negative)} of the {len(found)} indices are negative, which a share of variance cannot be "
               f"(the lowest: {show(negative[0])}); ")
    res.update(resolved=False, n_needed=n_needed,
               warning=(f"Sobol' indices: n = {n} is too small to resolve them: {neg}their 95 % intervals are "
                        f"+/-{median:.2f} wide at the median and up to +/-{widest[0]:.2f} ({show(widest)}); "
                        f"n = {n_needed} would narrow the median to about +/-{target_half_width:g} (--n {n_needed}; "
                        f"intervals narrow as 1/sqrt(n))"))
    return res
