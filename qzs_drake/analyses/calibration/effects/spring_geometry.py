"""The spring's declared geometry: the seed-tuned cone height h0 and modulus E of every disk of
the ``disk_stack`` element ``stack`` (refits ``cone_height_mm``, ``youngs_modulus_gpa``), one
disk's cone height (``spring_mismatch``), or the stiffness of the ``linear_spring`` element
``spring`` (refit ``k_n_per_mm``).  Static and dynamic: the parameters are numeric parameters
of the Drake force system, so a refit needs no new diagram."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import (SPRING, STACK, Candidate, Effect, Param, cone_height_candidate,
                                                         element_value, mismatch_candidate, modulus_candidate)
from qzs_drake.analyses.calibration.model_forces import stack_of


def _k_n_per_mm(s):
    return element_value(s, SPRING.name, "stiffness_n_per_m") * 1e-3


def _set_k(s, value_n_per_m):
    return s.with_element(s.element(SPRING.name).with_values(stiffness_n_per_m=value_n_per_m))


def linear_stiffness_candidate(declared_k_n_per_m: float, static: bool) -> Candidate:
    k = declared_k_n_per_m * 1e-3
    if static:  # the static state's spring law (a polynomial: any sign; a friction device's "spring" may be none)
        return Candidate("k_n_per_mm", "refit", (
            Param("k_n_per_mm", _k_n_per_mm, lambda s, v: _set_k(s, v * 1e3), -1e6, 1e6,
                  step=max(1e-3 * abs(k), 1e-9), scan=(0.0, 2.0 * k)),), "declared spring stiffness re-estimated",
            element=SPRING)
    return Candidate("k_n_per_mm", "refit", (
        Param("k_n_per_mm", _k_n_per_mm, lambda s, v: _set_k(s, max(v, 1e-6) * 1e3), 1e-6, 1e6, step=0.002 * k,
              scan=(0.7 * k, 1.3 * k)),), "declared spring stiffness re-estimated", element=SPRING)


class DeclaredStiffness(Effect):
    name = "declared_stiffness"
    kind = "refit"
    elements = {"disk stack": STACK, "linear spring": SPRING}  # whichever the rig declares

    def _candidates(self, declared, static):
        if stack_of(declared) is None:
            return [linear_stiffness_candidate(element_value(declared, SPRING.name, "stiffness_n_per_m"), static)]
        return [cone_height_candidate(declared), modulus_candidate(declared)]

    def dynamic_candidates(self, ctx):
        return self._candidates(ctx.declared, False) if ctx.include_geometry else []

    def static_candidates(self, ctx):
        return self._candidates(ctx.state, True)

    def evidence(self, ctx):
        return ev.stiffness(ctx) + ev.static_step(ctx, ctx.candidate_name) + ev.simulation(ctx)


class SpringMismatch(Effect):
    name = "spring_mismatch"
    elements = {"relative": STACK}

    def dynamic_candidates(self, ctx):
        d = ctx.declared
        return [mismatch_candidate(d)] if ctx.include_geometry and ctx.has_stack and len(stack_of(d).disks) > 1 \
            else []

    def static_candidates(self, ctx):
        s = ctx.state
        return [mismatch_candidate(s)] if stack_of(s) is not None and len(stack_of(s).disks) > 1 else []

    def report_parameters(self, params, model_after, model_declared):
        return {**params, "declared_cone_height_mm": stack_of(model_declared).disks[-1].cone_height_m * 1e3}

    def evidence(self, ctx):
        return ev.regression(ctx, self.name) + ev.stiffness(ctx) + ev.static_step(ctx, self.name) + ev.simulation(ctx)
