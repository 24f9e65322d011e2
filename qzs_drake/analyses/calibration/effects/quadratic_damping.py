"""``quadratic_damping``: velocity-squared damping c2 v |v|; relative (the ``quadratic_damping``
element ``quadratic_damping`` between the mass and the base, on dD/dt) or absolute (air drag
on the mass velocity: ``ground_quadratic_damping`` between the mass and the ground).
Signature: the equivalent damping 8 c2 w |Z| / (3 pi) grows with the velocity amplitude."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import (GROUND_QUADRATIC, QUADRATIC, Candidate, Effect, Param,
                                                         element_value, with_element_value)
from qzs_drake.elements.quadratic_damping import QuadraticDamping as QuadraticElement

C2_MAX = QuadraticElement.PARAMETERS[0].high  # the element's own bound (N s^2/m^2)


def c2_param(key: str, ref, step: float, keep=()) -> Param:
    return Param(key, lambda s: element_value(s, ref.name, "c2_n_s2_per_m2"),
                 lambda s, v: with_element_value(s, ref, "c2_n_s2_per_m2", min(max(v, 0.0), C2_MAX), keep),
                 0.0, C2_MAX, step=step, scan=(0.0, 400.0 * step))


class QuadraticDamping(Effect):
    name = "quadratic_damping"
    velocity_dependent = True
    elements = {"relative": QUADRATIC, "absolute": GROUND_QUADRATIC}

    def dynamic_candidates(self, ctx):
        step = 0.02 * ctx.c_ref_n_s_per_m / max(ctx.velocity_scale_m_s, 1e-6)
        rel = Candidate(self.name, "effect", (c2_param("c2_n_s2_per_m2", QUADRATIC, step, ctx.keep),),
                        "velocity-squared damping c2 dD/dt |dD/dt|", element=QUADRATIC)
        absolute = Candidate(self.name, "effect", (c2_param("c2_abs_n_s2_per_m2", GROUND_QUADRATIC, step, ctx.keep),),
                             "velocity-squared drag on the mass (air): c2_a v |v|", acts_on="absolute",
                             element=GROUND_QUADRATIC)
        return [rel, absolute]

    def evidence(self, ctx):
        out = ev.regression(ctx, self.name if ctx.acts_on == "relative" else f"{self.name} (absolute)")
        law = ctx.diagnostics.get("damping_law", {})
        if law and ctx.decision is not None:
            out.append(f"the equivalent-damping error grows with the relative velocity amplitude (R^2 "
                       f"{law['quadratic']['r2']:.2f}; viscous R^2 {law['viscous']['r2']:.2f})")
        return out + ev.simulation(ctx)
