"""The survey's sources: directories, globs, files and manifest CSVs, expanded into the
files to survey with their labels, chainage and channels, in order.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

from roadprofile.io.messages import clip
from roadprofile.profile import ProfileError
from roadprofile.survey.table import LABELS

__all__ = ["MANIFEST_COLUMNS", "jobs"]

#: Columns a manifest CSV may have; ``path`` is required.
MANIFEST_COLUMNS = (
    "path",
    "section",
    "lane",
    "direction",
    "start_m",
    "channel",
    "channels",
    "exclusions",
    "exclusions_file",
)


def jobs(sources, *, allow_outside: bool = False, units: str = "si") -> list[dict]:
    """{"path", "source", labels, "start_m", "channels", "exclusions"} of every file, in
    order.

    `sources` as `roadprofile.survey` takes them (a directory, a glob, a file, a manifest
    CSV or a list of these); a `ProfileError` for one that names no file. A manifest line
    that is not to be read has an ``"error"`` too (its error row): a path outside the
    manifest's folder (unless `allow_outside`), a line repeating an earlier one, a missing
    file, a bad ``start_m``, ``exclusions`` or ``exclusions_file``. A file a later source
    names again is surveyed once (`_once`).

    ``"exclusions"`` are the (start [m], end [m], reason) of a manifest line's
    ``exclusions`` and ``exclusions_file`` (`_exclusions`; a bare number in the unit
    system `units`), in the file's own distances, or None; ``"exclusions_from"`` names the
    line, for the error row of a stretch the file's profile refuses.
    """
    items = [sources] if isinstance(sources, (str, os.PathLike)) else list(sources)
    if not items:
        raise ProfileError("sources: no files given", parameter="sources")
    found = []
    for item in items:
        found += _expand(item, allow_outside, units)
    return _once(found)


def _once(found: list[dict]) -> list[dict]:
    """`found` without the files a later source names again (``survey a.erd ./a.erd``, a
    folder and a file in it) with the same channels and labels: each is surveyed once, on
    its first source, with one warning naming the others (the table has one source for
    it, which a second row, surveyed or failed, would make ambiguous)."""
    first: dict[tuple, str] = {}
    kept, again = [], []
    for job in found:
        key = None if "error" in job else _key(job)
        if key is not None and key in first:
            name = job["source"]
            again.append(name if name == first[key] else f"{name} (as {first[key]})")
            continue
        if key is not None:
            first[key] = job["source"]
        kept.append(job)
    if again:
        warnings.warn(
            f"sources: {len(again)} name a file named before, with the same channels and "
            f"labels, surveyed once: {', '.join(clip(name, 200) for name in again[:5])}"
            + (f" and {len(again) - 5} more" if len(again) > 5 else ""),
            UserWarning,
            stacklevel=4,  # the caller of rp.survey
        )
    return kept


def _key(job: dict) -> tuple:
    return (_identity(job["path"]), job["channels"], *(job[k] for k in LABELS))


def _job(path, source=None, **fields) -> dict:
    return {
        "path": str(path),
        "source": str(path if source is None else source),
        **{name: fields.get(name) for name in LABELS},
        "start_m": fields.get("start_m"),
        "channels": fields.get("channels"),
        "exclusions": fields.get("exclusions"),
        "exclusions_from": fields.get("exclusions_from"),
    }


def _expand(item, allow_outside: bool, units: str) -> list[dict]:
    from roadprofile.io.opening import GLOB_CHARACTERS, scan

    text = os.fspath(item)
    path = Path(text)
    if not os.path.lexists(text) and not GLOB_CHARACTERS & set(text):
        raise ProfileError(f"{text}: no such file or directory")
    if path.is_dir() or not os.path.lexists(text):  # a directory's or a glob's files, one rule
        # every entry, a FIFO or a dangling link too: its row says what it is (survey_file)
        return [_job(p) for p in scan(text)]
    if not path.is_file():  # a FIFO, a dangling link: an error row, never opened here
        return [_job(path, text)]
    if _is_manifest(path):
        return _manifest(path, allow_outside, units)
    return [_job(path, text)]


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


def _manifest(path: Path, allow_outside: bool, units: str) -> list[dict]:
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
    folder = os.path.realpath(path.parent)
    first: dict[tuple, int] = {}  # the line of each (file, channels, labels) already listed
    for line, row in enumerate(table.to_dict("records"), start=2):
        job = _manifest_job(path, line, row, None if allow_outside else folder, units)
        if "error" not in job:
            key = _key(job)
            if key in first:
                job["error"] = (
                    f"{path}: line {line}: the same file, channels and labels as line "
                    f"{first[key]}; surveyed once, on line {first[key]}"
                )
            first.setdefault(key, line)
        jobs.append(job)
    if not jobs:
        raise ProfileError(f"{path}: the manifest lists no files")
    return jobs


def _identity(path: str) -> tuple:
    """The file itself, whatever names it (links, ``..``): its device and inode (a dangling
    link or a loop of links: its name)."""
    try:
        found = os.stat(path)
    except OSError:
        return (os.path.abspath(path),)
    return (found.st_dev, found.st_ino)


def _outside(file: Path, folder: str) -> bool:
    """Whether `file`, its links followed, lies outside `folder` (a real path)."""
    real = os.path.realpath(file)
    try:
        return os.path.commonpath([folder, real]) != folder
    except ValueError:  # another drive (Windows)
        return True


def _manifest_job(
    manifest: Path, line: int, row: dict, folder: str | None, units: str = "si"
) -> dict:
    """The job of one line; `folder`: the real folder its file must lie in (None: any)."""
    where = f"{manifest}: line {line}"
    name = row["path"].strip()
    if not name:
        return {**_job(where), "error": "empty path"}  # its source names the line
    file = Path(name) if Path(name).is_absolute() else manifest.parent / name
    labels = {k: (row.get(k, "").strip() or None) for k in LABELS}
    if folder is not None and _outside(file, folder):
        # not read, not even looked at: a manifest must not probe the machine's files
        return {
            **_job(file, name, **labels),
            "error": f"{where}: the path lies outside the manifest's folder {folder}; not "
            "read (--allow-outside, allow_outside=True, reads it)",
        }
    if not os.path.lexists(file):
        return {**_job(file, name, **labels), "error": f"{where}: no such file ({file})"}
    # a FIFO or a dangling link listed here is opened by nobody: its row says what it is
    # (`survey_file` reads through `roadprofile.io.opening.regular_file`)
    start = row.get("start_m", "").strip()
    try:
        start_m = float(start) if start else None
    except ValueError:
        return {
            **_job(file, name, **labels),
            "error": f"{where}: start_m: expected a chainage in metres, got {clip(start)!r}",
        }
    chosen = " ; ".join(row.get(k, "") for k in ("channel", "channels") if row.get(k))
    channels = tuple(c.strip() for c in chosen.split(";") if c.strip()) or None
    try:
        stretches = _exclusions(manifest, row, folder, units)
    except ProfileError as exc:
        return {**_job(file, name, **labels), "error": f"{where}: {exc}"}
    return _job(
        file,
        name,
        start_m=start_m,
        channels=channels,
        exclusions=stretches,
        exclusions_from=where if stretches else None,
        **labels,
    )


def _exclusions(manifest: Path, row: dict, folder: str | None, units: str) -> tuple | None:
    """The stretches [m] of a manifest line's ``exclusions`` (``1200-1350:bridge; ...``)
    and ``exclusions_file`` (a sidecar CSV beside the manifest), checked as
    `roadprofile.exclude` checks them without a profile (order, overlap); None for none.

    Both are read by the parser of ``--exclude`` and ``--exclusions``
    (`roadprofile.smoothness.exclusion_text`).
    """
    from roadprofile.smoothness.exclusion_text import parse_list, read_sidecar
    from roadprofile.smoothness.exclusions import checked, renamed

    found = parse_list(row.get("exclusions", ""), units, parameter="exclusions")
    name = row.get("exclusions_file", "").strip()
    if name:
        sidecar = Path(name) if Path(name).is_absolute() else manifest.parent / name
        if folder is not None and _outside(sidecar, folder):
            raise ProfileError(
                f"exclusions_file: {clip(name)!r} lies outside the manifest's folder "
                f"{folder}; not read (--allow-outside, allow_outside=True, reads it)",
                parameter="exclusions_file",
            )
        try:
            rows = read_sidecar(str(sidecar), units, parameter="exclusions_file")
        except (OSError, UnicodeDecodeError) as exc:
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
            raise ProfileError(
                f"exclusions_file: cannot read {sidecar}: {reason}",
                parameter="exclusions_file",
            ) from None
        found += [(start, end, reason) for start, end, reason, _ in rows]
    if not found:
        return None
    try:
        return checked(found)
    except ProfileError as exc:
        raise renamed(exc, "exclusions") from None
