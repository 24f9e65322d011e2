"""Real Fourier basis of the alternating frequency-time (AFT) scheme (Krack & Gross 2019, Ch. 2-3).

A periodic signal of base period 2 pi in the phase tau = omega_b t is held as its real
Fourier coefficients up to harmonic H, ordered

    c = [a_0, a_1, b_1, a_2, b_2, ..., a_H, b_H],   q(tau) = a_0 + sum_k a_k cos k tau + b_k sin k tau.

``FourierBasis`` holds the synthesis matrix E (q_j = E c at tau_j = 2 pi j / N), the
analysis matrix E+ (c = E+ q, exact for band-limited samples with N > 2 H), and the
derivative matrix Nabla in tau (dq/dtau = E Nabla c).  A polynomial force of degree p is
alias-free when N >= (p + 1) H + 1 (Krack & Gross, Sec. 3.3).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np


@dataclass(frozen=True)
class FourierBasis:
    """Harmonics 0..``n_harmonics`` of the base frequency, ``n_samples`` AFT samples per period."""

    n_harmonics: int
    n_samples: int

    def __post_init__(self):
        if isinstance(self.n_harmonics, bool) or not isinstance(self.n_harmonics, (int, np.integer)) \
                or self.n_harmonics < 1:
            raise ValueError(f"n_harmonics: must be an integer >= 1, got {self.n_harmonics!r}")
        if not isinstance(self.n_samples, (int, np.integer)) or self.n_samples < 2 * self.n_harmonics + 1:
            raise ValueError(f"n_samples: must be an integer >= 2 H + 1 = {2 * self.n_harmonics + 1}, "
                             f"got {self.n_samples!r}")

    @property
    def size(self) -> int:
        """Number of real coefficients, 2 H + 1."""
        return 2 * self.n_harmonics + 1

    @cached_property
    def tau(self) -> np.ndarray:
        return 2.0 * np.pi * np.arange(self.n_samples) / self.n_samples

    def synthesis(self, tau) -> np.ndarray:
        """E at the phases ``tau`` (rad): shape (len(tau), 2 H + 1)."""
        tau = np.asarray(tau, dtype=float)
        k = np.arange(1, self.n_harmonics + 1)
        E = np.empty((tau.size, self.size))
        E[:, 0] = 1.0
        E[:, 1::2] = np.cos(np.outer(tau, k))
        E[:, 2::2] = np.sin(np.outer(tau, k))
        return E

    @cached_property
    def E(self) -> np.ndarray:
        return self.synthesis(self.tau)

    def uniform_synthesis(self, n_points: int, half_steps: bool = False) -> np.ndarray:
        """E at tau_j = 2 pi j / n_points, j = 0..n_points - 1 (``half_steps``: j = 0..n_points,
        the closed grid); cached for the process (read-only): the Floquet and peak-to-peak grids are
        the same for every problem with this H."""
        return _uniform_synthesis(self.n_harmonics, int(n_points), bool(half_steps))

    @cached_property
    def E_plus(self) -> np.ndarray:
        """Analysis matrix (2 H + 1, N): the discrete Fourier transform in real form."""
        Ep = self.E.T * (2.0 / self.n_samples)
        Ep[0] *= 0.5
        return Ep

    @cached_property
    def nabla(self) -> np.ndarray:
        """d/dtau on the coefficients: a_k' = k b_k, b_k' = -k a_k."""
        D = np.zeros((self.size, self.size))
        for k in range(1, self.n_harmonics + 1):
            D[2 * k - 1, 2 * k] = k
            D[2 * k, 2 * k - 1] = -k
        return D

    @cached_property
    def E_nabla(self) -> np.ndarray:
        return self.E @ self.nabla

    @cached_property
    def harmonic_of_index(self) -> np.ndarray:
        """The harmonic number k of each coefficient index (0, 1, 1, 2, 2, ...)."""
        return np.concatenate([[0], np.repeat(np.arange(1, self.n_harmonics + 1), 2)])

    def amplitudes(self, c) -> np.ndarray:
        """Peak amplitude of harmonics 0..H (harmonic 0: |a_0|) of coefficients ``c`` (..., 2H+1)."""
        c = np.asarray(c)
        return np.concatenate([np.abs(c[..., :1]), np.hypot(c[..., 1::2], c[..., 2::2])], axis=-1)


@lru_cache(maxsize=64)
def basis(n_harmonics: int, n_samples: int) -> FourierBasis:
    """A shared FourierBasis (its matrices are computed once per process and never changed)."""
    return FourierBasis(int(n_harmonics), int(n_samples))


@lru_cache(maxsize=64)
def _uniform_synthesis(n_harmonics: int, n_points: int, closed: bool) -> np.ndarray:
    j = np.arange(n_points + 1 if closed else n_points)
    E = FourierBasis(n_harmonics, max(2 * n_harmonics + 1, 3)).synthesis(2.0 * np.pi * j / n_points)
    E.flags.writeable = False
    return E


def embed(c: np.ndarray, factor: int, n_harmonics: int) -> np.ndarray:
    """Coefficients of the same signal in the basis of base frequency omega / ``factor``:
    harmonic k becomes harmonic factor k.  ``c``: (2 H + 1, ...) -> (2 n_harmonics + 1, ...)."""
    c = np.asarray(c)
    H = (c.shape[0] - 1) // 2
    out = np.zeros((2 * n_harmonics + 1,) + c.shape[1:])
    out[0] = c[0]
    for k in range(1, min(H, n_harmonics // factor) + 1):
        out[2 * factor * k - 1] = c[2 * k - 1]
        out[2 * factor * k] = c[2 * k]
    return out


def resample(c: np.ndarray, n_harmonics: int) -> np.ndarray:
    """Coefficients truncated or zero-padded to ``n_harmonics`` (same base frequency)."""
    return embed(c, 1, n_harmonics)
