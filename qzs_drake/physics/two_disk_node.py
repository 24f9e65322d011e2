"""The massless node between two coned disks in series, with their end stops: one solver.

Seed 000 (Fig. 6, corrected in ../shared/notes/seed-digest.md): the top disk (mass side)
is compressed by ``D - u`` and the bottom disk by ``u``, ``D = x_base - x_mass`` the
stack's total compression and ``u = x_base - x_node`` the node deflection (m).  The node
carries no mass, so both disks carry the same force:

    g(u; D) = P_top(D - u) - P_bottom(u) = 0,

with P the Almen-Laszlo law plus the seat contact of each disk
(:meth:`ConedDisk.force_with_stop_n`).  Without contact g is a cubic in u whose leading
coefficient -(a3 + b3) is negative, so it has one or three real roots, found here in
closed form (Cardano / Viete on the variable scaled by the largest cone height, so the
arithmetic stays O(1) at any disk size) and polished by one Newton step.  A root is
*internally stable* (stable with the mass held, i.e. under displacement control of D)
when dg/du = -(k_top + k_bottom) < 0; between two stable roots lies an unstable one.

Contact.  The cubic roots are valid where neither disk is past its stop.  Where one or
both are, g is the cubic plus a monotone contact term that grows without bound, so each
contact interval of u holds a root only if g changes sign across it; that root is found
by Newton safeguarded by bisection.  If every cubic root lies in the contact-free box,
they are the only roots (the contact terms only push g further from zero there): the
common case costs one closed-form cubic.

Branch.  :meth:`TwoDiskNode.select` returns the internally stable root nearest a
previous node deflection (the branch the node is on); with no previous one, the stable
root of least strain energy.  When the branch has ended at a fold the nearest stable
root is on another branch: the node snaps (see ``elements/disk_stack.py``).

API for vectorised users (calibration, static fits): :func:`solve_two_disk_node` takes
arrays of total deflections and previous node deflections and returns node deflections,
forces and stack stiffnesses (:class:`NodeSolution`).  AutoDiffXd users take one Newton
step from the float solution (:meth:`TwoDiskNode.newton_step`), which gives the
implicit-function derivative du/dD = k_top / (k_top + k_bottom) exactly.

Lift-off (the stack does not pull) is the stack's business, not the node's: see
:func:`qzs_drake.physics.disk_stack.stack_force_on_mass_n`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qzs_drake.checks import ParameterError, finite_values
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.polynomial import real_cubic_roots_closed_form

_TWO_PI_3 = 2.0 * math.pi / 3.0


@dataclass(frozen=True)
class NodeSolution:
    """Vectorised node solutions (arrays of the shape of D).  SI: m, N, N/m."""

    node_deflection_m: np.ndarray  # u = compression of the bottom disk
    top_deflection_m: np.ndarray  # D - u
    force_n: np.ndarray  # common force of both disks (elastic; may be < 0 in tension)
    stiffness_n_per_m: np.ndarray  # series stiffness k_t k_b / (k_t + k_b)
    internally_stable: np.ndarray  # bool: k_t + k_b > 0


class TwoDiskNode:
    """The node between ``top`` (mass side) and ``bottom`` coned disks, end stops included.

    Parameters
    ----------
    top, bottom : ConedDisk
        The disk on the mass side and the one on the base.

    Examples
    --------
    Identical disks share any compression equally (by symmetry).

    >>> from qzs_drake.physics.coned_disk import ConedDisk
    >>> disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200, force_form="seed")
    >>> node = TwoDiskNode(disk, disk)
    >>> round(node.select(1.0e-3) * 1e3, 9)
    0.5
    """

    def __init__(self, top: ConedDisk, bottom: ConedDisk):
        self.top, self.bottom = top, bottom
        a3, a2, a1, _ = top.polynomial_coefficients()
        b3, b2, b1, _ = bottom.polynomial_coefficients()
        self._a = (a3, a2, a1)
        self._b = (b3, b2, b1)
        self.length_scale_m = max(top.cone_height_m, bottom.cone_height_m)
        #: the disks' unchecked laws (this solver is the systems' inner loop)
        self.top_law, self.bottom_law = top.law, bottom.law
        self.force_scale_n = max(abs(top.law.force_n(top.cone_height_m)), abs(bottom.law.force_n(bottom.cone_height_m)))
        self.top_stop_m = top.stop_deflection_m
        self.bottom_stop_m = bottom.stop_deflection_m
        self._w = min(top.seating_depth_m, bottom.seating_depth_m)
        kt_min = top.law.stiffness_n_per_m(top.cone_height_m)  # the cubic's stiffness is least at flat
        kb_min = bottom.law.stiffness_n_per_m(bottom.cone_height_m)
        #: True when g is strictly decreasing for every D: one node solution, no branches.
        self.unique = bool(kt_min + kb_min > 0.0)

    # ------------------------------------------------------------ pieces
    def cubic_coefficients(self, D):
        """(c3, c2, c1, c0) of the contact-free g(u) = P_top(D - u) - P_bottom(u) (SI)."""
        a3, a2, a1 = self._a
        b3, b2, b1 = self._b
        return (-a3 - b3, 3.0 * a3 * D + a2 - b2, -3.0 * a3 * D * D - 2.0 * a2 * D - a1 - b1,
                ((a3 * D + a2) * D + a1) * D)

    def residual_n(self, D, u):
        """g(u; D) (N), end stops included.  float or array."""
        return self.top_law.force_with_stop_n(D - u) - self.bottom_law.force_with_stop_n(u)

    def slope_n_per_m(self, D, u):
        """dg/du (N/m) = -(k_top + k_bottom), end stops included."""
        return -(self.top_law.stiffness_with_stop_n_per_m(D - u) + self.bottom_law.stiffness_with_stop_n_per_m(u))

    def strain_energy_j(self, D, u) -> float:
        """Strain energy (J) of both disks and their seat contacts at the split (D - u, u)."""
        total = 0.0
        for law, s in ((self.top_law, D - u), (self.bottom_law, u)):
            total += law.c3 * s ** 4 / 4.0 + law.c2 * s ** 3 / 3.0 + law.c1 * s ** 2 / 2.0 + law.stop_energy_j(s)
        return total

    # ------------------------------------------------------ scalar (float)
    def roots(self, D: float) -> list[float]:
        """Every node deflection u (m) with g(u; D) = 0, ascending (float D)."""
        D = float(D)
        lo_edge, hi_edge = D - self.top_stop_m, self.bottom_stop_m  # top / bottom in contact beyond
        cubic = _cubic_roots_scaled(*self.cubic_coefficients(D), self.length_scale_m)
        tol = 1e-12 * self.length_scale_m  # a root on an edge carries no contact force
        free = [u for u in cubic if lo_edge - tol <= u <= hi_edge + tol]
        if len(free) == len(cubic):
            return free  # no cubic root in a contact interval: the contact adds none
        out = list(free)
        e1, e2 = min(lo_edge, hi_edge), max(lo_edge, hi_edge)
        if math.isfinite(e1) and self.residual_n(D, e1) < 0.0:  # g -> +inf as u -> -inf
            out.append(self._bracketed_root(D, e1, -1.0))
        if math.isfinite(e2) and self.residual_n(D, e2) > 0.0:  # g -> -inf as u -> +inf
            out.append(self._bracketed_root(D, e2, +1.0))
        if lo_edge > hi_edge:  # both disks past their stops in (hi_edge, lo_edge)
            g1, g2 = self.residual_n(D, hi_edge), self.residual_n(D, lo_edge)
            if g1 > 0.0 > g2:
                out.append(self._safeguarded_newton(D, hi_edge, lo_edge))
        if not out:  # g falls from +inf to -inf: there is always a root; bracket it
            lo, hi, step = min(e1, e2), max(e1, e2), self._w
            while self.residual_n(D, lo) <= 0.0:
                lo, step = lo - step, 2.0 * step
            step = self._w
            while self.residual_n(D, hi) >= 0.0:
                hi, step = hi + step, 2.0 * step
            out.append(self._safeguarded_newton(D, lo, hi))
        return sorted(out)

    def _bracketed_root(self, D, edge, direction):
        """The root beyond ``edge`` (direction -1: below, +1: above), where g changes sign."""
        step = self._w
        g_edge = self.residual_n(D, edge)
        far = edge + direction * step
        for _ in range(200):
            if self.residual_n(D, far) * g_edge <= 0.0:
                break
            step *= 2.0
            far = edge + direction * step
        return self._safeguarded_newton(D, min(edge, far), max(edge, far))

    def _safeguarded_newton(self, D, lo, hi):
        """Root of g in [lo, hi] where g(lo) and g(hi) differ in sign: Newton kept in the bracket."""
        g_lo = self.residual_n(D, lo)
        u = 0.5 * (lo + hi)
        tol = 1e-15 * self.length_scale_m
        for _ in range(200):
            g = self.residual_n(D, u)
            if g == 0.0:
                return u
            if (g > 0.0) == (g_lo > 0.0):
                lo, g_lo = u, g
            else:
                hi = u
            dg = self.slope_n_per_m(D, u)
            new = u - g / dg if dg != 0.0 else 0.5 * (lo + hi)
            if not (lo < new < hi):
                new = 0.5 * (lo + hi)
            if abs(new - u) <= tol or hi - lo <= tol:
                return new
            u = new
        return u

    def select(self, D: float, previous_u: float | None = None) -> float:
        """The internally stable node deflection u (m) at D nearest ``previous_u`` (float).

        With no previous one: the stable root of least strain energy.  Where every root is
        unstable (never, for disks with k_c > 0 stops) the nearest root is returned.
        """
        roots = self.roots(D)
        if len(roots) == 1:
            return roots[0]
        stable = [u for u in roots if self.slope_n_per_m(D, u) < 0.0] or roots
        if previous_u is None:
            return min(stable, key=lambda u: self.strain_energy_j(D, u))
        return min(stable, key=lambda u: abs(u - previous_u))

    def follow(self, D: float, previous_roots=None, previous_index=None):
        """Branch following by root counting (exact, no step-size heuristic; float D).

        ``previous_roots``: every root at the previous D (ascending), ``previous_index``:
        the one the node was on.  Roots change in number only at folds.  Same number:
        the node keeps its index.  Otherwise it takes the internally stable root nearest
        its old one, and it has *snapped* when that root is nearer another stable old root
        than its own (3 -> 1 roots: its branch ended in a fold).  No history: the stable
        root of least strain energy.

        Returns ``(roots, index, snapped)``; the node deflection is ``roots[index]``.
        """
        roots = self.roots(D)
        if previous_roots is None:
            u = self.select(D, None)
            return roots, roots.index(u), False
        if len(roots) == len(previous_roots):
            return roots, previous_index, False
        old = previous_roots[previous_index]
        stable = [i for i, u in enumerate(roots) if self.slope_n_per_m(D, u) < 0.0] or list(range(len(roots)))
        index = min(stable, key=lambda i: abs(roots[i] - old))
        others = [u for i, u in enumerate(previous_roots) if i != previous_index]
        snapped = any(abs(roots[index] - u) < abs(roots[index] - old) for u in others)
        return roots, index, snapped

    def contact_free_root(self, D: float):
        """The hot path for a stack with a unique split (``self.unique``), float D.

        g is then strictly decreasing, so the cubic has one real root (Cardano).  Returns
        it if neither disk is past its stop there, else None (use :meth:`select`).  The
        same Cardano arithmetic as :func:`_cubic_roots_scaled`, inline for speed (about 1.5 us
        against 3 us; 35 000 calls in the seed-000 sweep benchmark).
        """
        a3, a2, a1 = self._a
        b3, b2, b1 = self._b
        L = self.length_scale_m
        inv = 1.0 / ((-a3 - b3) * L)
        a = (3.0 * a3 * D + a2 - b2) * inv
        b = (-3.0 * a3 * D * D - 2.0 * a2 * D - a1 - b1) * inv / L
        c = ((a3 * D + a2) * D + a1) * D * inv / (L * L)
        shift = a / 3.0
        p = b - a * shift
        q = (2.0 * shift * shift - b) * shift + c
        disc = 0.25 * q * q + p * p * p / 27.0
        if disc <= 0.0:
            return None
        sq = disc ** 0.5
        m, n = -0.5 * q + sq, -0.5 * q - sq
        y = (m ** (1.0 / 3.0) if m >= 0.0 else -((-m) ** (1.0 / 3.0))) + \
            (n ** (1.0 / 3.0) if n >= 0.0 else -((-n) ** (1.0 / 3.0))) - shift
        dy = (3.0 * y + 2.0 * a) * y + b
        if dy != 0.0:
            y -= (((y + a) * y + b) * y + c) / dy
        u = y * L
        if D - u > self.top_stop_m or u > self.bottom_stop_m:
            return None
        return u

    def newton_step(self, D_T, u: float):
        """One Newton step in D's scalar type from the float root u: u_T = u - g(u; D_T) / g'(u).

        Exact implicit-function derivatives du/dD = k_top / (k_top + k_bottom) for AutoDiffXd.
        """
        return u - self.residual_n(D_T, u) / self.slope_n_per_m(_value(D_T), u)

    # --------------------------------------------------------- vectorised
    def solve(self, D_m, previous_node_deflection_m=None) -> NodeSolution:
        """Vectorised :meth:`select` over arrays of D (m) and previous u (m, or NaN / None).

        The contact-free closed form runs on the whole array; the elements where a cubic
        root falls in a contact interval are finished by :meth:`select` one by one.
        ``D_m``: finite numbers (m), ``previous_node_deflection_m`` finite or NaN (ParameterError
        naming them otherwise).  The scalar methods (:meth:`roots`, :meth:`select`, :meth:`follow`,
        :meth:`contact_free_root`, :meth:`newton_step`) are the systems' inner loop: unchecked.
        """
        D = np.asarray(finite_values(D_m, "total_deflection_m", unit="m"), dtype=float)
        if previous_node_deflection_m is not None:
            p = np.asarray(previous_node_deflection_m, dtype=float)
            if np.any(np.isinf(p)):
                raise ParameterError("previous_node_deflection_m: must be finite (or NaN: none), got inf")
        shape = D.shape
        D = D.reshape(-1)
        if previous_node_deflection_m is None:
            prev = np.full(D.shape, np.nan)
        else:
            prev = np.broadcast_to(np.asarray(previous_node_deflection_m, dtype=float), shape).reshape(-1)
        c3, c2, c1, c0 = self.cubic_coefficients(D)
        R = _cubic_roots_scaled_array(np.full(D.shape, c3), c2, c1, c0, self.length_scale_m)  # (n, 3), NaN
        lo_edge = D - self.top_stop_m
        tol = 1e-12 * self.length_scale_m
        inside = np.isnan(R) | ((R >= lo_edge[:, None] - tol) & (R <= self.bottom_stop_m + tol))
        fast = np.all(inside, axis=1)
        n_roots = np.sum(~np.isnan(R), axis=1)
        u = R[:, 0].copy()  # one root: the first column (ascending, NaN where absent)
        multi = np.flatnonzero(n_roots > 1)
        if multi.size:  # the internally stable root nearest the previous one; without one, least energy
            Rm, Dm, pm = R[multi], D[multi, None], prev[multi]
            valid = ~np.isnan(Rm)
            Rz = np.where(valid, Rm, 0.0)
            stable = valid & (self.slope_n_per_m(Dm, Rz) < 0.0)
            usable = np.where(stable.any(axis=1)[:, None], stable, valid)
            fresh = np.isnan(pm)
            pick = np.zeros(multi.size, dtype=int)
            if not fresh.all():
                dist = np.where(usable, np.abs(Rm - np.where(fresh, 0.0, pm)[:, None]), np.inf)
                pick = np.argmin(dist, axis=1)
            if fresh.any():
                energy = np.where(usable[fresh], self._energy_array(Dm[fresh], Rz[fresh]), np.inf)
                pick[fresh] = np.argmin(energy, axis=1)
            u[multi] = Rm[np.arange(multi.size), pick]
        for i in np.flatnonzero(~fast):
            u[i] = self.select(float(D[i]), None if np.isnan(prev[i]) else float(prev[i]))
        kt = self.top_law.stiffness_with_stop_n_per_m(D - u)
        kb = self.bottom_law.stiffness_with_stop_n_per_m(u)
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.where(kt + kb != 0.0, kt * kb / (kt + kb), 0.0)
        return NodeSolution(u.reshape(shape), (D - u).reshape(shape),
                            self.bottom_law.force_with_stop_n(u).reshape(shape), k.reshape(shape),
                            (kt + kb > 0.0).reshape(shape))

    def _energy_array(self, D, u):
        total = 0.0
        for disk, s in ((self.top, D - u), (self.bottom, u)):
            c3, c2, c1, _ = disk.polynomial_coefficients()
            p = np.maximum(s - disk.stop_deflection_m, 0.0)
            w = disk.seating_depth_m
            stop = disk.contact_stiffness_n_per_m * (0.5 * p * p - w * p + w * w * np.log1p(p / w))
            total = total + c3 * s ** 4 / 4.0 + c2 * s ** 3 / 3.0 + c1 * s ** 2 / 2.0 + stop
        return total


def solve_two_disk_node(top: ConedDisk, bottom: ConedDisk, total_deflection_m,
                        previous_node_deflection_m=None) -> NodeSolution:
    """Node deflections, forces and stiffnesses of a two-disk stack, vectorised.

    Parameters
    ----------
    top, bottom : ConedDisk
        Mass-side and base-side disks.
    total_deflection_m : array_like
        Stack compressions D (m).
    previous_node_deflection_m : array_like, float or None, optional
        Previous node deflections u (m) that pick the branch (NaN or None: least strain
        energy).

    Returns
    -------
    NodeSolution
        Arrays of the shape of D: node and top deflections (m), force (N), series
        stiffness (N/m), internal stability.

    Examples
    --------
    Past both seats (2.82 mm) the stack is solid: mega-newtons for 0.2 mm more.

    >>> from qzs_drake.physics.coned_disk import ConedDisk
    >>> disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200, force_form="seed")
    >>> sol = solve_two_disk_node(disk, disk, [0.5e-3, 1.0e-3, 3.0e-3])
    >>> [round(u * 1e3, 6) for u in sol.node_deflection_m.tolist()]
    [0.25, 0.5, 1.5]
    >>> bool(sol.force_n[2] > 1e6)
    True
    """
    return TwoDiskNode(top, bottom).solve(total_deflection_m, previous_node_deflection_m)


def _value(x):
    return x.value() if hasattr(x, "value") else x


def _depressed_cubic(c3, c2, c1, c0, L):
    """y = u / L: monic y^3 + a y^2 + b y + c, its shift a/3, the depressed cubic's p and q,
    and the discriminant q^2/4 + p^3/27 (> 0: one real root).  Floats or arrays."""
    a = c2 / (c3 * L)
    b = c1 / (c3 * L * L)
    c = c0 / (c3 * L * L * L)
    shift = a / 3.0
    p = b - a * shift
    q = (2.0 * shift * shift - b) * shift + c
    return a, b, c, shift, p, q, 0.25 * q * q + p * p * p / 27.0


def _cubic_roots_scaled(c3, c2, c1, c0, L):
    """Real roots (ascending) of c3 u^3 + c2 u^2 + c1 u + c0, solved for y = u / L (floats),
    by :func:`qzs_drake.physics.polynomial.real_cubic_roots_closed_form` (Cardano / Viete,
    one Newton step); the scaling keeps every coefficient O(1) at any disk size."""
    return [y * L for y in real_cubic_roots_closed_form(c3 * L * L * L, c2 * L * L, c1 * L, c0)]


def _cubic_roots_scaled_array(c3, c2, c1, c0, L):
    """Vectorised :func:`_cubic_roots_scaled` (the same Cardano / Viete closed form on arrays):
    an (n, 3) array, ascending, NaN where absent.  The trigonometric (three-root) form is
    evaluated only on the rows that have three roots."""
    a, b, c, shift, p, q, disc = _depressed_cubic(c3, c2, c1, c0, L)
    one = disc > 0.0
    Y = np.full((np.size(disc), 3), np.nan)
    if one.any():
        sq = np.sqrt(disc[one])
        qo = q[one]
        Y[one, 0] = np.cbrt(-0.5 * qo + sq) + np.cbrt(-0.5 * qo - sq) - shift[one]
    three = ~one
    triple = np.zeros(one.shape, dtype=bool)
    if three.any():
        pt, qt = p[three], q[three]
        with np.errstate(invalid="ignore", divide="ignore"):
            r = 2.0 * np.sqrt(np.maximum(-pt / 3.0, 0.0))
            arg = np.clip(np.where(r > 0.0, 3.0 * qt / (pt * r), 0.0), -1.0, 1.0)
        phi = np.arccos(arg) / 3.0
        roots = np.stack([r * np.cos(phi - _TWO_PI_3 * k) - shift[three] for k in range(3)], axis=1)
        roots.sort(axis=1)
        Y[three] = roots
        triple[three] = r == 0.0
    dy = (3.0 * Y + 2.0 * a[:, None]) * Y + b[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        step = np.where(dy != 0.0, (((Y + a[:, None]) * Y + b[:, None]) * Y + c[:, None]) / dy, 0.0)
    Y = Y - step
    # r == 0 (triple root) gives three equal roots: keep one
    Y[:, 1:] = np.where(triple[:, None], np.nan, Y[:, 1:])
    return Y * L
