"""The ride of an analysis: the speeds checked, the half-car sweep one speed at a time
behind a progress bar, and what of the car differs from the source paper's Table 1."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from roadprofile.app.notes import Notes
from roadprofile.profile import Profile, ProfileError

if TYPE_CHECKING:
    import pandas as pd

    from vehicle.halfcar import HalfCar
    from vehicle.sweep import Thresholds

__all__ = ["changed_parameters", "checked_speeds", "ride_sweep"]


def checked_speeds(speeds_kmh: Any) -> tuple[float, ...]:
    expected = "expected distinct finite speeds > 0 in km/h"
    try:
        speeds = tuple(float(v) for v in np.atleast_1d(np.asarray(speeds_kmh, dtype=float)))
    except (TypeError, ValueError):
        raise ProfileError(
            f"speeds_kmh: {expected}, got {speeds_kmh!r}", parameter="speeds_kmh"
        ) from None
    if not speeds or not all(math.isfinite(v) and v > 0 for v in speeds):
        raise ProfileError(f"speeds_kmh: {expected}, got {speeds_kmh!r}", parameter="speeds_kmh")
    if len(set(speeds)) != len(speeds):
        raise ProfileError(
            f"speeds_kmh: {expected}, got repeated speeds in {speeds_kmh!r}",
            parameter="speeds_kmh",
        )
    return tuple(sorted(speeds))  # a sweep reads from slow to fast


def changed_parameters(car: HalfCar | None) -> tuple[str, ...]:
    """The parameters of `car` that differ from Table 1 (`vehicle.HalfCar()`)."""
    if car is None:
        return ()
    from vehicle.halfcar import HalfCar

    table1 = HalfCar().to_dict()
    return tuple(k for k, v in car.to_dict().items() if table1.get(k) != v)


def ride_sweep(
    car: HalfCar,
    road: Profile,
    speeds: tuple[float, ...],
    thresholds: Thresholds,
    progress: bool | None,
    notes: Notes,
) -> pd.DataFrame | None:
    """`vehicle.sweep` one speed at a time, behind a progress bar; failing speeds noted."""
    import pandas as pd

    from roadprofile.app.progress import bar
    from vehicle.sweep import sweep

    rows = []
    for speed in bar(speeds, "ride sweep", enabled=progress, describe=lambda v: f"{v:g} km/h"):
        row = notes.attempt(
            "ride",
            f"{speed:g} km/h",
            lambda speed=speed: sweep(car, road, (speed,), thresholds=thresholds),
        )
        if row is not None:
            rows.append(row)
    if not rows:
        return None
    table = pd.concat(rows)
    table.attrs = dict(rows[0].attrs)
    return table
