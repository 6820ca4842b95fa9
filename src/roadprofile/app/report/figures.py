"""The figures of the report: matplotlib on the Agg canvas, embedded as PNG data URIs."""

from __future__ import annotations

import base64
from collections.abc import Callable
from typing import Any, NamedTuple

from roadprofile import decimation
from roadprofile.app.figure_workers import deferred
from roadprofile.app.report import png, tick_layout
from roadprofile.app.report.cells import detrend_text, feet, ride_table

#: Resolution of the embedded PNG figures [dots per inch].
DPI = 110
# matplotlib style of every figure: readable at the page's width
_RC = {"font.size": 9.5, "axes.titlesize": 10.5, "axes.titleweight": "bold"}


class Margins(NamedTuple):
    """A fixed layout: the space around the axes [in], and between `rows` stacked axes [in].

    Fixed, not matplotlib's constrained layout (which lays every figure out by drawing it
    once more and measuring everything twice): each figure's margins are those constrained
    layout gave it on the bundled data. What varies with the data is measured once: the
    tick labels' width sets the left and right margins (`_fit_tick_labels`), legends
    beside the axes the right one (`legends_beside`: `_legend_room`).
    """

    left: float
    bottom: float
    right: float
    top: float
    gap: float = 0.0
    rows: int = 1
    legends_beside: bool = False


# the report's axes: y tick labels and label on the left, x on the bottom, a title on top
# (left and right: a first guess, fitted to the tick labels once they are drawn)
_PLAIN = Margins(left=0.65, bottom=0.46, right=0.04, top=0.24)
# the legend above the axes (`roadprofile.plot.legend_above`) in place of a title
_LEGEND_ABOVE = _PLAIN._replace(left=0.77, top=0.27)
# a secondary x axis on top (wavelength) under the legend of the PSD
_PSD = _PLAIN._replace(bottom=0.49, top=0.46)
# ride panels: legends beside the axes
_RIDE = _PLAIN._replace(left=0.56, gap=0.51, legends_beside=True)

# each figure's size [in] and margins (the ride's: `_ride_layout`)
_LAYOUTS = {
    "passes": ((9.0, 3.6), _LEGEND_ABOVE),
    "pass": ((9.0, 3.6), _PLAIN._replace(left=0.77, top=0.042)),
    "road": ((9.0, 3.2), _PLAIN._replace(left=0.77)),
    "histogram": ((6.6, 4.4), _PLAIN),
    "psd": ((7.6, 5.8), _PSD),
    "iri": ((9.0, 3.4), _PLAIN),
    "continuous": ((9.0, 3.4), _PLAIN._replace(left=0.56)),
}


def _ride_layout(panels: int) -> tuple[tuple[float, float], Margins]:
    return (9.0, 2.7 * panels + 0.3), _RIDE._replace(rows=panels)


def report_style():
    """The matplotlib style of every figure of the reports (a ``rc_context``)."""
    import matplotlib

    return matplotlib.rc_context(_RC)


# -- figures -------------------------------------------------------------------------------
def _figure(
    draw: Callable[[Any], None],
    size: tuple[float, float],
    alt: str,
    margins: Margins = _PLAIN,
    *,
    ahead: bool = True,
) -> dict:
    """A figure drawn by ``draw(fig)`` on the Agg canvas: its PNG data URI, alt text, width.

    The axes are laid out by `margins` before ``draw`` (`roadprofile.decimation` reads
    their width in pixels); after it, the left and right margins are fitted to the tick
    labels (`_fit_tick_labels`) and to legends beside the axes (`_legend_room`), and the
    figure is drawn once. `ahead`: the figure may be one made ahead with its axes
    (`make_ahead`; ``draw`` takes them by `_panels`); else a blank one, without axes.
    """
    with report_style():
        made = _AHEAD.get((size, margins)) if ahead else None
        fig = made.pop() if made else _blank(size, margins)
        draw(fig)
        with tick_layout.once(fig):  # a measurement: ticks laid out once (`tick_layout`)
            _fit_tick_labels(fig)
        if margins.legends_beside:
            _legend_room(fig)
        with tick_layout.once(fig):  # and the drawing, in the margins fitted
            fig.canvas.draw()
    data = base64.b64encode(_png(fig.canvas)).decode("ascii")
    return {"uri": f"data:image/png;base64,{data}", "alt": alt, "width": round(size[0] * DPI)}


def _blank(size: tuple[float, float], margins: Margins):
    """A figure of `size` [in] on its Agg canvas (`agg_canvas`), laid out by `margins`."""
    from matplotlib.figure import Figure

    width, height = size
    fig = Figure(figsize=size, dpi=DPI)
    fig.subplots_adjust(
        left=margins.left / width,
        bottom=margins.bottom / height,
        right=1.0 - margins.right / width,
        top=1.0 - margins.top / height,
    )
    if margins.rows > 1:  # hspace: the gap as a fraction of a panel's height
        panels = height - margins.bottom - margins.top - (margins.rows - 1) * margins.gap
        fig.subplots_adjust(hspace=margins.gap / (panels / margins.rows))
    agg_canvas(fig)
    return fig


def _panels(fig, rows: int = 1) -> list:
    """The `rows` stacked axes of a report's figure: made with it ahead (`make_ahead`), or
    now."""
    return list(fig.axes) if fig.axes else list(fig.subplots(rows, 1, squeeze=False)[:, 0])


# figures made ahead with their axes (`make_ahead`), by (size, margins)
_AHEAD: dict[tuple, list] = {}
# the major ticks made ahead on each axis of those: what the bundled report's axes show
# (5 to 10, with those beyond the limits); matplotlib makes any more it needs
_TICKS_AHEAD = 10


def make_ahead() -> None:
    """Make one blank figure of each layout of the report, with its axes and their major
    ticks (`_TICKS_AHEAD` an axis), for `_figure` to take: 0.1 s of the seven figures' 1 s
    for the axes (matplotlib's axes, spines, axis and text objects), 0.17 s more for the
    ticks (five artists each, their styles copied from the first). The figure workers'
    fork server calls it while the command analyses (`roadprofile.app.report.warmup`):
    each worker starts with them. A tick made ahead is styled by what the figure sets
    later (``ax.grid``, ``tick_params``) as one made then: the pixels are the same."""
    layouts = [*_LAYOUTS.values(), _ride_layout(len(_RIDE_PANELS))]
    with report_style():
        for size, margins in layouts:
            fig = _blank(size, margins)
            for ax in _panels(fig, margins.rows):
                for axis in (ax.xaxis, ax.yaxis):
                    axis.get_major_ticks(_TICKS_AHEAD)
            _AHEAD.setdefault((size, margins), []).append(fig)


def figure(
    draw: Callable[[Any], None], size: tuple[float, float], alt: str, margins: Margins = _PLAIN
) -> dict:
    """A figure of another report (the certification's), drawn as this report's are: the
    PNG data URI, alt text and width [px] of ``draw(fig)`` on a figure of `size` [in]."""
    return _figure(draw, size, alt, margins, ahead=False)


# the one mathtext parser of every figure drawn by this process (`agg_canvas`)
_MATHTEXT: list = []


def agg_canvas(fig):
    """The Agg canvas of `fig`, whose renderer parses mathtext (the log axes' tick labels,
    10^k) with the parser of every figure this process drew before: matplotlib caches a
    parse per parser, and gives each renderer a parser of its own, so that each figure
    parses its labels again (7 ms each). A parse is kept for its text, dpi and font: the
    pixels are the same."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    renderer = canvas.get_renderer()  # kept by the canvas while the figure's size is
    if _MATHTEXT:
        renderer.mathtext_parser = _MATHTEXT[0]
    else:
        _MATHTEXT.append(renderer.mathtext_parser)
    return canvas


def _png(canvas) -> bytes:
    """The drawn `canvas` as PNG: its RGB pixels, as the figure is opaque, unfiltered at
    zlib level 3 (`roadprofile.app.report.png`).

    ``savefig``'s RGBA at level 6 is 5 % larger and takes 70 % longer to encode; Pillow's
    RGB at level 3 (adaptive row filters) is about as large and takes 2-3 times longer
    (0.10 s against 0.04 s for the seven figures of the bundled report).
    """
    return png.encode_rgb(canvas.buffer_rgba())


def _title(ax, text: str, **kwargs: Any) -> None:
    """The title of `ax`, at its top (no tick labels there): placed, not searched for (the
    automatic placement measures every tick label of the axes again to find that top)."""
    ax.set_title(text, y=1.0, **kwargs)


# the space kept between a label and the figure's edge [in] (constrained layout's pad)
_PAD_IN = 0.042


def _fit_tick_labels(fig) -> None:
    """Set the left and right margins to hold the tick and axis labels, `_PAD_IN` from the
    edges: the one measurement constrained layout would make, with no second drawing.

    Only the axes are measured (their text is laid out once, and drawn from that cache), not
    the titles and legends above them, which are of a fixed height.
    """
    renderer = fig.canvas.get_renderer()
    boxes = [
        box
        for ax in fig.axes
        for axis in (ax.xaxis, ax.yaxis)
        if axis.get_visible() and (box := axis.get_tightbbox(renderer)) is not None
    ]
    if not boxes:
        return
    pad = _PAD_IN * fig.dpi
    frames = [ax.get_window_extent(renderer) for ax in fig.axes]
    left = min(box.x0 for box in boxes + frames) - fig.bbox.x0
    right = fig.bbox.x1 - max(box.x1 for box in boxes + frames)
    fig.subplots_adjust(
        left=fig.subplotpars.left + (pad - left) / fig.bbox.width,
        right=fig.subplotpars.right - (pad - right) / fig.bbox.width,
    )


def _legend_room(fig, pad_in: float = 0.1) -> None:
    """Move the right edge of the axes left to hold their legends beside them (at x = 1.01)."""
    renderer = fig.canvas.get_renderer()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    legend_in = max(legend.get_window_extent(renderer).width for legend in legends) / fig.dpi
    width = fig.get_figwidth()
    left_in = fig.subplotpars.left * width
    # right = 0.01 of the axes' width + the legend + the pad, the axes' width = W - L - right
    right_in = (0.01 * (width - left_in) + legend_in + pad_in) / 1.01
    fig.subplots_adjust(right=1.0 - right_in / width)


def _excluded_spans(ax, profile) -> None:
    """One grey span per exclusion of `profile` (`roadprofile.exclude`), labelled once."""
    from roadprofile.smoothness.exclusions import of

    for i, (start, end, _) in enumerate(of(profile)):
        label = "excluded" if i == 0 else None
        ax.axvspan(start, end, color="0.55", alpha=0.25, linewidth=0, label=label, zorder=0)


@deferred
def passes_figure(analysis) -> dict:
    import roadprofile as rp

    def draw(fig):
        (ax,) = _panels(fig)
        if analysis.aligned:
            # no title: the legend sits above the axes (the caption says what is drawn)
            rp.plot.passes(analysis.aligned, ax, average=analysis.average)
        else:
            rp.plot.profile(analysis.passes[0], ax)
        _excluded_spans(ax, analysis.road)

    size, margins = _LAYOUTS["passes" if analysis.aligned else "pass"]
    return _figure(draw, size, "the passes overlaid", margins)


@deferred
def road_figure(analysis) -> dict:
    import roadprofile as rp

    def draw(fig):
        (ax,) = _panels(fig)
        rp.plot.profile(analysis.road, ax, color="#08519c")
        ax.axhline(0.0, color="0.4", linewidth=0.6)
        _excluded_spans(ax, analysis.road)
        _title(ax, f"{analysis.road.name or 'profile'}, {detrend_text(analysis)}")

    size, margins = _LAYOUTS["road"]
    return _figure(draw, size, "the detrended average profile", margins)


@deferred
def histogram_figure(analysis, label: str) -> dict:
    import roadprofile as rp

    def draw(fig):
        (ax,) = _panels(fig)
        rp.plot.histogram(analysis.road, ax, stats=analysis.stats[label])
        _title(ax, f"Histogram of the elevations of the {label} (Sturges' groups)")

    size, margins = _LAYOUTS["histogram"]
    return _figure(draw, size, "histogram of the elevations with a normal curve", margins)


@deferred
def psd_figure(analysis) -> dict:
    import roadprofile as rp
    from roadprofile.app.report import minor_ticks

    def draw(fig):
        (ax,) = _panels(fig)
        rp.plot.psd(analysis.spectrum, ax, fit=analysis.fit, octave=3)
        # the log axes' unlabelled minor ticks (with the wavelength's on top), at once
        for axis in (ax.xaxis, ax.yaxis, *(child.xaxis for child in ax.child_axes)):
            minor_ticks.draw_at_once(axis)

    size, margins = _LAYOUTS["psd"]
    return _figure(
        draw, size, "displacement PSD on log-log axes with the ISO 8608 classes", margins
    )


@deferred
def iri_figure(analysis) -> dict:
    import roadprofile as rp

    def draw(fig):
        (ax,) = _panels(fig)
        rp.plot.iri(analysis.iri_segments, ax, overall=analysis.iri)
        _excluded_spans(ax, analysis.road)
        _title(ax, f"IRI per {analysis.iri_segment_length:g} m interval")

    size, margins = _LAYOUTS["iri"]
    return _figure(draw, size, "IRI per interval, bar chart", margins)


# ride panels: vehicle.plot.sweep quantity -> title (the paper's figure of it)
_RIDE_PANELS = {
    "body_disp": "Body displacement (Fig. 14)",
    "body_vel": "Body velocity (Fig. 15)",
    "body_acc": "Body acceleration (Fig. 16)",
}


def _ride_quantities(metric: str) -> dict[str, str]:
    """The panels: the paper's three, and the group of the verdict metric if another."""
    from vehicle.plot import SWEEP_QUANTITIES

    panels = dict(_RIDE_PANELS)
    for key, (quantity, columns) in SWEEP_QUANTITIES.items():
        if metric in columns and key not in panels:
            panels[key] = f"{quantity.what.capitalize()} (the verdict's metric)"
    return panels


@deferred
def ride_figure(analysis) -> dict:
    from vehicle import plot

    panels = _ride_quantities(analysis.thresholds.metric)
    table = ride_table(analysis)

    def draw(fig):
        axes = _panels(fig, len(panels))
        for ax, (quantity, title) in zip(axes, panels.items(), strict=True):
            plot.sweep(table, quantity, ax)
            _title(ax, title, loc="left")
        for ax in axes[:-1]:
            ax.set_xlabel("")
        fig.align_ylabels(axes)

    size, margins = _ride_layout(len(panels))
    return _figure(
        draw, size, "body displacement, velocity and acceleration against speed", margins
    )


@deferred
def continuous_figure(analysis, continuous, limit: float, stretches) -> dict:
    base = analysis.smoothness.settings["base_length_m"]

    def draw(fig):
        (ax,) = _panels(fig)
        spans = zip(stretches["start_m"], stretches["end_m"], strict=True)
        for i, (start, end) in enumerate(spans):
            label = "localized roughness" if i == 0 else None
            ax.axvspan(start, end, color="#fdae6b", alpha=0.45, linewidth=0, label=label)
        _excluded_spans(ax, analysis.road)
        decimation.plot(
            ax,
            continuous.index.to_numpy(dtype=float),
            continuous.to_numpy(dtype=float),
            color="#08519c",
            linewidth=0.8,
            label="continuous IRI",
        )
        ax.axhline(
            limit,
            color="#c62828",
            linewidth=1.0,
            linestyle="--",
            label=f"threshold {limit:.2f} m/km",
        )
        ax.set_xlabel("distance [m]")
        ax.set_ylabel("continuous IRI [m/km]")
        ax.set_xlim(analysis.road.start, analysis.road.end)
        ax.set_ylim(bottom=0.0)
        ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
        _title(ax, f"Continuous IRI over a {base:g} m ({feet(base):.0f} ft) base length")

    size, margins = _LAYOUTS["continuous"]
    return _figure(draw, size, "continuous IRI along the road with the threshold line", margins)


@deferred
def matplotlib_version() -> dict:
    """``{"version": ...}``: the matplotlib the figures are drawn with, as the process that
    draws them has it imported. Deferred like a figure, so that the command's own process
    need not read matplotlib's metadata (70 ms, beside the figure workers) to say it."""
    import matplotlib

    return {"version": matplotlib.__version__}
