"""`flapdyn simulate [FLYER] [flyer options] [--theta0-deg ..] ... [--out FILE.nc] [--plot FILE.png]
[--html FILE.html]`: the nonlinear time-periodic response of a (trimmed) flyer to a disturbance
(studies.simulation), saved as NetCDF, drawn and reported as one HTML file on request."""

from __future__ import annotations

import json
import math
import warnings

from flapdyn.interfaces.arguments import UsageError, add_old_name, finite_or_null, number
from flapdyn.interfaces.flyer_options import add_flyer_arguments, prepare_flyer, raise_trim_failure
from flapdyn.interfaces.outputs import prepare_output, write_output


def add_parser(sub):
    m = sub.add_parser("simulate", help="nonlinear time-periodic response to a disturbance, saved as NetCDF",
                       description="Trim the flyer, then simulate the time-periodic system from a disturbance added "
                                   "to the periodic orbit (or the hover point) for N wingbeats; the averaged systems "
                                   "run alongside. Saves an xarray Dataset (NetCDF) and a figure on request.")
    m.add_argument("flyer", nargs="?", default="hawkmoth", help="species name or .toml path (default: hawkmoth)")
    add_flyer_arguments(m)
    m.add_argument("--theta0-deg", type=number("--theta0-deg", finite=True), default=0.0, metavar="DEG", help="pitch disturbance")
    m.add_argument("--q0-deg", type=number("--q0-deg", finite=True), default=0.0, metavar="DEG_S", help="pitch-rate disturbance")
    m.add_argument("--u0", type=number("--u0", finite=True), default=0.0, metavar="M_S", help="forward-speed disturbance")
    m.add_argument("--w0", type=number("--w0", finite=True), default=0.0, metavar="M_S", help="vertical-speed disturbance")
    m.add_argument("--cycles", type=int, default=20, metavar="N", help="wingbeats to simulate (default 20)")
    m.add_argument("--about", choices=("orbit", "hover"), default="orbit",
                   help="add the disturbance to the periodic orbit (default) or to the hover point chi = 0")
    m.add_argument("--method", choices=("rk4", "adaptive"), default="rk4",
                   help="fixed-step RK4 (default) or SciPy's adaptive solve_ivp, for checking")
    m.add_argument("--steps-per-period", type=int, default=100, metavar="N",
                   help="RK4 steps per wingbeat (even, 20 to 3200; default 100)")
    add_old_name(m, "--steps", "--steps-per-period", " (--floquet-steps is where Floquet starts in analyze and sweep)")
    m.add_argument("--aero", choices=("linearized", "full"), default="linearized",
                   help="the load model linearized at hover (seed 001 eq. 8, default) or its full nonlinear loads")
    m.add_argument("--theta-limit-deg", type=number("--theta-limit-deg"), default=180.0, metavar="DEG",
                   help="a run ends, reported as diverged, when |theta| passes this (default 180)")
    m.add_argument("--no-averaged", action="store_true", help="skip the averaged-system responses")
    m.add_argument("--out", metavar="FILE.nc", help="write the xarray Dataset to NetCDF")
    m.add_argument("--plot", metavar="FILE.png|pdf", help="write the time-history figure")
    m.add_argument("--html", metavar="FILE.html",
                   help="write the report as one self-contained HTML file (the figure embedded, no scripts, no "
                        "network access) with the command and version that made it")
    m.add_argument("--overwrite", action="store_true", help="replace an existing --out, --plot or --html file")
    m.add_argument("--json", action="store_true", help="print one JSON object")
    return m


def run(args) -> int:
    import numpy as np

    from flapdyn.studies.simulation import disturbance
    from flapdyn.studies.trim import trim

    if not 1 <= args.cycles <= 100000:
        raise UsageError(f"--cycles = {args.cycles}: allowed an integer in [1, 100000]")
    if args.steps_per_period < 20 or args.steps_per_period % 2 or args.steps_per_period > 3200:
        raise UsageError(f"--steps-per-period = {args.steps_per_period}: allowed an even integer in [20, 3200]")
    if not 0 < args.theta_limit_deg <= 360:
        raise UsageError(f"--theta-limit-deg = {args.theta_limit_deg:g}: allowed in (0, 360] deg")
    if abs(args.theta0_deg) >= args.theta_limit_deg:
        raise UsageError(f"--theta0-deg = {args.theta0_deg:g}: must stay below the divergence limit "
                         f"--theta-limit-deg = {args.theta_limit_deg:g} deg")
    out = prepare_output(args.out, "--out", (".nc",), overwrite=args.overwrite)       # before the work
    plot = prepare_output(args.plot, "--plot", (".png", ".pdf"), overwrite=args.overwrite)
    from flapdyn.interfaces.html_report import HTML_SUFFIXES

    html = prepare_output(args.html, "--html", HTML_SUFFIXES, overwrite=args.overwrite)
    flyer, method, solve, _ = prepare_flyer(args)
    tr = trim(flyer, method, solve or None, sensitivity=False)
    if method != "none" and not tr.success:
        raise_trim_failure(tr)
    d = disturbance(args.u0, args.w0, args.q0_deg, args.theta0_deg)
    with warnings.catch_warnings(), np.errstate(all="ignore"):   # a diverging run is a reported result
        warnings.simplefilter("ignore", RuntimeWarning)
        return _run_simulation(args, flyer, tr, d, np, out, plot, html)


def _run_simulation(args, flyer, tr, d, np, out, plot, html=None) -> int:
    from flapdyn.studies.simulation import averaged_tracking, classify_runs, cycle_means, simulate_flyer

    ds = simulate_flyer(tr.model, d, cycles=args.cycles, about=args.about, steps_per_period=args.steps_per_period,
                        aero=args.aero, method=args.method, theta_limit_deg=args.theta_limit_deg,
                        averaged=not args.no_averaged, progress=True, trim=tr)
    if out is not None:
        write_output(out, ds.to_netcdf, "--out")
    figure = None
    if plot is not None or html is not None:
        from flapdyn.interfaces.plots import figure_for_simulation, save_figure

        figure = figure_for_simulation(ds).figure
    if plot is not None:
        write_output(plot, lambda tmp: save_figure(figure, tmp), "--plot")
    means = cycle_means(ds)
    run = classify_runs(ds)[0]
    finite = np.flatnonzero(np.isfinite(ds["theta"].values[0]))
    j = int(finite[-1]) if finite.size else 0
    last = {s: float(ds[s].values[0, j]) for s in ("u", "w", "q", "theta")}
    last["t_s"] = float(ds["time"].values[j])
    summary = {"flyer": flyer.name, "trim": {"method": tr.method, "solved": tr.display_values(),
                                            "alpha_m_deg": float(np.degrees(0.5 * (tr.flyer.kinematics.pitch.downstroke
                                                                                   + tr.flyer.kinematics.pitch.upstroke)))
                                            if hasattr(tr.flyer.kinematics.pitch, "downstroke") else None},
               "disturbance": dict(zip(("u0_m_s", "w0_m_s", "q0_deg_s", "theta0_deg"),
                                       (args.u0, args.w0, args.q0_deg, args.theta0_deg))),
               "about": ds.attrs["about"], "note": ds.attrs.get("note", ""), "cycles": args.cycles,
               "method": ds.attrs["method"], "load_model_range_notes": json.loads(ds.attrs["load_model_range_notes"]),
               "status": run.status, "status_text": run.headline(), "reason": run.reason,
               "stopped": run.stopped, "stop_time_s": float(ds["stop_time"].values[0]),
               "stop_reason": str(ds["stop_reason"].values[0]), "theta_limit_deg": args.theta_limit_deg,
               "growth_rate_1_s": run.growth_rate, "growth_rate_note": run.growth_rate_note,
               "doubling_time_s": run.doubling_time, "halving_time_s": run.halving_time,
               "deviation": {"start": run.deviation_start, "peak": run.deviation_peak, "peak_time_s": run.peak_time,
                             "end": run.deviation_end, "first_doubling_time_s": run.first_doubling_time,
                             "linear_range": ds.attrs["linear_range"],
                             "definition": "|x(kT) - x*(0)| scaled by U_ref, U_ref, U_ref/c, 1 rad"},
               "floquet_exponent_1_s": run.floquet_exponent,
               "final_state": last,
               "cycle_means": {s: means[s].values[0].tolist() for s in ("u", "w", "q", "theta", "V_x")},
               "averaged_vs_full": averaged_tracking(ds), "loads": tr.model.describe(),
               "aero": args.aero, "units": {"u": "m/s", "w": "m/s", "q": "rad/s", "theta": "rad", "V_x": "m/s"},
               "out": args.out, "plot": args.plot, "html": args.html}
    rows = cycle_mean_rows(means, args.cycles)
    lines = report_lines(args, summary, ds, tr, run, rows)
    if html is not None:
        from flapdyn.interfaces.html_report import simulation_html, write_html

        write_html(html, simulation_html(summary, lines, ds, tr, argv=getattr(args, "argv", None), cycle_rows=rows,
                                         figure=figure))
    elif figure is not None:
        from flapdyn.interfaces.plots import lazy_pyplot

        lazy_pyplot().close(figure)
    if args.json:
        print(json.dumps(finite_or_null(summary), indent=2))
        return 0
    print("\n".join(lines))
    return 0


def cycle_mean_rows(means, cycles: int) -> list[tuple[str, str, str, str, str]]:
    """The cycle means the report shows (the first five wingbeats, the middle and the last one),
    formatted.

    Parameters
    ----------
    means : xarray.Dataset
        studies.simulation.cycle_means of the run (SI).
    cycles : int
        Wingbeats simulated.

    Returns
    -------
    list of tuple of str
        (cycle, u [m/s], w [m/s], q [deg/s], theta [deg]) per row shown.
    """
    import numpy as np

    out = []
    for k in sorted(set(list(range(min(cycles, 5))) + [cycles // 2, cycles - 1])):
        row = [means[s].values[0, k] for s in ("u", "w", "q", "theta")]
        out.append((str(k), f"{row[0]:.4g}", f"{row[1]:.4g}", f"{np.degrees(row[2]):.4g}", f"{np.degrees(row[3]):.4g}"))
    return out


def report_lines(args, summary: dict, ds, tr, run, rows) -> list[str]:
    """The terminal report of `flapdyn simulate` (also the run section of its HTML report).

    Parameters
    ----------
    args : argparse.Namespace
        The command's options (disturbance, cycles, outputs).
    summary : dict
        The JSON summary of the run.
    ds : xarray.Dataset
        The simulation.
    tr : flapdyn.studies.trim.TrimResult
    run : studies.simulation run classification (classify_runs)
    rows : sequence of tuple of str
        :func:`cycle_mean_rows`.

    Returns
    -------
    list of str
    """
    out = [f"flapdyn simulate: {summary['flyer']}, disturbance u0 {args.u0:g} m/s, w0 {args.w0:g} m/s, "
           f"q0 {args.q0_deg:g} deg/s, theta0 {args.theta0_deg:g} deg added to the {ds.attrs['about']} at t = 0",
           f"  {args.cycles} wingbeats, {ds.attrs['method']} ({args.steps_per_period} steps per wingbeat), loads "
           f"{tr.model.name} ({args.aero})"]
    if summary["note"]:
        out.append(f"  note: {summary['note']}")
    for note in summary["load_model_range_notes"]:
        out.append(f"  note: {note}")
    out.append(f"  status: {run.headline()}")
    if run.status != "diverged":
        out.append(f"    why: {run.reason}")
    if math.isfinite(run.growth_rate):
        out.append(f"  growth rate of the deviation from the periodic orbit: {run.rate_text()}, {run.growth_rate_note}"
                   + (f"; the orbit's Floquet exponent: {run.floquet_text()}" if run.floquet_text() else ""))
    else:
        hint = (f"; the orbit's Floquet exponent is {run.floquet_text()} (a smaller disturbance, e.g. --theta0-deg 1 "
                "over 40 wingbeats, measures it)") if run.floquet_text() and "linear range" in run.growth_rate_note else ""
        out.append(f"  growth rate: not fitted: {run.growth_rate_note}{hint}")
    for name, label in (("averaged_lambda1", "direct averaging"), ("averaged_lambda2", "second-order averaging")):
        track = summary["averaged_vs_full"][name]
        if track:
            out.append(f"  {label} vs the full response at t = kT: theta differs by up to "
                       f"{track['max_theta_difference_deg'][0]:.3g} deg")
    out.append(f"  {'cycle':>5} {'u [m/s]':>10} {'w [m/s]':>10} {'q [deg/s]':>10} {'theta [deg]':>12}   (cycle means)")
    for k, u, w, q, theta in rows:
        out.append(f"  {k:>5} {u:>10} {w:>10} {q:>10} {theta:>12}")
    for label, path in (("data", args.out), ("figure", args.plot), ("report", args.html)):
        if path:
            out.append(f"  {label}: {path}")
    return out
