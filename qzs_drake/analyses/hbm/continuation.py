"""Pseudo-arclength continuation of harmonic-balance solutions, with step control, through folds.

Unknowns z = [y, lambda] (scaled, :mod:`qzs_drake.analyses.hbm.harmonic_balance`; y holds Q and,
for a model with internal states, Z: ``hb.size`` unknowns).  Each step
(Seydel, *Practical Bifurcation and Stability Analysis*, 3rd ed., Sec. 4.4-4.6; Krack &
Gross 2019, Sec. 4.2):

1. tangent t: the unit null vector of [dr/dy, dr/dlambda], oriented by the previous tangent
   (the bordered system [[dr/dy, dr/dlambda], [t_prev^T]] t = [0, 1]);
2. predictor z_p = z + ds t;
3. corrector: Newton on [r(z) = 0, t . (z - z_p) = 0] (the hyperplane through z_p
   orthogonal to t), which passes folds where dr/dy alone is singular;
4. step control: ds grows (x1.5) after <= 3 Newton iterations, shrinks (x0.5) after > 6;
   a step that does not converge, or turns the tangent by more than ~25 degrees, is
   retried at half the length; the change of lambda per step is capped (``max_dlam``) so that
   stability is sampled densely enough in frequency to see narrow unstable intervals.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from qzs_drake.analyses.hbm.harmonic_balance import NewtonFailure, newton


@dataclass
class ContinuationSettings:
    """Step lengths in the scaled unknowns (see harmonic_balance)."""

    ds_initial: float = 0.05
    ds_min: float = 1e-6
    ds_max: float = 0.3
    max_points: int = 4000
    tolerance: float = 1e-8  # curve points guide; rows are polished to 1e-10 (rows.RowSettings)
    max_iterations: int = 10
    min_tangent_cosine: float = 0.9
    max_dlam: float | None = None  # largest change of lambda per step (resolves narrow unstable intervals)
    quadratic_step: float | None = 1e-5  # accept a Newton iterate after a step this small (error ~ its square)
    # at_point(y, lam) -> (largest change of lambda for the next step or None, data kept in Curve.data):
    # e.g. the Floquet multipliers, with long steps where they are far inside the unit circle
    at_point: object = None


@dataclass
class Curve:
    """Points of one continued curve: ``y`` (n_points, size), ``lam`` (n_points,), ``tangent``
    (n_points, size + 1); ``stopped``: why the continuation ended."""

    y: list = field(default_factory=list)
    lam: list = field(default_factory=list)
    tangent: list = field(default_factory=list)
    iterations: list = field(default_factory=list)
    data: list = field(default_factory=list)  # what settings.at_point returned per point
    stopped: str = ""


def tangent(hb, y, lam, previous, jacobian=None) -> np.ndarray:
    """Unit tangent of the solution curve at (y, lambda), oriented along ``previous``.  ``jacobian``:
    [dr/dy, dr/dlambda] if at hand (e.g. the corrector's last one: the tangent needs only a direction)."""
    if jacobian is None:
        _, J, rl = hb.residual(y, lam)
        jacobian = np.column_stack([J, rl])
    A = np.vstack([jacobian, previous[None, :]])
    rhs = np.zeros(A.shape[0])
    rhs[-1] = 1.0
    t = np.linalg.solve(A, rhs)
    return t / np.linalg.norm(t)


def correct(hb, z_pred, direction, tol=1e-10, max_iterations=10, quadratic_step=None):
    """Newton on [r = 0, direction . (z - z_pred) = 0]; returns (z, iterations)."""

    def fun(z):
        r, J, rl = hb.residual(z[:-1], z[-1])
        G = np.concatenate([r, [direction @ (z - z_pred)]])
        JG = np.vstack([np.column_stack([J, rl]), direction[None, :]])
        return G, JG

    return newton(fun, z_pred, tol, max_iterations, quadratic_step=quadratic_step)


def _visit(s: ContinuationSettings, curve: Curve, z):
    """Call ``at_point`` at a new point; returns the cap on the next change of lambda."""
    cap = s.max_dlam
    if s.at_point is not None:
        limit, data = s.at_point(z[:-1], z[-1])
        curve.data.append(data)
        if limit is not None:
            cap = limit if cap is None else min(cap, limit)
    return cap


def continue_curve(hb, y0, lam0, lam_min, lam_max, direction: float = 1.0,
                   settings: ContinuationSettings | None = None, stop=None,
                   initial_tangent=None) -> Curve:
    """Follow the HB solution curve from the solution (y0, lambda0) until lambda leaves
    [lam_min, lam_max], ``stop(curve)`` returns a reason, or the step length falls below
    ``ds_min``.  ``direction``: +1 starts towards growing lambda, -1 towards falling (ignored
    when ``initial_tangent`` is given)."""
    s = settings or ContinuationSettings()
    curve = Curve()
    z = np.concatenate([np.asarray(y0, dtype=float), [float(lam0)]])
    if initial_tangent is None:
        prev = np.zeros(z.size)
        prev[-1] = 1.0 if direction >= 0 else -1.0
    else:
        prev = np.asarray(initial_tangent, dtype=float)
    t = tangent(hb, z[:-1], z[-1], prev)
    curve.y.append(z[:-1].copy())
    curve.lam.append(z[-1])
    curve.tangent.append(t)
    curve.iterations.append(0)
    dlam_cap = _visit(s, curve, z)
    ds = s.ds_initial
    while len(curve.lam) < s.max_points:
        if dlam_cap is not None and abs(t[-1]) * ds > dlam_cap:
            ds = dlam_cap / abs(t[-1])
        try:
            z_new, it = correct(hb, z + ds * t, t, s.tolerance, s.max_iterations, s.quadratic_step)
            t_new = tangent(hb, z_new[:-1], z_new[-1], t, newton.last_jacobian[:-1])
            if t_new @ t < s.min_tangent_cosine:
                raise NewtonFailure("tangent turned too far")
        except (NewtonFailure, np.linalg.LinAlgError):
            ds *= 0.5
            if ds < s.ds_min:
                curve.stopped = "step length below ds_min"
                return curve
            continue
        z, t = z_new, t_new
        curve.y.append(z[:-1].copy())
        curve.lam.append(z[-1])
        curve.tangent.append(t)
        curve.iterations.append(it)
        dlam_cap = _visit(s, curve, z)
        if not lam_min <= z[-1] <= lam_max:
            curve.stopped = "left the frequency range"
            return curve
        if stop is not None:
            reason = stop(curve)
            if reason:
                curve.stopped = reason
                return curve
        ds = min(s.ds_max, ds * 1.5) if it <= 3 else (ds * 0.5 if it > 6 else ds)
        ds = max(ds, s.ds_min)
    curve.stopped = "max_points reached"
    return curve
