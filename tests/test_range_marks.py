"""Marks that say what they mean (issue 18 item 2): a number from a run that left the model's range
is marked with its cause (tyre lift-off, stop contact, stack on its seats ...) in the compare table,
its JSON and the plots' legends alike; the footnote explains each cause; every warning the range
checks can write names a cause."""

import json

import numpy as np
import pytest
from matplotlib.figure import Figure

from qzs_drake.analyses.validity import excitation_warnings, quarter_car_warnings
from qzs_drake.elements.disk_stack import disk_stack_warnings
from qzs_drake.params.model_file import load_model


def _producers_texts():
    """(expected cause, text) for the range warnings the elements and validity checks write, made by
    calling them with records outside the range."""
    seed, dmax, two = load_model("seed-000"), load_model("dmax"), load_model("two-mass-isolator")
    stack = seed.element("stack")
    D = np.array([-1e-3, 0.5e-3, 3e-3])
    out = [("stack lift-off", w) for w in stack.range_warnings(D) if "tension" in w]
    out += [("stack on its seats", w) for w in stack.range_warnings(D) if "past flat" in w]
    contact = stack.contact_warnings(D)
    out += [("stack on its seats", w) for w in contact if "seat" in w]
    out += [("stack lift-off", w) for w in contact if "lifts off" in w]
    s = np.array([[-0.2e-3, 0.2e-3], [1.6e-3, 0.7e-3]])  # disk 1 in tension, then far past flat
    per_disk = disk_stack_warnings(seed.stack, np.array([0.0, 2.3e-3]), s)
    out += [("disk in tension", w) for w in per_disk if w.startswith("disk") and "tension" in w]
    out += [("stack on its seats", w) for w in per_disk if w.startswith("disk") and "past flat" in w]
    far = np.array([-0.3, 0.0, 0.3])
    out += [("stop contact", w) for w in dmax.element("end_stops").range_warnings(far)]
    out += [("spring lift-off", w) for e in two.elements_of_type("linear_spring") for w in e.range_warnings(far)]
    out += [("tyre lift-off", w) for w in dmax.element("tyre").orbit_verdict(np.array([-0.05, 0.01, 0.02]),
                                                                               np.zeros(3)).warnings]
    out += [("tyre lift-off", w) for w in quarter_car_warnings([0.0, 0.01], 0.08, tyre_loaded=[True, False],
                                                               what="road iso_E_15mps")]
    out += [("travel beyond the limit", w) for w in quarter_car_warnings([0.0, 0.1], 0.08, what="bump")]
    out += [("amplitude beyond the travel", w) for w in excitation_warnings(0.1, 0.08, "sweep at 100 mm")]
    return out


def _every_elements_texts():
    """The range warnings of every element of every shipped model, on a record far outside any range."""
    from qzs_drake.params.model_file import shipped_models

    far = np.array([-0.3, 0.0, 0.3])
    texts = []
    for name in shipped_models():
        for e in load_model(name).elements:
            texts += [(f"{name}: {e.TYPE} {e.name}", w) for w in e.range_warnings(far)]
            texts += [(f"{name}: {e.TYPE} {e.name}", w) for w in e.orbit_verdict(far, np.zeros(3)).warnings]
    return texts


def test_every_range_warning_names_its_cause():
    from qzs_drake.plotting.marks import UNCLASSIFIED, warning_cause

    texts = _producers_texts()
    assert len({cause for cause, _ in texts}) >= 8 and all(text for _, text in texts)
    for cause, text in texts:
        assert warning_cause(text) == cause, text
    elements = _every_elements_texts()
    assert len(elements) >= 5
    for where, text in elements:  # a new element's warning must name a cause too
        assert warning_cause(text) != UNCLASSIFIED, (where, text)
    assert warning_cause("something new and strange") == UNCLASSIFIED


def _row(road_warnings=(), sweep_warning=None):
    """A hand-written compare row (the JSON's shape): a road whose tyre left the ground, a sweep
    whose resonance point went into the stops."""
    warnings = [f"road iso_E_15mps: {w}" for w in road_warnings]
    point = [[], [sweep_warning] if sweep_warning else []]
    if sweep_warning:
        warnings.append(f"sweep at 50 mm: {sweep_warning} (at 15 Hz up)")
    return {"equilibrium_stiffness_n_per_mm": 1.0, "equilibrium_strut_stiffness_n_per_mm": 1.0,
            "minimum_strut_stiffness_n_per_mm": 1.0, "qzs_band_wheel_travel_mm": None,
            "other_stable_equilibria_wheel_travel_mm": [], "linear_frequencies_hz": [1.0],
            "resonance": {"50": {"frequency_hz": 14.9, "peak": 4.0, "direction": "up"}},
            "transmissibility": [{"amplitude_mm": 50.0, "direction": "up", "frequency_hz": [1.0, 15.0],
                                  "warnings": point}],
            "road_attenuation": {"iso_E_15mps": 0.13}, "bump_attenuation": None,
            "returns_to_equilibrium_after_bump": None, "bump": None, "comfort_wk_rms_m_s2": 0.9,
            "comfort_class": "uncomfortable", "suspension_travel_rms_mm": 20.0, "tyre_load_rms_n": 900.0,
            "primary_road": "iso_E_15mps", "roads": {}, "warnings": warnings}


TYRE = "the tyre is off the ground 17.8 % of the time (no road holding then)"
STOP = ("wheel travel reaches 93 mm in bump (compression), 13 mm into the stop, beyond its usable compression "
        "of 10 mm (the elastomer would be solid; outside the model's range)")


def test_the_table_marks_road_rows_with_their_cause_and_explains_it():
    from qzs_drake.analyses.quarter_car_comparison_result import format_table

    table = format_table({"models": {"dmax": _row([TYRE], STOP), "clean": _row()}})
    lines = table.splitlines()
    road = next(line for line in lines if line.startswith("attenuation iso_E_15mps"))
    assert "0.130 (!) tyre lift-off" in road and road.count("(!)") == 1  # the clean model unmarked
    resonance = next(line for line in lines if line.startswith("resonance @50 mm"))
    assert "(!) stop contact" in resonance
    comfort = next(line for line in lines if line.startswith("comfort Wk rms"))
    assert "(!) tyre lift-off" in comfort  # of the primary road
    foot = [line for line in lines if line.startswith("(!)")]
    assert len(foot) == 1 and "left the model's range" in foot[0]
    assert "tyre lift-off = the tyre left the ground" in foot[0] and "stop contact = " in foot[0]


def test_the_json_marks_name_the_causes():
    from qzs_drake.analyses.quarter_car_comparison_result import model_marks

    marks = model_marks(_row([TYRE], STOP))
    assert marks == {"resonance 50 mm": ["stop contact"], "sweep 50 mm": ["stop contact"],
                     "road iso_E_15mps": ["tyre lift-off"]}
    assert model_marks(_row()) == {}


def test_the_plot_legends_name_the_causes():
    from qzs_drake.plotting.frequency_response import plot_sweep
    from qzs_drake.plotting.ride import plot_time_histories, warning_mark

    doc = {"models": {"dmax": dict(_row([TYRE], STOP)), "clean": _row()}}
    assert warning_mark(doc, "dmax", "road iso_E_15mps") == " [!] tyre lift-off"
    assert warning_mark(doc, "dmax", "sweep 50 mm") == " [!] stop contact"
    assert warning_mark(doc, "clean", "road iso_E_15mps") == ""
    axes = Figure().subplots(3, 1)
    h = {"t_s": [0, 1], "a_s_m_s2": [0, 1], "a_u_m_s2": [1, 0], "travel_m": [0, 0.01]}
    plot_time_histories({"dmax": h}, "t", axes=axes, marks={"dmax": warning_mark(doc, "dmax", "road iso_E_15mps")})
    assert axes[2].get_lines()[0].get_label() == "dmax [!] tyre lift-off"
    rows = [{"frequency_hz": f, "direction": "up", "periodic_at_forcing_period": True,
             "warnings": [w] if w else [],
             "transmissibility_db": {"first_harmonic": 0.0, "peak_to_peak": 0.0, "rms": 0.0}}
            for f, w in ((4.0, None), (6.0, "stack far past flat: ... the disks are on their seats (...)"),
                         (8.0, "stack in tension: deflection down to -1 mm (< 0): the mass lifted off the stack"))]
    ax = plot_sweep({"rows": rows}, ax=Figure().add_subplot())
    assert "outside the model's range: stack on its seats, stack lift-off" in [ln.get_label() for ln in ax.get_lines()]


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    """traditional and dmax on the rough road of the issue (the tyre leaves the ground)."""
    from qzs_drake.apps.compare import main

    out = tmp_path_factory.mktemp("cmp")
    js = out / "c.json"
    assert main(["traditional", "dmax", "--no-sweep", "--no-bump", "--roads", "iso_E_15mps", "--road-length-m", "150",
                 "--jobs", "2", "--out", str(out / "plots"), "--json", str(js), "-q"]) == 0
    return json.loads(js.read_text()), out / "plots"


def test_a_real_comparison_marks_what_its_warnings_say(compared):
    from qzs_drake.analyses.quarter_car_comparison_result import format_table
    from qzs_drake.plotting.marks import warning_causes

    doc, _ = compared
    table = format_table(doc)
    for name, m in doc["models"].items():
        road_warnings = [w for w in m["warnings"] if w.startswith("road iso_E_15mps")]
        assert m["marks"].get("road iso_E_15mps", []) == warning_causes(road_warnings), name
    lifted = [n for n, m in doc["models"].items() if "tyre lift-off" in m["marks"].get("road iso_E_15mps", [])]
    assert lifted  # the case: the tyre is off the ground on this road
    road = next(line for line in table.splitlines() if line.startswith("attenuation iso_E_15mps"))
    assert road.count("(!) tyre lift-off") == len(lifted)


def test_marks_docstring_examples():
    import doctest

    from qzs_drake.plotting import marks

    result = doctest.testmod(marks, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
