"""The shipped corner's kinematics solved exactly (``DoubleWishbone.pose_at_travel``, minimal coordinates),
for tests that derive a quarter car's answers with MR(z) independently of the polynomial transmission the
``linkage_strut`` element evaluates (issue 19): s(z), MR(z), dMR/dz, the rest travel and the wheel rate at rest."""

import functools

import numpy as np
from scipy.optimize import brentq

from qzs_drake.params.quarter_car_params import load_quarter_car_parameters
from qzs_drake.params.wishbone_params import load_wishbone

LINK = load_wishbone("wishbone-seed001").linkage  # the shipped cars' corner, its exact solver


def exact_linkage(z):
    """(s, MR) at wheel travel z (m) from design: strut compression from design (m) and ds/dz."""
    pose = LINK.pose_at_travel(z)
    return LINK.design_strut_length_m - pose.strut_length_m, pose.motion_ratio


def exact_slope(z, h=1e-5):
    """dMR/dz (1/m) by central differences of the exact MR."""
    return (exact_linkage(z + h)[1] - exact_linkage(z - h)[1]) / (2 * h)


def strut_force_and_rate(params, z):
    """The strut law in strut coordinates at wheel travel z from design: (f N, df/ds N/m), from the file: the
    oblique springs horizontal at design (QZS), or the linear strut preloaded to carry m_s g at design."""
    s, _ = exact_linkage(z)
    if params.is_qzs:
        mech = params.suspension.mechanism
        return mech.force_n(s), mech.stiffness_n_per_m(s)
    k = params.suspension.stiffness_n_per_m
    return params.sprung_mass_kg * params.gravity_m_s2 / exact_linkage(0.0)[1] + k * s, k


@functools.lru_cache(maxsize=8)
def _rest_travel(name):
    params = load_quarter_car_parameters(name)
    if not params.is_qzs:
        return 0.0
    load = params.sprung_mass_kg * params.gravity_m_s2

    def r(z):
        return exact_linkage(z)[1] * strut_force_and_rate(params, z)[0] - load
    z = np.linspace(-0.12, 0.12, 241)
    v = np.array([r(x) for x in z])
    i = int(np.flatnonzero((v[:-1] < 0) & (v[1:] >= 0))[0])
    return brentq(r, z[i], z[i + 1], xtol=1e-13)


def exact_rest_travel(params):
    """The wheel travel from design at rest of a shipped car: 0 for the linear strut, else the first stable
    root from full extension of MR(z) f(s(z)) = m_s g (brentq on the exact solution; cached by name)."""
    return _rest_travel(params.name)


def wheel_rate_at_rest(params):
    """K_wheel = MR^2 df/ds + MR' f at rest (virtual work), N/m."""
    z0 = exact_rest_travel(params)
    f, k = strut_force_and_rate(params, z0)
    mr = exact_linkage(z0)[1]
    return mr * mr * k + exact_slope(z0) * f
