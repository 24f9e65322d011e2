"""``spring_edge_friction``: friction in the disks, proportional to the spring force (DIN EN 16984:
F/(1 - w) loading, F/(1 + w) unloading): the ``edge_friction`` element ``edge_friction`` on the
force of the ``stack``, between the mass and the base.  Static signature: the branches split
by 2 w F at every load (a split that grows with the force; static_fit.StaticState.edge_friction)."""

from __future__ import annotations

import numpy as np

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import EDGE_FRICTION, Candidate, Effect, Param, edge_friction_candidate
from qzs_drake.analyses.calibration.static_split import hysteresis_split


def static_edge_friction_candidate() -> Candidate:
    """w alone, on the static state (a quasi-static test has no velocity to set v_s)."""
    w = Param("w", lambda s: s.edge_friction, lambda s, v: s.with_(edge_friction=min(max(v, 0.0), 0.5)),
              0.0, 0.5, step=1e-3, scan=(0.0, 0.08))
    return Candidate("spring_edge_friction", "effect", (w,),
                     "friction in the disks (DIN EN 16984): F/(1 - w) loading, F/(1 + w) unloading",
                     element=EDGE_FRICTION)


class SpringEdgeFriction(Effect):
    name = "spring_edge_friction"
    velocity_dependent = True
    elements = {"relative": EDGE_FRICTION}

    def dynamic_candidates(self, ctx):
        if not ctx.has_stack or not ctx.include_edge_friction:
            return []
        return [edge_friction_candidate(ctx.velocity_scale_m_s, ctx.declared_velocity_scale_m_s, ctx.keep)]

    def static_candidates(self, ctx):
        return [static_edge_friction_candidate()] if ctx.both_directions else []

    def evidence(self, ctx):
        out = ev.regression(ctx, self.name)
        law = ctx.diagnostics.get("damping_law", {})
        if law and ctx.decision is not None and not ctx.decision.physics:
            out.append(f"the equivalent-damping error falls as 1/(w|Z|) across runs (R^2 {law['friction']['r2']:.2f}; "
                       f"viscous R^2 {law['viscous']['r2']:.2f}), as friction does")
        out += ev.static_step(ctx, self.name)
        st = ctx.static
        if st is not None and self.name in st.accepted:
            h = hysteresis_split(st.deflection_m, st.force_n, st.loading)
            if h["w"].size:
                out.append(f"loading and unloading curves split by {np.mean(h['split_n']):.3g} N on average "
                           f"(w = split / (2 mean force) = {np.median(h['w']):.3g})")
        return out + ev.simulation(ctx)
