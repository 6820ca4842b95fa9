"""Benchmark: ``roadprofile report`` against ``roadprofile analyze`` on the bundled data.

Each command runs N times in a fresh interpreter, the two alternating so that both see the
same load; prints the best and median wall time, the best CPU time (user + system of the
child) and the peak RSS of each, and the difference report - analyze of the best walls
(and of the best CPU times, less sensitive to other load on a shared machine). Goal (issue
19): the report at most 1.0 s more than analyze, measured in the same run.

Bytecode: the children write and reuse ``.pyc`` files in a cache of their own
(``PYTHONPYCACHEPREFIX``), as an installed package has them; a first untimed run of each
fills it.

Run: ``python benchmarks/bench_report.py [--repeats 5] [--src DIR]``; quick: ``--quick``
(one run of each). ``--src`` times another checkout's ``src`` alongside (e.g. ``git
archive`` of an older commit), for a before/after under the same load.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from _harness import RSS_CHILD_MAXRSS, exit_status, parse_args, python_env, run_child

SRC = Path(__file__).resolve().parents[1] / "src"
GOAL_EXTRA_S = 1.0


def cases(out: Path) -> dict[str, list[str]]:
    return {
        "roadprofile analyze": ["-m", "roadprofile", "analyze"],
        "roadprofile report": ["-m", "roadprofile", "report", "-o", str(out)],
    }


def environment(src: Path) -> dict[str, str]:
    return python_env([str(src)])  # with its bytecode, as an installed package


def run_once(argv: list[str], src: Path) -> tuple[float, float, float]:
    """(wall s, child CPU s, child peak RSS in MiB) of ``python ARGV`` with ``src`` first."""
    run = run_child([sys.executable, *argv], env=environment(src), stderr=subprocess.DEVNULL)
    return run.wall, run.cpu, run.maxrss_mb


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs of each (best taken)")
    parser.add_argument(
        "--src", type=Path, action="append", default=[], help="another src to time alongside"
    )
    args = parse_args(parser, argv, "one run of each", repeats=1)
    sources = [SRC, *args.src]
    with tempfile.TemporaryDirectory() as folder:
        commands = cases(Path(folder) / "report.html")
        jobs = [(s, name) for s in range(len(sources)) for name in commands]
        for s, name in jobs:  # untimed: fill the bytecode cache
            run_once(commands[name], sources[s])
        runs: dict[tuple[int, str], list[tuple[float, float, float]]] = {j: [] for j in jobs}
        loads = []
        for _ in range(args.repeats):
            for s, name in jobs:  # alternate: the same load for both commands
                runs[(s, name)].append(run_once(commands[name], sources[s]))
            loads.append(os.getloadavg()[0])
    print(
        f"report against analyze, bundled data, {args.repeats} fresh interpreters each; "
        f"load average {min(loads):.2f}-{max(loads):.2f} on {os.cpu_count()} CPUs"
    )
    ok = True
    for s, src in enumerate(sources):
        print(f"[{s}] {src}")
        print(f"  {'':22s}{'best s':>8s}{'median':>8s}{'cpu s':>7s}{'RSS MiB':>8s}")
        best = {}
        for name in commands:
            found = runs[(s, name)]
            walls = [r[0] for r in found]
            best[name] = (min(walls), min(r[1] for r in found))
            print(
                f"  {name:22s}{min(walls):8.3f}{statistics.median(walls):8.3f}"
                f"{best[name][1]:7.3f}{max(r[2] for r in found):8.0f}"
            )
        (report_s, report_cpu), (analyze_s, analyze_cpu) = (
            best["roadprofile report"],
            best["roadprofile analyze"],
        )
        extra = report_s - analyze_s
        met = extra <= GOAL_EXTRA_S
        ok = ok and (met or s > 0)
        print(
            f"  report - analyze: {extra:.3f} s wall (best), {report_cpu - analyze_cpu:.3f} s "
            f"CPU; ratio {report_s / analyze_s:.2f}x; goal <= {GOAL_EXTRA_S:.1f} s: "
            f"{'met' if met else 'NOT met'}"
        )
    print(f"RSS MiB: {RSS_CHILD_MAXRSS}")
    return exit_status(ok, args.quick)


if __name__ == "__main__":
    sys.exit(main())
