"""Vibrational-stabilization diagnostics of seed 001 from a simulated disturbance response:
the speed derivative M_Vx over the wingbeat, the synchronization of the oscillatory body speed
Delta V_x with the stroke, and the first-cycle budget of restoring pitching moments (seed 001
Figs 3, 6E-F and 7).

Notation (seed 001 Sec. "Physics of vibrational stabilization" and eqs 6, 8-10). The derivatives
are the Jacobian entries per unit pitch inertia at hover (DESIGN.md conventions): M_u, M_w
[1/(m s)], M_q [1/s], so a moment is M = I_y * (per-inertia term) [N m].

* M_Vx(t) = M_u(t) cos theta0 + M_w(t) sin theta0 [1/(m s)], theta0 = 0 at hover (body axes),
  split exactly into its cycle mean M_Vx_bar and the zero-mean Delta M_Vx (the derivative is
  periodic); likewise M_q = M_q_bar + Delta M_q.
* The response is taken as the deviation of the disturbed run from the undisturbed one started
  at the same reference state (default: ``baseline_run`` of restoring_budget, ``baseline=True``
  of flyer_budgets), so that every term is caused by the disturbance and scales with it; without
  one the raw state is used (seed 001 starts from rest at hover, so its V_x and q then also hold
  the body's own wingbeat oscillation and its start-up from rest).
* ``speed``: "horizontal" (default; seed 001's V_x and the dataset's own variable) is the
  horizontal speed V_x = u cos theta + w sin theta with the instantaneous theta; "body" is
  u cos theta0 + w sin theta0, the V_x of the linearization (seed 001 Materials and Methods,
  derivation of eq. 6), for which M_Vx V_x + M_Vz V_z is exactly the model's M_u u + M_w w. They
  differ by about (theta - theta0) w: after a pitch disturbance the body's own heave oscillation
  (w at 2 f) shows up in the horizontal speed (for the hawkmoth in phase with Delta M_Vx, and
  most of its band-passed Delta V_x), although the model applies no moment for it (compare the
  ``velocity_total`` term).
* V_x = V_x_bar + Delta V_x and q = q_bar + Delta q by ``split``:
  - "bandpass" (default, what seed 001 does: "an eighth-order Butterworth filter whose passband
    is between 1.5 and 2.5 the flapping frequency"): Delta = the zero-phase band-pass of
    flapdyn.analysis.signals (order 8, padding by odd reflection at t = 0), bar = signal - Delta.
    A 1-f-wide band cannot resolve a single period: over the first cycle the filtered Delta is
    smeared, and the within-cycle ramp of a response that starts at t = 0 is left in bar.
  - "cycle_mean": bar = the mean over the wingbeat (per-cycle window; over the first cycle its mean
    over [0, T]), so over the first cycle the budget splits exactly: total = averaged +
    vibrational, cross terms zero. The ramp of the response within the first cycle then counts as
    oscillatory; for a pitch disturbance (u' = -g theta0 at first) and ``speed="body"`` this gives
    a vibrational stiffness close to -k_theta T^2 of eq. 6 -- the mechanism of eq. 6 acting over
    one cycle (tested for the hawkmoth to 10 %).
  - "running_mean": bar = the one-period running mean (centred, shifted inward at the ends).

The first-cycle budget (seed 001 Fig. 7). For a per-inertia term p(t) [1/s^2] its first-cycle
mean is <p> = (1/T) int_0^T p dt (trapezoid rule on the simulation grid), the moment it stands for
is I_y <p> [N m], and the value reported is

    value = <p> / (I_y / T^2) * I_y / delta = <p> T^2 / delta      [dimensionless]

where delta is the signed, nondimensional size of the disturbance: theta0 [rad], q0 T [rad],
u0 / (R / T) or w0 / (R / T) (R the wing length; R / T the speed scale of seed 001 Figs 2-3),
for the component named by ``normalize_by`` (default: the one of largest nondimensional size).
Dividing by the signed disturbance makes a negative value a moment opposing the disturbance
(restoring, for theta and q disturbances), whatever the disturbance's sign. Terms:

    averaged stiffness    p = M_Vx_bar * V_x_bar(t)
    vibrational stiffness p = Delta M_Vx(t) * Delta V_x(t)
    stiffness cross       p = M_Vx_bar * Delta V_x(t) + Delta M_Vx(t) * V_x_bar(t)
    total stiffness       p = M_Vx(t) * V_x(t)        (= the sum of the three)
    averaged damping      p = M_q_bar * q_bar(t)
    vibrational damping   p = Delta M_q(t) * Delta q(t)
    damping cross, total damping: likewise with q
    velocity total        p = M_u(t) u(t) + M_w(t) w(t): the model's speed-dependent moment
    aerodynamic total     p = (M(t) - M_baseline(t)) / I_y: the whole first-cycle aerodynamic
                          moment of the disturbance, for scale
    (u, w, q, V_x, M above are deviations from the baseline run when there is one)

Also reported: k_theta of seed 001 eq. 6 from the dataset's M_Vx(t) (time origin t = 0 of the
simulation), which vanishes when M_Vx is constant, and the synchronization of Delta V_x with
Delta M_Vx and with the stroke position (``tip_arm``, the x-arm of the wing-tip quarter chord to
the centre of mass) over the first ``sync_cycles`` cycles. Delta V_x (2 f) and the arm (1 f) are
orthogonal over whole cycles, so their plain correlation is near zero; the pattern of seed 001
Fig. 6 (a)-(f) (downstroke: Delta V_x opposite to the arm; upstroke: same sign) is a correlation
with the *signed arm* -sign(phi') * Delta arm, +1 for the seed's pitch-up case, -1 for pitch-down.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from flapdyn.analysis import signals
from flapdyn.errors import InputError

SPLITS = ("bandpass", "cycle_mean", "running_mean")
COMPONENTS = ("u", "w", "q", "theta")
DEFAULT_CYCLES = 6           # long enough for the band-pass (3 periods of padding) and its far end
SPEEDS = ("horizontal", "body")

TERMS = ("averaged_stiffness", "vibrational_stiffness", "stiffness_cross", "total_stiffness",
         "averaged_damping", "vibrational_damping", "damping_cross", "total_damping", "velocity_total",
         "aerodynamic_total")


@dataclass(frozen=True)
class DerivativeCycle:
    """M_Vx and M_q over one wingbeat, and k_theta of seed 001 eq. 6.

    Dimensional values are per unit pitch inertia; the nondimensional forms scale M_Vx by
    1/(R T) (as seed 001 Fig. 3) and M_q by 1/T.

    Attributes
    ----------
    hover_pitch_rad : float
        theta0 of M_Vx = M_u cos theta0 + M_w sin theta0 [rad].
    M_Vx_mean : float
        Cycle mean of M_Vx [1/(m s)].
    M_Vx_osc_amplitude : float
        Half peak-to-peak of Delta M_Vx [1/(m s)].
    M_Vx_osc_rms : float
        rms of Delta M_Vx [1/(m s)].
    M_q_mean : float
        Cycle mean of M_q [1/s].
    M_q_osc_amplitude : float
        Half peak-to-peak of Delta M_q [1/s].
    M_q_osc_rms : float
        rms of Delta M_q [1/s].
    M_Vx_mean_RT, M_Vx_osc_amplitude_RT : float
        The M_Vx values times R T [-].
    M_q_mean_T, M_q_osc_amplitude_T : float
        The M_q values times T [-].
    k_theta : float
        Vibrational pitch stiffness of seed 001 eq. 6 [1/s^2].
    k_theta_T2 : float
        k_theta T^2 [-].
    units : dict
        Field -> unit.

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Eq. 6, Fig. 3.
    """

    hover_pitch_rad: float
    M_Vx_mean: float
    M_Vx_osc_amplitude: float
    M_Vx_osc_rms: float
    M_q_mean: float
    M_q_osc_amplitude: float
    M_q_osc_rms: float
    M_Vx_mean_RT: float
    M_Vx_osc_amplitude_RT: float
    M_q_mean_T: float
    M_q_osc_amplitude_T: float
    k_theta: float
    k_theta_T2: float
    units: dict = field(default_factory=lambda: {
        "M_Vx": "1/(m s) (per unit pitch inertia)", "M_q": "1/s", "M_Vx_*_RT": "M_Vx * R * T",
        "M_q_*_T": "M_q * T", "k_theta": "1/s^2", "k_theta_T2": "k_theta * T^2"})


@dataclass(frozen=True)
class Synchronization:
    """Delta V_x against Delta M_Vx and the stroke over the first wingbeats (seed 001 Fig. 6).

    Attributes
    ----------
    cycles : int
        Wingbeats compared.
    corr_dV_dM : float
        Pearson correlation of Delta V_x with Delta M_Vx [-].
    phase_lag_dV_dM_deg : float
        How far the 2 f harmonic of Delta V_x lags that of Delta M_Vx [deg of the 2 f oscillation,
        (-180, 180]; 0 in phase, 180 anti-phase].
    corr_dV_arm : float
        Correlation of Delta V_x with the stroke position (tip arm) [-].
    corr_dV_signed_arm : float
        Correlation with the signed arm -sign(phi') Delta arm [-].
    phase_lag_dV_signed_arm_deg : float
        Lag of Delta V_x's 2 f harmonic behind the signed arm's [deg].
    time_lag_dV_signed_arm_s : float
        The same as a time [s].
    restoring_fraction : float
        Share of the window in which Delta M_Vx Delta V_x opposes the disturbance [-].

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Fig. 6.
    """

    cycles: int
    corr_dV_dM: float
    phase_lag_dV_dM_deg: float
    corr_dV_arm: float
    corr_dV_signed_arm: float
    phase_lag_dV_signed_arm_deg: float
    time_lag_dV_signed_arm_s: float
    restoring_fraction: float


@dataclass(frozen=True)
class RestoringBudget:
    """First-cycle restoring-moment budget of one disturbance (module docstring; seed 001 Fig. 7).

    Attributes
    ----------
    flyer : str
        Flyer name.
    disturbance : dict
        The disturbance (u0, w0 [m/s], q0 [deg/s], theta0 [deg], as named by its keys).
    normalize_by : str
        Component that sets delta ("u", "w", "q" or "theta").
    delta : float
        Signed nondimensional size of the disturbance [-].
    delta_text : str
        How delta was formed.
    split : str
        "bandpass", "cycle_mean" or "running_mean".
    split_method : str
        The split in words.
    speed : str
        "horizontal" or "body".
    baseline : str
        What was subtracted (the undisturbed run, or nothing).
    about : str
        Where the disturbance was added ("hover" or "orbit").
    window_s : tuple of float
        The first-cycle window [s].
    period_s : float
        Wingbeat period T [s].
    pitch_inertia_kg_m2 : float
        I_y [kg m^2].
    terms : dict
        Term name -> normalized value <p> T^2 / delta [-] (negative: restoring).
    moments_N_m : dict
        Term name -> I_y <p> [N m].
    derivatives : DerivativeCycle
        M_Vx and M_q over the wingbeat.
    synchronization : Synchronization
        Delta V_x against Delta M_Vx and the stroke.
    notes : tuple of str
        Caveats in plain words.

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Figs 3, 6E-F and 7; eq. 6.
    """

    flyer: str
    disturbance: dict
    normalize_by: str
    delta: float
    delta_text: str
    split: str
    split_method: str
    speed: str
    baseline: str
    about: str
    window_s: tuple[float, float]
    period_s: float
    pitch_inertia_kg_m2: float
    terms: dict
    moments_N_m: dict
    derivatives: DerivativeCycle
    synchronization: Synchronization
    notes: tuple[str, ...] = ()

    def as_dict(self) -> dict:
        d = asdict(self)
        d["window_s"] = list(self.window_s)
        d["notes"] = list(self.notes)
        d["restoring"] = {k: bool(v < 0) for k, v in self.terms.items()}
        d["normalization"] = ("terms = <p> T^2 / delta: the first-cycle mean of the per-inertia moment term p "
                              "[1/s^2] (moment I_y p) divided by I_y / T^2 and by the signed nondimensional "
                              f"disturbance delta = {self.delta_text}; negative = opposes the disturbance")
        d["units"] = {"terms": "dimensionless", "moments_N_m": "N m", "delta": "dimensionless",
                      "disturbance": "m/s, m/s, deg/s, deg", "window_s": "s", "period_s": "s",
                      "pitch_inertia_kg_m2": "kg m^2"}
        return d


# ---------------------------------------------------------------- pieces

def speed_derivative(ds, theta0: float = 0.0) -> np.ndarray:
    """M_Vx(t) = M_u cos theta0 + M_w sin theta0 on a simulation's time grid.

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`~flapdyn.studies.simulation.simulate_flyer` Dataset (with M_u, M_w).
    theta0 : float
        Hover pitch angle [rad].

    Returns
    -------
    numpy.ndarray
        M_Vx [1/(m s)].
    """
    return ds["M_u"].values * math.cos(theta0) + ds["M_w"].values * math.sin(theta0)


def _first_cycle(t, T, cycles=1):
    """Mask of the samples in [t[0], t[0] + cycles T] (the closing sample included)."""
    return t - t[0] <= cycles * T * (1 + 1e-9)


def _mean(t, x, sel):
    ts = t[sel]
    return float(np.trapezoid(x[..., sel], ts, axis=-1) / (ts[-1] - ts[0]))


def k_theta_eq6(t, m_vx, period: float, gravity: float = 9.81) -> float:
    """Vibrational pitch stiffness k_theta = (g / 2T) int_0^T [M_Vx(t) t - int_0^t M_Vx] dt (seed 001 eq. 6).

    Trapezoid rule, time origin at the first sample; zero when M_Vx is constant.

    Parameters
    ----------
    t : array_like
        Sample times over one period [s].
    m_vx : array_like
        M_Vx at those times [1/(m s)].
    period : float
        T [s].
    gravity : float
        g [m/s^2].

    Returns
    -------
    float
        k_theta [1/s^2].

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Eq. 6.
    """
    t = np.asarray(t, dtype=float) - t[0]
    m = np.asarray(m_vx, dtype=float)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(t) * (m[1:] + m[:-1]))])
    return gravity / (2 * period) * float(np.trapezoid(m * t - cum, t))


def derivative_cycle(ds, wing_length: float, theta0: float = 0.0, gravity: float = 9.81) -> DerivativeCycle:
    """M_Vx and M_q over the first wingbeat of a simulation (see :class:`DerivativeCycle`).

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`~flapdyn.studies.simulation.simulate_flyer` Dataset.
    wing_length : float
        R [m].
    theta0 : float
        Hover pitch angle [rad].
    gravity : float
        g [m/s^2].

    Returns
    -------
    DerivativeCycle
        Means, oscillation sizes and k_theta.
    """
    t = ds["time"].values
    T = float(ds.attrs["period_s"])
    sel = _first_cycle(t, T)
    mvx = speed_derivative(ds, theta0)
    mq = ds["M_q"].values
    out = {}
    for name, v in (("M_Vx", mvx), ("M_q", mq)):
        mean = _mean(t, v, sel)
        osc = v[sel] - mean
        out[name] = (mean, 0.5 * float(osc.max() - osc.min()), math.sqrt(_mean(t, (v - mean) ** 2, sel)))
    k = k_theta_eq6(t[sel], mvx[sel], T, gravity)
    R = wing_length
    return DerivativeCycle(theta0, *out["M_Vx"], *out["M_q"], out["M_Vx"][0] * R * T, out["M_Vx"][1] * R * T,
                           out["M_q"][0] * T, out["M_q"][1] * T, k, k * T * T)


def _split(t, x, T, split: str, first):
    """Split of x; ``first`` marks the first-cycle window [0, T] (its end sample included)."""
    if split == "bandpass":
        return signals.bandpass_split(t, x, 1.0 / T)
    if split == "running_mean":
        return signals.cycle_mean_split(t, x, T, "running")
    slow = signals.per_cycle_mean(t, x, T)
    slow[first] = _mean(t, x, first)      # the sample at t = T closes the first cycle's window
    return signals.Split(t, slow, x - slow, "cycle mean (per cycle)")


def _delta(d, normalize_by, T, R):
    """(component, signed nondimensional size, text)."""
    scale = {"u": T / R, "w": T / R, "q": T, "theta": 1.0}
    nd = {c: float(d[i]) * scale[c] for i, c in enumerate(COMPONENTS)}
    if normalize_by is None:
        normalize_by = max(COMPONENTS, key=lambda c: abs(nd[c]))
    if normalize_by not in COMPONENTS:
        raise InputError("normalize_by", normalize_by, f"allowed: {', '.join(COMPONENTS)}")
    delta = nd[normalize_by]
    if delta == 0 or not math.isfinite(delta):
        raise InputError("disturbance", {c: float(d[i]) for i, c in enumerate(COMPONENTS)},
                         f"the budget is normalized by the disturbance: {normalize_by}0 must be nonzero")
    text = {"u": "u0 T / R", "w": "w0 T / R", "q": "q0 T [rad]", "theta": "theta0 [rad]"}[normalize_by]
    return normalize_by, delta, f"{text} = {delta:.6g}"


def _corr(a, b):
    sa, sb = np.std(a), np.std(b)
    if sa == 0 or sb == 0:
        return math.nan
    return float(np.mean((a - a.mean()) * (b - b.mean())) / (sa * sb))


def _lag_deg(t, x, ref, f2, cycles):
    a = signals.harmonic(t, x, f2, start=t[0], cycles=2 * cycles)
    b = signals.harmonic(t, ref, f2, start=t[0], cycles=2 * cycles)
    if a == 0 or b == 0:
        return math.nan
    lag = (math.degrees(np.angle(b) - np.angle(a)) + 180.0) % 360.0 - 180.0
    return 180.0 if lag == -180.0 else float(lag)


# ---------------------------------------------------------------- budget from a dataset

def restoring_budget(ds, run: int = 0, *, baseline_run: int | None = None, split: str = "bandpass",
                     speed: str = "horizontal", normalize_by: str | None = None, wing_length: float | None = None,
                     theta0: float = 0.0, sync_cycles: int = 2, gravity: float = 9.81) -> RestoringBudget:
    """First-cycle restoring-moment budget of one run of a simulation (module docstring).

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`~flapdyn.studies.simulation.simulate_flyer` Dataset.
    run : int
        Index of the disturbed run.
    baseline_run : int, optional
        Index of an undisturbed run from the same reference state to subtract (None: use the raw
        state).
    split : {"bandpass", "cycle_mean", "running_mean"}
        How V_x and q split into mean and oscillation.
    speed : {"horizontal", "body"}
        Which V_x.
    normalize_by : {"u", "w", "q", "theta"}, optional
        Component that sets delta; default the one of largest nondimensional size.
    wing_length : float, optional
        R [m] (default ``ds.attrs["wing_length_m"]``); scales u0, w0 and M_Vx.
    theta0 : float
        Hover pitch angle of M_Vx = M_u cos theta0 + M_w sin theta0 [rad].
    sync_cycles : int
        Wingbeats of the synchronization, >= 1.
    gravity : float
        g [m/s^2].

    Returns
    -------
    RestoringBudget
        The budget.

    Raises
    ------
    InputError
        For an unknown option, a run index out of range, a baseline run that is disturbed or the
        same run, no wing length, a zero disturbance, or fewer simulated cycles than needed.

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Fig. 7.
    """
    if split not in SPLITS:
        raise InputError("split", split, f"allowed: {', '.join(SPLITS)}")
    if speed not in SPEEDS:
        raise InputError("speed", speed, f"allowed: {', '.join(SPEEDS)}")
    R = wing_length if wing_length is not None else ds.attrs.get("wing_length_m")
    if R is None or not (R > 0):
        raise InputError("wing_length", R, "the wing length R [m] is needed (R / T scales speeds); pass it")
    R = float(R)
    t = ds["time"].values
    T = float(ds.attrs["period_s"])
    Iy = float(ds.attrs["pitch_inertia_kg_m2"])
    n_runs = ds.sizes["run"]
    for name, idx in (("run", run), ("baseline_run", baseline_run)):
        if idx is not None and not (0 <= idx < n_runs):
            raise InputError(name, idx, f"allowed: a run index in [0, {n_runs - 1}]")
    if baseline_run is not None and baseline_run == run:
        raise InputError("baseline_run", baseline_run, "must differ from run")
    if not (isinstance(sync_cycles, (int, np.integer)) and not isinstance(sync_cycles, bool) and sync_cycles >= 1):
        raise InputError("sync_cycles", sync_cycles, "allowed: an integer >= 1")
    d = ds["disturbance"].values[run]
    if baseline_run is not None and np.any(ds["disturbance"].values[baseline_run] != 0):
        raise InputError("baseline_run", baseline_run, "the baseline run must be undisturbed (zero disturbance)")
    comp, delta, delta_text = _delta(d, normalize_by, T, R)

    names = ("V_x", "u", "w", "q", "M")
    x = {n: ds[n].values[run] for n in names}
    if baseline_run is not None:
        x = {n: v - ds[n].values[baseline_run] for n, v in x.items()}
    if speed == "body":
        x["V_x"] = x["u"] * math.cos(theta0) + x["w"] * math.sin(theta0)
    finite = np.all(np.isfinite(np.stack(list(x.values()))), axis=0)
    n_ok = len(t) if finite.all() else int(np.argmin(finite))
    need = sync_cycles * T
    if t[-1] - t[0] < need * (1 - 1e-9):
        raise InputError("cycles", int(round((t[-1] - t[0]) / T)),
                         f"the synchronization needs at least sync_cycles = {sync_cycles} simulated wingbeats")
    if n_ok < 2 or t[n_ok - 1] - t[0] < need * (1 - 1e-9):
        raise InputError("disturbance", {c: float(v) for c, v in zip(COMPONENTS, d)},
                         f"the run left its limits at t = {t[max(n_ok - 1, 0)]:.4g} s, before the {need:.4g} s "
                         "the budget and synchronization need")
    tt = t[:n_ok]
    x = {n: v[:n_ok] for n, v in x.items()}
    mu, mw, mq = (ds[n].values[:n_ok] for n in ("M_u", "M_w", "M_q"))
    mvx = mu * math.cos(theta0) + mw * math.sin(theta0)
    first = _first_cycle(tt, T)
    mvx_bar, mq_bar = _mean(tt, mvx, first), _mean(tt, mq, first)
    dmvx, dmq = mvx - mvx_bar, mq - mq_bar

    sv = _split(tt, x["V_x"], T, split, first)
    sq = _split(tt, x["q"], T, split, first)
    p = {
        "averaged_stiffness": mvx_bar * sv.slow,
        "vibrational_stiffness": dmvx * sv.oscillatory,
        "stiffness_cross": mvx_bar * sv.oscillatory + dmvx * sv.slow,
        "total_stiffness": mvx * x["V_x"],
        "averaged_damping": mq_bar * sq.slow,
        "vibrational_damping": dmq * sq.oscillatory,
        "damping_cross": mq_bar * sq.oscillatory + dmq * sq.slow,
        "total_damping": mq * x["q"],
        "velocity_total": mu * x["u"] + mw * x["w"],
        "aerodynamic_total": x["M"] / Iy,
    }
    means = {k: _mean(tt, v, first) for k, v in p.items()}
    terms = {k: v * T * T / delta for k, v in means.items()}
    moments = {k: Iy * v for k, v in means.items()}
    sync = _synchronization(ds, tt, sv.oscillatory, dmvx, delta, T, sync_cycles)

    notes = []
    if split == "bandpass":
        notes.append("band-pass split: over the first cycle the filtered Delta V_x and Delta q are smeared by the "
                     "filter's 1-f bandwidth and the odd reflection at t = 0; compare split='cycle_mean'")
    if speed == "horizontal":
        notes.append("horizontal V_x = u cos theta + w sin theta carries (theta - theta0) w, the body's heave "
                     "oscillation, on which the model's moment does not depend; compare speed='body' and "
                     "velocity_total")
    if ds.attrs.get("about") == "orbit":
        notes.append("M_u, M_w, M_q are the derivatives at hover, used along the periodic orbit")
    disturbance = {"u0_m_s": float(d[0]), "w0_m_s": float(d[1]), "q0_deg_s": math.degrees(d[2]),
                   "theta0_deg": math.degrees(d[3])}
    return RestoringBudget(
        flyer=str(ds.attrs.get("flyer", "")), disturbance=disturbance, normalize_by=comp, delta=float(delta),
        delta_text=delta_text, split=split, split_method=sv.method, speed=speed,
        baseline="undisturbed run subtracted" if baseline_run is not None else "none (raw state)",
        about=str(ds.attrs.get("about", "")), window_s=(float(tt[first][0]), float(tt[first][-1])), period_s=T,
        pitch_inertia_kg_m2=Iy, terms=terms, moments_N_m=moments,
        derivatives=derivative_cycle(ds, R, theta0, gravity), synchronization=sync, notes=tuple(notes))


def _synchronization(ds, t, dv, dmvx, delta, T, cycles) -> Synchronization:
    w = _first_cycle(t, T, cycles)
    ts, dv, dm = t[w], dv[w], dmvx[w]
    arm = ds["tip_arm"].values[:len(t)][w]
    darm = arm - np.trapezoid(arm, ts) / (ts[-1] - ts[0])
    phi = ds["phi"].values[:len(t)]
    signed_arm = -np.sign(np.gradient(phi, t))[w] * darm
    restoring = np.trapezoid((np.sign(dm * dv) == -math.copysign(1.0, delta)).astype(float), ts) / (ts[-1] - ts[0])
    f2 = 2.0 / T
    lag_arm = _lag_deg(ts, dv, signed_arm, f2, cycles)
    return Synchronization(int(cycles), _corr(dv, dm), _lag_deg(ts, dv, dm, f2, cycles), _corr(dv, darm),
                           _corr(dv, signed_arm), lag_arm, lag_arm / 360.0 / f2, float(restoring))


# ---------------------------------------------------------------- from a flyer

FIG7_DISTURBANCES = {"theta0 = -5 deg": (0.0, 0.0, 0.0, -5.0), "q0 = -60 deg/s": (0.0, 0.0, -60.0, 0.0)}


def simulate_for_budget(model, disturbances, *, cycles: int = DEFAULT_CYCLES, about: str = "hover",
                        baseline: bool = True, aero: str = "linearized", steps_per_period: int | None = None):
    """Simulate a trimmed flyer from each disturbance and, when ``baseline``, an undisturbed run last.

    Parameters
    ----------
    model : LoadModel or Flyer
        A load model of the trimmed flyer, or a flyer (its file's model).
    disturbances : array_like
        [u, w, q, theta] [m/s, m/s, rad/s, rad], shape (4,) or (B, 4).
    cycles : int
        Wingbeats.
    about : {"hover", "orbit"}
        What the disturbances are added to.
    baseline : bool
        Add an undisturbed run.
    aero : {"linearized", "full"}
        Loads form (:func:`~flapdyn.studies.simulation.simulate_flyer`).
    steps_per_period : int, optional
        Steps per wingbeat.

    Returns
    -------
    ds : xarray.Dataset
        The simulation.
    baseline_run : int or None
        Index of the undisturbed run.

    Raises
    ------
    InputError
        For disturbances that are not rows [u, w, q, theta], or as
        :func:`~flapdyn.studies.simulation.simulate_flyer`.
    """
    from flapdyn.aero.registry import as_load_model
    from flapdyn.studies.simulation import simulate_flyer

    model = as_load_model(model)

    d = np.atleast_2d(np.asarray(disturbances, dtype=float))
    if d.ndim != 2 or d.shape[1] != 4:
        raise InputError("disturbance", d.shape, "needs rows [u, w, q, theta]")
    batch = np.vstack([d, np.zeros((1, 4))]) if baseline else d
    kw = {} if steps_per_period is None else {"steps_per_period": steps_per_period}
    ds = simulate_flyer(model, batch, cycles=cycles, about=about, aero=aero, averaged=False, **kw)
    ds.attrs["wing_length_m"] = model.flyer.wing.length
    return ds, (len(d) if baseline else None)


def flyer_budgets(model, disturbances, *, cycles: int = DEFAULT_CYCLES, about: str = "hover",
                  baseline: bool = True, split: str = "bandpass", speed: str = "horizontal",
                  normalize_by: str | None = None, sync_cycles: int = 2, aero: str = "linearized",
                  steps_per_period: int | None = None) -> list[RestoringBudget]:
    """One RestoringBudget per disturbance of a trimmed flyer, simulated with an undisturbed run.

    Parameters
    ----------
    model : LoadModel or Flyer
        A load model of the trimmed flyer, or a flyer (its file's model).
    disturbances : array_like
        [u, w, q, theta] [m/s, m/s, rad/s, rad], shape (4,) or (B, 4).
    cycles : int
        Wingbeats.
    about : {"hover", "orbit"}
        What the disturbances are added to.
    baseline : bool
        Subtract an undisturbed run.
    split : {"bandpass", "cycle_mean", "running_mean"}
        How V_x and q split into mean and oscillation.
    speed : {"horizontal", "body"}
        Which V_x.
    normalize_by : {"u", "w", "q", "theta"}, optional
        Component that sets delta.
    sync_cycles : int
        Wingbeats of the synchronization.
    aero : {"linearized", "full"}
        Loads form.
    steps_per_period : int, optional
        Steps per wingbeat.

    Returns
    -------
    list of RestoringBudget
        One per disturbance.

    Raises
    ------
    InputError
        As :func:`simulate_for_budget` and :func:`restoring_budget`.

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Figs 3, 6 and 7.
    """
    from flapdyn.aero.registry import as_load_model

    model = as_load_model(model)
    if split not in SPLITS:
        raise InputError("split", split, f"allowed: {', '.join(SPLITS)}")
    if speed not in SPEEDS:
        raise InputError("speed", speed, f"allowed: {', '.join(SPEEDS)}")
    ds, base = simulate_for_budget(model, disturbances, cycles=cycles, about=about, baseline=baseline, aero=aero,
                                   steps_per_period=steps_per_period)
    n = ds.sizes["run"] - (1 if baseline else 0)
    return [restoring_budget(ds, i, baseline_run=base, split=split, speed=speed, normalize_by=normalize_by,
                             sync_cycles=sync_cycles, gravity=model.flyer.environment.gravity) for i in range(n)]
