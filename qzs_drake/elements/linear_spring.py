"""``linear_spring``: F = k (D + D_0), a coil spring, a rubber mount, a rig's frame.

D_0 (``preload_compression_m``) is the spring's compression when the element's nodes sit at
their reference positions (0 for a model whose positions start from the unloaded rig).
The measurement format's linear-spring rig (meta.json ``"spring": {"model": "linear"}``).
Bilateral: a compression below 0 is reported (the mass would lift off a real spring).
"""

from __future__ import annotations

import numpy as np

from qzs_drake.elements.base import ARRAY, Element, Parameter
from qzs_drake.elements.registry import register


@register
class LinearSpring(Element):
    TYPE = "linear_spring"
    ROLE = "spring"
    DESCRIPTION = "linear spring F = k (D + D0)"
    CALIBRATION = "declared_stiffness"  # refit k_n_per_mm
    PARAMETERS = (
        Parameter("stiffness_n_per_m", "N/m", "k_n_per_mm", 1e3, low=0.0, low_inclusive=False, high=1e12),
        Parameter("preload_compression_m", "m", "preload_compression_mm", 1e-3, low=-1e3, high=1e3, default=0.0,
                  description="compression at the reference positions"),
    )

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        k, D0 = p[0], p[1]
        return k * (D + D0)

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        shape = np.shape(D)
        return {"D": np.full(shape, p[0]), "Ddot": np.zeros(shape)}

    def quasi_static_force(self, D, direction=1):
        return self.force(ARRAY, self.values, np.asarray(D, dtype=float), 0.0)

    def static_deflections(self, load_n):
        k, D0 = self.values
        return [load_n / k - D0]

    def range_warnings(self, D):
        D = np.asarray(D, dtype=float) + self.values[1]
        if D.size and np.min(D) < 0.0:
            return [f"{self.name}: spring compression below 0 (min {np.min(D) * 1e3:.4g} mm): the mass lifts off "
                    f"the spring"]
        return []
