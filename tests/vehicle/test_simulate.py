"""simulate: exact response to a piecewise-linear road, against solve_ivp, lsim and the FRF."""

import numpy as np
import pytest
from scipy import integrate, signal

import roadprofile as rp
import vehicle
from vehicle.halfcar import OUTPUTS

RESPONSES = [name for name in OUTPUTS if not name.endswith("_road_m")]


def bump_profile(start=0.0):
    """A 50 mm, 1 m long cosine bump 10 m into a 30 m flat road, 5 cm samples."""
    x = np.arange(0, 30.0 + 1e-9, 0.05)
    inside = (x >= 10) & (x <= 11)
    z = np.where(inside, 0.025 * (1 - np.cos(2 * np.pi * (x - 10))), 0.0)
    return rp.Profile(z, 0.05, start=start, name="bump")


def random_profile(length=100.0, dx=0.1, seed=7, start=478.0):
    """Red noise (AR(1) filtered white noise), 5 mm standard deviation."""
    rng = np.random.default_rng(seed)
    n = int(round(length / dx)) + 1
    z = signal.lfilter([1.0], [1.0, -0.95], rng.standard_normal(n))
    z = 0.005 * (z - z.mean()) / z.std()
    return rp.Profile(z, dx, start=start, name="random")


def road_under(profile, offset, speed, times):
    """Height, and slope in time (the mean of both sides at a knot), under an axle."""
    z, dx = profile.elevation, profile.dx
    slopes = np.diff(z) / dx * speed
    position = (offset + speed * times) / dx
    height = np.interp(position, np.arange(z.size), z)
    nearest = np.rint(position).astype(int)
    on_knot = np.abs(position - nearest) < 1e-9
    left = slopes[np.clip(np.where(on_knot, nearest - 1, np.floor(position).astype(int)), 0, None)]
    right = slopes[
        np.clip(np.where(on_knot, nearest, np.floor(position).astype(int)), None, slopes.size - 1)
    ]
    return height, 0.5 * (left + right)


def lsim_reference(car, profile, speed_kmh, times):
    """scipy's lsim (first-order hold) from static equilibrium, on the same road samples."""
    v = speed_kmh / 3.6
    front, front_slope = road_under(profile, car.a1 + car.a2, v, times)
    rear, rear_slope = road_under(profile, 0.0, v, times)
    a, b, c, d = car.state_space()
    inputs = np.column_stack([front, rear, front_slope, rear_slope])
    x0 = -np.linalg.solve(a, b[:, :2] @ inputs[0, :2])
    _, expected, _ = signal.lsim((a, b, c, d), inputs, times, X0=x0, interp=True)
    return expected


def reference(car, profile, speed_kmh, times):
    """Outputs from solve_ivp (DOP853) on M q'' + C q' + K q = K_r r + C_r r'.

    Integrated segment by segment between the knots of either wheel, where r' is
    constant, so the solver never steps over a kink of the road.
    """
    v = speed_kmh / 3.6
    wheelbase = car.a1 + car.a2
    mass = np.diag(car.mass_matrix())
    damp, stiff = car.damping_matrix(), car.stiffness_matrix()
    road_k, road_c = car.road_stiffness_matrix(), car.road_damping_matrix()
    z, dx = profile.elevation, profile.dx
    knots = np.arange(z.size) * dx
    offsets = np.array([wheelbase, 0.0])
    end = times[-1]
    breaks = np.unique(np.concatenate([(knots - wheelbase) / v, knots / v, [0.0, end]]))
    breaks = breaks[(breaks >= 0) & (breaks <= end)]

    r0 = np.interp(offsets / dx, np.arange(z.size), z)
    state = np.concatenate([np.linalg.solve(stiff, road_k @ r0), np.zeros(4)])
    states = np.empty((times.size, 8))
    for ta, tb in zip(breaks[:-1], breaks[1:], strict=True):
        middle = (offsets + v * 0.5 * (ta + tb)) / dx
        segment = np.floor(middle).astype(int)
        slope = (z[segment + 1] - z[segment]) / dx * v
        start_height = np.interp((offsets + v * ta) / dx, np.arange(z.size), z)

        def rhs(t, y, ta=ta, slope=slope, start_height=start_height):
            q, dq = y[:4], y[4:]
            r = start_height + slope * (t - ta)
            return np.concatenate(
                [dq, (road_k @ r + road_c @ slope - damp @ dq - stiff @ q) / mass]
            )

        last = tb == end
        inside = (times >= ta) & ((times < tb) | last)
        t_eval = times[inside]
        if t_eval.size == 0 or t_eval[-1] < tb:
            t_eval = np.append(t_eval, tb)
        sol = integrate.solve_ivp(
            rhs, (ta, tb), state, method="DOP853", t_eval=t_eval, rtol=1e-12, atol=1e-15
        )
        states[inside] = sol.y[:, : inside.sum()].T
        state = sol.y[:, -1]

    q, dq = states[:, :4], states[:, 4:]
    front, front_slope = road_under(profile, wheelbase, v, times)
    rear, rear_slope = road_under(profile, 0.0, v, times)
    r, dr = np.column_stack([front, rear]), np.column_stack([front_slope, rear_slope])
    ddq = (r @ road_k.T + dr @ road_c.T - dq @ damp.T - q @ stiff.T) / mass
    zs, th, zu1, zu2 = q.T
    return {
        "body_disp_m": zs,
        "body_vel_mps": dq[:, 0],
        "body_acc_mps2": ddq[:, 0],
        "pitch_rad": th,
        "pitch_acc_radps2": ddq[:, 1],
        "front_wheel_m": zu1,
        "rear_wheel_m": zu2,
        "front_susp_defl_m": zs - car.a1 * th - zu1,
        "rear_susp_defl_m": zs + car.a2 * th - zu2,
        "front_tyre_force_n": car.kt1 * (front - zu1) + car.ct1 * (front_slope - dq[:, 2]),
        "rear_tyre_force_n": car.kt2 * (rear - zu2) + car.ct2 * (rear_slope - dq[:, 3]),
        "front_road_m": front,
        "rear_road_m": rear,
    }


def relative_rms_errors(result, expected):
    return {
        name: np.sqrt(np.mean((result[name].to_numpy() - expected[name]) ** 2))
        / np.sqrt(np.mean(expected[name] ** 2))
        for name in RESPONSES
    }


@pytest.mark.parametrize("speed_kmh", [20, 120])
def test_bump_response_matches_solve_ivp_within_1e_4(speed_kmh):
    car = vehicle.HalfCar()
    profile = bump_profile()
    result = vehicle.simulate(car, profile, speed_kmh)
    errors = relative_rms_errors(
        result, reference(car, profile, speed_kmh, result.index.to_numpy())
    )
    assert max(errors.values()) <= 1e-4, errors


@pytest.mark.parametrize(("speed_kmh", "length"), [(20, 40.0), (120, 120.0)])
def test_random_road_response_matches_solve_ivp_within_1e_4(speed_kmh, length):
    car = vehicle.HalfCar()
    profile = random_profile(length=length)
    result = vehicle.simulate(car, profile, speed_kmh)
    errors = relative_rms_errors(
        result, reference(car, profile, speed_kmh, result.index.to_numpy())
    )
    assert max(errors.values()) <= 1e-4, errors


@pytest.mark.parametrize(
    "car",
    [vehicle.HalfCar(c1=0, c2=0, ct1=0, ct2=0), vehicle.HalfCar(c1=200000, ct2=3000)],
    ids=["undamped", "overdamped front wheel"],
)
def test_undamped_and_overdamped_cars_match_solve_ivp(car):
    profile = bump_profile().segment(5.0, 20.0)
    result = vehicle.simulate(car, profile, 60)
    errors = relative_rms_errors(result, reference(car, profile, 60, result.index.to_numpy()))
    assert max(errors.values()) <= 1e-4, errors


@pytest.mark.parametrize("dt", [0.0031, 0.0071])
def test_output_step_off_the_knots_is_still_exact(dt):
    # 0.0071 s at 120 km/h spans more than two road samples per step
    car = vehicle.HalfCar()
    profile = random_profile(length=60.0, seed=3)
    result = vehicle.simulate(car, profile, 120, dt=dt)
    times = result.index.to_numpy()
    np.testing.assert_allclose(np.diff(times), dt, rtol=1e-9)
    errors = relative_rms_errors(result, reference(car, profile, 120, times))
    assert max(errors.values()) <= 1e-4, errors


def test_matches_lsim_first_order_hold_when_knots_lie_on_the_grid():
    # wheelbase 2.64 m = 132 samples of 2 cm: both wheels' knots on the output grid,
    # where lsim's first-order hold is the exact solution too
    car = vehicle.HalfCar()
    profile = random_profile(length=40.0, dx=0.02, seed=5, start=0.0)
    result = vehicle.simulate(car, profile, 72)
    times = result.index.to_numpy()
    expected = lsim_reference(car, profile, 72, times)
    scale = np.abs(expected).max(axis=0)
    np.testing.assert_allclose(result.to_numpy(), expected, rtol=0, atol=1e-9 * scale.max())
    np.testing.assert_allclose(result.to_numpy() / scale, expected / scale, atol=1e-8)


@pytest.mark.parametrize(
    "car",
    [
        vehicle.HalfCar(),
        vehicle.HalfCar(c1=0, c2=0, ct1=0, ct2=0),
        vehicle.HalfCar(c1=200000, ct2=3000),
    ],
    ids=["table 1", "undamped", "overdamped front wheel"],
)
def test_long_road_over_many_recursion_blocks_matches_lsim(car):
    # 12 001 steps of 1 ms: several blocks of the rescaled cumulative sum carried over,
    # and the overdamped car's fast real mode (-1306 1/s) on its sosfilt fallback
    profile = random_profile(length=242.64, dx=0.02, seed=11, start=0.0)
    result = vehicle.simulate(car, profile, 72)
    times = result.index.to_numpy()
    assert times.size == 12_001
    expected = lsim_reference(car, profile, 72, times)
    scale = np.abs(expected).max(axis=0)
    np.testing.assert_allclose(result.to_numpy() / scale, expected / scale, atol=1e-9)


def test_constant_road_keeps_the_car_in_static_equilibrium():
    h = 0.04
    result = vehicle.simulate(vehicle.HalfCar(), rp.Profile(np.full(300, h), 0.1), 60)
    for name in ("body_disp_m", "front_wheel_m", "rear_wheel_m", "front_road_m", "rear_road_m"):
        np.testing.assert_allclose(result[name], h, rtol=1e-12)
    others = [name for name in OUTPUTS if name not in ("body_disp_m", "front_wheel_m")]
    others = [name for name in others if not name.endswith(("wheel_m", "road_m"))]
    scale = {"front_tyre_force_n": 1e6, "rear_tyre_force_n": 1e6}
    for name in others:
        np.testing.assert_allclose(result[name], 0.0, atol=1e-12 * scale.get(name, 1.0))


def test_flat_road_gives_no_motion():
    result = vehicle.simulate(vehicle.HalfCar(), rp.Profile(np.zeros(500), 0.05), 90)
    assert np.all(np.abs(result.to_numpy()) <= 1e-300)


def test_a_step_up_settles_at_the_new_height_without_load():
    h = 0.03
    x = np.arange(0, 200.0, 0.25)
    profile = rp.Profile(np.where(x >= 5.0, h, 0.0), 0.25)
    final = vehicle.simulate(vehicle.HalfCar(), profile, 40).iloc[-1]
    for name in ("body_disp_m", "front_wheel_m", "rear_wheel_m"):
        assert final[name] == pytest.approx(h, rel=1e-9)
    for name in ("pitch_rad", "front_susp_defl_m", "rear_susp_defl_m", "body_acc_mps2"):
        assert abs(final[name]) < 1e-9
    assert abs(final["front_tyre_force_n"]) < 1e-4 and abs(final["rear_tyre_force_n"]) < 1e-4


def test_starts_at_rest_in_static_equilibrium_on_a_sloped_road():
    car = vehicle.HalfCar()
    profile = rp.Profile(0.02 * np.arange(100) * 0.1, 0.1, start=12.0)  # 2 % grade
    first = vehicle.simulate(car, profile, 30).iloc[0]
    r = np.array([0.02 * (car.a1 + car.a2), 0.0])
    q = np.linalg.solve(car.stiffness_matrix(), car.road_stiffness_matrix() @ r)
    assert first["body_vel_mps"] == 0.0 or abs(first["body_vel_mps"]) < 1e-15
    np.testing.assert_allclose(
        first[["body_disp_m", "pitch_rad", "front_wheel_m", "rear_wheel_m"]].to_numpy(float),
        q,
        atol=1e-15,
    )
    np.testing.assert_allclose(first[["front_road_m", "rear_road_m"]].to_numpy(float), r)


@pytest.mark.parametrize("speed_kmh", [30, 90])
def test_sinusoidal_road_steady_state_matches_the_frf(speed_kmh):
    car = vehicle.HalfCar()
    wavelength, amplitude, dx = 7.0, 0.01, 0.01
    x = np.arange(0, 250.0, dx)
    profile = rp.Profile(amplitude * np.sin(2 * np.pi * x / wavelength), dx)
    result = vehicle.simulate(car, profile, speed_kmh)
    v = speed_kmh / 3.6
    t = result.index.to_numpy()
    steady = t > t[-1] - 3.0
    freq = v / wavelength
    frf = car.frf([freq], speed_kmh).iloc[0]
    phase = 2 * np.pi * (car.a1 + car.a2) / wavelength  # front road at t = 0
    carrier = amplitude * np.exp(1j * (2 * np.pi * freq * t[steady] + phase))
    for name in OUTPUTS:
        expected = (frf[name] * carrier).imag
        error = np.abs(result[name].to_numpy()[steady] - expected).max()
        assert error <= 2e-3 * np.abs(frf[name]) * amplitude, name


def test_default_step_is_the_profile_spacing_never_coarser_than_2_5_ms():
    car = vehicle.HalfCar()
    fine = vehicle.simulate(car, random_profile(length=30, dx=0.05), 120)
    assert np.diff(fine.index).mean() == pytest.approx(0.05 / (120 / 3.6), rel=1e-12)
    coarse = vehicle.simulate(car, random_profile(length=30, dx=0.25), 20)
    step = np.diff(coarse.index).mean()
    natural = 0.25 / (20 / 3.6)
    assert step <= 2.5e-3 * (1 + 1e-12)
    assert natural / step == pytest.approx(round(natural / step), abs=1e-9)
    assert coarse.index.name == "time_s" and list(coarse.columns) == list(OUTPUTS)


def test_rear_road_is_the_front_road_delayed_by_the_wheelbase_interpolated():
    car = vehicle.HalfCar()
    profile = random_profile(length=50, dx=0.1, start=100.0)
    result = vehicle.simulate(car, profile, 50)
    v, t = 50 / 3.6, result.index.to_numpy()
    x, z = profile.distance, profile.elevation
    np.testing.assert_allclose(
        result["front_road_m"], np.interp(profile.start + car.a1 + car.a2 + v * t, x, z)
    )
    np.testing.assert_allclose(result["rear_road_m"], np.interp(profile.start + v * t, x, z))
    assert t[-1] <= (profile.length - car.a1 - car.a2) / v + 1e-12


def test_profile_shorter_than_the_wheelbase_is_an_error():
    with pytest.raises(rp.ProfileError, match="wheelbase"):
        vehicle.simulate(vehicle.HalfCar(), rp.Profile(np.zeros(20), 0.1), 50)


@pytest.mark.parametrize(
    ("kwargs", "match"), [({"speed_kmh": -5}, "speed_kmh"), ({"dt": 0}, "dt")]
)
def test_bad_speed_or_step_is_an_error(kwargs, match):
    arguments = {"speed_kmh": 50, **kwargs}
    speed = arguments.pop("speed_kmh")
    with pytest.raises(rp.ProfileError, match=match):
        vehicle.simulate(vehicle.HalfCar(), bump_profile(), speed, **arguments)


def test_a_car_simulated_again_after_another_car_gives_its_own_response_again():
    # the modes and gains are kept per (car, step): another car in between, or an equal
    # car built anew, must neither change nor be handed the first car's response; knots
    # on the output grid (as above), where lsim's first-order hold is exact too
    profile = random_profile(length=40.0, dx=0.02, seed=5, start=0.0)
    car, other = vehicle.HalfCar(), vehicle.HalfCar(k1=60000.0)
    first = vehicle.simulate(car, profile, 72)
    between = vehicle.simulate(other, profile, 72)
    again = vehicle.simulate(car, profile, 72)
    np.testing.assert_array_equal(again.to_numpy(), first.to_numpy())
    np.testing.assert_array_equal(
        vehicle.simulate(vehicle.HalfCar(), profile, 72).to_numpy(), first.to_numpy()
    )
    expected = lsim_reference(other, profile, 72, between.index.to_numpy())
    scale = np.abs(expected).max(axis=0)
    np.testing.assert_allclose(between.to_numpy() / scale, expected / scale, atol=1e-8)
    assert np.abs(between["body_acc_mps2"] - first["body_acc_mps2"]).max() > 1e-3
