"""Reading from the file piece by piece (`roadprofile.io.source`) and the block-by-block
checks: the same profiles and the same errors as reading everything at once.

The fast paths (a bounded head, the data streamed through a checking `Window` to pandas'
C engine in chunks, checks block by block) are compared with the careful line-by-line
paths, an independent implementation, and with whole-array references written here, with
the block and chunk sizes made tiny so that every fault also falls on a boundary.
"""

from __future__ import annotations

import re
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import roadprofile as rp
from roadprofile.io import assemble, delimited, erd, fastparse, formats, source
from roadprofile.io.crg import text as crg_text
from roadprofile.io.source import Source


@pytest.fixture
def tiny(monkeypatch):
    """Blocks of a few bytes, chunks of a few rows, checks over a few samples."""
    monkeypatch.setattr(source, "BLOCK", 7)
    monkeypatch.setattr(fastparse, "PARSE_ROWS", 3)
    monkeypatch.setattr(assemble, "BLOCK", 4)
    monkeypatch.setattr(crg_text, "RECORDS", 2)
    monkeypatch.setattr(fastparse, "PARALLEL_BYTES", 100)  # ranges parsed by threads
    monkeypatch.setattr(fastparse, "thread_count", lambda size: max(1, min(4, size // 100)))


def careful(monkeypatch):
    """Take the careful path of every reader."""
    monkeypatch.setattr(delimited, "fast_table", lambda path, source: None)
    monkeypatch.setattr(erd, "fast_channel", lambda *args: None)
    monkeypatch.setattr(crg_text, "fast_text_data", lambda *args: None)


def outcome(path: Path, **options):
    """What `read` gives: the profile's content, or the error's message."""
    try:
        p = rp.read(path, **options)
    except rp.ProfileError as exc:
        return ("error", str(exc))
    return ("profile", p.elevation.tolist(), p.dx, p.start, p.history, repr(dict(p.meta)))


# -- Source and Window -----------------------------------------------------------------------
CONTENT = st.binary(max_size=60) | st.lists(
    st.sampled_from([b"\n", b"\r", b" ", b"\t", b"1", b".", b"#", b"\x0c", b"\xe9"]), max_size=60
).map(b"".join)


@settings(max_examples=300, deadline=None)
@given(data=CONTENT, start=st.integers(0, 70), stop=st.integers(0, 70))
def test_a_window_passes_the_bytes_on_or_stops_where_a_forbidden_byte_is(data, start, stop):
    source.BLOCK, saved = 5, source.BLOCK
    try:
        with Source(Path("x"), data=data) as content:
            window = content.window(start, stop, forbidden=(b"#", b"\x0c"), ascii=True)
            passed = b"".join(iter(lambda: window.read(3), b""))
    finally:
        source.BLOCK = saved
    part = data[start:stop]
    faulty = b"#" in part or b"\x0c" in part or not part.isascii()
    assert window.clean is not faulty
    if not faulty:
        assert passed == part


BLANK_LINE = re.compile(rb"\n[ \t\r]*(?:\n|\Z)")


@settings(max_examples=300, deadline=None)
@given(data=CONTENT, start=st.integers(0, 70))
def test_the_search_for_blank_lines_block_by_block_is_that_of_the_whole(tmp_path_factory, data,
                                                                        start):
    path = tmp_path_factory.mktemp("blank") / "data.txt"
    path.write_bytes(data)
    source.BLOCK, saved = 4, source.BLOCK
    try:
        with Source(path, file=path) as content:
            stop = content.end_of_text(min(start, len(data)))
            found = content.search_lines(BLANK_LINE, min(start, len(data)), stop)
            head = content.head(9)
    finally:
        source.BLOCK = saved
    begin = min(start, len(data))
    assert stop == begin + len(data[begin:].rstrip(b"\r\n"))
    assert found == bool(BLANK_LINE.search(data[begin:stop]))
    assert head == data[:9]


def test_an_array_read_from_the_file_is_the_bytes_as_numbers(tmp_path):
    values = np.random.default_rng(3).normal(size=1001)
    path = tmp_path / "values.bin"
    path.write_bytes(b"head" + values.astype(">f8").tobytes())
    with Source(path, file=path) as content:
        read = content.array(">f8", 4, values.size)
    np.testing.assert_array_equal(read, values)
    with Source(path, data=path.read_bytes()) as content:
        np.testing.assert_array_equal(content.array(">f8", 4, values.size), values)


# -- the fast paths in chunks against the careful paths --------------------------------------
def _profile(n=40):
    rng = np.random.default_rng(5)
    return rp.Profile(np.cumsum(rng.normal(0, 1e-3, n)), 0.25, 2.0, name="road")


# (name, the data line k replaced by: a function of the line)
DEFECTS = {
    "as written": lambda line: line,
    "comment": lambda line: line + b"\n# a note",
    "nan": lambda line: re.sub(rb"[-0-9.e]+$", b"nan", line),
    "empty": lambda line: re.sub(rb"[-0-9.e]+$", b"", line),
    "blank line": lambda line: line + b"\n",
    "underscore": lambda line: line.replace(b"1", b"1_0", 1),
    "quoted": lambda line: b'"' + line + b'"',
    "form feed": lambda line: line + b"\x0c",
    "not ascii": lambda line: line + b" \xc3\xa9",
    "text": lambda line: line + b"x",
    "short": lambda line: line[:3],
    "star": lambda line: b"*".rjust(len(line)) if len(line) < 30 else line,
    "spaces": lambda line: b"  " + line.replace(b" ", b"   ") + b" ",
    "tab": lambda line: line.replace(b" ", b"\t").replace(b",", b"\t") + b"\t",
    "space after comma": lambda line: line.replace(b",", b",  "),
    "spaced nan": lambda line: re.sub(rb"[-0-9.e]+$", b"  nan", line),
    "spaced blank": lambda line: re.sub(rb"[-0-9.e]+$", b"  ", line),
    "integer": lambda line: re.sub(rb"[-0-9.e]+$", b" 2", line),
}


def _mutated(data: bytes, first: int, row: int, defect) -> bytes:
    lines = data.split(b"\n")
    line = lines[first + row]
    end = b"\r" if line.endswith(b"\r") else b""  # ERD's line ends are CR LF
    lines[first + row] = defect(line[: len(line) - len(end)]) + end
    return b"\n".join(lines)


def _defective_file(tmp_path, suffix: str, row: int, defect: str):
    """A profile written as `suffix` (".erd2": an ERD file of two channels, the second
    read) with data row `row` spoilt by `defect`: (its path, the read options), gaps
    interpolated where the defect is a missing value."""
    p = _profile()
    if suffix == ".erd2":  # two channels, the second read
        suffix, channels = ".erd", [p, p.derive(p.elevation[::-1], step="reversed")]
        options = {"channel": 1}
    else:
        channels, options = p, {}
    path = rp.write(channels, tmp_path / f"road{suffix}")
    data = path.read_bytes()
    marker = {".csv": b"distance_m", ".erd": b"END", ".crg": b"$$$$"}[suffix]
    first = next(i for i, line in enumerate(data.split(b"\n")) if line.startswith(marker)) + 1
    path.write_bytes(_mutated(data, first, row, DEFECTS[defect]))
    if defect in ("nan", "empty", "star", "spaced nan", "spaced blank"):
        options["gaps"] = "interpolate"
    return path, options


@pytest.mark.parametrize("defect", DEFECTS)
@pytest.mark.parametrize("row", [0, 2, 3, 38, 39])
@pytest.mark.parametrize("suffix", [".csv", ".erd", ".erd2", ".crg"])
def test_the_fast_path_in_chunks_reads_as_the_careful_path(tmp_path, monkeypatch, tiny, suffix,
                                                            row, defect):
    path, options = _defective_file(tmp_path, suffix, row, defect)
    fast = outcome(path, **options)
    careful(monkeypatch)
    assert outcome(path, **options) == fast


@pytest.mark.parametrize("suffix", [".csv", ".erd", ".crg"])
def test_every_channel_read_from_one_parse_is_each_channel_read_alone(tmp_path, tiny, suffix):
    p = _profile()
    q = p.derive(p.elevation + 0.01, step="shifted", meta={"v": 0.75})
    if suffix == ".csv":
        frame = p.to_frame().assign(right_m=q.elevation)
        path = tmp_path / "road.csv"
        path.write_text(frame.to_csv(index=False))
    else:
        path = rp.write([p.derive(step="placed", meta={"v": -0.75}), q],
                        tmp_path / f"road{suffix}")
    together = rp.read_channels(path)
    assert len(together) == 2
    for i, profile in enumerate(together.values()):
        option = {".csv": {"channel": i + 1}, ".erd": {"channel": i},
                  ".crg": {"v": profile.meta.get("v")}}[suffix]
        alone = rp.read(path, **option)
        np.testing.assert_array_equal(profile.elevation, alone.elevation)


# -- the checks block by block against whole-array references ---------------------------------
def _plausible_reference(x, z):
    """Whether `read` accepts the elevations (the rule of `roadprofile.read`, whole arrays)."""
    good = np.isfinite(z)
    x, z = x[good], z[good]
    if z.size < 2:
        return True
    with np.errstate(over="ignore", invalid="ignore"):
        if (np.abs(z - np.median(z)) > assemble.MAX_ELEVATION).any():
            return False
        jump, run = np.abs(np.diff(z)), np.diff(x)
        bound = np.maximum(assemble.MAX_JUMP + assemble.MAX_GRADE * run,
                           assemble.SPIKE * np.median(jump))
    return bool((jump <= bound).all())


ELEVATIONS = arrays(
    np.float64,
    st.integers(2, 40),
    elements=st.one_of(
        st.floats(-3.0, 3.0),
        st.sampled_from([np.nan, np.inf, -9999.0, 9999.0, 1e308, -1e308, 12000.0, 5e-324]),
    ),
)


@settings(max_examples=400, deadline=None)
@given(z=ELEVATIONS, dx=st.sampled_from([0.25, 1.0, 30.0]), start=st.floats(-1e4, 1e4))
def test_the_plausibility_check_block_by_block_decides_as_the_whole(z, dx, start):
    assemble.BLOCK, saved = 3, assemble.BLOCK
    try:
        declared = assemble.DeclaredGrid(start, dx, z.size)
        surely = assemble.surely_plausible(declared, z)
        x = start + dx * np.arange(z.size)
        assert surely == assemble.surely_plausible(x, z)
    finally:
        assemble.BLOCK = saved
    accepted = _plausible_reference(x, z)
    if surely:
        assert accepted
    where = assemble.Where("row", range(1, z.size + 1))
    try:
        with np.errstate(over="ignore", invalid="ignore"):
            assemble.check_plausible(x, z, where, path=Path("f"), factor=1.0, unit="m")
    except rp.ProfileError:
        assert not accepted
    else:
        assert accepted


@settings(max_examples=300, deadline=None)
@given(z=ELEVATIONS, dx=st.sampled_from([0.25, 1.0, 30.0]),
       start=st.floats(-1e4, 1e4) | st.sampled_from([-0.0, 0.0, 1e300]))
def test_the_plausibility_check_knows_whether_every_elevation_is_finite(z, dx, start):
    # the bounds of its blocks tell; the first distance of a declared grid is its first
    assemble.BLOCK, saved = 3, assemble.BLOCK
    try:
        declared = assemble.DeclaredGrid(start, dx, z.size)
        surely, finite = assemble._plausibility(declared, z)
    finally:
        assemble.BLOCK = saved
    assert surely == assemble.surely_plausible(declared, z)
    assert finite is None or finite == bool(np.isfinite(z).all())
    first = start + dx * np.arange(z.size)[:1]
    assert np.float64(declared.first()).tobytes() == first.tobytes()


@settings(max_examples=300, deadline=None)
@given(x=arrays(np.float64, st.integers(2, 30), elements=st.sampled_from(
    [0.0, 0.5, 1.0, 1.5, 2.0, np.nan, np.inf, 1e308, -1e308])))
def test_the_distance_check_block_by_block_refuses_what_the_whole_refuses(x):
    assemble.BLOCK, saved = 3, assemble.BLOCK
    try:
        where = assemble.Where("row", range(1, x.size + 1))
        try:
            assemble.check_distances(np.sort(x) if x.size % 2 else x, where, Path("f"))
            refused = False
        except rp.ProfileError:
            refused = True
    finally:
        assemble.BLOCK = saved
    x = np.sort(x) if x.size % 2 else x
    with np.errstate(over="ignore", invalid="ignore"):
        expected = not (np.isfinite(x).all() and (np.diff(x) > 0).all()
                        and np.isfinite(x[-1] - x[0]))
    assert refused == expected


def test_the_checks_of_a_profile_allocate_blocks_not_arrays_of_its_size():
    n = 1_000_000
    z = np.cumsum(np.random.default_rng(2).normal(0, 1e-3, n))
    raw = formats.RawProfile(elevation=z, dx=0.25, start=0.0)
    tracemalloc.start()
    try:
        profile = assemble.to_profile(raw, path=Path("road.erd"), dx=None, gaps="error",
                                     history=[])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert profile.n == n
    # the profile's own copy of the elevations (and its one-byte-a-sample finiteness
    # mask), blocks of the checks: 1.13 times the elevations' bytes, where whole-array
    # checks took 6.1 times
    assert peak < 1.25 * z.nbytes


# OpenCRG's fields are fixed-width: it has one layout, as written
@pytest.mark.parametrize(
    ("suffix", "defect"),
    [
        (suffix, defect)
        for suffix in (".csv", ".erd")
        for defect in ("as written", "spaces", "tab", "space after comma")
    ]
    + [(".crg", "as written")],
)
def test_usual_files_take_the_fast_path(tmp_path, monkeypatch, tiny, suffix, defect):
    # so that the comparisons above compare two paths: the careful ones are made to fail
    p = _profile()
    path = rp.write([p, p] if suffix == ".erd" else p, tmp_path / f"road{suffix}")
    if suffix != ".crg":
        data = path.read_bytes()
        marker = b"distance_m" if suffix == ".csv" else b"END"
        first = next(i for i, line in enumerate(data.split(b"\n")) if line.startswith(marker))
        layout = {"as written": DEFECTS["as written"], "spaces": DEFECTS["spaces"],
                  "space after comma": DEFECTS["space after comma"],
                  "tab": lambda line: line.replace(b" ", b"\t").replace(b",", b"\t")}[defect]
        for row in range(40):
            data = _mutated(data, first + 1, row, layout)
        path.write_bytes(data)
    options = {"channel": 1} if suffix == ".erd" else {}
    with monkeypatch.context() as patches:
        careful(patches)
        expected = rp.read(path, **options)

    def fail(*args, **kwargs):
        raise AssertionError("the careful path was taken")

    monkeypatch.setattr(delimited, "decode_text", fail)
    monkeypatch.setattr(erd, "decode_text", fail)
    monkeypatch.setattr(erd, "numbers_by_line", fail)
    monkeypatch.setattr(crg_text, "text_data", fail)
    profile = rp.read(path, **options)
    np.testing.assert_array_equal(profile.elevation, expected.elevation)
    assert profile.history == expected.history


@pytest.mark.parametrize("suffix", [".csv", ".erd", ".crg"])
def test_a_profile_read_holds_its_elevations_alone_and_read_only(tmp_path, suffix):
    # kept uncopied when the reader made them for it alone; never an array behind them
    # that someone could still write
    p = _profile()
    path = rp.write(p, tmp_path / f"road{suffix}")
    for profile in (rp.read(path), *rp.read_channels(path).values(),
                    rp.read(path, missing=(p.elevation[3],), gaps="interpolate")):
        assert not profile.elevation.flags.writeable
        assert profile.elevation.base is None
        with pytest.raises(ValueError):
            profile.elevation[0] = 1.0


def test_without_pread_the_file_is_read_by_seek_and_read(tmp_path, monkeypatch):
    # as on Windows, which has neither os.pread nor os.preadv
    values = np.random.default_rng(4).normal(size=333)
    path = tmp_path / "values.bin"
    path.write_bytes(b"xy" + values.astype(">f8").tobytes())
    p = _profile()
    csv = rp.write(p, tmp_path / "road.csv")
    expected = rp.read(csv).elevation
    monkeypatch.delattr(source.os, "pread", raising=False)
    monkeypatch.delattr(source.os, "preadv", raising=False)
    with Source(path, file=path) as content:
        np.testing.assert_array_equal(content.array(">f8", 2, values.size), values)
        assert content.pread(5, 1) == path.read_bytes()[1:6]
    np.testing.assert_array_equal(rp.read(csv).elevation, expected)


# -- a small data block: read at once and parsed by one call ---------------------------------
@pytest.mark.parametrize("defect", DEFECTS)
@pytest.mark.parametrize("row", [0, 2, 39])
@pytest.mark.parametrize("suffix", [".csv", ".erd", ".erd2"])
def test_a_small_block_parsed_at_once_reads_as_in_chunks_and_as_the_careful_path(
    tmp_path, monkeypatch, suffix, row, defect
):
    path, options = _defective_file(tmp_path, suffix, row, defect)
    chunked = []
    parse_ranges = fastparse._parse_ranges
    monkeypatch.setattr(fastparse, "_parse_ranges",
                        lambda *a, **k: chunked.append(1) or parse_ranges(*a, **k))
    at_once = outcome(path, **options)
    assert not chunked  # 40 rows: one block, one call
    monkeypatch.setattr(fastparse, "PARSE_ROWS", 3)  # more rows than a chunk: in chunks
    assert outcome(path, **options) == at_once
    assert chunked or defect != "as written"  # (a fault in the first rows ends it earlier)
    careful(monkeypatch)
    assert outcome(path, **options) == at_once


BLOCKS = {
    "floats": b"0.25 -1.5e-3\r\n1e2 -0.0\r\n3 4.000000000000001",
    "integers": b"1 -0\n2 3\n9223372036854775807 -9223372036854775808",
    "beyond int64": b"1 2\n18446744073709551615 99999999999999999999",
    "booleans": b"True 1.5\nFalse 2.5",
    "text": b"1.5 x\n2.5 y",
    "nan": b"nan 1\nNA 2\n 3",
    "inf": b"inf -inf\n1 2",
    "short row": b"1 2 3\n4 5",
    "one column": b"1\n2\n3",
}


@pytest.mark.parametrize("block", BLOCKS)
def test_the_columns_of_the_engine_are_those_of_the_frame(monkeypatch, block):
    # the columns taken from pandas' parser without its frame, against the frame's own
    data = BLOCKS[block]

    def columns():
        try:
            found = fastparse._columns(data, {"sep": " "})
        except Exception as exc:  # noqa: BLE001 - the same error either way
            return type(exc)
        values = [fastparse._float_values(column) for column in found]
        return [None if v is None else (v.tobytes(), v.dtype.str) for v in values]

    from_engine = columns()
    monkeypatch.setattr(fastparse, "_engine_columns", lambda reader: None)
    assert columns() == from_engine


def test_a_block_of_more_rows_than_a_chunk_is_parsed_in_chunks(tmp_path, monkeypatch):
    # 8 rows, chunks of 3: the block is handed on to the chunks, and reads as the careful path
    p = _profile(8)
    path = rp.write([p, p.derive(-p.elevation, step="negated")], tmp_path / "road.erd")
    monkeypatch.setattr(fastparse, "PARSE_ROWS", 3)
    fast = rp.read_channels(path)
    careful(monkeypatch)
    for key, profile in rp.read_channels(path).items():
        assert fast[key].elevation.tobytes() == profile.elevation.tobytes()
        assert fast[key].history == profile.history


def test_an_erd_header_is_parsed_once_for_all_its_channels(tmp_path, monkeypatch):
    p = _profile()
    path = rp.write([p, p, p], tmp_path / "road.erd")
    heads = []
    head = erd._head
    monkeypatch.setattr(erd, "_head", lambda source: heads.append(1) or head(source))
    assert len(rp.read_channels(path)) == 3
    assert len(heads) == 1


NUMBER_TEXT = st.one_of(
    st.integers(-(2**63), 2**64 - 1).map(str),
    st.sampled_from(["-0", "+0", "0", "-0.0", "007", "+5", "-1e-400", "1e400", "9007199254740993",
                     "nan", "NA", "", "1_0", "0x1A", "True", "2.5e-3", "-.5", "5."]),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
)


@settings(max_examples=300, deadline=None)
@given(rows=st.lists(st.tuples(NUMBER_TEXT, NUMBER_TEXT), min_size=1, max_size=12),
       nan=st.booleans())
def test_a_small_block_at_once_gives_the_columns_of_the_chunks(rows, nan):
    # integers, negative zeros, booleans, NA markers, text: the same bits, or None alike
    data = "\n".join(f"{a} {b}" for a, b in rows).encode()

    def parsed():
        with Source(Path("block"), data=data) as content:
            found = fastparse.parse_rows(content, 0, len(data), {"sep": " "}, forbidden=(b"_",),
                                         nan=nan)
        return None if found is None else ([c.tobytes() for c in found[0]], found[1])

    at_once = parsed()
    with pytest.MonkeyPatch.context() as patches:
        patches.setattr(fastparse, "SMALL_BYTES", -1)  # in chunks
        assert parsed() == at_once
