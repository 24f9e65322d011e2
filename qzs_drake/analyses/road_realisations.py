"""Several random-phase realisations of one road (issue 19 item 5): the mean of each ride metric and its
95 % interval, Student t over the realisations, as a ride engineer reads a random road.

An ISO 8608 road of a given class and speed is one spectrum with random phases
(``qzs_drake.physics.road_profiles.iso8608_road``, seeded); one realisation's metric is one draw. Over
``n`` realisations with mean ``m`` and sample standard deviation ``s`` the two-sided 95 % interval of
the mean is ``m +/- t_{0.975, n-1} s / sqrt(n)`` (Student, 1908; e.g. Montgomery & Runger, *Applied
Statistics and Probability for Engineers*, Eq. 8-16), which assumes the draws independent and near
normal; with one realisation there is no interval (low = high = the value).

* :func:`t_interval`: ``{mean, ci95_low, ci95_high, n, values}`` of a list of numbers;
* :func:`mean_ride_metrics`: the ``RideMetrics`` of the realisations' means (warnings: the union);
* :func:`metric_intervals`: :func:`t_interval` of every numeric ride metric.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy import stats

from qzs_drake.analyses.iso2631 import comfort_class
from qzs_drake.analyses.ride_metrics import RideMetrics
from qzs_drake.errors import InputError

CONFIDENCE = 0.95  # two-sided level of the interval

# The RideMetrics fields averaged over realisations (numbers); the others are labels or windows.
NUMERIC_METRICS = ("attenuation", "chassis_acc_rms_m_s2", "wheel_acc_rms_m_s2", "comfort_wk_rms_m_s2",
                   "suspension_travel_rms_mm", "suspension_travel_max_mm", "tyre_load_rms_n",
                   "tyre_off_road_fraction", "comfort_vdv_m_s1_75", "comfort_mtvv_m_s2", "comfort_crest_factor")


def t_interval(values, confidence: float = CONFIDENCE) -> dict:
    """The mean of ``values`` and its two-sided Student-t interval.

    Parameters
    ----------
    values : sequence of float
        One metric per realisation (finite; at least one).
    confidence : float
        Two-sided level, 0 < confidence < 1 (default 0.95).

    Returns
    -------
    dict
        ``{"mean", "ci95_low", "ci95_high", "n", "values"}`` (the keys say 95 whatever ``confidence``
        is: the comparison uses 0.95); with ``n == 1`` low and high are the value itself.

    Raises
    ------
    InputError
        No values, a non-finite one, or a level outside (0, 1).

    Examples
    --------
    Three draws 1, 2, 3: mean 2, s = 1, t_{0.975, 2} = 4.303 (the t table), half-width 4.303 / sqrt 3:

    >>> r = t_interval([1.0, 2.0, 3.0])
    >>> round(r["mean"], 6), round(r["ci95_high"] - r["mean"], 3), r["n"]
    (2.0, 2.484, 3)
    """
    x = np.asarray(list(values), dtype=float)
    if x.size == 0:
        raise InputError("t_interval: no values (need one realisation at least)")
    if not np.all(np.isfinite(x)):
        raise InputError(f"t_interval: non-finite value(s) {x[~np.isfinite(x)].tolist()}")
    if not 0.0 < confidence < 1.0:
        raise InputError(f"t_interval: confidence must be in (0, 1), got {confidence!r}")
    mean = float(x.mean())
    half = 0.0
    if x.size >= 2:
        half = float(stats.t.ppf(0.5 + confidence / 2.0, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size))
    return {"mean": mean, "ci95_low": mean - half, "ci95_high": mean + half, "n": int(x.size),
            "values": x.tolist()}


def metric_intervals(realisations) -> dict:
    """:func:`t_interval` of each finite numeric ride metric over ``realisations`` (``RideMetrics``);
    a metric that is not finite in every realisation is left out (it has no interval)."""
    out = {}
    for name in NUMERIC_METRICS:
        vals = [float(getattr(m, name)) for m in realisations]
        if vals and all(math.isfinite(v) for v in vals):
            out[name] = t_interval(vals)
    return out


def mean_ride_metrics(realisations) -> RideMetrics:
    """The ride metrics of several realisations of one road as one ``RideMetrics``: each numeric
    metric the mean, the ISO 2631-1 class of the mean Wk r.m.s., the r.m.s. sufficient only if it
    is in every realisation, warnings and reasons the union (in order), the window of the first.

    Raises
    ------
    InputError
        No realisations.
    """
    ms = list(realisations)
    if not ms:
        raise InputError("mean_ride_metrics: no realisations")
    if len(ms) == 1:
        return ms[0]
    means = {name: float(np.mean([getattr(m, name) for m in ms])) for name in NUMERIC_METRICS}
    return dataclasses.replace(
        ms[0], **means, comfort_class=comfort_class(means["comfort_wk_rms_m_s2"]),
        comfort_rms_sufficient=all(m.comfort_rms_sufficient for m in ms),
        warnings=tuple(dict.fromkeys(w for m in ms for w in m.warnings)),
        comfort_rms_insufficient_reasons=tuple(dict.fromkeys(r for m in ms
                                                             for r in m.comfort_rms_insufficient_reasons)))
