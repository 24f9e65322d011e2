"""``spring_edge_friction``: friction in the disks, proportional to the spring force (DIN EN 16984:
F/(1 - w) loading, F/(1 + w) unloading), in systems.combined_damper.CombinedDamper.  Static
signature: the branches split by 2 w F at every load (a split that grows with the force)."""

from __future__ import annotations

import numpy as np

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import Effect, edge_friction_candidate


class SpringEdgeFriction(Effect):
    name = "spring_edge_friction"
    velocity_dependent = True
    system = "CombinedDamper"

    def dynamic_candidates(self, ctx):
        if ctx.declared.stack is None or not ctx.include_edge_friction:
            return []
        c = edge_friction_candidate(velocity_scale_m_s=ctx.velocity_scale_m_s)
        return [c]

    def static_candidates(self, ctx):
        return [edge_friction_candidate(static_only=True)] if ctx.both_directions else []

    def evidence(self, ctx):
        out = ev.regression(ctx, self.name)
        law = ctx.diagnostics.get("damping_law", {})
        if law and ctx.decision is not None and not ctx.decision.physics:
            out.append(f"the equivalent-damping error falls as 1/(w|Z|) across runs (R^2 {law['friction']['r2']:.2f}; "
                       f"viscous R^2 {law['viscous']['r2']:.2f}), as friction does")
        out += ev.static_step(ctx, self.name)
        st = ctx.static
        if st is not None and self.name in st.accepted:
            from qzs_drake.analyses.calibration.static_fit import hysteresis_split

            h = hysteresis_split(st.deflection_m, st.force_n, st.loading)
            if h["w"].size:
                out.append(f"loading and unloading curves split by {np.mean(h['split_n']):.3g} N on average "
                           f"(w = split / (2 mean force) = {np.median(h['w']):.3g})")
        return out + ev.simulation(ctx)
