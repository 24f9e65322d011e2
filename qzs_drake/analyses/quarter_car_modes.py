"""Closed-form modes of the linear 2-DOF quarter car: seed 001's checks of Drake's ``Linearize``.

For a linear suspension of wheel rate k (N/m) and a tyre of stiffness p (N/m) under the sprung
mass m_s and the unsprung mass m_n (kg) (seed 001 Eq. 10, damping left out), the undamped modes
W are the roots of seed 001 Eq. 16,

    f_1(W^2) = m_s m_n W^4 - [(p + k) m_s + k m_n] W^2 + p k = 0,

and, when m_n << m_s and k << p, Eq. 18 with the seed digest's correction,

    w_1^2 = p k / (m_s (p + k)),   w_2^2 = (p + k) / m_n

(the seed prints w_2^2 = p + k / m_n, which is dimensionally wrong).
``qzs_drake.analyses.ride_metrics.linear_modes`` linearises the Drake diagram instead; the
tests hold the two together.

Examples
--------
>>> f1, f2 = two_dof_natural_frequencies_hz(100.0, 15.0, 7908.0, 80000.0)
>>> round(f1, 3), round(f2, 2)
(1.349, 12.19)
>>> a1, a2 = two_dof_approximate_frequencies_hz(100.0, 15.0, 7908.0, 80000.0)
>>> bool(abs(a1 / f1 - 1) < 0.01 and abs(a2 / f2 - 1) < 0.01)
True
"""

from __future__ import annotations

import math


def two_dof_natural_frequencies_hz(sprung_mass_kg, unsprung_mass_kg, suspension_rate_n_per_m,
                                   tyre_stiffness_n_per_m):
    """Undamped modes (Hz, ascending) of the 2-DOF quarter car: roots of seed 001 Eq. 16,
    f_1(W^2) = m_s m_n W^4 - [(p + k) m_s + k m_n] W^2 + p k = 0 (exact, closed form).

    Parameters
    ----------
    sprung_mass_kg, unsprung_mass_kg : float
        m_s and m_n (kg).
    suspension_rate_n_per_m : float
        k, the wheel rate MR^2 K (N/m).
    tyre_stiffness_n_per_m : float
        p (N/m).

    Returns
    -------
    tuple of float
        (f_1, f_2) in Hz; NaN for a negative W^2 (an unstable linearisation).
    """
    ms, mn, k, p = (float(sprung_mass_kg), float(unsprung_mass_kg), float(suspension_rate_n_per_m),
                    float(tyre_stiffness_n_per_m))
    a, b, c = ms * mn, -((p + k) * ms + k * mn), p * k
    disc = math.sqrt(b * b - 4.0 * a * c)
    w2 = sorted(((-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)))
    return tuple(math.sqrt(max(v, 0.0)) / (2.0 * math.pi) if v >= 0 else float("nan") for v in w2)


def two_dof_approximate_frequencies_hz(sprung_mass_kg, unsprung_mass_kg, suspension_rate_n_per_m,
                                       tyre_stiffness_n_per_m):
    """Seed 001 Eq. 18 with the digest's correction (Hz): w_1^2 = p k / (m_s (p + k)),
    w_2^2 = (p + k) / m_n.  Valid for m_n << m_s and k << p (arguments as
    :func:`two_dof_natural_frequencies_hz`)."""
    ms, mn, k, p = (float(sprung_mass_kg), float(unsprung_mass_kg), float(suspension_rate_n_per_m),
                    float(tyre_stiffness_n_per_m))
    return (math.sqrt(p * k / (ms * (p + k))) / (2.0 * math.pi), math.sqrt((p + k) / mn) / (2.0 * math.pi))
