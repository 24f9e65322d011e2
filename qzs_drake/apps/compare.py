"""``python -m qzs_drake.compare traditional dmax [paper] [my.json ...]``

Side-by-side comparison of quarter-car suspensions (seed 001), each a quarter-car model (a
shipped ``qzs-quarter-car/1`` set or any ``qzs-model/1`` quarter car, read by ``load_model``): statics, linear modes,
transmissibility from stepped-sine sweeps, ISO 8608 roads, the band-limited road, the
bump, comfort, travel and road holding.  Prints a table, writes PNG plots to ``--out``
and, with ``--json FILE``, the same table as JSON (``qzs-compare/1``,
``qzs_drake/schemas/compare-result.schema.json``):

    {"format": "qzs-compare/1",
     "models": {"<name>": {"model": {the model block every command's document has},
      "equilibrium_stiffness_n_per_mm": .., "linear_frequencies_hz": [..],
      "resonance": {"<amplitude_mm>": {"frequency_hz": .., "peak": .., "direction": "up|down"}},
      "road_attenuation": {"iso_E_15mps": .., "iso_E_25mps": .., "band_1_3p5hz": ..},
      "bump_attenuation": .., "returns_to_equilibrium_after_bump": true|false,
      "comfort_wk_rms_m_s2": .., "suspension_travel_rms_mm": .., "tyre_load_rms_n": .., ...,
      "warnings": [..], "marks": {"road iso_E_15mps": ["tyre lift-off"], ...}}}, "settings": {..}}

A number from a run that left the model's range is marked in the table (``(!)`` and the causes:
tyre lift-off, stop contact, stack on its seats ...), in the JSON (``marks``) and in the plots'
legends alike (``qzs_drake.plotting.marks``).

Attenuation is a_rms chassis / a_rms wheel (lower is better).  The equilibrium stiffness
is the wheel rate at the static equilibrium (what the body feels).  Comfort, travel and
tyre load are of the first road in ``--roads``.  Work is spread over ``--jobs`` processes
(Drake's MonteCarloSimulation runs Python systems serially).  The analysis itself is
``qzs_drake.analyses.quarter_car_comparison``; this module parses, calls and writes.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import time
from pathlib import Path

from qzs_drake.analyses.quarter_car_comparison import (  # noqa: F401  (the analysis' API, re-exported)
    DEFAULT_AMPLITUDES_MM, DEFAULT_BAND_ROAD_CLASS, DEFAULT_BAND_SPEED_M_S, DEFAULT_BUMP_AMPLITUDE_MM, DEFAULT_F_MAX_HZ,
    DEFAULT_F_MIN_HZ, DEFAULT_N_FREQUENCIES, DEFAULT_NO_STOPS_AMPLITUDES_MM, DEFAULT_ROAD_LENGTH_M, DEFAULT_ROAD_SEEDS,
    DEFAULT_ROADS,
    MIN_ROAD_METRIC_S, ROAD_WARMUP_S, SWEEP_METHODS, Settings, comparison_models, compare_models, model_warnings,
    parse_road_key, run_comparison, summarise, _tasks)
from qzs_drake.analyses.quarter_car_comparison_result import (  # noqa: F401  (re-exported)
    OUT_OF_RANGE_MARK, WARNING_MARK, format_table, warning_mark as _mark)
from qzs_drake.analyses.quarter_car_rig import default_frequencies_hz
from qzs_drake.apps.cli import (add_common_flags, add_output_flags, finite_float, info, positive_int, progress_bar,
                                run_command)
from qzs_drake.errors import InputError
from qzs_drake.output_paths import OutputTransaction, probe_output_dir, probe_output_file
from qzs_drake.diagrams.quarter_car import quarter_car_layout
from qzs_drake.params.model_file import load_model
from qzs_drake.params.quarter_car_params import shipped_quarter_car_sets
from qzs_drake.physics.road_profiles import iso8608_gd0_m3
from qzs_drake.plotting.ride import write_comparison_plots as write_plots  # noqa: F401  (re-exported)

PROG = "python -m qzs_drake.compare"

DEFAULT_MODELS = ("traditional", "dmax")
DEFAULT_OUT = "compare_out"


def _load_models(names):
    """{key: RigModel} of the named models (shipped names or files of any model schema), each
    checked to be a quarter car (``quarter_car_layout``: InputError naming what it cannot place)."""
    models, seen = {}, {}
    for name in names:
        model = load_model(name)
        if quarter_car_layout(model).hub_driven:
            raise InputError(f"{name}: model {model.name!r} has one body ({model.body_names[0]!r}); a quarter car "
                             f"has two, sprung and unsprung, on a tyre to the road")
        key = model.name
        if key in models:
            seen[key] = seen.get(key, 1) + 1
            key = f"{key}#{seen[key]}"
        models[key] = model
    return models


# ------------------------------------------------------------------------- CLI
def _parser():
    p = argparse.ArgumentParser(
        prog=PROG,
        description="Compare quarter-car suspensions (seed 001): statics, linear modes, transmissibility, "
                    "roads, bump, comfort.  Models are shipped parameter sets "
                    f"({', '.join(shipped_quarter_car_sets())}) or paths to quarter-car model files "
                    "(qzs-quarter-car/1 or qzs-model/1 JSON).",
        epilog="example: python -m qzs_drake.compare traditional dmax --json out.json --out plots\n"
               "exit status: 0 done, 2 bad input or output path, 3 a simulation failed, 130 interrupted",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("models", nargs="*", default=list(DEFAULT_MODELS),
                   help=f"models to compare (default: {' '.join(DEFAULT_MODELS)})")
    p.add_argument("--out", default=DEFAULT_OUT, help=f"folder for PNG plots (default: ./{DEFAULT_OUT})")
    p.add_argument("--no-plots", action="store_true", help="write no PNG plots")
    p.add_argument("--no-sweep", action="store_true", help="skip the transmissibility sweeps")
    p.add_argument("--no-roads", action="store_true", help="skip the road runs")
    p.add_argument("--no-bump", action="store_true", help="skip the bump run")
    p.add_argument("--amplitudes-mm", type=finite_float(low=0.0, high=1000.0), nargs="+",
                   default=list(DEFAULT_AMPLITUDES_MM), metavar="MM",
                   help=f"sweep amplitudes, 0-pk mm (default: {' '.join(f'{a:g}' for a in DEFAULT_AMPLITUDES_MM)})")
    p.add_argument("--f-min-hz", type=finite_float(low=0.0, high=1e3), default=DEFAULT_F_MIN_HZ,
                   help=f"lowest sweep frequency (default {DEFAULT_F_MIN_HZ:g})")
    p.add_argument("--f-max-hz", type=finite_float(low=0.0, high=1e3), default=DEFAULT_F_MAX_HZ,
                   help=f"highest sweep frequency (default {DEFAULT_F_MAX_HZ:g})")
    p.add_argument("--n-frequencies", type=positive_int(2), default=DEFAULT_N_FREQUENCIES,
                   help=f"log-spaced sweep frequencies (default {DEFAULT_N_FREQUENCIES})")
    p.add_argument("--direction", choices=("up", "down", "both"), default="both",
                   help="sweep direction(s), state carried between frequencies (default both)")
    p.add_argument("--method", choices=tuple(SWEEP_METHODS), default="stepped_sine",
                   help="how the sweeps are computed: stepped_sine (Drake, time domain; default) or hbm "
                        "(harmonic balance with continuation and Floquet stability; rows it cannot answer "
                        "come from the stepped sine)")
    p.add_argument("--sweep-excitation", choices=("hub", "road"), default="hub",
                   help="hub: wheel-hub motion imposed, as seed 001 (default); road: through the tyre")
    p.add_argument("--roads", nargs="+", default=list(DEFAULT_ROADS), metavar="ROAD",
                   help="roads: iso_<A-H>_<speed>mps and/or band_<lo>_<hi>hz, 'p' for a decimal point "
                        f"(default: {' '.join(DEFAULT_ROADS)}); the first sets comfort, travel, tyre load")
    p.add_argument("--road-length-m", type=finite_float(low=0.0, high=1e5), default=DEFAULT_ROAD_LENGTH_M,
                   help=f"road length (default {DEFAULT_ROAD_LENGTH_M:g} m)")
    p.add_argument("--road-seed", type=int, default=0,
                   help="seed of the first realisation of each random road (default 0)")
    p.add_argument("--road-seeds", type=int, default=DEFAULT_ROAD_SEEDS, metavar="N",
                   help=f"random-phase realisations per road, seeds road-seed .. road-seed+N-1, each a task "
                        f"(--jobs runs them side by side); the road rows show the mean ± the half-width of its "
                        f"95 %% Student-t interval when N >= 2 (default {DEFAULT_ROAD_SEEDS})")
    p.add_argument("--band-class", default=DEFAULT_BAND_ROAD_CLASS,
                   help=f"ISO class of the band road's spectrum (default {DEFAULT_BAND_ROAD_CLASS})")
    p.add_argument("--band-speed-mps", type=finite_float(low=0.0, high=1e3), default=DEFAULT_BAND_SPEED_M_S,
                   help=f"speed on the band road (default {DEFAULT_BAND_SPEED_M_S:g})")
    p.add_argument("--bump-amplitude-mm", type=finite_float(low=0.0, high=1000.0), default=DEFAULT_BUMP_AMPLITUDE_MM,
                   help=f"bump height (default {DEFAULT_BUMP_AMPLITUDE_MM:g} mm)")
    p.add_argument("--no-stops", action="store_true",
                   help="every model without its end stops (seed 001's setting; keys end in ' (no stops)')")
    p.add_argument("--no-stops-amplitudes-mm", type=finite_float(low=0.0, high=1000.0), nargs="*",
                   default=list(DEFAULT_NO_STOPS_AMPLITUDES_MM), metavar="MM",
                   help="with stops, the sweep amplitudes at which each model is also swept without them, as "
                        "'<model> (no stops)' (default: "
                        f"{' '.join(f'{a:g}' for a in DEFAULT_NO_STOPS_AMPLITUDES_MM)}; none: give the flag alone)")
    p.add_argument("--jobs", type=positive_int(1), default=os.cpu_count() or 1,
                   help=f"worker processes (default: {os.cpu_count() or 1}, the CPU count)")
    add_output_flags(p, json_what="the table (qzs-compare/1), instead of the text table with '-'",
                     quiet_help="no progress lines or bar, no table")
    add_common_flags(p, progress=True)
    return p


def settings_from_args(args) -> Settings:
    """Checked ``Settings`` from parsed arguments (``InputError`` names the flag)."""
    for a in args.amplitudes_mm:
        if not (math.isfinite(a) and a > 0):
            raise InputError(f"--amplitudes-mm: every amplitude must be > 0, got {a:g}")
    if not (0 < args.f_min_hz < args.f_max_hz):
        raise InputError(f"--f-min-hz/--f-max-hz: need 0 < min < max, got {args.f_min_hz:g}, {args.f_max_hz:g}")
    if args.n_frequencies < 2:
        raise InputError(f"--n-frequencies: need at least 2, got {args.n_frequencies}")
    try:
        iso8608_gd0_m3(args.band_class)
    except ValueError as exc:
        raise InputError(f"--band-class: {exc}") from None
    if not args.band_speed_mps > 0:
        raise InputError(f"--band-speed-mps: speed must be > 0 m/s, got {args.band_speed_mps:g}")
    if not args.road_length_m > 0:
        raise InputError(f"--road-length-m: must be > 0, got {args.road_length_m:g}")
    for key in args.roads:
        spec = parse_road_key(key)
        speed = spec["speed_m_s"] if spec["kind"] == "iso" else args.band_speed_mps
        if args.road_length_m / speed < ROAD_WARMUP_S + MIN_ROAD_METRIC_S:
            raise InputError(f"--road-length-m: {args.road_length_m:g} m at {speed:g} m/s ({key}) lasts "
                             f"{args.road_length_m / speed:.1f} s; needs at least "
                             f"{(ROAD_WARMUP_S + MIN_ROAD_METRIC_S) * speed:g} m "
                             f"({ROAD_WARMUP_S:g} s warm-up + {MIN_ROAD_METRIC_S:g} s)")
    if not args.bump_amplitude_mm > 0:
        raise InputError(f"--bump-amplitude-mm: must be > 0, got {args.bump_amplitude_mm:g}")
    if args.road_seeds < 1:
        raise InputError(f"--road-seeds: must be >= 1, got {args.road_seeds}")
    if args.jobs < 1:
        raise InputError(f"--jobs: must be >= 1, got {args.jobs}")
    return Settings(
        amplitudes_mm=tuple(dict.fromkeys(float(a) for a in args.amplitudes_mm)),
        frequencies_hz=tuple(default_frequencies_hz(args.f_min_hz, args.f_max_hz, args.n_frequencies).tolist()),
        directions=args.direction, excitation=args.sweep_excitation, roads=tuple(dict.fromkeys(args.roads)),
        road_length_m=float(args.road_length_m), road_seed=int(args.road_seed), road_seeds=int(args.road_seeds),
        band_road_class=args.band_class.upper(), band_speed_m_s=float(args.band_speed_mps),
        bump_amplitude_mm=float(args.bump_amplitude_mm), sweep=not args.no_sweep, run_roads=not args.no_roads,
        bump=not args.no_bump, method=args.method, no_stops=bool(args.no_stops),
        no_stops_amplitudes_mm=tuple(dict.fromkeys(float(a) for a in args.no_stops_amplitudes_mm)))


def prepare(argv=None):
    """(args, settings, models) for a command line, as ``main`` would run it (for notebooks)."""
    args = _parser().parse_args(argv)
    return args, settings_from_args(args), _load_models(args.models)


def _main(argv) -> int:
    args = _parser().parse_args(argv)
    def say(msg):
        info(args, msg)

    settings = settings_from_args(args)
    models = _load_models(args.models)
    inputs = [m.source for m in models.values() if m.source]
    to_file = args.json and args.json != "-"
    if to_file:
        probe_output_file(args.json, "--json", inputs=inputs)
    if not args.no_plots:  # only fixed .png names are written there, never over a model file
        probe_output_dir(args.out, "--out")
    t0 = time.perf_counter()
    n_tasks = len(_tasks(comparison_models(models, settings), settings))
    jobs = min(args.jobs, max(1, n_tasks))
    say(f"compare: {', '.join(models)}; {n_tasks} tasks on {jobs} process(es)")
    bar = progress_bar(args, unit="task", desc="compare")
    if bar is None:
        progress = None if args.quiet else (lambda done, total, msg: say(f"[{done:>2}/{total}] {msg}"))
    else:
        progress = bar
    with bar or contextlib.nullcontext():
        result = compare_models(models, settings, jobs=jobs, progress=progress)
    out_dir = Path(args.out)
    created = False
    try:
        with OutputTransaction() as tx:
            text = json.dumps(result.to_json_dict(), indent=1, allow_nan=False)
            if to_file:
                tx.write_text(args.json, text)
            files = []
            if not args.no_plots:
                if not out_dir.exists():
                    out_dir.mkdir()
                    created = True
                files = write_plots(result, out_dir, path_for=tx.path)
    except BaseException:
        if created:
            try:
                out_dir.rmdir()
            except OSError:
                pass
        raise
    if args.json == "-":
        print(text)
    elif not args.quiet:
        print(format_table(result))
    for key, summary in result.summaries.items():
        for w in summary.warnings:
            print(f"{PROG}: warning: {key}: {w}", file=sys.stderr)
    if to_file:
        say(f"compare: wrote {args.json}")
    if files:
        say(f"compare: wrote {len(files)} plots to {args.out}/")
    say(f"compare: done in {time.perf_counter() - t0:.1f} s")
    return 0


def main(argv=None) -> int:
    """The command line (see ``--help``); returns the exit status (qzs_drake.apps.cli)."""
    return run_command(_main, argv, prog=PROG)


if __name__ == "__main__":
    sys.exit(main())
