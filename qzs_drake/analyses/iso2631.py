"""ISO 2631-1:1997 frequency weighting Wk (vertical whole-body vibration) and comfort.

Wk = H_h H_l H_t H_s, with p = j 2 pi f (ISO 2631-1 Annex A, Table A.2; seed digest):

* band limiting, 2nd-order Butterworth (Q = 1/sqrt 2):
  high-pass  H_h = p^2 / (p^2 + p w1/Q1 + w1^2),       f1 = 0.4 Hz
  low-pass   H_l = w2^2 / (p^2 + p w2/Q2 + w2^2),      f2 = 100 Hz
* acceleration-velocity transition
  H_t = (1 + p/w3) / (1 + p/(Q4 w4) + p^2/w4^2),        f3 = f4 = 12.5 Hz, Q4 = 0.63
* upward step
  H_s = (1 + p/(Q5 w5) + p^2/w5^2) / (1 + p/(Q6 w6) + p^2/w6^2) * (w5/w6)^2,
                                                        f5 = 2.37 Hz, Q5 = 0.91,
                                                        f6 = 3.35 Hz, Q6 = 0.91

Checked against the standard's tabulated values (digest): |Wk| about 0.482 at 1 Hz,
1.054 at 6.3 Hz, 0.132 at 80 Hz.

A record is weighted in the time domain (issue 18): :func:`wk_filter_sos` is the bilinear transform
of each section (pre-warped at its corner), :func:`weighted_signal` runs it causally
(``scipy.signal.sosfilt``) at 4 kHz or more, as a vibration meter (ISO 8041) does.  An FFT product
treats the record as periodic: a transient at its end wraps around to its start, and the weighted
signal rings before the transient has happened.

Comfort (ISO 2631-1 Annex C.2.3, public transport): the overall weighted r.m.s.
acceleration a_w is read against overlapping ranges,
  < 0.315 m/s^2 not uncomfortable; 0.315-0.63 a little uncomfortable;
  0.5-1 fairly uncomfortable; 0.8-1.6 uncomfortable; 1.25-2.5 very uncomfortable;
  > 2 extremely uncomfortable.
``comfort_class`` returns the single label whose upper limit is not yet reached
(< 0.315, < 0.63, < 1.0, < 1.6, < 2.5, above); ``comfort_classes`` lists every range that
contains the value.

Beyond the r.m.s. (ISO 2631-1:1997 clause 6.3), on the weighted acceleration a_w(t):

* crest factor (6.2.1): max |a_w(t)| / a_w,rms;
* running r.m.s. (6.3.1, Eq. 6, linear integration): a_w(t0) = [1/tau int_{t0-tau}^{t0}
  a_w^2 dt]^(1/2), tau = 1 s; MTVV (Eq. 7) is its maximum;
* vibration dose value (6.3.2, Eq. 8): VDV = [int_0^T a_w^4 dt]^(1/4) (m/s^1.75).

The basic (r.m.s.) method may underestimate shocks; clause 6.3.3 asks for the additional
measures when any of MTVV / a_w > 1.5, VDV / (a_w T^(1/4)) > 1.75 holds, and 6.2.1 says the
r.m.s. is normally sufficient only for crest factors up to 9.  :func:`comfort_metrics`
returns all of them and :attr:`ComfortMetrics.rms_sufficient` applies that rule.
Closed forms for a pure sine of amplitude A over whole periods, T >= tau: a_w = A/sqrt 2,
crest factor sqrt 2, MTVV = A/sqrt 2, VDV = A (3T/8)^(1/4).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from qzs_drake.checks import ParameterError, check_physical_range, finite_number

CREST_FACTOR_LIMIT = 9.0  # ISO 2631-1:1997 clause 6.2.1
MTVV_RATIO_LIMIT = 1.5  # clause 6.3.3, Eq. 9
VDV_RATIO_LIMIT = 1.75  # clause 6.3.3, Eq. 10
RUNNING_RMS_INTEGRATION_S = 1.0  # clause 6.3.1: tau = 1 s recommended for MTVV
FILTER_RATE_HZ = 4000.0  # the Wk filter runs at this rate or more (weighted_signal interpolates up to it)
LEAD_IN_S = 5.0  # weighted_signal's reflected lead-in (initial="reflect")
MIN_SAMPLE_RATE_HZ = 300.0  # weighted_signal warns below: 80 Hz is then attenuated by the oversampling
INTERPOLATION_CUTOFF = 0.4  # x the record's rate: the oversampling's anti-image low-pass (Butterworth, 8th order)

WK_CORNERS = {"f1_hz": 0.4, "q1": 1.0 / math.sqrt(2.0), "f2_hz": 100.0, "q2": 1.0 / math.sqrt(2.0),
              "f3_hz": 12.5, "f4_hz": 12.5, "q4": 0.63, "f5_hz": 2.37, "q5": 0.91,
              "f6_hz": 3.35, "q6": 0.91}

COMFORT_RANGES_M_S2 = (  # ISO 2631-1 Annex C.2.3
    ("not uncomfortable", 0.0, 0.315),
    ("a little uncomfortable", 0.315, 0.63),
    ("fairly uncomfortable", 0.5, 1.0),
    ("uncomfortable", 0.8, 1.6),
    ("very uncomfortable", 1.25, 2.5),
    ("extremely uncomfortable", 2.0, math.inf),
)
_COMFORT_UPPER = (("not uncomfortable", 0.315), ("a little uncomfortable", 0.63),
                  ("fairly uncomfortable", 1.0), ("uncomfortable", 1.6),
                  ("very uncomfortable", 2.5), ("extremely uncomfortable", math.inf))


def wk_weighting(frequency_hz):
    """Complex Wk at ``frequency_hz`` (scalar or array); |Wk| is dimensionless."""
    c = WK_CORNERS
    f = np.asarray(frequency_hz, dtype=float)
    p = 2j * np.pi * f
    w = {k: 2.0 * np.pi * c[k] for k in ("f1_hz", "f2_hz", "f3_hz", "f4_hz", "f5_hz", "f6_hz")}
    hh = p * p / (p * p + p * w["f1_hz"] / c["q1"] + w["f1_hz"] ** 2)
    hl = w["f2_hz"] ** 2 / (p * p + p * w["f2_hz"] / c["q2"] + w["f2_hz"] ** 2)
    ht = (1.0 + p / w["f3_hz"]) / (1.0 + p / (c["q4"] * w["f4_hz"]) + (p / w["f4_hz"]) ** 2)
    hs = ((1.0 + p / (c["q5"] * w["f5_hz"]) + (p / w["f5_hz"]) ** 2)
          / (1.0 + p / (c["q6"] * w["f6_hz"]) + (p / w["f6_hz"]) ** 2)
          * (w["f5_hz"] / w["f6_hz"]) ** 2)
    return hh * hl * ht * hs


def _wk_sections():
    """The four analog sections of Wk as (numerator, denominator) in s (highest power first) and the
    frequency (rad/s) at which the bilinear transform is pre-warped: each section's own corner
    (the band limits f1, f2, the transition f4, the step's geometric mean sqrt(f5 f6))."""
    c = WK_CORNERS
    w = {k: 2.0 * math.pi * c[k] for k in ("f1_hz", "f2_hz", "f3_hz", "f4_hz", "f5_hz", "f6_hz")}
    step = (w["f5_hz"] / w["f6_hz"]) ** 2
    return (
        ([1.0, 0.0, 0.0], [1.0, w["f1_hz"] / c["q1"], w["f1_hz"] ** 2], w["f1_hz"]),  # H_h
        ([w["f2_hz"] ** 2], [1.0, w["f2_hz"] / c["q2"], w["f2_hz"] ** 2], w["f2_hz"]),  # H_l
        ([1.0 / w["f3_hz"], 1.0], [1.0 / w["f4_hz"] ** 2, 1.0 / (c["q4"] * w["f4_hz"]), 1.0], w["f4_hz"]),  # H_t
        ([step / w["f5_hz"] ** 2, step / (c["q5"] * w["f5_hz"]), step],
         [1.0 / w["f6_hz"] ** 2, 1.0 / (c["q6"] * w["f6_hz"]), 1.0], math.sqrt(w["f5_hz"] * w["f6_hz"])),  # H_s
    )


def wk_filter_sos(sample_rate_hz: float):
    """The digital Wk filter at ``sample_rate_hz`` (Hz) as second-order sections (``scipy.signal``
    ``sos``, one per analog section): the bilinear transform of each section of :func:`wk_weighting`,
    pre-warped at its own corner (``scipy.signal.bilinear``).

    Its magnitude follows the analog |Wk| to 0.1 % over 0.5-80 Hz from 4 kHz up (0.35 % at 2 kHz,
    1.4 % at 1 kHz, 5.7 % at 500 Hz, all at 80 Hz, where the bilinear transform compresses the band
    towards Nyquist); :func:`weighted_signal` runs it at 4 kHz or more.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import sosfreqz
    >>> _, h = sosfreqz(wk_filter_sos(4000.0), worN=[1.0, 6.3, 80.0], fs=4000.0)
    >>> [round(float(v), 3) for v in np.abs(h)]   # ISO 2631-1 Annex A: 0.482, 1.054, 0.132
    [0.482, 1.054, 0.132]
    """
    from scipy.signal import bilinear, tf2sos

    fs = finite_number(sample_rate_hz, "sample_rate_hz", low=0.0, unit="Hz")
    sections = []
    for num, den, w0 in _wk_sections():
        if w0 >= math.pi * fs:
            raise ParameterError(f"sample_rate_hz: {fs:g} Hz has its Nyquist frequency below the Wk corner "
                                 f"{w0 / (2 * math.pi):.4g} Hz")
        fs_warped = w0 / (2.0 * math.tan(w0 / (2.0 * fs)))  # the section's corner lands where it belongs
        b, a = bilinear(num, den, fs=fs_warped)
        sections.append(tf2sos(b, a)[0])
    return np.array(sections)


def weighted_signal(acceleration_m_s2, sample_rate_hz: float, initial: str = "rest"):
    """The Wk-weighted acceleration a_w(t) (m/s^2) of a uniformly sampled record: the causal Wk filter
    in the time domain (:func:`wk_filter_sos`, ``scipy.signal.sosfilt``), as a vibration meter
    (ISO 8041) applies it; nothing of the record's end comes back at its start (an FFT product would
    treat the record as periodic and wrap a late transient around).

    Parameters
    ----------
    acceleration_m_s2 : array_like
        The record (m/s^2), 1-D, finite, at least 4 samples.
    sample_rate_hz : float
        Samples per second.  Below 4 kHz the record is oversampled by an integer factor to 4 kHz
        or more (zero-stuffed, its images removed by a causal 8th-order Butterworth low-pass at 0.4
        x the record's rate: flat to 1e-6 over the Wk band from 300 Hz up), filtered there and taken
        back at its own samples, so the bilinear transform's compression near Nyquist stays out of
        the band (a_w within 0.1 % of the analog Wk over 0.5-80 Hz from 500 Hz sampling up, 0.2 % at
        300 Hz; a RangeWarning below 300 Hz).
    initial : {"rest", "reflect"}, optional
        The filter's state at the first sample.  "rest" (default): a meter switched on at the first
        sample, as ISO 8041 instruments are: its start-up transient (the 0.4 Hz high-pass settles in
        about 3 s) is part of a_w, and every step is causal (a_w at a sample depends on no later
        sample); right for a record that starts at rest (a simulation from its static equilibrium, a
        bump), -0.4 % on the r.m.s. of a 20 s, 1 Hz sine.  "reflect": the filter first runs over a lead-in, the
        record's first 5 s (at most half of it; about 9 time constants of the 0.4 Hz high-pass)
        point-reflected about its first sample (as ``scipy.signal.filtfilt``'s odd padding), from the
        steady state under its first value, so a stationary record (or a constant offset: Wk has no
        DC gain) starts in its steady state; nothing of the record's second half reaches its start,
        but an event in its first seconds is mirrored into the lead-in (+9 % on a bump record that
        starts with the bump): for pieces of stationary vibration.

    Returns
    -------
    numpy.ndarray
        a_w at the record's samples (m/s^2).

    Examples
    --------
    A 6.3 Hz sine: |Wk(6.3 Hz)| = 1.054 (ISO 2631-1 Annex A); a burst at the end of a short record
    leaves its start at rest.

    >>> import numpy as np
    >>> fs = 1000.0
    >>> t = np.arange(0.0, 20.0, 1.0 / fs)
    >>> aw = weighted_signal(np.sin(2 * np.pi * 6.3 * t), fs)
    >>> round(float(np.sqrt(np.mean(aw ** 2)) * np.sqrt(2)), 3)
    1.054
    >>> burst = np.zeros(2000); burst[1800:] = np.sin(2 * np.pi * 16.0 * np.arange(200) / fs)
    >>> float(np.max(np.abs(weighted_signal(burst, fs, initial="rest")[:1800])))
    0.0
    """
    from scipy.signal import butter, sosfilt, sosfilt_zi

    a = _signal(acceleration_m_s2, sample_rate_hz, "weighted_signal", "acceleration_m_s2", min_samples=4)
    if initial not in ("reflect", "rest"):
        raise ParameterError(f"initial: must be 'reflect' or 'rest', got {initial!r}")
    fs = float(sample_rate_hz)
    check_physical_range(fs, "sample_rate_hz", MIN_SAMPLE_RATE_HZ, math.inf, unit="Hz", action="warn",
                         what="the rates that hold the Wk band to 80 Hz",
                         hint="components above 0.4 x the rate are attenuated (80 Hz by 1.5 % at 250 Hz, 31 % at "
                              "200 Hz)")
    lead = min(len(a) // 2, int(round(LEAD_IN_S * fs))) if initial == "reflect" else 0
    x = np.concatenate([2.0 * a[0] - a[lead:0:-1], a]) if lead else a
    x0 = float(x[0]) if initial == "reflect" else 0.0  # the states: steady under x0, or at rest

    def run(sos, u):
        return sosfilt(sos, u, zi=sosfilt_zi(sos) * x0)[0] if x0 else sosfilt(sos, u)

    up = max(1, int(math.ceil(FILTER_RATE_HZ / fs)))
    if up > 1:  # a meter's oversampling: zero-stuffed, images removed by a causal low-pass, Wk at up * fs
        stuffed = np.zeros(len(x) * up)
        stuffed[::up] = up * x
        x = run(butter(8, INTERPOLATION_CUTOFF * fs, fs=fs * up, output="sos"), stuffed)
    y = run(wk_filter_sos(fs * up), x)[::up]
    return y[lead:]


def weighted_rms(acceleration_m_s2, sample_rate_hz: float, initial: str = "reflect") -> float:
    """a_w: r.m.s. of the Wk-weighted acceleration (m/s^2), ISO 2631-1 Eq. 1: the basic method, for
    stationary vibration, so by default the record starts in its steady state (``initial="reflect"``,
    :func:`weighted_signal`); ``initial="rest"``: the meter from the first sample, as
    :func:`comfort_metrics` does."""
    aw = weighted_signal(acceleration_m_s2, sample_rate_hz, initial)
    return float(np.sqrt(np.mean(aw * aw)))


def comfort_class(a_w_m_s2: float) -> str:
    """Single ISO 2631-1 Annex C label for a weighted r.m.s. acceleration (m/s^2)."""
    if not (a_w_m_s2 >= 0 and math.isfinite(a_w_m_s2)):
        raise ValueError(f"a_w_m_s2: must be a finite number >= 0, got {a_w_m_s2!r}")
    for label, upper in _COMFORT_UPPER:
        if a_w_m_s2 < upper:
            return label
    return _COMFORT_UPPER[-1][0]


def comfort_classes(a_w_m_s2: float) -> list[str]:
    """Every ISO 2631-1 Annex C range (they overlap) that contains a_w (m/s^2)."""
    return [label for label, lo, hi in COMFORT_RANGES_M_S2 if lo <= a_w_m_s2 < hi]


# ------------------------------------------------- beyond the r.m.s. (clause 6.3)
def _signal(a, sample_rate_hz, where, name="weighted_m_s2", min_samples=2):
    """The checked record (float ndarray) of a public function: 1-D, numbers, finite, long enough;
    ``sample_rate_hz`` a finite number > 0.  ParameterError (a ValueError) naming ``where`` and the
    argument."""
    if isinstance(a, (str, bytes)) or a is None:
        raise ParameterError(f"{where}: {name} must be an array of numbers, got {a!r}")
    arr = np.asarray(a)
    if arr.dtype.kind not in "iuf":
        raise ParameterError(f"{where}: {name} must be an array of numbers, got an array of {arr.dtype}")
    arr = arr.astype(float)
    if arr.ndim != 1 or len(arr) < min_samples:
        raise ParameterError(f"{where}: expected a 1-D signal of at least {min_samples} samples ({name}, shape "
                             f"{arr.shape})")
    bad = ~np.isfinite(arr)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{where}: the signal has NaN or inf samples ({name}[{i}] = {arr[i]!r})")
    if isinstance(sample_rate_hz, bool) or not (isinstance(sample_rate_hz, (int, float, np.floating, np.integer))
                                                and math.isfinite(sample_rate_hz) and sample_rate_hz > 0):
        raise ParameterError(f"{where}: sample_rate_hz must be a finite number > 0, got {sample_rate_hz!r}")
    return arr


def crest_factor(weighted_m_s2) -> float:
    """max |a_w| / rms(a_w) (dimensionless), clause 6.2.1.  ``weighted_m_s2``: a_w(t)."""
    a = _signal(weighted_m_s2, 1.0, "crest_factor")
    rms = float(np.sqrt(np.mean(a * a)))
    if rms == 0.0:
        raise ValueError("crest_factor: the signal is zero")
    return float(np.max(np.abs(a))) / rms


def vibration_dose_value(weighted_m_s2, sample_rate_hz: float) -> float:
    """VDV = (int a_w^4 dt)^(1/4) (m/s^1.75), clause 6.3.2 Eq. 8 (rectangle rule).

    Parameters
    ----------
    weighted_m_s2 : array_like
        The weighted acceleration a_w(t) (m/s^2), uniformly sampled.
    sample_rate_hz : float
        Samples per second.

    Examples
    --------
    A sine of amplitude A over T = 8 s: VDV = A (3 T / 8)^(1/4) = 3^(1/4) A.

    >>> import numpy as np
    >>> fs = 1000.0
    >>> t = np.arange(0.0, 8.0, 1.0 / fs)
    >>> round(vibration_dose_value(np.sin(2 * np.pi * 4.0 * t), fs), 6) == round(3 ** 0.25, 6)
    True
    """
    a = _signal(weighted_m_s2, sample_rate_hz, "vibration_dose_value")
    return float((np.sum(a ** 4) / sample_rate_hz) ** 0.25)


def running_rms(weighted_m_s2, sample_rate_hz: float, integration_time_s: float = RUNNING_RMS_INTEGRATION_S):
    """Running r.m.s. a_w(t0) (m/s^2) by linear integration over the last ``integration_time_s``
    (clause 6.3.1, Eq. 6), for every t0 from tau to the end of the record."""
    a = _signal(weighted_m_s2, sample_rate_hz, "running_rms")
    n = int(round(integration_time_s * sample_rate_hz))
    if not (integration_time_s > 0 and 1 <= n <= len(a)):
        raise ValueError(f"running_rms: integration_time_s {integration_time_s!r} s must be > 0 and no longer "
                         f"than the record ({len(a) / sample_rate_hz:g} s)")
    c = np.concatenate([[0.0], np.cumsum(a * a)])
    return np.sqrt(np.maximum(c[n:] - c[:-n], 0.0) / n)


def maximum_transient_vibration_value(weighted_m_s2, sample_rate_hz: float,
                                      integration_time_s: float = RUNNING_RMS_INTEGRATION_S) -> float:
    """MTVV = max a_w(t0) (m/s^2), clause 6.3.1 Eq. 7, tau = 1 s by default."""
    return float(np.max(running_rms(weighted_m_s2, sample_rate_hz, integration_time_s)))


@dataclass(frozen=True)
class ComfortMetrics:
    """ISO 2631-1 measures of one weighted record (SI: m/s^2, m/s^1.75, s)."""

    weighted_rms_m_s2: float
    vdv_m_s1_75: float
    mtvv_m_s2: float
    crest_factor: float
    duration_s: float
    mtvv_ratio: float  # MTVV / a_w (limit 1.5)
    vdv_ratio: float  # VDV / (a_w T^(1/4)) (limit 1.75)
    rms_sufficient: bool  # clause 6.2.1 / 6.3.3: the r.m.s. alone describes the record
    reasons: tuple = ()  # which criteria fail, in words
    comfort: str = ""  # Annex C label of the weighted r.m.s.

    def to_dict(self) -> dict:
        out = asdict(self)
        out["reasons"] = list(self.reasons)
        return out

    def to_dataframe(self):
        """A one-row ``pandas.DataFrame`` of :meth:`to_dict` (units in the column names)."""
        import pandas as pd

        return pd.DataFrame.from_records([self.to_dict()])


def assess_rms_sufficiency(weighted_rms_m_s2: float, vdv_m_s1_75: float, mtvv_m_s2: float,
                           crest: float, duration_s: float):
    """The standard's rule for when the r.m.s. is not enough: ``(sufficient, reasons, ratios)``.

    Not sufficient when crest factor > 9 (6.2.1), MTVV / a_w > 1.5 (6.3.3 Eq. 9) or
    VDV / (a_w T^(1/4)) > 1.75 (6.3.3 Eq. 10).
    """
    mtvv_ratio = mtvv_m_s2 / weighted_rms_m_s2
    vdv_ratio = vdv_m_s1_75 / (weighted_rms_m_s2 * duration_s ** 0.25)
    reasons = []
    if crest > CREST_FACTOR_LIMIT:
        reasons.append(f"crest factor {crest:.3g} > {CREST_FACTOR_LIMIT:g}")
    if mtvv_ratio > MTVV_RATIO_LIMIT:
        reasons.append(f"MTVV / a_w = {mtvv_ratio:.3g} > {MTVV_RATIO_LIMIT:g}")
    if vdv_ratio > VDV_RATIO_LIMIT:
        reasons.append(f"VDV / (a_w T^1/4) = {vdv_ratio:.3g} > {VDV_RATIO_LIMIT:g}")
    return not reasons, tuple(reasons), mtvv_ratio, vdv_ratio


def comfort_metrics(acceleration_m_s2, sample_rate_hz: float, *, weighted: bool = False,
                    integration_time_s: float = RUNNING_RMS_INTEGRATION_S, initial: str = "rest") -> ComfortMetrics:
    """Every ISO 2631-1 measure of a vertical acceleration record (m/s^2, uniform samples).

    Parameters
    ----------
    acceleration_m_s2 : array_like
        Vertical acceleration (m/s^2).
    sample_rate_hz : float
        Samples per second.
    weighted : bool, optional
        False: the record is Wk-weighted first (:func:`weighted_signal`: the causal filter); True: it
        already is a_w(t).
    integration_time_s : float, optional
        tau of the running r.m.s. (1 s, clause 6.3.1).
    initial : {"rest", "reflect"}, optional
        The weighting filter's start (:func:`weighted_signal`): "rest", a meter switched on at the
        first sample (default: clause 6.3's measures are for shocks and transients, which a
        reflected lead-in would mirror before the record; a ride from its static equilibrium starts
        at rest), or "reflect" for a piece of stationary vibration.

    Returns
    -------
    ComfortMetrics

    Examples
    --------
    One shock on a quiet record: the r.m.s. is not enough (crest factor 20 > 9).

    >>> import numpy as np
    >>> a = np.zeros(20000); a[5000:5050] = 10.0          # 50 ms of 10 m/s^2 in 20 s at 1 kHz
    >>> m = comfort_metrics(a, 1000.0, weighted=True)
    >>> round(m.crest_factor, 6), m.rms_sufficient
    (20.0, False)
    """
    a = _signal(acceleration_m_s2, sample_rate_hz, "comfort_metrics", "acceleration_m_s2")
    aw = a if weighted else weighted_signal(a, sample_rate_hz, initial)
    rms = float(np.sqrt(np.mean(aw * aw)))
    if rms == 0.0:
        raise ValueError("comfort_metrics: the weighted signal is zero")
    duration = len(aw) / sample_rate_hz
    vdv = vibration_dose_value(aw, sample_rate_hz)
    mtvv = maximum_transient_vibration_value(aw, sample_rate_hz, integration_time_s)
    crest = float(np.max(np.abs(aw))) / rms
    ok, reasons, mtvv_ratio, vdv_ratio = assess_rms_sufficiency(rms, vdv, mtvv, crest, duration)
    return ComfortMetrics(rms, vdv, mtvv, crest, duration, mtvv_ratio, vdv_ratio, ok, reasons, comfort_class(rms))
