"""Benchmark: start-up of the library and the command line, each in a fresh interpreter.

Times ``import roadprofile``, ``import vehicle``, ``roadprofile --help``, ``roadprofile
analyze`` (the bundled walking-profiler passes) and ``roadprofile iri`` (its first pass),
each run N times in a new subprocess; prints the best and median wall time, the best CPU
time (user + system of the child: less sensitive than wall to other load on a shared
machine) and the peak RSS of the child (its ``ru_maxrss``, which also counts this small
parent's RSS at the spawn). Goal (issue 10): ``roadprofile analyze`` at most 1.0 s wall.

The floor: fresh interpreters importing only the third-party modules ``analyze`` needs
(numpy, pandas with pyarrow, scipy.interpolate/optimize/signal/stats, the statsmodels
modules of the normality tests and of the ISO 8608 regression), with and without
statsmodels and scipy.signal: what no change to roadprofile can go below. Then an import
breakdown of ``analyze`` (``-X importtime``, self time summed per package).

Bytecode: the children write and reuse ``.pyc`` files in a cache of their own
(``PYTHONPYCACHEPREFIX`` in a temporary directory, ``PYTHONDONTWRITEBYTECODE`` unset), as
an installed package has them; a first untimed run of each case fills it.

Run: ``python benchmarks/bench_startup.py [--repeats 7] [--src DIR]``; quick:
``python benchmarks/bench_startup.py --quick`` (one run of each). ``--src`` times
another checkout's ``src`` (e.g. ``git archive`` of an older commit) with the same
interpreter, for a before/after under the same load; the cases alternate run by run.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

from _harness import RSS_CHILD_MAXRSS, parse_args, python_env, run_child

SRC = Path(__file__).resolve().parents[1] / "src"
GOAL_ANALYZE_S = 1.0
# the third-party modules `roadprofile analyze` imports (its own imports, and statsmodels'
# normality tests and OLS; statsmodels itself imports scipy.stats, .linalg, .optimize, ...)
STATSMODELS = (
    "statsmodels.regression.linear_model, statsmodels.stats._adnorm, "
    "statsmodels.stats._lilliefors, statsmodels.stats.stattools"
)
SCIPY = "scipy.interpolate, scipy.optimize, scipy.signal, scipy.stats"
FLOORS = {
    "floor: imports of analyze": f"import numpy, pandas, pyarrow, {SCIPY}, {STATSMODELS}",
    "floor without scipy.signal": (
        f"import numpy, pandas, pyarrow, {SCIPY.replace('scipy.signal, ', '')}, {STATSMODELS}"
    ),
    "floor without statsmodels": f"import numpy, pandas, pyarrow, {SCIPY}",
    "numpy, pandas, pyarrow": "import numpy, pandas, pyarrow",
    "numpy": "import numpy",
    "python -c pass": "pass",
}


def cases(src: Path) -> dict[str, list[str]]:
    first_pass = src / "roadprofile" / "data" / "walking_profiler" / "pass_1.csv"
    return {
        "import roadprofile": ["-c", "import roadprofile"],
        "import vehicle": ["-c", "import vehicle"],
        "roadprofile --help": ["-m", "roadprofile", "--help"],
        "roadprofile analyze": ["-m", "roadprofile", "analyze"],
        f"roadprofile iri {first_pass.name}": ["-m", "roadprofile", "iri", str(first_pass)],
    }


def floors() -> dict[str, list[str]]:
    return {name: ["-c", code] for name, code in FLOORS.items()}


def environment(src: Path) -> dict[str, str]:
    return python_env([str(src)])  # with its bytecode, as an installed package


def breakdown(src: Path) -> dict[str, float]:
    """Self import time [s] of ``roadprofile analyze``, summed per package (scipy and
    statsmodels per subpackage), from one ``-X importtime`` run."""
    out = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "roadprofile", "analyze"],
        env=environment(src), capture_output=True, text=True, check=True,
    )
    totals: dict[str, float] = defaultdict(float)
    for line in out.stderr.splitlines():
        found = re.match(r"import time:\s+(\d+) \|\s+\d+ \|\s*(\S+)", line)
        if not found:
            continue
        parts = found.group(2).split(".")
        key = ".".join(parts[:2]) if len(parts) > 1 and not parts[1].startswith("_") else parts[0]
        totals[key] += int(found.group(1)) / 1e6
    return dict(totals)


def breakdown_lines(totals: dict[str, float], shown: int = 4) -> list[str]:
    """A line per top-level package (largest first): its total and its largest parts."""
    packages: dict[str, dict[str, float]] = defaultdict(dict)
    for key, seconds in totals.items():
        packages[key.split(".")[0]][key] = seconds
    lines = []
    for name, parts in sorted(packages.items(), key=lambda kv: -sum(kv[1].values()))[:12]:
        largest = sorted(parts.items(), key=lambda kv: -kv[1])[:shown]
        detail = ", ".join(f"{k} {v:.3f}" for k, v in largest if k != name and v >= 0.005)
        lines.append(f"  {name:16s}{sum(parts.values()):7.3f} s  {detail}")
    lines.append(f"  {'all':16s}{sum(totals.values()):7.3f} s")
    return lines


def run_once(argv: list[str], src: Path) -> tuple[float, float, int]:
    """(wall s, child CPU s, child peak RSS in MiB) of ``python ARGV`` with ``src`` first."""
    run = run_child([sys.executable, *argv], env=environment(src), stderr=subprocess.DEVNULL)
    return run.wall, run.cpu, int(run.maxrss_mb)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="runs of each (best taken)")
    parser.add_argument(
        "--src",
        type=Path,
        action="append",
        default=[],
        help="another src directory to time alongside this one",
    )
    args = parse_args(parser, argv, "one run of each", repeats=1)
    sources = [SRC, *args.src]

    def argv_of(s: int, name: str) -> list[str]:
        return {**cases(sources[s]), **floors()}[name]

    names = [*cases(SRC), *floors()]
    # the floors import no roadprofile: one source is enough
    jobs = [(s, n) for n in names for s in range(len(sources)) if s == 0 or n not in FLOORS]
    for s, name in jobs:  # untimed: fill the bytecode cache
        run_once(argv_of(s, name), sources[s])
    runs: dict[tuple[int, str], list[tuple[float, float, int]]] = defaultdict(list)
    loads = []
    for _ in range(args.repeats):
        for s, name in jobs:  # alternate: the same load for each source and case
            runs[(s, name)].append(run_once(argv_of(s, name), sources[s]))
        loads.append(os.getloadavg()[0])
    print(
        f"start-up, {args.repeats} fresh interpreters each ({sys.executable}), bytecode "
        f"cached; load average {min(loads):.2f}-{max(loads):.2f} on {os.cpu_count()} CPUs"
    )
    columns = f"{'best s':>8s}{'median':>8s}{'cpu s':>7s}{'RSS MiB':>8s}"
    print(f"{'':34s}" + columns * len(sources))
    for s, src in enumerate(sources):
        print(f"  [{s}] {src}")
    for name in names:
        row = ""
        for s in range(len(sources)):
            found = runs.get((s, name))
            if not found:
                continue
            walls = [r[0] for r in found]
            row += (
                f"{min(walls):8.3f}{statistics.median(walls):8.3f}"
                f"{min(r[1] for r in found):7.3f}{max(r[2] for r in found):8d}"
            )
        print(f"{name:34s}{row}")
    print(f"RSS MiB: {RSS_CHILD_MAXRSS}")
    analyze = [r[0] for r in runs[(0, "roadprofile analyze")]]
    floor = [r[0] for r in runs[(0, "floor: imports of analyze")]]
    verdict = "met" if min(analyze) <= GOAL_ANALYZE_S else "NOT met"
    print(
        f"goal: roadprofile analyze <= {GOAL_ANALYZE_S:.1f} s wall: {min(analyze):.3f} s best, "
        f"{statistics.median(analyze):.3f} s median ({verdict}); the floor of its imports "
        f"{min(floor):.3f} s best, roadprofile's own part {min(analyze) - min(floor):.3f} s"
    )
    totals = breakdown(SRC)
    print("\nimport breakdown of roadprofile analyze (-X importtime, self time per package):")
    print("\n".join(breakdown_lines(totals)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
