"""The one timing, memory and printing harness every ``benchmarks/bench_*.py`` uses.

Timing
    `measure` calls a function ``repeats`` times after ``warmup`` untimed calls and keeps
    every wall time (`time.perf_counter`) and CPU time (`time.process_time`) in a `Timing`,
    whose `Timing.best` and `Timing.median` are what the benchmarks print. `round_robin`
    times several cases in turn, round by round, so that on a shared machine each sees the
    same load. `measure_child` does the same for a command run in a fresh process.

Peak RSS (each figure says which of these it is)
    - `peak_rss_mb`: this process's high-water mark, ``resource.getrusage(RUSAGE_SELF)``
      (`RSS_SELF`); ``who="children"`` for the largest of the waited-for children.
    - a fresh process's own ``VmHWM`` (``/proc/self/status``), reported by the child itself
      with `child_report` (`RSS_CHILD_HWM`): the peak since its ``exec``.
    - a fresh process's ``ru_maxrss`` from ``os.wait4`` (`RSS_CHILD_MAXRSS`): on Linux it
      also counts the RSS of the parent at the spawn (the child starts as a copy of it), so
      it is right only when the parent is small; `run_child` uses it when the child sends
      no report.

Printing
    `Table` prints aligned columns; `timing_table` a table of `Timing` with the ratio of
    each case to a named peer and a footnote saying what the times and the RSS are;
    `compare` one line such as ``ours 12.3 ms, scipy.signal.lsim 1217 ms: 99x``.

Nothing here imports roadprofile: a benchmark's children can import the harness before
the package, and the start-up benchmark measures the package alone.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

RSS_SELF = "peak RSS of this process (getrusage high-water mark)"
RSS_CHILD_HWM = "peak RSS of each fresh process (its own VmHWM)"
RSS_CHILD_MAXRSS = (
    "peak RSS of each fresh process (its ru_maxrss, which counts this process's RSS at the spawn)"
)
REPORT_TAG = "HARNESS-REPORT"
_MB = 1024 * 1024 if sys.platform == "darwin" else 1024  # ru_maxrss: bytes on macOS, else kB


@dataclass
class Timing:
    """The times of repeated runs of one case.

    Attributes
    ----------
    wall : list of float
        Wall-clock seconds of each timed run.
    cpu : list of float
        CPU seconds (user + system) of each timed run, of this process or of the child.
    rss_mb : float or None
        Peak RSS [MiB] of the case, if measured (the lowest over fresh processes).
    rss_source : str
        What `rss_mb` is: `RSS_SELF`, `RSS_CHILD_HWM` or `RSS_CHILD_MAXRSS`.
    result : object
        The return value of the last run (for an in-process `measure`).
    """

    wall: list[float] = field(default_factory=list)
    cpu: list[float] = field(default_factory=list)
    rss_mb: float | None = None
    rss_source: str = ""
    result: Any = None

    @property
    def best(self) -> float:
        """The shortest wall time [s]."""
        return min(self.wall)

    @property
    def median(self) -> float:
        """The median wall time [s]."""
        return statistics.median(self.wall)

    best_cpu = property(lambda self: min(self.cpu), doc="The shortest CPU time [s].")
    median_cpu = property(lambda self: statistics.median(self.cpu), doc="The median CPU time [s].")

    @property
    def spread(self) -> float:
        """(slowest - fastest) / fastest wall time: how disturbed the runs were."""
        return (max(self.wall) - self.best) / self.best


def parse_args(
    parser: argparse.ArgumentParser, argv: Sequence[str] | None, help: str, **quick: Any
) -> argparse.Namespace:
    """Add ``--quick`` to `parser` and parse `argv`; ``--quick`` sets the options `quick`.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The benchmark's options.
    argv : sequence of str or None
        The command line (None: ``sys.argv[1:]``).
    help : str
        What ``--quick`` runs, for ``--help``.
    **quick
        Option name -> its value in the quick mode (small sizes, few runs).
    """
    parser.add_argument("--quick", action="store_true", help=help)
    args = parser.parse_args(argv)
    if args.quick:
        for name, value in quick.items():
            setattr(args, name, value)
    return args


def exit_status(ok: bool, quick: bool, what: str = "not judged") -> int:
    """The benchmark's exit status: 0 if its requirements are met, else 1; 0 with ``--quick``
    (`quick`), whose small sizes are no test of them, saying so: ``quick: WHAT (exit status 0)``.
    """
    if quick:
        print(f"quick: {what} (exit status 0)")
        return 0
    return 0 if ok else 1


def measure(
    function: Callable, *args: Any, repeats: int = 5, warmup: int = 0, **kwargs: Any
) -> Timing:
    """Time ``function(*args, **kwargs)`` in this process.

    Parameters
    ----------
    function : callable
        What to time.
    *args, **kwargs
        Its arguments.
    repeats : int
        Timed calls.
    warmup : int
        Untimed calls first (imports, caches, FFT plans).

    Returns
    -------
    Timing
        Wall and CPU time of each timed call, the last call's result, no RSS.
    """
    timing = Timing()
    for _ in range(warmup):
        function(*args, **kwargs)
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        timing.result = function(*args, **kwargs)
        timing.cpu.append(time.process_time() - cpu)
        timing.wall.append(time.perf_counter() - wall)
    return timing


def round_robin(
    calls: dict[str, Callable[[], Any]], rounds: int, warmup: int = 1
) -> dict[str, Timing]:
    """Time several cases in turn: every case once per round, `rounds` rounds.

    Parameters
    ----------
    calls : dict of str to callable
        The cases, each a call without arguments.
    rounds : int
        Timed rounds.
    warmup : int
        Untimed calls of each case first.

    Returns
    -------
    dict of str to Timing
        Per case, in the order of `calls`.
    """
    for call in calls.values():
        for _ in range(warmup):
            call()
    timings = {name: Timing() for name in calls}
    for _ in range(rounds):
        for name, call in calls.items():
            wall, cpu = time.perf_counter(), time.process_time()
            timings[name].result = call()
            timings[name].cpu.append(time.process_time() - cpu)
            timings[name].wall.append(time.perf_counter() - wall)
    return timings


def peak_rss_mb(who: str = "self") -> float:
    """The high-water RSS [MiB] from ``resource.getrusage`` (`RSS_SELF`).

    Parameters
    ----------
    who : {"self", "children"}
        This process, or the largest of its terminated and waited-for children.
    """
    import resource

    kind = resource.RUSAGE_SELF if who == "self" else resource.RUSAGE_CHILDREN
    return resource.getrusage(kind).ru_maxrss / _MB


def cpu_seconds(who: str = "self") -> float:
    """User + system CPU [s] so far of this process or (``"children"``) its waited-for children."""
    import resource

    usage = resource.getrusage(resource.RUSAGE_SELF if who == "self" else resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def vmhwm_mb() -> float:
    """This process's peak RSS since its ``exec`` [MiB]: ``VmHWM`` of ``/proc/self/status``.

    Falls back to `peak_rss_mb` where there is no ``/proc`` (macOS).
    """
    try:
        status = Path("/proc/self/status").read_text()
    except OSError:
        return peak_rss_mb()
    line = next(x for x in status.splitlines() if x.startswith("VmHWM"))
    return int(line.split()[1]) / 1024


def child_report(wall: float, cpu: float | None = None, **extra: Any) -> None:
    """In a child process: print its own timing and `vmhwm_mb` for `run_child` to read.

    Parameters
    ----------
    wall, cpu : float
        Seconds the child measured itself (e.g. without its imports).
    **extra
        More JSON-serialisable values, returned in `ChildRun.report`.
    """
    report = {"wall": wall, "cpu": cpu, "rss_mb": vmhwm_mb(), **extra}
    print(REPORT_TAG, json.dumps(report), flush=True)


@dataclass
class ChildRun:
    """One fresh process: what `run_child` measured.

    Attributes
    ----------
    wall : float
        Seconds from the spawn to the exit, seen from the parent.
    cpu : float
        The child's user + system CPU seconds (``os.wait4``).
    maxrss_mb : float
        The child's ``ru_maxrss`` [MiB] (`RSS_CHILD_MAXRSS`: counts the parent's RSS).
    stdout : str
        Its standard output.
    report : dict or None
        What the child printed with `child_report`, if it did.
    """

    wall: float
    cpu: float
    maxrss_mb: float
    stdout: str
    report: dict | None


#: Where a benchmark's child processes keep the bytecode of what they import
PYCACHE = Path(tempfile.gettempdir()) / "roadprofile-bench-pycache"


def python_env(path: Iterable[str] | None = None, **variables: str) -> dict[str, str]:
    """This environment with ``PYTHONPATH`` set to `path` (default: this ``sys.path``), for
    a child process that runs as an installed package does: with its bytecode.

    ``pip install .`` compiles the package; a checkout's ``src`` has no bytecode, and a
    shell with ``PYTHONDONTWRITEBYTECODE`` never writes it, so each cold run would compile
    every module it imports again (0.33 s of a survey process's start, measured). The
    bytecode goes to `PYCACHE` (``PYTHONPYCACHEPREFIX``); the first, untimed run of a case
    writes it.
    """
    path = sys.path if path is None else path
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(str(p) for p in path)}
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(PYCACHE)
    return {**env, **variables}


def compile_sources(*sources: str | Path) -> None:
    """Write the bytecode of the modules under `sources` (``src`` folders) to `PYCACHE`, as
    ``pip install .`` does for an installed package, so that no timed run compiles them."""
    subprocess.run(
        [sys.executable, "-m", "compileall", "-q", *map(str, sources)],
        env=python_env(),
        check=True,
        stdout=subprocess.DEVNULL,
    )


def run_child(
    argv: Sequence[str],
    env: dict[str, str] | None = None,
    cwd: str | Path | None = None,
    stderr: int | None = None,
) -> ChildRun:
    """Run ``argv`` in a fresh process and wait for it (``os.wait4``).

    Parameters
    ----------
    argv : sequence of str
        The command, e.g. ``[sys.executable, "-c", code]``.
    env : dict, optional
        Its environment (default: `python_env`).
    cwd : path, optional
        Its working directory.
    stderr : int, optional
        As for `subprocess.Popen` (``subprocess.DEVNULL`` to silence it).

    Returns
    -------
    ChildRun

    Raises
    ------
    SystemExit
        If the child fails.
    """
    env = python_env() if env is None else env
    start = time.perf_counter()
    process = subprocess.Popen(
        list(argv), stdout=subprocess.PIPE, stderr=stderr, env=env, cwd=cwd, text=True
    )
    out = process.stdout.read()
    process.stdout.close()
    _, status, usage = os.wait4(process.pid, 0)
    process.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
    wall = time.perf_counter() - start
    if process.returncode:
        raise SystemExit(f"{' '.join(map(str, argv))} failed (status {process.returncode})")
    report = None
    for line in out.splitlines():
        if line.startswith(REPORT_TAG):
            report = json.loads(line[len(REPORT_TAG) :])
    return ChildRun(wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / _MB, out, report)


def measure_child(
    argv: Sequence[str],
    repeats: int = 5,
    warmup: int = 0,
    env: dict[str, str] | None = None,
    cwd: str | Path | None = None,
    stderr: int | None = None,
) -> Timing:
    """Time ``argv`` in `repeats` fresh processes (after `warmup` untimed ones).

    If the child calls `child_report`, its own times and ``VmHWM`` are kept
    (`RSS_CHILD_HWM`); otherwise the wall time around the process, its CPU time and its
    ``ru_maxrss`` (`RSS_CHILD_MAXRSS`). `Timing.rss_mb` is the lowest over the runs.

    Parameters
    ----------
    argv, env, cwd, stderr
        As for `run_child`.
    repeats, warmup : int
        Timed and untimed runs.

    Returns
    -------
    Timing
        ``result`` is the last `ChildRun`.
    """
    for _ in range(warmup):
        run_child(argv, env, cwd, stderr)
    timing = Timing()
    for _ in range(repeats):
        add_child_run(timing, run_child(argv, env, cwd, stderr))
    return timing


def add_child_run(timing: Timing, run: ChildRun) -> Timing:
    """Add one `ChildRun` to `timing` (as `measure_child` does); returns `timing`."""
    report = run.report
    if report is None:
        wall, cpu, rss, source = run.wall, run.cpu, run.maxrss_mb, RSS_CHILD_MAXRSS
    else:
        wall, rss, source = report["wall"], report["rss_mb"], RSS_CHILD_HWM
        cpu = run.cpu if report.get("cpu") is None else report["cpu"]
    timing.wall.append(wall)
    timing.cpu.append(cpu)
    timing.rss_mb = rss if timing.rss_mb is None else min(timing.rss_mb, rss)
    timing.rss_source, timing.result = source, run
    return timing


def format_time(seconds: float) -> str:
    """``0.0123`` -> ``"12.3 ms"``: three significant figures, in s, ms or us."""
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6)):
        if abs(seconds) >= scale or unit == "us":
            value = seconds / scale
            digits = 0 if abs(value) >= 100 else 1 if abs(value) >= 10 else 2
            return f"{value:.{digits}f} {unit}"
    raise AssertionError("unreachable")


def format_ratio(ratio: float) -> str:
    """``98.9`` -> ``"99x"``, ``1.234`` -> ``"1.23x"``."""
    return f"{ratio:,.0f}x" if ratio >= 100 else f"{ratio:.2f}x" if ratio < 10 else f"{ratio:.1f}x"


def compare(ours: str, ours_s: float, peer: str, peer_s: float) -> str:
    """One line: ``"ours 12.3 ms, scipy.signal.lsim 1217 ms: 99x"`` (peer time / ours)."""
    return (
        f"{ours} {format_time(ours_s)}, {peer} {format_time(peer_s)}: "
        f"{format_ratio(peer_s / ours_s)}"
    )


class Table:
    """Rows of cells printed in aligned columns; the first column left-aligned.

    Parameters
    ----------
    *columns : str
        The headers.
    title : str, optional
        A line printed above the headers.

    Examples
    --------
    >>> table = Table("case", "time")
    >>> table.add("ours", format_time(0.0123))
    >>> table.print()
    case     time
    -------------
    ours  12.3 ms
    """

    def __init__(self, *columns: str, title: str | None = None):
        self.columns, self.title = list(columns), title
        self.rows: list[list[str]] = []
        self.notes: list[str] = []

    def add(self, *cells: Any) -> None:
        """Add a row (cells are printed with `str`; missing ones are blank)."""
        cells = [str(c) for c in cells]
        self.rows.append(cells + [""] * (len(self.columns) - len(cells)))

    def note(self, text: str) -> None:
        """A line printed under the table."""
        self.notes.append(text)

    def lines(self) -> list[str]:
        """The table as lines of text."""
        grid = [self.columns, *self.rows]
        widths = [max(len(row[i]) for row in grid) for i in range(len(self.columns))]

        def line(row: list[str]) -> str:
            first = row[0].ljust(widths[0])
            rest = (cell.rjust(width) for cell, width in zip(row[1:], widths[1:], strict=True))
            return "  ".join([first, *rest]).rstrip()

        head = line(self.columns)
        out = [] if self.title is None else [self.title]
        out += [head, "-" * len(head), *(line(row) for row in self.rows)]
        return out + self.notes

    def print(self) -> None:
        """Print `lines` to standard output."""
        print("\n".join(self.lines()), flush=True)


def timing_table(
    timings: dict[str, Timing],
    peer: str | None = None,
    *,
    title: str | None = None,
    cpu: bool = False,
    median: bool = True,
    extra: dict[str, Callable[[str, Timing], Any]] | None = None,
    peer_label: str | None = None,
) -> Table:
    """A `Table` of timings: best, median, [CPU], time / peer's, [peak RSS].

    Parameters
    ----------
    timings : dict of str to Timing
        The cases, by name.
    peer : str, optional
        The case the ratio column divides by (its name heads that column).
    title : str, optional
        A line above the table.
    cpu : bool
        Add the best CPU time, and take the ratio on it (less disturbed than the wall time
        by other work on a shared machine).
    median : bool
        Add the median wall time.
    extra : dict of str to callable, optional
        More columns: header -> ``cell(name, timing)``.
    peer_label : str, optional
        A short name of the peer for the ratio column's header (default: `peer`).

    Returns
    -------
    Table
        With a note saying how many runs and, if any case has one, what its RSS is.
    """
    columns = ["case", "best"] + ["median"] * median + ["best CPU"] * cpu
    if peer is not None:
        columns.append(f"x {peer_label or peer}" + " (CPU)" * cpu)
    with_rss = any(t.rss_mb is not None for t in timings.values())
    columns += ["peak RSS"] * with_rss
    extra = extra or {}
    columns += list(extra)
    table = Table(*columns, title=title)
    for name, t in timings.items():
        cells = [name, format_time(t.best)]
        cells += [format_time(t.median)] * median + [format_time(t.best_cpu)] * cpu
        if peer is not None:
            key = "best_cpu" if cpu else "best"
            cells.append(format_ratio(getattr(t, key) / getattr(timings[peer], key)))
        if with_rss:
            cells.append("" if t.rss_mb is None else f"{t.rss_mb:.1f} MiB")
        cells += [cell(name, t) for cell in extra.values()]
        table.add(*cells)
    runs = sorted({len(t.wall) for t in timings.values()})
    table.note(f"best{' and median' * median} of {'/'.join(map(str, runs))} runs")
    for source in dict.fromkeys(t.rss_source for t in timings.values() if t.rss_mb is not None):
        table.note(source)
    return table
