"""Tests of roadprofile.synthesize_sections with two wheel tracks: each track of each section
keeps its class, the pair keeps its coherence inside the sections and across the joins, the
joins have no step on either track, and the one-track road is the left track."""

import warnings

import numpy as np
import pytest
from scipy import signal

import roadprofile as rp
from roadprofile import ProfileError, coherence, iso8608
from roadprofile.synthesis import harmonics
from tests.synthesis.test_tracks import expected_msc


def quiet(function, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # short sections: the band cut to what they resolve
        return function(*args, **kwargs)


def spans(sections, transition):
    """Length [m] of each section's own road: its length widened by transition/2 at each
    inner join (the layout the docstring gives)."""
    last = len(sections) - 1
    return [
        length + 0.5 * transition * ((i > 0) + (i < last))
        for i, (_, length) in enumerate(sections)
    ]


def test_the_left_track_is_the_one_track_road_of_the_same_seed():
    sections = [("A", 120.0), ("D", 80.0), (2.0e-4, 100.0)]
    for seed in (0, 5, np.random.SeedSequence(3)):
        one = rp.synthesize_sections(sections, dx=0.05, seed=seed)  # seed is not changed
        left, right = rp.synthesize_sections(sections, dx=0.05, seed=seed, track_width=1.5)
        np.testing.assert_array_equal(left.elevation, one.elevation)
        assert not np.allclose(right.elevation, left.elevation)
        assert right.n == left.n == one.n and right.dx == left.dx and right.start == left.start


@pytest.mark.parametrize("track", [0, 1], ids=["left", "right"])
def test_each_track_of_each_section_fitted_recovers_its_level(track):
    sections = [("A", 400.0), ("D", 400.0), (2.0e-4, 400.0)]
    transition = 10.0
    ratios = np.empty((10, len(sections)))
    for seed in range(ratios.shape[0]):
        pair = rp.synthesize_sections(
            sections, dx=0.1, seed=seed, transition=transition, track_width=1.5
        )
        road = pair[track]
        for i, section in enumerate(road.meta["sections"]):
            inner = road.segment(
                section["start"] + transition / 2, section["end"] - transition / 2
            )
            fit = quiet(rp.iso8608.fit, inner, fraction=None)  # the unbiased Gamma GLM
            ratios[seed, i] = np.log(fit.gd_n0 / section["gd_n0"])
    mean = ratios.mean(axis=0)
    error = ratios.std(axis=0, ddof=1) / np.sqrt(ratios.shape[0])
    assert np.all(np.abs(mean) < 3 * error + 0.003), (mean, error)
    assert np.all(error < 0.02)


@pytest.mark.parametrize("track", [0, 1], ids=["left", "right"])
def test_joins_have_no_step_or_kink_on_either_track(track):
    dx, transition = 0.05, 10.0
    sections = [("A", 150.0), ("D", 150.0), ("B", 150.0)]
    for seed in range(5):
        pair = rp.synthesize_sections(
            sections, dx=dx, seed=seed, transition=transition, track_width=1.8
        )
        z, x = pair[track].elevation, pair[track].distance
        parts = pair[track].meta["sections"]
        for left, right in zip(parts[:-1], parts[1:], strict=True):
            join = right["start"]
            rougher = max((left, right), key=lambda s: s["gd_n0"])
            for order in (1, 2):  # the step, and the change of slope
                steps = np.abs(np.diff(z, n=order))
                xs = x[:-order]
                near = np.abs(xs - join) <= transition / 2
                inner = (xs > rougher["start"] + transition) & (xs < rougher["end"] - transition)
                assert steps[near].max() <= 1.2 * steps[inner].max(), (seed, join, order)


@pytest.mark.parametrize(
    ("model", "gamma_of_n"),
    [
        ("isotropic", lambda n: coherence.isotropic(n, 1.5)),
        ("ammon", lambda n: coherence.ammon(n, 1.5)),
    ],
)
def test_the_pair_keeps_its_cross_covariance_through_a_join(model, gamma_of_n):
    # one harmonic of amplitude a on the left and a turned by arccos(gamma) on the right
    # gives E[L R] = a^2/2 gamma at every point; the sections are independent, so at x
    # E[L R] = cos^2 sum P_i gamma + sin^2 sum P_(i+1) gamma (P = a^2/2 of each
    # harmonic of each section's own road). The coherence falling in the transition (the
    # right tracks not faded as the left) would halve the middle value.
    dx, transition, length = 0.1, 10.0, 60.0
    sections = [("C", length), ("E", length)]
    cross = []
    for level, span in zip("CE", spans(sections, transition), strict=True):
        plan = harmonics.plan_harmonics(level, None, None, 2.0, iso8608.BAND, span, dx)
        cross.append(0.5 * plan.amplitude**2 @ gamma_of_n(plan.n))
    where = {  # distance -> cos^2 of the fade there (1 in the first section's interior)
        length / 2: 1.0,
        length - transition / 4: np.cos(np.pi / 4 * (1 - np.cos(np.pi / 4))) ** 2,
        length: 0.5,
        length + transition / 4: np.cos(np.pi / 4 * (1 - np.cos(3 * np.pi / 4))) ** 2,
        1.5 * length: 0.0,
    }
    count = 800
    products = np.empty((count, len(where)))
    for seed in range(count):
        left, right = rp.synthesize_sections(
            sections, dx=dx, seed=seed, transition=transition, track_width=1.5, coherence=model
        )
        at = [round(x / dx) for x in where]
        products[seed] = left.elevation[at] * right.elevation[at]
    for k, (x, c2) in enumerate(where.items()):
        expected = c2 * cross[0] + (1 - c2) * cross[1]
        error = products[:, k].std(ddof=1) / np.sqrt(count)
        assert abs(products[:, k].mean() - expected) < 4 * error, (x, expected, error)
        assert 4 * error < 0.3 * expected  # fine enough to see the coherence halved


def test_averaged_coherence_inside_each_section_follows_the_model():
    # the interior of a section is a stretch of that section's own pair: the estimate of
    # test_tracks, with the harmonics of the section's road
    seeds, nperseg, dx, transition = 24, 1024, 0.1, 10.0
    sections = [("B", 10_000.0), ("D", 10_000.0)]
    estimates = [[], []]
    for seed in range(seeds):
        pair = rp.synthesize_sections(sections, dx=dx, seed=seed, track_width=1.5)
        for i, section in enumerate(pair[0].meta["sections"]):
            inner = [
                track.segment(section["start"] + transition / 2, section["end"] - transition / 2)
                for track in pair
            ]
            f, msc = signal.coherence(
                inner[0].elevation, inner[1].elevation, fs=1 / dx, nperseg=nperseg
            )
            estimates[i].append(msc)
    for i, span in enumerate(spans(sections, transition)):
        found = np.array(estimates[i])
        variance = np.convolve(found.var(0, ddof=1), np.ones(9) / 9, mode="same")
        mean, error = found.mean(0), np.sqrt(variance / seeds)
        plan = harmonics.plan_harmonics(sections[i][0], None, None, 2.0, iso8608.BAND, span, dx)
        test = np.flatnonzero((f > 0.04) & (f < 2.5))[::3]
        segments = (inner[0].n - nperseg) // (nperseg // 2) + 1
        expected = expected_msc(
            lambda n: coherence.isotropic(n, 1.5), plan, f[test], nperseg, segments
        )
        z = (mean[test] - expected) / error[test]
        assert np.abs(z).max() < 4.5, (i, f[test][np.argmax(np.abs(z))], np.abs(z).max())
        assert abs(z.mean()) < 4 / np.sqrt(z.size) + 0.3
        low = f[test] < 0.2
        assert np.abs(mean[test][low] - expected[low]).max() < 0.01


def test_two_tracks_record_model_width_offsets_and_seed():
    sections = [("B", 100.0), ("C", 100.0)]
    left, right = rp.synthesize_sections(
        sections, dx=0.1, seed=4, track_width=1.6, coherence="ammon", name="lane"
    )
    assert (left.name, right.name) == ("lane left", "lane right")
    for track, v in ((left, 0.8), (right, -0.8)):
        assert track.meta["track_width"] == 1.6 and track.meta["coherence"] == "ammon"
        assert track.meta["v"] == pytest.approx(v) and track.meta["seed"] == 4
        assert [s["road_class"] for s in track.meta["sections"]] == ["B", "C"]
        assert "2 section(s)" in track.history[0] and "seed 4" in track.history[0]
        assert "1.6 m apart (coherence ammon)" in track.history[0]
    assert (left.meta["track"], right.meta["track"]) == ("left", "right")
    one = rp.synthesize_sections(sections, dx=0.1, seed=4)
    assert "track_width" not in one.meta and "coherence" not in one.meta


def test_a_coherence_function_is_the_same_in_every_section():
    same = rp.synthesize_sections(
        [("B", 100.0), ("D", 100.0)],
        dx=0.1,
        seed=2,
        track_width=1.5,
        coherence=lambda n: np.ones_like(n),
    )
    np.testing.assert_allclose(same[1].elevation, same[0].elevation, rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "leading"),
    [
        ({"track_width": 0.0}, "track_width: expected a positive"),
        ({"track_width": -1.5}, "track_width: expected a positive"),
        ({"track_width": "wide"}, "track_width: expected a positive"),
        ({"track_width": 1.5, "coherence": "chrono"}, "coherence: expected one of"),
        ({"track_width": 1.5, "coherence": ["isotropic"]}, "coherence: expected one of"),
        ({"coherence": "ammon"}, "coherence: only used with track_width"),
        ({"track_width": 1.5, "coherence": lambda n: 2 + 0 * n}, "coherence: expected values"),
    ],
)
def test_bad_tracks_raise_naming_the_parameter(kwargs, leading):
    with pytest.raises(ProfileError) as info:
        rp.synthesize_sections([("B", 100.0), ("C", 100.0)], dx=0.1, seed=1, **kwargs)
    assert str(info.value).startswith(leading), str(info.value)
