"""The quarter car of seed 001 as harmonic-balance models: hub-driven and road-driven.

Forces come from the Drake suspension element itself (``suspension_from_params``:
``wheel_force_n`` and ``wheel_rate_n_per_m`` evaluate the exact oblique-spring law,
``ObliqueSpringMechanism.force_n``, or the linear strut, on whole arrays), so the HB model
and the Drake plant share one force law.

* :class:`HubDrivenModel` (seed 001 Sec. 6, ``HubDrivenSprungMass``): the wheel hub's motion
  y = A sin(omega t) is imposed; q = [z_s] from static equilibrium; travel d = y - z_s;
  m_s z_s'' = F_wheel(d, d') - m_s g.  Signals: hub displacement in, chassis displacement out
  (as ``quarter_car_rig(excitation="hub")``).
* :class:`RoadDrivenModel` (``QuarterCarPlant``): q = [z_s, z_u], road z_r = A sin(omega t);
  tyre compression c = c_0 + z_r - z_u; the unilateral tyre max(0, k_t c + c_t c') is
  smoothed, F_t = (u + sqrt(u^2 + eps^2)) / 2 with u = k_t c + c_t c' and eps =
  ``contact_smoothing`` x the static tyre load (default 1e-3), so HB's Newton and Floquet
  see a smooth law; in contact it equals the plant's force to eps^2 / (4 u).  A lift-off
  converges slowly in H: such rows say so (``check_orbit``) and carry the H check.
  Signals: wheel displacement in, chassis displacement out (as ``quarter_car_rig(excitation="road")``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.hbm.model import ForceSamples, OrbitCheck, Signal
from qzs_drake.systems.suspension_elements import suspension_from_params


def _travel_warnings(params, d) -> list:
    out = []
    limit = params.wheel_travel_limit_m
    if np.max(np.abs(d)) > limit:
        out.append(f"wheel travel {np.max(np.abs(d)) * 1e3:.4g} mm beyond the travel limit "
                   f"{limit * 1e3:.4g} mm: outside the model (no bump stops)")
    return out


@dataclass
class HubDrivenModel:
    params: object
    signal: str = "displacement"
    element: object = None
    name: str = ""
    n_dof: int = 1

    def __post_init__(self):
        self.element = self.element or suspension_from_params(self.params)
        self.name = self.name or self.params.name
        der = 0 if self.signal == "displacement" else 2
        self.input_signal = Signal("excitation", 0, der, f"wheel_{self.signal}")
        self.output_signal = Signal("dof", 0, der, f"chassis_{self.signal}")
        self._wd = self.element.wheel_damping_n_s_per_m

    @property
    def mass_matrix(self):
        return np.array([[self.params.sprung_mass_kg]])

    def static_state(self):
        return np.zeros(1)

    def forces(self, q, qdot, xb, vb) -> ForceSamples:
        d, dd = xb - q[:, 0], vb - qdot[:, 0]
        F = self.element.wheel_force_n(d, dd) - self.params.sprung_mass_kg * self.params.gravity_m_s2
        kr = self.element.wheel_rate_n_per_m(d)
        c = np.full(d.shape, self._wd)
        return ForceSamples(F[:, None], -kr[:, None, None], -c[:, None, None], kr[:, None], c[:, None])

    def check_orbit(self, q, qdot, xb, vb) -> OrbitCheck:
        return OrbitCheck(_travel_warnings(self.params, xb - q[:, 0]))


@dataclass
class RoadDrivenModel:
    params: object
    signal: str = "displacement"
    contact_smoothing: float = 1e-3
    element: object = None
    name: str = ""
    n_dof: int = 2

    def __post_init__(self):
        p = self.params
        self.element = self.element or suspension_from_params(p)
        self.name = self.name or p.name
        der = 0 if self.signal == "displacement" else 2
        self.input_signal = Signal("dof", 1, der, f"wheel_{self.signal}")
        self.output_signal = Signal("dof", 0, der, f"chassis_{self.signal}")
        self._wd = self.element.wheel_damping_n_s_per_m
        self.static_tyre_force_n = (p.sprung_mass_kg + p.unsprung_mass_kg) * p.gravity_m_s2
        self.static_tyre_compression_m = self.static_tyre_force_n / p.tyre_stiffness_n_per_m
        self._eps = self.contact_smoothing * self.static_tyre_force_n

    @property
    def mass_matrix(self):
        return np.diag([self.params.sprung_mass_kg, self.params.unsprung_mass_kg])

    def static_state(self):
        return np.zeros(2)

    def tyre_force_n(self, road_m, road_rate_m_s, z_u_m, v_u_m_s):
        """Smoothed unilateral tyre force (N) and its slope d F_t / d u (see the module docstring)."""
        p = self.params
        u = p.tyre_stiffness_n_per_m * (self.static_tyre_compression_m + road_m - z_u_m) \
            + p.tyre_damping_n_s_per_m * (road_rate_m_s - v_u_m_s)
        root = np.sqrt(u * u + self._eps ** 2)
        return 0.5 * (u + root), 0.5 * (1.0 + u / root), u

    def forces(self, q, qdot, xb, vb) -> ForceSamples:
        p = self.params
        zs, zu, vs, vu = q[:, 0], q[:, 1], qdot[:, 0], qdot[:, 1]
        d, dd = zu - zs, vu - vs
        Fs = self.element.wheel_force_n(d, dd)
        kr = self.element.wheel_rate_n_per_m(d)
        Ft, slope, _ = self.tyre_force_n(xb, vb, zu, vu)
        g = p.gravity_m_s2
        N = len(zs)
        F = np.column_stack([Fs - p.sprung_mass_kg * g, Ft - Fs - p.unsprung_mass_kg * g])
        kt, ct = p.tyre_stiffness_n_per_m * slope, p.tyre_damping_n_s_per_m * slope
        dq = np.empty((N, 2, 2))
        dq[:, 0, 0], dq[:, 0, 1] = -kr, kr
        dq[:, 1, 0], dq[:, 1, 1] = kr, -kr - kt
        dqd = np.empty((N, 2, 2))
        dqd[:, 0, 0], dqd[:, 0, 1] = -self._wd, self._wd
        dqd[:, 1, 0], dqd[:, 1, 1] = self._wd, -self._wd - ct
        zero = np.zeros(N)
        return ForceSamples(F, dq, dqd, np.column_stack([zero, kt]), np.column_stack([zero, ct]))

    def check_orbit(self, q, qdot, xb, vb) -> OrbitCheck:
        check = OrbitCheck(_travel_warnings(self.params, q[:, 1] - q[:, 0]))
        _, _, u = self.tyre_force_n(xb, vb, q[:, 1], qdot[:, 1])
        if np.min(u) < 0.0:
            check.warnings.append(f"the tyre lifts off ({np.mean(u < 0) * 100:.3g} % of the period; smoothed "
                                  f"contact): harmonics converge slowly here, see h_change_db")
        return check
