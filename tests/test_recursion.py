"""`roadprofile.recursion.first_order` against the plain recursion in long double, and the
quarter car run on it against the 4x4 state loop of ASTM E1926 (ST, PR) and against
`scipy.signal.lfilter` (which it replaced in `quartercar.simulate`, issue 19)."""

import numpy as np
import pytest
from scipy.signal import lfilter

from roadprofile import recursion
from roadprofile.recursion import first_order
from roadprofile.smoothness import quartercar

GOLDEN = quartercar._GOLDEN
RN = (5120.0, 390.0, 17.0, 0.036)  # the Ride Number's quarter car (ASTM E1489)


def plain(poles, forcing):
    """``q[i] = p q[i-1] + f[i]`` sample by sample, in long double."""
    forcing = np.atleast_2d(forcing)
    if forcing.shape[0] == 1:
        forcing = np.repeat(forcing, len(poles), axis=0)
    out = np.empty(forcing.shape, dtype=complex)
    for j, pole in enumerate(poles):
        p = np.clongdouble(pole)
        q = np.clongdouble(0)
        for i, f in enumerate(forcing[j].astype(np.clongdouble)):
            q = p * q + f
            out[j, i] = complex(q)
    return out


@pytest.mark.parametrize(
    "poles",
    [
        [0.999 * np.exp(0.01j)],  # lightly damped: one block
        [0.9 * np.exp(0.3j), 0.5],  # many blocks (|p|^-L limits L), a real mode
        [0.003 * np.exp(1j), 0.97],  # a fast mode: the convolution
        [0.0, 0.2],  # p = 0: q = f
    ],
)
def test_first_order_equals_the_plain_recursion(poles):
    rng = np.random.default_rng(0)
    forcing = rng.standard_normal(5000)
    found = first_order(np.array(poles), forcing)
    expected = plain(poles, forcing)
    scale = np.abs(expected).max(axis=1, keepdims=True)
    assert found.shape == (len(poles), 5000)
    assert np.abs(found - expected).max() / scale.min() < 1e-13


def test_first_order_takes_a_forcing_per_mode_and_leaves_it_as_it_is():
    rng = np.random.default_rng(1)
    poles = np.array([0.95 * np.exp(0.2j), 0.6])
    forcing = rng.standard_normal((2, 3000)) + 1j * rng.standard_normal((2, 3000))
    before = forcing.copy()
    found = first_order(poles, forcing)
    assert np.array_equal(forcing, before)
    expected = plain(poles, forcing)
    assert np.abs(found - expected).max() / np.abs(expected).max() < 1e-13
    with pytest.raises(ValueError, match="forcing"):
        first_order(poles, forcing[:1])


def test_the_blocks_carry_exactly_across_their_boundaries(monkeypatch):
    # a short block limit: hundreds of blocks, the same numbers to rounding
    monkeypatch.setattr(recursion, "MAX_GROWTH", 5.0)
    recursion._powers.cache_clear()
    try:
        pole = 0.97 * np.exp(0.05j)  # blocks of 164 samples
        forcing = np.random.default_rng(2).standard_normal(20000)
        found = first_order(np.array([pole]), forcing)
        expected = plain([pole], forcing)
        assert np.abs(found - expected).max() / np.abs(expected).max() < 1e-13
    finally:
        recursion._powers.cache_clear()


def state_loop(slope, dt, car):
    """Z1 - Z3 of the quarter car by the 4x4 recursion of ASTM E1926 (ST, PR), long double."""
    st, pr = quartercar.exact_discretisation(dt, car)
    st, pr = st.astype(np.longdouble), pr.astype(np.longdouble)
    output = quartercar.OUTPUT.astype(np.longdouble)
    x = np.zeros(4, dtype=np.longdouble)
    out = np.empty(slope.size)
    for i, s in enumerate(slope.astype(np.longdouble)):
        x = st @ x + pr * s
        out[i] = float(output @ x)
    return out


@pytest.mark.parametrize("dx", [0.025, 0.25, 1.0])
@pytest.mark.parametrize("car", [GOLDEN, RN], ids=["golden", "ride-number"])
def test_the_quarter_car_modes_equal_the_state_loop_at_least_as_well_as_lfilter(dx, car):
    slope = np.cumsum(np.random.default_rng(4).standard_normal(12000)) * 1e-3
    dt = dx / (80 / 3.6)
    lam, gain, weight = quartercar.modes(dt, car)
    found = ((weight * gain) @ first_order(lam, slope)).real
    old = sum(lfilter(num, den, slope) for num, den in quartercar.sections(dt, car))
    exact = state_loop(slope, dt, car)
    scale = np.abs(exact).max()
    error, lfilter_error = np.abs(found - exact).max() / scale, np.abs(old - exact).max() / scale
    assert error < 5e-13
    assert error < 2 * lfilter_error + 5e-14


def test_the_powers_of_a_pole_are_exact_to_a_few_ulp():
    # p^i = exp(i r) with r = ln p in float64: exact to a few ulp for that r, where exp of
    # the rounded product i r would err by |i r| eps (3e-14 here)
    pole = np.exp(complex(-0.2296, 2.5))
    power, inverse = recursion._powers(complex(pole), 1300)
    i = np.arange(1300)
    rate = np.clongdouble(np.log(complex(pole)))
    expected = np.exp(i.astype(np.longdouble) * rate)
    assert np.abs(power / expected.astype(complex) - 1).max() < 8e-16
    assert np.abs(power * inverse - 1).max() < 8e-16


def test_an_unstable_pole_is_refused():
    with pytest.raises(ValueError, match="poles"):
        first_order(np.array([1.01]), np.ones(10))


def test_a_long_signal_of_a_slow_mode_runs_in_blocks_of_at_most_max_block(monkeypatch):
    # the tables cached per pole stay MAX_BLOCK long whatever the signal's length
    lengths = []
    original = recursion._powers

    def spy(pole, length):
        lengths.append(length)
        return original(pole, length)

    monkeypatch.setattr(recursion, "_powers", spy)
    pole = 0.99995 * np.exp(0.001j)  # |p|^-L stays small: only MAX_BLOCK cuts the blocks
    n = 3 * recursion.MAX_BLOCK + 17
    forcing = np.random.default_rng(5).standard_normal(n)
    found = first_order(np.array([pole]), forcing)
    assert lengths == [recursion.MAX_BLOCK]
    expected = plain([pole], forcing)
    assert np.abs(found - expected).max() / np.abs(expected).max() < 1e-13
