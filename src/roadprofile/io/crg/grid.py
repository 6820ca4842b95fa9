"""From the data of an OpenCRG file to heights along u: the u grid, the lateral positions of
the long sections, the cut at an offset v, and the reference line's elevation and banking.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from roadprofile.checks import finite
from roadprofile.io.crg.binary import grid_column
from roadprofile.io.crg.header import DataChannels
from roadprofile.profile import ProfileError

__all__ = [
    "V_TOLERANCE",
    "lateral_offset",
    "u_grid",
    "long_sections",
    "cut",
    "reference_elevation",
    "banking",
]

V_TOLERANCE = 1e-9  # [m] a cut this close to a long section takes that section as it is
_HEADER_TOLERANCE = 1e-4  # [m] header v range and long-section positions must agree to this
_GRID_TOLERANCE = 0.01  # fraction of the increment reference_line_end_u may be off the grid
_SMALLEST = float(np.finfo(np.float64).tiny)  # an increment below this is absurd


def lateral_offset(v: Any) -> float:
    return finite(v, "v", "lateral offset in metres")


def u_grid(path: Path, road: dict[str, float], channels: DataChannels, nrec: int, distance):
    """(start, increment) of u; checks reference_line_end_u against the records.

    The header's values come first, then the virtual u channel, then a u data column.
    """
    start_virtual, step_virtual = channels.u_virtual
    if distance is not None and np.isfinite(distance[[0, -1]]).all() and nrec > 1:
        start_virtual = distance[0] if start_virtual is None else start_virtual
        if step_virtual is None:
            step_virtual = (distance[-1] - distance[0]) / (nrec - 1)
    start = road.get("reference_line_start_u", start_virtual)
    start = 0.0 if start is None else start
    step = road.get("reference_line_increment", step_virtual)
    end = road.get("reference_line_end_u")
    if nrec < 2:
        raise ProfileError(f"{path}: {nrec} cross section(s); expected at least 2")
    if step is None:
        if end is None:
            raise ProfileError(
                f"{path}: $ROAD_CRG gives neither reference_line_increment nor "
                f"reference_line_end_u; expected the spacing of the cross sections"
            )
        step = (end - start) / (nrec - 1)
    if not np.isfinite(step) or step < _SMALLEST:
        raise ProfileError(
            f"{path}: reference_line_increment {step:g}; expected a positive spacing in metres "
            f"(at least {_SMALLEST:.3g})"
        )
    if not np.isfinite(start + step * (nrec - 1)):
        raise ProfileError(
            f"{path}: u from {start:g} m every {step:g} m over {nrec} cross sections leaves "
            f"the range of finite numbers; expected distances in metres"
        )
    if end is not None:
        declared = (end - start) / step + 1
        if not np.isfinite(declared) or declared > 2 * nrec + 1:
            raise ProfileError(
                f"{path}: truncated or inconsistent data: $ROAD_CRG declares u from {start:g} "
                f"to {end:g} m every {step:g} m ({declared:.6g} cross sections) but the data "
                f"hold {nrec}"
            )
        if abs(declared - round(declared)) > _GRID_TOLERANCE or round(declared) != nrec:
            raise ProfileError(
                f"{path}: truncated or inconsistent data: $ROAD_CRG declares u from {start:g} "
                f"to {end:g} m every {step:g} m ({declared:.6g} cross sections) but the data "
                f"hold {nrec}"
            )
    return float(start), float(step)


def long_sections(path: Path, road: dict[str, float], channels: DataChannels) -> np.ndarray:
    """The lateral position [m] of every long section, right to left."""
    count = len(channels.sections)
    right = road.get("long_section_v_right")
    left = road.get("long_section_v_left")
    step = road.get("long_section_v_increment")
    if channels.numbered:
        if step is None and right is not None and left is not None and count > 1:
            step = (left - right) / (count - 1)
        if step is None:
            raise ProfileError(
                f"{path}: numbered long sections but $ROAD_CRG gives no "
                f"long_section_v_increment (or v_right and v_left); expected their spacing"
            )
        if right is None:
            right = -step * (count - 1) / 2 if left is None else left - step * (count - 1)
        positions = right + step * np.arange(count)
        if not (np.isfinite(positions).all() and (np.diff(positions) > 0).all()):
            raise ProfileError(
                f"{path}: long sections every {step:g} m from v = {right:g} m; expected a "
                f"positive spacing of finite positions"
            )
    else:
        positions = np.array([position for position, _ in channels.sections])
        repeated = np.flatnonzero(np.diff(positions) <= 0)
        if repeated.size:
            raise ProfileError(
                f"{path}: two long sections at v = {positions[repeated[0]]:g} m; expected "
                f"distinct positions"
            )
    for key, value in (("long_section_v_right", right), ("long_section_v_left", left)):
        edge = positions[0] if key.endswith("right") else positions[-1]
        if value is not None and abs(value - edge) > _HEADER_TOLERANCE:
            raise ProfileError(
                f"{path}: {key} = {value:g} m but the long sections run from "
                f"{positions[0]:g} to {positions[-1]:g} m; expected the header to agree"
            )
    return positions


def cut(path, grid, channels, positions, v, notes) -> np.ndarray:
    """The grid's heights along u at lateral offset `v`, linear between long sections."""
    columns = [column for _, column in channels.sections]
    lo, hi = positions[0], positions[-1]
    if v < lo - V_TOLERANCE or v > hi + V_TOLERANCE:
        raise ProfileError(
            f"v: {v:g} m is outside the grid of {path}, whose long sections run from {lo:g} "
            f"to {hi:g} m; expected v in that range",
            parameter="v",
        )
    nearest = int(np.argmin(np.abs(positions - v)))
    if abs(positions[nearest] - v) <= V_TOLERANCE:
        notes.append(f"cut at v = {v:g} m: long section {nearest + 1} of {len(columns)}")
        return grid_column(grid, columns[nearest])
    j = int(np.searchsorted(positions, v)) - 1
    t = (v - positions[j]) / (positions[j + 1] - positions[j])
    notes.append(
        f"cut at v = {v:g} m: linear between the long sections at {positions[j]:g} and "
        f"{positions[j + 1]:g} m"
    )
    return (1.0 - t) * grid[:, columns[j]] + t * grid[:, columns[j + 1]]


def _channel_values(path, grid, column, name, first_lines, skip_first):
    values = grid[:, column]
    bad = np.flatnonzero(~np.isfinite(values[1:] if skip_first else values))
    if bad.size:
        row = int(bad[0]) + (1 if skip_first else 0)
        where = f"line {first_lines[row]}" if first_lines is not None else f"record {row + 1}"
        raise ProfileError(
            f"{path}: {where}: missing {name}; expected a number in every cross section"
        )
    return values


def _start_value(road, key, what, notes) -> float:
    """``reference_line_start_<key>`` (default 0), the `what` of every cross section where
    no channel gives it; an end value that differs is noted, and unused, as OpenCRG does."""
    start = road.get(f"reference_line_start_{key}", 0.0)
    end = road.get(f"reference_line_end_{key}", start)
    if end != start:
        notes.append(
            f"reference_line_end_{key} {end:g} differs from reference_line_start_{key} "
            f"{start:g} without a {what} channel: the start {what} used, as OpenCRG does"
        )
    return start


def reference_elevation(path, road, grid, channels, dx, notes, first_lines):
    """Elevation [m] of the reference line at every cross section, from its slope."""
    z0 = road.get("reference_line_start_z", 0.0)
    if channels.slope is not None:
        # slope i is that of the step from cross section i-1 to i; the first is unused
        slope = _channel_values(path, grid, channels.slope, "slope", first_lines, True)[1:]
        source = "the reference line slope channel"
    else:
        start = _start_value(road, "s", "slope", notes)
        if z0 == 0.0 and start == 0.0:
            return 0.0  # added to every height as an array of zeros would be
        slope = np.full(grid.shape[0] - 1, start)
        source = f"slope {start:g}"
    if z0 == 0.0 and not slope.any():
        return 0.0
    z = np.empty(grid.shape[0])
    z[0] = z0
    np.cumsum(dx * slope, out=z[1:])
    z[1:] += z0
    notes.append(f"added the reference line elevation (from {z0:g} m, {source})")
    end_z = road.get("reference_line_end_z")
    if end_z is not None:
        # the closure error against the declared end elevation is spread linearly along u
        error = end_z - z[-1]
        z += np.linspace(0.0, 1.0, z.size) * error
        if abs(error) > _HEADER_TOLERANCE:
            notes.append(
                f"reference_line_end_z {end_z:g} m differs from the integrated slope by "
                f"{error:g} m, spread linearly along u"
            )
    return z


def banking(path, road, grid, channels, notes, first_lines):
    """Banking [m/m] (cross slope, positive: the left side higher) at every cross section."""
    if channels.banking is not None:
        notes.append("added banking times v (the reference line banking channel)")
        return _channel_values(path, grid, channels.banking, "banking", first_lines, False)
    start = _start_value(road, "b", "banking", notes)
    if start:
        notes.append(f"added banking {start:g} times v")
    return start  # every cross section's, as an array of it would be
