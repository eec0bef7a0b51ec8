"""Figures of the seed-004 rig (matplotlib, imported lazily): compute first (studies/rig.py), plot second."""

from __future__ import annotations

from flapdyn.interfaces.plots import lazy_pyplot

LABELS = {"direct": "direct averaging", "second_order": "second-order averaging", "floquet": "Floquet (true orbit)"}


def plot_threshold(ax, report: dict) -> list:
    """Growth rate [1/s] against flapping frequency [Hz] by each method, the thresholds marked."""
    scan = report["scan"]
    artists = [ax.axhline(0.0, color="0.5", lw=0.8)]
    for method, style in zip(LABELS, ("-o", "--s", ":^")):
        artists += ax.plot(scan["frequency_hz"], scan[f"growth_rate_{method}"], style, ms=4, label=LABELS[method])
        f = report["threshold_hz"][method]
        if f is not None:
            artists.append(ax.axvline(f, color=artists[-1].get_color(), lw=0.6, alpha=0.6))
    ax.set_xlabel("flapping frequency [Hz]")
    ax.set_ylabel("growth rate [1/s] (< 0 stable)")
    ax.set_title("flapping rig")
    ax.legend(fontsize=8)
    return artists


def plot_propeller(ax, report: dict) -> list:
    """The propeller's Floquet growth rate [1/s] against its equilibrium pendulum angle [deg], with the
    flapping rig's (Floquet) at its own equilibria for comparison."""
    p, scan = report["propeller"], report["scan"]
    artists = [ax.axhline(0.0, color="0.5", lw=0.8)]
    artists += ax.plot(p["gamma_deg"], p["growth_rate"], "-o", ms=4, color="C3", label="propeller (time-invariant)")
    artists += ax.plot(scan["gamma_deg"], scan["growth_rate_floquet"], ":^", ms=4, color="C2",
                       label="flapping, Floquet (at its gamma_e)")
    ax.set_xlabel("equilibrium pendulum angle gamma_e [deg]")
    ax.set_ylabel("growth rate [1/s]")
    ax.set_title("propeller replica vs flapping, by equilibrium")
    ax.legend(fontsize=8)
    return artists


def figure_for_threshold(report: dict):
    """Both panels side by side; returns the figure."""
    plt = lazy_pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    plot_threshold(left, report)
    plot_propeller(right, report)
    fig.tight_layout()
    return fig


def plot_response(ax, ds) -> list:
    """gamma and theta [deg] of a `rig simulate` Dataset against time [s]."""
    artists = ax.plot(ds.time, ds.gamma_deg, label="gamma (pendulum)")
    artists += ax.plot(ds.time, ds.theta_deg, label="theta (body pitch)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle [deg]")
    ax.legend(fontsize=8)
    return artists


def figure_for_response(ds):
    plt = lazy_pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    plot_response(ax, ds)
    ax.set_title(ds.attrs.get("title", ""), fontsize=9)
    fig.tight_layout()
    return fig
