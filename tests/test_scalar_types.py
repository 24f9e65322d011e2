"""Issue 11 point 8: every system declares the scalar types it supports (float and
AutoDiffXd).  Conversion to AutoDiffXd works and gives the right derivative; conversion
to symbolic Expression is refused cleanly (Drake's RuntimeError naming the type), not
advertised and then broken."""

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.symbolic import Expression

from qzs_drake.elements.registry import make_element
from qzs_drake.params.model_file import load_model
from qzs_drake.systems.base_excitation import (MeasuredBaseAcceleration, MeasuredBaseAcceleration_,
                                               SineBaseExcitation, SineBaseExcitation_,
                                               SweptSineBaseExcitation, SweptSineBaseExcitation_)
from qzs_drake.systems.body_plant import BodyPlant, BodyPlant_
from qzs_drake.systems.element_forces import ElementForces, ElementForces_


def _every_damping_element_model():
    """Seed 000 with every dissipative element (one force system evaluates them all)."""
    return (load_model("seed-000", mu=0.01)
            .with_element(make_element("quadratic_damping", "quadratic", ("mass", "base"), c2_n_s2_per_m2=10.0))
            .with_element(make_element("edge_friction", "edge_friction", ("mass", "base"), friction_coefficient=0.03,
                                       spring="stack"))
            .with_element(make_element("viscous", "absolute", ("mass", "ground"), c_n_s_per_m=5.0)))


def _systems():
    t = np.linspace(0.0, 1.0, 101)
    return [
        SineBaseExcitation(1e-4, 5.0), SweptSineBaseExcitation(1e-4, 2.0, 20.0, 1.0),
        MeasuredBaseAcceleration(t, np.sin(2 * np.pi * 5 * t)),
        ElementForces(load_model("seed-000")), ElementForces(_every_damping_element_model()),
        ElementForces(load_model("dmax")), ElementForces(load_model("bouc-wen-isolator")),
        BodyPlant([10.7]), BodyPlant([10.7, 4.0]),
    ]


@pytest.mark.parametrize("template", [SineBaseExcitation_, SweptSineBaseExcitation_, MeasuredBaseAcceleration_,
                                      ElementForces_, BodyPlant_])
def test_templates_declare_float_and_autodiff_only(template):
    template[float]
    template[AutoDiffXd]
    with pytest.raises(RuntimeError, match="Invalid instantiation"):
        template[Expression]


@pytest.mark.parametrize("system", _systems(), ids=lambda s: type(s).__name__.split("_")[0])
def test_autodiff_conversion_works_and_symbolic_is_refused(system):
    ad = system.ToAutoDiffXd()
    ad.CreateDefaultContext()
    assert system.ToSymbolicMaybe() is None
    with pytest.raises(RuntimeError, match="does not support scalar conversion"):
        system.ToSymbolic()


def test_autodiff_damper_derivative_is_the_damping():
    model = load_model("seed-000", c_n_s_per_m=50.0)
    ad = ElementForces(model).ToAutoDiffXd()
    ctx = ad.CreateDefaultContext()
    # the mass at rest 1 mm below the base's reference, the base moving (Ddot = v_b - v)
    ad.GetInputPort("body_state").FixValue(ctx, [AutoDiffXd(-1e-3), AutoDiffXd(0.0)])
    ad.GetInputPort("excitation").FixValue(ctx, [AutoDiffXd(0.0), AutoDiffXd(0.0, [1.0]), AutoDiffXd(0.0)])
    force = ad.GetOutputPort("element_forces").Eval(ctx)[[e.name for e in model.elements].index("damper")]
    assert force.derivatives()[0] == pytest.approx(50.0)  # dF/d(Ddot) = c
