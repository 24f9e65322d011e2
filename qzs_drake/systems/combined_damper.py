"""All damping effects of the calibration vocabulary in one system (one Python block).

Ports as every damper of ``qzs_drake.systems.dampers``: input ``"stack_kinematics"`` =
[D (m), dD/dt (m/s), F_spring (N)], output ``"force"`` [N, on the mass, upward].
One block instead of an Adder of several dampers, because every Python block costs a
call per derivative evaluation (calibration simulates the model many times):

    F = c dD/dt                                  viscous (seed 000 Fig. 5)
      + F_c sigma                                Coulomb, F_c = mu m g (seed 000 Fig. 5)
      + F_spring (1 / (1 - w sigma) - 1)         edge friction in the disks (DIN EN 16984:
                                                 F/(1 - w) loading, F/(1 + w) unloading)
      + c2 dD/dt |dD/dt|                         quadratic (velocity-squared) damping
    sigma = tanh(dD/dt / v_s)                    smoothed sgn, velocity scale v_s

Each term is the same law as the single-effect dampers (ViscousDamper, CoulombDamper,
SpringEdgeFriction, QuadraticDamper); :func:`combined_force_law` is also used, with
numpy, to evaluate the force on whole arrays.
"""

from __future__ import annotations

from qzs_drake.params.loading import ParameterError
from qzs_drake.systems.dampers import damper_template

PARAMETER_NAMES = ("c_n_s_per_m", "friction_force_n", "edge_friction_coefficient", "c2_n_s2_per_m2",
                   "velocity_scale_m_s")


def combined_force_law(tanh, p, D, Ddot, F):
    """Force (N) for parameters ``p`` in the order of PARAMETER_NAMES; ``tanh`` for the scalar type."""
    c, friction_force, w, c2, vs = p
    force = c * Ddot
    if friction_force or w:
        sigma = tanh(Ddot / vs)
        if friction_force:
            force = force + friction_force * sigma
        if w:
            force = force + F * (1.0 / (1.0 - w * sigma) - 1.0)
    if c2:
        force = force + c2 * Ddot * (abs(Ddot) if not hasattr(Ddot, "value") else
                                     (Ddot if Ddot.value() >= 0 else -Ddot))
    return force


_CombinedDamper_ = damper_template(
    "CombinedDamper", PARAMETER_NAMES, combined_force_law,
    "Viscous + Coulomb + DIN EN 16984 edge friction + quadratic damping in one block "
    "(see qzs_drake.systems.combined_damper).  c in N s/m, F_c in N, w dimensionless "
    "(< 1), c2 in N s^2/m^2, v_s in m/s.")


def CombinedDamper(c_n_s_per_m=0.0, friction_force_n=0.0, edge_friction_coefficient=0.0,
                   c2_n_s2_per_m2=0.0, velocity_scale_m_s=1e-3):
    """A CombinedDamper (float).  Parameters as named; all >= 0, w < 1, v_s > 0."""
    if not 0.0 <= edge_friction_coefficient < 1.0:
        raise ParameterError(f"CombinedDamper.edge_friction_coefficient: must be in [0, 1), "
                             f"got {edge_friction_coefficient!r}")
    return _CombinedDamper_[None](c_n_s_per_m, friction_force_n, edge_friction_coefficient,
                                  c2_n_s2_per_m2, velocity_scale_m_s)
