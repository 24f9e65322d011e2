"""The model being calibrated, and its Drake simulation driven by the measured base motion.

``ModelSpec`` is everything the loop can change: mass, stack (or linear spring), viscous c,
Coulomb mu (F_c = mu m g, seed 000 Fig. 5), DIN EN 16984 edge friction w, quadratic c2,
and the sensor delay.  ``simulate_run`` builds the diagram

    TrajectorySource (measured base motion, C++) --base_motion--> DiskStackPlant | LinearSpringPlant
          plant --stack_kinematics--> CombinedDamper --force--> plant.external_force

(two Python blocks: the plant and one damper; wired by ``diagrams.disk_stack``) and
integrates it with Drake's error-controlled RK5.  One diagram and Simulator per run are
reused across simulations (``simulation.RunEngine``): the damping parameters are Drake
numeric parameters in the Context, so only a new plant (mass, stack, spring) rebuilds it.  The record's samples are not logged (that would force a step per
sample); the integrator's dense output (Hermite) gives the state at the record's own
times, and the model's outputs there follow algebraically (the plant's own equations:
``mass_acceleration = (F_spring + F_damper) / m - g``).  The sensor delay is the
relation of :class:`qzs_drake.systems.sensor_delay.SensorDelay`, y(t_k) = u(t_k - delay),
evaluated on that trajectory.

Input.  Acceleration records: the measured base acceleration is played back
(``integrate_measured_acceleration``: exact integration of the piecewise-linear samples,
drift removed), preceded by a run-in of the record's periodic part (its harmonic fit).
Displacement records: the base displacement's harmonic fit (differentiating laser noise
twice would swamp the input with noise; what is not periodic at f is dropped).

Initial state.  The record's periodic relative motion z = x_b - x (harmonic fits of the
measured channels) gives the relative position and velocity at the start of the
run-in; the mean compression is the model's static deflection.  The run-in (five
viscous time constants 2 m / c, 1 to 3 s, whole periods) then lets the model settle into
its own periodic steady state under the measured input's periodic part, so the
prediction starts in steady state whether or not the model matches the data.
"""

from __future__ import annotations

from qzs_drake.errors import ComputationError

import math
from dataclasses import dataclass, field, replace

import numpy as np

from qzs_drake.physics.disk_stack import DiskStack
from qzs_drake.analyses.calibration.stack_force import stack_force_n
from qzs_drake.systems.absolute_damper import absolute_force_law
from qzs_drake.systems.combined_damper import combined_force_law
from qzs_drake.systems.linear_spring_plant import polynomial_spring_force
from qzs_drake.systems.dampers import DEFAULT_VELOCITY_SCALE_M_S

MAX_RUN_IN_S = 3.0
MIN_RUN_IN_S = 1.0
DEFAULT_ACCURACY = 1e-8


class SimulationError(ComputationError):
    """The model could not be simulated for a run: the message says which run, when and why."""


# --------------------------------------------------------------------- model
@dataclass(frozen=True)
class ModelSpec:
    """A model of the rig.  SI: kg, m/s^2, N/m, N s/m, N s^2/m^2, s."""

    mass_kg: float
    gravity_m_s2: float = 9.81
    stack: DiskStack | None = None
    linear_stiffness_n_per_m: float | None = None
    c_n_s_per_m: float = 0.0
    mu: float = 0.0  # Coulomb: friction force = mu * mass * g
    edge_friction: float = 0.0  # DIN EN 16984 edge friction factor w
    c2_n_s2_per_m2: float = 0.0
    delay_s: float = 0.0  # the mass channel lags the base channel by this
    velocity_scale_m_s: float = DEFAULT_VELOCITY_SCALE_M_S
    # acts_on "absolute": between the mass and the ground, on the mass velocity (AbsoluteDamper)
    c_abs_n_s_per_m: float = 0.0
    friction_abs_n: float = 0.0
    c2_abs_n_s2_per_m2: float = 0.0
    sensor_gain: float = 1.0  # the mass channel reads this factor times the true signal
    # nonlinear_stiffness of a spring declared linear: F = k D + k2 D^2 + k3 D^3 (PolynomialSpringPlant)
    k2_n_per_m2: float = 0.0
    k3_n_per_m3: float = 0.0
    _cache: dict = field(default_factory=dict, compare=False, repr=False, hash=False)

    def __post_init__(self):
        if (self.stack is None) == (self.linear_stiffness_n_per_m is None):
            raise ValueError("ModelSpec: give exactly one of stack or linear_stiffness_n_per_m")
        for name in ("mass_kg", "velocity_scale_m_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"ModelSpec.{name}: must be finite and > 0, got {float(v)!r}")
        for name in ("c_n_s_per_m", "mu", "edge_friction", "c2_n_s2_per_m2", "c_abs_n_s_per_m", "friction_abs_n",
                     "c2_abs_n_s2_per_m2"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"ModelSpec.{name}: must be finite and >= 0, got {float(v)!r}")
        if self.edge_friction >= 1.0:
            raise ValueError(f"ModelSpec.edge_friction: must be < 1, got {self.edge_friction!r}")
        if not (math.isfinite(self.sensor_gain) and self.sensor_gain > 0):
            raise ValueError(f"ModelSpec.sensor_gain: must be finite and > 0, got {self.sensor_gain!r}")
        if not math.isfinite(self.delay_s):
            raise ValueError(f"ModelSpec.delay_s: must be finite, got {self.delay_s!r}")

    def with_(self, **changes) -> "ModelSpec":
        # the stack's tabulated loading path depends on the stack only: keep it if unchanged
        keep = {"table": self._cache["table"]} if "stack" not in changes and "table" in self._cache else {}
        return replace(self, _cache=keep, **changes)

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_cache"] = {}
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)

    @property
    def coulomb_force_n(self) -> float:
        return self.mu * self.mass_kg * self.gravity_m_s2

    @property
    def damper_parameters(self) -> tuple:
        """Parameters of CombinedDamper / combined_force_law, in its order."""
        return (self.c_n_s_per_m, self.coulomb_force_n, self.edge_friction, self.c2_n_s2_per_m2,
                self.velocity_scale_m_s)

    @property
    def has_damping(self) -> bool:
        return any(self.damper_parameters[:4])

    @property
    def absolute_damper_parameters(self) -> tuple:
        """Parameters of AbsoluteDamper / absolute_force_law, in its order."""
        return (self.c_abs_n_s_per_m, self.friction_abs_n, self.c2_abs_n_s2_per_m2, self.velocity_scale_m_s)

    @property
    def has_absolute_damping(self) -> bool:
        return any(self.absolute_damper_parameters[:3])

    # ----------------------------------------------------------- forces
    def spring_force_n(self, D_m, with_stiffness: bool = False):
        """Elastic force of the stack / spring (N) at compressions D (m), vectorised.

        ``with_stiffness``: (force, tangent stiffness N/m).
        """
        D = np.asarray(D_m, dtype=float)
        if self.stack is None:
            k, k2, k3 = self.linear_stiffness_n_per_m, self.k2_n_per_m2, self.k3_n_per_m3
            F = polynomial_spring_force((k, k2, k3), D)
            return (F, k + (2.0 * k2 + 3.0 * k3 * D) * D) if with_stiffness else F
        return stack_force_n(self.stack, D, self._cache, with_stiffness)

    def damping_force_n(self, D_m, Ddot_m_s, spring_force_n, mass_velocity_m_s=None) -> np.ndarray:
        """Force of the CombinedDamper and the AbsoluteDamper (N, on the mass, upward), vectorised.

        ``mass_velocity_m_s``: the mass's own velocity (needed when the model has absolute damping)."""
        F = combined_force_law(np.tanh, self.damper_parameters, np.asarray(D_m), np.asarray(Ddot_m_s),
                               np.asarray(spring_force_n))
        if self.has_absolute_damping:
            if mass_velocity_m_s is None:
                raise ValueError("ModelSpec.damping_force_n: absolute damping needs the mass velocity")
            F = F + absolute_force_law(np.tanh, self.absolute_damper_parameters, np.asarray(mass_velocity_m_s))
        return F

    def static_deflection_m(self) -> float:
        """Compression at static equilibrium under gravity (lowest stable one for a stack)."""
        load = self.mass_kg * self.gravity_m_s2
        if self.stack is None:
            D = load / self.linear_stiffness_n_per_m
            if self.k2_n_per_m2 or self.k3_n_per_m3:  # Newton from the linear answer, on a rising branch
                for _ in range(60):
                    F, k = self.spring_force_n(np.array([D]), with_stiffness=True)
                    if not k[0] > 0:
                        raise ValueError(f"the polynomial spring has no stable equilibrium under {load:.4g} N")
                    step = (F[0] - load) / k[0]
                    D -= step
                    if abs(step) < 1e-15 + 1e-12 * abs(D):
                        break
                else:
                    raise ValueError(f"the polynomial spring has no equilibrium under {load:.4g} N")
            return D
        if "static" not in self._cache:
            self._cache["static"] = self.stack.stable_equilibria_for_load(load)[0].total_deflection_m
        return self._cache["static"]

    def tangent_stiffness_n_per_m(self, D_m: float) -> float:
        return float(self.spring_force_n(np.array([D_m]), with_stiffness=True)[1][0])

    def run_in_s(self, frequency_hz: float) -> float:
        """Five viscous time constants 2 m / c, within [1, 3] s, rounded up to whole periods."""
        c = self.c_n_s_per_m + self.c_abs_n_s_per_m
        tau = 2.0 * self.mass_kg / c if c > 0 else math.inf
        seconds = min(MAX_RUN_IN_S, max(MIN_RUN_IN_S, 5.0 * tau))
        return math.ceil(seconds * frequency_hz - 1e-9) / frequency_hz

