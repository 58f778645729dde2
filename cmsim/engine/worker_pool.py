"""A process pool whose workers die with their driver, and that names the shard a dead worker was running.

Supported platforms: Linux and macOS (POSIX). Each worker, when it starts:

- on Linux asks the kernel to send it SIGKILL when its parent dies
  (``prctl(PR_SET_PDEATHSIG, SIGKILL)``), then checks that the parent is still
  the driver, which closes the window between the fork and that call;
- on every POSIX platform starts a daemon thread that checks every
  :data:`WATCH_PERIOD_S` that its parent is still the driver and ends the worker
  (``os._exit``) when it is not. On macOS this is the only guard; a worker in
  the middle of a compiled integration block notices when the block ends.

So a driver killed with ``kill -9`` (or by the out-of-memory killer) leaves no
worker behind writing shards or holding its standard streams. Workers are
started with ``fork`` on Linux (they inherit the compiled kernels) and ``spawn``
elsewhere; either way their parent is the driver.

A worker records in a shared table which shard it is running, so that when one
dies (killed, out of memory) the driver reports that shard and its cases.
:func:`run_tasks` is the one loop of the dataset runner and the paper study: in
this process for one worker or one task, else in the pool.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from ..errors import EnvironmentFailure

__all__ = ["WATCH_PERIOD_S", "run_in_pool", "run_tasks"]

#: how often a worker checks that its driver is alive [s]
WATCH_PERIOD_S = 0.25
_PR_SET_PDEATHSIG = 1  # linux/prctl.h

_slots = None  # the shared table (pid, shard) of this worker process
_slot = -1  # this worker's row in it


def _set_parent_death_signal() -> None:
    """Linux: SIGKILL this process when its parent dies (no-op where prctl is unavailable)."""
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):
        pass


def _watch_driver(driver_pid: int) -> None:
    while True:
        time.sleep(WATCH_PERIOD_S)
        if os.getppid() != driver_pid:
            os._exit(1)


def _bind_to_driver(driver_pid: int, slots) -> None:
    """Initializer of each worker: die with the driver; take a row of the shared table."""
    global _slots, _slot
    if sys.platform.startswith("linux"):
        _set_parent_death_signal()
    if os.getppid() != driver_pid:  # the driver died before the death signal was set
        os._exit(1)
    threading.Thread(target=_watch_driver, args=(driver_pid,), name="cmsim-driver-watch", daemon=True).start()
    with slots.get_lock():
        for row in range(len(slots) // 2):
            if slots[2 * row] == 0:
                slots[2 * row] = os.getpid()
                slots[2 * row + 1] = -1
                _slots, _slot = slots, row
                break


def _run_task(task: Callable, key: int, args: tuple):
    """Run ``task(*args)`` in a worker with ``key`` (the shard index) in this worker's row while it runs."""
    if _slots is not None:
        _slots[2 * _slot + 1] = key
    try:
        return task(*args)
    finally:
        if _slots is not None:
            _slots[2 * _slot + 1] = -1


def _start_method() -> str:
    return "fork" if sys.platform.startswith("linux") else "spawn"


def _dead_keys(slots, processes: dict) -> list[int]:
    """Keys the dead worker was running: rows with a task whose process was killed (not stopped by the pool,
    which sends SIGTERM to the others); all running keys when that cannot be told."""
    running = {slots[2 * r]: slots[2 * r + 1] for r in range(len(slots) // 2) if slots[2 * r] and slots[2 * r + 1] >= 0}
    killed = [
        key
        for pid, key in running.items()
        if pid in processes and processes[pid].exitcode not in (None, 0, -int(signal.SIGTERM))
    ]
    return sorted(killed or running.values())


def run_in_pool(
    workers: int,
    task: Callable,
    jobs: Iterable[tuple[int, tuple]],
    finished: Callable[[object], None],
    describe: Callable[[int], str],
) -> None:
    """Run ``task(*args)`` for every ``(key, args)`` of ``jobs`` on ``workers`` processes; call ``finished``
    with each result in the driver as it arrives.

    An exception of a task reaches the caller unchanged; a worker that dies makes an
    :class:`EnvironmentFailure` naming ``describe(key)`` of the task it was running.
    """
    jobs = list(jobs)
    ctx = multiprocessing.get_context(_start_method())
    slots = ctx.Array("q", 2 * workers)
    broken = False
    with ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=_bind_to_driver, initargs=(os.getpid(), slots)
    ) as pool:
        pending = {pool.submit(_run_task, task, key, args) for key, args in jobs}
        # the executor's table of its processes (pid -> Process; private, hence the default): once the pool
        # is shut down their exit codes tell a killed worker from those the pool stopped
        processes = getattr(pool, "_processes", None)
        if not isinstance(processes, dict):
            processes = {}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    try:
                        result = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        break
                    finished(result)
                if broken:
                    break
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise
    if broken:
        keys = _dead_keys(slots, processes)
        where = " or ".join(describe(k) for k in keys) if keys else "a task"
        raise EnvironmentFailure("", f"a worker process died while running {where}: killed or out of memory")


def run_tasks(
    workers: int,
    task: Callable,
    jobs: Iterable[tuple[int, tuple]],
    finished: Callable[[object], None],
    describe: Callable[[int], str],
    warm_up: Callable[[], None] | None = None,
) -> None:
    """Run ``task(*args)`` for every ``(key, args)`` of ``jobs`` and call ``finished`` with each result: in
    this process, in order, when ``workers`` or the number of jobs is at most 1; else on
    ``min(workers, len(jobs))`` processes (:func:`run_in_pool`), after ``warm_up()`` has run in this
    process (so that forked workers inherit what it loaded, e.g. compiled kernels).
    """
    jobs = list(jobs)
    workers = min(workers, len(jobs))
    if workers <= 1:
        for _key, args in jobs:
            finished(task(*args))
        return
    if warm_up is not None:
        warm_up()
    run_in_pool(workers, task, jobs, finished, describe)
