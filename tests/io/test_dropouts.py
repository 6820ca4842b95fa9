"""Dropouts: sentinels, implausible elevations and gaps filled only up to ``max_gap``."""

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.gaps import filled_length
from roadprofile.io import MAX_GAP
from roadprofile.profile import ProfileError


@pytest.fixture(scope="module")
def road():
    """A rough road (ISO 8608 class D) at 0.25 m: its IRI is a few m/km."""
    return rp.synthesize("D", length=400.0, dx=0.25, seed=8)


def csv_with(tmp_path, profile, values, name="p.csv", unit="m"):
    path = tmp_path / name
    rows = "".join(f"{x!r},{v}\n" for x, v in zip(profile.distance.tolist(), values, strict=True))
    path.write_text(f"distance_m,elevation_{unit}\n{rows}")
    return path


def test_the_default_max_gap_is_a_documented_half_metre():
    assert MAX_GAP == 0.5
    assert "0.5" in rp.read.__doc__ and "ASTM E1926" in rp.read.__doc__


def test_a_90_percent_gap_is_not_filled_into_a_smooth_road(tmp_path, road):
    values = [repr(z) for z in road.elevation.tolist()]
    lo, hi = int(0.05 * road.n), int(0.95 * road.n)
    values[lo:hi] = [""] * (hi - lo)
    path = csv_with(tmp_path, road, values)
    with pytest.raises(ProfileError) as info:
        rp.read(path, gaps="interpolate")
    message = str(info.value)
    assert "p.csv" in message and f"line {lo + 2} to line {hi + 1}" in message
    assert "gap of 360" in message and "max_gap=0.5" in message
    # what filling it anyway would report: a road far smoother than the one measured
    filled = rp.read(path, gaps="interpolate", max_gap=float("inf"))
    assert rp.iri(filled) < 0.3 * rp.iri(road)


def test_a_short_dropout_is_filled_and_kept_in_meta_and_history(tmp_path, road):
    values = [repr(z) for z in road.elevation.tolist()]
    for i in (100, 700, 701):  # a 0.5 m and a 0.75 m gap
        values[i] = "nan"
    path = csv_with(tmp_path, road, values)
    with pytest.raises(ProfileError, match=r"line 702 to line 703.*0\.75 m"):
        rp.read(path, gaps="interpolate")
    profile = rp.read(path, gaps="interpolate", max_gap=0.75)
    assert profile.meta["gaps"] == ((24.75, 25.25), (174.75, 175.5))
    assert filled_length(profile, 0.0, 400.0) == pytest.approx(1.25)
    (step,) = [s for s in profile.history if "interpolated 3 missing" in s]
    assert "2 gap(s)" in step and "longest 0.75 m" in step
    assert rp.iri(profile) == pytest.approx(rp.iri(road), rel=0.02)


def test_a_clean_file_has_no_gaps_entry(tmp_path, road):
    profile = rp.read(csv_with(tmp_path, road, [repr(z) for z in road.elevation.tolist()]))
    assert "gaps" not in profile.meta


def test_a_sentinel_is_refused_as_data_and_read_as_missing_when_named(tmp_path, road):
    values = [repr(1000 * z) for z in road.elevation.tolist()]
    values[400] = "-9999"
    path = csv_with(tmp_path, road, values, unit="mm")
    # read as data, the sentinel alone (10 m down) more than triples the IRI
    accepted = rp.read(path, implausible="accept")
    assert rp.iri(accepted) > 3 * rp.iri(road)
    with pytest.raises(ProfileError) as info:
        rp.read(path)
    message = str(info.value)
    assert "p.csv" in message and "line 402" in message and "-9999 mm" in message
    assert "missing=" in message and "implausible='accept'" in message
    with pytest.raises(ProfileError, match="line 402.*gaps='interpolate'"):
        rp.read(path, missing=(-9999,))
    profile = rp.read(path, missing=(-9999,), gaps="interpolate")
    assert profile.meta["gaps"] == ((99.75, 100.25),)
    assert rp.iri(profile) == pytest.approx(rp.iri(road), rel=0.02)
    assert any("equal to missing= (-9999)" in step for step in profile.history)


def test_missing_takes_one_number_or_several(tmp_path, road):
    values = [repr(z) for z in road.elevation.tolist()]
    values[10], values[20] = "9999", "-99999"
    path = csv_with(tmp_path, road, values)
    both = rp.read(path, missing=(9999, -99999), gaps="interpolate")
    assert len(both.meta["gaps"]) == 2
    with pytest.raises(ProfileError, match="line 22"):
        rp.read(path, missing=9999, gaps="interpolate")
    with pytest.raises(ProfileError, match="^missing: expected finite numbers"):
        rp.read(path, missing="-9999")


def test_bad_options_name_the_parameter(tmp_path, road):
    path = csv_with(tmp_path, road, [repr(z) for z in road.elevation.tolist()])
    for value in (0, -1, float("nan"), "half a metre", True):
        with pytest.raises(ProfileError, match="^max_gap:"):
            rp.read(path, gaps="interpolate", max_gap=value)
    with pytest.raises(ProfileError, match="^implausible:"):
        rp.read(path, implausible="no")


def test_real_elevations_read_fine(tmp_path, road):
    # absolute elevations, a profile in millimetres, and a sharp but real 0.3 m step
    zs = road.elevation.tolist()
    high = csv_with(tmp_path, road, [repr(583.0 + z) for z in zs], "high.csv")
    assert rp.read(high).elevation.mean() == pytest.approx(583.0, abs=1.0)
    mm = csv_with(tmp_path, road, [repr(1000 * z) for z in zs], "mm.csv", "mm")
    np.testing.assert_allclose(rp.read(mm).elevation, road.elevation, atol=1e-9)
    step = [repr(z + (0.3 if i > 500 else 0.0)) for i, z in enumerate(road.elevation.tolist())]
    assert rp.read(csv_with(tmp_path, road, step, "step.csv")).n == road.n
    for profile in rp.datasets.walking_profiler():
        assert profile.n > 100


def test_an_elevation_far_from_the_road_is_refused(tmp_path, road):
    values = [repr(z) for z in road.elevation.tolist()]
    values[50] = "-1e6"
    path = csv_with(tmp_path, road, values)
    with pytest.raises(ProfileError, match="line 52.*median elevation"):
        rp.read(path)


def test_gaps_survive_a_csv_and_an_erd_round_trip(tmp_path, road):
    values = [repr(z) for z in road.elevation.tolist()]
    values[100] = ""
    profile = rp.read(csv_with(tmp_path, road, values), gaps="interpolate")
    for suffix in (".csv", ".erd"):
        back = rp.read(rp.write(profile, tmp_path / f"back{suffix}"))
        assert back.meta["gaps"] == profile.meta["gaps"] == ((24.75, 25.25),)
