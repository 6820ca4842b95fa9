"""The report's PNG encoder (`roadprofile.app.report.png`), decoded by Pillow and by hand."""

from __future__ import annotations

import io
import struct
import zlib

import numpy as np
import pytest
from PIL import Image

from roadprofile.app.report.png import PNG_SIGNATURE, encode_rgb


def _random_rgba(height: int, width: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, (height, width, 4), dtype=np.uint8)


@pytest.mark.parametrize(("height", "width"), [(1, 1), (3, 7), (64, 33), (200, 301)])
def test_pillow_decodes_the_rgb_pixels(height, width):
    rgba = _random_rgba(height, width)
    image = Image.open(io.BytesIO(encode_rgb(rgba)))
    image.load()  # Pillow checks each chunk's CRC as it reads
    assert image.mode == "RGB"
    assert image.size == (width, height)
    np.testing.assert_array_equal(np.asarray(image), rgba[:, :, :3])


def test_rgb_input_gives_the_same_file_as_rgba():
    rgba = _random_rgba(20, 30, seed=1)
    assert encode_rgb(rgba) == encode_rgb(np.ascontiguousarray(rgba[:, :, :3]))


def test_chunks_follow_the_standard():
    # ISO/IEC 15948: signature; IHDR (width, height, depth 8, colour type 2, 0, 0, 0);
    # IDAT of unfiltered scanlines; IEND; each chunk's CRC-32 over type and data
    rgba = _random_rgba(5, 4, seed=2)
    data = encode_rgb(rgba)
    assert data[:8] == PNG_SIGNATURE
    at, chunks = 8, []
    while at < len(data):
        (length,) = struct.unpack(">I", data[at : at + 4])
        kind, body = data[at + 4 : at + 8], data[at + 8 : at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length : at + 12 + length])
        assert crc == zlib.crc32(kind + body)
        chunks.append((kind, body))
        at += 12 + length
    assert [kind for kind, _ in chunks] == [b"IHDR", b"IDAT", b"IEND"]
    assert struct.unpack(">IIBBBBB", chunks[0][1]) == (4, 5, 8, 2, 0, 0, 0)
    rows = np.frombuffer(zlib.decompress(chunks[1][1]), dtype=np.uint8).reshape(5, 1 + 12)
    assert (rows[:, 0] == 0).all()
    np.testing.assert_array_equal(rows[:, 1:].reshape(5, 4, 3), rgba[:, :, :3])


def test_refuses_what_is_not_an_8_bit_image():
    with pytest.raises(ValueError, match="pixels"):
        encode_rgb(np.zeros((4, 4, 3), dtype=float))
    with pytest.raises(ValueError, match="pixels"):
        encode_rgb(np.zeros((4, 4), dtype=np.uint8))
