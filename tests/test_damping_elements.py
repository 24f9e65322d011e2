"""The dissipative elements' force laws (``qzs_drake.elements``: viscous, coulomb,
quadratic_damping, edge_friction): values, signs, sums, AutoDiff, the DIN EN 16984 split --
each evaluated directly (``Element.force`` with the float math) and through ``ElementForces``
in a rig diagram, which must agree."""

import math

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd

from qzs_drake.checks import ParameterError
from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.elements.base import FLOAT
from qzs_drake.elements.registry import make_element
from qzs_drake.params.model import isolator
from qzs_drake.systems.element_forces import ElementForces

BETWEEN = ("mass", "base")
SPRING_N_PER_M = 1e5  # the reference spring of edge friction: F_ref = k D0 at D = 0


def viscous(c):
    return make_element("viscous", "damper", BETWEEN, c_n_s_per_m=c)


def coulomb(force_n, velocity_scale_m_s):
    return make_element("coulomb", "friction", BETWEEN, friction_force_n=force_n, velocity_scale_m_s=velocity_scale_m_s)


def quadratic(c2):
    return make_element("quadratic_damping", "quadratic", BETWEEN, c2_n_s2_per_m2=c2)


def edge_friction(w, velocity_scale_m_s=1e-3):
    return make_element("edge_friction", "edge_friction", BETWEEN, friction_coefficient=w,
                        velocity_scale_m_s=velocity_scale_m_s, spring="spring")


def _model(elements, F_ref=0.0):
    """A one-body rig of ``elements`` between mass and base; a reference spring carrying ``F_ref``
    at D = 0 when one of them reads it."""
    elements = list(elements)
    if any(e.REFERENCE for e in elements):
        elements.insert(0, make_element("linear_spring", "spring", BETWEEN, stiffness_n_per_m=SPRING_N_PER_M,
                                        preload_compression_m=F_ref / SPRING_N_PER_M))
    return isolator("damping-test", 1.0, elements, gravity_m_s2=0.0)


def _direct(e, D, Ddot, F_ref):
    return e.force(FLOAT, e.values, D, Ddot, None, F_ref if e.REFERENCE else None)


def _in_diagram(elements, D, Ddot, F_ref):
    """(element forces by name, generalized force on the mass) through ElementForces in a rig diagram:
    the mass at rest at 0, the base at D moving at Ddot (D = x_b - x, Ddot = v_b - v)."""
    model = _model(elements, F_ref)
    built = build_rig_diagram(model, export_excitation_input=True, log_signals=())
    ctx = built.diagram.CreateDefaultContext()
    built.set_state(ctx, [0.0], [0.0])
    built.diagram.get_input_port(0).FixValue(ctx, [D, Ddot, 0.0])
    fctx = built.forces.GetMyContextFromRoot(ctx)
    forces = built.forces.GetOutputPort("element_forces").Eval(fctx)
    total = built.forces.GetOutputPort("generalized_forces").Eval(fctx)[0]
    return {e.name: float(f) for e, f in zip(model.elements, forces)}, float(total)


def _force(e, D, Ddot, F_ref=0.0):
    """The element's force, directly and through the diagram (checked equal)."""
    direct = _direct(e, D, Ddot, F_ref)
    by_name, _ = _in_diagram([e], D, Ddot, F_ref)
    assert by_name[e.name] == pytest.approx(direct, rel=1e-14, abs=1e-300)
    return by_name[e.name]


def test_viscous():
    assert _force(viscous(50.0), 0.0, 0.01, 100.0) == pytest.approx(0.5)  # 0.05 N s/mm


def test_coulomb_tanh_velocity_scale():
    d = coulomb(2.0, 1e-3)
    assert _force(d, 0, 1e-3) == pytest.approx(2.0 * math.tanh(1.0))
    assert _force(d, 0, -0.1) == pytest.approx(-2.0, rel=1e-12)
    assert _force(d, 0, 0.0) == 0.0


def test_viscous_plus_coulomb_is_the_sum():
    for v in (-0.02, -1e-3, 0.0, 4e-4, 0.05):
        expected = _force(viscous(30.0), 0, v) + _force(coulomb(1.5, 2e-3), 0, v)
        _, total = _in_diagram([viscous(30.0), coulomb(1.5, 2e-3)], 0.0, v, 0.0)
        assert total == pytest.approx(expected, abs=1e-15)  # +F on the mass (the top node)


def test_quadratic():
    d = quadratic(400.0)
    assert _force(d, 0, 0.02) == pytest.approx(0.16)
    assert _force(d, 0, -0.02) == pytest.approx(-0.16)


def test_edge_friction_splits_loading_and_unloading_per_din_en_16984():
    # DIN EN 16984: F_load = F / (1 - w), F_unload = F / (1 + w)
    w, F = 0.03, 110.0
    d = edge_friction(w, 1e-4)
    for Ddot, expected in ((0.5, F / (1 - w)), (-0.5, F / (1 + w))):
        by_name, total = _in_diagram([d], 0.0, Ddot, F)
        assert by_name["spring"] == pytest.approx(F, rel=1e-12)  # the spring the friction reads
        assert by_name["spring"] + _force(d, 0, Ddot, F) == pytest.approx(expected, rel=1e-9)
        assert total == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("element", [viscous(10.0), coulomb(1.0, 1e-3), quadratic(5.0), edge_friction(0.02, 1e-3)],
                         ids=lambda e: e.TYPE)
def test_elements_convert_to_autodiff(element):
    model = _model([element], 100.0)
    i = [e.name for e in model.elements].index(element.name)
    ad = ElementForces(model).ToAutoDiffXd()
    ctx = ad.CreateDefaultContext()
    v = 3e-4
    ad.GetInputPort("body_state").FixValue(ctx, [AutoDiffXd(0.0), AutoDiffXd(0.0)])
    ad.GetInputPort("excitation").FixValue(ctx, [AutoDiffXd(0.0), AutoDiffXd(v, [1.0]), AutoDiffXd(0.0)])
    out = ad.GetOutputPort("element_forces").Eval(ctx)[i]
    h = 1e-9
    numeric = (_force(element, 0, v + h, 100.0) - _force(element, 0, v - h, 100.0)) / (2 * h)
    assert out.derivatives()[0] == pytest.approx(numeric, rel=1e-5)
    # and the law's own partials (harmonic balance's Jacobian) say the same
    F_ref = np.array([100.0]) if element.REFERENCE else None
    partial = element.partials(element.values, np.array([0.0]), np.array([v]), None, F_ref)["Ddot"]
    assert float(np.asarray(partial).reshape(-1)[0]) == pytest.approx(numeric, rel=1e-5)


@pytest.mark.parametrize("make,match", [
    (lambda: viscous(-1.0), "c_n_s_per_m"),
    (lambda: coulomb(1.0, 0.0), "velocity_scale_m_s"),
    (lambda: edge_friction(1.2, 1e-3), "friction_coefficient"),
])
def test_bad_damper_parameters_name_the_parameter(make, match):
    with pytest.raises(ParameterError, match=match):
        make()
