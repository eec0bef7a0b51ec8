"""Plain-text terminal report of an Analysis (compute first, render second).

The sections are built from public row and line functions (``flyer_rows``, ``trim_lines``,
``derivative_rows``, ``mode_rows``, ``method_rows``, ...) that return the formatted strings; the
HTML report (interfaces.html_report) lays out the same strings, so both show the same numbers.
"""

from __future__ import annotations

import math

import numpy as np

from flapdyn.studies.derivatives import NAMES
from flapdyn.studies.report import DIMENSIONAL_UNITS, Analysis, leading_response, mean_angle_of_attack

STATE_LABELS = ("u", "w", "q", "theta")
ROUND_OFF = 1e-10   # relative size below which a value is printed as 0 (JSON keeps the raw value)


def render(an: Analysis) -> str:
    f = an.flyer
    lines = [f"flapdyn analyze: {f.name}" + (f" - {f.description}" if f.description else "")]
    if f.sources.get("file"):
        lines.append(f"  data file: {f.sources['file']}")
    lines += ["", *_flyer_lines(an), "", *trim_lines(an.trim), "", *_derivative_lines(an), "",
              *_matrix_lines(an), "", *_mode_lines(an), "", *routh_lines(an), "", *_verdict_lines(an)]
    if an.stability is not None:
        lines += ["", *_comparison_lines(an)]
    return "\n".join(lines) + "\n"


def _flyer_lines(an: Analysis) -> list[str]:
    return ["Flyer", *(f"  {label:<11} {text}" for label, text in flyer_rows(an.flyer, an.model))]


def flyer_rows(flyer, model) -> list[tuple[str, str]]:
    """(label, text) rows describing the flyer: wing, body, kinematics, air and the load model.

    Parameters
    ----------
    flyer : flapdyn.models.flyer.Flyer
        The (trimmed) flyer.
    model : load model
        The load model bound to it (its ``summary()`` is shown).

    Returns
    -------
    list of (str, str)
        Labels ``wing``, ``body``, ``kinematics``, ``air``, ``loads`` and their formatted text.
    """
    w, b, k = flyer.wing, flyer.body, flyer.kinematics
    return [("wing", f"R {w.length * 1e3:.2f} mm, S {w.area * 1e6:.1f} mm^2 (one wing), mean chord "
                     f"{w.mean_chord * 1e3:.2f} mm, AR {w.aspect_ratio:.3f}, {w.chord_law.describe()}, "
                     f"C_La {w.lift_slope:.3f} /rad"),
            ("body", f"m {b.mass * 1e3:.4g} g, I_y {b.pitch_inertia * 1e7:.4g} g cm^2, x_h "
                     f"{b.hinge_offset * 1e3:.3g} mm, hinge at {b.hinge_chord_fraction * 100:.3g} % chord "
                     f"(dx = {b.cp_offset:+.3g} chord behind the quarter chord)"),
            ("kinematics", k.describe()),
            ("air", f"rho {flyer.environment.air_density:.4g} kg/m^3, g {flyer.environment.gravity:.4g} m/s^2"),
            ("loads", model.summary())]


def trim_lines(tr) -> list[str]:
    """The trim section: a heading line, then indented detail lines.

    Parameters
    ----------
    tr : flapdyn.studies.trim.TrimResult
        The trim (or the flyer analysed as given, method ``none``).

    Returns
    -------
    list of str
        Heading (method, solved variables, balanced or not), alpha_m [deg], amplitude [deg],
        offset [deg], f [Hz], mean lift / weight, the solved values and their sensitivity to air
        density.
    """
    k = tr.flyer.kinematics
    state = "balanced" if tr.success else "NOT balanced"
    head = (f"Trim ({tr.method.upper()}, solved for {', '.join(tr.solved_for)}): {state}" if tr.method != "none"
            else f"Trim: none, analysed as given: {state}")
    out = [head,
           f"  alpha_m {math.degrees(mean_angle_of_attack(tr.flyer)):.3f} deg, amplitude "
           f"{math.degrees(k.stroke.amplitude):.3f} deg, offset {math.degrees(k.stroke.offset):.3f} deg, "
           f"f {k.frequency:.4g} Hz, mean lift / weight {tr.lift_to_weight:.6f}"]
    pitch = k.pitch
    if hasattr(pitch, "downstroke") and not getattr(pitch, "symmetric", True):
        out.append(f"  alpha_d {math.degrees(pitch.downstroke):.3f} deg, alpha_u {math.degrees(pitch.upstroke):.3f} deg")
    if tr.values and tr.initial:
        start = tr.display_values("initial")
        parts = [f"{k} {v:.4g} {'Hz' if k == 'frequency' else 'deg'} (data file {start[k]:.4g})"
                 for k, v in tr.display_values().items()]
        out.append("  solved: " + ", ".join(parts))
    sens = tr.sensitivity.get("per_percent_air_density", {})
    if sens:
        parts = [f"{name} {value:+.3g} {'Hz' if name == 'frequency' else 'deg'}" for name, value in sens.items()]
        out.append("  sensitivity to +1 % air density (all aerodynamic loads): " + ", ".join(parts))
    if not tr.success and tr.reason:
        out.append(f"  {tr.reason}")
    return out


def _derivative_lines(an: Analysis) -> list[str]:
    out = ["Cycle-averaged stability derivatives",
           f"  {'':4} {'dimensional':>14}  {'unit':<8} {'nondimensional':>15}"]
    for name, dim, unit, nd in derivative_rows(an):
        out.append(f"  {name:4} {dim:>14}  {unit:<8} {nd:>15}")
    return out + [f"  {line}" for line in derivative_notes(an)]


def derivative_rows(an: Analysis) -> list[tuple[str, str, str, str]]:
    """The cycle-averaged stability derivatives as formatted strings.

    Parameters
    ----------
    an : flapdyn.studies.report.Analysis

    Returns
    -------
    list of (str, str, str, str)
        (name, dimensional value, its unit, nondimensional value) per derivative in the order
        Xu, Xw, Xq, Zu, Zw, Zq, Mu, Mw, Mq; dimensional values are the Jacobian entries (SI: 1/s,
        m/s or 1/(m s)), nondimensional ones follow seed 000 eq. 14; round-off (below 1e-10 of the
        largest entry of the row) is shown as 0.
    """
    d = an.derivatives
    dim, nd = d.dimensional(), d.nondimensional()
    return [(name, f"{_clean(dim, name):.5g}", DIMENSIONAL_UNITS[name], f"{_clean(nd, name):.5g}") for name in NAMES]


def derivative_notes(an: Analysis) -> list[str]:
    """The conventions of the derivatives (U_ref [m/s], c_ref [mm]) and the analytic check.

    Parameters
    ----------
    an : flapdyn.studies.report.Analysis

    Returns
    -------
    list of str
        One or two sentences.
    """
    ref = an.derivatives.reference()
    out = [f"dimensional = Jacobian entries (X_u = (1/m) dX/du, M_u = (1/I_y) dM/du, ...); nondimensional: "
           f"seed 000 eq. 14 with U_ref = {ref['U_ref']:.4g} m/s (mean speed at r2), c_ref = "
           f"{ref['c_ref'] * 1e3:.4g} mm"]
    check = an.analytic_check()
    if check["applicable"]:
        out.append(f"check: the analytic G(t) of seed 000 eq. 7 (corrected, docs/validation.md) agrees with the "
                   f"complex step to {check['max_relative_difference']:.1e}")
    return out


def _clean(values: dict, name: str) -> float:
    """Show as 0 a derivative that is round-off (below 1e-10 of the largest one in its row)."""
    row = [abs(v) for k, v in values.items() if k[0] == name[0]]
    return 0.0 if abs(values[name]) < ROUND_OFF * max(row) else values[name]


def _matrix_lines(an: Analysis) -> list[str]:
    out = ["Averaged linear system d/dt [u, w, q, theta] = A [u, w, q, theta] (SI)"]
    out.append("  " + " ".join(f"{s:>10}" for s in STATE_LABELS))
    for row, s in zip(matrix_rows(an), STATE_LABELS):
        out.append("  " + " ".join(f"{v:>10}" for v in row) + f"   d{s}/dt")
    return out


def matrix_rows(an: Analysis) -> list[list[str]]:
    """The averaged system matrix A (SI, state [u, w, q, theta]) as rows of formatted entries,
    round-off (below 1e-10 of the row's largest entry) shown as 0.

    Parameters
    ----------
    an : flapdyn.studies.report.Analysis

    Returns
    -------
    list of list of str
        Four rows (du/dt, dw/dt, dq/dt, dtheta/dt) of four entries.
    """
    A = an.averaged.matrix.copy()
    A[np.abs(A) < ROUND_OFF * np.abs(A).max(axis=1, keepdims=True)] = 0.0
    return [[f"{v:.4g}" for v in row] for row in A]


MODE_COLUMNS = ("eigenvalue [1/s]", "zeta", "omega_n", "period", "t_double/half", "response", "mode")


def _mode_lines(an: Analysis) -> list[str]:
    out = ["Eigenvalues of the averaged system (response: the classes of seed 003 Fig. 2)",
           f"  {'eigenvalue [1/s]':<24} {'zeta':>7} {'omega_n':>9} {'period':>9} {'t_double/half':>15}  "
           f"{'response':<22}  mode"]
    for text, zeta, omega, period, th, response, motion in mode_rows(an):
        out.append(f"  {text:<24} {zeta:>7} {omega:>9} {period:>9} {th:>15}  {response:<22}  {motion}")
    return out


def mode_rows(an: Analysis) -> list[tuple[str, ...]]:
    """The modes of the averaged system, least stable first, as formatted strings.

    Parameters
    ----------
    an : flapdyn.studies.report.Analysis

    Returns
    -------
    list of tuple of str
        Per mode (columns ``MODE_COLUMNS``): eigenvalue [1/s] (a complex pair once, as
        a +/- b i), damping ratio, natural frequency [rad/s], period [s], time to double or half
        [s], response class (seed 003 Fig. 2) and the motion in words.
    """
    out = []
    for m in an.averaged.modes:
        lam = m.eigenvalue
        text = f"{lam.real:.4g} +/- {abs(lam.imag):.4g}i" if m.is_oscillatory else f"{lam.real:.4g}"
        period = f"{m.period:.3g} s" if m.is_oscillatory else "-"
        if m.stability == "neutral":
            th, zeta = "neutral", "-"
        else:
            th = f"{'double' if m.stability == 'unstable' else 'half'} {m.time_to_double_or_half:.3g} s"
            zeta = f"{m.damping_ratio:.3f}"
        out.append((text, zeta, f"{m.natural_frequency:.4g}", period, th, m.response, m.motion))
    return out


def routh_lines(an: Analysis) -> list[str]:
    """The Routh-Hurwitz first column of the averaged system and, for the SFTC structure, the
    conditions of seed 000 eq. 17.

    Parameters
    ----------
    an : flapdyn.studies.report.Analysis

    Returns
    -------
    list of str
        A heading line and, where it applies, an indented line of the eq. 17 terms.
    """
    rh = an.averaged.routh_hurwitz
    col = ", ".join(f"{c:.4g}" for c in rh["routh_first_column"])
    out = [f"Routh-Hurwitz first column: {col} "
           f"({'all positive: stable' if all(c > 0 for c in rh['routh_first_column']) else 'sign change: unstable'})"]
    eq17 = dict(rh["seed000_eq17"])
    if eq17.pop("applicable"):
        out.append("  seed 000 eq. 17 (SFTC structure): " + ", ".join(f"{k} = {v:.4g}" for k, v in eq17.items()))
    return out


def _verdict_lines(an: Analysis) -> list[str]:
    return averaging_lines(an) + [f"Warning: {w}" for w in an.warnings()]


def averaging_lines(an: Analysis) -> list[str]:
    """The validity of averaging (flapping over the fastest averaged mode), the reduced-order
    modes of seed 003 Sec. 3.1 and the direct-averaging verdict.

    Parameters
    ----------
    an : flapdyn.studies.report.Analysis

    Returns
    -------
    list of str
        Lines; indented ones continue the one before.
    """
    val = an.averaging_validity()
    out = [f"Averaging validity: flapping {val['flapping_rad_s']:.4g} rad/s is {val['ratio']:.1f} x the fastest "
           "averaged mode"]
    out += ["Reduced-order modes (seed 003 Sec. 3.1): " + line if i == 0 else "  " + line
            for i, line in enumerate(x for x in an.reduced_order().lines() if not x.startswith("warning:"))]
    out.append(direct_averaging_line(an))
    return out


def direct_averaging_line(an: Analysis) -> str:
    """"Direct averaging: stable at hover" and the like (where, least stable mode, time to double).

    Parameters
    ----------
    an : flapdyn.studies.report.Analysis

    Returns
    -------
    str
    """
    a = an.averaged
    where = ("at hover" if an.flyer.flight.hover else "at the trim state") if an.trim.success else (
        f"about chi = 0, which is NOT an equilibrium (mean lift / weight {an.trim.lift_to_weight:.3g})")
    unstable = [m for m in a.modes if m.stability == "unstable"]
    neutral = [m for m in a.modes if m.stability == "neutral"]
    if unstable:
        m = unstable[0]
        return (f"Direct averaging: unstable {where}; least stable mode {m.motion}, "
                f"time to double {m.time_to_double_or_half:.3g} s")
    if neutral:
        return f"Direct averaging: neutrally stable {where} ({neutral[0].motion} has a zero real part)"
    return f"Direct averaging: stable {where}"


def _rates_text(rates) -> str:
    """Rates with conjugate pairs shown once as a +/- b i; an unpaired complex rate (a negative real
    Floquet multiplier gives Im = pi / T) is shown with its own sign."""
    rates = list(rates)
    parts, used = [], [False] * len(rates)
    for i, z in enumerate(rates):
        if used[i]:
            continue
        used[i] = True
        tol = 1e-9 * max(1.0, abs(z))
        if abs(z.imag) <= tol:
            parts.append(f"{z.real:+.4g}")
            continue
        mate = next((j for j, y in enumerate(rates) if not used[j] and abs(y - z.conjugate()) <= tol), None)
        if mate is None:
            parts.append(f"{z.real:+.4g} {'+' if z.imag > 0 else '-'} {abs(z.imag):.4g}i")
        else:
            used[mate] = True
            parts.append(f"{z.real:+.4g} +/- {abs(z.imag):.4g}i")
    return ", ".join(parts)


METHOD_COLUMNS = ("method", "rates", "stable (least stable mode; its response, seed 003 Fig. 2)")


def _comparison_lines(an: Analysis) -> list[str]:
    out = ["Stability by method (eigenvalues of the averaged systems, Floquet exponents of the time-periodic system; 1/s)",
           f"  {'method':<46} {'rates':<44} stable (least stable mode; its response, seed 003 Fig. 2)"]
    for label, rates, verdict in method_rows(an):
        out.append(f"  {label:<46} {rates:<44} {verdict}")
    out += [f"  {line}" for line in comparison_notes(an)]
    out.append(f"Verdict: {an.stability.verdict_text()}")
    return out


def method_rows(an: Analysis) -> list[tuple[str, str, str]]:
    """Every stability method side by side (empty without the stability report).

    Parameters
    ----------
    an : flapdyn.studies.report.Analysis

    Returns
    -------
    list of (str, str, str)
        (method label, its rates [1/s] - eigenvalues of the averaged systems or Floquet exponents
        - and its answer: "yes (...)", "NO (...)" or "-" when the method gave none).
    """
    st = an.stability
    if st is None:
        return []
    out = []
    for m in st.methods:
        label = m.label + (" (trusted)" if m.key == "floquet_periodic_orbit" else "")
        if m.rates is None:
            rates, verdict = ("no equilibrium found (below)" if "equilibrium" in m.key else "no answer (below)"), "-"
        else:
            rates = _rates_text(m.rates)
            lead = leading_response(m.rates)
            verdict = (f"yes ({lead})" if m.stable else f"NO ({m.dominant}; {lead})" if m.dominant
                       else f"NO ({lead})")
        out.append((label, rates, verdict))
    return out


def comparison_notes(an: Analysis) -> list[str]:
    """The lines under the method table: the pitch stiffness k_theta [1/s^2], equilibria that
    were not found, the periodic orbit's mean and peak-to-peak state, the Floquet notes.

    Parameters
    ----------
    an : flapdyn.studies.report.Analysis

    Returns
    -------
    list of str
        Sentences (empty without the stability report).
    """
    st = an.stability
    if st is None:
        return []
    out = [f"pitch stiffness k_theta = {st.pitch_stiffness:.4g} 1/s^2 from -(Lambda_1 + Lambda_2)[q, theta] at {st.where}; "
           + (f"seed 001 eq. 10 closed form {st.pitch_stiffness_closed_form:.4g} 1/s^2"
              if math.isfinite(st.pitch_stiffness_closed_form) else "seed 001 eq. 10 closed form: hover only")]
    for label, eq in (("second-order", st.second_order_equilibrium), ("third-order", st.third_order_equilibrium)):
        if eq is not None and not eq.converged:
            out.append(f"{label} averaging: {eq.note}")
    orbit = st.orbit
    if orbit.mean is not None:
        names = ("u", "w", "q", "theta")
        units = ("m/s", "m/s", "rad/s", "deg")
        conv = (1.0, 1.0, 1.0, 180 / math.pi)
        shown = np.where(np.abs(orbit.mean) < 1e-9 * np.maximum(orbit.peak_to_peak, 1e-300), 0.0, orbit.mean)
        mean = ", ".join(f"{n} {v * c:.3g} {u}" for n, v, u, c in zip(names, shown, units, conv))
        p2p = ", ".join(f"{n} {v * c:.3g} {u}" for n, v, u, c in zip(names, orbit.peak_to_peak, units, conv))
        label = ("periodic orbit" if st.trusted.stable is not None
                 else "no periodic orbit; Newton's last iterate (not an orbit)")
        out.append(f"{label}: mean {mean}; peak-to-peak {p2p}")
    for label, res in ((f"Floquet about {st.where}", st.ltp), ("Floquet of the orbit", orbit)):
        if res.note:
            out.append(f"{label}: {res.note}")
    return out
