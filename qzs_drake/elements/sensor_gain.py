"""``sensor_gain``: a channel reads a constant factor of the truth, y = g u.

A calibration factor off by a few per cent, the wrong sensitivity typed into the
acquisition (measurement format, Additions).
"""

from __future__ import annotations

from qzs_drake.elements.base import Parameter, SensorTerm
from qzs_drake.elements.registry import register_sensor_term


@register_sensor_term
class SensorGain(SensorTerm):
    TYPE = "sensor_gain"
    DESCRIPTION = "the channel reads gain x the signal"
    CALIBRATION = "sensor_gain"
    PARAMETERS = (Parameter("gain", "-", "gain", 1.0, low=0.0, low_inclusive=False, high=100.0, default=1.0),)

    def is_identity(self):
        return self.values[0] == 1.0

    def frequency_factor(self, omega_rad_s):
        return complex(self.values[0])

    def apply(self, t_s, u):
        return self.values[0] * u
