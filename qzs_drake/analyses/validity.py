"""Where a model's answer leaves its valid range: warnings for every result row.

Each function takes logged signals (SI) and the model's geometry and returns a list of
warnings (plain text, one per finding, each naming the signal, its extreme and the bound).
An empty list means the record stayed inside the range the model was made for.

Disk stack (coned disks in series, seed 000; Almen-Laszlo, DIN EN 16983):
  * total compression D < 0: the stack would be in tension; a real stack is not attached
    to the mass, which lifts off (modelled by the plant: the stack force is zero there,
    ``physics.disk_stack.stack_force_on_mass_n``; the landing is an ideal contact);
  * a disk's deflection s_i < 0 (the same, for one disk) or s_i > 2 h0_i: inverted by more
    than its cone height;
  * D > sum(h0) + max(h0): the whole stack that far past flat.
  Up to flat plus one cone height is the stack's usable stroke (the same bound as
  ``DiskStack.stable_equilibria_for_load``): a QZS stack works around flat (h/t near
  sqrt(2) has its zero stiffness there), but further on the disks would be inverted far
  past flat, which a real stack cannot reach (they bottom out on each other or the seats),
  and the plant's stiff seat contact (``ConedDisk.force_with_stop_n``) takes over.
  These are computed from the logged deflections and the public geometry
  (``DiskStack.disks``, ``ConedDisk.cone_height_m``), so they hold whatever end-stop model
  the plant carries.

Quarter car (seed 001): travel beyond the travel limit (the bump / rebound stops), the
tyre off the ground for part of the record, a static sag that is not small against the
travel, and a road or hub amplitude far beyond what the suspension can take.
"""

from __future__ import annotations

import numpy as np

# A deflection within this fraction of a cone height of a bound is not reported
# (the logged samples carry integration error of order the accuracy, 1e-6 m).
TOLERANCE_FRACTION_OF_H0 = 1e-3


def disk_stack_warnings(stack, deflection_m, disk_deflections_m=None) -> list:
    """Warnings for a record of the stack's total compression ``deflection_m`` (m, array)
    and, optionally, each disk's deflection ``disk_deflections_m`` (m, shape (n, N disks))."""
    D = np.asarray(deflection_m, dtype=float)
    if D.size == 0:
        return []
    h0 = np.array([d.cone_height_m for d in stack.disks])
    tol = TOLERANCE_FRACTION_OF_H0 * float(h0.min())
    out = []
    lo, hi, flat = float(D.min()), float(D.max()), float(h0.sum())
    stroke = flat + float(h0.max())
    if lo < -tol:
        out.append(f"stack in tension: deflection down to {lo * 1e3:.4g} mm (< 0): the mass lifted off the "
                   f"stack and flew (the plant models lift-off; the landing is an ideal, lossless contact)")
    if hi > stroke + tol:
        out.append(f"stack far past flat: deflection up to {hi * 1e3:.4g} mm (flat at {flat * 1e3:.4g} mm, "
                   f"usable stroke {stroke * 1e3:.4g} mm): the disks are on their seats (the plant's stiff "
                   f"elastic seat contact, no loss; the Almen-Laszlo cubic is used up to the seats)")
    if disk_deflections_m is not None:
        s = np.asarray(disk_deflections_m, dtype=float).reshape(D.size, -1)
        for i in range(s.shape[1]):
            smin, smax = float(s[:, i].min()), float(s[:, i].max())
            if smin < -tol and not lo < -tol:
                out.append(f"disk {i + 1} in tension: deflection down to {smin * 1e3:.4g} mm (< 0)")
            if smax > 2.0 * h0[i] + tol:
                out.append(f"disk {i + 1} far past flat: deflection up to {smax * 1e3:.4g} mm (flat at "
                           f"{h0[i] * 1e3:.4g} mm, inverted by more than its cone height): on its seat")
    return out


def disk_deflections_from_positions(mass_position_m, node_positions_m, base_position_m) -> np.ndarray:
    """Each disk's deflection (m), top first, from the logged positions (m): the mass (top of
    the stack), the nodes between the disks (top first) and the base.  s_i = p_(i+1) - p_i
    with p_0 the mass and p_N the base (compression positive)."""
    x = np.asarray(mass_position_m, dtype=float).reshape(-1, 1)
    nodes = np.asarray(node_positions_m, dtype=float).reshape(x.shape[0], -1)
    xb = np.asarray(base_position_m, dtype=float).reshape(-1, 1)
    p = np.hstack([x, nodes, xb])
    return np.diff(p, axis=1)


def quarter_car_warnings(travel_m, travel_limit_m, tyre_loaded=None, end_stops=None, what: str = "") -> list:
    """Warnings for a quarter-car record: wheel travel ``travel_m`` (m, compression +) past the
    travel limit (where the stops begin, +/- ``travel_limit_m``), deeper into a stop than its
    usable compression (``end_stops``: ``qzs_drake.physics.end_stops.EndStops``), and the tyre
    off the ground (``tyre_loaded``: truthy where the tyre carries load)."""
    d = np.asarray(travel_m, dtype=float)
    out = []
    prefix = f"{what}: " if what else ""
    if d.size:
        sides = (("bump (compression)", float(d.max()), None if end_stops is None else end_stops.bump),
                 ("rebound (extension)", -float(d.min()), None if end_stops is None else end_stops.rebound))
        for side, value, stop in sides:
            start = float(travel_limit_m) if stop is None else stop.clearance_m
            if value > start * (1 + 1e-6):
                past = value - start
                if stop is None:
                    out.append(f"{prefix}wheel travel reaches {value * 1e3:.4g} mm in {side}, beyond the "
                               f"+/-{start * 1e3:.4g} mm travel (no end stops in this model)")
                elif past > stop.usable_compression_m:
                    out.append(f"{prefix}wheel travel reaches {value * 1e3:.4g} mm in {side}, {past * 1e3:.3g} mm "
                               f"into the stop, beyond its usable compression of "
                               f"{stop.usable_compression_m * 1e3:.3g} mm (the elastomer would be solid; "
                               f"outside the model's range)")
    if tyre_loaded is not None:
        loaded = np.asarray(tyre_loaded, dtype=bool)
        if loaded.size and not loaded.all():
            out.append(f"{prefix}the tyre is off the ground {np.mean(~loaded) * 100:.3g} % of the time (no road "
                       f"holding then)")
    return out


def excitation_warnings(amplitude_m, travel_limit_m, what: str) -> list:
    """An input amplitude beyond the travel the suspension has (the model was not made for it)."""
    if amplitude_m > travel_limit_m:
        return [f"{what}: amplitude {amplitude_m * 1e3:.4g} mm is beyond the suspension's travel of "
                f"+/-{travel_limit_m * 1e3:.4g} mm; the result is dominated by the stops and the "
                f"model's limits"]
    return []
