"""Validation on unseen runs: cross-validation by whole runs (issue 17 point 2).

The observations (whole steady-state runs, or for a single run its blocks of whole periods
after the start-up transient: harmonic_cost) are put in k folds, every k-th in the order of
frequency and amplitude (``folds_of``): a fold is runs at other frequencies and amplitudes
than the ones it is judged against.  A model's held-out error on an observation is its S
(harmonic_cost) there with the model's free parameters refit on the *other* folds.

The refit on the other folds is one Gauss-Newton step from the whole-data fit (the leave-out
shift of a least-squares estimate, e.g. Cook & Weisberg 1982 ch. 3): with J the Jacobian of
the normalised residual r at the whole-data optimum, the fold's parameters are

    x_-j = x + (J_tr^T J_tr)^-1 (-J_tr^T r_tr)

(J_tr, r_tr the rows of the training observations), clipped to the parameters' bounds (and
halved, twice at most, where the model there has no periodic solution on the held-out runs; a
fold with none is a failed held-out test, S = inf: an effect is never accepted on its own fit's
error), and the held-out observations are solved by harmonic balance at x_-j (not linearised).  This
costs p + k evaluations of the observations instead of k refits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from qzs_drake.analyses.calibration.simulation import SimulationError

MAX_FOLDS = 4
STEP_SHARES = (1.0, 0.5, 0.25)  # a fold's step is shortened where the full one has no periodic solution


def n_folds(n_observations: int) -> int:
    """k: two for two or three observations, three up to eight, four beyond (none for one)."""
    if n_observations < 2:
        return 0
    if n_observations <= 3:
        return 2
    return 3 if n_observations <= 8 else MAX_FOLDS


def folds_of(observations, k: int | None = None) -> list:
    """The fold of each observation: every k-th in the order of (frequency, amplitude, block)."""
    n = len(observations)
    k = n_folds(n) if k is None else k
    if k < 2:
        return [0] * n
    order = sorted(range(n), key=lambda i: (observations[i].frequency_hz, observations[i].amplitude_mm_pk_pk or 0.0,
                                            observations[i].block, i))
    out = [0] * n
    for pos, i in enumerate(order):
        out[i] = pos % k
    return out


def _apply(params, spec, x):
    for p, v in zip(params, x):
        spec = p.set(spec, float(v))
    return spec


@dataclass
class HeldOut:
    """Held-out S of every observation (and the fit's own S there), one model structure."""

    S: list  # per observation, refit without its fold
    S_fit: list  # per observation, the whole-data fit
    folds: list
    parameters: list = field(default_factory=list)  # per fold: the parameter values refit without it
    failed: bool = False

    @property
    def total(self) -> float:
        return float(sum(self.S))

    @property
    def total_fit(self) -> float:
        return float(sum(self.S_fit))


class CrossValidation:
    """k-fold cross-validation by whole observations of a HarmonicCost (module docstring)."""

    def __init__(self, cost, k: int | None = None):
        self.cost = cost
        self.folds = folds_of(cost.observations, k)
        self.k = max(self.folds) + 1 if self.folds else 0
        self.available = self.k >= 2
        self.test_costs = [cost.subset([i for i, f in enumerate(self.folds) if f == j]) for j in range(self.k)]

    def describe(self) -> str:
        if not self.available:
            return "no held-out data (a single observation)"
        obs = self.cost.observations
        what = "blocks of the record" if any(o.block for o in obs) else "whole runs"
        return (f"{self.k}-fold cross-validation by {what}: every {self.k}-th of {len(obs)} in order of frequency and "
                "amplitude held out, the model's free parameters refit on the others")

    def held_out(self, spec, params, predictions=None) -> HeldOut:
        """Held-out S per observation of ``spec`` with ``params`` (effects.Param) refit without each
        fold; ``predictions``: spec's own on every observation (saves its evaluation)."""
        cost = self.cost
        if predictions is None:
            (S, predictions), = cost.evaluate([spec])
            if not math.isfinite(S):
                n = len(cost.observations)
                return HeldOut([math.inf] * n, [math.inf] * n, self.folds, failed=True)
        S_fit = cost.observation_S(predictions)
        if not self.available:
            return HeldOut(list(S_fit), list(S_fit), self.folds)
        params = list(params)
        held = [math.nan] * len(S_fit)
        values = []
        if not params:
            return HeldOut(list(S_fit), list(S_fit), self.folds, [[] for _ in range(self.k)])
        x = np.array([p.get(spec) for p in params], dtype=float)
        lo = np.array([p.lower for p in params])
        hi = np.array([p.upper for p in params])
        r = cost.residual(predictions)
        J = self.jacobian(spec, params, x, r, lo, hi)
        rows = self._rows()
        failed = False
        for j in range(self.k):
            train = np.concatenate([rows[i] for i, f in enumerate(self.folds) if f != j])
            Jt, rt = J[train], r[train]
            A = Jt.T @ Jt
            A = A + 1e-12 * np.trace(A) / max(len(params), 1) * np.eye(len(params))
            try:
                dx = -np.linalg.solve(A, Jt.T @ rt)
            except np.linalg.LinAlgError:
                dx = -np.linalg.lstsq(Jt, rt, rcond=None)[0]
            test = self.test_costs[j]
            for share in STEP_SHARES:  # the full step, or less of it where it leaves the models with a solution
                xj = np.clip(x + share * dx, lo, hi)
                try:
                    trial = _apply(params, spec, xj)
                except ValueError:
                    trial = SimulationError("no model at the fold's parameters")
                (S_j, preds_j), = test.evaluate([trial])
                if math.isfinite(S_j):
                    break
            values.append([float(v) for v in xj])
            idx = [i for i, f in enumerate(self.folds) if f == j]
            if not math.isfinite(S_j):
                failed = True
                for i in idx:
                    held[i] = math.inf
                continue
            for i, s in zip(idx, test.observation_S(preds_j)):
                held[i] = s
        return HeldOut(held, list(S_fit), self.folds, values, failed)

    def _rows(self) -> list:
        """Row indices of each observation in the cost's residual vector."""
        out, start = [], 0
        for o in self.cost.observations:
            n = 2 * o.lines
            out.append(np.arange(start, start + n))
            start += n
        return out

    def jacobian(self, spec, params, x, r, lo, hi) -> np.ndarray:
        """Forward differences of the normalised residual in ``params`` at ``x`` (one evaluation each)."""
        cost = self.cost
        models, hs = [], []
        for i, p in enumerate(params):
            h = max(0.01 * abs(x[i]), 0.1 * p.step)
            h = h if x[i] + h <= hi[i] else -h
            v = x.copy()
            v[i] += h
            try:
                models.append(_apply(params, spec, v))
            except ValueError as exc:
                models.append(SimulationError(str(exc)))
            hs.append(h)
        cols = []
        for (S_i, preds), h, i in zip(cost.evaluate(models), hs, range(len(params))):
            if not math.isfinite(S_i):
                v = x.copy()
                v[i] -= h
                try:
                    (S_i, preds), = cost.evaluate([_apply(params, spec, v)])
                except ValueError:
                    S_i = math.inf
                h = -h
            cols.append((cost.residual(preds) - r) / h if math.isfinite(S_i) else np.zeros(r.size))
        return np.column_stack(cols)
