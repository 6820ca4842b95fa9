"""Bias and coverage of rp.iso8608.fit on exact power-law roads from three generators.

Run: ``python benchmarks/bench_fit_bias.py [--seeds 40] [--peer-venv DIR] [--no-peer]``;
quick: ``python benchmarks/bench_fit_bias.py --quick`` (5 seeds, no PyPI peer,
the requirement shown but not judged).

It measures accuracy, not time: the peers are the two other generators below.

Roads of 1 km at 0.1 m with Gd(n0) = 64e-6 m^3 (class B), w = 2, made by three independent
generators, each with exact harmonic amplitudes and uniform random phases:

- ours: ``rp.synthesize`` (band 0.011-2.83 cycles/m, inverse real FFT on the profile's grid);
- VBI-2D (D. Cantero, github.com/DanielCanteroNTNU/VBI-2D, Functions/B21_ISO_Profile.m,
  GPL-3.0): its method re-implemented here in a few numpy lines (not its code): the
  two-sided PSD on an FFT grid of the next power of two above the profile's samples,
  magnitudes ``sqrt(Gd/2 N/dx)`` between its default band limits 0.01 and 4 cycles/m,
  random phases, an inverse FFT and the first samples kept;
- PyPI ``roadprofile`` 1.0.4 (``RoadProfile(Gdn0).generate``: L/dx/2 sinusoids evenly
  spaced over 0.0078-4 cycles/m, after Da Silva 2004), run in its own virtual environment
  (its import name clashes with ours), as benchmarks/bench_synthesis.py does.

For each, the mean of fitted/true Gd(n0) with its standard error and the coverage of the
95 % interval, for the default fit (one-third octave band means) and ``fraction=None``.
Requirement checked: the default fit's bias under 1 % for every generator. Exit status 1
if it is not met.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))  # our package, also when it is not installed
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import Table, exit_status, parse_args  # noqa: E402
from bench_synthesis import DEFAULT_VENV, peer_python  # noqa: E402

import roadprofile as rp  # noqa: E402

GD_N0, W, LENGTH, DX = 64e-6, 2.0, 1000.0, 0.1
MAX_BIAS = 0.01

PEER_SCRIPT = """
import sys, numpy as np
from roadprofile import RoadProfile
out = []
for seed in range({seeds}):
    np.random.seed(seed)
    out.append(RoadProfile({gd_n0!r}).generate(L={length!r}, dx={dx!r}).profile)
np.save(sys.argv[1], np.array(out))
"""


def ours(seed: int) -> np.ndarray:
    return rp.synthesize(gd_n0=GD_N0, w=W, length=LENGTH, dx=DX, seed=seed).elevation


def vbi2d(seed: int, n_min: float = 0.01, n_max: float = 4.0) -> np.ndarray:
    """VBI-2D's ISO 8608 generator (B21_ISO_Profile.m), its method in numpy."""
    samples = int(round(LENGTH / DX)) + 1
    size = 1 << int(np.ceil(np.log2(samples)))  # MATLAB's 2^nextpow2
    n = np.arange(size // 2 + 1) / (size * DX)
    inside = (n >= n_min) & (n <= n_max) & (n > 0)
    gd = np.where(inside, GD_N0 * (np.where(inside, n, 1.0) / 0.1) ** -W, 0.0)
    gd[-1] = 0.0  # no Nyquist term
    magnitude = np.sqrt(gd / 2.0 * size / DX)  # of the two-sided coefficients
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, n.size)
    # MATLAB's ifft (1/N) of the Hermitian spectrum is irfft of its one-sided half
    return np.fft.irfft(magnitude * np.exp(1j * phase), n=size)[:samples]


def peer_roads(seeds: int, venv: Path) -> np.ndarray | None:
    python = peer_python(venv)
    if python is None:
        return None
    script = PEER_SCRIPT.format(seeds=seeds, gd_n0=GD_N0, length=LENGTH, dx=DX)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "roads.npy"
        subprocess.run([str(python), "-c", script, str(path)], check=True, cwd=tmp)
        return np.load(path)


def summary(roads: list[np.ndarray], **options) -> tuple[float, float, float]:
    """(mean ratio - 1, its standard error, coverage of the 95 % interval)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fits = [rp.iso8608.fit(rp.Profile(z, DX), **options) for z in roads]
    ratio = np.array([f.gd_n0 for f in fits]) / GD_N0
    covered = np.mean([f.gd_n0_ci[0] < GD_N0 < f.gd_n0_ci[1] for f in fits])
    return ratio.mean() - 1.0, ratio.std(ddof=1) / np.sqrt(ratio.size), covered


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=40)
    parser.add_argument("--peer-venv", type=Path, default=DEFAULT_VENV)
    parser.add_argument("--no-peer", action="store_true", help="skip PyPI roadprofile")
    args = parse_args(parser, argv, "5 seeds, no PyPI peer", seeds=5, no_peer=True)

    generators = {
        "ours (rp.synthesize)": [ours(s) for s in range(args.seeds)],
        "VBI-2D (numpy port)": [vbi2d(s) for s in range(args.seeds)],
    }
    if not args.no_peer:
        peer = peer_roads(args.seeds, args.peer_venv)
        if peer is None:
            print("PyPI roadprofile: not available (no venv), skipped")
        else:
            generators["PyPI roadprofile 1.0.4"] = list(peer)
    table = Table(
        "generator", "fit", "fitted/true - 1", "(standard error)", "95 % coverage",
        title=f"{args.seeds} roads of {LENGTH:g} m at {DX:g} m each, Gd(n0) = {GD_N0:g} m^3, "
        f"w = {W:g}",
    )
    failed = False
    for name, roads in generators.items():
        for label, options in (("default", {}), ("fraction=None", {"fraction": None})):
            bias, error, covered = summary(roads, **options)
            table.add(name, label, f"{bias:+.2%}", f"({error:.2%})", f"{covered:.1%}")
            failed |= label == "default" and abs(bias) >= MAX_BIAS
    table.print()
    print("requirement (default bias < 1 %):", "FAILED" if failed else "met")
    return exit_status(not failed, args.quick, f"not judged on {args.seeds} seeds")


if __name__ == "__main__":
    raise SystemExit(main())
