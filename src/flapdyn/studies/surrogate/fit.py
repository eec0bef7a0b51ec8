"""A surrogate fit end to end: the flyer (trimmed with its own load model unless told not to),
the design's runs by a force source (resumable, farmed where the source is slow), the
identification, and the provenance a surrogate file keeps."""

from __future__ import annotations

import json
import time

from flapdyn.errors import InputError
from flapdyn.studies.surrogate.design import PerturbationDesign, design_from_dimensionless
from flapdyn.studies.surrogate.identify import HARMONICS, identify, residual_summary
from flapdyn.studies.surrogate.runs import run_design

SOURCES = ("quasi-steady", "unsteady", "table", "uvlm")


def make_source(spec: str, flyer, model=None, reference=None):
    """The force source a specification names.

    Parameters
    ----------
    spec : str
        ``quasi-steady``, ``unsteady``, ``table:PATH`` or ``uvlm[:OPTIONS]``.
    flyer : Flyer
        The flyer the source runs.
    model : LoadModel, optional
        A load model of the flyer to reuse when it is the one ``spec`` names.
    reference : array_like, optional
        Reference (trim) state chi_ref (4,) [m/s, m/s, rad/s, rad]; default hover (0).

    Returns
    -------
    object
        A force source (studies/surrogate/sources.py, table.py, uvlm.py).

    Raises
    ------
    InputError
        For an unknown kind, a ``table`` without a path, or an argument to a source that takes none.
    """
    kind, _, argument = str(spec).partition(":")
    if kind in ("quasi-steady", "unsteady"):
        from flapdyn.aero.registry import load_model
        from flapdyn.studies.surrogate.sources import LoadModelSource

        if argument:
            raise InputError("--source", spec, f"the {kind} source takes no argument")
        name = "quasi_steady" if kind == "quasi-steady" else "unsteady"
        return LoadModelSource(model if model is not None and model.name == name else load_model(flyer, name),
                               reference)
    if kind == "table":
        if not argument:
            raise InputError("--source", spec, "name the file: table:PATH (docs/surrogate-sources.md gives the format)")
        from flapdyn.studies.surrogate.table import TableSource

        return TableSource(argument, flyer, reference=reference)
    if kind == "uvlm":
        from flapdyn.studies.surrogate.uvlm import UvlmSource

        return UvlmSource(flyer, reference=reference, options=argument or None)
    raise InputError("--source", spec, f"allowed: {', '.join(SOURCES)} (table:PATH)")


def fit_surrogate(source, design: PerturbationDesign | None = None, *, harmonics: int = HARMONICS,
                  samples: int = 200, runs_dir=None, farm: bool | None = None, scheduler=None,
                  workers: int | None = None, progress: bool = False, flyer_values: dict | None = None,
                  trim: dict | None = None):
    """A surrogate fit end to end: the design's runs by a force source, then the identification.

    Parameters
    ----------
    source : object
        A force source (:func:`make_source`); its flyer and reference state are used.
    design : PerturbationDesign, optional
        Default: a table source's own runs, else the ``narrow`` preset.
    harmonics : int
        Fourier order h of every coefficient (10 in seed 002).
    samples : int
        Samples per wingbeat of each run's final-cycle history.
    runs_dir : path-like, optional
        Folder that keeps each run, so a fit can resume.
    farm : bool, optional
        One dask task per run (default: only for sources that say they are slow).
    scheduler : str, optional
        Dask scheduler address for the farmed runs (default a LocalCluster, or DASK_SCHEDULER_ADDRESS).
    workers : int, optional
        Number of local dask workers.
    progress : bool
        Show a progress bar.
    flyer_values : dict, optional
        The flyer's flat dotted file values (a surrogate file keeps them, so commands can rebuild
        the flyer).
    trim : dict, optional
        How the flyer was trimmed (recorded in the attributes).

    Returns
    -------
    surrogate : Surrogate
        The identified surrogate, with its provenance and residual summary in ``attrs``.
    notes : list of str
        Notes from the runs.

    Raises
    ------
    InputError
        As :func:`~flapdyn.studies.surrogate.identify.identify` and the source.

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Secs 2.3-2.5, eqs 5-6.
    """
    flyer = source.flyer
    if design is None:
        held = getattr(source, "perturbations", None)
        if held is not None:
            from flapdyn.studies.surrogate.design import reference_chord, reference_speed

            U, c = reference_speed(flyer), reference_chord(flyer)
            design = design_from_dimensionless(held() / [U, U, U / c])
        else:
            design = PerturbationDesign.preset("narrow")
    started = time.time()
    histories, notes = run_design(source, design.perturbations(flyer), samples, runs_dir=runs_dir, farm=farm,
                                  scheduler=scheduler, workers=workers, progress=progress)
    attrs = {"source_kind": source.kind, "source": json.dumps(source.describe(), default=str),
             "design": json.dumps(design.describe()), "design_symmetric": int(design.symmetric_pairs),
             "samples_per_cycle": int(samples), "trim": json.dumps(trim or {}),
             "runs_elapsed_s": round(time.time() - started, 3)}
    s = identify(histories, flyer, harmonics, reference=source.reference, attrs=attrs, flyer_values=flyer_values)
    summary = residual_summary(s)
    s.attrs["residuals"] = json.dumps(summary)
    return s, notes


def fitted_flyer_values(values: dict) -> dict:
    """The flat dotted flyer-file values a surrogate file keeps (JSON-safe).

    Fields marked unknown where they do not matter are dropped (the same as absent), the load model
    too (the surrogate is the model of whoever reads it back).

    Parameters
    ----------
    values : dict
        Flat dotted flyer-file values.

    Returns
    -------
    dict
        The values to keep.
    """
    from flapdyn.models.flyer_schema import Unknown

    out = {}
    for key, value in values.items():
        if isinstance(value, Unknown) or key == "aero.model":
            continue
        out[key] = list(value) if isinstance(value, tuple) else value
    json.dumps(out)                     # a value JSON cannot hold is a bug here, not a user mistake
    return out


DERIVATIVE_UNITS = ("rows X/m, Z/m, M/I_y; columns u, w [per m/s], q [per rad/s]: Xu, Zw 1/s; Xq, Zq m/s; Mu, Mw "
                    "1/(m s); Mq 1/s")


def compare_derivatives(s, source) -> dict:
    """The surrogate's cycle-averaged derivatives against its source's load model.

    Both by complex step (studies/derivatives.py) at the same flyer and state. Relative
    differences of entries that vanish at the source (below 1e-6 of the largest entry of their
    row: the symmetry zeros of hover) are None.

    Parameters
    ----------
    s : Surrogate
        The surrogate.
    source : object
        The force source it was fitted to.

    Returns
    -------
    dict
        ``{"entries": ..., "units": ...}`` per derivative (dimensional, SI units as named); {} for
        sources that are not flapdyn load models.
    """
    from flapdyn.aero.surrogate import SurrogateModel
    from flapdyn.studies.derivatives import NAMES, complex_step_derivatives
    from flapdyn.studies.surrogate.sources import LoadModelSource

    if not isinstance(source, LoadModelSource):
        return {}
    import numpy as np

    fitted = complex_step_derivatives(SurrogateModel(source.flyer, surrogate=s)).mean
    truth = complex_step_derivatives(source.model).mean
    rows = np.max(np.abs(truth), axis=1, keepdims=True)
    entries = {}
    for name, a, b, scale in zip(NAMES, fitted.ravel(), truth.ravel(), np.repeat(rows, 3, axis=1).ravel()):
        rel = None if abs(b) <= 1e-6 * scale else float((a - b) / abs(b))
        entries[name] = {"surrogate": float(a), "source": float(b), "relative": rel}
    return {"entries": entries, "units": DERIVATIVE_UNITS}
