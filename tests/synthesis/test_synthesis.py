"""Tests of roadprofile.synthesize: exact variance, target PSD, classified back, seeds, errors."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

import roadprofile as rp
from roadprofile import ProfileError, Spectrum, iso8608


def band_integral(gd_n0, w, lo, hi):
    """Integral of Gd(n0) (n/n0)^-w over [lo, hi] [m^2], by quadrature."""
    value, _ = integrate.quad(lambda n: gd_n0 * (n / 0.1) ** -w, lo, hi, epsrel=1e-13, limit=200)
    return value


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    w=st.floats(1.0, 3.5),
    length=st.sampled_from([100.0, 333.3, 1000.0]),
    dx=st.sampled_from([0.05, 0.1, 0.17]),
)
def test_ifft_variance_is_the_band_integral_exactly_for_any_seed(seed, w, length, dx):
    profile = rp.synthesize(gd_n0=1e-4, w=w, length=length, dx=dx, seed=seed)
    assert profile.meta["band"] == (0.011, 2.83)
    target = band_integral(1e-4, w, 0.011, 2.83)
    assert np.var(profile.elevation) == pytest.approx(target, rel=1e-10)
    assert abs(profile.elevation.mean()) < 1e-12 * np.std(profile.elevation)


def test_class_b_variance_is_the_closed_form_integral():
    # integral of Gd(n0) (n/n0)^-2 over [a, b] = Gd(n0) n0^2 (1/a - 1/b)
    profile = rp.synthesize("B", length=1000.0, dx=0.05, seed=1)
    closed_form = 64e-6 * 0.01 * (1 / 0.011 - 1 / 2.83)
    assert np.var(profile.elevation) == pytest.approx(closed_form, rel=1e-10)


def test_profile_has_the_requested_grid():
    profile = rp.synthesize("A", length=1000.0, dx=0.05, seed=1, start=250.0, name="left")
    assert profile.n == 20_001 and profile.dx == 0.05
    assert profile.length == pytest.approx(1000.0) and profile.start == 250.0
    assert profile.name == "left"


def test_sines_are_the_same_road_as_the_ifft():
    fast = rp.synthesize("C", length=300.0, dx=0.05, seed=9)
    slow = rp.synthesize("C", length=300.0, dx=0.05, seed=9, method="sines")
    scale = np.std(fast.elevation)
    np.testing.assert_allclose(slow.elevation, fast.elevation, rtol=0, atol=1e-10 * scale)
    assert slow.meta["method"] == "sines"


def test_sines_match_a_direct_sum_of_cosines():
    # the textbook sum, written out independently of both methods
    with pytest.warns(UserWarning, match="cut to"):
        profile = rp.synthesize(gd_n0=1e-4, length=20.0, dx=0.1, seed=2, method="sines")
    count, dx = profile.n, profile.dx
    dn = 1 / (count * dx)
    k = np.arange(1, (count - 1) // 2 + 1)
    lo, hi = profile.meta["band"]
    x = dx * np.arange(count)
    rng = np.random.default_rng(2)
    edges = np.clip(np.arange(k[0], k[-1] + 2) - 0.5, lo / dn, hi / dn) * dn
    power = [band_integral(1e-4, 2.0, a, b) for a, b in zip(edges[:-1], edges[1:], strict=True)]
    phase = rng.uniform(0, 2 * np.pi, k.size)
    direct = sum(
        np.sqrt(2 * p) * np.cos(2 * np.pi * kk * dn * x + ph)
        for p, kk, ph in zip(power, k, phase, strict=True)
    )
    np.testing.assert_allclose(profile.elevation, direct, atol=1e-9 * np.std(direct))


def test_welch_psd_of_synthetic_roads_follows_the_target():
    ratios = []
    for seed in range(8):
        profile = rp.synthesize("B", length=1000.0, dx=0.05, seed=seed)
        thirds = rp.psd(profile).octave(3)
        inside = (thirds.n > 0.03) & (thirds.n < 2.5)
        ratios.append(thirds.gd[inside] / iso8608.model(thirds.n[inside], 64e-6))
    # each one-third octave band within 10 % of Gd(n0) (n/n0)^-2 on average over 8 roads
    np.testing.assert_allclose(np.mean(ratios, axis=0), 1.0, rtol=0.10)


def test_no_power_outside_the_band():
    profile = rp.synthesize(gd_n0=1e-4, length=1000.0, dx=0.05, seed=3, band=(0.1, 0.5))
    spectrum = rp.psd(profile, method="periodogram", window="boxcar")
    outside = (spectrum.n < 0.1 - spectrum.dn) | (spectrum.n > 0.5 + spectrum.dn)
    assert spectrum.gd[outside].max() < 1e-20 * spectrum.gd.max()


@pytest.mark.parametrize("letter", ["A", "B", "C"])
def test_synthetic_class_is_classified_back_for_19_of_20_seeds(letter):
    target = iso8608.class_gd_n0(letter)
    fits = [
        iso8608.fit(rp.synthesize(letter, length=1000.0, dx=0.05, seed=seed)) for seed in range(20)
    ]
    assert sum(f.road_class == letter for f in fits) >= 19
    errors = [abs(f.gd_n0 / target - 1) for f in fits]
    assert np.mean(errors) < 0.15


def test_sines_roads_are_classified_right():
    for letter, seed in (("A", 31), ("B", 32), ("C", 33)):
        profile = rp.synthesize(letter, length=1000.0, dx=0.05, seed=seed, method="sines")
        assert iso8608.classify(profile) == letter


def test_fitted_waviness_of_a_synthetic_road_is_close_to_two():
    profile = rp.synthesize("B", length=2000.0, dx=0.05, seed=5)
    result = iso8608.fit(profile, w=None)
    assert result.w == pytest.approx(2.0, abs=0.1)
    assert result.w_ci[0] < result.w < result.w_ci[1]


def test_same_seed_same_road_other_seed_other_road():
    one = rp.synthesize("B", length=200.0, dx=0.1, seed=42)
    again = rp.synthesize("B", length=200.0, dx=0.1, seed=42)
    other = rp.synthesize("B", length=200.0, dx=0.1, seed=43)
    np.testing.assert_array_equal(one.elevation, again.elevation)
    assert np.corrcoef(one.elevation, other.elevation)[0, 1] < 0.9


def test_seed_none_is_recorded_and_reproduces_the_road():
    first = rp.synthesize("B", length=200.0, dx=0.1)
    seed = first.meta["seed"]
    assert isinstance(seed, int)
    np.testing.assert_array_equal(
        rp.synthesize("B", length=200.0, dx=0.1, seed=seed).elevation, first.elevation
    )


def test_gd_n0_of_the_class_mean_gives_the_class_road():
    by_class = rp.synthesize("D", length=200.0, dx=0.1, seed=7)
    by_level = rp.synthesize(gd_n0=1024e-6, length=200.0, dx=0.1, seed=7)
    np.testing.assert_array_equal(by_class.elevation, by_level.elevation)


def test_meta_and_history_record_the_synthesis():
    profile = rp.synthesize("b", length=500.0, dx=0.05, seed=11, w=2.0)
    meta = profile.meta
    assert meta["road_class"] == "B" and meta["gd_n0"] == pytest.approx(64e-6)
    assert meta["w"] == 2.0 and meta["band"] == (0.011, 2.83)
    assert meta["seed"] == 11 and meta["method"] == "ifft"
    assert len(profile.history) == 1 and "synthesized" in profile.history[0]


def test_short_profile_cuts_the_band_with_a_warning():
    with pytest.warns(UserWarning, match="cut to"):
        profile = rp.synthesize("B", length=30.0, dx=0.05, seed=1)
    lo, hi = profile.meta["band"]
    assert lo == pytest.approx(1 / (2 * profile.n * profile.dx)) and hi == 2.83
    assert np.var(profile.elevation) == pytest.approx(band_integral(64e-6, 2, lo, hi), rel=1e-10)


def test_measured_spectrum_is_followed_with_its_variance():
    # a bent spectrum: slope -3 below 0.2 cycles/m, -1.5 above (log-log linear between knots)
    n = np.array([0.02, 0.2, 2.0])
    gd = np.array([1e-3 * 10**3, 1e-3, 1e-3 * 10**-1.5])
    spectrum = Spectrum(n, gd, name="bent")
    profile = rp.synthesize(spectrum=spectrum, length=2000.0, dx=0.05, seed=4, band=(0.02, 2.0))

    def target(f):
        return np.exp(np.interp(np.log(f), np.log(n), np.log(gd)))

    expected = sum(
        integrate.quad(target, a, b, epsrel=1e-12)[0] for a, b in [(0.02, 0.2), (0.2, 2)]
    )
    assert np.var(profile.elevation) == pytest.approx(expected, rel=1e-9)
    assert profile.meta["spectrum"] == "bent" and profile.meta["road_class"] is None
    thirds = rp.psd(profile).octave(3)
    inside = (thirds.n > 0.04) & (thirds.n < 1.8)
    np.testing.assert_allclose(thirds.gd[inside], target(thirds.n[inside]), rtol=0.35)


def test_road_from_a_measured_spectrum_has_the_measured_class(measured_profile):
    measured = measured_profile
    spectrum = rp.psd(measured, detrend="linear")
    with pytest.warns(UserWarning):
        measured_fit = iso8608.fit(spectrum)
    with pytest.warns(UserWarning, match="spectrum covers"):
        road = rp.synthesize(spectrum=spectrum, length=2000.0, dx=0.25, seed=1)
    with pytest.warns(UserWarning):
        road_fit = iso8608.fit(road)
    assert road_fit.road_class == measured_fit.road_class
    assert road_fit.gd_n0 == pytest.approx(measured_fit.gd_n0, rel=0.25)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({}, "exactly one"),
        ({"road_class": "B", "gd_n0": 1e-4}, "exactly one"),
        ({"road_class": "Z"}, "road_class"),
        ({"gd_n0": -1e-4}, "gd_n0"),
        ({"gd_n0": 1e-4, "w": np.nan}, "w"),
        ({"road_class": "B", "method": "fft"}, "method"),
        ({"road_class": "B", "seed": -1}, "seed"),
        ({"road_class": "B", "seed": 1.5}, "seed"),
        ({"road_class": "B", "band": (2.0, 1.0)}, "band"),
        ({"road_class": "B", "length": 0.0}, "length"),
        ({"road_class": "B", "dx": -0.1}, "dx"),
        ({"road_class": "B", "length": 0.1}, "samples"),
        ({"spectrum": [1, 2, 3]}, "spectrum"),
    ],
)
def test_bad_arguments_raise_profile_error_naming_them(kwargs, word):
    arguments = {"length": 100.0, "dx": 0.1} | kwargs
    with pytest.raises(ProfileError, match=word):
        rp.synthesize(**arguments)


def test_a_drawn_seed_fits_in_53_bits_and_makes_the_road_again():
    drawn = [rp.synthesize("B", length=20.0, dx=0.5) for _ in range(20)]
    seeds = [road.meta["seed"] for road in drawn]
    assert all(isinstance(s, int) and 0 <= s < 2**53 for s in seeds)
    assert len(set(seeds)) == len(seeds)
    again = rp.synthesize("B", length=20.0, dx=0.5, seed=seeds[0])
    np.testing.assert_array_equal(again.elevation, drawn[0].elevation)
