"""`average` and `repeatability` reuse a given alignment: the same results, bit for bit."""

import numpy as np
import pandas as pd
import pytest

import roadprofile as rp
from roadprofile.app.pairs import TwoTrack


@pytest.fixture(scope="module")
def passes():
    road = rp.synthesize("B", length=60.0, dx=0.1, seed=11)
    z = road.elevation
    rng = np.random.default_rng(3)
    return [
        rp.Profile(z[:500], 0.1, 0.0, "a"),
        rp.Profile(z[7:520] + 1e-4 * rng.standard_normal(513), 0.1, 0.0, "b"),
        rp.Profile(z[3:510] + 1e-4 * rng.standard_normal(507), 0.1, 0.05, "c"),
    ]


def test_average_of_given_aligned_passes_is_the_average(passes):
    aligned = rp.align(passes, max_shift=2.0)
    expected, got = rp.average(passes), rp.average(passes, aligned=aligned)
    np.testing.assert_array_equal(got.elevation, expected.elevation)
    assert (got.dx, got.start, got.name) == (expected.dx, expected.start, expected.name)
    assert got.history == expected.history and got.meta == expected.meta


def test_repeatability_of_given_aligned_passes_is_the_repeatability(passes):
    aligned = rp.align(passes, max_shift=2.0)
    pd.testing.assert_frame_equal(
        rp.repeatability(passes, aligned=aligned), rp.repeatability(passes), check_exact=True
    )


def test_aligned_passes_of_other_passes_are_refused(passes):
    with pytest.raises(rp.ProfileError, match="aligned"):
        rp.average(passes, aligned=passes[:2])
    with pytest.raises(rp.ProfileError, match="aligned"):
        rp.repeatability(passes, aligned=passes)  # not aligned: no meta["shift_m"]
    with pytest.raises(rp.ProfileError, match="align=False"):
        rp.average(passes, align=False, aligned=rp.align(passes))


def test_a_two_track_pair_reads_as_the_dict_it_was():
    segments = pd.DataFrame({"mri_m_per_km": [1.0], "hri_m_per_km": [0.9]})
    pair = TwoTrack("L", "R", 1.05, 0.9, segments, iri={"L": 1.0, "R": 1.1})
    assert pair["mri"] == pair.mri == 1.05 and pair.get("sweep") is None
    assert pair["iri"] == {"L": 1.0, "R": 1.1} and pair["ride_number"] is None
    assert list(pair) == [
        "left", "right", "mri", "hri", "segments", "iri", "ride_number", "filled_fraction",
        "sweep",
    ]
    with pytest.raises(KeyError):
        pair["nothing"]
