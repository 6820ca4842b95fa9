"""One segmentation rule (roadprofile.segments.lay) for IRI, RN, Profile Index and survey.

Issue 17: the same segment length gave IRI 0-161.0 m and the profilograph 4.375-160.875 m;
with 1-inch data the IRI's segments started 0.37 ft into the profile. Every table now has
the boundaries start + j L, and the profilograph says what of them its trace covered.
"""

import json
import warnings

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.segments import lay, shortest_rest
from roadprofile.smoothness.profilograph import FRAMES

MILE_TENTH_M = 160.9344  # 0.1 mi: 528 ft x 0.3048 m exactly
INCH_M = 0.0254


def road(length, dx, *, start=0.0, seed=4):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a short road's ISO 8608 band note
        synthetic = rp.synthesize("B", length=length, dx=dx, seed=seed)
    return rp.Profile(synthetic.elevation, dx, start=start, name="road")


def bounds(index):
    return np.asarray(index.left, dtype=float), np.asarray(index.right, dtype=float)


# -- the rule ------------------------------------------------------------------------------------
def test_segments_start_at_the_first_station_every_length_and_end_at_the_last():
    profile = road(250.0, 0.25, start=12.5)
    segments = lay(profile, 100.0)
    assert segments.left.tolist() == [12.5, 112.5, 212.5]
    assert segments.right.tolist() == [112.5, 212.5, 262.5]


def test_a_rest_shorter_than_the_slope_base_joins_the_last_full_segment():
    # 161.0 m at 0.25 m: 0.1 mi leaves 6.56 cm, which holds no slope of the IRI
    short = lay(road(161.0, 0.25), MILE_TENTH_M)
    assert short.left.tolist() == [0.0] and short.right.tolist() == [161.0]
    # 161.25 m leaves 31.6 cm >= 250 mm: a last segment of its own
    longer = lay(road(161.25, 0.25), MILE_TENTH_M)
    assert longer.left.tolist() == [0.0, MILE_TENTH_M]
    assert longer.right.tolist() == [MILE_TENTH_M, 161.25]
    assert shortest_rest(0.25) == 0.25 and shortest_rest(INCH_M) == 0.25
    assert shortest_rest(0.5) == 0.5


def test_a_segment_as_long_as_the_profile_or_longer_is_the_whole_profile():
    profile = road(80.0, 0.25, start=3.0)
    for length in (80.0, 500.0):
        segments = lay(profile, length)
        assert (segments.left.tolist(), segments.right.tolist()) == ([3.0], [83.0])


def test_a_segment_shorter_than_a_sample_is_refused_naming_the_parameter():
    with pytest.raises(rp.ProfileError, match="segment_length") as caught:
        lay(road(50.0, 0.25), 0.1)
    assert caught.value.parameter == "segment_length"


# -- one boundary set for every statistic --------------------------------------------------------
@pytest.mark.parametrize(
    ("dx", "length", "start"), [(0.25, 1000.0, 0.0), (INCH_M, 400.0, 0.0), (0.1, 523.3, 7.0)]
)
def test_iri_rn_mri_hri_pi_and_survey_segments_have_the_same_boundaries(
    tmp_path, dx, length, start
):
    left, right = road(length, dx, start=start, seed=1), road(length, dx, start=start, seed=2)
    segment = MILE_TENTH_M
    expected = lay(left, segment)
    # independently: start + j L, the last to the profile's last station
    count = int(np.ceil((left.length - 0.25) / segment))
    assert expected.left == pytest.approx(start + segment * np.arange(count), abs=1e-9)
    assert expected.right[-1] == pytest.approx(left.end, abs=1e-9)
    tables = {
        "iri": rp.iri(left, segment_length=segment).index,
        "ride_number": rp.ride_number(left, segment_length=segment).index,
        "mri": rp.mri(left, right, segment_length=segment).index,
        "hri": rp.hri(left, right, segment_length=segment).index,
        "profile_index": rp.profile_index(left, segment_length=segment).segments.index,
    }
    for name, index in tables.items():
        lo, hi = bounds(index)
        np.testing.assert_allclose(lo, expected.left, rtol=0, atol=1e-9, err_msg=name)
        np.testing.assert_allclose(hi, expected.right, rtol=0, atol=1e-9, err_msg=name)
    path = rp.write(left, tmp_path / "road.csv")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        table = rp.survey([str(path)], segment_length=segment)
    np.testing.assert_allclose(table["start_m"], expected.left, rtol=0, atol=1e-6)
    np.testing.assert_allclose(table["end_m"], expected.right, rtol=0, atol=1e-6)


def test_the_smoothness_command_gives_its_tables_the_same_boundaries(tmp_path, cli):
    path = rp.write(road(500.0, 0.25), tmp_path / "road.csv")
    code, out, err = cli("smoothness", path, "--segment", "0.1mi", "--json")
    assert code == 0, err
    (track,) = json.loads(out)["files"][0]["tracks"]
    iri = [(row["start_m"], row["end_m"]) for row in track["segments"]]
    pi = [(row["start_m"], row["end_m"]) for row in track["profile_index_segments"]]
    assert iri == pi
    # 500 m in 0.1 mile segments: three full ones and the rest
    edges = [0.0, MILE_TENTH_M, 2 * MILE_TENTH_M, 3 * MILE_TENTH_M, 500.0]
    np.testing.assert_allclose(iri, list(zip(edges[:-1], edges[1:], strict=True)), atol=1e-9)


# -- 1-inch data ---------------------------------------------------------------------------------
def test_one_inch_data_from_station_0_gives_segments_from_0(tmp_path, cli):
    profile = road(300.0, INCH_M)
    for index in (
        rp.iri(profile, segment_length=100.0).index,
        rp.ride_number(profile, segment_length=100.0).index,
        rp.profile_index(profile, segment_length=100.0).segments.index,
    ):
        assert index.left[0] == 0.0
        assert list(index.left) == pytest.approx([0.0, 100.0, 200.0], abs=1e-9)
    # the command line, from a file of 1-inch spacing in feet and inches
    x_ft = np.arange(profile.n) / 12.0
    z_in = profile.elevation / INCH_M
    rows = "".join(f"{x:.6f},{z:.6f}\n" for x, z in zip(x_ft, z_in, strict=True))
    path = tmp_path / "inch.csv"
    path.write_text("distance_ft,elevation_in\n" + rows)
    code, out, err = cli("iri", path, "--segment", "100", "--json")
    assert code == 0, err
    (track,) = json.loads(out)["files"][0]["tracks"]
    assert track["iri_segments"][0]["start_m"] == 0.0
    assert track["iri_segments"][1]["start_m"] == pytest.approx(100.0, abs=1e-6)


def test_the_iri_of_a_segment_is_still_the_mean_over_the_slopes_centred_in_it():
    # the boundaries moved to the profile's start; the numbers did not: slope interval i
    # (over samples i .. i + k) is centred (i + k / 2) dx in and counts where its centre is
    profile = road(300.0, INCH_M)
    k = round(0.25 / INCH_M)
    rectified = np.abs(rp.smoothness.iri.iri_filter(profile).elevation) * 1000.0
    centres = (np.arange(rectified.size) + 0.5 * k) * INCH_M
    segments = rp.iri(profile, segment_length=100.0)
    for (lo, hi), value in zip(zip(*bounds(segments.index), strict=True), segments, strict=True):
        inside = (centres >= lo - 1e-9) & (centres < hi - 1e-9)
        assert value == pytest.approx(rectified[inside].mean(), rel=1e-12)


# -- the profilograph's coverage -----------------------------------------------------------------
def test_the_profilograph_keeps_the_boundaries_and_reports_what_its_trace_covered():
    dx = 0.25
    profile = road(1000.0, dx)
    result = rp.profile_index(profile, segment_length=MILE_TENTH_M)
    lo, hi = bounds(result.segments.index)
    assert lo[0] == 0.0 and hi[-1] == 1000.0
    # the trace starts where the rearmost wheel is on the profile, ends where the front is
    wheels = np.asarray(FRAMES["california"])
    first = np.ceil(-wheels.min() / dx - 1e-9) * dx
    last = profile.end - np.ceil(wheels.max() / dx - 1e-9) * dx
    covered_from = result.segments["covered_from_m"].to_numpy()
    covered_to = result.segments["covered_to_m"].to_numpy()
    assert covered_from[0] == pytest.approx(first - dx / 2)  # 4.375 m: 4.31 m, on the grid
    assert covered_to[-1] == pytest.approx(last + dx / 2)
    assert covered_from[0] == pytest.approx(4.375) and covered_to[-1] == pytest.approx(995.625)
    np.testing.assert_array_equal(covered_from[1:], lo[1:])  # inside: the whole segment
    np.testing.assert_array_equal(covered_to[:-1], hi[:-1])
    # the PI is still per length of trace: the overall PI is their mean weighted by it
    trace_in = np.diff(np.searchsorted(result.trace.distance, [*lo, np.inf])) * dx
    by_trace = np.average(result.segments["pi_mm_per_km"], weights=trace_in)
    assert result.pi == pytest.approx(by_trace, rel=1e-12)


def test_a_segment_the_trace_never_reaches_says_so_with_no_pi():
    # the last 2 m hold no trace sample (the frame reaches 4.3 m), yet keep their segment
    profile = road(102.0, 0.25)
    result = rp.profile_index(profile, segment_length=100.0)
    assert bounds(result.segments.index)[0].tolist() == [0.0, 100.0]
    last = result.segments.iloc[-1]
    assert np.isnan(last["pi_mm_per_km"]) and last["scallops"] == 0
    assert np.isnan(last["covered_from_m"]) and np.isnan(last["covered_to_m"])
    assert np.isfinite(result.pi)


def test_the_smoothness_text_shows_the_traces_coverage(tmp_path, cli):
    path = rp.write(road(400.0, 0.25), tmp_path / "road.csv")
    code, out, err = cli("smoothness", path, "--segment", "100")
    assert code == 0, err
    table = out.split("Profilograph index per segment:\n", 1)[1].splitlines()
    header, first = table[0].split(), table[1].split()
    assert header[:2] == ["start_m", "end_m"] and "covered_from_m" in header
    assert float(first[0]) == 0.0
    assert float(first[header.index("covered_from_m")]) == pytest.approx(4.375)


def test_tables_of_the_same_segments_share_one_index_and_keep_their_own_names():
    # issue 19: the IntervalIndex is made once per boundaries (a view each), so that
    # pandas aligns the tables of one profile without comparing intervals
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        profile = rp.synthesize("B", length=350.0, dx=0.25, seed=3)
    iri = rp.iri(profile, segment_length=100.0)
    rn = rp.ride_number(profile, segment_length=100.0)
    assert iri.index.is_(rn.index)  # one index underneath: aligned without a comparison
    segments = lay(profile, 100.0)
    np.testing.assert_array_equal(iri.index.left, segments.left)
    np.testing.assert_array_equal(iri.index.right, segments.right)
    assert iri.index.closed == "left" and iri.index.name == "distance_m"
    iri.index.name = "renamed"  # a caller's rename is its own table's
    assert rn.index.name == "distance_m"
    assert rp.iri(profile, segment_length=100.0).index.name == "distance_m"
    other = rp.iri(profile, segment_length=50.0).index  # other boundaries, another index
    assert not other.is_(rn.index) and len(other) == 7


def test_the_per_segment_means_are_the_bincount_of_each_slope_sample_by_its_centre():
    # issue 19: the slope samples' segments are made once per grid; each statistic's means
    # are still those of the slope samples whose centres each segment holds (ASTM E1926)
    from roadprofile.smoothness.quartercar import segment_means

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        profile = rp.synthesize("C", length=250.0, dx=0.1, seed=5)
    k = 3  # 0.25 m / 0.1 m, rounded
    size = profile.n - k
    values = np.arange(size, dtype=float)
    for _ in range(2):  # made, then taken from the cache: the same means
        means, intervals = segment_means(profile, values, k, 100.0)
        centres = profile.start + (np.arange(size) + 1.5) * profile.dx
        expected = [values[(centres >= a) & (centres < b)].mean()
                    for a, b in [(0, 100), (100, 200), (200, np.inf)]]
        np.testing.assert_allclose(means, expected, rtol=1e-15)
        assert list(intervals.right) == [100.0, 200.0, 250.0]
    other, _ = segment_means(profile, values[::-1].copy(), k, 100.0)
    assert other[0] > other[-1]  # another statistic on the same grid: its own means


def test_two_paths_on_one_grid_are_not_cut_by_overlap():
    from roadprofile.smoothness.quartercar import overlap

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        left = rp.synthesize("B", length=100.0, dx=0.25, seed=1)
        right = rp.synthesize("B", length=100.0, dx=0.25, seed=2)
    assert overlap(left, right) == (left, right)
    shifted = right.segment(10.0, 100.0)
    a, b = overlap(left, shifted)
    assert a.start == b.start == 10.0 and a.n == b.n == shifted.n
    np.testing.assert_array_equal(a.elevation, left.elevation[40:])
