"""Benchmark: `roadprofile.read_channels` of one ERD file of the survey's network (2 km, LEFT
and RIGHT at 0.25 m: 8,001 rows), per file, warm, against the floor of its parse.

The network is `bench_survey`'s (made once in ``$TMPDIR/roadprofile-bench-survey``). Each
case runs in a fresh process that reads the first `--warm` files (untimed), then times the
reading of the next `--files` files, `--rounds` times; the best and the median per file
are printed, in CPU time (less disturbed by the other work of a shared machine) and wall
time:

- ``rp.read_channels(regular_file(path))``, as a survey's worker reads a file, of this
  checkout's ``src`` and of each ``--src DIR`` (e.g. a ``git worktree`` of an older
  commit), the cases alternating, round by round, so that each sees the same load;
- the floor: the data block after END parsed by ``pandas.read_csv`` (C engine, the
  separator given) into a frame, with the file read whole.

The ratios printed are each case's best CPU time to the floor's, and to the first
``--src``'s (a before/after). The tables of every case are checked equal, bit for bit.

Run: ``python benchmarks/bench_read_erd.py [--src DIR] [--files 200] [--rounds 5]``;
quick: ``python benchmarks/bench_read_erd.py --quick``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

import bench_survey
from _harness import compile_sources, exit_status, parse_args, python_env

CHILD = r'''
import hashlib, io, json, sys, time
import numpy as np
files, warm, rounds, floor = json.loads(sys.argv[1])
if floor:
    import pandas as pd

    def read(path):
        data = open(path, "rb").read()
        body = data[data.index(b"\nEND") + 4:].lstrip(b"\r\n")
        frame = pd.read_csv(io.BytesIO(body), sep=" ", header=None, engine="c")
        return [frame[0].to_numpy(), frame[1].to_numpy()]
else:
    import roadprofile as rp
    from roadprofile.io.opening import regular_file

    def read(path):
        return [p.elevation for p in rp.read_channels(regular_file(path)).values()]
for path in warm:
    read(path)
cpu, wall = [], []
for _ in range(rounds):
    c, w = time.process_time(), time.perf_counter()
    for path in files:
        read(path)
    cpu.append((time.process_time() - c) / len(files))
    wall.append((time.perf_counter() - w) / len(files))
check = hashlib.sha256(b"".join(a.tobytes() for a in read(files[0]))).hexdigest()
print(json.dumps({"cpu": cpu, "wall": wall, "check": check}))
'''


def run(src: Path | None, files: list[Path], warm: list[Path], rounds: int) -> dict:
    """One case in a fresh process: ours of `src` (None: the floor)."""
    argv = json.dumps([[str(f) for f in files], [str(f) for f in warm], rounds, src is None])
    path = [str(src)] if src is not None else []
    done = subprocess.run([sys.executable, "-c", CHILD, argv], capture_output=True, text=True,
                          env=python_env([*path, *sys.path]), check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--src", type=Path, action="append", default=[],
                        help="another checkout's src, read in the same rounds")
    parser.add_argument("--files", type=int, default=200, help="files timed")
    parser.add_argument("--warm", type=int, default=20, help="files read first, untimed")
    parser.add_argument("--rounds", type=int, default=5, help="rounds (fresh processes)")
    args = parse_args(parser, argv, "20 files, 2 rounds", files=20, warm=5, rounds=2)
    paths = bench_survey.network()
    warm, files = paths[: args.warm], paths[args.warm : args.warm + args.files]
    here = Path(__file__).resolve().parents[1] / "src"
    compile_sources(here, *args.src)
    cases = {"this checkout": here, **{f"--src {k}": s for k, s in enumerate(args.src)},
             "floor (pandas.read_csv)": None}
    results: dict[str, list[dict]] = {name: [] for name in cases}
    for _ in range(args.rounds):  # alternating: each case sees the same load
        for name, src in cases.items():
            results[name].append(run(src, files, warm, 1))
    print(f"read_channels of {len(files)} ERD files of 2 km (8,001 rows, 2 channels), warm, "
          f"{args.rounds} rounds, per file [ms]: best / median")
    floor = min(r["cpu"][0] for r in results["floor (pandas.read_csv)"])
    first = min(r["cpu"][0] for r in results["--src 0"]) if args.src else None
    checks = {r["check"] for name in cases if cases[name] is not None for r in results[name]}
    for name, runs in results.items():
        cpu = [r["cpu"][0] for r in runs]
        wall = [r["wall"][0] for r in runs]
        ratios = f"   {min(cpu) / floor:.2f}x the floor" if cases[name] is not None else ""
        if first is not None and cases[name] is not None and name != "--src 0":
            ratios += f", {min(cpu) / first:.2f}x --src 0"
        print(f"  {name:<26} CPU {1e3 * min(cpu):.3f} / {1e3 * statistics.median(cpu):.3f}"
              f"   wall {1e3 * min(wall):.3f} / {1e3 * statistics.median(wall):.3f}{ratios}")
    print(f"  the elevations of every checkout identical: {len(checks) == 1}")
    return exit_status(len(checks) == 1, args.quick)


if __name__ == "__main__":
    sys.exit(main())
