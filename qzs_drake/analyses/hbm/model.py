"""What a harmonic-balance model provides: forces on sampled states, vectorised, with partials.

A model is a base-excited mechanical system with ``n_dof`` coordinates q (m), mass matrix
M (kg) and

    M q'' = F(q, q', x_b, v_b),        x_b = A sin(omega t), v_b = A omega cos(omega t)

(``x_b``, ``v_b``: the excitation's displacement (m) and velocity (m/s): the base of the
isolator, the wheel hub or the road).  ``forces`` evaluates F and its partial
derivatives at N sampled states at once (numpy, no Python loop over samples), from the
physics layer's force laws, so the harmonic balance, its Jacobians and the Floquet
analysis all use one source of physics truth.

Signals.  ``input_signal`` and ``output_signal`` say which signals form the
transmissibility (e.g. base acceleration -> mass acceleration): a :class:`Signal` is a
coordinate (``source="dof"``, ``index``) or the excitation (``source="excitation"``),
differentiated ``derivative`` times in time (0 displacement, 2 acceleration).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class Signal:
    """A signal of the model: coordinate ``index`` (source "dof") or the excitation, differentiated
    ``derivative`` times (0: m, 1: m/s, 2: m/s^2).  ``name`` labels rows (e.g. "mass_acc_m_s2")."""

    source: str
    index: int = 0
    derivative: int = 0
    name: str = ""

    def __post_init__(self):
        if self.source not in ("dof", "excitation"):
            raise ValueError(f"Signal.source: 'dof' or 'excitation', got {self.source!r}")
        if self.derivative not in (0, 1, 2):
            raise ValueError(f"Signal.derivative: 0, 1 or 2, got {self.derivative!r}")


@dataclass
class ForceSamples:
    """F and its partials at N samples: ``force`` (N, n) in N; ``d_q`` (N, n, n) in N/m
    (d F_i / d q_j); ``d_qdot`` (N, n, n) in N s/m; ``d_xb`` (N, n) in N/m; ``d_vb`` (N, n) in N s/m."""

    force: np.ndarray
    d_q: np.ndarray
    d_qdot: np.ndarray
    d_xb: np.ndarray
    d_vb: np.ndarray


@dataclass
class OrbitCheck:
    """What a model says about a whole orbit: ``warnings`` (text, e.g. outside the valid range) and
    ``fallback`` (True: harmonic balance is the wrong tool here, use the time domain; the reason is
    in ``warnings``); ``converges_in_h`` (False: the force law is too stiff or non-smooth on this
    orbit -- a seat contact, lift-off -- for the Fourier series to converge in H, whatever one
    H-step says)."""

    warnings: list = field(default_factory=list)
    fallback: bool = False
    converges_in_h: bool = True


class HarmonicModel(Protocol):
    """The protocol every harmonic-balance model implements (see the module docstring)."""

    name: str
    n_dof: int
    mass_matrix: np.ndarray  # (n, n), kg
    input_signal: Signal
    output_signal: Signal

    def forces(self, q, qdot, xb, vb) -> ForceSamples:
        """F and partials at the samples: q, qdot (N, n); xb, vb (N,)."""

    def static_state(self) -> np.ndarray:
        """q (m) at rest under gravity with the excitation at 0 (the sweep's starting point)."""

    def check_orbit(self, q, qdot, xb, vb) -> OrbitCheck:
        """Warnings about the sampled orbit (valid range of the model, node snaps)."""

