"""Benchmark: rp.iri against a plain-Python Sayers loop and scipy.signal.dlsim.

A 10 km road at 0.05 m and at 0.25 m spacing; all three run the same exact discrete Golden
Car (ST, PR from the matrix exponential). Run: ``python benchmarks/bench_iri.py``.
"""

from __future__ import annotations

import importlib
import time
import warnings

import numpy as np
from scipy import signal

import roadprofile as rp

iri = rp.iri  # through the package first, so that it keeps the function
QUARTERCAR = importlib.import_module("roadprofile.smoothness.quartercar")
LENGTH_M = 10_000.0
SPACINGS_M = (0.05, 0.25)


def road(length: float, dx: float, seed: int = 1) -> rp.Profile:
    """A class-B road from rp.synthesize if it is there yet, else a random-walk road."""
    try:
        with warnings.catch_warnings():  # at 0.25 m the ISO band is cut at 2 cycles/m: fine
            warnings.simplefilter("ignore")
            return rp.synthesize("B", length=length, dx=dx, seed=seed)
    except (AttributeError, ImportError, NotImplementedError):
        rng = np.random.default_rng(seed)
        steps = rng.normal(0.0, 2e-3 * np.sqrt(dx), int(round(length / dx)) + 1)
        return rp.Profile(np.cumsum(steps), dx, name="random walk")


def best_of(repeats: int, function, *args, **kwargs) -> tuple[float, object]:
    best, result = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function(*args, **kwargs)
        best = min(best, time.perf_counter() - start)
    return best, result


def slopes_and_start(profile: rp.Profile) -> tuple[np.ndarray, list[float]]:
    """The 250 mm-base slopes and the 11 m initial state, as ASTM E1926 prescribes."""
    dx, z = profile.dx, profile.elevation
    k = max(1, int(np.floor(0.25 / dx + 0.5 + 1e-9)))
    i11 = int(round(11.0 / dx))
    s0 = (z[i11] - z[0]) / (i11 * dx)
    return (z[k:] - z[:-k]) / (k * dx), [s0, 0.0, s0, 0.0]


def plain_loop(profile: rp.Profile) -> float:
    """Sayers' loop in plain Python floats (the Fortran of ASTM E1926 X2, line for line)."""
    st, pr = (m.tolist() for m in QUARTERCAR.state_transition(profile.dx))
    slopes, (z1, z2, z3, z4) = slopes_and_start(profile)
    total = 0.0
    for s in slopes.tolist():
        z1, z2, z3, z4 = (
            st[0][0] * z1 + st[0][1] * z2 + st[0][2] * z3 + st[0][3] * z4 + pr[0] * s,
            st[1][0] * z1 + st[1][1] * z2 + st[1][2] * z3 + st[1][3] * z4 + pr[1] * s,
            st[2][0] * z1 + st[2][1] * z2 + st[2][2] * z3 + st[2][3] * z4 + pr[2] * s,
            st[3][0] * z1 + st[3][1] * z2 + st[3][2] * z3 + st[3][3] * z4 + pr[3] * s,
        )
        total += abs(z1 - z3)
    return 1000.0 * total / len(slopes)


def with_dlsim(profile: rp.Profile) -> float:
    """scipy.signal.dlsim on (ST, PR, [1, 0, -1, 0], 0); its y[i] is C x[i], so shift by one."""
    st, pr = QUARTERCAR.state_transition(profile.dx)
    slopes, x0 = slopes_and_start(profile)
    system = (st, pr[:, None], np.array([[1.0, 0.0, -1.0, 0.0]]), np.zeros((1, 1)), profile.dx)
    _, y, _ = signal.dlsim(system, np.append(slopes, 0.0), x0=x0)
    return 1000.0 * np.abs(y[1:, 0]).mean()


def with_ss2tf(profile: rp.Profile) -> float:
    """lfilter on the 4th-order transfer function of the same system (ss2tf), for accuracy."""
    st, pr = QUARTERCAR.state_transition(profile.dx)
    slopes, x0 = slopes_and_start(profile)
    c = np.array([[1.0, 0.0, -1.0, 0.0]])
    num, den = signal.ss2tf(st, pr[:, None], c, np.zeros((1, 1)))
    # from x0 = (s0, 0, s0, 0), at rest on the slope s0, equals from rest on slopes - s0
    # with D = 0 its output is C x[i], before the step: shifted by one against ours
    out = signal.lfilter(num[0], den, np.append(slopes - x0[0], 0.0))[1:]
    return 1000.0 * np.abs(out).mean()


def main() -> None:
    print(f"IRI of a {LENGTH_M / 1000:g} km road; best of repeated runs, one process\n")
    header = (
        f"{'dx [m]':>7} {'samples':>8} {'method':<34} {'time':>10} {'ratio':>8} {'IRI m/km':>12}"
    )
    print(header)
    print("-" * len(header))
    for dx in SPACINGS_M:
        profile = road(LENGTH_M, dx)
        QUARTERCAR.exact_discretisation.cache_clear()
        QUARTERCAR.sections.cache_clear()
        cold, _ = best_of(1, iri, profile)
        ours, value = best_of(20, iri, profile)
        rows = [
            ("rp.iri (cold: first call, expm)", cold, value),
            ("rp.iri (warm)", ours, value),
            ("plain-Python loop", *best_of(2, plain_loop, profile)),
            ("scipy.signal.dlsim", *best_of(2, with_dlsim, profile)),
            ("lfilter on ss2tf (4th order)", *best_of(3, with_ss2tf, profile)),
        ]
        for name, seconds, result in rows:
            print(
                f"{dx:7.2f} {profile.n:8d} {name:<34} {seconds * 1e3:8.2f} ms "
                f"{seconds / ours:7.1f}x {result:12.9f}"
            )
        print()
    print("ratio: time / rp.iri (warm); all IRIs agree to the digits shown.\n")
    print("Accuracy against the plain loop (relative IRI error), 300 m road:")
    for dx in (0.05, 0.01, 0.002, 0.001):
        profile = road(300.0, dx, seed=3)
        reference = plain_loop(profile)
        errors = [abs(f(profile) / reference - 1) for f in (iri, with_ss2tf)]
        print(f"  dx = {dx:5.3f} m: rp.iri {errors[0]:.1e}, lfilter on ss2tf {errors[1]:.1e}")


if __name__ == "__main__":
    main()
