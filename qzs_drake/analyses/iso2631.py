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

CREST_FACTOR_LIMIT = 9.0  # ISO 2631-1:1997 clause 6.2.1
MTVV_RATIO_LIMIT = 1.5  # clause 6.3.3, Eq. 9
VDV_RATIO_LIMIT = 1.75  # clause 6.3.3, Eq. 10
RUNNING_RMS_INTEGRATION_S = 1.0  # clause 6.3.1: tau = 1 s recommended for MTVV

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


def weighted_signal(acceleration_m_s2, sample_rate_hz: float):
    """The Wk-weighted acceleration (m/s^2), by multiplying the FFT of the (mean-removed,
    uniformly sampled) signal by Wk.  The record is treated as periodic: use records many
    times longer than the 0.4 Hz high-pass time constant."""
    a = np.asarray(acceleration_m_s2, dtype=float)
    if a.ndim != 1 or len(a) < 4:
        raise ValueError("weighted_signal: expected a 1-D signal of at least 4 samples")
    if not (sample_rate_hz > 0 and math.isfinite(sample_rate_hz)):
        raise ValueError(f"sample_rate_hz: must be > 0, got {sample_rate_hz!r}")
    spectrum = np.fft.rfft(a - a.mean())
    f = np.fft.rfftfreq(len(a), 1.0 / sample_rate_hz)
    return np.fft.irfft(spectrum * wk_weighting(f), n=len(a))


def weighted_rms(acceleration_m_s2, sample_rate_hz: float) -> float:
    """a_w: r.m.s. of the Wk-weighted acceleration (m/s^2), ISO 2631-1 Eq. 1."""
    aw = weighted_signal(acceleration_m_s2, sample_rate_hz)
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
def _signal(a, sample_rate_hz, where):
    a = np.asarray(a, dtype=float)
    if a.ndim != 1 or len(a) < 2:
        raise ValueError(f"{where}: expected a 1-D signal of at least 2 samples")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{where}: the signal has NaN or inf samples")
    if not (isinstance(sample_rate_hz, (int, float)) and math.isfinite(sample_rate_hz) and sample_rate_hz > 0):
        raise ValueError(f"{where}: sample_rate_hz must be a finite number > 0, got {sample_rate_hz!r}")
    return a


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
                    integration_time_s: float = RUNNING_RMS_INTEGRATION_S) -> ComfortMetrics:
    """Every ISO 2631-1 measure of a vertical acceleration record (m/s^2, uniform samples).

    Parameters
    ----------
    acceleration_m_s2 : array_like
        Vertical acceleration (m/s^2).
    sample_rate_hz : float
        Samples per second.
    weighted : bool, optional
        False: the record is Wk-weighted first (:func:`weighted_signal`); True: it
        already is a_w(t).
    integration_time_s : float, optional
        tau of the running r.m.s. (1 s, clause 6.3.1).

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
    a = _signal(acceleration_m_s2, sample_rate_hz, "comfort_metrics")
    aw = a if weighted else weighted_signal(a, sample_rate_hz)
    rms = float(np.sqrt(np.mean(aw * aw)))
    if rms == 0.0:
        raise ValueError("comfort_metrics: the weighted signal is zero")
    duration = len(aw) / sample_rate_hz
    vdv = vibration_dose_value(aw, sample_rate_hz)
    mtvv = maximum_transient_vibration_value(aw, sample_rate_hz, integration_time_s)
    crest = float(np.max(np.abs(aw))) / rms
    ok, reasons, mtvv_ratio, vdv_ratio = assess_rms_sufficiency(rms, vdv, mtvv, crest, duration)
    return ComfortMetrics(rms, vdv, mtvv, crest, duration, mtvv_ratio, vdv_ratio, ok, reasons, comfort_class(rms))
