"""HalfCar: Table 1 parameters, Lagrange matrices, modes and frequency response."""

import numpy as np
import pytest
import scipy.linalg

import roadprofile as rp
import vehicle
from vehicle.halfcar import OUTPUTS

TABLE_1 = {
    "m": 2290,
    "Iy": 2771,
    "m1": 185,
    "m2": 215,
    "k1": 50000,
    "k2": 38000,
    "c1": 10000,
    "c2": 11000,
    "kt1": 460000,
    "kt2": 500000,
    "ct1": 460,
    "ct2": 500,
    "a1": 1.38,
    "a2": 1.26,
}


def newton_matrices(p):
    """M, C, K, K_r, C_r written out from Newton's laws, body by body.

    Spring/damper forces on the body: F1 = -k1 d1 - c1 d1', F2 = -k2 d2 - c2 d2' with
    d1 = z_s - a1 th - z_u1, d2 = z_s + a2 th - z_u2. Body: m z_s'' = F1 + F2;
    pitch (theta positive lowers the front): Iy th'' = -a1 F1 + a2 F2;
    wheels: m1 z_u1'' = -F1 - kt1 (z_u1 - r1) - ct1 (z_u1' - r1'), same at the rear.
    """
    m, iy, m1, m2 = p["m"], p["Iy"], p["m1"], p["m2"]
    a1, a2 = p["a1"], p["a2"]

    def block(s1, s2, t1, t2):
        return np.array(
            [
                [s1 + s2, -a1 * s1 + a2 * s2, -s1, -s2],
                [-a1 * s1 + a2 * s2, a1**2 * s1 + a2**2 * s2, a1 * s1, -a2 * s2],
                [-s1, a1 * s1, s1 + t1, 0.0],
                [-s2, -a2 * s2, 0.0, s2 + t2],
            ]
        )

    mass = np.diag([m, iy, m1, m2]).astype(float)
    stiff = block(p["k1"], p["k2"], p["kt1"], p["kt2"])
    damp = block(p["c1"], p["c2"], p["ct1"], p["ct2"])
    road_k = np.array([[0, 0], [0, 0], [p["kt1"], 0], [0, p["kt2"]]], dtype=float)
    road_c = np.array([[0, 0], [0, 0], [p["ct1"], 0], [0, p["ct2"]]], dtype=float)
    return mass, damp, stiff, road_k, road_c


def test_defaults_are_table_1_exactly():
    car = vehicle.HalfCar()
    assert car.to_dict() == pytest.approx(TABLE_1, rel=0, abs=0)


@pytest.mark.parametrize(
    ("name", "value"),
    [("m", 0), ("Iy", -1), ("k2", float("nan")), ("a1", float("inf")), ("c1", -5), ("kt1", "x")],
)
def test_invalid_parameter_is_a_profile_error_naming_it(name, value):
    with pytest.raises(rp.ProfileError, match=name):
        vehicle.HalfCar(**{name: value})


def test_zero_damping_is_allowed():
    car = vehicle.HalfCar(c1=0, c2=0, ct1=0, ct2=0)
    assert np.all(car.damping_matrix() == 0)


def test_replace_changes_one_parameter_and_keeps_the_original():
    car = vehicle.HalfCar()
    softer = car.replace(k1=40000)
    assert softer.k1 == 40000 and car.k1 == 50000
    assert {k: v for k, v in softer.to_dict().items() if k != "k1"} == {
        k: v for k, v in car.to_dict().items() if k != "k1"
    }
    with pytest.raises(rp.ProfileError, match="k9"):
        car.replace(k9=1)


def test_from_mapping_reads_known_keys_and_rejects_unknown_ones():
    car = vehicle.HalfCar.from_mapping({"m": 2000, "a1": 1.2})
    assert (car.m, car.a1, car.a2) == (2000.0, 1.2, 1.26)
    with pytest.raises(rp.ProfileError, match=r"car.toml.*'mass'"):
        vehicle.HalfCar.from_mapping({"mass": 2000}, source="car.toml")
    with pytest.raises(rp.ProfileError, match=r"car.toml.*m1"):
        vehicle.HalfCar.from_mapping({"m1": -3}, source="car.toml")


def test_matrices_equal_newtons_laws_and_are_symmetric():
    car = vehicle.HalfCar(ct1=300.0, a2=1.5)
    mass, damp, stiff, road_k, road_c = newton_matrices(car.to_dict())
    np.testing.assert_allclose(car.mass_matrix(), mass, rtol=1e-15)
    np.testing.assert_allclose(car.damping_matrix(), damp, rtol=1e-15)
    np.testing.assert_allclose(car.stiffness_matrix(), stiff, rtol=1e-15)
    np.testing.assert_allclose(car.road_stiffness_matrix(), road_k, rtol=1e-15)
    np.testing.assert_allclose(car.road_damping_matrix(), road_c, rtol=1e-15)
    for matrix in (car.mass_matrix(), car.damping_matrix(), car.stiffness_matrix()):
        np.testing.assert_array_equal(matrix, matrix.T)


def test_a_uniform_road_rise_lifts_the_whole_car_without_force():
    # static limit: q = (h, 0, h, h) balances K_r (h, h) exactly, and a rigid lift
    # at constant speed loads no damper
    car = vehicle.HalfCar()
    h = 0.07
    lift = np.array([h, 0.0, h, h])
    np.testing.assert_allclose(
        car.stiffness_matrix() @ lift, car.road_stiffness_matrix() @ [h, h], atol=1e-9
    )
    np.testing.assert_allclose(
        car.damping_matrix() @ lift, car.road_damping_matrix() @ [h, h], atol=1e-12
    )


def test_static_wheel_loads_balance_weight_and_moment():
    car = vehicle.HalfCar()
    front, rear = car.static_wheel_loads()
    g = 9.81
    assert front + rear == pytest.approx((car.m + car.m1 + car.m2) * g, rel=1e-12)
    # moments of the body weight about the front axle: rear body share * wheelbase = m g a1
    assert (rear - car.m2 * g) * (car.a1 + car.a2) == pytest.approx(car.m * g * car.a1)


def test_undamped_frequencies_of_table_1():
    mass, _, stiff, _, _ = newton_matrices(TABLE_1)
    independent = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(mass, stiff)).real))
    modes = vehicle.HalfCar().modes()
    np.testing.assert_allclose(modes["undamped_hz"], independent / (2 * np.pi), rtol=1e-10)
    np.testing.assert_allclose(modes["undamped_hz"], [0.91, 1.17, 7.97, 8.36], atol=0.006)
    assert list(modes["dominant"]) == ["bounce", "pitch", "rear wheel hop", "front wheel hop"]


def test_wheel_hop_is_near_the_wheel_on_its_two_springs():
    modes = vehicle.HalfCar().modes().set_index("dominant")
    p = TABLE_1
    front = np.sqrt((p["k1"] + p["kt1"]) / p["m1"]) / (2 * np.pi)
    rear = np.sqrt((p["k2"] + p["kt2"]) / p["m2"]) / (2 * np.pi)
    assert modes.loc["front wheel hop", "undamped_hz"] == pytest.approx(front, rel=0.01)
    assert modes.loc["rear wheel hop", "undamped_hz"] == pytest.approx(rear, rel=0.01)


def test_damped_eigenvalues_solve_the_quadratic_eigenproblem():
    # det(lambda^2 M + lambda C + K) = 0 by a generalised linearisation (no M^-1)
    car = vehicle.HalfCar()
    mass, damp, stiff, _, _ = newton_matrices(TABLE_1)
    zero, eye = np.zeros((4, 4)), np.eye(4)
    lam = scipy.linalg.eigvals(
        np.block([[zero, eye], [-stiff, -damp]]), np.block([[eye, zero], [zero, mass]])
    )
    upper = np.sort_complex(lam[lam.imag > 0])
    modes = car.modes()
    np.testing.assert_allclose(
        np.sort(modes["frequency_hz"]), np.sort(np.abs(upper)) / (2 * np.pi), rtol=1e-9
    )
    np.testing.assert_allclose(
        np.sort(modes["damped_hz"]), np.sort(upper.imag) / (2 * np.pi), rtol=1e-9
    )
    np.testing.assert_allclose(
        modes["damped_hz"],
        modes["frequency_hz"] * np.sqrt(1 - modes["damping_ratio"] ** 2),
        rtol=1e-9,
    )


def test_undamped_car_has_zero_damping_ratio_and_equal_frequencies():
    modes = vehicle.HalfCar(c1=0, c2=0, ct1=0, ct2=0).modes()
    np.testing.assert_allclose(modes["frequency_hz"], modes["undamped_hz"], rtol=1e-9)
    np.testing.assert_allclose(modes["damping_ratio"], 0, atol=1e-9)


def test_mode_shapes_solve_the_undamped_eigenproblem():
    car = vehicle.HalfCar()
    mass, _, stiff, _, _ = newton_matrices(TABLE_1)
    for _, row in car.modes().iterrows():
        shape = row[["shape_z_s", "shape_theta", "shape_z_u1", "shape_z_u2"]].to_numpy(float)
        omega2 = (2 * np.pi * row["undamped_hz"]) ** 2
        np.testing.assert_allclose(stiff @ shape, omega2 * mass @ shape, atol=1e-6 * omega2)


def test_overdamped_mode_is_reported_with_damping_ratio_above_one():
    modes = vehicle.HalfCar(c1=200000).modes()
    assert len(modes) == 4 and set(modes["dominant"]) == {
        "bounce",
        "pitch",
        "front wheel hop",
        "rear wheel hop",
    }
    assert (modes["damping_ratio"] > 1).any()


def test_frf_follows_the_road_at_zero_frequency():
    frf = vehicle.HalfCar().frf([0.0, 1e-7], 60)
    for name in ("body_disp_m", "front_wheel_m", "rear_wheel_m", "front_road_m", "rear_road_m"):
        np.testing.assert_allclose(np.abs(frf[name]), 1.0, atol=1e-6)
    for name in (
        "pitch_rad",
        "front_susp_defl_m",
        "rear_susp_defl_m",
        "body_vel_mps",
        "body_acc_mps2",
        "pitch_acc_radps2",
    ):
        np.testing.assert_allclose(np.abs(frf[name]), 0.0, atol=1e-5)
    for name in ("front_tyre_force_n", "rear_tyre_force_n"):
        np.testing.assert_allclose(np.abs(frf[name]), 0.0, atol=1e-5 * 5e5)


@pytest.mark.parametrize("speed_kmh", [20, 120])
def test_frf_equals_the_direct_solution_of_the_second_order_equations(speed_kmh):
    car = vehicle.HalfCar(ct1=900.0)
    mass, damp, stiff, road_k, road_c = newton_matrices(car.to_dict())
    freq = np.array([0.0, 0.3, 0.91, 1.5, 4.0, 8.0, 20.0, 80.0])
    frf = car.frf(freq, speed_kmh)
    assert frf.index.name == "freq_hz" and list(frf.columns) == list(OUTPUTS)
    v = speed_kmh / 3.6
    expected = {name: [] for name in OUTPUTS}
    for f in freq:
        w = 2 * np.pi * f
        road = np.array([1.0, np.exp(-1j * w * (car.a1 + car.a2) / v)])
        q = np.linalg.solve(
            -(w**2) * mass + 1j * w * damp + stiff, (road_k + 1j * w * road_c) @ road
        )
        zs, th, zu1, zu2 = q
        values = {
            "body_disp_m": zs,
            "body_vel_mps": 1j * w * zs,
            "body_acc_mps2": -(w**2) * zs,
            "pitch_rad": th,
            "pitch_acc_radps2": -(w**2) * th,
            "front_wheel_m": zu1,
            "rear_wheel_m": zu2,
            "front_susp_defl_m": zs - car.a1 * th - zu1,
            "rear_susp_defl_m": zs + car.a2 * th - zu2,
            "front_tyre_force_n": (car.kt1 + 1j * w * car.ct1) * (road[0] - zu1),
            "rear_tyre_force_n": (car.kt2 + 1j * w * car.ct2) * (road[1] - zu2),
            "front_road_m": road[0],
            "rear_road_m": road[1],
        }
        for name, value in values.items():
            expected[name].append(value)
    for name, values in expected.items():
        values = np.array(values)
        scale = np.abs(values).max()
        np.testing.assert_allclose(frf[name], values, rtol=1e-9, atol=1e-10 * scale, err_msg=name)


def test_state_space_eigenvalues_are_the_modes():
    car = vehicle.HalfCar()
    a, b, c, d = car.state_space()
    assert a.shape == (8, 8) and b.shape == (8, 4) and c.shape == (13, 8) and d.shape == (13, 4)
    # the change of state variable removes the road velocity from the state equation
    assert np.all(b[:, 2:] == 0)
    lam = np.linalg.eigvals(a)
    np.testing.assert_allclose(
        np.sort(np.abs(lam[lam.imag > 0])) / (2 * np.pi),
        np.sort(car.modes()["frequency_hz"]),
        rtol=1e-10,
    )


def test_frf_rejects_negative_frequency_and_bad_speed():
    car = vehicle.HalfCar()
    with pytest.raises(rp.ProfileError, match="freq_hz"):
        car.frf([-1.0], 50)
    with pytest.raises(rp.ProfileError, match="speed_kmh"):
        car.frf([1.0], 0)
