"""Backbone curves: the undamped, unforced periodic oscillations (nonlinear normal modes) of a
1-DOF model, frequency against amplitude.

The conservative system m q'' = F(q) (dampers removed, base held at 0) is reversible, so its
periodic oscillations through a turning point at tau = 0 are even: q(tau) = a_0 + sum_k a_k
cos k tau (Krack & Gross 2019, Sec. 4.5, NNMs by HB with a phase condition; here the
phase condition is exact: all sine coefficients vanish).  For a prescribed first-harmonic
amplitude a_1, the H + 1 cosine equations of the HB residual are solved for a_0, a_2..a_H
and omega by Newton; the amplitude is stepped (natural continuation, each point starting
from the last).

Closed-form check: for any 1-DOF conservative oscillator the period of the orbit of energy E is
T(E) = 2 int dq / sqrt(2 (E - V(q)) / m) between the turning points (:func:`period_by_quadrature`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np
from scipy.integrate import quad

from qzs_drake.analyses.hbm.harmonic_balance import HarmonicBalance, NewtonFailure, newton
from qzs_drake.analyses.hbm.model import internal_state_count


class _Free:
    """The model with its dampers removed and the base held at 0."""

    def __init__(self, model):
        self.base = replace(model, dampers=[]) if hasattr(model, "dampers") else model
        self.n_dof, self.mass_matrix = model.n_dof, model.mass_matrix
        self.input_signal, self.output_signal = model.input_signal, model.output_signal
        self.name = getattr(model, "name", "model")

    def forces(self, q, qdot, xb, vb):
        return self.base.forces(q, qdot, 0.0 * xb, 0.0 * vb)

    def static_state(self):
        return self.base.static_state()

    def check_orbit(self, *args):
        return self.base.check_orbit(*args)


@dataclass
class Backbone:
    amplitude_m: np.ndarray  # first-harmonic amplitude a_1 (m)
    frequency_hz: np.ndarray
    peak_to_peak_m: np.ndarray  # of the oscillation q(t)
    mean_m: np.ndarray  # a_0, the mean position (m)
    coefficients: list  # cosine coefficients a_0..a_H (m) per point


def backbone(model, amplitudes_m: Sequence[float], n_harmonics: int = 15, frequency_guess_hz: float | None = None,
             tolerance: float = 1e-11) -> Backbone:
    """The backbone of a 1-DOF model at the first-harmonic amplitudes ``amplitudes_m`` (m, ascending
    from small), starting from the linearised frequency (or ``frequency_guess_hz``).

    Parameters
    ----------
    model : HB model
        A 1-DOF model; its damping and excitation are left out (undamped free oscillation).
    amplitudes_m : sequence of float
        First-harmonic amplitudes, m, ascending from small.
    n_harmonics : int
        H, harmonics in the Fourier series of the oscillation.
    frequency_guess_hz : float, optional
        Where to start (default: the linearised natural frequency).
    tolerance : float
        Newton tolerance on the scaled residual.

    Returns
    -------
    Backbone
        ``frequency_hz``, ``peak_to_peak_m``, ``mean_m`` and the cosine ``coefficients`` per amplitude.

    Raises
    ------
    ValueError
        A model with more than one DOF, or with internal states (``n_internal`` > 0: a hysteresis or
        Maxwell element dissipates; there is no conservative free oscillation to follow).
    qzs_drake.analyses.hbm.harmonic_balance.NewtonFailure
        No free oscillation found at an amplitude.

    Examples
    --------
    The undamped Duffing oscillator q'' + q + q^3 = 0 against its exact backbone (elliptic
    integral, :func:`~qzs_drake.analyses.hbm.duffing.backbone_frequency_rad_s`):

    >>> import numpy as np
    >>> from qzs_drake.analyses.hbm.duffing import DuffingModel, backbone_frequency_rad_s
    >>> bb = backbone(DuffingModel(), [0.1, 0.5, 1.0])
    >>> exact_hz = [backbone_frequency_rad_s(q, 1.0, 1.0, 1.0) / (2 * np.pi) for q in bb.peak_to_peak_m / 2]
    >>> bool(np.allclose(bb.frequency_hz, exact_hz, rtol=1e-6))
    True
    """
    amps = np.asarray(amplitudes_m, dtype=float)
    if model.n_dof != 1:
        raise ValueError(f"backbone: 1-DOF models only (got {model.n_dof} DOF)")
    if internal_state_count(model):
        raise ValueError(f"backbone: models without internal states only (got {internal_state_count(model)}: "
                         "a hysteretic or Maxwell element has no conservative backbone)")
    free = _Free(model)
    scale = float(np.max(amps))
    q0 = float(free.static_state()[0])
    fs = free.forces(np.array([[q0]]), np.zeros((1, 1)), np.zeros(1), np.zeros(1))
    m = float(model.mass_matrix[0, 0])
    k_lin = -float(fs.d_q[0, 0, 0])
    f_lin = frequency_guess_hz or math.sqrt(max(k_lin, 1e-12) / m) / (2.0 * math.pi)
    hb = HarmonicBalance(free, scale, n_harmonics, 1, 2.0 * math.pi * f_lin)
    H = n_harmonics
    cos_rows = np.array([0] + [2 * k - 1 for k in range(1, H + 1)])
    free_cos = np.array([0] + [2 * k - 1 for k in range(2, H + 1)])
    y = np.zeros(hb.size)
    y[0] = q0 / scale
    lam = 1.0
    out_f, out_ptp, out_mean, out_c = [], [], [], []
    for a in amps:
        y[1] = a / scale

        def fun(u):
            yy = y.copy()
            yy[free_cos] = u[:-1]
            r, J, rl = hb.residual(yy, u[-1])
            return r[cos_rows], np.column_stack([J[np.ix_(cos_rows, free_cos)], rl[cos_rows]])

        try:
            u, _ = newton(fun, np.concatenate([y[free_cos], [lam]]), tolerance, 30)
        except NewtonFailure as exc:
            raise NewtonFailure(f"backbone at amplitude {a * 1e3:.4g} mm: {exc}") from None
        y[free_cos], lam = u[:-1], u[-1]
        c = hb.coefficients(y)[:, 0]
        v = hb.basis.uniform_synthesis(2048) @ c
        out_f.append(hb.frequency_hz(lam))
        out_ptp.append(float(np.ptp(v)))
        out_mean.append(float(c[0]))
        out_c.append(c[cos_rows].copy())
    return Backbone(amps, np.array(out_f), np.array(out_ptp), np.array(out_mean), out_c)


def period_by_quadrature(force_n, mass_kg, q_low_m, q_high_m) -> float:
    """T = 2 int_{q_low}^{q_high} dq / sqrt(2 (E - V(q)) / m) (s) for m q'' = F(q) oscillating between
    the turning points q_low < q_high (V = -int F, E = V(q_low) = V(q_high)).  The integrable end
    singularities are removed by q = mid + half sin(theta)."""
    mid, half = 0.5 * (q_low_m + q_high_m), 0.5 * (q_high_m - q_low_m)

    def V(q):  # potential relative to q_low
        return -quad(force_n, q_low_m, q)[0]

    def integrand(theta):
        q = mid + half * math.sin(theta)
        dE = -V(q)  # E - V(q), E = V(q_low) = 0
        return half * math.cos(theta) / math.sqrt(max(2.0 * dE / mass_kg, 1e-300))

    return 2.0 * quad(integrand, -0.5 * math.pi, 0.5 * math.pi, limit=200)[0]
