"""Refitting parameters with the Drake simulation in the loop (output error).

The objective is the measurement's own likelihood under white sensor noise: for each
run r, the model's prediction of the mass channel at the record's times (a Drake
simulation driven by the measured base motion, model.simulate_run) minus the
measurement, divided by that channel's noise sigma_r (the residual RMS of its
harmonic fit, signals.fit_periodic):

    S(theta) = sum_r sum_k ((y_model,r(t_k; theta) - y_r(t_k)) / sigma_r)^2

(the residual taken blind to a constant and a cubic drift, since the sensors have arbitrary
offsets and slow drift, and to forcing harmonics that mains hum owns: nuisance_basis).
A model that is right up to noise has S close to N = sum_r N_r, the number of samples.

Minimisation: Levenberg-Marquardt (Marquardt 1963) with a forward-difference Jacobian,
updated along each step by Broyden's rank-one formula and recomputed only when a step
fails (Madsen, Nielsen & Tingleff 2004, "Methods for non-linear least squares problems",
sec. 3.4): an iteration costs one simulation per run instead of p + 1.  The p perturbed
simulations of every run are one parallel batch (model.Predictor).  It
stops when a step gains less than MIN_GAIN (S counts squared noise standard deviations,
so smaller gains are within the noise, and near the simulation's own accuracy).
Bounds are enforced by clipping.  Standard errors come from (J^T J)^-1 at the optimum
(sigma_r already in the residuals).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.calibration.noise_model import offset_and_drift_columns
from qzs_drake.analyses.calibration.simulation import SimulationError, window_start

MIN_GAIN = 2.0  # S is a sum of squared noise sigmas: a gain of a few units is within the noise
REL_GAIN = 5e-3  # ... and a gain of 0.5 % of S changes no decision (thresholds are 1 % of N), while an
#                   error-controlled simulation of a friction model jitters S by about 0.3 %


def standard_errors(J: np.ndarray, sigma2: float = 1.0) -> list:
    """sqrt(diag(sigma2 (J^T J)^-1)), columns scaled first so that parameters of very
    different magnitude do not make the inverse lose the small ones.  A parameter that
    takes part in a direction the data do not determine (e.g. onset and stiffness of a
    contact that only one deflection reaches) gets inf, not the 0 a pseudo-inverse gives."""
    J = np.asarray(J, dtype=float)
    norms = np.sqrt(np.sum(J * J, axis=0))
    norms = np.where(norms > 0, norms, 1.0)
    Js = J / norms
    w, V = np.linalg.eigh(Js.T @ Js)
    singular = w <= 1e-10 * max(w.max(), 1e-300)
    var = (V[:, ~singular] ** 2 @ (1.0 / w[~singular])) / norms ** 2 * sigma2
    # a parameter with a share in a direction the data do not see has no finite error
    lost = np.any(V[:, singular] ** 2 > 1e-6, axis=1) if singular.any() else np.zeros(w.size, bool)
    return [math.inf if bad else float(math.sqrt(v)) for v, bad in zip(var, lost)]


def correlation_matrix(J: np.ndarray) -> list:
    """Correlations of the fitted parameters from (J^T J)^-1 (pseudo-inverse; NaN where a
    parameter's variance is not finite)."""
    J = np.asarray(J, dtype=float)
    norms = np.sqrt(np.sum(J * J, axis=0))
    norms = np.where(norms > 0, norms, 1.0)
    C = np.linalg.pinv((J / norms).T @ (J / norms), rcond=1e-10)
    d = np.sqrt(np.clip(np.diag(C), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        R = C / np.outer(d, d)
    return [[float(v) if math.isfinite(v) else math.nan for v in row] for row in R]


def nuisance_basis(time_s, frequency_hz: float, masked_orders=()) -> np.ndarray:
    """Orthonormal columns (samples x q) of what a residual must not be scored on: the
    sensors' zero and its slow drift (a constant and Legendre polynomials of degree 1..3
    over the scored samples: the part of a drift that the low forcing harmonics share is
    left in the harmonic fit's target, so it is taken out of the comparison instead, from
    model and measurement alike), and the forcing harmonics that mains hum owns
    (run_input.mask_hum_on_harmonics).  A few columns per run: S of a right model stays N
    less a few units."""
    t = np.asarray(time_s, dtype=float)
    cols = offset_and_drift_columns(t)
    for k in masked_orders:
        w = 2.0 * math.pi * k * frequency_hz
        cols += [np.cos(w * t), np.sin(w * t)]
    Q, _ = np.linalg.qr(np.column_stack(cols))
    return Q


@dataclass
class RefitResult:
    spec: object  # the refit RigModel
    values: list  # report units, one per parameter
    std_errors: list
    S: float
    predictions: list  # model.Prediction per run at the optimum
    iterations: int
    simulations: int
    converged: bool
    history: list  # S after each accepted step
    jacobian: object = None  # the last Jacobian of the normalised residual (for the report's statistics)


class LeastSquaresRefit:
    """Levenberg-Marquardt with Broyden updates (module docstring) on an objective that has
    ``evaluate(models, strict)`` -> [(S, predictions)], ``residual(predictions)`` (the normalised
    residual whose squares sum to S less a constant) and ``evaluation_count()`` (its simulations
    so far): the time domain's OutputErrorCost and the frequency domain's HarmonicCost."""

    def _jacobian(self, make, x, r, steps, hi):
        """Forward differences, all p perturbed simulations of every run in one batch."""
        xp, hs = [], []
        for i in range(x.size):
            h = max(0.01 * abs(x[i]), 0.1 * steps[i])
            h = h if x[i] + h <= hi[i] else -h
            v = x.copy()
            v[i] += h
            xp.append(v)
            hs.append(h)
        evals = self.evaluate([make(v) for v in xp])
        cols = []
        for i, ((S_i, p), h) in enumerate(zip(evals, hs)):
            if not math.isfinite(S_i):  # the model fails on that side: difference the other way
                v = x.copy()
                v[i] -= h
                (_, p), = self.evaluate([make(v)], strict=True)
                h = -h
            cols.append((self.residual(p) - r) / h)
        return np.column_stack(cols)

    def refit(self, spec, params, max_iterations: int = 8, start=None, progress=None) -> RefitResult:
        """Levenberg-Marquardt on ``params`` (effects.Param) from ``spec`` (or ``start`` values)."""
        params = list(params)
        x = np.array([p.get(spec) for p in params] if start is None else start, dtype=float)
        lo = np.array([p.lower for p in params])
        hi = np.array([p.upper for p in params])
        steps = np.array([p.step for p in params])
        x = np.clip(x, lo, hi)

        def make(xv):
            """The model at parameter values ``xv``, or the SimulationError of values no element
            takes (a cone height past its disk's annulus: the element refuses it)."""
            s = spec
            try:
                for p, v in zip(params, xv):
                    s = p.set(s, float(v))
            except ValueError as exc:
                return SimulationError(f"no model at {', '.join(f'{p.key} = {v:.6g}' for p, v in zip(params, xv))}: "
                                       f"{exc}")
            return s

        sims0 = self.evaluation_count()
        (S, preds), = self.evaluate([make(x)], strict=True)
        r = self.residual(preds)
        lam = 1e-3
        history = [S]
        converged = False
        J = None
        it = 0
        fresh = False  # is J a finite-difference Jacobian at x (not a Broyden update)?
        rejected_last = False
        for it in range(1, max_iterations + 1):
            if J is None or not fresh and it > 1 and rejected_last:
                J = self._jacobian(make, x, r, steps, hi)
                fresh = True
            g = J.T @ r
            A = J.T @ J
            D = np.diag(np.maximum(np.diag(A), 1e-12))
            try:
                dx = -np.linalg.solve(A + lam * D, g)
            except np.linalg.LinAlgError:
                dx = -g / np.maximum(np.diag(D), 1e-12)
            x_new = np.clip(x + dx, lo, hi)
            dx = x_new - x
            # converged when the linearised model promises a gain within the noise, or a
            # step far inside the parameters' own uncertainty (sd from (J^T J)^-1)
            promised = -(g @ dx + 0.5 * dx @ A @ dx)
            sd = np.array(standard_errors(J))
            if fresh and (promised < max(MIN_GAIN, REL_GAIN * S) or np.all(np.abs(dx) <= 0.1 * sd)):
                converged = True
                break
            (S_new, preds_new), = self.evaluate([make(x_new)])
            if progress:
                progress(f"    LM iteration {it}: S {S_new:.6g} (was {S:.6g}), "
                         + ", ".join(f"{p.key} = {v:.6g}" for p, v in zip(params, x_new)))
            if not math.isfinite(S_new):  # the model cannot be simulated there: a shorter step
                lam *= 10.0
                rejected_last = True
                if lam > 1e6:
                    converged = True
                    break
                continue
            r_new = self.residual(preds_new)
            step = x_new - x
            was_fresh = fresh
            if step @ step > 0:  # Broyden's rank-one update of the Jacobian along the step taken
                J = J + np.outer(r_new - r - J @ step, step) / (step @ step)
                fresh = False
            rejected_last = S_new >= S
            if rejected_last:
                lam *= 10.0
                if was_fresh or lam > 1e6:
                    converged = True  # a fresh Jacobian and no step that improves S: a minimum
                    break
                continue
            gain = S - S_new
            x, S, preds, r = x_new, S_new, preds_new, r_new
            history.append(S)
            lam = max(lam / 10.0, 1e-7)
            # a gain within the noise (S counts squared noise sigmas), or tiny against S, ends it
            if gain < max(MIN_GAIN, REL_GAIN * S):
                converged = True
                break
        se = standard_errors(J) if J is not None else [math.nan] * len(params)
        return RefitResult(make(x), [float(v) for v in x], se,
                           S, preds, it, self.evaluation_count() - sims0, converged, history, J)


class OutputErrorCost(LeastSquaresRefit):
    """The output-error objective of a measurement, evaluated by simulation.

    ``window_s``/``run_in_s``: score only each record's last max(window_s, 4 periods),
    after a run-in of ``run_in_s`` (a cheaper objective for the iterations of a refit;
    a steady-state record repeats itself, so its end carries the same information).
    """

    def __init__(self, predictor, runs, run_inputs, window_s=None, run_in_s=None):
        self.predictor = predictor
        self.runs = list(runs)
        self.run_inputs = list(run_inputs)
        self.window_s, self.run_in_s = window_s, run_in_s
        self.sigma = []
        self.targets = []
        self.nuisance = []  # per run: orthonormal columns the residual is blind to (nuisance_basis)
        for run, ri in zip(self.runs, self.run_inputs):
            # the target is the mass signal without what its sensor adds (mains lines, drift);
            # sigma its broadband noise (noise_model): S ~ N means the floor, whatever the hum
            full = run.mass if ri.mass_target is None else ri.mass_target
            y = np.asarray(full, dtype=float)[window_start(ri, window_s):]
            if run.quantity == "displacement":
                y = y - y.mean()
            self.targets.append(y)
            sigma = ri.mass.noise_rms
            floor = 1e-6 * float(np.sqrt(np.mean((y - y.mean()) ** 2)))  # a noise-free record
            self.sigma.append(max(sigma, floor))
            self.nuisance.append(nuisance_basis(ri.time_s[window_start(ri, window_s):], ri.frequency_hz,
                                                getattr(ri, "masked_orders", ())))
        self.n_samples = int(sum(y.size for y in self.targets))

    def windowed(self, window_s: float, run_in_s: float) -> "OutputErrorCost":
        return OutputErrorCost(self.predictor, self.runs, self.run_inputs, window_s, run_in_s)

    def residual(self, predictions) -> np.ndarray:
        """Normalised residual of every run, blind to what the sensors own (nuisance_basis)."""
        parts = []
        for y, s, p, Q in zip(self.targets, self.sigma, predictions, self.nuisance):
            r = (p.values - y) / s
            parts.append(r - Q @ (Q.T @ r))
        return np.concatenate(parts)

    def run_statistics(self, predictions) -> list:
        """Per run: sum of squared normalised residuals and number of samples."""
        r = self.residual(predictions)
        out, i = [], 0
        for y in self.targets:
            out.append((float(np.sum(r[i:i + y.size] ** 2)), y.size))
            i += y.size
        return out

    def evaluate(self, specs, strict: bool = False):
        """[(S, predictions)] for several models, all simulations in one parallel batch.

        A model whose simulation fails on some run gets (inf, SimulationError) -- or, with
        ``strict``, the error is raised (naming the run, the time and the reason).  An entry
        that is a SimulationError already (a parameter vector no model has, ``model_at``) is
        not simulated and counts as such a failure.
        """
        n = len(self.runs)
        valid = [j for j, spec in enumerate(specs) if not isinstance(spec, SimulationError)]
        simulated = self.predictor.predict_many([(specs[j], i) for j in valid for i in range(n)],
                                                window_s=self.window_s, run_in_s=self.run_in_s)
        preds = [None] * (len(specs) * n)
        for k, j in enumerate(valid):
            preds[j * n:(j + 1) * n] = simulated[k * n:(k + 1) * n]
        for j, spec in enumerate(specs):
            if isinstance(spec, SimulationError):
                preds[j * n:(j + 1) * n] = [spec] * n
        out = []
        for j in range(len(specs)):
            p = preds[j * n:(j + 1) * n]
            failed = [e for e in p if isinstance(e, SimulationError)]
            if failed:
                if strict:
                    raise failed[0]
                out.append((math.inf, failed[0]))
                continue
            r = self.residual(p)
            out.append((float(r @ r), p))
        return out

    def evaluation_count(self) -> int:
        return self.predictor.simulations
