"""``nonlinear_stiffness`` (added by the format's additions): the force law of a spring declared
linear departs from it: the ``polynomial_spring`` element ``nonlinear_stiffness`` (k = 0,
k2, k3) beside the declared ``linear_spring`` ``spring``, so F = k D + k2 D^2 + k3 D^3 (the
static test fits k2 and k3 on static_fit.StaticState's elements, the dynamic model k3).
Signature: a path-independent force residual, the same on the loading and unloading branches."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import (NONLINEAR, SPRING, Candidate, Effect, Param, element_value,
                                                         with_element_value)
from qzs_drake.analyses.calibration.model_forces import stack_of, static_deflection_m


def polynomial_param(key: str, parameter: str, scale: float, lower: float, upper: float, step: float, scan=(),
                     keep=()) -> Param:
    """A polynomial term of ``nonlinear_stiffness`` in report units (``scale``: SI per report unit)."""
    return Param(key, lambda s: element_value(s, NONLINEAR.name, parameter) / scale,
                 lambda s, v: with_element_value(s, NONLINEAR, parameter, v * scale, keep), lower, upper, step=step,
                 scan=scan)


class NonlinearStiffness(Effect):
    name = "nonlinear_stiffness"
    elements = {"relative": NONLINEAR}

    def dynamic_candidates(self, ctx):
        """The cubic term k3 of a spring declared linear, scaled by the static compression D0:
        k3 D0^2 within +-30 % of k on the scan (a hardening or softening spring)."""
        d = ctx.declared
        if ctx.has_stack or not ctx.include_geometry:
            return []
        D0 = static_deflection_m(d)
        k3_ref = element_value(d, SPRING.name, "stiffness_n_per_m") / max(D0, 1e-9) ** 2 * 1e-9
        return [Candidate(self.name, "effect", (
            polynomial_param("k3_n_per_mm3", "k3_n_per_m3", 1e9, -10.0 * k3_ref, 10.0 * k3_ref, 1e-3 * k3_ref,
                             (-0.3 * k3_ref, 0.3 * k3_ref), ctx.keep),),
            "a cubic term in the spring's force law: F = k D + k3 D^3", element=NONLINEAR)]

    def static_candidates(self, ctx):
        """k2 and k3 of the static state's spring law (its ``spring``, one polynomial_spring
        F = ((k3 D + k2) D + k) D: the static fit's own, whose terms the dynamic model keeps in
        ``nonlinear_stiffness`` beside its linear spring)."""
        if stack_of(ctx.state) is not None:
            return []
        span = max(ctx.d_max_m - ctx.d_min_m, 1e-9)
        s2 = ctx.force_scale_n / span ** 2 * 1e-6
        s3 = ctx.force_scale_n / span ** 3 * 1e-9

        def term(key, parameter, scale, step):
            return Param(key, lambda s: element_value(s, SPRING.name, parameter) / scale,
                         lambda s, v: s.with_element(s.element(SPRING.name).with_values(**{parameter: v * scale})),
                         -1e9, 1e9, step=step)

        return [Candidate(self.name, "effect", (term("k2_n_per_mm2", "k2_n_per_m2", 1e6, 1e-3 * s2),
                                                term("k3_n_per_mm3", "k3_n_per_m3", 1e9, 1e-3 * s3)),
                          "the spring's force law departs from the declared linear one: F = k D + k2 D^2 + k3 D^3",
                          element=NONLINEAR)]

    def evidence(self, ctx):
        return ["the force residual depends on the deflection alone, the same along the measured path"] + \
            ev.static_step(ctx, self.name)
