"""``nonlinear_stiffness`` (added by the format's additions): the force law of a spring declared
linear departs from it: polynomial terms F = k D + k2 D^2 + k3 D^3 (static test: in
static_fit.StaticState.elastic_force_n; the dynamic model: systems.linear_spring_plant.PolynomialSpringPlant).
Signature: a path-independent force residual, the same on the loading and unloading branches."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import Candidate, Effect, Param


class NonlinearStiffness(Effect):
    name = "nonlinear_stiffness"
    system = "PolynomialSpringPlant"

    def dynamic_candidates(self, ctx):
        """The cubic term k3 of a spring declared linear, scaled by the static compression D0:
        k3 D0^2 within +-30 % of k on the scan (a hardening or softening spring)."""
        d = ctx.declared
        if d.stack is not None or not ctx.include_geometry:
            return []
        D0 = d.static_deflection_m()
        k3_ref = d.linear_stiffness_n_per_m / max(D0, 1e-9) ** 2 * 1e-9
        return [Candidate(self.name, "effect", (
            Param("k3_n_per_mm3", lambda s: s.k3_n_per_m3 * 1e-9, lambda s, v: s.with_(k3_n_per_m3=v * 1e9),
                  -10.0 * k3_ref, 10.0 * k3_ref, step=1e-3 * k3_ref, scan=(-0.3 * k3_ref, 0.3 * k3_ref)),),
            "a cubic term in the spring's force law: F = k D + k3 D^3")]

    def static_candidates(self, ctx):
        if ctx.state.stack is not None:
            return []
        span = max(ctx.d_max_m - ctx.d_min_m, 1e-9)
        s2 = ctx.force_scale_n / span ** 2 * 1e-6
        s3 = ctx.force_scale_n / span ** 3 * 1e-9
        return [Candidate(self.name, "effect", (
            Param("k2_n_per_mm2", lambda s: s.k2_n_per_m2 * 1e-6, lambda s, v: s.with_(k2_n_per_m2=v * 1e6),
                  -1e9, 1e9, step=1e-3 * s2),
            Param("k3_n_per_mm3", lambda s: s.k3_n_per_m3 * 1e-9, lambda s, v: s.with_(k3_n_per_m3=v * 1e9),
                  -1e9, 1e9, step=1e-3 * s3)),
            "the spring's force law departs from the declared linear one: F = k D + k2 D^2 + k3 D^3")]

    def evidence(self, ctx):
        return ["the force residual depends on the deflection alone, the same along the measured path"] + \
            ev.static_step(ctx, self.name)
