"""Writing a format's text or bytes out: atomically to a file (`atomic_write`,
`atomic_write_bytes`), or straight to an open stream (`stream_write`, `stream_write_bytes`).
A file appears complete or not at all, even if the writer is killed.
"""

from __future__ import annotations

import errno
import io
import os
import re
import secrets
import socket
import zlib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from roadprofile.profile import ProfileError

# our named temporary files: .rp-<pid>-<host>-<random>.<start of the target's name>.tmp
_PREFIX = ".rp-"
_TEMPORARY = re.compile(r"\.rp-(\d+)-([0-9a-f]{8})-[0-9a-f]{8}\..*\.tmp", re.DOTALL)
# of the target's name, in the temporary name: 40 characters stay within NAME_MAX (255 bytes)
_NAME_CHARS = 40
# os.fsdecode keeps undecodable bytes of a file name as lone surrogates
_LONE_SURROGATE = re.compile("[\ud800-\udfff]")
_HOST: list[str] = []


def atomic_write(path: str | os.PathLike, chunks: Iterable[str], *, newline: str = "\n") -> None:
    """Write `chunks` of text to the file `path` atomically, leaving nothing else behind.

    Parameters
    ----------
    path : str or path-like
        The file to create or replace. A symbolic link is written through: the file it
        points to is replaced (or created, for a dangling link) and the link stays.
    chunks : iterable of str
        The text. ``"\\n"`` in it is written as `newline`.
    newline : str
        The line ending of the file.

    Raises
    ------
    ProfileError
        ``"<path>: cannot write: <reason>"`` for a missing folder (`check_folder`: it is
        never created) and any `OSError` (no permission, `path` a directory, disk full, a
        symbolic link loop).
    Exception
        Whatever iterating `chunks` raises, unchanged.

    Notes
    -----
    On Linux the text goes to an unnamed file (``O_TMPFILE``) in the target's directory,
    which is written, given the mode and flushed to disk (``fsync``), and only then
    linked under a temporary name and renamed onto the target; the directory is flushed
    last. The kernel frees an unnamed file when its writer dies, so even ``kill -9``
    leaves nothing; a temporary name exists only between the link and the rename.

    Without ``O_TMPFILE`` (other systems; filesystems that refuse it; no ``/proc``) the
    text goes to a named temporary file beside the target from the start.

    Temporary names are ``.rp-<pid>-<host>-<random>.<name>.tmp``. Before every write,
    such files in the directory whose writer (the process `pid` on this host, a hash of
    its name) is no longer alive are removed, so what a killed writer left is swept by
    the next write there; files of live writers, of other hosts sharing the directory
    and of anyone else are left alone. (On Windows no process is asked whether it is
    alive, and nothing is swept.)

    In both cases readers see the old file or the new one, never part of one. On any
    error the temporary file is removed and an existing target is left as it was; an
    error flushing the directory is reported although the new file is then in place.

    A new file gets the mode an ordinary ``open()`` gives it (``0o666`` less the umask,
    or the directory's default ACL); a replaced file keeps its mode (not its owner,
    group or hard links: the name points to a new file).

    Lone surrogates in the text (the undecodable bytes of a non-UTF-8 file name, after
    ``os.fsdecode``, embedded in a header or history line) are written as U+FFFD, one
    character for one so fixed-width fields keep their width; the file is valid UTF-8.
    """

    def fill(fd: int) -> None:
        with open(fd, "w", encoding="utf-8", newline=newline, closefd=False) as stream:
            for chunk in chunks:
                stream.write(_clean(chunk))

    _atomic(path, fill)


def atomic_write_bytes(
    path: str | os.PathLike,
    data: bytes | Iterable[bytes | memoryview],
    *,
    durable: bool = True,
    sweep: bool = True,
) -> None:
    """Write `data` to the file `path` atomically, as `atomic_write` writes text.

    For formats that are bytes (a Parquet table, a binary OpenCRG file); the same
    guarantees: nothing but the old file or the whole new one, whatever happens to the
    process.

    Parameters
    ----------
    path : str or path-like
        The file to create or replace (a symbolic link is written through).
    data : bytes-like, or iterable of bytes-like
        The content, whole or in chunks written as they come (so a long file need not be
        held in memory twice: once made, once joined).
    durable : bool, default True
        Flush the file and its directory to disk (``fsync``). False: still atomic for
        every reader and whatever happens to the writer, only not flushed, so a power cut
        may lose it (or, on some filesystems, leave it empty): for files a reader checks
        and can make again (a survey's parts), where two flushes per file would cost more
        than the file.
    sweep : bool, default True
        First remove what killed writers left in the folder (`sweep_stale`). False for
        the many files of one folder that its writer swept once (a survey's parts: a
        sweep per file reads the whole folder each time, quadratic in the files).

    Raises
    ------
    ProfileError
        ``"<path>: cannot write: <reason>"`` for any `OSError`.
    Exception
        Whatever iterating `data` raises, unchanged.
    """
    chunks = (data,) if isinstance(data, (bytes, bytearray, memoryview)) else data

    def fill(fd: int) -> None:
        with open(fd, "wb", closefd=False) as stream:
            for chunk in chunks:
                stream.write(chunk)

    _atomic(path, fill, durable=durable, sweep=sweep)


def _atomic(path: str | os.PathLike, fill, *, durable: bool = True, sweep: bool = True) -> None:
    """Create the file `path` atomically; ``fill(fd)`` writes its content."""
    path = Path(path)
    target = path
    linked = None  # the name the new content has in the directory, until it is renamed
    try:
        target = _resolve(path)
        directory = target.parent
        _refuse_missing_folder(path, target)
        mode = _existing_mode(target)
        if sweep:
            sweep_stale(directory)
        fd, linked = _create(directory, target.name)
        try:
            fill(fd)
            if mode is not None:
                _chmod(fd, linked, mode)
            if durable:
                os.fsync(fd)
            if linked is None:
                linked = _link(fd, directory, target.name)
        finally:
            os.close(fd)
        os.replace(linked, target)
        linked = None
        if durable:
            _sync_directory(directory)
    except OSError as exc:
        _remove(linked)
        where = f" (the file {target} the link points to)" if target != path else ""
        raise ProfileError(f"{path}: cannot write: {exc.strerror or exc}{where}") from exc
    except BaseException:
        _remove(linked)
        raise


def check_folder(path: str | os.PathLike) -> Path:
    """`path` as a file `atomic_write` may create: the folder it goes into exists.

    The one rule of every output (``-o``, ``--report``, a survey's table and its parts):
    a missing folder is never created, it is an error naming it, told before any work is
    done by the commands that take long (``survey``). A symbolic link `path` is checked
    at the file it points to, as it is written there.

    Raises
    ------
    ProfileError
        ``"<path>: cannot write: the folder <folder> does not exist"`` (or ``<folder> is
        not a folder``), or for a symbolic link loop.
    """
    path = Path(path)
    try:
        _refuse_missing_folder(path, _resolve(path))
    except OSError as exc:
        raise ProfileError(f"{path}: cannot write: {exc.strerror or exc}") from exc
    return path


def write_page(path: str | os.PathLike, chunks: Iterable[str], *, what: str) -> Path:
    """Write a page (a report, a viewer) to the file `path`, atomically (`atomic_write`),
    after `check_folder`; `what` names it in the error for a folder given as `path`.

    Raises
    ------
    ProfileError
        As `check_folder`, or ``"<path>: a directory; expected a file name for the <what>"``;
        on any error `path` is left as it was.
    """
    path = check_folder(path)  # a missing folder: refused, as for every output
    if path.is_dir():
        raise ProfileError(f"{path}: a directory; expected a file name for the {what}")
    atomic_write(path, chunks)
    return path


def _refuse_missing_folder(path: Path, target: Path) -> None:
    directory = target.parent
    if directory.is_dir():
        return
    what = (
        f"{directory} is not a folder"
        if directory.exists()
        else f"the folder {directory} does not exist (make it first)"
    )
    where = f" (the file {target} the link points to)" if target != path else ""
    raise ProfileError(f"{path}: cannot write: {what}{where}")


def stream_write(stream: Any, chunks: Iterable[str], *, newline: str = "\n") -> None:
    """Write `chunks` of text to an open `stream`, as they come (not atomically).

    A text stream (`io.TextIOBase`, or anything without ``"b"`` in its ``mode``) gets the
    text a file would hold, line endings `newline` included; a binary stream
    (`io.RawIOBase`, `io.BufferedIOBase`, a ``"b"`` mode) gets the file's bytes (UTF-8).
    Lone surrogates are written as U+FFFD, as by `atomic_write`. The stream is flushed,
    not closed. An `OSError` (e.g. a closed pipe) is a `ProfileError` naming the stream.
    """
    binary = _is_binary(stream)
    try:
        for chunk in chunks:
            text = _clean(chunk)
            if newline != "\n":
                text = text.replace("\n", newline)
            stream.write(text.encode("utf-8") if binary else text)
        flush = getattr(stream, "flush", None)
        if callable(flush):
            flush()
    except BrokenPipeError:
        raise  # the reader has gone (`| head`): the caller decides, as for any pipe
    except OSError as exc:
        raise ProfileError(
            f"{stream_name(stream)}: cannot write: {exc.strerror or exc}"
        ) from exc


def stream_write_bytes(stream: Any, chunks: Iterable[bytes | memoryview]) -> None:
    """Write `chunks` of bytes to an open binary `stream`, as they come (not atomically).

    The stream is flushed, not closed. A text stream cannot take them: a `ProfileError`
    naming the stream, raised before anything is written; so is an `OSError`.
    """
    if not _is_binary(stream):
        raise ProfileError(
            f"{stream_name(stream)}: a text stream cannot hold binary data; pass a binary "
            "stream (sys.stdout.buffer, io.BytesIO, a file opened with 'wb')"
        )
    try:
        for chunk in chunks:
            stream.write(chunk)
        flush = getattr(stream, "flush", None)
        if callable(flush):
            flush()
    except BrokenPipeError:
        raise  # as in stream_write: the caller decides
    except OSError as exc:
        raise ProfileError(
            f"{stream_name(stream)}: cannot write: {exc.strerror or exc}"
        ) from exc


def stream_name(stream: Any) -> str:
    """The name of a stream for messages: ``<stdout>``, a file name, else ``<StringIO>``."""
    name = getattr(stream, "name", None)
    if isinstance(name, str) and name:
        return name
    if isinstance(name, int):
        return f"<file descriptor {name}>"
    return f"<{type(stream).__name__}>"


# -- helpers -------------------------------------------------------------------------------
def _clean(chunk: str) -> str:
    # UTF-8 cannot encode lone surrogates; ASCII text (the numbers) is checked at C speed
    return chunk if chunk.isascii() else _LONE_SURROGATE.sub("\ufffd", chunk)


def _is_binary(stream: Any) -> bool:
    if isinstance(stream, (io.RawIOBase, io.BufferedIOBase)):
        return True
    return not isinstance(stream, io.TextIOBase) and "b" in str(getattr(stream, "mode", ""))


def _resolve(path: Path) -> Path:
    """The file to replace: `path`, or the file a symbolic link `path` points to."""
    if not path.is_symlink():
        return path
    target = Path(os.path.realpath(path))
    if target.is_symlink():  # realpath stops at a loop
        raise OSError(errno.ELOOP, os.strerror(errno.ELOOP), str(path))
    return target


def _existing_mode(target: Path) -> int | None:
    """The permission bits of an existing target, which its replacement keeps."""
    try:
        return target.stat().st_mode & 0o7777
    except OSError:
        return None


def _create(directory: Path, name: str) -> tuple[int, str | None]:
    """A file open for writing in `directory`: (fd, None) if unnamed, else (fd, its name)."""
    tmpfile = getattr(os, "O_TMPFILE", None)
    if tmpfile is not None:
        try:
            # 0o666: the kernel applies the umask and default ACL, as for open()
            fd = os.open(directory, tmpfile | os.O_WRONLY, 0o666)
        except OSError:
            pass  # not supported here; the named file below tells a real error
        else:
            if os.path.exists(f"/proc/self/fd/{fd}"):  # os.link needs it
                return fd, None
            os.close(fd)
    temporary = _temporary_name(directory, name)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    return os.open(temporary, flags, 0o666), temporary


def _link(fd: int, directory: Path, name: str) -> str:
    """Give the unnamed file `fd` a temporary name in `directory`; return the name."""
    temporary = _temporary_name(directory, name)
    # os.link follows the /proc magic link (linkat with AT_SYMLINK_FOLLOW) only when
    # given a directory fd; O_PATH needs no read permission on the directory
    dir_fd = os.open(directory, os.O_PATH | os.O_DIRECTORY)
    try:
        os.link(f"/proc/self/fd/{fd}", os.path.basename(temporary), dst_dir_fd=dir_fd)
    finally:
        os.close(dir_fd)
    return temporary


def _temporary_name(directory: Path, name: str) -> str:
    writer = f"{os.getpid()}-{host_id()}-{secrets.token_hex(4)}"
    return os.path.join(directory, f"{_PREFIX}{writer}.{name[:_NAME_CHARS]}.tmp")


def host_id() -> str:
    """8 hex digits naming this host, so only this host's writers are asked if alive."""
    if not _HOST:
        _HOST.append(f"{zlib.crc32(os.fsencode(socket.gethostname())):08x}")
    return _HOST[0]


def sweep_stale(directory: str | os.PathLike) -> None:
    """Remove our temporary files in `directory` whose writer is no longer alive.

    Every atomic write does it first (unless told not to: ``sweep=False``); a writer of
    many files into one folder does it once."""
    host = host_id()
    try:
        with os.scandir(directory) as entries:
            stale = [
                entry.path
                for entry in entries
                if entry.name.startswith(_PREFIX)
                and (found := _TEMPORARY.fullmatch(entry.name))
                and found[2] == host
                and not _alive(int(found[1]))
            ]
    except OSError:
        return  # the write itself will report what is wrong with the directory
    for stale_path in stale:
        _remove(stale_path)


def _alive(pid: int) -> bool:
    if os.name == "nt" or pid <= 0:
        return True  # os.kill on Windows would end the process: never ask there
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (OSError, OverflowError):
        return True  # another user's process, or not a pid: leave its file alone
    return True


def _chmod(fd: int, name: str | None, mode: int) -> None:
    if hasattr(os, "fchmod"):
        os.fchmod(fd, mode)
    else:  # Windows before Python 3.13; there is always a name there
        os.chmod(name, mode)


def _sync_directory(directory: Path) -> None:
    """Flush the rename to disk (POSIX; Windows cannot open a directory)."""
    if os.name == "nt":
        return
    try:
        fd = os.open(directory, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return  # a directory we may write but not read
    try:
        os.fsync(fd)
    except OSError as exc:
        if exc.errno not in (errno.EINVAL, errno.ENOTSUP, errno.EBADF):
            raise  # filesystems that cannot flush a directory say EINVAL
    finally:
        os.close(fd)


def _remove(name: str | None) -> None:
    if name is not None:
        try:
            os.unlink(name)
        except OSError:
            pass
