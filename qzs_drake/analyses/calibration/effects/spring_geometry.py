"""The spring's declared geometry: the seed-tuned cone height h0 and modulus E of every disk
(refits ``cone_height_mm``, ``youngs_modulus_gpa``), one disk's cone height
(``spring_mismatch``), or a linear spring's k (refit ``k_n_per_mm``); in the plant
(DiskStackPlant / LinearSpringPlant).  Static and dynamic."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import (Candidate, Effect, Param, cone_height_candidate,
                                                         mismatch_candidate, modulus_candidate)


def linear_stiffness_candidate(declared_k_n_per_m: float, static: bool) -> Candidate:
    k = declared_k_n_per_m * 1e-3
    if static:  # the static state's own field; any sign (a friction device's "spring" may be none)
        return Candidate("k_n_per_mm", "refit", (
            Param("k_n_per_mm", lambda s: s.linear_stiffness_n_per_m * 1e-3,
                  lambda s, v: s.with_(linear_stiffness_n_per_m=v * 1e3), -1e6, 1e6, step=max(1e-3 * abs(k), 1e-9),
                  scan=(0.0, 2.0 * k)),), "declared spring stiffness re-estimated")
    return Candidate("k_n_per_mm", "refit", (
        Param("k_n_per_mm", lambda s: s.linear_stiffness_n_per_m * 1e-3,
              lambda s, v: s.with_(linear_stiffness_n_per_m=max(v, 1e-6) * 1e3), 1e-6, 1e6, step=0.002 * k,
              scan=(0.7 * k, 1.3 * k)),), "declared spring stiffness re-estimated")


class DeclaredStiffness(Effect):
    name = "declared_stiffness"
    kind = "refit"
    system = "DiskStackPlant / LinearSpringPlant"

    def _candidates(self, declared, static):
        if declared.stack is None:
            return [linear_stiffness_candidate(declared.linear_stiffness_n_per_m, static)]
        return [cone_height_candidate(declared), modulus_candidate(declared)]

    def dynamic_candidates(self, ctx):
        return self._candidates(ctx.declared, False) if ctx.include_geometry else []

    def static_candidates(self, ctx):
        return self._candidates(ctx.state, True)

    def evidence(self, ctx):
        return ev.stiffness(ctx) + ev.static_step(ctx, ctx.candidate_name) + ev.simulation(ctx)


class SpringMismatch(Effect):
    name = "spring_mismatch"
    system = "DiskStackPlant"

    def dynamic_candidates(self, ctx):
        d = ctx.declared
        return [mismatch_candidate(d)] if ctx.include_geometry and d.stack is not None and len(d.stack.disks) > 1 \
            else []

    def static_candidates(self, ctx):
        s = ctx.state
        return [mismatch_candidate(s)] if s.stack is not None and len(s.stack.disks) > 1 else []

    def report_parameters(self, params, spec_after, spec_declared):
        return {**params, "declared_cone_height_mm": spec_declared.stack.disks[-1].cone_height_m * 1e3}

    def evidence(self, ctx):
        return ev.regression(ctx, self.name) + ev.stiffness(ctx) + ev.static_step(ctx, self.name) + ev.simulation(ctx)
