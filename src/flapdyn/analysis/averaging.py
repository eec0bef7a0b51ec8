"""Direct and higher-order averaging of a PeriodicSystem x' = F(x, t) (chronological calculus;
Sarychev 2001, Vela 2003; seed 001 eq. 5 and Materials and Methods):

    Lambda_1(x) = (1/T) int_0^T F(x, t) dt
    Lambda_2(x) = (1/2T) int_0^T [V1(x, t), F(x, t)] dt,          V1 = int_0^t F(x, s) ds
    Lambda_3(x) = -(T/2) [Lambda_1, Lambda_2](x) + (1/3T) int_0^T [V1, [V1, F]] dt

with the Lie bracket [A, B] = (dB/dx) A - (dA/dx) B. Seed 001 eq. 5 prints the inner integral
over the whole period, which would make Lambda_2 vanish identically; its Materials and Methods
(and the Magnus expansion it reduces to for linear systems, Lambda_2 = Omega_2 / T) use int_0^t.
The running integrals start at t = 0, the system's own time origin, so Lambda_2 and Lambda_3 (not
the Floquet multipliers) depend on that origin.

First derivatives of F are exact (complex step, h = 1e-30); second derivatives, needed for the
Jacobian of Lambda_2 and for Lambda_3, are central differences of the exact Jacobian. A field given
as F = c(t) + L(t) x + N(x) (systems.periodic.SplitField: the hover system with its loads
linearized) has Lambda_1, Lambda_2 and their Jacobians in closed form from period integrals of c
and L taken once, with the exact second derivatives of N (_split_terms); Lambda_3 takes the
general path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flapdyn.numerics.complex_step import probe, split
from flapdyn.numerics.cycle_grid import CycleGrid
from flapdyn.systems.periodic import PeriodicSystem

HESSIAN_STEP = 1e-5     # central-difference step on the complex-step Jacobian, times max(1, |x_k|):
                        # suited to states of order 1 in SI (m/s, rad/s, rad); rescale others


def field_and_jacobian(system: PeriodicSystem, x, grid: CycleGrid) -> tuple[np.ndarray, np.ndarray]:
    """The field and its exact Jacobian (complex step) on the grid nodes.

    Parameters
    ----------
    system : PeriodicSystem
    x : array_like
        State (..., n) (for a batched system (B, ..., n)).
    grid : CycleGrid

    Returns
    -------
    F : numpy.ndarray
        (N, ..., n) at the N nodes.
    J : numpy.ndarray
        dF/dx (N, ..., n, n).
    """
    out = np.moveaxis(system.rhs(probe(np.asarray(x, dtype=float)), grid.t), -2, 0)   # (N, [B,] n + 1, n)
    return split(out)


def second_derivatives(system: PeriodicSystem, x, grid: CycleGrid) -> np.ndarray:
    """Second derivatives of the field on the grid nodes by central differences of the exact
    Jacobian.

    Parameters
    ----------
    system : PeriodicSystem
        The system.
    x : array_like
        The state (n,), or (B, n) for a batched system.
    grid : CycleGrid
        Nodes over one period.

    Returns
    -------
    numpy.ndarray
        H[t, i, j, k] = d^2 F_i / dx_j dx_k, shape (N, [B,] n, n, n) [units of F per state unit^2].
    """
    return _field_derivatives(system, x, grid)[2]


def _field_derivatives(system: PeriodicSystem, x, grid: CycleGrid):
    """F (N, [B,] n), dF/dx (N, [B,] n, n) and the central-difference second derivatives (N, [B,]
    n, n, n) at x from ONE call of the field: x and its 2 n perturbations x +- step_k e_k (steps
    HESSIAN_STEP max(1, |x_k|)) stacked on a new axis, each with its complex-step probes. The
    same numbers as perturbing one state at a time."""
    x = np.asarray(x, dtype=float)
    n = x.shape[-1]
    steps = HESSIAN_STEP * np.maximum(1.0, np.abs(x))                       # (..., n)
    e = np.zeros(x.shape + (n,))                                             # e[..., k, :] = step_k e_k
    e[..., np.arange(n), np.arange(n)] = steps
    points = np.concatenate([x[..., None, :], np.stack([x[..., None, :] + e, x[..., None, :] - e],
                                                        axis=-2).reshape(x.shape[:-1] + (2 * n, n))], axis=-2)
    F, J = field_and_jacobian(system, points, grid)                          # (N, [B,] 2n + 1, n[, n])
    diff = J[..., 1::2, :, :] - J[..., 2::2, :, :]                           # (N, [B,] n (k), n, n)
    H = np.moveaxis(diff / (2 * steps[..., :, None, None]), -3, -1)
    return F[..., 0, :], J[..., 0, :, :], H


def central_differences(fn, x, batch_axis: int = 1) -> np.ndarray:
    """Central-difference derivatives of fn at x.

    Parameters
    ----------
    fn : callable
        fn(x) -> array; for a batch x (B, n) its output carries the batch on ``batch_axis``.
    x : array_like
        The state (n,) or a batch (B, n), whose members are perturbed together; steps
        HESSIAN_STEP max(1, |x_k|).
    batch_axis : int
        Where fn's output has the batch axis (1: after the grid nodes, (N, B, ...); 0: first).

    Returns
    -------
    numpy.ndarray
        d fn / dx_k stacked on a new last axis.
    """
    x = np.asarray(x, dtype=float)
    cols = []
    for k in range(x.shape[-1]):
        step = HESSIAN_STEP * np.maximum(1.0, np.abs(x[..., k]))
        e = np.zeros(x.shape)
        e[..., k] = step
        diff = fn(x + e) - fn(x - e)
        if x.ndim > 1:
            shape = [1] * diff.ndim
            shape[batch_axis] = -1
            step = step.reshape(shape)
        cols.append(diff / (2 * step))
    return np.stack(cols, axis=-1)


@dataclass(frozen=True)
class AveragingTerms:
    """Lambda_k(x) and their Jacobians at one state x (batch axis first for a batched system).

    Attributes
    ----------
    x : numpy.ndarray
        The state.
    lambda1, lambda2, lambda3 : numpy.ndarray
        The averaged fields (n,) [state units per system time]; lambda3 None unless asked.
    jacobian1, jacobian2 : numpy.ndarray
        d Lambda_1 / dx and d Lambda_2 / dx (n, n) [1 / system time].
    """

    x: np.ndarray
    lambda1: np.ndarray
    lambda2: np.ndarray
    jacobian1: np.ndarray
    jacobian2: np.ndarray
    lambda3: np.ndarray | None = None

    def field(self, order: int = 2) -> np.ndarray:
        """Lambda_1 + ... + Lambda_order (order 1 to 3)."""
        out = self.lambda1 + (self.lambda2 if order >= 2 else 0.0)
        if order >= 3:
            out = out + self.lambda3
        return out

    def jacobian(self, order: int = 2) -> np.ndarray:
        """d(Lambda_1 + ... + Lambda_order)/dx for order 1 or 2."""
        return self.jacobian1 + (self.jacobian2 if order >= 2 else 0.0)


def averaging_terms(system: PeriodicSystem, x, grid: CycleGrid | None = None, *, third: bool = False,
                    jacobians: bool = True) -> AveragingTerms:
    """The averaging terms Lambda_1, Lambda_2 (and Lambda_3) at one state (module docstring).

    Parameters
    ----------
    system : PeriodicSystem
    x : array_like
        The state (n,), or (B, n) for a batched system.
    grid : CycleGrid, optional
        Quadrature over the period (default ``system.cycle_grid()``).
    third : bool
        Also Lambda_3.
    jacobians : bool
        Also d Lambda_2 / dx (it costs the second derivatives of the field; a SplitField gives it
        always, at no cost).

    Returns
    -------
    AveragingTerms
        Rates in 1 / system time; batch axis first for a batched system.

    References
    ----------
    Taha, Kiani, Hedrick & Greeter 2020, Sci. Robot. 5:eabb1502 (seed 001), eq. 5 and Materials
    and Methods; Kiani 2018 M.S. thesis, UC Irvine (seed 004).
    """
    grid = grid or system.cycle_grid()
    x = np.asarray(x, dtype=float)
    if system.split is not None and not third:
        return _split_terms(system, x, grid)
    if jacobians or third:             # F, J and the second derivatives from one call of the field
        F, J, H = _field_derivatives(system, x, grid)
    else:
        F, J = field_and_jacobian(system, x, grid)
    V1, W1 = grid.cumulative(F), grid.cumulative(J)        # int_0^t F and its Jacobian
    B = (J @ V1[..., None] - W1 @ F[..., None])[..., 0]    # [V1, F]
    lam1, jac1 = grid.mean(F), grid.mean(J)
    lam2 = 0.5 * grid.mean(B)
    if not (jacobians or third):
        return AveragingTerms(x, lam1, lam2, jac1, np.full_like(jac1, np.nan))
    commutator = grid.mean(J @ W1 - W1 @ J)
    lam3 = None
    if not third:
        # jac2 = 0.5 mean(d[V1, F]/dx) = 0.5 mean(H V1 + J W1 - (int_0^t H) F - W1 J); the term with
        # int_0^t H summed by parts: sum_t w_t (C H)_t F_t = sum_s H_s (C^T (w F))_s (C: cumulative)
        wF = grid.weights.reshape((-1,) + (1,) * (F.ndim - 1)) * F
        back = (grid.cumulative_matrix.T @ wF.reshape(len(grid.t), -1)).reshape(F.shape)
        D = grid.weights.reshape((-1,) + (1,) * (F.ndim - 1)) * V1 - back
        jac2 = 0.5 * (np.sum(H * D[..., None, :, None], axis=(0, -2)) + commutator)
        return AveragingTerms(x, lam1, lam2, jac1, jac2, lam3)
    K = (np.sum(H * V1[..., None, :, None], axis=-2) + J @ W1
         - np.sum(grid.cumulative(H) * F[..., None, :, None], axis=-2) - W1 @ J)     # d[V1, F]/dx
    jac2 = 0.5 * grid.mean(K)
    double = (K @ V1[..., None] - W1 @ B[..., None])[..., 0]                         # [V1, [V1, F]]
    bracket12 = (jac2 @ lam1[..., None] - jac1 @ lam2[..., None])[..., 0]           # [Lambda_1, Lambda_2]
    lam3 = -0.5 * grid.period * bracket12 + grid.mean(double) / 3.0
    return AveragingTerms(x, lam1, lam2, jac1, jac2, lam3)


def _split_terms(system: PeriodicSystem, x: np.ndarray, grid: CycleGrid) -> AveragingTerms:
    """Lambda_1, Lambda_2 and their Jacobians in closed form for a field F = c(t) + L(t) x + N(x)
    (PeriodicSystem.split). With C, Lc the running integrals of c and L, V1 = C + Lc x + t N, and
    the terms in t N cancel in the bracket:

        Lambda_1 = <c> + <L> x + N,        Lambda_2 = (a0 + A1 x + P N + dN (p - P x)) / 2,

    a0 = <L C - Lc c>, A1 = <L Lc - Lc L>, P = <t L - Lc>, p = <C - t c> (<.>: the grid's cycle
    mean), taken once per grid; the Jacobians follow with the exact second derivatives of N. The
    same quadrature as the general path, so the same numbers up to round-off and the general
    path's central-difference error in d Lambda_2 / dx."""
    split = system.split
    c_bar, L_bar, a0, A1, P, p = _split_integrals(split, grid)
    single = system.batch is None
    xb = x.reshape(1, -1) if single else x
    N, D, H = split.nonlinear(xb)                                   # (B, n), (B, n, n), (B, n, n, n)
    w = p - (P @ xb[..., None])[..., 0]
    lam1 = c_bar + (L_bar @ xb[..., None])[..., 0] + N
    lam2 = 0.5 * (a0 + ((A1 @ xb[..., None]) + P @ N[..., None] + D @ w[..., None])[..., 0])
    jac1 = L_bar + D
    jac2 = 0.5 * (A1 + P @ D - D @ P + np.einsum("bikj,bk->bij", H, w))
    if single:
        lam1, lam2, jac1, jac2 = lam1[0], lam2[0], jac1[0], jac2[0]
    return AveragingTerms(x, lam1, lam2, jac1, jac2)


def _split_integrals(split, grid: CycleGrid) -> tuple[np.ndarray, ...]:
    """(<c>, <L>, a0, A1, P, p) of _split_terms on ``grid`` (B axis first), kept on the split."""
    key = (grid.period, grid.nodes_per_segment, grid.t.tobytes())
    if key not in split.cache:
        c, L = split.forcing(grid.t)                                # (B, N, n), (B, N, n, n)
        c, L = np.moveaxis(c, 1, 0), np.moveaxis(L, 1, 0)           # nodes first
        C, Lc = grid.cumulative(c), grid.cumulative(L)
        t = grid.t.reshape(-1, 1, 1)
        a0 = grid.mean((L @ C[..., None] - Lc @ c[..., None])[..., 0])
        A1 = grid.mean(L @ Lc - Lc @ L)
        P = grid.mean(t[..., None] * L - Lc)
        p = grid.mean(C - t * c)
        split.cache.clear()
        split.cache[key] = (grid.mean(c), grid.mean(L), a0, A1, P, p)
    return split.cache[key]


def direct_average(system: PeriodicSystem, x, grid: CycleGrid | None = None) -> np.ndarray:
    """Lambda_1(x) = (1/T) int_0^T F(x, t) dt.

    Parameters
    ----------
    system : PeriodicSystem
    x : array_like
        States (..., n).
    grid : CycleGrid, optional

    Returns
    -------
    numpy.ndarray
        (..., n) [state units per system time].
    """
    grid = grid or system.cycle_grid()
    return np.einsum("...tn,t->...n", system.rhs(np.asarray(x), grid.t), grid.weights)


def direct_average_jacobian(system: PeriodicSystem, x, grid: CycleGrid | None = None) -> np.ndarray:
    """d Lambda_1 / dx at the state x (n,): (n, n) [1 / system time], exact to machine precision
    (complex step); ``grid`` defaults to ``system.cycle_grid()``."""
    grid = grid or system.cycle_grid()
    return field_and_jacobian(system, x, grid)[1].transpose(1, 2, 0) @ grid.weights


def averaged_jacobian(system: PeriodicSystem, x, order: int, grid: CycleGrid | None = None) -> np.ndarray:
    """Jacobian (n, n) [1 / system time] of Lambda_1 + ... + Lambda_order at the state x, order 1
    to 3 (order 3 by central differences of the field); ``grid`` defaults to the system's."""
    grid = grid or system.cycle_grid()
    if order <= 2:
        return averaging_terms(system, x, grid).jacobian(order)
    return central_differences(lambda p: averaging_terms(system, p, grid, third=True).field(3), x, batch_axis=0)


@dataclass(frozen=True)
class AveragedEquilibrium:
    """A zero of the averaged field and its Jacobian there, in physical time (the rates of a
    phase-time system divided by its time_scale).

    Attributes
    ----------
    x : numpy.ndarray
        The equilibrium (or Newton's last iterate) [state units].
    jacobian : numpy.ndarray
        (n, n) [1/s] there.
    residual : float
        Largest |averaged field| there [state units per s].
    iterations : int
        Newton iterations.
    converged : bool
        Whether the residual fell below the tolerance.
    note : str
        Why not, if it did not.
    """

    x: np.ndarray
    jacobian: np.ndarray
    residual: float
    iterations: int
    converged: bool
    note: str = ""


def averaged_equilibrium(system: PeriodicSystem, order: int = 2, x0=None, grid: CycleGrid | None = None,
                         tol: float = 1e-11, max_iter: int = 20, *, start: AveragingTerms | None = None):
    """The equilibrium of the order-k averaged system and its Jacobian there.

    Damped Newton (halving line search) on Lambda_1 + ... + Lambda_order from x0. The
    equilibrium moves away from the zero of Lambda_1 when the forcing oscillates (DESIGN.md
    pitfall); a truncated series may have no zero near the start, which is reported (a stall
    after three poor steps), not forced.

    Parameters
    ----------
    system : PeriodicSystem
        The system (batched: every member's Newton at once, each with its own line search).
    order : int
        1, 2 or 3.
    x0 : array_like, optional
        Start (n,) or (B, n) [state units]; default 0.
    grid : CycleGrid, optional
        Quadrature (default ``system.cycle_grid()``).
    tol : float
        Stop when |residual| < tol max(1, |J1|) [1/s].
    max_iter : int
        Largest number of Newton iterations.
    start : AveragingTerms, optional
        The terms at x0 when the caller has them already (order <= 2), saving one evaluation.

    Returns
    -------
    AveragedEquilibrium or tuple of AveragedEquilibrium
        One per member for a batched system.

    References
    ----------
    Taha, Kiani, Hedrick & Greeter 2020, Sci. Robot. 5:eabb1502 (seed 001).
    """
    grid = grid or system.cycle_grid()
    B = system.batch or 1
    n = system.dimension
    seconds = np.broadcast_to(np.asarray(system.time_scale, dtype=float), (B,))[:, None]
    x = np.zeros((B, n)) if x0 is None else np.broadcast_to(np.asarray(x0, dtype=float), (B, n)).copy()

    def evaluate(point, jacobians=True, terms=None):
        """Residual (B, n) [physical units]; with ``jacobians`` also J (B, n, n) and |J1| (B,)."""
        arg = point if system.batch is not None else point[0]
        if terms is None:
            terms = averaging_terms(system, arg, grid, third=order >= 3, jacobians=jacobians)
        r = np.reshape(terms.field(order), (B, n)) / seconds
        if not jacobians:
            return r, None, None
        J = terms.jacobian(order) if order <= 2 else averaged_jacobian(system, arg, order, grid)
        return r, np.reshape(J, (B, n, n)) / seconds[..., None], np.reshape(np.abs(terms.jacobian1), (B, -1)).max(axis=1)

    reuse = start is not None and order <= 2 and np.array_equal(np.reshape(start.x, (B, n)), x)
    r, J, j1 = evaluate(x, terms=start if reuse else None)
    scale = np.maximum(1.0, j1 / seconds[:, 0])
    size = np.abs(r).max(axis=1)
    active = np.ones(B, dtype=bool)
    converged = np.zeros(B, dtype=bool)
    iterations = np.zeros(B, dtype=int)
    stalled = np.zeros(B, dtype=int)
    for it in range(1, max_iter + 1):
        done = active & (size < tol * scale)
        converged |= done
        iterations[done] = it - 1
        active &= ~done
        iterations[active] = it
        if not active.any():
            break
        step = np.zeros((B, n))
        rows = np.flatnonzero(active)
        try:                             # every member at once (the same LAPACK solve per member)
            step[rows] = np.linalg.solve(J[rows], -r[rows][..., None])[..., 0]
        except np.linalg.LinAlgError:    # a singular member: one at a time, dropping it
            for b in rows:
                try:
                    step[b] = np.linalg.solve(J[b], -r[b])
                except np.linalg.LinAlgError:
                    active[b] = False
        lam = np.ones(B)
        accepted = np.zeros(B, dtype=bool)
        pending = active.copy()
        trial_size = np.full(B, np.inf)
        while pending.any() and np.any(lam[pending] > 1.0 / 64):
            trial = x + np.where(pending, lam, 0.0)[:, None] * step
            r_t = evaluate(trial, jacobians=False)[0]
            better = pending & (np.abs(r_t).max(axis=1) < size)
            trial_size = np.where(better, np.abs(r_t).max(axis=1), trial_size)
            accepted |= better
            pending &= ~better
            lam = np.where(pending, 0.5 * lam, lam)
            pending &= lam > 1.0 / 64
        active &= accepted
        if not active.any():
            break
        progress = np.where(active, trial_size / np.where(size > 0, size, 1.0), 0.0)
        stalled = np.where(active, np.where(progress > 0.5, stalled + 1, 0), stalled)
        x = np.where(active[:, None], x + lam[:, None] * step, x)
        r_new, J_new, _ = evaluate(x)
        r = np.where(active[:, None], r_new, r)
        J = np.where(active[:, None, None], J_new, J)
        size = np.abs(r).max(axis=1)
        active &= stalled < 3
    converged |= size < tol * scale
    out = []
    for b in range(B):
        note = "" if converged[b] else (
            f"Newton stalls at |Lambda_1..{order}| = {size[b]:.3g} (the Jacobian's smallest |eigenvalue| there is "
            f"{np.min(np.abs(np.linalg.eigvals(J[b]))):.3g}): the order-{order} averaged field has no equilibrium near "
            "the start")
        out.append(AveragedEquilibrium(x[b], J[b], float(size[b]), int(iterations[b]), bool(converged[b]), note))
    return tuple(out) if system.batch is not None else out[0]
