"""No silent answers outside a model's range (issue 8 points 5, 6 and 8): range warnings in
every row, end stops on the quarter car, physical geometry bounds, a cubic solver that works
at any scale, and a simulation budget that reports where it gave up."""

import json
import math

import numpy as np
import pytest

from qzs_drake.analyses.validity import (disk_deflections_from_positions, disk_stack_warnings,
                                         excitation_warnings, quarter_car_warnings)
from qzs_drake.apps import compare, linearize, sweep
from qzs_drake.errors import ComputationError
from qzs_drake.params.model_file import load_model
from qzs_drake.params.loading import ParameterError, resolve_parameter_file
from qzs_drake.physics.polynomial import real_cubic_roots_closed_form

SHORT = ["--settle-periods", "2", "--record-periods", "4", "--max-periods", "10", "--quiet"]


# ------------------------------------------------------------------ disk stack
def test_disk_stack_warnings_name_tension_and_bottoming():
    # two disks, h0 0.705 mm each: flat at 1.41 mm, usable stroke flat + one cone height = 2.115 mm
    stack = load_model("seed-000").stack
    assert disk_stack_warnings(stack, np.array([0.2e-3, 1.0e-3, 2.1e-3])) == []  # around flat: the QZS range
    w = disk_stack_warnings(stack, np.array([-0.5e-3, 1.0e-3, 2.2e-3]))
    assert len(w) == 2 and "tension" in w[0] and "-0.5 mm" in w[0]
    assert "far past flat" in w[1] and "2.2 mm" in w[1] and "usable stroke 2.115 mm" in w[1]
    # one disk inverted by more than its cone height while the stack as a whole is in range
    disks = np.array([[1.5e-3, 0.3e-3]])
    w = disk_stack_warnings(stack, disks.sum(axis=1), disks)
    assert w == ["disk 1 far past flat: deflection up to 1.5 mm (flat at 0.705 mm, inverted by more than its "
                 "cone height): on its seat"]


def test_disk_deflections_from_logged_positions():
    # mass at -1.0 mm, node at -0.4 mm, base at 0: top disk 0.6 mm, bottom 0.4 mm, sum = D
    s = disk_deflections_from_positions([-1.0e-3], [[-0.4e-3]], [0.0])
    assert s == pytest.approx(np.array([[0.6e-3, 0.4e-3]]))


def test_sweep_rows_warn_when_the_stack_leaves_its_range(tmp_path, capsys):
    # issue 8 point 5: at c 0 and 3 mm pk-pk the deflection reached -2.9 mm with no warning
    out = tmp_path / "s.json"
    assert sweep.main(["seed-000", "--c-n-s-per-mm", "0", "--amplitude-mm-pk-pk", "3", "--freqs-hz", "10",
                       "--json", str(out), *SHORT]) == 0
    doc = json.loads(out.read_text())
    row = doc["rows"][0]
    assert any("stack in tension" in w for w in row["warnings"])
    assert any("stack far past flat" in w for w in row["warnings"])
    assert doc["warnings"] and "warning: stack in tension" in capsys.readouterr().err
    # the QZS operating point (11.2 kg sits near flat), small motion: in range, no warning
    assert sweep.main(["seed-000", "--mass-kg", "11.2", "--c-n-s-per-mm", "0.2", "--freqs-hz", "20",
                       "--json", str(out), *SHORT]) == 0
    assert json.loads(out.read_text())["rows"][0]["warnings"] == []


# --------------------------------------------------------------- quarter car
def test_end_stop_law_is_the_documented_progressive_elastomer():
    from qzs_drake.elements.base import ARRAY
    from qzs_drake.params.model_file import load_model

    element = load_model("traditional").element("end_stops")
    stops = element.law
    probe = np.array([-0.1, -0.09, -0.08, 0.0, 0.0799, 0.105, 0.11])  # the element's law is the documented one
    assert element.force(ARRAY, element.values, probe, np.zeros(7)) == pytest.approx(stops.force_n(probe), rel=1e-15)
    # bump: contact at 80 mm, F = 20 N/mm e + 0.3 N/mm^3 e^3; at 25 mm: 500 + 4687.5 N
    assert stops.force_n(0.080 + 0.025) == pytest.approx(20e3 * 0.025 + 0.3e9 * 0.025 ** 3)
    assert stops.force_n(0.105) == pytest.approx(5187.5)
    assert stops.force_n(0.0) == 0.0 and stops.force_n(0.0799) == 0.0 and stops.force_n(-0.0799) == 0.0
    # rebound pulls the body down: 40 N/mm e + 1.0 N/mm^3 e^3 at 10 mm past -80 mm
    assert stops.force_n(-0.090) == pytest.approx(-(40e3 * 0.01 + 1.0e9 * 0.01 ** 3))
    arr = stops.force_n(np.array([-0.09, 0.0, 0.105]))
    assert arr == pytest.approx([-1400.0, 0.0, 5187.5])


def test_end_stops_keep_a_large_bump_within_the_stops_usable_compression():
    from qzs_drake.analyses.ride_metrics import bump_test
    from qzs_drake.params.model_file import load_model

    p = load_model("traditional")
    with_stops = bump_test(p, 0.15, duration_s=4.0)
    without = bump_test(p.without_element("end_stops"), 0.15, duration_s=4.0)
    peak_with, peak_without = with_stops.record.travel_m.max(), without.record.travel_m.max()
    assert peak_without > 0.080 + 0.025  # 110.8 mm measured: past the 80 mm travel, unchecked
    assert 0.080 < peak_with < 0.080 + p.element("end_stops").law.bump.usable_compression_m
    assert peak_with < peak_without - 0.005
    assert any("beyond the +/-80 mm travel (no end stops" in w for w in without.metrics.warnings)
    assert not any("beyond its usable compression" in w for w in with_stops.metrics.warnings)
    assert any("tyre is off the ground" in w for w in with_stops.metrics.warnings)


def test_quarter_car_warnings_and_compare_row_warnings():
    from qzs_drake.params.model_file import load_model

    stops = load_model("dmax").element("end_stops").law
    w = quarter_car_warnings(np.array([0.0, 0.125]), 0.08, np.array([True, False]), stops)
    assert "45 mm into the stop, beyond its usable compression of 30 mm" in w[0]
    assert "off the ground 50 %" in w[1]
    assert excitation_warnings(1.0, 0.08, "sweep at 1000 mm")[0].startswith("sweep at 1000 mm: amplitude 1000 mm")
    # issue 8 point 5: a 1e5 kg sprung mass (124 m of sag) was tabulated without a word; its model is
    # refused now (the tyre would be compressed 12 m), and a 1e4 kg one (12.4 m of sag) is warned about
    with pytest.raises(ParameterError, match=r"'tyre'.preload_compression_m: must be <= 10"):
        load_model("traditional", sprung_mass_kg=1e5)
    heavy = load_model("traditional", sprung_mass_kg=1e4)
    settings = compare.settings_from_args(compare._parser().parse_args(["--amplitudes-mm", "5", "100"]))
    raw = {"sweep": {5.0: {}, 100.0: {}}, "road": {}, "bump": {"metrics": {"warnings": []}}}
    rows = compare.model_warnings(heavy, raw, settings, {})
    assert any("static sag 12.4 m" in r for r in rows)
    assert any(r.startswith("sweep at 100 mm") for r in rows) and not any(r.startswith("sweep at 5 mm") for r in rows)
    # the plots mark the curves whose row warns about them
    table = {"models": {"heavy": {"warnings": rows}}}
    # ... naming the cause (issue 18 item 2), under either spelling of the subject
    for subject in ("sweep at 100 mm", "sweep 100 mm"):
        assert compare._mark(table, "heavy", subject) == " [!] amplitude beyond the travel"
    assert compare._mark(table, "heavy", "sweep at 5 mm") == compare._mark(table, "heavy", "sweep 5 mm") == ""
    # a warning no cause names keeps the general mark
    assert compare._mark({"models": {"x": {"warnings": ["bump: something odd"]}}}, "x", "bump") == compare.WARNING_MARK


# -------------------------------------------------------- geometry (point 8)
@pytest.mark.parametrize("key, value, match", [
    ("thickness_mm", 1000.0, r"springs\[0\]\.thickness_mm: 1000 mm must be smaller than the annulus width"),
    ("cone_height_mm", 7.0, r"springs\[0\]\.cone_height_mm: 7 mm must be smaller"),
    ("inner_diameter_mm", 40.0, "must exceed inner_diameter_mm"),
    ("outer_diameter_mm", 1e9, r"outer_diameter_mm: must be <= 10000"),
])
def test_absurd_geometry_is_refused_naming_the_key(tmp_path, capsys, key, value, match):
    data = json.loads(resolve_parameter_file("seed-000", "qzs-disk-stack/1").read_text())
    data["stack"]["springs"][0][key] = value
    path = tmp_path / "absurd.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ParameterError, match=match):
        load_model(path)
    assert linearize.main([str(path)]) == 2
    assert "absurd.json" in capsys.readouterr().err


@pytest.mark.parametrize("scale", [10.0 ** k for k in range(-12, 13, 3)])
def test_closed_form_cubic_matches_numpy_at_any_scale(scale):
    rng = np.random.default_rng(int(-math.log10(scale) + 20))
    for _ in range(50):
        roots = np.sort(rng.uniform(-1, 1, 3)) * scale
        lead = rng.uniform(0.1, 10.0) * scale ** rng.uniform(-2, 2)
        coeffs = lead * np.poly(roots)
        got = real_cubic_roots_closed_form(*coeffs)
        ref = np.sort(np.roots(coeffs).real)
        if len(got) == 3:
            assert np.max(np.abs(np.sort(got) - ref)) <= 1e-7 * scale
        else:  # nearly double roots may merge; the one reported root is one of them
            assert np.min(np.abs(ref - got[0])) <= 1e-4 * scale
    one = real_cubic_roots_closed_form(1.0, 0.0, 0.0, -scale ** 3)  # x^3 = s^3 (p*p*p/27 underflowed)
    assert one == pytest.approx([scale], rel=1e-12)


# ------------------------------------------------------------ budget (point 6)
def test_budget_stops_a_simulation_that_crawls_and_reports_time_and_state():
    from qzs_drake.analyses.rig_harmonic import harmonic_rig
    from qzs_drake.diagrams.simulation import SimulationBudget, advance_to, make_simulator

    rig = harmonic_rig(load_model("seed-000"))
    sim = make_simulator(rig.simulator.get_system(), accuracy=1e-6, max_step_s=1e-2,
                         budget=SimulationBudget(max_steps_per_simulated_s=50.0, window_steps=200))
    rig.simulator = sim
    rig.initialize()
    rig.set_excitation(10.0, 0.25e-3, 0.0)
    with pytest.raises(ComputationError, match=r"isolator: gave up at t = [0-9.]+ s \(target 5 s\), state \[") as info:
        advance_to(sim, 5.0, "isolator")
    assert "step budget exceeded" in str(info.value)
    assert 0 < sim.get_context().get_time() < 5.0


def test_quarter_car_sweeps_carry_range_warnings_per_frequency():
    from qzs_drake.analyses.quarter_car_comparison import _sweep_warnings
    from qzs_drake.analyses.quarter_car_rig import quarter_car_rig, split_travel
    from qzs_drake.params.model_file import load_model

    rig = quarter_car_rig(load_model("dmax"))

    def check(rig, record):  # the range warnings, and the travel extremes the stroke row reads (issue 19)
        return split_travel(rig.range_check(record))

    assert check(rig, {"travel_m": np.array([0.0, 0.05])}) == ([], (0.0, 0.05))
    w, extremes = check(rig, {"travel_m": np.array([-0.1, 0.0, 0.125])})
    assert len(w) == 2 and "45 mm into the stop" in w[0] and "20 mm into the stop" in w[1]
    assert extremes == (-0.1, 0.125)
    # from the monitored samples themselves: travel = hub - chassis
    assert check(rig, {"wheel_m": np.array([0.0, 0.125]), "chassis_m": np.array([0.0, 0.0])})[0] == [w[0]]
    road = quarter_car_rig(load_model("dmax"), excitation="road")  # the tyre's own law on the samples
    state = np.array([[0.0, 0.0, 0.0, 0.0], [0.0, 0.05, 0.0, 0.0]])  # z_s, z_u, v_s, v_u
    lifted, _ = check(road, {"body_state": state, "road": np.zeros((2, 3))})
    assert lifted == ["the tyre is off the ground 50 % of the time (no road holding then)"]
    curves = [{"frequency_hz": [1.0, 2.0, 3.0], "direction": "up", "warnings": [[], w, w]}]
    lines = _sweep_warnings(curves, "sweep at 50 mm")
    assert len(lines) == 2 and lines[0].startswith("sweep at 50 mm: wheel travel reaches 125 mm in bump")
    assert lines[0].endswith("(at 2 Hz up and at 1 more frequencies)")
