"""Series stacks: node solution, enumeration, stability, statics (seed digest numbers)."""

import math

import numpy as np
import pytest

from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack, NoEquilibriumError

G = 9.81


def seed_disk(h_over_t=1.41, form="seed"):
    return ConedDisk.from_mm(34.5, 22.4, 0.5, 0.5 * h_over_t, 200.0, 0.3, form)


# Seed digest table: mass -> (static stack deflection mm, tangent stiffness N/mm, f_n Hz)
DIGEST = {10.7: (0.956, 24.53, 7.620), 11.0: (1.136, 9.37, 4.64), 11.1: (1.408, 0.70, 1.26),
          11.2: (1.684, 9.34, 4.60)}


@pytest.mark.parametrize("mass", sorted(DIGEST))
def test_seed_stack_equilibrium_matches_digest(mass):
    stack = DiskStack([seed_disk(), seed_disk()])
    (state,) = stack.stable_equilibria_for_load(mass * G)
    deflection_mm, k_n_per_mm, fn = DIGEST[mass]
    assert state.total_deflection_m * 1e3 == pytest.approx(deflection_mm, abs=1.5e-3)
    assert state.stack_stiffness_n_per_m * 1e-3 == pytest.approx(k_n_per_mm, rel=0.01)
    assert math.sqrt(state.stack_stiffness_n_per_m / mass) / (2 * math.pi) == pytest.approx(fn, rel=0.01)


def test_identical_disks_share_the_deflection_equally():
    stack = DiskStack([seed_disk(), seed_disk()])
    for D in np.linspace(0.1e-3, 2.0e-3, 7):
        (state,) = stack.enumerate_states(D)
        assert state.disk_deflections_m[0] == pytest.approx(state.disk_deflections_m[1], rel=1e-9)


def test_force_equality_holds_in_every_enumerated_state():
    stack = DiskStack([seed_disk(1.9, "din"), seed_disk(1.2, "din")])
    for D in np.linspace(0.0, 2.4e-3, 25):
        for st in stack.enumerate_states(D):
            f = [d.force_n(s) for d, s in zip(stack.disks, st.disk_deflections_m)]
            assert f[0] == pytest.approx(f[1], rel=1e-8, abs=1e-8)
            assert sum(st.disk_deflections_m) == pytest.approx(D, abs=1e-15)


def test_three_solutions_when_one_disk_has_a_negative_stiffness_band():
    # h/t = 1.9 > sqrt(2): both disks have a falling branch; about flat the equal split
    # is unstable and two asymmetric splits exist (digest: "one disk snaps ahead").
    stack = DiskStack([seed_disk(1.9, "din"), seed_disk(1.9, "din")])
    counts = [len(stack.enumerate_states(D)) for D in np.linspace(0.2e-3, 2.0e-3, 50)]
    assert max(counts) == 3
    states = max((stack.enumerate_states(D) for D in np.linspace(0.2e-3, 2.0e-3, 50)), key=len)
    kinds = sorted(st.internally_stable for st in states)
    assert kinds == [False, True, True]  # two stable splits separated by an unstable one


def test_general_n_enumeration_agrees_with_two_disk_cubic():
    # The force-parametrised enumeration (used for N > 2) must find exactly the roots
    # of the two-disk cubic when it is applied to a two-disk stack.
    stack = DiskStack([seed_disk(1.9, "din"), seed_disk(1.8, "din")])
    for D in np.linspace(0.3e-3, 2.4e-3, 12):
        exact = sorted(st.disk_deflections_m[1] for st in stack.enumerate_states(D))
        by_force = sorted(st.disk_deflections_m[1] for st in stack._enumerate_by_force(D))
        assert len(by_force) == len(exact)
        np.testing.assert_allclose(by_force, exact, atol=1e-12)


def test_three_disk_states_satisfy_force_equality():
    stack = DiskStack([seed_disk(1.9, "din"), seed_disk(1.0, "din"), seed_disk(1.2, "din")])
    for D in np.linspace(0.3e-3, 2.4e-3, 8):
        states = stack.enumerate_states(D)
        assert states
        for st in states:
            f = [d.force_n(s) for d, s in zip(stack.disks, st.disk_deflections_m)]
            assert max(f) - min(f) < 1e-7 * max(1.0, abs(f[0]))
            assert sum(st.disk_deflections_m) == pytest.approx(D, abs=1e-15)


def test_quasi_static_path_shows_snap_through_hysteresis():
    # Top disk h/t 2.6 on a soft bottom disk: S-shaped split branch with two folds.
    stack = DiskStack([seed_disk(2.6, "din"), seed_disk(0.8, "din")])
    D = np.linspace(0.0, 2.86e-3, 400)
    up = stack.track_path(D)
    down = stack.track_path(D[::-1])[::-1]
    f_up = np.array([s.force_n for s in up])
    f_down = np.array([s.force_n for s in down])
    assert np.max(np.abs(f_up - f_down)) > 1.0  # N: loading and unloading paths differ
    assert all(s.internally_stable for s in up + down)
    snaps_up = [d for d, prev in zip(D[1:], up[:-1])
                if stack.track_state(d, prev.disk_deflections_m)[1]]
    assert snaps_up  # the loading path snaps at its fold


def test_dead_load_stability_needs_positive_stiffness_in_every_disk():
    stack = DiskStack([seed_disk(2.2, "din"), seed_disk(1.0, "din")])
    for F in np.linspace(20.0, 200.0, 10):
        for st in stack.equilibria_for_load(F):
            assert st.stable_under_dead_load == all(k > 0 for k in st.disk_stiffnesses_n_per_m)


def test_equilibria_for_load_enumerates_all_and_classifies():
    disk = seed_disk(2.0, "din")
    stack = DiskStack([disk, disk])
    # a force inside the single disk's falling band: 3 roots per disk -> 9 combinations
    s_turn = disk.stationary_deflections_m()
    F = 0.5 * (disk.force_n(s_turn[0]) + disk.force_n(s_turn[1]))
    states = stack.equilibria_for_load(F)
    assert len(states) == 9  # every combination of the three roots of each disk
    assert sum(st.stable_under_dead_load for st in states) == 4  # both disks on rising branches


def test_load_beyond_capacity_raises_naming_the_load():
    stack = DiskStack([seed_disk(), seed_disk()])
    with pytest.raises(NoEquilibriumError, match="load 2000"):
        stack.stable_equilibria_for_load(2000.0)


def test_qzs_band_of_the_seed_stack_contains_flat():
    stack = DiskStack([seed_disk(), seed_disk()])
    bands = stack.qzs_band(threshold_n_per_m=2e3)
    flat = 2 * 0.705e-3
    assert any(lo <= flat <= hi for b in bands for lo, hi in [b["deflection_m"]])


def test_force_deflection_branches_cover_the_curve():
    stack = DiskStack([seed_disk(), seed_disk()])
    branches = stack.force_deflection_branches(max_deflection_m=2.0e-3)
    D = np.concatenate([b["deflection_m"] for b in branches])
    F = np.concatenate([b["force_n"] for b in branches])
    d = stack.disks[0]
    np.testing.assert_allclose(F, d.force_n(D / 2), rtol=1e-9)
