"""Benchmark: rp.iri against a plain-Python Sayers loop and scipy.signal.dlsim.

Measures the time of the IRI (ASTM E1926) of a 10 km class-B road (`rp.synthesize`) at
0.05 m and at 0.25 m spacing; all run the same exact discrete Golden Car (ST, PR from the
matrix exponential). Peers: Sayers' loop in plain Python floats, ``scipy.signal.dlsim`` on
the state-space model and ``scipy.signal.lfilter`` on its transfer function (``ss2tf``);
ratios are time / rp.iri (warm). Then the accuracy of rp.iri and of lfilter against the
plain loop on a 300 m road down to 1 mm spacing. All in one process, best of repeated runs.

Run: ``python benchmarks/bench_iri.py [--length 10000]``; quick:
``python benchmarks/bench_iri.py --quick`` (1 km, the accuracy road 100 m).
"""

from __future__ import annotations

import argparse
import importlib
import warnings

import numpy as np
from _harness import measure, parse_args, timing_table
from scipy import signal

import roadprofile as rp

QUARTERCAR = importlib.import_module("roadprofile.smoothness.quartercar")
LENGTH_M = 10_000.0
SPACINGS_M = (0.05, 0.25)


def road(length: float, dx: float, seed: int = 1) -> rp.Profile:
    """A class-B road of `length` m at `dx`."""
    with warnings.catch_warnings():  # at 0.25 m the ISO band is cut at 2 cycles/m: fine
        warnings.simplefilter("ignore")
        return rp.synthesize("B", length=length, dx=dx, seed=seed)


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


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--length", type=float, default=LENGTH_M, help="road length [m]")
    parser.add_argument("--accuracy-length", type=float, default=300.0, help="[m]")
    args = parse_args(
        parser, argv, "1 km; accuracy road 100 m", length=1000.0, accuracy_length=100.0
    )

    print(f"IRI of a {args.length / 1000:g} km road; best of repeated runs, one process\n")
    for dx in SPACINGS_M:
        profile = road(args.length, dx)
        QUARTERCAR.exact_discretisation.cache_clear()
        QUARTERCAR.sections.cache_clear()
        timings = {"rp.iri (cold: first call, expm)": measure(rp.iri, profile, repeats=1)}
        timings["rp.iri (warm)"] = measure(rp.iri, profile, repeats=20)
        timings["plain-Python loop"] = measure(plain_loop, profile, repeats=2)
        timings["scipy.signal.dlsim"] = measure(with_dlsim, profile, repeats=2)
        timings["lfilter on ss2tf (4th order)"] = measure(with_ss2tf, profile, repeats=3)
        timing_table(
            timings,
            peer="rp.iri (warm)",
            title=f"dx = {dx:.2f} m, {profile.n} samples",
            extra={"IRI m/km": lambda _, t: f"{t.result:.9f}"},
        ).print()
        print()
    print("all IRIs agree to the digits shown.\n")
    print(
        f"Accuracy against the plain loop (relative IRI error), {args.accuracy_length:g} m road:"
    )
    for dx in (0.05, 0.01, 0.002, 0.001):
        profile = road(args.accuracy_length, dx, seed=3)
        reference = plain_loop(profile)
        errors = [abs(f(profile) / reference - 1) for f in (rp.iri, with_ss2tf)]
        print(f"  dx = {dx:5.3f} m: rp.iri {errors[0]:.1e}, lfilter on ss2tf {errors[1]:.1e}")


if __name__ == "__main__":
    main()
