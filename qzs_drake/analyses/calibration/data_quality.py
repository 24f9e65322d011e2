"""Data-quality checks of every measured channel, before any model is fitted.

A calibration explains the records by physics; a broken record is then "explained" by
physics that is not there (clipping read as a resonance the model lacks, swapped channels
read as friction).  These checks look at the data alone (and, for the channel roles, at
the declared model's resonance), and say which file, line and column they doubt:

* **clipping** (:func:`clipping_findings`, every channel of every run, and both columns
  of the static test): a run of identical or near-identical samples at the record's
  maximum or minimum, longer than a smooth signal allows.  Near a smooth extreme the
  signal is a parabola, ``y = y_ext - kappa tau^2 / 2``: if it stays within eps of the
  extreme for L samples (half-width h = L/2), then within h samples beyond each edge it
  has fallen by at most 4 eps (16 eps for a quartic, maximally flat top).  A clipped
  signal arrives at and leaves its rail with the slope it had: far more.  A flat run of
  at least 3 samples that falls by more than 32 eps within h samples beyond one edge,
  and by more than 8 eps beyond the other (where the signal may hover near the rail), is
  clipping; runs split by short dips are judged as one too, eps then at least the dips'
  depth.  eps ("near-identical") is one quantum of the column: its ADC code width where
  the steps between samples show one (:func:`quantum`), else its printed resolution.  An
  ADC clips to one code; a flat top under noise added after the clipping is not detected
  (its samples are not identical).  In a static test a flat deflection is a dwell unless
  the force keeps changing meanwhile, and a flat force is a plateau unless the deflection
  keeps moving meanwhile (by more than 5 % of their ranges); only then is it flagged.
* **the base channel as the excitation** (:func:`run_findings`): the base (shaker table)
  channel is the input, so at least half of its AC power is at the run's frequency
  (BASE_SHARE_MIN; its linear trend and the 50 / 60 Hz mains lines, sensor hum that can
  be as large as the excitation on a real rig, set aside), and its first-harmonic
  displacement amplitude is the declared ``amplitude_mm_pk_pk`` within a factor
  AMPLITUDE_FACTOR (a pk amplitude declared as pk-pk is a factor 2 off, g read as m/s^2
  a factor 9.81).
* **channel roles** (:func:`roles_findings`): well above the declared model's resonance
  (f >= ROLES_FREQUENCY_RATIO f_n) an isolator's mass moves less than its base.  A run
  there whose "mass" channel moves more than its "base" channel, and whose "mass"
  channel, not its "base" channel, is the nearer to the declared amplitude, has its
  channels the wrong way round (base and mass columns swapped).
* **degenerate static tests** (:func:`static_degeneracy`, :func:`static_findings`): a
  deflection column with no spread (its range not above its resolution, or not above
  10 times its noise: the points all sit at one deflection) or a force column with no
  spread (a dead load cell) is no force-deflection test: refused.  A path that goes one
  way only where the ``direction`` column or the static test's note claims loading and
  unloading, and a ``direction`` column that contradicts the measured path, are warned.

The time column (every line: strictly increasing, uniform at ``sample_rate_hz``) is
checked by the reader (measurement.check_time_column).

What the format forbids is refused by the reader (MeasurementError, exit 2); what it
allows but is suspicious is a :class:`Finding`, carried as a warning into
``Measurement.warnings`` and the report (``warnings``, ``data_quality``) and, from
``calibrate``, issued as a :class:`DataQualityWarning` (stderr).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.calibration.model_forces import static_deflection_m, tangent_stiffness_n_per_m

MIN_FLAT_SAMPLES = 3  # a flat run shorter than this is no evidence of clipping
CLIP_DROP_EPS = 32.0  # drop beyond a flat run's edge, in eps, above which it is clipping (smooth: <= 4 or 16)
CLIP_OTHER_SIDE_EPS = 8.0  # ... with at least this drop beyond its other edge (smooth: <= 4)
STATIC_OTHER_MOVES = 0.05  # a static flat run is flagged only while the other column moves this share of its range
BASE_SHARE_MIN = 0.5  # share of the base channel's AC power at the run's frequency
AMPLITUDE_FACTOR = 1.5  # measured / declared base amplitude outside [1/x, x] is warned
ROLES_FREQUENCY_RATIO = 2.0  # "well above the resonance": f >= this x the declared f_n
NOISE_SPREAD = 10.0  # a static column whose range is below this many noise sigmas has no spread
FEW_STEPS = 20  # a static column spanning fewer resolution steps than this is warned


class DataQualityWarning(UserWarning):
    """A measured channel looks broken (clipped, swapped, not the excitation, a degenerate
    static test): the calibration goes on, but its findings on that run are suspect."""


@dataclass(frozen=True)
class Finding:
    """One doubt about the data: which ``check`` (clipping, base_spectrum, base_amplitude,
    channel_roles, static_spread, static_directions), the ``file`` (as meta.json names
    it), the ``line`` (1-based, of the file; None: the whole column) and ``column``, and
    what is wrong.  ``refuse``: the format forbids it (the reader raises)."""

    check: str
    file: str
    message: str
    line: int | None = None
    column: str | None = None
    refuse: bool = False

    @property
    def where(self) -> str:
        out = self.file
        if self.line is not None:
            out += f": line {self.line}"
        if self.column is not None:
            out += f", column {self.column}" if self.line is not None else f": column {self.column}"
        return out

    def text(self) -> str:
        return f"{self.where}: {self.message}"

    def as_dict(self) -> dict:
        return {"check": self.check, "file": self.file, "line": self.line, "column": self.column,
                "message": self.message}


# ------------------------------------------------------------------ numbers
def printed_decimals(cell: str) -> int | None:
    """Digits after the decimal point of a printed number, its exponent counted
    ("0.0012": 4, "1.25e-3": 5, "120": 0, "1.2e3": -2); None for what is not a plain number."""
    s = cell.strip()
    e = s.find("e")
    if e < 0:
        e = s.find("E")
    mantissa = s if e < 0 else s[:e]
    try:
        exponent = int(s[e + 1:]) if e >= 0 else 0
    except ValueError:
        return None
    if not mantissa.lstrip("+-").replace(".", "", 1).isdigit():
        return None
    dot = mantissa.find(".")
    return (0 if dot < 0 else len(mantissa) - dot - 1) - exponent


def quantum(values, printed_resolution: float = 0.0) -> float:
    """The column's code width q, where the data show one (an ADC's code, which a file may
    print with more digits than it has): the smallest nonzero step between consecutive
    samples recurs (3 times or more, within the printed resolution) and at least 90 % of the
    steps below 5.5 q (10 or more) are whole multiples of it.  Else the printed resolution."""
    res = float(printed_resolution)
    y = np.asarray(values, dtype=float)
    steps = np.abs(np.diff(y))
    steps = steps[steps > 0.0]
    if steps.size < 10:
        return res
    smallest = float(np.min(steps))
    close = steps[steps <= smallest + 1.01 * res + 1e-9 * smallest]
    if close.size < 3:
        return res
    q = float(np.mean(close))
    small = steps[steps < 5.5 * q]
    k = np.round(small / q)
    whole = np.abs(small - k * q) <= 1.01 * res + 0.02 * k * q + 1e-9 * small
    if small.size >= 10 and float(np.mean(whole)) >= 0.9:
        return max(q, res)
    return res


def noise_sigma(values) -> float:
    """White-noise sigma from the second differences (robust: 1.4826 MAD / sqrt(6)); a
    smooth signal's own curvature adds little when it is sampled finely."""
    y = np.asarray(values, dtype=float)
    if y.size < 5:
        return 0.0
    d2 = np.diff(y, 2)
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / math.sqrt(6.0))


# ------------------------------------------------------------------ clipping
@dataclass(frozen=True)
class FlatRun:
    """Samples [start, start + length) within eps of the record's ``extreme`` ("maximum" /
    "minimum") at ``level``; ``drop``: how far the signal falls from it within h samples
    beyond the edges (the smaller side)."""

    extreme: str
    level: float
    start: int
    length: int
    drop: float


def near_identical_eps(values, printed_resolution: float = 0.0) -> float:
    """eps of "near-identical": one quantum of the column (module docstring)."""
    y = np.asarray(values, dtype=float)
    return max(1.01 * quantum(y, printed_resolution), 1e-12 * float(np.max(np.abs(y))))


def _flat_runs(near) -> list:
    """[start, end) of the runs of True in ``near``, and of the runs that two or more of them
    make with the gaps between them (each gap no longer than the shorter of its runs): a
    clipped top with a dip in it, where the signal left the rail for a moment."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], near.astype(np.int8), [0]])))
    runs = [(a, b) for a, b in zip(edges[::2].tolist(), edges[1::2].tolist())]
    merged, out = [], list(runs)
    for a, b in runs:
        if merged and a - merged[-1][1] <= min(b - a, merged[-1][2]):
            merged[-1] = [merged[-1][0], b, b - a]
            out.append((merged[-1][0], b))
        else:
            merged.append([a, b, b - a])
    return out


def clipped_runs(values, printed_resolution: float = 0.0) -> list:
    """The flat runs at the record's extremes that a smooth signal cannot make (module
    docstring), as :class:`FlatRun` s in the order of their start (of overlapping ones, the
    longest).  Inside a run the signal stays within eps' = max(eps, its largest departure
    from the level: a dip); within h samples beyond each edge it must fall by more than
    CLIP_DROP_EPS eps' on one side and CLIP_OTHER_SIDE_EPS eps' on the other."""
    y = np.asarray(values, dtype=float)
    n = y.size
    if n < 2 * MIN_FLAT_SAMPLES + 2 or np.ptp(y) == 0.0:
        return []
    eps = near_identical_eps(y, printed_resolution)
    found = []
    for extreme, level, near in (("maximum", float(y.max()), y >= y.max() - eps),
                                 ("minimum", float(y.min()), y <= y.min() + eps)):
        for s, e in _flat_runs(near):
            length = e - s
            if length < MIN_FLAT_SAMPLES or s == 0 or e == n:
                continue  # too short, or it touches the record's end (one side unseen)
            inside = max(eps, float(np.max(np.abs(level - y[s:e]))))
            h = max(1, int(math.ceil(length / 2)))
            left = float(np.max(np.abs(level - y[max(s - h, 0):s])))
            right = float(np.max(np.abs(level - y[e:min(e + h, n)])))
            if max(left, right) > CLIP_DROP_EPS * inside and min(left, right) > CLIP_OTHER_SIDE_EPS * inside:
                found.append(FlatRun(extreme, level, s, length, min(left, right)))
    out = []
    for r in sorted(found, key=lambda r: (-r.length, r.start)):
        if not any(r.start < o.start + o.length and o.start < r.start + r.length for o in out):
            out.append(r)
    return sorted(out, key=lambda r: r.start)


def clipping_findings(file: str, column: str, values, printed_resolution: float = 0.0, sample_rate_hz=None,
                      unit: str = "", keep=None) -> list:
    """A :class:`Finding` for ``column`` of ``file`` if it is clipped (data line i is file line
    i + 2).  ``keep``: an optional filter of the flat runs (the static test's)."""
    runs = clipped_runs(values, printed_resolution)
    if keep is not None:
        runs = [r for r in runs if keep(r)]
    if not runs:
        return []
    n = np.asarray(values).size
    parts = []
    for extreme in ("maximum", "minimum"):
        rs = [r for r in runs if r.extreme == extreme]
        if rs:
            parts.append(f"{len(rs)} flat run(s) of up to {max(r.length for r in rs)} samples at its {extreme} "
                         f"{rs[0].level:.6g}{(' ' + unit) if unit else ''}")
    share = sum(r.length for r in runs) / n
    rate = f" sampled at {sample_rate_hz:g} Hz" if sample_rate_hz else ""
    message = (f"clipped? {' and '.join(parts)} ({share:.0%} of the samples; the first at line {runs[0].start + 2}): "
               f"a smooth signal{rate} cannot dwell at its extreme that long and leave it that steeply. A saturated "
               "sensor, amplifier or ADC range: what the calibration finds on this record is the sensor's, not the "
               "rig's")
    return [Finding("clipping", file, message, runs[0].start + 2, column)]


# ------------------------------------------------------------------ runs
MAINS_LINES_HZ = (50.0, 100.0, 150.0, 60.0, 120.0, 180.0)  # sensor hum, not the excitation's


def first_harmonic_amplitude(t, y, frequency_hz: float, mains: bool = False):
    """Amplitude (0-pk) of ``frequency_hz`` in the least-squares fit of a cos + b sin + c + d t
    (and, with ``mains``, the mains lines MAINS_LINES_HZ that stand off the run's harmonics
    1-3 and below Nyquist).  With ``mains``, returns (amplitude, share): the share of the
    signal's AC power, without its trend and mains lines, that is at ``frequency_hz``."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    tc = t - t.mean()
    columns = [np.cos(2 * math.pi * frequency_hz * t), np.sin(2 * math.pi * frequency_hz * t),
               np.ones_like(t), tc]
    n_base = len(columns)
    if mains and t.size > 2:
        span = max(float(t[-1] - t[0]), 1e-12)
        nyquist = 0.5 / float(np.median(np.diff(t)))
        taken = [k * frequency_hz for k in (1, 2, 3)]
        for line in MAINS_LINES_HZ:  # each resolved from the run's harmonics and the lines taken
            if line < 0.95 * nyquist and all(abs(line - x) > 2.0 / span for x in taken):
                columns += [np.cos(2 * math.pi * line * t), np.sin(2 * math.pi * line * t)]
                taken.append(line)
    A = np.column_stack(columns)
    A[:, 3] /= max(float(np.max(np.abs(tc))), 1e-300)  # the trend on [-1, 1]: a well-conditioned normal matrix
    try:
        coef = np.linalg.solve(A.T @ A, A.T @ y)
    except np.linalg.LinAlgError:
        coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    amplitude = float(math.hypot(coef[0], coef[1]))
    if not mains:
        return amplitude
    rest = y - A[:, 2:] @ coef[2:]  # without trend and mains lines
    power = float(np.mean(rest ** 2))
    return amplitude, (0.5 * amplitude ** 2 / power if power > 0 else 0.0)


def displacement_pk_pk_mm(run, channel: str) -> float:
    """First-harmonic displacement, pk-pk in mm, of ``channel`` ("base" / "mass") of a Run."""
    y = run.base if channel == "base" else run.mass
    a, _ = first_harmonic_amplitude(run.time_s, y, run.frequency_hz, mains=True)
    if run.quantity == "acceleration":
        a = a / (2.0 * math.pi * run.frequency_hz) ** 2
    return 2.0 * a * 1e3


def _factor_hint(ratio: float) -> str:
    """A likely cause of a measured / declared ratio near a telling factor."""
    if not ratio > 0.0:
        return ""
    for factor, what in ((2.0, "a 0-pk amplitude given as pk-pk, or the reverse"),
                         (9.81, "g read as m/s^2, or the reverse"), (1000.0, "a wrong prefix: mm for m, um for mm")):
        if abs(abs(math.log(ratio)) - math.log(factor)) < 0.1:
            return f" (a factor {factor:g}: {what}?)"
    return ""


def run_findings(run, frequency_where: str = "", amplitude_where: str = "") -> list:
    """The base channel of one run as the excitation (module docstring): its power at the
    run's frequency, and its amplitude against the declared one.  ``*_where``: where meta.json
    declares the frequency / the amplitude, for the message."""
    out = []
    base_col = "base_acc_m_s2" if run.quantity == "acceleration" else "base_disp_mm"
    _, share = first_harmonic_amplitude(run.time_s, run.base, run.frequency_hz, mains=True)
    if share < BASE_SHARE_MIN:
        out.append(Finding("base_spectrum", run.file, (
            f"only {share:.0%} of the base channel's AC power (its trend and mains lines aside) is at the run's "
            f"frequency {run.frequency_hz:g} Hz"
            f"{(' (' + frequency_where + ')') if frequency_where else ''}: the base channel is the excitation and "
            f"should be dominated by it (at least {BASE_SHARE_MIN:.0%}). Is this column the shaker table's, and is "
            "frequency_hz right?"), column=base_col))
    if run.amplitude_mm_pk_pk:
        measured = displacement_pk_pk_mm(run, "base")
        ratio = measured / run.amplitude_mm_pk_pk
        if not (1.0 / AMPLITUDE_FACTOR <= ratio <= AMPLITUDE_FACTOR):
            out.append(Finding("base_amplitude", run.file, (
                f"the base channel moves {measured:.4g} mm pk-pk at {run.frequency_hz:g} Hz (its first harmonic), "
                f"{ratio:.3g} x the declared amplitude_mm_pk_pk {run.amplitude_mm_pk_pk:g}"
                f"{(' (' + amplitude_where + ')') if amplitude_where else ''}: more than a factor {AMPLITUDE_FACTOR:g} "
                f"off{_factor_hint(ratio)}. The declared amplitude, the channel's sensitivity or unit, or the channel "
                "itself is wrong"), column=base_col))
    return out


def declared_resonance_hz(model) -> float | None:
    """The declared model's small-motion resonance sqrt(k_t / m) / 2 pi (Hz) at its static
    compression; 0 for a tangent stiffness <= 0 (QZS, bistable); None if there is none
    (the spring cannot carry the mass: the pipeline refuses that)."""
    try:
        D = static_deflection_m(model)
        k = tangent_stiffness_n_per_m(model, D)
    except (ValueError, ArithmeticError):
        return None
    if not math.isfinite(k):
        return None
    return math.sqrt(max(k, 0.0) / model.mass_kg) / (2.0 * math.pi)


def roles_findings(runs, model) -> list:
    """Runs whose base and mass channels look the wrong way round (module docstring)."""
    fn = declared_resonance_hz(model)
    if fn is None:
        return []
    out = []
    for run in runs:
        if run.frequency_hz < ROLES_FREQUENCY_RATIO * fn:
            continue
        base_pp, mass_pp = displacement_pk_pk_mm(run, "base"), displacement_pk_pk_mm(run, "mass")
        if not mass_pp > base_pp:
            continue
        declared = run.amplitude_mm_pk_pk
        if declared and base_pp > 0.0 and not abs(math.log(mass_pp / declared)) < abs(math.log(base_pp / declared)):
            continue  # the base channel is the nearer to the command: a resonance, not a swap
        cols = ("base_acc_m_s2", "mass_acc_m_s2") if run.quantity == "acceleration" else ("base_disp_mm",
                                                                                           "mass_disp_mm")
        near = (f"; the mass channel's {mass_pp:.4g} mm pk-pk is the declared amplitude {declared:g} mm, the base "
                f"channel's {base_pp:.4g} mm is not" if declared else "")
        out.append(Finding("channel_roles", run.file, (
            f"channel roles look reversed: at {run.frequency_hz:g} Hz, {run.frequency_hz / fn:.2g} x the declared "
            f"model's resonance {fn:.3g} Hz, the mass moves {mass_pp / base_pp:.3g} x as much as the base, where an "
            f"isolator's mass moves less than its base{near}. Are the columns {cols[0]} and {cols[1]} swapped?"),
            column=f"{cols[0]}/{cols[1]}"))
    return out


# ------------------------------------------------------------------ static test
def column_spread(values, printed_resolution: float = 0.0):
    """(range, resolution, noise sigma) of a static column, in its unit."""
    y = np.asarray(values, dtype=float)
    return float(np.ptp(y)), float(printed_resolution), noise_sigma(y)


def static_degeneracy(file: str, deflection_mm, force_n, resolution_mm: float = 0.0,
                      resolution_n: float = 0.0) -> list:
    """Refusals (Finding, refuse=True) for a static test with no spread (module docstring):
    the deflection's range not above its resolution or 10 x its noise, the force's range
    not above its resolution (file units: mm, N)."""
    out = []
    d = np.asarray(deflection_mm, dtype=float)
    F = np.asarray(force_n, dtype=float)
    span, res, sigma = column_spread(d, resolution_mm)
    if span <= res or span < NOISE_SPREAD * sigma or span == 0.0:
        why = (f"range {span:.3g} mm, not above the column's resolution {res:.3g} mm" if span <= res or span == 0.0
               else f"range {span:.3g} mm, less than {NOISE_SPREAD:g} x its noise {sigma:.3g} mm: scatter about one "
                    "deflection, not a path")
        out.append(Finding("static_spread", file, (
            f"no spread in deflection: all {d.size} points sit at {float(np.median(d)):.6g} mm ({why}). A "
            "force-deflection test moves the deflection; a fit to this would invent the rig's zero. Give a test "
            "over a range of deflections, or drop static_test from meta.json"), column="deflection_mm", refuse=True))
    span, res, _ = column_spread(F, resolution_n)
    if span <= res or span == 0.0:
        out.append(Finding("static_spread", file, (
            f"no spread in force: all {F.size} points read {float(np.median(F)):.6g} N (range {span:.3g} N, not "
            f"above the column's resolution {res:.3g} N): a dead or disconnected load cell"), column="force_n",
            refuse=True))
    return out


_CLAIMS_BOTH = re.compile(r"unload|load/unload|cycle", re.IGNORECASE)
_DENIES_BOTH = re.compile(r"\b(no|not|without|never)\b[^.;:]*\bunload|loading[ -]only|only[ -]loading",
                          re.IGNORECASE)


def note_claims_both_directions(note: str) -> bool:
    """The static test's note says it holds loading and unloading ("loading then unloading",
    "load/unload cycles"), and does not deny it ("loading only (no unloading ...)")."""
    return bool(note) and bool(_CLAIMS_BOTH.search(note)) and not _DENIES_BOTH.search(note)


def static_findings(file: str, deflection_mm, force_n, path_direction, resolution_mm: float = 0.0,
                    resolution_n: float = 0.0, labels=None, note: str = "") -> list:
    """Warnings on a static test (file units): clipping of either column, few resolution
    steps, one direction of motion where loading and unloading are claimed (by the
    ``direction`` column ``labels`` or by ``note``), and labels that contradict the path
    (``path_direction``: +1 / -1 per point from the deflections, measurement.motion_direction)."""
    d = np.asarray(deflection_mm, dtype=float)
    F = np.asarray(force_n, dtype=float)
    out = []
    d_span, F_span = float(np.ptp(d)), float(np.ptp(F))

    def moves(other, other_span):
        return lambda r: float(np.ptp(other[r.start:r.start + r.length])) > STATIC_OTHER_MOVES * other_span

    out += clipping_findings(file, "deflection_mm", d, resolution_mm, unit="mm", keep=moves(F, F_span))
    out += clipping_findings(file, "force_n", F, resolution_n, unit="N", keep=moves(d, d_span))
    for column, span, res, unit in (("deflection_mm", d_span, resolution_mm, "mm"), ("force_n", F_span, resolution_n,
                                                                                      "N")):
        if res > 0 and span < FEW_STEPS * res:
            out.append(Finding("static_spread", file, (
                f"the column spans only {span / res:.3g} steps of its printed resolution {res:.3g} {unit} "
                f"(range {span:.3g} {unit}): what is fitted to it is poorly determined"), column=column))
    path = np.asarray(path_direction, dtype=float)
    one_way = bool(np.all(path > 0) or np.all(path < 0))
    if labels is not None:
        lab = np.where(np.asarray(labels) == "loading", 1.0, -1.0)
        claimed = bool(np.any(lab > 0) and np.any(lab < 0))
        if claimed and one_way:
            out.append(Finding("static_directions", file, (
                f"the direction column labels {int(np.sum(lab > 0))} points loading and {int(np.sum(lab < 0))} "
                f"unloading, but the deflection goes one way only ({'compressing' if path[0] > 0 else 'releasing'} "
                "throughout): the unloading branch is not in the data, and friction cannot be told from the rig's "
                "zero"), column="direction"))
        else:
            wrong = np.flatnonzero(lab != path)
            if wrong.size > 0.2 * lab.size:
                out.append(Finding("static_directions", file, (
                    f"the direction column contradicts the measured path at {wrong.size} of {lab.size} points (a "
                    "point labelled loading where the deflection falls, or the reverse): the labels are used as "
                    "given"), line=int(wrong[0]) + 2, column="direction"))
    elif one_way and note_claims_both_directions(note):
        out.append(Finding("static_directions", file, (
            f"the static test's note ({note!r}) claims loading and unloading, but the deflection goes one way only "
            f"({'compressing' if path[0] > 0 else 'releasing'} throughout, {float(np.min(d)):.4g} to "
            f"{float(np.max(d)):.4g} mm): friction cannot be told from the rig's zero"), column="deflection_mm"))
    return out


CHECK_NAMES = {"clipping": "clipping", "base_spectrum": "a base channel that is not the excitation",
               "base_amplitude": "a base amplitude far from the declared one",
               "channel_roles": "base and mass channels swapped"}


def suspect_runs(findings) -> dict:
    """{run file: why its data are doubted}, e.g. {"sine_0050dHz.csv": "clipping in
    mass_acc_m_s2"}, from the run checks' findings (the static test's are not runs')."""
    out = {}
    for f in findings:
        if f.check in CHECK_NAMES:
            why = CHECK_NAMES[f.check] + (f" in {f.column}" if f.check == "clipping" and f.column else "")
            out[f.file] = f"{out[f.file]}, {why}" if f.file in out and why not in out[f.file] else why
    return out
