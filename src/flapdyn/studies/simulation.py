"""Disturbance responses of a hovering flyer in the nonlinear time-periodic system (seed 001
Fig. 2B; seed 002 Figs 10-16), as an xarray Dataset that saves to NetCDF (CF-1.10).

The disturbance (u0, w0, q0, theta0) is added at t = 0 either to the state of the periodic orbit
at t = 0 (``about="orbit"``, the default: the undisturbed flyer then flies its own periodic
motion) or to the hover point chi = 0 (``about="hover"``, as seed 001 does; the body's wingbeat
oscillation then starts as an extra disturbance). The averaged systems Lambda_1 and
Lambda_1 + Lambda_2 are integrated from the same initial state, so their responses can be laid
over the cycle means of the full one.

Dataset layout (dims run, time, state; every variable and coordinate has ``units`` and
``long_name``; global attributes ``Conventions = "CF-1.10"``, ``history``, ``flapdyn_version``,
the trim (``trim_*``), the load model (``loads_*``) and the orbit's Floquet exponents):
    coordinates: time (time) [s]; run (run) [1]; state (state) u, w, q, theta, with their SI units
        in its ``units_per_state`` attribute; cycle (time) [1] the wingbeat of each sample
    u, w, q, theta, V_x (run, time)       body state [m/s, m/s, rad/s, rad], V_x = u cos theta + w sin theta
    X, Z, M (run, time)                   aerodynamic loads of both wings [N, N, N m]
    phi, tip_arm (time)                   stroke angle [rad]; x-arm of the wing-tip quarter chord to the CG [m]
    X_u, M_u, M_w, M_q (time)             time-varying derivatives at hover (Jacobian entries, SI)
    averaged_lambda1, averaged_lambda2 (run, time, state)   averaged-system responses
    disturbance, initial_state (run, state); reference_state, orbit_state (state)
        states along ``state`` have different units: these variables hold each state divided by
        its SI unit (``units = "1"``; the units are the state coordinate's ``units_per_state``)
    status (run) "bounded", "diverging", "diverged" or "undetermined"; status_code (run) the same
        as 0-3 with CF ``flag_values``/``flag_meanings``; reason (run) why, in plain words
    growth_rate (run) [1/s] fitted rate of the deviation (NaN where none could be fitted),
        growth_rate_note (run) over which samples, or why not; doubling_time (run) [s]
    deviation_start, deviation_peak, deviation_end (run) [1] the stroboscopic deviation (below)
    stop_time (run) [s] (the end time for runs that did not stop); stop_reason (run)

Status of a run (``classify_runs``). The deviation is the stroboscopic distance from the periodic
orbit, |(x(kT) - x*(0)) / s| with s = (U_ref, U_ref, U_ref / c, 1 rad) (``stroboscopic_deviation``);
below ``LINEAR_RANGE`` (0.2: theta within 11.5 deg, u within 0.2 U_ref) the linearization about the
orbit holds. In this order:
    diverged      the run stopped: |theta| passed ``theta_limit_deg`` or the state became non-finite;
    in the linear range at the end, and the orbit's Floquet exponents known: their leading real
                  part decides (diverging if positive, bounded if not): from there on the linear
                  theory applies, whatever transient the run shows;
    a growth rate fitted over the linear range (below): diverging if positive, bounded if not;
    bounded       the deviation came back to (or below) its starting size;
    diverging     it grew at least ``DIVERGING_FACTOR`` (2) times and was still at its peak at the
                  end (not when the orbit is Floquet-stable: that may be a transient);
    undetermined  none of these: the run is too short to tell.
The growth rate is the least-squares slope of log(deviation) against time over the longest run of
consecutive samples x(kT) in the linear range after the first third of the run (skipped while the
faster modes die out), when it spans at least three wingbeats and the slopes over its two halves
agree (within 5 % plus 0.04 / its duration in s: the fitted rate is then within a few per cent of
the slope it tends to); otherwise the note says why there is none.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import asdict, dataclass

import numpy as np

from flapdyn.aero.linearization import derivative_series
from flapdyn.aero.loads import map_kinematics
from flapdyn.aero.registry import as_load_model
from flapdyn.analysis.averaging import averaging_terms
from flapdyn.analysis.floquet import periodic_orbit
from flapdyn.analysis.simulation import SIM_STEPS_PER_PERIOD, Trajectories, simulate, simulate_adaptive
from flapdyn.errors import InputError
from flapdyn.systems.hover import STATE_NAMES, hover_system

THETA_LIMIT_DEG = 180.0
LINEAR_RANGE = 0.2         # scaled stroboscopic deviation up to which the linearization about the orbit holds
MIN_FIT_WINGBEATS = 3      # a growth rate is fitted over at least this many wingbeats
ONE_RATE_TOLERANCE = 0.05  # relative difference allowed between the slopes of the fit's two halves,
ONE_RATE_FLOOR = 0.04      # plus this / the fit's duration [s] (a 2 % change of the deviation over a half)
DIVERGING_FACTOR = 2.0     # outside the linear range: grown this many times and still at its peak
PROGRESS_MIN_SECONDS = 1.0  # a progress bar only for work expected to last longer than this
AVERAGED_ESCAPE = 1e3      # an averaged response stops when a state passes this (SI)
MAX_SAMPLES = 20_000_000   # runs x samples per run kept in memory
STATUSES = ("bounded", "diverging", "diverged", "undetermined")   # status_code = index
STATE_UNITS = ("m/s", "m/s", "rad/s", "rad")
# how a state is shown to people: (unit, factor from SI)
STATE_DISPLAY = {"u": ("m/s", 1.0), "w": ("m/s", 1.0), "q": ("deg/s", 180.0 / math.pi),
                 "theta": ("deg", 180.0 / math.pi)}


def disturbance(u0: float = 0.0, w0: float = 0.0, q0_deg: float = 0.0, theta0_deg: float = 0.0) -> np.ndarray:
    """A disturbance state [u, w, q, theta] in SI from (m/s, m/s, deg/s, deg).

    Parameters
    ----------
    u0 : float
        Forward velocity disturbance [m/s].
    w0 : float
        Downward velocity disturbance [m/s].
    q0_deg : float
        Pitch-rate disturbance [deg/s].
    theta0_deg : float
        Pitch-angle disturbance [deg].

    Returns
    -------
    numpy.ndarray
        Shape (4,): (u0, w0, q0, theta0) [m/s, m/s, rad/s, rad].
    """
    return np.array([u0, w0, math.radians(q0_deg), math.radians(theta0_deg)])


def simulate_flyer(model, disturbances, *, cycles: int = 20, about: str = "orbit",
                   steps_per_period: int = SIM_STEPS_PER_PERIOD, aero: str = "linearized", method: str = "rk4",
                   theta_limit_deg: float = THETA_LIMIT_DEG, averaged: bool = True, progress: bool = False,
                   trim=None):
    """Simulate disturbance responses of a trimmed hovering flyer in the nonlinear time-periodic system.

    Each disturbance is added at t = 0 to the periodic orbit's state (``about="orbit"``) or to the
    hover point (``about="hover"``, as seed 001); the averaged systems Lambda_1 and
    Lambda_1 + Lambda_2 are integrated from the same initial state. Each run is classified
    (``status``, ``reason``, ``growth_rate``; :func:`classify_runs`).

    Parameters
    ----------
    model : LoadModel or Flyer
        A load model of the trimmed flyer, or a flyer (its file's model); level hover with a
        horizontal stroke plane only.
    disturbances : array_like
        Disturbance(s) [u, w, q, theta] [m/s, m/s, rad/s, rad], shape (4,) or (B, 4)
        (:func:`disturbance` converts from degrees).
    cycles : int
        Wingbeats to simulate, 1 to 100000.
    about : {"orbit", "hover"}
        What the disturbance is added to; without a periodic orbit, "orbit" falls back to "hover"
        (the ``note`` attribute says so).
    steps_per_period : int
        Fixed steps (RK4) or output samples (adaptive) per wingbeat; even, 20 to 3200.
    aero : {"linearized", "full"}
        The loads: linearized about the trim state (g0(t) + G(t) x, seed 001 eq. 8) or the model's
        loads at the actual state (systems.hover).
    method : {"rk4", "adaptive"}
        Integrator: batched fixed-step RK4, or an adaptive step per run.
    theta_limit_deg : float
        A run stops when |theta| passes this [deg]; > 0 and above every |theta0|.
    averaged : bool
        Also integrate the averaged systems.
    progress : bool
        Show a tqdm bar on stderr, only when stderr is a terminal and the work is expected to last
        longer than ``PROGRESS_MIN_SECONDS``.
    trim : TrimResult, optional
        The trim that made the flyer, recorded in the attributes (method, solved values).

    Returns
    -------
    xarray.Dataset
        Dims run, time, state: the body states [m/s, m/s, rad/s, rad], loads [N, N, N m],
        derivatives, averaged responses and the classification (module docstring for the full
        layout); CF-1.10, saves to NetCDF.

    Raises
    ------
    InputError
        For forward flight or an inclined body or stroke plane, or an option out of its range
        (about, method, steps_per_period, cycles, non-finite disturbances, theta_limit_deg, a
        theta0 beyond the limit, more than ``MAX_SAMPLES`` samples in all).

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Fig. 2B.
    .. [2] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Figs 10-16.

    Examples
    --------
    >>> import flapdyn
    >>> trimmed = flapdyn.trim(flapdyn.load_flyer("hawkmoth"))
    >>> ds = flapdyn.simulate_flyer(trimmed.model, flapdyn.disturbance(theta0_deg=1.0),
    ...                             cycles=10)                       # doctest: +SKIP
    >>> ds["status"].values                                           # doctest: +SKIP
    """
    import xarray as xr

    model = as_load_model(model)
    flyer = model.flyer

    if not flyer.flight.hover or flyer.flight.body_angle or flyer.flight.stroke_plane_angle:
        raise InputError("flight", flyer.flight.describe(), "simulations (and the restoring-moment budget) are "
                         "defined about level hover with a horizontal stroke plane; forward flight is analysed by "
                         "`flapdyn analyze --speed` and `flapdyn static`")
    if about not in ("orbit", "hover"):
        raise InputError("about", about, "allowed: orbit, hover")
    if method not in ("rk4", "adaptive"):
        raise InputError("method", method, "allowed: rk4, adaptive")
    if isinstance(steps_per_period, bool) or not isinstance(steps_per_period, (int, np.integer)) \
            or steps_per_period % 2 or not 20 <= steps_per_period <= 3200:
        raise InputError("steps_per_period", steps_per_period, "allowed: an even integer in [20, 3200]")
    cycles = int(cycles) if isinstance(cycles, np.integer) else cycles
    if not (isinstance(cycles, int) and 1 <= cycles <= 100000):
        raise InputError("cycles", cycles, "allowed: an integer in [1, 100000]")
    d = np.atleast_2d(np.asarray(disturbances, dtype=float))
    if d.shape[0] * (cycles * steps_per_period + 1) > MAX_SAMPLES:
        raise InputError("cycles", cycles, f"too long to keep in memory: runs x cycles x steps must stay below "
                         f"{MAX_SAMPLES:.0e} samples (here {d.shape[0]} x {cycles} x {steps_per_period})")
    if d.shape[1] != 4 or not np.all(np.isfinite(d)):
        raise InputError("disturbance", d.tolist()[:3], "needs finite [u, w, q, theta] rows")
    if not (math.isfinite(theta_limit_deg) and theta_limit_deg > 0):
        raise InputError("theta_limit_deg", theta_limit_deg, "allowed: a positive number of degrees")
    if np.any(np.abs(d[:, 3]) >= math.radians(theta_limit_deg)):
        raise InputError("theta0_deg", float(np.degrees(np.max(np.abs(d[:, 3])))),
                         f"must stay below the divergence limit theta_limit_deg = {theta_limit_deg:g} deg")
    system = hover_system(model, aero)
    ref = np.zeros(4)
    orbit_note = ""
    orbit = periodic_orbit(system)
    orbit_state = None if orbit.note.startswith("shooting") else orbit.state0
    if about == "orbit":
        if orbit_state is None:
            orbit_note = f"no periodic orbit ({orbit.note}); disturbances are added to the hover point"
            about = "hover"
        else:
            ref = orbit_state
    x0 = ref + d
    limits = {"theta": math.radians(theta_limit_deg)}
    B = len(x0)
    if method == "adaptive":
        bar = _LazyBar(B, "run", "simulating (adaptive)", progress)
        runs = []
        for b, x in enumerate(x0):
            runs.append(simulate_adaptive(system, x, cycles, samples_per_period=steps_per_period, limits=limits))
            bar.update(b + 1)
        bar.close()
        traj = _stack(runs)
    else:
        bar = _LazyBar(cycles, "wingbeat", "simulating", progress)
        traj = simulate(system, x0, cycles, steps_per_period, limits=limits, progress=bar.update)
        bar.close()
    ds = _dataset(xr, model, traj, d, x0, ref, about, aero, theta_limit_deg, trim)
    ds["orbit_state"] = ("state", np.full(4, np.nan) if orbit_state is None else orbit_state,
                         {"long_name": "periodic orbit state at t = 0 (NaN: no orbit found), each state in its "
                                       "SI unit", "units": "1", "comment": _PER_STATE})
    exponents = np.full(4, np.nan + 0j) if orbit_state is None else np.asarray(orbit.exponents, dtype=complex)
    ds.attrs["orbit_floquet_exponents_real_1_s"] = exponents.real.tolist()
    ds.attrs["orbit_floquet_exponents_imag_1_s"] = exponents.imag.tolist()
    if averaged:
        bar = _LazyBar(2 * B, "run", "averaged systems", progress)
        for order in (1, 2):
            done = (order - 1) * B
            ds[f"averaged_lambda{order}"] = (
                ("run", "time", "state"),
                _averaged_response(system, x0, traj.t, order, lambda b, done=done: bar.update(done + b + 1)),
                {"long_name": f"response of the averaged system Lambda_1{' + Lambda_2' if order == 2 else ''} "
                              "from the same initial state, each state in its SI unit",
                 "units": "1", "comment": _PER_STATE})
        bar.close()
    if orbit_note:
        ds.attrs["note"] = orbit_note
    ranges = model.range_notes(traj.x + flyer.trim_state())     # a surrogate left where it was identified
    ds.attrs["load_model_range_notes"] = json.dumps(ranges)
    _add_status(ds)
    return ds


_PER_STATE = ("the states along the state dimension have different units: each value is the state divided by "
              "its SI unit, m/s, m/s, rad/s, rad for u, w, q, theta (the state coordinate's units_per_state)")


class _LazyBar:
    """A tqdm bar that shows only when ``enabled``, stderr is a terminal and the whole work is
    expected to last longer than PROGRESS_MIN_SECONDS: the cost of one unit is measured on the
    first unit done (for the RK4 path: one wingbeat of all runs, i.e. the cost per run and step
    times runs x steps), the rest estimated from it. ``update(done)`` takes the units done so far."""

    def __init__(self, total: int, unit: str, desc: str, enabled: bool):
        self.total, self.unit, self.desc = int(total), unit, desc
        self.enabled = bool(enabled) and _stderr_is_terminal()
        self.start = _clock()
        self.bar = None
        self.expected_s = math.nan

    def update(self, done: int) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            elapsed = _clock() - self.start
            self.expected_s = elapsed / max(done, 1) * self.total
            if self.expected_s <= PROGRESS_MIN_SECONDS or done >= self.total:
                self.enabled = False          # decided once, on the first unit
                return
            from tqdm import tqdm

            self.bar = tqdm(total=self.total, initial=done, unit=self.unit, desc=self.desc, leave=False,
                            file=sys.stderr)
            return
        self.bar.update(done - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _clock() -> float:
    return time.perf_counter()


def _stderr_is_terminal() -> bool:
    try:
        return bool(sys.stderr is not None and sys.stderr.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def _stack(runs: list[Trajectories]) -> Trajectories:
    first = runs[0]
    return Trajectories(first.t, np.concatenate([r.x for r in runs]), np.concatenate([r.status for r in runs]),
                        np.concatenate([r.stop_time for r in runs]), sum((r.reason for r in runs), ()),
                        first.state_names, first.period, first.steps_per_period, first.method,
                        stop_state=sum((r.stop_state for r in runs), ()),
                        stop_value=np.concatenate([r.stop_value for r in runs]))


def _averaged_response(system, x0: np.ndarray, t: np.ndarray, order: int, done=None) -> np.ndarray:
    """x' = Lambda_1(x) (+ Lambda_2(x)) from x0, by SciPy solve_ivp, sampled at t (NaN past a
    blow-up); ``done(b)`` is called after run b."""
    from scipy.integrate import solve_ivp

    grid = system.cycle_grid()

    def field(_, x):
        value = averaging_terms(system, x, grid, jacobians=False).field(order)
        if not np.all(np.isfinite(value)):
            raise _Diverged
        return value

    def escaped(_, x):            # the averaged state leaves any sensible range: stop there
        return AVERAGED_ESCAPE - np.max(np.abs(x))
    escaped.terminal = True

    out = np.full((len(x0), len(t), 4), np.nan)
    for b, x in enumerate(x0):
        if np.all(np.abs(x) < AVERAGED_ESCAPE):
            try:
                sol = solve_ivp(field, (t[0], t[-1]), x, t_eval=t, rtol=1e-8, atol=1e-10, events=escaped)
                out[b, :sol.y.shape[1]] = sol.y.T
            except _Diverged:
                pass
        if done is not None:
            done(b)
    return out


class _Diverged(Exception):
    """The averaged field became non-finite."""


def _stop_reasons(traj: Trajectories, theta_limit_deg: float) -> list[str]:
    """Why each run stopped, with angles in degrees ('' for runs that ran to the end)."""
    T = traj.period
    out = []
    for b in range(traj.x.shape[0]):
        if str(traj.status[b]) == "ok":
            out.append("")
            continue
        t = float(traj.stop_time[b])
        when = "in the initial state" if t == 0 else f"at t = {t:.4g} s = {t / T:.3g} T"
        name = traj.stop_state[b] if b < len(traj.stop_state) else ""
        value = float(traj.stop_value[b]) if traj.stop_value is not None else math.nan
        if name in STATE_DISPLAY and math.isfinite(value):
            unit, k = STATE_DISPLAY[name]
            limit = f"{theta_limit_deg:g} deg" if name == "theta" else "its limit"
            out.append(f"|{name}| = {value * k:.4g} {unit} passed the limit {limit} {when}")
        elif name == "non-finite":
            out.append(f"the state became non-finite {when}")
        else:
            out.append(f"{traj.reason[b]} {when}")
    return out


def _trim_attrs(trim) -> dict:
    if trim is None:
        return {"trim_method": "not recorded (simulate_flyer was given the flyer, not its TrimResult)"}
    return {"trim_method": str(trim.method), "trim_success": int(bool(trim.success)),
            "trim_solved_for": ", ".join(trim.solved_for),
            "trim_values": json.dumps(trim.display_values()),
            "trim_values_units": "deg for angles, Hz for the frequency",
            "trim_values_si": json.dumps({k: float(v) for k, v in trim.values.items()}),
            "trim_residual": [float(r) for r in trim.residual],
            "trim_residual_meaning": "(mean X / W, (mean Z + W) / W, mean M / (W R))",
            "trim_reason": str(trim.reason or "")}


def _dataset(xr, model, traj: Trajectories, d, x0, ref, about: str, aero: str, theta_limit_deg: float, trim):
    import datetime

    import flapdyn

    flyer = model.flyer
    t = traj.t
    T = flyer.kinematics.period
    x = traj.x
    u, w, q, th = (x[..., i] for i in range(4))
    steps = traj.steps_per_period
    phase = np.arange(len(t)) % steps             # the samples repeat one period's grid
    ks1 = flyer.kinematics.evaluate(t[:steps])    # per-period quantities computed once
    g0_1, G_1 = derivative_series(model, t[:steps])
    m, Iy = flyer.body.mass, flyer.body.pitch_inertia
    if aero == "full":   # every sample at its own time, one call of the model
        loads = model.paired_loads(np.nan_to_num(x) + flyer.trim_state(), t)
        X, Z, M = (np.where(np.isfinite(u), v, np.nan) for v in loads)
    else:
        acc = np.empty(x.shape[:2] + (3,))
        for p in range(steps):
            cols = phase == p
            acc[:, cols] = g0_1[p] + x[:, cols, :3] @ G_1[p].T
        X, Z, M = m * acc[..., 0], m * acc[..., 1], Iy * acc[..., 2]
    ks = map_kinematics(ks1, lambda v: v[phase])
    G = G_1[phase]
    R, c_tip = flyer.wing.length, float(flyer.wing.chord(flyer.wing.length * (1 - 1e-9)))
    x_h, d_c = flyer.body.hinge_offset, flyer.body.cp_offset * c_tip
    if ks.theta is None:
        tip = x_h + R * np.sin(ks.phi) + d_c * np.cos(ks.phi) * np.cos(ks.eta)
    else:                                         # the span out of the stroke plane (aero/blade_element.py)
        tip = (x_h + R * np.cos(ks.theta) * np.sin(ks.phi)
               + d_c * (np.cos(ks.eta) * np.cos(ks.phi) - np.sin(ks.eta) * np.sin(ks.theta) * np.sin(ks.phi)))
    cycle = np.minimum(np.floor(t / T + 1e-9).astype(int), traj.cycles - 1)
    run_t = ("run", "time")
    per_state = {"units": "1", "comment": _PER_STATE}
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    call = (f"simulate_flyer({flyer.name!r}, {x.shape[0]} disturbance(s), cycles={traj.cycles}, about={about!r}, "
            f"steps_per_period={traj.steps_per_period}, aero={aero!r}, method={traj.method!r}, "
            f"theta_limit_deg={theta_limit_deg:g})")
    ds = xr.Dataset(
        data_vars={
            "u": (run_t, u, {"units": "m/s", "long_name": "body forward speed (body x axis)"}),
            "w": (run_t, w, {"units": "m/s", "long_name": "body downward speed (body z axis)"}),
            "q": (run_t, q, {"units": "rad/s", "long_name": "pitch rate (nose up positive)"}),
            "theta": (run_t, th, {"units": "rad", "long_name": "pitch angle (nose up positive)"}),
            "V_x": (run_t, u * np.cos(th) + w * np.sin(th),
                    {"units": "m/s", "long_name": "horizontal speed u cos(theta) + w sin(theta)"}),
            "X": (run_t, X, {"units": "N", "long_name": "aerodynamic force of both wings along body x"}),
            "Z": (run_t, Z, {"units": "N", "long_name": "aerodynamic force of both wings along body z (down)"}),
            "M": (run_t, M, {"units": "N m", "long_name": "aerodynamic pitching moment of both wings about the CG"}),
            "phi": ("time", ks.phi, {"units": "rad", "long_name": "stroke angle (positive forward)"}),
            "tip_arm": ("time", tip, {"units": "m", "long_name": "x-arm of the wing-tip quarter chord to the CG"}),
            "X_u": ("time", G[:, 0, 0], {"units": "1/s", "long_name": "time-varying derivative X_u at hover"}),
            "M_u": ("time", G[:, 2, 0], {"units": "1/(m s)", "long_name": "time-varying derivative M_u at hover"}),
            "M_w": ("time", G[:, 2, 1], {"units": "1/(m s)", "long_name": "time-varying derivative M_w at hover"}),
            "M_q": ("time", G[:, 2, 2], {"units": "1/s", "long_name": "time-varying derivative M_q at hover"}),
            "disturbance": (("run", "state"), d, {"long_name": "disturbance added at t = 0, each state in its "
                                                               "SI unit", **per_state}),
            "initial_state": (("run", "state"), x0, {"long_name": "state at t = 0, each state in its SI unit",
                                                     **per_state}),
            "reference_state": ("state", ref, {"long_name": f"state at t = 0 the disturbance is added to ({about}), "
                                                            "each state in its SI unit", **per_state}),
            "stop_time": ("run", traj.stop_time, {"units": "s", "long_name": "time the run stopped (the end time "
                                                                              "for runs that did not stop)"}),
            "stop_reason": ("run", np.array(_stop_reasons(traj, theta_limit_deg), dtype=str),
                            {"units": "1", "long_name": "why the run stopped (empty: it ran to the end)"}),
        },
        coords={"time": ("time", t, {"units": "s", "long_name": "time since the disturbance"}),
                "run": ("run", np.arange(x.shape[0]), {"units": "1", "long_name": "run index (one disturbance each)"}),
                "state": ("state", list(STATE_NAMES), {"units": "1", "long_name": "body state",
                                                       "units_per_state": ", ".join(STATE_UNITS)}),
                "cycle": ("time", cycle, {"units": "1", "long_name": "wingbeat index of the sample (from 0)"})},
        attrs={"Conventions": "CF-1.10",
               "title": f"flapdyn disturbance response of {flyer.name}",
               "source": f"flapdyn {flapdyn.__version__} (flapdyn.studies.simulation.simulate_flyer)",
               "history": f"{stamp} flapdyn {flapdyn.__version__}: {call}",
               "flapdyn_version": flapdyn.__version__, "date_created": stamp,
               "references": "Taha et al. 2020, Sci. Robot. 5, eabb1502 (seed 001): the time-periodic flyer system",
               "flyer": flyer.name, "period_s": T, "frequency_hz": flyer.kinematics.frequency,
               "steps_per_period": traj.steps_per_period, "cycles": traj.cycles, "method": traj.method,
               "about": about, "aero": aero, "theta_limit_deg": float(theta_limit_deg),
               "linear_range": LINEAR_RANGE, "mass_kg": m, "pitch_inertia_kg_m2": Iy,
               "reference_speed_m_s": flyer.reference_speed(), "mean_chord_m": flyer.wing.mean_chord,
               "wing_length_m": flyer.wing.length, **model.attrs(), **_trim_attrs(trim),
               "flapdyn_conventions": "body axes x forward, z down, pitch nose up; SI units; derivatives per unit "
                                      "mass (X) or pitch inertia (M), at hover"})
    return ds


def cycle_means(ds):
    """Per-wingbeat means of every (run, time) variable of a simulation.

    Trapezoid rule over each cycle.

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`simulate_flyer` Dataset.

    Returns
    -------
    xarray.Dataset
        Dims (run, cycle), each variable in its own units, with ``cycle_mid_time`` [s].
    """
    import xarray as xr

    t = ds["time"].values
    T = ds.attrs["period_s"]
    n = ds.attrs["cycles"]
    edges = [int(np.argmin(np.abs(t - k * T))) for k in range(n + 1)]
    out = {}
    for name, var in ds.data_vars.items():
        if var.dims != ("run", "time"):
            continue
        v = var.values
        means = []
        for a, b in zip(edges[:-1], edges[1:]):
            seg_t, seg_v = t[a:b + 1], v[:, a:b + 1]
            means.append(np.trapezoid(seg_v, seg_t, axis=1) / (seg_t[-1] - seg_t[0]))
        out[name] = (("run", "cycle"), np.stack(means, axis=1), dict(var.attrs))
    return xr.Dataset(out, coords={"run": ds["run"].values, "cycle": np.arange(n),
                                   "cycle_mid_time": ("cycle", (np.arange(n) + 0.5) * T)}, attrs=dict(ds.attrs))


def _stroboscopic_index(ds) -> np.ndarray:
    t = ds["time"].values
    T, n = float(ds.attrs["period_s"]), int(ds.attrs["cycles"])
    return np.array([int(np.argmin(np.abs(t - k * T))) for k in range(n + 1)])


def stroboscopic_deviation(ds):
    """Scaled distance of each run's state at the start of each wingbeat from the periodic orbit.

    The deviation is |(x(kT) - x*(0)) / s| with s = (U_ref, U_ref, U_ref / c, 1 rad) (U_ref the mean
    wing speed at r2, c the mean chord); measured from the hover point when no orbit was found.

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`simulate_flyer` Dataset.

    Returns
    -------
    t_k : numpy.ndarray
        Stroboscopic times kT, shape (n+1,) [s].
    deviation : numpy.ndarray
        Shape (runs, n+1) [-]; NaN after a run stopped.
    reference : numpy.ndarray
        The state it is measured from, shape (4,) [m/s, m/s, rad/s, rad].
    from_orbit : bool
        False when measured from the hover point.
    """
    idx = _stroboscopic_index(ds)
    x = np.stack([ds[s].values[:, idx] for s in STATE_NAMES], axis=-1)
    orbit = ds["orbit_state"].values if "orbit_state" in ds else np.full(4, np.nan)
    from_orbit = bool(np.all(np.isfinite(orbit)))
    ref = orbit if from_orbit else ds["reference_state"].values
    U = float(ds.attrs["reference_speed_m_s"])
    scale = np.array([U, U, U / float(ds.attrs["mean_chord_m"]), 1.0])
    return ds["time"].values[idx], np.linalg.norm((x - ref) / scale, axis=-1), ref, from_orbit


@dataclass(frozen=True)
class RunStatus:
    """How one simulated run went (module docstring for the rules).

    Attributes
    ----------
    status : str
        One of ``STATUSES``: "bounded", "diverging", "diverged", "undetermined".
    reason : str
        Why, in plain words.
    basis : str
        What decided it: "limit", "floquet", "fit", "trend" or "none".
    growth_rate : float
        Fitted growth rate of the stroboscopic deviation [1/s] (NaN: none fitted).
    growth_rate_note : str
        Over which samples it was fitted, or why there is none.
    growth_rate_brief : str
        The note in a few words, for figures.
    fit_samples : tuple of int or None
        (first k, last k) of the samples x(kT) fitted.
    doubling_time : float
        ln 2 / growth_rate for a positive rate [s] (else NaN).
    halving_time : float
        ln 2 / |growth_rate| for a negative rate [s] (else NaN).
    deviation_start : float
        Stroboscopic deviation at t = 0 (the first nonzero one for an undisturbed run) [-].
    deviation_peak : float
        Its largest value [-].
    peak_time : float
        When it peaked [s].
    deviation_end : float
        Its last finite value [-].
    end_time : float
        When that was [s].
    first_doubling_time : float
        When it first reached twice its start [s] (NaN: never).
    floquet_exponent : float
        Largest real part of the orbit's Floquet exponents [1/s] (NaN: not known).
    floquet_imag : float
        Its imaginary part [1/s].
    stopped : bool
        Whether the run stopped (limit passed or non-finite state).
    stop_time : float
        When it stopped, or the end time [s].
    """

    status: str
    reason: str
    basis: str
    growth_rate: float
    growth_rate_note: str
    growth_rate_brief: str
    fit_samples: tuple | None
    doubling_time: float
    halving_time: float
    deviation_start: float
    deviation_peak: float
    peak_time: float
    deviation_end: float
    end_time: float
    first_doubling_time: float
    floquet_exponent: float
    floquet_imag: float
    stopped: bool
    stop_time: float

    @property
    def code(self) -> int:
        """Index of ``status`` in ``STATUSES`` (0-3)."""
        return STATUSES.index(self.status)

    def rate_text(self) -> str:
        """'+2.821 1/s (doubling time 0.2457 s)' or '-0.5 1/s (halving time 1.39 s)'."""
        r = self.growth_rate
        if not math.isfinite(r):
            return "not fitted"
        if r > 0:
            return f"{r:+.4g} 1/s (doubling time {self.doubling_time:.4g} s)"
        if r < 0:
            return f"{r:+.4g} 1/s (halving time {self.halving_time:.4g} s)"
        return "0 1/s"

    def floquet_text(self) -> str:
        """'+2.835 1/s' (or '-0.5583 +/- 0.4672i 1/s'), '' when not known."""
        return _exponent_text(self.floquet_exponent, self.floquet_imag) if math.isfinite(self.floquet_exponent) else ""

    def headline(self) -> str:
        """The status with its key numbers, one line: 'diverging (growth rate +2.82 1/s, doubling
        time 0.246 s)'."""
        r, lam = self.growth_rate, self.floquet_exponent
        if self.status == "diverged":
            return f"diverged ({self.reason})"
        if self.basis == "fit" or (self.basis == "floquet" and math.isfinite(r) and (r > 0) == (lam > 0)):
            return f"{self.status} (growth rate {self.rate_text().replace(' (', ', ').rstrip(')')})"
        if self.basis == "floquet":
            kind = "doubling" if lam > 0 else "halving"
            return (f"{self.status} (in the linear range, where the orbit's leading Floquet exponent "
                    f"{self.floquet_text()} applies: {kind} time {math.log(2) / abs(lam):.3g} s)")
        if self.basis == "trend" and self.status == "diverging":
            grown = self.deviation_end / self.deviation_start
            return (f"diverging (the deviation grew {grown:.3g} times in {self.end_time:.3g} s and is still growing; "
                    f"it doubled in the first {self.first_doubling_time:.3g} s)")
        if self.basis == "trend" and self.status == "bounded":
            return (f"bounded (the deviation came back to {self.deviation_end / self.deviation_start:.2g} times "
                    "its start)") if self.deviation_start > 0 else "bounded (the run stays on the periodic orbit)"
        return f"{self.status} (the run is too short to tell; simulate more wingbeats)"

    def brief(self) -> str:
        """The status in a few words, for a figure: 'DIVERGING, growth rate +2.82 1/s'."""
        name, r, lam = self.status.upper(), self.growth_rate, self.floquet_exponent
        if self.status == "diverged":
            return f"{name} at t = {self.stop_time:.3g} s: {self.reason.split(' at t = ')[0]}"
        if self.basis == "fit" or (self.basis == "floquet" and math.isfinite(r) and (r > 0) == (lam > 0)):
            return f"{name}, growth rate {r:+.3g} 1/s"
        if self.basis == "floquet":
            return f"{name} (linear range; Floquet {lam:+.3g} 1/s)"
        if self.basis == "trend" and self.status == "diverging":
            return f"{name}: deviation x{self.deviation_end / self.deviation_start:.3g} in {self.end_time:.3g} s"
        if self.basis == "trend" and self.status == "bounded" and self.deviation_start > 0:
            return f"{name}: deviation back to x{self.deviation_end / self.deviation_start:.2g}"
        return f"{name}: the run is too short to tell" if self.status == "undetermined" else name

    def as_dict(self) -> dict:
        """The fields as a dict, with ``headline``, for JSON."""
        out = asdict(self)
        out["fit_samples"] = None if self.fit_samples is None else list(self.fit_samples)
        out["headline"] = self.headline()
        return out


def classify_runs(ds, *, skip_cycles: int | None = None, linear_range: float = LINEAR_RANGE) -> list[RunStatus]:
    """Classify every run of a simulation (module docstring for the rules).

    From the stroboscopic deviation, the growth rate fitted over the linear range, the limit and,
    where the Dataset has them, the orbit's Floquet exponents.

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`simulate_flyer` Dataset (or one read back from NetCDF).
    skip_cycles : int, optional
        Wingbeats skipped before the growth-rate fit, 0 to the number of cycles; default the first
        third of the run.
    linear_range : float
        Scaled stroboscopic deviation [-] up to which the linearization about the orbit holds
        (default ``LINEAR_RANGE`` = 0.2).

    Returns
    -------
    list of RunStatus
        One per run.

    Raises
    ------
    InputError
        If ``linear_range`` is not a positive number or ``skip_cycles`` is out of range.
    """
    if not (isinstance(linear_range, (int, float)) and 0 < linear_range < math.inf):
        raise InputError("linear_range", linear_range, "allowed: a positive number")
    n = int(ds.attrs["cycles"])
    if skip_cycles is not None and not (isinstance(skip_cycles, (int, np.integer)) and 0 <= skip_cycles <= n):
        raise InputError("skip_cycles", skip_cycles, f"allowed: an integer in [0, {n}]")
    tk, dev, _, from_orbit = stroboscopic_deviation(ds)
    T = float(ds.attrs["period_s"])
    k0 = n // 3 if skip_cycles is None else int(skip_cycles)
    re = np.asarray(ds.attrs.get("orbit_floquet_exponents_real_1_s", [np.nan]), dtype=float).ravel()
    im = np.asarray(ds.attrs.get("orbit_floquet_exponents_imag_1_s", np.zeros_like(re)), dtype=float).ravel()
    lead = int(np.nanargmax(re)) if from_orbit and np.any(np.isfinite(re)) else None
    lam = float(re[lead]) if lead is not None else math.nan
    lam_im = float(im[lead]) if lead is not None and lead < im.size else math.nan
    limit = f"|theta| = {float(ds.attrs.get('theta_limit_deg', THETA_LIMIT_DEG)):g} deg"
    theta = ds["theta"].values
    out = []
    for b in range(dev.shape[0]):
        stop_reason = str(ds["stop_reason"].values[b]) if "stop_reason" in ds else ""
        stopped = bool(stop_reason) or not np.all(np.isfinite(theta[b]))
        stop_time = float(ds["stop_time"].values[b]) if "stop_time" in ds else math.nan
        if stopped and not stop_reason:
            stop_reason = f"the run stopped at t = {stop_time:.4g} s"
        out.append(_classify(dev[b], tk, T, n, k0, float(linear_range), lam, lam_im, from_orbit, stopped,
                             stop_reason, stop_time, limit))
    return out


def _fit(dev, T, n, k0, L, from_orbit):
    """(rate [1/s] or NaN, note, brief note, (first k, last k) or None)."""
    ks = np.arange(dev.size)
    fin = np.isfinite(dev)
    K = int(np.flatnonzero(fin)[-1]) if fin.any() else -1
    if not from_orbit:
        return math.nan, "no periodic orbit was found to measure the deviation from", "no orbit", None
    if K < 0:
        return math.nan, "the run has no finite sample", "no finite sample", None
    if np.all(dev[:K + 1] == 0):
        return math.nan, "the run stays exactly on the periodic orbit (no deviation to fit)", "no deviation", None
    ok = fin & (dev > 0) & (dev <= L) & (ks >= k0)
    best, run_start = (0, 0), None
    for k in range(dev.size + 1):
        if k < dev.size and ok[k]:
            run_start = k if run_start is None else run_start
        elif run_start is not None:
            if k - run_start > best[1]:
                best = (run_start, k - run_start)
            run_start = None
    first, count = best
    skipped = f" after the first {k0} (skipped while the faster modes die out)" if k0 else ""
    if count < MIN_FIT_WINGBEATS + 1:
        inside = fin & (dev <= L)
        if dev[0] > L:
            why = f"the deviation starts outside the linear range ({dev[0]:.3g} > {L:g} at t = 0)"
            back = np.flatnonzero(inside)
            if back.size:
                why += f"; it is back in it from t = {back[0] * T:.3g} s for fewer than {MIN_FIT_WINGBEATS} wingbeats"
                why += skipped
            return math.nan, why, f"starts outside the linear range ({dev[0]:.3g} > {L:g})", None
        left = np.flatnonzero(fin & (dev > L))
        if left.size:
            return (math.nan, f"fewer than {MIN_FIT_WINGBEATS} wingbeats in the linear range (deviation <= {L:g})"
                              f"{skipped}: the deviation left it after {left[0] - 1} wingbeats "
                              f"(t = {(left[0] - 1) * T:.3g} s)",
                    f"left the linear range after {left[0] - 1} wingbeats", None)
        if n < k0 + MIN_FIT_WINGBEATS:
            return (math.nan, f"the run is too short: {n} wingbeats, and a fit needs {MIN_FIT_WINGBEATS} after the "
                              f"first {k0} (skipped while the faster modes die out)", "the run is too short", None)
        if K < k0 + MIN_FIT_WINGBEATS:
            return (math.nan, f"the run stopped after {K} wingbeats, before {MIN_FIT_WINGBEATS} could be fitted",
                    f"stopped after {K} wingbeats", None)
        return (math.nan, f"fewer than {MIN_FIT_WINGBEATS} wingbeats with a deviation in the linear range{skipped}",
                "too few wingbeats in the linear range", None)
    sel = ks[first:first + count]
    logd = np.log(dev[sel])
    rate = float(np.polyfit(sel * T, logd, 1)[0])
    h = (sel.size - 1) // 2
    a = float(np.polyfit(sel[:h + 1] * T, logd[:h + 1], 1)[0])
    b = float(np.polyfit(sel[h:] * T, logd[h:], 1)[0])
    span = (sel[-1] - sel[0]) * T
    if abs(a - b) > ONE_RATE_TOLERANCE * max(abs(a), abs(b)) + ONE_RATE_FLOOR / span:
        return (math.nan, f"the deviation does not change at one rate over the samples x(kT), k = {sel[0]}..{sel[-1]} "
                          f"(slopes {a:+.3g} and {b:+.3g} 1/s over the two halves)",
                f"not one rate over k = {sel[0]}..{sel[-1]}", None)
    return (rate, f"fitted to log(deviation) over the samples x(kT), k = {sel[0]}..{sel[-1]}, in the linear range "
                  f"(deviation <= {L:g})", f"fit over x(kT), k = {sel[0]}..{sel[-1]}", (int(sel[0]), int(sel[-1])))


def _classify(dev, tk, T, n, k0, L, lam, lam_im, from_orbit, stopped, stop_reason, stop_time, limit) -> RunStatus:
    fin = np.isfinite(dev)
    K = int(np.flatnonzero(fin)[-1]) if fin.any() else -1
    rate, note, brief, window = _fit(dev, T, n, k0, L, from_orbit)
    if K >= 0:
        positive = np.flatnonzero(fin & (dev > 0))
        start = float(dev[0]) if dev[0] > 0 or not positive.size else float(dev[positive[0]])
        peak_k = int(np.nanargmax(dev[:K + 1]))
        peak, end = float(dev[peak_k]), float(dev[K])
        twice = np.flatnonzero(fin & (dev >= 2 * start)) if start > 0 else np.array([], int)
        first_double = float(tk[twice[0]]) if twice.size else math.nan
        peak_time, end_time = float(tk[peak_k]), float(tk[K])
    else:
        start = peak = end = peak_time = end_time = first_double = math.nan
    known = math.isfinite(lam)
    values = dict(growth_rate=rate, growth_rate_note=note, growth_rate_brief=brief, fit_samples=window,
                  doubling_time=math.log(2) / rate if rate > 0 else math.nan,
                  halving_time=math.log(2) / -rate if rate < 0 else math.nan,
                  deviation_start=start, deviation_peak=peak, peak_time=peak_time, deviation_end=end,
                  end_time=end_time, first_doubling_time=first_double, floquet_exponent=lam,
                  floquet_imag=lam_im, stopped=stopped, stop_time=stop_time)
    floquet = ("the orbit's leading Floquet exponent is " + _exponent_text(lam, lam_im)) if known else ""
    trend = ""
    if K >= 0 and start > 0:
        trend = (f"the deviation from the periodic orbit went from {start:.3g} to {end:.3g} ({end / start:.3g} times) "
                 f"over {K} wingbeats" + (f", peak {peak:.3g} at t = {peak_time:.3g} s" if peak_k != K else ""))

    def status(name, basis, reason):
        return RunStatus(status=name, reason=reason, basis=basis, **values)

    if stopped:
        return status("diverged", "limit", stop_reason)
    if K < 0:
        return status("undetermined", "none", "the run has no finite sample")
    if start == 0 or not math.isfinite(start):
        return status("bounded", "trend", "the run stays exactly on the periodic orbit")
    fitted = f"; growth rate {rate:+.4g} 1/s {note}" if math.isfinite(rate) else ""
    if known and end <= L:
        grows = lam > 0
        reason = (f"the deviation is in the linear range at the end ({end:.3g} <= {L:g}), where the linearization "
                  f"about the orbit decides: {floquet}, so it {'grows' if grows else 'decays'}; {trend}{fitted}")
        if math.isfinite(rate) and (rate > 0) != grows:
            reason += f" (a transient: the deviation {'decays' if grows else 'grows'} over the fitted samples only)"
        return status("diverging" if grows else "bounded", "floquet", reason)
    if math.isfinite(rate):
        if rate > 0:
            return status("diverging", "fit",
                          f"the deviation grew at {rate:+.4g} 1/s in the linear range ({note}) and left it; {trend}; "
                          f"the limit {limit} was not reached" + (f"; {floquet}" if known else ""))
        if end > L and end >= 0.95 * peak and end >= DIVERGING_FACTOR * start:
            return status("undetermined", "fit",
                          f"the deviation decayed at {rate:+.4g} 1/s in the linear range ({note}) but then grew "
                          f"outside it; {trend}")
        return status("bounded", "fit", f"the deviation decays at {rate:+.4g} 1/s ({note}); {trend}"
                      + (f"; {floquet}" if known else ""))
    if end <= start:
        return status("bounded", "trend", f"the deviation came back below its start: {trend}"
                      + (f"; {floquet}" if known else ""))
    still = end >= 0.95 * peak
    if still and end >= DIVERGING_FACTOR * start and not (known and lam <= 0):
        return status("diverging", "trend",
                      f"{trend}, and it is still growing at the end, outside the linear range (> {L:g}); it doubled in "
                      f"the first {first_double:.3g} s; the limit {limit} was not reached"
                      + (f"; {floquet}" if known else ""))
    why = (f"{trend}; it is outside the linear range at the end ({end:.3g} > {L:g})"
           + (", still growing" if still else ", past its peak"))
    if known and lam <= 0:
        why += f", and the orbit is Floquet-stable ({_exponent_text(lam, lam_im)}): this may be a transient"
    return status("undetermined", "none", why + "; simulate more wingbeats")


def _exponent_text(lam: float, im: float) -> str:
    return f"{lam:+.4g}" + (f" +/- {abs(im):.4g}i" if math.isfinite(im) and abs(im) > 1e-9 else "") + " 1/s"


def growth_rate(ds, skip_cycles: int | None = None, linear_range: float = LINEAR_RANGE) -> np.ndarray:
    """Fitted growth rate of each run's stroboscopic deviation from the periodic orbit.

    :func:`classify_runs` gives the note that says over which samples, or why not.

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`simulate_flyer` Dataset.
    skip_cycles : int, optional
        Wingbeats skipped before the fit; default the first third of the run.
    linear_range : float
        Scaled deviation [-] up to which the fit uses the samples.

    Returns
    -------
    numpy.ndarray
        Growth rate per run [1/s]; NaN where none could be fitted.

    Raises
    ------
    InputError
        As :func:`classify_runs`.
    """
    return np.array([r.growth_rate for r in classify_runs(ds, skip_cycles=skip_cycles, linear_range=linear_range)])


def _add_status(ds) -> None:
    """Classify every run and store the result in the Dataset (status, status_code, reason, ...)."""
    runs = classify_runs(ds)
    one = {"units": "1"}
    ds["status"] = ("run", np.array([r.status for r in runs], dtype=str),
                    {**one, "long_name": "how the run went: " + ", ".join(STATUSES)})
    ds["status_code"] = ("run", np.array([r.code for r in runs], dtype=np.int8),
                         {**one, "long_name": "status of the run as a code",
                          "flag_values": np.arange(len(STATUSES), dtype=np.int8),
                          "flag_meanings": " ".join(STATUSES)})
    ds["reason"] = ("run", np.array([r.reason for r in runs], dtype=str),
                    {**one, "long_name": "why the run has its status"})
    ds["growth_rate"] = ("run", np.array([r.growth_rate for r in runs]),
                         {"units": "1/s", "long_name": "growth rate fitted to the stroboscopic deviation in the "
                                                       "linear range (NaN: none fitted, see growth_rate_note)"})
    ds["growth_rate_note"] = ("run", np.array([r.growth_rate_note for r in runs], dtype=str),
                              {**one, "long_name": "over which samples the growth rate was fitted, or why not"})
    ds["doubling_time"] = ("run", np.array([r.doubling_time for r in runs]),
                           {"units": "s", "long_name": "ln 2 / growth_rate (NaN unless the fitted rate is positive)"})
    for key, text in (("start", "at t = 0"), ("peak", "largest"), ("end", "last finite")):
        ds[f"deviation_{key}"] = ("run", np.array([getattr(r, f"deviation_{key}") for r in runs]),
                                  {**one, "long_name": f"stroboscopic deviation from the periodic orbit, {text} "
                                                       "(|x(kT) - x*(0)| scaled by U_ref, U_ref, U_ref/c, 1 rad)"})


def averaged_tracking(ds) -> dict:
    """How far each averaged system's response is from the full one at the stroboscopic times kT.

    The averaged state approximates x(kT), not the cycle mean.

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`simulate_flyer` Dataset.

    Returns
    -------
    dict
        ``averaged_lambda1`` and ``averaged_lambda2`` -> ``{"max_theta_difference_deg": [...],
        "max_q_difference_deg_s": [...]}`` per run [deg, deg/s], or None where the averaged
        responses were skipped.
    """
    T, n = ds.attrs["period_s"], ds.attrs["cycles"]
    t = ds["time"].values
    idx = [int(np.argmin(np.abs(t - k * T))) for k in range(n + 1)]
    out = {}
    for order in (1, 2):
        name = f"averaged_lambda{order}"
        if name not in ds:
            out[name] = None
            continue
        avg = ds[name].values[:, idx]
        full = np.stack([ds["q"].values[:, idx], ds["theta"].values[:, idx]], axis=-1)
        diff = np.degrees(np.abs(avg[..., 2:] - full))
        with np.errstate(invalid="ignore"):
            out[name] = {"max_theta_difference_deg": np.nanmax(diff[..., 1], axis=1).tolist(),
                         "max_q_difference_deg_s": np.nanmax(diff[..., 0], axis=1).tolist()}
    return out
