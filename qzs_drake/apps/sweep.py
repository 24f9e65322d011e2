"""``python -m qzs_drake.sweep``: stepped-sine transmissibility sweep of any rig model.

    python -m qzs_drake.sweep seed-000 --mass-kg 11.2 --c-n-s-per-mm 0.2 \\
        --amplitude-mm-pk-pk 0.5 --freqs-hz 4:26:2 --json OUT.json --plot OUT.png

The model (a shipped name or a model file of any schema, every element of it simulated:
``qzs_drake.analyses.rig_harmonic.harmonic_rig``) is driven by a sine displacement of its
excitation node, x_b = A sin(2 pi f t) for seed 000's base; each frequency starts from the
previous one's final state (up, down or both), settles, is checked for steady state and
recorded over whole periods.  Transmissibility = the model's input sensor -> its output
sensor (seed 000: base acceleration -> mass acceleration; a sensor's gain and delay
applied), in dB, three ways: first harmonic (least-squares fit), peak-to-peak (seed 000's
definition) and RMS.  Each row also says whether the response was periodic at the
forcing period and which spectral components (harmonics k f, sub-harmonics f/2, f/3,
other lines) it held.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from qzs_drake.analyses.documents import (damping_summary, excitation_block, model_block,  # noqa: F401
                                          signals_block, sweep_plan, unanswered_entry)
from qzs_drake.analyses.hbm.sweep import hbm_sweep_rows
from qzs_drake.analyses.rig_harmonic import SWEEP_ACCURACY, SWEEP_INTEGRATOR, SWEEP_MAX_STEP_S, harmonic_rig
from qzs_drake.analyses.stepped_sine import DIRECTIONS, SweepPoint, SweepSettings, check_frequencies, stepped_sine_sweep
from qzs_drake.apps.cli import (add_amplitude_flags, add_common_flags, add_output_flags, amplitude_m_from_flags,
                                finite_float, positive_int, probe_output_flags, progress_bar, run_command, warn)
from qzs_drake.apps.disk_stack_options import add_model_flags, load_model
from qzs_drake.diagrams.simulation import SimulationBudget
from qzs_drake.errors import ComputationError, InputError
from qzs_drake.output_paths import OutputTransaction
from qzs_drake.params.model_file import resolve_model_file
from qzs_drake.params.statics import net_forces
from qzs_drake.plotting.frequency_response import KINDS, plot_sweep  # noqa: F401  (KINDS: the rows' keys)

FORMAT = "qzs-sweep/2"  # sweep-result.schema.json
PROG = "python -m qzs_drake.sweep"
MAX_FREQUENCIES = 100_000  # a range that expands past this is refused before it is built
LONG_RUN_S = 3600.0  # an estimate above this needs --yes
# Cost model of the estimate (measured with benchmarks/sweep_seed000.py, 2 cores):
# one RK5 step of the disk-stack diagram costs about 6 derivative evaluations x 33 us,
# one sample (AdvanceTo + two port evaluations) about 40 us.
STEP_COST_S = 2.0e-4
SAMPLE_COST_S = 4.0e-5
STEPS_PER_PERIOD = 30  # RK5 at the sweep accuracy: about 30 steps per period of the fastest motion


def parse_frequencies(text: str, name: str = "--freqs-hz") -> list[float]:
    """``"4:26:2"`` (start:stop:step, stop included), ``"4,6,10"``, or a mix ``"2:10:2,15,20"``.

    Every frequency must be > 0 Hz; the error names ``name`` and the offending item.
    """
    out = []
    for item in str(text).split(","):
        item = item.strip()
        if not item:
            raise InputError(f"{name}: empty item in {text!r}")
        if ":" in item:
            parts = item.split(":")
            if len(parts) != 3:
                raise InputError(f"{name}: a range is start:stop:step, got {item!r}")
            try:
                start, stop, step = (float(p) for p in parts)
            except ValueError:
                raise InputError(f"{name}: {item!r} is not start:stop:step in Hz") from None
            if not (math.isfinite(step) and step > 0):
                raise InputError(f"{name}: the step of {item!r} must be > 0 Hz")
            if not (math.isfinite(start) and math.isfinite(stop)) or stop < start:
                raise InputError(f"{name}: {item!r} needs finite start <= stop")
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            if n + len(out) > MAX_FREQUENCIES:
                raise InputError(f"{name}: {item!r} expands to {n} frequencies; at most {MAX_FREQUENCIES} "
                                 f"(use a larger step)")
            out.extend(round(start + i * step, 12) for i in range(n))
        else:
            try:
                out.append(float(item))
            except ValueError:
                raise InputError(f"{name}: {item!r} is not a frequency in Hz") from None
    for f in out:
        if not math.isfinite(f) or f <= 0.0:
            raise InputError(f"{name}: every frequency must be finite and > 0 Hz, got {f!r} (in {text!r})")
    try:
        return check_frequencies(out, name)
    except ValueError as exc:
        raise InputError(str(exc)) from None


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog=PROG,
        description="Stepped-sine transmissibility sweep (the model's input sensor -> output sensor; seed 000: "
                    "base acceleration -> mass acceleration) of any rig model.",
        epilog="example: python -m qzs_drake.sweep seed-000 --mass-kg 11.2 --c-n-s-per-mm 0.2 "
               "--amplitude-mm-pk-pk 0.5 --freqs-hz 4:26:2 --json sweep.json --plot sweep.png\n"
               "exit status: 0 done, 2 bad input or output path, 3 the simulation failed, 130 interrupted "
               "(the finished rows are written)",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("parameters", help="a shipped model (e.g. seed-000) or a model JSON file of any schema "
                                       "(qzs-model/1, qzs-disk-stack/1, qzs-quarter-car/1, qzs-calibrated-model/1)")
    add_model_flags(ap)
    g = ap.add_argument_group("excitation")
    add_amplitude_flags(g, what="excitation (base)")
    g.add_argument("--freqs-hz", default="4:26:2",
                   help="start:stop:step (inclusive) or a comma list, Hz (default 4:26:2)")
    g.add_argument("--direction", choices=DIRECTIONS, default="up",
                   help="up, down, or both (down continues from the up sweep's final state; default up)")
    g.add_argument("--method", choices=("stepped_sine", "hbm"), default="stepped_sine",
                   help="stepped_sine: Drake time domain (default); hbm: harmonic balance with continuation and "
                        "Floquet stability (python -m qzs_drake.frf for the whole branches), the same rows; rows "
                        "it cannot answer come from the stepped sine")
    g = ap.add_argument_group("procedure")
    d = SweepSettings()
    g.add_argument("--settle-periods", type=positive_int(0), default=d.settle_periods,
                   help=f"periods simulated before the first record at each frequency (default {d.settle_periods})")
    g.add_argument("--record-periods", type=positive_int(2), default=d.record_periods,
                   help=f"periods per record (default {d.record_periods})")
    g.add_argument("--samples-per-period", type=positive_int(8), default=d.samples_per_period,
                   help=f"samples per period (default {d.samples_per_period})")
    g.add_argument("--max-periods", type=positive_int(2), default=d.max_periods,
                   help=f"most periods spent at one frequency waiting for steady state (default {d.max_periods})")
    g.add_argument("--steady-tolerance", type=finite_float(low=0.0, high=1.0, high_inclusive=False),
                   default=d.steady_tolerance,
                   help=f"relative period-to-period waveform change accepted as steady "
                        f"(default {d.steady_tolerance:g})")
    g = ap.add_argument_group("integration")
    g.add_argument("--integrator", default=SWEEP_INTEGRATOR,
                   help=f"a Drake integrator scheme name (default {SWEEP_INTEGRATOR})")
    g.add_argument("--accuracy", type=finite_float(low=0.0, high=1.0, high_inclusive=False), default=SWEEP_ACCURACY,
                   help="integrator target accuracy (Drake: absolute for states below 1, i.e. m and m/s here; "
                        f"default {SWEEP_ACCURACY:g})")
    g.add_argument("--max-step-s", type=finite_float(low=0.0, high=1.0), default=SWEEP_MAX_STEP_S,
                   help=f"largest integrator step, s (default {SWEEP_MAX_STEP_S:g})")
    g.add_argument("--max-wall-s", type=finite_float(low=0.0),
                   help="wall-clock budget of the whole sweep, s (default: 10 x the estimate, at least 600 s); "
                        "past it the sweep stops with exit 3 and keeps its finished rows")
    g.add_argument("--yes", action="store_true",
                   help=f"run even when the estimated time exceeds {LONG_RUN_S / 3600:g} h")
    add_output_flags(ap, json_what="the document (qzs-sweep/2: model, excitation, signals, rows)",
                     plot_what="the transmissibility curves", quiet_help="no progress line or bar, no table")
    add_common_flags(ap, progress=True)
    return ap


def stderr_progress(done: int, total: int, point: SweepPoint) -> None:
    """The sweep app's one-line progress report on stderr: rewritten in place on a terminal, one
    whole line per frequency otherwise (a log or a pipe never gets lines run together)."""
    flag = "" if point.periodic_at_forcing_period else "  NOT periodic at f"
    terminal = _stderr_is_terminal()
    sys.stderr.write(("\r" if terminal else "")
                     + f"[{done:>3}/{total}] {point.direction:>4} {point.frequency_hz:8.3f} Hz  "
                     f"T1 {point.transmissibility.first_harmonic_db:+8.3f} dB{flag}"
                     + ("\n" if done == total or flag or not terminal else ""))
    sys.stderr.flush()


def _stderr_is_terminal() -> bool:
    try:
        return bool(sys.stderr.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def _bar_progress(bar):
    """The sweep's progress on a :class:`~qzs_drake.apps.cli.ProgressBar` (the last point in its
    postfix; a point not periodic at f also as a line above the bar)."""

    def progress(done: int, total: int, point: SweepPoint) -> None:
        text = f"{point.direction} {point.frequency_hz:.3f} Hz T1 {point.transmissibility.first_harmonic_db:+.3f} dB"
        if not point.periodic_at_forcing_period:
            bar.write(f"{text}  NOT periodic at f")
        bar(done, total, text)

    return progress


def estimate_wall_time_s(freqs, settings: SweepSettings, directions: int, max_step_s: float,
                         natural_frequency_hz: float) -> float:
    """A rough wall time (s) of a sweep: at least settle + record periods per frequency, each
    simulated with about STEPS_PER_PERIOD steps per period of the fastest of the forcing and the
    linearised natural frequency (and no fewer than 1 / max_step_s steps per second)."""
    total = 0.0
    for f in freqs:
        sim_s = (settings.settle_periods + settings.record_periods) / f
        steps_per_s = max(1.0 / max_step_s, STEPS_PER_PERIOD * max(f, natural_frequency_hz))
        samples = settings.record_periods * settings.samples_per_period
        total += sim_s * steps_per_s * STEP_COST_S + samples * SAMPLE_COST_S
    return total * directions


def _natural_frequency_hz(model, equilibrium) -> float:
    """The highest undamped natural frequency (Hz) of the static tangent (M, K) at the equilibrium."""
    state = model.static_equilibrium(0.0, equilibrium)
    _, dF_dx = net_forces(model, state.positions_m, 0.0)
    eig = np.linalg.eigvals(np.linalg.solve(np.diag(model.masses_kg), -dF_dx))
    return math.sqrt(max(float(np.max(eig.real)), 0.0)) / (2.0 * math.pi)


def prepare(args):
    """Check everything the parsed ``args`` ask for (model, frequencies, outputs, cost) before
    any simulation; returns (model, equilibrium, freqs, settings, amplitude_m)."""
    freqs = parse_frequencies(args.freqs_hz)
    model, equilibrium = load_model(args, args.parameters)
    try:
        settings = SweepSettings(settle_periods=args.settle_periods, record_periods=args.record_periods,
                                 samples_per_period=args.samples_per_period, max_periods=args.max_periods,
                                 steady_tolerance=args.steady_tolerance)
    except ValueError as exc:
        raise InputError(f"--{str(exc).split(':')[0].replace('_', '-')}: {exc}") from None
    probe_output_flags(args, [_input_path(args)])
    directions = 2 if args.direction == "both" else 1
    estimate = estimate_wall_time_s(freqs, settings, directions, args.max_step_s,
                                    _natural_frequency_hz(model, equilibrium))
    if estimate > LONG_RUN_S and not args.yes:
        raise InputError(f"this sweep ({len(freqs)} frequencies x {directions} direction(s)) would take about "
                         f"{estimate / 3600:.1f} h (estimate); pass --yes to run it anyway, or use fewer "
                         f"frequencies (--freqs-hz)")
    args.wall_budget_s = args.max_wall_s if args.max_wall_s is not None else max(600.0, 10.0 * estimate)
    return model, equilibrium, freqs, settings, amplitude_m_from_flags(args)


def _input_path(args):
    return resolve_model_file(args.parameters)


def run(args) -> dict:
    """Run the sweep the parsed ``args`` describe; returns the JSON document.

    If it stops early (Ctrl-C, a failed simulation) the exception carries the document of
    the finished rows as ``exc.partial_document`` (``"complete": false``)."""
    model, equilibrium, freqs, settings, amplitude_m = prepare(args)
    try:
        rig = harmonic_rig(model, integrator=args.integrator, accuracy=args.accuracy,
                           max_step_s=args.max_step_s, equilibrium=equilibrium,
                           budget=SimulationBudget(wall_s=args.wall_budget_s))
    except ValueError as exc:
        raise InputError(f"--integrator {args.integrator}: {exc}") from None
    if args.method == "hbm":
        return _harmonic_balance_document(args, model, rig, settings, amplitude_m, freqs, equilibrium)
    bar = progress_bar(args, unit="frequency", desc="sweep")
    progress = None if args.quiet else stderr_progress if bar is None else _bar_progress(bar)
    try:
        with bar or contextlib.nullcontext():
            result = stepped_sine_sweep(rig, freqs, amplitude_m, args.direction, settings, progress=progress)
    except (KeyboardInterrupt, ComputationError) as exc:
        partial = getattr(exc, "partial_result", None)
        if partial is not None:
            reason = "interrupted" if isinstance(exc, KeyboardInterrupt) else str(exc)
            exc.partial_document = _document(args, model, rig, settings, amplitude_m, partial,
                                             _unanswered(freqs, args.direction, partial.as_dicts(), reason))
        raise
    return _document(args, model, rig, settings, amplitude_m, result)


def _unanswered(freqs, direction, rows, reason) -> list:
    """The planned (direction, frequency) pairs without a row, each with ``reason``."""
    done = {(r["direction"], r["frequency_hz"]) for r in rows}
    return [unanswered_entry(f, way, reason) for way, f in sweep_plan(freqs, direction) if (way, f) not in done]


def _harmonic_balance_document(args, model, rig, settings, amplitude_m, freqs, equilibrium) -> dict:
    """``--method hbm``: the same document, its rows from ``hbm_sweep_rows`` (same schema, plus
    stability, branch and multiplier keys)."""
    start = time.perf_counter()
    rows = hbm_sweep_rows(model, freqs, amplitude_m, args.direction, equilibrium=equilibrium)
    result = SimpleNamespace(as_dicts=lambda: rows, complete=True, wall_time_s=time.perf_counter() - start,
                             simulated_time_s=None)
    doc = _document(args, model, rig, settings, amplitude_m, result)
    doc["settings"] = {"method": "hbm", "n_harmonics": 9}
    return doc


def _document(args, model, rig, settings, amplitude_m, result, unanswered=()) -> dict:
    """The ``qzs-sweep/2`` document (``qzs_drake/schemas/sweep-result.schema.json``): the shared
    blocks of every command's document (:mod:`qzs_drake.analyses.documents`), the settings, the
    rows and the frequencies left unanswered (with the reason)."""
    rows = result.as_dicts()
    return {
        "format": FORMAT,
        "complete": result.complete and not unanswered,
        "model": model_block(model, str(args.parameters)),
        "excitation": excitation_block(model.excitation.node, amplitude_m, args.direction),
        "signals": signals_block(model, rig.input_name, rig.output_name),
        "settings": {"method": "stepped_sine", "settle_periods": settings.settle_periods,
                     "record_periods": settings.record_periods, "samples_per_period": settings.samples_per_period,
                     "max_periods": settings.max_periods, "steady_tolerance": settings.steady_tolerance,
                     "integrator": args.integrator, "accuracy": args.accuracy, "max_step_s": args.max_step_s},
        "wall_time_s": result.wall_time_s,
        "simulated_time_s": result.simulated_time_s,
        "warnings": sorted({w for r in rows for w in r["warnings"]}),
        "rows": rows,
        "unanswered": list(unanswered),
    }


def plot(doc: dict, path, ax=None):
    """Draw the sweep document (``qzs_drake.plotting.frequency_response.plot_sweep``) and
    save it to ``path`` when given; returns the Axes."""
    ax = plot_sweep(doc, ax=ax)
    if path is not None:
        ax.figure.savefig(path, dpi=120, format=Path(path).suffix.lstrip(".").lower() or None)
    return ax


def _table(doc: dict) -> str:
    lines = [f"{'f Hz':>8} {'dir':>4} {'T1 dB':>9} {'pk-pk dB':>9} {'RMS dB':>9} {'phase':>8}  periodic  components"]
    for r in doc["rows"]:
        t = r["transmissibility_db"]
        comps = " ".join(c["label"] for c in r["components"])
        lines.append(f"{r['frequency_hz']:8.3f} {r['direction']:>4} {t['first_harmonic']:+9.3f} "
                     f"{t['peak_to_peak']:+9.3f} {t['rms']:+9.3f} {r['phase_deg']:+8.1f}  "
                     f"{'yes' if r['periodic_at_forcing_period'] else 'NO':>8}  {comps}")
    return "\n".join(lines)


def _write(args, doc) -> None:
    """Write the JSON and the plot as one unit (temporary files renamed at the end)."""
    text = json.dumps(doc, indent=2, allow_nan=False)
    with OutputTransaction() as tx:
        if args.json and args.json != "-":
            tx.write_text(args.json, text + "\n")
        if args.plot and doc["rows"]:
            final = Path(args.plot)
            plot(doc, tx.path(final))
    if args.json == "-":
        sys.stdout.write(text + "\n")


def _report(args, doc) -> None:
    if not args.quiet and args.json != "-":
        print(_table(doc))
    for w in doc["warnings"]:
        rows = [f"{r['frequency_hz']:g} Hz {r['direction']}" for r in doc["rows"] if w in r["warnings"]]
        print(f"{PROG}: warning: {w} (at {', '.join(rows)})", file=sys.stderr)


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    try:
        doc = run(args)
    except (KeyboardInterrupt, ComputationError) as exc:
        if not args.quiet:
            sys.stderr.write("\n")
        partial = getattr(exc, "partial_document", None)
        if partial is not None and partial["rows"]:
            _write(args, partial)
            _report(args, partial)
            warn(PROG, f"kept the {len(partial['rows'])} finished row(s)"
                       + (f" in {args.json}" if args.json and args.json != "-" else "")
                       + f"; {len(partial['unanswered'])} not answered")
        raise
    _write(args, doc)
    _report(args, doc)
    return 0


def main(argv=None) -> int:
    """The command line (see ``--help``); returns the exit status (qzs_drake.apps.cli)."""
    return run_command(_main, argv, prog=PROG)
