"""rp.survey and `roadprofile survey`: a row per file, track and segment, the same table on
every executor, error rows, resume from parts, no partial output, and bad input refused."""

import json
import os
import warnings
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import roadprofile as rp
from roadprofile.app import documents
from roadprofile.app.cli import EXIT_BAD_INPUT, EXIT_OK, EXIT_SOME_FAILED, main
from roadprofile.spectrum import welch_at_once
from roadprofile.survey import executors
from roadprofile.survey.executors import DASK_WORKER_CONFIG
from roadprofile.survey.table import COLUMNS, TEXT_COLUMNS, read_table, unpack
from roadprofile.survey.work import survey_file, survey_files

from .roads import two_tracks

SEGMENT_M = 100.0
WINDOW_M = 400.0
LENGTHS_M = (300.0, 420.0, 500.0)


tracks = two_tracks


@pytest.fixture(scope="module")
def network(tmp_path_factory):
    folder = tmp_path_factory.mktemp("network")
    (folder / "east").mkdir()
    paths = [folder / "a1.erd", folder / "a2.erd", folder / "east" / "b1.erd"]
    for path, length, seed in zip(paths, LENGTHS_M, (1, 2, 3), strict=True):
        rp.write(tracks(length, seed), path)
    return folder, paths


def run(**options):
    options.setdefault("segment_length", SEGMENT_M)
    options.setdefault("class_window", WINDOW_M)
    return options


def test_the_table_is_iri_mri_hri_of_each_file_per_segment(network):
    folder, paths = network
    table = rp.survey(folder, workers=1, **run())
    assert list(table.columns) == list(COLUMNS)
    assert list(dict.fromkeys(table["source"])) == [str(p) for p in paths]
    for path in paths:
        channels = rp.read_channels(path)
        left, right = channels["LEFT"], channels["RIGHT"]
        rows = table[table["source"] == str(path)]
        for name, profile in channels.items():
            mine = rows[rows["track"] == name]
            iri = rp.iri(profile, segment_length=SEGMENT_M)
            np.testing.assert_array_equal(mine["iri_m_per_km"], iri.to_numpy())
            np.testing.assert_array_equal(mine["start_m"], iri.index.left)
            np.testing.assert_array_equal(mine["end_m"], iri.index.right)
            rn = rp.ride_number(profile, segment_length=SEGMENT_M)
            np.testing.assert_array_equal(mine["ride_number"], rn.to_numpy())
            mri = rp.mri(left, right, segment_length=SEGMENT_M)
            hri = rp.hri(left, right, segment_length=SEGMENT_M)
            np.testing.assert_array_equal(mine["mri_m_per_km"], mri.to_numpy())
            np.testing.assert_array_equal(mine["hri_m_per_km"], hri.to_numpy())
            assert (mine["filled_m"] == 0).all() and mine["error"].isna().all()
    assert set(table["track"]) == {"LEFT", "RIGHT"}


def test_each_segment_gets_the_iso8608_fit_of_the_window_holding_its_middle(network):
    folder, paths = network
    table = rp.survey(paths[1], workers=1, **run())
    profile = rp.read_channels(paths[1])["LEFT"]
    # 420 m / 400 m rounds to one window: the 20 m rest joins it
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with welch_at_once():  # the survey's spectra (scipy's within 1e-12)
            whole = rp.iso8608.fit(profile.segment(profile.start, profile.end))
        scipy_whole = rp.iso8608.fit(profile.segment(profile.start, profile.end))
    left = table[table["track"] == "LEFT"]
    assert (left["gd_n0_m3"] == whole.gd_n0).all()
    assert whole.gd_n0 == pytest.approx(scipy_whole.gd_n0, rel=1e-12, abs=0)
    assert (left["iso8608_class"] == whole.road_class).all() and (left["w"] == 2.0).all()
    table = rp.survey(paths[2], workers=1, **run(class_window=220.0))  # 500 m: 0-220, 220-500
    profile = rp.read_channels(paths[2])["RIGHT"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with welch_at_once():
            fits = [rp.iso8608.fit(profile.segment(a, b)) for a, b in ((0, 220), (220, 500))]
    right = table[table["track"] == "RIGHT"]
    middles = 0.5 * (right["start_m"] + right["end_m"])
    expected = [fits[0 if m < 220 else 1].gd_n0 for m in middles]
    np.testing.assert_array_equal(right["gd_n0_m3"], expected)


def test_the_process_pool_gives_exactly_the_in_process_table(network):
    folder, _ = network
    alone = rp.survey(folder, workers=1, **run())
    pd.testing.assert_frame_equal(rp.survey(folder, workers=2, **run()), alone)
    with ThreadPoolExecutor(2) as executor:
        pd.testing.assert_frame_equal(rp.survey(folder, executor=executor, **run()), alone)


def test_a_dask_local_cluster_gives_exactly_the_same_table(network):
    distributed = pytest.importorskip("distributed")  # in the test extra: never skipped in CI
    import dask

    folder, _ = network
    alone = rp.survey(folder, workers=1, **run())
    environ = dict(os.environ)
    try:
        # the settings the docs and the benchmark give a survey's workers
        with dask.config.set(DASK_WORKER_CONFIG):
            cluster = distributed.LocalCluster(
                n_workers=2,
                threads_per_worker=1,
                processes=True,  # real worker processes: the work is shipped by path
                dashboard_address=None,
                host="127.0.0.1",
            )
    finally:
        os.environ.clear()  # the nanny sets its worker variables in this process too
        os.environ.update(environ)
    with cluster, distributed.Client(cluster) as client:
        seen = client.run(
            lambda: (
                dask.config.get("distributed.worker.profile.enabled"),
                dask.config.get("distributed.admin.tick.interval"),
                os.environ.get("MALLOC_TRIM_THRESHOLD_"),
            )
        )
        pd.testing.assert_frame_equal(rp.survey(folder, executor=client, **run()), alone)
    assert list(seen.values()) == [(False, "500ms", environ.get("MALLOC_TRIM_THRESHOLD_"))] * 2


def test_the_dask_worker_settings_are_keys_dask_knows():
    dask = pytest.importorskip("dask")
    pytest.importorskip("distributed")  # its defaults hold the worker and nanny keys
    missing = object()
    # dask ignores a misspelt key without a word: each must be one of its defaults
    unknown = [key for key in DASK_WORKER_CONFIG if dask.config.get(key, missing) is missing]
    assert unknown == []
    assert DASK_WORKER_CONFIG["distributed.worker.profile.enabled"] is False


def test_a_bad_file_is_an_error_row_and_the_others_are_surveyed(network, tmp_path):
    _, paths = network
    bad = tmp_path / "bad.erd"
    bad.write_text("not an ERD file\n")
    table = rp.survey([paths[0], bad, paths[1]], workers=2, **run())
    error = table[table["error"].notna()]
    assert list(error["source"]) == [str(bad)]
    # the source column names the file; the error says what is wrong, without the path again
    assert "bad.erd" not in error["error"].iloc[0] and "ERD" in error["error"].iloc[0]
    assert error[["track", "iso8608_class"]].isna().all(axis=None)
    assert error.drop(columns=list(TEXT_COLUMNS)).isna().all(axis=None)
    good = rp.survey([paths[0], paths[1]], workers=1, **run())
    pd.testing.assert_frame_equal(table[table["error"].isna()].reset_index(drop=True), good)


class Counting(Executor):
    """In this thread, counting the files submitted (and failing after `fail_after`)."""

    def __init__(self, fail_after=None):
        self.submitted, self.fail_after = [], fail_after

    def submit(self, fn, /, *args, **kwargs):
        if self.fail_after is not None and len(self.submitted) >= self.fail_after:
            raise KeyboardInterrupt  # as Ctrl-C in the middle of a survey
        self.submitted.append(args[0])
        future = Future()
        future.set_result(fn(*args, **kwargs))
        return future


def test_resume_recomputes_only_the_files_without_a_part(network, tmp_path):
    folder, paths = network
    parts = tmp_path / "parts"
    first = rp.survey(folder, workers=1, parts=parts, **run())
    made = sorted(parts.iterdir())
    assert len(made) == 3
    made[1].unlink()
    counting = Counting()
    again = rp.survey(folder, executor=counting, parts=parts, **run())
    assert len(counting.submitted) == 1
    pd.testing.assert_frame_equal(again, first)
    untouched = Counting()
    pd.testing.assert_frame_equal(rp.survey(folder, executor=untouched, parts=parts, **run()),
                                  first)
    assert untouched.submitted == []


def test_a_part_gives_back_every_bit_of_its_rows(network, tmp_path):
    folder, _ = network
    parts = tmp_path / "parts"
    first = rp.survey(folder, workers=1, parts=parts, **run())
    again = rp.survey(folder, executor=Counting(), parts=parts, **run())
    pd.testing.assert_frame_equal(again, first, check_exact=True)
    assert sorted(p.suffix for p in parts.iterdir()) == [".json"] * 3


def test_a_spoilt_part_is_no_part_and_its_file_is_surveyed_again(network, tmp_path):
    folder, _ = network
    parts = tmp_path / "parts"
    first = rp.survey(folder, workers=1, parts=parts, **run())
    made = sorted(parts.iterdir())
    made[0].write_bytes(made[0].read_bytes()[:100])  # cut, as by a power cut
    made[1].write_text('{"columns": ["source"], "rows": []}')  # another table's
    counting = Counting()
    again = rp.survey(folder, executor=counting, parts=parts, **run())
    assert len(counting.submitted) == 2
    pd.testing.assert_frame_equal(again, first, check_exact=True)


def test_the_text_columns_of_blocks_are_their_cells_one_by_one():
    """`frame_blocks` makes a block's column that repeats one text (a file's source) once:
    the same cells as `table_text` of each, with None, NaN, text that is not UTF-8 and
    columns that change within a block."""
    from roadprofile.survey.table import Block, frame_blocks, table_text

    columns = {
        "source": [["a.erd"] * 3, ["b\udcff.erd"] * 2, ["a.erd"], []],
        "track": [["LEFT", "LEFT", "RIGHT"], ["LEFT", None], [None], []],
        "iso8608_class": [[None] * 3, ["B", "B"], [float("nan")], []],
        "error": [[None, None, None], [None, "bad"], ["x\udcfe"], []],
    }
    found = []
    for k in range(4):
        count = len(columns["source"][k])
        block = {c: [None] * count if c in TEXT_COLUMNS else np.zeros(count) for c in COLUMNS}
        block.update({c: values[k] for c, values in columns.items()})
        found.append(Block(count, block))
    table = frame_blocks(found)
    for column, values in columns.items():
        cells = [v for block in values for v in block]
        expected = [None if v is None or v != v else table_text(v) for v in cells]
        assert table[column].tolist() == expected
    assert table["source"].tolist()[3] == table_text("b\udcff.erd") == "b\\xff.erd"


def test_a_part_keeps_odd_floats_and_refuses_what_is_not_one_of_its_format(tmp_path):
    from roadprofile.survey.table import Block, frame, frame_blocks, read_part, write_part

    odd = [0.1, -0.0, 5e-324, 1.7976931348623157e308, float("nan"), 1 / 3]
    rows = []
    for i, value in enumerate(odd):
        row = {c: (None if c in TEXT_COLUMNS else value) for c in COLUMNS}
        row.update(source="r\udcff.erd", track="LEFT", iso8608_class="B" if i else None)
        rows.append(row)
    path = tmp_path / "part.json"
    write_part(path, rows)
    back = frame_blocks([read_part(path)])
    pd.testing.assert_frame_equal(back, frame(rows), check_exact=True)
    write_part(path, Block.of(rows))  # a block writes the same part as its rows
    assert frame_blocks([read_part(path)]).equals(back)
    assert np.signbit(back["iri_m_per_km"].to_numpy()[1])  # -0.0 stays -0.0
    document = json.loads(path.read_text())
    document["numbers"] = document["numbers"][:-8]  # bytes missing
    path.write_text(json.dumps(document))
    assert read_part(path) is None
    legacy = {"columns": list(COLUMNS), "rows": [[row[c] for c in COLUMNS] for row in rows]}
    path.write_text(json.dumps(legacy))  # the format of earlier versions: surveyed again
    assert read_part(path) is None


def test_a_part_is_of_its_options_so_other_options_recompute(network, tmp_path):
    folder, _ = network
    parts = tmp_path / "parts"
    rp.survey(folder, workers=1, parts=parts, **run())
    counting = Counting()
    rp.survey(folder, executor=counting, parts=parts, **run(segment_length=50.0))
    assert len(counting.submitted) == 3


def test_an_interrupted_command_leaves_no_output_and_resume_finishes(network, tmp_path,
                                                                      monkeypatch, capsys):
    folder, paths = network
    output = tmp_path / "segments.csv"
    calls = []
    real = survey_file

    def interrupted(path, options):
        calls.append(path)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(path, options)

    monkeypatch.setattr(executors, "survey_file", interrupted)  # where the executor finds it
    argv = ["survey", str(folder), "-o", str(output), "--workers", "1",
            "--segment", "100", "--class-window", "400"]
    assert main(argv) == 130  # Ctrl-C: one line, the status a shell gives SIGINT
    assert capsys.readouterr().err.endswith(
        "interrupted after 2 file(s); run it again with --resume to go on from there\n"
    )
    assert not output.exists()
    parts = tmp_path / ".segments.csv.parts"
    assert len(list(parts.iterdir())) == 2
    calls.clear()
    assert main([*argv, "--resume"]) == EXIT_OK
    assert calls == [str(paths[2])]
    assert not parts.exists()
    table = pd.read_csv(output)
    monkeypatch.undo()
    expected = rp.survey(folder, workers=1, **run())
    np.testing.assert_array_equal(table["iri_m_per_km"], expected["iri_m_per_km"])


def test_an_executor_failing_midway_leaves_no_output(network, tmp_path, monkeypatch):
    folder, _ = network
    output = tmp_path / "segments.parquet"
    monkeypatch.setattr(executors, "new_pool", lambda workers: Counting(2))
    code = main(["survey", str(folder), "-o", str(output), "--workers", "2"])
    assert code == 130 and not output.exists()
    assert [p.name for p in tmp_path.iterdir()] == [".segments.parquet.parts"]


def test_a_manifest_resolves_relative_paths_and_adds_the_chainage(network, tmp_path):
    folder, paths = network
    manifest = folder / "manifest.csv"
    manifest.write_text(
        "path,section,lane,direction,start_m,channel\n"
        "a1.erd,S1,1,north,1000,LEFT\n"
        "east/b1.erd,S2,2,south,,\n"
    )
    table = rp.survey(manifest, workers=1, **run())
    one = table[table["source"] == "a1.erd"]
    assert set(one["track"]) == {"LEFT"} and set(one["section"]) == {"S1"}
    assert set(one["lane"]) == {"1"} and set(one["direction"]) == {"north"}
    iri = rp.iri(rp.read_channels(paths[0])["LEFT"], segment_length=SEGMENT_M)
    np.testing.assert_array_equal(one["start_m"], 1000.0 + iri.index.left)
    np.testing.assert_array_equal(one["iri_m_per_km"], iri.to_numpy())
    assert one["mri_m_per_km"].isna().all()  # one track: no pair
    two = table[table["source"] == "east/b1.erd"]
    assert set(two["track"]) == {"LEFT", "RIGHT"} and two["start_m"].min() == 0.0
    manifest.unlink()


def test_the_command_writes_parquet_and_a_summary_in_the_one_schema(network, tmp_path, capsys):
    jsonschema = pytest.importorskip("jsonschema")
    folder, _ = network
    bad = tmp_path / "in" / "bad.erd"
    bad.parent.mkdir()
    bad.write_text("nonsense\n")
    output = tmp_path / "segments.parquet"
    code = main(["survey", str(folder), str(bad), "-o", str(output), "--workers", "1",
                 "--class-window", "400", "--json"])
    document = json.loads(capsys.readouterr().out)
    assert code == EXIT_SOME_FAILED
    jsonschema.validate(document, documents.schema())
    assert document["command"] == "survey" and document["n_failed"] == 1
    assert document["n_ok"] == 3 and document["warnings"][0].startswith(str(bad))
    assert document["length_km"] == pytest.approx(sum(LENGTHS_M) / 1000, abs=1e-3)
    expected = rp.survey([folder, bad], workers=1, **run())
    pd.testing.assert_frame_equal(read_table(output), expected)
    worst = max(document["worst"], key=lambda w: w["iri_m_per_km"])
    assert worst["iri_m_per_km"] == expected["iri_m_per_km"].max()
    assert not (tmp_path / ".segments.parquet.parts").exists()


@pytest.mark.parametrize(
    "case, words",
    [
        ("missing", "no such file or directory"),
        ("empty", "no profile files"),
        ("no path column", "'path' column"),
        ("glob", "no files match"),
        ("workers 0", "--workers"),
        ("scheduler", "cannot reach the dask scheduler"),
    ],
)
def test_bad_input_is_one_line_naming_it_and_exit_2(network, tmp_path, capsys, case, words):
    folder, _ = network
    (tmp_path / "empty").mkdir()
    (tmp_path / "notes.txt.bak").write_text("x")
    (tmp_path / "m1").mkdir()
    (tmp_path / "m1" / "manifest.csv").write_text("file,section\na1.erd,S1\n")
    sources = {
        "missing": [str(tmp_path / "nothere")],
        "empty": [str(tmp_path / "empty")],
        "no path column": [str(tmp_path / "m1" / "manifest.csv")],
        "glob": [str(tmp_path / "*.erd")],
        "workers 0": [str(folder), "--workers", "0"],
        # a port nobody listens on: refused at once, never a hang
        "scheduler": [str(folder), "--scheduler", "tcp://127.0.0.1:9"],
    }[case]
    output = tmp_path / "out.csv"
    assert main(["survey", *sources, "-o", str(output)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err
    assert not output.exists()


def test_the_library_refuses_zero_workers_and_names_the_keyword(network):
    with pytest.raises(rp.ProfileError, match="workers"):
        rp.survey(network[0], workers=0)


def test_survey_file_is_the_unit_of_work_a_path_in_rows_out(network):
    _, paths = network
    rows = survey_file(str(paths[0]), run(read_options={}))
    assert {row["track"] for row in rows} == {"LEFT", "RIGHT"}
    assert all(row["error"] is None for row in rows)
    assert os.fspath(paths[0]) == rows[0]["source"]
    assert isinstance(Path(rows[0]["source"]), Path)


def test_a_batch_travels_by_column_and_unpacks_to_the_same_rows(network, tmp_path):
    _, paths = network
    bad = tmp_path / "bad.erd"
    bad.write_text("not an ERD file\n")
    tasks = [(str(p), run(read_options={}, source=str(p))) for p in (paths[0], bad, paths[2])]
    packed = survey_files(tasks)
    # what travels: arrays and lists, not a dict per row
    assert packed["rows_per_file"] == [len(survey_file(*task)) for task in tasks]
    assert all(isinstance(packed[c], np.ndarray) for c in COLUMNS if c not in TEXT_COLUMNS)
    back = unpack(packed)
    assert [len(rows) for rows in back] == packed["rows_per_file"]
    for task, rows in zip(tasks, back, strict=True):
        expected = survey_file(*task)
        for mine, theirs in zip(rows, expected, strict=True):
            for column in COLUMNS:
                value = theirs.get(column)
                if column in TEXT_COLUMNS:
                    assert mine[column] == value
                elif value is None or np.isnan(value):
                    assert np.isnan(mine[column])
                else:
                    assert mine[column] == value and type(mine[column]) is float


def test_the_parts_folder_is_swept_once_not_once_per_part(network, tmp_path, monkeypatch):
    # issue 19, goal 6: a sweep per part read the whole folder for each file (time
    # quadratic in the files); the survey sweeps once, as it opens the folder
    import subprocess
    import sys

    from roadprofile.io import atomic

    folder, paths = network
    parts = tmp_path / "parts"
    parts.mkdir()
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()  # its pid: a writer that is dead
    stale = parts / f".rp-{child.pid}-{atomic.host_id()}-0123abcd.x.json.tmp"
    stale.write_text("partial")
    scans = []
    real = os.scandir
    monkeypatch.setattr(atomic.os, "scandir", lambda d: scans.append(str(d)) or real(d))
    table = rp.survey(folder, workers=1, parts=parts, **run())
    assert not stale.exists()  # the killed writer's file, swept
    assert scans.count(str(parts)) == 1  # once, for every part written there
    assert len(list(parts.iterdir())) == len(paths) == table["source"].nunique()
