"""Network surveys: IRI, MRI, HRI, Ride Number, filled length and ISO 8608 class per segment
of many files, on all cores (`concurrent.futures`) or on a dask.distributed cluster.

`survey` returns one table (a row per file, track and segment, and an error row per file that
failed); `roadprofile.survey.work.survey_file` is its unit of work: it takes a path, reads the
file itself and returns the rows, so that only rows travel between processes or hosts.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from roadprofile.checks import positive
from roadprofile.io.atomic import check_folder, sweep_stale
from roadprofile.profile import ProfileError
from roadprofile.survey.executors import Completed, check_workers
from roadprofile.survey.manifests import jobs as expand_sources
from roadprofile.survey.table import (
    LABELS,
    Block,
    frame_blocks,
    part_path,
    read_part,
    with_units,
    write_part,
)
from roadprofile.unitsystem import check_units, default_segment_length

__all__ = ["survey"]


def survey(
    sources,
    *,
    segment_length: float | None = None,
    class_window: float = 1000.0,
    executor=None,
    workers: int | None = None,
    read_options: Mapping[str, Any] | None = None,
    progress: Callable[[Iterable], Iterable] | None = None,
    parts: str | os.PathLike | None = None,
    units: str = "si",
    allow_outside: bool = False,
    exclusions=None,
):
    """IRI, MRI, HRI, Ride Number, filled length and ISO 8608 class per segment of many files.

    Parameters
    ----------
    sources : str, path-like or list of them
        A directory (its profile files by suffix, recursively; hidden files and folders
        skipped), a glob (``"runs/**/*.erd"``), a file, a manifest CSV, or a list of
        these. A manifest is a CSV with a ``path`` column and optionally ``section``,
        ``lane``, ``direction``, ``start_m`` (the chainage [m] added to the file's
        distances), ``channel`` or ``channels`` (the channels to survey, separated by
        ``;``); relative paths are relative to the manifest's folder, and every path,
        links followed, must lie under that folder (see `allow_outside`). A line naming
        the same file (by device and inode), channels and labels as an earlier line is an
        error row naming both lines: the file is surveyed once, on the first. A manifest's
        ``exclusions`` column (``1200-1350:bridge; 1800-1900:rail``, the syntax of
        ``--exclude``) and ``exclusions_file`` column (a sidecar CSV of start, end,
        reason, the form of ``--exclusions``, relative to the manifest's folder) leave
        stretches of that file out (`roadprofile.exclude`), in the file's own distances
        (before ``start_m``); a bare number is in metres, or in feet with `units` "us". A
        stretch that does not parse, ends before it starts or overlaps another is an
        error row naming the line and the stretch, and so is one outside the profile
        (found when the file is read); the other lines are surveyed.
    segment_length : float, optional
        Reporting segment [m]: the segments of `roadprofile.segments.lay`, from each
        profile's start, the same as `roadprofile.iri`'s. Default: the segment of `units`,
        100 m or 0.1 mile (`roadprofile.unitsystem.SEGMENT_LENGTH_M`).
    class_window : float, default 1000.0
        Length [m] of the windows the ISO 8608 class is fitted over (see Notes).
    executor : concurrent.futures.Executor or distributed.Client, optional
        Where the files are surveyed. Default: a process pool of `workers` processes,
        which exit when this process dies, forked warm by a fork server that imported
        the library once (`roadprofile.survey.pool`; as for any 'forkserver' or 'spawn'
        pool, a script that calls `survey` keeps its own work under
        ``if __name__ == "__main__":``, since each worker imports the script). When a
        process pool breaks (a worker killed, or out of memory), the files it had not
        finished are tried once more, each on a new process of its own; a file whose
        worker dies again gets an error row.
    workers : int, optional
        Processes of the default pool (default ``os.cpu_count()``); 1 runs in this
        process, without a pool.
    read_options : mapping, optional
        Keywords of `roadprofile.read_channels` (``units``, ``gaps``, ``max_gap``, ...).
    progress : callable, optional
        ``progress(iterable)`` wraps the files as they complete (e.g. a tqdm bar); the
        iterable has a length.
    parts : str or path-like, optional
        A directory: each file's rows are written there atomically as it completes,
        and files whose part is already there are not
        surveyed again (resume after an interruption). A part is the file's rows as a
        small JSON file (`roadprofile.survey.table.write_part`). Error rows get no part:
        a file that failed is tried again.
    units : {"si", "us"}
        ``"us"``: the SI columns and, after them, the same in US customary units
        (`roadprofile.survey.table.with_units`: ``start_ft``, ``iri_in_per_mi``, ...).
    allow_outside : bool, default False
        Read a manifest's paths that lie outside its folder (``../../x``, ``/data/x``, a
        link out of it). False: such a line is an error row naming it, and the file is
        not read (a manifest from elsewhere cannot make the survey read the machine's
        files, nor quote them in its table). The same holds for ``exclusions_file``.
    exclusions : sequence of (start, end, reason), optional
        Stretches [m] left out of every file surveyed (`roadprofile.exclude`), in each
        file's own distances, with those of its manifest line. Checked at once (a
        ProfileError naming the stretch); a stretch outside a file's profile, or
        overlapping one of its manifest line, is that file's error row.

    Returns
    -------
    pandas.DataFrame
        `COLUMNS`, a row per file, track and segment, files in the order of `sources`,
        whatever the order they completed in. ``track`` is the channel name.
        ``mri_m_per_km`` and ``hri_m_per_km`` are set, on the rows of both tracks, for a
        file whose two tracks are named LEFT and RIGHT (NaN otherwise). ``filled_m`` is
        the length of the segment resting on filled dropouts (`roadprofile.gaps`). A
        file that failed has one row with ``source``, its labels and ``error``.
        ``excluded`` is the reason of the exclusions a segment overlaps (the rule of
        `roadprofile.exclusions.mark`, its reasons joined by "; "), None for the others.

    Raises
    ------
    ProfileError
        If a source does not exist, a directory holds no profile files, a glob matches
        nothing, a manifest has no ``path`` column or names a file that does not exist,
        or `workers` is not a whole number of at least 1.

    Notes
    -----
    The ISO 8608 fit (`roadprofile.iso8608.fit`, w = 2) of a 100 m segment is noise, so
    each track is cut into windows of `class_window` from its start, the rest shorter
    than half a window joining the last window; every segment gets the Gd(n0), w and
    class of the window that holds its middle.
    """
    units = check_units(units)
    if segment_length is None:
        segment_length = default_segment_length(units)
    everywhere = _everywhere(exclusions)
    jobs = expand_sources(sources, allow_outside=allow_outside, units=units)
    for job in jobs:
        if everywhere:
            job["exclusions"] = (*(job.get("exclusions") or ()), *everywhere)
    common = {
        "segment_length": positive(segment_length, "segment_length", "length in metres"),
        "class_window": positive(class_window, "class_window", "length in metres"),
        "read_options": dict(read_options or {}),
    }
    workers = check_workers(workers)
    refused = {i: job.pop("error") for i, job in enumerate(jobs) if "error" in job}
    tasks = [(job.pop("path"), {**common, **job}) for job in jobs]
    folder = Path(parts) if parts is not None else None
    results: list[Block | None] = [None] * len(tasks)  # each file's rows, by column
    for i, error in refused.items():  # manifest lines not to be read: their error rows
        options = tasks[i][1]
        row = {"source": options["source"], **{k: options[k] for k in LABELS}, "error": error}
        results[i] = Block.of([row])
    if folder is not None:
        check_folder(folder)  # the folder it goes into must exist, as for any output
        folder.mkdir(exist_ok=True)
        sweep_stale(folder)  # once: the parts are written without a sweep each
        for i, (path, options) in enumerate(tasks):
            if results[i] is None:
                results[i] = read_part(part_path(folder, path, options))
    todo = [i for i, found in enumerate(results) if found is None]
    completed = Completed(todo, tasks, executor, workers)
    for i, block in progress(completed) if progress is not None else completed:
        results[i] = block
        if folder is not None and not block.failed:
            write_part(part_path(folder, *tasks[i]), block)
    return with_units(frame_blocks([block for block in results if block is not None]), units)


def _everywhere(exclusions) -> tuple:
    """The stretches [m] `survey` leaves out of every file, checked (`exclusions.checked`)."""
    if exclusions is None:
        return ()
    from roadprofile.smoothness.exclusions import checked, renamed

    try:
        return checked(exclusions)
    except ProfileError as exc:
        raise renamed(exc, "exclusions") from None
