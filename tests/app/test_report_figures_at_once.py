"""The report's figures drawn for less (issue 19) and looking the same.

The PSD's unlabelled minor ticks are drawn at once (`roadprofile.app.report.minor_ticks`):
the pixels must be matplotlib's own ticks' but for one level where grid lines cross; a
figure made ahead with its axes (`make_ahead`, in the workers' fork server) must give the
same PNG as one made when asked for.
"""

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import NullLocator  # noqa: E402

import roadprofile as rp  # noqa: E402
from roadprofile.app.analysis import analyze  # noqa: E402
from roadprofile.app.report import figures, minor_ticks  # noqa: E402

pytestmark = [
    pytest.mark.filterwarnings("ignore:ISO 8608 fit:UserWarning"),
    pytest.mark.filterwarnings("ignore:divide by zero:RuntimeWarning"),  # 1/n at n = 0
]


def _log_log(minor: str) -> tuple[np.ndarray, list[bool]]:
    """The pixels of log-log axes (4 decades by 7, grid lines of both kinds, an inverse axis
    on top) with their minor ticks as matplotlib draws them ("own"), drawn at once ("at
    once") or left out ("none"); and what `draw_at_once` answered for each axis."""
    fig = Figure(figsize=(6.0, 4.5), dpi=110)
    canvas = FigureCanvasAgg(fig)
    ax = fig.subplots()
    n = np.geomspace(0.01, 100.0, 200)
    ax.loglog(n, 1e-6 * n**-2.0)
    ax.set_ylim(1e-12, 1e-5)
    ax.grid(True, which="major", alpha=0.4)
    ax.grid(True, which="minor", alpha=0.12)
    ax.secondary_xaxis("top", functions=(np.reciprocal, np.reciprocal))
    axes = (ax.xaxis, ax.yaxis, ax.child_axes[0].xaxis)
    done = []
    for axis in axes:
        if minor == "at once":
            done.append(minor_ticks.draw_at_once(axis))
        elif minor == "none":
            axis.set_minor_locator(NullLocator())
    canvas.draw()
    return np.asarray(canvas.buffer_rgba()).astype(int), done


def test_minor_ticks_drawn_at_once_are_matplotlibs_but_where_grid_lines_cross():
    own, _ = _log_log("own")
    at_once, done = _log_log("at once")
    none, _ = _log_log("none")
    assert done == [True, True, True]
    difference = np.abs(own - at_once).max(axis=2)
    assert difference.max() <= 1  # the order two grid lines of one colour are blended in
    assert (difference > 0).sum() < 0.01 * difference.size
    # the minor ticks are there: without them, thousands of pixels differ by far more
    assert (np.abs(own - none).max(axis=2) > 8).sum() > 2000


def test_an_axis_with_labelled_minor_ticks_keeps_its_own():
    fig = Figure(figsize=(4.0, 3.0), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.semilogx([2.0, 6.0], [0.0, 1.0])  # less than a decade: matplotlib labels 3, 4 ...
    ax.set_xlim(2.0, 6.0)
    children = len(ax.get_children())
    assert not minor_ticks.draw_at_once(ax.xaxis)
    assert len(ax.get_children()) == children
    assert any(label.get_text() for label in ax.xaxis.get_minorticklabels())


@pytest.fixture(scope="module")
def bundled():
    return analyze(rp.datasets.walking_profiler(), smoothness=True)


def test_a_figure_made_ahead_is_the_figure_made_when_asked_for(bundled, monkeypatch):
    made_now = {
        name: getattr(figures, name).__wrapped__(bundled)
        for name in ("psd_figure", "ride_figure", "road_figure")
    }
    figures.make_ahead()
    calls = []
    subplots = Figure.subplots
    monkeypatch.setattr(
        Figure, "subplots", lambda self, *a, **k: calls.append(1) or subplots(self, *a, **k)
    )
    for name, figure in made_now.items():
        ahead = getattr(figures, name).__wrapped__(bundled)
        assert ahead == figure, name
    assert calls == []  # their axes came made: the figures made ahead were drawn
