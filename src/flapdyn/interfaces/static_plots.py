"""Figure of the Taylor & Thomas (2002) element contributions to the quasi-static pitch
stability over the stroke: the span-integrated dM/dalpha_b at each instant (downstroke shaded,
the stroke average as a line) and, optionally, the (t, r) map of dM/dalpha_b per metre of span.

Compute first, plot second: the functions take a computed
:class:`flapdyn.studies.static_stability.StaticStability`, draw on the axes given (or on a new
figure) and return the artists. matplotlib is imported lazily (``flapdyn.interfaces.plots.lazy_pyplot``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class StaticArtists:
    """What :func:`plot_static_elements` drew: ``lines['instantaneous']`` (span-integrated
    dM/dalpha_b of eq. 23 at each node time), ``lines['total']`` (the stroke average), with the
    direct check ``lines['direct_instantaneous']`` and ``lines['direct_total']``, ``lines['zero']``,
    the downstroke ``spans`` and, with the map, ``mesh`` (a QuadMesh of dM/dalpha_b per metre of
    span over (t/T, r/R)) and ``colorbar``."""

    figure: object
    axes: tuple
    lines: dict = field(default_factory=dict)
    spans: list = field(default_factory=list)
    mesh: object = None
    colorbar: object = None


def _runs(mask):
    """(start, stop) index pairs of the True runs of a 1-D mask."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(m.astype(int)))
    return list(zip(edges[::2], edges[1::2]))


def plot_static_elements(result, ax=None, *, colormap: bool = True) -> StaticArtists:
    """Draw ``result`` (a StaticStability). ``ax``: one Axes (the curve only) or two (curve, map);
    None makes a new figure with the map when ``colormap``."""
    from flapdyn.interfaces.plots import lazy_pyplot

    if ax is None:
        plt = lazy_pyplot()
        n = 2 if colormap else 1
        fig, axes = plt.subplots(n, 1, figsize=(7.2, 3.0 * n + 0.6), sharex=True, squeeze=False,
                                 layout="constrained")
        axes = tuple(axes[:, 0])
    else:
        axes = tuple(np.atleast_1d(ax))
        fig = axes[0].figure
        colormap = colormap and len(axes) > 1
    period = 1.0 / result.frequency
    tt = np.asarray(result.t) / period
    order = np.argsort(tt)
    tt = tt[order]
    inst = np.asarray(result.instantaneous)[order]
    down = np.asarray(result.downstroke_mask)[order]
    art = StaticArtists(figure=fig, axes=axes)
    a0 = axes[0]
    for i0, i1 in _runs(down):
        lo = tt[i0 - 1] if i0 > 0 else 0.0
        hi = tt[i1] if i1 < tt.size else 1.0
        art.spans.append(a0.axvspan(0.5 * (lo + tt[i0]) if i0 > 0 else 0.0,
                                    0.5 * (tt[i1 - 1] + hi) if i1 < tt.size else 1.0,
                                    color="C1", alpha=0.12, lw=0, label="downstroke" if not art.spans else None))
    direct = getattr(result, "direct_instantaneous", None)
    tag = " (eq. 23)" if direct is not None else ""
    (art.lines["instantaneous"],) = a0.plot(tt, inst, color="C0", lw=1.6,
                                            label=r"$\sum_r \partial M_w/\partial\alpha_b$ (both wings)" + tag)
    art.lines["total"] = a0.axhline(result.total, color="k", lw=1.2, ls="--",
                                    label=f"stroke average{tag} {result.total:.3g} N m/rad")
    if direct is not None:
        (art.lines["direct_instantaneous"],) = a0.plot(tt, np.asarray(direct)[order], color="C3", lw=1.2,
                                                       label="3-D direct derivative (the verdict's)")
        art.lines["direct_total"] = a0.axhline(result.direct_total, color="C3", lw=1.2, ls=":",
                                               label=f"its stroke average {result.direct_total:.3g} N m/rad")
    art.lines["zero"] = a0.axhline(0.0, color="0.6", lw=0.8)
    a0.set_ylabel(r"$\partial M/\partial\alpha_b$ [N m/rad]")
    a0.set_title(f"{result.flyer}: quasi-static pitch stability at {result.speed:g} m/s "
                 f"(down {result.downstroke:.3g}, up {result.upstroke:.3g} N m/rad)", fontsize=10)
    a0.legend(fontsize=8, loc="best")
    if colormap:
        a1 = axes[1]
        dens = np.asarray(result.span_density)[order]
        rr = np.asarray(result.r) / float(np.max(result.r)) if np.size(result.r) else np.asarray(result.r)
        lim = float(np.percentile(np.abs(dens), 99.0)) or float(np.max(np.abs(dens))) or 1.0   # robust scale
        art.mesh = a1.pcolormesh(tt, rr, dens.T, shading="nearest", cmap="RdBu_r",    # blue: stabilizing
                                 vmin=-lim, vmax=lim)
        art.colorbar = fig.colorbar(art.mesh, ax=a1, label="per metre of span [N m/(rad m)]")
        a1.set_ylabel("r / R (outermost node)")
        a1.set_xlabel("t / T")
    else:
        a0.set_xlabel("t / T")
    return art


def figure_for_static(result, path, *, colormap: bool = True, dpi: int = 100):
    """Draw ``result`` and write it to ``path`` (.png or .pdf); returns the StaticArtists."""
    from flapdyn.interfaces.plots import lazy_pyplot, save_figure

    art = plot_static_elements(result, colormap=colormap)
    try:
        save_figure(art.figure, path, dpi=dpi)
    finally:
        lazy_pyplot().close(art.figure)
    return art
