"""The vectorised force of a series disk stack along its loading path (one small module:
the physics layer's two-disk solvers are being unified elsewhere and will replace it).

Seed 000 Fig. 6: a series stack with a massless node, P_top(D - u) = P_bottom(u).
"""

from __future__ import annotations

import numpy as np

from qzs_drake.physics.disk_stack import DiskStack


def stack_force_n(stack: DiskStack, D, cache=None, with_stiffness: bool = False):
    """Force (N) of a series stack at compressions D (m), on the loading-path branch.

    One disk: its polynomial.  Two disks: Newton on the bottom-disk deflection u,
    P_top(D - u) = P_bottom(u) (seed 000 Fig. 6), vectorised, started from the loading
    path tabulated by ``DiskStack.track_path``.  More disks: ``DiskStack.track_state``
    point by point from the tabulated split.  ``with_stiffness``: also return the stack
    stiffness dF/dD = 1 / sum(1/k_i) (N/m).
    """
    D = np.asarray(D, dtype=float)
    disks = stack.disks
    if len(disks) == 1:
        F = disks[0].force_n(D)
        return (F, disks[0].stiffness_n_per_m(D)) if with_stiffness else F
    cache = {} if cache is None else cache
    if len(disks) == 2 and not any(d.stationary_deflections_m() for d in disks):
        return _monotone_pair_force(disks, D, with_stiffness)
    if "table" not in cache:
        h_sum = sum(d.cone_height_m for d in disks)
        grid = np.linspace(-0.5 * h_sum, 3.0 * h_sum, 71)
        states = stack.track_path(grid)
        cache["table"] = (grid, np.array([st.disk_deflections_m for st in states]))
    grid, splits = cache["table"]
    if len(disks) == 2:
        top, bottom = disks
        a3, a2, a1, _ = top.polynomial_coefficients()
        b3, b2, b1, _ = bottom.polynomial_coefficients()
        tol = 1e-12 * max(d.cone_height_m for d in disks)
        u = np.interp(D, grid, splits[:, 1])
        for _ in range(30):
            w = D - u
            kt = (3.0 * a3 * w + 2.0 * a2) * w + a1
            kb = (3.0 * b3 * u + 2.0 * b2) * u + b1
            step = (((a3 * w + a2) * w + a1) * w - ((b3 * u + b2) * u + b1) * u) / (kt + kb)
            u = u + step
            if np.max(np.abs(step), initial=0.0) < tol:
                break
        if np.all(np.isfinite(u)) and np.all(kt + kb > 0.0):
            return _pair_result(top, bottom, D, u, with_stiffness)
    F = np.empty(D.shape)
    K = np.empty(D.shape)
    for i, Di in enumerate(D.reshape(-1)):
        guess = [np.interp(Di, grid, splits[:, j]) for j in range(len(disks))]
        st, _ = stack.track_state(float(Di), guess)
        F.reshape(-1)[i] = st.force_n
        K.reshape(-1)[i] = st.stack_stiffness_n_per_m
    return (F, K) if with_stiffness else F


def _monotone_pair_force(disks, D, with_stiffness):
    """Two disks whose forces rise monotonically (h0/t below the zero-stiffness ratio): the
    split P_top(D - u) = P_bottom(u) is unique, g(u) = P_top(D - u) - P_bottom(u) falls
    monotonically, and Newton safeguarded by bisection on [min(0, D), max(0, D)] finds it."""
    top, bottom = disks
    a3, a2, a1, _ = top.polynomial_coefficients()
    b3, b2, b1, _ = bottom.polynomial_coefficients()
    lo, hi = np.minimum(D, 0.0), np.maximum(D, 0.0)
    u = 0.5 * D
    tol = 1e-13 * max(d.cone_height_m for d in disks)
    for _ in range(60):
        w = D - u
        g = ((a3 * w + a2) * w + a1) * w - ((b3 * u + b2) * u + b1) * u
        lo = np.where(g > 0, u, lo)  # g > 0: the root is above u
        hi = np.where(g > 0, hi, u)
        J = (3.0 * a3 * w + 2.0 * a2) * w + a1 + (3.0 * b3 * u + 2.0 * b2) * u + b1
        new = u + g / J
        new = np.where((new > lo) & (new < hi), new, 0.5 * (lo + hi))
        done = np.max(np.abs(new - u), initial=0.0) < tol
        u = new
        if done:
            break
    return _pair_result(top, bottom, D, u, with_stiffness)


def _pair_result(top, bottom, D, u, with_stiffness):
    """Force (and series stiffness k_t k_b / (k_t + k_b)) of a two-disk stack split at u."""
    F = bottom.force_n(u)
    if not with_stiffness:
        return F
    kt = top.stiffness_n_per_m(D - u)
    kb = bottom.stiffness_n_per_m(u)
    return F, kt * kb / (kt + kb)
