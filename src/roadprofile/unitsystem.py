"""SI or US customary units for results: m/km or in/mi, metres or feet, metres or inches.

Results are computed in SI and come back as pandas objects whose column names end in their
unit (``iri_m_per_km``, ``start_m``); `convert` turns such a result into US customary units
as ProVAL reports them (IRI in in/mi, distances in ft, heights and deviations in in).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from roadprofile.profile import ProfileError

__all__ = [
    "FT_PER_M",
    "IN_PER_M",
    "IN_PER_MI_PER_M_PER_KM",
    "M_PER_FT",
    "M_PER_IN",
    "M_PER_KM_PER_IN_PER_MI",
    "M_PER_MI",
    "UNIT_SYSTEMS",
    "check_units",
    "convert",
    "convert_name",
]

#: The unit systems a result can be given in.
UNIT_SYSTEMS = ("si", "us")
#: 1 m/km in in/mi: 39.3701 in/m x 1.609344 km/mi = 63.36 (exactly, with the inch 25.4 mm).
IN_PER_MI_PER_M_PER_KM = 1.609344 / 0.0254
#: Feet and inches per metre.
FT_PER_M = 1.0 / 0.3048
IN_PER_M = 1.0 / 0.0254
#: Metres per inch, foot and mile (exact: the international inch is 25.4 mm), and 1 in/mi
#: in m/km: to divide by, for the values a division by the unit gives.
M_PER_IN = 0.0254
M_PER_FT = 0.3048
M_PER_MI = 1609.344
M_PER_KM_PER_IN_PER_MI = 0.0254 / 1.609344

# SI suffix -> (US suffix, factor); `_m` is a distance (ft) unless the caller names it a height
_ROUGHNESS = ("_m_per_km", "_in_per_mi", IN_PER_MI_PER_M_PER_KM)
_ROUGHNESS_MM = ("_mm_per_km", "_in_per_mi", IN_PER_MI_PER_M_PER_KM / 1000.0)
_DISTANCE = ("_m", "_ft", FT_PER_M)
_HEIGHT = ("_m", "_in", IN_PER_M)


def check_units(units: Any) -> str:
    """`units` as ``"si"`` or ``"us"`` (case-insensitive); anything else is a ProfileError."""
    text = str(units).strip().lower() if isinstance(units, str) else None
    if text not in UNIT_SYSTEMS:
        raise ProfileError(
            f"units: expected one of {', '.join(UNIT_SYSTEMS)}, got {units!r}",
            parameter="units",
        )
    return text


def convert_name(name: str, *, height: bool = False) -> tuple[str, float]:
    """(US name, factor) of an SI name ending in ``_m_per_km``, ``_mm_per_km`` or ``_m``.

    Other names are returned unchanged, with the factor 1.

    Parameters
    ----------
    name : str
        A column or index name whose suffix is its SI unit.
    height : bool
        An ``_m`` quantity is a height or deviation (to inches), not a distance (to feet).
    """
    for si, us, factor in (_ROUGHNESS_MM, _ROUGHNESS, _HEIGHT if height else _DISTANCE):
        if name.endswith(si):
            return name[: -len(si)] + us, factor
    return name, 1.0


def convert(result, units: str = "si", *, heights: Iterable[str] = ()):
    """A result in `units`: unchanged for ``"si"``, in US customary units for ``"us"``.

    Parameters
    ----------
    result : pandas.DataFrame or pandas.Series
        Columns (or, for a Series, its name) and index names ending in their SI unit. An
        IntervalIndex of distances (as `roadprofile.iri` returns per segment) is converted
        too.
    units : {"si", "us"}
        ``"us"``: m/km -> in/mi (x 63.36), distances m -> ft, heights m -> in.
    heights : iterable of str
        The SI names (ending ``_m``) that are heights or deviations, not distances.

    Returns
    -------
    pandas.DataFrame or pandas.Series
        A new object; `result` is not changed.
    """
    import pandas as pd

    if check_units(units) == "si":
        return result
    heights = set(heights)

    def scaled(values, name):
        new, factor = convert_name(str(name), height=name in heights)
        return values * factor if factor != 1.0 else values, new

    out = result.copy()
    if isinstance(out, pd.DataFrame):
        columns = {}
        for column in out.columns:
            out[column], columns[column] = scaled(out[column], column)
        out = out.rename(columns=columns)
    elif out.name is not None:
        out, name = scaled(out, out.name)
        out.name = name
    index = out.index
    if index.name is not None:
        new, factor = convert_name(str(index.name), height=index.name in heights)
        if isinstance(index, pd.IntervalIndex):
            index = pd.IntervalIndex.from_arrays(
                index.left * factor, index.right * factor, closed=index.closed, name=new
            )
        elif factor != 1.0:
            index = pd.Index(index.to_numpy() * factor, name=new)
        out.index = index
    return out
