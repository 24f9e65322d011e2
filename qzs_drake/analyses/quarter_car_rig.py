"""Quarter-car transmissibility by stepped-sine sweeps, on ``qzs_drake.analyses.stepped_sine``.

Seed 001 Sec. 6: "a sinusoidal translational motion applied to the wheel hub", 50
frequency levels over 0.1-1.5 and 1.5-15 Hz, amplitudes 50, 25 and 5 mm, transmissibility
= RMS(chassis) / RMS(wheel) after removing the mean.  The seed started every frequency
from rest and so missed the bending of the nonlinear curve near resonance (digest); here
every frequency starts from the previous one's final state, up and down
(``stepped_sine_sweep``).

Two excitations (``excitation``):

* ``"hub"`` (default, the seed's test): the wheel hub's motion is imposed
  (``build_hub_driven_diagram``; the lead's ``SineBaseExcitation`` drives it);
* ``"road"``: the full quarter car on a harmonic road (tyre, wheel hop, lift-off).

Signals (``signal``): ``"displacement"`` (default; chassis z_s over wheel z_u, the seed's
mean-removed RMS ratio) or ``"acceleration"``.  The ratio reported is
``10 ** (Transmissibility.rms_db / 20)``; first-harmonic and peak-to-peak ratios are in
each point's ``transmissibility`` too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.stepped_sine import DrakeHarmonicRig, SweepSettings, stepped_sine_sweep
from qzs_drake.diagrams.quarter_car import build_hub_driven_diagram, build_quarter_car_diagram, set_rest
from qzs_drake.analyses.validity import quarter_car_warnings
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.systems.base_excitation import SineBaseExcitation
from qzs_drake.systems.road_sources import harmonic_road_sine, make_harmonic_road_source

EXCITATIONS = ("hub", "road")
SIGNALS = ("displacement", "acceleration")
SWEEP_INTEGRATOR = "runge_kutta5"
SWEEP_ACCURACY = 1e-7
SWEEP_MAX_STEP_S = 0.25  # the samples (32 per period) bound the step; a fixed cap would cost 1000 steps per 0.1 Hz period
# Short settle/record: every frequency starts from the previous one's state, and the
# steady-state check backs off (settles longer) whenever a record is not yet periodic.
QUARTER_CAR_SWEEP_SETTINGS = SweepSettings(settle_periods=3, record_periods=4, samples_per_period=32,
                                           max_periods=60, steady_tolerance=5e-3)
SEED_AMPLITUDES_MM = (5.0, 25.0, 50.0)


def quarter_car_rig(params, *, excitation: str = "hub", signal: str = "displacement",
                    integrator: str = SWEEP_INTEGRATOR, accuracy: float = SWEEP_ACCURACY,
                    max_step_s: float = SWEEP_MAX_STEP_S) -> DrakeHarmonicRig:
    """A ``DrakeHarmonicRig`` for stepped-sine sweeps of a quarter car (amplitude in m, 0-pk).

    Input signal: the wheel (hub) motion; output: the chassis motion, both displacement
    (m) or both acceleration (m/s^2).  Starts at rest in the static equilibrium.
    """
    if excitation not in EXCITATIONS:
        raise ValueError(f"excitation: must be one of {EXCITATIONS}, got {excitation!r}")
    if signal not in SIGNALS:
        raise ValueError(f"signal: must be one of {SIGNALS}, got {signal!r}")
    if excitation == "hub":
        sine = SineBaseExcitation(0.0, 1.0)
        built = build_hub_driven_diagram(params, source=sine, log_signals=())
        plant = built.plant
        if signal == "displacement":
            pin, iin, pout, iout = sine.GetOutputPort("base_motion"), 0, plant.GetOutputPort("state"), 0
        else:
            pin, iin, pout, iout = plant.GetOutputPort("accelerations"), 1, plant.GetOutputPort("accelerations"), 0
    else:
        source = make_harmonic_road_source(0.0, 1.0)
        built = build_quarter_car_diagram(params, source=source, log_signals=())
        sine, plant = harmonic_road_sine(source), built.plant
        port = plant.GetOutputPort("state" if signal == "displacement" else "accelerations")
        pin, iin, pout, iout = port, 1, port, 0
    simulator = make_simulator(built.diagram, integrator=integrator, accuracy=accuracy, max_step_s=max_step_s)

    def set_excitation(context, frequency_hz, amplitude_m, phase_zero_time_s):
        phase = math.fmod(-2.0 * math.pi * frequency_hz * phase_zero_time_s, 2.0 * math.pi)
        sine.set_sine(context, amplitude_m=amplitude_m, frequency_hz=frequency_hz, phase_rad=phase)

    unit = "m" if signal == "displacement" else "m/s^2"
    monitored = {"travel_m": (plant.GetOutputPort("suspension_travel"), 0)}
    if excitation == "road":
        monitored["tyre_force_n"] = (plant.GetOutputPort("tyre_force"), 0)

    def range_check(signals):
        tyre = signals.get("tyre_force_n")
        return quarter_car_warnings(signals["travel_m"], params.wheel_travel_limit_m,
                                    None if tyre is None else tyre > 0.0, getattr(params, "end_stops", None))

    return DrakeHarmonicRig(
        simulator=simulator, set_excitation_in_context=set_excitation,
        input_port=pin, input_index=iin, output_port=pout, output_index=iout,
        initialize_context=lambda context: set_rest(built, context),
        input_name=f"wheel_{signal}", output_name=f"chassis_{signal}", signal_unit=unit,
        amplitude_unit="m (0-pk, " + ("hub" if excitation == "hub" else "road") + ")",
        description=f"{params.name}: {excitation}-driven, chassis/wheel {signal}", parts=built,
        monitored_ports=monitored, range_check=range_check)


@dataclass
class TransmissibilityCurve:
    """One sweep direction at one amplitude: RMS ratio chassis / wheel (mean removed)."""

    name: str
    amplitude_mm: float
    direction: str
    frequency_hz: np.ndarray  # ascending
    ratio: np.ndarray  # RMS chassis / RMS wheel
    first_harmonic_ratio: np.ndarray
    periodic: np.ndarray  # bool: steady and periodic at the forcing period
    warnings: list = None  # per frequency: the record's range warnings (analyses.validity)

    def as_dict(self) -> dict:
        return {"amplitude_mm": self.amplitude_mm, "direction": self.direction,
                "frequency_hz": self.frequency_hz.tolist(), "rms_ratio": self.ratio.tolist(),
                "first_harmonic_ratio": self.first_harmonic_ratio.tolist(),
                "periodic": self.periodic.astype(bool).tolist(),
                "warnings": [list(w) for w in (self.warnings or [[] for _ in self.frequency_hz])]}


def default_frequencies_hz(f_min_hz: float = 0.1, f_max_hz: float = 15.0, n: int = 50) -> np.ndarray:
    """Log-spaced sweep frequencies (the seed used 50 levels over 0.1-15 Hz)."""
    if not (0 < f_min_hz < f_max_hz) or n < 2:
        raise ValueError(f"frequencies: need 0 < f_min_hz < f_max_hz and n >= 2, got {f_min_hz}, {f_max_hz}, {n}")
    return np.geomspace(f_min_hz, f_max_hz, int(n))


def transmissibility_curves(params, amplitude_mm: float, frequencies_hz=None, direction: str = "both", *,
                            excitation: str = "hub", signal: str = "displacement",
                            settings: SweepSettings = QUARTER_CAR_SWEEP_SETTINGS, progress=None) -> list:
    """Stepped-sine sweep(s) at one amplitude; returns a TransmissibilityCurve per direction."""
    if not (isinstance(amplitude_mm, (int, float)) and amplitude_mm > 0 and math.isfinite(amplitude_mm)):
        raise ValueError(f"amplitude_mm: must be a finite number > 0, got {amplitude_mm!r}")
    freqs = default_frequencies_hz() if frequencies_hz is None else np.asarray(frequencies_hz, dtype=float)
    rig = quarter_car_rig(params, excitation=excitation, signal=signal)
    result = stepped_sine_sweep(rig, freqs, amplitude_mm * 1e-3, direction=direction, settings=settings,
                                progress=progress, analyse_components=False)
    curves = []
    for way in ("up", "down"):
        pts = sorted(result.direction(way), key=lambda p: p.frequency_hz)
        if not pts:
            continue
        curves.append(TransmissibilityCurve(
            params.name, float(amplitude_mm), way, np.array([p.frequency_hz for p in pts]),
            np.array([10.0 ** (p.transmissibility.rms_db / 20.0) for p in pts]),
            np.array([10.0 ** (p.transmissibility.first_harmonic_db / 20.0) for p in pts]),
            np.array([p.periodic_at_forcing_period for p in pts]), [list(p.warnings) for p in pts]))
    return curves


def resonance(curves) -> dict:
    """The highest peak over the given curves: {"frequency_hz", "peak", "direction"}.

    The peak frequency is refined by a parabola through the grid maximum and its two
    neighbours in (log f, ratio).
    """
    best = None
    for c in curves:
        i = int(np.argmax(c.ratio))
        f, peak = float(c.frequency_hz[i]), float(c.ratio[i])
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
    if best is None:
        raise ValueError("resonance: no curves")
    return best
