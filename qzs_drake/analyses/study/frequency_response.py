"""Frequency-response outputs of a design, from a pluggable backend.

A backend is ``backend(kind: str, model: RigModel, options) -> (frequency_hz, transmissibility_db)``
(ascending frequencies; ``kind`` is ``"rig"`` or ``"quarter car"``, as ``options["model"]``;
``options`` as parsed below).  ``FREQUENCY_RESPONSE_BACKENDS`` is the registry; two are built in,
registered when this module is imported (so every pool or Dask worker that evaluates a design
has them):

* ``"stepped_sine"``: the time-domain stepped sine of ``qzs_drake.analyses.stepped_sine``;
* ``"harmonic_balance"``: harmonic balance with continuation and Floquet stability
  (``qzs_drake.analyses.hbm.sweep``): the same sweep rows (an up sweep follows the stable
  branch, a down sweep too, ``both`` takes the larger at each frequency); rows harmonic
  balance cannot answer (the node snaps, no stable periodic orbit) come from the stepped
  sine at that frequency, and a design whose branches do not reach every frequency of the
  grid (the continuation stopped short) is swept by the stepped sine (a logged warning).

``"auto"`` (the default) takes ``harmonic_balance`` when registered, else ``stepped_sine``.

Two kinds of sweep, by what the model is (``features.quarter_car_reason``):

* ``"rig"``, any model with a transmissibility (its input and output sensors): a sine
  displacement of its excitation node, amplitude ``amplitude_mm_pk_pk`` (as seed 000's
  experiments), the stepped sine of ``qzs_drake.analyses.rig_harmonic.harmonic_rig`` and
  harmonic balance's ``hbm_sweep_rows`` of the model; first-harmonic transmissibility by
  default (``measure``: first_harmonic, peak_to_peak, rms);
* ``"quarter car"``: seed 001's hub-driven test (the wheel hub driven, ``amplitude_mm_0_pk``),
  RMS chassis / RMS wheel displacement by default (``quarter_car_rig.transmissibility_curves``
  and harmonic balance's ``hbm_transmissibility_curves``).

Summary of the curve (``summarise``):

* peak transmissibility (dB) and its frequency (the grid maximum, refined by a parabola
  through it and its neighbours in (log f, dB));
* isolation start frequency: where the curve first falls through 0 dB (T = 1) above the
  peak, linear in (log f, dB) between grid points (for a linear 1-DOF isolator it is
  sqrt(2) f_n whatever the damping, the classical base-excitation result); None when the
  curve stays above 0 dB;
* T (dB) at each requested frequency (those are added to the sweep grid).
"""

from __future__ import annotations

import logging
import math

import numpy as np

from qzs_drake.analyses.hbm import sweep as hbm_sweep
from qzs_drake.analyses.quarter_car_rig import transmissibility_curves
from qzs_drake.analyses.rig_harmonic import harmonic_rig
from qzs_drake.analyses.stepped_sine import stepped_sine_sweep
from qzs_drake.analyses.study.features import NO_EQUILIBRIUM_ERRORS, no_equilibrium
from qzs_drake.analyses.study.jsonpos import join_path
from qzs_drake.errors import ComputationError

_log = logging.getLogger(__name__)
FREQUENCY_RESPONSE_BACKENDS: dict = {}
MEASURES = ("first_harmonic", "peak_to_peak", "rms")
QUARTER_CAR_MEASURES = ("rms", "first_harmonic")
KINDS = ("rig", "quarter car")
DIRECTIONS = ("up", "down", "both")


def register_frequency_response_backend(name: str, backend) -> None:
    FREQUENCY_RESPONSE_BACKENDS[name] = backend


def backend_names():
    return ("auto",) + tuple(FREQUENCY_RESPONSE_BACKENDS)


def resolve_backend(name: str):
    if name == "auto":
        name = "harmonic_balance" if "harmonic_balance" in FREQUENCY_RESPONSE_BACKENDS else "stepped_sine"
    return name, FREQUENCY_RESPONSE_BACKENDS[name]


def frequency_label(f_hz: float) -> str:
    """20 -> '20hz', 7.5 -> '7p5hz' (a column-name-safe frequency)."""
    return f"{f_hz:g}".replace(".", "p") + "hz"


def parse_options(obj, where, path, *, kind):
    """Checked options of a sweep of ``kind`` ("rig" or "quarter car", see the module docstring):
    the amplitude key and the measures follow from it (the first measure is the default).
    ``auto`` is resolved here, so the backend that runs is part of each design's hash."""
    amplitude_key = "amplitude_mm_0_pk" if kind == "quarter car" else "amplitude_mm_pk_pk"
    measures = QUARTER_CAR_MEASURES if kind == "quarter car" else MEASURES
    where.keys(obj, path, required=("frequencies_hz", amplitude_key),
               optional=("backend", "direction", "t_at_hz", "measure"))
    fr = obj["frequencies_hz"]
    p = join_path(path, "frequencies_hz")
    if isinstance(fr, dict):
        where.keys(fr, p, required=("start", "stop", "num"), optional=("spacing",))
        lo = where.number(fr, "start", p, low=0.0, low_inclusive=False)
        hi = where.number(fr, "stop", p, low=lo, low_inclusive=False)
        num = where.number(fr, "num", p, low=2, high=2000, integer=True)
        spacing = where.choice(fr, "spacing", p, ("linear", "log"), default="linear")
        freqs = (np.geomspace(lo, hi, num) if spacing == "log" else np.linspace(lo, hi, num)).tolist()
    else:
        freqs = where.numbers(obj, "frequencies_hz", path, low=0.0, low_inclusive=False, min_len=3)
    t_at = where.numbers(obj, "t_at_hz", path, low=0.0, low_inclusive=False) if "t_at_hz" in obj else []
    backend = resolve_backend(where.choice(obj, "backend", path, backend_names(), default="auto"))[0]
    return {"backend": backend,
            "frequencies_hz": sorted(set(float(f) for f in freqs) | set(t_at)),
            "t_at_hz": sorted(set(t_at)),
            amplitude_key: where.number(obj, amplitude_key, path, low=0.0, low_inclusive=False, high=1e3),
            "direction": where.choice(obj, "direction", path, DIRECTIONS, default="up"),
            "measure": where.choice(obj, "measure", path, measures, default=measures[0]),
            "model": kind}


def columns(options) -> list:
    return (["backend", "peak_transmissibility_db", "peak_frequency_hz", "isolation_start_frequency_hz"]
            + [f"transmissibility_db_at_{frequency_label(f)}" for f in options["t_at_hz"]])


def summarise(frequency_hz, transmissibility_db, t_at_hz) -> dict:
    """Peak, its frequency, isolation start and T at ``t_at_hz`` of a curve (see the docstring)."""
    f = np.asarray(frequency_hz, dtype=float)
    t = np.asarray(transmissibility_db, dtype=float)
    if not np.all(np.isfinite(t)):
        bad = f[~np.isfinite(t)]
        raise FloatingPointError(f"frequency response: non-finite transmissibility at {bad[:5].tolist()} Hz")
    i = int(np.argmax(t))
    peak_f, peak = float(f[i]), float(t[i])
    if 0 < i < len(f) - 1:
        x = np.log(f[i - 1:i + 2])
        a, b, c = np.polyfit(x - x[1], t[i - 1:i + 2], 2)
        if a < 0:
            xv = -b / (2 * a)
            if abs(xv) <= max(abs(x[0] - x[1]), abs(x[2] - x[1])):
                peak_f, peak = float(math.exp(x[1] + xv)), float(c - b * b / (4 * a))
    iso = None
    for k in range(i, len(f) - 1):
        if t[k] >= 0.0 > t[k + 1]:
            w = t[k] / (t[k] - t[k + 1])
            iso = float(math.exp(math.log(f[k]) + w * (math.log(f[k + 1]) - math.log(f[k]))))
            break
    out = {"peak_transmissibility_db": peak, "peak_frequency_hz": peak_f, "isolation_start_frequency_hz": iso}
    for fq in t_at_hz:
        j = int(np.argmin(np.abs(f - fq)))
        out[f"transmissibility_db_at_{frequency_label(fq)}"] = float(t[j])
    return out


def evaluate(model, options) -> dict:
    """The summary columns of the design ``model`` (a RigModel) by the options' backend."""
    name, backend = resolve_backend(options["backend"])
    try:
        freqs, tdb = backend(options["model"], model, options)
    except NO_EQUILIBRIUM_ERRORS:
        if no_equilibrium(model) is None:
            raise
        return dict(dict.fromkeys(columns(options)), backend=name)  # no operating point (statics says so)
    out = summarise(freqs, tdb, options["t_at_hz"])
    out["backend"] = name
    return out


def _stepped_sine(kind, model, options):
    """The stepped sine: a rig through ``harmonic_rig`` (its excitation node driven), a quarter
    car through ``quarter_car_rig.transmissibility_curves`` (hub-driven, seed 001).  With
    ``direction: both`` the larger of the up and down values at each frequency."""
    freqs = options["frequencies_hz"]
    if kind == "quarter car":
        return _curves_db(transmissibility_curves(model, options["amplitude_mm_0_pk"], freqs, options["direction"]),
                          options["measure"])
    res = stepped_sine_sweep(harmonic_rig(model), freqs, options["amplitude_mm_pk_pk"] * 0.5e-3,
                             direction=options["direction"], analyse_components=False)
    key = {"first_harmonic": "first_harmonic_db", "peak_to_peak": "peak_to_peak_db", "rms": "rms_db"}
    return _larger_per_frequency((p.frequency_hz, getattr(p.transmissibility, key[options["measure"]]))
                                 for p in res.points)


def _larger_per_frequency(pairs):
    """(frequency Hz, dB) pairs -> ascending frequencies and, at each, the larger value (up and
    down sweeps of ``direction: both``)."""
    by_f = {}
    for f, v in pairs:
        by_f[float(f)] = max(v, by_f.get(float(f), -math.inf))
    fs = sorted(by_f)
    return np.array(fs), np.array([by_f[f] for f in fs])


def _curves_db(curves, measure):
    """Quarter-car ``TransmissibilityCurve`` s -> (frequencies, dB), first harmonic or RMS ratio."""
    attr = "first_harmonic_ratio" if measure == "first_harmonic" else "ratio"
    return _larger_per_frequency((fq, 20.0 * math.log10(r)) for c in curves
                                 for fq, r in zip(c.frequency_hz, getattr(c, attr)))


def _harmonic_balance(kind, model, options):
    """Harmonic balance (``qzs_drake.analyses.hbm.sweep``), the stepped sine's drop-in: a rig
    through ``hbm_sweep_rows`` (excitation displacement ``amplitude_mm_pk_pk`` / 2, 0-pk), a
    quarter car through ``hbm_transmissibility_curves`` (hub-driven, ``amplitude_mm_0_pk``), in
    the study's ``direction``; with ``both`` the larger of the up and down values at each
    frequency, as ``_stepped_sine``."""
    try:
        return _harmonic_balance_curve(kind, model, options)
    except ComputationError as exc:
        _log.warning("frequency response of %s: harmonic balance could not answer (%s); stepped sine instead",
                     model.name, exc)
        return _stepped_sine(kind, model, options)


def _harmonic_balance_curve(kind, model, options):
    freqs = options["frequencies_hz"]
    if kind == "quarter car":
        return _curves_db(hbm_sweep.hbm_transmissibility_curves(model, options["amplitude_mm_0_pk"], freqs,
                                                                options["direction"]), options["measure"])
    rows = hbm_sweep.hbm_sweep_rows(model, freqs, options["amplitude_mm_pk_pk"] * 0.5e-3, options["direction"])
    return _larger_per_frequency((r["frequency_hz"], r["transmissibility_db"][options["measure"]]) for r in rows)


register_frequency_response_backend("stepped_sine", _stepped_sine)
register_frequency_response_backend("harmonic_balance", _harmonic_balance)
