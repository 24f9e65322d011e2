"""The Drake rig of the disk stack (``ElementForces`` + ``BodyPlant``): AutoDiff linearisation
through the implicit node, free vibration (seed 000 Appendix G), branch following and
snap-through."""

import math

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.primitives import Linearize

from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.params.model_file import load_model
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack
from qzs_drake.systems.base_excitation import SineBaseExcitation
from qzs_drake.systems.body_plant import BodyPlant
from qzs_drake.systems.element_forces import ElementForces

from rig_models import held_top_model, stack_isolator


def _autodiff_forces(model, D, n_derivatives):
    """The AutoDiffXd force system at compression D (mass at -D, base at 0) and its context; the
    derivatives are those of (x, v) (n_derivatives 2) or of x alone (1)."""
    ad = ElementForces(model).ToAutoDiffXd()
    ctx = ad.CreateDefaultContext()
    dx, dv = np.eye(2)[:, :n_derivatives]
    ad.GetInputPort("body_state").FixValue(ctx, [AutoDiffXd(-D, dx), AutoDiffXd(0.0, dv)])
    ad.GetInputPort("excitation").FixValue(ctx, [AutoDiffXd(0.0), AutoDiffXd(0.0), AutoDiffXd(0.0)])
    return ad, ctx


def test_plant_converts_to_autodiff_and_derivatives_follow_the_implicit_function():
    seed = load_model("seed-000").stack
    stack = DiskStack([seed.disks[0], seed.disks[1].with_changes(cone_height_m=0.6e-3)])
    D = 0.9e-3
    ad, ctx = _autodiff_forces(stack_isolator(stack, 10.7, damping=False), D, 2)
    force = ad.GetOutputPort("element_forces").Eval(ctx)[0]
    # dF/dx_mass = -dF/dD = -(series stiffness of the split at D), from the statics
    (state,) = stack.enumerate_states(D)
    assert force.value() == pytest.approx(state.force_n, rel=1e-10)
    assert -force.derivatives()[0] == pytest.approx(state.stack_stiffness_n_per_m, rel=1e-8)
    disks = ad.GetOutputPort("stack_disk_deflections").Eval(ctx)
    node = 0.0 - disks[1]  # the node sits the bottom disk's deflection above the base (at 0)
    assert node.value() == pytest.approx(-state.disk_deflections_m[1], rel=1e-10)


def test_linearize_gives_the_seed_stiffness_and_frequency():
    # Seed 000 Appendix G: k ~ 24.5 N/mm, f_n ~ 7.62 Hz at 10.7 kg (within 1 %)
    model = load_model("seed-000").without_element("damper")
    built = build_rig_diagram(model, log_signals=(), export_excitation_input=True)
    x_eq = model.static_equilibrium().positions_m[0]
    ctx = built.diagram.CreateDefaultContext()
    built.plant.GetMyMutableContextFromRoot(ctx).SetContinuousState([x_eq, 0.0])
    built.diagram.get_input_port(0).FixValue(ctx, [0.0, 0.0, 0.0])
    A = np.asarray(Linearize(built.diagram, ctx).A())
    k = -model.mass_kg * A[1, 0]
    assert k * 1e-3 == pytest.approx(24.5, rel=0.01)
    assert math.sqrt(k / model.mass_kg) / (2 * math.pi) == pytest.approx(7.62, rel=0.01)


def _free_vibration(offset_m, duration_s=1.0):
    model = load_model("seed-000").without_element("damper")  # c = 0
    built = build_rig_diagram(model)
    sim = make_simulator(built.diagram, accuracy=1e-10, max_step_s=1e-3)
    ctx = sim.get_mutable_context()
    x_eq = built.set_static_equilibrium(ctx).positions_m[0]
    built.plant.GetMyMutableContextFromRoot(ctx).SetContinuousState([x_eq + offset_m, 0.0])
    sim.AdvanceTo(duration_s)
    _, state = built.log(ctx, "body_state")
    _, acc = built.log(ctx, "body_accelerations")
    return x_eq, state, acc[0]


def test_free_vibration_amplitudes_match_seed_appendix_g():
    # Seed 000 App. G: from delta_st + 0.001 mm, velocity amplitude 0.047 mm/s and
    # acceleration amplitude 2.29 mm/s^2 (omega A and omega^2 A with f_n = 7.62 Hz).
    x_eq, state, acc = _free_vibration(1e-6)
    assert np.max(np.abs(state[1])) * 1e3 == pytest.approx(0.047, rel=0.03)
    assert np.max(np.abs(acc)) * 1e3 == pytest.approx(2.29, rel=0.01)
    assert np.max(state[0]) - x_eq == pytest.approx(1e-6, rel=1e-3)  # undamped: no decay


def test_at_rest_at_equilibrium_stays_there():
    x_eq, state, acc = _free_vibration(0.0, duration_s=0.2)
    assert np.max(np.abs(state[0] - x_eq)) < 1e-12
    assert np.max(np.abs(acc)) < 1e-8


def test_snap_through_is_handled_and_recorded():
    # Top disk h/t 2.6 (deep negative-stiffness band) on a soft bottom disk: the
    # displacement-controlled split has an S-shaped branch with folds at D = 2.32 mm
    # (loading; 2.34 mm without the bottom disk's seat at 0.8 mm) and 2.14 mm (unloading).  The top
    # held still (rig_models.held_top_model) while the base strokes the stack through 0.05..2.85 mm:
    # the node must snap at each fold, not crash.
    d1 = ConedDisk.from_mm(34.5, 22.4, 0.5, 1.3, 200.0, 0.3, "din")
    d2 = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.4, 200.0, 0.3, "din")
    stack = DiskStack([d1, d2])
    built = build_rig_diagram(held_top_model(stack), source=SineBaseExcitation(1.4e-3, 1.0),
                              log_signals=("element_deflections", "element_rates", "element_forces"))
    sim = make_simulator(built.diagram)
    ctx = sim.get_mutable_context()
    built.plant.GetMyMutableContextFromRoot(ctx).SetContinuousState([-1.45e-3, 0.0])
    sim.AdvanceTo(2.0)
    snaps = built.snap_times_s(ctx)
    assert len(snaps) >= 4  # two folds per cycle (up and down), two cycles
    kin = np.vstack([built.log(ctx, name)[1][0] for name in ("element_deflections", "element_rates",
                                                            "element_forces")])
    assert np.all(np.isfinite(kin))
    # Hysteresis: at the same compression the force differs between loading and unloading
    D, Ddot, F = kin
    mid = np.abs(D - 2.24e-3) < 0.05e-3
    assert abs(F[mid & (Ddot > 0)].mean() - F[mid & (Ddot < 0)].mean()) > 1.0


def test_bad_mass_is_refused_naming_it():
    with pytest.raises(ValueError, match="mass_kg"):
        BodyPlant([0.0])
    with pytest.raises(ValueError, match="mass_kg"):
        BodyPlant([-1.0])
    with pytest.raises(ValueError, match="mass_kg"):
        load_model("seed-000").with_body_mass("mass", 0.0)


def test_three_disk_plant_derivatives_follow_the_implicit_function():
    disks = [ConedDisk.from_mm(34.5, 22.4, 0.5, h, 200.0) for h in (0.7, 0.6, 0.65)]
    stack = DiskStack(disks)
    D = 1.1e-3
    ad, ctx = _autodiff_forces(stack_isolator(stack, 10.0, damping=False), D, 1)
    force = ad.GetOutputPort("element_forces").Eval(ctx)[0]
    (state,) = [st for st in stack.enumerate_states(D) if st.internally_stable]
    assert force.value() == pytest.approx(state.force_n, rel=1e-9)
    assert -force.derivatives()[0] == pytest.approx(state.stack_stiffness_n_per_m, rel=1e-7)
