"""Discrete road events added to a profile: bumps, potholes, cleats, steps and speed humps.

`add_event` returns a new profile with one event of a named shape (the keys of `SHAPES`)
added to the elevations, centred at a distance, and recorded in ``meta["events"]`` and the
history.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from roadprofile.checks import checked_profile, positive
from roadprofile.processing import records
from roadprofile.profile import Profile, ProfileError

__all__ = ["SHAPES", "add_event"]

# where an edge falls on a sample, within this fraction of dx it counts as on the sample
_ON_SAMPLE = 1e-6


def _haversine(u: np.ndarray, height: float, length: float) -> np.ndarray:
    # h cos^2(pi u) = h (1 - cos(2 pi s / L)) / 2 with s = x - (at - L/2): one cosine period
    return np.where(np.abs(u) <= 0.5, height * np.cos(np.pi * u) ** 2, 0.0)


def _triangular(u: np.ndarray, height: float, length: float) -> np.ndarray:
    return height * np.clip(1.0 - 2.0 * np.abs(u), 0.0, None)


def _rectangular(u: np.ndarray, height: float, length: float) -> np.ndarray:
    # half-open [at - L/2, at + L/2): a length of k spacings covers exactly k samples
    return np.where((u >= -0.5) & (u < 0.5), height, 0.0)


def _step(u: np.ndarray, height: float, length: float) -> np.ndarray:
    # a linear ramp over `length`, then the new level to the end of the profile
    return height * np.clip(u + 0.5, 0.0, 1.0)


def _circular_arc(u: np.ndarray, height: float, length: float) -> np.ndarray:
    # chord L, rise h: radius R = L^2 / (8 h) + h / 2 (the intersecting chords,
    # (L/2)^2 = h (2R - h)); z = h - (R - sqrt(R^2 - s^2)), written as
    # h - s^2 / (R + sqrt(R^2 - s^2)) so that the small sag keeps its digits
    radius = length**2 / (8.0 * height) + 0.5 * height
    s = np.clip(u, -0.5, 0.5) * length
    z = height - s**2 / (radius + np.sqrt(radius**2 - s**2))
    return np.where(np.abs(u) <= 0.5, np.clip(z, 0.0, None), 0.0)


@dataclass(frozen=True)
class _Shape:
    profile: Callable[[np.ndarray, float, float], np.ndarray]
    sign: int  # +1: height > 0, -1: height < 0, 0: either
    lasting: bool  # the offset stays after the event (a step)
    what: str


#: Event shapes by name: the elevation offset as a function of ``u = (x - at) / length``.
SHAPES = {
    "haversine": _Shape(_haversine, 0, False, "a haversine (one cosine period) bump or dip"),
    "rectangular": _Shape(_rectangular, 0, False, "a rectangular cleat or slot"),
    "triangular": _Shape(_triangular, 0, False, "a triangular bump or dip"),
    "pothole": _Shape(_rectangular, -1, False, "a sharp-edged flat-bottomed pothole"),
    "step": _Shape(_step, 0, True, "a step (joint or fault) with a linear ramp"),
    "speed_hump": _Shape(_circular_arc, +1, False, "a circular-arc (round-top) speed hump"),
}

# a bump must cover samples to exist on the profile: at least this many spacings long
_MIN_SPACINGS = 2


def _number(value: Any, name: str, quantity: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if isinstance(value, bool) or not math.isfinite(number):
        raise ProfileError(f"{name}: expected a finite {quantity}, got {value!r}", parameter=name)
    return number


def _height(shape: str, value: Any, length: float) -> float:
    height = _number(value, "height", "height in metres (up positive)")
    sign = SHAPES[shape].sign
    if height == 0:
        raise ProfileError(
            f"height: expected a non-zero height in metres for a {shape}, got 0",
            parameter="height",
        )
    if sign < 0 and height > 0:
        raise ProfileError(
            f"height: a pothole goes down: expected a negative height in metres (its bottom "
            f"relative to the road; 30 mm deep is -0.03), got {height:g}",
            parameter="height",
        )
    if sign > 0 and height < 0:
        raise ProfileError(
            f"height: a {shape} rises: expected a positive height in metres, got {height:g} "
            "(for a dip, use a haversine or a pothole)",
            parameter="height",
        )
    if shape == "speed_hump" and height > 0.5 * length:
        raise ProfileError(
            f"height: a circular-arc hump rises at most half its length ({0.5 * length:g} m), "
            f"got {height:g} m",
            parameter="height",
        )
    return height


@records()
def add_event(profile: Profile, shape: str, *, at: float, height: float, length: float) -> Profile:
    """The profile with a discrete event of a named shape added to its elevations.

    The event spans ``[at - length/2, at + length/2]`` (`at` is its centre, on the
    profile's distance axis) and is added to the elevations there; the road around it is
    unchanged (a step: raised or lowered by `height` from its end to the end of the
    profile). With ``u = (x - at) / length`` and ``|u| <= 1/2`` the offset is:

    ``"haversine"``
        ``height cos^2(pi u) = height (1 - cos(2 pi s / length)) / 2``, s from the event's
        start: a bump (or a dip, with a negative height) whose slope is zero at both ends
        (C1 with the road) and whose area is ``height * length / 2``.
    ``"rectangular"``
        ``height`` on the half-open span ``[at - length/2, at + length/2)``: a cleat (or a
        slot); a length of k sample spacings covers exactly k samples, area
        ``height * length``.
    ``"triangular"``
        ``height (1 - 2 |u|)``: peak at `at`, area ``height * length / 2``.
    ``"pothole"``
        ``height`` on ``[at - length/2, at + length/2)`` with ``height < 0``: a sharp-edged
        flat-bottomed hole, `height` its bottom relative to the road (30 mm deep is
        ``height=-0.03``; a positive height is an error).
    ``"step"``
        a joint or fault: a linear ramp from 0 at ``at - length/2`` to `height` at
        ``at + length/2``, then `height` to the end of the profile. `length` is the ramp's
        length; one shorter than `dx` is an abrupt step between two samples.
    ``"speed_hump"``
        the round-top (circular-arc) road hump of the Transport and Road Research
        Laboratory: an arc of a circle of radius ``R = length^2 / (8 height) + height/2``
        through the road at both ends, ``z = height - (R - sqrt(R^2 - s^2))`` with
        ``s = x - at``. The standard UK hump is 3.7 m long and up to 100 mm high (Watts
        1973: 12 ft, 4 in); ``height > 0``, at most ``length / 2``.

    Heights are signed elevations (z up), so a dip or a step down has a negative height;
    a pothole must, a speed hump must not. The elevations are sampled at the profile's
    points (no averaging over a sample's cell).

    Parameters
    ----------
    profile : Profile
        The road; it is not changed.
    shape : {"haversine", "rectangular", "triangular", "pothole", "step", "speed_hump"}
        The event's shape (the keys of `SHAPES`).
    at : float
        Distance of the event's centre [m], on the profile's axis (``profile.start`` to
        ``profile.end``); for a step, the centre of its ramp.
    height : float
        Signed height of the event's extreme (or of the step) above the road [m].
    length : float
        Length of the event along the road [m], > 0; for a step, the length of its ramp.
        Every shape but the step must span at least 2 sample spacings.

    Returns
    -------
    Profile
        A new profile; ``meta["events"]`` is the list of the events added so far (dicts
        with ``shape``, ``at``, ``height``, ``length``, all SI), this one last, and the
        history records it.

    Raises
    ------
    ProfileError
        For an unknown shape (the message lists them), a non-positive or unresolved
        `length`, a zero or non-finite `height` or one of the wrong sign, or an event that
        does not lie within the profile (naming `at` and `length`).

    References
    ----------
    G. R. Watts, "Road humps for the control of vehicular speeds", TRRL Laboratory
    Report LR 597, Transport and Road Research Laboratory, Crowthorne (1973) (its summary
    only): the hump 12 ft (3.66 m) long and 4 in (0.10 m) high;
    C. J. Lines, "Road humps for the control of vehicle speeds", Traffic Engineering and
    Control 34(1), 2-7 (1993): the standard UK circular-profile hump that TRRL's trials
    led to;
    TRL Report 377, Transport Research Laboratory, Crowthorne (1998) (its summary only):
    the standard 3.7 m circular-profile hump, up to 100 mm high; the Highways (Road Humps)
    Regulations 1999 allow humps 25-100 mm high and at least 900 mm long, of any profile.
    """
    profile = checked_profile(profile)
    if shape not in SHAPES:
        raise ProfileError(
            f"shape: expected one of {', '.join(SHAPES)}, got {shape!r}",
            parameter="shape",
        )
    at = _number(at, "at", "distance in metres")
    length = positive(length, "length", "length in metres")
    height = _height(shape, height, length)
    spec = SHAPES[shape]
    dx = profile.dx
    if not spec.lasting and length < _MIN_SPACINGS * dx * (1 - _ON_SAMPLE):
        raise ProfileError(
            f"length: a {shape} of {length:g} m is shorter than {_MIN_SPACINGS} sample "
            f"spacings of {dx:g} m and would not show on the profile; resample it finer first",
            parameter="length",
        )
    first, last = at - 0.5 * length, at + 0.5 * length
    slack = _ON_SAMPLE * dx
    if first < profile.start - slack or last > profile.end + slack:
        raise ProfileError(
            f"at, length: the {shape} at {at:g} m, {length:g} m long, spans {first:g}-"
            f"{last:g} m, beyond the profile's {profile.start:g}-{profile.end:g} m; "
            f"expected at - length/2 >= {profile.start:g} and at + length/2 <= "
            f"{profile.end:g}"
        )

    # the samples the event touches, found in sample units so that edges on samples are exact
    centre = (at - profile.start) / dx
    half = 0.5 * length / dx
    i0 = max(int(math.floor(centre - half)) - 1, 0)
    i1 = min(int(math.ceil(centre + half)) + 1, profile.n - 1)
    offset = np.arange(i0, i1 + 1) - centre
    # an edge within _ON_SAMPLE of a sample lands on it (half-open spans stay half-open)
    offset = np.where(np.abs(np.abs(offset) - half) < _ON_SAMPLE, np.sign(offset) * half, offset)
    z = np.array(profile.elevation)
    z[i0 : i1 + 1] += spec.profile(offset / (length / dx), height, length)
    if spec.lasting:
        z[i1 + 1 :] += height

    event = {"shape": shape, "at": at, "height": height, "length": length}
    events = [*(dict(e) for e in profile.meta.get("events", ())), event]
    what = f"ramp {length:g} m long" if spec.lasting else f"{length:g} m long"
    step = f"event {shape} at {at:g} m: height {height:g} m, {what}"
    return profile.derive(z, step=step, meta={"events": events})
