"""Quarter-car parameter sets and their model (the suspension's elements): shipped sets and their
derivation, the motion-ratio convention, static curves, and errors that name the parameter."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from pydrake.autodiffutils import AutoDiffXd
from scipy.optimize import brentq

from qzs_drake.analyses.ride_metrics import static_characteristics
from qzs_drake.diagrams.quarter_car import quarter_car_layout
from qzs_drake.elements.base import AUTODIFF, FLOAT
from qzs_drake.elements.linkage_strut import LinkageStrut
from qzs_drake.elements.oblique_spring import ObliqueSpring
from qzs_drake.params.loading import ParameterError
from qzs_drake.params.model_file import load_model
from qzs_drake.params.quarter_car_params import (load_quarter_car_parameters, quarter_car_model,
                                                 shipped_quarter_car_sets, with_overrides)
from qzs_drake.params.wishbone_params import load_wishbone
from qzs_drake.physics.oblique_spring import ObliqueSpringMechanism

LINK = load_wishbone("wishbone-seed001").linkage  # the exact solver of the shipped corner


def _wheel_force(model, d, d_dot):
    """The suspension's force at the wheel (N, up on the body) at wheel travel d and rate d_dot from
    static: the sum of its elements' laws (compression D = d)."""
    return sum(e.force(FLOAT, list(e.values), d, d_dot) for e in quarter_car_layout(model).suspension)


def test_shipped_sets_and_their_documentation():
    assert {"traditional", "dmax", "paper"} <= set(shipped_quarter_car_sets())
    for name in ("traditional", "dmax", "paper"):
        p = load_quarter_car_parameters(name)
        assert p.derivation and p.citations and p.description
        assert 0.1 <= p.unsprung_mass_kg / p.sprung_mass_kg <= 0.2  # digest: m_u/m_s 0.1-0.2
        assert p.motion_ratio == pytest.approx(1 / 1.34, rel=1e-4)  # Table 3 K_pyld = 1.34
        assert p.static_strut_load_n == pytest.approx(1.34 * 100 * 9.81, rel=1e-4)


def test_table_4_traditional_and_tyre_ratio():
    p = load_quarter_car_parameters("traditional")
    assert p.suspension.stiffness_n_per_m == pytest.approx(14.2e3)
    assert p.suspension.damping_n_s_per_m == pytest.approx(1312.0)
    wheel_rate = p.motion_ratio ** 2 * p.suspension.stiffness_n_per_m
    assert p.tyre_stiffness_n_per_m / wheel_rate == pytest.approx(10.0, rel=0.05)  # digest: k_t/k_s ~ 10
    # seed Eqs. 22 and 24: c_opt = sqrt(m_s k / 2) at the wheel, c = c_opt / (dL/dz)^2 with dL/dz = 0.8
    assert math.sqrt(100 * 14200 / 2) / 0.8 ** 2 == pytest.approx(1312.0, rel=0.01)
    # same 92.5 mm static deflection (Table 4)
    assert p.static_strut_load_n / p.suspension.stiffness_n_per_m * 1e3 == pytest.approx(92.5, abs=0.2)


def test_paper_has_the_seed_minimum_stiffness_and_two_wells():
    p = load_quarter_car_parameters("paper")
    assert p.suspension.mechanism.minimum_stiffness_n_per_m * 1e-3 == pytest.approx(-4.42, abs=0.01)
    eqs = p.suspension.mechanism.equilibria_for_load(p.static_strut_load_n)
    assert [e.stable for e in eqs] == [True, False, True]


def test_motion_ratio_convention():
    """One convention, MR = dL/dz: strut compression MR d, wheel force MR F_strut (virtual work), wheel
    rate MR^2 K and wheel damping MR^2 c (seed 001 Eq. 24), for both suspension types.  The constant
    ratio is the reduction (``constant_motion_ratio=True``); the shipped cars reach the wheel through
    their linkage's MR(z) (issue 19), which fixes the ratio: an override without it is refused."""
    with pytest.raises(ParameterError, match="constant_motion_ratio=True"):
        with_overrides(load_quarter_car_parameters("traditional"), motion_ratio=0.75)
    linear = quarter_car_model(with_overrides(load_quarter_car_parameters("traditional"), motion_ratio=0.75,
                                              constant_motion_ratio=True))
    assert linear.element("suspension").p["stiffness_n_per_m"] == pytest.approx(0.75 ** 2 * 14200.0)
    assert linear.element("strut_damper").p["c_n_s_per_m"] == pytest.approx(0.75 ** 2 * 1312.0)
    params = with_overrides(load_quarter_car_parameters("dmax"), motion_ratio=0.75, constant_motion_ratio=True)
    oblique = quarter_car_model(params).element("suspension")
    assert oblique.strut_compression(0.02) - oblique.strut_compression(0.0) == pytest.approx(0.015)
    mech = params.suspension.mechanism
    for d in (-0.03, 0.0, 0.02):
        f = oblique.force(FLOAT, list(oblique.values), d, 0.0)
        assert f == pytest.approx(0.75 * mech.force_n(oblique.strut_compression(d)), rel=1e-12)
        k = oblique.partials(oblique.values, np.array([d]), np.array([0.0]))["D"][0]
        assert k == pytest.approx(0.75 ** 2 * mech.stiffness_n_per_m(oblique.strut_compression(d)), rel=1e-12)
    with pytest.raises(ParameterError, match="motion_ratio"):
        with_overrides(load_quarter_car_parameters("traditional"), motion_ratio=0.0)


def test_linear_element_force_and_static_state():
    """The constant-ratio reduction's closed form (``constant_motion_ratio=True``)."""
    model = load_model("traditional", constant_motion_ratio=True)
    assert _wheel_force(model, 0.0, 0.0) == pytest.approx(981.0)
    spring = model.element("suspension")  # at the wheel: its compression from the free length at rest
    assert spring.p["preload_compression_m"] * 0.74627 == pytest.approx(981.0 / 0.74627 / 14200.0)  # at the strut
    f2 = _wheel_force(model, 0.01, 0.2)
    assert f2 - 981.0 == pytest.approx(0.74627 ** 2 * (14200.0 * 0.01 + 1312.0 * 0.2))


def test_oblique_element_uses_the_exact_law():
    """The constant-ratio reduction (``constant_motion_ratio=True``): MR f(s0 + MR d)."""
    p = with_overrides(load_quarter_car_parameters("dmax"), constant_motion_ratio=True)
    model = load_model("dmax", constant_motion_ratio=True)
    el = model.element("suspension")
    assert isinstance(el, ObliqueSpring)
    mech, mr = p.suspension.mechanism, p.motion_ratio
    s0 = el.strut_compression(0.0)
    assert mech.force_n(s0) == pytest.approx(p.static_strut_load_n, rel=1e-12)
    for d, v in ((0.0, 0.0), (0.03, -0.1), (-0.05, 0.4)):  # inside the stops
        f = _wheel_force(model, d, v)
        assert f == pytest.approx(mr * (mech.force_n(s0 + mr * d) + 750.0 * mr * v), rel=1e-12)
        # AutoDiffXd: the law's derivative is its tangent stiffness MR^2 K(s)
        ad = el.force(AUTODIFF, list(el.values), AutoDiffXd(d, [1.0]), AutoDiffXd(v, [0.0]))
        assert ad.value() == pytest.approx(mr * mech.force_n(s0 + mr * d), rel=1e-12)
        assert ad.derivatives()[0] == pytest.approx(mr * mr * mech.stiffness_n_per_m(s0 + mr * d), rel=1e-9)


def _exact(z):
    """(s, MR) from the exact minimal-coordinate solution of the shipped corner at wheel travel z from
    design (not the fitted polynomial the element evaluates)."""
    pose = LINK.pose_at_travel(z)
    return LINK.design_strut_length_m - pose.strut_length_m, pose.motion_ratio


def _exact_rest_travel(mech, load_n):
    """The first stable root from full extension of MR(z) f(s(z)) = m_s g, by brentq on the exact solution."""
    z = np.linspace(-0.12, 0.12, 241)
    r = np.array([_exact(x)[1] * mech.force_n(_exact(x)[0]) - load_n for x in z])
    i = int(np.flatnonzero((r[:-1] < 0) & (r[1:] >= 0))[0])
    return brentq(lambda x: _exact(x)[1] * mech.force_n(_exact(x)[0]) - load_n, z[i], z[i + 1], xtol=1e-13)


def test_the_shipped_cars_reach_the_wheel_through_mr_z():
    """Issue 19: every shipped car's strut acts at the wheel as MR(z) f(s(z)) (virtual work), with s and MR
    from the exact kinematics; the linear strut rests at the linkage's design position, the QZS strut
    where MR(z) f(s(z)) = m_s g."""
    trad = load_model("traditional")
    assert isinstance(trad.element("suspension"), LinkageStrut)
    k, f0 = 14200.0, 981.0 / _exact(0.0)[1]
    for d, v in ((0.0, 0.0), (0.03, -0.1), (-0.05, 0.4)):
        s, mr = _exact(d)
        assert _wheel_force(trad, d, v) == pytest.approx(mr * (f0 + k * s) + mr * mr * 1312.0 * v, rel=1e-7)
    p = load_quarter_car_parameters("dmax")
    mech = p.suspension.mechanism
    z0 = _exact_rest_travel(mech, 981.0)
    dmax = load_model("dmax")
    # within 1e-4 mm: the fit's 2e-8 in MR is 3e-5 N of force, over K_eq ~ 660 N/m near the QZS point
    assert dmax.provenance["quarter_car"]["rest_travel_from_design_mm"] == pytest.approx(z0 * 1e3, abs=1e-4)
    for d, v in ((0.0, 0.0), (0.03, -0.1), (-0.05, 0.4)):
        s, mr = _exact(z0 + d)
        # rel 1e-6: the rest travels differ by ~2e-8 m (above), times the wheel rate away from the flat
        assert _wheel_force(dmax, d, v) == pytest.approx(mr * mech.force_n(s) + mr * mr * 750.0 * v, rel=1e-6)


def test_static_characteristics():
    sc = static_characteristics(load_quarter_car_parameters("dmax"))
    mid = len(sc.wheel_travel_m) // 2
    assert sc.wheel_travel_m[mid] == pytest.approx(0.0, abs=1e-12)
    assert sc.wheel_force_n[mid] == pytest.approx(981.0, rel=1e-9)
    slope = np.gradient(sc.wheel_force_n, sc.wheel_travel_m)
    assert slope[mid] == pytest.approx(sc.equilibrium_wheel_rate_n_per_m, rel=1e-3)
    lo, hi = sc.qzs_band_wheel_travel_m
    assert lo < 0 < hi
    mech = load_quarter_car_parameters("dmax").suspension.mechanism
    lo_s, hi_s = mech.qzs_band(mech.vertical_stiffness_n_per_m)  # the band's ends in strut compression, exact
    z0 = _exact_rest_travel(mech, 981.0)
    assert _exact(z0 + lo)[0] == pytest.approx(lo_s, abs=2e-6) and _exact(z0 + hi)[0] == pytest.approx(hi_s, abs=2e-6)
    tr = static_characteristics(load_quarter_car_parameters("traditional"))
    assert tr.qzs_band_wheel_travel_m is None
    assert np.allclose(tr.strut_stiffness_n_per_m, 14200.0, rtol=1e-6)  # the strut's own rate, recovered
    # the wheel rate with MR(z): MR^2 K + MR' f (MR' by central differences of the exact ratio)
    for i in (0, len(tr.wheel_travel_m) // 2, len(tr.wheel_travel_m) - 1):
        z = tr.wheel_travel_m[i]
        s, mr = _exact(z)
        slope = (_exact(z + 1e-5)[1] - _exact(z - 1e-5)[1]) / 2e-5
        assert tr.wheel_rate_n_per_m[i] == pytest.approx(mr * mr * 14200.0 + slope * (981.0 / _exact(0.0)[1]
                                                                                       + 14200.0 * s), rel=1e-5)
    const = static_characteristics(with_overrides(load_quarter_car_parameters("traditional"),
                                                  constant_motion_ratio=True))
    assert np.allclose(const.wheel_rate_n_per_m, 14200.0 * 0.74627 ** 2)


def _write(tmp_path, name, mutate):
    data = json.loads(Path(load_quarter_car_parameters(name).source_path).read_text())
    mutate(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize("mutate, match", [
    (lambda d: d.update(sprung_mass_kg=-100.0), "sprung_mass_kg"),
    (lambda d: d["tyre"].update(stiffness_n_per_mm=0.0), "stiffness_n_per_mm"),
    (lambda d: d["suspension"].update(oblique_free_length_mm=50.0), "oblique_free_length_mm"),
    (lambda d: d["suspension"].update(damping_n_s_per_mm=-1.0), "damping_n_s_per_mm"),
    (lambda d: d.update(motion_ratio=0.0), "motion_ratio"),
    (lambda d: d.update(wheel_mass_kg=15.0), "unknown key"),
    (lambda d: d["suspension"].update(type="air"), "suspension.type"),
])
def test_non_physical_parameter_sets_are_refused(tmp_path, mutate, match):
    with pytest.raises(ParameterError, match=match):
        load_quarter_car_parameters(_write(tmp_path, "dmax", mutate))


def test_qzs_geometry_without_equilibrium_under_the_load(tmp_path):
    path = _write(tmp_path, "dmax", lambda d: d["suspension"].update(vertical_preload_n=100.0))
    with pytest.raises(ParameterError, match=r"vertical_preload_n.*no stable static equilibrium"):
        load_quarter_car_parameters(path)
    p = load_quarter_car_parameters("dmax")
    with pytest.raises(ParameterError, match="vertical_preload_n"):
        with_overrides(p, sprung_mass_kg=250.0)
    with pytest.raises(ParameterError, match="no stable"):  # the element alone under 3 kN at the wheel
        load_model("dmax").element("suspension").static_deflections(3000.0)


def test_unknown_set_lists_the_known_ones():
    with pytest.raises(ParameterError, match=r"unknown parameter set 'dmin'.*dmax.*paper.*traditional"):
        load_quarter_car_parameters("dmin")


def test_user_file_and_overrides(tmp_path):
    path = _write(tmp_path, "dmax", lambda d: d.update(name="stiffer", unsprung_mass_kg=20.0))
    p = load_quarter_car_parameters(path)
    assert p.name == "stiffer" and p.unsprung_mass_kg == 20.0
    q = with_overrides(p, damping_n_s_per_m=600.0)
    assert q.suspension.damping_n_s_per_m == 600.0 and p.suspension.damping_n_s_per_m == 750.0
    assert isinstance(q.suspension.mechanism, ObliqueSpringMechanism)


@pytest.mark.parametrize("name", ["dmax", "paper"])
def test_seed_figs_17_to_20_static_shapes_with_mr_z(name):
    """Seed 001 Figs. 17-20 (static curves at the wheel over the +/-80 mm stroke) with the linkage's MR(z):
    a QZS flat near static (the wheel rate there below a tenth of the vertical spring's alone, MR^2 K_v,
    and the force within 2 % of m_s g over +/-10 mm), and "K_eq < K_v between +/-65 mm" (Sec. 5, Fig. 17:
    the wheel rate below K_v = 14.24 N/mm, Table 2).  The Paper model's rate goes negative (Fig. 20)."""
    p = load_quarter_car_parameters(name)
    k_v = p.suspension.mechanism.vertical_stiffness_n_per_m
    assert k_v == pytest.approx(14.24e3)  # Table 2
    sc = static_characteristics(p, travel_m=0.08, n_points=161)
    d, F, K = sc.wheel_travel_m, sc.wheel_force_n, sc.wheel_rate_n_per_m
    if name == "dmax":  # the Paper model rests in one of its two wells, off the flat (Fig. 20)
        mr0 = _exact(_exact_rest_travel(p.suspension.mechanism, 981.0))[1]
        assert 0.0 < sc.equilibrium_wheel_rate_n_per_m < 0.1 * mr0 ** 2 * k_v
        near = np.abs(d) <= 0.01
        assert np.all(np.abs(F[near] - 981.0) < 0.02 * 981.0)
    assert np.all(K[np.abs(d) <= 0.065] < k_v)
    if name == "paper":
        assert np.min(K) < 0.0  # a negative-stiffness band (Fig. 20: -4.42 N/mm at the strut's minimum)
