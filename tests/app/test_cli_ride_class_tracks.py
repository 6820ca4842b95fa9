"""``roadprofile ride --class C --tracks``: the half-car on each wheel path of the pair that
`roadprofile.synthesize_tracks` makes, shown as the ride of a two-track file; misuse exits 2
naming the option."""

import json

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.app import documents
from roadprofile.app.cli import SYNTHETIC_DX_M
from tests.vehicle.test_ride_tracks import assert_rows_are_the_sweep  # the same speeds, (40, 100)
from vehicle.halfcar import HalfCar
from vehicle.sweep import METRICS, sweep

jsonschema = pytest.importorskip("jsonschema", reason="jsonschema is a test dependency")

SPEEDS = (40, 100)
RIDE = ("ride", "--class", "C", "--length", "300", "--seed", "4", "--speeds", "40,100")


def ride_json(cli, *argv):
    code, out, err = cli(*RIDE, *argv, "--json")
    assert code == 0, err
    document = json.loads(out)
    jsonschema.validate(document, documents.schema())
    return document


@pytest.mark.parametrize(
    ("options", "library"),
    [
        ((), {}),
        (
            ("--track-width", "1.8", "--coherence", "ammon"),
            {"track_width": 1.8, "coherence": "ammon"},
        ),
    ],
    ids=["defaults", "ammon"],
)
def test_each_wheel_path_is_the_sweep_of_that_synthesized_track(cli, options, library):
    document = ride_json(cli, "--tracks", *options)
    assert "road" not in document and "sweep" not in document
    tracks = document["tracks"]
    assert [(t["track"], t["channel"]) for t in tracks] == [("left", "LEFT"), ("right", "RIGHT")]
    pair = rp.synthesize_tracks("C", length=300.0, dx=SYNTHETIC_DX_M, seed=4, **library)
    car = HalfCar()
    for entry, track in zip(tracks, pair, strict=True):
        assert entry["road"]["n_samples"] == track.n == 6001
        assert_rows_are_the_sweep(entry["sweep"], sweep(car, track, SPEEDS))
    # the tracks are two roads: their rides differ
    left, right = ([row["aw_mps2"] for row in t["sweep"]] for t in tracks)
    assert not np.allclose(left, right)


def test_the_left_wheel_path_rides_the_one_track_road(cli):
    # synthesize_tracks' left track is rp.synthesize of the same seed: so is its ride
    left = ride_json(cli, "--tracks")["tracks"][0]["sweep"]
    one = ride_json(cli)["sweep"]
    for row, alone in zip(left, one, strict=True):
        for column in METRICS:
            assert row[column] == pytest.approx(alone[column], rel=1e-12), column


def test_without_tracks_the_ride_of_class_is_one_track_as_before(cli):
    document = ride_json(cli)
    assert "tracks" not in document
    one = rp.synthesize("C", length=300.0, dx=SYNTHETIC_DX_M, seed=4)
    assert document["road"]["n_samples"] == one.n
    assert_rows_are_the_sweep(document["sweep"], sweep(HalfCar(), one, SPEEDS))


def test_the_text_shows_left_and_right_side_by_side(cli):
    code, out, err = cli(*RIDE, "--tracks")
    assert code == 0 and err == ""
    assert "half-car on each wheel path (left LEFT, right RIGHT)" in out.splitlines()[0]
    header = out.splitlines()[3].split()
    assert header[:4] == ["left", "right", "left", "right"]
    code, out, _ = cli(*RIDE)
    assert "wheel path" not in out and " right " not in out


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["--class", "C", "--track-width", "2"], "--track-width"),
        (["--class", "C", "--coherence", "ammon"], "--coherence"),
        (["--class", "C", "--tracks", "--track-width", "0"], "--track-width"),
        (["--class", "C", "--tracks", "--track-width", "-1.5"], "--track-width"),
        (["--class", "C", "--tracks", "--dx", "0"], "--dx"),
        (["--class", "C", "--tracks", "--left", "L", "--right", "R"], "--left/--right"),
        (["--tracks"], "--tracks"),
        (["--track-width", "1.5"], "--track-width"),
        (["--coherence", "isotropic"], "--coherence"),
        (["PATH", "--tracks"], "--tracks"),
        (["PATH", "--tracks", "--track-width", "1.5"], "--tracks"),
        (["PATH", "--coherence", "ammon"], "--coherence"),
    ],
)
def test_misused_track_options_exit_2_naming_the_option(tmp_path, cli, argv, option):
    path = tmp_path / "road.csv"
    rp.write(rp.synthesize("B", length=100.0, dx=0.1, seed=1), path)
    argv = [str(path) if a == "PATH" else a for a in argv]
    code, out, err = cli("ride", *argv, "--speeds", "60")
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and option in err, err


def test_synth_and_ride_share_the_track_options():
    from roadprofile.app.cli import build_parser

    parser = build_parser()
    commands = next(a for a in parser._actions if a.dest == "command").choices
    for option in ("--track-width", "--coherence"):
        synth, ride = (commands[c]._option_string_actions[option] for c in ("synth", "ride"))
        assert (synth.help, synth.choices, synth.type) == (ride.help, ride.choices, ride.type)
    assert commands["ride"]._option_string_actions["--coherence"].choices == tuple(
        rp.coherence.MODELS
    )
