"""``python -m qzs_drake.study STUDY --out DIR``: run a design study or Monte Carlo.

STUDY is a study file (schema qzs-study/1) or the name of a shipped one
(``qzs_drake/studies/*.json``); its model is any model file (``qzs-model/1`` -- the shipped
``two-mass-isolator``, ``bouc-wen-isolator``, ``oblique-spring-isolator``, a calibration's
``model.json`` -- or an older format: ``seed-000``, ``dmax``).  Runs on a local process pool by default (``--workers``),
on a Dask cluster with ``--scheduler tcp://HOST:PORT`` or on a LocalCluster of N
single-threaded workers with ``--dask-local N`` (extra ``[dask]``).  Resumable: rerun the
same command and the designs already in DIR/cache are not recomputed.  Writes
DIR/results.csv (and results.parquet with pyarrow), DIR/summary.json and DIR/plots/*.png.

``--n`` and ``--seed`` override the study file's sample size and seed (a warning says when the
Sobol' indices need a larger n: the negative ones, their 95 % intervals, the n that would
narrow them).  Warnings print as ``python -m qzs_drake.study: warning: ...``, also with ``-q``.
An output folder holds one study: another study's folder is refused (exit 2, naming both).
A corrupt cache entry is recomputed, with a warning counting them; a cache that cannot be
written is refused before anything is computed (exit 2, naming the path).

Exit codes: 0 done (failed designs are recorded in the table, not fatal), 2 bad input (the
message names the file, line, key or flag), 3 the study could not run, 130 interrupted
(Ctrl-C), 143 terminated (SIGTERM); after 130 or 143 the workers are ended, the finished
designs are in the cache, nothing else is written: rerun the same command to resume.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from qzs_drake.analyses.study import load_study, run_study, shipped_studies
from qzs_drake.analyses.study.executors import DaskStudyExecutor, ProcessPoolStudyExecutor, SerialExecutor
from qzs_drake.analyses.study.plots import write_study_plots
from qzs_drake.analyses.study.spec import with_sampling
from qzs_drake.apps.cli import (add_common_flags, add_output_flags, positive_int, probe_output_flags,
                                progress_reporter, quiet_output, run_command, write_json_flag)
from qzs_drake.errors import EXIT_OK, InputError


def build_parser():
    p = argparse.ArgumentParser(prog="python -m qzs_drake.study", description=__doc__,
                                epilog="example: python -m qzs_drake.study seed-000-tolerance --out tol_out "
                                       "--dask-local 2\nexit status: 0 done, 2 bad input or output path, "
                                       "3 the study could not run, 130 interrupted, 143 terminated (SIGTERM); "
                                       "rerun to resume",
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", nargs="?", help="a study file or a shipped study's name (see --list)")
    p.add_argument("--out", help="output folder (created; must be new, empty or an earlier run's)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None,
                       help=f"local worker processes (default: {min(2, os.cpu_count() or 1)}; 1 runs in this process)")
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on the Dask scheduler at this address")
    where.add_argument("--dask-local", type=int, metavar="N", help="run on a Dask LocalCluster of N workers")
    p.add_argument("--batch", type=int, default=1, metavar="K",
                   help="designs per task (default 1); for cheap designs on a cluster, e.g. 50 (see README)")
    p.add_argument("--retry-failed", action="store_true", help="recompute designs cached as failed")
    p.add_argument("--n", type=positive_int(1), metavar="N",
                   help="the sample size (sampling.n of the study file: Monte Carlo points, or the Saltelli design's "
                        "N, which makes N (d + 2) designs); not for a grid")
    p.add_argument("--seed", type=positive_int(0), metavar="SEED", help="the sample's seed (sampling.seed)")
    p.add_argument("--no-plots", action="store_true", help="write no PNG plots")
    p.add_argument("--list", action="store_true", help="list the shipped studies and exit")
    add_output_flags(p, json_what="the summary (targets' probabilities, statistics, Sobol' indices, files)",
                     quiet_help="no progress bar or lines")
    add_common_flags(p, progress=True)
    return p


def make_executor(args):
    """The executor the flags ask for (``qzs_drake.analyses.study.executors``)."""
    if args.scheduler:
        return DaskStudyExecutor(address=args.scheduler)
    if args.dask_local is not None:
        return DaskStudyExecutor(local_workers=args.dask_local)
    workers = args.workers if args.workers is not None else min(2, os.cpu_count() or 1)
    if workers < 1:
        raise InputError(f"--workers: must be >= 1, got {workers}")
    return SerialExecutor() if workers == 1 else ProcessPoolStudyExecutor(workers)


class DesignProgress:
    """The runner's ``progress(done, total, record)`` on the command's progress reporter
    (``qzs_drake.apps.cli.progress_reporter``: a bar, whole lines, or nothing with ``-q``),
    with the count of the designs that failed."""

    def __init__(self, reporter):
        self.reporter, self.failed = reporter, 0

    def __call__(self, done, total, record):
        if record["status"] != "ok" and not record.get("cached"):
            self.failed += 1
        if self.reporter is not None:
            self.reporter(done, total, f"failed {self.failed}")

    def close(self):
        if self.reporter is not None:
            self.reporter.close()


def body(args) -> int:
    if args.list:
        for name, path in shipped_studies().items():
            print(f"{name}: {path}")
        return EXIT_OK
    if not args.study:
        raise InputError("STUDY: give a study file or a shipped study's name (--list shows them)")
    if not args.out:
        raise InputError("--out: give an output folder")
    probe_output_flags(args, inputs=[args.study] if Path(args.study).exists() else [])
    study = with_sampling(load_study(args.study), n=args.n, seed=args.seed)
    executor = make_executor(args)
    bar = DesignProgress(progress_reporter(args, unit="design", desc="study"))
    print(f"study {study.name}: {len(study.designs())} designs ({study.method}) of {study.model_source} "
          f"on {executor.description}", file=sys.stderr)
    try:
        with executor:
            result = run_study(study, args.out, executor=executor, progress=bar, retry_failed=args.retry_failed,
                               batch_size=args.batch)
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM: run_command says which, in one line
        bar.close()
        if Path(args.out, "cache").is_dir():
            exc.add_note(f"finished designs are cached in {Path(args.out, 'cache')}: rerun the same command "
                         "to resume")
        raise
    bar.close()
    files = list(result.files)
    if not args.no_plots:
        files += write_study_plots(result, result.out_dir / "plots")
    s = result.summary
    write_json_flag(args, {"study": study.name, "out_dir": str(result.out_dir), "files": [str(f) for f in files],
                           "computed": result.computed, "from_cache": result.from_cache,
                           "wall_time_s": result.wall_time_s, "summary": s})
    if args.json == "-":
        return EXIT_OK
    print(f"study {study.name}: {s['n_designs']} designs, {s['status_counts']}; computed {result.computed}, "
          f"from cache {result.from_cache}; {result.wall_time_s:.1f} s")
    for t in s["targets"]:
        print(f"  P({t['label']}) = {t['probability']:.3f} (95 % {t['ci95'][0]:.3f}-{t['ci95'][1]:.3f}, "
              f"{t['n_meeting']}/{t['n_ok']} designs)")
    for out, entry in s["sobol_indices"].items():
        top = sorted(entry["first_order"].items(), key=lambda kv: -kv[1])[:3]
        print(f"  {out}: largest first-order Sobol' indices " + ", ".join(f"{k} {v:.2f}" for k, v in top))
    for f in s["first_failures"][:5]:
        print(f"  design {f['design']} {f['status']}: {f['error']}")
    print(f"wrote {len(files)} files to {result.out_dir}/")
    return EXIT_OK


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    with quiet_output(args):
        return body(args)


def main(argv=None) -> int:
    return run_command(_main, argv, prog="python -m qzs_drake.study")


if __name__ == "__main__":
    sys.exit(main())
