"""``quadratic_damping``: velocity-squared damping c2 v |v|; relative (on dD/dt, CombinedDamper)
or absolute (air drag on the mass velocity, AbsoluteDamper).  Signature: the equivalent
damping 8 c2 w |Z| / (3 pi) grows with the velocity amplitude."""

from __future__ import annotations

import math

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import Candidate, Effect, Param


class QuadraticDamping(Effect):
    name = "quadratic_damping"
    velocity_dependent = True
    system = "CombinedDamper (relative) / AbsoluteDamper (absolute)"

    def dynamic_candidates(self, ctx):
        step = 0.02 * ctx.c_ref_n_s_per_m / max(ctx.velocity_scale_m_s, 1e-6)
        rel = Candidate(self.name, "effect",
                        (Param("c2_n_s2_per_m2", lambda s: s.c2_n_s2_per_m2,
                               lambda s, v: s.with_(c2_n_s2_per_m2=max(v, 0.0)), 0.0, math.inf, step=step,
                               scan=(0.0, 400.0 * step)),),
                        "velocity-squared damping c2 dD/dt |dD/dt|")
        absolute = Candidate(self.name, "effect",
                             (Param("c2_abs_n_s2_per_m2", lambda s: s.c2_abs_n_s2_per_m2,
                                    lambda s, v: s.with_(c2_abs_n_s2_per_m2=max(v, 0.0)), 0.0, math.inf, step=step,
                                    scan=(0.0, 400.0 * step)),),
                             "velocity-squared drag on the mass (air): c2_a v |v|", acts_on="absolute")
        return [rel, absolute]

    def evidence(self, ctx):
        out = ev.regression(ctx, self.name if ctx.acts_on == "relative" else f"{self.name} (absolute)")
        law = ctx.diagnostics.get("damping_law", {})
        if law and ctx.decision is not None:
            out.append(f"the equivalent-damping error grows with the relative velocity amplitude (R^2 "
                       f"{law['quadratic']['r2']:.2f}; viscous R^2 {law['viscous']['r2']:.2f})")
        return out + ev.simulation(ctx)
