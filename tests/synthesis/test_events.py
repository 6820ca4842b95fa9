"""Tests of rp.add_event: each shape against its equation, composition, the CLI's --event."""

import json

import numpy as np
import pytest
from scipy import integrate

import roadprofile as rp
from roadprofile import ProfileError
from roadprofile.synthesis.events import SHAPES


def flat(length=100.0, dx=0.001, start=0.0):
    return rp.Profile(np.zeros(int(round(length / dx)) + 1), dx, start=start, name="flat")


def event_only(shape, *, at, height, length, dx=0.001, start=0.0, road_length=100.0):
    """The offset an event adds (on a flat road) and the distances."""
    road = rp.add_event(flat(road_length, dx, start), shape, at=at, height=height, length=length)
    return road.distance, road.elevation


# -- each shape against its definition ------------------------------------------------------
def test_haversine_area_is_half_height_times_length_and_its_peak_is_at_the_centre():
    at, h, length = 50.0123, 0.05, 0.5  # the centre off the grid
    x, z = event_only("haversine", at=at, height=h, length=length)
    assert integrate.simpson(z, x=x) == pytest.approx(h * length / 2, rel=1e-6)
    peak = x[np.argmax(z)]
    assert abs(peak - at) <= 0.5 * 0.001
    # h (1 - cos(2 pi s / L)) / 2, s from the start, at a few points of the grid
    s = x - (at - length / 2)
    inside = (s >= 0) & (s <= length)
    assert z[inside] == pytest.approx(h * (1 - np.cos(2 * np.pi * s[inside] / length)) / 2)
    assert np.all(z[~inside] == 0)


def end_slopes(x, z, at, length, within):
    """Largest |dz/dx| within `within` [m] inside either end of the event."""
    slope = np.gradient(z, x)
    first, last = at - length / 2, at + length / 2
    near = ((x > first) & (x < first + within)) | ((x < last) & (x > last - within))
    return np.abs(slope[near]).max()


def test_haversine_meets_the_road_with_zero_slope_a_triangle_does_not():
    at, h, length = 40.0, 0.05, 0.5
    x, z = event_only("haversine", at=at, height=h, length=length)
    steepest = np.pi * h / length  # the haversine's slope at its quarter points
    assert np.abs(np.gradient(z, x)).max() == pytest.approx(steepest, rel=1e-4)
    # within 1 % of the length of either end, the slope is below sin(2 pi 0.01) ~ 6 %
    assert end_slopes(x, z, at, length, 0.005) < 0.07 * steepest
    x, z = event_only("triangular", at=at, height=h, length=length)
    assert end_slopes(x, z, at, length, 0.005) == pytest.approx(2 * h / length)


def test_triangle_area_and_peak():
    x, z = event_only("triangular", at=30.0, height=-0.02, length=1.2)
    # knots on samples: the trapezoid rule is exact for a piecewise-linear shape
    assert integrate.trapezoid(z, x) == pytest.approx(-0.02 * 1.2 / 2, rel=1e-9)
    assert z.min() == pytest.approx(-0.02) and x[np.argmin(z)] == pytest.approx(30.0)


@pytest.mark.parametrize(("shape", "height"), [("rectangular", 0.01), ("pothole", -0.04)])
def test_a_rectangle_of_k_spacings_covers_k_samples_at_full_height(shape, height):
    dx = 0.1
    x, z = event_only(shape, at=20.0, height=height, length=0.5, dx=dx)
    assert np.count_nonzero(z) == 5 and np.all(z[z != 0] == height)
    assert z.sum() * dx == pytest.approx(height * 0.5)
    # half-open: edges on samples, 0.4 m from 19.8 m includes 19.8, excludes 20.2
    x, z = event_only(shape, at=20.0, height=height, length=0.4, dx=dx)
    hit = x[z != 0]
    assert hit[0] == pytest.approx(19.8) and hit[-1] == pytest.approx(20.1)


def test_a_step_ramps_linearly_and_stays_at_its_final_level():
    x, z = event_only("step", at=60.0, height=-0.015, length=0.2, dx=0.01)
    assert np.all(z[x < 59.9 - 1e-9] == 0)
    assert np.all(z[x > 60.1 + 1e-9] == pytest.approx(-0.015))
    assert z[-1] == pytest.approx(-0.015)
    ramp = (x >= 59.9 - 1e-9) & (x <= 60.1 + 1e-9)
    assert z[ramp] == pytest.approx(-0.015 * (x[ramp] - 59.9) / 0.2, abs=1e-15)
    # a ramp shorter than dx is an abrupt step between two samples: a faulted joint
    x, z = event_only("step", at=60.005, height=0.01, length=0.001, dx=0.01)
    assert np.all(z[x < 60.0 + 1e-9] == 0) and np.all(z[x > 60.01 - 1e-9] == 0.01)


def test_the_speed_hump_is_the_trrl_circular_arc_of_3_7_m_by_100_mm():
    # Watts (1973): 12 ft (3.66 m) long, 4 in (0.10 m) high, a circular profile; the UK
    # standard hump is 3.7 m long, up to 100 mm high
    at, h, length = 25.0, 0.1, 3.7
    x, z = event_only("speed_hump", at=at, height=h, length=length, dx=0.01)
    inside = z > 0
    xi, zi = x[inside], z[inside]
    # an independent circle through the samples: the algebraic least-squares (Kasa) fit
    # x^2 + z^2 + D x + E z + F = 0
    a = np.column_stack([xi, zi, np.ones_like(xi)])
    (d, e, f), *_ = np.linalg.lstsq(a, -(xi**2 + zi**2), rcond=None)
    cx, cz = -d / 2, -e / 2
    radius = np.sqrt(cx**2 + cz**2 - f)
    # the intersecting chords: (L/2)^2 = h (2R - h) -> R = 17.1625 m
    assert radius == pytest.approx(((length / 2) ** 2 / h + h) / 2, rel=1e-9)
    assert radius == pytest.approx(17.1625, rel=1e-9)
    assert cx == pytest.approx(at, abs=1e-9) and cz == pytest.approx(h - radius, rel=1e-9)
    assert np.hypot(xi - cx, zi - cz) == pytest.approx(radius, rel=1e-12)
    assert z.max() == pytest.approx(h) and x[np.argmax(z)] == pytest.approx(at)
    # it meets the road at its ends: the first and last samples inside are a sag from 0
    assert zi[0] < 0.002 and zi[-1] < 0.002
    assert np.all(z[(x < at - length / 2) | (x > at + length / 2)] == 0)


# -- the interface ---------------------------------------------------------------------------
def test_events_compose_and_the_input_is_unchanged():
    road = rp.synthesize("B", length=200.0, dx=0.05, seed=4)
    before = road.elevation.copy()
    one = rp.add_event(road, "haversine", at=50, height=0.05, length=0.5)
    two = rp.add_event(one, "pothole", at=120, height=-0.03, length=0.4)
    three = rp.add_event(two, "step", at=150, height=0.01, length=0.1)
    np.testing.assert_array_equal(road.elevation, before)
    assert "events" not in road.meta and road.history == one.history[:1]
    assert [e["shape"] for e in one.meta["events"]] == ["haversine"]
    assert [e["shape"] for e in three.meta["events"]] == ["haversine", "pothole", "step"]
    assert three.meta["events"][1] == {
        "shape": "pothole",
        "at": 120.0,
        "height": -0.03,
        "length": 0.4,
    }
    assert len(three.history) == 4 and "pothole at 120 m" in three.history[2]
    # each event adds its own offset: the sum of the three on a flat road
    offsets = sum(
        rp.add_event(rp.Profile(np.zeros(road.n), road.dx), **spec).elevation
        for spec in (
            {"shape": "haversine", "at": 50, "height": 0.05, "length": 0.5},
            {"shape": "pothole", "at": 120, "height": -0.03, "length": 0.4},
            {"shape": "step", "at": 150, "height": 0.01, "length": 0.1},
        )
    )
    np.testing.assert_allclose(three.elevation - before, offsets, atol=1e-15)


def test_at_is_on_the_profiles_distance_axis():
    x, z = event_only("triangular", at=1050.0, height=0.02, length=1.0, start=1000.0)
    assert x[np.argmax(z)] == pytest.approx(1050.0)


def test_an_event_may_touch_the_ends_of_the_profile():
    rp.add_event(flat(10.0, 0.01), "haversine", at=0.25, height=0.01, length=0.5)
    rp.add_event(flat(10.0, 0.01), "step", at=9.95, height=0.01, length=0.1)


@pytest.mark.parametrize(
    ("kwargs", "leading"),
    [
        (
            {"shape": "bump", "at": 5, "height": 0.01, "length": 0.5},
            "shape: expected one of haversine, rectangular, triangular, pothole, step, speed_hump",
        ),
        ({"shape": "haversine", "at": 9.9, "height": 0.01, "length": 0.5}, "at, length:"),
        ({"shape": "haversine", "at": -0.1, "height": 0.01, "length": 0.5}, "at, length:"),
        ({"shape": "step", "at": 10.0, "height": 0.01, "length": 0.5}, "at, length:"),
        ({"shape": "haversine", "at": 5, "height": 0.01, "length": 0}, "length:"),
        ({"shape": "haversine", "at": 5, "height": 0.01, "length": -1}, "length:"),
        ({"shape": "haversine", "at": 5, "height": 0.01, "length": 0.015}, "length:"),
        ({"shape": "haversine", "at": 5, "height": 0.0, "length": 0.5}, "height:"),
        ({"shape": "pothole", "at": 5, "height": 0.03, "length": 0.5}, "height:"),
        ({"shape": "speed_hump", "at": 5, "height": -0.1, "length": 3.7}, "height:"),
        ({"shape": "speed_hump", "at": 5, "height": 2.0, "length": 3.7}, "height:"),
        ({"shape": "haversine", "at": float("nan"), "height": 0.01, "length": 0.5}, "at:"),
        ({"shape": "haversine", "at": 5, "height": "high", "length": 0.5}, "height:"),
    ],
)
def test_bad_events_raise_naming_the_parameter(kwargs, leading):
    with pytest.raises(ProfileError) as info:
        rp.add_event(flat(10.0, 0.01), **kwargs)
    assert str(info.value).startswith(leading)


def test_a_pothole_error_says_how_to_give_its_depth():
    with pytest.raises(ProfileError, match="negative height.*-0.03"):
        rp.add_event(flat(10.0, 0.01), "pothole", at=5, height=0.03, length=0.5)


def test_the_profile_must_be_a_profile():
    with pytest.raises(ProfileError, match="profile"):
        rp.add_event(np.zeros(10), "step", at=1, height=0.01, length=0.1)


def test_every_shape_is_documented_and_listed():
    assert set(SHAPES) == {
        "haversine",
        "rectangular",
        "triangular",
        "pothole",
        "step",
        "speed_hump",
    }
    for shape in SHAPES:
        assert f'``"{shape}"``' in rp.add_event.__doc__


# -- the command line ------------------------------------------------------------------------
SYNTH = ("synth", "--class", "B", "--length", "100", "--dx", "0.05", "--seed", "3")


def test_synth_event_adds_what_add_event_adds(tmp_path, cli):
    path = tmp_path / "road.csv"
    code, out, err = cli(
        *SYNTH,
        "-o",
        str(path),
        "--event",
        "haversine:at=50,height=0.05,length=0.5",
        "--event",
        "step: at=80, height=-0.01, length=0.1",
        "--json",
    )
    assert code == 0, err
    expected = rp.add_event(
        rp.add_event(
            rp.synthesize("B", length=100, dx=0.05, seed=3),
            "haversine",
            at=50,
            height=0.05,
            length=0.5,
        ),
        "step",
        at=80,
        height=-0.01,
        length=0.1,
    )
    np.testing.assert_allclose(rp.read(path).elevation, expected.elevation, atol=1e-12)
    document = json.loads(out)
    assert document["events"] == [
        {"shape": "haversine", "at_m": 50.0, "height_m": 0.05, "length_m": 0.5},
        {"shape": "step", "at_m": 80.0, "height_m": -0.01, "length_m": 0.1},
    ]
    assert document["history"] == list(expected.history)


def test_synth_json_with_events_validates_against_the_schema(tmp_path, cli):
    jsonschema = pytest.importorskip("jsonschema")
    from roadprofile.app import documents

    code, out, err = cli(
        *SYNTH,
        "-o",
        str(tmp_path / "r.erd"),
        "--json",
        "--event",
        "speed_hump:at=40,height=0.1,length=3.7",
        "--event",
        "pothole:at=60,height=-0.03,length=0.3",
    )
    assert code == 0, err
    document = json.loads(out)
    jsonschema.validate(document, documents.schema())
    broken = {**document, "events": [{**document["events"][0], "height": 0.1}]}
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(broken, documents.schema())
    code, out, err = cli(*SYNTH, "-o", str(tmp_path / "r.erd"), "--json")
    assert json.loads(out)["events"] == []


def test_synth_text_summary_lists_the_events(tmp_path, cli):
    code, out, err = cli(
        *SYNTH,
        "-o",
        str(tmp_path / "r.csv"),
        "--event",
        "triangular:at=10,height=0.02,length=1",
    )
    assert code == 0, err
    assert "events: triangular at 10 m" in out


@pytest.mark.parametrize(
    ("spec", "bad"),
    [
        ("haversine", "no ':'"),
        ("bump:at=50,height=0.05,length=0.5", "'bump'"),
        ("haversine:at=50,height=0.05,lenght=0.5", "'lenght=0.5'"),
        ("haversine:at=50,height=0.05,length=half", "'length=half'"),
        ("haversine:at=50,height=0.05", "missing length"),
        ("haversine:at=50,at=51,height=0.05,length=0.5", "'at' is given twice"),
        ("haversine:at=99.9,height=0.05,length=0.5", "at, length"),
        ("haversine:at=50,height=0.05,length=-0.5", "length: expected a positive"),
        ("pothole:at=50,height=0.05,length=0.5", "height: a pothole goes down"),
    ],
)
def test_a_bad_event_spec_is_exit_2_naming_event_and_the_bad_part(tmp_path, cli, spec, bad):
    path = tmp_path / "road.csv"
    code, out, err = cli(*SYNTH, "-o", str(path), "--event", spec)
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    assert f"--event {spec!r}" in err and bad in err
    assert "--length" not in err  # the event's length, not the road's option
    assert not path.exists()
