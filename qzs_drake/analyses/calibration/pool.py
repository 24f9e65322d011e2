"""The one process pool of the calibration: simulations of independent runs in parallel.

Each process keeps one :class:`~qzs_drake.analyses.calibration.simulation.RunEngine` per
run it has simulated (built diagrams and Simulators, every parameter in the context), so a
refit's simulations of a run reuse one diagram instead of building one each.  The models
(RigModel) travel to the workers pickled with each task.  The workers ignore Ctrl-C and die on
SIGTERM (``worker_pools.quiet_worker``); a Predictor left by an exception (an interrupt,
SIGTERM) stops them at once (``worker_pools.stop_pool``) instead of waiting for their
simulations."""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor

from qzs_drake.analyses.calibration.simulation import DEFAULT_ACCURACY, Prediction, RunEngine, SimulationError
from qzs_drake.analyses.worker_pools import quiet_worker, stop_pool

_WORKER_RUNS = None
_WORKER_ENGINES = {}  # run index -> RunEngine, in a worker process


def limit_blas_threads(n: int = 1) -> list:
    """Limit every OpenBLAS loaded in this process (numpy's, scipy's) to ``n`` threads.

    The calibration's parallelism is its process pool; BLAS threads on top of it
    oversubscribe the cores, and OpenBLAS's waiting threads burn CPU that the other
    processes need (measured on 2 shared cores: ``prepare_runs`` of the 12-run benchmark
    took 15-17 s with numpy's default threads, 1.5 s with one).  Returns the libraries
    limited (none found: nothing changes).  Environment variables cannot do this once
    numpy is imported; this calls the libraries' own ``*openblas_set_num_threads*``.
    """
    import ctypes

    done = []
    try:
        with open("/proc/self/maps") as f:
            paths = sorted({line.split()[-1] for line in f if "openblas" in line.rsplit("/", 1)[-1].lower()})
    except OSError:  # pragma: no cover - not Linux
        return done
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:  # pragma: no cover
            continue
        for name in ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads",
                     "openblas_set_num_threads64_", "openblas_set_num_threads"):
            fn = getattr(lib, name, None)
            if fn is not None:
                fn(int(n))
                done.append(path)
                break
    return done


def _init_worker(run_inputs):
    global _WORKER_RUNS
    quiet_worker()  # a forked worker would otherwise keep the parent's handlers
    _WORKER_RUNS = run_inputs
    _WORKER_ENGINES.clear()
    limit_blas_threads(1)  # the pool is the parallelism
    import pydrake.systems.analysis  # noqa: F401  (import once per worker, not per task)


def _worker_task(args):
    return _simulate_local(_WORKER_RUNS, args, _WORKER_ENGINES)


def _mp_context():
    """fork where the platform has it (workers start at once, inherit the imports, and a
    caller's script needs no ``if __name__ == "__main__"`` guard); spawn elsewhere."""
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def available_cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


class Predictor:
    """Simulates a model on every run, in parallel processes (independent runs).

    ``jobs``: worker processes (default: the available cores, at most the number of runs);
    1 simulates in this process.  Use as a context manager so the workers are shut down.
    """

    def __init__(self, run_inputs, jobs: int | None = None, accuracy: float = DEFAULT_ACCURACY):
        self.run_inputs = list(run_inputs)
        self.accuracy = accuracy
        n = available_cores() if jobs is None else int(jobs)
        self.jobs = max(1, min(n, len(self.run_inputs)))
        self._pool = None
        self._engines = {}  # run index -> RunEngine (jobs == 1: in this process)
        self._cost = {}  # (run index, window_s, run_in_s) -> derivative evaluations of its last simulation
        self.simulations = 0
        if self.jobs > 1:
            self._pool = ProcessPoolExecutor(self.jobs, mp_context=_mp_context(),
                                             initializer=_init_worker, initargs=(self.run_inputs,))

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close(now=exc_type is not None)

    def close(self, now: bool = False):
        """Shut the workers down (``now``: stop them at once, their simulations abandoned)."""
        if self._pool is not None:
            if now:
                stop_pool(self._pool)
            else:
                self._pool.shutdown(cancel_futures=True)
            self._pool = None

    def predict_many(self, specs_and_runs, accuracy: float | None = None, window_s=None, run_in_s=None,
                     starts=None):
        """Predictions for a list of (spec, run index) pairs, in order (see simulate_run).

        ``starts``: per pair, a periodic orbit to start on (simulation.OrbitStart) or None.
        A simulation that fails gives its SimulationError in its place (not raised)."""
        acc = self.accuracy if accuracy is None else accuracy
        starts = [None] * len(specs_and_runs) if starts is None else list(starts)
        tasks = [(spec, i, acc, window_s, run_in_s, st) for (spec, i), st in zip(specs_and_runs, starts)]
        self.simulations += len(tasks)
        if self._pool is None:
            out = [_simulate_local(self.run_inputs, t, self._engines) for t in tasks]
        else:
            # longest first (the last cost measured for that run and window), so that the
            # workers finish together; every simulation is deterministic, the order changes no result
            known = [self._cost.get((i, window_s, run_in_s)) for _, i in specs_and_runs]
            top = max((c for c in known if c is not None), default=0)
            order = sorted(range(len(tasks)), key=lambda j: -(top + 1 if known[j] is None else known[j]))
            futures = {j: self._pool.submit(_worker_task, tasks[j]) for j in order}
            out = [futures[j].result() for j in range(len(tasks))]
        for (_, i), p in zip(specs_and_runs, out):
            if isinstance(p, Prediction):
                self._cost[(i, window_s, run_in_s)] = p.derivative_evaluations
        return out

    def predict(self, spec, runs=None, accuracy: float | None = None):
        """Predictions of ``spec`` for the runs (indices; default all); raises the first failure."""
        idx = range(len(self.run_inputs)) if runs is None else runs
        out = self.predict_many([(spec, i) for i in idx], accuracy)
        for p in out:
            if isinstance(p, SimulationError):
                raise p
        return out


def _simulate_local(run_inputs, task, engines):
    """A Prediction, or the SimulationError (returned, not raised: the caller decides).

    ``engines``: this process's RunEngine per run index (filled as runs are first seen)."""
    spec, index, accuracy, window_s, run_in_s, start = task
    try:
        engine = engines.get(index)
        if engine is None:
            engine = engines[index] = RunEngine(run_inputs[index])
        return engine.simulate(spec, accuracy, window_s, run_in_s, start)
    except SimulationError as exc:
        return exc
