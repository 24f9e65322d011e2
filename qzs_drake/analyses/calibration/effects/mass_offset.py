"""``mass_offset``: undeclared mass on the stack (changes the operating point and the inertia;
the plant's mass).  Signature: an equivalent-stiffness error that moves the resonance, and the
fitted mass moves it back (physics_checks.resonance_signature)."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import Candidate, Effect, Param


class MassOffset(Effect):
    name = "mass_offset"
    system = "DiskStackPlant (mass)"

    def dynamic_candidates(self, ctx):
        if ctx.declared.stack is None:
            return []
        m0 = ctx.declared.mass_kg
        return [Candidate(self.name, "effect",
                          (Param("mass_offset_kg", lambda s, m0=m0: s.mass_kg - m0,
                                 lambda s, v, m0=m0: s.with_(mass_kg=m0 + v), -0.5 * m0, m0, step=0.002 * m0,
                                 scan=(-0.25 * m0, 0.25 * m0)),),
                          "undeclared mass on the stack (changes the operating point and the inertia)",
                          signature="resonance")]

    def report_parameters(self, params, spec_after, spec_declared):
        return {**params, "mass_kg": spec_declared.mass_kg + params["mass_offset_kg"]}

    def evidence(self, ctx):
        return ev.regression(ctx, self.name) + ev.stiffness(ctx) + ev.simulation(ctx)
