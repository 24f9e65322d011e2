"""The Duffing oscillator as a harmonic-balance model, with its closed forms (for tests and docs).

    m q'' + c q' + k q + k3 q^3 = F0 sin(omega t)

written as a model of :mod:`qzs_drake.analyses.hbm.model` with the excitation signal
x_b = A sin(omega t) and F0 = ``force_amplitude_n`` (the force is F0 x_b / A).

Closed forms:

* single-harmonic balance (Nayfeh & Mook, *Nonlinear Oscillations*, 1979, Sec. 4.1):
  [(k - m omega^2 + 3/4 k3 a^2)^2 + (c omega)^2] a^2 = F0^2 -- exactly what HB with H = 1 solves;
* the exact backbone of the undamped free oscillator (c = 0, F0 = 0) of amplitude a
  (e.g. Kovacic & Brennan, *The Duffing Equation*, 2011, Ch. 2):
  omega(a) = pi sqrt(w0^2 + g a^2) / (2 K(k^2)),  k^2 = g a^2 / (2 (w0^2 + g a^2)),
  w0^2 = k/m, g = k3/m, K the complete elliptic integral of the first kind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import ellipk

from qzs_drake.analyses.hbm.model import ForceSamples, OrbitCheck, Signal


@dataclass
class DuffingModel:
    mass_kg: float = 1.0
    damping_n_s_per_m: float = 0.05
    stiffness_n_per_m: float = 1.0
    cubic_n_per_m3: float = 1.0
    force_amplitude_n: float = 0.1
    excitation_amplitude_m: float = 1.0  # the A of x_b that carries F0

    name: str = "duffing"
    n_dof: int = 1
    input_signal: Signal = Signal("excitation", 0, 0, "excitation")
    output_signal: Signal = Signal("dof", 0, 0, "q_m")

    @property
    def mass_matrix(self):
        return np.array([[self.mass_kg]])

    def forces(self, q, qdot, xb, vb) -> ForceSamples:
        x, v = q[:, 0], qdot[:, 0]
        g = self.force_amplitude_n / self.excitation_amplitude_m
        c, k, k3 = self.damping_n_s_per_m, self.stiffness_n_per_m, self.cubic_n_per_m3
        F = -c * v - k * x - k3 * x ** 3 + g * xb
        N = len(x)
        return ForceSamples(F[:, None], (-k - 3.0 * k3 * x * x)[:, None, None],
                            np.full((N, 1, 1), -c), np.full((N, 1), g), np.zeros((N, 1)))

    def static_state(self):
        return np.zeros(1)

    def check_orbit(self, q, qdot, xb, vb):
        return OrbitCheck()


def single_harmonic_amplitude_residual(a, omega, m, c, k, k3, F0):
    """[(k - m w^2 + 3/4 k3 a^2)^2 + (c w)^2] a^2 - F0^2 (Nayfeh & Mook 1979, Sec. 4.1)."""
    return ((k - m * omega ** 2 + 0.75 * k3 * a * a) ** 2 + (c * omega) ** 2) * a * a - F0 ** 2


def backbone_frequency_rad_s(amplitude_m, mass_kg, stiffness_n_per_m, cubic_n_per_m3):
    """Exact frequency (rad/s) of the free undamped Duffing oscillation of amplitude a (m)."""
    w02 = stiffness_n_per_m / mass_kg
    g = cubic_n_per_m3 / mass_kg
    a2 = np.asarray(amplitude_m, dtype=float) ** 2
    k2 = g * a2 / (2.0 * (w02 + g * a2))
    return math.pi * np.sqrt(w02 + g * a2) / (2.0 * ellipk(k2))
