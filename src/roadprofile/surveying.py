"""Network surveys: IRI, MRI, HRI, Ride Number, filled length and ISO 8608 class per segment
of many files, on all cores (`concurrent.futures`) or on a dask.distributed cluster.

`survey` returns one table (a row per file, track and segment, and an error row per file that
failed); `survey_file` is its unit of work: it takes a path, reads the file itself and returns
the rows, so that only rows travel between processes or hosts.
"""

from __future__ import annotations

import glob
import hashlib
import io
import json
import math
import os
import threading
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np

from roadprofile.checks import positive
from roadprofile.io.atomic import atomic_write_bytes
from roadprofile.profile import Profile, ProfileError

__all__ = [
    "COLUMNS",
    "DASK_WORKER_CONFIG",
    "MANIFEST_COLUMNS",
    "connect",
    "read_table",
    "survey",
    "survey_file",
    "write_table",
]

#: The columns of the table, in order.
COLUMNS = (
    "source",
    "section",
    "lane",
    "direction",
    "track",
    "start_m",
    "end_m",
    "iri_m_per_km",
    "ride_number",
    "mri_m_per_km",
    "hri_m_per_km",
    "filled_m",
    "gd_n0_m3",
    "w",
    "iso8608_class",
    "error",
)
#: Columns of text (None where there is no value); the others are float64 (NaN).
TEXT_COLUMNS = ("source", "section", "lane", "direction", "track", "iso8608_class", "error")
#: Columns a manifest CSV may have; ``path`` is required.
MANIFEST_COLUMNS = ("path", "section", "lane", "direction", "start_m", "channel", "channels")
_LABELS = ("section", "lane", "direction")
_GLOB = set("*?[")
SCHEDULER_TIMEOUT_S = 5.0


# -- the unit of work ----------------------------------------------------------------------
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
        for all), ``section``, ``lane``, ``direction``.

    Returns
    -------
    list of dict
        Keyed by `COLUMNS`. A file that cannot be read or surveyed gives one row with
        ``source``, the labels and ``error`` (the `ProfileError` message), the rest NaN.
    """
    labels = {
        "source": str(options.get("source", path)),
        **{name: options.get(name) for name in _LABELS},
    }
    try:
        if threading.current_thread() is not threading.main_thread():
            return _rows(path, options, labels)  # the filters are global: not from a thread
        with warnings.catch_warnings():
            # the fits at a coarse dx warn that the ISO band is cut: a table has no room
            warnings.simplefilter("ignore")
            return _rows(path, options, labels)
    except ProfileError as exc:
        message = str(exc)  # a file of one unnamed channel: the channel says nothing
        message = message[len("channel '': ") :] if message.startswith("channel '': ") else message
        return [{**labels, "error": message}]
    except Exception as exc:  # a bad file must never stop a survey of thousands
        return [{**labels, "error": f"{path}: cannot survey: {type(exc).__name__}: {exc}"}]


def _rows(path: str, options: Mapping[str, Any], labels: dict) -> list[dict]:
    import roadprofile as rp

    tracks = rp.read_channels(path, **dict(options.get("read_options") or {}))
    tracks = _chosen(path, tracks, options.get("channels"))
    length = float(options["segment_length"])
    chainage = float(options.get("start_m") or 0.0)
    pair = _pair_series(tracks, length)
    rows = []
    for name, profile in tracks.items():
        iri = rp.iri(profile, segment_length=length)
        rn = rp.ride_number(profile, segment_length=length).reindex(iri.index)
        left = np.asarray(iri.index.left, dtype=float)
        right = np.asarray(iri.index.right, dtype=float)
        filled = _filled(profile, left, right)
        windows = _class_windows(profile, float(options["class_window"]))
        which = _window_of(profile, 0.5 * (left + right), float(options["class_window"]))
        extra = {key: series.reindex(iri.index).to_numpy() for key, series in pair.items()}
        for i in range(len(iri)):
            gd_n0, w, road_class = windows[which[i]]
            rows.append(
                {
                    **labels,
                    "track": name,
                    "start_m": left[i] + chainage,
                    "end_m": right[i] + chainage,
                    "iri_m_per_km": float(iri.iloc[i]),
                    "ride_number": float(rn.iloc[i]),
                    **{key: float(values[i]) for key, values in extra.items()},
                    "filled_m": float(filled[i]),
                    "gd_n0_m3": gd_n0,
                    "w": w,
                    "iso8608_class": road_class,
                    "error": None,
                }
            )
    return rows


def _chosen(path: str, tracks: dict[str, Profile], channels) -> dict[str, Profile]:
    if not channels:
        return tracks
    missing = [name for name in channels if name not in tracks]
    if missing:
        raise ProfileError(
            f"{path}: no channel {missing[0]!r}; the channels are {list(tracks)}"
        )
    return {name: tracks[name] for name in channels}


def _pair_series(tracks: dict[str, Profile], length: float) -> dict:
    """MRI and HRI per segment when the tracks are LEFT and RIGHT, else nothing."""
    import roadprofile as rp

    upper = {name.upper(): profile for name, profile in tracks.items()}
    if len(tracks) != 2 or set(upper) != {"LEFT", "RIGHT"}:
        return {}
    left, right = upper["LEFT"], upper["RIGHT"]
    return {
        "mri_m_per_km": rp.mri(left, right, segment_length=length),
        "hri_m_per_km": rp.hri(left, right, segment_length=length),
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
    """(Gd(n0) [m^3], w, class) of each class window; NaN, NaN, None where no fit."""
    import roadprofile as rp

    count = _window_count(profile, window)
    found = []
    for j in range(count):
        start = profile.start + j * window
        end = profile.end if j == count - 1 else start + window
        band = (ISO_BAND[0], min(ISO_BAND[1], 0.5 / profile.dx))
        try:
            # the band up to what the spacing resolves: the same fit, without the warning
            # (which worker threads, whose warning filters are not their own, would print)
            fit = rp.iso8608.fit(profile.segment(start, end), band=band)
        except ProfileError:
            found.append((math.nan, math.nan, None))
            continue
        found.append((float(fit.gd_n0), float(fit.w), fit.road_class))
    return found


# -- the survey ----------------------------------------------------------------------------
def survey(
    sources,
    *,
    segment_length: float = 100.0,
    class_window: float = 1000.0,
    executor=None,
    workers: int | None = None,
    read_options: Mapping[str, Any] | None = None,
    progress: Callable[[Iterable], Iterable] | None = None,
    parts: str | os.PathLike | None = None,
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
        ``;``); relative paths are relative to the manifest's folder.
    segment_length : float, default 100.0
        Reporting segment [m], laid from each profile's start (as `roadprofile.iri`).
    class_window : float, default 1000.0
        Length [m] of the windows the ISO 8608 class is fitted over (see Notes).
    executor : concurrent.futures.Executor or distributed.Client, optional
        Where the files are surveyed. Default: a process pool of `workers` processes.
    workers : int, optional
        Processes of the default pool (default ``os.cpu_count()``); 1 runs in this
        process, without a pool.
    read_options : mapping, optional
        Keywords of `roadprofile.read_channels` (``units``, ``gaps``, ``max_gap``, ...).
    progress : callable, optional
        ``progress(iterable)`` wraps the files as they complete (e.g. a tqdm bar); the
        iterable has a length.
    parts : str or path-like, optional
        A directory: each file's rows are written there atomically as it completes
        (Parquet with pyarrow, else CSV), and files whose part is already there are not
        surveyed again (resume after an interruption). Error rows get no part: a file
        that failed is tried again.

    Returns
    -------
    pandas.DataFrame
        `COLUMNS`, a row per file, track and segment, files in the order of `sources`,
        whatever the order they completed in. ``track`` is the channel name.
        ``mri_m_per_km`` and ``hri_m_per_km`` are set, on the rows of both tracks, for a
        file whose two tracks are named LEFT and RIGHT (NaN otherwise). ``filled_m`` is
        the length of the segment resting on filled dropouts (`roadprofile.gaps`). A
        file that failed has one row with ``source``, its labels and ``error``.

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
    jobs = _jobs(sources)
    common = {
        "segment_length": positive(segment_length, "segment_length", "length in metres"),
        "class_window": positive(class_window, "class_window", "length in metres"),
        "read_options": dict(read_options or {}),
    }
    workers = _workers(workers)
    tasks = [(job.pop("path"), {**common, **job}) for job in jobs]
    folder = Path(parts) if parts is not None else None
    results: list[list[dict] | None] = [None] * len(tasks)
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        for i, (path, options) in enumerate(tasks):
            results[i] = _read_part(_part_path(folder, path, options))
    todo = [i for i, found in enumerate(results) if found is None]
    completed = _Completed(todo, tasks, executor, workers)
    for i, rows in progress(completed) if progress is not None else completed:
        results[i] = rows
        if folder is not None and not any(row.get("error") for row in rows):
            _write_part(_part_path(folder, *tasks[i]), rows)
    return _frame([row for rows in results for row in rows or ()])


#: Most files in one task sent to a worker, and the fewest tasks a survey is cut into.
BATCH_FILES = 8
BATCHES_PER_SURVEY = 32


def survey_files(tasks: Sequence[tuple[str, Mapping[str, Any]]]) -> dict[str, Any]:
    """`survey_file` of each ``(path, options)`` of a batch, in order (one task, one trip).

    Returns the batch's rows by column (`unpack` gives them back): a float64 array per
    number column, a list per text column and the row count of each file. Hundreds of
    small dicts cost a few milliseconds per task to pickle (and to size, on a dask
    worker); a few arrays cost tens of microseconds.
    """
    return _pack([survey_file(path, options) for path, options in tasks])


def _pack(results: list[list[dict]]) -> dict[str, Any]:
    rows = [row for rows in results for row in rows]
    packed: dict[str, Any] = {"rows_per_file": [len(rows) for rows in results]}
    for column in COLUMNS:
        values = [row.get(column) for row in rows]
        if column in TEXT_COLUMNS:
            packed[column] = [None if _missing(v) else str(v) for v in values]
        else:
            packed[column] = np.array(
                [math.nan if _missing(v) else float(v) for v in values], dtype=np.float64
            )
    return packed


def unpack(packed: Mapping[str, Any]) -> list[list[dict]]:
    """The rows of each file of a batch `survey_files` packed (keyed by `COLUMNS`)."""
    columns = {
        c: packed[c] if c in TEXT_COLUMNS else np.asarray(packed[c]).tolist() for c in COLUMNS
    }
    rows = [
        dict(zip(COLUMNS, values, strict=True))
        for values in zip(*columns.values(), strict=True)
    ]
    found, start = [], 0
    for count in packed["rows_per_file"]:
        found.append(rows[start : start + count])
        start += count
    return found


class _Completed:
    """(index, rows) of the tasks `todo`, as they complete; its length is their number."""

    def __init__(self, todo, tasks, executor, workers):
        self.todo, self.tasks, self.executor, self.workers = todo, tasks, executor, workers

    def __len__(self) -> int:
        return len(self.todo)

    def __iter__(self) -> Iterator[tuple[int, list[dict]]]:
        if not self.todo:
            return
        executor, owned = self.executor, None
        if executor is None and self.workers == 1:
            for i in self.todo:
                yield i, survey_file(*self.tasks[i])
            return
        if executor is None:
            count = min(self.workers or os.cpu_count() or 1, len(self.todo))
            executor = owned = ProcessPoolExecutor(max_workers=count)
        elif hasattr(executor, "get_executor"):  # a distributed.Client
            executor = executor.get_executor()
        if not isinstance(executor, Executor) and not hasattr(executor, "submit"):
            raise ProfileError(
                f"executor: expected a concurrent.futures.Executor or a distributed.Client, "
                f"got {type(executor).__name__}"
            )
        # a few files per task: one round trip to a worker for several files keeps the
        # scheduling and transfer cost (a dask cluster's above all) small beside the work
        size = max(1, min(BATCH_FILES, len(self.todo) // BATCHES_PER_SURVEY))
        batches = [self.todo[k : k + size] for k in range(0, len(self.todo), size)]
        futures = {}
        done = False
        try:
            futures = {
                executor.submit(survey_files, [self.tasks[i] for i in batch]): batch
                for batch in batches
            }
            for future in as_completed(futures):
                yield from zip(futures[future], unpack(future.result()), strict=True)
            done = True
        finally:
            for future in futures:
                future.cancel()
            if owned is not None:
                owned.shutdown(wait=done, cancel_futures=True)


def _workers(workers) -> int | None:
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ProfileError(
            f"workers: expected a whole number of processes of at least 1, got {workers!r}"
        )
    return int(workers)


# -- sources -------------------------------------------------------------------------------
def _known_suffixes() -> set[str]:
    from roadprofile.io import FORMATS

    return {suffix for fmt in FORMATS.values() for suffix in fmt.suffixes}


def _jobs(sources) -> list[dict]:
    """{"path", "source", labels, "start_m", "channels"} of every file, in order."""
    items = [sources] if isinstance(sources, (str, os.PathLike)) else list(sources)
    if not items:
        raise ProfileError("sources: no files given")
    jobs = []
    for item in items:
        jobs += _expand(item)
    return jobs


def _job(path, source=None, **fields) -> dict:
    return {
        "path": str(path),
        "source": str(path if source is None else source),
        **{name: fields.get(name) for name in _LABELS},
        "start_m": fields.get("start_m"),
        "channels": fields.get("channels"),
    }


def _expand(item) -> list[dict]:
    text = os.fspath(item)
    path = Path(text)
    if not path.exists() and _GLOB & set(text):
        found = [Path(p) for p in glob.glob(text, recursive=True) if Path(p).is_file()]
        if not found:
            raise ProfileError(f"{text}: no files match this pattern")
        return [_job(p) for p in sorted(found, key=_path_key)]
    if not path.exists():
        raise ProfileError(f"{text}: no such file or directory")
    if path.is_dir():
        known = _known_suffixes()
        found = [
            p
            for p in path.rglob("*")
            if p.is_file()
            and p.suffix.lower() in known
            and not any(part.startswith(".") for part in p.relative_to(path).parts)
        ]
        if not found:
            raise ProfileError(
                f"{text}: no profile files in this directory or below (suffixes "
                f"{', '.join(sorted(known))})"
            )
        return [_job(p) for p in sorted(found, key=_path_key)]
    if _is_manifest(path):
        return _manifest(path)
    return [_job(path, text)]


def _path_key(path: Path) -> list:
    from roadprofile.io.opening import natural_key

    return [natural_key(Path(part)) for part in path.parts]


def _header(path: Path) -> list[str]:
    try:
        with open(path, encoding="utf-8", errors="replace") as stream:
            for line in stream:
                if line.strip() and not line.lstrip().startswith("#"):
                    return [cell.strip().strip('"').lower() for cell in line.split(",")]
    except OSError:
        pass
    return []


def _is_manifest(path: Path) -> bool:
    """A CSV naming manifest columns (or named ``*manifest*``) lists files to survey."""
    if path.suffix.lower() != ".csv":
        return False
    return "manifest" in path.stem.lower() or bool(set(_header(path)) & set(MANIFEST_COLUMNS))


def _manifest(path: Path) -> list[dict]:
    import pandas as pd

    try:
        table = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except (OSError, ValueError) as exc:
        raise ProfileError(f"{path}: cannot read the manifest: {exc}") from exc
    table.columns = [str(c).strip().lower() for c in table.columns]
    if "path" not in table.columns:
        raise ProfileError(
            f"{path}: a manifest needs a 'path' column (the profile files); its columns are "
            f"{list(table.columns)}"
        )
    unknown = [c for c in table.columns if c not in MANIFEST_COLUMNS]
    if unknown:
        raise ProfileError(
            f"{path}: unknown manifest column {unknown[0]!r}; the columns are "
            f"{', '.join(MANIFEST_COLUMNS)}"
        )
    jobs = []
    for line, row in enumerate(table.to_dict("records"), start=2):
        jobs.append(_manifest_job(path, line, row))
    if not jobs:
        raise ProfileError(f"{path}: the manifest lists no files")
    return jobs


def _manifest_job(manifest: Path, line: int, row: dict) -> dict:
    where = f"{manifest}: line {line}"
    name = row["path"].strip()
    if not name:
        raise ProfileError(f"{where}: empty path")
    file = Path(name) if Path(name).is_absolute() else manifest.parent / name
    if not file.is_file():
        raise ProfileError(f"{where}: {name}: no such file ({file})")
    start = row.get("start_m", "").strip()
    try:
        start_m = float(start) if start else None
    except ValueError:
        raise ProfileError(
            f"{where}: start_m: expected a chainage in metres, got {start!r}"
        ) from None
    chosen = " ; ".join(row.get(k, "") for k in ("channel", "channels") if row.get(k))
    channels = tuple(c.strip() for c in chosen.split(";") if c.strip()) or None
    labels = {k: (row.get(k, "").strip() or None) for k in _LABELS}
    return _job(file, name, start_m=start_m, channels=channels, **labels)


# -- the table and its parts ---------------------------------------------------------------
def _frame(rows: list[dict]):
    """The table of `rows`, with the same columns and dtypes however it was made."""
    import pandas as pd

    data = {}
    for column in COLUMNS:
        values = [row.get(column) for row in rows]
        if column in TEXT_COLUMNS:
            data[column] = pd.Series(
                [None if _missing(v) else str(v) for v in values], dtype=object
            )
        else:
            data[column] = pd.Series(
                [math.nan if _missing(v) else float(v) for v in values], dtype="float64"
            )
    return pd.DataFrame(data, columns=list(COLUMNS))


def _missing(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def _part_path(folder: Path, path: str, options: Mapping[str, Any]) -> Path:
    # a part is of one file surveyed with these options: other options, another part
    key = json.dumps([os.path.abspath(path), options], sort_keys=True, default=str)
    digest = hashlib.sha256(key.encode("utf-8", "surrogateescape")).hexdigest()[:24]
    return folder / f"{digest}.{'parquet' if _has_pyarrow() else 'csv'}"


def _has_pyarrow() -> bool:
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return False
    return True


def _write_part(path: Path, rows: list[dict]) -> None:
    write_table(_frame(rows), path)


def _read_part(path: Path) -> list[dict] | None:
    import pandas as pd

    if not path.exists():
        return None
    if path.suffix == ".parquet":
        table = pd.read_parquet(path)
    else:
        table = pd.read_csv(
            path,
            dtype={c: str for c in TEXT_COLUMNS},
            keep_default_na=False,
            na_values={c: [""] for c in COLUMNS},
            float_precision="round_trip",
        )
    return _frame(table.to_dict("records")).to_dict("records")


def read_table(path: str | os.PathLike):
    """A table `write_table` wrote (Parquet or CSV), with the columns and dtypes of `survey`."""
    path = Path(path)
    if not path.exists():
        raise ProfileError(f"{path}: no such file")
    return _frame(_read_part(path))


def write_table(table, path: str | os.PathLike) -> Path:
    """Write a survey table atomically: Parquet (pyarrow) for ``.parquet``, else CSV.

    The file appears complete or not at all: the bytes go to a hidden temporary file
    beside it, flushed to disk, then renamed onto `path`.
    """
    path = Path(path)
    buffer = io.BytesIO()
    if path.suffix.lower() in (".parquet", ".pq"):
        if not _has_pyarrow():
            raise ProfileError(
                f"{path}: writing Parquet needs pyarrow (pip install 'roadprofile-lab[parquet]'); "
                "or write a .csv"
            )
        table.to_parquet(buffer, index=False, engine="pyarrow")
    else:
        buffer.write(table.to_csv(index=False).encode("utf-8", "surrogateescape"))
    atomic_write_bytes(path, buffer.getvalue())
    return path


#: The ISO 8608 fit's band [cycles/m] (`roadprofile.iso8608.fit`'s default).
ISO_BAND = (0.011, 2.83)


# -- a dask cluster ------------------------------------------------------------------------
#: dask settings for the workers of a survey cluster (``dask.config.set(DASK_WORKER_CONFIG)``
#: before the cluster starts, or the same keys in the workers' YAML or ``DASK_*``
#: environment). Each is a documented dask setting; on a 2-core machine they cut the extra
#: CPU a dask worker spends beside the files (benchmarks/bench_survey.py):
#:
#: - the statistical profiler samples the busy thread's stack every 10 ms (it feeds the
#:   dashboard's profile page only);
#: - the event loop's watchdog wakes every 20 ms (it only warns of a blocked loop);
#: - ``MALLOC_TRIM_THRESHOLD_=65536`` (dask's default for the worker processes) gives every
#:   freed block above 64 kB back to the OS, so the next file's arrays fault their pages in
#:   again (4 times the page faults of a plain process); a survey's workers hold a few files
#:   at a time and need no trimming.
DASK_WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "500ms",
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
}


def connect(address: str, *, timeout: float = SCHEDULER_TIMEOUT_S):
    """A `distributed.Client` of the dask scheduler at `address` (``tcp://host:8786``).

    Raises
    ------
    ProfileError
        If dask.distributed is not installed, or the scheduler cannot be reached within
        `timeout` [s].
    """
    try:
        from distributed import Client
    except ImportError as exc:
        raise ProfileError(
            f"scheduler: a dask cluster needs dask.distributed (pip install "
            f"'roadprofile-lab[dask]'): {exc}"
        ) from exc
    try:
        return Client(address, timeout=f"{timeout:g}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise ProfileError(
            f"scheduler: cannot reach the dask scheduler at {address} within {timeout:g} s "
            f"({type(exc).__name__}: {exc}); is `dask scheduler` running there?"
        ) from exc

