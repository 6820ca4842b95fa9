"""The source paper's 4-DOF planar half-car: parameters, matrices and state-space model.

`HalfCar` holds Table 1, builds M, C, K and the road input matrices by Lagrange (with tyre
damping) and, from one state-space model, gives the modes and the frequency response.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Iterator, Mapping
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from roadprofile import checks
from roadprofile.profile import ProfileError

__all__ = ["HalfCar", "StateSpaceModel", "OUTPUTS", "INPUTS", "STATES", "G", "speed_mps"]

#: Gravitational acceleration used for the static wheel loads [m/s^2] (9.81, the value
#: vehicle-dynamics texts round standard gravity 9.80665 to).
G = 9.81

#: Generalised coordinates, in the order of every 4x4 matrix.
COORDINATES = ("z_s", "theta", "z_u1", "z_u2")
#: The mode a coordinate dominates, in the order of COORDINATES.
MODE_NAMES = ("bounce", "pitch", "front wheel hop", "rear wheel hop")
#: Response columns of `simulate`, `HalfCar.frf` and the state-space outputs.
OUTPUTS = (
    "body_disp_m",
    "body_vel_mps",
    "body_acc_mps2",
    "pitch_rad",
    "pitch_acc_radps2",
    "front_wheel_m",
    "rear_wheel_m",
    "front_susp_defl_m",
    "rear_susp_defl_m",
    "front_tyre_force_n",
    "rear_tyre_force_n",
    "front_road_m",
    "rear_road_m",
)
#: Inputs of the state-space model: road heights under the wheels and their time derivatives.
INPUTS = ("front_road_m", "rear_road_m", "front_road_vel_mps", "rear_road_vel_mps")
#: States: the coordinates, then the velocities less the tyre-damping road term (see state_space).
STATES = ("z_s", "theta", "z_u1", "z_u2", "p_s", "p_theta", "p_u1", "p_u2")

_UNITS = {
    "m": "kg",
    "Iy": "kg m^2",
    "m1": "kg",
    "m2": "kg",
    "k1": "N/m",
    "k2": "N/m",
    "c1": "N s/m",
    "c2": "N s/m",
    "kt1": "N/m",
    "kt2": "N/m",
    "ct1": "N s/m",
    "ct2": "N s/m",
    "a1": "m",
    "a2": "m",
}
_MAY_BE_ZERO = ("c1", "c2", "ct1", "ct2")


def speed_mps(speed_kmh: Any) -> float:
    """A validated vehicle speed converted from km/h to m/s.

    Raises
    ------
    ProfileError
        If `speed_kmh` is not a speed from 0.1 to 500 km/h (`roadprofile.checks.speed`).
    """
    return checks.speed(speed_kmh) / 3.6


class StateSpaceModel(NamedTuple):
    """``dx/dt = A x + B u``, ``y = C x + D u`` of the half-car.

    States `STATES`, inputs `INPUTS` (front and rear road height [m] and road vertical
    velocity [m/s]), outputs `OUTPUTS`. See `HalfCar.state_space`.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray


@dataclasses.dataclass(frozen=True)
class HalfCar:
    """The 4-DOF planar half-car of the source paper, parameters by its Table 1 symbols.

    Parameters
    ----------
    m : float
        Half of the body mass [kg].
    Iy : float
        Half of the body pitch moment of inertia about the centre of gravity [kg m^2].
    m1, m2 : float
        Front and rear wheel (unsprung) masses [kg].
    k1, k2 : float
        Front and rear suspension stiffness [N/m].
    c1, c2 : float
        Front and rear suspension damping [N s/m], >= 0.
    kt1, kt2 : float
        Front and rear tyre stiffness [N/m].
    ct1, ct2 : float
        Front and rear tyre damping [N s/m], >= 0.
    a1, a2 : float
        Distance of the centre of gravity from the front and from the rear axle [m].

    Raises
    ------
    ProfileError
        If a parameter is not a finite number, a mass, inertia, stiffness or length is not
        positive, or a damping coefficient is negative. The message names the parameter.

    Notes
    -----
    Coordinates ``q = (z_s, theta, z_u1, z_u2)``: body bounce at the centre of gravity,
    pitch, front and rear wheel, all measured from static equilibrium, z up. The body point
    over the front axle moves ``z_s - a1*theta``, over the rear axle ``z_s + a2*theta``.
    With suspension deflections ``d1 = z_s - a1*theta - z_u1``, ``d2 = z_s + a2*theta - z_u2``
    and road heights ``r1``, ``r2`` under the wheels, Lagrange's equations of

    - kinetic energy ``T = (m dz_s^2 + Iy dtheta^2 + m1 dz_u1^2 + m2 dz_u2^2) / 2``,
    - potential energy ``V = (k1 d1^2 + k2 d2^2 + kt1 (z_u1 - r1)^2 + kt2 (z_u2 - r2)^2) / 2``,
    - dissipation ``D = (c1 dd1^2 + c2 dd2^2 + ct1 (dz_u1 - dr1)^2 + ct2 (dz_u2 - dr2)^2) / 2``

    give ``M q'' + C q' + K q = K_r r + C_r r'`` with symmetric M, C, K.

    Differences from the paper's printed equations (5)-(9):

    - the paper writes the rear terms as ``z_s - z_u2 - a2*theta``; with its own sign
      convention (rear body point ``z_s + a2*theta``) they are ``z_s - z_u2 + a2*theta``;
    - its damping matrix is not symmetric (entry (2,4) ``+a2*c2``, entry (4,2) ``-a2*c2``):
      here C(2,4) = C(4,2) = ``-a2*c2``, and likewise K(2,4) = K(4,2) = ``-a2*k2``;
    - its potential energy (2) writes ``k_t1``, ``k_t2`` for the suspension springs where
      ``k1``, ``k2`` are meant;
    - it drops the tyre damping ``ct1``, ``ct2`` of its own Table 1: here it is included in C
      and the road enters through both the tyre stiffness and the tyre damping;
      equation (8) also lacks the time derivative on its damping term;
    - it writes ``I_z`` in (1), (6) and (9) for the pitch inertia that Table 1 calls ``Iy``.

    References
    ----------
    The source paper, "Analysis of the vibrational dynamics of a two-axle vehicle with real
    road surface roughness amplitude", section 2, equations (1)-(9) and Table 1.
    """

    m: float = 2290.0
    Iy: float = 2771.0
    m1: float = 185.0
    m2: float = 215.0
    k1: float = 50000.0
    k2: float = 38000.0
    c1: float = 10000.0
    c2: float = 11000.0
    kt1: float = 460000.0
    kt2: float = 500000.0
    ct1: float = 460.0
    ct2: float = 500.0
    a1: float = 1.38
    a2: float = 1.26

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            name = field.name
            value = getattr(self, name)
            expected = "a non-negative" if name in _MAY_BE_ZERO else "a positive"
            problem = f"{name}: expected {expected} finite number in {_UNITS[name]}, got {value!r}"
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ProfileError(problem, parameter=name)
            value = float(value)
            if not math.isfinite(value) or value < 0 or (value == 0 and name not in _MAY_BE_ZERO):
                raise ProfileError(problem, parameter=name)
            object.__setattr__(self, name, value)

    # -- construction --------------------------------------------------------------
    @classmethod
    def from_mapping(cls, parameters: Mapping[str, Any], *, source: str = "car") -> HalfCar:
        """A car from a mapping of Table 1 symbols to values (e.g. a parsed JSON/TOML file).

        Parameters
        ----------
        parameters : mapping
            Any subset of the parameter names; the others keep Table 1 defaults.
        source : str, default "car"
            Named in error messages (e.g. the file the mapping was read from).

        Raises
        ------
        ProfileError
            If a key is not a parameter name or a value is invalid.
        """
        if not isinstance(parameters, Mapping):
            raise ProfileError(
                f"{source}: expected a mapping of car parameters, got {type(parameters).__name__}"
            )
        known = [field.name for field in dataclasses.fields(cls)]
        unknown = [str(key) for key in parameters if key not in known]
        if unknown:
            raise ProfileError(
                f"{source}: unknown car parameter(s) {', '.join(map(repr, unknown))}; "
                f"expected some of {', '.join(known)}"
            )
        try:
            return cls(**parameters)
        except ProfileError as exc:
            raise ProfileError(f"{source}: {exc}", mentions=exc.mentions) from None

    def replace(self, **changes: Any) -> HalfCar:
        """A copy with some parameters changed, e.g. ``car.replace(c1=8000)``."""
        unknown = [key for key in changes if key not in _UNITS]
        if unknown:
            raise ProfileError(
                f"replace: unknown car parameter(s) {', '.join(map(repr, unknown))}; "
                f"expected some of {', '.join(_UNITS)}",
                parameter="replace",
            )
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, float]:
        """The parameters as a plain dict (Table 1 symbols to SI values)."""
        return dataclasses.asdict(self)

    # -- geometry and loads --------------------------------------------------------
    @property
    def wheelbase(self) -> float:
        """Distance between the axles, ``a1 + a2`` [m]."""
        return self.a1 + self.a2

    def static_wheel_loads(self) -> tuple[float, float]:
        """Static front and rear wheel loads on the road [N].

        The body weight ``m*G`` splits by the lever rule (front ``a2/(a1+a2)``, rear
        ``a1/(a1+a2)``) and each wheel adds its own weight; ``G = 9.81 m/s^2``.

        Returns
        -------
        tuple of float
            ``(front, rear)`` [N].
        """
        body = self.m * G
        front = body * self.a2 / self.wheelbase + self.m1 * G
        rear = body * self.a1 / self.wheelbase + self.m2 * G
        return front, rear

    # -- matrices ------------------------------------------------------------------
    def _deflection_vectors(self) -> tuple[np.ndarray, np.ndarray]:
        # d1 = e1 . q and d2 = e2 . q: body point over the axle minus the wheel
        e1 = np.array([1.0, -self.a1, -1.0, 0.0])
        e2 = np.array([1.0, self.a2, 0.0, -1.0])
        return e1, e2

    def _assemble(self, suspension: tuple[float, float], tyre: tuple[float, float]) -> np.ndarray:
        # the Hessian of (s1 d1^2 + s2 d2^2 + t1 z_u1^2 + t2 z_u2^2) / 2, for V and for D
        e1, e2 = self._deflection_vectors()
        return (
            suspension[0] * np.outer(e1, e1)
            + suspension[1] * np.outer(e2, e2)
            + np.diag([0.0, 0.0, tyre[0], tyre[1]])
        )

    def mass_matrix(self) -> np.ndarray:
        """Mass matrix M [kg, kg m^2], 4x4, order ``z_s, theta, z_u1, z_u2``."""
        return np.diag([self.m, self.Iy, self.m1, self.m2])

    def stiffness_matrix(self) -> np.ndarray:
        """Stiffness matrix K [N/m, N, N m], 4x4 symmetric, from the potential energy."""
        return self._assemble((self.k1, self.k2), (self.kt1, self.kt2))

    def damping_matrix(self) -> np.ndarray:
        """Damping matrix C [N s/m, ...], 4x4 symmetric, suspension and tyre damping."""
        return self._assemble((self.c1, self.c2), (self.ct1, self.ct2))

    def road_stiffness_matrix(self) -> np.ndarray:
        """K_r [N/m], 4x2: generalised force per metre of road height ``(r1, r2)``."""
        return np.array([[0.0, 0.0], [0.0, 0.0], [self.kt1, 0.0], [0.0, self.kt2]])

    def road_damping_matrix(self) -> np.ndarray:
        """C_r [N s/m], 4x2: generalised force per m/s of road vertical velocity."""
        return np.array([[0.0, 0.0], [0.0, 0.0], [self.ct1, 0.0], [0.0, self.ct2]])

    # -- the one state-space model -------------------------------------------------
    def state_space(self) -> StateSpaceModel:
        """The state-space model behind `modes`, `frf` and `simulate`.

        Returns
        -------
        StateSpaceModel
            ``(A, B, C, D)`` with A 8x8, B 8x4, C 13x8, D 13x4. Inputs
            ``u = (r1, r2, dr1/dt, dr2/dt)`` (`INPUTS`), outputs `OUTPUTS`.

        Notes
        -----
        From ``M q'' + C q' + K q = K_r r + C_r r'`` the change of state variable
        ``x = (q, p)`` with ``p = q' - E r``, ``E = M^-1 C_r``, removes the road velocity
        from the state equation::

            dq/dt = p + E r
            dp/dt = M^-1 (-K q - C p + (K_r - C E) r)

        so the columns of B for ``dr/dt`` are zero and the state stays continuous when
        the road slope jumps (at the knots of a piecewise-linear road). The road
        velocity enters only the outputs through D: the tyre forces
        ``kt_i (r_i - z_ui) + ct_i (dr_i - dz_ui)``. The accelerations are
        ``M^-1 (-K q - C q' + K_r r + C_r r')``; body bounce and pitch have no ``r'`` term.
        """
        mass = self.mass_matrix()
        inverse_mass = np.diag(1.0 / np.diag(mass))
        stiffness, damping = self.stiffness_matrix(), self.damping_matrix()
        road_k, road_c = self.road_stiffness_matrix(), self.road_damping_matrix()
        jump = inverse_mass @ road_c  # E: velocity carried by the tyre damper per metre of road
        zero, eye = np.zeros((4, 4)), np.eye(4)

        a = np.block([[zero, eye], [-inverse_mass @ stiffness, -inverse_mass @ damping]])
        b = np.zeros((8, 4))
        b[:4, :2] = jump
        b[4:, :2] = inverse_mass @ (road_k - damping @ jump)

        # q, q', q'' in terms of (x, u)
        pos_c, pos_d = np.hstack([eye, zero]), np.zeros((4, 4))
        vel_c, vel_d = np.hstack([zero, eye]), np.hstack([jump, np.zeros((4, 2))])
        acc_c = np.hstack([-inverse_mass @ stiffness, -inverse_mass @ damping])
        acc_d = np.hstack([inverse_mass @ (road_k - damping @ jump), inverse_mass @ road_c])

        pos, vel, acc, road = self._output_selectors()
        c = pos @ pos_c + vel @ vel_c + acc @ acc_c
        d = pos @ pos_d + vel @ vel_d + acc @ acc_d + road
        return StateSpaceModel(a, b, c, d)

    def _output_selectors(self) -> tuple[np.ndarray, ...]:
        # each output = pos.q + vel.q' + acc.q'' + road.u, rows in OUTPUTS order
        e1, e2 = self._deflection_vectors()
        rows = {name: (np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4)) for name in OUTPUTS}
        rows["body_disp_m"][0][0] = 1.0
        rows["body_vel_mps"][1][0] = 1.0
        rows["body_acc_mps2"][2][0] = 1.0
        rows["pitch_rad"][0][1] = 1.0
        rows["pitch_acc_radps2"][2][1] = 1.0
        rows["front_wheel_m"][0][2] = 1.0
        rows["rear_wheel_m"][0][3] = 1.0
        rows["front_susp_defl_m"][0][:] = e1
        rows["rear_susp_defl_m"][0][:] = e2
        tyres = (
            ("front_tyre_force_n", 0, self.kt1, self.ct1),
            ("rear_tyre_force_n", 1, self.kt2, self.ct2),
        )
        for name, side, kt, ct in tyres:
            pos, vel, _, road = rows[name]
            pos[2 + side], vel[2 + side] = -kt, -ct
            road[side], road[2 + side] = kt, ct
        rows["front_road_m"][3][0] = 1.0
        rows["rear_road_m"][3][1] = 1.0
        return tuple(np.array([rows[name][part] for name in OUTPUTS]) for part in range(4))

    # -- modes ---------------------------------------------------------------------
    def modes(self) -> pd.DataFrame:
        """Natural modes: undamped and damped frequencies, damping ratio, dominant motion.

        Returns
        -------
        pandas.DataFrame
            A row per mode (index ``mode`` 1..4, by undamped frequency) with columns
            ``dominant`` ("bounce", "pitch", "front wheel hop", "rear wheel hop"),
            ``undamped_hz`` (from ``K phi = w^2 M phi``), ``frequency_hz`` (``|lambda|/2pi``
            of the damped eigenvalue of the state matrix A), ``damped_hz``
            (``|Im lambda|/2pi``), ``damping_ratio`` (``-Re lambda/|lambda|``), and the
            undamped mode shape ``shape_z_s`` [m], ``shape_theta`` [rad], ``shape_z_u1``,
            ``shape_z_u2`` [m], scaled so the dominant coordinate is 1.

        Notes
        -----
        ``dominant`` names the coordinate that holds the largest share of the mode's
        kinetic energy ``M_ii |phi_i|^2``, each name used once (an optimal assignment).
        An overdamped mode has two real eigenvalues ``l1, l2``; it is reported with
        ``frequency_hz = sqrt(l1 l2)/2pi``, ``damping_ratio = -(l1 + l2)/(2 sqrt(l1 l2))``
        (> 1) and ``damped_hz = 0``, the same formulas as for a complex pair.
        """
        from scipy import linalg  # here: unpickling a car (a report's figures) needs no scipy

        masses = np.diag(self.mass_matrix())
        omega2, shapes = linalg.eigh(self.stiffness_matrix(), self.mass_matrix())
        undamped_label = _assign(_energy(shapes, masses))
        eigenvalues, vectors = linalg.eig(self.state_space().A)
        pairs, energies = _damped_pairs(eigenvalues, _energy(vectors[:4], masses))
        damped_label = _assign(energies)

        rows = []
        for mode in range(4):
            coordinate = undamped_label[mode]
            first, second = pairs[list(damped_label).index(coordinate)]
            omega = math.sqrt((first * second).real)
            shape = shapes[:, mode] / shapes[coordinate, mode]
            rows.append(
                {
                    "dominant": MODE_NAMES[coordinate],
                    "undamped_hz": math.sqrt(omega2[mode]) / (2 * math.pi),
                    "frequency_hz": omega / (2 * math.pi),
                    "damped_hz": abs(first.imag) / (2 * math.pi),
                    "damping_ratio": -(first + second).real / (2 * omega),
                    **{f"shape_{name}": shape[i] for i, name in enumerate(COORDINATES)},
                }
            )
        return pd.DataFrame(rows, index=pd.RangeIndex(1, 5, name="mode"))

    # -- frequency response --------------------------------------------------------
    def frf(self, freq_hz: Any, speed_kmh: float) -> pd.DataFrame:
        """Complex frequency response per metre of road height under the front wheel.

        Parameters
        ----------
        freq_hz : array_like
            Temporal frequencies [Hz], finite, >= 0.
        speed_kmh : float
            Vehicle speed [km/h]; the rear wheel sees the front wheel's road
            ``(a1 + a2)/v`` later.

        Returns
        -------
        pandas.DataFrame
            Indexed by ``freq_hz``, complex columns `OUTPUTS` (per metre of road; the
            tyre forces in N/m, accelerations in (m/s^2)/m, ...). ``front_road_m`` is 1
            and ``rear_road_m`` is the delay ``exp(-j w (a1 + a2)/v)``.

        Notes
        -----
        ``H(w) = C (j w I - A)^-1 B u(w) + D u(w)`` with
        ``u(w) = (1, e, j w, j w e)``, ``e = exp(-j w (a1 + a2)/v)``: the model of
        `state_space`.
        """
        freq = np.array(freq_hz, dtype=float, ndmin=1)
        if freq.ndim != 1 or freq.size == 0 or not np.all(np.isfinite(freq)) or np.any(freq < 0):
            raise ProfileError(
                f"freq_hz: expected a 1-D array of finite frequencies >= 0 in Hz, got {freq_hz!r}",
                parameter="freq_hz",
            )
        delay = self.wheelbase / speed_mps(speed_kmh)
        omega = 2 * np.pi * freq
        rear = np.exp(-1j * omega * delay)
        inputs = np.stack([np.ones_like(rear), rear, 1j * omega, 1j * omega * rear], axis=1)
        a, b, c, d = self.state_space()
        system = 1j * omega[:, None, None] * np.eye(8) - a
        states = np.linalg.solve(system, (inputs @ b.T)[..., None])[..., 0]
        response = states @ c.T + inputs @ d.T
        return pd.DataFrame(response, index=pd.Index(freq, name="freq_hz"), columns=list(OUTPUTS))


def _energy(shapes: np.ndarray, masses: np.ndarray) -> np.ndarray:
    # kinetic-energy share of each coordinate (rows) in each mode (columns)
    energy = masses[:, None] * np.abs(shapes) ** 2
    return energy / energy.sum(axis=0)


def _assign(energy: np.ndarray) -> np.ndarray:
    # label of each mode (column): the coordinate index, each used once, maximising energy
    from scipy.optimize import linear_sum_assignment

    modes, coordinates = linear_sum_assignment(-energy.T)
    return coordinates[np.argsort(modes)]


def _pairings(items: list[int]) -> Iterator[list[tuple[int, int]]]:
    if not items:
        yield []
        return
    first, rest = items[0], items[1:]
    for k, partner in enumerate(rest):
        for tail in _pairings(rest[:k] + rest[k + 1 :]):
            yield [(first, partner), *tail]


def _damped_pairs(eigenvalues: np.ndarray, energy: np.ndarray):
    """The 8 eigenvalues as 4 modes: complex conjugate pairs, and real ones paired so that
    each pair is dominated by one coordinate (an overdamped mode)."""
    complex_ = [i for i in range(8) if eigenvalues[i].imag > 0]
    real = [i for i in range(8) if eigenvalues[i].imag == 0]
    base = [((eigenvalues[i], np.conj(eigenvalues[i])), energy[:, i]) for i in complex_]
    best, best_score = None, -np.inf
    for pairing in _pairings(real):
        units = base + [
            ((eigenvalues[i], eigenvalues[j]), (energy[:, i] + energy[:, j]) / 2)
            for i, j in pairing
        ]
        share = np.array([unit[1] for unit in units]).T
        score = share[_assign(share), np.arange(4)].sum()
        if score > best_score:
            best, best_score = units, score
    pairs = [tuple(complex(value) for value in unit[0]) for unit in best]
    return pairs, np.array([unit[1] for unit in best]).T
