"""``disk_stack``: coned-disk (Belleville) springs in series, their massless nodes solved inside.

Seed 000, Figs. 5-6 (as corrected in ../shared/notes/seed-digest.md): the disks share one
force, P_i(s_i) = F for every disk i, with sum_i s_i = D.  The nodes between the disks
carry no mass, so their positions are not states: they are solved from that force
equality at every evaluation (the seed's 1e-6 kg "virtual mass" at the node made the
problem stiff and unstable).  Every disk meets its seat past ``stop_deflection_m`` (a stiff
C^1 contact, ``ConedDisk.force_with_stop_n``), and the stack never pulls: for D <= 0 or a
tensile force it carries nothing (``physics.disk_stack.stack_force_on_mass_n``: the body
above lifts off).

The node solve, three ways, one physics:

* Drake, float (:meth:`DiskStack.solve`): two disks by the closed-form cubic
  (``TwoDiskNode``), the internally stable root nearest the branch; more disks Newton from
  the branch, enumeration when it fails (``DiskStack.track_state``).  AutoDiffXd: the
  split in float, then one Newton step in T, s_T = s - J^-1 r_T(s; D_T), which gives the
  implicit-function derivatives ds/dD exactly (``Linearize`` returns the true tangent).
* Arrays along an orbit (harmonic balance, :meth:`orbit_force_and_stiffness`): the branch
  followed from the previous solution at the same sample.
* Arrays along a record (calibration, :meth:`loading_path_force`): the branch of the
  loading path tabulated once.

Branch.  A stack whose split is unique at every D (``DiskStack.has_unique_split``: the seed
stack) needs no memory.  Any other keeps its branch (:class:`StackBranch`) in Drake
abstract state, moved by a per-step unrestricted update, as Drake's rimless wheel keeps
its stance foot; ``Linearize`` refuses abstract state, so :meth:`frozen_at` fixes the
branch.  When a branch ends at a fold, the node snaps to the nearest internally stable
configuration (the released strain energy is lost); the snap times are logged.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.checks import ParameterError
from qzs_drake.elements.base import (ARRAY, Element, OrbitVerdict, Parameter, check_document_keys, file_value,
                                     value_of)
from qzs_drake.elements.registry import register
from qzs_drake.physics.coned_disk import FORCE_FORMS, ConedDisk
from qzs_drake.physics.disk_stack import DiskStack, stack_force_on_mass_n

DISK_FIELDS = (
    # (SI suffix, unit, file key, file scale)
    ("outer_diameter_m", "m", "outer_diameter_mm", 1e-3),
    ("inner_diameter_m", "m", "inner_diameter_mm", 1e-3),
    ("thickness_m", "m", "thickness_mm", 1e-3),
    ("cone_height_m", "m", "cone_height_mm", 1e-3),
    ("youngs_modulus_pa", "Pa", "youngs_modulus_gpa", 1e9),
    ("poisson_ratio", "-", "poisson_ratio", 1.0),
)
SPRING_KEYS = tuple(f[2] for f in DISK_FIELDS)
TABLE_POINTS = 281  # loading path tabulated on [-0.5, 3] x the summed cone heights (branch guesses)


def _disk_parameters(i: int) -> tuple:
    bounds = {"outer_diameter_m": (0.0, 10.0, False), "inner_diameter_m": (0.0, 10.0, False),
              "thickness_m": (0.0, 1.0, False), "cone_height_m": (0.0, 1.0, False),
              "youngs_modulus_pa": (0.0, 1e12, False), "poisson_ratio": (0.0, 0.5, True)}
    out = []
    for suffix, unit, key, scale in DISK_FIELDS:
        low, high, low_inclusive = bounds[suffix]
        out.append(Parameter(f"disk{i + 1}_{suffix}", unit, key, scale, low=low, high=high,
                             low_inclusive=low_inclusive, high_inclusive=suffix != "poisson_ratio",
                             default=0.3 if suffix == "poisson_ratio" else None))
    return tuple(out)


class StackBranch:
    """Abstract-state value: the branch the node is on.  Immutable; replaced, never mutated.

    ``split``: disk deflections (m, top first) of the last accepted step, or None (no
    history: the least-energy configuration is taken); ``snap_times_s``: every snap so far.
    Two disks: ``roots`` (every node solution at that split's D) and ``index`` (the one the
    node is on), for exact branch following by root counting (``TwoDiskNode.follow``).
    """

    __slots__ = ("split", "snap_times_s", "roots", "index")

    def __init__(self, split=None, snap_times_s=(), roots=None, index=None):
        self.split = None if split is None else tuple(float(v) for v in split)
        self.snap_times_s = tuple(snap_times_s)
        self.roots = None if roots is None else tuple(roots)
        self.index = index

    @classmethod
    def at(cls, stack, split, snap_times_s=()):
        """The branch of ``split`` (disk deflections, m) of ``stack``."""
        if stack.node is None or split is None:
            return cls(split, snap_times_s)
        D, u = float(sum(split)), float(split[1])
        roots = stack.node.roots(D)
        index = min(range(len(roots)), key=lambda i: abs(roots[i] - u))
        return cls(split, snap_times_s, roots, index)

    def __repr__(self):
        return f"StackBranch(split={self.split}, snap_times_s={self.snap_times_s})"


class NodeSolution:
    """The node solution at one compression: ``force`` (N on the body above, >= 0, scalar
    type T), ``s`` (disk deflections, T), ``s_float``, ``lifted_off``, ``snapped`` (the node
    left its branch), ``two`` ((roots, index) for the next :class:`StackBranch`)."""

    __slots__ = ("force", "s", "s_float", "lifted_off", "snapped", "two")

    def __init__(self, force, s, s_float, lifted_off=False, snapped=False, two=None):
        self.force, self.s, self.s_float = force, s, s_float
        self.lifted_off, self.snapped, self.two = lifted_off, snapped, two


@register
class DiskStackElement(Element):
    TYPE = "disk_stack"
    ROLE = "spring"
    DESCRIPTION = "coned disks in series, massless nodes solved, seats and lift-off"
    CITATION = "seed 000, Figs. 5-6; Almen & Laszlo 1936; DIN EN 16983"
    CALIBRATION = "spring_mismatch"
    OPTIONS = {"force_form": FORCE_FORMS, "arrangement": ("series",)}

    def __init__(self, name, between, values=None, options=None, where=None, n_disks=None, frozen_split=None):
        values = dict(values or {})
        if n_disks is None:
            n_disks = max((int(k[4:].split("_")[0]) for k in values if k.startswith("disk")), default=0)
        if n_disks < 1:
            raise ParameterError(f"{where or 'disk_stack'}: a disk stack needs at least one disk")
        self.n_disks = int(n_disks)
        self._params = tuple(p for i in range(self.n_disks) for p in _disk_parameters(i))
        self.frozen_split = None if frozen_split is None else tuple(float(v) for v in frozen_split)
        super().__init__(name, between, values, options, where)

    def parameters(self):
        return self._params

    def check(self, where):
        """Each disk bounded physically (not only > 0): 0 < Di < De; the thickness and the cone
        height each smaller than the annulus width (De - Di)/2 (a disk thicker than it is wide,
        or a cone steeper than 45 degrees, is not a coned disk spring: Almen-Laszlo's thin-plate
        theory does not apply; DIN EN 16983 disks have De/t 16-40, h0/t <= 1.3)."""
        disks = []
        for i in range(self.n_disks):
            De, Di, t, h0, E, nu = self.values[6 * i: 6 * i + 6]
            at = f"{where}.springs[{i}]"
            if De <= Di:
                raise ParameterError(f"{at}: outer_diameter_mm ({De * 1e3:g}) must exceed inner_diameter_mm "
                                     f"({Di * 1e3:g})")
            width = 0.5 * (De - Di)
            if t >= width:
                raise ParameterError(f"{at}.thickness_mm: {t * 1e3:g} mm must be smaller than the annulus width "
                                     f"(outer_diameter_mm - inner_diameter_mm)/2 = {width * 1e3:g} mm: not a disk "
                                     f"spring")
            if h0 >= width:
                raise ParameterError(f"{at}.cone_height_mm: {h0 * 1e3:g} mm must be smaller than the annulus width "
                                     f"(outer_diameter_mm - inner_diameter_mm)/2 = {width * 1e3:g} mm (a cone "
                                     f"steeper than 45 degrees is not a disk spring)")
            disks.append(ConedDisk(De, Di, t, h0, E, nu, self.options["force_form"]))
        self.stack = DiskStack(disks)
        self._memo_orbit: dict = {}
        self._table = None
        self._stacks: dict = {}
        if self.frozen_split is not None and len(self.frozen_split) != self.n_disks:
            raise ParameterError(f"{where}: frozen_split needs {self.n_disks} disk deflections, "
                                 f"got {len(self.frozen_split)}")
        self._frozen_branch = StackBranch.at(self.stack, self.frozen_split)

    # -------------------------------------------------------------- construction
    @classmethod
    def from_stack(cls, name, between, stack: DiskStack, frozen_split=None) -> "DiskStackElement":
        """From a physics ``DiskStack`` (every disk of one force form; default seats)."""
        forms = {d.force_form for d in stack.disks}
        if len(forms) != 1 or any(d.stop_clearance_m is not None for d in stack.disks):
            raise ParameterError(f"disk_stack {name!r}: one force_form for the stack and the default seats only")
        values = {}
        for i, d in enumerate(stack.disks):
            for (suffix, _, _, _), v in zip(DISK_FIELDS, (d.outer_diameter_m, d.inner_diameter_m, d.thickness_m,
                                                          d.cone_height_m, d.youngs_modulus_pa, d.poisson_ratio)):
                values[f"disk{i + 1}_{suffix}"] = v
        return cls(name, between, values, {"force_form": forms.pop()}, n_disks=len(stack.disks),
                   frozen_split=frozen_split)

    def with_values(self, **changes):
        values = self.p
        values.update(changes)
        return type(self)(self.name, self.between, values, self.options, n_disks=self.n_disks,
                          frozen_split=self.frozen_split)

    def renamed(self, name=None, between=None):
        return type(self)(name or self.name, between or self.between, self.p, self.options, n_disks=self.n_disks,
                          frozen_split=self.frozen_split)

    def with_stack(self, stack: DiskStack) -> "DiskStackElement":
        return type(self).from_stack(self.name, self.between, stack)

    def frozen_at(self, split) -> "DiskStackElement":
        """The same stack with its branch fixed at ``split`` (disk deflections, m): no history, as
        ``Linearize`` needs."""
        return type(self)(self.name, self.between, self.p, self.options, n_disks=self.n_disks, frozen_split=split)

    @classmethod
    def from_document(cls, obj, where):
        check_document_keys(obj, where, ["springs", "force_form", "arrangement"])
        if obj.get("arrangement", "series") != "series":
            raise ParameterError(f"{where}.arrangement: only 'series' is supported, got {obj['arrangement']!r}")
        springs = obj.get("springs")
        if not isinstance(springs, list) or not springs:
            raise ParameterError(f"{where}.springs: expected a non-empty list of disks")
        values = {}
        for i, spring in enumerate(springs):
            at = f"{where}.springs[{i}]"
            if not isinstance(spring, dict):
                raise ParameterError(f"{at}: expected a disk object, got {spring!r}")
            check_document_keys(spring, at, SPRING_KEYS, required_identity=())
            for p in _disk_parameters(i):
                values[p.name] = p.from_file(spring, at)
        options = {k: obj[k] for k in ("force_form", "arrangement") if k in obj}
        return cls(obj["name"], obj["between"], values, options, where=where, n_disks=len(springs))

    def to_document(self):
        springs = []
        for i in range(self.n_disks):
            springs.append({key: file_value(v, scale) for (_, _, key, scale), v in
                            zip(DISK_FIELDS, self.values[6 * i: 6 * i + 6])})
        return {"type": self.TYPE, "name": self.name, "between": list(self.between),
                "force_form": self.options["force_form"], "arrangement": "series", "springs": springs}

    # -------------------------------------------------------------- parameters in a context
    def stack_for(self, p) -> DiskStack:
        """The stack of parameter values ``p`` (floats or AutoDiffXd; a context's), memoised."""
        key = tuple(value_of(v) for v in p)
        if key == self.values:
            return self.stack
        stack = self._stacks.get(key)
        if stack is None:
            stack = self.with_vector(key).stack
            if len(self._stacks) > 64:
                self._stacks.clear()
            self._stacks[key] = stack
        return stack

    @property
    def has_branch_state(self) -> bool:
        """True when the Drake force system must keep this stack's branch in abstract state."""
        return self.frozen_split is None and not self.stack.has_unique_split

    # -------------------------------------------------------------- Drake: one compression
    def initial_branch(self, split=None) -> StackBranch:
        return StackBranch.at(self.stack, split)

    def reference_branch(self, branch) -> StackBranch:
        return branch if branch is not None else self._frozen_branch

    def solve(self, T, D, branch: StackBranch | None, stack: DiskStack | None = None) -> NodeSolution:
        """The node solution at compression D (scalar type T) following ``branch`` (the abstract
        state's, or None for a stack without one: the frozen branch)."""
        stack = self.stack if stack is None else stack
        D_f = value_of(D)
        n = len(stack.disks)
        if D_f <= 0.0:  # the body above has left the stack: free flight, stack at its free height
            zero = 0.0 if T is float else 0.0 * D + 0.0  # never -0.0
            return NodeSolution(zero, [zero] * n, [0.0] * n, lifted_off=True)
        if n == 2 and stack.has_unique_split and T is float and branch is None and self.frozen_split is None:
            u = stack.node.contact_free_root(D_f)
            if u is not None:  # no contact: the plain cubic, no stop term (the hot path)
                force = stack.disks[1].law.force_n(u)
                return NodeSolution(force if force > 0.0 else 0.0, [D_f - u, u], [D_f - u, u], force <= 0.0)
        s_f, snapped, two = self._solve_float(stack, D_f, self.reference_branch(branch))
        s = s_f if T is float else self._newton_step_in_T(stack, s_f, D)
        force = stack.disks[-1].law.force_with_stop_n(s[-1])
        return NodeSolution(stack_force_on_mass_n(D, force), s, s_f, value_of(force) <= 0.0, snapped, two)

    @staticmethod
    def _solve_float(stack, D, branch: StackBranch):
        """(disk deflections, snapped, (roots, index) or None) at compression D, following ``branch``."""
        n = len(stack.disks)
        if n == 1:
            return [D], False, None
        if n == 2:
            if branch.roots is None and stack.has_unique_split:
                u = stack.node.select(D)  # one closed-form cubic
                return [D - u, u], False, None
            roots, index, snapped = stack.node.follow(D, branch.roots, branch.index)
            u = roots[index]
            return [D - u, u], snapped, (roots, index)
        state, snapped = stack.track_state(D, branch.split)
        return list(state.disk_deflections_m), snapped, None

    @staticmethod
    def _newton_step_in_T(stack, s_f, D):
        """One Newton step in T from the float solution: implicit-function derivatives."""
        n = len(stack.disks)
        if n == 1:
            return [D]
        if n == 2:
            u = stack.node.newton_step(D, s_f[1])
            return [D - u, u]
        disks = stack.laws  # the unchecked laws: the inner loop
        # Unknowns s_1..s_{N-1}; s_N = D - sum.  r_i = P_i(s_i) - P_N(s_N).
        s_last_T = D - sum(s_f[:-1])
        fN_T = disks[-1].force_with_stop_n(s_last_T)
        r_T = [disks[i].force_with_stop_n(s_f[i]) - fN_T for i in range(n - 1)]
        kN = disks[-1].stiffness_with_stop_n_per_m(s_f[-1])
        J = np.diag([disks[i].stiffness_with_stop_n_per_m(s_f[i]) for i in range(n - 1)]) + kN
        Jinv = np.linalg.inv(J)
        s_T = [s_f[i] - sum(Jinv[i, j] * r_T[j] for j in range(n - 1)) for i in range(n - 1)]
        s_T.append(D - sum(s_T))
        return s_T

    def next_branch(self, old: StackBranch, sol: NodeSolution, time_s: float) -> StackBranch:
        """The branch after an accepted step whose solution is ``sol`` (the per-step update)."""
        snaps = old.snap_times_s
        if sol.lifted_off:  # the free stack: no branch history survives the flight
            return StackBranch(None, snaps)
        if sol.snapped and old.split is not None:
            snaps = snaps + (float(time_s),)
        return StackBranch(sol.s_float, snaps, *(sol.two or (None, None)))

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        """The stack force (N) on the body above; on arrays the orbit's branch following
        (:meth:`orbit_force_and_stiffness`), on scalars the Drake solve without history."""
        if ops is ARRAY:
            return self.orbit_force_and_stiffness(D)[0]
        T = float if ops.name == "float" else type(D)
        return self.solve(T, D, None, self.stack_for(p)).force

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        _, k, _ = self.orbit_force_and_stiffness(D)
        return {"D": k, "Ddot": np.zeros(np.shape(D))}

    # -------------------------------------------------------------- arrays along an orbit (HB)
    def _disk_laws(self, s):
        """Forces (N) and tangent stiffnesses (N/m), (N, n), of every disk with its seat contact."""
        laws = [_disk_law(d, s[:, i]) for i, d in enumerate(self.stack.disks)]
        return np.stack([f for f, _ in laws], axis=1), np.stack([k for _, k in laws], axis=1)

    @property
    def symmetric(self) -> bool:
        """Identical monotone disks share D equally: s_i = D / N exactly (decided once per element, which
        is immutable: harmonic balance asks at every evaluation)."""
        try:
            return self._symmetric
        except AttributeError:
            first = self.stack.disks[0]
            self._symmetric = all(d == first for d in self.stack.disks) and not first.stationary_deflections_m()
            return self._symmetric

    def set_orbit_start(self, split) -> None:
        """The static split the orbit's branch following starts from (harmonic balance)."""
        self._static_split = None if split is None else np.asarray(split, dtype=float)
        self._memo_orbit.clear()

    def _start(self, D):
        prev = getattr(self, "_static_split", None)
        out = np.empty((D.size, self.n_disks))
        for j, Dj in enumerate(D):
            st, _ = self.stack.track_state(float(Dj), None if prev is None else list(prev))
            out[j] = st.disk_deflections_m
            prev = out[j]
        return out

    def orbit_split(self, D):
        """Disk deflections (N, n) of the bonded stack along an orbit and a per-sample flag: an
        internally stable solution was found on the branch."""
        D = np.asarray(D, dtype=float)
        n = self.n_disks
        if n == 1:
            return D[:, None], np.ones(D.shape, bool)
        if self.symmetric:
            return np.repeat(D[:, None] / n, n, axis=1), np.ones(D.shape, bool)
        if n == 2:
            prev = None
            if not self.stack.has_unique_split:
                s = self._memo_orbit.get(D.size)
                prev = (s if s is not None else self._start(D))[:, 1]
            sol = self.stack.node.solve(D, prev)
            s = np.stack([sol.top_deflection_m, sol.node_deflection_m], axis=1)
            ok = np.asarray(sol.internally_stable, bool)
            if not self.stack.has_unique_split and np.all(ok):
                self._memo_orbit[D.size] = s
            return s, ok
        return self._split_many(D)

    def _split_many(self, D):
        """More disks: vectorised Newton on P_i(s_i) = P_N(s_N) (contacts included) from the branch;
        samples where it does not converge are finished by ``DiskStack.track_state``."""
        s = self._memo_orbit.get(D.size)
        if s is None:
            s = self._start(D)
        prev = s.copy()
        s = s.copy()
        s[:, -1] = D - s[:, :-1].sum(axis=1)
        n = self.n_disks
        disk0 = self.stack.disks[0]
        tol = 1e-9 * max(1.0, abs(float(disk0.law.force_n(disk0.cone_height_m))))
        with np.errstate(all="ignore"):
            for _ in range(25):
                f, k = self._disk_laws(s)
                r = f[:, :-1] - f[:, -1:]
                if not np.all(np.isfinite(r)) or np.max(np.abs(r)) <= tol:
                    break
                J = np.einsum("ti,ij->tij", k[:, :-1], np.eye(n - 1)) + k[:, -1, None, None]
                try:
                    s[:, :-1] -= np.linalg.solve(J, r[..., None])[..., 0]
                except np.linalg.LinAlgError:
                    break
                s[:, -1] = D - s[:, :-1].sum(axis=1)
            f, k = self._disk_laws(s)
            bad = ~(np.isfinite(s).all(axis=1) & (np.max(np.abs(f[:, :-1] - f[:, -1:]), axis=1) <= 1e3 * tol))
        for j in np.flatnonzero(bad):
            st, _ = self.stack.track_state(float(D[j]), list(prev[j]))
            s[j] = st.disk_deflections_m
        f, k = self._disk_laws(s)
        J = np.einsum("ti,ij->tij", k[:, :-1], np.eye(n - 1)) + k[:, -1, None, None]
        ok = np.all(np.linalg.eigvalsh(J) > 0.0, axis=1)
        if np.all(ok):
            self._memo_orbit[D.size] = s
        return s, ok

    def bonded_force_and_stiffness(self, D):
        """The bonded stack (no lift-off) along an orbit: (F (N), dF/dD = 1 / sum(1/k_i) (N/m), ok)."""
        D = np.asarray(D, dtype=float)
        if self.symmetric:
            f, k = _disk_law(self.stack.disks[0], D / self.n_disks)
            return f, k / self.n_disks, np.ones(D.shape, bool)
        s, ok = self.orbit_split(D)
        f, k = self._disk_laws(s)
        with np.errstate(divide="ignore"):
            ks = 1.0 / np.sum(1.0 / k, axis=1)
        ks = np.where(np.any(k == 0.0, axis=1), 0.0, ks)
        return f[:, -1], ks, ok

    def orbit_force_and_stiffness(self, D):
        """(F (N) on the body above, dF/dD (N/m), ok) along an orbit: the bonded force, or 0 once
        lifted off (its derivative is 0 there)."""
        D = np.asarray(D, dtype=float)
        F_el, ks, ok = self.bonded_force_and_stiffness(D)
        if D.size and np.min(D) > 0.0 and np.min(F_el) > 0.0:
            return F_el, ks, ok
        F = stack_force_on_mass_n(D, F_el)
        return F, np.where(F > 0.0, ks, 0.0), ok

    def snaps_along(self, D) -> int:
        """How many times the node snaps going once round the closed orbit of compressions ``D``."""
        if self.n_disks == 1 or self.symmetric or self.stack.has_unique_split:
            return 0
        prev = list(self.orbit_split(D)[0][0])
        snaps = 0
        for lap in range(2):
            for Dj in list(D[1:]) + [D[0]]:
                st, snapped = self.stack.track_state(float(Dj), prev)
                prev = list(st.disk_deflections_m)
                snaps += int(snapped and lap == 1)
        return snaps

    def contact_warnings(self, D) -> list:
        """An orbit that meets a seat or lifts off: there the law is extremely stiff (k_c) or
        non-smooth, and harmonic balance does not converge in H."""
        D = np.asarray(D, dtype=float)
        F_el, _, _ = self.bonded_force_and_stiffness(D)
        s = self.orbit_split(D)[0]
        out = []
        for i, d in enumerate(self.stack.disks):
            peak, stop = float(np.max(s[:, i])), d.stop_deflection_m
            if peak > stop:
                out.append(f"disk {i + 1} meets its seat on this orbit (deflection up to {peak * 1e3:.4g} mm, "
                           f"{(peak - stop) * 1e6:.3g} um past its stop at {stop * 1e3:.4g} mm; seat contact "
                           f"stiffness {d.contact_stiffness_n_per_m:.3g} N/m): harmonic balance does not converge "
                           f"in H, time-domain fallback")
        lifted = stack_force_on_mass_n(D, F_el) <= 0.0
        if np.any(lifted):
            out.append(f"the stack lifts off on this orbit (compression down to {np.min(D) * 1e3:.4g} mm, "
                       f"{int(np.sum(lifted))} of {D.size} samples with no stack force): the force is non-smooth, "
                       f"harmonic balance does not converge in H, time-domain fallback")
        return out

    def orbit_verdict(self, D, Ddot):
        D = np.asarray(D, dtype=float)
        warnings = list(self.range_warnings(np.maximum(D, 0.0)))
        fallback, converges = False, True
        contact = self.contact_warnings(D)
        if contact:
            fallback, converges = True, False
            warnings.extend(contact)
        if self.n_disks > 1:
            _, ok = self.orbit_split(D)
            snaps = self.snaps_along(D)
            if snaps:
                fallback = True
                warnings.append(f"the node snaps {snaps} time(s) per period on this orbit: harmonic balance does "
                                f"not apply, time-domain fallback")
            elif not np.all(ok):
                fallback = True
                warnings.append(f"the node would snap on this orbit ({int(np.sum(~ok))} of {ok.size} samples have "
                                f"no internally stable solution on the branch): harmonic balance does not apply, "
                                f"time-domain fallback")
        return OrbitVerdict(tuple(warnings), fallback, converges)

    # -------------------------------------------------------------- arrays along a record (calibration)
    def loading_path_force(self, D, with_stiffness: bool = False):
        """Elastic force (N) at compressions D (m) on the loading-path branch, vectorised.

        One disk: its law with the seat.  Two disks: ``TwoDiskNode.solve`` on the whole array
        (for a stack with branches, the internally stable root nearest the tabulated loading
        path).  More disks: ``DiskStack.track_state`` from the tabulated split.  The disks' own
        force (negative in tension; no lift-off here).  ``with_stiffness``: also dF/dD (N/m).
        """
        D = np.asarray(D, dtype=float)
        stack = self.stack
        disks = stack.disks
        if len(disks) == 1:
            F = disks[0].law.force_with_stop_n(D)
            return (F, disks[0].law.stiffness_with_stop_n_per_m(D)) if with_stiffness else F
        if len(disks) == 2:
            previous = None
            if not stack.has_unique_split:
                grid, splits = self._loading_path()
                previous = np.interp(D, grid, splits[:, 1])
            sol = stack.node.solve(D, previous)
            return (sol.force_n, sol.stiffness_n_per_m) if with_stiffness else sol.force_n
        grid, splits = self._loading_path()
        F = np.empty(D.shape)
        K = np.empty(D.shape)
        for i, Di in enumerate(D.reshape(-1)):
            guess = [np.interp(Di, grid, splits[:, j]) for j in range(len(disks))]
            st, _ = stack.track_state(float(Di), guess)
            F.reshape(-1)[i] = st.force_n
            K.reshape(-1)[i] = st.stack_stiffness_n_per_m
        return (F, K) if with_stiffness else F

    def _loading_path(self):
        if self._table is None:
            h_sum = sum(d.cone_height_m for d in self.stack.disks)
            # more than two disks: DiskStack.enumerate_states has configurations up to every disk
            # inverted (2 sum h0), none beyond (track_path raises there)
            top = 3.0 if len(self.stack.disks) <= 2 else 2.0
            grid = np.linspace(-0.5 * h_sum, top * h_sum, TABLE_POINTS)
            states = self.stack.track_path(grid)
            self._table = (grid, np.array([st.disk_deflections_m for st in states]))
        return self._table

    # -------------------------------------------------------------- statics and range
    def quasi_static_force(self, D, direction=1):
        D = np.asarray(D, dtype=float)
        return stack_force_on_mass_n(D, self.loading_path_force(D))

    def static_states(self, load_n: float):
        """Every stable configuration (``StackState``, smallest compression first) under ``load_n``;
        NoEquilibriumError (a ParameterError) naming the load and the stack's capacity."""
        return self.stack.stable_equilibria_for_load(load_n)

    def static_deflections(self, load_n):
        return [st.total_deflection_m for st in self.static_states(load_n)]

    def range_warnings(self, D, disk_deflections_m=None):
        return disk_stack_warnings(self.stack, D, disk_deflections_m)

    def summary(self):
        return f"{self.n_disks}-disk stack {self.name!r} between {self.between[0]} and {self.between[1]}"


def _disk_law(disk, s):
    """(F (N), dF/ds (N/m)) of ``disk`` with its seat contact at deflections ``s`` (array, m), or --
    where no sample reaches the stop, so the contact term is exactly 0 -- the plain law."""
    if s.size and np.max(s) <= disk.stop_deflection_m:
        return disk.law.force_n(s), disk.law.stiffness_n_per_m(s)
    return disk.law.force_with_stop_n(s), disk.law.stiffness_with_stop_n_per_m(s)


# A deflection within this fraction of a cone height of a bound is not reported
# (the logged samples carry integration error of order the accuracy, 1e-6 m).
TOLERANCE_FRACTION_OF_H0 = 1e-3


def disk_stack_warnings(stack, deflection_m, disk_deflections_m=None) -> list:
    """Warnings for a record of the stack's total compression ``deflection_m`` (m, array)
    and, optionally, each disk's deflection ``disk_deflections_m`` (m, shape (n, N disks))."""
    D = np.asarray(deflection_m, dtype=float)
    if D.size == 0:
        return []
    h0 = np.array([d.cone_height_m for d in stack.disks])
    tol = TOLERANCE_FRACTION_OF_H0 * float(h0.min())
    out = []
    lo, hi, flat = float(D.min()), float(D.max()), float(h0.sum())
    stroke = flat + float(h0.max())
    if lo < -tol:
        out.append(f"stack in tension: deflection down to {lo * 1e3:.4g} mm (< 0): the mass lifted off the "
                   f"stack and flew (the plant models lift-off; the landing is an ideal, lossless contact)")
    if hi > stroke + tol:
        out.append(f"stack far past flat: deflection up to {hi * 1e3:.4g} mm (flat at {flat * 1e3:.4g} mm, "
                   f"usable stroke {stroke * 1e3:.4g} mm): the disks are on their seats (the plant's stiff "
                   f"elastic seat contact, no loss; the Almen-Laszlo cubic is used up to the seats)")
    if disk_deflections_m is not None:
        s = np.asarray(disk_deflections_m, dtype=float).reshape(D.size, -1)
        for i in range(s.shape[1]):
            smin, smax = float(s[:, i].min()), float(s[:, i].max())
            if smin < -tol and not lo < -tol:
                out.append(f"disk {i + 1} in tension: deflection down to {smin * 1e3:.4g} mm (< 0)")
            if smax > 2.0 * h0[i] + tol:
                out.append(f"disk {i + 1} far past flat: deflection up to {smax * 1e3:.4g} mm (flat at "
                           f"{h0[i] * 1e3:.4g} mm, inverted by more than its cone height): on its seat")
    return out


def disk_deflections_from_positions(mass_position_m, node_positions_m, base_position_m) -> np.ndarray:
    """Each disk's deflection (m), top first, from the logged positions (m): the mass (top of
    the stack), the nodes between the disks (top first) and the base.  s_i = p_(i+1) - p_i
    with p_0 the mass and p_N the base (compression positive)."""
    x = np.asarray(mass_position_m, dtype=float).reshape(-1, 1)
    nodes = np.asarray(node_positions_m, dtype=float).reshape(x.shape[0], -1)
    xb = np.asarray(base_position_m, dtype=float).reshape(-1, 1)
    p = np.hstack([x, nodes, xb])
    return np.diff(p, axis=1)
