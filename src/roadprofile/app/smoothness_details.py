"""What a view shows of a road's smoothness beyond `roadprofile.app.smoothness.Smoothness`.

The continuous IRI trace the localized roughness was found on, its threshold in m/km, and the
parameters and constants the profilograph and the Ride Number ran with: computed here, from
public names of `roadprofile` only, so that the HTML report only formats them.
"""

from __future__ import annotations

import dataclasses
import inspect
import re
from collections.abc import Mapping
from importlib import import_module
from types import MappingProxyType
from typing import TYPE_CHECKING

from roadprofile.profile import ProfileError
from roadprofile.unitsystem import IN_PER_MI_PER_M_PER_KM

if TYPE_CHECKING:
    import pandas as pd

    from roadprofile.app.smoothness import Smoothness

__all__ = ["THRESHOLD_UNITS", "SmoothnessDetails", "smoothness_details", "threshold_m_per_km"]

#: Units a localized-roughness threshold is given in -> factor to m/km (as
#: `roadprofile.localized_roughness` reads them).
THRESHOLD_UNITS = MappingProxyType(
    {"m/km": 1.0, "mm/m": 1.0, "in/mi": 1.0 / IN_PER_MI_PER_M_PER_KM}
)
# the California profilograph's frame, as `roadprofile.profile_index` names it
_FRAME = "california"


@dataclasses.dataclass(frozen=True, eq=False)
class SmoothnessDetails:
    """The smoothness of a road as a report shows it, beside its `Smoothness`.

    Attributes
    ----------
    continuous_iri : pandas.Series
        ``roadprofile.iri_continuous`` of the road over the base length of the settings
        [m/km], indexed by ``distance_m`` (the window centres).
    threshold_m_per_km : float
        The localized-roughness threshold of the settings, in m/km.
    profilograph : mapping of str to object
        The parameters ``roadprofile.profile_index`` ran with (its defaults).
    wheels : tuple of float
        The support-wheel positions [m] of the California profilograph's frame.
    rn_car : mapping of str to float
        The Ride Number's filter constants (``k1``, ``k2``, ``c``, ``mu``).
    rn_coefficient : float
        The exponent of ``RN = 5 exp(-coefficient * PI)``.
    """

    continuous_iri: pd.Series
    threshold_m_per_km: float
    profilograph: Mapping[str, object]
    wheels: tuple[float, ...]
    rn_car: Mapping[str, float]
    rn_coefficient: float


def threshold_m_per_km(threshold: str | tuple[float, str] | list) -> float:
    """A localized-roughness threshold with its unit (``"160 in/mi"``, ``(2.5, "m/km")``) in m/km.

    Read as `roadprofile.localized_roughness` reads it (the same units and factors).

    Raises
    ------
    ProfileError
        For a threshold without a known unit or not positive.
    """
    if isinstance(threshold, str):
        match = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([A-Za-z/]+)\s*", threshold)
        if match is None:
            raise ProfileError(f"threshold: expected '<value> <unit>', got {threshold!r}")
        value, unit = match.groups()
    elif isinstance(threshold, (tuple, list)) and len(threshold) == 2:
        value, unit = threshold
    else:
        raise ProfileError(f"threshold: expected a value with a unit, got {threshold!r}")
    key = str(unit).strip().lower()
    if key not in THRESHOLD_UNITS:
        raise ProfileError(
            f"threshold: unit {unit!r} unknown; expected one of {', '.join(THRESHOLD_UNITS)}"
        )
    from roadprofile.checks import positive

    return positive(value, "threshold", f"roughness in {key}") * THRESHOLD_UNITS[key]


def _defaults(function) -> dict[str, object]:
    return {
        name: parameter.default
        for name, parameter in inspect.signature(function).parameters.items()
        if parameter.default is not inspect.Parameter.empty
    }


def smoothness_details(result: Smoothness) -> SmoothnessDetails:
    """The `SmoothnessDetails` of a smoothness of one track (the road of an analysis)."""
    import roadprofile as rp

    track = next(iter(result.tracks.values()))
    settings = result.settings
    # the constants live beside the public functions, wherever the library keeps them
    profilograph = import_module(rp.profile_index.__module__)
    ridenumber = import_module(rp.ride_number.__module__)
    return SmoothnessDetails(
        continuous_iri=rp.iri_continuous(track.profile, base_length=settings["base_length_m"]),
        threshold_m_per_km=threshold_m_per_km(settings["threshold"]),
        profilograph=MappingProxyType(_defaults(rp.profile_index)),
        wheels=tuple(float(x) for x in profilograph.FRAMES[_FRAME]),
        rn_car=MappingProxyType(dict(ridenumber.RN_CAR)),
        rn_coefficient=float(ridenumber.RN_COEFFICIENT),
    )
