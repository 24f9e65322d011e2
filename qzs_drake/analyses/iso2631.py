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
"""

from __future__ import annotations

import math

import numpy as np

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
