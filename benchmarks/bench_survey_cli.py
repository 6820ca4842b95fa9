"""Benchmark: `roadprofile survey` of the 1,000 km network from the command line, cold, on 2
and on 1 worker, against a floor script measured in the same run.

The network is `bench_survey`'s (500 ERD files of 2 km, LEFT and RIGHT at 0.25 m, made once
in ``$TMPDIR/roadprofile-bench-survey`` and reused). Each case is a fresh process, timed
from its spawn to its exit:

- ``roadprofile survey NETWORK -o OUT.parquet --workers 2`` (default options), and the
  same with ``--workers 1`` (in the command's own process, without a pool);
- the floor: a script that reads every file with ``pandas.read_csv`` (C engine; the ERD
  header skipped with ``skiprows``, its spacing read from it) and runs ``rp.iri`` per
  100 m on both tracks, in a 2-process pool (``fork``, from a single-threaded parent)
  that starts inside the timing. Its IRIs are checked against the table's.

After each round, the machine's own 1 -> 2 process speed-up on a pure-CPU loop is measured
(2.0x when two cores are free; on a shared machine, what the others leave): the ratios
above are to be read against it.

The cases alternate, round by round (``--repeats``, default 3), each round starting with
the next case, so each sees the same load of a shared machine; the best and the median are
printed, with the ratios of the bests (goals, issue 19: CLI 2 workers <= 4.0 s, <= 3x the
floor, 1 -> 2 workers >= 1.8x), the time from the command's start to its first file done
(the first part, ``.OUT.parts/*``, seen by polling every ``bench_survey.POLL_S``), and peak
RSS: the command's own (``ru_maxrss`` of ``os.wait4``) and the largest of its workers
(their ``VmHWM``, read from ``/proc`` while they run). CPU: the command's own
(``os.wait4``) and its workers' (``/proc``, sampled).

``--src DIR`` (repeatable) runs the CLI cases of another checkout's ``src`` too, in the same
rounds (e.g. a ``git worktree`` of an older commit), for a before/after under the same load.

Every child runs with its bytecode, as an installed package does (`_harness.python_env`,
`_harness.compile_sources`).

Run: ``python benchmarks/bench_survey_cli.py [--repeats 3] [--files 500] [--src DIR]``;
quick: ``python benchmarks/bench_survey_cli.py --quick`` (20 files, one round).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import bench_survey
from _harness import Table, compile_sources, exit_status, parse_args, python_env
from bench_survey import Tree

GOAL_S, GOAL_FLOOR, GOAL_SPEED_UP = 4.0, 3.0, 1.8
BURN = 4_000_000  # loop turns of the machine's calibration

BURN_SCRIPT = r'''
import multiprocessing, sys, time


def burn(n):
    total = 0
    for i in range(n):
        total += i * i
    return total


if __name__ == "__main__":
    n = int(sys.argv[1])
    start = time.perf_counter()
    burn(2 * n)
    one = time.perf_counter() - start
    with multiprocessing.get_context("fork").Pool(2) as pool:
        start = time.perf_counter()
        pool.map(burn, [n, n])
        two = time.perf_counter() - start
    print(one / two)
'''
_MB = 1024

FLOOR = r'''
import multiprocessing, sys, time
import numpy as np
import pandas as pd
import roadprofile as rp


def header(path):
    """(lines before the data, dx [m]) of an ERD file: its header ends with END."""
    with open(path, "rb") as stream:
        lines = [stream.readline() for _ in range(2)]
        while not lines[-1].startswith(b"END"):
            lines.append(stream.readline())
    return len(lines), float(lines[1].split(b",")[5])


def iris(path):
    skip, dx = header(path)
    table = pd.read_csv(path, skiprows=skip, header=None, sep=" ", engine="c")
    return [rp.iri(rp.Profile(table[j].to_numpy(), dx), segment_length=100.0).to_numpy()
            for j in range(table.shape[1])]


if __name__ == "__main__":
    paths = sys.argv[1:]
    with multiprocessing.get_context("fork").Pool(2) as pool:
        found = pool.map(iris, paths, chunksize=8)
    np.save(sys.stdout.buffer, np.concatenate([np.concatenate(f) for f in found]))
'''


class Run:
    """One fresh process: wall [s], its own CPU [s] and peak RSS [MiB] (``os.wait4``: with
    the descendants it waited for), and its descendants' (`Tree`)."""

    def __init__(self, argv: list[str], parts: Path | None = None, src: Path | None = None):
        with tempfile.TemporaryFile() as err:
            start = time.perf_counter()
            process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=err,
                                       env=python_env(None if src is None
                                                      else [src, *sys.path]))
            tree = Tree(process.pid, parts)
            tree.start = start
            self.stdout = process.stdout.read()
            process.stdout.close()
            _, status, usage = os.wait4(process.pid, 0)
            self.wall = time.perf_counter() - start
            process.returncode = os.waitstatus_to_exitcode(status)  # reaped here
            tree.stop()
            err.seek(0)
            self.stderr = err.read()
        self.own_cpu = usage.ru_utime + usage.ru_stime
        self.own_rss = usage.ru_maxrss / _MB
        self.first = tree.first
        self.workers_rss = max(tree.hwm.values(), default=0.0)
        self.workers_cpu = sum(tree.cpu.values())
        if process.returncode not in (0, 3):
            raise SystemExit(f"{' '.join(argv)} failed ({process.returncode}): "
                             f"{self.stderr.decode(errors='replace')[-400:]}")


def cli(folder: Path, output: Path, workers: int, src: Path | None = None) -> Run:
    parts = output.parent / f".{output.name}.parts"
    argv = [sys.executable, "-m", "roadprofile", "survey", str(folder), "-o", str(output),
            "--workers", str(workers)]
    return Run(argv, parts, src)


def floor(script: Path, paths: list[Path]) -> Run:
    return Run([sys.executable, str(script), *map(str, paths)])


def largest_difference(first, second) -> float:
    """The largest relative difference of the float columns of two tables of the same rows
    (NaN where both are NaN counts as equal); inf if their shapes or text columns differ."""
    import numpy as np

    if first.shape != second.shape or list(first.columns) != list(second.columns):
        return float("inf")
    worst = 0.0
    for column in first.columns:
        a, b = first[column].to_numpy(), second[column].to_numpy()
        if first[column].dtype.kind != "f":
            if not first[column].equals(second[column]):
                return float("inf")
            continue
        both = np.isnan(a) & np.isnan(b)
        scale = np.maximum(np.abs(a), np.abs(b))
        with np.errstate(divide="ignore", invalid="ignore"):
            relative = np.where(both | (scale == 0), 0.0, np.abs(a - b) / scale)
        worst = max(worst, float(np.max(relative, initial=0.0)))
    return worst


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="rounds of the cases")
    parser.add_argument("--files", type=int, default=bench_survey.FILES, help="ERD files")
    parser.add_argument("--src", type=Path, action="append", default=[],
                        help="another checkout's src whose CLI to time alongside")
    args = parse_args(parser, argv, "20 files, one round", files=20, repeats=1)
    compile_sources(Path(__file__).resolve().parents[1] / "src", *args.src)
    start = time.perf_counter()
    paths = bench_survey.network(args.files)
    folder = bench_survey.folder_of(args.files)
    print(f"Network: {len(paths)} ERD files of 2 km, two tracks at 0.25 m, in {folder} "
          f"(ready in {time.perf_counter() - start:.1f} s); {os.cpu_count()} cores")
    work = Path(tempfile.mkdtemp(prefix="roadprofile-bench-survey-cli-"))
    script = work / "floor.py"
    script.write_text(FLOOR)
    out2, out1 = work / "two.parquet", work / "one.parquet"
    burn = work / "burn.py"
    burn.write_text(BURN_SCRIPT)
    speed_ups = []  # what the machine gives two processes now: a pure-CPU loop's speed-up
    cases = {
        "CLI, 2 workers": lambda: cli(folder, out2, 2),
        "CLI, 1 worker": lambda: cli(folder, out1, 1),
        "floor script (read_csv + rp.iri, 2 processes)": lambda: floor(script, paths),
    }
    others = {}  # the CLI cases of each --src, after this checkout's
    for k, src in enumerate(args.src):
        outs = (work / f"two-{k}.parquet", work / f"one-{k}.parquet")
        others[f"--src {k}: CLI, 2 workers"] = lambda o=outs[0], s=src: cli(folder, o, 2, s)
        others[f"--src {k}: CLI, 1 worker"] = lambda o=outs[1], s=src: cli(folder, o, 1, s)
        print(f"--src {k}: {src}")
    cases.update(others)
    runs: dict[str, list[Run]] = {name: [] for name in cases}
    load = [os.getloadavg()[0]]
    names = list(cases)
    for k in range(args.repeats):
        # each round starts with another case: the one after the calibration loop (both
        # cores busy just before) ran 8 % slower than the same code later in the round
        for name in names[k % len(names) :] + names[: k % len(names)]:
            runs[name].append(cases[name]())
        found = subprocess.run([sys.executable, str(burn), str(BURN)], capture_output=True,
                               text=True, check=True)
        speed_ups.append(float(found.stdout))
        load.append(os.getloadavg()[0])

    import io

    import numpy as np
    import pandas as pd

    table2, table1 = pd.read_parquet(out2), pd.read_parquet(out1)
    floor_iri = np.load(io.BytesIO(runs[list(cases)[2]][-1].stdout))
    same = table2.equals(table1)
    iri_same = np.array_equal(table2["iri_m_per_km"].to_numpy(), floor_iri)

    def best(name):
        return min(r.wall for r in runs[name])

    table = Table("case", "best s", "median s", "CPU own s", "CPU workers s",
                  "peak RSS own", "peak RSS worker", "first file s",
                  title=f"\n{args.repeats} rounds, alternating; load average (1 min) "
                  f"{min(load):.1f}-{max(load):.1f} on {os.cpu_count()} CPUs")
    for name, found in runs.items():
        firsts = [r.first for r in found if r.first is not None]
        table.add(name, f"{best(name):.2f}", f"{statistics.median(r.wall for r in found):.2f}",
                  f"{min(r.own_cpu for r in found):.2f}",
                  f"{min(r.workers_cpu for r in found):.2f}",
                  f"{min(r.own_rss for r in found):.0f} MiB",
                  f"{min(r.workers_rss for r in found):.0f} MiB",
                  f"{min(firsts):.2f}" if firsts else "")
    table.note("CPU workers: the command's descendants (fork server, workers; /proc, sampled);"
               " peak RSS worker: their largest VmHWM; first file: the first part seen")
    table.print()
    two, one, base = (best(n) for n in list(cases)[:3])
    print(f"\nrows: {len(table2)}; the 1- and 2-worker tables identical: {same}; "
          f"the floor's IRIs equal to the table's: {iri_same}")
    ok = two <= GOAL_S and two / base <= GOAL_FLOOR and one / two >= GOAL_SPEED_UP
    print(f"CLI 2 workers: {two:.2f} s best (goal <= {GOAL_S:g} s)")
    print(f"CLI 2 workers / floor: {two / base:.2f}x best (goal <= {GOAL_FLOOR:g}x)")
    print(f"1 -> 2 workers: {one / two:.2f}x best (goal >= {GOAL_SPEED_UP}x); the machine's "
          f"own 1 -> 2 processes on a pure-CPU loop, each round: "
          f"{', '.join(f'{x:.2f}x' for x in speed_ups)} (2.0x on a quiet machine)")
    used = statistics.median(r.own_cpu + r.workers_cpu for r in runs[list(cases)[0]])
    print(f"1 -> 2 workers, the most two cores give for the CPU the 2-worker case uses "
          f"(median {used:.2f} s: its imports twice, in the command and in the workers' fork "
          f"server): 2 x {one:.2f} / {used:.2f} = {2 * one / used:.2f}x, were both busy from "
          "its first instant to its last")
    for k in range(len(args.src)):
        two_k, one_k = best(f"--src {k}: CLI, 2 workers"), best(f"--src {k}: CLI, 1 worker")
        theirs = pd.read_parquet(work / f"two-{k}.parquet")
        print(f"--src {k}: its table identical to this checkout's: {theirs.equals(table2)}; "
              f"its floats within {largest_difference(theirs, table2):.1e} relative")
        print(f"--src {k}: CLI 2 workers {two_k:.2f} s, / floor {two_k / base:.2f}x, 1 -> 2 "
              f"workers {one_k / two_k:.2f}x; this checkout's 2 workers {two_k / two:.2f}x "
              "faster")
    shutil.rmtree(work, ignore_errors=True)  # the tables and scripts of this run
    return exit_status(ok and same and iri_same, args.quick)


if __name__ == "__main__":
    sys.exit(main())
