"""Figures of simulated disturbance responses: time histories with cycle-mean markers (seed 001
Fig. 2B, seed 002 Figs 11-16), the synchronization of the oscillatory body speed with the stroke
position (seed 001 Figs 3A-B, 6A-C) and the first-cycle restoring-moment budget (seed 001
Figs 6E-F, 7).

Compute first, plot second: every function takes data that is already computed (the Dataset of
:func:`flapdyn.studies.simulation.simulate_flyer`, a NetCDF file of it, or a budget result), draws
on the ``ax`` it is given (or on a new figure) and returns the artists it drew, as an object with
named fields, so a caller can restyle them or test the data they carry.

matplotlib is imported inside the functions only (``flapdyn --help`` never loads it); without a
display the Agg backend is selected.
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from flapdyn.analysis import signals
from flapdyn.errors import InputError

FIGURE_SUFFIXES = (".png", ".pdf")
RUN_STYLES = ("-", "--", ":", "-.")
COLORS = {"response": "C0", "cycle_means": "k", "lambda1": "C1", "lambda12": "C2",
          "stroboscopic": "C4", "delta_V_x": "C0", "stroke": "C3", "delta_M_Vx": "C2"}

# variable -> (symbol for the axis label, unit, factor from SI)
VARIABLES = {
    "u": ("forward speed $u$", "m/s", 1.0),
    "w": ("vertical speed $w$", "m/s", 1.0),
    "q": ("pitch rate $q$", "deg/s", 180.0 / math.pi),
    "theta": (r"pitch angle $\theta$", "deg", 180.0 / math.pi),
    "V_x": ("horizontal speed $V_x$", "m/s", 1.0),
    "X": ("force $X$", "N", 1.0),
    "Z": ("force $Z$", "N", 1.0),
    "M": ("pitching moment $M$", "N m", 1.0),
    "phi": (r"stroke angle $\varphi$", "deg", 180.0 / math.pi),
    "tip_arm": ("tip moment arm", "m", 1.0),
    "X_u": ("$X_u$", "1/s", 1.0),
    "M_u": ("$M_u$", "1/(m s)", 1.0),
    "M_w": ("$M_w$", "1/(m s)", 1.0),
    "M_q": ("$M_q$", "1/s", 1.0),
}
AVERAGED_LABELS = {"lambda1": r"averaged $\Lambda_1$", "lambda12": r"averaged $\Lambda_1 + \Lambda_2$"}


# --------------------------------------------------------------------------------------------
# results


@dataclass
class TimeHistoryArtists:
    """What :func:`plot_time_history` drew. ``lines[(variable, run)][role]`` with role one of
    ``response`` (the full response), ``cycle_means`` (markers at mid-cycle), ``lambda1``,
    ``lambda12`` (averaged-system responses, when the Dataset has them), ``stroboscopic`` (on
    request) and ``stop`` (a vertical
    line where a diverged run ended)."""

    figure: object
    axes: tuple
    lines: dict = field(default_factory=dict)
    legend: object = None

    def line(self, variable: str, role: str = "response", run: int | None = None):
        """The artist of ``role`` for ``variable`` (of the first run drawn when ``run`` is None)."""
        if run is None:
            run = next(r for (v, r) in self.lines if v == variable)
        return self.lines[(variable, run)][role]


@dataclass
class SynchronizationArtists:
    """What :func:`plot_synchronization` drew: ``lines`` with ``delta_V_x`` (Delta V_x / (R/T)),
    ``stroke`` (tip moment arm / R) and, on request, ``delta_M_Vx`` (Delta M_Vx * R T); ``twin``
    is the right-hand axis of the stroke position (None for the portrait); ``downstroke`` the
    shaded spans; ``split`` says how Delta V_x was obtained."""

    figure: object
    ax: object
    twin: object
    lines: dict
    downstroke: list
    split: str
    wing_length_m: float
    legend: object = None


@dataclass
class BudgetArtists:
    """What :func:`plot_budget` drew: ``bars[label]`` (one Rectangle per term), the ``values``
    plotted and their ``labels`` in order."""

    figure: object
    ax: object
    bars: dict
    labels: tuple
    values: tuple
    legend: object = None


@dataclass
class SimulationFigure:
    """:func:`figure_for_simulation`'s figure, its panels' artists and the file it wrote."""

    figure: object
    time_history: TimeHistoryArtists
    synchronization: SynchronizationArtists | None   # None when the run has no finite wingbeat
    path: Path | None


# --------------------------------------------------------------------------------------------
# matplotlib, lazily


def lazy_pyplot():
    """matplotlib.pyplot, imported on first use; the Agg backend on a Linux machine without a
    display unless MPLBACKEND or an earlier pyplot import chose one."""
    import matplotlib

    headless = sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    if headless and "MPLBACKEND" not in os.environ and "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _new_axes(n: int, *, figsize, sharex=True):
    plt = lazy_pyplot()
    fig, axes = plt.subplots(n, 1, figsize=figsize, sharex=sharex, squeeze=False, layout="constrained")
    return fig, tuple(axes[:, 0])


def _as_dataset(ds):
    """A Dataset, or the Dataset stored in a NetCDF file (read into memory, file closed)."""
    if isinstance(ds, (str, os.PathLike)):
        import xarray as xr

        path = Path(ds)
        if not path.is_file():
            raise InputError("dataset", str(path), "no such NetCDF file")
        with xr.open_dataset(path) as opened:
            return opened.load()
    if not hasattr(ds, "data_vars") or "theta" not in ds:
        raise InputError("dataset", type(ds).__name__, "needs the xarray Dataset of simulate_flyer or its NetCDF path")
    return ds


def _runs(ds, run) -> list[int]:
    runs = [run] if isinstance(run, (int, np.integer)) else list(run)
    n = ds.sizes["run"]
    for r in runs:
        if not (isinstance(r, (int, np.integer)) and 0 <= r < n):
            raise InputError("run", r, f"allowed: an integer in [0, {n - 1}]")
    return [int(r) for r in runs]


def _axis_label(name: str) -> str:
    text, unit, _ = VARIABLES.get(name, (name, "", 1.0))
    return f"{text} [{unit}]" if unit else text


def _scale(name: str) -> float:
    return VARIABLES.get(name, ("", "", 1.0))[2]


def disturbance_label(ds, run: int = 0) -> str:
    """'theta0 = 30 deg, q0 = -60 deg/s' from the Dataset's ``disturbance`` row (nonzero parts)."""
    d = ds["disturbance"].values[run]
    parts = []
    for value, text, unit, k in zip(d, ("u_0", "w_0", "q_0", r"\theta_0"), ("m/s", "m/s", "deg/s", "deg"),
                                    (1.0, 1.0, 180 / math.pi, 180 / math.pi)):
        if value != 0:
            parts.append(f"${text}$ = {value * k:.3g} {unit}")
    return ", ".join(parts) or "no disturbance"


def _averaged_series(ds, name: str, order: int, run: int):
    """The averaged-system response of ``name`` (a state or V_x) in SI, or None."""
    key = f"averaged_lambda{order}"
    if key not in ds or name not in ("u", "w", "q", "theta", "V_x"):
        return None
    a = ds[key].isel(run=run)
    if name == "V_x":
        th = a.sel(state="theta").values
        return a.sel(state="u").values * np.cos(th) + a.sel(state="w").values * np.sin(th)
    return a.sel(state=name).values


# --------------------------------------------------------------------------------------------
# time histories (seed 001 Fig. 2B, seed 002 Figs 11-16)


def plot_time_history(ds, variables=("theta", "q", "V_x"), ax=None, run=0, *, averaged: bool = True,
                      markers: bool = True, stroboscopic: bool = False, legend: bool = True,
                      title: str | None = None) -> TimeHistoryArtists:
    """Time history of each variable: the full response (line), its per-wingbeat means as circle
    markers at mid-cycle (seed 002 Figs 11-16) and, when the Dataset has them and ``averaged``,
    the responses of the averaged systems Lambda_1 and Lambda_1 + Lambda_2 from the same initial
    state (seed 001 Fig. 2B).

    ds: Dataset of ``simulate_flyer`` or the path of its NetCDF file. variables: names of (run,
    time) or (time) variables; angles are drawn in degrees [deg, deg/s], the rest in SI.
    ax: None (a new figure, one row per variable), one Axes (one variable) or a sequence of Axes
    of the same length as ``variables``. run: one run index or several (drawn solid, dashed, ...).
    stroboscopic: also mark the samples x(kT) at the start of each wingbeat, which is what the
    averaged systems approximate (chronological averaging), as small dots.
    Averaged responses that leave the range of the full response by far are clipped by the axis
    limits, so they do not flatten the full one.
    """
    ds = _as_dataset(ds)
    variables = (variables,) if isinstance(variables, str) else tuple(variables)
    for name in variables:
        if name not in ds or ds[name].dims not in (("run", "time"), ("time",)):
            allowed = [k for k, v in ds.data_vars.items() if v.dims in (("run", "time"), ("time",))]
            raise InputError("variable", name, "allowed: " + ", ".join(allowed))
    runs = _runs(ds, run)
    if ax is None:
        fig, axes = _new_axes(len(variables), figsize=(7.0, 1.9 + 1.7 * len(variables)))
    else:
        axes = (ax,) if hasattr(ax, "plot") else tuple(np.asarray(ax, dtype=object).ravel())
        if len(axes) != len(variables):
            raise InputError("ax", f"{len(axes)} axes", f"needs one Axes per variable ({len(variables)})")
        fig = axes[0].figure
    from flapdyn.studies.simulation import cycle_means

    means = cycle_means(ds) if markers else None
    t = ds["time"].values
    out = TimeHistoryArtists(fig, axes)
    for a, name in zip(axes, variables):
        k = _scale(name)
        visible = []
        for i, r in enumerate(runs):
            style = RUN_STYLES[i % len(RUN_STYLES)]
            tag = f" ({disturbance_label(ds, r)})" if len(runs) > 1 else ""
            var = ds[name]
            y = (var.isel(run=r).values if "run" in var.dims else var.values) * k
            roles = {"response": a.plot(t, y, style, color=COLORS["response"], lw=1.0,
                                        label="full response" + tag)[0]}
            visible.append(y)
            if means is not None and name in means:
                ym = means[name].isel(run=r).values * k
                roles["cycle_means"] = a.plot(means["cycle_mid_time"].values, ym, "o", ms=4, mfc="none",
                                              color=COLORS["cycle_means"], label="cycle mean" + tag)[0]
                visible.append(ym)
            if stroboscopic:
                idx = _stroboscopic_index(ds)
                roles["stroboscopic"] = a.plot(t[idx], y[idx], ".", ms=5, color=COLORS["stroboscopic"],
                                               label="start of wingbeat $x(kT)$" + tag)[0]
            if averaged:
                for order, role in ((1, "lambda1"), (2, "lambda12")):
                    ya = _averaged_series(ds, name, order, r)
                    if ya is not None:
                        roles[role] = a.plot(t, ya * k, style, color=COLORS[role], lw=1.4,
                                             label=AVERAGED_LABELS[role] + tag)[0]
            if _stopped(ds, r):
                stop = float(ds["stop_time"].values[r])
                roles["stop"] = a.axvline(stop, color="r", ls=":", lw=1, label=f"stopped at t = {stop:.3g} s")
            out.lines[(name, r)] = roles
        _clip_to(a, np.concatenate([np.ravel(v) for v in visible]))
        a.set_ylabel(_axis_label(name))
        a.grid(True, lw=0.4, alpha=0.5)
    axes[-1].set_xlabel("time $t$ [s]")
    if title is None:
        flyer = ds.attrs.get("flyer", "")
        title = f"{flyer}: {disturbance_label(ds, runs[0])}" if len(runs) == 1 else flyer
    if title:
        axes[0].set_title(title, fontsize="medium")
    if legend:
        out.legend = axes[0].legend(fontsize="small", ncol=2, loc="best", framealpha=0.85)
    return out


def _stroboscopic_index(ds) -> np.ndarray:
    t = ds["time"].values
    T = float(ds.attrs["period_s"])
    return np.array([int(np.argmin(np.abs(t - k * T))) for k in range(int(ds.attrs["cycles"]) + 1)])


def _clip_to(ax, data: np.ndarray, factor: float = 1.0):
    """Keep the y range on ``data`` (plus ``factor`` times its span each side) if the other lines
    go far beyond it; leave matplotlib's autoscale alone otherwise."""
    data = data[np.isfinite(data)]
    if data.size == 0:
        return
    lo, hi = float(data.min()), float(data.max())
    span = max(hi - lo, 1e-12 * max(abs(lo), abs(hi), 1.0))
    cur_lo, cur_hi = ax.get_ylim()
    if cur_lo < lo - (1 + factor) * span or cur_hi > hi + (1 + factor) * span:
        ax.set_ylim(max(cur_lo, lo - factor * span), min(cur_hi, hi + factor * span))


# --------------------------------------------------------------------------------------------
# synchronization of Delta V_x with the stroke position (seed 001 Figs 3A-B, 6A-C)


def wing_length(ds) -> float:
    """Wing length R [m]: the Dataset's ``wing_length_m`` attribute, else the least-squares fit
    tip_arm = a + R sin(phi) + b cos(phi) sign(phi') of its stroke geometry."""
    if "wing_length_m" in ds.attrs:
        return float(ds.attrs["wing_length_m"])
    phi, tip, t = ds["phi"].values, ds["tip_arm"].values, ds["time"].values
    s = np.sign(np.gradient(phi, t))
    basis = np.stack([np.ones_like(phi), np.sin(phi), np.cos(phi) * s], axis=1)
    coef = np.linalg.lstsq(basis, tip, rcond=None)[0]
    return float(abs(coef[1]))


SPLITS = ("cycle_mean", "running_mean", "bandpass")   # the names of studies.budget


def oscillatory_part(ds, name: str = "V_x", run: int = 0, split: str = "cycle_mean") -> tuple[np.ndarray, str]:
    """(oscillatory part of ``name`` [SI], how it was split).

    split "cycle_mean": the signal minus its per-wingbeat means joined by straight lines at
    mid-wingbeat (signals.interpolated_cycle_mean; good from the first wingbeat on). "running_mean": minus the
    running one-period mean of ``flapdyn.analysis.signals`` (its window is held inside the record,
    so the first and last half wingbeats carry the drift). "bandpass": the zero-phase 8th-order
    Butterworth band-pass 1.5-2.5 f of seed 001 (``signals.bandpass_split``): it keeps the second
    harmonic only, drops the component at the wingbeat frequency, is unreliable within about two
    wingbeats of either end, and refuses runs shorter than about 3 wingbeats (InputError).
    """
    if split not in SPLITS:
        raise InputError("split", split, "allowed: " + ", ".join(SPLITS))
    var = ds[name]
    y = var.isel(run=run).values if "run" in var.dims else var.values
    t = ds["time"].values
    T = float(ds.attrs["period_s"])
    bad = np.flatnonzero(~np.isfinite(y))
    n_ok = len(y) if bad.size == 0 else int(bad[0])
    cycles = int(np.floor(t[n_ok - 1] / T + 1e-9)) if n_ok else 0
    if cycles < 1:
        raise InputError(name, f"run {run}: finite for {t[n_ok - 1] / T if n_ok else 0:.3g} wingbeats",
                         "the slow/oscillatory split needs at least one finite wingbeat")
    end = int(np.argmin(np.abs(t - cycles * T))) + 1 if n_ok < len(y) else len(y)
    out = np.full(len(y), np.nan)
    ts, ys = t[:end], y[:end]
    if split == "cycle_mean":
        out[:end] = ys - signals.interpolated_cycle_mean(ts, ys, T)
        how = "minus cycle means (interpolated)"
    else:
        if split == "running_mean":
            parts = signals.cycle_mean_split(ts, ys, T, window="running")
        else:
            parts = signals.bandpass_split(ts, ys, float(ds.attrs["frequency_hz"]))
        out[:end] = parts.oscillatory
        how = parts.method
    if end < len(y):
        how += f", first {cycles} wingbeats (then non-finite)"
    return out, how


AUTO_BANDPASS_CYCLES = 7     # finite wingbeats from which split="auto" band-passes (window 2-5)


def plot_synchronization(ds, ax=None, run=0, *, cycles=None, kind: str = "time", flip: bool = False,
                         reference_run: int | None = None, split: str = "auto", derivative: bool = False,
                         shade: bool = True, legend: bool = True) -> SynchronizationArtists:
    """The oscillatory part Delta V_x of the body's horizontal speed, normalized by R/T, with the
    stroke position: the moment arm from the wing-tip quarter-chord point to the CG along the body
    axis, normalized by R (seed 001 Fig. 3B; Fig. 6A-C for the measured moth).

    kind "time": both against t/T, the stroke position on a right-hand axis, downstrokes shaded;
    with ``derivative`` also Delta M_Vx * R T (the oscillatory part of M_u, = M_Vx at hover; Fig.
    3A). kind "portrait": Delta V_x against the stroke position, one loop per wingbeat.

    split: how Delta V_x is taken from V_x (see :func:`oscillatory_part`); "auto" (default) uses
    seed 001's band-pass 1.5-2.5 f when the run has at least 7 finite wingbeats, else the
    cycle-mean split. The band-pass keeps the second harmonic, whose pattern is the one seed 001
    Fig. 6 (a)-(f) describes: in the downstroke Delta V_x has the opposite sign of the arm (wing
    behind the CG: Delta V_x > 0), in the upstroke the same sign. The cycle-mean split also keeps
    the component at the wingbeat frequency, which is in anti-phase with the arm.
    cycles: (first, last) wingbeats shown, "all", or None (default): 2-5 for the band-pass (its
    output within about two wingbeats of the record's ends is unreliable), else 0-3.
    flip: plot -Delta V_x (seed 001 does for pitch-down disturbances). reference_run: a run of
    the same Dataset (typically the undisturbed one) whose Delta V_x is subtracted, leaving the
    part the disturbance causes; without it Delta V_x includes the flyer's own wingbeat
    oscillation (as in seed 001, whose simulations start from rest at hover).
    """
    ds = _as_dataset(ds)
    if kind not in ("time", "portrait"):
        raise InputError("kind", kind, "allowed: time, portrait")
    if split not in SPLITS + ("auto",):
        raise InputError("split", split, "allowed: auto, " + ", ".join(SPLITS))
    (r,) = _runs(ds, run)
    runs = [r] + ([] if reference_run is None else _runs(ds, reference_run))
    T = float(ds.attrs["period_s"])
    R = wing_length(ds)
    if split == "auto":
        split = "bandpass" if min(_finite_cycles(ds, k) for k in runs) >= AUTO_BANDPASS_CYCLES else "cycle_mean"
    if cycles is None:
        cycles = (2, 5) if split == "bandpass" else (0, 3)
    elif isinstance(cycles, str) and cycles == "all":
        cycles = (0, int(ds.attrs["cycles"]))
    dv, how = oscillatory_part(ds, "V_x", r, split)
    if reference_run is not None:
        r_ref = runs[1]
        dv = dv - oscillatory_part(ds, "V_x", r_ref, split)[0]
        how += f", minus run {r_ref} ({disturbance_label(ds, r_ref)})"
    dv = -dv if flip else dv
    t = ds["time"].values
    n = int(ds.attrs["cycles"])
    try:
        c0, c1 = max(0, int(cycles[0])), min(n, int(cycles[1]))
    except (TypeError, ValueError, IndexError):
        raise InputError("cycles", cycles, "allowed: (first, last) wingbeats, 'all' or None") from None
    if c1 <= c0:
        raise InputError("cycles", cycles, f"needs first < last within [0, {n}]")
    sel = (t >= c0 * T - 1e-12) & (t <= c1 * T + 1e-12)
    tt = t[sel] / T
    y_v = dv[sel] / (R / T)
    y_s = ds["tip_arm"].values[sel] / R
    if ax is None:
        fig, (ax,) = _new_axes(1, figsize=(7.0, 3.4) if kind == "time" else (4.6, 4.2))
    fig = ax.figure
    sym = (r"-\Delta V_x" if flip else r"\Delta V_x") + ("'" if reference_run is not None else "")
    lines, spans, twin = {}, [], None
    if kind == "time":
        lines["delta_V_x"] = ax.plot(tt, y_v, color=COLORS["delta_V_x"], lw=1.3, label=f"${sym}$/(R/T)")[0]
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_xlabel("time $t/T$ [wingbeats]")
        ax.set_ylabel(f"${sym}$ / (R/T)", color=COLORS["delta_V_x"])
        twin = ax.twinx()
        lines["stroke"] = twin.plot(tt, y_s, color=COLORS["stroke"], lw=1.1, ls="--",
                                    label="stroke position / R")[0]
        if derivative and "M_u" in ds:
            mu = ds["M_u"].values
            lines["delta_M_Vx"] = twin.plot(tt, (mu - signals.per_cycle_mean(ds["time"].values, mu, T))[sel] * R * T,
                                            color=COLORS["delta_M_Vx"], lw=1.0, ls=":",
                                            label=r"$\Delta M_{V_x}$ RT")[0]
        twin.set_ylabel("stroke position / R" + (r", $\Delta M_{V_x}$ RT" if "delta_M_Vx" in lines else ""),
                        color=COLORS["stroke"])
        _symmetric(ax, headroom=1.45 if legend else 1.05)
        _symmetric(twin, headroom=1.45 if legend else 1.05)
        if shade:
            spans = _shade_downstrokes(ax, t[sel] / T, ds["phi"].values[sel])
        ax.set_xlim(tt[0], tt[-1])
        handles = list(lines.values()) + (spans[:1] if spans else [])
        if legend:
            # on the twin, which is drawn last, so no line crosses the legend
            ax_legend = twin.legend(handles, [h.get_label() for h in handles], fontsize="small", loc="upper center",
                                    ncol=2, framealpha=0.9)
        else:
            ax_legend = None
    else:
        lines["delta_V_x"] = ax.plot(y_s, y_v, color=COLORS["delta_V_x"], lw=1.0, label=f"wingbeats {c0}-{c1}")[0]
        lines["start"] = ax.plot(y_s[:1], y_v[:1], "o", color="k", ms=4, label="start")[0]
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.axvline(0.0, color="0.5", lw=0.6)
        ax.set_xlabel("stroke position (tip arm) / R")
        ax.set_ylabel(f"${sym}$ / (R/T)")
        ax_legend = ax.legend(fontsize="small") if legend else None
    ax.set_title(f"{ds.attrs.get('flyer', '')}: {disturbance_label(ds, r)}", fontsize="medium")
    return SynchronizationArtists(fig, ax, twin, lines, spans, how, R, ax_legend)


def _finite_cycles(ds, run: int) -> int:
    """Whole wingbeats of run ``run`` before its V_x turns non-finite."""
    v = ds["V_x"].values[run]
    t = ds["time"].values
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size == 0:
        return int(ds.attrs["cycles"])
    return int(np.floor(t[bad[0] - 1] / float(ds.attrs["period_s"]) + 1e-9)) if bad[0] > 0 else 0


def _symmetric(ax, headroom: float = 1.05):
    """Symmetric y limits about zero; the data fill 1/headroom of each half (room for a legend)."""
    lines = [ln.get_ydata() for ln in ax.get_lines() if len(np.atleast_1d(ln.get_ydata())) > 2]
    data = np.concatenate([np.asarray(v, float) for v in lines]) if lines else np.array([1.0])
    data = data[np.isfinite(data)]
    m = float(np.max(np.abs(data))) if data.size else 1.0
    m = m if m > 0 else 1.0
    ax.set_ylim(-headroom * m, headroom * m)


def _shade_downstrokes(ax, tt: np.ndarray, phi: np.ndarray) -> list:
    """Light spans where the stroke angle increases (downstroke: the wing moves forward)."""
    down = np.gradient(phi, tt) > 0
    spans = []
    edges = np.flatnonzero(np.diff(down.astype(int))) + 1
    bounds = np.concatenate([[0], edges, [len(tt) - 1]])
    for a, b in zip(bounds[:-1], bounds[1:]):
        if down[a]:
            spans.append(ax.axvspan(tt[a], tt[min(b, len(tt) - 1)], color="0.88", lw=0, zorder=0,
                                    label="downstroke" if not spans else None))
    return spans


# --------------------------------------------------------------------------------------------
# restoring-moment budget (seed 001 Figs 6E-F, 7)


BUDGET_PARTS = ("averaged", "vibrational", "cross", "total")
BUDGET_GROUPS = (("stiffness", "stiffness (due to $V_x$)"), ("damping", "damping (due to $q$)"))
BUDGET_COLORS = {"averaged": "C0", "vibrational": "C3", "cross": "0.75", "total": "0.3", "aerodynamic": "C2"}
BUDGET_LABELS = {"averaged": r"averaged $\bar M \bar x$", "vibrational": r"vibrational $\Delta M \Delta x$",
                 "cross": r"cross $\bar M \Delta x + \Delta M \bar x$", "total": "total $M x$",
                 "aerodynamic": "whole aerodynamic moment"}


def plot_budget(budget_result, ax=None, *, parts=BUDGET_PARTS, aerodynamic: bool = True, values: bool = True,
                title: str | None = None) -> BudgetArtists:
    """Bars of the first-cycle restoring pitching moment (seed 001 Figs 6E-F, 7): for the
    stiffness due to V_x (M_Vx V_x) and the pitch damping due to q (M_q q), the averaged term
    (M_bar x_bar, what direct averaging keeps), the vibrational one (Delta M Delta x), the cross
    terms and the total, each normalized by the disturbance and by I_y / T^2; negative bars oppose
    the disturbance (restoring).

    budget_result: a ``flapdyn.studies.budget.RestoringBudget`` (its ``terms``: averaged_,
    vibrational_, total_stiffness / _damping, stiffness_ / damping_cross, aerodynamic_total), drawn as two groups of
    ``parts`` plus, with ``aerodynamic``, the whole aerodynamic moment of the disturbance for
    scale; or a plain mapping {label: value}, drawn as one bar per entry in order.
    values: write each bar's value on it. Returns the bars by term name (or label).
    """
    if ax is None:
        fig, (ax,) = _new_axes(1, figsize=(6.4, 3.8))
    fig = ax.figure
    terms = getattr(budget_result, "terms", None)
    if hasattr(terms, "items") and any(k.endswith("_stiffness") for k in terms):
        return _grouped_budget(budget_result, terms, ax, fig, parts, aerodynamic, values, title)
    labels, heights = _budget_items(budget_result)
    x = np.arange(len(labels))
    rects = ax.bar(x, heights, color=[_budget_color(lbl) for lbl in labels], edgecolor="k", lw=0.6)
    if values:
        ax.bar_label(rects, fmt="%.3g", fontsize="x-small", padding=2)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(x, labels, rotation=20, ha="right", fontsize="small")
    ax.set_ylabel("restoring moment [normalized]")
    ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    if title:
        ax.set_title(title, fontsize="medium")
    return BudgetArtists(fig, ax, dict(zip(labels, rects)), tuple(labels), tuple(heights))


def _grouped_budget(result, terms, ax, fig, parts, aerodynamic, values, title) -> BudgetArtists:
    parts = tuple(parts)
    bad = [p for p in parts if p not in BUDGET_PARTS]
    if bad or not parts:
        raise InputError("parts", parts, "allowed: a non-empty selection of " + ", ".join(BUDGET_PARTS))
    width = 0.8 / len(parts)
    bars, names, heights, containers = {}, [], [], []
    centers = []
    for g, (group, _) in enumerate(BUDGET_GROUPS):
        centers.append(g)
        for i, part in enumerate(parts):
            name = f"{group}_cross" if part == "cross" else f"{part}_{group}"
            if name not in terms:
                raise InputError("budget", f"no term {name!r}", "needs the terms of studies.budget.RestoringBudget")
            v = float(terms[name])
            cont = ax.bar(g + (i - (len(parts) - 1) / 2) * width, v, width * 0.95, color=BUDGET_COLORS[part],
                          edgecolor="k", lw=0.6, label=BUDGET_LABELS[part] if g == 0 else None)
            containers.append(cont)
            bars[name] = cont[0]
            names.append(name)
            heights.append(v)
    ticks = [lbl for _, lbl in BUDGET_GROUPS]
    if aerodynamic and "aerodynamic_total" in terms:
        g = len(BUDGET_GROUPS)
        v = float(terms["aerodynamic_total"])
        cont = ax.bar(g, v, width * 0.95, color=BUDGET_COLORS["aerodynamic"], edgecolor="k", lw=0.6,
                      label=BUDGET_LABELS["aerodynamic"])
        containers.append(cont)
        bars["aerodynamic_total"] = cont[0]
        names.append("aerodynamic_total")
        heights.append(v)
        centers.append(g)
        ticks.append("whole aerodynamic\nmoment")
    if values:
        for cont in containers:
            ax.bar_label(cont, fmt="%.2g", fontsize="x-small", padding=2, rotation=90)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(centers, ticks, fontsize="small")
    delta_text = getattr(result, "delta_text", "")
    ax.set_ylabel("first-cycle moment  $\\langle p \\rangle T^2/\\delta$\n(negative: restoring)", fontsize="small")
    ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    lo, hi = ax.get_ylim()
    pad = 0.2 * (hi - lo)
    ax.set_ylim(lo - (pad if lo < 0 else 0), hi + (pad if hi > 0 else 0))
    if title is None:
        d = getattr(result, "disturbance", {}) or {}
        symbols = {"u0_m_s": ("u_0", "m/s"), "w0_m_s": ("w_0", "m/s"), "q0_deg_s": ("q_0", "deg/s"),
                   "theta0_deg": (r"\theta_0", "deg")}
        shown = [f"${symbols[k][0]}$ = {v:.3g} {symbols[k][1]}" for k, v in d.items() if v and k in symbols]
        title = f"{getattr(result, 'flyer', '')}: " + (", ".join(shown) or "no disturbance")
        title += f"  ($\\delta$: {delta_text.split(' = ')[0]})" if delta_text else ""
    if title:
        ax.set_title(title, fontsize="medium")
    legend = ax.legend(fontsize="x-small", loc="best", framealpha=0.9)
    return BudgetArtists(fig, ax, bars, tuple(names), tuple(heights), legend)


def _budget_color(label: str) -> str:
    low = label.lower()
    if "vib" in low or "delta" in low or "osc" in low:
        return BUDGET_COLORS["vibrational"]
    if "aver" in low or "bar" in low or "mean" in low:
        return BUDGET_COLORS["averaged"]
    return "0.6"


def _budget_items(result) -> tuple[list[str], list[float]]:
    """(labels, values) from a mapping {label: number} (or an object with such ``terms``)."""
    terms = getattr(result, "terms", None)
    if hasattr(terms, "items"):
        result = terms
    if not hasattr(result, "items"):
        raise InputError("budget", type(result).__name__, "needs a budget result or a mapping {label: value}")
    labels, values = [], []
    for k, v in result.items():
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
            continue
        labels.append(str(k))
        values.append(float(v))
    if not labels:
        raise InputError("budget", "no numeric terms", "needs at least one {label: number}")
    return labels, values


# --------------------------------------------------------------------------------------------
# stability of one analysis: rates of every method, Floquet multipliers, mode shapes

# method key -> (marker, colour, size); the trusted method stands out
METHOD_STYLES = {"direct_averaging": ("s", "C0", 6), "second_order_hover": ("o", "C2", 6),
                 "second_order_equilibrium": ("D", "C8", 5), "third_order_equilibrium": ("P", "C4", 7),
                 "floquet_ltp_hover": ("^", "C1", 7), "floquet_periodic_orbit": ("*", "C3", 11)}


@dataclass
class StabilityArtists:
    """What :func:`plot_rates` or :func:`plot_multipliers` drew: ``points[method key]`` (one
    Line2D of markers per method), ``unit_circle`` (multipliers only) and the legend."""

    figure: object
    ax: object
    points: dict
    unit_circle: object = None
    legend: object = None


def _method_rates(analysis) -> list[tuple[str, str, np.ndarray]]:
    """(key, label, rates [1/s]) of every method that gave rates; direct averaging alone when the
    analysis has no stability report."""
    if analysis.stability is None:
        return [("direct_averaging", "direct averaging", np.asarray(analysis.averaged.eigenvalues, dtype=complex))]
    return [(m.key, m.label, np.asarray(m.rates, dtype=complex)) for m in analysis.stability.methods
            if m.rates is not None]


def _axes(ax, figsize):
    if ax is not None:
        return ax.figure, ax
    plt = lazy_pyplot()
    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    return fig, ax


def plot_rates(analysis, ax=None, *, legend: bool = True) -> StabilityArtists:
    """The rates of every stability method in the complex plane: eigenvalues of the averaged
    systems (direct, second-order at hover and at its equilibrium, third-order) and Floquet
    exponents (linear periodic system about hover, true periodic orbit, the trusted one drawn as
    large stars). Right of the imaginary axis is unstable.

    Parameters
    ----------
    analysis : flapdyn.studies.report.Analysis
        Computed by :func:`flapdyn.studies.report.analyze`; without its stability report only
        the direct-averaging eigenvalues are drawn.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    legend : bool
        Draw a legend naming the methods.

    Returns
    -------
    StabilityArtists
        The figure, the axes and one marker line per method key.
    """
    fig, ax = _axes(ax, (6.0, 4.8))
    points = {}
    for key, label, rates in _method_rates(analysis):
        marker, color, size = METHOD_STYLES.get(key, ("o", "0.3", 6))
        filled = key in ("direct_averaging", "floquet_periodic_orbit")
        (points[key],) = ax.plot(rates.real, rates.imag, marker, ls="none", ms=size, color=color,
                                 mfc=color if filled else "none", mew=1.3, label=label, zorder=3)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.axhline(0.0, color="0.6", lw=0.5)
    lo, hi = ax.get_xlim()
    hi = max(hi, 0.08 * (hi - lo))
    ax.axvspan(0.0, hi, color="C3", alpha=0.06, lw=0)         # the unstable half-plane
    ax.set_xlim(lo, hi)
    ax.set_xlabel(r"Re $\lambda$ [1/s]")
    ax.set_ylabel(r"Im $\lambda$ [rad/s]")
    ax.set_title("Eigenvalues and Floquet exponents (right of the axis: unstable)", fontsize="medium")
    leg = (ax.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=2, frameon=False)
           if legend and points else None)
    return StabilityArtists(fig, ax, points, legend=leg)


def plot_multipliers(analysis, ax=None, *, legend: bool = True, averaged: bool = True) -> StabilityArtists:
    """Floquet multipliers with the unit circle (outside it: unstable): those of the linear
    periodic system about hover and of the true periodic orbit and, with ``averaged``, the
    multipliers exp(lambda T) that the averaged systems' eigenvalues imply over one wingbeat T
    (open markers).

    Parameters
    ----------
    analysis : flapdyn.studies.report.Analysis
        With its stability report (``analyze(..., stability=True)``).
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    legend : bool
        Draw a legend naming the methods.
    averaged : bool
        Also draw exp(lambda T) of the averaged methods.

    Returns
    -------
    StabilityArtists
        The figure, the axes, one marker line per method key and the unit circle.

    Raises
    ------
    InputError
        When the analysis has no stability report.
    """
    st = analysis.stability
    if st is None:
        raise InputError("analysis", "no stability report", "Floquet multipliers need analyze(..., stability=True)")
    fig, ax = _axes(ax, (4.8, 5.2))
    T = float(st.orbit.period)
    points, drawn = {}, []
    for m in st.methods:
        if m.rates is None:
            continue
        if m.key == "floquet_ltp_hover":
            mu, label = np.asarray(st.ltp.multipliers), m.label
        elif m.key == "floquet_periodic_orbit":
            mu, label = np.asarray(st.orbit.multipliers), m.label
        elif averaged:
            mu, label = np.exp(np.asarray(m.rates, dtype=complex) * T), rf"{m.label}: $e^{{\lambda T}}$"
        else:
            continue
        drawn.append((m.key, label, np.asarray(mu, dtype=complex)))
    angle = np.linspace(0.0, 2 * math.pi, 721)
    (circle,) = ax.plot(np.cos(angle), np.sin(angle), color="k", lw=0.9, label="unit circle")
    for key, label, mu in drawn:
        points[key] = _multiplier_markers(ax, key, mu, label)
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.axvline(0.0, color="0.6", lw=0.5)
    ax.set_aspect("equal", adjustable="datalim")
    every = np.concatenate([mu for _, _, mu in drawn]) if drawn else np.zeros(0, complex)
    zoomed = _zoom_on(ax, every)
    if zoomed:                      # the whole circle in a corner, the points where they are
        inset = ax.inset_axes([0.02, 0.02, 0.3, 0.3])
        inset.plot(np.cos(angle), np.sin(angle), color="k", lw=0.7)
        for key, _, mu in drawn:
            _multiplier_markers(inset, key, mu, None, scale=0.5)
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        inset.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.4", lw=0.6)
        inset.set_xlim(-1.15 * max(1, np.abs(every).max()), 1.15 * max(1, np.abs(every).max()))
        inset.set_ylim(inset.get_xlim())
        inset.set_aspect("equal")
        inset.set_xticks([])
        inset.set_yticks([])
        inset.set_facecolor((1, 1, 1, 0.85))
    ax.set_xlabel(r"Re $\mu$")
    ax.set_ylabel(r"Im $\mu$")
    ax.set_title(f"Floquet multipliers over one wingbeat (T = {T * 1e3:.3g} ms)" + (", zoomed" if zoomed else ""),
                 fontsize="medium")
    leg = (ax.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=1, frameon=False)
           if legend and points else None)
    return StabilityArtists(fig, ax, points, circle, leg)


def _multiplier_markers(ax, key, mu, label, scale: float = 1.0):
    marker, color, size = METHOD_STYLES.get(key, ("o", "0.3", 6))
    filled = key.startswith("floquet")
    (line,) = ax.plot(mu.real, mu.imag, marker, ls="none", ms=size * scale, color=color,
                      mfc=color if filled else "none", mew=1.3 * scale, label=label, zorder=3)
    return line


def _zoom_on(ax, mu) -> bool:
    """Zoom onto the multipliers when they crowd a small part of the circle (the usual case:
    all of them near +1); the unit circle's arc through them stays visible."""
    if mu.size == 0 or not np.all(np.isfinite(mu)):
        return False
    x0, x1, y0, y1 = mu.real.min(), mu.real.max(), mu.imag.min(), mu.imag.max()
    x0, x1 = min(x0, 1.0), max(x1, 1.0)            # keep the point +1 of the circle in view
    span = max(x1 - x0, y1 - y0, 0.2)
    if span > 1.2:
        return False
    cx, cy, half = 0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.62 * span
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
    ax.set_aspect("equal", adjustable="box")
    return True


def plot_mode_shape(mode, ax=None, *, state_names=("u", "w", "q", "theta"), title: str | None = None) -> dict:
    """A phasor diagram of one mode shape: each state's component of the eigenvector as an arrow
    (length its magnitude, angle its phase) on polar axes.

    Parameters
    ----------
    mode : flapdyn.analysis.modes.Mode
        Its ``eigenvector`` is in scaled states (u / U_ref, w / U_ref, q c / U_ref, theta [rad]),
        largest component 1.
    ax : matplotlib.projections.polar.PolarAxes, optional
        Polar axes to draw on (default: a new figure).
    state_names : sequence of str
        The states' labels.
    title : str, optional
        Axes title (default: the eigenvalue [1/s] and the motion).

    Returns
    -------
    dict
        ``{state: annotation artist}``.
    """
    if ax is None:
        plt = lazy_pyplot()
        fig = plt.figure(figsize=(3.2, 3.4), layout="constrained")
        ax = fig.add_subplot(projection="polar")
    v = np.asarray(mode.eigenvector, dtype=complex)
    arrows = {}
    for i, (name, z) in enumerate(zip(state_names, v)):
        color = f"C{i}"
        arrows[name] = ax.annotate("", xy=(np.angle(z), abs(z)), xytext=(0.0, 0.0),
                                   arrowprops=dict(arrowstyle="-|>", color=color, lw=1.6))
        if abs(z) > 0.02:
            ax.text(np.angle(z), abs(z) + 0.12, _STATE_SYMBOLS.get(name, name), color=color, ha="center",
                    va="center", fontsize="small")
    ax.set_ylim(0.0, 1.25)
    ax.set_yticks([0.5, 1.0])
    ax.set_yticklabels([])
    ax.tick_params(labelsize="x-small")
    lam = mode.eigenvalue
    if title is None:
        text = (f"{lam.real:.4g} ± {abs(lam.imag):.4g}i" if mode.is_oscillatory else f"{lam.real:.4g}")
        title = f"{text} 1/s\n{mode.motion}"
    ax.set_title(title, fontsize="small")
    return arrows


_STATE_SYMBOLS = {"u": r"$u$", "w": r"$w$", "q": r"$q$", "theta": r"$\theta$"}


def figure_for_modes(analysis):
    """Phasor diagrams (:func:`plot_mode_shape`) of every mode of the averaged system, side by
    side, least stable first.

    Parameters
    ----------
    analysis : flapdyn.studies.report.Analysis

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = lazy_pyplot()
    modes = analysis.averaged.modes
    fig = plt.figure(figsize=(2.7 * max(len(modes), 1), 3.3), layout="constrained")
    for i, m in enumerate(modes):
        plot_mode_shape(m, fig.add_subplot(1, len(modes), i + 1, projection="polar"))
    fig.suptitle("Mode shapes of the averaged system (u, w / U_ref; q c / U_ref; theta in rad; largest 1)",
                 fontsize="medium")
    return fig


# --------------------------------------------------------------------------------------------
# files


def save_figure(fig, path, *, dpi: int = 100) -> Path:
    """Write ``fig`` to ``path`` as PNG (``dpi`` dots per inch) or PDF, by the file extension
    (.png, .pdf, any case); returns the path. Another extension, or a folder that does not
    exist, raises InputError."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FIGURE_SUFFIXES:
        raise InputError("figure file", str(path), "allowed extensions: " + ", ".join(FIGURE_SUFFIXES))
    if not path.parent.exists():
        raise InputError("figure file", str(path), f"the folder {str(path.parent)!r} does not exist")
    fig.savefig(path, format=suffix[1:], dpi=dpi if suffix == ".png" else None)
    return path


def figure_for_simulation(ds, path=None, *, run: int = 0, variables=("theta", "q", "V_x"),
                          sync_cycles=None, split: str = "auto", reference_run: int | None = None) -> SimulationFigure:
    """The figure of ``flapdyn simulate --plot``: three time-history panels (theta, q, V_x with
    cycle-mean markers and the averaged responses) and the synchronization of Delta V_x with the
    stroke position over the first wingbeats (minus that of ``reference_run`` when given, see
    :func:`plot_synchronization`). ds: Dataset or NetCDF path; path: .png or .pdf
    to write (optional; the figure is then released from pyplot)."""
    if path is not None:
        suffix = Path(path).suffix.lower()
        if suffix not in FIGURE_SUFFIXES:
            raise InputError("figure file", str(path), "allowed extensions: " + ", ".join(FIGURE_SUFFIXES))
    ds = _as_dataset(ds)
    plt = lazy_pyplot()
    fig = plt.figure(figsize=(10.4, 6.4), layout="constrained")
    grid = fig.add_gridspec(len(variables), 2, width_ratios=(1.25, 1.0))
    first = fig.add_subplot(grid[0, 0])
    axes = [first] + [fig.add_subplot(grid[i, 0], sharex=first) for i in range(1, len(variables))]
    for a in axes[:-1]:
        a.tick_params(labelbottom=False)
    th = plot_time_history(ds, variables, ax=axes, run=run, title="")
    sync_ax = fig.add_subplot(grid[:, 1]) if len(variables) < 3 else fig.add_subplot(grid[1:, 1])
    try:
        sync = plot_synchronization(ds, ax=sync_ax, run=run, cycles=sync_cycles, split=split,
                                    reference_run=reference_run)
        how = "band-pass 1.5-2.5 f" if "band-pass" in sync.split else "minus cycle means"
        sync_ax.set_title(rf"$\Delta V_x$ ({how}) and the stroke position", fontsize="medium")
        split = sync.split
    except InputError as err:
        sync, split = None, f"no synchronization panel: {err}"
        sync_ax.axis("off")
        sync_ax.text(0.5, 0.5, split, ha="center", va="center", wrap=True, fontsize="small",
                     transform=sync_ax.transAxes)
    info = fig.add_subplot(grid[0, 1]) if len(variables) >= 3 else None
    if info is not None:
        info.axis("off")
        text = info.text(0.0, 1.0, _info_text(ds, run, split), va="top", ha="left", fontsize="small",
                         transform=info.transAxes, family="monospace")
        text.set_in_layout(False)      # the block fills its panel; it must not squeeze the time histories
    fig.suptitle(f"{ds.attrs.get('flyer', '')}: {disturbance_label(ds, run)} added to the "
                 f"{ds.attrs.get('about', 'orbit')}", fontsize="large")
    written = None
    if path is not None:
        written = save_figure(fig, path)
        plt.close(fig)
    return SimulationFigure(fig, th, sync, written)


def figure_for_budgets(budgets, path=None, **kwargs):
    """One :func:`plot_budget` panel per budget, side by side (seed 001 Fig. 7 A and B: pass the
    budgets of theta0 = -5 deg and q0 = -60 deg/s); ``path`` .png or .pdf to write (the figure is
    then released from pyplot). Returns (figure, [BudgetArtists])."""
    if path is not None and Path(path).suffix.lower() not in FIGURE_SUFFIXES:
        raise InputError("figure file", str(path), "allowed extensions: " + ", ".join(FIGURE_SUFFIXES))
    budgets = [budgets] if hasattr(budgets, "terms") or hasattr(budgets, "items") else list(budgets)
    if not budgets:
        raise InputError("budgets", "none", "needs at least one budget")
    plt = lazy_pyplot()
    fig, axes = plt.subplots(1, len(budgets), figsize=(5.6 * len(budgets), 4.0), squeeze=False, layout="constrained")
    arts = [plot_budget(b, ax=a, **kwargs) for b, a in zip(budgets, axes[0])]
    if path is not None:
        save_figure(fig, path)
        plt.close(fig)
    return fig, arts


def _wrap(text: str, width: int, joiner: str) -> str:
    """Join the comma-separated parts of ``text`` into lines of at most ``width`` characters."""
    lines = []
    for part in text.split(", "):
        if lines and len(lines[-1]) + 2 + len(part) <= width:
            lines[-1] += ", " + part
        else:
            lines.append(part)
    return joiner.join(lines)


def _stopped(ds, run: int) -> bool:
    """Whether run ``run`` stopped before the end (a limit passed or a non-finite state)."""
    if "stop_reason" in ds:
        return bool(str(ds["stop_reason"].values[run]))
    if "stop_time" in ds:
        return float(ds["stop_time"].values[run]) < float(ds["time"].values[-1]) * (1 - 1e-12)
    return False


def _info_text(ds, run: int, split: str) -> str:
    """The text block of :func:`figure_for_simulation`: settings, the run's status (from
    ``studies.simulation.classify_runs``, so a Dataset read from an older file gets one too), the
    fitted growth rate or, in a few words, why there is none, the orbit's Floquet exponent, R and
    the Delta V_x split."""
    import textwrap

    from flapdyn.studies.simulation import classify_runs

    def block(label: str, text: str) -> str:
        return "\n".join(textwrap.wrap(text, 56, initial_indent=f"{label:<12}", subsequent_indent=" " * 12))

    a = ds.attrs
    status = classify_runs(ds)[run]
    if math.isfinite(status.growth_rate):
        rate = f"{status.rate_text()}, {status.growth_rate_brief}"
    else:
        rate = f"not fitted: {status.growth_rate_brief}"
    lines = [f"flyer       {a.get('flyer', '')}, f = {float(a['frequency_hz']):.4g} Hz, "
             f"T = {1e3 * float(a['period_s']):.4g} ms",
             block("run", f"{int(a['cycles'])} wingbeats, {a.get('method', '')}, "
                          f"{int(a.get('steps_per_period', 0))} steps/T, loads {a.get('aero', '')}"),
             block("status", status.brief()), block("growth rate", rate)]
    if status.floquet_text():
        lines.append(f"Floquet     {status.floquet_text()} (leading exponent of the orbit)")
    lines += [f"R           {1e3 * wing_length(ds):.4g} mm (wing length)",
              "Delta V_x   " + _wrap(split, 44, "\n            ")]
    return "\n".join(x for x in lines if x)
