"""Periodic (multi-harmonic) representation of measured signals.

A steady-state response to excitation at f (the shaker's harmonics included) is periodic
at f.  Each measured signal is represented by the joint least-squares fit of its mean and
harmonics k f, k = 1..K (:func:`qzs_drake.analyses.harmonics.harmonic_fit`), as complex
coefficients c_k:

    y(t) ~= mean + Re sum_k c_k exp(i k w t),   w = 2 pi f,  t absolute (the record's time)

which can be differentiated, integrated and time-shifted exactly:

    d^n/dt^n  ->  c_k (i k w)^n   (n < 0 integrates; the mean only survives n = 0)
    y(t + tau) ->  c_k exp(i k w tau)

What is not periodic at f (sensor noise, a transient tail, unforced content) is the fit's
residual; its RMS, corrected for the 2K + 1 fitted coefficients, is the noise estimate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.harmonics import harmonic_fit

MAX_ORDER = 25
MAX_HARMONIC_HZ = 400.0


def n_harmonics(frequency_hz: float, sample_rate_hz: float, max_order: int = MAX_ORDER,
                max_frequency_hz: float = MAX_HARMONIC_HZ) -> int:
    """K: harmonics up to min(max_frequency_hz, 0.45 fs) and at most ``max_order`` (>= 1)."""
    top = min(max_frequency_hz, 0.45 * sample_rate_hz)
    return max(1, min(int(max_order), int(math.floor(top / frequency_hz + 1e-9))))


@dataclass(frozen=True)
class Periodic:
    """``mean + Re sum_k coefficients[k-1] exp(i k 2 pi f t)``; ``noise_rms`` in the unit of y."""

    frequency_hz: float
    coefficients: np.ndarray  # complex, k = 1..K
    mean: float = 0.0
    noise_rms: float = 0.0
    n_samples: int = 0  # samples the fit was made on (0: not a fit)

    @property
    def orders(self) -> np.ndarray:
        return np.arange(1, self.coefficients.size + 1)

    @property
    def omega(self) -> float:
        return 2.0 * math.pi * self.frequency_hz

    def __call__(self, t, derivative: int = 0) -> np.ndarray:
        """Value (derivative > 0: derivative; < 0: zero-mean integral of that order) at t."""
        t = np.asarray(t, dtype=float)
        kw = self.orders * self.omega
        c = self.coefficients * (1j * kw) ** derivative
        phase = np.exp(1j * np.multiply.outer(t, kw))
        out = np.real(phase @ c)
        return out + self.mean if derivative == 0 else out

    def _like(self, coefficients, mean) -> "Periodic":
        return Periodic(self.frequency_hz, coefficients, mean, self.noise_rms, self.n_samples)

    def shifted(self, tau_s: float) -> "Periodic":
        """The series of y(t + tau_s)."""
        return self._like(self.coefficients * np.exp(1j * self.orders * self.omega * tau_s), self.mean)

    def derivative(self, n: int) -> "Periodic":
        """The series of the n-th derivative (n < 0: zero-mean integral)."""
        kw = self.orders * self.omega
        return self._like(self.coefficients * (1j * kw) ** n, self.mean if n == 0 else 0.0)

    def without_mean(self) -> "Periodic":
        return self._like(self.coefficients, 0.0)

    @property
    def coefficient_noise(self) -> float:
        """Standard deviation of each fitted coefficient's real (or imaginary) part: noise sqrt(2/N)."""
        return self.noise_rms * math.sqrt(2.0 / self.n_samples) if self.n_samples else 0.0

    def significant(self, n_sigma: float = 3.0) -> "Periodic":
        """A copy with the harmonics k >= 2 that are not above ``n_sigma`` x noise set to zero.

        Under noise alone |c_k| is Rayleigh with scale sigma_c = noise sqrt(2/N); it exceeds
        3 sigma_c with probability exp(-4.5) = 1.1 %.  Differentiating twice multiplies
        each harmonic by (k w)^2, so dropping those that are only noise matters for
        displacement records.
        """
        keep = np.abs(self.coefficients) > n_sigma * self.coefficient_noise
        keep[0] = True
        return self._like(np.where(keep, self.coefficients, 0.0), self.mean)

    def __sub__(self, other: "Periodic") -> "Periodic":
        c = np.zeros(max(self.coefficients.size, other.coefficients.size), dtype=complex)
        c[: self.coefficients.size] += self.coefficients
        c[: other.coefficients.size] -= other.coefficients
        return Periodic(self.frequency_hz, c, self.mean - other.mean,
                        math.hypot(self.noise_rms, other.noise_rms), min(self.n_samples, other.n_samples))

    def first_harmonic_amplitude(self) -> float:
        return float(abs(self.coefficients[0]))

    def ac_rms(self) -> float:
        """RMS of the periodic part (Parseval)."""
        return float(math.sqrt(0.5 * np.sum(np.abs(self.coefficients) ** 2)))


def fit_periodic(time_s, y, frequency_hz: float, n: int) -> Periodic:
    """Least-squares fit of mean + harmonics 1..n of ``frequency_hz`` over the whole record."""
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(y, dtype=float)
    fit = harmonic_fit(t, v, frequency_hz, orders=tuple(range(1, n + 1)))
    coeffs = fit.amplitudes * np.exp(1j * fit.phases_rad)
    dof = max(t.size - (2 * n + 1), 1)
    noise = fit.residual_rms * math.sqrt(t.size / dof)
    return Periodic(float(frequency_hz), coeffs, fit.mean, float(noise), int(t.size))


def uniform_times(time_s, sample_rate_hz: float):
    """(t0, dt): the uniform grid t0 + k dt closest (least squares) to the record's times."""
    t = np.asarray(time_s, dtype=float)
    dt = 1.0 / sample_rate_hz
    t0 = float(np.mean(t - dt * np.arange(t.size)))
    return t0, dt
