"""The one description of a rig: its checks, its documents (every format), its statics."""

from __future__ import annotations

import json

import numpy as np
import pytest

from qzs_drake.checks import ParameterError
from qzs_drake.elements.registry import make_element
from qzs_drake.params.model import Body, Excitation, RigModel, Sensor, isolator
from qzs_drake.params.model_file import (load_model, model_document, parse_model_document, shipped_models,
                                         dumps_document)

G = 9.81


def test_shipped_models_load_and_round_trip_exactly():
    names = shipped_models()
    for name in ("seed-000", "dmax", "traditional", "paper", "oblique-spring-isolator", "bouc-wen-isolator",
                 "two-mass-isolator"):
        assert name in names
        model = load_model(name)
        doc = model_document(model)
        back = parse_model_document(json.loads(dumps_document(doc)), "test")
        assert back == model, name
        assert model_document(back) == doc, name


def test_the_old_formats_read_into_elements(tmp_path):
    seed = load_model("seed-000", mass_kg=11.2, c_n_s_per_m=200.0, mu=0.01)
    assert [e.TYPE for e in seed.elements] == ["disk_stack", "viscous", "coulomb"]
    assert seed.mass_kg == 11.2
    assert seed.element("friction").p["friction_force_n"] == pytest.approx(0.01 * 11.2 * G)
    old = {"schema": "qzs-calibrated-model/1", "name": "cal", "mass_kg": 10.7, "gravity_m_s2": G, "force_form": "seed",
           "stack": {"arrangement": "series", "springs": [
               {"outer_diameter_mm": 34.5, "inner_diameter_mm": 22.4, "thickness_mm": 0.5, "cone_height_mm": 0.705,
                "youngs_modulus_gpa": 200.0, "poisson_ratio": 0.3}] * 2},
           "damping": {"model": "viscous+coulomb", "c_n_s_per_mm": 0.1, "mu": 0.002, "velocity_scale_mm_s": 2.0},
           "effects": {"spring_edge_friction": {"w": 0.03}, "quadratic_damping": {"c2_n_s2_per_m2": 300.0},
                       "absolute": {"c_n_s_per_mm": 0.01, "friction_force_n": 0.2, "c2_n_s2_per_m2": 5.0},
                       "sensor_delay": {"delay_ms": 0.4}, "sensor_gain": {"gain": 1.02}}}
    path = tmp_path / "model.json"
    path.write_text(json.dumps(old))
    m = load_model(path)
    types = {e.name: (e.TYPE, e.between) for e in m.elements}
    assert types["edge_friction"] == ("edge_friction", ("mass", "base"))
    assert types["ground_damper"] == ("viscous", ("mass", "ground"))
    assert types["ground_friction"] == ("coulomb", ("mass", "ground"))
    assert types["ground_quadratic_damping"] == ("quadratic_damping", ("mass", "ground"))
    assert types["quadratic_damping"] == ("quadratic_damping", ("mass", "base"))
    assert m.element("edge_friction").p["velocity_scale_m_s"] == pytest.approx(2e-3)
    sensor = m.sensor("mass_accelerometer")
    assert sensor.gain == pytest.approx(1.02) and sensor.delay_s == pytest.approx(4e-4)
    assert m.element("friction").p["friction_force_n"] == pytest.approx(0.002 * 10.7 * G)


def test_checks_name_the_culprit():
    stack = load_model("seed-000").element("stack")
    with pytest.raises(ParameterError, match="joins unknown node 'plate'"):
        isolator("x", 1.0, [stack.renamed(between=("mass", "plate"))])
    with pytest.raises(ParameterError, match="two elements named 'stack'"):
        isolator("x", 1.0, [stack, stack])
    with pytest.raises(ParameterError, match="reads the force of 'springs'"):
        isolator("x", 1.0, [stack, make_element("edge_friction", "e", ("mass", "base"), friction_coefficient=0.1,
                                                spring="springs")])
    with pytest.raises(ParameterError, match="must sit between the same nodes"):
        RigModel("x", (Body("mass", 1.0), Body("plate", 1.0)),
                 (stack, make_element("linear_spring", "k", ("plate", "base"), stiffness_n_per_m=1e3),
                  make_element("edge_friction", "e", ("plate", "base"), friction_coefficient=0.1, spring="stack")))
    with pytest.raises(ParameterError, match="body 'plate' is joined to nothing"):
        RigModel("x", (Body("mass", 1.0), Body("plate", 1.0)), (stack,))
    with pytest.raises(ParameterError, match="sensor 's' reads unknown node 'nowhere'"):
        RigModel("x", (Body("mass", 1.0),), (stack,), Excitation("base"), (Sensor("s", "nowhere"),))
    with pytest.raises(ParameterError, match="mass_kg must be a finite number"):
        Body("mass", float("nan"))


def test_a_document_error_names_file_and_key(tmp_path):
    doc = model_document(load_model("two-mass-isolator"))
    doc["elements"][2]["k_n_per_mm"] = -3.0
    path = tmp_path / "m.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(ParameterError, match=r"m\.json\.elements\[2\]\.k_n_per_mm: must be > 0"):
        load_model(path)


def test_statics_of_the_two_mass_isolator_by_hand():
    """The mount carries both weights, the stack the mass's (a determinate chain)."""
    m = load_model("two-mass-isolator")
    st = m.static_equilibrium()
    D_mount = (10.7 + 4.0) * G / 150e3
    D_stack = m.element("stack").stack.stable_equilibria_for_load(10.7 * G)[0].total_deflection_m
    assert st.position_of(m, "frame") == pytest.approx(-D_mount, rel=1e-12)
    assert st.position_of(m, "mass") == pytest.approx(-D_mount - D_stack, rel=1e-12)
    assert st.forces_n["mount"] == pytest.approx((10.7 + 4.0) * G, rel=1e-12)


def test_statics_of_an_indeterminate_rig_by_newton():
    """A mass held by a spring to the base and one to the ground (parallel supports): Newton on the
    force balance gives x = -m g / (k1 + k2)."""
    m = RigModel("parallel", (Body("mass", 2.0),),
                 (make_element("linear_spring", "a", ("mass", "base"), stiffness_n_per_m=1e4),
                  make_element("linear_spring", "b", ("mass", "ground"), stiffness_n_per_m=3e4)))
    st = m.static_equilibrium()
    assert st.positions_m[0] == pytest.approx(-2.0 * G / 4e4, rel=1e-9)


def test_qzs_isolator_rests_at_its_qzs_point():
    m = load_model("oblique-spring-isolator")
    st = m.static_equilibrium()
    assert abs(st.positions_m[0]) < 1e-12
    e = m.element("mechanism")
    k = e.partials(e.values, np.zeros(1), np.zeros(1))["D"][0]
    # K_v + 4 K_h - 4 K_h L0 / a (seed 001 Eq. 3) with K_h = 4.20 N/mm
    assert k == pytest.approx(14.24e3 - 4 * 4.2e3 * (0.110227 / 0.060 - 1.0), rel=1e-12)


def test_quarter_car_rests_at_zero_and_the_hub_driven_car():
    car = load_model("dmax")
    st = car.static_equilibrium()
    assert np.max(np.abs(st.positions_m)) < 1e-9
    assert st.forces_n["tyre"] == pytest.approx(115.0 * G, rel=1e-12)
    assert st.forces_n["suspension"] == pytest.approx(100.0 * G, rel=1e-9)
    hub = car.with_prescribed_body("unsprung")
    assert hub.body_names == ("sprung",) and hub.excitation.node == "hub"
    assert "tyre" not in hub.elements_by_name()
    assert hub.element("suspension").between == ("sprung", "hub")
    assert hub.transmissibility == ("wheel", "chassis") and hub.sensor("wheel").node == "hub"


def test_overrides_replace_or_add_named_elements():
    m = load_model("bouc-wen-isolator", c_n_s_per_m=120.0)
    assert m.element("damper").p["c_n_s_per_m"] == 120.0
    m2 = load_model("oblique-spring-isolator", mu=0.01, mass_kg=99.0)
    assert m2.mass_kg == 99.0 and m2.element("friction").p["friction_force_n"] == pytest.approx(0.01 * 99.0 * G)
