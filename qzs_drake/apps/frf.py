"""``python -m qzs_drake.frf``: nonlinear frequency response by harmonic balance.

    python -m qzs_drake.frf seed-000 --mass-kg 10.7 --c-n-s-per-mm 0.2 \\
        --amplitude-mm-pk-pk 0.5 --freqs-hz 4:26:0.1 --json OUT.json --plot OUT.png

Every branch of periodic responses over the range (the period-1 branch through its folds,
the period-2 / period-3 branches born at its period doublings), with their Floquet
stability and bifurcations (``qzs_drake.analyses.hbm``).  Rows use the stepped sine's schema
(``python -m qzs_drake.sweep``) plus stability, branch id, largest multiplier, the H check
and warnings.  ``--direction branches`` (default) gives every solution at every frequency;
``up``/``down``/``both`` give what a stepped sine would see (the stable branch, jumps at
folds and period doublings).  The model is a shipped name (seed-000, dmax, two-mass-isolator,
...) or a model file of any schema ``qzs_drake.params.model_file.load_model`` reads
(qzs-model/1, qzs-disk-stack/1, qzs-quarter-car/1, a calibration's qzs-calibrated-model/1):
every element of it is in the harmonic-balance model (``NetworkModel``; one it cannot represent
is refused, exit 2), and the transmissibility sensors' gain and delay are applied to the rows
(the document's ``signals.sensor_terms``).  A quarter car is driven at the hub unless
``--excitation road``.

Exit codes: 0 ok, 2 bad input (the message names the flag or file), 3 computation failed.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from qzs_drake.analyses.documents import excitation_block, model_block, signals_block, unanswered_entry
from qzs_drake.analyses.hbm.harmonic_balance import NewtonFailure
from qzs_drake.analyses.hbm.models import hb_model, is_quarter_car
from qzs_drake.analyses.hbm.rows import branch_curves, branch_rows, unreached_reason
from qzs_drake.analyses.hbm.sweep import (apply_sensor_terms, apply_sensor_terms_to_curves, hbm_frequency_response,
                                          hbm_sweep)
from qzs_drake.apps.cli import (add_amplitude_flags, add_common_flags, add_output_flags, amplitude_m_from_flags,
                                positive_int, probe_output_flags, run_command)
from qzs_drake.apps.disk_stack_options import add_model_flags, load_model
from qzs_drake.apps.sweep import parse_frequencies
from qzs_drake.errors import ComputationError, InputError
from qzs_drake.output_paths import OutputTransaction
from qzs_drake.plotting.figures import new_axes
from qzs_drake.plotting.hbm import plot_branches

FORMAT = "qzs-frf/2"  # frf-result.schema.json
PROG = "python -m qzs_drake.frf"
DIRECTIONS = ("branches", "up", "down", "both")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog=PROG,
                                 description="Nonlinear frequency response by harmonic balance with continuation, "
                                             "Floquet stability and branch switching.",
                                 epilog="example: python -m qzs_drake.frf seed-000 --mass-kg 10.7 --c-n-s-per-mm 0.2 "
                                        "--amplitude-mm-pk-pk 0.5 --freqs-hz 4:26:0.1 --json frf.json --plot frf.png\n"
                                        "exit status: 0 every requested frequency answered, 2 bad input or output "
                                        "path, 3 computation failed or some frequencies have no answer (the document, "
                                        "complete: false, lists them under 'unanswered' with the reason), "
                                        "130 interrupted",
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("model", help="a shipped model (seed-000, dmax, two-mass-isolator, ...) or a model file (any "
                                   "schema: qzs-model/1, qzs-disk-stack/1, qzs-quarter-car/1, qzs-calibrated-model/1)")
    g = ap.add_argument_group("model")
    add_model_flags(g, group_title=None)
    g.add_argument("--excitation", choices=("hub", "road"), default=None,
                   help="quarter car: hub- or road-driven (default hub)")
    g = ap.add_argument_group("excitation")
    add_amplitude_flags(g)
    g.add_argument("--freqs-hz", default="4:26:0.1",
                   help="start:stop:step (inclusive) or a comma list, Hz (default 4:26:0.1)")
    g.add_argument("--direction", choices=DIRECTIONS, default="branches",
                   help="branches: every solution at every frequency (default); up/down/both: the stepped sine's "
                        "answer (rows harmonic balance cannot answer come from the stepped sine, as in sweep "
                        "--method hbm)")
    g = ap.add_argument_group("harmonic balance")
    g.add_argument("--harmonics", type=positive_int(1), default=9,
                   help="H, harmonics of the forcing frequency (1..60, default 9)")
    add_output_flags(ap, json_what="the document (qzs-frf/2: model, excitation, signals, branches, rows, "
                                   "unanswered)", plot_what="the branches", quiet_help="no table")
    add_common_flags(ap)
    return ap


def _check(args):
    try:
        freqs = parse_frequencies(args.freqs_hz)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    amplitude = amplitude_m_from_flags(args)  # finite and > 0: checked at the flags
    if not 1 <= args.harmonics <= 60:
        raise InputError(f"--harmonics: must be an integer in 1..60, got {args.harmonics!r}")
    inputs = [args.model] if Path(args.model).suffix == ".json" else []
    probe_output_flags(args, inputs)
    return freqs, amplitude


def _model(args):
    """The NetworkModel of the model argument with the overrides: the model and its static
    equilibrium checked as ``sweep`` and ``linearize`` check them (an InputError naming the flag:
    ``--mass-kg 12.6: the stack cannot carry 12.6 kg ...``)."""
    rig, equilibrium = load_model(args, args.model)
    excitation = args.excitation
    if excitation is None:
        excitation = "hub" if is_quarter_car(rig) else None
    elif not is_quarter_car(rig):
        raise InputError(f"--excitation {excitation}: model {rig.name!r} is not a quarter car (its excitation node "
                         f"is {rig.excitation.node!r}); leave --excitation out")
    return hb_model(rig, excitation=excitation, equilibrium=equilibrium)


def _branch_answers(model, freqs, amplitude_m, harmonics):
    """``--direction branches``: (fr or None, rows, unanswered): every solution at every requested
    frequency, and each frequency without one with the reason.  Where harmonic balance finds no
    solution from rest at the start of the range, the branch starts lower and is continued up into
    it (every solution is reported, so where it starts biases nothing)."""
    try:
        fr = hbm_frequency_response(model, freqs, amplitude_m, harmonics, start_below=True)
    except NewtonFailure as exc:
        return None, [], [unanswered_entry(f, "branch", str(exc)) for f in sorted(freqs)]
    rows = branch_rows(fr, freqs)
    have = {r["frequency_hz"] for r in rows}
    unanswered = [unanswered_entry(f, "branch", unreached_reason(fr, f)) for f in sorted(freqs) if f not in have]
    return fr, rows, unanswered


def run(args) -> dict:
    """Compute the document the parsed ``args`` describe (``complete`` false and ``unanswered``
    non-empty when some requested frequencies have no answer)."""
    freqs, amplitude_m = _check(args)
    model = _model(args)
    t0 = time.perf_counter()
    if args.direction == "branches":
        fr, rows, unanswered = _branch_answers(model, freqs, amplitude_m, args.harmonics)
    else:
        try:
            fr, rows = hbm_sweep(model, freqs, amplitude_m, args.direction, args.harmonics)
        except NewtonFailure as exc:  # the message names the model, the amplitude and the frequencies tried
            raise ComputationError(str(exc)) from None
        rows, unanswered = list(rows), []
    curves = branch_curves(fr) if fr is not None else []
    wall = time.perf_counter() - t0
    rig = model.model
    signals = signals_block(rig, model.input_signal.name, model.output_signal.name)
    signals.update(sensor_terms=model.sensor_terms(), sensor_terms_applied=True)
    rows = rows if args.direction != "branches" else apply_sensor_terms(rows, model)
    return {
        "format": FORMAT,
        "complete": not unanswered,
        "model": model_block(rig, str(args.model)),
        "excitation": excitation_block(rig.excitation.node, amplitude_m, args.direction),
        "signals": signals,
        "settings": {"method": "hbm", "n_harmonics": args.harmonics},
        "wall_time_s": wall,
        "warnings": sorted({w for r in rows for w in r["warnings"]}),
        "bifurcations": [b.as_dict() for b in fr.bifurcations] if fr is not None else [],
        "branches": apply_sensor_terms_to_curves(curves, model),
        "rows": rows,
        "unanswered": unanswered,
    }


def plot(doc: dict, path) -> None:
    fig, ax = new_axes(figsize=(8, 5))
    plot_branches(doc["branches"], doc["bifurcations"], ax=ax)
    e = doc["excitation"]
    ax.set_title(f"{doc['model']['name']}: {e['amplitude_mm_pk_pk']:g} mm pk-pk, harmonic balance "
                 f"(solid stable, dashed unstable)" + ("" if doc["complete"] else " (incomplete)"))
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def _number(v, fmt):
    return "-" if v is None else format(v, fmt)


def _table(doc) -> str:
    lines = [f"{'f Hz':>8} {'branch':>6} {'kind':>9} {'T1 dB':>9} {'pk-pk dB':>9} {'RMS dB':>9} {'|mu|max':>8}  "
             f"stability"]
    for r in doc["rows"]:
        t = r["transmissibility_db"]
        lines.append(f"{r['frequency_hz']:8.3f} {_number(r['branch_id'], '>6')} {_number(r['branch_kind'], '>9')} "
                     f"{t['first_harmonic']:+9.3f} {t['peak_to_peak']:+9.3f} {t['rms']:+9.3f} "
                     f"{_number(r['largest_multiplier'], '8.4f')}  "
                     f"{r['stability'] or ('time domain' if r.get('fallback') else '-')}")
    for u in doc["unanswered"]:
        lines.append(f"{u['frequency_hz']:8.3f}  no answer: {u['reason']}")
    lines.append("bifurcations: " + ", ".join(f"{b['kind']} {b['frequency_hz']:.4f} Hz (branch {b['branch_id']})"
                                              for b in doc["bifurcations"]))
    return "\n".join(lines)


def _unanswered_summary(doc) -> str:
    """One line for the frequencies without an answer, grouped by reason."""
    by_reason = {}
    for u in doc["unanswered"]:
        by_reason.setdefault(u["reason"], []).append(u["frequency_hz"])
    n = len(doc["unanswered"])
    total = n + len({(r["frequency_hz"], r["direction"]) for r in doc["rows"]})
    parts = [f"{', '.join(f'{f:g}' for f in fs)} Hz: {reason}" for reason, fs in by_reason.items()]
    return f"{n} of {total} requested frequencies have no answer ({'; '.join(parts)})"


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    doc = run(args)
    if not doc["rows"]:  # nothing answered: nothing to write
        raise ComputationError(_unanswered_summary(doc))
    text = json.dumps(doc, indent=1, allow_nan=False)
    with OutputTransaction() as tx:  # the JSON and the plot as one unit
        if args.json and args.json != "-":
            tx.write_text(args.json, text + "\n")
        if args.plot:
            plot(doc, tx.path(Path(args.plot)))
    if args.json == "-":
        sys.stdout.write(text + "\n")
    elif not args.quiet:
        print(_table(doc))
    if doc["unanswered"]:
        where = f" (the document lists them under 'unanswered': {args.json})" if args.json and args.json != "-" else ""
        raise ComputationError(_unanswered_summary(doc) + where)
    return 0


def main(argv=None) -> int:
    return run_command(_main, argv, prog=PROG)
