"""Exact time response of the half-car driven over a road profile at constant speed.

`simulate` integrates `HalfCar.state_space` exactly for the piecewise-linear road (modal
closed form, all modal recursions as one rescaled cumulative sum, no loop over time steps).
"""

from __future__ import annotations

import functools
import math
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from roadprofile import checks
from roadprofile.checks import positive
from roadprofile.profile import Profile, ProfileError
from vehicle.halfcar import OUTPUTS, HalfCar, StateSpaceModel, speed_mps
from vehicle.tyre import POINT, Tyre, as_tyre

__all__ = ["simulate", "MAX_DT"]

# the frame's columns: OUTPUTS as an Index, copied (a view) for each frame
_COLUMNS = pd.Index(OUTPUTS)
#: The coarsest default output step [s]: 400 Hz, for wheel hop and ISO 2631-1 weighting.
MAX_DT = 2.5e-3
# a knot closer than this (in samples or output steps) to a grid point is on it
_TOL = 1e-9
# above this condition number of the eigenvector matrix the modal form is not trusted
_MAX_CONDITION = 1e10
# multiply-adds per matrix product call, at most: OpenBLAS gives a product
# M N K / (65536 * 4) threads (rounded down), so one thread below twice that, and these
# small memory-bound products only slow down on two (measured: from 524 288 on); the
# larger the blocks, the fewer calls (their overhead is a tenth of the time at 2 400)
_GEMM_WORK = 2 * 65536 * 4 - 1
# the largest log-rescaling |Re lambda| * step * block of a mode in the cumulative sum
_MAX_GROWTH = 300.0
# the shortest block that `_plan` takes to keep a mode under _MAX_GROWTH
_MIN_BLOCK = 1024


class _Modes(NamedTuple):
    """The eigenvalues of A kept (one of each conjugate pair), with their vectors."""

    lam: np.ndarray  # eigenvalues [1/s]
    vectors: np.ndarray  # 8 x modes, columns of V
    rows: np.ndarray  # modes x 8, the matching rows of V^-1
    weight: np.ndarray  # 2 for a conjugate pair (x = 2 Re(v eta)), 1 for a real mode


class _Road(NamedTuple):
    """One wheel's road on the output grid ``t_j = j * step`` (its rows are written into
    the caller's buffers: height r and slope dr/dt after t_j)."""

    initial_height: float  # r(0) [m]
    initial_slope: float  # dr/dt just after t = 0 [m/s]
    lag: float | None  # t_j - tau shared by every knot, or None if they differ [s]
    knot_step: np.ndarray | None  # per knot: the output j with t_(j-1) < tau <= t_j
    knot_lag: np.ndarray | None  # per knot: t_j - tau [s]
    knot_jump: np.ndarray | None  # per knot: the slope change [m/s]
    # outputs exactly on a knot, whose road velocity is the mean of both slopes:
    on_grid: bool = False  # every knot is on an output (its jumps row gives them)
    half_steps: np.ndarray = np.empty(0, dtype=np.int64)  # other such outputs
    half_jumps: np.ndarray = np.empty(0)  # and their slope changes [m/s]


def _modes(a: np.ndarray) -> _Modes:
    from scipy import linalg  # here: the module loads without scipy (the report's figures)

    eigenvalues, vectors = linalg.eig(a)
    condition = np.linalg.cond(vectors)
    if not condition < _MAX_CONDITION:
        raise ProfileError(
            "car: the state matrix has (nearly) repeated eigenvalues, e.g. an exactly "
            f"critically damped mode (eigenvector condition number {condition:.3g}); "
            "change a damping coefficient slightly",
            parameter="car",
        )
    keep = eigenvalues.imag >= 0
    return _Modes(
        lam=eigenvalues[keep],
        vectors=vectors[:, keep],
        rows=np.linalg.inv(vectors)[keep],
        weight=np.where(eigenvalues.imag > 0, 2.0, 1.0)[keep],
    )


def _output_step(natural: float, dt: Any) -> float:
    if dt is None:
        # the profile's own spacing in time, subdivided by an integer down to MAX_DT
        return natural / max(math.ceil(natural / MAX_DT - _TOL), 1)  # 1 for a tiny natural
    return positive(dt, "dt", "time step in s")


def _substeps(samples_per_step: float) -> int | None:
    """m if an output step is exactly 1/m of a profile sample, else None."""
    m = round(1.0 / samples_per_step)
    return m if m >= 1 and abs(m * samples_per_step - 1.0) < _TOL else None


def simulate(
    car: HalfCar,
    profile: Profile,
    speed_kmh: float,
    *,
    dt: float | None = None,
    tyre: str | Tyre = POINT,
):
    """Time response of the half-car driven over a profile at constant speed.

    Parameters
    ----------
    car : HalfCar
        The vehicle.
    profile : roadprofile.Profile
        The road [m]; between samples it is the straight line between them. The front
        wheel runs from ``profile.start + a1 + a2`` to ``profile.end``, the rear wheel on
        the same road ``(a1 + a2)/v`` later.
    speed_kmh : float
        Constant speed [km/h], > 0.
    dt : float, optional
        Output time step [s]. Default: the profile spacing in time ``dx/v``, divided by
        the smallest integer that makes it at most `MAX_DT` (2.5 ms).
    tyre : str or vehicle.Tyre, default "point"
        What the wheels feel: ``"point"`` the profile itself (point contact), or the
        effective road of a rolling tyre, `vehicle.envelope` of the profile, by model name
        (``"moving-average"``, ``"disc"``, ``"tandem-cam"``, default radius) or as a
        `vehicle.Tyre` with its radius. It is applied once to the whole profile, and the
        rear wheel drives on the same effective road.

    Returns
    -------
    pandas.DataFrame
        Indexed by ``time_s`` (0 when the front axle is at ``profile.start + a1 + a2``),
        columns `vehicle.halfcar.OUTPUTS`: ``body_disp_m``, ``body_vel_mps``,
        ``body_acc_mps2``, ``pitch_rad``, ``pitch_acc_radps2``, ``front_wheel_m``,
        ``rear_wheel_m``, ``front_susp_defl_m``, ``rear_susp_defl_m`` (body point minus
        wheel), ``front_tyre_force_n``, ``rear_tyre_force_n`` (dynamic load, positive in
        compression, with tyre damping), ``front_road_m``, ``rear_road_m``.
        ``attrs`` holds ``speed_kmh``, ``dt_s``, ``profile`` and, for a tyre other than
        point contact, ``tyre`` (its model).
        With a tyre other than point contact, ``front_road_m`` and ``rear_road_m`` are
        the effective road.

    Raises
    ------
    ProfileError
        If the profile is not longer than the wheelbase (less than two output samples),
        the speed or `dt` is not a positive number, or the car's modes are degenerate.

    Notes
    -----
    At ``t = 0`` the car is at rest in static equilibrium on the two local road heights
    (``K q = K_r r``, ``q' = 0``). The response is exact for the piecewise-linear road
    at any output step, up to rounding: in the eigenbasis of A each mode obeys
    ``eta' = lambda eta + beta r(t)``, so ``H = lambda eta + beta r`` obeys ``H' =
    lambda H + beta r'(t)`` with ``r'`` constant between knots. Over one output step,
    with the slope ``s(j)`` just after ``t_j`` and a slope change ``jump`` at
    ``t_j - lag``::

        H(j) = p H(j-1) + F(j),   p = exp(lambda dt)
        F(j) = beta (s(j) dt phi1(lambda dt) - jump exp(lambda lag) h phi1(lambda h))

    with ``h = dt - lag`` and ``phi1(z) = (exp(z) - 1) / z`` (its series near 0), every
    knot of either wheel (the rear wheel's delay is generally not a whole number of
    steps) at its exact time. This is the first-order-hold matrix-exponential solution
    written per mode, so knots need not lie on the output grid. The outputs are
    ``y = Re(C V H / lambda) + (D - Re(C V beta / lambda)) r + D r'``: the heights enter
    through the static gains (nonzero only for the positions, up to rounding), the
    slopes only through D (the tyre dampers). The recursion of all modes runs as one
    cumulative sum per block of steps, ``H(j0 + i) = p^i (p H(j0 - 1) + sum[k <= i]
    p^-k F(j0 + k))`` with ``p^i`` evaluated as an exponential (a fast overdamped mode,
    for which ``p^-i`` would overflow, uses `scipy.signal.sosfilt`). The tyre forces
    contain the road velocity, which jumps at a knot: an output sample exactly on a knot
    uses the mean of the two slopes.

    References
    ----------
    The source paper, section 2, equations (5)-(9), with the corrections listed in
    `HalfCar`; the exact discretisation of linear systems with first-order-hold input,
    e.g. G. F. Franklin, J. D. Powell, M. Workman, *Digital Control of Dynamic Systems*,
    3rd ed., section 6.3.
    """
    if not isinstance(car, HalfCar):
        raise ProfileError(
            f"car: expected a vehicle.HalfCar, got {type(car).__name__}",
            parameter="car",
        )
    if not isinstance(profile, Profile):
        raise ProfileError(
            f"profile: expected a roadprofile.Profile, got {type(profile).__name__}",
            parameter="profile",
        )
    tyre = as_tyre(tyre)
    speed = speed_mps(speed_kmh)
    profile = tyre.road(profile)
    wheelbase = car.wheelbase
    step = _output_step(profile.dx / speed, dt)
    plan = _plan(car, step)
    # values per time step, the bound of the sample cap: kept as it was with a 12-row modal
    # basis (an over-estimate now: the outputs, two slope rows, the jumps and the index)
    per_step = 2 * plan.modes.lam.size + 4 + 2 + 2 * len(OUTPUTS) + 1
    count = checks.sample_count(
        np.floor(max(profile.length - wheelbase, 0.0) / (speed * step) + _TOL) + 1,
        "dt" if dt is not None else "profile",
        "time steps",
        given=f"{profile.length:g} m at {float(speed_kmh):g} km/h in steps of {step:.3g} s ",
        values_per_sample=per_step,
    )
    if profile.length < wheelbase or count < 2:
        raise ProfileError(
            f"profile: its length {profile.length:g} m must exceed the wheelbase a1 + a2 = "
            f"{wheelbase:g} m by at least one output step ({speed * step:g} m)",
            parameter="profile",
        )

    # the outputs, then the road slopes after t_j and the slope changes per output (the
    # state convention: front, rear); the road heights are the last two outputs, so the
    # road is the last six rows
    store = np.empty((len(OUTPUTS) + 4, count))
    outputs = store[: len(OUTPUTS)]
    slopes, jumps = store[len(OUTPUTS) : len(OUTPUTS) + 2], store[len(OUTPUTS) + 2 :]
    grid = _Grid(profile.elevation, speed / profile.dx, step, count)
    roads = tuple(
        grid.road(offset / profile.dx, outputs[wheel - 2], slopes[wheel], jumps[wheel])
        for wheel, offset in enumerate((wheelbase, 0.0))
    )
    _outputs(car, step, roads, store)
    times = np.arange(count, dtype=float)  # j * step, as float: the same numbers as
    times *= step  # step * arange(count), without its slow integer-to-float product
    frame = pd.DataFrame(
        outputs.T,
        index=pd.Index(times, name="time_s", copy=False),
        columns=_COLUMNS.copy(),  # its own name; built once (its strings cost 0.1 ms)
        copy=False,
    )
    frame.attrs = {"speed_kmh": float(speed_kmh), "dt_s": step, "profile": profile.name}
    if tyre.model != POINT:  # point contact keeps today's attrs
        frame.attrs["tyre"] = tyre.model
    return frame


class _Grid:
    """The profile seen from an axle at constant speed, on the output grid."""

    def __init__(self, z: np.ndarray, rate: float, step: float, count: int) -> None:
        self.z, self.rate, self.step, self.count = z, rate, step, count
        self.rise = np.empty(z.size)  # z[i+1] - z[i], 0 after the last sample
        np.subtract(z[1:], z[:-1], out=self.rise[:-1])
        self.rise[-1] = 0.0
        self.substeps = _substeps(rate * step)

    @functools.cached_property
    def slopes(self) -> np.ndarray:
        """dr/dt on each segment [m/s] (`rise` times the rate)."""
        return self.rise[:-1] * self.rate

    @functools.cached_property
    def kinks(self) -> np.ndarray:
        """The slope change at each interior sample [m/s]."""
        return np.diff(self.slopes)

    def _slope(self, i: int) -> float:
        """``slopes[i]``, without the whole array."""
        return self.rise[i] * self.rate

    def road(self, first: float, height, slope, jumps: np.ndarray) -> _Road:
        """Fill the rows `height`, `slope` (after each output) and ``jumps`` (slope
        changes per output, zero where there is none) for the axle at fractional
        sample `first` at t = 0."""
        n = self.z.size
        start = min(int(math.floor(first + _TOL)), n - 2)
        if self.substeps is None:
            road = self._knots_anywhere(first, start, height, slope, jumps)
        else:
            road = self._knots_on_a_phase(first, start, height, slope, jumps)
        # outputs on a knot: the road velocity is the mean of both sides
        on_grid = road.lag is not None and road.lag <= _TOL * self.step
        steps, changes = road.half_steps, road.half_jumps
        if road.lag is None:
            on_knot = road.knot_lag <= _TOL * self.step
            steps, changes = road.knot_step[on_knot], road.knot_jump[on_knot]
        if abs(first - round(first)) < _TOL and 1 <= round(first) <= n - 2:
            kink = self._slope(start) - self._slope(start - 1)
            steps, changes = np.append(steps, 0), np.append(changes, kink)
        return road._replace(
            initial_height=float(height[0]),
            initial_slope=self._slope(start),
            on_grid=on_grid,
            half_steps=steps,
            half_jumps=changes,
        )

    def _knots_on_a_phase(self, first, start, height, slope, jumps) -> _Road:
        # an output step is 1/m sample: output r + m k sits at sample first + r/m + k
        m, count, z = self.substeps, self.count, self.z
        for r in range(min(m, count)):
            position = first + r / m
            i = int(math.floor(position + _TOL))
            length = len(range(r, count, m))
            column = height[r::m]
            np.multiply(self.rise[i : i + length], position - i, out=column)
            column += z[i : i + length]
        # knots start + 1, start + 2, ... at outputs j0, j0 + m, ...; the slope after each
        offset = (start + 1 - first) * m
        j0 = min(math.ceil(offset - _TOL), count)
        number = max(0, min(z.size - 2 - start, -(-(count - j0) // m)))
        end = min(j0 + number * m, count)
        slope[:j0] = self._slope(start)
        if m == 1 and j0 >= 1:  # straight into the rows: the same numbers, fewer passes
            np.multiply(self.rise[start + 1 : start + 1 + number], self.rate, out=slope[j0:end])
            np.subtract(slope[j0:end], slope[j0 - 1 : end - 1], out=jumps[j0:end])
        else:
            if m > 1:
                jumps[:] = 0.0
            jumps[j0 : j0 + number * m : m] = self.kinks[start : start + number]
            following = self.slopes[start + 1 : start + 1 + number]
            slope[j0:end] = following if m == 1 else np.repeat(following, m)[: end - j0]
        jumps[:j0] = jumps[j0 + (number - 1) * m + 1 :] = 0.0
        slope[end:] = self._slope(start + number)
        return _Road(0.0, 0.0, (j0 - offset) * self.step, None, None, None)

    def _knots_anywhere(self, first, start, height, slope, jumps) -> _Road:
        n, count, step = self.z.size, self.count, self.step
        position = first + (step * self.rate) * np.arange(count)
        height[:] = np.interp(position, np.arange(n, dtype=float), self.z)
        knots = np.arange(start + 1, n - 1)  # interior samples ahead of the axle
        tau = (knots - first) / self.rate
        index = np.ceil(tau / step - _TOL).astype(np.int64)
        cut = int(np.searchsorted(index, count))
        index, tau = index[:cut], tau[:cut]
        jump = self.kinks[start : start + cut]
        lag = index * step - tau
        jumps[:] = np.bincount(index, jump, minlength=count)
        # the slope just after t_j: the initial one plus every change assigned so far
        np.cumsum(jumps, out=slope)
        slope += self._slope(start)
        shared = lag.size == 0 or np.ptp(lag) <= _TOL * step
        common = (float(lag.mean()) if lag.size else 0.0) if shared else None
        return _Road(0.0, 0.0, common, index, lag, jump)


class _Plan(NamedTuple):
    """What `simulate` needs of one car at one output step: computed once (`_plan`)."""

    model: StateSpaceModel
    modes: _Modes
    beta: np.ndarray  # V^-1 B of the road heights, modes x wheels
    # outputs but the road x (Re H, Im H interleaved per mode, then r front, rear): the
    # columns of a block's operand
    gains: np.ndarray
    slope_terms: tuple  # the nonzero gains of r' in D: (output row, store row, gain)
    slope_gain: np.ndarray  # per mode: the forcing per m/s of slope after t_j, over beta
    block: int  # output steps per block of the recursion and the products (at most)


class _Powers(NamedTuple):
    """The tables of `_Recursion` for one block length."""

    poles: np.ndarray  # p = exp(lambda step)
    direct: np.ndarray  # the modes that run through sosfilt
    power: np.ndarray  # p^i, block x modes
    inverse: np.ndarray  # p^-i


@functools.lru_cache(maxsize=16)
def _plan(car: HalfCar, step: float) -> _Plan:
    """The car's modes, its output gains and the recursion's tables at `step`: a car is
    immutable and simulated again and again (roads, speeds, tracks), and these need the
    eigen-decomposition of its state matrix, the same every time."""
    model = car.state_space()
    modes = _modes(model.A)
    lam = modes.lam
    beta = modes.rows @ model.B[:, :2]
    kappa = (model.C @ modes.vectors) * (modes.weight / lam)
    rows = len(OUTPUTS) - 2  # the road heights are outputs as they are
    modal_gains = np.empty((rows, 2 * lam.size))
    modal_gains[:, 0::2] = kappa.real[:rows]
    modal_gains[:, 1::2] = -kappa.imag[:rows]
    # the static gains of the outputs to the road heights: analytically nonzero only for
    # the positions, elsewhere the rounding of the modal sum, which is kept: it cancels
    # the same rounding in Re(kappa H)
    static = (model.D[:rows, :2] - kappa[:rows] @ beta).real
    gains = np.hstack([modal_gains, static])
    slope_terms = tuple(
        (int(row), rows + 2 + int(column), float(model.D[row, 2 + column]))
        for row, column in zip(*np.nonzero(model.D[:rows, 2:]), strict=True)
    )
    block = max(1, _GEMM_WORK // gains.size)
    # shorter blocks where that keeps a mode in the cumulative sum (`_MAX_GROWTH`), not
    # on the slower sosfilt, down to _MIN_BLOCK (below, the fast modes go to sosfilt)
    rates = np.abs(lam.real) * step
    slow = rates[rates * _MIN_BLOCK <= _MAX_GROWTH]
    if slow.size and slow.max() * block > _MAX_GROWTH:
        block = max(_MIN_BLOCK, int(_MAX_GROWTH / slow.max()))
    plan = _Plan(model, modes, beta, gains, slope_terms, step * _phi1(lam * step), block)
    for table in (*plan.model, *plan.modes, plan.gains, plan.slope_gain):
        table.flags.writeable = False  # shared by every later call
    return plan


def _outputs(car: HalfCar, step: float, roads, store) -> None:
    """Fill the first rows of `store` with the outputs ``y(t_j)``, rows `OUTPUTS`, exact
    for the piecewise-linear road. Its last six rows already hold the road heights
    (front, rear: the last two outputs), the slopes after ``t_j`` and the slope changes
    per output (front, rear).

    In the eigenbasis (see `simulate`) ``y = Re(kappa H) + (D - Re(kappa beta)) r + D r'``
    with ``kappa = C V / lambda``; only ``H`` needs a recursion over the grid
    (`_Recursion`), and D has few nonzero slope gains (the tyre dampers). Block by block
    (at most `_GEMM_WORK` multiply-adds per product, so that it runs on one thread and
    the work arrays stay in cache) one product of the six road rows (time-major) with a
    6 x (2 modes + 2) matrix gives the forcing ``F`` (``Re F, Im F`` interleaved) and,
    through an identity block (exact), the two height rows after it: the operand of the
    output product without a transposing copy. The recursion turns ``F`` into ``H`` in
    place, one product with an 11 x (2 modes + 2) gain matrix gives the outputs of the
    block, and the slope terms are in-place row updates (BLAS ``daxpy``). The car's part
    of all this (modes, gains, the recursion's tables) comes from `_plan`, once per car
    and step.
    """
    from scipy.linalg import blas

    plan = _plan(car, step)
    a, b = plan.model.A, plan.model.B[:, :2]
    lam, beta = plan.modes.lam, plan.beta
    initial = np.array([wheel.initial_height for wheel in roads])
    # static equilibrium of the state equation: A x + B r = 0 (q = K^-1 K_r r, q' = 0)
    state0 = -np.linalg.solve(a, b @ initial)
    start = lam * (plan.modes.rows @ state0) + beta @ initial  # H(0)
    rows = len(OUTPUTS) - 2
    road = store[rows:]  # r front, rear, r' front, rear, jumps front, rear
    out = store[:rows]

    count = store.shape[1]
    modes = lam.size
    mix = np.zeros((6, modes + 1), dtype=complex)  # to F per mode, then r front + i rear
    mix[:2, modes] = [1.0, 1.0j]
    mix[2:4, :modes] = (beta * plan.slope_gain[:, None]).T
    shared = _jump_gain(roads, lam, beta, step)
    if shared is None:  # the knots added one by one
        knots = _knot_forcing(roads, count, lam, beta, step)
    else:  # F = mix.T @ road rows as one real product: Re F, Im F interleaved, time-major
        knots, mix[4:, :modes] = None, shared.T
    mix = np.ascontiguousarray(mix).view(float)
    block = min(plan.block, count)
    recursion = _Recursion(_recursion_powers(car, step, block), block, start)
    operand, gains = recursion.operand, plan.gains
    # an output exactly on a knot sees the mean of both slopes, v = r' - jump / 2: for
    # a wheel with every knot on the grid, minus half the jump row (the other such
    # outputs: `_velocity_terms`)
    terms = plan.slope_terms + tuple(
        (row, column + 2, -0.5 * gain)
        for row, column, gain in plan.slope_terms
        if roads[column - rows - 2].on_grid
    )
    for j0 in range(0, count, block):
        j1 = min(j0 + block, count)
        part = operand[: j1 - j0]
        np.matmul(road[:, j0:j1].T, mix, out=part)
        if knots is not None:
            recursion.work[: j1 - j0, :modes] += knots[j0:j1]
        if j0 == 0:
            recursion.work[0, :modes] = 0.0  # H(0) is the initial state
        recursion.advance(j1 - j0)
        np.matmul(gains, part.T, out=out[:, j0:j1])
        for row, column, gain in terms:  # in place, the block still in cache
            blas.daxpy(store[column, j0:j1], out[row, j0:j1], a=gain)
    _velocity_terms(out, plan.model.D[:rows, 2:], roads)


@functools.lru_cache(maxsize=16)
def _recursion_powers(car: HalfCar, step: float, block: int) -> _Powers:
    """The tables of `_Recursion` for blocks of `block` steps (their values depend on the
    block: `_powers` factors by its square root)."""
    lam = _plan(car, step).modes.lam
    scaled = np.abs(lam.real) * (step * block) <= _MAX_GROWTH
    rate = step * np.where(scaled, lam, 0.0)
    rate = np.append(rate, 0.0)  # the operand's height column: p^i = 1 exactly
    powers = _Powers(
        np.exp(lam * step), np.flatnonzero(~scaled), _powers(rate, block), _powers(-rate, block)
    )
    for table in powers:
        table.flags.writeable = False  # shared by every later call
    return powers


class _Recursion:
    """``H(j) = p H(j-1) + F(j)`` for every mode (``p = exp(lambda step)``), block by block.

    Within a block of L steps from ``j0``, ``H(j0 + i) = p^i (p H(j0 - 1) + sum[k <= i]
    p^-k F(j0 + k))``: one `numpy.cumsum` over the rescaled forcing of all modes at once
    (time-major, steps x modes; the operand's height column next to them is multiplied
    by 1), with ``p^i = exp(lambda step i)`` evaluated, not accumulated. The rescaling
    spans a factor ``exp(|Re lambda| step L)``; a mode for which that exceeds
    ``exp(_MAX_GROWTH)`` (a fast, overdamped one) runs through `scipy.signal.sosfilt`
    instead.
    """

    def __init__(self, powers: _Powers, block: int, start: np.ndarray) -> None:
        self.poles, self.direct = powers.poles, powers.direct
        self.power, self.inverse = powers.power, powers.inverse
        self.modes = start.size
        # a block's operand of the output product: Re H, Im H per mode, then the road
        # heights front, rear: as complex one more column, which the recursion keeps
        self.operand = np.empty((block, 2 * self.modes + 2))
        self.work = self.operand.view(complex)
        self.carry = start.astype(complex)  # p H(j0 - 1); for j0 = 0 the initial state

    def advance(self, width: int) -> None:
        """``H`` over the next `width` steps in place of the forcing, the first ``modes``
        columns of `work` (steps x modes + 1)."""
        work = self.work[:width]
        modes = work[:, : self.modes]  # strided: only the cumulative sum runs on it
        direct = modes[:, self.direct] if self.direct.size else None  # a copy
        # whole rows, contiguous (the heights times 1): cheaper than strided arithmetic
        np.multiply(work, self.inverse[:width], out=work)
        modes[0] += self.carry
        np.cumsum(modes, axis=0, out=modes)
        np.multiply(work, self.power[:width], out=work)
        if direct is not None:
            from scipy import signal

            for column, i in enumerate(self.direct):
                section = np.array([[1.0, 0.0, 0.0, 1.0, -self.poles[i], 0.0]])
                zi = [[self.carry[i], 0.0]]
                modes[:, i] = signal.sosfilt(section, direct[:, column], zi=zi)[0]
        np.multiply(self.poles, modes[width - 1], out=self.carry)


def _powers(rate: np.ndarray, count: int) -> np.ndarray:
    """``exp(rate * i)`` for ``i < count`` (rows) and each rate (columns), as the product
    of two exponentials of about ``sqrt(count)`` values each (a few ulp)."""
    width = math.isqrt(count - 1) + 1
    fine = np.exp(np.outer(np.arange(width), rate))
    coarse = np.exp(np.outer(width * np.arange(-(-count // width)), rate))
    return (coarse[:, None, :] * fine[None, :, :]).reshape(-1, rate.size)[:count]


def _velocity_terms(out: np.ndarray, gain: np.ndarray, roads) -> None:
    """Add ``D_v (v - r')`` at the other outputs on a knot (``half_steps``; a wheel's
    knots all on the grid are in the products): there ``v = r' - jump / 2``, the mean
    of both slopes, where the direct term used the slope after the knot."""
    for wheel, road in enumerate(roads):
        for row in np.flatnonzero(gain[:, wheel]):
            factor = -0.5 * gain[row, wheel]
            if road.half_steps.size:
                np.add.at(out[row], road.half_steps, factor * road.half_jumps)


def _jump_gain(roads, lam: np.ndarray, beta: np.ndarray, step: float) -> np.ndarray | None:
    """If every wheel's knots sit at one phase of the grid, the forcing per m/s of slope
    change at ``t_j - lag`` (modes x wheels, `_knot_weight`)."""
    if any(road.lag is None for road in roads):
        return None
    return beta * _knot_weight(lam, np.array([road.lag for road in roads]), step)


def _knot_weight(lam: np.ndarray, lag: np.ndarray, step: float) -> np.ndarray:
    """``-exp(lambda lag) h phi1(lambda h)``, ``h = step - lag``, modes x lags: minus the
    integral of ``exp(lambda u)`` over ``lag < u < step``, where the slope before the
    knot is the one after t_j less the jump."""
    h = step - lag
    return -np.exp(np.outer(lam, lag)) * h * _phi1(np.outer(lam, h))


def _knot_forcing(roads, count: int, lam, beta, step: float) -> np.ndarray:
    """Sum over the knots in (t_(j-1), t_j] of ``beta * jump * _knot_weight``, outputs x
    modes, knot by knot."""
    forcing = np.zeros((count, lam.size), dtype=complex)
    for wheel, road in enumerate(roads):
        if road.knot_step.size == 0:
            continue
        terms = _knot_weight(lam, road.knot_lag, step).T
        terms *= road.knot_jump[:, None]
        terms *= beta[:, wheel]
        # knots are sorted by output step: sum each run of equal steps
        steps = road.knot_step
        first = np.flatnonzero(np.r_[True, steps[1:] != steps[:-1]])
        forcing[steps[first]] += np.add.reduceat(terms, first, axis=0)
    return forcing


def _phi1(z: np.ndarray) -> np.ndarray:
    """``(exp(z) - 1) / z``, the integral of ``exp(z s)`` over ``0 < s < 1``: by its
    series for ``|z| < 1`` (no cancellation), else as written."""
    z = np.asarray(z, dtype=complex)
    small = np.abs(z) < 1.0
    out = np.empty_like(z)
    total = np.zeros_like(z[small])
    for n in range(24, -1, -1):  # sum z^n / (n + 1)!: 25 terms, past double precision
        total = total * z[small] + 1.0 / math.factorial(n + 1)
    out[small] = total
    out[~small] = np.expm1(z[~small]) / z[~small]
    return out
