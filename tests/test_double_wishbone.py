"""The double-wishbone linkage (issue 19 point 1): the exact minimal-coordinate solution against hand
geometry (a parallelogram, a planar four-bar solved independently here), the motion ratio against
finite differences of the strut length, the virtual work of the linkage_strut element, the fitted
transmission against the exact solution, and the shipped corner against seed 001 Table 3."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from qzs_drake import schemas
from qzs_drake.apps.linearize import main as linearize_main
from qzs_drake.checks import ParameterError
from qzs_drake.elements.base import ARRAY
from qzs_drake.elements.linkage_strut import LinkageStrut
from qzs_drake.params.wishbone_params import load_wishbone, parse_wishbone, resolve_wishbone_file
from qzs_drake.physics.double_wishbone import DoubleWishbone, Hardpoints, LinkageError

MM = 1e-3


def _parallelogram(c=0.30, b=0.25, d=0.20, H=0.35, lean=0.0):
    """Equal parallel arms and a tie rod parallel to them: the spindle translates without turning."""
    hp5 = np.array([-0.12, c + 0.01, 0.08])
    return Hardpoints(lower_pivot=[0, 0, 0], upper_pivot=[0, 0, b], lower_ball=[0, c, 0], upper_ball=[0, c, b],
                      tie_rod_outer=hp5, tie_rod_inner=hp5 - np.array([0.0, c, 0.0]), strut_lower=[0, d, 0],
                      strut_upper=[0, d - lean, H], wheel_centre=[0, c + 0.06, 0.12], wheel_radius_m=0.3)


def test_a_parallelogram_translates_the_wheel_on_a_circle():
    """Hand geometry: z = c sin(theta), the wheel centre moves c (cos(theta) - 1) laterally, no camber,
    no toe; a vertical strut at distance d: L = sqrt(d^2 (1 - cos)^2 + (H - d sin)^2), MR(0) = d / c."""
    c, b, d, H = 0.30, 0.25, 0.20, 0.35
    link = DoubleWishbone(_parallelogram(c, b, d, H), (-0.12, 0.12))
    for theta in np.radians([-15.0, -5.0, 0.0, 3.0, 12.0]):
        pose = link.pose(theta)
        assert pose.travel_m == pytest.approx(c * math.sin(theta), abs=1e-14)
        wc = pose.points["wheel_centre"]
        assert wc[1] - (c + 0.06) == pytest.approx(c * (math.cos(theta) - 1.0), abs=1e-14)
        assert abs(pose.camber_rad) < 1e-12 and abs(pose.toe_rad) < 1e-12
        L = math.hypot(d * (1.0 - math.cos(theta)), H - d * math.sin(theta))
        assert pose.strut_length_m == pytest.approx(L, abs=1e-14)
        # MR = -dL/dz with dL/dtheta and dz/dtheta = c cos(theta) by hand
        dL = (d * d * (1.0 - math.cos(theta)) * math.sin(theta) - (H - d * math.sin(theta)) * d * math.cos(theta)) / L
        assert pose.motion_ratio == pytest.approx(-dL / (c * math.cos(theta)), rel=1e-12)
    assert link.pose(0.0).motion_ratio == pytest.approx(d / c, rel=1e-14)


def _trapezoid():
    return Hardpoints(lower_pivot=[0, 0, 0], upper_pivot=[0, 0.065, 0.21], lower_ball=[0, 0.305, 0],
                      upper_ball=[0, 0.265, 0.25], tie_rod_outer=[-0.12, 0.305, 0], tie_rod_inner=[-0.12, 0, 0],
                      strut_lower=[0, 0.24, 0], strut_upper=[0, 0.18, 0.355], wheel_centre=[0, 0.365, 0.12])


def _four_bar(theta):
    """An independent planar solution (y-z plane): HP4 where the circles about HP2 (upper arm) and HP3
    (kingpin) cross on the design side; the spindle turns by the kingpin's angle change."""
    p1, p2 = np.array([0.0, 0.0]), np.array([0.065, 0.21])
    p3_0, p4_0, wc_0 = np.array([0.305, 0.0]), np.array([0.265, 0.25]), np.array([0.365, 0.12])
    r_up, r_k = np.linalg.norm(p4_0 - p2), np.linalg.norm(p4_0 - p3_0)
    p3 = p1 + np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]]) @ (p3_0 - p1)
    dvec = p3 - p2
    dist = np.linalg.norm(dvec)
    a = (r_up ** 2 - r_k ** 2 + dist ** 2) / (2 * dist)
    h = math.sqrt(r_up ** 2 - a ** 2)
    mid = p2 + a * dvec / dist
    perp = np.array([-dvec[1], dvec[0]]) / dist
    cands = [mid + h * perp, mid - h * perp]
    p4 = min(cands, key=lambda q: np.linalg.norm(q - p4_0))
    turn = math.atan2(*(p4 - p3)[::-1]) - math.atan2(*(p4_0 - p3_0)[::-1])
    rot = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    return p3, p4, p3 + rot @ (wc_0 - p3_0), turn


@pytest.mark.parametrize("theta_deg", [-18.0, -7.0, 0.0, 4.0, 15.0])
def test_unequal_arms_equal_an_independent_four_bar_solution(theta_deg):
    """A tie rod parallel to the lower arm (HP5 behind HP3, HP6 behind HP1: no bump steer) keeps the
    spindle in the arms' plane: the 3-D solution is the planar four-bar's, and the camber is the
    spindle's turn."""
    link = DoubleWishbone(_trapezoid(), (-0.12, 0.12))
    theta = math.radians(theta_deg)
    p3, p4, wc, turn = _four_bar(theta)
    pose = link.pose(theta)
    for name, expected in (("lower_ball", p3), ("upper_ball", p4), ("wheel_centre", wc)):
        assert np.allclose(pose.points[name][1:], expected, atol=1e-13), name
        assert abs(pose.points[name][0]) < 1e-13
    assert pose.camber_rad == pytest.approx(-turn, abs=1e-12)  # the kingpin turning top-inboard: negative camber


def test_motion_ratio_equals_finite_differences_of_the_strut_length():
    link = load_wishbone("wishbone-seed001").linkage
    h = 1e-6
    for z in (-0.1, -0.05, 0.0, 0.03, 0.08, 0.12):
        fd = -(link.pose_at_travel(z + h).strut_length_m - link.pose_at_travel(z - h).strut_length_m) / (2 * h)
        assert link.motion_ratio(z) == pytest.approx(fd, abs=1e-8), z
        assert link.pose_at_travel(z).travel_m == pytest.approx(z, abs=1e-14)


def test_the_linkage_refuses_a_travel_it_cannot_reach():
    link = DoubleWishbone(_trapezoid(), (-0.12, 0.12))
    with pytest.raises(LinkageError, match="does not close"):
        link.pose(math.radians(-90.0))  # HP3 0.519 m from HP2: beyond upper arm + kingpin (0.457 m)
    with pytest.raises(LinkageError, match="outside the linkage's range"):
        link.curves([0.0, 0.2])
    with pytest.raises(LinkageError, match="travel folds back"):  # the lower arm past vertical
        DoubleWishbone(_trapezoid(), (-0.12, 0.6))


def test_the_shipped_corner_matches_seed_001_table_3():
    """Our readings of Table 3 (docs/quarter_car.md): c = |HP1 -> HP3| laterally, b = HP2 above HP1,
    b' = the strut's chassis mount above HP2; MR = 1/K_pyld = 1/1.34 at design."""
    link = load_wishbone("wishbone-seed001")
    hp = link.linkage.hardpoints
    assert (hp.lower_ball - hp.lower_pivot)[1] == pytest.approx(0.305, abs=1e-12)
    assert (hp.upper_pivot - hp.lower_pivot)[2] == pytest.approx(0.210, abs=1e-12)
    assert (hp.strut_upper - hp.upper_pivot)[2] == pytest.approx(0.145, abs=1e-12)
    assert link.design_motion_ratio == pytest.approx(1.0 / 1.34, abs=1e-6)
    curves = link.linkage.curves(np.linspace(-0.08, 0.08, 17))
    assert np.max(np.abs(np.degrees(curves.toe_rad))) < 0.05  # the tie rod was placed for little bump steer
    assert np.all(np.diff(curves.camber_rad) < 0)  # camber gain: negative in bump (short upper arm)


def test_the_fitted_transmission_equals_the_exact_solution():
    link = load_wishbone("wishbone-seed001")
    err = link.linkage.transmission_error(link.transmission)
    assert err["strut_compression_m"] < 1e-9 and err["motion_ratio"] < 1e-7


def _strut(law="oblique_spring"):
    link = load_wishbone("wishbone-seed001")
    values = {"oblique_spring": {"vertical_stiffness_n_per_m": 14.24e3, "vertical_preload_n": 1317.6,
                                 "oblique_stiffness_n_per_m": 4.3e3, "oblique_free_length_m": 0.110227,
                                 "half_span_m": 0.06},
              "linear_spring": {"stiffness_n_per_m": 14.2e3, "preload_compression_m": 0.0926}}[law]
    return LinkageStrut.from_transmission("s", ("sprung", "unsprung"), law, values, link.transmission, -0.01,
                                          link.name), link


@pytest.mark.parametrize("law", ["oblique_spring", "linear_spring"])
def test_virtual_work_the_wheel_force_does_the_strut_laws_work(law):
    """int F dD along the wheel travel equals int f ds along the strut (the law's own energy), on a
    path through the linkage: F = MR(z) f(s(z)) is the exact virtual work, not a constant ratio."""
    e, link = _strut(law)
    D = np.linspace(-0.06, 0.06, 20001)
    F = e.force(ARRAY, e.values, D, np.zeros(D.size))
    work_wheel = np.trapezoid(F, D) if hasattr(np, "trapezoid") else np.trapz(F, D)
    s = np.array([link.linkage.strut_compression(-0.01 + d) for d in (D[0], D[-1])])
    S = np.linspace(s[0], s[1], 20001)
    f = e.law.force(ARRAY, e.law.values, S, np.zeros(S.size))
    work_strut = np.trapezoid(f, S) if hasattr(np, "trapezoid") else np.trapz(f, S)
    assert work_wheel == pytest.approx(work_strut, rel=1e-7)


def test_a_bad_linkage_file_is_refused_naming_the_key():
    good = {"schema": "qzs-wishbone/1", "name": "x", "wheel_radius_mm": 300.0, "travel_range_mm": [-100.0, 100.0],
            "hardpoints_mm": {"hp1_lower_arm_pivot": [0, 0, 0], "hp2_upper_arm_pivot": [0, 65, 210],
                              "hp3_lower_ball_joint": [0, 305, 0], "hp4_upper_ball_joint": [0, 265, 250],
                              "hp5_tie_rod_outer": [-130, 290, 60], "hp6_tie_rod_inner": [-130, 22, 47],
                              "strut_lower_mount": [0, 240, 0], "strut_upper_mount": [0, 180, 355],
                              "wheel_centre": [0, 365, 120]}}
    assert parse_wishbone(good, "f.json").linkage.pose(0.0).motion_ratio > 0
    bad = dict(good, hardpoints_mm=dict(good["hardpoints_mm"], hp3_lower_ball_joint=[0, 305]))
    with pytest.raises(ParameterError, match=r"hardpoints_mm.hp3_lower_ball_joint"):
        parse_wishbone(bad, "f.json")
    bad = dict(good, travel_range_mm=[10.0, 100.0])
    with pytest.raises(ParameterError, match="travel_range_mm"):
        parse_wishbone(bad, "f.json")
    bad = dict(good, hardpoints_mm=dict(good["hardpoints_mm"], hp3_lower_ball_joint=[100, 0, 0]))
    with pytest.raises(ParameterError, match="hardpoints_mm: .*lies on its arm's pivot axis"):
        parse_wishbone(bad, "f.json")


def test_linearize_prints_and_writes_the_kinematic_curves(tmp_path, capsys):
    """Issue 19 item 1: ``python -m qzs_drake.linearize wishbone-seed001`` prints MR, strut length, camber
    and track change against wheel travel; checked against the file's hardpoints (the strut length at
    design) and the curves' own consistency (MR = -dL/dz by differences of the printed strut length)."""
    assert linearize_main(["wishbone-seed001"]) == 0
    text = capsys.readouterr().out
    assert "MR" in text and "camber deg" in text and "track mm" in text and "strut mm" in text
    assert len([ln for ln in text.splitlines() if ln.strip()[:1] in "-0123456789"]) == 17  # -80..80 mm every 10
    out = tmp_path / "k.json"
    assert linearize_main(["wishbone-seed001", "--travel-mm", "-5", "5", "--step-mm", "1", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert schemas.problems(doc, "qzs-kinematics/1") == []
    rows = doc["rows"]
    hp = json.loads(resolve_wishbone_file("wishbone-seed001").read_text())["hardpoints_mm"]
    design = [r for r in rows if r["wheel_travel_mm"] == 0.0][0]
    assert design["strut_length_mm"] == pytest.approx(
        float(np.linalg.norm(np.subtract(hp["strut_upper_mount"], hp["strut_lower_mount"]))), abs=1e-9)
    assert design["camber_deg"] == pytest.approx(0.0, abs=1e-9) and design["track_change_mm"] == pytest.approx(0.0)
    z = np.array([r["wheel_travel_mm"] for r in rows])
    L = np.array([r["strut_length_mm"] for r in rows])
    mr = np.array([r["motion_ratio"] for r in rows])
    assert mr[1:-1] == pytest.approx(-(L[2:] - L[:-2]) / (z[2:] - z[:-2]), abs=1e-6)  # O(h^2 MR'') with h 1 mm
    assert linearize_main(["wishbone-seed001", "--travel-mm", "-200", "0"]) == 2  # beyond the linkage's range
    assert "outside the linkage's range" in capsys.readouterr().err
