"""Issue 11 point 7: the disk stack's force is a pure function of time, state, inputs and
parameters.  The branch lives in abstract state of ``ElementForces`` (per-step update);
evaluation history, rejected trial steps and caching itself change nothing."""

import numpy as np
import pytest
from pydrake.systems.primitives import Linearize

from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.elements.disk_stack import StackBranch
from qzs_drake.params.model_file import load_model
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack
from qzs_drake.systems.base_excitation import SineBaseExcitation
from qzs_drake.systems.element_forces import ElementForces

from rig_models import held_top_model, stack_isolator

# h/t 2.6 over a soft disk: an S-shaped split with folds at D = 2.32 mm (loading) and
# 2.14 mm (unloading); in between two stable splits coexist.
SNAP_STACK = DiskStack([ConedDisk.from_mm(34.5, 22.4, 0.5, 1.3, 200.0), ConedDisk.from_mm(34.5, 22.4, 0.5, 0.4, 200.0)])


def _force_at(forces, context, D):
    forces.GetInputPort("body_state").FixValue(context, [-D, 0.0])
    return forces.GetOutputPort("element_forces").Eval(context)[0]


def test_output_depends_on_state_not_on_evaluation_history():
    forces = ElementForces(stack_isolator(SNAP_STACK, 1.0, gravity_m_s2=0.0, damping=False))
    assert forces.has_branch_state
    ctx = forces.CreateDefaultContext()
    forces.GetInputPort("excitation").FixValue(ctx, [0.0, 0.0, 0.0])
    D_mid = 2.24e-3  # inside the hysteresis band
    low = [st for st in SNAP_STACK.enumerate_states(D_mid) if st.internally_stable]
    assert len(low) == 2
    for st in low:
        ctx.SetAbstractState(0, StackBranch.at(SNAP_STACK, st.disk_deflections_m))
        first = _force_at(forces, ctx, D_mid)
        for D in (0.5e-3, 2.6e-3, 3.0e-3, 1.0e-3):  # "trial steps" far away, past both folds
            _force_at(forces, ctx, D)
        assert _force_at(forces, ctx, D_mid) == first  # no memory moved
        assert first == pytest.approx(st.force_n, rel=1e-9)
    # the two branches give two forces at the same D: the branch state decides
    assert abs(low[0].force_n - low[1].force_n) > 1.0


def test_simulation_is_identical_with_caching_disabled():
    def run(disable):
        built = build_rig_diagram(held_top_model(SNAP_STACK), source=SineBaseExcitation(1.4e-3, 1.0),
                                  log_signals=("element_deflections", "element_rates", "element_forces"))
        sim = make_simulator(built.diagram)
        ctx = sim.get_mutable_context()
        if disable:
            ctx.DisableCaching()
        built.plant.GetMyMutableContextFromRoot(ctx).SetContinuousState([-1.45e-3, 0.0])
        sim.AdvanceTo(1.2)
        kin = np.vstack([built.log(ctx, name)[1] for name in ("element_deflections", "element_rates",
                                                             "element_forces")])
        return kin, built.snap_times_s(ctx)

    (kin_a, snaps_a), (kin_b, snaps_b) = run(False), run(True)
    np.testing.assert_array_equal(kin_a, kin_b)
    assert snaps_a == snaps_b and len(snaps_a) >= 2  # loading and unloading fold in the first cycle


def test_set_static_equilibrium_sets_state_and_linearize_uses_the_frozen_branch():
    model = stack_isolator(SNAP_STACK, 5.0, damping=False)
    built = build_rig_diagram(model, log_signals=(), export_excitation_input=True)
    ctx = built.diagram.CreateDefaultContext()
    built.diagram.get_input_port(0).FixValue(ctx, [0.0, 0.0, 0.0])
    x = built.set_static_equilibrium(ctx).positions_m[0]
    st = SNAP_STACK.stable_equilibria_for_load(5.0 * 9.81)[0]  # the lowest stable equilibrium
    forces_ctx = built.forces.GetMyContextFromRoot(ctx)
    assert built.forces.branch(forces_ctx, "stack").split == pytest.approx(st.disk_deflections_m)
    assert built.snap_times_s(ctx) == []
    assert ctx.num_abstract_states() == 1  # which Linearize refuses (a Drake assertion)
    frozen = build_rig_diagram(model, log_signals=(), export_excitation_input=True,
                               frozen_splits={"stack": st.disk_deflections_m})
    assert not frozen.forces.has_branch_state
    fctx = frozen.diagram.CreateDefaultContext()
    frozen.plant.GetMyMutableContextFromRoot(fctx).SetContinuousState([x, 0.0])
    frozen.diagram.get_input_port(0).FixValue(fctx, [0.0, 0.0, 0.0])
    lin = Linearize(frozen.diagram, fctx)
    assert -np.asarray(lin.A())[1, 0] * 5.0 == pytest.approx(st.stack_stiffness_n_per_m, rel=1e-9)


def test_unique_stack_has_no_branch_state():
    model = load_model("seed-000")
    stack = model.stack  # h/t 1.41 < 1.4164: monotone disks
    forces = ElementForces(model)
    assert stack.has_unique_split and not forces.has_branch_state
    ctx = forces.CreateDefaultContext()
    assert ctx.num_abstract_states() == 0 and forces.branch(ctx, "stack") is None
    assert forces.snap_times_s(ctx) == []
