"""Tests of roadprofile.passes: alignment, averaging and repeatability of repeat passes."""

import warnings

import numpy as np
import pytest
from scipy import interpolate, signal, stats

import roadprofile as rp
from roadprofile.passes import align, average
from roadprofile.repeatability import repeatability
from roadprofile.smoothness.iri import iri_filter

DX = 0.25
# true road position of recorded distance 0 in each pass [m]: 2.52 and -3.48 samples
OFFSETS = (0.0, 0.63, -0.87)
RECORDED_STARTS = (0.0, 0.1, -0.05)  # [m], 0.4 and -0.2 samples off the first pass's grid
COUNTS = (560, 552, 565)
NOISE_M = 0.0005


def random_road(seed, length=160.0, fine=1 / 64):
    """A continuous random road: white noise through a leaky integrator (1/n^2 above
    0.02 cycles/m), smoothed over a 0.25 m foot, 5 mm RMS; linear between fine samples."""
    rng = np.random.default_rng(seed)
    x = np.arange(-5.0, length + 5.0, fine)
    z = signal.lfilter(
        [1.0], [1.0, -np.exp(-2 * np.pi * fine / 50.0)], rng.standard_normal(x.size)
    )
    foot = round(0.25 / fine)
    z = np.convolve(z, np.ones(foot) / foot, mode="same")
    z *= 0.005 / z.std()
    return lambda position: np.interp(position, x, z)


def walk(road, seed):
    """Three noisy passes of `road`, each with its own start, length and slow drift."""
    rng = np.random.default_rng(seed)
    passes = []
    for k, (offset, start, count) in enumerate(zip(OFFSETS, RECORDED_STARTS, COUNTS, strict=True)):
        x = start + DX * np.arange(count)
        bow = rng.normal(0, 5e-4) * np.sin(np.pi * (x - x[0]) / (x[-1] - x[0]))
        drift = bow + rng.normal(0, 2e-6) * x
        z = road(x + offset) + drift + rng.normal(0, NOISE_M, count)
        passes.append(rp.Profile(z, DX, start, name=f"pass{k}.csv"))
    return passes


@pytest.fixture(scope="module", params=[1, 2, 3])
def survey(request):
    road = random_road(request.param)
    return road, walk(road, 100 + request.param)


def rms(values):
    return float(np.sqrt(np.mean(np.square(values))))


def test_align_recovers_fractional_shifts_within_one_sample(survey):
    _, passes = survey
    aligned = align(passes)
    for p, offset in zip(aligned, OFFSETS, strict=True):
        assert abs(p.meta["shift_m"] - (offset - OFFSETS[0])) < DX


def test_align_puts_every_pass_on_the_first_pass_grid(survey):
    _, passes = survey
    aligned = align(passes)
    for p in aligned:
        assert p.dx == DX
        phase = (p.start - passes[0].start) / DX
        assert phase == pytest.approx(round(phase), abs=1e-9)
    np.testing.assert_array_equal(aligned[0].elevation, passes[0].elevation)


def test_aligned_pass_matches_the_road_at_the_reference_positions(survey):
    road, passes = survey
    aligned = align(passes)
    for p in aligned[1:]:
        truth = road(p.distance + OFFSETS[0])
        # noise, drift and a fraction of a sample of misalignment: far below the 5 mm road
        assert rms(signal.detrend(p.elevation - truth)) < 3 * NOISE_M


def test_align_records_the_shift_in_history_and_keeps_inputs(survey):
    _, passes = survey
    before = [p.elevation.copy() for p in passes]
    aligned = align(passes)
    for p, original, z in zip(aligned, passes, before, strict=True):
        np.testing.assert_array_equal(original.elevation, z)
        assert p.history[-1].startswith("aligned")
        assert f"{p.meta['shift_m']:+.4f} m" in p.history[-1]
        assert original.history == ()


def test_whole_sample_shift_is_found_to_a_hundredth_of_a_sample():
    road = random_road(7)
    x = DX * np.arange(500)
    first = rp.Profile(road(x), DX, name="a")
    second = rp.Profile(road(x + 3 * DX), DX, name="b")  # recorded 3 samples late
    aligned = align([first, second])
    assert aligned[1].meta["shift_m"] == pytest.approx(3 * DX, abs=0.01 * DX)
    np.testing.assert_allclose(aligned[1].elevation, road(aligned[1].distance), atol=1e-5)


def test_half_sample_shift_is_refined_to_a_tenth_of_a_sample():
    road = random_road(12)
    x = DX * np.arange(500)
    passes = [rp.Profile(road(x), DX), rp.Profile(road(x + 2.5 * DX), DX)]
    # whole-sample search alone would be half a sample off
    assert align(passes)[1].meta["shift_m"] == pytest.approx(2.5 * DX, abs=0.1 * DX)


def test_positive_shift_means_the_pass_started_further_along():
    road = random_road(8)
    x = DX * np.arange(500)
    late_starter = rp.Profile(road(x + 0.6), DX)  # its 0 m is 0.6 m along the first's road
    shift = align([rp.Profile(road(x), DX), late_starter])[1].meta["shift_m"]
    assert shift == pytest.approx(0.6, abs=0.05)


def test_average_is_closer_to_the_road_than_any_pass(survey):
    road, passes = survey
    mean = average(passes)
    error_of_average = rms(mean.elevation - road(mean.distance + OFFSETS[0]))
    errors_of_passes = [
        rms(p.elevation - road(p.distance + offset))
        for p, offset in zip(passes, OFFSETS, strict=True)
    ]
    assert error_of_average < min(errors_of_passes)


def test_average_is_the_pointwise_mean_over_the_common_overlap(survey):
    _, passes = survey
    aligned = align(passes)
    mean = average(passes)
    lo = max(p.start for p in aligned)
    hi = min(p.end for p in aligned)
    assert mean.start == pytest.approx(lo)
    assert mean.end == pytest.approx(hi)
    parts = [p.elevation[(p.distance > lo - DX / 2) & (p.distance < hi + DX / 2)] for p in aligned]
    np.testing.assert_allclose(mean.elevation, np.mean(parts, axis=0), rtol=0, atol=1e-15)


def test_average_history_names_the_passes_and_their_shifts(survey):
    _, passes = survey
    mean = average(passes)
    shifts = [p.meta["shift_m"] for p in align(passes)]
    assert mean.meta["passes"] == tuple(p.name for p in passes)
    assert mean.meta["pass_shifts_m"] == pytest.approx(shifts)
    for p, shift in zip(passes, shifts, strict=True):
        assert p.name in mean.history[-1]
        assert f"{shift:+.4f} m" in mean.history[-1]


def test_average_without_alignment_trusts_recorded_distances():
    z = np.arange(10.0)
    a = rp.Profile(z, 1.0, 0.0)
    b = rp.Profile(z + 2.0, 1.0, 2.0)  # the same grid, starting 2 m later
    mean = average([a, b], align=False)
    assert (mean.start, mean.end) == (2.0, 9.0)
    np.testing.assert_allclose(mean.elevation, (z[2:] + z[:8] + 2.0) / 2)
    assert mean.meta["pass_shifts_m"] == (0.0, 0.0)


def test_repeatability_has_a_row_per_pair_with_high_correlation(survey):
    road, passes = survey
    table = repeatability(passes)
    assert list(zip(table.pass_i, table.pass_j, strict=True)) == [(0, 1), (0, 2), (1, 2)]
    assert list(table.name_i) == ["pass0.csv", "pass0.csv", "pass1.csv"]
    for row in table.itertuples():
        assert row.shift_m == pytest.approx(OFFSETS[row.pass_j] - OFFSETS[row.pass_i], abs=DX)
        assert row.correlation > 0.95
        # two independent noises of NOISE_M RMS differ by sqrt(2) * NOISE_M, plus drift
        assert np.sqrt(2) * NOISE_M * 0.8 < row.rms_difference_m < 3 * NOISE_M
        assert row.overlap_m > 130.0


def test_repeatability_correlation_is_pearson_of_the_detrended_overlap():
    road = random_road(9)
    rng = np.random.default_rng(9)
    x = DX * np.arange(400)
    a = road(x) + rng.normal(0, 1e-3, x.size)
    b = road(x) + rng.normal(0, 1e-3, x.size) + 0.002 * x  # same positions, tilted
    row = repeatability([rp.Profile(a, DX), rp.Profile(b, DX)]).iloc[0]
    assert row.shift_m == pytest.approx(0.0, abs=DX / 2)
    # realign exactly as found (by scipy's not-a-knot cubic spline, the interpolant the
    # alignment uses), then compare with scipy on the overlap
    shifted = interpolate.CubicSpline(x, b)(x - row.shift_m)
    keep = (x - row.shift_m >= x[0] - 1e-9) & (x - row.shift_m <= x[-1] + 1e-9)
    da = signal.detrend(a[keep])
    db = signal.detrend(shifted[keep])
    assert row.correlation == pytest.approx(stats.pearsonr(da, db).statistic, rel=1e-12)
    assert row.rms_difference_m == pytest.approx(rms(da - db), rel=1e-12)
    assert row.overlap_m == pytest.approx((keep.sum() - 1) * DX)


def test_passes_with_different_spacing_are_an_error_naming_them():
    a = rp.Profile(np.zeros(50), 0.25, name="a.csv")
    b = rp.Profile(np.zeros(50), 0.3, name="b.csv")
    for func in (align, average, repeatability):
        with pytest.raises(rp.ProfileError, match=r"'b\.csv'.*0\.3.*'a\.csv'.*0\.25"):
            func([a, b])


def test_a_single_pass_is_an_error():
    with pytest.raises(rp.ProfileError, match="at least 2 passes, got 1"):
        align([rp.Profile(np.arange(10.0), DX)])
    with pytest.raises(rp.ProfileError, match="at least 2 passes"):
        average([rp.Profile(np.arange(10.0), DX)])


def test_passes_that_do_not_overlap_are_an_error():
    road = random_road(10)
    x = DX * np.arange(200)
    near = rp.Profile(road(x), DX, 0.0, name="near")
    far = rp.Profile(road(x + 100.0), DX, 100.0, name="far")
    with pytest.raises(rp.ProfileError, match="'far'.*no overlap.*max_shift"):
        align([near, far])
    with pytest.raises(rp.ProfileError, match="no common overlap"):
        average([near, far], align=False)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), "two"])
def test_max_shift_must_be_a_positive_distance(bad):
    x = DX * np.arange(100)
    passes = [rp.Profile(np.sin(x), DX), rp.Profile(np.sin(x), DX)]
    with pytest.raises(rp.ProfileError, match="max_shift"):
        align(passes, max_shift=bad)


def test_items_that_are_not_profiles_are_an_error():
    with pytest.raises(rp.ProfileError, match="item 1 is a ndarray"):
        align([rp.Profile(np.arange(10.0), DX), np.arange(10.0)])


def test_a_peak_at_the_edge_of_the_search_warns():
    road = random_road(11)
    x = DX * np.arange(400)
    passes = [rp.Profile(road(x), DX), rp.Profile(road(x + 3.0), DX)]
    with pytest.warns(RuntimeWarning, match="edge of max_shift"):
        align(passes, max_shift=1.0)


def test_public_names_are_exported():
    assert (rp.align, rp.average, rp.repeatability) == (align, average, repeatability)


# -- the IRI-filtered cross-correlation (Karamihas 2004, ProVAL) ---------------------------


def karamihas(p, q):
    """Karamihas' rho written as he motivates it: the correlation coefficient of the
    (zero-mean) filtered profiles times the ratio of the smaller to the larger RMS."""
    shape = np.sum(p * q) / np.sqrt(np.sum(p**2) * np.sum(q**2))
    rms_p, rms_q = np.sqrt(np.mean(p**2)), np.sqrt(np.mean(q**2))
    return shape * min(rms_p, rms_q) / max(rms_p, rms_q)


def test_identical_passes_score_one_in_the_iri_band():
    road = random_road(21)
    x = DX * np.arange(600)
    row = repeatability([rp.Profile(road(x), DX), rp.Profile(road(x), DX)]).iloc[0]
    assert row.iri_correlation == pytest.approx(1.0, abs=1e-12)
    assert row.iri_shift_m == pytest.approx(0.0, abs=1e-9)
    assert row.iri_i_m_per_km == pytest.approx(row.iri_j_m_per_km, rel=1e-12)


@pytest.mark.parametrize("scale", [1.2, 0.8])
def test_amplitude_scaled_copy_scores_min_of_scale_and_its_inverse_where_pearson_gives_one(
    scale,
):
    road = random_road(22)
    x = DX * np.arange(600)
    row = repeatability([rp.Profile(road(x), DX), rp.Profile(scale * road(x), DX)]).iloc[0]
    assert row.correlation == pytest.approx(1.0, abs=1e-9)  # Pearson cannot see the gain
    assert row.iri_correlation == pytest.approx(min(scale, 1 / scale), rel=1e-9)
    # the IRI is linear in the profile: the scaled pass reads `scale` times rougher
    assert row.iri_j_m_per_km / row.iri_i_m_per_km == pytest.approx(scale, rel=1e-9)


def test_shifted_copy_is_found_at_its_lag_in_the_iri_band():
    road = random_road(23)
    x = DX * np.arange(600)
    # recorded 5 samples late: its features sit 1.25 m further along the first pass
    row = repeatability([rp.Profile(road(x), DX), rp.Profile(road(x + 5 * DX), DX)]).iloc[0]
    assert row.iri_shift_m == pytest.approx(5 * DX, abs=0.01 * DX)
    assert row.iri_correlation > 0.999


def wavebands(seed):
    """Long waves (40-120 m, 20 mm) that dominate the elevations, and 1 mm of short
    roughness that dominates the IRI band, as two functions of position."""
    rng = np.random.default_rng(seed)
    wavelengths, phases = rng.uniform(40, 120, 6), rng.uniform(0, 2 * np.pi, 6)
    fine = 1 / 64
    xs = np.arange(-10.0, 230.0, fine)
    w = np.convolve(rng.standard_normal(xs.size), np.ones(16) / 16, mode="same")
    w *= 1e-3 / w.std()

    def long(s):
        return 0.02 * np.sin(2 * np.pi * s[:, None] / wavelengths + phases).sum(axis=1)

    return long, lambda s: np.interp(s, xs, w)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_long_waves_do_not_hide_the_shift_of_the_roughness(seed):
    long, short = wavebands(seed)
    x = DX * np.arange(800)
    # the long waves line up as recorded, the short roughness is 1 m (4 samples) late:
    # the long waves dominate the elevations but not the band the passes are synchronised on
    first = rp.Profile(long(x) + short(x), DX)
    second = rp.Profile(long(x) + short(x + 1.0), DX)
    row = repeatability([first, second]).iloc[0]
    assert row.shift_m == pytest.approx(1.0, abs=1e-3)
    assert align([first, second])[1].meta["shift_m"] == pytest.approx(row.shift_m, abs=1e-12)
    assert row.iri_shift_m == pytest.approx(1.0, abs=1e-3)  # the IRI band agrees
    assert row.iri_correlation > 0.95


@pytest.mark.parametrize("seed", range(5))
def test_two_independent_random_roads_score_near_zero(seed):
    x = DX * np.arange(2000)
    a = rp.Profile(random_road(1000 + seed, length=520.0)(x), DX)
    b = rp.Profile(random_road(2000 + seed, length=520.0)(x), DX)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # their elevations peak anywhere
        row = repeatability([a, b]).iloc[0]
    # the largest of 17 lags of a ~0 correlation over 500 m; a repeat run scores > 0.9
    assert abs(row.iri_correlation) < 0.2


def test_noise_lowers_the_iri_score_monotonically():
    road = random_road(24)
    x = DX * np.arange(600)
    noise = np.random.default_rng(24).standard_normal(x.size)
    first = rp.Profile(road(x), DX)
    scores = [
        repeatability([first, rp.Profile(road(x) + level * noise, DX)]).iloc[0].iri_correlation
        for level in (0.0, 1e-4, 3e-4, 1e-3, 3e-3)
    ]
    assert scores[0] == pytest.approx(1.0, abs=1e-12)
    assert np.all(np.diff(scores) < 0)
    assert scores[-1] < 0.6  # 3 mm of white noise at 0.25 m swamps the IRI band


def test_iri_correlation_is_karamihas_rho_maximised_over_lags_within_max_shift():
    road = random_road(25)
    rng = np.random.default_rng(25)
    x = DX * np.arange(600)
    first = rp.Profile(road(x) + rng.normal(0, 3e-4, x.size), DX, name="a")
    second = rp.Profile(road(x + 0.7) + rng.normal(0, 3e-4, x.size), DX, name="b")
    max_shift = 2.0
    row = repeatability([first, second], max_shift=max_shift).iloc[0]
    # rebuild the aligned overlap independently, filter it, search the lags by hand
    aligned = align([first, second], max_shift=max_shift)
    lo, hi = max(p.start for p in aligned), min(p.end for p in aligned)
    za, zb = (
        p.elevation[(p.distance > lo - DX / 2) & (p.distance < hi + DX / 2)] for p in aligned
    )
    p = iri_filter(rp.Profile(za, DX)).elevation
    q = iri_filter(rp.Profile(zb, DX)).elevation
    n = p.size
    candidates = {}
    for lag in range(-n + 1, n):
        total = row.shift_m + lag * DX
        if abs(total) <= max_shift + 1e-9 and n - abs(lag) >= n / 2:
            pp, qq = (p[lag:], q[: n - lag]) if lag >= 0 else (p[: n + lag], q[-lag:])
            candidates[total] = karamihas(pp, qq)
    best = max(candidates, key=candidates.get)
    assert row.iri_correlation == pytest.approx(candidates[best], rel=1e-10)
    assert row.iri_shift_m == pytest.approx(best, abs=1e-9)
    assert row.iri_shift_m == pytest.approx(0.7, abs=DX / 2)
    # and it is not Pearson's coefficient of the same filtered overlaps
    assert row.iri_correlation < stats.pearsonr(p, q).statistic
    assert row.iri_i_m_per_km == pytest.approx(rp.iri(rp.Profile(za, DX)), rel=1e-12)
    assert row.iri_j_m_per_km == pytest.approx(rp.iri(rp.Profile(zb, DX)), rel=1e-12)


def test_passes_shorter_than_11_m_have_nan_iri_columns_and_a_warning():
    road = random_road(26)
    x = DX * np.arange(40)  # 9.75 m
    passes = [rp.Profile(road(x), DX, name="a"), rp.Profile(road(x) + 1e-4 * x, DX, name="b")]
    with pytest.warns(RuntimeWarning, match=r"'a'.*'b'.*9\.75 m.*11 m.*NaN"):
        row = repeatability(passes).iloc[0]
    iri_columns = ["iri_correlation", "iri_shift_m", "iri_i_m_per_km", "iri_j_m_per_km"]
    assert row[iri_columns].isna().all()
    assert row.correlation > 0.99  # the elevation comparison still stands


def measured_road(measured_profile):
    return measured_profile.distance, measured_profile.elevation


def test_measured_road_windows_are_synchronised_in_the_iri_band(measured_profile):
    x, z = measured_road(measured_profile)
    dx = float(x[1] - x[0])
    first = rp.Profile(z[:1700], dx, x[0], name="first")
    # the same road from 1.5 m further on, its distance counter started at the same 478 m
    second = rp.Profile(z[6:], dx, x[0], name="second")
    row = repeatability([first, second]).iloc[0]
    assert row.iri_shift_m == pytest.approx(6 * dx, abs=1e-9)
    assert row.iri_correlation > 0.99
    # the measured road is about 3.3 m/km: both windows read it over their common part
    common = rp.Profile(z[6:1700], dx, x[6])
    assert row.iri_i_m_per_km == pytest.approx(rp.iri(common), rel=0.05)


def measured_windows(measured_profile):
    """Two windows of the measured road: samples 0-1699 and 6 onward, both recorded as
    starting at 478 m, so features of the second lie 6 samples (1.5 m) further along
    the first. Their grade and long waves differ over their different spans."""
    x, z = measured_road(measured_profile)
    dx = float(x[1] - x[0])
    return dx, z, rp.Profile(z[:1700], dx, x[0], name="first"), rp.Profile(z[6:], dx, x[0])


def test_measured_road_windows_are_aligned_1_5_m_apart(measured_profile):
    dx, z, first, second = measured_windows(measured_profile)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # well inside max_shift, no edge
        aligned = align([first, second])
        row = repeatability([first, second]).iloc[0]
    assert aligned[1].meta["shift_m"] == pytest.approx(6 * dx, abs=1e-3)
    assert row.shift_m == pytest.approx(6 * dx, abs=1e-3)
    assert row.correlation > 0.999
    # the same samples of the same road: the average over the common part is that part
    mean = average([first, second])
    assert mean.start == pytest.approx(first.start + 6 * dx)
    np.testing.assert_allclose(mean.elevation, z[6:1700], rtol=0, atol=1e-6)


def band_limited_road(seed):
    """60 sines of random phase between 0.03 and 1 cycle/m (down to 4 samples a wave at
    0.25 m), amplitudes falling as 1/n: a road the samples represent exactly."""
    rng = np.random.default_rng(seed)
    n = rng.uniform(0.03, 1.0, 60)
    phase = rng.uniform(0, 2 * np.pi, 60)
    return lambda s: (1e-3 / n * np.sin(2 * np.pi * n * s[:, None] + phase)).sum(axis=1)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("true_shift", [0.37, -0.81, 1.13])
def test_fractional_shift_of_a_band_limited_road_is_found_to_half_a_millimetre(seed, true_shift):
    road = band_limited_road(seed)
    x = DX * np.arange(600)
    passes = [rp.Profile(road(x), DX), rp.Profile(road(x + true_shift), DX)]
    # 0.5 mm is 1/500 of a sample; a parabola through the correlation peak of the
    # detrended elevations is off by up to 4 mm here
    assert align(passes)[1].meta["shift_m"] == pytest.approx(true_shift, abs=5e-4)


def test_off_grid_pass_keeps_a_six_sample_wave_when_put_on_the_grid():
    x = DX * np.arange(400)
    k = 2 * np.pi / (6 * DX)
    on_grid = rp.Profile(np.sin(k * x), DX)
    # the same wave sampled half a sample further along, its distances trusted
    half_off = rp.Profile(np.sin(k * (x + DX / 2)), DX, start=DX / 2)
    mean = average([on_grid, half_off], align=False)
    interior = slice(5, -5)
    error = mean.elevation[interior] - np.sin(k * mean.distance[interior])
    # linear interpolation halfway between samples scales this wave by cos(pi / 6):
    # 13 % lost in the moved pass, 6.7 % in the average
    assert np.max(np.abs(error)) < 0.005
    assert any("pass 1: put on the grid" in h and "cubic spline" in h for h in mean.history)
