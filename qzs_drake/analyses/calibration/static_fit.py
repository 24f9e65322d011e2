"""Fitting the rig's static model to a quasi-static force-deflection test (static.csv).

Model of the measured force at rig deflection d (m), along the measured path (sigma = +1
while the deflection grows, -1 while it falls: measurement.motion_direction):

    D = d - d0                                   (the rig's zero need not be the unloaded height)
    F_el(D) = stack force F_s(max(D, 0))         a disk stack: Almen-Laszlo, DIN EN 16983 per disk,
                                                 series, massless node (the ``disk_stack`` element's
                                                 DiskStackElement.loading_path_force)
            = k D + k2 D^2 + k3 D^3              a spring declared linear (the ``polynomial_spring``
                                                 ``spring``: k of either sign); k2, k3 are the
                                                 ``nonlinear_stiffness`` effect (in the dynamic
                                                 model the polynomial_spring of that name)
    F(d) = F_el(D) / (1 - w sigma)               DIN EN 16984 edge friction (F/(1-w) up, F/(1+w) down)
         + F_f                                   a constant friction force (coulomb_friction):
                                                 F_f = F_c sigma, or, with ``backlash``, the force
                                                 of a gap b in series with a contact of stiffness
                                                 k_e and a Coulomb slider F_c (below)
         + k_c max(0, D - D_c)^2                 bottoming_contact (this project's name): the
                                                 spring bottoms out (disks on each other, a stop)

Backlash (dead band after each reversal).  The friction element is reached through a gap
of width b: with slider position p and u = d - p, the transmitted force is
k_e dz(u, b/2) (dz the dead-zone function, zero for |u| < b/2), and the slider slips
(p follows) once that force reaches F_c.  After a reversal the force falls from +F_c to
zero over F_c / k_e, stays near zero across the gap b, and rises to -F_c over F_c / k_e:
the shape of a band-brake damper's loops (Downey et al. 2016, Eng. Struct. 113:287).
b = 0 and k_e -> inf give the ideal F_c sigma.

d0 is always fitted (a nuisance of the rig).  A force that reverses with the motion is
told from the zero only when the test holds both directions: on a loading-only test the
friction candidates are not tried (StaticTest.both_directions).

The candidates are tried one at a time (forward selection): every declared parameter the
seed tuned (cone height h0 and Young's modulus E of all disks; or the linear spring's k),
one disk's cone height (spring_mismatch), the polynomial terms (nonlinear_stiffness,
linear springs), the edge friction w (split proportional to the force), a constant
friction force F_c (coulomb_friction), the backlash gap (once friction is in), and the
contact (D_c, k_c).  The noise variance is estimated from the model with every
candidate in (sigma^2 = SSR / (n - p)); a candidate is added when it lowers
SSR / sigma^2 by more than max(p ln n, 0.01 n) (the Bayesian information criterion with
the noise known, Schwarz 1978, and a 1 %-of-the-noise floor: the same rule as the dynamic
selection, selection.gain_threshold).

The spring laws are the elements' own (StaticState.elements, the ones of the dynamic model);
the rest of the state is the static test's alone: the rig's zero, and the friction a
quasi-static path slides through (no velocity: no v_s), backlash and contact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import least_squares

from qzs_drake.analyses.calibration.data_quality import static_degeneracy
from qzs_drake.analyses.calibration.effects import Param, static_candidates
from qzs_drake.analyses.calibration.model_forces import RELATIVE, element_elastic_force, stack_of
from qzs_drake.analyses.calibration.refit import standard_errors
from qzs_drake.analyses.calibration.selection import gain_threshold, scan_grid
from qzs_drake.analyses.calibration.static_split import hysteresis_split  # noqa: F401  (re-exported)
from qzs_drake.elements.disk_stack import DiskStackElement
from qzs_drake.elements.registry import make_element
from qzs_drake.errors import InputError
from qzs_drake.physics.disk_stack import DiskStack


def backlash_friction_n(d_m, direction, friction_force_n: float, gap_m: float, contact_stiffness_n_per_m: float,
                        initial_force_n: float | None = None):
    """Force (N) of a Coulomb slider F_c reached through a gap b and a contact stiffness k_e,
    along the path d (m) (see the module).  The element's state at the first point is not
    measured: it starts at ``initial_force_n`` (clipped to +-F_c; e.g. the measured force
    minus the elastic one there), or in slip in the path's first direction."""
    d = np.asarray(d_m, dtype=float)
    a = 0.5 * gap_m
    e = friction_force_n / contact_stiffness_n_per_m
    reach = a + e
    if initial_force_n is None:
        p = float(d[0]) - float(direction[0]) * reach
    else:
        f0 = min(max(float(initial_force_n), -friction_force_n), friction_force_n)
        u0 = a + f0 / contact_stiffness_n_per_m if f0 > 0 else (-a + f0 / contact_stiffness_n_per_m if f0 < 0 else 0.0)
        p = float(d[0]) - u0
    out = np.empty(d.size)
    Fc, k = friction_force_n, contact_stiffness_n_per_m
    for i, x in enumerate(d.tolist()):
        u = x - p
        if u >= reach:
            p = x - reach
            out[i] = Fc
        elif u <= -reach:
            p = x + reach
            out[i] = -Fc
        elif u > a:
            out[i] = k * (u - a)
        elif u < -a:
            out[i] = k * (u + a)
        else:
            out[i] = 0.0
    return out


@dataclass(frozen=True)
class StaticState:
    """Parameters of the static model (SI).  ``elements``: the spring law, an element of the one
    model (the ``disk_stack`` ``stack``, or the ``polynomial_spring`` ``spring``: k D + k2 D^2 +
    k3 D^3, k of either sign, k2 and k3 the nonlinear_stiffness effect); the rest is the static
    test's own.  Reads and changes its elements as a RigModel does (``element``,
    ``with_element``), so the stack and spring candidates serve both fits."""

    elements: tuple = ()
    zero_offset_m: float = 0.0
    edge_friction: float = 0.0
    friction_force_n: float = 0.0  # a constant (Coulomb) friction force in the rig
    backlash_m: float = 0.0  # gap in series with the friction element
    engagement_stiffness_n_per_m: float = math.inf  # contact stiffness k_e of that element
    contact_deflection_m: float = math.inf
    contact_stiffness_n_per_m2: float = 0.0

    @classmethod
    def of_stack(cls, stack) -> "StaticState":
        """The declared disk stack (a ``DiskStack`` or its ``disk_stack`` element)."""
        element = (stack if isinstance(stack, DiskStackElement)
                   else DiskStackElement.from_stack("stack", RELATIVE, stack))
        return cls((element,))

    @classmethod
    def of_linear_spring(cls, stiffness_n_per_m: float) -> "StaticState":
        return cls((make_element("polynomial_spring", "spring", RELATIVE, stiffness_n_per_m=float(stiffness_n_per_m)),))

    # the RigModel's ways of reading and changing elements
    def elements_by_name(self) -> dict:
        return {e.name: e for e in self.elements}

    def element(self, name: str):
        return self.elements_by_name()[name]

    def with_element(self, element) -> "StaticState":
        names = [e.name for e in self.elements]
        if element.name in names:
            return replace(self, elements=tuple(element if e.name == element.name else e for e in self.elements))
        return replace(self, elements=self.elements + (element,))

    def without_element(self, name: str) -> "StaticState":
        return replace(self, elements=tuple(e for e in self.elements if e.name != name))

    def with_(self, **changes) -> "StaticState":
        return replace(self, **changes)

    @property
    def stack(self) -> DiskStack | None:
        return stack_of(self)

    @property
    def linear_stiffness_n_per_m(self) -> float | None:
        """The spring's linear k (N/m); None for a disk stack."""
        spring = self.elements_by_name().get("spring")
        return None if spring is None else spring.value("stiffness_n_per_m")

    def elastic_force_n(self, D_m) -> np.ndarray:
        """F_el(D) (N) at compressions D (m) from the unloaded spring: the elements' laws (a disk
        stack on its loading path, carrying nothing in tension)."""
        D = np.asarray(D_m, dtype=float)
        F = np.zeros(D.shape)
        for e in self.elements:
            F = F + element_elastic_force(e, np.maximum(D, 0.0) if e.TYPE == "disk_stack" else D)
        return F

    def force_n(self, deflection_m, direction, initial_force_n: float | None = None) -> np.ndarray:
        """Model force (N) at the rig deflections (m) along the measured path.  ``direction``:
        +1/-1 per point (a boolean ``loading`` mask is read as +1 loading, -1 unloading);
        ``initial_force_n``: the measured force at the first point (sets the backlash
        element's unmeasured initial state)."""
        d = np.asarray(deflection_m, dtype=float)
        sigma = np.asarray(direction)
        sigma = np.where(sigma, 1.0, -1.0) if sigma.dtype == bool else np.asarray(sigma, dtype=float)
        D = d - self.zero_offset_m
        F = self.elastic_force_n(D) / (1.0 - self.edge_friction * sigma)
        if self.friction_force_n:
            if self.backlash_m > 0 or math.isfinite(self.engagement_stiffness_n_per_m):
                f0 = None
                if initial_force_n is not None:
                    f0 = initial_force_n - float(self.elastic_force_n(D[:1])[0] / (1.0 - self.edge_friction * sigma[0]))
                Ff = backlash_friction_n(d, sigma, self.friction_force_n, self.backlash_m,
                                         self.engagement_stiffness_n_per_m, f0)
            else:
                Ff = self.friction_force_n * sigma
            F = F + (Ff * (D > 0) if self.stack is not None else Ff)
        if self.contact_stiffness_n_per_m2 > 0 and math.isfinite(self.contact_deflection_m):
            F = F + self.contact_stiffness_n_per_m2 * np.maximum(D - self.contact_deflection_m, 0.0) ** 2
        return F


def offset_param(d_min_m: float, d_max_m: float | None = None) -> Param:
    """The rig's zero d0 (mm), within a stroke's length of the measured range."""
    if d_max_m is None:  # (d_max) alone: a test that starts at the rig's zero
        d_min_m, d_max_m = 0.0, d_min_m
    span = max(d_max_m - d_min_m, 1e-6)
    return Param("zero_offset_mm", lambda s: s.zero_offset_m * 1e3, lambda s, v: s.with_(zero_offset_m=v * 1e-3),
                 (d_min_m - span) * 1e3, (d_max_m + span) * 1e3, step=0.002)


def at_upper_bound(params, values) -> list:
    """Keys of the parameters that end at a finite upper bound: the data push them past
    the range where the effect's physics holds, so the effect does not explain them."""
    out = []
    for p, v in zip(params, values):
        if math.isfinite(p.upper) and v >= p.upper - 1e-6 * max(abs(p.upper), 1e-12):
            out.append(p.key)
    return out


def _available(candidate, state) -> bool:
    """A candidate may need another effect in the model first (backlash acts on the friction element)."""
    return candidate.available is None or candidate.available(state)


def _fit(state, params, d, F, loading, scan_first=True):
    params = list(params)

    def make(x):
        s = state
        for p, v in zip(params, x):
            s = p.set(s, float(v))
        return s

    def resid(x):
        try:
            r = make(x).force_n(d, loading, F[0]) - F
        except (ValueError, RuntimeError, ZeroDivisionError):
            return np.full(F.size, 1e6)
        return np.where(np.isfinite(r), r, 1e6)

    x0 = np.array([p.get(state) for p in params], dtype=float)
    if scan_first and params[0].scan:
        grid = np.unique(np.concatenate([np.linspace(*params[0].scan, 21), scan_grid(*params[0].scan, 9)]))
        # a second scanned parameter of the same candidate (e.g. backlash's contact stiffness,
        # which trades against the gap): a grid over both
        second = (np.geomspace(*params[1].scan, 9) if len(params) > 1 and params[1].scan and params[1].scan[0] > 0
                  else [None])
        best, best_cost = x0.copy(), math.inf
        for v in grid:
            for w in second:
                x = x0.copy()
                x[0] = v
                if w is not None:
                    x[1] = w
                c = float(np.sum(resid(x) ** 2))
                if c < best_cost:
                    best, best_cost = x, c
        x0 = best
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
    direction: np.ndarray | None = None  # +1/-1 per point (None: from ``loading``)
    both_directions: bool = True
    effect_keys: dict = field(default_factory=dict)  # accepted candidate -> its parameter keys
    rejected: dict = field(default_factory=dict)  # candidate -> why it was rejected on physical grounds

    def __post_init__(self):
        if self.direction is None:
            self.direction = np.where(self.loading, 1.0, -1.0)

    def model_force_n(self, state=None) -> np.ndarray:
        """The model's force at the measured points, in the measured order (N)."""
        s = self.final if state is None else state
        return s.force_n(self.deflection_m, self.direction, float(self.force_n[0]))

    def residual_n(self, state=None) -> np.ndarray:
        """measured - model (N); the contract's static residual is its negative."""
        return self.force_n - self.model_force_n(state)

    def error(self, state=None) -> dict:
        """The contract's static error: rms of (model - measured) and that over rms(F - mean F)."""
        r = self.residual_n(state)
        rms = float(np.sqrt(np.mean(r ** 2)))
        ac = float(np.sqrt(np.mean((self.force_n - self.force_n.mean()) ** 2)))
        return {"rms_residual_n": rms, "nrmse": rms / ac if ac > 0 else None}

    def rms_n(self, state=None) -> float:
        return float(np.sqrt(np.mean(self.residual_n(state) ** 2)))


def fit_static(static_test, declared_stack=None, progress=lambda msg: None,
               linear_stiffness_n_per_m: float | None = None) -> StaticFit:
    """Fit the static model to ``static_test`` (measurement.StaticTest), forward selection.

    The declared spring: ``declared_stack`` (a ``DiskStack`` or a ``disk_stack`` element) or
    ``linear_stiffness_n_per_m``.  A test with no spread in deflection or force is refused
    (InputError naming the file and column: data_quality.static_degeneracy).
    """
    progress = progress or (lambda msg: None)
    d = np.asarray(static_test.deflection_m, dtype=float)
    F = np.asarray(static_test.force_n, dtype=float)
    for problem in static_degeneracy(static_test.file, d * 1e3, F):  # also a StaticTest made by hand
        raise InputError(problem.text())
    direction = np.asarray(static_test.direction, dtype=float)
    d_max, d_min = float(np.max(d)), float(np.min(d))
    if declared_stack is not None:
        declared = StaticState.of_stack(declared_stack)
    else:
        declared = StaticState.of_linear_spring(linear_stiffness_n_per_m)
    off = offset_param(d_min, d_max)
    if declared.stack is None:
        # a linear spring's zero: the offset that centres the declared line on the data (closed form)
        k = declared.linear_stiffness_n_per_m
        declared = declared.with_(zero_offset_m=float(np.mean(d - F / k)) if k else 0.0)
    baseline, ssr0, _, _ = _fit(declared, [off], d, F, direction, scan_first=False)
    both = bool(getattr(static_test, "both_directions", True))
    cands = static_candidates(declared, d_max, float(np.max(np.abs(F))), both, d_min)
    if not both:
        progress("  static: one direction of motion only: friction (a force that reverses with the motion) "
                 "cannot be told from the rig's zero; friction candidates not tried")
    # noise from the model with every candidate in
    full_params = [off] + [p for c in cands for p in c.params]
    full = baseline
    for c in cands:  # one candidate at a time first: a good start for the joint fit
        full, _, _, _ = _fit(full, list(c.params) + [off], d, F, direction)
    full, ssr_full, _, _ = _fit(full, full_params, d, F, direction, scan_first=False)
    dof = max(F.size - len(full_params), 1)
    sigma2 = max(ssr_full / dof, 1e-12 * float(np.mean(F ** 2)))
    # the residual of a densely sampled test is not white (stiction oscillations, sensor
    # filtering): n points carry the information of n_eff = n (1 - rho) / (1 + rho)
    # independent ones (AR(1), rho the lag-1 autocorrelation of the full model's residual),
    # so gains in noise units are divided by n / n_eff and the threshold uses n_eff
    r_full = F - full.force_n(d, direction, float(F[0]))
    rho = float(np.clip(np.corrcoef(r_full[:-1], r_full[1:])[0, 1], 0.0, 0.99)) if F.size > 3 else 0.0
    n_eff = max(F.size * (1.0 - rho) / (1.0 + rho), 2.0)
    inflation = F.size / n_eff
    progress(f"  static: {F.size} points; declared spring (zero offset fitted) rms residual "
             f"{math.sqrt(ssr0 / F.size):.4g} N; noise estimate {math.sqrt(sigma2):.4g} N (all candidates, {dof} dof); "
             f"residual lag-1 autocorrelation {rho:.3f}: {n_eff:.0f} effective points")
    state, ssr = baseline, ssr0
    params_in = [off]
    remaining = list(cands)
    steps, accepted = [], []
    rejected = {}
    while remaining:
        trials = []
        for c in remaining:
            if not _available(c, state):
                continue
            s, ssr_c, vals, ses = _fit(state, list(c.params) + params_in, d, F, direction)
            trials.append((ssr_c, c, s, vals, ses))
        if not trials:
            break
        trials.sort(key=lambda t: t[0])
        for t in list(trials):
            bound = at_upper_bound(t[1].params, t[3][:len(t[1].params)])
            if bound:
                progress(f"  static: {t[1].name} rejected: {', '.join(bound)} at its physical bound")
                rejected[t[1].name] = (f"not added: {', '.join(bound)} ends at its physical bound (the data push it "
                                       "beyond the range where this effect's physics holds)")
                trials.remove(t)
                remaining.remove(t[1])
        if not trials:
            break
        # a sub-model that fits better than the joint fit of every candidate (a local minimum
        # of that larger fit) bounds the noise from above too
        for t in trials:
            sigma2 = min(sigma2, max(t[0] / max(F.size - len(t[1].params) - len(params_in), 1),
                                     1e-12 * float(np.mean(F ** 2))))
        ssr_c, c, s, vals, ses = trials[0]
        thr = gain_threshold(int(round(n_eff)), len(c.params))
        sigma2_eff = sigma2 * inflation
        ok = (ssr - ssr_c) / sigma2_eff > thr
        keys = [p.key for p in list(c.params) + params_in]
        step = StaticStep(c.name, c.kind, ok, ssr, ssr_c, thr, dict(zip(keys, vals)), dict(zip(keys, ses)),
                          sigma2_eff, {t[1].name: t[0] for t in trials})
        if ok and len(trials) > 1 and (trials[1][0] - ssr_c) / sigma2_eff < thr:
            step.note = (f"{trials[1][1].name} fits almost as well (SSR {trials[1][0]:.5g} against {ssr_c:.5g} N^2, "
                         f"a difference within the threshold): these data do not tell them apart")
        steps.append(step)
        progress(f"  static: best next {c.name}: SSR {ssr:.5g} -> {ssr_c:.5g} N^2, gain "
                 f"{(ssr - ssr_c) / sigma2_eff:.4g} noise units (threshold {thr:.3g}): "
                 f"{'added' if ok else 'not added'}")
        if not ok:
            break
        state, ssr = s, ssr_c
        params_in = list(c.params) + params_in
        accepted.append(c.name)
        remaining.remove(c)
    final, ssr, vals, ses = _fit(state, params_in, d, F, direction, scan_first=False)
    keys = [p.key for p in params_in]
    effect_keys = {c.name: [p.key for p in c.params] for c in cands if c.name in accepted}
    return StaticFit(declared, baseline, final, d, F, direction > 0, math.sqrt(sigma2), steps, accepted,
                     dict(zip(keys, vals)), dict(zip(keys, ses)), direction, both, effect_keys, rejected)
