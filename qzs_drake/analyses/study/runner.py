"""Run a study: designs -> tasks -> (cache | executor) -> table, CSV/Parquet, summary.

The output folder is probed before anything is computed: it is created if missing; an
existing one must be empty or hold this package's ``study-manifest.json`` of the same study
(its name and its model's content: a folder of another study is refused, naming both, and
nothing of it changes); nothing in it is ever deleted.  The cache is checked before anything
is computed too (``cache.ResultCache.check_writable``); a cache entry that does not verify
(truncated, empty, edited) is recomputed, with one warning that counts them.  Identical
designs (same hash) are computed once.  Progress goes to ``progress(done, total, record)``
after every design, cached ones included (``record["cached"]``).  results.csv,
results.parquet and summary.json are written as one unit (``output_paths.OutputTransaction``):
an interrupt leaves the earlier ones or the new ones, never half of one.

Warnings (``warnings.warn``, and in ``summary["warnings"]``): corrupt cache entries, a Sobol'
or Saltelli n that is not a power of 2, and Sobol' indices that the study's n cannot resolve
(``sampling.sobol_resolution``: the negative ones, the median and widest 95 % intervals,
and the n that would narrow them).
"""

from __future__ import annotations

import hashlib
import json
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from qzs_drake.errors import InputError
from qzs_drake.analyses.study import paths as P
from qzs_drake.analyses.study.cache import ResultCache
from qzs_drake.analyses.study.evaluate import DesignTask, design_key, evaluate_batch, evaluate_design
from qzs_drake.analyses.study.executors import SerialExecutor
from qzs_drake.analyses.study.models import without_text
from qzs_drake.analyses.study.results import (build_table, output_statistics, sensitivity,
                                              target_probabilities)
from qzs_drake.analyses.study.sampling import sobol_resolution
from qzs_drake.analyses.study.spec import Study, load_study
from qzs_drake.json_data import json_ready
from qzs_drake.output_paths import OutputTransaction, check_writable

MANIFEST = "study-manifest.json"
MANIFEST_SCHEMA = "qzs-study-output/1"
SUMMARY_FORMAT = "qzs-study-summary/1"


@dataclass
class StudyResult:
    study: Study
    table: object  # pandas.DataFrame
    computed: int  # designs evaluated by this run
    from_cache: int  # designs taken from the cache
    wall_time_s: float
    out_dir: Path | None
    summary: dict = field(default_factory=dict)
    files: list = field(default_factory=list)
    warnings: list = field(default_factory=list)  # what this run warned of (also summary["warnings"])


def model_checksum(study: Study) -> str:
    """SHA-256 of the study's model document (its schema and all but its top-level text, as
    a design's key has it): which model a folder's results are of, wherever its file lies."""
    blob = json.dumps({"schema": study.model_schema, "model": without_text(study.model_data)}, sort_keys=True,
                      separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(blob.encode()).hexdigest()


def _manifest(study: Study) -> dict:
    return {"schema": MANIFEST_SCHEMA, "study": study.name, "source": study.source, "model": study.model_source,
            "model_sha256": model_checksum(study)}


def _refuse_another_study(out: Path, old: dict, study: Study) -> None:
    """InputError if the manifest ``old`` of ``out`` is of another study (other name, or the same
    name with another model), naming the folder and both studies."""
    same_name = old.get("study") == study.name
    if "model_sha256" in old:
        same_model = old["model_sha256"] == model_checksum(study)
    else:  # a manifest of an earlier version: the model as its file was named
        same_model = old.get("model") == study.model_source
    if same_name and same_model:
        return
    what = "another model" if same_name else "another study"
    raise InputError(f"--out {out}: holds the results of study {old.get('study')!r} (model {old.get('model')}, "
                     f"from {old.get('source')}); this is {what}: {study.name!r} (model {study.model_source}, "
                     f"from {study.source}). Choose another folder for it (nothing was changed)")


def prepare_out_dir(out_dir, study: Study, write_manifest: bool = True) -> Path:
    """Create or check ``out_dir`` (InputError naming it if it is not usable, or if it holds
    another study's results); ``write_manifest``: then write this study's manifest there."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    manifest = out / MANIFEST
    if out.is_dir() and any(out.iterdir()) and not manifest.is_file():
        raise InputError(f"--out {out}: the folder is not empty and is not a study output folder (no {MANIFEST}); "
                         "choose a new or empty folder (nothing is deleted)")
    if manifest.is_file():
        try:
            old = json.loads(manifest.read_text())
        except (OSError, ValueError):
            raise InputError(f"--out {out}: {MANIFEST} is unreadable; choose another folder") from None
        if not isinstance(old, dict) or old.get("schema") != MANIFEST_SCHEMA:
            raise InputError(f"--out {out}: {MANIFEST} is not a qzs_drake study manifest")
        _refuse_another_study(out, old, study)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out {out}: cannot write there ({exc.strerror or exc})") from None
    check_writable(out, f"--out {out}: cannot write there")
    if write_manifest:
        write_study_manifest(out, study)
    return out


def write_study_manifest(out: Path, study: Study) -> None:
    """``out/study-manifest.json``: whose results the folder holds (written whole)."""
    with OutputTransaction() as tx:
        tx.write_text(out / MANIFEST, json.dumps(_manifest(study), indent=1))


def make_tasks(study: Study):
    """(designs, keys, {key: task dict}, {key: record} of designs refused before evaluation)."""
    designs = study.designs()
    keys, tasks, refused = [], {}, {}
    for d in designs:
        where = f"{study.source}: design {d.index} ({study.model_source} with " + \
                ", ".join(f"{k} = {v:.6g}" for k, v in d.values.items()) + ")"
        try:
            params = P.apply_values(study.model_data, d.assignments)
        except InputError as exc:
            key = design_key(study.model_schema, {"refused": repr(sorted(d.assignments.items()))}, study.outputs)
            refused[key] = {"index": d.index, "key": key, "status": "invalid", "outputs": {}, "time_s": 0.0,
                            "error": f"InputError: {where}: {exc}"}
            keys.append(key)
            continue
        key = design_key(study.model_schema, params, study.outputs)
        keys.append(key)
        if key not in tasks:  # the text (description, citations) stays home: a task carries numbers
            sent = without_text(params, keep=("name",))
            tasks[key] = DesignTask(d.index, key, study.model_schema, where, sent, study.outputs).as_dict()
    return designs, keys, tasks, refused


def run_study(study: Study | str | Path, out_dir: str | Path | None = None, executor=None,
              progress: Callable | None = None, retry_failed: bool = False, batch_size: int = 1) -> StudyResult:
    """Run ``study`` (a Study, a shipped name or a path).  ``out_dir``: results, cache and
    manifest (None: no files, no cache); ``executor``: see ``executors.py`` (default: serial,
    in this process); ``progress(done, total, record)``; ``retry_failed``: recompute designs
    cached as failed; ``batch_size``: designs per task (``evaluate.evaluate_batch``; results
    are cached when their batch returns).  KeyboardInterrupt propagates after the finished
    designs are cached.

    Parameters
    ----------
    study : Study, str or Path
        A parsed study (:func:`~qzs_drake.analyses.study.spec.parse_study`), a shipped name
        or a study file.
    out_dir : str or Path, optional
        Folder for the results table, the cache and the manifest (new, empty or an earlier
        run's); None writes nothing.
    executor : optional
        ``SerialExecutor()`` (default), ``ProcessPoolStudyExecutor(n)`` or ``DaskStudyExecutor(...)``.
    progress : callable, optional
        ``progress(done, total, record)`` after each design.
    retry_failed : bool
        Recompute designs cached as failed.
    batch_size : int
        Designs per task (>= 1).

    Returns
    -------
    StudyResult
        ``table`` (pandas DataFrame: one row per design, the variables and the outputs by
        column, ``status``), ``summary`` (targets, sensitivities).

    Raises
    ------
    qzs_drake.errors.InputError
        A bad study, ``out_dir`` or ``batch_size``.

    Examples
    --------
    The static load of each design is m g:

    >>> import json
    >>> from qzs_drake.analyses.study.spec import parse_study
    >>> study = parse_study(json.dumps({
    ...     "schema": "qzs-study/1", "name": "mass", "model": "seed-000",
    ...     "variables": [{"path": "mass_kg", "values": [10.7, 11.2]}],
    ...     "sampling": {"method": "grid"}, "outputs": {"statics": {"n_points": 101}}}))
    >>> table = run_study(study).table
    >>> [round(x, 9) for x in table["statics.load_n"]] == [round(m * 9.81, 9) for m in (10.7, 11.2)]
    True
    """
    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise InputError(f"--batch: must be an integer >= 1, got {batch_size!r}")
    if not isinstance(study, Study):
        study = load_study(study)
    t0 = time.perf_counter()
    out = prepare_out_dir(out_dir, study, write_manifest=False) if out_dir is not None else None
    cache = ResultCache(out / "cache") if out is not None else None
    notes = sampling_warnings(study)
    designs, keys, tasks, records = make_tasks(study)
    cached = set()
    todo = []
    corrupt = []  # (entry, what is wrong)
    for key, task in tasks.items():
        rec, problem = cache.lookup(key) if cache is not None else (None, None)
        if problem is not None:
            corrupt.append((cache.path(key), problem))
        if rec is not None and not (retry_failed and rec["status"] == "failed"):
            records[key] = rec
            cached.add(key)
        else:
            todo.append(task)
    if cache is not None:  # before anything is computed: the results must have somewhere to go
        cache.check_writable(t["key"] for t in todo)
        write_study_manifest(out, study)
    if corrupt:
        notes.append(corrupt_cache_warning(cache.root, corrupt))
    for text in notes:
        warnings.warn(text, UserWarning, stacklevel=2)
    total, done = len(tasks), 0
    if progress is not None:
        for key in cached:
            done += 1
            progress(done, total, dict(records[key], cached=True))
    executor = executor or SerialExecutor()
    computed = 0
    if batch_size == 1:
        results = executor.map_unordered(evaluate_design, todo)
    else:
        batches = [{"index": todo[i]["index"], "key": f"batch-{todo[i]['key']}", "tasks": todo[i:i + batch_size]}
                   for i in range(0, len(todo), batch_size)]
        results = _unbatch(executor.map_unordered(evaluate_batch, batches))
    try:
        for task, rec in results:
            records[task["key"]] = rec
            if cache is not None:
                cache.put(rec)
            computed += 1
            done += 1
            if progress is not None:
                progress(done, total, dict(rec, cached=False))
    finally:
        results.close()
    table = build_table(study, designs, records, cached, keys)
    summary = summarise(study, table, computed, len(cached), time.perf_counter() - t0)
    resolution = summary.get("sobol_resolution")
    if resolution and resolution["warning"]:
        warnings.warn(resolution["warning"], UserWarning, stacklevel=2)
        notes.append(resolution["warning"])
    summary["warnings"] = notes
    result = StudyResult(study, table, computed, len(cached), time.perf_counter() - t0, out, summary,
                         warnings=notes)
    if out is not None:
        result.files = write_results(result)
    return result


def sampling_warnings(study: Study) -> list:
    """A Sobol' or Saltelli sample of n points, n not a power of 2: the points lose the balance
    that makes them better than random ones (``scipy.stats.qmc.Sobol``)."""
    if study.method in ("sobol", "saltelli") and study.n and study.n & (study.n - 1):
        up = 1 << (study.n - 1).bit_length()
        return [f"sampling n = {study.n} is not a power of 2: scrambled Sobol' points keep their balance only at "
                f"powers of 2; n = {up} (or {up // 2}) would"]
    return []


def corrupt_cache_warning(root, corrupt: list) -> str:
    """One line counting the corrupt entries (recomputed), naming the first few and what is wrong."""
    n = len(corrupt)
    shown = "; ".join(f"{Path(p).name[:12]}...: {why}" for p, why in corrupt[:3])
    more = f"; and {n - 3} more" if n > 3 else ""
    return (f"{n} corrupt cache entr{'y' if n == 1 else 'ies'} in {root} {'was' if n == 1 else 'were'} recomputed "
            f"({shown}{more})")


def _unbatch(results):
    """(task, record) per design from (batch, [records] or one crash record) per batch."""
    try:
        for batch, recs in results:
            if isinstance(recs, dict):  # the worker died: every design of the batch failed
                recs = [dict(recs, index=t["index"], key=t["key"]) for t in batch["tasks"]]
            yield from zip(batch["tasks"], recs)
    finally:
        results.close()


def summarise(study, table, computed, from_cache, wall_time_s) -> dict:
    counts = table["status"].value_counts().to_dict()
    failures = table[table["status"] != "ok"][["design", "status", "error"]].head(20).to_dict("records")
    indices = sensitivity(study, table)
    out = {"format": SUMMARY_FORMAT, "study": study.name, "source": study.source, "model": study.model_source,
           "sampling": study.method, "n": study.n, "seed": study.seed,
           "n_designs": int(len(table)), "status_counts": {k: int(v) for k, v in counts.items()},
           "computed_this_run": computed, "from_cache": from_cache, "wall_time_s": wall_time_s,
           "variables": [{"column": v.column, "distribution": v.marginal.describe(), "nominal": v.nominal,
                          "source": v.source} for v in study.variables],
           "outputs": study.output_columns(), "targets": target_probabilities(study, table),
           "statistics": output_statistics(study, table), "sobol_indices": indices,
           "first_failures": failures}
    if indices:
        out["sobol_resolution"] = sobol_resolution(indices, study.n)
    return out


def write_results(result: StudyResult) -> list:
    """results.csv, results.parquet (when pyarrow is installed) and summary.json, as one unit
    (each written to a temporary beside it, all renamed into place at the end)."""
    out = result.out_dir
    files = [out / "results.csv"]
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        parquet = False
    else:
        parquet = True
        files.append(out / "results.parquet")
    files.append(out / "summary.json")
    with OutputTransaction() as tx:
        result.table.to_csv(tx.path(files[0]), index=False)
        if parquet:
            result.table.to_parquet(tx.path(files[1]), index=False)
        tx.write_text(files[-1], json.dumps(json_ready(result.summary), indent=1))
    return files
