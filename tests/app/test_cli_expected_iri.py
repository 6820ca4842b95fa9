"""``roadprofile classify``, ``analyze`` and the report: the measured IRI beside the IRI a
Gaussian road of the fitted spectrum, and of its class, has on average."""

import json

import pytest

import roadprofile as rp


def run(cli, *argv):
    code, out, err = cli(*argv)
    assert code == 0, err
    return out


@pytest.fixture(scope="module")
def road_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("expected") / "road.csv"
    rp.write(rp.synthesize("C", length=1000.0, dx=0.1, seed=12), path)
    return path


def test_classify_json_has_the_measured_and_expected_iri(cli, road_file):
    (row,) = json.loads(run(cli, "classify", str(road_file), "--json"))["files"]
    road = rp.read(road_file)
    fit = rp.iso8608.fit(road)
    assert row["iri_m_per_km"] == pytest.approx(rp.iri(road), rel=1e-12)
    got = row["iso8608"]
    # at the file's spacing, which is what rp.iri computes at
    fitted = rp.iso8608.expected_iri(fit.gd_n0, fit.w, dx=0.1)
    assert got["expected_iri_m_per_km"] == pytest.approx(fitted, rel=1e-9)
    of_class = rp.iso8608.expected_iri(rp.iso8608.class_gd_n0("C"), dx=0.1)
    assert got["class_expected_iri_m_per_km"] == pytest.approx(of_class, rel=1e-9)
    # a road made at class C's level: its IRI is its class's expected IRI within 2 %
    assert row["iri_m_per_km"] == pytest.approx(of_class, rel=0.02)


def test_classify_text_puts_the_expected_iri_beside_the_measured_one(cli, road_file):
    out = run(cli, "classify", str(road_file))
    measured = rp.iri(rp.read(road_file))
    assert f"IRI {measured:.2f} m/km" in out
    assert "expected" in out and "of class C" in out


def test_classify_of_a_profile_too_short_for_the_iri_gives_none(cli, tmp_path):
    path = tmp_path / "short.csv"
    with pytest.warns(UserWarning, match="cut to"):  # 8 m resolve no 0.011 cycles/m
        rp.write(rp.synthesize("B", length=8.0, dx=0.05, seed=1), path)
    (row,) = json.loads(run(cli, "classify", str(path), "--json"))["files"]
    assert row["iri_m_per_km"] is None
    assert row["iso8608"]["expected_iri_m_per_km"] > 0


def test_analyze_and_its_report_state_the_expected_iri(cli, road_file, tmp_path):
    report = tmp_path / "r.html"
    document = json.loads(
        run(cli, "analyze", str(road_file), "--json", "--report", str(report))
    )
    fit = document["road"]["iso8608"]
    assert fit["class_expected_iri_m_per_km"] == pytest.approx(
        rp.iso8608.expected_iri(rp.iso8608.class_gd_n0(fit["road_class"]), dx=0.1), rel=1e-9
    )
    html = report.read_text(encoding="utf-8")
    assert 'data-field="expected_iri"' in html
    assert f"{fit['expected_iri_m_per_km']:.2f} m/km" in html
    text = run(cli, "analyze", str(road_file))
    assert "expected IRI of a Gaussian road of the fitted spectrum" in text
