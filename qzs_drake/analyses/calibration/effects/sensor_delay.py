"""``sensor_delay``: a time skew between the channels (the mass channel late): the
``sensor_delay`` term of the model's ``mass_accelerometer`` (elements.sensor_delay), applied
to the model's output (simulation: its output at t - delay; in the harmonic domain for the
equation error).  Bounded to [0, 5] ms, and accepted only when the phase error it removes
is 2 pi f tau, the same in every run (physics_checks.delay_signature)."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import DELAY, Candidate, Effect, delay_param
from qzs_drake.analyses.calibration.physics_checks import DELAY_MAX_S


class SensorDelay(Effect):
    name = "sensor_delay"
    elements = {"relative": DELAY}

    def dynamic_candidates(self, ctx):
        return [Candidate(self.name, "effect", (delay_param(DELAY_MAX_S),),
                          f"time skew between the channels (mass channel late; physically bounded to "
                          f"[0, {DELAY_MAX_S * 1e3:g}] ms)", signature="delay", element=DELAY)]

    def evidence(self, ctx):
        out = ev.regression(ctx, self.name)
        fit = ctx.diagnostics.get("phase", {}).get("fit")
        if fit and ctx.decision is not None:
            out.append(f"the declared model's first-harmonic phase error against frequency: {fit['delay_s'] * 1e3:.3g} "
                       f"ms per 2 pi f (R^2 {fit['r2']:.2f})")
        return out + ev.simulation(ctx)
