"""Static equilibrium and linearisation of any rig with Drake's ``Linearize``.

:func:`linearize` takes a :class:`~qzs_drake.params.model.RigModel`, finds its static
equilibrium (``RigModel.static_equilibrium``: every body at rest, the excitation node at
``excitation_position_m``) and linearises its own diagram
(:func:`qzs_drake.diagrams.rig.build_rig_diagram`) there.  Both Drake systems are
TemplateSystems and the disk stack's node is solved with one Newton step in AutoDiffXd,
so ``A`` carries the exact tangent stiffness of every element: K = -M A_vq, the damping
C = -M A_vv (seed 000 Appendix G: f_n = sqrt(k/m) / (2 pi)).  A stack with branches is
linearised on the frozen split of the chosen equilibrium (``frozen_splits``), since
``Linearize`` refuses abstract state.  Modes are the eigenvalues of A: f = |lambda| /
(2 pi), zeta = -Re(lambda) / |lambda|.

What the smoothing does at rest, stated in :attr:`LinearizationReport.notes`:

* a tanh-smoothed Coulomb term linearises to a viscous one of F_c / v_s at zero velocity,
  DIN EN 16984 edge friction to w F_ref / v_s: a property of the smoothing, not of friction;
* quadratic damping c2 v |v| linearises to nothing at rest;
* Bouc-Wen hysteresis is linearised about z = 0 (its relaxed rest state): dz/dt = dD/dt to
  first order, so it is a spring of k (alpha + (1 - alpha)) through its state, with one
  zero eigenvalue (the offset of z), which is not a mode;
* a sensor delay has no finite state space: A, B, C, D leave it out, and
  :meth:`StateSpaceModel.frequency_response` applies exp(-i w tau) to that sensor's row.

The linear model (issue 11 point 3) is :class:`StateSpaceModel` ``x' = A x + B u``,
``y = C x + D u`` in deviations from the equilibrium, every signal named (SI):

* states: every body's position ``<body>_position_m``, then every velocity
  ``<body>_velocity_m_s``, then the internal states ``<element>_<state>`` (Bouc-Wen's
  ``<name>_z_m``);
* inputs: the excitation node's motion ``<node>_position_m``, ``<node>_velocity_m_s``,
  ``<node>_acceleration_m_s2`` (as the force system reads it), then an external force
  (upward) on each body, ``<body>_external_force_n`` (``external_force_n`` for one body);
* outputs: every body's acceleration ``<body>_acceleration_m_s2`` (kinematic), every
  sensor's reading with its gain ``<sensor>_m`` / ``_m_s`` / ``_m_s2``, every element's
  force ``<element>_force_n`` and compression ``<element>_deflection_m``.

``frequency_response(f, "<node>_displacement", ...)`` drives the three excitation inputs of
one displacement X (V = jw X, A = -w^2 X); ``transmissibility`` is the model's output sensor
over its input sensor (mass over base acceleration for seed 000's accelerometers).
The three excitation inputs are one motion, not three signals (no shipped element reads the
acceleration: its B and D columns are zero); :meth:`StateSpaceModel.transmissibility_system` is
the transmissibility as one minimal SISO system (base acceleration -> mass acceleration for seed
000; ``"displacement"``: base position -> mass position), for python-control and scipy.

:func:`linearize_disk_stack` is the same linearisation of a one-body isolator on a disk stack
with the names its users know (``STATE_NAMES``, ``INPUT_NAMES``, ``OUTPUT_NAMES``: mass
position and velocity; base motion and ``external_force_n``; mass acceleration, stack
force and ``travel_m``, the stack compression D = x_b - x); the report's
``full_state_space`` has every signal.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import asdict, dataclass, field

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, Linearize, Multiplexer

from qzs_drake.checks import finite_number, finite_values
from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.errors import ComputationError, InputError
from qzs_drake.params.statics import ELASTIC_ROLES
from qzs_drake.plotting.figures import pyplot_axes
from qzs_drake.plotting.linear import plot_bode

STATE_NAMES = ("mass_position_m", "mass_velocity_m_s")
INPUT_NAMES = ("base_position_m", "base_velocity_m_s", "base_acceleration_m_s2", "external_force_n")
OUTPUT_NAMES = ("mass_acceleration_m_s2", "stack_force_n", "travel_m")
_BASE_INPUTS = INPUT_NAMES[:3]
_SENSOR_SUFFIX = {"displacement": "m", "velocity": "m_s", "acceleration": "m_s2"}
_EXCITATION_SUFFIX = ("position_m", "velocity_m_s", "acceleration_m_s2")


@dataclass(frozen=True)
class StateSpaceModel:
    """x' = A x + B u, y = C x + D u (deviations from the operating point, SI, named).

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        (n_x, n_x), (n_x, n_u), (n_y, n_x), (n_y, n_u); for the one-body isolator's names
        (2, 2), (2, 4), (3, 2), (3, 4).
    state_names, input_names, output_names : tuple of str
        Default ``STATE_NAMES``, ``INPUT_NAMES``, ``OUTPUT_NAMES`` (the one-body isolator's).
    excitation_node : str
        The node whose motion the first three inputs are (``"base"``).
    transmissibility_output, transmissibility_input : str
        What :meth:`transmissibility` divides: an output name, over an output name or one of
        the excitation inputs (default mass acceleration over base acceleration).
    transmissibility_gain : float
        A constant factor on :meth:`transmissibility` (the sensors' gain ratio when its
        signals are not sensor rows).
    output_delays_s : dict
        {output name: delay (s)}: a sensor's delay, applied as exp(-i w tau) by
        :meth:`frequency_response` (no finite state space holds it; A, B, C, D and the
        scipy / python-control exports leave it out).
    transmissibility_signals : tuple
        What ``transmissibility_input`` and ``transmissibility_output`` read, for
        :meth:`transmissibility_system`: ``((node, derivative, gain), (node, derivative, gain))``,
        node the excitation node or a body (whose state ``<body>_position_m`` is its position),
        derivative 0, 1, 2 (displacement, velocity, acceleration), gain the factor already in that
        row.  Empty: read from the names (``<node>_position_m`` / ``_velocity_m_s`` /
        ``_acceleration_m_s2``, gain 1).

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
    excitation_node: str = "base"
    transmissibility_output: str = "mass_acceleration_m_s2"
    transmissibility_input: str = "base_acceleration_m_s2"
    transmissibility_gain: float = 1.0
    output_delays_s: dict = field(default_factory=dict)
    transmissibility_signals: tuple = ()

    def to_dict(self) -> dict:
        """Plain lists: keys ``A``, ``B``, ``C``, ``D``, ``states``, ``inputs``, ``outputs`` (and
        ``output_delays_s`` when a row has a delay)."""
        out = {"A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(), "D": self.D.tolist(),
               "states": list(self.state_names), "inputs": list(self.input_names),
               "outputs": list(self.output_names)}
        if self.output_delays_s:
            out["output_delays_s"] = dict(self.output_delays_s)
        return out

    def to_scipy(self):
        """``scipy.signal.StateSpace`` (continuous time); input/output order as the names."""
        from scipy.signal import StateSpace

        return StateSpace(self.A, self.B, self.C, self.D)

    def to_control(self):
        """``control.StateSpace`` with named signals (needs python-control: extra ``control``).

        The excitation's three inputs are one motion (see :meth:`transmissibility_system`, whose
        ``to_control()`` is the SISO transmissibility)."""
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

    def _displacement_inputs(self, input_name):
        """The three excitation input columns of ``<node>_displacement`` (or None)."""
        if not input_name.endswith("_displacement"):
            return None
        node = input_name[: -len("_displacement")]
        node = self.excitation_node if node == "excitation" else node
        names = [f"{node}_{suffix}" for suffix in _EXCITATION_SUFFIX]
        if not all(n in self.input_names for n in names):
            return None
        return [self.input_names.index(n) for n in names]

    def frequency_response(self, frequency_hz, input_name: str = "base_displacement",
                           output_name: str = "mass_acceleration_m_s2"):
        """Complex G(jw) = Y(jw) / U(jw) at ``frequency_hz`` (Hz, scalar or array).

        ``input_name``: one of ``input_names``, or ``"<node>_displacement"`` (``"base_displacement"``,
        ``"excitation_displacement"``): the node moved by X with V = jw X and A = -w^2 X
        (units: output unit per m).  An output with a delay (``output_delays_s``) carries its
        exp(-i w tau).  ``frequency_hz`` >= 0, a number or an array of them (a string, NaN, inf or a
        negative frequency is refused, naming it).
        """
        return self._response(finite_values(frequency_hz, "frequency_hz", low=0.0, low_inclusive=True, unit="Hz"),
                              input_name, output_name)

    def _response(self, frequency_hz, input_name, output_name):
        """:meth:`frequency_response` of checked frequencies (the public methods check them)."""
        f = np.asarray(frequency_hz, dtype=float)
        s = 2j * np.pi * f.reshape(-1)
        out = self._index(self.output_names, output_name, "output")
        cols = self._displacement_inputs(input_name)
        if cols is not None:
            weights = np.stack([np.ones_like(s), s, s * s], axis=1)  # (n, 3): x, v, a per unit x
        else:
            weights = np.ones((len(s), 1))
            cols = [self._index(self.input_names, input_name, "input")]
        n = self.A.shape[0]
        delay = float(self.output_delays_s.get(output_name, 0.0))
        G = np.empty(len(s), dtype=complex)
        for i, si in enumerate(s):
            b = self.B[:, cols] @ weights[i]
            d = self.D[out, cols] @ weights[i]
            G[i] = (self.C[out] @ np.linalg.solve(si * np.eye(n) - self.A, b) if n else 0.0) + d
            if delay:
                G[i] *= cmath.exp(-si * delay)
        return G.reshape(f.shape)

    def transmissibility(self, frequency_hz):
        """``transmissibility_output`` over ``transmissibility_input`` for a displacement of the
        excitation node (complex, dimensionless; mass over base acceleration for seed 000).

        ``frequency_hz``: Hz, > 0, a number or an array of them.  Of a system from
        :meth:`transmissibility_system` (its one input is the denominator): its own response.
        """
        f = finite_values(frequency_hz, "frequency_hz", low=0.0, unit="Hz")
        drive = f"{self.excitation_node}_displacement"
        if self._displacement_inputs(drive) is None and self.transmissibility_input in self.input_names:
            return self.transmissibility_gain * self._response(f, self.transmissibility_input,
                                                               self.transmissibility_output)
        num = self._response(f, drive, self.transmissibility_output)
        inputs = {f"{self.excitation_node}_{suffix}": k for k, suffix in enumerate(_EXCITATION_SUFFIX)}
        if self.transmissibility_input in inputs:
            den = (2j * np.pi * np.asarray(f)) ** inputs[self.transmissibility_input]
        else:
            den = self._response(f, drive, self.transmissibility_input)
        return self.transmissibility_gain * num / den

    def transmissibility_db(self, frequency_hz):
        """20 log10 |transmissibility| (dB)."""
        return 20.0 * np.log10(np.abs(self.transmissibility(frequency_hz)))

    def plot(self, frequency_hz=None, ax=None, phase_ax=None, **kw):
        """Bode plot of :meth:`transmissibility` (:func:`qzs_drake.plotting.linear.plot_bode`, its
        keywords in ``kw``) on ``ax`` (pyplot's current Axes if None, as pandas and python-control do:
        it shows in Jupyter); ``frequency_hz`` default: a decade beyond each end of the modes.
        Returns ``(ax, phase_ax)``."""
        f = _check_frequencies(self) if frequency_hz is None else frequency_hz
        return plot_bode(self, f, ax=pyplot_axes() if ax is None else ax, phase_ax=phase_ax, **kw)

    def transmissibility_system(self, quantity: str | None = None) -> "StateSpaceModel":
        """The transmissibility as one SISO linear system, minimal (ready for python-control, scipy).

        The three excitation inputs (``<node>_position_m``, ``_velocity_m_s``, ``_acceleration_m_s2``)
        are one motion, not three signals: no shipped element reads the acceleration, so its B and D
        columns are zero and a Bode plot of that input alone is zero.  This system is what
        :meth:`transmissibility` evaluates, as a state space of its own: input
        ``transmissibility_input``, output ``transmissibility_output``.

        Parameters
        ----------
        quantity : {None, "displacement", "velocity", "acceleration"}, optional
            None: the model's own signals (the sensors, their gain ratio; mass over base
            acceleration for seed 000).  Otherwise the motion of the input signal's node to that of
            the output signal's node (``base_position_m`` -> ``mass_position_m`` for
            ``"displacement"``), gain 1.  A linear rig moves the same ratio in displacement,
            velocity and acceleration: the transfer function is the same, the names differ.

        Returns
        -------
        StateSpaceModel
            One input, one output; states ``state_0``, ... (coordinates of a minimal realization, no
            physical meaning).  A sensor delay stays in ``output_delays_s`` (as tau_out - tau_in;
            :meth:`frequency_response` applies it, A, B, C, D and the exports cannot).

        Raises
        ------
        InputError
            An unknown ``quantity``; a ratio that no finite system realises (an output of higher
            derivative order than its input: improper).
        ComputationError
            The realization does not reproduce :meth:`transmissibility` to 1e-6.

        Notes
        -----
        The node motions are realised for a displacement x_e of the excitation node (the inputs
        B0 x_e + B1 x_e' + B2 x_e'', made proper by z = x - B2 x_e' - (A B2 + B1) x_e); a body's
        motion over the excitation node's is then a system of the model's order, and a body's over
        another body's (a quarter car's chassis over its wheel) the first driven by the inverse
        of the second (its input the r-th derivative of the denominator, r its relative degree).
        Modes the input does not move or the output does not see (the base's integrators, a
        hysteretic state's neutral offset) are removed (orthogonal Krylov reduction after balancing).

        Examples
        --------
        >>> import numpy as np
        >>> k, m = 1.0e4, 1.0
        >>> A = np.array([[0.0, 1.0], [-k / m, 0.0]])
        >>> B = np.array([[0.0, 0.0, 0.0, 0.0], [k / m, 0.0, 0.0, 1.0 / m]])
        >>> C = np.array([[-k / m, 0.0], [-k, 0.0], [-1.0, 0.0]])
        >>> D = np.array([[k / m, 0.0, 0.0, 1.0 / m], [k, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
        >>> T = StateSpaceModel(A, B, C, D).transmissibility_system()
        >>> T.input_names, T.output_names, T.A.shape
        (('base_acceleration_m_s2',), ('mass_acceleration_m_s2',), (2, 2))
        >>> round(float((T.C @ np.linalg.solve(-T.A, T.B) + T.D).item()), 9)  # static gain
        1.0
        """
        return _transmissibility_system(self, quantity)


# ------------------------------------------------------------------ the transmissibility as a system
_QUANTITY_DERIVATIVE = {"displacement": 0, "velocity": 1, "acceleration": 2}
_MOTION_SUFFIX = ("position_m", "velocity_m_s", "acceleration_m_s2")
_KRYLOV_TOL = 1e-9  # a Krylov vector this small against ||A|| (balanced): the subspace is complete
_VERIFY_RTOL = 1e-6


def _signals(ss: StateSpaceModel) -> tuple:
    """((node, derivative, gain), (node, derivative, gain)) of the transmissibility's input and output."""
    if ss.transmissibility_signals:
        return tuple(tuple(x) for x in ss.transmissibility_signals)
    out = []
    for name in (ss.transmissibility_input, ss.transmissibility_output):
        found = None
        for d, suffix in enumerate(_MOTION_SUFFIX):
            if name.endswith("_" + suffix):
                node = name[: -len(suffix) - 1]
                if node == ss.excitation_node and name in ss.input_names:
                    found = (node, d, 1.0)
                elif f"{node}_position_m" in ss.state_names and (name in ss.output_names or name in ss.state_names):
                    found = (node, d, 1.0)
        if found is None:
            raise InputError(f"transmissibility_system: {name!r} is neither a motion of the excitation node "
                             f"{ss.excitation_node!r} nor of a body (<body>_position_m / _velocity_m_s / "
                             f"_acceleration_m_s2); give StateSpaceModel.transmissibility_signals")
        out.append(found)
    return tuple(out)


def _node_row(ss: StateSpaceModel, node: str, P0: np.ndarray):
    """(c, d): the node's position c z + d x_e in the displacement-driven coordinates z (x = z + P0 x_e + ...)."""
    n = ss.A.shape[0]
    if node == ss.excitation_node:
        return np.zeros(n), 1.0
    k = ss.state_names.index(f"{node}_position_m")
    c = np.zeros(n)
    c[k] = 1.0
    return c, float(P0[k])


def _markov_tol(A, b, c, k) -> float:
    return 1e-10 * max(np.linalg.norm(c) * np.linalg.norm(b), 1e-300) * max(np.linalg.norm(A, 2), 1.0) ** k


def _divide(A, b, c_o, d_o, c_i, d_i):
    """(A, b, c, d, r): the output driven by the inverse of the input (its input v = y_in^(r), r the
    relative degree of y_in), so that y_out / y_in = s^r (c (sI - A)^-1 b + d)."""
    n = A.shape[0]
    if abs(d_i) > 1e-12 * max(1.0, np.linalg.norm(c_i) * np.linalg.norm(b)):
        r, beta, cAr = 0, d_i, c_i
    else:
        v, r = b.copy(), None
        for k in range(1, n + 1):
            m = float(c_i @ v)
            if abs(m) > _markov_tol(A, b, c_i, k - 1):
                r, beta = k, m
                break
            v = A @ v
        if r is None:
            raise InputError("transmissibility_system: the input signal does not move with the excitation (zero "
                             "transfer function): no transmissibility")
        cAr = c_i @ np.linalg.matrix_power(A, r)
    return (A - np.outer(b, cAr) / beta, b / beta, c_o - d_o * cAr / beta, d_o / beta, r)


def _times_s_power(A, b, c, d, m: int, what: str):
    """s^m (c (sI - A)^-1 b + d) as a proper system: m > 0 needs the first Markov parameters to vanish
    (c (sI - A)^-1 b s^m = c A^m (sI - A)^-1 b + sum s^(m-1-k) c A^k b); m < 0 adds |m| integrators."""
    if m == 0:
        return A, b, c, d
    if m > 0:
        improper = abs(d) > 1e-12 * max(abs(d), 1.0) if m >= 1 else False
        v = b.copy()
        for k in range(m - 1):
            improper = improper or abs(float(c @ v)) > _markov_tol(A, b, c, k)
            v = A @ v
        if improper:
            raise InputError(f"transmissibility_system: {what} grows without bound with frequency (improper): no "
                             f"finite system realises it; use frequency_response")
        return A, b, c @ np.linalg.matrix_power(A, m), float(c @ v)
    n, q = A.shape[0], -m  # series: the system, then q integrators
    Aa = np.zeros((n + q, n + q))
    Aa[:n, :n] = A
    Aa[n, :n] = c
    for j in range(1, q):
        Aa[n + j, n + j - 1] = 1.0
    ba = np.concatenate([b, [d], np.zeros(q - 1)])
    ca = np.zeros(n + q)
    ca[-1] = 1.0
    return Aa, ba, ca, 0.0


def _krylov_basis(A, b):
    """Orthonormal basis of span{b, A b, A^2 b, ...} (Arnoldi, reorthogonalised)."""
    n = A.shape[0]
    nb = np.linalg.norm(b)
    if n == 0 or nb == 0.0:
        return np.zeros((n, 0))
    scale = max(np.linalg.norm(A, 2), 1e-300)
    V = [b / nb]
    for _ in range(1, n):
        w = A @ V[-1]
        for _ in range(2):
            for v in V:
                w = w - (v @ w) * v
        h = np.linalg.norm(w)
        if h <= _KRYLOV_TOL * scale:
            break
        V.append(w / h)
    return np.column_stack(V)


def _minimal(A, b, c, d):
    """A minimal realization of the SISO (A, b, c, d): balanced, then the controllable part, then its
    observable part (orthogonal Krylov bases)."""
    from scipy.linalg import matrix_balance

    if A.shape[0]:
        _, (scale, _) = matrix_balance(A, permute=False, separate=True)
        A, b, c = A * scale[None, :] / scale[:, None], b / scale, c * scale
    V = _krylov_basis(A, b)
    A, b, c = V.T @ A @ V, V.T @ b, c @ V
    W = _krylov_basis(A.T, c)
    return W.T @ A @ W, W.T @ b, c @ W, float(d)


def _node_response(ss: StateSpaceModel, node: str, f):
    """The node's position per unit displacement of the excitation node, at f (Hz): the reference."""
    if node == ss.excitation_node:
        return np.ones(len(f), dtype=complex)
    k = ss.state_names.index(f"{node}_position_m")
    cols = ss._displacement_inputs(f"{ss.excitation_node}_displacement")
    n = ss.A.shape[0]
    out = np.empty(len(f), dtype=complex)
    for i, fi in enumerate(f):
        s = 2j * np.pi * fi
        u = ss.B[:, cols] @ np.array([1.0, s, s * s])
        out[i] = np.linalg.solve(s * np.eye(n) - ss.A, u)[k]
    return out


def _check_frequencies(*systems) -> np.ndarray:
    """Frequencies (Hz) around every mode of the systems (a decade beyond each end)."""
    lam = np.concatenate([np.abs(np.linalg.eigvals(sys_.A)) for sys_ in systems if sys_.A.size] or [np.ones(1)])
    lam = lam[lam > 1e-9 * max(1.0, float(lam.max()))]
    if not lam.size:
        lam = np.ones(1)
    return np.geomspace(lam.min() / (2 * np.pi) / 10.0, lam.max() / (2 * np.pi) * 10.0, 64)


def _transmissibility_system(ss: StateSpaceModel, quantity) -> StateSpaceModel:
    """:meth:`StateSpaceModel.transmissibility_system` (see there)."""
    if quantity is not None and quantity not in _QUANTITY_DERIVATIVE:
        raise InputError(f"transmissibility_system: quantity must be None or one of {sorted(_QUANTITY_DERIVATIVE)}, "
                         f"got {quantity!r}")
    cols = ss._displacement_inputs(f"{ss.excitation_node}_displacement")
    if cols is None:
        if quantity is None and ss.input_names == (ss.transmissibility_input,) and len(ss.output_names) == 1:
            return ss  # already the transmissibility system
        raise InputError(f"transmissibility_system: the model has no excitation inputs "
                         f"{ss.excitation_node}_position_m / _velocity_m_s / _acceleration_m_s2")
    (node_in, der_in, gain_in), (node_out, der_out, gain_out) = _signals(ss)
    A = np.asarray(ss.A, dtype=float)
    B0, B1, B2 = (np.asarray(ss.B[:, k], dtype=float) for k in cols)
    P0 = A @ B2 + B1  # z = x - B2 x_e' - P0 x_e: z' = A z + Bx x_e
    Bx = A @ P0 + B0
    c_o, d_o = _node_row(ss, node_out, P0)
    c_i, d_i = _node_row(ss, node_in, P0)
    At, bt, ct, dt, r = _divide(A, Bx, c_o, d_o, c_i, d_i)
    if quantity is None:
        der = None
        m, gain = r + der_out - der_in, ss.transmissibility_gain * gain_out / gain_in
        in_name, out_name = ss.transmissibility_input, ss.transmissibility_output
        tau = ss.output_delays_s.get(out_name, 0.0) - ss.output_delays_s.get(in_name, 0.0)
    else:
        der = _QUANTITY_DERIVATIVE[quantity]
        m, gain, tau = r, 1.0, 0.0
        in_name, out_name = (f"{node}_{_MOTION_SUFFIX[der]}" for node in (node_in, node_out))
    At, bt, ct, dt = _times_s_power(At, bt, ct, dt, m, f"{out_name} over {in_name}")
    Am, bm, cm, dm = _minimal(At, bt, gain * ct, gain * dt)
    signals = ((node_in, der_in, 1.0), (node_out, der_out, 1.0)) if der is None else \
        ((node_in, der, 1.0), (node_out, der, 1.0))
    siso = StateSpaceModel(Am, bm[:, None], cm[None, :], np.array([[dm]]),
                           tuple(f"state_{i}" for i in range(Am.shape[0])), (in_name,), (out_name,),
                           ss.excitation_node, out_name, in_name, 1.0, {out_name: tau} if tau else {}, signals)
    f = _check_frequencies(ss, siso)
    got = siso.transmissibility(f)
    if quantity is None:
        ref = ss.transmissibility(f)
    else:
        ref = _node_response(ss, node_out, f) / _node_response(ss, node_in, f)
    err = np.abs(got - ref)
    if not np.all(err <= _VERIFY_RTOL * np.abs(ref) + 1e-9 * float(np.max(np.abs(ref)))):
        raise ComputationError(f"transmissibility_system: the realization of {out_name} over {in_name} departs "
                               f"from the model's transmissibility by {float(np.max(err / np.abs(ref))):.3g} (rel.); "
                               f"use frequency_response")
    return siso


@dataclass
class Mode:
    frequency_hz: float
    damping_ratio: float
    eigenvalue_real: float
    eigenvalue_imag: float


@dataclass
class LinearizationReport:
    """Everything ``python -m qzs_drake.linearize --json`` prints (SI in, units in names).

    The first fields are those of the one-body isolator (the output body's): its mass, the
    support's compression (``support_element``: the model's disk stack, else the first spring
    under the output body), its position, the stack's disk deflections and force, the output
    body's own tangent stiffness and damping (K[o, o], C[o, o]: everything joining it to the
    rest, held fixed) from ``Linearize`` and from the statics, and its undamped frequency
    sqrt(K[o, o] / m) / (2 pi).  ``natural_frequencies_hz``: of the whole (M, K); ``modes``:
    of A (zero eigenvalues of hysteretic states left out, counted in ``notes``).
    """

    parameter_set: str
    mass_kg: float
    equilibrium_deflection_mm: float  # the support's compression at rest
    mass_position_mm: float  # the output body's, from the reference position, upward
    disk_deflections_mm: list
    stack_force_n: float  # the support's static force
    tangent_stiffness_n_per_mm: float  # from Linearize (A matrix), K[o, o]
    static_stiffness_n_per_mm: float  # from the statics (elements' tangents; a stack's 1 / sum(1/k_i))
    damping_n_s_per_mm: float  # from Linearize (A matrix), C[o, o]
    undamped_natural_frequency_hz: float
    modes: list = field(default_factory=list)
    other_equilibria: list = field(default_factory=list)
    state_space: StateSpaceModel | None = None
    # every body, every element
    support_element: str = ""
    bodies: list = field(default_factory=list)
    positions_mm: dict = field(default_factory=dict)
    deflections_mm: dict = field(default_factory=dict)
    forces_n: dict = field(default_factory=dict)
    internal_states: dict = field(default_factory=dict)
    mass_matrix_kg: list = field(default_factory=list)
    stiffness_matrix_n_per_m: list = field(default_factory=list)
    damping_matrix_n_s_per_m: list = field(default_factory=list)
    natural_frequencies_hz: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    full_state_space: StateSpaceModel | None = None

    def to_dict(self):
        """JSON-ready: the fields above, plus ``A``, ``B``, ``C``, ``D``, ``states``, ``inputs``,
        ``outputs`` of ``state_space`` and ``full_state_space`` as an object of the same keys."""
        out = {k: v for k, v in asdict(self).items() if k not in ("state_space", "full_state_space")}
        if self.state_space is not None:
            out.update(self.state_space.to_dict())
        if self.full_state_space is not None:
            out["full_state_space"] = self.full_state_space.to_dict()
        return out

    @property
    def A(self) -> list:
        """The state matrix as lists (kept for callers of the earlier report)."""
        return self.state_space.A.tolist()


def modes_from_state_matrix(A, drop_zero: bool = False) -> list[Mode]:
    """Second-order modes of x' = A x, by ascending natural frequency.

    A complex pair lambda, conj(lambda) is one mode: omega_n = |lambda|,
    zeta = -Re(lambda) / |lambda|.  Real eigenvalues (overdamped) are paired in order,
    lambda_1 lambda_2 = omega_n^2 and lambda_1 + lambda_2 = -2 zeta omega_n (the roots
    of s^2 + 2 zeta omega_n s + omega_n^2); a lone real eigenvalue is reported with
    omega_n = |lambda| and zeta = 1.  ``drop_zero``: real eigenvalues below 1e-9 of the
    largest are left out (the neutral offset of a hysteretic state, not a mode).
    """
    A = finite_values(A, "A")
    if np.ndim(A) != 2 or A.shape[0] != A.shape[1]:
        raise InputError(f"modes_from_state_matrix: A must be a square matrix, got shape {np.shape(A)}")
    eig = np.linalg.eigvals(A)
    scale = max(1.0, float(np.max(np.abs(eig)))) if len(eig) else 1.0
    complex_up = [lam for lam in eig if lam.imag > 1e-12 * scale]
    reals = sorted(float(lam.real) for lam in eig if abs(lam.imag) <= 1e-12 * scale)
    if drop_zero:
        reals = [lam for lam in reals if abs(lam) > 1e-9 * scale]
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


# ------------------------------------------------------------------ names
def state_names(model) -> tuple:
    """The state names of ``model``'s linear model (see the module docstring)."""
    names = [f"{b}_position_m" for b in model.body_names] + [f"{b}_velocity_m_s" for b in model.body_names]
    for e in model.elements:
        names.extend(f"{e.name}_{s}" for s in (e.STATE_NAMES or tuple(f"z{i}" for i in range(e.N_STATES))))
    return tuple(names)


def input_names(model) -> tuple:
    node = model.excitation.node
    forces = (("external_force_n",) if model.n_bodies == 1
              else tuple(f"{b}_external_force_n" for b in model.body_names))
    return tuple(f"{node}_{s}" for s in _EXCITATION_SUFFIX) + forces


def sensor_output_name(sensor) -> str:
    return f"{sensor.name}_{_SENSOR_SUFFIX[sensor.quantity]}"


def output_names(model) -> tuple:
    return (tuple(f"{b}_acceleration_m_s2" for b in model.body_names)
            + tuple(sensor_output_name(s) for s in model.sensors)
            + tuple(f"{e.name}_force_n" for e in model.elements)
            + tuple(f"{e.name}_deflection_m" for e in model.elements))


# ------------------------------------------------------------------ the linearisation
def _wrapper(model, frozen):
    """The rig's diagram with one input [x_e, v_e, a_e, F_ext (n)] and one output [a (n), F (m), D (m)],
    as ``Linearize`` takes one port each."""
    built = build_rig_diagram(model, export_excitation_input=True, export_force_input=True, frozen_splits=frozen,
                              log_signals=(), export_outputs=("body_accelerations", "element_forces",
                                                              "element_deflections"))
    n, m = model.n_bodies, len(model.elements)
    builder = DiagramBuilder()
    inner = builder.AddNamedSystem("rig", built.diagram)
    demux = builder.AddNamedSystem("inputs", Demultiplexer([3, n]))
    builder.Connect(demux.get_output_port(0), inner.GetInputPort("excitation"))
    builder.Connect(demux.get_output_port(1), inner.GetInputPort("external_forces"))
    builder.ExportInput(demux.get_input_port(0), "u")
    sizes = [n] + ([m, m] if m else [])
    mux = builder.AddNamedSystem("outputs", Multiplexer(sizes))
    ports = ("body_accelerations", "element_forces", "element_deflections") if m else ("body_accelerations",)
    for i, name in enumerate(ports):
        builder.Connect(inner.GetOutputPort(name), mux.get_input_port(i))
    builder.ExportOutput(mux.get_output_port(0), "y")
    return builder.Build(), built


def _state_order_check(wrapper, built, model):
    """The wrapper's continuous state is [q, v, z] (bodies, then internal states): checked."""
    ctx = wrapper.CreateDefaultContext()
    n_x = ctx.num_continuous_states()
    expected = 2 * model.n_bodies + model.n_internal_states
    if n_x != expected:
        raise ComputationError(f"linearize: the diagram of {model.name!r} has {n_x} continuous states, expected "
                               f"{expected} (bodies and internal states)")
    ctx.SetContinuousState(np.arange(n_x, dtype=float))
    plant_x = built.plant.GetMyContextFromRoot(ctx).get_continuous_state_vector().CopyToVector()
    if not np.array_equal(plant_x, np.arange(2 * model.n_bodies, dtype=float)):
        raise ComputationError("linearize: the bodies' states are not first in the diagram's state vector")


def _element_tangent(model, e, state):
    """dF/dD (N/m) of element ``e`` at the static ``state`` (its own law at rest)."""
    D = state.deflections_m[e.name]
    if e.TYPE == "disk_stack":
        if D <= 0.0:
            return 0.0
        return float(e.stack.state_from_disk_deflections(state.splits[e.name]).stack_stiffness_n_per_m)
    z = state.internal_states.get(e.name)
    z = None if z is None else [np.array([v]) for v in z]
    F_ref = np.array([state.forces_n[e.options["spring"]]]) if e.REFERENCE else None
    return float(np.asarray(e.partials(e.values, np.array([D]), np.array([0.0]), z, F_ref)["D"]).reshape(-1)[0])


def _support(model):
    """The element the report's support fields describe: the model's one disk stack, else the first
    spring or contact with the output body on top (None if there is none)."""
    stacks = model.elements_of_type("disk_stack")
    if len(stacks) == 1:
        return stacks[0]
    body = model.output_body
    return next((e for e in model.elements if e.ROLE in ("spring", "contact") and e.between[0] == body), None)


def _notes(model, state, frozen) -> list:
    out = []
    for e in model.elements:
        p = e.p
        if e.TYPE == "coulomb":
            c = p["friction_force_n"] / p["velocity_scale_m_s"]
            out.append(f"{e.name} (coulomb): tanh-smoothed friction linearises to a viscous c = F_c / v_s = "
                       f"{c * 1e-3:.6g} N s/mm at zero velocity (a property of the smoothing, not of friction)")
        elif e.TYPE == "edge_friction":
            F = state.forces_n[e.options["spring"]]
            c = p["friction_coefficient"] * F / p["velocity_scale_m_s"]
            out.append(f"{e.name} (edge_friction): tanh-smoothed edge friction linearises to a viscous c = w F_ref / "
                       f"v_s = {c * 1e-3:.6g} N s/mm at zero velocity (a property of the smoothing, not of friction)")
        elif e.TYPE == "quadratic_damping":
            out.append(f"{e.name} (quadratic_damping): c2 v |v| linearises to 0 at rest (no damping in the linear "
                       f"model)")
        elif e.N_STATES:
            out.append(f"{e.name} ({e.TYPE}): linearised about its rest state {state.internal_states.get(e.name)} "
                       f"(Bouc-Wen: z = 0, dz/dt = dD/dt to first order, a spring of k through z; the offset of z is a "
                       f"zero eigenvalue, not a mode)")
    for name, split in frozen.items():
        out.append(f"{name} (disk_stack): linearised on the frozen split of the equilibrium, disks "
                   f"{', '.join(f'{s * 1e3:.6g}' for s in split)} mm")
    for s in model.sensors:
        if s.gain != 1.0:
            out.append(f"sensor {s.name!r}: its row {sensor_output_name(s)} includes its gain {s.gain:.6g}")
        if s.delay_s:
            out.append(f"sensor {s.name!r}: reads {s.delay_s * 1e3:.6g} ms late; a delay has no finite state space, so "
                       f"A, B, C, D leave it out; frequency_response applies exp(-i w tau) to its row "
                       f"{sensor_output_name(s)}")
    return out


def operating_point(model, equilibrium="lowest", excitation_position_m: float = 0.0):
    """(system, context, static state, frozen splits): the rig's diagram with one input port
    u = [x_e, v_e, a_e, F_ext (one per body)] and one output port y = [body accelerations, element
    forces, element deflections], its context at rest at the static equilibrium with u fixed there
    (what :func:`linearize` hands to Drake's ``Linearize``; its state is [q, v, z]).

    Raises
    ------
    ComputationError
        The diagram is not at rest there (a residual rate above 1e-9 g).
    """
    excitation_position_m = finite_number(excitation_position_m, "excitation_position_m", unit="m")
    state = model.static_equilibrium(excitation_position_m, equilibrium)
    frozen = {e.name: tuple(state.splits[e.name]) for e in model.elements_of_type("disk_stack")
              if e.has_branch_state}
    wrapper, built = _wrapper(model, frozen)
    _state_order_check(wrapper, built, model)
    n = model.n_bodies
    context = wrapper.CreateDefaultContext()
    built.set_state(context, state.positions_m, None, state.internal_states, None)
    wrapper.get_input_port(0).FixValue(context, np.concatenate([[excitation_position_m, 0.0, 0.0], np.zeros(n)]))
    derivs = wrapper.EvalTimeDerivatives(context).CopyToVector()
    residual = float(np.max(np.abs(derivs[n:]))) if derivs.size > n else 0.0
    if residual > 1e-9 * max(model.gravity_m_s2, 1.0):
        raise ComputationError(f"linearize: {model.name!r} is not at rest at the computed equilibrium (residual "
                               f"rate {residual:.3g} in SI units)")
    return wrapper, context, state, frozen


def linearize(model, equilibrium="lowest", excitation_position_m: float = 0.0) -> LinearizationReport:
    """The static equilibrium of any rig and its linear model there (see the module docstring).

    Parameters
    ----------
    model : RigModel
        ``qzs_drake.params.model_file.load_model("seed-000")`` or any model.
    equilibrium : {"lowest", "highest"} or int
        Which stable equilibrium when a support has several; the stack's others are listed in
        ``other_equilibria``.
    excitation_position_m : float
        Position of the excitation node at the operating point (m).

    Returns
    -------
    LinearizationReport
        With ``state_space`` and ``full_state_space`` both the whole linear model.

    Raises
    ------
    NoEquilibriumError
        When a support cannot carry its load.
    ComputationError
        The diagram is not at rest at the computed equilibrium.

    Examples
    --------
    Seed 000 at 10.7 kg: 24.53 N/mm and 7.620 Hz (seed digest 24.5 N/mm, 7.62 Hz).

    >>> from qzs_drake.params.model_file import load_model
    >>> rep = linearize(load_model("seed-000"))
    >>> round(rep.tangent_stiffness_n_per_mm, 2), round(rep.modes[0]["frequency_hz"], 3)
    (24.53, 7.62)
    >>> rep.state_space.output_names[:3]
    ('mass_acceleration_m_s2', 'base_accelerometer_m_s2', 'mass_accelerometer_m_s2')
    """
    system, context, state, frozen = operating_point(model, equilibrium, excitation_position_m)
    lin = Linearize(system, context, input_port_index=system.get_input_port(0).get_index(),
                    output_port_index=system.get_output_port(0).get_index())
    A, B = np.asarray(lin.A()), np.asarray(lin.B())
    C_raw, D_raw = np.asarray(lin.C()), np.asarray(lin.D())
    full = _full_state_space(model, A, B, C_raw, D_raw)
    return _report(model, state, frozen, full, full)


def _full_state_space(model, A, B, C_raw, D_raw) -> StateSpaceModel:
    """The named state space: body accelerations, sensor rows (with their gains), element forces and
    deflections (C_raw, D_raw: [a (n), F (m), D (m)])."""
    n, m = model.n_bodies, len(model.elements)
    n_x, n_u = A.shape[0], B.shape[1]
    rows_C, rows_D = [C_raw[:n]], [D_raw[:n]]
    delays = {}
    for s in model.sensors:
        c, d = np.zeros(n_x), np.zeros(n_u)
        if model.is_body(s.node):
            i = model.body_index(s.node)
            if s.quantity == "acceleration":
                c, d = C_raw[i].copy(), D_raw[i].copy()
            else:
                c[i + (n if s.quantity == "velocity" else 0)] = 1.0
        else:  # the excitation node (a sensor never reads ground)
            d[s.derivative] = 1.0
        rows_C.append(s.gain * c[None, :])
        rows_D.append(s.gain * d[None, :])
        if s.delay_s:
            delays[sensor_output_name(s)] = s.delay_s
    rows_C.append(C_raw[n:n + 2 * m])
    rows_D.append(D_raw[n:n + 2 * m])
    trans_out = trans_in = "mass_acceleration_m_s2"
    signals = ()
    if model.transmissibility:
        pair = (model.input_sensor, model.output_sensor)
        trans_in, trans_out = (sensor_output_name(s) for s in pair)
        signals = tuple((s.node, s.derivative, s.gain) for s in pair)  # the rows carry the gains
    return StateSpaceModel(A, B, np.vstack(rows_C), np.vstack(rows_D), state_names(model), input_names(model),
                           output_names(model), model.excitation.node, trans_out, trans_in, 1.0, delays, signals)


def _report(model, state, frozen, view, full) -> LinearizationReport:
    n = model.n_bodies
    A = full.A
    M = np.diag(model.masses_kg)
    K = -M @ A[n:2 * n, :n]
    Cd = -M @ A[n:2 * n, n:2 * n]
    o = model.body_index(model.output_body)
    mass = model.masses_kg[o]
    k, c = float(K[o, o]), float(Cd[o, o])
    support = _support(model)
    static_k = sum(_element_tangent(model, e, state) for e in model.elements
                   if model.output_body in e.between and e.ROLE in ELASTIC_ROLES)
    eig = np.linalg.eigvals(np.linalg.solve(M, K))
    natural = sorted(float(np.sqrt(max(v.real, 0.0)) / (2 * math.pi)) for v in eig)
    notes = _notes(model, state, frozen) + [_excitation_note(model, full)]
    modes = modes_from_state_matrix(A, drop_zero=bool(model.n_internal_states))
    if model.n_internal_states:
        lam = np.linalg.eigvals(A)
        scale = max(1.0, float(np.max(np.abs(lam))))
        zeros = int(np.sum((np.abs(lam.imag) <= 1e-12 * scale) & (np.abs(lam.real) <= 1e-9 * scale)))
        if zeros:
            notes.append(f"{zeros} zero eigenvalue(s) of A (the neutral offsets of internal states) are not modes "
                         f"and are left out of modes")
    stack = support if support is not None and support.TYPE == "disk_stack" else None
    D_support = state.deflections_m[support.name] if support is not None else 0.0
    return LinearizationReport(
        parameter_set=model.name, mass_kg=mass,
        equilibrium_deflection_mm=D_support * 1e3,
        mass_position_mm=float(state.positions_m[o]) * 1e3,
        disk_deflections_mm=[s * 1e3 for s in state.splits[stack.name]] if stack is not None else [],
        stack_force_n=float(state.forces_n[support.name]) if support is not None else 0.0,
        tangent_stiffness_n_per_mm=k * 1e-3,
        static_stiffness_n_per_mm=static_k * 1e-3,
        damping_n_s_per_mm=c * 1e-3,
        undamped_natural_frequency_hz=math.sqrt(k / mass) / (2 * math.pi) if k > 0 else 0.0,
        modes=[asdict(md) for md in modes],
        other_equilibria=_other_equilibria(model, state, stack),
        state_space=view,
        support_element=support.name if support is not None else "",
        bodies=list(model.body_names),
        positions_mm={b: float(x) * 1e3 for b, x in zip(model.body_names, state.positions_m)},
        deflections_mm={k_: v * 1e3 for k_, v in state.deflections_m.items()},
        forces_n=dict(state.forces_n),
        internal_states={k_: list(v) for k_, v in state.internal_states.items()},
        mass_matrix_kg=M.tolist(), stiffness_matrix_n_per_m=K.tolist(), damping_matrix_n_s_per_m=Cd.tolist(),
        natural_frequencies_hz=natural, notes=notes, full_state_space=full)


def _excitation_note(model, full: StateSpaceModel) -> str:
    """What the three excitation inputs are (issue 18: a Bode plot of the acceleration input alone is zero)."""
    node = model.excitation.node
    k = full.input_names.index(f"{node}_acceleration_m_s2")
    dead = not np.any(full.B[:, k])
    return (f"inputs {node}_position_m, {node}_velocity_m_s, {node}_acceleration_m_s2 are one motion of {node!r}, not "
            f"three signals" + (f" ({node}_acceleration_m_s2: no element of this model reads it, its B column is "
                                f"zero, so alone it moves no body; only a sensor on {node!r} sees it)" if dead else "")
            + f": drive them together (frequency_response(f, '{node}_displacement', ...)), or take "
              f"state_space.transmissibility_system() (one input, one output, minimal; 'displacement' for the "
              f"node positions)")


def _other_equilibria(model, state, stack) -> list:
    """The stack's other static configurations under its static force, when it carries its load alone
    (no other spring between its nodes)."""
    if stack is None:
        return []
    others = [e for e in model.elements_between(*stack.between) if e is not stack and e.ROLE in ELASTIC_ROLES]
    probe = np.array([0.0, state.deflections_m[stack.name]])
    if any(np.any(np.asarray(e.rest_force(probe)) != 0.0) for e in others):
        return []
    D = state.deflections_m[stack.name]
    return [dict(deflection_mm=st.total_deflection_m * 1e3,
                 tangent_stiffness_n_per_mm=st.stack_stiffness_n_per_m * 1e-3, classification=st.classification)
            for st in stack.stack.equilibria_for_load(state.forces_n[stack.name])
            if abs(st.total_deflection_m - D) > 1e-12]


# ------------------------------------------------------------------ the one-body isolator's names
def _isolator_stack(model):
    """The disk stack of a one-body isolator (one body on one disk stack to the excitation node), or
    None."""
    stacks = model.elements_of_type("disk_stack")
    if model.n_bodies != 1 or len(stacks) != 1:
        return None
    stack = stacks[0]
    if stack.between != (model.body_names[0], model.excitation.node):
        return None
    return stack


def has_isolator_view(model) -> bool:
    """True when ``model`` is a one-body isolator on a disk stack (:func:`linearize_disk_stack`
    applies: the body on one disk stack to the excitation node, the transmissibility between
    accelerometers on the excitation node and the body)."""
    if _isolator_stack(model) is None:
        return False
    if not model.transmissibility:
        return True
    sin, sout = model.input_sensor, model.output_sensor
    return (sin.node == model.excitation.node and sout.node == model.body_names[0]
            and sin.quantity == sout.quantity == "acceleration")


def isolator_view(model, full: StateSpaceModel) -> StateSpaceModel:
    """The rows and columns of ``full`` under the one-body isolator's names: states (mass position,
    velocity, internal states), inputs :data:`INPUT_NAMES`, outputs :data:`OUTPUT_NAMES`."""
    stack = _isolator_stack(model)
    if stack is None:
        raise InputError(f"model {model.name!r}: the isolator's names need one body on one disk stack to the "
                         f"excitation node; use linearize() for the whole model")
    body = model.body_names[0]
    rows = [full.output_names.index(f"{body}_acceleration_m_s2"), full.output_names.index(f"{stack.name}_force_n"),
            full.output_names.index(f"{stack.name}_deflection_m")]
    states = STATE_NAMES + full.state_names[2:]
    gain, delay = 1.0, 0.0
    if model.transmissibility:
        sin, sout = model.input_sensor, model.output_sensor
        gain, delay = sout.gain / sin.gain, sout.delay_s - sin.delay_s
    return StateSpaceModel(full.A, full.B, full.C[rows], full.D[rows], states, INPUT_NAMES, OUTPUT_NAMES, "base",
                           "mass_acceleration_m_s2", "base_acceleration_m_s2", gain,
                           {"mass_acceleration_m_s2": delay} if delay else {})


def linearize_disk_stack(model, base_position_m: float = 0.0, which="lowest") -> LinearizationReport:
    """Find the static equilibrium of a one-body isolator on a disk stack and linearise there, with
    the isolator's names.

    Parameters
    ----------
    model : RigModel
        ``load_model("seed-000")`` or any one-body model on one disk stack to its excitation node
        (with any other elements: dampers, friction, Bouc-Wen, ...).
    base_position_m : float, optional
        Base position of the operating point (m).
    which : {"lowest", "highest"} or int, optional
        Which stable equilibrium when there are several; the others are listed in
        ``other_equilibria``.

    Returns
    -------
    LinearizationReport
        ``state_space`` under :data:`STATE_NAMES` (then any internal states), :data:`INPUT_NAMES`,
        :data:`OUTPUT_NAMES`; ``full_state_space`` with every signal (:func:`linearize`).
        ``state_space.transmissibility`` carries the accelerometers' gain ratio and delay.

    Raises
    ------
    InputError
        Not a one-body isolator on a disk stack.
    NoEquilibriumError
        When the stack cannot carry the mass.

    Examples
    --------
    Seed 000 at 10.7 kg: 24.5 N/mm and 7.62 Hz (seed digest).

    >>> from qzs_drake.params.model_file import load_model
    >>> rep = linearize_disk_stack(load_model("seed-000"))
    >>> round(rep.tangent_stiffness_n_per_mm, 2), round(rep.modes[0]["frequency_hz"], 2)
    (24.53, 7.62)
    >>> rep.state_space.output_names
    ('mass_acceleration_m_s2', 'stack_force_n', 'travel_m')
    """
    if _isolator_stack(model) is None:
        raise InputError(f"model {model.name!r}: linearize_disk_stack needs one body on one disk stack to the "
                         f"excitation node; use linearize() for the whole model")
    rep = linearize(model, which, base_position_m)
    rep.state_space = isolator_view(model, rep.full_state_space)
    return rep
