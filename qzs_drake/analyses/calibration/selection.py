"""Choosing effects from the vocabulary, with a test against the noise level.

Forward selection, one candidate at a time (effects.candidates_for):

1. Rank (cheap, arrays only).  For every candidate not yet in the model, its parameter
   is fitted to the restoring-force equation error (residuals.EquationError): a grid
   scan over a plausible range (the landscape can have several valleys), then a local
   least-squares fit.  Held-out runs decide the ranking: the parameter is fitted on
   half of the runs (alternate runs) and the drop of the equation error is measured on
   the other half, both ways.  A candidate whose held-out share (the fraction of the
   held-out residual it removes) is not positive is not pursued: its effect does not
   replicate on runs it was not fitted to.  (The equation error is only a ranking: for
   displacement records it is dominated by noise differentiated twice, so the share of a
   real effect can be small.)

2. Decide (with the simulation).  If the output error S is already within the threshold
   below of the noise floor N, no gain can pass and the selection stops.  Otherwise the
   best candidate (and up to two rivals, when their held-out share is within 80 % of the
   best: effects that look alike in the equation error, e.g. Coulomb and edge friction
   at one load, relative and absolute damping, viscous and friction) is added to the Drake model and all parameters chosen so far are refit
   by output error (refit.OutputErrorCost); if it fails, the next ones in the ranking are
   tried (at most MAX_TRIALS_PER_ROUND per round).  When the misfit is moderate (S - N
   below 100 thresholds), each candidate is first screened with one short simulation at
   its equation-error estimate: the gain there, or the best along the line to it (a
   secant score test), must reach half the threshold, or the refit is not worth running
   (and the report says what it promised).
   The gain is Delta S, the drop of the noise-normalised output error against the same
   refit model with the candidate's parameter put back to its null value (so that the
   parameters already in the model, which move in the refit, do not lend it their own
   improvement).  It is added only if

       Delta S > max(p ln N, KAPPA N)

   where N is the number of samples and p the number of new parameters: the first term
   is the Bayesian information criterion with the noise variance known (Schwarz 1978),
   the second says that the gain must be more than KAPPA = 1 % of the noise's own sum of
   squares -- an effect that changes the misfit by less is within the noise, whatever its
   statistical significance.  Otherwise it is not added, and the report says so with
   the numbers.  A candidate whose gain passes must also pass its physics check
   (physics_checks: a delay's phase error linear in frequency and the same in every
   run, friction's equivalent damping falling with amplitude, a gain's constant
   amplitude ratio, no parameter on the bound of its physical range); a model that
   cannot be simulated (no equilibrium for a mass, a diverging refit) is a rejected
   candidate, never a crash.  Every decision in simulation is scored on held-out time:
   each record's beginning, which the refits (on its end) never see (_Score).  With a
   single run, the equation error's folds alternate blocks of whole periods too
   (residuals.time_block_cycles).  When two contenders' S differ by less than that threshold the data
   cannot tell them apart; the better is taken and the ambiguity reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import least_squares

from qzs_drake.analyses.calibration import physics_checks as pc
from qzs_drake.analyses.calibration.cross_validation import CrossValidation
from qzs_drake.analyses.calibration.model_forces import sensor_delay_s, sensor_gain
from qzs_drake.analyses.calibration.residuals import damping_law_fit, describing_functions
from qzs_drake.analyses.calibration.simulation import SimulationError

MIN_HELD_OUT_SHARE = 0.0  # a candidate must remove something from the held-out equation error
MAX_TRIALS_PER_ROUND = 3
STOP_AT_NOISE_FLOOR = True  # stop when S - N is below the threshold (tests switch it off)
SCREEN_FRACTION = 0.5  # a candidate whose screened gain is below half the threshold is not refit ...
SCREEN_BELOW = 100.0  # ... screened only while S - N < 100 thresholds (far above, every candidate promises)
REFIT_WINDOW_S = 0.5  # refit iterations score each record's last 0.5 s (at least 4 periods) ...
REFIT_RUN_IN_S = 0.3  # ... after this run-in; the decision is made on the whole records
RUNNER_UP_RATIO = 0.8  # rivals within 80 % of the best held-out share are refit and compared in simulation
MAX_RIVALS = 3
KAPPA = 0.01
SCAN_POINTS = 17
MAX_ROUNDS = 4
MIN_HELD_OUT_S = 1.0  # a single run's held-out beginning (see _Score)


def _evaluations(cost) -> int:
    """Simulations (or harmonic-balance solves) an objective has made so far."""
    count = getattr(cost, "evaluation_count", None)
    return count() if count is not None else cost.predictor.simulations


def gain_threshold(n_samples: int, n_new_params: int) -> float:
    """max(p ln N, KAPPA N): the smallest output-error gain that is not within the noise."""
    return max(n_new_params * math.log(max(n_samples, 2)), KAPPA * n_samples)


# ------------------------------------------------------------ equation error
def _apply(params, spec, x):
    for p, v in zip(params, x):
        spec = p.set(spec, float(v))
    return spec


def ee_fit(ee, spec, params, runs=None, scan: bool = True, max_evaluations: int = 15):
    """Fit ``params`` (effects.Param) to the equation error on ``runs``; (spec, cost).

    The first parameter is scanned on a grid over its ``scan`` range (if any) first.
    """
    params = list(params)
    x0 = np.array([p.get(spec) for p in params], dtype=float)
    if scan and params[0].scan:
        x0[0] = _scan_start(ee, spec, params, x0, runs)
    lo = np.array([p.lower for p in params])
    hi = np.array([p.upper for p in params])
    x0 = np.clip(x0, lo, hi)
    scale = np.array([p.step for p in params]) * 10.0

    def fun(x):
        try:
            r = ee.residuals(_apply(params, spec, x), runs).ravel()
        except (ValueError, RuntimeError, FloatingPointError):
            return np.full(ee_size(ee, runs), 1e3)
        return np.where(np.isfinite(r), r, 1e3)

    # bounds strictly containing x0 (least_squares needs lo < x0 < hi)
    lo_b = np.where(np.isfinite(lo), np.minimum(lo, x0 - 1e-12), -np.inf)
    hi_b = np.where(np.isfinite(hi), np.maximum(hi, x0 + 1e-12), np.inf)
    res = least_squares(fun, x0, bounds=(lo_b, hi_b), x_scale=scale, diff_step=None, max_nfev=max_evaluations,
                        method="trf", xtol=1e-6, ftol=1e-8)
    fitted = _apply(params, spec, res.x)
    return fitted, ee.cost(fitted, runs)


def scan_grid(lo: float, hi: float, n: int = SCAN_POINTS) -> np.ndarray:
    """Linear grid over [lo, hi]; from zero, zero and a geometric grid (small values matter too)."""
    if lo == 0.0 and hi > 0.0:
        return np.concatenate([[0.0], np.geomspace(hi * 1e-3, hi, n - 1)])
    return np.linspace(lo, hi, n)


def _scan_start(ee, spec, params, x0, runs) -> float:
    """Best start for the first parameter: grid scan, plus the linearised (signature) estimate."""
    p = params[0]

    def cost_at(v):
        x = x0.copy()
        x[0] = v
        try:
            c = ee.cost(_apply(params, spec, x), runs)
        except (ValueError, RuntimeError, FloatingPointError):
            return math.inf
        return c if math.isfinite(c) else math.inf

    trial = list(scan_grid(*p.scan)) + [x0[0]]
    try:
        step = p.step if x0[0] + p.step <= p.upper else -p.step
        r0 = ee.residuals(_apply(params, spec, x0), runs)
        x1 = x0.copy()
        x1[0] += step
        sig = (ee.residuals(_apply(params, spec, x1), runs) - r0) / step
        trial.append(float(np.clip(x0[0] - np.sum(sig * r0) / max(np.sum(sig * sig), 1e-300), p.lower, p.upper)))
    except (ValueError, RuntimeError, FloatingPointError):
        pass
    costs = [cost_at(v) for v in trial]
    best = trial[int(np.argmin(costs))]
    if best == p.lower == 0.0:
        best = scan_grid(*p.scan)[1]  # start just inside a bound at zero (the fit can come back)
    return best


def ee_size(ee, runs) -> int:
    n = len(ee.cycles) if runs is None else len(list(runs))
    return n * ee.n_points


def held_out_share(ee, spec, params, folds: int = 2, start_spec=None,
                   baseline_params=()) -> float:
    """Share of the held-out equation error a candidate removes (fit on the other folds).

    ``params``: the candidate's parameters followed by ``baseline_params``, those already
    in the model; both are fitted on the training folds, and so is the baseline (the
    model without the candidate, its parameters refit alone), so the share measures the
    candidate only.  ``start_spec``: where each fold's local fit starts (e.g. the
    all-runs fit, so that the folds need no grid scan of their own).
    """
    n = len(ee.cycles)
    base = spec if start_spec is None else start_spec
    baseline_params = list(baseline_params)
    if n < 2:
        ref = ee_fit(ee, spec, baseline_params, scan=False)[0] if baseline_params else spec
        return 1.0 - ee.cost(ee_fit(ee, base, params, scan=start_spec is None)[0]) / ee.cost(ref)
    folds = min(folds, n)
    fold_of = np.arange(n) % folds
    before, after = 0.0, 0.0
    for k in range(folds):
        train = [i for i in range(n) if fold_of[i] != k]
        test = [i for i in range(n) if fold_of[i] == k]
        # folds start from the all-runs fit: a short local refit is enough
        fitted, _ = ee_fit(ee, base, params, runs=train, scan=start_spec is None, max_evaluations=8)
        ref = (ee_fit(ee, spec, baseline_params, runs=train, scan=False, max_evaluations=8)[0]
               if baseline_params else spec)
        before += ee.cost(ref, test) * len(test)
        after += ee.cost(fitted, test) * len(test)
    return 1.0 - after / before if before > 0 else 0.0


class _Screen:
    """One windowed simulation per candidate at its equation-error estimate; the promised gain
    is the drop of S there or the best along the line to it (1-D Gauss-Newton on the
    residual vectors: a secant form of the score test), scaled to the whole records."""

    def __init__(self, oe_fast, spec, n_samples):
        self.oe_fast, self.spec = oe_fast, spec
        (self.S0, preds), = oe_fast.evaluate([spec], strict=True)
        self.r0 = oe_fast.residual(preds)
        self.scale = n_samples / oe_fast.n_samples

    def promise(self, cand, fitted) -> float:
        trial = cand.apply(self.spec, [p.get(fitted) for p in cand.params])
        (S1, preds), = self.oe_fast.evaluate([trial])
        if not math.isfinite(S1):
            return 0.0  # the model cannot be simulated at the estimate
        d = self.oe_fast.residual(preds) - self.r0
        r0 = self.r0
        line = float((r0 @ d) ** 2 / (d @ d)) if (d @ d) > 0 and (r0 @ d) < 0 else 0.0
        return max(self.S0 - S1, line) * self.scale


def _backward_elimination(oe, score, spec_start, spec, S, preds, accepted, final_refit, final_params, progress,
                          held_out=None):
    """After the joint refit, take out every accepted candidate the model no longer needs.

    An effect accepted early can lose its job once later ones are in (a viscous force that
    stood in for friction before the friction came): the joint refit then drives it to its
    null value, or leaves it where taking it out costs less than the threshold.  Each one,
    in the order of the smallest loss, is put back to its value in the starting model (the
    parameters it shares with another accepted effect stay) and removed when the loss in S
    is within max(p ln N, KAPPA N).  Returns the (possibly smaller) model and its refit
    statistics without the removed parameters.  ``held_out``: (model, params, predictions) -> the
    cross-validation's HeldOut; an effect whose removal leaves the held-out error no worse is
    removed too (it must lower the error on runs it was not fitted to)."""
    while len(accepted) > 1:
        trials = []
        for dec in accepted:
            cand = dec.candidate
            shared = {p.key for d in accepted if d is not dec for p in d.candidate.params}
            own = [p for p in cand.params if p.key not in shared]
            if not own:
                continue
            if _removal_clearly_costs(final_refit, final_params, own, spec, spec_start, score, oe):
                continue
            trial = spec
            for p in own:
                trial = p.set(trial, p.get(spec_start))
            (S_w, preds_w), = oe.evaluate([trial])
            loss = score.S(S_w, preds_w) - score.S(S, preds)
            trials.append((loss, dec, own, trial, S_w, preds_w))
        if not trials:
            break
        loss, dec, own, trial, S_w, preds_w = min(trials, key=lambda t: t[0])
        thr = gain_threshold(score.N, len(own))
        held_loss = None
        if held_out is not None and math.isfinite(loss) and loss > thr:
            keep = [p for p in final_params if p.key not in {q.key for q in own}]
            held_loss = held_out(trial, keep, preds_w).total - held_out(spec, final_params, preds).total
        if not (math.isfinite(loss) and (loss <= thr or (held_loss is not None and held_loss <= 0.0))):
            break
        why = (f"without it S changes by {loss:+.4g}, threshold {thr:.4g}" if held_loss is None else
               f"without it the held-out S changes by {held_loss:+.4g} (on all runs by {loss:+.4g})")
        progress(f"  {dec.candidate.key}: the joint refit no longer needs it ({why}): removed")
        accepted.remove(dec)
        dec.accepted = False
        dec.note = (f"added, then removed: after the joint refit of every accepted parameter the model without it "
                    f"is as good ({why}); the effects added after it explain what it stood in for")
        spec, S, preds = trial, S_w, preds_w
        keep = [i for i, p in enumerate(final_params) if p.key not in {q.key for q in own}]
        if final_refit is not None and len(keep) < len(final_params):
            J = None if final_refit.jacobian is None else np.asarray(final_refit.jacobian)[:, keep]
            final_refit = replace(final_refit, spec=spec, S=S, predictions=preds,
                                  values=[final_refit.values[i] for i in keep],
                                  std_errors=[final_refit.std_errors[i] for i in keep], jacobian=J)
            final_params = [final_params[i] for i in keep]
    return spec, S, preds, final_refit, final_params


REMOVAL_SCREEN = 10.0  # a removal the refit's local model prices at this many thresholds is not simulated


def _removal_clearly_costs(final_refit, final_params, own, spec, spec_start, score, oe) -> bool:
    """Does the joint refit's own local model already say that taking ``own`` out costs far more
    than the threshold?  Gauss-Newton: putting the parameters back by dx (the others held)
    raises S by about |J dx|^2 (J: the last refit's Jacobian of the normalised residual, on
    the refit's windows, scaled to the decision's N).  Only a removal priced below
    REMOVAL_SCREEN thresholds is simulated: an effect the later ones made redundant sits near
    its null value, where |J dx| is small."""
    if final_refit is None or getattr(final_refit, "jacobian", None) is None:
        return False
    keys = [p.key for p in final_params]
    try:
        cols = [keys.index(p.key) for p in own]
    except ValueError:
        return False
    J = np.asarray(final_refit.jacobian)
    dx = np.array([p.get(spec_start) - p.get(spec) for p in own])
    n_rows = J.shape[0]
    if n_rows == 0 or not np.all(np.isfinite(dx)):
        return False
    predicted = float(np.sum((J[:, cols] @ dx) ** 2)) * score.N / n_rows
    return predicted > REMOVAL_SCREEN * gain_threshold(score.N, len(own))


class _Score:
    """The S and N that decisions compare: held-out time.  The refits see each record's end
    only (its last max(0.5 s, 4 periods)); a decision (a candidate's gain, one rival against
    another, a removal) is scored on each record's beginning, which no refit saw (issue 7
    point 3: candidates compared in simulation on held-out data; with a single run, that is
    the only data a run can hold out).  A run whose beginning is shorter than
    MIN_HELD_OUT_S or four periods has no held-out part and is scored whole; when no run
    has one, decisions use the whole records."""

    def __init__(self, oe, oe_fast):
        self.oe = oe
        self.mask = None
        self.runs_held_out = 0
        parts = []
        for y, y_window, ri in zip(oe.targets, oe_fast.targets, oe.run_inputs):
            first = int(y.size - y_window.size)
            span = float(ri.time_s[first] - ri.time_s[0]) if first > 0 else 0.0
            keep = np.ones(y.size, dtype=bool)
            if span >= max(MIN_HELD_OUT_S, 4.0 / ri.frequency_hz):
                keep[first:] = False
                self.runs_held_out += 1
            parts.append(keep)
        if self.runs_held_out:
            self.mask = np.concatenate(parts)

    @property
    def held_out(self) -> bool:
        return self.mask is not None

    @property
    def N(self) -> int:
        return self.oe.n_samples if self.mask is None else int(np.count_nonzero(self.mask))

    def S(self, S_whole: float, predictions) -> float:
        if self.mask is None or not math.isfinite(S_whole) or isinstance(predictions, Exception):
            return S_whole
        r = self.oe.residual(predictions)[self.mask]
        return float(r @ r)

    def describe(self) -> str:
        n = len(self.oe.runs)
        if self.mask is None:
            return "whole records (no record is long enough to hold out its beginning; the refits score each end)"
        if n == 1:
            return f"the record's first {self.N} samples, which the refits (on its end) never see"
        whole = n - self.runs_held_out
        return (f"each record's beginning, which the refits (on each end) never see: {self.N} samples of "
                f"{self.runs_held_out} runs" + (f", and {whole} run(s) too short to hold out, scored whole" if whole
                                                 else ""))


class _WholeScore:
    """Decisions of the frequency-domain selection: S on every observation (a steady state has no
    window the refits leave out); what is held out is whole runs (cross_validation)."""

    held_out = False

    def __init__(self, cost, cv):
        self.cost, self.cv = cost, cv
        self.N = cost.n_samples

    def S(self, S_whole: float, predictions) -> float:
        return S_whole

    def describe(self) -> str:
        return ("the frequency domain (each run's measured harmonics against harmonic balance); held out: "
                + self.cv.describe())


def joint_params(first, then) -> list:
    """``first`` followed by the parameters of ``then`` not already in it, by key: two effects
    that share a parameter (relative and absolute friction share the smoothed sgn's
    v_s, one field of the model) refit it once, not as two columns of one direction."""
    out = list(first)
    keys = {p.key for p in out}
    for p in then:
        if p.key not in keys:
            out.append(p)
            keys.add(p.key)
    return out


def physics_check(cand, spec_before, res, preds_null, oe, ee) -> tuple:
    """(passes, note): the candidate's signature across runs (physics_checks)."""
    n = len(cand.params)
    bound = pc.at_bound(cand.params, res.values[:n], cand.values(spec_before))
    if bound:
        return False, f"{', '.join(bound)} ends on the bound of its physical range"
    kind = getattr(cand, "signature", "")
    if kind == "delay":
        if isinstance(preds_null, Exception):
            return False, "the model without the delay cannot be simulated"
        fd = pc.phase_errors(oe.runs, preds_null)
        ok, note, _ = pc.delay_signature([a for a, _ in fd], [b for _, b in fd], sensor_delay_s(res.spec))
        return ok, note
    if kind == "gain":
        if isinstance(preds_null, Exception):
            return False, "the model without the gain cannot be simulated"
        return pc.gain_signature(oe.runs, preds_null, sensor_gain(res.spec))
    if kind == "resonance":
        ok, note, _ = pc.resonance_signature(describing_functions(ee, spec_before), describing_functions(ee, res.spec),
                                             spec_before.mass_kg, res.spec.mass_kg)
        return ok, note
    if kind == "friction":
        rows = describing_functions(ee, spec_before)
        v = [r["relative_velocity_amplitude_m_s"] for r in rows]
        spread = max(v) / max(min(v), 1e-300) if v else 1.0
        return pc.friction_signature(damping_law_fit(rows), len(rows), spread)
    return True, ""


def refit_and_score(oe, oe_fast, spec, params, start=None, progress=None):
    """Refit ``params`` on the windowed objective, then score the result on whole records.

    Returns the RefitResult with ``S`` and ``predictions`` replaced by the whole-record ones.
    """
    res = oe_fast.refit(spec, params, start=start, progress=progress)
    if oe_fast is oe:  # the frequency domain: the refit's objective is the whole one
        return res
    (S, preds), = oe.evaluate([res.spec], strict=True)
    res.S, res.predictions = S, preds
    return res


# -------------------------------------------------------------- decisions
@dataclass
class Decision:
    """What happened to one candidate."""

    candidate: object  # effects.Candidate
    held_out_share: float | None = None
    ee_values: list | None = None
    tested: bool = False
    accepted: bool = False
    S_before: float | None = None
    S_after: float | None = None
    threshold: float | None = None
    values: list | None = None
    std_errors: list | None = None
    note: str = ""
    screen_gain: float | None = None
    physics: str = ""  # what the physics check found (physics_checks)
    held_out_S_before: float | None = None  # cross-validation by whole runs: held-out S without it ...
    held_out_S_after: float | None = None  # ... and with it (each fold's parameters refit on the other folds)

    @property
    def held_out_gain(self):
        if self.held_out_S_before is None or self.held_out_S_after is None:
            return None
        return self.held_out_S_before - self.held_out_S_after

    @property
    def gain(self):
        if self.S_before is None or self.S_after is None:
            return None
        return self.S_before - self.S_after

    def as_dict(self) -> dict:
        c = self.candidate
        d = {"candidate": c.name, "acts_on": c.acts_on, "kind": c.kind, "accepted": self.accepted,
             "equation_error_held_out_share": _round(self.held_out_share),
             "screened_gain": _round(self.screen_gain), "tested_in_simulation": self.tested}
        if self.tested:
            d.update({"output_error_before": _round(self.S_before), "output_error_after": _round(self.S_after),
                      "gain": _round(self.gain), "threshold": _round(self.threshold)})
            d["parameters"] = {p.key: v for p, v in zip(c.params, self.values)}
            d["standard_errors"] = {p.key: v for p, v in zip(c.params, self.std_errors)}
            if self.held_out_gain is not None:
                d.update({"held_out_output_error_before": _round(self.held_out_S_before),
                          "held_out_output_error_after": _round(self.held_out_S_after),
                          "held_out_gain": _round(self.held_out_gain)})
        elif self.ee_values is not None:
            d["equation_error_estimate"] = {p.key: v for p, v in zip(c.params, self.ee_values)}
        if self.note:
            d["note"] = self.note
        if self.physics:
            d["physics_check"] = self.physics
        return d


def _round(v, digits=6):
    if v is None:
        return None
    return float(f"{v:.{digits}g}")


@dataclass
class SelectionResult:
    spec: object  # the selected RigModel
    S: float
    predictions: list
    accepted: list = field(default_factory=list)  # Decisions, in order of acceptance
    decisions: list = field(default_factory=list)  # every candidate's Decision
    simulations: int = 0
    final_refit: object = None  # the RefitResult of the last accepted round: every accepted parameter, jointly
    params: list = field(default_factory=list)  # the Params of that refit, in its order
    held_out_samples: int | None = None  # the held-out samples decisions were judged on (None: whole records)
    held_out: str = ""  # what decisions were judged on (_Score.describe)
    cross_validation: object = None  # the CrossValidation of the frequency-domain selection (None: time domain)


def forward_selection(ee, oe, spec, candidates, S_start: float, predictions_start,
                      fixed_params=(), progress=lambda msg: None, max_rounds: int = MAX_ROUNDS) -> SelectionResult:
    """Add candidates one at a time while the simulation's gain exceeds the noise threshold.

    ``fixed_params``: parameters already in the model (e.g. from a static test) that are
    refit together with every new one.  The selection stops when the output error is
    within the threshold of the noise floor (S - N below it: no gain can pass), when no
    candidate removes anything from the held-out equation error, or when the best
    candidates of a round (at most MAX_TRIALS_PER_ROUND, in their equation-error order)
    all fail the noise test.
    """
    remaining = list(candidates)
    spec_start = spec
    accepted = []
    decisions = {c.key: Decision(c) for c in remaining}
    S_cur, preds_cur = S_start, predictions_start
    params_in_model = list(fixed_params)
    N = oe.n_samples
    sims0 = _evaluations(oe)
    oe_fast = oe.windowed(REFIT_WINDOW_S, REFIT_RUN_IN_S)
    cv = CrossValidation(oe) if hasattr(oe, "observations") else None
    score = _WholeScore(oe, cv) if cv is not None else _Score(oe, oe_fast)
    progress(f"  decisions are judged on {score.describe()}")
    held_cache = {}

    def held_out(model, params, predictions):
        """Held-out S (cross-validation) of ``model`` with ``params`` refit without each fold."""
        key = (id(model), tuple(p.key for p in params))
        if key not in held_cache:
            held_cache[key] = cv.held_out(model, params, predictions)
        return held_cache[key]
    stop_note = ""
    final_refit, final_params = None, []
    for _ in range(max_rounds):
        if not remaining:
            break
        if STOP_AT_NOISE_FLOOR and S_cur - N <= gain_threshold(N, 1):
            stop_note = (f"not added: the output error is at the noise floor (S {S_cur:.6g} for N = {N} samples); "
                         "no effect can gain more than the threshold")
            progress(f"  S = {S_cur:.6g} is within the threshold of the noise floor N = {N}: stop")
            break
        ranked = []
        for cand in remaining:
            # the candidate's parameter first (it is scanned), then those already in the model
            joint = joint_params(cand.params, params_in_model)
            try:
                fitted, _ = ee_fit(ee, spec, joint)
                share = held_out_share(ee, spec, joint, start_spec=fitted, baseline_params=params_in_model)
            except (ValueError, RuntimeError, FloatingPointError) as exc:
                # an infeasible candidate (e.g. a mass the stack cannot carry) is a rejected one
                decisions[cand.key].note = f"not added: the model with it has no solution ({exc})"
                progress(f"  equation error, {cand.key:22s}: infeasible ({exc})")
                continue
            dec = decisions[cand.key]
            dec.held_out_share = share
            dec.ee_values = [p.get(fitted) for p in cand.params]
            ranked.append((share, cand, fitted))
            progress(f"  equation error, {cand.key:22s}: held-out share {share:+.3f}, estimate "
                     + ", ".join(f"{p.key} = {v:.5g}" for p, v in zip(cand.params, dec.ee_values)))
        ranked = sorted((r for r in ranked if r[0] > MIN_HELD_OUT_SHARE), key=lambda r: -r[0])
        if not ranked:
            progress("  no candidate removes anything from the held-out equation error: stop")
            break
        added = False
        trials = 0
        screen = _Screen(oe_fast, spec, N) if S_cur - N < SCREEN_BELOW * gain_threshold(N, 1) else None
        while ranked and trials < MAX_TRIALS_PER_ROUND and not added:
            if screen is not None:
                share, cand, fitted = ranked[0]
                promise = screen.promise(cand, fitted)
                dec = decisions[cand.key]
                dec.screen_gain = promise
                thr = gain_threshold(N, len(cand.params))
                progress(f"  screen {cand.name:22s}: promised gain {promise:.5g} (threshold {thr:.5g})")
                if promise < SCREEN_FRACTION * thr:
                    dec.note = (f"not added: a simulation at its equation-error estimate promises a gain of at "
                                f"most {promise:.4g}, within the noise (threshold {thr:.4g})")
                    ranked = ranked[1:]
                    continue
            best_share = ranked[0][0]
            contenders = [ranked[0]] + [r for r in ranked[1:MAX_RIVALS] if r[0] >= RUNNER_UP_RATIO * best_share]
            ranked = ranked[len(contenders):]
            trials += len(contenders)
            results = []
            for share, cand, fitted in contenders:
                params = joint_params(cand.params, params_in_model)
                start = [p.get(fitted) for p in params]
                progress(f"  simulation refit with {cand.name} ({', '.join(p.key for p in params)})")
                try:
                    res = refit_and_score(oe, oe_fast, spec, params, start, progress)
                except SimulationError as exc:
                    # from its equation-error estimate the model cannot be simulated: not added
                    decisions[cand.key].note = f"not added: the refit could not simulate the model ({exc})"
                    progress(f"  {cand.name}: refit failed: {exc}")
                    continue
                # the gain is the candidate's own: against the refit model with the candidate
                # put back to its null value (the parameters already in the model keep their
                # new values, so their own improvement is not counted as the candidate's)
                (S_null, preds_null), = oe.evaluate([cand.apply(res.spec, cand.values(spec))])
                dec = decisions[cand.key]
                ok, why = physics_check(cand, spec, res, preds_null, oe, ee)
                dec.physics = why
                S_before_dec = min(score.S(S_cur, preds_cur), score.S(S_null, preds_null))
                S_after_dec = score.S(res.S, res.predictions)
                if not ok:
                    dec.tested = True
                    dec.S_before, dec.S_after = S_before_dec, S_after_dec
                    dec.threshold = gain_threshold(score.N, len(cand.params))
                    dec.values = res.values[:len(cand.params)]
                    dec.std_errors = res.std_errors[:len(cand.params)]
                    dec.note = f"not added: its physics does not fit: {why}"
                    progress(f"  {cand.name}: rejected on physics: {why}")
                    continue
                dec.tested = True
                dec.S_before, dec.S_after = S_before_dec, S_after_dec
                dec.threshold = gain_threshold(score.N, len(cand.params))
                dec.values = res.values[:len(cand.params)]
                dec.std_errors = res.std_errors[:len(cand.params)]
                if cv is not None and cv.available:
                    without = held_out(spec, params_in_model, preds_cur)
                    with_it = held_out(res.spec, params, res.predictions)
                    dec.held_out_S_before, dec.held_out_S_after = without.total, with_it.total
                results.append((res, cand))
                progress(f"  {cand.name}: S {dec.S_before:.6g} -> {dec.S_after:.6g} (gain {dec.gain:.6g}, threshold "
                         f"{dec.threshold:.6g}; N = {score.N}{', held-out time' if score.held_out else ''})"
                         + (f"; held out {dec.held_out_S_before:.6g} -> {dec.held_out_S_after:.6g}"
                            if dec.held_out_gain is not None else ""))
            if not results:
                for _, cand, _ in contenders:
                    remaining.remove(cand)
                continue
            # rivals are compared on held-out runs where there are any
            results.sort(key=lambda rc: (decisions[rc[1].key].held_out_S_after
                                         if decisions[rc[1].key].held_out_gain is not None
                                         else decisions[rc[1].key].S_after))
            best_res, best_cand = results[0]
            dec = decisions[best_cand.key]
            for res, cand in results:
                d = decisions[cand.key]
                if d.gain <= d.threshold:
                    d.note = (f"not added: its gain {d.gain:.6g} is within the noise (threshold {d.threshold:.6g} "
                              f"= max(p ln N, {KAPPA:g} N), N = {score.N}"
                              f"{' samples of held-out time' if score.held_out else ''})")
                elif d.held_out_gain is not None and d.held_out_gain <= 0.0:
                    d.note = (f"not added: it does not lower the held-out error (runs it was not fitted to: S "
                              f"{d.held_out_S_before:.6g} without it, {d.held_out_S_after:.6g} with it; "
                              f"{score.cv.describe()})")
            if dec.gain > dec.threshold and (dec.held_out_gain is None or dec.held_out_gain > 0.0):
                added = True
                dec.accepted = True
                dec.note = ""
                if len(results) > 1:
                    other_res, other = results[1]
                    S_other, S_best = decisions[other.key].S_after, dec.S_after
                    if S_other - S_best < dec.threshold:
                        dec.note = (f"{other.name} fits almost as well (S {S_other:.6g} against "
                                    f"{S_best:.6g}, a difference within the threshold {dec.threshold:.6g}): "
                                    "these data do not tell them apart")
                        decisions[other.key].note = f"fits almost as well as {best_cand.name}; not added"
                        remaining.remove(other)
                    else:
                        decisions[other.key].note = ""  # tried again in the next round
                accepted.append(dec)
                remaining.remove(best_cand)
                spec = best_res.spec
                S_cur, preds_cur = best_res.S, best_res.predictions
                final_refit, final_params = best_res, joint_params(best_cand.params, params_in_model)
                params_in_model = joint_params(params_in_model, best_cand.params)
                # refit values of the parameters accepted earlier move with the new one
                for earlier in accepted[:-1]:
                    earlier.values = [p.get(spec) for p in earlier.candidate.params]
            else:
                for _, cand in results:
                    remaining.remove(cand)
        if not added:
            break
    if len(accepted) > 1:
        spec, S_cur, preds_cur, final_refit, final_params = _backward_elimination(
            oe, score, spec_start, spec, S_cur, preds_cur, accepted, final_refit, final_params, progress,
            held_out if cv is not None and cv.available else None)
    for d in decisions.values():
        if d.tested and not d.accepted and not d.note:
            d.note = (f"not added: in simulation it reached S {d.S_after:.6g}, behind the candidate added in its "
                      "round; the later rounds did not rank it among their contenders again")
        if not d.tested and not d.note:
            if stop_note:
                d.note = stop_note
            elif d.held_out_share is not None and d.held_out_share <= MIN_HELD_OUT_SHARE:
                d.note = f"not added: it removes nothing from the held-out equation error ({d.held_out_share:+.1%})"
            else:
                d.note = "not added: candidates ranked higher failed the noise test and the selection stopped"
    return SelectionResult(spec, S_cur, preds_cur, accepted, list(decisions.values()),
                           _evaluations(oe) - sims0, final_refit, final_params,
                           score.N if score.held_out else None, score.describe(), cv)
