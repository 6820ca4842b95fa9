"""A survey on a dask.distributed cluster: the connection to its scheduler (a bounded
handshake, the address schemes taken) and an executor that fails, within a bounded time,
when the cluster loses every worker or the scheduler, instead of waiting forever.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
import socket
import struct
import threading
import time
from urllib.parse import urlsplit

from roadprofile.profile import ProfileError
from roadprofile.survey.pool import WORKER_DIED
from roadprofile.survey.table import Block, blocks
from roadprofile.survey.work import error_row, survey_files

__all__ = [
    "DASK_WORKER_CONFIG",
    "DEFAULT_PORT",
    "SCHEDULER_TIMEOUT_S",
    "SCHEMES",
    "WORKER_TIMEOUT_ENV",
    "WORKER_TIMEOUT_S",
    "ClusterError",
    "ClusterExecutor",
    "close",
    "connect",
    "is_client",
    "resubmitted",
    "scheduler_endpoint",
    "worker_died",
    "worker_timeout",
]

#: Longest wait [s] for a scheduler's handshake: a listener that accepts and never
#: answers, or a server that does not speak dask (HTTP), is an error within this time.
SCHEDULER_TIMEOUT_S = 5.0
#: Longest time [s] a survey waits while its cluster has no worker (all lost) before it
#: fails; `WORKER_TIMEOUT_ENV` sets another.
WORKER_TIMEOUT_S = 30.0
WORKER_TIMEOUT_ENV = "ROADPROFILE_WORKER_TIMEOUT_S"
#: The address schemes `connect` takes (``host:port`` alone is tcp, as for dask).
SCHEMES = ("tcp",)
DEFAULT_PORT = 8786  # dask's scheduler port

#: The first 8 bytes of a dask message are its length (a uint64); a scheduler's
#: handshake is a few hundred bytes, so a longer one is not a dask peer ("HTTP/1.1" is
#: 3.5e18 bytes read so).
_HANDSHAKE = struct.Struct("Q")
_HANDSHAKE_MAX_BYTES = 1 << 20
_POLL_S = 1.0  # how often the executor looks at the cluster while files are under way
_CLIENT_LOGGERS = ("distributed", "distributed.client", "distributed.utils")

#: dask settings for the workers of a survey cluster (``dask.config.set(DASK_WORKER_CONFIG)``
#: before the cluster starts, or the same keys in the workers' YAML or ``DASK_*``
#: environment). Each is a documented dask setting; on a 2-core machine they cut the extra
#: CPU a dask worker spends beside the files (benchmarks/bench_survey.py):
#:
#: - the statistical profiler samples the busy thread's stack every 10 ms (it feeds the
#:   dashboard's profile page only);
#: - the event loop's watchdog wakes every 20 ms (it only warns of a blocked loop);
#: - ``MALLOC_TRIM_THRESHOLD_=65536`` (dask's default for the worker processes) gives every
#:   freed block above 64 kB back to the OS, so the next file's arrays fault their pages in
#:   again (4 times the page faults of a plain process); a survey's workers hold a few files
#:   at a time and need no trimming.
DASK_WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "500ms",
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
}


class ClusterError(ProfileError):
    """The cluster was lost during a survey: every worker, or the scheduler. The files
    finished before are kept (`roadprofile.survey` with ``parts=``)."""


def _refuse(message: str) -> ProfileError:
    return ProfileError(f"scheduler: {message}", parameter="scheduler")


def scheduler_endpoint(address) -> tuple[str, int]:
    """(host, port) of a scheduler `address`: ``tcp://host:port``, or ``host:port``.

    Raises
    ------
    ProfileError
        If `address` is empty, not a string, of a scheme other than ``tcp://`` (``tls://``
        needs dask's security options, which a bare address cannot carry; ``ucx://``,
        ``inproc://``, ``ws://`` are not taken), or has no host or a bad port.
    """
    if not isinstance(address, str) or not address.strip():
        raise _refuse(
            f"expected a dask scheduler address such as tcp://host:{DEFAULT_PORT}, got {address!r}"
        )
    text = address.strip()
    scheme = text.split("://", 1)[0].lower() if "://" in text else "tcp"
    if scheme == "tls":
        raise _refuse(
            "tls:// needs dask security options (certificates), not supported; use "
            f"tcp://host:{DEFAULT_PORT}, or in Python rp.survey(..., "
            "executor=distributed.Client(address, security=...))"
        )
    if scheme not in SCHEMES:
        raise _refuse(
            f"{scheme}:// is not supported, got {address!r}; use tcp://host:{DEFAULT_PORT}"
        )
    parts = urlsplit(text if "://" in text else f"tcp://{text}")
    try:
        port = parts.port if parts.port is not None else DEFAULT_PORT
    except ValueError:
        port = None
    if not parts.hostname or port is None or parts.path not in ("", "/"):
        raise _refuse(f"expected tcp://host:port, got {address!r}")
    return parts.hostname, port


def _handshake(address: str, host: str, port: int, timeout: float) -> None:
    """Check that a dask peer listens at (host, port): it sends its handshake first, a
    message of a few hundred bytes, within `timeout` [s]. Nothing is sent to it."""
    unreachable = f"cannot reach the dask scheduler at {address} within {timeout:g} s"
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except TimeoutError as exc:
        raise _refuse(f"{unreachable} (no answer); is `dask scheduler` running there?") from exc
    except OSError as exc:
        reason = (exc.strerror or str(exc)).lower()
        raise _refuse(f"{unreachable} ({reason}); is `dask scheduler` running there?") from exc
    head = b""
    with sock:
        deadline = time.monotonic() + timeout
        try:
            while len(head) < _HANDSHAKE.size:
                sock.settimeout(max(deadline - time.monotonic(), 1e-3))
                chunk = sock.recv(_HANDSHAKE.size - len(head))
                if not chunk:
                    break
                head += chunk
        except TimeoutError as exc:
            raise _refuse(
                f"{address} accepted the connection but sent no dask handshake within "
                f"{timeout:g} s: not a dask scheduler (an HTTP server or the dashboard "
                f"does not answer so)"
            ) from exc
        except OSError as exc:
            reason = (exc.strerror or str(exc)).lower()
            raise _refuse(f"{unreachable} ({reason})") from exc
    if len(head) < _HANDSHAKE.size:
        raise _refuse(f"{address} closed the connection before a dask handshake")
    (length,) = _HANDSHAKE.unpack(head)
    if not 0 < length <= _HANDSHAKE_MAX_BYTES:
        raise _refuse(f"{address} answered {head!r}, not a dask handshake: not a dask scheduler")


def connect(address: str, *, timeout: float = SCHEDULER_TIMEOUT_S):
    """A `distributed.Client` of the dask scheduler at `address` (``tcp://host:8786``).

    The scheduler must send dask's handshake within `timeout` [s] of the connection: a
    listener that accepts and never answers, or a server of another protocol (HTTP), is
    an error within that time, and so is a client that is not ready by then.

    Raises
    ------
    ProfileError
        If dask.distributed is not installed, `address` is not a ``tcp://`` address
        (`scheduler_endpoint`), or the scheduler cannot be reached, or does not answer as
        a dask scheduler, within `timeout` [s].
    """
    host, port = scheduler_endpoint(address)
    try:
        import dask
        from distributed import Client
    except ImportError as exc:
        raise _refuse(
            f"a dask cluster needs dask.distributed (pip install 'roadprofile-lab[dask]'): {exc}"
        ) from exc
    start = time.monotonic()
    _handshake(address, host, port, timeout)
    left = max(timeout - (time.monotonic() - start), 0.5)
    made: dict = {}
    abandoned = threading.Event()

    def create() -> None:
        try:
            with dask.config.set({"distributed.comm.timeouts.connect": f"{left:g}s"}):
                client = Client(address, timeout=f"{left:g}s")
        except BaseException as exc:  # told by the caller's thread, below
            made["error"] = exc
            return
        if abandoned.is_set():  # ready too late: nobody will close it
            client.close()
        made["client"] = client

    # the client's own timeout bounds its connection, not every step after it: a thread
    # with a deadline bounds them all
    worker = threading.Thread(target=create, name="roadprofile-connect", daemon=True)
    worker.start()
    worker.join(left + 1.0)
    if worker.is_alive():
        abandoned.set()
        raise _refuse(f"the dask scheduler at {address} did not answer within {timeout:g} s")
    if "error" in made:
        exc = made["error"]
        raise _refuse(
            f"cannot reach the dask scheduler at {address} within {timeout:g} s "
            f"({type(exc).__name__}: {exc}); is `dask scheduler` running there?"
        ) from exc
    return made["client"]


def close(client) -> None:
    """Close `client`; one cut off from its scheduler quietly (it logs its cancelled
    reconnection as an error with a traceback, beside the survey's own one line)."""
    import logging

    loggers = [logging.getLogger(name) for name in _CLIENT_LOGGERS]
    levels = [logger.level for logger in loggers]
    if client.status != "running":
        for logger in loggers:
            logger.setLevel(logging.CRITICAL + 1)
    try:
        client.close(timeout=SCHEDULER_TIMEOUT_S)
    except Exception:  # noqa: BLE001 - a lost cluster is told already; closing is best effort
        pass
    finally:
        for logger, level in zip(loggers, levels, strict=True):
            logger.setLevel(level)


def is_client(executor) -> bool:
    """Whether `executor` is a `distributed.Client` (by its `get_executor`)."""
    return not isinstance(executor, cf.Executor) and hasattr(executor, "get_executor")


def worker_died(exc: BaseException) -> bool:
    """Whether `exc` is dask's ``KilledWorker``: the scheduler saw the workers running a
    task die more often than its ``distributed.scheduler.allowed-failures`` (3)."""
    try:
        from distributed import KilledWorker
    except ImportError:  # no dask: no dask worker died
        return False
    return isinstance(exc, KilledWorker)


def resubmitted(executor, todo, tasks, *, tries: int = 2):
    """(index, rows) of the tasks `todo` whose dask workers died, each tried again, alone,
    on `executor` (a `ClusterExecutor`), up to `tries` times.

    One at a time: dask counts a worker's death against every task it was running or held
    queued, so a file beside the guilty one can be a ``KilledWorker`` too; alone on the
    cluster, a file whose workers die is the one that kills them. Twice: while the nannies
    restart the workers the guilty file killed, the scheduler may still count one more
    death against the next file. A file that kills its workers on every try gets one error
    row, `WORKER_DIED`, and the survey goes on.
    """
    for i in todo:
        for _ in range(tries):
            future = executor.submit(survey_files, [tasks[i]])
            try:
                (rows,) = blocks(future.result())
                break
            except Exception as exc:
                if not worker_died(exc):
                    raise
                rows = Block.of([error_row(*tasks[i], WORKER_DIED)])
            finally:
                future.cancel()
        yield i, rows


def worker_timeout(seconds: float | None = None) -> float:
    """The longest time [s] a survey waits with no dask worker: `seconds`, else the
    environment's `WORKER_TIMEOUT_ENV`, else `WORKER_TIMEOUT_S`."""
    if seconds is None:
        text = os.environ.get(WORKER_TIMEOUT_ENV, "").strip()
        try:
            seconds = float(text) if text else WORKER_TIMEOUT_S
        except ValueError:
            seconds = math.nan
        if not math.isfinite(seconds) or seconds <= 0:
            raise ProfileError(
                f"{WORKER_TIMEOUT_ENV}={text!r}: expected a positive number of seconds"
            )
    elif isinstance(seconds, bool) or not math.isfinite(seconds) or seconds <= 0:
        raise ProfileError(
            f"worker_timeout_s: expected a positive, finite number of seconds, got {seconds!r}",
            parameter="worker_timeout_s",
        )
    return float(seconds)


class ClusterExecutor(cf.Executor):
    """A `concurrent.futures.Executor` on a `distributed.Client` whose futures fail with a
    `ClusterError` when the cluster has had no worker for `worker_timeout_s` [s] (default
    `worker_timeout()`: 30 s, or the environment's `WORKER_TIMEOUT_ENV`), or when the
    client loses its scheduler, instead of waiting.

    A worker lost while others remain is dask's to handle: it runs the worker's tasks
    again elsewhere (or on the worker its nanny restarts).
    """

    def __init__(self, client, *, worker_timeout_s: float | None = None):
        self.client = client
        self.worker_timeout_s = worker_timeout(worker_timeout_s)
        scheduler = getattr(client, "scheduler", None)
        self.address = getattr(scheduler, "address", None) or "the cluster"
        # unique keys: a file tried again is run again, not given the failed task it repeats
        self._inner = client.get_executor(pure=False)
        self._pending: dict[cf.Future, cf.Future] = {}  # ours -> the client executor's
        self._lock = threading.RLock()
        self._watch: threading.Thread | None = None

    def submit(self, fn, /, *args, **kwargs) -> cf.Future:
        mine: cf.Future = cf.Future()
        theirs = self._inner.submit(fn, *args, **kwargs)

        def cancel_theirs(future: cf.Future) -> None:
            if future.cancelled():
                theirs.cancel()

        def transfer(future: cf.Future) -> None:
            if future.cancelled():  # the client cancels every future when it is cut off
                self._fail(mine, self._cancelled())
            elif future.exception() is not None:
                self._fail(mine, future.exception())
            else:
                with self._lock:
                    self._pending.pop(mine, None)
                    if not mine.done():
                        mine.set_result(future.result())

        with self._lock:
            self._pending[mine] = theirs
            if self._watch is None:
                self._watch = threading.Thread(
                    target=self._watching, name="roadprofile-cluster-watch", daemon=True
                )
                self._watch.start()
        mine.add_done_callback(cancel_theirs)
        theirs.add_done_callback(transfer)
        return mine

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        if cancel_futures:
            for future in list(self._pending):
                future.cancel()
        self._inner.shutdown(wait=wait)

    def _fail(self, future: cf.Future, exc: BaseException) -> None:
        with self._lock:
            theirs = self._pending.pop(future, None)
            if not future.done():
                future.set_exception(exc)
        if theirs is not None:
            theirs.cancel()  # and so the dask task: a failed survey leaves no work queued

    def _fail_all(self, exc: BaseException) -> None:
        for future in list(self._pending):
            self._fail(future, exc)

    def _cancelled(self) -> ClusterError:
        """Why a dask task was cancelled that this executor did not cancel."""
        if self.client.status == "running":  # by someone else: the scheduler is there
            return ClusterError(
                f"scheduler: a task of the survey was cancelled on the dask scheduler at "
                f"{self.address}",
                parameter="scheduler",
            )
        return self._lost_scheduler()

    def _lost_scheduler(self) -> ClusterError:
        return ClusterError(
            f"scheduler: lost the dask scheduler at {self.address} during the survey",
            parameter="scheduler",
        )

    def _watching(self) -> None:
        """While futures are pending: fail them all once the client is cut off from its
        scheduler, or once the cluster has had no worker for `worker_timeout_s`."""
        alone_since = None
        while True:
            time.sleep(_POLL_S)
            with self._lock:
                if not self._pending:
                    self._watch = None
                    return
            if self.client.status not in ("running", "connecting"):
                self._fail_all(self._lost_scheduler())
                continue
            try:
                workers = self.client.scheduler_info(n_workers=0).get("n_workers")
            except Exception:  # noqa: BLE001 - a cut connection is told by the status
                continue
            if workers != 0:
                alone_since = None
                continue
            now = time.monotonic()
            alone_since = now if alone_since is None else alone_since
            if now - alone_since >= self.worker_timeout_s:
                self._fail_all(
                    ClusterError(
                        f"scheduler: the dask scheduler at {self.address} has had no "
                        f"worker for {self.worker_timeout_s:g} s ({WORKER_TIMEOUT_ENV} "
                        "sets how long to wait)",
                        parameter="scheduler",
                    )
                )
                alone_since = None
