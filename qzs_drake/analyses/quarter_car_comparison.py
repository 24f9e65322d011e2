"""The quarter-car comparison (seed 001) as an analysis: the road-key grammar, the settings,
the tasks (statics and linear modes, stepped-sine sweeps, roads, the bump), running them in
worker processes, the summary table and the range warnings of each model.

``qzs_drake.apps.compare`` only parses the command line, calls :func:`compare_models` and
writes what it returns, a :class:`~qzs_drake.analyses.quarter_car_comparison_result.ComparisonResult`
(typed task results and summary rows; ``to_json_dict()`` is the command's JSON,
``to_dataframe()`` and ``plot()`` the result as data).  :func:`run_comparison` and
:func:`summarise` give the same as plain data (dicts of numbers and lists).

Road keys: ``iso_<A-H>_<speed>mps`` (ISO 8608 class at a speed, e.g. ``iso_E_15mps``,
``iso_C_22p5mps``) and ``band_<low>_<high>hz`` (the band-limited road, e.g. ``band_1_3p5hz``);
``p`` is a decimal point.
"""

from __future__ import annotations

import multiprocessing
import re
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

from qzs_drake.analyses.quarter_car_comparison_result import (BumpRun, ComparisonResult, ModelRuns, ModelSummary,
                                                             RoadRun, StaticRun, SweepRun)
from qzs_drake.analyses.hbm.sweep import hbm_transmissibility_curves
from qzs_drake.analyses.quarter_car_rig import (default_frequencies_hz, refuse_sensor_terms, resonance,
                                                transmissibility_curves)
from qzs_drake.analyses.road_realisations import mean_ride_metrics
from qzs_drake.analyses.ride_metrics import bump_test, linear_modes, ride_metrics, simulate_ride, static_characteristics
from qzs_drake.analyses.validity import excitation_warnings
from qzs_drake.analyses.worker_pools import quiet_worker, starting_workers, stop_pool
from qzs_drake.diagrams.quarter_car import as_quarter_car_model, quarter_car_layout, rest_state
from qzs_drake.errors import InputError
from qzs_drake.physics.road_profiles import band_limited_road, iso8608_road
from qzs_drake.plotting.ride import NO_STOPS_LABEL

# the defaults of Settings and of ``python -m qzs_drake.compare``
DEFAULT_ROADS = ("iso_E_15mps", "iso_E_25mps", "band_1_3p5hz")
DEFAULT_AMPLITUDES_MM = (5.0, 25.0, 50.0)
DEFAULT_F_MIN_HZ = 0.1
DEFAULT_F_MAX_HZ = 15.0
DEFAULT_N_FREQUENCIES = 50  # log-spaced over [DEFAULT_F_MIN_HZ, DEFAULT_F_MAX_HZ]
DEFAULT_ROAD_LENGTH_M = 300.0
DEFAULT_ROAD_SEEDS = 3  # random-phase realisations per road: the mean and a 95 % Student-t interval (issue 19)
DEFAULT_BAND_ROAD_CLASS = "E"
DEFAULT_BAND_SPEED_M_S = 15.0
DEFAULT_BUMP_AMPLITUDE_MM = 50.0
DEFAULT_NO_STOPS_AMPLITUDES_MM = (50.0,)  # also swept without the end stops (seed 001 Fig. 24's setting)
NO_STOPS = NO_STOPS_LABEL  # the key suffix of a model without its end stops (its legends' label too)

ROAD_WARMUP_S = 2.0  # metrics of a road run start after the 1 s fade-in and 1 s more
MIN_ROAD_METRIC_S = 3.0  # and need at least this long a record after it
_ISO_KEY = re.compile(r"^iso_([A-Ha-h])_(\d+(?:p\d+)?)mps$")
_BAND_KEY = re.compile(r"^band_(\d+(?:p\d+)?)_(\d+(?:p\d+)?)hz$")


def _num(text: str) -> float:
    return float(text.replace("p", "."))


def parse_road_key(key: str) -> dict:
    """'iso_E_15mps' -> ISO class E at 15 m/s; 'band_1_3p5hz' -> the 1-3.5 Hz band road.

    Parameters
    ----------
    key : str
        ``iso_<A-H>_<speed>mps`` or ``band_<low>_<high>hz``; ``p`` is a decimal point.

    Returns
    -------
    dict
        ``{"kind": "iso", "road_class", "speed_m_s"}`` or ``{"kind": "band", "f_min_hz", "f_max_hz"}``.

    Raises
    ------
    qzs_drake.errors.InputError
        An unknown key, a speed <= 0, or a band with low >= high (naming ``--roads``).

    Examples
    --------
    >>> parse_road_key("iso_c_22p5mps")
    {'kind': 'iso', 'road_class': 'C', 'speed_m_s': 22.5}
    >>> parse_road_key("band_1_3p5hz")
    {'kind': 'band', 'f_min_hz': 1.0, 'f_max_hz': 3.5}
    >>> parse_road_key("band_3_1hz")
    Traceback (most recent call last):
    ...
    qzs_drake.errors.InputError: --roads band_3_1hz: need 0 < low < high Hz
    """
    m = _ISO_KEY.match(key)
    if m:
        speed = _num(m.group(2))
        if speed <= 0:
            raise InputError(f"--roads {key}: speed must be > 0 m/s")
        return {"kind": "iso", "road_class": m.group(1).upper(), "speed_m_s": speed}
    m = _BAND_KEY.match(key)
    if m:
        lo, hi = _num(m.group(1)), _num(m.group(2))
        if not 0 < lo < hi:
            raise InputError(f"--roads {key}: need 0 < low < high Hz")
        return {"kind": "band", "f_min_hz": lo, "f_max_hz": hi}
    raise InputError(f"--roads: unknown road {key!r}; use iso_<A-H>_<speed>mps (e.g. iso_E_15mps, "
                     f"iso_C_22p5mps) or band_<low>_<high>hz (e.g. band_1_3p5hz)")


def _default_frequencies_hz() -> tuple:
    return tuple(default_frequencies_hz(DEFAULT_F_MIN_HZ, DEFAULT_F_MAX_HZ, DEFAULT_N_FREQUENCIES).tolist())


@dataclass(frozen=True)
class Settings:
    """What a comparison runs (``python -m qzs_drake.compare``'s flags); ``Settings()`` is the
    command's defaults.

    Parameters
    ----------
    amplitudes_mm : tuple of float
        Sweep amplitudes, mm (0-pk hub or road motion).
    frequencies_hz : tuple of float
        Sweep frequencies, Hz.
    directions : {"up", "down", "both"}
    excitation : {"hub", "road"}
        What the sweeps drive.
    roads : tuple of str
        Road keys (:func:`parse_road_key`); the first is the primary road of the table.
    road_length_m : float
        Length of each road run, m.
    road_seed : int
        Seed of the first realisation of each random road; realisation i has seed ``road_seed + i``.
    road_seeds : int
        Realisations (random-phase seeds) per road, >= 1, each a task of its own: the table's road
        metrics are their means, with the 95 % Student-t interval when >= 2
        (:mod:`qzs_drake.analyses.road_realisations`; issue 19 item 5). Default 3.
    band_road_class : str
        ISO 8608 class of the band-limited roads' spectrum level.
    band_speed_m_s : float
        Speed on the band-limited roads, m/s.
    bump_amplitude_mm : float
        Height of the bump, mm.
    sweep, run_roads, bump : bool
        Which task kinds run.
    method : str
        How the sweeps are computed, a key of ``SWEEP_METHODS`` ("stepped_sine", "hbm").
    no_stops : bool
        Every model without its end stops (``compare --no-stops``: seed 001's setting, whose Fig. 24
        compares the models at 50 mm and mentions no stops); the models' keys end in " (no stops)".
    no_stops_amplitudes_mm : tuple of float
        With stops (``no_stops`` False), the sweep amplitudes at which each model is *also* swept
        without its stops, as the extra model "<key> (no stops)" (statics and those sweeps only):
        the real car and the seed's side by side (issue 19).  Default (50,); () for none.
    """

    amplitudes_mm: tuple = DEFAULT_AMPLITUDES_MM
    frequencies_hz: tuple = field(default_factory=_default_frequencies_hz)
    directions: str = "both"
    excitation: str = "hub"
    roads: tuple = DEFAULT_ROADS
    road_length_m: float = DEFAULT_ROAD_LENGTH_M
    road_seed: int = 0
    road_seeds: int = DEFAULT_ROAD_SEEDS
    band_road_class: str = DEFAULT_BAND_ROAD_CLASS
    band_speed_m_s: float = DEFAULT_BAND_SPEED_M_S
    bump_amplitude_mm: float = DEFAULT_BUMP_AMPLITUDE_MM
    sweep: bool = True
    run_roads: bool = True
    bump: bool = True
    method: str = "stepped_sine"  # a key of SWEEP_METHODS
    no_stops: bool = False
    no_stops_amplitudes_mm: tuple = DEFAULT_NO_STOPS_AMPLITUDES_MM


def _stepped_sine_curves(model, amplitude_mm, frequencies_hz, direction, excitation):
    return transmissibility_curves(model, amplitude_mm, frequencies_hz, direction, excitation=excitation)


def _harmonic_balance_curves(model, amplitude_mm, frequencies_hz, direction, excitation):
    return hbm_transmissibility_curves(model, amplitude_mm, frequencies_hz, direction, excitation=excitation)


# How the transmissibility sweeps are computed (``compare --method``): each takes the car's RigModel
# and returns the ``TransmissibilityCurve`` list of ``qzs_drake.analyses.quarter_car_rig.transmissibility_curves``.
SWEEP_METHODS = {"stepped_sine": _stepped_sine_curves, "hbm": _harmonic_balance_curves}


# ------------------------------------------------------------------ worker tasks
def _task_static(model):
    return StaticRun(static_characteristics(model), linear_modes(model))


def _task_sweep(model, amplitude_mm, frequencies_hz, direction, excitation, method="stepped_sine"):
    curves = SWEEP_METHODS[method](model, amplitude_mm, frequencies_hz, direction, excitation)
    stops = quarter_car_layout(model).end_stops
    clearances = None if stops is None else (stops.bump.clearance_m, stops.rebound.clearance_m)
    return SweepRun(tuple(curves), resonance(curves, clearances))


def _make_road(spec, settings: Settings, seed: int):
    if spec["kind"] == "iso":
        return iso8608_road(spec["road_class"], spec["speed_m_s"], settings.road_length_m, seed=seed)
    return band_limited_road(spec["f_min_hz"], spec["f_max_hz"], settings.band_road_class,
                             settings.band_speed_m_s, settings.road_length_m, seed=seed)


def _history(rec, t_end_s=None, step=5):
    w = rec.window(None, t_end_s)
    return {"t_s": rec.t_s[w][::step].tolist(), "road_m": rec.road_m[w][::step].tolist(),
            "a_s_m_s2": rec.a_s_m_s2[w][::step].tolist(), "a_u_m_s2": rec.a_u_m_s2[w][::step].tolist(),
            "travel_m": rec.travel_m[w][::step].tolist(), "z_s_m": rec.z_s_m[w][::step].tolist()}


def _task_road(model, key, settings: Settings, seed: int):
    """One realisation of one road; the history only for the first (the plots show one)."""
    rec = simulate_ride(model, _make_road(parse_road_key(key), settings, seed))
    history = _history(rec, ROAD_WARMUP_S + 8.0, step=2) if seed == settings.road_seed else {}
    return RoadRun(ride_metrics(rec, ROAD_WARMUP_S), history)


def _road_seeds(s: Settings) -> tuple:
    if s.road_seeds < 1:
        raise InputError(f"--road-seeds: must be >= 1, got {s.road_seeds}")
    return tuple(range(s.road_seed, s.road_seed + s.road_seeds))


def combine_realisations(parts: dict) -> RoadRun:
    """One road's realisations ``{seed: RoadRun}`` as one ``RoadRun``: the mean metrics
    (:func:`~qzs_drake.analyses.road_realisations.mean_ride_metrics`), the first seed's history,
    every realisation's metrics and seed."""
    seeds = tuple(sorted(parts))
    metrics = tuple(parts[k].metrics for k in seeds)
    return RoadRun(mean_ride_metrics(metrics), parts[seeds[0]].history, metrics, seeds)


def _task_bump(model, amplitude_mm):
    b = bump_test(model, amplitude_mm * 1e-3)
    return BumpRun(b.metrics, b.returns_to_equilibrium, b.final_travel_mm, b.other_stable_equilibria_mm,
                   _history(b.record))


def _run(task):
    kind, label, fn, args = task
    t0 = time.perf_counter()
    return kind, label, fn(*args), time.perf_counter() - t0


# ----------------------------------------------------------------------- driver
def without_stops(model):
    """The quarter car without its end-stop elements, named "<name> (no stops)" (the seed's setting)."""
    model = as_quarter_car_model(model)
    for e in quarter_car_layout(model).suspension:
        if e.TYPE == "end_stops":
            model = model.without_element(e.name)
    return model.with_(name=model.name + NO_STOPS)


def comparison_models(models, s: Settings) -> dict:
    """The models a comparison runs: each without its stops (``s.no_stops``), or each and, when it has
    stops and ``s.no_stops_amplitudes_mm`` is set, also "<key> (no stops)" (statics and those sweeps)."""
    models = {k: as_quarter_car_model(m) for k, m in models.items()}
    if s.no_stops:
        return {k + NO_STOPS: without_stops(m) for k, m in models.items()}
    out = {}
    for k, m in models.items():
        out[k] = m
        if s.sweep and _variant_amplitudes(s) and quarter_car_layout(m).end_stops is not None:
            out[k + NO_STOPS] = without_stops(m)
    return out


def _variant_amplitudes(s: Settings) -> tuple:
    return tuple(a for a in s.no_stops_amplitudes_mm if a in s.amplitudes_mm)


def _is_variant(key: str, s: Settings) -> bool:
    return not s.no_stops and key.endswith(NO_STOPS)


def _tasks(models, s: Settings):
    tasks = []
    for key, p in models.items():
        tasks.append(("static", (key,), _task_static, (p,)))
        if _is_variant(key, s):  # the seed's setting beside the real car: statics and those sweeps only
            for a in (_variant_amplitudes(s) if s.sweep else ()):
                tasks.append(("sweep", (key, a), _task_sweep, (p, a, s.frequencies_hz, s.directions, s.excitation,
                                                                   s.method)))
            continue
        if s.sweep:
            for a in s.amplitudes_mm:
                tasks.append(("sweep", (key, a), _task_sweep, (p, a, s.frequencies_hz, s.directions, s.excitation,
                                                                   s.method)))
        if s.run_roads:
            for r in s.roads:
                for seed in _road_seeds(s):
                    tasks.append(("road", (key, r, seed), _task_road, (p, r, s, seed)))
        if s.bump:
            tasks.append(("bump", (key,), _task_bump, (p, s.bump_amplitude_mm)))
    # longest first, so the processes finish together
    order = {"sweep": 0, "road": 1, "bump": 2, "static": 3}
    return sorted(tasks, key=lambda t: order[t[0]])


def compare_models(models, settings: Settings, jobs: int = 1, progress=None) -> ComparisonResult:
    """Run every task of the comparison and summarise it.

    Parameters
    ----------
    models : dict
        Name -> quarter-car ``RigModel`` (``qzs_drake.params.model_file.load_model("dmax")``, a
        ``qzs-model/1`` car) or ``QuarterCarParameters``; each is read by
        ``qzs_drake.diagrams.quarter_car.quarter_car_layout`` before anything runs (InputError
        for a model that is not a quarter car, naming what it cannot place).
    settings : Settings
        What to run (amplitudes, frequencies, roads, bump, sweep method).
    jobs : int
        Worker processes (1: in this process).
    progress : callable, optional
        ``progress(done, total, message)`` after each task (``message``: which task, its
        time); None: silent.

    Returns
    -------
    ComparisonResult
        Typed task results per model, the summary rows; ``to_json_dict()`` is the command's JSON.
    """
    t0 = time.perf_counter()
    models = {k: as_quarter_car_model(m) for k, m in models.items()}
    for m in models.values():  # refuse a model of another shape before any task runs
        refuse_sensor_terms(m)
        if quarter_car_layout(m).hub_driven:
            raise InputError(f"model {m.name!r} has one body ({m.body_names[0]!r}) on the driven "
                             f"{m.excitation.node!r}; "
                             f"the comparison needs the whole car: sprung and unsprung on a tyre to the road")
    models = comparison_models(models, settings)
    tasks = _tasks(models, settings)
    runs = {k: ModelRuns() for k in models}
    road_parts = {k: {} for k in models}  # model -> road -> {seed: RoadRun}
    done = 0

    def store(kind, label, result, seconds):
        nonlocal done
        done += 1
        key = label[0]
        if kind == "sweep":
            runs[key].sweep[label[1]] = result
        elif kind == "road":
            road_parts[key].setdefault(label[1], {})[label[2]] = result
        else:
            setattr(runs[key], kind, result)
        if progress:
            what = " ".join(str(x) for x in label[1:])
            what = f"{what} mm" if kind == "sweep" else what
            what = f"{label[1]} seed {label[2]}" if kind == "road" else what
            progress(done, len(tasks), f"{key}: {kind} {what} ({seconds:.1f} s)")

    if jobs <= 1:
        for task in tasks:
            store(*_run(task))
    else:
        pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=quiet_worker)
        try:
            with starting_workers():
                futures = [pool.submit(_run, t) for t in tasks]
            for fut in as_completed(futures):
                store(*fut.result())
        except BaseException:
            # Ctrl-C, SIGTERM or a failed task: stop the workers now (they ignore SIGINT; do not wait for them)
            stop_pool(pool)
            raise
        pool.shutdown()
    for key, roads in road_parts.items():
        for r in (r for r in settings.roads if r in roads):  # in the settings' order
            runs[key].road[r] = combine_realisations(roads[r])
    table = summarise(models, {k: r.as_dict() for k, r in runs.items()}, settings)
    return ComparisonResult(dict(models), settings, runs,
                            {k: ModelSummary(**row) for k, row in table["models"].items()}, table["settings"],
                            time.perf_counter() - t0)


def run_comparison(models, settings: Settings, jobs: int = 1, progress=None) -> dict:
    """Run every task; returns raw results {model: {"static":.., "sweep": {a:..}, "road": {k:..}, "bump":..}}
    (plain data: :meth:`ComparisonResult.raw` of :func:`compare_models`).  ``progress``: called with
    one line of text per finished task ("[ 3/24] dmax: sweep 5.0 mm (12.3 s)")."""
    say = None if not progress else (lambda done, total, msg: progress(f"[{done:>2}/{total}] {msg}"))
    return compare_models(models, settings, jobs, say).raw()


def _fmt_amp(a: float) -> str:
    return f"{a:g}"


def summarise(models: dict, raw: dict, settings: Settings) -> dict:
    """The JSON table (issue 3 point 5 shape, plus details).

    Parameters
    ----------
    models : dict
        ``{key: RigModel or QuarterCarParameters}``, as given to :func:`run_comparison`.
    raw : dict
        :func:`run_comparison`'s result.
    settings : Settings
        The settings it ran with.

    Returns
    -------
    dict
        ``{"models": {key: row}, "settings": {...}}``: per model the equilibrium wheel rate
        (N/mm), the linear (undamped) frequencies (Hz), resonances, road and bump
        attenuation, comfort, travel, tyre load, the QZS band and ``warnings``
        (:func:`model_warnings`); what ``python -m qzs_drake.compare --json`` writes.

    Examples
    --------
    Statics and linear modes only (no sweep, road or bump): the traditional car with the constant
    motion ratio (the shipped one has its linkage's MR(z)); its two frequencies are those of the
    undamped two-mass system with the wheel rate MR^2 k:

    >>> import numpy as np
    >>> from qzs_drake.params.model_file import load_model
    >>> car = load_model("traditional", constant_motion_ratio=True)
    >>> settings = Settings(amplitudes_mm=(), frequencies_hz=(1.0,), directions="up", excitation="hub",
    ...                     roads=(), road_length_m=100.0, road_seed=0, road_seeds=1, band_road_class="C",
    ...                     band_speed_m_s=20.0, bump_amplitude_mm=50.0, sweep=False, run_roads=False, bump=False)
    >>> table = summarise({"traditional": car}, run_comparison({"traditional": car}, settings), settings)
    >>> row = table["models"]["traditional"]
    >>> k_w = 0.74627 ** 2 * 14.2e3  # MR^2 K: the file's strut rate 14.2 N/mm at the wheel (seed 001 Eq. 24)
    >>> k_t = car.element("tyre").p["stiffness_n_per_m"]
    >>> K = np.array([[k_w, -k_w], [-k_w, k_w + k_t]])
    >>> M = np.diag(car.masses_kg)
    >>> closed_hz = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * np.pi)
    >>> bool(np.allclose(row["linear_frequencies_hz"], closed_hz, rtol=1e-9))
    True
    >>> bool(np.isclose(row["equilibrium_stiffness_n_per_mm"], k_w * 1e-3)), row["warnings"]
    (True, [])
    """
    out = {}
    for key, p in models.items():
        car = quarter_car_layout(p)
        r = raw[key]
        st = r["static"]["static"]
        first_road = settings.roads[0] if settings.run_roads and settings.roads else None
        primary = r["road"][first_road]["metrics"] if first_road in r["road"] else None  # none: a no-stops variant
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
            "primary_road": first_road if primary else None,
            "source": car.model.source,
            "suspension_type": car.suspension_type,
            "equilibrium_strut_stiffness_n_per_mm": st["equilibrium_strut_stiffness_n_per_m"] * 1e-3,
            "minimum_strut_stiffness_n_per_mm": st["minimum_strut_stiffness_n_per_m"] * 1e-3,
            "qzs_band_wheel_travel_mm": None if band is None else [band[0] * 1e3, band[1] * 1e3],
            "other_stable_equilibria_wheel_travel_mm": [x * 1e3 for x in st["other_stable_equilibria_wheel_travel_m"]],
            "bump": None if "bump" not in r else {k: v for k, v in r["bump"].items() if k != "history"},
            "roads": {k: v["metrics"] for k, v in r["road"].items()},
            "road_intervals": {k: v["intervals"] for k, v in r["road"].items() if "intervals" in v},
            "transmissibility": [c for a in settings.amplitudes_mm if a in r["sweep"] for c in r["sweep"][a]["curves"]],
        }
        out[key]["warnings"] = model_warnings(p, r, settings, out[key])
        out[key]["wheel_travel_limit_mm"] = car.wheel_travel_limit_m * 1e3
        out[key]["end_stops"] = car.end_stops is not None
        static_tyre_n = sum(car.model.masses_kg) * car.model.gravity_m_s2
        out[key]["dynamic_tyre_load_ratio"] = primary["tyre_load_rms_n"] / static_tyre_n if primary else None
        out[key]["suspension_travel_max_mm"] = primary["suspension_travel_max_mm"] if primary else None
        for iv in out[key]["road_intervals"].values():  # the ratio's interval: the tyre load's, scaled
            if "tyre_load_rms_n" in iv:
                t = iv["tyre_load_rms_n"]
                iv["dynamic_tyre_load_ratio"] = {**{k: t[k] / static_tyre_n for k in ("mean", "ci95_low", "ci95_high")},
                                                 "n": t["n"], "values": [v / static_tyre_n for v in t["values"]]}
    return {"models": out, "settings": {
        "amplitudes_mm": list(settings.amplitudes_mm), "frequencies_hz": [settings.frequencies_hz[0],
                                                                          settings.frequencies_hz[-1],
                                                                          len(settings.frequencies_hz)],
        "directions": settings.directions, "sweep_excitation": settings.excitation, "sweep_method": settings.method,
        "transmissibility": "RMS(chassis displacement) / RMS(wheel displacement), means removed",
        "roads": list(settings.roads), "road_length_m": settings.road_length_m, "road_seed": settings.road_seed,
        "road_seeds": settings.road_seeds,
        "road_metrics": ("the mean over the realisations (seeds road_seed .. road_seed + road_seeds - 1); "
                         "road_intervals: mean and two-sided 95 % Student-t interval of each"),
        "band_road": {"class": settings.band_road_class, "speed_m_s": settings.band_speed_m_s},
        "bump_amplitude_mm": settings.bump_amplitude_mm,
        "end_stops": ("none: every model without its end stops (--no-stops)" if settings.no_stops else
                      "with the models' end stops; '<model> (no stops)' is the same model without them, swept at "
                      + (", ".join(f"{a:g}" for a in _variant_amplitudes(settings)) or "no amplitude") + " mm"),
        "attenuation": "a_rms chassis / a_rms wheel (lower is better)",
        "equilibrium_stiffness": "wheel rate at the static equilibrium"}}


MAX_PLAUSIBLE_SAG_M = 0.5  # wheel travel from the spring's free length; passenger cars sag 0.05-0.2 m


def _sweep_warnings(curves, what) -> list:
    """One line per distinct warning of a sweep, with the frequencies where it arose."""
    where = {}
    for c in curves:
        for f, ws in zip(c["frequency_hz"], c.get("warnings", [])):
            for w in ws:
                kind = re.sub(r"[-+]?[0-9][0-9.]*", "#", w)  # the same finding at other numbers
                where.setdefault(kind, []).append((f, c["direction"], w))
    out = []
    for kind, hits in where.items():
        f, way, w = hits[0]
        more = f" and at {len(hits) - 1} more frequencies" if len(hits) > 1 else ""
        out.append(f"{what}: {w} (at {f:.3g} Hz {way}{more})")
    return out


def model_warnings(model_or_params, raw_model: dict, settings: Settings, row: dict) -> list[str]:
    """Where a model's row leaves the range the model was made for (text, one per finding):
    travel past the stops or deeper than their usable compression, the tyre off the ground,
    an absurd static sag, an excitation amplitude beyond the travel.

    Parameters
    ----------
    model_or_params : RigModel or QuarterCarParameters
        The model (``quarter_car_layout`` gives its travel limit and suspension).
    raw_model : dict
        Its entry of :func:`run_comparison`'s result.
    settings : Settings
        The settings it ran with.
    row : dict
        Its row of the table being built (:func:`summarise`).

    Returns
    -------
    list of str
        One line per finding, naming the task (sweep amplitude, road, bump) and where.
    """
    car = quarter_car_layout(model_or_params)
    limit = car.wheel_travel_limit_m
    out = []
    rest = None
    for e in car.suspension:
        linked = e.TYPE == "linkage_strut" and e.law.TYPE == "linear_spring"
        if e.TYPE != "linear_spring" and not linked:
            continue
        rest = rest or rest_state(car.model)
        D = rest.deflections_m[e.name]
        if linked:  # the strut's compression from its free length, at the wheel through MR at rest (issue 19)
            sag = (e.law.p["preload_compression_m"] + float(e.strut_compression(D))) / float(e.motion_ratio(D))
        else:
            sag = D + e.p["preload_compression_m"]  # at the wheel, from its free length
        if sag > MAX_PLAUSIBLE_SAG_M:
            out.append(f"static sag {sag:.4g} m (spring from its free length) is beyond any plausible "
                       f"suspension ({MAX_PLAUSIBLE_SAG_M:g} m): check sprung_mass_kg and stiffness_n_per_mm")
    for a in settings.amplitudes_mm:
        if a in raw_model["sweep"]:
            out += excitation_warnings(a * 1e-3, limit, f"sweep at {a:g} mm")
            out += _sweep_warnings(raw_model["sweep"][a].get("curves", []), f"sweep at {a:g} mm")
    if settings.bump and "bump" in raw_model:
        out += excitation_warnings(settings.bump_amplitude_mm * 1e-3, limit,
                                   f"bump of {settings.bump_amplitude_mm:g} mm")
        out += [f"bump: {w}" for w in raw_model["bump"]["metrics"].get("warnings", [])]
    for k, v in raw_model["road"].items():
        out += [f"road {k}: {w}" for w in v["metrics"].get("warnings", [])]
    return out
