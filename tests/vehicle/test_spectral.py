"""random_response: closed-form RMS against the road's own integral, a quarter car, quad and
simulate on long synthetic roads."""

import math
import warnings

import numpy as np
import pytest
from scipy import integrate

import roadprofile as rp
from roadprofile import ProfileError
from vehicle.halfcar import OUTPUTS, HalfCar
from vehicle.simulate import simulate
from vehicle.spectral import random_response

BAND = (0.011, 2.83)
N0 = 0.1
GD_B = 64e-6  # ISO 8608 class B: 32e-6 to 128e-6 m^3, geometric mean 64e-6


def power_law_variance(gd_n0, w, lo, hi):
    """Integral of Gd(n0) (n/n0)^-w over [lo, hi], by hand."""
    if w == 1:
        return gd_n0 * N0 * math.log(hi / lo)
    return gd_n0 * N0**w * (hi ** (1 - w) - lo ** (1 - w)) / (1 - w)


def quarter_car_frf(omega, ms, mu, k, c, kt, ct):
    """Body, wheel, deflection and tyre force per metre of road of a 2-DOF quarter car.

    ms zs'' = -k (zs - zu) - c (zs' - zu');
    mu zu'' = k (zs - zu) + c (zs' - zu') - kt (zu - r) - ct (zu' - r').
    """
    s = 1j * omega
    susp = k + c * s
    tyre = kt + ct * s
    a11 = ms * s**2 + susp
    a22 = mu * s**2 + susp + tyre
    det = a11 * a22 - susp**2
    zu = a11 * tyre / det
    zs = susp * tyre / det
    return {"body": zs, "wheel": zu, "defl": zs - zu, "tyre": tyre * (1 - zu)}


def quad_rms(gain, gd, lo, hi, speed, breaks_hz):
    """sqrt(integral |H(2 pi n v)|^2 Gd(n) dn) by adaptive quadrature in ln n."""

    def integrand(u):
        n = math.exp(u)
        return gain(2 * math.pi * n * speed) * gd(n) * n

    points = [math.log(f / speed) for f in breaks_hz if lo < f / speed < hi]
    value, _ = integrate.quad(
        integrand, math.log(lo), math.log(hi), points=points, limit=500, epsrel=1e-11
    )
    return math.sqrt(value)


@pytest.fixture(scope="module")
def car():
    return HalfCar()


def test_road_rms_is_root_of_band_integral_of_gd(car):
    rms = random_response(car, "B", 60)
    expected = math.sqrt(power_law_variance(GD_B, 2.0, *BAND))
    assert rms["front_road_m"] == pytest.approx(expected, rel=1e-9)
    assert rms["rear_road_m"] == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("w", [1.0, 2.5, 3.0])
def test_road_rms_follows_the_waviness(car, w):
    rms = random_response(car, 1e-5, 90, w=w, band=(0.05, 2.0))
    expected = math.sqrt(power_law_variance(1e-5, w, 0.05, 2.0))
    assert rms["front_road_m"] == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("speed_kmh", [30, 110])
def test_decoupled_half_car_axles_respond_as_quarter_cars(speed_kmh):
    # Iy = m a1 a2 makes the body two point masses over the axles, m a2/L and m a1/L
    car = HalfCar(Iy=2290.0 * 1.38 * 1.26)
    length = car.a1 + car.a2
    v = speed_kmh / 3.6
    rms = random_response(car, "C", speed_kmh)
    gd = lambda n: 4 * GD_B * (n / N0) ** -2.0  # noqa: E731
    axles = (
        ("front", car.m * car.a2 / length, car.m1, car.k1, car.c1, car.kt1, car.ct1),
        ("rear", car.m * car.a1 / length, car.m2, car.k2, car.c2, car.kt2, car.ct2),
    )
    for side, *parameters in axles:
        breaks = [0.9, 1.2, 8.0, 8.4]
        for part, column in (
            ("wheel", f"{side}_wheel_m"),
            ("defl", f"{side}_susp_defl_m"),
            ("tyre", f"{side}_tyre_force_n"),
        ):

            def gain(omega, part=part, parameters=parameters):
                return abs(quarter_car_frf(omega, *parameters)[part]) ** 2

            expected = quad_rms(gain, gd, *BAND, v, breaks)
            assert rms[column] == pytest.approx(expected, rel=1e-7), (side, column)


def test_body_acceleration_agrees_with_adaptive_quadrature_of_the_frf(car):
    speed_kmh, v = 80, 80 / 3.6
    rms = random_response(car, "A", speed_kmh)

    def gain(omega, column):
        value = car.frf([omega / (2 * math.pi)], speed_kmh)[column].iloc[0]
        return abs(value) ** 2

    gd = lambda n: 16e-6 * (n / N0) ** -2.0  # noqa: E731
    breaks = car.modes()["frequency_hz"].tolist()
    for column in ("body_acc_mps2", "pitch_acc_radps2"):
        expected = quad_rms(lambda o, c=column: gain(o, c), gd, *BAND, v, breaks)
        assert rms[column] == pytest.approx(expected, rel=1e-7), column


def test_rms_converges_as_the_grid_is_refined(car):
    fine = random_response(car, "B", 100, n_points=16000)
    for count, tolerance in ((1000, 1e-8), (4000, 1e-10)):
        coarse = random_response(car, "B", 100, n_points=count)
        np.testing.assert_allclose(coarse, fine, rtol=tolerance)


@pytest.fixture(scope="module")
def long_road():
    return rp.synthesize("B", length=5000.0, dx=0.05, seed=20240611, band=BAND)


@pytest.mark.parametrize("speed_kmh", [40, 100])
def test_simulated_rms_on_a_long_class_b_road_agrees_with_the_closed_form(
    car, long_road, speed_kmh
):
    response = simulate(car, long_road, speed_kmh)
    simulated = np.sqrt((response**2).mean())
    closed = random_response(car, "B", speed_kmh)
    columns = [
        "body_disp_m",
        "body_vel_mps",
        "body_acc_mps2",
        "pitch_acc_radps2",
        "front_susp_defl_m",
        "rear_susp_defl_m",
        "front_tyre_force_n",
        "rear_tyre_force_n",
    ]
    np.testing.assert_allclose(simulated[columns], closed[columns], rtol=0.02)


def test_result_is_indexed_by_simulate_columns(car):
    rms = random_response(car, "A", 50)
    assert list(rms.index) == list(OUTPUTS)
    assert rms.name == "rms"
    assert (rms > 0).all()
    assert rms.attrs["freq_hz"] == pytest.approx((0.011 * 50 / 3.6, 2.83 * 50 / 3.6))


def test_class_letter_equals_its_geometric_mean_gd_n0(car):
    by_letter = random_response(car, "B", 70)
    np.testing.assert_allclose(random_response(car, " b ", 70), by_letter, rtol=1e-12)
    np.testing.assert_allclose(random_response(car, GD_B, 70), by_letter, rtol=1e-12)
    # each class is 4 times the PSD of the previous: twice the RMS
    np.testing.assert_allclose(random_response(car, "C", 70), 2 * by_letter, rtol=1e-12)


def test_spectrum_of_the_class_model_gives_the_class_response(car):
    n = np.geomspace(0.005, 5.0, 40)  # wider than the band: cut to it
    spectrum = rp.Spectrum(n, GD_B * (n / N0) ** -2.0)
    np.testing.assert_allclose(
        random_response(car, spectrum, 90), random_response(car, "B", 90), rtol=1e-10
    )


def test_spectrum_with_another_waviness_matches_the_w_keyword(car):
    n = np.geomspace(0.01, 3.0, 7)
    spectrum = rp.Spectrum(n, 2e-5 * (n / N0) ** -2.7)
    np.testing.assert_allclose(
        random_response(car, spectrum, 45), random_response(car, 2e-5, 45, w=2.7), rtol=1e-10
    )


def test_spectrum_is_zero_outside_its_frequency_range(car):
    n = np.geomspace(0.05, 1.0, 30)
    spectrum = rp.Spectrum(n, GD_B * (n / N0) ** -2.0)
    rms = random_response(car, spectrum, 60)
    np.testing.assert_allclose(rms, random_response(car, "B", 60, band=(0.05, 1.0)), rtol=1e-10)
    expected = math.sqrt(power_law_variance(GD_B, 2.0, 0.05, 1.0))
    assert rms["front_road_m"] == pytest.approx(expected, rel=1e-9)


def test_under_resolved_lightly_damped_car_warns(car):
    light = car.replace(c1=50.0, c2=50.0, ct1=0.0, ct2=0.0)
    with pytest.warns(RuntimeWarning, match="n_points"):
        random_response(light, "A", 100, n_points=1000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        random_response(car, "A", 100)


@pytest.mark.parametrize(
    "kwargs, parameter",
    [
        ({"road": "Z"}, "road"),
        ({"road": -1e-6}, "road"),
        ({"road": 0.0}, "road"),
        ({"road": float("nan")}, "road"),
        ({"road": True}, "road"),
        ({"road": None}, "road"),
        ({"road": [1e-6]}, "road"),
        ({"speed_kmh": 0}, "speed_kmh"),
        ({"speed_kmh": -30}, "speed_kmh"),
        ({"speed_kmh": "fast"}, "speed_kmh"),
        ({"band": (2.0, 1.0)}, "band"),
        ({"band": (0.0, 1.0)}, "band"),
        ({"band": "ab"}, "band"),
        ({"band": (0.011, float("inf"))}, "band"),
        ({"w": float("nan")}, "w"),
        ({"w": "2"}, "w"),
        ({"n_points": 10}, "n_points"),
        ({"n_points": 4000.0}, "n_points"),
        ({"n_points": True}, "n_points"),
    ],
)
def test_bad_arguments_raise_profile_error_naming_them(car, kwargs, parameter):
    arguments = {"road": "A", "speed_kmh": 60} | kwargs
    with pytest.raises(ProfileError, match=parameter):
        random_response(car, arguments.pop("road"), arguments.pop("speed_kmh"), **arguments)


def test_spectrum_errors_name_the_problem(car):
    n = np.geomspace(5.0, 10.0, 5)
    outside = rp.Spectrum(n, np.full(5, 1e-6))
    with pytest.raises(ProfileError, match="band"):
        random_response(car, outside, 60)
    inside = rp.Spectrum(np.array([0.1, 1.0]), np.array([1e-6, 1e-7]))
    with pytest.raises(ProfileError, match="w"):
        random_response(car, inside, 60, w=2.0)
    flat = rp.Spectrum(np.array([0.0, 0.1, 1.0]), np.array([1e-6, 0.0, 1e-7]))
    with pytest.raises(ProfileError, match="road"):
        random_response(car, flat, 60)


def test_car_must_be_a_half_car():
    with pytest.raises(ProfileError, match="car"):
        random_response({"m": 2290.0}, "A", 60)
