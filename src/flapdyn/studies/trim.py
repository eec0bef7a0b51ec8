"""Hover trim (balance) of the cycle-averaged loads, seed 000 Sec. III.B.

SFTC, symmetric flapping trim configuration: x_h = 0, no stroke offset, equal pitch on both
half-strokes, so mean X and mean M vanish by symmetry and one variable (alpha, amplitude or
frequency) sets mean lift = weight. AFTC, asymmetric flapping trim configuration: three of
{alpha_d, alpha_u, amplitude, offset, frequency} solve mean X = 0, mean Z = -m g, mean M = 0.

The mean loads come from the load model itself (not from a closed form), so any waveform, pitch
law and load model (aero/loads.py) trims; the closed forms of seed 000 are tests. Every entry
point takes a load model, or a flyer for the model its file names; the result carries the model
bound to the trimmed flyer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import brentq, least_squares, minimize_scalar

from flapdyn.aero.linearization import batch_derivative_series_at, per_unit
from flapdyn.aero.loads import LoadModel, stack_loads
from flapdyn.aero.registry import as_load_model
from flapdyn.errors import InputError
from flapdyn.models.flyer import DEFAULT_TRIM_VARIABLES, Flyer
from flapdyn.models.flyer_schema import MIN_FREQUENCY
from flapdyn.models.kinematics import PiecewisePitch
from flapdyn.numerics.allocator import freed_memory_kept

TRIM_METHODS = ("sftc", "aftc", "none")
SFTC_VARIABLES = ("alpha", "amplitude", "frequency")
AFTC_VARIABLES = ("alpha_d", "alpha_u", "amplitude", "offset", "frequency", "body_angle", "stroke_plane")
ANGLE_VARIABLES = {"alpha", "alpha_d", "alpha_u", "amplitude", "offset", "body_angle", "stroke_plane"}
# trim variable -> (low, high) it is searched in; the frequency from twice the flyer files' lowest
# (the SFTC frequency trim brackets f = guess / 2 .. 2 guess)
BOUNDS = {"alpha": (1e-6, math.pi / 2), "alpha_d": (0.0, math.pi / 2), "alpha_u": (0.0, math.pi / 2),
          "amplitude": (1e-4, math.radians(179.9)), "offset": (-math.pi / 2, math.pi / 2),
          "frequency": (2 * MIN_FREQUENCY, 1e4), "body_angle": (math.radians(-80.0), math.radians(80.0)),
          "stroke_plane": (math.radians(-80.0), math.radians(170.0))}
NO_LIFT = 1e-9       # mean lift below this fraction of the weight counts as none
GUESS_TOL = 1e-13    # batched trim: a scaling-law guess whose lift is this close to the weight is the root
BALANCE_TOL = 1e-9   # |mean X|/W, |mean Z + W|/W and |mean M|/(W R) below this count as balanced


@dataclass(frozen=True)
class TrimResult:
    """Outcome of a trim (:func:`trim`).

    Attributes
    ----------
    flyer : Flyer
        The trimmed flyer (the solved variables written in).
    method : str
        ``"sftc"``, ``"aftc"`` or ``"none"``.
    solved_for : tuple of str
        The trim variables solved for (see :func:`get_variable`).
    values : dict
        Solved variable -> value [SI: rad, Hz]; empty for a failed SFTC trim and for ``"none"``.
    mean_loads : tuple of float
        Cycle-mean (X, Z, M) at the trim state [N, N, N m], body axes.
    residual : tuple of float
        (forward force / W, (W - up force) / W, M / (W R)) [-] (:func:`balance_residual`).
    success : bool
        Whether the loads balanced (every |residual| below BALANCE_TOL = 1e-9) with no variable on
        a bound.
    reason : str
        Why the trim failed (or why it is not balanced), in plain words; "" on success.
    sensitivity : dict
        ``{"per_percent_air_density": {variable: change}}``: the change of each solved variable for
        +1 % air density [deg for angles, Hz for the frequency]; large values flag the
        ill-conditioned trim near alpha = 45 deg. Empty when not computed.
    info : dict
        For a failed trim: ``shortfall`` (1 - largest mean lift / W) [-] and ``minimum_frequency``
        [Hz] where known.
    initial : dict
        The solved variables' values before the trim [SI].
    model : LoadModel or None
        The load model, bound to the trimmed flyer.
    series : tuple or None
        (g0 (nt, 3), G (nt, 3, 3)) of the load model at the trim state on the flyer's cycle
        quadrature (aero.linearization.derivative_series), where :func:`trim_batch` computed them
        with the trim (``linearize=True``); None otherwise.
    """

    flyer: Flyer
    method: str
    solved_for: tuple[str, ...]
    values: dict
    mean_loads: tuple[float, float, float]
    residual: tuple[float, float, float]
    success: bool
    reason: str = ""
    sensitivity: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)     # for a failed trim: shortfall, minimum_frequency
    initial: dict = field(default_factory=dict)  # the solved variables' values before the trim (SI)
    model: LoadModel | None = None               # the load model, bound to the trimmed flyer
    series: tuple | None = field(default=None, repr=False, compare=False)   # (g0, G) on the cycle quadrature

    @property
    def lift_to_weight(self) -> float:
        """The upward (earth-vertical) cycle-mean force over the weight."""
        return earth_components(self.flyer, *self.mean_loads[:2])[1] / self.flyer.weight

    def warnings(self) -> list[str]:
        """Physical caveats of the trimmed kinematics."""
        stroke = self.flyer.kinematics.stroke
        reach = math.degrees(abs(stroke.offset) + stroke.amplitude)
        if reach > 90.0:
            return [f"the stroke reaches {reach:.1f} deg from the lateral axis: beyond 90 deg the two wings cross, "
                    "which the load models do not represent"]
        return []

    def display_values(self, which: str = "values") -> dict:
        """Solved (or starting) values in display units.

        Parameters
        ----------
        which : {"values", "initial"}
            Which field to show.

        Returns
        -------
        dict
            Variable -> value [deg for angles, Hz for the frequency].
        """
        return {k: _display(k, v) for k, v in getattr(self, which).items()}


def mean_loads(model, nodes_per_segment: int = 24) -> tuple[float, float, float]:
    """Cycle means of X, Z and M of a load model at the trim state.

    The trim state is chi = 0 at hover, the free stream in forward flight
    (:meth:`Flyer.trim_state`).

    Parameters
    ----------
    model : LoadModel or Flyer
        A load model, or a flyer (its file's model).
    nodes_per_segment : int
        Gauss nodes per smooth segment of the cycle (:meth:`Kinematics.cycle_quadrature`).

    Returns
    -------
    tuple of float
        (mean X [N], mean Z [N], mean M [N m]) in body axes.
    """
    model = as_load_model(model)
    flyer = model.flyer
    t, w = flyer.kinematics.cycle_quadrature(nodes_per_segment)
    loads = model.loads(flyer.trim_state(), t)
    return tuple(float(np.dot(w, x)) for x in loads)


def earth_components(flyer: Flyer, X, Z):
    """Forward and up components of a body-axes force with the body at its trim angle.

    Parameters
    ----------
    flyer : Flyer
        The flyer (its ``flight.body_angle`` chi [rad] above the horizontal).
    X, Z : float or array_like
        Body-axes force components [N] (x forward, z down).

    Returns
    -------
    tuple
        (forward, up) force components [N] in earth axes.
    """
    chi = flyer.flight.body_angle
    if chi == 0.0:
        return X, -Z
    return X * math.cos(chi) + Z * math.sin(chi), X * math.sin(chi) - Z * math.cos(chi)


def balance_residual(flyer: Flyer, loads) -> tuple[float, float, float]:
    """Residual of the force and moment balance, zero when the cycle-mean loads balance the weight.

    At level hover it is (mean X / W, (mean Z + W) / W, mean M / (W R)).

    Parameters
    ----------
    flyer : Flyer
        The flyer (weight W [N], wing length R [m], body angle).
    loads : tuple of float
        Cycle-mean (X, Z, M) [N, N, N m] in body axes.

    Returns
    -------
    tuple of float
        (forward force / W, (W - up force) / W, M / (W R)) [-].
    """
    X, Z, M = loads
    W = flyer.weight
    forward, up = earth_components(flyer, X, Z)
    return forward / W, (W - up) / W, M / (W * flyer.wing.length)


BLOCK = 32   # flyers per array call of the batched mean loads where freed memory is kept (fastest of 8, 16, 32)
BLOCK_ADAPTIVE = 16    # and with glibc's adaptive malloc thresholds (numerics.allocator)


def batch_mean_loads(models, nodes_per_segment: int = 24, quadrature=None) -> np.ndarray:
    """:func:`mean_loads` of many load models (or flyers) at once.

    Flyers that share their quadrature phases are computed together (array code over blocks of
    the batch).

    Parameters
    ----------
    models : sequence of LoadModel or Flyer
        The models (a flyer stands for its file's model).
    nodes_per_segment : int
        Gauss nodes per smooth segment of the cycle.
    quadrature : tuple of numpy.ndarray, optional
        (phase [-], weights [-]) when the caller knows that every flyer has this one.

    Returns
    -------
    numpy.ndarray
        Shape (B, 3): mean X, Z [N] and M [N m] of each model.
    """
    models = [as_load_model(m) for m in models]
    flyers = [m.flyer for m in models]
    out = np.empty((len(flyers), 3))
    groups: dict = {}
    if quadrature is not None:
        groups[b""] = (*quadrature, list(range(len(flyers))))
    else:
        for i, f in enumerate(flyers):
            t, w = f.kinematics.cycle_quadrature(nodes_per_segment)
            phase = t / f.kinematics.period
            groups.setdefault(phase.round(9).tobytes(), (phase, w, []))[2].append(i)
    size = BLOCK if freed_memory_kept() else BLOCK_ADAPTIVE
    for phase, w, members in groups.values():
        for j in range(0, len(members), size):
            idx = members[j:j + size]
            loads = stack_loads([models[i] for i in idx]).loads(np.stack([flyers[i].trim_state() for i in idx]), phase)
            out[idx] = np.stack(loads, axis=1) @ w
    return out


# trim variable -> the flyer-file fields that hold it (display units: deg, Hz)
TRIM_FIELDS = {"alpha": ("kinematics.pitch.downstroke_deg", "kinematics.pitch.upstroke_deg"),
               "alpha_d": ("kinematics.pitch.downstroke_deg",), "alpha_u": ("kinematics.pitch.upstroke_deg",),
               "amplitude": ("kinematics.stroke.amplitude_deg",), "offset": ("kinematics.stroke.offset_deg",),
               "frequency": ("kinematics.frequency",), "body_angle": ("flight.body_angle_deg",),
               "stroke_plane": ("flight.stroke_plane_deg",)}


def trimmed_values(values: dict, result: "TrimResult") -> dict:
    """Flat dotted flyer-file values with the solved trim variables written in.

    Parameters
    ----------
    values : dict
        Flat dotted flyer-file values (SI, ``*_deg`` in degrees).
    result : TrimResult
        The trim.

    Returns
    -------
    dict
        The values of the trimmed flyer's file (angles in degrees, frequency in Hz).
    """
    out = dict(values)
    for name, value in result.display_values().items():
        for key in TRIM_FIELDS[name]:
            out[key] = value
    return out


def get_variable(flyer: Flyer, name: str) -> float:
    """The current value of a trim variable of a flyer.

    Parameters
    ----------
    flyer : Flyer
        The flyer.
    name : str
        One of ``alpha``, ``alpha_d``, ``alpha_u`` (piecewise pitch law only), ``amplitude``,
        ``offset``, ``frequency``, ``body_angle``, ``stroke_plane``.

    Returns
    -------
    float
        The value [rad, or Hz for the frequency].

    Raises
    ------
    InputError
        Naming ``analysis.trim_for`` for an unknown variable, or a pitch angle of a law that is not
        piecewise.
    """
    k = flyer.kinematics
    if name in ("alpha", "alpha_d", "alpha_u"):
        if not isinstance(k.pitch, PiecewisePitch):
            raise InputError("analysis.trim_for", name, "trimming a pitch angle needs the piecewise pitch law")
        return k.pitch.upstroke if name == "alpha_u" else k.pitch.downstroke
    if name == "amplitude":
        return k.stroke.amplitude
    if name == "offset":
        return k.stroke.offset
    if name == "frequency":
        return k.frequency
    if name == "body_angle":
        return flyer.flight.body_angle
    if name == "stroke_plane":
        return flyer.flight.stroke_plane_angle
    raise InputError("analysis.trim_for", name, f"allowed: {', '.join(sorted(set(SFTC_VARIABLES + AFTC_VARIABLES)))}")


def set_variable(flyer: Flyer, name: str, value: float) -> Flyer:
    """A copy of the flyer with one trim variable set.

    Parameters
    ----------
    flyer : Flyer
        The flyer.
    name : str
        Trim variable (as :func:`get_variable`; ``alpha`` sets both half-strokes).
    value : float
        New value [rad, or Hz for the frequency].

    Returns
    -------
    Flyer
        The new flyer.

    Raises
    ------
    InputError
        For an unknown variable or a value outside the schema's range.
    """
    k = flyer.kinematics
    if name in ("alpha", "alpha_d", "alpha_u"):
        get_variable(flyer, name)
        pitch = k.pitch
        if name == "alpha":
            pitch = replace(pitch, downstroke=value, upstroke=value)
        elif name == "alpha_d":
            pitch = replace(pitch, downstroke=value)
        else:
            pitch = replace(pitch, upstroke=value)
        return flyer.with_pitch(pitch)
    if name == "amplitude":
        return flyer.replace(kinematics=replace(k, stroke=k.stroke.with_amplitude(value)))
    if name == "offset":
        return flyer.replace(kinematics=replace(k, stroke=k.stroke.with_offset(value)))
    if name == "frequency":
        return flyer.replace(kinematics=replace(k, frequency=value))
    if name == "body_angle":
        return flyer.replace(flight=replace(flyer.flight, body_angle=value))
    if name == "stroke_plane":
        return flyer.replace(flight=replace(flyer.flight, stroke_plane_angle=value))
    get_variable(flyer, name)   # raises InputError naming the allowed variables


def _residual(model: LoadModel) -> tuple[tuple, tuple]:
    loads = mean_loads(model)
    return loads, balance_residual(model.flyer, loads)


def _with(model: LoadModel, name: str, value: float) -> LoadModel:
    """The model bound to its flyer with one trim variable set."""
    return model.for_flyer(set_variable(model.flyer, name, value))


def trim(subject, method: str | None = None, solve_for=None, *, sensitivity: bool = True) -> TrimResult:
    """Trim a flyer at its flight condition: the cycle-mean loads at the trim state balance the weight.

    Hover, or forward flight at ``flight.speed``; the balance is in earth axes with the body at
    ``flight.body_angle``. SFTC (symmetric flapping, x_h = 0) solves one variable for mean lift =
    weight; AFTC solves three variables for mean X = 0, mean Z = -m g, mean M = 0 (seed 000
    Sec. III.B). The mean loads come from the load model itself, so any waveform, pitch law and
    model trims.

    Parameters
    ----------
    subject : LoadModel or Flyer
        A load model (trimmed at its flyer), or a flyer (its file's model).
    method : {"sftc", "aftc", "none"}, optional
        Trim method; default the flyer file's ``analysis.trim``. ``"none"`` only evaluates the
        balance.
    solve_for : str or sequence of str, optional
        Variable name(s), comma-separated or a sequence: one of ``alpha``, ``amplitude``,
        ``frequency`` for SFTC; three different ones of ``alpha_d``, ``alpha_u``, ``amplitude``,
        ``offset``, ``frequency``, ``body_angle``, ``stroke_plane`` for AFTC. Default the flyer
        file's ``analysis.trim_for``.
    sensitivity : bool
        Also trim at +1 % air density and record the change of each solved variable.

    Returns
    -------
    TrimResult
        The trimmed flyer and model, the solved values [rad, Hz], mean loads [N, N, N m] and the
        residual; ``success`` False with a ``reason`` when no balance exists (e.g. too little lift).

    Raises
    ------
    InputError
        For an unknown method or variable, a fixed-kinematics model (a surrogate) with a trim that
        would change its kinematics, or an SFTC trim of a flyer that is not symmetric (forward
        flight, tilted stroke plane, x_h != 0, stroke offset, alpha_u != alpha_d).

    References
    ----------
    .. [1] Taha, H. E., Hajj, M. R. & Nayfeh, A. H. (2014). Longitudinal flight dynamics of
       hovering MAVs/insects. J. Guid. Control Dyn. 37(3), 970-978.
       Sec. III.B.

    Examples
    --------
    >>> import flapdyn
    >>> result = flapdyn.trim(flapdyn.load_flyer("hawkmoth"), "sftc", "alpha")
    >>> result.success
    True
    """
    model = as_load_model(subject)
    flyer = model.flyer
    method = method or flyer.defaults.trim
    if method not in TRIM_METHODS:
        raise InputError("analysis.trim", method, f"allowed: {', '.join(TRIM_METHODS)}")
    if method != "none" and model.fixed_kinematics:
        raise InputError("analysis.trim", method, f"the {model.name} load model holds only at the kinematics it was "
                         "made at, which a trim would change: trim 'none' (or trim with the model it was made from)")
    if solve_for is None:
        solve_for = flyer.defaults.variables(method)
    if isinstance(solve_for, str):
        solve_for = tuple(s.strip() for s in solve_for.split(",") if s.strip())
    if method == "none":
        loads, res = _residual(model)
        return TrimResult(flyer, "none", (), {}, loads, res, success=_balanced(res),
                          reason="" if _balanced(res) else _imbalance_text(flyer, loads), model=model)
    top45 = None
    if method == "sftc":
        solve_for = tuple(solve_for or DEFAULT_TRIM_VARIABLES["sftc"])
        result, top45 = _sftc_and_top45(model, solve_for)
    else:
        solve_for = tuple(solve_for or DEFAULT_TRIM_VARIABLES["aftc"])
        result = _trim_aftc(model, solve_for)
    result = replace(result, initial={n: get_variable(flyer, n) for n in solve_for})
    if sensitivity and result.success:
        result = replace(result, sensitivity=_density_sensitivity(result, method, top45))
    return result


def _balanced(res) -> bool:
    return max(abs(x) for x in res) < BALANCE_TOL


def _imbalance_text(flyer: Flyer, loads) -> str:
    forward, up = earth_components(flyer, *loads[:2])
    return (f"not trimmed: mean lift / weight = {up / flyer.weight:.4f}, mean forward force / weight = "
            f"{forward / flyer.weight:.3g}, mean M / (weight R) = {loads[2] / (flyer.weight * flyer.wing.length):.3g}")


def _check_sftc(flyer: Flyer) -> None:
    if flyer.flight.speed != 0.0:
        raise InputError("flight.speed", flyer.flight.speed,
                         "the symmetric trim (sftc) is for hover (0 m/s); forward flight needs --trim aftc")
    if flyer.flight.stroke_plane_angle != 0.0:
        raise InputError("flight.stroke_plane_deg", math.degrees(flyer.flight.stroke_plane_angle),
                         "the symmetric trim (sftc) needs a horizontal stroke plane (0 deg); use --trim aftc")
    if flyer.body.hinge_offset != 0.0:
        raise InputError("body.hinge_offset", flyer.body.hinge_offset,
                         "the symmetric trim (sftc) needs x_h = 0 m; use --trim aftc")
    if flyer.kinematics.stroke.offset != 0.0:
        raise InputError("kinematics.stroke.offset_deg", math.degrees(flyer.kinematics.stroke.offset),
                         "the symmetric trim (sftc) needs a stroke offset of 0 deg; use --trim aftc")
    pitch = flyer.kinematics.pitch
    if isinstance(pitch, PiecewisePitch) and not pitch.symmetric:
        raise InputError("kinematics.pitch.upstroke_deg", math.degrees(pitch.upstroke),
                         f"the symmetric trim (sftc) needs alpha_u = alpha_d = {math.degrees(pitch.downstroke):.4g} deg")


def _trim_sftc(model: LoadModel, solve_for: tuple, top45_hint: float | None = None) -> TrimResult:
    """The symmetric trim; ``top45_hint``: a guess of the mean lift at alpha = 45 deg [N] (the
    density sensitivity passes 1.01 times the unbumped one), used for the sin(2 alpha) closed form
    where one evaluation confirms it, saving the evaluation at 45 deg."""
    return _sftc_and_top45(model, solve_for, top45_hint)[0]


def _sftc_and_top45(model: LoadModel, solve_for: tuple, top45_hint: float | None = None):
    """(_trim_sftc's result, the mean lift at alpha = 45 deg [N] where it was evaluated, else None).
    Every trial's model and mean loads are kept, so the trimmed flyer's loads are not computed
    again."""
    flyer = model.flyer
    if len(solve_for) != 1 or solve_for[0] not in SFTC_VARIABLES:
        raise InputError("analysis.trim_for", ",".join(solve_for), f"sftc solves for one of: {', '.join(SFTC_VARIABLES)}")
    _check_sftc(flyer)
    name = solve_for[0]
    W = flyer.weight
    seen: dict = {}

    def evaluate(x):
        if x not in seen:
            m = _with(model, name, x)
            seen[x] = (m, mean_loads(m))
        return seen[x]

    def lift(x):
        m, loads = evaluate(x)
        return earth_components(m.flyer, *loads[:2])[1]

    def result(x):
        trimmed, loads = evaluate(x)
        return _sftc_result(trimmed, name, x, loads, get_variable(flyer, name))

    if name == "alpha" and top45_hint is not None and top45_hint >= W:
        exact = _sin2alpha_root(lift, W, top45_hint)
        if exact is not None:
            return result(exact), None
    top45 = None
    lo, hi = BOUNDS[name]
    if name == "alpha" and (top45 := lift(math.pi / 4)) >= W:
        hi = math.pi / 4       # lower (low-drag) branch: lift rises from 0 at alpha = 0
        exact = _sin2alpha_root(lift, W, top45)
        if exact is not None:
            return result(exact), top45
    elif name == "alpha":
        best = minimize_scalar(lambda a: -lift(a), bounds=(math.radians(0.5), math.radians(89.5)),
                               method="bounded", options={"xatol": 1e-10})
        hi, top = float(best.x), -float(best.fun)
        if top < W:
            f = flyer.kinematics.frequency
            f_min = f * math.sqrt(W / top) if top > 0 else math.inf
            reason = (f"the largest mean lift (alpha = {math.degrees(hi):.1f} deg) is {100 * top / W:.1f} % of the "
                      f"weight, {100 * (1 - top / W):.1f} % short; at this amplitude the frequency must be at "
                      f"least {f_min:.4g} Hz")
            return _failed(model, "sftc", solve_for, reason, shortfall=1 - top / W, minimum_frequency=f_min), top45
    elif name == "frequency":
        f0 = flyer.kinematics.frequency
        L0 = lift(f0)
        if L0 <= NO_LIFT * W:
            return _failed(model, "sftc", solve_for, "the mean lift is not positive at any frequency "
                           "(the pitch angle gives no lift)", shortfall=1.0), top45
        guess = f0 * math.sqrt(W / L0)
        if not BOUNDS["frequency"][0] < guess < BOUNDS["frequency"][1] / 2:
            return _failed(model, "sftc", solve_for, f"balance needs f ~ {guess:.3g} Hz, outside "
                           f"({BOUNDS['frequency'][0]:g}, {BOUNDS['frequency'][1] / 2:g}) Hz", shortfall=1.0), top45
        lo, hi = guess / 2, guess * 2
    else:
        top = lift(hi)
        if top < W:
            reason = (f"even at amplitude {math.degrees(hi):.1f} deg the mean lift is {100 * top / W:.1f} % of the "
                      f"weight, {100 * (1 - top / W):.1f} % short")
            return _failed(model, "sftc", solve_for, reason, shortfall=1 - top / W), top45
    if lift(lo) - W > 0:
        return _failed(model, "sftc", solve_for, f"the mean lift exceeds the weight already at the smallest {name} "
                       f"({_display(name, lo):.3g}): the flyer is too light for these kinematics", shortfall=0.0), top45
    x = brentq(lambda v: lift(v) - W, lo, hi, xtol=1e-14, rtol=1e-14, maxiter=200)
    return result(x), top45


def _sin2alpha_root(lift, W: float, top45: float) -> float | None:
    """alpha = asin(W / L(45 deg)) / 2 when the mean lift is exactly L(45 deg) sin(2 alpha) (the
    quasi-steady model at hover with a constant angle per half-stroke: seed 000's SFTC closed form),
    checked by one more evaluation; None when the check fails (then brentq solves it)."""
    alpha = 0.5 * math.asin(W / top45)
    return alpha if abs(lift(alpha) - W) <= 1e-13 * W else None


def _display(name: str, value: float) -> float:
    return math.degrees(value) if name in ANGLE_VARIABLES else value


def _failed(model: LoadModel, method, solve_for, reason, **info) -> TrimResult:
    loads, res = _residual(model)
    return TrimResult(model.flyer, method, solve_for, {}, loads, res, success=False, reason=reason, info=info,
                      model=model)


def _trim_aftc(model: LoadModel, solve_for: tuple) -> TrimResult:
    flyer = model.flyer
    if len(solve_for) != 3 or len(set(solve_for)) != 3 or not set(solve_for) <= set(AFTC_VARIABLES):
        raise InputError("analysis.trim_for", ",".join(solve_for),
                         f"aftc solves for three different variables of: {', '.join(AFTC_VARIABLES)}")
    x0 = np.array([get_variable(flyer, n) for n in solve_for])
    lo = np.array([BOUNDS[n][0] for n in solve_for])
    hi = np.array([BOUNDS[n][1] for n in solve_for])
    x0 = np.clip(x0, lo + 1e-9, hi - 1e-9)

    def build(x):
        f = flyer
        for n, v in zip(solve_for, x):
            f = set_variable(f, n, float(v))
        return model.for_flyer(f)

    sol = least_squares(lambda x: np.array(_residual(build(x))[1]), x0, bounds=(lo, hi),
                        xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=400)
    trimmed = build(sol.x)
    loads, res = _residual(trimmed)
    values = dict(zip(solve_for, map(float, sol.x)))
    at_bound = [n for n, v, a, b in zip(solve_for, sol.x, lo, hi) if min(v - a, b - v) < 1e-6 * max(1.0, abs(b - a))]
    if _balanced(res) and not at_bound:
        return TrimResult(trimmed.flyer, "aftc", solve_for, values, loads, res, success=True, model=trimmed)
    reason, info = _aftc_failure(model, res, at_bound, values)
    return TrimResult(trimmed.flyer, "aftc", solve_for, values, loads, res, success=False, reason=reason, info=info,
                      model=trimmed)


def _aftc_failure(model: LoadModel, res, at_bound, values) -> tuple[str, dict]:
    flyer = model.flyer
    bound = ", ".join(f"{n} on its bound ({_display(n, values[n]):.4g})" for n in at_bound)
    if at_bound and _balanced(res):
        return f"the balance found puts {bound}; choose other trim variables", {}
    text = (f"residual forward force/W = {res[0]:.3g}, (W - lift)/W = {res[1]:.3g}, mean M/(W R) = {res[2]:.3g} "
            "with the chosen variables")
    if at_bound:            # the solver came to a bound without balancing: say which
        text += f", {bound}"
    info = {}
    if isinstance(flyer.kinematics.pitch, PiecewisePitch):
        top = earth_components(flyer, *mean_loads(_with(model, "alpha", math.pi / 4))[:2])[1]
        if top < flyer.weight:
            f_min = flyer.kinematics.frequency * math.sqrt(flyer.weight / top) if top > 0 else math.inf
            text += (f"; the largest mean lift (alpha = 45 deg on both half-strokes) is {100 * top / flyer.weight:.1f} % "
                     f"of the weight, {100 * (1 - top / flyer.weight):.1f} % short")
            info = {"shortfall": 1 - top / flyer.weight, "minimum_frequency": f_min}
    return text, info


def _density_sensitivity(result: TrimResult, method: str, top45: float | None = None) -> dict:
    """Change of each solved variable for +1 % air density (a +1 % change of every aerodynamic
    load); large values flag the ill-conditioned trim near alpha = 45 deg (seed 000 note).
    ``top45``: the unbumped mean lift at 45 deg [N], if the trim evaluated it; 1.01 times it
    serves the bumped closed-form trim where one evaluation confirms it (loads linear in density)."""
    flyer = result.flyer
    bumped = result.model.for_flyer(flyer.replace(environment=replace(flyer.environment,
                                                                      air_density=flyer.environment.air_density * 1.01)))
    hint = None if top45 is None else 1.01 * top45
    again = _trim_sftc(bumped, result.solved_for, hint) if method == "sftc" else _trim_aftc(bumped, result.solved_for)
    if not again.success:
        return {}
    out = {}
    for k, v in result.values.items():
        dv = again.values[k] - v
        out[k] = math.degrees(dv) if k in ANGLE_VARIABLES else dv
    return {"per_percent_air_density": out}


def trim_batch(subjects, method: str | None = None, solve_for=None, *, linearize: bool = False) -> list:
    """:func:`trim` (without the density sensitivity) of many flyers at once.

    The symmetric trims solve their lift balances together (SciPy's vectorized Chandrupatla root
    finder on the batched mean loads, bracketed around a scaling-law guess within the bounds of the
    one-flyer trim); flyers whose bracket fails, and the aftc and none methods, take the one-flyer
    path, which also words the failures.

    Parameters
    ----------
    subjects : sequence of LoadModel or Flyer
        Load models, or flyers (their own models).
    method : {"sftc", "aftc", "none"}, optional
        Trim method; default each flyer file's own.
    solve_for : str or sequence of str, optional
        Variable name(s); default each flyer file's own.
    linearize : bool
        Where a symmetric trim's scaling-law guess balances (constant pitch, or the frequency), take
        its mean loads from the derivative series at the guess (complex step on the cycle
        quadrature) instead of a plain evaluation, and keep the series (TrimResult.series) for the
        stability analysis that follows: one load evaluation fewer per flyer.

    Returns
    -------
    list
        Per subject, a :class:`TrimResult` or the :class:`InputError` its inputs raise.
    """
    out: list = [None] * len(subjects)
    groups: dict = {}
    models: list = [None] * len(subjects)
    for i, subject in enumerate(subjects):
        try:
            models[i] = as_load_model(subject)
        except InputError as exc:
            out[i] = exc
            continue
        flyer = models[i].flyer
        m = method or flyer.defaults.trim
        names = solve_for if solve_for is not None else (flyer.defaults.trim_for if m == flyer.defaults.trim else ())
        names = tuple(v.strip() for v in names.split(",") if v.strip()) if isinstance(names, str) else tuple(names)
        try:
            if m == "sftc" and not models[i].fixed_kinematics and len(names) <= 1 \
                    and (names or ("alpha",))[0] in SFTC_VARIABLES:
                _check_sftc(flyer)
                name = (names or ("alpha",))[0]
                get_variable(flyer, name)
                t, w = flyer.kinematics.cycle_quadrature()
                phase = t / flyer.kinematics.period
                groups.setdefault((name, phase.round(9).tobytes()), ((phase, w), []))[1].append(i)
            else:
                out[i] = trim(models[i], m, names or None, sensitivity=False)
        except InputError as exc:
            out[i] = exc
    for (name, _), (quadrature, idx) in groups.items():
        for i, result in zip(idx, _sftc_batch([models[i] for i in idx], name, quadrature, linearize)):
            out[i] = result
    return out


def _sftc_batch(models, name: str, quadrature, linearize: bool = False) -> list:
    """Symmetric trims of flyers that share their quadrature phases (the solved variable does
    not move them: alpha, amplitude and frequency keep the breakpoint phases); ``linearize``: the
    guess's loads from its derivative series (trim_batch)."""
    from scipy.optimize.elementwise import find_root

    flyers = [m.flyer for m in models]
    W = np.array([f.weight for f in flyers])
    lo, hi = (np.full(len(flyers), b) for b in BOUNDS[name])

    def lift(x, members):
        members = members.astype(int)
        trial = [_with(models[m], name, float(v)) for m, v in zip(members.ravel(), x.ravel())]
        loads = batch_mean_loads(trial, quadrature=quadrature)
        return np.array([earth_components(m.flyer, X, Z)[1] for m, (X, Z, _) in zip(trial, loads)]).reshape(x.shape)

    def excess(x, members):
        return lift(x, members) - W[members.astype(int)]

    every = np.arange(len(flyers), dtype=float)
    x0 = np.array([get_variable(f, name) for f in flyers])
    if name == "alpha":            # mean lift ~ sin 2 alpha (exactly, for constant pitch): low-drag branch
        top = lift(np.full(len(flyers), math.pi / 4), every)
        usable = top >= W
        guess = 0.5 * np.arcsin(np.clip(W / np.where(usable, top, np.inf), 0.0, 1.0))
        hi = np.full(len(flyers), math.pi / 4)
    else:
        L0 = lift(x0, every)
        usable = L0 > NO_LIFT * W
        guess = x0 * np.sqrt(W / np.where(usable, L0, np.inf))     # mean lift ~ f^2 (exactly), ~ Phi^2
        if name == "frequency":
            usable &= (BOUNDS["frequency"][0] < guess) & (guess < BOUNDS["frequency"][1] / 2)
            lo, hi = guess / 2, guess * 2
        guess = np.clip(guess, lo, hi)
    results: list = [None] * len(flyers)
    members = np.flatnonzero(usable)
    # Where the scaling law is exact (constant pitch, or the frequency) the guess balances already:
    # accept it when the lift is within GUESS_TOL of the weight, else bracket it for the root finder.
    trial = [_with(models[i], name, float(guess[i])) for i in members]
    if linearize and trial:
        loads, series = _linearized_mean_loads(trial)
    else:
        loads = batch_mean_loads(trial, quadrature=quadrature) if trial else np.empty((0, 3))
        series = [None] * len(trial)
    up = np.array([earth_components(m.flyer, X, Z)[1] for m, (X, Z, _) in zip(trial, loads)])
    exact = np.abs(up - W[members]) <= GUESS_TOL * W[members]
    for k in np.flatnonzero(exact):
        results[members[k]] = _sftc_result(trial[k], name, float(guess[members[k]]), tuple(map(float, loads[k])),
                                           float(x0[members[k]]), series[k])
    members = members[~exact]
    tight = (np.clip(guess * (1 - 1e-7), lo, hi), np.clip(guess * (1 + 1e-7), lo, hi))
    for bracket in (tight, (lo, hi)):       # the guess's neighbourhood first, the whole range where it fails
        if not members.size:
            break
        root = find_root(excess, (bracket[0][members], bracket[1][members]), args=(members.astype(float),),
                         tolerances={"xatol": 1e-14, "xrtol": 1e-14}, maxiter=200)
        solved = members[root.success]
        trimmed = [_with(models[i], name, float(x)) for i, x in zip(solved, root.x[root.success])]
        loads = batch_mean_loads(trimmed, quadrature=quadrature) if trimmed else np.empty((0, 3))
        for i, f, x, mean in zip(solved, trimmed, root.x[root.success], loads):
            results[i] = _sftc_result(f, name, float(x), tuple(map(float, mean)), float(x0[i]))
        members = members[~root.success]
    for i, r in enumerate(results):
        if r is None:              # no bracket: the one-flyer path finds the reason
            results[i] = trim(models[i], "sftc", (name,), sensitivity=False)
    return results


def _linearized_mean_loads(models) -> tuple[np.ndarray, list]:
    """Mean loads (M, 3) [N, N, N m] of the models at their trim states from their derivative
    series on each flyer's own cycle quadrature (the one its stability analysis uses), and the
    series (g0, G) per model."""
    quadratures = [m.flyer.kinematics.cycle_quadrature() for m in models]
    g0, G = batch_derivative_series_at(models, [t for t, _ in quadratures])
    loads = np.stack([(w @ g) / per_unit(m.flyer) for g, (_, w), m in zip(g0, quadratures, models)])
    return loads, list(zip(g0, G))


def _sftc_result(trimmed: LoadModel, name: str, x: float, loads, initial: float, series=None) -> TrimResult:
    res = balance_residual(trimmed.flyer, loads)
    reason = "" if _balanced(res) else (
        f"lift balances the weight, but mean X / W = {res[0]:.3g} and mean M / (W R) = {res[2]:.3g} do not vanish: "
        "the kinematics are not symmetric between the half-strokes; use --trim aftc")
    return TrimResult(trimmed.flyer, "sftc", (name,), {name: x}, loads, res, success=_balanced(res), reason=reason,
                      initial={name: initial}, model=trimmed, series=series)
