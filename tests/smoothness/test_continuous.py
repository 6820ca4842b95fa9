"""Continuous IRI and localized roughness: against rp.iri, a plain loop, a sine, bad input."""

import numpy as np
import pandas as pd
import pytest

import roadprofile as rp
from roadprofile.gaps import filled_length
from roadprofile.smoothness.quartercar import state_transition

IN_PER_MI = 63.36  # 1 m/km in in/mi, written out again on purpose
FT = 0.3048


def brownian_road(length=300.0, dx=0.25, seed=0, sigma=2e-3) -> rp.Profile:
    rng = np.random.default_rng(seed)
    steps = rng.normal(0.0, sigma * np.sqrt(dx), int(round(length / dx)) + 1)
    return rp.Profile(np.cumsum(steps), dx, name=f"brownian_{seed}")


def bumped(length=200.0, dx=0.25, at=100.0, height=0.01, width=2.0, meta=None) -> rp.Profile:
    """A flat road with one cosine bump of `height` [m] and base `width` [m] starting at `at`."""
    x = np.arange(int(round(length / dx)) + 1) * dx
    inside = (x >= at) & (x <= at + width)
    z = np.where(inside, 0.5 * height * (1 - np.cos(2 * np.pi * (x - at) / width)), 0.0)
    return rp.Profile(z, dx, meta=meta)


def base_samples(dx):
    return max(1, int(np.floor(0.25 / dx + 0.5 + 1e-9)))


def plain_loop_continuous(profile: rp.Profile, m: int) -> tuple[np.ndarray, np.ndarray]:
    """ASTM E1926 with the 4x4 ST, PR step by step, then each window averaged by a loop."""
    st, pr = state_transition(profile.dx)
    z, dx = profile.elevation, profile.dx
    k = base_samples(dx)
    i11 = int(round(11.0 / dx))
    s0 = (z[i11] - z[0]) / (i11 * dx)
    state = np.array([s0, 0.0, s0, 0.0])
    rectified = []
    for i in range(profile.n - k):
        state = st @ state + pr * (z[i + k] - z[i]) / (k * dx)
        rectified.append(1000.0 * abs(state[0] - state[2]))
    values, centres = [], []
    for j in range(len(rectified) - m + 1):
        values.append(sum(rectified[j : j + m]) / m)
        centres.append(profile.start + (j + (k - 1) / 2 + m / 2) * dx)
    return np.array(centres), np.array(values)


# -- the definition ------------------------------------------------------------------------
@pytest.mark.parametrize("dx", [0.25, 0.05])
def test_value_at_a_segment_centre_equals_that_segments_iri(dx):
    road = brownian_road(dx=dx, seed=2)
    base = 7.5
    continuous = rp.iri_continuous(road, base_length=base)
    segments = rp.iri(road, segment_length=base)
    # the first and last segments end at the profile's ends, where the 250 mm average gives
    # no slope for (k - 1) dx / 2: their IRI is not that of a whole base
    inner = segments.iloc[1:-1]
    full = inner[np.isclose(inner.index.length, base)]
    assert len(full) >= 30
    at = continuous.reindex(np.round(full.index.mid, 9), method="nearest", tolerance=1e-6)
    np.testing.assert_allclose(at.to_numpy(), full.to_numpy(), rtol=0, atol=1e-9)


def test_mean_of_windows_that_tile_a_segment_is_its_iri():
    road = brownian_road(dx=0.25, seed=3)
    base, m = 7.5, 30
    continuous = rp.iri_continuous(road, base_length=base)
    segments = rp.iri(road, segment_length=10 * base)
    full = segments[np.isclose(segments.index.length, 10 * base)]
    assert len(full) >= 3
    for interval, expected in full.items():
        centres = interval.left + base / 2 + base * np.arange(10)
        at = continuous.reindex(centres, method="nearest", tolerance=1e-6)
        assert at.notna().all()
        assert abs(at.mean() - expected) < 1e-9
    assert m == round(base / road.dx)


@pytest.mark.parametrize("dx, base", [(0.25, 7.62), (0.05, 3.0), (0.1, 0.4)])
def test_matches_a_plain_loop_over_the_quarter_car_and_the_windows(dx, base):
    road = brownian_road(length=40.0, dx=dx, seed=4)
    m = int(np.floor(base / dx + 0.5))
    centres, values = plain_loop_continuous(road, m)
    continuous = rp.iri_continuous(road, base_length=base)
    np.testing.assert_allclose(continuous.index.to_numpy(), centres, rtol=0, atol=1e-9)
    np.testing.assert_allclose(continuous.to_numpy(), values, rtol=0, atol=1e-9)


def test_window_is_nint_of_base_length_over_dx_and_covers_only_full_windows():
    road = brownian_road(length=100.0, dx=0.25, seed=5)
    continuous = rp.iri_continuous(road)  # 7.62 m at 0.25 m: 30 samples, 7.5 m
    assert continuous.name == "iri_m_per_km" and continuous.index.name == "distance_m"
    assert continuous.size == (road.n - 1) - 30 + 1
    assert continuous.index[0] == pytest.approx(road.start + 3.75)
    assert continuous.index[-1] == pytest.approx(road.end - 3.75)
    np.testing.assert_allclose(np.diff(continuous.index), road.dx)


def test_start_offset_shifts_the_distances():
    road = brownian_road(length=60.0, seed=6)
    moved = rp.Profile(road.elevation, road.dx, start=1234.5)
    a, b = rp.iri_continuous(road), rp.iri_continuous(moved)
    np.testing.assert_array_equal(a.to_numpy(), b.to_numpy())
    np.testing.assert_allclose(b.index - a.index, 1234.5)


def test_flat_road_and_constant_grade_give_zero():
    x = np.arange(0, 80.0 + 1e-9, 0.25)
    for z in (np.zeros_like(x), 0.03 * x - 1.0):
        continuous = rp.iri_continuous(rp.Profile(z, 0.25))
        assert np.abs(continuous.to_numpy()).max() < 1e-9


def test_sine_gives_the_golden_car_gain_at_its_frequency():
    """Steady state of the exact discrete car: Z = (e^{j theta} I - ST)^-1 PR S, per sample."""
    dx, amplitude, wavelength = 0.25, 0.004, 7.5  # 30 samples per period, window = 1 period
    x = np.arange(int(600 / dx) + 1) * dx
    road = rp.Profile(amplitude * np.sin(2 * np.pi * x / wavelength), dx)
    theta = 2 * np.pi * dx / wavelength
    st, pr = state_transition(dx)
    slope = -1j * amplitude * (np.exp(1j * theta) - 1) / dx  # k = 1 at 0.25 m
    w = np.linalg.solve(np.exp(1j * theta) * np.eye(4) - st, pr * slope)
    i = np.arange(road.n - 1)
    steady = 1000 * np.abs((np.array([1, 0, -1, 0]) @ w * np.exp(1j * theta * (i + 1))).real)
    expected = np.convolve(steady, np.ones(30) / 30, mode="valid")
    continuous = rp.iri_continuous(road, base_length=7.5)
    late = continuous.index > 300.0  # the start's transient has died out
    np.testing.assert_allclose(continuous[late], expected[late], rtol=1e-7)
    # and the closed form from the ODE: 2/pi |H(omega)| 2 pi A / lambda (slow-sampled sine)
    k1, k2, c, mu = 653.0, 63.3, 6.0, 0.15
    a = np.array(
        [[0, 1, 0, 0], [-k2, -c, k2, c], [0, 0, 0, 1], [k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu]]
    )
    omega = 2 * np.pi * (80 / 3.6) / wavelength
    b = np.array([0, 0, 0, k1 / mu])
    gain = abs(np.array([1, 0, -1, 0]) @ np.linalg.solve(1j * omega * np.eye(4) - a, b))
    closed = 1000 * 2 / np.pi * gain * 2 * np.pi * amplitude / wavelength
    assert continuous[late].mean() == pytest.approx(closed, rel=0.02)


def test_scaling_elevation_by_k_scales_the_continuous_iri_by_k():
    road = brownian_road(seed=7)
    scaled = rp.Profile(3.7 * road.elevation, road.dx)
    np.testing.assert_allclose(
        rp.iri_continuous(scaled).to_numpy(), 3.7 * rp.iri_continuous(road).to_numpy(), rtol=1e-12
    )


def test_us_units_give_in_per_mi_and_feet():
    road = brownian_road(seed=8)
    si = rp.iri_continuous(road)
    us = rp.iri_continuous(road, units="us")
    assert us.name == "iri_in_per_mi" and us.index.name == "distance_ft"
    np.testing.assert_allclose(us.to_numpy(), si.to_numpy() * IN_PER_MI, rtol=1e-12)
    np.testing.assert_allclose(us.index.to_numpy(), si.index.to_numpy() / FT, rtol=1e-12)
    assert rp.iri_continuous(road, units="US").equals(us)


def test_the_input_profile_is_not_changed():
    road = brownian_road(seed=9)
    before = road.elevation.copy()
    rp.iri_continuous(road)
    rp.localized_roughness(road, threshold="1 m/km")
    np.testing.assert_array_equal(road.elevation, before)


# -- localized roughness ---------------------------------------------------------------------
def test_a_single_bump_on_a_flat_road_gives_one_stretch_at_the_bump():
    road = bumped(at=100.0, width=2.0)
    continuous = rp.iri_continuous(road)
    peak = continuous.max()
    stretches = rp.localized_roughness(road, threshold=(0.3 * peak, "m/km"))
    assert len(stretches) == 1
    row = stretches.iloc[0]
    # before the bump the car rests on a flat road: a window must reach the bump (100 m)
    assert row.start_m >= 100.0 - 3.75 - 0.25
    assert row.start_m < 102.0 < row.end_m
    assert row.peak_iri_m_per_km == pytest.approx(peak, rel=1e-12)
    assert continuous.idxmax() == pytest.approx(row.peak_at_m)
    assert row.start_m <= row.peak_at_m <= row.end_m
    assert row.length_m == pytest.approx(row.end_m - row.start_m)
    assert row.filled_m == 0.0


def test_threshold_above_the_maximum_gives_no_stretches_with_the_same_columns():
    road = bumped()
    peak = rp.iri_continuous(road).max()
    none = rp.localized_roughness(road, threshold=(1.01 * peak, "m/km"))
    assert none.empty
    assert list(none.columns) == [
        "start_m",
        "end_m",
        "length_m",
        "peak_iri_m_per_km",
        "peak_at_m",
        "filled_m",
    ]
    us = rp.localized_roughness(road, threshold=(1.01 * peak, "m/km"), units="us")
    assert list(us.columns) == [
        "start_ft",
        "end_ft",
        "length_ft",
        "peak_iri_in_per_mi",
        "peak_at_ft",
        "filled_ft",
    ]


def runs_by_loop(continuous: pd.Series, limit: float, dx: float) -> list[tuple]:
    """Maximal runs of values > limit, by a plain loop: (start, end, peak, peak_at)."""
    runs, current = [], None
    for at, value in continuous.items():
        if value > limit:
            if current is None:
                current = [at, at, value, at]
            current[1] = at
            if value > current[2]:
                current[2], current[3] = value, at
        elif current is not None:
            runs.append(current)
            current = None
    if current is not None:
        runs.append(current)
    return [(a - dx / 2, b + dx / 2, p, q) for a, b, p, q in runs]


@pytest.mark.parametrize("quantile", [0.3, 0.5, 0.9])
def test_stretches_are_the_maximal_runs_above_the_threshold(quantile):
    road = brownian_road(length=500.0, seed=10)
    continuous = rp.iri_continuous(road)
    limit = float(np.quantile(continuous, quantile))
    stretches = rp.localized_roughness(road, threshold=(limit, "m/km"))
    expected = np.array(runs_by_loop(continuous, limit, road.dx))
    assert len(stretches) == len(expected) > 1
    got = stretches[["start_m", "end_m", "peak_iri_m_per_km", "peak_at_m"]].to_numpy()
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(stretches.length_m, stretches.end_m - stretches.start_m)
    # separated by at least one value at or below the threshold, so never touching
    assert (stretches.start_m.to_numpy()[1:] > stretches.end_m.to_numpy()[:-1]).all()
    covered = ((continuous > limit).sum()) * road.dx
    assert stretches.length_m.sum() == pytest.approx(covered)


def test_us_units_give_the_same_stretches_in_feet():
    road = brownian_road(length=500.0, seed=11)
    si = rp.localized_roughness(road, threshold="2.5 m/km")
    us = rp.localized_roughness(road, threshold="2.5 m/km", units="us")
    assert len(si) == len(us) > 0
    for name in ("start", "end", "length", "peak_at", "filled"):
        np.testing.assert_allclose(us[f"{name}_ft"], si[f"{name}_m"] / FT, rtol=1e-12)
    np.testing.assert_allclose(us.peak_iri_in_per_mi, si.peak_iri_m_per_km * IN_PER_MI)


def test_threshold_in_in_per_mi_equals_the_same_threshold_in_m_per_km():
    road = brownian_road(length=500.0, seed=12)
    a = rp.localized_roughness(road, threshold="2.5 m/km")
    for same in ("158.4 in/mi", (2.5, "m/km"), "2.5mm/m", (158.4, "IN/MI")):
        pd.testing.assert_frame_equal(rp.localized_roughness(road, threshold=same), a)


def test_each_stretch_says_how_much_of_its_road_is_filled():
    plain = bumped(at=100.0)
    limit = (0.3 * rp.iri_continuous(plain).max(), "m/km")
    first = rp.localized_roughness(plain, threshold=limit).iloc[0]
    start, end, reach = first.start_m, first.end_m, 3.75
    # one gap under the bump, one in the half window before the stretch, one beyond the reach
    gaps = [(start - 2.0, start - 1.0), (100.5, 101.5), (end + reach + 1.0, end + reach + 2.0)]
    road = rp.Profile(plain.elevation, plain.dx, meta={"gaps": gaps})
    stretches = rp.localized_roughness(road, threshold=limit)
    assert len(stretches) == 1
    row = stretches.iloc[0]
    assert row.filled_m == pytest.approx(2.0)
    assert row.filled_m == pytest.approx(filled_length(road, start - reach, end + reach))
    us = rp.localized_roughness(road, threshold=limit, units="us")
    assert us.iloc[0].filled_ft == pytest.approx(2.0 / FT)


# -- bad input -------------------------------------------------------------------------------
@pytest.mark.parametrize("threshold", [2.5, 160, np.float64(2.5)])
def test_a_threshold_with_no_unit_is_refused_with_how_to_give_it(threshold):
    with pytest.raises(rp.ProfileError, match=r"threshold: .*no unit.*in/mi"):
        rp.localized_roughness(bumped(), threshold=threshold)


@pytest.mark.parametrize(
    "threshold, message",
    [
        ("0 m/km", "positive"),
        ("-2 m/km", "positive"),
        ((-1.0, "in/mi"), "positive"),
        ("2.5 furlongs", "unit"),
        ("two m/km", "<value> <unit>"),
        ("m/km", "expected"),
        (None, "expected a value with a unit"),
        (True, "expected a value with a unit"),
    ],
)
def test_a_bad_threshold_names_the_parameter(threshold, message):
    with pytest.raises(rp.ProfileError, match=f"threshold: .*{message}"):
        rp.localized_roughness(bumped(), threshold=threshold)


@pytest.mark.parametrize("base_length", [0.5, 0.8, 0.0, -7.62, "long", float("nan")])
def test_a_base_length_shorter_than_four_samples_or_not_a_length_is_refused(base_length):
    with pytest.raises(rp.ProfileError, match="base_length"):
        rp.iri_continuous(bumped(), base_length=base_length)
    with pytest.raises(rp.ProfileError, match="base_length"):
        rp.localized_roughness(bumped(), base_length=base_length, threshold="2 m/km")


def test_four_samples_is_the_shortest_window():
    assert rp.iri_continuous(bumped(), base_length=1.0).size == bumped().n - 1 - 4 + 1


def test_a_base_length_longer_than_the_profile_is_refused():
    road = bumped(length=30.0)
    with pytest.raises(rp.ProfileError, match="base_length: 40 m is longer than the profile"):
        rp.iri_continuous(road, base_length=40.0)
    assert rp.iri_continuous(road, base_length=30.0).size == 1  # exactly one full window


def test_the_too_long_message_names_the_250_mm_average_only_when_it_shortens_the_record():
    # at dx = 0.25 m the average is one sample: the record is the whole 30 m profile
    with pytest.raises(rp.ProfileError) as one_sample:
        rp.iri_continuous(bumped(length=30.0), base_length=40.0)
    assert str(one_sample.value) == (
        "base_length: 40 m is longer than the profile's IRI record of 30 m; "
        "expected at most that"
    )
    # at dx = 0.05 m it is 5 samples: the record is 0.2 m shorter than the profile
    with pytest.raises(rp.ProfileError) as five_samples:
        rp.iri_continuous(bumped(length=30.0, dx=0.05), base_length=40.0)
    assert "record of 29.8 m (length 30 m less the 0.2 m of the 250 mm average)" in str(
        five_samples.value
    )


def test_bad_units_and_not_a_profile_are_refused():
    with pytest.raises(rp.ProfileError, match="units"):
        rp.iri_continuous(bumped(), units="metric")
    with pytest.raises(rp.ProfileError, match="units"):
        rp.localized_roughness(bumped(), threshold="2 m/km", units="imperial")
    with pytest.raises(rp.ProfileError, match="profile"):
        rp.iri_continuous(np.zeros(1000))
    with pytest.raises(rp.ProfileError, match="11 m"):
        rp.iri_continuous(rp.Profile(np.zeros(20), 0.25), base_length=2.0)


# -- exclusions (issue 20 part 1): marked per window and per stretch, values unchanged --------
def test_each_window_that_overlaps_an_exclusion_is_marked_and_the_values_are_unchanged():
    from roadprofile.smoothness.exclusions import excluded

    road = brownian_road(length=200.0, dx=0.25, seed=4)
    left_out = rp.exclude(road, [(50.0, 60.0, "bridge"), (120.0, 121.0, "")])
    plain = rp.iri_continuous(road)
    trace = rp.iri_continuous(left_out)
    # the car runs through: the same numbers; the marks are beside them
    pd.testing.assert_series_equal(trace, plain, check_exact=True)
    assert "excluded" not in plain.attrs
    m = int(np.floor(7.62 / 0.25 + 0.5))  # 30 samples: the window spans 7.5 m
    x = trace.index.to_numpy()
    lo, hi = x - 0.5 * m * 0.25, x + 0.5 * m * 0.25
    bridge = (lo < 60.0) & (hi > 50.0)
    rail = (lo < 121.0) & (hi > 120.0)
    expected = np.where(bridge, "bridge", np.where(rail, "excluded", ""))
    marks = excluded(trace)
    assert list(marks) == list(expected)
    # the first and last windows marked reach one sample into the stretch (the centres lie
    # on the sample grid; a window that only touches it is not marked)
    hit = x[bridge]
    assert hit.min() == pytest.approx(50.0 - 3.75 + 0.25)
    assert hit.max() == pytest.approx(60.0 + 3.75 - 0.25)
    assert trace.attrs["exclusions"] == ((50.0, 60.0, "bridge"), (120.0, 121.0, ""))
    us = rp.iri_continuous(left_out, units="us")
    assert us.attrs["excluded"] == trace.attrs["excluded"]


def test_localized_roughness_marks_the_stretches_in_an_exclusion_with_its_reason():
    flat = bumped(length=200.0, at=60.0, height=0.01)
    z = flat.elevation + bumped(length=200.0, at=140.0, height=0.01).elevation
    road = rp.exclude(rp.Profile(z, 0.25), [(55.0, 70.0, "bridge")])
    table = rp.localized_roughness(road, threshold="3 m/km")
    assert len(table) == 2
    # the stretch of the first bump lies in the bridge, the second's in none
    assert list(table["excluded"]) == ["bridge", ""]
    overlaps = (table["start_m"] < 70.0) & (table["end_m"] > 55.0)
    assert list(overlaps) == [True, False]
    us = rp.localized_roughness(road, threshold="3 m/km", units="us")
    assert list(us["excluded"]) == ["bridge", ""]
    bare = rp.localized_roughness(rp.Profile(z, 0.25), threshold="3 m/km")
    assert "excluded" not in bare
    pd.testing.assert_frame_equal(table.drop(columns="excluded"), bare)
