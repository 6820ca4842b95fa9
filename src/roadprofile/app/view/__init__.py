"""The interactive viewer: one self-contained HTML file of profiles, or of a survey network.

`view` (``rp.view``) writes it; ``roadprofile view`` is its command. The page has no server
and loads nothing from the network: the vendored uPlot (``vendor/uplot``, MIT) and the
viewer's script are inlined, the samples packed as base64 float32 with a min/max pyramid
(`roadprofile.app.view.pack`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

from roadprofile.app.smoothness import DEFAULT_BASE_LENGTH_M, DEFAULT_THRESHOLD
from roadprofile.profile import Profile, ProfileError

__all__ = ["view", "view_files"]


def _entries(sources, read_options: Mapping) -> list:
    """[(label, source, {channel: Profile})] of `sources` (paths, Profiles, mappings)."""
    import roadprofile as rp
    from roadprofile.app.analysis import pass_labels

    if isinstance(sources, (str, os.PathLike, Profile, Mapping)):
        sources = [sources]
    found = []
    for k, source in enumerate(sources):
        if isinstance(source, Profile):
            found.append((source.name or f"profile {k + 1}", {"profile": source}))
        elif isinstance(source, Mapping):
            found.append((f"file {k + 1}", dict(source)))
        elif isinstance(source, (str, os.PathLike)):
            found.append((str(source), rp.read_channels(source, **read_options)))
        else:
            raise ProfileError(
                f"sources: expected paths, Profiles or mappings of Profiles, got "
                f"{type(source).__name__}",
                parameter="sources",
            )
    if not found:
        raise ProfileError("sources: expected at least one profile", parameter="sources")
    paths = [label for label, _ in found]
    labels = pass_labels(paths) if len(found) > 1 else paths
    return [(label, source, tracks) for label, (source, tracks) in zip(labels, found, strict=True)]


def _write(html: str, path) -> Path:
    from roadprofile.io.atomic import write_page

    return write_page(path, [html], what="view")


def view_files(
    files: Sequence,
    path=None,
    *,
    title: str | None = None,
    units: str = "si",
    segment_length: float | None = None,
    base_length: float = DEFAULT_BASE_LENGTH_M,
    threshold=DEFAULT_THRESHOLD,
    pairs=None,
):
    """The viewer of `files` (``[(label, source, {channel: Profile})]``, as the command
    line reads them), written to `path` (returned) or returned as text when `path` is None."""
    from roadprofile.app.view.content import profile_content
    from roadprofile.app.view.page import render
    from roadprofile.unitsystem import SEGMENT_LENGTH_M

    if segment_length is None:
        segment_length = SEGMENT_LENGTH_M[units]
    sources = [source for _, source, _ in files]
    data = profile_content(
        files,
        title=title or "Road profile: " + ", ".join(label for label, _, _ in files),
        units=units,
        segment_length=segment_length,
        base_length=base_length,
        threshold=threshold,
        pairs=pairs,
    )
    html = render(data, subtitle="Source: " + ", ".join(map(str, sources)))
    return html if path is None else _write(html, path)


def view(
    sources,
    path=None,
    *,
    title: str | None = None,
    units: str = "si",
    segment_length: float | None = None,
    base_length: float = DEFAULT_BASE_LENGTH_M,
    threshold=DEFAULT_THRESHOLD,
    **read_options,
):
    """A self-contained interactive HTML viewer of road profiles, or of a survey table.

    The page shows the elevation of every track (passes overlaid), the IRI per segment in
    the FHWA condition bands, the continuous IRI with its threshold, and shaded stretches
    (localized roughness, must-grind bumps, filled gaps, exclusions), on one linked distance
    axis; zoom with the wheel or a box, pan with shift+drag or the arrow keys; the range and
    toggles are kept in the URL fragment. A survey table (``roadprofile survey`` output,
    ``.parquet`` or ``.csv``) gives a network overview instead.

    Parameters
    ----------
    sources : path, Profile, mapping of str to Profile, or a sequence of them
        Profile files (every channel of each, `roadprofile.read_channels`), profiles, or
        the tracks of a file by channel name; or the path of one survey table.
    path : str or Path, optional
        The HTML file to write, atomically. Without it the page is returned as text.
    title : str, optional
        The page's heading (shown as text, whatever it holds).
    units : {"si", "us"}, default "si"
        Axes and readout in m, mm, m/km, or ft, in, in/mi.
    segment_length : float, optional
        IRI segment [m]; default 100 m (si) or 0.1 mile (us).
    base_length : float, default 7.62
        Base length of the continuous IRI [m] (25 ft, FHWA's localized roughness).
    threshold : str or (float, str), default "160 in/mi"
        Threshold of the continuous IRI for localized roughness, with its unit.
    **read_options
        Passed to `roadprofile.read_channels` for paths (``units=``, ``gaps=``, ...).

    Returns
    -------
    Path or str
        `path`, or the page's HTML when `path` is None.

    Raises
    ------
    ProfileError
        A file that cannot be read, as `roadprofile.read` raises it.

    References
    ----------
    ASTM E1926 (IRI); FHWA 23 CFR 490.313 (condition bands); ASTM E2955 (profilograph
    bumps); Sayers (1990), the continuous IRI.
    """
    from roadprofile.app.view.network import is_survey_table, network_content
    from roadprofile.app.view.page import render
    from roadprofile.unitsystem import UNIT_SYSTEMS

    if units not in UNIT_SYSTEMS:
        raise ProfileError(
            f"units: expected one of {', '.join(UNIT_SYSTEMS)}, got {units!r}", parameter="units"
        )
    if isinstance(sources, (str, os.PathLike)) and is_survey_table(sources):
        data = network_content(sources, title=title, units=units)
        html = render(data, subtitle=f"Survey table: {sources}")
        return html if path is None else _write(html, path)
    return view_files(
        _entries(sources, read_options),
        path,
        title=title,
        units=units,
        segment_length=segment_length,
        base_length=base_length,
        threshold=threshold,
    )
