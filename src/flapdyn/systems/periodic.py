"""The central abstraction: a time-periodic vector field x' = F(x, t), F(x, t + T) = F(x, t).

Nothing here knows what an insect is: a hovering flyer, the Kapitza pendulum or a test rig are
all PeriodicSystems. ``rhs`` is vectorized: x of shape (..., n) and t of shape (nt,) give
(..., nt, n); it must accept complex x (complex-step derivatives). ``breakpoints`` are the times
in [0, T) where F is not smooth in t (quadrature and integrators split there).

A batched system (``batch = B``) stacks B systems with the same period and breakpoints: rhs
takes x (B, ..., n) and returns (B, ..., nt, n), the sampler takes x (S, B, ..., n); the analyses
(averaging, Floquet) then return results with a leading batch axis.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

EVERY_STEP = "every step"     # PeriodicSystem.segments: every RK4 step of the period is a shooting node


@dataclass(frozen=True, eq=False)
class SplitField:
    """A field F(x, t) = c(t) + L(t) x + N(x) whose time dependence lies in a term affine in the
    state, given as PeriodicSystem.rhs with its parts: averaging then takes its period integrals
    once and evaluates Lambda_1, Lambda_2 and their Jacobians in closed form (analysis.averaging).
    It belongs to the rhs, so replacing the rhs drops it.

    Parameters
    ----------
    rhs : callable
        The field, as PeriodicSystem.rhs.
    forcing : callable
        ``forcing(t)`` -> c (B, nt, n), L (B, nt, n, n) at times t (nt,) [system time] (B = 1 for
        a system without a batch).
    nonlinear : callable
        ``nonlinear(x)`` -> N (B, n), dN/dx (B, n, n), d2N/dx2 (B, n, n, n) at states x (B, n).
    """

    rhs: Callable
    forcing: Callable
    nonlinear: Callable
    cache: dict = field(default_factory=dict, repr=False)      # period integrals per grid (averaging)

    def __call__(self, x, t):
        return self.rhs(x, t)


@dataclass(frozen=True)
class Samplers:
    """A sampler factory with its real variational companion (PeriodicSystem.sampler_factory).

    Parameters
    ----------
    sampler : callable
        ``sampler(times)`` -> f(x, k), the field at tabulated stage times [system time].
    variational : callable
        ``variational(times)`` -> g(X, k) in the tangent layout of `PeriodicSystem.variational`,
        or None where the system has none at these times.
    """

    sampler: Callable
    variational: Callable

    def __call__(self, times):
        return self.sampler(times)


@dataclass(frozen=True)
class PeriodicSystem:
    """A time-periodic vector field x' = F(x, t) with F(x, t + T) = F(x, t).

    The object every analysis (averaging, Floquet, simulation) works on.

    Parameters
    ----------
    rhs : callable
        ``rhs(x, t)``: x (..., n) (real or complex, for complex-step derivatives) and t (nt,)
        [system time] give F (..., nt, n); a batched system takes x (B, ..., n) and gives
        (B, ..., nt, n).
    period : float
        T [system time: s, or the phase for a batch in phase time].
    state_names : tuple of str
        Names of the n states.
    breakpoints : tuple of float
        Times in [0, T) where F is not smooth in t (quadrature and integrators split there).
    name : str
        A label.
    sampler_factory : callable, optional
        ``sampler_factory(times)`` -> f(x, k), a fast vectorized field at tabulated stage times
        (see `sampler`). A `Samplers` pair also gives the real variational sampler (see
        `variational`); it belongs to the sampler, so replacing the sampler factory drops it.
    batch : int, optional
        B systems stacked (same period and breakpoints); results get a leading batch axis.
    angles : tuple of int
        States that enter F only through sin and cos (defined modulo 2 pi).
    time_scale : float or numpy.ndarray
        Seconds per unit of system time (per batch member): rates are divided by it.
    segments : int or str, optional
        Shooting segments for Floquet analysis (None: its default; EVERY_STEP: every RK4 step is a
        shooting node, so that a Newton iteration is one batched RK4 step).
    """

    rhs: Callable[[np.ndarray, np.ndarray], np.ndarray]
    period: float
    state_names: tuple[str, ...]
    breakpoints: tuple[float, ...] = field(default_factory=tuple)
    name: str = ""
    sampler_factory: Callable | None = None
    batch: int | None = None              # B systems stacked: states carry a leading batch axis
    angles: tuple[int, ...] = ()          # states that enter F only through sin/cos (defined modulo 2 pi)
    time_scale: np.ndarray | float = 1.0  # seconds per unit of the system's time (per batch member)
    segments: int | str | None = None     # shooting segments for Floquet (None: its default; EVERY_STEP: one
                                          # per RK4 step); segments run side by side

    def sampler(self, times) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
        """The field at fixed stage times, for fixed-step integrators.

        Parameters
        ----------
        times : array_like
            The stage times [system time].

        Returns
        -------
        callable
            ``f(x, k)``: x (S, ..., n), k integer indices (S,); row s is F(x[s], times[k[s]]),
            a new array. Systems whose time dependence can be tabulated supply a fast
            ``sampler_factory``; otherwise rhs is called once per row.
        """
        times = np.asarray(times, dtype=float)
        if self.sampler_factory is not None:
            return self.sampler_factory(times)

        def f(x, k):
            return np.stack([self.rhs(x[s], times[ks:ks + 1])[..., 0, :] for s, ks in enumerate(k)])
        return f

    @property
    def split(self) -> SplitField | None:
        """The field's parts F = c(t) + L(t) x + N(x) where the rhs is a `SplitField`, else None."""
        return self.rhs if isinstance(self.rhs, SplitField) else None

    def variational(self, times) -> Callable[[np.ndarray, np.ndarray], np.ndarray] | None:
        """The field and its Jacobian at fixed stage times, in real arithmetic (or None).

        The tangent layout: X (S, B, n + 1, n + 1) holds, for row s and batch member b, the state
        and n tangent vectors as rows, each with a homogeneous last entry: X[s, b, 0] = [x, 1],
        X[s, b, j] = [v_j, 0] (j = 1..n). ``g(X, k)`` returns a new array of the same shape with
        rows [F(x, t), 0] and [J(x, t) v_j, 0], t = times[k[s]], J = dF/dx. Classical RK4 applied
        to this array integrates the state and its variational equations together, which gives
        the exact Jacobian of the discrete RK4 flow, as the complex step of the sampler does.

        Parameters
        ----------
        times : array_like
            The stage times [system time].

        Returns
        -------
        callable or None
            ``g(X, k)`` as above (B = 1 for a system without a batch), or None where the system
            supplies none (the analyses then use the complex step of `sampler`).
        """
        factory = getattr(self.sampler_factory, "variational", None)
        if factory is None:
            return None
        return factory(np.asarray(times, dtype=float))

    @property
    def dimension(self) -> int:
        """Number of states n."""
        return len(self.state_names)

    def cycle_grid(self, nodes_per_segment: int = 24, min_segments: int = 2):
        """Gauss quadrature over one period split at the breakpoints.

        Parameters
        ----------
        nodes_per_segment : int
            Gauss-Legendre nodes per smooth piece.
        min_segments : int
            Pieces are split evenly until there are at least this many.

        Returns
        -------
        CycleGrid
            Nodes, weights and running integrals over one period (numerics.cycle_grid).
        """
        from flapdyn.numerics.cycle_grid import CycleGrid

        return CycleGrid.build(self.period, self.breakpoints, nodes_per_segment, min_segments)
