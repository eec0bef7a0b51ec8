"""The plain way of a parameter study's point, kept as a test oracle: one Python call chain per
point through the single-flyer functions of the lower layers (studies.trim.trim,
studies.derivatives, the physical-time hover system of systems.hover, analysis.averaging and
analysis.floquet), none of the batch machinery of studies.stability. The orbit is plain Newton
shooting on SEGMENTS segments (the study shoots on every RK4 step first, so the two agree where
both find the orbit near the trim state), so points whose orbit lands far from the trim state
(where the study also tries damped Newton) are not for this oracle."""

import math

import numpy as np

from flapdyn.aero.registry import load_model
from flapdyn.analysis.averaging import averaging_terms
from flapdyn.analysis.floquet import SEGMENTS, linear_floquet, periodic_orbit
from flapdyn.errors import InputError
from flapdyn.studies.averaged import averaged_matrix
from flapdyn.studies.derivatives import complex_step_derivatives
from flapdyn.studies.stability import sorted_rates, stability_flag
from flapdyn.studies.sweep.outputs import METHODS, empty_outputs, trim_outputs
from flapdyn.studies.trim import trim
from flapdyn.systems.hover import hover_system


def evaluate_one_by_one(template, assignments: dict, options) -> dict:
    n = len(next(iter(assignments.values()))) if assignments else 1
    out = empty_outputs(n, options)
    for i in range(n):
        point = {k: v[i] for k, v in assignments.items()}
        try:
            values = _one_point(load_model(template.flyer(point)), options)
        except InputError as exc:
            out["status"][i], out["reason"][i] = 2, str(exc)[:200]
            continue
        except (ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
            out["status"][i], out["reason"][i] = 3, f"{type(exc).__name__}: {exc}"[:200]
            continue
        for k, v in values.items():
            out[k][i] = v
    return out


def _one_point(model, options) -> dict:
    tr = trim(model, options.trim, options.trim_for, sensitivity=False)
    out = trim_outputs(tr)
    if not tr.success and tr.method != "none":
        return {**out, "status": 1, "reason": (tr.reason or "not trimmed")[:200]}
    d = complex_step_derivatives(tr.model)
    out["derivatives"] = list(d.dimensional().values())
    out["derivatives_nd"] = list(d.nondimensional().values())
    lam1 = sorted_rates(np.linalg.eigvals(averaged_matrix(d)))
    out.update(_rates("eig_direct", lam1), leading_direct=lam1[0].real, stable_direct=stability_flag(lam1),
               frequency_ratio=2 * math.pi * tr.flyer.kinematics.frequency / np.max(np.abs(lam1)))
    if options.level == "full":
        out.update(_full_analysis(tr.model, options, out["stable_direct"]))
    status = 0 if tr.success or tr.method == "none" else 1
    return {**out, "status": status, "reason": "" if status == 0 else tr.reason[:200]}


def _full_analysis(model, options, stable_direct) -> dict:
    system = hover_system(model, options.aero)
    A12 = averaging_terms(system, np.zeros(4), system.cycle_grid()).jacobian(2)
    lam2 = sorted_rates(np.linalg.eigvals(A12))
    ltp = linear_floquet(system, steps=options.floquet_steps)
    orbit = periodic_orbit(system, steps=options.floquet_steps, segments=SEGMENTS)
    hover_rates, orbit_rates = sorted_rates(ltp.exponents), sorted_rates(orbit.exponents)
    answered = not (orbit.note.startswith("shooting") and not orbit.converged)
    flags = {"direct": stable_direct, "second": stability_flag(lam2), "floquet_hover": int(ltp.stable),
             "floquet_orbit": int(orbit.stable) if answered else -1}
    verdict = flags["floquet_orbit"]
    disagree = sum(1 for m in METHODS[:3] if verdict >= 0 and flags[m] != verdict)
    return {**_rates("eig_second", lam2), "leading_second": lam2[0].real, "pitch_stiffness": -A12[2, 3],
            **_rates("floquet_hover", hover_rates), "leading_floquet_hover": hover_rates[0].real,
            **(_rates("floquet_orbit", orbit_rates) if answered else {}),
            "leading_floquet_orbit": orbit_rates[0].real if answered else math.nan,
            "floquet_converged": int(ltp.converged and orbit.converged), "floquet_steps": max(ltp.steps, orbit.steps),
            "orbit_mean": orbit.mean if answered else np.full(4, math.nan),
            "orbit_peak_to_peak": orbit.peak_to_peak if answered else np.full(4, math.nan),
            **{f"stable_{m}": v for m, v in flags.items()}, "verdict_stable": verdict,
            "disagreeing_methods": disagree}


def _rates(prefix: str, rates) -> dict:
    return {f"{prefix}_real": np.real(rates), f"{prefix}_imag": np.imag(rates)}
