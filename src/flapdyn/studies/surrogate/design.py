"""The perturbation design of a surrogate fit (seed 002 Sec. 2.5): one run at the reference (trim)
state and runs along one axis at a time, the perturbations dimensionless, p = (du / U_ref, dw /
U_ref, dq C_m / U_ref), U_ref = 2 Phi_pp f R = 4 Phi f R (Phi: flapdyn's stroke amplitude, half
the peak-to-peak) and C_m the mean chord.

Seed 002 used 8 u runs and 8 w runs in -1 < p < 1 and 6 q runs in -0.05 < p < 0.05 (23 runs) and
does not give the values; ``SEED`` takes them symmetric, {+-0.05, +-0.25, +-0.5, +-1.0} for u
and w and {+-0.005, +-0.025, +-0.05} for q. There the linear terms absorb the cubic and higher
terms of the source (its averaged Z_w comes out 2.3 times the quasi-steady one for the hawkmoth).
``NARROW`` keeps |p| <= 0.025 for u, w ({+-0.00625, +-0.0125, +-0.01875, +-0.025}) and <= 0.005
for q ({+-0.00125, +-0.0025, +-0.00375, +-0.005}), where the linear terms are the source's
derivatives at the trim state: the quasi-steady Z_w to 0.5 % (at |p| <= 0.05 it is 1.6 % off, the
stroke reversals making the loads non-smooth in w), the other derivatives to 0.1 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flapdyn.errors import InputError

AXES = ("u", "w", "q")
SEED = {"u": (0.05, 0.25, 0.5, 1.0), "w": (0.05, 0.25, 0.5, 1.0), "q": (0.005, 0.025, 0.05)}
NARROW = {"u": (0.00625, 0.0125, 0.01875, 0.025), "w": (0.00625, 0.0125, 0.01875, 0.025),
          "q": (0.00125, 0.0025, 0.00375, 0.005)}
PRESETS = {"seed": SEED, "narrow": NARROW}
LIMITS = {"u": 5.0, "w": 5.0, "q": 1.0}          # |p| above these is no perturbation of a trim state


def reference_speed(flyer) -> float:
    """U_ref = 2 Phi_pp f R, the mean wingtip speed of the stroke (seed 002 eq. 2).

    Parameters
    ----------
    flyer : Flyer
        The flyer (Phi_pp = twice the stroke amplitude [rad], f [Hz], R [m]).

    Returns
    -------
    float
        U_ref [m/s].

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Eq. 2.
    """
    k = flyer.kinematics
    return 4.0 * k.stroke.amplitude * k.frequency * flyer.wing.length


def reference_chord(flyer) -> float:
    """C_m, the mean chord (seed 002 Table 1).

    Parameters
    ----------
    flyer : Flyer
        The flyer.

    Returns
    -------
    float
        C_m [m].
    """
    return flyer.wing.mean_chord


@dataclass(frozen=True)
class PerturbationDesign:
    """The dimensionless perturbations of a surrogate fit, per axis (seed 002 Sec. 2.5).

    Every design also has the reference run (p = 0), which is not listed. ``runs()`` lists
    (axis index or -1, p) in run order: the reference run first.

    Attributes
    ----------
    u, w : tuple of float
        Values of du / U_ref and dw / U_ref [-]: at least two different, nonzero, |p| <= 5.
    q : tuple of float
        Values of dq C_m / U_ref [-]: at least two different, nonzero, |p| <= 1.

    Raises
    ------
    InputError
        If an axis has fewer than two different values or a value is zero, not finite or too large.

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Sec. 2.5.
    """

    u: tuple[float, ...]
    w: tuple[float, ...]
    q: tuple[float, ...]

    def __post_init__(self):
        for axis in AXES:
            values = getattr(self, axis)
            if len(values) < 2 or len(set(values)) != len(values):
                raise InputError(f"--{axis}-values", ",".join(f"{v:g}" for v in values),
                                 "give at least two different nonzero values (a linear and a quadratic term each)")
            for v in values:
                if not math.isfinite(v) or v == 0 or abs(v) > LIMITS[axis]:
                    raise InputError(f"--{axis}-values", v, f"allowed: nonzero, |p| <= {LIMITS[axis]:g} (p is "
                                     f"dimensionless: {axis} / {'U_ref' if axis != 'q' else '(U_ref / C_m)'})")

    @classmethod
    def symmetric(cls, magnitudes: dict) -> "PerturbationDesign":
        """A design with +- each magnitude on each axis.

        Parameters
        ----------
        magnitudes : dict
            Axis (``u``, ``w``, ``q``) -> magnitudes [-].

        Returns
        -------
        PerturbationDesign
            The design.
        """
        return cls(**{a: tuple(s * m for m in magnitudes[a] for s in (-1.0, 1.0)) for a in AXES})

    @classmethod
    def preset(cls, name: str) -> "PerturbationDesign":
        """A named design: ``seed`` (seed 002's ranges) or ``narrow`` (|p| <= 0.025, q <= 0.005).

        Parameters
        ----------
        name : {"seed", "narrow"}
            Preset name.

        Returns
        -------
        PerturbationDesign
            The design.

        Raises
        ------
        InputError
            For an unknown name.
        """
        if name not in PRESETS:
            raise InputError("--design", name, f"allowed: {', '.join(PRESETS)}")
        return cls.symmetric(PRESETS[name])

    def runs(self) -> list[tuple[int, float]]:
        """(axis index or -1, p) of every run, the reference run (-1, 0) first."""
        return [(-1, 0.0)] + [(j, float(v)) for j, a in enumerate(AXES) for v in getattr(self, a)]

    def dimensionless(self) -> np.ndarray:
        """(R, 3) dimensionless perturbations, the reference run first."""
        out = np.zeros((len(self.runs()), 3))
        for k, (j, v) in enumerate(self.runs()):
            if j >= 0:
                out[k, j] = v
        return out

    def perturbations(self, flyer) -> np.ndarray:
        """Body perturbations of every run for a flyer.

        Parameters
        ----------
        flyer : Flyer
            The flyer (its U_ref and C_m).

        Returns
        -------
        numpy.ndarray
            (R, 3) [m/s, m/s, rad/s], the reference run first.
        """
        U, c = reference_speed(flyer), reference_chord(flyer)
        return self.dimensionless() * np.array([U, U, U / c])

    def describe(self) -> dict:
        """The values per axis as lists (JSON)."""
        return {a: list(getattr(self, a)) for a in AXES}

    @property
    def symmetric_pairs(self) -> bool:
        """Whether every value comes with its negative (then C is the odd part, D the even part)."""
        return all(sorted(getattr(self, a)) == sorted(-v for v in getattr(self, a)) for a in AXES)


def design_from_dimensionless(p: np.ndarray) -> PerturbationDesign:
    """The design of a set of dimensionless runs (a table source's runs).

    Parameters
    ----------
    p : numpy.ndarray
        (R, 3) dimensionless perturbations [-].

    Returns
    -------
    PerturbationDesign
        The design.

    Raises
    ------
    InputError
        Unless there is exactly one reference run with p = 0 and every other run perturbs one axis.
    """
    p = np.asarray(p, dtype=float)
    zero = np.all(p == 0, axis=1)
    if zero.sum() != 1:
        raise InputError("design", f"{int(zero.sum())} runs at p = 0", "a surrogate needs exactly one run at the "
                         "reference state (p = 0)")
    values = {a: [] for a in AXES}
    for row in p[~zero]:
        nz = np.flatnonzero(row)
        if len(nz) != 1:
            raise InputError("design", row.tolist(), "every run but the reference perturbs one axis only (seed 002 "
                             "has no cross terms)")
        values[AXES[nz[0]]].append(float(row[nz[0]]))
    return PerturbationDesign(**{a: tuple(v) for a, v in values.items()})
