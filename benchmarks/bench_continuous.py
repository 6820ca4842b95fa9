"""Benchmark: rp.iri_continuous and rp.localized_roughness against a plain per-window loop.

Measures both on roads of 10 and 100 km at 0.25 m (400,000 samples at 100 km), the FHWA
25 ft (7.62 m) base length, then iri_continuous on 1000 km. The peers are what a script
without a moving sum does: the quarter car run once (the same `_run`), then a Python loop
that averages every window (plain ``sum`` and numpy ``mean``); they run on 2 and 4 km and
are scaled to 100 km (linear in N, shown by their own 2 and 4 km times). The cost of ours
as N grows tenfold must be about tenfold (O(N); from 10 to 100 km the arrays leave the CPU
cache, so 100 to 1000 km is the clean step). Goal: at most 0.5 s for 400k samples. Peak RSS
is this process's (``getrusage`` high-water mark) after each stage.

Run: ``python benchmarks/bench_continuous.py [--length 100000] [--peer-length 4000]``;
quick: ``python benchmarks/bench_continuous.py --quick`` (4 km, peers on 200 and 400 m).
"""

from __future__ import annotations

import argparse
import importlib
import warnings

import numpy as np
from _harness import RSS_SELF, format_time, measure, parse_args, peak_rss_mb, timing_table

import roadprofile as rp

QUARTERCAR = importlib.import_module("roadprofile.smoothness.quartercar")
DX_M = 0.25
BASE_M = 7.62
LENGTH_M = 100_000.0
GOAL_S = 0.5


def road(length: float, seed: int = 1) -> rp.Profile:
    with warnings.catch_warnings():  # at 0.25 m the ISO band is cut at 2 cycles/m: fine
        warnings.simplefilter("ignore")
        return rp.synthesize("B", length=length, dx=DX_M, seed=seed)


def per_window_loop(profile: rp.Profile) -> list[float]:
    """The same one-run quarter car, then every window's mean by a plain Python loop."""
    out, _ = QUARTERCAR.run(profile, speed_kmh=80.0)
    rectified = (np.abs(out) * 1000.0).tolist()
    m = int(np.floor(BASE_M / profile.dx + 0.5))
    return [sum(rectified[j : j + m]) / m for j in range(len(rectified) - m + 1)]


def per_window_numpy(profile: rp.Profile) -> list[float]:
    """As `per_window_loop`, each window's IRI as ``rectified[j:j+m].mean()`` (numpy)."""
    out, _ = QUARTERCAR.run(profile, speed_kmh=80.0)
    rectified = np.abs(out) * 1000.0
    m = int(np.floor(BASE_M / profile.dx + 0.5))
    return [float(rectified[j : j + m].mean()) for j in range(rectified.size - m + 1)]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--length", type=float, default=LENGTH_M, help="the long road [m]")
    parser.add_argument("--peer-length", type=float, default=4000.0, help="peers' road [m]")
    args = parse_args(parser, argv, "4 km; peers on 400 m", length=4000.0, peer_length=400.0)
    length = args.length
    print(f"Continuous IRI, base length {BASE_M} m, dx = {DX_M} m; best of repeated runs\n")
    at_import = peak_rss_mb()
    roads = {f"{length / 10_000:g} km": road(length / 10, seed=2),
             f"{length / 1000:g} km": road(length)}
    before = peak_rss_mb()
    threshold = "160 in/mi"
    rp.iri_continuous(next(iter(roads.values())))  # warm: the Golden Car's matrices are cached
    cont, lr = [], []
    for label, profile in roads.items():
        cont.append(measure(rp.iri_continuous, profile, base_length=BASE_M, repeats=5))
        lr.append(measure(
            rp.localized_roughness, profile, base_length=BASE_M, threshold=threshold, repeats=5
        ))
        timings = {
            "iri_continuous": cont[-1],
            "localized_roughness": lr[-1],
            "rp.iri (one run)": measure(rp.iri, profile, repeats=5),
        }
        timing_table(
            timings, "rp.iri (one run)", title=f"{label} road, {profile.n} samples",
            extra={"stretches": lambda name, t: len(t.result) if name == "localized_roughness"
                   else ""},
        ).print()
        print()
    scale = cont[1].best / cont[0].best, lr[1].best / lr[0].best
    print(f"N x 10 -> time x {scale[0]:.1f} (iri_continuous), x {scale[1]:.1f} "
          "(localized_roughness)")
    after_runs = peak_rss_mb()
    huge = road(10 * length, seed=5)
    t_huge = measure(rp.iri_continuous, huge, base_length=BASE_M, repeats=3).best
    print(f"{10 * length / 1000:g} km ({huge.n} samples): iri_continuous {format_time(t_huge)}, "
          f"x {t_huge / cont[1].best:.1f} the {length / 1000:g} km time for x 10 the samples")
    del huge

    t_cont, t_lr = cont[1].best, lr[1].best
    half, full = road(args.peer_length / 2, seed=3), road(args.peer_length, seed=4)
    ours = rp.iri_continuous(full, base_length=BASE_M).to_numpy()
    print(f"\nper-window peers (same one-run quarter car; {args.peer_length / 2000:g} km and "
          f"{args.peer_length / 1000:g} km, scaled to {length / 1000:g} km):")
    for name, peer in (("plain Python sum", per_window_loop), ("numpy mean", per_window_numpy)):
        t_half = measure(peer, half, repeats=1).best
        timing = measure(peer, full, repeats=1)
        error = np.abs(np.asarray(timing.result) - ours).max()
        scaled = timing.best * length / args.peer_length
        print(
            f"  {name:<17} {format_time(t_half)}, then {format_time(timing.best)} "
            f"(x {timing.best / t_half:.1f} for x 2); {length / 1000:g} km ~ "
            f"{format_time(scaled)} = {scaled / t_cont:.0f}x iri_continuous; "
            f"max difference {error:.1e} m/km"
        )
    verdict = "met" if max(t_cont, t_lr) <= GOAL_S else "MISSED"
    if length != LENGTH_M:
        verdict = f"not judged on {roads[f'{length / 1000:g} km'].n} samples"
    print(f"\ngoal <= {GOAL_S} s for 400k samples: {verdict} "
          f"(iri_continuous {t_cont:.3f} s, localized_roughness {t_lr:.3f} s)")
    print(f"{RSS_SELF}: {at_import:.0f} MiB after import, {before:.0f} MiB with the two roads, "
          f"{after_runs:.0f} MiB after their runs, {peak_rss_mb():.0f} MiB with "
          f"{10 * length / 1000:g} km")


if __name__ == "__main__":
    main()
