"""The bundled two-track survey: two channels, dropouts filled within max_gap, HRI and MRI."""

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.profile import ProfileError


def test_the_survey_reads_as_two_channels_on_one_grid():
    tracks = rp.read_channels(
        rp.datasets.two_track_path(), missing=(-9999,), gaps="interpolate"
    )
    assert list(tracks) == ["LEFT", "RIGHT"]
    left, right = tracks["LEFT"], tracks["RIGHT"]
    assert left.n == right.n == 4001
    assert left.dx == pytest.approx(0.25) and left.start == right.start == 0.0
    assert left.meta["units"] == {"distance": "ft", "elevation": "in"}
    assert left.name == "survey:LEFT"


def test_the_dropouts_are_filled_within_max_gap():
    tracks = rp.datasets.two_track()
    for name, count in (("LEFT", 4), ("RIGHT", 2)):
        gaps = np.asarray(tracks[name].meta["gaps"])
        assert gaps.shape == (count, 2)
        np.testing.assert_allclose(gaps[:, 1] - gaps[:, 0], 0.5)
    with pytest.raises(ProfileError, match="line 620.*missing="):
        rp.read_channels(rp.datasets.two_track_path())
    with pytest.raises(ProfileError, match="max_gap=0.25"):
        rp.datasets.two_track(max_gap=0.25)


def test_it_is_a_new_smooth_pavement():
    # ISO 8608 class A at a low Gd(n0): IRI 1.0-1.4 m/km on each track (README)
    tracks = rp.datasets.two_track()
    left, right = tracks["LEFT"], tracks["RIGHT"]
    assert rp.iri(left) == pytest.approx(1.22, abs=0.01)
    assert rp.iri(right) == pytest.approx(1.19, abs=0.01)
    for track in (left, right):
        assert 1.0 < rp.iri(track) < 1.4
    mri, hri = rp.mri(left, right), rp.hri(left, right)
    assert mri == pytest.approx(1.21, abs=0.01)
    assert 0 < hri < mri
    assert 0.8 < np.corrcoef(left.elevation, right.elevation)[0, 1] < 0.95


def covers(row, at):
    return row.start_m <= at <= row.end_m


def test_localized_roughness_is_at_the_events_only():
    # the defaults of `roadprofile smoothness`: 160 in/mi over 25 ft; the bump at 300 m is on
    # both tracks, the dip at 720 m on the left only; nothing else is above the threshold
    tracks = rp.datasets.two_track()
    found = {
        name: list(rp.localized_roughness(track, threshold="160 in/mi").itertuples())
        for name, track in tracks.items()
    }
    assert len(found["LEFT"]) == 2 and len(found["RIGHT"]) == 1
    bump, dip = found["LEFT"]
    assert covers(bump, 300.0) and covers(dip, 720.0) and covers(found["RIGHT"][0], 300.0)
    for row in (bump, dip, found["RIGHT"][0]):
        assert row.length_m < 12.0  # a short stretch, not the road
    assert bump.peak_iri_m_per_km > 2 * 2.53 and dip.peak_iri_m_per_km > 1.5 * 2.53


def test_the_profilograph_finds_one_must_grind_bump_at_the_bump():
    # blanking band 0.2 in, bump template 0.4 in in 25 ft: the 20 mm bump only, on both
    # tracks; the 10 mm dip is no bump and the road around it is smooth
    for track in rp.datasets.two_track().values():
        index = rp.profile_index(track)
        (bump,) = index.bumps.itertuples()
        assert covers(bump, 300.0)
        assert index.pi < 80.0  # mm/km, about 3 in/mi


def test_the_readme_says_it_is_synthetic_and_how_it_was_made():
    text = rp.datasets.two_track_readme()
    assert "synthetic" in text and "make_survey.py" in text and "20250901" in text


def test_the_data_are_declared_package_data():
    from pathlib import Path

    import tomllib

    root = Path(__file__).resolve().parents[1]
    globs = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-data"
    ]["roadprofile"]
    assert "data/two_track/*.erd" in globs and "data/two_track/*.md" in globs
