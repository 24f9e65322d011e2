"""A stack of coned disks in series: the massless nodes between them, solved exactly.

Coordinates (seed 000, corrected in ../shared/notes/seed-digest.md): x upward, from the
unloaded configuration.  Disks are listed top (mass side) first.  The stack's total
compression is ``D = x_base - x_mass``; disk i is compressed by ``s_i`` with
``sum(s_i) = D``.  Every disk carries the same force (the nodes are massless):

    P_1(s_1) = P_2(s_2) = ... = P_N(s_N) = F                       (seed 000, Fig. 6)

Stability.  With the potential V = sum U_i(s_i):

* under displacement control of D (the mass held), a configuration is *internally
  stable* when the Hessian of V in the free coordinates s_1..s_{N-1} is positive
  definite: J = diag(k_1..k_{N-1}) + k_N 1 1^T;
* under a dead load F (the mass free, statics), it is stable when every disk's tangent
  stiffness k_i is positive (the Hessian in s_1..s_N is diag(k_i)).  This is the
  digest's rule: "both disks must have positive tangent stiffness for the split to be
  stable; otherwise one disk snaps ahead of the other".

The stack stiffness seen by the mass is dF/dD = 1 / sum(1/k_i).

End stops (issue 8 point 5).  Every force and stiffness here is the disk's law with its
seat contact (:meth:`ConedDisk.force_with_stop_n`): a disk pressed past its stop
deflection meets a stiff C^1 contact, so the stack bottoms out instead of following the
cubic far past flat.  The stack does not pull: it is not bonded to the mass, so when
D <= 0, or when the elastic force would be tensile, the force on the mass is zero and
the mass leaves the stack (:func:`stack_force_on_mass_n`).  The configurations listed
by ``enumerate_states`` are the elastic (bonded) ones; lift-off is applied on top.

Snap-through.  A massless node cannot sit on an internally unstable branch.  When the
branch a configuration is on ends at a fold (J becomes singular), there is no nearby
solution and the node jumps, at once, to the nearest internally stable solution of the
same D: ``track_state`` returns that solution with ``snapped=True``.  The stack force
is discontinuous at that instant and the energy released is lost (the physical node
would ring at a very high frequency and be damped).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.checks import ParameterError, check_physical_range, finite_number, finite_values
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.two_disk_node import TwoDiskNode


#: more sign changes than this along one combination of branches is a continuum of splits
_MAX_ROOTS_PER_COMBINATION = 16


class NoEquilibriumError(ParameterError):
    """A load that the stack cannot carry in any configuration.  A ParameterError (an InputError, exit 2: the
    load or the geometry asked for is not one the rig can take), and so a ValueError."""


@dataclass(frozen=True)
class StackState:
    """One configuration of the stack at total compression ``total_deflection_m``."""

    total_deflection_m: float
    disk_deflections_m: tuple[float, ...]  # top (mass side) first
    force_n: float
    disk_stiffnesses_n_per_m: tuple[float, ...]
    stack_stiffness_n_per_m: float
    internally_stable: bool  # stable with the mass held (displacement control)
    stable_under_dead_load: bool  # stable with the mass free under gravity (statics)

    @property
    def node_deflections_m(self) -> tuple[float, ...]:
        """Compression of the stack between each node and the base, top node first.

        Node j (j = 1..N-1) sits between disk j and disk j+1; its position is
        ``x_base - sum(s_{j+1..N})``.
        """
        s = self.disk_deflections_m
        return tuple(sum(s[j:]) for j in range(1, len(s)))

    @property
    def classification(self) -> str:
        if self.stable_under_dead_load:
            return "stable"
        if self.internally_stable:
            return "stable-held"  # stable only while the mass is held
        return "unstable"


def stack_force_on_mass_n(total_deflection_m, elastic_force_n):
    """Force (N, >= 0) the stack exerts on the mass: the elastic force, or 0 once lifted off.

    The stack sits on the base and carries the mass without being bonded to it, so it
    can push but never pull: for D <= 0 (the mass above the stack's free height) or a
    tensile elastic force, the mass is in free flight.

    Parameters
    ----------
    total_deflection_m : float, numpy.ndarray or AutoDiffXd
        Stack compression D (m).
    elastic_force_n : same type
        The bonded stack's force at D (N).

    Examples
    --------
    >>> stack_force_on_mass_n(1e-3, 50.0), stack_force_on_mass_n(-1e-3, -50.0)
    (50.0, 0.0)
    """
    D, F = total_deflection_m, elastic_force_n
    if isinstance(D, np.ndarray) or isinstance(F, np.ndarray):
        return np.where((np.asarray(D) > 0.0) & (np.asarray(F) > 0.0), F, 0.0)
    d = D.value() if hasattr(D, "value") else D
    f = F.value() if hasattr(F, "value") else F
    return F if (d > 0.0 and f > 0.0) else 0.0 * F + 0.0  # + 0.0: never -0.0


def _series_stiffness(ks) -> float:
    if any(k == 0.0 for k in ks):
        return 0.0
    compliance = sum(1.0 / k for k in ks)
    return 1.0 / compliance if compliance != 0.0 else math.inf  # a vertical tangent of F(D)


def _internally_stable(ks) -> bool:
    n = len(ks)
    if n == 1:
        return True
    J = np.diag(np.asarray(ks[:-1], dtype=float)) + ks[-1]
    return bool(np.all(np.linalg.eigvalsh(J) > 0.0))


class DiskStack:
    """Coned disks in series, top (mass side) first.  The disks need not be identical.

    Parameters
    ----------
    disks : sequence of ConedDisk
        Top (mass side) first.

    Examples
    --------
    Seed 000 at 10.7 kg: 0.956 mm static deflection, 24.5 N/mm (seed digest).

    >>> from qzs_drake.physics.coned_disk import ConedDisk
    >>> disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200, force_form="seed")
    >>> st = DiskStack([disk, disk]).stable_equilibria_for_load(10.7 * 9.81)[0]
    >>> round(st.total_deflection_m * 1e3, 3), round(st.stack_stiffness_n_per_m * 1e-3, 2)
    (0.956, 24.53)
    """

    def __init__(self, disks):
        disks = tuple(disks)
        if not disks:
            raise ValueError("DiskStack: needs at least one disk")
        for i, d in enumerate(disks):
            if not isinstance(d, ConedDisk):
                raise TypeError(f"DiskStack: disk {i} is {type(d).__name__}, not ConedDisk")
        self.disks = disks
        # Scales for tolerances.
        self._h_max = max(d.cone_height_m for d in disks)
        self._force_scale = max(abs(d.law.force_n(d.cone_height_m)) for d in disks)
        self.laws = tuple(d.law for d in disks)  # unchecked: the inner loops below
        #: the largest compression any configuration reaches: every disk inverted to vertical (m)
        self._max_compression_m = sum(d.geometric_range_m[1] for d in disks)
        #: the two-disk node solver (None for other counts)
        self.node = TwoDiskNode(disks[0], disks[1]) if len(disks) == 2 else None

    @property
    def has_unique_split(self) -> bool:
        """True when every D has exactly one configuration (no branches, no snap-through).

        One disk: always (there is no node).  Two disks: k_top + k_bottom > 0 everywhere;
        otherwise every disk's stiffness > 0.
        """
        if len(self.disks) == 1:
            return True
        if self.node is not None:
            return self.node.unique
        return all(d.law.stiffness_n_per_m(d.cone_height_m) > 0.0 for d in self.disks)

    def __len__(self):
        return len(self.disks)

    def __repr__(self):
        return f"DiskStack({len(self.disks)} disks, h/t {[round(d.height_to_thickness, 4) for d in self.disks]})"

    # ------------------------------------------------------------ one state
    def state_from_disk_deflections(self, disk_deflections_m) -> StackState:
        """The configuration with these disk deflections (m, top first; one per disk, each within its
        disk's geometric range, else ParameterError naming it)."""
        s = finite_values(disk_deflections_m, "disk_deflections_m", unit="m")
        s = np.atleast_1d(s)
        if s.shape != (len(self.disks),):
            raise ParameterError(f"disk_deflections_m: expected {len(self.disks)} disk deflections, got shape "
                                 f"{s.shape}")
        for i, (d, si) in enumerate(zip(self.disks, s)):
            lo, hi = d.geometric_range_m
            check_physical_range(si, f"disk_deflections_m[{i}]", lo, hi, what="the disk's geometric range",
                                 action="warn", hint="h0 -/+ (De - Di)/2, the cone turned vertical")
        return self._state(s)

    def _state(self, disk_deflections_m) -> StackState:
        s = tuple(float(v) for v in disk_deflections_m)
        ks = tuple(float(law.stiffness_with_stop_n_per_m(si)) for law, si in zip(self.laws, s))
        forces = [float(law.force_with_stop_n(si)) for law, si in zip(self.laws, s)]
        return StackState(
            total_deflection_m=sum(s),
            disk_deflections_m=s,
            force_n=float(np.mean(forces)),
            disk_stiffnesses_n_per_m=ks,
            stack_stiffness_n_per_m=_series_stiffness(ks),
            internally_stable=_internally_stable(ks),
            stable_under_dead_load=all(k > 0.0 for k in ks),
        )

    def _compression(self, total_deflection_m, name: str = "total_deflection_m") -> float:
        """A checked stack compression D (m): finite, 0 <= D <= every disk inverted to vertical."""
        D = finite_number(total_deflection_m, name, unit="m")
        if D < 0.0:
            raise ParameterError(
                f"{name}: {D:.6g} m ({D * 1e3:.6g} mm) is below 0: the stack is not bonded to the mass and does not "
                f"pull; for D <= 0 the mass has left it (stack_force_on_mass_n gives 0 N); the bonded law in "
                f"tension (a calibration's loading path): track_path")
        check_physical_range(D, name, 0.0, self._max_compression_m, what="the stack's geometric range",
                             hint="every disk inverted to vertical", action="warn", stacklevel=4)
        return D

    # ------------------------------------------------------- enumeration
    def enumerate_states(self, total_deflection_m: float) -> list[StackState]:
        """Every configuration with total compression D, sorted by force.

        N = 1 is trivial; N = 2 reduces to one cubic, P_1(D - u) = P_2(u), solved exactly
        (:class:`~qzs_drake.physics.two_disk_node.TwoDiskNode`, end stops included).
        N > 2 is parametrised by the common force F: each disk's cubic is split into its
        monotone branches, and for every combination of branches the roots of
        sum_i s_i(F) = D are bracketed on a fine grid and refined.

        ``total_deflection_m``: a finite number >= 0 (ParameterError otherwise: the stack does not pull,
        so D < 0 has no configuration; the mass has lifted off); past every disk inverted to vertical a
        RangeWarning.
        """
        return self._enumerate(self._compression(total_deflection_m))

    def _enumerate(self, D: float) -> list[StackState]:
        """:meth:`enumerate_states` of a float D, unchecked (the bonded law at any D: track_state)."""
        if not math.isfinite(D):
            raise ParameterError(f"total_deflection_m: must be a finite number, got {D!r}")
        n = len(self.disks)
        if n == 1:
            return [self._state((D,))]
        if n == 2:
            states = [self._state((D - u, u)) for u in self.node.roots(D)]
        else:
            states = self._enumerate_by_force(D)
        return _unique_states(sorted(states, key=lambda st: st.force_n), self._h_max)

    def _enumerate_by_force(self, D: float) -> list[StackState]:
        """Every split of D for N > 2 disks, by the common force F (see ``enumerate_states``).

        For each combination of monotone branches, g(F) = sum_i s_i(F) - D is sampled on a
        force grid that is dense wherever a branch is short in force (near the folds, where
        s_i(F) behaves like a square root; identical disks in the negative-stiffness band
        have a band only a few newtons wide), every sign change is refined on the exact
        branch deflections (Brent's method on the closed-form cubic roots), and the split
        is polished by Newton in the disk deflections.
        """
        from scipy.optimize import brentq

        span = abs(D) + 3.0 * self._h_max
        tables = [self._branch_tables(d, span) for d in self.disks]
        f_lo = max(min(t[0][0] for t in tab) for tab in tables)
        f_hi = min(max(t[0][-1] for t in tab) for tab in tables)
        ends = [f for tab in tables for f_tab, _ in tab for f in (f_tab[0], f_tab[-1]) if f_lo <= f <= f_hi]
        # Past the stops the force climbs by orders of magnitude: a fine linear grid up to
        # a few times the force at the stops, geometric beyond.
        f_cap = min(f_hi, 4.0 * max(abs(float(d.law.force_n(min(d.stop_deflection_m, span)))) for d in self.disks)
                    + self._force_scale)
        grid = [np.linspace(f_lo, f_cap, 20001), np.asarray(ends)]
        if f_hi > f_cap:
            grid.append(np.geomspace(f_cap, f_hi, 4001))
        # Where a disk's force is multi-valued (between its turning forces) every branch's
        # own table points (uniform in s, so dense in F at the folds) join the grid.
        for d, tab in zip(self.disks, tables):
            turns = _turns(d)
            if len(turns) == 2:
                lo, hi = sorted(float(d.law.force_with_stop_n(t)) for t in turns)
                margin = 0.05 * (hi - lo) + 1e-9 * self._force_scale
                for f_tab, _ in tab:
                    grid.append(f_tab[(f_tab >= lo - margin) & (f_tab <= hi + margin)])
        forces = np.unique(np.concatenate(grid))
        forces = forces[(forces >= f_lo) & (forces <= f_hi)]
        states = []
        for combo in itertools.product(*tables):
            inside = np.ones_like(forces, dtype=bool)
            total = np.zeros_like(forces)
            for f_tab, s_tab in combo:
                inside &= (forces >= f_tab[0]) & (forces <= f_tab[-1])
                total += np.interp(forces, f_tab, s_tab)
            r = np.where(inside, total - D, np.nan)
            sign_change = np.flatnonzero((r[:-1] * r[1:] <= 0.0) & np.isfinite(r[:-1]) & np.isfinite(r[1:]))
            if len(sign_change) > _MAX_ROOTS_PER_COMBINATION:
                # g vanishes along a whole stretch: a continuum of splits (identical disks at
                # D = n h0, one on each branch: the cubic is point-symmetric about flat).  Sampled.
                pick = np.linspace(0, len(sign_change) - 1, _MAX_ROOTS_PER_COMBINATION).round().astype(int)
                sign_change = sign_change[pick]
            for k in sign_change:
                a, b = float(forces[k]), float(forces[k + 1])
                ga, gb = (sum(self._combo_deflections(combo, F)) - D for F in (a, b))
                if ga == 0.0 or gb == 0.0 or ga * gb > 0.0:  # the tables' sign change, not the exact one
                    F = a if abs(ga) <= abs(gb) else b
                else:
                    F = brentq(lambda f, c=combo: sum(self._combo_deflections(c, f)) - D, a, b,
                               xtol=1e-14 * max(1.0, abs(a)), rtol=4.0 * np.finfo(float).eps)
                guess = self._combo_deflections(combo, F)
                exact = abs(sum(guess) - D) <= 1e-9 * self._h_max
                guess[-1] = D - sum(guess[:-1])
                split = self._newton_split(D, guess, check_continuity=False)
                if split is None and exact:  # Newton fails only next to a fold: the branch values stand
                    split = guess
                if split is not None:
                    states.append(self._state(split))
        return states

    def _combo_deflections(self, combo, F):
        """Each disk's deflection (m) at force F on its branch of ``combo`` (tables from
        ``_branch_tables``): the closed-form root on that branch, the table where it has none."""
        out = []
        for d, (f_tab, s_tab) in zip(self.disks, combo):
            s = self._deflection_on_branch(d, (min(s_tab[0], s_tab[-1]), max(s_tab[0], s_tab[-1])), F)
            out.append(float(np.interp(F, f_tab, s_tab)) if s is None else float(s))
        return out

    def _branch_tables(self, disk: ConedDisk, span: float, n: int = 4001):
        """Each monotone branch of F(s) on [-span, span], as (F ascending, s) tables."""
        edges = [-span] + [t for t in _turns(disk) if -span < t < span] + [span]
        tables = []
        for lo, hi in zip(edges[:-1], edges[1:]):
            s = np.linspace(lo, hi, n)
            f = disk.law.force_with_stop_n(s)
            if f[-1] < f[0]:
                s, f = s[::-1], f[::-1]
            tables.append((f, s))
        return tables

    @staticmethod
    def _branches(disk: ConedDisk):
        turns = _turns(disk)
        if not turns:
            return [(-math.inf, math.inf)]
        return [(-math.inf, turns[0]), (turns[0], turns[1]), (turns[1], math.inf)]

    @staticmethod
    def _deflection_on_branch(disk: ConedDisk, branch, F):
        lo, hi = branch
        for s in disk.law.deflections_at_force_with_stop_m(F):
            if lo - 1e-12 <= s <= hi + 1e-12:
                return s
        return None

    # ---------------------------------------------------------- tracking
    def track_state(self, total_deflection_m: float, previous_disk_deflections_m=None,
                    tol_force_n: float | None = None):
        """The configuration at D on the branch of ``previous_disk_deflections_m``.

        Two disks: root counting between the previous D and this one
        (:meth:`TwoDiskNode.follow`).  More disks: Newton from the previous split (predictor: share
        the change in D by compliance).
        If it converges to a nearby, internally stable configuration, that is the branch.
        Otherwise the branch has ended at a fold (or there was no previous split): the
        nearest internally stable configuration among all of them is taken.

        Returns ``(StackState, snapped)``; ``snapped`` is True when the node jumped.

        The bonded law at any finite D (a calibration's loading path starts in tension; a simulation
        asks what its step asks): ``total_deflection_m`` a finite number (ParameterError naming it
        otherwise); the range is reported by the rig's row warnings, not here.
        """
        D = total_deflection_m
        if type(D) is not float or not math.isfinite(D):  # the checks off the hot path (a float, every step)
            D = finite_number(D, "total_deflection_m", unit="m")
        if len(self.disks) == 2:  # exact branch following by root counting (TwoDiskNode.follow)
            prev_roots = prev_index = None
            if previous_disk_deflections_m is not None:
                prev_roots = self.node.roots(float(sum(previous_disk_deflections_m)))
                u_prev = float(previous_disk_deflections_m[1])
                prev_index = min(range(len(prev_roots)), key=lambda i: abs(prev_roots[i] - u_prev))
            roots, index, snapped = self.node.follow(D, prev_roots, prev_index)
            return self._state((D - roots[index], roots[index])), snapped
        if previous_disk_deflections_m is not None:
            s = self._newton_split(D, previous_disk_deflections_m, tol_force_n)
            if s is not None:
                state = self._state(s)
                if state.internally_stable:
                    return state, False
        candidates = [st for st in self._enumerate(D) if st.internally_stable]
        if not candidates:
            raise RuntimeError(
                f"DiskStack.track_state: no internally stable configuration at "
                f"D = {D * 1e3:.6g} mm for {self!r}")
        if previous_disk_deflections_m is None:
            # No history: the configuration with the lowest potential is the natural start.
            return min(candidates, key=self.potential_energy_j), False
        prev = np.asarray(previous_disk_deflections_m, dtype=float)
        best = min(candidates, key=lambda st: float(np.sum((np.asarray(st.disk_deflections_m) - prev) ** 2)))
        return best, not self.is_continuous_move(prev, best.disk_deflections_m, D)

    def newton_split(self, D, previous_disk_deflections_m, tol_force_n=None, max_iterations=30,
                     check_continuity=True):
        """Disk deflections at D by Newton from a previous split; None if it fails.

        Fails (None) when it does not converge, or when it lands further than a quarter
        of the largest cone height from the previous split (a different branch).  One
        disk: nothing to solve, the split is [D].  ``D`` and the previous deflections: finite
        numbers (m).
        """
        D = finite_number(D, "D", unit="m")
        prev = finite_values(previous_disk_deflections_m, "previous_disk_deflections_m", unit="m")
        return self._newton_split(D, np.atleast_1d(prev).tolist(), tol_force_n, max_iterations, check_continuity)

    def _newton_split(self, D, previous_disk_deflections_m, tol_force_n=None, max_iterations=30,
                      check_continuity=True):
        disks = self.laws
        n = len(disks)
        prev = [float(v) for v in previous_disk_deflections_m]
        if len(prev) != n:
            raise ValueError(f"newton_split: expected {n} disk deflections, got {len(prev)}")
        if n == 1:
            return [float(D)]
        tol = tol_force_n if tol_force_n is not None else 1e-11 * self._force_scale
        # Predictor: share the change in D in proportion to each disk's compliance.
        dD = D - sum(prev)
        ks = [d.stiffness_with_stop_n_per_m(si) for d, si in zip(disks, prev)]
        if all(k > 0.0 for k in ks):
            comp = [1.0 / k for k in ks]
            total_comp = sum(comp)
            s = [si + dD * c / total_comp for si, c in zip(prev, comp)]
        else:
            s = [si + dD / n for si in prev]
        s[-1] = D - sum(s[:-1])
        for _ in range(max_iterations):
            fN = disks[-1].force_with_stop_n(s[-1])
            kN = disks[-1].stiffness_with_stop_n_per_m(s[-1])
            r = [disks[i].force_with_stop_n(s[i]) - fN for i in range(n - 1)]
            if max(abs(v) for v in r) <= tol:
                break
            if n == 2:
                J = disks[0].stiffness_with_stop_n_per_m(s[0]) + kN
                if J == 0.0:
                    return None
                s[0] -= r[0] / J
            else:
                Jm = np.diag([disks[i].stiffness_with_stop_n_per_m(s[i]) for i in range(n - 1)]) + kN
                try:
                    step = np.linalg.solve(Jm, np.asarray(r))
                except np.linalg.LinAlgError:
                    return None
                for i in range(n - 1):
                    s[i] -= float(step[i])
            s[-1] = D - sum(s[:-1])
        else:
            return None
        if check_continuity and not self.is_continuous_move(prev, s, D):
            return None
        return s

    def is_continuous_move(self, previous_disk_deflections_m, disk_deflections_m, D) -> bool:
        """True if going from the previous split to this one is motion along a branch.

        Along a branch each disk moves at ds_i/dD = (1/k_i) / sum(1/k_j), which is
        bounded away from a fold; a disk that moves more than 10x the change of D (plus
        1e-3 cone heights) has jumped to another branch: a snap-through.
        """
        dD = abs(D - sum(previous_disk_deflections_m))
        limit = 10.0 * dD + 1e-3 * self._h_max
        return all(abs(a - b) <= limit for a, b in zip(disk_deflections_m, previous_disk_deflections_m))

    def potential_energy_j(self, state: StackState) -> float:
        """Strain energy sum U_i(s_i) (J): the integral of the cubic law plus the seat contact."""
        total = 0.0
        for d, s in zip(self.disks, state.disk_deflections_m):
            c3, c2, c1, _ = d.polynomial_coefficients()
            total += c3 * s ** 4 / 4.0 + c2 * s ** 3 / 3.0 + c1 * s ** 2 / 2.0 + d.law.stop_energy_j(s)
        return total

    # ------------------------------------------------------------ statics
    def equilibria_for_load(self, force_n: float) -> list[StackState]:
        """Every configuration in which the stack carries ``force_n`` (N), by deflection.

        Each disk's law P_i(s) = F (cubic, plus its seat contact) has 1 or 3 real roots; every combination is an
        equilibrium.  Each state carries its classification (stable / unstable).
        ``force_n``: a finite number >= 0 (ParameterError naming it: the stack carries compression only).
        """
        return self._equilibria(finite_number(force_n, "force_n", low=0.0, low_inclusive=True, unit="N"))

    def _equilibria(self, F: float) -> list[StackState]:
        root_sets = [law.deflections_at_force_with_stop_m(F) for law in self.laws]
        states = [self._state(combo) for combo in itertools.product(*root_sets)]
        return _unique_states(sorted(states, key=lambda st: st.total_deflection_m), self._h_max)

    def stable_equilibria_for_load(self, force_n: float, max_deflection_m: float | None = None):
        """Stable equilibria for a dead load, within the usable stroke.

        ``max_deflection_m`` defaults to the stack's flat height (sum of cone heights)
        plus one cone height: beyond that the disks are inverted far past flat, which a
        real stack cannot reach (they bottom out on each other or the seats).  Raises
        NoEquilibriumError (naming the load and the stack's range) if none is stable under the
        dead load, e.g. a load the stack cannot carry or a tensile one; ParameterError for a load
        or a length that is not a finite number (> 0 for the length).
        """
        F = finite_number(force_n, "force_n", unit="N")
        if max_deflection_m is None:
            max_deflection_m = sum(d.cone_height_m for d in self.disks) + self._h_max
        else:
            max_deflection_m = finite_number(max_deflection_m, "max_deflection_m", low=0.0, unit="m")
        if F < 0.0:
            raise NoEquilibriumError(f"load {F:.6g} N: a tensile load; the stack carries compression only (it does "
                                     f"not pull: {self!r})")
        stable = [st for st in self._equilibria(F)
                  if st.stable_under_dead_load and 0.0 <= st.total_deflection_m <= max_deflection_m]
        if not stable:
            f_max = self._max_force_within(max_deflection_m)
            raise NoEquilibriumError(
                f"load {F:.6g} N: the stack has no stable equilibrium within "
                f"0..{max_deflection_m * 1e3:.4g} mm deflection (it carries at most "
                f"{f_max:.6g} N there; {self!r})")
        return stable

    def max_force_within_n(self, max_deflection_m: float) -> float:
        """Largest force (N) on any internally stable configuration with 0 <= D <= max (m, finite, > 0)."""
        return self._max_force_within(finite_number(max_deflection_m, "max_deflection_m", low=0.0, unit="m"))

    def _max_force_within(self, max_deflection_m: float) -> float:
        D = np.linspace(0.0, max_deflection_m, 400)
        return max(st.force_n for d in D for st in self._enumerate(float(d)) if st.internally_stable)

    def track_path(self, total_deflections_m):
        """States along a quasi-static displacement-controlled path (branch-following).

        Running D up then down shows the snap-through hysteresis of non-identical
        disks or disks with h/t above the zero-stiffness ratio.  ``total_deflections_m``: an array_like
        of finite numbers (m; the bonded law, below 0 as well: see :meth:`track_state`).
        """
        D_all = np.atleast_1d(finite_values(total_deflections_m, "total_deflections_m", unit="m"))
        states = []
        prev = None
        for D in D_all.reshape(-1):
            st, _ = self.track_state(float(D), prev)
            states.append(st)
            prev = st.disk_deflections_m
        return states

    def force_deflection_branches(self, max_deflection_m: float, n_points: int = 600):
        """Every branch of the stack's force-deflection relation, parametrised by force.

        Returns a list of dicts with arrays ``deflection_m``, ``force_n``,
        ``stiffness_n_per_m`` and ``stable`` (under dead load), one per combination of
        disk branches.  Together they are the whole (possibly multi-valued) curve.
        ``max_deflection_m`` (m): finite, > 0, within the stack's geometric range; ``n_points`` an
        integer >= 2.
        """
        max_deflection_m = finite_number(max_deflection_m, "max_deflection_m", low=0.0, unit="m")
        check_physical_range(max_deflection_m, "max_deflection_m", 0.0, self._max_compression_m,
                             what="the stack's geometric range", hint="every disk inverted to vertical",
                             action="warn")
        n_points = _count(n_points, "n_points")
        f_top = max(abs(d.law.force_n(min(max_deflection_m, d.geometric_range_m[1]))) for d in self.disks)
        f_grid = np.linspace(0.0, 1.2 * max(f_top, self._force_scale), n_points)
        branch_sets = [self._branches(d) for d in self.disks]
        out = []
        for combo in itertools.product(*branch_sets):
            rows = []
            for F in f_grid:
                s = [self._deflection_on_branch(d, b, F) for d, b in zip(self.disks, combo)]
                if any(v is None for v in s):
                    continue
                st = self._state(s)
                if 0.0 <= st.total_deflection_m <= max_deflection_m:
                    rows.append(st)
            if rows:
                out.append({
                    "branch": combo,
                    "deflection_m": np.array([r.total_deflection_m for r in rows]),
                    "force_n": np.array([r.force_n for r in rows]),
                    "stiffness_n_per_m": np.array([r.stack_stiffness_n_per_m for r in rows]),
                    "stable": np.array([r.stable_under_dead_load for r in rows]),
                })
        return out

    def qzs_band(self, threshold_n_per_m: float, max_deflection_m: float | None = None,
                 n_points: int = 2001):
        """Deflection intervals (m) on the loading path where stack stiffness < threshold.

        Returns a list of dicts ``{deflection_m: (lo, hi), force_n: (lo, hi)}``.  The
        stiffness is the series stiffness of the branch the loading path is on.
        ``threshold_n_per_m`` > 0, ``max_deflection_m`` > 0 (m): finite numbers; ``n_points`` >= 2.
        """
        threshold_n_per_m = finite_number(threshold_n_per_m, "threshold_n_per_m", low=0.0, unit="N/m")
        n_points = _count(n_points, "n_points")
        if max_deflection_m is None:
            max_deflection_m = sum(d.cone_height_m for d in self.disks) + self._h_max
        else:
            max_deflection_m = finite_number(max_deflection_m, "max_deflection_m", low=0.0, unit="m")
        D = np.linspace(0.0, max_deflection_m, n_points)
        states = self.track_path(D)
        low = np.array([st.stack_stiffness_n_per_m < threshold_n_per_m for st in states])
        bands = []
        i = 0
        while i < len(D):
            if low[i]:
                j = i
                while j + 1 < len(D) and low[j + 1]:
                    j += 1
                fs = [states[k].force_n for k in range(i, j + 1)]
                bands.append({"deflection_m": (float(D[i]), float(D[j])),
                              "force_n": (float(min(fs)), float(max(fs)))})
                i = j + 1
            else:
                i += 1
        return bands


def _count(value, name: str) -> int:
    """An integer >= 2 (a number of grid points), else ParameterError naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 2:
        raise ParameterError(f"{name}: must be an integer >= 2, got {value!r}")
    return int(value)


def _turns(disk: ConedDisk):
    """Turning points of a disk's law with its stop: the cubic's, below the stop (the
    contact is stiff enough that the law rises monotonically past it)."""
    return tuple(t for t in disk.stationary_deflections_m() if t < disk.stop_deflection_m)


def _unique_states(states, length_scale):
    out = []
    for st in states:
        if not any(max(abs(a - b) for a, b in zip(st.disk_deflections_m, o.disk_deflections_m))
                   < 1e-9 * length_scale for o in out):
            out.append(st)
    return out

