"""Reading an open source: the format chosen, the options checked against it, the format's
reader run and its table made a `Profile`; every channel of a file on one grid; the
messages of errors kept short and naming the file.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from roadprofile.checks import number, one_of
from roadprofile.io.assemble import GAPS, IMPLAUSIBLE, check_missing, to_profile
from roadprofile.io.registry import format_for_reading
from roadprofile.io.units import assumed_units, merge_notes, overridden_units
from roadprofile.processing import earlier
from roadprofile.profile import Profile, ProfileError

__all__ = ["fill_options", "read_profile", "read_all_channels", "named_error", "naming"]

_OPTIONS = ("units", "channel", "v")
# the parameters of `read`: an error about one of them starts with its name
_PARAMETERS = (
    "format", "units", "dx", "channel", "v", "gaps", "max_gap", "missing", "implausible"
)
_MESSAGE_CHARS = 600  # a longer message (beyond the file name) is cut in the middle


def read_all_channels(source, label, stem, format, units, dx, checks, stream):
    """`read_channels` of an open source."""
    # the readers keep what every channel shares (the parsed table) in source.cache
    source.cache["channels"] = True
    fmt = format_for_reading(label, source, format, suffix=not stream)
    listed = fmt.channels(label, source) if fmt.channels else [("", {})]
    if not listed:  # never an empty dict: a file with no elevation channel is an error
        raise ProfileError(f"{label}: no elevation channel; expected a road profile")
    keys = _unique([key for key, _ in listed])
    profiles: dict[str, Profile] = {}
    for key, (_, choice) in zip(keys, listed, strict=True):
        options = {"units": units, "channel": None, "v": None, **choice}
        try:
            profile = read_profile(source, label, stem, fmt.name, options, dx, checks, stream,
                                   key=key or None)
        except ProfileError as exc:
            if not key:  # the file's one channel (or none): the error is the file's
                raise
            raise ProfileError(f"channel {key!r}: {exc}", mentions=exc.mentions) from exc
        if not key:  # the file's one channel, named by what its reader found
            key = str(profile.meta.get("channel", "elevation"))
            profile = profile.derive(**_as_channel(key, label, stem))
        profiles[key] = profile
    return _on_one_grid(profiles)


def _as_channel(key: str, label, stem: str) -> dict[str, Any]:
    """What makes a profile read channel `key` of a file (`Profile.derive`'s step, name and
    meta): the one rule of `read_channels`' names."""
    return {"step": f"channel {key!r} of {label.name}", "name": f"{stem}:{key}",
            "meta": {"channel": key}}


def fill_options(gaps: Any, max_gap: Any, missing: Any, implausible: Any) -> dict[str, Any]:
    """The checked `gaps`, `max_gap`, `missing` and `implausible` options of `read`."""
    one_of(gaps, GAPS, "gaps")
    one_of(implausible, IMPLAUSIBLE, "implausible")
    limit = number(max_gap)
    if isinstance(max_gap, bool) or not limit > 0:  # also NaN
        raise ProfileError(
            f"max_gap: expected the longest gap to fill, a positive length in metres (inf for "
            f"any), got {max_gap!r}",
            parameter="max_gap",
        )
    return {
        "gaps": gaps,
        "max_gap": limit,
        "missing": check_missing(missing),
        "implausible": implausible,
    }


def _unique(keys: list[str]) -> list[str]:
    """`keys`, a repeated one with its index appended (``"Elev (1)"``)."""
    return [key if keys.count(key) == 1 else f"{key} ({i})" for i, key in enumerate(keys)]


def _on_one_grid(profiles: dict[str, Profile]) -> dict[str, Profile]:
    """The channels cut (or, off the grid, interpolated) to the distances all of them cover."""
    grids = {(p.n, p.dx, p.start) for p in profiles.values()}
    if len(grids) <= 1:
        return profiles
    first = max(profiles.values(), key=lambda p: p.start)
    stop = min(p.end for p in profiles.values())
    if stop - first.start < first.dx:
        raise ProfileError(
            f"the channels cover no common distances (from {first.start:g} m to {stop:g} m); "
            f"expected channels along one stretch of road"
        )
    n = int(np.floor((stop - first.start) / first.dx + 1e-9)) + 1
    grid = first.start + first.dx * np.arange(n)
    step = f"cut to {first.start:g} m to {grid[-1]:g} m, the distances every channel covers"
    result = {}
    for key, p in profiles.items():
        offset = (first.start - p.start) / p.dx
        if p.dx == first.dx and abs(offset - round(offset)) < 1e-6:
            i0 = int(round(offset))
            z = p.elevation[i0 : i0 + n]
        else:
            z = np.interp(grid, p.distance, p.elevation)
            step = f"{step} (interpolated linearly onto the grid of the others)"
        result[key] = p.derive(z, start=first.start, dx=first.dx, step=step)
    return result


def named_error(
    message: str, where: str, of: ProfileError | None = None
) -> ProfileError | None:
    """The error of `message`, short and naming the file `where`; None if it is already.

    A message about a parameter keeps the parameter's name first. The error keeps the
    `ProfileError.parameter` and `ProfileError.mentions` of `of`, the error of `message`.
    """
    keep = {"parameter": of.parameter, "mentions": of.mentions} if of is not None else {}
    long = len(message) > _MESSAGE_CHARS + len(where)
    if where in message and not long:
        return None
    if long:  # a value quoted in full: keep the start (the file, the line) and the end
        half = _MESSAGE_CHARS // 2
        cut = len(message) - 2 * half
        message = f"{message[:half]} [... {cut} characters ...] {message[-half:]}"
    if where in message:
        return ProfileError(message, **keep)
    if message.split(":", 1)[0] in _PARAMETERS:
        return ProfileError(f"{message} (reading {where})", **keep)
    return ProfileError(f"{where}: {message}", **keep)


@contextmanager
def naming(where: str) -> Iterator[None]:
    """A `ProfileError` raised within made short and naming the file `where` (`named_error`)."""
    try:
        yield
    except ProfileError as exc:
        named = named_error(str(exc), where, exc)
        if named is None:
            raise
        raise named from exc


def read_profile(source, path, name, format, options, dx, checks, stream, *,
                 key: str | None = None) -> Profile:
    """The profile `path` holds, as `read` makes it; with `key`, as channel `key` of it
    (`read_channels`: named, stepped and marked as `_as_channel` says, made once)."""
    fmt = format_for_reading(path, source, format, suffix=not stream)
    for option in _OPTIONS:
        if options[option] is not None and option not in fmt.options:
            raise ProfileError(
                f"{option}: not used by the {fmt.name} format of {path}; leave it out",
                parameter=option,
            )
    # huge numbers in a file overflow to inf on the way; every result is checked for being
    # finite (an error naming the file), so numpy's overflow warnings would only be noise
    with np.errstate(over="ignore", invalid="ignore"):
        raw = fmt.reader(path, source, **{k: options[k] for k in _OPTIONS if k in fmt.options})
        raw.meta["units_assumed"] = assumed_units(raw.notes)
        declared = overridden_units(raw.notes)
        if declared:
            raw.meta["units_declared"] = declared
        raw.meta.setdefault("header", {})
        # the history the file records is of earlier steps, not of this read (processing)
        history = [
            *earlier(raw.history), f"read {fmt.name} file {path.name}", *merge_notes(raw.notes)
        ]
        if key is None:
            return to_profile(raw, path=path, dx=dx, history=history, name=name, **checks)
        channel = _as_channel(key, path, name)
        return to_profile(raw, path=path, dx=dx, history=history, name=channel["name"],
                          then=(channel["step"], channel["meta"]), **checks)
