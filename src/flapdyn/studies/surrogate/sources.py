"""Force sources (seed 002): run a flyer's kinematics at a constant body perturbation and return
the periodic force and moment histories of the final cycle.

The contract (DESIGN.md "Load models": a source is not a load model; a surrogate identified from
one is): a ``ForceSource`` is made for one flyer at a reference state (the trim state: hover,
chi_ref = 0, unless given) and answers ``run(perturbations, samples)``:

- ``perturbations`` (R, 3): body velocity perturbations (du, dw, dq) [m/s, m/s, rad/s] in
  flapdyn's body axes (x forward, z down, q nose up), each held constant over the whole run and
  added to the reference state (a body moving forward at du > 0 sees an inflow of -du);
- the result is a ``ForceHistories``: the loads X, Z [N] and M [N m] of both wings in body axes at
  ``samples`` uniformly spaced times of the final cycle, t_k = (k / samples) T, k = 0..samples-1
  (times measured from the start of the flyer's kinematics, so phase 0 is the same instant for
  every source), one row per perturbation.

A source that has a start-up transient (a CFD or vortex-lattice run started impulsively) runs as
many cycles as it needs and reports only the last; flapdyn's own load models are periodic at once.
Sources are picklable, so the runs of a design can be farmed on dask workers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flapdyn.errors import InputError

OUTPUTS = ("X", "Z", "M")           # the loads, flapdyn body axes
AXES = ("u", "w", "q")              # the perturbation components
UNITS = {"X": "N", "Z": "N", "M": "N m", "u": "m/s", "w": "m/s", "q": "rad/s"}


@dataclass(frozen=True)
class ForceHistories:
    """Loads of R runs of a force source over the final cycle.

    Attributes
    ----------
    perturbations : numpy.ndarray
        (R, 3) body perturbations (du, dw, dq) [m/s, m/s, rad/s].
    phase : numpy.ndarray
        (samples,) sample phases t / T in [0, 1) [-].
    loads : numpy.ndarray
        (R, samples, 3) X, Z [N] and M [N m] in body axes.
    period : float
        Wingbeat period T [s].
    notes : tuple of str
        One per run: what the source says about it ("" if nothing).
    """

    perturbations: np.ndarray
    phase: np.ndarray
    loads: np.ndarray
    period: float
    notes: tuple = field(default_factory=tuple)

    def __post_init__(self):
        R = np.shape(self.perturbations)[0]
        if np.shape(self.loads) != (R, len(self.phase), 3):
            raise ValueError(f"loads of shape {np.shape(self.loads)}, expected {(R, len(self.phase), 3)}")
        if not self.notes:
            object.__setattr__(self, "notes", ("",) * R)

    @property
    def times(self) -> np.ndarray:
        """The sample times [s] in the cycle."""
        return self.phase * self.period


def uniform_phase(samples: int) -> np.ndarray:
    """Sample phases k / samples, k = 0..samples-1, of every source.

    At least 2h + 2 samples are needed for h harmonics; the default 200 resolves 10 harmonics 20
    times over.

    Parameters
    ----------
    samples : int
        Samples per cycle.

    Returns
    -------
    numpy.ndarray
        (samples,) phases t / T [-].
    """
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not 8 <= samples <= 100_000:
        raise InputError("samples", samples, "allowed: an integer in [8, 100000] samples per cycle")
    return np.arange(int(samples)) / int(samples)


def check_perturbations(perturbations) -> np.ndarray:
    """Body perturbations as a finite (R, 3) float array.

    Parameters
    ----------
    perturbations : array_like
        (R, 3) or (3,) perturbations (du, dw, dq) [m/s, m/s, rad/s].

    Returns
    -------
    numpy.ndarray
        (R, 3) float array.

    Raises
    ------
    InputError
        If the shape is not (R, 3) or a value is not finite.
    """
    p = np.asarray(perturbations, dtype=float)
    if p.ndim == 1:
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != 3 or not len(p):
        raise InputError("perturbations", p.shape, "an (R, 3) array of (du [m/s], dw [m/s], dq [rad/s])")
    if not np.all(np.isfinite(p)):
        raise InputError("perturbations", p.tolist(), "must be finite numbers")
    return p


class ForceSource:
    """Base class of force sources (module docstring).

    A force source runs a flyer at constant perturbations (du, dw, dq) of its reference state and
    returns the periodic force histories (seed 002); ``kind`` names it (quasi-steady, unsteady,
    table, uvlm).

    Parameters
    ----------
    flyer : Flyer
        The flyer whose kinematics it runs.
    reference : array_like, optional
        The state chi_ref (4,) [m/s, m/s, rad/s, rad] the perturbations are added to; default
        hover (0).

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
    """

    kind: str = ""

    def __init__(self, flyer, reference=None):
        self.flyer = flyer
        self.reference = np.zeros(4) if reference is None else np.asarray(reference, dtype=float)

    @property
    def period(self) -> float:
        """Wingbeat period T [s]."""
        return self.flyer.kinematics.period

    def run(self, perturbations, samples: int = 200) -> ForceHistories:
        """The final-cycle loads at every perturbation (module docstring).

        Parameters
        ----------
        perturbations : array_like
            (R, 3) body perturbations [m/s, m/s, rad/s].
        samples : int
            Samples per cycle.

        Returns
        -------
        ForceHistories
            The histories.
        """
        raise NotImplementedError

    def describe(self) -> dict:
        """What made the histories (a surrogate file records it as its provenance)."""
        return {"kind": self.kind}


class LoadModelSource(ForceSource):
    """flapdyn's own load models as a force source.

    The loads at the constant state chi_ref + (du, dw, dq, 0) over one cycle (the models are
    quasi-steady in the body state, so the first cycle is already periodic; theta does not enter
    body-axis loads). Fast: one vectorized call for every run.

    Parameters
    ----------
    model : LoadModel
        The load model (its flyer is the one run).
    reference : array_like, optional
        chi_ref (4,) [m/s, m/s, rad/s, rad]; default hover (0).
    """

    def __init__(self, model, reference=None):
        super().__init__(model.flyer, reference)
        self.model = model
        self.kind = {"quasi_steady": "quasi-steady"}.get(model.name, model.name)

    def run(self, perturbations, samples: int = 200) -> ForceHistories:
        p = check_perturbations(perturbations)
        phase = uniform_phase(samples)
        chi = self.reference + np.pad(p, ((0, 0), (0, 1)))
        X, Z, M = self.model.loads(chi, phase * self.period)
        return ForceHistories(p, phase, np.stack([np.real(X), np.real(Z), np.real(M)], axis=-1), self.period)

    def describe(self) -> dict:
        return {"kind": self.kind, "load_model": self.model.describe(), "reference_state": self.reference.tolist()}
