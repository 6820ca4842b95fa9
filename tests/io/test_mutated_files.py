"""Mutated CSV, ERD and OpenCRG files: `read` returns a valid profile or raises a
`ProfileError` naming the file, within a second or two, whatever the bytes.

Small valid files (written by `rp.write`) are mutated by bit flips, numbers replaced by
huge, infinite, NaN, negative, subnormal or underscored ones, inserted text, deleted and
duplicated lines, truncation and very long cells. Hypothesis draws the mutations
(derandomized, so CI runs the same cases every time); ``ROADPROFILE_MUTATION_EXAMPLES``
sets the number of cases per seed file (default 400: 2,400 cases in all, over six seed
files);
``ROADPROFILE_MUTATION_RANDOM=1`` draws new cases on every run, to look for new failures.
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import roadprofile as rp
from roadprofile.io import assemble

EXAMPLES = int(os.environ.get("ROADPROFILE_MUTATION_EXAMPLES", "400"))
DERANDOMIZE = not os.environ.get("ROADPROFILE_MUTATION_RANDOM")
SECONDS_PER_CASE = 2.0
MESSAGE_CHARS = 1000  # a message stays short, beyond the file name it names

# the values a mutation puts in place of a number, or inserts
NASTY = (
    "1e400",
    "-1e400",
    "inf",
    "-inf",
    "nan",
    "1e-320",
    "5e-324",
    "-1",
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e-308",
    "9" * 40,
    "2_000",
    "1e7",
    "10000000",
    "1e6",
    "2e7",
    "0x10",
    "1D3",
    "",
)
LINES = (
    "$ROAD_CRG_FILE",
    "$$$$$$$$",
    "$",
    "END",
    "# history: inserted",
    "# Section: 12B",
    "* lane: 2",
    "D:long section 9,m",
    "D:long section nan,m",
    "D:long section at v = inf,m",
    "reference_line_increment = 1e-320",
    "reference_line_end_u = nan",
    "#:KDBI",
    "ERDFILEV2.00",
    "1000000, 1000000, -1, 1, 5, 0.25, -1,",
)
LONG = ("x" * 30_000, "_" * 30_000, "[" * 30_000, " " * 30_000, "1" * 30_000, "(" * 10_000)
_NUMBER = re.compile(rb"[-+]?[0-9.][0-9.eE+-]*")


def _seed_profiles():
    rng = np.random.default_rng(8)
    single = rp.Profile(rng.normal(0, 2e-3, 12), 0.25, 3.0, name="road", history=("step one",))
    left = rp.Profile(rng.normal(0, 2e-3, 9), 0.5, name="left", meta={"v": -0.75})
    right = rp.Profile(rng.normal(0, 2e-3, 9), 0.5, name="right", meta={"v": 0.75})
    middle = rp.Profile(rng.normal(0, 2e-3, 9), 0.5, name="mid", meta={"v": 0.0})
    return {
        "csv": ([single], ".csv", {}),
        "erd": ([single], ".erd", {}),
        "erd3": ([left, middle, right], ".erd", {"channel": 1}),
        "crg": ([single], ".crg", {}),
        "crg3": ([right, middle, left], ".crg", {}),
    }


def _binary_crg(text: bytes, profiles) -> bytes:
    """The OpenCRG file `text` (LDFI) with its data as KDBI: big-endian float64 records,
    the last 80-byte block padded with NaN."""
    header = text[: text.index(b"\n$$$$") + 1]
    separator = text[len(header) :].split(b"\n", 1)[0] + b"\n"
    columns = np.column_stack([p.elevation for p in profiles])
    values = columns.ravel()
    padding = -values.size % 10
    values = np.concatenate([values, np.full(padding, np.nan)])
    return header.replace(b"#:LDFI", b"#:KDBI") + separator + values.astype(">f8").tobytes()


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    root = tmp_path_factory.mktemp("seeds")
    files = {}
    for name, (profiles, suffix, options) in _seed_profiles().items():
        path = rp.write(profiles if len(profiles) > 1 else profiles[0], root / f"{name}{suffix}")
        rp.read(path, **options)  # the seed itself reads
        files[name] = (path.read_bytes(), suffix, options)
    # the long sections of crg3 as binary data (right to left, as written)
    profiles = sorted(_seed_profiles()["crg3"][0], key=lambda p: p.meta["v"])
    binary = root / "kdbi.crg"
    binary.write_bytes(_binary_crg(files["crg3"][0], profiles))
    np.testing.assert_array_equal(rp.read(binary).elevation, profiles[1].elevation)
    files["kdbi"] = (binary.read_bytes(), ".crg", {})
    return files


@st.composite
def mutation(draw):
    """A function from bytes to mutated bytes."""
    kind = draw(
        st.sampled_from(
            ("flip", "number", "insert", "line", "delete", "duplicate", "truncate", "long")
        )
    )
    at = draw(st.integers(0, 2**16))
    nasty = draw(st.sampled_from(NASTY))
    line = draw(st.sampled_from(LINES))
    long = draw(st.sampled_from(LONG))
    bit = draw(st.integers(0, 7))
    # numbers and lines near the start (the header) are chosen more often
    near = draw(st.booleans())

    def index(count: int) -> int:
        if count == 0:
            return 0
        return (at % min(count, 40)) if near else at % count

    def apply(data: bytes) -> bytes:
        lines = data.split(b"\n")
        if kind == "flip" and data:
            i = index(len(data))
            return data[:i] + bytes([data[i] ^ (1 << bit)]) + data[i + 1 :]
        if kind == "number":
            found = list(_NUMBER.finditer(data))
            if found:
                m = found[index(len(found))]
                return data[: m.start()] + nasty.encode() + data[m.end() :]
            return data
        if kind == "insert":
            i = index(len(data) + 1)
            return data[:i] + nasty.encode() + data[i:]
        if kind == "line":
            i = index(len(lines) + 1)
            return b"\n".join([*lines[:i], line.encode(), *lines[i:]])
        if kind == "delete" and lines:
            i = index(len(lines))
            return b"\n".join(lines[:i] + lines[i + 1 :])
        if kind == "duplicate" and lines:
            i = index(len(lines))
            return b"\n".join(lines[: i + 1] + lines[i:])
        if kind == "truncate":
            return data[: index(len(data) + 1)]
        if kind == "long":
            i = index(len(data) + 1)
            return data[:i] + long.encode() + data[i:]
        return data

    return apply


OPTIONS = st.sampled_from(
    ({}, {"dx": 0.1}, {"gaps": "interpolate"}, {"dx": 1e-3, "gaps": "interpolate"})
)


def check_read(path: Path, options: dict, *, stream: bool = False) -> None:
    """`read` gives a valid profile or a ProfileError naming `path`, quickly; read from the
    file, or from a binary stream named as the file."""
    started = time.perf_counter()
    try:
        if stream:
            with open(path, "rb") as source:
                profile = rp.read(source, **options)
        else:
            profile = rp.read(path, **options)
    except rp.ProfileError as exc:
        message = str(exc)
        assert str(path) in message, message
        assert len(message) - message.count(str(path)) * len(str(path)) < MESSAGE_CHARS, (
            message[:300]
        )
    else:
        assert isinstance(profile, rp.Profile)
        assert profile.n >= 2 and np.isfinite(profile.elevation).all()
        assert np.isfinite(profile.dx) and profile.dx > 0 and np.isfinite(profile.start)
        assert np.isfinite(profile.start + profile.dx * (profile.n - 1))
        assert profile.n <= assemble.MAX_SAMPLES
        assert set(profile.meta["units_assumed"]) <= {"distance", "elevation"}
        header = profile.meta["header"]
        assert all(isinstance(k, str) and isinstance(v, str) for k, v in header.items())
    elapsed = time.perf_counter() - started
    assert elapsed < SECONDS_PER_CASE, f"{elapsed:.2f} s"


@pytest.mark.filterwarnings("error::RuntimeWarning")
@pytest.mark.parametrize("seed", ["csv", "erd", "erd3", "crg", "crg3", "kdbi"])
def test_a_mutated_file_reads_or_is_an_error_naming_it(seed, seeds, tmp_path_factory):
    data, suffix, base_options = seeds[seed]
    path = tmp_path_factory.mktemp(f"mutated_{seed}") / f"case{suffix}"
    cases = []

    @settings(
        max_examples=EXAMPLES,
        deadline=None,
        derandomize=DERANDOMIZE,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )
    @given(
        mutations=st.lists(mutation(), min_size=1, max_size=3),
        options=OPTIONS,
        stream=st.booleans(),
    )
    def case(mutations, options, stream):
        mutated = data
        for apply in mutations:
            mutated = apply(mutated)
        path.write_bytes(mutated)
        check_read(path, {**base_options, **options}, stream=stream)
        cases.append(len(mutated))

    case()
    assert len(cases) >= EXAMPLES  # every case was run
