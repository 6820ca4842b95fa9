"""The samples of the viewer packed for the page: float32 and uint32 arrays in base64, and a
multi-resolution min/max pyramid of each regularly sampled group of series.

A `Grid` is series sampled on one regular grid (``start + i * dx``): the tracks of one file,
passes of one spacing, or the continuous IRI of each track. `pack_grid` gives the page what it
draws at every zoom: the samples themselves (level 0), then levels of bins of
`FIRST_BIN` samples, `LEVEL_FACTOR` times wider each, where each bin keeps its first, lowest,
highest and last sample of every series (`roadprofile.decimation.envelope`, M4), so that the
envelope drawn at any zoom reaches every peak.
"""

from __future__ import annotations

import base64
import dataclasses

import numpy as np

from roadprofile.decimation import POINTS_PER_COLUMN, envelope

__all__ = [
    "FIRST_BIN",
    "LEVEL_FACTOR",
    "MIN_LEVEL_BINS",
    "Grid",
    "UINT16_NONE",
    "b64_float32",
    "b64_uint16",
    "b64_uint32",
    "pack_grid",
]

#: Samples per bin of the first decimated level; each further level's bins are
#: `LEVEL_FACTOR` times wider.
FIRST_BIN = 16
LEVEL_FACTOR = 4
#: The coarsest level keeps at least this many bins (wider than any screen in pixels, at
#: two bins per pixel column: `roadprofile.decimation.COLUMNS_PER_PIXEL`).
MIN_LEVEL_BINS = 4096


def b64_float32(values) -> str:
    """`values` as little-endian float32, base64 (NaN stays NaN: a gap in the line)."""
    return base64.b64encode(np.asarray(values, dtype="<f4").tobytes()).decode("ascii")


#: The code of "no value" in a series packed as scaled uint16.
UINT16_NONE = 65535


def b64_uint16(values, scale: float) -> str:
    """`values` >= 0 as little-endian uint16 multiples of `scale` (rounded, at most
    ``65534 * scale``); NaN as `UINT16_NONE`."""
    values = np.asarray(values, dtype=np.float64)
    codes = np.where(
        np.isfinite(values), np.clip(np.rint(values / scale), 0, UINT16_NONE - 1), UINT16_NONE
    )
    return base64.b64encode(codes.astype("<u2").tobytes()).decode("ascii")


def b64_uint32(values) -> str:
    """`values` (sample indices) as little-endian uint32, base64."""
    return base64.b64encode(np.asarray(values, dtype="<u4").tobytes()).decode("ascii")


@dataclasses.dataclass(frozen=True)
class Grid:
    """Series on one regular grid: sample ``i`` of each is at ``start + i * dx`` [m].

    Attributes
    ----------
    start, dx : float
        The first sample's distance and the spacing [m].
    names : tuple of str
        The series' names (as the page labels them).
    values : tuple of numpy.ndarray
        The samples of each series, all of one length; NaN where a series has none.
    """

    start: float
    dx: float
    names: tuple[str, ...]
    values: tuple[np.ndarray, ...]

    @property
    def n(self) -> int:
        return int(self.values[0].size)


def _level(grid: Grid, bin_samples: int) -> np.ndarray:
    """The sample indices a level of bins of `bin_samples` keeps: the union over the series
    of each one's M4 envelope, so that every series' extremes are among them."""
    index = np.arange(grid.n, dtype=np.float64)
    columns = -(-grid.n // bin_samples)
    keep = np.zeros(grid.n, dtype=bool)
    for values in grid.values:
        kept, _ = envelope(index, values, columns)
        keep[kept.astype(np.intp)] = True
    return np.flatnonzero(keep)


def pack_grid(
    grid: Grid, *, raw: bool = True, scale: float | None = None, min_bin: int = FIRST_BIN
) -> dict:
    """The page's form of `grid`: its placement, the raw samples (unless not `raw`: a view
    too long to hold them, then decimated) and the levels of the pyramid.

    Values are float32 after taking off each series' mean; with `scale`, values >= 0 (the
    continuous IRI) are uint16 multiples of `scale` instead, half the size. `min_bin`: the
    finest level's bins (a power of `LEVEL_FACTOR` times `FIRST_BIN`), for a decimated view.

    Returns
    -------
    dict
        ``start``, ``dx``, ``n``, ``names``, ``scale`` (None: float32), ``offsets`` (each
        series' mean [m], taken off
        before float32 so that the resolution is of the road's texture, not of its
        altitude), ``raw`` (base64 float32 per series, or None), ``levels`` (a list of
        ``{"bin": samples per bin, "idx": base64 uint32, "y": [base64 float32 per series]}``,
        finest first).
    """
    offsets = []
    for values in grid.values:
        finite = values[np.isfinite(values)]
        offsets.append(float(np.mean(finite)) if finite.size and scale is None else 0.0)
    shifted = [v - o for v, o in zip(grid.values, offsets, strict=True)]

    def encode(values):
        return b64_float32(values) if scale is None else b64_uint16(values, scale)

    levels = []
    bin_samples = FIRST_BIN
    while bin_samples < min_bin:
        bin_samples *= LEVEL_FACTOR
    while grid.n >= POINTS_PER_COLUMN * bin_samples:
        idx = _level(grid, bin_samples)
        levels.append(
            {
                "bin": bin_samples,
                "idx": b64_uint32(idx),
                "y": [encode(v[idx]) for v in shifted],
            }
        )
        if grid.n // bin_samples <= MIN_LEVEL_BINS:
            break
        bin_samples *= LEVEL_FACTOR
    return {
        "start": float(grid.start),
        "dx": float(grid.dx),
        "n": grid.n,
        "names": list(grid.names),
        "scale": scale,
        "offsets": offsets,
        "raw": [encode(v) for v in shifted] if raw else None,
        "levels": levels,
    }
