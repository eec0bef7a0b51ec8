"""Quadrature over one period of a PeriodicSystem: Gauss-Legendre nodes on every smooth segment
(between the system's breakpoints), cycle means, running integrals int_0^t f at the nodes by
spectral integration of the Legendre interpolant on each segment, and interpolation from the
nodes to any times (the same interpolant)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from numpy.polynomial import legendre

from flapdyn.numerics.quadrature import gauss_legendre


@lru_cache(maxsize=32)
def _integration_matrix(p: int) -> np.ndarray:
    """Q[i, j] = int_{-1}^{x_i} l_j(s) ds for the Lagrange basis l_j on the p Gauss nodes x."""
    x, _ = gauss_legendre(p)
    coeffs = np.linalg.inv(legendre.legvander(x, p - 1))        # column j: Legendre coefficients of l_j
    antider = legendre.legint(coeffs, lbnd=-1.0)                # (p + 1, p)
    Q = legendre.legval(x, antider).T                           # legval gives [j, i]
    Q.flags.writeable = False
    return Q


@lru_cache(maxsize=32)
def _inverse_vandermonde(p: int) -> np.ndarray:
    x, _ = gauss_legendre(p)
    inv = np.linalg.inv(legendre.legvander(x, p - 1))
    inv.flags.writeable = False
    return inv


@lru_cache(maxsize=16)
def _interpolation(edges: bytes, p: int, times: bytes) -> tuple:
    """CycleGrid.interpolation for the grid of these segment edges and p nodes per segment at
    these times (float64 bytes), with each piece's (segment, rows, L[rows]); kept for the next grid
    with the same phases (the analyses of one flyer, every member of a study)."""
    edges, times = np.frombuffer(edges), np.frombuffer(times)
    idx = np.clip(np.searchsorted(edges, times, side="left") - 1, 0, len(edges) - 2)
    a, b = edges[idx], edges[idx + 1]
    s = 2.0 * (times - a) / (b - a) - 1.0
    L = legendre.legvander(s, p - 1) @ _inverse_vandermonde(p)
    L.flags.writeable = idx.flags.writeable = False
    pieces = tuple((int(k), np.flatnonzero(idx == k), np.ascontiguousarray(L[idx == k])) for k in np.unique(idx))
    return L, idx, pieces


@dataclass(frozen=True)
class CycleGrid:
    """Gauss-Legendre quadrature over one period, split into smooth segments.

    Attributes
    ----------
    t : numpy.ndarray
        Nodes (N,) [time units of the period].
    weights : numpy.ndarray
        Averaging weights (N,) summing to 1.
    period : float
        T.
    edges : numpy.ndarray
        Segment edges (S + 1,), from 0 to T.
    nodes_per_segment : int
        p, nodes per segment.
    """

    t: np.ndarray
    weights: np.ndarray
    period: float
    edges: np.ndarray
    nodes_per_segment: int

    @classmethod
    def build(cls, period: float, breakpoints=(), nodes_per_segment: int = 24, min_segments: int = 1) -> "CycleGrid":
        """The grid of a period split at the breakpoints.

        Parameters
        ----------
        period : float
            T.
        breakpoints : sequence of float
            Times in [0, T) where the integrand is not smooth.
        nodes_per_segment : int
            Gauss nodes per segment.
        min_segments : int
            Segments are halved (widest first) until there are at least this many.

        Returns
        -------
        CycleGrid
            Starting at t = 0, the time origin of the system: running integrals (and so
            Lambda_2) depend on it. Grids are kept per (period, breakpoints, nodes, segments)
            and shared (their arrays are read-only).
        """
        key = tuple(float(b) for b in np.ravel(np.asarray(breakpoints, dtype=float)))
        return _built_grid(float(period), key, int(nodes_per_segment), int(min_segments))

    @classmethod
    def _build(cls, period: float, breakpoints, nodes_per_segment: int, min_segments: int) -> "CycleGrid":
        pts = np.mod(np.asarray(breakpoints, dtype=float), period)
        edges = np.unique(np.concatenate([[0.0], pts, [period]]))
        edges = edges[np.concatenate([[True], np.diff(edges) > 1e-12 * period])]
        edges[-1] = period
        while len(edges) - 1 < min_segments:
            widest = int(np.argmax(np.diff(edges)))
            edges = np.insert(edges, widest + 1, 0.5 * (edges[widest] + edges[widest + 1]))
        s, w = gauss_legendre(nodes_per_segment)
        a, b = edges[:-1, None], edges[1:, None]
        t = (a + (b - a) * 0.5 * (s + 1.0)).ravel()
        wt = ((b - a) * 0.5 * w).ravel() / period
        for v in (t, wt, edges):
            v.flags.writeable = False
        return cls(t, wt, period, edges, nodes_per_segment)

    def mean(self, values: np.ndarray) -> np.ndarray:
        """Cycle mean over the first axis (nodes): values (N, ...) -> (...)."""
        values = np.asarray(values)
        return (self.weights @ values.reshape(len(self.weights), -1)).reshape(values.shape[1:])

    def interpolation(self, times) -> tuple[np.ndarray, np.ndarray]:
        """(L, idx): the degree p - 1 Legendre interpolant of each segment evaluated at ``times``
        (in [0, T]), so that f(times) ~ einsum("kj,kj...->k...", L, values.reshape(S, p, ...)[idx]).
        Spectrally accurate where f is analytic between the breakpoints (a time on a segment edge
        takes the segment on its left, except t = 0). L has shape times.shape + (p,), idx
        times.shape; both are read-only (kept for the next grid with the same phases)."""
        times = np.asarray(times, dtype=float)
        L, idx, _ = self._pieces(times)
        return L.reshape(times.shape + (self.nodes_per_segment,)), idx.reshape(times.shape)

    def _pieces(self, times):
        """_interpolation for these times (flattened): (L, idx, each piece's (segment, rows, L[rows]))."""
        times = np.ascontiguousarray(times, dtype=float).ravel()
        return _interpolation(self.edges.tobytes(), self.nodes_per_segment, times.tobytes())

    def interpolate(self, values: np.ndarray, times) -> np.ndarray:
        """Values sampled at the nodes (first axis, (N, ...)) interpolated to ``times``: an array
        (len(times), ...) (see interpolation)."""
        _, idx, pieces = self._pieces(times)
        p = self.nodes_per_segment
        seg = values.reshape((-1, p, int(np.prod(values.shape[1:], dtype=int))))
        out = np.empty((len(idx), seg.shape[-1]), dtype=values.dtype)
        for s, rows, L in pieces:          # one matrix product per smooth piece
            out[rows] = L @ seg[s]
        return out.reshape((len(idx),) + values.shape[1:])

    def cumulative(self, values: np.ndarray) -> np.ndarray:
        """Running integrals int_0^{t_i} f dt at every node.

        Parameters
        ----------
        values : numpy.ndarray
            f sampled at the nodes along the first axis (N, ...).

        Returns
        -------
        numpy.ndarray
            The integrals, same shape [units of f times time], exact for f polynomial of degree
            < p on each segment (spectral integration of the segment's Legendre interpolant).
        """
        values = np.asarray(values)
        flat = values.reshape(len(self.t), -1)
        return (self.cumulative_matrix @ flat).reshape(values.shape)

    @cached_property
    def cumulative_matrix(self) -> np.ndarray:
        """C (N, N) with cumulative(f) = C @ f: the segments' spectral integration matrices on the
        diagonal blocks, each earlier segment's quadrature weights (times T) below them."""
        p, S = self.nodes_per_segment, len(self.edges) - 1
        half = 0.5 * np.diff(self.edges)
        totals = (self.weights * self.period).reshape(S, p)
        C = np.zeros((S, p, S, p))
        for s in range(S):
            C[s, :, s, :] = _integration_matrix(p) * half[s]
            C[s, :, :s, :] = totals[:s]
        C = C.reshape(S * p, S * p)
        C.flags.writeable = False
        return C


@lru_cache(maxsize=64)
def _built_grid(period: float, breakpoints: tuple, nodes_per_segment: int, min_segments: int) -> CycleGrid:
    """CycleGrid.build, kept: every analysis of a flyer (and of the members of a study, which share
    their phases) asks for the same few grids."""
    return CycleGrid._build(period, breakpoints, nodes_per_segment, min_segments)

