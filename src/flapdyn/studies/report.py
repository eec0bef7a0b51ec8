"""`analyze`: trim, stability derivatives, the averaged eigen-analysis and every stability method
of one flyer with one load model, as one result object with a JSON-ready dictionary (the CLI and
the benchmarks use this)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from flapdyn.aero.registry import as_load_model
from flapdyn.errors import InputError, NumericalFailure
from flapdyn.models.flyer import Flyer
from flapdyn.models.kinematics import PiecewisePitch
from flapdyn.studies.analytic_derivatives import analytic_derivatives
from flapdyn.studies.averaged import AveragedSystem, averaged_system
from flapdyn.analysis.floquet import STEPS_PER_PERIOD
from flapdyn.studies.stability import NUMERICAL_FAILURES, StabilityOptions, failure_reason, StabilityReport, evaluate_stability
from flapdyn.studies.derivatives import NAMES, NONDIMENSIONAL_CONVENTION, StabilityDerivatives
from flapdyn.studies.trim import TrimResult, trim as trim_flyer

DIMENSIONAL_UNITS = {"Xu": "1/s", "Xw": "1/s", "Xq": "m/s", "Zu": "1/s", "Zw": "1/s", "Zq": "m/s",
                     "Mu": "1/(m s)", "Mw": "1/(m s)", "Mq": "1/s"}


@dataclass(frozen=True)
class Analysis:
    """Everything `flapdyn analyze` reports for one flyer with one load model.

    Attributes
    ----------
    trim : TrimResult
        The trim (SFTC / AFTC, seed 000) and the trimmed flyer.
    derivatives : StabilityDerivatives
        G(t), g0(t) by complex step and their cycle means.
    averaged : AveragedSystem
        The averaged linear system.
    notes : tuple of str
        Notes added by the caller or on numerical failure.
    stability : StabilityReport or None
        Every stability method side by side (None when not asked or not trimmed).
    """

    trim: TrimResult
    derivatives: StabilityDerivatives
    averaged: AveragedSystem
    notes: tuple[str, ...] = field(default_factory=tuple)
    stability: StabilityReport | None = None

    @property
    def flyer(self) -> Flyer:
        """The trimmed flyer."""
        return self.trim.flyer

    @property
    def model(self):
        """The load model that made every number here, bound to the trimmed flyer."""
        return self.trim.model

    def analytic_check(self) -> dict:
        """Largest difference between the analytic G(t) of seed 000 eq. 7 (as corrected in
        docs/validation.md) and the complex-step G(t), per entry relative to its largest
        magnitude over the cycle; only where the seed's assumption eta' = 0 holds."""
        d = self.derivatives
        fl = self.flyer.flight
        if self.model.name != "quasi_steady":
            return {"applicable": False, "reason": f"the analytic derivatives of seed 000 are the quasi-steady model's; "
                                                   f"these loads are the {self.model.name} model's"}
        if not fl.hover or fl.stroke_plane_tilt != 0.0:
            return {"applicable": False, "reason": "the analytic derivatives are for hover with the stroke plane "
                                                   "level with the body axes"}
        if self.flyer.kinematics.elevation is not None:
            return {"applicable": False, "reason": "the analytic derivatives assume the wing stays in the stroke plane "
                                                   "(no elevation)"}
        if not isinstance(self.flyer.kinematics.pitch, PiecewisePitch) or \
                self.flyer.kinematics.pitch.rotation_fraction != 0.0:
            return {"applicable": False, "reason": "the analytic derivatives assume eta' = 0 (no rotation phases)"}
        G = analytic_derivatives(self.flyer, d.t, mu1=self.model.values["mu1"]).G
        scale = np.abs(d.G).max(axis=0)
        big = scale > 1e-9 * scale.max()
        worst = float(np.max(np.abs(G - d.G).max(axis=0)[big] / scale[big]))
        return {"applicable": True, "max_relative_difference": worst}

    def averaging_validity(self) -> dict:
        """Flapping frequency over the fastest averaged mode |lambda| (both rad/s); averaging is
        trusted when it is large (seed 003 Sec. 2-3 asks for at least 10)."""
        omega_f = 2 * math.pi * self.flyer.kinematics.frequency
        fastest = float(np.max(np.abs(self.averaged.eigenvalues)))
        return {"flapping_rad_s": omega_f, "fastest_mode_rad_s": fastest,
                "ratio": omega_f / fastest if fastest > 0 else math.inf}

    def reduced_order(self):
        """Seed 003 Sec. 3.1: phugoid and short-period estimates, M_alpha = U0 M_w (zero at hover),
        and the validity of averaging from them and from the averaged eigenvalues."""
        from flapdyn.studies.reduced_order import reduced_order_modes

        f = self.flyer
        U0 = f.flight.speed
        return reduced_order_modes(U0, f.kinematics.frequency, gravity=f.environment.gravity,
                                   M_alpha=U0 * self.derivatives.dimensional()["Mw"] + 0.0,
                                   eigenvalues=self.averaged.eigenvalues)

    def warnings(self) -> list[str]:
        """Every warning of the analysis (inputs, trim, validity of averaging), once each."""
        out = list(self.notes) + self.flyer.wing.warnings() + self.trim.warnings() + plausibility_warnings(self.flyer)
        if not self.trim.success:
            out.append(self.trim.reason or "not trimmed")
        out += self.reduced_order().warnings
        return list(dict.fromkeys(out))

    def as_dict(self) -> dict:
        """The analysis as a JSON-ready dictionary (what `flapdyn analyze --json` prints)."""
        derivs = derivatives_dict(self.derivatives)
        derivs["analytic_check"] = self.analytic_check()
        averaged = averaged_dict(self.averaged)
        averaged["equilibrium"] = self.trim.success
        extra = stability_dict(self.stability) if self.stability is not None else {}
        return {"flyer": flyer_dict(self.flyer), "loads": self.model.describe(), "trim": trim_dict(self.trim),
                "derivatives": derivs, "averaged": averaged, **extra,
                "averaging_validity": self.averaging_validity(), "reduced_order": self.reduced_order().as_dict(),
                "warnings": self.warnings()}


def analyze(subject, *, trim: str | None = None, trim_for=None, notes=(), stability: bool = True,
            third_order: bool = False, floquet_steps: int = STEPS_PER_PERIOD, aero: str = "linearized") -> Analysis:
    """Trim a flyer and analyse its stability by every method (what `flapdyn analyze` prints).

    Trim, G(t) by complex step, the cycle-averaged derivatives and the averaged linear system at
    the trim state, and (``stability``) second-order averaging and Floquet analysis of the
    time-periodic system (studies.stability, the same code as parameter studies).

    Parameters
    ----------
    subject : Flyer or LoadModel
        A flyer with its own load model, or a load model and its flyer.
    trim : str, optional
        Trim method ("sftc", "aftc", "none"); default the file's.
    trim_for : sequence of str, optional
        Variables the trim solves for; default the file's.
    notes : sequence of str
        Notes to carry into the result.
    stability : bool
        Also every higher-order method (needs a trimmed flyer).
    third_order : bool
        Add third-order averaging.
    floquet_steps : int
        RK4 steps per period the Floquet analyses start with.
    aero : {"linearized", "full"}
        Loads of the time-periodic system.

    Returns
    -------
    Analysis

    Raises
    ------
    InputError
        For invalid inputs.
    NumericalFailure
        If the trim or the derivatives fail numerically (a failure of higher-order averaging or
        Floquet analysis is a note instead).

    References
    ----------
    Taha, Hajj & Nayfeh 2014 (seed 000); Taha, Kiani, Hedrick & Greeter 2020 (seed 001); Taylor &
    Thomas 2002 (seed 003).
    """
    model = as_load_model(subject)
    try:
        result = trim_flyer(model, trim, trim_for)
    except InputError:
        raise
    except NUMERICAL_FAILURES as exc:
        raise NumericalFailure("the trim", failure_reason(exc)) from None
    balanced_or_as_given = result.success or result.method == "none"
    level = "full" if stability and balanced_or_as_given else "averaged"
    options = StabilityOptions(level=level, aero=aero, steps=floquet_steps, third_order=third_order)
    notes = tuple(notes)
    try:
        batch = evaluate_stability([result.model], options)
    except InputError:
        raise
    except NUMERICAL_FAILURES as exc:
        if level != "full":
            raise NumericalFailure("the stability derivatives", failure_reason(exc)) from None
        batch = _averaged_only(result.model, options)     # higher-order averaging or Floquet failed
        level = "averaged"
        notes += (f"higher-order averaging and Floquet analysis failed numerically ({failure_reason(exc)}); "
                  f"{batch_fastest_text(batch, result.flyer, floquet_steps)}only direct averaging is reported",)
    derivs = batch.derivatives[0]
    return Analysis(result, derivs, averaged_system(derivs), notes, batch.report(0) if level == "full" else None)


def _averaged_only(model, options: StabilityOptions):
    try:
        return evaluate_stability([model], replace(options, level="averaged"))
    except InputError:
        raise
    except NUMERICAL_FAILURES as exc:
        raise NumericalFailure("the stability derivatives", failure_reason(exc)) from None


def batch_fastest_text(batch, flyer: Flyer, steps: int) -> str:
    """Why a fixed-step integration over the period can overflow: the fastest averaged mode times
    the step (RK4 is stable for |lambda| h below about 2.8)."""
    lam = np.linalg.eigvals(averaged_system(batch.derivatives[0]).matrix)
    fastest = float(np.max(np.abs(lam)))
    h = flyer.kinematics.period / steps
    if not math.isfinite(fastest) or fastest * h < 2.8:
        return ""
    return (f"the fastest averaged mode, |lambda| = {fastest:.3g} 1/s, times the RK4 step T/{steps} is "
            f"{fastest * h:.3g} (stable below about 2.8): check body.pitch_inertia and the other inputs; ")


def plausibility_warnings(flyer: Flyer) -> list[str]:
    """Flags for numbers far outside what flyers from fruit flies to hummingbirds and flapping
    MAVs have: usually a unit slip (g cm^2 typed as kg m^2, mm as m)."""
    out = []
    radius = flyer.body.pitch_inertia / (flyer.body.mass * flyer.wing.length**2)
    if not 1e-3 <= radius <= 10.0:
        out.append(f"I_y / (m R^2) = {radius:.3g} is far from the 0.01-1 of real flyers: check the units of "
                   "body.pitch_inertia (kg m^2), body.mass (kg) and wing.length (m)")
    loading = flyer.weight / (2 * flyer.wing.area)
    if not 0.1 <= loading <= 1000.0:
        out.append(f"wing loading m g / (2 S) = {loading:.3g} N/m^2 is far from the 1-100 of real flyers: check the "
                   "units of body.mass (kg) and wing.area (m^2)")
    return out


def mean_angle_of_attack(flyer: Flyer) -> float:
    """alpha_m [rad]: (alpha_d + alpha_u) / 2 for the piecewise law; for other laws the cycle mean
    of the geometric angle of attack (eta on the downstroke, pi - eta on the upstroke)."""
    pitch = flyer.kinematics.pitch
    if isinstance(pitch, PiecewisePitch):
        return 0.5 * (pitch.downstroke + pitch.upstroke)
    t, w = flyer.kinematics.cycle_quadrature()
    ks = flyer.kinematics.evaluate(t)
    geometric = np.where(ks.dphi > 0, ks.eta, math.pi - ks.eta)
    return float(np.dot(w, geometric))


def flyer_dict(flyer: Flyer) -> dict:
    out = flyer.summary()
    out["data_file"] = flyer.sources.get("file", "")
    return out


def trim_dict(tr: TrimResult) -> dict:
    f = tr.flyer
    k = f.kinematics
    out = {"method": tr.method, "solved_for": list(tr.solved_for), "success": tr.success,
           "reason": tr.reason, "alpha_m_deg": math.degrees(mean_angle_of_attack(f)),
           "amplitude_deg": math.degrees(k.stroke.amplitude), "offset_deg": math.degrees(k.stroke.offset),
           "frequency_hz": k.frequency, "lift_to_weight": tr.lift_to_weight,
           "mean_loads": dict(zip(("X_N", "Z_N", "M_Nm"), tr.mean_loads)),
           "residual": dict(zip(("X_over_W", "Z_plus_W_over_W", "M_over_WR"), tr.residual)),
           "solved_values": tr.display_values(), "initial_values": tr.display_values("initial")}
    if tr.info:
        out["failure"] = tr.info
    if isinstance(k.pitch, PiecewisePitch):
        out["alpha_d_deg"] = math.degrees(k.pitch.downstroke)
        out["alpha_u_deg"] = math.degrees(k.pitch.upstroke)
    if tr.sensitivity:
        out["sensitivity"] = tr.sensitivity
    return out


def derivatives_dict(d: StabilityDerivatives) -> dict:
    return {"dimensional": d.dimensional(), "units": DIMENSIONAL_UNITS,
            "nondimensional": d.nondimensional(), "reference": d.reference(),
            "convention": ("dimensional: Jacobian entries per unit mass (X, Z rows) or pitch inertia (M row), "
                           "SI, body axes x forward, z down, pitch nose up; nondimensional: " + NONDIMENSIONAL_CONVENTION),
            "order": list(NAMES)}


def complex_list(values) -> list[dict]:
    return [{"re": float(np.real(v)), "im": float(np.imag(v))} for v in values]


def averaged_dict(a: AveragedSystem) -> dict:
    lam = sorted(a.eigenvalues, key=lambda z: (-z.real, -z.imag))
    nd = np.linalg.eigvals(a.nondimensional_matrix)
    nd = sorted(nd, key=lambda z: (-z.real, -z.imag))
    return {"state_order": ["u", "w", "q", "theta"], "matrix": a.matrix.tolist(),
            "eigenvalues": complex_list(lam), "stable": a.stable,
            "nondimensional_matrix": a.nondimensional_matrix.tolist(),
            "nondimensional_eigenvalues": complex_list(nd),
            "modes": [m.as_dict() for m in a.modes], "routh_hurwitz": a.routh_hurwitz}


def _matrix_dict(A) -> dict:
    return {"matrix": np.asarray(A).tolist(), "eigenvalues": complex_list(sorted(np.linalg.eigvals(A),
                                                                                key=lambda z: (-z.real, -z.imag)))}


def _equilibrium_dict(eq) -> dict:
    out = {"found": eq.converged, "residual": eq.residual, "newton_iterations": eq.iterations, "note": eq.note}
    if eq.converged:
        out.update({"state": dict(zip(("u", "w", "q", "theta"), map(float, eq.x))), **_matrix_dict(eq.jacobian)})
    return out


def _floquet_dict(r, answered: bool = True) -> dict:
    out = {"monodromy": np.asarray(r.monodromy).tolist(),
           "multipliers": complex_list(r.multipliers), "exponents": complex_list(r.exponents),
           "exponent_units": "1/s", "stable": r.stable if answered else None, "steps_per_period": r.steps,
           "converged": r.converged, "relative_change_half_steps": r.change, "note": r.note}
    if r.mean is not None:
        names = ("u", "w", "q", "theta")
        out.update({"state_at_t0": dict(zip(names, map(float, r.state0))), "mean": dict(zip(names, map(float, r.mean))),
                    "peak_to_peak": dict(zip(names, map(float, r.peak_to_peak))),
                    "state_units": {"u": "m/s", "w": "m/s", "q": "rad/s", "theta": "rad"},
                    "newton_iterations": r.newton_iterations})
    return out


def stability_dict(st: StabilityReport) -> dict:
    second = _matrix_dict(st.second_order)
    closed = st.pitch_stiffness_closed_form
    second.update({"pitch_stiffness": st.pitch_stiffness,
                   "pitch_stiffness_closed_form": None if closed is None or math.isnan(closed) else closed,
                   "pitch_stiffness_units": "1/s^2 (k_theta = -d(Lambda_1 + Lambda_2)_q / d theta at hover)",
                   "equilibrium": _equilibrium_dict(st.second_order_equilibrium)})
    out = {"second_order": second,
           "floquet": {"ltp_about_hover": _floquet_dict(st.ltp),
                       "periodic_orbit": {**_floquet_dict(st.orbit, st.trusted.stable is not None),
                                          "near_hover": not st.orbit_caveat}},
           "verdict": {"text": st.verdict_text(), "trusted_method": st.trusted.label, "stable": st.trusted.stable,
                       "caveat": st.orbit_caveat,
                       "disagreeing_methods": st.disagreement, "frequency_ratio": st.frequency_ratio,
                       "by_method": {m.key: {"label": m.label, "stable": m.stable, "dominant_motion": m.dominant,
                                             "rates": None if m.rates is None else complex_list(m.rates),
                                             "leading_response": (None if m.rates is None
                                                                  else leading_response(m.rates)),
                                             "note": m.note} for m in st.methods}}}
    if st.third_order_equilibrium is not None:
        out["third_order"] = {"equilibrium": _equilibrium_dict(st.third_order_equilibrium)}
    return out


def leading_response(rates) -> str:
    """Seed 003 Fig. 2 class of the least stable of the rates [1/s] (analysis.modes.response_class)."""
    from flapdyn.analysis.modes import response_class

    z = np.asarray(rates, dtype=complex)
    return response_class(z[int(np.argmax(z.real))], float(np.max(np.abs(z))))
