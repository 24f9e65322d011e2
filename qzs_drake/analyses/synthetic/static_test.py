"""The quasi-static force-deflection test of the true spring (static.csv).

Path: deflection 0 -> D_max (loading, ``points_per_branch`` points) -> 0 (unloading),
``cycles`` times, with the turning points written once.  Force: the true spring's force
along the path (a disk stack followed branch by branch, ``DiskStack.track_path``, end
stops included; a linear spring k D) plus the relative-acting friction terms at their
sliding value for the direction of motion (``effects`` module docstring), plus white
force noise.  The force is signed: friction can make it negative while unloading.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.analyses.synthetic.config import StaticTestSpec
from qzs_drake.analyses.synthetic.effects import TrueModel


def static_path_m(model: TrueModel, spec: StaticTestSpec):
    """(deflection m, direction +1 loading / -1 unloading) of the test's path."""
    if spec.max_deflection_mm is not None:
        d_max = spec.max_deflection_mm * 1e-3
    elif model.stack is not None:
        d_max = 1.25 * sum(d.cone_height_m for d in model.stack.disks)
    else:
        d_max = 2.0 * model.mass_kg * model.gravity_m_s2 / model.linear_stiffness_n_per_m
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


def static_test(model: TrueModel, spec: StaticTestSpec, rng):
    """(deflection_mm with the rig's zero, force_n, clean force_n) along the path."""
    D, direction = static_path_m(model, spec)
    if model.stack is not None:
        elastic = np.array([state.force_n for state in model.stack.track_path(D)])
    else:
        elastic = model.linear_stiffness_n_per_m * D
    force = elastic.copy()
    for term in model.forces:
        if term.static_force_n is not None:
            force = force + term.static_force_n(D, elastic, direction)
    noisy = force + spec.noise_rms_n * rng.standard_normal(D.size)
    return 1e3 * D + spec.zero_offset_mm, noisy, force
