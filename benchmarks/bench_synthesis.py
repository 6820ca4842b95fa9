"""Speed of rp.synthesize against the PyPI package roadprofile 1.0.4 (the direct peer).

Measures `rp.synthesize` of a class-B road at 0.05 m, 1 km and 10 km, by inverse FFT and by
summed sines, best of repeated runs in this process after a warm-up. The peer,
``RoadProfile().get_profile_by_class`` of PyPI ``roadprofile`` 1.0.4, on 1 km: its import
name clashes with ours, so it runs in its own virtual environment (created with pip if
missing), timed inside the subprocess. Requirements checked: the 10 km road in at most
30 ms, and at least 1000x the peer's speed at 1 km. Exit status 1 if one is not met.

Run: ``python benchmarks/bench_synthesis.py [--peer-venv DIR] [--no-peer] [--peer-repeat 3]``;
quick: ``python benchmarks/bench_synthesis.py --quick`` (no peer, 3 runs of each,
requirements shown but not judged).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))  # our package, also when it is not installed

from _harness import Table, compare, format_time, measure, parse_args  # noqa: E402

import roadprofile as rp  # noqa: E402

PEER = "roadprofile==1.0.4"
DEFAULT_VENV = Path(os.environ.get("ROADPROFILE_PEER_VENV", "/tmp/peer-venv"))
MAX_10KM_S = 0.030
MIN_RATIO = 1000.0

# The peer: RoadProfile().get_profile_by_class(class, L, dx) sums its sinusoids point by
# point (O(N^2) for N samples); it seeds numpy's global generator. Timed inside the process.
PEER_SCRIPT = """
import time, numpy as np
from roadprofile import RoadProfile
best = float("inf")
for _ in range({repeat}):
    np.random.seed(1)
    t0 = time.perf_counter()
    road = RoadProfile().get_profile_by_class("B", L={length}, dx={dx})
    best = min(best, time.perf_counter() - t0)
print(len(road.x), best)
"""


def peer_python(venv: Path) -> Path | None:
    """The peer venv's interpreter, creating the venv if missing; None if impossible."""
    python = venv / "bin" / "python"
    if python.exists():
        return python
    print(f"peer: creating {venv} and installing {PEER} ...", flush=True)
    try:
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(python), "-m", "pip", "install", "-q", PEER], check=True, timeout=600)
    except (OSError, subprocess.SubprocessError) as exc:
        print(f"peer: skipped, could not install {PEER} into {venv}: {exc}")
        return None
    return python


def time_peer(python: Path, length: float, dx: float, repeat: int) -> tuple[int, float] | None:
    """(samples, best seconds) of the peer for one class-B road, or None on failure."""
    script = PEER_SCRIPT.format(repeat=repeat, length=length, dx=dx)
    with tempfile.TemporaryDirectory() as workdir:  # -I and a clean cwd: never our package
        result = subprocess.run(
            [str(python), "-I", "-c", script], cwd=workdir, capture_output=True, text=True
        )
    if result.returncode != 0:
        print(f"peer: skipped, it failed:\n{result.stderr.strip()}")
        return None
    samples, seconds = result.stdout.split()
    return int(samples), float(seconds)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--peer-venv", type=Path, default=DEFAULT_VENV)
    parser.add_argument("--no-peer", action="store_true", help="time ours only")
    parser.add_argument("--peer-repeat", type=int, default=3)
    args = parse_args(parser, argv, "no peer, 3 runs of each", no_peer=True)

    def road(length: float, method: str = "ifft"):
        return rp.synthesize("B", length=length, dx=0.05, seed=1, method=method)

    def runs(count: int) -> int:
        return min(count, 3) if args.quick else count

    road(1000.0), road(10_000.0)  # warm up (imports, FFT plans)
    ifft_1km = measure(road, 1000.0, repeats=runs(50))
    ifft_10km = measure(road, 10_000.0, repeats=runs(20))
    sines = measure(road, 1000.0, "sines", repeats=runs(5))
    ours_1km, ours_10km, sines_1km = ifft_1km.best, ifft_10km.best, sines.best
    table = Table(
        "case", "best", "median", "runs",
        title="roadprofile-lab rp.synthesize, class B, dx = 0.05 m",
    )
    for name, timing in (
        ("1 km  (20,001 samples),  ifft", ifft_1km),
        ("1 km  (20,001 samples),  sines", sines),
        ("10 km (200,001 samples), ifft (limit 30 ms)", ifft_10km),
    ):
        table.add(name, format_time(timing.best), format_time(timing.median), len(timing.wall))
    table.print()
    ok = ours_10km <= MAX_10KM_S
    if not ok:
        print(f"  FAIL: 10 km takes {ours_10km * 1e3:.1f} ms > {MAX_10KM_S * 1e3:.0f} ms")
    if args.quick:
        print("quick: requirements not judged (exit status 0)")
        return 0
    if args.no_peer:
        return 0 if ok else 1
    python = peer_python(args.peer_venv)
    peer = time_peer(python, 1000.0, 0.05, args.peer_repeat) if python else None
    if peer is None:
        return 0 if ok else 1
    samples, peer_1km = peer
    ratio = peer_1km / ours_1km
    print(f"peer {PEER} RoadProfile.get_profile_by_class, class B, dx = 0.05 m")
    best = f"best of {args.peer_repeat}"
    print(f"  1 km  ({samples:,} samples):         {peer_1km * 1e3:9.1f} ms ({best})")
    print(f"at 1 km: {compare('ours (ifft)', ours_1km, 'peer', peer_1km)} (required >= 1000x)")
    print("at 1 km: " + compare("ours (sines)", sines_1km, "peer", peer_1km))
    if ratio < MIN_RATIO:
        print(f"  FAIL: {ratio:.0f}x < {MIN_RATIO:.0f}x")
        ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
