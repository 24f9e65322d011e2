"""Stepped-sine sweeps of any Drake model, up and down, each frequency starting from the
previous frequency's final state (so the jumps of a nonlinear response curve show).

Model-agnostic: a model takes part through the :class:`HarmonicRig` protocol (set the
excitation, advance, sample the input and output signals).  :class:`DrakeHarmonicRig`
implements it for any Drake diagram from a simulator (one diagram, one context, reused
for every frequency), a function that sets the excitation frequency and amplitude in
the context, and the two output ports (with an index) whose values are the input and
output signals.  Any rig model's rig (a sine displacement of its excitation node, its
transmissibility sensors out) is ``qzs_drake.analyses.rig_harmonic.harmonic_rig``; the
quarter car builds its own.

Per frequency f (period T = 1/f):

1. the excitation is switched to f with phase zero at the current time t0, so every
   segment starts at the same point of its cycle and lasts a whole number of periods;
2. settle: the simulator advances ``settle_periods`` periods without sampling (the
   integrator takes its own steps);
3. record ``record_periods`` periods, sampled through the context at
   ``samples_per_period`` uniform times per period (no loggers: only the record's
   samples shorten the integrator's steps);
4. steady-state check (:func:`qzs_drake.analyses.harmonics.steady_state`, stated
   tolerance, every period compared with the record's last): if fewer than
   ``SweepSettings.steady_periods_needed`` periods at the record's end are steady,
   settle twice as long again and record anew, until ``max_periods`` periods have been
   spent at this frequency; otherwise only the steady part is analysed;
5. analyse: transmissibility in dB three ways, output/input first-harmonic phase, the
   response's spectral components, periodicity at the forcing period.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field, replace
from typing import Callable, Protocol, Sequence

import numpy as np

from qzs_drake.analyses.harmonics import (ComponentAnalysis, SteadyState, Transmissibility,
                                          first_harmonic, identify_components, steady_state,
                                          transmissibility_db)
from qzs_drake.diagrams.simulation import advance_to, guarded
from qzs_drake.analyses.sweep_rows import amplitude_fields, first_harmonic_keys, sweep_rows_dataframe
from qzs_drake.errors import ComputationError
from qzs_drake.plotting.figures import pyplot_axes
from qzs_drake.plotting.frequency_response import plot_sweep

DIRECTIONS = ("up", "down", "both")
_log = logging.getLogger(__name__)


class HarmonicRig(Protocol):
    """What a stepped-sine sweep needs from a model: excite, advance, sample.

    Signals are the rig's *input* (the excitation as measured, e.g. base acceleration)
    and *output* (the response, same unit); their ratio is the transmissibility.
    ``DrakeHarmonicRig`` implements this for any Drake diagram; anything else (a scipy
    model, a test double) can too.  Optional attribute ``phase_delay_s`` (s): the output
    channel's delay beyond the input's, taken off the first-harmonic phase (-360 f tau deg).
    """

    input_name: str
    output_name: str

    def initialize(self) -> None:
        """Put the model at its operating point (e.g. static equilibrium), ready to run."""

    def time_s(self) -> float:
        """Current simulation time (s)."""

    def set_excitation(self, frequency_hz: float, amplitude: float, phase_zero_time_s: float) -> None:
        """From now on excite at ``frequency_hz`` with ``amplitude`` (the rig's unit),
        phase zero (the start of a cycle) at ``phase_zero_time_s``."""

    def advance_to(self, t_s: float) -> None:
        """Simulate up to ``t_s`` without sampling."""

    def sample(self, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Simulate through ``times_s`` (increasing, the first one the current time) and
        return (input, output) sampled at those times; ends at ``times_s[-1]``."""


@dataclass
class DrakeHarmonicRig:
    """A :class:`HarmonicRig` over one Drake Simulator (one diagram, one context, reused).

    ``set_excitation(root_context, frequency_hz, amplitude, phase_zero_time_s)`` changes
    the source's parameters in the context.  ``input_port`` / ``output_port``: output
    ports of any system in the diagram (or of the diagram itself); element
    ``input_index`` / ``output_index`` of their value is the signal.  Samples are read
    through the context (``AdvanceTo`` each sample time, then ``Eval``): no loggers, so
    only the samples themselves shorten the integrator's steps.  ``initialize(root_context)``
    sets the operating point (None: leave the context as it is).  The signal names label
    reports; the signal unit names the result table's columns; the amplitude unit labels
    error messages.  ``input_gain`` / ``output_gain`` multiply the samples (a sensor's gain);
    ``phase_delay_s`` is the output's delay beyond the input's (s), taken off the
    first-harmonic phase of every point (``qzs_drake.analyses.rig_harmonic``).
    """

    simulator: object
    set_excitation_in_context: Callable
    input_port: object
    output_port: object
    input_index: int = 0
    output_index: int = 0
    initialize_context: Callable | None = None
    input_name: str = "input"
    output_name: str = "output"
    signal_unit: str = ""  # of the input and output signals (the sweep table's column units)
    amplitude_unit: str = ""
    description: str = ""
    parts: object = None  # whatever the builder wants to hand back (e.g. the RigDiagram)
    # extra signals sampled with every record, {name: (port, index or None for the whole vector)},
    # and a function of their samples {name: array} returning warnings (text) when the record
    # left the model's valid range; both optional
    monitored_ports: dict = field(default_factory=dict)
    range_check: Callable | None = None
    # the sensors' terms: a constant factor on the input / output samples (sensor_gain), and the
    # output's delay minus the input's (s, sensor_delay), applied on the first-harmonic phase
    # (a delay changes neither amplitudes, peak-to-peak nor RMS of a steady periodic response)
    input_gain: float = 1.0
    output_gain: float = 1.0
    phase_delay_s: float = 0.0
    _contexts: tuple = field(default=None, init=False, repr=False)
    _monitored: dict = field(default_factory=dict, init=False, repr=False)

    @property
    def context(self):
        return self.simulator.get_mutable_context()

    def initialize(self) -> None:
        self._contexts = None  # the simulator's context may have been replaced
        if self.initialize_context is not None:
            self.initialize_context(self.context)
        self.simulator.Initialize()

    def time_s(self) -> float:
        return float(self.context.get_time())

    def set_excitation(self, frequency_hz, amplitude, phase_zero_time_s) -> None:
        self.set_excitation_in_context(self.context, frequency_hz, amplitude, phase_zero_time_s)

    def advance_to(self, t_s) -> None:
        advance_to(self.simulator, t_s, self.description or "sweep simulation")

    def _port_context(self, port):
        root = self.context
        if port.get_system() is self.simulator.get_system():
            return root
        return port.get_system().GetMyContextFromRoot(root)

    def _port_contexts(self):
        if self._contexts is None:
            self._contexts = tuple(self._port_context(port) for port in (self.input_port, self.output_port))
            self._monitored_contexts = {name: self._port_context(port)
                                        for name, (port, _) in self.monitored_ports.items()}
        return self._contexts

    def sample(self, times_s):
        (cin, cout), sim = self._port_contexts(), self.simulator
        pin, pout, iin, iout = self.input_port, self.output_port, self.input_index, self.output_index
        u = np.empty(len(times_s))
        y = np.empty(len(times_s))
        extra = {name: [] for name in self.monitored_ports}
        monitored = [(extra[name], port, index, self._monitored_contexts[name])
                     for name, (port, index) in self.monitored_ports.items()]
        with guarded(sim, self.description or "sweep simulation", float(times_s[-1])):
            for k, t in enumerate(times_s):
                sim.AdvanceTo(t)
                u[k] = pin.Eval(cin)[iin]
                y[k] = pout.Eval(cout)[iout]
                for values, port, index, ctx in monitored:
                    value = port.Eval(ctx)
                    values.append(value[index] if index is not None else value)
        self._monitored = {name: np.array(v, dtype=float) for name, v in extra.items()}
        if self.input_gain != 1.0:
            u *= self.input_gain
        if self.output_gain != 1.0:
            y *= self.output_gain
        return u, y

    def record_warnings(self) -> list:
        """Warnings about the last record (``range_check`` of the monitored signals)."""
        if self.range_check is None or not self._monitored:
            return []
        return list(self.range_check(self._monitored))


@dataclass(frozen=True)
class SweepSettings:
    """How long to settle and record, how densely to sample, how strictly to judge.

    Parameters
    ----------
    settle_periods : int
        Forcing periods simulated before the first record at each frequency (>= 0).
    record_periods : int
        Periods per record (>= 2); while the record is not steady the settling doubles.
    samples_per_period : int
        Uniform samples per forcing period (>= 8).
    max_periods : int
        Most periods at one frequency, settling and recording together.
    steady_tolerance : float
        Relative waveform change between periods that counts as steady, in (0, 1).
    component_threshold : float
        Smallest spectral line reported, relative to the largest, in (0, 1).
    peak_upsample : int
        Band-limited upsampling for the peak-to-peak ratio (>= 1).
    min_steady_periods : int, optional
        Steady periods needed to stop (default: two thirds of ``record_periods``, >= 2).

    Raises
    ------
    ValueError
        A value out of its range, naming the field.

    Examples
    --------
    >>> SweepSettings(settle_periods=2, record_periods=3).steady_periods_needed
    2
    >>> SweepSettings(record_periods=1)
    Traceback (most recent call last):
    ...
    ValueError: record_periods: must be an integer >= 2, got 1
    """

    settle_periods: int = 8
    record_periods: int = 12
    samples_per_period: int = 16
    max_periods: int = 400  # at one frequency, settling and recording together
    steady_tolerance: float = 1e-3  # relative waveform change (harmonics.steady_state)
    component_threshold: float = 1e-3  # relative to the largest line (identify_components)
    peak_upsample: int = 8  # peak-to-peak from the band-limited interpolation of the record
    # a record whose last min_steady_periods (or more) are steady is analysed over those;
    # None: two thirds of record_periods (at least 2)
    min_steady_periods: int | None = None

    @property
    def steady_periods_needed(self) -> int:
        if self.min_steady_periods is not None:
            return int(self.min_steady_periods)
        return max(2, math.ceil(2 * self.record_periods / 3))

    def __post_init__(self):
        for name, low in (("settle_periods", 0), ("record_periods", 2), ("samples_per_period", 8),
                          ("max_periods", 2), ("peak_upsample", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise ValueError(f"{name}: must be an integer >= {low}, got {v!r}")
        if self.max_periods < self.settle_periods + self.record_periods:
            raise ValueError(f"max_periods ({self.max_periods}) must be at least settle_periods + "
                             f"record_periods ({self.settle_periods + self.record_periods})")
        m = self.min_steady_periods
        if m is not None and (isinstance(m, bool) or not isinstance(m, (int, np.integer))
                              or not 2 <= m <= self.record_periods):
            raise ValueError(f"min_steady_periods: must be an integer in 2..record_periods "
                             f"({self.record_periods}), got {m!r}")
        for name in ("steady_tolerance", "component_threshold"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0.0 < v < 1.0):
                raise ValueError(f"{name}: must be in (0, 1), got {v!r}")


@dataclass(frozen=True)
class SweepPoint:
    """One frequency of a sweep."""

    frequency_hz: float
    direction: str  # "up" or "down"
    amplitude: float  # excitation amplitude, the rig's unit
    transmissibility: Transmissibility
    steady: SteadyState  # of the output over the analysed record
    components: ComponentAnalysis | None  # of the output
    periods_simulated: int  # settling and recording at this frequency
    input_first_harmonic: float  # amplitude, signal unit
    output_first_harmonic: float
    record: tuple | None = None  # (t_s, input, output) arrays when kept
    warnings: tuple = ()  # the record left the model's valid range (text, one per finding)

    @property
    def periodic_at_forcing_period(self) -> bool:
        """Steady at the forcing period (time domain) with no sub-harmonic or other line."""
        lines_ok = self.components is None or self.components.periodic_at_forcing_period
        return self.steady.periodic_at_forcing_period and lines_ok

    def as_dict(self, amplitude_unit: str = "", signal_unit: str = "") -> dict:
        """The JSON row (``qzs-sweep/2``; the same names as the DataFrame's columns): the amplitude as
        ``amplitude_mm`` / ``amplitude_mm_pk_pk`` when ``amplitude_unit`` is metres (``"m ..."``, the
        rig's ``amplitude_unit``; else ``amplitude`` in that unit), the first harmonics as
        ``input_first_harmonic_<unit>`` / ``output_first_harmonic_<unit>`` (``signal_unit``: ``m/s^2``
        gives ``_m_s2``; none if unknown)."""
        input_key, output_key = first_harmonic_keys(signal_unit)
        return {
            "frequency_hz": self.frequency_hz,
            "direction": self.direction,
            "transmissibility_db": self.transmissibility.as_dict(),
            "phase_deg": self.transmissibility.phase_deg,
            "periodic_at_forcing_period": self.periodic_at_forcing_period,
            "steady": self.steady.steady,
            "period_multiple": self.steady.period_multiple,
            "steady_tolerance": self.steady.tolerance,
            "periods_simulated": self.periods_simulated,
            "periods_analysed": self.transmissibility.periods,
            **amplitude_fields(self.amplitude, amplitude_unit),
            input_key: self.input_first_harmonic,
            output_key: self.output_first_harmonic,
            "components": [] if self.components is None else [c.as_dict() for c in self.components.components],
            "warnings": list(self.warnings),
        }


@dataclass(frozen=True)
class SweepResult:
    points: tuple  # SweepPoint, in the order simulated
    settings: SweepSettings
    wall_time_s: float
    simulated_time_s: float
    complete: bool = True  # False: the sweep stopped early (interrupted or failed); points are the finished ones
    amplitude_unit: str = ""  # the rig's (``HarmonicRig.amplitude_unit``), e.g. "m (0-pk base displacement)"
    signal_unit: str = ""  # of the input and output signals, e.g. "m/s^2"

    def direction(self, direction: str) -> list:
        return [p for p in self.points if p.direction == direction]

    def as_dicts(self) -> list:
        """The JSON rows (``SweepPoint.as_dict`` in the rig's units), in the order simulated."""
        return [p.as_dict(self.amplitude_unit, self.signal_unit) for p in self.points]

    def to_dataframe(self):
        """One row per frequency and direction, units in the column names, the names of the JSON rows
        (:func:`qzs_drake.analyses.sweep_rows.sweep_rows_dataframe`: ``frequency_hz``, ``direction``,
        ``transmissibility_db`` ..., ``warnings``); the values are those of :meth:`as_dicts`.

        Returns
        -------
        pandas.DataFrame
        """
        return sweep_rows_dataframe(self.as_dicts(), self.amplitude_unit, self.signal_unit)

    def plot(self, ax=None):
        """Transmissibility (dB) against frequency, three definitions, up solid and down dashed
        (:func:`qzs_drake.plotting.frequency_response.plot_sweep`); draws on ``ax`` (pyplot's current
        Axes if None, as pandas does: it shows in Jupyter) and returns it."""
        return plot_sweep({"rows": self.as_dicts(), "complete": self.complete}, ax=pyplot_axes() if ax is None else ax)


def check_frequencies(frequencies_hz: Sequence[float], name: str = "frequencies_hz") -> list[float]:
    """A non-empty list of finite frequencies > 0 (Hz); the error names ``name`` and the entry.

    Parameters
    ----------
    frequencies_hz : sequence of float
        Frequencies, Hz.
    name : str
        What the error message calls them (a flag, a key).

    Returns
    -------
    list of float
        The frequencies, in the order given.

    Raises
    ------
    ValueError
        Not a sequence of numbers, empty, or an entry that is not finite and > 0.

    Examples
    --------
    >>> check_frequencies([4, 5.5])
    [4.0, 5.5]
    >>> check_frequencies([4.0, -1.0], "--freqs-hz")
    Traceback (most recent call last):
    ...
    ValueError: --freqs-hz[1]: every frequency must be finite and > 0 Hz, got -1.0
    """
    try:
        values = [float(f) for f in frequencies_hz]
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a sequence of frequencies in Hz, got {frequencies_hz!r}") from None
    if not values:
        raise ValueError(f"{name}: give at least one frequency")
    for i, f in enumerate(values):
        if not math.isfinite(f) or f <= 0.0:
            raise ValueError(f"{name}[{i}]: every frequency must be finite and > 0 Hz, got {f!r}")
    return values


def stepped_sine_sweep(rig: HarmonicRig, frequencies_hz: Sequence[float], amplitude,
                       direction: str = "up", settings: SweepSettings | None = None,
                       progress: Callable | None = None, keep_records: bool = False,
                       analyse_components: bool = True) -> SweepResult:
    """Stepped-sine sweep of ``rig`` (see the module docstring for the procedure).

    ``frequencies_hz``: the frequencies (Hz, each > 0); "up" runs them ascending, "down"
    descending, "both" up then down, the down sweep starting from the up sweep's final
    state.  ``amplitude``: excitation amplitude in the rig's unit, or a function of
    frequency (Hz) giving it (e.g. a constant-acceleration sweep).  The rig is
    initialised (``rig.initialize``) once, before the first frequency; every later
    frequency starts from the state the previous one ended in.  ``progress(done,
    total, point)`` is called after each frequency; each point is also logged (DEBUG) on the
    ``qzs_drake.analyses.stepped_sine`` logger.

    If the sweep stops early (Ctrl-C, or a :class:`~qzs_drake.errors.ComputationError` at one
    frequency), the exception carries the finished frequencies as ``exc.partial_result``
    (a ``SweepResult`` with ``complete=False``), so a caller can keep them.

    Parameters
    ----------
    rig : HarmonicRig
        The model: :func:`qzs_drake.analyses.rig_harmonic.harmonic_rig`,
        :func:`qzs_drake.analyses.quarter_car_rig.quarter_car_rig`, any
        :class:`DrakeHarmonicRig`, or anything with the :class:`HarmonicRig` methods.
    frequencies_hz : sequence of float
        Excitation frequencies, Hz (each finite and > 0).
    amplitude : float or callable
        Excitation amplitude in the rig's unit (``rig.amplitude_unit``), or
        ``amplitude(frequency_hz)``.
    direction : {"up", "down", "both"}
    settings : SweepSettings, optional
        Settling, recording, sampling and the steady-state test (default ``SweepSettings()``).
    progress : callable, optional
        ``progress(done, total, point)`` after each frequency.
    keep_records : bool
        Keep each point's analysed record ``(t_s, input, output)``.
    analyse_components : bool
        Look for sub-harmonics and other lines in each record (``SweepPoint.components``).

    Returns
    -------
    SweepResult
        ``points`` in the order simulated; ``as_dicts()`` gives the rows of
        ``python -m qzs_drake.sweep --json``.

    Raises
    ------
    ValueError
        Bad frequencies, direction or amplitude (before anything runs).
    qzs_drake.errors.ComputationError
        A simulation failed or diverged (with ``partial_result``).

    Examples
    --------
    A rig that returns the exact steady state of a base-excited linear oscillator
    (m 1 kg, c 2 N s/m, k 1000 N/m) answers with the closed-form transmissibility:

    >>> import numpy as np
    >>> class LinearRig:
    ...     input_name, output_name = "base_acc_m_s2", "mass_acc_m_s2"
    ...     def initialize(self): self.t = 0.0
    ...     def time_s(self): return self.t
    ...     def set_excitation(self, f, amplitude, t0): self.w, self.a, self.t0 = 2 * np.pi * f, amplitude, t0
    ...     def advance_to(self, t): self.t = t
    ...     def sample(self, times):
    ...         h = (1000 + 2j * self.w) / (1000 - self.w ** 2 + 2j * self.w)
    ...         u = self.a * np.exp(1j * self.w * (np.asarray(times) - self.t0))
    ...         self.t = float(times[-1])
    ...         return u.imag, (h * u).imag
    >>> result = stepped_sine_sweep(LinearRig(), [2.0, 5.0, 8.0], 1.0,
    ...                             settings=SweepSettings(settle_periods=0, record_periods=3))
    >>> w = 2 * np.pi * np.array([2.0, 5.0, 8.0])
    >>> closed_db = 20 * np.log10(abs((1000 + 2j * w) / (1000 - w ** 2 + 2j * w)))
    >>> got_db = [p.transmissibility.first_harmonic_db for p in result.points]
    >>> bool(np.allclose(got_db, closed_db, atol=1e-9)), result.points[1].periodic_at_forcing_period
    (True, True)
    """
    freqs = sorted(check_frequencies(frequencies_hz))
    if direction not in DIRECTIONS:
        raise ValueError(f"direction: must be one of {DIRECTIONS}, got {direction!r}")
    settings = settings or SweepSettings()
    amplitude_of = amplitude if callable(amplitude) else (lambda f, a=amplitude: a)
    plan = ([("up", f) for f in freqs] if direction in ("up", "both") else []) + \
           ([("down", f) for f in reversed(freqs)] if direction in ("down", "both") else [])
    amplitudes = {}
    for f in freqs:  # all checked before anything runs
        amp = amplitude_of(f)
        if isinstance(amp, bool) or not isinstance(amp, (int, float, np.floating)) or not math.isfinite(amp) \
                or amp <= 0.0:
            raise ValueError(f"amplitude: must be a finite number > 0 at {f:g} Hz, got {amp!r}")
        amplitudes[f] = float(amp)
    units = {"amplitude_unit": str(getattr(rig, "amplitude_unit", "") or ""),
             "signal_unit": str(getattr(rig, "signal_unit", "") or "")}
    rig.initialize()
    t_begin = rig.time_s()
    wall0 = time.perf_counter()
    points = []
    try:
        for done, (way, f) in enumerate(plan, start=1):
            try:
                point = _one_frequency(rig, f, amplitudes[f], way, settings, keep_records, analyse_components)
            except ComputationError as exc:
                unit = getattr(rig, "amplitude_unit", "")
                raise ComputationError(f"{way} sweep at {f:g} Hz (amplitude {amplitudes[f]:g}"
                                       f"{' ' + unit if unit else ''}): {exc}") from None
            points.append(point)
            _log.debug("%s %.6g Hz: T1 %+.3f dB, %d periods%s", way, f, point.transmissibility.first_harmonic_db,
                       point.periods_simulated, "" if point.periodic_at_forcing_period else ", not periodic at f")
            if progress is not None:
                progress(done, len(plan), point)
    except (KeyboardInterrupt, ComputationError) as exc:
        exc.partial_result = SweepResult(tuple(points), settings, time.perf_counter() - wall0,
                                         rig.time_s() - t_begin, complete=False, **units)
        raise
    return SweepResult(tuple(points), settings, time.perf_counter() - wall0, rig.time_s() - t_begin, **units)


def _one_frequency(rig, f, amp, way, s: SweepSettings, keep_records, analyse_components) -> SweepPoint:
    period = 1.0 / f
    t0 = rig.time_s()
    rig.set_excitation(f, amp, t0)
    spent = 0  # whole periods since t0; the segment always ends on a period boundary
    settle = s.settle_periods
    while True:
        spent += settle
        rig.advance_to(t0 + spent * period)
        t, u, y = _record(rig, t0 + spent * period, period, s.record_periods, s.samples_per_period)
        spent += s.record_periods
        ss = steady_state(t, y, f, tolerance=s.steady_tolerance)
        settle = max(2 * settle, s.record_periods)  # back off: settle longer next time
        steady_part = s.record_periods - ss.settled_period if ss.steady else 0
        if steady_part >= s.steady_periods_needed:
            # analyse the steady part only, a whole number of response periods long
            keep = (steady_part - steady_part % ss.period_multiple) * s.samples_per_period
            t, u, y = t[-keep:], u[-keep:], y[-keep:]
            break
        if spent + settle + s.record_periods > s.max_periods:
            break
    warnings = tuple(rig.record_warnings()) if hasattr(rig, "record_warnings") else ()
    tr = transmissibility_db(t, u, y, f, peak_upsample=s.peak_upsample)
    delay = float(getattr(rig, "phase_delay_s", 0.0) or 0.0)
    if delay:  # the output reads tau late: its first harmonic lags by 360 f tau degrees
        phase = tr.phase_deg - 360.0 * f * delay
        tr = replace(tr, phase_deg=phase - 360.0 * math.ceil((phase - 180.0) / 360.0))
    comps = identify_components(t, y, f, relative_threshold=s.component_threshold) if analyse_components else None
    return SweepPoint(
        frequency_hz=f, direction=way, amplitude=amp, transmissibility=tr, steady=ss,
        components=comps, periods_simulated=spent,
        input_first_harmonic=first_harmonic(t, u, f).amplitude,
        output_first_harmonic=first_harmonic(t, y, f).amplitude,
        record=(t, u, y) if keep_records else None, warnings=warnings)


def _record(rig, t_start, period, periods, per_period):
    """Sample ``periods`` whole periods from ``t_start``: n = periods * per_period samples
    at t_start + k T / per_period, then advance to the end of the last period."""
    times = t_start + np.arange(periods * per_period) * (period / per_period)
    u, y = rig.sample(times)
    rig.advance_to(t_start + periods * period)
    for name, arr in ((rig.input_name, u), (rig.output_name, y)):
        bad = np.flatnonzero(~np.isfinite(np.asarray(arr, dtype=float)))
        if bad.size:
            raise ComputationError(f"{name}: non-finite sample at t = {times[bad[0]]:.6g} s "
                                   f"(the simulation diverged)")
    return times, np.asarray(u, dtype=float), np.asarray(y, dtype=float)
