"""The published parameter studies as sweeps:

- seed 000 Figs 3 and 4 (Taha, Hajj & Nayfeh 2014): the hawkmoth with a triangular stroke and
  piecewise constant pitch, SFTC with the amplitude re-trimmed at every point, over the mean
  angle of attack alpha_m, the frequency f = 26.3, 50, 100 Hz and the hinge at 10, 30, 60, 90 %
  chord; Fig. 3 plots the cycle-averaged (nondimensional) derivatives X_u, Z_w, M_u, M_q, Fig. 4
  the root loci of the averaged system over alpha_m. Both figures come from the same sweep.
- seed 001 Fig. 8 (Taha et al. 2020): the most unstable eigenvalue's real part over the flapping
  frequency, direct against second-order averaging, for the flyers of the figure, each with a
  triangular stroke, SFTC of the angle of attack, x_h = 0 and the hinge at 30 % chord (their
  files' setup); the Floquet exponent of the true periodic orbit is added.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from flapdyn.aero.registry import load_model
from flapdyn.studies.sweep.design import GridDesign
from flapdyn.studies.sweep.outputs import SweepOptions
from flapdyn.studies.sweep.points import FlyerTemplate

SEED000_ALPHA_DEG = tuple(np.arange(5.0, 60.01, 2.5))
SEED000_FREQUENCIES_HZ = (26.3, 50.0, 100.0)
SEED000_HINGES = (0.1, 0.3, 0.6, 0.9)
ALPHA, FREQUENCY, HINGE = "kinematics.pitch.alpha_deg", "kinematics.frequency", "body.hinge_chord_fraction"
SCALING_FLYERS = ("hawkmoth", "hummingbird", "bumblebee", "cranefly", "dronefly", "hoverfly", "fruit_fly",
                  "robofly", "parasitic_wasp")
STUDIES = ("fig3", "fig4", "scaling")


def seed000_study(alpha_deg=SEED000_ALPHA_DEG, frequencies=SEED000_FREQUENCIES_HZ, hinges=SEED000_HINGES,
                  level: str = "averaged", loads: str | None = None):
    """The seed 000 Figs 3-4 sweep: the hawkmoth over alpha_m, frequency and hinge position.

    Parameters
    ----------
    alpha_deg, frequencies, hinges : sequence of float, optional
        Mean angles of attack [deg], flapping frequencies [Hz] and hinge positions [fraction of
        the chord] of the grid (default: the figures').
    level : {'averaged', 'full'}, optional
        The study's level (default 'averaged', as the figures).
    loads : str, optional
        A load model other than the file's quasi-steady one.

    Returns
    -------
    tuple
        (FlyerTemplate, GridDesign, SweepOptions): triangular stroke, SFTC with the amplitude
        re-trimmed at every point.

    References
    ----------
    .. [1] Taha, H. E., Hajj, M. R. & Nayfeh, A. H. (2014). Longitudinal flight dynamics of
       hovering MAVs/insects. J. Guid. Control Dyn. 37(3), 970-978, doi:10.2514/1.62323
       (seed 000), Figs 3-4.
    """
    template = FlyerTemplate("hawkmoth", {"kinematics.stroke.waveform": "triangular", **_loads(loads)})
    design = GridDesign({HINGE: list(hinges), FREQUENCY: list(frequencies), ALPHA: list(alpha_deg)})
    return template, design, SweepOptions(trim="sftc", trim_for=("amplitude",), level=level)


def run_seed000(out_dir, *, scheduler=None, workers=None, progress: bool = True, loads: str | None = None, **grid):
    """Run (or resume) the seed 000 sweep (:func:`seed000_study`) on dask.

    Parameters
    ----------
    out_dir : str or path-like
        Folder of the store ``seed000_hawkmoth.zarr`` (``seed000_hawkmoth_LOADS.zarr`` for
        another load model).
    scheduler, workers, progress
        As for :func:`run_sweep`.
    loads : str, optional
        Another load model.
    **grid
        ``alpha_deg``, ``frequencies``, ``hinges`` of :func:`seed000_study`.

    Returns
    -------
    tuple
        (xarray.Dataset loaded in memory, SweepSummary).
    """
    from flapdyn.studies.sweep.runner import open_sweep, run_sweep

    template, design, options = seed000_study(loads=loads, **grid)
    store = Path(out_dir) / (f"seed000_hawkmoth_{loads}.zarr" if loads else "seed000_hawkmoth.zarr")
    summary = run_sweep(template, design, options, store, scheduler=scheduler, workers=workers,
                        progress=progress)
    return open_sweep(store).load(), summary


def scaling_study(flyers=SCALING_FLYERS, loads: str | None = None):
    """The seed 001 Fig. 8 study (:func:`run_scaling`) without running it.

    Returns
    -------
    tuple
        (list of FlyerTemplate, one per flyer, SweepOptions: SFTC of alpha, level 'full').
    """
    templates = [FlyerTemplate(name, {"kinematics.stroke.waveform": "triangular", **_loads(loads)}) for name in flyers]
    return templates, SweepOptions(trim="sftc", trim_for=("alpha",), level="full")


def _loads(name: str | None) -> dict:
    return {"aero.model": name} if name else {}


def run_scaling(flyers=SCALING_FLYERS, loads: str | None = None):
    """The data of seed 001 Fig. 8: stability across species against the flapping frequency.

    Every flyer is evaluated at its own data (triangular stroke, SFTC trim of the angle of
    attack, the full level: direct and second-order averaging, Floquet of the true orbit), one
    point each, in this process (too small a job for a cluster).

    Parameters
    ----------
    flyers : sequence of str, optional
        Shipped flyer names or flyer files (default SCALING_FLYERS: the species of the figure).
    loads : str, optional
        A load model other than the files' own (e.g. 'unsteady').

    Returns
    -------
    xarray.Dataset
        Along ``flyer``: every sweep output (units and long names as in docs/sweeps.md), plus
        ``leading_direct_over_f``, ``leading_second_over_f`` and ``leading_floquet_orbit_over_f``
        (the largest real part [1/s] divided by the frequency [Hz], as the figure plots it) and
        ``species`` (each file's description); CF-1.10 attributes, the load model in the attrs.
        A flyer that fails has status > 0 and NaN.

    Raises
    ------
    InputError
        If a flyer file or the load model cannot be read.

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502 (seed 001),
       Fig. 8.

    Examples
    --------
    >>> import flapdyn
    >>> ds = flapdyn.run_scaling(["hawkmoth", "bumblebee"])     # doctest: +SKIP
    >>> ds["leading_direct_over_f"].values                      # doctest: +SKIP
    """
    import xarray as xr

    import flapdyn
    from flapdyn.studies.sweep import store as cf
    from flapdyn.studies.sweep.evaluate import evaluate_points
    from flapdyn.studies.sweep.outputs import OUTPUTS, TRAILING_COORDS

    templates, options = scaling_study(flyers, loads)
    rows = [evaluate_points(t, {}, options) for t in templates]
    data = {}
    for name, var in OUTPUTS.items():
        if var.full_only and options.level != "full" or name not in rows[0]:
            continue
        data[name] = (("flyer",) + var.dims, np.concatenate([r[name] for r in rows]),
                      {"units": var.units, "long_name": var.long_name})
    ds = xr.Dataset(data, coords={"flyer": list(flyers), **{d: TRAILING_COORDS[d] for d in ("derivative", "mode",
                                                                                             "state")}})
    f = ds["frequency_hz"]
    for key in ("direct", "second", "floquet_orbit"):
        ds[f"leading_{key}_over_f"] = (ds[f"leading_{key}"] / f).assign_attrs(
            units="", long_name=f"largest real part / flapping frequency ({key.replace('_', ' ')})")
    ds["species"] = ("flyer", [t.base.description for t in templates], {"units": "1",
                                                                       "long_name": "what the flyer file describes"})
    ds["flyer"].attrs.update(units="1", long_name="flyer file of the point (flapdyn species)")
    created = cf.now_iso()
    ds.attrs.update(title="flapdyn study scaling: seed 001 Fig. 8, the most unstable rate over the flapping frequency",
                    source=f"flapdyn {flapdyn.__version__} (flight dynamics of flapping flyers)",
                    history=f"{created} flapdyn {flapdyn.__version__}: created by {cf.command_line()}",
                    flapdyn_version=flapdyn.__version__, date_created=created, study="seed 001 Fig. 8 scaling",
                    trim=f"{options.trim} for {','.join(options.trim_for)} at every flyer (its trim_* variables)",
                    options=str(options), **load_model(templates[0].base).attrs())
    return cf.apply_cf(ds)


def seed000_summary(ds) -> dict:
    """The conclusions of seed 000 Secs IV-V as numbers from the study.

    Parameters
    ----------
    ds : xarray.Dataset
        The seed 000 sweep (:func:`run_seed000`).

    Returns
    -------
    dict
        ``"hinge H, f F Hz"`` -> {"stable_alpha_deg": [min, max] of the alpha_m [deg] that
        direct averaging finds stable (None if none), "Mu_sign": the sign of the median M_u}.
    """
    out = {}
    stable = ds["stable_direct"] == 1
    for h in ds[HINGE].values:
        for f in ds[FREQUENCY].values:
            s = stable.sel({HINGE: h, FREQUENCY: f}).values
            a = ds[ALPHA].values[s]
            out[f"hinge {h:g}, f {f:g} Hz"] = {
                "stable_alpha_deg": [float(a.min()), float(a.max())] if a.size else None,
                "Mu_sign": int(np.sign(np.nanmedian(ds["derivatives"].sel({HINGE: h, FREQUENCY: f,
                                                                            "derivative": "Mu"}).values)))}
    return out
