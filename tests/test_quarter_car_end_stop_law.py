"""The quarter car's end stops: the wheel rate is the derivative of the wheel force, stops included
(harmonic balance's Jacobian uses the elements' partials), checked by central differences of the
force law; the static curves carry the stops past their clearance."""

import numpy as np
import pytest

from qzs_drake.analyses.ride_metrics import static_characteristics
from qzs_drake.diagrams.quarter_car import quarter_car_layout
from qzs_drake.elements.base import ARRAY
from qzs_drake.params.model_file import load_model


def _wheel_force_and_rate(model, travel):
    springs = quarter_car_layout(model).suspension_springs
    zero = np.zeros(travel.shape)
    force = sum(e.force(ARRAY, e.values, travel, zero) for e in springs)
    rate = sum(e.partials(e.values, travel, zero)["D"] for e in springs)
    return force, rate


@pytest.mark.parametrize("name", ["traditional", "dmax"])
def test_wheel_rate_is_the_derivative_of_the_wheel_force_past_the_stops(name):
    model = load_model(name)
    stops = model.element("end_stops").law
    travel = np.array([0.0, 0.05, stops.bump.clearance_m + 0.004, stops.bump.clearance_m + 0.02,
                       -stops.rebound.clearance_m - 0.003, -stops.rebound.clearance_m - 0.012])
    h = 1e-7
    fd = (_wheel_force_and_rate(model, travel + h)[0] - _wheel_force_and_rate(model, travel - h)[0]) / (2 * h)
    np.testing.assert_allclose(_wheel_force_and_rate(model, travel)[1], fd, rtol=1e-6, atol=1e-3)
    # inside the stops they add nothing; past the bump stop by e they add k1 + 3 k3 e^2
    bare = model.without_element("end_stops")
    e = 0.02
    at = np.array([stops.bump.clearance_m + e])
    added = _wheel_force_and_rate(model, at)[1] - _wheel_force_and_rate(bare, at)[1]
    assert added[0] == pytest.approx(stops.bump.rate_n_per_m + 3 * stops.bump.progressive_n_per_m3 * e * e, rel=1e-12)
    inside = np.array([0.05])
    assert _wheel_force_and_rate(model, inside)[1][0] == pytest.approx(_wheel_force_and_rate(bare, inside)[1][0],
                                                                       rel=1e-15)
    # the static curves over a span past the stops: the same force and rate
    sc = static_characteristics(model, n_points=41, travel_m=stops.bump.clearance_m + 0.02)
    force, rate = _wheel_force_and_rate(model, sc.wheel_travel_m)
    np.testing.assert_allclose(sc.wheel_force_n, force, rtol=1e-12)
    np.testing.assert_allclose(sc.wheel_rate_n_per_m, rate, rtol=1e-12)
