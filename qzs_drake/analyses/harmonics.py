"""Harmonic analysis of sampled signals: pure numpy, no Drake.

Everything here works on a record ``(t_s, y)`` -- times in seconds, any signal unit --
and a known excitation frequency ``frequency_hz`` (Hz).  Amplitudes are *peak*
amplitudes in the unit of ``y``; phases are radians, against absolute time t = 0, in the
convention

    y(t) ~= mean + amplitude * cos(2 pi f t + phase_rad).

* :func:`first_harmonic` -- the least-squares fit of ``a cos(2 pi f t) + b sin(2 pi f t) + c``
  over the whole record (no FFT, so no leakage).  This exact definition is the contract of
  ../shared/spec/measurement-format.md ("first-harmonic amplitude of a signal"); the
  calibration code imports it from here.
* :func:`harmonic_fit` -- several orders at once (super-harmonics k f, sub-harmonics
  m f / n), one joint least-squares fit.
* :func:`steady_state` -- is the response periodic at the forcing period yet (or at 2 or
  3 forcing periods), and since when, by comparing successive periods.
* :func:`amplitude_spectrum` -- a single-sided amplitude spectrum with leakage control
  (trim to whole forcing periods and/or a Hann window, amplitude-corrected).
* :func:`identify_components` -- what the response is made of: harmonics k f,
  sub-harmonics m f / n (n = 2, 3), and "other" lines that are neither (a free vibration
  at a natural frequency, quasi-periodic or chaotic content), each with its frequency and
  amplitude.
* :func:`transmissibility_db` -- first-harmonic, peak-to-peak (seed 000's definition) and
  RMS transmissibility in dB.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import NamedTuple

import numpy as np

WINDOWS = ("hann", "rectangular")
COMPONENT_KINDS = ("harmonic", "subharmonic", "other")


# ----------------------------------------------------------------- input checks
def _check_frequency(frequency_hz, name="frequency_hz") -> float:
    if isinstance(frequency_hz, bool) or not isinstance(frequency_hz, (int, float, np.floating, np.integer)):
        raise ValueError(f"{name}: expected a number in Hz, got {frequency_hz!r}")
    f = float(frequency_hz)
    if not math.isfinite(f) or f <= 0.0:
        raise ValueError(f"{name}: must be a finite frequency > 0 Hz, got {frequency_hz!r}")
    return f


def _check_record(t_s, y, y_name="y", min_samples=3):
    """(t, y) as float arrays: same length, finite, strictly increasing times."""
    t = np.asarray(t_s, dtype=float)
    v = np.asarray(y, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t_s: expected a 1-D array of times, got shape {t.shape}")
    if v.shape != t.shape:
        raise ValueError(f"{y_name}: shape {v.shape} does not match t_s {t.shape}")
    if t.size < min_samples:
        raise ValueError(f"t_s: need at least {min_samples} samples, got {t.size}")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise ValueError(f"t_s: non-finite time at index {int(bad[0])}")
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        raise ValueError(f"{y_name}: non-finite value ({v[bad[0]]!r}) at index {int(bad[0])}, t = {t[bad[0]]!r} s")
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0.0)
    if bad.size:
        raise ValueError(f"t_s: times must increase strictly; t[{int(bad[0]) + 1}] = {t[bad[0] + 1]!r} s "
                         f"follows t[{int(bad[0])}] = {t[bad[0]]!r} s")
    return t, v


def _record_duration_s(t: np.ndarray) -> float:
    """Duration a sampled record represents: n samples of mean spacing dt span n * dt."""
    return float(t[-1] - t[0]) * t.size / (t.size - 1)


def _sample_step_s(t: np.ndarray, what="t_s") -> float:
    """The step of a uniformly sampled record; refuses non-uniform sampling."""
    steps = np.diff(t)
    dt = float(np.mean(steps))
    worst = float(np.max(np.abs(steps - dt)))
    if worst > 1e-6 * dt + 1e-12:
        raise ValueError(f"{what}: sampling must be uniform for a spectrum (step varies by {worst:.3g} s "
                         f"around {dt:.6g} s)")
    return dt


# --------------------------------------------------------------- least squares
def _design_matrix(t: np.ndarray, frequencies_hz) -> np.ndarray:
    """Columns [1, cos(w1 t), sin(w1 t), cos(w2 t), sin(w2 t), ...]."""
    cols = [np.ones_like(t)]
    for f in frequencies_hz:
        wt = 2.0 * math.pi * f * t
        cols.append(np.cos(wt))
        cols.append(np.sin(wt))
    return np.column_stack(cols)


def _least_squares(t, y, frequencies_hz, what="orders"):
    """Coefficients [c, a1, b1, a2, b2, ...] and the residual of y - fit.

    Normal equations with one step of iterative refinement (far faster than an SVD of
    the tall design matrix, and as accurate at the conditioning allowed here).  A fit
    whose frequencies the record cannot tell apart is refused, naming ``what``.
    """
    A = _design_matrix(t, frequencies_hz)
    G = A.T @ A
    eig = np.linalg.eigvalsh(G)
    # singular-value ratio sqrt(eig_min / eig_max) ~ pi * df * duration for two
    # frequencies df apart: below 1e-2 the record cannot resolve them (noise amplified
    # more than 100 times), so the fit is refused.
    if not eig[0] > 1e-4 * eig[-1]:
        raise ValueError(
            f"{what}: the record ({t.size} samples over {_record_duration_s(t):.6g} s) cannot separate "
            f"the frequencies {[round(float(f), 9) for f in frequencies_hz]} Hz; use a longer record")
    coeffs = np.linalg.solve(G, A.T @ y)
    residual = y - A @ coeffs
    coeffs = coeffs + np.linalg.solve(G, A.T @ residual)
    return coeffs, y - A @ coeffs


def _amplitude_phase(a: float, b: float) -> tuple[float, float]:
    # a cos(wt) + b sin(wt) = R cos(wt + phi), R = hypot(a, b), phi = atan2(-b, a)
    return math.hypot(a, b), math.atan2(-b, a)


class FirstHarmonic(NamedTuple):
    """``y ~= mean + amplitude * cos(2 pi f t + phase_rad)``; amplitude is peak, unit of y."""

    amplitude: float
    phase_rad: float
    mean: float


def first_harmonic(t_s, y, frequency_hz) -> FirstHarmonic:
    """First-harmonic amplitude, phase and mean of ``y`` at ``frequency_hz`` (Hz).

    The least-squares fit of ``a cos(2 pi f t) + b sin(2 pi f t) + c`` over the whole
    record, exactly as ../shared/spec/measurement-format.md defines "first-harmonic
    amplitude" (no FFT, so no leakage; the record need not hold whole periods, but must
    span at least one).  Returns ``(amplitude, phase_rad, mean)`` with amplitude =
    hypot(a, b) (peak, unit of y), phase_rad = atan2(-b, a) against t = 0, mean = c.
    """
    f = _check_frequency(frequency_hz)
    t, v = _check_record(t_s, y)
    periods = _record_duration_s(t) * f
    if periods < 1.0 - 1e-9:
        raise ValueError(f"t_s: the record spans {periods:.3g} periods of {f:g} Hz; "
                         f"a first-harmonic fit needs at least one")
    coeffs, _ = _least_squares(t, v, (f,), what="frequency_hz")
    amplitude, phase = _amplitude_phase(coeffs[1], coeffs[2])
    return FirstHarmonic(amplitude, phase, float(coeffs[0]))


# ------------------------------------------------------------- several orders
def harmonic_orders(max_order: int = 5, subharmonic_denominators=()) -> tuple[Fraction, ...]:
    """Orders k = 1..max_order, plus m/n (m not a multiple of n, m/n < max_order) for each n.

    ``harmonic_orders(3, (2,))`` -> 1/2, 1, 3/2, 2, 5/2, 3.
    """
    if isinstance(max_order, bool) or not isinstance(max_order, (int, np.integer)) or max_order < 1:
        raise ValueError(f"max_order: must be an integer >= 1, got {max_order!r}")
    orders = {Fraction(k) for k in range(1, int(max_order) + 1)}
    for n in subharmonic_denominators:
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise ValueError(f"subharmonic_denominators: each must be an integer >= 2, got {n!r}")
        for m in range(1, int(n) * int(max_order)):
            if m % n:
                orders.add(Fraction(m, int(n)))
    return tuple(sorted(orders))


@dataclass(frozen=True)
class HarmonicFit:
    """A joint least-squares fit ``y ~= mean + sum_j A_j cos(2 pi order_j f t + phi_j)``."""

    frequency_hz: float
    orders: tuple  # Fraction or float, ascending as given
    amplitudes: np.ndarray  # peak, unit of y
    phases_rad: np.ndarray  # against t = 0
    mean: float
    residual_rms: float  # RMS of y minus the fit, unit of y

    def amplitude(self, order) -> float:
        """Amplitude of one order (e.g. 1, 3, Fraction(1, 2))."""
        for o, a in zip(self.orders, self.amplitudes):
            if abs(float(o) - float(order)) < 1e-12:
                return float(a)
        raise KeyError(f"order {order!r} was not fitted; fitted orders are {[str(o) for o in self.orders]}")

    @property
    def total_harmonic_distortion(self) -> float:
        """sqrt(sum of squared integer-order amplitudes k >= 2) / first-harmonic amplitude."""
        first = self.amplitude(1)
        if first == 0.0:
            raise ZeroDivisionError("total_harmonic_distortion: the first-harmonic amplitude is zero")
        sup = [a for o, a in zip(self.orders, self.amplitudes)
               if float(o) >= 2.0 and float(o) == int(float(o))]
        return float(math.sqrt(sum(a * a for a in sup)) / first)


def harmonic_fit(t_s, y, frequency_hz, orders=None) -> HarmonicFit:
    """Amplitudes and phases of several orders of ``frequency_hz`` at once (joint least squares).

    ``orders``: positive numbers (int, float or Fraction); default ``harmonic_orders(5)``,
    i.e. k = 1..5 (super-harmonic content).  Sub-harmonics: ``harmonic_orders(5, (2, 3))``
    adds f/2, 3f/2, ..., f/3, 2f/3, ...  A record too short to separate the orders, or
    orders at or above the Nyquist frequency, is refused.
    """
    f = _check_frequency(frequency_hz)
    t, v = _check_record(t_s, y)
    if orders is None:
        orders = harmonic_orders(5)
    orders = tuple(orders)
    if not orders:
        raise ValueError("orders: give at least one order")
    for o in orders:
        if isinstance(o, bool) or not isinstance(o, (int, float, Fraction, np.integer, np.floating)) \
                or not math.isfinite(float(o)) or float(o) <= 0.0:
            raise ValueError(f"orders: each order must be a finite number > 0, got {o!r}")
    if len({float(o) for o in orders}) != len(orders):
        raise ValueError(f"orders: repeated order in {[str(o) for o in orders]}")
    nyquist_hz = 0.5 / float(np.mean(np.diff(t)))
    too_high = [str(o) for o in orders if float(o) * f >= nyquist_hz]
    if too_high:
        raise ValueError(f"orders: {too_high} x {f:g} Hz reach the Nyquist frequency {nyquist_hz:.6g} Hz")
    coeffs, residual = _least_squares(t, v, [float(o) * f for o in orders], what="orders")
    amps, phases = zip(*(_amplitude_phase(coeffs[1 + 2 * j], coeffs[2 + 2 * j]) for j in range(len(orders))))
    return HarmonicFit(f, orders, np.array(amps), np.array(phases), float(coeffs[0]),
                       float(np.sqrt(np.mean(residual ** 2))))


# --------------------------------------------------------------- whole periods
def whole_period_slice(t_s, frequency_hz, multiple_of: int = 1) -> slice:
    """The last whole number of forcing periods of a uniformly sampled record, as a slice.

    The number of periods kept is the largest multiple of ``multiple_of`` that fits; the
    number of samples is ``round(periods * fs / f)`` (exact when fs / f is rational with a
    small denominator, otherwise within half a sample).  The end of the record is kept:
    it is the most settled part.
    """
    f = _check_frequency(frequency_hz)
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size < 3:
        raise ValueError(f"t_s: need a 1-D record of at least 3 samples, got shape {t.shape}")
    dt = float(t[-1] - t[0]) / (t.size - 1)
    periods = int(math.floor(t.size * dt * f + 1e-9))
    periods -= periods % int(multiple_of)
    if periods < 1:
        raise ValueError(f"t_s: the record ({t.size * dt:.6g} s) holds no whole {int(multiple_of)} "
                         f"period(s) of {f:g} Hz")
    n = min(t.size, int(round(periods / (f * dt))))
    return slice(t.size - n, t.size)


# --------------------------------------------------------------- steady state
@dataclass(frozen=True)
class SteadyState:
    """Outcome of :func:`steady_state`.

    ``waveform_change[p]`` compares period p with the *last* period of the record that
    is a whole number of ``period_multiple`` periods later (for ``period_multiple`` None:
    with the last period): RMS of the waveform difference over the AC RMS of the whole
    record.  Comparing with the end of the record, rather than with the next period,
    also catches a slowly decaying transient that changes little from one period to the
    next.  ``amplitude_change`` is the same for the per-period first-harmonic amplitude
    (relative to the largest).  The last ``period_multiple`` periods are references and
    have no entry.
    """

    frequency_hz: float
    tolerance: float
    periods: int  # whole forcing periods examined
    period_amplitudes: np.ndarray  # first-harmonic amplitude of each period, unit of y
    waveform_change: np.ndarray  # relative, one per period but the reference ones
    amplitude_change: np.ndarray  # relative, likewise
    steady: bool  # periodic at period_multiple forcing periods, within tolerance
    period_multiple: int | None  # 1: periodic at the forcing period; 2, 3: sub-harmonic
    settled_period: int | None  # first period (0-based) of the repeating part
    settled_time_s: float | None  # its start time

    @property
    def periodic_at_forcing_period(self) -> bool:
        return self.steady and self.period_multiple == 1


def _period_coefficients(t, v, f, periods, t0, n_harmonics):
    """Per-period least-squares coefficients [c, a1, b1, ..., aK, bK] (K harmonics of f).

    K is the same for every period (at most ``n_harmonics``, and small enough for the
    fewest samples any period holds), so the rows can be compared.
    """
    T = 1.0 / f
    masks = [(t >= t0 + p * T - 1e-12 * T) & (t < t0 + (p + 1) * T - 1e-9 * T) for p in range(periods)]
    fewest = min(int(np.count_nonzero(m)) for m in masks)
    k = min(n_harmonics, (fewest - 1) // 2 - 1)
    if k < 1:
        raise ValueError(f"t_s: a period of {f:g} Hz holds only {fewest} samples; steady-state "
                         f"detection needs at least 5 per period")
    harmonics_hz = [j * f for j in range(1, k + 1)]
    return np.array([_least_squares(t[m], v[m], harmonics_hz, what="n_harmonics")[0] for m in masks])


def _coefficient_rms(c: np.ndarray) -> np.ndarray:
    """RMS over one period of the waveform with coefficients c (Parseval), row-wise."""
    c = np.atleast_2d(c)
    return np.sqrt(c[:, 0] ** 2 + 0.5 * np.sum(c[:, 1:] ** 2, axis=1))


def steady_state(t_s, y, frequency_hz, tolerance: float = 1e-3, confirm_periods: int = 2,
                 max_period_multiple: int = 3, n_harmonics: int = 10) -> SteadyState:
    """Has ``y`` become periodic, and at which multiple of the forcing period?

    The record is cut into whole forcing periods T = 1/f from its start.  Each period's
    waveform is represented by its least-squares Fourier coefficients (mean and
    harmonics 1..``n_harmonics`` of f, fitted on that period alone: no interpolation, no
    leakage from the sampling grid).  For a lag n, period p is compared with the last
    period of the record a multiple of n periods later: the RMS of the waveform
    difference (Parseval on the coefficient difference) over the AC RMS of the whole
    record, and the change of the first-harmonic amplitude.  The response is *steady at
    n forcing periods* when at least ``confirm_periods`` periods, the last ones before
    the references, are within ``tolerance`` (relative) on both; the smallest such n in
    1..``max_period_multiple`` is reported (n = 1: periodic at the forcing period; n =
    2, 3: period-doubled / period-tripled, i.e. sub-harmonic).  ``settled_period`` is
    the first period from which every comparison stays within tolerance.  Content above
    ``n_harmonics`` x f is not compared.
    """
    f = _check_frequency(frequency_hz)
    t, v = _check_record(t_s, y)
    if not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance: must be a number > 0 (relative), got {tolerance!r}")
    for name, val, low in (("confirm_periods", confirm_periods, 1),
                           ("max_period_multiple", max_period_multiple, 1),
                           ("n_harmonics", n_harmonics, 1)):
        if isinstance(val, bool) or not isinstance(val, (int, np.integer)) or val < low:
            raise ValueError(f"{name}: must be an integer >= {low}, got {val!r}")
    periods = int(math.floor(_record_duration_s(t) * f + 1e-9))
    if periods < 2:
        raise ValueError(f"t_s: the record spans {periods} whole period(s) of {f:g} Hz; steady-state "
                         f"detection needs at least 2")
    coeffs = _period_coefficients(t, v, f, periods, float(t[0]), n_harmonics)
    ac_scale = float(np.sqrt(np.mean((v - v.mean()) ** 2)))
    amps = np.hypot(coeffs[:, 1], coeffs[:, 2])
    amp_scale = float(np.max(amps))

    def changes(lag):
        p = np.arange(periods - lag)
        ref = periods - lag + (p - (periods - lag)) % lag  # last period in p's phase class
        if ac_scale == 0.0:
            return np.zeros(p.size), np.zeros(p.size)
        w = _coefficient_rms(coeffs[p] - coeffs[ref]) / ac_scale
        a = np.abs(amps[p] - amps[ref]) / amp_scale if amp_scale > 0.0 else np.zeros(p.size)
        return w, a

    for lag in range(1, int(max_period_multiple) + 1):
        if periods - lag < confirm_periods:
            break
        w, a = changes(lag)
        ok = (w <= tolerance) & (a <= tolerance)
        first_ok = 0 if np.all(ok) else int(ok.size - np.argmin(ok[::-1]))
        if ok.size - first_ok >= confirm_periods:
            return SteadyState(f, float(tolerance), periods, amps, w, a, True, lag, first_ok,
                               float(t[0]) + first_ok / f)
    w, a = changes(1)
    return SteadyState(f, float(tolerance), periods, amps, w, a, False, None, None, None)


# ------------------------------------------------------------------- spectrum
@dataclass(frozen=True)
class Spectrum:
    """Single-sided amplitude spectrum: ``amplitude[j]`` is the peak amplitude (unit of y)
    a sinusoid at ``frequency_hz[j]`` exactly on a bin would show (window-corrected)."""

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    window: str
    duration_s: float
    periods: int | None  # whole forcing periods analysed (None: not trimmed)

    @property
    def resolution_hz(self) -> float:
        return 1.0 / self.duration_s


def amplitude_spectrum(t_s, y, frequency_hz=None, window: str = "hann",
                       whole_periods: bool = True, remove_mean: bool = True) -> Spectrum:
    """Amplitude spectrum of a uniformly sampled record with leakage control.

    Leakage control, either or both: ``whole_periods`` (needs ``frequency_hz``) keeps the
    last whole number of forcing periods, so every harmonic k f falls exactly on a bin;
    ``window="hann"`` tapers the record so that lines between bins (sub-harmonics,
    free vibration) leak little (side lobes -31 dB, falling 18 dB/octave).  Amplitude
    correction: bins are scaled by 2 / sum(w) (the window's coherent gain), so an on-bin
    sinusoid of amplitude A reads A (Hann: up to -1.42 dB scalloping between bins; the
    component amplitudes of :func:`identify_components` are refitted and carry no such
    error).
    """
    if window not in WINDOWS:
        raise ValueError(f"window: must be one of {WINDOWS}, got {window!r}")
    t, v = _check_record(t_s, y)
    dt = _sample_step_s(t)
    periods = None
    if whole_periods:
        if frequency_hz is None:
            raise ValueError("frequency_hz: needed to trim the record to whole periods (or pass whole_periods=False)")
        f = _check_frequency(frequency_hz)
        s = whole_period_slice(t, f)
        t, v = t[s], v[s]
        periods = int(round(t.size * dt * f))
    n = v.size
    w = np.hanning(n + 1)[:n] if window == "hann" else np.ones(n)  # periodic Hann
    if remove_mean:  # the window-weighted mean, so the DC bin is exactly zero
        v = v - np.sum(w * v) / np.sum(w)
    X = np.fft.rfft(v * w)
    amp = np.abs(X) * (2.0 / np.sum(w))
    amp[0] *= 0.5
    if n % 2 == 0:
        amp[-1] *= 0.5
    return Spectrum(np.fft.rfftfreq(n, dt), amp, window, n * dt, periods)


# ----------------------------------------------------------------- components
@dataclass(frozen=True)
class Component:
    """One spectral line of a response.

    ``kind``: "harmonic" (order k: frequency k f), "subharmonic" (order m/n, n = 2 or 3,
    m not a multiple of n) or "other" (neither; ``order`` is None).
    """

    kind: str
    frequency_hz: float
    amplitude: float  # peak, unit of y
    phase_rad: float
    order: Fraction | None = None

    @property
    def label(self) -> str:
        if self.order is None:
            return f"other {self.frequency_hz:.4g} Hz"
        o = self.order
        if o.denominator == 1:
            return "f" if o.numerator == 1 else f"{o.numerator}f"
        return (f"f/{o.denominator}" if o.numerator == 1 else f"{o.numerator}f/{o.denominator}")

    def as_dict(self) -> dict:
        return {"kind": self.kind, "label": self.label,
                "order": None if self.order is None else str(self.order),
                "frequency_hz": self.frequency_hz, "amplitude": self.amplitude,
                "phase_rad": self.phase_rad}


@dataclass(frozen=True)
class ComponentAnalysis:
    """Outcome of :func:`identify_components`; ``components`` sorted by frequency."""

    frequency_hz: float
    components: tuple
    mean: float
    residual_rms: float  # what the listed components leave unexplained, unit of y
    resolution_hz: float
    threshold: float  # absolute amplitude below which lines were not listed
    periods: int

    def of_kind(self, kind: str) -> list:
        if kind not in COMPONENT_KINDS:
            raise ValueError(f"kind: must be one of {COMPONENT_KINDS}, got {kind!r}")
        return [c for c in self.components if c.kind == kind]

    @property
    def periodic_at_forcing_period(self) -> bool:
        """True when only harmonics k f were found (no sub-harmonic, no other line)."""
        return all(c.kind == "harmonic" for c in self.components)


def _peak_frequency(spec: Spectrum, j: int) -> float:
    """Peak frequency by Gaussian (log-parabolic) interpolation of bins j-1, j, j+1."""
    a = spec.amplitude
    if j <= 0 or j >= a.size - 1:
        return float(spec.frequency_hz[j])
    lo, mid, hi = (math.log(max(x, 1e-300)) for x in (a[j - 1], a[j], a[j + 1]))
    den = lo - 2.0 * mid + hi
    delta = 0.0 if den >= 0.0 else 0.5 * (lo - hi) / den
    return float(spec.frequency_hz[j] + max(-0.5, min(0.5, delta)) * spec.resolution_hz)


def _classify(f_est, f, denominators, tol_hz):
    """(kind, order, exact frequency) of a line found at f_est."""
    k = round(f_est / f)
    if k >= 1 and abs(f_est - k * f) <= tol_hz:
        return "harmonic", Fraction(k), k * f
    for n in denominators:
        m = round(f_est * n / f)
        if m >= 1 and m % n and abs(f_est - m * f / n) <= tol_hz:
            return "subharmonic", Fraction(m, n), m * f / n
    return "other", None, f_est


def identify_components(t_s, y, frequency_hz, *, relative_threshold: float = 1e-3,
                        max_components: int = 20, subharmonic_denominators=(2, 3),
                        tolerance_bins: float = 0.3, window: str = "hann") -> ComponentAnalysis:
    """The lines a response is made of: harmonics, sub-harmonics and anything else.

    The record is trimmed to its last whole forcing periods.  Matching pursuit with exact
    refits: start from the first harmonic; repeatedly take the largest peak of the
    windowed, amplitude-corrected spectrum of what the lines found so far leave
    unexplained, locate it (log-parabolic interpolation), classify it --

    * harmonic k f if within ``tolerance_bins`` spectral bins of k f,
    * sub-harmonic m f / n (n in ``subharmonic_denominators``, m not a multiple of n),
    * otherwise "other" (free vibration at a natural frequency, quasi-periodic or chaotic
      content), its frequency refined by minimising the fit residual --

    and refit every line jointly by least squares (so amplitudes carry no scalloping or
    leakage).  Stops when the largest remaining peak is below ``relative_threshold`` x
    the largest line's amplitude, or at ``max_components`` lines.  Lines closer than about
    two bins (2 / record length) cannot be separated: use a longer record.  For noisy
    (measured) records set ``relative_threshold`` above the noise floor, or noise peaks
    are listed as "other" lines.
    """
    f = _check_frequency(frequency_hz)
    t, v = _check_record(t_s, y)
    if window not in WINDOWS:
        raise ValueError(f"window: must be one of {WINDOWS}, got {window!r}")
    if not (isinstance(relative_threshold, (int, float)) and 0.0 < relative_threshold < 1.0):
        raise ValueError(f"relative_threshold: must be in (0, 1), got {relative_threshold!r}")
    s = whole_period_slice(t, f)
    t, v = t[s], v[s]
    dt = _sample_step_s(t)
    df = 1.0 / (t.size * dt)
    periods = int(round(t.size * dt * f))
    tol_hz = tolerance_bins * df
    nyquist = 0.5 / dt

    lines = [("harmonic", Fraction(1), f)]  # (kind, order, frequency)

    def fit(freqs):
        return _least_squares(t, v, freqs, what="identify_components")

    coeffs, residual = fit([ln[2] for ln in lines])
    blocked = []  # peaks that could not be separated from a listed line
    for _ in range(2 * max_components):
        if len(lines) >= max_components:
            break
        amps = np.hypot(coeffs[1::2], coeffs[2::2])
        threshold = relative_threshold * float(np.max(amps))
        spec = amplitude_spectrum(t, residual, window=window, whole_periods=False)
        a = spec.amplitude.copy()
        a[0] = 0.0
        for fl in [ln[2] for ln in lines] + blocked:  # do not pick a line found already again
            a[np.abs(spec.frequency_hz - fl) <= 2.0 * df] = 0.0
        a[spec.frequency_hz >= nyquist - 2.0 * df] = 0.0
        j = int(np.argmax(a))
        if a[j] <= threshold or a[j] == 0.0:
            break
        kind, order, f_line = _classify(_peak_frequency(spec, j), f, subharmonic_denominators, tol_hz)
        if kind == "other":
            f_line = _refine_frequency(t, v, [ln[2] for ln in lines], f_line, df)
        if any(abs(f_line - ln[2]) < 0.5 * df for ln in lines):
            blocked.append(float(spec.frequency_hz[j]))
            continue
        try:
            coeffs, residual = fit([ln[2] for ln in lines] + [f_line])
        except ValueError:  # too close to a listed line for this record
            blocked.append(float(spec.frequency_hz[j]))
            continue
        lines.append((kind, order, f_line))
    others = [i for i, ln in enumerate(lines) if ln[0] == "other"]
    for _ in range(2 if others else 0):  # refine "other" frequencies knowing every line
        for i in others:
            known = [ln[2] for j, ln in enumerate(lines) if j != i]
            lines[i] = ("other", None, _refine_frequency(t, v, known, lines[i][2], df))
    if others:
        coeffs, residual = fit([ln[2] for ln in lines])
    amps = np.hypot(coeffs[1::2], coeffs[2::2])
    threshold = relative_threshold * float(np.max(amps))
    components = []
    for i, (kind, order, f_line) in enumerate(lines):
        amp, phase = _amplitude_phase(coeffs[1 + 2 * i], coeffs[2 + 2 * i])
        if i == 0 or amp > threshold:
            components.append(Component(kind, float(f_line), amp, phase, order))
    components.sort(key=lambda c: c.frequency_hz)
    return ComponentAnalysis(f, tuple(components), float(coeffs[0]),
                             float(np.sqrt(np.mean(residual ** 2))), df, threshold, periods)


def _refine_frequency(t, v, known_hz, f0, df):
    """Frequency near f0 (within half a bin) that minimises the joint-fit residual."""
    def cost(fc):
        try:
            _, r = _least_squares(t, v, list(known_hz) + [fc])
        except ValueError:
            return math.inf
        return float(r @ r)

    grid = f0 + df * np.linspace(-0.5, 0.5, 11)
    costs = [cost(fc) for fc in grid]
    i = int(np.argmin(costs))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    golden = 0.5 * (math.sqrt(5.0) - 1.0)  # golden-section search on [lo, hi]
    x1, x2 = hi - golden * (hi - lo), lo + golden * (hi - lo)
    c1, c2 = cost(x1), cost(x2)
    for _ in range(30):
        if c1 <= c2:
            hi, x2, c2 = x2, x1, c1
            x1 = hi - golden * (hi - lo)
            c1 = cost(x1)
        else:
            lo, x1, c1 = x1, x2, c2
            x2 = lo + golden * (hi - lo)
            c2 = cost(x2)
    return float(0.5 * (lo + hi))


# ------------------------------------------------------------ transmissibility
@dataclass(frozen=True)
class Transmissibility:
    """Output over input, three ways, in dB (20 log10 of an amplitude ratio)."""

    first_harmonic_db: float  # ratio of first-harmonic amplitudes (measurement-format spec)
    peak_to_peak_db: float  # ratio of peak-to-peak values (seed 000's definition)
    rms_db: float  # ratio of RMS values, mean removed (seed 001's definition)
    phase_deg: float  # first-harmonic phase of output minus input, in (-180, 180]
    periods: int  # whole forcing periods analysed

    def as_dict(self) -> dict:
        """The ``transmissibility_db`` object of the sweep's JSON rows."""
        return {"first_harmonic": self.first_harmonic_db, "peak_to_peak": self.peak_to_peak_db,
                "rms": self.rms_db}


def _db(ratio_out, ratio_in, what):
    if ratio_in <= 0.0:
        raise ValueError(f"input_signal: its {what} is zero; transmissibility is undefined")
    if ratio_out <= 0.0:
        raise ValueError(f"output_signal: its {what} is zero; transmissibility would be -inf dB")
    return 20.0 * math.log10(ratio_out / ratio_in)


def bandlimited_peak_to_peak(y, upsample: int = 8) -> float:
    """Peak-to-peak of the periodic, band-limited signal through the samples ``y``.

    ``y``: uniform samples of whole periods.  The spectrum is zero-padded ``upsample``
    times (exact trigonometric interpolation of a periodic signal whose content lies
    below half the sampling rate), so the peaks between samples are found: sampled at
    N points per period a sine's peak-to-peak reads low by up to 1 - cos(pi / N).
    """
    v = np.asarray(y, dtype=float)
    if isinstance(upsample, bool) or not isinstance(upsample, (int, np.integer)) or upsample < 1:
        raise ValueError(f"upsample: must be an integer >= 1, got {upsample!r}")
    if upsample == 1:
        return float(np.ptp(v))
    n = v.size
    X = np.fft.rfft(v)
    if n % 2 == 0:
        X[-1] *= 0.5  # the Nyquist line splits into +/- halves in the longer transform
    fine = np.fft.irfft(np.concatenate([X, np.zeros(n * upsample // 2 + 1 - X.size)]), n * upsample) * upsample

    def extreme(j):  # parabola through the neighbours (periodic record: indices wrap)
        a, b, c = fine[j - 1], fine[j], fine[(j + 1) % fine.size]
        den = a - 2.0 * b + c
        return b if den == 0.0 else b - (c - a) ** 2 / (8.0 * den)

    return float(extreme(int(np.argmax(fine))) - extreme(int(np.argmin(fine))))


def transmissibility_db(t_s, input_signal, output_signal, frequency_hz,
                        whole_periods: bool = True, peak_upsample: int = 1) -> Transmissibility:
    """Transmissibility from ``input_signal`` to ``output_signal`` (same unit, e.g. m/s^2).

    * first harmonic: 20 log10(A1_out / A1_in), A1 from :func:`first_harmonic`
      (../shared/spec/measurement-format.md: T = first-harmonic amplitude ratio);
    * peak-to-peak: 20 log10(ptp_out / ptp_in) -- seed 000 ("motion transmissibility as
      20 log10 of the ratio of peak-to-peak accelerations", ../shared/notes/seed-digest.md);
    * RMS: 20 log10(rms_out / rms_in), each with its mean removed -- seed 001's
      RMS(chassis)/RMS(wheel) (seed digest).

    With ``whole_periods`` (default) all three use the last whole number of forcing
    periods of a uniformly sampled record, so RMS and peak-to-peak see whole cycles.
    ``peak_upsample`` > 1 takes the peak-to-peak values from the band-limited
    interpolation of the (whole-period, uniform) record
    (:func:`bandlimited_peak_to_peak`) instead of from the samples alone: use it for
    coarsely sampled simulations; 1 (default) is the measured-data definition.
    """
    f = _check_frequency(frequency_hz)
    t, u = _check_record(t_s, input_signal, "input_signal")
    _, y = _check_record(t_s, output_signal, "output_signal")
    if whole_periods:
        s = whole_period_slice(t, f)
        t, u, y = t[s], u[s], y[s]
    periods = int(round(_record_duration_s(t) * f))
    h_in = first_harmonic(t, u, f)
    h_out = first_harmonic(t, y, f)
    rms_in = float(np.sqrt(np.mean((u - u.mean()) ** 2)))
    rms_out = float(np.sqrt(np.mean((y - y.mean()) ** 2)))
    phase = math.degrees(h_out.phase_rad - h_in.phase_rad)
    phase = phase - 360.0 * math.ceil((phase - 180.0) / 360.0)
    return Transmissibility(
        first_harmonic_db=_db(h_out.amplitude, h_in.amplitude, "first-harmonic amplitude"),
        peak_to_peak_db=_db(bandlimited_peak_to_peak(y, peak_upsample),
                            bandlimited_peak_to_peak(u, peak_upsample), "peak-to-peak value"),
        rms_db=_db(rms_out, rms_in, "RMS (mean removed)"),
        phase_deg=phase, periods=periods)
