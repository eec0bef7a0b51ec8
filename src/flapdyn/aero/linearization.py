"""Linearization of a load model's loads in the body state about the trim state chi0
(Flyer.trim_state: zero at hover, the free stream (u0, w0) in forward flight): g0(t) and G(t) of
seed 001 eq. 8, g_a(chi0 + dchi, t) ~ g0(t) + G(t) dchi, by complex step (exact to machine
precision). g0 and G are per unit mass (X, Z rows) and pitch inertia (M row)."""

from __future__ import annotations

import numpy as np

from flapdyn.aero.loads import BatchedLoads, stack_loads
from flapdyn.aero.registry import as_load_model
from flapdyn.numerics.allocator import freed_memory_kept
from flapdyn.numerics.complex_step import probe, split

STATE_COLUMNS = (0, 1, 2)     # u, w, q: the states the loads depend on (theta does not enter them)


def derivative_series(model, t) -> tuple[np.ndarray, np.ndarray]:
    """g0(t) (nt, 3) and G(t) (nt, 3, 3) of a load model (or of a flyer's own model) at any times
    t, by complex step at the trim state (Martins et al. 2003; seed 000 Sec. III)."""
    model = as_load_model(model)
    flyer = model.flyer
    chi = probe(flyer.trim_state(), STATE_COLUMNS, base=False)            # (3 probes, 4)
    loads = np.stack(model.loads(chi, np.asarray(t, dtype=float)), axis=-1) * per_unit(flyer)
    return split(loads, base=False, axis=-3)


def measured_derivative_series(model, chi, ks) -> tuple[np.ndarray, np.ndarray]:
    """g0 (nt, 3) and G (nt, 3, 3) of a load model at states chi (nt, 4) paired with a kinematic
    state ks whose arrays are (nt,): the wing motion measured rather than the flyer's law (marker
    data, experiments/markers/), by the same complex step."""
    model = as_load_model(model)
    probes = probe(np.asarray(chi, dtype=float), STATE_COLUMNS)                 # (nt, 4 probes, 4)
    lifted = type(ks)(*(None if v is None else np.asarray(v)[:, None] for v in ks))
    loads = np.stack(model.evaluate(probes, lifted), axis=-1) * per_unit(model.flyer)     # (nt, 4, 3)
    return split(loads, axis=-2)


BLOCK = 16    # members per array call of the batched series where freed memory is kept (fastest of 4, 8, 16)


def batch_derivative_series(models, phase) -> tuple[np.ndarray, np.ndarray]:
    """derivative_series of B models (or flyers) at t_b = phase * T_b: g0 (B, nt, 3), G (B, nt, 3,
    3) (a scalar phase counts as nt = 1). Where the process keeps its freed memory
    (numerics.allocator.freed_memory_kept), blocks of BLOCK members are one array computation (the
    load models' batched form, aero.loads.stack_loads), in about 0.8 of the time of one member at a
    time (docs/benchmarks.md); elsewhere one member at a time."""
    if isinstance(models, BatchedLoads):
        models = models.models
    phase = np.atleast_1d(np.asarray(phase, dtype=float))
    models = [as_load_model(m) for m in models]
    return batch_derivative_series_at(models, [phase * m.flyer.kinematics.period for m in models])


def batch_derivative_series_at(models, times) -> tuple[np.ndarray, np.ndarray]:
    """:func:`batch_derivative_series` at each member's own times (B sequences of nt times [s]),
    for instance its cycle quadrature: per member, derivative_series(model, times[b]) (to the last
    bit where a block's members share their load-model class and none has an elevation law; to
    round-off where the others then run the elevation code at theta = 0)."""
    models = [as_load_model(m) for m in models]
    values, jacobians = [], []
    size = BLOCK if freed_memory_kept() else 1
    for j in range(0, len(models), size):
        block = models[j:j + size]
        chi = probe(np.stack([m.flyer.trim_state() for m in block]), STATE_COLUMNS, base=False)   # (b, 3, 4)
        scale = np.stack([per_unit(m.flyer) for m in block])[:, None, None, :]
        loads = np.stack(stack_loads(block).loads_at(chi, times[j:j + size]), axis=-1) * scale     # (b, 3, nt, 3)
        g0, G = split(loads, base=False, axis=-3)
        values.append(g0)
        jacobians.append(G)
    return np.concatenate(values), np.concatenate(jacobians)


def per_unit(flyer) -> np.ndarray:
    """The factors that turn loads (X, Z, M) into accelerations, as g0 and G hold them.

    Parameters
    ----------
    flyer : Flyer

    Returns
    -------
    numpy.ndarray
        (1/m, 1/m, 1/I_y) [1/kg, 1/kg, 1/(kg m^2)].
    """
    return np.array([1.0 / flyer.body.mass, 1.0 / flyer.body.mass, 1.0 / flyer.body.pitch_inertia])

