"""Opening what `roadprofile.read` is given: a regular file, a pipe or a binary stream as a
`Source` (anything else refused before it is read), and the files of a directory of passes.
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path
from typing import Any

from roadprofile.io.registry import FORMATS, names
from roadprofile.io.source import Source
from roadprofile.profile import ProfileError

__all__ = ["open_source", "is_stream", "pass_files", "natural_key"]

_STREAM = "<stream>"


def open_source(path: Any) -> tuple[Source, str]:
    """(the content to read, the profile name) of a file name or a binary stream."""
    if is_stream(path):
        data, label = _read_stream(path)
        name = label.name.strip("<>") if label.name.startswith("<") else label.stem
        return Source(label, data=data), name
    label = Path(path)
    return _open(label), label.stem

# what a file that is not a regular file is, by its stat mode
_NOT_REGULAR = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISSOCK, "a socket"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
)


def _open(path: Path) -> Source:
    """The file at `path` to read: a regular file opened, a pipe's content read whole."""
    try:
        mode = os.stat(path).st_mode
        if stat.S_ISFIFO(mode):  # a pipe (`<(zcat run.csv.gz)`, /dev/stdin) or named FIFO
            data = _not_empty(path, _read_pipe(path), " (a pipe without a writer?)")
            return Source(path, data=data)
        # a terminal or a device may never end
        if not stat.S_ISREG(mode):
            kind = next((what for test, what in _NOT_REGULAR if test(mode)), "not a regular file")
            raise ProfileError(f"{path}: {kind}; expected a profile file or a pipe")
        source = Source(path, file=path)
    except FileNotFoundError as exc:
        raise ProfileError(f"{path}: no such file") from exc
    except IsADirectoryError as exc:
        raise ProfileError(f"{path}: a directory; expected a profile file") from exc
    except OSError as exc:
        raise ProfileError(f"{path}: cannot read: {exc.strerror or exc}") from exc
    try:
        if _blank(source):
            raise ProfileError(f"{path}: empty file; expected a road profile ({names()})")
    except BaseException:
        source.close()
        raise
    return source


def _blank(source: Source) -> bool:
    """Whether the content is empty or all white space (read only if it may be: a file
    that starts or ends otherwise is not)."""
    if not source.size:
        return True
    if not (source.head(1).isspace() and source.pread(1, source.size - 1).isspace()):
        return False
    return not any(block.strip() for block in source.blocks())


def _not_empty(path: Path, data: bytes, why: str = "") -> bytes:
    # only a file that starts and ends with white space can be all white space: no copy
    # of the whole (bytes.strip) for the others
    blank = not data or (data[:1].isspace() and data[-1:].isspace() and not data.strip())
    if blank:
        raise ProfileError(f"{path}: empty file{why}; expected a road profile ({names()})")
    return data


def _read_pipe(path: Path) -> bytes:
    """All a pipe's writer sends; at once nothing if it has no writer (it never waits)."""
    # opened without blocking, a FIFO does not wait for a writer; blocking again, a read
    # then waits for data while a writer holds it open and ends at once when none does
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    try:
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as stream:
            return stream.read()
    finally:
        os.close(fd)


def is_stream(source: Any) -> bool:
    return hasattr(source, "read") and not isinstance(source, (str, os.PathLike))


def _read_stream(stream: Any) -> tuple[bytes, Path]:
    """The content of a binary stream and its label: its ``name`` if a str, else <stream>."""
    name = getattr(stream, "name", None)
    label = Path(name if isinstance(name, str) and name else _STREAM)
    try:
        data = stream.read()
    except OSError as exc:
        raise ProfileError(f"{label}: cannot read: {exc.strerror or exc}") from exc
    if not isinstance(data, bytes | bytearray | memoryview):
        raise ProfileError(
            f"{label}: a text stream; expected a binary stream (e.g. sys.stdin.buffer)"
        )
    return _not_empty(label, bytes(data)), label


def pass_files(source: Any) -> list[Path]:
    if isinstance(source, (str, os.PathLike)):
        root = Path(source)
        if root.is_dir():
            known = {s for f in FORMATS.values() for s in f.suffixes}
            files = [
                p
                for p in root.iterdir()
                if p.is_file() and not p.name.startswith(".") and p.suffix.lower() in known
            ]
            if not files:
                raise ProfileError(
                    f"{root}: no profile files (suffixes {', '.join(sorted(known))})"
                )
            return sorted(files, key=natural_key)
        return [root]
    files = [Path(p) for p in source]
    if not files:
        raise ProfileError("paths_or_directory: no files given", parameter="paths_or_directory")
    return files


def natural_key(path: Path) -> list[Any]:
    """Sort key putting ``pass_2`` before ``pass_10``."""
    parts = re.split(r"(\d+)", path.name)
    return [int(part) if part.isdigit() else part.lower() for part in parts]
