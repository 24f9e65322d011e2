"""Process pools that end with their command: one worker initializer and one way to stop a pool.

Every process pool of the analyses (the study's local executor, the calibration's
:class:`~qzs_drake.analyses.calibration.pool.Predictor`, the comparison's ``jobs``) gives its
workers :func:`quiet_worker` and, when it is left by an error, Ctrl-C or SIGTERM, is stopped
by :func:`stop_pool`: pending tasks cancelled and the workers ended at once, not drained (a
drained pool keeps running for as long as its longest task, holding the caller's stdout).
The signals themselves are handled in the main process (``qzs_drake.apps.cli.run_command``:
SIGINT raises KeyboardInterrupt, SIGTERM its subclass ``Terminated``).
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time


def quiet_worker() -> None:
    """Pool initializer: the worker ignores Ctrl-C (SIGINT, which a terminal sends to the whole
    process group: the parent handles it and stops the pool) and dies at once on SIGTERM (the
    default action, also in a forked worker that inherited the parent's Python handler, which
    would wait for the worker's computation to return to Python first)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


@contextlib.contextmanager
def starting_workers():
    """Around ``pool.submit`` (which may start a worker): a worker started in the block begins
    with SIGINT ignored, so a Ctrl-C while it is still importing (before :func:`quiet_worker`
    runs; seconds for Drake) gives no traceback.  A spawned process inherits an ignored
    signal through exec; this process's own Ctrl-C meanwhile is held (blocked), not lost, and
    delivered at the end of the block.  Does nothing outside the main thread."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, handler if handler is not None else signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def stop_pool(pool, grace_s: float = 2.0) -> None:
    """Stop a ``concurrent.futures.ProcessPoolExecutor`` now.

    Pending tasks are cancelled, every worker is sent SIGTERM (SIGKILL after ``grace_s``) and
    reaped, and the pool's manager thread, which then finds the pool broken and closes its
    queues, is joined (at most ``grace_s`` more: Python 3.11's exit hook would otherwise race
    it on a closed pipe and print a traceback).  For a pool left by an exception (use
    ``pool.shutdown()`` on success, which lets running tasks finish).
    """
    processes = list((getattr(pool, "_processes", None) or {}).values())
    manager = getattr(pool, "_executor_manager_thread", None)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    pool.shutdown(wait=False, cancel_futures=True)
    deadline = time.monotonic() + grace_s
    for proc in processes:
        proc.join(max(0.0, deadline - time.monotonic()))
    for proc in processes:
        if proc.is_alive():
            proc.kill()
            proc.join(1.0)
    if manager is not None:
        manager.join(grace_s)
