"""The figures of the report: matplotlib on the Agg canvas, embedded as PNG data URIs."""

from __future__ import annotations

import base64
import io
from collections.abc import Callable
from typing import Any

from roadprofile.app.report.cells import detrend_text, feet, ride_table

#: Resolution of the embedded PNG figures [dots per inch].
DPI = 110
# matplotlib style of every figure: readable at the page's width
_RC = {"font.size": 9.5, "axes.titlesize": 10.5, "axes.titleweight": "bold"}


# -- figures -------------------------------------------------------------------------------
def _figure(draw: Callable[[Any], None], size: tuple[float, float], alt: str) -> dict:
    """A figure drawn by ``draw(fig)`` on the Agg canvas: its PNG data URI, alt text, width."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    with matplotlib.rc_context(_RC):
        fig = Figure(figsize=size, layout="constrained")
        FigureCanvasAgg(fig)
        draw(fig)
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=DPI)
    data = base64.b64encode(buffer.getvalue()).decode("ascii")
    return {"uri": f"data:image/png;base64,{data}", "alt": alt, "width": round(size[0] * DPI)}


def passes_figure(analysis) -> dict:
    import roadprofile as rp

    def draw(fig):
        ax = fig.subplots()
        if analysis.aligned:
            # no title: the legend sits above the axes (the caption says what is drawn)
            rp.plot.passes(analysis.aligned, ax, average=analysis.average)
        else:
            rp.plot.profile(analysis.passes[0], ax)

    return _figure(draw, (9.0, 3.6), "the passes overlaid")


def road_figure(analysis) -> dict:
    import roadprofile as rp

    def draw(fig):
        ax = fig.subplots()
        rp.plot.profile(analysis.road, ax, color="#08519c")
        ax.axhline(0.0, color="0.4", linewidth=0.6)
        ax.set_title(f"{analysis.road.name or 'profile'}, {detrend_text(analysis)}")

    return _figure(draw, (9.0, 3.2), "the detrended average profile")


def histogram_figure(analysis, label: str) -> dict:
    import roadprofile as rp

    def draw(fig):
        ax = fig.subplots()
        rp.plot.histogram(analysis.road, ax, stats=analysis.stats[label])
        ax.set_title(f"Histogram of the elevations of the {label} (Sturges' groups)")

    return _figure(draw, (6.6, 4.4), "histogram of the elevations with a normal curve")


def psd_figure(analysis) -> dict:
    import roadprofile as rp

    def draw(fig):
        ax = fig.subplots()
        rp.plot.psd(analysis.spectrum, ax, fit=analysis.fit, octave=3)

    return _figure(draw, (7.6, 5.8), "displacement PSD on log-log axes with the ISO 8608 classes")


def iri_figure(analysis) -> dict:
    import roadprofile as rp

    def draw(fig):
        ax = fig.subplots()
        rp.plot.iri(analysis.iri_segments, ax, overall=analysis.iri)
        ax.set_title(f"IRI per {analysis.iri_segment_length:g} m interval")

    return _figure(draw, (9.0, 3.4), "IRI per interval, bar chart")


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


def ride_figure(analysis) -> dict:
    from vehicle import plot

    panels = _ride_quantities(analysis.thresholds.metric)
    table = ride_table(analysis)

    def draw(fig):
        axes = fig.subplots(len(panels), 1, squeeze=False)[:, 0]
        for ax, (quantity, title) in zip(axes, panels.items(), strict=True):
            plot.sweep(table, quantity, ax)
            ax.set_title(title, loc="left")
        for ax in axes[:-1]:
            ax.set_xlabel("")
        fig.align_ylabels(axes)

    return _figure(
        draw,
        (9.0, 2.7 * len(panels) + 0.3),
        "body displacement, velocity and acceleration against speed",
    )


def continuous_figure(analysis, continuous, limit: float, stretches) -> dict:
    base = analysis.smoothness.settings["base_length_m"]

    def draw(fig):
        ax = fig.subplots()
        spans = zip(stretches["start_m"], stretches["end_m"], strict=True)
        for i, (start, end) in enumerate(spans):
            label = "localized roughness" if i == 0 else None
            ax.axvspan(start, end, color="#fdae6b", alpha=0.45, linewidth=0, label=label)
        ax.plot(
            continuous.index,
            continuous.to_numpy(),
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
        ax.set_title(f"Continuous IRI over a {base:g} m ({feet(base):.0f} ft) base length")

    return _figure(draw, (9.0, 3.4), "continuous IRI along the road with the threshold line")
