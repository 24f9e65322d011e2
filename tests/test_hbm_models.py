"""The HB models' forces equal the Drake plants' derivatives at sampled states (one physics source),
and their partial derivatives equal finite differences of the Drake derivatives."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder

from qzs_drake.analyses.hbm.damper_terms import REGISTRY, term, term_from_system
from qzs_drake.analyses.hbm.isolator_model import IsolatorModel, StackSpring, linear_spring_model
from qzs_drake.analyses.hbm.quarter_car_model import HubDrivenModel, RoadDrivenModel
from qzs_drake.diagrams.disk_stack import build_disk_stack_diagram
from qzs_drake.diagrams.quarter_car import build_hub_driven_diagram, build_quarter_car_diagram
from qzs_drake.params.quarter_car_params import load_quarter_car_parameters
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack
from qzs_drake.systems.combined_damper import CombinedDamper
from qzs_drake.systems.dampers import (CoulombDamper, QuadraticDamper, SpringEdgeFriction, ViscousCoulombDamper,
                                       ViscousDamper)
from qzs_drake.systems.linear_spring_plant import LinearSpringPlant

RNG = np.random.default_rng(7)


def _dampers():
    return [ViscousDamper(150.0), CoulombDamper(0.8, 2e-3), ViscousCoulombDamper(30.0, 0.3, 1e-3),
            QuadraticDamper(400.0), SpringEdgeFriction(0.03, 1e-3), CombinedDamper(20.0, 0.2, 0.02, 100.0, 1.5e-3)]


def _drake_acc(diagram, plant, base, state):
    ctx = diagram.CreateDefaultContext()
    diagram.get_input_port(0).FixValue(ctx, np.array([base[0], base[1], 0.0]))
    plant.GetMyMutableContextFromRoot(ctx).SetContinuousState(np.asarray(state, float))
    return diagram.EvalTimeDerivatives(ctx).CopyToVector()


def _isolator_case(stack):
    mass = 9.0
    built = build_disk_stack_diagram(stack=stack, mass_kg=mass, dampers=_dampers(), export_base_input=True,
                                     log_signals=())
    model = IsolatorModel(StackSpring(stack), mass, 9.81, [term_from_system(d) for d in _dampers()])
    return built.diagram, built.plant, model


def _linear_case():
    k, mass = 24e3, 10.7
    b = DiagramBuilder()
    plant = b.AddSystem(LinearSpringPlant(k, mass))
    dampers = [b.AddSystem(d) for d in _dampers()]
    adder = b.AddSystem(Adder(len(dampers), 1))
    for i, d in enumerate(dampers):
        b.Connect(plant.GetOutputPort("stack_kinematics"), d.get_input_port(0))
        b.Connect(d.get_output_port(0), adder.get_input_port(i))
    b.Connect(adder.get_output_port(), plant.GetInputPort("external_force"))
    b.ExportInput(plant.GetInputPort("base_motion"), "base_motion")
    model = linear_spring_model(k, mass, 9.81, [term_from_system(d) for d in _dampers()])
    return b.Build(), plant, model


STACKS = {
    "two different disks": DiskStack([ConedDisk.from_mm(34.5, 22.4, 0.5, 0.6, 200, force_form="seed"),
                                      ConedDisk.from_mm(34.5, 22.4, 0.6, 0.5, 200, force_form="seed")]),
    "three different disks": DiskStack([ConedDisk.from_mm(40, 20.4, 1.0, 0.9, 206),
                                        ConedDisk.from_mm(40, 20.4, 1.1, 0.8, 206),
                                        ConedDisk.from_mm(40, 20.4, 0.9, 0.7, 206)]),
}


# Compressions (m) to sample per region: inside [0, flat] (fraction of flat), past the first seat
# stop (one disk on its seat, the others not: where each stack's first disk touches, by
# DiskStack.track_path), lifted off (D < 0: no stack force, the dampers still act).
REGIONS = {
    "inside": {"two different disks": (0.1, 0.9), "three different disks": (0.1, 0.9), "linear spring": (0.1, 0.9)},
    "past a seat": {"two different disks": (1.97e-3, 2.1e-3), "three different disks": (3.27e-3, 4.5e-3)},
    "lifted off": {"two different disks": (-0.3e-3, -0.01e-3), "three different disks": (-0.3e-3, -0.01e-3)},
}


@pytest.mark.parametrize("case,region", [(c, r) for r, cs in REGIONS.items() for c in cs])
def test_isolator_forces_equal_drake_derivatives(case, region):
    """At sampled states inside the stops, past a seat stop and lifted off, the HB model's force on the
    mass equals the Drake plant's (with its dampers) and its partials equal central differences of
    the Drake derivatives."""
    diagram, plant, model = _linear_case() if case == "linear spring" else _isolator_case(STACKS[case])
    lo, hi = REGIONS[region][case]
    if region == "inside":
        flat = 1.2e-3 if case == "linear spring" else model.spring.flat_m
        lo, hi = lo * flat, hi * flat
    for _ in range(12):
        xb, vb = RNG.uniform(-2e-4, 2e-4), RNG.uniform(-0.02, 0.02)
        D = RNG.uniform(lo, hi)
        if region == "past a seat":  # the physics layer's own split: a disk is on its seat here
            st, _ = STACKS[case].track_state(D)
            assert any(s > d.stop_deflection_m for s, d in zip(st.disk_deflections_m, STACKS[case].disks))
        x, v = xb - D, RNG.uniform(-0.02, 0.02)
        deriv = _drake_acc(diagram, plant, (xb, vb), [x, v])
        fs = model.forces(np.array([[x]]), np.array([[v]]), np.array([xb]), np.array([vb]))
        a = fs.force[0, 0] / model.mass_kg
        # node solved to 1e-9 of the force scale
        assert abs(a - deriv[1]) <= 1e-8 * max(9.81, abs(deriv[1])), (case, region, a, deriv[1])
        if region == "lifted off":  # free flight: gravity and the dampers only
            f_dampers = sum(float(t.evaluate({"D": np.array([D]), "Ddot": np.array([vb - v]),
                                              "F_spring": np.array([0.0]), "v": np.array([v])})[0][0])
                            for t in model.dampers)
            assert abs(a - (f_dampers / model.mass_kg - 9.81)) < 1e-9
        # partials against central differences of the Drake derivative
        h = 1e-9
        for val, (dx, dv, dxb, dvb) in ((fs.d_q[0, 0, 0], (h, 0, 0, 0)), (fs.d_qdot[0, 0, 0], (0, h, 0, 0)),
                                        (fs.d_xb[0, 0], (0, 0, h, 0)), (fs.d_vb[0, 0], (0, 0, 0, h))):
            up = _drake_acc(diagram, plant, (xb + dxb, vb + dvb), [x + dx, v + dv])[1]
            dn = _drake_acc(diagram, plant, (xb - dxb, vb - dvb), [x - dx, v - dv])[1]
            fd = (up - dn) / (2 * h) * model.mass_kg
            assert abs(val - fd) <= 1e-4 * max(abs(fd), 1.0) + 1e-3, (case, region, val, fd)


def test_every_registered_damper_kind_has_a_drake_counterpart_and_the_same_force():
    kinds = {type(d).__name__.split("_")[0]: d for d in _dampers()}
    from qzs_drake.analyses.hbm.damper_terms import SYSTEM_KINDS

    assert set(SYSTEM_KINDS.values()) == set(REGISTRY)
    for cls, system in kinds.items():
        t = term_from_system(system)
        for D, Dd, F in ((1e-3, 0.01, 120.0), (0.5e-3, -0.003, 80.0), (0.8e-3, 4e-4, 100.0)):
            assert abs(float(t.evaluate({"D": np.array([D]), "Ddot": np.array([Dd]), "F_spring": np.array([F]),
                                         "v": np.array([0.0])})[0][0]) - system.force_n(D, Dd, F)) < 1e-12
    with pytest.raises(ValueError, match="parameters are"):
        term("viscous", c=1.0)


@pytest.mark.parametrize("name", ["dmax", "traditional", "paper"])
def test_quarter_car_forces_equal_drake_derivatives(name):
    params = load_quarter_car_parameters(name)
    hub = build_hub_driven_diagram(params, log_signals=())
    hub_model = HubDrivenModel(params)
    road = build_quarter_car_diagram(params, export_road_input=True, log_signals=())
    road_model = RoadDrivenModel(params)
    for _ in range(10):
        y, vy = RNG.uniform(-0.03, 0.03), RNG.uniform(-0.3, 0.3)
        zs, vs = RNG.uniform(-0.03, 0.03), RNG.uniform(-0.3, 0.3)
        # hub-driven: the source is a SineBaseExcitation; set it to give (y, vy) at t = 0
        ctx = hub.diagram.CreateDefaultContext()
        amp = float(np.hypot(y, vy / (2 * np.pi)))
        hub.source.set_sine(ctx, amplitude_m=amp, frequency_hz=1.0, phase_rad=float(np.arctan2(y, vy / (2 * np.pi))))
        hub.plant.GetMyMutableContextFromRoot(ctx).SetContinuousState(np.array([zs, vs]))
        a = hub.diagram.EvalTimeDerivatives(ctx).CopyToVector()[1]
        fs = hub_model.forces(np.array([[zs]]), np.array([[vs]]), np.array([y]), np.array([vy]))
        assert abs(fs.force[0, 0] / params.sprung_mass_kg - a) < 1e-9 * max(1.0, abs(a))
        # road-driven: the smoothed contact equals the plant's within eps^2 / (4 |u|), in contact or not
        zu, vu = RNG.uniform(-0.01, 0.01), RNG.uniform(-0.3, 0.3)
        ctx = road.diagram.CreateDefaultContext()
        road.diagram.get_input_port(0).FixValue(ctx, np.array([y, vy]))
        road.plant.GetMyMutableContextFromRoot(ctx).SetContinuousState(np.array([zs, zu, vs, vu]))
        d = road.diagram.EvalTimeDerivatives(ctx).CopyToVector()
        fs = road_model.forces(np.array([[zs, zu]]), np.array([[vs, vu]]), np.array([y]), np.array([vy]))
        acc = fs.force[0] / np.array([params.sprung_mass_kg, params.unsprung_mass_kg])
        u = params.tyre_stiffness_n_per_m * (road_model.static_tyre_compression_m + y - zu)
        tol = 1.01 * road_model._eps ** 2 / (4 * abs(u)) / params.unsprung_mass_kg  # in contact or lifted off
        assert abs(acc[0] - d[2]) < 1e-9 * max(1.0, abs(d[2]))
        assert abs(acc[1] - d[3]) < tol + 1e-9 * abs(d[3])


def test_node_snap_is_flagged_for_the_time_domain():
    """A stack whose top disk has a negative-stiffness band (h/t 2.6, README example) driven through
    it: the node snaps, the orbit is flagged for the time-domain fallback."""
    top = ConedDisk.from_mm(34.5, 22.4, 0.5, 1.3, 200)
    stack = DiskStack([top, ConedDisk.from_mm(34.5, 22.4, 0.5, 0.4, 200)])
    model = IsolatorModel(StackSpring(stack), 10.0, 9.81, [])
    tau = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    D = 1.4e-3 + 1.1e-3 * np.sin(tau)  # sweeps the stack through its snap-through fold and back
    check = model.check_orbit((-D)[:, None], np.zeros((64, 1)), np.zeros(64), np.zeros(64))
    assert check.fallback and any("snap" in w for w in check.warnings)
    small = 1.1e-4 + 0.5e-4 * np.sin(tau)  # a small orbit on one branch: no snap
    ok = model.check_orbit((-small)[:, None], np.zeros((64, 1)), np.zeros(64), np.zeros(64))
    assert not ok.fallback


@pytest.mark.parametrize("case", ["two different disks", "three different disks"])
def test_vectorised_split_equals_the_physics_layer_per_sample(case):
    """StackSpring's node solve over an array of compressions (inside, past a seat stop, near the
    seats) equals ``DiskStack.track_state`` sample by sample, and its force ``stack_force_on_mass_n``
    of the bonded force: 0 for D <= 0."""
    stack = STACKS[case]
    spring = StackSpring(stack)
    hi = REGIONS["past a seat"][case][1]
    D = np.linspace(-0.2e-3, hi, 41)
    s, ok = spring.split(D)
    F, _, _ = spring.force_and_stiffness(D)
    assert np.all(ok)
    for Dj, sj, Fj in zip(D, s, F):
        st, _ = stack.track_state(float(Dj))
        assert np.max(np.abs(sj - st.disk_deflections_m)) < 1e-9 * stack.disks[0].cone_height_m, (Dj, sj)
        assert Fj == (0.0 if Dj <= 0 else pytest.approx(st.force_n, rel=1e-9))
    assert np.any(s > spring.stops_m)  # the array does reach past a seat
