"""The registry of formats: the `Format` record of every format module, and the format of a
file by name, by content (each format's sniffer, in order) or by suffix.
"""

from __future__ import annotations

from importlib import import_module
from pathlib import Path

from roadprofile.io.formats import Format
from roadprofile.io.source import Source
from roadprofile.profile import ProfileError

__all__ = ["FORMATS", "names", "by_name", "by_suffix", "format_for_reading", "format_for_writing"]

# the format modules, each with a FORMAT record, in the order their sniffers are asked:
# specific formats first, the generic delimited-text sniffer last. A new format is one
# more name here (before "delimited").
_FORMAT_MODULES = ("erd", "crg", "delimited")
# format name -> Format, in sniffing order
FORMATS: dict[str, Format] = {
    fmt.name: fmt
    for fmt in (import_module(f"roadprofile.io.{module}").FORMAT for module in _FORMAT_MODULES)
}
_SNIFF_BYTES = 4096


def names() -> str:
    return ", ".join(FORMATS)


def by_name(format: str) -> Format:
    fmt = FORMATS.get(str(format).lower())
    if fmt is None:
        raise ProfileError(
            f"format: unknown format {format!r}; expected one of {names()}",
            parameter="format",
        )
    return fmt


def by_suffix(path: Path) -> Format | None:
    suffix = path.suffix.lower()
    return next((f for f in FORMATS.values() if suffix in f.suffixes), None)


def format_for_reading(
    path: Path, source: Source, format: str | None, *, suffix: bool = True
) -> Format:
    if format is not None:
        return by_name(format)
    head = source.head(_SNIFF_BYTES)
    sniffed = next((f for f in FORMATS.values() if f.sniffer(head)), None)
    fmt = sniffed or (by_suffix(path) if suffix else None)
    if fmt is None:
        where = "the content or the suffix" if suffix else "the content"
        raise ProfileError(
            f"{path}: cannot tell the format from {where}; pass format= (one of {names()})",
            mentions=("format",),
        )
    return fmt


def format_for_writing(path: Path, format: str | None) -> Format:
    fmt = by_name(format) if format is not None else by_suffix(path)
    if fmt is None:
        raise ProfileError(
            f"{path}: cannot tell the format from the suffix {path.suffix!r}; pass format= "
            f"(one of {names()})",
            mentions=("format",),
        )
    if fmt.writer is None:
        raise ProfileError(
            f"format: {fmt.name} files can be read but not written",
            parameter="format",
        )
    return fmt
