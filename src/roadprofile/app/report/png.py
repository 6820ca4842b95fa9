"""PNG encoding of a drawn figure: its RGB pixels, unfiltered, deflated by zlib.

A report's figures are mostly flat colour on white, which deflate compresses well with
no row filter at all: the PNG is about the size Pillow's adaptive filtering gives (from
6 % smaller to 9 % larger on the bundled report's figures, the page 0.3 % smaller) in a
third to a half of the time (9 ms against 28 ms for the PSD; issue 19). The format is
that of ISO/IEC 15948:2004 (PNG, 2nd ed.): the signature, an ``IHDR`` chunk (8-bit
truecolour, no interlace), one ``IDAT`` chunk (each scanline prefixed by its filter type,
0: none, and the whole deflated as one zlib stream) and ``IEND``; each chunk's CRC-32
covers its type and data.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

__all__ = ["PNG_SIGNATURE", "ZLIB_LEVEL", "encode_rgb"]

#: The eight bytes every PNG file starts with (ISO/IEC 15948, 5.2).
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: The zlib compression level of the pixels: 3 is as fast as 1 here, and 5 % smaller.
ZLIB_LEVEL = 3

_TRUECOLOUR = 2  # IHDR colour type: RGB
_FILTER_NONE = 0  # scanline filter type (ISO/IEC 15948, 9.2)


def _chunk(kind: bytes, data: bytes) -> bytes:
    """One PNG chunk: length, type, data, CRC-32 of type and data (ISO/IEC 15948, 5.3)."""
    crc = zlib.crc32(data, zlib.crc32(kind))
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def encode_rgb(pixels, level: int = ZLIB_LEVEL) -> bytes:
    """The PNG file of the RGB channels of `pixels`.

    Parameters
    ----------
    pixels : array_like of uint8, shape (height, width, 3 or 4)
        The image, top row first: RGB, or RGBA whose alpha is dropped (the report's
        figures are opaque; an Agg canvas's ``buffer_rgba()``).
    level : int, optional
        zlib compression level, 0-9 (default `ZLIB_LEVEL`).

    Returns
    -------
    bytes
        The PNG file: 8-bit truecolour, no interlace, every scanline unfiltered.
    """
    image = np.asarray(pixels)
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] not in (3, 4):
        raise ValueError(f"pixels: expected uint8 of shape (h, w, 3|4), got {image.shape}")
    height, width = image.shape[:2]
    rows = np.empty((height, 1 + 3 * width), dtype=np.uint8)
    rows[:, 0] = _FILTER_NONE
    # the RGB channels copied once, straight into the scanlines (a view of them by pixel),
    # and deflated from the array itself: no intermediate copy (13.5 -> 11 ms for an
    # 836 x 638 figure)
    np.copyto(rows[:, 1:].reshape(height, width, 3), image[:, :, :3])
    header = struct.pack(">IIBBBBB", width, height, 8, _TRUECOLOUR, 0, 0, 0)
    return b"".join(
        (
            PNG_SIGNATURE,
            _chunk(b"IHDR", header),
            _chunk(b"IDAT", zlib.compress(rows, level)),
            _chunk(b"IEND", b""),
        )
    )
