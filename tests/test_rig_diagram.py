"""The Drake systems of a rig (ElementForces, BodyPlant, build_rig_diagram): rest, linearisation
against finite differences, parameters in the Context, branch state, scalar types."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.systems.primitives import Linearize

from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.elements.registry import element_types, make_element
from qzs_drake.params.model import isolator
from qzs_drake.params.model_file import load_model

G = 9.81


def _with_every_damping(model):
    between, ground = ("mass", "base"), ("mass", "ground")
    for e in (make_element("coulomb", "friction", between, friction_force_n=0.5, velocity_scale_m_s=2e-3),
              make_element("edge_friction", "edge_friction", between, friction_coefficient=0.03, spring="stack"),
              make_element("quadratic_damping", "quadratic", between, c2_n_s2_per_m2=300.0),
              make_element("viscous", "ground_damper", ground, c_n_s_per_m=10.0),
              make_element("bouc_wen", "hysteresis", between, stiffness_n_per_m=2e4, yield_displacement_m=2e-5)):
        model = model.with_element(e)
    return model


MODELS = {
    "seed-000": lambda: load_model("seed-000"),
    "seed-000 + every damping element": lambda: _with_every_damping(load_model("seed-000", mass_kg=11.2)),
    "two-mass-isolator": lambda: load_model("two-mass-isolator"),
    "bouc-wen-isolator": lambda: load_model("bouc-wen-isolator"),
    "oblique-spring-isolator": lambda: load_model("oblique-spring-isolator"),
    "dmax quarter car": lambda: load_model("dmax"),
    "traditional quarter car (linear strut through MR(z))": lambda: load_model("traditional"),
    "linear spring + cubic + Maxwell mount": lambda: isolator("viscoelastic", 2.0, [
        make_element("linear_spring", "spring", ("mass", "base"), stiffness_n_per_m=2e4),
        make_element("polynomial_spring", "cubic", ("mass", "base"), k2_n_per_m2=5e5, k3_n_per_m3=4e9),
        make_element("maxwell", "mount", ("mass", "base"), stiffness_n_per_m=1e4, c_n_s_per_m=60.0)]),
}


def test_every_element_type_is_linearised_here():
    types = {e.TYPE for factory in MODELS.values() for e in factory().elements}
    assert types == set(element_types())


def _linearization(model):
    built = build_rig_diagram(model, export_excitation_input=True, log_signals=())
    context = built.diagram.CreateDefaultContext()
    built.set_static_equilibrium(context)
    built.diagram.get_input_port(0).FixValue(context, np.zeros(3))
    return built, context, Linearize(built.diagram, context)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_linearize_equals_finite_differences(name):
    model = MODELS[name]()
    built, context, lin = _linearization(model)
    x0 = context.get_continuous_state_vector().CopyToVector()
    deriv = built.diagram.AllocateTimeDerivatives()

    def f(x, u):
        c = context.Clone()
        c.SetContinuousState(x)
        built.diagram.get_input_port(0).FixValue(c, u)
        built.diagram.CalcTimeDerivatives(c, deriv)
        return deriv.get_vector().CopyToVector()

    f0 = f(x0, np.zeros(3))
    assert np.max(np.abs(f0)) < 1e-9  # at rest
    A_fd = np.zeros((x0.size, x0.size))
    for j in range(x0.size):
        h = 1e-9
        e = np.zeros(x0.size)
        e[j] = h
        A_fd[:, j] = (f(x0 + e, np.zeros(3)) - f(x0 - e, np.zeros(3))) / (2 * h)
    B_fd = np.zeros((x0.size, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1e-9
        B_fd[:, j] = (f(x0, e) - f(x0, -e)) / 2e-9
    scale = max(1.0, np.max(np.abs(A_fd)))
    assert np.max(np.abs(lin.A() - A_fd)) <= 1e-5 * scale, name
    assert np.max(np.abs(lin.B() - B_fd)) <= 1e-5 * max(1.0, np.max(np.abs(B_fd))), name


def test_seed000_natural_frequency():
    """Seed digest: f_n 7.620 Hz for 10.7 kg on the seed stack (k 24.53 N/mm)."""
    _, _, lin = _linearization(load_model("seed-000"))
    k = -10.7 * lin.A()[1, 0]
    assert round(math.sqrt(k / 10.7) / (2 * math.pi), 3) == 7.620


def test_two_mass_modes_equal_the_hand_written_system():
    model = load_model("two-mass-isolator", c_n_s_per_m=0.0).with_element_values("mount_damper", c_n_s_per_m=0.0)
    _, _, lin = _linearization(model)
    k1 = model.element("stack").stack.stable_equilibria_for_load(10.7 * G)[0].stack_stiffness_n_per_m
    k2, m1, m2 = 150e3, 10.7, 4.0
    M = np.diag([m1, m2])
    K = np.array([[k1, -k1], [-k1, k1 + k2]])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    lam = np.sort(np.abs(np.linalg.eigvals(lin.A())))[::2]
    assert np.allclose(lam, np.sqrt(w2), rtol=1e-9)


def test_parameters_in_the_context_equal_a_rebuilt_diagram():
    model = _with_every_damping(load_model("seed-000", mass_kg=11.2))

    def run(built, configure):
        sim = make_simulator(built.diagram, accuracy=1e-8, max_step_s=5e-3)
        ctx = sim.get_mutable_context()
        configure(ctx)
        built.set_static_equilibrium(ctx)
        built.source.set_sine(ctx, amplitude_m=2e-4, frequency_hz=9.0)
        sim.AdvanceTo(0.5)
        return ctx.get_continuous_state_vector().CopyToVector()

    changed = model.with_element_values("damper", c_n_s_per_m=120.0).with_body_mass("mass", 11.5) \
        .with_element(model.element("stack").with_values(disk2_cone_height_m=0.69e-3))
    fresh = run(build_rig_diagram(changed, log_signals=()), lambda ctx: None)
    built = build_rig_diagram(model, log_signals=())

    def configure(ctx):
        built.set_element_values(ctx, "damper", [120.0])
        built.set_masses(ctx, [11.5])
        stack = changed.element("stack")
        built.set_element_values(ctx, "stack", stack.values)
    reused = run(built, configure)
    assert np.array_equal(fresh, reused)
    assert built.model_in(built.diagram.CreateDefaultContext()) == model


def test_a_branching_stack_keeps_its_branch_in_abstract_state():
    """Two disks h0/t 2.0 and 1.2 (not identical, one bistable): a split with branches."""
    from qzs_drake.physics.disk_stack import DiskStack
    from qzs_drake.physics.coned_disk import ConedDisk
    from qzs_drake.elements.disk_stack import DiskStackElement

    stack = DiskStack([ConedDisk.from_mm(34.5, 22.4, 0.5, 1.0, 200, force_form="seed"),
                       ConedDisk.from_mm(34.5, 22.4, 0.5, 0.6, 200, force_form="seed")])
    assert not stack.has_unique_split
    e = DiskStackElement.from_stack("stack", ("mass", "base"), stack)
    model = load_model("seed-000").with_element(e)
    built = build_rig_diagram(model, log_signals=())
    assert built.forces.has_branch_state
    ctx = built.diagram.CreateDefaultContext()
    st = built.set_static_equilibrium(ctx)
    assert built.forces.branch(built.forces.GetMyContextFromRoot(ctx), "stack").split == \
        pytest.approx(st.splits["stack"])
    frozen = build_rig_diagram(model, frozen_splits={"stack": st.splits["stack"]}, log_signals=())
    assert not frozen.forces.has_branch_state


def test_autodiff_conversion_and_internal_states():
    model = load_model("bouc-wen-isolator")
    built = build_rig_diagram(model, log_signals=())
    assert built.forces.n_internal_states == 1
    ad = built.diagram.ToAutoDiffXd()
    assert ad.num_continuous_states() == 3
