"""The result of one analysis of a section (`Analysis`) and what it was asked (`Settings`).

`roadprofile.app.analysis.analyze` makes it; the text, the JSON and the HTML report view it.
"""

from __future__ import annotations

import dataclasses
import datetime
from collections.abc import Mapping
from typing import TYPE_CHECKING, TypedDict

from roadprofile.app.conditions import iri_condition
from roadprofile.app.labels import AVERAGE
from roadprofile.app.notes import NOTE_SECTIONS
from roadprofile.profile import Profile

if TYPE_CHECKING:
    import pandas as pd

    from roadprofile.app.expected import ExpectedIri
    from roadprofile.app.pairs import TwoTrack
    from roadprofile.app.smoothness import Smoothness
    from roadprofile.app.smoothness_details import SmoothnessDetails
    from roadprofile.iso8608 import Iso8608Fit
    from roadprofile.spectrum import Spectrum
    from roadprofile.stats import ProfileStats
    from vehicle.halfcar import HalfCar
    from vehicle.sweep import Thresholds

__all__ = ["Analysis", "Settings"]


class Settings(TypedDict):
    """What `analyze` was asked: read by key, as the JSON document lists it."""

    detrend: str
    detrend_options: dict[str, float]
    max_shift_m: float
    speeds_kmh: tuple[float, ...]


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
    settings : Settings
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
    pair : TwoTrack or None
        For a file of two wheel paths, `pair_of` the two tracks' analyses: ``left``,
        ``right``, ``iri`` (of each road), ``mri``, ``hri`` [m/km], ``segments``, ``sweep``
        (by attribute or, as a dict, by key).
    expected_iris : dict of str to ExpectedIri or None
        `expected_iri_of` each fit of `fits`: the IRI a Gaussian road of the fitted
        spectrum, and of its class, would have on average.
    smoothness_details : roadprofile.app.smoothness_details.SmoothnessDetails or None
        With `smoothness`: the continuous IRI of `road`, the threshold in m/km and the
        constants the smoothness ran with.
    class_limits : (float, float) or None
        The Gd(n0) limits [m^3] of the ISO 8608 class of `fit` (upper: inf for the last).
    car_changed : tuple of str
        The parameters of `car` that differ from the source paper's Table 1.
    """

    title: str
    created: datetime.datetime
    sources: tuple[str, ...]
    labels: tuple[str, ...]
    passes: tuple[Profile, ...]
    aligned: tuple[Profile, ...]
    average: Profile
    detrended: Mapping[str, Profile]
    stats: Mapping[str, ProfileStats]
    fits: Mapping[str, Iso8608Fit | None]
    iris: Mapping[str, float | None]
    repeatability: pd.DataFrame | None
    repeatable: bool | None
    spectrum: Spectrum | None
    iri_segments: pd.Series | None
    iri_segment_length: float
    survey: Mapping[str, str | None]
    car: HalfCar | None
    thresholds: Thresholds | None
    sweep: pd.DataFrame | None
    settings: Settings
    assumed_units: Mapping[str, tuple[str, ...]]
    warnings: tuple[str, ...]
    notes: Mapping[str, tuple[str, ...]]
    track: str | None = None
    smoothness: Smoothness | None = None
    pair: TwoTrack | None = None
    expected_iris: Mapping[str, ExpectedIri | None] = dataclasses.field(default_factory=dict)
    smoothness_details: SmoothnessDetails | None = None
    class_limits: tuple[float, float] | None = None
    car_changed: tuple[str, ...] = ()

    @property
    def road_label(self) -> str:
        """The key of `road` in `detrended`, `stats`, `fits` and `iris`."""
        return AVERAGE if len(self.passes) > 1 else self.labels[0]

    @property
    def road(self) -> Profile:
        """`average` detrended: the profile of the class, IRI and ride."""
        return self.detrended[self.road_label]

    @property
    def fit(self) -> Iso8608Fit | None:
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
    def iri_segment_range(self) -> tuple[float, float] | None:
        """The lowest and highest IRI per interval of `road` [m/km], over the intervals
        that overlap no exclusion (`roadprofile.exclude`), as the overall IRI is over the
        included length (None: no intervals, or every interval overlaps an exclusion)."""
        from roadprofile.smoothness.exclusions import excluded

        if self.iri_segments is None:
            return None
        values = self.iri_segments.to_numpy()[(excluded(self.iri_segments) == "").to_numpy()]
        return (float(values.min()), float(values.max())) if values.size else None

    @property
    def lowest_iri_correlation(self) -> float | None:
        """The least IRI-filtered cross-correlation of a pair of passes (None: one pass)."""
        table = self.repeatability
        known = table is not None and "iri_correlation" in table
        return float(table["iri_correlation"].min()) if known else None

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
