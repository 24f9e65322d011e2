"""Fitting the stack's static model to a quasi-static force-deflection test (static.csv).

Model of the measured force at rig deflection d (m):

    D = d - d0                                   (the rig's zero need not be the unloaded height)
    F(d) = F_el(max(D, 0)) / (1 - w sigma)       DIN EN 16984 edge friction, sigma = +1 loading,
                                                 -1 unloading (F/(1-w) up, F/(1+w) down)
         + F_c sigma                             a constant friction force (coulomb_friction)
         + k_c max(0, D - D_c)^2                 bottoming_contact (this project's name): the
                                                 disks bottom out on each other or the seats

F_el is the Almen-Laszlo stack force of the declared stack (DIN EN 16983 per disk, series,
massless node; model.stack_force_n).  d0 is always fitted (a nuisance of the rig).

The candidates are tried one at a time (forward selection): every declared parameter the
seed tuned (cone height h0 and Young's modulus E of all disks), one disk's cone height
(spring_mismatch), the edge friction w (split proportional to the force), a constant
friction force F_c (split 2 F_c at every load: coulomb_friction, e.g. in guides or seats)
and the contact (D_c, k_c).  The noise variance is
estimated from the model with every candidate in (sigma^2 = SSR / (n - p)); a candidate is
added when it lowers SSR / sigma^2 by more than max(p ln n, 0.01 n) (the same rule as the
dynamic selection, selection.gain_threshold).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import least_squares

from qzs_drake.analyses.calibration.effects import (Candidate, Param, cone_height_candidate, edge_friction_candidate,
                                                    mismatch_candidate, modulus_candidate)
from qzs_drake.analyses.calibration.model import stack_force_n
from qzs_drake.analyses.calibration.refit import standard_errors
from qzs_drake.analyses.calibration.selection import gain_threshold
from qzs_drake.physics.disk_stack import DiskStack


@dataclass(frozen=True)
class StaticState:
    """Parameters of the static model (SI)."""

    stack: DiskStack
    zero_offset_m: float = 0.0
    edge_friction: float = 0.0
    friction_force_n: float = 0.0  # a constant (Coulomb) friction force in the rig
    contact_deflection_m: float = math.inf
    contact_stiffness_n_per_m2: float = 0.0
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def with_(self, **changes) -> "StaticState":
        return replace(self, _cache={} if "stack" in changes else self._cache, **changes)

    def force_n(self, deflection_m, loading) -> np.ndarray:
        D = np.asarray(deflection_m, dtype=float) - self.zero_offset_m
        sigma = np.where(np.asarray(loading, dtype=bool), 1.0, -1.0)
        F = stack_force_n(self.stack, np.maximum(D, 0.0), self._cache) / (1.0 - self.edge_friction * sigma)
        if self.friction_force_n:
            F = F + self.friction_force_n * sigma * (D > 0)
        if self.contact_stiffness_n_per_m2 > 0 and math.isfinite(self.contact_deflection_m):
            F = F + self.contact_stiffness_n_per_m2 * np.maximum(D - self.contact_deflection_m, 0.0) ** 2
        return F


def offset_param(d_max_m: float) -> Param:
    return Param("zero_offset_mm", lambda s: s.zero_offset_m * 1e3, lambda s, v: s.with_(zero_offset_m=v * 1e-3),
                 -0.5 * d_max_m * 1e3, 0.5 * d_max_m * 1e3, step=0.002)


def contact_candidate(d_max_m: float, force_scale_n: float) -> Candidate:
    k_ref = force_scale_n / (0.2 * d_max_m) ** 2
    return Candidate("bottoming_contact", "effect", (
        Param("contact_deflection_mm", lambda s: min(s.contact_deflection_m, 2 * d_max_m) * 1e3,
              lambda s, v: s.with_(contact_deflection_m=v * 1e-3), 0.3 * d_max_m * 1e3, 1.5 * d_max_m * 1e3,
              step=0.005, scan=(0.5 * d_max_m * 1e3, 0.98 * d_max_m * 1e3)),
        Param("contact_stiffness_n_per_mm2", lambda s: s.contact_stiffness_n_per_m2 * 1e-6 or k_ref * 1e-6,
              lambda s, v: s.with_(contact_stiffness_n_per_m2=max(v, 0.0) * 1e6), 0.0, math.inf,
              step=0.01 * k_ref * 1e-6)),
        "stiff end stop where the disks bottom out: k_c max(0, D - D_c)^2")


def constant_friction_candidate(force_scale_n: float) -> Candidate:
    """A friction force of constant size (guides, seats): F + F_c sigma -- the static face of
    ``coulomb_friction`` (whose force is mu m g in the dynamic model)."""
    return Candidate("coulomb_friction", "effect", (
        Param("friction_force_n", lambda s: s.friction_force_n, lambda s, v: s.with_(friction_force_n=max(v, 0.0)),
              0.0, force_scale_n, step=0.01, scan=(0.0, 0.1 * force_scale_n)),),
        "a constant friction force in the rig: the loading and unloading curves split by 2 F_c at every load")


def static_candidates(state: StaticState, d_max_m: float, force_scale_n: float) -> list:
    out = [cone_height_candidate(state), modulus_candidate(state)]
    if len(state.stack.disks) > 1:
        out.append(mismatch_candidate(state))
    out.append(edge_friction_candidate(static_only=True))
    out.append(constant_friction_candidate(force_scale_n))
    out.append(contact_candidate(d_max_m, force_scale_n))
    return out


def _fit(state, params, d, F, loading, scan_first=True):
    params = list(params)

    def make(x):
        s = state
        for p, v in zip(params, x):
            s = p.set(s, float(v))
        return s

    def resid(x):
        try:
            r = make(x).force_n(d, loading) - F
        except (ValueError, RuntimeError):
            return np.full(F.size, 1e6)
        return np.where(np.isfinite(r), r, 1e6)

    x0 = np.array([p.get(state) for p in params], dtype=float)
    if scan_first and params[0].scan:
        grid = np.linspace(*params[0].scan, 21)
        costs = []
        for v in grid:
            x = x0.copy()
            x[0] = v
            costs.append(float(np.sum(resid(x) ** 2)))
        x0[0] = grid[int(np.argmin(costs))]
    lo = np.array([p.lower for p in params])
    hi = np.array([p.upper for p in params])
    x0 = np.clip(x0, lo, hi)
    lo_b = np.minimum(lo, x0 - 1e-12)
    hi_b = np.maximum(hi, x0 + 1e-12)
    res = least_squares(resid, x0, bounds=(lo_b, hi_b), x_scale=np.array([p.step for p in params]) * 10,
                        method="trf", max_nfev=200)
    r = res.fun
    se = standard_errors(res.jac, float(r @ r) / max(F.size - len(params), 1))
    return make(res.x), float(r @ r), [float(v) for v in res.x], [float(v) for v in se]


@dataclass
class StaticStep:
    candidate: str
    kind: str
    accepted: bool
    ssr_before: float
    ssr_after: float
    threshold: float
    parameters: dict
    standard_errors: dict

    sigma2: float = 0.0
    alternatives: dict = field(default_factory=dict)  # every candidate tried at this step: SSR (N^2)
    note: str = ""

    def as_dict(self):
        return {"candidate": self.candidate, "kind": self.kind, "accepted": self.accepted,
                "ssr_before_n2": self.ssr_before, "ssr_after_n2": self.ssr_after,
                "gain_in_noise_units": (self.ssr_before - self.ssr_after) / self.sigma2 if self.sigma2 else None,
                "threshold_in_noise_units": self.threshold, "parameters": self.parameters,
                "standard_errors": self.standard_errors, "alternatives_ssr_n2": self.alternatives,
                "note": self.note}


@dataclass
class StaticFit:
    """Outcome of :func:`fit_static`; forces in N, deflections in the file's mm where named."""

    declared: StaticState
    baseline: StaticState  # declared stack, only the zero offset fitted
    final: StaticState
    deflection_m: np.ndarray
    force_n: np.ndarray
    loading: np.ndarray
    noise_n: float
    steps: list
    accepted: list  # candidate names, in order
    params_final: dict  # every fitted parameter of the final model (report units)
    std_errors_final: dict

    def residual_n(self, state=None) -> np.ndarray:
        s = self.final if state is None else state
        return self.force_n - s.force_n(self.deflection_m, self.loading)

    def rms_n(self, state=None) -> float:
        return float(np.sqrt(np.mean(self.residual_n(state) ** 2)))


def fit_static(static_test, declared_stack: DiskStack, progress=print) -> StaticFit:
    """Fit the static model to ``static_test`` (measurement.StaticTest), forward selection."""
    progress = progress or (lambda msg: None)
    d = np.asarray(static_test.deflection_m, dtype=float)
    F = np.asarray(static_test.force_n, dtype=float)
    loading = np.asarray(static_test.loading, dtype=bool)
    d_max = float(np.max(d))
    declared = StaticState(declared_stack)
    off = offset_param(d_max)
    baseline, ssr0, _, _ = _fit(declared, [off], d, F, loading, scan_first=False)
    cands = static_candidates(declared, d_max, float(np.max(np.abs(F))))
    # noise from the model with every candidate in
    full_params = [off] + [p for c in cands for p in c.params]
    full = baseline
    for c in cands:  # one candidate at a time first: a good start for the joint fit
        full, _, _, _ = _fit(full, list(c.params) + [off], d, F, loading)
    full, ssr_full, _, _ = _fit(full, full_params, d, F, loading, scan_first=False)
    dof = max(F.size - len(full_params), 1)
    sigma2 = max(ssr_full / dof, 1e-12 * float(np.mean(F ** 2)))
    progress(f"  static: {F.size} points; declared stack (zero offset fitted) rms residual "
             f"{math.sqrt(ssr0 / F.size):.4g} N; noise estimate {math.sqrt(sigma2):.4g} N (all candidates, {dof} dof)")
    state, ssr = baseline, ssr0
    params_in = [off]
    remaining = list(cands)
    steps, accepted = [], []
    while remaining:
        trials = []
        for c in remaining:
            s, ssr_c, vals, ses = _fit(state, list(c.params) + params_in, d, F, loading)
            trials.append((ssr_c, c, s, vals, ses))
        trials.sort(key=lambda t: t[0])
        ssr_c, c, s, vals, ses = trials[0]
        thr = gain_threshold(F.size, len(c.params))
        ok = (ssr - ssr_c) / sigma2 > thr
        keys = [p.key for p in list(c.params) + params_in]
        step = StaticStep(c.name, c.kind, ok, ssr, ssr_c, thr, dict(zip(keys, vals)), dict(zip(keys, ses)),
                          sigma2, {t[1].name: t[0] for t in trials})
        if ok and len(trials) > 1 and (trials[1][0] - ssr_c) / sigma2 < thr:
            step.note = (f"{trials[1][1].name} fits almost as well (SSR {trials[1][0]:.5g} against {ssr_c:.5g} N^2, "
                         f"a difference within the threshold): these data do not tell them apart")
        steps.append(step)
        progress(f"  static: best next {c.name}: SSR {ssr:.5g} -> {ssr_c:.5g} N^2, gain "
                 f"{(ssr - ssr_c) / sigma2:.4g} noise units (threshold {thr:.3g}): "
                 f"{'added' if ok else 'not added'}")
        if not ok:
            break
        state, ssr = s, ssr_c
        params_in = list(c.params) + params_in
        accepted.append(c.name)
        remaining.remove(c)
    final, ssr, vals, ses = _fit(state, params_in, d, F, loading, scan_first=False)
    keys = [p.key for p in params_in]
    return StaticFit(declared, baseline, final, d, F, loading, math.sqrt(sigma2), steps, accepted,
                     dict(zip(keys, vals)), dict(zip(keys, ses)))


def hysteresis_split(deflection_m, force_n, loading) -> dict:
    """Loading minus unloading force at the deflections both branches cover.

    Returns the deflections (m), the split (N), the mean force (N) and the edge-friction
    factor each point implies under DIN EN 16984: F_load / F_unload = (1 + w)/(1 - w), so
    w = (F_load - F_unload) / (F_load + F_unload).
    """
    d = np.asarray(deflection_m, dtype=float)
    F = np.asarray(force_n, dtype=float)
    up = np.asarray(loading, dtype=bool)
    du, Fu = d[up], F[up]
    dd, Fd = d[~up], F[~up]
    if du.size < 2 or dd.size < 2:
        return {"deflection_m": np.array([]), "split_n": np.array([]), "w": np.array([]), "mean_n": np.array([])}
    order = np.argsort(dd)
    dd, Fd = dd[order], Fd[order]
    lo, hi = max(du.min(), dd.min()), min(du.max(), dd.max())
    sel = (du > lo) & (du < hi) & (Fu > 0.05 * np.max(F))
    x = du[sel]
    f_up = Fu[sel]
    f_down = np.interp(x, dd, Fd)
    return {"deflection_m": x, "split_n": f_up - f_down, "mean_n": 0.5 * (f_up + f_down),
            "w": (f_up - f_down) / (f_up + f_down)}
