"""``sensor_gain`` (added to the vocabulary by the format's additions): the mass channel reads a
constant factor off (a wrong sensitivity in the acquisition): the ``sensor_gain`` term of the
model's ``mass_accelerometer`` (elements.sensor_gain); the model's output is scaled
(simulation) and the measured mass signal divided by it (equation error).  Signature: an
amplitude error of the same ratio in every run, with no phase error."""

from __future__ import annotations

from qzs_drake.analyses.calibration.effects import _evidence as ev
from qzs_drake.analyses.calibration.effects.base import GAIN, Candidate, Effect, gain_param


class SensorGain(Effect):
    name = "sensor_gain"
    elements = {"relative": GAIN}

    def dynamic_candidates(self, ctx):
        return [Candidate(self.name, "effect", (gain_param(),),
                          "the mass channel reads a constant factor off (a wrong sensitivity in the acquisition)",
                          signature="gain", element=GAIN)]

    def evidence(self, ctx):
        return ev.regression(ctx, self.name) + ev.simulation(ctx)
