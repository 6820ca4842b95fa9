"""Exclusions in the survey (issue 20 part 1): a manifest's ``exclusions`` and
``exclusions_file`` columns and ``survey --exclude`` leave stretches out; the segment rows
that overlap one are marked with its reason, and the summaries are over the included
length only."""

import json
import os

import numpy as np
import pandas as pd
import pytest

import roadprofile as rp
from roadprofile.app import documents
from roadprofile.app.cli import EXIT_BAD_INPUT, EXIT_OK, EXIT_SOME_FAILED
from roadprofile.survey.table import COLUMNS

from .roads import two_tracks

SEGMENT_M = 100.0
FT = 0.3048


_tracks = two_tracks


@pytest.fixture(scope="module")
def roads(tmp_path_factory):
    """Two two-track files, a.erd (500 m) and b.erd (400 m), and their tracks."""
    folder = tmp_path_factory.mktemp("roads")
    found = {}
    for name, length, seed in (("a.erd", 500.0, 1), ("b.erd", 400.0, 2)):
        rp.write(_tracks(length, seed), folder / name)
        found[name] = rp.read_channels(folder / name)
    return folder, found


def _manifest(folder, name, rows):
    path = folder / name
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


def _survey(source, **options):
    options.setdefault("segment_length", SEGMENT_M)
    options.setdefault("class_window", 400.0)
    options.setdefault("workers", 1)
    return rp.survey(source, **options)


def _weighted(iri: pd.Series) -> float:
    """The length-weighted mean of a per-segment IRI, by hand."""
    lengths = np.array([seg.length for seg in iri.index])
    return float(np.sum(iri.to_numpy() * lengths) / lengths.sum())


@pytest.fixture(scope="module")
def two_files(roads):
    """a.erd with a bridge from 150 to 250 m in its ``exclusions``; b.erd at chainage
    1000 m with a rail crossing from 300 to 400 m in a sidecar CSV."""
    folder, _ = roads
    (folder / "b_leave_outs.csv").write_text("start,end,reason\n300,400,rail crossing\n")
    path = _manifest(
        folder,
        "manifest.csv",
        {
            "path": ["a.erd", "b.erd"],
            "start_m": ["", "1000"],
            "exclusions": ["150-250:bridge", ""],
            "exclusions_file": ["", "b_leave_outs.csv"],
        },
    )
    return path, _survey(path)


def test_segments_overlapping_an_exclusion_are_marked_with_its_reason(two_files):
    _, table = two_files
    assert list(table.columns) == list(COLUMNS)
    assert table["error"].isna().all()
    a = table[table["source"] == "a.erd"]
    b = table[table["source"] == "b.erd"]
    for track in ("LEFT", "RIGHT"):
        rows = a[a["track"] == track]
        # [100, 200) and [200, 300) overlap 150-250; touching is not overlapping
        assert rows["excluded"].tolist() == [None, "bridge", "bridge", None, None]
        rows = b[b["track"] == track]
        # the stretch is in the file's own distances: 300-400 m is the table's 1300-1400
        assert rows["start_m"].tolist() == [1000.0, 1100.0, 1200.0, 1300.0]
        assert rows["excluded"].tolist() == [None, None, None, "rail crossing"]


def test_the_marks_are_the_library_marks_of_the_per_segment_iri(roads, two_files):
    _, table = two_files
    _, tracks = roads
    left = rp.exclude(tracks["a.erd"]["LEFT"], [(150.0, 250.0, "bridge")])
    marks = rp.exclusions.excluded(rp.iri(left, segment_length=SEGMENT_M))
    rows = table[(table["source"] == "a.erd") & (table["track"] == "LEFT")]
    assert rows["excluded"].fillna("").tolist() == marks.tolist()


def test_the_overall_iri_is_the_length_weighted_mean_of_the_included_segments(
    roads, two_files, cli
):
    path, _ = two_files
    folder, tracks = roads
    result = cli("survey", path, "--segment", "100", "--class-window", "400", "--workers", "1",
                 "-o", folder / "out.csv", "--json")
    assert result.code == EXIT_OK
    document = json.loads(result.out)
    import jsonschema

    jsonschema.validate(document, documents.schema())
    # by hand: the first track's (LEFT) IRI per segment, the overlapping ones left out
    a = rp.iri(tracks["a.erd"]["LEFT"], segment_length=SEGMENT_M)
    b = rp.iri(tracks["b.erd"]["LEFT"], segment_length=SEGMENT_M)
    a_kept, b_kept = a.iloc[[0, 3, 4]], b.iloc[[0, 1, 2]]
    overall = _weighted(pd.concat([a_kept, b_kept]))
    assert document["iri_m_per_km"] == pytest.approx(overall, rel=1e-12)
    assert document["n_segments"] == 9
    assert document["n_excluded"] == 3
    assert document["length_km"] == pytest.approx(0.9)
    assert document["excluded_length_km"] == pytest.approx(0.3)
    files = {f["source"]: f for f in document["files"]}
    assert files["a.erd"]["iri_m_per_km"] == pytest.approx(_weighted(a_kept), rel=1e-12)
    assert files["b.erd"]["iri_m_per_km"] == pytest.approx(_weighted(b_kept), rel=1e-12)
    assert files["a.erd"]["excluded_length_km"] == pytest.approx(0.2)
    assert files["b.erd"]["excluded_length_km"] == pytest.approx(0.1)
    # a stretch on segment bounds: the library's IRI over the included length, the same
    left_out = rp.exclude(tracks["b.erd"]["LEFT"], [(300.0, 400.0, "rail crossing")])
    assert files["b.erd"]["iri_m_per_km"] == pytest.approx(rp.iri(left_out), rel=1e-9)
    # km per class and the worst segments leave the excluded segments out too
    assert sum(c["length_km"] for c in document["classes"]) == pytest.approx(0.6)
    worst = {(w["source"], w["start_m"]) for w in document["worst"]}
    assert not worst & {("a.erd", 100.0), ("a.erd", 200.0), ("b.erd", 1300.0)}
    assert any("over the included length" in note for note in document["notes"])
    assert "over the included 0.600 km" in cli(
        "survey", path, "--segment", "100", "--class-window", "400", "--workers", "1",
        "-o", folder / "out.csv",
    ).out


@pytest.mark.parametrize(
    ("stretches", "words"),
    [
        ("100-200:a; 150-250:b", "150 to 250 m (b) overlaps 100 to 200 m (a)"),
        ("300-200:x", "300 to 200 m (x): the end must be after the start"),
        ("450-600:beyond", "450 to 600 m (beyond) is outside the profile (0 to 500 m)"),
        ("1200-:bridge", "'1200-:bridge'"),
        ("100-200:a; 1e9-:b", "'1e9-:b'"),
    ],
)
def test_a_bad_stretch_is_an_error_row_naming_the_line_and_the_other_file_is_surveyed(
    roads, stretches, words
):
    folder, _ = roads
    path = _manifest(folder, "bad.csv", {"path": ["b.erd", "a.erd"],
                                          "exclusions": ["", stretches]})
    table = _survey(path)
    a = table[table["source"] == "a.erd"]
    assert len(a) == 1
    error = a["error"].iloc[0]
    assert f"{path}: line 3: exclusions: " in error
    assert words in error
    b = table[table["source"] == "b.erd"]
    assert len(b) == 8 and b["error"].isna().all() and b["excluded"].isna().all()


def test_a_sidecar_outside_the_folder_or_missing_is_an_error_row(roads, tmp_path):
    folder, _ = roads
    outside = tmp_path / "leave_outs.csv"
    outside.write_text("start,end,reason\n100,200,bridge\n")
    path = _manifest(folder, "sidecars.csv", {
        "path": ["a.erd", "b.erd"],
        "exclusions_file": [str(outside), "no_such.csv"],
    })
    table = _survey(path)
    errors = table["error"].tolist()
    assert len(errors) == 2
    assert "line 2: exclusions_file:" in errors[0] and "outside the manifest's folder" in errors[0]
    assert "line 3: exclusions_file: cannot read" in errors[1]
    marked = _survey(path, allow_outside=True)
    rows = marked[(marked["source"] == "a.erd") & (marked["track"] == "LEFT")]
    assert rows["excluded"].tolist() == [None, "bridge", None, None, None]


def test_a_bad_sidecar_line_is_named(roads):
    folder, _ = roads
    (folder / "bad_side.csv").write_text("start,end,reason\n100,200,bridge\n3oo,400,x\n")
    path = _manifest(folder, "bad_side_manifest.csv",
                     {"path": ["a.erd"], "exclusions_file": ["bad_side.csv"]})
    (error,) = _survey(path)["error"].tolist()
    assert "line 2: exclusions_file:" in error and "bad_side.csv line 3: start '3oo'" in error


def test_the_same_road_with_and_without_exclusions_differs_only_in_marks_and_overall(roads):
    folder, _ = roads
    stretches = [(150.0, 250.0, "bridge")]
    bare = _survey(folder / "a.erd")
    left_out = _survey(folder / "a.erd", exclusions=stretches)
    assert bare["excluded"].isna().all()
    assert left_out["excluded"].notna().sum() == 4  # two segments of both tracks
    others = [c for c in COLUMNS if c != "excluded"]
    pd.testing.assert_frame_equal(left_out[others], bare[others])
    options = {"output": "-", "segment_length": SEGMENT_M, "class_window": 400.0}
    before = documents.survey_document(bare, **options)
    after = documents.survey_document(left_out, **options)
    changed = {k for k in before if before[k] != after[k]}
    assert changed <= {"notes", "n_excluded", "excluded_length_km", "iri_m_per_km",
                       "classes", "worst", "files"}
    assert {"n_excluded", "excluded_length_km", "iri_m_per_km", "files"} <= changed
    assert before["iri_m_per_km"] == pytest.approx(
        _weighted(rp.iri(rp.read_channels(folder / "a.erd")["LEFT"], segment_length=100.0))
    )


def test_exclusions_for_every_file_are_checked_before_any_is_read(roads):
    folder, _ = roads
    with pytest.raises(rp.ProfileError, match="exclusions: 150 to 250 m .y. overlaps") as info:
        _survey(folder / "a.erd", exclusions=[(100.0, 200.0, "x"), (150.0, 250.0, "y")])
    assert info.value.parameter == "exclusions"


def test_survey_exclude_applies_to_every_file(roads, cli, tmp_path):
    folder, _ = roads
    out = tmp_path / "t.csv"
    argv = ["survey", folder / "a.erd", folder / "b.erd", "--segment", "100",
            "--workers", "1", "-o", out]
    assert cli(*argv, "--exclude", "50-60:culvert").code == EXIT_OK
    table = pd.read_csv(out, keep_default_na=False)
    assert set(table.loc[table["start_m"] == 0.0, "excluded"]) == {"culvert"}
    assert set(table.loc[table["start_m"] != 0.0, "excluded"]) == {""}
    # outside the shorter file: that file's error row, the other surveyed
    result = cli(*argv, "--exclude", "420-450:bridge")
    assert result.code == EXIT_SOME_FAILED
    table = pd.read_csv(out, keep_default_na=False)
    b = table[table["source"] == str(folder / "b.erd")]
    assert len(b) == 1 and "420 to 450 m (bridge) is outside the profile" in b["error"].iloc[0]
    assert (table["excluded"] == "bridge").sum() == 2  # a.erd's [400, 500) of both tracks
    result = cli(*argv, "--exclude", "100-200:a", "--exclude", "150-160:b")
    assert result.code == EXIT_BAD_INPUT
    assert "--exclude: 150 to 160 m (b) overlaps 100 to 200 m (a)" in result.err
    assert not out.exists() or "overlaps" not in out.read_text()


def test_manifest_lengths_take_units_and_bare_numbers_follow_the_unit_system(roads):
    folder, _ = roads
    path = _manifest(folder, "units.csv", {"path": ["a.erd"],
                                            "exclusions": [f"{150 / FT!r}-0.25km:bridge"]})
    table = _survey(path, units="us")
    rows = table[table["track"] == "LEFT"]
    assert rows["excluded"].tolist() == [None, "bridge", "bridge", None, None]


def test_a_dask_cluster_gives_the_same_marked_table(two_files):
    distributed = pytest.importorskip("distributed")  # in the test extra: never skipped in CI
    path, alone = two_files
    environ = dict(os.environ)
    try:
        cluster = distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
            host="127.0.0.1",
        )
    finally:
        os.environ.clear()  # the nanny sets its worker variables in this process too
        os.environ.update(environ)
    with cluster, distributed.Client(cluster) as client:
        table = _survey(path, executor=client, workers=None)
    pd.testing.assert_frame_equal(table, alone)
    assert table["excluded"].notna().sum() == 6


def test_the_us_summary_validates_and_gives_the_included_iri_in_in_per_mi(cli, roads):
    folder, _ = roads
    # lengths with their units: the same stretches in either unit system (a bare number
    # would be in feet with --units us, as in every length option and sidecar)
    (folder / "b_leave_outs_m.csv").write_text("start_m,end_m,reason\n300,400,rail\n")
    path = _manifest(folder, "manifest_units.csv", {
        "path": ["a.erd", "b.erd"],
        "start_m": ["", "1000"],
        "exclusions": ["150m-250m:bridge", ""],
        "exclusions_file": ["", "b_leave_outs_m.csv"],
    })
    table = _survey(path)
    assert table["excluded"].notna().sum() == 6
    result = cli("survey", path, "--segment", "100m", "--class-window", "400m", "--workers",
                 "1", "--units", "us", "-o", folder / "us.csv", "--json")
    assert result.code == EXIT_OK
    document = json.loads(result.out)
    import jsonschema

    jsonschema.validate(document, documents.schema())
    si = documents.survey_document(table, output="-", segment_length=100.0,
                                   class_window=400.0)
    assert document["iri_in_per_mi"] == pytest.approx(si["iri_m_per_km"] * 63.36, rel=1e-12)
    assert document["excluded_length_mi"] == pytest.approx(300.0 / 1609.344, rel=1e-12)
    assert [f["excluded_length_mi"] for f in document["files"]] == pytest.approx(
        [200.0 / 1609.344, 100.0 / 1609.344], rel=1e-12
    )


def test_resume_keeps_the_marks_of_the_parts(two_files, tmp_path):
    path, alone = two_files
    parts = tmp_path / "parts"
    first = _survey(path, parts=parts)
    assert len(list(parts.glob("*.json"))) == 2
    pd.testing.assert_frame_equal(_survey(path, parts=parts), first)  # from the parts
    pd.testing.assert_frame_equal(first, alone)
