"""The quarter-car outputs of a design whose model is a quarter car (``features.quarter_car_reason``:
``dmax.json``, ``traditional.json``, a ``qzs-model/1`` car), the metrics ``python -m
qzs_drake.compare`` reports, from the same analyses functions (``qzs_drake.analyses.ride_metrics``,
``quarter_car_rig``), on the design's RigModel.

* statics: wheel rate and strut stiffness at the static equilibrium, the strut's minimum
  stiffness, the QZS band in wheel travel (None for a linear strut), the number of stable
  equilibria under the static load;
* linear: the two undamped frequencies and damping ratios (Drake ``Linearize``);
* frequency_response: hub-driven stepped sine, RMS chassis / RMS wheel displacement
  (seed 001 Sec. 6), amplitude ``amplitude_mm_0_pk``;
* ride: attenuation a_rms chassis / a_rms wheel on each road (lower is better; metrics
  from ``ROAD_WARMUP_S`` on), ISO 2631-1 Wk comfort, suspension travel and dynamic tyre
  load of the first road, and the bump (seed 001: attenuation over 3 s from its start,
  return to equilibrium).  Roads are ``{"iso_class": "E", "speed_m_s": 15}`` (ISO 8608) or
  ``{"band_hz": [1, 3.5], "iso_class": "E", "speed_m_s": 15}`` (seed 001's band road),
  named as ``compare`` names them (``iso_E_15mps``, ``band_1_3p5hz``).
"""

from __future__ import annotations

from qzs_drake.analyses.ride_metrics import bump_test, linear_modes, ride_metrics, simulate_ride, static_characteristics
from qzs_drake.analyses.study.jsonpos import join_path
from qzs_drake.physics.road_profiles import band_limited_road, iso8608_road

ROAD_WARMUP_S = 2.0  # as compare: after the 1 s fade-in and 1 s more
STATICS_COLUMNS = ("equilibrium_wheel_rate_n_per_mm", "equilibrium_strut_stiffness_n_per_mm",
                   "minimum_strut_stiffness_n_per_mm", "qzs_band_wheel_travel_min_mm",
                   "qzs_band_wheel_travel_max_mm", "n_stable_equilibria")
LINEAR_COLUMNS = ("f1_hz", "f2_hz", "zeta1", "zeta2")
FIRST_ROAD_COLUMNS = ("comfort_wk_rms_m_s2", "suspension_travel_rms_mm", "suspension_travel_max_mm",
                      "tyre_load_rms_n", "tyre_off_road_fraction")
BUMP_COLUMNS = ("bump_attenuation", "returns_to_equilibrium_after_bump", "bump_final_travel_mm")


def statics(model, options) -> dict:
    sc = static_characteristics(model)
    band = sc.qzs_band_wheel_travel_m
    return {"equilibrium_wheel_rate_n_per_mm": sc.equilibrium_wheel_rate_n_per_m * 1e-3,
            "equilibrium_strut_stiffness_n_per_mm": sc.equilibrium_strut_stiffness_n_per_m * 1e-3,
            "minimum_strut_stiffness_n_per_mm": sc.minimum_strut_stiffness_n_per_m * 1e-3,
            "qzs_band_wheel_travel_min_mm": None if band is None else band[0] * 1e3,
            "qzs_band_wheel_travel_max_mm": None if band is None else band[1] * 1e3,
            "n_stable_equilibria": 1 + len(sc.other_stable_equilibria_wheel_travel_m)}


def linear(model, options) -> dict:
    lm = linear_modes(model)
    f = list(lm.undamped_frequencies_hz) + [None, None]
    z = [m.damping_ratio for m in lm.modes] + [None, None]
    return {"f1_hz": f[0], "f2_hz": f[1], "zeta1": z[0], "zeta2": z[1]}


def road_name(road: dict) -> str:
    num = lambda x: f"{x:g}".replace(".", "p")  # noqa: E731
    if "band_hz" in road:
        return f"band_{num(road['band_hz'][0])}_{num(road['band_hz'][1])}hz"
    return f"iso_{road['iso_class']}_{num(road['speed_m_s'])}mps"


def parse_ride(obj, where, path, model=None):
    where.keys(obj, path, optional=("roads", "road_length_m", "road_seed", "bump_amplitude_mm"))
    roads = []
    if not isinstance(obj.get("roads", []), list):
        raise where.error(join_path(path, "roads"), f"expected a list of roads, got {obj['roads']!r}")
    for i, r in enumerate(obj.get("roads", [])):
        p = join_path(join_path(path, "roads"), i)
        where.keys(r, p, required=("iso_class", "speed_m_s"), optional=("band_hz",))
        cls = where.choice(r, "iso_class", p, tuple("ABCDEFGH"))
        road = {"iso_class": cls, "speed_m_s": where.number(r, "speed_m_s", p, low=0.0, low_inclusive=False,
                                                              high=100.0)}
        if "band_hz" in r:
            lo, hi = where.numbers(r, "band_hz", p, low=0.0, low_inclusive=False, min_len=2)
            if not lo < hi or len(r["band_hz"]) != 2:
                raise where.error(join_path(p, "band_hz"), f"expected [low, high] with low < high, got {r['band_hz']}")
            road["band_hz"] = [lo, hi]
        roads.append(road)
    length = where.number(obj, "road_length_m", path, low=10.0, high=1e5, default=300.0)
    for i, r in enumerate(roads):
        if length / r["speed_m_s"] < ROAD_WARMUP_S + 3.0:
            raise where.error(join_path(path, "road_length_m"),
                              f"{length:g} m at {r['speed_m_s']:g} m/s (roads[{i}]) lasts less than "
                              f"{ROAD_WARMUP_S + 3.0:g} s ({ROAD_WARMUP_S:g} s warm-up + 3 s)")
    bump = obj.get("bump_amplitude_mm", 50.0)
    if bump is not None:
        bump = where.number(obj, "bump_amplitude_mm", path, low=0.0, low_inclusive=False, high=500.0, default=50.0)
    if not roads and bump is None:
        raise where.error(path, "give at least one road or a bump_amplitude_mm")
    return {"roads": roads, "road_length_m": length,
            "road_seed": where.number(obj, "road_seed", path, low=0, integer=True, default=0),
            "bump_amplitude_mm": bump}


def ride_columns(options):
    cols = [f"attenuation_{road_name(r)}" for r in options["roads"]]
    if options["roads"]:
        cols += list(FIRST_ROAD_COLUMNS)
    if options["bump_amplitude_mm"] is not None:
        cols += list(BUMP_COLUMNS)
    return cols


def ride(model, options) -> dict:
    out = {}
    for k, r in enumerate(options["roads"]):
        if "band_hz" in r:
            road = band_limited_road(r["band_hz"][0], r["band_hz"][1], r["iso_class"], r["speed_m_s"],
                                     options["road_length_m"], seed=options["road_seed"])
        else:
            road = iso8608_road(r["iso_class"], r["speed_m_s"], options["road_length_m"], seed=options["road_seed"])
        m = ride_metrics(simulate_ride(model, road), ROAD_WARMUP_S)
        out[f"attenuation_{road_name(r)}"] = m.attenuation
        if k == 0:
            out.update({c: getattr(m, c) for c in FIRST_ROAD_COLUMNS})
    if options["bump_amplitude_mm"] is not None:
        b = bump_test(model, options["bump_amplitude_mm"] * 1e-3)
        out.update({"bump_attenuation": b.attenuation, "returns_to_equilibrium_after_bump": b.returns_to_equilibrium,
                    "bump_final_travel_mm": b.final_travel_mm})
    return out
