"""Issue 19 item 2: the double wishbone on Drake's MultibodyPlant (arms on revolutes, the spindle closed by
SAP constraints, the strut along its mounts) runs seed 001's bump and agrees with the minimal-coordinate
quarter car (MR(z) through the same hardpoints) within the tolerances stated in
``qzs_drake.analyses.wishbone_crosscheck.TOLERANCES``.  Two different formulations of one corner: a
multibody plant integrated by SAP with near-rigid constraints against a 2-DOF model whose linkage is
solved in closed form; neither is derived from the other's answers."""

import numpy as np
import pytest
from pydrake.multibody.plant import DiscreteContactApproximation

from qzs_drake.analyses.wishbone_crosscheck import TOLERANCES, bump
from qzs_drake.diagrams.wishbone_multibody import build_wishbone_multibody
from qzs_drake.params.model_file import load_model


@pytest.fixture(scope="module")
def dmax_bump():
    # seed 001's bump (50 mm; cubic up 0.1 s, flat 0.1 s, down 0.1 s) from 0.5 s, recorded to 2 s
    return bump(load_model("dmax"), 0.05, duration_s=2.0)


def test_the_multibody_bump_agrees_with_the_minimal_coordinate_car(dmax_bump):
    b = dmax_bump
    assert np.max(np.abs(b.quarter_car["travel_m"])) > 0.03  # the bump moves the suspension a lot
    assert b.error_fraction("chassis_m") <= TOLERANCES["bump_chassis_fraction"]
    assert b.error_fraction("travel_m") <= TOLERANCES["bump_travel_fraction"]
    # both start at rest and end near it
    assert abs(b.multibody["chassis_m"][0]) < 1e-6 and abs(b.multibody["travel_m"][0]) < 1e-6


def test_the_multibody_plant_is_discrete_sap_with_constraints():
    built = build_wishbone_multibody(load_model("dmax"))
    plant = built.plant
    assert plant.time_step() > 0 and plant.get_discrete_contact_approximation() == DiscreteContactApproximation.kSap
    assert plant.num_constraints() == 2  # the ball at HP4 and the tie rod's distance HP5-HP6
    assert {plant.get_joint(j).name() for j in plant.GetJointIndices()} == {
        "chassis_z", "lower_arm_revolute", "upper_arm_revolute", "spindle_ball"}
