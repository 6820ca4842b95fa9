"""The survey's own process pool: workers that start warm (forked from a fork server that
imported the library once), exit when the survey's process dies, and the files whose worker
died tried again once, each on a worker of its own.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from roadprofile.survey.startup import (
    WORKER_MODULES,
    start_workers_early,
    start_workers_for,
    worker_context,
)
from roadprofile.survey.table import Block, blocks
from roadprofile.survey.work import error_row, survey_files
from roadprofile.workers import PARENT_POLL_S, START_METHOD, die_with_parent, watch_parent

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

#: The error of a file whose worker died on the file's first try and on its retry.
WORKER_DIED = "the worker died reading this file, on its first try and on its retry"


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
                    (rows,) = blocks(future.result())
                except BrokenProcessPool:
                    pool.shutdown(wait=True)
                    rows = Block.of([error_row(*tasks[i], WORKER_DIED)])
                else:
                    idle.append(pool)
                yield i, rows
        done = True
    finally:
        for future in running:
            future.cancel()
        for pool in idle + [pool for _, pool in running.values()]:
            pool.shutdown(wait=done, cancel_futures=True)
