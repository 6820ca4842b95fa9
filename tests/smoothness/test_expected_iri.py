"""IRI from a spectrum: the Golden Car's response, the closed form against rp.iri of
synthesised roads, the inverse, and the published empirical relations."""

import warnings

import numpy as np
import pytest
from scipy import integrate

import roadprofile as rp
from roadprofile import ProfileError, iso8608
from roadprofile.smoothness.iri import iri_filter

K1, K2, C, MU = 653.0, 63.3, 6.0, 0.15  # ASTM E1926's Golden Car, written out again
V = 80.0 / 3.6  # m/s
BASE = 0.25  # m, the moving average of ASTM E1926


def car_gain(n):
    """|(zs' - zu') / v| per metre of road elevation at spatial frequency n, steady state.

    From the two equations of motion per unit sprung mass at s = 2 pi i n v (not from the
    state-space matrices of roadprofile.smoothness.iri), times the 250 mm average's sinc.
    """
    n = np.atleast_1d(n)
    out = np.empty(n.size)
    for i, ni in enumerate(n):
        s = 2j * np.pi * ni * V
        coupling = C * s + K2
        system = np.array([[s**2 + coupling, -coupling], [-coupling, MU * s**2 + coupling + K1]])
        zs, zu = np.linalg.solve(system, np.array([0.0, K1]))
        out[i] = abs(s * (zs - zu) / V)
    return out * np.abs(np.sinc(n * BASE))


def sine_response(n, dx, length=1500.0, skip=400.0):
    """Amplitude of rp.iri_filter's output on a unit sine road, by least squares."""
    x = np.arange(0.0, length, dx)
    filtered = iri_filter(rp.Profile(np.sin(2 * np.pi * n * x + 0.4), dx))
    keep = filtered.distance > skip  # past the start-up transient
    u = 2 * np.pi * n * filtered.distance[keep]
    basis = np.column_stack([np.cos(u), np.sin(u)])
    coef, *_ = np.linalg.lstsq(basis, filtered.elevation[keep], rcond=None)
    return np.hypot(*coef)


# -- the response --------------------------------------------------------------------------


def test_response_is_the_quarter_car_equations_of_motion_with_the_250_mm_average():
    n = np.geomspace(0.005, 5.0, 40)
    np.testing.assert_allclose(np.abs(iso8608.iri_response(n)), car_gain(n), rtol=1e-10)


@pytest.mark.parametrize("dx", [0.25, 0.1, 0.05])
@pytest.mark.parametrize("n", [0.031, 0.066, 0.27, 0.61, 1.43])
def test_discrete_response_is_what_iri_filter_does_to_a_sampled_sine(n, dx):
    if n >= 0.5 / dx:
        pytest.skip(f"n = {n} cycles/m is above the Nyquist frequency of dx = {dx} m")
    measured = sine_response(n, dx)
    assert measured == pytest.approx(abs(iso8608.iri_response(n, dx=dx)), rel=1e-6)


@pytest.mark.parametrize("n", [0.066, 0.61, 1.43])
def test_finely_sampled_filter_tends_to_the_continuous_response(n):
    # at dx = 0.01 m the base is 25 samples (0.25 m) and the held slope lags dx/2: the
    # amplitude differs from the continuous one by the hold's sinc(n dx), under 0.04 %
    measured = sine_response(n, 0.01, length=700.0)
    assert measured == pytest.approx(car_gain(n)[0], rel=5e-4)


def test_response_vanishes_at_zero_frequency_and_at_the_base_wavelength():
    # a constant grade and a 0.25 m sine are invisible to the IRI (ASTM E1926)
    assert abs(iso8608.iri_response(0.0)) == 0.0
    assert abs(iso8608.iri_response(4.0)) < 1e-15


# -- the closed form -----------------------------------------------------------------------


@pytest.mark.parametrize("dx", [None, 0.1, 0.25])
@pytest.mark.parametrize("w", [1.5, 2.0, 3.0])
def test_expected_iri_is_the_integral_of_the_response_by_adaptive_quadrature(w, dx):
    upper = 2.83 if dx is None else min(2.83, 0.5 / dx)

    def spectrum(n):
        return abs(iso8608.iri_response(n, dx=dx)) ** 2 * 64e-6 * (n / 0.1) ** -w

    power, _ = integrate.quad(spectrum, 0.011, upper, limit=500, epsabs=0, epsrel=1e-11)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the band cut at Nyquist for 0.25 m
        value = iso8608.expected_iri(64e-6, w, dx=dx)
    assert value == pytest.approx(1000 * np.sqrt(2 / np.pi * power), rel=1e-9)


# Tolerance: rp.synthesize gives every harmonic its exact amplitude (random phases only),
# so the IRI of 1 km scatters by about 0.6 % between seeds: with 10 seeds a class, the
# standard error of a class mean is 0.2 %, of the 40 pooled 0.1 %.
SEEDS_PER_CLASS = 10


@pytest.fixture(scope="module")
def synthetic_iris():
    """rp.iri of 10 roads of 1 km at 0.05 m and at 0.1 m for each class A-D."""
    out = {}
    for dx in (0.05, 0.1):
        for k, letter in enumerate("ABCD"):
            seeds = range(100 * k, 100 * k + SEEDS_PER_CLASS)
            out[dx, letter] = np.array(
                [rp.iri(rp.synthesize(letter, length=1000.0, dx=dx, seed=s)) for s in seeds]
            )
    return out


@pytest.mark.parametrize("letter", list("ABCD"))
def test_expected_iri_is_the_mean_iri_of_synthesised_roads_of_each_class(synthetic_iris, letter):
    gd_n0 = iso8608.class_gd_n0(letter)
    # at 0.05 m the base is the defined 250 mm and the hold negligible: the definition
    assert synthetic_iris[0.05, letter].mean() == pytest.approx(
        iso8608.expected_iri(gd_n0), rel=0.02
    )
    # at 0.1 m rp.iri averages over 0.3 m: 1.2 % less, which dx= accounts for
    assert synthetic_iris[0.1, letter].mean() == pytest.approx(
        iso8608.expected_iri(gd_n0, dx=0.1), rel=0.02
    )


def test_pooled_mean_iri_agrees_within_five_standard_errors(synthetic_iris):
    for dx, expected in ((0.05, None), (0.1, 0.1)):
        ratios = np.concatenate(
            [
                synthetic_iris[dx, c] / iso8608.expected_iri(iso8608.class_gd_n0(c), dx=expected)
                for c in "ABCD"
            ]
        )
        error = ratios.std(ddof=1) / np.sqrt(ratios.size)
        assert error < 0.002
        assert abs(ratios.mean() - 1.0) < 5 * error


def test_iri_of_a_road_at_another_waviness_and_level():
    gd_n0, w = 5e-5, 2.6
    roads = [rp.synthesize(gd_n0=gd_n0, w=w, length=1000.0, dx=0.05, seed=s) for s in range(8)]
    iris = [rp.iri(road) for road in roads]
    assert np.mean(iris) == pytest.approx(iso8608.expected_iri(gd_n0, w), rel=0.02)


def test_iri_scales_as_the_square_root_of_the_level():
    levels = np.array([16e-6, 64e-6, 4096e-6])
    values = iso8608.expected_iri(levels)
    np.testing.assert_allclose(values / values[0], np.sqrt(levels / levels[0]), rtol=1e-12)


def test_expected_iri_broadcasts_level_against_waviness():
    values = iso8608.expected_iri(np.array([16e-6, 64e-6]), np.array([[1.5], [2.0], [3.0]]))
    assert values.shape == (3, 2)
    assert values[1, 0] == pytest.approx(iso8608.expected_iri(16e-6, 2.0), rel=1e-12)
    assert isinstance(iso8608.expected_iri(16e-6), float)


def test_the_band_beyond_iso_8608_hardly_matters():
    inside = iso8608.expected_iri(64e-6)
    wide = iso8608.expected_iri(64e-6, band=(0.001, 100.0))
    assert inside < wide < inside * 1.0001


def test_gd_from_iri_inverts_expected_iri():
    gd_n0 = np.array([[3e-6], [64e-6], [0.01]])
    w = np.array([1.5, 2.0, 2.5, 3.0])
    iri = iso8608.expected_iri(gd_n0, w)
    np.testing.assert_allclose(iso8608.gd_from_iri(iri, w), np.broadcast_to(gd_n0, iri.shape))
    assert iso8608.gd_from_iri(iso8608.expected_iri(1e-4, dx=0.1), dx=0.1) == pytest.approx(1e-4)


def test_gd_from_iri_of_the_measured_iri_of_a_synthesised_road_is_its_class():
    road = rp.synthesize("C", length=2000.0, dx=0.05, seed=5)
    assert iso8608.class_of(iso8608.gd_from_iri(rp.iri(road))) == "C"


# -- the published empirical relations ------------------------------------------------------


def chrono_iri(gd_n0, w):
    """Project Chrono's RandomSurfaceTerrain: IRI = 2.21 sqrt(Phi0 1e6) exp(-0.356 (w - 2)
    + 0.13 (w - 2)^2), Phi0 = Phi(Omega0) [m^3] at Omega0 = 1 rad/m (its class A is 1e-6)."""
    phi0 = gd_n0 * (2 * np.pi * 0.1) ** w / (2 * np.pi)
    return 2.21 * np.sqrt(phi0 * 1e6) * np.exp(-0.356 * (w - 2) + 0.13 * (w - 2) ** 2)


def test_chronos_empirical_relation_agrees_at_the_standard_waviness():
    levels = iso8608.classes()["gd_n0_mean_m3"].to_numpy()[:5]
    ratio = chrono_iri(levels, 2.0) / iso8608.expected_iri(levels)
    np.testing.assert_allclose(ratio, 1.0, atol=0.03)  # 2.21 against our 2.167 per sqrt(Phi0)


# -- bad input -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args, kwargs, word",
    [
        ((0.0,), {}, "gd_n0"),
        ((-1e-6,), {}, "gd_n0"),
        (([1e-6, np.nan],), {}, "gd_n0"),
        (("B",), {}, "gd_n0"),
        ((1e-6, np.inf), {}, "w"),
        ((1e-6, "two"), {}, "w"),
        ((1e-6,), {"band": (2.0, 1.0)}, "band"),
        ((1e-6,), {"dx": 0.0}, "dx"),
        ((1e-6,), {"dx": 1.0, "band": (0.6, 2.0)}, "band"),  # all above Nyquist, 0.5
    ],
)
def test_bad_arguments_raise_profile_error_naming_them(args, kwargs, word):
    with pytest.raises(ProfileError, match=word):
        iso8608.expected_iri(*args, **kwargs)


@pytest.mark.parametrize("bad", [0.0, -2.0, np.nan, "rough"])
def test_gd_from_iri_refuses_a_non_positive_iri(bad):
    with pytest.raises(ProfileError, match="iri"):
        iso8608.gd_from_iri(bad)


def test_band_beyond_nyquist_is_cut_with_a_warning():
    with pytest.warns(UserWarning, match="cut"):
        coarse = iso8608.expected_iri(64e-6, dx=0.25)
    assert coarse == pytest.approx(iso8608.expected_iri(64e-6, band=(0.011, 2.0), dx=0.25))
