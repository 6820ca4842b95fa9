"""Figures of road profiles: elevation, passes, histogram, PSD with the ISO 8608 classes, IRI.

Each function draws on a given matplotlib Axes (or a new figure), returns the Axes and never
calls ``plt.show()``; matplotlib is imported only when a function is called. Long series are
drawn as their `roadprofile.decimation.envelope` (four points per pixel column, every peak).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from roadprofile import decimation
from roadprofile.profile import Profile, ProfileError

__all__ = ["ELEVATION_UNITS", "histogram", "iri", "passes", "profile", "psd"]

#: Elevation units the plots accept: name -> factor from metres.
ELEVATION_UNITS = {"m": 1.0, "cm": 100.0, "mm": 1000.0, "um": 1e6}

# figure sizes [in] when no Axes is given
_SIZE_WIDE = (9.0, 3.6)
_SIZE_SQUARE = (6.4, 4.8)
_SIZE_PSD = (7.0, 5.6)
# decades of Gd shown at most on the PSD axes
_MAX_DECADES = 9

# shading of the ISO 8608 class bands, alternating so that neighbours stay apart
_BAND_COLOURS = ("#dbe9f6", "#f2f2f2")


# -- helpers ---------------------------------------------------------------------------------
def _axes(ax, figsize):
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=figsize, layout="constrained")
    return ax


def _scale(units: str) -> float:
    if units not in ELEVATION_UNITS:
        raise ProfileError(
            f"units: expected one of {', '.join(ELEVATION_UNITS)}, got {units!r}",
            parameter="units",
        )
    return ELEVATION_UNITS[units]


def _unit_label(units: str) -> str:
    return "µm" if units == "um" else units


def _profiles(value: Any, what: str) -> list[Profile]:
    items = [value] if isinstance(value, Profile) else value
    try:
        items = list(items)
    except TypeError:
        items = [items]
    if not items:
        raise ProfileError(f"{what}: expected at least one Profile, got none", parameter=what)
    for i, item in enumerate(items):
        if not isinstance(item, Profile):
            raise ProfileError(
                f"{what}[{i}]: expected a roadprofile.Profile, got {type(item).__name__}"
            )
    return items


def _one_profile(value: Any, what: str) -> Profile:
    if not isinstance(value, Profile):
        raise ProfileError(
            f"{what}: expected a roadprofile.Profile, got {type(value).__name__}",
            parameter=what,
        )
    return value


def _label_elevation_axes(ax, units: str) -> None:
    ax.set_xlabel("distance [m]")
    ax.set_ylabel(f"elevation [{_unit_label(units)}]")
    ax.grid(True, alpha=0.3)


def legend_above(ax, entries: int, columns: int = 5) -> None:
    """The legend above `ax`, in up to `columns` columns: a profile or a time history fills
    its axes, so any legend inside hides part of it (shared with `vehicle.plot`)."""
    ax.legend(
        loc="lower left",
        bbox_to_anchor=(0.0, 1.0),
        ncols=min(entries, columns),
        fontsize="small",
        frameon=False,
        borderaxespad=0.2,
    )


# a note in a rounded white box at the top left inside the axes
_CORNER_NOTE = {
    "xy": (0.02, 0.97),
    "xycoords": "axes fraction",
    "va": "top",
    "ha": "left",
    "fontsize": "small",
    "bbox": {"boxstyle": "round", "facecolor": "white", "alpha": 0.85, "edgecolor": "0.7"},
}


def corner_note(ax, text: str, **kwargs: Any) -> None:
    """`text` in a rounded white box at the top left inside `ax`; `kwargs` go to
    ``ax.annotate`` (shared with `vehicle.plot`)."""
    ax.annotate(text, **_CORNER_NOTE, **kwargs)


# -- profiles --------------------------------------------------------------------------------
def profile(
    profile_or_list: Profile | Sequence[Profile],
    ax=None,
    *,
    units: str = "mm",
    label: str | Sequence[str] | None = None,
    **kw: Any,
):
    """Elevation against distance of one profile or several.

    Parameters
    ----------
    profile_or_list : Profile or sequence of Profile
        The profile(s) to draw, each at its own distances [m].
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when None.
    units : {"mm", "cm", "m", "um"}, default "mm"
        Unit of the elevation axis.
    label : str or sequence of str, optional
        Legend label(s), one per profile; default the profiles' names. A legend is drawn
        when there are several profiles or a label is given.
    **kw
        Passed to ``Axes.plot`` (``color``, ``linewidth``, ...).

    Returns
    -------
    matplotlib.axes.Axes
    """
    scale = _scale(units)
    items = _profiles(profile_or_list, "profile_or_list")
    labels = _labels(label, items)
    ax = _axes(ax, _SIZE_WIDE)
    kw.setdefault("linewidth", 1.0)
    for item, text in zip(items, labels, strict=True):
        decimation.plot(ax, item.distance, item.elevation * scale, label=text, **kw)
    _label_elevation_axes(ax, units)
    if len(items) > 1 or label is not None:
        legend_above(ax, len(items))
    return ax


def _labels(label, items: list[Profile]) -> list[str]:
    if label is None:
        return [item.name or f"profile {i + 1}" for i, item in enumerate(items)]
    labels = [label] if isinstance(label, str) else list(label)
    if len(labels) != len(items):
        raise ProfileError(
            f"label: expected {len(items)} label(s), one per profile, got {label!r}",
            parameter="label",
        )
    return labels


def passes(
    passes: Sequence[Profile], ax=None, *, average: Profile | None = None, units: str = "mm"
):
    """The passes over one section overlaid (thin lines) and their average (thick line).

    Parameters
    ----------
    passes : sequence of Profile
        The passes, e.g. as `roadprofile.align` returns them; labelled by their names.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when None.
    average : Profile, optional
        The averaged profile (`roadprofile.average`), drawn on top.
    units : {"mm", "cm", "m", "um"}, default "mm"
        Unit of the elevation axis.

    Returns
    -------
    matplotlib.axes.Axes

    References
    ----------
    The source paper (``seed/000_086f5f0df302ac7e``), Fig. 11: three walking-profiler
    passes and their average.
    """
    scale = _scale(units)
    items = _profiles(passes, "passes")
    ax = _axes(ax, _SIZE_WIDE)
    for i, item in enumerate(items):
        decimation.plot(
            ax,
            item.distance,
            item.elevation * scale,
            linewidth=0.8,
            alpha=0.8,
            label=item.name or f"pass {i + 1}",
        )
    if average is not None:
        mean = _one_profile(average, "average")
        decimation.plot(
            ax,
            mean.distance,
            mean.elevation * scale,
            color="black",
            linewidth=2.0,
            label=mean.name or "average",
        )
    _label_elevation_axes(ax, units)
    legend_above(ax, len(items) + (average is not None))
    return ax


# -- histogram -------------------------------------------------------------------------------
def histogram(
    profile: Profile,
    ax=None,
    *,
    bins: Any = "sturges",
    normal: bool = True,
    units: str = "mm",
    stats=None,
):
    """Histogram of the elevations as a density, with the normal curve of the same moments.

    Parameters
    ----------
    profile : Profile
        The (usually detrended) profile.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when None.
    bins : int, str or array_like, default "sturges"
        As for `roadprofile.stats.histogram` (edges in metres); ``"sturges"`` gives
        ``describe(profile).n_groups`` equal groups.
    normal : bool, default True
        Overlay the normal density with the profile's mean and standard deviation.
    units : {"mm", "cm", "m", "um"}, default "mm"
        Unit of the elevation axis (the density is per that unit).
    stats : ProfileStats, optional
        ``roadprofile.describe(profile)``, if already computed; it is annotated on the plot
        (mean, standard deviation, skewness, excess kurtosis, groups).

    Returns
    -------
    matplotlib.axes.Axes

    References
    ----------
    The source paper (``seed/000_086f5f0df302ac7e``), section 3 and Fig. 12: Sturges'
    groups ``n = 1 + 3.32 log10(N)``, the histogram and the fitted normal distribution.
    """
    from roadprofile.stats import describe, normal_density
    from roadprofile.stats import histogram as counts_in_groups

    scale = _scale(units)
    item = _one_profile(profile, "profile")
    stats = describe(item) if stats is None else stats
    counts, edges = counts_in_groups(item, bins)
    edges = edges * scale
    widths = np.diff(edges)
    density = counts / (counts.sum() * widths)
    ax = _axes(ax, _SIZE_SQUARE)
    unit = _unit_label(units)
    ax.bar(
        edges[:-1],
        density,
        width=widths,
        align="edge",
        color="#9ecae1",
        edgecolor="#3182bd",
        linewidth=0.8,
        label=f"{counts.size} groups",
    )
    if normal:
        mean, std = stats.mean * scale, stats.std * scale
        x = np.linspace(min(edges[0], mean - 3 * std), max(edges[-1], mean + 3 * std), 400)
        ax.plot(x, normal_density(x, mean, std), color="#d62728", linewidth=1.8, label="normal")
    ax.set_xlabel(f"elevation [{unit}]")
    ax.set_ylabel(f"probability density [1/{unit}]")
    corner_note(ax, _stats_text(stats, scale, unit))
    ax.legend(loc="upper right", fontsize="small")
    ax.set_ylim(0, ax.get_ylim()[1] * 1.2)
    return ax


def _stats_text(stats, scale: float, unit: str) -> str:
    std = stats.std * scale
    # lengths to three significant figures of the std: a mean of 1e-16 reads as 0.00
    digits = max(0, 2 - int(np.floor(np.log10(std))))
    return "\n".join(
        (
            f"mean = {round(stats.mean * scale, digits) + 0.0:.{digits}f} {unit}",
            f"std = {std:.{digits}f} {unit}",
            f"skewness = {stats.skewness:.3f}",
            f"excess kurtosis = {stats.kurtosis:.3f}",
            f"N = {stats.n}",
        )
    )


# -- displacement PSD ------------------------------------------------------------------------
def psd(spectrum, ax=None, *, classes: bool = True, fit=None, octave: int | None = None):
    """Displacement PSD Gd(n) on log-log axes, with the ISO 8608 classes and a fitted line.

    Parameters
    ----------
    spectrum : Spectrum
        The PSD (`roadprofile.psd`); the frequency 0 is left out.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when None.
    classes : bool, default True
        Shade the ISO 8608 classes A-H (between their limits of Gd(n0), with w = 2) and
        label each inside its band. The axis limits are those of the data; bands outside
        them are drawn but not seen.
    fit : Iso8608Fit, optional
        A fit (`roadprofile.iso8608.fit`), drawn over its band with its class in the legend.
    octave : {1, 3}, optional
        Also draw the octave (1) or one-third octave (3) band averages of `spectrum`.

    Returns
    -------
    matplotlib.axes.Axes
        Its x axis is spatial frequency n [cycles/m]; a secondary axis on top gives the
        wavelength 1/n [m].

    References
    ----------
    ISO 8608:2016, Mechanical vibration -- Road surface profiles -- Reporting of measured
    data (the PSD Gd(n), its fitted form Gd(n0) (n/n0)^-w and the road classes).
    """
    from roadprofile.spectrum import Spectrum

    if not isinstance(spectrum, Spectrum):
        raise ProfileError(
            f"spectrum: expected a roadprofile.Spectrum, got {type(spectrum).__name__}",
            parameter="spectrum",
        )
    if octave is not None and octave not in (1, 3):
        raise ProfileError(f"octave: expected 1, 3 or None, got {octave!r}", parameter="octave")
    keep = (spectrum.n > 0) & (spectrum.gd > 0)
    if not keep.any():
        raise ProfileError(
            "spectrum: no value with n > 0 and Gd > 0 to draw on log axes",
            parameter="spectrum",
        )
    ax = _axes(ax, _SIZE_PSD)
    ax.set_xscale("log")
    ax.set_yscale("log")
    name = spectrum.name or "PSD"
    raw_style = {"color": "0.55", "linewidth": 0.7} if octave else {"linewidth": 1.0}
    decimation.plot(ax, spectrum.n[keep], spectrum.gd[keep], log_x=True, label=name, **raw_style)
    if octave:
        bands = spectrum.octave(octave)
        ax.plot(
            bands.n,
            bands.gd,
            marker="o",
            markersize=4,
            linewidth=1.4,
            label=f"{name}, {'octave' if octave == 1 else '1/3 octave'} bands",
        )
    if fit is not None:
        _draw_fit(ax, fit)
    ax.set_xlabel("spatial frequency n [cycles/m]")
    ax.set_ylabel("displacement PSD Gd(n) [m³]")
    ax.grid(True, which="major", alpha=0.4)
    ax.grid(True, which="minor", alpha=0.12)
    _limit_decades(ax)
    if classes:
        _draw_classes(ax)
    ax.legend(loc="lower left", fontsize="small")
    _wavelength_axis(ax)
    return ax


def _limit_decades(ax) -> None:
    # a band-limited (synthetic) road drops by 15 decades outside its band: show the drop,
    # not the numerical floor
    ax.autoscale_view()
    bottom, top = ax.get_ylim()
    if top / bottom > 10.0**_MAX_DECADES:
        ax.set_ylim(top / 10.0**_MAX_DECADES, top)


def _draw_fit(ax, fit) -> None:
    lo, hi = fit.band
    n = np.geomspace(lo, hi, 64)
    ci_lo, ci_hi = fit.gd_n0_ci
    ax.plot(
        n,
        fit.gd(n),
        color="#d62728",
        linewidth=2.0,
        label=(
            f"ISO 8608 fit: class {fit.road_class}, w = {fit.w:.2f}\n"
            f"Gd(n0) = {fit.gd_n0:.3g} m³ (95 %: {ci_lo:.3g}-{ci_hi:.3g})\n"
            f"over {lo:.3g}-{hi:.3g} cycles/m"
        ),
    )


def _draw_classes(ax) -> None:
    from matplotlib.patches import Polygon

    from roadprofile import iso8608

    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    table = iso8608.classes()
    x = np.array(xlim)
    for k, (letter, row) in enumerate(table.iterrows()):
        mean = row["gd_n0_mean_m3"]
        # A has no lower and H no upper limit: shade them as wide as a regular class
        lower, upper = mean / 2.0, mean * 2.0
        # a power law is a straight line on log-log axes: four corners draw the band exactly
        corners = np.column_stack(
            (
                np.concatenate((x, x[::-1])),
                np.concatenate(
                    (iso8608.model(x, lower, iso8608.W), iso8608.model(x[::-1], upper, iso8608.W))
                ),
            )
        )
        band = Polygon(
            corners,
            closed=True,
            facecolor=_BAND_COLOURS[k % 2],
            edgecolor="0.75",
            linewidth=0.5,
            zorder=0,
            label=f"_ISO 8608 class {letter}",
            gid=f"iso8608-class-{letter}",
        )
        ax.add_patch(band)
        _label_class(ax, letter, mean, xlim, ylim)
    ax.set_xlim(xlim)
    ax.set_ylim(ylim)


def _label_class(ax, letter: str, gd_n0: float, xlim, ylim) -> None:
    """Put the class letter on its centre line, as far right as the axes show it."""
    from roadprofile import iso8608

    x0, x1 = np.log10(xlim)
    y0, y1 = np.log10(ylim)
    margin_x, margin_y = 0.04 * (x1 - x0), 0.05 * (y1 - y0)
    # centre line: log Gd = log gd_n0 - w (log n - log n0); visible where y0 < log Gd < y1
    level = np.log10(gd_n0) + iso8608.W * np.log10(iso8608.N0)
    x_at_top = (level - (y1 - margin_y)) / iso8608.W
    x_at_bottom = (level - (y0 + margin_y)) / iso8608.W
    lo, hi = max(x0 + margin_x, x_at_top), min(x1 - margin_x, x_at_bottom)
    visible = lo <= hi
    x = 10.0 ** (hi if visible else x1)
    ax.text(
        x,
        iso8608.model(x, gd_n0, iso8608.W),
        letter,
        ha="center",
        va="center",
        fontsize="large",
        fontweight="bold",
        color="0.35",
        # above the data, on a light box: the right edge is where spectra and fits end
        zorder=5,
        bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "alpha": 0.75, "lw": 0},
        clip_on=True,
        visible=bool(visible),
        gid=f"iso8608-label-{letter}",
    )


def _wavelength_axis(ax) -> None:
    def inverse(values):
        values = np.asarray(values, dtype=np.float64)
        with np.errstate(divide="ignore"):
            return np.where(values > 0, 1.0 / np.where(values > 0, values, 1.0), np.inf)

    top = ax.secondary_xaxis("top", functions=(inverse, inverse))
    top.set_xlabel("wavelength 1/n [m]")


# -- IRI -------------------------------------------------------------------------------------
def iri(series_or_values, ax=None, *, overall: float | None = None, segment_length=None):
    """Bar chart of the IRI per fixed interval, with the overall IRI as a horizontal line.

    Parameters
    ----------
    series_or_values : pandas.Series or array_like
        IRI values [m/km]: the Series `roadprofile.iri(profile, segment_length=...)`
        returns (an IntervalIndex of distances [m]: each bar spans its interval), a
        Series indexed by segment start distance [m], or plain values.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when None.
    overall : float, optional
        The overall IRI [m/km] (``roadprofile.iri(profile)``). Default: the mean of the
        values weighted by their segment lengths (the overall IRI, within a slope sample or
        so per segment, for the Series of `roadprofile.iri`: pass `overall` for the exact
        value).
    segment_length : float, optional
        Segment length [m] for plain values or for the last bar of a Series indexed by
        start distance; plain values without it are drawn against the segment number.

    Returns
    -------
    matplotlib.axes.Axes

    References
    ----------
    ASTM E1926-08, Standard Practice for Computing International Roughness Index of Roads
    from Longitudinal Profile Measurements.
    """
    left, width, values, xlabel = _iri_bars(series_or_values, segment_length)
    if overall is None:
        overall = float(np.sum(values * width) / np.sum(width))
    ax = _axes(ax, _SIZE_WIDE)
    ax.bar(
        left,
        values,
        width=width,
        align="edge",
        color="#9ecae1",
        edgecolor="#3182bd",
        linewidth=0.8,
        label="per segment",
    )
    ax.axhline(overall, color="#d62728", linewidth=1.8, label=f"overall: {overall:.2f} m/km")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("IRI [m/km]")
    ax.set_ylim(0, max(float(np.max(values)), overall) * 1.3)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(loc="upper right", ncols=2, fontsize="small")
    return ax


def _iri_bars(data, segment_length):
    import pandas as pd

    values = np.asarray(data, dtype=np.float64)
    if values.ndim != 1 or values.size == 0:
        raise ProfileError(
            "series_or_values: expected a 1-D series of IRI values [m/km]",
            parameter="series_or_values",
        )
    if not np.isfinite(values).all() or (values < 0).any():
        raise ProfileError(
            "series_or_values: expected finite IRI values >= 0 [m/km]",
            parameter="series_or_values",
        )
    index = data.index if isinstance(data, pd.Series) else None
    if isinstance(index, pd.IntervalIndex):
        return (
            np.asarray(index.left, float),
            np.asarray(index.length, float),
            values,
            ("distance [m]"),
        )
    if index is not None:
        try:
            starts = np.asarray(index, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ProfileError(
                "series_or_values: expected an index of segment start distances [m] or "
                f"intervals, got {index.dtype}",
                parameter="series_or_values",
            ) from exc
        if starts.size > 1 and (np.diff(starts) <= 0).any():
            raise ProfileError(
                "series_or_values: expected increasing segment start distances",
                parameter="series_or_values",
            )
        last = segment_length if segment_length is not None else _last_width(starts)
        width = np.append(np.diff(starts), float(last))
        return starts, width, values, "distance [m]"
    if segment_length is None:
        return np.arange(values.size) + 0.5, np.ones(values.size), values, "segment"
    length = float(segment_length)
    return np.arange(values.size) * length, np.full(values.size, length), values, "distance [m]"


def _last_width(starts: np.ndarray) -> float:
    if starts.size < 2:
        raise ProfileError(
            "segment_length: needed to draw a single segment indexed by distance",
            parameter="segment_length",
        )
    return float(starts[-1] - starts[-2])

