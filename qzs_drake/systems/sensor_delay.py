"""A pure time delay of a signal, as a sensor channel adds it: y(t) = u(t - delay).

The measurement-format vocabulary's ``sensor_delay``: a time skew between the two channels
of a rig (anti-aliasing filters, separate acquisition cards, cable runs).  Placed on the
model's mass-acceleration output it makes the model's "measured" mass channel lag the base
channel by ``delay_s``.

Realisation.  The input is sampled every ``sample_period_s`` into a ring buffer (discrete
state); the output, at any time t, is the piecewise-linear interpolant of the stored
samples and the current input, evaluated at t - delay_s.  So it has direct feedthrough
(for delays shorter than a sample it interpolates towards the present input), is exact
for signals linear between samples and second-order accurate otherwise.  Before the
buffer holds enough history the oldest sample is held.

Calibration does not log a diagram at every sample (that would force a step per sample);
it evaluates the same relation, y(t_k) = u(t_k - delay_s), on the dense state trajectory
(qzs_drake.analyses.calibration.model).  A test checks that both agree.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector_, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.params.loading import check_bounds


@TemplateSystem.define("SensorDelay_", T_list=(float, AutoDiffXd))
def SensorDelay_(T):
    class Impl(LeafSystem_[T]):
        """y(t) = u(t - delay_s) for a vector signal of ``size``; delay_s >= 0 (s)."""

        def _construct(self, delay_s, sample_period_s, size=1, converter=None):
            LeafSystem_[T].__init__(self, converter)
            check_bounds(delay_s, "delay_s", low=0.0, low_inclusive=True, high=10.0)
            check_bounds(sample_period_s, "sample_period_s", low=0.0)
            self.delay_s = float(delay_s)
            self.sample_period_s = float(sample_period_s)
            self.size = int(size)
            self._depth = int(math.ceil(self.delay_s / self.sample_period_s)) + 2
            # state: [t_last, filled, buffer (depth x size, newest first)]
            n = 2 + self._depth * self.size
            self._state = self.DeclareDiscreteState(BasicVector_[T](np.zeros(n)))
            self._input = self.DeclareVectorInputPort("u", self.size)
            self.DeclareVectorOutputPort("y", self.size, self._calc_output,
                                         prerequisites_of_calc={self.time_ticket(), self._input.ticket(),
                                                                self.xd_ticket()})
            self.DeclarePeriodicDiscreteUpdateEvent(self.sample_period_s, 0.0, self._update)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.delay_s, other.sample_period_s, other.size, converter=converter)

        def _update(self, context, discrete_state):
            old = context.get_discrete_state(self._state).CopyToVector()
            u = self._input.Eval(context)
            new = np.array(old, copy=True)
            new[0] = context.get_time()
            buf = new[2:].reshape(self._depth, self.size)
            if _value(old[1]) == 0.0:
                buf[:] = u  # first sample: fill the history with it
                new[1] = 1.0
            else:
                buf[1:] = old[2:].reshape(self._depth, self.size)[:-1]
                buf[0] = u
            new[2:] = buf.reshape(-1)
            discrete_state.get_mutable_vector(self._state).SetFromVector(new)

        def _calc_output(self, context, output):
            state = context.get_discrete_state(self._state).CopyToVector()
            u = self._input.Eval(context)
            t = context.get_time()
            if _value(state[1]) == 0.0:
                output.SetFromVector(u)
                return
            buf = state[2:].reshape(self._depth, self.size)
            t_last = state[0]
            q = t - self.delay_s
            if _value(q) >= _value(t_last):
                span = t - t_last
                if _value(span) <= 0.0:
                    output.SetFromVector(u)
                    return
                alpha = (q - t_last) / span
                output.SetFromVector(buf[0] + alpha * (u - buf[0]))
                return
            j = (t_last - q) / self.sample_period_s
            i = int(math.floor(_value(j)))
            if i >= self._depth - 1:
                output.SetFromVector(buf[-1])
                return
            frac = j - i
            output.SetFromVector(buf[i] + frac * (buf[i + 1] - buf[i]))

    return Impl


def _value(x) -> float:
    return float(x.value()) if hasattr(x, "value") else float(x)


SensorDelay = SensorDelay_[None]
