"""Tests for vehicle.iso2631: ISO 2631-1 weightings, aw, VDV, MTVV, crest factor, comfort."""

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest
from scipy import signal

import roadprofile as rp
from vehicle.iso2631 import (
    COMFORT_SCALE,
    WEIGHTINGS,
    ComfortResult,
    comfort_label,
    iso2631,
    weighted_acceleration,
    weighting_filter,
    weighting_response,
)

# ISO 2631-1:1997 Tables 3 and 4: weighting factors x 1000 at the nominal one-third-octave
# centres, as printed (strings keep the printed precision). Transcriptions of the tables in
# public code were compared; only rows on which the transcriptions agree are kept. Wd at
# 10 Hz is printed 212, which contradicts the standard's own Annex A definition (201.7) and
# the smooth curve between 253 at 8 Hz and 161 at 12.5 Hz: it is left out (-).
TABLE_3 = """
    Hz           k       d       c
    0.5        418     853     843
    0.63       459     944     929
    0.8        477     992     972
    1.0        482    1011     991
    1.25       484    1008    1000
    1.6        494     968    1007
    2.0        531     890    1012
    2.5        631     776    1017
    3.15       804     642    1022
    4.0        967     512    1024
    5.0       1039     409    1013
    6.3       1054     323     974
    8.0       1036     253     891
    10.0       988       -     776
    12.5       902     161     647
    16.0       768     125     512
    20.0       636     100     409
    25.0       513      80     325
    31.5       405    63.2     256
    40.0       314    49.4     199
    50.0       246    38.8     156
    63.0       186    29.5     118
    80.0       132    21.1    84.4
"""
TABLE_4 = """
    Hz           f
    0.02      24.2
    0.025     37.7
    0.0315    59.7
    0.04      97.1
    0.05       157
    0.063      267
    0.08       461
    0.1        695
    0.125      895
    0.16      1006
    0.2        992
    0.25       854
    0.315      619
    0.4        384
    0.5        224
    0.63       116
    0.8       53.0
    1.0       23.5
    1.25      9.98
    1.6       3.77
    2.0       1.55
    2.5       0.64
    3.15      0.25
    4.0      0.097
"""


def printed_table(*texts):
    """{weighting: {frequency [Hz]: factor x 1000 as printed}} of tables laid out as above."""
    table = {}
    for text in texts:
        header, *rows = (line.split() for line in text.strip().splitlines())
        for hz, *factors in rows:
            for weighting, printed in zip(header[1:], factors, strict=True):
                if printed != "-":
                    table.setdefault(weighting, {})[float(hz)] = printed
    return table


TABLE = printed_table(TABLE_3, TABLE_4)


def unit_of_last_digit(printed):
    return 10.0 ** -len(printed.partition(".")[2])


def ramped_sine(amplitude, freq, fs, duration, ramp=4.0):
    """A sine whose amplitude rises smoothly (sin^2) over ``ramp`` s: no start transient."""
    t = np.arange(round(duration * fs)) / fs
    envelope = np.where(t < ramp, np.sin(np.pi * t / (2 * ramp)) ** 2, 1.0)
    return amplitude * envelope * np.sin(2 * np.pi * freq * t), envelope


def analog_wk_polynomials():
    """Wk as b(s)/a(s), multiplied out here from Annex A's factors (independent of the module)."""
    corners = dict(f1=0.4, f2=100.0, f3=12.5, f5=2.37, f6=3.35)
    w = {name: 2 * np.pi * f for name, f in corners.items()}
    q = 1 / np.sqrt(2)
    b = np.polymul([1.0, 0.0, 0.0], [w["f2"] ** 2])
    a = np.polymul([1.0, w["f1"] / q, w["f1"] ** 2], [1.0, w["f2"] / q, w["f2"] ** 2])
    b = np.polymul(b, [1 / w["f3"], 1.0])
    a = np.polymul(a, [1 / w["f3"] ** 2, 1 / (0.63 * w["f3"]), 1.0])
    b = np.polymul(b, (2.37 / 3.35) ** 2 * np.array([1 / w["f5"] ** 2, 1 / (0.91 * w["f5"]), 1]))
    a = np.polymul(a, [1 / w["f6"] ** 2, 1 / (0.91 * w["f6"]), 1.0])
    return b, a


# --- the analytic weightings against the standard's tables --------------------------------


@pytest.mark.parametrize("weighting", sorted(TABLE))
def test_analytic_weighting_matches_the_printed_table_to_its_last_digit(weighting):
    for freq, printed in TABLE[weighting].items():
        factor = 1000 * abs(weighting_response(freq, weighting))
        assert factor == pytest.approx(float(printed), abs=unit_of_last_digit(printed)), (
            f"W{weighting} at {freq} Hz"
        )


def test_wk_is_0_482_at_1_hz_1_039_at_5_hz_and_0_768_at_16_hz():
    factors = np.abs(weighting_response([1.0, 5.0, 16.0], "k"))
    np.testing.assert_allclose(factors, [0.482, 1.039, 0.768], atol=1e-3)


def test_weightings_vanish_at_zero_frequency_and_fall_as_f_cubed_far_above_100_hz():
    for name in ("k", "d", "c"):
        assert weighting_response(0.0, name) == 0
        ratio = abs(weighting_response(2000.0, name)) / abs(weighting_response(4000.0, name))
        assert ratio == pytest.approx(8.0, rel=0.01)  # -2 (low-pass) -1 (a-v transition)


def test_weighting_name_accepts_the_w_prefix():
    assert weighting_response(5.0, "Wk") == weighting_response(5.0, "k")
    assert weighting_response(5.0, "WD") == weighting_response(5.0, "d")


def test_response_of_an_array_has_its_shape_and_of_a_scalar_is_complex():
    assert isinstance(weighting_response(3.0), complex)
    assert weighting_response(np.ones((2, 3))).shape == (2, 3)


# --- the digital filter against the analytic response -------------------------------------


@pytest.mark.parametrize("fs", [200.0, 400.0, 1000.0])
@pytest.mark.parametrize("weighting", ["k", "d", "j"])
def test_digital_filter_magnitude_is_within_1_percent_below_fs_over_20(fs, weighting):
    sos = weighting_filter(fs, weighting)
    for top, tolerance in ((fs / 20, 0.01), (fs / 10, 0.035)):
        freq = np.geomspace(0.04, min(top, 100.0), 400)
        digital = np.abs(signal.sosfreqz(sos, worN=freq, fs=fs)[1])
        np.testing.assert_allclose(digital, np.abs(weighting_response(freq, weighting)),
                                   rtol=tolerance)  # fmt: skip


def test_digital_wf_follows_the_analytic_motion_sickness_weighting():
    fs = 20.0
    freq = np.geomspace(0.01, 0.63, 300)
    digital = np.abs(signal.sosfreqz(weighting_filter(fs, "f"), worN=freq, fs=fs)[1])
    np.testing.assert_allclose(digital, np.abs(weighting_response(freq, "f")), rtol=0.01)


def test_digital_filter_leaves_out_a_low_pass_above_nyquist_and_stays_accurate():
    fs = 100.0  # f2 = 100 Hz is above fs / 2
    freq = np.geomspace(0.1, fs / 20, 200)
    digital = np.abs(signal.sosfreqz(weighting_filter(fs, "k"), worN=freq, fs=fs)[1])
    np.testing.assert_allclose(digital, np.abs(weighting_response(freq, "k")), rtol=0.01)


def test_weighting_applied_by_fft_and_by_iir_agrees_with_lsim_of_the_analog_filter():
    fs, n = 1000.0, 20_000
    rng = np.random.default_rng(1)
    lowpass = signal.butter(4, 30.0, fs=fs, output="sos")
    x = signal.sosfiltfilt(lowpass, rng.normal(size=n))
    _, reference, _ = signal.lsim(analog_wk_polynomials(), x, np.arange(n) / fs)
    scale = np.sqrt(np.mean(reference**2))
    for method, tolerance in (("fft", 0.005), ("iir", 0.015)):
        weighted = weighted_acceleration(x, fs, method=method)
        assert np.sqrt(np.mean((weighted - reference) ** 2)) / scale < tolerance, method
        assert iso2631(x, fs, method=method).aw == pytest.approx(scale, rel=0.002)


# --- aw, VDV, MTVV, crest factor of sines ---------------------------------------------------


@pytest.mark.parametrize("method", ["fft", "iir"])
@pytest.mark.parametrize("freq", [1.0, 4.0, 8.0])
def test_steady_weighted_sine_has_rms_of_weighting_times_amplitude_over_sqrt2(freq, method):
    fs, amplitude = 400.0, 0.7
    t = np.arange(round(40 * fs)) / fs
    weighted = weighted_acceleration(amplitude * np.sin(2 * np.pi * freq * t), fs, method=method)
    steady = weighted[t >= 20]  # skip the start transient
    expected = abs(weighting_response(freq)) * amplitude / np.sqrt(2)
    assert np.sqrt(np.mean(steady**2)) == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("method", ["fft", "iir"])
@pytest.mark.parametrize("freq", [1.0, 4.0, 8.0])
def test_sine_aw_vdv_mtvv_and_crest_factor_follow_their_closed_forms(freq, method):
    fs, amplitude, duration = 400.0, 0.7, 64.0
    x, envelope = ramped_sine(amplitude, freq, fs, duration)
    result = iso2631(x, fs, method=method)
    weighted_amplitude = abs(weighting_response(freq)) * amplitude
    # aw^2 = B^2/2 mean(r^2); VDV^4 = integral (B r sin)^4 dt = B^4 3/8 integral r^4 dt
    aw = weighted_amplitude / np.sqrt(2) * np.sqrt(np.mean(envelope**2))
    vdv = weighted_amplitude * (3 / 8 * np.sum(envelope**4) / fs) ** 0.25
    assert result.aw == pytest.approx(aw, rel=3e-3)
    assert result.vdv == pytest.approx(vdv, rel=3e-3)
    assert result.mtvv == pytest.approx(weighted_amplitude / np.sqrt(2), rel=3e-3)
    assert result.peak == pytest.approx(weighted_amplitude, rel=3e-3)
    assert result.duration_s == duration


def test_vdv_of_a_steady_sine_is_amplitude_times_three_eighths_of_duration_to_one_quarter():
    fs, amplitude, duration = 400.0, 1.3, 100.0
    x, envelope = ramped_sine(amplitude, 5.0, fs, duration, ramp=1.0)
    weighted_amplitude = abs(weighting_response(5.0)) * amplitude
    expected = weighted_amplitude * (3 / 8 * duration) ** 0.25
    assert iso2631(x, fs).vdv == pytest.approx(expected, rel=0.005)  # the 1 s ramp: -0.4 %


def test_crest_factor_of_a_steady_sine_is_sqrt2_and_mtvv_equals_aw():
    x, _ = ramped_sine(1.0, 4.0, 400.0, 200.0, ramp=2.0)
    result = iso2631(x, 400.0)
    assert result.crest_factor == pytest.approx(np.sqrt(2), rel=0.005)
    assert result.mtvv == pytest.approx(result.aw, rel=0.005)
    assert result.basic_method_sufficient


def test_mtvv_is_the_largest_one_second_running_rms_computed_by_pandas():
    fs = 200.0
    rng = np.random.default_rng(7)
    x = rng.normal(size=6000) * np.linspace(0.2, 1.5, 6000)
    weighted = pd.Series(weighted_acceleration(x, fs))
    running = np.sqrt(weighted.pow(2).rolling(int(fs)).mean())
    result = iso2631(x, fs)
    assert result.mtvv == pytest.approx(running.max(), rel=1e-9)
    assert result.mtvv >= result.aw


def test_mtvv_of_a_burst_is_the_rms_of_the_burst_not_of_the_record():
    fs, freq = 400.0, 8.0
    t = np.arange(round(6 * fs)) / fs
    envelope = np.clip(np.minimum(t, 6 - t), 0, 1) ** 2  # 1 s ramps, 4 s at full amplitude
    burst = envelope * np.sin(2 * np.pi * freq * t)
    x = np.concatenate([np.zeros(round(20 * fs)), burst, np.zeros(round(20 * fs))])
    result = iso2631(x, fs)
    assert result.mtvv == pytest.approx(abs(weighting_response(freq)) / np.sqrt(2), rel=0.01)
    assert result.mtvv_ratio > 1.5
    assert not result.basic_method_sufficient


def test_a_shock_has_crest_factor_above_9_and_asks_for_more_than_aw():
    fs = 400.0
    x = np.zeros(round(30 * fs))
    x[6000:6020] = 20.0 * np.sin(np.pi * np.arange(20) / 20)  # a 50 ms half-sine bump
    result = iso2631(x, fs)
    assert result.crest_factor > 9
    assert result.vdv_ratio > 1.75
    assert not result.basic_method_sufficient


def test_zero_acceleration_gives_zero_values_and_undefined_ratios():
    result = iso2631(np.zeros(1000), 400.0)
    assert result.aw == result.vdv == result.mtvv == result.peak == 0
    assert math.isnan(result.crest_factor) and math.isnan(result.vdv_ratio)
    assert result.comfort == "not uncomfortable"


def test_horizontal_weighting_uses_wd():
    x, _ = ramped_sine(1.0, 1.0, 200.0, 30.0)
    k, d = iso2631(x, 200.0), iso2631(x, 200.0, weighting="d")
    assert d.weighting == "d" and k.weighting == "k"
    assert d.aw / k.aw == pytest.approx(
        abs(weighting_response(1.0, "d")) / abs(weighting_response(1.0, "k")), rel=2e-3
    )


# --- the result object --------------------------------------------------------------------


def test_result_is_frozen_and_its_series_has_unit_suffixed_names():
    x, _ = ramped_sine(1.0, 4.0, 400.0, 10.0)
    result = iso2631(pd.Series(x), 400.0)
    assert isinstance(result, ComfortResult)
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.aw = 0.0
    series = result.to_series()
    assert series["aw_mps2"] == result.aw and series["vdv_mps1_75"] == result.vdv
    assert series["mtvv_mps2"] == result.mtvv and series["peak_mps2"] == result.peak
    assert series["comfort"] == result.comfort and series["duration_s"] == 10.0


def test_input_is_not_modified():
    x = np.random.default_rng(3).normal(size=800)
    copy = x.copy()
    iso2631(x, 400.0)
    iso2631(x, 400.0, method="iir")
    np.testing.assert_array_equal(x, copy)


# --- the comfort reaction scale -----------------------------------------------------------


@pytest.mark.parametrize(
    ("aw", "label"),
    [
        (0.0, "not uncomfortable"),
        (0.3149, "not uncomfortable"),
        (0.315, "a little uncomfortable"),
        (math.sqrt(0.5 * 0.63) - 1e-9, "a little uncomfortable"),
        (math.sqrt(0.5 * 0.63), "fairly uncomfortable"),
        (math.sqrt(0.8 * 1.0), "uncomfortable"),
        (math.sqrt(1.25 * 1.6) - 1e-9, "uncomfortable"),
        (math.sqrt(1.25 * 1.6), "very uncomfortable"),
        (math.sqrt(2.0 * 2.5), "extremely uncomfortable"),
        (30.0, "extremely uncomfortable"),
    ],
)
def test_comfort_label_at_the_boundaries(aw, label):
    assert comfort_label(aw) == label


def test_every_comfort_label_lies_inside_its_printed_band():
    bands = {label: (low, high) for label, low, high in COMFORT_SCALE}
    for aw in np.geomspace(1e-3, 20.0, 2000):
        low, high = bands[comfort_label(aw)]
        assert low <= aw <= high


def test_comfort_labels_rise_with_aw():
    order = [label for label, _, _ in COMFORT_SCALE]
    ranks = [order.index(comfort_label(aw)) for aw in np.linspace(0, 5, 500)]
    assert ranks == sorted(ranks) and set(ranks) == set(range(len(order)))


# --- errors -------------------------------------------------------------------------------


@pytest.mark.parametrize("fs", [0, -400.0, math.nan, math.inf, "400", True, None])
def test_bad_sampling_frequency_is_an_error_naming_fs(fs):
    with pytest.raises(rp.ProfileError, match="fs"):
        iso2631(np.zeros(1000), fs)


@pytest.mark.parametrize(
    "acceleration",
    [np.zeros((10, 100)), np.array([]), np.array([0.0, math.nan] * 500), ["a"] * 500,
     pd.DataFrame({"a": np.zeros(500)}), np.zeros(399)],
)  # fmt: skip
def test_bad_acceleration_is_an_error_naming_acceleration(acceleration):
    with pytest.raises(rp.ProfileError, match="acceleration"):
        iso2631(acceleration, 400.0)


def test_unknown_weighting_or_method_is_an_error_naming_it():
    with pytest.raises(rp.ProfileError, match="weighting"):
        iso2631(np.zeros(500), 400.0, weighting="x")
    with pytest.raises(rp.ProfileError, match="weighting"):
        weighting_response(1.0, weighting=3)
    with pytest.raises(rp.ProfileError, match="method"):
        iso2631(np.zeros(500), 400.0, method="wavelet")


def test_sampling_too_slow_for_the_filter_is_an_error_naming_fs():
    with pytest.raises(rp.ProfileError, match="fs"):
        weighting_filter(20.0, "k")  # below twice the 12.5 Hz corner


@pytest.mark.parametrize("aw", [-0.1, math.nan, math.inf, "0.5", None])
def test_bad_aw_for_comfort_label_is_an_error_naming_aw(aw):
    with pytest.raises(rp.ProfileError, match="aw"):
        comfort_label(aw)


def test_negative_or_nonfinite_frequency_is_an_error_naming_freq_hz():
    for freq in (-1.0, [1.0, math.nan]):
        with pytest.raises(rp.ProfileError, match="freq_hz"):
            weighting_response(freq)


def test_every_weighting_has_a_filter_and_a_response():
    for name, w in WEIGHTINGS.items():
        assert weighting_filter(1000.0, name).shape[1] == 6
        assert abs(weighting_response(w.f1 * 10, name)) > 0
