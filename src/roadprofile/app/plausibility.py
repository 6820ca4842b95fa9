"""What no road gives (likely unit mistakes), filled dropouts and assumed units: warnings."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from roadprofile.profile import Profile

__all__ = [
    "FILLED_WARNING_FRACTION",
    "PLAUSIBLE_IRI_M_PER_KM",
    "PLAUSIBLE_STEP_SLOPE",
    "assumed_units",
    "assumed_units_note",
    "filled_warnings",
    "implausible",
]

#: IRI no road has [m/km]: the IRI scale of Sayers, Gillespie & Queiroz (1986, World Bank
#: Technical Paper 45, Fig. 1.3) ends near 20 m/km for rough unpaved roads; a value above
#: the upper bound, or below the lower (a tenth of a new runway's), points at a unit mistake.
PLAUSIBLE_IRI_M_PER_KM = (0.05, 30.0)
#: Largest plausible elevation change between adjacent samples, as a slope [m/m]: a 45°
#: step; joints, faults and potholes stay well below it at profiler spacings.
PLAUSIBLE_STEP_SLOPE = 1.0
# (unit, metres per unit) that a too rough profile may really be in, the likeliest first
_SMALLER_UNITS = (("mm", 1e-3), ("in", 0.0254), ("cm", 1e-2), ("um", 1e-6))


def implausible(label: str, profile: Profile, iri: float | None) -> list[str]:
    """Warnings for results no road gives, each naming the likely unit mistake.

    Two checks: elevation steps between adjacent samples steeper than
    `PLAUSIBLE_STEP_SLOPE`, and an IRI outside `PLAUSIBLE_IRI_M_PER_KM`. The elevation
    unit of the file (``meta["units"]``, or metres assumed) is named with the unit that
    would make the result plausible.
    """
    unit = _elevation_unit(profile)
    found: list[str] = []
    z = profile.elevation
    if z.size > 1:
        slope = float(np.max(np.abs(np.diff(z)))) / profile.dx
        if slope > PLAUSIBLE_STEP_SLOPE:
            found.append(
                f"{label}: elevation steps up to {slope * profile.dx:.3g} m between samples "
                f"{profile.dx:g} m apart (a slope of {slope:.3g}): no road surface has them; "
                f"the elevations were read in {unit}: are they in mm? (--units mm)"
            )
    if iri is None or not math.isfinite(iri):
        return found
    low, high = PLAUSIBLE_IRI_M_PER_KM
    if iri > high:
        guess = next(((u, f) for u, f in _SMALLER_UNITS if low * 10 <= iri * f <= high), None)
        hint = (
            f"if the elevations are in {guess[0]}, the IRI is {iri * guess[1]:.3g} m/km "
            f"(--units {guess[0]})"
            if guess
            else "check the elevation unit (--units)"
        )
        found.append(
            f"{label}: IRI {iri:.4g} m/km, rougher than any road (the IRI scale ends near "
            f"20 m/km, for rough unpaved roads); the elevations were read in {unit}: {hint}"
        )
    elif iri < low:
        found.append(
            f"{label}: IRI {iri:.3g} m/km, smoother than any measured road; the elevations "
            f"were read in {unit}: if they are in metres, the IRI is "
            f"{iri / _unit_metres(unit):.3g} m/km (--units m)"
            if unit != "m"
            else f"{label}: IRI {iri:.3g} m/km, smoother than any measured road: check the "
            "elevation unit (--units)"
        )
    return found


#: Share of a profile resting on filled dropouts above which every output warns.
FILLED_WARNING_FRACTION = 0.10


def filled_warnings(label: str, profile: Profile) -> list[str]:
    """A warning when more than `FILLED_WARNING_FRACTION` of `profile` is filled, not measured."""
    from roadprofile.gaps import total_fraction

    fraction = total_fraction(profile)
    if fraction <= FILLED_WARNING_FRACTION:
        return []
    return [
        f"{label}: {100 * fraction:.3g} % of the profile is filled dropouts, not measured: its "
        "results rest on interpolated data (see each segment's filled fraction)"
    ]


def _elevation_unit(profile: Profile) -> str:
    units = profile.meta.get("units")
    if isinstance(units, Mapping) and units.get("elevation"):
        return str(units["elevation"])
    return "m"


def _unit_metres(unit: str) -> float:
    """Metres per `unit`, as the readers know the unit names (1 for an unknown one)."""
    from roadprofile.io.units import UNITS

    return UNITS.get(unit.lower(), 1.0)


def assumed_units(profile: Profile) -> tuple[str, ...]:
    """The quantities whose unit the file did not give (``meta["units_assumed"]``)."""
    return tuple(profile.meta.get("units_assumed") or ())


def assumed_units_note(label: str, profile: Profile) -> str | None:
    """The note that a profile's units were assumed (``meta["units_assumed"]``), or None."""
    quantities = assumed_units(profile)
    if not quantities:
        return None
    plural = "s" if len(quantities) > 1 else ""
    return (
        f"{label}: {' and '.join(quantities)} unit{plural} not given in the file; "
        "metres assumed (--units to say)"
    )
