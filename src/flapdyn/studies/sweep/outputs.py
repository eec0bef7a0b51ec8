"""What a parameter study records at each point: its options, the output variables (dims,
units, meaning) and their values from a trim and from the stability batch of studies.stability
(the same code as `flapdyn analyze`). Every output has a leading point axis; failed points carry
NaN and a status with a reason."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flapdyn.analysis.floquet import STEPS_PER_PERIOD
from flapdyn.errors import InputError
from flapdyn.studies.derivatives import NAMES as DERIVATIVE_NAMES
from flapdyn.studies.stability import TRUSTED, StabilityBatch, StabilityOptions, check_floquet_steps
from flapdyn.systems.hover import AERO_FORMS

LEVELS = ("averaged", "full")
STATUS = {0: "ok", 1: "trim failed", 2: "invalid input", 3: "numerical failure"}
STATE = ("u", "w", "q", "theta")
MODE = (0, 1, 2, 3)
METHODS = ("direct", "second", "floquet_hover", "floquet_orbit")
METHOD_KEYS = {"direct": "direct_averaging", "second": "second_order_hover", "floquet_hover": "floquet_ltp_hover",
               "floquet_orbit": TRUSTED}           # output name -> studies.stability method key
TRAILING_COORDS = {"derivative": list(DERIVATIVE_NAMES), "mode": list(MODE), "state": list(STATE)}


@dataclass(frozen=True)
class SweepOptions:
    """What a parameter study computes at each point.

    Parameters
    ----------
    trim : {'sftc', 'aftc', 'none'}, optional
        The trim at every point (None: the flyer file's).
    trim_for : tuple of str or str, optional
        The trim variable(s), e.g. ('alpha',) (a comma-separated string is split; None: the
        flyer file's).
    level : {'full', 'averaged'}, optional
        'averaged': trim, cycle-averaged derivatives and the direct-averaging (Lambda_1)
        eigenvalues; 'full' (default): also second-order averaging, Floquet about hover and of
        the true periodic orbit, and the verdict.
    floquet_steps : int, optional
        RK4 steps per period the Floquet analyses start from (they double until converged).
    aero : {'linearized', 'full'}, optional
        The loads of the time-periodic system: linearized at the trim state (default) or the
        full nonlinear loads. The load model itself is the flyer's ([aero] model).

    Raises
    ------
    InputError
        If level, aero or floquet_steps is not allowed.
    """

    trim: str | None = None
    trim_for: tuple[str, ...] | None = None
    level: str = "full"
    floquet_steps: int = STEPS_PER_PERIOD
    aero: str = "linearized"

    def __post_init__(self):
        if self.level not in LEVELS:
            raise InputError("level", self.level, f"allowed: {', '.join(LEVELS)}")
        if self.aero not in AERO_FORMS:
            raise InputError("aero", self.aero, f"allowed: {', '.join(AERO_FORMS)}")
        check_floquet_steps(self.floquet_steps)
        if isinstance(self.trim_for, str):
            object.__setattr__(self, "trim_for", tuple(s.strip() for s in self.trim_for.split(",") if s.strip()))

    def stability(self) -> StabilityOptions:
        """The stability options of a point: no search for the second-order averaged equilibrium
        (a damped Newton per point), so a study's verdict compares four methods."""
        return StabilityOptions(level=self.level, aero=self.aero, steps=self.floquet_steps, equilibrium=False)


@dataclass(frozen=True)
class OutputVariable:
    dims: tuple[str, ...]     # trailing dimensions after the point axis
    dtype: str
    units: str
    long_name: str
    full_only: bool = False


def _eig(prefix: str, label: str, full_only: bool) -> dict:
    return {f"{prefix}_real": OutputVariable(("mode",), "f8", "1/s", f"real parts, {label}", full_only),
            f"{prefix}_imag": OutputVariable(("mode",), "f8", "rad/s", f"imaginary parts, {label}", full_only)}


OUTPUTS: dict[str, OutputVariable] = {
    "status": OutputVariable((), "i1", "", "0 ok, 1 trim failed, 2 invalid input, 3 numerical failure"),
    "reason": OutputVariable((), "U200", "", "why the point failed (empty if it did not)"),
    "trim_success": OutputVariable((), "i1", "", "1 if the hover trim balanced"),
    "alpha_m_deg": OutputVariable((), "f8", "deg", "mean geometric angle of attack after trim"),
    "amplitude_deg": OutputVariable((), "f8", "deg", "stroke amplitude after trim"),
    "offset_deg": OutputVariable((), "f8", "deg", "stroke offset after trim"),
    "frequency_hz": OutputVariable((), "f8", "Hz", "flapping frequency after trim"),
    "lift_to_weight": OutputVariable((), "f8", "", "cycle-mean lift / weight after trim"),
    "derivatives": OutputVariable(("derivative",), "f8", "SI (1/s, m/s, 1/(m s))",
                                  "cycle-averaged dimensional derivatives (seed 001 eq. 8)"),
    "derivatives_nd": OutputVariable(("derivative",), "f8", "", "nondimensional derivatives (seed 000 eq. 14)"),
    **_eig("eig_direct", "direct averaging (Lambda_1) at hover", False),
    "leading_direct": OutputVariable((), "f8", "1/s", "largest real part, direct averaging"),
    **_eig("eig_second", "second-order averaging (Lambda_1 + Lambda_2) at hover", True),
    "leading_second": OutputVariable((), "f8", "1/s", "largest real part, second-order averaging", True),
    "pitch_stiffness": OutputVariable((), "f8", "1/s^2", "k_theta = -d(Lambda_1 + Lambda_2)_q / d theta", True),
    **_eig("floquet_hover", "Floquet exponents, linear periodic system about hover", True),
    "leading_floquet_hover": OutputVariable((), "f8", "1/s", "largest Floquet exponent real part, about hover", True),
    **_eig("floquet_orbit", "Floquet exponents of the true periodic orbit", True),
    "leading_floquet_orbit": OutputVariable((), "f8", "1/s", "largest Floquet exponent real part, true orbit", True),
    "floquet_converged": OutputVariable((), "i1", "", "1 if both Floquet analyses passed the N/2 check", True),
    "floquet_steps": OutputVariable((), "i4", "", "RK4 steps per period of the Floquet analyses", True),
    "orbit_mean": OutputVariable(("state",), "f8", "m/s, m/s, rad/s, rad", "cycle mean of the periodic orbit", True),
    "orbit_peak_to_peak": OutputVariable(("state",), "f8", "m/s, m/s, rad/s, rad", "peak-to-peak of the orbit", True),
    **{f"stable_{m}": OutputVariable((), "i1", "", f"1 stable, 0 unstable, -1 no answer ({m})", m != "direct")
       for m in METHODS},
    "verdict_stable": OutputVariable((), "i1", "", "Floquet of the true orbit: 1 stable, 0 unstable, -1 no answer",
                                     True),
    "disagreeing_methods": OutputVariable((), "i1", "", "how many of the other methods disagree with it", True),
    "frequency_ratio": OutputVariable((), "f8", "", "2 pi f / fastest |eigenvalue| of direct averaging"),
}


def output_variables(options: SweepOptions) -> dict[str, OutputVariable]:
    """The outputs a study with ``options`` records: name -> OutputVariable (dims, dtype, units,
    long name); the full-only ones only at level 'full'."""
    return {k: v for k, v in OUTPUTS.items() if options.level == "full" or not v.full_only}


def empty_outputs(n: int, options: SweepOptions) -> dict[str, np.ndarray]:
    """Outputs of ``n`` points (name -> array with a leading point axis), all failed (NaN,
    integers -1, status 3, empty reason) until filled."""
    out = {}
    for name, var in output_variables(options).items():
        shape = (n,) + tuple(len(TRAILING_COORDS[d]) for d in var.dims)
        if var.dtype.startswith("U"):
            out[name] = np.full(shape, "", dtype=var.dtype)
        elif var.dtype.startswith("f"):
            out[name] = np.full(shape, np.nan)
        else:
            out[name] = np.full(shape, -1, dtype=var.dtype)
    out["status"][:] = 3
    return out


def trim_outputs(tr) -> dict:
    """The trim part of one point's outputs (alpha_m [deg], amplitude [deg], offset [deg],
    frequency [Hz], lift / weight, success) from its TrimResult."""
    from flapdyn.studies.report import mean_angle_of_attack

    k = tr.flyer.kinematics
    return {"trim_success": int(tr.success), "alpha_m_deg": math.degrees(mean_angle_of_attack(tr.flyer)),
            "amplitude_deg": math.degrees(k.stroke.amplitude), "offset_deg": math.degrees(k.stroke.offset),
            "frequency_hz": k.frequency, "lift_to_weight": tr.lift_to_weight}


def stability_outputs(batch: StabilityBatch) -> dict[str, np.ndarray]:
    """The stability part of the outputs of a batch of points (arrays with B leading) from
    studies.stability.evaluate_stability's StabilityBatch."""
    direct = batch.column(METHOD_KEYS["direct"])
    out = {"derivatives": np.array([list(d.dimensional().values()) for d in batch.derivatives]),
           "derivatives_nd": np.array([list(d.nondimensional().values()) for d in batch.derivatives]),
           **_rates("eig_direct", direct.rates), "leading_direct": direct.rates[:, 0].real,
           "stable_direct": direct.stable, "frequency_ratio": batch.frequency_ratio}
    if batch.ltp is None:
        return out
    second, hover, orbit = (batch.column(METHOD_KEYS[k]) for k in ("second", "floquet_hover", "floquet_orbit"))
    answered = (orbit.stable >= 0)[:, None]
    ltp, fl = batch.ltp, batch.orbit
    out.update(**_rates("eig_second", second.rates), leading_second=second.rates[:, 0].real,
               pitch_stiffness=batch.pitch_stiffness, **_rates("floquet_hover", hover.rates),
               leading_floquet_hover=hover.rates[:, 0].real, **_rates("floquet_orbit", orbit.rates),
               leading_floquet_orbit=orbit.rates[:, 0].real,
               floquet_converged=(np.asarray(ltp.converged) & np.asarray(fl.converged)).astype("i1"),
               floquet_steps=np.maximum(ltp.steps, fl.steps),
               orbit_mean=np.where(answered, fl.mean, np.nan), orbit_peak_to_peak=np.where(answered, fl.peak_to_peak, np.nan),
               **{f"stable_{m}": batch.column(METHOD_KEYS[m]).stable for m in METHODS},
               verdict_stable=orbit.stable, disagreeing_methods=batch.disagreeing)
    return out


def _rates(prefix: str, rates) -> dict:
    return {f"{prefix}_real": np.real(rates), f"{prefix}_imag": np.imag(rates)}
