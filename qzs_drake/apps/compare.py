"""``python -m qzs_drake.compare traditional dmax [paper] [my.json ...]``

Side-by-side comparison of quarter-car suspensions (seed 001): statics, linear modes,
transmissibility from stepped-sine sweeps, ISO 8608 roads, the band-limited road, the
bump, comfort, travel and road holding.  Prints a table, writes PNG plots to ``--out``
and, with ``--json FILE``, the same table as JSON:

    {"models": {"<name>": {"equilibrium_stiffness_n_per_mm": .., "linear_frequencies_hz": [..],
      "resonance": {"<amplitude_mm>": {"frequency_hz": .., "peak": .., "direction": "up|down"}},
      "road_attenuation": {"iso_E_15mps": .., "iso_E_25mps": .., "band_1_3p5hz": ..},
      "bump_attenuation": .., "returns_to_equilibrium_after_bump": true|false,
      "comfort_wk_rms_m_s2": .., "suspension_travel_rms_mm": .., "tyre_load_rms_n": .., ...}}}

Attenuation is a_rms chassis / a_rms wheel (lower is better).  The equilibrium stiffness
is the wheel rate at the static equilibrium (what the body feels).  Comfort, travel and
tyre load are of the first road in ``--roads``.  Work is spread over ``--jobs`` processes
(Drake's MonteCarloSimulation runs Python systems serially).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from qzs_drake.params.loading import ParameterError
from qzs_drake.params.quarter_car_params import load_quarter_car_parameters, shipped_quarter_car_sets

DEFAULT_MODELS = ("traditional", "dmax")
DEFAULT_ROADS = ("iso_E_15mps", "iso_E_25mps", "band_1_3p5hz")
DEFAULT_AMPLITUDES_MM = (5.0, 25.0, 50.0)
DEFAULT_OUT = "compare_out"
ROAD_WARMUP_S = 2.0  # metrics of a road run start after the 1 s fade-in and 1 s more
MIN_ROAD_METRIC_S = 3.0  # and need at least this long a record after it
_ISO_KEY = re.compile(r"^iso_([A-Ha-h])_(\d+(?:p\d+)?)mps$")
_BAND_KEY = re.compile(r"^band_(\d+(?:p\d+)?)_(\d+(?:p\d+)?)hz$")


def _num(text: str) -> float:
    return float(text.replace("p", "."))


def parse_road_key(key: str) -> dict:
    """'iso_E_15mps' -> ISO class E at 15 m/s; 'band_1_3p5hz' -> the 1-3.5 Hz band road."""
    m = _ISO_KEY.match(key)
    if m:
        speed = _num(m.group(2))
        if speed <= 0:
            raise ValueError(f"--roads {key}: speed must be > 0 m/s")
        return {"kind": "iso", "road_class": m.group(1).upper(), "speed_m_s": speed}
    m = _BAND_KEY.match(key)
    if m:
        lo, hi = _num(m.group(1)), _num(m.group(2))
        if not 0 < lo < hi:
            raise ValueError(f"--roads {key}: need 0 < low < high Hz")
        return {"kind": "band", "f_min_hz": lo, "f_max_hz": hi}
    raise ValueError(f"--roads: unknown road {key!r}; use iso_<A-H>_<speed>mps (e.g. iso_E_15mps, "
                     f"iso_C_22p5mps) or band_<low>_<high>hz (e.g. band_1_3p5hz)")


@dataclass(frozen=True)
class Settings:
    amplitudes_mm: tuple
    frequencies_hz: tuple
    directions: str
    excitation: str
    roads: tuple
    road_length_m: float
    road_seed: int
    band_road_class: str
    band_speed_m_s: float
    bump_amplitude_mm: float
    sweep: bool
    run_roads: bool
    bump: bool


# ------------------------------------------------------------------ worker tasks
def _task_static(params):
    from qzs_drake.analyses.ride_metrics import linear_modes, static_characteristics

    sc = static_characteristics(params)
    lm = linear_modes(params)
    return {"static": {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in sc.__dict__.items()},
            "linear_frequencies_hz": lm.undamped_frequencies_hz,
            "modes": [m.__dict__ for m in lm.modes]}


def _task_sweep(params, amplitude_mm, frequencies_hz, direction, excitation):
    from qzs_drake.analyses.quarter_car_rig import resonance, transmissibility_curves

    curves = transmissibility_curves(params, amplitude_mm, frequencies_hz, direction, excitation=excitation)
    return {"curves": [c.as_dict() for c in curves], "resonance": resonance(curves)}


def _make_road(spec, settings: Settings):
    from qzs_drake.physics.road_profiles import band_limited_road, iso8608_road

    if spec["kind"] == "iso":
        return iso8608_road(spec["road_class"], spec["speed_m_s"], settings.road_length_m, seed=settings.road_seed)
    return band_limited_road(spec["f_min_hz"], spec["f_max_hz"], settings.band_road_class,
                             settings.band_speed_m_s, settings.road_length_m, seed=settings.road_seed)


def _history(rec, t_end_s=None, step=5):
    w = rec.window(None, t_end_s)
    return {"t_s": rec.t_s[w][::step].tolist(), "road_m": rec.road_m[w][::step].tolist(),
            "a_s_m_s2": rec.a_s_m_s2[w][::step].tolist(), "a_u_m_s2": rec.a_u_m_s2[w][::step].tolist(),
            "travel_m": rec.travel_m[w][::step].tolist(), "z_s_m": rec.z_s_m[w][::step].tolist()}


def _task_road(params, key, settings: Settings):
    from qzs_drake.analyses.ride_metrics import ride_metrics, simulate_ride

    rec = simulate_ride(params, _make_road(parse_road_key(key), settings))
    m = ride_metrics(rec, ROAD_WARMUP_S)
    return {"metrics": m.as_dict(), "history": _history(rec, ROAD_WARMUP_S + 8.0, step=2)}


def _task_bump(params, amplitude_mm):
    from qzs_drake.analyses.ride_metrics import bump_test

    b = bump_test(params, amplitude_mm * 1e-3)
    return {"metrics": b.metrics.as_dict(), "returns_to_equilibrium": b.returns_to_equilibrium,
            "final_travel_mm": b.final_travel_mm, "other_stable_equilibria_mm": b.other_stable_equilibria_mm,
            "history": _history(b.record)}


def _run(task):
    kind, label, fn, args = task
    t0 = time.perf_counter()
    return kind, label, fn(*args), time.perf_counter() - t0


# ----------------------------------------------------------------------- driver
def _load_models(names):
    models, seen = {}, {}
    for name in names:
        params = load_quarter_car_parameters(name)
        key = params.name
        if key in models:
            seen[key] = seen.get(key, 1) + 1
            key = f"{key}#{seen[key]}"
        models[key] = params
    return models


def _tasks(models, s: Settings):
    tasks = []
    for key, p in models.items():
        tasks.append(("static", (key,), _task_static, (p,)))
        if s.sweep:
            for a in s.amplitudes_mm:
                tasks.append(("sweep", (key, a), _task_sweep, (p, a, s.frequencies_hz, s.directions, s.excitation)))
        if s.run_roads:
            for r in s.roads:
                tasks.append(("road", (key, r), _task_road, (p, r, s)))
        if s.bump:
            tasks.append(("bump", (key,), _task_bump, (p, s.bump_amplitude_mm)))
    # longest first, so the processes finish together
    order = {"sweep": 0, "road": 1, "bump": 2, "static": 3}
    return sorted(tasks, key=lambda t: order[t[0]])


def run_comparison(models, settings: Settings, jobs: int = 1, progress=None) -> dict:
    """Run every task; returns raw results {model: {"static":.., "sweep": {a:..}, "road": {k:..}, "bump":..}}."""
    tasks = _tasks(models, settings)
    raw = {k: {"sweep": {}, "road": {}} for k in models}
    done = 0

    def store(kind, label, result, seconds):
        nonlocal done
        done += 1
        key = label[0]
        if kind == "sweep":
            raw[key]["sweep"][label[1]] = result
        elif kind == "road":
            raw[key]["road"][label[1]] = result
        else:
            raw[key][kind] = result
        if progress:
            what = " ".join(str(x) for x in label[1:])
            what = f"{what} mm" if kind == "sweep" else what
            progress(f"[{done:>2}/{len(tasks)}] {key}: {kind} {what} ({seconds:.1f} s)")

    if jobs <= 1:
        for task in tasks:
            store(*_run(task))
    else:
        import multiprocessing

        with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = [pool.submit(_run, t) for t in tasks]
            for fut in as_completed(futures):
                store(*fut.result())
    return raw


def _fmt_amp(a: float) -> str:
    return f"{a:g}"


def summarise(models, raw, settings: Settings) -> dict:
    """The JSON table (issue 3 point 5 shape, plus details)."""
    out = {}
    for key, p in models.items():
        r = raw[key]
        st = r["static"]["static"]
        first_road = settings.roads[0] if settings.run_roads and settings.roads else None
        primary = r["road"][first_road]["metrics"] if first_road else None
        band = st["qzs_band_wheel_travel_m"]
        out[key] = {
            "equilibrium_stiffness_n_per_mm": st["equilibrium_wheel_rate_n_per_m"] * 1e-3,
            "linear_frequencies_hz": sorted(r["static"]["linear_frequencies_hz"]),
            "resonance": {_fmt_amp(a): r["sweep"][a]["resonance"] for a in settings.amplitudes_mm
                          if a in r["sweep"]},
            "road_attenuation": {k: r["road"][k]["metrics"]["attenuation"] for k in settings.roads
                                 if k in r["road"]},
            "bump_attenuation": r["bump"]["metrics"]["attenuation"] if "bump" in r else None,
            "returns_to_equilibrium_after_bump": r["bump"]["returns_to_equilibrium"] if "bump" in r else None,
            "comfort_wk_rms_m_s2": primary["comfort_wk_rms_m_s2"] if primary else None,
            "comfort_class": primary["comfort_class"] if primary else None,
            "suspension_travel_rms_mm": primary["suspension_travel_rms_mm"] if primary else None,
            "tyre_load_rms_n": primary["tyre_load_rms_n"] if primary else None,
            "primary_road": first_road,
            "source": p.source_path,
            "suspension_type": p.suspension.type,
            "equilibrium_strut_stiffness_n_per_mm": st["equilibrium_strut_stiffness_n_per_m"] * 1e-3,
            "minimum_strut_stiffness_n_per_mm": st["minimum_strut_stiffness_n_per_m"] * 1e-3,
            "qzs_band_wheel_travel_mm": None if band is None else [band[0] * 1e3, band[1] * 1e3],
            "other_stable_equilibria_wheel_travel_mm": [x * 1e3 for x in st["other_stable_equilibria_wheel_travel_m"]],
            "bump": None if "bump" not in r else {k: v for k, v in r["bump"].items() if k != "history"},
            "roads": {k: v["metrics"] for k, v in r["road"].items()},
            "transmissibility": [c for a in settings.amplitudes_mm if a in r["sweep"] for c in r["sweep"][a]["curves"]],
        }
    return {"models": out, "settings": {
        "amplitudes_mm": list(settings.amplitudes_mm), "frequencies_hz": [settings.frequencies_hz[0],
                                                                          settings.frequencies_hz[-1],
                                                                          len(settings.frequencies_hz)],
        "directions": settings.directions, "sweep_excitation": settings.excitation,
        "transmissibility": "RMS(chassis displacement) / RMS(wheel displacement), means removed",
        "roads": list(settings.roads), "road_length_m": settings.road_length_m, "road_seed": settings.road_seed,
        "band_road": {"class": settings.band_road_class, "speed_m_s": settings.band_speed_m_s},
        "bump_amplitude_mm": settings.bump_amplitude_mm,
        "attenuation": "a_rms chassis / a_rms wheel (lower is better)",
        "equilibrium_stiffness": "wheel rate at the static equilibrium"}}


def _cell(v, fmt="{:.3f}"):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, float) and math.isnan(v):
        return "nan"
    return fmt.format(v)


def format_table(table: dict) -> str:
    models = table["models"]
    names = list(models)
    rows = [("", names)]

    def row(label, fn):
        rows.append((label, [fn(models[n]) for n in names]))

    row("equilibrium stiffness, wheel (N/mm)", lambda m: _cell(m["equilibrium_stiffness_n_per_mm"]))
    row("  at the strut (N/mm)", lambda m: _cell(m["equilibrium_strut_stiffness_n_per_mm"]))
    row("  strut minimum (N/mm)", lambda m: _cell(m["minimum_strut_stiffness_n_per_mm"]))
    row("QZS band, wheel travel (mm)", lambda m: "-" if m["qzs_band_wheel_travel_mm"] is None else
        "{:+.1f} .. {:+.1f}".format(*m["qzs_band_wheel_travel_mm"]))
    row("other stable equilibria (mm)", lambda m: ", ".join(f"{x:+.1f}" for x in
                                                            m["other_stable_equilibria_wheel_travel_mm"]) or "-")
    row("linearised frequencies (Hz)", lambda m: ", ".join(_cell(f, "{:.3f}") for f in m["linear_frequencies_hz"]))
    amps = sorted({a for m in models.values() for a in m["resonance"]}, key=float)
    for a in amps:
        row(f"resonance @{a} mm: f (Hz) / peak", lambda m, a=a: "-" if a not in m["resonance"] else
            "{:.3f} / {:.3f} {}".format(m["resonance"][a]["frequency_hz"], m["resonance"][a]["peak"],
                                       m["resonance"][a]["direction"]))
    roads = [k for m in models.values() for k in m["road_attenuation"]]
    for k in dict.fromkeys(roads):
        row(f"attenuation {k}", lambda m, k=k: _cell(m["road_attenuation"].get(k)))
    row("bump attenuation", lambda m: _cell(m["bump_attenuation"]))
    row("returns to equilibrium after bump", lambda m: _cell(m["returns_to_equilibrium_after_bump"]))
    row("  final travel after bump (mm)", lambda m: _cell(None if m["bump"] is None else m["bump"]["final_travel_mm"],
                                                           "{:+.2f}"))
    row("comfort Wk rms (m/s^2)", lambda m: _cell(m["comfort_wk_rms_m_s2"]))
    row("  ISO 2631-1 class", lambda m: m["comfort_class"] or "-")
    row("suspension travel rms (mm)", lambda m: _cell(m["suspension_travel_rms_mm"], "{:.1f}"))
    row("tyre load rms (N)", lambda m: _cell(m["tyre_load_rms_n"], "{:.0f}"))
    w0 = max(len(r[0]) for r in rows)
    widths = [max(len(str(r[1][i])) for r in rows) for i in range(len(names))]
    lines = []
    for j, (label, cells) in enumerate(rows):
        lines.append(label.ljust(w0) + "  " + "  ".join(str(c).rjust(w) for c, w in zip(cells, widths)))
        if j == 0:
            lines.append("-" * len(lines[0]))
    primary = next((m["primary_road"] for m in models.values() if m["primary_road"]), None)
    if primary:
        lines.append(f"(comfort, travel and tyre load on {primary}; attenuation = a_rms chassis / a_rms wheel)")
    return "\n".join(lines)


# ------------------------------------------------------------------------ plots
def write_plots(models, raw, table, settings: Settings, out_dir: Path) -> list:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    files = []
    colours = dict(zip(models, plt.rcParams["axes.prop_cycle"].by_key()["color"] * 4))

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for key in models:
        st = raw[key]["static"]["static"]
        d = np.array(st["wheel_travel_m"]) * 1e3
        ax1.plot(d, np.array(st["wheel_force_n"]), color=colours[key], label=key)
        ax2.plot(d, np.array(st["wheel_rate_n_per_m"]) * 1e-3, color=colours[key], label=key)
    ax1.set(xlabel="wheel travel from static, compression + (mm)", ylabel="suspension force at the wheel (N)",
            title="static force-deflection")
    ax2.axhline(0.0, color="k", lw=0.6)
    ax2.set(xlabel="wheel travel from static, compression + (mm)", ylabel="wheel rate (N/mm)",
            title="tangent stiffness")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.tight_layout()
    files.append(out_dir / "static_curves.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

    for a in settings.amplitudes_mm:
        if not any(a in raw[k]["sweep"] for k in models):
            continue
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for key in models:
            for c in raw[key]["sweep"].get(a, {}).get("curves", []):
                ax.loglog(c["frequency_hz"], c["rms_ratio"], ls="-" if c["direction"] == "up" else "--",
                          color=colours[key], label=f"{key} {c['direction']}")
        ax.axhline(1.0, color="k", lw=0.6)
        ax.set(xlabel="frequency (Hz)", ylabel="RMS chassis / RMS wheel",
               title=f"transmissibility, {a:g} mm {'hub' if settings.excitation == 'hub' else 'road'} amplitude")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        files.append(out_dir / f"transmissibility_{a:g}mm.png")
        fig.savefig(files[-1], dpi=110)
        plt.close(fig)

    for kind, keys in (("road", [k for k in settings.roads if settings.run_roads]),
                       ("bump", ["bump"] if settings.bump else [])):
        for rk in keys:
            fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
            for key in models:
                res = raw[key]["road"].get(rk) if kind == "road" else raw[key].get("bump")
                if res is None:
                    continue
                h = res["history"]
                t = np.array(h["t_s"])
                axes[0].plot(t, np.array(h["a_s_m_s2"]), color=colours[key], lw=0.9, label=f"{key} chassis")
                axes[1].plot(t, np.array(h["a_u_m_s2"]), color=colours[key], lw=0.7, label=f"{key} wheel")
                axes[2].plot(t, np.array(h["travel_m"]) * 1e3, color=colours[key], lw=0.9, label=key)
            axes[0].set_ylabel("chassis acc. (m/s^2)")
            axes[1].set_ylabel("wheel acc. (m/s^2)")
            axes[2].set_ylabel("wheel travel (mm)")
            axes[2].set_xlabel("time (s)")
            axes[0].set_title(f"{rk}: time histories" if kind == "road" else
                              f"bump {settings.bump_amplitude_mm:g} mm: time histories")
            for ax in axes:
                ax.grid(True, alpha=0.3)
                ax.legend(fontsize=8, loc="upper right")
            fig.tight_layout()
            files.append(out_dir / (f"road_{rk}.png" if kind == "road" else "bump.png"))
            fig.savefig(files[-1], dpi=110)
            plt.close(fig)
    return files


# ------------------------------------------------------------------------- CLI
def _parser():
    p = argparse.ArgumentParser(
        prog="python -m qzs_drake.compare",
        description="Compare quarter-car suspensions (seed 001): statics, linear modes, transmissibility, "
                    "roads, bump, comfort.  Models are shipped parameter sets "
                    f"({', '.join(shipped_quarter_car_sets())}) or paths to qzs-quarter-car/1 JSON files.")
    p.add_argument("models", nargs="*", default=list(DEFAULT_MODELS),
                   help=f"models to compare (default: {' '.join(DEFAULT_MODELS)})")
    p.add_argument("--out", default=DEFAULT_OUT, help=f"folder for PNG plots (default: ./{DEFAULT_OUT})")
    p.add_argument("--json", metavar="FILE", help="also write the table as JSON to FILE")
    p.add_argument("--no-plots", action="store_true", help="write no PNG plots")
    p.add_argument("--no-sweep", action="store_true", help="skip the transmissibility sweeps")
    p.add_argument("--no-roads", action="store_true", help="skip the road runs")
    p.add_argument("--no-bump", action="store_true", help="skip the bump run")
    p.add_argument("--amplitudes-mm", type=float, nargs="+", default=list(DEFAULT_AMPLITUDES_MM),
                   metavar="MM", help="sweep amplitudes, 0-pk mm (default: 5 25 50)")
    p.add_argument("--f-min-hz", type=float, default=0.1, help="lowest sweep frequency (default 0.1)")
    p.add_argument("--f-max-hz", type=float, default=15.0, help="highest sweep frequency (default 15)")
    p.add_argument("--n-frequencies", type=int, default=50, help="log-spaced sweep frequencies (default 50)")
    p.add_argument("--direction", choices=("up", "down", "both"), default="both",
                   help="sweep direction(s), state carried between frequencies (default both)")
    p.add_argument("--sweep-excitation", choices=("hub", "road"), default="hub",
                   help="hub: wheel-hub motion imposed, as seed 001 (default); road: through the tyre")
    p.add_argument("--roads", nargs="+", default=list(DEFAULT_ROADS), metavar="ROAD",
                   help="roads: iso_<A-H>_<speed>mps and/or band_<lo>_<hi>hz, 'p' for a decimal point "
                        f"(default: {' '.join(DEFAULT_ROADS)}); the first sets comfort, travel, tyre load")
    p.add_argument("--road-length-m", type=float, default=300.0, help="road length (default 300 m)")
    p.add_argument("--road-seed", type=int, default=0, help="seed of the random road phases (default 0)")
    p.add_argument("--band-class", default="E", help="ISO class of the band road's spectrum (default E)")
    p.add_argument("--band-speed-mps", type=float, default=15.0, help="speed on the band road (default 15)")
    p.add_argument("--bump-amplitude-mm", type=float, default=50.0, help="bump height (default 50 mm)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                   help=f"worker processes (default: {os.cpu_count() or 1}, the CPU count)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    return p


def settings_from_args(args) -> Settings:
    """Checked ``Settings`` from parsed arguments (``ValueError`` names the flag)."""
    from qzs_drake.analyses.quarter_car_rig import default_frequencies_hz
    from qzs_drake.physics.road_profiles import iso8608_gd0_m3

    for a in args.amplitudes_mm:
        if not (math.isfinite(a) and a > 0):
            raise ValueError(f"--amplitudes-mm: every amplitude must be > 0, got {a:g}")
    if not (0 < args.f_min_hz < args.f_max_hz):
        raise ValueError(f"--f-min-hz/--f-max-hz: need 0 < min < max, got {args.f_min_hz:g}, {args.f_max_hz:g}")
    if args.n_frequencies < 2:
        raise ValueError(f"--n-frequencies: need at least 2, got {args.n_frequencies}")
    iso8608_gd0_m3(args.band_class)
    if not args.band_speed_mps > 0:
        raise ValueError(f"--band-speed-mps: speed must be > 0 m/s, got {args.band_speed_mps:g}")
    if not args.road_length_m > 0:
        raise ValueError(f"--road-length-m: must be > 0, got {args.road_length_m:g}")
    for key in args.roads:
        spec = parse_road_key(key)
        speed = spec["speed_m_s"] if spec["kind"] == "iso" else args.band_speed_mps
        if args.road_length_m / speed < ROAD_WARMUP_S + MIN_ROAD_METRIC_S:
            raise ValueError(f"--road-length-m: {args.road_length_m:g} m at {speed:g} m/s ({key}) lasts "
                             f"{args.road_length_m / speed:.1f} s; needs at least "
                             f"{(ROAD_WARMUP_S + MIN_ROAD_METRIC_S) * speed:g} m "
                             f"({ROAD_WARMUP_S:g} s warm-up + {MIN_ROAD_METRIC_S:g} s)")
    if not args.bump_amplitude_mm > 0:
        raise ValueError(f"--bump-amplitude-mm: must be > 0, got {args.bump_amplitude_mm:g}")
    if args.jobs < 1:
        raise ValueError(f"--jobs: must be >= 1, got {args.jobs}")
    return Settings(
        amplitudes_mm=tuple(dict.fromkeys(float(a) for a in args.amplitudes_mm)),
        frequencies_hz=tuple(default_frequencies_hz(args.f_min_hz, args.f_max_hz, args.n_frequencies).tolist()),
        directions=args.direction, excitation=args.sweep_excitation, roads=tuple(dict.fromkeys(args.roads)),
        road_length_m=float(args.road_length_m), road_seed=int(args.road_seed),
        band_road_class=args.band_class.upper(), band_speed_m_s=float(args.band_speed_mps),
        bump_amplitude_mm=float(args.bump_amplitude_mm), sweep=not args.no_sweep, run_roads=not args.no_roads,
        bump=not args.no_bump)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def prepare(argv=None):
    """(args, settings, models) for a command line, as ``main`` would run it (for notebooks)."""
    args = _parser().parse_args(argv)
    return args, settings_from_args(args), _load_models(args.models)


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    say = (lambda msg: None) if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    try:
        settings = settings_from_args(args)
        models = _load_models(args.models)
    except (ParameterError, ValueError) as exc:
        print(f"compare: error: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    jobs = min(args.jobs, max(1, len(_tasks(models, settings))))
    say(f"compare: {', '.join(models)}; {len(_tasks(models, settings))} tasks on {jobs} process(es)")
    raw = run_comparison(models, settings, jobs=jobs, progress=say)
    table = summarise(models, raw, settings)
    print(format_table(table))
    if args.json:
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(_jsonable(table), indent=1))
        say(f"compare: wrote {path}")
    if not args.no_plots:
        files = write_plots(models, raw, table, settings, Path(args.out))
        say(f"compare: wrote {len(files)} plots to {args.out}/")
    say(f"compare: done in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
