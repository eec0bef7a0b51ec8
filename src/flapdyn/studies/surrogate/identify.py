"""Identification of the seed-002 surrogate (eqs 5-6) from the runs of a force source.

1. Each run's final-cycle history of X, Z, M is projected on a Fourier series of order h by least
   squares (``fourier_fit``; on uniform samples this is the discrete Fourier transform), keeping
   what the truncation leaves out as the run's truncation energy: the energy of the residual over
   the energy of the history's oscillating part.
2. Per output i, axis j and Fourier coefficient, the change from the reference run, dF(p) =
   F(p) - F(0), is fitted by least squares to C p + D p^2 over that axis' runs (the intercept is
   the reference run itself, as in the seed). With every value paired with its negative the two
   decouple: C comes from the odd part (F(p) - F(-p)) / 2p and D from the even part.
3. The residuals: each run's history against the surrogate at its perturbation (rms, relative to
   the rms of the reference run's history), and the identified range of each axis.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from flapdyn.aero.surrogate import Surrogate, wing_motion
from flapdyn.errors import InputError
from flapdyn.studies.surrogate.design import (AXES, PerturbationDesign, design_from_dimensionless, reference_chord,
                                              reference_speed)
from flapdyn.studies.surrogate.sources import ForceHistories, OUTPUTS

HARMONICS = 10          # seed 002: "the tenth-order Fourier series (h = 10) was found to be sufficient"


def fourier_basis(phase, harmonics: int) -> np.ndarray:
    """Fourier design matrix: 1, cos(2 pi k phase), sin(2 pi k phase) for k = 1..h.

    Parameters
    ----------
    phase : array_like
        (n,) phases t / T [-].
    harmonics : int
        Order h.

    Returns
    -------
    numpy.ndarray
        (n, 2h + 1), columns [1, cos 1..h, sin 1..h].
    """
    phase = np.asarray(phase, dtype=float)
    k = np.arange(1, harmonics + 1)
    angle = 2.0 * np.pi * phase[:, None] * k
    return np.concatenate([np.ones((len(phase), 1)), np.cos(angle), np.sin(angle)], axis=1)


def to_parts(flat: np.ndarray, harmonics: int) -> np.ndarray:
    """Flat Fourier coefficients [a0, a1..ah, b1..bh] as (cos, sin) parts.

    Parameters
    ----------
    flat : numpy.ndarray
        (..., 2h + 1) coefficients.
    harmonics : int
        Order h.

    Returns
    -------
    numpy.ndarray
        (..., h + 1, 2): cos and sin parts of harmonics 0..h (b0 = 0).
    """
    out = np.zeros(flat.shape[:-1] + (harmonics + 1, 2))
    out[..., :, 0] = flat[..., :harmonics + 1]
    out[..., 1:, 1] = flat[..., harmonics + 1:]
    return out


def least_squares(A, B) -> np.ndarray:
    """argmin ||A x - B|| for a full-rank A by QR.

    numpy's lstsq (an SVD with threaded BLAS) stalled at 0.2 s on these small problems.

    Parameters
    ----------
    A : numpy.ndarray
        (n, k) full-rank matrix.
    B : numpy.ndarray
        (n, ...) right-hand sides.

    Returns
    -------
    numpy.ndarray
        (k, ...) solution.
    """
    Q, R = np.linalg.qr(A)
    return np.linalg.solve(R, Q.T @ B)


def fourier_fit(phase, values, harmonics: int = HARMONICS) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares Fourier coefficients of histories sampled at phases.

    Parameters
    ----------
    phase : array_like
        (n,) phases t / T [-].
    values : array_like
        (..., n) histories (any unit).
    harmonics : int
        Order h; n must be at least 2h + 2.

    Returns
    -------
    parts : numpy.ndarray
        (..., h + 1, 2) cos and sin parts, in the unit of ``values``.
    truncation : numpy.ndarray
        (...,) the residual's energy over the energy of the values' oscillating part [-] (0 for a
        series of order <= h; NaN for a constant history).

    Raises
    ------
    InputError
        If there are fewer than 2h + 2 samples.
    """
    values = np.asarray(values, dtype=float)
    n = len(phase)
    if n < 2 * harmonics + 2:
        raise InputError("samples", n, f"at least {2 * harmonics + 2} samples per cycle for {harmonics} harmonics")
    A = fourier_basis(phase, harmonics)
    flat = least_squares(A, values.reshape(-1, n).T).T.reshape(values.shape[:-1] + (A.shape[1],))
    fit = flat @ A.T
    oscillating = values - values.mean(axis=-1, keepdims=True)
    energy = np.sum(oscillating ** 2, axis=-1)
    residual = np.sum((values - fit) ** 2, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        truncation = np.where(energy > 0, residual / energy, np.nan)
    return to_parts(flat, harmonics), truncation


def identify(histories: ForceHistories, flyer, harmonics: int = HARMONICS, *, reference=None,
             attrs: dict | None = None, flyer_values: dict | None = None) -> Surrogate:
    """The seed-002 surrogate (eqs 5-6) of a force source's runs (module docstring).

    Parameters
    ----------
    histories : ForceHistories
        The runs: the reference run at p = 0 and runs along one axis at a time.
    flyer : Flyer
        The flyer run (its U_ref, C_m, period, hinge offset and wing motion).
    harmonics : int
        Fourier order h (10 in seed 002).
    reference : array_like, optional
        Reference state chi_ref (4,) [m/s, m/s, rad/s, rad]; default hover (0).
    attrs : dict, optional
        Provenance to keep in the surrogate.
    flyer_values : dict, optional
        The flyer's flat dotted file values to keep.

    Returns
    -------
    Surrogate
        The identified surrogate.

    Raises
    ------
    InputError
        If the runs are not one reference run plus single-axis runs, or have too few samples.

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Eqs 5-6, Sec. 2.5.
    """
    U, c = reference_speed(flyer), reference_chord(flyer)
    scales = np.array([U, U, U / c])
    p = histories.perturbations / scales
    design = design_from_dimensionless(p)
    coeffs, truncation = fourier_fit(histories.phase, np.moveaxis(histories.loads, -1, 1), harmonics)  # (R, 3, h+1, 2)
    ref = int(np.flatnonzero(np.all(p == 0, axis=1))[0])
    equilibrium = coeffs[ref]
    linear = np.zeros((3, 3, harmonics + 1, 2))
    quadratic = np.zeros_like(linear)
    ranges = np.zeros((3, 2))
    for j, axis in enumerate(AXES):
        rows = np.flatnonzero(p[:, j] != 0)
        x = p[rows, j]
        basis = np.stack([x, x * x], axis=1)                               # (r, 2)
        change = (coeffs[rows] - equilibrium).reshape(len(rows), -1)     # (r, 3 (h+1) 2)
        sol = least_squares(basis, change).reshape(2, 3, harmonics + 1, 2)
        linear[:, j], quadratic[:, j] = sol[0], sol[1]
        ranges[j] = (min(0.0, x.min()), max(0.0, x.max()))
    k = flyer.kinematics
    s = Surrogate(equilibrium=equilibrium, linear=linear, quadratic=quadratic, period=k.period, u_ref=U, chord=c,
                  reference_state=np.zeros(4) if reference is None else np.asarray(reference, dtype=float),
                  ranges=ranges, hinge_offset=flyer.body.hinge_offset,
                  wing_motion=wing_motion(flyer), flyer_name=flyer.name,
                  flyer_values=dict(flyer_values or {}), attrs=dict(attrs or {}))
    fitted = s.evaluate(p[:, None, :], histories.phase[None, :])          # (R, n, 3)
    scale = np.sqrt(np.mean(histories.loads[ref] ** 2, axis=0))          # rms of the reference run, per output
    rms = np.sqrt(np.mean((histories.loads - fitted) ** 2, axis=1)) / np.where(scale > 0, scale, 1.0)
    runs = _runs_dataset(histories, p, design, truncation, rms)
    return replace(s, runs=runs)


def _runs_dataset(histories: ForceHistories, p, design: PerturbationDesign, truncation, rms):
    import xarray as xr

    R = len(p)
    axis = np.array([AXES[int(np.flatnonzero(row)[0])] if np.any(row) else "reference" for row in p], dtype=object)
    return xr.Dataset(
        {"run_p": (("run", "axis"), p, {"units": "1", "long_name": "dimensionless perturbation of the run"}),
         "run_perturbation": (("run", "axis"), histories.perturbations,
                              {"units": "m/s, m/s, rad/s", "long_name": "body perturbation of the run (du, dw, dq)"}),
         "run_axis": (("run",), axis.astype(str), {"units": "1", "long_name": "the axis the run perturbs"}),
         "run_history": (("run", "sample", "output"), histories.loads,
                         {"units": "N or N m", "long_name": "the source's loads over the final cycle"}),
         "run_truncation_energy": (("run", "output"), truncation,
                                   {"units": "1", "long_name": "energy of the history beyond the Fourier order, over "
                                    "the energy of its oscillating part"}),
         "run_residual_rms": (("run", "output"), rms,
                              {"units": "1", "long_name": "rms of history minus surrogate, over the rms of the "
                               "reference run's history"}),
         "run_note": (("run",), np.array(list(histories.notes) or [""] * R, dtype=str),
                      {"units": "1", "long_name": "what the source says about the run"})},
        coords={"run": np.arange(R), "sample": np.arange(len(histories.phase)),
                "sample_phase": (("sample",), histories.phase, {"units": "1", "long_name": "wingbeat phase t / T"})},
    )


def residual_summary(s: Surrogate) -> dict:
    """The worst residual and truncation energy per output, and the identified ranges.

    Parameters
    ----------
    s : Surrogate
        A surrogate with its runs.

    Returns
    -------
    dict
        Per output (X, Z, M) the worst relative rms residual and truncation energy [-], and the
        identified range of each axis [-].
    """
    r = s.runs
    out = {"identified_range": {a: [float(v) for v in s.ranges[j]] for j, a in enumerate(AXES)}}
    if r is not None:
        res = r["run_residual_rms"].values
        trunc = r["run_truncation_energy"].values
        out["worst_residual_rms"] = {o: _worst(res[:, i]) for i, o in enumerate(OUTPUTS)}
        out["worst_truncation_energy"] = {o: _worst(trunc[:, i]) for i, o in enumerate(OUTPUTS)}
        out["runs"] = int(r.sizes["run"])
    return out


def _worst(values) -> float:
    """The largest finite value, NaN when there is none (an output that is zero in every run)."""
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else float("nan")
