"""Issue 13 points 2 and 3: a one-disk stack is a stack (every method, checked against the
disk's own law), and identical disks in the negative-stiffness band have their internally
stable splits found (checked against a brute-force search of the potential over node
positions, an independent computation)."""

import numpy as np
import pytest

from qzs_drake.analyses.linearization import linearize_disk_stack
from qzs_drake.diagrams.rig import build_rig_diagram
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack
from qzs_drake.systems.element_forces import ElementForces

from rig_models import stack_isolator

SEED_DISK = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200, force_form="seed")  # h/t 1.41: monotone
STEEP_DISK = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.9, 200, force_form="seed")  # h/t 1.8: a falling band


# ----------------------------------------------------------------- one disk
@pytest.mark.parametrize("disk", [SEED_DISK, STEEP_DISK], ids=["h/t 1.41", "h/t 1.8"])
def test_one_disk_stack_is_the_disk(disk):
    stack = DiskStack([disk])
    assert stack.has_unique_split  # no node: nothing to choose
    D = np.linspace(0.0, 1.9 * disk.cone_height_m, 41)
    path = stack.track_path(D)  # raised "max() iterable argument is empty" before
    for d, st in zip(D, path):
        assert st.disk_deflections_m == (pytest.approx(d),)
        assert st.force_n == pytest.approx(float(disk.force_n(d)), rel=1e-12, abs=1e-12)
        assert st.stack_stiffness_n_per_m == pytest.approx(float(disk.stiffness_n_per_m(d)), rel=1e-12)
        assert st.node_deflections_m == ()
    st, snapped = stack.track_state(0.8 * disk.cone_height_m, [0.1 * disk.cone_height_m])
    assert not snapped and st.force_n == pytest.approx(float(disk.force_n(0.8 * disk.cone_height_m)))
    assert stack.newton_split(1.0e-3, [0.2e-3]) == [1.0e-3]
    [only] = stack.enumerate_states(0.5e-3)
    assert only.force_n == pytest.approx(float(disk.force_n(0.5e-3)))
    # statics: the deflections where the disk's law equals the load, nothing else
    load = 0.9 * float(disk.force_n(0.3 * disk.cone_height_m))
    roots = sorted(s for s in disk.deflections_at_force_with_stop_m(load))
    eq = stack.equilibria_for_load(load)
    assert [e.total_deflection_m for e in eq] == pytest.approx(roots)
    stable = stack.stable_equilibria_for_load(load)
    assert all(disk.stiffness_n_per_m(e.total_deflection_m) > 0 for e in stable)
    # potential: the integral of the law (trapezoid on a fine grid)
    s = np.linspace(0.0, 0.6e-3, 20001)
    f = disk.force_n(s)
    assert stack.potential_energy_j(stack.state_from_disk_deflections((0.6e-3,))) == pytest.approx(
        float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(s))), rel=1e-7)
    assert stack.max_force_within_n(disk.cone_height_m) == pytest.approx(
        float(np.max(disk.force_n(np.linspace(0.0, disk.cone_height_m, 400)))), rel=1e-12)
    assert len(stack.force_deflection_branches(1.9 * disk.cone_height_m)) == (1 if disk is SEED_DISK else 3)
    band = stack.qzs_band(0.5 * float(disk.stiffness_n_per_m(0.0)))
    assert band and all(float(disk.stiffness_n_per_m(0.5 * sum(b["deflection_m"]))) < 0.5 * float(
        disk.stiffness_n_per_m(0.0)) for b in band)


def test_one_disk_plant_and_linearisation_give_the_disk_stiffness():
    model = stack_isolator(DiskStack([STEEP_DISK]), 8.0)
    forces = ElementForces(model)
    assert not forces.has_branch_state
    built = build_rig_diagram(model, log_signals=())
    ctx = built.diagram.CreateDefaultContext()
    x = built.set_static_equilibrium(ctx).positions_m[0]
    assert float(STEEP_DISK.force_n(-x)) == pytest.approx(8.0 * 9.81, rel=1e-10)
    rep = linearize_disk_stack(model)
    k = float(STEEP_DISK.stiffness_n_per_m(rep.equilibrium_deflection_mm * 1e-3))
    assert rep.tangent_stiffness_n_per_mm * 1e3 == pytest.approx(k, rel=1e-9)
    assert rep.undamped_natural_frequency_hz == pytest.approx(np.sqrt(k / 8.0) / (2 * np.pi), rel=1e-9)


def test_one_disk_harmonic_balance_matches_the_linear_model_at_small_amplitude():
    from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows

    params = stack_isolator(DiskStack([SEED_DISK]), 5.0)
    rep = linearize_disk_stack(params)
    freqs = [0.5 * rep.undamped_natural_frequency_hz, 2.0 * rep.undamped_natural_frequency_hz]
    rows = hbm_sweep_rows(params, freqs, 1e-6, "up", time_domain_fallback=False)
    lin = rep.state_space.transmissibility_db(freqs)
    for row, t_lin in zip(rows, lin):
        assert row["transmissibility_db"]["first_harmonic"] == pytest.approx(t_lin, abs=0.01)


# ----------------------------------------------- identical disks in the band
def _grid_minima(disk, D, step=2e-6):
    """Local minima of V = sum U(s_i) over the node positions (s_1, s_2; s_3 = D - s_1 - s_2)
    on a grid of ``step`` (D a multiple of it, so s_3 is on the grid too), U the trapezoid
    integral of the disk's plain law: the brute-force reference."""
    k = np.arange(-100, 876)  # s from -0.2 mm to 1.75 mm (short of the seats at 1.8 mm)
    s = k * step
    f = disk.force_n(s)
    U = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * step)])
    N = int(round(D / step))
    assert abs(N * step - D) < 1e-15
    k3 = N - k[:, None] - k[None, :]  # grid index of s_3
    inside = (k3 >= k[0]) & (k3 <= k[-1])
    V = U[:, None] + U[None, :] + np.where(inside, U[np.clip(k3 - k[0], 0, len(k) - 1)], np.inf)
    core = V[1:-1, 1:-1]
    is_min = np.isfinite(core)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di or dj:
                is_min &= core <= V[1 + di:V.shape[0] - 1 + di, 1 + dj:V.shape[1] - 1 + dj]
    out = []  # V(s1, s2) has the symmetry of the disks: equal neighbours are one minimum
    for a, b in zip(*np.nonzero(is_min)):
        if not any(abs(a - c) <= 2 and abs(b - d) <= 2 for c, d in out):
            out.append((a, b))
    return [(s[a + 1], s[b + 1]) for a, b in out]


@pytest.mark.parametrize("D_mm", [2.5, 2.9])
def test_stable_splits_of_identical_disks_in_the_band_are_the_energy_minima(D_mm):
    D = D_mm * 1e-3
    lo, hi = STEEP_DISK.stationary_deflections_m()
    assert lo < D / 3 < hi  # the symmetric split is in the falling band: unstable
    stack = DiskStack([STEEP_DISK] * 3)
    stable = [st for st in stack.enumerate_states(D) if st.internally_stable]
    minima = _grid_minima(STEEP_DISK, D)
    assert len(stable) == len(minima) == 3
    for m in minima:
        assert min(max(abs(st.disk_deflections_m[0] - m[0]), abs(st.disk_deflections_m[1] - m[1]))
                   for st in stable) < 3e-6  # within the grid's resolution
    for st in stable:  # equilibria: the same force in every disk
        forces = [float(STEEP_DISK.force_n(x)) for x in st.disk_deflections_m]
        assert max(forces) - min(forces) < 1e-9 * max(forces)
        assert sum(st.disk_deflections_m) == pytest.approx(D, rel=1e-12)
    # no history: the least-energy one; with history: the nearest one, on its own branch
    first, _ = stack.track_state(D)
    assert first in stable
    for st in stable:
        near = np.asarray(st.disk_deflections_m) + np.array([2e-6, -1e-6, -1e-6])
        got, _ = stack.track_state(D, list(near))
        assert got.disk_deflections_m == pytest.approx(st.disk_deflections_m, abs=1e-12)


@pytest.mark.parametrize("n, h_over_t", [(4, 1.42), (4, 1.46), (3, 1.48)])
def test_loading_path_of_identical_disks_above_the_zero_stiffness_ratio(n, h_over_t):
    # notebook 05's three failed designs: "no internally stable configuration" before
    disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.5 * h_over_t, 200, force_form="seed")
    stack = DiskStack([disk] * n)
    D = np.linspace(0.0, (n + 1) * disk.cone_height_m, 401)
    path = stack.track_path(D)
    for d, st in zip(D, path):
        assert st.internally_stable and sum(st.disk_deflections_m) == pytest.approx(d, abs=1e-15)
        forces = [float(disk.force_with_stop_n(x)) for x in st.disk_deflections_m]
        assert max(forces) - min(forces) <= 1e-8 * max(1.0, abs(st.force_n))
    # past the band the disks snap one by one: the path ends with every disk past flat
    assert all(x > disk.cone_height_m for x in path[-1].disk_deflections_m)


@pytest.mark.parametrize("n, h_over_t, D_mm", [(4, 1.42, 2.99531), (4, 1.46, 3.46294), (3, 1.48, 2.6492)])
def test_symmetric_split_past_the_band_is_found(n, h_over_t, D_mm):
    # the exact D of notebook 05's failures; past the falling band every disk takes D / n
    disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.5 * h_over_t, 200, force_form="seed")
    D = D_mm * 1e-3
    assert D / n > max(disk.stationary_deflections_m())  # on the rising branch past flat
    stable = [st for st in DiskStack([disk] * n).enumerate_states(D) if st.internally_stable]
    assert any(st.disk_deflections_m == pytest.approx((D / n,) * n, rel=1e-9) for st in stable)
    st, _ = DiskStack([disk] * n).track_state(D)
    assert st.force_n == pytest.approx(float(disk.force_n(D / n)), rel=1e-9)


def test_a_continuum_of_splits_at_n_cone_heights_is_sampled():
    # identical disks at D = 3 h0: the roots of P(s) = F sum to 3 h0 for every F in the
    # falling band (Vieta; the cubic is point-symmetric about flat), so every F gives a split
    stack = DiskStack([STEEP_DISK] * 3)
    D = 3 * STEEP_DISK.cone_height_m
    states = stack.enumerate_states(D)
    assert 20 < len(states) <= 6 * 16 + 27  # sampled, not thousands
    lo, hi = STEEP_DISK.stationary_deflections_m()
    for st in states:
        forces = [float(STEEP_DISK.force_n(x)) for x in st.disk_deflections_m]
        assert max(forces) - min(forces) < 1e-8 * max(forces)
        assert sum(st.disk_deflections_m) == pytest.approx(D, rel=1e-12)
    spread = [st for st in states if sorted(st.disk_deflections_m)[0] < lo < sorted(st.disk_deflections_m)[1] < hi
              < sorted(st.disk_deflections_m)[2]]
    assert len({round(st.force_n, 3) for st in spread}) >= 10  # one disk on each branch, many forces
