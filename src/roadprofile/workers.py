"""Worker processes that start warm and die with the process that started them.

A fork server is a process started once, single-threaded, that imports a list of modules
and then forks a worker on each request: every worker starts with those modules imported,
and the start is safe whatever threads the starting process runs (a plain fork of a
threaded process is not). `start_early` starts it at a command's start, so that its imports
run on another core while the command does its own work; `context` is the
`multiprocessing` context of a pool of its workers, `watch_parent` their initializer.

This module imports nothing heavy: it is imported before the fork server is started.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
import time
from collections.abc import Sequence

from roadprofile.lifeline import PARENT_VARIABLE

__all__ = [
    "ONE_BLAS_THREAD",
    "PARENT_POLL_S",
    "START_METHOD",
    "context",
    "die_with_parent",
    "start_early",
    "watch_parent",
]

#: How the workers start where the platform has it (not on Windows): forked by a fork
#: server.
START_METHOD = "forkserver"

#: The environment a fork server starts with, where this process's has none of these: one
#: thread for the BLAS numpy and scipy call (OpenBLAS, or MKL and OpenMP builds). The pool's
#: processes are the parallelism, one per core; BLAS threads beside them contend for the
#: same cores, and for the small products of a survey's file they cost more to wake than
#: they save (the ISO 8608 fit's spectral windows, a 65 x 2 by 2 x 6,145 complex product:
#: 12 ms with OpenBLAS's two threads, 1-2 ms with one, on a 2-core machine).
ONE_BLAS_THREAD = {"OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}

#: How often [s] a worker's watchdog looks whether the process that started it is alive.
PARENT_POLL_S = 0.5

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def context(modules: Sequence[str]):
    """The `multiprocessing` context of workers forked by a fork server that preloads
    `modules` (with `roadprofile.lifeline` first, so that it dies with this process); the
    platform's default where there is no fork server. A fork server already running keeps
    what it preloaded."""
    if START_METHOD not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context()
    found = multiprocessing.get_context(START_METHOD)
    found.set_forkserver_preload(["roadprofile.lifeline", *modules])
    return found


def start_early(modules: Sequence[str]) -> None:
    """Start the fork server of `context(modules)` now, so that its imports run while this
    process does its own; nothing if it runs already or the platform has none.

    Started from the main thread, the fork server is told this process's id
    (`roadprofile.lifeline`), so that it dies with it even while it imports. It and its
    workers run one BLAS thread each (`ONE_BLAS_THREAD`) unless this process's environment
    says otherwise; this process's own is left as it was.
    """
    if context(modules).get_start_method() != START_METHOD:
        return
    from multiprocessing import forkserver

    added = {key: value for key, value in ONE_BLAS_THREAD.items() if key not in os.environ}
    if threading.current_thread() is threading.main_thread():
        # the kernel's signal comes when the starting thread ends: only the main thread's
        # end is the process's
        added[PARENT_VARIABLE] = str(os.getpid())
    os.environ.update(added)  # the fork server's environment: it is spawned with this one
    try:
        forkserver.ensure_running()
    finally:
        for key in added:
            os.environ.pop(key, None)


def watch_parent(main_pid: int) -> None:
    """Make this worker exit when the process `main_pid` that started it dies (a pool's
    initializer).

    On Linux the kernel sends SIGKILL when the worker's parent exits (``PR_SET_PDEATHSIG``);
    everywhere, a daemon thread looks every `PARENT_POLL_S` whether the parent changed (an
    orphan is adopted by init or a subreaper) or `main_pid` is gone, and ends the worker
    with ``os._exit``. Under 'forkserver' the parent is the fork server, which exits when
    `main_pid` does; under 'fork' and 'spawn' it is `main_pid` itself.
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
