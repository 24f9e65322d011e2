"""Damping variants: force laws, signs, AutoDiff, DIN EN 16984 split."""

import math

import numpy as np
import pytest

from qzs_drake.systems.dampers import (CoulombDamper, QuadraticDamper, SpringEdgeFriction,
                                       ViscousCoulombDamper, ViscousDamper)


def _force(damper, D, Ddot, F):
    ctx = damper.CreateDefaultContext()
    damper.get_input_port(0).FixValue(ctx, [D, Ddot, F])
    return damper.get_output_port(0).Eval(ctx)[0]


def test_viscous():
    assert _force(ViscousDamper(50.0), 0.0, 0.01, 100.0) == pytest.approx(0.5)  # 0.05 N s/mm


def test_coulomb_tanh_velocity_scale():
    d = CoulombDamper(2.0, 1e-3)
    assert _force(d, 0, 1e-3, 0) == pytest.approx(2.0 * math.tanh(1.0))
    assert _force(d, 0, -0.1, 0) == pytest.approx(-2.0, rel=1e-12)
    assert _force(d, 0, 0.0, 0) == 0.0


def test_viscous_plus_coulomb_is_the_sum():
    vc = ViscousCoulombDamper(30.0, 1.5, 2e-3)
    for v in (-0.02, -1e-3, 0.0, 4e-4, 0.05):
        expected = _force(ViscousDamper(30.0), 0, v, 0) + _force(CoulombDamper(1.5, 2e-3), 0, v, 0)
        assert _force(vc, 0, v, 0) == pytest.approx(expected, abs=1e-15)


def test_quadratic():
    d = QuadraticDamper(400.0)
    assert _force(d, 0, 0.02, 0) == pytest.approx(0.16)
    assert _force(d, 0, -0.02, 0) == pytest.approx(-0.16)


def test_edge_friction_splits_loading_and_unloading_per_din_en_16984():
    # DIN EN 16984: F_load = F / (1 - w), F_unload = F / (1 + w)
    w, F = 0.03, 110.0
    d = SpringEdgeFriction(w, 1e-4)
    load = F + _force(d, 0, 0.5, F)
    unload = F + _force(d, 0, -0.5, F)
    assert load == pytest.approx(F / (1 - w), rel=1e-9)
    assert unload == pytest.approx(F / (1 + w), rel=1e-9)


def test_dampers_convert_to_autodiff():
    from pydrake.autodiffutils import AutoDiffXd
    for d in (ViscousDamper(10.0), CoulombDamper(1.0, 1e-3), ViscousCoulombDamper(1.0, 1.0, 1e-3),
              QuadraticDamper(5.0), SpringEdgeFriction(0.02, 1e-3)):
        ad = d.ToAutoDiffXd()
        ctx = ad.CreateDefaultContext()
        v = 3e-4
        ad.get_input_port(0).FixValue(ctx, [AutoDiffXd(0.0), AutoDiffXd(v, [1.0]), AutoDiffXd(100.0)])
        out = ad.get_output_port(0).Eval(ctx)[0]
        h = 1e-9
        numeric = (_force(d, 0, v + h, 100.0) - _force(d, 0, v - h, 100.0)) / (2 * h)
        assert out.derivatives()[0] == pytest.approx(numeric, rel=1e-5)


@pytest.mark.parametrize("make,match", [
    (lambda: ViscousDamper(-1.0), "c_n_s_per_m"),
    (lambda: CoulombDamper(1.0, 0.0), "velocity_scale_m_s"),
    (lambda: SpringEdgeFriction(1.2, 1e-3), "friction_coefficient"),
])
def test_bad_damper_parameters_name_the_parameter(make, match):
    with pytest.raises(ValueError, match=match):
        make()
