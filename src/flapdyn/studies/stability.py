"""The stability of flyers at their trim states (hover, or forward flight: models/flight.py) by every
method side by side: direct averaging, second- (and optionally third-) order averaging, Floquet of
the linear periodic system about the trim state ("about hover" at hover), and Floquet of the true
periodic orbit, with a verdict that says where they disagree.

One implementation for one flyer and for many: ``evaluate_stability(models)`` works on a batch
of load models (flyers with their loads) with array code over the batch axis (the hover batch
system in phase time, systems/hover.py), and its ``report(b)`` is the StabilityReport of member
b; ``stability_report(model)`` is a batch of one. `flapdyn analyze` and parameter studies both
use it.

Theory trusts Floquet of the true orbit: it is exact for the time-periodic system (up to the
integration error, which is checked), whereas the averaging series is truncated and its
accuracy depends on the ratio of the flapping frequency to the body's own frequencies (seed 003
Sec. 2-3). The vibrational pitch stiffness k_theta of seed 001 eq. 10 is computed in closed form
and compared with -(Lambda_1 + Lambda_2)[q, theta].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from flapdyn.aero.linearization import batch_derivative_series, derivative_series
from flapdyn.aero.registry import as_load_model
from flapdyn.analysis.averaging import AveragedEquilibrium, averaged_equilibrium, averaging_terms
from flapdyn.analysis.floquet import (MAX_STEPS, SEGMENTS, STEPS_PER_PERIOD, FloquetResult, linear_floquet,
                                     periodic_orbit, scale_rates)
from flapdyn.analysis.modes import NEUTRAL_TOL, modes, name_vector
from flapdyn.errors import InputError
from flapdyn.numerics.cycle_grid import CycleGrid
from flapdyn.studies.averaged import averaged_matrix
from flapdyn.studies.derivatives import StabilityDerivatives
from flapdyn.systems.hover import STATE_NAMES, hover_batch_system, load_table_grid, shared_breakpoint_phases
from flapdyn.systems.periodic import EVERY_STEP

# What NumPy and SciPy raise when a computation cannot go on (an overflow, a NaN in a solver); an
# InputError is a ValueError too: catch it first, it is the user's mistake, not the numerics'.
NUMERICAL_FAILURES = (ArithmeticError, np.linalg.LinAlgError, ValueError)
TRUSTED = "floquet_periodic_orbit"
LEVELS = ("averaged", "full")
ORBIT_SPEED_LIMIT = 0.1       # mean orbit speed above this fraction of U_ref: not hover any more
ORBIT_TILT_LIMIT_DEG = 15.0   # or a pitch (mean or half swing) beyond this


def failure_reason(exc: Exception) -> str:
    """Plain words (str) for a numerical exception ``exc`` from NumPy or SciPy."""
    text = str(exc)
    if "infs or NaNs" in text or "is NaN" in text or isinstance(exc, (OverflowError, FloatingPointError)):
        return f"the numbers overflowed or became undefined ({type(exc).__name__}: {text})"
    return f"{type(exc).__name__}: {text}"


@dataclass(frozen=True)
class MethodVerdict:
    """One method's answer for one flyer.

    Attributes
    ----------
    key, label : str
        Machine and human names of the method.
    rates : numpy.ndarray or None
        Eigenvalues or Floquet exponents [1/s]; None where the method gave no answer.
    stable : bool or None
        None: no answer.
    dominant : str
        Motion of the least stable mode.
    note : str
        Caveats.
    """

    key: str
    label: str
    rates: np.ndarray | None     # eigenvalues or Floquet exponents [1/s]
    stable: bool | None          # None: the method gave no answer
    dominant: str = ""           # motion of the least stable mode
    note: str = ""


@dataclass(frozen=True)
class StabilityReport:
    """Every stability method for one flyer side by side, and the verdict.

    Attributes
    ----------
    first_order : numpy.ndarray
        d Lambda_1 / dx at the trim state (4, 4) [SI, 1/s rows of rates].
    second_order : numpy.ndarray
        d (Lambda_1 + Lambda_2) / dx at the trim state (4, 4).
    pitch_stiffness : float
        k_theta = -second_order[q, theta] [1/s^2].
    pitch_stiffness_closed_form : float
        Seed 001 eq. 10 [1/s^2] (NaN off level hover).
    second_order_equilibrium, third_order_equilibrium : AveragedEquilibrium
        The averaged systems' equilibria (third order only when asked, else None).
    ltp : FloquetResult
        Floquet of the linear periodic system about the trim state [1/s].
    orbit : FloquetResult
        Floquet of the true periodic orbit (the trusted method) [1/s].
    frequency_ratio : float
        2 pi f / fastest |eigenvalue| of direct averaging (averaging is trusted above ~10).
    methods : tuple of MethodVerdict
        Every method's answer.
    reference_speed : float
        U_ref [m/s], the scale of "far from hover".
    where : str
        "hover" or "trim" (forward flight).
    aero : str
        "linearized" or "full": the loads of the time-periodic system.

    References
    ----------
    Taha, Hajj & Nayfeh 2014 (seed 000); Taha, Kiani, Hedrick & Greeter 2020, Sci. Robot.
    5:eabb1502 (seed 001); Taylor & Thomas 2002, J. Theor. Biol. (seed 003) for the validity of
    averaging.
    """

    first_order: np.ndarray              # d Lambda_1 / dx at hover
    second_order: np.ndarray             # d (Lambda_1 + Lambda_2) / dx at hover
    pitch_stiffness: float               # -second_order[q, theta] [1/s^2]
    pitch_stiffness_closed_form: float   # seed 001 eq. 10
    second_order_equilibrium: AveragedEquilibrium
    third_order_equilibrium: AveragedEquilibrium | None
    ltp: FloquetResult
    orbit: FloquetResult
    frequency_ratio: float               # 2 pi f / fastest |lambda| of direct averaging
    methods: tuple[MethodVerdict, ...]
    reference_speed: float = 1.0         # U_ref [m/s], the scale of "far from hover"
    where: str = "hover"                 # "hover" or "trim" (forward flight): what the systems linearize about
    aero: str = "linearized"

    @property
    def trusted(self) -> MethodVerdict:
        """The verdict of Floquet of the true periodic orbit."""
        return next(m for m in self.methods if m.key == TRUSTED)

    @property
    def disagreement(self) -> list[str]:
        """Labels of the methods whose stable/unstable answer differs from the trusted one."""
        ref = self.trusted.stable
        return [m.label for m in self.methods if m.stable is not None and ref is not None and m.stable != ref]

    def verdict_text(self) -> str:
        """The verdict in one paragraph: the trusted answer, which methods agree, the caveats."""
        t = self.trusted
        ratio = (f" The flapping frequency is {self.frequency_ratio:.1f} x the fastest averaged body mode"
                 + (" (below 10: averaging is not to be trusted here)." if self.frequency_ratio < 10 else "."))
        if t.stable is None:
            answers = "; ".join(f"{m.label}: {_answer(m)}" for m in self.methods if m.key != TRUSTED)
            return f"Floquet of the true periodic orbit gave no answer ({t.note}). The others say: {answers}.{ratio}"
        lead = float(np.max(t.rates.real))
        head = (f"{'stable' if t.stable else 'UNSTABLE'} by Floquet of the true periodic orbit "
                f"(largest exponent {lead:+.3g} 1/s, {'time to half' if t.stable else 'time to double'} "
                f"{math.log(2) / abs(lead):.3g} s" + (f", {t.dominant}" if t.dominant else "") + ")")
        if self.orbit_caveat:
            head += f"; caveat: {self.orbit_caveat}"
        others = self.disagreement
        same = [f"{m.label} ({_answer(m)})" for m in self.methods
                if m.key != TRUSTED and m.stable is not None and m.label not in others]
        if not others:
            tail = "; every method gives the same stable/unstable answer"
        else:
            tail = "; it disagrees with " + ", ".join(f"{m.label} ({_answer(m)})" for m in self.methods
                                                     if m.label in others)
            if same:
                tail += "; same stable/unstable answer from " + ", ".join(same)
        return head + tail + "." + ratio

    @property
    def orbit_caveat(self) -> str:
        """Why the orbit may not be the hover the loads were linearized about (empty if it is)."""
        o = self.orbit
        if o.mean is None or self.trusted.stable is None:
            return ""
        speed = float(np.hypot(o.mean[0], o.mean[1]))
        tilt = math.degrees(max(abs(o.mean[3]), 0.5 * o.peak_to_peak[3]))
        if speed <= ORBIT_SPEED_LIMIT * self.reference_speed and tilt <= ORBIT_TILT_LIMIT_DEG:
            return ""
        state = "hover" if self.where == "hover" else "the trim state"
        head = (f"the orbit is far from {state} (mean speed {speed:.3g} m/s, pitch up to {tilt:.3g} deg"
                + (" from the trim state" if self.where != "hover" else "") + ")")
        if self.aero == "full":
            return head + ": the averaged and about-trim analyses linearize at a state the body does not keep"
        return head + f", outside the loads linearized at {state}; analyse with the full loads (--aero full)"


def _answer(m: MethodVerdict) -> str:
    if m.stable is None:
        return "no answer"
    lead = float(np.max(m.rates.real))
    return f"{'stable' if m.stable else 'unstable'}, leading rate {lead:+.3g} 1/s"


def pitch_stiffness_closed_form(model, grid, theta0: float = 0.0, seconds: float = 1.0, G=None) -> float:
    """The vibrational pitch stiffness in closed form (seed 001 eqs 9-10).

    k_theta = (g / 2T) int_0^T [M_Vx(t) t - int_0^t M_Vx] dt, M_Vx = M_u cos theta0 + M_w sin theta0,
    with the time origin of the flyer's kinematics.

    Parameters
    ----------
    model : LoadModel or Flyer
        The loads (a flyer stands for its own model).
    grid : CycleGrid
        Nodes over one period of a system's time.
    theta0 : float
        Body pitch [rad].
    seconds : float
        Seconds per unit of the grid's time (1 for physical time, the period for phase time).
    G : numpy.ndarray, optional
        G(t) (N, 3, 3) of the model on the grid's nodes, if already computed.

    Returns
    -------
    float
        k_theta [1/s^2].

    References
    ----------
    Taha, Kiani, Hedrick & Greeter 2020, Sci. Robot. 5:eabb1502 (seed 001), eqs 9-10.
    """
    model = as_load_model(model)
    if G is None:
        _, G = derivative_series(model, grid.t * seconds)
    m_vx = G[:, 2, 0] * math.cos(theta0) + G[:, 2, 1] * math.sin(theta0)
    return 0.5 * model.flyer.environment.gravity * seconds * float(grid.mean(m_vx * grid.t - grid.cumulative(m_vx)))


def sorted_rates(values) -> np.ndarray:
    """Eigenvalues or exponents (..., n) ordered by decreasing real part (then imaginary)."""
    values = np.asarray(values)
    order = np.lexsort((-values.imag, -values.real), axis=-1)
    return np.take_along_axis(values, order, axis=-1)


def stability_flag(rates) -> np.ndarray:
    """1 if every real part is below -NEUTRAL_TOL times the largest |rate| (the 'stable' of
    analysis.modes), else 0; rates (..., n)."""
    rates = np.asarray(rates)
    scale = np.abs(rates).max(axis=-1)
    return np.where(np.all(rates.real < -NEUTRAL_TOL * scale[..., None], axis=-1), 1, 0).astype("i1")


@dataclass(frozen=True)
class StabilityOptions:
    """level: 'averaged' (derivatives and direct averaging) or 'full' (every method); aero: the
    loads of the time-periodic system, 'linearized' at the trim state or 'full'; steps: RK4 steps
    per period the Floquet analyses start from (doubled until converged); third_order: add
    third-order averaging at its equilibrium; equilibrium: search the second-order averaged
    equilibrium (a damped Newton per member)."""

    level: str = "full"
    aero: str = "linearized"
    steps: int = STEPS_PER_PERIOD
    third_order: bool = False
    equilibrium: bool = True

    def __post_init__(self):
        if self.level not in LEVELS:
            raise InputError("level", self.level, f"allowed: {', '.join(LEVELS)}")
        check_floquet_steps(self.steps)


def check_floquet_steps(steps) -> int:
    """RK4 steps per period for the Floquet analyses: an even integer (the N / 2 check) in
    [20, MAX_STEPS]; InputError naming ``steps`` otherwise."""
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps % 2 or not 20 <= steps <= MAX_STEPS:
        raise InputError("steps", steps, f"allowed: an even integer in [20, {MAX_STEPS}] (the Floquet analyses also "
                         "integrate half the steps, to check convergence)")
    return int(steps)


@dataclass(frozen=True)
class MethodColumn:
    """One method's answer for every member: rates (B, n) [1/s] (NaN where none), stable (B,)
    1 / 0 / -1 (no answer), a note per member, and ``motion(b)``, the plain-words name of
    member b's least stable motion (named when a report asks: studies do not need it)."""

    key: str
    label: str
    rates: np.ndarray
    stable: np.ndarray
    note: np.ndarray
    motion: Callable[[int], str] = field(default=lambda b: "", repr=False, compare=False)

    def verdict(self, b: int) -> MethodVerdict:
        if self.stable[b] < 0:
            return MethodVerdict(self.key, self.label, None, None, note=str(self.note[b]))
        return MethodVerdict(self.key, self.label, self.rates[b], bool(self.stable[b]), self.motion(b),
                             str(self.note[b]))


@dataclass(frozen=True)
class StabilityBatch:
    """Every method for B flyers (module docstring); arrays have the batch axis first. The
    second-order, equilibrium and Floquet fields are None at level 'averaged'."""

    models: tuple
    options: StabilityOptions
    derivatives: tuple[StabilityDerivatives, ...]
    first_order: np.ndarray               # (B, 4, 4) direct averaging: the averaged derivatives' matrix
    frequency_ratio: np.ndarray           # (B,) 2 pi f / fastest |eigenvalue| of direct averaging
    methods: tuple[MethodColumn, ...]
    second_order: np.ndarray | None = None            # (B, 4, 4) d(Lambda_1 + Lambda_2)/dx at the trim state
    second_order_equilibria: tuple | None = None      # AveragedEquilibrium per member
    third_order_equilibria: tuple | None = None
    ltp: FloquetResult | None = None      # batched, in the system's phase time
    orbit: FloquetResult | None = None
    time_scale: np.ndarray | None = None  # (B,) periods [s]
    grid: object = None                   # the system's cycle grid (phase time)
    grid_G: np.ndarray | None = None      # (B, N, 3, 3) G(t) on the grid's nodes

    def column(self, key: str) -> MethodColumn:
        return next(m for m in self.methods if m.key == key)

    @property
    def pitch_stiffness(self) -> np.ndarray:
        """k_theta = -(Lambda_1 + Lambda_2)[q, theta] (B,) [1/s^2]."""
        return -self.second_order[:, 2, 3]

    def pitch_stiffness_closed_form(self, b: int) -> float:
        """Seed 001 eq. 10 for member b [1/s^2] on the system's grid (NaN off level hover, where it
        does not apply: it takes V_x from u and w at theta0 = 0)."""
        f = self.models[b].flyer
        if not f.flight.hover or f.flight.body_angle:
            return math.nan
        return pitch_stiffness_closed_form(self.models[b], self.grid, seconds=float(self.time_scale[b]),
                                           G=None if self.grid_G is None else self.grid_G[b])

    @property
    def disagreeing(self) -> np.ndarray:
        """(B,) how many of the other methods' stable/unstable answers differ from the trusted one."""
        ref = self.column(TRUSTED).stable
        return sum(((ref >= 0) & (m.stable >= 0) & (m.stable != ref)).astype("i1")
                   for m in self.methods if m.key != TRUSTED)

    def report(self, b: int = 0) -> StabilityReport:
        """Member b as the single-flyer StabilityReport (times in seconds)."""
        if self.ltp is None:
            raise ValueError("the report needs level 'full'")
        flyer = self.models[b].flyer
        T = float(self.time_scale[b])
        eq3 = self.third_order_equilibria[b] if self.third_order_equilibria is not None else None
        eq2 = self.second_order_equilibria[b] if self.second_order_equilibria is not None else None
        return StabilityReport(self.first_order[b], self.second_order[b], float(self.pitch_stiffness[b]),
                               self.pitch_stiffness_closed_form(b), eq2, eq3, self.ltp.member(b, T),
                               self.orbit.member(b, T), float(self.frequency_ratio[b]),
                               tuple(m.verdict(b) for m in self.methods), flyer.reference_speed(),
                               "hover" if flyer.flight.hover else "trim", self.options.aero)


def stability_report(model, *, third_order: bool = False, steps: int = STEPS_PER_PERIOD,
                     aero: str = "linearized") -> StabilityReport:
    """Every stability method for one trimmed flyer (a batch of one of `evaluate_stability`).

    Parameters
    ----------
    model : LoadModel or Flyer
        The trimmed flyer's loads (a flyer stands for its own model).
    third_order : bool
        Add third-order averaging at its equilibrium.
    steps : int
        RK4 steps per period the Floquet analyses start with (they double until converged).
    aero : {"linearized", "full"}
        The time-periodic system's loads: linearized at the trim state (seed 001 eq. 8) or full.

    Returns
    -------
    StabilityReport

    Raises
    ------
    InputError
        For invalid options.
    """
    options = StabilityOptions(aero=aero, steps=steps, third_order=third_order)
    return evaluate_stability([model], options).report(0)


def evaluate_stability(models, options: StabilityOptions = StabilityOptions(), series=None) -> StabilityBatch:
    """Every stability method for B trimmed flyers at once, as array code over the batch.

    Parameters
    ----------
    models : sequence of LoadModel or Flyer
        Members sharing their breakpoint phases.
    options : StabilityOptions
        Level, loads, steps, third order, equilibrium search.
    series : sequence, optional
        Per member, (g0, G) on its cycle quadrature already computed (TrimResult.series of
        ``trim_batch(..., linearize=True)``), or None where it is to be computed.

    Returns
    -------
    StabilityBatch
        Batch axis first; ``report(b)`` is member b's StabilityReport.

    Raises
    ------
    InputError
        If the members' breakpoint phases differ.
    """
    models = tuple(as_load_model(m) for m in models)
    flyers = [m.flyer for m in models]
    phases = shared_breakpoint_phases(flyers)          # one quadrature and one phase grid for every member
    needs_tables = options.level != "averaged" and options.aero == "linearized"   # the integrators' load tables
    derivs, quadrature, tables = _derivatives_and_series(
        models, load_table_grid(1.0, phases).t if needs_tables else None, series)
    A1 = np.stack([averaged_matrix(d) for d in derivs])
    where = "hover" if all(f.flight.hover for f in flyers) else "trim"
    scales = np.array([_scales(f) for f in flyers])
    direct = _matrix_column("direct_averaging", f"direct averaging at {where}", A1, scales)
    freq = np.array([f.kinematics.frequency for f in flyers])
    ratio = 2 * math.pi * freq / np.abs(direct.rates).max(axis=1)
    if options.level == "averaged":
        return StabilityBatch(models, options, derivs, A1, ratio, (direct,))
    grid = CycleGrid.build(1.0, phases, 24, 2)                  # the system's cycle_grid()
    phase = quadrature[0]
    if not options.third_order and phase.shape == grid.t.shape and np.max(np.abs(phase - grid.t)) <= SAME_NODES:
        series = quadrature[1:]        # the derivatives' own quadrature is this grid: its g0, G serve
        # (not for third order: its nested central differences amplify the 1e-16 node shift to ~1e-6)
    else:
        series = batch_derivative_series(models, grid.t)      # shared by the system and k_theta's closed form
    system = hover_batch_system(models, options.aero, series=(grid.t,) + series, table_series=tables)
    T = np.asarray(system.time_scale, dtype=float)
    at_trim = averaging_terms(system, np.zeros((len(models), 4)), grid)      # also the equilibrium's start
    A12 = at_trim.jacobian(2) / T[:, None, None]
    columns = [direct, _matrix_column("second_order_hover", f"second-order averaging at {where}", A12, scales)]
    eq2 = eq3 = None
    if options.equilibrium:
        eq2 = averaged_equilibrium(system, 2, grid=grid, start=at_trim)
        columns.append(_equilibrium_column("second_order_equilibrium", "second-order averaging at its equilibrium",
                                           eq2, scales))
    if options.third_order:
        eq3 = averaged_equilibrium(system, 3, grid=grid)
        columns.append(_equilibrium_column("third_order_equilibrium", "third-order averaging at its equilibrium",
                                           eq3, scales))
    ltp = linear_floquet(system, steps=options.steps)
    orbit = nearest_orbits(models, system, options, scales)
    columns.append(_floquet_column("floquet_ltp_hover", f"Floquet, linear periodic system about {where}", ltp, T,
                                   scales))
    columns.append(_floquet_column(TRUSTED, "Floquet of the true periodic orbit", orbit, T, scales))
    return StabilityBatch(models, options, derivs, A1, ratio, tuple(columns), A12, eq2, eq3, ltp, orbit, T, grid,
                          series[1])


SAME_NODES = 1e-14     # phases closer than this: the derivatives' quadrature and the system's grid coincide


def _derivatives(models) -> tuple[StabilityDerivatives, ...]:
    """G(t), g0(t) of every member on its cycle quadrature (the members share its phases)."""
    return _derivatives_and_series(models)[0]


def _derivatives_and_series(models, extra=None, given=None):
    """(_derivatives, (phases (nt,), g0 (B, nt, 3), G (B, nt, 3, 3)), extra series): the series on
    the quadrature as well, which the time-periodic system reuses where its grid has the same nodes
    (the hover quadrature and the system's 24-node grid agree to round-off), and (g0, G) at the
    ``extra`` phases (None: none), from the same call of the load model. ``given``: per member,
    its (g0, G) on the quadrature already computed, or None (evaluate_stability)."""
    t0, w = models[0].flyer.kinematics.cycle_quadrature()
    phase = t0 / models[0].flyer.kinematics.period
    nq = len(phase)
    if given is not None and extra is None and all(v is not None for v in given):
        g0, G = np.stack([v[0] for v in given]), np.stack([v[1] for v in given])
        # each on its member's own quadrature (trim_batch): its own nodes and weights, as one
        # flyer's complex_step_derivatives (the phases agree with the first member's to round-off)
        derivs = tuple(StabilityDerivatives(m.flyer, *m.flyer.kinematics.cycle_quadrature(), g0[b], G[b])
                       for b, m in enumerate(models))
        return derivs, (phase, g0, G), None
    g0, G = batch_derivative_series(models, phase if extra is None else np.concatenate([phase, extra]))
    rest = None if extra is None else (g0[:, nq:], G[:, nq:])
    g0, G = g0[:, :nq], G[:, :nq]
    derivs = tuple(StabilityDerivatives(m.flyer, phase * m.flyer.kinematics.period, w, g0[b], G[b])
                   for b, m in enumerate(models))
    return derivs, (phase, g0, G), rest


def _scales(flyer) -> list[float]:
    U = flyer.reference_speed()
    return [U, U, U / flyer.wing.mean_chord, 1.0]


def _matrix_column(key, label, A, scales) -> MethodColumn:
    lam = sorted_rates(np.linalg.eigvals(A))
    stable = stability_flag(lam)

    def motion(b):          # the least stable mode's motion, for an unstable member
        return "" if stable[b] else modes(A[b], STATE_NAMES, scales[b])[0].motion
    return MethodColumn(key, label, lam, stable, np.full(len(A), "", dtype=object), motion)


def _equilibrium_column(key, label, equilibria, scales) -> MethodColumn:
    found = np.array([e.converged for e in equilibria])
    col = _matrix_column(key, label, np.stack([e.jacobian for e in equilibria]), scales)
    rates = np.where(found[:, None], col.rates, np.nan)
    return MethodColumn(key, label, rates, np.where(found, col.stable, -1).astype("i1"),
                        np.array([e.note for e in equilibria], dtype=object), col.motion)


def _answered(result: FloquetResult) -> np.ndarray:
    """Members with an answer: shooting that did not converge, or an integration that overflowed,
    gives none."""
    return np.array([bool(c) or not str(n).startswith(("shooting", "overflow"))
                     for c, n in zip(result.converged, result.note)])


def _floquet_column(key, label, result: FloquetResult, T, scales) -> MethodColumn:
    answered = _answered(result)
    rates = np.where(answered[:, None], sorted_rates(scale_rates(result.exponents, T[:, None])), np.nan)
    stable = np.where(answered, result.stable, -1).astype("i1")

    def motion(b):          # the leading multiplier's eigenvector, named
        lam, vec = np.linalg.eig(result.monodromy[b])
        return name_vector(vec[:, int(np.argmax(np.abs(lam)))], STATE_NAMES, scales[b])
    return MethodColumn(key, label, rates, stable, np.asarray(result.note, dtype=object), motion)


def _distance(orbit: FloquetResult, scales) -> np.ndarray:
    """(B,) how far each orbit's cycle mean lies from the trim state, in the analysis scales (inf:
    no orbit)."""
    d = np.max(np.abs(orbit.mean) / np.asarray(scales), axis=1)
    return np.where(_answered(orbit) & np.isfinite(d), d, math.inf)


DAMPED_NOTE = "found by damped Newton (plain Newton landed farther from the trim state)"


def orbit_attempts(own) -> tuple:
    """After plain Newton on the system's own segments ``own``: the further (segments, damped)
    attempts for members whose orbit lies far from the trim state: damped Newton on ``own``, then
    plain and damped Newton on the other segmentation (SEGMENTS after every RK4 step, every RK4
    step after any count). Where the first attempt lands far, one flyer (every step) and a study's
    batch (SEGMENTS) thus choose among the same four orbits; where it lands near, that orbit is
    kept, and the two could differ only where two orbits lie within the limits of the trim state."""
    other = SEGMENTS if own == EVERY_STEP else EVERY_STEP
    return ((own, True), (other, False), (other, True))


def nearest_orbits(models, system, options: StabilityOptions, scales) -> FloquetResult:
    """The periodic orbits (a batched FloquetResult) nearest the trim state that Newton shooting
    finds from it. Plain Newton on the segments of ``system`` (the hover batch of ``models``) first;
    members where it fails or lands far from the trim (more than ORBIT_SPEED_LIMIT of U_ref or
    ORBIT_TILT_LIMIT_DEG in pitch, as in forward flight, where the forcing can pull Newton towards
    a distant orbit) are shot again by the further `orbit_attempts` (damped Newton, and both on
    the other segmentation, whose iterates run differently), keeping the orbit nearer the trim
    state each time (with the full loads the other segmentation is every RK4 step)."""
    limit = min(ORBIT_SPEED_LIMIT, math.radians(ORBIT_TILT_LIMIT_DEG))
    orbit = periodic_orbit(system, steps=options.steps)
    for segments, damped in orbit_attempts(system.segments):
        far = np.flatnonzero(_distance(orbit, scales) > limit)
        if not far.size:
            return orbit
        sub = hover_batch_system([models[i] for i in far], options.aero)
        other = periodic_orbit(sub, steps=options.steps, segments=segments, damped=damped)
        nearer = np.flatnonzero(_distance(other, scales[far]) < _distance(orbit, scales)[far])
        if nearer.size:
            orbit = orbit.with_members(far[nearer], _members(other, nearer), DAMPED_NOTE if damped else "")
    return _explain_failures(models, orbit, system, options)


FOLD_EXPONENT_FRACTION = 0.02   # an exponent below this fraction of the largest |exponent|: near a multiplier of 1


def _explain_failures(models, orbit: FloquetResult, system, options: StabilityOptions) -> FloquetResult:
    """Members whose shooting gave no orbit (plain and damped Newton): say why where it can be
    seen, and what the full loads give. Newton's last iterate with a Floquet exponent near zero (a
    multiplier near 1) is where its iterates run when no orbit lies near the start: towards a fold
    of the orbit family, where the orbit ceases to exist. For a single flyer (a report, not a
    parameter study, which would pay for it per member) with the loads linearized at the trim
    state the orbit is also shot with the full loads, which the note reports (the table keeps "no
    answer" for the form asked for)."""
    failed = np.flatnonzero(~_answered(orbit))
    if not failed.size:
        return orbit
    notes = np.array(orbit.note, dtype=object).copy()
    T = np.broadcast_to(np.asarray(system.time_scale, dtype=float), (len(models),))
    for b in failed:
        lam = np.asarray(scale_rates(orbit.exponents[b], T[b]))
        if np.all(np.isfinite(lam)) and lam.size:
            small = lam[np.argmin(np.abs(lam.real))]
            if abs(small.real) < FOLD_EXPONENT_FRACTION * np.max(np.abs(lam.real)):
                notes[b] += (f"; at Newton's last iterate one Floquet exponent is {small.real:+.3g} 1/s "
                             f"({100 * abs(small.real) / np.max(np.abs(lam.real)):.2g} % of the largest): the "
                             "iterates run towards a fold of the orbit family (a multiplier of 1), where the orbit "
                             "ceases to exist: the sign that no orbit lies near the start with these loads")
    if options.aero == "linearized" and len(models) == 1:
        try:
            full = periodic_orbit(hover_batch_system([models[i] for i in failed], "full"), steps=options.steps)
        except NUMERICAL_FAILURES:
            full = None
        if full is not None:
            ok = _answered(full)
            for k, b in enumerate(failed):
                if ok[k] and full.converged[k]:
                    lam = sorted_rates(scale_rates(full.exponents[k], T[b]))
                    m = full.mean[k]
                    notes[b] += ("; with the full loads (--aero full) the orbit exists: Floquet exponents "
                                 + ", ".join(f"{z.real:+.4g}" + (f" {z.imag:+.3g}i" if abs(z.imag) > 1e-9 else "")
                                             for z in lam)
                                 + f" 1/s, mean u {m[0]:+.3g} m/s, w {m[1]:+.3g} m/s, theta "
                                 f"{math.degrees(m[3]):+.3g} deg from the trim state")
                else:
                    notes[b] += "; the full loads (--aero full) give no orbit either"
    return replace(orbit, note=notes)


def _members(result: FloquetResult, idx) -> FloquetResult:
    """Members idx of a batched result, as a batch."""
    fields = {k: np.asarray(getattr(result, k))[idx] for k in ("monodromy", "multipliers", "exponents", "steps",
                                                               "converged", "change", "state0", "mean",
                                                               "peak_to_peak", "note")}
    return replace(result, **fields)
