"""Ride metrics of a quarter car: statics, linear modes, road and bump runs.

Definitions (seed 001 Sec. 6 and ../shared/notes/seed-digest.md):

* attenuation = a_rms(chassis) / a_rms(wheel), each with its mean removed, over a stated
  window -- lower is better (seed Fig. 27: A_att = a_RMS,chassis / a_RMS,wheel);
* comfort: ISO 2631-1 Wk-weighted r.m.s. of the chassis acceleration and its Annex C
  label (``qzs_drake.analyses.iso2631``);
* suspension travel: wheel travel relative to the body, from static (r.m.s. and peak);
* road holding: r.m.s. of the dynamic tyre load F_tyre - F_tyre,static, and the fraction
  of the time the tyre is off the road;
* return to equilibrium after a bump: at the end of the record the travel is within
  ``tolerance`` of its initial (static) value and the body is at rest.

Simulation defaults for time histories: Drake's error-controlled RK5 at accuracy 1e-6,
logging every 2 ms (the logging period bounds the step).  RK5 needs 6x fewer steps than RK3
at the same accuracy on ISO class E roads (tyre lift-off and landing); attenuation agrees to 5 digits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import OutputPortSelection
from pydrake.systems.primitives import Linearize

from qzs_drake.analyses.iso2631 import comfort_class, comfort_metrics
from qzs_drake.analyses.linearization import modes_from_state_matrix
from qzs_drake.analyses.quarter_car_rig import refuse_sensor_terms, tyre_forces_n
from qzs_drake.analyses.validity import quarter_car_warnings
from qzs_drake.diagrams.quarter_car import (as_quarter_car_model, build_quarter_car_diagram, quarter_car_layout,
                                            rest_state, set_rest)
from qzs_drake.diagrams.simulation import advance_to, make_simulator
from qzs_drake.errors import ComputationError
from qzs_drake.params.statics import group_static_deflections
from qzs_drake.physics.road_profiles import BumpRoad, RoadProfile
from qzs_drake.plotting.figures import pyplot_axes
from qzs_drake.plotting.ride import plot_time_histories

RIDE_INTEGRATOR = "runge_kutta5"
RIDE_ACCURACY = 1e-6
RIDE_LOG_PERIOD_S = 2e-3
BUMP_WINDOW_S = 3.0  # attenuation window from the bump's start
RETURN_TOLERANCE_M = 1e-3  # wheel travel from static at the end of a bump record


# ----------------------------------------------------------------------- statics
@dataclass
class StaticCharacteristics:
    """Force-deflection and stiffness of one suspension, at the wheel and at the strut."""

    name: str
    wheel_travel_m: np.ndarray  # from static, compression positive
    wheel_force_n: np.ndarray
    wheel_rate_n_per_m: np.ndarray
    strut_compression_m: np.ndarray  # from the strut's reference (free length / horizontal)
    strut_force_n: np.ndarray
    strut_stiffness_n_per_m: np.ndarray
    static_strut_compression_m: float
    equilibrium_wheel_rate_n_per_m: float
    equilibrium_strut_stiffness_n_per_m: float
    minimum_strut_stiffness_n_per_m: float
    qzs_band_wheel_travel_m: tuple | None  # where strut stiffness < K_v, from static; None: linear
    other_stable_equilibria_wheel_travel_m: list = field(default_factory=list)


def _rest_rate(element, D) -> np.ndarray:
    """d(rest force)/dD (N/m) of an elastic element on arrays: its own partials when its law needs no
    internal state or other element's force, else a central difference of ``rest_force``."""
    D = np.asarray(D, dtype=float)
    if not element.N_STATES and not element.REFERENCE and element.ROLE in ("spring", "contact"):
        return np.asarray(element.partials(element.values, D, np.zeros(D.shape))["D"], dtype=float) * np.ones(D.shape)
    h = 1e-7
    return (element.rest_force(D + h) - element.rest_force(D - h)) / (2.0 * h)


def _wheel_force_and_rate(car, rest, travel_m):
    """The suspension's static force (N) and rate (N/m) at the wheel at wheel travels from static (m)."""
    d = np.asarray(travel_m, dtype=float)
    force, rate = np.zeros(d.shape), np.zeros(d.shape)
    for e in car.suspension_springs:
        D = rest.deflections_m[e.name] + d
        force = force + np.asarray(e.rest_force(D), dtype=float)
        rate = rate + _rest_rate(e, D)
    return force, rate


def _qzs_mechanism(car):
    """The suspension's oblique-spring element when it is the suspension's only spring, else None."""
    springs = [e for e in car.suspension_springs if e.ROLE == "spring"]
    obl = car.oblique_spring
    return obl if obl is not None and springs == [obl] else None


def _strut_reference(car, rest) -> float:
    """The static strut compression (m): the oblique spring's delta from the horizontal position, a
    single linear spring's compression from its free length (at the strut), else 0 (from static)."""
    obl = _qzs_mechanism(car)
    if obl is not None:
        return float(obl.strut_compression(rest.deflections_m[obl.name]))
    springs = [e for e in car.suspension_springs if e.ROLE == "spring"]
    if len(springs) == 1 and springs[0].TYPE == "linear_spring":
        e = springs[0]
        return car.motion_ratio * (rest.deflections_m[e.name] + e.p["preload_compression_m"])
    return 0.0


def other_stable_equilibria_m(model_or_params) -> list:
    """Wheel travels (m, from the static state) of the suspension's other stable equilibria under the
    static load: the oblique-spring mechanism's exact equilibria within its stroke (seed 001 Sec. 3.1)
    when it is the only spring, else the stable roots of the suspension's static force."""
    car = quarter_car_layout(model_or_params)
    rest = rest_state(car.model)
    return _other_equilibria(car, rest)


def _other_equilibria(car, rest) -> list:
    mr = car.motion_ratio
    obl = _qzs_mechanism(car)
    if obl is not None:
        s0 = _strut_reference(car, rest)
        load = rest.forces_n[obl.name] / mr
        return [(e.compression_m - s0) / mr for e in obl.mechanism.equilibria_for_load(load)
                if e.stable and abs(e.compression_m - s0) > 1e-9]
    springs = car.suspension_springs
    load = sum(rest.forces_n[e.name] for e in springs)
    D0 = rest.deflections_m[springs[0].name]
    if any(rest.deflections_m[e.name] != D0 for e in springs):
        return []
    roots = group_static_deflections(list(springs), load, f"model {car.model.name!r}: the suspension")
    return [D - D0 for D in roots if abs(D - D0) > 1e-9]


def static_characteristics(model_or_params, n_points: int = 321,
                           travel_m: float | None = None) -> StaticCharacteristics:
    """Static curves over +/- ``travel_m`` of wheel travel about static (default the travel limit).

    The wheel force and rate are those of the suspension's elastic elements (its spring, the end
    stops past their clearance; dampers carry nothing at rest), the strut's are the wheel's / MR
    and / MR^2 (seed 001 Eq. 24).  For the oblique-spring mechanism (seed 001 Sec. 3.1) the
    minimum stiffness, the QZS band (where the strut is softer than K_v) and the other stable
    equilibria are the mechanism's own.

    Parameters
    ----------
    model_or_params : RigModel or QuarterCarParameters
    n_points : int
    travel_m : float, optional
        Half span (m); default the model's travel limit (``QuarterCarLayout.wheel_travel_limit_m``).

    Returns
    -------
    StaticCharacteristics
    """
    car = quarter_car_layout(model_or_params)
    rest = rest_state(car.model)
    mr = car.motion_ratio
    span = car.wheel_travel_limit_m if travel_m is None else float(travel_m)
    d = np.linspace(-span, span, int(n_points))
    wheel_force, wheel_rate = _wheel_force_and_rate(car, rest, d)
    _, k_eq = _wheel_force_and_rate(car, rest, np.zeros(1))
    if car.linkage is not None:
        return _linkage_static_characteristics(car, rest, d, wheel_force, wheel_rate, float(k_eq[0]))
    s0 = _strut_reference(car, rest)
    strut_k = wheel_rate / (mr * mr)
    obl = _qzs_mechanism(car)
    band, kmin = None, float(np.min(strut_k))
    if obl is not None:
        mech = obl.mechanism
        kmin = mech.minimum_stiffness_n_per_m
        lo, hi = mech.qzs_band(mech.vertical_stiffness_n_per_m)
        band = ((lo - s0) / mr, (hi - s0) / mr)
    return StaticCharacteristics(
        name=car.model.name, wheel_travel_m=d, wheel_force_n=wheel_force, wheel_rate_n_per_m=wheel_rate,
        strut_compression_m=s0 + mr * d, strut_force_n=wheel_force / mr, strut_stiffness_n_per_m=strut_k,
        static_strut_compression_m=s0, equilibrium_wheel_rate_n_per_m=float(k_eq[0]),
        equilibrium_strut_stiffness_n_per_m=float(k_eq[0]) / (mr * mr),
        minimum_strut_stiffness_n_per_m=kmin, qzs_band_wheel_travel_m=band,
        other_stable_equilibria_wheel_travel_m=list(_other_equilibria(car, rest)))


def _linkage_static_characteristics(car, rest, d, wheel_force, wheel_rate, k_eq) -> StaticCharacteristics:
    """:func:`static_characteristics` of a strut reaching the wheel through a linkage (``linkage_strut``,
    issue 19): strut compression s(z), strut force F / MR(z), strut stiffness (K_wheel - MR'(z) f) / MR(z)^2
    (the virtual work of ``qzs_drake.elements.linkage_strut``), the QZS band mapped through s(z)."""
    e = car.linkage
    D = rest.deflections_m[e.name] + d
    mr = np.asarray(e.motion_ratio(D), dtype=float)
    mr1 = np.asarray(e.motion_ratio_slope(D), dtype=float)
    strut_force = wheel_force / mr
    strut_k = (wheel_rate - mr1 * strut_force) / (mr * mr)
    D0 = np.array([rest.deflections_m[e.name]])
    mr0, mr10 = float(e.motion_ratio(D0)[0]), float(e.motion_ratio_slope(D0)[0])
    f0 = float(e.law.quasi_static_force(e.strut_compression(D0))[0])
    offset = float(e.law.p["preload_compression_m"]) if e.law.TYPE == "linear_spring" else 0.0
    s = np.asarray(e.strut_compression(D), dtype=float) + offset  # from the law's own reference
    s0 = float(e.strut_compression(D0)[0]) + offset
    band, kmin = None, float(np.min(strut_k))
    mech = e.mechanism
    if mech is not None and [x for x in car.suspension_springs if x.ROLE == "spring"] == [e]:
        kmin = mech.minimum_stiffness_n_per_m
        lo, hi = mech.qzs_band(mech.vertical_stiffness_n_per_m)
        zr = e.reference_travel_m
        grid = np.linspace(-e.span_m, e.span_m, 2001) - zr  # compressions over the linkage's span; s(z) rises
        sg = np.asarray(e.strut_compression(grid), dtype=float)
        band = (float(np.interp(lo, sg, grid)) - D0[0], float(np.interp(hi, sg, grid)) - D0[0])
    return StaticCharacteristics(
        name=car.model.name, wheel_travel_m=d, wheel_force_n=wheel_force, wheel_rate_n_per_m=wheel_rate,
        strut_compression_m=s, strut_force_n=strut_force, strut_stiffness_n_per_m=strut_k,
        static_strut_compression_m=s0, equilibrium_wheel_rate_n_per_m=k_eq,
        equilibrium_strut_stiffness_n_per_m=(k_eq - mr10 * f0) / (mr0 * mr0),
        minimum_strut_stiffness_n_per_m=kmin, qzs_band_wheel_travel_m=band,
        other_stable_equilibria_wheel_travel_m=list(_other_equilibria(car, rest)))


# ------------------------------------------------------------------ linear modes
@dataclass
class LinearModes:
    """Drake ``Linearize`` of the quarter car about its static equilibrium."""

    undamped_frequencies_hz: list  # ascending; from the stiffness block of A (damping ignored)
    modes: list  # damped modes (linearization.Mode), ascending
    A: np.ndarray


def linear_modes(model_or_params) -> LinearModes:
    """Linearise the quarter car about rest (road input fixed at 0) with Drake's Linearize.

    A = [[0, I], [-M^-1 K, -M^-1 C]]: the undamped frequencies are sqrt(eig(M^-1 K)) / 2 pi;
    an unstable (negative) eigenvalue is reported as NaN.

    Raises
    ------
    ComputationError
        The model is not at rest in its static state (its derivatives there are not zero).
    """
    model = as_quarter_car_model(model_or_params)
    built = build_quarter_car_diagram(model, export_road_input=True, log_signals=())
    diagram = built.diagram
    context = diagram.CreateDefaultContext()
    set_rest(built, context)
    diagram.get_input_port(0).FixValue(context, np.zeros(2))
    residual = diagram.EvalTimeDerivatives(context).CopyToVector()
    if np.max(np.abs(residual)) > 1e-8 * max(model.gravity_m_s2, 1.0):
        raise ComputationError(f"linear_modes: {model.name} is not at rest in its static state "
                               f"(residual {residual})")
    lin = Linearize(diagram, context, input_port_index=diagram.get_input_port(0).get_index(),
                    output_port_index=OutputPortSelection.kNoOutput)
    A = np.asarray(lin.A())
    n = model.n_bodies
    w2 = np.sort(np.linalg.eigvals(-A[n:2 * n, :n]).real)
    freqs = [math.sqrt(v) / (2.0 * math.pi) if v > 0 else float("nan") for v in w2]
    return LinearModes(freqs, modes_from_state_matrix(A), A)


# --------------------------------------------------------------------- time runs
@dataclass
class RideRecord:
    """Uniformly sampled time history of a quarter-car run (SI)."""

    name: str
    road_name: str
    t_s: np.ndarray
    road_m: np.ndarray
    z_s_m: np.ndarray
    z_u_m: np.ndarray
    v_s_m_s: np.ndarray
    a_s_m_s2: np.ndarray
    a_u_m_s2: np.ndarray
    travel_m: np.ndarray
    dynamic_tyre_load_n: np.ndarray
    static_tyre_load_n: float
    travel_limit_m: float | None = None  # the model's wheel travel limit (QuarterCarLayout), for warnings
    end_stops: object = None  # the suspension's end-stop law (physics.end_stops.EndStops or None), for warnings

    @property
    def sample_rate_hz(self) -> float:
        return (len(self.t_s) - 1) / (self.t_s[-1] - self.t_s[0])

    def window(self, t_start_s=None, t_end_s=None) -> np.ndarray:
        lo = -np.inf if t_start_s is None else t_start_s
        hi = np.inf if t_end_s is None else t_end_s
        return (self.t_s >= lo - 1e-12) & (self.t_s <= hi + 1e-12)

    SIGNALS = ("t_s", "road_m", "z_s_m", "z_u_m", "v_s_m_s", "a_s_m_s2", "a_u_m_s2", "travel_m",
               "dynamic_tyre_load_n")

    def to_dataframe(self, t_start_s=None, t_end_s=None):
        """The time history, one row per sample (within [t_start_s, t_end_s] if given); columns
        ``RideRecord.SIGNALS`` (SI, units in the names: ``t_s``, ``a_s_m_s2`` chassis and
        ``a_u_m_s2`` wheel acceleration, ``travel_m`` wheel travel from static ...).

        Returns
        -------
        pandas.DataFrame
        """
        import pandas as pd

        w = self.window(t_start_s, t_end_s)
        return pd.DataFrame({k: np.asarray(getattr(self, k))[w] for k in self.SIGNALS})

    def plot(self, axes=None, title: str | None = None):
        """Chassis and wheel acceleration and wheel travel against time
        (:func:`qzs_drake.plotting.ride.plot_time_histories`; ``axes``: three Axes, or None for
        pyplot's current figure, a new one if it has Axes already); returns the three Axes."""
        if axes is None:
            axes = pyplot_axes(3, 1, figsize=(9, 7.5), sharex=True)
        history = {"t_s": self.t_s, "a_s_m_s2": self.a_s_m_s2, "a_u_m_s2": self.a_u_m_s2, "travel_m": self.travel_m}
        return plot_time_histories({self.name: history}, self.road_name if title is None else title, axes=axes)


def simulate_ride(model_or_params, road: RoadProfile, *, duration_s: float | None = None,
                  log_period_s: float = RIDE_LOG_PERIOD_S, integrator: str = RIDE_INTEGRATOR,
                  accuracy: float = RIDE_ACCURACY, road_dt_s: float | None = None) -> RideRecord:
    """Run the quarter car over ``road`` from rest at static equilibrium.

    Logged every ``log_period_s``: the road, the bodies' state and accelerations; the tyre load is
    the tyre elements' own law on the logged road and wheel motion (or, for a tyre with internal
    states, the force system's logged output).  Positions and travel are from the static state.
    """
    model = as_quarter_car_model(model_or_params)
    T = road.duration_s if duration_s is None else float(duration_s)
    if not (T > 0 and math.isfinite(T)):
        raise ValueError(f"duration_s: must be > 0, got {duration_s!r}")
    car = quarter_car_layout(model)
    refuse_sensor_terms(model)
    tyre_logged = any(e.N_STATES for e in car.tyre)
    signals = ("excitation", "body_state", "body_accelerations") + (("element_forces",) if tyre_logged else ())
    built = build_quarter_car_diagram(model, road, log_period_s=log_period_s, road_dt_s=road_dt_s,
                                      log_signals=signals)
    sim = make_simulator(built.diagram, integrator=integrator, accuracy=accuracy, max_step_s=log_period_s)
    set_rest(built, sim.get_mutable_context())
    sim.Initialize()
    road_name = getattr(road, "name", "road")
    advance_to(sim, T, f"{model.name} on {road_name}")
    ctx = sim.get_context()
    t, road_log = built.log(ctx, "excitation")
    _, x = built.log(ctx, "body_state")
    _, acc = built.log(ctx, "body_accelerations")
    n, rest = model.n_bodies, built.static_state
    i_s, i_u = model.body_index(car.sprung), model.body_index(car.unsprung)
    q0 = rest.positions_m
    if tyre_logged:
        tyre = built.log(ctx, "element_forces")[1][list(car.tyre_indices)].sum(axis=0)
    else:
        tyre = tyre_forces_n(car.tyre, road_log[0], road_log[1], x[i_u], x[n + i_u])
    static_tyre = float(sum(rest.forces_n[e.name] for e in car.tyre))
    return RideRecord(model.name, road_name, np.asarray(t), road_log[0].copy(), x[i_s] - q0[i_s], x[i_u] - q0[i_u],
                      x[n + i_s].copy(), acc[i_s].copy(), acc[i_u].copy(), (x[i_u] - x[i_s]) - (q0[i_u] - q0[i_s]),
                      tyre - static_tyre, static_tyre, car.wheel_travel_limit_m, car.end_stops)


def _rms(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean((x - x.mean()) ** 2)))


def attenuation(a_chassis_m_s2, a_wheel_m_s2) -> float:
    """a_rms(chassis) / a_rms(wheel), means removed (seed 001 Fig. 27).  Lower is better."""
    den = _rms(a_wheel_m_s2)
    if den == 0.0:
        raise ValueError("attenuation: the wheel acceleration is identically zero")
    return _rms(a_chassis_m_s2) / den


@dataclass
class RideMetrics:
    attenuation: float  # a_rms chassis / a_rms wheel
    chassis_acc_rms_m_s2: float
    wheel_acc_rms_m_s2: float
    comfort_wk_rms_m_s2: float  # ISO 2631-1 Wk-weighted chassis acceleration
    comfort_class: str
    suspension_travel_rms_mm: float  # about static
    suspension_travel_max_mm: float  # largest |travel| from static
    tyre_load_rms_n: float  # r.m.s. of the dynamic tyre load
    tyre_off_road_fraction: float  # share of samples with the tyre unloaded
    window_s: tuple
    warnings: tuple = ()  # where the record left the model's valid range (analyses.validity)
    # ISO 2631-1:1997 clause 6.3 (analyses.iso2631.comfort_metrics): when the r.m.s. is not enough
    comfort_vdv_m_s1_75: float = float("nan")  # vibration dose value of the Wk-weighted chassis acceleration
    comfort_mtvv_m_s2: float = float("nan")  # maximum transient vibration value (1 s running r.m.s.)
    comfort_crest_factor: float = float("nan")
    comfort_rms_sufficient: bool = True  # False: crest > 9, MTVV/a_w > 1.5 or VDV/(a_w T^1/4) > 1.75
    comfort_rms_insufficient_reasons: tuple = ()

    def as_dict(self) -> dict:
        return dict(self.__dict__, window_s=list(self.window_s), warnings=list(self.warnings),
                    comfort_rms_insufficient_reasons=list(self.comfort_rms_insufficient_reasons))

    def record(self) -> dict:
        """One flat table record: :meth:`as_dict` with ``window_s`` as ``window_start_s`` and
        ``window_end_s``."""
        out = self.as_dict()
        start, end = out.pop("window_s")
        return {**out, "window_start_s": start, "window_end_s": end}

    def to_dataframe(self):
        """The metrics as a one-row ``pandas.DataFrame`` (units in the column names:
        ``chassis_acc_rms_m_s2``, ``suspension_travel_rms_mm``, ``tyre_load_rms_n`` ...); the
        values are those of :meth:`as_dict`."""
        import pandas as pd

        return pd.DataFrame.from_records([self.record()])


def ride_metrics(record: RideRecord, t_start_s: float | None = None, t_end_s: float | None = None) -> RideMetrics:
    """Metrics of ``record`` over [t_start_s, t_end_s] (default: all of it)."""
    w = record.window(t_start_s, t_end_s)
    if np.count_nonzero(w) < 8:
        raise ValueError(f"ride_metrics: window [{t_start_s}, {t_end_s}] s holds fewer than 8 samples")
    a_s, a_u = record.a_s_m_s2[w], record.a_u_m_s2[w]
    comfort = comfort_metrics(a_s, record.sample_rate_hz)
    aw = comfort.weighted_rms_m_s2
    travel = record.travel_m[w]
    tyre = record.dynamic_tyre_load_n[w]
    unloaded = tyre <= -record.static_tyre_load_n * (1.0 - 1e-9)
    off = float(np.mean(unloaded))
    warnings = ()
    if record.travel_limit_m is not None:
        warnings = tuple(quarter_car_warnings(travel, record.travel_limit_m, ~unloaded, record.end_stops))
    return RideMetrics(
        attenuation=attenuation(a_s, a_u), chassis_acc_rms_m_s2=_rms(a_s), wheel_acc_rms_m_s2=_rms(a_u),
        comfort_wk_rms_m_s2=aw, comfort_class=comfort_class(aw),
        suspension_travel_rms_mm=float(np.sqrt(np.mean(travel ** 2))) * 1e3,
        suspension_travel_max_mm=float(np.max(np.abs(travel))) * 1e3,
        tyre_load_rms_n=float(np.sqrt(np.mean(tyre ** 2))), tyre_off_road_fraction=off,
        window_s=(float(record.t_s[w][0]), float(record.t_s[w][-1])), warnings=warnings,
        comfort_vdv_m_s1_75=comfort.vdv_m_s1_75, comfort_mtvv_m_s2=comfort.mtvv_m_s2,
        comfort_crest_factor=comfort.crest_factor, comfort_rms_sufficient=comfort.rms_sufficient,
        comfort_rms_insufficient_reasons=tuple(comfort.reasons))


# --------------------------------------------------------------------------- bump
@dataclass
class BumpResult:
    metrics: RideMetrics  # over BUMP_WINDOW_S from the bump's start
    returns_to_equilibrium: bool
    final_travel_mm: float  # wheel travel from the initial static state at the end
    final_body_speed_m_s: float
    other_stable_equilibria_mm: list  # of the suspension under the static load (wheel travel)
    record: RideRecord

    @property
    def attenuation(self) -> float:
        return self.metrics.attenuation

    def to_dataframe(self):
        """A one-row ``pandas.DataFrame``: the metrics' columns (:meth:`RideMetrics.to_dataframe`)
        and ``returns_to_equilibrium``, ``final_travel_mm``, ``final_body_speed_m_s``,
        ``other_stable_equilibria_mm``."""
        import pandas as pd

        return pd.DataFrame.from_records([{**self.metrics.record(),
                                           "returns_to_equilibrium": self.returns_to_equilibrium,
                                           "final_travel_mm": self.final_travel_mm,
                                           "final_body_speed_m_s": self.final_body_speed_m_s,
                                           "other_stable_equilibria_mm": list(self.other_stable_equilibria_mm)}])

    def plot(self, axes=None):
        """The bump's time histories (:meth:`RideRecord.plot`); returns the three Axes."""
        return self.record.plot(axes)


def returned_to_equilibrium(record: RideRecord, tolerance_m: float = RETURN_TOLERANCE_M,
                            speed_tolerance_m_s: float = 1e-3) -> bool:
    """True when the record ends within ``tolerance_m`` of the initial travel, body at rest."""
    return bool(abs(record.travel_m[-1] - record.travel_m[0]) <= tolerance_m
                and abs(record.v_s_m_s[-1]) <= speed_tolerance_m_s)


def bump_test(model_or_params, amplitude_m: float = 0.05, *, duration_s: float = 10.0, start_s: float = 0.5,
              window_s: float = BUMP_WINDOW_S, tolerance_m: float = RETURN_TOLERANCE_M, **sim_kwargs) -> BumpResult:
    """Seed 001's bump (cubic up 0.1 s, flat 0.1 s, cubic down 0.1 s) of ``amplitude_m``."""
    road = BumpRoad(amplitude_m=amplitude_m, start_s=start_s, duration_s=duration_s,
                    name=f"bump {amplitude_m * 1e3:g} mm")
    rec = simulate_ride(model_or_params, road, **sim_kwargs)
    metrics = ride_metrics(rec, start_s, start_s + window_s)
    others = other_stable_equilibria_m(model_or_params)
    return BumpResult(metrics, returned_to_equilibrium(rec, tolerance_m), float(rec.travel_m[-1]) * 1e3,
                      float(rec.v_s_m_s[-1]), [o * 1e3 for o in others], rec)
