"""Speed and memory of rp.synthesize_sections and rp.add_event against rp.synthesize.

Measures, on 10 km at 0.05 m (200,001 samples): a road of 10 sections of 1 km and one of
100 sections of 100 m (`rp.synthesize_sections`, classes A-D in turn), and 100 haversine
events added to a 10 km road (`rp.add_event`). The peer is our own single-class generator,
`rp.synthesize`, on the same grid: a road of sections costs a synthesis per section over its
span (plus the transitions) and the cross-fades, so it should stay within a small factor of
one road of one class. Each case runs in a fresh child process, best of ``--repeats``; its
peak RSS is the child's own ``VmHWM``. Requirement checked: 10 sections in at most 3x the
time of one road. Exit status 1 if it is not met.

Run: ``python benchmarks/bench_sections.py [--repeats 5] [--length 10000]``; quick:
``python benchmarks/bench_sections.py --quick`` (1 km, one process per case, the
requirement shown but not judged).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))  # our package, also when it is not installed

from _harness import exit_status, measure_child, parse_args, timing_table  # noqa: E402

LENGTH_M, DX_M = 10_000.0, 0.05
MAX_RATIO = 3.0
PEER = "synthesize, 1 class (peer)"
SECTIONS = "synthesize_sections, 10 sections"
CASES = {
    PEER: "rp.synthesize('B', length=L, dx=DX, seed=1)",
    SECTIONS: (
        "rp.synthesize_sections([('ABCD'[i % 4], L / 10) for i in range(10)], dx=DX, seed=1)"
    ),
    "synthesize_sections, 100 sections": (
        "rp.synthesize_sections([('ABCD'[i % 4], L / 100) for i in range(100)], dx=DX, seed=1)"
    ),
    "add_event x 100": (
        "for i in range(100):\n"
        "    road = rp.add_event(road, 'haversine', at=(50.0 + 99.0 * i) * L / 1e4, height=0.02,"
        " length=0.5)"
    ),
}
CHILD = """
import time, warnings
warnings.simplefilter("ignore")  # 100 m sections: the band cut to what they resolve
import roadprofile as rp
from _harness import child_report
L, DX = {length!r}, {dx!r}
road = rp.synthesize("B", length=L, dx=DX, seed=2)
rp.synthesize_sections([("A", 100.0), ("B", 100.0)], dx=DX, seed=1)  # warm the imports
t0 = time.perf_counter()
{statement}
child_report(time.perf_counter() - t0)
"""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--length", type=float, default=LENGTH_M, help="road length [m]")
    args = parse_args(parser, argv, "1 km, one process per case", length=1000.0, repeats=1)
    started = time.perf_counter()
    results = {
        name: measure_child(
            [sys.executable, "-c", CHILD.format(length=args.length, dx=DX_M, statement=code)],
            repeats=args.repeats,
        )
        for name, code in CASES.items()
    }
    samples = int(round(args.length / DX_M)) + 1
    timing_table(
        results,
        PEER,
        title=f"{args.length / 1000:g} km at {DX_M:g} m ({samples:,} samples), "
        f"{args.repeats} fresh processes each",
    ).print()
    ratio = results[SECTIONS].best / results[PEER].best
    ok = ratio <= MAX_RATIO
    print(
        f"10 sections / one class: {ratio:.2f}x (required <= {MAX_RATIO:g}x)"
        + ("" if ok else "  FAIL")
    )
    print(f"({time.perf_counter() - started:.0f} s in all)")
    return exit_status(ok, args.quick)


if __name__ == "__main__":
    sys.exit(main())
