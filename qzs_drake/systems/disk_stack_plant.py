"""The disk-stack isolator plant: a mass on coned disks in series, base-excited.

Equations (seed 000, Figs. 5-6, as corrected in ../shared/notes/seed-digest.md), x upward
from the unloaded configuration:

    m x'' = -m g + F_spring + F_ext,      F_spring = P_i(s_i) for every disk i,
    sum_i s_i = D = x_b - x,              (massless nodes: an algebraic constraint)

F_ext (input ``external_force``) is where damping systems, actuators or disturbances act.
The state is only the mass: [x (m), v (m/s)].  The node positions are not integrated
(the seed's 1e-6 kg "virtual mass" at the node made the problem stiff and unstable);
they are solved from force equality in the cache entry ``stack_solution``, which is a
pure function of time, the continuous state, the branch state, the inputs and the
parameters (Drake's cache contract):

* Float, two disks: every node solution in closed form, end stops included
  (:class:`~qzs_drake.physics.two_disk_node.TwoDiskNode`), and the internally stable one
  nearest the branch state's split is taken.  More disks: Newton from the branch split,
  enumeration when it fails or jumps (``DiskStack.track_state``).
* AutoDiffXd: the split is solved in float, then one Newton step is taken in T,
      s_T = s - J^{-1} r_T(s; D_T),
  which gives exactly the implicit-function-theorem derivatives ds/dD (r is the force
  mismatch, J its Jacobian), so ``Linearize`` returns the true tangent stiffness.

Branch state.  A stack whose split is unique at every D (``DiskStack.has_unique_split``:
the seed stack, any pair with k_top + k_bottom > 0) needs no memory and has none.  Any
other stack keeps its branch in abstract state ``branch`` (the disk split of the last
accepted step and the snap times), as Drake's rimless wheel keeps its stance foot in
state: a per-step unrestricted update moves it to the solution at the start of each
step, so rejected trial steps never touch it.  A witness function is not enough here:
with the end stops and N disks the folds have no closed form, and the continuation is
what defines them.  ``set_static_equilibrium`` sets the branch state with the continuous
state.  ``Linearize`` refuses abstract state: linearise the frozen-branch variant,
``DiskStackPlant(stack, m, frozen_split=...)`` (``plant.frozen_at(split)``), whose branch
is a construction parameter; ``analyses.linearization`` does that.

Snap-through.  When the branch disappears at a fold the massless node jumps at once to
the nearest internally stable configuration: the stack force is discontinuous there,
the released strain energy is lost, and the error-controlled integrator shortens its step
across the jump.  It is not an error; the per-step update logs its time,
``snap_times_s(context)``.

End stops (issue 8 point 5).  The disks meet their seats past ``stop_deflection_m``
(a stiff C^1 contact, ``physics/coned_disk.py``), and the stack never pulls: for
D <= 0 the stack force is zero and the mass is in free flight
(``physics.disk_stack.stack_force_on_mass_n``); the nodes are then reported at the free
stack's positions.
"""

from __future__ import annotations

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem_, ValueProducer
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.params.loading import ParameterError, check_bounds
from qzs_drake.physics.disk_stack import DiskStack, stack_force_on_mass_n


class StackBranch:
    """Abstract-state value: the branch the node is on.  Immutable; replaced, never mutated.

    ``split``: disk deflections (m, top first) of the last accepted step, or None (no
    history: the least-energy configuration is taken); ``snap_times_s``: every snap so far.
    Two disks: ``roots`` (every node solution at that split's D) and ``index`` (the one the
    node is on), for exact branch following by root counting (``TwoDiskNode.follow``).
    """

    __slots__ = ("split", "snap_times_s", "roots", "index")

    def __init__(self, split=None, snap_times_s=(), roots=None, index=None):
        self.split = None if split is None else tuple(float(v) for v in split)
        self.snap_times_s = tuple(snap_times_s)
        self.roots = None if roots is None else tuple(roots)
        self.index = index

    @classmethod
    def at(cls, stack, split, snap_times_s=()):
        """The branch of ``split`` (disk deflections, m) of ``stack``."""
        if stack.node is None or split is None:
            return cls(split, snap_times_s)
        D, u = float(sum(split)), float(split[1])
        roots = stack.node.roots(D)
        index = min(range(len(roots)), key=lambda i: abs(roots[i] - u))
        return cls(split, snap_times_s, roots, index)

    def __repr__(self):
        return f"StackBranch(split={self.split}, snap_times_s={self.snap_times_s})"


class _Solution:
    """Cache value: the node solution at the context's time, state and inputs (no history)."""

    __slots__ = ("s_float", "s", "force", "deflection", "deflection_rate", "lifted_off", "snapped", "two")

    def __init__(self):
        self.s_float = None  # disk deflections, float
        self.s = None  # disk deflections, T
        self.force = 0.0  # N on the mass (>= 0), T
        self.deflection = 0.0  # m, T
        self.deflection_rate = 0.0  # m/s, T
        self.lifted_off = False
        self.snapped = False  # against the branch state: the node left its branch
        self.two = None  # two disks with a branch state: (roots, index) for the next StackBranch


def _value(x):
    return x.value() if hasattr(x, "value") else float(x)


@TemplateSystem.define("DiskStackPlant_", T_list=(float, AutoDiffXd))
def DiskStackPlant_(T):
    class Impl(LeafSystem_[T]):
        """Mass on a series disk stack.  See the module docstring for the equations.

        Ports:
          inputs  ``base_motion`` [x_b m, v_b m/s, a_b m/s^2], ``external_force`` [N, upward]
                  (unconnected = 0)
          outputs ``mass_state`` [x m, v m/s] (x from the unloaded position),
                  ``mass_acceleration`` [m/s^2] kinematic, gravity-free (what an
                  AC-coupled accelerometer reads),
                  ``stack_kinematics`` [D m, dD/dt m/s, F_spring N],
                  ``stack_force`` [N], ``node_positions`` [m] (N-1 nodes, top first).
        ``frozen_split``: disk deflections (m) that fix the branch (no branch state; for
        ``Linearize``).
        """

        def _construct(self, stack, mass_kg, gravity_m_s2=9.81, frozen_split=None, converter=None):
            LeafSystem_[T].__init__(self, converter)
            if not isinstance(stack, DiskStack):
                raise ParameterError(f"DiskStackPlant: stack must be a DiskStack, got {type(stack).__name__}")
            check_bounds(mass_kg, "mass_kg", low=0.0)
            check_bounds(gravity_m_s2, "gravity_m_s2", low=0.0, low_inclusive=True)
            self.stack = stack
            self.mass_kg = float(mass_kg)
            self.gravity_m_s2 = float(gravity_m_s2)
            self._n = len(stack)
            self._disks = stack.disks
            if frozen_split is not None:
                frozen_split = tuple(float(v) for v in frozen_split)
                if len(frozen_split) != self._n:
                    raise ParameterError(f"DiskStackPlant: frozen_split needs {self._n} disk deflections, "
                                         f"got {len(frozen_split)}")
            self.frozen_split = frozen_split
            self._frozen_branch = StackBranch.at(stack, frozen_split)
            self._state_index = self.DeclareContinuousState(1, 1, 0)
            self._base_port = self.DeclareVectorInputPort("base_motion", 3)
            self._force_port = self.DeclareVectorInputPort("external_force", 1)
            #: True when the plant keeps its branch in abstract state (stacks with branches)
            self.has_branch_state = frozen_split is None and not stack.has_unique_split
            self._fast_path = self._n == 2 and stack.has_unique_split
            prerequisites = {self.xc_ticket(), self._base_port.ticket()}
            if self.has_branch_state:
                self._branch_index = self.DeclareAbstractState(AbstractValue.Make(StackBranch()))
                prerequisites.add(self.abstract_state_ticket(self._branch_index))
                self.DeclarePerStepUnrestrictedUpdateEvent(self._update_branch)
            self._solution = self.DeclareCacheEntry(
                "stack_solution",
                ValueProducer(allocate=lambda: AbstractValue.Make(_Solution()), calc=self._calc_solution),
                prerequisites_of_calc=prerequisites)
            sol = {self._solution.ticket()}
            self.DeclareStateOutputPort("mass_state", self._state_index)
            self.DeclareVectorOutputPort(
                "mass_acceleration", 1, self._calc_acceleration,
                prerequisites_of_calc=sol | {self._force_port.ticket()})
            self.DeclareVectorOutputPort("stack_kinematics", 3, self._calc_kinematics, prerequisites_of_calc=sol)
            self.DeclareVectorOutputPort("stack_force", 1, self._calc_force, prerequisites_of_calc=sol)
            self.DeclareVectorOutputPort("node_positions", max(self._n - 1, 0), self._calc_nodes,
                                         prerequisites_of_calc=sol | {self._base_port.ticket()})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.stack, other.mass_kg, other.gravity_m_s2, other.frozen_split,
                            converter=converter)

        def frozen_at(self, split):
            """A float plant of the same stack and mass with its branch fixed at ``split``."""
            return DiskStackPlant_[float](self.stack, self.mass_kg, self.gravity_m_s2, frozen_split=split)

        # -------------------------------------------------------- node solve
        def _reference(self, context) -> StackBranch:
            if self.has_branch_state:
                return context.get_abstract_state(self._branch_index).get_value()
            return self._frozen_branch

        def _solve_float(self, D, branch: StackBranch):
            """(disk deflections, snapped, new branch) at compression D, following ``branch``."""
            if self._n == 1:
                return [D], False, None
            if self._n == 2:
                if branch.roots is None and self.stack.has_unique_split:
                    u = self.stack.node.select(D)  # the hot path: one closed-form cubic
                    return [D - u, u], False, None
                roots, index, snapped = self.stack.node.follow(D, branch.roots, branch.index)
                u = roots[index]
                return [D - u, u], snapped, (roots, index)
            state, snapped = self.stack.track_state(D, branch.split)
            return list(state.disk_deflections_m), snapped, None

        def _calc_solution(self, context, value):
            sol = value.get_mutable_value()
            xc = context.get_continuous_state_vector()
            x, v = xc.GetAtIndex(0), xc.GetAtIndex(1)
            base = self._base_port.Eval(context)
            D = base[0] - x
            sol.deflection = D
            sol.deflection_rate = base[1] - v
            D_f = _value(D)
            if D_f <= 0.0:  # the mass has left the stack: free flight, stack at its free height
                sol.lifted_off = True
                sol.snapped, sol.two = False, None
                sol.s_float = [0.0] * self._n
                zero = 0.0 if T is float else 0.0 * D + 0.0  # never -0.0
                sol.s = [zero] * self._n
                sol.force = zero
                return
            if self._fast_path:
                u = self.stack.node.contact_free_root(D_f)
                if u is not None and T is float:  # no contact: the plain cubic, no stop term
                    sol.s_float = sol.s = [D_f - u, u]
                    sol.snapped, sol.two = False, None
                    force = self._disks[1].force_n(u)
                    sol.lifted_off = force <= 0.0
                    sol.force = force if force > 0.0 else 0.0
                    return
            s_f, sol.snapped, sol.two = self._solve_float(D_f, self._reference(context))
            sol.s_float = s_f
            sol.s = s_f if T is float else self._newton_step_in_T(s_f, D)
            force = self._disks[-1].force_with_stop_n(sol.s[-1])
            sol.force = stack_force_on_mass_n(D, force)
            sol.lifted_off = _value(force) <= 0.0

        def _newton_step_in_T(self, s_f, D):
            """One Newton step in T from the float solution: implicit-function derivatives."""
            n = self._n
            if n == 1:
                return [D]
            if n == 2:
                u = self.stack.node.newton_step(D, s_f[1])
                return [D - u, u]
            disks = self._disks
            # Unknowns s_1..s_{N-1}; s_N = D - sum.  r_i = P_i(s_i) - P_N(s_N).
            s_last_T = D - sum(s_f[:-1])  # depends on D in T
            fN_T = disks[-1].force_with_stop_n(s_last_T)
            r_T = [disks[i].force_with_stop_n(s_f[i]) - fN_T for i in range(n - 1)]
            kN = disks[-1].stiffness_with_stop_n_per_m(s_f[-1])
            J = np.diag([disks[i].stiffness_with_stop_n_per_m(s_f[i]) for i in range(n - 1)]) + kN
            Jinv = np.linalg.inv(J)
            s_T = [s_f[i] - sum(Jinv[i, j] * r_T[j] for j in range(n - 1)) for i in range(n - 1)]
            s_T.append(D - sum(s_T))
            return s_T

        def _update_branch(self, context, state):
            """Per-step unrestricted update: the branch follows the accepted solution."""
            old = context.get_abstract_state(self._branch_index).get_value()
            sol = self._solution.Eval(context)
            snaps = old.snap_times_s
            if sol.lifted_off:  # the free stack: no branch history survives the flight
                new = StackBranch(None, snaps)
            else:  # the cache solved at this state from this branch: reuse it
                if sol.snapped and old.split is not None:
                    snaps = snaps + (_value(context.get_time()),)
                new = StackBranch(sol.s_float, snaps, *(sol.two or (None, None)))
            state.get_mutable_abstract_state(self._branch_index).set_value(new)

        def _memo(self, context):
            return self._solution.Eval(context)

        # ------------------------------------------------------------ outputs
        def _calc_kinematics(self, context, output):
            sol = self._memo(context)
            output.SetFromVector(np.array([sol.deflection, sol.deflection_rate, sol.force]))

        def _calc_force(self, context, output):
            output.SetAtIndex(0, self._memo(context).force)

        def _calc_nodes(self, context, output):
            sol = self._memo(context)
            xb = self._base_port.Eval(context)[0]
            s = sol.s
            for j in range(1, self._n):
                output.SetAtIndex(j - 1, xb - sum(s[j:]))

        def _external_force(self, context):
            if self._force_port.HasValue(context):
                return self._force_port.Eval(context)[0]
            return 0.0

        def _acceleration(self, context):
            force = self._memo(context).force + self._external_force(context)
            return force / self.mass_kg - self.gravity_m_s2

        def _calc_acceleration(self, context, output):
            output.SetAtIndex(0, self._acceleration(context))

        def DoCalcTimeDerivatives(self, context, derivatives):
            v = context.get_continuous_state_vector().GetAtIndex(1)
            vec = derivatives.get_mutable_vector()
            vec.SetAtIndex(0, v)
            vec.SetAtIndex(1, self._acceleration(context))

        # ------------------------------------------------------- utilities
        def branch(self, context) -> StackBranch | None:
            """The branch state in ``context`` (root or own), or None for a stack without one."""
            if not self.has_branch_state:
                return None
            ctx = self.GetMyContextFromRoot(context)
            return ctx.get_abstract_state(self._branch_index).get_value()

        def snap_times_s(self, context):
            """Times (s) of the accepted steps at which the node had snapped to another branch.

            From the branch state, so only accepted steps count.  Stacks with a unique split
            never snap: an empty list.
            """
            branch = self.branch(context)
            return [] if branch is None else list(branch.snap_times_s)

        def static_equilibrium(self, base_position_m=0.0, extra_force_n=0.0, which="lowest"):
            """The mass position (m) and StackState at static equilibrium under gravity.

            ``which``: "lowest" (smallest deflection: the state a slowly loaded stack
            reaches first), "highest", or an index into the list of stable equilibria.
            Raises NoEquilibriumError (a ParameterError) naming the load and the stack's
            capacity when the stack cannot carry the mass.
            """
            load = self.mass_kg * self.gravity_m_s2 - extra_force_n
            stable = self.stack.stable_equilibria_for_load(load)
            if which == "lowest":
                st = stable[0]
            elif which == "highest":
                st = stable[-1]
            else:
                st = stable[int(which)]
            return base_position_m - st.total_deflection_m, st

        def set_static_equilibrium(self, root_context, base_position_m=0.0, which="lowest"):
            """Put the mass at rest at its static equilibrium in ``root_context``; returns x (m).

            Sets the continuous state and, for a stack with branches, the branch state to
            the equilibrium's split (and clears the snap log).
            """
            x, st = self.static_equilibrium(base_position_m, which=which)
            ctx = self.GetMyMutableContextFromRoot(root_context)
            ctx.SetContinuousState(np.array([x, 0.0]))
            if self.has_branch_state:
                ctx.SetAbstractState(self._branch_index, StackBranch.at(self.stack, st.disk_deflections_m))
            return x

    return Impl


DiskStackPlant = DiskStackPlant_[None]
