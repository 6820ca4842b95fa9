"""Benchmark: the ISO 8608 fit per 1 km window at 0.25 m, numpy IRLS against statsmodels' GLM.

Run: ``python benchmarks/bench_fit.py [--windows 20] [--rounds 7]``; quick:
``python benchmarks/bench_fit.py --quick`` (4 windows, 3 rounds, the requirement shown but
not judged).

A class-B road (`rp.synthesize`) of ``--windows`` km at 0.25 m is cut into 1 km windows as
``roadprofile survey`` cuts its class windows (`Profile.segment`, the band up to the
Nyquist frequency, 2 cycles/m). Each case fits every window; the times printed are per
window. ``rp.iso8608.fit`` runs its gamma GLMs in numpy (`roadprofile.iso8608.irls`): the
level at a fixed w in closed form, the rest by IRLS; ``fitting.statsmodels_fit`` is the
same fit on statsmodels' GLM, the reference it must equal. Both are timed on the windows'
PSDs (the fit alone) for the three paths (w = 2, w fitted, raw values), and on the
profile windows (the PSD, ``rp.psd`` with linear detrending, and the fit: what the survey
pays per window), with ``rp.psd`` alone beside them.

The machine may be shared: the cases run round-robin in one process (every case once per
round, after a warm-up), best and median of the rounds, wall and CPU time. The ratio
column is each case's best CPU time over the numpy fit's of the same path. Peak RSS is this
process's high-water mark. Requirement (issue 19, goal 2): the default fit (w = 2) of a
window's PSD by numpy at most 0.5 ms, and its Gd(n0), w and intervals equal to
statsmodels' within 1e-10 relative on every window. Exit status 1 if not met.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))  # ours, uninstalled
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _harness import (  # noqa: E402
    RSS_SELF,
    exit_status,
    parse_args,
    peak_rss_mb,
    round_robin,
    timing_table,
)

import roadprofile as rp  # noqa: E402

FITTING = importlib.import_module("roadprofile.iso8608.fitting")
DX_M, WINDOW_M = 0.25, 1000.0
BAND = (0.011, min(2.83, 0.5 / DX_M))
MAX_MS = 0.5
TOLERANCE = 1e-10
PATHS = {"w = 2": {}, "w fitted": {"w": None}, "raw values": {"fraction": None}}


def windows(count: int) -> list[rp.Profile]:
    """`count` windows of 1 km of one class-B road at 0.25 m."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # 0.25 m does not reach 2.83 cycles/m: known
        road = rp.synthesize("B", length=count * WINDOW_M, dx=DX_M, seed=19)
    return [road.segment(j * WINDOW_M, (j + 1) * WINDOW_M) for j in range(count)]


def numbers(result) -> np.ndarray:
    return np.array([result.gd_n0, result.w, *result.gd_n0_ci, *(result.w_ci or (1.0, 1.0))])


def glm_table(spectrum, rounds: int):
    """One GLM (w = 2: the level alone) on one window's band means, four ways."""
    from statsmodels.genmod import families
    from statsmodels.genmod.generalized_linear_model import GLM

    estimation = importlib.import_module("roadprofile.iso8608.estimation")
    regression = importlib.import_module("roadprofile.iso8608.regression")
    estimator = estimation.estimator_of(spectrum)
    bands = estimation.BandMeans(spectrum, BAND, 3, estimator, BAND, 2.0)
    y, offset = bands.y, bands.log_model(2.0)
    exog = np.ones((y.size, 1))
    start = [np.log(np.mean(y / np.exp(offset)))]
    family = families.Gamma(link=families.links.Log())
    built = GLM(y, exog, family=family, offset=offset)
    irls = importlib.import_module("roadprofile.iso8608.irls")
    calls = {
        "numpy closed form (irls.gamma_log_level)": lambda: regression.numpy_glm(
            y, exog, offset=offset, start_params=start
        ),
        "numpy IRLS (irls.gamma_log_irls)": lambda: irls.gamma_log_irls(
            y, exog, offset=offset, start_params=start
        ),
        "statsmodels GLM(...).fit": lambda: regression.statsmodels_glm(
            y, exog, offset=offset, start_params=start
        ),
        "statsmodels GLM(...) alone (model set-up)": lambda: GLM(
            y, exog, family=family, offset=offset
        ),
        "statsmodels .fit of a model built once": lambda: built.fit(
            start_params=start, scale="X2"
        ),
    }
    timings = round_robin({k: _repeat(c, 50) for k, c in calls.items()}, rounds)
    for t in timings.values():
        t.wall = [s / 50 for s in t.wall]
        t.cpu = [s / 50 for s in t.cpu]
    return timing_table(
        timings,
        peer="numpy closed form (irls.gamma_log_level)",
        peer_label="numpy level",
        cpu=True,
        title=f"\none GLM on the {y.size} band means of a window (w = 2), per call",
    )


def _repeat(call, times: int):
    return lambda: [call() for _ in range(times)][-1]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--windows", type=int, default=20, help="1 km windows")
    parser.add_argument("--rounds", type=int, default=7)
    args = parse_args(parser, argv, "4 windows, 3 rounds", windows=4, rounds=3)

    profiles = windows(args.windows)
    spectra = [rp.psd(p, detrend="linear") for p in profiles]
    engines = {"numpy": rp.iso8608.fit, "statsmodels": FITTING.statsmodels_fit}

    def fit_all(fit, data, options):
        return lambda: [fit(d, band=BAND, **options) for d in data]

    calls = {}
    for path, options in PATHS.items():
        for engine, fit in engines.items():
            calls[f"{path}, {engine}"] = fit_all(fit, spectra, options)
    for engine, fit in engines.items():
        calls[f"w = 2 of the profile (PSD + fit), {engine}"] = fit_all(fit, profiles, {})
    calls["rp.psd alone (linear detrend)"] = lambda: [
        rp.psd(p, detrend="linear") for p in profiles
    ]
    timings = round_robin(calls, args.rounds)
    for t in timings.values():  # per window
        t.wall = [s / args.windows for s in t.wall]
        t.cpu = [s / args.windows for s in t.cpu]
    rss = peak_rss_mb()
    for t in timings.values():
        t.rss_mb, t.rss_source = rss, RSS_SELF

    worst = 0.0
    for path in PATHS:
        fast = timings[f"{path}, numpy"].result
        reference = timings[f"{path}, statsmodels"].result
        for a, b in zip(fast, reference, strict=True):
            worst = max(worst, float(np.max(np.abs(numbers(a) / numbers(b) - 1.0))))

    def ratio(name, timing):
        path = name.split(", ")[0] if ", " in name else None
        peer = f"{path}, numpy"
        if name.startswith("w = 2 of the profile"):
            peer = "w = 2 of the profile (PSD + fit), numpy"
        if path is None or peer not in timings:
            return ""
        return f"{timing.best_cpu / timings[peer].best_cpu:.2f}x"

    table = timing_table(
        timings,
        title=f"ISO 8608 fit per 1 km window at {DX_M:g} m ({args.windows} windows, "
        f"band {BAND[0]:g}-{BAND[1]:g} cycles/m); times per window",
        cpu=True,
        extra={"CPU / numpy's": ratio},
    )
    table.print()
    glm_table(spectra[0], args.rounds).print()
    fast_ms = timings["w = 2, numpy"].best_cpu * 1e3
    print(f"\nlargest relative difference numpy / statsmodels (Gd(n0), w, intervals): {worst:.1e}")
    ok = fast_ms <= MAX_MS and worst <= TOLERANCE
    print(
        f"requirement (default fit <= {MAX_MS} ms per window, equal to {TOLERANCE:g}): "
        f"{fast_ms:.3f} ms, {'met' if ok else 'FAILED'}"
    )
    return exit_status(ok, args.quick, f"not judged on {args.windows} windows")


if __name__ == "__main__":
    raise SystemExit(main())
