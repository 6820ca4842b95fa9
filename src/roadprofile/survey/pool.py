"""The survey's own process pool: workers that start warm (forked from a fork server that
imported the library once), exit when the survey's process dies, and the files whose worker
died tried again once, each on a worker of its own.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
import time
from collections import deque
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from roadprofile.survey.table import unpack
from roadprofile.survey.work import error_row, survey_files

__all__ = [
    "PARENT_POLL_S",
    "START_METHOD",
    "WORKER_DIED",
    "WORKER_MODULES",
    "die_with_parent",
    "new_pool",
    "retried",
    "start_workers_early",
    "start_workers_for",
    "watch_parent",
    "worker_context",
]

#: How often [s] a worker's watchdog looks whether the survey's process is still alive.
PARENT_POLL_S = 0.5

#: The error of a file whose worker died on the file's first try and on its retry.
WORKER_DIED = "the worker died reading this file, on its first try and on its retry"

#: How the workers start where the platform has it: forked by a fork server, a process
#: started once, single-threaded, that imported `WORKER_MODULES` (safe whatever threads the
#: survey's process runs, as plain 'fork' of a threaded parent is not).
START_METHOD = "forkserver"

#: What a worker imports to survey a file, imported once by the fork server, so that every
#: worker starts warm (its first file costs what its others do).
WORKER_MODULES = (
    "roadprofile.survey.lifeline",  # first: the fork server dies with the survey's process
    "numpy",
    "pandas",
    "scipy.signal",
    "roadprofile",
    "roadprofile.gaps",
    "roadprofile.io.erd",
    "roadprofile.io.fastparse",
    "roadprofile.iso8608",
    "roadprofile.segments",
    "roadprofile.smoothness.iri",
    "roadprofile.smoothness.quartercar",
    "roadprofile.smoothness.ridenumber",
    "roadprofile.spectrum",
    "roadprofile.survey.work",
)

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def worker_context():
    """The multiprocessing context of the survey's workers: `START_METHOD`, its fork server
    preloading `WORKER_MODULES`; the platform's default where there is no fork server
    (Windows). A fork server already running keeps what it preloaded."""
    if START_METHOD not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context()
    context = multiprocessing.get_context(START_METHOD)
    context.set_forkserver_preload(list(WORKER_MODULES))
    return context


def start_workers_early() -> None:
    """Start the fork server now, so that its imports run while this process does its own.

    The pool's first worker would start it; started at the command's start, the library
    is imported there beside the command's imports, on another core. Started from the
    main thread, the fork server is told this process's id (`roadprofile.survey.lifeline`),
    so that it dies with it even while it imports; else it ends once its imports are done.
    """
    if worker_context().get_start_method() != "forkserver":
        return
    from multiprocessing import forkserver

    from roadprofile.survey.lifeline import PARENT_VARIABLE

    if threading.current_thread() is threading.main_thread():
        # the kernel's signal comes when the starting thread ends: only the main thread's
        # end is the process's
        os.environ[PARENT_VARIABLE] = str(os.getpid())
    try:
        forkserver.ensure_running()
    finally:
        os.environ.pop(PARENT_VARIABLE, None)


def start_workers_for(argv: Sequence[str]) -> None:
    """`start_workers_early` for a command line ``survey ...`` that will survey on a pool.

    Called by ``python -m roadprofile`` before the command line is imported and parsed
    (a few tenths of a second), so that the workers' imports start at once. Not for
    ``--workers 1`` (this process surveys), ``--scheduler`` (a cluster's workers do) or
    ``--help``; an option this reading gets wrong costs a fork server that is not used
    (it ends with this process) or the start it would have had anyway, in
    ``roadprofile.app.cli.survey.run``, which decides.
    """
    argv = list(argv)
    if argv[:1] != ["survey"] or any(a in ("-h", "--help") for a in argv):
        return
    for i, arg in enumerate(argv):
        if arg.startswith("--scheduler"):
            return
        if arg == "--workers" and argv[i + 1 : i + 2] == ["1"] or arg == "--workers=1":
            return
    start_workers_early()


def new_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of `workers` processes, warm (`worker_context`), that exit when this process
    dies (`watch_parent`)."""
    start_workers_early()  # if not yet running: started here, told who its parent is
    return ProcessPoolExecutor(
        max_workers=workers,
        mp_context=worker_context(),
        initializer=watch_parent,
        initargs=(os.getpid(),),
    )


def watch_parent(main_pid: int) -> None:
    """Make this worker exit when the survey's process `main_pid` dies (a pool initializer).

    On Linux the kernel sends SIGKILL when the worker's parent exits (``PR_SET_PDEATHSIG``);
    everywhere, a daemon thread looks every `PARENT_POLL_S` whether the parent changed (an
    orphan is adopted by init or a subreaper) or `main_pid` is gone, and ends the worker
    with ``os._exit``. Under 'forkserver' the parent is the fork server, which exits when
    the survey's process does; under 'fork' and 'spawn' it is `main_pid` itself.
    """
    parent = os.getppid()
    die_with_parent()
    if _orphaned(parent, main_pid):  # the parent died before the signal was asked for
        os._exit(1)
    threading.Thread(
        target=_watch, args=(parent, main_pid), name="roadprofile-watchdog", daemon=True
    ).start()


def die_with_parent() -> None:
    """Ask the kernel to SIGKILL this process when its parent exits (Linux's
    ``PR_SET_PDEATHSIG``); elsewhere, or without prctl, nothing."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes
        import signal

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):  # no prctl: the watchdog alone
        pass


def _watch(parent: int, main_pid: int) -> None:
    while not _orphaned(parent, main_pid):
        time.sleep(PARENT_POLL_S)
    os._exit(1)


def _orphaned(parent: int, main_pid: int) -> bool:
    if os.getppid() != parent:
        return True
    if parent == main_pid:
        return False
    try:
        os.kill(main_pid, 0)
    except ProcessLookupError:
        return True
    except OSError:  # alive, another user's: not ours to signal
        return False
    return False


def retried(todo: Sequence[int], tasks: Sequence[tuple], workers: int) -> Iterator[tuple]:
    """(index, rows) of the tasks `todo` whose worker died, each tried once more.

    Each file goes alone to a pool of one process of its own (at most `workers` at a
    time), so a file that kills its worker again takes no other file with it: that file
    gets one error row, `WORKER_DIED`, and its pool is replaced.
    """
    queue = deque(todo)
    idle: list[ProcessPoolExecutor] = []
    running: dict = {}  # future: (index, its pool)
    done = False
    try:
        while queue or running:
            while queue and len(running) < workers:
                i = queue.popleft()
                pool = idle.pop() if idle else new_pool(1)
                running[pool.submit(survey_files, [tasks[i]])] = (i, pool)
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                i, pool = running.pop(future)
                try:
                    (rows,) = unpack(future.result())
                except BrokenProcessPool:
                    pool.shutdown(wait=True)
                    rows = [error_row(*tasks[i], WORKER_DIED)]
                else:
                    idle.append(pool)
                yield i, rows
        done = True
    finally:
        for future in running:
            future.cancel()
        for pool in idle + [pool for _, pool in running.values()]:
            pool.shutdown(wait=done, cancel_futures=True)
