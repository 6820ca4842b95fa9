"""The ranges of the command line's numeric options, checked before anything is read or made.

Every number a user types is checked here, once, for every command (`check_bounds`, called
by `roadprofile.app.cli.run` after the lengths are in metres): finite, and within the range
where the computation means something, so that no option gives an internal error, an
output our own reader refuses, or silent zeros. A refusal is one line naming the option
(exit 2). A size a user asks for is checked against `max_samples` before any allocation
(`check_samples`): 1e8 samples unless ``ROADPROFILE_MAX_SAMPLES`` says otherwise.
"""

from __future__ import annotations

import argparse
import dataclasses
import math

from roadprofile.app.cli.wording import UsageError
from roadprofile.checks import MAX_SAMPLES, MAX_SAMPLES_ENV, MAX_SPEED_KMH, MIN_SPEED_KMH
from roadprofile.checks import max_samples as library_max_samples
from roadprofile.profile import ProfileError

__all__ = [
    "BOUNDS",
    "BYTES_PER_SAMPLE",
    "MAX_SAMPLES",
    "MAX_SAMPLES_ENV",
    "SPEED_KMH",
    "check_bounds",
    "check_samples",
    "check_value",
    "max_samples",
]

# MAX_SAMPLES, MAX_SAMPLES_ENV: the library's one cap (roadprofile.checks), re-exported
#: The memory a synthetic sample takes at its peak [bytes] (the FFT's working arrays; measured
#: as 4.2 GB for 1e8 samples).
BYTES_PER_SAMPLE = 48
#: The longest length along a road [m]: 10,000 km, longer than any road surveyed in one go.
_ROAD_M = 1e7


@dataclasses.dataclass(frozen=True)
class Range:
    """Where an option's number means something: low < value <= high (low <= with `closed`),
    in `unit`; `infinite`: inf is allowed too (no bound); `zero`: 0 too (none). A lower
    bound above 0 is the resolution below which a number means nothing (1e-300 m)."""

    what: str
    low: float
    high: float
    unit: str = ""
    closed: bool = False
    infinite: bool = False
    zero: bool = False

    def __contains__(self, value: float) -> bool:
        if (math.isinf(value) and value > 0 and self.infinite) or (value == 0 and self.zero):
            return True
        above = value >= self.low if self.closed else value > self.low
        return math.isfinite(value) and above and value <= self.high

    def __str__(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        low = "from" if self.closed else "above"
        low = f"0, or {low}" if self.zero else low
        text = f"{self.what}, {low} {_number(self.low)} to {_number(self.high)}{unit}"
        return text + (", or inf" if self.infinite else "")


def _number(value: float) -> str:
    return str(value) if isinstance(value, int) else f"{value:.10g}"


_DISTANCE = Range("a length", 1e-3, _ROAD_M, "m", closed=True)
# an interval results are given for: shorter than a metre, no IRI or class means anything,
# and a 1 mm interval of a long road is millions of rows
_SEGMENT = Range("a segment length", 1.0, _ROAD_M, "m", closed=True)
#: A speed of a vehicle [km/h]: a walking pace to beyond any road's limit.
SPEED_KMH = Range("a speed", MIN_SPEED_KMH, MAX_SPEED_KMH, "km/h", closed=True)  # the library's
_CORRELATION = Range("a cross-correlation", 0.01, 1.0, closed=True)
_THRESHOLD = Range("a threshold", 1e-6, 1e6, closed=True)

#: The range of every numeric option, by its dest: (option, range).
BOUNDS = {
    "length": ("--length", _DISTANCE),
    "dx": ("--dx", Range("a spacing", 1e-4, 100.0, "m", closed=True)),
    "segment": ("--segment", _SEGMENT),
    "segment_length": ("--segment", _SEGMENT),  # certify's --segment (the library's name)
    "iri_segment": ("--iri-segment", _SEGMENT),
    "base_length": ("--base-length", _SEGMENT),
    "class_window": ("--class-window", Range("a window", 10.0, _ROAD_M, "m", closed=True)),
    "min_overlap": ("--min-overlap", _DISTANCE),
    "max_shift": ("--max-shift", Range("a shift", 1e-3, 1000.0, "m", closed=True, zero=True)),
    "max_gap": (
        "--max-gap",
        Range("a length", 1e-3, _ROAD_M, "m", closed=True, infinite=True, zero=True),
    ),
    "cutoff": ("--cutoff", Range("a cut-off wavelength", 1e-3, 10_000.0, "m", closed=True)),
    "window": ("--window", Range("a window", 1e-3, 10_000.0, "m", closed=True)),
    "order": ("--order", Range("a polynomial order", 0, 10, closed=True)),
    "track_width": ("--track-width", Range("a track width", 0.1, 10.0, "m", closed=True)),
    "blanking_band": (
        "--blanking-band",
        Range("a height", 1e-6, 1.0, "m", closed=True, zero=True),
    ),
    "speed": ("--speed", SPEED_KMH),
    "gd_n0": ("--gd-n0", Range("Gd(n0)", 1e-12, 1.0, "m^3")),  # ISO 8608: H < 0.53 m^3
    "w": ("--w", Range("a waviness", 0.5, 5.0, closed=True)),
    # beyond 20 the Laplace moving average loses most of the class's variance (measured)
    "kurtosis": ("--kurtosis", Range("an excess kurtosis", 0.01, 20.0, closed=True)),
    "seed": ("--seed", Range("a seed of 53 bits", 0, 2**53 - 1, closed=True)),
    "band": ("--band", Range("a spatial frequency", 1e-4, 1000.0, "cycles/m", closed=True)),
    "missing": ("--missing", Range("a finite number", -math.inf, math.inf)),
    "warning": ("--warning", _THRESHOLD),
    "intervention": ("--intervention", _THRESHOLD),
    "repeatability_threshold": ("--repeatability-threshold", _CORRELATION),
    "accuracy_threshold": ("--accuracy-threshold", _CORRELATION),
    "iri_cv_threshold": (
        "--iri-cv-threshold",
        Range("a coefficient of variation", 1e-4, 1.0, closed=True),
    ),
    "min_runs": ("--min-runs", Range("a number of runs", 2, 1000, closed=True)),
    # a diamond grinder (roadprofile.Grinder): a machine, not any length
    "wheelbase": ("--wheelbase", Range("a grinder's wheelbase", 0.5, 30.0, "m", closed=True)),
    "head_length": ("--head-length", Range("a grinding head", 0.01, 10.0, "m", closed=True)),
    "max_depth": ("--max-depth", Range("a cut depth", 1e-4, 0.05, "m", closed=True)),
    "workers": ("--workers", Range("a number of processes", 1, 1024, closed=True)),
}

#: The options that name a file (an empty name is no file).
_PATHS = {
    "car": "--car",
    "reference": "--reference",
    "output": "--output",
    "report": "--report",
    "view": "--view",
}


def check_value(option: str, value: float, where: Range) -> float:
    """`value` if it is in `where`, else a `UsageError` naming `option` and the range."""
    if value not in where:
        shown = value if isinstance(value, int) else f"{value:g}"
        raise UsageError(f"{option}: expected {where}; got {shown}")
    return value


def check_bounds(args: argparse.Namespace) -> None:
    """Every numeric option of `args` in its range (`BOUNDS`), else a `UsageError`."""
    for dest, value in vars(args).items():
        if dest not in BOUNDS or value is None or isinstance(value, (str, bool)):
            continue
        option, where = BOUNDS[dest]
        for number in value if isinstance(value, (list, tuple)) else (value,):
            check_value(option, number, where)
    for dest, option in _PATHS.items():
        if getattr(args, dest, None) == "":
            raise UsageError(f"{option}: expected a file name; got ''")
    band = getattr(args, "band", None)
    if band is not None and not band[0] < band[1]:
        raise UsageError(f"--band: expected LOW < HIGH; got {band[0]:g} {band[1]:g}")


def max_samples() -> int:
    """The most samples a command may make: the library's cap (`roadprofile.checks`)."""
    try:
        return library_max_samples()
    except ProfileError as exc:
        raise UsageError(str(exc).removeprefix("the environment variable ")) from None


def check_samples(length: float, dx: float, tracks: int = 1) -> int:
    """The samples of a road of `length` at `dx` [m] (times `tracks`), refused with the
    memory they need if over `max_samples`, before anything is made."""
    n = math.floor(length / dx) + 1
    cap = max_samples()
    if n * tracks > cap:
        need = n * tracks * BYTES_PER_SAMPLE / 1e9
        raise UsageError(
            f"--length: {length:g} m at --dx {dx:g} m is {n * tracks:.3g} samples, about "
            f"{need:.3g} GB; the most is {cap:.3g} ({MAX_SAMPLES_ENV} raises it)"
        )
    return n
