"""Validation on unseen runs (issue 17 point 2): k-fold cross-validation by whole runs and the
report's held-out table, on problems whose answers are known in closed form."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest

from qzs_drake.analyses.calibration.cross_validation import CrossValidation, folds_of, n_folds
from qzs_drake.analyses.calibration.effects.base import Param
from qzs_drake.analyses.calibration.validation import validation_table


@dataclass(frozen=True)
class _Obs:
    """The fields of harmonic_cost.Observation that folds and the table read."""

    file: str
    run_index: int
    frequency_hz: float
    x: np.ndarray  # the design of a straight line y = a + b x at this run's points
    y: np.ndarray
    amplitude_mm_pk_pk: float = 0.2
    block: str = ""
    n_samples: int = 100

    @property
    def lines(self) -> int:  # residual rows = 2 * lines
        return self.x.size // 2


@dataclass(frozen=True)
class _Line:
    a: float
    b: float


class _LinearCost:
    """A least-squares objective with HarmonicCost's interface: residual (a + b x - y), one run per observation."""

    def __init__(self, observations):
        self.observations = list(observations)

    def subset(self, idx):
        return _LinearCost([self.observations[i] for i in idx])

    def evaluate(self, models):
        out = []
        for m in models:
            preds = [m.a + m.b * o.x for o in self.observations]
            out.append((float(sum(np.sum((p - o.y) ** 2) for p, o in zip(preds, self.observations))), preds))
        return out

    def residual(self, preds):
        return np.concatenate([p - o.y for p, o in zip(preds, self.observations)])

    def observation_S(self, preds):
        return [float(np.sum((p - o.y) ** 2)) for p, o in zip(preds, self.observations)]


PARAMS = [Param("a", lambda m: m.a, lambda m, v: replace(m, a=v), step=1e-3),
          Param("b", lambda m: m.b, lambda m, v: replace(m, b=v), step=1e-3)]


def _runs(n=6, seed=3):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        x = np.linspace(0.0, 1.0, 8) + i
        out.append(_Obs(f"run{i}.csv", i, 4.0 + 2.0 * i, x, 0.5 + 2.0 * x + 0.1 * rng.standard_normal(x.size)))
    return out


def test_folds_are_every_kth_run_in_order_of_frequency():
    obs = _runs(6)
    shuffled = [obs[i] for i in (3, 0, 5, 1, 4, 2)]
    folds = folds_of(shuffled)
    assert n_folds(6) == 3
    by_freq = sorted(range(6), key=lambda i: shuffled[i].frequency_hz)
    assert [folds[i] for i in by_freq] == [0, 1, 2, 0, 1, 2]
    assert n_folds(1) == 0 and folds_of(obs[:1]) == [0]


def test_held_out_error_is_the_refit_without_each_fold():
    """A linear model: the one Gauss-Newton step from the whole-data fit is the exact refit on the
    other folds, so the held-out S of each run is that of numpy's least squares without its fold."""
    obs = _runs(6)
    cost = _LinearCost(obs)
    X = np.concatenate([o.x for o in obs])
    Y = np.concatenate([o.y for o in obs])
    a, b = np.linalg.lstsq(np.column_stack([np.ones_like(X), X]), Y, rcond=None)[0]
    cv = CrossValidation(cost)
    ho = cv.held_out(_Line(a, b), PARAMS)
    for j in range(cv.k):
        train = [o for o, f in zip(obs, cv.folds) if f != j]
        Xt = np.concatenate([o.x for o in train])
        at, bt = np.linalg.lstsq(np.column_stack([np.ones_like(Xt), Xt]), np.concatenate([o.y for o in train]),
                                 rcond=None)[0]
        for i, (o, f) in enumerate(zip(obs, cv.folds)):
            if f == j:
                assert ho.S[i] == pytest.approx(float(np.sum((at + bt * o.x - o.y) ** 2)), rel=1e-6)
    # the fit's own error on a run is never above its held-out error in total (the fit saw the run)
    assert ho.total_fit <= ho.total


def test_the_table_names_a_run_made_worse_and_judges_each_run_on_its_own_floor():
    obs = _runs(3)

    class _Cost:
        observations = obs

    runs = [type("Run", (), {"file": o.file, "frequency_hz": o.frequency_hz, "amplitude_mm_pk_pk": 0.2})()
            for o in obs]
    N = 100
    declared, fit, held = [5.0 * N, 1.0 * N, 3.0 * N], [1.0 * N, 1.2 * N, 1.005 * N], [1.1 * N, 1.3 * N, 2.0 * N]
    td_rows = [{"nrmse_before": 0.5, "nrmse_after": 0.1}, {"nrmse_before": 0.1, "nrmse_after": 0.12},
               {"nrmse_before": 0.3, "nrmse_after": 0.1}]
    t = validation_table(_Cost(), None, declared, fit, held, runs, td_rows)
    assert [r["fit_output_error"] for r in t["runs"]] == pytest.approx([1.0, 1.2, 1.005])
    assert t["total"]["held_out_output_error"] == pytest.approx((1.1 + 1.3 + 2.0) / 3)
    worse = t["made_worse_by_refit"]
    assert [w["file"] for w in worse] == ["run1.csv"]
    assert worse[0]["worse_by_percent"] == pytest.approx(20.0)  # S/N 1.0 -> 1.2 and NRMSE 0.10 -> 0.12: 20 %
    # at the floor: S - N within max(ln N, 0.01 N) = ln 100 = 4.6 (run0: 0, run2: 0.5); run1 is 20 above
    assert [r["at_noise_floor"] for r in t["runs"]] == [True, False, True]
    assert t["runs_above_noise_floor"] == ["run1.csv"]
    assert all(math.isfinite(r["held_out_output_error"]) for r in t["runs"])
