"""Road inputs for a quarter car: ISO 8608 random roads, the seed's bump, harmonic, band-limited.

Every profile here is a pure function of time for a wheel travelling at a constant speed:
``profile.displacement_m(t_s)`` and ``profile.velocity_m_s(t_s)`` (numpy in, numpy out),
plus ``profile.sample(dt_s)`` -> (t, z, zdot) for building a Drake source.

ISO 8608 (seed 001 Sec. 4, corrected in ../shared/notes/seed-digest.md).  The displacement
PSD of a road of class X is

    Gd(n) = Gd(n0) (n / n0)^-w,    n0 = 0.1 cycles/m,  w = 2,

and the class value Gd(n0) is the class's *geometric mean* (ISO 8608 Table):
A 16, B 64, C 256, D 1024, E 4096, F 16384, G 65536, H 262144  (x 1e-6 m^3).
The class *boundaries* are a factor 2 either side (A/B 32, B/C 128, ... G/H 131072);
seed 001 Eq. 25's 2^k with integer k = 3..9 are those boundaries, not the class values.
ISO leaves A's lower and H's upper boundary open; here they follow the same factor 2.

Generator (sum of harmonics with seeded random phases, ISO 8608 Annex / seed 001 Eq. 25
in its corrected form):

    z(x) = sum_i sqrt(2 Gd(n_i) dn) cos(2 pi n_i x + phi_i),   n_i = i dn,  dn = 1/L,

over n_min <= n_i <= n_max (default ISO 8608's classification range 0.011 - 2.83
cycles/m).  A wheel at speed V sees z(V t): temporal frequency f = V n.

Band-limited road: the same ISO spectrum kept only between two *temporal* frequencies
at the given speed, e.g. seed 001's "road profile with predominant harmonic content
between approximately 1 and 3.5 Hz" (Sec. 6, Figs. 30-32).

Bump (seed 001 Sec. 6): a cubic step up over 0.1 s, flat 0.1 s, a cubic step down over
0.1 s.  "Cubic step" is MSC Adams' STEP function, h(tau) = 3 tau^2 - 2 tau^3 with zero
slope at both ends.  The amplitude is a parameter.

SI units throughout (m, s, cycles/m, m^3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

ISO8608_N0_CYCLES_PER_M = 0.1  # reference spatial frequency n0
ISO8608_WAVINESS = 2.0  # w
ISO8608_N_RANGE_CYCLES_PER_M = (0.011, 2.83)  # ISO 8608 classification range
# Geometric-mean class values Gd(n0), in 1e-6 m^3 (ISO 8608; seed digest).
ISO8608_CLASS_GD0_1E6_M3 = {"A": 16.0, "B": 64.0, "C": 256.0, "D": 1024.0, "E": 4096.0,
                            "F": 16384.0, "G": 65536.0, "H": 262144.0}
ISO8608_CLASSES = tuple(ISO8608_CLASS_GD0_1E6_M3)
GD0_LEVELS = ("mean", "lower", "upper")


class RoadError(ValueError):
    """A road parameter that cannot be used; the message names it."""


def iso8608_gd0_m3(road_class: str, level: str = "mean") -> float:
    """Gd(n0) (m^3) of an ISO 8608 class: its geometric mean (default) or a boundary.

    ``level``: "mean", "lower" (boundary with the better class) or "upper" (with the worse).
    """
    key = str(road_class).strip().upper()
    if key not in ISO8608_CLASS_GD0_1E6_M3:
        raise RoadError(f"road_class: unknown ISO 8608 class {road_class!r}; known classes are "
                        f"{', '.join(ISO8608_CLASSES)}")
    if level not in GD0_LEVELS:
        raise RoadError(f"level: must be one of {GD0_LEVELS}, got {level!r}")
    mean = ISO8608_CLASS_GD0_1E6_M3[key] * 1e-6
    return {"mean": mean, "lower": mean / 2.0, "upper": mean * 2.0}[level]


def iso8608_psd_m3(n_cycles_per_m, gd0_m3: float, waviness: float = ISO8608_WAVINESS):
    """Gd(n) = Gd(n0) (n/n0)^-w  (m^3, i.e. m^2 per cycle/m)."""
    n = np.asarray(n_cycles_per_m, dtype=float)
    return gd0_m3 * (n / ISO8608_N0_CYCLES_PER_M) ** (-waviness)


def iso8608_class_of(gd0_m3: float) -> str:
    """The ISO 8608 class whose boundaries contain Gd(n0) (m^3)."""
    for key in ISO8608_CLASSES:
        if gd0_m3 < iso8608_gd0_m3(key, "upper"):
            return key
    return ISO8608_CLASSES[-1]


def _positive(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise RoadError(f"{name}: must be a finite number > 0, got {value!r}")
    return float(value)


def _nonnegative(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
        raise RoadError(f"{name}: must be a finite number >= 0, got {value!r}")
    return float(value)


class RoadProfile:
    """Base: a road seen by the wheel as a function of time."""

    duration_s: float = 0.0
    name: str = "road"

    def displacement_m(self, t_s):
        raise NotImplementedError

    def velocity_m_s(self, t_s):
        raise NotImplementedError

    def max_frequency_hz(self) -> float:
        """Highest temporal frequency present (sets the sampling of a Drake source)."""
        raise NotImplementedError

    def sample(self, dt_s: float | None = None, duration_s: float | None = None):
        """(t, z, zdot) on a uniform grid; default dt resolves max_frequency_hz 20 times."""
        T = self.duration_s if duration_s is None else _positive("duration_s", duration_s)
        if dt_s is None:
            dt_s = 1.0 / (20.0 * max(self.max_frequency_hz(), 1e-3))
        dt_s = _positive("dt_s", dt_s)
        n = int(math.ceil(T / dt_s)) + 1
        t = np.linspace(0.0, (n - 1) * dt_s, n)
        return t, self.displacement_m(t), self.velocity_m_s(t)


@dataclass(frozen=True, eq=False)
class HarmonicSpectrumRoad(RoadProfile):
    """A road made of harmonics z(x) = sum A_i cos(2 pi n_i x + phi_i), driven at speed V."""

    spatial_frequencies_cycles_per_m: np.ndarray
    amplitudes_m: np.ndarray
    phases_rad: np.ndarray
    speed_m_s: float
    duration_s: float
    name: str = "road"
    fade_in_s: float = 0.0  # cubic fade-in of the time history (not of spatial_profile_m)

    def _raw(self, t_s, derivative: int):
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        x = self.speed_m_s * t
        out = np.zeros_like(x)
        w = 2.0 * np.pi * self.spatial_frequencies_cycles_per_m
        chunk = max(1, 2_000_000 // max(len(w), 1))
        for k in range(0, len(x), chunk):
            arg = np.outer(x[k:k + chunk], w) + self.phases_rad
            if derivative == 0:
                out[k:k + chunk] = np.cos(arg) @ self.amplitudes_m
            else:  # d/dt = V d/dx
                out[k:k + chunk] = -self.speed_m_s * (np.sin(arg) @ (self.amplitudes_m * w))
        return out if np.ndim(t_s) else float(out[0])

    def _fade(self, t_s):
        """(w, w') of the fade-in window w = 3 tau^2 - 2 tau^3, tau = t / fade_in_s."""
        if self.fade_in_s <= 0.0:
            return 1.0, 0.0
        tau = np.asarray(t_s, dtype=float) / self.fade_in_s
        return _smoothstep(tau), _smoothstep_rate(tau) / self.fade_in_s

    def displacement_m(self, t_s):
        """z_r(t) = w(t) z(V t) (m): the profile, faded in over ``fade_in_s``."""
        w, _ = self._fade(t_s)
        return w * self._raw(t_s, 0)

    def velocity_m_s(self, t_s):
        """z_r'(t) = w z' + w' z (m/s)."""
        w, wd = self._fade(t_s)
        return w * self._raw(t_s, 1) + wd * self._raw(t_s, 0)

    def max_frequency_hz(self) -> float:
        return float(self.speed_m_s * np.max(self.spatial_frequencies_cycles_per_m))

    def spatial_profile_m(self, x_m):
        """z(x) (m) along the road."""
        return self._raw(np.asarray(x_m, dtype=float) / self.speed_m_s, 0)

    @property
    def rms_m(self) -> float:
        return float(np.sqrt(0.5 * np.sum(self.amplitudes_m ** 2)))


def iso8608_road(road_class: str = "E", speed_m_s: float = 15.0, length_m: float = 250.0, *,
                 seed: int = 0, level: str = "mean", n_min_cycles_per_m: float = ISO8608_N_RANGE_CYCLES_PER_M[0],
                 n_max_cycles_per_m: float = ISO8608_N_RANGE_CYCLES_PER_M[1],
                 f_min_hz: float | None = None, f_max_hz: float | None = None,
                 fade_in_s: float = 1.0, name: str | None = None) -> HarmonicSpectrumRoad:
    """An ISO 8608 random road of ``length_m`` driven at ``speed_m_s``, seeded random phases.

    ``f_min_hz`` / ``f_max_hz`` optionally keep only the harmonics whose temporal frequency
    V n lies in that band (see ``band_limited_road``).  Frequency resolution dn = 1/length.
    """
    gd0 = iso8608_gd0_m3(road_class, level)
    V = _positive("speed_m_s", speed_m_s)
    L = _positive("length_m", length_m)
    n_lo = _positive("n_min_cycles_per_m", n_min_cycles_per_m)
    n_hi = _positive("n_max_cycles_per_m", n_max_cycles_per_m)
    if f_min_hz is not None:
        n_lo = max(n_lo, _positive("f_min_hz", f_min_hz) / V)
    if f_max_hz is not None:
        n_hi = min(n_hi, _positive("f_max_hz", f_max_hz) / V)
    if n_hi <= n_lo:
        raise RoadError(f"empty band: n from {n_lo:.4g} to {n_hi:.4g} cycles/m "
                        f"(check f_min_hz/f_max_hz/n_min/n_max against speed_m_s = {V})")
    dn = 1.0 / L
    i = np.arange(max(1, math.ceil(n_lo / dn - 1e-9)), math.floor(n_hi / dn + 1e-9) + 1)
    if len(i) == 0:
        raise RoadError(f"length_m = {L}: no harmonic of spacing 1/length falls in "
                        f"[{n_lo:.4g}, {n_hi:.4g}] cycles/m; use a longer road")
    n = i * dn
    amplitudes = np.sqrt(2.0 * iso8608_psd_m3(n, gd0) * dn)
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, len(n))
    label = name or f"ISO 8608 class {str(road_class).upper()} at {V:g} m/s"
    return HarmonicSpectrumRoad(n, amplitudes, phases, V, L / V, label, _nonnegative("fade_in_s", fade_in_s))


def band_limited_road(f_min_hz: float = 1.0, f_max_hz: float = 3.5, road_class: str = "E",
                      speed_m_s: float = 15.0, length_m: float = 250.0, *, seed: int = 0,
                      level: str = "mean", fade_in_s: float = 1.0) -> HarmonicSpectrumRoad:
    """An ISO 8608 spectrum kept only between ``f_min_hz`` and ``f_max_hz`` at ``speed_m_s``.

    Default: seed 001's 1-3.5 Hz road (Sec. 6), here with class E's spectrum inside the band.
    """
    if _positive("f_max_hz", f_max_hz) <= _positive("f_min_hz", f_min_hz):
        raise RoadError(f"f_max_hz ({f_max_hz}) must exceed f_min_hz ({f_min_hz})")
    return iso8608_road(road_class, speed_m_s, length_m, seed=seed, level=level,
                        n_min_cycles_per_m=1e-9, n_max_cycles_per_m=1e9,
                        f_min_hz=f_min_hz, f_max_hz=f_max_hz, fade_in_s=fade_in_s,
                        name=f"{f_min_hz:g}-{f_max_hz:g} Hz band of ISO class {str(road_class).upper()} "
                             f"at {speed_m_s:g} m/s")


def _smoothstep(tau):
    """MSC Adams STEP with unit rise: 3 tau^2 - 2 tau^3 on [0, 1], 0 before, 1 after."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau * tau * (3.0 - 2.0 * tau)


def _smoothstep_rate(tau):
    inside = (tau > 0.0) & (tau < 1.0)
    return np.where(inside, 6.0 * tau * (1.0 - tau), 0.0)


@dataclass(frozen=True)
class BumpRoad(RoadProfile):
    """Seed 001's bump: cubic step up (rise_s), flat (flat_s), cubic step down (fall_s).

    Starts at ``start_s``; ``duration_s`` is the total record length.
    """

    amplitude_m: float = 0.05
    start_s: float = 0.5
    rise_s: float = 0.1
    flat_s: float = 0.1
    fall_s: float = 0.1
    duration_s: float = 10.0
    name: str = "bump"

    def __post_init__(self):
        if not (isinstance(self.amplitude_m, (int, float)) and math.isfinite(self.amplitude_m)):
            raise RoadError(f"amplitude_m: must be a finite number, got {self.amplitude_m!r}")
        _nonnegative("start_s", self.start_s)
        _positive("rise_s", self.rise_s)
        _nonnegative("flat_s", self.flat_s)
        _positive("fall_s", self.fall_s)
        _positive("duration_s", self.duration_s)

    @property
    def end_s(self) -> float:
        return self.start_s + self.rise_s + self.flat_s + self.fall_s

    def _phases(self, t):
        t = np.asarray(t, dtype=float)
        up = (t - self.start_s) / self.rise_s
        down = (t - self.start_s - self.rise_s - self.flat_s) / self.fall_s
        return up, down

    def displacement_m(self, t_s):
        up, down = self._phases(t_s)
        z = self.amplitude_m * (_smoothstep(up) - _smoothstep(down))
        return z if np.ndim(t_s) else float(z)

    def velocity_m_s(self, t_s):
        up, down = self._phases(t_s)
        v = self.amplitude_m * (_smoothstep_rate(up) / self.rise_s - _smoothstep_rate(down) / self.fall_s)
        return v if np.ndim(t_s) else float(v)

    def max_frequency_hz(self) -> float:
        return 10.0 / min(self.rise_s, self.fall_s)

    def knots(self):
        """(breaks, z, zdot) at the ends of each piece: the bump is exactly piecewise cubic,
        so cubic Hermite interpolation of these knots reproduces it exactly."""
        t = [0.0, self.start_s, self.start_s + self.rise_s, self.start_s + self.rise_s + self.flat_s,
             self.end_s, max(self.duration_s, self.end_s + 1e-3)]
        t = np.array(sorted(set(t)))
        return t, np.asarray(self.displacement_m(t)), np.zeros_like(t)


@dataclass(frozen=True)
class HarmonicRoad(RoadProfile):
    """z(t) = amplitude sin(2 pi f t + phase)."""

    amplitude_m: float = 0.005
    frequency_hz: float = 1.0
    phase_rad: float = 0.0
    duration_s: float = 10.0
    name: str = "harmonic"

    def __post_init__(self):
        _nonnegative("amplitude_m", self.amplitude_m)
        _positive("frequency_hz", self.frequency_hz)
        _positive("duration_s", self.duration_s)

    def displacement_m(self, t_s):
        w = 2.0 * np.pi * self.frequency_hz
        return self.amplitude_m * np.sin(w * np.asarray(t_s, dtype=float) + self.phase_rad)

    def velocity_m_s(self, t_s):
        w = 2.0 * np.pi * self.frequency_hz
        return self.amplitude_m * w * np.cos(w * np.asarray(t_s, dtype=float) + self.phase_rad)

    def max_frequency_hz(self) -> float:
        return self.frequency_hz


def periodogram_psd(z_m, dx_m: float, segment_length_m: float | None = None):
    """One-sided PSD of a spatial profile by Welch's method: (n cycles/m, Gd m^3).

    An independent check of a generated road against its class (no knowledge of how it
    was generated): Hann windows, 50 % overlap.
    """
    from scipy.signal import welch

    z = np.asarray(z_m, dtype=float)
    nper = len(z) if segment_length_m is None else int(segment_length_m / dx_m)
    n, G = welch(z - z.mean(), fs=1.0 / dx_m, window="hann", nperseg=min(nper, len(z)), detrend=False)
    return n, G
