"""Whole frequency responses: the period-1 branch, its bifurcations, and the branches born there.

:func:`frequency_response` continues the period-1 branch over [f_min, f_max] (pseudo-arclength,
through folds), computes the Floquet multipliers at every point, locates every change of
stability (:mod:`~qzs_drake.analyses.hbm.bifurcations`), and at each period doubling (or
tripling) switches onto the period-2 (period-3) branch and follows it until its
sub-harmonic content vanishes (it rejoins the period-1 branch at the other period-doubling
point) or it leaves the range.  The result, :class:`FrequencyResponse`, holds every branch
point with its stability, the bifurcations, and can give the solution(s) of any branch at
any frequency (:meth:`Branch.solutions_at`).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from qzs_drake.analyses.hbm.bifurcations import (Bifurcation, classify, consistent, locate, n_unstable,
                                                 subharmonic_norm, switch_direction)
from qzs_drake.analyses.hbm.continuation import ContinuationSettings, continue_curve, correct
from qzs_drake.analyses.hbm.floquet import floquet
from qzs_drake.analyses.hbm.harmonic_balance import HarmonicBalance, NewtonFailure, solve_at, solve_from_rest
from qzs_drake.analyses.hbm.rows import branch_curves
from qzs_drake.plotting.figures import pyplot_axes
from qzs_drake.plotting.hbm import plot_branches

log = logging.getLogger(__name__)

SWITCH_STEP = 0.05  # scaled length of the first step onto a new branch
MAX_SUB_POINTS = 400  # a period-2 / period-3 branch longer than this is in a cascade; stop it there
MAX_BIFURCATIONS_PER_BRANCH = 24
MIN_POINTS_IN_RANGE = 30  # the period-1 continuation's frequency step is at most 1/30 of the range
# where no periodic solution is found from rest at the start of the range, try f_min / factor (lower
# down the response is nearly quasi-static) and continue up into the range from there
LOWER_STARTS = (1.5, 2.0, 3.0, 4.0, 8.0)


@dataclass
class Branch:
    """One continued branch of periodic responses (period ``hb.subharmonic`` forcing periods)."""

    id: int
    hb: HarmonicBalance
    y: np.ndarray  # (n_points, size), scaled unknowns
    lam: np.ndarray
    multipliers: list  # per point: complex multipliers, largest modulus first
    parent: int | None = None
    born_at: Bifurcation | None = None
    stopped: str = ""
    tangent_lam: np.ndarray | None = None  # lambda component of the unit tangent per point
    critical: set = field(default_factory=set)  # indices of the located bifurcation points inserted

    @property
    def kind(self) -> str:
        return f"period-{self.hb.subharmonic}"

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.lam * self.hb.omega_ref_rad_s / (2.0 * math.pi)

    @property
    def largest_modulus(self) -> np.ndarray:
        return np.array([float(np.abs(m[0])) for m in self.multipliers])

    @property
    def stable(self) -> np.ndarray:
        """Stable (every multiplier inside the unit circle) per point.  Points on the circle count as
        stable: the located bifurcation points (``critical``), so that a stable segment reaches exactly
        to its bifurcation; a switched branch's first point takes its neighbour's value, and so does its
        last when it rejoins the parent."""
        s = np.array([n_unstable(m) == 0 for m in self.multipliers])
        for k in self.critical:  # a bifurcation point ends the stable segment next to it
            s[k] = True
        if self.born_at is not None and s.size > 1:
            s[0] = s[1]
            if self.stopped.startswith("sub-harmonic"):
                s[-1] = s[-2]  # ... and ends on the parent's bifurcation point
        return s

    def solutions_at(self, frequency_hz: float, index_range=None) -> list:
        """Every solution of this branch at ``frequency_hz``: a list of (y, lam, index) with index the
        curve segment [index, index + 1] it lies on, each polished by Newton at fixed frequency."""
        f = self.frequency_hz
        lo, hi = (0, len(f) - 1) if index_range is None else index_range
        lam = self.hb.lam(frequency_hz)
        out = []
        for k in range(lo, min(hi, len(f) - 1)):
            a, b = f[k] - frequency_hz, f[k + 1] - frequency_hz
            if a == 0.0 or a * b < 0.0 or (b == 0.0 and k + 1 == min(hi, len(f) - 1)):
                w = a / (a - b) if a != b else 0.0
                guess = (1.0 - w) * self.y[k] + w * self.y[k + 1]
                try:
                    y, _ = solve_at(self.hb, guess, lam)
                except NewtonFailure:
                    continue
                out.append((y, lam, k))
        return out


@dataclass
class FrequencyResponse:
    model: object
    amplitude_m: float
    f_min_hz: float
    f_max_hz: float
    branches: list = field(default_factory=list)
    bifurcations: list = field(default_factory=list)

    def branch(self, branch_id: int) -> Branch:
        return self.branches[branch_id]

    def curves(self) -> list:
        """Every continued point of every branch as JSON-able curves
        (:func:`qzs_drake.analyses.hbm.rows.branch_curves`; ``python -m qzs_drake.frf``'s ``branches``)."""
        return branch_curves(self)

    def to_dataframe(self):
        """One row per continued point of every branch, units in the column names.

        Columns (the names of the JSON curves and rows): ``branch_id``, ``branch_kind`` (``period-1``,
        ``period-2`` ...), ``frequency_hz``,
        ``transmissibility_db`` (first harmonic), ``transmissibility_peak_to_peak_db``,
        ``transmissibility_rms_db``, ``stable`` (Floquet), ``largest_multiplier`` (modulus; NaN
        where it overflows).  The values are those of :meth:`curves`.

        Returns
        -------
        pandas.DataFrame
        """
        import pandas as pd

        cols = ["branch_id", "branch_kind", "frequency_hz", "transmissibility_db",
                "transmissibility_peak_to_peak_db",
                "transmissibility_rms_db", "stable", "largest_multiplier"]
        records = []
        for c in self.curves():
            t = c["transmissibility_db"]
            for i, f in enumerate(c["frequency_hz"]):
                mu = c["largest_multiplier"][i]
                records.append((c["branch_id"], c["branch_kind"], f, t["first_harmonic"][i], t["peak_to_peak"][i],
                                t["rms"][i], c["stable"][i], float("nan") if mu is None else mu))
        return pd.DataFrame.from_records(records, columns=cols)

    def bifurcations_dataframe(self):
        """One row per located bifurcation: ``kind``, ``frequency_hz``, ``branch_id``, ``located_within_hz``
        (the names of ``Bifurcation.as_dict``)."""
        import pandas as pd

        return pd.DataFrame.from_records([(b.kind, b.frequency_hz, b.branch_id, b.bracket_hz) for b in self.bifurcations],
                                         columns=["kind", "frequency_hz", "branch_id", "located_within_hz"])

    def plot(self, ax=None, kind: str = "first_harmonic"):
        """The branches, solid where stable and dashed where not, bifurcations marked
        (:func:`qzs_drake.plotting.hbm.plot_branches`) on ``ax`` (pyplot's current Axes if None);
        returns the Axes drawn on."""
        return plot_branches(self.curves(), [b.as_dict() for b in self.bifurcations],
                             ax=pyplot_axes() if ax is None else ax, kind=kind)


def stability_steps(hb, base_dlam):
    """``at_point`` for the continuation: the Floquet multipliers of every point, and the step in
    lambda allowed after it -- 3 x ``base_dlam`` where every multiplier is inside |mu| < 0.8, 1.5 x
    inside 0.95, 1 x nearer the circle (stability is sampled densely only where it can change)."""

    def at_point(y, lam):
        mu = floquet(hb, y, lam).multipliers
        if base_dlam is None:
            return None, mu
        m = float(np.abs(mu[0]))
        return base_dlam * (3.0 if m < 0.8 else (1.5 if m < 0.95 else 1.0)), mu

    return at_point


def _branch_bifurcations(br: Branch, tolerance_hz) -> list:
    """Locate every stability change along ``br``; returns [(index, Bifurcation)]."""
    found = []
    z = [np.concatenate([y, [lam]]) for y, lam in zip(br.y, br.lam)]
    first = 0 if br.born_at is None else 1  # a switched branch starts at its critical point
    last = len(br.lam) - 1
    if br.stopped.startswith("sub-harmonic"):
        last -= 1  # ... and ends where it rejoins its parent (the other critical point)
    for k in range(first, last):
        if len(found) >= MAX_BIFURCATIONS_PER_BRANCH:
            log.info("branch %d: more than %d bifurcations (a cascade?); the rest are not located", br.id,
                     MAX_BIFURCATIONS_PER_BRANCH)
            break
        m0, m1 = br.multipliers[k], br.multipliers[k + 1]
        turns = br.tangent_lam is not None and br.tangent_lam[k] * br.tangent_lam[k + 1] < 0.0
        if turns:  # a fold of the HB curve itself: the frequency turns (exact for the HB equations)
            kind = "fold"
        elif n_unstable(m0) != n_unstable(m1):
            kind = classify(m0, m1)
            if kind == "fold":  # a real multiplier crossed +1 where the curve does not turn
                kind = "branch_point"
        else:
            continue
        try:
            bif = locate(br.hb, z[k], z[k + 1], kind, br.id, tolerance_hz)
        except NewtonFailure:
            continue
        if kind != "fold" and not consistent(bif.kind, bif.multiplier):
            # the located point's multipliers do not show a bifurcation of this kind (e.g. a stiff contact orbit
            # whose monodromy the steps do not resolve): not reported, nor switched at.  A fold is the curve
            # turning (exact for the HB equations): kept, with the multiplier nearest +1
            log.info("branch %d: a %s near %.4f Hz whose critical multiplier is %s is not reported", br.id, kind,
                     bif.frequency_hz, bif.multiplier)
            continue
        found.append((k, bif))
    return found


def _insert_bifurcations(br: Branch, found) -> None:
    """Insert each located bifurcation (``found``: [(k, Bifurcation)] between points k and k + 1) into
    the branch's points, marked critical."""
    for k, bif in sorted(found, key=lambda kb: kb[0], reverse=True):
        at = k + 1
        mu = floquet(br.hb, bif.y, bif.lam).multipliers
        br.y = np.insert(br.y, at, bif.y, axis=0)
        br.lam = np.insert(br.lam, at, bif.lam)
        br.multipliers = list(br.multipliers[:at]) + [mu] + list(br.multipliers[at:])
        if br.tangent_lam is not None:
            t = 0.0 if bif.kind == "fold" else 0.5 * (br.tangent_lam[k] + br.tangent_lam[k + 1])
            br.tangent_lam = np.insert(br.tangent_lam, at, t)
        br.critical = {i + 1 if i >= at else i for i in br.critical} | {at}


def _sub_stop(hb_sub, start_norm):
    """Stop a sub-harmonic branch once its sub-harmonic content has passed through a minimum well
    below its peak (it has rejoined the parent branch)."""
    norms = []

    def stop(curve):
        while len(norms) < len(curve.y):
            norms.append(subharmonic_norm(hb_sub, curve.y[len(norms)]))
        peak = max(norms)
        last = norms[-3:]
        if len(norms) >= 4 and peak > 4.0 * start_norm and last[1] < 0.25 * peak \
                and last[1] <= last[0] and last[1] <= last[2]:
            return "sub-harmonic content vanished (rejoined the parent branch)"
        return ""

    return stop


def _meets(ys, lams, distance=0.02):
    """Stop when the curve comes within ``distance`` (scaled) of a point of another curve."""
    Z = np.column_stack([ys, lams])

    def stop(curve):
        if len(curve.y) < 3:
            return ""
        z = np.concatenate([curve.y[-1], [curve.lam[-1]]])
        return "joined branch 0" if np.min(np.linalg.norm(Z - z, axis=1)) < distance else ""

    return stop


def _switch(fr: FrequencyResponse, parent: Branch, bif: Bifurcation, lam_min, lam_max, settings, n_harmonics,
            ends=()):
    """Switch onto the branch born at ``bif`` and follow it; ``ends``: the parent's other bifurcations
    of the same kind, where the new branch may rejoin the parent (its exact end point)."""
    factor = 2 if bif.kind == "period_doubling" else 3
    nu = parent.hb.subharmonic * factor
    if nu > 3:
        log.info("bifurcation %s at %.4f Hz on %s: a period-%d branch is not followed", bif.kind,
                 bif.frequency_hz, parent.kind, nu)
        return None
    hb_sub = HarmonicBalance(parent.hb.model, parent.hb.amplitude_m, n_harmonics * nu, nu,
                             parent.hb.omega_ref_rad_s)
    y_star = hb_sub.unknowns_from(parent.hb, bif.y, factor)
    phi, _ = switch_direction(hb_sub, y_star, bif.lam)
    z_star = np.concatenate([y_star, [bif.lam]])
    t = np.concatenate([phi, [0.0]])
    try:
        z1, _ = correct(hb_sub, z_star + SWITCH_STEP * t, t)
    except NewtonFailure:
        log.info("branch switching at %.4f Hz failed", bif.frequency_hz)
        return None
    if subharmonic_norm(hb_sub, z1[:-1]) < 0.1 * SWITCH_STEP:
        return None  # fell back onto the parent
    secant = z1 - z_star
    from dataclasses import replace

    sub_settings = replace(settings, max_points=min(settings.max_points, MAX_SUB_POINTS), max_dlam=None,
                           ds_initial=min(4.0 * settings.ds_initial, settings.ds_max),
                           at_point=stability_steps(hb_sub, None))
    curve = continue_curve(hb_sub, z1[:-1], z1[-1], lam_min, lam_max, settings=sub_settings,
                           stop=_sub_stop(hb_sub, subharmonic_norm(hb_sub, z1[:-1])),
                           initial_tangent=secant / np.linalg.norm(secant))
    ys = np.array([y_star] + curve.y)
    lams = np.array([bif.lam] + curve.lam)
    mus = [floquet(hb_sub, y_star, bif.lam).multipliers] + curve.data
    if curve.stopped.startswith("sub-harmonic"):
        norms = [subharmonic_norm(hb_sub, y) for y in ys]
        end = int(np.argmin(norms[-3:])) + len(norms) - 3
        ys, lams = ys[:end + 1], lams[:end + 1]
        f_end = hb_sub.frequency_hz(lams[-1])
        near = [e for e in ends if e is not bif and abs(e.frequency_hz - f_end) < 0.05 * f_end]
        if near:  # end exactly at the parent's bifurcation point (embedded)
            e = min(near, key=lambda e: abs(e.frequency_hz - f_end))
            y_end = hb_sub.unknowns_from(parent.hb, e.y, factor)
            if norms[end] > 0.0 and abs(hb_sub.frequency_hz(lams[-1]) - e.frequency_hz) > 0.0:
                ys, lams = np.vstack([ys, y_end]), np.append(lams, e.lam)
                mus = mus[:end + 1] + [floquet(hb_sub, y_end, e.lam).multipliers]
    tl = np.array([curve.tangent[0][-1]] + [t[-1] for t in curve.tangent])
    tl = np.concatenate([tl, np.full(max(len(lams) - len(tl), 0), tl[-1])])[:len(lams)]
    br = Branch(len(fr.branches), hb_sub, ys, lams, mus[:len(lams)], parent.id, bif, curve.stopped, tl)
    fr.branches.append(br)
    return br


def frequency_response(model, amplitude_m: float, f_min_hz: float, f_max_hz: float, n_harmonics: int = 9,
                       switch_branches: bool = True, tolerance_hz: float = 1e-4,
                       settings: ContinuationSettings | None = None, omega_ref_rad_s: float | None = None,
                       start_y=None, start_below: bool = False) -> FrequencyResponse:
    """Every branch of periodic responses of ``model`` at excitation amplitude ``amplitude_m`` (0-pk, m)
    between ``f_min_hz`` and ``f_max_hz`` (see the module docstring).

    Parameters
    ----------
    model : HB model
        :func:`qzs_drake.analyses.hbm.models.hb_model` of a parameter set, an
        ``IsolatorModel``, a quarter-car model or a ``DuffingModel``.
    amplitude_m : float
        Excitation amplitude, m (0-pk; the model's excitation signal).
    f_min_hz, f_max_hz : float
        The frequency range, Hz (0 < f_min_hz < f_max_hz).
    n_harmonics : int
        H, harmonics of the forcing frequency in the Fourier series.
    switch_branches : bool
        Follow the period-2 / period-3 branches born at period doublings (triplings).
    tolerance_hz : float
        How closely bifurcations are located, Hz.
    settings : ContinuationSettings, optional
        Step control of the continuation.
    omega_ref_rad_s : float, optional
        Frequency scale of the unknowns (default: the range's geometric mean).
    start_y : array, optional
        Starting unknowns at ``f_min_hz`` (default: solved from rest).
    start_below : bool
        Where no periodic solution is found from rest at ``f_min_hz`` (next to a resonance, a jump),
        start at ``f_min_hz / factor`` for the factors of ``LOWER_STARTS`` (lower down the response is
        nearly quasi-static) and continue up into the range: every branch through the range, its folds
        included (``python -m qzs_drake.frf --direction branches``).  Off by default: a sweep's
        rows then come from the time domain, which starts at ``f_min_hz`` as a stepped sine does
        (a start below would follow the branch a sweep from lower down sees).

    Returns
    -------
    FrequencyResponse
        ``branches`` (each with ``frequency_hz``, ``stable``, ``multipliers``) and
        ``bifurcations`` (``kind``: "fold", "period_doubling", ...; ``frequency_hz``).

    Raises
    ------
    ValueError
        A bad frequency range.
    qzs_drake.analyses.hbm.harmonic_balance.NewtonFailure
        No periodic solution at the start of the range.

    Examples
    --------
    The hardening Duffing oscillator q'' + 0.05 q' + q + q^3 = 0.1 sin(w t) with one harmonic:
    every point of the branch solves the single-harmonic balance of Nayfeh & Mook in closed
    form, and the branch bends over in two folds (the jump up and the jump down).

    >>> import numpy as np
    >>> from qzs_drake.analyses.hbm.duffing import DuffingModel, single_harmonic_amplitude_residual
    >>> fr = frequency_response(DuffingModel(), 1.0, 0.1, 0.3, n_harmonics=1)
    >>> branch = fr.branches[0]
    >>> a = np.array([np.hypot(*branch.hb.coefficients(y)[1:3, 0]) for y in branch.y])
    >>> residual = single_harmonic_amplitude_residual(a, 2 * np.pi * branch.frequency_hz, 1.0, 0.05, 1.0, 1.0, 0.1)
    >>> bool(np.abs(residual).max() < 1e-6 * 0.1 ** 2)
    True
    >>> sum(b.kind == "fold" for b in fr.bifurcations), bool(branch.stable.all())
    (2, False)
    """
    if not (0.0 < f_min_hz < f_max_hz and math.isfinite(f_max_hz)):
        raise ValueError(f"frequencies: need 0 < f_min_hz < f_max_hz, got {f_min_hz!r}, {f_max_hz!r}")
    w_ref = omega_ref_rad_s or 2.0 * math.pi * math.sqrt(f_min_hz * f_max_hz)
    hb = HarmonicBalance(model, amplitude_m, n_harmonics, 1, w_ref)
    lam_min, lam_max = hb.lam(f_min_hz), hb.lam(f_max_hz)
    if settings is None:
        settings = ContinuationSettings()
    if settings.at_point is None:
        from dataclasses import replace

        settings = replace(settings, at_point=stability_steps(hb, (lam_max - lam_min) / MIN_POINTS_IN_RANGE))
    margin = 0.002 * (lam_max - lam_min)
    lam_start = lam_min - margin
    try:
        if start_y is None:
            y0, _ = solve_from_rest(hb, lam_start)
        else:
            y0, _ = solve_at(hb, start_y, lam_start)
    except NewtonFailure as exc:
        # near a resonance (or a jump) the solution from rest may not be found; lower down the response
        # is nearly quasi-static and it is: start there and continue up into the range
        tried = [hb.frequency_hz(lam_start)]
        y0 = None
        if start_y is None and start_below:
            for factor in LOWER_STARTS:
                lam_try = lam_min / factor
                tried.append(hb.frequency_hz(lam_try))
                try:
                    y0, _ = solve_from_rest(hb, lam_try)
                except NewtonFailure:
                    continue
                lam_start = lam_try
                log.info("no periodic solution from rest at %.4g Hz; the branch starts at %.4g Hz", tried[0], tried[-1])
                break
        if y0 is None:
            where = "the start of the range and below it" if len(tried) > 1 else "the start of the range"
            raise NewtonFailure(f"harmonic balance of {getattr(model, 'name', 'the model')} at "
                                f"{amplitude_m * 1e3:g} mm: no periodic solution found from rest (amplitude ramped) "
                                f"at {', '.join(f'{f:.4g}' for f in tried)} Hz, {where}: {exc}") from None
    curve = continue_curve(hb, y0, lam_start, lam_start - margin, lam_max + margin, settings=settings)
    ys, lams = np.array(curve.y), np.array(curve.lam)
    fr = FrequencyResponse(model, amplitude_m, f_min_hz, f_max_hz)
    main = Branch(0, hb, ys, lams, curve.data, stopped=curve.stopped,
                  tangent_lam=np.array([t[-1] for t in curve.tangent]))
    fr.branches.append(main)
    if np.max(lams) < lam_max:
        # the branch turned back (e.g. a fold onto a large-amplitude branch) before the top of the
        # range: start again from rest at the top and continue downwards until it meets branch 0
        try:
            y1, _ = solve_from_rest(hb, lam_max + margin)
            down = continue_curve(hb, y1, lam_max + margin, lam_min - 2 * margin, lam_max + 2 * margin, -1.0,
                                  settings=settings, stop=_meets(ys, lams))
            ys1, lams1 = np.array(down.y), np.array(down.lam)
            fr.branches.append(Branch(1, hb, ys1, lams1, down.data, stopped=down.stopped,
                                      tangent_lam=np.array([t[-1] for t in down.tangent])))
        except NewtonFailure:
            log.info("no period-1 solution from rest at %.4g Hz", f_max_hz)
    queue = list(fr.branches)
    while queue:
        br = queue.pop(0)
        found = _branch_bifurcations(br, tolerance_hz)
        located = [bif for _, bif in found]
        _insert_bifurcations(br, found)
        for bif in located:
            fr.bifurcations.append(bif)
            if not switch_branches or bif.kind not in ("period_doubling", "period_tripling"):
                continue
            # the other end of a period-2 branch already followed ends here: no second switch
            if any(b.parent == br.id and b.born_at is not None and len(b.lam) and
                   abs(b.frequency_hz[-1] - bif.frequency_hz) < 0.05 for b in fr.branches):
                continue
            new = _switch(fr, br, bif, lam_min - margin, lam_max + margin, settings, n_harmonics,
                          [b for b in located if b.kind == bif.kind])
            if new is not None:
                queue.append(new)
    return fr


def add_subharmonic_branch(fr: FrequencyResponse, nu: int, frequency_hz: float, n_harmonics: int | None = None,
                           start_coefficients=None, amplitudes=(0.5, 1.0, 2.0), phases: int = 4,
                           tolerance_hz: float = 1e-4, settings: ContinuationSettings | None = None,
                           start_internal_coefficients=None):
    """Find and follow an f/``nu`` sub-harmonic branch through ``frequency_hz`` that is not born on
    the computed branches (an isolated branch, as the 1/3 sub-harmonic of a hardening oscillator
    usually is: it appears in a pair of folds, not at a local bifurcation of the period-1 branch).

    Newton in the omega/nu basis from ``start_coefficients`` (Q, (2 H nu + 1, n), m: e.g. a Fourier
    fit of a time-domain orbit that shows the f/nu line), or else from the linear forced response
    plus a sub-harmonic of ``amplitudes`` x the excitation amplitude at ``phases`` phases (in the
    first coordinate); a model with internal states starts them from ``start_internal_coefficients``
    (Z, (2 H nu + 1, s), m), or else from the linear forced response.  A solution with sub-harmonic
    content is continued both ways, its multipliers and bifurcations
    computed, and it is appended to ``fr.branches`` (its bifurcations to ``fr.bifurcations``).
    Returns the Branch, or None when no sub-harmonic solution was found."""
    if nu not in (2, 3):
        raise ValueError(f"nu: 2 or 3, got {nu!r}")
    parent = fr.branches[0].hb
    H = (n_harmonics or parent.n_harmonics) * nu
    hb = HarmonicBalance(parent.model, parent.amplitude_m, H, nu, parent.omega_ref_rad_s)
    lam = hb.lam(frequency_hz)
    guesses = []
    Z = None
    if hb.s:  # the internal states start from the linear forced response (or as given)
        Z = hb.internal_coefficients(hb.initial_unknowns(lam)) if start_internal_coefficients is None \
            else np.asarray(start_internal_coefficients, dtype=float)
    if start_coefficients is not None:
        guesses.append(hb.unknowns(np.asarray(start_coefficients, dtype=float), Z))
    else:
        base = hb.coefficients(hb.initial_unknowns(lam))
        for a in amplitudes:
            for ph in np.linspace(0.0, 2.0 * np.pi / nu, phases, endpoint=False):
                Q = base.copy()
                Q[1] += a * hb.amplitude_m * math.cos(ph)
                Q[2] += a * hb.amplitude_m * math.sin(ph)
                guesses.append(hb.unknowns(Q, Z))
    y0 = None
    for g in guesses:
        try:
            y, _ = solve_at(hb, g, lam)
        except NewtonFailure:
            continue
        if subharmonic_norm(hb, y) > 1e-3 * max(1.0, float(np.linalg.norm(y))):
            y0 = y
            break
    if y0 is None:
        return None
    lam_min, lam_max = hb.lam(fr.f_min_hz), hb.lam(fr.f_max_hz)
    from dataclasses import replace

    s = replace(settings or ContinuationSettings(), at_point=stability_steps(hb, None), max_points=MAX_SUB_POINTS)
    halves = [continue_curve(hb, y0, lam, lam_min, lam_max, d, settings=s, stop=_sub_stop(hb, 0.0))
              for d in (-1.0, 1.0)]
    down, up = halves
    ys = np.array(down.y[::-1] + up.y[1:])
    lams = np.array(down.lam[::-1] + up.lam[1:])
    mus = down.data[::-1] + up.data[1:]
    tl = np.array([-t[-1] for t in down.tangent[::-1]] + [t[-1] for t in up.tangent[1:]])
    br = Branch(len(fr.branches), hb, ys, lams, mus, stopped=f"{down.stopped}; {up.stopped}", tangent_lam=tl)
    fr.branches.append(br)
    found = _branch_bifurcations(br, tolerance_hz)
    _insert_bifurcations(br, found)
    fr.bifurcations.extend(b for _, b in found)
    return br
