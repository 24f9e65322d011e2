"""A missing mode as a second body (issue 17 point 3): the frame under the isolator is a data
change (the shipped two-mass-isolator's topology), harmonic balance solves it, and the loop's
proposal finds a frame that is there -- all against the closed-form FRF of two linear bodies."""

from __future__ import annotations

import math

import numpy as np
import pytest

from qzs_drake.analyses.calibration import second_body as sb
from qzs_drake.analyses.calibration.harmonic_cost import HarmonicCost, Observation
from qzs_drake.elements.registry import make_element
from qzs_drake.params.model import isolator

M_KG, K_N_PER_M, C_N_S_PER_M = 2.0, 20e3, 20.0  # the isolator: f_n = sqrt(k/m)/2 pi = 15.9 Hz
FRAME_KG, MOUNT_HZ, MOUNT_ZETA = 0.8, 30.0, 0.08
FREQS_HZ = (10.0, 14.0, 18.0, 22.0, 26.0, 28.0, 30.0, 32.0, 36.0, 44.0)
BASE_M = 0.1e-3  # base displacement amplitude


def _single():
    return isolator("two-body test", M_KG, [
        make_element("linear_spring", "spring", ("mass", "base"), stiffness_n_per_m=K_N_PER_M,
                     preload_compression_m=0.0),
        make_element("viscous", "damper", ("mass", "base"), c_n_s_per_m=C_N_S_PER_M)])


def _closed_form_mass_over_base(f_hz):
    """x_mass / x_base of mass - (k, c) - frame - (k_m, c_m) - base, by hand (complex 2x2 solve)."""
    w = 2.0 * math.pi * f_hz
    km = FRAME_KG * (2.0 * math.pi * MOUNT_HZ) ** 2
    cm = 2.0 * MOUNT_ZETA * math.sqrt(km * FRAME_KG)
    z, zm = K_N_PER_M + 1j * w * C_N_S_PER_M, km + 1j * w * cm
    A = np.array([[-M_KG * w ** 2 + z, -z], [-z, -FRAME_KG * w ** 2 + z + zm]])
    x = np.linalg.solve(A, np.array([0.0, zm]))
    return complex(x[0])


def _observations(sigma_share=1e-3):
    out = []
    for i, f in enumerate(FREQS_HZ):
        w = 2.0 * math.pi * f
        T = _closed_form_mass_over_base(f)
        base = np.array([BASE_M + 0j])
        accel = -(w ** 2) * T * BASE_M
        t = np.arange(400) / 2000.0
        out.append(Observation(f"sine_{f:g}.csv", i, f, "acceleration", 1, 1, base, base - T * base,
                               np.array([1]), np.array([accel]), np.array([sigma_share * abs(accel)]), 400, t, 0.2))
    return out


def test_the_frame_is_a_data_change_and_harmonic_balance_gives_the_two_body_frf():
    two = sb.with_frame(_single(), FRAME_KG, MOUNT_HZ, MOUNT_ZETA)
    assert two.body_names == ("mass", sb.FRAME)
    assert two.element("spring").between == ("mass", sb.FRAME)
    km = two.element(sb.MOUNT).value("stiffness_n_per_m")
    assert math.sqrt(km / FRAME_KG) / (2.0 * math.pi) == pytest.approx(MOUNT_HZ, rel=1e-12)
    assert sb.frame_values(two) == pytest.approx((FRAME_KG, MOUNT_HZ, MOUNT_ZETA), rel=1e-12)
    obs = _observations()
    preds = HarmonicCost(obs).predict(two)
    for o, p in zip(obs, preds):
        assert p.scored[0] == pytest.approx(o.measured[0], rel=1e-6)


def test_a_frame_that_is_there_is_found_and_accepted_on_held_out_runs():
    obs = _observations()
    cost = HarmonicCost(obs)
    single = _single()
    (S0, preds0), = cost.evaluate([single])
    prop = sb.propose_frame(cost, single, [], 29.0, S0, preds0, gain_threshold=10.0)
    assert prop.accepted, prop.note
    assert prop.values["mount_frequency_hz"] == pytest.approx(MOUNT_HZ, rel=0.01)
    assert prop.values["frame_mass_kg"] == pytest.approx(FRAME_KG, rel=0.02)
    assert prop.held_out_with < 1e-2 * prop.held_out_without
    assert sb.transmissibility_error_db(prop.predictions, obs) < 0.01 < sb.transmissibility_error_db(preds0, obs)
