"""Static speed stability from a curve of power required against flight speed: Taylor & Thomas
(2002), J. theor. Biol. 214, 351-370 (seed 003), Sec. 3.2 and Fig. 4.

At an available power P_a the flyer is in speed equilibrium where P(U) = P_a. A disturbance is
opposed only where the slope dP/dU is positive (more speed needs more power than is available,
so the flyer slows back); so of a pair of equilibrium speeds on a U- or J-shaped curve the
higher one is stable and the lower one unstable. Also reported: the minimum-power speed
(dP/dU = 0) and the maximum-range speed (minimum P/U, the tangent from the origin:
U dP/dU = P).

The curve is interpolated (``scipy.interpolate.CubicSpline`` by default, or the shape-preserving
``PchipInterpolator``); equilibria are the interpolant's roots (``PPoly.solve``), the
minimum-power speeds the roots of its derivative, the maximum-range speed a ``brentq`` root of
U P'(U) - P(U). A flat stretch of the curve (|dP/dU| below ``flat_tolerance`` times the mean
power over the speed range, divided by that range) is called neutral, as seed 003 suggests for
insects with nearly flat power curves (Dudley & Ellington 1990). PCHIP puts every extremum of the
curve at a data point, so its minimum-power speed is the nearest given speed.

Units: speeds [m/s], power [W] (or any power unit, used consistently).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flapdyn.errors import InputError

METHODS = ("cubic", "pchip")


@dataclass(frozen=True)
class SpeedEquilibrium:
    """One equilibrium speed on a power curve and its static speed stability.

    Attributes
    ----------
    speed : float
        Equilibrium speed U [m/s].
    slope : float
        dP/dU there [W s/m].
    stability : str
        "stable" (dP/dU > 0), "unstable" (dP/dU < 0) or "neutral" (flat).

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Sec. 3.2.
    """
    speed: float          # [m/s]
    slope: float          # dP/dU [W s/m]
    stability: str        # 'stable', 'unstable' or 'neutral'

    def as_dict(self) -> dict:
        return {"speed_m_s": self.speed, "dP_dU": self.slope, "stability": self.stability}


@dataclass
class SpeedStability:
    """Equilibrium speeds at an available power, and the curve's minimum-power and maximum-range speeds.

    Attributes
    ----------
    available_power : float
        P_a [W].
    equilibria : list of SpeedEquilibrium
        Speeds where P(U) = P_a, ascending.
    minimum_power_speed : float or None
        Speed of minimum power (dP/dU = 0) [m/s].
    minimum_power : float or None
        The minimum power [W].
    maximum_range_speed : float or None
        Speed of minimum P/U (U dP/dU = P) [m/s].
    maximum_range_power : float or None
        Power there [W].
    two_equilibria_band : tuple of float or None
        Powers with two equilibria: from the minimum power up to the lower end value [W].
    speed_range : tuple of float
        Smallest and largest given speed [m/s].
    method : str
        Interpolant: "cubic" or "pchip".
    notes : list of str
        Caveats in plain words.

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Sec. 3.2, Fig. 4.
    """

    available_power: float
    equilibria: list[SpeedEquilibrium]
    minimum_power_speed: float | None
    minimum_power: float | None
    maximum_range_speed: float | None
    maximum_range_power: float | None
    two_equilibria_band: tuple[float, float] | None
    speed_range: tuple[float, float]
    method: str
    notes: list[str] = field(default_factory=list)

    @property
    def stable_speeds(self) -> list[float]:
        return [e.speed for e in self.equilibria if e.stability == "stable"]

    @property
    def unstable_speeds(self) -> list[float]:
        return [e.speed for e in self.equilibria if e.stability == "unstable"]

    def as_dict(self) -> dict:
        return {"available_power": self.available_power, "equilibria": [e.as_dict() for e in self.equilibria],
                "minimum_power_speed_m_s": self.minimum_power_speed, "minimum_power": self.minimum_power,
                "maximum_range_speed_m_s": self.maximum_range_speed, "maximum_range_power": self.maximum_range_power,
                "two_equilibria_band": None if self.two_equilibria_band is None else list(self.two_equilibria_band),
                "speed_range_m_s": list(self.speed_range), "method": self.method, "notes": list(self.notes)}


def power_interpolant(speeds, power, *, method: str = "cubic"):
    """The interpolant P(U) of a power curve, after checking the arrays.

    Parameters
    ----------
    speeds : array_like
        1-D speeds [m/s], >= 0, distinct (any order); at least 4.
    power : array_like
        1-D power required [W], same length.
    method : {"cubic", "pchip"}
        ``scipy.interpolate.CubicSpline`` or the shape-preserving ``PchipInterpolator``.

    Returns
    -------
    scipy.interpolate.PPoly
        P(U) [W].

    Raises
    ------
    InputError
        For arrays of different shapes, fewer than 4 points, non-finite values, negative or repeated
        speeds, or an unknown method.
    """
    from scipy.interpolate import CubicSpline, PchipInterpolator

    U = np.asarray(speeds, dtype=float)
    P = np.asarray(power, dtype=float)
    if U.ndim != 1 or P.shape != U.shape:
        raise InputError("power curve", f"speeds {U.shape}, power {P.shape}", "two 1-D arrays of the same length")
    if U.size < 4:
        raise InputError("power curve", U.size, "at least 4 points are needed")
    if not (np.all(np.isfinite(U)) and np.all(np.isfinite(P))):
        raise InputError("power curve", "non-finite value", "speeds and powers must be finite numbers")
    if np.any(U < 0):
        raise InputError("speeds", float(U.min()), "speeds must be >= 0 m/s")
    order = np.argsort(U)
    U, P = U[order], P[order]
    if np.any(np.diff(U) <= 0):
        raise InputError("speeds", "repeated value", "speeds must be distinct")
    if method not in METHODS:
        raise InputError("method", method, "allowed: " + ", ".join(METHODS))
    return CubicSpline(U, P) if method == "cubic" else PchipInterpolator(U, P)


def _real_roots(pp, lo, hi, value=0.0):
    roots = np.asarray(pp.solve(value, extrapolate=False), dtype=float)
    roots = roots[np.isfinite(roots) & (roots >= lo) & (roots <= hi)]
    return np.unique(np.round(roots, 12))


def speed_stability(speeds, power, available_power: float, *, method: str = "cubic",
                    flat_tolerance: float = 1e-3) -> SpeedStability:
    """Equilibrium speeds and their static speed stability on a power curve (module docstring).

    Parameters
    ----------
    speeds : array_like
        1-D speeds [m/s] (any order).
    power : array_like
        1-D power required [W].
    available_power : float
        The power level the flyer holds [W].
    method : {"cubic", "pchip"}
        Interpolant of the curve.
    flat_tolerance : float
        |dP/dU| below this times the mean power over the speed range, divided by that range, counts
        as neutral [-].

    Returns
    -------
    SpeedStability
        Equilibria, minimum-power and maximum-range speeds.

    Raises
    ------
    InputError
        As :func:`power_interpolant`, or for an ``available_power`` that is not a finite number.

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Sec. 3.2, Fig. 4.
    """
    from scipy.optimize import brentq

    pp = power_interpolant(speeds, power, method=method)
    lo, hi = float(pp.x[0]), float(pp.x[-1])
    try:
        Pa = float(available_power)
    except (TypeError, ValueError):
        raise InputError("available_power", available_power, "must be a number") from None
    if not math.isfinite(Pa):
        raise InputError("available_power", available_power, "must be a finite number")
    dpp = pp.derivative()
    Pvals = pp(np.linspace(lo, hi, 64))
    scale = float(np.mean(np.abs(Pvals))) / (hi - lo)      # a typical power over the speed range
    notes = []

    def classify(U):
        s = float(dpp(U))
        if abs(s) <= flat_tolerance * scale:
            return SpeedEquilibrium(float(U), s, "neutral")
        return SpeedEquilibrium(float(U), s, "stable" if s > 0 else "unstable")

    equilibria = [classify(U) for U in _real_roots(pp, lo, hi, Pa)]
    if not equilibria:
        notes.append(f"no equilibrium speed in [{lo:g}, {hi:g}] m/s: the available power "
                     f"{'is below the minimum power required' if Pa < Pvals.min() else 'exceeds the power required'}"
                     " over the whole curve")
    # minimum power: interior roots of dP/dU with positive curvature, else the lower end point
    crit = [U for U in _real_roots(dpp, lo, hi) if lo < U < hi]
    minima = [U for U in crit if float(pp.derivative(2)(U)) > 0] if crit else []
    grid = np.linspace(lo, hi, 513)
    if minima:
        U_mp = min(minima, key=lambda U: float(pp(U)))
    else:
        U_mp = float(grid[np.argmin(pp(grid))])
        notes.append("the power curve has no interior minimum: the minimum power is at an end of the given speeds")
    P_mp = float(pp(U_mp))
    # maximum range: minimum of P/U, where U P' - P = 0 (U > 0)
    g = grid[grid > 0]
    h = g * dpp(g) - pp(g)
    U_mr = None
    for i in np.flatnonzero(np.sign(h[:-1]) * np.sign(h[1:]) < 0):
        root = brentq(lambda U: float(U * dpp(U) - pp(U)), g[i], g[i + 1])
        if U_mr is None or pp(root) / root < pp(U_mr) / U_mr:
            U_mr = float(root)
    if U_mr is None:
        notes.append("no tangent from the origin to the curve within the given speeds: the maximum-range speed "
                     "lies outside them")
    band = None
    if minima:
        band = (P_mp, float(min(pp(lo), pp(hi))))
        if band[1] <= band[0]:
            band = None
    return SpeedStability(available_power=Pa, equilibria=equilibria, minimum_power_speed=float(U_mp),
                          minimum_power=P_mp, maximum_range_speed=U_mr,
                          maximum_range_power=None if U_mr is None else float(pp(U_mr)),
                          two_equilibria_band=band, speed_range=(lo, hi), method=method, notes=notes)
