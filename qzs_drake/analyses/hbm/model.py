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
coordinate (``source="dof"``, ``index``), an internal state (``source="internal"``, ``index``;
see below) or the excitation (``source="excitation"``), differentiated ``derivative`` times in
time (0 displacement, 2 acceleration).

Internal first-order states.  A model may also carry ``n_internal`` = s internal states z
(e.g. the Bouc-Wen hysteretic displacement, a Maxwell element's dashpot elongation; m) with
first-order equations of their own:

    M q'' = F(q, q', x_b, v_b, z),     z' = G(q, q', z, x_b, v_b).

Such a model provides, besides the above,

* ``n_internal: int`` -- s (a model without the attribute has s = 0: read it with
  :func:`internal_state_count`, i.e. ``getattr(model, "n_internal", 0)``);
* ``static_internal_state() -> (s,)`` -- z (m) at the static equilibrium (with ``static_state``);
* ``forces(q, qdot, xb, vb, z)`` -- called with the 5th argument z (N, s) when s > 0; its
  :class:`ForceSamples` then has ``d_z`` (N, n, s) in N/m (d F_i / d z_l);
* ``internal_rates(q, qdot, xb, vb, z) -> RateSamples`` -- G and its partials (:class:`RateSamples`).

A model with s = 0 is called exactly as before (4 arguments, no ``d_z``).  The harmonic balance
(:mod:`qzs_drake.analyses.hbm.harmonic_balance`) balances the z equations too, as the first-order
ODE system they are (Krack & Gross 2019, Ch. 2: omega_b Nabla Z = E+ G), and the Floquet
analysis (:mod:`qzs_drake.analyses.hbm.floquet`) runs on the state [q, q', z].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class Signal:
    """A signal of the model: coordinate ``index`` (source "dof"), internal state ``index`` (source
    "internal") or the excitation, differentiated
    ``derivative`` times (0: m, 1: m/s, 2: m/s^2).  ``name`` labels rows (e.g. "mass_acc_m_s2")."""

    source: str
    index: int = 0
    derivative: int = 0
    name: str = ""

    def __post_init__(self):
        if self.source not in ("dof", "excitation", "internal"):
            raise ValueError(f"Signal.source: 'dof', 'excitation' or 'internal', got {self.source!r}")
        if self.derivative not in (0, 1, 2):
            raise ValueError(f"Signal.derivative: 0, 1 or 2, got {self.derivative!r}")


@dataclass
class ForceSamples:
    """F and its partials at N samples: ``force`` (N, n) in N; ``d_q`` (N, n, n) in N/m
    (d F_i / d q_j); ``d_qdot`` (N, n, n) in N s/m; ``d_xb`` (N, n) in N/m; ``d_vb`` (N, n) in N s/m;
    ``d_z`` (N, n, s) in N/m (d F_i / d z_l; models with internal states only, else None)."""

    force: np.ndarray
    d_q: np.ndarray
    d_qdot: np.ndarray
    d_xb: np.ndarray
    d_vb: np.ndarray
    d_z: np.ndarray | None = None


@dataclass
class RateSamples:
    """G = z' of the internal states and its partials at N samples: ``rate`` (N, s) in m/s;
    ``d_q`` (N, s, n) in 1/s (d G_l / d q_j); ``d_qdot`` (N, s, n) (dimensionless); ``d_z`` (N, s, s)
    in 1/s; ``d_xb`` (N, s) in 1/s; ``d_vb`` (N, s) (dimensionless)."""

    rate: np.ndarray
    d_q: np.ndarray
    d_qdot: np.ndarray
    d_z: np.ndarray
    d_xb: np.ndarray
    d_vb: np.ndarray


def internal_state_count(model) -> int:
    """s, the number of internal first-order states of ``model`` (0 without ``n_internal``)."""
    return int(getattr(model, "n_internal", 0))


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
    """The protocol every harmonic-balance model implements (see the module docstring).

    ``n_internal``, ``static_internal_state`` and ``internal_rates`` are optional: only models with
    internal first-order states (s = ``n_internal`` > 0) provide them, and only they are passed z."""

    name: str
    n_dof: int
    mass_matrix: np.ndarray  # (n, n), kg
    input_signal: Signal
    output_signal: Signal
    n_internal: int  # s; optional (default 0)

    def forces(self, q, qdot, xb, vb, z=None) -> ForceSamples:
        """F and partials at the samples: q, qdot (N, n); xb, vb (N,); z (N, s), passed only when s > 0
        (then ``d_z`` (N, n, s) is set)."""

    def static_state(self) -> np.ndarray:
        """q (m) at rest under gravity with the excitation at 0 (the sweep's starting point)."""

    def static_internal_state(self) -> np.ndarray:
        """z (s,) (m) at the static equilibrium (G = 0 there); optional (s > 0 only)."""

    def internal_rates(self, q, qdot, xb, vb, z) -> RateSamples:
        """z' = G and partials at the samples (shapes as ``forces``); optional (s > 0 only)."""

    def check_orbit(self, q, qdot, xb, vb) -> OrbitCheck:
        """Warnings about the sampled orbit (valid range of the model, node snaps)."""

