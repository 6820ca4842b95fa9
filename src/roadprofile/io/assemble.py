"""From what a reader found (a `RawProfile`) to a `Profile`: distances checked, sentinels
marked missing, implausible elevations refused, gaps filled or refused, the regular grid
checked or resampled onto, and every step recorded in the history.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from roadprofile import checks
from roadprofile.checks import positive
from roadprofile.io.formats import RawProfile
from roadprofile.io.units import UNITS
from roadprofile.profile import Kept, Profile, ProfileError

__all__ = [
    "GRID_TOLERANCE",
    "GAPS",
    "MAX_GAP",
    "IMPLAUSIBLE",
    "MAX_JUMP",
    "MAX_GRADE",
    "SPIKE",
    "MAX_ELEVATION",
    "MAX_SAMPLES",
    "MAX_UPSAMPLING",
    "MIN_RESAMPLED",
    "BLOCK",
    "to_profile",
    "check_missing",
    "DeclaredGrid",
    "Where",
    "surely_plausible",
    "check_plausible",
    "check_distances",
]

# a sample may sit this fraction of the spacing off the regular grid and still count as on it
GRID_TOLERANCE = 0.01
GAPS = ("error", "interpolate")
# The longest dropout [m] `gaps="interpolate"` fills by default, measured between the last
# sample before and the first after it: one lost sample at 0.25 m spacing, twice the 250 mm
# moving average of the IRI (ASTM E1926). A straight line over a gap of L misses a sine of
# wavelength lambda by up to 1 - cos(pi L / lambda) of its amplitude: 65 % at 1.3 m and about
# 10 % at 3.5 m for L = 0.5 m; it is the IRI's small response to waves shorter than about
# 1.3 m (Sayers 1995) and the small share of a segment a gap takes that keep the IRI close:
# with 10 % of a synthetic ISO 8608 road in filled 0.5 m gaps, it reads about 1 % low (at
# worst 1.4 % over 20 seeds; tests/test_max_gap.py). A laser losing the surface for a few
# samples (a wet or dark spot, a joint) is filled; a longer loss (a bridge deck, the profiler
# stopping) is not guessed.
MAX_GAP = 0.5
# What `implausible=` takes: "error" refuses elevations no road has, "accept" reads them.
IMPLAUSIBLE = ("error", "accept")
# No road rises or falls more than this [m] between adjacent samples, plus the grade below
# times their distance: a curb or a pothole is a few tenths of a metre, the steepest public
# roads climb about 35 %; a sentinel such as -9999 jumps by thousands of units.
MAX_JUMP = 1.0
MAX_GRADE = 0.5
# ... and than this many times the median step of the profile, so that a whole file in a
# wrong unit (millimetres read as metres: every step large) is not taken for a sentinel
SPIKE = 100.0
# No road rises this far [m] above or below its own median elevation (Everest is 8849 m high).
MAX_ELEVATION = 10_000.0

# the limits that keep the memory and time of reading in proportion to the file read: a count
# or grid a file declares is refused if the file could not hold it, before anything is made
MAX_SAMPLES = checks.MAX_SAMPLES  # samples of any profile read or resampled (800 MB)
MAX_UPSAMPLING = 100  # resampling makes at most this many samples per sample read ...
MIN_RESAMPLED = 10_000  # ... or this many in all, whichever is more
_TINY = float(np.finfo(np.float64).tiny)  # the smallest normal float: a spacing below is absurd


def to_profile(
    raw: RawProfile,
    *,
    path: Path,
    dx: float | None,
    gaps: str,
    history: list[str],
    name: str | None = None,
    max_gap: float = MAX_GAP,
    missing: Sequence[float] = (),
    implausible: str = "error",
    then: tuple[str, Mapping[str, Any]] | None = None,
) -> Profile:
    """Check and complete what a reader found and make the `Profile`.

    Distances must increase; elevations equal to a `missing` sentinel (in the file's
    elevation unit) become NaN; elevations no road has are an error unless
    ``implausible="accept"``; missing elevations are an error unless ``gaps="interpolate"``,
    which fills gaps up to `max_gap` [m] (``meta["gaps"]`` lists them); distances read
    from the file must lie on a regular grid unless `dx` asks for linear resampling.
    Every step taken is appended to `history`. The profile is named `name`, by default
    the stem of `path`. `then`, (a step, meta entries), is a step after the reading: the
    profile is made as ``Profile.derive(step=..., meta=...)`` would make it from the one
    read (the history's last step, the entries merged into the meta), in one go.
    """
    target = _check_dx(dx)
    z = np.asarray(raw.elevation, dtype=np.float64)
    meta = dict(raw.meta)
    n = z.size
    if n < 2:
        raise ProfileError(f"{path}: {n} data row(s); expected at least 2")
    if isinstance(raw.lines, range):  # consecutive lines: nothing to hold per sample
        lines = Where("line", raw.lines)
    elif raw.lines is not None:
        lines = Where("line", np.asarray(raw.lines))
    else:
        lines = Where("row", range(1, n + 1))
    if raw.distance is None:
        _check_declared_grid(raw.dx, raw.start, n, path)
        # the distances start + dx * i are made block by block where a check needs them,
        # and whole only to fill gaps
        x = DeclaredGrid(raw.start, raw.dx, n)
    else:
        x = np.asarray(raw.distance, dtype=np.float64)
        check_distances(x, lines, path)
    factor = _elevation_factor(meta)
    z = _mark_missing(z, missing, factor, history)
    finite = None  # whether every elevation is finite, if a check found out
    if implausible == "error":
        surely, finite = _plausibility(x, z)
        if not surely:
            x = x.whole() if isinstance(x, DeclaredGrid) else x
            check_plausible(x, z, lines, path=path, factor=factor, unit=_elevation_unit(meta))
    if not (finite if finite is not None else _all_finite(z)):
        x = x.whole() if isinstance(x, DeclaredGrid) else x
        x, z, lines, spans = _fill_gaps(
            x, z, lines, path=path, gaps=gaps, history=history, max_gap=max_gap
        )
        if spans:
            meta["gaps"] = tuple(sorted({*map(tuple, meta.get("gaps", ())), *spans}))

    if raw.distance is None:
        first = x.first() if isinstance(x, DeclaredGrid) else float(x[0])
        step, start, off_grid = float(raw.dx), first, 0.0
    else:
        step, start, off_grid = _grid_of(x, lines, path=path, dx=target, hint=raw.dx_hint)
    # step is None only for irregular input with dx given (else _grid_of raised)
    if step is None or (target is not None and abs(step - target) > 1e-9 * target):
        x = x.whole() if isinstance(x, DeclaredGrid) else x
        z, start, step = _resample(x, z, target, path, history, regular_step=step)
    else:
        if off_grid > 1e-6 * step:  # more than the rounding of the file's decimals
            history.append(
                f"distances up to {off_grid:.3g} m ({100 * off_grid / step:.2g} % of dx) off "
                f"the regular grid of dx={step:g} m; taken as on it"
            )
    name = path.stem if name is None else name
    # the elevations of the reader, if it says no one else holds them, or made here
    kept = raw.owned or z is not raw.elevation
    if then is not None:
        history.append(then[0])
        meta.update(then[1])
    return Profile(Kept(z) if kept else z, step, start, name=name, meta=meta, history=history)


# samples the checks look at at a time: temporaries of this size, not of the profile's
BLOCK = 1 << 16


class DeclaredGrid:
    """The distances of a grid a file declares, ``start + dx * i`` for i < n, made as asked."""

    def __init__(self, start: float, dx: float, n: int) -> None:
        self.start, self.dx, self.size = start, dx, n

    def __getitem__(self, i: int) -> np.float64:
        i = range(self.size)[i]
        return self.block(i, i + 1)[0]

    def block(self, i: int, j: int) -> np.ndarray:
        # the same numbers as whole()[i:j]: each is start + dx * float(i)
        return self.start + self.dx * np.arange(i, min(j, self.size))

    def whole(self) -> np.ndarray:
        return self.start + self.dx * np.arange(self.size)

    def first(self) -> float:
        """``float(self[0])``, with no array made: start + dx * 0.0 (-0.0 made 0.0 as there)."""
        return float(self.start + self.dx * 0.0)


def _blocks(x, z):
    """(x, z) of consecutive blocks of `BLOCK` samples; x made only if asked for."""
    for i in range(0, z.size, BLOCK):
        yield _Part(x, i, i + BLOCK), z[i : i + BLOCK]


class _Part:
    """Distances ``x[i:j]`` as an array would give them (``part[k]``, ``part[mask]``,
    ``np.diff(part)``), made when first asked for."""

    def __init__(self, x, i: int, j: int) -> None:
        self._x, self._i, self._j, self._values = x, i, j, None

    def __array__(self, dtype=None, copy=None):
        if self._values is None:
            x, i, j = self._x, self._i, self._j
            self._values = x.block(i, j) if isinstance(x, DeclaredGrid) else x[i:j]
        return self._values if dtype is None else self._values.astype(dtype)

    def __getitem__(self, key):
        return np.asarray(self)[key]


def _all_finite(values: np.ndarray) -> bool:
    """Whether every value is finite (looked at block by block: a finite sum says so in one
    pass, since a NaN or an infinity in a block makes its sum NaN or infinite)."""
    with np.errstate(over="ignore", invalid="ignore"):
        for i in range(0, values.size, BLOCK):
            part = values[i : i + BLOCK]
            if not np.isfinite(np.add.reduce(part)) and not np.isfinite(part).all():
                return False
    return True


_lowest, _highest, _finite = np.minimum.reduce, np.maximum.reduce, math.isfinite


def surely_plausible(x, z) -> bool:
    """True if `check_plausible` surely passes, from bounds alone: block by block, with no
    median and no temporary of the profile's size. False: ask `check_plausible`.

    Its median lies between the smallest and the largest measured elevation, so no
    elevation is farther from it than their difference (as computed: rounding is
    monotonic); and a jump within ``MAX_JUMP + MAX_GRADE * distance`` is within the bound,
    the larger of that and ``SPIKE`` times the median step, whatever the median step; a
    jump within ``MAX_JUMP`` is, whatever the distance (which never decreases).
    """
    return _plausibility(x, z)[0]


def _plausibility(x, z) -> tuple[bool, bool | None]:
    """(`surely_plausible`, whether every elevation is finite if that was found out on the
    way, else None): the bounds that say the one say the other (a NaN or an infinity makes
    a block's smallest or largest value one)."""
    low, high = np.inf, -np.inf
    last_x = last_z = None
    count = 0
    finite = True
    with np.errstate(over="ignore", invalid="ignore"):
        for xs, zs in _blocks(x, z):
            # the ufuncs' reductions and differences as numpy's min, max and diff make them
            # (`_lowest` and the others): the same numbers, without their calls' overhead,
            # a third of the time of the checks of a profile of 8,000 samples
            smallest, largest = _lowest(zs, initial=np.inf), _highest(zs, initial=-np.inf)
            if not (_finite(smallest) and _finite(largest)):  # a NaN or infinity
                finite = False
                kept = np.isfinite(zs)
                xs, zs = xs[kept], zs[kept]
                if not zs.size:
                    continue
                smallest, largest = zs.min(), zs.max()
            count += zs.size
            low, high = min(low, smallest), max(high, largest)
            if last_z is not None:  # the jump from the block before
                jump = abs(zs[0] - last_z)
                if not jump <= MAX_JUMP and not jump <= MAX_JUMP + MAX_GRADE * (
                    xs[0] - last_x[-1]
                ):
                    return False, None
            jumps = np.subtract(zs[1:], zs[:-1])  # np.diff(zs)
            np.absolute(jumps, out=jumps)
            if jumps.size and not _highest(jumps) <= MAX_JUMP:  # then by the distances too
                if not (jumps <= MAX_JUMP + MAX_GRADE * np.diff(xs)).all():
                    return False, None
            last_x, last_z = xs, zs[-1]
        if count < 2:
            return True, finite
        # the median of two values is their mean: it cannot overflow below this
        return bool(max(abs(low), abs(high)) < 1e307 and high - low <= MAX_ELEVATION), finite


class Where:
    """Where sample `i` is in the file: ``where[i]`` -> "line 12" (or "row 12")."""

    def __init__(self, label: str, numbers: np.ndarray) -> None:
        self.label, self.numbers = label, numbers

    def __getitem__(self, i):
        if isinstance(i, slice):
            return Where(self.label, self.numbers[i])
        return f"{self.label} {self.numbers[i]}"


def _check_dx(dx: Any) -> float | None:
    if dx is None:
        return None
    return positive(dx, "dx", "spacing in metres")


def _check_declared_grid(dx: Any, start: Any, n: int, path: Path) -> None:
    """A grid a file declares: a normal positive spacing and finite distances throughout."""
    dx, start = float(dx), float(start)
    if not (math.isfinite(dx) and dx >= _TINY):
        raise ProfileError(
            f"{path}: sample interval {dx!r} m; expected a finite positive spacing of at "
            f"least {_TINY:.3g} m"
        )
    if not (math.isfinite(start) and math.isfinite(start + dx * (n - 1))):
        raise ProfileError(
            f"{path}: the grid from {start!r} m every {dx!r} m for {n} samples leaves the "
            f"range of finite distances; expected distances in metres"
        )


def check_distances(x: np.ndarray, lines: Where, path: Path) -> None:
    """Finite distances, increasing, spanning a finite length: block by block, and the
    message of the first fault from the whole if there is one."""
    with np.errstate(over="ignore", invalid="ignore"):
        last = None
        for i in range(0, x.size, BLOCK):
            part = x[i : i + BLOCK]
            rising = last is None or part[0] - last > 0
            # distances that rise throughout are finite if the first and last are (a NaN
            # fails every comparison), and ``b > a`` is ``b - a > 0`` for every pair
            if not (rising and np.isfinite(part[0]) and np.isfinite(part[-1])
                    and np.greater(part[1:], part[:-1]).all()):
                break
            last = part[-1]
        else:
            if np.isfinite(x[-1] - x[0]):
                return
    missing = np.flatnonzero(~np.isfinite(x))
    if missing.size:
        raise ProfileError(
            f"{path}: {lines[missing[0]]}: missing or non-finite distance; expected a "
            f"number in every row ({missing.size} row(s) lack one)"
        )
    with np.errstate(over="ignore"):
        span = x[-1] - x[0]
        steps = np.diff(x)
    if not np.isfinite(span):
        raise ProfileError(
            f"{path}: distances from {x[0]:g} ({lines[0]}) to {x[-1]:g} m ({lines[x.size - 1]}) "
            f"span more than the range of finite numbers; expected distances in metres"
        )
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        i = bad[0] + 1
        kind = "repeated" if steps[bad[0]] == 0 else "decreasing"
        raise ProfileError(
            f"{path}: {lines[i]}: {kind} distance {x[i]:g} after {x[i - 1]:g} "
            f"({lines[i - 1]}); expected strictly increasing distances"
        )



def _elevation_unit(meta: Mapping[str, Any]) -> str:
    return str((meta.get("units") or {}).get("elevation") or "m")


def _elevation_factor(meta: Mapping[str, Any]) -> float:
    """Metres per unit of the elevations as the file holds them (as the reader recorded)."""
    return UNITS.get(_elevation_unit(meta).lower(), 1.0)


def _mark_missing(z, missing, factor, history):
    """`z` with the sentinel values of `missing` (in the file's unit) as NaN."""
    if not len(missing):
        return z
    sentinels = np.asarray(missing, dtype=np.float64) * factor
    # a sentinel read and scaled to metres equals the sentinel scaled the same way; the
    # relative tolerance only absorbs a reader that scales in another order
    hit = np.zeros(z.shape, dtype=bool)
    for i in range(0, z.size, BLOCK):  # no temporaries of the profile's size
        part, found = z[i : i + BLOCK], hit[i : i + BLOCK]
        for value in sentinels:
            found |= np.isclose(part, value, rtol=1e-12, atol=0.0)
    if hit.any():
        z = np.where(hit, np.nan, z)
        shown = ", ".join(f"{value:g}" for value in missing)
        count = int(hit.sum())
        history.append(f"{count} elevation(s) equal to missing= ({shown}) taken as no data")
    return z


def check_missing(missing: Any) -> tuple[float, ...]:
    """``missing=`` as a tuple of finite numbers (one number alone is taken as a tuple of it)."""
    if missing is None or (isinstance(missing, tuple) and not missing):  # (the default)
        return ()
    values = [missing] if np.ndim(missing) == 0 else list(np.ravel(missing))
    try:
        numbers = tuple(float(v) for v in values if not isinstance(v, (str, bytes, bool)))
    except (TypeError, ValueError):
        numbers = ()
    if len(numbers) != len(values) or not all(np.isfinite(numbers)):
        raise ProfileError(
            f"missing: expected finite numbers (sentinel elevations in the file's unit, e.g. "
            f"missing=(-9999,)), got {missing!r}",
            parameter="missing",
            mentions=("missing",),
        )
    return numbers


def check_plausible(x, z, lines, *, path, factor, unit):
    """Refuse elevations no road has (see `roadprofile.read`, ``implausible=``).

    A measured elevation farther than `MAX_ELEVATION` from the profile's median, or a jump
    between adjacent measured samples of more than `MAX_JUMP` plus `MAX_GRADE` times their
    distance that is also more than `SPIKE` times the profile's median step: a sentinel
    stands out of its road. A file whose steps are all large (millimetres read as metres)
    is left to the unit warnings of the caller.
    """
    finite = np.isfinite(z)
    everywhere = bool(finite.all())
    good = np.arange(z.size) if everywhere else np.flatnonzero(finite)
    del finite
    if good.size < 2:
        return
    hint = (
        "if it means 'no data', pass missing=(value,) (with gaps='interpolate' to fill the "
        "gap); if the unit is wrong, pass units=; if the elevations are right, pass "
        "implausible='accept'"
    )
    HINTED = ("missing", "gaps", "units", "implausible")  # the keywords of the hint
    with np.errstate(over="ignore", invalid="ignore"):
        measured = z if everywhere else z[good]
        level = np.median(measured)
        far = good[np.abs(measured - level) > MAX_ELEVATION]
        jump = np.abs(np.diff(measured))
        del measured
        run = np.diff(x if everywhere else x[good])
        bound = np.maximum(MAX_JUMP + MAX_GRADE * run, SPIKE * np.median(jump))
    if far.size:
        i = far[0]
        raise ProfileError(
            f"{path}: {lines[i]}: elevation {z[i] / factor:g} {unit} lies {abs(z[i] - level):.4g} "
            f"m from the median elevation of the profile, more than any road "
            f"({MAX_ELEVATION:g} m); {hint}",
            mentions=HINTED,
        )
    bad = np.flatnonzero(~(jump <= bound))
    if bad.size:
        k = int(bad[0])
        a, b = good[k], good[k + 1]
        # the sample the jump lands on, or leaves, whichever is farther from the rest
        odd = b if abs(z[b] - level) >= abs(z[a] - level) else a
        raise ProfileError(
            f"{path}: {lines[odd]}: elevation {z[odd] / factor:g} {unit}: a jump of "
            f"{jump[k]:.4g} m between samples {run[k]:.4g} m apart ({lines[a]} to {lines[b]}), "
            f"more than any road has ({MAX_JUMP:g} m + {MAX_GRADE:g} x distance); {hint}",
            mentions=HINTED,
        )


def _fill_gaps(x, z, lines, *, path, gaps, history, max_gap=MAX_GAP):
    """Interpolate interior gaps up to `max_gap` [m] and drop missing ends, if asked to.

    Returns x, z, lines and the filled spans, (start, end) [m] from the last measured
    sample before each gap to the first after it.
    """
    missing = ~np.isfinite(z)
    if not missing.any():
        return x, z, lines, []
    first = lines[np.flatnonzero(missing)[0]]
    count = int(missing.sum())
    if gaps == "error":
        raise ProfileError(
            f"{path}: {first}: missing or non-finite elevation ({count} row(s) in all); "
            f"expected a number in every row, or pass gaps='interpolate' to fill gaps linearly",
            mentions=("gaps",),
        )
    good = np.flatnonzero(~missing)
    if good.size < 2:
        raise ProfileError(
            f"{path}: fewer than 2 rows with an elevation ({good.size}); nothing to interpolate"
        )
    lo, hi = good[0], good[-1] + 1
    if lo or hi < z.size:
        history.append(
            f"dropped {lo} row(s) without elevation at the start and {z.size - hi} at the end"
        )
    x, z, lines, missing = x[lo:hi], z[lo:hi].copy(), lines[lo:hi], missing[lo:hi]
    if not missing.any():
        return x, z, lines, []
    good = np.flatnonzero(~missing)
    # a gap lies between two measured samples more than one row apart
    before = good[:-1][np.diff(good) > 1]
    after = good[1:][np.diff(good) > 1]
    lengths = x[after] - x[before]
    too_long = np.flatnonzero(lengths > max_gap * (1 + 1e-9))
    if too_long.size:
        k = int(too_long[np.argmax(lengths[too_long])])
        a, b = before[k], after[k]
        raise ProfileError(
            f"{path}: {lines[a + 1]} to {lines[b - 1]}: {b - a - 1} missing elevation(s), a gap "
            f"of {lengths[k]:.4g} m from {x[a]:g} to {x[b]:g} m, longer than max_gap="
            f"{max_gap:g} m ({too_long.size} such gap(s)); expected shorter dropouts, or pass "
            f"a larger max_gap= to fill them (linearly: detail shorter than about twice the "
            f"gap is lost)",
            mentions=("max_gap",),
        )
    z[missing] = np.interp(x[missing], x[~missing], z[~missing])
    longest = int(np.argmax(lengths))
    history.append(
        f"interpolated {int(missing.sum())} missing elevation(s) linearly in distance across "
        f"{lengths.size} gap(s) up to max_gap={max_gap:g} m, {lengths.sum():.4g} m in all, the "
        f"longest {lengths[longest]:.4g} m from {x[before[longest]]:g} to "
        f"{x[after[longest]]:g} m (first on {lines[before[0] + 1]})"
    )
    spans = [(float(x[a]), float(x[b])) for a, b in zip(before, after, strict=True)]
    return x, z, lines, spans


def _grid_of(x, lines, *, path, dx, hint):
    """(spacing, start, largest distance off that grid) of distances on a regular grid;
    (None, x0, None) if irregular and `dx`."""
    n = x.size
    if n < 2:
        raise ProfileError(f"{path}: {n} row(s) with an elevation; expected at least 2")
    step = (x[-1] - x[0]) / (n - 1)
    if step < _TINY:
        raise ProfileError(
            f"{path}: distances from {x[0]!r} to {x[-1]!r} m over {n} rows step {step:.3g} m; "
            f"expected a spacing of at least {_TINY:.3g} m (distances in metres)"
        )
    # a spacing the file states (to full precision) is preferred if the distances fit it
    for candidate in ([hint] if hint is not None and hint > 0 else []) + [step]:
        off_grid = _off_grid(x, x[0], candidate)
        if off_grid <= GRID_TOLERANCE * candidate:
            return float(candidate), float(x[0]), off_grid
    if dx is not None:
        return None, float(x[0]), None
    steps = np.diff(x)
    worst = int(np.argmax(np.abs(steps - step)))
    raise ProfileError(
        f"{path}: irregular spacing: steps of {steps.min():g} to {steps.max():g} m; the worst, "
        f"{steps[worst]:g} m, is from {lines[worst]} to {lines[worst + 1]} "
        f"(a regular grid would step {step:g} m); pass dx= (e.g. dx={np.median(steps):.3g}) "
        f"to resample linearly onto a regular grid",
        mentions=("dx",),
    )


def _off_grid(x: np.ndarray, start: float, step: float) -> float:
    """The largest distance of `x` from the grid ``start + step * i`` (in blocks: no
    temporaries of the size of `x`)."""
    worst = 0.0
    block = 1 << 16
    grid = np.empty(min(block, x.size))
    for i in range(0, x.size, block):
        part = x[i : i + block]
        here = grid[: part.size]  # start + step * i, then the distances from it
        np.multiply(np.arange(i, i + part.size, dtype=np.float64), step, out=here)
        here += start
        np.subtract(part, here, out=here)
        worst = max(worst, float(here.max()), -float(here.min()))
    return worst


def _resample(x, z, dx, path, history, *, regular_step):
    span = x[-1] - x[0]
    samples = span / dx + 1
    limit = min(MAX_SAMPLES, max(MAX_UPSAMPLING * x.size, MIN_RESAMPLED))
    if not samples <= limit:  # also NaN
        raise ProfileError(
            f"{path}: resampling the {span:g} m of {x.size} samples onto dx={dx:g} m would "
            f"make {samples:.3g} samples; at most {limit} are made ({MAX_UPSAMPLING} per "
            f"sample read, at least {MIN_RESAMPLED}, at most {MAX_SAMPLES:.0e}): pass a larger "
            f"dx= or check the distances in the file",
            mentions=("dx",),
        )
    count = int(np.floor(span / dx + 1e-9)) + 1
    if count < 2:
        raise ProfileError(
            f"dx: {dx:g} m leaves fewer than 2 samples over the {x[-1] - x[0]:g} m of {path}",
            parameter="dx",
        )
    grid = x[0] + dx * np.arange(count)
    source = (
        f"dx={regular_step:g} m"
        if regular_step is not None
        else f"irregular spacing ({np.diff(x).min():g} to {np.diff(x).max():g} m)"
    )
    history.append(f"resampled linearly from {source} onto dx={dx:g} m")
    return np.interp(grid, x, z), float(x[0]), dx
