"""``analyze`` and ``report`` with ``--exclude`` / ``--exclusions`` (issue 20 part 1).

The IRI intervals, the smoothness tables and the report mark the stretches left out; the
overall values are over the included length. The expected numbers come from another path
of the library: with the exclusion on interval boundaries, the IRI over the included length
is the mean of the IRIs of the intervals left in (each holds the same number of slope
samples), and the marks follow from the intervals' ends.
"""

import json

import numpy as np
import pytest

import roadprofile as rp

jsonschema = pytest.importorskip("jsonschema", reason="jsonschema is a test dependency")

from roadprofile.app import documents  # noqa: E402

DX = 0.25
LENGTH = 400.0  # the default IRI interval of 400 m is 50 m (8 intervals)
BRIDGE = (100.0, 150.0, "bridge")  # on the interval boundaries: the third interval
RAIL = (300.0, 310.0, "rail")


@pytest.fixture(scope="module")
def road_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("analysis_exclusions")
    road = rp.synthesize("C", length=LENGTH, dx=DX, seed=11, band=(0.011, 2.0))
    path = folder / "road.csv"
    rp.write(road, path)
    return folder, path, rp.read(path)


def _json(cli, *argv):
    code, out, err = cli(*argv, "--json")
    assert code == 0, err
    document = json.loads(out)
    jsonschema.validate(document, documents.schema())
    return document


def _mark(start, end, stretches):
    return "; ".join(r for s, e, r in stretches if start < e and s < end)


def test_analyze_marks_the_intervals_and_the_iri_is_over_the_included_length(cli, road_file):
    _, path, road = road_file
    doc = _json(cli, "analyze", path, "--detrend", "linear", "--exclude", "100-150:bridge")
    detrended = rp.detrend(road, "linear")
    plain = rp.iri(detrended, segment_length=50.0)  # no exclusions: the IRI of each interval
    assert len(plain) == 8
    segments = doc["road"]["iri_segments"]
    assert [s["excluded"] for s in segments] == ["", "", "bridge", "", "", "", "", ""]
    np.testing.assert_allclose([s["iri_m_per_km"] for s in segments], plain, rtol=1e-12)
    kept = np.delete(plain.to_numpy(), 2)
    assert doc["road"]["iri_m_per_km"] == pytest.approx(kept.mean(), rel=1e-9)
    assert doc["road"]["iri_m_per_km"] != pytest.approx(rp.iri(detrended), rel=1e-4)
    (profile,) = doc["profiles"]
    assert profile["iri_m_per_km"] == pytest.approx(kept.mean(), rel=1e-9)
    assert doc["exclusions"] == [{"start_m": 100.0, "end_m": 150.0, "reason": "bridge"}]
    assert any("overall values over the included 350 m of 400 m" in n for n in doc["notes"])


def test_analyze_text_names_the_excluded_intervals_and_the_included_length(cli, road_file):
    _, path, _ = road_file
    code, out, err = cli(
        "analyze", path, "--detrend", "linear", "--exclude", "100-150:bridge",
        "--exclude", "300-310:rail",
    )
    assert code == 0, err
    assert "IRI intervals overlapping an exclusion: 100-150 m (bridge), 300-350 m (rail)" in out
    assert "overall values over the included 340 m of 400 m" in out
    code, out, err = cli("analyze", path, "--detrend", "linear")
    assert code == 0 and "overlapping an exclusion" not in out and "included" not in out


def test_the_sidecar_gives_the_same_analysis(cli, road_file):
    folder, path, _ = road_file
    sidecar = folder / "leave-outs.csv"
    sidecar.write_text("start,end,reason\n100,150,bridge\n")
    by_csv = _json(cli, "analyze", path, "--detrend", "linear", "--exclusions", sidecar)
    by_option = _json(cli, "analyze", path, "--detrend", "linear", "--exclude", "100-150:bridge")
    assert by_csv["road"] == by_option["road"]
    assert by_csv["exclusions"] == by_option["exclusions"]


def test_several_passes_each_and_their_average_are_over_the_included_length(
    cli, road_file, tmp_path
):
    _, path, road = road_file
    noise = np.random.default_rng(2).normal(0.0, 2e-4, road.elevation.size)
    second = rp.Profile(road.elevation + noise, DX, road.start, "second")
    other = tmp_path / "second.csv"
    rp.write(second, other)
    doc = _json(
        cli, "analyze", path, other, "--detrend", "linear", "--exclude", "100-150:bridge"
    )
    for entry, source in zip(doc["profiles"][:2], (path, other), strict=True):
        # each pass over its included length: the mean of its intervals left in
        pass_segments = rp.iri(rp.detrend(rp.read(source), "linear"), segment_length=50.0)
        expected = np.delete(pass_segments.to_numpy(), 2).mean()
        assert entry["iri_m_per_km"] == pytest.approx(expected, rel=1e-9)
    average = doc["profiles"][2]
    assert average["role"] == "average"
    segments = doc["road"]["iri_segments"]
    assert [s["excluded"] for s in segments][:4] == ["", "", "bridge", ""]
    values = np.array([s["iri_m_per_km"] for s in segments])
    assert doc["road"]["iri_m_per_km"] == pytest.approx(np.delete(values, 2).mean(), rel=1e-9)


def test_report_marks_the_smoothness_and_the_continuous_iri(cli, road_file, tmp_path):
    _, path, _ = road_file
    html = tmp_path / "report.html"
    doc = _json(
        cli, "report", path, "-o", html, "--speeds", "60", "--detrend", "linear",
        "--exclude", "100-150:bridge", "--exclude", "300-310:rail",
    )
    stretches = [BRIDGE, RAIL]
    smooth = doc["smoothness"]
    assert smooth["exclusions"] == doc["exclusions"]
    (track,) = smooth["tracks"]
    for table in ("segments", "profile_index_segments", "must_grind", "localized_roughness"):
        for row in track[table]:
            assert row["excluded"] == _mark(row["start_m"], row["end_m"], stretches), table
    assert any(row["excluded"] for row in track["segments"])
    # each continuous-IRI value is marked when its window (m dx = 7.5 m) overlaps a stretch
    trace = smooth["continuous_iri"]
    half = 0.5 * round(7.62 / DX) * DX
    expected = [_mark(x - half, x + half, stretches) for x in trace["distance_m"]]
    assert trace["excluded"] == expected
    assert "bridge" in expected and "rail" in expected and "" in expected
    page = html.read_text()
    assert page.count("<th>excluded</th>") >= 4  # IRI, smoothness, PI, localized/bumps
    assert 'data-field="excluded" data-value="bridge"' in page
    assert "overall values over the included 340 m of 400 m" in page


def test_report_figures_shade_each_stretch_once(road_file, monkeypatch):
    from matplotlib.axes import Axes

    from roadprofile.app.analysis import analyze
    from roadprofile.app.report import figures

    _, _, road = road_file
    analysis = analyze(
        rp.exclude(road, [BRIDGE[:3], RAIL[:3]]), detrend="linear", ride=False,
        smoothness=True,
    )
    spans = []
    real = Axes.axvspan

    def spy(self, xmin, xmax, *args, **kwargs):
        spans.append((xmin, xmax, kwargs.get("label")))
        return real(self, xmin, xmax, *args, **kwargs)

    monkeypatch.setattr(Axes, "axvspan", spy)
    for make in (figures.passes_figure, figures.road_figure, figures.iri_figure):
        spans.clear()
        make(analysis)
        assert spans == [(100.0, 150.0, "excluded"), (300.0, 310.0, None)], make.__name__
    details = analysis.smoothness_details
    track = next(iter(analysis.smoothness.tracks.values()))
    spans.clear()
    figures.continuous_figure(
        analysis, details.continuous_iri, details.threshold_m_per_km, track.localized
    )
    shaded = [s for s in spans if s[2] == "excluded" or s[:2] == (300.0, 310.0)]
    assert shaded == [(100.0, 150.0, "excluded"), (300.0, 310.0, None)]
    assert len(spans) == len(track.localized) + 2


def test_a_stretch_outside_the_passes_is_refused_naming_the_option(cli, road_file):
    _, path, _ = road_file
    code, _, err = cli("analyze", path, "--exclude", "350-450:past the end")
    assert code == 2
    assert "--exclude:" in err and "350 to 450 m (past the end)" in err
    assert len(err.strip().splitlines()) == 1


# -- follow-ups: the summary's range, the figure captions, the wheel paths' table ------------
@pytest.fixture(scope="module")
def rough_bridge_file(tmp_path_factory):
    """The road of `road_file` with a 10 mm, 5 m sine over 110-140 m: the bridge's interval
    (100-150 m) is then by far the roughest, and the lowest interval lies elsewhere."""
    folder = tmp_path_factory.mktemp("rough_bridge")
    road = rp.synthesize("C", length=LENGTH, dx=DX, seed=11, band=(0.011, 2.0))
    x = road.distance
    bump = np.where((x >= 110.0) & (x < 140.0), 0.01 * np.sin(2 * np.pi * (x - 110.0) / 5.0), 0)
    path = folder / "rough.csv"
    rp.write(rp.Profile(road.elevation + bump, DX, road.start, "rough"), path)
    return path, rp.detrend(rp.read(path), "linear")


def _summary_iri(page: str) -> str:
    start = page.index("<th>IRI (ASTM E1926)</th>")
    return page[start : page.index("</tr>", start)]


def test_report_summary_range_is_over_the_intervals_left_in_and_says_so(
    cli, rough_bridge_file, tmp_path
):
    path, detrended = rough_bridge_file
    per_interval = rp.iri(detrended, segment_length=50.0).to_numpy()
    assert per_interval.argmax() == 2  # the bridge's interval is the roughest
    kept = np.delete(per_interval, 2)
    html = tmp_path / "report.html"
    code, _, err = cli(
        "report", path, "-o", html, "--speeds", "60", "--detrend", "linear",
        "--exclude", "100-150:bridge",
    )
    assert code == 0, err
    row = _summary_iri(html.read_text())
    expected = f"per 50 m overlapping no exclusion: {kept.min():.2f}–{kept.max():.2f} m/km"
    assert expected in row
    assert f"{per_interval.max():.2f}" not in row
    assert "overall values over the included 350 m of 400 m (excluded: 100 to 150 m" in row
    code, _, err = cli("report", path, "-o", html, "--speeds", "60", "--detrend", "linear")
    assert code == 0, err
    row = _summary_iri(html.read_text())
    whole = f"per 50 m: {per_interval.min():.2f}–{per_interval.max():.2f} m/km"
    assert whole in row and "exclusion" not in row and "included" not in row


def test_the_range_of_an_analysis_leaves_out_every_interval_an_exclusion_touches(road_file):
    from roadprofile.app.analysis import analyze

    _, _, road = road_file
    plain = rp.iri(rp.detrend(road, "linear"), segment_length=50.0).to_numpy()
    # 120-160 m reaches into the third and the fourth interval: both are left out
    analysis = analyze(rp.exclude(road, [(120.0, 160.0, "works")]), detrend="linear", ride=False)
    kept = np.delete(plain, [2, 3])
    assert analysis.iri_segment_range == pytest.approx((kept.min(), kept.max()), rel=1e-12)
    whole = analyze(road, detrend="linear", ride=False).iri_segment_range
    assert whole == pytest.approx((plain.min(), plain.max()), rel=1e-12)
    everything = analyze(
        rp.exclude(road, [(road.start, road.end, "all")]), detrend="linear", ride=False
    )
    assert everything.iri_segment_range is None


def _captions(page: str) -> dict:
    """Each figure's caption, by the figure's alt text."""
    import re

    found = re.findall(r'<img src="[^"]*" alt="([^"]*)"[^>]*><figcaption>(.*?)</figcaption>',
                       page, flags=re.S)
    return dict(found)


def test_report_distance_figures_say_the_grey_spans_are_the_exclusions(cli, road_file, tmp_path):
    _, path, _ = road_file
    html = tmp_path / "report.html"
    code, _, err = cli(
        "report", path, "-o", html, "--speeds", "60", "--detrend", "linear",
        "--exclude", "100-150:bridge", "--exclude", "300-310:rail",
    )
    assert code == 0, err
    captions = _captions(html.read_text())
    sentence = "Grey spans: the stretches excluded from the statistics (100–150 m, bridge; "
    sentence += "300–310 m, rail)."
    spanned = [alt for alt, text in captions.items() if text.rstrip().endswith(sentence)]
    # the passes, the road, the IRI per interval and the continuous IRI: along the distance
    assert len(spanned) == 4, captions
    assert any("continuous IRI" in captions[alt] for alt in spanned)
    assert any("Bars: the IRI of each interval" in captions[alt] for alt in spanned)
    assert any("The analysed profile." in captions[alt] for alt in spanned)
    others = [text for alt, text in captions.items() if alt not in spanned]
    assert others and not any("Grey spans" in text for text in others)
    code, _, err = cli("report", path, "-o", html, "--speeds", "60", "--detrend", "linear")
    assert code == 0, err
    assert "Grey spans" not in html.read_text()


def test_analyze_text_marks_the_wheel_paths_intervals_as_the_tables_do(cli, tmp_path):
    left = rp.synthesize("B", length=LENGTH, dx=DX, seed=3, band=(0.011, 2.0))
    right = rp.synthesize("B", length=LENGTH, dx=DX, seed=4, band=(0.011, 2.0))
    path = tmp_path / "paths.csv"
    rows = zip(left.distance, left.elevation, right.elevation, strict=True)
    path.write_text(
        "distance_m,LEFT_m,RIGHT_m\n" + "".join(f"{x:.4f},{a:.6e},{b:.6e}\n" for x, a, b in rows)
    )
    stretches = [(120.0, 160.0, "bridge"), (300.0, 310.0, "rail")]
    code, out, err = cli(
        "analyze", path, "--detrend", "linear", "--exclude", "120-160:bridge",
        "--exclude", "300-310:rail",
    )
    assert code == 0, err
    lines = out.splitlines()
    head = next(i for i, line in enumerate(lines) if line.startswith("Wheel paths LEFT / RIGHT"))
    assert lines[head + 1].split() == ["from", "[m]", "to", "[m]", "MRI", "[m/km]", "HRI",
                                       "[m/km]", "excluded"]
    table = lines[head + 2 : head + 2 + 8]
    marks = []
    for line in table:
        start, end, _, _, *reason = line.split()
        assert reason == ([_mark(float(start), float(end), stretches)] if reason else [])
        marks.append(" ".join(reason))
    assert marks == ["", "", "bridge", "bridge", "", "", "rail", ""]
    code, out, err = cli("analyze", path, "--detrend", "linear")
    assert code == 0, err
    assert "excluded" not in out


def test_analyze_iri_and_smoothness_mark_the_same_intervals_with_the_same_reasons(cli, road_file):
    _, path, _ = road_file
    stretches = [(120.0, 160.0, "bridge"), (300.0, 310.0, "rail")]
    options = ["--exclude", "120-160:bridge", "--exclude", "300-310:rail"]
    # the marks expected from the intervals' ends alone (touching is not overlapping)
    expected = {(a, a + 50.0): _mark(a, a + 50.0, stretches) for a in np.arange(0.0, 400.0, 50)}
    assert list(expected.values()) == ["", "", "bridge", "bridge", "", "", "rail", ""]
    code, out, err = cli("analyze", path, "--detrend", "linear", *options)
    assert code == 0, err
    (line,) = [x for x in out.splitlines() if x.startswith("IRI intervals overlapping")]
    listed = ", ".join(f"{a:g}-{b:g} m ({r})" for (a, b), r in expected.items() if r)
    assert line == f"IRI intervals overlapping an exclusion: {listed}"
    code, out, err = cli("iri", path, "--segment", "50m", *options)
    assert code == 0, err
    by_iri = {}
    for row in out.splitlines()[2:]:
        start, _, end, _, _, *rest = row.split()
        by_iri[(float(start), float(end))] = rest[1] if rest else ""
    assert by_iri == expected
    code, out, err = cli("smoothness", path, "--segment", "50m", *options, "--json")
    assert code == 0, err
    (track,) = json.loads(out)["files"][0]["tracks"]
    by_smoothness = {(s["start_m"], s["end_m"]): s["excluded"] for s in track["segments"]}
    assert by_smoothness == expected
    note = "overall values over the included 350 m of 400 m (excluded: 120 to 160 m (bridge)"
    for command in (["iri", path], ["smoothness", path], ["analyze", path, "--detrend", "linear"]):
        code, out, err = cli(*command, *options)
        assert code == 0 and note in out + err, command
