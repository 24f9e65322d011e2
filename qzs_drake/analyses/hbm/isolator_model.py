"""The base-excited isolator as a harmonic-balance model: a mass on a disk stack or a linear spring.

Equations (seed 000 Figs. 5-6, as ``qzs_drake.systems.disk_stack_plant``), x upward from the
unloaded configuration, D = x_b - x the stack compression:

    m x'' = -m g + F_spring(D) + sum_j F_damper,j(D, dD/dt, F_spring[, v])

Spring laws (one physics source, ``qzs_drake.physics``):

* :class:`StackSpring`: coned disks in series (any number, not necessarily identical).
  The massless nodes are solved at every time sample (vectorised Newton on the force
  equality P_1(s_1) = ... = P_N(s_N), sum s_i = D, from the previous solution at the same
  sample: the branch is followed, as the Drake plant follows it in time).  The stack
  stiffness is dF/dD = 1 / sum(1/k_i).  Identical monotone disks (h/t below the
  zero-stiffness ratio, e.g. seed 000) share D equally: s_i = D / N exactly.  A sample
  where the branch has no internally stable solution (the node would snap) makes
  :meth:`IsolatorModel.check_orbit` ask for the time-domain fallback.
* :class:`LinearSpring`: F = k D (the linear-spring rig of the measurement format).

Valid range: a compression below 0 (the stack would lift off its seat) or past flat
(sum of the cone heights) is outside the model and is reported by ``check_orbit``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from qzs_drake.analyses.hbm.damper_terms import terms_from_spec
from qzs_drake.analyses.hbm.model import ForceSamples, OrbitCheck, Signal


@dataclass
class LinearSpring:
    stiffness_n_per_m: float

    def force_and_stiffness(self, D):
        """(F (N), dF/dD (N/m), ok (bool per sample))."""
        D = np.asarray(D, dtype=float)
        return self.stiffness_n_per_m * D, np.full(D.shape, self.stiffness_n_per_m), np.ones(D.shape, bool)

    def static_deflection_m(self, load_n: float) -> float:
        return load_n / self.stiffness_n_per_m

    def valid_range_warnings(self, D) -> list:
        return [] if np.min(D) >= 0.0 else [
            f"spring compression below 0 (min {np.min(D) * 1e3:.4g} mm): the mass lifts off the spring"]


class StackSpring:
    """A ``DiskStack`` evaluated on arrays of compressions, node solved per sample (see module)."""

    def __init__(self, stack, equilibrium: str = "lowest", tolerance_n: float = 1e-9):
        self.stack = stack
        self.disks = stack.disks
        self.n = len(stack.disks)
        self.equilibrium = equilibrium
        self._tol = tolerance_n * max(1.0, abs(float(self.disks[0].force_n(self.disks[0].cone_height_m))))
        first = self.disks[0]
        self.symmetric = all(d == first for d in self.disks) and not first.stationary_deflections_m()
        self._memo: dict = {}  # number of samples -> last disk deflections (N, n)
        self.flat_m = sum(d.cone_height_m for d in self.disks)

    def static_deflection_m(self, load_n: float) -> float:
        stable = self.stack.stable_equilibria_for_load(load_n)
        st = stable[0] if self.equilibrium == "lowest" else stable[-1]
        self._static_split = np.asarray(st.disk_deflections_m)
        return st.total_deflection_m

    def _start(self, D):
        """A first split per sample: follow the branch sample by sample from the static split."""
        prev = getattr(self, "_static_split", None)
        out = np.empty((D.size, self.n))
        for j, Dj in enumerate(D):
            st, _ = self.stack.track_state(float(Dj), None if prev is None else list(prev))
            out[j] = st.disk_deflections_m
            prev = out[j]
        return out

    def split(self, D):
        """Disk deflections (N, n) and a per-sample flag: internally stable solution found."""
        D = np.asarray(D, dtype=float)
        if self.n == 1:
            return D[:, None], np.ones(D.shape, bool)
        if self.symmetric:
            return np.repeat(D[:, None] / self.n, self.n, axis=1), np.ones(D.shape, bool)
        s = self._memo.get(D.size)
        if s is None:
            s = self._start(D)
        s = s.copy()
        s[:, -1] = D - s[:, :-1].sum(axis=1)
        disks = self.disks
        ok = np.zeros(D.shape, bool)
        for _ in range(25):
            f = np.stack([d.force_n(s[:, i]) for i, d in enumerate(disks)], axis=1)
            k = np.stack([d.stiffness_n_per_m(s[:, i]) for i, d in enumerate(disks)], axis=1)
            r = f[:, :-1] - f[:, -1:]
            if np.max(np.abs(r)) <= self._tol:
                break
            if self.n == 2:
                step = r[:, 0] / (k[:, 0] + k[:, 1])
                s[:, 0] -= step
            else:
                J = np.einsum("ti,ij->tij", k[:, :-1], np.eye(self.n - 1)) + k[:, -1, None, None]
                s[:, :-1] -= np.linalg.solve(J, r[..., None])[..., 0]
            s[:, -1] = D - s[:, :-1].sum(axis=1)
        k = np.stack([d.stiffness_n_per_m(s[:, i]) for i, d in enumerate(disks)], axis=1)
        f = np.stack([d.force_n(s[:, i]) for i, d in enumerate(disks)], axis=1)
        converged = np.max(np.abs(f[:, :-1] - f[:, -1:]), axis=1) <= 1e3 * self._tol
        if self.n == 2:
            stable = k[:, 0] + k[:, 1] > 0.0
        else:
            J = np.einsum("ti,ij->tij", k[:, :-1], np.eye(self.n - 1)) + k[:, -1, None, None]
            stable = np.all(np.linalg.eigvalsh(J) > 0.0, axis=1)
        ok = converged & stable
        if np.all(ok):
            self._memo[D.size] = s
        return s, ok

    def snaps_along(self, D) -> int:
        """How many times the node snaps going once round the closed orbit of compressions ``D``
        (branch tracking sample by sample, ``DiskStack.track_state``, after one settling lap)."""
        if self.n == 1 or self.symmetric:
            return 0
        prev = list(self.split(D)[0][0])
        snaps = 0
        for lap in range(2):
            for Dj in list(D[1:]) + [D[0]]:
                st, snapped = self.stack.track_state(float(Dj), prev)
                prev = list(st.disk_deflections_m)
                snaps += int(snapped and lap == 1)
        return snaps

    def force_and_stiffness(self, D):
        if self.symmetric:  # identical monotone disks: s_i = D / n, k_series = k(D / n) / n
            s = np.asarray(D, dtype=float) / self.n
            d = self.disks[0]
            return d.force_n(s), d.stiffness_n_per_m(s) / self.n, np.ones(s.shape, bool)
        s, ok = self.split(D)
        last = self.disks[-1]
        F = last.force_n(s[:, -1])
        k = np.stack([d.stiffness_n_per_m(s[:, i]) for i, d in enumerate(self.disks)], axis=1)
        with np.errstate(divide="ignore"):
            ks = 1.0 / np.sum(1.0 / k, axis=1)
        ks = np.where(np.any(k == 0.0, axis=1), 0.0, ks)
        return F, ks, ok

    def valid_range_warnings(self, D) -> list:
        out = []
        if np.min(D) < 0.0:
            out.append(f"stack compression below 0 (min {np.min(D) * 1e3:.4g} mm): the stack would lift "
                       f"off its seat, outside the model")
        if np.max(D) > self.flat_m:
            out.append(f"stack compression past flat (max {np.max(D) * 1e3:.4g} mm > {self.flat_m * 1e3:.4g} mm): "
                       f"outside the Almen-Laszlo model's range")
        return out


@dataclass
class IsolatorModel:
    """Mass ``mass_kg`` on ``spring`` (StackSpring or LinearSpring) with damper terms, base-excited.

    Signals: base acceleration in, mass acceleration (kinematic) out, as the stepped-sine rig
    (``qzs_drake.analyses.disk_stack_rig``)."""

    spring: object
    mass_kg: float
    gravity_m_s2: float = 9.81
    dampers: list = field(default_factory=list)
    name: str = "isolator"

    n_dof: int = 1
    input_signal: Signal = Signal("excitation", 0, 2, "base_acc_m_s2")
    output_signal: Signal = Signal("dof", 0, 2, "mass_acc_m_s2")

    @property
    def mass_matrix(self):
        return np.array([[self.mass_kg]])

    def static_state(self):
        return np.array([-self.spring.static_deflection_m(self.mass_kg * self.gravity_m_s2)])

    def forces(self, q, qdot, xb, vb) -> ForceSamples:
        x, v = q[:, 0], qdot[:, 0]
        D, Dd = xb - x, vb - v
        Fs, ks, _ = self.spring.force_and_stiffness(D)
        kin = {"D": D, "Ddot": Dd, "F_spring": Fs, "v": v}
        F = Fs - self.mass_kg * self.gravity_m_s2
        dD = ks  # dF/dD (total, through F_spring)
        dDd = 0.0
        dv = 0.0
        for term in self.dampers:
            f, p = term.evaluate(kin)
            F = F + f
            if "D" in p:
                dD = dD + p["D"]
            if "F_spring" in p:
                dD = dD + p["F_spring"] * ks
            if "Ddot" in p:
                dDd = dDd + p["Ddot"]
            if "v" in p:
                dv = dv + p["v"]
        if np.ndim(dDd) == 0:
            dDd = np.full(D.shape, float(dDd))
        if np.ndim(dv) == 0:
            dv = np.full(D.shape, float(dv))
        return ForceSamples(F[:, None], -dD[:, None, None], (dv - dDd)[:, None, None], dD[:, None], dDd[:, None])

    def check_orbit(self, q, qdot, xb, vb) -> OrbitCheck:
        D = xb - q[:, 0]
        check = OrbitCheck(self.spring.valid_range_warnings(D))
        if isinstance(self.spring, StackSpring) and self.spring.n > 1:
            _, ok = self.spring.split(D)
            snaps = self.spring.snaps_along(D)
            if snaps:
                check.fallback = True
                check.warnings.append(f"the node snaps {snaps} time(s) per period on this orbit: harmonic "
                                      f"balance does not apply, time-domain fallback")
            elif not np.all(ok):
                check.fallback = True
                check.warnings.append(
                    f"the node would snap on this orbit ({int(np.sum(~ok))} of {ok.size} samples have no "
                    f"internally stable solution on the branch): harmonic balance does not apply, time-domain "
                    f"fallback")
        return check


def disk_stack_model(params, dampers=None, equilibrium: str = "lowest") -> IsolatorModel:
    """The model of a ``DiskStackParameters`` (``load_disk_stack_parameters``); ``dampers``: a list of
    :class:`~qzs_drake.analyses.hbm.damper_terms.DamperTerm` replacing the declared damping."""
    terms = terms_from_spec(params.damping, params.mass_kg, params.gravity_m_s2) if dampers is None else list(dampers)
    return IsolatorModel(StackSpring(params.stack, equilibrium), params.mass_kg, params.gravity_m_s2, terms,
                         name=params.name)


def linear_spring_model(stiffness_n_per_m, mass_kg, gravity_m_s2=9.81, dampers=(), name="linear spring"):
    """The linear-spring rig (``qzs_drake.systems.linear_spring_plant.LinearSpringPlant``) with damper terms."""
    return IsolatorModel(LinearSpring(float(stiffness_n_per_m)), float(mass_kg), float(gravity_m_s2),
                         list(dampers), name=name)
