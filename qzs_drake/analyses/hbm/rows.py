"""Sweep rows from harmonic-balance solutions, in the stepped sine's schema, and sweeps from branches.

A row (:func:`solution_row`) has every key of ``SweepPoint.as_dict``
(``qzs_drake.analyses.stepped_sine``), computed from the Fourier coefficients:

* ``transmissibility_db``: first harmonic 20 log10(|Y_f| / |U_f|) at the forcing frequency;
  peak-to-peak from the orbit sampled densely (``dense_samples`` per response period, the
  extremes refined by a parabola); RMS by Parseval, mean removed -- the same three
  definitions as ``qzs_drake.analyses.harmonics.transmissibility_db``;
* ``components``: every harmonic k omega_b (k f / nu) above ``component_threshold`` of the
  largest, labelled as ``identify_components`` labels them (f, 2f, f/2, 3f/2, ...);
* ``steady``: the orbit is stable (Floquet); ``period_multiple``: nu; ``periods_simulated``: 0.

plus ``method`` ("hbm"), ``stability`` ("stable"/"unstable"), ``branch_id``, ``branch_kind``,
``largest_multiplier`` (modulus) and ``largest_multiplier_complex`` ([re, im]),
``n_harmonics``, ``h_change_db`` (largest change of the three dB values when H grows by
``h_check_extra`` nu harmonics -- one Newton step at the larger H from the padded solution,
which to first order is the whole change: the row's own convergence check in H; the row
reports the larger H's answer; where the spectrum shows the series converged -- the output's
top two harmonics below ``spectral_tail`` of its largest -- the step is skipped and the
change bounded by 8.7 x that tail: the row answers at H, ``n_harmonics`` says which),
``converged_in_h`` (h_change_db below ``h_tolerance_db``, and
False on an orbit the model says cannot converge in H: a disk on its seat, the stack lifting
off; a time-domain fallback row keeps that False, else None) and ``warnings`` (outside the
model's valid range, seat contact, lift-off, node snaps, not converged in H, no stable
periodic solution).

Sweeps (:func:`sweep_rows`): an up (down) sweep follows a stable branch segment for as long
as it covers the next frequency; where it ends (a fold, a period doubling) it jumps to the
stable solution nearest in the output's first harmonic (at a period doubling that is the
branch born there, at a fold the other stable side).  Where no stable periodic solution
exists, the row is the least unstable solution and is flagged (time-domain fallback).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from qzs_drake.analyses.harmonics import Component
from qzs_drake.analyses.sweep_rows import first_harmonic_keys, signal_unit_from_name
from qzs_drake.errors import ComputationError
from qzs_drake.analyses.hbm.floquet import floquet
from qzs_drake.analyses.hbm.harmonic_balance import HarmonicBalance

DIRECTIONS = ("up", "down", "both")


@dataclass(frozen=True)
class RowSettings:
    dense_samples: int = 512  # peak-to-peak: extremes on this grid, refined by a parabola
    component_threshold: float = 1e-3
    h_check_extra: int = 4  # harmonics of the forcing frequency added for the convergence check
    h_tolerance_db: float = 0.01
    newton_tolerance: float = 1e-10
    # skip the H step where the spectrum says it is not needed: the output's top two harmonics (of the base
    # frequency) below this fraction of its largest one (their whole dB weight 8.7 x that: 1e-5 -> 9e-5 dB);
    # None: always take the step
    spectral_tail: float | None = 1e-5


def _wrap_deg(phase):
    return phase - 360.0 * math.ceil((phase - 180.0) / 360.0)


def _peak_to_peak(hb, c, samples):
    v = hb.basis.uniform_synthesis(samples) @ c

    def extreme(j):
        a, b, cc = v[j - 1], v[j], v[(j + 1) % v.size]
        den = a - 2.0 * b + cc
        return b if den == 0.0 else b - (cc - a) ** 2 / (8.0 * den)

    return extreme(int(np.argmax(v))) - extreme(int(np.argmin(v)))


def transmissibility(hb: HarmonicBalance, y, lam, settings: RowSettings = RowSettings()) -> dict:
    """First-harmonic, peak-to-peak and RMS transmissibility (dB), phase (deg), and the signals'
    coefficients, of the HB solution (y, lambda)."""
    model = hb.model
    cu = hb.signal_coefficients(model.input_signal, y, lam)
    cy = hb.signal_coefficients(model.output_signal, y, lam)
    nu = hb.subharmonic
    au, bu = cu[2 * nu - 1], cu[2 * nu]
    ay, by = cy[2 * nu - 1], cy[2 * nu]
    h_in, h_out = math.hypot(au, bu), math.hypot(ay, by)
    rms_in = math.sqrt(0.5 * float(np.sum(cu[1:] ** 2)))
    rms_out = math.sqrt(0.5 * float(np.sum(cy[1:] ** 2)))
    ptp_in = _peak_to_peak(hb, cu, settings.dense_samples)
    ptp_out = _peak_to_peak(hb, cy, settings.dense_samples)
    phase = _wrap_deg(math.degrees(math.atan2(-by, ay) - math.atan2(-bu, au)))
    return {"first_harmonic": 20.0 * math.log10(h_out / h_in), "peak_to_peak": 20.0 * math.log10(ptp_out / ptp_in),
            "rms": 20.0 * math.log10(rms_out / rms_in), "phase_deg": phase, "input_first_harmonic": h_in,
            "output_first_harmonic": h_out, "output_coefficients": cy}


def components(hb: HarmonicBalance, cy, frequency_hz, threshold) -> list:
    nu = hb.subharmonic
    amps = hb.basis.amplitudes(cy)[1:]
    top = float(np.max(amps)) if amps.size else 0.0
    out = []
    for k, a in enumerate(amps, start=1):
        if top == 0.0 or a < threshold * top:
            continue
        order = Fraction(k, nu)
        kind = "harmonic" if order.denominator == 1 else "subharmonic"
        phase = math.atan2(-cy[2 * k], cy[2 * k - 1])
        out.append(Component(kind, frequency_hz * k / nu, float(a), phase, order).as_dict())
    return out


def row_first_harmonic_names(model) -> tuple:
    """The rows' first-harmonic keys for an HB model (the unit from its output signal's name:
    ``mass_acc_m_s2`` -> ``output_first_harmonic_m_s2``), as the stepped sine of the same rig names them."""
    signal = getattr(model, "output_signal", None)
    return first_harmonic_keys(signal_unit_from_name(getattr(signal, "name", "")))


def _higher_h(hb: HarmonicBalance, extra: int) -> HarmonicBalance:
    """The same problem with ``extra`` x nu more harmonics, for the per-row convergence check (kept on
    the problem, built once)."""
    cache = hb.__dict__.setdefault("_higher_h", {})
    if extra not in cache:
        cache[extra] = HarmonicBalance(hb.model, hb.amplitude_m, hb.n_harmonics + extra * hb.subharmonic,
                                       hb.subharmonic, hb.omega_ref_rad_s)
    return cache[extra]


def spectral_tail(hb: HarmonicBalance, c) -> float:
    """The largest amplitude of the top two harmonics of the coefficients ``c`` (2 H + 1,) over their largest
    amplitude (harmonics >= 1): how far the truncated series has decayed (0 for a zero signal)."""
    amps = hb.basis.amplitudes(c)[1:]
    top = float(np.max(amps)) if amps.size else 0.0
    return float(np.max(amps[-2:]) / top) if top > 0.0 else 0.0


def _h_step(hb, y, lam, settings, base):
    """(problem, unknowns, transmissibility, change in dB) after one Newton step at H + ``h_check_extra`` nu
    from the padded solution (the convergence check in H; the larger H's answer)."""
    hb2 = _higher_h(hb, settings.h_check_extra)
    y2 = hb2.unknowns_from(hb, y)  # padded with zero harmonics (Z with Q for a model with internal states)
    # one Newton step at the larger H from the padded solution: the change it makes estimates the
    # truncation error (quadratic convergence: the step is the error to first order)
    r2, J2, _ = hb2.residual(y2, lam)
    try:
        y2 = y2 - np.linalg.solve(J2, r2)
    except np.linalg.LinAlgError:
        return hb, y, base, math.inf
    tr = transmissibility(hb2, y2, lam, settings)
    return hb2, y2, tr, max(abs(tr[k] - base[k]) for k in ("first_harmonic", "peak_to_peak", "rms"))


def solution_row(hb: HarmonicBalance, y, lam, direction: str = "branch", branch_id: int = 0,
                 settings: RowSettings = RowSettings(), extra_warnings=(), frequency_hz=None,
                 floquet_result=None) -> dict:
    """One row (see the module docstring) for the HB solution (y, lambda) of ``hb``; ``frequency_hz``:
    the requested frequency, reported as given (lambda carries it to rounding); ``floquet_result``: the
    multipliers of (y, lambda) on ``hb`` if at hand (used when the row answers at that H)."""
    f = hb.frequency_hz(lam) if frequency_hz is None else float(frequency_hz)
    warnings = list(extra_warnings)
    base = transmissibility(hb, y, lam, settings)
    tail = spectral_tail(hb, base["output_coefficients"])
    if settings.spectral_tail is not None and tail < settings.spectral_tail:
        use, y_use, tr, change = hb, y, base, 8.7 * tail
    else:
        use, y_use, tr, change = _h_step(hb, y, lam, settings, base)
    check = use.model.check_orbit(*use.orbit(y_use, lam, use.basis.tau, use.basis.E))
    # a seat contact or lift-off on the orbit: the series does not converge in H, whatever one step says
    converged = change <= settings.h_tolerance_db and check.converges_in_h
    if change > settings.h_tolerance_db:
        warnings.append(f"not converged in H: the transmissibility changes by {change:.3g} dB from H = "
                        f"{hb.n_harmonics} to {use.n_harmonics}")
    fl = floquet_result if floquet_result is not None and use is hb else floquet(use, y_use, lam)
    stable = fl.stable()
    warnings.extend(check.warnings)
    comps = components(use, tr["output_coefficients"], f, settings.component_threshold)
    periodic = use.subharmonic == 1 or all(c["kind"] == "harmonic" for c in comps)
    mu = fl.largest
    if not np.isfinite(abs(mu)):
        warnings.append("the Floquet multipliers overflow (an extremely unstable orbit)")
    finite = bool(np.isfinite(abs(mu)))
    input_key, output_key = row_first_harmonic_names(use.model)
    return {
        "frequency_hz": f,
        "direction": direction,
        "transmissibility_db": {k: tr[k] for k in ("first_harmonic", "peak_to_peak", "rms")},
        "phase_deg": tr["phase_deg"],
        "periodic_at_forcing_period": periodic,
        "steady": bool(stable),
        "period_multiple": 1 if periodic else use.subharmonic,
        "steady_tolerance": settings.newton_tolerance,
        "periods_simulated": 0,
        "periods_analysed": use.subharmonic,
        "amplitude_mm": use.amplitude_m * 1e3,
        "amplitude_mm_pk_pk": use.amplitude_m * 2e3,
        input_key: tr["input_first_harmonic"],
        output_key: tr["output_first_harmonic"],
        "components": comps,
        "method": "hbm",
        "stability": "stable" if stable else "unstable",
        "branch_id": branch_id,
        "branch_kind": f"period-{use.subharmonic}",
        "largest_multiplier": fl.largest_modulus if finite else None,
        "largest_multiplier_complex": [mu.real, mu.imag] if finite else None,
        "n_harmonics": use.n_harmonics,
        "h_change_db": change if math.isfinite(change) else None,
        "converged_in_h": bool(converged),
        "fallback": "time_domain" if check.fallback else None,
        "warnings": warnings,
    }


def branch_rows(fr, frequencies_hz, settings: RowSettings = RowSettings()) -> list:
    """Every solution of every branch at each frequency (stable and unstable), direction "branch"."""
    rows = []
    for f in sorted(frequencies_hz):
        for br in fr.branches:
            for y, lam, _ in br.solutions_at(f):
                rows.append(solution_row(br.hb, y, lam, "branch", br.id, settings, frequency_hz=f))
    return rows


def _segments(br):
    """Maximal runs [i, j] of stable points of a branch, with the frequency interval they cover."""
    stable = br.stable
    f = br.frequency_hz
    out, i = [], None
    for k, s in enumerate(list(stable) + [False]):
        if s and i is None:
            i = k
        elif not s and i is not None:
            j = k - 1
            lo_i = i - 1 if i > 0 else i  # the located bifurcation lies between i - 1 and i
            hi_j = j + 1 if j + 1 < len(f) else j
            out.append((br, lo_i, hi_j))
            i = None
    return out


def _coverage(fr) -> str:
    return ", ".join(f"{br.frequency_hz.min():.4g}-{br.frequency_hz.max():.4g} Hz" for br in fr.branches)


def coverage_text(fr) -> str:
    """Which frequencies the branches of ``fr`` cover and why each stopped, for the messages of
    frequencies no branch reaches: ``"branch 0 (period-1) covers 0.481-1.276 Hz, stopped: step
    length below ds_min"``."""
    parts = []
    for br in fr.branches:
        f = br.frequency_hz
        text = f"branch {br.id} ({br.kind}) covers {f.min():.4g}-{f.max():.4g} Hz"
        if br.stopped and br.stopped != "left the frequency range":
            text += f", stopped: {br.stopped}"
        parts.append(text)
    return "; ".join(parts) or "no branch was computed"


def unreached_reason(fr, frequency_hz) -> str:
    """Why harmonic balance has no solution at ``frequency_hz`` (no branch of ``fr`` reaches it)."""
    return f"no harmonic-balance branch reaches {frequency_hz:g} Hz ({coverage_text(fr)})"


def _first_harmonic_output(hb, y, lam):
    c = hb.signal_coefficients(hb.model.output_signal, y, lam)
    nu = hb.subharmonic
    return complex(c[2 * nu - 1], c[2 * nu])


def sweep_rows(fr, frequencies_hz, direction: str = "up", settings: RowSettings = RowSettings(),
               time_domain=None) -> list:
    """Rows of an up, down or both-ways sweep answered from the branches of ``fr`` (module docstring).

    ``time_domain(frequency_hz, direction, start_state) -> (row, end_state)``: the fallback for rows
    that harmonic balance cannot answer (node snaps, seat contact, lift-off, no stable periodic
    orbit), started from the state the sweep is in (the previous row's HB orbit at phase 0, [q, q'] --
    [q, q', z] for a model with internal states -- or the previous fallback's end state), as a
    stepped sine would be; its row replaces the HB row, keeping
    the HB row's warnings, with ``method`` "stepped_sine" and ``fallback`` "time_domain"
    (``converged_in_h`` False where the model said the orbit cannot converge in H)."""
    if direction not in DIRECTIONS:
        raise ValueError(f"direction: must be one of {DIRECTIONS}, got {direction!r}")
    freqs = sorted(float(f) for f in frequencies_hz)
    plan = ([("up", f) for f in freqs] if direction in ("up", "both") else []) + \
           ([("down", f) for f in reversed(freqs)] if direction in ("down", "both") else [])
    segments = [s for br in fr.branches for s in _segments(br)]
    rows, current, last_h1, state = [], None, None, None
    for way, f in plan:
        candidates = []
        for seg in segments:
            br, lo, hi = seg
            for y, lam, k in br.solutions_at(f, (lo, hi)):
                # inside the run of stable points it is stable; on the end pieces (which reach past a
                # stable point to the bifurcation) check it
                if lo < k < hi - 1 or floquet(br.hb, y, lam).stable():
                    candidates.append((seg, y, lam))
        extra = []
        if not candidates:  # no stable periodic orbit: the least unstable one, flagged
            every = [((br, 0, len(br.lam) - 1), y, lam) for br in fr.branches for y, lam, _ in br.solutions_at(f)]
            if not every and time_domain is not None:  # no branch reaches f: the stepped sine answers
                row, state = time_domain(f, way, state)
                rows.append(time_domain_row(row, f"{unreached_reason(fr, f)}; answered in the time domain"))
                current = None
                continue
            if not every:
                raise ComputationError(f"harmonic balance, {fr.model.name} at {fr.amplitude_m * 1e3:g} mm: no "
                                       f"branch computed reaches {f:g} Hz (branches cover "
                                       f"{_coverage(fr)}); use the stepped sine here")
            candidates = [min(every, key=lambda c: floquet(c[0][0].hb, c[1], c[2]).largest_modulus)]
            extra.append("no stable periodic solution at this frequency (quasi-periodic or chaotic response?): "
                         "the least unstable periodic orbit is given; time-domain fallback")
        same = [c for c in candidates if c[0] is current]
        if same:
            choice = same[0]
        elif last_h1 is None:
            choice = min(candidates, key=lambda c: (c[0][0].id, -abs(_first_harmonic_output(c[0][0].hb, c[1], c[2]))))
        else:
            choice = min(candidates, key=lambda c: abs(_first_harmonic_output(c[0][0].hb, c[1], c[2]) - last_h1))
        (br, _, _), y, lam = choice
        current = choice[0]
        last_h1 = _first_harmonic_output(br.hb, y, lam)
        row = solution_row(br.hb, y, lam, way, br.id, settings, extra, frequency_hz=f)
        if extra:
            row["fallback"] = "time_domain"
        if row["fallback"] and time_domain is not None:
            td, state = time_domain(f, way, state)
            td = dict(td)
            td.update(method="stepped_sine", fallback="time_domain", warnings=row["warnings"], branch_id=None,
                      branch_kind=None, stability=None, largest_multiplier=None,
                      largest_multiplier_complex=None, n_harmonics=None, h_change_db=None,
                      converged_in_h=False if row["converged_in_h"] is False else None)
            row = td
        else:
            E0 = br.hb.basis.uniform_synthesis(1)
            q, qd, _, _ = br.hb.orbit(y, lam, np.zeros(1), E0)
            state = np.concatenate([q[0], qd[0]])
            if br.hb.s:
                state = np.concatenate([state, br.hb.internal_orbit(y, lam, np.zeros(1), E0)[0]])
        rows.append(row)
    return rows


def time_domain_row(row: dict, reason: str) -> dict:
    """A stepped-sine row in place of a harmonic-balance one: ``method`` "stepped_sine", ``fallback``
    "time_domain", the HB keys None, ``reason`` added to its warnings."""
    row = dict(row)
    row.update(method="stepped_sine", fallback="time_domain", branch_id=None, branch_kind=None, stability=None,
               largest_multiplier=None, largest_multiplier_complex=None, n_harmonics=None, h_change_db=None,
               converged_in_h=None, warnings=list(row.get("warnings") or []) + [reason])
    return row


def branch_curves(fr, settings: RowSettings = RowSettings()) -> list:
    """Every continued point of every branch as curves for plots and JSON: per branch ``branch_id``,
    ``branch_kind``, ``parent``, ``stopped``, ``frequency_hz``, ``transmissibility_db``
    {first_harmonic, peak_to_peak, rms} lists,
    ``stable`` and ``largest_multiplier`` lists (no Newton: the continuation's own points)."""
    out = []
    for br in fr.branches:
        t = [transmissibility(br.hb, y, lam, settings) for y, lam in zip(br.y, br.lam)]
        out.append({"branch_id": br.id, "branch_kind": br.kind, "parent": br.parent, "stopped": br.stopped,
                    "frequency_hz": br.frequency_hz.tolist(),
                    "transmissibility_db": {k: [float(v[k]) for v in t] for k in ("first_harmonic", "peak_to_peak", "rms")},
                    "stable": [bool(s) for s in br.stable],
                    "largest_multiplier": [float(m) if np.isfinite(m) else None for m in br.largest_modulus]})
    return out
