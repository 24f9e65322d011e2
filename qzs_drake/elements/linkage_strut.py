"""``linkage_strut``: a strut law reaching its nodes through a linkage, MR(z) (seed 001's double wishbone).

A strut element (a spring or a damper, written in strut coordinates: its compression is the
strut's shortening from the linkage's design position, its rate the strut's) between the body and
the wheel, and a linkage that turns wheel travel into strut travel.  With the wheel travel from the
linkage's design position ``z = z_ref + D`` (``reference_travel_m``: z at the element's reference
positions) and the strut compression from design ``s(z)``:

    strut compression   s(z) = sum_k c_k (z / span)^k          (k = 1..13, ``linkage_c<k>_m``)
    motion ratio        MR(z) = ds/dz
    force at the nodes  F = MR(z) f(s(z), MR(z) Ddot)          (exact virtual work)
    rate                dF/dD = MR' f + MR^2 df/ds + MR MR' Ddot df/dsdot,  dF/dDdot = MR^2 df/dsdot

``f`` is the law named by option ``law`` (``oblique_spring`` with its ``motion_ratio`` 1, i.e. in
strut coordinates; ``linear_spring``; ``polynomial_spring``; ``viscous``; ``quadratic_damping``;
``coulomb``), its parameters under their own names.  The polynomial is the linkage's strut
transmission (``qzs_drake.physics.double_wishbone.DoubleWishbone.strut_transmission``: fitted to
the exact minimal-coordinate solution, 2e-10 m and 2e-8 in MR for the shipped corner), so the law is
one expression for floats, arrays and AutoDiffXd.  Option ``linkage`` names the linkage file it came
from (informative).  Past the fitted span the result carries a warning.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from qzs_drake.checks import ParameterError
from qzs_drake.elements.base import ARRAY, Element, Parameter, check_document_keys
from qzs_drake.elements.registry import element_class, register
from qzs_drake.physics.double_wishbone import transmission_terms

#: the strut laws a linkage can carry: stateless, reading no other element
LAWS = ("oblique_spring", "linear_spring", "polynomial_spring", "viscous", "quadratic_damping", "coulomb")
MAX_DEGREE = 13
TRANSMISSION_PARAMETERS = (
    (Parameter("linkage_span_m", "m", "linkage_span_mm", 1e-3, low=0.0, low_inclusive=False, high=10.0,
               description="the wheel travel u = z / span is normalised by (and fitted over +/-)"),)
    + tuple(Parameter(f"linkage_c{k}_m", "m", f"linkage_c{k}_mm", 1e-3, low=-10.0, high=10.0, default=0.0,
                      description=f"strut compression coefficient of (z / span)^{k}") for k in range(1, MAX_DEGREE + 1))
    + (Parameter("reference_travel_m", "m", "reference_travel_mm", 1e-3, low=-10.0, high=10.0, default=0.0,
                 description="the linkage's wheel travel from design at the element's reference positions"),))
N_TRANSMISSION = len(TRANSMISSION_PARAMETERS)


def _law_class(options, where):
    law = (options or {}).get("law", LAWS[0])
    if law not in LAWS:
        raise ParameterError(f"{where}.law: must be one of {list(LAWS)}, got {law!r}")
    return element_class(law, where)


@register
class LinkageStrut(Element):
    TYPE = "linkage_strut"
    ROLE = "spring"  # the law's, per instance
    DESCRIPTION = "a strut law through a linkage's motion ratio MR(z) (exact virtual work)"
    CITATION = "seed 001 Sec. 2 (double wishbone), Eq. 24 (dL/dz)"
    PARAMETERS = TRANSMISSION_PARAMETERS  # followed by the law's (see parameters())
    OPTIONS = {"law": LAWS, "linkage": None}

    def __init__(self, name, between, values=None, options=None, where=None):
        where_ = where or f"element {name!r}"
        self._law = _law_class(options, where_)
        self.ROLE = self._law.ROLE
        self.LINEAR_IN_RATE = self._law.LINEAR_IN_RATE
        super().__init__(name, between, values, options, where)

    def parameters(self):
        return TRANSMISSION_PARAMETERS + self._law.PARAMETERS

    def check(self, where):
        law_values = dict(zip((p.name for p in self._law.PARAMETERS), self.values[N_TRANSMISSION:]))
        if self._law.TYPE == "oblique_spring" and law_values.get("motion_ratio", 1.0) != 1.0:
            raise ParameterError(f"{where}.motion_ratio: the law of a linkage_strut is written in strut coordinates "
                                 f"(the linkage is its motion ratio): must be 1, got {law_values['motion_ratio']!r}")
        self.law = self._law(self.name, self.between, law_values, {}, where=where)
        span = self.values[0]
        u = np.linspace(-1.0, 1.0, 201)
        _, mr, _ = transmission_terms(self.coefficients, span, u * span, 1)
        if np.min(mr) <= 0.0:
            k = int(np.argmin(mr))
            raise ParameterError(f"{where}: the linkage's motion ratio must stay > 0 over its span (+/-"
                                 f"{span * 1e3:.4g} mm); it is {mr[k]:.4g} at {u[k] * span * 1e3:.4g} mm "
                                 f"(linkage_c<k>_mm)")
        if abs(self.reference_travel_m) > span:
            raise ParameterError(f"{where}.reference_travel_mm: {self.reference_travel_m * 1e3:.6g} mm is outside the "
                                 f"linkage's span +/-{span * 1e3:.4g} mm")

    # -------------------------------------------------------------- construction
    @classmethod
    def from_transmission(cls, name, between, law, law_values: dict, transmission, reference_travel_m=0.0,
                          linkage: str | None = None):
        """From a ``StrutTransmission`` (``DoubleWishbone.strut_transmission``), a law type and its SI
        values (in strut coordinates)."""
        coefficients = tuple(transmission.coefficients_m)
        if len(coefficients) > MAX_DEGREE:
            raise ParameterError(f"linkage_strut {name!r}: a transmission of degree {len(coefficients)}; at most "
                                 f"{MAX_DEGREE}")
        values = {"linkage_span_m": transmission.span_m, "reference_travel_m": reference_travel_m}
        values.update({f"linkage_c{k + 1}_m": c for k, c in enumerate(coefficients)})
        values.update(law_values)
        options = {"law": law}
        if linkage:
            options["linkage"] = str(linkage)
        return cls(name, between, values, options)

    @classmethod
    def from_document(cls, obj, where):
        law = _law_class(obj, where)
        params = TRANSMISSION_PARAMETERS + law.PARAMETERS
        check_document_keys(obj, where, [p.key for p in params] + list(cls.OPTIONS))
        values = {p.name: p.from_file(obj, where) for p in params if p.key in obj or p.default is not None}
        options = {k: obj[k] for k in cls.OPTIONS if k in obj}
        return cls(obj["name"], obj["between"], values, options, where=where)

    # -------------------------------------------------------------- reading
    @property
    def coefficients(self) -> tuple:
        return self.values[1:1 + MAX_DEGREE]

    @property
    def span_m(self) -> float:
        return self.values[0]

    @property
    def reference_travel_m(self) -> float:
        return self.values[N_TRANSMISSION - 1]

    def travel(self, D):
        """The linkage's wheel travel from design (m) at compression ``D``."""
        return self.reference_travel_m + np.asarray(D, dtype=float)

    def strut_compression(self, D):
        """s (m): the strut's shortening from the linkage's design position at compression ``D``."""
        return transmission_terms(self.coefficients, self.span_m, self.travel(D), 0)[0]

    def motion_ratio(self, D):
        """MR = ds/dz at compression ``D`` (m)."""
        return transmission_terms(self.coefficients, self.span_m, self.travel(D), 1)[1]

    def motion_ratio_slope(self, D):
        """dMR/dz (1/m) at compression ``D``."""
        return transmission_terms(self.coefficients, self.span_m, self.travel(D), 2)[2]

    @property
    def mechanism(self):
        """The law's oblique-spring mechanism (``law`` oblique_spring), else None."""
        return getattr(self.law, "mechanism", None)

    # -------------------------------------------------------------- the law
    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        coef = p[1:1 + MAX_DEGREE]
        s, mr, _ = transmission_terms(coef, p[0], p[N_TRANSMISSION - 1] + D, 1)
        return mr * self.law.force(ops, p[N_TRANSMISSION:], s, mr * Ddot)

    def partials(self, p, D, Ddot, z=None, F_ref=None):
        D = np.asarray(D, dtype=float)
        Ddot = np.asarray(Ddot, dtype=float)
        q = p[N_TRANSMISSION:]
        s, mr, mr1 = transmission_terms(p[1:1 + MAX_DEGREE], p[0], p[N_TRANSMISSION - 1] + D, 2)
        rate = mr * Ddot
        f = self.law.force(ARRAY, q, s, rate)
        inner = self.law.partials(q, s, rate)
        fs = np.broadcast_to(np.asarray(inner["D"], dtype=float), D.shape)
        fr = np.broadcast_to(np.asarray(inner["Ddot"], dtype=float), D.shape)
        return {"D": mr1 * f + mr * (fs * mr + fr * mr1 * Ddot), "Ddot": mr * mr * fr}

    def quasi_static_force(self, D, direction=1):
        D = np.asarray(D, dtype=float)
        return self.motion_ratio(D) * self.law.quasi_static_force(self.strut_compression(D), direction)

    def static_deflections(self, load_n):
        """Every stable compression (m, smallest first: the first is the one a car lowered slowly from
        full extension reaches) under ``load_n`` at the nodes, within the linkage's span; None for a
        damper law.  ParameterError when there is none."""
        if self.ROLE not in ("spring", "contact"):
            return None
        zr, span = self.reference_travel_m, self.span_m
        D = np.linspace(-span - zr, span - zr, 4001)
        r = self.quasi_static_force(D) - load_n

        def residual(x):
            return float(self.quasi_static_force(np.array([x]))[0]) - load_n

        cross = np.flatnonzero((r[:-1] < 0.0) & (r[1:] >= 0.0))
        roots = [float(D[i + 1]) if r[i + 1] == 0.0 else brentq(residual, D[i], D[i + 1], xtol=1e-15, rtol=1e-15)
                 for i in cross]
        if not roots:
            raise ParameterError(f"{self.name}: no stable static equilibrium under {load_n:.6g} N within the "
                                 f"linkage's span ({(-span - zr) * 1e3:.4g}..{(span - zr) * 1e3:.4g} mm of "
                                 f"compression); the force there is {np.min(r + load_n):.6g}.."
                                 f"{np.max(r + load_n):.6g} N")
        return roots

    def range_warnings(self, D):
        D = np.asarray(D, dtype=float)
        if not D.size:
            return []
        out = []
        z = self.travel(D)
        if np.max(np.abs(z)) > self.span_m:
            out.append(f"{self.name}: wheel travel {np.min(z) * 1e3:.4g}..{np.max(z) * 1e3:.4g} mm from the linkage's "
                       f"design position, beyond its fitted range +/-{self.span_m * 1e3:.4g} mm: outside the model")
        s = self.strut_compression(D)
        out += [w for w in self.law.range_warnings(s)]
        return out

    def summary(self) -> str:
        mr = float(self.motion_ratio(np.zeros(1))[0])
        src = f" ({self.options['linkage']})" if "linkage" in self.options else ""
        return (f"{self.TYPE} {self.name!r} ({self._law.TYPE} through a linkage{src}, MR {mr:.4g} at the reference) "
                f"between {self.between[0]} and {self.between[1]}")
