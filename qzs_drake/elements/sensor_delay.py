"""``sensor_delay``: a channel reads the signal late, y(t) = u(t - tau).

Anti-alias filters, a skew between two acquisition cards (measurement format, Additions).
On a harmonic its factor is exp(-i omega tau): the amplitude is unchanged, the phase lags.
"""

from __future__ import annotations

import cmath

from qzs_drake.elements.base import Parameter, SensorTerm
from qzs_drake.elements.registry import register_sensor_term


@register_sensor_term
class SensorDelay(SensorTerm):
    TYPE = "sensor_delay"
    DESCRIPTION = "the channel reads the signal delay_s late"
    CALIBRATION = "sensor_delay"
    PARAMETERS = (Parameter("delay_s", "s", "delay_ms", 1e-3, low=0.0, high=1.0, default=0.0),)

    def is_identity(self):
        return self.values[0] == 0.0

    def frequency_factor(self, omega_rad_s):
        return cmath.exp(-1j * omega_rad_s * self.values[0])
