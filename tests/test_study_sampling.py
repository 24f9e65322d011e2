"""Samplers, Sobol' indices and target probabilities, against closed forms."""

import math

import numpy as np
import pytest

from qzs_drake.analyses.study.results import wilson_interval
from qzs_drake.analyses.study.sampling import Marginal, sample, sobol_indices


def test_grid_is_the_full_product():
    pts = sample("grid", [Marginal("values", values=(1.0, 2.0)), Marginal("values", values=(3.0, 4.0, 5.0))])
    assert sorted(p.values for p in pts) == sorted((a, b) for a in (1.0, 2.0) for b in (3.0, 4.0, 5.0))


def test_latin_hypercube_has_one_point_in_each_stratum():
    n = 16
    pts = sample("lhs", [Marginal("uniform", low=0.0, high=1.0)] * 3, n, seed=3)
    u = np.array([p.values for p in pts])
    for j in range(3):
        assert sorted(np.floor(u[:, j] * n).astype(int)) == list(range(n))


def test_marginals_map_to_their_distribution():
    u = np.linspace(0.001, 0.999, 999)
    tn = Marginal("normal", mean=1.0, std=0.1, low=0.95, high=1.2).ppf(u)
    assert tn.min() >= 0.95 and tn.max() <= 1.2
    n = Marginal("normal", mean=200.0, std=4.0).ppf(np.array([0.5, 0.8413447460685429]))
    assert n == pytest.approx([200.0, 204.0], rel=1e-9)  # the median and mean + 1 std
    tri = Marginal("triangular", low=0.0, mode=0.0, high=1.0).ppf(np.array([0.75]))
    assert tri == pytest.approx([0.5])  # F(x) = 1 - (1 - x)^2


def test_saltelli_indices_of_the_ishigami_function():
    """Ishigami & Homma (1990), a = 7, b = 0.1, x ~ U(-pi, pi)^3: S = 0.3139, 0.4424, 0;
    ST = 0.5576, 0.4424, 0.2437 (closed form, e.g. Saltelli et al. 2010 Sec. 5)."""
    d = 3
    pts = sample("saltelli", [Marginal("uniform", low=-math.pi, high=math.pi)] * d, 4096, seed=1)
    assert len(pts) == 4096 * (d + 2)

    def f(x):  # + 100: the indices do not change with an offset (the estimator centres the outputs)
        return 100.0 + math.sin(x[0]) + 7.0 * math.sin(x[1]) ** 2 + 0.1 * x[2] ** 4 * math.sin(x[0])

    by = {}
    for p in pts:
        by.setdefault(p.block, {})[p.row] = f(p.values)
    arr = {k: np.array([v[j] for j in range(4096)]) for k, v in by.items()}
    res = sobol_indices(arr["A"], arr["B"], np.array([arr[f"AB{i}"] for i in range(d)]))
    assert res["first_order"] == pytest.approx([0.3139, 0.4424, 0.0], abs=0.03)
    assert res["total"] == pytest.approx([0.5576, 0.4424, 0.2437], abs=0.03)
    lo, hi = res["first_order_ci95"]
    assert all(a <= s <= b for a, s, b in zip(lo, [0.3139, 0.4424, 0.0], hi))


def test_sobol_indices_drop_failed_rows():
    a, b = np.array([1.0, 2.0, np.nan, 4.0]), np.array([2.0, 1.0, 3.0, 0.0])
    res = sobol_indices(a, b, np.array([[1.5, 1.0, 2.0, 0.0]]))
    assert res["n"] == 3


def test_wilson_interval_closed_forms():
    # k = 0: [0, z^2 / (n + z^2)]; k = n: its mirror; k = n/2: symmetric about 1/2
    z2 = 1.959964 ** 2
    assert wilson_interval(0, 10) == pytest.approx((0.0, z2 / (10 + z2)), abs=1e-12)
    assert wilson_interval(10, 10) == pytest.approx((10 / (10 + z2), 1.0), abs=1e-12)
    lo, hi = wilson_interval(5, 10)
    assert lo + hi == pytest.approx(1.0) and 0.2 < lo < 0.3


def test_grouped_saltelli_indices_are_closed_indices():
    """Groups {x1, x3} and {x2} of the Ishigami function: the closed first-order index of
    {x1, x3} is S1 + S3 + S13 = ST1 + S3 = 0.5576 (x1 and x3 interact only with each
    other), that of {x2} is S2 = 0.4424; they add to 1."""
    pts = sample("saltelli", [Marginal("uniform", low=-math.pi, high=math.pi)] * 3, 4096, seed=2,
                 groups=[[0, 2], [1]])
    assert len(pts) == 4096 * 4

    def f(x):
        return math.sin(x[0]) + 7.0 * math.sin(x[1]) ** 2 + 0.1 * x[2] ** 4 * math.sin(x[0])

    by = {}
    for p in pts:
        by.setdefault(p.block, {})[p.row] = f(p.values)
    arr = {k: np.array([v[j] for j in range(4096)]) for k, v in by.items()}
    res = sobol_indices(arr["A"], arr["B"], np.array([arr["AB0"], arr["AB1"]]))
    assert res["first_order"] == pytest.approx([0.5576, 0.4424], abs=0.03)


def test_the_estimator_is_scipys_on_the_ishigami_function():
    """Issue 18 point 15: ``sobol_indices`` against ``scipy.stats.sobol_indices`` (the same
    Saltelli 2010 estimators, Table 2 (b) and (f), on outputs centred on their mean).  Given the
    same A, B and AB_i outputs both give the same first-order and total indices to rounding; on
    scipy's own sample both are near the closed form.  scipy's is not used in the study because
    it needs every row finite and n a power of 2, and its bootstrap is not seeded."""
    from scipy.stats import sobol_indices as scipy_sobol_indices, uniform

    n, d = 1024, 3
    pts = sample("saltelli", [Marginal("uniform", low=-math.pi, high=math.pi)] * d, n, seed=4)
    by = {}
    for p in pts:
        by.setdefault(p.block, {})[p.row] = p.values

    def f(x):  # x: (d, m), scipy's convention
        return np.sin(x[0]) + 7.0 * np.sin(x[1]) ** 2 + 0.1 * x[2] ** 4 * np.sin(x[0])

    out = {k: f(np.array([v[j] for j in range(n)]).T) for k, v in by.items()}
    f_AB = np.array([out[f"AB{i}"] for i in range(d)])
    ours = sobol_indices(out["A"], out["B"], f_AB)
    theirs = scipy_sobol_indices(func={"f_A": out["A"][None, :], "f_B": out["B"][None, :],
                                       "f_AB": f_AB[:, None, :]}, n=n)
    assert ours["first_order"] == pytest.approx(np.ravel(theirs.first_order), abs=1e-12)
    assert ours["total"] == pytest.approx(np.ravel(theirs.total_order), abs=1e-12)
    closed_first, closed_total = [0.3139, 0.4424, 0.0], [0.5576, 0.4424, 0.2437]
    scipy_own = scipy_sobol_indices(func=f, n=n, dists=[uniform(loc=-math.pi, scale=2 * math.pi)] * d,
                                    rng=np.random.default_rng(4))
    for res_first, res_total in ((ours["first_order"], ours["total"]),
                                 (scipy_own.first_order, scipy_own.total_order)):
        assert np.ravel(res_first) == pytest.approx(closed_first, abs=0.05)
        assert np.ravel(res_total) == pytest.approx(closed_total, abs=0.05)
