"""``mass_offset``: undeclared mass on the stack (changes the operating point and the inertia;
the body ``mass`` of the model: a Drake numeric parameter of the BodyPlant).  Signature: an
equivalent-stiffness error that moves the resonance, and the fitted mass moves it back
(physics_checks.resonance_signature)."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import MASS_BODY, Candidate, Effect, mass_param


class MassOffset(Effect):
    name = "mass_offset"
    elements = {"relative": MASS_BODY}

    def dynamic_candidates(self, ctx):
        if not ctx.has_stack:
            return []
        return [Candidate(self.name, "effect", (mass_param(ctx.declared.mass_kg),),
                          "undeclared mass on the stack (changes the operating point and the inertia)",
                          signature="resonance", element=MASS_BODY)]

    def report_parameters(self, params, model_after, model_declared):
        return {**params, "mass_kg": model_declared.mass_kg + params["mass_offset_kg"]}

    def evidence(self, ctx):
        return ev.regression(ctx, self.name) + ev.stiffness(ctx) + ev.simulation(ctx)
