"""Tests of vehicle.plot: responses per speed, sweeps with thresholds and verdicts, FRF."""

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402

import roadprofile as rp  # noqa: E402
import vehicle  # noqa: E402
from roadprofile import ProfileError  # noqa: E402
from tests.conftest import run_python  # noqa: E402
from vehicle import plot as vplot  # noqa: E402

SPEEDS = (20.0, 60.0, 120.0)
# ISO 2631-1:1997 C.2.3: "not uncomfortable" below 0.315 m/s^2; "uncomfortable" from the
# geometric mean of the printed overlap 0.8-1.0 m/s^2
ISO_WARNING, ISO_INTERVENTION = 0.315, math.sqrt(0.8 * 1.0)


pytestmark = pytest.mark.usefixtures("no_show")


@pytest.fixture(scope="module")
def car():
    return vehicle.HalfCar()


@pytest.fixture(scope="module")
def road():
    return rp.synthesize("B", length=80.0, dx=0.1, seed=14)


@pytest.fixture(scope="module")
def frames(car, road):
    return {speed: vehicle.simulate(car, road, speed) for speed in SPEEDS}


@pytest.fixture(scope="module")
def table(car, road):
    return vehicle.sweep(car, road, SPEEDS)


def rendered(fig, tmp_path, name):
    """Save the figure as PNG, decode it, and return the image array."""
    path = tmp_path / f"{name}.png"
    fig.savefig(path, dpi=50)
    image = mpimg.imread(path)
    assert image.ndim == 3 and image.shape[0] > 50 and image.shape[1] > 50
    return image


def speed_lines(ax):
    return [line for line in ax.get_lines() if line.get_label().endswith("km/h")]


def threshold_lines(ax):
    return {line.get_gid(): line for line in ax.get_lines() if line.get_gid()}


# -- the module ---------------------------------------------------------------------------
def test_importing_vehicle_and_its_plot_module_does_not_import_matplotlib():
    code = "import sys, vehicle, vehicle.plot; print('matplotlib' in sys.modules)"
    assert run_python(code) == "False"


def test_vehicle_plot_attribute_is_the_plot_module():
    assert vehicle.plot is vplot


def test_plots_leave_rcparams_unchanged(car, frames, table):
    before = dict(matplotlib.rcParams)
    vplot.response(frames)
    vplot.response(frames, stacked=True)
    vplot.sweep(table)
    vplot.frf(car, 60)
    assert dict(matplotlib.rcParams) == before


def test_each_plot_draws_on_the_axes_it_is_given(car, frames, table):
    calls = {
        "response": lambda ax: vplot.response(frames, "body_vel_mps", ax),
        "sweep": lambda ax: vplot.sweep(table, "body_disp", ax),
        "frf": lambda ax: vplot.frf(car, 80, ax=ax),
    }
    for name, call in calls.items():
        fig, ax = plt.subplots()
        figures = plt.get_fignums()
        assert call(ax) is ax, name
        assert plt.get_fignums() == figures, f"{name} opened a new figure"


# -- response -----------------------------------------------------------------------------
def test_response_overlays_one_line_per_speed_against_distance_travelled(frames, tmp_path):
    ax = vplot.response(frames, "body_disp_m")
    assert isinstance(ax, Axes)
    lines = speed_lines(ax)
    assert [line.get_label() for line in lines] == ["20 km/h", "60 km/h", "120 km/h"]
    for line, speed in zip(lines, SPEEDS, strict=True):
        frame = frames[speed]
        # the distance travelled is v t with v in m/s
        np.testing.assert_allclose(line.get_xdata(), frame.index.to_numpy() * speed / 3.6)
        np.testing.assert_allclose(line.get_ydata(), frame["body_disp_m"].to_numpy() * 1e3)
    assert ax.get_xlabel() == "distance travelled [m]"
    assert "[mm]" in ax.get_ylabel()
    legend = [text.get_text() for text in ax.get_legend().get_texts()]
    assert legend == ["20 km/h", "60 km/h", "120 km/h"]
    rendered(ax.figure, tmp_path, "response")


def test_response_speed_colours_differ(frames):
    colours = {to_rgba(line.get_color()) for line in speed_lines(vplot.response(frames))}
    assert len(colours) == len(SPEEDS)


def test_response_against_time_uses_the_frame_index(frames):
    ax = vplot.response(frames, "body_acc_mps2", x="time")
    for line, speed in zip(speed_lines(ax), SPEEDS, strict=True):
        np.testing.assert_array_equal(line.get_xdata(), frames[speed].index.to_numpy())
        np.testing.assert_array_equal(line.get_ydata(), frames[speed]["body_acc_mps2"])
    assert ax.get_xlabel() == "time [s]"
    assert "[m/s²]" in ax.get_ylabel()


def test_response_takes_frames_with_their_speed_in_attrs_in_any_order(frames):
    ax = vplot.response([frames[120.0], frames[20.0], frames[60.0]], "body_vel_mps")
    lines = speed_lines(ax)
    assert [line.get_label() for line in lines] == ["20 km/h", "60 km/h", "120 km/h"]
    np.testing.assert_allclose(lines[0].get_ydata(), frames[20.0]["body_vel_mps"] * 1e3)
    assert "[mm/s]" in ax.get_ylabel()


def test_response_stacked_draws_one_panel_per_speed_with_shared_axes(frames, tmp_path):
    axes = vplot.response(frames, "body_acc_mps2", stacked=True)
    assert isinstance(axes, np.ndarray) and axes.size == len(SPEEDS)
    for panel, speed in zip(axes, SPEEDS, strict=True):
        (line,) = speed_lines(panel)
        assert line.get_label() == f"{speed:g} km/h"
        np.testing.assert_array_equal(line.get_ydata(), frames[speed]["body_acc_mps2"])
    assert len({panel.get_ylim() for panel in axes}) == 1
    assert len({panel.get_xlim() for panel in axes}) == 1
    assert axes[-1].get_xlabel() == "distance travelled [m]"
    assert any("[m/s²]" in panel.get_ylabel() for panel in axes)
    rendered(axes[0].figure, tmp_path, "stacked")


def test_response_stacked_refuses_the_wrong_number_of_axes(frames):
    fig, axes = plt.subplots(2, 1)
    with pytest.raises(ProfileError, match="ax"):
        vplot.response(frames, stacked=True, ax=axes)


def test_response_refuses_unknown_quantities_and_foreign_frames(frames):
    with pytest.raises(ProfileError, match="quantity"):
        vplot.response(frames, "body_jerk")
    with pytest.raises(ProfileError, match="x:"):
        vplot.response(frames, x="lap")
    trimmed = {20.0: frames[20.0].drop(columns="body_acc_mps2")}
    with pytest.raises(ProfileError, match="body_acc_mps2"):
        vplot.response(trimmed)
    with pytest.raises(ProfileError, match="speed_kmh"):
        vplot.response([frames[20.0].copy().rename_axis("t").pipe(_without_attrs)])
    with pytest.raises(ProfileError, match="frames_by_speed"):
        vplot.response({-5.0: frames[20.0]})


def _without_attrs(frame):
    frame.attrs = {}
    return frame


# -- sweep --------------------------------------------------------------------------------
def test_sweep_draws_rms_peak_and_aw_in_the_tables_values(table, tmp_path):
    ax = vplot.sweep(table, "body_acc")
    lines = {line.get_label(): line for line in ax.get_lines()}
    expected = {
        "RMS": "body_acc_rms_mps2",
        "peak: largest |value|": "body_acc_peak_mps2",
        "aw: ISO 2631-1 Wk-weighted RMS (judged)": "aw_mps2",
    }
    for label, column in expected.items():
        np.testing.assert_array_equal(lines[label].get_xdata(), SPEEDS)
        np.testing.assert_allclose(lines[label].get_ydata(), table[column])
    assert ax.get_xlabel() == "speed [km/h]"
    assert "[m/s²]" in ax.get_ylabel()
    rendered(ax.figure, tmp_path, "sweep")


def test_sweep_threshold_lines_sit_at_the_tables_thresholds(table):
    ax = vplot.sweep(table)
    found = threshold_lines(ax)
    warning, intervention = found["warning-threshold"], found["intervention-threshold"]
    np.testing.assert_allclose(warning.get_ydata(), [ISO_WARNING] * 2)
    np.testing.assert_allclose(intervention.get_ydata(), [ISO_INTERVENTION] * 2)
    np.testing.assert_allclose(warning.get_ydata(), table["warning_threshold"].iloc[0])
    assert "0.315 m/s²" in warning.get_label()
    assert "0.894 m/s²" in intervention.get_label()
    # the thresholds are inside the axes
    assert ax.get_ylim()[1] > ISO_INTERVENTION


def test_sweep_colours_the_judged_points_by_the_verdict_they_get(car, road, table):
    # limits between the speeds' peaks, so that the three verdicts all occur
    peaks = np.sort(table["body_acc_peak_mps2"].to_numpy())
    limits = vehicle.Thresholds(
        warning=(peaks[0] + peaks[1]) / 2,
        intervention=(peaks[1] + peaks[2]) / 2,
        metric="body_acc_peak_mps2",
    )
    judged = vehicle.sweep(car, road, SPEEDS, thresholds=limits)
    ax = vplot.sweep(judged)
    (points,) = [c for c in ax.collections if c.get_gid() == "verdict-points"]
    np.testing.assert_allclose(points.get_offsets()[:, 1], judged["body_acc_peak_mps2"])
    values = judged["body_acc_peak_mps2"].to_numpy()
    expected = np.where(
        values >= limits.intervention,
        "intervention",
        np.where(values >= limits.warning, "warning", "below warning"),
    )
    assert sorted(set(expected)) == ["below warning", "intervention", "warning"]
    colours = [to_rgba(vplot.VERDICT_COLOURS[v]) for v in expected]
    np.testing.assert_allclose(points.get_facecolors(), colours)
    found = threshold_lines(ax)
    np.testing.assert_allclose(found["warning-threshold"].get_ydata(), [limits.warning] * 2)
    np.testing.assert_allclose(
        found["intervention-threshold"].get_ydata(), [limits.intervention] * 2
    )


def test_sweep_draws_no_threshold_for_another_metric_or_when_told_not_to(table):
    # the default verdict judges aw: neither displacement nor thresholds=False show limits
    assert not threshold_lines(vplot.sweep(table, "body_disp"))
    ax = vplot.sweep(table, "body_acc", thresholds=False)
    assert not threshold_lines(ax)
    assert not [c for c in ax.collections if c.get_gid() == "verdict-points"]


def test_sweep_displacement_is_in_millimetres(table):
    ax = vplot.sweep(table, "body_disp")
    lines = {line.get_label(): line for line in ax.get_lines()}
    np.testing.assert_allclose(lines["RMS"].get_ydata(), table["body_disp_rms_m"] * 1e3)
    assert "[mm]" in ax.get_ylabel()


def test_sweep_refuses_unknown_quantities_and_tables_without_the_columns(table):
    with pytest.raises(ProfileError, match="quantity"):
        vplot.sweep(table, "body_jerk")
    with pytest.raises(ProfileError, match="aw_mps2"):
        vplot.sweep(table.drop(columns="aw_mps2"))
    with pytest.raises(ProfileError, match="table"):
        vplot.sweep(table.to_numpy())


# -- frequency response -------------------------------------------------------------------
def test_frf_is_the_magnitude_of_the_cars_frf(car):
    freq = np.geomspace(0.2, 20.0, 50)
    ax = vplot.frf(car, (40, 100), ax=None, freq_hz=freq)
    lines = speed_lines(ax)
    assert [line.get_label() for line in lines] == ["40 km/h", "100 km/h"]
    np.testing.assert_allclose(
        lines[1].get_ydata(), np.abs(car.frf(freq, 100)["body_acc_mps2"].to_numpy())
    )
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert "[Hz]" in ax.get_xlabel() and "(m/s²)/m" in ax.get_ylabel()


def test_frf_of_body_acceleration_tends_to_omega_squared_at_low_frequency(car):
    # a wavelength far longer than the wheelbase: the body follows the road, so the
    # acceleration per metre of road height is (2 pi f)^2
    freq = np.array([0.02, 0.05])
    ax = vplot.frf(car, 20, freq_hz=freq, modes=False)
    (line,) = speed_lines(ax)
    np.testing.assert_allclose(line.get_ydata(), (2 * np.pi * freq) ** 2, rtol=0.01)


def test_frf_marks_the_natural_frequencies(car, tmp_path):
    ax = vplot.frf(car, 60)
    marked = sorted(line.get_xdata()[0] for line in ax.get_lines() if line.get_linestyle() == ":")
    np.testing.assert_allclose(marked, np.sort(car.modes()["frequency_hz"].to_numpy()))
    (box,) = [text for text in ax.texts if text.get_gid() == "modes"]
    for name in ("bounce", "pitch", "front wheel hop", "rear wheel hop"):
        assert name in box.get_text()
    rendered(ax.figure, tmp_path, "frf")


def test_frf_refuses_a_non_car_and_bad_frequencies(car):
    with pytest.raises(ProfileError, match="car"):
        vplot.frf("sedan", 60)
    with pytest.raises(ProfileError, match="freq_hz"):
        vplot.frf(car, 60, freq_hz=[0.0, 1.0])
    with pytest.raises(ProfileError, match="speed_kmh"):
        vplot.frf(car, 0)
