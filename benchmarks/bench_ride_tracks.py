"""Benchmark: vehicle.sweep of a two-track road against one track, and against scipy.signal.lsim.

Measures `vehicle.sweep` of the half car on two class-B tracks (two seeds) of ``--length`` m
(default 10 km) at 0.05 m, at the paper's six speeds 20-120 km/h. A two-track sweep runs the
half car on each track in turn, so its time should be twice one track's and its peak memory
that of one track (each speed's response is reduced to its row and dropped). The peer is
``scipy.signal.lsim`` on the car's state-space model, the road inputs on the same output
grid, for both tracks and every speed (timed on the first ``--lsim-length`` m of each ride
and scaled to the whole, as bench_simulate does). Times are the best of ``--repeats`` runs
in this process (the machine may be shared); peak memory is tracemalloc's peak of one call
(numpy's buffers included), beside this process's peak RSS (getrusage high-water mark).

Run: ``python benchmarks/bench_ride_tracks.py [--length 10000] [--repeats 3]
[--lsim-length 500]``; quick: ``python benchmarks/bench_ride_tracks.py --quick`` (500 m,
one run, lsim on 100 m).
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np
from _harness import RSS_SELF, compare, measure, parse_args, peak_rss_mb
from scipy import signal

import roadprofile as rp
import vehicle
from vehicle.sweep import SPEEDS_KMH


def measured(repeats: int, function, *args):
    """(best seconds, tracemalloc peak bytes of one more call, result)."""
    timing = measure(function, *args, repeats=repeats)
    tracemalloc.start()
    function(*args)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return timing.best, peak, timing.result


def lsim_seconds(car, tracks, piece_m: float) -> float:
    """lsim over the first `piece_m` of each track at each speed, scaled to the whole rides."""
    model = car.state_space()
    system = signal.StateSpace(*model)
    total = 0.0
    for track in tracks:
        short = track.segment(track.start, min(track.start + piece_m, track.end))
        for speed in SPEEDS_KMH:
            whole = vehicle.simulate(car, track, speed)
            frame = vehicle.simulate(car, short, speed)
            road = frame[["front_road_m", "rear_road_m"]].to_numpy()
            inputs = np.column_stack([road, np.gradient(road, frame.index.to_numpy(), axis=0)])
            x0 = -np.linalg.solve(model.A, model.B[:, :2] @ inputs[0, :2])
            start = time.perf_counter()
            signal.lsim(system, inputs, frame.index.to_numpy(), X0=x0)
            total += (time.perf_counter() - start) * len(whole) / len(frame)
    return total


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--length", type=float, default=10_000.0, help="track length [m]")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs of each sweep")
    parser.add_argument("--lsim-length", type=float, default=500.0, help="lsim piece [m]")
    options = parse_args(
        parser, argv, "500 m, one run, lsim on 100 m", length=500.0, repeats=1, lsim_length=100.0
    )

    car = vehicle.HalfCar()
    tracks = tuple(
        rp.synthesize("B", length=options.length, dx=0.05, seed=seed) for seed in (1, 2)
    )
    print(f"tracks: 2 x {tracks[0]!r}; speeds {SPEEDS_KMH} km/h")
    one, one_peak, _ = measured(options.repeats, vehicle.sweep, car, tracks[0])
    two, two_peak, table = measured(options.repeats, vehicle.sweep, car, tracks)
    assert list(table.index.names) == ["track", "speed_kmh"]
    print(f"sweep, one track     {one:8.2f} s   peak {one_peak / 2**20:7.1f} MiB")
    print(f"sweep, two tracks    {two:8.2f} s   peak {two_peak / 2**20:7.1f} MiB")
    print(f"two / one            {two / one:8.2f}     peak {two_peak / one_peak:7.2f}")
    peer = lsim_seconds(car, tracks, options.lsim_length)
    print(f"scipy.signal.lsim    {peer:8.2f} s   (both tracks, every speed, scaled)")
    print(compare("two-track sweep", two, "scipy.signal.lsim", peer))
    print(f"{RSS_SELF}: {peak_rss_mb():.1f} MiB")


if __name__ == "__main__":
    main()
