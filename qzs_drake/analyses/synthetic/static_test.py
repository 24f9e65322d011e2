"""The quasi-static force-deflection test of the true isolator (static.csv).

Path: deflection 0 -> D_max (loading, ``points_per_branch`` points) -> 0 (unloading),
``cycles`` times, with the turning points written once.  Force: the sum, along the path,
of the quasi-static forces of the true model's elements between the mass and the base (the
isolator the test machine compresses), each by its own law
(``Element.quasi_static_force(D, direction)``):

* springs: a disk stack on its loading path (``disk_stack``, end stops included; a stack
  whose split is not unique is followed branch by branch, ``DiskStack.track_path``, so a
  snap-through shows on the way back), a linear spring k D;
* friction at its sliding value for the direction of motion (``coulomb``: +-F_c;
  ``edge_friction``: F_ref (1/(1 -+ w) - 1) of the spring it reads, DIN EN 16984);
  viscous and quadratic damping nothing;
* a Bouc-Wen element along its loop (``BoucWen.hysteretic_path`` from z = 0 at D = 0).

plus white force noise.  The force is signed: friction can make it negative while
unloading.  Elements between the mass and the ground (``acts_on: "absolute"``) act on the
mass in the rig, not on the isolator in the test machine: they are not in the test.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.analyses.synthetic.config import StaticTestSpec
from qzs_drake.analyses.synthetic.effects import BASE, BODY, spring_of
from qzs_drake.errors import InputError
from qzs_drake.params.model import RigModel


def static_path_m(model: RigModel, spec: StaticTestSpec):
    """(deflection m, direction +1 loading / -1 unloading) of the test's path."""
    spring = spring_of(model)
    if spec.max_deflection_mm is not None:
        d_max = spec.max_deflection_mm * 1e-3
    elif spring.TYPE == "disk_stack":
        d_max = 1.25 * sum(d.cone_height_m for d in spring.stack.disks)
    else:
        d_max = 2.0 * model.mass_kg * model.gravity_m_s2 / spring.value("stiffness_n_per_m")
    n = int(spec.points_per_branch)
    up = np.linspace(0.0, d_max, n)
    D, direction = [up], [np.ones(n)]
    for cycle in range(int(spec.cycles)):
        down = up[::-1][1:]
        D.append(down)
        direction.append(-np.ones(n - 1))
        if cycle + 1 < spec.cycles:
            D.append(up[1:])
            direction.append(np.ones(n - 1))
    return np.concatenate(D), np.concatenate(direction)


def _along_path(element, D, direction, forces):
    """One element's force (N) at every point of the path (``forces``: those computed so far)."""
    if element.REFERENCE:
        reference = element.options["spring"]
        if reference not in forces or not hasattr(element, "quasi_static_force_on"):
            raise InputError(f"static test: element {element.name!r} (type {element.TYPE!r}) reads the force of "
                             f"{reference!r}, which the static test cannot give it")
        return _by_direction(direction, lambda mask, sign: element.quasi_static_force_on(forces[reference][mask], sign))
    if element.N_STATES:
        if not hasattr(element, "hysteretic_path"):
            raise InputError(f"static test: element {element.name!r} (type {element.TYPE!r}) has internal states "
                             "and no quasi-static path law")
        k, alpha = element.value("stiffness_n_per_m"), element.value("alpha")
        z = element.hysteretic_path(np.concatenate([[0.0], D]))[1:]
        return alpha * k * D + (1.0 - alpha) * k * z
    if element.TYPE == "disk_stack" and not element.stack.has_unique_split:
        return np.array([state.force_n for state in element.stack.track_path(D)])
    return _by_direction(direction, lambda mask, sign: element.quasi_static_force(D[mask], sign))


def _by_direction(direction, law):
    """``law(mask, sign)`` on the loading (+1) and the unloading (-1) points of the path."""
    out = np.empty(direction.shape)
    for sign in (1, -1):
        mask = direction == sign
        if np.any(mask):
            out[mask] = law(mask, sign)
    return out


def static_forces(model: RigModel, D, direction) -> dict:
    """{element name: force (N) along the path} of every element between the mass and the base."""
    forces = {}
    elements = model.elements_between(BODY, BASE)
    for element in sorted(elements, key=lambda e: e.REFERENCE):  # the references read a force computed first
        forces[element.name] = _along_path(element, D, direction, forces)
    return {e.name: forces[e.name] for e in elements}


def static_test(model: RigModel, spec: StaticTestSpec, rng):
    """(deflection_mm with the rig's zero, force_n, clean force_n) along the path."""
    D, direction = static_path_m(model, spec)
    spring = spring_of(model)
    forces = static_forces(model, D, direction)
    force = forces[spring.name].copy()
    for name, f in forces.items():
        if name != spring.name:
            force = force + f
    noisy = force + spec.noise_rms_n * rng.standard_normal(D.size)
    return 1e3 * D + spec.zero_offset_mm, noisy, force
