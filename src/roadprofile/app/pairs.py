"""Two wheel paths' analyses together: `pair_of`, their `roadprofile.twotrack.TwoTrack`.

The MRI and HRI (ASTM E1926) of the two roads, each road's IRI and the two-track ride.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from roadprofile.twotrack import TwoTrack

if TYPE_CHECKING:
    import pandas as pd

    from roadprofile.app.analysis import Analysis

__all__ = ["TwoTrack", "pair_of"]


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

    from roadprofile.smoothness.exclusions import mark, shared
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
        segments=mark(
            pd.DataFrame({"mri_m_per_km": mri.segments, "hri_m_per_km": hri.segments}),
            shared(a, b)[0],
        ),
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
