"""The survey's unit of work: one file in, its table rows out (a row per track and
segment), read and computed by whichever process or host runs it.
"""

from __future__ import annotations

import ast
import math
import threading
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from roadprofile.io.messages import clip
from roadprofile.profile import Profile, ProfileError
from roadprofile.smoothness import one_run_per_road
from roadprofile.survey.table import LABELS, pack

__all__ = [
    "ISO_BAND",
    "error_row",
    "error_text",
    "segment_rows",
    "survey_file",
    "survey_files",
]

#: The ISO 8608 fit's band [cycles/m] (`roadprofile.iso8608.fit`'s default).
ISO_BAND = (0.011, 2.83)
# of the message of an unexpected exception, in an error row
_OTHER_CHARS = 200


def survey_file(path: str, options: Mapping[str, Any]) -> list[dict]:
    """The table rows of one file: a row per track and segment, or one error row.

    Parameters
    ----------
    path : str
        The profile file; read here (`roadprofile.read_channels`), by whoever runs this.
    options : mapping
        ``segment_length`` [m], ``class_window`` [m], ``read_options`` (keywords of
        `read_channels`), and for this file ``source`` (its name in the table), ``start_m``
        (chainage added to the distances [m]), ``channels`` (the channels to survey, or None
        for all), ``section``, ``lane``, ``direction``, ``exclusions`` (the (start, end,
        reason) [m] left out of every track, in the file's distances, or None) and
        ``exclusions_from`` (where they were given, named by an error).

    Returns
    -------
    list of dict
        Keyed by `COLUMNS`. A file that cannot be read or surveyed gives one row with
        ``source``, the labels and ``error`` (the `ProfileError` message), the rest NaN.
    """
    labels = _labels(path, options)
    try:
        if threading.current_thread() is not threading.main_thread():
            return _rows(path, options, labels)  # the filters are global: not from a thread
        with warnings.catch_warnings():
            # the fits at a coarse dx warn that the ISO band is cut: a table has no room
            warnings.simplefilter("ignore")
            return _rows(path, options, labels)
    except ProfileError as exc:
        return [{**labels, "error": error_text(_briefly(exc), path)}]
    except Exception as exc:  # a bad file must never stop a survey of thousands
        text = clip(exc, _OTHER_CHARS)  # sanitized: what a library said may quote the file
        return [{**labels, "error": f"cannot survey: {type(exc).__name__}: {text}"}]


def _briefly(exc: ProfileError) -> str:
    """The message of `exc`, a channel name it quotes (a cell of the file's header, not the
    offending token) cut to a short sanitized excerpt (`roadprofile.io.messages.clip`)."""
    message, cause = str(exc), exc.__cause__
    if not isinstance(cause, ProfileError) or not message.startswith("channel "):
        return message
    if not message.endswith(f": {cause}"):
        return message
    quoted = message[len("channel ") : len(message) - len(str(cause)) - 2]
    try:
        name = ast.literal_eval(quoted)
    except (ValueError, SyntaxError):
        return message
    return f"channel {clip(name)!r}: {cause}" if isinstance(name, str) else message


def error_row(path: str, options: Mapping[str, Any], message: str) -> dict:
    """The one row of a file that failed: its ``source``, its labels and ``error``."""
    return {**_labels(path, options), "error": message}


def _labels(path: str, options: Mapping[str, Any]) -> dict:
    return {
        "source": str(options.get("source", path)),
        **{name: options.get(name) for name in LABELS},
    }


def error_text(message: str, path: str) -> str:
    """A file's error as its row says it: the ``source`` column names the file, so not again.

    ``"channel 'y': road.csv: 1 data row(s)"`` becomes ``"channel 'y': 1 data row(s)"``, and
    the ``channel '':`` of a file's one unnamed channel, which says nothing, goes too.
    """
    message = message.replace(f"{path}: ", "", 1)
    return message[len("channel '': ") :] if message.startswith("channel '': ") else message


def _rows(path: str, options: Mapping[str, Any], labels: dict) -> list[dict]:
    import roadprofile as rp
    from roadprofile.io.opening import regular_file

    # a FIFO, a device, a dangling link: an error row, never opened (a FIFO may block)
    tracks = rp.read_channels(regular_file(path), **dict(options.get("read_options") or {}))
    tracks = _chosen(path, tracks, options.get("channels"))
    tracks = _excluded(tracks, options.get("exclusions"), options.get("exclusions_from"))
    rows = segment_rows(
        tracks,
        segment_length=float(options["segment_length"]),
        class_window=float(options["class_window"]),
        chainage=float(options.get("start_m") or 0.0),
        labels=labels,
    )
    if not rows:  # every file gives rows or an error row, never nothing
        raise ProfileError(f"{path}: no segment to report (no track read from this file)")
    return rows


@one_run_per_road  # a track's IRI and the pair's MRI share its quarter-car run
def segment_rows(
    tracks: Mapping[str, Profile],
    *,
    segment_length: float,
    class_window: float,
    chainage: float = 0.0,
    labels: Mapping[str, Any] | None = None,
) -> list[dict]:
    """The survey's rows of the tracks of one file: a row per track and segment.

    Parameters
    ----------
    tracks : mapping of str to Profile
        The file's tracks by channel name (`roadprofile.read_channels`).
    segment_length : float
        Reporting segment [m]: the segments of `roadprofile.segments.lay`, from each
        profile's start, the same as `roadprofile.iri`'s.
    class_window : float
        Length [m] of the windows the ISO 8608 class is fitted over (`roadprofile.survey`).
    chainage : float, default 0.0
        Added to the distances of ``start_m`` and ``end_m`` [m].
    labels : mapping, optional
        Cells every row gets (``source``, ``section``, ``lane``, ``direction``).

    Returns
    -------
    list of dict
        Keyed by `roadprofile.survey.table.COLUMNS` (without the labels not given): IRI,
        Ride Number, MRI and HRI (when the tracks are LEFT and RIGHT, else absent),
        filled length, the ISO 8608 fit of the segment's class window and ``excluded``:
        the reasons of the exclusions of the track (`roadprofile.exclude`) the segment
        overlaps, as `roadprofile.exclusions.mark` marks the per-segment IRI, or None.
    """
    import roadprofile as rp
    from roadprofile.smoothness.exclusions import excluded, of

    labels = dict(labels or {})
    length = float(segment_length)
    pair = _pair(tracks, length)
    rows = []
    for name, profile in tracks.items():
        iri = rp.iri(profile, segment_length=length)
        index = iri.index
        left = np.asarray(index.left, dtype=float)
        right = np.asarray(index.right, dtype=float)
        columns = {
            "iri_m_per_km": iri.to_numpy(dtype=float),
            "ride_number": _aligned(rp.ride_number(profile, segment_length=length), index),
            **{key: _aligned(series, index) for key, series in pair.items()},
            "filled_m": _filled(profile, left, right),
        }
        # the library's marks of its per-segment IRI (`roadprofile.exclusions.mark`)
        marks = (
            [reason or None for reason in excluded(iri).tolist()]
            if of(profile)
            else [None] * len(iri)
        )
        windows = _class_windows(profile, float(class_window))
        which = _window_of(profile, 0.5 * (left + right), float(class_window)).tolist()
        starts, ends = (left + chainage).tolist(), (right + chainage).tolist()
        values = {key: column.tolist() for key, column in columns.items()}
        for i in range(len(iri)):
            gd_n0, w, road_class = windows[which[i]]
            rows.append(
                {
                    **labels,
                    "track": name,
                    "start_m": starts[i],
                    "end_m": ends[i],
                    **{key: column[i] for key, column in values.items()},
                    "gd_n0_m3": gd_n0,
                    "w": w,
                    "iso8608_class": road_class,
                    "excluded": marks[i],
                    "error": None,
                }
            )
    return rows


def _aligned(series, index) -> np.ndarray:
    """The values of a per-segment `series` on the segments `index`, as float64.

    The per-segment tables of one profile share its segments (`roadprofile.segments.lay`):
    their values are taken as they are, without pandas' reindexing (a tenth of a
    millisecond a column); a series on other segments is reindexed (NaN where missing).
    """
    found = series.index
    if (
        len(found) == len(index)
        and found.closed == index.closed
        and np.array_equal(np.asarray(found.left), np.asarray(index.left))
        and np.array_equal(np.asarray(found.right), np.asarray(index.right))
    ):
        return series.to_numpy(dtype=float)
    return series.reindex(index).to_numpy(dtype=float)


def _excluded(tracks: dict[str, Profile], stretches, where) -> dict[str, Profile]:
    """Every track with `stretches` left out (`roadprofile.exclude`); as they are without.

    A stretch the profile refuses (outside it, overlapping another) is a ProfileError
    naming `where` (the manifest line) and the stretch: the file's error row.
    """
    if not stretches:
        return tracks
    from roadprofile.smoothness.exclusions import exclude, renamed

    found = {}
    for name, profile in tracks.items():
        try:
            found[name] = exclude(profile, stretches)
        except ProfileError as exc:
            raise renamed(exc, "exclusions", where=where) from None
    return found


def _chosen(path: str, tracks: dict[str, Profile], channels) -> dict[str, Profile]:
    if not channels:
        return tracks
    missing = [name for name in channels if name not in tracks]
    if missing:
        raise ProfileError(
            f"{path}: no channel {missing[0]!r}; the channels are {list(tracks)}"
        )
    return {name: tracks[name] for name in channels}


def _pair(tracks: Mapping[str, Profile], length: float) -> dict:
    """MRI and HRI per segment (Series) when the tracks are LEFT and RIGHT, else none."""
    from roadprofile.smoothness.iri import hri_summary, mri_summary

    upper = {name.upper(): profile for name, profile in tracks.items()}
    if len(tracks) != 2 or set(upper) != {"LEFT", "RIGHT"}:
        return {}
    left, right = upper["LEFT"], upper["RIGHT"]
    return {
        "mri_m_per_km": mri_summary(left, right, segment_length=length).segments,
        "hri_m_per_km": hri_summary(left, right, segment_length=length).segments,
    }


def _filled(profile: Profile, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    from roadprofile.gaps import filled_lengths

    return filled_lengths(profile, left, right)


def _window_count(profile: Profile, window: float) -> int:
    # windows of `window` from the start; a rest shorter than half a window joins the last
    return max(1, math.floor(profile.length / window + 0.5))


def _window_of(profile: Profile, middles: np.ndarray, window: float) -> np.ndarray:
    """The class window of each segment: the one that holds the segment's middle."""
    count = _window_count(profile, window)
    index = np.floor((middles - profile.start) / window).astype(int)
    return np.clip(index, 0, count - 1)


def _class_windows(profile: Profile, window: float) -> list[tuple]:
    """(Gd(n0) [m^3], w, class) of each class window; NaN, NaN, None where no fit.

    The windows' spectra are Welch's in numpy at once (`roadprofile.spectrum.welch_at_once`:
    equal to scipy's within 1e-12 relative, a tenth of its time).
    """
    import roadprofile as rp
    from roadprofile.spectrum import welch_at_once

    count = _window_count(profile, window)
    found = []
    for j in range(count):
        start = profile.start + j * window
        end = profile.end if j == count - 1 else start + window
        band = (ISO_BAND[0], min(ISO_BAND[1], 0.5 / profile.dx))
        try:
            # the band up to what the spacing resolves: the same fit, without the warning
            # (which worker threads, whose warning filters are not their own, would print)
            with welch_at_once():
                fit = rp.iso8608.fit(profile.segment(start, end), band=band)
        except ProfileError:
            found.append((math.nan, math.nan, None))
            continue
        found.append((float(fit.gd_n0), float(fit.w), fit.road_class))
    return found


def survey_files(tasks: Sequence[tuple[str, Mapping[str, Any]]]) -> dict[str, Any]:
    """`survey_file` of each ``(path, options)`` of a batch, in order (one task, one trip).

    Returns the batch's rows by column (`unpack` gives them back): a float64 array per
    number column, a list per text column and the row count of each file. Hundreds of
    small dicts cost a few milliseconds per task to pickle (and to size, on a dask
    worker); a few arrays cost tens of microseconds.
    """
    return pack([survey_file(path, options) for path, options in tasks])
