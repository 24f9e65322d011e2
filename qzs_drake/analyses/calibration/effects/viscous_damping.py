"""Viscous damping: the declared c re-estimated (``c_n_s_per_mm``, parameters_refit), or
``viscous_damping`` (this project's name) when the declared model has none; relative (the
``viscous`` element ``damper`` between the mass and the base, on dD/dt) or absolute (the
``viscous`` element ``ground_damper`` between the mass and the ground: F = -c_a v on the
mass velocity).  Signature: the same equivalent damping at every amplitude and frequency."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import (DAMPER, GROUND_DAMPER, Candidate, Effect, Param,
                                                         element_value, with_element_value)


def c_param(key: str, ref, c_ref_n_s_per_m: float, keep=()) -> Param:
    """c (N s/mm in the report) of the viscous element ``ref``."""
    return Param(key, lambda s: element_value(s, ref.name, "c_n_s_per_m") * 1e-3,
                 lambda s, v: with_element_value(s, ref, "c_n_s_per_m", max(v, 0.0) * 1e3, keep), 0.0, 1e3,
                 step=0.02 * c_ref_n_s_per_m * 1e-3, scan=(0.0, 6.0 * c_ref_n_s_per_m * 1e-3))


class ViscousDamping(Effect):
    name = "viscous_damping"
    vocabulary = "project"
    velocity_dependent = True
    elements = {"relative": DAMPER, "absolute": GROUND_DAMPER}

    def dynamic_candidates(self, ctx):
        c_ref = ctx.c_ref_n_s_per_m
        c = c_param("c_n_s_per_mm", DAMPER, c_ref, ctx.keep)
        if ctx.damping_model in ("viscous", "viscous+coulomb"):
            rel = Candidate("c_n_s_per_mm", "refit", (c,), "declared viscous c re-estimated", element=DAMPER)
        else:
            rel = Candidate(self.name, "effect", (c,), "viscous damping the declared model lacks", element=DAMPER)
        absolute = Candidate(self.name, "effect", (c_param("c_abs_n_s_per_mm", GROUND_DAMPER, c_ref, ctx.keep),),
                             "viscous damping between the mass and the ground (air, a bearing): c_a v",
                             acts_on="absolute", element=GROUND_DAMPER)
        return [rel, absolute]

    def evidence(self, ctx):
        out = ev.regression(ctx, "c_n_s_per_mm" if ctx.acts_on == "relative" else f"{self.name} (absolute)")
        law = ctx.diagnostics.get("damping_law", {})
        if law and ctx.decision is not None and ctx.acts_on == "relative":
            out.append(f"the equivalent-damping error is the same at every amplitude and frequency (R^2 "
                       f"{law['viscous']['r2']:.2f})")
        return out + ev.simulation(ctx)
