"""Argument checks shared by roadprofile and vehicle: one message style for bad numbers.

Each check returns the value as a plain float (or pair) or raises `ProfileError` naming
the parameter and what was expected; the error's ``parameter`` is the name checked, so that
an application can name its own option for it.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from roadprofile.profile import Profile, ProfileError

__all__ = [
    "band",
    "checked_profile",
    "finite",
    "float_array",
    "instance",
    "number",
    "one_of",
    "positive",
    "profile_list",
    "refused",
    "spectrum_points",
    "whole_samples",
]


def number(value: Any) -> float:
    """`value` as a float, NaN if it is not a number: for a check to refuse with its message."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def one_of(value: Any, choices: Collection[Any], name: str) -> None:
    """`ProfileError` "name: expected one of (choices), got value" unless `value` is in
    `choices` (a tuple, or the names of a mapping)."""
    if value not in choices:
        raise ProfileError(
            f"{name}: expected one of {tuple(choices)}, got {value!r}", parameter=name
        )


def positive(value: Any, name: str, quantity: str = "number") -> float:
    """`value` as a finite float > 0, else `ProfileError` "name: expected a positive quantity".

    Parameters
    ----------
    value : Any
        What the caller passed.
    name : str
        The parameter's name, as the user wrote it (``"dx"``, ``"speed_kmh"``).
    quantity : str
        What it is, with its unit (``"spacing in metres"``, ``"speed in km/h"``).
    """
    result = number(value)
    if not math.isfinite(result) or result <= 0:
        raise ProfileError(
            f"{name}: expected a positive {quantity}, got {value!r}", parameter=name
        )
    return result


def finite(value: Any, name: str, quantity: str = "number") -> float:
    """`value` as a finite float, else `ProfileError` "name: expected a finite quantity"."""
    result = number(value)
    if not math.isfinite(result):
        raise ProfileError(
            f"{name}: expected a finite {quantity}, got {value!r}", parameter=name
        )
    return result


def float_array(value: Any, name: str, quantity: str) -> np.ndarray:
    """`value` as a float64 array, else `ProfileError` "name: expected quantity, got value"
    (the value's text cut at 60 characters); the caller checks the values."""
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ProfileError(
            f"{name}: expected {quantity}, got {value!r:.60}", parameter=name
        ) from exc


def band(value: Any, name: str = "band") -> tuple[float, float]:
    """A spatial frequency band ``(lower, upper)`` with 0 < lower < upper [cycles/m]."""
    try:
        lo, hi = (float(b) for b in value)
    except (TypeError, ValueError):
        lo = hi = math.nan
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ProfileError(
            f"{name}: expected (lower, upper) with 0 < lower < upper in cycles/m, got {value!r}",
            parameter=name,
        )
    return lo, hi


def whole_samples(length: float, dx: float) -> int:
    """`length` [m] as the nearest whole number of sample spacings `dx`, halves rounded up.

    ``nint(length / dx)``, the rounding of ASTM E1926 (the 250 mm base, the 11 m initial
    state) and of every base length of the library (continuous IRI window, Ride Number
    base, straightedge and bump template). The 1e-9 absorbs the round-off of the quotient,
    so that 0.35 m at dx = 0.1 m (3.4999999999999996) is 4 samples, as 3.5 is. The caller
    checks `length` and bounds the result.
    """
    return int(math.floor(length / dx + 0.5 + 1e-9))


def instance(value: Any, kind: type, name: str, expected: str) -> Any:
    """`value` if it is a `kind`, else `ProfileError` "name: expected `expected`, got its type"."""
    if not isinstance(value, kind):
        raise ProfileError(
            f"{name}: expected {expected}, got {type(value).__name__}", parameter=name
        )
    return value


def checked_profile(value: Any) -> Profile:
    """`value` if it is a `Profile`, else `ProfileError` "profile: expected a Profile"."""
    if not isinstance(value, Profile):
        raise ProfileError(
            f"profile: expected a roadprofile.Profile, got {type(value).__name__} "
            "(wrap elevations as Profile(elevation, dx))",
            parameter="profile",
        )
    return value


def profile_list(value: Any, name: str) -> list[Profile]:
    """`value` as a list of `Profile`, else `ProfileError` "name: expected a sequence of
    Profiles" (or "name: item i is a ..., expected a Profile")."""
    try:
        items = list(value)
    except TypeError as exc:
        raise ProfileError(
            f"{name}: expected a sequence of Profiles, got {type(value).__name__}",
            parameter=name,
        ) from exc
    for i, item in enumerate(items):
        if not isinstance(item, Profile):
            raise ProfileError(
                f"{name}: item {i} is a {type(item).__name__}, expected a Profile",
                parameter=name,
            )
    return items


@contextmanager
def refused(value: Any, name: str, expected: str) -> Iterator[None]:
    """Within, a library's `TypeError` or `ValueError` on `value` (passed on to it) becomes
    `ProfileError` "name: expected ..., got value (the library's reason)"."""
    try:
        yield
    except (ValueError, TypeError) as exc:
        raise ProfileError(
            f"{name}: expected {expected}, got {value!r} ({exc})", parameter=name
        ) from exc


def spectrum_points(spectrum: Any, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(n, Gd) of the points of a `Spectrum` with n > 0 and Gd > 0, the ones log-log
    interpolation can use; `ProfileError` if there are fewer than 2."""
    keep = (spectrum.n > 0) & (spectrum.gd > 0)
    n, gd = spectrum.n[keep], spectrum.gd[keep]
    if n.size < 2:
        raise ProfileError(
            f"{name}: expected a Spectrum with at least 2 points n > 0 with Gd > 0",
            parameter=name,
        )
    return n, gd
