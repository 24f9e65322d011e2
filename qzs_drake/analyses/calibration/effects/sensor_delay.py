"""``sensor_delay``: a time skew between the channels (the mass channel late), applied to the
model's output (systems.sensor_delay.SensorDelay; in the harmonic domain for the equation
error).  Bounded to [0, 5] ms, and accepted only when the phase error it removes is
2 pi f tau, the same in every run (physics_checks.delay_signature)."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import Candidate, Effect, Param
from qzs_drake.analyses.calibration.physics_checks import DELAY_MAX_S


class SensorDelay(Effect):
    name = "sensor_delay"
    system = "SensorDelay (on the mass channel)"

    def dynamic_candidates(self, ctx):
        return [Candidate(self.name, "effect",
                          (Param("delay_ms", lambda s: s.delay_s * 1e3, lambda s, v: s.with_(delay_s=v * 1e-3),
                                 0.0, DELAY_MAX_S * 1e3, step=0.05, scan=(0.0, DELAY_MAX_S * 1e3)),),
                          f"time skew between the channels (mass channel late; physically bounded to "
                          f"[0, {DELAY_MAX_S * 1e3:g}] ms)", signature="delay")]

    def evidence(self, ctx):
        out = ev.regression(ctx, self.name)
        fit = ctx.diagnostics.get("phase", {}).get("fit")
        if fit and ctx.decision is not None:
            out.append(f"the declared model's first-harmonic phase error against frequency: {fit['delay_s'] * 1e3:.3g} "
                       f"ms per 2 pi f (R^2 {fit['r2']:.2f})")
        return out + ev.simulation(ctx)
