"""Imported by the figure workers' fork server (`roadprofile.app.figure_workers`), last:
draws one small figure of each kind the report has, so that what matplotlib builds on its
first use (the fonts, their glyph caches, the mathtext parser of log axes' labels, the tick
machinery) is built once, in the fork server, and every worker starts with it.

It parses too the tick labels of every decade a PSD's axes may show (10^-15 to 10^5), with
the parser every figure of the process shares (`roadprofile.app.report.figures.agg_canvas`):
a worker's PSD finds them parsed. And it makes one blank figure of each of the report's
layouts, with its axes (`roadprofile.app.report.figures.make_ahead`), for a worker to take.

Importing it draws on an Agg canvas and keeps nothing but those caches and figures; it has
nothing to offer a caller.
"""

from __future__ import annotations

import gc

import numpy as np
from matplotlib.figure import Figure

from roadprofile.app.report.figures import DPI, agg_canvas, make_ahead, report_style
from roadprofile.app.report.minor_ticks import draw_at_once
from roadprofile.app.report.png import encode_rgb

__all__: list[str] = []

# the decades whose tick labels are parsed here
_DECADES = range(-15, 6)


def _warm() -> None:
    with report_style(), np.errstate(divide="ignore"):
        fig = Figure(figsize=(3.0, 2.0), dpi=DPI)
        canvas = agg_canvas(fig)
        plain, log = fig.subplots(1, 2)
        x = np.linspace(1.0, 100.0, 50)
        plain.plot(x, np.sin(x), label="line")
        plain.bar(x[:5], x[:5], label="bars")
        plain.axvspan(10.0, 20.0, alpha=0.3)
        plain.set_title("title")
        plain.set_xlabel("distance [m]")
        plain.legend(loc="upper right")
        log.loglog(x, x**-2.0, label="PSD")
        log.grid(True, which="both")
        top = log.secondary_xaxis("top", functions=(np.reciprocal, np.reciprocal))
        log.legend()
        for axis in (log.xaxis, log.yaxis, top.xaxis):  # as the PSD's (and at less cost)
            draw_at_once(axis)
        canvas.draw()
        encode_rgb(canvas.buffer_rgba())
        renderer = canvas.get_renderer()
        font = log.yaxis.get_major_ticks()[0].label1.get_fontproperties()
        formatter = log.yaxis.get_major_formatter()
        for text in (formatter(10.0**exponent) for exponent in _DECADES):
            if text.startswith("$") and text.endswith("$"):  # mathtext, as drawn
                renderer.get_text_width_height_descent(text, font, ismath=True)


_warm()
make_ahead()
# all of it (the modules, the caches, the figures made ahead) out of the cyclic garbage
# collector's reach: a worker's collections traverse only what it makes itself, not this
# process's 140,000 objects each time (a full one: 0.05-0.1 s in a figure of 0.1 s)
gc.freeze()
