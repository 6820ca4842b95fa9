"""Tests of roadprofile.smoothness.certification: repeatability, accuracy, IRI spread of runs."""

import json
import math

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.smoothness.certification import AGGREGATES, Certification, certify

DX = 0.1
LENGTH = 200.0
# start offsets of the runs on the road, in samples: each run starts a little elsewhere
OFFSETS = (-3, 0, 3, -1, 2)
# 0.5 mm of white noise keeps the score near 0.98; 2 mm brings it near 0.80 (calibrated on
# this road: 1 mm gives 0.93-0.94, 1.2 mm 0.90-0.92, so both are far from 0.92)
QUIET_M = 0.0005
NOISY_M = 0.002


@pytest.fixture(scope="module")
def road():
    return rp.synthesize("B", length=LENGTH + 20.0, dx=DX, seed=1)


def run_of(road, offset, *, noise=0.0, seed=0, scale=1.0, length=LENGTH, start=0.0, name=""):
    """A run of `road` from sample 50 + offset, with white noise [m] and a gain."""
    i0 = 50 + offset
    z = road.elevation[i0 : i0 + round(length / DX) + 1]
    rng = np.random.default_rng(seed)
    return rp.Profile(scale * z + noise * rng.standard_normal(z.size), DX, start=start, name=name)


def runs_of(road, *, noise=0.0, seed=0):
    return [
        run_of(road, offset, noise=noise, seed=seed + k, name=f"run{k}")
        for k, offset in enumerate(OFFSETS)
    ]


def criterion(result, name):
    return result.criteria.set_index("criterion").loc[name]


def test_is_the_public_rp_certify():
    assert rp.certify is certify


def test_shifted_copies_of_one_road_pass_with_scores_of_one(road):
    result = certify(runs_of(road), reference=run_of(road, 0))
    assert isinstance(result, Certification)
    assert result.passed
    assert criterion(result, "repeatability")["value"] == pytest.approx(1.0, abs=1e-9)
    assert criterion(result, "accuracy")["value"] == pytest.approx(1.0, abs=1e-9)
    assert criterion(result, "iri_cv")["value"] == pytest.approx(0.0, abs=1e-9)
    assert np.allclose(result.repeatability["iri_correlation"], 1.0)
    assert np.allclose(result.accuracy["iri_correlation"], 1.0)


def test_synchronisation_finds_the_start_offsets(road):
    result = certify(runs_of(road))
    pairs = result.repeatability.set_index(["run_i", "run_j"])
    for j, offset in enumerate(OFFSETS[1:], start=1):
        # a feature recorded at x in run j lies at x + (offset_j - offset_0) dx in run 0
        assert pairs.loc[(0, j), "shift_m"] == pytest.approx((offset - OFFSETS[0]) * DX, abs=1e-6)


def test_every_pair_of_runs_is_compared(road):
    result = certify(runs_of(road))
    assert len(result.repeatability) == math.comb(len(OFFSETS), 2)
    pairs = zip(result.repeatability["run_i"], result.repeatability["run_j"], strict=True)
    assert set(pairs) == {(i, j) for i in range(5) for j in range(i + 1, 5)}


def test_runs_of_different_roads_fail_repeatability():
    runs = [rp.synthesize("B", length=LENGTH, dx=DX, seed=s) for s in range(5)]
    result = certify(runs)
    assert not result.passed
    assert not criterion(result, "repeatability")["passed"]
    assert criterion(result, "repeatability")["value"] < 0.5


def test_quiet_runs_pass_and_noisy_runs_fail(road):
    quiet = certify(runs_of(road, noise=QUIET_M))
    noisy = certify(runs_of(road, noise=NOISY_M))
    assert criterion(quiet, "repeatability")["value"] > 0.96
    assert quiet.passed
    assert criterion(noisy, "repeatability")["value"] < 0.85
    assert not criterion(noisy, "repeatability")["passed"]
    assert not noisy.passed


def test_the_threshold_is_a_parameter(road):
    noisy = certify(runs_of(road, noise=NOISY_M), repeatability_threshold=0.7)
    assert criterion(noisy, "repeatability")["threshold"] == 0.7
    assert criterion(noisy, "repeatability")["passed"]


def test_a_reference_that_is_another_road_fails_accuracy(road):
    other = rp.synthesize("B", length=LENGTH, dx=DX, seed=77)
    result = certify(runs_of(road), reference=other)
    assert criterion(result, "repeatability")["passed"]
    assert not criterion(result, "accuracy")["passed"]
    assert criterion(result, "accuracy")["value"] < 0.5
    assert not result.passed


def test_accuracy_rates_each_run_against_the_reference(road):
    result = certify(runs_of(road, noise=QUIET_M), reference=run_of(road, 0))
    assert list(result.accuracy["run"]) == list(range(5))
    assert (result.accuracy["iri_correlation"] > 0.96).all()
    # shift_m brings the run onto the reference: run k starts OFFSETS[k] samples in
    expected = np.array(OFFSETS) * DX
    # noisy runs: the sub-sample refinement lands within a twentieth of a sample
    assert np.allclose(result.accuracy["shift_m"], expected, atol=0.005)


def test_no_reference_no_accuracy(road):
    result = certify(runs_of(road))
    assert result.accuracy is None
    assert "accuracy" not in set(result.criteria["criterion"])


def test_a_gain_error_lowers_the_score_and_spreads_the_iris(road):
    runs = runs_of(road)
    runs[4] = run_of(road, OFFSETS[4], scale=1.2)
    result = certify(runs)
    # Karamihas' score of a copy scaled by 1.2 is 1 / 1.2: 4 of the 10 pairs
    scores = result.repeatability.set_index(["run_i", "run_j"])["iri_correlation"]
    assert scores.loc[(0, 4)] == pytest.approx(1 / 1.2, abs=1e-6)
    mean = (6 * 1.0 + 4 / 1.2) / 10
    assert criterion(result, "repeatability")["value"] == pytest.approx(mean, abs=1e-6)
    iris = np.array([1.0, 1.0, 1.0, 1.0, 1.2])
    cv = iris.std(ddof=1) / iris.mean()
    assert criterion(result, "iri_cv")["value"] == pytest.approx(cv, rel=1e-6)
    # the mean score passes, the IRI spread fails, so the verdict fails
    assert criterion(result, "repeatability")["passed"]
    assert not criterion(result, "iri_cv")["passed"]
    assert not result.passed


def test_aggregate_min_judges_the_worst_pair(road):
    runs = runs_of(road)
    runs[4] = run_of(road, OFFSETS[4], scale=1.2)
    result = certify(runs, aggregate="min", iri_cv_threshold=None)
    assert criterion(result, "repeatability")["value"] == pytest.approx(1 / 1.2, abs=1e-6)
    assert not result.passed
    assert set(AGGREGATES) == {"mean", "min"}


def test_passed_is_the_and_of_the_criteria(road):
    runs = runs_of(road, noise=QUIET_M)
    for reference in (run_of(road, 0), rp.synthesize("B", length=LENGTH, dx=DX, seed=5)):
        result = certify(runs, reference=reference)
        assert result.passed == bool(result.criteria["passed"].all())
    assert certify(runs).passed and not certify(runs, reference=reference).passed


def test_iri_cv_threshold_none_drops_the_criterion(road):
    result = certify(runs_of(road), iri_cv_threshold=None)
    assert list(result.criteria["criterion"]) == ["repeatability"]


def test_iri_is_of_the_common_stretch(road):
    result = certify(runs_of(road))
    # every run covers the same road there: identical IRIs
    assert np.allclose(result.iri["iri_m_per_km"], result.iri["iri_m_per_km"].iloc[0], rtol=1e-9)
    # the runs cover 200 m each, offset by up to 6 samples
    span = LENGTH - (max(OFFSETS) - min(OFFSETS)) * DX
    assert result.overlap_m == pytest.approx(span, abs=1e-6)


def test_every_criterion_names_its_source(road):
    result = certify(runs_of(road), reference=run_of(road, 0))
    assert list(result.criteria.columns) == [
        "criterion",
        "value",
        "threshold",
        "comparison",
        "passed",
        "source",
    ]
    assert result.criteria["source"].str.len().min() > 20
    assert "R 56" in criterion(result, "repeatability")["source"]


def test_to_dict_is_json_with_unit_suffixed_keys(road):
    result = certify(runs_of(road, noise=QUIET_M), reference=run_of(road, 0))
    data = result.to_dict()
    text = json.dumps(data, allow_nan=False)
    assert json.loads(text) == data
    assert data["passed"] is True and data["n_runs"] == 5
    assert {"criteria", "repeatability", "accuracy", "iri", "overlap_m"} <= set(data)
    dimensionless = {
        "passed",
        "n_runs",
        "units",
        "run",
        "run_i",
        "run_j",
        "iri_correlation",
        "value",
        "threshold",
    }
    rows = [data, *data["criteria"], *data["repeatability"], *data["accuracy"], *data["iri"]]
    for row in rows:
        for key, value in row.items():
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                assert key in dimensionless or key.endswith(("_m", "_m_per_km")), key


def test_to_dict_in_us_units(road):
    result = certify(runs_of(road), reference=run_of(road, 0))
    si, us = result.to_dict(), result.to_dict(units="us")
    assert us["units"] == "us" and si["units"] == "si"
    assert us["overlap_ft"] == pytest.approx(si["overlap_m"] / 0.3048)
    assert us["iri_mean_in_per_mi"] == pytest.approx(si["iri_mean_m_per_km"] * 63.36)
    assert us["iri"][0]["iri_in_per_mi"] == pytest.approx(si["iri"][0]["iri_m_per_km"] * 63.36)
    assert us["accuracy"][1]["shift_ft"] == pytest.approx(si["accuracy"][1]["shift_m"] / 0.3048)
    assert us["criteria"] == si["criteria"]
    json.dumps(us, allow_nan=False)
    with pytest.raises(rp.ProfileError, match="units"):
        result.to_dict(units="imperial")


def test_to_dict_without_reference_has_accuracy_none(road):
    data = certify(runs_of(road)).to_dict()
    assert data["accuracy"] is None
    json.dumps(data, allow_nan=False)


def test_the_input_runs_are_not_changed(road):
    runs = runs_of(road, noise=QUIET_M)
    before = [r.elevation.copy() for r in runs]
    certify(runs)
    assert all(np.array_equal(r.elevation, b) for r, b in zip(runs, before, strict=True))


# -- bad input ----------------------------------------------------------------------------
def test_fewer_runs_than_min_runs_is_an_error(road):
    with pytest.raises(rp.ProfileError, match=r"runs: expected at least min_runs=5.*got 4"):
        certify(runs_of(road)[:4])
    assert certify(runs_of(road)[:3], min_runs=3).passed


@pytest.mark.parametrize("bad", [1, 1.5, "5", True, None])
def test_min_runs_must_be_a_whole_number_of_at_least_two(road, bad):
    with pytest.raises(rp.ProfileError, match="min_runs"):
        certify(runs_of(road), min_runs=bad)


def test_runs_must_be_profiles(road):
    with pytest.raises(rp.ProfileError, match="runs: item 2"):
        certify([*runs_of(road)[:2], np.zeros(10), *runs_of(road)[2:]])
    with pytest.raises(rp.ProfileError, match="runs: expected a sequence"):
        certify(3)


def test_runs_of_another_spacing_are_an_error(road):
    runs = runs_of(road)
    runs[2] = runs[2].resample(0.2)
    with pytest.raises(rp.ProfileError, match=r"runs: run 2 has dx=0.2.*resample"):
        certify(runs)


def test_a_reference_of_another_spacing_is_an_error(road):
    with pytest.raises(rp.ProfileError, match=r"reference has dx=0.05.*resample"):
        certify(runs_of(road), reference=run_of(road, 0).resample(0.05))
    with pytest.raises(rp.ProfileError, match="reference: expected a Profile"):
        certify(runs_of(road), reference=road.elevation)


def test_runs_that_do_not_overlap_are_an_error(road):
    runs = runs_of(road)
    runs[3] = run_of(road, OFFSETS[3], start=500.0)
    with pytest.raises(rp.ProfileError, match=r"runs: the runs cannot overlap.*min_overlap"):
        certify(runs)


def test_runs_shorter_than_min_overlap_are_an_error(road):
    short = [run_of(road, offset, length=60.0) for offset in OFFSETS]
    with pytest.raises(rp.ProfileError, match=r"min_overlap=100 m"):
        certify(short)
    assert certify(short, min_overlap=50.0).passed


def test_a_reference_elsewhere_is_an_error(road):
    with pytest.raises(rp.ProfileError, match=r"reference: reference and run 0 cannot overlap"):
        certify(runs_of(road), reference=run_of(road, 0, start=1000.0))


@pytest.mark.parametrize("bad", [5.0, 0.0, -10.0, math.nan])
def test_min_overlap_must_cover_the_iri_initialisation(road, bad):
    with pytest.raises(rp.ProfileError, match="min_overlap"):
        certify(runs_of(road), min_overlap=bad)


@pytest.mark.parametrize(
    ("name", "bad"),
    [
        ("repeatability_threshold", 1.5),
        ("repeatability_threshold", 0.0),
        ("accuracy_threshold", "high"),
        ("iri_cv_threshold", -0.05),
        ("max_shift", 0.0),
        ("aggregate", "median"),
    ],
)
def test_bad_parameters_are_named(road, name, bad):
    with pytest.raises(rp.ProfileError, match=name):
        certify(runs_of(road), **{name: bad})
