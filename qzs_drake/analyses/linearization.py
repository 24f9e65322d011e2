"""Static equilibrium and linearisation of the disk-stack isolator with Drake's Linearize.

The plant and its dampers are linearised about the static equilibrium (mass at rest,
base fixed).  Because the plant is a TemplateSystem and the node is solved with one
Newton step in AutoDiffXd, the A matrix carries the exact tangent stiffness of the
stack, k = -m A[1, 0], and the damping -m A[1, 1].  Modes are the eigenvalues of A:
f = |lambda| / (2 pi), zeta = -Re(lambda) / |lambda| (seed 000 Appendix G:
f_n = sqrt(k/m) / (2 pi)).

A tanh-smoothed Coulomb term linearises to a viscous one of F_c / v_s at zero velocity;
the report states it, since it is a property of the smoothing, not of friction.

The whole linear model (issue 11 point 3) is :class:`StateSpaceModel`
``x' = A x + B u``, ``y = C x + D u`` in deviations from the equilibrium:

* states ``mass_position_m``, ``mass_velocity_m_s``;
* inputs ``base_position_m``, ``base_velocity_m_s``, ``base_acceleration_m_s2`` (the
  base motion, as the plant reads it) and ``external_force_n`` (upward on the mass);
* outputs ``mass_acceleration_m_s2`` (kinematic), ``stack_force_n`` and ``travel_m``
  (the stack compression D = x_b - x).

``frequency_response`` combines the three base-motion inputs of one base displacement
X_b(jw) (V_b = jw X_b, A_b = -w^2 X_b), so ``transmissibility`` is the mass acceleration
over the base acceleration, the seed's motion transmissibility.  A stack with branches
is linearised on its frozen branch (``DiskStackPlant(frozen_split=...)``), since
``Linearize`` refuses abstract state.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, Linearize, MatrixGain, Multiplexer

from qzs_drake.diagrams.disk_stack import build_disk_stack_diagram
from qzs_drake.systems.disk_stack_plant import DiskStackPlant

STATE_NAMES = ("mass_position_m", "mass_velocity_m_s")
INPUT_NAMES = ("base_position_m", "base_velocity_m_s", "base_acceleration_m_s2", "external_force_n")
OUTPUT_NAMES = ("mass_acceleration_m_s2", "stack_force_n", "travel_m")
_BASE_INPUTS = INPUT_NAMES[:3]


@dataclass(frozen=True)
class StateSpaceModel:
    """x' = A x + B u, y = C x + D u (deviations from the operating point, SI, named).

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        (2, 2), (2, 4), (3, 2), (3, 4).
    state_names, input_names, output_names : tuple of str
        ``STATE_NAMES``, ``INPUT_NAMES``, ``OUTPUT_NAMES``.

    Examples
    --------
    A mass m on a spring k (no damping): the transmissibility is 1 / (1 - (f/f_n)^2).

    >>> import numpy as np
    >>> k, m = 1.0e4, 1.0
    >>> A = np.array([[0.0, 1.0], [-k / m, 0.0]])
    >>> B = np.array([[0.0, 0.0, 0.0, 0.0], [k / m, 0.0, 0.0, 1.0 / m]])
    >>> C = np.array([[-k / m, 0.0], [-k, 0.0], [-1.0, 0.0]])
    >>> D = np.array([[k / m, 0.0, 0.0, 1.0 / m], [k, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    >>> f_n = np.sqrt(k / m) / (2 * np.pi)
    >>> T = StateSpaceModel(A, B, C, D).transmissibility(2 * f_n)
    >>> round(float(T.real), 6)
    -0.333333
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple = STATE_NAMES
    input_names: tuple = INPUT_NAMES
    output_names: tuple = OUTPUT_NAMES

    def to_dict(self) -> dict:
        """Plain lists: keys ``A``, ``B``, ``C``, ``D``, ``states``, ``inputs``, ``outputs``."""
        return {"A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(), "D": self.D.tolist(),
                "states": list(self.state_names), "inputs": list(self.input_names),
                "outputs": list(self.output_names)}

    def to_scipy(self):
        """``scipy.signal.StateSpace`` (continuous time); input/output order as the names."""
        from scipy.signal import StateSpace

        return StateSpace(self.A, self.B, self.C, self.D)

    def to_control(self):
        """``control.StateSpace`` with named signals (needs python-control: extra ``control``)."""
        try:
            import control
        except ImportError:
            raise ImportError("to_control needs python-control: pip install 'qzs_drake[control]'") from None
        return control.ss(self.A, self.B, self.C, self.D, states=list(self.state_names),
                          inputs=list(self.input_names), outputs=list(self.output_names))

    def _index(self, names, name, what):
        if name not in names:
            raise ValueError(f"StateSpaceModel: unknown {what} {name!r}; known: {list(names)}")
        return names.index(name)

    def frequency_response(self, frequency_hz, input_name: str = "base_displacement",
                           output_name: str = "mass_acceleration_m_s2"):
        """Complex G(jw) = Y(jw) / U(jw) at ``frequency_hz`` (Hz, scalar or array).

        ``input_name``: one of ``input_names``, or ``"base_displacement"``: the base moved
        by X_b with V_b = jw X_b and A_b = -w^2 X_b (units: output unit per m).
        """
        f = np.asarray(frequency_hz, dtype=float)
        s = 2j * np.pi * f.reshape(-1)
        out = self._index(self.output_names, output_name, "output")
        if input_name == "base_displacement":
            weights = np.stack([np.ones_like(s), s, s * s], axis=1)  # (n, 3): x, v, a per unit x
            cols = [self.input_names.index(n) for n in _BASE_INPUTS]
        else:
            weights = np.ones((len(s), 1))
            cols = [self._index(self.input_names, input_name, "input")]
        n = self.A.shape[0]
        G = np.empty(len(s), dtype=complex)
        for i, si in enumerate(s):
            b = self.B[:, cols] @ weights[i]
            d = self.D[out, cols] @ weights[i]
            G[i] = self.C[out] @ np.linalg.solve(si * np.eye(n) - self.A, b) + d
        return G.reshape(f.shape)

    def transmissibility(self, frequency_hz):
        """Mass acceleration over base acceleration (complex, dimensionless)."""
        f = np.asarray(frequency_hz, dtype=float)
        w = 2 * np.pi * f
        return self.frequency_response(f, "base_displacement", "mass_acceleration_m_s2") / (-(w * w))

    def transmissibility_db(self, frequency_hz):
        """20 log10 |transmissibility| (dB)."""
        return 20.0 * np.log10(np.abs(self.transmissibility(frequency_hz)))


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
    state_space: StateSpaceModel | None = None

    def to_dict(self):
        """JSON-ready: the fields above, plus ``A``, ``B``, ``C``, ``D``, ``states``, ``inputs``, ``outputs``."""
        out = {k: v for k, v in asdict(self).items() if k != "state_space"}
        if self.state_space is not None:
            out.update(self.state_space.to_dict())
        return out

    @property
    def A(self) -> list:
        """The state matrix as lists (kept for callers of the earlier report)."""
        return self.state_space.A.tolist()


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

    Parameters
    ----------
    params : DiskStackParameters
        ``load_disk_stack_parameters("seed-000")`` or any parameter file.
    base_position_m : float, optional
        Base position of the operating point (m).
    which : {"lowest", "highest"} or int, optional
        Which stable equilibrium when there are several; the others are listed in
        ``other_equilibria``.
    dampers : list, optional
        Damper systems replacing the declared damping.

    Returns
    -------
    LinearizationReport
        Equilibrium, tangent stiffness and damping, modes, and ``state_space``.

    Raises
    ------
    NoEquilibriumError
        When the stack cannot carry the mass.

    Examples
    --------
    Seed 000 at 10.7 kg: 24.5 N/mm and 7.62 Hz (seed digest).

    >>> from qzs_drake.params.disk_stack_params import load_disk_stack_parameters
    >>> rep = linearize_disk_stack(load_disk_stack_parameters("seed-000"))
    >>> round(rep.tangent_stiffness_n_per_mm, 2), round(rep.modes[0]["frequency_hz"], 2)
    (24.53, 7.62)
    >>> rep.state_space.output_names
    ('mass_acceleration_m_s2', 'stack_force_n', 'travel_m')
    """
    x_eq, state = DiskStackPlant(params.stack, params.mass_kg, params.gravity_m_s2).static_equilibrium(
        base_position_m, which=which)
    built = build_disk_stack_diagram(params, dampers=dampers, log_signals=(), export_base_input=True,
                                     export_force_input=True, frozen_split=state.disk_deflections_m,
                                     export_outputs=("mass_acceleration", "stack_force", "stack_kinematics"))
    plant = built.plant
    # one input [x_b, v_b, a_b, F_ext] and one output [a, F, D], as Linearize takes one port each
    builder = DiagramBuilder()
    inner = builder.AddNamedSystem("isolator", built.diagram)
    demux = builder.AddSystem(Demultiplexer([3, 1]))
    builder.Connect(demux.get_output_port(0), inner.GetInputPort("base_motion"))
    builder.Connect(demux.get_output_port(1), inner.GetInputPort("external_force"))
    builder.ExportInput(demux.get_input_port(0), "u")
    mux = builder.AddSystem(Multiplexer([1, 1, 3]))
    for i, name in enumerate(("mass_acceleration", "stack_force", "stack_kinematics")):
        builder.Connect(inner.GetOutputPort(name), mux.get_input_port(i))
    select = np.zeros((3, 5))
    select[0, 0] = select[1, 1] = select[2, 2] = 1.0  # a, F, D (of D, dD/dt, F_spring)
    pick = builder.AddSystem(MatrixGain(select))
    builder.Connect(mux.get_output_port(0), pick.get_input_port())
    builder.ExportOutput(pick.get_output_port(), "y")
    wrapper = builder.Build()

    context = wrapper.CreateDefaultContext()
    plant.GetMyMutableContextFromRoot(context).SetContinuousState(np.array([x_eq, 0.0]))
    wrapper.get_input_port(0).FixValue(context, np.array([base_position_m, 0.0, 0.0, 0.0]))
    derivs = wrapper.EvalTimeDerivatives(context).CopyToVector()
    scale = params.gravity_m_s2
    if abs(derivs[1]) > 1e-9 * scale:
        raise RuntimeError(f"linearize_disk_stack: not at rest at the computed equilibrium "
                           f"(residual acceleration {derivs[1]:.3g} m/s^2)")
    lin = Linearize(wrapper, context, input_port_index=wrapper.get_input_port(0).get_index(),
                    output_port_index=wrapper.get_output_port(0).get_index())
    A = np.asarray(lin.A())
    if A.shape != (2, 2):
        raise RuntimeError(f"linearize_disk_stack: expected 2 states (the mass), got {A.shape[0]}: a damper "
                           "with its own state is not supported here")
    ss = StateSpaceModel(A, np.asarray(lin.B()), np.asarray(lin.C()), np.asarray(lin.D()))
    m = params.mass_kg
    k = float(-m * A[1, 0])
    c = float(-m * A[1, 1])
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
        state_space=ss,
    )
