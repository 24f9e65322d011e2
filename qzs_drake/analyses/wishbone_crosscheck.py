"""The MultibodyPlant double wishbone against the minimal-coordinate quarter car (issue 19 point 2).

Three answers of ``qzs_drake.diagrams.wishbone_multibody`` (arms on revolutes, the spindle closed by
SAP constraints, the strut along its mounts) against the quarter car with MR(z)
(``load_model("dmax")``: the ``linkage_strut`` elements on the fitted exact transmission):

* **static curve** -- the seed's own test (Sec. 5): the chassis held (its prismatic joint locked),
  the road raised in steps over the stroke, each step settled; the tyre's force minus the wheel's
  weight is the suspension's force at the wheel, against the quarter car's static force at the
  same wheel travel;
* **bump** -- seed 001's bump (50 mm, cubic up 0.1 s, flat 0.1 s, down 0.1 s): the chassis
  displacement and the wheel travel against the quarter car's (``simulate_ride``);
* **one harmonic point** -- a road sine: RMS chassis / RMS wheel displacement (means removed) over
  whole periods after a settle, both models on the same road and windows.

:data:`TOLERANCES` are the agreement this project requires (tests/test_wishbone_multibody.py); what
separates the two models is stated there: SAP's constraints are near-rigid (compliant by about
the time step), the plant's forces are explicit at each step (first order in the step), the spindle
moves laterally and turns with the linkage (kinetic energy the quarter car does not have: track
change and camber rates), and the arms have a little inertia (their weight is balanced).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.analysis import Simulator

from qzs_drake.analyses.ride_metrics import simulate_ride
from qzs_drake.diagrams.quarter_car import as_quarter_car_model, quarter_car_layout, rest_state
from qzs_drake.diagrams.wishbone_multibody import DEFAULT_TIME_STEP_S, build_wishbone_multibody, fixed_road
from qzs_drake.physics.road_profiles import BumpRoad, HarmonicRoad

#: the agreement required of the multibody model (what each is measured on: see the module docstring)
TOLERANCES = {
    # |F_multibody - F_quarter_car| at the wheel over the stroke (m_s g = 981 N): 1 N, 0.1 % of the load;
    # measured 0.66 N over -60..+60 mm on dMax (settle 0.6 s, SAP step 0.5 ms)
    "static_force_n": 1.0,
    "bump_chassis_fraction": 0.02,  # max |dz_s| / max |z_s| over the bump record
    "bump_travel_fraction": 0.02,  # max |d travel| / max |travel|
    "harmonic_ratio_fraction": 0.01,  # |ratio_mb / ratio_qc - 1|
}


@dataclass
class StaticComparison:
    travel_m: np.ndarray  # wheel travel from rest reached by the multibody model
    multibody_force_n: np.ndarray  # tyre force - m_u g
    quarter_car_force_n: np.ndarray  # the suspension's static force at the same travel
    wall_s: float

    @property
    def max_error_n(self) -> float:
        return float(np.max(np.abs(self.multibody_force_n - self.quarter_car_force_n)))


@dataclass
class TimeComparison:
    t_s: np.ndarray
    multibody: dict  # "chassis_m", "travel_m"
    quarter_car: dict
    wall_s: float
    quarter_car_wall_s: float

    def error_fraction(self, key: str) -> float:
        a, b = self.multibody[key], self.quarter_car[key]
        return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@dataclass
class HarmonicComparison:
    frequency_hz: float
    amplitude_m: float
    multibody_ratio: float
    quarter_car_ratio: float
    wall_s: float

    @property
    def error_fraction(self) -> float:
        return abs(self.multibody_ratio / self.quarter_car_ratio - 1.0)


@dataclass
class CrossCheck:
    model_name: str
    time_step_s: float
    static: StaticComparison | None = None
    bump: TimeComparison | None = None
    harmonic: HarmonicComparison | None = None
    tolerances: dict = field(default_factory=lambda: dict(TOLERANCES))

    def errors(self) -> dict:
        out = {}
        if self.static is not None:
            out["static_force_n"] = self.static.max_error_n
        if self.bump is not None:
            out["bump_chassis_fraction"] = self.bump.error_fraction("chassis_m")
            out["bump_travel_fraction"] = self.bump.error_fraction("travel_m")
        if self.harmonic is not None:
            out["harmonic_ratio_fraction"] = self.harmonic.error_fraction
        return out

    def within_tolerance(self) -> bool:
        return all(v <= self.tolerances[k] for k, v in self.errors().items())

    def rows(self) -> list:
        """One row per answer: what, error, tolerance, within."""
        return [{"check": k, "error": v, "tolerance": self.tolerances[k], "within": v <= self.tolerances[k]}
                for k, v in self.errors().items()]


# ------------------------------------------------------------------ the multibody runs
def _state_series(built, log_context):
    log = built.logger.FindLog(log_context)
    return np.asarray(log.sample_times()), np.asarray(log.data())


def _travel_and_chassis(built, X):
    chassis, travel = np.empty(X.shape[1]), np.empty(X.shape[1])
    for j in range(X.shape[1]):
        k = built.forces.kinematics(X[:, j])
        chassis[j] = k["chassis_z_m"]
        travel[j] = built.forces.wheel_travel(k)[0]
    return chassis, travel


def _suspension_static_force(model, travel_m) -> np.ndarray:
    car = quarter_car_layout(model)
    rest = rest_state(model)
    D = np.asarray(travel_m, dtype=float)
    F = np.zeros(D.shape)
    for e in car.suspension_springs:
        F = F + np.asarray(e.rest_force(rest.deflections_m[e.name] + D), dtype=float)
    return F


def static_curve(model_or_params, travels_m=None, *, settle_s: float = 0.6,
                 time_step_s: float = DEFAULT_TIME_STEP_S) -> StaticComparison:
    """The seed's static test on the multibody model: chassis locked, the road stepped so that the
    wheel reaches ``travels_m`` (m from rest; default -80..+80 mm in 10 mm), each step settled for
    ``settle_s``; against the quarter car's static force at the travel reached."""
    model = as_quarter_car_model(model_or_params)
    car = quarter_car_layout(model)
    travels = np.linspace(-0.08, 0.08, 17) if travels_m is None else np.asarray(travels_m, dtype=float)
    built = build_wishbone_multibody(model, time_step_s=time_step_s)
    sim = Simulator(built.diagram)
    ctx = sim.get_mutable_context()
    built.set_rest(ctx)
    fixed_road(built, ctx, 0.0)
    plant_ctx = built.plant.GetMyMutableContextFromRoot(ctx)
    built.plant.GetJointByName("chassis_z").Lock(plant_ctx)
    tyre = car.tyre[0]
    m_u = model.masses_kg[model.body_index(car.unsprung)]
    g = model.gravity_m_s2
    expected = _suspension_static_force(model, travels)
    k_t = tyre.p["stiffness_n_per_m"]
    D0 = tyre.p["preload_compression_m"]
    t0 = time.perf_counter()
    sim.Initialize()
    reached, forces = [], []
    for D, F in zip(travels, expected):
        road = D + (F + m_u * g) / k_t - D0  # the road height that puts the wheel at D
        fixed_road(built, ctx, road)
        sim.AdvanceTo(ctx.get_time() + settle_s)
        x = built.plant.GetPositionsAndVelocities(plant_ctx)
        k, f = built.forces.element_forces(x, [road, 0.0])
        reached.append(built.forces.wheel_travel(k)[0])
        forces.append(f[-1] - m_u * g)
    reached = np.array(reached)
    return StaticComparison(reached, np.array(forces), _suspension_static_force(model, reached),
                            time.perf_counter() - t0)


def _run_road(model, road, time_step_s, log_period_s):
    built = build_wishbone_multibody(model, road, time_step_s=time_step_s, log_period_s=log_period_s)
    sim = Simulator(built.diagram)
    ctx = sim.get_mutable_context()
    built.set_rest(ctx)
    t0 = time.perf_counter()
    sim.AdvanceTo(road.duration_s)
    wall = time.perf_counter() - t0
    t, X = _state_series(built, ctx)
    chassis, travel = _travel_and_chassis(built, X)
    return t, chassis, travel, wall


def bump(model_or_params, amplitude_m: float = 0.05, *, duration_s: float = 5.0,
         time_step_s: float = DEFAULT_TIME_STEP_S, log_period_s: float = 2e-3) -> TimeComparison:
    """Seed 001's bump on both models: chassis displacement and wheel travel from rest."""
    model = as_quarter_car_model(model_or_params)
    road = BumpRoad(amplitude_m=amplitude_m, start_s=0.5, duration_s=duration_s, name=f"bump {amplitude_m * 1e3:g} mm")
    t, chassis, travel, wall = _run_road(model, road, time_step_s, log_period_s)
    t1 = time.perf_counter()
    rec = simulate_ride(model, road, log_period_s=log_period_s)
    qc_wall = time.perf_counter() - t1
    qc = {"chassis_m": np.interp(t, rec.t_s, rec.z_s_m), "travel_m": np.interp(t, rec.t_s, rec.travel_m)}
    return TimeComparison(t, {"chassis_m": chassis, "travel_m": travel}, qc, wall, qc_wall)


def _rms_ratio(t, chassis, wheel, t_from):
    w = t >= t_from - 1e-12
    a, b = chassis[w] - chassis[w].mean(), wheel[w] - wheel[w].mean()
    return float(np.sqrt(np.mean(a * a)) / np.sqrt(np.mean(b * b)))


def harmonic_point(model_or_params, frequency_hz: float = 1.5, amplitude_m: float = 0.01, *,
                   settle_periods: int = 12, record_periods: int = 4, time_step_s: float = DEFAULT_TIME_STEP_S,
                   log_period_s: float = 2e-3) -> HarmonicComparison:
    """A road sine on both models: RMS chassis / RMS wheel displacement (means removed) over the last
    ``record_periods`` whole periods."""
    model = as_quarter_car_model(model_or_params)
    T = (settle_periods + record_periods) / frequency_hz
    road = HarmonicRoad(amplitude_m=amplitude_m, frequency_hz=frequency_hz, duration_s=T, name="harmonic")
    t, chassis, travel, wall = _run_road(model, road, time_step_s, log_period_s)
    t_from = settle_periods / frequency_hz
    # the wheel's displacement: chassis + travel (both from rest)
    mb = _rms_ratio(t, chassis, chassis + travel, t_from)
    rec = simulate_ride(model, road, log_period_s=log_period_s)
    qc = _rms_ratio(rec.t_s, rec.z_s_m, rec.z_u_m, t_from)
    return HarmonicComparison(float(frequency_hz), float(amplitude_m), mb, qc, wall)


def crosscheck(model_or_params, *, time_step_s: float = DEFAULT_TIME_STEP_S, static: bool = True,
               bump_amplitude_m: float | None = 0.05, harmonic: tuple | None = (1.5, 0.01)) -> CrossCheck:
    """The three answers of the multibody model against the quarter car (see the module docstring)."""
    model = as_quarter_car_model(model_or_params)
    out = CrossCheck(model.name, time_step_s)
    if static:
        out.static = static_curve(model, time_step_s=time_step_s)
    if bump_amplitude_m is not None:
        out.bump = bump(model, bump_amplitude_m, time_step_s=time_step_s)
    if harmonic is not None:
        out.harmonic = harmonic_point(model, harmonic[0], harmonic[1], time_step_s=time_step_s)
    return out


__all__ = ["TOLERANCES", "CrossCheck", "StaticComparison", "TimeComparison", "HarmonicComparison", "static_curve",
           "bump", "harmonic_point", "crosscheck"]
