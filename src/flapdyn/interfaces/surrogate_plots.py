"""Figures of the surrogate studies (seed 002 Figs 10-16): the start-phase search with the
unperturbed run from the chosen phase, and the perturbation runs, every model on one figure."""

from __future__ import annotations

import math

import numpy as np

from flapdyn.interfaces.plots import lazy_pyplot

LABELS = ("u / U_ref", "w / U_ref", "q C_m / U_ref", "theta [deg]")
STYLES = ("-", "--", ":", "-.")


def _scaled(values, i):
    return np.degrees(values) if i == 3 else values


def figure_start_phase(results: dict):
    """results: label -> StartPhase. Top: the objective over the first grid of start phases
    (log scale) with the chosen phase and the orbit's closest phase; below: the unperturbed run
    from the chosen phase (seed 002 Fig. 10)."""
    plt = lazy_pyplot()
    fig, axes = plt.subplots(5, 1, figsize=(7.5, 10), layout="constrained")
    for n, (label, sp) in enumerate(results.items()):
        style = STYLES[n % len(STYLES)]
        line, = axes[0].semilogy(sp.grid_phase, sp.grid_objective, style, marker=".", label=label)
        axes[0].axvline(sp.phase, color=line.get_color(), linestyle=style, linewidth=0.8)
        if math.isfinite(sp.orbit_phase):
            axes[0].plot([sp.orbit_phase], [sp.orbit_distance], "x", color=line.get_color(),
                         label=f"{label}: orbit closest to zero")
        for i in range(4):
            axes[i + 1].plot(sp.time, _scaled(sp.history[:, i], i), style, color=line.get_color(),
                             label=f"{label}, t0/T = {sp.phase:.4f}")
    axes[0].set_xlabel("start phase t0 / T")
    axes[0].set_ylabel("largest scaled deviation")
    axes[0].legend(fontsize=7)
    for i, ax in enumerate(axes[1:]):
        ax.set_ylabel(LABELS[i])
        ax.axhline(0.0, color="0.6", linewidth=0.6)
    axes[-1].set_xlabel("time [wingbeats]")
    axes[1].legend(fontsize=7)
    fig.suptitle("start phase (seed 002 Sec. 3.2): unperturbed runs from the trim state")
    return fig


def figure_perturbations(runs: dict, magnitude: str):
    """runs: label -> perturbation Dataset (studies/surrogate/study.perturbation_runs). Rows: the
    perturbed axis; columns: the states; solid/dashed per model, colour per sign (seed 002
    Figs 11-16 on one figure)."""
    plt = lazy_pyplot()
    fig, axes = plt.subplots(3, 4, figsize=(13, 8), sharex=True, layout="constrained")
    colours = {1.0: "tab:red", -1.0: "tab:blue"}
    for n, (label, ds) in enumerate(runs.items()):
        t = ds["time"].values / (ds["time"].values[ds.attrs["steps_per_period"]])      # wingbeats
        sub = ds.sel(magnitude=magnitude)
        scale = np.array([ds.attrs["u_ref"], ds.attrs["u_ref"], ds.attrs["u_ref"] / ds.attrs["chord"], 1.0])
        for r, axis in enumerate(("u", "w", "q")):
            for c, state in enumerate(("u", "w", "q", "theta")):
                for sign in (1.0, -1.0):
                    y = sub[state].sel(axis=axis, sign=sign).values / scale[c]
                    axes[r, c].plot(t, _scaled(y, c), STYLES[n % len(STYLES)], color=colours[sign], linewidth=0.9,
                                    label=f"{label}, {'+' if sign > 0 else '-'}{axis}")
                axes[r, c].axhline(0.0, color="0.6", linewidth=0.5)
                if r == 0:
                    axes[r, c].set_title(LABELS[c], fontsize=9)
            axes[r, 0].set_ylabel(f"{axis} perturbed")
            axes[r, 0].legend(fontsize=6)
    for ax in axes[-1]:
        ax.set_xlabel("time [wingbeats]")
    p0 = runs[next(iter(runs))]["initial_p"].sel(magnitude=magnitude).values
    fig.suptitle(f"{magnitude} perturbations (u, w {100 * p0[0]:g} % of U_ref, q {100 * p0[2]:g} % of U_ref / C_m): "
                 "seed 002 Secs 3.3-3.4")
    return fig
