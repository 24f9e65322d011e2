"""The static equilibrium of a rig under gravity, from its description alone.

Every body at rest, the excitation node at ``excitation_position_m``: the elastic elements
(springs, contacts) carry the weights (``Element.rest_force``); dampers carry nothing at
rest; friction's and hysteresis's static forces are indeterminate and are taken relaxed
(friction 0, Bouc-Wen's z = 0), as a rig loaded slowly and shaken settles with them
unstressed.

1. **Statically determinate supports** (a chain or tree: each body rests on one group of
   elements joining it to one node below, as seed 000's mass on its stack, a quarter car's
   chassis on its strut and its wheel on the tyre, a two-mass isolator's frame on its
   mount): each group's load is the weight above it, and its compression follows from the
   group's own law -- an element's exact solver when it carries the load alone
   (``DiskStack.stable_equilibria_for_load``, the oblique-spring mechanism's quasi-static
   loading from full extension), else the stable roots of the group's quasi-static force
   on a scan.  ``which`` picks among several stable compressions ("lowest": the one a
   slowly loaded rig reaches first; "highest"; or an index).
2. **Otherwise** Newton on every body's force balance, the weights ramped up from zero
   (quasi-static loading from the reference configuration).

A Newton result is checked: every body's net force below 1e-6 of the largest weight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from qzs_drake.checks import ParameterError
from qzs_drake.elements.base import NODE_GROUND
from qzs_drake.physics.disk_stack import NoEquilibriumError

ELASTIC_ROLES = ("spring", "contact", "hysteresis")


@dataclass(frozen=True)
class StaticState:
    """A static equilibrium: ``positions_m`` (one per body, model order), each element's
    compression ``deflections_m`` and force ``forces_n`` (by element name), the internal states
    ``internal_states`` (by element name, tuples) and the disk stacks' ``splits`` (disk
    deflections, m, by element name)."""

    positions_m: np.ndarray
    excitation_position_m: float
    deflections_m: dict = field(default_factory=dict)
    forces_n: dict = field(default_factory=dict)
    internal_states: dict = field(default_factory=dict)
    splits: dict = field(default_factory=dict)

    def position_of(self, model, body: str) -> float:
        return float(self.positions_m[model.body_index(body)])

    @property
    def internal_state_vector(self) -> np.ndarray:
        return np.array([v for z in self.internal_states.values() for v in z], dtype=float)


def node_position(model, positions, node: str, excitation_position_m: float) -> float:
    if node == NODE_GROUND:
        return 0.0
    if node == model.excitation.node:
        return excitation_position_m
    return float(positions[model.body_index(node)])


def element_deflection(model, element, positions, excitation_position_m: float) -> float:
    """D = x_bottom - x_top of ``element`` at these body positions (its offset is in its law)."""
    top, bottom = element.between
    return (node_position(model, positions, bottom, excitation_position_m)
            - node_position(model, positions, top, excitation_position_m))


def _elastic(model):
    return [e for e in model.elements if e.ROLE in ELASTIC_ROLES]


def _supports(model):
    """{body: [(node below, [elements])]} of the elastic groups with the body on top."""
    out = {b: {} for b in model.body_names}
    for e in _elastic(model):
        top, bottom = e.between
        if model.is_body(top):
            out[top].setdefault(bottom, []).append(e)
    return out


def _determinate_order(model):
    """Bodies from the top of the tree down, each with its single support group, or None when
    the structure is not a determinate tree (a body with no support below, two supports, a
    spring pulling it from above, a loop)."""
    supports = _supports(model)
    for e in _elastic(model):
        top, bottom = e.between
        if model.is_body(bottom) and not model.is_body(top):
            return None  # a body hung from a fixed node above it
    below = {}
    for b, groups in supports.items():
        if len(groups) != 1:
            return None
        (node, elements), = groups.items()
        below[b] = (node, elements)
    # the load on a body's support: its weight plus the loads of the bodies resting on it
    order = []
    visiting = set()

    def depth(b):
        if b in visiting:
            raise ValueError("loop")
        visiting.add(b)
        node = below[b][0]
        d = 0 if not model.is_body(node) else depth(node) + 1
        visiting.discard(b)
        return d

    try:
        depths = {b: depth(b) for b in model.body_names}
    except ValueError:
        return None
    order = sorted(model.body_names, key=lambda b: -depths[b])  # highest in the tree first
    return order, below


def _pick(deflections, which, where):
    if not deflections:
        raise NoEquilibriumError(f"{where}: no stable static equilibrium")
    if which == "lowest":
        return deflections[0], 0
    if which == "highest":
        return deflections[-1], len(deflections) - 1
    i = int(which)
    if not -len(deflections) <= i < len(deflections):
        raise ParameterError(f"equilibrium {which!r}: {where} has {len(deflections)} stable equilibri"
                             f"{'um' if len(deflections) == 1 else 'a'} (index 0..{len(deflections) - 1}, or lowest / "
                             f"highest)")
    return deflections[i], i


def group_static_deflections(elements, load_n: float, where: str) -> list:
    """Every stable compression (m, ascending) of the parallel elastic ``elements`` under ``load_n``."""
    if len(elements) == 1:
        exact = elements[0].static_deflections(load_n)
        if exact is not None:
            return list(exact)
    return _scan_roots(elements, load_n, where)


def _scale_m(elements, load_n) -> float:
    """A length that brackets the group's operating range."""
    lengths = []
    for e in elements:
        p = e.p
        if e.TYPE == "disk_stack":
            lengths.append(3.0 * sum(d.cone_height_m for d in e.stack.disks))
        elif "stiffness_n_per_m" in p and p["stiffness_n_per_m"] > 0:
            lengths.append(4.0 * abs(load_n) / p["stiffness_n_per_m"] + 1e-3)
        elif "stroke_limit_m" in p:
            lengths.append(2.0 * p["stroke_limit_m"] / p.get("motion_ratio", 1.0))
        elif "yield_displacement_m" in p:
            lengths.append(20.0 * p["yield_displacement_m"])
    offsets = [abs(e.p.get("preload_compression_m", 0.0)) for e in elements]
    return max(lengths + [1e-3]) + max(offsets + [0.0])


def _upper_bound_m(elements) -> float:
    """The largest compression the group's laws hold at: a stack of more than two disks has no
    configuration past every disk inverted onto its seat (2 sum h0; ``DiskStack.enumerate_states``)."""
    top = math.inf
    for e in elements:
        if e.TYPE == "disk_stack" and e.n_disks > 2:
            top = min(top, 2.0 * sum(d.cone_height_m for d in e.stack.disks) * (1.0 - 1e-9))
    return top


def _group_force(elements, D):
    return sum(e.rest_force(D) for e in elements)


def _scan_roots(elements, load_n, where, points: int = 4001):
    """Stable roots of sum F_rest(D) = load (positive slope crossings on a scan), each refined by
    Brent's method (scipy.optimize.brentq) to 1e-15 m."""
    L = _scale_m(elements, load_n)
    top = _upper_bound_m(elements)

    def residual(x):
        return float(_group_force(elements, np.array([x]))[0]) - load_n

    for _ in range(6):
        D = np.linspace(-L, min(L, top), points)
        r = _group_force(elements, D) - load_n
        cross = np.flatnonzero((r[:-1] < 0.0) & (r[1:] >= 0.0))
        if cross.size:
            return [D[i + 1] if r[i + 1] == 0.0 else brentq(residual, D[i], D[i + 1], xtol=1e-15, rtol=1e-15)
                    for i in cross]
        if L >= top:
            break
        L *= 4.0
    names = ", ".join(e.name for e in elements)
    raise NoEquilibriumError(f"{where}: {names} cannot carry {load_n:.6g} N (no equilibrium within "
                             f"+/-{min(L, top) * 1e3:.4g} mm)")


def static_equilibrium(model, excitation_position_m: float = 0.0, which="lowest") -> StaticState:
    """The static equilibrium of ``model`` (a :class:`~qzs_drake.params.model.RigModel`).

    Parameters
    ----------
    model : RigModel
    excitation_position_m : float
        Where the excitation node sits (m).
    which : "lowest", "highest" or int
        Among several stable compressions of a support (snap-through stacks).

    Returns
    -------
    StaticState

    Raises
    ------
    NoEquilibriumError (``qzs_drake.physics.disk_stack``; a ParameterError)
        A support that cannot carry its load, naming the elements and the load (an oblique-spring
        mechanism's own NoEquilibriumError, also a ParameterError, for a load past its stroke).
    """
    g = model.gravity_m_s2
    positions = np.zeros(model.n_bodies)
    determinate = _determinate_order(model)
    loads = {}  # element name -> the load of its group (determinate supports)
    if determinate is not None:
        order, below = determinate
        load = {b: model.bodies[model.body_index(b)].mass_kg * g for b in model.body_names}
        for b in order:  # top of the tree first: pass each load down
            node = below[b][0]
            if model.is_body(node):
                load[node] += load[b]
        for b in reversed(order):  # bottom first: positions from the fixed nodes up
            node, elements = below[b]
            where = f"model {model.name!r}: the support of {b!r} ({', '.join(e.name for e in elements)})"
            D, _ = _pick(group_static_deflections(elements, load[b], where), which, where)
            positions[model.body_index(b)] = node_position(model, positions, node, excitation_position_m) - D
            loads.update({e.name: load[b] for e in elements if len(elements) == 1})
    else:
        # from the reference configuration moved with the excitation node (at 0: unchanged)
        positions = _newton(model, positions + float(excitation_position_m), excitation_position_m)
        _check_balance(model, positions, excitation_position_m)
    deflections, forces, internal, splits = {}, {}, {}, {}
    for e in model.elements:
        D = element_deflection(model, e, positions, excitation_position_m)
        deflections[e.name] = D
        forces[e.name] = float(e.rest_force(np.array([D]))[0])
        if e.N_STATES:
            internal[e.name] = tuple(e.initial_states(D))
        if e.TYPE == "disk_stack":
            splits[e.name] = _stack_split(e, D, loads.get(e.name, forces[e.name]))
    return StaticState(positions, float(excitation_position_m), deflections, forces, internal, splits)


def _stack_split(element, D, F):
    """The disk deflections of the stack's stable configuration at compression D."""
    if D <= 0.0:
        return tuple([0.0] * element.n_disks)
    try:
        states = element.static_states(F) if F > 0.0 else []
    except NoEquilibriumError:
        states = []
    for st in states:
        if abs(st.total_deflection_m - D) <= 1e-9 * max(1.0, abs(D)) + 1e-12:
            return tuple(st.disk_deflections_m)
    st, _ = element.stack.track_state(float(D), None)
    return tuple(st.disk_deflections_m)


def net_forces(model, positions, excitation_position_m: float):
    """(net static force on every body (N, upward), its Jacobian (N/m)) at ``positions``."""
    n = model.n_bodies
    F = -np.array(model.masses_kg) * model.gravity_m_s2
    K = np.zeros((n, n))
    forces = {}
    for e in model.elements:
        if e.ROLE not in ELASTIC_ROLES:
            continue
        D = element_deflection(model, e, positions, excitation_position_m)
        h = 1e-9 * max(1.0, abs(D))
        f = float(e.rest_force(np.array([D]))[0])
        k = float((e.rest_force(np.array([D + h]))[0] - e.rest_force(np.array([D - h]))[0]) / (2 * h))
        forces[e.name] = f
        top, bottom = e.between
        for node, sign in ((top, 1.0), (bottom, -1.0)):
            if model.is_body(node):
                i = model.body_index(node)
                F[i] += sign * f
                # dD/dx_top = -1, dD/dx_bottom = +1
                for other, s2 in ((top, -1.0), (bottom, 1.0)):
                    if model.is_body(other):
                        K[i, model.body_index(other)] += sign * k * s2
    return F, K


def _newton(model, start, excitation_position_m, ramp_steps: int = 20):
    """Quasi-static loading: the weights ramped from 0 in ``ramp_steps``, Newton at each."""
    x = np.array(start, dtype=float)
    weights = np.array(model.masses_kg) * model.gravity_m_s2
    for step in range(1, ramp_steps + 1):
        share = step / ramp_steps
        for _ in range(50):
            F, K = net_forces(model, x, excitation_position_m)
            F = F + weights * (1.0 - share)
            if np.max(np.abs(F)) <= 1e-10 * max(1.0, float(weights.max())):
                break
            try:
                dx = np.linalg.solve(K, -F)
            except np.linalg.LinAlgError:
                raise NoEquilibriumError(f"model {model.name!r}: singular stiffness during quasi-static loading at "
                                         f"{share * 100:.0f} % of the weights") from None
            x = x + dx
        else:
            raise NoEquilibriumError(f"model {model.name!r}: no static equilibrium found at {share * 100:.0f} % of "
                                     f"the weights (Newton did not converge)")
    return x


def _check_balance(model, positions, excitation_position_m):
    """Refuse positions at which a body's static forces do not balance (1e-6 of the weights)."""
    F, _ = net_forces(model, positions, excitation_position_m)
    scale = max(1.0, float(np.max(np.array(model.masses_kg) * model.gravity_m_s2)))
    if np.max(np.abs(F)) > 1e-6 * scale:
        worst = int(np.argmax(np.abs(F)))
        raise NoEquilibriumError(f"model {model.name!r}: static equilibrium not found: body "
                                 f"{model.body_names[worst]!r} has a net force of {F[worst]:.4g} N")


def element_forces_at(model, positions, excitation_position_m=0.0) -> dict:
    """Each element's quasi-static force (N) at the given body positions."""
    out = {}
    for e in model.elements:
        D = element_deflection(model, e, positions, excitation_position_m)
        out[e.name] = float(e.rest_force(np.array([D]))[0])
    return out

