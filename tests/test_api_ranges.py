"""Issue 18 item 9: the public entry points of the physics and analyses layers check their arguments
(one home, ``qzs_drake.checks``): a finite number of the right unit's plausible range, lists and
arrays where a law is vectorised, the culprit and its bound named; AutoDiffXd passes unchecked."""

import json
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from qzs_drake.checks import ParameterError, RangeWarning, finite_number, finite_values
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack, NoEquilibriumError
from qzs_drake.physics.two_disk_node import solve_two_disk_node

SEED = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200, force_form="seed")
LAWS = ("force_n", "stiffness_n_per_m", "force_with_stop_n", "stiffness_with_stop_n_per_m", "stop_force_n",
        "stop_stiffness_n_per_m")


def _closed_form(s):
    """Almen-Laszlo in the seed's form, written out here (seed 000 Appendix E), for s in m."""
    E, a, b, t, h = 200e9, 34.5e-3 / 2, 22.4e-3 / 2, 0.5e-3, 0.705e-3
    alpha = a / b
    M = ((alpha + 1) / (alpha - 1) - 2 / math.log(alpha)) * t
    N = t ** 3 * math.log(alpha) / 6
    return E * math.pi / a ** 2 * (alpha / (alpha - 1)) ** 2 * s * ((h - s) * (h - s / 2) * M + N)


# ------------------------------------------------------------------ ConedDisk
@pytest.mark.parametrize("law", LAWS)
def test_mm_passed_as_m_is_said_naming_the_argument_and_its_bound(law):
    with pytest.warns(RangeWarning) as record:
        getattr(SEED, law)(0.675)  # 0.675 mm meant; 2.84e11 N without a word before
    assert len(record) == 1
    msg = str(record[0].message)
    assert msg.startswith("deflection_m: 0.675 m (675 mm) is above the disk's geometric range")
    b = (34.5 - 22.4) / 2
    assert f"{0.705 - b:.6g} .. {0.705 + b:.6g} mm" in msg and "mm passed as m? (0.675 mm is 0.000675 m)" in msg
    assert record[0].filename == __file__  # the warning points at the caller
    with pytest.warns(RangeWarning) as record:
        getattr(SEED, law)(8e-3)  # just past the range: no unit slip suggested
    assert "mm passed as m" not in str(record[0].message)


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("bad", [float("nan"), math.inf, -math.inf, "0.5e-3", None, True, 1j])
def test_non_numbers_and_non_finite_deflections_are_refused(law, bad):
    with pytest.raises(ParameterError, match=r"^deflection_m: must be a finite number"):
        getattr(SEED, law)(bad)


def test_lists_and_arrays_are_vectorised_and_their_bad_element_named():
    s = [1e-4, 2e-4]  # a bare TypeError before
    np.testing.assert_allclose(SEED.force_n(s), [_closed_form(v) for v in s], rtol=1e-12)
    np.testing.assert_allclose(SEED.force_n(np.array(s)), SEED.force_n(s), rtol=0)
    assert isinstance(SEED.force_n(1e-4), float)
    np.testing.assert_allclose(SEED.force_n([[1e-4], [2e-4]]), [[_closed_form(1e-4)], [_closed_form(2e-4)]])
    with pytest.raises(ParameterError, match=r"^deflection_m\[1\]: must be a finite number, got nan"):
        SEED.force_n([1e-4, float("nan")])
    with pytest.warns(RangeWarning, match=r"^deflection_m\[2\]: 0.5 m \(500 mm\) is above"):
        SEED.force_with_stop_n(np.array([1e-4, 2e-4, 0.5]))
    with pytest.raises(ParameterError, match=r"^deflection_m: must be a finite number or an array of them"):
        SEED.force_n(["1e-4"])


def test_outside_the_seated_range_warns_naming_the_bound():
    with pytest.warns(RangeWarning, match=r"^deflection_m: -0.0001 m \(-0.1 mm\) is below"):
        SEED.force_n(-1e-4)
    with pytest.warns(RangeWarning, match=r"force_with_stop_n"):
        SEED.force_n(SEED.stop_deflection_m + 0.1e-3)  # the law without its seat, past the seat
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        SEED.force_with_stop_n(SEED.stop_deflection_m + 0.1e-3)  # on the seat: what the law with the stop is for
        SEED.force_n([0.0, SEED.stop_deflection_m])  # the whole seated range, bounds included
        SEED.force_n(-1e-9)  # within the tolerance (1e-3 h0) of a bound


def test_autodiff_passes_through_unchecked_with_its_derivative():
    from pydrake.autodiffutils import AutoDiffXd

    s = AutoDiffXd(0.5e-3, [1.0])
    F = SEED.force_with_stop_n(s)
    assert F.value() == pytest.approx(_closed_form(0.5e-3), rel=1e-12)
    assert F.derivatives()[0] == pytest.approx(SEED.stiffness_n_per_m(0.5e-3), rel=1e-12)


def test_force_arguments_are_checked():
    with pytest.raises(ParameterError, match="^force_n: must be a finite number"):
        SEED.deflections_at_force_m(float("nan"))
    with pytest.raises(ParameterError, match="^force_n: must be a finite number"):
        SEED.deflections_at_force_with_stop_m("50")
    with pytest.raises(ParameterError, match="^deflection_m: must be a finite number"):
        SEED.stop_energy_j(float("nan"))


@settings(max_examples=60, deadline=None)
@given(st.floats(allow_nan=False, min_value=-1e30, max_value=1e30) | st.sampled_from([math.nan, math.inf, -math.inf]))
def test_any_float_is_answered_or_refused_by_name(s):
    b = (SEED.outer_diameter_m - SEED.inner_diameter_m) / 2
    if not math.isfinite(s):
        with pytest.raises(ParameterError, match="^deflection_m: must be a finite number"):
            SEED.force_with_stop_n(s)
        return
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always", RangeWarning)
        F = SEED.force_with_stop_n(s)
    inside = SEED.cone_height_m - b <= s <= SEED.cone_height_m + b
    said = [str(w.message) for w in record]
    if not inside:
        assert len(said) == 1 and said[0].startswith("deflection_m: ") and "geometric range" in said[0]
    elif s >= -1e-3 * SEED.cone_height_m:
        assert not said and math.isfinite(F)


# ------------------------------------------------------------------ DiskStack and the node
STACK = DiskStack([SEED, SEED])


def test_enumerate_states_refuses_a_negative_compression():
    with pytest.raises(ParameterError, match=r"^total_deflection_m: .*does not pull"):
        STACK.enumerate_states(-1e-3)  # a pulling force before
    with pytest.raises(ParameterError, match=r"^total_deflection_m: must be a finite number"):
        STACK.enumerate_states("1e-3")
    with pytest.warns(RangeWarning, match=r"^total_deflection_m: 2 m \(2000 mm\) is above the stack's geometric"):
        STACK.enumerate_states(2.0)
    assert STACK.enumerate_states(0.0)[0].force_n == 0.0
    one = DiskStack([SEED])
    with pytest.raises(ParameterError, match="does not pull"):
        one.enumerate_states(-1e-4)
    three = DiskStack([SEED] * 3)
    with pytest.raises(ParameterError, match="does not pull"):
        three.enumerate_states(-1e-4)


def test_stack_loads_and_lengths_are_checked():
    with pytest.raises(ParameterError, match=r"^force_n: must be a finite number"):
        STACK.equilibria_for_load(float("nan"))
    with pytest.raises(ParameterError, match=r"^force_n: must be >= 0 N"):
        STACK.equilibria_for_load(-10.0)
    with pytest.raises(NoEquilibriumError, match="does not pull"):
        STACK.stable_equilibria_for_load(-10.0)
    with pytest.raises(ParameterError, match=r"^max_deflection_m: must be > 0 m"):
        STACK.stable_equilibria_for_load(100.0, max_deflection_m=-1.0)
    with pytest.raises(ParameterError, match=r"^max_deflection_m"):
        STACK.force_deflection_branches(float("inf"))
    with pytest.raises(ParameterError, match=r"^threshold_n_per_m: must be > 0"):
        STACK.qzs_band(0.0)
    with pytest.raises(ParameterError, match=r"^total_deflections_m\[1\]: must be a finite number"):
        STACK.track_path([1e-3, float("nan")])
    with pytest.raises(ParameterError, match=r"^total_deflection_m: must be a finite number"):
        STACK.track_state(float("nan"))
    with pytest.raises(ParameterError, match=r"^disk_deflections_m: expected 2"):
        STACK.state_from_disk_deflections([1e-3])
    with pytest.warns(RangeWarning, match=r"^disk_deflections_m\[0\]: 0.5 m"):
        STACK.state_from_disk_deflections([0.5, 1e-3])
    with pytest.raises(ParameterError, match=r"^total_deflection_m\[1\]: must be a finite number"):
        solve_two_disk_node(SEED, SEED, [1e-3, float("nan")])


def test_the_bonded_path_stays_available_for_the_simulation():
    # track_path follows the bonded law (a calibration's loading path starts below 0): no refusal there
    states = STACK.track_path([-0.2e-3, 0.0, 0.5e-3])
    assert states[0].force_n < 0.0 and states[2].force_n > 0.0


# ------------------------------------------------------------------ the state space
@pytest.fixture(scope="module")
def state_space():
    from qzs_drake.analyses.linearization import linearize_disk_stack
    from qzs_drake.params.model_file import load_model

    return linearize_disk_stack(load_model("seed-000")).state_space


@pytest.mark.parametrize("bad,match", [
    ("7", r"^frequency_hz: must be a finite number.*'7' \(str\)"),
    ([-7.62], r"^frequency_hz\[0\]: must be > 0 Hz, got -7.62"),
    ([float("nan")], r"^frequency_hz\[0\]: must be a finite number, got nan"),
    (0.0, r"^frequency_hz: must be > 0 Hz"),
    ([1.0, math.inf], r"^frequency_hz\[1\]: must be a finite number"),
])
def test_transmissibility_refuses_bad_frequencies(state_space, bad, match):
    with pytest.raises(ParameterError, match=match):
        state_space.transmissibility(bad)
    with pytest.raises(ParameterError, match=match):
        state_space.transmissibility_db(bad)


def test_frequency_response_refuses_bad_frequencies_and_accepts_zero(state_space):
    with pytest.raises(ParameterError, match=r"^frequency_hz\[0\]: must be >= 0 Hz"):
        state_space.frequency_response([-1.0], "external_force_n", "travel_m")
    assert np.isfinite(state_space.frequency_response(0.0, "external_force_n", "travel_m"))
    assert state_space.transmissibility([7.62]).shape == (1,)


# ------------------------------------------------------------------ model files
def test_effect_parameters_of_a_model_file_are_bounded(tmp_path):
    """Loaded before issue 15 (``sensor_delay.delay_ms: -1``); qzs-model/1 bounds every parameter by its
    element, and the older calibrated format goes through the same elements."""
    from qzs_drake.params.model_file import load_model, model_document

    doc = model_document(load_model("seed-000"), {})
    doc["sensors"][1]["terms"] = [{"type": "sensor_delay", "delay_ms": -1}]
    path = tmp_path / "model.json"
    path.write_text(json.dumps(doc, indent=1))
    with pytest.raises(ParameterError, match=r"sensors\[1\]\.terms\[0\]\.delay_ms: must be >= 0"):
        load_model(str(path))
    old = {"schema": "qzs-calibrated-model/1", "name": "rig", "mass_kg": 1.3,
           "spring": {"model": "linear", "k_n_per_mm": 1.19}, "damping": {"model": "viscous", "c_n_s_per_mm": 0.006},
           "effects": {"sensor_delay": {"delay_ms": -1}}}
    path = tmp_path / "old.json"
    path.write_text(json.dumps(old))
    with pytest.raises(ParameterError, match="delay"):
        load_model(str(path))


# ------------------------------------------------------------------ the checks themselves
@settings(max_examples=100, deadline=None)
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(), st.text(max_size=5),
                 st.none(), st.booleans(), st.lists(st.floats(allow_nan=True), max_size=4)))
def test_finite_values_answers_or_names_the_argument(value):
    try:
        out = finite_values(value, "x_m", low=0.0, low_inclusive=True)
    except ParameterError as exc:
        assert str(exc).startswith("x_m")
        return
    arr = np.atleast_1d(out)
    assert np.all(np.isfinite(arr)) and np.all(arr >= 0.0)
    assert not isinstance(value, (str, bool)) and value is not None


def test_finite_number_accepts_numpy_scalars_and_refuses_arrays():
    assert finite_number(np.float32(2.5), "x") == 2.5
    assert finite_number(np.array(3.0), "x") == 3.0
    with pytest.raises(ParameterError, match="^x: must be a finite number"):
        finite_number(np.array([1.0, 2.0]), "x")


def test_the_checks_module_examples():
    import doctest

    import qzs_drake.checks

    result = doctest.testmod(qzs_drake.checks, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 4 and result.failed == 0


def test_linearize_checks_its_operating_point():
    from qzs_drake.analyses.linearization import linearize, modes_from_state_matrix
    from qzs_drake.params.model_file import load_model

    with pytest.raises(ParameterError, match="^excitation_position_m: must be a finite number"):
        linearize(load_model("seed-000"), excitation_position_m=float("nan"))
    with pytest.raises(ParameterError, match=r"^A\[0, 1\]: must be a finite number"):
        modes_from_state_matrix([[0.0, float("inf")], [-1.0, 0.0]])
