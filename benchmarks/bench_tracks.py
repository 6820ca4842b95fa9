"""Benchmark: two correlated tracks and Laplace roads against one Gaussian track.

Run: ``python benchmarks/bench_tracks.py [--length M] [--dx M] [--rounds R]``; quick:
``python benchmarks/bench_tracks.py --quick`` (1 km, 3 rounds, the requirements shown but
not judged).

Measures the time and peak RSS of making roads. Requirements (issue 11): two correlated
tracks (`rp.synthesize_tracks`, isotropic coherence) of 10 km at 0.05 m in at most 2x the
time of one track (`rp.synthesize`, the same class and grid); the Laplace road
(`rp.synthesize(..., distribution="laplace")`) in at most 3x. The comparison needs no
package from PyPI: the peers are our own single track and the shortest numpy/scipy code for
the same 2x2 cross-spectral matrix (complex Gaussian coefficients through its Cholesky
factor, two inverse FFTs: random amplitudes, so each track's PSD holds on average only),
written here.

The machine this runs on may be shared, so the cases are timed round-robin in one
process (``--rounds`` rounds, every case once per round, after a warm-up call), by wall
clock and by CPU time (``time.process_time``); the best of the rounds is printed for
both, and the requirements are judged on the CPU times (on a loaded machine the wall
time of the longer case is preempted more often). The peak RSS of each case is the own
``VmHWM`` of a fresh subprocess that makes the road once, next to that of a subprocess
that imports and makes nothing. Exit status 1 if a requirement is not met.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from _harness import child_report, exit_status, measure_child, round_robin, timing_table

ROOT = Path(__file__).resolve().parents[1]
LIMITS = {"tracks": 2.0, "laplace": 3.0}

CASES = {
    "baseline": "nothing (imports only)",
    "one": "rp.synthesize, one Gaussian track",
    "tracks": "rp.synthesize_tracks, two tracks, isotropic",
    "tracks-ammon": "rp.synthesize_tracks, two tracks, Ammon",
    "laplace": "rp.synthesize, Laplace, kurtosis 1",
    "laplace-tracks": "rp.synthesize_tracks, Laplace, kurtosis 1",
    "numpy-cholesky": "numpy/scipy peer: Cholesky of the 2x2 matrix, two irfft",
}


def _numpy_peer(length: float, dx: float, seed: int):
    """Two tracks with S [[1, g], [g, 1]] by the textbook route (not our method)."""
    import numpy as np
    from scipy import fft, special

    count = int(length / dx) + 1
    n = np.arange(count // 2 + 1) / (count * dx)
    band = (n >= 0.011) & (n <= 2.83)
    psd = np.where(band, 64e-6 * (np.maximum(n, 1e-12) / 0.1) ** -2.0, 0.0)
    z = 2 * np.pi * n * 1.5
    gamma = np.where(z > 0, z * special.k1(np.maximum(z, 1e-300)), 1.0)
    rng = np.random.default_rng(seed)
    xi = (rng.standard_normal((2, n.size)) + 1j * rng.standard_normal((2, n.size))) / np.sqrt(2)
    scale = np.sqrt(psd * count / (2 * dx))
    left = scale * xi[0]
    right = scale * (gamma * xi[0] + np.sqrt(1 - gamma**2) * xi[1])
    return fft.irfft(np.stack([left, right]), n=count, axis=-1)


def _calls(length: float, dx: float) -> dict:
    sys.path.insert(0, str(ROOT / "src"))
    import roadprofile as rp

    return {
        "baseline": lambda: None,
        "one": lambda: rp.synthesize("B", length=length, dx=dx, seed=1),
        "tracks": lambda: rp.synthesize_tracks("B", length=length, dx=dx, seed=1),
        "tracks-ammon": lambda: rp.synthesize_tracks(
            "B", length=length, dx=dx, seed=1, coherence="ammon"
        ),
        "laplace": lambda: rp.synthesize(
            "B", length=length, dx=dx, seed=1, distribution="laplace", kurtosis=1.0
        ),
        "laplace-tracks": lambda: rp.synthesize_tracks(
            "B", length=length, dx=dx, seed=1, distribution="laplace", kurtosis=1.0
        ),
        "numpy-cholesky": lambda: _numpy_peer(length, dx, 1),
    }


def _child(kind: str, length: float, dx: float) -> None:
    """In a fresh process: make the road once, report its time and peak RSS."""
    call = _calls(length, dx)[kind]
    wall, cpu = time.perf_counter(), time.process_time()
    call()
    child_report(time.perf_counter() - wall, time.process_time() - cpu)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--length", type=float, default=10_000.0)
    parser.add_argument("--dx", type=float, default=0.05)
    parser.add_argument("--rounds", type=int, default=30)
    parser.add_argument("--quick", action="store_true", help="1 km, 3 rounds")
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        kind, length, dx = args.child
        _child(kind, float(length), float(dx))
        return 0

    if args.quick:
        args.length, args.rounds = 1000.0, 3
    samples = int(args.length / args.dx) + 1
    print(
        f"class B, {args.length / 1000:g} km at dx = {args.dx:g} m ({samples:,} samples), "
        f"best of {args.rounds} round-robin rounds; peak RSS of a fresh process each"
    )
    times = round_robin(_calls(args.length, args.dx), args.rounds)  # warm-up: FFT plans
    for kind, timing in times.items():
        child = [sys.executable, __file__, "--child", kind, str(args.length), str(args.dx)]
        rss = measure_child(child, repeats=1)
        timing.rss_mb, timing.rss_source = rss.rss_mb, rss.rss_source
    timing_table(
        {CASES[kind]: timing for kind, timing in times.items()}, CASES["one"], cpu=True,
        median=False, peer_label="one",
    ).print()
    ok = True
    for kind, limit in LIMITS.items():
        cpu_ratio = times[kind].best_cpu / times["one"].best_cpu
        wall_ratio = times[kind].best / times["one"].best
        verdict = "ok" if cpu_ratio <= limit else "FAIL"
        print(
            f"requirement: {CASES[kind]} <= {limit:g}x one track: {cpu_ratio:.2f}x CPU "
            f"({wall_ratio:.2f}x wall) {verdict}"
        )
        ok &= cpu_ratio <= limit
    peer = times["numpy-cholesky"].best_cpu
    print(f"two tracks / the numpy Cholesky peer (CPU): {times['tracks'].best_cpu / peer:.2f}x")
    return exit_status(ok, args.quick)


if __name__ == "__main__":
    sys.exit(main())
