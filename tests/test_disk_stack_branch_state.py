"""Issue 11 point 7: the disk-stack plant's cache entry is a pure function of time,
state, inputs and parameters.  The branch lives in abstract state (per-step update);
evaluation history, rejected trial steps and caching itself change nothing."""

import numpy as np
import pytest
from pydrake.systems.primitives import Linearize

from qzs_drake.diagrams.disk_stack import build_disk_stack_diagram
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.params.disk_stack_params import load_disk_stack_parameters
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack
from qzs_drake.systems.base_excitation import SineBaseExcitation
from qzs_drake.systems.disk_stack_plant import DiskStackPlant, StackBranch

# h/t 2.6 over a soft disk: an S-shaped split with folds at D = 2.32 mm (loading) and
# 2.14 mm (unloading); in between two stable splits coexist.
SNAP_STACK = DiskStack([ConedDisk.from_mm(34.5, 22.4, 0.5, 1.3, 200.0), ConedDisk.from_mm(34.5, 22.4, 0.5, 0.4, 200.0)])


def _force_at(plant, context, D):
    context.SetContinuousState([-D, 0.0])
    return plant.GetOutputPort("stack_force").Eval(context)[0]


def test_output_depends_on_state_not_on_evaluation_history():
    plant = DiskStackPlant(SNAP_STACK, 1.0, 0.0)
    assert plant.has_branch_state
    ctx = plant.CreateDefaultContext()
    plant.get_input_port(0).FixValue(ctx, [0.0, 0.0, 0.0])
    D_mid = 2.24e-3  # inside the hysteresis band
    low = [st for st in SNAP_STACK.enumerate_states(D_mid) if st.internally_stable]
    assert len(low) == 2
    for st in low:
        ctx.SetAbstractState(0, StackBranch.at(SNAP_STACK, st.disk_deflections_m))
        first = _force_at(plant, ctx, D_mid)
        for D in (0.5e-3, 2.6e-3, 3.0e-3, 1.0e-3):  # "trial steps" far away, past both folds
            _force_at(plant, ctx, D)
        assert _force_at(plant, ctx, D_mid) == first  # no memory moved
        assert first == pytest.approx(st.force_n, rel=1e-9)
    # the two branches give two forces at the same D: the branch state decides
    assert abs(low[0].force_n - low[1].force_n) > 1.0


def test_simulation_is_identical_with_caching_disabled():
    def run(disable):
        built = build_disk_stack_diagram(stack=SNAP_STACK, mass_kg=1e9, gravity_m_s2=0.0,
                                         source=SineBaseExcitation(1.4e-3, 1.0), dampers=[])
        sim = make_simulator(built.diagram)
        ctx = sim.get_mutable_context()
        if disable:
            ctx.DisableCaching()
        built.plant.GetMyMutableContextFromRoot(ctx).SetContinuousState([-1.45e-3, 0.0])
        sim.AdvanceTo(1.2)
        return built.log(ctx, "stack_kinematics")[1], built.plant.snap_times_s(ctx)

    (kin_a, snaps_a), (kin_b, snaps_b) = run(False), run(True)
    np.testing.assert_array_equal(kin_a, kin_b)
    assert snaps_a == snaps_b and len(snaps_a) >= 2  # loading and unloading fold in the first cycle


def test_set_static_equilibrium_sets_state_and_linearize_uses_the_frozen_branch():
    plant = DiskStackPlant(SNAP_STACK, 5.0)
    ctx = plant.CreateDefaultContext()
    plant.get_input_port(0).FixValue(ctx, [0.0, 0.0, 0.0])
    x = plant.set_static_equilibrium(ctx)
    _, st = plant.static_equilibrium()
    assert plant.branch(ctx).split == pytest.approx(st.disk_deflections_m)
    assert plant.snap_times_s(ctx) == []
    assert ctx.num_abstract_states() == 1  # which Linearize refuses (a Drake assertion)
    frozen = plant.frozen_at(st.disk_deflections_m)
    assert not frozen.has_branch_state
    fctx = frozen.CreateDefaultContext()
    fctx.SetContinuousState([x, 0.0])
    frozen.get_input_port(0).FixValue(fctx, [0.0, 0.0, 0.0])
    frozen.get_input_port(1).FixValue(fctx, [0.0])
    lin = Linearize(frozen, fctx, input_port_index=frozen.get_input_port(0).get_index(),
                    output_port_index=frozen.GetOutputPort("stack_force").get_index())
    assert -np.asarray(lin.A())[1, 0] * 5.0 == pytest.approx(st.stack_stiffness_n_per_m, rel=1e-9)


def test_unique_stack_has_no_branch_state():
    stack = load_disk_stack_parameters("seed-000").stack  # h/t 1.41 < 1.4164: monotone disks
    plant = DiskStackPlant(stack, 10.7)
    assert stack.has_unique_split and not plant.has_branch_state
    ctx = plant.CreateDefaultContext()
    assert ctx.num_abstract_states() == 0 and plant.branch(ctx) is None
    assert plant.snap_times_s(ctx) == []
