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

_slots = None  # the shared table (pid, shard, start [ms]) of this worker process
_ROW = 3  # columns of a row of the shared table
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
    """Initializer of each worker: die with the driver; take a row of the shared table; leave SIGINT to
    the driver (Ctrl-C on a terminal reaches the whole process group: the driver decides, see
    :func:`run_in_pool`)."""
    global _slots, _slot
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        _set_parent_death_signal()
    if os.getppid() != driver_pid:  # the driver died before the death signal was set
        os._exit(1)
    threading.Thread(target=_watch_driver, args=(driver_pid,), name="cmsim-driver-watch", daemon=True).start()
    with slots.get_lock():
        for row in range(len(slots) // _ROW):
            if slots[_ROW * row] == 0:
                slots[_ROW * row] = os.getpid()
                slots[_ROW * row + 1] = -1
                _slots, _slot = slots, row
                break


def _run_task(task: Callable, key: int, args: tuple):
    """Run ``task(*args)`` in a worker with ``key`` (the shard index) in this worker's row while it runs."""
    if _slots is not None:
        _slots[_ROW * _slot + 2] = int(time.time() * 1000)
        _slots[_ROW * _slot + 1] = key
    t0 = time.perf_counter()
    try:
        result = task(*args)
        return time.perf_counter() - t0, result
    finally:
        if _slots is not None:
            _slots[_ROW * _slot + 1] = -1


def _start_method() -> str:
    return "fork" if sys.platform.startswith("linux") else "spawn"


def _running(slots) -> list[tuple[int, int, float]]:
    """(pid, key, start [s since the epoch]) of each worker running a task."""
    rows = [tuple(slots[_ROW * r : _ROW * r + _ROW]) for r in range(len(slots) // _ROW)]
    return [(pid, key, start / 1000.0) for pid, key, start in rows if pid and key >= 0]


def _dead_keys(slots, processes: dict) -> list[int]:
    """Keys the dead worker was running: rows with a task whose process was killed (not stopped by the pool,
    which sends SIGTERM to the others); all running keys when that cannot be told."""
    running = {pid: key for pid, key, _ in _running(slots)}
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
    noun: str = "task",
    note: str = "",
) -> None:
    """Run ``task(*args)`` for every ``(key, args)`` of ``jobs`` on ``workers`` processes; call ``finished``
    with each result in the driver as it arrives.

    An exception of a task reaches the caller unchanged; a worker that dies makes an
    :class:`EnvironmentFailure` naming ``describe(key)`` of the task it was running.

    Ctrl-C (SIGINT, which the workers ignore) cancels the tasks not started, prints on stderr which
    tasks are running (``describe(key)``; ``noun`` names them) and about how long they have left (the
    median time of the tasks finished so far, less the time they have run) and ``note``, waits for
    them, stops the workers and raises KeyboardInterrupt; a second Ctrl-C stops the running tasks at once.
    """
    jobs = list(jobs)
    ctx = multiprocessing.get_context(_start_method())
    slots = ctx.Array("q", _ROW * workers)
    broken = False
    durations: list[float] = []
    pool = ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=_bind_to_driver, initargs=(os.getpid(), slots)
    )
    keys = {pool.submit(_run_task, task, key, args): key for key, args in jobs}
    pending = set(keys)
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
                    seconds, result = fut.result()
                except BrokenProcessPool:
                    broken = True
                    break
                durations.append(seconds)
                finished(result)
            if broken:
                break
    except KeyboardInterrupt:
        for fut in pending:
            fut.cancel()
        _finish_running(keys, pending, slots, processes, durations, describe, noun, note)
        raise
    except BaseException:
        for fut in pending:
            fut.cancel()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    if broken:
        keys = _dead_keys(slots, processes)
        where = " or ".join(describe(k) for k in keys) if keys else "a task"
        raise EnvironmentFailure("", f"a worker process died while running {where}: killed or out of memory")


def _finish_running(keys: dict, pending, slots, processes: dict, durations, describe, noun, note) -> None:
    """After Ctrl-C: say which tasks are still running and about how long they take, wait for them (a
    shard's worker writes and journals it: a resume keeps it), or stop them at a second Ctrl-C; then stop
    the workers (a task queued to one of them is dropped)."""
    try:
        _wait_running(keys, pending, slots, durations, describe, noun, note)
    except KeyboardInterrupt:
        print(f"interrupted again: stopping the running {noun}s", file=sys.stderr, flush=True)
    for process in list(processes.values()):
        if process.is_alive():
            process.kill()


def _wait_running(keys: dict, pending, slots, durations: list[float], describe, noun: str, note: str) -> None:
    running = _running(slots)
    if not running:
        return
    now = time.time()
    typical = sorted(durations)[len(durations) // 2] if durations else None
    parts = []
    for _pid, key, start in sorted(running, key=lambda r: r[1]):
        elapsed = now - start
        if typical is None:
            parts.append(f"{describe(key)}, running for {elapsed:.0f} s")
        else:
            parts.append(f"{describe(key)}, about {max(typical - elapsed, 0.0):.0f} s left")
    longest = f" (the {noun}s so far took {typical:.0f} s each, median)" if typical is not None else ""
    plural = "s" if len(running) > 1 else ""
    print(
        f"interrupted: waiting for the {len(running)} running {noun}{plural} to finish{longest}: "
        f"{'; '.join(parts)}. Ctrl-C again stops them now.{' ' + note if note else ''}",
        file=sys.stderr,
        flush=True,
    )
    started = {key for _, key, _ in running}
    wait([f for f in pending if keys[f] in started])


def run_tasks(
    workers: int,
    task: Callable,
    jobs: Iterable[tuple[int, tuple]],
    finished: Callable[[object], None],
    describe: Callable[[int], str],
    warm_up: Callable[[], None] | None = None,
    noun: str = "task",
    note: str = "",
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
    run_in_pool(workers, task, jobs, finished, describe, noun, note)
