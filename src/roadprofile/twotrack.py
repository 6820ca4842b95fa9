"""Two wheel paths together: `TwoTrack`, the one type of a pair's results.

The MRI and HRI (ASTM E1926) of a left and a right wheel path, with what a caller adds: the
IRI of each road and the two-track ride (an analysis), the Ride Number of the two, the share
of filled dropouts. The survey, the analyses and the command line all use it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["TwoTrack"]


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
