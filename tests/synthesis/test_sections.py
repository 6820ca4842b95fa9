"""Tests of rp.synthesize_sections: each section's PSD, joins without a step, the cross-fade's
variance, reproducibility and bad input."""

import warnings

import numpy as np
import pytest
from scipy import integrate

import roadprofile as rp
from roadprofile import ProfileError, iso8608


def quiet(function, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # short sections: the band cut to what they resolve
        return function(*args, **kwargs)


def test_each_section_fitted_recovers_its_level_within_its_statistical_error():
    sections = [("A", 400.0), ("D", 400.0), (2.0e-4, 400.0)]
    transition = 10.0
    ratios = np.empty((10, len(sections)))
    for seed in range(ratios.shape[0]):
        road = rp.synthesize_sections(sections, dx=0.1, seed=seed, transition=transition)
        for i, section in enumerate(road.meta["sections"]):
            # away from the joins, where the road is the section's own (the blend lies
            # within transition/2 of a join)
            inner = road.segment(
                section["start"] + transition / 2, section["end"] - transition / 2
            )
            # fraction=None, the Gamma GLM: unbiased to 0.3 % on exact power-law roads,
            # where the default band-mean fit reads 1.6-3.2 % high (issue 11)
            fit = quiet(rp.iso8608.fit, inner, fraction=None)
            ratios[seed, i] = np.log(fit.gd_n0 / section["gd_n0"])
    mean = ratios.mean(axis=0)
    error = ratios.std(axis=0, ddof=1) / np.sqrt(ratios.shape[0])
    assert np.all(np.abs(mean) < 3 * error + 0.003), (mean, error)
    # and the levels are told apart: D is 256 times A, and the fit says so
    assert np.all(error < 0.02)


def increments(z, order):
    return np.abs(np.diff(z, n=order))


def test_joins_have_no_step_or_kink_where_a_plain_concatenation_has_a_step():
    dx, transition = 0.05, 10.0
    sections = [("A", 150.0), ("D", 150.0), ("B", 150.0)]
    for seed in range(5):
        road = rp.synthesize_sections(sections, dx=dx, seed=seed, transition=transition)
        z, x = road.elevation, road.distance
        parts = road.meta["sections"]
        for left, right in zip(parts[:-1], parts[1:], strict=True):
            join = right["start"]
            rougher = max((left, right), key=lambda s: s["gd_n0"])
            for order in (1, 2):  # the step, and the change of slope
                xs = x[:-order]
                near = np.abs(xs - join) <= transition / 2
                inner = (xs > rougher["start"] + transition) & (xs < rougher["end"] - transition)
                at_join = increments(z, order)[near].max()
                elsewhere = increments(z, order)[inner].max()
                assert at_join <= 1.2 * elsewhere, (seed, join, order, at_join, elsewhere)

    # the same criterion sees the step of two roads laid end to end without a cross-fade
    # (a step of the order of their RMS): it trips for most seeds
    tripped = 0
    for seed in range(5):
        a = rp.synthesize("A", length=150.0, dx=dx, seed=2 * seed).elevation
        d = rp.synthesize("D", length=150.0, dx=dx, seed=2 * seed + 1).elevation
        step = abs(d[0] - a[-1])
        tripped += (
            step > 1.2 * increments(d[round(transition / dx) : -round(transition / dx)], 1).max()
        )
    assert tripped >= 3


def test_the_cross_fade_keeps_the_variance_of_two_independent_roads():
    # z = cos(t) z1 + sin(t) z2 with independent z1, z2: E z^2 = cos^2 V1 + sin^2 V2, so
    # (V1 + V2) / 2 at the join (a linear fade, weights 1/2, would give a quarter)
    dx, transition, length = 0.1, 10.0, 60.0
    sections = [("C", length), ("E", length)]
    # each section's road spans its length and half the transition: its variance is the
    # band integral over the grid of that span, the same for every seed
    span = length + transition / 2
    v1, v2 = (rp.synthesize(c, length=span, dx=dx, seed=0).elevation.var() for c in "CE")
    where = {  # distance -> (cos^2, sin^2) of the fade there
        length - transition / 4: np.cos(np.pi / 4 * (1 - np.cos(np.pi / 4))) ** 2,
        length: 0.5,
        length + transition / 4: np.cos(np.pi / 4 * (1 - np.cos(3 * np.pi / 4))) ** 2,
    }
    count = 600
    squares = np.empty((count, len(where)))
    for seed in range(count):
        road = rp.synthesize_sections(sections, dx=dx, seed=seed, transition=transition)
        squares[seed] = road.elevation[[round(x / dx) for x in where]] ** 2
    for k, (x, c2) in enumerate(where.items()):
        expected = c2 * v1 + (1 - c2) * v2
        error = squares[:, k].std(ddof=1) / np.sqrt(count)
        assert abs(squares[:, k].mean() - expected) < 4 * error, (x, expected, error)
        assert 4 * error < 0.25 * expected  # fine enough to refuse the linear fade's half


def test_one_section_is_a_synthesized_road_with_the_exact_class_variance():
    road = rp.synthesize_sections([("B", 1000.0)], dx=0.05, seed=3)
    # the variance of a synthesize road: the integral of the class PSD over the band
    target, _ = integrate.quad(lambda n: iso8608.model(n, 64e-6), 0.011, 2.83, epsrel=1e-12)
    assert road.elevation.var() == pytest.approx(target, rel=1e-9)
    assert road.n == 20001 and road.meta["sections"][0]["road_class"] == "B"


def test_sections_tile_the_road_in_order_from_start():
    road = rp.synthesize_sections(
        [("a", 100.0), (1e-5, 50.0), ("C", 250.0)], dx=0.1, seed=1, start=1000.0
    )
    parts = road.meta["sections"]
    assert [p["road_class"] for p in parts] == ["A", None, "C"]
    assert [p["gd_n0"] for p in parts] == [
        iso8608.class_gd_n0("A"),
        1e-5,
        iso8608.class_gd_n0("C"),
    ]
    assert [(p["start"], p["end"]) for p in parts] == [
        (1000.0, 1100.0),
        (1100.0, 1150.0),
        (1150.0, 1400.0),
    ]
    assert road.start == 1000.0 and road.end == pytest.approx(1400.0)
    assert road.meta["seed"] == 1 and road.meta["transition"] == 10.0
    assert "3 section(s)" in road.history[0] and "seed 1" in road.history[0]


def test_a_seed_makes_the_same_road_and_none_records_the_one_drawn():
    sections = [("B", 100.0), ("C", 100.0)]
    one = rp.synthesize_sections(sections, dx=0.1, seed=7)
    np.testing.assert_array_equal(
        one.elevation, rp.synthesize_sections(sections, dx=0.1, seed=7).elevation
    )
    assert not np.array_equal(
        one.elevation, rp.synthesize_sections(sections, dx=0.1, seed=8).elevation
    )
    drawn = rp.synthesize_sections(sections, dx=0.1)
    again = rp.synthesize_sections(sections, dx=0.1, seed=drawn.meta["seed"])
    np.testing.assert_array_equal(drawn.elevation, again.elevation)
    rp.synthesize_sections(sections, dx=0.1, seed=np.random.default_rng(1))


def test_sections_feed_events():
    road = rp.synthesize_sections([("A", 100.0), ("C", 100.0)], dx=0.05, seed=2)
    bumped = rp.add_event(road, "speed_hump", at=100.0, height=0.1, length=3.7)
    assert bumped.meta["sections"] == road.meta["sections"]
    assert len(bumped.meta["events"]) == 1


@pytest.mark.parametrize(
    ("sections", "kwargs", "leading"),
    [
        ([], {}, "sections: expected at least one"),
        (None, {}, "sections: expected a sequence"),
        ([("B",)], {}, "sections[0]: expected a pair"),
        ([("B", 100.0, 3)], {}, "sections[0]: expected a pair"),
        ([("B", 100.0), ("Q", 100.0)], {}, "sections[1]: unknown road class 'Q'"),
        ([("B", 100.0), ("C", 0.0)], {}, "sections[1] length: expected a positive"),
        ([("B", -100.0)], {}, "sections[0] length: expected a positive"),
        ([(-1e-5, 100.0)], {}, "sections[0] gd_n0: expected a positive"),
        ([(True, 100.0)], {}, "sections[0]: expected a road class"),
        ([("B", 100.0), ("C", 8.0), ("B", 100.0)], {}, "sections[1]: 8 m is shorter"),
        ([("B", 100.0), ("C", 100.0)], {"transition": 0}, "transition: expected a positive"),
        ([("B", 100.0)], {"dx": -0.1}, "dx: expected a positive"),
        ([("B", 100.0)], {"w": "steep"}, "w: expected a finite number"),
        ([("B", 100.0)], {"seed": -3}, "seed: expected a non-negative"),
        ([("B", 100.0)], {"start": float("inf")}, "start: expected a finite"),
        ([("B", 0.2)], {}, "sections: 0.2 m at dx=0.1 m gives 3 samples"),
    ],
)
def test_bad_sections_raise_naming_the_parameter(sections, kwargs, leading):
    kwargs = {"dx": 0.1, **kwargs}
    with pytest.raises(ProfileError) as info:
        rp.synthesize_sections(sections, **kwargs)
    assert str(info.value).startswith(leading), str(info.value)


def test_a_seed_sequence_is_not_changed_and_makes_the_same_road_twice():
    sections = [("B", 100.0), ("C", 100.0)]
    sequence = np.random.SeedSequence(12)
    first = rp.synthesize_sections(sections, dx=0.1, seed=sequence)
    assert sequence.n_children_spawned == 0
    second = rp.synthesize_sections(sections, dx=0.1, seed=sequence)
    np.testing.assert_array_equal(first.elevation, second.elevation)
    # and it is the road of its first children, as with an integer seed
    np.testing.assert_array_equal(
        first.elevation, rp.synthesize_sections(sections, dx=0.1, seed=12).elevation
    )


def test_one_track_is_the_documented_mixture_of_synthesize_roads():
    # rebuilt from the docstring: section i is rp.synthesize over its span widened by
    # transition/2 at each inner join, from the i-th child of SeedSequence(seed), weighted
    # by cos/sin of theta = (pi/4)(1 - cos(pi s)) across each join
    dx, transition, seed = 0.05, 10.0, 21
    sections = [("A", 100.0), ("D", 57.3), (2.0e-4, 80.0)]
    road = rp.synthesize_sections(sections, dx=dx, seed=seed, transition=transition)
    bounds = np.array([0.0, 100.0, 157.3, 237.3])
    x = road.distance
    children = np.random.SeedSequence(seed).spawn(len(sections))
    expected = np.zeros(road.n)
    for i, (level, _) in enumerate(sections):
        lo = bounds[i] - (transition / 2 if i > 0 else 0.0)
        hi = bounds[i + 1] + (transition / 2 if i < 2 else 0.0)
        inside = (x >= lo - 1e-9) & (x <= hi + 1e-9)
        gd_n0 = level if not isinstance(level, str) else iso8608.class_gd_n0(level)
        span = int(inside.sum())
        z = quiet(
            rp.synthesize, gd_n0=gd_n0, length=(span - 1) * dx, dx=dx, seed=children[i]
        ).elevation[:span]
        weight = np.ones(span)
        s_in = np.clip((x[inside] - bounds[i]) / transition + 0.5, 0, 1)
        s_out = np.clip((x[inside] - bounds[i + 1]) / transition + 0.5, 0, 1)
        if i > 0:
            weight *= np.sin(np.pi / 4 * (1 - np.cos(np.pi * s_in)))
        if i < 2:
            weight *= np.cos(np.pi / 4 * (1 - np.cos(np.pi * s_out)))
        expected[inside] += weight * z
    np.testing.assert_allclose(road.elevation, expected, rtol=0, atol=1e-15)
