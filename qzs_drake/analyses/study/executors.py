"""Where the designs run: the executor is injected into ``run_study``; the design function
(``evaluate.evaluate_design``) is the same in every mode.

An executor has ``map_unordered(fn, tasks)``: an iterator of ``(task, result)`` in the order
they finish, with at most ``window`` tasks in flight (so a million-design study does not
queue a million futures), and ``close()``.  Closing the iterator early (an interrupt)
cancels what has not started.  A worker that dies is reported as a failed design, not
raised.

* :class:`SerialExecutor`: in this process (tests, debugging, ``--workers 1``);
* :class:`ProcessPoolStudyExecutor`: a local ``concurrent.futures`` process pool ("spawn"),
  the default: no Dask needed; its workers ignore Ctrl-C and die on SIGTERM
  (``worker_pools.quiet_worker``), and a pool left by an exception (an interrupt, SIGTERM) is
  stopped at once (``worker_pools.stop_pool``), not drained;
* :class:`DaskStudyExecutor`: a ``dask.distributed`` cluster at a scheduler address, or a
  ``LocalCluster`` of N single-threaded worker processes (optional extra ``[dask]``).
"""

from __future__ import annotations

import multiprocessing
from collections import deque
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from qzs_drake.analyses.worker_pools import quiet_worker, starting_workers, stop_pool
from qzs_drake.errors import InputError


def crash_record(task, exc) -> dict:
    """The record of a design whose worker died or whose result could not come back."""
    return {"index": task["index"], "key": task["key"], "status": "failed", "outputs": {},
            "error": f"worker: {type(exc).__name__}: {exc}", "time_s": 0.0}


class SerialExecutor:
    workers = 1
    description = "this process (serial)"

    def map_unordered(self, fn, tasks):
        for t in tasks:
            yield t, fn(t)

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def abort(self):
        """Stop now (the block was left by an exception): by default, :meth:`close`."""
        self.close()


class _WindowedExecutor(SerialExecutor):
    """Submission with a bounded window over ``_submit(fn, task) -> future``."""

    def __init__(self, window):
        self.window = window

    def map_unordered(self, fn, tasks):
        pending = deque(tasks)
        running = {}
        try:
            while pending or running:
                while pending and len(running) < self.window:
                    t = pending.popleft()
                    running[self._submit(fn, t)] = t
                for fut in self._wait_any(list(running)):
                    t = running.pop(fut)
                    try:
                        res = self._result(fut)
                    except Exception as exc:  # noqa: BLE001 - a dead worker fails one design
                        res = crash_record(t, exc)
                    yield t, res
        finally:
            for fut in running:
                fut.cancel()


class ProcessPoolStudyExecutor(_WindowedExecutor):
    """A local process pool of ``workers`` processes (spawned: Drake is not fork-safe)."""

    def __init__(self, workers: int = 2, window: int | None = None):
        if not isinstance(workers, int) or workers < 1:
            raise InputError(f"--workers: must be an integer >= 1, got {workers!r}")
        super().__init__(window or 4 * workers)
        self.workers = workers
        self.description = f"a local pool of {workers} process(es)"
        self._pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                         initializer=quiet_worker)

    def _submit(self, fn, t):
        with starting_workers():
            return self._pool.submit(fn, t)

    @staticmethod
    def _wait_any(futures):
        return wait(futures, return_when=FIRST_COMPLETED).done

    @staticmethod
    def _result(fut):
        return fut.result()

    def close(self):
        self._pool.shutdown(wait=True, cancel_futures=True)

    def abort(self):
        stop_pool(self._pool)


class DaskStudyExecutor(_WindowedExecutor):
    """dask.distributed: ``address`` ("tcp://host:8786") of a running scheduler, or
    ``local_workers`` = N for a LocalCluster of N single-threaded worker processes.  Every
    worker must be able to import ``qzs_drake`` (installed there, same version)."""

    def __init__(self, address: str | None = None, local_workers: int | None = None, window: int | None = None,
                 connect_timeout_s: float = 30.0):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise InputError("Dask is not installed: pip install 'qzs_drake[dask]' (dask[distributed])") from None
        self._cluster = None
        if (address is None) == (local_workers is None):
            raise InputError("DaskStudyExecutor: give a scheduler address or local_workers, not both")
        if local_workers is not None:
            if not isinstance(local_workers, int) or local_workers < 1:
                raise InputError(f"--dask-local: must be an integer >= 1, got {local_workers!r}")
            self._cluster = LocalCluster(n_workers=local_workers, threads_per_worker=1, processes=True,
                                         dashboard_address=None)
            self.client = Client(self._cluster)
            self.description = f"a Dask LocalCluster of {local_workers} single-threaded worker(s)"
        else:
            try:
                self.client = Client(address, timeout=connect_timeout_s)
            except (OSError, TimeoutError, ValueError) as exc:
                raise InputError(f"--scheduler {address}: cannot connect to a Dask scheduler ({exc})") from None
            self.description = f"the Dask scheduler at {address}"
        n = max(1, sum(self.client.nthreads().values()))
        self.workers = n
        super().__init__(window or 4 * n)

    def _submit(self, fn, t):
        return self.client.submit(fn, t, key=f"qzs-design-{t['key']}", pure=False)

    @staticmethod
    def _wait_any(futures):
        from distributed import wait as dask_wait  # optional extra [dask]: imported when used

        return dask_wait(futures, return_when="FIRST_COMPLETED").done

    @staticmethod
    def _result(fut):
        return fut.result()

    def close(self):
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()
