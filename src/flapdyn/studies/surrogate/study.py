"""The seed-002 studies of a surrogate system (the surrogate loads on the 3-DoF body, seed 002
eq. 4 = flapdyn's hover system, systems/hover.py, with the full nonlinear surrogate loads):

- ``start_phase`` (Sec. 3.2): the wingbeat phase t0 / T at which a run from the trim state with
  zero perturbation stays closest to it for 20 cycles. The seed gives no objective; here it is
  the largest scaled deviation over the run, max_t max_i |x_i(t)| / s_i with s = (U_ref, U_ref,
  U_ref / C_m, 1 rad) for (u, w, q, theta), minimized over a grid of phases refined three times
  (resolution 4e-5 of the period). Compared with the phase at which the true periodic orbit
  passes closest to zero in the same measure (from there a run starts on the orbit).
- ``perturbation_runs`` (Secs 3.3-3.4): +- pairs of u, w and q perturbations from t0, small
  (u, w 5 % of U_ref, q 0.5 % of U_ref / C_m) and large (100 %, 5 %), 20 cycles, with the
  cycle means.
- ``floquet``: the Floquet exponents of the surrogate system's periodic orbit (the seed reports
  no eigenvalues; this is what flapdyn adds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flapdyn.analysis.floquet import periodic_orbit
from flapdyn.analysis.simulation import simulate
from flapdyn.systems.hover import hover_batch_system, hover_system

CYCLES = 20
STEPS = 100                               # RK4 steps per wingbeat
MAGNITUDES = {"small": (0.05, 0.05, 0.005), "large": (1.0, 1.0, 0.05)}   # p of u, w, q (seed 002 Secs 3.3-3.4)
STATES = ("u", "w", "q", "theta")
GRID = 48                                 # start phases per refinement round
ROUNDS = 3
THETA_LIMIT = math.pi                     # a run whose pitch passes 180 deg has tumbled: stopped there


def state_scales(model) -> np.ndarray:
    """The scales of seed 002's dimensionless states (Fig. 10).

    Parameters
    ----------
    model : SurrogateModel
        The surrogate model.

    Returns
    -------
    numpy.ndarray
        (U_ref, U_ref, U_ref / C_m, 1 rad) [m/s, m/s, rad/s, rad].
    """
    s = model.surrogate
    return np.array([s.u_ref, s.u_ref, s.u_ref / s.chord, 1.0])


def runs_from(model, phases, x0, cycles: int = CYCLES, steps: int = STEPS):
    """Runs of the surrogate system started at wingbeat phases, with the full surrogate loads.

    Parameters
    ----------
    model : SurrogateModel
        The surrogate model.
    phases : array_like
        (B,) start phases t0 / T [-].
    x0 : array_like
        (B, 4) deviations from the trim state [m/s, m/s, rad/s, rad].
    cycles : int
        Wingbeats.
    steps : int
        Steps per wingbeat.

    Returns
    -------
    Trajectories
        The runs; time in wingbeats.
    """
    models = [model.started_at(p) for p in np.atleast_1d(phases)]
    system = hover_batch_system(models, "full")
    return simulate(system, np.atleast_2d(x0), cycles, steps, limits={"theta": THETA_LIMIT})


def _deviation(model, x) -> np.ndarray:
    """max over time and states of |x_i| / s_i per run (inf for a run that stopped)."""
    scaled = np.abs(x) / state_scales(model)
    worst = np.max(scaled, axis=(-2, -1))
    return np.where(np.all(np.isfinite(x), axis=(-2, -1)), worst, np.inf)


@dataclass(frozen=True)
class StartPhase:
    """The start phase of seed 002 Sec. 3.2 and what found it.

    Attributes
    ----------
    phase : float
        Start phase t0 / T [-].
    objective : float
        Largest scaled deviation over the run from t0 [-].
    ranges : numpy.ndarray
        (4, 2) state ranges of that run: u, w in U_ref, q in U_ref / C_m, theta in rad.
    grid_phase, grid_objective : numpy.ndarray
        The first round's grid of phases [-] and objectives [-].
    orbit_phase : float
        Phase of the periodic orbit's state closest to zero [-].
    orbit_distance : float
        Its scaled distance from zero [-].
    orbit_note : str
        What the orbit search said.
    history : numpy.ndarray
        (n, 4) the run from t0, scaled states as ``ranges``.
    time : numpy.ndarray
        (n,) time [wingbeats].

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Sec. 3.2.
    """

    phase: float
    objective: float
    ranges: np.ndarray
    grid_phase: np.ndarray
    grid_objective: np.ndarray
    orbit_phase: float
    orbit_distance: float
    orbit_note: str
    history: np.ndarray                    # (n, 4) the run from t0, scaled states (u, w, q, theta as above)
    time: np.ndarray                       # (n,) wingbeats

    def as_dict(self) -> dict:
        return {"phase": self.phase, "objective": self.objective,
                "ranges": {k: [float(v) for v in self.ranges[i]] for i, k in enumerate(STATES)},
                "ranges_units": "u, w: U_ref; q: U_ref / C_m; theta: rad",
                "orbit_closest_phase": self.orbit_phase, "orbit_distance": self.orbit_distance,
                "orbit_note": self.orbit_note}


def periodic_orbits(model) -> dict:
    """The surrogate system's periodic orbits, with full and with linearized loads.

    Both started at phase 0; the linearized loads are those at the trim state (seed 001 eq. 8).

    Parameters
    ----------
    model : SurrogateModel
        The surrogate model.

    Returns
    -------
    dict
        Aero form ("full", "linearized") -> FloquetResult.
    """
    return {aero: periodic_orbit(hover_system(model.started_at(0.0), aero)) for aero in ("full", "linearized")}


def start_phase(model, cycles: int = CYCLES, steps: int = STEPS, orbit=None) -> StartPhase:
    """The start-phase search of seed 002 Sec. 3.2 (module docstring) for a SurrogateModel.

    Parameters
    ----------
    model : SurrogateModel
        The surrogate model.
    cycles : int
        Wingbeats per trial run.
    steps : int
        Steps per wingbeat.
    orbit : FloquetResult, optional
        Its full-loads periodic orbit when already found (:func:`periodic_orbits`).

    Returns
    -------
    StartPhase
        The start phase and its search.

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Sec. 3.2.
    """
    lo, width = 0.0, 1.0
    first = None
    for _ in range(ROUNDS):
        phases = (lo + width * np.arange(GRID) / GRID) % 1.0 if first is None else lo + width * np.linspace(0, 1, GRID)
        J = _deviation(model, runs_from(model, phases, np.zeros((len(phases), 4)), cycles, steps).x)
        if first is None:
            first = (phases % 1.0, J)
        k = int(np.argmin(J))
        lo, width = phases[k] - width / GRID, 2 * width / GRID
    best = float(phases[k] % 1.0)
    traj = runs_from(model, [best], np.zeros((1, 4)), cycles, steps)
    run = traj.x[0] / state_scales(model)
    ranges = np.stack([np.nanmin(run, axis=0), np.nanmax(run, axis=0)], axis=1)
    orbit = orbit or periodic_orbit(hover_system(model.started_at(0.0), "full"))
    orbit_phase, distance, note = _orbit_closest(model, steps, orbit)
    return StartPhase(best, float(J[k]), ranges, first[0], first[1], orbit_phase, distance, note, run, traj.t)


def _orbit_closest(model, steps: int, orbit) -> tuple[float, float, str]:
    """The phase at which the periodic orbit (started at phase 0) is closest to the trim state in
    the scaled max norm, with that distance; NaN when no orbit is found."""
    base = model.started_at(0.0)
    if orbit.note.startswith("shooting"):
        return math.nan, math.nan, orbit.note
    fine = 8 * steps
    path = runs_from(base, [0.0], orbit.state0[None, :], 1, fine).x[0, :-1]
    d = np.max(np.abs(path) / state_scales(model), axis=-1)
    k = int(np.argmin(d))
    return k / fine, float(d[k]), orbit.note


def perturbation_runs(model, phase: float, cycles: int = CYCLES, steps: int = STEPS):
    """The +- perturbation pairs of seed 002 Secs 3.3-3.4 from a start phase.

    Parameters
    ----------
    model : SurrogateModel
        The surrogate model.
    phase : float
        Start phase t0 / T [-].
    cycles : int
        Wingbeats.
    steps : int
        Steps per wingbeat.

    Returns
    -------
    xarray.Dataset
        Each state (magnitude, axis, sign, time) in SI [m/s, m/s, rad/s, rad] and its cycle means
        (magnitude, axis, sign, cycle).

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Secs 3.3-3.4.
    """
    import xarray as xr

    scale = state_scales(model)
    x0, labels = [], []
    for name, mags in MAGNITUDES.items():
        for j, axis in enumerate(("u", "w", "q")):
            for sign in (1.0, -1.0):
                x = np.zeros(4)
                x[j] = sign * mags[j] * scale[j]
                x0.append(x)
                labels.append((name, axis, sign))
    traj = runs_from(model, np.full(len(x0), phase), np.array(x0), cycles, steps)
    shape = (len(MAGNITUDES), 3, 2)
    T = model.surrogate.period
    data = {}
    for i, state in enumerate(STATES):
        series = traj.x[..., i].reshape(shape + (-1,))
        means = series[..., :-1].reshape(shape + (cycles, steps)).mean(axis=-1)
        unit = ("m/s", "m/s", "rad/s", "rad")[i]
        data[state] = (("magnitude", "axis", "sign", "time"), series, {"units": unit, "long_name": f"{state}: "
                       "deviation from the trim state"})
        data[f"{state}_cycle_mean"] = (("magnitude", "axis", "sign", "cycle"), means,
                                       {"units": unit, "long_name": f"cycle mean of {state}"})
    p0 = np.array([[m[j] for j in range(3)] for m in MAGNITUDES.values()])
    return xr.Dataset(data, coords={"magnitude": list(MAGNITUDES), "axis": ["u", "w", "q"], "sign": [1.0, -1.0],
                                    "time": ("time", traj.t * T, {"units": "s"}), "cycle": np.arange(cycles),
                                    "initial_p": (("magnitude", "axis"), p0, {"units": "1", "long_name":
                                                  "initial perturbation over U_ref (u, w) or U_ref / C_m (q)"})},
                      attrs={"start_phase": float(phase), "steps_per_period": steps, "u_ref": model.surrogate.u_ref,
                             "chord": model.surrogate.chord, "period_s": T})


def floquet(model, orbits: dict | None = None) -> dict:
    """Floquet exponents of the surrogate system's periodic orbits, full and linearized loads.

    Parameters
    ----------
    model : SurrogateModel
        The surrogate model.
    orbits : dict, optional
        :func:`periodic_orbits`, computed unless given.

    Returns
    -------
    dict
        Aero form -> exponents [1/s] and orbit details.
    """
    out = {}
    for aero, orbit in (orbits or periodic_orbits(model)).items():
        if orbit.note.startswith("shooting"):
            out[aero] = {"exponents_1_s": None, "note": orbit.note, "stable": None, "largest_real_1_s": None}
            continue
        z = np.asarray(orbit.exponents, dtype=complex)
        out[aero] = {"exponents_1_s": [{"re": float(v.real), "im": float(v.imag)} for v in z], "note": orbit.note,
                     "stable": bool(np.all(z.real < 0)), "largest_real_1_s": float(np.max(z.real))}
    return out


def mean_loads(model) -> dict:
    """The surrogate's cycle-mean loads at the trim state.

    Parameters
    ----------
    model : SurrogateModel
        The surrogate model.

    Returns
    -------
    dict
        Body axes (flapdyn: X forward, Z down [N], M [N m]; seed 002: F_x aft = -X, F_z up = -Z)
        and earth axes (forward, up) [N].
    """
    from flapdyn.studies.trim import earth_components

    s = model.surrogate
    X, Z, M = (float(v) for v in s.equilibrium[:, 0, 0])
    forward, up = earth_components(model.flyer, X, Z)
    return {"X_N": X, "Z_N": Z, "M_N_m": M, "seed_Fx_N": -X, "seed_Fz_N": -Z, "seed_Ty_N_m": M,
            "forward_N": float(forward), "up_N": float(up)}


@dataclass(frozen=True)
class SurrogateStudy:
    """One surrogate system's studies: start phase, perturbation runs, Floquet exponents, mean loads.

    Attributes
    ----------
    label : str
        Name of the model (e.g. full or forewing).
    start : StartPhase
        The start-phase search.
    runs : xarray.Dataset
        :func:`perturbation_runs`.
    floquet : dict
        :func:`floquet`.
    loads : dict
        :func:`mean_loads`.
    range_notes : dict
        "unperturbed", "small", "large" -> where the runs left the identified range.
    """

    label: str
    start: StartPhase
    runs: object
    floquet: dict
    loads: dict
    range_notes: dict                       # unperturbed, small, large -> where the runs left the identified range

    def as_dict(self) -> dict:
        last = {f"{state}_last_cycle_mean": self.runs[f"{state}_cycle_mean"].isel(cycle=-1).values.tolist()
                for state in STATES}
        return {"label": self.label, "start_phase": self.start.as_dict(), "floquet": self.floquet,
                "mean_loads": self.loads, "range_notes": self.range_notes, "perturbations": {"magnitudes": {k: list(v) for k, v in MAGNITUDES.items()},
                                                            "order": "magnitude (small, large), axis (u, w, q), "
                                                                     "sign (+, -)", **last}}


def study_surrogate(model, label: str, cycles: int = CYCLES, steps: int = STEPS) -> SurrogateStudy:
    """Every study of the module docstring for one SurrogateModel.

    Parameters
    ----------
    model : SurrogateModel
        The surrogate model.
    label : str
        Its name in the outputs.
    cycles : int
        Wingbeats per run.
    steps : int
        Steps per wingbeat.

    Returns
    -------
    SurrogateStudy
        The studies.

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Secs 3.2-3.4.
    """
    orbits = periodic_orbits(model)                 # once: the start phase and the exponents share them
    sp = start_phase(model, cycles, steps, orbits["full"])
    runs = perturbation_runs(model, sp.phase, cycles, steps)
    chi0 = model.flyer.trim_state()
    notes = {"unperturbed": model.range_notes(sp.history * state_scales(model) + chi0)}
    for name in MAGNITUDES:
        x = np.stack([runs[state].sel(magnitude=name).values for state in STATES], axis=-1)
        notes[name] = model.range_notes(x + chi0)
    return SurrogateStudy(label, sp, runs, floquet(model, orbits), mean_loads(model), notes)


def studies_dataset(studies: list):
    """The perturbation runs of several studies as one CF-1.10 Dataset with a ``model`` dimension.

    Parameters
    ----------
    studies : list of SurrogateStudy
        The studies.

    Returns
    -------
    xarray.Dataset
        The runs; start phases, Floquet exponents and mean loads as attributes.
    """
    import json

    import xarray as xr

    import flapdyn

    ds = xr.concat([st.runs.drop_vars("time").assign_coords(time_wingbeats=("time", np.arange(st.runs.sizes["time"])
                                                                             / st.runs.attrs["steps_per_period"]))
                    for st in studies], dim="model", combine_attrs="drop")
    ds = ds.assign_coords(model=[st.label for st in studies],
                          start_phase=("model", [st.start.phase for st in studies], {"units": "1"}))
    ds.attrs = {"Conventions": "CF-1.10", "title": "flapdyn surrogate studies (seed 002 Secs 3.2-3.4)",
                "source": f"flapdyn {flapdyn.__version__}",
                "studies": json.dumps([st.as_dict() for st in studies], default=float)}
    return ds
