"""The rolling straightedge against its definition: gaps under a straightedge laid on the road."""

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.smoothness.straightedge import gaps_under
from roadprofile.unitsystem import FT_PER_M, IN_PER_M

DX = 0.01


def _road(z, dx=DX):
    return rp.Profile(np.asarray(z, dtype=float), dx)


def _flat(length=30.0):
    return np.zeros(int(round(length / DX)) + 1)


@pytest.mark.parametrize("method", ["rest", "ends"])
def test_a_flat_road_and_a_straight_grade_give_no_gap(method):
    x = np.arange(_flat().size) * DX
    for z in (_flat(), 0.03 * x):
        result = rp.straightedge(_road(z), method=method, tolerance=0.0)
        assert np.abs(result.deviation.to_numpy()).max() < 1e-12
        assert result.exceedances.empty


@pytest.mark.parametrize("method", ["rest", "ends"])
def test_a_dip_narrower_than_the_straightedge_gives_its_depth(method):
    z = _flat()
    x = np.arange(z.size) * DX
    z[(x >= 12.0) & (x < 12.8)] = -0.004
    result = rp.straightedge(_road(z), length=3.0, tolerance=0.001, method=method)
    assert result.deviation.max() == pytest.approx(0.004, abs=1e-12)
    row = result.exceedances.iloc[0]
    assert len(result.exceedances) == 1
    assert row["max_deviation_m"] == pytest.approx(0.004)
    # outer edges of the samples 12.00 .. 12.79: the 0.8 m of the dip
    assert row["start_m"] == pytest.approx(11.995) and row["end_m"] == pytest.approx(12.795)
    assert row["length_m"] == pytest.approx(0.8)


def test_a_one_sample_exceedance_is_one_sample_spacing_long():
    # each sample stands for the dx around it (roadprofile.smoothness.stretches): one sample
    # is dx long
    z = _flat()
    x = np.arange(z.size) * DX
    z[np.isclose(x, 12.0)] = -0.004
    row = rp.straightedge(_road(z), length=3.0, tolerance=0.001).exceedances.iloc[0]
    assert row["length_m"] == pytest.approx(DX)
    assert row["start_m"] == pytest.approx(12.0 - DX / 2)
    assert row["end_m"] == pytest.approx(12.0 + DX / 2)
    assert row["at_m"] == pytest.approx(12.0)


def test_a_length_is_rounded_to_whole_samples_as_every_base_length_is():
    # 0.35 m / 0.1 m is 3.4999999999999996 in floating point; nint(3.5) is 4 intervals,
    # as for the continuous IRI's window and the Ride Number's base (checks.whole_samples)
    result = rp.straightedge(rp.Profile(np.zeros(101), 0.1), length=0.35, tolerance=0.0)
    assert result.length == pytest.approx(0.4)


def test_a_freestanding_straightedge_rests_on_the_high_points_not_its_ends():
    # two narrow ridges 2 m apart: laid freely over them the straightedge rests on both and
    # bridges the road between (gap = ridge height); carried on its ends it lies on the
    # road, and the ridges stand above it (no gap)
    z = _flat(6.0)
    x = np.arange(z.size) * DX
    z[np.isclose(x, 2.0) | np.isclose(x, 4.0)] = 0.005
    ends = rp.straightedge(_road(z), length=3.0, method="ends", tolerance=0.0)
    rest = rp.straightedge(_road(z), length=3.0, method="rest", tolerance=0.0)
    centred = np.isclose(ends.deviation.index, 3.0)
    assert ends.deviation[centred].iloc[0] == pytest.approx(0.0, abs=1e-12)
    assert rest.deviation[centred].iloc[0] == pytest.approx(0.005, abs=1e-12)


def test_on_a_smooth_crest_the_freestanding_straightedge_rocks_without_a_gap():
    z = _flat(6.0)
    x = np.arange(z.size) * DX
    z += 0.005 * np.exp(-(((x - 3.0) / 0.3) ** 2))
    rest = rp.straightedge(_road(z), length=3.0, tolerance=0.0)
    assert rest.deviation[np.isclose(rest.deviation.index, 3.0)].iloc[0] < 1e-6


def test_rest_matches_a_brute_force_upper_hull():
    rng = np.random.default_rng(7)
    z = np.cumsum(rng.normal(size=240)) * 1e-3
    for m in (30, 31):
        window, _ = gaps_under(z, m, "rest")
        for i in range(0, z.size - m, 17):
            seg, best = z[i : i + m + 1], 0.0
            for c in (m / 2 - 1e-6, m / 2 + 1e-6):  # rocking on a point under its middle
                top = max(
                    (seg[a] + (seg[b] - seg[a]) * (c - a) / (b - a), a, b)
                    for a in range(m + 1)
                    for b in range(a + 1, m + 1)
                    if a <= c <= b
                )
                _, a, b = top
                j = np.arange(a, b + 1)
                line = seg[a] + (seg[b] - seg[a]) * (j - a) / (b - a)
                best = max(best, float((line - seg[a : b + 1]).max()))
            assert window[i] == pytest.approx(best, abs=1e-12)


def test_a_step_gives_a_gap_no_larger_than_the_step():
    z = _flat(10.0)
    x = np.arange(z.size) * DX
    z[x >= 5.0] += 0.01
    result = rp.straightedge(_road(z), length=3.0, tolerance=0.0)
    assert 0.0 < result.deviation.max() <= 0.01 + 1e-12


def test_us_units_give_inches_and_feet():
    z = _flat()
    x = np.arange(z.size) * DX
    z[(x >= 12.0) & (x < 12.8)] = -0.004
    si = rp.straightedge(_road(z), tolerance=0.001)
    us = rp.straightedge(_road(z), tolerance=0.001, units="us")
    assert us.deviation.name == "deviation_in" and us.deviation.index.name == "distance_ft"
    assert us.deviation.max() == pytest.approx(si.deviation.max() * IN_PER_M)
    assert list(us.exceedances.columns) == [
        "start_ft", "end_ft", "length_ft", "max_deviation_in", "at_ft", "filled_ft"
    ]
    assert us.exceedances["start_ft"].iloc[0] == pytest.approx((12.0 - DX / 2) * FT_PER_M)


def test_the_stretch_says_how_much_rests_on_filled_data():
    z = _flat()
    x = np.arange(z.size) * DX
    z[(x >= 12.0) & (x < 12.8)] = -0.004
    road = rp.Profile(z, DX, meta={"gaps": [(12.5, 13.5)]})
    row = rp.straightedge(road, tolerance=0.001).exceedances.iloc[0]
    assert row["filled_m"] == pytest.approx(12.795 - 12.5)  # the stretch ends at 12.79 + dx/2


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"length": 0.02}, "length"),
        ({"length": -1}, "length"),
        ({"length": 100.0}, "length"),
        ({"tolerance": -0.001}, "tolerance"),
        ({"tolerance": "x"}, "tolerance"),
        ({"method": "laser"}, "method"),
        ({"units": "imperial"}, "units"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    with pytest.raises(rp.ProfileError, match=f"^{name}:"):
        rp.straightedge(_road(_flat()), **kwargs)


def test_a_profile_is_required():
    with pytest.raises(rp.ProfileError, match="^profile:"):
        rp.straightedge(np.zeros(100))
