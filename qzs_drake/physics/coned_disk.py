"""Force law of one coned-disk (Belleville) spring: Almen-Laszlo.

Two named forms are provided. Both are cubic polynomials in the deflection s,

    F(s) = A * s * (h0 - s) * (h0 - s/2) + B * s,

so force and tangent stiffness are exact, cheap, and work unchanged for float,
numpy arrays and Drake's AutoDiffXd.

* ``"din"`` -- DIN EN 16983 (ex DIN 2092), disks without contact flats (K4 = 1):

      F = 4 E / (1 - nu^2) * t^4 / (K1 De^2) * (s/t) * [(h0/t - s/t)(h0/t - s/(2t)) + 1]
      K1 = (1/pi) ((d - 1)/d)^2 / ((d + 1)/(d - 1) - 2/ln d),   d = De/Di

  This is the default for new designs.  Zero stiffness at flat when h0/t = sqrt(2).

* ``"seed"`` -- the presentation form of seed 000 (Appendix E, after Gilmore et al.):

      P = E pi / a^2 (alpha/(alpha - 1))^2 * s * [(h - s)(h - s/2) M + N]
      alpha = a/b,  M = ((alpha + 1)/(alpha - 1) - 2/ln alpha) t,  N = t^3 ln(alpha) / 6

  (a, b outer and inner radius).  It has no 1/(1 - nu^2) and a different constant in
  N: for the seed geometry it gives 0.916 x DIN and its zero-stiffness threshold is
  h/t = 1.4164 instead of sqrt(2) (checked in ../shared/notes/seed-digest.md).  Use
  it to reproduce seed 000.

End stop (issue 8 point 5).  Real stacks bottom out: a disk pressed past flat meets its
seat.  ``force_with_stop_n`` adds a stiff unilateral contact once the deflection passes
the stop ``s_stop = h0 + stop_clearance_m``:

    F_stop(p) = k_c p^2 / (p + w)   for p = s - s_stop > 0,   0 otherwise

* ``k_c = E A / t`` (``contact_stiffness_n_per_m``), A = pi/4 (De^2 - Di^2): once the disk
  lies on its seat, what is left is the through-thickness compression of the steel annulus
  (an upper bound: the seat's own compliance is ignored).  Seed disk: 2.16e11 N/m, about
  1e7 times the stack's 24.5 N/mm.
* ``w = t / 50`` (``seating_depth_m``, 10 um for t = 0.5 mm): the contact is established
  progressively over the form and flatness deviations of disk and seat (tens of um on
  the free height of a DIN 2093 disk).  The law is C^1: force and stiffness are zero at
  touch-down and the stiffness rises to k_c over a few w; no event is needed, and RK5 and
  AutoDiffXd see a continuous stiffness.
* ``stop_clearance_m`` (default: one cone height, so ``s_stop = 2 h0``, the mirror image of
  the free cone): how far past flat the seats let the disk invert.  The measured seed
  stack (``tests/data/iitb_static_stack.csv``) is pressed to 2.5 mm, 1.8 x its flat height
  of 1.41 mm, without a hard stop, and seed 000 runs 11.2 kg at 1.68 mm: its seats let the
  disks pass flat, so a stop at flat would contradict the data.  Give
  ``stop_clearance_m=0`` for disks seated on flat plates (bottoming at flat), or
  ``math.inf`` for no stop.

All quantities are SI (m, N, Pa) unless a name says otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from qzs_drake.checks import check_physical_range, finite_number, finite_values, is_autodiff
from qzs_drake.physics.polynomial import real_cubic_roots

FORCE_FORMS = ("din", "seed")


@dataclass(frozen=True)
class ConedDisk:
    """One coned-disk spring.  Lengths in metres, modulus in pascals.

    Parameters
    ----------
    outer_diameter_m, inner_diameter_m : float
        De > Di (m).
    thickness_m, cone_height_m : float
        t and the free cone height h0 (m).
    youngs_modulus_pa : float
        E (Pa).
    poisson_ratio : float, optional
        nu, in [0, 0.5); used by the "din" form only.
    force_form : {"din", "seed"}, optional
        The Almen-Laszlo variant (module docstring).
    stop_clearance_m : float or None, optional
        How far past flat the seats let the disk go (m); None: one cone height.

    Notes
    -----
    Deflection ``s`` is the axial compression of this disk from its free height;
    ``s = cone_height_m`` is flat.

    Examples
    --------
    DIN 2093 catalogue, A40 at s = 0.75 h0: 6500 N.

    >>> a40 = ConedDisk.from_mm(40, 20.4, 2.25, 0.90, youngs_modulus_gpa=206, poisson_ratio=0.3)
    >>> round(a40.force_n(0.75 * a40.cone_height_m))
    6500

    The seed disk (seed form): zero stiffness at flat for h0/t = 1.4164, seat at 2 h0.

    >>> disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200, force_form="seed")
    >>> round(disk.zero_stiffness_height_to_thickness, 4), round(disk.stop_deflection_m * 1e3, 3)
    (1.4164, 1.41)
    """

    outer_diameter_m: float
    inner_diameter_m: float
    thickness_m: float
    cone_height_m: float
    youngs_modulus_pa: float
    poisson_ratio: float = 0.3
    force_form: str = "din"
    stop_clearance_m: float | None = None  # past flat; None: one cone height (s_stop = 2 h0)

    def __post_init__(self):
        for name in ("outer_diameter_m", "inner_diameter_m", "thickness_m",
                     "cone_height_m", "youngs_modulus_pa"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"ConedDisk: {name} must be a finite number > 0, got {value!r}")
        if self.outer_diameter_m <= self.inner_diameter_m:
            raise ValueError(
                "ConedDisk: outer_diameter_m must exceed inner_diameter_m "
                f"(De {self.outer_diameter_m!r} <= Di {self.inner_diameter_m!r})")
        if not (0.0 <= self.poisson_ratio < 0.5):
            raise ValueError(f"ConedDisk: poisson_ratio must be in [0, 0.5), got {self.poisson_ratio!r}")
        if self.force_form not in FORCE_FORMS:
            raise ValueError(f"ConedDisk: force_form must be one of {FORCE_FORMS}, got {self.force_form!r}")
        c = self.stop_clearance_m
        if c is not None and (not isinstance(c, (int, float)) or math.isnan(c) or c < 0):
            raise ValueError(f"ConedDisk: stop_clearance_m must be a number >= 0 (or None), got {c!r}")

    @classmethod
    def from_mm(cls, outer_diameter_mm, inner_diameter_mm, thickness_mm, cone_height_mm,
                youngs_modulus_gpa, poisson_ratio=0.3, force_form="din", stop_clearance_mm=None):
        """Build from catalogue units (mm, GPa); ``stop_clearance_mm`` past flat (None: h0)."""
        for name, value in (("outer_diameter_mm", outer_diameter_mm),
                            ("inner_diameter_mm", inner_diameter_mm),
                            ("thickness_mm", thickness_mm),
                            ("cone_height_mm", cone_height_mm),
                            ("youngs_modulus_gpa", youngs_modulus_gpa)):
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"ConedDisk: {name} must be a finite number > 0, got {value!r}")
        return cls(outer_diameter_mm * 1e-3, inner_diameter_mm * 1e-3, thickness_mm * 1e-3,
                   cone_height_mm * 1e-3, youngs_modulus_gpa * 1e9, poisson_ratio, force_form,
                   None if stop_clearance_mm is None else stop_clearance_mm * 1e-3)

    def with_changes(self, **changes) -> "ConedDisk":
        return replace(self, **changes)

    # ------------------------------------------------------------------ shape
    @property
    def diameter_ratio(self) -> float:
        """d = De/Di (= alpha = a/b of the seed)."""
        return self.outer_diameter_m / self.inner_diameter_m

    @property
    def height_to_thickness(self) -> float:
        """h0/t, the ratio that sets the regime (sqrt(2): zero stiffness at flat)."""
        return self.cone_height_m / self.thickness_m

    @property
    def k1(self) -> float:
        """DIN EN 16983 constant K1 (dimensionless)."""
        d = self.diameter_ratio
        return (1.0 / math.pi) * ((d - 1.0) / d) ** 2 / ((d + 1.0) / (d - 1.0) - 2.0 / math.log(d))

    @cached_property
    def cubic_coefficients(self) -> tuple[float, float]:
        """(A, B) of F(s) = A s (h0 - s)(h0 - s/2) + B s, in N/m^3 and N/m."""
        E, t, De = self.youngs_modulus_pa, self.thickness_m, self.outer_diameter_m
        if self.force_form == "din":
            # DIN EN 16983 Eq. for F without contact flats: expanded t^4 (s/t)[...]
            c = 4.0 * E / (1.0 - self.poisson_ratio ** 2) / (self.k1 * De ** 2)
            return c * t, c * t ** 3
        # Seed 000, Appendix E (Almen-Laszlo as the seed presents it)
        alpha = self.diameter_ratio
        a = 0.5 * De
        c = E * math.pi / a ** 2 * (alpha / (alpha - 1.0)) ** 2
        m_coeff = ((alpha + 1.0) / (alpha - 1.0) - 2.0 / math.log(alpha)) * t
        n_coeff = t ** 3 * math.log(alpha) / 6.0
        return c * m_coeff, c * n_coeff

    @property
    def zero_stiffness_height_to_thickness(self) -> float:
        """h0/t at which the stiffness at flat is exactly zero for this force form."""
        A, B = self.cubic_coefficients
        # F'(h0) = -A h0^2 / 2 + B = 0  ->  h0 = sqrt(2 B / A)
        return math.sqrt(2.0 * B / A) / self.thickness_m

    # ------------------------------------------------------------------ law
    @cached_property
    def law(self) -> "DiskLaw":
        """The same laws without argument checks (:class:`DiskLaw`): what the systems and solvers
        evaluate in their inner loops."""
        return DiskLaw(self)

    @property
    def geometric_range_m(self) -> tuple[float, float]:
        """(h0 - b, h0 + b), b = (De - Di) / 2 (m): the deflections of the cone turned vertical, upward
        and inverted.  No deflection of this disk lies outside; the public laws warn of one there
        (:class:`~qzs_drake.checks.RangeWarning`)."""
        b = 0.5 * (self.outer_diameter_m - self.inner_diameter_m)
        return self.cone_height_m - b, self.cone_height_m + b

    @cached_property
    def _quiet_ranges(self) -> tuple:
        """((lo, hi) without the seat, (lo, hi) with it): deflections no check speaks of (a float inside
        passes at the cost of two comparisons; NaN fails them and takes the full check)."""
        lo, hi = self.geometric_range_m
        tol = 1e-3 * self.cone_height_m
        quiet_lo = max(lo, -tol)
        return (quiet_lo, min(hi, self.stop_deflection_m + tol)), (quiet_lo, hi)

    def _deflection(self, deflection_m, seat: bool):
        """The checked argument of a public law (``seat``: the law includes the seat contact)."""
        if type(deflection_m) is float:
            lo, hi = self._quiet_ranges[seat]
            if lo <= deflection_m <= hi:
                return deflection_m
        if is_autodiff(deflection_m):
            return deflection_m  # the systems' own values: checked where they come from
        s = finite_values(deflection_m, "deflection_m", unit="m")
        lo, hi = self.geometric_range_m
        if not check_physical_range(s, "deflection_m", lo, hi, what="the disk's geometric range", action="warn",
                                    hint=_geometry_hint(s, lo, hi), stacklevel=4):
            return s  # one warning: the geometric one says more
        top = math.inf if seat else self.stop_deflection_m
        if seat:
            hint = "below 0 the disk is stretched above its free height: a disk on its seats lifts off"
        else:
            hint = (f"below 0 the disk is stretched above its free height (a disk on its seats lifts off); past "
                    f"{top * 1e3:.6g} mm it lies on its seat, which this law leaves out: force_with_stop_n, "
                    f"stiffness_with_stop_n_per_m")
        check_physical_range(s, "deflection_m", 0.0, top, what="the seated range", hint=hint, action="warn",
                             tolerance=1e-3 * self.cone_height_m, stacklevel=4)
        return s

    def force_n(self, deflection_m):
        """Almen-Laszlo axial force (N), without the seat contact.

        Parameters
        ----------
        deflection_m : float, array_like or AutoDiffXd
            Compression s (m) from the free height.  A list or array is vectorised.  Refused
            (ParameterError, naming it): a string, None, a bool, NaN or inf.  Warned
            (:class:`~qzs_drake.checks.RangeWarning`, naming it and the bound): a deflection outside
            :attr:`geometric_range_m`, which no disk reaches (0.675 for 0.675 mm: the message says
            so); below 0 (a stretched disk) or past :attr:`stop_deflection_m` (on its seat:
            :meth:`force_with_stop_n`), by more than 1e-3 h0.  AutoDiffXd passes unchecked.

        Returns
        -------
        float, numpy.ndarray of the shape of the argument, or AutoDiffXd: F(s) (N).
        """
        return self.law.force_n(self._deflection(deflection_m, seat=False))

    def stiffness_n_per_m(self, deflection_m):
        """Tangent stiffness dF/ds (N/m) at compression ``deflection_m`` (m; checked as in :meth:`force_n`)."""
        return self.law.stiffness_n_per_m(self._deflection(deflection_m, seat=False))

    def polynomial_coefficients(self) -> tuple[float, float, float, float]:
        """Force as c3 s^3 + c2 s^2 + c1 s + c0 (highest power first, SI)."""
        A, B = self.cubic_coefficients
        h = self.cone_height_m
        # A s (h^2 - 1.5 h s + 0.5 s^2) + B s
        return 0.5 * A, -1.5 * A * h, A * h * h + B, 0.0

    def stationary_deflections_m(self) -> tuple[float, ...]:
        """Deflections where the stiffness is zero (the turning points), ascending."""
        A, B = self.cubic_coefficients
        h = self.cone_height_m
        # 1.5 A s^2 - 3 A h s + (A h^2 + B) = 0
        disc = (3.0 * A * h) ** 2 - 4.0 * 1.5 * A * (A * h * h + B)
        if disc < 0.0:
            return ()
        root = math.sqrt(disc)
        return ((3.0 * A * h - root) / (3.0 * A), (3.0 * A * h + root) / (3.0 * A))

    def deflections_at_force_m(self, force_n: float) -> list[float]:
        """Every real deflection s with F(s) = force_n, ascending (1 or 3 roots).  ``force_n``: a finite
        number (N)."""
        return self.law.deflections_at_force_m(finite_number(force_n, "force_n", unit="N"))

    # ------------------------------------------------------------- end stop
    @property
    def stop_deflection_m(self) -> float:
        """Deflection (m) at which the disk meets its seat: h0 + stop clearance."""
        c = self.cone_height_m if self.stop_clearance_m is None else self.stop_clearance_m
        return self.cone_height_m + c

    @cached_property
    def contact_stiffness_n_per_m(self) -> float:
        """k_c = E A / t (N/m): through-thickness stiffness of the annulus on its seat."""
        area = 0.25 * math.pi * (self.outer_diameter_m ** 2 - self.inner_diameter_m ** 2)
        return self.youngs_modulus_pa * area / self.thickness_m

    @property
    def seating_depth_m(self) -> float:
        """w = t / 50 (m): depth over which the seat contact is established."""
        return self.thickness_m / 50.0

    def stop_force_n(self, deflection_m):
        """Seat contact force (N) k_c p^2 / (p + w), p = s - s_stop > 0; float, array or AutoDiffXd
        (``deflection_m`` checked as in :meth:`force_n`, the seat included)."""
        return self.law.stop_force_n(self._deflection(deflection_m, seat=True))

    def stop_stiffness_n_per_m(self, deflection_m):
        """d(stop force)/ds (N/m) = k_c p (p + 2 w) / (p + w)^2."""
        return self.law.stop_stiffness_n_per_m(self._deflection(deflection_m, seat=True))

    def stop_energy_j(self, deflection_m):
        """Strain energy (J) stored in the seat contact: k_c [p^2/2 - w p + w^2 ln(1 + p/w)]."""
        s = finite_number(deflection_m, "deflection_m", unit="m")
        lo, hi = self.geometric_range_m
        check_physical_range(s, "deflection_m", lo, hi, what="the disk's geometric range", action="warn",
                             hint=_geometry_hint(s, lo, hi))
        return self.law.stop_energy_j(s)

    def force_with_stop_n(self, deflection_m):
        """Almen-Laszlo force plus the seat contact (N).  float, array_like or AutoDiffXd
        (``deflection_m`` checked as in :meth:`force_n`; past the stop is what this law is for).

        Examples
        --------
        Short of the stop it is the plain law; on the seat, solid steel.

        >>> disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200, force_form="seed")
        >>> disk.force_with_stop_n(0.5e-3) == disk.force_n(0.5e-3)
        True
        >>> disk.force_with_stop_n(disk.stop_deflection_m + 1e-3) > 1e8
        True
        """
        return self.law.force_with_stop_n(self._deflection(deflection_m, seat=True))

    def stiffness_with_stop_n_per_m(self, deflection_m):
        """Tangent stiffness (N/m) of ``force_with_stop_n``."""
        return self.law.stiffness_with_stop_n_per_m(self._deflection(deflection_m, seat=True))

    def deflections_at_force_with_stop_m(self, force_n: float) -> list[float]:
        """Every deflection s (m) with ``force_with_stop_n(s) = force_n``, ascending.

        The cubic's roots short of the stop, plus the one on the seat past the stop when
        the force there is below ``force_n`` (the contact law rises without bound).
        ``force_n``: a finite number (N).
        """
        return self.law.deflections_at_force_with_stop_m(finite_number(force_n, "force_n", unit="N"))


class DiskLaw:
    """The law of one :class:`ConedDisk` without argument checks (``disk.law``).

    The same methods as the disk's, for float, numpy arrays and AutoDiffXd: what Drake's systems,
    the node solver and the stack's searches evaluate in their inner loops (millions of calls,
    arguments of their own making).  A user calls the disk's methods, which check.
    """

    __slots__ = ("a", "b", "h", "stop", "k_c", "w", "c3", "c2", "c1")

    def __init__(self, disk: ConedDisk):
        self.a, self.b = disk.cubic_coefficients
        self.h = disk.cone_height_m
        self.stop = disk.stop_deflection_m
        self.k_c = disk.contact_stiffness_n_per_m
        self.w = disk.seating_depth_m
        self.c3, self.c2, self.c1, _ = disk.polynomial_coefficients()

    def force_n(self, s):
        A, B, h = self.a, self.b, self.h
        return A * s * (h - s) * (h - 0.5 * s) + B * s

    def stiffness_n_per_m(self, s):
        A, B, h = self.a, self.b, self.h
        return A * (h * h - 3.0 * h * s + 1.5 * s * s) + B

    def stop_force_n(self, s):
        p = _positive_part(s - self.stop)
        return self.k_c * p * p / (p + self.w)

    def stop_stiffness_n_per_m(self, s):
        p = _positive_part(s - self.stop)
        w = self.w
        return self.k_c * p * (p + 2.0 * w) / ((p + w) * (p + w))

    def force_with_stop_n(self, s):
        return self.force_n(s) + self.stop_force_n(s)

    def stiffness_with_stop_n_per_m(self, s):
        return self.stiffness_n_per_m(s) + self.stop_stiffness_n_per_m(s)

    def stop_energy_j(self, s):
        p = float(max(float(s) - self.stop, 0.0))
        w = self.w
        return self.k_c * (0.5 * p * p - w * p + w * w * math.log1p(p / w))

    def deflections_at_force_m(self, force_n: float) -> list[float]:
        return real_cubic_roots(self.c3, self.c2, self.c1, -float(force_n))

    def deflections_at_force_with_stop_m(self, force_n: float) -> list[float]:
        F = float(force_n)
        stop = self.stop
        roots = [s for s in self.deflections_at_force_m(F) if s <= stop]
        if math.isfinite(stop) and self.force_n(stop) < F:
            lo, step = stop, self.w
            while self.force_with_stop_n(stop + step) < F:
                lo, step = stop + step, 2.0 * step
            hi = stop + step
            s = 0.5 * (lo + hi)
            for _ in range(200):
                r = self.force_with_stop_n(s) - F
                if r > 0.0:
                    hi = s
                else:
                    lo = s
                k = self.stiffness_with_stop_n_per_m(s)
                new = s - r / k if k > 0.0 else 0.5 * (lo + hi)
                if not (lo < new < hi):
                    new = 0.5 * (lo + hi)
                if abs(new - s) <= 1e-15 * self.h:
                    s = new
                    break
                s = new
            roots.append(s)
        return roots


def _geometry_hint(s, lo: float, hi: float) -> str:
    """Why nothing lies outside the geometric range, and a unit slip when s is far out and s / 1000 fits."""
    hint = "h0 -/+ (De - Di)/2, the cone turned vertical: no disk deflects so far"
    v = np.asarray(s, dtype=float).reshape(-1)
    outside = v[(v < lo) | (v > hi)]
    if outside.size and abs(outside[0]) > 10.0 * max(abs(lo), abs(hi)) and lo <= outside[0] * 1e-3 <= hi:
        hint += f"; a length in mm passed as m? ({outside[0]:.6g} mm is {outside[0] * 1e-3:.6g} m)"
    return hint


def _positive_part(p):
    """max(p, 0) for float, numpy array or AutoDiffXd (whose derivatives are kept)."""
    if isinstance(p, (int, float)):
        return p if p > 0.0 else 0.0
    if hasattr(p, "value") and hasattr(p, "derivatives"):
        return p if p.value() > 0.0 else 0.0 * p
    return np.maximum(p, 0.0)
