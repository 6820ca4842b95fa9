"""Where the survey's files are surveyed: in this process, a `concurrent.futures` pool
(processes by default) or a dask.distributed cluster (`roadprofile.survey.cluster`), in
batches of a few files per task.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from concurrent.futures import Executor, as_completed
from concurrent.futures.process import BrokenProcessPool

import numpy as np

from roadprofile.profile import ProfileError
from roadprofile.survey.cluster import (  # re-exported: their home was here
    DASK_WORKER_CONFIG,
    SCHEDULER_TIMEOUT_S,
    ClusterExecutor,
    connect,
    is_client,
    resubmitted,
    worker_died,
)
from roadprofile.survey.pool import new_pool, retried
from roadprofile.survey.table import Block, blocks
from roadprofile.survey.work import survey_file, survey_files

__all__ = [
    "BATCHES_PER_SURVEY",
    "BATCH_FILES",
    "DASK_WORKER_CONFIG",
    "SCHEDULER_TIMEOUT_S",
    "Completed",
    "check_workers",
    "connect",
]

#: Most files in one task sent to a worker, and the fewest tasks a survey is cut into.
BATCH_FILES = 8
BATCHES_PER_SURVEY = 32


class Completed:
    """(index, rows) of the tasks `todo`, as they complete, the rows of a file as a
    `roadprofile.survey.table.Block`; its length is their number.

    `tasks` are the ``(path, options)`` of `survey_file`; `executor` a
    `concurrent.futures.Executor`, a `distributed.Client` or None (a process pool of
    `workers` processes; with `workers` 1, this process, without a pool).

    The files of the tasks whose process pool broke (a worker was killed, or ran out of
    memory) are tried once more, each on a new pool of its own (`roadprofile.survey.pool`);
    on a dask cluster, the files of a task that killed its workers (dask's
    ``KilledWorker``) are tried once more, each alone on the cluster
    (`roadprofile.survey.cluster.resubmitted`). A file whose worker dies again gets an
    error row, and the survey goes on.
    """

    def __init__(self, todo, tasks, executor, workers):
        self.todo, self.tasks, self.executor, self.workers = todo, tasks, executor, workers

    def __len__(self) -> int:
        return len(self.todo)

    def __iter__(self) -> Iterator[tuple[int, Block]]:
        if not self.todo:
            return
        executor, owned = self.executor, None
        if executor is None and self.workers == 1:
            for i in self.todo:
                yield i, Block.of(survey_file(*self.tasks[i]))
            return
        count = min(self.workers or os.cpu_count() or 1, len(self.todo))
        if executor is None:
            executor = owned = new_pool(count)
        elif is_client(executor):  # a distributed.Client: lost workers fail in bounded time
            executor = ClusterExecutor(executor)
        if not isinstance(executor, Executor) and not hasattr(executor, "submit"):
            raise ProfileError(
                f"executor: expected a concurrent.futures.Executor or a distributed.Client, "
                f"got {type(executor).__name__}",
                parameter="executor",
            )
        # a few files per task: one round trip to a worker for several files keeps the
        # scheduling and transfer cost (a dask cluster's above all) small beside the work
        size = max(1, min(BATCH_FILES, len(self.todo) // BATCHES_PER_SURVEY))
        batches = [self.todo[k : k + size] for k in range(0, len(self.todo), size)]
        futures, broken, killed = {}, [], []  # the files of the tasks whose pool broke, or
        # whose dask workers were killed
        done = False
        try:
            for k, batch in enumerate(batches):
                try:
                    future = executor.submit(survey_files, [self.tasks[i] for i in batch])
                except BrokenProcessPool:
                    broken.extend(i for rest in batches[k:] for i in rest)
                    break
                futures[future] = batch
            # the table's pandas (`frame_blocks`), imported while the workers survey the
            # files just handed them: not before they start, nor after the last file
            import pandas  # noqa: F401

            for future in as_completed(futures):
                try:
                    packed = future.result()
                except BrokenProcessPool:
                    broken.extend(futures[future])
                    continue
                except Exception as exc:
                    if not worker_died(exc):
                        raise
                    killed.extend(futures[future])
                    continue
                yield from zip(futures[future], blocks(packed), strict=True)
            if broken:
                if owned is not None:
                    owned.shutdown(wait=True)  # broken: its workers are gone or going
                yield from retried(sorted(broken), self.tasks, min(count, len(broken)))
            if killed:
                yield from resubmitted(executor, sorted(killed), self.tasks)
            done = True
        finally:
            for future in futures:
                future.cancel()
            if owned is not None:
                owned.shutdown(wait=done, cancel_futures=True)


def check_workers(workers) -> int | None:
    """`workers` as a whole number of processes of at least 1, or None."""
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ProfileError(
            f"workers: expected a whole number of processes of at least 1, got {workers!r}",
            parameter="workers",
        )
    return int(workers)
