"""Any rig described by a :class:`~qzs_drake.params.model.RigModel` as a harmonic-balance model.

One model for every network (the disk-stack isolator, the quarter car, a two-mass isolator,
a calibrated ``model.json``): the coordinates q are the bodies' positions (m, model order,
from the rig's reference configuration), the excitation node moves as x_b(t), v_b(t), ground
is fixed at 0.  Each element of the model (:mod:`qzs_drake.elements`) between ``(top,
bottom)`` has its compression D = x_bottom - x_top and rate dD/dt = v_bottom - v_top, and
its own law gives the force F and its partials on whole arrays of samples (the AFT samples
of a period): ``element.force(ARRAY, values, D, Ddot, z, F_ref)`` and
``element.partials(...)``; a disk stack's node is solved along the orbit
(``DiskStackElement.orbit_force_and_stiffness``, the branch followed from the static split,
seed 000 Figs. 5-6); an ``edge_friction`` element (DIN EN 16984) reads its spring's force,
dF/dD += dF/dF_ref dF_ref/dD.  +F acts on ``top``, -F on ``bottom`` (the convention of
``qzs_drake.elements.base``), gravity -m_i g on each body:

    M q'' = sum_e (+-F_e)(D_e, dD_e/dt, z_e, F_ref) - M g,     z_e' = G_e(D_e, dD_e/dt, z_e)

(NLvib's "M, D, K plus a list of nonlinear elements"; Krack & Gross 2019, Sec. 2).  The
same laws run the Drake systems (``qzs_drake.systems.element_forces.ElementForces``), so
harmonic balance, its Jacobians, the Floquet analysis and the time domain share one source
of physics truth.

Internal states (Bouc-Wen's z, ``Element.N_STATES``): the model has ``n_internal`` = s
states (model order of the elements), ``static_internal_state()`` and
``internal_rates(q, qdot, xb, vb, z)`` (:class:`~qzs_drake.analyses.hbm.model.RateSamples`);
``forces`` then takes z (N, s) and returns ``d_z``.

Signals.  The transmissibility is the model's own (``model.input_sensor`` ->
``model.output_sensor``): a body's quantity is ``Signal("dof", index, derivative)``, the
excitation node's ``Signal("excitation", 0, derivative)``.  Their row labels keep the names
the project has always used (:func:`signal_label`: ``base_acc_m_s2`` -> ``mass_acc_m_s2``
for an isolator, ``wheel_displacement`` -> ``chassis_displacement`` for a quarter car).  The
sensors' terms (gain, delay) are not part of the dynamics: :meth:`NetworkModel.sensor_factor`
gives their complex factor on the first harmonic, which the sweep applies to its rows
(``qzs_drake.analyses.hbm.sweep.apply_sensor_terms``).

Examples
--------
>>> import numpy as np
>>> from qzs_drake.params.model_file import load_model
>>> m = NetworkModel(load_model("seed-000", mass_kg=10.7))
>>> m.n_dof, m.input_signal.name, m.output_signal.name
(1, 'base_acc_m_s2', 'mass_acc_m_s2')
>>> q0 = m.static_state()[None, :]  # at rest the stack carries the weight: no net force
>>> abs(float(m.forces(q0, 0 * q0, np.zeros(1), np.zeros(1)).force[0, 0])) < 1e-9
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qzs_drake.analyses.hbm.model import ForceSamples, OrbitCheck, RateSamples, Signal
from qzs_drake.elements.base import ARRAY, NODE_GROUND
from qzs_drake.errors import InputError
from qzs_drake.params.model import DERIVATIVE, RigModel, Sensor
from qzs_drake.physics.disk_stack import NoEquilibriumError

#: the sensor terms whose factor on a harmonic the harmonic-balance rows apply
SENSOR_TERM_TYPES = ("sensor_gain", "sensor_delay")
_SHORT = {"displacement": "disp_m", "velocity": "vel_m_s", "acceleration": "acc_m_s2"}
_SENSOR_SUFFIXES = ("_accelerometer", "_displacement", "_velocity", "_acceleration", "_sensor")


def signal_label(sensor: Sensor, quantity: str | None = None) -> str:
    """The row label of a sensor's signal (``quantity`` replaces the sensor's own).

    A sensor named after its node (``mass_accelerometer`` on ``mass``) is labelled by the node
    and the unit (``mass_acc_m_s2``: seed 000's rig); one named for a place of its own (``wheel``
    on ``unsprung``, ``chassis`` on ``sprung``) by that name and the quantity
    (``wheel_displacement``: seed 001's quarter car)."""
    quantity = quantity or sensor.quantity
    if sensor.name == sensor.node or sensor.name.startswith(sensor.node + "_"):
        return f"{sensor.node}_{_SHORT[quantity]}"
    place = sensor.name
    for suffix in _SENSOR_SUFFIXES:
        if place.endswith(suffix) and len(place) > len(suffix):
            place = place[: -len(suffix)]
            break
    return f"{place}_{quantity}"


class _Pair:
    """The elements between one ordered node pair (top, bottom): they share D and dD/dt.

    ``a`` (n,): +1 on the top body, -1 on the bottom body (the force's sign on each); dD/dq = -a;
    ``ex``: dD/dx_b (+1: the excitation node is the bottom, -1: the top, 0: neither)."""

    __slots__ = ("top", "bottom", "a", "ex", "A", "ax", "items", "plain")

    def __init__(self, model: RigModel, top: str, bottom: str):
        n = model.n_bodies
        self.top, self.bottom = _node(model, top), _node(model, bottom)
        self.a = np.zeros(n)
        if model.is_body(top):
            self.a[model.body_index(top)] += 1.0
        if model.is_body(bottom):
            self.a[model.body_index(bottom)] -= 1.0
        exc = model.excitation.node
        self.ex = (1.0 if bottom == exc else 0.0) - (1.0 if top == exc else 0.0)
        self.A = -np.outer(self.a, self.a)  # d(force)/dq per unit dF/dD: a_i dD/dq_j
        self.ax = self.a * self.ex  # d(force)/dx_b per unit dF/dD
        #: (element index, element, is a disk stack, index of the element it reads or -1, its state slice or
        #: None), the springs before the elements that read them
        self.items = []
        self.plain = True  # no element of the pair reads another's force or has internal states

    def kinematics(self, q, qdot, xb, vb):
        """(D, dD/dt) at the samples (arrays (N,))."""
        (tk, ti), (bk, bi) = self.top, self.bottom
        if tk == "body":
            if bk == "excitation":  # a body on the base: the isolator's every element
                return xb - q[:, ti], vb - qdot[:, ti]
            if bk == "body":
                return q[:, bi] - q[:, ti], qdot[:, bi] - qdot[:, ti]
            return -q[:, ti], -qdot[:, ti]
        if tk == "excitation":
            return q[:, bi] - xb, qdot[:, bi] - vb
        return q[:, bi].copy(), qdot[:, bi].copy()


def _node(model, name):
    if model.is_body(name):
        return ("body", model.body_index(name))
    if name == model.excitation.node:
        return ("excitation", 0)
    if name == NODE_GROUND:
        return ("ground", 0)
    raise InputError(f"model {model.name!r}: unknown node {name!r}")


def _full(v, N):
    """``v`` as an array (N,) (None: no term, 0)."""
    if v is None:
        return np.zeros(N)
    return v if np.ndim(v) else np.full(N, float(v))


def _acc(total, value, sign):
    """total + sign value, without a copy for the first term of sign +1."""
    if sign == 0.0:
        return np.zeros_like(value) if total is None else total
    term = value if sign == 1.0 else sign * value
    return term if total is None else total + term


@dataclass(eq=False)
class NetworkModel:
    """The harmonic-balance model of ``model`` (see the module docstring).

    Parameters
    ----------
    model : RigModel
        The rig: bodies, elements, excitation node, sensors.
    equilibrium : "lowest", "highest" or int
        Which static equilibrium the orbits start from (several for a snap-through stack;
        ``RigModel.static_equilibrium``).
    quantity : {"displacement", "velocity", "acceleration"}, optional
        Read both transmissibility sensors in this quantity instead of their own (a quarter
        car's ``signal="acceleration"``).
    dampers : list of Element, optional
        Replace the model's dissipative elements (``ROLE == "damper"``: viscous, Coulomb, edge
        friction, quadratic) by these: ``dataclasses.replace(model, dampers=[])`` is the
        conservative system of the backbone (``qzs_drake.analyses.hbm.backbone``).  None: the
        model's own.

    Raises
    ------
    qzs_drake.errors.InputError
        An element the model cannot evaluate on arrays (naming it and its type), a sensor term
        it cannot apply, a transmissibility sensor on ground; on the first ``static_state()``,
        no static equilibrium.
    """

    model: RigModel
    equilibrium: object = "lowest"
    quantity: str | None = None
    dampers: list | None = None

    def __post_init__(self):
        model, quantity = self.model, self.quantity
        if not isinstance(model, RigModel):
            raise InputError(f"NetworkModel: needs a RigModel (qzs_drake.params.model), got {type(model).__name__}")
        if quantity is not None and quantity not in DERIVATIVE:
            raise InputError(f"signal: must be one of {sorted(DERIVATIVE)}, got {quantity!r}")
        if self.dampers is not None:
            kept = tuple(e for e in model.elements if e.ROLE != "damper")
            model = self.model = model.with_(elements=kept + tuple(self.dampers))
        self.name = model.name
        self.n_dof = model.n_bodies
        masses = np.array(model.masses_kg, dtype=float)
        self.mass_matrix = np.diag(masses)
        self._weights = masses * model.gravity_m_s2
        # private copies of the disk stacks: each keeps its orbit's branch memory (set_orbit_start)
        elements = [e.renamed() if e.TYPE == "disk_stack" else e for e in model.elements]
        self.elements = tuple(elements)
        names = [e.name for e in elements]
        starts = np.cumsum([0] + [e.N_STATES for e in elements])
        self._state_slices = tuple(slice(int(a), int(b)) for a, b in zip(starts[:-1], starts[1:]))
        self.n_internal = int(starts[-1])
        self._reference = tuple(names.index(e.options["spring"]) if e.REFERENCE else -1 for e in elements)
        pairs: dict = {}
        for i, e in sorted(enumerate(elements), key=lambda ie: self._reference[ie[0]] >= 0):
            pair = pairs.get(e.between)
            if pair is None:
                pair = pairs[e.between] = _Pair(model, *e.between)
            ref = self._reference[i]
            pair.items.append((i, e, e.TYPE == "disk_stack", ref, self._state_slices[i] if e.N_STATES else None))
            pair.plain = pair.plain and ref < 0 and not e.N_STATES
        self._pairs = tuple(pairs.values())
        self._pair_of = {item[0]: p for p in self._pairs for item in p.items}
        self._one = self.n_dof == 1
        single = self._one and len(self._pairs) == 1
        self._single = (self._pairs[0], float(self._pairs[0].a[0]), float(self._pairs[0].ax[0])) if single else None
        self._signals(quantity)
        self._static = None
        self._probe()

    @property
    def static(self):
        """The static equilibrium (``StaticState``, solved once on first use): every disk stack's orbit
        then follows its branch from the static split (``DiskStackElement.set_orbit_start``)."""
        if self._static is None:
            try:
                static = self.model.static_equilibrium(0.0, self.equilibrium)
            except NoEquilibriumError as exc:
                raise InputError(f"harmonic balance of {self.name!r}: no static equilibrium ({exc})") from None
            for e in self.elements:
                if e.TYPE == "disk_stack":
                    e.set_orbit_start(static.splits.get(e.name))
            self._static = static
        return self._static

    # ---------------------------------------------------------------- signals and sensors
    def _signals(self, quantity):
        m = self.model
        if m.transmissibility:
            sensors = (m.input_sensor, m.output_sensor)
        else:  # no transmissibility declared: excitation acceleration -> the first body's
            sensors = (Sensor(f"{m.excitation.node}_accelerometer", m.excitation.node, "acceleration"),
                       Sensor(f"{m.output_body}_accelerometer", m.output_body, "acceleration"))
        signals = []
        for s in sensors:
            q = quantity or s.quantity
            if m.is_body(s.node):
                signals.append(Signal("dof", m.body_index(s.node), DERIVATIVE[q], signal_label(s, q)))
            elif s.node == m.excitation.node:
                signals.append(Signal("excitation", 0, DERIVATIVE[q], signal_label(s, q)))
            else:
                raise InputError(f"harmonic balance of {m.name!r}: sensor {s.name!r} reads node {s.node!r}, "
                                 f"neither a body nor the excitation node")
            for t in s.terms:
                if t.TYPE not in SENSOR_TERM_TYPES:
                    raise InputError(f"harmonic balance of {m.name!r}: sensor {s.name!r} has a term of type "
                                     f"{t.TYPE!r}, which harmonic balance cannot apply (known: "
                                     f"{list(SENSOR_TERM_TYPES)})")
        self.input_sensor, self.output_sensor = sensors
        self.input_signal, self.output_signal = signals

    @property
    def has_sensor_terms(self) -> bool:
        """True when a transmissibility sensor reads through a gain or a delay."""
        return bool(self.input_sensor.terms or self.output_sensor.terms)

    def sensor_factor(self, omega_rad_s: float) -> complex:
        """The sensors' factor on the transmissibility's first harmonic at omega (rad/s): output
        sensor's terms over the input's (g_out/g_in exp(-i omega (tau_out - tau_in)))."""
        return self.output_sensor.frequency_factor(omega_rad_s) / self.input_sensor.frequency_factor(omega_rad_s)

    @property
    def sensor_gain_ratio(self) -> float:
        """g_out / g_in, the sensors' factor on every amplitude ratio (a delay shifts the record in
        time: it changes no peak-to-peak or RMS value of a periodic signal)."""
        return self.output_sensor.gain / self.input_sensor.gain

    def sensor_terms(self) -> dict:
        """The transmissibility sensors' terms, as documents report them."""
        return {role: {"sensor": s.name, "gain": float(s.gain), "delay_s": float(s.delay_s)}
                for role, s in (("input", self.input_sensor), ("output", self.output_sensor))}

    # ---------------------------------------------------------------- the protocol
    @property
    def mass_kg(self) -> float:
        """The mass (kg) of the output body (the isolated mass, the chassis)."""
        return self.model.mass_kg

    def static_state(self) -> np.ndarray:
        """q (m) at the static equilibrium under gravity, excitation at 0 (``equilibrium``)."""
        return np.array(self.static.positions_m, dtype=float)

    def static_internal_state(self) -> np.ndarray:
        """z (s,) at the static equilibrium (the elements' ``initial_states``)."""
        return np.array(self.static.internal_state_vector, dtype=float).reshape(self.n_internal)

    def internal_states_by_element(self, z) -> dict:
        """{element name: its internal states (tuple)} of a state vector z (s,), as Drake's
        ``RigDiagram.set_state`` takes them."""
        z = np.asarray(z, dtype=float).reshape(self.n_internal)
        return {e.name: tuple(z[sl]) for e, sl in zip(self.elements, self._state_slices) if e.N_STATES}

    def forces(self, q, qdot, xb, vb, z=None) -> ForceSamples:
        """F (N, n) on the bodies and its partials at N samples (q, qdot (N, n); xb, vb (N,); z (N, s)
        when the model has internal states)."""
        N = q.shape[0]
        n, s = self.n_dof, self.n_internal
        if s and z is None:
            raise ValueError(f"NetworkModel.forces: {self.name!r} has {s} internal state(s): pass z (N, {s})")
        d_z = np.zeros((N, n, s)) if s else None
        if self._single is not None:  # one body, every element between it and one node: no sums to form
            pair, a, ax = self._single
            F, K, C = self._pair_forces(pair, *pair.kinematics(q, qdot, xb, vb), z, d_z)
            if C is None:
                C = np.zeros(N)
            F = (F if a > 0.0 else -F) - self._weights[0]
            KX, CX = (K, C) if ax == 1.0 else (ax * K, ax * C)
            return ForceSamples(F[:, None], (-K)[:, None, None], (-C)[:, None, None], KX[:, None], CX[:, None],
                                d_z)
        sums = []
        for pair in self._pairs:
            D, Dd = pair.kinematics(q, qdot, xb, vb)
            F, K, C = self._pair_forces(pair, D, Dd, z, d_z)
            sums.append((pair, _full(F, N), _full(K, N), _full(C, N)))
        if self._one:  # one body: every pair acts on it with a = +-1, d(force)/dq = -dF/dD
            F = K = C = KX = CX = None
            for pair, Fp, Kp, Cp in sums:
                a, ax = pair.a[0], pair.ax[0]
                F = _acc(F, Fp, a)
                K = _acc(K, Kp, 1.0)
                C = _acc(C, Cp, 1.0)
                KX = _acc(KX, Kp, ax)
                CX = _acc(CX, Cp, ax)
            return ForceSamples((F - self._weights[0])[:, None], (-K)[:, None, None], (-C)[:, None, None],
                                KX[:, None], CX[:, None], d_z)
        force = np.broadcast_to(-self._weights, (N, n)).copy()
        d_q = np.zeros((N, n, n))
        d_qdot = np.zeros((N, n, n))
        d_xb = np.zeros((N, n))
        d_vb = np.zeros((N, n))
        for pair, Fp, Kp, Cp in sums:
            force += np.multiply.outer(Fp, pair.a)
            d_q += np.multiply.outer(Kp, pair.A)
            d_qdot += np.multiply.outer(Cp, pair.A)
            if pair.ex:
                d_xb += np.multiply.outer(Kp, pair.ax)
                d_vb += np.multiply.outer(Cp, pair.ax)
        return ForceSamples(force, d_q, d_qdot, d_xb, d_vb, d_z)

    def _pair_forces(self, pair, D, Dd, z, d_z):
        """(sum F, sum dF/dD, sum dF/dDdot) of a pair's elements (None: no term); their dF/dz scattered
        into ``d_z``."""
        if pair.plain:  # no internal states, no references: the hot path
            F = K = C = None
            for i, e, is_stack, _, _ in pair.items:
                if is_stack:
                    Fe, Ke, _ = e.orbit_force_and_stiffness(D)
                    F = Fe if F is None else F + Fe
                    K = Ke if K is None else K + Ke
                    continue
                Fe, p = e.force_and_partials(D, Dd)  # force and partials (an element may fuse them)
                F = Fe if F is None else F + Fe
                K = p["D"] if K is None else K + p["D"]
                C = p["Ddot"] if C is None else C + p["Ddot"]
            return F, K, C
        F = K = C = None
        laws = {}
        for i, e, is_stack, ref, sl in pair.items:
            if is_stack:
                Fe, Ke, _ = e.orbit_force_and_stiffness(D)
                Ce = Ze = None
            else:
                zz = None if sl is None else z[:, sl].T
                F_ref = None if ref < 0 else laws[ref][0]
                Fe, p = e.force_and_partials(D, Dd, zz, F_ref)
                Ke, Ce, Ze = p["D"], p["Ddot"], p.get("z")
                if ref >= 0:  # the chain rule through the spring whose force it reads
                    g = p["F_ref"]
                    _, Kr, Cr, Zr = laws[ref]
                    Ke = Ke + g * Kr
                    if Cr is not None:
                        Ce = Ce + g * Cr
                    if Zr is not None:
                        d_z[:, :, self._state_slices[ref]] += np.einsum("t,i,tj->tij", g, pair.a, Zr)
                if Ze is not None:
                    d_z[:, :, sl] += np.einsum("i,tj->tij", pair.a, Ze)
            laws[i] = (Fe, Ke, Ce, Ze)
            F = Fe if F is None else F + Fe
            K = Ke if K is None else K + Ke
            if Ce is not None:
                C = Ce if C is None else C + Ce
        return F, K, C

    def internal_rates(self, q, qdot, xb, vb, z) -> RateSamples:
        """z' = G (N, s) of the elements' internal states and its partials at the samples."""
        N, n, s = q.shape[0], self.n_dof, self.n_internal
        rate = np.zeros((N, s))
        d_q = np.zeros((N, s, n))
        d_qdot = np.zeros((N, s, n))
        d_z = np.zeros((N, s, s))
        d_xb = np.zeros((N, s))
        d_vb = np.zeros((N, s))
        for i, e in enumerate(self.elements):
            if not e.N_STATES:
                continue
            pair = self._pair_of[i]
            sl = self._state_slices[i]
            D, Dd = pair.kinematics(q, qdot, xb, vb)
            zz = z[:, sl].T
            rate[:, sl] = np.stack([np.broadcast_to(r, (N,)) for r in e.state_rates(ARRAY, e.values, D, Dd, zz)], 1)
            p = e.state_partials(e.values, D, Dd, zz)
            b = -pair.a  # dD/dq
            d_q[:, sl, :] += np.multiply.outer(p["D"], b)
            d_qdot[:, sl, :] += np.multiply.outer(p["Ddot"], b)
            d_xb[:, sl] += p["D"] * pair.ex
            d_vb[:, sl] += p["Ddot"] * pair.ex
            d_z[:, sl, sl] += p["z"]
        return RateSamples(rate, d_q, d_qdot, d_z, d_xb, d_vb)

    def element_kinematics(self, q, qdot, xb, vb) -> dict:
        """{element name: (D, dD/dt)} at the samples (m, m/s)."""
        out = {}
        for pair in self._pairs:  # one node of a pair is always a body: D, dD/dt are arrays (N,)
            D, Dd = pair.kinematics(q, qdot, xb, vb)
            for _, e, *_ in pair.items:
                out[e.name] = (D, Dd)
        return out

    def check_orbit(self, q, qdot, xb, vb) -> OrbitCheck:
        """Every element's verdict on the sampled orbit (``Element.orbit_verdict``): valid range, a
        disk on its seat or the stack lifting off (no convergence in H, time-domain fallback), node
        snaps, the tyre lifting off, travel into or past the end stops."""
        check = OrbitCheck()
        kin = self.element_kinematics(q, qdot, xb, vb)
        for e in self.elements:
            D, Dd = kin[e.name]
            verdict = e.orbit_verdict(np.asarray(D, dtype=float), np.asarray(Dd, dtype=float))
            check.warnings.extend(verdict.warnings)
            check.fallback = check.fallback or verdict.fallback
            check.converges_in_h = check.converges_in_h and verdict.converges_in_h
        return check

    # ---------------------------------------------------------------- checks and description
    def _probe(self):
        """Evaluate every element once (at rest, at the reference configuration): refuse (InputError
        naming the element and its type) any whose law has no array form, partials or internal-state
        rates."""
        one, zero = np.zeros((1, self.n_dof)), np.zeros(1)
        z = np.zeros((1, self.n_internal))
        for i, e in enumerate(self.elements):
            if e.TYPE == "disk_stack":  # its node solve along an orbit (orbit_force_and_stiffness)
                continue
            D, Dd = self._pair_of[i].kinematics(one, one, zero, zero)
            zz = z[:, self._state_slices[i]].T if e.N_STATES else None
            F_ref = zero if e.REFERENCE else None
            try:
                e.force(ARRAY, e.values, D, Dd, zz, F_ref)
                p = e.partials(e.values, D, Dd, zz, F_ref)
                missing = [k for k, needed in (("D", True), ("Ddot", True), ("F_ref", e.REFERENCE),
                                               ("z", bool(e.N_STATES))) if needed and k not in p]
                if missing:
                    raise NotImplementedError(f"its partials lack {missing}")
                if e.N_STATES:
                    e.state_rates(ARRAY, e.values, D, Dd, zz)
                    e.state_partials(e.values, D, Dd, zz)
            except NotImplementedError as exc:
                raise InputError(f"harmonic balance of {self.name!r}: element {e.name!r} of type {e.TYPE!r} has no "
                                 f"law on arrays with partials ({exc or 'not implemented'}); harmonic balance cannot "
                                 f"represent it (use the time domain)") from None

    def describe(self) -> dict:
        """The model as documents name it: name, source, bodies, excitation, elements (their
        ``qzs-model/1`` objects, file units), sensors."""
        m = self.model
        return {"name": m.name, "source": m.source, "schema": m.source_schema, "kind": type(self).__name__,
                "mass_kg": m.mass_kg, "bodies": [{"name": b.name, "mass_kg": b.mass_kg} for b in m.bodies],
                "excitation": m.excitation.node, "elements": [e.to_document() for e in m.elements],
                "signals": {"input": self.input_signal.name, "output": self.output_signal.name},
                "sensor_terms": self.sensor_terms()}

    def __repr__(self):
        return f"NetworkModel({self.model.summary()})"
