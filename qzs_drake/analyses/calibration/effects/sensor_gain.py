"""``sensor_gain`` (added to the vocabulary by the format's additions): the mass channel reads a
constant factor off (a wrong sensitivity in the acquisition): the model's output is scaled
(simulation) and the measured mass signal divided by it (equation error).  Signature: an
amplitude error of the same ratio in every run, with no phase error."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import Candidate, Effect, Param


class SensorGain(Effect):
    name = "sensor_gain"
    system = "a gain on the model's mass output"

    def dynamic_candidates(self, ctx):
        return [Candidate(self.name, "effect",
                          (Param("gain", lambda s: s.sensor_gain, lambda s, v: s.with_(sensor_gain=v), 0.5, 2.0,
                                 step=1e-3, scan=(0.8, 1.25)),),
                          "the mass channel reads a constant factor off (a wrong sensitivity in the acquisition)",
                          signature="gain")]

    def evidence(self, ctx):
        return ev.regression(ctx, self.name) + ev.simulation(ctx)
