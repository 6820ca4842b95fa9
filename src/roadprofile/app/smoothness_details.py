"""What a view shows of a road's smoothness beyond `roadprofile.app.smoothness.Smoothness`.

The continuous IRI trace the localized roughness was found on, its threshold in m/km, and the
parameters and constants the profilograph and the Ride Number ran with: computed here, so
that the HTML report only formats them.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

    from roadprofile.app.smoothness import Smoothness

__all__ = ["SmoothnessDetails", "smoothness_details"]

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


def _defaults(function) -> dict[str, object]:
    return {
        name: parameter.default
        for name, parameter in inspect.signature(function).parameters.items()
        if parameter.default is not inspect.Parameter.empty
    }


def smoothness_details(result: Smoothness) -> SmoothnessDetails:
    """The `SmoothnessDetails` of a smoothness of one track (the road of an analysis)."""
    import roadprofile as rp
    from roadprofile.smoothness.continuous import parse_threshold
    from roadprofile.smoothness.profilograph import FRAMES
    from roadprofile.smoothness.ridenumber import RN_CAR, RN_COEFFICIENT

    track = next(iter(result.tracks.values()))
    settings = result.settings
    return SmoothnessDetails(
        continuous_iri=rp.iri_continuous(track.profile, base_length=settings["base_length_m"]),
        threshold_m_per_km=parse_threshold(settings["threshold"]),
        profilograph=MappingProxyType(_defaults(rp.profile_index)),
        wheels=tuple(float(x) for x in FRAMES[_FRAME]),
        rn_car=MappingProxyType(dict(RN_CAR)),
        rn_coefficient=float(RN_COEFFICIENT),
    )
