"""Benchmark: `roadprofile survey` of a 1,000 km two-track network on 1 and 2 workers and on a
2-worker dask LocalCluster (with dask's stock settings and with `DASK_WORKER_CONFIG`).

The network: 500 ERD files of 2 km, LEFT and RIGHT at 0.25 m, cut from one synthesised
20 km pair of tracks (ISO 8608 class B and C) with independent white noise (0.5 mm) per file,
all from fixed seeds, so the files and the figures are reproducible. It is generated once
in a temporary directory kept between runs (``$TMPDIR/roadprofile-bench-survey``) and
reused.

The configurations alternate, run by run (``--repeats``, default 3), so each sees the same
load of a shared machine; the best and the median wall time are printed, with the CPU time
[s] of the workers and of this process, and the ratios of the bests and of the medians.
The process pool starts inside the timing (as a user's command starts it); its workers are
forked warm by multiprocessing's fork server (`roadprofile.survey.pool`), which the first
pool starts and every later one reuses (the first run's time includes its imports; a
command's does too: ``bench_survey_cli.py``). Their CPU and peak RSS are read from /proc
(`Tree`): they are the fork server's children, not this process's. Each dask cluster starts
before its timing (`--scheduler` connects to one that runs already), each worker surveys one file
untimed, so that a running cluster's imports are done too (the time of that warm-up, the
workers' imports, is printed), and it is closed after the timing. Peak RSS: this process,
the largest pool worker, the largest dask worker.

Goals (issue 10): at most 15 s with 2 workers, at least 1.6x from 1 to 2 workers, dask
within 1.3x of the process pool. Run: ``python benchmarks/bench_survey.py [--repeats 3]
[--files 500]``; quick: ``python benchmarks/bench_survey.py --quick`` (20 files in a folder
of their own, one run of each).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import threading
import time
import warnings
from pathlib import Path

import _harness
import numpy as np
from _harness import Table, Timing, cpu_seconds, parse_args, peak_rss_mb

import roadprofile as rp
from roadprofile.survey.executors import DASK_WORKER_CONFIG
from roadprofile.survey.table import unpack
from roadprofile.survey.work import survey_files

DX_M = 0.25
FILE_M = 2000.0
FILES = 500
PIECES = 10  # files cut from one synthesised pair: 20 km
NOISE_M = 0.0005
GOAL_S, GOAL_SPEED_UP, GOAL_DASK = 15.0, 1.6, 1.3
FOLDER = Path(tempfile.gettempdir()) / "roadprofile-bench-survey"
OPTIONS = {"segment_length": 100.0, "class_window": 1000.0}  # rp.survey's defaults
POLL_S = 0.005  # how often `Tree` looks at the processes
_MB = 1024


def folder_of(files: int) -> Path:
    """Where the network of `files` files is kept (each size in a folder of its own)."""
    return FOLDER if files == FILES else FOLDER.with_name(f"{FOLDER.name}-{files}")


def network(files: int = FILES) -> list[Path]:
    """The files (made once, then reused)."""
    folder = folder_of(files)
    paths = [folder / f"run_{i:03d}.erd" for i in range(files)]
    if all(p.exists() for p in paths):
        return paths
    folder.mkdir(parents=True, exist_ok=True)
    n = int(round(FILE_M / DX_M)) + 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        left = rp.synthesize("B", length=PIECES * FILE_M, dx=DX_M, seed=1).elevation
        right = rp.synthesize("C", length=PIECES * FILE_M, dx=DX_M, seed=2).elevation
    noise = np.random.default_rng(3)
    for i, path in enumerate(paths):
        j = (i % PIECES) * (n - 1)
        tracks = [
            rp.Profile(z[j : j + n] + noise.normal(0, NOISE_M, n), DX_M, name=name)
            for z, name in ((left, "LEFT"), (right, "RIGHT"))
        ]
        rp.write(tracks, path)
    return paths


class Tree:
    """Polls a process's descendants in /proc every `POLL_S`: the peak VmHWM [MiB] and the
    CPU [s] of each (the survey's workers are the fork server's children, which this
    process's getrusage does not count), and when the first part appeared in `parts`."""

    def __init__(self, pid: int, parts: Path | None = None):
        self.pid, self.parts = pid, parts
        self.hwm: dict[int, float] = {}
        self.parent: dict[int, int] = {}
        self.cpu: dict[int, float] = {}
        self.first: float | None = None
        self.done = threading.Event()
        self.start = time.perf_counter()
        self.thread = threading.Thread(target=self._poll, daemon=True)
        self.thread.start()

    def _children(self) -> list[int]:
        found, todo = [], [self.pid]
        while todo:
            pid = todo.pop()
            try:
                for task in os.listdir(f"/proc/{pid}/task"):
                    text = Path(f"/proc/{pid}/task/{task}/children").read_text()
                    kids = [int(k) for k in text.split()]
                    self.parent.update(dict.fromkeys(kids, pid))
                    found += kids
                    todo += kids
            except OSError:
                continue
        return found

    def _poll(self) -> None:
        while not self.done.is_set():
            if self.first is None and self.parts is not None and self.parts.is_dir():
                if any(self.parts.glob("*.json")):
                    self.first = time.perf_counter() - self.start
            for pid in self._children():
                try:
                    status = Path(f"/proc/{pid}/status").read_text()
                    stat = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
                except OSError:
                    continue
                hwm = next((ln for ln in status.splitlines() if ln.startswith("VmHWM")), None)
                if hwm is not None:
                    self.hwm[pid] = max(self.hwm.get(pid, 0.0), int(hwm.split()[1]) / _MB)
                self.cpu[pid] = (int(stat[11]) + int(stat[12])) / os.sysconf("SC_CLK_TCK")
            time.sleep(POLL_S)

    def stop(self) -> None:
        self.done.set()
        self.thread.join()


def _usage(who: str = "self") -> tuple[float, float]:
    """(user + system CPU [s], peak RSS [MiB]) of this process or its children."""
    return cpu_seconds(who), peak_rss_mb(who)


class Pool:
    """`rp.survey` on `workers` processes of the default pool (1: in this process)."""

    def __init__(self, workers: int, folder: Path):
        self.workers, self.folder = workers, folder
        self.label = (
            "1 worker (in-process)" if workers == 1 else f"{workers} workers (process pool)"
        )
        self.rss = 0.0

    def __call__(self):
        own0, _ = _usage()
        # in this process: nothing to poll, and the poller's thread (its /proc reads every
        # POLL_S) took the GIL and 0.5-0.6 s of CPU beside a 500-file survey of 8 s here
        tree = Tree(os.getpid()) if self.workers > 1 else None
        start = time.perf_counter()
        table = rp.survey(self.folder, workers=self.workers)
        wall = time.perf_counter() - start
        if tree is None:
            own1, _ = _usage()
            return wall, own1 - own0, own1 - own0, table
        tree.stop()
        own1, _ = _usage()
        # the workers: forked by the fork server (our child, as the resource tracker is)
        workers = [pid for pid in tree.cpu if tree.parent.get(pid) != os.getpid()]
        if self.workers > 1:
            self.rss = max([self.rss, *(tree.hwm.get(pid, 0.0) for pid in workers)])
        return wall, sum(tree.cpu[pid] for pid in workers), own1 - own0, table


class Dask:
    """`rp.survey(executor=client)` on a 2-worker LocalCluster (one thread each), started
    and warmed before the timing and closed after it (an idle cluster takes CPU from the
    other configurations)."""

    def __init__(self, label: str, config: dict, folder: Path):
        self.label, self.config, self.folder = label, config, folder
        self.rss, self.warm_up = 0.0, []

    def __call__(self):
        import cloudpickle
        import dask
        from distributed import Client, LocalCluster

        cloudpickle.register_pickle_by_value(_harness)  # the workers cannot import it
        environ = dict(os.environ)
        with dask.config.set(self.config):
            cluster = LocalCluster(
                n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                host="127.0.0.1",
            )
        # the nanny sets its pre-spawn variables in this process too: a later cluster
        # (and the pool's workers) must not inherit them
        os.environ.clear()
        os.environ.update(environ)
        with cluster, Client(cluster) as client:
            start = time.perf_counter()
            # a running cluster has its imports done: each worker surveys one file, untimed
            first = sorted(self.folder.glob("*.erd"))[0]
            warm = client.run(survey_files, [(str(first), OPTIONS)])
            self.warm_up.append(time.perf_counter() - start)
            if any(row["error"] for batch in warm.values() for row in unpack(batch)[0]):
                raise SystemExit(f"{self.label}: the warm-up failed: {warm}")
            before = client.run(_usage)
            own0, _ = _usage()
            start = time.perf_counter()
            table = rp.survey(self.folder, executor=client)
            wall = time.perf_counter() - start
            after = client.run(_usage)
            own1, _ = _usage()
        self.rss = max(self.rss, *(rss for _, rss in after.values()))
        workers = sum(after[w][0] - before[w][0] for w in before)
        return wall, workers, own1 - own0, table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs of each configuration")
    parser.add_argument("--files", type=int, default=FILES, help="ERD files of 2 km")
    args = parse_args(parser, argv, "20 files, one run of each", files=20, repeats=1)
    start = time.perf_counter()
    paths = network(args.files)
    folder = folder_of(args.files)
    print(f"Network: {len(paths)} ERD files of {FILE_M / 1000:g} km, two tracks at {DX_M} m "
          f"({len(paths) * FILE_M / 1000:g} km) in {folder} (ready in "
          f"{time.perf_counter() - start:.1f} s); {os.cpu_count()} cores on this machine")
    rp.survey(paths[:2], workers=1)  # this process's imports, before any timing
    tuned = Dask("2 dask workers, DASK_WORKER_CONFIG", DASK_WORKER_CONFIG, folder)
    stock = Dask("2 dask workers, stock settings", {}, folder)
    one, two = Pool(1, folder), Pool(2, folder)
    configurations = [one, two, tuned, stock]
    # per configuration: the wall times, and the CPU times of its workers and of this process
    runs = {c.label: (Timing(), Timing()) for c in configurations}
    tables = {}
    load = [os.getloadavg()[0]]
    for _ in range(args.repeats):
        for configuration in configurations:
            wall, workers_cpu, own_cpu, table = configuration()
            workers, here = runs[configuration.label]
            workers.wall.append(wall)
            workers.cpu.append(workers_cpu)
            here.cpu.append(own_cpu)
            tables.setdefault(configuration.label, table)
        load.append(os.getloadavg()[0])
    reference = tables[one.label]
    same = all(reference.equals(t) for t in tables.values())

    def best(c):
        return runs[c.label][0].best

    def median(c):
        return runs[c.label][0].median

    results = Table(
        "configuration", "best s", "median s", "spread", "CPU workers s", "CPU here s",
        title=f"\n{args.repeats} runs of each, alternating; load average (1 min) "
        f"{min(load):.1f}-{max(load):.1f} on {os.cpu_count()} CPUs",
    )
    for c in configurations:
        timing, here = runs[c.label]
        cpu = here.median_cpu if c is one else timing.median_cpu
        results.add(c.label, f"{best(c):.2f}", f"{median(c):.2f}", f"{timing.spread:.0%}",
                    f"{cpu:.2f}", f"{here.median_cpu:.2f}")
    results.note("CPU: medians")
    results.print()
    print(f"\nrows: {len(reference)}; the tables identical: {same}")
    print(f"speed-up 1 -> 2 workers: {best(one) / best(two):.2f}x best, "
          f"{median(one) / median(two):.2f}x median (goal >= {GOAL_SPEED_UP}x)")
    for c in (tuned, stock):
        print(f"dask / process pool ({c.label[15:]}): {best(c) / best(two):.2f}x best, "
              f"{median(c) / median(two):.2f}x median (goal <= {GOAL_DASK}x)")
    print(f"2 workers: {best(two):.2f} s best (goal <= {GOAL_S:g} s"
          f"{'' if args.files == FILES else f', for {FILES} files: not judged'})")
    print(f"dask warm-up, untimed (the workers' imports and one file): "
          f"{min(tuned.warm_up + stock.warm_up):.2f}-{max(tuned.warm_up + stock.warm_up):.2f} s")
    print(f"per file on one worker: {1000 * best(one) / len(paths):.0f} ms")
    dask_rss = max(tuned.rss, stock.rss)
    print(f"peak RSS (getrusage high-water marks): this process {_usage()[1]:.0f} MiB, largest "
          f"pool worker {two.rss:.0f} MiB, largest dask worker {dask_rss:.0f} MiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
