"""The quarter car's end stops: the wheel rate is the derivative of the wheel force, stops included
(harmonic balance's Jacobian uses it), checked by central differences of the force law."""

from dataclasses import replace

import numpy as np
import pytest

from qzs_drake.params.quarter_car_params import load_quarter_car_parameters
from qzs_drake.systems.suspension_elements import suspension_from_params


@pytest.mark.parametrize("name", ["traditional", "dmax"])
def test_wheel_rate_is_the_derivative_of_the_wheel_force_past_the_stops(name):
    params = load_quarter_car_parameters(name)
    assert params.end_stops is not None
    element = suspension_from_params(params)
    stops = params.end_stops
    travel = np.array([0.0, 0.05, stops.bump.clearance_m + 0.004, stops.bump.clearance_m + 0.02,
                       -stops.rebound.clearance_m - 0.003, -stops.rebound.clearance_m - 0.012])
    h = 1e-7
    fd = (element.wheel_force_n(travel + h) - element.wheel_force_n(travel - h)) / (2 * h)
    np.testing.assert_allclose(element.wheel_rate_n_per_m(travel), fd, rtol=1e-6, atol=1e-3)
    # inside the stops they add nothing; past the bump stop by e they add k1 + 3 k3 e^2
    bare = suspension_from_params(replace(params, end_stops=None))
    e = 0.02
    added = element.wheel_rate_n_per_m(stops.bump.clearance_m + e) - bare.wheel_rate_n_per_m(stops.bump.clearance_m + e)
    assert added == pytest.approx(stops.bump.rate_n_per_m + 3 * stops.bump.progressive_n_per_m3 * e * e, rel=1e-12)
    assert element.wheel_rate_n_per_m(0.05) == pytest.approx(bare.wheel_rate_n_per_m(0.05), rel=1e-15)
