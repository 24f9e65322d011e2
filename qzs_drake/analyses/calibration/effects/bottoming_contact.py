"""``bottoming_contact`` (this project's name): the stiff end stop where the spring bottoms out
(disks on each other or the seats): k_c max(0, D - D_c)^2.  A static-test effect: the
dynamic model has no contact system."""

from __future__ import annotations

import math

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import Candidate, Effect, Param


class BottomingContact(Effect):
    name = "bottoming_contact"
    vocabulary = "project"
    elements = {}  # the static model only (the end_stops element has another law)

    def static_candidates(self, ctx):
        d_min, d_max = ctx.d_min_m, ctx.d_max_m
        span = max(d_max - d_min, 1e-9)
        k_ref = ctx.force_scale_n / (0.2 * span) ** 2
        return [Candidate(self.name, "effect", (
            Param("contact_deflection_mm", lambda s: min(s.contact_deflection_m, d_min + 2 * span) * 1e3,
                  lambda s, v: s.with_(contact_deflection_m=v * 1e-3), (d_min + 0.3 * span) * 1e3,
                  (d_min + 1.5 * span) * 1e3, step=0.005,
                  scan=((d_min + 0.5 * span) * 1e3, (d_min + 0.98 * span) * 1e3)),
            Param("contact_stiffness_n_per_mm2", lambda s: s.contact_stiffness_n_per_m2 * 1e-6 or k_ref * 1e-6,
                  lambda s, v: s.with_(contact_stiffness_n_per_m2=max(v, 0.0) * 1e6), 0.0, math.inf,
                  step=0.01 * k_ref * 1e-6)),
            "stiff end stop where the spring bottoms out: k_c max(0, D - D_c)^2")]

    def evidence(self, ctx):
        return ev.static_step(ctx, self.name)
