"""Unlabelled minor ticks drawn at once: their marks as one line of markers, their grid
lines as one path, in place of one matplotlib `Tick` (five artists) per minor tick.

The PSD's log axes have about 120 minor ticks (eight per decade, on three axes), none
labelled; made, updated and drawn one by one they are half the cost of the figure (issue 19:
0.18 of 0.35 s). `draw_at_once` hands an axis's minor ticks to a `MinorTicks` artist,
which draws the same marks and grid lines, with the same styles, at the places the
axis's own minor locator gives at drawing time: the pixels are the same, but for the
order in which crossing grid lines of the same colour are blended.
"""

from __future__ import annotations

import numpy as np
from matplotlib.artist import Artist
from matplotlib.lines import Line2D

__all__ = ["MinorTicks", "draw_at_once"]

# relative slack of the view interval within which a tick is drawn (matplotlib's)
_RTOL = 1e-10


class MinorTicks(Artist):
    """The marks and grid lines of the minor ticks of `axis`, styled as `tick` (a minor
    tick of it), drawn at the axis's minor tick locations inside its view interval."""

    def __init__(self, axis, tick) -> None:
        super().__init__()
        self._axis = axis
        figure = axis.get_figure(root=False)
        self._parts = []  # (line, grid?) styled as the tick's
        lines = ((tick.tick1line, False), (tick.tick2line, False), (tick.gridline, True))
        for line, grid in lines:
            if line.get_visible():
                part = Line2D([], [])
                part.update_from(line)  # its style, transform and clipping
                part.set_figure(figure)
                self._parts.append((part, grid, line.get_xdata(), line.get_ydata()))
        self.set_zorder(axis.get_zorder())

    def locations(self) -> np.ndarray:
        """The minor tick locations the axis draws (those of its view interval)."""
        axis = self._axis
        locs = np.asarray(axis.get_minorticklocs(), dtype=float)
        transform = axis.get_transform()
        low, high = sorted(transform.transform(axis.get_view_interval()))
        slack = _RTOL * (high - low)
        at = transform.transform(locs)
        return locs[(at >= low - slack) & (at <= high + slack)]

    def draw(self, renderer) -> None:
        locs = self.locations()
        if not self.get_visible() or locs.size == 0:
            return
        along_x = self._axis.axis_name == "x"
        for part, grid, xdata, ydata in self._parts:
            across = np.asarray(ydata if along_x else xdata, dtype=float)
            if grid:  # one segment per tick, split by NaN: one path
                spans = np.full((locs.size, 3), np.nan)
                spans[:, :2] = across[:2]
                lines = np.column_stack((locs, locs, np.full(locs.size, np.nan))).ravel()
                data = (lines, spans.ravel()) if along_x else (spans.ravel(), lines)
            else:
                level = np.full(locs.size, across[0])
                data = (locs, level) if along_x else (level, locs)
            part.set_data(*data)
            # a path of 128 vertices or more is simplified by default: a tick's is not
            part.get_path().should_simplify = False
            part.draw(renderer)
        self.stale = False


def draw_at_once(axis) -> bool:
    """Draw the minor ticks of `axis` with one `MinorTicks` artist, if none of them has a
    label (the log axes of many decades); True if done, False (the axis as it was) else."""
    locs = axis.get_minorticklocs()
    if len(locs) == 0 or any(axis.get_minor_formatter().format_ticks(locs)):
        return False
    tick = axis.get_minor_ticks(1)[0]
    axis.axes.add_artist(MinorTicks(axis, tick))
    axis.set_tick_params(
        which="minor", tick1On=False, tick2On=False, label1On=False, label2On=False, gridOn=False
    )
    return True
