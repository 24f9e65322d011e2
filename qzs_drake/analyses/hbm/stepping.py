"""A stepped sweep by harmonic balance: what a stepped sine does, one Newton solve per frequency.

A stepped sine carries its orbit from one frequency to the next and settles on whatever stable orbit
that leads to.  :func:`stepped_sweep_rows` does the same with harmonic-balance solutions (Krack &
Gross 2019, Sec. 4.1, natural parameter continuation; Seydel 2010, Ch. 7 for the branch switching):

* the orbit of the previous row is carried to the next frequency by Newton at fixed frequency
  (a secant predictor; the step halved where Newton needs more than ``MAX_ITERATIONS`` iterations);
* its Floquet multipliers (:func:`~qzs_drake.analyses.hbm.floquet.floquet`, the Magnus monodromy)
  say whether the sweep stays on it;
* where it has lost stability through -1 (a real multiplier below -1: a period doubling passed) the
  sweep goes onto the period-2 orbit: Newton in the omega/2 basis from the embedded period-1 orbit
  plus the sub-harmonic direction (the null vector of the Jacobian's sub-harmonic block,
  :func:`~qzs_drake.analyses.hbm.bifurcations.switch_direction`) at growing amplitudes, or else the
  doubling located, the period-2 branch switched onto there and followed through its folds
  (:func:`period_two_through_bifurcation`);
* where it cannot be carried (a fold: Newton fails however short the step), the branch is followed
  through its folds by pseudo-arclength continuation until it reaches the frequency again
  (:func:`through_folds`: the far branch of a hysteresis loop, where a stepped sine jumps);
* where that fails or the orbit lost stability otherwise, the sweep jumps to the stable orbits found
  from rest, from the last period-1 orbit and (leaving a period-2 orbit) from its period-1 part, the
  one nearest in the output's first harmonic to the previous row's;
* a period-2 orbit whose sub-harmonic content has vanished is carried on as period-1.

Each row is :func:`~qzs_drake.analyses.hbm.rows.solution_row` of the orbit the sweep is on, with the
multipliers already computed.  What this cannot settle -- no stable periodic orbit found (a
period-doubling cascade), a row the model says needs the time domain (seat contact, lift-off, node
snaps) -- is answered by the time-domain fallback when one is given (the Drake stepped sine from the
sweep's state; past rows with no stable periodic orbit harmonic balance resumes only at a frequency where
its orbit gives the stepped sine's answer, ``RESUME_DB``: coexisting orbits), else makes it return None: the caller then answers from the continued branches
(:func:`~qzs_drake.analyses.hbm.sweep.hbm_sweep`).
The cost is about the bare solve's: 2-4 Newton iterations and one monodromy per row.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from qzs_drake.analyses.hbm.bifurcations import locate, subharmonic_norm, switch_direction
from qzs_drake.analyses.hbm.continuation import ContinuationSettings, continue_curve, correct
from qzs_drake.analyses.hbm.floquet import floquet
from qzs_drake.analyses.hbm.harmonic_balance import HarmonicBalance, NewtonFailure, solve_from_rest
from qzs_drake.analyses.hbm.rows import RowSettings, solution_row, time_domain_row
from qzs_drake.checks import RangeWarning

MAX_ITERATIONS = 12  # Newton iterations per step before the step is halved (sooner if the residual grows)
SLOW_AFTER = 4  # Newton iterations after which each must cut the residual tenfold
QUADRATIC_STEP = 1e-6  # a Newton step this small (relative) is accepted without another evaluation (error ~1e-12)
SWITCH_STEP = 0.05  # scaled length of the first step onto the period-2 branch (branches.SWITCH_STEP)
RESUME_DB = 0.05  # harmonic balance resumes after time-domain rows where it gives the stepped sine's answer
FOLD_POINTS = 400  # continuation points allowed to get through the folds between two rows
# the detours' continuation (no stability sampled on the way: longer steps than the branches' 0.05-0.3)
DETOUR = ContinuationSettings(ds_initial=0.2, ds_max=1.0, max_points=FOLD_POINTS)
MAX_PREDICTED = 0.5  # largest predicted change of the unknowns per step, relative to max(1, |y|)
MIN_STEP_FRACTION = 1.0 / 64.0  # of the frequency step: below it the orbit cannot be carried (a fold)
SWITCH_AMPLITUDES = (0.03, 0.1, 0.3, 1.0)  # sub-harmonic start amplitudes, x max(1, |y|) (scaled unknowns)
COLLAPSED = 1e-6  # sub-harmonic content (relative) below which a period-2 orbit is period-1
SUBHARMONIC = 1e-3  # ... above which a solution of the omega/2 problem is a period-2 orbit


def _plan(freqs_hz, direction):
    freqs = sorted(float(f) for f in freqs_hz)
    return ([("up", f) for f in freqs] if direction in ("up", "both") else []) + \
        ([("down", f) for f in reversed(freqs)] if direction in ("down", "both") else [])


def newton_at(hb: HarmonicBalance, y0, lam, tol: float = 1e-10, max_iterations: int = MAX_ITERATIONS,
              patient: bool = False):
    """Newton at fixed lambda from y0; returns (y, dy/dlambda) -- the slope of the solution curve,
    -J^-1 dr/dlambda, from the last Jacobian: the next step's predictor -- or raises NewtonFailure, early
    where the residual grows twice running or stops falling quadratically after ``SLOW_AFTER`` iterations
    (the start is outside the basin; ``patient``: only after ``max_iterations``, for a crude start such as a
    branch switch's).  Converged when the residual is below ``tol`` or after a step below
    ``QUADRATIC_STEP`` relative (its error is about the step squared; the continuation's ``quadratic_step``).
    The model's range warnings of trial iterates are
    silenced (a row reports its own orbit's)."""
    y = np.array(y0, dtype=float)
    g_prev, growing = math.inf, 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RangeWarning)
        for it in range(max_iterations + 1):
            r, J, r_lam = hb.residual(y, lam)
            g = float(np.abs(r).max())
            if not math.isfinite(g):
                raise NewtonFailure(f"non-finite residual at iteration {it + 1}")
            if g <= tol and it > 0:
                break
            growing = growing + 1 if g > g_prev else 0
            slow = it >= SLOW_AFTER and g > 0.1 * g_prev  # not converging quadratically by now: outside the basin
            if (not patient and (growing >= 2 or slow)) or it == max_iterations:
                raise NewtonFailure(f"no convergence in {it} iterations (residual {g:.3g})")
            g_prev = g
            try:
                dy = np.linalg.solve(J, -r)
            except np.linalg.LinAlgError:
                raise NewtonFailure(f"singular Jacobian at iteration {it + 1}") from None
            y += dy
            step = np.abs(dy).max() / max(1.0, np.abs(y).max())
            if step <= QUADRATIC_STEP:  # quadratic convergence: the error is about the step squared
                break
        try:
            slope = np.linalg.solve(J, -r_lam)
        except np.linalg.LinAlgError:
            slope = None
    return y, slope


def carry(hb: HarmonicBalance, y0, lam0, lam, slope=None, tol: float = 1e-10):
    """The orbit y0 at lam0 carried to lam by Newton at fixed frequency, in steps (predictor: y0 + slope
    (lam - lam0), ``slope`` = dy/dlambda at y0 when given); returns (y, slope at y) or None where the step
    would have to shrink below ``MIN_STEP_FRACTION`` of lam - lam0 (a fold in between)."""
    span = lam - lam0
    if span == 0.0:
        return np.array(y0, dtype=float), slope
    step, y, at = span, np.array(y0, dtype=float), float(lam0)
    while at != lam:
        if slope is not None:  # a predicted change beyond MAX_PREDICTED of the orbit: a shorter step
            change = float(np.abs(slope).max()) * abs(step)
            limit = MAX_PREDICTED * max(1.0, float(np.abs(y).max()))
            if change > limit:
                step = step * max(MIN_STEP_FRACTION * 2.0, limit / change)
        target = lam if abs(lam - at) <= abs(step) * (1.0 + 1e-12) else at + step
        guess = y if slope is None else y + (target - at) * slope
        try:
            y_new, slope_new = newton_at(hb, guess, target, tol)
        except NewtonFailure:
            step = 0.5 * min(abs(step), abs(target - at)) * np.sign(span)
            if abs(step) < abs(span) * MIN_STEP_FRACTION:
                return None
            continue
        y, at, slope = y_new, target, slope_new
        step = min(abs(span), 2.0 * abs(step)) * np.sign(span)
    return y, slope


def through_folds(hb: HarmonicBalance, y0, lam0, lam, lam_bounds, tol: float = 1e-10):
    """Where :func:`carry` stops at a fold: the branch followed from (y0, lam0) by pseudo-arclength continuation
    (:func:`~qzs_drake.analyses.hbm.continuation.continue_curve`, through its folds) until it first reaches lam
    again, within ``lam_bounds`` (lo, hi); the solution there (y, slope), or None.  A simple hysteresis loop:
    past the first fold the curve runs back on the unstable middle branch, turns at the second and reaches lam
    on the far branch, the orbit a stepped sine jumps to."""
    sign = 1.0 if lam >= lam0 else -1.0

    def reached(curve):
        return "reached" if (curve.lam[-1] - lam) * sign >= 0.0 else ""

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RangeWarning)
        curve = continue_curve(hb, y0, lam0, lam_bounds[0], lam_bounds[1], sign,
                               DETOUR, stop=reached)
    if curve.stopped != "reached" or len(curve.lam) < 2:
        return None
    (ya, la), (yb, lb) = (curve.y[-2], curve.lam[-2]), (curve.y[-1], curve.lam[-1])
    w = (lam - la) / (lb - la) if lb != la else 1.0
    try:
        return newton_at(hb, (1.0 - w) * ya + w * yb, lam, tol, 30, patient=True)
    except NewtonFailure:
        return None


def _relative_subharmonic(hb, y) -> float:
    return subharmonic_norm(hb, y) / max(1e-300, float(np.linalg.norm(y)))


def _first_harmonic(hb, y, lam) -> complex:
    c = hb.signal_coefficients(hb.model.output_signal, y, lam)
    nu = hb.subharmonic
    return complex(c[2 * nu - 1], c[2 * nu])


def period_two(hb1: HarmonicBalance, y1, lam, tol: float = 1e-10):
    """A stable period-2 orbit (hb2, y2, floquet, slope) at lam near the period-1 orbit y1 (unstable through
    -1), or None: Newton in the omega/2 basis from the embedded orbit plus the sub-harmonic direction at
    ``SWITCH_AMPLITUDES``."""
    hb2 = HarmonicBalance(hb1.model, hb1.amplitude_m, 2 * hb1.n_harmonics, 2 * hb1.subharmonic,
                          hb1.omega_ref_rad_s)
    y_star = hb2.unknowns_from(hb1, y1, 2)
    try:
        phi, _ = switch_direction(hb2, y_star, lam)
    except np.linalg.LinAlgError:
        return None
    scale = max(1.0, float(np.linalg.norm(y_star)))
    for a in SWITCH_AMPLITUDES:
        try:
            y2, slope = newton_at(hb2, y_star + a * scale * phi, lam, tol)
        except NewtonFailure:
            continue
        if _relative_subharmonic(hb2, y2) > SUBHARMONIC:
            fl = floquet(hb2, y2, lam)
            if fl.stable():
                return hb2, y2, fl, slope
    return None


def period_two_through_bifurcation(hb1: HarmonicBalance, y0, lam0, y1, lam, lam_bounds, tol: float = 1e-10):
    """A stable period-2 orbit at lam, where the period-1 orbit y0 at lam0 was stable and y1 at lam is not
    (through -1): the period doubling located between them
    (:func:`~qzs_drake.analyses.hbm.bifurcations.locate`), the period-2 branch switched onto there and
    followed by pseudo-arclength continuation, through its folds (a subcritical doubling's branch runs back
    first), until it reaches lam; (hb2, y2, floquet, slope) or None."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RangeWarning)
            bif = locate(hb1, np.append(y0, lam0), np.append(y1, lam), "period_doubling", 0, tolerance_hz=1e-3)
            hb2 = HarmonicBalance(hb1.model, hb1.amplitude_m, 2 * hb1.n_harmonics, 2 * hb1.subharmonic,
                                  hb1.omega_ref_rad_s)
            y_star = hb2.unknowns_from(hb1, bif.y, 2)
            phi, _ = switch_direction(hb2, y_star, bif.lam)
            z_star = np.append(y_star, bif.lam)
            t = np.append(phi, 0.0)
            z1, _ = correct(hb2, z_star + SWITCH_STEP * t, t)
    except (NewtonFailure, np.linalg.LinAlgError):
        return None
    if subharmonic_norm(hb2, z1[:-1]) < 0.1 * SWITCH_STEP:
        return None
    sign = 1.0 if lam >= lam0 else -1.0

    def stop(curve):
        if (curve.lam[-1] - lam) * sign >= 0.0:
            return "reached"
        return "rejoined" if _relative_subharmonic(hb2, curve.y[-1]) < SUBHARMONIC else ""

    secant = z1 - z_star
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RangeWarning)
        curve = continue_curve(hb2, z1[:-1], z1[-1], lam_bounds[0], lam_bounds[1],
                               settings=DETOUR, stop=stop,
                               initial_tangent=secant / np.linalg.norm(secant))
    if curve.stopped != "reached" or len(curve.lam) < 2:
        return None
    (ya, la), (yb, lb) = (curve.y[-2], curve.lam[-2]), (curve.y[-1], curve.lam[-1])
    w = (lam - la) / (lb - la) if lb != la else 1.0
    try:
        y2, slope = newton_at(hb2, (1.0 - w) * ya + w * yb, lam, tol, 30, patient=True)
    except NewtonFailure:
        return None
    if _relative_subharmonic(hb2, y2) < SUBHARMONIC:
        return None
    fl = floquet(hb2, y2, lam)
    return (hb2, y2, fl, slope) if fl.stable() else None


def period_one_part(hb1: HarmonicBalance, hb2: HarmonicBalance, y2) -> np.ndarray:
    """hb1's unknowns of the harmonics of y2 (an omega/2 solution) that are multiples of 2."""
    factor = hb2.subharmonic // hb1.subharmonic
    Q2 = hb2.coefficients(y2)
    Q1 = np.zeros((hb1.basis.size, hb1.n))
    Q1[0] = Q2[0]
    for k in range(1, min(hb1.n_harmonics, hb2.n_harmonics // factor) + 1):
        Q1[2 * k - 1], Q1[2 * k] = Q2[2 * factor * k - 1], Q2[2 * factor * k]
    if not hb1.s:
        return hb1.unknowns(Q1)
    Z2 = hb2.internal_coefficients(y2)
    Z1 = np.zeros((hb1.basis.size, hb1.s))
    Z1[0] = Z2[0]
    for k in range(1, min(hb1.n_harmonics, hb2.n_harmonics // factor) + 1):
        Z1[2 * k - 1], Z1[2 * k] = Z2[2 * factor * k - 1], Z2[2 * factor * k]
    return hb1.unknowns(Q1, Z1)


def _stable_at(hb, guesses, lam, tol):
    """Stable orbits of hb at lam Newton finds from ``guesses`` (duplicates dropped): [(hb, y, floquet, slope)]."""
    out = []
    for g in guesses:
        try:
            y, slope = newton_at(hb, g, lam, tol, 30, patient=True)
        except NewtonFailure:
            continue
        if hb.subharmonic > 1 and _relative_subharmonic(hb, y) < SUBHARMONIC:
            continue
        if any(o[0] is hb and np.linalg.norm(o[1] - y) < 1e-6 * max(1.0, np.linalg.norm(y)) for o in out):
            continue
        fl = floquet(hb, y, lam)
        if fl.stable():
            out.append((hb, y, fl, slope))
    return out


def _orbit_state(hb, y, lam) -> np.ndarray:
    """[q, q'] (and z) of the orbit at phase 0: where a time-domain row starts from."""
    E0 = hb.basis.uniform_synthesis(1)
    q, qd, _, _ = hb.orbit(y, lam, np.zeros(1), E0)
    state = np.concatenate([q[0], qd[0]])
    if hb.s:
        state = np.concatenate([state, hb.internal_orbit(y, lam, np.zeros(1), E0)[0]])
    return state


NO_STABLE_ORBIT = ("no stable periodic solution at this frequency (quasi-periodic or chaotic response?): answered "
                   "in the time domain")


def stepped_sweep_rows(model, freqs_hz, amplitude_m: float, direction: str = "up", n_harmonics: int = 9,
                       settings: RowSettings = RowSettings(), time_domain=None):
    """Rows of an up / down / both stepped sweep by harmonic balance (module docstring), in the order of
    the stepped sine's; None where this cannot answer every row (the caller uses the branches).

    ``time_domain(frequency_hz, direction, start_state) -> (row, end_state)`` (as
    :func:`~qzs_drake.analyses.hbm.rows.sweep_rows` takes it): where given, a frequency with no stable
    periodic orbit found, or a row the model says needs the time domain (seat contact, lift-off, node
    snaps), is answered by it from the state the sweep is in, and the sweep goes on (harmonic balance again
    from the next frequency where a stable orbit is found)."""
    tol = settings.newton_tolerance
    hb1 = HarmonicBalance(model, float(amplitude_m), n_harmonics)
    bounds = (hb1.lam(min(freqs_hz)) / 1.5, hb1.lam(max(freqs_hz)) * 1.1)  # where a fold's detour may run
    rows = []
    cur = None  # (hb, y, lam, slope) of the orbit the sweep is on
    last_p1 = None  # (y, lam) of the last period-1 orbit
    last_h1, branch_id, state, in_time_domain = None, 0, None, False
    for way, f in _plan(freqs_hz, direction):
        lam = hb1.lam(f)
        found, candidates, carried = None, [], None
        if cur is None and not rows:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RangeWarning)
                    y, _ = solve_from_rest(hb1, lam, tol=tol)
                y, slope = newton_at(hb1, y, lam, tol)
            except NewtonFailure:
                return None
            cur_hb, carried = hb1, (y, slope)
        elif cur is not None:
            cur_hb = cur[0]
            carried = carry(cur_hb, cur[1], cur[2], lam, cur[3], tol)
        if carried is not None:
            hb, (y, slope) = cur_hb, carried
            if hb.subharmonic > 1 and _relative_subharmonic(hb, y) < COLLAPSED:
                try:  # the period-2 orbit has become period-1: carry on in the omega basis
                    y, slope = newton_at(hb1, period_one_part(hb1, hb, y), lam, tol, 30)
                except NewtonFailure:
                    return None
                hb = hb1
            fl = floquet(hb, y, lam)
            if fl.stable():
                found = (hb, y, fl, slope)
            elif hb.subharmonic == 1 and fl.largest.real < -1.0 and abs(fl.largest.imag) < 1e-9:
                p2 = period_two(hb1, y, lam, tol)
                if p2 is None and cur is not None and cur[0] is hb1:
                    p2 = period_two_through_bifurcation(hb1, cur[1], cur[2], y, lam, bounds, tol)
                if p2 is not None:
                    candidates.append(p2)
        if found is None and carried is None and cur is not None:  # a fold: through it, onto the far branch
            far = through_folds(cur[0], cur[1], cur[2], lam, bounds, tol)
            if far is not None:
                fl = floquet(cur[0], far[0], lam)
                if fl.stable():
                    candidates.append((cur[0], far[0], fl, far[1]))
        if found is None:
            if not candidates:
                guesses1 = [hb1.initial_unknowns(lam)]
                if last_p1 is not None:
                    guesses1.append(last_p1[0])
                if cur is not None and cur[0].subharmonic > 1:
                    guesses1.append(period_one_part(hb1, cur[0], cur[1]))
                candidates = _stable_at(hb1, guesses1, lam, tol)
            if not candidates:  # from rest with the excitation ramped up (natural continuation in amplitude)
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", RangeWarning)
                        y_rest, _ = solve_from_rest(hb1, lam, tol=tol)
                    candidates = _stable_at(hb1, [y_rest], lam, tol)
                except NewtonFailure:
                    pass
            if not candidates:
                if time_domain is None:
                    return None
                td, state = time_domain(f, way, state)
                rows.append(time_domain_row(td, NO_STABLE_ORBIT))
                cur, in_time_domain = None, True
                continue
            ref = last_h1 if last_h1 is not None else 0.0
            found = min(candidates, key=lambda c: abs(_first_harmonic(c[0], c[1], lam) - ref))
            branch_id += 1 if rows else 0
        hb, y, fl, slope = found
        row = solution_row(hb, y, lam, way, branch_id, settings, frequency_hz=f, floquet_result=fl)
        if in_time_domain and not row["fallback"]:
            # back from the time domain (past a region with no stable periodic orbit): the orbit found is the
            # one the stepped sine settled on only if its answer there is the same; else the time domain goes on
            td, state_td = time_domain(f, way, state)
            same = (td.get("periodic_at_forcing_period") and not getattr(model, "has_sensor_terms", False)
                    and all(abs(td["transmissibility_db"][k] - row["transmissibility_db"][k]) < RESUME_DB
                            for k in ("first_harmonic", "rms")))
            if not same:
                state = state_td
                rows.append(time_domain_row(td, "harmonic balance's stable orbit here is not the one the stepped "
                                                "sine settled on after the time-domain rows: answered in the "
                                                "time domain"))
                cur = None
                continue
            in_time_domain = False
        if row["fallback"]:
            if time_domain is None:
                return None
            td, state = time_domain(f, way, state)
            td = time_domain_row(td, "harmonic balance cannot answer here (see the warnings): answered in the time "
                                     "domain")
            td.update(warnings=row["warnings"] + td["warnings"][-1:],
                      converged_in_h=False if row["converged_in_h"] is False else None)
            row = td
        else:
            state = _orbit_state(hb, y, lam)
        rows.append(row)
        cur = (hb, y, lam, slope)
        if hb.subharmonic == 1:
            last_p1 = (y, lam)
        last_h1 = _first_harmonic(hb, y, lam)
    return rows
