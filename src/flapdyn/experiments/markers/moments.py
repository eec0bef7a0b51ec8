"""Loads along measured kinematics and the restoring-moment budget of seed 001 Fig. 6.

- The loads: a load model (default the seed-001 refined unsteady model) of a flyer's morphology
  (default the hawkmoth with smooth rotations, hawkmoth_sun), evaluated on the measured wing
  motion (phi, eta, elevation with their derivatives) and the measured body state (u, w, q):
  the mean vertical force over whole wingbeats against the weight (seed 001: 1 +- 0.1), and the
  pitching moment about the centre of mass.
- M_Vx(t), M_q(t): the model's derivatives by complex step (aero/linearization.py) along the
  measured wing motion with the body at rest ("the wing flapping motion only V_w", seed 001
  Materials and Methods), M_Vx = M_u cos theta_m + M_w sin theta_m with theta_m the mean body
  pitch of the window.
- The budget: the first wingbeat from the first mid-downstroke at or after ``start`` (the
  perturbation), with studies/budget.py (the same code as for simulations): V_x and q split by
  the seed's band-pass (1.5-2.5 f, 8th order), averaged (M_Vx_bar V_x_bar), vibrational
  (mean of Delta M_Vx Delta V_x) and cross stiffness, and the damping split likewise, normalized
  by the disturbance, the initial pitch rate q0 T (seed 001 Fig. 6E-F; here q0 is the mean pitch
  rate over that first wingbeat: the instantaneous rate also holds the body's own wingbeat
  oscillation, +-13 rad/s for the synthetic hawkmoth), and by I_y / T^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flapdyn.aero.linearization import measured_derivative_series
from flapdyn.errors import InputError


@dataclass(frozen=True)
class MarkerMoments:
    """Loads, derivatives and restoring-moment budget along a measured motion.

    Attributes
    ----------
    X, Z : numpy.ndarray
        (n,) aerodynamic forces in body axes [N].
    M : numpy.ndarray
        (n,) pitching moment [N m].
    M_u, M_w : numpy.ndarray
        (n,) derivatives per unit pitch inertia at rest [1/(m s)].
    M_q : numpy.ndarray
        (n,) [1/s].
    theta_mean : float
        Mean pitch theta_m [rad].
    lift_to_weight : float
        Mean lift over weight [-].
    window : tuple of float
        Time window of the budget [s].
    budget : RestoringBudget
        The budget (studies/budget.py).
    dataset : xarray.Dataset
        The data it was computed from.
    """

    X: np.ndarray
    Z: np.ndarray
    M: np.ndarray
    M_u: np.ndarray
    M_w: np.ndarray
    M_q: np.ndarray
    theta_mean: float
    lift_to_weight: float
    window: tuple
    budget: object
    dataset: object

    @property
    def M_Vx(self) -> np.ndarray:
        return self.M_u * math.cos(self.theta_mean) + self.M_w * math.sin(self.theta_mean)


def marker_flyer(kin, flyer):
    """The flyer whose morphology the loads use, at the measured wingbeat frequency.

    The quasi-steady model's rotational damping scales with the frequency; the flyer's own stroke
    and pitch laws are not used.

    Parameters
    ----------
    kin : MeasuredKinematics
        The measured kinematics.
    flyer : Flyer
        The morphology flyer.

    Returns
    -------
    Flyer
        The flyer at ``kin.frequency_hz``.
    """
    return flyer.replace(kinematics=flyer.kinematics.replace(frequency=kin.frequency_hz))


def marker_moments(kin, model, start: float | None = None) -> MarkerMoments:
    """Loads, derivatives and the first-wingbeat budget of measured kinematics (module docstring).

    Parameters
    ----------
    kin : MeasuredKinematics
        The measured kinematics.
    model : LoadModel
        Load model of the morphology flyer.
    start : float, optional
        Time of the perturbation [s, from the first frame kept]; default the first frame.

    Returns
    -------
    MarkerMoments
        Loads, derivatives and budget.

    Raises
    ------
    InputError
        If fewer than two whole wingbeats follow ``start``, or the wingbeat's mean pitch rate is zero.

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Materials and Methods; Fig. 6.
    """
    ks = kin.kinematic_state()
    chi = kin.body_states()
    X, Z, M = (np.real(v) for v in model.evaluate(chi, ks))
    flyer = model.flyer
    up = X * np.sin(kin.theta) - Z * np.cos(kin.theta)
    b = kin.boundaries
    whole = (kin.t >= b[0]) & (kin.t <= b[-1])
    lift = float(np.trapezoid(up[whole], kin.t[whole]) / (kin.t[whole][-1] - kin.t[whole][0]) / flyer.weight)
    at_rest = np.stack([np.zeros_like(kin.t)] * 3 + [kin.theta], axis=-1)
    _, G = measured_derivative_series(model, at_rest, ks)
    t0 = _window_start(kin, start)
    sel = kin.t >= t0
    theta_m = float(np.mean(kin.theta[sel & (kin.t <= t0 + kin.period)]))
    ds = _budget_dataset(kin, model, X, Z, M, G, t0)
    from flapdyn.studies.budget import restoring_budget

    budget = restoring_budget(ds, 0, normalize_by="q", theta0=theta_m, gravity=flyer.environment.gravity)
    return MarkerMoments(X, Z, M, G[:, 2, 0], G[:, 2, 1], G[:, 2, 2], theta_m, lift, (t0, t0 + kin.period), budget,
                         ds)


def _window_start(kin, start) -> float:
    start = kin.t[0] if start is None else float(start)
    later = kin.boundaries[kin.boundaries >= start - 1e-12]
    frame = kin.t[1] - kin.t[0]
    if len(later) == 0 or later[0] + 2 * kin.period + 2 * frame > kin.t[-1]:
        raise InputError("--start", start, f"the budget needs two whole wingbeats after it, from a mid-downstroke; "
                         f"the record ends at {kin.t[-1]:.4g} s and the mid-downstrokes are at "
                         + ", ".join(f"{x:.4g}" for x in kin.boundaries) + " s")
    return float(kin.t[np.searchsorted(kin.t, later[0])])      # the first frame of the wingbeat


def _budget_dataset(kin, model, X, Z, M, G, t0):
    """The one-run Dataset studies/budget.restoring_budget reads, from the window's start on, on
    a grid of a whole number of samples per wingbeat (as a simulation's: the budget's windows are
    whole periods), each series interpolated by a cubic spline through the frames."""
    import xarray as xr
    from scipy.interpolate import CubicSpline

    flyer = model.flyer
    T = kin.period
    per_period = max(20, int(round(T / (kin.t[1] - kin.t[0]))))
    n = int(math.floor((kin.t[-1] - t0) / T * per_period + 1e-9))
    grid = t0 + np.arange(n + 1) * (T / per_period)
    on = lambda v: CubicSpline(kin.t, v)(grid)                                # noqa: E731
    first = grid <= t0 + T * (1 + 1e-9)
    q0 = float(np.trapezoid(on(kin.q)[first], grid[first]) / T)          # the mean pitch rate of the wingbeat
    if q0 == 0.0:
        raise InputError("--start", t0, "the mean pitch rate of the wingbeat is zero: nothing to normalize the budget by")
    run_t = ("run", "time")
    per = {"V_x": kin.V_x, "u": kin.u, "w": kin.w, "q": kin.q, "theta": kin.theta, "M": M, "X": X, "Z": Z}
    data = {k: (run_t, on(v)[None]) for k, v in per.items()}
    data.update({"M_u": ("time", on(G[:, 2, 0])), "M_w": ("time", on(G[:, 2, 1])), "M_q": ("time", on(G[:, 2, 2])),
                 "tip_arm": ("time", on(kin.tip_arm)), "phi": ("time", on(kin.angles["phi"])),
                 "disturbance": (("run", "state"), np.array([[0.0, 0.0, q0, 0.0]]))})
    return xr.Dataset(data, coords={"time": grid - t0, "state": ["u", "w", "q", "theta"]},
                      attrs={"period_s": T, "pitch_inertia_kg_m2": flyer.body.pitch_inertia,
                             "wing_length_m": flyer.wing.length, "flyer": flyer.name, "about": "markers",
                             "start_s": t0, "samples_per_period": per_period})
