"""The report's figures drawn by worker processes, beside the command's analysis.

Beyond its analysis, a report's cost is matplotlib: its import, and the drawing of each
figure (issue 19). For a command line that writes a report, the ``roadprofile`` command
calls `start` (`start_for`, from `roadprofile.command`) before it even imports the command
line: that starts a fork server (`roadprofile.workers`) which imports what a figure needs
(`FIGURE_MODULES`) on the other core, while this process analyses. The report then builds
its page inside `drawing()`: each figure function marked `deferred` hands its figure to a
pool of workers forked from that server (started in the background by `start`, warm when
the analysis ends) and returns an empty dict at once; on leaving the block the dicts are
filled in with the figures the workers drew, in parallel. The page is the same, byte for
byte: the same functions draw the figures, from a pickled copy of their arguments.

Without `start` (the library's own `roadprofile.app.report.write`, the command run in
another program's process, as the tests do), or with ``ROADPROFILE_FIGURE_WORKERS=0``,
each figure is drawn where it is asked for. Only the command's own process starts the
workers: a fork server is one per process, and another program (a survey in the same
process) may want its own. If the workers cannot be had (no fork server on the platform, a
worker killed, an argument that cannot be pickled), the figures not yet drawn are drawn in
this process: the report is written all the same.
"""

from __future__ import annotations

import atexit
import contextlib
import contextvars
import functools
import importlib
import os
import pickle
import threading
import types
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from roadprofile import workers

__all__ = [
    "FIGURE_MODULES",
    "WORKERS_VARIABLE",
    "deferred",
    "drawing",
    "start",
    "start_for",
    "wanted",
]

#: The environment variable that sets the number of figure workers (0: draw in-process).
WORKERS_VARIABLE = "ROADPROFILE_FIGURE_WORKERS"
_DEFAULT_WORKERS = 2
_MAX_WORKERS = 16

#: What a figure worker imports, by its fork server, while the command analyses: matplotlib
#: on the Agg canvas (without what a figure never uses: `roadprofile.app.report.
#: lean_matplotlib`), the figure functions and their PNG encoding, and every module of what
#: their arguments (the analysis, pickled) are made of: else each worker imports them when
#: it unpickles its first figure's (80 ms, after the analysis, on both workers). None of it
#: imports scipy (0.6-1 s more).
FIGURE_MODULES = (
    "numpy",
    "pandas",
    "roadprofile.app.report.lean_matplotlib",  # before anything else of matplotlib
    "matplotlib.figure",
    "matplotlib.backends.backend_agg",
    "roadprofile.plot",
    "vehicle.plot",
    "vehicle.sweep",
    "roadprofile.app.analysis",
    # the classes of the analysis's parts: its fits, spectrum, statistics and smoothness
    "roadprofile.iso8608",
    "roadprofile.stats",
    "roadprofile.app.smoothness",
    "roadprofile.smoothness.profilograph",
    "roadprofile.smoothness.straightedge",
    "roadprofile.app.report.figures",
    "roadprofile.app.report.minor_ticks",
    "roadprofile.app.report.png",
    "roadprofile.app.report.tick_layout",
    "roadprofile.app.report.warmup",  # last: one figure drawn, its caches kept for all
)

# the figures asked for inside `drawing()`: (dict to fill, future or None, job), and their
# arguments pickled (`_Pickled`) by id
_JOBS: contextvars.ContextVar[tuple[list, dict] | None] = contextvars.ContextVar(
    "figure_jobs", default=None
)
_POOL: dict = {}  # "pool": the workers' executor, "ready": set once it is (or failed)


def wanted() -> int:
    """The number of figure workers ``ROADPROFILE_FIGURE_WORKERS`` asks for (default 2)."""
    count = _asked()
    if count is None:
        from roadprofile.profile import ProfileError  # numpy: not before the fork server

        text = os.environ.get(WORKERS_VARIABLE, "").strip()
        raise ProfileError(
            f"{WORKERS_VARIABLE}={text!r}: expected a whole number of figure workers from 0 "
            f"(draw in the command's process) to {_MAX_WORKERS}"
        )
    return count


def _asked() -> int | None:
    """`wanted`, or None where ``ROADPROFILE_FIGURE_WORKERS`` is no such number."""
    text = os.environ.get(WORKERS_VARIABLE, "").strip()
    if not text:
        return _DEFAULT_WORKERS
    try:
        count = int(text)
    except ValueError:
        return None
    return count if 0 <= count <= _MAX_WORKERS else None


def start() -> None:
    """Start the figure workers: their fork server at once (it imports `FIGURE_MODULES`
    on the other core while this process does its own work), and, in a thread of this
    process, their pool, whose workers start as soon as the fork server has imported them.
    Nothing with ``ROADPROFILE_FIGURE_WORKERS=0``, or if started already."""
    count = wanted()
    if count == 0 or _POOL:
        return
    workers.start_early(FIGURE_MODULES)
    _POOL["ready"] = threading.Event()
    atexit.register(_stop)  # if the command ends before its report (an error)
    threading.Thread(
        target=_start_pool, args=(count,), name="roadprofile-figure-workers", daemon=True
    ).start()


def start_for(argv: Sequence[str]) -> None:
    """`start` for a command line that writes a report (``report ...``, ``analyze ...
    --report FILE``), called by the ``roadprofile`` command before the command line is
    imported and parsed (`roadprofile.command`), so that the fork server's imports start at
    once (this module imports nothing heavy, not even numpy: the fork server starts about
    0.2 s sooner than after it); a bad ``ROADPROFILE_FIGURE_WORKERS`` is left to the
    command to tell. Nothing for ``--help``, or any other command."""
    argv = list(argv)
    command, options = argv[:1], argv[1:]
    if any(a in ("-h", "--help") for a in options):
        return
    report_option = any(a == "--report" or a.startswith("--report=") for a in options)
    if command == ["report"] or (command == ["analyze"] and report_option):
        if _asked() is not None:  # else the command tells
            start()


def _start_pool(count: int) -> None:
    """Make the pool and have each worker started (a fork server forks a worker once its
    imports are done: this thread waits for that, not the command's)."""
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing.reduction import ForkingPickler

    ForkingPickler.register(types.MappingProxyType, _reduce_mapping_proxy)
    try:
        pool = ProcessPoolExecutor(
            max_workers=count,
            mp_context=workers.context(FIGURE_MODULES),
            initializer=workers.watch_parent,
            initargs=(os.getpid(),),
        )
        # one task per worker, asked for at once: the pool starts a worker for each (it
        # starts one only when none is idle), and each its wait for the fork server here
        for started in [pool.submit(os.getpid) for _ in range(count)]:
            started.result()
        _POOL["pool"] = pool
    except Exception:  # noqa: BLE001 - no workers: the figures are drawn in this process
        pass
    finally:
        _POOL["ready"].set()


def _pool():
    """The figure workers' pool, once started; None without one."""
    ready = _POOL.get("ready")
    if ready is None:
        return None
    ready.wait()
    return _POOL.get("pool")


def _stop() -> None:
    """Let the workers go (they exit), once the report has its figures: a next report of
    this process starts its own (`start`). Not waited for: they exit while the page is
    written (the interpreter's exit waits for the pool's thread, as ever)."""
    pool = _pool()
    _POOL.clear()
    atexit.unregister(_stop)
    if pool is not None:
        pool.shutdown(wait=False, cancel_futures=True)


def deferred(function: Callable[..., dict]) -> Callable[..., dict]:
    """Mark a figure function (arguments -> the figure's dict) as one `drawing` may hand
    to the figure workers: inside the block, a call returns an empty dict, filled in when
    the block ends. The workers take the figures in the order they are asked for: a report
    asks for its costliest first, so that the workers end together."""

    @functools.wraps(function)
    def figure(*args: Any, **kwargs: Any) -> dict:
        block = _JOBS.get()
        if block is None:
            return function(*args, **kwargs)
        jobs, pickled = block
        job = (function.__module__, function.__name__, args, kwargs)
        drawn: dict = {}
        jobs.append((drawn, _submitted(job, pickled), job))
        return drawn

    return figure


def _submitted(job: tuple, pickled: dict):
    """The future of `job` drawn by a worker; None if it cannot be handed to one. Its
    arguments are sent pickled, each once for all the jobs of `pickled` that take it."""
    pool = _pool()
    if pool is None:
        return None
    module, name, args, kwargs = job
    try:
        sent = tuple(_pickled_once(value, pickled) for value in args)
        return pool.submit(_draw_pickled, module, name, sent, kwargs)
    except Exception:  # noqa: BLE001 - a broken pool, an argument not pickled: drawn here
        return None


class _Pickled:
    """An argument of the figures, pickled once for every figure that takes it (the
    analysis, 0.1 MB: 6 ms a time in this process), unpickled by each worker that draws one.
    """

    __slots__ = ("data",)

    def __init__(self, data: bytes) -> None:
        self.data = data

    def __reduce__(self):
        return _Pickled, (self.data,)

    def value(self) -> Any:
        return pickle.loads(self.data)


def _pickled_once(value: Any, pickled: dict) -> _Pickled:
    """`value` pickled, or as pickled before (`pickled`: id -> (value, its `_Pickled`))."""
    from multiprocessing.reduction import ForkingPickler

    found = pickled.get(id(value))
    if found is None:  # the value kept with it: its id is not another's while the block is
        found = pickled[id(value)] = (value, _Pickled(bytes(ForkingPickler.dumps(value))))
    return found[1]


@contextlib.contextmanager
def drawing() -> Iterator[None]:
    """The block in which a report asks for its figures: each handed to the figure workers
    when `start` started them, and all drawn when the block ends; else each drawn where it
    is asked for."""
    if not _POOL:
        yield
        return
    jobs: list = []
    token = _JOBS.set((jobs, {}))
    try:
        yield
        for drawn, future, job in jobs:
            drawn.update(_result(future, job))
    finally:
        _JOBS.reset(token)
        _stop()  # on an error too: the figures not drawn yet are cancelled


def _result(future, job: tuple) -> dict:
    """The figure a worker drew; drawn here if it could not (the same function: an error
    of the figure itself is raised here, as without workers)."""
    if future is not None:
        try:
            return future.result()
        except Exception:  # noqa: BLE001 - e.g. a worker killed: drawn below
            pass
    return _draw(*job)


def _draw_pickled(module: str, name: str, args: tuple[_Pickled, ...], kwargs: dict) -> dict:
    """`_draw`, in a worker, of arguments pickled (`_Pickled`)."""
    return _draw(module, name, tuple(value.value() for value in args), kwargs)


def _draw(module: str, name: str, args: tuple, kwargs: dict) -> dict:
    """The figure of ``module.name(*args, **kwargs)``, drawn here (in a worker: at once)."""
    function = getattr(importlib.import_module(module), name)
    return function.__wrapped__(*args, **kwargs)


def _mapping_proxy(mapping: dict) -> types.MappingProxyType:
    return types.MappingProxyType(mapping)


def _reduce_mapping_proxy(proxy: types.MappingProxyType):
    """A read-only mapping of the analysis, pickled as the dict it shows."""
    return _mapping_proxy, (dict(proxy),)
