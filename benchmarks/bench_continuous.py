"""Benchmark: rp.iri_continuous and rp.localized_roughness against a plain per-window loop.

100 km at 0.25 m (400,000 samples), the FHWA 25 ft (7.62 m) base length. The peer is what a
script without a moving sum does: the quarter car run once (the same `_run`), then a Python
loop that averages every window; it runs on 4 km and is scaled by 25 (it is linear in N,
shown by its own 2 km and 4 km times). The cost of ours as N grows tenfold must be about
tenfold (O(N); from 10 to 100 km the arrays leave the CPU cache, so 100 to 1000 km
is the clean step). Peak RSS of the process via ``resource.getrusage``. Run:
``python benchmarks/bench_continuous.py``.
"""

from __future__ import annotations

import importlib
import resource
import sys
import time
import warnings

import numpy as np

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


def best_of(repeats: int, function, *args, **kwargs) -> tuple[float, object]:
    best, result = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function(*args, **kwargs)
        best = min(best, time.perf_counter() - start)
    return best, result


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


def peak_rss_mb() -> float:
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # kB on Linux, bytes on macOS
    return rss / (1024 * 1024 if sys.platform == "darwin" else 1024)


def main() -> None:
    print(f"Continuous IRI, base length {BASE_M} m, dx = {DX_M} m; best of repeated runs\n")
    at_import = peak_rss_mb()
    roads = {"10 km": road(LENGTH_M / 10, seed=2), "100 km": road(LENGTH_M)}
    before = peak_rss_mb()
    threshold = "160 in/mi"
    rp.iri_continuous(roads["10 km"])  # warm: the Golden Car's matrices are cached
    rows = []
    for label, profile in roads.items():
        t_cont, series = best_of(5, rp.iri_continuous, profile, base_length=BASE_M)
        t_lr, stretches = best_of(
            5, rp.localized_roughness, profile, base_length=BASE_M, threshold=threshold
        )
        t_iri, _ = best_of(5, rp.iri, profile)
        rows.append((label, profile.n, t_cont, t_lr, t_iri, len(stretches), series.size))
    header = (
        f"{'road':>7} {'samples':>8} {'iri_continuous':>15} {'localized_roughness':>20} "
        f"{'rp.iri (one run)':>17} {'stretches':>10}"
    )
    print(header)
    print("-" * len(header))
    for label, n, t_cont, t_lr, t_iri, count, _ in rows:
        print(
            f"{label:>7} {n:8d} {t_cont * 1e3:12.1f} ms {t_lr * 1e3:17.1f} ms "
            f"{t_iri * 1e3:14.1f} ms {count:10d}"
        )
    scale = rows[1][2] / rows[0][2], rows[1][3] / rows[0][3]
    print(
        f"\nN x 10 -> time x {scale[0]:.1f} (iri_continuous), x {scale[1]:.1f} "
        "(localized_roughness)"
    )
    after_runs = peak_rss_mb()
    huge = road(10 * LENGTH_M, seed=5)
    t_huge, _ = best_of(3, rp.iri_continuous, huge, base_length=BASE_M)
    print(
        f"1000 km ({huge.n} samples): iri_continuous {t_huge * 1e3:.0f} ms, "
        f"x {t_huge / rows[1][2]:.1f} the 100 km time for x 10 the samples"
    )
    del huge

    t_cont_100, t_lr_100 = rows[1][2], rows[1][3]
    two, four = road(2_000.0, seed=3), road(4_000.0, seed=4)
    ours_4 = rp.iri_continuous(four, base_length=BASE_M).to_numpy()
    print("\nper-window peers (same one-run quarter car; 2 km and 4 km, scaled to 100 km):")
    for name, peer in (("plain Python sum", per_window_loop), ("numpy mean", per_window_numpy)):
        t_2, _ = best_of(1, peer, two)
        t_4, values = best_of(1, peer, four)
        error = np.abs(np.asarray(values) - ours_4).max()
        t_100 = t_4 * LENGTH_M / 4_000.0
        print(
            f"  {name:<17} 2 km {t_2:.3f} s, 4 km {t_4:.3f} s (x {t_4 / t_2:.1f} for x 2); "
            f"100 km ~ {t_100:.1f} s = {t_100 / t_cont_100:.0f}x iri_continuous; "
            f"max difference {error:.1e} m/km"
        )
    verdict = "met" if max(t_cont_100, t_lr_100) <= GOAL_S else "MISSED"
    print(
        f"\ngoal <= {GOAL_S} s for 400k samples: {verdict} "
        f"(iri_continuous {t_cont_100:.3f} s, localized_roughness {t_lr_100:.3f} s)"
    )
    print(
        f"peak RSS: {at_import:.0f} MB after import, {before:.0f} MB with the 10 + 100 km roads, "
        f"{after_runs:.0f} MB after the 10 and 100 km runs, {peak_rss_mb():.0f} MB with 1000 km"
    )


if __name__ == "__main__":
    main()
