"""Isolator RigModels for the calibration tests, by the parameters the calibration names.

``isolator_model(mass_kg, stack=..., c_n_s_per_m=..., mu=...)`` builds the model the
calibration works on (docs/one_model.md; qzs_drake.analyses.calibration.effects.base names
its elements): body ``mass`` on ``stack`` (a disk_stack) or ``spring`` (a linear_spring) and
the damping, friction and sensor terms asked for, every friction law at one velocity scale.
"""

from __future__ import annotations

from qzs_drake.elements.disk_stack import DiskStackElement
from qzs_drake.elements.registry import make_element
from qzs_drake.elements.sensor_delay import SensorDelay
from qzs_drake.elements.sensor_gain import SensorGain
from qzs_drake.params.model import isolator

REL, ABS = ("mass", "base"), ("mass", "ground")


def isolator_model(mass_kg, stack=None, linear_stiffness_n_per_m=None, c_n_s_per_m=0.0, mu=0.0, edge_friction=0.0,
                   c2_n_s2_per_m2=0.0, delay_s=0.0, velocity_scale_m_s=1e-3, c_abs_n_s_per_m=0.0, friction_abs_n=0.0,
                   c2_abs_n_s2_per_m2=0.0, sensor_gain=1.0, k2_n_per_m2=0.0, k3_n_per_m3=0.0, gravity_m_s2=9.81,
                   damper=True):
    """The isolator of these parameters (SI; F_c = mu m g).  ``damper``: a ``damper`` element even at c = 0."""
    if stack is not None:
        elements = [DiskStackElement.from_stack("stack", REL, stack)]
    else:
        elements = [make_element("linear_spring", "spring", REL, stiffness_n_per_m=linear_stiffness_n_per_m)]
    if k2_n_per_m2 or k3_n_per_m3:
        elements.append(make_element("polynomial_spring", "nonlinear_stiffness", REL, k2_n_per_m2=k2_n_per_m2,
                                     k3_n_per_m3=k3_n_per_m3))
    if damper or c_n_s_per_m:
        elements.append(make_element("viscous", "damper", REL, c_n_s_per_m=c_n_s_per_m))
    vs = {"velocity_scale_m_s": velocity_scale_m_s}
    if mu:
        elements.append(make_element("coulomb", "friction", REL, friction_force_n=mu * mass_kg * gravity_m_s2, **vs))
    if edge_friction:
        elements.append(make_element("edge_friction", "edge_friction", REL, friction_coefficient=edge_friction,
                                     spring="stack", **vs))
    if c2_n_s2_per_m2:
        elements.append(make_element("quadratic_damping", "quadratic_damping", REL, c2_n_s2_per_m2=c2_n_s2_per_m2))
    if c_abs_n_s_per_m:
        elements.append(make_element("viscous", "ground_damper", ABS, c_n_s_per_m=c_abs_n_s_per_m))
    if friction_abs_n:
        elements.append(make_element("coulomb", "ground_friction", ABS, friction_force_n=friction_abs_n, **vs))
    if c2_abs_n_s2_per_m2:
        elements.append(make_element("quadratic_damping", "ground_quadratic_damping", ABS,
                                     c2_n_s2_per_m2=c2_abs_n_s2_per_m2))
    model = isolator("test-isolator", mass_kg, elements, gravity_m_s2)
    if delay_s:
        model = model.with_sensor_term("mass_accelerometer", SensorDelay({"delay_s": delay_s}))
    if sensor_gain != 1.0:
        model = model.with_sensor_term("mass_accelerometer", SensorGain({"gain": sensor_gain}))
    return model
