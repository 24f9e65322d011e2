"""Draw seed 001's double wishbone (``wishbone-seed001.json``) at -80, 0 and +80 mm wheel travel, and
save the picture for the README; with ``--meshcat``, show the MultibodyPlant model of the same
hardpoints in Meshcat (issue 19 item 2).

    python diagrams/render_wishbone.py [OUT_DIR] [--meshcat]     (default OUT_DIR: docs/images/)

The picture is drawn from the exact minimal-coordinate solution (``DoubleWishbone.pose_at_travel``):
a front view (y outboard, z up: camber and track change show) and a 3D view (the tie rod behind the
axle). Arms, spindle (its ball joints HP3/HP4 and the steering arm to HP5), strut, tie rod and the
wheel's outline (radius 300 mm, the file's). The hardpoints are this project's choices (the seed
lists none): see the file's ``derivation``. ``--meshcat`` (needs ``pydrake.geometry.StartMeshcat``)
draws the MultibodyPlant's bodies (``qzs_drake.diagrams.wishbone_multibody``) at the same three
travels, their joint angles set from the exact solution, each hardpoint where the plant puts it.
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from qzs_drake.diagrams.wishbone_multibody import build_wishbone_multibody, fixed_road
from qzs_drake.errors import InputError
from qzs_drake.params.model_file import load_model
from qzs_drake.params.wishbone_params import load_wishbone

try:  # Meshcat is optional: a Drake built without it still draws the picture
    from pydrake.geometry import Rgba, StartMeshcat
except ImportError:  # pragma: no cover - depends on the Drake build
    StartMeshcat = None

WISHBONE = "wishbone-seed001"
TRAVELS_MM = (-80.0, 0.0, 80.0)  # seed 001's +/-80 mm stroke and the design position
COLOURS = {-80.0: "tab:blue", 0.0: "black", 80.0: "tab:red"}
TYRE_WIDTH_M = 0.2  # drawn only (the front view's tyre section); the linkage file has no tyre width
IMAGES_DIR = Path(__file__).resolve().parents[1] / "docs" / "images"

# the members drawn: (label, points on it); the spindle is closed through HP3-HP4-HP5
MEMBERS = (("lower arm", ("lower_pivot", "lower_ball")),
           ("upper arm", ("upper_pivot", "upper_ball")),
           ("spindle", ("lower_ball", "upper_ball", "tie_rod_outer", "lower_ball")),
           ("spindle", ("lower_ball", "wheel_centre", "upper_ball")),
           ("tie rod", ("tie_rod_outer", "tie_rod_inner")),
           ("strut", ("strut_lower", "strut_upper")))
# which body each hardpoint moves with in the MultibodyPlant model
BODY_OF = {"lower_pivot": "chassis", "upper_pivot": "chassis", "tie_rod_inner": "chassis", "strut_upper": "chassis",
           "strut_lower": "lower_arm", "lower_ball": "spindle", "upper_ball": "spindle", "tie_rod_outer": "spindle",
           "wheel_centre": "spindle"}


def wheel_outline(centre, spin_axis, radius_m, n=73):
    """Points (n x 3, m) of the wheel's circle: radius ``radius_m`` about ``centre`` in the plane
    normal to ``spin_axis``."""
    a = np.asarray(spin_axis, dtype=float) / np.linalg.norm(spin_axis)
    u = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 0.0, 1.0])
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    t = np.linspace(0.0, 2 * np.pi, n)
    return np.asarray(centre) + radius_m * (np.outer(np.cos(t), u) + np.outer(np.sin(t), v))


def tyre_section(centre, spin_axis, radius_m, width_m=TYRE_WIDTH_M):
    """The tyre's section in the plane of the spin axis and the wheel's vertical (5 x 3, m, closed):
    what a front view shows of the wheel, tilted by the camber."""
    a = np.asarray(spin_axis, dtype=float) / np.linalg.norm(spin_axis)
    up = np.array([0.0, 0.0, 1.0]) - a[2] * a
    up /= np.linalg.norm(up)
    c = np.asarray(centre)
    signs = ((-1, -1), (1, -1), (1, 1), (-1, 1), (-1, -1))
    return np.array([c + sa * 0.5 * width_m * a + su * radius_m * up for sa, su in signs])


def poses(wishbone):
    """{travel_mm: (points {name: xyz m}, wheel outline, contact point)} at ``TRAVELS_MM``."""
    out = {}
    for z_mm in TRAVELS_MM:
        p = wishbone.linkage.pose_at_travel(z_mm * 1e-3)
        out[z_mm] = (p.points, wheel_outline(p.points["wheel_centre"], p.spin_axis,
                                             wishbone.linkage.hardpoints.wheel_radius_m), p.contact_point, p)
    return out


def draw(wishbone) -> Figure:
    """The figure: front view (left) and 3D view (right), mm."""
    fig = Figure(figsize=(11.0, 6.4), dpi=110)
    front = fig.add_subplot(1, 2, 1)
    view = fig.add_subplot(1, 2, 2, projection="3d")
    for z_mm, (pts, wheel, contact, pose) in poses(wishbone).items():
        c, lw = COLOURS[z_mm], (2.2 if z_mm == 0.0 else 1.3)
        label = (f"{z_mm:+.0f} mm: MR {pose.motion_ratio:.4f}, camber {np.degrees(pose.camber_rad):+.2f} deg"
                 if z_mm else f"design: MR {pose.motion_ratio:.4f} (1/1.34), camber 0")
        for i, (member, names) in enumerate(MEMBERS):
            xyz = np.array([pts[n] for n in names]) * 1e3
            width = 3.5 * lw if member == "strut" else lw
            front.plot(xyz[:, 1], xyz[:, 2], color=c, lw=width, label=label if i == 0 else None)
            view.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], color=c, lw=width)
        w = wheel * 1e3
        t = tyre_section(pts["wheel_centre"], pose.spin_axis, wishbone.linkage.hardpoints.wheel_radius_m) * 1e3
        front.plot(t[:, 1], t[:, 2], color=c, lw=0.8, ls="--")
        view.plot(w[:, 0], w[:, 1], w[:, 2], color=c, lw=0.8, ls="--")
        front.plot(contact[1] * 1e3, contact[2] * 1e3, "v", color=c)
    design = wishbone.linkage.hardpoints.points()
    for n in ("lower_pivot", "upper_pivot", "tie_rod_inner", "strut_upper"):  # chassis points
        y, z = design[n][1] * 1e3, design[n][2] * 1e3
        front.plot(y, z, "s", color="0.4", ms=5)
    for n, text in (("lower_pivot", "HP1"), ("upper_pivot", "HP2"), ("lower_ball", "HP3"), ("upper_ball", "HP4"),
                    ("strut_upper", "strut top"), ("tie_rod_inner", "HP6")):
        front.annotate(text, (design[n][1] * 1e3, design[n][2] * 1e3), textcoords="offset points", xytext=(-26, 5),
                       fontsize=8, color="0.3")
    front.set_aspect("equal")
    front.set_xlabel("y, outboard (mm)")
    front.set_ylabel("z, up (mm)")
    front.set_title(f"front view (x into the page); tyre drawn {TYRE_WIDTH_M * 1e3:.0f} mm wide, dashed",
                    fontsize=9)
    front.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=1)
    front.grid(alpha=0.3)
    view.set_xlabel("x fwd (mm)")
    view.set_ylabel("y out (mm)")
    view.set_zlabel("z up (mm)")
    view.set_xlim(-300, 300)
    view.set_ylim(-100, 500)
    view.set_zlim(-250, 550)
    view.set_box_aspect((6, 6, 8))
    view.view_init(elev=18, azim=-60)
    view.set_title("3D: arms, spindle, strut (thick), tie rod; wheel dashed", fontsize=10)
    fig.suptitle(f"{wishbone.name}: double wishbone at -80, 0, +80 mm wheel travel "
                 f"(hardpoints ours, chosen for seed 001 Table 3)", fontsize=11)
    fig.tight_layout()
    return fig


def plant_points(model_name="traditional"):
    """{travel_mm: {hardpoint: xyz m}} where the MultibodyPlant model of ``model_name``
    (``build_wishbone_multibody``; its joint angles set from the exact solution, chassis at 0) puts
    each hardpoint at ``TRAVELS_MM``: each point on its body (``BODY_OF``), the bodies where the
    plant's kinematics put them."""
    built = build_wishbone_multibody(load_model(model_name))
    ctx = built.diagram.CreateDefaultContext()
    fixed_road(built, ctx)
    plant_ctx = built.plant.GetMyContextFromRoot(ctx)
    design = built.linkage.hardpoints.points()
    out = {}
    for z_mm in TRAVELS_MM:
        built.set_rest(ctx, travel_from_rest_m=z_mm * 1e-3 - built.rest_travel_m)
        X = {b: built.plant.EvalBodyPoseInWorld(plant_ctx, built.plant.GetBodyByName(b))
             for b in set(BODY_OF.values())}
        out[z_mm] = {n: X[BODY_OF[n]].multiply(design[n]) for n in BODY_OF}
    return out


def show_in_meshcat(model_name="traditional"):
    """The MultibodyPlant model of ``model_name`` in Meshcat at ``TRAVELS_MM`` (:func:`plant_points`),
    one colour per travel, the strut thick. Returns the Meshcat."""
    if StartMeshcat is None:
        raise InputError("--meshcat: this Drake has no Meshcat (pydrake.geometry.StartMeshcat not importable)")
    meshcat = StartMeshcat()
    for z_mm, pts in plant_points(model_name).items():
        rgba = Rgba(*{-80.0: (0.1, 0.3, 0.9), 0.0: (0.1, 0.1, 0.1), 80.0: (0.9, 0.1, 0.1)}[z_mm], 1.0)
        for i, (member, names) in enumerate(MEMBERS):
            meshcat.SetLine(f"wishbone/travel_{z_mm:+.0f}mm/{member}_{i}",
                            np.array([pts[n] for n in names]).T, 6.0 if member == "strut" else 3.0, rgba)
    return meshcat


def main(out_dir=None, meshcat=False):
    """Write ``wishbone-seed001.png`` to ``out_dir`` (default docs/images/); return its path."""
    out = Path(out_dir) if out_dir else IMAGES_DIR
    out.mkdir(parents=True, exist_ok=True)
    wishbone = load_wishbone(WISHBONE)
    path = out / f"{WISHBONE}.png"
    draw(wishbone).savefig(path, metadata={"Title": f"{WISHBONE} double wishbone suspension"})
    if meshcat:
        viewer = show_in_meshcat()
        print(f"Meshcat: {viewer.web_url()} (Enter to close)")
        input()
    return [path]


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out_dir", nargs="?", default=None, help="where the PNG goes (default docs/images/)")
    ap.add_argument("--meshcat", action="store_true", help="also show the MultibodyPlant model in Meshcat")
    args = ap.parse_args()
    for p in main(args.out_dir, args.meshcat):
        print(p)
    sys.exit(0)
