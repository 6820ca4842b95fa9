"""IRI (ASTM E1926): the standard's coefficients, analytic roads, solve_ivp, real data."""

import importlib

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import roadprofile as rp

IRI = importlib.import_module("roadprofile.smoothness.iri")
QUARTERCAR = importlib.import_module("roadprofile.smoothness.quartercar")
iri, hri, mri = rp.iri, rp.hri, rp.mri

K1, K2, C, MU = 653.0, 63.3, 6.0, 0.15  # the Golden Car, written out again on purpose
V = 80.0 / 3.6




def brownian_road(length=300.0, dx=0.25, seed=0, sigma=2e-3) -> rp.Profile:
    """A random road whose elevation is a random walk (displacement PSD ~ n^-2, ISO 8608 w=2)."""
    rng = np.random.default_rng(seed)
    steps = rng.normal(0.0, sigma * np.sqrt(dx), int(round(length / dx)) + 1)
    return rp.Profile(np.cumsum(steps), dx, name=f"brownian_{seed}")


def base_samples(dx):
    """ASTM E1926 / WTP-46: a 250 mm moving average below 0.25 m, NINT(0.25/dx) samples."""
    return max(1, int(np.floor(0.25 / dx + 0.5 + 1e-9)))


def plain_loop(profile: rp.Profile, speed_kmh=80.0) -> np.ndarray:
    """Sayers' algorithm as printed: one 4x4 step per slope sample, output Z1 - Z3."""
    st_, pr = QUARTERCAR.state_transition(profile.dx, speed_kmh=speed_kmh)
    z, dx, k = profile.elevation, profile.dx, base_samples(profile.dx)
    i11 = int(round(11.0 / dx))
    s0 = (z[i11] - z[0]) / (i11 * dx)
    state = np.array([s0, 0.0, s0, 0.0])
    out = np.empty(profile.n - k)
    for i in range(profile.n - k):
        state = st_ @ state + pr * (z[i + k] - z[i]) / (k * dx)
        out[i] = state[0] - state[2]
    return out


def suspension_gain(wavelength, speed_kmh=80.0):
    """|z_s - z_u| / |y| of the Golden Car in steady state on a sine of this wavelength.

    From the two equations of motion per unit sprung mass, solved at s = j omega, not from
    the state-space matrices that the module uses.
    """
    s = 2j * np.pi * (speed_kmh / 3.6) / wavelength
    coupling = C * s + K2
    system = np.array([[s**2 + coupling, -coupling], [-coupling, MU * s**2 + coupling + K1]])
    zs, zu = np.linalg.solve(system, np.array([0.0, K1]))
    return abs(zs - zu)


def sinc(u):
    return np.sinc(u / np.pi)


# -- the standard's numbers ----------------------------------------------------------------
def test_transition_matrix_matches_published_coefficients_for_250_mm():
    published_st = np.array(
        [
            [0.9966071, 0.01091514, -0.002083274, 0.0003190145],
            [-0.5563044, 0.9438768, -0.8324718, 0.05064701],
            [0.02153176, 0.002126763, 0.7508714, 0.008221888],
            [3.335013, 0.3376467, -39.12762, 0.4347564],
        ]
    )
    st_, _ = QUARTERCAR.state_transition(0.25)
    np.testing.assert_allclose(st_, published_st, rtol=1e-6)


def test_input_vector_matches_published_coefficients_for_250_mm():
    _, pr = QUARTERCAR.state_transition(0.25)
    np.testing.assert_allclose(pr[1:], [1.388776, 0.2275968, 35.79262], rtol=1e-6)
    # PR1 = (A^-1 (ST - I) B)_1 loses digits to cancellation in the single precision the
    # published table was computed in (float32 gives 0.0054761 to 0.0054763): 2e-5 here
    np.testing.assert_allclose(pr[0], 0.005476107, rtol=2e-5)


def test_input_vector_is_the_zero_order_hold_formula():
    a = np.array(
        [[0, 1, 0, 0], [-K2, -C, K2, C], [0, 0, 0, 1], [K2 / MU, C / MU, -(K1 + K2) / MU, -C / MU]]
    )
    b = np.array([0, 0, 0, K1 / MU])
    for dx in (0.01, 0.05, 0.25, 1.0):
        st_, pr = QUARTERCAR.state_transition(dx)
        np.testing.assert_allclose(pr, np.linalg.solve(a, (st_ - np.eye(4)) @ b), rtol=1e-9)


# -- roads with a known answer ---------------------------------------------------------------
@pytest.mark.parametrize("dx", [0.25, 0.05, 0.3])
@pytest.mark.parametrize(
    ("offset", "grade"), [(0.0, 0.0), (583.0, 0.0), (583.0, 0.03), (-2.0, -0.05)]
)
def test_flat_road_and_constant_grade_have_zero_iri(dx, offset, grade):
    x = np.arange(0.0, 200.0 + dx / 2, dx)
    assert iri(rp.Profile(offset + grade * x, dx)) == pytest.approx(0.0, abs=1e-8)


@pytest.mark.parametrize("speed_kmh", [80.0, 50.0])
@pytest.mark.parametrize(
    ("wavelength", "dx"), [(1.37, 0.025), (2.31, 0.025), (17.83, 0.025), (9.1, 0.25), (31.3, 0.25)]
)
def test_sine_road_iri_is_the_steady_state_quarter_car_gain(wavelength, dx, speed_kmh):
    # wavelengths are not whole multiples of dx, so the samples sweep every phase
    # steady state: Z1 - Z3 = (dz_s/dt - dz_u/dt) / v of amplitude (2 pi / wavelength) |H| A',
    # whose mean absolute value is 2/pi of it: IRI = 4 A' |H| / wavelength. A' is A seen
    # through the 250 mm slope base and the slope held over each dx (two sinc factors).
    amplitude, length = 0.004, 2500.0
    x = np.arange(0.0, length, dx)
    road = rp.Profile(amplitude * np.sin(2 * np.pi * x / wavelength + 0.3), dx)
    filtered = IRI.iri_filter(road, speed_kmh=speed_kmh)
    keep = filtered.distance >= 300.0  # past the start-up transient
    cycles = np.floor((filtered.distance[keep] - 300.0) / (wavelength / 2)).max()
    keep &= filtered.distance < 300.0 + cycles * wavelength / 2  # whole half periods
    measured = 1000 * np.abs(filtered.elevation[keep]).mean()
    base = base_samples(dx) * dx
    seen = amplitude * sinc(np.pi * base / wavelength) * sinc(np.pi * dx / wavelength)
    expected = 1000 * 4 * seen * suspension_gain(wavelength, speed_kmh) / wavelength
    assert measured == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("dx", [0.125, 0.05, 0.025])
def test_wavelength_of_the_250_mm_base_is_invisible_below_250_mm_spacing(dx):
    x = np.arange(0.0, 100.0 + dx / 2, dx)
    road = rp.Profile(0.003 * np.sin(2 * np.pi * x / 0.25), dx)
    assert iri(road) == pytest.approx(0.0, abs=1e-9)


def test_iri_of_a_smooth_road_does_not_depend_on_its_spacing():
    rng = np.random.default_rng(3)
    wavelengths = np.geomspace(5.0, 60.0, 12)
    phases = rng.uniform(0, 2 * np.pi, wavelengths.size)

    def sampled(dx):
        x = np.arange(0.0, 600.0 + dx / 2, dx)
        z = (1e-4 * wavelengths * np.sin(2 * np.pi * x[:, None] / wavelengths + phases)).sum(1)
        return rp.Profile(z, dx)

    reference = iri(sampled(0.01))
    assert reference > 0.3
    for dx in (0.25, 0.125, 0.05, 0.025):
        assert iri(sampled(dx)) == pytest.approx(reference, rel=0.005)
    for dx in (0.05, 0.025):  # the 0.25 m profile interpolated onto a finer grid
        assert iri(sampled(0.25).resample(dx)) == pytest.approx(reference, rel=0.005)


# -- independent computations -----------------------------------------------------------------
def ode_reference(profile: rp.Profile) -> np.ndarray:
    """The Golden Car on the piecewise-linear 250 mm-averaged road, integrated by solve_ivp.

    In elevations (z_s, dz_s/dt, z_u, dz_u/dt) rather than the slope states, started on the
    road with the body and wheel moving at the 11 m slope; returns (dz_s - dz_u)/dt / v at
    the end of every slope interval.
    """
    dx, k = profile.dx, base_samples(profile.dx)
    y = profile.elevation - profile.elevation[0]
    road = np.convolve(y, np.ones(k) / k, mode="valid")
    knots = np.arange(road.size) * dx / V
    i11 = int(round(11.0 / dx))
    rate = V * (y[i11] - y[0]) / (i11 * dx)

    def rhs(t, state):
        zs, vs, zu, vu = state
        spring = K2 * (zu - zs) + C * (vu - vs)
        return [vs, spring, vu, (K1 * (np.interp(t, knots, road) - zu) - spring) / MU]

    solution = solve_ivp(
        rhs,
        (0.0, knots[-1]),
        [road[0], rate, road[0], rate],
        t_eval=knots[1:],
        method="DOP853",
        rtol=1e-10,
        atol=1e-12,
        max_step=dx / V / 4,  # steps that end on the knots: no step across a kink
    )
    assert solution.success
    return (solution.y[1] - solution.y[3]) / V


def test_quarter_car_agrees_with_solve_ivp_on_the_measured_road(measured_profile):
    road = measured_profile.segment(478.0, 628.0)
    reference = ode_reference(road)
    filtered = IRI.iri_filter(road).elevation
    np.testing.assert_allclose(filtered, reference, atol=1e-9 * np.abs(reference).max())
    assert iri(road) == pytest.approx(1000 * np.abs(reference).mean(), rel=1e-9)


def test_quarter_car_agrees_with_solve_ivp_on_a_finely_sampled_road():
    road = brownian_road(length=60.0, dx=0.05, seed=7)
    reference = ode_reference(road)
    filtered = IRI.iri_filter(road).elevation
    np.testing.assert_allclose(filtered, reference, atol=1e-9 * np.abs(reference).max())


@pytest.mark.parametrize("dx", [0.25, 0.05, 0.01, 0.3, 1.0])
def test_fast_recursion_equals_the_plain_loop(dx):
    road = brownian_road(length=150.0, dx=dx, seed=int(dx * 100))
    loop = plain_loop(road)
    np.testing.assert_allclose(
        IRI.iri_filter(road).elevation, loop, atol=1e-10 * np.abs(loop).max()
    )
    assert iri(road) == pytest.approx(1000 * np.abs(loop).mean(), rel=1e-10)


def test_fast_recursion_equals_the_plain_loop_on_the_measured_road(measured_profile):
    road = measured_profile
    loop = plain_loop(road)
    np.testing.assert_allclose(
        IRI.iri_filter(road).elevation, loop, atol=1e-10 * np.abs(loop).max()
    )


def test_measured_road_iri_is_that_of_a_moderately_smooth_road(measured_profile):
    # Sroubek, Sorel & Zak's repository (michalsorel/iri) publishes no IRI value of this
    # profile, so its number is checked against the ODE above; here only its range: the
    # index of a paved road in service (2-6 m/km), whatever the spacing it is computed at.
    road = measured_profile
    assert 2.0 < iri(road) < 6.0
    assert iri(road.resample(0.05)) == pytest.approx(iri(road), rel=0.05)


# -- segments ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("dx", "segment_length"), [(0.25, 20.0), (0.25, 100.0), (0.05, 33.3), (0.3, 10.0)]
)
def test_segment_iris_weighted_by_their_slopes_average_to_the_overall_iri(dx, segment_length):
    road = brownian_road(length=523.0, dx=dx, seed=11)
    segments = iri(road, segment_length=segment_length)
    k = base_samples(dx)
    # slope interval i (over samples i .. i + k) is centred (i + k / 2) dx from the start
    centres = road.start + (np.arange(road.n - k) + 0.5 * k) * dx
    weights = np.diff(np.searchsorted(centres, [*segments.index.left, np.inf]))
    assert weights.sum() == road.n - k and (weights > 0).all()
    assert (segments * weights).sum() / weights.sum() == pytest.approx(iri(road), rel=1e-12)
    # by length, within the slope or so a segment may hold more or fewer
    lengths = np.asarray(segments.index.length)
    assert lengths.sum() == pytest.approx(road.length, abs=1e-9)
    by_length = (segments * lengths).sum() / lengths.sum()
    assert by_length == pytest.approx(iri(road), rel=k * dx / segment_length)


def test_segments_are_fixed_intervals_with_a_short_last_one():
    road = brownian_road(length=250.0, dx=0.25, seed=5)
    segments = iri(road, segment_length=100.0)
    assert segments.name == "iri_m_per_km"
    assert isinstance(segments.index, pd.IntervalIndex)
    assert segments.index.name == "distance_m"
    assert list(segments.index.left) == [0.0, 100.0, 200.0]
    assert list(segments.index.right) == [100.0, 200.0, 250.0]


def test_segments_carry_the_simulation_through_the_whole_profile():
    road = brownian_road(length=300.0, dx=0.25, seed=9)
    segments = iri(road, segment_length=100.0)
    filtered = np.abs(IRI.iri_filter(road).elevation) * 1000
    # the state after slope interval i sits at (i + 1) dx; interval i is centred at (i + 1/2) dx
    assert segments.iloc[1] == pytest.approx(filtered[400:800].mean(), rel=1e-12)
    restarted = iri(road.segment(100.0, 200.0))
    assert segments.iloc[1] != pytest.approx(restarted, rel=1e-6)


# -- properties -------------------------------------------------------------------------------
@settings(max_examples=20, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    scale=st.floats(-5.0, 5.0).filter(lambda a: abs(a) > 1e-3),
    grade=st.floats(-0.1, 0.1),
    offset=st.floats(-1000.0, 1000.0),
)
def test_iri_is_proportional_to_amplitude_and_blind_to_grade_and_offset(
    seed, scale, grade, offset
):
    road = brownian_road(length=120.0, dx=0.25, seed=seed)
    changed = rp.Profile(scale * road.elevation + grade * road.distance + offset, road.dx)
    assert iri(changed) == pytest.approx(abs(scale) * iri(road), rel=1e-7, abs=1e-9)


def test_iri_filter_is_a_profile_whose_mean_absolute_value_is_the_iri():
    road = brownian_road(length=200.0, dx=0.05, seed=2)
    filtered = IRI.iri_filter(road)
    assert isinstance(filtered, rp.Profile)
    assert filtered.dx == road.dx
    assert filtered.meta["unit"] == "m/m"
    assert len(filtered.history) == len(road.history) + 1
    assert filtered.start == pytest.approx(road.start + 3 * road.dx)  # k = 5: (k + 1)/2 dx
    assert 1000 * np.abs(filtered.elevation).mean() == pytest.approx(iri(road), rel=1e-12)


# -- two wheel paths ---------------------------------------------------------------------------
def test_hri_and_mri_of_two_identical_paths_are_its_iri():
    road = brownian_road(seed=1)
    assert hri(road, road) == pytest.approx(iri(road), rel=1e-12)
    assert mri(road, road) == pytest.approx(iri(road), rel=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_hri_never_exceeds_mri(seed):
    left, right = brownian_road(seed=seed), brownian_road(seed=seed + 100)
    assert hri(left, right) <= mri(left, right)
    assert mri(left, right) == pytest.approx(0.5 * (iri(left) + iri(right)), rel=1e-12)


def test_hri_is_the_iri_of_the_averaged_paths_over_their_overlap():
    left = brownian_road(length=200.0, seed=1)
    right_long = brownian_road(length=220.0, seed=2)
    right = rp.Profile(right_long.elevation, 0.25, start=-20.0)  # overlaps 0-200 m
    expected = rp.Profile(0.5 * (left.elevation + right_long.elevation[80:]), 0.25)
    assert hri(left, right) == pytest.approx(iri(expected), rel=1e-12)
    segments = mri(left, right, segment_length=50.0)
    assert segments.name == "mri_m_per_km"
    assert list(segments.index.left) == [0.0, 50.0, 100.0, 150.0]
    assert hri(left, right, segment_length=50.0).name == "hri_m_per_km"


@pytest.mark.parametrize("cut", [0.0, 20.0])
def test_mri_per_segment_is_the_mean_of_the_two_paths_iris_over_their_overlap(cut):
    # the per-segment mean is taken of the values (one grid: the same segments), and must
    # equal what pandas' aligned arithmetic gives, bit for bit, with the same segments
    left = brownian_road(length=330.0, seed=3)
    right_long = brownian_road(length=330.0 + cut, seed=4)
    right = rp.Profile(right_long.elevation, 0.25, start=-cut)
    found = mri(left, right, segment_length=50.0)
    shared = rp.Profile(right_long.elevation[int(cut / 0.25) :], 0.25)
    reference = 0.5 * (iri(left, segment_length=50.0) + iri(shared, segment_length=50.0))
    assert found.index.equals(reference.index) and found.name == "mri_m_per_km"
    assert np.array_equal(found.to_numpy(), reference.to_numpy())
    summary = IRI.mri_summary(left, right, segment_length=50.0)
    assert np.array_equal(summary.segments.to_numpy(), reference.to_numpy())
    assert summary.segments.index.equals(reference.index)


def test_two_paths_on_different_grids_are_refused():
    left = brownian_road(seed=1)
    with pytest.raises(rp.ProfileError, match="spacing"):
        hri(left, brownian_road(dx=0.05, seed=2))
    shifted = rp.Profile(left.elevation, 0.25, start=0.1)
    with pytest.raises(rp.ProfileError, match="grids"):
        mri(left, shifted)
    far = rp.Profile(left.elevation, 0.25, start=1000.0)
    with pytest.raises(rp.ProfileError, match="overlap"):
        hri(left, far)


# -- bad input ---------------------------------------------------------------------------------
def test_profile_shorter_than_the_11_m_initialisation_is_refused():
    x = np.arange(0.0, 10.9, 0.25)
    with pytest.raises(rp.ProfileError, match="11 m"):
        iri(rp.Profile(np.sin(x), 0.25, name="short"))
    iri(rp.Profile(np.sin(np.arange(45) * 0.25), 0.25))  # exactly 11 m is enough


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speed_kmh": 0.0}, "speed_kmh"),
        ({"speed_kmh": "fast"}, "speed_kmh"),
        ({"segment_length": 0.1}, "segment_length"),
        ({"segment_length": float("nan")}, "segment_length"),
    ],
)
def test_bad_parameters_are_refused_by_name(kwargs, match):
    with pytest.raises(rp.ProfileError, match=match):
        iri(brownian_road(), **kwargs)


def test_arrays_must_be_wrapped_in_a_profile():
    with pytest.raises(rp.ProfileError, match="Profile"):
        iri(np.zeros(100))


def test_package_exports_the_functions_of_the_iri_module():
    assert rp.iri is IRI.iri and rp.hri is IRI.hri and rp.mri is IRI.mri
