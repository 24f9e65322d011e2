"""Issue 11 point 8: every system declares the scalar types it supports (float and
AutoDiffXd).  Conversion to AutoDiffXd works and gives the right derivative; conversion
to symbolic Expression is refused cleanly (Drake's RuntimeError naming the type), not
advertised and then broken."""

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.symbolic import Expression

from qzs_drake.params.disk_stack_params import load_disk_stack_parameters
from qzs_drake.systems.base_excitation import (MeasuredBaseAcceleration, MeasuredBaseAcceleration_,
                                               SineBaseExcitation, SineBaseExcitation_,
                                               SweptSineBaseExcitation, SweptSineBaseExcitation_)
from qzs_drake.systems.combined_damper import CombinedDamper
from qzs_drake.systems.dampers import (CoulombDamper, QuadraticDamper, SpringEdgeFriction, ViscousCoulombDamper,
                                       ViscousDamper, ViscousDamper_)
from qzs_drake.systems.disk_stack_plant import DiskStackPlant, DiskStackPlant_
from qzs_drake.systems.linear_spring_plant import LinearSpringPlant, LinearSpringPlant_
from qzs_drake.systems.quarter_car_plant import HubDrivenSprungMass_, QuarterCarPlant_
from qzs_drake.systems.sensor_delay import SensorDelay, SensorDelay_
from qzs_drake.systems.suspension_elements import LinearSuspension_, ObliqueSpringSuspension_


def _systems():
    stack = load_disk_stack_parameters("seed-000").stack
    t = np.linspace(0.0, 1.0, 101)
    return [
        SineBaseExcitation(1e-4, 5.0), SweptSineBaseExcitation(1e-4, 2.0, 20.0, 1.0),
        MeasuredBaseAcceleration(t, np.sin(2 * np.pi * 5 * t)),
        ViscousDamper(50.0), CoulombDamper(1.0, 1e-3), ViscousCoulombDamper(50.0, 1.0, 1e-3),
        QuadraticDamper(10.0), SpringEdgeFriction(0.03, 1e-3), CombinedDamper(50.0, 1.0, 0.03, 10.0),
        DiskStackPlant(stack, 10.7), LinearSpringPlant(24.5e3, 10.7), SensorDelay(1e-3, 5e-4),
    ]


@pytest.mark.parametrize("template", [SineBaseExcitation_, SweptSineBaseExcitation_, MeasuredBaseAcceleration_,
                                      ViscousDamper_, DiskStackPlant_, LinearSpringPlant_, SensorDelay_,
                                      QuarterCarPlant_, HubDrivenSprungMass_, LinearSuspension_,
                                      ObliqueSpringSuspension_])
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
    ad = ViscousDamper(50.0).ToAutoDiffXd()
    ctx = ad.CreateDefaultContext()
    ad.get_input_port(0).FixValue(ctx, [AutoDiffXd(1e-3), AutoDiffXd(0.0, [1.0]), AutoDiffXd(100.0)])
    force = ad.get_output_port(0).Eval(ctx)[0]
    assert force.derivatives()[0] == pytest.approx(50.0)  # dF/d(Ddot) = c
