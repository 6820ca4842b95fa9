"""`read_channels`: every elevation channel of a file, keyed by the file's own names."""

import io

import numpy as np
import pytest

import roadprofile as rp
from roadprofile.profile import ProfileError


def tracks(n=400, dx=0.25, seed=3):
    rng = np.random.default_rng(seed)
    left, right = np.cumsum(rng.normal(0.0, 0.001, (2, n)), axis=1)
    return rp.Profile(left, dx, name="LEFT"), rp.Profile(right, dx, name="RIGHT")


def test_every_erd_channel_is_a_profile_keyed_by_its_name(tmp_path):
    left, right = tracks()
    path = rp.write([left, right], tmp_path / "run.erd")
    channels = rp.read_channels(path)
    assert list(channels) == ["LEFT", "RIGHT"]
    np.testing.assert_array_equal(channels["LEFT"].elevation, left.elevation)
    np.testing.assert_array_equal(channels["RIGHT"].elevation, right.elevation)
    assert channels["RIGHT"].name == "run:RIGHT"
    assert channels["RIGHT"].meta["channel"] == "RIGHT"


def test_read_still_asks_for_a_channel_and_lists_them(tmp_path):
    path = rp.write(list(tracks()), tmp_path / "run.erd")
    with pytest.raises(ProfileError, match="LEFT.*RIGHT.*channel="):
        rp.read(path)
    assert rp.read(path, channel="RIGHT").meta["channel"] == "RIGHT"


@pytest.mark.parametrize(
    ("file", "text", "names", "second", "dx"),
    [
        pytest.param(
            "two.csv",
            "elevation_left_mm,distance_m,elevation_right_mm\n1,0,4\n2,0.25,5\n3,0.5,6\n",
            ["elevation_left", "elevation_right"],  # a channel is named without its unit
            [0.004, 0.005, 0.006],
            0.25,
            id="every column but distance",
        ),
        pytest.param(
            "bare.csv", "0,1,4\n1,2,5\n2,3,6\n", ["column 1", "column 2"], [4, 5, 6], 1.0,
            id="without header, named by position",
        ),
    ],
)
def test_every_csv_column_but_distance_is_a_channel(tmp_path, file, text, names, second, dx):
    path = tmp_path / file
    path.write_text(text)
    channels = rp.read_channels(path)
    assert list(channels) == names
    np.testing.assert_allclose(channels[names[1]].elevation, second)
    assert channels[names[0]].dx == dx
    assert channels[names[0]].name == f"{path.stem}:{names[0]}"


def test_two_columns_of_one_name_in_two_units_keep_their_whole_names(tmp_path):
    path = tmp_path / "twice.csv"
    path.write_text("distance_m,z (m),z (mm)\n0,0.001,1\n0.25,0.002,2\n0.5,0.003,3\n")
    channels = rp.read_channels(path)
    assert list(channels) == ["z (m)", "z (mm)"]
    np.testing.assert_allclose(channels["z (mm)"].elevation, channels["z (m)"].elevation)


@pytest.mark.parametrize("suffix", [".csv", ".erd"])
def test_the_wheel_paths_of_a_road_read_back_by_name_from_csv_as_from_erd(tmp_path, suffix):
    left, right = rp.synthesize_tracks("B", length=60.0, dx=0.25, seed=3)
    path = rp.write([left, right], tmp_path / f"road{suffix}")
    channels = rp.read_channels(path)
    assert list(channels) == ["LEFT", "RIGHT"]
    np.testing.assert_array_equal(channels["LEFT"].elevation, left.elevation)
    np.testing.assert_array_equal(channels["RIGHT"].elevation, right.elevation)
    assert channels["LEFT"].distance[0] == left.start and channels["RIGHT"].dx == left.dx


def test_csv_columns_must_share_one_grid(tmp_path):
    left, right = rp.synthesize_tracks("B", length=60.0, dx=0.25, seed=3)
    with pytest.raises(ProfileError, match="share one grid"):
        rp.write([left, right.resample(0.5)], tmp_path / "road.csv")


def test_crg_long_sections_keep_their_names_and_unnamed_ones_are_keyed_by_offset(tmp_path):
    left, right = tracks(n=80)
    path = rp.write([right, left], tmp_path / "road.crg", v=[-0.75, 0.75])
    channels = rp.read_channels(path)
    assert list(channels) == ["LEFT", "RIGHT"]  # the profiles' names, left to right
    np.testing.assert_allclose(channels["LEFT"].elevation, left.elevation, atol=1e-9)
    np.testing.assert_allclose(channels["RIGHT"].elevation, rp.read(path, v=-0.75).elevation)
    # three long sections of unnamed profiles: their lateral offsets [m]
    grid = [rp.Profile(p.elevation, p.dx) for p in (right, left, right)]
    path = rp.write(grid, tmp_path / "grid.crg", v=[-0.75, 0.25, 0.75])
    channels = rp.read_channels(path)
    assert list(channels) == ["v=0.75", "v=0.25", "v=-0.75"]  # left to right
    np.testing.assert_allclose(channels["v=0.75"].elevation, right.elevation, atol=1e-9)


def test_a_binary_stream_reads_like_the_file(tmp_path):
    path = rp.write(list(tracks()), tmp_path / "run.erd")
    from_stream = rp.read_channels(io.BytesIO(path.read_bytes()))
    assert list(from_stream) == ["LEFT", "RIGHT"]
    np.testing.assert_array_equal(
        from_stream["LEFT"].elevation, rp.read_channels(path)["LEFT"].elevation
    )


def test_a_single_channel_file_gives_one(tmp_path):
    path = rp.write(tracks()[0], tmp_path / "one.csv")
    channels = rp.read_channels(path)
    assert len(channels) == 1
    (profile,) = channels.values()
    assert profile.name.startswith("one:")


def test_channels_with_dropped_ends_share_one_grid(tmp_path):
    path = tmp_path / "ends.csv"
    rows = [f"{0.25 * i},{'' if i < 2 else 0.001 * i},{0.002 * i}" for i in range(12)]
    path.write_text("distance_m,left_m,right_m\n" + "\n".join(rows) + "\n")
    channels = rp.read_channels(path, gaps="interpolate")
    left, right = channels["left"], channels["right"]
    assert (left.n, left.dx, left.start) == (right.n, right.dx, right.start) == (10, 0.25, 0.5)
    np.testing.assert_allclose(right.elevation, 0.002 * np.arange(2, 12))


def test_read_options_apply_to_every_channel(tmp_path):
    path = tmp_path / "opts.csv"
    path.write_text("distance_m,a,b\n0,1,-9999\n0.25,2,5\n0.5,3,6\n0.75,4,7\n")
    channels = rp.read_channels(path, units="mm", missing=(-9999,), gaps="interpolate")
    np.testing.assert_allclose(channels["b"].elevation, [0.005, 0.006, 0.007])
    # the sentinel at the start of b is dropped, so a is cut to the distances b covers
    np.testing.assert_allclose(channels["a"].elevation, [0.002, 0.003, 0.004])
    assert channels["a"].start == channels["b"].start == 0.25


def test_an_error_names_the_channel_and_the_file(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("distance_m,a,b\n0,1,4\n0.25,2,\n0.5,3,6\n")
    with pytest.raises(ProfileError, match=r"channel 'b'.*bad\.csv.*line 3"):
        rp.read_channels(path)


def test_channel_is_not_an_option_of_read_channels(tmp_path):
    path = rp.write(list(tracks()), tmp_path / "run.erd")
    with pytest.raises(TypeError):
        rp.read_channels(path, channel="LEFT")


@pytest.mark.parametrize("suffix", [".erd", ".csv", ".crg"])
def test_each_channel_is_the_profile_read_alone_named_as_a_channel(tmp_path, suffix):
    # made in one go, each channel is what reading it alone and deriving it gives: the same
    # samples, name, meta (its order too) and history
    left, right = tracks()
    right = right.derive(right.elevation + 1e-3, step="raised")
    if suffix == ".csv":
        path = tmp_path / "run.csv"
        frame = left.to_frame().assign(RIGHT=right.elevation).rename(
            columns={"elevation_m": "LEFT"})
        path.write_text(frame.to_csv(index=False))
        options = [{"channel": "LEFT"}, {"channel": "RIGHT"}]
    elif suffix == ".crg":
        path = rp.write([left, right], tmp_path / "run.crg", v=(0.75, -0.75))
        options = [{"v": 0.75}, {"v": -0.75}]
    else:
        path = rp.write([left, right], tmp_path / "run.erd")
        options = [{"channel": 0}, {"channel": 1}]
    z = left.elevation.copy()
    z[5] = -9999.0  # a dropout, filled: a step of to_profile's before the channel's step
    channels = rp.read_channels(path, gaps="interpolate", missing=(-9999,))
    assert len(channels) == 2
    for (key, profile), option in zip(channels.items(), options, strict=True):
        alone = rp.read(path, gaps="interpolate", missing=(-9999,), **option)
        expected = alone.derive(step=f"channel {key!r} of {path.name}",
                                name=f"run:{key}", meta={"channel": key})
        assert profile.elevation.tobytes() == expected.elevation.tobytes()
        assert (profile.name, profile.dx, profile.start) == (
            expected.name, expected.dx, expected.start)
        assert list(profile.meta.items()) == list(expected.meta.items())
        assert [str(s) for s in profile.history] == [str(s) for s in expected.history][:-1] + [
            f"channel {key!r} of {path.name}"]
