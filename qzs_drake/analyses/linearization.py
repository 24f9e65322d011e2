"""Static equilibrium and linearisation of the disk-stack isolator with Drake's Linearize.

The plant and its dampers are linearised about the static equilibrium (mass at rest,
base fixed).  Because the plant is a TemplateSystem and the node is solved with one
Newton step in AutoDiffXd, the A matrix carries the exact tangent stiffness of the
stack, k = -m A[1, 0], and the damping -m A[1, 1].  Modes are the eigenvalues of A:
f = |lambda| / (2 pi), zeta = -Re(lambda) / |lambda| (seed 000 Appendix G:
f_n = sqrt(k/m) / (2 pi)).

A tanh-smoothed Coulomb term linearises to a viscous one of F_c / v_s at zero velocity;
the report states it, since it is a property of the smoothing, not of friction.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from pydrake.systems.framework import OutputPortSelection
from pydrake.systems.primitives import Linearize

from qzs_drake.diagrams.disk_stack import build_disk_stack_diagram


@dataclass
class Mode:
    frequency_hz: float
    damping_ratio: float
    eigenvalue_real: float
    eigenvalue_imag: float


@dataclass
class LinearizationReport:
    """Everything ``python -m qzs_drake.linearize --json`` prints (SI in, units in names)."""

    parameter_set: str
    mass_kg: float
    equilibrium_deflection_mm: float  # stack compression at rest
    mass_position_mm: float  # from the unloaded position, upward
    disk_deflections_mm: list
    stack_force_n: float
    tangent_stiffness_n_per_mm: float  # from Linearize (A matrix)
    static_stiffness_n_per_mm: float  # from the statics, 1 / sum(1/k_i), for cross-check
    damping_n_s_per_mm: float  # from Linearize (A matrix)
    undamped_natural_frequency_hz: float
    modes: list = field(default_factory=list)
    other_equilibria: list = field(default_factory=list)
    A: list = field(default_factory=list)

    def to_dict(self):
        return asdict(self)


def modes_from_state_matrix(A) -> list[Mode]:
    """Second-order modes of x' = A x, by ascending natural frequency.

    A complex pair lambda, conj(lambda) is one mode: omega_n = |lambda|,
    zeta = -Re(lambda) / |lambda|.  Real eigenvalues (overdamped) are paired in order,
    lambda_1 lambda_2 = omega_n^2 and lambda_1 + lambda_2 = -2 zeta omega_n (the roots
    of s^2 + 2 zeta omega_n s + omega_n^2); a lone real eigenvalue is reported with
    omega_n = |lambda| and zeta = 1.
    """
    eig = np.linalg.eigvals(np.asarray(A, dtype=float))
    scale = max(1.0, float(np.max(np.abs(eig)))) if len(eig) else 1.0
    complex_up = [lam for lam in eig if lam.imag > 1e-12 * scale]
    reals = sorted(float(lam.real) for lam in eig if abs(lam.imag) <= 1e-12 * scale)
    modes = []
    for lam in complex_up:
        mag = abs(lam)
        modes.append(Mode(float(mag / (2 * math.pi)), float(-lam.real / mag), float(lam.real), float(lam.imag)))
    while reals:
        if len(reals) >= 2:
            l1, l2 = reals.pop(0), reals.pop(0)
            prod = l1 * l2
            wn = math.sqrt(abs(prod))
            zeta = -(l1 + l2) / (2 * wn) if wn > 0 else 1.0
            if prod < 0:  # a saddle: statically unstable, report the growth rate
                zeta = -1.0
            modes.append(Mode(wn / (2 * math.pi), zeta, max(l1, l2), 0.0))
        else:
            lam = reals.pop(0)
            modes.append(Mode(abs(lam) / (2 * math.pi), 1.0 if lam < 0 else -1.0, lam, 0.0))
    return sorted(modes, key=lambda md: md.frequency_hz)


def linearize_disk_stack(params, base_position_m: float = 0.0, which="lowest", dampers=None) -> LinearizationReport:
    """Find the static equilibrium of ``params`` (DiskStackParameters) and linearise there.

    ``which`` picks among several stable equilibria ("lowest", "highest" or an index);
    the others are listed in ``other_equilibria``.  Raises NoEquilibriumError when the
    stack cannot carry the mass.
    """
    built = build_disk_stack_diagram(params, dampers=dampers, log_signals=(), export_base_input=True)
    diagram, plant = built.diagram, built.plant
    x_eq, state = plant.static_equilibrium(base_position_m, which=which)
    context = diagram.CreateDefaultContext()
    plant_ctx = plant.GetMyMutableContextFromRoot(context)
    plant_ctx.SetContinuousState(np.array([x_eq, 0.0]))
    diagram.get_input_port(0).FixValue(context, np.array([base_position_m, 0.0, 0.0]))
    derivs = diagram.EvalTimeDerivatives(context).CopyToVector()
    scale = params.gravity_m_s2
    if abs(derivs[1]) > 1e-9 * scale:
        raise RuntimeError(f"linearize_disk_stack: not at rest at the computed equilibrium "
                           f"(residual acceleration {derivs[1]:.3g} m/s^2)")
    lin = Linearize(diagram, context, input_port_index=diagram.get_input_port(0).get_index(),
                    output_port_index=OutputPortSelection.kNoOutput)
    A = np.asarray(lin.A())
    m = params.mass_kg
    k = -m * A[1, 0]
    c = -m * A[1, 1]
    others = [dict(deflection_mm=st.total_deflection_m * 1e3,
                   tangent_stiffness_n_per_mm=st.stack_stiffness_n_per_m * 1e-3,
                   classification=st.classification)
              for st in plant.stack.equilibria_for_load(m * params.gravity_m_s2)
              if abs(st.total_deflection_m - state.total_deflection_m) > 1e-12]
    return LinearizationReport(
        parameter_set=params.name, mass_kg=m,
        equilibrium_deflection_mm=state.total_deflection_m * 1e3,
        mass_position_mm=x_eq * 1e3,
        disk_deflections_mm=[s * 1e3 for s in state.disk_deflections_m],
        stack_force_n=state.force_n,
        tangent_stiffness_n_per_mm=k * 1e-3,
        static_stiffness_n_per_mm=state.stack_stiffness_n_per_m * 1e-3,
        damping_n_s_per_mm=c * 1e-3,
        undamped_natural_frequency_hz=math.sqrt(k / m) / (2 * math.pi) if k > 0 else 0.0,
        modes=[asdict(md) for md in modes_from_state_matrix(A)],
        other_equilibria=others,
        A=A.tolist(),
    )
