"""Reading damaged, hostile or unusual input: every failure is a `ProfileError` naming the
file, found fast and before memory is spent; streams, provenance, header fields and
assumed units."""

from __future__ import annotations

import io
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import roadprofile as rp


def bad(path: Path, **kwargs) -> str:
    """The ProfileError message of reading `path`; it names the file."""
    with pytest.raises(rp.ProfileError) as info:
        rp.read(path, **kwargs)
    message = str(info.value)
    assert str(path) in message, message
    return message


def text_file(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_bytes(text.encode())
    return path


ROWS = (("0.0", "0.0"), ("0.01", "0.01"), ("0.02", "0.02"))


def erd(line2: str, body: str = "1\n2\n3\n", header: str = "") -> str:
    return f"ERDFILEV2.00\n{line2}\n{header}END\n{body}"


def crg(road: str = "reference_line_increment = 0.5\n", extra: str = "", data=None) -> str:
    rows = [f"{a:>10}{b:>10}" for a, b in data or ROWS]
    return (
        "$CT\nroad\n$\n"
        f"$ROAD_CRG\n{road}long_section_v_right = -1.0\nlong_section_v_left = 1.0\n$\n"
        f"$KD_DEFINITION\n#:LRFI\nD:long section 1,m\nD:long section 2,m\n{extra}$\n"
        "$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$$\n" + "\n".join(rows) + "\n"
    )


# -- resampling is bounded by the input ----------------------------------------------------
def test_resampling_three_rows_over_20_km_every_10_cm_is_refused_naming_the_count(tmp_path):
    path = text_file(tmp_path, "far.csv", "0,1\n1,2\n20000000,3\n")
    started = time.perf_counter()
    message = bad(path, dx=0.1)
    assert time.perf_counter() - started < 1.0
    assert "2e+08 samples" in message and "dx=" in message


@pytest.mark.parametrize(
    "rows", ["-1e308,1\n0,2\n1e308,3\n", "0,1\n1,2\n1e300,3\n", "0,1\n1e-300,2\n2e-300,3\n"]
)
def test_huge_or_absurd_distances_are_an_error_not_a_crash(tmp_path, rows):
    path = text_file(tmp_path, "x.csv", rows)
    bad(path, dx=0.25)


def test_distances_stepping_by_subnormal_numbers_are_an_error(tmp_path):
    path = text_file(tmp_path, "tiny.csv", "0,1\n5e-324,2\n1e-323,3\n")
    assert "spacing" in bad(path)


def test_upsampling_within_the_limit_still_works(tmp_path):
    path = text_file(tmp_path, "fine.csv", "0,0\n1,1\n2,2\n")
    assert rp.read(path, dx=0.001).n == 2001


# -- ERD counts --------------------------------------------------------------------------------
@pytest.mark.parametrize("count", ["1e400", "inf", "nan", "1e30", "-1e400", "2.5", "2_000"])
def test_erd_rows_that_are_not_a_plausible_count_are_an_error_naming_line_2(tmp_path, count):
    path = text_file(tmp_path, "c.erd", erd(f"1, {count}, -1, 1, 5, 0.25, -1,"))
    started = time.perf_counter()
    assert "line 2" in bad(path)
    assert time.perf_counter() - started < 1.0


@pytest.mark.parametrize("channels", [10**6, 10**7, 10**12])
def test_erd_declaring_millions_of_channels_fails_fast_with_a_short_message(tmp_path, channels):
    path = text_file(tmp_path, "wide.erd", erd(f"{channels}, 1, -1, 1, 5, 0.25, -1,"))
    started = time.perf_counter()
    message = bad(path)
    assert time.perf_counter() - started < 1.0
    assert len(message) < 500 + len(str(path))


def test_many_erd_channels_are_listed_a_few_then_counted(tmp_path):
    n = 400
    body = " ".join(["1"] * n) + "\n" + " ".join(["2"] * n) + "\n"
    path = text_file(tmp_path, "many.erd", erd(f"{n}, 2, -1, 1, 5, 0.25, -1,", body))
    message = bad(path)
    assert "... and 395 more" in message and len(message) < 400 + len(str(path))


@pytest.mark.parametrize("interval", ["1e-320", "inf", "nan", "0"])
def test_erd_interval_that_is_not_a_normal_positive_number_is_an_error(tmp_path, interval):
    path = text_file(tmp_path, "i.erd", erd(f"1, 3, -1, 1, 5, {interval}, -1,"))
    assert "line 2" in bad(path)


def test_erd_non_finite_start_is_an_error_naming_the_file(tmp_path):
    path = text_file(tmp_path, "s.erd", erd("1, 3, -1, 1, 5, 0.25, -1,", header="XSTART  inf\n"))
    assert "XSTART" in bad(path)


# -- CRG ---------------------------------------------------------------------------------------
def test_the_crg_text_of_these_tests_reads(tmp_path):
    profile = rp.read(text_file(tmp_path, "ok.crg", crg()))
    assert profile.n == 3 and profile.dx == 0.5


@pytest.mark.parametrize(
    "road",
    [
        "reference_line_increment = 1e-320\n",
        "reference_line_increment = nan\n",
        "reference_line_increment = 0.5\nreference_line_end_u = nan\n",
        "reference_line_increment = 0.5\nreference_line_end_u = inf\n",
        "reference_line_increment = 0.5\nreference_line_end_u = 1e308\n",
        "reference_line_increment = 0.5\nreference_line_start_u = inf\n",
        "reference_line_increment = 1e308\nreference_line_start_u = 1.7e308\n",
        "reference_line_increment = 2_000\n",
    ],
)
def test_crg_absurd_u_grid_is_an_error_naming_the_file(tmp_path, road):
    bad(text_file(tmp_path, "u.crg", crg(road)))


@pytest.mark.parametrize("name", ["nan", "inf", "1e400", "1e300"])
def test_crg_long_section_numbered_by_a_non_number_is_an_error(tmp_path, name):
    text = crg().replace("D:long section 2,m", f"D:long section {name},m")
    assert "long section" in bad(text_file(tmp_path, "n.crg", text))


def test_crg_data_with_digit_underscores_is_an_error_naming_the_line(tmp_path):
    data = [("0.0", "0.0"), ("0_010", "0.01"), ("0.02", "0.02")]
    message = bad(text_file(tmp_path, "d.crg", crg(data=data)))
    assert "line 16" in message and "0_010" in message


def test_crg_referring_to_an_external_data_file_says_so(tmp_path):
    text = "$CT\nroad\n$\n$ROAD_CRG_FILE\n../data/road.crg\n$\n"
    assert "$ROAD_CRG_FILE" in bad(text_file(tmp_path, "ref.crg", text))


def test_erd_data_with_digit_underscores_is_an_error_naming_the_line(tmp_path):
    path = text_file(tmp_path, "u.erd", erd("1, 3, -1, 1, 5, 0.25, -1,", "1\n2_000\n3\n"))
    message = bad(path)
    assert "line 5" in message and "2_000" in message


# -- text that used to take seconds -------------------------------------------------------------
@pytest.mark.parametrize(
    "cell", ["_" * 30_000 + "1", "[" * 30_000, " " * 30_000 + "a", "(a" * 15_000]
)
def test_a_header_cell_of_30000_characters_reads_in_well_under_a_second(tmp_path, cell):
    path = text_file(tmp_path, "wide.csv", f"distance_m,{cell}\n0,1\n1,2\n2,3\n")
    started = time.perf_counter()
    try:
        rp.read(path)
    except rp.ProfileError as exc:
        assert str(path) in str(exc) and len(str(exc)) < 1000 + len(str(path))
    assert time.perf_counter() - started < 1.0


# -- what is read -------------------------------------------------------------------------------
@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_fifo_without_a_writer_is_refused_without_waiting(tmp_path):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    outcome = {}

    def attempt():
        try:
            rp.read(fifo)
        except rp.ProfileError as exc:
            outcome["message"] = str(exc)

    reader = threading.Thread(target=attempt, daemon=True)
    reader.start()
    reader.join(timeout=2.0)
    if reader.is_alive():  # it waits for a writer: give it one, so that the test ends
        with open(fifo, "wb") as writer:
            writer.write(b"0,1\n1,2\n")
        reader.join(timeout=2.0)
        pytest.fail("read() waited for a writer on a FIFO")
    assert "without a writer" in outcome["message"] and str(fifo) in outcome["message"]


@pytest.mark.skipif(sys.platform != "linux", reason="process substitution: bash on Linux")
def test_a_pipe_with_a_writer_is_read_like_a_file(tmp_path):
    path = rp.write(rp.Profile([0.0, 1e-3, -2e-3, 5e-4], 0.25, name="road"), tmp_path / "r.csv")
    script = (
        f"{sys.executable} -c 'import sys, roadprofile as rp; "
        f"print(rp.read(sys.argv[1]).elevation.tolist())' <(cat {path})"
    )
    proc = subprocess.run(
        ["bash", "-c", script], capture_output=True, text=True, timeout=60,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[0.0, 0.001, -0.002, 0.0005]"


def test_a_binary_stream_is_read_and_named_by_its_name(tmp_path):
    path = rp.write(rp.Profile([1.0, 2.0, 3.0], 0.5, name="road"), tmp_path / "road.erd")
    stream = io.BytesIO(path.read_bytes())
    stream.name = "<stdin>"
    profile = rp.read(stream)
    assert profile.name == "stdin" and profile.meta["format"] == "erd"
    np.testing.assert_array_equal(profile.elevation, [1.0, 2.0, 3.0])
    with open(path, "rb") as handle:
        assert rp.read(handle).name == "road"


def test_a_stream_without_a_name_is_called_stream_in_messages():
    with pytest.raises(rp.ProfileError, match="^<stream>: "):
        rp.read(io.BytesIO(b"distance_m,elevation_m\n0,1\n0,2\n"))
    assert rp.read(io.BytesIO(b"0,1\n1,2\n"), format="csv").n == 2


def test_a_parameter_error_starts_with_the_parameter_and_names_the_file(tmp_path):
    path = text_file(tmp_path, "k.csv", "0,1\n1,2\n2,3\n")
    message = bad(path, dx=-1)
    assert message.startswith("dx:")


# -- provenance, header fields, assumed units -----------------------------------------------------
@pytest.mark.parametrize("suffix", [".csv", ".erd", ".crg"])
def test_the_written_history_reads_back_first(tmp_path, suffix):
    history = (
        "synthesized class B road, seed 3",
        "detrend linear: slope 0.03" + " with a long explanation" * 6,
        "a-hyphenated-step-with-a-word-longer-than-a-crg-header-line-of-seventy-two-characters",
    )
    profile = rp.Profile(np.arange(5.0) * 1e-3, 0.25, name="p", history=history)
    back = rp.read(rp.write(profile, tmp_path / f"p{suffix}"))
    assert back.history[: len(history)] == history
    assert back.history[len(history)] == f"read {suffix[1:]} file p{suffix}"


def test_csv_comment_fields_go_to_the_header(tmp_path):
    text = "# Section: 12B\n# lane = 2\n# history: not a field\n# just a remark\nx,z\n0,1\n1,2\n"
    meta = rp.read(text_file(tmp_path, "h.csv", text)).meta
    assert meta["header"] == {"Section": "12B", "lane": "2"}


def test_erd_header_lines_go_to_the_header(tmp_path):
    header = "TITLE   Run 1\nDATE    11/Apr/1997\nCOMMENT Operator: J. Smith\nUNITSNAMmm\n"
    path = text_file(tmp_path, "h.erd", erd("1, 3, -1, 1, 5, 0.25, -1,", header=header))
    fields = rp.read(path).meta["header"]
    assert fields == {"TITLE": "Run 1", "DATE": "11/Apr/1997", "Operator": "J. Smith"}


def test_crg_comment_fields_go_to_the_header(tmp_path):
    text = "* Device: laser profiler\n" + crg().replace("road\n", "road\nSection: 7\n", 1)
    fields = rp.read(text_file(tmp_path, "h.crg", text)).meta["header"]
    assert fields["Device"] == "laser profiler" and fields["Section"] == "7"


def test_the_header_is_bounded(tmp_path):
    comments = "".join(f"# key {i}: {'v' * 1000}\n" for i in range(500))
    meta = rp.read(text_file(tmp_path, "b.csv", comments + "0,1\n1,2\n")).meta
    assert len(meta["header"]) == 100
    assert max(len(value) for value in meta["header"].values()) <= 200


@pytest.mark.parametrize(
    ("text", "kwargs", "assumed"),
    [
        ("0,1\n1,2\n", {}, ("distance", "elevation")),
        ("distance_m,z\n0,1\n1,2\n", {}, ("elevation",)),
        ("distance_m,z_mm\n0,1\n1,2\n", {}, ()),
        ("0,1\n1,2\n", {"units": ("m", "mm")}, ()),
    ],
)
def test_units_assumed_are_recorded_in_meta(tmp_path, text, kwargs, assumed):
    profile = rp.read(text_file(tmp_path, "u.csv", text), **kwargs)
    assert profile.meta["units_assumed"] == assumed
