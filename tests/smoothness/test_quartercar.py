"""The quarter car written once: every statistic runs `quartercar.run`; summaries from one run."""

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import roadprofile as rp
from roadprofile.smoothness import iri as iri_module
from roadprofile.smoothness import quartercar, ridenumber
from roadprofile.smoothness.iri import IriSummary, hri_summary, iri_summary, mri_summary

SRC = Path(rp.__file__).parent


def random_road(length=230.0, dx=0.1, seed=0, start=0.0, name="") -> rp.Profile:
    rng = np.random.default_rng(seed)
    steps = rng.normal(0.0, 2e-3 * np.sqrt(dx), int(round(length / dx)) + 1)
    return rp.Profile(np.cumsum(steps), dx, start=start, name=name)


@pytest.fixture
def runs(monkeypatch):
    """The list of profiles `quartercar.run` was called with, counted through a stand-in."""
    calls = []
    real = quartercar.run

    def counted(profile, **kwargs):
        calls.append(profile)
        return real(profile, **kwargs)

    monkeypatch.setattr(quartercar, "run", counted)
    return calls


LEFT = random_road(seed=1, name="LEFT")
RIGHT = random_road(seed=2, start=0.3, name="RIGHT")  # overlap cut on a shifted grid

# (what is computed, how often the quarter car must run): one run per wheel path is the
# minimum, so MRI and a two-path Ride Number need two (HRI runs on the averaged path: one)
CASES = {
    "iri": (lambda: rp.iri(LEFT), 1),
    "iri per segment": (lambda: rp.iri(LEFT, segment_length=50.0), 1),
    "iri_summary": (lambda: iri_summary(LEFT, segment_length=50.0), 1),
    "mri": (lambda: rp.mri(LEFT, RIGHT), 2),
    "mri per segment": (lambda: rp.mri(LEFT, RIGHT, segment_length=50.0), 2),
    "mri_summary": (lambda: mri_summary(LEFT, RIGHT, segment_length=50.0), 2),
    "hri": (lambda: rp.hri(LEFT, RIGHT), 1),
    "hri per segment": (lambda: rp.hri(LEFT, RIGHT, segment_length=50.0), 1),
    "hri_summary": (lambda: hri_summary(LEFT, RIGHT, segment_length=50.0), 1),
    "iri_filter": (lambda: iri_module.iri_filter(LEFT), 1),
    "iri_continuous": (lambda: rp.iri_continuous(LEFT), 1),
    "localized_roughness": (lambda: rp.localized_roughness(LEFT, threshold="1 m/km"), 1),
    "ride_number": (lambda: rp.ride_number(LEFT), 1),
    "ride_number per segment": (lambda: rp.ride_number(LEFT, segment_length=50.0), 1),
    "ride_number of two paths": (lambda: rp.ride_number(LEFT, right=RIGHT), 2),
}


@pytest.mark.parametrize("case", CASES)
def test_each_statistic_runs_the_one_quarter_car_as_often_as_needed(runs, case):
    compute, expected = CASES[case]
    compute()
    assert len(runs) == expected


def test_the_two_paths_of_mri_each_run_once(runs):
    rp.mri(LEFT, RIGHT)
    assert [p.name for p in runs] == ["LEFT", "RIGHT"]


def test_iri_summary_equals_the_two_separate_calls_bit_for_bit():
    for profile, length in [(LEFT, 50.0), (random_road(length=97.3, dx=0.25, seed=5), 20.0)]:
        summary = iri_summary(profile, segment_length=length)
        assert isinstance(summary, IriSummary) and type(summary.overall) is float
        assert summary.overall == rp.iri(profile)
        pd.testing.assert_series_equal(
            summary.segments, rp.iri(profile, segment_length=length), check_exact=True
        )
        assert summary.segments.name == "iri_m_per_km"


def test_iri_summary_passes_the_speed():
    summary = iri_summary(LEFT, segment_length=50.0, speed_kmh=50.0)
    assert summary.overall == rp.iri(LEFT, speed_kmh=50.0)
    assert summary.overall != rp.iri(LEFT)


@pytest.mark.parametrize(
    "summary, separate, name",
    [(mri_summary, rp.mri, "mri_m_per_km"), (hri_summary, rp.hri, "hri_m_per_km")],
)
def test_two_path_summaries_equal_the_two_separate_calls_bit_for_bit(summary, separate, name):
    got = summary(LEFT, RIGHT, segment_length=50.0)
    assert type(got.overall) is float and got.overall == separate(LEFT, RIGHT)
    expected = separate(LEFT, RIGHT, segment_length=50.0)
    pd.testing.assert_series_equal(got.segments, expected, check_exact=True)
    assert got.segments.name == name


def test_summary_is_frozen():
    summary = iri_summary(LEFT, segment_length=50.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        summary.overall = 0.0


def test_summary_refuses_what_iri_refuses():
    with pytest.raises(rp.ProfileError, match="segment_length"):
        iri_summary(LEFT, segment_length="long")
    with pytest.raises(rp.ProfileError, match="at least 11 m"):
        iri_summary(random_road(length=5.0), segment_length=1.0)


def test_the_ride_number_car_goes_through_the_same_run():
    out, k = quartercar.run(LEFT, car={"k1": 5120.0, "k2": 390.0, "c": 17.0, "mu": 0.036})
    filtered = ridenumber.rn_filter(LEFT).elevation
    assert k == 3 and np.array_equal(out, filtered)  # nint(0.25 / 0.1) samples


def test_run_refuses_an_incomplete_or_unknown_car():
    with pytest.raises(rp.ProfileError, match="missing parameter"):
        quartercar.run(LEFT, car={"k1": 1.0})
    with pytest.raises(rp.ProfileError, match="unknown parameter"):
        quartercar.run(LEFT, car={**quartercar.GOLDEN_CAR, "m": 1.0})


def _private_uses(path: Path) -> list[str]:
    """``from x import _y`` and ``module._y`` (of a module imported by name) in one file."""
    tree = ast.parse(path.read_text())
    modules, found = set(), []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module != "__future__":
            for alias in node.names:
                if alias.name.startswith("_"):
                    found.append(f"from {node.module} import {alias.name}")
                modules.add(alias.asname or alias.name)
        elif isinstance(node, ast.Import):
            modules.update((alias.asname or alias.name).split(".")[0] for alias in node.names)
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in modules
            and node.attr.startswith("_")
            and not node.attr.startswith("__")
        ):
            found.append(f"{node.value.id}.{node.attr}")
    return found


# the smoothness package and the iso8608 package
PACKAGE_MODULES = [
    *sorted((SRC / "smoothness").glob("*.py")),
    *sorted((SRC / "iso8608").glob("*.py")),
]


@pytest.mark.parametrize("path", PACKAGE_MODULES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_no_module_uses_another_modules_private_names(path):
    assert _private_uses(path) == []


@pytest.mark.parametrize("path", PACKAGE_MODULES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_package_modules_stay_short(path):
    assert len(path.read_text().splitlines()) <= 600


# -- one run per road and parameters within an analysis ---------------------------------------
@pytest.fixture
def simulations(monkeypatch):
    """The profiles the quarter car was simulated over (not merely asked for)."""
    calls = []
    real = quartercar.simulate

    def counted(profile, **kwargs):
        calls.append((profile.name, kwargs["car"] is quartercar.GOLDEN_CAR))
        return real(profile, **kwargs)

    monkeypatch.setattr(quartercar, "simulate", counted)
    return calls


def test_within_shared_runs_each_road_is_simulated_once_and_the_numbers_are_the_same(
    simulations,
):
    alone = (rp.iri(LEFT), rp.iri(LEFT, segment_length=50.0), rp.iri_continuous(LEFT))
    assert len(simulations) == 3
    simulations.clear()
    with quartercar.shared_runs():
        shared = (rp.iri(LEFT), rp.iri(LEFT, segment_length=50.0), rp.iri_continuous(LEFT))
        rp.localized_roughness(LEFT, threshold="1 m/km")
        rp.iri(RIGHT)
        rp.ride_number(LEFT)  # the RN's own car: another run
    assert simulations == [("LEFT", True), ("RIGHT", True), ("LEFT", False)]
    assert shared[0] == alone[0]
    pd.testing.assert_series_equal(shared[1], alone[1], check_exact=True)
    pd.testing.assert_series_equal(shared[2], alone[2], check_exact=True)


def test_a_shared_run_is_read_only_and_let_go_after_the_block():
    with quartercar.shared_runs():
        out, _ = quartercar.run(LEFT)
        assert quartercar.run(LEFT)[0] is out
        with pytest.raises(ValueError):
            out[0] = 1.0
    assert quartercar.run(LEFT)[0] is not out


def test_roads_with_other_samples_or_spacing_are_never_shared():
    twin = rp.Profile(LEFT.elevation.copy(), LEFT.dx, name="twin")
    coarser = rp.Profile(LEFT.elevation, 2 * LEFT.dx)
    with quartercar.shared_runs():
        out, _ = quartercar.run(LEFT)
        assert quartercar.run(twin)[0] is not out  # equal samples elsewhere: its own run
        assert quartercar.run(coarser)[0].size != 0 and quartercar.run(coarser)[0] is not out
        assert quartercar.run(LEFT, speed_kmh=50.0)[0] is not out


def test_analyze_runs_the_quarter_car_once_per_track(simulations):
    """The bundled passes: one IRI run per pass and the average; the repeatability's
    IRI-filtered cross-correlation filters each pair's overlap (ProVAL's definition), two
    more runs a pair; the report's smoothness adds no IRI run and one Ride Number run."""
    from roadprofile.app.analysis import analyze

    passes = rp.datasets.walking_profiler()
    analyze(passes, ride=False)
    golden = [name for name, is_golden in simulations if is_golden]
    n_pairs = len(passes) * (len(passes) - 1) // 2
    whole = [name for name in golden if name]  # the pair overlaps are unnamed profiles
    assert sorted(whole) == sorted([p.name for p in passes] + ["average"])
    assert len(golden) == len(passes) + 1 + 2 * n_pairs
    simulations.clear()
    analyze(passes, ride=False, smoothness=True)
    assert sum(1 for _, is_golden in simulations if not is_golden) == 1  # the RN's car
    assert sum(1 for name, is_golden in simulations if is_golden and name) == len(passes) + 1


@pytest.mark.parametrize(
    "argv",
    [
        ["analyze", "--missing", "-9999", "--gaps", "interpolate"],
        ["iri", "--missing", "-9999", "--gaps", "interpolate", "--segment", "100"],
        ["smoothness"],
        ["survey", "--missing", "-9999", "--gaps", "interpolate", "--workers", "1", "-o", "-"],
    ],
    ids=["analyze", "iri", "smoothness", "survey"],
)
def test_a_two_track_command_runs_the_golden_car_once_per_track_and_once_for_the_hri(
    simulations, cli, argv
):
    """LEFT and RIGHT once each (IRI, segments, MRI, continuous IRI and localized
    roughness share the run), and the HRI's averaged path once (overall and per segment)."""
    argv = [*argv, str(rp.datasets.two_track_path())] if argv[0] != "smoothness" else argv
    code, _, err = cli(*argv)
    assert code == 0, err
    golden = [name for name, is_golden in simulations if is_golden]
    assert len(golden) == 3  # before the analyses shared their runs: 8 to 12
