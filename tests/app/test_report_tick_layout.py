"""Ticks laid out once per pass (`roadprofile.app.report.tick_layout`): the same pixels
as matplotlib's own repeated layout, with fewer tick updates."""

from __future__ import annotations

import numpy as np
from matplotlib.axis import Axis
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from roadprofile.app.report import tick_layout


def _figure():
    """Three stacked panels of unequal tick labels, their y labels aligned, the last on
    log axes, legends beside: the ride figure's case, and a PSD's."""
    fig = Figure(figsize=(6.0, 6.0), dpi=80)
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 1)
    x = np.linspace(1.0, 100.0, 200)
    axes[0].plot(x, 1e4 * np.sin(x), label="big")
    axes[1].plot(x, 1e-3 * np.cos(x), label="small")
    axes[2].loglog(x, x**-2.0, label="log")
    for ax, name in zip(axes, ("height [m]", "velocity [m/s]", "PSD"), strict=True):
        ax.set_ylabel(name)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[2].set_xlabel("distance [m]")
    fig.align_ylabels(axes)
    fig.subplots_adjust(right=0.75)
    return fig


def _pixels(fig) -> np.ndarray:
    return np.asarray(fig.canvas.buffer_rgba()).copy()


def _counting(monkeypatch) -> list:
    calls = []
    original = Axis._update_ticks

    def counted(self):
        calls.append(self)
        return original(self)

    monkeypatch.setattr(Axis, "_update_ticks", counted)
    return calls


def test_same_pixels_and_boxes_with_fewer_tick_updates(monkeypatch):
    calls = _counting(monkeypatch)
    plain = _figure()
    renderer = plain.canvas.get_renderer()
    plain_boxes = [ax.yaxis.get_tightbbox(renderer).bounds for ax in plain.axes]
    plain.canvas.draw()
    plain_calls = len(calls)

    calls.clear()
    fast = _figure()
    renderer = fast.canvas.get_renderer()
    with tick_layout.once(fast):
        fast_boxes = [ax.yaxis.get_tightbbox(renderer).bounds for ax in fast.axes]
    with tick_layout.once(fast):
        fast.canvas.draw()
    assert fast_boxes == plain_boxes
    np.testing.assert_array_equal(_pixels(fast), _pixels(plain))
    # once: one update per axis and pass (the 3 y axes measured, the 6 axes drawn);
    # matplotlib: its own, and its label's for each of the 3 aligned siblings, per pass
    assert len(calls) == 3 + 6
    assert plain_calls >= 3 * len(calls)


def test_leaves_the_axes_as_they_were():
    fig = _figure()
    with tick_layout.once(fig):
        fig.canvas.draw()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            assert "_update_ticks" not in vars(axis)
            assert "_get_ticklabel_bboxes" not in vars(axis)
    # a change after the block is drawn: the ticks follow the new limits
    fig.axes[0].set_xlim(0.0, 1000.0)
    fig.canvas.draw()
    assert fig.axes[0].xaxis.get_majorticklocs().max() >= 1000.0


def test_a_matplotlib_without_the_private_methods_is_left_as_it_is(monkeypatch):
    # the methods shadowed are matplotlib's private ones: a version without them must
    # draw as ever, nothing patched (here one is taken away, only within the block)
    fig = _figure()
    monkeypatch.setattr(Axis, "_get_ticklabel_bboxes", None)
    with tick_layout.once(fig):
        patched = [
            axis for ax in fig.axes for axis in (ax.xaxis, ax.yaxis)
            if "_update_ticks" in vars(axis) or "_get_ticklabel_bboxes" in vars(axis)
        ]
    assert patched == []
