"""Writing profiles: the format from ``format=`` or the suffix, the writer's options checked,
its text or bytes written atomically to a file or as they are made to a stream.
"""

from __future__ import annotations

import inspect
import itertools
import os
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

from roadprofile.io.atomic import (
    atomic_write,
    atomic_write_bytes,
    stream_name,
    stream_write,
    stream_write_bytes,
)
from roadprofile.io.formats import Format
from roadprofile.io.registry import format_for_writing, names
from roadprofile.profile import Profile, ProfileError

__all__ = ["write_profiles"]


def write_profiles(
    profile: Profile | Sequence[Profile], path: Any, format: str | None, options: dict[str, Any]
) -> Path | None:
    """`roadprofile.write`: `profile` to the file or stream `path` in `format`, with the
    writer's `options`."""
    stream = None if isinstance(path, (str, bytes, os.PathLike)) else path
    if stream is not None and not callable(getattr(stream, "write", None)):
        raise ProfileError(
            f"path: expected a file name or an open stream, got {path!r}",
            parameter="path",
        )
    if stream is not None and format is None:
        raise ProfileError(
            f"format: required when writing to a stream ({stream_name(stream)}); pass "
            f"format= (one of {names()})",
            parameter="format",
            mentions=("format",),
        )
    target = stream_name(stream) if stream is not None else Path(os.fsdecode(path))
    profiles = [profile] if isinstance(profile, Profile) else list(profile)
    if not profiles or not all(isinstance(p, Profile) for p in profiles):
        raise ProfileError(
            f"profile: expected a Profile or a sequence of them, got {profile!r}",
            parameter="profile",
        )
    fmt = format_for_writing(Path(target), format)
    implied = fmt.suffix_options.get(Path(target).suffix.lower(), {}) if stream is None else {}
    options = {**implied, **options}
    accepted = _writer_options(fmt)
    unknown = sorted(set(options) - accepted)
    if unknown:
        takes = ", ".join(sorted(accepted)) or "no options"
        raise ProfileError(
            f"{', '.join(unknown)}: not an option of the {fmt.name} writer ({takes}) for {target}",
            parameter=unknown[0] if len(unknown) == 1 else None,
            mentions=accepted,
        )
    binary, chunks = _content(fmt.writer(profiles, **options))
    if stream is not None:
        if binary:
            stream_write_bytes(stream, chunks)
        else:
            stream_write(stream, chunks, newline=fmt.newline)
        return None
    if binary:
        atomic_write_bytes(target, chunks)
    else:
        atomic_write(target, chunks, newline=fmt.newline)
    return target


def _content(chunks: Iterable[str] | Iterable[bytes]) -> tuple[bool, Iterator[Any]]:
    """(True if a writer's chunks are bytes, else text; the chunks, the first included).

    The first chunk is made here, so a writer's checks of its input run before any file
    is made or any byte goes to a stream.
    """
    chunks = iter(chunks)
    first = next(chunks, None)
    if first is None:
        return False, iter(())
    return isinstance(first, (bytes, bytearray, memoryview)), itertools.chain((first,), chunks)


def _writer_options(fmt: Format) -> set[str]:
    """The keyword-only parameters of a format's writer."""
    parameters = inspect.signature(fmt.writer).parameters.values()
    return {p.name for p in parameters if p.kind is inspect.Parameter.KEYWORD_ONLY}
