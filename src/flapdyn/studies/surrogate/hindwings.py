"""Seed 002 end to end: the Agrius convolvuli hawkmoth with hindwings (``agrius_full``) and
without (``agrius_forewing``). Each flyer is trimmed as the seed does (kinematic_trim.py:
feathering centre, frequency, centre of mass) with a flapdyn load model, its surrogate is fitted
from the force source on the seed's design, and the two are compared: the trim against seed 002
Table 2, the mean forces at the measured kinematics (39.14 Hz, feathering centre 7.36 deg)
against Table 3, the ratios against the area ratio (73 %) and the second-moment ratio (93 %),
and the mean aerodynamic power of flapping (seed 002 eq. 9, P = -sum F . v over the wing
surface; here the blade-element form of aero/blade_element.py) at the trim. The surrogate
systems' studies are study.py's.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flapdyn.aero.surrogate import SurrogateModel
from flapdyn.errors import InputError, NumericalFailure
from flapdyn.studies.surrogate.design import PerturbationDesign
from flapdyn.studies.surrogate.fit import fit_surrogate, fitted_flyer_values, make_source
from flapdyn.studies.surrogate.kinematic_trim import SEED_TABLE_2, kinematic_trim, trimmed_file_values
from flapdyn.studies.trim import earth_components, mean_loads

FLYERS = ("agrius_full", "agrius_forewing")
# seed 002 Table 3, measured kinematics: mean F_x (aft positive) and F_z (up) [mN], full / forewing
SEED_TABLE_3 = {"F_x_mN": (-1.13, -0.80), "F_z_mN": (7.28, 6.73)}
FEATHERING_ZERO_DEG = 90.0          # flapdyn's pitch angle of the seed's zero feathering (agrius_*.toml)


@dataclass(frozen=True)
class HindwingSurrogates:
    """The two seed-002 surrogate models and their comparison.

    Attributes
    ----------
    models : dict
        Flyer name (agrius_full, agrius_forewing) -> SurrogateModel.
    comparison : dict
        The comparison of the two (module docstring).
    """

    models: dict
    comparison: dict


def _flyer(name: str, trim_model: str):
    from flapdyn.models.species import build_flyer, read_flyer_file, with_overrides

    data = read_flyer_file(name)
    values = with_overrides(data.values, {"aero.model": trim_model})
    return build_flyer(name, values, data), values


def _measured(flyer, model):
    """Mean forces [mN] in the seed's earth axes (F_x aft, F_z up) at the measured kinematics."""
    from dataclasses import replace

    from flapdyn.studies.surrogate.kinematic_trim import with_feathering

    f = with_feathering(flyer, np.radians(FEATHERING_ZERO_DEG + 7.36))
    f = f.replace(kinematics=replace(f.kinematics, frequency=39.14))
    X, Z, _ = mean_loads(model.for_flyer(f))
    forward, up = earth_components(f, X, Z)
    return -1e3 * forward, 1e3 * up


def _power(model) -> dict:
    t, w = model.flyer.kinematics.cycle_quadrature()
    try:
        P = float(np.real(model.power(model.flyer.trim_state(), t)) @ w)
    except InputError as exc:
        return {"mean_W": None, "note": str(exc)}
    return {"mean_W": P, "per_mass_W_kg": P / model.flyer.body.mass, "model": model.name}


def hindwing_surrogates(source: str = "unsteady", *, trim_model: str | None = None, design: str = "seed",
                        runs_dir=None, progress: bool = False) -> HindwingSurrogates:
    """Trim, fit and compare the two seed-002 flyers, full-winged and forewing-only (module docstring).

    Parameters
    ----------
    source : str
        Force source (:func:`~flapdyn.studies.surrogate.fit.make_source`); default ``unsteady``.
    trim_model : str, optional
        Load model of the kinematic trim; default the source's (for uvlm: unsteady).
    design : {"seed", "narrow"}
        Perturbation design preset.
    runs_dir : path-like, optional
        Folder that keeps each run, so the fits can resume.
    progress : bool
        Show progress bars.

    Returns
    -------
    HindwingSurrogates
        The models and the comparison.

    Raises
    ------
    NumericalFailure
        If the kinematic trim of a flyer fails.
    InputError
        For an unknown source or design.

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
    """
    kind = source.partition(":")[0]
    trim_model = trim_model or {"quasi-steady": "quasi_steady"}.get(kind, "unsteady")
    models, trims, measured, power, flyers = {}, {}, {}, {}, {}
    for name in FLYERS:
        flyer, values = _flyer(name, trim_model)
        kt = kinematic_trim(flyer)
        if not kt.success:
            raise NumericalFailure(f"the kinematic trim of {name}", kt.reason)
        src = make_source(source, kt.flyer, model=kt.model)
        runs = None if runs_dir is None else Path(runs_dir) / name
        s, _ = fit_surrogate(src, PerturbationDesign.preset(design), runs_dir=runs, progress=progress,
                             flyer_values=fitted_flyer_values(trimmed_file_values(values, kt)), trim=kt.as_dict())
        models[name] = SurrogateModel(kt.flyer, surrogate=s)
        trims[name] = {**kt.as_dict(), "feathering_seed_deg": kt.feathering_deg - FEATHERING_ZERO_DEG,
                       "seed_table_2": SEED_TABLE_2[name], "model": trim_model}
        measured[name] = _measured(flyer, kt.model)
        power[name] = _power(kt.model)
        flyers[name] = kt.flyer
    full, fore = (flyers[n].wing for n in FLYERS)
    rows = {}
    for k, key in enumerate(SEED_TABLE_3):
        a, b = measured[FLYERS[0]][k], measured[FLYERS[1]][k]
        seed = SEED_TABLE_3[key]
        rows[f"mean {key} at the measured kinematics ({trim_model})"] = {
            "full": a, "forewing": b, "ratio": b / a, "seed_full": seed[0], "seed_forewing": seed[1],
            "seed_ratio": seed[1] / seed[0]}
    comparison = {"source": source, "design": design, "trim": trims, "measured_kinematics": rows,
                  "area_ratio": fore.area / full.area,
                  "second_moment_ratio": fore.area_moment(2, 1) / full.area_moment(2, 1),
                  "power": power,
                  "notes": ["the seed's Table 3 frame is not stated; compared here in earth axes (F_x aft, F_z up)",
                            "the mean forces at the measured kinematics come from the trim model, not the source"]}
    return HindwingSurrogates(models, comparison)
