"""Issue 8 point 5: the disk stack's end stops.  Bottoming on the seats past the stop
deflection (a stiff C^1 contact) and lift-off (the stack does not pull: the mass flies)."""

import math

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd

from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.diagrams.simulation import make_simulator
from qzs_drake.params.model_file import load_model
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack, stack_force_on_mass_n
from qzs_drake.systems.base_excitation import SineBaseExcitation

G = 9.81


def seed_disk(**kw):
    return ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200.0, 0.3, "seed", **kw)


def test_contact_law_values_and_smoothness():
    d = seed_disk()
    assert d.stop_deflection_m == pytest.approx(2 * 0.705e-3)  # default: one cone height past flat
    # k_c = E A / t, A = pi/4 (De^2 - Di^2): 200e9 * 540.8e-6 / 0.5e-3
    area = math.pi / 4 * (34.5e-3 ** 2 - 22.4e-3 ** 2)
    assert d.contact_stiffness_n_per_m == pytest.approx(200e9 * area / 0.5e-3)
    assert d.seating_depth_m == pytest.approx(10e-6)
    s0, w, k = d.stop_deflection_m, d.seating_depth_m, d.contact_stiffness_n_per_m
    assert d.stop_force_n(s0 - 1e-6) == 0.0 and d.stop_stiffness_n_per_m(s0) == 0.0  # C^1 at touch
    assert d.stop_force_n(s0 + w) == pytest.approx(k * w / 2)  # k p^2 / (p + w) at p = w
    assert d.stop_stiffness_n_per_m(s0 + 1000 * w) == pytest.approx(k, rel=1e-5)
    # stiffness is the derivative of the force (central difference)
    for p in (0.1 * w, w, 10 * w):
        h = 1e-4 * w
        fd = (d.stop_force_n(s0 + p + h) - d.stop_force_n(s0 + p - h)) / (2 * h)
        assert d.stop_stiffness_n_per_m(s0 + p) == pytest.approx(fd, rel=1e-6)
    # AutoDiffXd passes through, with the same derivative
    ad = d.force_with_stop_n(AutoDiffXd(s0 + w, [1.0]))
    assert ad.derivatives()[0] == pytest.approx(d.stiffness_with_stop_n_per_m(s0 + w))
    # flat-seated disks bottom at flat; math.inf removes the stop
    assert seed_disk(stop_clearance_mm=0.0).stop_deflection_m == pytest.approx(0.705e-3)
    assert seed_disk(stop_clearance_mm=math.inf).stop_force_n(1.0) == 0.0
    with pytest.raises(ValueError, match="stop_clearance_m"):
        seed_disk(stop_clearance_mm=-1.0)


def test_node_solve_is_right_with_the_contact():
    stack = DiskStack([seed_disk(), ConedDisk.from_mm(34.5, 22.4, 0.5, 0.6, 200.0, 0.3, "seed")])
    top, bottom = stack.disks
    for D in np.linspace(0.2e-3, 4.0e-3, 40):  # through both stops (2.61 mm together)
        for st in stack.enumerate_states(D):
            s_t, s_b = st.disk_deflections_m
            assert s_t + s_b == pytest.approx(D, abs=1e-15)
            assert top.force_with_stop_n(s_t) == pytest.approx(bottom.force_with_stop_n(s_b), rel=1e-9, abs=1e-6)
        # vectorised solver == scalar
    D = np.linspace(0.2e-3, 4.0e-3, 40)
    sol = stack.node.solve(D)
    scalar = [stack.node.select(d) for d in D]
    np.testing.assert_allclose(sol.node_deflection_m, scalar, rtol=0, atol=1e-15)
    # past both stops the stack is nearly rigid: its deflection stays within a few seating depths
    F = sol.force_n
    assert F[-1] > 1e7  # N: solid steel
    assert D[-1] - (top.stop_deflection_m + bottom.stop_deflection_m) == pytest.approx(
        F[-1] / top.contact_stiffness_n_per_m + F[-1] / bottom.contact_stiffness_n_per_m, rel=0.05)


def test_flat_seated_stack_bottoms_at_flat():
    disks = [seed_disk(stop_clearance_mm=0.0)] * 2
    stack = DiskStack(disks)
    (st,) = stack.stable_equilibria_for_load(11.2 * G)  # the seed's 11.2 kg is past flat: here it sits on the stop
    assert 1.41e-3 < st.total_deflection_m < 1.41e-3 + 1e-6


def test_lift_off_law():
    assert stack_force_on_mass_n(-1e-3, -50.0) == 0.0
    assert stack_force_on_mass_n(1e-3, 50.0) == 50.0
    assert stack_force_on_mass_n(1e-3, -5.0) == 0.0  # a bistable stack would pull: it does not
    np.testing.assert_array_equal(stack_force_on_mass_n(np.array([-1.0, 1.0]), np.array([-3.0, 3.0])), [0.0, 3.0])
    ad = stack_force_on_mass_n(AutoDiffXd(-1e-3, [1.0]), AutoDiffXd(-5.0, [2.0]))
    assert ad.value() == 0.0 and ad.derivatives()[0] == 0.0


def _simulate(mass_kg, c_n_s_per_m, amplitude_m, frequency_hz, duration_s):
    model = load_model("seed-000", mass_kg=mass_kg, c_n_s_per_m=c_n_s_per_m)
    built = build_rig_diagram(model, source=SineBaseExcitation(amplitude_m, frequency_hz),
                              log_signals=("excitation", "body_state", "body_accelerations", "element_deflections",
                                           "element_rates", "element_forces"))
    sim = make_simulator(built.diagram, accuracy=1e-6)
    ctx = sim.get_mutable_context()
    built.set_static_equilibrium(ctx)
    sim.AdvanceTo(duration_s)
    logs = {name: built.log(ctx, name) for name in built.loggers}
    i = [e.name for e in model.elements].index("stack")
    t, _ = logs["element_deflections"]
    # the stack's [D, dD/dt, F], as the old plant's stack_kinematics
    logs["stack_kinematics"] = (t, np.vstack([logs[name][1][i] for name in ("element_deflections", "element_rates",
                                                                          "element_forces")]))
    return model, logs


def test_huge_base_motion_bottoms_on_the_stops_and_flies_instead_of_extrapolating():
    # issue 8: sweep seed-000 --mass-kg 11.2 --amplitude-mm-pk-pk 2000 --freqs-hz 10 ran the
    # cubic to +13.6 mm (flat: 1.41 mm) and into tension (-10.8 mm)
    model, logs = _simulate(11.2, 50.0, 1.0, 10.0, 1.0)
    _, kin = logs["stack_kinematics"]
    D, _, F = kin
    stop = sum(d.stop_deflection_m for d in model.stack.disks)  # 2.82 mm
    # impact at ~70 m/s: the stiff seats stop it within 0.7 mm (penetration ~ v sqrt(m/k))
    assert D.max() < stop + 1.0e-3
    assert D.max() > stop  # it did reach the seats
    assert np.all(F >= 0.0) and not np.any(np.signbit(F))  # never pulls, never -0.0
    assert np.all(F[D <= 0.0] == 0.0)


def test_bouncing_mass_flies_ballistically_and_the_stack_never_pulls():
    # issue 8: at c 0 and 3 mm pk-pk the deflection reached -2.9 mm in tension
    _, logs = _simulate(10.7, 0.0, 1.5e-3, 10.0, 1.5)
    t, kin = logs["stack_kinematics"]
    D, _, F = kin
    _, acc = logs["body_accelerations"]
    _, xs = logs["body_state"]
    assert np.all(F >= 0.0)
    flying = D < 0.0
    assert flying.sum() > 10  # it does leave the stack
    np.testing.assert_allclose(acc[0][flying], -G, rtol=0, atol=1e-9)  # free flight, c = 0
    assert np.all(F[flying] == 0.0)
    # in each flight the mass follows a parabola: x'' = -g, so x + g t^2 / 2 is linear in t
    edges = np.flatnonzero(np.diff(flying.astype(int)))
    for start, end in zip(edges[::2], edges[1::2]):
        seg = slice(start + 1, end + 1)
        if end - start < 5:
            continue
        ts, x = t[seg], xs[0][seg]
        resid = x + 0.5 * G * ts ** 2 - np.polyval(np.polyfit(ts, x + 0.5 * G * ts ** 2, 1), ts)
        assert np.max(np.abs(resid)) < 1e-9
