"""Kapitza pendulum: when does a vertically vibrating pivot hold an inverted pendulum upright?
Four answers side by side (seed 004 sec. 4.1, eqs 4.3-4.4; DESIGN.md "facts"):

* classical second-order (vibrational) averaging, seed 004 eq. 4.4 with its garbled stiffness
  restored: theta_bar'' = (g/l - A^2 omega^2 / (2 l^2)) theta_bar, so the averaged vibrational
  stiffness is A^2 omega^2 / (2 l^2) [1/s^2], the upright is stable for A omega > sqrt(2 g l) and
  the slow oscillation frequency is nu = sqrt(A^2 omega^2 / (2 l^2) - g/l) [rad/s];
* the chronological series of the first-order system x = (theta, theta_dot) (seed 001 eq. 5,
  flapdyn.analysis.averaging), evaluated numerically. For this system Lambda_2 = 0 identically
  (the cycle mean of [A(t), int_0^t A] vanishes) and the vibrational stiffness appears only in the
  double bracket of Lambda_3; Lambda_1 + Lambda_2 + Lambda_3 has the closed form
  [[0, 1 - 2A/l], [g/l (1 + 2A/l) - A^2 omega^2 / (2 l^2), 0]], so its critical frequency is
  A omega = sqrt(2 g l (1 + 2A/l)): the truncated series shifts the threshold by O(A/l), while the
  exact shift is O((A/l)^2) (the O(A/l) terms come from the time origin of the running integrals);
* Floquet analysis of the linear periodic system about theta = 0 (flapdyn.analysis.floquet); for
  this undamped system det M = 1 and the upright is (neutrally) stable when |trace M| < 2, its
  multipliers then lie on the unit circle as exp(+-i nu T) and give the slow frequency
  nu = |arg mu| / T;
* the exact boundary: with tau = omega t / 2 the linear equation is the Mathieu equation
  theta'' + (a - 2 q cos 2 tau) theta = 0, a = -4 g / (l omega^2), q = 2 A / l, and the upright
  is stable for a > a0(q) (SciPy's ``mathieu_a(0, q)``; a0 ~ -q^2/2 + 7 q^4 / 128, so the exact
  critical frequency is slightly above the averaging one, by about 7/32 (A/l)^2 relative).

All frequencies are angular [rad/s]. The analysis is limited to A/l < q_max / 2 ~ 0.454, where
q_max solves b1(q) = 0: beyond it the upright stability zone is also bounded above.

References: Stephenson (1908) Phil. Mag. 15; Kapitza (1951) Zh. Eksp. Teor. Fiz. 21; Bullo (2002)
SIAM J. Control Optim. 41; McLachlan (1947) Theory and Application of Mathieu Functions.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq
from scipy.special import mathieu_a

from flapdyn.analysis.averaging import averaging_terms
from flapdyn.numerics.cycle_grid import CycleGrid
from flapdyn.analysis.floquet import FloquetResult, linear_floquet
from flapdyn.errors import InputError
from flapdyn.systems.kapitza import GRAVITY, kapitza_system, validate_kapitza

FLOQUET_STEPS = 400         # RK4 steps per period: critical frequency to ~2e-10 relative
FLOQUET_SEGMENTS = 10
ROOT_RTOL = 1e-12           # brentq tolerance on the critical frequencies (relative)
Q_MAX = 0.9080463337345775  # b1(q) = 0: for q > Q_MAX the upright zone is bounded above too
STABILITY_TOL = 1e-9        # relative tolerance on the real parts of averaged eigenvalues
MIN_RATIO = 1e-5            # smallest A / l analysed
MAX_GROWTH_EXPONENT = 50.0  # sqrt(g/l) T above this: one period overflows the fundamental matrix


def _checked(length, amplitude, frequency=None, gravity=GRAVITY):
    l, A, w, g = validate_kapitza(length, amplitude, frequency, gravity)
    limit = 0.5 * Q_MAX * l
    if A >= limit:
        raise InputError("amplitude", A, f"allowed < {limit:.4g} m (0.454 x length): beyond it the upright "
                         "stability zone is bounded above as well (Mathieu b1(q) < 0), not analysed here")
    if A < MIN_RATIO * l:
        raise InputError("amplitude", A, f"allowed >= {MIN_RATIO * l:.3g} m (A/l >= {MIN_RATIO:g}): below it the "
                         "Floquet boundary (trace M - 2) is lost in round-off")
    if w is not None:
        w_min = 2.0 * math.pi * math.sqrt(g / l) / MAX_GROWTH_EXPONENT
        if w < w_min:
            raise InputError("frequency", w, f"allowed >= {w_min:.4g} rad/s: slower, the pendulum falls by more "
                             f"than e^{MAX_GROWTH_EXPONENT:g} within one pivot period")
    return l, A, w, g


def _root(fn, lo, hi, what: str) -> float:
    """brentq that turns a missing sign change into a one-line InputError."""
    try:
        return brentq(fn, lo, hi, xtol=ROOT_RTOL * lo, rtol=ROOT_RTOL)
    except ValueError:
        raise InputError("amplitude", what, "no critical frequency between 0.5 and 2 x the averaging estimate; "
                         "choose another amplitude or length") from None


# ---------------------------------------------------------------- exact (Mathieu) reference
def mathieu_parameters(length: float, amplitude: float, frequency: float, gravity: float = GRAVITY) -> tuple[float, float]:
    """(a, q) of the Mathieu form theta'' + (a - 2 q cos 2 tau) theta = 0, tau = omega t / 2.

    a = -4 g / (l omega^2), q = 2 A / l.

    Parameters
    ----------
    length : float
        Pendulum length l [m].
    amplitude : float
        Pivot amplitude A [m].
    frequency : float
        Pivot angular frequency omega [rad/s].
    gravity : float
        g [m/s^2].

    Returns
    -------
    tuple of float
        (a, q) [-].
    """
    return -4.0 * gravity / (length * frequency ** 2), 2.0 * amplitude / length


def mathieu_critical_frequency(length: float, amplitude: float, gravity: float = GRAVITY) -> float:
    """Exact critical pivot frequency of the upright: a(omega) = a0(q).

    omega = sqrt(-4 g / (l a0(2 A / l))), a0 = SciPy's ``mathieu_a(0, q)``.

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m], with 1e-5 <= A / l < 0.454.
    gravity : float
        g [m/s^2].

    Returns
    -------
    float
        omega_c [rad/s].

    Raises
    ------
    InputError
        For a length, amplitude or gravity out of range.
    """
    l, A, _, g = _checked(length, amplitude, None, gravity)
    a0 = float(mathieu_a(0, 2.0 * A / l))
    return math.sqrt(-4.0 * g / (l * a0))


def mathieu_stable(length: float, amplitude: float, frequency: float, gravity: float = GRAVITY) -> bool:
    """Whether the upright is stable by the exact (Mathieu) boundary, a > a0(q).

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m].
    frequency : float
        omega [rad/s].
    gravity : float
        g [m/s^2].

    Returns
    -------
    bool
        True when stable.
    """
    a, q = mathieu_parameters(length, amplitude, frequency, gravity)
    return bool(a > float(mathieu_a(0, q)))


# ---------------------------------------------------------------- classical averaging (seed 004 eq. 4.4)
def averaging_critical_frequency(length: float, amplitude: float, gravity: float = GRAVITY) -> float:
    """Critical frequency of classical second-order averaging, omega_c = sqrt(2 g l) / A.

    Seed 004: the upright is stable for omega > sqrt(2 g l) / A.

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m].
    gravity : float
        g [m/s^2].

    Returns
    -------
    float
        omega_c [rad/s].

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
       Sec. 4.1, eq. 4.4.
    """
    l, A, _, g = validate_kapitza(length, amplitude, None, gravity)
    return math.sqrt(2.0 * g * l) / A


def averaged_stiffness(length: float, amplitude: float, frequency: float) -> float:
    """Vibrational stiffness k = A^2 omega^2 / (2 l^2) of seed 004 eq. 4.4 (its garbled stiffness restored).

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m].
    frequency : float
        omega [rad/s].

    Returns
    -------
    float
        k [1/s^2].

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
       Sec. 4.1, eq. 4.4.
    """
    return (amplitude * frequency) ** 2 / (2.0 * length ** 2)


def averaged_slow_frequency(length: float, amplitude: float, frequency: float, gravity: float = GRAVITY) -> float:
    """Slow frequency of the averaged upright, nu = sqrt(A^2 omega^2 / (2 l^2) - g / l).

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m].
    frequency : float
        omega [rad/s].
    gravity : float
        g [m/s^2].

    Returns
    -------
    float
        nu [rad/s]; NaN where the averaged upright is unstable.
    """
    net = averaged_stiffness(length, amplitude, frequency) - gravity / length
    return math.sqrt(net) if net > 0 else math.nan


# ---------------------------------------------------------------- chronological series (Lambda_1..3)
def chronological_matrices(length: float, amplitude: float, frequency: float, gravity: float = GRAVITY,
                           grid: CycleGrid | None = None, phase: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The matrices L1, L2, L3 of Lambda_1, Lambda_2, Lambda_3 of the linear Kapitza system.

    Lambda_k(x) = L_k x, computed numerically by flapdyn.analysis.averaging (columns at unit x),
    with the running integrals started at the phase ``phase`` of cos(omega t + phase)
    (chronological series, seed 001 eq. 5).

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m].
    frequency : float
        omega [rad/s].
    gravity : float
        g [m/s^2].
    grid : CycleGrid, optional
        Quadrature grid over the cycle.
    phase : float
        Phase of the pivot motion at the time origin [rad].

    Returns
    -------
    tuple of numpy.ndarray
        (L1, L2, L3), each (2, 2), for x = (theta, theta') [entries 1/s, 1/s^2].

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Eq. 5.
    """
    system = kapitza_system(length, amplitude, frequency, gravity, nonlinear=False, phase=phase)
    grid = grid or system.cycle_grid()
    terms = [averaging_terms(system, e, grid, third=True) for e in np.eye(2)]
    return tuple(np.column_stack([getattr(t, name) for t in terms]) for name in ("lambda1", "lambda2", "lambda3"))


def chronological_matrix(length: float, amplitude: float, frequency: float, gravity: float = GRAVITY,
                         phase: float = 0.0) -> np.ndarray:
    """L1 + L2 + L3, the linear averaged system to third order.

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m].
    frequency : float
        omega [rad/s].
    gravity : float
        g [m/s^2].
    phase : float
        Phase of the pivot motion at the time origin [rad].

    Returns
    -------
    numpy.ndarray
        (2, 2) [entries 1/s, 1/s^2].
    """
    return sum(chronological_matrices(length, amplitude, frequency, gravity, phase=phase))


def _averaged_stable(eigenvalues: np.ndarray, matrix: np.ndarray) -> bool:
    return bool(np.max(eigenvalues.real) <= STABILITY_TOL * max(1.0, float(np.abs(matrix).max())))


def chronological_critical_frequency(length: float, amplitude: float, gravity: float = GRAVITY,
                                     phase: float = 0.0) -> float:
    """Root in omega of det(L1 + L2 + L3): saddle (det < 0) below, centre above.

    From the cosine origin (phase 0) the closed form is sqrt(2 g l (1 + 2 A / l)) / A; from the
    sine origin (phase pi/2) the series reproduces classical averaging, sqrt(2 g l) / A.

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m], with 1e-5 <= A / l < 0.454.
    gravity : float
        g [m/s^2].
    phase : float
        Phase of the pivot motion at the time origin [rad].

    Returns
    -------
    float
        omega_c [rad/s].

    Raises
    ------
    InputError
        For inputs out of range, or no sign change between 0.5 and 2 times the averaging estimate.
    """
    l, A, _, g = _checked(length, amplitude, None, gravity)
    w_avg = math.sqrt(2.0 * g * l) / A
    return _root(lambda w: float(np.linalg.det(chronological_matrix(l, A, w, g, phase))), 0.5 * w_avg, 2.0 * w_avg,
                 f"{A:g}")


# ---------------------------------------------------------------- Floquet
def kapitza_floquet(length: float, amplitude: float, frequency: float, gravity: float = GRAVITY,
                    steps: int = FLOQUET_STEPS, quiet: bool = False) -> FloquetResult:
    """Floquet analysis of the linear periodic system about the upright theta = 0.

    Near the critical frequency the multipliers approach a double +1, where they are sensitive
    (square root) to integration errors while trace(M) is not.

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m].
    frequency : float
        omega [rad/s].
    gravity : float
        g [m/s^2].
    steps : int
        Integration steps per period.
    quiet : bool
        No RuntimeWarning when not converged (the result's ``note`` still says so).

    Returns
    -------
    FloquetResult
        Monodromy matrix, multipliers [-] and exponents [1/s].
    """
    system = kapitza_system(length, amplitude, frequency, gravity, nonlinear=False)
    if not quiet:
        return linear_floquet(system, steps=steps, segments=FLOQUET_SEGMENTS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return linear_floquet(system, steps=steps, segments=FLOQUET_SEGMENTS)


def floquet_stable(result: FloquetResult) -> bool:
    """Whether the upright is (neutrally) stable: a complex pair of multipliers, trace(M)^2 < 4 det(M).

    |mu| = 1 up to the integrator's error in det M = 1.

    Parameters
    ----------
    result : FloquetResult
        :func:`kapitza_floquet`.

    Returns
    -------
    bool
        True when stable.
    """
    M = result.monodromy
    return bool(np.trace(M) ** 2 < 4.0 * np.linalg.det(M))


def floquet_slow_frequency(result: FloquetResult) -> float:
    """Slow frequency nu = |arg mu| / T of the multiplier pair exp(+-i nu T).

    Parameters
    ----------
    result : FloquetResult
        :func:`kapitza_floquet`.

    Returns
    -------
    float
        nu [rad/s]; NaN when unstable.
    """
    if not floquet_stable(result):
        return math.nan
    return float(np.max(np.abs(np.angle(result.multipliers)))) / result.period


def floquet_critical_frequency(length: float, amplitude: float, gravity: float = GRAVITY,
                               steps: int = FLOQUET_STEPS) -> float:
    """Pivot frequency where trace(M) = 2 (a double multiplier +1), by brentq.

    The bracket is 0.5 to 2 times the averaging estimate (it holds for A / l < 0.454).

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m], with 1e-5 <= A / l < 0.454.
    gravity : float
        g [m/s^2].
    steps : int
        Integration steps per period.

    Returns
    -------
    float
        omega_c [rad/s].

    Raises
    ------
    InputError
        For inputs out of range, or no sign change in the bracket.
    """
    l, A, _, g = _checked(length, amplitude, None, gravity)
    w_avg = math.sqrt(2.0 * g * l) / A

    def excess(w):
        return float(np.trace(kapitza_floquet(l, A, w, g, steps, quiet=True).monodromy)) - 2.0
    return _root(excess, 0.5 * w_avg, 2.0 * w_avg, f"{A:g}")


# ---------------------------------------------------------------- the side-by-side result
def _complex_list(values) -> list[dict]:
    return [{"re": float(z.real), "im": float(z.imag)} for z in np.asarray(values, dtype=complex)]


def _num(x):
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class KapitzaCritical:
    """Critical pivot frequencies by each method.

    Attributes
    ----------
    averaging : float
        Classical second-order averaging, sqrt(2 g l) / A [rad/s].
    chronological_third_order : float
        det(L1 + L2 + L3) = 0 from the cosine origin [rad/s].
    floquet : float
        trace(M) = 2 [rad/s].
    mathieu : float
        The exact boundary a = a0(q) [rad/s].
    chronological_third_order_sine_origin : float
        The third-order series from the sine origin [rad/s] (NaN: not computed).
    """

    averaging: float
    chronological_third_order: float
    floquet: float
    mathieu: float
    chronological_third_order_sine_origin: float = math.nan

    def as_dict(self) -> dict:
        return {"averaging": self.averaging, "chronological_third_order": self.chronological_third_order,
                "chronological_third_order_sine_origin": self.chronological_third_order_sine_origin,
                "floquet": self.floquet, "mathieu": self.mathieu}


@dataclass(frozen=True)
class KapitzaPoint:
    """The four methods at one pivot frequency.

    Attributes
    ----------
    frequency : float
        omega [rad/s].
    mathieu_a, mathieu_q : float
        Mathieu parameters a, q [-].
    mathieu_a0 : float
        a0(q) [-]: stable for a > a0.
    averaging_stiffness : float
        A^2 omega^2 / (2 l^2) [1/s^2].
    averaging_eigenvalues : numpy.ndarray
        +-sqrt(g/l - k) [1/s].
    chronological_matrix : numpy.ndarray
        L1 + L2 + L3, (2, 2) [entries 1/s, 1/s^2].
    chronological_eigenvalues : numpy.ndarray
        Its eigenvalues [1/s].
    floquet : FloquetResult
        :func:`kapitza_floquet`.
    stable : dict
        Method -> bool.
    slow_frequency : dict
        Method -> nu [rad/s] or NaN.
    """

    frequency: float                       # omega [rad/s]
    mathieu_a: float
    mathieu_q: float
    mathieu_a0: float
    averaging_stiffness: float             # A^2 omega^2 / (2 l^2) [1/s^2]
    averaging_eigenvalues: np.ndarray      # +-sqrt(g/l - k) [1/s]
    chronological_matrix: np.ndarray       # L1 + L2 + L3
    chronological_eigenvalues: np.ndarray
    floquet: FloquetResult
    stable: dict = field(default_factory=dict)          # method -> bool
    slow_frequency: dict = field(default_factory=dict)  # method -> nu [rad/s] or NaN


@dataclass(frozen=True)
class KapitzaResult:
    """Kapitza pendulum analysis: critical frequencies and, optionally, one pivot frequency.

    Attributes
    ----------
    length : float
        l [m].
    amplitude : float
        A [m].
    gravity : float
        g [m/s^2].
    critical : KapitzaCritical
        Critical frequencies by every method.
    point : KapitzaPoint or None
        The methods at the requested frequency (None: none requested).
    floquet_steps : int
        Integration steps per period of the Floquet analyses.

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
       Sec. 4.1.
    """
    length: float
    amplitude: float
    gravity: float
    critical: KapitzaCritical
    point: KapitzaPoint | None = None
    floquet_steps: int = FLOQUET_STEPS

    def as_dict(self) -> dict:
        """JSON-ready dict (finite floats, bools, lists; NaN as None)."""
        l, A, g = self.length, self.amplitude, self.gravity
        c = self.critical
        out = {
            "system": {"length_m": l, "amplitude_m": A, "gravity_m_s2": g, "amplitude_over_length": A / l,
                       "mathieu_q": 2.0 * A / l, "natural_rate_rad_s": math.sqrt(g / l),
                       "linearized": "theta'' = ((g + A w^2 cos w t) / l) theta, theta from the upright"},
            "critical_frequency": c.as_dict(),
            "critical_pivot_speed": {k: A * v for k, v in c.as_dict().items()},
            "relative_to_mathieu": {k: v / c.mathieu - 1.0 for k, v in c.as_dict().items() if k != "mathieu"},
            "units": {"critical_frequency": "rad/s", "critical_pivot_speed": "m/s (A omega)"},
            "floquet_steps_per_period": self.floquet_steps,
        }
        p = self.point
        if p is None:
            return out
        fl = p.floquet
        nu = p.slow_frequency
        out.update({
            "frequency": p.frequency,
            "mathieu": {"a": p.mathieu_a, "q": p.mathieu_q, "a0": p.mathieu_a0},
            "stable": dict(p.stable),
            "stiffness": {"vibrational_averaging": p.averaging_stiffness,
                          "net_averaging": p.averaging_stiffness - g / l,
                          "net_chronological_third_order": float(-p.chronological_matrix[0, 1]
                                                                 * p.chronological_matrix[1, 0])},
            "averaging": {"eigenvalues": _complex_list(p.averaging_eigenvalues)},
            "chronological_third_order": {"matrix": p.chronological_matrix.tolist(),
                                          "eigenvalues": _complex_list(p.chronological_eigenvalues)},
            "floquet": {"multipliers": _complex_list(fl.multipliers), "exponents": _complex_list(fl.exponents),
                        "period_s": fl.period, "steps": fl.steps, "converged": fl.converged, "change": fl.change,
                        "det_monodromy": float(np.linalg.det(fl.monodromy)),
                        "growth_rate": float(np.max(fl.exponents.real)), "note": fl.note},
            "multipliers": _complex_list(fl.multipliers),
            "exponents": _complex_list(fl.exponents),
            "slow_frequency": {k: _num(v) for k, v in nu.items()},
            "frequency_ratio": _num(p.frequency / nu["floquet"]) if math.isfinite(nu["floquet"]) else None,
            "frequency_over_critical": p.frequency / c.floquet,
            "frequency_over_natural": p.frequency / math.sqrt(g / l),
        })
        out["units"].update({"frequency": "rad/s", "slow_frequency": "rad/s", "stiffness": "1/s^2",
                             "exponents": "1/s", "frequency_ratio": "omega / nu_floquet"})
        return out


def kapitza_analysis(length: float, amplitude: float, frequency: float | None = None, gravity: float = GRAVITY,
                     steps: int = FLOQUET_STEPS) -> KapitzaResult:
    """The Kapitza pendulum by every method: critical frequencies, and verdicts at one frequency.

    Classical averaging, the chronological series, Floquet and the exact Mathieu boundary (module
    docstring); at ``frequency`` each method's verdict, eigenvalues / multipliers and slow frequency.

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m], with 1e-5 <= A / l < 0.454.
    frequency : float, optional
        omega [rad/s].
    gravity : float
        g [m/s^2].
    steps : int
        Integration steps per period of the Floquet analyses.

    Returns
    -------
    KapitzaResult
        The analysis.

    Raises
    ------
    InputError
        For a length, amplitude, frequency or gravity out of range (a frequency so low that the
        pendulum falls by more than e^50 within one period included).

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
       Sec. 4.1, eqs 4.3-4.4.
    """
    l, A, w, g = _checked(length, amplitude, frequency, gravity)
    critical = KapitzaCritical(averaging=averaging_critical_frequency(l, A, g),
                               chronological_third_order=chronological_critical_frequency(l, A, g),
                               chronological_third_order_sine_origin=chronological_critical_frequency(
                                   l, A, g, phase=math.pi / 2),
                               floquet=floquet_critical_frequency(l, A, g, steps),
                               mathieu=mathieu_critical_frequency(l, A, g))
    point = None
    if w is not None:
        a, q = mathieu_parameters(l, A, w, g)
        k = averaged_stiffness(l, A, w)
        avg_eig = np.array([1.0, -1.0]) * np.sqrt(complex(g / l - k))
        C = chronological_matrix(l, A, w, g)
        C_eig = np.linalg.eigvals(C)
        fl = kapitza_floquet(l, A, w, g, steps, quiet=True)       # non-convergence goes to fl.note
        chrono_nu = float(np.max(np.abs(C_eig.imag))) if _averaged_stable(C_eig, C) else math.nan
        point = KapitzaPoint(
            frequency=w, mathieu_a=a, mathieu_q=q, mathieu_a0=float(mathieu_a(0, q)),
            averaging_stiffness=k, averaging_eigenvalues=avg_eig, chronological_matrix=C,
            chronological_eigenvalues=C_eig, floquet=fl,
            stable={"averaging": bool(A * w > math.sqrt(2.0 * g * l)),
                    "chronological_third_order": _averaged_stable(C_eig, C),
                    "floquet": floquet_stable(fl), "mathieu": mathieu_stable(l, A, w, g)},
            slow_frequency={"averaging": averaged_slow_frequency(l, A, w, g), "chronological_third_order": chrono_nu,
                            "floquet": floquet_slow_frequency(fl)})
    return KapitzaResult(l, A, g, critical, point, steps)


def kapitza_report(length: float, amplitude: float, frequency: float | None = None, gravity: float = GRAVITY,
                   steps: int = FLOQUET_STEPS) -> dict:
    """:func:`kapitza_analysis` as a JSON-ready dict (finite floats, bools, lists; NaN as None).

    Parameters
    ----------
    length : float
        l [m].
    amplitude : float
        A [m].
    frequency : float, optional
        omega [rad/s].
    gravity : float
        g [m/s^2].
    steps : int
        Integration steps per period of the Floquet analyses.

    Returns
    -------
    dict
        ``KapitzaResult.as_dict()``.

    Raises
    ------
    InputError
        As :func:`kapitza_analysis`.
    """
    return kapitza_analysis(length, amplitude, frequency, gravity, steps).as_dict()
