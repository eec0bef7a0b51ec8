"""Floquet analysis of a PeriodicSystem: (a) the linear periodic system about a fixed point,
x' = A(t) x with A = dF/dx(x0, t); (b) the periodic orbit of the nonlinear system by Newton
multiple shooting, its monodromy matrix, multipliers mu = eig(M) and exponents log(mu) / T.

Integration: the breakpoint-aligned fixed-step RK4 of analysis.fixed_step. The period is cut into shooting segments of
equal step counts that are integrated side by side as one batch, so a period costs N / S
vectorized steps; the monodromy is the product of the segment matrices. With EVERY_STEP
(PeriodicSystem.segments) each RK4 step is a segment: a Newton iteration is one batched step.
Newton's cyclic linear system is solved densely when small and, on every step, condensed by a
prefix scan of the segments' affine maps (_solve_cyclic), whose cost grows as S log S, not (S n)^3. For the orbit, the
segment sensitivities come from the system's real variational sampler (state and tangents
integrated together, PeriodicSystem.variational) where it has one, else from the complex step of
the flow (x + i h e_j) in the same batch; both give the exact Jacobian of the discrete RK4 flow.
Every result is recomputed at N / 2 steps and flagged as not converged when the two differ.

A batched system (PeriodicSystem.batch = B) is analysed as one: every array carries the batch
axis (after the segment axis in the integrator), Newton runs on all members at once (a member
that has converged stops moving), and the result's fields have a leading batch axis (per-member
convergence flags and notes). A single system runs the same code with a batch of one.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np

from flapdyn.analysis.fixed_step import (Segments, chain_product, rk4_segments, stage_times, step_bounds,
                                        step_jacobians, tangent_probe, tangent_split)
from flapdyn.numerics.complex_step import probe, split
from flapdyn.systems.periodic import EVERY_STEP, PeriodicSystem

STEPS_PER_PERIOD = 200
SEGMENTS = 10              # shooting segments unless the system asks for others (PeriodicSystem.segments)
MAX_STEPS = 3200           # automatic refinement stops here
CONVERGENCE_TOL = 1e-6     # relative change of the multipliers between N / 2 and N steps


def _jacobian_table(system: PeriodicSystem, x0, times) -> np.ndarray:
    """A(t) = dF/dx(x0, t) (nt, B, n, n) at ``times``, x0 (B, n): from the system's variational
    sampler where it has one, else by complex step of the sampler."""
    g = system.variational(times)
    if g is not None:
        probes = tangent_probe(x0)                                                             # (B, n + 1, n + 1)
        X = np.ascontiguousarray(np.broadcast_to(probes, (len(times),) + probes.shape))
        return tangent_split(g(X, np.arange(len(times))))[1]
    f = system.sampler(times)
    batch = probe(x0)                                                                           # (B, n + 1, n)
    out = f(np.ascontiguousarray(np.broadcast_to(batch, (len(times),) + batch.shape)), np.arange(len(times)))
    return split(out)[1]                                             # A[t, b, i, j] = dF_i / dx_j


@dataclass(frozen=True)
class FloquetResult:
    """Floquet analysis of a periodic system: monodromy, multipliers and exponents.

    For a batched system every field has a leading batch axis (also converged, change, note and
    steps; newton_iterations is the largest over the batch).

    Attributes
    ----------
    monodromy : numpy.ndarray
        M (n, n): the linearized flow over one period.
    multipliers : numpy.ndarray
        mu = eig(M) (n,), by decreasing modulus.
    exponents : numpy.ndarray
        log(mu) / T (n,) [1 / system time; 1/s for a physical-time system], principal branch.
    period : float
        T [system time].
    steps : int
        RK4 steps per period of the result.
    converged : bool
        The multipliers changed by less than CONVERGENCE_TOL between N / 2 and N steps (and, for
        an orbit, Newton converged).
    change : float
        That relative change.
    state0 : numpy.ndarray, optional
        Orbit (or fixed point) state at t = 0.
    mean, peak_to_peak : numpy.ndarray, optional
        Cycle mean and peak-to-peak of each state on the orbit.
    newton_iterations : int
        Newton shooting iterations (0 for the linear analysis).
    note : str
        Why a result is not to be trusted (empty otherwise).
    """

    monodromy: np.ndarray
    multipliers: np.ndarray
    exponents: np.ndarray        # log(mu) / T [1/s], principal branch
    period: float
    steps: int
    converged: bool
    change: float                # relative change of the multipliers between N / 2 and N steps
    state0: np.ndarray | None = None      # orbit (or fixed point) state at t = 0
    mean: np.ndarray | None = None        # orbit cycle mean per state
    peak_to_peak: np.ndarray | None = None
    newton_iterations: int = 0
    note: str = ""

    @property
    def stable(self):
        """Every |multiplier| below 1 (bool, or a (B,) array for a batch)."""
        out = np.all(np.abs(self.multipliers) < 1.0, axis=-1)
        return bool(out) if out.ndim == 0 else out

    def with_members(self, idx, other: "FloquetResult", note: str = "") -> "FloquetResult":
        """This batched result with members ``idx`` (int array) replaced by the members of
        ``other`` (a batch of len(idx)), their notes extended by ``note``; returns a new result."""
        idx = np.asarray(idx, dtype=int)
        fields = {}
        for name in ("monodromy", "multipliers", "exponents", "steps", "converged", "change", "state0", "mean",
                     "peak_to_peak", "note"):
            mine, theirs = getattr(self, name), getattr(other, name)
            if mine is None:
                continue
            merged = np.array(np.broadcast_to(mine, (len(self.converged),) + np.shape(mine)[1:]), dtype=np.result_type(mine, theirs) if name != "note" else object)
            merged[idx] = theirs
            fields[name] = merged
        if note:
            fields["note"][idx] = [(str(n) + "; " if n else "") + note for n in np.asarray(other.note)]
        return replace(self, newton_iterations=max(self.newton_iterations, other.newton_iterations), **fields)

    def member(self, b: int, time_scale: float = 1.0) -> "FloquetResult":
        """Member b of a batched result as a single FloquetResult in seconds: exponents divided
        and the period multiplied by ``time_scale`` [s per unit of the system's time]."""
        def pick(name):
            value = getattr(self, name)
            return None if value is None else np.asarray(value)[b]
        return FloquetResult(pick("monodromy"), pick("multipliers"), scale_rates(pick("exponents"), time_scale),
                             self.period * time_scale, int(np.atleast_1d(self.steps)[b]), bool(pick("converged")),
                             float(pick("change")), pick("state0"), pick("mean"), pick("peak_to_peak"),
                             self.newton_iterations, str(pick("note")))


OVERFLOW_NOTE = "overflow: the RK4 integration over the period overflowed at {steps} steps per period (a mode " \
                "too fast for the step: check the inputs, e.g. a tiny pitch inertia)"


def _eigvals(M: np.ndarray) -> np.ndarray:
    """Eigenvalues of every matrix of M (..., n, n); NaN for a matrix that overflowed (an inf or
    NaN entry: an integration whose step was too long for a fast mode)."""
    finite = np.all(np.isfinite(M), axis=(-2, -1))
    if finite.all():
        return np.linalg.eigvals(M)
    out = np.full(M.shape[:-1], np.nan, dtype=complex)
    if finite.any():
        out[finite] = np.linalg.eigvals(M[finite])
    return out


def _overflow_notes(M: np.ndarray, steps, note: np.ndarray) -> np.ndarray:
    """``note`` with the overflow note for the members whose monodromy M (B, n, n) is not finite."""
    bad = ~np.all(np.isfinite(M), axis=(-2, -1))
    steps = np.broadcast_to(steps, bad.shape)
    return np.array([OVERFLOW_NOTE.format(steps=int(s)) if b else n for b, s, n in zip(bad, steps, note)],
                    dtype=object)


def _spectrum(M: np.ndarray, T: float):
    mu = _eigvals(M)
    mu = np.take_along_axis(mu, np.lexsort((-mu.imag, -np.abs(mu)), axis=-1), axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):      # mu = 0: a decay too fast to resolve, -inf
        return mu, _from_parts(np.log(np.abs(mu)) / T, np.angle(mu) / T)


def scale_rates(z, s):
    """Complex rates divided by a real scale, part by part.

    Parameters
    ----------
    z : array_like
        Complex rates [1 / system time].
    s : float or array_like
        Seconds per unit of system time, broadcasting against z.

    Returns
    -------
    numpy.ndarray
        z / s [1/s]; a -inf real part (a multiplier that underflowed to 0) stays -inf + 0j
        instead of NaN.
    """
    z = np.asarray(z, dtype=complex)
    return _from_parts(z.real / s, z.imag / s)


def _from_parts(re, im) -> np.ndarray:
    re, im = np.broadcast_arrays(re, im)
    out = np.array(re, dtype=complex)
    out.imag = im
    return out


def _relative_change(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per batch member: largest change of the sorted eigenvalues relative to max(|b|, 1)."""
    a, b = np.sort_complex(a), np.sort_complex(b)
    return np.max(np.abs(a - b), axis=-1) / np.maximum(np.max(np.abs(b), axis=-1), 1.0)


def _as_batch(system: PeriodicSystem, x0) -> np.ndarray:
    """x0 (n,) or (B, n) (default 0) as (B, n); B = 1 for a single system."""
    n, B = system.dimension, system.batch or 1
    x0 = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float)
    return np.broadcast_to(x0, (B, n)).copy()


def _unbatch(system: PeriodicSystem, result: FloquetResult) -> FloquetResult:
    if system.batch is not None:
        return result
    fields = {k: (getattr(result, k)[0] if getattr(result, k) is not None else None)
              for k in ("monodromy", "multipliers", "exponents", "state0", "mean", "peak_to_peak")}
    return replace(result, converged=bool(result.converged[0]), change=float(result.change[0]),
                   note=str(result.note[0]), steps=int(np.atleast_1d(result.steps)[0]), **fields)


def shooting_segments(system: PeriodicSystem, steps: int, segments: int | str | None = None) -> int:
    """Number of shooting segments (int) for ``steps`` RK4 steps per period: ``segments``, else
    the system's own choice, else SEGMENTS; EVERY_STEP gives ``steps`` (every step a node),
    another number is reduced to the largest divisor of N / 2 (N and N / 2 steps are both
    integrated). The periodic orbit and the monodromy do not depend on it (the segments chain the
    same RK4 steps); the cost does: fewer, larger array calls where each stage is costly, and
    where it is cheap one RK4 step per Newton iteration on every step at once. Which orbit
    Newton reaches from a distant start can depend on it."""
    wanted = segments or system.segments or SEGMENTS
    if wanted == EVERY_STEP:
        return steps
    return math.gcd(max(steps // 2, 1), wanted)


def _linear_monodromy(system, x0, steps) -> np.ndarray:
    """Monodromy (B, n, n) of x' = A(t) x by the RK4 steps of the period: every step's propagator
    P_k = I + h/6 (K1 + 2 K2 + 2 K3 + K4) at once (K1 = A1, K2 = A2 (I + h/2 K1), ...: RK4 applied
    to the identity), then their product by pairs. The same matrix as stepping the identity through
    the period, up to round-off."""
    bounds = step_bounds(system, steps)
    A = _jacobian_table(system, x0, stage_times(bounds))
    A1, A2, A3 = A[0::3], A[1::3], A[2::3]                             # (N, B, n, n)
    h = np.diff(bounds).reshape(-1, 1, 1, 1)
    eye = np.eye(A.shape[-1])
    with np.errstate(over="ignore", invalid="ignore"):    # an overflow is reported (OVERFLOW_NOTE)
        K2 = A2 @ (eye + 0.5 * h * A1)
        K3 = A2 @ (eye + 0.5 * h * K2)
        K4 = A3 @ (eye + h * K3)
        P = eye + h / 6.0 * (A1 + 2.0 * K2 + 2.0 * K3 + K4)
        return chain_product(P)


def linear_floquet(system: PeriodicSystem, x0=None, steps: int = STEPS_PER_PERIOD,
                   segments: int | str | None = None, max_steps: int = MAX_STEPS) -> FloquetResult:
    """Floquet analysis of the linear periodic system x' = A(t) x about a fixed point.

    A(t) = dF/dx(x0, t) from the system's real variational sampler where it has one, else by
    complex step; the monodromy is the product of every RK4 step's propagator (all steps computed
    at once). The steps double (up to ``max_steps``) until the multipliers change by less than
    CONVERGENCE_TOL between N / 2 and N steps.

    Parameters
    ----------
    system : PeriodicSystem
        The system (batched: every member at once).
    x0 : array_like, optional
        The fixed point (n,) or (B, n) [state units]; default 0 (the trim state of a hover system).
    steps : int
        RK4 steps per period to start with (even).
    segments : int or str, optional
        Accepted for symmetry with `periodic_orbit`; the result does not depend on it.
    max_steps : int
        Largest number of steps per period.

    Returns
    -------
    FloquetResult
        Exponents in 1 / system time (1/s for a physical-time system); a batched system gives
        leading batch axes, each member keeping the first result that passed the check.

    Warns
    -----
    RuntimeWarning
        For a single system whose result did not converge (also in ``note``).

    References
    ----------
    Taha, Kiani, Hedrick & Greeter 2020, Sci. Robot. 5:eabb1502 (seed 001); Kiani 2018 M.S.
    thesis, UC Irvine (seed 004).
    """
    x0 = _as_batch(system, x0)
    coarse = _eigvals(_linear_monodromy(system, x0, steps // 2))
    M = np.zeros((len(x0),) + (system.dimension,) * 2)
    change = np.full(len(x0), np.inf)
    used = np.zeros(len(x0), dtype=int)
    pending = np.ones(len(x0), dtype=bool)
    while True:
        M_now = _linear_monodromy(system, x0, steps)
        mu_now = _eigvals(M_now)
        change_now = _relative_change(coarse, mu_now)
        M[pending], change[pending], used[pending] = M_now[pending], change_now[pending], steps
        pending &= ~(change_now < CONVERGENCE_TOL)          # NaN (an overflow): not converged, more steps
        if not pending.any() or 2 * steps > max_steps:
            break
        coarse, steps = mu_now, 2 * steps
    mu, lam = _spectrum(M, system.period)
    result = FloquetResult(M, mu, lam, system.period, used, change < CONVERGENCE_TOL, change, state0=x0,
                           note=_overflow_notes(M, used, np.full(len(x0), "", dtype=object)))
    return _finish(_unbatch(system, result))


def _shoot(system, starts, seg: Segments, f, record=False, variational=None):
    """Integrate every segment from its start state (S, B, n) with its sensitivities, by the
    system's real ``variational`` sampler where given, else by complex step of the sampler ``f``:
    (ends (S, B, n), sens (S, B, n, n) = d end_s / d start_s, path), the path (with ``record``)
    (values (m + 1, S, B, n), tangents (m + 1, S, B, n, n)) after every step."""
    with np.errstate(over="ignore", invalid="ignore"):      # a Newton trial may leave the model's range
        if variational is not None:
            out = rk4_segments(variational, tangent_probe(starts), seg, record)
            cut = tangent_split
        else:
            out = rk4_segments(f, probe(starts), seg, record)
            cut = split
    end, path = out if record else (out, None)
    ends, sens = cut(end)
    return ends, sens, (cut(np.stack(path)) if record else None)


def periodic_orbit(system: PeriodicSystem, x0=None, steps: int = STEPS_PER_PERIOD, segments: int | str | None = None,
                   tol: float = 1e-8, max_iter: int = 30, max_steps: int = MAX_STEPS, damped: bool = False) -> FloquetResult:
    """The periodic orbit x(t + T) = x(t) of the nonlinear system and its Floquet multipliers.

    Newton multiple shooting on the RK4 flow (segments integrated side by side; sensitivities from
    the real variational sampler where the system has one, else by complex step), the monodromy
    from the segment sensitivities, and the steps doubled (each pass starting from the previous
    orbit) until the multipliers change by less than CONVERGENCE_TOL between N / 2 and N steps.

    Parameters
    ----------
    system : PeriodicSystem
        The system (batched: every member at once; a member that converged stops moving).
    x0 : array_like, optional
        A state (n,) or (B, n) near the orbit at t = 0; default 0 (every segment starts at 0).
    steps : int
        RK4 steps per period to start with (even).
    segments : int or str, optional
        Shooting segments, or EVERY_STEP (every RK4 step a node); default: the system's choice,
        else SEGMENTS. The orbit found does not depend on it unless Newton starts far from it.
    tol : float
        Newton stops when its step is below tol (1 + |x|).
    max_iter : int
        Largest number of Newton iterations per pass.
    max_steps : int
        Largest number of steps per period.
    damped : bool
        Backtracking on the closing error (keeps Newton near the start where a distant orbit
        pulls); plain Newton otherwise.

    Returns
    -------
    FloquetResult
        With state0, mean and peak_to_peak of the orbit and newton_iterations; ``note`` says
        when shooting did not converge or the integration overflowed.

    Warns
    -----
    RuntimeWarning
        For a single system whose multipliers did not converge with the steps.

    References
    ----------
    Taha, Kiani, Hedrick & Greeter 2020, Sci. Robot. 5:eabb1502 (seed 001).
    """
    result, path = _shoot_orbit(system, _as_batch(system, x0), steps, shooting_segments(system, steps, segments),
                                tol, max_iter, damped)
    retry = _needs_refinement(result)
    while retry.any() and 2 * steps <= max_steps:
        steps *= 2
        again, path = _shoot_orbit(system, result.state0, steps, shooting_segments(system, steps, segments), tol,
                                   max_iter, damped, guess=path)
        result = _merge(result, again, retry)
        retry &= _needs_refinement(again)
    return _finish(_unbatch(system, result))


def _needs_refinement(result: FloquetResult) -> np.ndarray:
    shot = np.array([not str(n).startswith("shooting") for n in result.note])
    return ~result.converged & shot


def _merge(old: FloquetResult, new: FloquetResult, take: np.ndarray) -> FloquetResult:
    fields = {}
    for k in ("monodromy", "multipliers", "exponents", "converged", "change", "state0", "mean", "peak_to_peak",
              "note"):
        a, b = getattr(old, k), getattr(new, k)
        fields[k] = np.where(take.reshape((-1,) + (1,) * (np.ndim(a) - 1)), b, a)
    steps = np.where(take, new.steps, np.broadcast_to(old.steps, take.shape))
    return replace(old, steps=steps, newton_iterations=max(old.newton_iterations, new.newton_iterations),
                   **fields)


def _solve_members(lhs: np.ndarray, rhs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve lhs (B, m, m) d = rhs (B, m) per member; members with a singular or non-finite system
    get NaN and ok = False."""
    ok = np.isfinite(lhs).all(axis=(1, 2)) & np.isfinite(rhs).all(axis=1)
    out = np.full(rhs.shape, np.nan)
    if ok.all():
        try:
            return np.linalg.solve(lhs, rhs[..., None])[..., 0], ok
        except np.linalg.LinAlgError:
            pass
    for b in np.flatnonzero(ok):
        try:
            out[b] = np.linalg.solve(lhs[b], rhs[b])
        except np.linalg.LinAlgError:
            ok[b] = False
    return out, ok


REUSE_TOL = 1e-12      # a last Newton step below this times (1 + |x|): its shooting serves the result


def _shoot_orbit(system: PeriodicSystem, x0: np.ndarray, steps: int, segments: int, tol: float,
                 max_iter: int, damped: bool = False, guess=None) -> tuple[FloquetResult, tuple]:
    """Periodic orbit x(t + T) = x(t) by Newton multiple shooting from x0 (B, n) (0: every segment
    starts at 0), its monodromy matrix and multipliers, and the orbit's cycle mean and
    peak-to-peak per state. Newton stops when its step is below tol (1 + |x|) (quadratic
    convergence leaves the state accurate far below tol). ``damped``: backtracking on the closing
    error (_damped_step); plain Newton otherwise. ``guess``: (times, states (B, N + 1, n)) of an
    earlier orbit (a coarser pass), whose states at the segment starts start Newton. Returns the
    result and the orbit's (times, states) at the step bounds.

    Where every member's last Newton step is below REUSE_TOL (1 + |x|), the shooting that gave it
    serves the result (the path corrected to first order in the step by its own sensitivities;
    the monodromy moves by a relative O(REUSE_TOL)) instead of one more shooting pass."""
    n, B = system.dimension, len(x0)
    seg = Segments.build(system, steps, segments)
    started = np.any(x0 != 0, axis=1)
    fv = system.variational(seg.stage_times())
    f = system.sampler(seg.stage_times()) if fv is None or started.any() else None   # complex step, or chain starts
    X = np.zeros((segments, B, n))
    if guess is not None:          # every segment starts on the earlier orbit
        X[:] = _states_at(guess, seg.bounds[seg.first])
    elif started.any():            # start every segment on the trajectory from x0
        X[:, started] = _chain_starts(x0, seg, f)[:, started]
    active = np.ones(B, dtype=bool)
    ok = np.zeros(B, dtype=bool)
    failed = np.zeros(B, dtype=bool)
    step = np.full(B, np.inf)
    iterations = 0
    ends = sens = r = size = path = shot_at = None
    for iterations in range(1, max_iter + 1):
        if ends is None:             # plain Newton shoots here; the damped step leaves its trial shooting
            ends, sens, path = _shoot(system, X, seg, f, record=True, variational=fv)
            shot_at = X
            r = ends - np.roll(X, -1, axis=0)                  # (S, B, n)
            size = _residual_size(r)
        dX, solved = _solve_cyclic(sens, r)
        failed |= active & ~solved
        active &= solved
        dX = np.where(active[None, :, None], dX, 0.0)
        if damped:
            X, ends, sens, r, size, lam, path = _damped_step(system, X, dX, ends, sens, r, size, path, active, seg, f,
                                                             fv)
            shot_at = X
        else:
            X, lam, ends = X + dX, np.ones(B), None
        step = np.where(active, lam * np.max(np.abs(dX), axis=(0, 2)), step)
        done = active & (step < tol * (1.0 + np.max(np.abs(X), axis=(0, 2))))
        ok |= done
        active &= ~done
        if not active.any():
            break
    X[:, failed] = 0.0
    shift = np.zeros(B * n).reshape(B, n)
    for i in system.angles:              # the same orbit with its angles started in (-pi, pi]
        shift[:, i] = 2 * np.pi * np.round(X[0, :, i] / (2 * np.pi))
    X = X - shift
    note = np.array(["" if ok[b] else f"shooting did not converge in {iterations} Newton iterations (last step "
                     f"{step[b]:.2g})" for b in range(B)], dtype=object)
    moved = X - (shot_at - shift)                                        # (S, B, n) since the last shooting
    if np.all(np.max(np.abs(moved), axis=(0, 2)) <= REUSE_TOL * (1.0 + np.max(np.abs(X), axis=(0, 2)))):
        values, tangents = path                                          # (m + 1, S, B, n), (..., n, n)
        states = values + np.einsum("msbij,sbj->msbi", tangents, moved) - shift
    else:
        ends, sens, path = _shoot(system, X, seg, f, record=True, variational=fv)
        states = path[0]
    with np.errstate(over="ignore", invalid="ignore"):    # an overflow is reported (OVERFLOW_NOTE)
        M = chain_product(sens)
    mu, lam = _spectrum(M, system.period)
    states = np.moveaxis(states, 0, 1)                                   # (S, m + 1, B, n)
    orbit = np.concatenate([states[:, :-1].reshape(-1, B, n), states[-1:, -1]])   # (N + 1, B, n) at seg.bounds
    change = _relative_change(_eigvals(_coarse_monodromy(system, orbit, seg, steps // 2, segments)), mu)
    note = _overflow_notes(M, steps, note)
    mean = np.einsum("sm,smbn->bn", seg.h / system.period, 0.5 * (states[:, :-1] + states[:, 1:]))
    p2p = states.max(axis=(0, 1)) - states.min(axis=(0, 1))
    result = FloquetResult(M, mu, lam, system.period, np.full(B, steps), ok & (change < CONVERGENCE_TOL), change,
                           state0=X[0], mean=mean, peak_to_peak=p2p, newton_iterations=iterations, note=note)
    return result, (seg.bounds, np.moveaxis(orbit, 0, 1))


def _coarse_monodromy(system, orbit, seg: Segments, steps: int, segments: int) -> np.ndarray:
    """The monodromy at ``steps`` (N / 2) steps per period about the orbit, for the convergence
    check: where the coarse steps are pairs of the fine ones, the product of one coarse RK4 step's
    Jacobian from every second state of the orbit (N + 1, B, n), all steps at once; otherwise
    the coarse segments shot from the orbit at their start times (interpolated between the
    states at the fine step bounds seg.bounds)."""
    bounds = step_bounds(system, steps)
    if len(seg.bounds) == 2 * len(bounds) - 1 and np.array_equal(seg.bounds[::2], bounds):
        times = stage_times(bounds)
        fv = system.variational(times)
        f = system.sampler(times) if fv is None else None
        with np.errstate(over="ignore", invalid="ignore"):
            return chain_product(step_jacobians(f, orbit[:-1:2], bounds, fv)[1])
    seg_c = Segments.build(system, steps, math.gcd(steps, segments))
    starts = _states_at((seg.bounds, np.moveaxis(orbit, 0, 1)), seg_c.bounds[seg_c.first])
    times = seg_c.stage_times()
    fv = system.variational(times)
    with np.errstate(over="ignore", invalid="ignore"):
        return chain_product(_shoot(system, starts, seg_c, system.sampler(times) if fv is None else None,
                                    variational=fv)[1])


DENSE_CYCLIC = 128      # Newton systems of at most this many unknowns (S n) are solved densely
CONDENSED_TOL = 1e-9    # a condensed step whose cyclic residual exceeds this (relative) is solved densely


def _solve_cyclic(sens: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The Newton step dX (S, B, n) of multiple shooting: the cyclic system
    dX_{s+1} = sens_s dX_s + r_s (s = 0..S-1, dX_S = dX_0); members whose system is singular or
    not finite get NaN and ok = False.

    Up to DENSE_CYCLIC unknowns (10 or 25 segments) one dense solve of the (S n) system per
    member. Above (every RK4 step a node) the system is condensed: the affine maps (sens_s, r_s),
    as (n + 1) x (n + 1) matrices [[sens_s, r_s], [0, 1]], are composed by an inclusive prefix scan
    (log2 S batched products, no loop over the segments); the whole period's map (M, c) gives
    (I - M) dX_0 = c, and dX_s follows from the prefix maps. Condensing loses accuracy as eps |M|
    (a strongly unstable member), so a member whose step leaves a cyclic residual above
    CONDENSED_TOL (1 + |r|) is solved densely instead."""
    S, B, n, _ = sens.shape
    if S * n <= DENSE_CYCLIC:
        return _dense_cyclic(sens, r)
    E = np.zeros((S, B, n + 1, n + 1))
    E[..., :n, :n] = sens
    E[..., :n, n] = r
    E[..., n, n] = 1.0
    with np.errstate(over="ignore", invalid="ignore"):        # checked below
        offset = 1
        while offset < S:                                       # E_s <- E_s ... E_0
            E[offset:] = E[offset:] @ E[:-offset]
            offset *= 2
        d0, ok = _solve_members(np.eye(n) - E[-1, :, :n, :n], E[-1, :, :n, n])
        rest = (E[:-1, :, :n, :n] @ d0[None, ..., None])[..., 0] + E[:-1, :, :n, n]
        dX = np.concatenate([d0[None], rest])
        residual = np.abs((sens @ dX[..., None])[..., 0] + r - np.roll(dX, -1, axis=0)).max(axis=(0, 2))
    bad = ok & ~(residual <= CONDENSED_TOL * (1.0 + np.abs(r).max(axis=(0, 2))))      # NaN counts as bad
    if bad.any():
        dX[:, bad], ok[bad] = _dense_cyclic(sens[:, bad], r[:, bad])
    return dX, ok


def _dense_cyclic(sens: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """_solve_cyclic as one dense solve of the (S n) system per member: blocks sens_s on the
    diagonal and -I on the cyclic superdiagonal."""
    S, B, n, _ = sens.shape
    J = np.zeros((B, S, n, S, n))
    s = np.arange(S)
    J[:, s, :, s, :] = sens
    J[:, s, :, (s + 1) % S, :] -= np.eye(n)
    dX, ok = _solve_members(J.reshape(B, S * n, S * n), -np.moveaxis(r, 0, 1).reshape(B, -1))
    return np.moveaxis(dX.reshape(B, S, n), 1, 0), ok


def _states_at(path, times) -> np.ndarray:
    """States (len(times), B, n) of a recorded orbit (times (N + 1,), states (B, N + 1, n)) at
    ``times`` by linear interpolation (a Newton start: Newton removes the O(h^2) error)."""
    bounds, states = path
    i = np.clip(np.searchsorted(bounds, times, side="right") - 1, 0, len(bounds) - 2)
    w = ((times - bounds[i]) / (bounds[i + 1] - bounds[i]))[:, None, None]
    before, after = np.moveaxis(states[:, i], 1, 0), np.moveaxis(states[:, i + 1], 1, 0)   # (len(times), B, n)
    return (1.0 - w) * before + w * after


DAMPING_HALVINGS = 6      # a Newton step is halved at most this often before it is taken anyway


def _residual_size(r: np.ndarray) -> np.ndarray:
    """Per batch member: the largest |closing error| over segments and states (NaN counts as inf)."""
    out = np.max(np.abs(r), axis=(0, 2))
    return np.where(np.isfinite(out), out, np.inf)


def _damped_step(system, X, dX, ends, sens, r, size, path, active, seg, f, fv=None):
    """Newton with backtracking: take X + lam dX with the largest lam in 1, 1/2, ... that lowers the
    closing error (after DAMPING_HALVINGS halvings the step is taken anyway), so that a step into
    the pull of a distant orbit (or over a near-neutral mode) is shortened. The trial shooting is
    the next iteration's, so an undamped step costs nothing extra. Returns the new state and its
    shooting (ends, sens, r, size, each member's lam, path)."""
    B = X.shape[1]
    lam = np.ones(B)
    pending = active.copy()
    for attempt in range(DAMPING_HALVINGS + 1):
        trial = X + np.where(pending[:, None], lam[:, None], 0.0)[None] * dX
        ends_t, sens_t, path_t = _shoot(system, trial, seg, f, record=True, variational=fv)
        r_t = ends_t - np.roll(trial, -1, axis=0)
        size_t = _residual_size(r_t)
        floor = 1e-12 * (1.0 + np.max(np.abs(trial), axis=(0, 2)))       # round-off: nothing left to lower
        take = pending & ((size_t < size) | (size_t < floor) | (attempt == DAMPING_HALVINGS))
        X, ends, sens, r = _take(take, (trial, X), (ends_t, ends), (sens_t, sens), (r_t, r))
        path = (np.where(take.reshape(1, 1, -1, 1), path_t[0], path[0]),
                np.where(take.reshape(1, 1, -1, 1, 1), path_t[1], path[1]))
        size = np.where(take, size_t, size)
        pending &= ~take
        if not pending.any():
            break
        lam = np.where(pending, 0.5 * lam, lam)
    return X, ends, sens, r, size, lam, path


def _take(take, *pairs):
    """For each (new, old) pair with the batch on axis 1: new where ``take``, old elsewhere."""
    out = []
    for new, old in pairs:
        out.append(np.where(take.reshape((1, -1) + (1,) * (new.ndim - 2)), new, old))
    return tuple(out)


def _chain_starts(x0: np.ndarray, seg: Segments, f) -> np.ndarray:
    """Segment start states (S, B, n) along one trajectory from x0 (B, n) (a good Newton start
    near an orbit)."""
    starts = [x0]
    for s in range(len(seg.first) - 1):
        starts.append(rk4_segments(f, starts[-1][None], seg.segment(s))[0].real)
    return np.stack(starts)


def _finish(result: FloquetResult) -> FloquetResult:
    """Note (and, for a single system, warn) where the N / 2 check failed."""
    conv, notes = np.atleast_1d(result.converged), np.atleast_1d(np.asarray(result.note, dtype=object)).copy()
    changes = np.atleast_1d(result.change)
    for b in np.flatnonzero(~conv):
        if not notes[b]:
            n = int(np.atleast_1d(result.steps)[b])
            notes[b] = (f"Floquet multipliers changed by {changes[b]:.2g} (relative) between {n // 2} and "
                        f"{n} steps per period: not converged; raise the number of steps")
    if np.ndim(result.converged) == 0:
        if not result.converged and not result.note:
            warnings.warn(notes[0], RuntimeWarning, stacklevel=3)
            return replace(result, note=notes[0])
        return result
    return replace(result, note=notes)
