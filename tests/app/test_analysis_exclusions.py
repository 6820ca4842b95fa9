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
