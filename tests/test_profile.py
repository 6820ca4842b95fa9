"""Profile: construction, validation, immutability, segment and resample."""


import numpy as np
import pandas as pd
import pytest

import roadprofile as rp
from roadprofile import Profile, ProfileError
from tests.conftest import run_python


def test_profile_error_is_a_value_error():
    assert issubclass(ProfileError, ValueError)


def test_header_quantities_follow_from_spacing_and_start():
    p = Profile([1.0, 2.0, 4.0, 8.0], dx=0.25, start=478.0, name="run 1")
    assert p.n == len(p) == 4
    assert p.length == pytest.approx(0.75)
    assert p.end == pytest.approx(478.75)
    np.testing.assert_allclose(p.distance, [478.0, 478.25, 478.5, 478.75])
    assert p.name == "run 1"
    assert p.history == ()


def test_elevation_is_a_read_only_copy_of_the_callers_data():
    data = np.array([0.0, 1.0, 2.0])
    p = Profile(data, dx=1.0)
    data[0] = 99.0
    assert p.elevation[0] == 0.0
    with pytest.raises(ValueError):
        p.elevation[1] = 5.0
    assert p.elevation.dtype == np.float64


def test_meta_is_read_only_and_copied():
    meta = {"units": "mm"}
    p = Profile([0.0, 1.0], dx=1.0, meta=meta)
    meta["units"] = "m"
    assert p.meta["units"] == "mm"
    with pytest.raises(TypeError):
        p.meta["units"] = "ft"


@pytest.mark.parametrize(
    ("elevation", "dx", "fragment"),
    [
        ([0.0, 1.0], 0.0, "dx"),
        ([0.0, 1.0], -0.25, "dx"),
        ([0.0, 1.0], float("nan"), "dx"),
        ([0.0, float("nan"), 1.0], 0.25, "NaN"),
        ([0.0, float("inf"), 1.0], 0.25, "NaN or infinite"),
        ([[0.0, 1.0], [2.0, 3.0]], 0.25, "1-D"),
        ([1.0], 0.25, "at least 2"),
        ([], 0.25, "at least 2"),
        (["a", "b"], 0.25, "elevation"),
    ],
)
def test_bad_construction_arguments_raise_profile_error(elevation, dx, fragment):
    with pytest.raises(ProfileError, match=fragment):
        Profile(elevation, dx=dx)


def test_to_frame_has_unit_named_columns():
    p = Profile([0.1, 0.2, 0.3], dx=0.5, start=10.0)
    frame = p.to_frame()
    assert list(frame.columns) == ["distance_m", "elevation_m"]
    pd.testing.assert_series_equal(
        frame["distance_m"], pd.Series([10.0, 10.5, 11.0], name="distance_m")
    )
    frame.loc[0, "elevation_m"] = 5.0
    assert p.elevation[0] == 0.1


def test_segment_keeps_samples_inside_the_closed_interval():
    p = Profile(np.arange(11.0), dx=0.5, start=100.0)
    s = p.segment(101.0, 102.5)
    np.testing.assert_array_equal(s.elevation, [2.0, 3.0, 4.0, 5.0])
    assert s.start == 101.0
    assert s.dx == 0.5
    assert "segment" in s.history[-1]
    assert p.history == ()


def test_segment_with_fewer_than_two_samples_is_an_error():
    p = Profile(np.arange(11.0), dx=0.5)
    with pytest.raises(ProfileError, match="segment"):
        p.segment(1.1, 1.4)


def test_resample_of_a_straight_line_is_exact_and_recorded():
    x = np.arange(0.0, 10.25, 0.25)
    p = Profile(0.01 * x + 2.0, dx=0.25)
    r = p.resample(0.1)
    np.testing.assert_allclose(r.elevation, 0.01 * r.distance + 2.0, rtol=0, atol=1e-12)
    assert r.dx == 0.1
    assert r.end == pytest.approx(10.0)
    assert "resampled" in r.history[-1]


def test_resample_rejects_bad_spacing():
    p = Profile([0.0, 1.0, 2.0], dx=1.0)
    with pytest.raises(ProfileError, match="dx"):
        p.resample(0)
    with pytest.raises(ProfileError, match="fewer than 2"):
        p.resample(5.0)


def test_derive_appends_history_and_merges_meta():
    p = Profile([0.0, 1.0], dx=1.0, meta={"a": 1}, history=("read x.csv",))
    q = p.derive([1.0, 2.0], step="shifted", meta={"b": 2})
    assert q.history == ("read x.csv", "shifted")
    assert dict(q.meta) == {"a": 1, "b": 2}
    assert p.history == ("read x.csv",)
    np.testing.assert_array_equal(p.elevation, [0.0, 1.0])


def test_import_roadprofile_does_not_import_matplotlib_or_statsmodels():
    code = (
        "import sys, roadprofile;"
        "bad = [m for m in ('matplotlib', 'statsmodels') if m in sys.modules];"
        "print(','.join(bad))"
    )
    assert run_python(code) == ""


def test_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError):
        rp.no_such_function  # noqa: B018
