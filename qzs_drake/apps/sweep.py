"""``python -m qzs_drake.sweep``: stepped-sine transmissibility sweep of a disk-stack isolator.

    python -m qzs_drake.sweep seed-000 --mass-kg 11.2 --c-n-s-per-mm 0.2 \\
        --amplitude-mm-pk-pk 0.5 --freqs-hz 4:26:2 --json OUT.json --plot OUT.png

Base displacement x_b = A sin(2 pi f t) (seed 000); each frequency starts from the
previous one's final state (up, down or both), settles, is checked for steady state and
recorded over whole periods.  Transmissibility = base acceleration -> mass acceleration,
in dB, three ways: first harmonic (least-squares fit), peak-to-peak (seed 000's
definition) and RMS.  Each row also says whether the response was periodic at the
forcing period and which spectral components (harmonics k f, sub-harmonics f/2, f/3,
other lines) it held.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from qzs_drake.analyses.disk_stack_rig import SWEEP_ACCURACY, SWEEP_INTEGRATOR, SWEEP_MAX_STEP_S, disk_stack_rig
from qzs_drake.analyses.stepped_sine import (DIRECTIONS, SweepSettings, check_frequencies, stderr_progress,
                                             stepped_sine_sweep)
from qzs_drake.params.disk_stack_params import load_disk_stack_parameters
from qzs_drake.params.loading import ParameterError

FORMAT = "qzs-sweep/1"
KINDS = ("first_harmonic", "peak_to_peak", "rms")


def parse_frequencies(text: str, name: str = "--freqs-hz") -> list[float]:
    """``"4:26:2"`` (start:stop:step, stop included), ``"4,6,10"``, or a mix ``"2:10:2,15,20"``.

    Every frequency must be > 0 Hz; the error names ``name`` and the offending item.
    """
    out = []
    for item in str(text).split(","):
        item = item.strip()
        if not item:
            raise ValueError(f"{name}: empty item in {text!r}")
        if ":" in item:
            parts = item.split(":")
            if len(parts) != 3:
                raise ValueError(f"{name}: a range is start:stop:step, got {item!r}")
            try:
                start, stop, step = (float(p) for p in parts)
            except ValueError:
                raise ValueError(f"{name}: {item!r} is not start:stop:step in Hz") from None
            if not (math.isfinite(step) and step > 0):
                raise ValueError(f"{name}: the step of {item!r} must be > 0 Hz")
            if not (math.isfinite(start) and math.isfinite(stop)) or stop < start:
                raise ValueError(f"{name}: {item!r} needs finite start <= stop")
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            out.extend(round(start + i * step, 12) for i in range(n))
        else:
            try:
                out.append(float(item))
            except ValueError:
                raise ValueError(f"{name}: {item!r} is not a frequency in Hz") from None
    for f in out:
        if not math.isfinite(f) or f <= 0.0:
            raise ValueError(f"{name}: every frequency must be finite and > 0 Hz, got {f!r} (in {text!r})")
    return check_frequencies(out, name)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="python -m qzs_drake.sweep",
        description="Stepped-sine transmissibility sweep (base acceleration -> mass acceleration) "
                    "of a disk-stack isolator.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("parameters", help="a shipped parameter set (e.g. seed-000) or a qzs-disk-stack/1 JSON file")
    g = ap.add_argument_group("model")
    g.add_argument("--mass-kg", type=float, help="suspended mass (default: the parameter file's)")
    g.add_argument("--c-n-s-per-mm", type=float, help="viscous damping c (N s/mm), replaces the file's")
    g.add_argument("--mu", type=float, help="Coulomb friction coefficient (force mu m g, seed 000), replaces the file's")
    g.add_argument("--equilibrium", default="lowest",
                   help="static equilibrium to start from: lowest, highest or an index")
    g = ap.add_argument_group("excitation")
    amp = g.add_mutually_exclusive_group()
    amp.add_argument("--amplitude-mm-pk-pk", type=float, help="base displacement, peak-to-peak (mm); default 0.5")
    amp.add_argument("--amplitude-mm", type=float, help="base displacement amplitude, 0-to-peak (mm)")
    g.add_argument("--freqs-hz", default="4:26:2", help="start:stop:step (inclusive) or a comma list, Hz")
    g.add_argument("--direction", choices=DIRECTIONS, default="up",
                   help="up, down, or both (down continues from the up sweep's final state)")
    g = ap.add_argument_group("procedure")
    d = SweepSettings()
    g.add_argument("--settle-periods", type=int, default=d.settle_periods,
                   help="periods simulated before the first record at each frequency")
    g.add_argument("--record-periods", type=int, default=d.record_periods, help="periods per record")
    g.add_argument("--samples-per-period", type=int, default=d.samples_per_period)
    g.add_argument("--max-periods", type=int, default=d.max_periods,
                   help="most periods spent at one frequency waiting for steady state")
    g.add_argument("--steady-tolerance", type=float, default=d.steady_tolerance,
                   help="relative period-to-period waveform change accepted as steady")
    g = ap.add_argument_group("integration")
    g.add_argument("--integrator", default=SWEEP_INTEGRATOR, help="a Drake integrator scheme name")
    g.add_argument("--accuracy", type=float, default=SWEEP_ACCURACY,
                   help="integrator target accuracy (Drake: absolute for states below 1, i.e. m and m/s here)")
    g.add_argument("--max-step-s", type=float, default=SWEEP_MAX_STEP_S)
    g = ap.add_argument_group("output")
    g.add_argument("--json", metavar="OUT.json", help="write the rows as JSON ('-': stdout)")
    g.add_argument("--plot", metavar="OUT.png", help="draw the transmissibility curves (PNG)")
    g.add_argument("--quiet", action="store_true", help="no progress line, no table")
    return ap


def run(args) -> dict:
    """Run the sweep the parsed ``args`` describe; returns the JSON document."""
    freqs = parse_frequencies(args.freqs_hz)
    if args.amplitude_mm is not None:
        amplitude_m = args.amplitude_mm * 1e-3
        amp_name, amp_value = "--amplitude-mm", args.amplitude_mm
    else:
        pk_pk = 0.5 if args.amplitude_mm_pk_pk is None else args.amplitude_mm_pk_pk
        amplitude_m = 0.5 * pk_pk * 1e-3
        amp_name, amp_value = "--amplitude-mm-pk-pk", pk_pk
    if not (math.isfinite(amplitude_m) and amplitude_m > 0):
        raise ValueError(f"{amp_name}: must be a finite amplitude > 0 mm, got {amp_value!r}")
    for name, value, low in (("--mass-kg", args.mass_kg, "> 0"), ("--c-n-s-per-mm", args.c_n_s_per_mm, ">= 0"),
                             ("--mu", args.mu, ">= 0")):
        if value is not None and not (math.isfinite(value) and (value > 0 if low == "> 0" else value >= 0)):
            raise ValueError(f"{name}: must be a finite number {low}, got {value!r}")
    params = load_disk_stack_parameters(
        args.parameters, mass_kg=args.mass_kg,
        c_n_s_per_m=None if args.c_n_s_per_mm is None else args.c_n_s_per_mm * 1e3, mu=args.mu)
    equilibrium = args.equilibrium
    if equilibrium not in ("lowest", "highest"):
        try:
            equilibrium = int(equilibrium)
        except ValueError:
            raise ValueError(f"--equilibrium: lowest, highest or an integer index, got {args.equilibrium!r}") from None
    settings = SweepSettings(settle_periods=args.settle_periods, record_periods=args.record_periods,
                             samples_per_period=args.samples_per_period, max_periods=args.max_periods,
                             steady_tolerance=args.steady_tolerance)
    rig = disk_stack_rig(params, integrator=args.integrator, accuracy=args.accuracy,
                         max_step_s=args.max_step_s, equilibrium=equilibrium)
    result = stepped_sine_sweep(rig, freqs, amplitude_m, args.direction, settings,
                                progress=None if args.quiet else stderr_progress)
    damping = params.damping
    return {
        "format": FORMAT,
        "parameters": {"name": params.name, "source": str(args.parameters), "mass_kg": params.mass_kg,
                       "damping_model": damping.model, "c_n_s_per_mm": damping.c_n_s_per_m * 1e-3,
                       "mu": damping.mu, "gravity_m_s2": params.gravity_m_s2},
        "excitation": {"kind": "sine base displacement", "amplitude_mm": amplitude_m * 1e3,
                       "amplitude_mm_pk_pk": 2e3 * amplitude_m, "direction": args.direction},
        "signals": {"input": rig.input_name, "output": rig.output_name},
        "settings": {"settle_periods": settings.settle_periods, "record_periods": settings.record_periods,
                     "samples_per_period": settings.samples_per_period, "max_periods": settings.max_periods,
                     "steady_tolerance": settings.steady_tolerance, "integrator": args.integrator,
                     "accuracy": args.accuracy, "max_step_s": args.max_step_s},
        "wall_time_s": result.wall_time_s,
        "simulated_time_s": result.simulated_time_s,
        "rows": result.as_dicts(),
    }


def plot(doc: dict, path) -> None:
    """Transmissibility (dB) against frequency: three definitions, up solid, down dashed;
    open red circles mark responses that were not periodic at the forcing period."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5))
    colours = {"first_harmonic": "C0", "peak_to_peak": "C1", "rms": "C2"}
    labels = {"first_harmonic": "first harmonic", "peak_to_peak": "peak-to-peak", "rms": "RMS"}
    flagged = False
    for way, style in (("up", "-"), ("down", "--")):
        rows = sorted((r for r in doc["rows"] if r["direction"] == way), key=lambda r: r["frequency_hz"])
        if not rows:
            continue
        f = [r["frequency_hz"] for r in rows]
        for kind in KINDS:
            ax.plot(f, [r["transmissibility_db"][kind] for r in rows], style, marker="o", ms=3,
                    color=colours[kind], label=f"{labels[kind]} ({way})")
        bad = [r for r in rows if not r["periodic_at_forcing_period"]]
        if bad:
            ax.plot([r["frequency_hz"] for r in bad], [r["transmissibility_db"]["first_harmonic"] for r in bad],
                    "o", mfc="none", mec="red", ms=9, label=None if flagged else "not periodic at f")
            flagged = True
    ax.axhline(0.0, color="0.6", lw=0.8)
    p, e = doc["parameters"], doc["excitation"]
    ax.set_title(f"{p['name']}: m {p['mass_kg']:g} kg, c {p['c_n_s_per_mm']:g} N s/mm, mu {p['mu']:g}, "
                 f"{e['amplitude_mm_pk_pk']:g} mm pk-pk")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("transmissibility, base -> mass acceleration (dB)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _table(doc: dict) -> str:
    lines = [f"{'f Hz':>8} {'dir':>4} {'T1 dB':>9} {'pk-pk dB':>9} {'RMS dB':>9} {'phase':>8}  periodic  components"]
    for r in doc["rows"]:
        t = r["transmissibility_db"]
        comps = " ".join(c["label"] for c in r["components"])
        lines.append(f"{r['frequency_hz']:8.3f} {r['direction']:>4} {t['first_harmonic']:+9.3f} "
                     f"{t['peak_to_peak']:+9.3f} {t['rms']:+9.3f} {r['phase_deg']:+8.1f}  "
                     f"{'yes' if r['periodic_at_forcing_period'] else 'NO':>8}  {comps}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        doc = run(args)
    except (ParameterError, ValueError, FloatingPointError) as exc:
        parser.exit(2, f"{parser.prog}: error: {exc}\n")
    text = json.dumps(doc, indent=2, allow_nan=False)
    if args.json == "-":
        sys.stdout.write(text + "\n")
    elif args.json:
        Path(args.json).write_text(text + "\n")
    if args.plot:
        plot(doc, args.plot)
    if not args.quiet and args.json != "-":
        print(_table(doc))
    return 0
