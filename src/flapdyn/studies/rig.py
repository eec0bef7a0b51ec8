"""The seed-004 pendulum rig: equilibria from the static balances, stability by direct averaging,
second-order averaging and Floquet of the true orbit, the flapping-frequency threshold and the
propeller's verdict at every thrust (Kiani thesis Sec. 4.4; model in systems/rig.py, docs/rig.md).

Balances (gamma', theta' = 0, cycle-mean loads F_T along the thrust axis, F_N = 0, M_P = -e_T F_T):
    F_T cos(gamma_e - theta_e - delta) = (m + m_rod/2) g sin(gamma_e),   F_T e_T = m g e_g cos(theta_e).
The second is the thesis's; the first is its F_T = (m + m_rod/2) g sin(gamma_e) where the thrust
is perpendicular to the rod (gamma_e = theta_e + delta).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from flapdyn.analysis.averaging import averaged_equilibrium
from flapdyn.analysis.floquet import periodic_orbit
from flapdyn.errors import InputError
from flapdyn.models.rig import RigFile, RigGeometry
from flapdyn.models.species import load_flyer
from flapdyn.numerics.cycle_grid import CycleGrid
from flapdyn.systems.rig import flapping_drive, mechanism_model, propeller_drive, rig_system

METHODS = ("direct", "second_order", "floquet")
FREQUENCIES = tuple(np.arange(8.0, 22.01, 1.0))     # default scan [Hz]
THRUST_FRACTIONS = tuple(np.linspace(0.05, 1.3, 12))  # propeller thrusts / (m + m_rod/2) g


# ---------------------------------------------------------------- balances
def balance_equilibrium(geo: RigGeometry, thrust: float) -> tuple[float, float]:
    """Static equilibrium (gamma_e, theta_e) of the rig for a mean thrust.

    Parameters
    ----------
    geo : RigGeometry
        The rig geometry.
    thrust : float
        Mean thrust F_T [N].

    Returns
    -------
    tuple of float
        (gamma_e, theta_e) [rad].

    Raises
    ------
    InputError
        When the pitch balance has no solution (e_T F_T > m g e_g).

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
       Sec. 4.4.
    """
    ratio = thrust / geo.max_thrust
    if not 0.0 < ratio <= 1.0:
        raise InputError("thrust", thrust, f"allowed (0, {geo.max_thrust:.4g}] N: above it e_T F_T exceeds m g e_g (no pitch balance)")
    theta = math.acos(ratio)
    axis = theta + geo.thrust_inclination
    gamma = brentq(lambda g: thrust * math.cos(g - axis) - geo.pendulum_weight * math.sin(g), 0.0, axis + 0.5 * math.pi)
    return gamma, theta


def implied_offset_ratio(geo: RigGeometry, gamma: float, theta: float) -> dict:
    """e_T / e_g implied by an observed equilibrium.

    By the thesis's balances (thrust perpendicular to the rod) and by the model's (thrust along
    the axis at delta from the body).

    Parameters
    ----------
    geo : RigGeometry
        The rig geometry.
    gamma : float
        Observed pendulum angle [rad].
    theta : float
        Observed body pitch [rad].

    Returns
    -------
    dict
        ``{"thesis": ratio, "model": ratio}`` [-].
    """
    thesis = geo.body_mass * math.cos(theta) / ((geo.body_mass + 0.5 * geo.rod_mass) * math.sin(gamma))
    return {"thesis": thesis, "model": thesis * math.cos(gamma - theta - geo.thrust_inclination)}


# ---------------------------------------------------------------- systems
def mechanism_drive(rig: RigFile, frequency: float, flyer=None):
    """The mechanism's :class:`~flapdyn.systems.rig.Drive` flapping at a frequency.

    Parameters
    ----------
    rig : RigFile
        The rig.
    frequency : float
        Flapping frequency [Hz], 1 to 100.
    flyer : Flyer, optional
        The mechanism's flyer; default the rig file's (its load model).

    Returns
    -------
    Drive
        Loads about the pin, linearized in the pin velocity.

    Raises
    ------
    InputError
        If the frequency is outside [1, 100] Hz.
    """
    if isinstance(frequency, bool) or not isinstance(frequency, (int, float)) or not 1.0 <= frequency <= 100.0:
        raise InputError("flapping_frequency", frequency, "allowed [1, 100] Hz")
    flyer = flyer or load_flyer(str(rig.mechanism_flyer))
    return flapping_drive(mechanism_model(flyer, frequency, rig.geometry.thrust_offset), *rig.wing_inertia)


def flapping_rig(rig: RigFile, frequency: float, flyer=None):
    """The rig's PeriodicSystem with the mechanism flapping at a frequency.

    Parameters
    ----------
    rig : RigFile
        The rig.
    frequency : float
        Flapping frequency [Hz], 1 to 100.
    flyer : Flyer, optional
        The mechanism's flyer; default the rig file's.

    Returns
    -------
    PeriodicSystem
        State (gamma, theta, gamma', theta') [rad, rad, rad/s, rad/s], period 1/frequency.

    Raises
    ------
    InputError
        If the frequency is outside [1, 100] Hz.
    """
    return rig_system(rig.geometry, mechanism_drive(rig, frequency, flyer))


def propeller_rig(rig: RigFile, thrust: float):
    """The propeller replica of the rig at a constant thrust (time-invariant).

    Parameters
    ----------
    rig : RigFile
        The rig.
    thrust : float
        Thrust T0 [N], with a pitch balance (e_T T0 < m g e_g).

    Returns
    -------
    PeriodicSystem
        State (gamma, theta, gamma', theta') [rad, rad, rad/s, rad/s].

    Raises
    ------
    InputError
        If the thrust is not in (0, m g e_g / e_T).
    """
    geo = rig.propeller_rig_geometry
    return rig_system(geo, propeller_drive(thrust, geo, rig.propeller["disk_radius"],
                                           rig.propeller["station"]))


def mean_thrust(drive) -> float:
    """Cycle-mean thrust of a drive at rest.

    Parameters
    ----------
    drive : Drive
        A rig drive.

    Returns
    -------
    float
        Mean F_T [N].
    """
    grid = CycleGrid.build(drive.period, drive.breakpoints, 24, 2)
    return float(grid.mean(drive.table(grid.t)[0][:, 0]))


# ---------------------------------------------------------------- one point, three methods
@dataclass(frozen=True)
class RigPoint:
    """Verdicts of the rig at one operating point, per method ("direct", "second_order", "floquet").

    Attributes
    ----------
    equilibrium : dict
        Method -> (gamma, theta) [rad] (for Floquet the orbit's mean).
    growth_rate : dict
        Method -> largest real part of the eigenvalues / Floquet exponents [1/s].
    multipliers : numpy.ndarray
        Floquet multipliers of the periodic orbit [-].
    eigenvalues : numpy.ndarray
        Eigenvalues of the direct-averaged Jacobian [1/s].
    period : float
        Period [s].
    converged : dict
        Method -> whether its Newton solve converged.
    orbit_start : numpy.ndarray
        Periodic-orbit state at t = 0 [rad, rad, rad/s, rad/s].
    """

    equilibrium: dict        # method -> (gamma, theta) [rad]
    growth_rate: dict        # method -> largest real part of eigenvalues / Floquet exponents [1/s]
    multipliers: np.ndarray  # Floquet multipliers of the orbit
    eigenvalues: np.ndarray  # of the direct-averaged Jacobian [1/s]
    period: float            # [s]
    converged: dict          # method -> bool
    orbit_start: np.ndarray  # periodic-orbit state at t = 0

    @property
    def stable(self) -> dict:
        return {k: bool(v < 0.0) for k, v in self.growth_rate.items()}


def rig_point(system, start=(1.0, 1.0)) -> RigPoint:
    """Averaged equilibria and periodic orbit of a rig system, with their stability.

    Direct and second-order averaged equilibria with their eigenvalues, and the periodic orbit with
    its Floquet multipliers (flapdyn.analysis).

    Parameters
    ----------
    system : PeriodicSystem
        A rig system (:func:`flapping_rig`, :func:`propeller_rig`).
    start : tuple of float
        Newton start (gamma, theta) [rad].

    Returns
    -------
    RigPoint
        The verdicts.

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
    """
    x0 = np.array([start[0], start[1], 0.0, 0.0])
    e1 = averaged_equilibrium(system, order=1, x0=x0)
    e2 = averaged_equilibrium(system, order=2, x0=e1.x)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        orbit = periodic_orbit(system, x0=e1.x)
    eig1, eig2 = np.linalg.eigvals(e1.jacobian), np.linalg.eigvals(e2.jacobian)
    mean = orbit.mean if orbit.mean is not None else orbit.state0
    return RigPoint({"direct": tuple(e1.x[:2]), "second_order": tuple(e2.x[:2]), "floquet": tuple(mean[:2])},
                    {"direct": float(eig1.real.max()), "second_order": float(eig2.real.max()),
                     "floquet": float(orbit.exponents.real.max())},
                    orbit.multipliers, eig1, system.period,
                    {"direct": e1.converged, "second_order": e2.converged, "floquet": bool(orbit.converged)},
                    orbit.state0)


# ---------------------------------------------------------------- threshold and propeller
def growth_rate(system, method: str, start) -> float:
    """Largest real part of the eigenvalues or Floquet exponents of a rig system.

    Parameters
    ----------
    system : PeriodicSystem
        A rig system.
    method : {"direct", "second_order", "floquet"}
        Direct averaging, second-order averaging, or Floquet about the periodic orbit.
    start : tuple of float
        Newton start (gamma, theta) [rad].

    Returns
    -------
    float
        Growth rate [1/s].
    """
    e1 = averaged_equilibrium(system, order=1, x0=np.r_[start, 0.0, 0.0])
    if method == "direct":
        return float(np.linalg.eigvals(e1.jacobian).real.max())
    if method == "second_order":
        return float(np.linalg.eigvals(averaged_equilibrium(system, order=2, x0=e1.x).jacobian).real.max())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return float(periodic_orbit(system, x0=e1.x).exponents.real.max())


def _sign_changes(rate: np.ndarray) -> tuple[int | None, int | None]:
    """Indices i of the first unstable -> stable change (rate[i] >= 0 > rate[i + 1]) and of the next
    stable -> unstable change after it; None where absent."""
    stable = rate < 0.0
    onset = next((i for i in range(len(rate) - 1) if not stable[i] and stable[i + 1]), None)
    if onset is None:
        return None, None
    loss = next((i for i in range(onset + 1, len(rate) - 1) if stable[i] and not stable[i + 1]), None)
    return onset, loss


def refine_crossing(rig: RigFile, method: str, lo: float, hi: float, start, flyer=None, xtol: float = 1e-3) -> float:
    """Flapping frequency in [lo, hi] where a method's growth rate is zero (brentq).

    Parameters
    ----------
    rig : RigFile
        The rig.
    method : {"direct", "second_order", "floquet"}
        The method.
    lo, hi : float
        Bracket [Hz] with a sign change of the growth rate.
    start : tuple of float
        Newton start (gamma, theta) [rad].
    flyer : Flyer, optional
        The mechanism's flyer; default the rig file's.
    xtol : float
        Tolerance in frequency [Hz].

    Returns
    -------
    float
        The frequency [Hz].
    """
    return float(brentq(lambda f: growth_rate(flapping_rig(rig, f, flyer), method, start), lo, hi, xtol=xtol))


@dataclass(frozen=True)
class ThresholdStudy:
    """Every method over the flapping frequencies, and the propeller over its thrusts.

    Attributes
    ----------
    frequencies : numpy.ndarray
        Flapping frequencies [Hz].
    points : tuple of RigPoint
        One per frequency.
    thrust : numpy.ndarray
        Mean thrust per frequency [N].
    propeller_thrust : numpy.ndarray
        Propeller thrusts studied [N].
    propeller_points : tuple of RigPoint
        One per propeller thrust.
    bands : dict
        Method -> (stability threshold, upper edge of the stable band) [Hz], refined by brentq;
        None where absent.

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
       Sec. 4.4 (flapping vs propeller, frequency threshold).
    """
    frequencies: np.ndarray     # [Hz]
    points: tuple               # RigPoint per frequency
    thrust: np.ndarray          # mean thrust per frequency [N]
    propeller_thrust: np.ndarray
    propeller_points: tuple
    bands: dict                 # method -> (threshold, upper edge) [Hz], refined; None where absent

    def growth(self, method: str, propeller: bool = False) -> np.ndarray:
        pts = self.propeller_points if propeller else self.points
        return np.array([p.growth_rate[method] for p in pts])

    def as_dict(self, rig: RigFile) -> dict:
        geo = rig.geometry
        multipliers_ok = [bool(np.allclose(np.sort_complex(p.multipliers),
                                           np.sort_complex(np.exp(p.eigenvalues * p.period)), rtol=1e-6, atol=1e-9))
                          for p in self.propeller_points]
        return {
            "rig": rig.name, "file": rig.origin,
            "threshold_hz": {m: self.bands[m][0] for m in METHODS},
            "stable_band_upper_hz": {m: self.bands[m][1] for m in METHODS},
            "scan": {"frequency_hz": self.frequencies.tolist(), "mean_thrust_n": self.thrust.tolist(),
                     **{f"growth_rate_{m}": self.growth(m).tolist() for m in METHODS},
                     "gamma_deg": [math.degrees(p.equilibrium["floquet"][0]) for p in self.points],
                     "theta_deg": [math.degrees(p.equilibrium["floquet"][1]) for p in self.points],
                     "converged": [all(p.converged.values()) for p in self.points]},
            "propeller": {"stable": bool(any(p.stable["floquet"] for p in self.propeller_points)),
                          "thrust_n": self.propeller_thrust.tolist(),
                          "growth_rate": self.growth("floquet", propeller=True).tolist(),
                          "stable_at": [bool(p.stable["floquet"]) for p in self.propeller_points],
                          "gamma_deg": [math.degrees(p.equilibrium["direct"][0]) for p in self.propeller_points],
                          "multipliers_equal_exp_eigenvalues_T": bool(all(multipliers_ok))},
            "observations": [_observation_dict(geo, o) for o in rig.observations],
            "units": {"threshold_hz": "Hz", "growth_rate": "1/s (largest real part; < 0 stable)"},
        }


def _observation_dict(geo: RigGeometry, obs) -> dict:
    out = {"drive": obs.drive, "frequency_hz": obs.frequency, "stable": obs.stable, "note": obs.note}
    if obs.gamma is not None and obs.theta is not None:
        out["implied_e_T_over_e_g"] = implied_offset_ratio(geo, obs.gamma, obs.theta)
    return out


def threshold_study(rig: RigFile, frequencies=FREQUENCIES, thrust_fractions=THRUST_FRACTIONS) -> ThresholdStudy:
    """Stability of the rig by every method over flapping frequencies, and of the propeller replica.

    Sign changes of each method's growth rate are refined by brentq; the propeller is studied at
    thrusts given as fractions of (m + m_rod/2) g (those with a pitch balance).

    Parameters
    ----------
    rig : RigFile
        The rig.
    frequencies : sequence of float
        At least 2 increasing flapping frequencies [Hz]; default 8 to 22 Hz.
    thrust_fractions : sequence of float
        Propeller thrusts as fractions of (m + m_rod/2) g [-]; default 0.05 to 1.3.

    Returns
    -------
    ThresholdStudy
        Points, thrusts and the refined bands.

    Raises
    ------
    InputError
        If fewer than 2 increasing frequencies are given, or a frequency is outside [1, 100] Hz.

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
       Sec. 4.4.
    """
    freqs = np.asarray(frequencies, dtype=float)
    if freqs.ndim != 1 or len(freqs) < 2 or np.any(np.diff(freqs) <= 0):
        raise InputError("frequencies", list(freqs), "need >= 2 increasing flapping frequencies [Hz]")
    flyer = load_flyer(str(rig.mechanism_flyer))
    drives = [mechanism_drive(rig, f, flyer) for f in freqs]
    points = tuple(_chain([rig_system(rig.geometry, d) for d in drives]))
    bands = {}
    for method in METHODS:
        idx = _sign_changes(np.array([p.growth_rate[method] for p in points]))
        bands[method] = tuple(None if i is None else refine_crossing(rig, method, freqs[i], freqs[i + 1],
                                                                     points[i].equilibrium["direct"], flyer)
                              for i in idx)
    geo = rig.propeller_rig_geometry
    thrusts = np.array([t for t in np.asarray(thrust_fractions) * geo.pendulum_weight if t < geo.max_thrust])
    return ThresholdStudy(freqs, points, np.array([mean_thrust(d) for d in drives]), thrusts,
                          tuple(_chain([propeller_rig(rig, t) for t in thrusts])), bands)


def _chain(systems):
    """rig_point of each system, each started from the previous equilibrium (continuation)."""
    start = (0.2, 1.3)
    for s in systems:
        point = rig_point(s, start)
        start = point.equilibrium["direct"]
        yield point


# ---------------------------------------------------------------- disturbance response
def simulate_disturbance(rig: RigFile, *, frequency: float | None = None, thrust: float | None = None,
                         dtheta_deg: float = 0.0, dgamma_deg: float = 0.0, seconds: float = 10.0,
                         steps_per_period: int = 48):
    """Response of the rig to a disturbance, as a CF-1.10 xarray Dataset.

    The disturbance (dgamma, dtheta) is added at t = 0 to the periodic orbit (flapping at
    ``frequency``) or the equilibrium (propeller at ``thrust``).

    Parameters
    ----------
    rig : RigFile
        The rig.
    frequency : float, optional
        Flapping frequency [Hz]; give exactly one of ``frequency`` and ``thrust``.
    thrust : float, optional
        Propeller thrust [N].
    dtheta_deg : float
        Pitch disturbance [deg].
    dgamma_deg : float
        Pendulum-angle disturbance [deg].
    seconds : float
        Duration [s], in (0, 600].
    steps_per_period : int
        Integration steps per period.

    Returns
    -------
    xarray.Dataset
        ``gamma_deg`` and ``theta_deg`` [deg] over ``time`` [s].

    Raises
    ------
    InputError
        If not exactly one of frequency and thrust is given, or a value is out of range.
    """
    import xarray as xr

    from flapdyn.analysis.simulation import simulate

    if (frequency is None) == (thrust is None):
        raise InputError("drive", "frequency/thrust", "give exactly one of frequency [Hz] or thrust [N]")
    if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) or not 0.0 < seconds <= 600.0:
        raise InputError("seconds", seconds, "allowed (0, 600] s")
    system = flapping_rig(rig, frequency) if thrust is None else propeller_rig(rig, _checked_thrust(rig, thrust))
    point = rig_point(system)
    x0 = point.orbit_start + np.radians([dgamma_deg, dtheta_deg, 0.0, 0.0])
    run = simulate(system, x0, max(1, int(math.ceil(seconds / system.period))), steps_per_period)
    angles = np.degrees(run.x[0][:, :2])
    ds = xr.Dataset({"gamma_deg": ("time", angles[:, 0], {"long_name": "pendulum angle from the bottom", "units": "degree"}),
                     "theta_deg": ("time", angles[:, 1], {"long_name": "body pitch from the horizontal", "units": "degree"})},
                    coords={"time": ("time", run.t, {"units": "s", "standard_name": "time"})})
    ds.attrs.update({"Conventions": "CF-1.10", "title": f"flapdyn rig response: {system.name}",
                     "source": "flapdyn systems/rig.py (seed 004 rig), fixed-step RK4",
                     "rig_file": rig.origin, "disturbance_deg": [dgamma_deg, dtheta_deg],
                     "status": str(run.status[0]), "growth_rate_floquet_1_s": point.growth_rate["floquet"],
                     "stable_floquet": int(point.stable["floquet"])})
    return ds


def _checked_thrust(rig: RigFile, thrust: float) -> float:
    limit = rig.propeller_rig_geometry.max_thrust
    if isinstance(thrust, bool) or not isinstance(thrust, (int, float)) or not 0.0 < thrust < limit:
        raise InputError("thrust", thrust, f"allowed (0, {limit:.4g}) N (e_T F_T < m g e_g: a pitch balance exists)")
    return float(thrust)
