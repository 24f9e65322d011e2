"""The vectorised force of a series disk stack along its loading path, from the physics
layer's solvers (one solver source with the plant, ``DiskStackPlant``).

Seed 000 Fig. 6: a series stack with a massless node, P_top(D - u) = P_bottom(u), with the
disks' end stops (``ConedDisk.force_with_stop_n``).  Two disks: the closed-form node
solver :meth:`qzs_drake.physics.two_disk_node.TwoDiskNode.solve` on the whole array.
More disks: ``DiskStack.track_state`` point by point.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.physics.disk_stack import DiskStack

TABLE_POINTS = 281  # loading path tabulated on [-0.5, 3] x the summed cone heights (branch guesses)


def stack_force_n(stack: DiskStack, D, cache=None, with_stiffness: bool = False):
    """Elastic force (N) of a series stack at compressions D (m), on the loading-path branch.

    One disk: its law with the seat contact.  Two disks: the node solution of
    :meth:`TwoDiskNode.solve <qzs_drake.physics.two_disk_node.TwoDiskNode.solve>`; for a
    stack with branches (snap-through) the internally stable one nearest the loading path
    ``DiskStack.track_path`` tabulates (``cache["table"]``), for any other the only one.
    More disks: ``DiskStack.track_state`` from the tabulated split.  The force is the
    disks' own (negative in tension, D < 0; the plant's lift-off is not applied here).
    ``with_stiffness``: also return the stack stiffness dF/dD = 1 / sum(1/k_i) (N/m).
    ``cache``: a dict kept with the stack (the loading-path table).
    """
    D = np.asarray(D, dtype=float)
    disks = stack.disks
    if len(disks) == 1:
        disk = disks[0]
        F = disk.force_with_stop_n(D)
        return (F, disk.stiffness_with_stop_n_per_m(D)) if with_stiffness else F
    cache = {} if cache is None else cache
    if len(disks) == 2:
        previous = None
        if not stack.has_unique_split:
            grid, splits = _loading_path(stack, cache)
            previous = np.interp(D, grid, splits[:, 1])
        sol = stack.node.solve(D, previous)
        return (sol.force_n, sol.stiffness_n_per_m) if with_stiffness else sol.force_n
    grid, splits = _loading_path(stack, cache)
    F = np.empty(D.shape)
    K = np.empty(D.shape)
    for i, Di in enumerate(D.reshape(-1)):
        guess = [np.interp(Di, grid, splits[:, j]) for j in range(len(disks))]
        st, _ = stack.track_state(float(Di), guess)
        F.reshape(-1)[i] = st.force_n
        K.reshape(-1)[i] = st.stack_stiffness_n_per_m
    return (F, K) if with_stiffness else F


def _loading_path(stack: DiskStack, cache: dict):
    """(D grid, disk deflections) of the stack's loading path, tabulated once per stack."""
    if "table" not in cache:
        h_sum = sum(d.cone_height_m for d in stack.disks)
        grid = np.linspace(-0.5 * h_sum, 3.0 * h_sum, TABLE_POINTS)
        states = stack.track_path(grid)
        cache["table"] = (grid, np.array([st.disk_deflections_m for st in states]))
    return cache["table"]
