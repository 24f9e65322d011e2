"""The quarter car as seed 001 built it: a double wishbone on Drake's MultibodyPlant (issue 19 point 2).

The same hardpoints as the minimal-coordinate model (``qzs_drake.physics.double_wishbone``), the
same element laws (``qzs_drake.systems.wishbone_forces``):

    world --prismatic z--> chassis --revolute HP1--> lower_arm --ball HP3 (BallRpyJoint)--> spindle
                           chassis --revolute HP2--> upper_arm
    constraints: ball at HP4 (upper_arm, spindle); distance HP5-HP6 (spindle, chassis: the tie rod)

A *discrete* plant with the SAP solver (a continuous plant ignores constraints: Drake #24957).
The spindle carries the unsprung mass; the arms carry ``arm_mass_kg`` each (small, their weight
balanced by an upward force at their centre of mass, so that the plant is the quarter car the
minimal model describes); the chassis the sprung mass.  Every body
frame coincides with the world at the linkage's design position (chassis at z = 0), so hardpoints
are body-frame points as they stand.  The strut's spring and damper act along the strut, the end
stops on the wheel travel, the tyre vertically at the wheel centre on the road's prescribed
motion [z_r, z_r'] (a ``qzs_drake.systems.road_sources`` source, or a fixed input).

:func:`build_wishbone_multibody` returns a :class:`WishboneMultibody`; ``set_rest(context)`` puts
the plant at the quarter car's rest (chassis at 0, the linkage at the rest travel the model's
``linkage_strut`` names) from the exact minimal-coordinate solution, so the constraints hold there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import DiscreteContactApproximation, MultibodyPlant
from pydrake.multibody.tree import (BallRpyJoint, FixedOffsetFrame, PrismaticJoint, RevoluteJoint, RotationalInertia,
                                    SpatialInertia)
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import VectorLogSink

from qzs_drake.diagrams.quarter_car import as_quarter_car_model, quarter_car_layout
from qzs_drake.errors import InputError
from qzs_drake.params.wishbone_params import load_wishbone
from qzs_drake.physics.double_wishbone import DoubleWishbone, rotation
from qzs_drake.physics.road_profiles import RoadProfile
from qzs_drake.systems.road_sources import make_road_source
from qzs_drake.systems.wishbone_forces import WishboneForces

DEFAULT_TIME_STEP_S = 5e-4
DEFAULT_ARM_MASS_KG = 0.01
#: the spindle's rotational inertia (kg m^2): small, as the quarter car has none
DEFAULT_SPINDLE_INERTIA_KG_M2 = 1e-3


@dataclass
class WishboneMultibody:
    """The built diagram: ``diagram``, ``plant`` (MultibodyPlant), ``forces`` (WishboneForces),
    ``linkage`` (the exact solver of the same hardpoints), ``model`` (the quarter car), ``logger``
    (the plant state, or None), ``rest_travel_m`` (the linkage's wheel travel from design at rest)."""

    diagram: object
    plant: object
    forces: WishboneForces
    linkage: DoubleWishbone
    model: object
    logger: object
    rest_travel_m: float
    road_source: object = None

    def set_rest(self, root_context, travel_from_rest_m: float = 0.0, chassis_z_m: float = 0.0) -> None:
        """The plant at rest with its wheel ``travel_from_rest_m`` above rest relative to the chassis
        (0: the quarter car's static equilibrium), every joint angle from the exact linkage solution."""
        ctx = self.plant.GetMyMutableContextFromRoot(root_context)
        pose = self.linkage.pose_at_travel(self.rest_travel_m + travel_from_rest_m)
        plant = self.plant
        plant.GetJointByName("chassis_z").set_translation(ctx, chassis_z_m)
        plant.GetJointByName("lower_arm_revolute").set_angle(ctx, pose.theta_rad)
        plant.GetJointByName("upper_arm_revolute").set_angle(ctx, pose.phi_rad)
        R_lower = RotationMatrix(rotation(self.linkage.hardpoints.lower_axis, pose.theta_rad))
        R_rel = R_lower.inverse().multiply(RotationMatrix(pose.spindle_rotation))
        plant.GetJointByName("spindle_ball").set_angles(ctx, RollPitchYaw(R_rel).vector())
        plant.SetVelocities(ctx, np.zeros(plant.num_velocities()))


def _inertia(mass_kg: float, about_m, radius_m: float) -> SpatialInertia:
    """A solid sphere of ``mass_kg`` and ``radius_m`` centred at ``about_m`` (body frame)."""
    I = 0.4 * mass_kg * radius_m * radius_m
    return SpatialInertia.MakeFromCentralInertia(mass_kg, np.asarray(about_m, dtype=float), RotationalInertia(I, I, I))


def linkage_of(model):
    """The quarter car's linkage: the exact solver named by its ``linkage_strut`` spring's option ``linkage``."""
    layout = quarter_car_layout(model)
    strut = layout.linkage
    if strut is None or "linkage" not in strut.options:
        raise InputError(f"model {layout.model.name!r}: the multibody double wishbone needs a suspension that reaches "
                         f"the wheel through a linkage (a linkage_strut spring naming its linkage file); this one has "
                         f"{[e.TYPE for e in layout.suspension]}")
    return load_wishbone(strut.options["linkage"]).linkage


def build_wishbone_multibody(model_or_params, road: RoadProfile | None = None, *,
                             time_step_s: float = DEFAULT_TIME_STEP_S, arm_mass_kg: float = DEFAULT_ARM_MASS_KG,
                             spindle_inertia_kg_m2: float = DEFAULT_SPINDLE_INERTIA_KG_M2,
                             log_period_s: float | None = None, road_dt_s: float | None = None) -> WishboneMultibody:
    """The quarter car on a MultibodyPlant double wishbone (see the module docstring).

    Parameters
    ----------
    model_or_params : RigModel or QuarterCarParameters
        A road-driven quarter car whose suspension spring is a ``linkage_strut`` (``load_model("dmax")``).
    road : RoadProfile, optional
        The road's prescribed motion (None: an exported input port ``road`` [z_r, z_r'], fixed by the
        caller, e.g. ``FixValue``).
    time_step_s : float
        The discrete plant's step (SAP), s.
    arm_mass_kg : float
        Mass of each arm (kg); the quarter car has none.
    spindle_inertia_kg_m2 : float
        The spindle's rotational inertia about its centre (kg m^2).
    log_period_s : float, optional
        Log the plant state at this period (None: no logger).
    road_dt_s : float, optional
        Sample period of the played road (``make_road_source``).

    Returns
    -------
    WishboneMultibody

    Raises
    ------
    InputError
        Not a quarter car with a linkage (the message names what it found), or a bad step or mass.
    """
    model = as_quarter_car_model(model_or_params)
    layout = quarter_car_layout(model)
    if layout.hub_driven:
        raise InputError(f"model {model.name!r}: the multibody double wishbone needs the whole car (sprung, unsprung, "
                         f"tyre), not a driven hub")
    for name, v, low in (("time_step_s", time_step_s, 0.0), ("arm_mass_kg", arm_mass_kg, 0.0),
                         ("spindle_inertia_kg_m2", spindle_inertia_kg_m2, 0.0)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v <= low:
            raise InputError(f"{name}: must be a finite number > {low:g}, got {v!r}")
    linkage = linkage_of(model)
    hp = linkage.hardpoints
    struts = [e for e in layout.suspension if e.TYPE == "linkage_strut"]
    others = [e for e in layout.suspension if e.TYPE != "linkage_strut"]  # the end stops: on the wheel travel
    rest_travel = float(layout.linkage.reference_travel_m)

    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", MultibodyPlant(time_step_s))
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -model.gravity_m_s2])
    m_s, m_u = (model.masses_kg[model.body_index(b)] for b in (layout.sprung, layout.unsprung))
    chassis = plant.AddRigidBody("chassis", _inertia(m_s, hp.strut_upper, 0.3))
    lower = plant.AddRigidBody("lower_arm", _inertia(arm_mass_kg, 0.5 * (hp.lower_pivot + hp.lower_ball), 0.05))
    upper = plant.AddRigidBody("upper_arm", _inertia(arm_mass_kg, 0.5 * (hp.upper_pivot + hp.upper_ball), 0.05))
    radius = float(np.sqrt(spindle_inertia_kg_m2 / (0.4 * m_u)))
    spindle = plant.AddRigidBody("spindle", _inertia(m_u, hp.wheel_centre, radius))

    def frame(body, name, p):
        return plant.AddFrame(FixedOffsetFrame(name, body.body_frame(), RigidTransform(np.asarray(p, dtype=float))))

    plant.AddJoint(PrismaticJoint("chassis_z", plant.world_frame(), chassis.body_frame(), [0.0, 0.0, 1.0]))
    plant.AddJoint(RevoluteJoint("lower_arm_revolute", frame(chassis, "hp1_chassis", hp.lower_pivot),
                                 frame(lower, "hp1_lower_arm", hp.lower_pivot), hp.lower_axis))
    plant.AddJoint(RevoluteJoint("upper_arm_revolute", frame(chassis, "hp2_chassis", hp.upper_pivot),
                                 frame(upper, "hp2_upper_arm", hp.upper_pivot), hp.upper_axis))
    plant.AddJoint(BallRpyJoint("spindle_ball", frame(lower, "hp3_lower_arm", hp.lower_ball),
                                frame(spindle, "hp3_spindle", hp.lower_ball)))
    plant.AddBallConstraint(upper, np.asarray(hp.upper_ball), spindle, np.asarray(hp.upper_ball))
    plant.AddDistanceConstraint(spindle, np.asarray(hp.tie_rod_outer), chassis, np.asarray(hp.tie_rod_inner),
                                linkage.tie_rod_length_m)
    plant.Finalize()

    forces = builder.AddNamedSystem("wishbone_forces", WishboneForces(plant, hp, struts, others, layout.tyre,
                                                                      rest_travel, ("lower_arm", "upper_arm")))
    builder.Connect(plant.get_state_output_port(), forces.GetInputPort("plant_state"))
    builder.Connect(forces.GetOutputPort("spatial_forces"), plant.get_applied_spatial_force_input_port())
    source = None
    if road is not None:
        source = builder.AddNamedSystem("road_source", make_road_source(road, dt_s=road_dt_s))
        builder.Connect(source.get_output_port(0), forces.GetInputPort("road"))
    else:
        builder.ExportInput(forces.GetInputPort("road"), "road")
    logger = None
    if log_period_s is not None:
        logger = builder.AddNamedSystem("log_plant_state", VectorLogSink(plant.num_multibody_states(), log_period_s))
        builder.Connect(plant.get_state_output_port(), logger.get_input_port())
    diagram = builder.Build()
    diagram.set_name(f"wishbone_multibody_{model.name}")
    return WishboneMultibody(diagram, plant, forces, linkage, model, logger, rest_travel, source)


def fixed_road(built: WishboneMultibody, root_context, height_m: float = 0.0) -> None:
    """Fix the exported ``road`` input (a diagram built without a road) at ``height_m``, rate 0."""
    built.diagram.GetInputPort("road").FixValue(root_context, np.array([float(height_m), 0.0]))

