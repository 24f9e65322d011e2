"""Quarter-car transmissibility by stepped-sine sweeps, on ``qzs_drake.analyses.stepped_sine``.

Seed 001 Sec. 6: "a sinusoidal translational motion applied to the wheel hub", 50
frequency levels over 0.1-1.5 and 1.5-15 Hz, amplitudes 50, 25 and 5 mm, transmissibility
= RMS(chassis) / RMS(wheel) after removing the mean.  The seed started every frequency
from rest and so missed the bending of the nonlinear curve near resonance (digest); here
every frequency starts from the previous one's final state, up and down
(``stepped_sine_sweep``).

The car is its :class:`~qzs_drake.params.model.RigModel` (``load_model("dmax")``, a
``qzs-model/1`` quarter car, or ``QuarterCarParameters`` turned into one), its Drake diagram
the one of ``build_rig_diagram`` (``qzs_drake.diagrams.quarter_car``).  Two excitations
(``excitation``):

* ``"hub"`` (default, the seed's test): the wheel hub's motion is imposed
  (``build_hub_driven_diagram``: the unsprung body prescribed, the tyre dropped; a
  ``SineBaseExcitation`` drives the hub);
* ``"road"``: the full quarter car on a harmonic road (tyre, wheel hop, lift-off), the
  ``SineBaseExcitation`` under the tyre.

Signals (``signal``): ``"displacement"`` (default; chassis z_s over wheel z_u, the seed's
mean-removed RMS ratio) or ``"acceleration"``.  The ratio reported is
``10 ** (Transmissibility.rms_db / 20)``; first-harmonic and peak-to-peak ratios are in
each point's ``transmissibility`` too.

Validity: each record is checked by ``qzs_drake.analyses.validity.quarter_car_warnings`` on the
wheel travel (from the sampled hub or wheel and chassis positions) and, on a road, the tyre load
(the tyre elements' own laws on the sampled road and wheel motion).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.stepped_sine import DrakeHarmonicRig, SweepSettings, stepped_sine_sweep
from qzs_drake.analyses.validity import quarter_car_warnings
from qzs_drake.diagrams.quarter_car import (as_quarter_car_model, build_hub_driven_diagram, build_quarter_car_diagram,
                                            quarter_car_layout, set_rest)
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.elements.base import FLOAT
from qzs_drake.errors import InputError
from qzs_drake.systems.base_excitation import SineBaseExcitation

EXCITATIONS = ("hub", "road")
SIGNALS = ("displacement", "acceleration")
SWEEP_INTEGRATOR = "runge_kutta5"
SWEEP_ACCURACY = 1e-7
# the samples (32 per period) bound the step; a fixed cap would cost 1000 steps per 0.1 Hz period
SWEEP_MAX_STEP_S = 0.25
# Short settle/record: every frequency starts from the previous one's state, and the
# steady-state check backs off (settles longer) whenever a record is not yet periodic.
QUARTER_CAR_SWEEP_SETTINGS = SweepSettings(settle_periods=3, record_periods=4, samples_per_period=32,
                                           max_periods=60, steady_tolerance=5e-3)
SEED_AMPLITUDES_MM = (5.0, 25.0, 50.0)


def refuse_sensor_terms(model) -> None:
    """The quarter-car analyses read the bodies' and the road's motion themselves, not the model's
    sensor channels: a sensor with a term (a gain, a delay) would be silently left out, so it is
    refused (InputError naming the sensor and the term's type)."""
    for sensor in model.sensors:
        for term in sensor.terms:
            raise InputError(f"model {model.name!r}: sensor {sensor.name!r} has a term of type {term.TYPE!r}; the "
                             f"quarter-car analyses read the bodies' motion, not the sensors, and cannot apply it")


def tyre_forces_n(elements, road_m, road_rate_m_s, wheel_m, wheel_rate_m_s) -> np.ndarray:
    """The summed force (N) of the tyre ``elements`` (between wheel and road, stateless) over samples of
    the road and wheel motion: each element's own law on its scalar path (D = z_r - z_u), the one the
    time domain integrates (an array law may smooth a kink; harmonic balance's tyre does)."""
    D = np.asarray(road_m, dtype=float) - np.asarray(wheel_m, dtype=float)
    Dd = np.asarray(road_rate_m_s, dtype=float) - np.asarray(wheel_rate_m_s, dtype=float)
    out = np.zeros(D.shape)
    for e in elements:
        p = list(e.values)
        force = e.force
        out += np.fromiter((force(FLOAT, p, d, dd) for d, dd in zip(D.tolist(), Dd.tolist())), float, D.size)
    return out


def quarter_car_rig(model_or_params, *, excitation: str = "hub", signal: str = "displacement",
                    integrator: str = SWEEP_INTEGRATOR, accuracy: float = SWEEP_ACCURACY,
                    max_step_s: float = SWEEP_MAX_STEP_S) -> DrakeHarmonicRig:
    """A ``DrakeHarmonicRig`` for stepped-sine sweeps of a quarter car (amplitude in m, 0-pk).

    Input signal: the wheel (hub) motion; output: the chassis motion, both displacement
    (m) or both acceleration (m/s^2).  Starts at rest in the static equilibrium.
    ``parts`` is the :class:`~qzs_drake.diagrams.quarter_car.QuarterCarDiagram` (``parts.plant``:
    the bodies, state [q, v]).

    Parameters
    ----------
    model_or_params : RigModel or QuarterCarParameters
        The car (``quarter_car_layout`` reads it; InputError for a model of another shape).
    excitation : {"hub", "road"}
    signal : {"displacement", "acceleration"}
    integrator, accuracy, max_step_s
        The Drake integrator (defaults :data:`SWEEP_INTEGRATOR`, :data:`SWEEP_ACCURACY`,
        :data:`SWEEP_MAX_STEP_S`).

    Raises
    ------
    InputError
        A model that is not a quarter car (``quarter_car_layout``), or a sensor with terms
        (:func:`refuse_sensor_terms`).

    Returns
    -------
    DrakeHarmonicRig
        ``range_check(signals)`` takes the monitored samples (``wheel_m`` and ``chassis_m``, on a
        road also ``road`` [z_r, z_r'] and ``body_state``), or ``travel_m`` (m, compression +)
        directly.
    """
    if excitation not in EXCITATIONS:
        raise ValueError(f"excitation: must be one of {EXCITATIONS}, got {excitation!r}")
    if signal not in SIGNALS:
        raise ValueError(f"signal: must be one of {SIGNALS}, got {signal!r}")
    model = as_quarter_car_model(model_or_params)
    car = quarter_car_layout(model)
    refuse_sensor_terms(model)
    sine = SineBaseExcitation(0.0, 1.0)
    if excitation == "hub":
        built = build_hub_driven_diagram(model, source=sine, log_signals=())
    else:
        built = build_quarter_car_diagram(model, source=sine, log_signals=())
    lay = built.layout
    quantity = "displacement" if signal == "displacement" else "acceleration"
    if excitation == "hub":
        pin, iin = sine.get_output_port(0), (0 if signal == "displacement" else 2)
    else:
        pin, iin = built.body_port(lay.unsprung, quantity)
    pout, iout = built.body_port(lay.sprung, quantity)
    simulator = make_simulator(built.diagram, integrator=integrator, accuracy=accuracy, max_step_s=max_step_s)

    def set_excitation(context, frequency_hz, amplitude_m, phase_zero_time_s):
        phase = math.fmod(-2.0 * math.pi * frequency_hz * phase_zero_time_s, 2.0 * math.pi)
        sine.set_sine(context, amplitude_m=amplitude_m, frequency_hz=frequency_hz, phase_rad=phase)

    unit = "m" if signal == "displacement" else "m/s^2"
    # cheap signals: the source's output and the bodies' state (no extra evaluation of the forces)
    state_port = built.plant.GetOutputPort("body_state")
    n = model.n_bodies if excitation == "road" else 1
    rest = built.static_state
    i_s = built.model.body_index(lay.sprung)
    if excitation == "hub":
        monitored = {"wheel_m": (sine.get_output_port(0), 0), "chassis_m": (state_port, i_s)}
        static_travel = -float(rest.positions_m[i_s])
    else:
        i_u = model.body_index(lay.unsprung)
        monitored = {"road": (sine.get_output_port(0), None), "body_state": (state_port, None)}
        static_travel = float(rest.positions_m[i_u] - rest.positions_m[i_s])

    tyre_from_forces = excitation == "road" and any(e.N_STATES for e in lay.tyre)
    if tyre_from_forces:  # a tyre with internal states: its force as the force system computes it
        monitored["element_forces"] = (built.forces.GetOutputPort("element_forces"), None)

    def range_check(signals):
        tyre_loaded = None
        if "travel_m" in signals:
            travel = signals["travel_m"]
        elif excitation == "hub":
            travel = signals["wheel_m"] - signals["chassis_m"] - static_travel
        else:
            x = np.atleast_2d(signals["body_state"])
            travel = x[:, i_u] - x[:, i_s] - static_travel
            if tyre_from_forces:
                tyre = np.atleast_2d(signals["element_forces"])[:, list(lay.tyre_indices)].sum(axis=1)
            else:
                road = np.atleast_2d(signals["road"])
                tyre = tyre_forces_n(lay.tyre, road[:, 0], road[:, 1], x[:, i_u], x[:, n + i_u])
            tyre_loaded = tyre > 0.0
        d = np.asarray(travel, dtype=float)
        extremes = [f"{TRAVEL_TAG}{float(d.min()):.9g} {float(d.max()):.9g}"] if d.size else []
        return quarter_car_warnings(travel, car.wheel_travel_limit_m, tyre_loaded, car.end_stops) + extremes

    return DrakeHarmonicRig(
        simulator=simulator, set_excitation_in_context=set_excitation,
        input_port=pin, input_index=iin, output_port=pout, output_index=iout,
        initialize_context=lambda context: set_rest(built, context),
        input_name=f"wheel_{signal}", output_name=f"chassis_{signal}", signal_unit=unit,
        amplitude_unit="m (0-pk, " + ("hub" if excitation == "hub" else "road") + ")",
        description=f"{model.name}: {excitation}-driven, chassis/wheel {signal}", parts=built,
        monitored_ports=monitored, range_check=range_check)


#: how ``quarter_car_rig``'s range check passes a record's wheel-travel extremes (m, "min max") to
#: :func:`transmissibility_curves`, which takes them out of the warnings (``TransmissibilityCurve.travel_m``)
TRAVEL_TAG = "travel extremes (m): "


def split_travel(warnings):
    """(warnings without the travel line, (min, max) m or None) of one sweep point."""
    rest, extremes = [], None
    for w in warnings:
        if w.startswith(TRAVEL_TAG):
            lo, hi = w[len(TRAVEL_TAG):].split()
            extremes = (float(lo), float(hi))
        else:
            rest.append(w)
    return rest, extremes


@dataclass
class TransmissibilityCurve:
    """One sweep direction at one amplitude: RMS ratio chassis / wheel (mean removed); ``travel_m``
    the wheel travel's (min, max) per frequency (m from static, compression +; None when not recorded)."""

    name: str
    amplitude_mm: float
    direction: str
    frequency_hz: np.ndarray  # ascending
    ratio: np.ndarray  # RMS chassis / RMS wheel
    first_harmonic_ratio: np.ndarray
    periodic: np.ndarray  # bool: steady and periodic at the forcing period
    warnings: list = None  # per frequency: the record's range warnings (analyses.validity)
    travel_m: list = None  # per frequency: (min, max) wheel travel, m, or None

    def as_dict(self) -> dict:
        out = {"amplitude_mm": self.amplitude_mm, "direction": self.direction,
               "frequency_hz": self.frequency_hz.tolist(), "rms_ratio": self.ratio.tolist(),
               "first_harmonic_ratio": self.first_harmonic_ratio.tolist(),
               "periodic": self.periodic.astype(bool).tolist(),
               "warnings": [list(w) for w in (self.warnings or [[] for _ in self.frequency_hz])]}
        if self.travel_m is not None:
            out["travel_mm"] = [None if t is None else [t[0] * 1e3, t[1] * 1e3] for t in self.travel_m]
        return out


def default_frequencies_hz(f_min_hz: float = 0.1, f_max_hz: float = 15.0, n: int = 50) -> np.ndarray:
    """Log-spaced sweep frequencies (the seed used 50 levels over 0.1-15 Hz)."""
    if not (0 < f_min_hz < f_max_hz) or n < 2:
        raise ValueError(f"frequencies: need 0 < f_min_hz < f_max_hz and n >= 2, got {f_min_hz}, {f_max_hz}, {n}")
    return np.geomspace(f_min_hz, f_max_hz, int(n))


def transmissibility_curves(model_or_params, amplitude_mm: float, frequencies_hz=None, direction: str = "both", *,
                            excitation: str = "hub", signal: str = "displacement",
                            settings: SweepSettings = QUARTER_CAR_SWEEP_SETTINGS, progress=None) -> list:
    """Stepped-sine sweep(s) at one amplitude (mm, 0-pk); returns a TransmissibilityCurve per direction.

    ``model_or_params``: a quarter-car ``RigModel`` or ``QuarterCarParameters``; ``frequencies_hz``
    default :func:`default_frequencies_hz`; ``direction`` "up", "down" or "both".
    """
    if not (isinstance(amplitude_mm, (int, float)) and amplitude_mm > 0 and math.isfinite(amplitude_mm)):
        raise ValueError(f"amplitude_mm: must be a finite number > 0, got {amplitude_mm!r}")
    freqs = default_frequencies_hz() if frequencies_hz is None else np.asarray(frequencies_hz, dtype=float)
    model = as_quarter_car_model(model_or_params)
    rig = quarter_car_rig(model, excitation=excitation, signal=signal)
    result = stepped_sine_sweep(rig, freqs, amplitude_mm * 1e-3, direction=direction, settings=settings,
                                progress=progress, analyse_components=False)
    curves = []
    for way in ("up", "down"):
        pts = sorted(result.direction(way), key=lambda p: p.frequency_hz)
        if not pts:
            continue
        split = [split_travel(p.warnings) for p in pts]
        curves.append(TransmissibilityCurve(
            model.name, float(amplitude_mm), way, np.array([p.frequency_hz for p in pts]),
            np.array([10.0 ** (p.transmissibility.rms_db / 20.0) for p in pts]),
            np.array([10.0 ** (p.transmissibility.first_harmonic_db / 20.0) for p in pts]),
            np.array([p.periodic_at_forcing_period for p in pts]), [w for w, _ in split], [t for _, t in split]))
    return curves


def _stop_contact_from_hz(curves, clearances_m):
    """The lowest sweep frequency (Hz) whose record reaches a stop (wheel travel past the bump clearance
    or the rebound one, m from static), or None (never, or no travel recorded)."""
    if clearances_m is None:
        return None
    bump, rebound = clearances_m
    hits = [float(f) for c in curves for f, t in zip(c.frequency_hz, c.travel_m or [])
            if t is not None and (t[1] > bump or -t[0] > rebound)]
    return min(hits) if hits else None


def _travel_used_m(curves):
    """(min, max) wheel travel (m from static) over every record of the curves, or None."""
    ts = [t for c in curves for t in (c.travel_m or []) if t is not None]
    return (min(t[0] for t in ts), max(t[1] for t in ts)) if ts else None


def resonance(curves, clearances_m=None) -> dict:
    """The resonance over the given curves, or why there is none (issue 19: the sweep's edge is
    not a resonance).

    The resonance is the highest *interior* local maximum of the RMS ratio (a grid point above
    both neighbours), its frequency refined by a parabola through it and its two neighbours in
    (log f, ratio).  When no curve has one (the ratio keeps rising or falling to an end of the
    sweep), ``frequency_hz`` is None, ``peak`` the highest ratio at the sweep's edge and ``note``
    says so: "no peak in 0.1-15 Hz".  With the stops' ``clearances_m`` (bump, rebound; m of wheel
    travel from static) and the curves' recorded travel, ``stop_contact_from_hz`` is the lowest
    frequency whose record reaches a stop (the note adds "stop contact from X Hz").

    Returns
    -------
    dict
        ``{"frequency_hz", "peak", "direction", "edge_hz", "stop_contact_from_hz", "travel_used_mm",
        "note"}``: ``edge_hz`` the frequency of the highest edge value when it exceeds the peak (or
        when there is no peak), else None; ``travel_used_mm`` [min, max] wheel travel over the sweep
        (mm, compression +) or None; ``note`` text or None.
    """
    best, edge = None, None
    for c in curves:
        r = np.asarray(c.ratio, dtype=float)
        for j in (0, len(r) - 1):
            if edge is None or r[j] > edge["peak"] * (1.0 + 1e-3):
                edge = {"frequency_hz": float(c.frequency_hz[j]), "peak": float(r[j]), "direction": c.direction}
        interior = [k for k in range(1, len(r) - 1) if r[k] > r[k - 1] and r[k] >= r[k + 1]]
        if not interior:
            continue
        i = max(interior, key=lambda k: r[k])
        f, peak = float(c.frequency_hz[i]), float(r[i])
        if 0 < i < len(c.ratio) - 1:
            x = np.log(c.frequency_hz[i - 1:i + 2])
            y = c.ratio[i - 1:i + 2]
            coef = np.polyfit(x, y, 2)
            if coef[0] < 0:
                xv = -coef[1] / (2.0 * coef[0])
                if x[0] <= xv <= x[2]:
                    f, peak = float(np.exp(xv)), float(np.polyval(coef, xv))
        if best is None or peak > best["peak"] * (1.0 + 1e-3):  # within 0.1 %: a tie, keep the first (up)
            best = {"frequency_hz": f, "peak": peak, "direction": c.direction}
    if edge is None:
        raise ValueError("resonance: no curves")
    contact = _stop_contact_from_hz(curves, clearances_m)
    used = _travel_used_m(curves)
    f_lo = min(float(c.frequency_hz[0]) for c in curves)
    f_hi = max(float(c.frequency_hz[-1]) for c in curves)
    notes = []
    if best is None:
        best = dict(edge, frequency_hz=None)
        notes.append(f"no peak in {f_lo:.3g}-{f_hi:.3g} Hz (highest {edge['peak']:.3g} at "
                     f"{edge['frequency_hz']:.3g} Hz, the sweep's edge)")
        edge_hz = edge["frequency_hz"]
    elif edge["peak"] > best["peak"] * (1.0 + 1e-3):
        notes.append(f"rises to {edge['peak']:.3g} at {edge['frequency_hz']:.3g} Hz, the sweep's edge")
        edge_hz = edge["frequency_hz"]
    else:
        edge_hz = None
    if contact is not None:
        notes.append(f"stop contact from {contact:.3g} Hz")
    return dict(best, edge_hz=edge_hz, stop_contact_from_hz=contact,
                travel_used_mm=None if used is None else [used[0] * 1e3, used[1] * 1e3],
                note="; ".join(notes) or None)
