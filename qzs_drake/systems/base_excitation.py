"""Base-excitation sources.  Every source has one output port ``"base_motion"``:

    [x_b (m), v_b (m/s), a_b (m/s^2)]  -- base position, velocity, acceleration, upward

and the three entries are exact derivatives of one another, so the plant sees a
consistent motion whatever it uses (seed 000's F_d needs v_b, the node needs x_b).

All are TemplateSystems (float and AutoDiffXd): ``Linearize`` works on diagrams that
contain them.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector_, LeafSystem_, NumericParameterIndex
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.params.loading import ParameterError, check_bounds


def _trig(T):
    """(sin, cos) for scalar type T: math for float (fast), numpy ufuncs for AutoDiffXd."""
    return (math.sin, math.cos) if T is float else (np.sin, np.cos)


@TemplateSystem.define("SineBaseExcitation_", T_list=(float, AutoDiffXd))
def SineBaseExcitation_(T):
    class Impl(LeafSystem_[T]):
        """Commanded sine x_b = A sin(2 pi f t + phi) (seed 000: x_base = 0.05 sin(2 pi f t) mm).

        Amplitude (m, zero-to-peak), frequency (Hz) and phase (rad) are numeric
        parameters of the context, so one diagram serves a whole stepped-sine sweep:
        ``source.set_sine(context, amplitude_m=..., frequency_hz=...)``.
        """

        def _construct(self, amplitude_m=0.0, frequency_hz=1.0, phase_rad=0.0, converter=None):
            LeafSystem_[T].__init__(self, converter)
            _check_sine(amplitude_m, frequency_hz, phase_rad)
            self._defaults = (float(amplitude_m), float(frequency_hz), float(phase_rad))
            self._param = self.DeclareNumericParameter(BasicVector_[T](np.array(self._defaults)))
            self._sin, self._cos = _trig(T)
            self.DeclareVectorOutputPort(
                "base_motion", 3, self._calc,
                prerequisites_of_calc={self.time_ticket(), self.numeric_parameter_ticket(NumericParameterIndex(self._param))})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._defaults, converter=converter)

        def set_sine(self, root_context, amplitude_m=None, frequency_hz=None, phase_rad=None):
            """Change amplitude (m, 0-pk), frequency (Hz) and/or phase (rad).

            ``root_context`` is the diagram's root context (or this system's own
            standalone context).  Unchanged values keep their current setting.
            """
            vec = self.GetMyMutableContextFromRoot(root_context).get_mutable_numeric_parameter(self._param)
            old = vec.CopyToVector()
            new = [float(old[0]) if amplitude_m is None else amplitude_m,
                   float(old[1]) if frequency_hz is None else frequency_hz,
                   float(old[2]) if phase_rad is None else phase_rad]
            _check_sine(*new)
            vec.SetAtIndex(0, new[0])
            vec.SetAtIndex(1, new[1])
            vec.SetAtIndex(2, new[2])

        def get_sine(self, root_context):
            """(amplitude_m, frequency_hz, phase_rad) currently set in the context."""
            vec = self.GetMyContextFromRoot(root_context).get_numeric_parameter(self._param)
            return tuple(float(v) if T is float else float(v.value()) for v in vec.CopyToVector())

        def DoCalcTimeDerivatives(self, context, derivatives):
            """No state.  Defined so that Drake finds a Python override and does not search for one at
            every derivative evaluation (measured: 3 us per evaluation saved)."""

        def _calc(self, context, output):
            p = context.get_numeric_parameter(self._param)  # GetAtIndex: no numpy copy (float speed)
            A, f, phi = p.GetAtIndex(0), p.GetAtIndex(1), p.GetAtIndex(2)
            w = 2.0 * math.pi * f
            arg = w * context.get_time() + phi
            s, c = self._sin(arg), self._cos(arg)
            output.SetAtIndex(0, A * s)
            output.SetAtIndex(1, A * w * c)
            output.SetAtIndex(2, -A * w * w * s)

    return Impl


def _check_sine(amplitude_m, frequency_hz, phase_rad):
    check_bounds(amplitude_m, "amplitude_m", low=0.0, low_inclusive=True)
    check_bounds(frequency_hz, "frequency_hz", low=0.0)
    check_bounds(phase_rad, "phase_rad")


SineBaseExcitation = SineBaseExcitation_[None]


@TemplateSystem.define("SweptSineBaseExcitation_", T_list=(float, AutoDiffXd))
def SweptSineBaseExcitation_(T):
    class Impl(LeafSystem_[T]):
        """Swept sine x_b = A sin(theta(t)), from f_start to f_end over ``duration_s``.

        ``law="linear"``: f(t) = f0 + (f1 - f0) t / T_s,
            theta = 2 pi (f0 t + (f1 - f0) t^2 / (2 T_s));
        ``law="log"`` (exponential): f(t) = f0 k^(t/T_s), k = f1/f0,
            theta = 2 pi f0 T_s (k^(t/T_s) - 1) / ln k.
        After ``duration_s`` the frequency stays at f_end with the phase continuous.
        Velocity and acceleration are the exact derivatives:
            v = A theta' cos theta,  a = A (theta'' cos theta - theta'^2 sin theta).
        """

        def _construct(self, amplitude_m, f_start_hz, f_end_hz, duration_s, law="linear",
                       converter=None):
            LeafSystem_[T].__init__(self, converter)
            check_bounds(amplitude_m, "amplitude_m", low=0.0, low_inclusive=True)
            check_bounds(f_start_hz, "f_start_hz", low=0.0)
            check_bounds(f_end_hz, "f_end_hz", low=0.0)
            check_bounds(duration_s, "duration_s", low=0.0)
            if law not in ("linear", "log"):
                raise ParameterError(f"law: must be 'linear' or 'log', got {law!r}")
            self._args = (float(amplitude_m), float(f_start_hz), float(f_end_hz), float(duration_s), law)
            self._sin, self._cos = _trig(T)
            self.DeclareVectorOutputPort("base_motion", 3, self._calc,
                                         prerequisites_of_calc={self.time_ticket()})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        def phase_and_rates(self, t):
            """(theta, theta', theta'') at time t (rad, rad/s, rad/s^2)."""
            A, f0, f1, Ts, law = self._args
            two_pi = 2.0 * math.pi
            t_end = Ts
            past = (t.value() if hasattr(t, "value") else t) > t_end
            tt = t_end if past else t
            if law == "linear" or f0 == f1:
                rate = (f1 - f0) / Ts
                theta = two_pi * (f0 * tt + 0.5 * rate * tt * tt)
                w = two_pi * (f0 + rate * tt)
                wdot = two_pi * rate
            else:
                k = f1 / f0
                lnk = math.log(k)
                grow = np.exp(lnk * tt / Ts) if T is not float else math.exp(lnk * tt / Ts)
                theta = two_pi * f0 * Ts * (grow - 1.0) / lnk
                w = two_pi * f0 * grow
                wdot = w * lnk / Ts
            if past:
                theta = theta + two_pi * f1 * (t - t_end)
                w, wdot = two_pi * f1, 0.0
            return theta, w, wdot

        def DoCalcTimeDerivatives(self, context, derivatives):
            """No state.  Defined so that Drake finds a Python override and does not search for one at
            every derivative evaluation (measured: 3 us per evaluation saved)."""

        def _calc(self, context, output):
            A = self._args[0]
            theta, w, wdot = self.phase_and_rates(context.get_time())
            s, c = self._sin(theta), self._cos(theta)
            output.SetFromVector(np.array([A * s, A * w * c, A * (wdot * c - w * w * s)]))

    return Impl


SweptSineBaseExcitation = SweptSineBaseExcitation_[None]


def integrate_measured_acceleration(time_s, acc_m_s2, drift_degree=2):
    """Sampled base acceleration -> drift-free, mutually consistent (x, v, a) samples.

    1. The mean is removed (accelerometers are AC-coupled).
    2. The acceleration is taken as piecewise linear between samples and integrated
       exactly: v is piecewise quadratic, x piecewise cubic (C^2).  So v = dx/dt and
       a = dv/dt hold exactly at every instant, not only at the samples.
    3. Drift (offset and noise integrated twice, unknown initial velocity): a
       polynomial of degree ``drift_degree`` (default 2: x0 + v0 t + a0 t^2 / 2) is fitted
       to x by least squares and subtracted from x, its derivatives from v and a
       (baseline correction).  Over many excitation periods a sinusoid is nearly
       orthogonal to the polynomial, so the motion itself is barely touched.

    Sensor noise integrated twice still wanders at very low frequency (a random walk
    that no low-order polynomial removes); a base-excited isolator transmits such slow
    motion 1:1, so it moves base and mass together and leaves the stack deflection and
    the mass acceleration unaffected.  A zero-phase high-pass was tried and rejected:
    its end transients on a record of a partial number of periods, integrated twice,
    are worse than the wander.

    Returns arrays (x_m, v_m_s, a_m_s2) at the sample times.
    """
    t = np.asarray(time_s, dtype=float)
    a = np.asarray(acc_m_s2, dtype=float)
    if t.ndim != 1 or a.shape != t.shape or t.size < 4:
        raise ParameterError(f"measured acceleration: need matching 1-D time and acceleration arrays of >= 4 samples, got {t.shape} and {a.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
        bad = int(np.flatnonzero(~(np.isfinite(t) & np.isfinite(a)))[0])
        raise ParameterError(f"measured acceleration: non-finite value at sample {bad}")
    h = np.diff(t)
    if np.any(h <= 0):
        raise ParameterError(f"measured acceleration: time not increasing at sample {int(np.flatnonzero(h <= 0)[0]) + 1}")
    dt = float(np.mean(h))
    if np.max(np.abs(h - dt)) > 1e-6 * dt + 1e-12:
        raise ParameterError(f"measured acceleration: time not uniform (step varies by {np.max(np.abs(h - dt)):.3g} s)")
    if drift_degree not in (0, 1, 2):
        raise ParameterError(f"drift_degree: must be 0, 1 or 2, got {drift_degree!r}")
    a = a - np.mean(a)
    v, x = _integrate_piecewise_linear(a, dt)
    tau = t - t[0]
    scaled = tau / max(tau[-1], dt)  # conditioning
    poly_scaled = np.polynomial.polynomial.polyfit(scaled, x, drift_degree)
    poly = [c / max(tau[-1], dt) ** k for k, c in enumerate(poly_scaled)]
    x = x - sum(c * tau ** k for k, c in enumerate(poly))
    v = v - sum(k * c * tau ** (k - 1) for k, c in enumerate(poly) if k >= 1)
    if drift_degree == 2:
        a = a - 2.0 * poly[2]
    return x, v, a


def _integrate_piecewise_linear(a, dt, v0=0.0, x0=0.0):
    """Exact integrals of the piecewise-linear interpolant of samples a (uniform step dt)."""
    v = np.empty_like(a)
    x = np.empty_like(a)
    v[0], x[0] = v0, x0
    dv = 0.5 * dt * (a[:-1] + a[1:])
    v[1:] = v0 + np.cumsum(dv)
    dx = dt * v[:-1] + dt * dt * (2.0 * a[:-1] + a[1:]) / 6.0
    x[1:] = x0 + np.cumsum(dx)
    return v, x


@TemplateSystem.define("MeasuredBaseAcceleration_", T_list=(float, AutoDiffXd))
def MeasuredBaseAcceleration_(T):
    class Impl(LeafSystem_[T]):
        """Playback of a measured base acceleration record as consistent base motion.

        The samples are turned into (x, v, a) by ``integrate_measured_acceleration``:
        mean removed, exact integration of the piecewise-linear acceleration, and a
        least-squares baseline correction (a quadratic in time fitted to x), so there is
        no drift.  Between samples the output is the
        exact piecewise cubic / quadratic / linear interpolant, so x, v and a are exact
        derivatives of each other at every time the integrator asks for.

        Time is the record's own time (``time_s[0]`` can be anything): start the
        simulation at ``time_s[0]``.  Outside the record the first/last segment's
        polynomial is extended (only meant for a step's worth of overshoot).
        """

        def _construct(self, time_s, base_acc_m_s2, drift_degree=2, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._time = np.asarray(time_s, dtype=float)
            self._raw = np.asarray(base_acc_m_s2, dtype=float)
            self._drift_degree = drift_degree
            x, v, a = integrate_measured_acceleration(self._time, self._raw, drift_degree)
            self._x, self._v, self._a = x.tolist(), v.tolist(), a.tolist()
            self._t0 = float(self._time[0])
            self._dt = float((self._time[-1] - self._time[0]) / (self._time.size - 1))
            self._n = self._time.size
            self.DeclareVectorOutputPort("base_motion", 3, self._calc,
                                         prerequisites_of_calc={self.time_ticket()})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._time, other._raw, other._drift_degree, converter=converter)

        @property
        def samples(self):
            """(time_s, x_m, v_m_s, a_m_s2) arrays used for playback."""
            return self._time, np.array(self._x), np.array(self._v), np.array(self._a)

        def DoCalcTimeDerivatives(self, context, derivatives):
            """No state.  Defined so that Drake finds a Python override and does not search for one at
            every derivative evaluation (measured: 3 us per evaluation saved)."""

        def _calc(self, context, output):
            t = context.get_time()
            tf = t.value() if T is not float else t
            i = int((tf - self._t0) / self._dt)
            i = 0 if i < 0 else (self._n - 2 if i > self._n - 2 else i)
            tau = t - (self._t0 + i * self._dt)
            a0, a1 = self._a[i], self._a[i + 1]
            slope = (a1 - a0) / self._dt
            acc = a0 + slope * tau
            vel = self._v[i] + a0 * tau + 0.5 * slope * tau * tau
            pos = self._x[i] + self._v[i] * tau + 0.5 * a0 * tau * tau + slope * tau * tau * tau / 6.0
            output.SetFromVector(np.array([pos, vel, acc]))

    return Impl


MeasuredBaseAcceleration = MeasuredBaseAcceleration_[None]
