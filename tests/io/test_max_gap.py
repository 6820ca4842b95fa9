"""The numbers the `max_gap` docstrings state: what filling 0.5 m gaps does to the IRI."""

import io
import warnings

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.io import MAX_GAP

SEEDS = range(20)


def with_gaps(road, fraction, gap, rng):
    """`road` as a CSV stream with `fraction` of its length in gaps of `gap` [m] (empty fields)."""
    lost = int(round(gap / road.dx)) - 1  # missing samples in a gap between measured ones
    count = int(fraction * road.length / gap)
    starts = rng.choice(np.arange(5, road.n - 5 - lost, lost + 1), count, replace=False)
    z = road.elevation.copy()
    for s in starts:
        z[s : s + lost] = np.nan
    rows = "".join(
        f"{x!r},{'' if np.isnan(e) else repr(e)}\n"
        for x, e in zip(road.distance.tolist(), z.tolist(), strict=True)
    )
    return io.BytesIO(("distance_m,elevation_m\n" + rows).encode())


def iri_errors(dx, fraction, gap=MAX_GAP):
    errors = []
    for seed in SEEDS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the band cut to the Nyquist frequency at 0.25 m
            road = rp.synthesize("A", length=1000.0, dx=dx, seed=seed)
        stream = with_gaps(road, fraction, gap, np.random.default_rng(1000 + seed))
        filled = rp.read(stream, format="csv", gaps="interpolate", max_gap=gap)
        assert len(filled.meta["gaps"]) == int(fraction * road.length / gap)
        errors.append(rp.iri(filled) / rp.iri(road) - 1)
    return np.array(errors)


@pytest.mark.parametrize("dx, mean", [(0.25, -0.007), (0.05, -0.009)])
def test_ten_percent_in_filled_half_metre_gaps_reads_about_one_percent_low(dx, mean):
    errors = iri_errors(dx, 0.10)
    assert errors.mean() == pytest.approx(mean, abs=0.001)
    assert errors.min() > -0.015 and errors.max() < 0.001  # low, or within 0.1 %


@pytest.mark.parametrize("dx", [0.25, 0.05])
def test_one_percent_filled_is_under_three_tenths_of_a_percent(dx):
    assert np.abs(iri_errors(dx, 0.01)).max() < 0.003


def test_longer_gaps_cost_more():
    one, two = iri_errors(0.05, 0.10, gap=1.0), iri_errors(0.05, 0.10, gap=2.0)
    assert one.mean() == pytest.approx(-0.023, abs=0.002)
    assert two.mean() == pytest.approx(-0.050, abs=0.003)


def test_a_chord_misses_a_sine_by_one_minus_cos():
    # the docstrings' arithmetic: a chord over L = 0.5 m centred on a crest of a sine
    for wavelength, error in ((1.3, 0.65), (3.5, 0.10)):
        x = np.linspace(-MAX_GAP / 2, MAX_GAP / 2, 2001)
        sine = np.cos(2 * np.pi * x / wavelength)
        chord = np.full_like(x, sine[0])
        assert np.max(sine - chord) == pytest.approx(1 - np.cos(np.pi * MAX_GAP / wavelength))
        assert np.max(sine - chord) == pytest.approx(error, abs=0.005)
