"""The elements of a rig: each law against a published or closed-form number, its partials against
finite differences, its document round trip, its bounds, and the registry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd

from qzs_drake.checks import ParameterError
from qzs_drake.elements.base import ARRAY, AUTODIFF, FLOAT
from qzs_drake.elements.registry import (ELEMENTS, element_class, element_from_document, element_types, make_element,
                                         sensor_term_types)
from qzs_drake.params.model_file import load_model

MASS_BASE = ("mass", "base")


def examples():
    """One instance of every registered element, with a state and a reference force where it needs them."""
    seed = load_model("seed-000")
    dmax = load_model("dmax")
    return {
        "disk_stack": seed.element("stack"),
        "linear_spring": make_element("linear_spring", "s", MASS_BASE, stiffness_n_per_m=2.0e4,
                                      preload_compression_m=1e-3),
        "polynomial_spring": make_element("polynomial_spring", "p", MASS_BASE, stiffness_n_per_m=1e3,
                                          k2_n_per_m2=3e5, k3_n_per_m3=2e8),
        "oblique_spring": load_model("dmax", constant_motion_ratio=True).element("suspension"),
        "linkage_strut": dmax.element("suspension"),  # the oblique springs through the double wishbone's MR(z)
        "end_stops": dmax.element("end_stops"),
        "tyre": dmax.element("tyre"),
        "viscous": make_element("viscous", "c", MASS_BASE, c_n_s_per_m=50.0),
        "coulomb": make_element("coulomb", "f", MASS_BASE, friction_force_n=2.0, velocity_scale_m_s=2e-3),
        "edge_friction": make_element("edge_friction", "e", MASS_BASE, friction_coefficient=0.04,
                                      velocity_scale_m_s=2e-3, spring="stack"),
        "quadratic_damping": make_element("quadratic_damping", "q", MASS_BASE, c2_n_s2_per_m2=400.0),
        "bouc_wen": make_element("bouc_wen", "h", MASS_BASE, stiffness_n_per_m=2e4, alpha=0.1,
                                 yield_displacement_m=5e-5, shape_fraction=0.7, exponent=1.0),
        "maxwell": make_element("maxwell", "m", MASS_BASE, stiffness_n_per_m=1e4, c_n_s_per_m=60.0),
    }


def test_every_registered_element_has_an_example_here():
    assert sorted(examples()) == element_types()
    assert sensor_term_types() == ["sensor_delay", "sensor_gain"]


def _samples(name):
    """Compressions and rates where the element's law is smooth (away from kinks and contacts)."""
    rng = np.random.default_rng(3)
    if name == "disk_stack":
        D = rng.uniform(0.2e-3, 1.6e-3, 40)
    elif name == "end_stops":
        D = np.concatenate([rng.uniform(0.085, 0.1, 20), -rng.uniform(0.085, 0.09, 20)])
    elif name == "tyre":
        D = rng.uniform(-5e-3, 5e-3, 40)
    else:
        D = rng.uniform(-2e-3, 2e-3, 40)
    Ddot = rng.uniform(-0.05, 0.05, 40)
    if name in ("quadratic_damping", "bouc_wen"):
        Ddot = np.where(np.abs(Ddot) < 5e-3, 5e-3, Ddot)
    return D, Ddot


@pytest.mark.parametrize("name", sorted(examples()))
def test_partials_equal_central_finite_differences(name):
    e = examples()[name]
    D, Ddot = _samples(name)
    z = [np.full(D.shape, 2e-5)] if e.N_STATES else None
    F_ref = np.full(D.shape, 100.0) if e.REFERENCE else None
    parts = e.partials(e.values, D, Ddot, z, F_ref)
    for key, arg in (("D", 0), ("Ddot", 1)):
        x = [D, Ddot]
        h = 1e-7 * max(1e-3, float(np.max(np.abs(x[arg]))))
        up = list(x)
        dn = list(x)
        up[arg] = x[arg] + h
        dn[arg] = x[arg] - h
        fd = (e.force(ARRAY, e.values, *up, z, F_ref) - e.force(ARRAY, e.values, *dn, z, F_ref)) / (2 * h)
        scale = max(1.0, float(np.max(np.abs(fd))))
        assert np.max(np.abs(parts[key] - fd)) <= 1e-5 * scale, (name, key)
    if e.REFERENCE:
        fd = (e.force(ARRAY, e.values, D, Ddot, z, F_ref + 1e-3) - e.force(ARRAY, e.values, D, Ddot, z, F_ref - 1e-3)) / 2e-3
        assert np.allclose(parts["F_ref"], fd, rtol=1e-7, atol=1e-12)
    if e.N_STATES:
        zz = z[0]
        fd = (e.force(ARRAY, e.values, D, Ddot, [zz + 1e-9], F_ref) - e.force(ARRAY, e.values, D, Ddot, [zz - 1e-9], F_ref)) / 2e-9
        assert np.allclose(parts["z"][..., 0], fd, rtol=1e-6)
        sp = e.state_partials(e.values, D, Ddot, z)
        rate = lambda D_, Dd_, z_: np.asarray(e.state_rates(ARRAY, e.values, D_, Dd_, z_)[0])
        fd_dd = (rate(D, Ddot + 1e-7, z) - rate(D, Ddot - 1e-7, z)) / 2e-7
        fd_z = (rate(D, Ddot, [zz + 1e-10]) - rate(D, Ddot, [zz - 1e-10])) / 2e-10
        assert np.allclose(sp["Ddot"][..., 0], fd_dd, rtol=1e-5, atol=1e-8)
        assert np.allclose(sp["z"][..., 0, 0], fd_z, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("name", sorted(examples()))
def test_scalar_laws_equal_the_array_law(name):
    """One law for every scalar type: float and AutoDiffXd give the array law's value, and the
    AutoDiffXd derivative is dF/dD."""
    e = examples()[name]
    D, Ddot = _samples(name)
    D, Ddot = D[:6], Ddot[:6]
    z = [np.full(D.shape, 2e-5)] if e.N_STATES else None
    F_ref = np.full(D.shape, 100.0) if e.REFERENCE else None
    arr = e.force(ARRAY, e.values, D, Ddot, z, F_ref)
    for j in range(D.size):
        zj = None if z is None else [float(z[0][j])]
        Fr = None if F_ref is None else float(F_ref[j])
        f = e.force(FLOAT, e.values, float(D[j]), float(Ddot[j]), zj, Fr)
        tol = 1e-9 * max(1.0, abs(arr[j])) + (1e-3 * e.values[3] if name == "tyre" else 0.0)
        assert abs(f - arr[j]) <= tol, name
        ad = e.force(AUTODIFF, e.values, AutoDiffXd(float(D[j]), [1.0]), AutoDiffXd(float(Ddot[j]), [0.0]), zj, Fr)
        assert abs(ad.value() - f) <= 1e-9 * max(1.0, abs(f))
        slope = e.partials(e.values, D[j:j + 1], Ddot[j:j + 1], None if z is None else [z[0][j:j + 1]],
                           None if F_ref is None else F_ref[j:j + 1])["D"][0]
        assert abs(ad.derivatives()[0] - slope) <= 1e-6 * max(1.0, abs(slope)), name


@pytest.mark.parametrize("name", sorted(examples()))
def test_document_round_trip_is_exact(name):
    e = examples()[name]
    back = element_from_document(e.to_document(), "test")
    assert back == e
    assert back.to_document() == e.to_document()


def test_published_numbers():
    ex = examples()
    # seed 000's stack: the static compression and tangent stiffness under 10.7 kg (seed digest: 24.53 N/mm)
    seed = load_model("seed-000")
    st = seed.static_equilibrium()
    state = seed.stack.stable_equilibria_for_load(10.7 * 9.81)[0]
    assert round(state.stack_stiffness_n_per_m * 1e-3, 2) == 24.53
    assert st.deflections_m["stack"] == pytest.approx(state.total_deflection_m, rel=1e-12)
    # dMax (seed 001 Table 2 with the digest's reading): K_min = K_v - 4 K_h (L0/a - 1) = -0.158 N/mm at the strut
    obl = ex["oblique_spring"]
    mr = obl.p["motion_ratio"]
    k_strut = obl.partials(obl.values, np.array([-obl.p["reference_compression_m"] / mr]), np.zeros(1))["D"][0] / mr ** 2
    assert round(k_strut * 1e-3, 3) == -0.158
    # dmax.json's stops (its own derivation): 5.2 kN at 25 mm into the bump stop, 8.7 kN at 30 mm, 4.0 kN at 15 mm rebound
    stops = ex["end_stops"]
    c_b, c_r = stops.p["bump_clearance_m"], stops.p["rebound_clearance_m"]
    f = stops.force(ARRAY, stops.values, np.array([c_b + 0.025, c_b + 0.030, -c_r - 0.015]), np.zeros(3))
    assert [round(v / 100) / 10 for v in f] == [5.2, 8.7, -4.0]
    # tyre: static compression (m_s + m_u) g / k_t carries the weight of both masses
    tyre = ex["tyre"]
    assert tyre.force(FLOAT, tyre.values, 0.0, 0.0) == pytest.approx(115.0 * 9.81, rel=1e-12)
    # DIN EN 16984: sliding while loading the stack force is F / (1 - w), while unloading F / (1 + w)
    ef = ex["edge_friction"]
    w = ef.p["friction_coefficient"]
    assert 100.0 + ef.force(FLOAT, ef.values, 0.0, 1.0, None, 100.0) == pytest.approx(100.0 / (1 - w), rel=1e-12)
    assert 100.0 + ef.force(FLOAT, ef.values, 0.0, -1.0, None, 100.0) == pytest.approx(100.0 / (1 + w), rel=1e-12)
    # seed 000 Fig. 5's tanh smoothing: 76 % of F_c at v_s, 99.9 % at 4 v_s
    co = ex["coulomb"]
    vs = co.p["velocity_scale_m_s"]
    assert round(co.force(FLOAT, co.values, 0.0, vs) / 2.0, 2) == 0.76
    assert co.force(FLOAT, co.values, 0.0, 4 * vs) / 2.0 > 0.999


def test_bouc_wen_loading_curve_is_the_closed_form():
    """n = 1, loaded from z = 0: z = z_u (1 - exp(-D / z_u)) (Ismail et al. 2009), whatever beta/gamma split."""
    e = make_element("bouc_wen", "h", MASS_BASE, stiffness_n_per_m=1e4, alpha=0.0, yield_displacement_m=1e-3,
                     shape_fraction=0.3)
    D = np.array([0.0, 5e-4, 1e-3, 3e-3, 1e-2])
    expected = 1e4 * 1e-3 * (1.0 - np.exp(-D / 1e-3))
    assert np.allclose(e.quasi_static_force(D), expected, rtol=1e-8, atol=1e-12)
    # unloading from saturation with beta = gamma (b = 0.5): dz/dD = 1 + (beta - gamma) z ... = 1 (linear unloading slope k)
    e2 = make_element("bouc_wen", "h", MASS_BASE, stiffness_n_per_m=1e4, yield_displacement_m=1e-3, shape_fraction=0.5)
    z = e2.hysteretic_path(np.array([0.0, 2e-2, 2e-2 - 1e-6]))
    assert (z[1] - z[2]) / 1e-6 == pytest.approx(1.0, rel=1e-3)
    assert e2.largest_force_n() == pytest.approx(10.0)


def test_bounds_are_checked_naming_the_key():
    with pytest.raises(ParameterError, match="c_n_s_per_m: must be >= 0"):
        make_element("viscous", "c", MASS_BASE, c_n_s_per_m=-1.0)
    with pytest.raises(ParameterError, match="w: must be <= 0.5"):
        element_from_document({"type": "edge_friction", "name": "e", "between": ["mass", "base"], "w": 0.7,
                               "spring": "stack"}, "f.json: elements[2]")
    with pytest.raises(ParameterError, match="unknown element type 'magic'"):
        element_from_document({"type": "magic", "name": "m", "between": ["mass", "base"]}, "f.json: elements[0]")
    with pytest.raises(ParameterError, match=r"unknown key\(s\) \['c_n_s_per_m'\]"):
        element_from_document({"type": "viscous", "name": "c", "between": ["mass", "base"], "c_n_s_per_m": 5.0},
                              "f.json: elements[1]")
    with pytest.raises(ParameterError, match="thickness_mm: 7 mm must be smaller than the annulus width"):
        element_from_document({"type": "disk_stack", "name": "s", "between": ["mass", "base"], "springs": [
            {"outer_diameter_mm": 34.5, "inner_diameter_mm": 22.4, "thickness_mm": 7.0, "cone_height_mm": 0.7,
             "youngs_modulus_gpa": 200}]}, "f.json: elements[0]")
    with pytest.raises(ParameterError, match="between"):
        make_element("viscous", "c", ("mass", "mass"), c_n_s_per_m=1.0)


def test_every_calibration_name_is_an_effect_or_none():
    """Each element names the calibration effect that fits it, or is prediction-only (None)."""
    from qzs_drake.analyses.calibration.effects import REGISTRY

    names = {e.name for e in REGISTRY} | {"k_n_per_mm"}
    for type_name in element_types():
        cal = element_class(type_name).CALIBRATION
        assert cal is None or cal in names, (type_name, cal)
    assert ELEMENTS["oblique_spring"].CALIBRATION is None


def test_sensor_terms():
    from qzs_drake.elements.sensor_delay import SensorDelay
    from qzs_drake.elements.sensor_gain import SensorGain

    d = SensorDelay({"delay_s": 1e-3})
    assert d.frequency_factor(2 * math.pi * 250.0) == pytest.approx(-1j, abs=1e-12)  # a quarter period late
    g = SensorGain({"gain": 1.05})
    assert g.frequency_factor(10.0) == 1.05 and not g.is_identity() and SensorGain().is_identity()
    assert SensorDelay.from_document(d.to_document(), "t") == d


def test_maxwell_complex_stiffness_is_ferrys():
    """A mass on a Maxwell element only: the linear transmissibility is K*/(K* - m w^2) with the complex
    stiffness K* = k i w tau / (1 + i w tau), tau = c / k (Ferry 1980, Ch. 3)."""
    from qzs_drake.analyses.linearization import linearize
    from qzs_drake.params.model import isolator

    k, c, m = 1e4, 60.0, 2.0
    rig = isolator("maxwell", m, [make_element("linear_spring", "s", MASS_BASE, stiffness_n_per_m=1e3),
                                  make_element("maxwell", "mount", MASS_BASE, stiffness_n_per_m=k, c_n_s_per_m=c)])
    ss = linearize(rig).state_space
    f = np.array([3.0, 11.0, 40.0])
    w = 2 * np.pi * f
    K = 1e3 + k * 1j * w * (c / k) / (1 + 1j * w * (c / k))
    assert np.allclose(ss.transmissibility(f), K / (K - m * w ** 2), rtol=1e-9)
