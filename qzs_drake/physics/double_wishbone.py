"""Double-wishbone kinematics from hardpoints, solved exactly in minimal coordinates.

The corner of seed 001 Sec. 2 (Figs. 1-6, Table 1): a lower and an upper arm on revolute
joints to the chassis (pivots HP1, HP2 with their axes), a spindle on two spherical joints
(HP3 on the lower arm, HP4 on the upper), a tie rod from the spindle (HP5) to the steering
rack (HP6, held fixed), and the strut between a mount on the lower arm and a mount on the
chassis.  Vehicle axes: x forward, y outboard (a left corner), z up; SI (m, rad).

Minimal coordinate: the lower arm's rotation ``theta`` about its axis from the design
position (the configuration the hardpoints are given in).  Every other coordinate follows in
closed form, each from one equation ``A cos t + B sin t = C`` (a point on a circle at a fixed
distance from another point):

1. HP3 on its circle about the lower axis: ``HP3(theta)``;
2. the upper arm's angle ``phi``: ``|HP4(phi) - HP3(theta)| = |HP4 - HP3|`` at design;
3. the spindle: the rotation that turns the design kingpin HP3->HP4 into the current one,
   then the rotation ``psi`` about the kingpin that keeps ``|HP5 - HP6|`` (the tie rod).

Each equation has two roots (the assembly modes); the one through the design position is kept
for every ``theta`` (its sign is fixed at design), so the solution is continuous and exact
to rounding.  Velocities per unit ``theta`` come from the same constraints differentiated
(the spindle's angular velocity solves a consistent 4x3 linear system), so the motion ratio
is exact too:

    wheel travel z = z_wc(theta) - z_wc(0)       (wheel centre, vertical, chassis frame)
    strut compression s = L(0) - L(theta)         (L the distance between the strut mounts)
    MR(z) = ds/dz = -(dL/dtheta) / (dz/dtheta)   (seed 001 Eq. 24's dL/dz, a function of z)

and by virtual work a strut force f (compression positive) acts at the wheel as
``F = MR(z) f``: the wheel rate is ``MR^2 K + MR'(z) f`` (``MR'`` = dMR/dz), the second term
being what a constant ratio throws away.  Camber (positive: wheel top outboard), toe
(positive: toe-in, front of the wheel inboard) and the track change (lateral motion of the
contact point, the wheel's lowest point on a flat road) come from the spindle's pose.

:class:`StrutTransmission` is the strut compression as a polynomial in the wheel travel, fitted
to the exact solution (values and slopes at Chebyshev nodes): the form the elements evaluate
for every scalar type (floats, numpy arrays, Drake's AutoDiffXd: only + and *).  Its error
against the exact solution is measured by :meth:`DoubleWishbone.transmission_error`.

Pure functions of the geometry: no files (``qzs_drake.params.wishbone_params`` reads them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from qzs_drake.checks import ParameterError

#: the hardpoints' names, in the order of the seed's Table 1 (HP1-HP6), then the strut and the wheel
POINT_NAMES = ("lower_pivot", "upper_pivot", "lower_ball", "upper_ball", "tie_rod_outer", "tie_rod_inner",
               "strut_lower", "strut_upper", "wheel_centre")
SEED_LABELS = {"lower_pivot": "HP1", "upper_pivot": "HP2", "lower_ball": "HP3", "upper_ball": "HP4",
               "tie_rod_outer": "HP5", "tie_rod_inner": "HP6"}


class LinkageError(ParameterError):
    """A wheel travel or arm angle at which the linkage does not close (an arm would have to
    stretch), or a geometry that is not a double wishbone.  The message names the travel."""


def _vec(value, name: str) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ParameterError(f"{name}: must be three finite coordinates (m), got {value!r}")
    return v


def _unit(value, name: str) -> np.ndarray:
    v = _vec(value, name)
    n = float(np.linalg.norm(v))
    if n < 1e-12:
        raise ParameterError(f"{name}: an axis must have a non-zero length, got {value!r}")
    return v / n


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation matrix about the unit ``axis`` by ``angle`` (rad)."""
    a = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def _minimal_rotation(u0: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The rotation of least angle that takes unit vector u0 to unit vector u."""
    axis = np.cross(u0, u)
    s = float(np.linalg.norm(axis))
    c = float(np.dot(u0, u))
    if s < 1e-15:
        if c > 0:
            return np.eye(3)
        raise LinkageError("the spindle's kingpin axis turned over (HP3->HP4 reversed)")
    return rotation(axis / s, math.atan2(s, c))


@dataclass(frozen=True)
class _Circle:
    """A point ``centre_par + v_perp cos t + w sin t`` on a circle about an axis (t the angle)."""

    base: np.ndarray  # the circle's centre
    v_perp: np.ndarray
    w: np.ndarray

    @classmethod
    def about(cls, origin, axis, point):
        v = np.asarray(point) - np.asarray(origin)
        par = axis * float(np.dot(axis, v))
        return cls(np.asarray(origin) + par, v - par, np.cross(axis, v))

    def at(self, t: float) -> np.ndarray:
        return self.base + self.v_perp * math.cos(t) + self.w * math.sin(t)

    def coefficients(self, other: np.ndarray, distance: float):
        """(A, B, C) of A cos t + B sin t = C for |at(t) - other| = distance."""
        c0 = self.base - other
        r2 = float(np.dot(self.v_perp, self.v_perp))
        return 2.0 * float(np.dot(c0, self.v_perp)), 2.0 * float(np.dot(c0, self.w)), \
            distance * distance - float(np.dot(c0, c0)) - r2


def _roots(A: float, B: float, C: float):
    R = math.hypot(A, B)
    if R == 0.0 or abs(C) > R * (1.0 + 1e-12):
        return None
    base = math.atan2(B, A)
    half = math.acos(max(-1.0, min(1.0, C / R)))
    return base + half, base - half


def _wrap(t: float) -> float:
    return math.atan2(math.sin(t), math.cos(t))


@dataclass(frozen=True)
class Hardpoints:
    """The corner's points (m, vehicle axes: x forward, y outboard, z up) at the design position,
    the arms' revolute axes, the wheel's spin axis (outboard) and its radius (m).

    ``lower_pivot`` (HP1) and ``upper_pivot`` (HP2) lie on the arms' chassis-side revolute axes
    ``lower_axis`` / ``upper_axis``; ``lower_ball`` (HP3), ``upper_ball`` (HP4) are the spindle's
    spherical joints; ``tie_rod_outer`` (HP5) is on the spindle, ``tie_rod_inner`` (HP6) on the
    rack (fixed to the chassis); ``strut_lower`` on the lower arm, ``strut_upper`` on the chassis;
    ``wheel_centre`` on the spindle.
    """

    lower_pivot: np.ndarray
    upper_pivot: np.ndarray
    lower_ball: np.ndarray
    upper_ball: np.ndarray
    tie_rod_outer: np.ndarray
    tie_rod_inner: np.ndarray
    strut_lower: np.ndarray
    strut_upper: np.ndarray
    wheel_centre: np.ndarray
    lower_axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    upper_axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    spin_axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))
    wheel_radius_m: float = 0.3

    def __post_init__(self):
        for name in POINT_NAMES:
            object.__setattr__(self, name, _vec(getattr(self, name), name))
        for name in ("lower_axis", "upper_axis", "spin_axis"):
            object.__setattr__(self, name, _unit(getattr(self, name), name))
        r = self.wheel_radius_m
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not math.isfinite(r) or r <= 0:
            raise ParameterError(f"wheel_radius_m: must be a finite number > 0, got {r!r}")

    def points(self) -> dict:
        return {n: getattr(self, n).copy() for n in POINT_NAMES}


@dataclass(frozen=True)
class WishbonePose:
    """The corner at one lower-arm angle: every point (m, chassis frame), the spindle's rotation
    from design, the arm angles (rad), and the rates per unit ``theta`` (``*_rate``: d/dtheta)."""

    theta_rad: float
    phi_rad: float  # the upper arm's rotation from design
    psi_rad: float  # the spindle's rotation about the kingpin beyond the minimal one (steer)
    points: dict
    spindle_rotation: np.ndarray  # R: spindle frame at design -> now
    spin_axis: np.ndarray
    contact_point: np.ndarray
    strut_length_m: float
    travel_m: float  # wheel centre's vertical displacement from design
    travel_rate_m_per_rad: float  # dz/dtheta
    strut_length_rate_m_per_rad: float  # dL/dtheta
    spindle_angular_velocity: np.ndarray  # per unit theta (rad/rad)
    upper_arm_rate: float  # dphi/dtheta

    @property
    def motion_ratio(self) -> float:
        """MR = ds/dz = -(dL/dtheta)/(dz/dtheta): strut compression per unit wheel travel."""
        return -self.strut_length_rate_m_per_rad / self.travel_rate_m_per_rad

    @property
    def camber_rad(self) -> float:
        """Camber: positive with the wheel's top outboard (the outboard spin axis tipped down)."""
        return -math.asin(max(-1.0, min(1.0, float(self.spin_axis[2]))))

    @property
    def toe_rad(self) -> float:
        """Toe: positive toe-in (the wheel's front turned inboard)."""
        return math.atan2(float(self.spin_axis[0]), float(self.spin_axis[1]))

    def point_velocity(self, name: str, lower_rate=None) -> np.ndarray:
        """d(point)/dtheta of a spindle point (``lower_ball``, ``upper_ball``, ``tie_rod_outer``,
        ``wheel_centre``)."""
        p = self.points
        v3 = lower_rate
        if v3 is None:
            raise ValueError("point_velocity needs the lower ball joint's rate")
        return v3 + np.cross(self.spindle_angular_velocity, p[name] - p["lower_ball"])


@dataclass(frozen=True)
class KinematicCurves:
    """The kinematic curves against wheel travel (SI arrays, one value per travel)."""

    travel_m: np.ndarray
    theta_rad: np.ndarray
    strut_length_m: np.ndarray
    strut_compression_m: np.ndarray  # L(design) - L
    motion_ratio: np.ndarray  # ds/dz
    motion_ratio_slope_per_m: np.ndarray  # dMR/dz
    camber_rad: np.ndarray
    toe_rad: np.ndarray
    track_change_m: np.ndarray  # lateral (y) motion of the contact point from design, outboard +
    wheel_centre_lateral_m: np.ndarray

    def rows(self) -> list:
        """One dict per travel, file units (mm, deg): what ``linearize`` prints and writes."""
        out = []
        for i in range(self.travel_m.size):
            out.append({"wheel_travel_mm": float(self.travel_m[i] * 1e3),
                        "lower_arm_angle_deg": math.degrees(float(self.theta_rad[i])),
                        "strut_length_mm": float(self.strut_length_m[i] * 1e3),
                        "strut_compression_mm": float(self.strut_compression_m[i] * 1e3),
                        "motion_ratio": float(self.motion_ratio[i]),
                        "motion_ratio_slope_per_m": float(self.motion_ratio_slope_per_m[i]),
                        "camber_deg": math.degrees(float(self.camber_rad[i])),
                        "toe_deg": math.degrees(float(self.toe_rad[i])),
                        "track_change_mm": float(self.track_change_m[i] * 1e3)})
        return out


class DoubleWishbone:
    """A double-wishbone corner (see the module docstring), solved exactly from its hardpoints.

    Parameters
    ----------
    hardpoints : Hardpoints
    travel_range_m : (float, float)
        The wheel travel (m, from design; bump +) over which the linkage is used; checked to close
        at both ends and to move the wheel monotonically in between.
    name : str

    Raises
    ------
    LinkageError
        A geometry that is not a double wishbone (a ball joint on its arm's axis, the strut's
        mounts coincident) or one that does not close, or folds back, inside ``travel_range_m``.
    """

    def __init__(self, hardpoints: Hardpoints, travel_range_m=(-0.12, 0.12), name: str = "double wishbone"):
        self.hardpoints = hp = hardpoints
        self.name = name
        lo, hi = (float(v) for v in travel_range_m)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < 0.0 < hi):
            raise LinkageError(f"{name}: travel_range_m must be (rebound < 0, bump > 0) m, got {travel_range_m!r}")
        self.travel_range_m = (lo, hi)
        self._lower = _Circle.about(hp.lower_pivot, hp.lower_axis, hp.lower_ball)
        self._strut = _Circle.about(hp.lower_pivot, hp.lower_axis, hp.strut_lower)
        self._upper = _Circle.about(hp.upper_pivot, hp.upper_axis, hp.upper_ball)
        for circle, what in ((self._lower, "lower_ball (HP3)"), (self._upper, "upper_ball (HP4)")):
            if np.linalg.norm(circle.v_perp) < 1e-6:
                raise LinkageError(f"{name}: {what} lies on its arm's pivot axis: the arm cannot move it")
        self.kingpin_length_m = float(np.linalg.norm(hp.upper_ball - hp.lower_ball))
        self.tie_rod_length_m = float(np.linalg.norm(hp.tie_rod_outer - hp.tie_rod_inner))
        self.design_strut_length_m = float(np.linalg.norm(hp.strut_upper - hp.strut_lower))
        if self.kingpin_length_m < 1e-6 or self.tie_rod_length_m < 1e-6 or self.design_strut_length_m < 1e-6:
            raise LinkageError(f"{name}: coincident points (kingpin {self.kingpin_length_m:g} m, tie rod "
                               f"{self.tie_rod_length_m:g} m, strut {self.design_strut_length_m:g} m)")
        self._u0 = (hp.upper_ball - hp.lower_ball) / self.kingpin_length_m
        # the assembly modes through the design position: which root of each circle equation is 0 there
        self._phi_branch = self._branch(self._upper, hp.lower_ball, self.kingpin_length_m, "the upper arm")
        self._psi_branch = 0
        p5 = hp.tie_rod_outer - hp.lower_ball
        self._psi_branch = self._branch(_Circle.about(np.zeros(3), self._u0, p5), hp.tie_rod_inner - hp.lower_ball,
                                        self.tie_rod_length_m, "the tie rod")
        self._check_range()

    # -------------------------------------------------------------- the closed-form solution
    def _branch(self, circle: _Circle, other, distance, what) -> int:
        roots = _roots(*circle.coefficients(np.asarray(other), distance))
        if roots is None:
            raise LinkageError(f"{self.name}: {what} does not close at the design position")
        errors = [abs(_wrap(r)) for r in roots]
        return int(np.argmin(errors))

    def _solve_angle(self, circle, other, distance, branch, what, theta):
        roots = _roots(*circle.coefficients(other, distance))
        if roots is None:
            raise LinkageError(f"{self.name}: the linkage does not close at lower-arm angle "
                               f"{math.degrees(theta):.3f} deg ({what} cannot reach)")
        return _wrap(roots[branch])

    def pose(self, theta_rad: float) -> WishbonePose:
        """The corner at lower-arm angle ``theta_rad`` (rad, from design; about ``lower_axis``)."""
        hp = self.hardpoints
        theta = float(theta_rad)
        p3 = self._lower.at(theta)
        phi = self._solve_angle(self._upper, p3, self.kingpin_length_m, self._phi_branch, "the upper arm", theta)
        p4 = self._upper.at(phi)
        u = (p4 - p3) / float(np.linalg.norm(p4 - p3))
        Ra = _minimal_rotation(self._u0, u)
        p5_rel = Ra @ (hp.tie_rod_outer - hp.lower_ball)
        tie = _Circle.about(np.zeros(3), u, p5_rel)
        psi = self._solve_angle(tie, hp.tie_rod_inner - p3, self.tie_rod_length_m, self._psi_branch, "the tie rod",
                                theta)
        R = rotation(u, psi) @ Ra
        pts = {"lower_pivot": hp.lower_pivot.copy(), "upper_pivot": hp.upper_pivot.copy(), "lower_ball": p3,
               "upper_ball": p4, "tie_rod_inner": hp.tie_rod_inner.copy(), "strut_upper": hp.strut_upper.copy()}
        for name in ("tie_rod_outer", "wheel_centre"):
            pts[name] = p3 + R @ (getattr(hp, name) - hp.lower_ball)
        pts["strut_lower"] = self._strut.at(theta)
        spin = R @ hp.spin_axis
        # rates per unit theta
        a1, a2 = hp.lower_axis, hp.upper_axis
        v3 = np.cross(a1, p3 - hp.lower_pivot)
        r34 = p4 - p3
        t4 = np.cross(a2, p4 - hp.upper_pivot)
        den = float(np.dot(r34, t4))
        if abs(den) < 1e-15:
            raise LinkageError(f"{self.name}: the upper arm is at a toggle at lower-arm angle {math.degrees(theta):.3f}"
                               f" deg (it cannot follow the spindle)")
        dphi = float(np.dot(r34, v3)) / den
        v4 = dphi * t4
        r35 = pts["tie_rod_outer"] - p3
        r56 = pts["tie_rod_outer"] - hp.tie_rod_inner
        M = np.vstack([-_skew(r34), (-(r56 @ _skew(r35)))[None, :]])
        rhs = np.concatenate([v4 - v3, [-float(np.dot(r56, v3))]])
        omega, *_ = np.linalg.lstsq(M, rhs, rcond=None)
        v_wc = v3 + np.cross(omega, pts["wheel_centre"] - p3)
        strut = pts["strut_lower"] - hp.strut_upper
        L = float(np.linalg.norm(strut))
        dL = float(np.dot(strut, np.cross(a1, pts["strut_lower"] - hp.lower_pivot))) / L
        down = np.array([0.0, 0.0, 1.0]) - spin * float(spin[2])
        down = down / float(np.linalg.norm(down))
        contact = pts["wheel_centre"] - hp.wheel_radius_m * down
        return WishbonePose(theta, phi, psi, pts, R, spin, contact, L,
                            float(pts["wheel_centre"][2] - hp.wheel_centre[2]), float(v_wc[2]), dL, omega, dphi)

    # -------------------------------------------------------------- wheel travel as the coordinate
    def theta_at_travel(self, travel_m: float, guess_rad: float | None = None) -> float:
        """The lower-arm angle (rad) at wheel travel ``travel_m`` (m, from design, bump +): Newton on
        z(theta) with the exact dz/dtheta, safeguarded by bisection; to 1e-15 m."""
        z = float(travel_m)
        if not math.isfinite(z):
            raise LinkageError(f"{self.name}: wheel travel must be finite, got {travel_m!r}")
        theta = self._theta_guess(z) if guess_rad is None else float(guess_rad)
        lo, hi = self._bracket
        sign = 1.0 if self._design_rate > 0 else -1.0
        for _ in range(60):
            pose = self.pose(theta)
            r = pose.travel_m - z
            if abs(r) <= 1e-15:
                return theta
            too_far = r * sign > 0  # z grows with theta when sign > 0
            if too_far:
                hi = min(hi, theta)
            else:
                lo = max(lo, theta)
            new = theta - r / pose.travel_rate_m_per_rad
            if not (lo < new < hi):  # Newton left the bracket: bisect it
                new = 0.5 * (lo + hi)
            if abs(new - theta) < 1e-16:
                return new
            theta = new
        return theta

    def _theta_guess(self, z: float) -> float:
        return z / self._design_rate

    def pose_at_travel(self, travel_m: float) -> WishbonePose:
        """The corner at wheel travel ``travel_m`` (m, from design, bump +)."""
        return self.pose(self.theta_at_travel(travel_m))

    def _check_range(self):
        pose0 = self.pose(0.0)
        if abs(pose0.travel_rate_m_per_rad) < 1e-9:
            raise LinkageError(f"{self.name}: the wheel does not move vertically as the lower arm turns at design")
        self._design_rate = pose0.travel_rate_m_per_rad
        # bracket the angles of the travel range: step outwards until the travel is passed
        sign = 1.0 if self._design_rate > 0 else -1.0
        limits = []
        for z_end in self.travel_range_m:
            t, step = 0.0, sign * math.copysign(0.02, z_end)
            last = 0.0
            while True:
                t += step
                try:
                    zt = self.pose(t).travel_m
                except LinkageError:
                    raise LinkageError(f"{self.name}: the linkage does not close before a wheel travel of "
                                       f"{z_end * 1e3:.4g} mm (it reaches {last * 1e3:.4g} mm)") from None
                if (zt - last) * math.copysign(1.0, z_end) <= 0.0:
                    raise LinkageError(f"{self.name}: the wheel travel folds back at {last * 1e3:.4g} mm before the "
                                       f"travel range's end {z_end * 1e3:.4g} mm")
                last = zt
                if abs(zt) >= abs(z_end) * 1.02:
                    limits.append(t)
                    break
                if abs(t) > math.pi:
                    raise LinkageError(f"{self.name}: no lower-arm angle reaches a wheel travel of "
                                       f"{z_end * 1e3:.4g} mm")
        self._bracket = (min(limits), max(limits))

    # -------------------------------------------------------------- curves
    def curves(self, travel_m) -> KinematicCurves:
        """The kinematic curves at the wheel travels ``travel_m`` (m, from design; array)."""
        z = np.atleast_1d(np.asarray(travel_m, dtype=float))
        lo, hi = self.travel_range_m
        if z.size and (np.min(z) < lo - 1e-12 or np.max(z) > hi + 1e-12):
            raise LinkageError(f"{self.name}: wheel travel {np.min(z) * 1e3:.4g}..{np.max(z) * 1e3:.4g} mm is outside "
                               f"the linkage's range {lo * 1e3:.4g}..{hi * 1e3:.4g} mm")
        out = {k: np.empty(z.size) for k in ("theta", "L", "mr", "slope", "camber", "toe", "track", "wc_y")}
        design = self.pose(0.0)
        for i, zi in enumerate(z):
            pose = self.pose_at_travel(zi)
            out["theta"][i] = pose.theta_rad
            out["L"][i] = pose.strut_length_m
            out["mr"][i] = pose.motion_ratio
            out["slope"][i] = self.motion_ratio_slope(zi)
            out["camber"][i] = pose.camber_rad
            out["toe"][i] = pose.toe_rad
            out["track"][i] = pose.contact_point[1] - design.contact_point[1]
            out["wc_y"][i] = pose.points["wheel_centre"][1] - design.points["wheel_centre"][1]
        return KinematicCurves(z, out["theta"], out["L"], self.design_strut_length_m - out["L"], out["mr"],
                               out["slope"], out["camber"], out["toe"], out["track"], out["wc_y"])

    def motion_ratio(self, travel_m: float) -> float:
        """MR(z) = ds/dz at wheel travel ``travel_m`` (m, from design)."""
        return self.pose_at_travel(travel_m).motion_ratio

    def strut_compression(self, travel_m: float) -> float:
        """s(z) = L(design) - L(z) (m)."""
        return self.design_strut_length_m - self.pose_at_travel(travel_m).strut_length_m

    def motion_ratio_slope(self, travel_m: float, h_m: float = 1e-5) -> float:
        """dMR/dz (1/m) by a central difference of the exact MR (h 10 um: error ~ h^2 MR''')."""
        return (self.motion_ratio(travel_m + h_m) - self.motion_ratio(travel_m - h_m)) / (2.0 * h_m)

    # -------------------------------------------------------------- the polynomial the elements evaluate
    def strut_transmission(self, degree: int = 11, span_m: float | None = None) -> "StrutTransmission":
        """The strut compression s(z) as a polynomial of ``degree`` in u = z / span (span: the larger
        end of the travel range), fitted by least squares to the exact s and h ds/dz at 4 x degree
        Chebyshev nodes of [-span, span] (inside the travel range only)."""
        lo, hi = self.travel_range_m
        span = max(-lo, hi) if span_m is None else float(span_m)
        n = 4 * int(degree)
        u = np.cos(np.pi * (np.arange(n) + 0.5) / n)
        z = u * span
        keep = (z >= lo) & (z <= hi)
        u, z = u[keep], z[keep]
        s = np.empty(z.size)
        mr = np.empty(z.size)
        for i, zi in enumerate(z):
            pose = self.pose_at_travel(zi)
            s[i] = self.design_strut_length_m - pose.strut_length_m
            mr[i] = pose.motion_ratio
        k = np.arange(1, degree + 1)
        rows_s = u[:, None] ** k[None, :]
        rows_d = k[None, :] * u[:, None] ** (k[None, :] - 1)  # d/du = span * ds/dz
        A = np.vstack([rows_s, rows_d])
        b = np.concatenate([s, mr * span])
        coef, *_ = np.linalg.lstsq(A, b, rcond=None)
        return StrutTransmission(span, tuple(float(c) for c in coef))

    def transmission_error(self, transmission: "StrutTransmission", n: int = 401) -> dict:
        """Largest errors of ``transmission`` against the exact solution over the travel range:
        ``{"strut_compression_m", "motion_ratio"}``."""
        lo, hi = self.travel_range_m
        z = np.linspace(lo, hi, n)
        es, em = 0.0, 0.0
        for zi in z:
            pose = self.pose_at_travel(zi)
            s = self.design_strut_length_m - pose.strut_length_m
            es = max(es, abs(transmission.compression(zi) - s))
            em = max(em, abs(transmission.ratio(zi) - pose.motion_ratio))
        return {"strut_compression_m": es, "motion_ratio": em}


def transmission_terms(coefficients, span_m, z, order: int = 2):
    """(s, ds/dz, d^2 s/dz^2) of s(z) = sum_k c_k (z / span)^k, k = 1..n, by Horner; ``order`` 0, 1
    or 2 stops after s or ds/dz (the rest None).  Only + and * on ``z`` and the coefficients: floats,
    numpy arrays and Drake's AutoDiffXd alike."""
    c = list(coefficients)
    n = len(c)
    inv = 1.0 / span_m
    u = z * inv
    s = c[n - 1]
    for k in range(n - 2, -1, -1):
        s = s * u + c[k]
    s = s * u
    if order == 0:
        return s, None, None
    d1 = n * c[n - 1]
    for k in range(n - 1, 0, -1):
        d1 = d1 * u + k * c[k - 1]
    d1 = d1 * inv
    if order == 1 or n < 2:
        return s, d1, (0.0 * u if order > 1 else None)
    d2 = n * (n - 1) * c[n - 1]
    for k in range(n - 1, 1, -1):
        d2 = d2 * u + k * (k - 1) * c[k - 1]
    return s, d1, d2 * (inv * inv)


@dataclass(frozen=True)
class StrutTransmission:
    """s(z) = sum_k c_k (z / span)^k, k = 1..n (m): the strut compression from design against the
    wheel travel from design, and its derivatives (:func:`transmission_terms`)."""

    span_m: float
    coefficients_m: tuple

    def compression(self, z):
        return transmission_terms(self.coefficients_m, self.span_m, z, 0)[0]

    def ratio(self, z):
        """MR(z) = ds/dz."""
        return transmission_terms(self.coefficients_m, self.span_m, z, 1)[1]

    def ratio_slope(self, z):
        """dMR/dz = d^2 s/dz^2 (1/m)."""
        return transmission_terms(self.coefficients_m, self.span_m, z, 2)[2]
