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

All quantities are SI (m, N, Pa) unless a name says otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

FORCE_FORMS = ("din", "seed")


@dataclass(frozen=True)
class ConedDisk:
    """One coned-disk spring.  Lengths in metres, modulus in pascals.

    ``force_form`` selects the Almen-Laszlo variant (see module docstring).
    Deflection ``s`` is the axial compression of this disk from its free height;
    ``s = cone_height_m`` is flat.
    """

    outer_diameter_m: float
    inner_diameter_m: float
    thickness_m: float
    cone_height_m: float
    youngs_modulus_pa: float
    poisson_ratio: float = 0.3
    force_form: str = "din"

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

    @classmethod
    def from_mm(cls, outer_diameter_mm, inner_diameter_mm, thickness_mm, cone_height_mm,
                youngs_modulus_gpa, poisson_ratio=0.3, force_form="din"):
        """Build from catalogue units (mm, GPa)."""
        for name, value in (("outer_diameter_mm", outer_diameter_mm),
                            ("inner_diameter_mm", inner_diameter_mm),
                            ("thickness_mm", thickness_mm),
                            ("cone_height_mm", cone_height_mm),
                            ("youngs_modulus_gpa", youngs_modulus_gpa)):
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"ConedDisk: {name} must be a finite number > 0, got {value!r}")
        return cls(outer_diameter_mm * 1e-3, inner_diameter_mm * 1e-3, thickness_mm * 1e-3,
                   cone_height_mm * 1e-3, youngs_modulus_gpa * 1e9, poisson_ratio, force_form)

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
    def force_n(self, deflection_m):
        """Axial force (N) at compression ``deflection_m`` (m).  float, array or AutoDiffXd."""
        A, B = self.cubic_coefficients
        h = self.cone_height_m
        s = deflection_m
        return A * s * (h - s) * (h - 0.5 * s) + B * s

    def stiffness_n_per_m(self, deflection_m):
        """Tangent stiffness dF/ds (N/m) at compression ``deflection_m`` (m)."""
        A, B = self.cubic_coefficients
        h = self.cone_height_m
        s = deflection_m
        return A * (h * h - 3.0 * h * s + 1.5 * s * s) + B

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
        """Every real deflection s with F(s) = force_n, ascending (1 or 3 roots)."""
        from qzs_drake.physics.polynomial import real_cubic_roots

        c3, c2, c1, _ = self.polynomial_coefficients()
        return real_cubic_roots(c3, c2, c1, -float(force_n))
