"""The disk-stack outputs of a design whose model has one disk stack (``features.disk_stack_support``):
seed 000's isolator, the two-mass isolator, a calibrated stack, the Bouc-Wen isolator.

statics (``qzs_drake.physics.disk_stack``), the stack under the load it carries at rest, F =
the weight of the body on top of it and of every body resting on that one (m g for seed 000):

* ``load_n``: that load;
* ``n_stable_equilibria``: stable equilibria under the dead load (0: the stack cannot carry it);
* ``equilibrium_deflection_mm``, ``tangent_stiffness_n_per_mm``: of the lowest one,
  k = 1 / sum(1/k_i) (seed 000 Fig. 6);
* along the quasi-static loading path (displacement-controlled, 0 .. sum h0 + max h0):
  ``min_stiffness_n_per_mm`` and ``qzs_load_n``, the force where the stiffness is least
  (the load the stack is most nearly QZS at); the QZS band (stiffness below
  ``qzs_threshold_n_per_mm``) that holds the load, else the one nearest it in force
  (``qzs_band_*``; None when the stack is never that soft) and ``load_in_qzs_band``;
* snap-through loads: where the path's stiffness turns from positive to negative the
  force is at a local maximum; under a dead load the mass snaps through there
  (``n_snap_through``, the first one ``snap_through_load_n``);
* ``max_h_over_t``: the largest h0/t of the disks (zero stiffness at flat: sqrt 2 in DIN
  form, 1.4164 in the seed's form).

linear of seed 000's rig (``features.is_disk_stack_isolator``: one body on one disk stack to
the excitation node; ``qzs_drake.analyses.linearization.linearize_disk_stack``, Drake
``Linearize``): f_n and zeta of the lowest mode, the undamped f_n and the tangent stiffness
(``outputs_rig.ONE_BODY_LINEAR_COLUMNS``); empty when the stack cannot carry the load
(``statics.n_stable_equilibria`` 0).
"""

from __future__ import annotations

import numpy as np

from qzs_drake.analyses.linearization import linearize_disk_stack
from qzs_drake.analyses.study.features import disk_stack_support
from qzs_drake.analyses.study.outputs_rig import ONE_BODY_LINEAR_COLUMNS, one_body_linear
from qzs_drake.errors import InputError
from qzs_drake.physics.disk_stack import NoEquilibriumError

STATICS_COLUMNS = ("load_n", "n_stable_equilibria", "equilibrium_deflection_mm", "tangent_stiffness_n_per_mm",
                   "min_stiffness_n_per_mm", "qzs_load_n", "qzs_band_force_min_n", "qzs_band_force_max_n",
                   "qzs_band_deflection_min_mm", "qzs_band_deflection_max_mm", "load_in_qzs_band",
                   "n_snap_through", "snap_through_load_n", "max_h_over_t")
LINEAR_COLUMNS = ONE_BODY_LINEAR_COLUMNS


def parse_statics_options(obj, where, path) -> dict:
    """``qzs_threshold_n_per_mm`` (default 2) and ``n_points`` of the loading path (default 801)."""
    return {"qzs_threshold_n_per_mm": where.number(obj, "qzs_threshold_n_per_mm", path, low=0.0,
                                                   low_inclusive=False, default=2.0),
            "n_points": where.number(obj, "n_points", path, low=51, high=20001, integer=True, default=801)}


def statics(model, options) -> dict:
    """The columns :data:`STATICS_COLUMNS` of the model's disk stack (see the module docstring)."""
    support = disk_stack_support(model)
    if support is None:
        raise InputError(f"model {model.name!r}: the disk-stack statics need one disk stack carrying a determinate "
                         f"load")
    element, load = support
    stack = element.stack
    out = dict.fromkeys(STATICS_COLUMNS)
    out["load_n"] = load
    out["max_h_over_t"] = max(d.height_to_thickness for d in stack.disks)
    try:
        stable = stack.stable_equilibria_for_load(load)
    except NoEquilibriumError:
        stable = []
    out["n_stable_equilibria"] = len(stable)
    if stable:
        out["equilibrium_deflection_mm"] = stable[0].total_deflection_m * 1e3
        out["tangent_stiffness_n_per_mm"] = stable[0].stack_stiffness_n_per_m * 1e-3
    d_max = sum(d.cone_height_m for d in stack.disks) + max(d.cone_height_m for d in stack.disks)
    n = options["n_points"]
    path = stack.track_path(np.linspace(0.0, d_max, n))
    k = np.array([st.stack_stiffness_n_per_m for st in path])
    f = np.array([st.force_n for st in path])
    i = int(np.argmin(k))
    out["min_stiffness_n_per_mm"] = float(k[i]) * 1e-3
    out["qzs_load_n"] = float(f[i])
    snaps = [float(f[j]) for j in range(1, n) if k[j - 1] > 0.0 >= k[j]]
    out["n_snap_through"] = len(snaps)
    out["snap_through_load_n"] = snaps[0] if snaps else None
    bands = stack.qzs_band(options["qzs_threshold_n_per_mm"] * 1e3, max_deflection_m=d_max, n_points=n)
    out["load_in_qzs_band"] = any(b["force_n"][0] <= load <= b["force_n"][1] for b in bands)
    if bands:
        def distance(b):
            lo, hi = b["force_n"]
            return 0.0 if lo <= load <= hi else min(abs(load - lo), abs(load - hi))

        b = min(bands, key=distance)
        out["qzs_band_force_min_n"], out["qzs_band_force_max_n"] = b["force_n"]
        out["qzs_band_deflection_min_mm"], out["qzs_band_deflection_max_mm"] = (x * 1e3 for x in b["deflection_m"])
    return out


def linear(model, options) -> dict:
    """The columns :data:`LINEAR_COLUMNS` of seed 000's rig by ``linearize_disk_stack``."""
    try:
        rep = linearize_disk_stack(model)
    except NoEquilibriumError:  # the stack cannot carry the load: no linearisation (statics says so)
        return dict.fromkeys(LINEAR_COLUMNS)
    return one_body_linear(rep)
