"""Each axis's ticks laid out once per pass over a figure, not two to six times.

Within one drawing of a figure (or one measurement of its layout), matplotlib updates each
axis's ticks (their locations, labels and positions: ``Axis._update_ticks``) and measures
their labels (``Axis._get_ticklabel_bboxes``) once for the axis itself, once more to place
its label (``Axis._update_label_position``, through the siblings the label is aligned with,
the axis itself included) and, for the siblings of ``Figure.align_ylabels``, once per
sibling again: twice per axis for a single axes, six times for each y axis of the ride's
three panels. Nothing moves the ticks in between: the axes' positions and limits are those
of the pass. `once` keeps, for the duration of one pass, the first result of each: the
ticks and pixels are the same, at a quarter to a half of the cost (issue 19).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

__all__ = ["once"]

# the Axis methods shadowed (matplotlib's own, private: where a version has not both, the
# axis is left to lay its ticks out as often as it does)
_METHODS = ("_update_ticks", "_get_ticklabel_bboxes")


def _axes_of(fig) -> list:
    """The x and y axes of `fig`'s axes (not their child axes, whose limits their own
    drawing sets, as a secondary axis does)."""
    return [axis for ax in fig.axes for axis in (ax.xaxis, ax.yaxis)]


@contextlib.contextmanager
def once(fig) -> Iterator[None]:
    """Within the block (one drawing or one layout measurement of `fig`, nothing moved),
    each axis of `fig` updates its ticks and measures their labels once."""
    patched = []
    for axis in _axes_of(fig):
        if "_update_ticks" in vars(axis) or "_get_ticklabel_bboxes" in vars(axis):
            continue  # within a block already
        if not all(callable(getattr(axis, name, None)) for name in _METHODS):
            continue  # a matplotlib without these (private) methods: drawn as it is
        _keep_first(axis)
        patched.append(axis)
    try:
        yield
    finally:
        for axis in patched:
            del axis._update_ticks, axis._get_ticklabel_bboxes


def _keep_first(axis) -> None:
    """Shadow the axis's two methods by ones that keep their first result."""
    update, measure = axis._update_ticks, axis._get_ticklabel_bboxes
    ticks: list = []
    boxes: dict = {}

    def update_ticks():
        if not ticks:
            ticks.append(update())
        return ticks[0]

    def ticklabel_bboxes(drawn, renderer):
        key = (tuple(map(id, drawn)), id(renderer))
        if key not in boxes:
            boxes[key] = measure(drawn, renderer)
        return boxes[key]

    axis._update_ticks = update_ticks
    axis._get_ticklabel_bboxes = ticklabel_bboxes
