"""``backlash`` (added by the format's additions): a dead band after each reversal of motion: a
gap b in series with the friction element, reached through a contact stiffness k_e
(static_fit.backlash_friction_n).  A static-test effect: the force falls to zero after each
reversal, stays there across the gap, and rises again to the friction force."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import Candidate, Effect, Param


class Backlash(Effect):
    name = "backlash"
    elements = {}  # the static model only (no element of the dynamic model yet)

    def static_candidates(self, ctx):
        if not ctx.both_directions:
            return []
        span = max(ctx.d_max_m - ctx.d_min_m, 1e-9)
        k_ref = ctx.force_scale_n / (0.02 * span)
        return [Candidate(self.name, "effect", (
            Param("backlash_mm", lambda s: s.backlash_m * 1e3, lambda s, v: s.with_(backlash_m=max(v, 0.0) * 1e-3),
                  0.0, 0.5 * span * 1e3, step=max(1e-3, 1e-3 * span * 1e3), scan=(0.0, 0.3 * span * 1e3)),
            Param("engagement_stiffness_n_per_mm",
                  lambda s: (s.engagement_stiffness_n_per_m if s.engagement_stiffness_n_per_m < 1e300
                             else 10.0 * k_ref) * 1e-3,
                  lambda s, v: s.with_(engagement_stiffness_n_per_m=max(v, 1e-9) * 1e3), 1e-6 * k_ref * 1e-3,
                  1e4 * k_ref * 1e-3, step=0.01 * k_ref * 1e-3, scan=(0.05 * k_ref * 1e-3, 20.0 * k_ref * 1e-3))),
            "a dead band after each reversal: a gap b in series with the friction element (contact stiffness k_e)",
            available=lambda state: state.friction_force_n > 0)]

    def evidence(self, ctx):
        out = []
        st = ctx.static
        if st is not None and "backlash_mm" in st.params_final:
            p = st.params_final
            ramp = p.get("friction_force_n", 0.0) / max(p["engagement_stiffness_n_per_mm"], 1e-300)
            out.append(f"after each reversal the force crosses a dead band of about {p['backlash_mm'] + 2 * ramp:.3g} mm "
                       f"(gap {p['backlash_mm']:.3g} mm and two ramps of {ramp:.3g} mm) before friction slips again")
        return out + ev.static_step(ctx, self.name)
