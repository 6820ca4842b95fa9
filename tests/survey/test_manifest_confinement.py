"""Manifests are confined to their folder, a repeated line is surveyed once, and error rows
quote at most a short sanitized excerpt of a file (issue 18).

A manifest's paths (relative, absolute, or through a link) must lie under the manifest's
folder unless ``allow_outside``/``--allow-outside``: else the line is an error row naming
it, and the file is not read. A line naming the same file (device and inode), channels and
labels as an earlier one is an error row naming both lines.
"""

import os
from pathlib import Path

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.app.cli import EXIT_OK, EXIT_SOME_FAILED, main
from roadprofile.io.messages import EXCERPT_CHARS, clip
from roadprofile.survey.table import read_table
from tests.conftest import sine_road_csv

SEGMENT_M = 100.0
SECRET = "s3cr3tT0ken"


@pytest.fixture
def site(tmp_path):
    """base/secret.csv (a road outside) and base/m/ (the manifest's folder, a road in it)."""
    base = tmp_path / "base"
    sine_road_csv(base / "secret.csv")
    sine_road_csv(base / "m" / "sub" / "a.csv")
    return base


def _reads(monkeypatch):
    """The paths `survey` reads (in this process, workers=1)."""
    seen = []
    real = rp.read_channels

    def recording(path, **options):
        seen.append(os.path.realpath(path))
        return real(path, **options)

    monkeypatch.setattr(rp, "read_channels", recording)
    return seen


def _write_manifest(folder: Path, lines) -> Path:
    manifest = folder / "manifest.csv"
    manifest.write_text("path,section\n" + "".join(f"{p},{s}\n" for p, s in lines))
    return manifest


def test_paths_outside_the_folder_are_error_rows_and_never_read(site, monkeypatch):
    folder = site / "m"
    (folder / "link.csv").symlink_to(site / "secret.csv")  # a link out of the folder
    manifest = _write_manifest(
        folder,
        [
            ("sub/a.csv", "in"),
            ("../secret.csv", "up"),
            ("../../../../../../../../etc/passwd", "passwd"),
            ("/etc/shadow", "shadow"),
            (site / "secret.csv", "absolute"),
            ("link.csv", "link"),
            (folder / "sub" / "a.csv", "absolute-in"),  # absolute but inside: read
        ],
    )
    seen = _reads(monkeypatch)
    table = rp.survey(manifest, workers=1, segment_length=SEGMENT_M)
    inside = os.path.realpath(folder / "sub" / "a.csv")
    assert seen == [inside, inside]  # only the two lines inside were read
    errors = table[table["error"].notna()]
    assert list(errors["section"]) == ["up", "passwd", "shadow", "absolute", "link"]
    for line, error in zip((3, 4, 5, 6, 7), errors["error"], strict=True):
        assert error.startswith(f"{manifest}: line {line}: the path lies outside the manifest's")
        assert "not read" in error and "allow_outside" in error
    rows = table[table["error"].isna()]
    assert set(rows["section"]) == {"in", "absolute-in"} and len(rows) == 4  # 2 x 200 m


def test_allow_outside_reads_them(site):
    folder = site / "m"
    manifest = _write_manifest(folder, [("../secret.csv", "up"), (site / "secret.csv", "abs")])
    table = rp.survey(manifest, workers=1, segment_length=SEGMENT_M, allow_outside=True)
    assert table["error"].isna().all()
    expected = rp.iri(rp.read(site / "secret.csv"), segment_length=SEGMENT_M).to_numpy()
    for section in ("up", "abs"):
        got = table[table["section"] == section]["iri_m_per_km"].to_numpy()
        np.testing.assert_array_equal(got, expected)


def test_the_command_takes_allow_outside(site, tmp_path):
    manifest = _write_manifest(site / "m", [("../secret.csv", "up")])
    out = tmp_path / "t.csv"
    assert main(["survey", str(manifest), "-o", str(out), "--workers", "1"]) == EXIT_SOME_FAILED
    assert "outside the manifest's folder" in read_table(out)["error"][0]
    argv = ["survey", str(manifest), "-o", str(out), "--workers", "1", "--allow-outside"]
    assert main(argv) == EXIT_OK
    assert read_table(out)["error"].isna().all()


def test_a_repeated_line_is_an_error_row_naming_both_lines(site):
    folder = site / "m"
    os.link(folder / "sub" / "a.csv", folder / "hard.csv")  # the same file, another name
    manifest = folder / "manifest.csv"
    manifest.write_text(
        "path,section,channel\n"
        "sub/a.csv,S,\n"  # line 2
        "./sub/a.csv,S,\n"  # 3: the same file, labels and channels
        "sub/../sub/a.csv,S,\n"  # 4: again
        "hard.csv,S,\n"  # 5: a hard link: the same file
        "sub/a.csv,T,\n"  # 6: another section: surveyed
        "sub/a.csv,S,elevation\n"  # 7: a chosen channel: another job, surveyed
    )
    table = rp.survey(manifest, workers=1, segment_length=SEGMENT_M)
    errors = table[table["error"].notna()]
    assert list(errors["error"]) == [
        f"{manifest}: line {n}: the same file, channels and labels as line 2; surveyed once, "
        "on line 2"
        for n in (3, 4, 5)
    ]
    surveyed = table[table["error"].isna()]
    # 200 m each: lines 2, 6 and 7 only, not 600 m more for the repeats
    assert len(surveyed) == 3 * 2
    assert (surveyed["end_m"] - surveyed["start_m"]).sum() == pytest.approx(600.0)


def test_an_error_row_quotes_only_the_offending_token_briefly(tmp_path):
    folder = tmp_path / "m"
    bad = folder / "bad.csv"
    folder.mkdir()
    long_token = "x" * 30 + "\x1b[31m" + SECRET * 5  # control characters, 90 characters
    bad.write_text(
        f"distance,elevation\n0,0\n0.25,0.001\n0.5,{long_token}\n0.75,{SECRET}\n1.0,0\n"
    )
    header = folder / "header.csv"
    header.write_text(f"distance,{'h' * 60}{SECRET}\n0,0\n")  # a long header cell
    manifest = _write_manifest(folder, [("bad.csv", "a"), ("header.csv", "b")])
    table = rp.survey(manifest, workers=1, segment_length=SEGMENT_M)
    first, second = table["error"]
    # the offending cell of line 4, cut to EXCERPT_CHARS and its controls made harmless;
    # the secret of line 5 (another line) is not quoted
    assert f"line 4: {clip(long_token)!r}" in first
    assert len(clip(long_token)) == EXCERPT_CHARS + 3
    assert "\x1b" not in first and SECRET not in first
    # the header cell a message names (the channel) is cut to the excerpt too
    assert SECRET not in second and "h" * EXCERPT_CHARS in second
    assert all(c.isprintable() for c in first + second)


def test_clip_cuts_and_sanitizes():
    assert clip("short") == "short"
    assert clip("a" * 41) == "a" * 40 + "..."
    assert clip("a\x1bb\nc\x00") == "a\u241bb\u240ac\u2400"  # the control pictures
    assert clip("x\ud8ffy\x85") == "x\ufffdy\ufffd"  # a lone surrogate, a C1 control
    assert repr(clip("\t")) == "'\u2409'"  # repr keeps them: no double escaping


def test_the_summary_counts_each_line_of_a_file_named_twice(site, capsys):
    # the same file on two lines, one of them failing (a channel it does not have), and
    # another file: 2 ok, 1 failed, of 3
    import json

    folder = site / "m"
    sine_road_csv(folder / "b.csv")
    manifest = folder / "manifest.csv"
    manifest.write_text(
        "path,section,channel\nsub/a.csv,S,\nsub/a.csv,T,nosuch\nb.csv,S,\n"
    )
    out = folder / "t.csv"
    argv = ["survey", str(manifest), "-o", str(out), "--workers", "1", "--json"]
    assert main(argv) == EXIT_SOME_FAILED
    document = json.loads(capsys.readouterr().out)
    assert (document["n_files"], document["n_ok"], document["n_failed"]) == (3, 2, 1)
    assert "nosuch" in document["failed"][0]["error"]
