"""``coulomb_friction``: a friction force of constant size, F_c sgn(velocity) (seed 000 Fig. 5).

Relative (in the isolator): F_c = mu m g, on dD/dt, in systems.combined_damper.CombinedDamper.
Absolute (a guide or wall fixed to the floor): F_a on the mass velocity, in
systems.absolute_damper.AbsoluteDamper.  Static test: the loading and unloading branches
split by 2 F_c at every load.  Signature: the equivalent viscous damping 4 F_c / (pi w |Z|)
falls with amplitude (physics_checks.friction_signature).  ``force_n`` is always reported.
"""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import Candidate, Effect, Param, coulomb_candidate, mu_param, \
    velocity_scale_param


class CoulombFriction(Effect):
    name = "coulomb_friction"
    velocity_dependent = True
    system = "CombinedDamper (relative) / AbsoluteDamper (absolute)"
    description = "dry friction of constant size"

    def dynamic_candidates(self, ctx):
        load = ctx.declared.mass_kg * ctx.declared.gravity_m_s2
        if ctx.damping_model in ("coulomb", "viscous+coulomb"):
            rel = Candidate("mu", "refit", (mu_param(),), "declared Coulomb mu re-estimated", signature="friction")
        else:
            rel = coulomb_candidate(ctx.velocity_scale_m_s)
        absolute = Candidate(
            self.name, "effect",
            (Param("force_n", lambda s: s.friction_abs_n, lambda s, v: s.with_(friction_abs_n=max(v, 0.0)),
                   0.0, 2.0 * load, step=1e-3 * load, scan=(0.0, 0.1 * load)),
             velocity_scale_param(ctx.velocity_scale_m_s)),
            "dry friction between the mass and the ground (a guide, a wall): F_a tanh(v / v_s) against the "
            "mass velocity", acts_on="absolute")
        return [rel, absolute]

    def static_candidates(self, ctx):
        if not ctx.both_directions:
            return []
        F = ctx.force_scale_n
        return [Candidate(self.name, "effect", (
            Param("friction_force_n", lambda s: s.friction_force_n, lambda s, v: s.with_(friction_force_n=max(v, 0.0)),
                  0.0, F, step=max(0.01, 1e-4 * F), scan=(0.0, 0.8 * F)),),
            "a constant friction force: the curves split by 2 F_c at every load, independent of the spring force")]

    def report_parameters(self, params, spec_after, spec_declared):
        params = dict(params)
        mg = spec_after.mass_kg * spec_after.gravity_m_s2
        if "friction_force_n" in params:
            return {"force_n": params.pop("friction_force_n"), **params}
        if "force_n" in params:
            params["mu"] = params["force_n"] / mg
            return params
        if "mu" in params:
            return {"force_n": params["mu"] * mg, **params}
        return params

    def evidence(self, ctx):
        out = ev.regression(ctx, self.name if ctx.acts_on == "relative" else f"{self.name} (absolute)")
        law = ctx.diagnostics.get("damping_law", {})
        if law and ctx.decision is not None and ctx.acts_on == "relative" and not ctx.decision.physics:
            out.append(f"the equivalent-damping error falls as 1/(w|Z|) across runs (R^2 {law['friction']['r2']:.2f}; "
                       f"viscous R^2 {law['viscous']['r2']:.2f}), as friction does")
        if ctx.acts_on == "absolute" and ctx.decision is not None:
            out.append("the force opposes the mass's own velocity (a ground-fixed guide), which below resonance is "
                       "nearly the base velocity while the stack's relative motion is small")
        st = ctx.static
        if st is not None:
            step = next((s for s in st.steps if s.candidate == self.name), None)
            if step is not None and "spring_edge_friction" in step.alternatives:
                out.append(f"a force-proportional friction (spring_edge_friction) leaves "
                           f"{(step.alternatives['spring_edge_friction'] / st.force_n.size) ** 0.5:.3g} N rms against "
                           f"{(step.ssr_after / st.force_n.size) ** 0.5:.3g} N for a constant one")
        return out + ev.static_step(ctx, self.name) + ev.simulation(ctx)
