"""Viscous damping: the declared c re-estimated (``c_n_s_per_mm``, parameters_refit), or
``viscous_damping`` (this project's name) when the declared model has none; relative (on
dD/dt, CombinedDamper) or absolute (a dashpot to the ground on the mass velocity,
AbsoluteDamper).  Signature: the same equivalent damping at every amplitude and frequency."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import Candidate, Effect, Param


class ViscousDamping(Effect):
    name = "viscous_damping"
    vocabulary = "project"
    velocity_dependent = True
    system = "CombinedDamper (relative) / AbsoluteDamper (absolute)"

    def dynamic_candidates(self, ctx):
        c_ref = ctx.c_ref_n_s_per_m
        c_param = Param("c_n_s_per_mm", lambda s: s.c_n_s_per_m * 1e-3,
                        lambda s, v: s.with_(c_n_s_per_m=max(v, 0.0) * 1e3), 0.0, 1e3, step=0.02 * c_ref * 1e-3,
                        scan=(0.0, 6.0 * c_ref * 1e-3))
        if ctx.damping_model in ("viscous", "viscous+coulomb"):
            rel = Candidate("c_n_s_per_mm", "refit", (c_param,), "declared viscous c re-estimated")
        else:
            rel = Candidate(self.name, "effect", (c_param,), "viscous damping the declared model lacks")
        absolute = Candidate(self.name, "effect",
                             (Param("c_abs_n_s_per_mm", lambda s: s.c_abs_n_s_per_m * 1e-3,
                                    lambda s, v: s.with_(c_abs_n_s_per_m=max(v, 0.0) * 1e3), 0.0, 1e3,
                                    step=0.02 * c_ref * 1e-3, scan=(0.0, 6.0 * c_ref * 1e-3)),),
                             "viscous damping between the mass and the ground (air, a bearing): c_a v",
                             acts_on="absolute")
        return [rel, absolute]

    def evidence(self, ctx):
        out = ev.regression(ctx, "c_n_s_per_mm" if ctx.acts_on == "relative" else f"{self.name} (absolute)")
        law = ctx.diagnostics.get("damping_law", {})
        if law and ctx.decision is not None and ctx.acts_on == "relative":
            out.append(f"the equivalent-damping error is the same at every amplitude and frequency (R^2 "
                       f"{law['viscous']['r2']:.2f})")
        return out + ev.simulation(ctx)
