"""One force system for any list of elements: the forces of a rig's network on its bodies.

``ElementForces(model)`` evaluates every element of a
:class:`~qzs_drake.params.model.RigModel` (:mod:`qzs_drake.elements`) from the bodies' state
and the excitation's motion, and sums them on the bodies.  Each element's parameters are
Drake numeric parameters in the Context (one vector, the elements' in model order; default:
the model's values), so one built diagram serves many parameter sets
(:meth:`set_element_values`).

Ports:
  inputs  ``body_state`` [q (n, m), v (n, m/s)] (``BodyPlant``'s output);
          ``excitation`` [x_e m, v_e m/s (, a_e m/s^2)] (a base or road source; sizes 2 or 3)
  outputs ``generalized_forces`` (n, N, upward on each body, gravity excluded);
          ``element_forces`` (one per element, N, compression positive);
          ``element_deflections`` (m) and ``element_rates`` (m/s), one per element;
          ``<stack>_disk_deflections`` (m, top first) for each disk stack.

States.  Elements with internal states (Bouc-Wen's z) have them as continuous states of
this system (``z`` in element order), z' from their own laws.  A disk stack with branches
keeps its branch in abstract state (per-step unrestricted update, as Drake's rimless wheel
keeps its stance foot); ``Linearize`` refuses abstract state: build with
``frozen_splits={stack: split}`` (the stack's branch fixed).

The laws are the elements' own, evaluated with the scalar type's math
(``qzs_drake.elements.base.FLOAT`` / ``AUTODIFF``): a TemplateSystem with
``T_list=(float, AutoDiffXd)``, so diagrams linearise.  Float speed: one Python call per
derivative evaluation for all elements together (the plant's is the other).
"""

from __future__ import annotations

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector_, LeafSystem_, NumericParameterIndex
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.checks import ParameterError
from qzs_drake.elements.base import NODE_GROUND, ops_for, value_of


class _Layout:
    """Where every element reads its nodes, its parameters and its internal states (float data)."""

    def __init__(self, model, frozen_splits=None):
        frozen_splits = dict(frozen_splits or {})
        unknown = sorted(set(frozen_splits) - {e.name for e in model.elements_of_type("disk_stack")})
        if unknown:
            raise ParameterError(f"ElementForces: frozen_splits names no disk stack of {model.name!r}: {unknown}")
        self.model = model
        n = model.n_bodies
        self.n = n
        index = {name: i for i, name in enumerate(model.body_names)}
        index[model.excitation.node] = n
        index[NODE_GROUND] = n + 1
        elements = []
        for e in model.elements:
            if e.TYPE == "disk_stack" and e.name in frozen_splits:
                e = e.frozen_at(frozen_splits[e.name])
            elements.append(e)
        self.elements = tuple(elements)
        self.nodes = tuple((index[e.between[0]], index[e.between[1]]) for e in elements)
        starts = np.cumsum([0] + [len(e.values) for e in elements])
        self.slices = tuple((int(a), int(b)) for a, b in zip(starts[:-1], starts[1:]))
        self.defaults = tuple(v for e in elements for v in e.values)
        zs = np.cumsum([0] + [e.N_STATES for e in elements])
        self.state_slices = tuple((int(a), int(b)) for a, b in zip(zs[:-1], zs[1:]))
        self.n_states = int(zs[-1])
        names = [e.name for e in elements]
        self.reference = tuple(names.index(e.options["spring"]) if e.REFERENCE else -1 for e in elements)
        # references read a force computed before them
        self.order = tuple(sorted(range(len(elements)), key=lambda i: self.reference[i] >= 0))
        self.branching = tuple(i for i, e in enumerate(elements) if e.has_branch_state)
        self.stacks = tuple(i for i, e in enumerate(elements) if e.TYPE == "disk_stack")


@TemplateSystem.define("ElementForces_", T_list=(float, AutoDiffXd))
def ElementForces_(T):
    class Impl(LeafSystem_[T]):
        """The forces of a rig's elements on its bodies (see the module docstring)."""

        def _construct(self, model, frozen_splits=None, excitation_size=3, converter=None):
            LeafSystem_[T].__init__(self, converter)
            if excitation_size not in (2, 3):
                raise ParameterError(f"ElementForces: excitation_size must be 2 or 3, got {excitation_size!r}")
            self.model = model
            self.frozen_splits = dict(frozen_splits or {})
            self.excitation_size = excitation_size
            lay = self._layout = _Layout(model, frozen_splits)
            self.elements = lay.elements
            self._ops = ops_for(T)
            n = lay.n
            self._state_port = self.DeclareVectorInputPort("body_state", 2 * n)
            self._excitation_port = self.DeclareVectorInputPort("excitation", excitation_size)
            self._param_index = self.DeclareNumericParameter(BasicVector_[T](as_scalar_array(T, lay.defaults)))
            deps = {self._state_port.ticket(), self._excitation_port.ticket(),
                    self.numeric_parameter_ticket(NumericParameterIndex(self._param_index))}
            if lay.n_states:
                self._z_index = self.DeclareContinuousState(lay.n_states)
                deps.add(self.xc_ticket())
            self._branch_indices = {}
            for i in lay.branching:
                e = lay.elements[i]
                self._branch_indices[i] = self.DeclareAbstractState(AbstractValue.Make(e.initial_branch()))
                deps.add(self.abstract_state_ticket(self._branch_indices[i]))
            if self._branch_indices:
                self.DeclarePerStepUnrestrictedUpdateEvent(self._update_branches)
            self._deps = deps
            self.DeclareVectorOutputPort("generalized_forces", n, self._calc_generalized, prerequisites_of_calc=deps)
            m = len(lay.elements)
            self.DeclareVectorOutputPort("element_forces", m, self._calc_element_forces, prerequisites_of_calc=deps)
            self.DeclareVectorOutputPort("element_deflections", m, self._calc_deflections, prerequisites_of_calc=deps)
            self.DeclareVectorOutputPort("element_rates", m, self._calc_rates, prerequisites_of_calc=deps)
            for i in lay.stacks:
                e = lay.elements[i]
                self.DeclareVectorOutputPort(f"{e.name}_disk_deflections", e.n_disks,
                                             lambda context, output, i=i: self._calc_disks(context, output, i),
                                             prerequisites_of_calc=deps)
            self._stack_memo = {}
            # the evaluation order and every index an element reads, unpacked once
            self._plan = tuple((i, lay.elements[i], *lay.nodes[i], *lay.slices[i], *lay.state_slices[i],
                                lay.reference[i], lay.elements[i].TYPE == "disk_stack") for i in lay.order)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.model, other.frozen_splits, other.excitation_size, converter=converter)

        # ---------------------------------------------------------- parameters
        def element_slice(self, name: str):
            for i, e in enumerate(self.elements):
                if e.name == name:
                    return self._layout.slices[i]
            raise ParameterError(f"ElementForces: no element {name!r}; elements are {[e.name for e in self.elements]}")

        def set_element_values(self, context, name: str, values) -> None:
            """Put element ``name``'s parameter ``values`` (SI, its order; checked by its class) in
            this system's own ``context``."""
            a, b = self.element_slice(name)
            element = next(e for e in self.elements if e.name == name)
            element.with_vector(values)  # bounds, as the element's constructor
            vec = context.get_mutable_numeric_parameter(self._param_index)
            full = [value_of(v) for v in vector_values(vec, T)]
            full[a:b] = [float(v) for v in values]
            vec.SetFromVector(as_scalar_array(T, full))

        def set_parameter_vector(self, context, values) -> None:
            """Every element's parameters at once (SI, model order), unchecked (a refit's inner loop)."""
            values = np.asarray(values, dtype=float)
            if values.shape != (len(self._layout.defaults),):
                raise ParameterError(f"ElementForces.set_parameter_vector: needs {len(self._layout.defaults)} values")
            context.get_mutable_numeric_parameter(self._param_index).SetFromVector(as_scalar_array(T, values))

        def element_values_in(self, context, name: str) -> tuple:
            a, b = self.element_slice(name)
            vec = vector_values(context.get_numeric_parameter(self._param_index), T)
            return tuple(value_of(v) for v in vec[a:b])

        @property
        def parameter_defaults(self) -> tuple:
            return self._layout.defaults

        # ---------------------------------------------------------- the network
        def _kinematics(self, context):
            """Node positions and velocities: bodies, then the excitation node, then ground.
            (EvalBasicVector / GetAtIndex: no numpy copies, 3-5 us each, on the float path.)"""
            n = self._layout.n
            x = self._state_port.EvalBasicVector(context)
            e = self._excitation_port.EvalBasicVector(context)
            zero = 0.0 if T is float else 0.0 * x.GetAtIndex(0)
            if n == 1:
                return [x.GetAtIndex(0), e.GetAtIndex(0), zero], [x.GetAtIndex(1), e.GetAtIndex(1), zero]
            pos = [x.GetAtIndex(i) for i in range(n)]
            pos.append(e.GetAtIndex(0))
            pos.append(zero)
            vel = [x.GetAtIndex(n + i) for i in range(n)]
            vel.append(e.GetAtIndex(1))
            vel.append(zero)
            return pos, vel

        def _evaluate(self, context, want_solutions=False):
            """(D, Ddot, F per element[, disk-stack solutions by element index])."""
            lay = self._layout
            ops = self._ops
            pos, vel = self._kinematics(context)
            p_all = vector_values(context.get_numeric_parameter(self._param_index), T)
            p_all = p_all.tolist() if T is float else list(p_all)  # a view for float: one copy to a list
            z_all = None
            if lay.n_states:
                z_vec = context.get_continuous_state_vector().CopyToVector()
                z_all = z_vec.tolist() if T is float else list(z_vec)
            m = len(lay.elements)
            D, Dd, F = [None] * m, [None] * m, [None] * m
            solutions = {}
            for i, e, top, bottom, a, b, za, zb, ref, is_stack in self._plan:
                d = pos[bottom] - pos[top]
                dd = vel[bottom] - vel[top]
                D[i], Dd[i] = d, dd
                if is_stack:
                    branch = None
                    if i in self._branch_indices:
                        branch = context.get_abstract_state(self._branch_indices[i]).get_value()
                    sol = e.solve(T, d, branch, self._stack(e, i, p_all[a:b]))
                    solutions[i] = sol
                    F[i] = sol.force
                else:
                    F[i] = e.force(ops, p_all[a:b], d, dd, z_all[za:zb] if zb > za else None,
                                   F[ref] if ref >= 0 else None)
            return (D, Dd, F, solutions) if want_solutions else (D, Dd, F)

        def _stack(self, element, i, p):
            """The stack of the context's parameters (a pure function of them, memoised)."""
            if T is not float:
                p = [value_of(v) for v in p]
            last = self._stack_memo.get(i)
            if last is not None and last[0] == p:
                return last[1]
            stack = element.stack_for(tuple(p))
            self._stack_memo[i] = (p, stack)
            return stack

        def _calc_generalized(self, context, output):
            lay = self._layout
            _, _, F = self._evaluate(context)
            n = lay.n
            out = [0.0] * n
            for (top, bottom), f in zip(lay.nodes, F):
                if top < n:
                    out[top] = out[top] + f
                if bottom < n:
                    out[bottom] = out[bottom] - f
            for i in range(n):
                output.SetAtIndex(i, out[i])

        def _calc_element_forces(self, context, output):
            output.SetFromVector(np.array(self._evaluate(context)[2], dtype=float if T is float else object))

        def _calc_deflections(self, context, output):
            output.SetFromVector(np.array(self._evaluate(context)[0], dtype=float if T is float else object))

        def _calc_rates(self, context, output):
            output.SetFromVector(np.array(self._evaluate(context)[1], dtype=float if T is float else object))

        def _calc_disks(self, context, output, i):
            sol = self._evaluate(context, want_solutions=True)[3][i]
            output.SetFromVector(np.array(sol.s, dtype=float if T is float else object))

        def DoCalcTimeDerivatives(self, context, derivatives):
            lay = self._layout
            if not lay.n_states:
                return
            D, Dd, _ = self._evaluate(context)
            p_all = vector_values(context.get_numeric_parameter(self._param_index), T)
            z_vec = context.get_continuous_state_vector().CopyToVector()
            rates = []
            for i, e in enumerate(lay.elements):
                if e.N_STATES:
                    a, b = lay.slices[i]
                    za, zb = lay.state_slices[i]
                    rates.extend(e.state_rates(self._ops, list(p_all[a:b]), D[i], Dd[i], list(z_vec[za:zb])))
            derivatives.get_mutable_vector().SetFromVector(np.array(rates, dtype=float if T is float else object))

        def _update_branches(self, context, state):
            """Per-step unrestricted update: each branching stack follows its accepted solution."""
            _, _, _, solutions = self._evaluate(context, want_solutions=True)
            t = value_of(context.get_time())
            for i, index in self._branch_indices.items():
                old = context.get_abstract_state(index).get_value()
                new = self._layout.elements[i].next_branch(old, solutions[i], t)
                state.get_mutable_abstract_state(index).set_value(new)

        # ---------------------------------------------------------- utilities
        def set_branches(self, context, splits: dict) -> None:
            """Put each branching stack's branch at its split (disk deflections, m) in this system's
            own ``context`` (clears the snap logs)."""
            for i, index in self._branch_indices.items():
                e = self._layout.elements[i]
                split = splits.get(e.name)
                context.SetAbstractState(index, e.initial_branch(split))

        def branch(self, context, name: str):
            """The branch state of stack ``name`` in this system's own ``context`` (None: it has none)."""
            for i, index in self._branch_indices.items():
                if self._layout.elements[i].name == name:
                    return context.get_abstract_state(index).get_value()
            return None

        def snap_times_s(self, context) -> list:
            """Times (s) of accepted steps at which a stack's node snapped, every stack, sorted."""
            out = []
            for index in self._branch_indices.values():
                out.extend(context.get_abstract_state(index).get_value().snap_times_s)
            return sorted(out)

        @property
        def has_branch_state(self) -> bool:
            return bool(self._branch_indices)

        @property
        def n_internal_states(self) -> int:
            return self._layout.n_states

        def set_internal_states(self, context, states: dict) -> None:
            """Put internal states (by element name, tuples) in this system's own ``context``."""
            lay = self._layout
            if not lay.n_states:
                return
            z = np.zeros(lay.n_states)
            for i, e in enumerate(lay.elements):
                if e.N_STATES:
                    a, b = lay.state_slices[i]
                    z[a:b] = states.get(e.name, (0.0,) * e.N_STATES)
            context.SetContinuousState(z)

    return Impl


ElementForces = ElementForces_[None]


def vector_values(vector, T):
    """A BasicVector's values: a view for float (no copy), a copy for AutoDiffXd (drake 1.51.1 cannot
    reference object arrays)."""
    return vector.get_value() if T is float else vector.CopyToVector()


def as_scalar_array(T, values) -> np.ndarray:
    """Float values as a vector of T (constants for AutoDiffXd)."""
    if T is float:
        return np.array(values, dtype=float)
    return np.array([T(float(v)) for v in values], dtype=object)
