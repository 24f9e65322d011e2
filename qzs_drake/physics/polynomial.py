"""Real roots of low-order polynomials, polished to machine precision."""

from __future__ import annotations

import numpy as np


def real_cubic_roots(c3: float, c2: float, c1: float, c0: float) -> list[float]:
    """Every real root of c3 x^3 + c2 x^2 + c1 x + c0 = 0, ascending, each Newton-polished.

    Roots whose imaginary part is small against the polynomial's own scale are taken as
    real (a double root at a turning point stays in the list, once per multiplicity).
    """
    coeffs = np.array([c3, c2, c1, c0], dtype=float)
    if not np.all(np.isfinite(coeffs)):
        raise ValueError(f"real_cubic_roots: non-finite coefficient in {coeffs.tolist()}")
    if c3 == 0.0:
        raise ValueError("real_cubic_roots: leading coefficient is zero")
    roots = np.roots(coeffs)
    scale = max(1.0, float(np.max(np.abs(roots))))
    real = []
    for r in roots:
        if abs(r.imag) <= 1e-7 * scale:
            x = float(r.real)
            for _ in range(3):  # Newton polish
                f = ((c3 * x + c2) * x + c1) * x + c0
                df = (3.0 * c3 * x + 2.0 * c2) * x + c1
                if df == 0.0:
                    break
                step = f / df
                x -= step
                if abs(step) <= 1e-15 * scale:
                    break
            real.append(x)
    return sorted(real)
