"""What the sensors add to a record, and what the model must explain: the noise floor.

A base-excited rig driven at f answers at the forcing harmonics k f and, when it is
nonlinear, at sub-harmonics j f / n (n = 2, 3): those belong to the *model*.  The
acquisition adds what no mechanical model of the rig produces:

* mains lines: the power-line frequency (50 or 60 Hz) and its harmonics, picked up by
  the cables and amplifiers.  Which of the two is in the record is detected from the
  record itself (the F-test of each family's lines, below); a line that falls on a forcing
  harmonic k f cannot be told from the response by its frequency: the model keeps it
  unless the other runs show that hum of that size is there (run_input.mask_hum_on_harmonics:
  the harmonic is then masked, in the measurement and the model alike);
* drift: a slow wander of the sensor's zero (Legendre polynomials of degree 1..3 over
  the record; an AC-coupled accelerometer's settling, thermal drift of a laser), the part
  the low forcing harmonics share included (the joint fit estimates it without bias);
* broadband noise: whatever is left.

One joint least-squares fit of a record on [1, drift, model lines, mains lines] splits
it into these parts (each signal's variance share is reported).  The floor is the
broadband part alone: a model that explains every forcing harmonic and sub-harmonic of
the record leaves exactly that, so hum cannot make the loop believe it is at the floor.
The errors of the contract (transmissibility, waveform NRMSE) are still computed on the
raw signals; the floor is what the loop compares against to decide whether to stop.

Significance (detection of a family): under white noise of standard deviation sigma,
each fitted line's squared amplitude is sigma_c^2 chi^2_2 with sigma_c^2 = 2 sigma^2 / N; a
line is taken as present when its amplitude exceeds LINE_SIGMAS = 5 sigma_c (false alarm
exp(-12.5) = 4e-6 per line).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

MAINS_CANDIDATES_HZ = (50.0, 60.0)
LINE_SIGMAS = 5.0
DRIFT_DEGREE = 3
SUBHARMONIC_DENOMINATORS = (2, 3)
MAX_FREQUENCY_FRACTION = 0.45  # lines up to 0.45 fs ...
MAX_LINE_HZ = 1000.0  # ... and 1 kHz (content above is left to the broadband part)


@dataclass(frozen=True)
class Decomposition:
    """A record split into model, mains, drift and broadband parts (signal units)."""

    frequency_hz: float
    model: np.ndarray  # harmonics and the sub-harmonics found, with the mean
    mains: np.ndarray
    drift: np.ndarray
    broadband_rms: float  # dof-corrected
    mains_hz: float | None  # detected family (None: no mains lines)
    mains_lines_hz: tuple = ()
    subharmonic_denominators: tuple = ()
    shares: dict = field(default_factory=dict)  # variance share of each part (of the AC variance)
    mains_line_amplitudes: dict = field(default_factory=dict)  # {line Hz: fitted amplitude}, signal units
    masked_lines_hz: tuple = ()  # mains lines on forcing harmonics judged hum (run_input.mask_hum_on_harmonics)
    masked_variance: float = 0.0  # their variance (sum of amplitude^2 / 2), signal units squared

    @property
    def sensor(self) -> np.ndarray:
        """Mains and drift: what the sensors add besides broadband noise."""
        return self.mains + self.drift

    def as_dict(self) -> dict:
        return {"mains_hz": self.mains_hz, "mains_lines_hz": list(self.mains_lines_hz),
                "subharmonics_found": [f"f/{n}" for n in self.subharmonic_denominators],
                "broadband_rms": self.broadband_rms, "variance_shares": dict(self.shares),
                "mains_lines_on_forcing_harmonics_masked_hz": list(self.masked_lines_hz)}


SUBHARMONIC_MAX_ORDER = 10  # sub-harmonic lines j f / n up to 10 f


def _top(fs):
    return min(MAX_FREQUENCY_FRACTION * fs, MAX_LINE_HZ)


def _distinct(lines, taken, resolution):
    return [x for x in lines if all(abs(x - y) > resolution for y in taken)]


def mains_lines(mains_hz, f, fs, resolution_hz):
    """The mains family's lines up to min(0.45 fs, 1 kHz) that are not on a forcing harmonic k f."""
    top = _top(fs)
    lines = [mains_hz * m for m in range(1, int(top / mains_hz) + 1)]
    harmonics = [k * f for k in range(1, int(top / f + 1e-9) + 1)]
    return _distinct(lines, harmonics, resolution_hz)


def _projection_coefficients(HtH, HtD, H, D):
    """Least-squares coefficients of the columns D on the columns H, from the normal
    equations (H^T H) c = H^T D, whose blocks the Gram matrix holds already (sinusoids at
    distinct harmonics and the mean are well conditioned); ``np.linalg.lstsq`` on H itself
    where they are not (condition number above 1e8)."""
    w = np.linalg.eigvalsh(HtH)
    if w[0] > 1e-8 * w[-1]:
        return np.linalg.solve(HtH, HtD)
    coef, *_ = np.linalg.lstsq(H, D, rcond=None)
    return coef


def offset_and_drift_columns(time_s) -> list:
    """A constant and the Legendre polynomials of degree 1..DRIFT_DEGREE over the samples'
    span (none of degree >= 1 for a record of at most 40 (DRIFT_DEGREE + 1) samples): the
    sensors' zero and slow drift, for the noise model's fit and the output error's blind spot."""
    t = np.asarray(time_s, dtype=float)
    degree = DRIFT_DEGREE if t.size > 40 * (DRIFT_DEGREE + 1) else 0
    x = 2.0 * (t - t[0]) / max(t[-1] - t[0], 1e-300) - 1.0
    return [np.ones(t.size)] + [np.polynomial.legendre.Legendre.basis(k)(x) for k in range(1, degree + 1)]


class Basis:
    """Every column a record of these times may need, and its Gram matrix, built once.

    Groups: ``mean``, ``drift``, ``harmonics`` (k f), ``sub2``/``sub3`` (j f / n, j not a
    multiple of n, up to 10 f, off the mains lines of either family), ``mains50``,
    ``mains60``.  A fit on any union of groups solves the normal equations of that subset
    (sinusoids more than one resolution 1/T apart are well conditioned)."""

    def __init__(self, time_s, frequency_hz, sample_rate_hz):
        t = np.asarray(time_s, dtype=float)
        f, fs = float(frequency_hz), float(sample_rate_hz)
        self.t, self.f, self.fs = t, f, fs
        self.resolution_hz = 1.0 / max(t[-1] - t[0], 1e-9)
        top = _top(fs)
        harmonics = [k * f for k in range(1, int(top / f + 1e-9) + 1)]
        mains = {int(h): mains_lines(h, f, fs, self.resolution_hz) for h in MAINS_CANDIDATES_HZ}
        all_mains = mains[50] + mains[60]
        groups = {"harmonics": harmonics}
        for n in SUBHARMONIC_DENOMINATORS:
            # a family is resolved only when the record holds at least 10 of its periods (a
            # shorter one confounds f / n with the drift)
            lines = [j * f / n for j in range(1, SUBHARMONIC_MAX_ORDER * n + 1) if j % n and j * f / n < top]
            resolved = (t[-1] - t[0]) * f / n >= 10.0
            groups[f"sub{n}"] = _distinct(lines, all_mains, self.resolution_hz) if resolved else []
        groups["mains50"], groups["mains60"] = mains[50], mains[60]
        self.lines = groups
        cols = offset_and_drift_columns(t)
        degree = len(cols) - 1
        self.index = {"mean": [0], "drift": list(range(1, degree + 1))}
        for name, freqs in groups.items():
            start = len(cols)
            for fr in freqs:
                w = 2.0 * math.pi * fr
                cols += [np.cos(w * t), np.sin(w * t)]
            self.index[name] = list(range(start, len(cols)))
        A = np.column_stack(cols)
        G = A.T @ A
        if degree:
            # the drift columns are made orthogonal to the mean and the harmonics, so that a fit
            # with or without them gives the harmonics the same meaning (a short record's low
            # harmonics and a cubic are nearly collinear)
            h, d = [0] + self.index["harmonics"], list(range(1, degree + 1))
            H = A[:, h]
            D0 = A[:, 1:degree + 1].copy()  # (a slice is a view: A is overwritten below)
            coef = _projection_coefficients(G[np.ix_(h, h)], G[np.ix_(h, d)], H, D0)
            D = D0 - H @ coef
            # a drift shape the harmonics hold to 90 % of its variance cannot be told from the
            # response: no drift column there
            keep = np.sum(D * D, axis=0) > 0.1 * np.sum(D0 * D0, axis=0)
            D[:, ~keep] = 0.0
            A[:, 1:degree + 1] = D
            GD = A.T @ D  # the drift rows and columns of the Gram matrix, with the new columns
            G[:, 1:degree + 1] = GD
            G[1:degree + 1, :] = GD.T
            # the fit's drift coefficients d are those of the raw polynomials too (A d_orth =
            # H (h - C d) + D0 d): the whole drift is D0 d, its harmonic-shared part included
            self.D0 = np.where(keep, D0, 0.0)
        else:
            self.D0 = np.zeros((t.size, 0))
        self.A = A
        self.G = G

    def _projections(self, y):
        key = id(y)
        if getattr(self, "_y_key", None) != key:
            self._y_key, self._y_ref, self._Aty = key, y, self.A.T @ y
        return self._Aty

    def fit(self, y, groups):
        """(coefficients by group, residual sigma (dof-corrected), columns used) for ``groups``."""
        idx = [i for g in groups for i in self.index[g] if self.G[i, i] > 0]
        G = self.G[np.ix_(idx, idx)]
        b = self._projections(y)[idx]
        ridge = 1e-10 * np.trace(G) / max(len(idx), 1)
        x = np.linalg.solve(G + ridge * np.eye(len(idx)), b)
        ssr = max(float(y @ y - 2.0 * x @ b + x @ G @ x), 0.0)
        dof = max(y.size - len(idx), 1)
        full = np.zeros(self.A.shape[1])
        full[idx] = x
        out = {g: full[self.index[g][0]:self.index[g][-1] + 1] if self.index[g] else np.zeros(0) for g in groups}
        return out, math.sqrt(ssr / dof), idx

    def component(self, coefficients, group):
        cols = self.index[group]
        if not cols:
            return np.zeros(self.t.size)
        return self.A[:, cols[0]:cols[-1] + 1] @ coefficients[group]

    def significant_lines(self, y, group, others):
        """Amplitudes of ``group``'s lines and the 5-sigma threshold, fitted with ``others``."""
        coef, sigma, _ = self.fit(y, list(others) + [group])
        c = coef[group]
        amp = np.hypot(c[0::2], c[1::2])
        return amp, LINE_SIGMAS * sigma * math.sqrt(2.0 / y.size)


def detect_mains(bases_and_signals) -> float | None:
    """50 or 60 Hz (or None) from several records [(Basis, y)]: the family with the most
    lines above the 5-sigma threshold (the first six of each family, off the forcing
    harmonics), summed over the records."""
    best, best_score = None, 0
    for mains_hz in MAINS_CANDIDATES_HZ:
        g = f"mains{int(mains_hz)}"
        score = 0
        for basis, y in bases_and_signals:
            if not basis.lines[g]:
                continue
            amp, thr = basis.significant_lines(y, g, ["mean", "drift", "harmonics"])
            score += int(np.sum(amp[:6] > thr))
        if score > best_score:
            best, best_score = mains_hz, score
    return best


def decompose(basis: Basis, y, mains_hz: float | None) -> Decomposition:
    """Split a record into model (harmonics + significant sub-harmonics), mains, drift and
    broadband parts (one joint least-squares fit; see the module)."""
    v = np.asarray(y, dtype=float)
    mains = [f"mains{int(mains_hz)}"] if mains_hz and basis.lines[f"mains{int(mains_hz)}"] else []
    fixed = ["mean", "drift", "harmonics"] + mains
    found = []
    for n in SUBHARMONIC_DENOMINATORS:
        g = f"sub{n}"
        if not basis.lines[g] or abs(basis.lines[g][0] - basis.f / n) > 1e-9:
            continue
        amp, thr = basis.significant_lines(v, g, fixed)
        if amp[0] > thr:  # the family's first line, f / n, is there
            found.append(n)
    groups = fixed + [f"sub{n}" for n in found]
    if sum(len(basis.index[g]) for g in groups) >= v.size // 2:  # a short record: harmonics only
        groups = ["mean", "harmonics"]
        found, mains = [], []
    coef, sigma, _ = basis.fit(v, groups)
    model = basis.component(coef, "mean") + basis.component(coef, "harmonics")
    for n in found:
        model = model + basis.component(coef, f"sub{n}")
    mains_part = basis.component(coef, mains[0]) if mains else np.zeros(v.size)
    # the whole drift, the part the low harmonics share included: the joint least-squares fit
    # estimates it without bias (the drift's own columns are orthogonalised only so that the
    # harmonics' coefficients stay those of the response)
    drift = basis.D0 @ coef["drift"] if "drift" in groups and basis.D0.shape[1] else np.zeros(v.size)
    model = model - (drift - (basis.component(coef, "drift") if "drift" in groups else 0.0))
    ac = float(np.var(v)) or 1.0
    broadband = v - model - mains_part - drift
    shares = {"model": float(np.var(model)) / ac, "mains": float(np.var(mains_part)) / ac,
              "drift": float(np.var(drift)) / ac, "broadband": float(np.var(broadband)) / ac}
    lines = tuple(basis.lines[mains[0]]) if mains else ()
    amplitudes = {}
    if mains:
        c = coef[mains[0]]
        amplitudes = {float(x): float(a) for x, a in zip(lines, np.hypot(c[0::2], c[1::2]))}
    return Decomposition(basis.f, model, mains_part, drift, sigma, mains_hz if mains else None, lines,
                         tuple(found), shares, amplitudes)
