"""The base-excited isolator as a harmonic-balance model: a mass on a disk stack or a linear spring.

Equations (seed 000 Figs. 5-6, as ``qzs_drake.systems.disk_stack_plant``), x upward from the
unloaded configuration, D = x_b - x the stack compression:

    m x'' = -m g + F_spring(D) + sum_j F_damper,j(D, dD/dt, F_spring[, v])

Spring laws (one physics source, ``qzs_drake.physics``):

* :class:`StackSpring`: coned disks in series (any number, not necessarily identical), with
  the plant's physics: every disk's Almen-Laszlo law plus its seat contact past
  ``stop_deflection_m`` (``ConedDisk.force_with_stop_n``, F = k_c p^2 / (p + w)), and
  lift-off (``physics.disk_stack.stack_force_on_mass_n``: for D <= 0, or a tensile elastic
  force, the stack force on the mass is 0 and so is its derivative).  The massless nodes
  are solved at every time sample: two disks by ``TwoDiskNode.solve`` (closed-form cubic,
  contacts by safeguarded Newton, the stable root nearest the branch's previous solution),
  more disks by vectorised Newton on the force equality P_1(s_1) = ... = P_N(s_N),
  sum s_i = D (contacts included), finished by ``DiskStack.track_state`` where it fails.
  The branch is followed from the previous solution at the same sample, as the Drake plant
  follows it in time.  The stack stiffness is dF/dD = 1 / sum(1/k_i) (k_i with the contact).
  Identical monotone disks (h/t below the zero-stiffness ratio, e.g. seed 000) share D
  equally: s_i = D / N exactly.  A sample where the branch has no internally stable
  solution (the node would snap) makes :meth:`IsolatorModel.check_orbit` ask for the
  time-domain fallback.
* :class:`LinearSpring`: F = k D (the linear-spring rig of the measurement format).

Valid range.  Past flat (sum of the cone heights) but short of the seats the model is the
Almen-Laszlo extrapolation the seed uses: a warning, still harmonic balance.  An orbit
that presses a disk onto its seat (k_c ~ 2e11 N/m for the seed disk) or lifts off (the
force has a kink at D = 0) has a force too stiff or non-smooth for the Fourier series to
converge in H: ``check_orbit`` says so (``converges_in_h`` False, a warning naming the seat
or the lift-off) and asks for the time-domain fallback (the Drake stepped sine).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from qzs_drake.analyses.hbm.damper_terms import terms_from_spec
from qzs_drake.analyses.hbm.model import ForceSamples, OrbitCheck, Signal
from qzs_drake.physics.disk_stack import stack_force_on_mass_n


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
    """A ``DiskStack`` evaluated on arrays of compressions, node solved per sample (see module).

    The same physics as the Drake plant (``qzs_drake.systems.disk_stack_plant``): every disk's
    law with its seat contact (``ConedDisk.force_with_stop_n``), the node solved by
    ``TwoDiskNode.solve`` (two disks) or Newton on the force equality with the contacts, finished
    by ``DiskStack.track_state`` where it fails (more disks), and lift-off applied on top by
    ``stack_force_on_mass_n`` (for D <= 0 or a tensile elastic force the stack force is 0)."""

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
        #: deflection (m) of each disk at which it meets its seat (``ConedDisk.stop_deflection_m``)
        self.stops_m = np.array([d.stop_deflection_m for d in self.disks])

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

    def _disk_laws(self, s):
        """Forces (N) and tangent stiffnesses (N/m), (N, n), of every disk with its seat contact."""
        laws = [_disk_law(d, s[:, i]) for i, d in enumerate(self.disks)]
        return np.stack([f for f, _ in laws], axis=1), np.stack([k for _, k in laws], axis=1)

    def _split_two(self, D):
        """Two disks: ``TwoDiskNode.solve`` (closed-form cubic, contacts), from the branch (memo)."""
        prev = None
        if not self.stack.has_unique_split:
            s = self._memo.get(D.size)
            prev = (s if s is not None else self._start(D))[:, 1]
        sol = self.stack.node.solve(D, prev)
        s = np.stack([sol.top_deflection_m, sol.node_deflection_m], axis=1)
        ok = np.asarray(sol.internally_stable, bool)
        if not self.stack.has_unique_split and np.all(ok):
            self._memo[D.size] = s
        return s, ok

    def _split_many(self, D):
        """More disks: vectorised Newton on P_i(s_i) = P_N(s_N) (contacts included) from the branch;
        samples where it does not converge are finished by ``DiskStack.track_state``."""
        s = self._memo.get(D.size)
        if s is None:
            s = self._start(D)
        prev = s.copy()
        s = s.copy()
        s[:, -1] = D - s[:, :-1].sum(axis=1)
        n = self.n
        with np.errstate(all="ignore"):
            for _ in range(25):
                f, k = self._disk_laws(s)
                r = f[:, :-1] - f[:, -1:]
                if not np.all(np.isfinite(r)) or np.max(np.abs(r)) <= self._tol:
                    break
                J = np.einsum("ti,ij->tij", k[:, :-1], np.eye(n - 1)) + k[:, -1, None, None]
                try:
                    s[:, :-1] -= np.linalg.solve(J, r[..., None])[..., 0]
                except np.linalg.LinAlgError:
                    break
                s[:, -1] = D - s[:, :-1].sum(axis=1)
            f, k = self._disk_laws(s)
            bad = ~(np.isfinite(s).all(axis=1) & (np.max(np.abs(f[:, :-1] - f[:, -1:]), axis=1) <= 1e3 * self._tol))
        for j in np.flatnonzero(bad):
            st, _ = self.stack.track_state(float(D[j]), list(prev[j]))
            s[j] = st.disk_deflections_m
        f, k = self._disk_laws(s)
        J = np.einsum("ti,ij->tij", k[:, :-1], np.eye(n - 1)) + k[:, -1, None, None]
        ok = np.all(np.linalg.eigvalsh(J) > 0.0, axis=1)
        if np.all(ok):
            self._memo[D.size] = s
        return s, ok

    def split(self, D):
        """Disk deflections (N, n) of the bonded stack and a per-sample flag: internally stable
        solution found."""
        D = np.asarray(D, dtype=float)
        if self.n == 1:
            return D[:, None], np.ones(D.shape, bool)
        if self.symmetric:
            return np.repeat(D[:, None] / self.n, self.n, axis=1), np.ones(D.shape, bool)
        return self._split_two(D) if self.n == 2 else self._split_many(D)

    def snaps_along(self, D) -> int:
        """How many times the node snaps going once round the closed orbit of compressions ``D``
        (branch tracking sample by sample, ``DiskStack.track_state``, after one settling lap)."""
        if self.n == 1 or self.symmetric or self.stack.has_unique_split:
            return 0
        prev = list(self.split(D)[0][0])
        snaps = 0
        for lap in range(2):
            for Dj in list(D[1:]) + [D[0]]:
                st, snapped = self.stack.track_state(float(Dj), prev)
                prev = list(st.disk_deflections_m)
                snaps += int(snapped and lap == 1)
        return snaps

    def bonded_force_and_stiffness(self, D):
        """The bonded stack (no lift-off): (F (N), dF/dD (N/m) = 1 / sum(1/k_i), ok)."""
        D = np.asarray(D, dtype=float)
        if self.symmetric:  # identical monotone disks: s_i = D / n, k_series = k(D / n) / n
            f, k = _disk_law(self.disks[0], D / self.n)
            return f, k / self.n, np.ones(D.shape, bool)
        s, ok = self.split(D)
        f, k = self._disk_laws(s)
        with np.errstate(divide="ignore"):
            ks = 1.0 / np.sum(1.0 / k, axis=1)
        ks = np.where(np.any(k == 0.0, axis=1), 0.0, ks)
        return f[:, -1], ks, ok

    def force_and_stiffness(self, D):
        """(F (N) on the mass, dF/dD (N/m), ok): the bonded force, or 0 once lifted off
        (``stack_force_on_mass_n``; its derivative is 0 there)."""
        D = np.asarray(D, dtype=float)
        F_el, ks, ok = self.bonded_force_and_stiffness(D)
        if D.size and np.min(D) > 0.0 and np.min(F_el) > 0.0:  # in contact everywhere: F_el unchanged
            return F_el, ks, ok
        F = stack_force_on_mass_n(D, F_el)
        return F, np.where(F > 0.0, ks, 0.0), ok

    def contact_warnings(self, D) -> list:
        """Warnings for an orbit of compressions ``D`` that meets a seat or lifts off: there the force
        law is extremely stiff (k_c) or non-smooth, and harmonic balance does not converge in H."""
        D = np.asarray(D, dtype=float)
        F_el, _, _ = self.bonded_force_and_stiffness(D)
        s = self.split(D)[0]
        out = []
        for i, d in enumerate(self.disks):
            peak = float(np.max(s[:, i]))
            if peak > self.stops_m[i]:
                out.append(f"disk {i + 1} meets its seat on this orbit (deflection up to {peak * 1e3:.4g} mm, "
                           f"{(peak - self.stops_m[i]) * 1e6:.3g} um past its stop at {self.stops_m[i] * 1e3:.4g} mm; "
                           f"seat contact stiffness "
                           f"{d.contact_stiffness_n_per_m:.3g} N/m): harmonic balance does not converge in H, "
                           f"time-domain fallback")
        lifted = stack_force_on_mass_n(D, F_el) <= 0.0
        if np.any(lifted):
            out.append(f"the stack lifts off on this orbit (compression down to {np.min(D) * 1e3:.4g} mm, "
                       f"{int(np.sum(lifted))} of {D.size} samples with no stack force): the force is "
                       f"non-smooth, harmonic balance does not converge in H, time-domain fallback")
        return out

    def valid_range_warnings(self, D) -> list:
        """The stepped sine's range checks (``qzs_drake.analyses.validity.disk_stack_warnings``: the
        stack's usable stroke is flat plus one cone height), on the compression record; lift-off
        (D < 0) and the seats are flagged by ``check_orbit`` itself."""
        from qzs_drake.analyses.validity import disk_stack_warnings

        return disk_stack_warnings(self.stack, np.maximum(np.asarray(D, dtype=float), 0.0))


def _disk_law(disk, s):
    """(F (N), dF/ds (N/m)) of ``disk`` with its seat contact at the deflections ``s`` (array, m):
    ``force_with_stop_n`` and ``stiffness_with_stop_n_per_m``, or -- where no sample reaches the
    stop, so the contact term is exactly 0 -- the plain law (the plant's contact-free path)."""
    if s.size and np.max(s) <= disk.stop_deflection_m:
        return disk.force_n(s), disk.stiffness_n_per_m(s)
    return disk.force_with_stop_n(s), disk.stiffness_with_stop_n_per_m(s)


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
        if isinstance(self.spring, StackSpring):
            contact = self.spring.contact_warnings(D)
            if contact:  # a seat or lift-off: no convergence in H, the time domain answers
                check.fallback, check.converges_in_h = True, False
                check.warnings.extend(contact)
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
