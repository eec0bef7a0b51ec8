"""The flyer at its trim state as a PeriodicSystem: longitudinal rigid-body equations (seed 000
eq. 1, seed 001 eq. 7), state chi = [u, w, q, theta]:

    u' = -q w - g sin(theta) + X/m,  w' = q u + g cos(theta) + Z/m,  q' = M/I_y,  theta' = q.

The system's state is the deviation x = chi - chi0 from the trim state chi0 = (u0, w0, 0, theta0)
(Flyer.trim_state): zero at level hover, so nothing changes there; in forward flight chi0 carries
the free stream and the body angle (models/flight.py), and the orbit, averaging and Floquet work
about x = 0 as in hover.

The loads come from a load model (aero/loads.py; a flyer stands for the model its file names).
aero = "linearized" (default, seed 001 eq. 8): g_a = g0(t) + G(t) x, both from the complex step
of the model's loads at the trim state, so the only nonlinearity is the rigid-body part; this is
the system seed 001 averages. aero = "full": the model's loads at the actual state (exact |v|,
angle of attack and moment arms). Both give integrators a vectorized sampler: the linearized
one tabulates g0 and G once, the full one the kinematics at the stage times, and each stage is
one call of the model on all states at their own times (LoadModel.evaluate). The linearized
field also gives a real variational sampler (PeriodicSystem.variational: F and J v in real
arithmetic, J analytic), which Floquet analysis uses instead of the complex step of the sampler.

``hover_batch_system`` stacks B flyers into one system for parameter studies and for the
stability report (a single flyer is a batch of one): its time is the phase s = t / T_b in [0, 1)
(period 1, so that flyers of different frequencies share one grid), its state has a leading
batch axis, and its field is T_b F_b(x, s T_b); rates computed from it (eigenvalues, Floquet
exponents) are divided by T_b (``PeriodicSystem.time_scale``).
"""

from __future__ import annotations

import numpy as np

from flapdyn.aero.linearization import batch_derivative_series, derivative_series, per_unit
from flapdyn.aero.loads import map_kinematics, stack_loads
from flapdyn.aero.registry import as_load_model
from flapdyn.errors import InputError
from flapdyn.numerics.cycle_grid import CycleGrid
from flapdyn.systems.periodic import EVERY_STEP, PeriodicSystem, Samplers, SplitField

STATE_NAMES = ("u", "w", "q", "theta")
TABLE_NODES = 32      # Gauss nodes per smooth piece of the load tables the integrators interpolate
TABLE_SEGMENTS = 4
AERO_FORMS = ("linearized", "full")


SEGMENTS_FOR_BATCHES = 10   # shooting segments of a linearized batch of several flyers (hover_segments)


def hover_segments(aero: str, batch: int = 1) -> int | str:
    """Shooting segments for Floquet (PeriodicSystem.segments) for ``aero`` ("linearized" or
    "full") and a batch of ``batch`` flyers; returns an int or EVERY_STEP. Measured on the
    hawkmoth, one core. Segments run side by side, so more of them mean fewer, larger array calls.
    The linearized field's stage is a few small array calls, so for one flyer every RK4 step is a
    shooting node (a Newton iteration is one batched RK4 step: 0.4 ms against 2.1 ms on 10
    segments); a study's batch of 64 keeps 10 segments, whose arrays stay in cache (on every step
    a stage's (200, 64, 5, 5) arrays take 5 ms). A full-loads stage is a blade-element call on
    every state, whose cost grows with its size: 25 segments halve the time of 10 (50 are slower
    again). The orbit and its multipliers do not depend on the segments once found (the same RK4
    steps are chained); which orbit Newton reaches from a distant start can
    (studies/stability.nearest_orbits therefore tries both where it lands far)."""
    if aero == "full":
        return 25
    return EVERY_STEP if batch == 1 else SEGMENTS_FOR_BATCHES


def rigid_body_rates(x, a, g, trim):
    """Rates of the longitudinal rigid body (seed 000 eq. 1) at chi0 + x.

    Parameters
    ----------
    x : numpy.ndarray
        Deviations (..., 4) from the trim state [m/s, m/s, rad/s, rad] (real or complex).
    a : numpy.ndarray
        Aerodynamic loads (..., 3): X/m, Z/m [m/s^2] and M/I_y [1/s^2].
    g : float or numpy.ndarray
        Gravity [m/s^2], broadcastable against x[..., 0].
    trim : tuple
        (u0, w0, theta0) of the trim state [m/s, m/s, rad], each broadcastable against x[..., 0].

    Returns
    -------
    numpy.ndarray
        d/dt (u, w, q, theta) (..., 4) [m/s^2, m/s^2, rad/s^2, rad/s].
    """
    shape = x.shape if a.shape[:-1] == x.shape[:-1] else np.broadcast_shapes(x.shape, a.shape[:-1] + (4,))
    out = np.empty(shape, dtype=x.dtype if x.dtype == a.dtype else np.promote_types(x.dtype, a.dtype))
    out[..., :3] = a
    return _add_rigid_body(out, x, x[..., 2], g, trim)


def _add_rigid_body(out, x, q, g, trim):
    """Add the rigid body's terms (seed 000 eq. 1) to ``out``, whose [..., :3] holds the aerodynamic
    accelerations, at deviations x (..., 4) from the trim state; q and g come scaled by the time
    scale where the caller's time is not seconds (the fast sampler). Returns ``out``."""
    u0, w0, th0 = trim
    u = x[..., 0] if _zero(u0) else u0 + x[..., 0]
    w = x[..., 1] if _zero(w0) else w0 + x[..., 1]
    th = x[..., 3] if _zero(th0) else th0 + x[..., 3]
    out[..., 0] -= q * w + g * np.sin(th)
    out[..., 1] += q * u + g * np.cos(th)
    out[..., 3] = q
    return out


def _zero(v) -> bool:
    return isinstance(v, float) and v == 0.0


def hover_system(model, aero: str = "linearized") -> PeriodicSystem:
    """The longitudinal hover (or trim) dynamics of one flyer as a PeriodicSystem in physical time.

    The state is the deviation x = chi - chi0 = (u, w, q, theta) from the trim state; the field is
    the rigid body of seed 000 eq. 1 (seed 001 eq. 7) with the wing loads of the model.

    Parameters
    ----------
    model : LoadModel or Flyer
        The loads (a flyer stands for its own load model).
    aero : {"linearized", "full"}
        "linearized": g0(t) + G(t) x at the trim state (seed 001 eq. 8, the system seed 001
        averages); "full": the model's loads at the actual state.

    Returns
    -------
    PeriodicSystem
        Period 1/f [s], states ("u", "w", "q", "theta") [m/s, m/s, rad/s, rad], breakpoints of
        the kinematics, theta an angle.

    Raises
    ------
    InputError
        For an unknown ``aero``.

    References
    ----------
    Taha, Hajj & Nayfeh 2014, J. Guid. Control Dyn. 37:970 (seed 000); Taha, Kiani, Hedrick &
    Greeter 2020, Sci. Robot. 5:eabb1502 (seed 001).
    """
    model = as_load_model(model)
    _check_aero(aero)
    k = model.flyer.kinematics
    field = _Field([model], aero, batched=False)
    return PeriodicSystem(rhs=field.split_rhs(), period=k.period, state_names=STATE_NAMES,
                          breakpoints=tuple(k.breakpoints()), name=f"hover:{model.flyer.name}:{model.name}:{aero}",
                          sampler_factory=Samplers(field.sampler, field.variational), angles=(3,),
                          segments=hover_segments(aero))


def load_table_grid(period: float, breakpoints) -> CycleGrid:
    """The Gauss grid (TABLE_NODES per smooth piece, at least TABLE_SEGMENTS pieces) on which the
    linearized field tabulates g0 and G for the integrators (interpolated to their stage times)."""
    return CycleGrid.build(period, breakpoints, TABLE_NODES, TABLE_SEGMENTS)


def hover_batch_system(models, aero: str = "linearized", *, series=None, table_series=None) -> PeriodicSystem:
    """B flyers as one system in phase time s = t / T_b (period 1; module docstring).

    Parameters
    ----------
    models : sequence of LoadModel or Flyer
        The members (a flyer stands for its own load model).
    aero : {"linearized", "full"}
        As in `hover_system`.
    series : tuple, optional
        (phases, g0, G) from ``batch_derivative_series`` of the same models, already computed by
        the caller; the linearized field then uses it at those phases.
    table_series : tuple, optional
        (g0, G) of the same models on ``load_table_grid(1, phases)``, already computed by the
        caller (e.g. in one call with ``series``): the integrators' load tables.

    Returns
    -------
    PeriodicSystem
        batch = B, field T_b F_b(x, s T_b), time_scale the periods T_b [s].

    Raises
    ------
    InputError
        If the flyers' breakpoints differ as fractions of the period, or for an unknown ``aero``.
    """
    models = tuple(as_load_model(m) for m in models)
    _check_aero(aero)
    exact = shared_breakpoint_phases([m.flyer for m in models])
    field = _Field(models, aero, batched=True)
    if series is not None:
        t, g0, G = series
        t = np.asarray(t, dtype=float)
        field._cache[(t.shape, t.tobytes())] = (g0, G)
    if table_series is not None:
        field.set_table_series(*table_series)
    return PeriodicSystem(rhs=field.split_rhs(), period=1.0, state_names=STATE_NAMES, breakpoints=exact,
                          name=f"hover batch of {len(models)}:{aero}",
                          sampler_factory=Samplers(field.sampler, field.variational),
                          batch=len(models), time_scale=field.periods, angles=(3,),
                          segments=hover_segments(aero, len(models)))


def shared_breakpoint_phases(flyers) -> tuple:
    """The breakpoints shared by a batch of flyers, as fractions of the period.

    Parameters
    ----------
    flyers : sequence of Flyer

    Returns
    -------
    tuple of float
        Breakpoint phases in [0, 1).

    Raises
    ------
    InputError
        If the flyers' breakpoint phases differ (members share one phase grid).
    """
    kin = [f.kinematics for f in flyers]
    if len({tuple(np.round(k.breakpoints() / k.period, 9)) for k in kin}) > 1:
        raise InputError("batch", len(kin), "flyers of one batch must have the same breakpoint phases")
    return tuple(kin[0].breakpoints() / kin[0].period)


def _check_aero(aero: str) -> None:
    if aero not in AERO_FORMS:
        raise InputError("aero", aero, f"allowed: {', '.join(AERO_FORMS)}")


class _Field:
    """F(x, t) of one flyer (batched=False: physical time, states (..., 4)) or of a batch
    (batched=True: phase time, states (B, ..., 4), rates times T_b), with the loads linearized
    at the trim state or full."""

    def __init__(self, models, aero, batched):
        self.models, self.aero, self.batched = models, aero, batched
        flyers = [m.flyer for m in models]
        self.periods = np.array([f.kinematics.period for f in flyers])
        self.period = 1.0 if batched else float(self.periods[0])
        self.breakpoints = (flyers[0].kinematics.breakpoints() / self.periods[0]) if batched \
            else flyers[0].kinematics.breakpoints()
        self.g = np.array([f.environment.gravity for f in flyers])
        self.per_unit = np.stack([per_unit(f) for f in flyers])
        self.chi0 = np.stack([f.trim_state() for f in flyers])                # (B, 4)
        self.scale = self.periods if batched else np.ones(1)                   # seconds per unit of system time
        self.loads = stack_loads(models) if batched else models[0]
        self._cache, self._tables, self._nodes, self._shaped, self._variational = {}, {}, None, {}, {}
        self._interpolated = {}

    # ------------------------------------------------------------------ helpers over the batch
    def _members(self, axis: int, ndim: int):
        """(g, (u0, w0, theta0), scale) shaped to broadcast against states whose batch axis is
        ``axis`` of ``ndim`` (without the state axis); plain floats for a single member."""
        key = (axis, ndim)
        if key not in self._shaped:
            if len(self.g) == 1:
                self._shaped[key] = (float(self.g[0]), tuple(float(self.chi0[0, i]) for i in (0, 1, 3)),
                                     float(self.scale[0]))
            else:
                shape = [1] * ndim
                shape[axis] = len(self.g)
                col = lambda v: np.asarray(v, dtype=float).reshape(shape)   # noqa: E731
                self._shaped[key] = (col(self.g), tuple(col(self.chi0[:, i]) for i in (0, 1, 3)),
                                     col(self.scale)[..., None])
        return self._shaped[key]

    def _rates(self, x, a, axis: int = 0):
        """Rigid body at chi0 + x with loads a, the batch on ``axis`` of x (..., 4) and a (..., 3)."""
        g, trim, scale = self._members(axis, x.ndim - 1)
        out = rigid_body_rates(x, a, g, trim)
        if self.batched:
            out *= scale
        return out

    def _series(self, t):
        if self.batched:
            return batch_derivative_series(self.models, t)
        g0, G = derivative_series(self.models[0], t)
        return g0[None], G[None]

    # ------------------------------------------------------------------ the vector field
    def rhs(self, x, t):
        """x (..., 4) or (B, ..., 4), t (nt,) -> (..., nt, 4) or (B, ..., nt, 4)."""
        x = np.asarray(x)
        t = np.asarray(t, dtype=float)
        xb = x.reshape((len(self.g), -1, x.shape[-1]))[:, :, None, :]            # (B, R, 1, 4)
        if self.aero == "linearized":
            g0, G = self._series_at(t)                                            # (B, nt, 3), (B, nt, 3, 3)
            a = g0[:, None] + np.einsum("btij,brj->brti", G, xb[:, :, 0, :3])    # (B, R, nt, 3)
        else:
            chi = xb[:, :, 0, :] + self.chi0[:, None, :]
            loads = self.loads.loads(chi, t) if self.batched else tuple(v[None] for v in self.loads.loads(chi[0], t))
            a = np.stack(loads, axis=-1) * self.per_unit[:, None, None, :]        # (B, R, nt, 3)
        return self._rates(xb, a).reshape(x.shape[:-1] + (t.size, 4))

    def split_rhs(self):
        """The rhs, as a SplitField with its parts where the loads are linearized."""
        return SplitField(self.rhs, self.forcing, self.nonlinear) if self.aero == "linearized" else self.rhs

    def set_table_series(self, g0, G):
        """The load tables g0 (B, nt, 3), G (B, nt, 3, 3) on load_table_grid(period, breakpoints)."""
        grid = load_table_grid(self.period, self.breakpoints)
        self._nodes = (grid, np.moveaxis(g0, 0, 1), np.moveaxis(G, 0, 1))               # nodes first
        self._interpolated.clear()          # tables carried to stage times from the old nodes
        self._tables.clear()
        self._variational.clear()

    def _series_at(self, t):
        """g0 (B, nt, 3) and G (B, nt, 3, 3) at the times t (the last set kept)."""
        key = (t.shape, t.tobytes())
        if key not in self._cache:
            self._cache.clear()
            self._cache[key] = self._series(t)
        return self._cache[key]

    # ------------------------------------------------------------------ the field's parts (SplitField)
    def forcing(self, t):
        """c (B, nt, 4) and L (B, nt, 4, 4) of F = c(t) + L(t) x + N(x) with the loads linearized
        at the trim state: c = s (g0, 0), L = s [[G, 0], [0, 0]] (s: the time scale)."""
        g0, G = self._series_at(np.asarray(t, dtype=float))
        s = self.scale[:, None, None]                       # ones for a single flyer in physical time
        c = np.zeros(g0.shape[:2] + (4,))
        c[..., :3] = s * g0
        L = np.zeros(G.shape[:2] + (4, 4))
        L[..., :3, :3] = s[..., None] * G
        return c, L

    def nonlinear(self, x):
        """N (B, 4), dN/dx (B, 4, 4), d2N/dx2 (B, 4, 4, 4) at deviations x (B, 4): the rigid body of
        seed 000 eq. 1 at chi0 + x, N = s (-q (w0 + w) - g sin(theta0 + theta), q (u0 + u) + g
        cos(theta0 + theta), 0, q)."""
        x = np.asarray(x, dtype=float)
        s = self.scale
        gs = self.g * s
        u, w, q, th = (self.chi0[:, i] + x[:, i] if i != 2 else x[:, 2] for i in range(4))
        sin, cos = np.sin(th), np.cos(th)
        B = len(x)
        N = np.zeros((B, 4))
        N[:, 0] = -s * q * w - gs * sin
        N[:, 1] = s * q * u + gs * cos
        N[:, 3] = s * q
        D = np.zeros((B, 4, 4))
        D[:, 0, 1], D[:, 0, 2], D[:, 0, 3] = -s * q, -s * w, -gs * cos
        D[:, 1, 0], D[:, 1, 2], D[:, 1, 3] = s * q, s * u, -gs * sin
        D[:, 3, 2] = s
        H = np.zeros((B, 4, 4, 4))
        H[:, 0, 1, 2] = H[:, 0, 2, 1] = -s
        H[:, 0, 3, 3] = gs * sin
        H[:, 1, 0, 2] = H[:, 1, 2, 0] = s
        H[:, 1, 3, 3] = -gs * cos
        return N, D, H

    # ------------------------------------------------------------------ integrator samplers
    def sampler(self, times):
        """f(x, k) for fixed-step integrators (PeriodicSystem.sampler): x (S, ..., 4) or
        (S, B, ..., 4), row s at times[k[s]]; the time-dependent part tabulated once per set of
        stage times (cached, so that shooting passes and the linear Floquet analysis share it)."""
        key = (self.aero, times.shape, times.tobytes())
        if key not in self._tables:
            if len(self._tables) >= 4:
                self._tables.pop(next(iter(self._tables)))
            self._tables[key] = self._linear_tables(times) if self.aero == "linearized" else self._kinematics(times)
        table = self._tables[key]
        return self._linear_sampler(*table) if self.aero == "linearized" else self._full_sampler(table)

    def _linear_tables(self, times):
        """g0 and G per unit mass / inertia at the stage times (nt, B, 3), (nt, B, 3, 3)^T: computed
        on a Gauss grid (TABLE_NODES per smooth piece, at least TABLE_SEGMENTS pieces) and carried
        to the stage times by the pieces' Legendre interpolants (tested to agree with direct
        evaluation to ~1e-14 relative); g0 and G in one interpolation, cached per set of times
        (shared by the sampler and the variational sampler)."""
        if self._nodes is None:
            grid = load_table_grid(self.period, self.breakpoints)
            self.set_table_series(*self._series(grid.t))
        key = (times.shape, times.tobytes())
        if key not in self._interpolated:
            if len(self._interpolated) >= 4:
                self._interpolated.pop(next(iter(self._interpolated)))
            grid, g0, G = self._nodes
            B = g0.shape[1]
            both = grid.interpolate(np.concatenate([g0, G.reshape(G.shape[:2] + (9,))], axis=-1), times)   # one pass
            base = np.ascontiguousarray(both[..., :3])                                        # (nt, B, 3)
            Gt = np.ascontiguousarray(np.swapaxes(both[..., 3:].reshape((len(times), B, 3, 3)), -1, -2))
            self._interpolated[key] = (base, Gt)
        return self._interpolated[key]

    def _linear_sampler(self, base, Gt):
        """The linearized field at the stage times: the tables come pre-multiplied by the members'
        time scale (and, for complex states, pre-cast), so that a stage is a few array calls."""
        single = len(self.g) == 1
        g, (u0, w0, th0), scale = self._members(0, 1) if single else self._members(1, 3)   # (1, B, 1) columns
        if single:
            scale = scale if self.batched else 1.0
            base, Gt = base[:, 0], Gt[:, 0]                   # (nt, 3), (nt, 3, 3)
            tables = {np.dtype(float): (scale * base, scale * Gt)}
        else:
            scale = scale[..., 0]
            tables = {np.dtype(float): (scale[..., None] * base[:, :, None, :],
                                        scale[..., None, None] * Gt[:, :, None])}
        gs = g * scale

        def lookup(dtype):
            if dtype not in tables:
                tables[dtype] = tuple(v.astype(dtype) for v in tables[np.dtype(float)])
            return tables[dtype]

        def f(x, k):
            """x (S, [B,] ..., 4), row s at times[k[s]]: the rigid body with the tabulated loads."""
            b_k, G_k = lookup(np.result_type(x.dtype, float))
            if single:
                xs = x.reshape(len(k), -1, x.shape[-1])
                out = np.empty(xs.shape, dtype=b_k.dtype)
                a = out[..., :3]
                np.matmul(xs[..., :3], G_k[k], out=a)
                a += b_k[k][:, None, :]
                qs = xs[..., 2] * scale
            else:                            # elementwise: faster than many tiny matrix products
                xs = x.reshape(len(k), len(self.g), -1, x.shape[-1])
                Gk = G_k[k]                                                  # (S, B, 1, 3, 3)
                out = np.empty(xs.shape, dtype=b_k.dtype)
                a = out[..., :3]
                np.multiply(xs[..., 0, None], Gk[..., 0, :], out=a)
                a += xs[..., 1, None] * Gk[..., 1, :]
                a += xs[..., 2, None] * Gk[..., 2, :]
                a += b_k[k]
                qs = xs[..., 2] * scale
            return _add_rigid_body(out, xs, qs, gs, (u0, w0, th0)).reshape(x.shape)
        return f

    def variational(self, times):
        """g(X, k) in the tangent layout of PeriodicSystem.variational for the linearized loads
        (None for the full loads: their Jacobian is taken by complex step of the sampler).

        The field is F(x) = x A(t) + b(t) + N(x) in row-vector form: A holds T_b G(t)^T, the
        kinematic rows (theta' = q) and the trim-state parts of -q w and q u; N(x) = [-s q w - g s
        sin(theta0 + theta), s q u + g s cos(theta0 + theta), 0, 0] (s = T_b, or 1 in physical
        time). Its Jacobian adds to A the block K(x) (rows u, w, q, theta; columns of the u' and w'
        rates), and the homogeneous row carries N(x) - x K(x); both are linear in
        v = (u, w, q, cos, sin, q u, q w, theta cos, theta sin), so a stage is
        X @ ([[A, 0], [b, 0]] + [v C, 0]): the nine entries of v and two small matrix products."""
        if self.aero != "linearized":
            return None
        key = (times.shape, times.tobytes())
        if key not in self._variational:
            if len(self._variational) >= 4:
                self._variational.pop(next(iter(self._variational)))
            self._variational[key] = self._variational_tables(times)
        Ta, C, th0 = self._variational[key]
        zero_th0 = bool(np.all(th0 == 0.0))

        def g(X, k):
            """X (S, B, 5, 5) in the tangent layout: rows [F, 0] and [J v_j, 0]."""
            M = Ta[k]                                                          # a new array
            x0 = X[..., 0, :]                                                  # (S, B, 5)
            v = np.empty(x0.shape[:-1] + (9,))
            v[..., :3] = x0[..., :3]
            TH = x0[..., 3] if zero_th0 else x0[..., 3] + th0
            np.cos(TH, out=v[..., 3])
            np.sin(TH, out=v[..., 4])
            np.multiply(x0[..., 2:3], x0[..., 0:2], out=v[..., 5:7])          # q u, q w
            np.multiply(v[..., 3:5], x0[..., 3:4], out=v[..., 7:9])           # theta cos, theta sin
            M[..., :2] += (v[..., None, :] @ C).reshape(x0.shape[:-1] + (5, 2))
            return X @ M
        return g

    def _variational_tables(self, times):
        """[[A, 0], [b, 0]] at the stage times (nt, B, 5, 5), the map C (B, 9, 10) from v to K
        (variational) and theta0 per member (B,)."""
        base, Gt = self._linear_tables(times)                                  # (nt, B, 3), (nt, B, 3, 3)
        B = len(self.g)
        s = self.scale                                                         # (B,)
        gs = self.g * s
        u0, w0, th0 = self.chi0[:, 0], self.chi0[:, 1], self.chi0[:, 3]
        Ta = np.zeros((len(times), B, 5, 5))
        Ta[..., :3, :3] = s[:, None, None] * Gt
        Ta[..., 2, 0] -= s * w0
        Ta[..., 2, 1] += s * u0
        Ta[..., 2, 3] = s
        Ta[..., 4, :3] = s[:, None] * base
        C = np.zeros((B, 9, 10))        # v = (u, w, q, c, sn, qu, qw, c th, sn th); K rows u, w, q, th, 1
        C[:, 2, 1] = s                  # K[u] = (0, s q)
        C[:, 2, 2] = -s                 # K[w] = (-s q, 0)
        C[:, 1, 4] = -s                 # K[q] = (-s w, s u)
        C[:, 0, 5] = s
        C[:, 3, 6] = -gs                # K[theta] = (-g s cos, -g s sin)
        C[:, 4, 7] = -gs
        C[:, 6, 8], C[:, 4, 8], C[:, 7, 8] = s, -gs, gs      # N - x K: (s qw - gs sn + gs c th,
        C[:, 5, 9], C[:, 3, 9], C[:, 8, 9] = -s, gs, gs      #          -s qu + gs c + gs sn th)
        return Ta, C, th0[None, :]

    def _kinematics(self, times):
        """The kinematic state at the stage times: (nt,) arrays, or (B, nt) for a batch."""
        return self.loads.kinematics(times)

    def _full_sampler(self, ks):
        def f(x, k):
            """Loads of the model at every state at its own stage time, one vectorized call."""
            S = len(k)
            xb = x.reshape(S, len(self.g), -1, x.shape[-1]) if self.batched else x.reshape(S, 1, -1, x.shape[-1])
            xb = np.moveaxis(xb, 1, 0)                                              # (B, S, R, 4)
            chi = xb + self.chi0[:, None, None, :]
            if self.batched:
                rows = map_kinematics(ks, lambda v: v[:, k, None])                  # (B, S, 1)
                loads = self.loads.evaluate(chi, rows)
            else:
                rows = map_kinematics(ks, lambda v: v[k, None])                     # (S, 1)
                loads = tuple(v[None] for v in self.loads.evaluate(chi[0], rows))
            a = np.stack(loads, axis=-1) * self.per_unit[:, None, None, :]
            return np.moveaxis(self._rates(xb, a), 0, 1).reshape(x.shape)
        return f
