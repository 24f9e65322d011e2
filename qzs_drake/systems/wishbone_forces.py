"""The quarter car's force elements on a Drake MultibodyPlant double wishbone (issue 19 point 2).

``WishboneForces`` reads the plant's state and the road [z_r, z_r'] and returns the forces of the
quarter car's elements as ``ExternallyAppliedSpatialForce`` on the plant's bodies (its
``applied_spatial_force`` input):

* a ``linkage_strut`` element (the strut's spring or damper) acts **along the strut**, between its
  mount on the lower arm and its mount on the chassis: its law (``element.law``, in strut
  coordinates) on the strut's compression from design s = L_design - L and its rate -L'; the
  force pushes the mounts apart (compression positive).  The linkage's motion ratio is not used
  here: the multibody kinematics do that work;
* any other suspension element (the end stops) acts on the wheel travel, vertically between the
  chassis and the wheel centre, as the quarter car has it;
* the tyre acts vertically at the wheel centre on D = z_r - (z_wc - z_wc,rest), its own law.

The laws are the elements' own (``qzs_drake.elements``), evaluated with float math.  Forces are
explicit in a discrete plant (sampled at each step's start).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem

from qzs_drake.elements.base import FLOAT


def _cross(a, b):
    """a x b of two 3-vectors (numpy's cross costs 0.2 ms a call here)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


class WishboneForces(LeafSystem):
    """Strut, stops and tyre of a quarter car on a MultibodyPlant (see the module docstring).

    Parameters
    ----------
    plant : MultibodyPlant
        Finalized, with bodies ``chassis``, ``lower_arm`` and ``spindle``.
    hardpoints : qzs_drake.physics.double_wishbone.Hardpoints
        The linkage's design points (m); the plant's body frames coincide with the world at design.
    struts : sequence of Element
        ``linkage_strut`` elements (their ``law`` acts along the strut).
    wheel_elements : sequence of Element
        Elements between sprung and unsprung acting on the vertical wheel travel (D from rest).
    tyres : sequence of Element
        Elements between the wheel and the road (D = z_r - wheel displacement from rest).
    rest_wheel_travel_m : float
        Wheel centre height above the chassis at rest, from design (the linkage's travel there).
    weightless : sequence of str
        Bodies whose weight is balanced by an upward force at their centre of mass (the arms: the
        quarter car has no arm mass; their inertia stays).
    """

    def __init__(self, plant, hardpoints, struts, wheel_elements, tyres, rest_wheel_travel_m: float,
                 weightless=()):
        LeafSystem.__init__(self)
        self._plant = plant
        self._ctx = plant.CreateDefaultContext()
        self._chassis = plant.GetBodyByName("chassis")
        self._lower = plant.GetBodyByName("lower_arm")
        self._spindle = plant.GetBodyByName("spindle")
        hp = hardpoints
        self._p_strut_lower = np.asarray(hp.strut_lower, dtype=float)
        self._p_strut_upper = np.asarray(hp.strut_upper, dtype=float)
        self._p_wheel = np.asarray(hp.wheel_centre, dtype=float)
        self._design_length = float(np.linalg.norm(self._p_strut_upper - self._p_strut_lower))
        self._struts = tuple((e, list(e.law.values)) for e in struts)
        self._wheel_elements = tuple((e, list(e.values)) for e in wheel_elements)
        self._tyres = tuple((e, list(e.values)) for e in tyres)
        self._rest_travel = float(rest_wheel_travel_m)
        g = -float(plant.gravity_field().gravity_vector()[2])
        default = plant.CreateDefaultContext()
        self._lifts = []
        for name in weightless:
            body = plant.GetBodyByName(name)
            inertia = body.CalcSpatialInertiaInBodyFrame(default)
            self._lifts.append((body, np.asarray(inertia.get_com()), np.array([0.0, 0.0, inertia.get_mass() * g])))
        self._wheel_rest_z = float(self._p_wheel[2]) + self._rest_travel
        n = plant.num_positions() + plant.num_velocities()
        self._state_port = self.DeclareVectorInputPort("plant_state", n)
        self._road_port = self.DeclareVectorInputPort("road", 2)
        self.DeclareAbstractOutputPort("spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
                                       self._calc_forces)
        self.DeclareVectorOutputPort("element_forces", len(struts) + len(wheel_elements) + len(tyres),
                                     self._calc_element_forces)

    # -------------------------------------------------------------- kinematics
    def _point(self, body, p_B):
        X = self._plant.EvalBodyPoseInWorld(self._ctx, body)
        V = self._plant.EvalBodySpatialVelocityInWorld(self._ctx, body)
        r = X.rotation().multiply(p_B)
        return X.translation() + r, V.translational() + _cross(V.rotational(), r)

    def kinematics(self, x) -> dict:
        """The strut length and rate, the wheel centre and chassis heights and rates, from a plant state."""
        self._plant.SetPositionsAndVelocities(self._ctx, np.asarray(x, dtype=float))
        p_l, v_l = self._point(self._lower, self._p_strut_lower)
        p_u, v_u = self._point(self._chassis, self._p_strut_upper)
        p_w, v_w = self._point(self._spindle, self._p_wheel)
        X_c = self._plant.EvalBodyPoseInWorld(self._ctx, self._chassis)
        V_c = self._plant.EvalBodySpatialVelocityInWorld(self._ctx, self._chassis)
        d = p_l - p_u
        L = float(np.linalg.norm(d))
        e = d / L
        return {"strut_lower": p_l, "strut_upper": p_u, "strut_axis": e, "strut_length_m": L,
                "strut_rate_m_s": float(np.dot(e, v_l - v_u)), "wheel_centre": p_w,
                "wheel_z_m": float(p_w[2]), "wheel_vz_m_s": float(v_w[2]),
                "chassis_z_m": float(X_c.translation()[2]), "chassis_vz_m_s": float(V_c.translational()[2])}

    def wheel_travel(self, k: dict) -> tuple:
        """(D, Ddot): the wheel centre's height above the chassis, from rest (compression +)."""
        return (k["wheel_z_m"] - k["chassis_z_m"] - float(self._p_wheel[2]) - self._rest_travel,
                k["wheel_vz_m_s"] - k["chassis_vz_m_s"])

    def element_forces(self, x, road) -> tuple:
        """(kinematics, [force of each strut, wheel element and tyre, N, compression +])."""
        k = self.kinematics(x)
        s = self._design_length - k["strut_length_m"]
        sd = -k["strut_rate_m_s"]
        out = [e.law.force(FLOAT, p, s, sd) for e, p in self._struts]
        D, Dd = self.wheel_travel(k)
        out += [e.force(FLOAT, p, D, Dd) for e, p in self._wheel_elements]
        Dt = float(road[0]) - (k["wheel_z_m"] - self._wheel_rest_z)
        Dtd = float(road[1]) - k["wheel_vz_m_s"]
        out += [e.force(FLOAT, p, Dt, Dtd) for e, p in self._tyres]
        return k, out

    # -------------------------------------------------------------- outputs
    def _calc_element_forces(self, context, output):
        _, forces = self.element_forces(self._state_port.Eval(context), self._road_port.Eval(context))
        output.SetFromVector(np.asarray(forces, dtype=float))

    def _calc_forces(self, context, output):
        k, forces = self.element_forces(self._state_port.Eval(context), self._road_port.Eval(context))
        n_s, n_w = len(self._struts), len(self._wheel_elements)
        f_strut = sum(forces[:n_s])
        f_wheel = sum(forces[n_s:n_s + n_w])
        f_tyre = sum(forces[n_s + n_w:])
        e = k["strut_axis"]
        up = np.array([0.0, 0.0, 1.0])
        items = []
        # the strut pushes its mounts apart: +f along (lower - upper) on the lower arm, the opposite on the chassis
        items.append(self._force(self._lower, self._p_strut_lower, f_strut * e))
        items.append(self._force(self._chassis, self._p_strut_upper, -f_strut * e))
        # wheel-travel elements: +F up on the chassis (top), -F on the wheel centre (bottom)
        items.append(self._force(self._chassis, self._p_wheel, f_wheel * up))
        items.append(self._force(self._spindle, self._p_wheel, (f_tyre - f_wheel) * up))
        items += [self._force(body, com, lift) for body, com, lift in self._lifts]
        output.set_value(items)

    @staticmethod
    def _force(body, p_B, f_W):
        out = ExternallyAppliedSpatialForce()
        out.body_index = body.index()
        out.p_BoBq_B = np.asarray(p_B, dtype=float)
        out.F_Bq_W = SpatialForce(np.zeros(3), np.asarray(f_W, dtype=float))
        return out
