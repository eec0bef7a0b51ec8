"""What a parameter study computes at each point: trim, cycle-averaged derivatives, the
eigenvalues of direct (Lambda_1) and second-order (Lambda_1 + Lambda_2) averaging at the trim
state, Floquet of the linear periodic system about it and of the true periodic orbit, and the
verdict (the orbit's Floquet answer, and how many of the other methods disagree with it).

``evaluate_points`` works on a whole batch of points: batched trim (studies.trim.trim_batch),
then, per group of flyers that share their quadrature phases, the stability batch of
studies.stability (the same code as `flapdyn analyze`, array code over the batch axis). A study
over frequency, mass, hinge or amplitude is one group. Unlike `flapdyn analyze`, a study does
not search for the second-order averaged equilibrium (SweepOptions.stability), so its verdict
compares four methods. The outputs are described in studies.sweep.outputs.
"""

from __future__ import annotations

import numpy as np

from flapdyn.aero.registry import load_model
from flapdyn.errors import InputError
from flapdyn.studies.stability import NUMERICAL_FAILURES, evaluate_stability, failure_reason
from flapdyn.studies.sweep.outputs import SweepOptions, empty_outputs, stability_outputs, trim_outputs
from flapdyn.studies.trim import trim_batch

FAILURES = NUMERICAL_FAILURES


def evaluate_points(template, assignments: dict, options: SweepOptions) -> dict[str, np.ndarray]:
    """Evaluate a batch of study points (the chunk function of :func:`run_sweep`).

    Parameters
    ----------
    template : FlyerTemplate
        The base flyer.
    assignments : dict
        Swept flyer field -> values (P,) in the field's units; empty for the base flyer itself
        (one point).
    options : SweepOptions
        Trim and level of the study.

    Returns
    -------
    dict of str to numpy.ndarray
        The outputs (studies.sweep.outputs.OUTPUTS, those of ``options.level``), each with a
        leading axis of P points. A point that fails has status 1 (trim failed), 2 (invalid
        input) or 3 (numerical failure), a reason and NaN; it never raises.
    """
    n = len(next(iter(assignments.values()))) if assignments else 1
    out = empty_outputs(n, options)
    models = {}
    flyers = template.flyers(assignments) if assignments else [template.base]
    base = _base_model(template)
    for i, flyer in enumerate(flyers):
        try:
            if isinstance(flyer, InputError):
                raise flyer
            # a point that kept the base flyer's [aero] data (every DIRECT_FIELDS study): the base
            # model for this flyer, as load_model would build it, without checking the tables again
            same_aero = base is not None and flyer.aero is base.flyer.aero
            models[i] = base.for_flyer(flyer) if same_aero else load_model(flyer)
        except InputError as exc:
            out["status"][i], out["reason"][i] = 2, str(exc)[:200]
    idx = list(models)
    trimmed, series = {}, {}
    linearize = options.level == "averaged"      # the trim's own derivative series serve the averaging
    for i, result in zip(idx, trim_batch([models[i] for i in idx], options.trim, options.trim_for,
                                         linearize=linearize)):
        if isinstance(result, InputError):
            out["status"][i], out["reason"][i] = 2, str(result)[:200]
            continue
        for name, value in trim_outputs(result).items():
            out[name][i] = value
        if result.success or result.method == "none":
            trimmed[i], series[i] = result.model, result.series
        else:
            out["status"][i], out["reason"][i] = 1, (result.reason or "not trimmed")[:200]
    for members in _phase_groups(trimmed).values():
        _analyse_group(out, members, trimmed, options, series)
    return out


def _base_model(template):
    """The base flyer's load model, or None where the base flyer itself is refused by it."""
    try:
        return load_model(template.base)
    except InputError:
        return None


def _phase_groups(models: dict) -> dict:
    groups: dict = {}
    for i, m in models.items():
        k = m.flyer.kinematics
        t, _ = k.cycle_quadrature()
        groups.setdefault((t / k.period).round(9).tobytes(), []).append(i)
    return groups


def _analyse_group(out, members, models, options: SweepOptions, series) -> None:
    """One stability batch for the group (with the derivative series the trims computed, where
    they did); where it fails numerically, its points one by one, so that only the culprit is
    marked."""
    try:
        _store(out, members, evaluate_stability([models[i] for i in members], options.stability(),
                                                [series[i] for i in members]))
        return
    except (FAILURES + (InputError,)) as exc:
        if len(members) == 1:
            out["status"][members[0]], out["reason"][members[0]] = _failure(exc)
            return
    for i in members:
        try:
            _store(out, [i], evaluate_stability([models[i]], options.stability(), [series[i]]))
        except (FAILURES + (InputError,)) as exc:
            out["status"][i], out["reason"][i] = _failure(exc)


def _failure(exc) -> tuple[int, str]:
    if isinstance(exc, InputError):
        return 2, str(exc)[:200]
    return 3, failure_reason(exc)[:200]


def _store(out, members, batch) -> None:
    for name, v in stability_outputs(batch).items():
        out[name][members] = v
    out["status"][members] = 0
    out["reason"][members] = ""
