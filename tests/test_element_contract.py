"""The contract every element and every shipped model keeps (issue 15 point 6):

* the Drake stepped sine and harmonic balance agree within 0.05 dB (first harmonic, stable
  period-1 points, three frequencies);
* ``Linearize`` agrees with finite differences (tests/test_rig_diagram.py, every element);
* the JSON round trip is exact (tests/test_elements.py, tests/test_rig_model.py);
* a calibration candidate exists, or the element is marked prediction-only
  (tests/test_elements.py::test_every_calibration_name_is_an_effect_or_none).

Each element is exercised in a rig where it matters: a case per element type (and per sensor
term), plus every shipped model.  A new element adds its case here; the first test fails until
it does.
"""

from __future__ import annotations

import pytest

from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows
from qzs_drake.analyses.rig_harmonic import harmonic_rig
from qzs_drake.analyses.stepped_sine import SweepSettings, stepped_sine_sweep
from qzs_drake.elements.registry import element_types, make_element, sensor_term_types
from qzs_drake.elements.sensor_delay import SensorDelay
from qzs_drake.elements.sensor_gain import SensorGain
from qzs_drake.params.model import isolator
from qzs_drake.params.model_file import load_model, shipped_models

AGREE_DB = 0.05
BETWEEN = ("mass", "base")


def _spring_rig(*extra, k=2.0e4, mass=2.0, c=30.0):
    return isolator("case", mass, [make_element("linear_spring", "spring", BETWEEN, stiffness_n_per_m=k),
                                   make_element("viscous", "damper", BETWEEN, c_n_s_per_m=c), *extra])


def _seed(*extra, **overrides):
    model = load_model("seed-000", mass_kg=11.2, c_n_s_per_m=200.0, **overrides)
    for e in extra:
        model = model.with_element(e)
    return model


#: name -> (model factory, base amplitude m 0-pk, three frequencies Hz, harmonics)
CASES = {
    "disk_stack": (lambda: _seed(), 0.25e-3, (6.0, 9.0, 14.0), 9),
    "linear_spring": (lambda: _spring_rig(), 1e-3, (10.0, 16.0, 24.0), 5),
    "viscous": (lambda: _spring_rig(c=80.0), 1e-3, (10.0, 16.0, 24.0), 5),
    "polynomial_spring": (lambda: _spring_rig(make_element("polynomial_spring", "cubic", BETWEEN, k3_n_per_m3=4e9)),
                          1.5e-3, (10.0, 16.0, 24.0), 9),
    "oblique_spring": (lambda: load_model("oblique-spring-isolator"), 5e-3, (0.5, 1.0, 2.0), 9),
    "linkage_strut": (lambda: load_model("paper"), 5e-3, (1.0, 2.0, 4.0), 9),  # spring and damper through MR(z)
    "end_stops": (lambda: _spring_rig(make_element(
        "end_stops", "stops", BETWEEN, bump_clearance_m=1e-3, bump_rate_n_per_m=2e4, bump_progressive_n_per_m3=1e9,
        bump_usable_compression_m=5e-3, rebound_clearance_m=1e-3, rebound_rate_n_per_m=2e4,
        rebound_progressive_n_per_m3=1e9, rebound_usable_compression_m=5e-3), c=60.0), 1.2e-3, (14.0, 16.0, 20.0), 25),
    "tyre": (lambda: load_model("traditional"), 5e-3, (1.0, 3.0, 10.0), 9),
    "coulomb": (lambda: _seed(make_element("coulomb", "friction", BETWEEN, friction_force_n=1.0,
                                           velocity_scale_m_s=5e-3)), 0.25e-3, (6.0, 9.0, 14.0), 15),
    "edge_friction": (lambda: _seed(make_element("edge_friction", "edge_friction", BETWEEN, friction_coefficient=0.02,
                                                 velocity_scale_m_s=5e-3, spring="stack")), 0.25e-3, (6.0, 9.0, 14.0),
                      15),
    "quadratic_damping": (lambda: _seed(make_element("quadratic_damping", "quadratic", BETWEEN, c2_n_s2_per_m2=2e3)),
                          0.25e-3, (6.0, 9.0, 14.0), 9),
    "bouc_wen": (lambda: load_model("bouc-wen-isolator"), 0.25e-3, (6.0, 9.0, 14.0), 15),
    "maxwell": (lambda: _spring_rig(make_element("maxwell", "mount", BETWEEN, stiffness_n_per_m=1e4, c_n_s_per_m=60.0)),
                1e-3, (10.0, 16.0, 24.0), 5),
    "sensor_gain": (lambda: _seed().with_sensor_term("mass_accelerometer", SensorGain({"gain": 1.05})), 0.25e-3,
                    (6.0, 9.0, 14.0), 9),
    "sensor_delay": (lambda: _seed().with_sensor_term("mass_accelerometer", SensorDelay({"delay_s": 1e-3})), 0.25e-3,
                     (6.0, 9.0, 14.0), 9),
}
SHIPPED = {name: (lambda name=name: load_model(name)) for name in shipped_models()}
# seed-000 at its 10.7 kg is period 2 from 8.977 to 16.500 Hz (seed digest): three period-1 points outside
SHIPPED_SETTINGS = {"seed-000": (0.25e-3, (3.0, 5.0, 7.0), 9), "two-mass-isolator": (0.25e-3, (3.0, 5.0, 7.0), 9),
                    "bouc-wen-isolator": (0.25e-3, (5.0, 9.0, 16.0), 15),
                    "oblique-spring-isolator": (5e-3, (0.5, 1.0, 2.0), 9),
                    "traditional": (5e-3, (1.0, 3.0, 10.0), 9), "dmax": (5e-3, (1.0, 3.0, 10.0), 9),
                    "paper": (5e-3, (1.0, 2.0, 4.0), 9)}


def test_every_element_and_sensor_term_has_a_case():
    assert sorted(set(element_types()) | set(sensor_term_types())) == sorted(CASES)


def test_every_shipped_model_has_settings():
    assert sorted(SHIPPED) == sorted(SHIPPED_SETTINGS)


def _agree(model, amplitude_m, freqs, n_harmonics):
    settings = SweepSettings(settle_periods=40, record_periods=8, max_periods=400)
    sine = stepped_sine_sweep(harmonic_rig(model, accuracy=1e-8), list(freqs), amplitude_m, "up", settings)
    rows = hbm_sweep_rows(model, list(freqs), amplitude_m, "up", n_harmonics, time_domain_fallback=False)
    compared = 0
    for point, row in zip(sine.points, rows):
        assert row["frequency_hz"] == pytest.approx(point.frequency_hz)
        if row["stability"] != "stable" or not point.periodic_at_forcing_period:
            continue
        compared += 1
        hb_db = row["transmissibility_db"]["first_harmonic"]
        td_db = point.transmissibility.first_harmonic_db
        assert abs(hb_db - td_db) <= AGREE_DB, (model.name, point.frequency_hz, hb_db, td_db)
        if "phase_deg" in row and row["phase_deg"] is not None and point.transmissibility.phase_deg is not None:
            diff = (row["phase_deg"] - point.transmissibility.phase_deg + 180.0) % 360.0 - 180.0
            assert abs(diff) <= 0.5, (model.name, point.frequency_hz, row["phase_deg"], point.transmissibility.phase_deg)
    assert compared == len(freqs), f"{model.name}: only {compared} of {len(freqs)} points stable period-1 in both"


@pytest.mark.parametrize("name", sorted(CASES))
def test_stepped_sine_and_harmonic_balance_agree_for_each_element(name):
    factory, amplitude_m, freqs, n_harmonics = CASES[name]
    _agree(factory(), amplitude_m, freqs, n_harmonics)


@pytest.mark.parametrize("name", sorted(SHIPPED_SETTINGS))
def test_stepped_sine_and_harmonic_balance_agree_for_each_shipped_model(name):
    amplitude_m, freqs, n_harmonics = SHIPPED_SETTINGS[name]
    _agree(SHIPPED[name](), amplitude_m, freqs, n_harmonics)
