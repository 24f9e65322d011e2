"""The disk-stack isolator plant: a mass on coned disks in series, base-excited.

Equations (seed 000, Figs. 5-6, as corrected in ../shared/notes/seed-digest.md), x upward
from the unloaded configuration:

    m x'' = -m g + F_spring + F_ext,      F_spring = P_i(s_i) for every disk i,
    sum_i s_i = D = x_b - x,              (massless nodes: an algebraic constraint)

F_ext (input ``external_force``) is where damping systems, actuators or disturbances act.
The state is only the mass: [x (m), v (m/s)].  The node positions are not integrated
(the seed's 1e-6 kg "virtual mass" at the node made the problem stiff and unstable);
they are solved from force equality in the cache entry ``stack_solution``:

* Float, two disks: every root of the node cubic is found in closed form and the branch
  is followed by root counting (``DiskStack.two_disk_branch``): exact, no step-size
  heuristic.  More disks: Newton from the previous split, falling back to enumerating
  every configuration when it fails or jumps (``DiskStack.track_state``).
* AutoDiffXd: the split is solved in float, then one Newton step is taken in T,
      s_T = s - J^{-1} r_T(s; D_T),
  which gives exactly the implicit-function-theorem derivatives ds/dD (r is the force
  mismatch, J its Jacobian), so ``Linearize`` returns the true tangent stiffness.

Branch memory.  The cache value keeps the previous solution (all node roots and which
one the node is on) and starts the next solve from it; this is how the solve stays on its
branch from step to step.  A rejected integrator trial step also updates it; trial steps
are short against the distance between branches, so this only matters inside a fold,
where the node snaps anyway.  ``snap_times_s(context)`` lists the snap times.

Snap-through.  When the branch disappears at a fold the massless node jumps at once to
the nearest internally stable configuration (``DiskStack.track_state``): the stack
force is discontinuous there, the released strain energy is lost, and the
error-controlled integrator shortens its step across the jump.  It is not an error.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem_, ValueProducer
from pydrake.systems.scalar_conversion import TemplateSystem

from qzs_drake.params.loading import ParameterError, check_bounds
from qzs_drake.physics.disk_stack import DiskStack


class _StackMemo:
    """Cache value: the node solution, in float and in T, plus the branch memory."""

    __slots__ = ("s_float", "s", "force", "deflection", "deflection_rate", "snaps", "roots", "index")

    def __init__(self):
        self.s_float = None  # disk deflections, float (branch memory)
        self.s = None  # disk deflections, T
        self.force = 0.0  # N, T
        self.deflection = 0.0  # m, T
        self.deflection_rate = 0.0  # m/s, T
        self.snaps = []  # times (s) of snap-through events
        self.roots = None  # two disks: all node solutions at the last D (branch memory)
        self.index = None  # two disks: which of them the node is on


@TemplateSystem.define("DiskStackPlant_")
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
        """

        def _construct(self, stack, mass_kg, gravity_m_s2=9.81, converter=None):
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
            self._state_index = self.DeclareContinuousState(1, 1, 0)
            self._base_port = self.DeclareVectorInputPort("base_motion", 3)
            self._force_port = self.DeclareVectorInputPort("external_force", 1)
            self._solution = self.DeclareCacheEntry(
                "stack_solution",
                ValueProducer(allocate=lambda: AbstractValue.Make(_StackMemo()), calc=self._calc_solution),
                prerequisites_of_calc={self.xc_ticket(), self._base_port.ticket()})
            sol = {self._solution.ticket()}
            self.DeclareStateOutputPort("mass_state", self._state_index)
            self.DeclareVectorOutputPort(
                "mass_acceleration", 1, self._calc_acceleration,
                prerequisites_of_calc=sol | {self._force_port.ticket()})
            self.DeclareVectorOutputPort("stack_kinematics", 3, self._calc_kinematics, prerequisites_of_calc=sol)
            self.DeclareVectorOutputPort("stack_force", 1, self._calc_force, prerequisites_of_calc=sol)
            self.DeclareVectorOutputPort("node_positions", max(self._n - 1, 0), self._calc_nodes,
                                         prerequisites_of_calc=sol)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.stack, other.mass_kg, other.gravity_m_s2, converter=converter)

        # -------------------------------------------------------- node solve
        def _calc_solution(self, context, value):
            memo = value.get_mutable_value()
            xc = context.get_continuous_state_vector()
            x, v = xc.GetAtIndex(0), xc.GetAtIndex(1)
            base = self._base_port.Eval(context)
            D = base[0] - x
            memo.deflection = D
            memo.deflection_rate = base[1] - v
            D_f = D if T is float else D.value()
            if self._n == 2:
                # Exact branch tracking by root counting (DiskStack.two_disk_branch)
                memo.roots, memo.index, snapped = self.stack.two_disk_branch(D_f, memo.roots, memo.index)
                u = memo.roots[memo.index]
                s_f = [D_f - u, u]
            else:  # Newton from the previous split, enumeration at a fold
                state, snapped = self.stack.track_state(D_f, memo.s_float)
                s_f = list(state.disk_deflections_m)
            if snapped:
                memo.snaps.append(float(context.get_time()) if T is float else context.get_time().value())
            memo.s_float = s_f
            if T is float:
                memo.s = s_f
            else:
                memo.s = self._newton_step_in_T(s_f, D)
            memo.force = self._disks[-1].force_n(memo.s[-1])

        def _newton_step_in_T(self, s_f, D):
            """One Newton step in T from the float solution: implicit-function derivatives."""
            n = self._n
            if n == 1:
                return [D]
            disks = self._disks
            # Unknowns s_1..s_{N-1}; s_N = D - sum.  r_i = P_i(s_i) - P_N(s_N).
            s_last_T = D - sum(s_f[:-1])  # depends on D in T
            fN_T = disks[-1].force_n(s_last_T)
            r_T = [disks[i].force_n(s_f[i]) - fN_T for i in range(n - 1)]
            kN = disks[-1].stiffness_n_per_m(s_f[-1])
            J = np.diag([disks[i].stiffness_n_per_m(s_f[i]) for i in range(n - 1)]) + kN
            Jinv = np.linalg.inv(J)
            s_T = [s_f[i] - sum(Jinv[i, j] * r_T[j] for j in range(n - 1)) for i in range(n - 1)]
            s_T.append(D - sum(s_T))
            return s_T

        def _memo(self, context):
            return self._solution.Eval(context)

        # ------------------------------------------------------------ outputs
        def _calc_kinematics(self, context, output):
            memo = self._memo(context)
            output.SetFromVector(np.array([memo.deflection, memo.deflection_rate, memo.force]))

        def _calc_force(self, context, output):
            output.SetAtIndex(0, self._memo(context).force)

        def _calc_nodes(self, context, output):
            memo = self._memo(context)
            xb = self._base_port.Eval(context)[0]
            s = memo.s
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
        def snap_times_s(self, context):
            """Times (s) at which the node snapped to another branch in this context."""
            return list(self._solution.Eval(self.GetMyContextFromRoot(context)).snaps)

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
            """Put the mass at rest at its static equilibrium in ``root_context``; returns x (m)."""
            x, st = self.static_equilibrium(base_position_m, which=which)
            ctx = self.GetMyMutableContextFromRoot(root_context)
            ctx.SetContinuousState(np.array([x, 0.0]))
            # Seed the branch memory with the equilibrium split (the cache value is the
            # memo object itself), then invalidate so the next evaluation starts there.
            memo = self._solution.Eval(ctx)
            memo.s_float = list(st.disk_deflections_m)
            if self._n == 2:
                memo.roots = self.stack._two_disk_roots(st.total_deflection_m)
                memo.index = min(range(len(memo.roots)), key=lambda i: abs(memo.roots[i] - st.disk_deflections_m[1]))
            ctx.SetContinuousState(np.array([x, 0.0]))
            return x

    return Impl


DiskStackPlant = DiskStackPlant_[None]


def linear_natural_frequency_hz(stiffness_n_per_m: float, mass_kg: float) -> float:
    """f_n = sqrt(k/m) / (2 pi) (Hz); seed 000 Appendix G."""
    if stiffness_n_per_m <= 0:
        return 0.0
    return math.sqrt(stiffness_n_per_m / mass_kg) / (2.0 * math.pi)
