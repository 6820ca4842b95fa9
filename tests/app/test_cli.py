"""The ``roadprofile`` command: tables, JSON, and one clear line for bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.app.cli import main


def test_analyze_without_paths_describes_the_bundled_passes(cli):
    code, out, err = cli("analyze")
    assert code == 0, err
    for label in (
        "pass_1",
        "pass_2",
        "pass_3",
        "average",
        "groups",
        "class",
        "IRI [m/km]",
        "Repeatability",
    ):
        assert label in out


def test_analyze_json_matches_the_library(cli):
    code, out, _ = cli("analyze", "--json")
    assert code == 0
    result = json.loads(out)
    passes = rp.datasets.walking_profiler()
    average = rp.detrend(rp.average(passes), "linear")
    expected = rp.describe(average)
    got = {row["label"]: row for row in result["profiles"]}["average"]
    assert got["n_samples"] == expected.n
    assert got["std_m"] == pytest.approx(expected.std, rel=1e-12)
    assert got["skewness"] == pytest.approx(expected.skewness, rel=1e-12)
    assert got["n_groups"] == expected.n_groups
    assert len(result["repeatability"]["pairs"]) == 3
    assert result["repeatability"]["repeatable"] is True


def test_analyze_reads_a_single_file(tmp_path, cli):
    x = np.arange(0, 60, 0.25)
    path = tmp_path / "road.csv"
    path.write_text(
        "distance_m,elevation_mm\n" + "".join(f"{d},{1000 * 0.002 * np.sin(d)}\n" for d in x)
    )
    code, out, err = cli("analyze", str(path), "--json")
    assert code == 0, err
    (stats,) = json.loads(out)["profiles"]
    assert stats["label"] == "road"
    assert stats["n_samples"] == x.size
    assert stats["peak_to_valley_m"] == pytest.approx(0.004, rel=0.01)


def test_missing_file_gives_one_line_on_stderr_and_nonzero_exit(tmp_path, cli):
    code, out, err = cli("analyze", str(tmp_path / "nope.csv"))
    assert code != 0
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert "nope.csv" in err


def test_bad_file_gives_no_traceback_from_the_installed_command(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("distance_m,elevation_m\n0,0.1\n0.25,abc\n0.5,0.2\n")
    proc = subprocess.run(
        [sys.executable, "-m", "roadprofile", "analyze", str(bad)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode != 0
    assert "Traceback" not in proc.stderr
    assert "bad.csv" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_synth_writes_a_road_of_the_requested_class(tmp_path, cli):
    out_file = tmp_path / "road.csv"
    code, out, err = cli(
        "synth",
        "--class",
        "B",
        "--length",
        "1000",
        "--dx",
        "0.05",
        "--seed",
        "1",
        "-o",
        str(out_file),
        "--json",
    )
    assert code == 0, err
    summary = json.loads(out)
    road = rp.read(out_file)
    assert road.n == summary["profile"]["n_samples"] == 20001
    assert road.dx == pytest.approx(0.05)
    assert rp.iso8608.classify(road) == "B"
    assert summary["synthesis"]["gd_n0_m3"] == pytest.approx(64e-6)


@pytest.mark.parametrize("suffix", [".erd", ".csv"])
def test_classify_and_iri_report_what_the_library_computes(tmp_path, cli, suffix):
    road = rp.synthesize("C", length=500, dx=0.1, seed=3)
    path = tmp_path / f"road{suffix}"
    rp.write(road, path)
    code, out, err = cli("classify", str(path), "--json")
    assert code == 0, err
    fit = json.loads(out)["files"][0]["iso8608"]
    expected = rp.iso8608.fit(rp.read(path))
    assert fit["road_class"] == expected.road_class == "C"
    assert fit["gd_n0_ci_low_m3"] < fit["gd_n0_m3"] < fit["gd_n0_ci_high_m3"]
    code, out, err = cli("iri", str(path), "--segment", "100", "--json")
    assert code == 0, err
    (entry,) = json.loads(out)["files"][0]["tracks"]
    assert entry["iri_m_per_km"] == pytest.approx(rp.iri(rp.read(path)), rel=1e-12)
    assert len(entry["iri_segments"]) == 5


def test_bad_class_letter_is_one_clear_line(tmp_path, cli):
    code, out, err = cli(
        "synth",
        "--class",
        "Q",
        "--length",
        "100",
        "--dx",
        "0.1",
        "-o",
        str(tmp_path / "x.csv"),
    )
    assert code != 0
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.csv").exists()


def test_ride_json_is_the_sweep_of_the_detrended_average(cli):
    from vehicle.halfcar import HalfCar
    from vehicle.sweep import sweep

    code, out, err = cli("ride", "--speeds", "20,120", "--json")
    assert code == 0, err
    result = json.loads(out)
    road = rp.detrend(rp.average(rp.datasets.walking_profiler()), "linear")
    expected = sweep(HalfCar(), road, (20, 120))
    rows = result["sweep"]
    assert [row["speed_kmh"] for row in rows] == [20, 120]
    for row, (_, want) in zip(rows, expected.iterrows(), strict=True):
        assert row["body_acc_rms_mps2"] == pytest.approx(want["body_acc_rms_mps2"], rel=1e-9)
        assert row["verdict"] == want["verdict"]
    assert result["car"]["m_kg"] == 2290


def test_ride_reads_car_parameters_from_json_and_toml(tmp_path, cli):
    (tmp_path / "car.json").write_text('{"m": 1500, "k1": 40000}')
    (tmp_path / "car.toml").write_text("m = 1500\nk1 = 40000\n")
    outputs = []
    for name in ("car.json", "car.toml"):
        code, out, err = cli(
            "ride",
            "--class",
            "B",
            "--length",
            "200",
            "--speeds",
            "60",
            "--car",
            str(tmp_path / name),
            "--json",
        )
        assert code == 0, err
        outputs.append(json.loads(out))
    assert outputs[0]["car"]["m_kg"] == outputs[1]["car"]["m_kg"] == 1500
    assert outputs[0]["sweep"] == outputs[1]["sweep"]


@pytest.mark.parametrize(
    ("content", "fragment"),
    [('{"m": -3}', "m:"), ('{"mass": 3}', "unknown car parameter"), ("{oops", "not valid JSON")],
)
def test_ride_rejects_bad_car_files_with_one_line(tmp_path, cli, content, fragment):
    path = tmp_path / "car.json"
    path.write_text(content)
    code, out, err = cli("ride", "--car", str(path))
    assert code != 0
    assert fragment in err
    assert len(err.strip().splitlines()) == 1


def test_ride_rejects_bad_speeds(cli):
    code, _, err = cli("ride", "--speeds", "20,fast")
    assert code != 0
    assert "--speeds" in err


def test_analyze_report_writes_the_html_and_says_where(tmp_path, cli):
    out = tmp_path / "survey.html"
    code, stdout, err = cli("analyze", "--report", str(out), "--speeds", "60")
    assert code == 0, err
    assert "Repeatability" in stdout and f"Report written to {out}" in stdout
    text = out.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and "Statistics of the elevations" in text
    code, stdout, err = cli("analyze", "--json", "--report", str(out), "--speeds", "60")
    assert code == 0, err
    assert json.loads(stdout)["report"] == str(out)


def test_analyze_reading_a_directory_stays_quiet_on_stderr_when_piped(tmp_path, cli):
    for k in (1, 2):
        road = rp.synthesize("B", length=60, dx=0.1, seed=7).segment(k * 0.5, 55 + k * 0.5)
        rp.write(road.derive(step="test", start=0.0), tmp_path / f"pass_{k}.csv")
    code, out, err = cli("analyze", str(tmp_path), "--json")
    assert code == 0, err
    assert err == ""  # no progress bar drawn into a pipe
    labels = [row["label"] for row in json.loads(out)["profiles"]]
    assert labels == ["pass_1", "pass_2", "average"]


def test_analyze_of_passes_too_short_for_iri_prints_a_table(tmp_path, cli):
    with pytest.warns(UserWarning, match="band"):
        road = rp.synthesize("C", length=12, dx=0.05, seed=4)
    paths = []
    for i, start in enumerate((0.0, 1.0)):
        path = tmp_path / f"short_{i}.csv"
        rp.write(road.segment(start, start + 10.0).derive(start=0.0, step="cut"), path)
        paths.append(str(path))
    code, out, err = cli("analyze", *paths)
    assert code == 0, err
    assert "Repeatability" in out
    assert "the IRI needs at least 11 m" in out  # a note, not a traceback
    assert err == ""


def test_analyze_resamples_irregular_input_with_dx(tmp_path, cli):
    x = np.sort(np.concatenate([[0.0, 30.0], np.random.default_rng(1).uniform(0, 30, 200)]))
    path = tmp_path / "irregular.csv"
    path.write_text("x,z\n" + "".join(f"{d},{0.001 * np.sin(d)}\n" for d in x))
    code, _, err = cli("analyze", str(path))
    assert code != 0 and "--dx" in err and "dx=" not in err
    code, out, err = cli("analyze", str(path), "--dx", "0.25", "--json")
    assert code == 0, err
    assert json.loads(out)["profiles"][0]["n_samples"] == 121


def test_binary_car_file_is_one_clear_line(tmp_path, cli):
    car = tmp_path / "car.json"
    car.write_bytes(bytes(range(256)))
    code, _, err = cli("ride", "--car", str(car))
    assert code != 0
    assert "car.json" in err and len(err.strip().splitlines()) == 1


def test_warnings_reach_the_user_as_one_line():
    # a 10 m synthetic road is too short for the ISO 8608 band: synthesize warns
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "roadprofile",
            "ride",
            "--class",
            "A",
            "--length",
            "10",
            "--speeds",
            "20",
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert lines, "expected the band warning"
    assert all(line.startswith("roadprofile: warning:") for line in lines), lines


def test_version_is_the_installed_distributions(capsys):
    from importlib.metadata import version

    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"roadprofile {version('roadprofile-lab')}"
