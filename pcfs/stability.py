"""Stability analysis of the landing loop: continuous (the paper) and sampled (beyond it).

Continuous loop, after touchdown, on a bilateral linear ground, in the symbols of the PCFS
landing-control paper (International Journal of Advanced Robotic Systems,
doi:10.5772/7238) and of :mod:`pcfs.landing.model`:

* PI:  ``a0 s^3 + a1 s^2 + a2 s + a3`` with ``a0 = m (1 + K_P K_f)``,
  ``a1 = C_g (1 + K_P K_f) + m K_I K_f``, ``a2 = K_g (1 + K_P K_f) + K_f + C_g K_I K_f``,
  ``a3 = K_g K_I K_f`` — Hurwitz for every ``K_g, C_g > 0`` when ``K_P >= 0, K_I > 0``.
* PID: ``b0 s^4 + b1 s^3 + b2 s^2 + b3 s + b4`` with ``b0 = m K_D K_f``,
  ``b1 = C_g K_D K_f + m (1 + K_P K_f)``, ``b2 = C_g (1 + K_P K_f) + K_D K_f K_g + m K_I K_f``,
  ``b3 = K_g (1 + K_P K_f) + K_f + C_g K_I K_f``, ``b4 = K_g K_I K_f``; some grounds
  destabilise it.

Each pole set is computed two independent ways: the roots of the characteristic polynomial
and the eigenvalues of a state-space model built from the equations of motion.

Sampled loop: the plant (sole, spring, ground, first-order force filter) under a
zero-order hold at period ``T`` with a delay of ``d`` periods, closed by the discrete
controller of :mod:`pcfs.landing.controllers`. Its spectral radius tells which gains
are safe at which ``T``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg
import scipy.optimize
import scipy.signal
import sympy as sp
from numpy.typing import ArrayLike, NDArray

from pcfs.errors import InvalidParameterError, check_non_negative, check_positive
from pcfs.landing.controllers import DEFAULT_PERIOD, LandingGains
from pcfs.landing.model import FootParams

__all__ = [
    "GROUND_DAMPING_RANGE",
    "GROUND_STIFFNESS_RANGE",
    "DestabilisingGround",
    "GroundGrid",
    "StabilityReport",
    "analyze",
    "lienard_chipart_cubic",
    "continuous_poles",
    "continuous_state_matrix",
    "find_destabilising_ground",
    "hurwitz_stable",
    "max_real_pole",
    "pi_polynomial",
    "pid_polynomial",
    "sampled_closed_loop",
    "sampled_poles_from_transfer_function",
    "sampled_spectral_radius",
    "symbolic_final_values",
    "symbolic_polynomials",
]

#: Grounds the analysis must cover [N/m] and [N s/m].
GROUND_STIFFNESS_RANGE = (1.0e2, 1.0e8)
GROUND_DAMPING_RANGE = (1.0e-1, 1.0e5)


# --------------------------------------------------------------------------- symbolic


@lru_cache(maxsize=1)
def symbolic_polynomials() -> dict[str, sp.Expr]:
    """Derive the loop polynomials and the transfer function with sympy.

    The derivation starts from the Laplace-domain error dynamics, not from the
    coefficients::

        m s² ΔX1 = -K_g (ΔX1 - H) - C_g s ΔX1 - ΔF,    ΔF = K_f (ΔX1 - ΔX2)
        ΔX2 = (K_P + K_I / s + K_D s) ΔF

    Returns:
        ``{"s", "pi", "pid", "pi_transfer"}``: the variable ``s``, the PI and PID
        characteristic polynomials (numerators of the closed loop, expanded, leading
        coefficients as in the module docstring) and ``ΔX1 / H`` for PI.
    """
    s, m, kf, kg, cg, kp, ki, kd, h = sp.symbols("s m K_f K_g C_g K_P K_I K_D H", positive=True)
    dx1, dx2, df = sp.symbols("dX1 dX2 dF")
    result: dict[str, sp.Expr] = {"s": s}
    for name, controller in (("pi", kp + ki / s), ("pid", kp + ki / s + kd * s)):
        equations = [
            sp.Eq(m * s**2 * dx1, -kg * (dx1 - h) - cg * s * dx1 - df),
            sp.Eq(df, kf * (dx1 - dx2)),
            sp.Eq(dx2, controller * df),
        ]
        solution = sp.solve(equations, [dx1, dx2, df], dict=True)[0]
        transfer = sp.cancel(sp.together(solution[dx1] / h))
        numerator, denominator = sp.fraction(transfer)
        result[name] = sp.expand(denominator)
        if name == "pi":
            result["pi_transfer"] = transfer
            result["pi_solution"] = {k: sp.cancel(v / h) for k, v in solution.items()}
    return result


def symbolic_final_values() -> dict[str, sp.Expr]:
    """Final values of ``Δx1, Δx2, ΔF`` for a constant ``h`` (PI), by the final-value theorem.

    ``lim_{s→0} s · G(s) · h / s = G(0) h`` for each error signal.

    Returns:
        ``{"dx1": …, "dx2": …, "dF": …}`` as multiples of ``h`` (sympy expressions).
    """
    sym = symbolic_polynomials()
    s = sym["s"]
    names = {"dX1": "dx1", "dX2": "dx2", "dF": "dF"}
    return {
        names[str(var)]: sp.simplify(sp.limit(expr, s, 0))
        for var, expr in sym["pi_solution"].items()
    }


# --------------------------------------------------------------------------- numeric


def _gain_terms(foot: FootParams, gains: LandingGains) -> tuple[float, float, float, float, float]:
    return foot.mass, foot.spring_stiffness, gains.kp, gains.ki, gains.kd


def pi_polynomial(
    foot: FootParams, gains: LandingGains, stiffness: ArrayLike, damping: ArrayLike
) -> NDArray[np.float64]:
    """PI characteristic coefficients ``[a0, a1, a2, a3]`` (highest power first), ``(..., 4)``."""
    m, kf, kp, ki, _ = _gain_terms(foot, gains)
    kg, cg = np.broadcast_arrays(np.asarray(stiffness, float), np.asarray(damping, float))
    p = 1.0 + kp * kf
    return np.stack(
        [np.full(kg.shape, m * p), cg * p + m * ki * kf, kg * p + kf + cg * ki * kf, kg * ki * kf],
        axis=-1,
    )


def pid_polynomial(
    foot: FootParams, gains: LandingGains, stiffness: ArrayLike, damping: ArrayLike
) -> NDArray[np.float64]:
    """PID characteristic coefficients ``[b0, …, b4]`` (highest power first), ``(..., 5)``."""
    m, kf, kp, ki, kd = _gain_terms(foot, gains)
    kg, cg = np.broadcast_arrays(np.asarray(stiffness, float), np.asarray(damping, float))
    p = 1.0 + kp * kf
    return np.stack(
        [
            np.full(kg.shape, kd * kf * m),
            cg * kd * kf + m * p,
            cg * p + kd * kf * kg + ki * kf * m,
            cg * ki * kf + kg * p + kf,
            kf * kg * ki,
        ],
        axis=-1,
    )


def hurwitz_stable(coefficients: ArrayLike) -> bool:
    """Liénard–Chipart test of a real polynomial (highest power first).

    Stable iff every coefficient is positive and the Hurwitz determinants
    ``Δ_{n-1}, Δ_{n-3}, …`` are positive.
    """
    a = np.asarray(coefficients, dtype=float)
    a = a / a[0] if a[0] != 0 else a
    if a.ndim != 1 or a.size < 2:
        raise InvalidParameterError(
            "polynomial coefficients", coefficients, "a 1-D array, degree >= 1"
        )
    if np.any(a <= 0.0):
        return False
    n = a.size - 1
    hurwitz = np.zeros((n, n))
    for row in range(n):
        for col in range(n):
            index = 2 * col - row + 1
            if 0 <= index <= n:
                hurwitz[row, col] = a[index]
    for order in range(n - 1, 0, -2):
        if np.linalg.det(hurwitz[:order, :order]) <= 0.0:
            return False
    return True


def continuous_state_matrix(
    foot: FootParams, gains: LandingGains, stiffness: ArrayLike, damping: ArrayLike
) -> NDArray[np.float64]:
    """State matrix of the continuous closed loop from the equations of motion, ``(..., n, n)``.

    PI (``K_D = 0``): state ``[Δx1, Δv1, q]`` with ``q = ∫ΔF``; the force is algebraic,
    ``ΔF = K_f (Δx1 - K_I q) / (1 + K_P K_f)``.
    PID: state ``[Δx1, Δv1, ΔF, q]`` with
    ``K_f K_D ΔF' = K_f Δx1' ... `` solved from ``ΔF = K_f (Δx1 - Δx2)``,
    ``Δx2 = K_P ΔF + K_I q + K_D ΔF'``, i.e.
    ``ΔF' = (K_f Δx1 - (1 + K_P K_f) ΔF - K_f K_I q) / (K_f K_D)``.
    """
    m, kf, kp, ki, kd = _gain_terms(foot, gains)
    kg, cg = np.broadcast_arrays(np.asarray(stiffness, float), np.asarray(damping, float))
    p = 1.0 + kp * kf
    if kd == 0.0:
        a = np.zeros(kg.shape + (3, 3))
        # ΔF = c_x Δx1 + c_q q
        c_x, c_q = kf / p, -kf * ki / p
        a[..., 0, 1] = 1.0
        a[..., 1, 0] = (-kg - c_x) / m
        a[..., 1, 1] = -cg / m
        a[..., 1, 2] = -c_q / m
        a[..., 2, 0] = c_x
        a[..., 2, 2] = c_q
        return a
    a = np.zeros(kg.shape + (4, 4))
    a[..., 0, 1] = 1.0
    a[..., 1, 0] = -kg / m
    a[..., 1, 1] = -cg / m
    a[..., 1, 2] = -1.0 / m
    a[..., 2, 0] = 1.0 / kd
    a[..., 2, 2] = -p / (kf * kd)
    a[..., 2, 3] = -ki / kd
    a[..., 3, 2] = 1.0
    return a


def continuous_poles(
    foot: FootParams, gains: LandingGains, stiffness: float, damping: float, method: str = "roots"
) -> NDArray[np.complex128]:
    """Poles of the continuous loop at one ground, by ``"roots"`` or ``"eig"``."""
    if method == "roots":
        poly = pi_polynomial if gains.kd == 0.0 else pid_polynomial
        return np.roots(poly(foot, gains, stiffness, damping))
    if method == "eig":
        return np.linalg.eigvals(continuous_state_matrix(foot, gains, stiffness, damping))
    raise InvalidParameterError("method", method, "'roots' or 'eig'")


def max_real_pole(
    foot: FootParams, gains: LandingGains, stiffness: ArrayLike, damping: ArrayLike
) -> NDArray[np.float64]:
    """Largest real part of the continuous loop's poles (state-space eigenvalues) [1/s]."""
    a = continuous_state_matrix(foot, gains, stiffness, damping)
    return np.linalg.eigvals(a).real.max(axis=-1)


@dataclass(frozen=True)
class GroundGrid:
    """A log-spaced grid of grounds (stiffness × damping)."""

    stiffness: NDArray  # K_g [N/m], shape (n_k,)
    damping: NDArray  # C_g [N s/m], shape (n_c,)

    @classmethod
    def log(
        cls,
        n_stiffness: int = 50,
        n_damping: int = 50,
        stiffness_range: tuple[float, float] = GROUND_STIFFNESS_RANGE,
        damping_range: tuple[float, float] = GROUND_DAMPING_RANGE,
    ) -> GroundGrid:
        """Log grid over the given ranges (defaults: the ranges the analysis must cover)."""
        for name, n in (("n_stiffness", n_stiffness), ("n_damping", n_damping)):
            if int(n) != n or n < 1:
                raise InvalidParameterError(name, n, "an integer >= 1")
        for name, (lo, hi) in (
            ("stiffness range", stiffness_range),
            ("damping range", damping_range),
        ):
            if not (0.0 < lo <= hi < np.inf):
                raise InvalidParameterError(name, (lo, hi), "0 < low <= high < inf")
        return cls(
            np.geomspace(*stiffness_range, int(n_stiffness)),
            np.geomspace(*damping_range, int(n_damping)),
        )

    def mesh(self) -> tuple[NDArray, NDArray]:
        """``(K_g, C_g)`` arrays of shape ``(n_k, n_c)``."""
        return np.meshgrid(self.stiffness, self.damping, indexing="ij")


@dataclass(frozen=True)
class DestabilisingGround:
    """A ground on which the loop is unstable."""

    stiffness: float  # K_g [N/m]
    damping: float  # C_g [N s/m]
    max_real_pole: float  # largest real part of the poles there [1/s]

    def as_dict(self) -> dict[str, float]:
        """JSON form with the keys of ``pcfs analyze``."""
        return {"K_g": self.stiffness, "C_g": self.damping, "max_real_pole": self.max_real_pole}


def find_destabilising_ground(
    foot: FootParams,
    gains: LandingGains,
    grid: GroundGrid | None = None,
) -> DestabilisingGround | None:
    """Search the ground box for the most destabilising ground of the continuous loop.

    A grid scan (eigenvalues) followed by a bounded Nelder–Mead refinement of the largest
    real pole in ``(log10 K_g, log10 C_g)``.

    Returns:
        The ground with the largest positive real pole, or ``None`` if none is unstable.
    """
    grid = GroundGrid.log(80, 80) if grid is None else grid
    kg, cg = grid.mesh()
    worst = max_real_pole(foot, gains, kg, cg)
    i, j = np.unravel_index(np.argmax(worst), worst.shape)
    lo = np.log10([grid.stiffness[0], grid.damping[0]])
    hi = np.log10([grid.stiffness[-1], grid.damping[-1]])

    def objective(z: NDArray) -> float:
        z = np.clip(z, lo, hi)
        return -float(max_real_pole(foot, gains, 10.0 ** z[0], 10.0 ** z[1]))

    start = np.log10([kg[i, j], cg[i, j]])
    best = scipy.optimize.minimize(
        objective,
        start,
        method="Nelder-Mead",
        options={"xatol": 1e-4, "fatol": 1e-9, "maxiter": 400},
    )
    z = np.clip(best.x, lo, hi)
    value = -objective(z)
    if value < worst[i, j]:
        z, value = start, float(worst[i, j])
    if value <= 0.0:
        return None
    return DestabilisingGround(float(10.0 ** z[0]), float(10.0 ** z[1]), float(value))


# --------------------------------------------------------------------------- sampled


def _discrete_plant(
    foot: FootParams, stiffness: NDArray, damping: NDArray, period: float, cutoff: float
) -> tuple[NDArray, NDArray, NDArray]:
    """ZOH discretisation of the linear plant ``[Δx1, Δv1, ΔF_f]`` with input ``Δx2``."""
    m, kf = foot.mass, foot.spring_stiffness
    shape = stiffness.shape
    a = np.zeros(shape + (4, 4))  # last state: the held input Δx2
    a[..., 0, 1] = 1.0
    a[..., 1, 0] = -(kf + stiffness) / m
    a[..., 1, 1] = -damping / m
    a[..., 1, 3] = kf / m
    a[..., 2, 0] = cutoff * kf
    a[..., 2, 2] = -cutoff
    a[..., 2, 3] = -cutoff * kf
    phi = scipy.linalg.expm(a * period)
    c = np.array([0.0, 0.0, 1.0])
    return phi[..., :3, :3], phi[..., :3, 3], c


def sampled_closed_loop(
    foot: FootParams,
    gains: LandingGains,
    stiffness: ArrayLike,
    damping: ArrayLike,
    period: float = DEFAULT_PERIOD,
    cutoff: float = 100.0,
    delay: int = 0,
) -> NDArray[np.float64]:
    """Closed-loop matrix of the sampled PI/PID landing loop, ``(..., n, n)``.

    State ``[Δx1, Δv1, ΔF_f, q_{k-1}, e_{k-1}, u_{k-1}, …, u_{k-d}]``; the controller is
    exactly the one simulated: ``e_k = ΔF_f(t_k)``, ``q_k = q_{k-1} + T e_k``,
    ``u_k = K_P e_k + K_I q_k + K_D (e_k - e_{k-1}) / T``, and ``u_{k-d}`` is held on
    ``[t_k, t_{k+1})``.
    """
    check_positive("control period T [s]", period)
    check_positive("filter cut-off [rad/s]", cutoff)
    if int(delay) != delay or delay < 0:
        raise InvalidParameterError("delay [periods]", delay, "an integer >= 0")
    delay = int(delay)
    kg, cg = np.broadcast_arrays(np.asarray(stiffness, float), np.asarray(damping, float))
    ad, bd, c = _discrete_plant(foot, kg, cg, period, cutoff)
    kp, ki, kd = gains.kp, gains.ki, gains.kd
    n = 5 + delay
    big = np.zeros(kg.shape + (n, n))
    # u_k = g_e * e_k + K_I q_{k-1} - (K_D/T) e_{k-1}, with e_k = c · z_k
    g_e = kp + ki * period + kd / period
    u_row = np.zeros(n)
    u_row[:3] = g_e * c
    u_row[3] = ki
    u_row[4] = -kd / period
    if delay == 0:
        big[..., :3, :3] = ad + bd[..., :, None] * u_row[None, :3]
        big[..., :3, 3:] = bd[..., :, None] * u_row[None, 3:]
    else:
        big[..., :3, :3] = ad
        big[..., :3, 5 + delay - 1] = bd  # the oldest command u_{k-d}
    big[..., 3, :3] = period * c
    big[..., 3, 3] = 1.0
    big[..., 4, :3] = c
    if delay:
        big[..., 5, :] = u_row
        for i in range(1, delay):
            big[..., 5 + i, 5 + i - 1] = 1.0
    return big


def sampled_spectral_radius(
    foot: FootParams,
    gains: LandingGains,
    stiffness: ArrayLike,
    damping: ArrayLike,
    period: float = DEFAULT_PERIOD,
    cutoff: float = 100.0,
    delay: int = 0,
) -> NDArray[np.float64]:
    """Spectral radius of the sampled loop (``< 1``: stable) at each ground."""
    big = sampled_closed_loop(foot, gains, stiffness, damping, period, cutoff, delay)
    return np.abs(np.linalg.eigvals(big)).max(axis=-1)


def sampled_poles_from_transfer_function(
    foot: FootParams,
    gains: LandingGains,
    stiffness: float,
    damping: float,
    period: float = DEFAULT_PERIOD,
    cutoff: float = 100.0,
    delay: int = 0,
) -> NDArray[np.complex128]:
    """Poles of the sampled loop from transfer functions (independent of the state matrix).

    The continuous transfer function from ``Δx2`` to the filtered force error,
    ``G(s) = -K_f ω_c (m s² + C_g s + K_g) / ((m s² + C_g s + K_g + K_f)(s + ω_c))``,
    is discretised with a zero-order hold (``scipy.signal.cont2discrete``) to
    ``N(z)/D(z)``; the controller is
    ``C(z) = (K_P T z (z-1) + K_I T² z² + K_D (z-1)²) / (T z (z-1))``; the poles are the
    roots of ``z^d D(z) D_c(z) - N(z) N_c(z)``.
    """
    check_non_negative("ground damping [N s/m]", damping)
    m, kf = foot.mass, foot.spring_stiffness
    num = -kf * cutoff * np.array([m, damping, stiffness])
    den = np.polymul([m, damping, stiffness + kf], [1.0, cutoff])
    num_d, den_d, _ = scipy.signal.cont2discrete((num, den), period, method="zoh")
    num_d = np.trim_zeros(np.atleast_1d(np.squeeze(num_d)), "f")
    t = period
    num_c = np.polyadd(
        np.polyadd(
            gains.kp * t * np.array([1.0, -1.0, 0.0]), gains.ki * t**2 * np.array([1.0, 0.0, 0.0])
        ),
        gains.kd * np.array([1.0, -2.0, 1.0]),
    )
    den_c = t * np.array([1.0, -1.0, 0.0])
    lhs = np.polymul(np.polymul(den_d, den_c), np.r_[1.0, np.zeros(delay)])
    return np.roots(np.polysub(lhs, np.polymul(num_d, num_c)))


# --------------------------------------------------------------------------- report


@dataclass(frozen=True)
class StabilityReport:
    """What ``pcfs analyze`` prints: robustness of PI and PID over a ground grid."""

    gains: LandingGains
    period: float  # T [s]
    cutoff: float  # force filter cut-off [rad/s]
    delay: int  # command delay [periods]
    grid: GroundGrid
    pi_max_real_pole: NDArray  # continuous PI, per ground [1/s]
    pi_lienard_chipart: NDArray  # continuous PI, per ground [bool]
    pid_max_real_pole: NDArray  # continuous PID, per ground [1/s]
    pid_counterexample: DestabilisingGround | None
    sampled_pi_radius: NDArray  # sampled PI, per ground [-]
    sampled_pid_radius: NDArray  # sampled PID, per ground [-]

    @property
    def pi_robust(self) -> bool:
        """Continuous PI stable on every ground of the grid, by both tests."""
        return bool(np.all(self.pi_max_real_pole < 0.0) and np.all(self.pi_lienard_chipart))

    def as_dict(self) -> dict[str, object]:
        """JSON form (the keys of ``pcfs analyze --json``)."""
        return {
            "gains": {"kp": self.gains.kp, "ki": self.gains.ki, "kd": self.gains.kd},
            "period_s": self.period,
            "filter_cutoff_rad_s": self.cutoff,
            "delay_periods": self.delay,
            "grid": {
                "K_g_range": [float(self.grid.stiffness[0]), float(self.grid.stiffness[-1])],
                "C_g_range": [float(self.grid.damping[0]), float(self.grid.damping[-1])],
                "shape": [len(self.grid.stiffness), len(self.grid.damping)],
            },
            "pi_robust": self.pi_robust,
            "pi_worst_real_pole": float(self.pi_max_real_pole.max()),
            "pid_robust": bool(np.all(self.pid_max_real_pole < 0.0)),
            "pid_unstable_fraction": float(np.mean(self.pid_max_real_pole >= 0.0)),
            "pid_counterexample": (
                None if self.pid_counterexample is None else self.pid_counterexample.as_dict()
            ),
            "sampled_max_spectral_radius": float(self.sampled_pi_radius.max()),
            "sampled_stable_fraction": float(np.mean(self.sampled_pi_radius < 1.0)),
            "sampled_pid_max_spectral_radius": float(self.sampled_pid_radius.max()),
            "sampled_pid_stable_fraction": float(np.mean(self.sampled_pid_radius < 1.0)),
        }


def lienard_chipart_cubic(coefficients: NDArray) -> NDArray:
    """Vectorised Liénard–Chipart test of cubics ``(..., 4)``: ``a_i > 0``, ``a1 a2 > a0 a3``."""
    a0, a1, a2, a3 = np.moveaxis(np.asarray(coefficients, float), -1, 0)
    return (a0 > 0) & (a1 > 0) & (a2 > 0) & (a3 > 0) & (a1 * a2 - a0 * a3 > 0)


def analyze(
    foot: FootParams = FootParams(),
    gains: LandingGains = LandingGains(),
    period: float = DEFAULT_PERIOD,
    cutoff: float = 100.0,
    delay: int = 0,
    grid: GroundGrid | None = None,
) -> StabilityReport:
    """Robustness of the PI and PID landing loops over a grid of grounds.

    Args:
        foot: Foot parameters.
        gains: Controller gains (``kd`` is used for the PID part only).
        period: Control period T [s].
        cutoff: Force filter cut-off [rad/s].
        delay: Command delay [whole periods].
        grid: Ground grid; defaults to 50×50 over the full ranges.
    """
    grid = GroundGrid.log() if grid is None else grid
    kg, cg = grid.mesh()
    pi_gains = LandingGains(kp=gains.kp, ki=gains.ki, kd=0.0, kc=gains.kc)
    if gains.ki <= 0.0:
        raise InvalidParameterError("gain ki [m/(N s)]", gains.ki, "> 0 for the landing loop")
    return StabilityReport(
        gains=gains,
        period=period,
        cutoff=cutoff,
        delay=delay,
        grid=grid,
        pi_max_real_pole=max_real_pole(foot, pi_gains, kg, cg),
        pi_lienard_chipart=lienard_chipart_cubic(pi_polynomial(foot, pi_gains, kg, cg)),
        pid_max_real_pole=(
            max_real_pole(foot, gains, kg, cg)
            if gains.kd > 0
            else max_real_pole(foot, pi_gains, kg, cg)
        ),
        pid_counterexample=find_destabilising_ground(foot, gains) if gains.kd > 0 else None,
        sampled_pi_radius=sampled_spectral_radius(foot, pi_gains, kg, cg, period, cutoff, delay),
        sampled_pid_radius=sampled_spectral_radius(foot, gains, kg, cg, period, cutoff, delay),
    )
