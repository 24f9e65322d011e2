"""Quarter-car plant: rest at static equilibrium, Linearize against the 2-DOF closed form
(seed 001 Eqs. 16 and 18 corrected), the unilateral tyre, AutoDiff, the hub-driven plant."""

import math

import numpy as np
import pytest
from pydrake.systems.framework import OutputPortSelection
from pydrake.systems.primitives import Linearize

from qzs_drake.analyses.ride_metrics import linear_modes
from qzs_drake.diagrams.quarter_car import build_hub_driven_diagram, build_quarter_car_diagram, set_rest
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.params.quarter_car_params import load_quarter_car_parameters, with_overrides
from qzs_drake.physics.road_profiles import BumpRoad
from qzs_drake.systems.quarter_car_plant import (QuarterCarPlant, two_dof_approximate_frequencies_hz,
                                                 two_dof_natural_frequencies_hz)


def closed_form_modes_hz(ms, mn, k, p):
    """Roots of seed 001 Eq. 16, f1(W^2) = ms mn W^4 - [(p + k) ms + k mn] W^2 + p k, by numpy."""
    w2 = np.roots([ms * mn, -((p + k) * ms + k * mn), p * k])
    return sorted(np.sqrt(w2.real) / (2 * math.pi))


@pytest.mark.parametrize("name", ["traditional", "dmax", "paper"])
def test_at_rest_in_the_static_state(name):
    built = build_quarter_car_diagram(load_quarter_car_parameters(name), export_road_input=True, log_signals=())
    ctx = built.diagram.CreateDefaultContext()
    built.diagram.get_input_port(0).FixValue(ctx, [0.0, 0.0])
    assert np.max(np.abs(built.diagram.EvalTimeDerivatives(ctx).CopyToVector())) < 1e-10
    assert built.suspension.GetOutputPort("force").Eval(built.suspension.GetMyContextFromRoot(ctx))[0] == \
        pytest.approx(100.0 * 9.81)


def test_linearize_matches_the_2dof_closed_form_traditional():
    params = with_overrides(load_quarter_car_parameters("traditional"), damping_n_s_per_m=0.0)
    modes = linear_modes(params)
    k = 14200.0 * 0.74627 ** 2  # wheel rate MR^2 K
    expected = closed_form_modes_hz(100.0, 15.0, k, 80000.0)
    assert modes.undamped_frequencies_hz == pytest.approx(expected, rel=1e-6)
    # undamped: the eigenvalues of A themselves are the modes
    assert [m.frequency_hz for m in modes.modes] == pytest.approx(expected, rel=1e-6)
    assert two_dof_natural_frequencies_hz(100.0, 15.0, k, 80000.0) == pytest.approx(expected, rel=1e-12)
    # Eq. 18 (corrected: w2^2 = (p + k)/m_n) within 1 % for m_n/m_s = 0.15, k/p = 0.1
    assert two_dof_approximate_frequencies_hz(100.0, 15.0, k, 80000.0) == pytest.approx(expected, rel=0.01)
    # the seed's printed Eq. 18, w2^2 = p + k/m_n, is dimensionally wrong and far off
    assert math.sqrt(80000.0 + k / 15.0) / (2 * math.pi) > 3 * expected[1]


@pytest.mark.parametrize("name", ["dmax", "paper"])
def test_linearize_matches_the_closed_form_with_the_qzs_tangent_stiffness(name):
    params = load_quarter_car_parameters(name)
    mech = params.suspension.mechanism
    eq = mech.static_equilibrium(params.static_strut_load_n)
    k = params.motion_ratio ** 2 * eq.stiffness_n_per_m
    expected = closed_form_modes_hz(100.0, 15.0, k, 80000.0)
    assert linear_modes(params).undamped_frequencies_hz == pytest.approx(expected, rel=1e-6)


def test_damping_shows_in_the_linearisation():
    params = load_quarter_car_parameters("traditional")
    A = linear_modes(params).A
    c_wheel = 1312.0 * 0.74627 ** 2  # seed Eq. 24: c_t = c (dL/dz)^2
    assert -A[2, 2] * 100.0 == pytest.approx(c_wheel, rel=1e-9)
    assert A[3, 3] * 15.0 == pytest.approx(-c_wheel, rel=1e-9)


def test_tyre_never_pulls():
    plant = QuarterCarPlant(100.0, 15.0, 80000.0, 500.0)
    ctx = plant.CreateDefaultContext()
    plant.GetInputPort("suspension_force").FixValue(ctx, [981.0])
    c0 = plant.static_tyre_compression_m
    assert c0 == pytest.approx(115 * 9.81 / 80000.0)
    for road, road_rate, z_u, v_u in [(-0.1, 0.0, 0.0, 0.0), (0.0, -5.0, 0.0, 0.0), (0.0, 0.0, c0 + 1e-4, 3.0),
                                      (0.0, 0.0, 0.9 * c0, 5.0)]:
        plant.GetInputPort("road").FixValue(ctx, [road, road_rate])
        ctx.SetContinuousState([0.0, z_u, 0.0, v_u])
        ft = plant.GetOutputPort("tyre_force").Eval(ctx)[0]
        assert ft >= 0.0
        assert plant.GetOutputPort("dynamic_tyre_load").Eval(ctx)[0] == pytest.approx(ft - 115 * 9.81)
    # off the road: the wheel falls freely under gravity and the suspension force
    ctx.SetContinuousState([0.0, c0 + 0.01, 0.0, 0.0])
    plant.GetInputPort("road").FixValue(ctx, [0.0, 0.0])
    a_u = plant.GetOutputPort("accelerations").Eval(ctx)[1]
    assert a_u == pytest.approx((-981.0 - 15.0 * 9.81) / 15.0)


def test_wheel_leaves_a_road_that_drops_away():
    params = load_quarter_car_parameters("traditional")
    drop = BumpRoad(amplitude_m=-0.08, start_s=0.2, rise_s=0.02, flat_s=0.5, fall_s=0.1, duration_s=1.5)
    built = build_quarter_car_diagram(params, drop, log_period_s=1e-3)
    sim = make_simulator(built.diagram, integrator="runge_kutta5", accuracy=1e-6, max_step_s=1e-3)
    sim.AdvanceTo(1.5)
    _, tyre = built.log(sim.get_context(), "dynamic_tyre_load")
    tyre_force = tyre[0] + 115 * 9.81
    assert np.min(tyre_force) >= -1e-9
    assert np.mean(tyre_force <= 1e-9) > 0.02  # some time in the air


def test_autodiff_conversion_and_linearize_of_the_plant_alone():
    plant = QuarterCarPlant(100.0, 15.0, 80000.0)
    ad = plant.ToAutoDiffXd()
    assert ad.num_continuous_states() == 4
    ctx = plant.CreateDefaultContext()
    plant.GetInputPort("road").FixValue(ctx, [0.0, 0.0])
    plant.GetInputPort("suspension_force").FixValue(ctx, [981.0])
    lin = Linearize(plant, ctx, input_port_index=plant.GetInputPort("road").get_index(),
                    output_port_index=OutputPortSelection.kNoOutput)
    assert lin.A()[3, 1] == pytest.approx(-80000.0 / 15.0)  # tyre stiffness on the wheel
    assert lin.B()[3, 0] == pytest.approx(80000.0 / 15.0)


def test_hub_driven_sprung_mass():
    params = load_quarter_car_parameters("traditional")
    built = build_hub_driven_diagram(params, log_signals=("state",))
    ctx = built.diagram.CreateDefaultContext()
    set_rest(built, ctx)
    assert np.max(np.abs(built.diagram.EvalTimeDerivatives(ctx).CopyToVector())) < 1e-10
    lin = Linearize(built.diagram, ctx, output_port_index=OutputPortSelection.kNoOutput)
    # only the sprung mass moves: omega^2 = MR^2 K / m_s
    assert -lin.A()[1, 0] == pytest.approx(14200.0 * 0.74627 ** 2 / 100.0, rel=1e-9)


def test_bad_plant_parameters_are_refused():
    from qzs_drake.params.loading import ParameterError

    with pytest.raises(ParameterError, match="unsprung_mass_kg"):
        QuarterCarPlant(100.0, 0.0, 80000.0)
    with pytest.raises(ParameterError, match="tyre_stiffness_n_per_m"):
        QuarterCarPlant(100.0, 15.0, -1.0)
