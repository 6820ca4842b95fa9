"""Starting the survey's workers early: what they import, and their fork server started
before the command's own imports (`roadprofile.workers`).

This module imports nothing heavy: ``roadprofile survey ...`` starts the fork server with it
before the command line is parsed, so that the workers' imports run on the other core
beside the command's.
"""

from __future__ import annotations

from collections.abc import Sequence

from roadprofile import workers

__all__ = [
    "COMMAND_WORKER_MODULES",
    "WORKER_MODULES",
    "start_command_workers",
    "start_workers_early",
    "start_workers_for",
    "worker_context",
]

#: What a worker imports to survey a file, imported once by the fork server, so that every
#: worker starts warm (its first file costs what its others do). The fork server imports
#: `roadprofile.lifeline` first: it dies with the survey's process. Not `scipy.signal` nor
#: `scipy.stats`: a survey needs neither (`roadprofile.recursion`, `roadprofile.tapers`),
#: and they were most of the workers' start (tests/survey/test_pool.py). scipy is imported
#: without the numpy submodules it would import unused (`roadprofile.lean_scipy`).
WORKER_MODULES = (
    "numpy",
    "pandas",
    "roadprofile.lean_scipy",
    "scipy.linalg",
    "scipy.special",
    "roadprofile",
    "roadprofile.gaps",
    "roadprofile.io.erd",
    "roadprofile.io.fastparse",
    "roadprofile.iso8608",
    "roadprofile.recursion",
    "roadprofile.segments",
    "roadprofile.smoothness.iri",
    "roadprofile.smoothness.quartercar",
    "roadprofile.smoothness.ridenumber",
    "roadprofile.spectrum",
    "roadprofile.survey.work",
    "roadprofile.tapers",
)


#: What the fork server the ``roadprofile`` command starts for its survey imports:
#: `WORKER_MODULES`, pandas without pyarrow (`roadprofile.lean_pandas`: 0.06-0.12 s of the
#: start before the first file), for its workers only parse numbers and send back rows.
#: Not for the pool of a script's `rp.survey`: multiprocessing has one fork server a
#: process, and a script's own later pools on it keep pandas as the script has it.
COMMAND_WORKER_MODULES = tuple(
    "roadprofile.lean_pandas" if name == "pandas" else name for name in WORKER_MODULES
)


def worker_context():
    """The multiprocessing context of the survey's workers: forked by a fork server
    preloading `WORKER_MODULES` (safe whatever threads the survey's process runs, as plain
    'fork' of a threaded parent is not); the platform's default where there is no fork
    server (Windows). A fork server already running keeps what it preloaded."""
    return workers.context(WORKER_MODULES)


def start_workers_early() -> None:
    """Start the fork server now, so that its imports run while this process does its own.

    The pool's first worker would start it; started at the command's start, the library
    is imported there beside the command's imports, on another core, and the fork server
    dies with this process even while it imports (`roadprofile.workers.start_early`).
    """
    workers.start_early(WORKER_MODULES)


def start_command_workers() -> None:
    """`start_workers_early` for the ``roadprofile`` command's own survey: its fork server
    preloads `COMMAND_WORKER_MODULES` (nothing if one runs already)."""
    workers.start_early(COMMAND_WORKER_MODULES)


def start_workers_for(argv: Sequence[str]) -> None:
    """`start_workers_early` for a command line ``survey ...`` that will survey on a pool.

    Called by the ``roadprofile`` command (`roadprofile.command`) before the command line
    is imported and parsed (a few tenths of a second), so that the workers' imports start
    at once. Not for ``--workers 1`` (this process surveys), ``--scheduler`` (a cluster's
    workers do) or ``--help``; an option this reading gets wrong costs a fork server that
    is not used (it ends with this process) or the start it would have had anyway, in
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
    start_command_workers()
