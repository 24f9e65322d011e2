"""The harmonic-balance model of a rig (``NetworkModel``) against the Drake systems of the same
RigModel (one physics source), its partials against finite differences, and a two-body network
against the linear closed form."""

import math

import numpy as np
import pytest

from qzs_drake.analyses.hbm.models import hb_model
from qzs_drake.analyses.hbm.network_model import NetworkModel, signal_label
from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows
from qzs_drake.analyses.rig_harmonic import harmonic_rig
from qzs_drake.analyses.stepped_sine import stepped_sine_sweep
from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.elements.base import ARRAY, Element, Parameter
from qzs_drake.elements.disk_stack import DiskStackElement
from qzs_drake.elements.registry import element_types, make_element
from qzs_drake.elements.sensor_delay import SensorDelay
from qzs_drake.elements.sensor_gain import SensorGain
from qzs_drake.errors import InputError
from qzs_drake.params.model import Body, Excitation, RigModel, Sensor, isolator
from qzs_drake.params.model_file import load_model
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack

RNG = np.random.default_rng(7)
BETWEEN = ("mass", "base")


def _dampers(spring="stack"):
    """The dampers of every kind the calibration vocabulary had, as elements: viscous; Coulomb; viscous
    plus Coulomb; quadratic; edge friction (reading ``spring``); the combined law (viscous, Coulomb, edge
    friction and quadratic with one velocity scale)."""
    e = make_element
    return [e("viscous", "viscous", BETWEEN, c_n_s_per_m=150.0),
            e("coulomb", "coulomb", BETWEEN, friction_force_n=0.8, velocity_scale_m_s=2e-3),
            e("viscous", "vc_viscous", BETWEEN, c_n_s_per_m=30.0),
            e("coulomb", "vc_coulomb", BETWEEN, friction_force_n=0.3, velocity_scale_m_s=1e-3),
            e("quadratic_damping", "quadratic", BETWEEN, c2_n_s2_per_m2=400.0),
            e("edge_friction", "edge", BETWEEN, friction_coefficient=0.03, velocity_scale_m_s=1e-3, spring=spring),
            e("viscous", "combined_viscous", BETWEEN, c_n_s_per_m=20.0),
            e("coulomb", "combined_coulomb", BETWEEN, friction_force_n=0.2, velocity_scale_m_s=1.5e-3),
            e("edge_friction", "combined_edge", BETWEEN, friction_coefficient=0.02, velocity_scale_m_s=1.5e-3,
              spring=spring),
            e("quadratic_damping", "combined_quadratic", BETWEEN, c2_n_s2_per_m2=100.0)]


def _drake(model):
    return build_rig_diagram(model, export_excitation_input=True, log_signals=())


def _drake_derivatives(built, excitation, q, v, z=None):
    """The bodies' (q', v') and the internal states' z' of the Drake diagram at a state."""
    ctx = built.diagram.CreateDefaultContext()
    built.diagram.get_input_port(0).FixValue(ctx, np.array([excitation[0], excitation[1], 0.0]))
    built.plant.GetMyMutableContextFromRoot(ctx).SetContinuousState(np.concatenate([q, v]))
    if z is not None:
        built.forces.GetMyMutableContextFromRoot(ctx).SetContinuousState(np.asarray(z, float))
    body = built.plant.EvalTimeDerivatives(built.plant.GetMyContextFromRoot(ctx)).CopyToVector()
    if z is None:
        return body
    return body, built.forces.EvalTimeDerivatives(built.forces.GetMyContextFromRoot(ctx)).CopyToVector()


def _isolator_case(stack):
    mass = 9.0
    model = isolator("isolator", mass, [DiskStackElement.from_stack("stack", BETWEEN, stack)] + _dampers())
    return _drake(model), NetworkModel(model)


def _linear_case():
    k, mass = 24e3, 10.7
    spring = make_element("linear_spring", "spring", BETWEEN, stiffness_n_per_m=k)
    model = isolator("linear spring", mass, [spring] + _dampers("spring"))
    return _drake(model), NetworkModel(model)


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
    mass equals the Drake rig's (its ElementForces with every damper element) and its partials equal
    central differences of the Drake derivatives."""
    built, model = _linear_case() if case == "linear spring" else _isolator_case(STACKS[case])
    lo, hi = REGIONS[region][case]
    if region == "inside":
        flat = 1.2e-3 if case == "linear spring" else sum(d.cone_height_m for d in STACKS[case].disks)
        lo, hi = lo * flat, hi * flat
    mass = model.mass_kg
    for _ in range(12):
        xb, vb = RNG.uniform(-2e-4, 2e-4), RNG.uniform(-0.02, 0.02)
        D = RNG.uniform(lo, hi)
        if region == "past a seat":  # the physics layer's own split: a disk is on its seat here
            st, _ = STACKS[case].track_state(D)
            assert any(s > d.stop_deflection_m for s, d in zip(st.disk_deflections_m, STACKS[case].disks))
        x, v = xb - D, RNG.uniform(-0.02, 0.02)
        deriv = _drake_derivatives(built, (xb, vb), [x], [v])
        fs = model.forces(np.array([[x]]), np.array([[v]]), np.array([xb]), np.array([vb]))
        a = fs.force[0, 0] / mass
        # node solved to 1e-9 of the force scale
        assert abs(a - deriv[1]) <= 1e-8 * max(9.81, abs(deriv[1])), (case, region, a, deriv[1])
        if region == "lifted off":  # free flight: gravity and the rate-law dampers only (no stack force)
            Dd = np.array([vb - v])
            f_dampers = sum(float(e.force_and_partials(np.array([D]), Dd, F_ref=np.zeros(1))[0][0])
                            for e in model.model.elements if e.ROLE == "damper")
            assert abs(a - (f_dampers / mass - 9.81)) < 1e-9
        # partials against central differences of the Drake derivative
        h = 1e-9
        for val, (dx, dv, dxb, dvb) in ((fs.d_q[0, 0, 0], (h, 0, 0, 0)), (fs.d_qdot[0, 0, 0], (0, h, 0, 0)),
                                        (fs.d_xb[0, 0], (0, 0, h, 0)), (fs.d_vb[0, 0], (0, 0, 0, h))):
            up = _drake_derivatives(built, (xb + dxb, vb + dvb), [x + dx], [v + dv])[1]
            dn = _drake_derivatives(built, (xb - dxb, vb - dvb), [x - dx], [v - dv])[1]
            fd = (up - dn) / (2 * h) * mass
            assert abs(val - fd) <= 1e-4 * max(abs(fd), 1.0) + 1e-3, (case, region, val, fd)


# ---------------------------------------------------------------- every element type, in a network
M_MASS, M_FRAME = 6.0, 2.5
NET = ("mass", "frame")
H_Q, H_V, H_Z = 1e-9, 1e-7, 1e-10


def _seed_stack(between):
    return load_model("seed-000").element("stack").renamed(between=between)


def _oblique(between):
    return load_model("dmax", constant_motion_ratio=True).element("suspension").renamed(between=between)


def _end_stops(between):
    return load_model("dmax").element("end_stops").renamed(between=between)


# type -> (the element(s) under test between the two bodies (the first is the one named by the case),
#          compression range (m), rate range (m/s)) -- ranges where the law is smooth
ELEMENT_CASES = {
    "viscous": (lambda b: [make_element("viscous", "e", b, c_n_s_per_m=80.0)], (-1e-3, 1e-3), (-0.05, 0.05)),
    "linear_spring": (lambda b: [make_element("linear_spring", "e", b, stiffness_n_per_m=3e4,
                                              preload_compression_m=1e-3)], (-1e-3, 1e-3), (-0.05, 0.05)),
    "polynomial_spring": (lambda b: [make_element("polynomial_spring", "e", b, stiffness_n_per_m=2e4,
                                                  k2_n_per_m2=3e6, k3_n_per_m3=-4e9)], (-2e-3, 2e-3), (-0.05, 0.05)),
    "coulomb": (lambda b: [make_element("coulomb", "e", b, friction_force_n=1.5, velocity_scale_m_s=2e-3)],
                (-1e-3, 1e-3), (-0.01, 0.01)),
    "quadratic_damping": (lambda b: [make_element("quadratic_damping", "e", b, c2_n_s2_per_m2=300.0)],
                          (-1e-3, 1e-3), (0.005, 0.05)),
    "edge_friction": (lambda b: [make_element("edge_friction", "e", b, friction_coefficient=0.05,
                                              velocity_scale_m_s=2e-3, spring="ref"),
                                 make_element("polynomial_spring", "ref", b, stiffness_n_per_m=2e4,
                                              k3_n_per_m3=5e9)], (0.2e-3, 2e-3), (-0.01, 0.01)),
    "edge_friction on a disk stack": (lambda b: [make_element("edge_friction", "e", b, friction_coefficient=0.04,
                                                              velocity_scale_m_s=1e-3, spring="stack"),
                                                 _seed_stack(b)], (0.2e-3, 1.3e-3), (-0.01, 0.01)),
    "oblique_spring": (lambda b: [_oblique(b)], (-0.04, 0.04), (-0.1, 0.1)),
    "linkage_strut": (lambda b: [load_model("dmax").element("suspension").renamed(between=b)], (-0.04, 0.04),
                      (-0.1, 0.1)),
    "linkage_strut damper": (lambda b: [load_model("traditional").element("strut_damper").renamed(between=b)],
                             (-0.04, 0.04), (-0.1, 0.1)),
    "end_stops": (lambda b: [_end_stops(b)], (0.05, 0.07), (-0.1, 0.1)),  # in bump contact
    "end_stops in rebound": (lambda b: [_end_stops(b)], (-0.07, -0.05), (-0.1, 0.1)),
    "tyre": (lambda b: [make_element("tyre", "e", b, stiffness_n_per_m=2e5, damping_n_s_per_m=150.0,
                                     preload_compression_m=5e-3, smoothing_n=1e-3)], (-2e-3, 2e-3), (-0.05, 0.05)),
    "disk_stack": (lambda b: [_seed_stack(b)], (0.1e-3, 1.3e-3), (-0.05, 0.05)),
    "bouc_wen": (lambda b: [make_element("bouc_wen", "e", b, stiffness_n_per_m=2e4, alpha=0.1,
                                         yield_displacement_m=5e-5, shape_fraction=0.6, exponent=1.0)],
                 (-1e-3, 1e-3), (-0.05, 0.05)),
    "bouc_wen n 2": (lambda b: [make_element("bouc_wen", "e", b, stiffness_n_per_m=2e4, alpha=0.0,
                                             yield_displacement_m=5e-5, shape_fraction=0.3, exponent=2.0)],
                     (-1e-3, 1e-3), (-0.05, 0.05)),
    "maxwell": (lambda b: [make_element("maxwell", "e", b, stiffness_n_per_m=1e4, c_n_s_per_m=60.0)],
                (-1e-3, 1e-3), (-0.05, 0.05)),
}


def _network(case, between=NET):
    """The mass on the element(s) under test, on a frame body on a mount (linear spring + dashpot) to
    the base, with a dashpot from the frame to ground: every kind of node pair."""
    make, _, _ = ELEMENT_CASES[case]
    elements = make(between) + [make_element("linear_spring", "mount", ("frame", "base"), stiffness_n_per_m=1e5),
                                 make_element("viscous", "mount_damper", ("frame", "base"), c_n_s_per_m=40.0),
                                 make_element("viscous", "air", ("frame", "ground"), c_n_s_per_m=3.0)]
    if "frame" not in between:
        elements.append(make_element("linear_spring", "guide", ("mass", "frame"), stiffness_n_per_m=5e3))
    sensors = (Sensor("base_accelerometer", "base"), Sensor("mass_accelerometer", "mass"))
    return RigModel(f"net {case}", (Body("mass", M_MASS), Body("frame", M_FRAME)), tuple(elements), Excitation("base"),
                    sensors, ("base_accelerometer", "mass_accelerometer"))


def _states(case, n_samples, between=NET):
    """Samples (q, qdot, xb, vb) of the network with the element's compression and rate in its range."""
    _, (d_lo, d_hi), (r_lo, r_hi) = ELEMENT_CASES[case]
    D = RNG.uniform(d_lo, d_hi, n_samples)
    Dd = RNG.uniform(r_lo, r_hi, n_samples)
    if r_lo > 0:  # a range away from 0 (quadratic damping's kink): either sign
        Dd = Dd * RNG.choice([-1.0, 1.0], n_samples)
    xb, vb = RNG.uniform(-1e-3, 1e-3, n_samples), RNG.uniform(-0.05, 0.05, n_samples)
    x_frame, v_frame = RNG.uniform(-2e-3, 2e-3, n_samples), RNG.uniform(-0.05, 0.05, n_samples)
    top, bottom = between  # D = x_bottom - x_top
    pos = {"frame": x_frame, "base": xb, "ground": np.zeros(n_samples)}
    vel = {"frame": v_frame, "base": vb, "ground": np.zeros(n_samples)}
    if top == "mass":
        x_mass, v_mass = pos[bottom] - D, vel[bottom] - Dd
    else:
        x_mass, v_mass = pos[top] + D, vel[top] + Dd
    return np.column_stack([x_mass, x_frame]), np.column_stack([v_mass, v_frame]), xb, vb


def _z_samples(model, n_samples):
    return RNG.uniform(-4e-5, 4e-5, (n_samples, model.n_internal)) if model.n_internal else None


CASES = [(c, NET) for c in ELEMENT_CASES] + [(c, b) for c in ("viscous", "disk_stack", "bouc_wen", "tyre")
                                              for b in (("mass", "base"), ("base", "mass"), ("mass", "ground"))]


@pytest.mark.parametrize("case,between", CASES)
def test_network_forces_equal_the_drake_force_system(case, between):
    """For every element type, between two bodies, a body and the base (either way round) and a body and
    ground, the network's forces on both bodies equal the Drake rig's derivatives (M a + M g), and its
    internal rates equal the Drake force system's z'."""
    rig = _network(case, between)
    model, built = NetworkModel(rig), _drake(rig)
    q, qd, xb, vb = _states(case, 6, between)
    z = _z_samples(model, 6)
    fs = model.forces(q, qd, xb, vb, z) if z is not None else model.forces(q, qd, xb, vb)
    rates = model.internal_rates(q, qd, xb, vb, z) if z is not None else None
    M = np.diag(model.mass_matrix)
    for j in range(6):
        got = _drake_derivatives(built, (xb[j], vb[j]), q[j], qd[j], None if z is None else z[j])
        body, zdot = got if z is not None else (got, None)
        expected = body[2:] * M
        scale = max(1.0, float(np.max(np.abs(expected))))
        assert np.max(np.abs(fs.force[j] - expected)) <= 1e-9 * scale, (case, between, fs.force[j], expected)
        if z is not None:
            assert np.max(np.abs(rates.rate[j] - zdot)) <= 1e-12 + 1e-9 * np.max(np.abs(zdot))


def _central(fun, x, h):
    """Central differences of fun (returns (N, m) arrays) in each column of x (N, k): (N, m, k)."""
    cols = []
    for k in range(x.shape[1]):
        e = np.zeros_like(x)
        e[:, k] = h
        cols.append((fun(x + e) - fun(x - e)) / (2 * h))
    return np.stack(cols, axis=-1)


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)) if np.max(np.abs(b)) > 0 else \
        float(np.max(np.abs(a)))


@pytest.mark.parametrize("case,between", CASES)
def test_network_partials_equal_central_differences(case, between):
    """d_q, d_qdot, d_xb, d_vb (and d_z, and every partial of the internal rates) of NetworkModel.forces
    equal central differences of its own forces to 1e-6 relative (max norm of each block), for every
    element type with a smooth law, in the region where it is smooth."""
    model = NetworkModel(_network(case, between))
    N = 8
    q, qd, xb, vb = _states(case, N, between)
    z = _z_samples(model, N)

    def F(q_=q, qd_=qd, xb_=xb, vb_=vb, z_=z):
        return (model.forces(q_, qd_, xb_, vb_, z_) if z is not None else model.forces(q_, qd_, xb_, vb_)).force

    fs = model.forces(q, qd, xb, vb, z) if z is not None else model.forces(q, qd, xb, vb)
    checks = [("d_q", fs.d_q, _central(lambda x: F(q_=x), q, H_Q)),
              ("d_qdot", fs.d_qdot, _central(lambda x: F(qd_=x), qd, H_V)),
              ("d_xb", fs.d_xb, _central(lambda x: F(xb_=x[:, 0]), xb[:, None], H_Q)[..., 0]),
              ("d_vb", fs.d_vb, _central(lambda x: F(vb_=x[:, 0]), vb[:, None], H_V)[..., 0])]
    if z is not None:
        checks.append(("d_z", fs.d_z, _central(lambda x: F(z_=x), z, H_Z)))

        def G(q_=q, qd_=qd, xb_=xb, vb_=vb, z_=z):
            return model.internal_rates(q_, qd_, xb_, vb_, z_).rate

        gs = model.internal_rates(q, qd, xb, vb, z)
        checks += [("rate d_q", gs.d_q, _central(lambda x: G(q_=x), q, H_Q)),
                   ("rate d_qdot", gs.d_qdot, _central(lambda x: G(qd_=x), qd, H_V)),
                   ("rate d_z", gs.d_z, _central(lambda x: G(z_=x), z, H_Z)),
                   ("rate d_xb", gs.d_xb, _central(lambda x: G(xb_=x[:, 0]), xb[:, None], H_Q)[..., 0]),
                   ("rate d_vb", gs.d_vb, _central(lambda x: G(vb_=x[:, 0]), vb[:, None], H_V)[..., 0])]
    for name, analytic, fd in checks:
        assert analytic.shape == fd.shape, (name, analytic.shape, fd.shape)
        assert _rel(analytic, fd) < 1e-6, (case, between, name, _rel(analytic, fd))


def test_every_registered_element_type_is_covered():
    covered = {ELEMENT_CASES[c][0](NET)[0].TYPE for c in ELEMENT_CASES}
    assert covered == set(element_types())


# ---------------------------------------------------------------- a two-body network: the linear closed form
def _two_mass_model():
    """Seed 000's stack and damper under the 10.7 kg mass on a 4 kg frame, the frame on a mount (linear spring
    150 N/mm + dashpot 0.3 N s/mm) to the base."""
    seed = load_model("seed-000", mass_kg=10.7)
    stack = seed.element("stack").renamed(between=("mass", "frame"))
    damper = seed.element("damper").renamed(between=("mass", "frame"))
    mount = make_element("linear_spring", "mount", ("frame", "base"), stiffness_n_per_m=150e3)
    mount_damper = make_element("viscous", "mount_damper", ("frame", "base"), c_n_s_per_m=300.0)
    sensors = (Sensor("base_accelerometer", "base"), Sensor("mass_accelerometer", "mass"),
               Sensor("frame_accelerometer", "frame"))
    return RigModel("two-mass", (Body("mass", 10.7), Body("frame", 4.0)), (stack, damper, mount, mount_damper),
                    Excitation("base"), sensors, ("base_accelerometer", "mass_accelerometer"))


@pytest.mark.parametrize("output", ["mass_accelerometer", "frame_accelerometer"])
def test_two_body_network_at_small_amplitude_equals_the_linear_closed_form(output):
    """At 0.01 um the HB first harmonic of the two-body network equals the linear 2-DOF transmissibility
    (K - w^2 M + i w C) X = (k_m + i w c_m) U e_frame, with the stack's tangent stiffness at its static
    compression from the physics layer (two identical disks: s_i = D/2, k = k_disk(D/2) / 2), to 1e-6
    relative in magnitude and 1e-6 rad in phase."""
    rig = _two_mass_model().with_(transmissibility=("base_accelerometer", output))
    seed_stack = rig.element("stack").stack
    m1, m2, g = 10.7, 4.0, 9.81
    D0 = seed_stack.stable_equilibria_for_load(m1 * g)[0].total_deflection_m
    disk = seed_stack.disks[0]
    k1 = disk.stiffness_n_per_m(D0 / 2) / 2
    c1, k2, c2 = rig.element("damper").value("c_n_s_per_m"), 150e3, 300.0
    freqs = [3.0, 7.0, 12.0, 25.0, 45.0]
    rows = hbm_sweep_rows(rig, freqs, 1e-8, n_harmonics=3, time_domain_fallback=False)
    i = 0 if output == "mass_accelerometer" else 1
    M = np.diag([m1, m2])
    K = np.array([[k1, -k1], [-k1, k1 + k2]])
    C = np.array([[c1, -c1], [-c1, c1 + c2]])
    for r in rows:
        w = 2 * math.pi * r["frequency_hz"]
        X = np.linalg.solve(K - w * w * M + 1j * w * C, np.array([0.0, k2 + 1j * w * c2]))
        T = X[i]
        assert abs(10 ** (r["transmissibility_db"]["first_harmonic"] / 20) / abs(T) - 1) < 1e-6, (r["frequency_hz"],)
        dphi = math.radians(r["phase_deg"]) - math.atan2(T.imag, T.real)
        assert abs(math.remainder(dphi, 2 * math.pi)) < 1e-6, (r["frequency_hz"], dphi)
        assert r["stability"] == "stable"


def test_the_shipped_two_mass_isolator_builds_and_its_static_state_balances():
    model = hb_model(load_model("two-mass-isolator"))
    q0 = model.static_state()[None, :]
    fs = model.forces(q0, np.zeros_like(q0), np.zeros(1), np.zeros(1))
    assert model.n_dof == 2 and np.max(np.abs(fs.force)) < 1e-8 * 14.7 * 9.81


# ---------------------------------------------------------------- quarter car
@pytest.mark.parametrize("name", ["dmax", "traditional", "paper"])
def test_quarter_car_forces_equal_drake_derivatives(name):
    """Hub-driven (the wheel's motion prescribed, seed 001 Sec. 6) and road-driven: the network's forces
    equal the Drake rig's derivatives; the smoothed tyre equals the rig's hard contact within
    eps^2 / (4 |u|), in contact or lifted off."""
    rig = load_model(name)
    hub_rig = rig.with_prescribed_body("unsprung")
    hub, road = NetworkModel(hub_rig), NetworkModel(rig)
    hub_drake, road_drake = _drake(hub_rig), _drake(rig)
    ms, mu = rig.masses_kg
    tyre = rig.element("tyre")
    kt, _, c0, eps = tyre.values
    for _ in range(10):
        y, vy = RNG.uniform(-0.03, 0.03), RNG.uniform(-0.3, 0.3)
        zs, vs = RNG.uniform(-0.03, 0.03), RNG.uniform(-0.3, 0.3)
        a = _drake_derivatives(hub_drake, (y, vy), [zs], [vs])[1]
        fs = hub.forces(np.array([[zs]]), np.array([[vs]]), np.array([y]), np.array([vy]))
        assert abs(fs.force[0, 0] / ms - a) < 1e-9 * max(1.0, abs(a))
        zu, vu = RNG.uniform(-0.01, 0.01), RNG.uniform(-0.3, 0.3)
        d = _drake_derivatives(road_drake, (y, vy), [zs, zu], [vs, vu])
        fs = road.forces(np.array([[zs, zu]]), np.array([[vs, vu]]), np.array([y]), np.array([vy]))
        acc = fs.force[0] / np.array([ms, mu])
        u = kt * (c0 + y - zu)
        tol = 1.01 * eps ** 2 / (4 * abs(u)) / mu  # in contact or lifted off
        assert abs(acc[0] - d[2]) < 1e-9 * max(1.0, abs(d[2]))
        assert abs(acc[1] - d[3]) < tol + 1e-9 * abs(d[3])


def test_quarter_car_signals_keep_their_labels():
    rig = load_model("dmax")
    hub, road = hb_model(rig, excitation="hub"), hb_model(rig, excitation="road")
    assert (hub.input_signal.source, hub.input_signal.name, hub.output_signal.name) == \
        ("excitation", "wheel_displacement", "chassis_displacement")
    assert (road.input_signal.source, road.input_signal.index, road.output_signal.index) == ("dof", 1, 0)
    acc = hb_model(rig, excitation="hub", signal="acceleration")
    assert (acc.input_signal.name, acc.output_signal.name, acc.output_signal.derivative) == \
        ("wheel_acceleration", "chassis_acceleration", 2)
    assert signal_label(rig.sensor("chassis_accelerometer")) == "chassis_acceleration"
    seed = hb_model(load_model("seed-000"))
    assert (seed.input_signal.name, seed.output_signal.name) == ("base_acc_m_s2", "mass_acc_m_s2")
    with pytest.raises(InputError, match="not a quarter car"):
        hb_model(load_model("seed-000"), excitation="hub")


# ---------------------------------------------------------------- the stack's node along an orbit
def test_node_snap_is_flagged_for_the_time_domain():
    """A stack whose top disk has a negative-stiffness band (h/t 2.6, README example) driven through
    it: the node snaps, the orbit is flagged for the time-domain fallback."""
    top = ConedDisk.from_mm(34.5, 22.4, 0.5, 1.3, 200)
    stack = DiskStack([top, ConedDisk.from_mm(34.5, 22.4, 0.5, 0.4, 200)])
    model = NetworkModel(isolator("snap", 10.0, [DiskStackElement.from_stack("stack", BETWEEN, stack)]))
    tau = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    D = 1.4e-3 + 1.1e-3 * np.sin(tau)  # sweeps the stack through its snap-through fold and back
    check = model.check_orbit((-D)[:, None], np.zeros((64, 1)), np.zeros(64), np.zeros(64))
    assert check.fallback and any("snap" in w for w in check.warnings)
    small = 1.1e-4 + 0.5e-4 * np.sin(tau)  # a small orbit on one branch: no snap
    ok = model.check_orbit((-small)[:, None], np.zeros((64, 1)), np.zeros(64), np.zeros(64))
    assert not ok.fallback


@pytest.mark.parametrize("case", ["two different disks", "three different disks"])
def test_vectorised_split_equals_the_physics_layer_per_sample(case):
    """The stack element's node solve over an array of compressions (inside, past a seat stop, near the
    seats), as the network model evaluates it, equals ``DiskStack.track_state`` sample by sample, and
    its force ``stack_force_on_mass_n`` of the bonded force: 0 for D <= 0."""
    stack = STACKS[case]
    element = NetworkModel(isolator("split", 9.0, [DiskStackElement.from_stack("stack", BETWEEN, stack)])).elements[0]
    hi = REGIONS["past a seat"][case][1]
    D = np.linspace(-0.2e-3, hi, 41)
    s, ok = element.orbit_split(D)
    F, _, _ = element.orbit_force_and_stiffness(D)
    assert np.all(ok)
    for Dj, sj, Fj in zip(D, s, F):
        st, _ = stack.track_state(float(Dj))
        assert np.max(np.abs(sj - st.disk_deflections_m)) < 1e-9 * stack.disks[0].cone_height_m, (Dj, sj)
        assert Fj == (0.0 if Dj <= 0 else pytest.approx(st.force_n, rel=1e-9))
    assert np.any(s > np.array([d.stop_deflection_m for d in stack.disks]))  # the array does reach past a seat


# ---------------------------------------------------------------- refusals and sensor terms
class _Opaque(Element):
    """An element with a scalar law only (no array form, no partials)."""

    TYPE = "opaque_test_element"
    PARAMETERS = (Parameter("stiffness_n_per_m", "N/m", low=0.0),)

    def force(self, ops, p, D, Ddot, z=None, F_ref=None):
        if not np.isscalar(D):
            raise NotImplementedError("scalar law only")
        return p[0] * D


def test_an_element_harmonic_balance_cannot_represent_is_refused_by_name_and_type():
    seed = load_model("seed-000")
    rig = seed.with_element(_Opaque("mystery", BETWEEN, {"stiffness_n_per_m": 10.0}))
    with pytest.raises(InputError, match="element 'mystery' of type 'opaque_test_element'"):
        hb_model(rig)


def test_sensor_gain_and_delay_are_applied_to_the_rows():
    """The output sensor reads 1.07 x the mass acceleration 3 ms late, the input 0.98 x: every
    transmissibility moves by 20 log10(1.07 / 0.98) dB, the phase by -360 f 3 ms, the signals' first
    harmonics by their gains; the rows say so."""
    seed = load_model("seed-000", mass_kg=11.2, c_n_s_per_m=200.0)
    plain_rows = hbm_sweep_rows(seed, [5.0, 15.0], 0.25e-3, time_domain_fallback=False)
    rig = seed.with_sensor_term("mass_accelerometer", SensorGain({"gain": 1.07})) \
        .with_sensor_term("mass_accelerometer", SensorDelay({"delay_s": 3e-3})) \
        .with_sensor_term("base_accelerometer", SensorGain({"gain": 0.98}))
    rows = hbm_sweep_rows(rig, [5.0, 15.0], 0.25e-3, time_domain_fallback=False)
    for r, p in zip(rows, plain_rows):
        for k in ("first_harmonic", "peak_to_peak", "rms"):
            shifted = p["transmissibility_db"][k] + 20 * math.log10(1.07 / 0.98)
            assert r["transmissibility_db"][k] == pytest.approx(shifted, abs=1e-12)
        lag = math.remainder(r["phase_deg"] - p["phase_deg"] + 360.0 * r["frequency_hz"] * 3e-3, 360.0)
        assert abs(lag) < 1e-9
        assert r["output_first_harmonic_m_s2"] == pytest.approx(1.07 * p["output_first_harmonic_m_s2"], rel=1e-12)
        assert r["input_first_harmonic_m_s2"] == pytest.approx(0.98 * p["input_first_harmonic_m_s2"], rel=1e-12)
        assert r["sensor_terms"]["output"] == {"sensor": "mass_accelerometer", "gain": 1.07, "delay_s": 3e-3}
        assert "sensor_terms" not in p


def test_a_sensor_term_harmonic_balance_cannot_apply_is_refused():
    class Squash(SensorGain):
        TYPE = "squash_test_term"

    seed = load_model("seed-000")
    rig = seed.with_sensor(Sensor("mass_accelerometer", "mass", "acceleration", (Squash({"gain": 2.0}),)))
    with pytest.raises(InputError, match="squash_test_term"):
        hb_model(rig)


@pytest.mark.parametrize("case", list(ELEMENT_CASES))
def test_force_and_partials_equals_force_and_partials_separately(case):
    """The network model calls ``Element.force_and_partials`` (elements may fuse the two, e.g. the end
    stops skip an orbit that touches no stop): the same floats as ``force`` and ``partials``, inside and
    outside the element's smooth range."""
    make, (d_lo, d_hi), (r_lo, r_hi) = ELEMENT_CASES[case]
    elements = make(NET)
    e = elements[0]
    span = d_hi - d_lo
    for D in (RNG.uniform(d_lo, d_hi, 16), RNG.uniform(d_lo - 2 * span, d_hi + 2 * span, 16), np.zeros(4)):
        Dd = RNG.uniform(-max(abs(r_lo), abs(r_hi)), max(abs(r_lo), abs(r_hi)), D.size)
        z = RNG.uniform(-4e-5, 4e-5, (e.N_STATES, D.size)) if e.N_STATES else None
        F_ref = elements[1].force_and_partials(D, Dd)[0] if e.REFERENCE else None
        F, p = e.force_and_partials(D, Dd, z, F_ref)
        assert np.array_equal(F, e.force(ARRAY, e.values, D, Dd, z, F_ref))
        separate = e.partials(e.values, D, Dd, z, F_ref)
        assert set(p) == set(separate) and all(np.array_equal(p[k], separate[k]) for k in p)


def test_the_bouc_wen_isolator_by_harmonic_balance_equals_the_drake_stepped_sine():
    """The shipped bouc-wen-isolator (seed 000's stack with a Bouc-Wen element: one internal state,
    balanced as the first-order equation it is): the HB rows at 3, 5 and 30 Hz (stable, converged in H)
    equal the Drake stepped sine of the same model within 0.05 dB, all three definitions."""
    rig = load_model("bouc-wen-isolator")
    assert hb_model(rig).n_internal == 1
    freqs = [3.0, 5.0, 30.0]
    rows = hbm_sweep_rows(rig, freqs, 0.25e-3, n_harmonics=15, time_domain_fallback=False)  # z saturates sharply
    td = stepped_sine_sweep(harmonic_rig(rig), freqs, 0.25e-3).as_dicts()
    for r, t in zip(rows, td):
        assert r["stability"] == "stable" and r["converged_in_h"]
        for k in ("first_harmonic", "peak_to_peak", "rms"):
            assert abs(r["transmissibility_db"][k] - t["transmissibility_db"][k]) < 0.05, (r["frequency_hz"], k)
