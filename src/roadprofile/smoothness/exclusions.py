"""Exclusions (leave-outs): stretches of a profile left out of its statistics, the one rule.

`exclude` records them on a profile; `mark` marks a per-segment or per-stretch result;
`included` is the mask of what the overall values average over. Every statistic of
`roadprofile.smoothness` that reports segments or stretches uses these three.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from roadprofile.checks import checked_profile
from roadprofile.profile import Profile, ProfileError

__all__ = [
    "Exclusion",
    "checked",
    "common",
    "exclude",
    "excluded",
    "included",
    "included_length",
    "mark",
    "note",
    "of",
    "overlapping",
    "renamed",
    "shared",
]

#: one stretch left out: (start [m], end [m], reason)
Exclusion = tuple[float, float, str]

# a stretch may reach this far [m] beyond the profile's ends (floating-point sums)
_SLACK_M = 1e-9


def exclude(profile: Profile, stretches: Iterable) -> Profile:
    """The profile with stretches left out of its statistics (bridges, railroad crossings).

    Parameters
    ----------
    profile : Profile
        The road [m]. It is not changed.
    stretches : iterable of (start, end, reason)
        Each stretch [m] along the profile's distance, ``start < end``, within
        ``profile.start`` to ``profile.end``, with a reason (text, e.g. ``"bridge"``).
        They may come in any order but must not overlap (they may touch). Stretches already
        on the profile (``meta["exclusions"]``) are kept and checked with the new ones.

    Returns
    -------
    Profile
        The same samples; ``meta["exclusions"]`` lists the stretches as
        ``(start, end, reason)`` tuples sorted by start.

    Raises
    ------
    ProfileError
        Naming the stretch (parameter ``stretches``): not a (start, end, reason) triple, a
        non-finite number, an end not after its start, a stretch outside the profile, or
        two stretches that overlap.

    Notes
    -----
    The profile stays continuous through an excluded stretch: the quarter car of the IRI
    and Ride Number, the profilograph's frame, the straightedge and every filter still run
    over it, as ASTM E1926 asks of the IRI (the filter is not restarted) and as ProVAL's
    leave-outs do [1]_ [2]_. What changes is what the statistics report:

    - per segment or stretch (IRI, MRI, HRI, Ride Number, Profile Index, must-grind bumps,
      localized roughness, straightedge exceedances), each row that overlaps an exclusion
      is marked with its reason (`mark`);
    - the overall values (IRI, MRI, HRI, Ride Number, Profile Index) are computed over
      the included length only (`included`).

    A row ``[a, b)`` overlaps the exclusion ``[s, e)`` when ``a < e`` and ``s < b``:
    touching is not overlapping. A sample (a slope interval by its centre, a trace sample)
    is excluded when ``s <= x < e``.

    References
    ----------
    .. [1] ASTM E1926-08 (2015), Standard Practice for Computing International Roughness
       Index of Roads from Longitudinal Profile Measurements (the filter runs over the
       whole profile; IRI of a section is the average over its length).
    .. [2] Chang, G. K. et al. ProVAL (Profile Viewing and AnaLysis) user's guide, FHWA /
       The Transtec Group: the Smoothness Assurance module's leave-outs (bridges,
       railroad crossings) excluded from the pay segments while the filters run through.
    """
    profile = checked_profile(profile)
    rows = _sorted([*of(profile), *(_stretch(item, profile) for item in _items(stretches))])
    return profile.derive(
        step="excluded " + ", ".join(_name(row) for row in rows) if rows else "excluded none",
        meta={"exclusions": tuple(rows)},
    )


def checked(stretches: Iterable) -> tuple[Exclusion, ...]:
    """The stretches checked as `exclude` checks them, before any profile is at hand.

    Each must be a (start, end, reason) with finite numbers [m] and the end after the
    start, and no two may overlap; whether they lie inside a profile is `exclude`'s to
    say. Returns them sorted by start; raises the ProfileError `exclude` would.
    """
    return tuple(_sorted([_stretch(item) for item in _items(stretches)]))


def renamed(
    error: ProfileError, parameter: str, *, within: str | None = None, where: str | None = None
) -> ProfileError:
    """The error of `exclude` or `checked`, which name their argument ``stretches``, as the
    error of the option or parameter `parameter` that gave the stretches: ``parameter:
    [within: ]what``, or ``where: parameter: ...`` (a manifest line, then no parameter).
    """
    text = str(error).removeprefix("stretches: ")
    message = f"{parameter}: {within}: {text}" if within else f"{parameter}: {text}"
    if where:
        return ProfileError(f"{where}: {message}")
    return ProfileError(message, parameter=parameter)


def _sorted(rows: list) -> list:
    rows.sort(key=lambda row: (row[0], row[1]))
    for before, after in zip(rows, rows[1:], strict=False):
        if after[0] < before[1]:
            raise ProfileError(
                f"stretches: {_name(after)} overlaps {_name(before)}",
                parameter="stretches",
            )
    return rows


def _items(stretches) -> list:
    if isinstance(stretches, (str, bytes)) or not isinstance(stretches, Iterable):
        raise ProfileError(
            f"stretches: expected a sequence of (start, end, reason), got {stretches!r}",
            parameter="stretches",
        )
    return list(stretches)


def _name(row) -> str:
    start, end, reason = row
    return f"{start:g} to {end:g} m ({reason})" if reason else f"{start:g} to {end:g} m"


def _stretch(item, profile: Profile | None = None) -> Exclusion:
    """One (start, end, reason), checked (against `profile`, if given)."""
    try:
        start, end, reason = item
    except (TypeError, ValueError):
        raise ProfileError(
            f"stretches: expected (start, end, reason), got {item!r}", parameter="stretches"
        ) from None
    try:
        start, end = float(start), float(end)
    except (TypeError, ValueError):
        raise ProfileError(
            f"stretches: {item!r}: start and end must be numbers [m]", parameter="stretches"
        ) from None
    reason = "" if reason is None else str(reason).strip()
    row = (start, end, reason)
    if not (math.isfinite(start) and math.isfinite(end)):
        raise ProfileError(
            f"stretches: {_name(row)}: start and end must be finite", parameter="stretches"
        )
    if end <= start:
        raise ProfileError(
            f"stretches: {_name(row)}: the end must be after the start", parameter="stretches"
        )
    if profile is not None and (
        start < profile.start - _SLACK_M or end > profile.end + _SLACK_M
    ):
        raise ProfileError(
            f"stretches: {_name(row)} is outside the profile "
            f"({profile.start:g} to {profile.end:g} m)",
            parameter="stretches",
        )
    return row


def of(profile: Profile) -> tuple[Exclusion, ...]:
    """The exclusions of `profile` (``meta["exclusions"]``), sorted by start; () if none."""
    return tuple(tuple(row) for row in profile.meta.get("exclusions", ()))


def shared(left: Profile, right: Profile) -> tuple[Profile, Profile]:
    """Two wheel paths that both carry the exclusions of either (MRI, HRI, RN of a pair).

    A stretch on both is kept once; stretches that overlap without being the same raise a
    ProfileError naming them (as `exclude`). Without exclusions the paths are returned as
    they are.
    """
    left, right = common((left, right))
    return left, right


def common(profiles: Iterable[Profile]) -> tuple[Profile, ...]:
    """Profiles of one road that each carry the exclusions of any (the passes of a section
    and their average, the two wheel paths of a pair).

    A stretch on several is kept once; stretches that overlap without being the same, or
    that lie outside one of the profiles, raise a ProfileError naming them (as `exclude`).
    When all carry the same exclusions (or none) they are returned as they are.
    """
    profiles = tuple(profiles)
    found = [of(p) for p in profiles]
    if all(rows == found[0] for rows in found):
        return profiles
    rows = sorted(set().union(*found))
    bare = {"exclusions": ()}
    step = "exclusions shared with the road's other profiles"
    return tuple(exclude(p.derive(step=step, meta=bare), rows) for p in profiles)


def included(profile: Profile, positions) -> np.ndarray:
    """True where a position [m] lies in no exclusion of `profile` (``s <= x < e``)."""
    x = np.asarray(positions, dtype=float)
    keep = np.ones(x.shape, dtype=bool)
    for start, end, _ in of(profile):
        keep &= ~((x >= start) & (x < end))
    return keep


def included_length(profile: Profile) -> float:
    """The length [m] of `profile` in no exclusion (its length without exclusions)."""
    left = sum(min(end, profile.end) - max(start, profile.start) for start, end, _ in of(profile))
    return float(profile.length - max(left, 0.0))


def note(profile: Profile, where: str = "", units: str = "si") -> str | None:
    """What the overall values of `profile` are over, for a report; None without exclusions.

    ``"overall values over the included 1850 m of 2000 m (excluded: 100 to 150 m (rail))"``;
    with ``units="us"`` the lengths are in feet.
    """
    from roadprofile.unitsystem import M_PER_FT, check_units

    rows = of(profile)
    if not rows:
        return None
    scale, unit = (1.0, "m") if check_units(units) == "si" else (1.0 / M_PER_FT, "ft")

    def stretch(row) -> str:
        start, end, reason = row
        text = f"{start * scale:.6g} to {end * scale:.6g} {unit}"
        return f"{text} ({reason})" if reason else text

    lead = f"{where}: " if where else ""
    return (
        f"{lead}overall values over the included {included_length(profile) * scale:.6g} "
        f"{unit} of {profile.length * scale:.6g} {unit} "
        f"(excluded: {', '.join(stretch(row) for row in rows)})"
    )


def overlapping(profile: Profile, left, right) -> np.ndarray:
    """The reasons of the exclusions each row ``[left[j], right[j])`` overlaps [m].

    Returns
    -------
    numpy.ndarray of str
        Per row, the reasons joined by ``"; "`` (``"excluded"`` for a stretch without a
        reason); ``""`` where the row overlaps none.
    """
    lo, hi = np.asarray(left, dtype=float), np.asarray(right, dtype=float)
    marks = [[] for _ in range(lo.size)]
    for start, end, reason in of(profile):
        for j in np.flatnonzero((lo < end) & (start < hi)):
            marks[j].append(reason or "excluded")
    return np.array(["; ".join(m) for m in marks], dtype=object)


def _bounds(result):
    """``(left, right)`` [m] of each row of a per-segment or per-stretch result."""
    import pandas as pd

    from roadprofile import unitsystem

    index = result.index
    if isinstance(index, pd.IntervalIndex):
        scale = unitsystem.M_PER_FT if str(index.name).endswith("_ft") else 1.0
        return index.left.to_numpy() * scale, index.right.to_numpy() * scale
    if isinstance(result, pd.DataFrame):
        for suffix, scale in (("_m", 1.0), ("_ft", unitsystem.M_PER_FT)):
            if f"start{suffix}" in result and f"end{suffix}" in result:
                return (
                    result[f"start{suffix}"].to_numpy(float) * scale,
                    result[f"end{suffix}"].to_numpy(float) * scale,
                )
    raise ProfileError(
        "result: expected segments (an IntervalIndex of distances) or stretches "
        "(start_m and end_m columns)",
        parameter="result",
    )


def mark(result, profile: Profile):
    """`result`, per segment or per stretch, marked with the exclusions of `profile`.

    The one rule of every per-segment and per-stretch result: when `profile` has
    exclusions, each row says the reason of those it overlaps (``""`` for none):

    - a DataFrame in a column ``excluded``;
    - a Series (which has no room for a column) in ``attrs["excluded"]``, a tuple
      aligned with its rows (read it with `excluded`);

    and both carry ``attrs["exclusions"]``, the stretches. Without exclusions `result` is
    returned as it is.

    Parameters
    ----------
    result : pandas.Series or pandas.DataFrame
        Rows that are segments (a left-closed IntervalIndex ``distance_m`` or
        ``distance_ft``, as `roadprofile.iri` returns) or stretches (columns ``start_m``
        and ``end_m``, or ``start_ft`` and ``end_ft``).
    profile : Profile
        The profile `result` comes from.

    Returns
    -------
    pandas.Series or pandas.DataFrame
        A marked copy; `result` is not changed.
    """
    import pandas as pd

    rows = of(profile)
    if not rows:
        return result
    reasons = overlapping(profile, *_bounds(result))
    out = result.copy()
    if isinstance(out, pd.DataFrame):
        out["excluded"] = reasons
    else:
        out.attrs["excluded"] = tuple(reasons)
    out.attrs["exclusions"] = rows
    return out


def excluded(result):
    """The reasons per row of a result `mark` marked, as a Series (``""``: not excluded).

    A result without exclusions gives ``""`` for every row.
    """
    import pandas as pd

    if isinstance(result, pd.DataFrame) and "excluded" in result:
        return result["excluded"].rename("excluded")
    reasons = result.attrs.get("excluded", ("",) * len(result))
    return pd.Series(list(reasons), index=result.index, name="excluded", dtype=object)
