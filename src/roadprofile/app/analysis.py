"""One analysis of a survey section, computed once: the table, the JSON and the report view it.

`analyze` takes the passes over one section and computes everything the command line and the
HTML report show (statistics, repeatability, ISO 8608 class, IRI, ride) into one `Analysis`,
with the notes and warnings a reader must see beside the numbers.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime
import math
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import PurePath
from typing import Any

import numpy as np

from roadprofile.app.conditions import iri_condition
from roadprofile.app.smoothness_details import SmoothnessDetails, smoothness_details
from roadprofile.checks import positive
from roadprofile.profile import Profile, ProfileError

__all__ = [
    "AVERAGE",
    "DETREND_NONE",
    "Analysis",
    "NOTE_SECTIONS",
    "REPEATABILITY_THRESHOLD",
    "SURVEY_FIELDS",
    "ExpectedIri",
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

#: Label of the averaged passes (no pass is ever labelled so: see `pass_labels`).
AVERAGE = "average"
#: Where a note belongs: what was read, the passes, the detrended profile, its statistics,
#: the PSD and ISO 8608 class, the IRI, the smoothness, the ride.
NOTE_SECTIONS = ("input", "passes", "profile", "statistics", "psd", "iri", "smoothness", "ride")
#: The fields a road agency puts at the head of a report, in order.
SURVEY_FIELDS = ("section", "lane", "direction", "operator", "date", "device")
# header keys (lower case) that mean a survey field, beside the field's own name
_SURVEY_SYNONYMS = {
    "section": ("section id", "section_id", "sectionid", "section name", "route", "segment"),
    "lane": ("lane id", "lane_id", "lane number"),
    "direction": ("dir", "travel direction", "bound"),
    "operator": ("driver", "surveyor", "user", "technician"),
    "date": ("survey date", "test date", "date collected", "collected"),
    "device": ("profiler", "instrument", "equipment", "vehicle", "device id", "serial"),
}
#: AASHTO R 56 (as ProVAL applies it): the least IRI-filtered cross-correlation of
#: repeated runs of one profiler for them to count as repeatable.
REPEATABILITY_THRESHOLD = 0.92
#: Interval lengths [m] the IRI is reported over by default (see `iri_interval`).
IRI_INTERVALS_M = (10.0, 20.0, 25.0, 50.0, 100.0, 200.0, 500.0, 1000.0)
#: Default number of IRI intervals at least (the interval is the longest that gives them).
IRI_MIN_INTERVALS = 8
#: IRI no road has [m/km]: the IRI scale of Sayers, Gillespie & Queiroz (1986, World Bank
#: Technical Paper 45, Fig. 1.3) ends near 20 m/km for rough unpaved roads; a value above
#: the upper bound, or below the lower (a tenth of a new runway's), points at a unit mistake.
PLAUSIBLE_IRI_M_PER_KM = (0.05, 30.0)
#: Largest plausible elevation change between adjacent samples, as a slope [m/m]: a 45°
#: step; joints, faults and potholes stay well below it at profiler spacings.
PLAUSIBLE_STEP_SLOPE = 1.0
# (unit, metres per unit) that a too rough profile may really be in, the likeliest first
_SMALLER_UNITS = (("mm", 1e-3), ("in", 0.0254), ("cm", 1e-2), ("um", 1e-6))
DETREND_NONE = "none"


@dataclasses.dataclass(frozen=True, eq=False)
class Analysis:
    """Everything computed about one section; every output is a view of it.

    Attributes
    ----------
    title : str
        Heading of a report.
    created : datetime.datetime
        When the analysis was made (local time, with its UTC offset).
    sources : tuple of str
        Where each pass came from (its file), in the order of `passes`.
    labels : tuple of str
        A distinct label per pass (`pass_labels`); never `AVERAGE`.
    passes : tuple of Profile
        The passes as read.
    aligned : tuple of Profile
        The passes aligned on the first pass's grid; empty for one pass.
    average : Profile
        The average of the passes, or the only pass; not detrended.
    detrended : dict of str to Profile
        Each pass detrended, by label, then `AVERAGE` (the `road`) for several passes.
    stats : dict of str to ProfileStats
        ``roadprofile.describe`` of each profile of `detrended`.
    fits : dict of str to Iso8608Fit or None
        ``roadprofile.iso8608.fit`` of each profile of `detrended` (None: too short).
    iris : dict of str to float or None
        IRI [m/km] of each profile of `detrended` (None: too short).
    repeatability : pandas.DataFrame or None
        ``roadprofile.repeatability(passes)``; None for one pass.
    repeatable : bool or None
        Whether every pair's IRI-filtered cross-correlation reaches
        `REPEATABILITY_THRESHOLD`; None when it could not be computed.
    spectrum : Spectrum or None
        The PSD of `road` the ISO 8608 fit used.
    iri_segments : pandas.Series or None
        IRI of `road` per interval of `iri_segment_length` [m/km].
    iri_segment_length : float
        The interval [m].
    survey : dict of str to str or None
        The fields of `SURVEY_FIELDS`: given, else from the files' headers, else None.
    car : vehicle.HalfCar or None
        The car of the ride; None when no ride was asked for.
    thresholds : vehicle.sweep.Thresholds or None
        The limits of the ride verdict.
    sweep : pandas.DataFrame or None
        ``vehicle.sweep(car, road, speeds_kmh)``, a row per speed simulated.
    settings : dict
        ``detrend``, ``detrend_options``, ``max_shift_m``, ``speeds_kmh`` (empty: no ride).
    assumed_units : dict of str to tuple of str
        Per pass label, the quantities whose unit the file did not give (metres assumed).
    warnings : tuple of str
        What a reader must not miss: implausible results (likely unit mistakes) and
        passes less repeatable than `REPEATABILITY_THRESHOLD`.
    notes : dict of str to tuple of str
        Per section (`NOTE_SECTIONS`): warnings raised while computing it, what could not
        be computed and why, and what was assumed.
    track : str or None
        The channel (wheel path) analysed, for a file of several; None for one.
    smoothness : roadprofile.app.smoothness.Smoothness or None
        The ride statistics of `road` (IRI and Ride Number per segment, profilograph index,
        must-grind bumps, localized roughness), when asked for.
    pair : dict or None
        For a file of two wheel paths, `pair_of` the two tracks' analyses: ``left``,
        ``right``, ``iri`` (of each road), ``mri``, ``hri`` [m/km] and ``segments``.
    expected_iris : dict of str to ExpectedIri or None
        `expected_iri_of` each fit of `fits`: the IRI a Gaussian road of the fitted
        spectrum, and of its class, would have on average.
    smoothness_details : roadprofile.app.smoothness_details.SmoothnessDetails or None
        With `smoothness`: the continuous IRI of `road`, the threshold in m/km and the
        constants the smoothness ran with.
    class_limits : (float, float) or None
        The Gd(n0) limits [m^3] of the ISO 8608 class of `fit` (upper: inf for the last).
    """

    title: str
    created: datetime.datetime
    sources: tuple[str, ...]
    labels: tuple[str, ...]
    passes: tuple[Profile, ...]
    aligned: tuple[Profile, ...]
    average: Profile
    detrended: Mapping[str, Profile]
    stats: Mapping[str, Any]
    fits: Mapping[str, Any]
    iris: Mapping[str, float | None]
    repeatability: Any
    repeatable: bool | None
    spectrum: Any
    iri_segments: Any
    iri_segment_length: float
    survey: Mapping[str, str | None]
    car: Any
    thresholds: Any
    sweep: Any
    settings: Mapping[str, Any]
    assumed_units: Mapping[str, tuple[str, ...]]
    warnings: tuple[str, ...]
    notes: Mapping[str, tuple[str, ...]]
    track: str | None = None
    smoothness: Any = None
    pair: Any = None
    expected_iris: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    smoothness_details: SmoothnessDetails | None = None
    class_limits: tuple[float, float] | None = None

    @property
    def road_label(self) -> str:
        """The key of `road` in `detrended`, `stats`, `fits` and `iris`."""
        return AVERAGE if len(self.passes) > 1 else self.labels[0]

    @property
    def road(self) -> Profile:
        """`average` detrended: the profile of the class, IRI and ride."""
        return self.detrended[self.road_label]

    @property
    def fit(self):
        """The ISO 8608 fit of `road` (None: too short)."""
        return self.fits[self.road_label]

    @property
    def iri(self) -> float | None:
        """IRI of `road` [m/km] (None: too short)."""
        return self.iris[self.road_label]

    @property
    def expected_iri(self) -> ExpectedIri | None:
        """`expected_iri_of` the fit of `road` (None: no fit)."""
        return self.expected_iris.get(self.road_label)

    @property
    def iri_condition(self) -> str | None:
        """The FHWA rating of `iri` (`roadprofile.app.conditions`)."""
        return None if self.iri is None else iri_condition(self.iri)

    def all_notes(self) -> list[str]:
        """Every note once, in section order."""
        seen: dict[str, None] = {}
        for section in NOTE_SECTIONS:
            seen.update(dict.fromkeys(self.notes.get(section, ())))
        return list(seen)


@dataclasses.dataclass(frozen=True)
class ExpectedIri:
    """The mean IRI [m/km] of Gaussian roads of a fitted ISO 8608 spectrum and of its class.

    Attributes
    ----------
    fitted : float
        ``roadprofile.iso8608.expected_iri`` of the fitted Gd(n0) and w.
    of_class : float
        The same for the class's geometric mean Gd(n0) and w = 2.
    road_class : str
        The class.
    dx : float or None
        The spacing [m] the values are for (that of the profile: what ``roadprofile.iri``
        computes at it), or None for the IRI's continuous definition.
    class_gd_n0 : float
        The class's geometric mean Gd(n0) [m^3] `of_class` is for.
    """

    fitted: float
    of_class: float
    road_class: str
    dx: float | None
    class_gd_n0: float = math.nan


def expected_iri_of(fit) -> ExpectedIri | None:
    """`ExpectedIri` of an ISO 8608 fit (None for no fit), at the spacing of its profile.

    The ISO 8608 band, cut at the Nyquist frequency of that spacing (which is all such a
    profile can hold).
    """
    if fit is None:
        return None
    from roadprofile import iso8608

    dx = fit.spectrum.meta.get("dx")
    dx = float(dx) if dx else None
    band = iso8608.BAND if dx is None else (iso8608.BAND[0], min(iso8608.BAND[1], 0.5 / dx))
    if band[0] >= band[1]:
        return None
    fitted = iso8608.expected_iri(fit.gd_n0, fit.w, band=band, dx=dx)
    level = iso8608.class_gd_n0(fit.road_class)
    of_class = iso8608.expected_iri(level, iso8608.W, band=band, dx=dx)
    return ExpectedIri(float(fitted), float(of_class), fit.road_class, dx, float(level))


class _Notes:
    """Notes per section: the warnings raised while computing it, and what failed."""

    def __init__(self) -> None:
        self.by_section: dict[str, list[str]] = {key: [] for key in NOTE_SECTIONS}

    def add(self, section: str, text: str) -> None:
        if text not in self.by_section[section]:
            self.by_section[section].append(text)

    @contextlib.contextmanager
    def collect(self, section: str, prefix: str = "") -> Iterator[None]:
        """Record the warnings raised inside the block as notes of `section`."""
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                yield
            finally:
                for warning in caught:
                    self.add(section, f"{prefix}{warning.message}")

    def attempt(self, section: str, what: str, func: Callable[[], Any], label: str = "") -> Any:
        """``func()``, or None with a note when it raises ProfileError (e.g. too short).

        The notes start with `label` (the profile they are about), if any; a warning's own
        text names its step, a failure is said as "`what`: not computed".
        """
        prefix = f"{label}: " if label else ""
        with self.collect(section, prefix=prefix):
            try:
                return func()
            except ProfileError as exc:
                self.add(section, f"{prefix}{what}: not computed: {exc}")
                return None

    def frozen(self) -> dict[str, tuple[str, ...]]:
        return {key: tuple(texts) for key, texts in self.by_section.items()}


# -- labels and survey fields --------------------------------------------------------------
def pass_labels(names: Sequence[str]) -> tuple[str, ...]:
    """A distinct, readable label per pass, from its file path or name.

    The label is the file stem, with as many parent folders as it takes to tell passes
    apart (``run1/left.csv``, ``run2/left.csv`` -> ``run1/left``, ``run2/left``); a pass
    whose stem is `AVERAGE` keeps its folder (or becomes ``"average (pass)"``), so it never
    collides with the average; what no folder tells apart gets `` (2)``, `` (3)``.

    Parameters
    ----------
    names : sequence of str
        Paths or names, one per pass; an empty one becomes ``"pass i"`` (1-based).
    """
    parts = []
    for i, name in enumerate(names):
        name = printable(name)
        path = PurePath(name) if name else PurePath(f"pass {i + 1}")
        pieces = [p for p in path.parts if p not in ("/", "\\", ".")] or [f"pass {i + 1}"]
        pieces[-1] = PurePath(pieces[-1]).stem or pieces[-1]
        parts.append(pieces)
    depth = [1] * len(parts)

    def label(i: int) -> str:
        return "/".join(parts[i][-depth[i] :])

    while True:
        labels = [label(i) for i in range(len(parts))]
        clash = {
            i
            for i, text in enumerate(labels)
            if (labels.count(text) > 1 or text == AVERAGE) and depth[i] < len(parts[i])
        }
        if not clash:
            break
        for i in clash:
            depth[i] += 1
    result: list[str] = []
    for text in labels:
        base = f"{AVERAGE} (pass)" if text == AVERAGE else text
        candidate, k = base, 2
        while candidate in result:
            candidate, k = f"{base} ({k})", k + 1
        result.append(candidate)
    return tuple(result)


def printable(text: str) -> str:
    """`text` with the bytes of a file name that are not UTF-8 (surrogate escapes) as U+FFFD.

    Labels go into tables, figures and JSON, which hold text, not bytes.
    """
    return text.encode("utf-8", "surrogateescape").decode("utf-8", "replace")


def survey_fields(
    passes: Sequence[Profile], given: Mapping[str, str | None] | None = None
) -> dict[str, str | None]:
    """The report's header fields: as `given`, else from the files' headers, else None.

    A header field (``meta["header"]`` of a pass, as the readers collect it) matches by its
    name or a usual synonym, case-insensitively (``Section ID`` -> section, ``Profiler`` ->
    device); the first pass that has a field gives it.
    """
    given = dict(given or {})
    unknown = set(given) - set(SURVEY_FIELDS)
    if unknown:
        raise ProfileError(f"survey: unknown field(s) {sorted(unknown)}; expected {SURVEY_FIELDS}")
    fields: dict[str, str | None] = {}
    for name in SURVEY_FIELDS:
        if given.get(name):
            fields[name] = str(given[name])
            continue
        keys = (name, *_SURVEY_SYNONYMS[name])
        fields[name] = next(
            (
                str(value).strip()
                for p in passes
                for key, value in dict(p.meta.get("header") or {}).items()
                if str(key).strip().lower() in keys and str(value).strip()
            ),
            None,
        )
    return fields


def iri_interval(length: float) -> float:
    """Default IRI reporting interval [m] for a profile `length` [m] long.

    The longest of `IRI_INTERVALS_M` that gives at least `IRI_MIN_INTERVALS` intervals
    (10 m for a 150 m walking-profiler section, 100 m for a kilometre), and never less
    than the shortest.
    """
    fitting = [d for d in IRI_INTERVALS_M if d * IRI_MIN_INTERVALS <= length]
    return max(fitting) if fitting else IRI_INTERVALS_M[0]


# -- plausibility --------------------------------------------------------------------------
def implausible(label: str, profile: Profile, iri: float | None) -> list[str]:
    """Warnings for results no road gives, each naming the likely unit mistake.

    Two checks: elevation steps between adjacent samples steeper than
    `PLAUSIBLE_STEP_SLOPE`, and an IRI outside `PLAUSIBLE_IRI_M_PER_KM`. The elevation
    unit of the file (``meta["units"]``, or metres assumed) is named with the unit that
    would make the result plausible.
    """
    unit = _elevation_unit(profile)
    found: list[str] = []
    z = profile.elevation
    if z.size > 1:
        slope = float(np.max(np.abs(np.diff(z)))) / profile.dx
        if slope > PLAUSIBLE_STEP_SLOPE:
            found.append(
                f"{label}: elevation steps up to {slope * profile.dx:.3g} m between samples "
                f"{profile.dx:g} m apart (a slope of {slope:.3g}): no road surface has them; "
                f"the elevations were read in {unit}: are they in mm? (--units mm)"
            )
    if iri is None or not math.isfinite(iri):
        return found
    low, high = PLAUSIBLE_IRI_M_PER_KM
    if iri > high:
        guess = next(((u, f) for u, f in _SMALLER_UNITS if low * 10 <= iri * f <= high), None)
        hint = (
            f"if the elevations are in {guess[0]}, the IRI is {iri * guess[1]:.3g} m/km "
            f"(--units {guess[0]})"
            if guess
            else "check the elevation unit (--units)"
        )
        found.append(
            f"{label}: IRI {iri:.4g} m/km, rougher than any road (the IRI scale ends near "
            f"20 m/km, for rough unpaved roads); the elevations were read in {unit}: {hint}"
        )
    elif iri < low:
        found.append(
            f"{label}: IRI {iri:.3g} m/km, smoother than any measured road; the elevations "
            f"were read in {unit}: if they are in metres, the IRI is "
            f"{iri / _unit_metres(unit):.3g} m/km (--units m)"
            if unit != "m"
            else f"{label}: IRI {iri:.3g} m/km, smoother than any measured road: check the "
            "elevation unit (--units)"
        )
    return found


#: Share of a profile resting on filled dropouts above which every output warns.
FILLED_WARNING_FRACTION = 0.10


def filled_warnings(label: str, profile: Profile) -> list[str]:
    """A warning when more than `FILLED_WARNING_FRACTION` of `profile` is filled, not measured."""
    from roadprofile.gaps import total_fraction

    fraction = total_fraction(profile)
    if fraction <= FILLED_WARNING_FRACTION:
        return []
    return [
        f"{label}: {100 * fraction:.3g} % of the profile is filled dropouts, not measured: its "
        "results rest on interpolated data (see each segment's filled fraction)"
    ]


def _elevation_unit(profile: Profile) -> str:
    units = profile.meta.get("units")
    if isinstance(units, Mapping) and units.get("elevation"):
        return str(units["elevation"])
    return "m"


def _unit_metres(unit: str) -> float:
    from roadprofile.io._common import UNITS

    return UNITS.get(unit.lower(), 1.0)


def _assumed(profile: Profile) -> tuple[str, ...]:
    return tuple(profile.meta.get("units_assumed") or ())


def assumed_units_note(label: str, profile: Profile) -> str | None:
    """The note that a profile's units were assumed (``meta["units_assumed"]``), or None."""
    quantities = _assumed(profile)
    if not quantities:
        return None
    plural = "s" if len(quantities) > 1 else ""
    return (
        f"{label}: {' and '.join(quantities)} unit{plural} not given in the file; "
        "metres assumed (--units to say)"
    )


# -- the analysis ----------------------------------------------------------------------------
def _check_passes(passes: Any) -> tuple[Profile, ...]:
    items = (passes,) if isinstance(passes, Profile) else tuple(passes)
    if not items:
        raise ProfileError("passes: expected at least one Profile, got none")
    for i, item in enumerate(items):
        if not isinstance(item, Profile):
            raise ProfileError(f"passes[{i}]: expected a roadprofile.Profile, got {item!r:.60}")
    return items


def _speeds(speeds_kmh: Any) -> tuple[float, ...]:
    expected = "expected distinct finite speeds > 0 in km/h"
    try:
        speeds = tuple(float(v) for v in np.atleast_1d(np.asarray(speeds_kmh, dtype=float)))
    except (TypeError, ValueError):
        raise ProfileError(f"speeds_kmh: {expected}, got {speeds_kmh!r}") from None
    if not speeds or not all(math.isfinite(v) and v > 0 for v in speeds):
        raise ProfileError(f"speeds_kmh: {expected}, got {speeds_kmh!r}")
    if len(set(speeds)) != len(speeds):
        raise ProfileError(f"speeds_kmh: {expected}, got repeated speeds in {speeds_kmh!r}")
    return tuple(sorted(speeds))  # a sweep reads from slow to fast


def _detrended(profile: Profile, method: str, options: Mapping[str, Any]) -> Profile:
    import roadprofile as rp

    if method == DETREND_NONE:
        return profile
    return rp.detrend(profile, method, **options)


def analyze(
    passes: Profile | Sequence[Profile],
    *,
    sources: Sequence[str] = (),
    title: str | None = None,
    detrend: str = "linear",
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
        The passes over the section (elevations [m]), in the order given.
    sources : sequence of str, optional
        The file of each pass (default: each pass's ``meta["source"]`` or name); the
        labels are made from them (`pass_labels`).
    title : str, optional
        Heading of a report; default "Road profile report".
    detrend : str, default "linear"
        `roadprofile.detrend` method for each pass and the average, or "none".
    detrend_options : mapping, optional
        Keywords of that method (``order``, ``cutoff_wavelength``, ``window``).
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
        raise ProfileError(f"sources: expected one per pass ({len(passes)}), got {len(sources)}")
    sources = tuple(
        str(s)
        for s in (sources or [p.meta.get("source") or p.name or "" for p in passes])
    )
    labels = pass_labels(sources)
    # every later table (repeatability, statistics) names a pass by its label
    passes = tuple(labelled(p, label) for p, label in zip(passes, labels, strict=True))
    notes = _Notes()
    found: list[str] = []

    assumed = {label: _assumed(p) for label, p in zip(labels, passes, strict=True)}
    for label, p in zip(labels, passes, strict=True):
        note = assumed_units_note(label, p)
        if note:
            notes.add("input", note)

    aligned: tuple[Profile, ...] = ()
    repeatability = None
    with notes.collect("passes"):
        if len(passes) > 1:
            aligned = tuple(rp.align(passes, max_shift=max_shift))
            average = rp.average(passes, max_shift=max_shift)
            repeatability = rp.repeatability(passes, max_shift=max_shift)
        else:
            average = passes[0]
    repeatable = _repeatable(repeatability, found, notes)

    with notes.collect("profile"):
        detrended = {
            label: _detrended(p, detrend, options) for label, p in zip(labels, passes, strict=True)
        }
        if len(passes) > 1:
            detrended[AVERAGE] = _detrended(average, detrend, options)
    road_label = AVERAGE if len(passes) > 1 else labels[0]
    road = detrended[road_label]
    with notes.collect("statistics"):
        stats = {label: rp.describe(p) for label, p in detrended.items()}
    fits = {
        label: notes.attempt("psd", "ISO 8608 fit", lambda p=p: rp.iso8608.fit(p), label)
        for label, p in detrended.items()
    }
    iris = {
        label: notes.attempt("iri", "IRI", lambda p=p: float(rp.iri(p)), label)
        for label, p in detrended.items()
    }
    expected = {label: expected_iri_of(fit) for label, fit in fits.items()}
    for label, p in detrended.items():
        found.extend(implausible(label, p, iris[label]))
        found.extend(filled_warnings(label, p))

    fit = fits[road_label]
    spectrum = fit.spectrum if fit is not None else None
    if spectrum is None:
        spectrum = notes.attempt("psd", "PSD", lambda: rp.psd(road, detrend="linear"))
    interval = (
        iri_interval(road.length)
        if iri_segment_length is None
        else positive(iri_segment_length, "iri_segment_length", "interval in metres")
    )
    overall = iris[road_label]
    segments = None
    if overall is not None:
        segments = notes.attempt(
            "iri", "IRI per interval", lambda: rp.iri(road, segment_length=interval)
        )

    road_smoothness = _smoothness(road, road_label, notes) if smoothness else None
    details = None if road_smoothness is None else smoothness_details(road_smoothness)
    car_used = table = limits = None
    speeds: tuple[float, ...] = ()
    if ride:
        from vehicle.halfcar import HalfCar
        from vehicle.sweep import Thresholds

        speeds = _speeds(speeds_kmh)
        car_used = HalfCar() if car is None else car
        limits = Thresholds() if thresholds is None else thresholds
        if detrend == DETREND_NONE:
            notes.add("ride", "the road was not detrended: body displacements follow its grade")
        table = _sweep(car_used, road, speeds, limits, progress, notes)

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
        repeatable=repeatable,
        spectrum=spectrum,
        iri_segments=segments,
        iri_segment_length=float(interval),
        survey=survey_fields(passes, survey),
        car=car_used,
        thresholds=limits,
        sweep=table,
        settings={
            "detrend": detrend,
            "detrend_options": options,
            "max_shift_m": float(max_shift),
            "speeds_kmh": speeds,
        },
        assumed_units=assumed,
        warnings=tuple(dict.fromkeys(found)),
        notes=notes.frozen(),
        track=track,
        smoothness=road_smoothness,
        expected_iris=expected,
        smoothness_details=details,
        class_limits=_class_limits(fit),
    )


def _class_limits(fit) -> tuple[float, float] | None:
    """The Gd(n0) limits [m^3] of the ISO 8608 class of `fit` (None: no fit)."""
    if fit is None:
        return None
    from roadprofile import iso8608

    limits = iso8608.classes().loc[fit.road_class]
    return float(limits["gd_n0_lower_m3"]), float(limits["gd_n0_upper_m3"])


def _smoothness(road: Profile, label: str, notes: _Notes):
    from roadprofile.app.smoothness import smoothness

    return notes.attempt("smoothness", "smoothness", lambda: smoothness({label: road}))


def pair_of(left: Analysis, right: Analysis, *, segment_length: float | None = None) -> dict:
    """MRI and HRI (ASTM E1926) of the roads of two wheel paths' analyses.

    Parameters
    ----------
    left, right : Analysis
        The analyses of the left and right wheel paths (their `road` profiles).
    segment_length : float, optional
        Interval [m] of the per-segment values; default `left`'s IRI interval.

    Returns
    -------
    dict
        ``left``, ``right`` (track names), ``iri`` (dict of the two roads' IRI [m/km]),
        ``mri``, ``hri`` [m/km] overall, ``segments`` (DataFrame ``mri_m_per_km``,
        ``hri_m_per_km`` on an IntervalIndex ``distance_m``), ``sweep``: the two rides as
        one two-track `vehicle.sweep` table (indexed by ``track`` "left", "right" and
        ``speed_kmh``), or None unless both analyses rode at the same speeds.
    """
    import pandas as pd

    import roadprofile as rp

    interval = left.iri_segment_length if segment_length is None else segment_length
    a, b = left.road, right.road
    mri = rp.mri(a, b, segment_length=interval)
    return {
        "left": left.track or "left",
        "right": right.track or "right",
        "iri": {left.track or "left": left.iri, right.track or "right": right.iri},
        "mri": float(rp.mri(a, b)),
        "hri": float(rp.hri(a, b)),
        "segments": pd.DataFrame(
            {"mri_m_per_km": mri, "hri_m_per_km": rp.hri(a, b, segment_length=interval)}
        ),
        "sweep": _two_track_sweep(left, right),
    }


def _two_track_sweep(left: Analysis, right: Analysis):
    """The rides of two wheel paths as `vehicle.sweep` gives a two-track road's."""
    import pandas as pd

    tables = {"left": left.sweep, "right": right.sweep}
    if any(t is None for t in tables.values()) or not left.sweep.index.equals(right.sweep.index):
        return None
    table = pd.concat(tables, names=["track"])
    table.attrs = {
        "thresholds": dict(left.sweep.attrs.get("thresholds") or {}),
        "tracks": {"left": left.track or "left", "right": right.track or "right"},
    }
    return table


def labelled(profile: Profile, label: str) -> Profile:
    """`profile` named `label` (the same samples, meta and history)."""
    if profile.name == label:
        return profile
    meta, history = profile.meta, profile.history
    return Profile(profile.elevation, profile.dx, profile.start, label, meta, history=history)


def _repeatable(table, found: list[str], notes: _Notes) -> bool | None:
    """Whether every pair reaches `REPEATABILITY_THRESHOLD`; the pairs that do not, warned."""
    if table is None or "iri_correlation" not in table:
        return None
    values = table["iri_correlation"].astype(float)
    low = table[values < REPEATABILITY_THRESHOLD]
    for _, row in low.iterrows():
        found.append(
            f"repeatability: {row['name_i']} / {row['name_j']}: IRI-filtered "
            f"cross-correlation {row['iri_correlation']:.3f}, below the "
            f"{REPEATABILITY_THRESHOLD:.2f} AASHTO R 56 asks of repeated runs: the average "
            "smears what the passes do not share, and its IRI, class and ride understate "
            "the passes' own"
        )
    for _, row in table[values.isna()].iterrows():
        notes.add(
            "passes",
            f"repeatability: {row['name_i']} / {row['name_j']}: no IRI-filtered "
            "cross-correlation (the overlap is too short for the IRI filter): not judged",
        )
    if not low.empty:
        return False
    return None if values.isna().any() else True


def _sweep(car, road: Profile, speeds, thresholds, progress, notes: _Notes):
    """`vehicle.sweep` one speed at a time, behind a progress bar; failing speeds noted."""
    import pandas as pd

    from roadprofile.app.progress import bar
    from vehicle.sweep import sweep

    rows = []
    for speed in bar(speeds, "ride sweep", enabled=progress, describe=lambda v: f"{v:g} km/h"):
        row = notes.attempt(
            "ride",
            f"{speed:g} km/h",
            lambda speed=speed: sweep(car, road, (speed,), thresholds=thresholds),
        )
        if row is not None:
            rows.append(row)
    if not rows:
        return None
    table = pd.concat(rows)
    table.attrs = dict(rows[0].attrs)
    return table
