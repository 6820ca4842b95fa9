"""Length units: their names, the unit of each quantity from the file or ``units=``, and
the notes that say when metres were assumed.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

from roadprofile.io.messages import clip
from roadprofile.profile import ProfileError

__all__ = [
    "UNITS",
    "QUANTITIES",
    "unit_factor",
    "canonical",
    "split_units",
    "resolve_unit",
    "assumed_units",
    "overridden_units",
    "merge_notes",
]

# unit name -> metres per unit (lower-case; aliases included)
UNITS: Mapping[str, float] = {
    "m": 1.0,
    "meter": 1.0,
    "meters": 1.0,
    "metre": 1.0,
    "metres": 1.0,
    "mm": 1e-3,
    "millimeter": 1e-3,
    "millimeters": 1e-3,
    "millimetre": 1e-3,
    "millimetres": 1e-3,
    "cm": 1e-2,
    "km": 1e3,
    "in": 0.0254,
    "inch": 0.0254,
    "inches": 0.0254,
    "ft": 0.3048,
    "foot": 0.3048,
    "feet": 0.3048,
    "mi": 1609.344,
    # texture and laser profilers report micrometres; US practice also uses mils
    "um": 1e-6,
    "\u00b5m": 1e-6,
    "micron": 1e-6,
    "microns": 1e-6,
    "micrometer": 1e-6,
    "micrometers": 1e-6,
    "micrometre": 1e-6,
    "micrometres": 1e-6,
    "mil": 25.4e-6,
    "mils": 25.4e-6,
    "thou": 25.4e-6,
}
# the canonical spelling of every unit, for messages and meta
_CANONICAL = {1.0: "m", 1e-3: "mm", 1e-2: "cm", 1e3: "km", 0.0254: "in", 0.3048: "ft"}
_CANONICAL.update({1609.344: "mi", 1e-6: "um", 25.4e-6: "mil"})
_ASSUMED = "units not given; assumed metres"
# the note of a declared unit that units= overrides (`resolve_unit`), read back by
# `overridden_units`: both units are canonical names, so the note parses back exactly
_OVERRIDDEN = "{what} unit '{given}' from units=, not the '{declared}' the file declares"
QUANTITIES = ("distance", "elevation")


def unit_factor(unit: str, where: str) -> float:
    """Metres per `unit`; `where` names the file and field for the error message."""
    factor = UNITS.get(unit.strip().lower())
    if factor is None:
        known = ", ".join(sorted(set(_CANONICAL.values())))
        raise ProfileError(f"{where}: unknown length unit {clip(unit)!r}; expected one of {known}")
    return factor


def canonical(unit: str) -> str:
    """The usual spelling of a known unit (``"metres"`` -> ``"m"``)."""
    return _CANONICAL[UNITS[unit.strip().lower()]]


def split_units(units: Any) -> tuple[str | None, str | None]:
    """``units=`` as (distance unit, elevation unit).

    A string is the elevation unit; a pair is (distance, elevation); a mapping has the
    keys ``"distance"`` and/or ``"elevation"``.
    """
    if units is None:
        return None, None
    if isinstance(units, str):
        pair: tuple[Any, Any] = (None, units)
    elif isinstance(units, Mapping):
        extra = set(units) - {"distance", "elevation"}
        if extra:
            raise ProfileError(
                f"units: unknown key(s) {sorted(extra)}; expected 'distance', 'elevation'",
                parameter="units",
            )
        pair = (units.get("distance"), units.get("elevation"))
    elif isinstance(units, Sequence) and len(units) == 2:
        pair = (units[0], units[1])
    else:
        raise ProfileError(
            f"units: expected a unit name (elevation), a (distance, elevation) pair or a "
            f"mapping, got {units!r}",
            parameter="units",
        )
    for unit in pair:
        if unit is not None:
            if not isinstance(unit, str):
                raise ProfileError(f"units: expected unit names, got {unit!r}", parameter="units")
            unit_factor(unit, "units")
    return pair


def resolve_unit(
    declared: str | None, given: str | None, what: str, where: str, notes: list[str]
) -> tuple[float, str]:
    """The unit of a quantity from the file (`declared`) or ``units=`` (`given`).

    Neither: metres, and a note says so. Both and different: `given` wins (the caller
    says on purpose what the values are, e.g. for a file whose header is wrong), and a
    note says what the file declared (`overridden_units` reads it back).
    """
    if declared is not None:
        factor = unit_factor(declared, f"{where}: {what} unit")
        if given is None:
            return factor, canonical(declared)
        wins = unit_factor(given, "units")
        if wins != factor:
            notes.append(
                _OVERRIDDEN.format(what=what, given=canonical(given), declared=canonical(declared))
            )
        return wins, canonical(given)
    if given is not None:
        return unit_factor(given, "units"), canonical(given)
    notes.append(f"{what} {_ASSUMED}")
    return 1.0, "m"


def assumed_units(notes: list[str]) -> tuple[str, ...]:
    """The quantities whose unit `resolve_unit` assumed (metres), from its notes."""
    return tuple(what for what in QUANTITIES if f"{what} {_ASSUMED}" in notes)


# a note of `resolve_unit` that ``units=`` overrode a declared unit (compiled once)
_OVERRIDDEN_NOTE = re.compile(
    re.escape(_OVERRIDDEN)
    .replace(r"\{what\}", "(?P<what>\\w+)")
    .replace(r"\{given\}", r"\S+")
    .replace(r"\{declared\}", "(?P<declared>\\S+)")
)


def overridden_units(notes: list[str]) -> dict[str, str]:
    """{quantity: the unit the file declared} for each unit ``units=`` overrode, read
    from the notes of `resolve_unit`."""
    found = {}
    for note in notes:
        match = _OVERRIDDEN_NOTE.fullmatch(note)
        if match:
            found[match["what"]] = match["declared"]
    return found


def merge_notes(notes: list[str]) -> list[str]:
    """Join the two "units not given" notes into one when both quantities lack a unit."""
    both = [f"{what} {_ASSUMED}" for what in ("distance", "elevation")]
    if all(note in notes for note in both):
        first = notes.index(both[0])
        rest = [note for note in notes if note not in both]
        return [*rest[:first], f"distance and elevation {_ASSUMED}", *rest[first:]]
    return notes
