"""One analysis of a survey section, computed once: the table, the JSON and the report view it.

`analyze` takes the passes over one section and computes everything the command line and the
HTML report show (statistics, repeatability, ISO 8608 class, IRI, ride) into one `Analysis`,
with the notes and warnings a reader must see beside the numbers.
"""

from __future__ import annotations

import datetime
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from roadprofile.app.analysis_result import Analysis, Settings
from roadprofile.app.detrended import DETREND_NONE, chosen, detrend_by
from roadprofile.app.expected import ExpectedIri, expected_iri_of
from roadprofile.app.iri_intervals import IRI_INTERVALS_M, IRI_MIN_INTERVALS, iri_interval
from roadprofile.app.labels import (
    AVERAGE,
    SURVEY_FIELDS,
    labelled,
    pass_labels,
    printable,
    survey_fields,
)
from roadprofile.app.notes import NOTE_SECTIONS, Notes
from roadprofile.app.pairs import TwoTrack, pair_of
from roadprofile.app.plausibility import (
    FILLED_WARNING_FRACTION,
    PLAUSIBLE_IRI_M_PER_KM,
    PLAUSIBLE_STEP_SLOPE,
    assumed_units,
    assumed_units_note,
    filled_warnings,
    implausible,
)
from roadprofile.app.repeatable import REPEATABILITY_THRESHOLD, repeatable
from roadprofile.app.ride_sweep import changed_parameters, checked_speeds, ride_sweep
from roadprofile.app.smoothness_details import smoothness_details
from roadprofile.checks import positive
from roadprofile.profile import Profile, ProfileError
from roadprofile.smoothness import one_run_per_road

if TYPE_CHECKING:
    import pandas as pd

    from roadprofile.app.smoothness import Smoothness

# the names of the application layer's analysis, wherever each is made (the result, labels,
# notes, plausibility, expected IRI, pairs, intervals, repeatability): one import for the
# command line and the views
__all__ = [
    "AVERAGE",
    "DETREND_NONE",
    "FILLED_WARNING_FRACTION",
    "IRI_INTERVALS_M",
    "IRI_MIN_INTERVALS",
    "NOTE_SECTIONS",
    "PLAUSIBLE_IRI_M_PER_KM",
    "PLAUSIBLE_STEP_SLOPE",
    "REPEATABILITY_THRESHOLD",
    "SURVEY_FIELDS",
    "Analysis",
    "ExpectedIri",
    "Settings",
    "TwoTrack",
    "analyze",
    "assumed_units_note",
    "expected_iri_of",
    "filled_warnings",
    "implausible",
    "iri_interval",
    "labelled",
    "pair_of",
    "pass_labels",
    "printable",
    "survey_fields",
]


# -- the analysis ----------------------------------------------------------------------------
def _check_passes(passes: Any) -> tuple[Profile, ...]:
    items = (passes,) if isinstance(passes, Profile) else tuple(passes)
    if not items:
        raise ProfileError("passes: expected at least one Profile, got none", parameter="passes")
    for i, item in enumerate(items):
        if not isinstance(item, Profile):
            raise ProfileError(f"passes[{i}]: expected a roadprofile.Profile, got {item!r:.60}")
    return items


@one_run_per_road
def analyze(
    passes: Profile | Sequence[Profile],
    *,
    sources: Sequence[str] = (),
    title: str | None = None,
    detrend: str | None = None,
    detrend_options: Mapping[str, Any] | None = None,
    max_shift: float = 2.0,
    iri_segment_length: float | None = None,
    ride: bool = True,
    car=None,
    speeds_kmh: Any = (20, 40, 60, 80, 100, 120),
    thresholds=None,
    survey: Mapping[str, str | None] | None = None,
    progress: bool | None = None,
    track: str | None = None,
    smoothness: bool = False,
) -> Analysis:
    """Analyse the passes over one section, once, for every view of the result.

    Parameters
    ----------
    passes : Profile or sequence of Profile
        The passes over the section (elevations [m]), in the order given. Their
        exclusions (`roadprofile.exclude`), the union of those of every pass, are carried
        to each detrended pass and the average: the IRI per interval and the smoothness
        mark the segments and stretches that overlap one, and the IRIs and smoothness
        overall are over the included length (said in a note of the IRI section).
    sources : sequence of str, optional
        The file of each pass (default: each pass's ``meta["source"]`` or name); the
        labels are made from them (`pass_labels`).
    title : str, optional
        Heading of a report; default "Road profile report".
    detrend : str, optional
        `roadprofile.detrend` method for each pass and the average, or "none". Default:
        `roadprofile.detrending.default_detrending` of the shortest of them: the ISO 8608
        band's high-pass (cut-off 90.9 m) from 181.8 m on, with a note saying so, else
        "linear". `settings` holds the method used.
    detrend_options : mapping, optional
        Keywords of that method (``order``, ``cutoff_wavelength``, ``window``); only with
        `detrend` given.
    max_shift : float, default 2.0
        Largest shift searched when aligning the passes [m].
    iri_segment_length : float, optional
        IRI reporting interval [m]; default `iri_interval` of the road's length.
    ride : bool, default True
        Run the half-car speed sweep over the road.
    car : vehicle.HalfCar, optional
        The car of the ride; default the source paper's Table 1.
    speeds_kmh : sequence of float, default (20, 40, ..., 120)
        Speeds of the ride sweep [km/h].
    thresholds : vehicle.sweep.Thresholds, optional
        Limits of the ride verdict; default ISO 2631-1 comfort limits on aw.
    survey : mapping, optional
        Fields of `SURVEY_FIELDS` (section, lane, ...); the rest come from the headers.
    progress : bool, optional
        Show a progress bar over the sweep on stderr; default only on a terminal.
    track : str, optional
        The channel (wheel path) the passes are of, for a file of several.
    smoothness : bool, default False
        Also compute the ride statistics of the road (`roadprofile.app.smoothness`).

    Returns
    -------
    Analysis

    Raises
    ------
    ProfileError
        For bad passes or parameters, or passes that cannot be aligned. A step the data do
        not allow (an ISO 8608 fit or IRI of a too short profile, a ride shorter than
        ISO 2631-1 needs) is left out with a note instead.

    References
    ----------
    The source paper, section 3 (three passes averaged, detrended, described); ISO
    8608:2016; ASTM E1926-08; ISO 2631-1:1997; AASHTO R 56 (repeatability of runs).
    """
    import roadprofile as rp

    passes = _check_passes(passes)
    options = dict(detrend_options or {})
    if sources and len(sources) != len(passes):
        raise ProfileError(
            f"sources: expected one per pass ({len(passes)}), got {len(sources)}",
            parameter="sources",
        )
    sources = tuple(
        str(s) for s in (sources or [p.meta.get("source") or p.name or "" for p in passes])
    )
    labels = pass_labels(sources)
    # every later table (repeatability, statistics) names a pass by its label
    passes = tuple(labelled(p, label) for p, label in zip(passes, labels, strict=True))
    notes = Notes()
    found: list[str] = []

    assumed = {label: assumed_units(p) for label, p in zip(labels, passes, strict=True)}
    for label, p in zip(labels, passes, strict=True):
        note = assumed_units_note(label, p)
        if note:
            notes.add("input", note)

    aligned: tuple[Profile, ...] = ()
    repeatability = None
    with notes.collect("passes"):
        if len(passes) > 1:
            # aligned once: the average and the repeatability take the alignment as it is
            aligned = tuple(rp.align(passes, max_shift=max_shift))
            average = rp.average(passes, max_shift=max_shift, aligned=aligned)
            repeatability = rp.repeatability(passes, max_shift=max_shift, aligned=aligned)
        else:
            average = passes[0]
    repeats = repeatable(repeatability, found, notes, track)

    with notes.collect("profile"):
        detrend, options, note = chosen(detrend, options, (*passes, average))
        if note:
            notes.add("profile", note)
        detrended = {
            label: detrend_by(p, detrend, options) for label, p in zip(labels, passes, strict=True)
        }
        if len(passes) > 1:
            detrended[AVERAGE] = detrend_by(average, detrend, options)
    # detrended over the whole length, then the exclusions of any pass on every profile
    # (the average too): the statistics that report segments mark them, the overall
    # values are over the included length (`roadprofile.exclude`)
    detrended = dict(zip(detrended, rp.exclusions.common(detrended.values()), strict=True))
    road_label = AVERAGE if len(passes) > 1 else labels[0]
    road = detrended[road_label]
    excluded = rp.exclusions.note(road, road_label)
    if excluded:
        notes.add("iri", excluded)
    with notes.collect("statistics"):
        stats = {label: rp.describe(p) for label, p in detrended.items()}
    fits = {
        label: notes.attempt("psd", "ISO 8608 fit", lambda p=p: rp.iso8608.fit(p), label)
        for label, p in detrended.items()
    }
    interval = (
        iri_interval(road.length)
        if iri_segment_length is None
        else positive(iri_segment_length, "iri_segment_length", "interval in metres")
    )
    iris, segments = {}, None
    for label, p in detrended.items():  # the road last: its IRI per interval too
        iris[label], per = _iri(p, label, interval if label == road_label else None, notes)
        segments = per if label == road_label else segments
    expected = {label: expected_iri_of(fit) for label, fit in fits.items()}
    for label, p in detrended.items():
        found.extend(implausible(label, p, iris[label]))
        found.extend(filled_warnings(label, p))

    fit = fits[road_label]
    spectrum = fit.spectrum if fit is not None else None
    if spectrum is None:
        spectrum = notes.attempt("psd", "PSD", lambda: rp.psd(road, detrend="linear"))

    road_smoothness = _smoothness(road, road_label, notes) if smoothness else None
    details = None if road_smoothness is None else smoothness_details(road_smoothness)
    car_used = table = limits = None
    speeds: tuple[float, ...] = ()
    if ride:
        from vehicle.halfcar import HalfCar
        from vehicle.sweep import Thresholds

        speeds = checked_speeds(speeds_kmh)
        car_used = HalfCar() if car is None else car
        limits = Thresholds() if thresholds is None else thresholds
        if detrend == DETREND_NONE:
            notes.add("ride", "the road was not detrended: body displacements follow its grade")
        table = ride_sweep(car_used, road, speeds, limits, progress, notes)

    return Analysis(
        title=title or "Road profile report",
        created=datetime.datetime.now(datetime.timezone.utc).astimezone(),
        sources=sources,
        labels=labels,
        passes=passes,
        aligned=aligned,
        average=average,
        detrended=detrended,
        stats=stats,
        fits=fits,
        iris=iris,
        repeatability=repeatability,
        repeatable=repeats,
        spectrum=spectrum,
        iri_segments=segments,
        iri_segment_length=float(interval),
        survey=survey_fields(passes, survey),
        car=car_used,
        thresholds=limits,
        sweep=table,
        settings=Settings(
            detrend=detrend,
            detrend_options=options,
            max_shift_m=float(max_shift),
            speeds_kmh=speeds,
        ),
        assumed_units=assumed,
        warnings=tuple(dict.fromkeys(found)),
        notes=notes.frozen(),
        track=track,
        smoothness=road_smoothness,
        expected_iris=expected,
        smoothness_details=details,
        class_limits=_class_limits(fit),
        car_changed=changed_parameters(car_used),
    )


def _class_limits(fit) -> tuple[float, float] | None:
    """The Gd(n0) limits [m^3] of the ISO 8608 class of `fit` (None: no fit)."""
    if fit is None:
        return None
    from roadprofile import iso8608

    limits = iso8608.classes().loc[fit.road_class]
    return float(limits["gd_n0_lower_m3"]), float(limits["gd_n0_upper_m3"])


def _iri(
    profile: Profile, label: str, interval: float | None, notes: Notes
) -> tuple[float | None, pd.Series | None]:
    """IRI of `profile` [m/km] overall and, for an `interval` [m], per interval (or None).

    Asked apart, so that a failing interval leaves the overall IRI; one quarter-car run
    serves both (`analyze` runs as `one_run_per_road`).
    """
    import roadprofile as rp

    overall = notes.attempt("iri", "IRI", lambda: float(rp.iri(profile)), label)
    if interval is None or overall is None:
        return overall, None
    segments = notes.attempt(
        "iri", "IRI per interval", lambda: rp.iri(profile, segment_length=interval)
    )
    return overall, segments


def _smoothness(road: Profile, label: str, notes: Notes) -> Smoothness | None:
    from roadprofile.app.smoothness import smoothness

    return notes.attempt("smoothness", "smoothness", lambda: smoothness({label: road}))
