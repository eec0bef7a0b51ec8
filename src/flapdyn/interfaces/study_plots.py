"""Figures of parameter studies: the cycle-averaged derivatives over a swept parameter (seed 000
Fig. 3), root / parameter loci of the averaged eigenvalues (seed 000 Fig. 4; any sweep), and the
scaling chart of the leading rate over the flapping frequency (seed 001 Fig. 8).

Compute first, plot second: each function takes a study Dataset (studies.sweep.runner.open_sweep
or studies.sweep.papers.run_scaling), draws on new axes and returns the Figure; matplotlib is
imported lazily through interfaces.plots.
"""

from __future__ import annotations

import numpy as np

from flapdyn.errors import InputError
from flapdyn.interfaces.plots import lazy_pyplot

DERIVATIVE_LABELS = {"Xu": "$X_u^+$", "Zw": "$Z_w^+$", "Mu": "$M_u^+$", "Mq": "$M_q^+$"}
PANEL_TITLES = "abcdefghij"


def _label(name: str) -> str:
    short = {"kinematics.frequency": "f", "body.hinge_chord_fraction": "hinge", "kinematics.pitch.alpha_deg":
             r"$\alpha_m$"}
    return short.get(name, name)


def _value(name: str, v: float) -> str:
    if name == "body.hinge_chord_fraction":
        return f"{100 * v:g} % chord"
    if name == "kinematics.frequency":
        return f"{v:g} Hz"
    return f"{v:g}"


def figure_for_derivatives(ds, *, x: str, panels: str, lines: str, derivatives=("Xu", "Zw", "Mu", "Mq")):
    """Seed 000 Fig. 3: one column per value of ``panels``, one row per nondimensional derivative,
    one line per value of ``lines``, over the swept parameter ``x``."""
    plt = lazy_pyplot()
    cols = ds.sizes[panels]
    fig, axes = plt.subplots(len(derivatives), cols, figsize=(3.2 * cols, 2.1 * len(derivatives)), sharex=True,
                             squeeze=False, layout="constrained")
    xv = ds[x].values
    for j, p in enumerate(ds[panels].values):
        for i, name in enumerate(derivatives):
            ax = axes[i, j]
            for k, v in enumerate(ds[lines].values):
                y = ds["derivatives_nd"].sel({panels: p, lines: v, "derivative": name}).values
                ax.plot(xv, y, color=f"C{k}", label=f"{_label(lines)} = {_value(lines, v)}")
            ax.axhline(0.0, color="0.6", lw=0.6)
            if j == 0:
                ax.set_ylabel(DERIVATIVE_LABELS.get(name, name))
            if i == 0:
                ax.set_title(f"({PANEL_TITLES[j]}) {_label(panels)} = {_value(panels, p)}", fontsize=9)
            if i == len(derivatives) - 1:
                ax.set_xlabel(_label(x) + (" [deg]" if x.endswith("_deg") else ""))
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Cycle-averaged nondimensional stability derivatives (seed 000 eq. 14), amplitude trimmed",
                 fontsize=10)
    return fig


def figure_for_root_locus(ds, *, along: str, panels: str | None = None, lines: str | None = None,
                          rates: str = "eig_direct"):
    """Eigenvalues (``rates``: eig_direct, eig_second, floquet_hover, floquet_orbit) traced along
    the swept parameter ``along`` (seed 000 Fig. 4 for the averaged system): one panel per value of
    ``panels``, one marker colour per value of ``lines``, a dot per point and mode, the start of
    each locus circled. Unstable points lie right of the imaginary axis."""
    if f"{rates}_real" not in ds:
        raise InputError("rates", rates, "not in this study (run it with --level full for second-order and Floquet)")
    plt = lazy_pyplot()
    pvals = ds[panels].values if panels else [None]
    fig, axes = plt.subplots(1, len(pvals), figsize=(3.6 * len(pvals), 3.4), squeeze=False, layout="constrained")
    for j, p in enumerate(pvals):
        ax = axes[0, j]
        sub = ds.sel({panels: p}) if panels else ds
        lvals = sub[lines].values if lines else [None]
        for k, v in enumerate(lvals):
            one = sub.sel({lines: v}) if lines else sub
            re = one[f"{rates}_real"].transpose(along, "mode").values
            im = one[f"{rates}_imag"].transpose(along, "mode").values
            ax.plot(re.ravel(), im.ravel(), ".", ms=3, color=f"C{k}",
                    label=f"{_label(lines)} = {_value(lines, v)}" if lines else None)
            ax.plot(re[0], im[0], "o", mfc="none", color=f"C{k}", ms=6)
        ax.axvline(0.0, color="k", lw=0.7)
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.set_xlabel(r"Re $\lambda$ [1/s]")
        if j == 0:
            ax.set_ylabel(r"Im $\lambda$ [rad/s]")
        if panels:
            ax.set_title(f"({PANEL_TITLES[j]}) {_label(panels)} = {_value(panels, p)}", fontsize=9)
    if lines:
        axes[0, 0].legend(fontsize=7)
    lo, hi = ds[along].values.min(), ds[along].values.max()
    fig.suptitle(f"{rates.replace('_', ' ')} along {_label(along)} = {lo:g}..{hi:g} (circle: {lo:g})", fontsize=10)
    return fig


def figure_for_scaling(ds):
    """Seed 001 Fig. 8: the largest real part over the flapping frequency, normalized by it, for
    direct and second-order averaging (and Floquet of the true orbit), one column per flyer."""
    plt = lazy_pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.0), layout="constrained")
    f = ds["frequency_hz"].values
    order = np.argsort(f)
    names = ds["flyer"].values[order]
    x = np.arange(len(names))
    styles = (("leading_direct_over_f", "direct averaging", "s", "C0"),
              ("leading_second_over_f", "second-order averaging", "o", "C2"),
              ("leading_floquet_orbit_over_f", "Floquet of the true orbit", "^", "C3"))
    for k, (var, label, marker, color) in enumerate(styles):
        if var in ds:
            ax.plot(x + (k - 1) * 0.12, ds[var].values[order], marker, color=color, label=label)
    failed = ~np.isfinite(ds["leading_direct_over_f"].values[order])
    for i in np.flatnonzero(failed):
        ax.annotate("no trim", (x[i], 0.0), ha="center", va="bottom", fontsize=7, color="0.4")
    ax.axhline(0.0, color="k", lw=0.7)
    ax.set_xticks(x, [f"{n}\n{fv:g} Hz" for n, fv in zip(names, f[order])], fontsize=7)
    ax.set_ylabel(r"max Re $\lambda$ / f")
    ax.set_title("Scaling of vibrational stabilization (seed 001 Fig. 8): above 0 unstable", fontsize=10)
    ax.legend(fontsize=8)
    return fig


def figure_for_sweep(ds, rates: str = "eig_direct"):
    """The figure of `flapdyn sweep --plot`: for a grid, the root locus along the first swept
    parameter (one colour per value of the second, one panel per value of the third when it has
    at most six; further parameters at their first value); for zipped or random points, every
    point's eigenvalues coloured by the first parameter (a parameter locus)."""
    import json

    from flapdyn.studies.sweep.design import design_from_dict

    params = list(design_from_dict(json.loads(ds.attrs["design"])).parameters) if "design" in ds.attrs else []
    if not params:
        raise InputError("--plot", "study", "has no swept parameter to plot along")
    if "point" not in ds.dims:
        extra = {p: 0 for p in params[3:]}
        sub = ds.isel(extra) if extra else ds
        lines = params[1] if len(params) > 1 else None
        panels = params[2] if len(params) > 2 and ds.sizes[params[2]] <= 6 else None
        if len(params) > 2 and panels is None:
            sub = sub.isel({params[2]: 0})
        return figure_for_root_locus(sub, along=params[0], panels=panels, lines=lines, rates=rates)
    if f"{rates}_real" not in ds:
        raise InputError("rates", rates, "not in this study (run it with --level full for second-order and Floquet)")
    plt = lazy_pyplot()
    fig, ax = plt.subplots(figsize=(6.0, 4.2), layout="constrained")
    c = np.repeat(ds[params[0]].values[:, None], ds.sizes["mode"], axis=1)
    art = ax.scatter(ds[f"{rates}_real"].values.ravel(), ds[f"{rates}_imag"].values.ravel(), c=c.ravel(), s=4,
                     cmap="viridis")
    fig.colorbar(art, ax=ax, label=params[0])
    ax.axvline(0.0, color="k", lw=0.7)
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel(r"Re $\lambda$ [1/s]")
    ax.set_ylabel(r"Im $\lambda$ [rad/s]")
    ax.set_title(f"{rates.replace('_', ' ')} of {ds.sizes['point']} points", fontsize=10)
    return fig
