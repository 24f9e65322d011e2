"""``coulomb_friction``: a friction force of constant size, F_c sgn(velocity) (seed 000 Fig. 5).

Relative (in the isolator): the ``coulomb`` element ``friction`` between the mass and the
base, F_c = mu m g on dD/dt (refit ``mu`` when meta.json declares it).  Absolute (a guide or
wall fixed to the floor): the ``coulomb`` element ``ground_friction`` between the mass and
the ground, F_a on the mass velocity.  Static test: the loading and unloading branches
split by 2 F_c at every load (static_fit.StaticState.friction_force_n).  Signature: the
equivalent viscous damping 4 F_c / (pi w |Z|) falls with amplitude
(physics_checks.friction_signature).  ``force_n`` is always reported, and ``mu`` with it.
"""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import (FRICTION, GROUND_FRICTION, Candidate, Effect, Param,
                                                         coulomb_candidate, element_value, mu_param,
                                                         shared_velocity_scale_m_s, velocity_scale_param,
                                                         with_element_value)


class CoulombFriction(Effect):
    name = "coulomb_friction"
    velocity_dependent = True
    elements = {"relative": FRICTION, "absolute": GROUND_FRICTION}
    description = "dry friction of constant size"

    def dynamic_candidates(self, ctx):
        load = ctx.declared.mass_kg * ctx.declared.gravity_m_s2
        vs0 = ctx.declared_velocity_scale_m_s
        if ctx.damping_model in ("coulomb", "viscous+coulomb"):
            rel = Candidate("mu", "refit", (mu_param(vs0, ctx.keep),), "declared Coulomb mu re-estimated",
                            signature="friction", element=FRICTION)
        else:
            rel = coulomb_candidate(ctx.velocity_scale_m_s, vs0, ctx.keep)

        def set_force(s, v):
            return with_element_value(s, GROUND_FRICTION, "friction_force_n", max(v, 0.0), ctx.keep,
                                      velocity_scale_m_s=shared_velocity_scale_m_s(s, vs0))

        absolute = Candidate(
            self.name, "effect",
            (Param("force_n", lambda s: element_value(s, GROUND_FRICTION.name, "friction_force_n"), set_force,
                   0.0, 2.0 * load, step=1e-3 * load, scan=(0.0, 0.1 * load)),
             velocity_scale_param(ctx.velocity_scale_m_s, vs0)),
            "dry friction between the mass and the ground (a guide, a wall): F_a tanh(v / v_s) against the "
            "mass velocity", acts_on="absolute", element=GROUND_FRICTION)
        return [rel, absolute]

    def static_candidates(self, ctx):
        if not ctx.both_directions:
            return []
        F = ctx.force_scale_n
        return [Candidate(self.name, "effect", (
            Param("friction_force_n", lambda s: s.friction_force_n, lambda s, v: s.with_(friction_force_n=max(v, 0.0)),
                  0.0, F, step=max(0.01, 1e-4 * F), scan=(0.0, 0.8 * F)),),
            "a constant friction force: the curves split by 2 F_c at every load, independent of the spring force",
            element=FRICTION)]

    def report_parameters(self, params, model_after, model_declared):
        params = dict(params)
        mg = model_after.mass_kg * model_after.gravity_m_s2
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
