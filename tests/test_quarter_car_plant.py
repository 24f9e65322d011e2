"""The quarter car as a rig (one model): its Drake diagram against seed 001 Eq. 10 written out here,
rest at static equilibrium, Linearize against the 2-DOF closed form (seed 001 Eqs. 16 and 18
corrected), the unilateral tyre, AutoDiff, the hub-driven car, and what the layout refuses."""

import math

import numpy as np
import pytest
from pydrake.systems.framework import OutputPortSelection
from pydrake.systems.primitives import Linearize

from qzs_drake.analyses.quarter_car_modes import two_dof_approximate_frequencies_hz, two_dof_natural_frequencies_hz
from qzs_drake.analyses.ride_metrics import linear_modes
from qzs_drake.diagrams.quarter_car import (build_hub_driven_diagram, build_quarter_car_diagram, quarter_car_layout,
                                            set_rest)
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.elements.registry import make_element
from qzs_drake.errors import InputError
from qzs_drake.params.loading import ParameterError
from qzs_drake.params.model_file import load_model, model_document, parse_model_document
from qzs_drake.params.quarter_car_params import load_quarter_car_parameters, with_overrides
from qzs_drake.physics.road_profiles import BumpRoad

from linkage_exact import exact_linkage, exact_rest_travel, strut_force_and_rate, wheel_rate_at_rest

MS, MU, KT, G = 100.0, 15.0, 80000.0, 9.81  # the shipped cars' masses and tyre (the files)
MR = 0.74627
K_WHEEL = 14200.0 * MR ** 2  # traditional: MR^2 K (seed 001 Eq. 24)
C_WHEEL = 1312.0 * MR ** 2


def closed_form_modes_hz(ms, mn, k, p):
    """Roots of seed 001 Eq. 16, f1(W^2) = ms mn W^4 - [(p + k) ms + k mn] W^2 + p k, by numpy."""
    w2 = np.roots([ms * mn, -((p + k) * ms + k * mn), p * k])
    return sorted(np.sqrt(w2.real) / (2 * math.pi))


def seed001_eq10(params, x, road):
    """Seed 001 Eq. 10 with gravity, from the parameter file (physics laws, not the elements):
    m_s z_s'' = F_s - m_s g, m_u z_u'' = F_t - F_s - m_u g, positions from static; F_s the strut at
    the wheel (MR f(s_0 + MR d) + MR^2 c d' + the stops' force; with the linkage MR(z) f(s(z)) +
    MR(z)^2 c d', z = z_rest + d, from the exact kinematics), F_t = max(0, k_t c + c_t c')."""
    zs, zu, vs, vu = x
    zr, vr = road
    p = params
    mr, d, dd = p.motion_ratio, zu - zs, vu - vs
    load = p.sprung_mass_kg * p.gravity_m_s2
    if p.linkage is not None:
        z = exact_rest_travel(p) + d
        mr = exact_linkage(z)[1]
        fs = mr * strut_force_and_rate(p, z)[0]
    elif p.is_qzs:
        mech = p.suspension.mechanism
        s0 = mech.static_equilibrium(load / mr).compression_m
        fs = mr * mech.force_n(s0 + mr * d)
    else:
        fs = load + mr * mr * p.suspension.stiffness_n_per_m * d
    fs += mr * mr * p.suspension.damping_n_s_per_m * dd + (p.end_stops.force_n(d) if p.end_stops else 0.0)
    c = (p.sprung_mass_kg + p.unsprung_mass_kg) * p.gravity_m_s2 / p.tyre_stiffness_n_per_m + zr - zu
    ft = max(0.0, p.tyre_stiffness_n_per_m * c + p.tyre_damping_n_s_per_m * (vr - vu)) if c > 0 else 0.0
    return np.array([vs, vu, fs / p.sprung_mass_kg - p.gravity_m_s2,
                     (ft - fs) / p.unsprung_mass_kg - p.gravity_m_s2])


@pytest.mark.parametrize("name", ["traditional", "dmax", "paper"])
def test_the_diagram_is_seed_001_eq_10(name):
    """Random states (past the stops, the tyre off the road too) and roads: the rig's derivatives
    equal Eq. 10 written out from the file's numbers with the physics laws."""
    params = load_quarter_car_parameters(name)
    built = build_quarter_car_diagram(load_model(name), export_road_input=True, log_signals=())
    ctx = built.diagram.CreateDefaultContext()
    rng = np.random.default_rng(7)
    for _ in range(300):
        # wheel travel up to +/-0.11 m: past the stops (80 mm), inside the linkage's fitted +/-130 mm
        x = np.concatenate([rng.uniform(-0.055, 0.055, 2), rng.uniform(-2.0, 2.0, 2)])
        road = [rng.uniform(-0.05, 0.05), rng.uniform(-2.0, 2.0)]
        built.diagram.get_input_port(0).FixValue(ctx, road)
        ctx.SetContinuousState(x)
        got = built.diagram.EvalTimeDerivatives(ctx).CopyToVector()
        # the element's MR(z) is a polynomial fitted to the exact solution (2e-8 in MR: ~3e-5 N on 1.3 kN)
        # and the rest travels differ by ~2e-8 m (times the stops' rate, over 15 kg: ~1e-4 m/s^2)
        np.testing.assert_allclose(got, seed001_eq10(params, x, road), rtol=1e-6, atol=1e-4)


@pytest.mark.parametrize("name", ["traditional", "dmax", "paper"])
def test_at_rest_in_the_static_state(name):
    built = build_quarter_car_diagram(load_model(name), export_road_input=True, log_signals=())
    ctx = built.diagram.CreateDefaultContext()
    built.diagram.get_input_port(0).FixValue(ctx, [0.0, 0.0])
    assert np.max(np.abs(built.diagram.EvalTimeDerivatives(ctx).CopyToVector())) < 1e-10  # the zero state
    set_rest(built, ctx)
    assert np.max(np.abs(ctx.get_continuous_state_vector().CopyToVector())) < 1e-12  # written from static
    assert np.max(np.abs(built.diagram.EvalTimeDerivatives(ctx).CopyToVector())) < 1e-10
    forces = built.forces.GetOutputPort("element_forces").Eval(built.forces.GetMyContextFromRoot(ctx))
    assert forces[built.layout.suspension_indices[0]] == pytest.approx(MS * G)
    assert forces[built.layout.tyre_indices[0]] == pytest.approx((MS + MU) * G)


def test_linearize_matches_the_2dof_closed_form_traditional():
    """The constant-ratio reduction against the closed form; then the shipped car (MR(z)) against the
    closed form with its wheel rate at rest MR^2 K + MR' f (issue 19: the ratio varies with travel)."""
    mrz = linear_modes(load_model("traditional", damping_n_s_per_m=0.0))
    params = load_quarter_car_parameters("traditional")
    assert mrz.undamped_frequencies_hz == pytest.approx(
        closed_form_modes_hz(MS, MU, wheel_rate_at_rest(params), KT), rel=1e-6)
    modes = linear_modes(load_model("traditional", damping_n_s_per_m=0.0, constant_motion_ratio=True))
    expected = closed_form_modes_hz(MS, MU, K_WHEEL, KT)
    assert modes.undamped_frequencies_hz == pytest.approx(expected, rel=1e-6)
    # undamped: the eigenvalues of A themselves are the modes
    assert [m.frequency_hz for m in modes.modes] == pytest.approx(expected, rel=1e-6)
    assert two_dof_natural_frequencies_hz(MS, MU, K_WHEEL, KT) == pytest.approx(expected, rel=1e-12)
    # Eq. 18 (corrected: w2^2 = (p + k)/m_n) within 1 % for m_n/m_s = 0.15, k/p = 0.1
    assert two_dof_approximate_frequencies_hz(MS, MU, K_WHEEL, KT) == pytest.approx(expected, rel=0.01)
    # the seed's printed Eq. 18, w2^2 = p + k/m_n, is dimensionally wrong and far off
    assert math.sqrt(KT + K_WHEEL / MU) / (2 * math.pi) > 3 * expected[1]


@pytest.mark.parametrize("name", ["dmax", "paper"])
def test_linearize_matches_the_closed_form_with_the_qzs_tangent_stiffness(name):
    params = with_overrides(load_quarter_car_parameters(name), constant_motion_ratio=True)
    mech = params.suspension.mechanism
    eq = mech.static_equilibrium(params.static_strut_load_n)
    k = params.motion_ratio ** 2 * eq.stiffness_n_per_m
    expected = closed_form_modes_hz(MS, MU, k, KT)
    assert linear_modes(load_model(name, constant_motion_ratio=True)).undamped_frequencies_hz == pytest.approx(
        expected, rel=1e-6)
    assert linear_modes(params).undamped_frequencies_hz == pytest.approx(expected, rel=1e-6)  # the parameter set
    # with MR(z) (the shipped car): K_wheel = MR^2 K(s) + MR' f at its rest, from the exact kinematics; the
    # rest travel carries ~2e-8 m from the fit, and K(s) varies fast near the QZS point: rel 1e-4
    shipped = load_quarter_car_parameters(name)
    expected = closed_form_modes_hz(MS, MU, wheel_rate_at_rest(shipped), KT)
    assert linear_modes(load_model(name)).undamped_frequencies_hz == pytest.approx(expected, rel=1e-4)


def test_damping_shows_in_the_linearisation():
    A = linear_modes(load_model("traditional")).A
    c_wheel = 1312.0 * exact_linkage(0.0)[1] ** 2  # seed Eq. 24: c_t = c (dL/dz)^2, MR(z) at rest (z = 0)
    assert -A[2, 2] * MS == pytest.approx(c_wheel, rel=1e-7)
    assert A[3, 3] * MU == pytest.approx(-c_wheel, rel=1e-7)


def test_tyre_never_pulls():
    """The tyre pushes, never pulls: off the road (its compression used up, or recovering faster than
    it can follow) it carries nothing and the wheel falls under gravity and the suspension force."""
    model = load_model("traditional", tyre_damping_n_s_per_m=500.0, constant_motion_ratio=True)  # K_WHEEL below
    built = build_quarter_car_diagram(model, export_road_input=True, log_signals=())
    ctx = built.diagram.CreateDefaultContext()
    forces_ctx = built.forces.GetMyContextFromRoot(ctx)
    c0 = (MS + MU) * G / KT
    tyre = built.layout.tyre_indices[0]
    for road, road_rate, z_u, v_u in [(-0.1, 0.0, 0.0, 0.0), (0.0, -5.0, 0.0, 0.0), (0.0, 0.0, c0 + 1e-4, 3.0),
                                      (0.0, 0.0, 0.9 * c0, 5.0)]:
        built.diagram.get_input_port(0).FixValue(ctx, [road, road_rate])
        ctx.SetContinuousState([0.0, z_u, 0.0, v_u])
        assert built.forces.GetOutputPort("element_forces").Eval(forces_ctx)[tyre] == 0.0
    # in contact, damped: k_t c + c_t c'
    built.diagram.get_input_port(0).FixValue(ctx, [0.0, 0.1])
    ctx.SetContinuousState([0.0, 0.0, 0.0, 0.0])
    assert built.forces.GetOutputPort("element_forces").Eval(forces_ctx)[tyre] == pytest.approx(KT * c0 + 500.0 * 0.1)
    # off the road: the wheel falls freely under gravity and the suspension force (linear, inside the stops)
    z_u = c0 + 0.01
    built.diagram.get_input_port(0).FixValue(ctx, [0.0, 0.0])
    ctx.SetContinuousState([0.0, z_u, 0.0, 0.0])
    a_u = built.diagram.EvalTimeDerivatives(ctx).CopyToVector()[3]
    assert a_u == pytest.approx((-(MS * G + K_WHEEL * z_u) - MU * G) / MU, rel=1e-12)


def test_wheel_leaves_a_road_that_drops_away():
    drop = BumpRoad(amplitude_m=-0.08, start_s=0.2, rise_s=0.02, flat_s=0.5, fall_s=0.1, duration_s=1.5)
    built = build_quarter_car_diagram(load_model("traditional"), drop, log_period_s=1e-3)
    sim = make_simulator(built.diagram, integrator="runge_kutta5", accuracy=1e-6, max_step_s=1e-3)
    set_rest(built, sim.get_mutable_context())
    sim.AdvanceTo(1.5)
    _, forces = built.log(sim.get_context(), "element_forces")
    tyre_force = forces[built.layout.tyre_indices[0]]
    assert np.min(tyre_force) >= -1e-9
    assert np.mean(tyre_force <= 1e-9) > 0.02  # some time in the air


def test_autodiff_conversion_and_linearize_with_the_road_input():
    built = build_quarter_car_diagram(load_model("traditional", constant_motion_ratio=True), export_road_input=True,
                                      log_signals=())
    ad = built.diagram.ToAutoDiffXd()
    assert ad.num_continuous_states() == 4
    ctx = built.diagram.CreateDefaultContext()
    built.diagram.get_input_port(0).FixValue(ctx, [0.0, 0.0])
    lin = Linearize(built.diagram, ctx, input_port_index=built.diagram.get_input_port(0).get_index(),
                    output_port_index=OutputPortSelection.kNoOutput)
    assert lin.A()[3, 1] == pytest.approx(-(KT + K_WHEEL) / MU)  # tyre and suspension on the wheel
    assert lin.A()[2, 1] == pytest.approx(K_WHEEL / MS)
    assert lin.B()[3, 0] == pytest.approx(KT / MU)  # the road through the tyre


def test_hub_driven_sprung_mass():
    built = build_hub_driven_diagram(load_model("traditional"), log_signals=("body_state",))
    assert built.model.body_names == ("sprung",) and built.model.excitation.node == "hub"
    assert [e.name for e in built.model.elements] == ["suspension", "strut_damper", "end_stops"]  # no tyre
    ctx = built.diagram.CreateDefaultContext()
    set_rest(built, ctx)
    assert np.max(np.abs(built.diagram.EvalTimeDerivatives(ctx).CopyToVector())) < 1e-10
    lin = Linearize(built.diagram, ctx, output_port_index=OutputPortSelection.kNoOutput)
    # only the sprung mass moves: omega^2 = K_wheel / m_s, K_wheel = MR^2 K + MR' f at rest (MR(z), exact)
    assert -lin.A()[1, 0] == pytest.approx(wheel_rate_at_rest(load_quarter_car_parameters("traditional")) / MS,
                                           rel=1e-6)


def test_the_hub_driven_car_follows_the_hub():
    """Seed 001 Sec. 6: with the hub driven by y = A sin(w t), the sprung mass obeys
    m_s z'' = F_s(y - z, y' - z') - m_s g (Eq. 10 without the tyre)."""
    params = load_quarter_car_parameters("dmax")
    built = build_hub_driven_diagram(load_model("dmax"), log_signals=())
    ctx = built.diagram.CreateDefaultContext()
    rng = np.random.default_rng(3)
    for _ in range(100):
        # |y - z| up to 0.11 m: past the stops, inside the linkage's fitted +/-130 mm
        A, f, phi, t = rng.uniform(0, 0.06), rng.uniform(0.1, 15.0), rng.uniform(0, 6.3), rng.uniform(0, 2)
        built.source.set_sine(ctx, amplitude_m=A, frequency_hz=f, phase_rad=phi)
        ctx.SetTime(t)
        zs, vs = rng.uniform(-0.05, 0.05), rng.uniform(-2, 2)
        ctx.SetContinuousState([zs, vs])
        w = 2 * math.pi * f
        y, vy = A * math.sin(w * t + phi), A * w * math.cos(w * t + phi)
        expected = seed001_eq10(params, [zs, y, vs, vy], [0.0, 0.0])[2]
        # MR(z) fitted to the exact solution within 2e-8 (see test_the_diagram_is_seed_001_eq_10)
        assert built.diagram.EvalTimeDerivatives(ctx).CopyToVector()[1] == pytest.approx(expected, rel=1e-6, abs=1e-4)


def test_bad_car_parameters_are_refused():
    with pytest.raises(ParameterError, match="unsprung_mass_kg"):
        load_model("traditional", unsprung_mass_kg=0.0)
    with pytest.raises(ParameterError, match="tyre_stiffness_n_per_m"):
        load_model("traditional", tyre_stiffness_n_per_m=-1.0)
    doc = model_document(load_model("traditional"))
    doc["bodies"][1]["mass_kg"] = 0.0
    with pytest.raises(ParameterError, match=r"bodies\[1\].*mass_kg"):
        parse_model_document(doc, "car.json")


def test_the_layout_refuses_what_it_cannot_place():
    """No analysis drops an element: one the quarter-car analyses cannot place is refused, named
    with its type; so are a third body and a suspension written bottom first."""
    car = load_model("dmax")
    with pytest.raises(InputError, match=r"element 'skyhook' \(viscous\) joins \['sprung', 'ground'\]"):
        quarter_car_layout(car.with_element(make_element("viscous", "skyhook", ("sprung", "ground"),
                                                         c_n_s_per_m=100.0)))
    flipped = car.with_element(car.element("strut_damper").renamed(between=("unsprung", "sprung")))
    with pytest.raises(InputError, match="'strut_damper'"):
        quarter_car_layout(flipped)
    assert quarter_car_layout(car.with_prescribed_body("unsprung")).hub_driven
    with pytest.raises(InputError, match="'two-mass-isolator'.*node 'road'.*'base'"):
        quarter_car_layout(load_model("two-mass-isolator"))  # the same network, an isolator on its base
    bad = car.with_(provenance={"quarter_car": {"motion_ratio": "0.75"}})
    with pytest.raises(InputError, match=r"provenance.quarter_car.motion_ratio"):
        quarter_car_layout(bad)
    lay = quarter_car_layout(car)
    assert (lay.sprung, lay.unsprung, lay.road) == ("sprung", "unsprung", "road")
    # MR at rest through the linkage (issue 19): dMax rests 9.7 mm below the linkage's design position
    assert lay.motion_ratio == pytest.approx(exact_linkage(exact_rest_travel(load_quarter_car_parameters("dmax")))[1],
                                             rel=1e-7)
    assert lay.wheel_travel_limit_m == pytest.approx(0.08)
    assert [e.name for e in lay.suspension] == ["suspension", "strut_damper", "end_stops"]
    assert [e.name for e in lay.tyre] == ["tyre"] and lay.suspension_type == "oblique_spring"


def test_sensor_terms_are_refused_not_dropped():
    """The quarter-car analyses read the bodies' motion, not the sensor channels: a sensor term would be
    silently left out, so the sweep rig, the road run and the comparison refuse it, naming it."""
    from qzs_drake.analyses.quarter_car_comparison import Settings, compare_models
    from qzs_drake.analyses.quarter_car_rig import quarter_car_rig
    from qzs_drake.analyses.ride_metrics import simulate_ride
    from qzs_drake.elements.sensor_gain import SensorGain

    car = load_model("dmax").with_sensor_term("chassis", SensorGain({"gain": 1.02}))
    match = r"sensor 'chassis' has a term of type 'sensor_gain'"
    with pytest.raises(InputError, match=match):
        quarter_car_rig(car)
    with pytest.raises(InputError, match=match):
        simulate_ride(car, BumpRoad(0.01, duration_s=0.5))
    with pytest.raises(InputError, match=match):
        compare_models({"dmax": car}, Settings(sweep=False, run_roads=False, bump=False))
