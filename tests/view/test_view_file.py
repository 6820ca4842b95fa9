"""The viewer's file without a browser: its size on 100 km, the min/max pyramid, bad input,
long runs (decimated, or refused at once), survey tables, and the packaged assets."""

from __future__ import annotations

import base64
import fnmatch
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.app.cli import main
from roadprofile.app.view import content
from roadprofile.app.view.pack import Grid, pack_grid
from roadprofile.unitsystem import M_PER_KM_PER_IN_PER_MI

ROOT = Path(__file__).resolve().parents[2]


def test_100_km_two_track_view_is_at_most_15_mb(long_run):
    path, samples = long_run
    size = path.stat().st_size
    raw_float64 = samples * 8
    print(f"100 km two-track: {size / 1e6:.2f} MB, raw float64 {raw_float64 / 1e6:.2f} MB")
    assert size <= 15e6


def _decode(text: str, dtype) -> np.ndarray:
    return np.frombuffer(base64.b64decode(text), dtype=dtype)


def test_every_level_of_the_pyramid_keeps_each_bins_extremes():
    rng = np.random.default_rng(3)
    n = 200_000
    series = (rng.standard_normal(n).cumsum(), rng.standard_normal(n))
    packed = pack_grid(Grid(10.0, 0.25, ("a", "b"), series))
    raw = [_decode(r, "<f4") + o for r, o in zip(packed["raw"], packed["offsets"], strict=True)]
    assert np.allclose(raw[0], series[0], atol=1e-3)  # float32 of the texture, not altitude
    assert len(packed["levels"]) >= 2
    for level in packed["levels"]:
        idx = _decode(level["idx"], "<u4").astype(int)
        assert (np.diff(idx) > 0).all()
        for k, values in enumerate(series):
            kept = _decode(level["y"][k], "<f4") + packed["offsets"][k]
            assert np.allclose(kept, values[idx], atol=1e-3)
            assert {values.argmin(), values.argmax()} <= set(idx.tolist())


def test_every_level_keeps_the_extremes_of_its_own_columns():
    # the columns the pyramid bins (roadprofile.decimation.envelope's rule over the index)
    rng = np.random.default_rng(5)
    n = 40_000
    values = rng.standard_normal(n)
    packed = pack_grid(Grid(0.0, 0.1, ("a",), (values,)))
    for level in packed["levels"]:
        idx = _decode(level["idx"], "<u4").astype(int)
        columns = -(-n // level["bin"])
        column = np.minimum((np.arange(n) * (columns / (n - 1))).astype(int), columns - 1)
        for c in range(0, columns, max(columns // 50, 1)):
            members = np.flatnonzero(column == c)
            assert members[values[members].argmin()] in idx
            assert members[values[members].argmax()] in idx


def test_unreadable_file_gives_the_readers_profile_error(tmp_path, capsys):
    bad = tmp_path / "broken.csv"
    bad.write_bytes(b"distance,elevation\n0,1\n0.25,abc\n\x00\xff\n")
    with pytest.raises(rp.ProfileError) as read_error:
        rp.read_channels(bad)
    with pytest.raises(rp.ProfileError) as view_error:
        rp.view(bad, tmp_path / "v.html")
    assert str(view_error.value) == str(read_error.value)
    assert str(bad) in str(view_error.value)
    assert not (tmp_path / "v.html").exists()
    assert main(["view", str(bad), "-o", str(tmp_path / "v.html")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(bad) in err[0]


def test_missing_file_is_a_profile_error(tmp_path):
    with pytest.raises(rp.ProfileError, match="no such file"):
        rp.view(tmp_path / "absent.erd")


def test_1000_km_is_refused_at_once_with_a_clear_message():
    road = rp.Profile(np.zeros(4_000_001), 0.25)  # 1,000 km at 0.25 m
    started = time.monotonic()
    with pytest.raises(rp.ProfileError, match="more than the 2,000,000 one view takes") as e:
        rp.view(road)
    assert time.monotonic() - started < 2.0
    assert "roadprofile survey" in str(e.value) and e.value.parameter == "sources"


def test_a_run_above_the_raw_cap_is_decimated_and_says_so(monkeypatch, viewer, tmp_path):
    monkeypatch.setattr(content, "MAX_RAW_SAMPLES", 10_000)
    road = rp.synthesize("B", length=2000.0, dx=0.25, seed=4)  # 8,001 samples, x2 with CIRI
    out = tmp_path / "decimated.html"
    rp.view(road, out)
    html = out.read_text(encoding="utf-8")
    assert '"raw": null' in html and "decimated: 15,972 samples" in html
    page = viewer().open(out)
    notice = page.locator("#rp-decimated").text_content()
    assert notice.startswith("decimated:") and "bins of 64 samples" in notice
    page.evaluate("rpView.setRange(1000, 1010)")  # drawn from the finest level, no error
    assert page.evaluate("rpView.plots[0].u.data[0].length") > 0


def test_the_page_loads_nothing_from_outside(bump_road, tmp_path):
    out = rp.view(bump_road, tmp_path / "v.html")
    html = out.read_text(encoding="utf-8")
    assert "<script src" not in html and "<link" not in html and "@import" not in html
    assert "Content-Security-Policy" in html and "default-src 'none'" in html


def _survey(tmp_path) -> Path:
    folder = tmp_path / "roads"
    folder.mkdir()
    for i, road_class in enumerate("ABC"):
        road = rp.synthesize(road_class, length=600.0, dx=0.25, seed=i)
        rp.write(road, folder / f"road{i}.csv")
    table = tmp_path / "segments.csv"
    assert main(["survey", str(folder), "--workers", "1", "-o", str(table)]) == 0
    return table


def test_survey_table_is_told_from_a_profile(tmp_path, capsys):
    from roadprofile.app.view.network import is_survey_table

    table = _survey(tmp_path)
    capsys.readouterr()
    assert is_survey_table(table)
    assert not is_survey_table(tmp_path / "roads" / "road0.csv")


def test_network_overview_in_the_browser(viewer, tmp_path, capsys):
    import pandas as pd

    table = _survey(tmp_path)
    out = tmp_path / "network.html"
    assert main(["view", str(table), "-o", str(out)]) == 0
    capsys.readouterr()
    rows = pd.read_csv(table)
    # the km per band, independently: FHWA's 95 and 170 in/mi
    in_per_mi = rows["iri_m_per_km"] / M_PER_KM_PER_IN_PER_MI
    km = (rows["end_m"] - rows["start_m"]) / 1000
    expected = {
        "good": km[in_per_mi < 95].sum(),
        "fair": km[(in_per_mi >= 95) & (in_per_mi <= 170)].sum(),
        "poor": km[in_per_mi > 170].sum(),
    }
    view = viewer()
    page = view.open(out)
    for band, value in expected.items():
        shown = page.locator(f"#rp-bands tr[data-band={band}] td.km").text_content()
        assert float(shown) == pytest.approx(value, abs=5e-4)
    assert page.locator(".strip").count() == 3
    # the worst segments: highest IRI first; a click on the header sorts the other way
    first = float(page.locator("#rp-worst tbody tr").first.locator("td").nth(4).text_content())
    assert first == pytest.approx(rows["iri_m_per_km"].max(), abs=5e-4)
    page.locator("#rp-worst th[data-col='4']").click()
    low = float(page.locator("#rp-worst tbody tr").first.locator("td").nth(4).text_content())
    assert low == pytest.approx(rows["iri_m_per_km"].min(), abs=5e-4)
    # a click on a strip shows that segment's numbers
    strip = page.locator(".strip canvas").nth(1)
    assert page.locator(".strip").nth(1).get_attribute("data-section").endswith("road1.csv")
    box = strip.bounding_box()
    page.mouse.click(box["x"] + box["width"] * 0.25, box["y"] + box["height"] / 2)
    segment = rows[(rows["source"].str.endswith("road1.csv")) & (rows["start_m"] == 100.0)]
    shown = page.locator("#rp-segment td[data-field='IRI [m/km]']").text_content()
    assert float(shown) == pytest.approx(float(segment["iri_m_per_km"].iloc[0]), abs=5e-4)


def test_the_view_assets_are_package_data():
    if sys.version_info >= (3, 11):
        import tomllib
    else:
        import tomli as tomllib
    patterns = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-data"
    ]["roadprofile"]
    package = ROOT / "src" / "roadprofile"
    needed = [
        *sorted((package / "app" / "view" / "static").iterdir()),
        *sorted((package / "app" / "view" / "vendor" / "uplot").iterdir()),
        package / "app" / "templates" / "view.html.j2",
    ]
    for path in needed:
        name = path.relative_to(package).as_posix()
        assert any(fnmatch.fnmatch(name, p) for p in patterns), f"{name} is not package data"


def _data(path) -> dict:
    from tests.view.test_report_link import page_data

    return page_data(path)


def test_passes_of_several_files_are_overlaid_on_one_axis(tmp_path, capsys):
    road = rp.synthesize("B", length=300.0, dx=0.25, seed=8)
    first, second = tmp_path / "pass1.csv", tmp_path / "pass2.csv"
    rp.write(road, first)
    rp.write(road.segment(road.start + 10.0, road.start + 290.0), second)  # 40 samples in
    out = tmp_path / "passes.html"
    assert main(["view", str(first), str(second), "-o", str(out)]) == 0
    data = _data(out)
    assert [s["name"] for s in data["series"]] == ["pass1 elevation", "pass2 elevation"]
    (grid,) = data["elevation"]  # one grid: the second pass sits 40 samples along
    assert grid["names"] == ["pass1 elevation", "pass2 elevation"]
    second_values = _decode(grid["raw"][1], "<f4") + grid["offsets"][1]
    assert np.isnan(second_values[:40]).all() and np.isnan(second_values[-40:]).all()
    assert np.allclose(second_values[40:-40], road.elevation[40:-40], atol=1e-5)


def test_exclusions_and_filled_gaps_are_shaded_stretches(tmp_path, capsys):
    out = tmp_path / "survey.html"
    survey = rp.datasets.two_track_path()
    argv = ["view", str(survey), "--missing", "-9999", "--gaps", "interpolate",
            "--exclude", "500-560:bridge <b>deck</b>", "-o", str(out)]
    assert main(argv) == 0
    data = _data(out)
    kinds = data["stretch_kinds"]
    rows = [dict(zip(("kind", "track", "start", "end", "detail"), r, strict=True))
            for r in data["stretches"]]
    excluded = [r for r in rows if kinds[r["kind"]] == "exclusion"]
    assert {(r["start"], r["end"], r["detail"]) for r in excluded} == {
        (500.0, 560.0, "bridge <b>deck</b>")
    }
    assert len(excluded) == 2  # on each track
    tracks = rp.read_channels(survey, missing=(-9999,), gaps="interpolate")
    gaps = sorted(
        (round(s, 4), round(e, 4)) for p in tracks.values() for s, e in p.meta["gaps"]
    )
    shown = sorted((r["start"], r["end"]) for r in rows if kinds[r["kind"]] == "gap")
    assert shown == gaps
    # the segments over the bridge are marked excluded, as roadprofile iri marks them
    segments = data["segments"][0]
    marked = [s for s, e in zip(segments["start"], segments["excluded"], strict=True) if e]
    assert marked == [500.0]


def test_open_hands_the_page_to_the_web_browser(tmp_path, monkeypatch, capsys, bump_road):
    import webbrowser

    opened = []
    monkeypatch.setattr(webbrowser, "open", opened.append)
    out = tmp_path / "v.html"
    assert main(["view", str(bump_road), "-o", str(out), "--open"]) == 0
    assert opened == [out.resolve().as_uri()]
    assert f"wrote {out}" in capsys.readouterr().out


@pytest.mark.parametrize(
    "option", [["--segment", "50"], ["--base-length", "10 m"], ["--threshold", "2 m/km"]]
)
def test_a_survey_tables_view_refuses_the_profiles_options(tmp_path, capsys, option):
    # its segments and IRI are the survey's: an option that would change them is an error,
    # not silently ignored
    table = _survey(tmp_path)
    capsys.readouterr()
    out = tmp_path / "network.html"
    assert main(["view", str(table), "-o", str(out), *option]) == 2
    err = capsys.readouterr().err
    assert f"{option[0]}: only used when profiles are read, not with a survey table" in err
    assert not out.exists()


def test_the_profiles_options_defaults_are_those_of_the_help(tmp_path, capsys):
    # without the options: a 100 m segment (0.1 mi with --units us), 25 ft, 160 in/mi, the
    # same page as with them given
    import roadprofile as rp

    road = tmp_path / "road.csv"
    rp.write(rp.synthesize("B", length=400.0, dx=0.25, seed=3), road)
    pages = []
    for extra in ([], ["--segment", "100 m", "--base-length", "25 ft", "--threshold",
                       "160 in/mi"]):
        out = tmp_path / f"v{len(pages)}.html"
        assert main(["view", str(road), "-o", str(out), "--title", "t", *extra]) == 0
        pages.append(out.read_text(encoding="utf-8"))
    capsys.readouterr()
    assert pages[0] == pages[1]
