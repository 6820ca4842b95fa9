"""The IRI a Gaussian road of a fitted ISO 8608 spectrum, and of its class, has on average."""

from __future__ import annotations

import dataclasses
import math

__all__ = ["ExpectedIri", "expected_iri_of"]


@dataclasses.dataclass(frozen=True)
class ExpectedIri:
    """The mean IRI [m/km] of Gaussian roads of a fitted ISO 8608 spectrum and of its class.

    Attributes
    ----------
    fitted : float
        ``roadprofile.iso8608.expected_iri`` of the fitted Gd(n0) and w.
    of_class : float
        The same for the class's geometric mean Gd(n0) and w = 2.
    road_class : str
        The class.
    dx : float or None
        The spacing [m] the values are for (that of the profile: what ``roadprofile.iri``
        computes at it), or None for the IRI's continuous definition.
    class_gd_n0 : float
        The class's geometric mean Gd(n0) [m^3] `of_class` is for.
    """

    fitted: float
    of_class: float
    road_class: str
    dx: float | None
    class_gd_n0: float = math.nan


def expected_iri_of(fit) -> ExpectedIri | None:
    """`ExpectedIri` of an ISO 8608 fit (None for no fit), at the spacing of its profile.

    The ISO 8608 band, cut at the Nyquist frequency of that spacing (which is all such a
    profile can hold).
    """
    if fit is None:
        return None
    from roadprofile import iso8608

    dx = fit.spectrum.meta.get("dx")
    dx = float(dx) if dx else None
    band = iso8608.BAND if dx is None else (iso8608.BAND[0], min(iso8608.BAND[1], 0.5 / dx))
    if band[0] >= band[1]:
        return None
    fitted = iso8608.expected_iri(fit.gd_n0, fit.w, band=band, dx=dx)
    level = iso8608.class_gd_n0(fit.road_class)
    of_class = iso8608.expected_iri(level, iso8608.W, band=band, dx=dx)
    return ExpectedIri(float(fitted), float(of_class), fit.road_class, dx, float(level))
