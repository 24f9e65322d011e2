"""The one two-disk node solver (issue 11 point 7): closed form against numpy's roots,
vectorised against scalar, invariance under scaling, implicit-function derivative, and
branch following through the folds of an S-shaped split."""

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd

from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.two_disk_node import TwoDiskNode, solve_two_disk_node


def disk(h_mm, scale=1.0, **kw):
    return ConedDisk.from_mm(34.5 * scale, 22.4 * scale, 0.5 * scale, h_mm * scale, 200.0, 0.3, "din", **kw)


PAIRS = {
    "seed-like": (disk(0.705), disk(0.705)),
    "s-shaped": (disk(1.3), disk(0.4)),
    "bistable": (disk(1.6), disk(0.9)),
}


@pytest.mark.parametrize("name", PAIRS)
def test_roots_are_the_cubic_roots_where_no_disk_is_on_its_seat(name):
    node = TwoDiskNode(*PAIRS[name])
    for D in np.linspace(0.05e-3, 2.5e-3, 60):
        ref = np.roots(node.cubic_coefficients(D))
        ref = np.sort(ref[np.abs(ref.imag) < 1e-9 * node.length_scale_m].real)
        ref = [u for u in ref if D - u <= node.top_stop_m and u <= node.bottom_stop_m]
        got = node.roots(D)
        free = [u for u in got if D - u <= node.top_stop_m and u <= node.bottom_stop_m]
        assert len(free) == len(ref)  # the others are on a seat (contact roots)
        np.testing.assert_allclose(free, ref, rtol=0, atol=1e-12 * node.length_scale_m)
        assert got  # there is always a solution
        for u in got:
            assert abs(node.residual_n(D, u)) <= 1e-9 * node.force_scale_n


@pytest.mark.parametrize("name", PAIRS)
def test_vectorised_solve_equals_scalar_select(name):
    top, bottom = PAIRS[name]
    node = TwoDiskNode(top, bottom)
    D = np.linspace(0.05e-3, 4.5e-3, 90)  # beyond both seats too
    rng = np.random.default_rng(1)
    prev = rng.uniform(0.0, 2.0e-3, D.shape)
    for p in (None, prev):
        sol = solve_two_disk_node(top, bottom, D, p)
        want = [node.select(d, None if p is None else q) for d, q in zip(D, prev if p is not None else D)]
        np.testing.assert_allclose(sol.node_deflection_m, want, rtol=0, atol=1e-13)
        np.testing.assert_allclose(sol.force_n, bottom.force_with_stop_n(np.asarray(want)), rtol=1e-12)
        assert np.all(sol.internally_stable)


@pytest.mark.parametrize("scale", [1e-3, 1e3])
def test_solution_scales_with_the_geometry(scale):
    # every length x lambda (E fixed): deflections x lambda, forces x lambda^2
    base = TwoDiskNode(disk(1.3), disk(0.4))
    big = TwoDiskNode(disk(1.3, scale), disk(0.4, scale))
    for D in np.linspace(0.1e-3, 2.5e-3, 25):
        r0, r1 = base.roots(D), big.roots(D * scale)
        assert len(r0) == len(r1)
        np.testing.assert_allclose(np.array(r1) / scale, r0, rtol=1e-9, atol=1e-15)


def test_newton_step_gives_the_implicit_function_derivative():
    top, bottom = disk(1.0), disk(0.6)
    node = TwoDiskNode(top, bottom)
    D = 1.2e-3
    u = node.select(D)
    uT = node.newton_step(AutoDiffXd(D, [1.0]), u)
    kt, kb = top.stiffness_n_per_m(D - u), bottom.stiffness_n_per_m(u)
    assert uT.value() == pytest.approx(u, abs=1e-16)
    assert uT.derivatives()[0] == pytest.approx(kt / (kt + kb), rel=1e-10)


def test_following_an_s_shaped_split_snaps_once_at_each_fold():
    # no seats, so the folds are the pure Almen-Laszlo ones (the bottom disk would sit on
    # its seat at 0.8 mm near the loading fold otherwise)
    node = TwoDiskNode(disk(1.3, stop_clearance_mm=np.inf), disk(0.4, stop_clearance_mm=np.inf))
    up = np.linspace(1.8e-3, 2.8e-3, 400)
    roots, index, _ = node.follow(up[0])
    snaps_up, snaps_down = [], []
    for D in up[1:]:
        roots, index, snapped = node.follow(D, roots, index)
        if snapped:
            snaps_up.append(D)
    for D in up[::-1][1:]:
        roots, index, snapped = node.follow(D, roots, index)
        if snapped:
            snaps_down.append(D)
    assert len(snaps_up) == 1 and len(snaps_down) == 1
    assert snaps_up[0] == pytest.approx(2.34e-3, abs=0.01e-3)  # loading fold
    assert snaps_down[0] == pytest.approx(2.14e-3, abs=0.01e-3)  # unloading fold (hysteresis)
