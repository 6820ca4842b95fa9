"""Two wheel paths together: `TwoTrack`, the one type of a pair's results, and `pair_of`.

The MRI and HRI (ASTM E1926) of two wheel paths, with what each command adds: the IRI of
each road and the two-track ride (`analyze`), the Ride Number of the two (`smoothness`),
the share of filled dropouts (`iri`, `smoothness`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

    from roadprofile.app.analysis import Analysis

__all__ = ["TwoTrack", "pair_of"]


@dataclasses.dataclass(frozen=True, eq=False)
class TwoTrack(Mapping):
    """The two wheel paths of a run: MRI and HRI, and what a command adds to them.

    Read by attribute (``pair.mri``) or, as the dict it replaces, by key (``pair["mri"]``).

    Attributes
    ----------
    left, right : str
        The track names of the left and right wheel paths.
    mri, hri : float
        MRI (mean of the two paths' IRI) and HRI (IRI of their average) [m/km], overall.
    segments : pandas.DataFrame or None
        ``mri_m_per_km``, ``hri_m_per_km`` (and, where computed, ``ride_number``,
        ``filled_fraction``) on an IntervalIndex ``distance_m``; None without segments.
    iri : mapping of str to float or None
        The IRI [m/km] of each path's road, by track name (None: too short); empty where
        the command reports the tracks apart.
    ride_number : float or None
        The Ride Number of the two paths (ASTM E1489), where computed.
    filled_fraction : float or None
        The share of the pair's length resting on filled dropouts of either path.
    sweep : pandas.DataFrame or None
        The two rides as one two-track `vehicle.sweep` table (indexed by ``track`` "left",
        "right" and ``speed_kmh``), or None unless both analyses rode at the same speeds.
    """

    left: str
    right: str
    mri: float
    hri: float
    segments: pd.DataFrame | None
    iri: Mapping[str, float | None] = dataclasses.field(default_factory=dict)
    ride_number: float | None = None
    filled_fraction: float | None = None
    sweep: pd.DataFrame | None = None

    def __getitem__(self, key: str):
        if key not in self._keys():
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self) -> Iterator[str]:
        return iter(self._keys())

    def __len__(self) -> int:
        return len(self._keys())

    @classmethod
    def _keys(cls) -> tuple[str, ...]:
        return tuple(field.name for field in dataclasses.fields(cls))


def pair_of(left: Analysis, right: Analysis, *, segment_length: float | None = None) -> TwoTrack:
    """MRI and HRI (ASTM E1926) of the roads of two wheel paths' analyses.

    Parameters
    ----------
    left, right : Analysis
        The analyses of the left and right wheel paths (their `road` profiles).
    segment_length : float, optional
        Interval [m] of the per-segment values; default `left`'s IRI interval.

    Returns
    -------
    TwoTrack
        Also readable as the dict it was: ``pair["mri"]``, ``pair.get("sweep")``.
    """
    import pandas as pd

    from roadprofile.smoothness.iri import hri_summary, mri_summary

    interval = left.iri_segment_length if segment_length is None else segment_length
    a, b = left.road, right.road
    mri = mri_summary(a, b, segment_length=interval)  # overall and per segment, one run
    hri = hri_summary(a, b, segment_length=interval)
    return TwoTrack(
        left=left.track or "left",
        right=right.track or "right",
        iri={left.track or "left": left.iri, right.track or "right": right.iri},
        mri=float(mri.overall),
        hri=float(hri.overall),
        segments=pd.DataFrame({"mri_m_per_km": mri.segments, "hri_m_per_km": hri.segments}),
        sweep=_two_track_sweep(left, right),
    )


def _two_track_sweep(left: Analysis, right: Analysis) -> pd.DataFrame | None:
    """The rides of two wheel paths as `vehicle.sweep` gives a two-track road's."""
    import pandas as pd

    tables = {"left": left.sweep, "right": right.sweep}
    if any(t is None for t in tables.values()) or not left.sweep.index.equals(right.sweep.index):
        return None
    table = pd.concat(tables, names=["track"])
    table.attrs = {
        "thresholds": dict(left.sweep.attrs.get("thresholds") or {}),
        "tracks": {"left": left.track or "left", "right": right.track or "right"},
    }
    return table
