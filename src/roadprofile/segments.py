"""Reporting segments of a profile: the one rule that lays them, for every per-segment table.

`lay` cuts a profile into fixed-length segments; IRI, MRI, HRI, Ride Number, the
profilograph's Profile Index and the survey all report on the `Segments` it returns.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from roadprofile.checks import finite
from roadprofile.profile import Profile, ProfileError
from roadprofile.smoothness.quartercar import BASE_LENGTH_M

__all__ = ["Segments", "lay", "segment_of", "shortest_rest"]

# a position within this fraction of a segment of a boundary is on it (floating-point sums)
_ON_BOUNDARY = 1e-9


@dataclass(frozen=True)
class Segments:
    """Consecutive reporting segments ``[left[j], right[j])`` of a profile [m].

    Attributes
    ----------
    start : float
        Where the first segment starts: the profile's first station [m].
    length : float
        The segment length asked for [m]; every segment but the last is that long.
    left, right : numpy.ndarray
        The boundaries [m]; ``right[j] == left[j + 1]`` and ``right[-1]`` is the profile's
        last station.
    """

    start: float
    length: float
    left: np.ndarray
    right: np.ndarray

    def __len__(self) -> int:
        return self.left.size

    def of(self, positions) -> np.ndarray:
        """The segment (0, 1, ...) that holds each position [m] on the profile.

        A position on a boundary belongs to the segment it starts; positions in a rest
        joined to the last segment (see `lay`) belong to that segment.
        """
        return segment_of(positions, self.start, self.length, len(self))

    def intervals(self):
        """The segments as a left-closed pandas IntervalIndex named ``distance_m``.

        Segments of the same boundaries get views of one index, made once:
        building it costs about 0.1 ms, and the tables of one profile (IRI, Ride Number,
        MRI, ...) then share it, so that pandas aligns them without comparing their
        intervals. A view has its own name: renaming one index leaves the others as
        they are.
        """
        return _intervals(self.left.tobytes(), self.right.tobytes()).view()

    def covered(self, positions, spacing: float) -> tuple[np.ndarray, np.ndarray]:
        """What of each segment a statistic evaluated at `positions` covers [m].

        Parameters
        ----------
        positions : array_like
            Where the statistic has a value [m], increasing, `spacing` apart (the
            profilograph's trace samples, say).
        spacing : float
            Each value stands for the `spacing` [m] around its position, so the statistic
            covers ``positions[0] - spacing / 2`` to ``positions[-1] + spacing / 2``.

        Returns
        -------
        covered_from, covered_to : numpy.ndarray
            Per segment, the part of it within what the statistic covers: equal to
            ``left`` and ``right`` where it covers the whole segment, NaN where it has no
            value in the segment.
        """
        positions = np.asarray(positions, dtype=float)
        held = np.bincount(self.of(positions), minlength=len(self)) > 0
        lo = np.maximum(self.left, positions[0] - 0.5 * spacing)
        hi = np.minimum(self.right, positions[-1] + 0.5 * spacing)
        return np.where(held, lo, np.nan), np.where(held, hi, np.nan)


@lru_cache(maxsize=64)
def _intervals(left: bytes, right: bytes):
    """The left-closed IntervalIndex ``distance_m`` of the boundaries `left`, `right` (the
    bytes of float64 arrays), made once per boundaries (`Segments.intervals`)."""
    import pandas as pd

    return pd.IntervalIndex.from_arrays(
        np.frombuffer(left), np.frombuffer(right), closed="left", name="distance_m"
    )


def segment_of(positions, start: float, length: float, count: int) -> np.ndarray:
    """The segment (0 to ``count - 1``) of each position [m] among `count` segments of
    `length` from `start` (`Segments.of`, which says the rule)."""
    offset = (np.asarray(positions, dtype=float) - start) / length
    index = np.floor(offset + _ON_BOUNDARY).astype(np.intp)
    return np.clip(index, 0, count - 1)


def shortest_rest(dx: float) -> float:
    """The shortest rest [m] after the last full segment that is a segment of its own.

    One sample spacing, or the 250 mm base of the IRI's and Ride Number's slope when that
    is longer: a shorter rest holds no slope of theirs, so it joins the last full segment.
    """
    return max(float(dx), BASE_LENGTH_M)


def lay(profile: Profile, segment_length) -> Segments:
    """The reporting segments of `profile`: the one segmentation rule of every table.

    Parameters
    ----------
    profile : Profile
        The road, from its first station ``start`` to its last ``end`` [m].
    segment_length : float
        Segment length [m], at least the sample spacing ``dx``. A length of the profile's
        or more gives one segment over the whole profile.

    Returns
    -------
    Segments
        Boundaries ``start + j * segment_length`` (j = 0, 1, ...) up to the profile's end.

    Raises
    ------
    ProfileError
        If `segment_length` is not a finite length of at least ``dx``.

    Notes
    -----
    The rule, the same for IRI, MRI, HRI, Ride Number, Profile Index and the survey, so
    that their segments share their boundaries:

    - the first segment starts at the profile's first station (not at distance 0, nor
      where a statistic's first value happens to be);
    - the segments follow one another, each `segment_length` long;
    - the rest after the last full segment is a last, shorter segment (reported with its
      own length, as ProVAL reports fixed intervals), unless it is shorter than
      `shortest_rest` (one sample spacing or 250 mm, whichever is longer); such a rest
      holds no slope of the IRI or Ride Number and joins the last full segment instead.

    A statistic assigns each of its values to the segment that holds the value's position
    (`Segments.of`): the IRI a slope interval by its centre, the profilograph a trace
    sample by its recorder wheel. A statistic that cannot be evaluated over the whole
    segment (the profilograph's trace, half a frame short of each end) keeps these
    boundaries and says what it covered (`Segments.covered`).
    """
    length = finite(segment_length, "segment_length", "length in metres")
    if length < profile.dx:
        raise ProfileError(
            f"segment_length: expected a finite length of at least dx = {profile.dx:g} m, "
            f"got {segment_length!r}",
            parameter="segment_length",
        )
    start = float(profile.start)
    return _laid(start, float(profile.length), float(profile.dx), length, bool(np.signbit(start)))


@lru_cache(maxsize=64)
def _laid(start: float, total: float, dx: float, length: float, signbit: bool) -> Segments:
    """`lay` of a profile from `start`, `total` long [m], at `dx`: made once per grid (the
    boundaries read-only, so that every table of the grid shares them; `signbit` tells
    a start of -0.0 from one of 0.0, which the cache takes for the same)."""
    full = max(1, int(np.floor(total / length + _ON_BOUNDARY)))
    rest = total - full * length
    count = full + 1 if rest >= shortest_rest(dx) else full
    # to the nanometre, so that 3 x 160.9344 reads 482.8032 (round is exact; np.round is not)
    left = np.array([round(start + j * length, 9) for j in range(count)])
    right = np.append(left[1:], round(start + total, 9))
    left.setflags(write=False)
    right.setflags(write=False)
    return Segments(start, length, left, right)
