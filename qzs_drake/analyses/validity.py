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

from qzs_drake.elements.disk_stack import (TOLERANCE_FRACTION_OF_H0, disk_deflections_from_positions,  # noqa: F401
                                           disk_stack_warnings)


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
