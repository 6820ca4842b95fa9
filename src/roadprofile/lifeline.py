"""The first module a fork server of `roadprofile.workers` imports: it makes the fork server
die with the process that started it, even while it is still importing its other modules.

`roadprofile.workers.start_early` starts the fork server with its own process id in
`PARENT_VARIABLE`; imported in that process's child, this module asks the kernel to kill it
when its parent dies (`roadprofile.workers.die_with_parent`; the fork server alone would
notice only once its imports are done). Imported anywhere else, it does nothing. No thread
is started: the fork server forks the workers, and a fork must not copy a running thread.
"""

from __future__ import annotations

import os

__all__ = ["PARENT_VARIABLE"]

#: The environment variable that carries the starting process's id to its fork server.
PARENT_VARIABLE = "ROADPROFILE_WORKERS_PARENT"


def _bind() -> None:
    parent = os.environ.pop(PARENT_VARIABLE, None)
    if parent is None or parent != str(os.getppid()):
        return
    from roadprofile.workers import die_with_parent

    die_with_parent()
    if str(os.getppid()) != parent:  # the parent died before the signal was asked for
        os._exit(1)


_bind()
