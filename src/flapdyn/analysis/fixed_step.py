"""The one fixed-step integrator of flapdyn: classical RK4 with steps aligned with a periodic
system's breakpoints (F may jump there; the end stages are evaluated one-sidedly, just inside the
step), used by Floquet analysis (shooting segments side by side) and by simulation (many initial
states side by side).

The integrand is the system's ``sampler`` over all stage times of one period (three per step:
just after the step's start, its midpoint, just before its end), so its time dependence (loads,
kinematics) is tabulated once and each stage is a few array operations.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from flapdyn.numerics.complex_step import probe, split
from flapdyn.numerics.cycle_grid import CycleGrid
from flapdyn.systems.periodic import PeriodicSystem

ONE_SIDED = 1e-9           # stage offset from the step ends, as a fraction of the step


def step_bounds(system: PeriodicSystem, steps: int) -> np.ndarray:
    """Step bounds of ``steps`` RK4 steps over one period of ``system``.

    Returns
    -------
    numpy.ndarray
        steps + 1 bounds over [0, T] [system time]; each smooth piece between breakpoints gets a
        share of the steps in proportion to its length (at least one). Read-only: kept per
        (period, breakpoints, steps) for the next analysis.

    Raises
    ------
    ValueError
        If there are fewer steps than smooth pieces.
    """
    return _step_bounds(float(system.period), tuple(float(b) for b in system.breakpoints), int(steps))


@lru_cache(maxsize=32)
def _step_bounds(period: float, breakpoints: tuple, steps: int) -> np.ndarray:
    """step_bounds, kept per (period, breakpoints, steps) (read-only)."""
    edges = CycleGrid.build(period, breakpoints, 1).edges
    lengths = np.diff(edges)
    if steps < len(lengths):
        raise ValueError(f"steps = {steps}: need at least one step per smooth piece ({len(lengths)})")
    counts = np.maximum(1, np.floor(steps * lengths / period).astype(int))
    while counts.sum() < steps:
        counts[np.argmax(lengths / counts)] += 1
    while counts.sum() > steps:
        counts[np.argmax(np.where(counts > 1, counts / lengths, -1))] -= 1
    bounds = np.concatenate([np.linspace(a, b, k + 1)[:-1] for a, b, k in zip(edges[:-1], edges[1:], counts)]
                            + [[period]])
    bounds.flags.writeable = False
    return bounds


def stage_times(bounds: np.ndarray) -> np.ndarray:
    """RK4 stage times (3 N,) for step bounds (N + 1,) [system time], three per step: just after
    its start, its midpoint, just before its end."""
    h = np.diff(bounds)
    eps = ONE_SIDED * h
    return np.stack([bounds[:-1] + eps, bounds[:-1] + 0.5 * h, bounds[1:] - eps], axis=1).ravel()


@dataclass(frozen=True)
class Segments:
    """One period's steps cut into S segments of m steps each (integrated side by side).

    Attributes
    ----------
    bounds : numpy.ndarray
        The step bounds (steps + 1,) [system time].
    h : numpy.ndarray
        Step lengths per segment (S, m).
    first : numpy.ndarray
        Index of each segment's first step (S,).
    m : int
        Steps per segment.
    """

    bounds: np.ndarray      # (steps + 1,)
    h: np.ndarray           # (S, m) step lengths per segment
    first: np.ndarray       # (S,) index of each segment's first step
    m: int

    @classmethod
    def build(cls, system: PeriodicSystem, steps: int, segments: int = 1) -> "Segments":
        """``steps`` steps per period of ``system`` in ``segments`` segments (ValueError unless
        segments divides steps)."""
        if steps % segments:
            raise ValueError(f"steps = {steps} (or half of the requested steps, for the convergence check) must be "
                             f"a multiple of the {segments} shooting segments")
        bounds = step_bounds(system, steps)
        m = steps // segments
        return cls(bounds, np.diff(bounds).reshape(segments, m), np.arange(segments) * m, m)

    def stage_times(self) -> np.ndarray:
        """The RK4 stage times of every step (3 steps,)."""
        return stage_times(self.bounds)

    def segment(self, s: int) -> "Segments":
        """Segment s alone."""
        return Segments(self.bounds, self.h[s:s + 1], self.first[s:s + 1], self.m)


def rk4_segments(f, x, seg: Segments, record: bool = False):
    """Advance states through their segments by classical RK4, all segments at once.

    Parameters
    ----------
    f : callable
        The system's sampler ``f(x, k)`` (PeriodicSystem.sampler over ``seg.stage_times()``):
        the field at states x (S, ..., n), row s at stage time index ``k[s]``.
    x : numpy.ndarray
        States (S, ..., n), row s at the start of segment s (real, or complex for complex-step
        sensitivities); not modified.
    seg : Segments
        The segments and their steps.
    record : bool
        Also return the states after every step.

    Returns
    -------
    numpy.ndarray or tuple
        The states at the segment ends (S, ..., n); with ``record``, (end, path) where path is a
        list of m + 1 arrays (the start first).
    """
    path = [x] if record else None
    shape = (seg.m, -1) + (1,) * (x.ndim - 1)
    hs = np.ascontiguousarray(seg.h.T).reshape(shape)           # (m, S, 1, ...): step j of every segment
    halves, sixths = 0.5 * hs, hs / 6.0
    for j in range(seg.m):
        k = 3 * (seg.first + j)
        hk, h2 = hs[j], halves[j]
        k1 = f(x, k)
        k2 = f(x + h2 * k1, k + 1)
        k3 = f(x + h2 * k2, k + 1)
        k4 = f(x + hk * k3, k + 2)
        acc = k2 + k3              # then in place on the new array: fewer array calls
        acc *= 2.0
        acc += k1
        acc += k4
        acc *= sixths[j]
        x = x + acc
        if record:
            path.append(x)
    return (x, path) if record else x


def tangent_probe(x) -> np.ndarray:
    """States in the tangent layout of PeriodicSystem.variational, the identity as tangents.

    Parameters
    ----------
    x : array_like
        Real states (..., n) [state units].

    Returns
    -------
    numpy.ndarray
        (..., n + 1, n + 1): row 0 is [x, 1], row j is [e_j, 0] (j = 1..n).
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[-1]
    out = np.zeros(x.shape[:-1] + (n + 1, n + 1))
    out[..., 0, :n] = x
    out[..., 0, n] = 1.0
    out[..., 1:, :n] = np.eye(n)
    return out


def tangent_split(X) -> tuple[np.ndarray, np.ndarray]:
    """The state and its Jacobian from an array in the tangent layout.

    Parameters
    ----------
    X : numpy.ndarray
        (..., n + 1, n + 1), e.g. a `tangent_probe` carried through RK4 by a variational sampler.

    Returns
    -------
    value : numpy.ndarray
        (..., n) [state units], row 0 without its homogeneous entry (a view).
    jacobian : numpy.ndarray
        (..., n, n) with J[i, j] = d x_i / d x0_j (a view).
    """
    return X[..., 0, :-1], np.swapaxes(X[..., 1:, :-1], -1, -2)


def step_jacobians(f, states, bounds, variational=None) -> tuple[np.ndarray, np.ndarray]:
    """One RK4 step from each of the states at the step bounds, all steps at once, with its
    Jacobian (the exact derivative of the discrete step): by the variational equations where
    ``variational`` (PeriodicSystem.variational over the same stage times) is given, else by
    complex step of ``f``.

    Parameters
    ----------
    f : callable
        The sampler over ``stage_times(bounds)``.
    states : numpy.ndarray
        Real states (N, ..., n): row k at the start of step k (t = bounds[k]).
    bounds : numpy.ndarray
        The N + 1 step bounds [system time].
    variational : callable, optional
        The system's real variational sampler; states must then be (N, B, n).

    Returns
    -------
    ends : numpy.ndarray
        The states after each step (N, ..., n).
    jacobians : numpy.ndarray
        d end_k / d start_k (N, ..., n, n).
    """
    N = len(bounds) - 1
    seg = Segments(bounds, np.diff(bounds).reshape(N, 1), np.arange(N), 1)
    with np.errstate(over="ignore", invalid="ignore"):
        if variational is not None:
            return tangent_split(rk4_segments(variational, tangent_probe(states), seg))
        return split(rk4_segments(f, probe(states), seg))


def chain_product(Ms: np.ndarray) -> np.ndarray:
    """Ms[N-1] @ ... @ Ms[0] for Ms (N, ..., n, n) by pairwise products (log2 N array calls, no
    loop over the N factors; the same product up to round-off)."""
    while len(Ms) > 1:
        pairs = Ms[1::2] @ Ms[0:len(Ms) - 1:2]
        Ms = np.concatenate([pairs, Ms[-1:]]) if len(Ms) % 2 else pairs
    return Ms[0]

