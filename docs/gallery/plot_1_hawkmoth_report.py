"""
=================================================
The hawkmoth at hover: trim, derivatives, verdict
=================================================

The full stability report of ``flapdyn analyze`` for the hawkmoth (*Manduca sexta*) of Taha, Hajj
& Nayfeh (2014, *J. Guid. Control Dyn.* 37:970, seed 000): the quasi-steady blade-element loads,
the symmetric flapping trim (SFTC: harmonic stroke, equal wing pitch on both half-strokes, hinge
at the centre of mass) solved for the mean angle of attack so that lift equals weight, the
cycle-averaged stability derivatives by complex step and the eigenvalues of the averaged
(time-invariant) linear system.

The same report then puts every stability method side by side: direct averaging (seed 000),
second-order averaging with its vibrational pitch stiffness (Taha et al. 2020, *Sci. Robot.*
5:eabb1502, seed 001), and Floquet analysis of the time-periodic system, linearized about hover
and about the true periodic orbit, which includes the body's own rocking at the wingbeat. The
methods disagree for this flyer, and saying so is the result.
"""

# %%
# Load the flyer and run the whole analysis
# -----------------------------------------
# ``flapdyn.load_flyer`` reads a shipped, cited flyer file; ``flapdyn.analyze`` trims it with its
# load model and runs every method. It takes a ``Flyer`` (or a load model), not a name.
import matplotlib.pyplot as plt
import numpy as np

import flapdyn

moth = flapdyn.load_flyer("hawkmoth")
print(f"{moth.name}: {moth.description}")
print(f"  R = {1e3 * moth.wing.length:.2f} mm, S = {1e6 * moth.wing.area:.1f} mm^2 (one wing), "
      f"m = {1e3 * moth.body.mass:.3f} g, I_y = {1e7 * moth.body.pitch_inertia:.2f} g cm^2, "
      f"f = {moth.kinematics.frequency:g} Hz, Phi = {np.degrees(moth.kinematics.stroke.amplitude):.1f} deg")

result = flapdyn.analyze(moth)

# %%
# Trim
# ----
# The trim balances the cycle-mean loads. For a harmonic stroke seed 000 gives the closed form
# of the balancing angle of attack; the model reproduces it (24.5 deg). The sensitivity is the
# change of the solved variable for +1 % air density, i.e. +1 % on every aerodynamic load.
tr = result.trim
print(f"trim {tr.method.upper()}, solved for {', '.join(tr.solved_for)}: success = {tr.success}")
for name, value in tr.display_values().items():
    print(f"  {name} = {value:.3f} deg")
print(f"  mean lift / weight = {tr.lift_to_weight:.6f}")
residual = np.array2string(np.asarray(tr.residual), precision=2)
print(f"  residual (mean X / W, (mean Z + W) / W, mean M / (W R)) = {residual}")
for name, change in tr.sensitivity["per_percent_air_density"].items():
    print(f"  sensitivity: {name} changes by {change:+.3f} deg for +1 % air density")

# %%
# Cycle-averaged stability derivatives
# ------------------------------------
# Dimensional derivatives are Jacobian entries per unit mass (X, Z rows) or per unit pitch
# inertia (M row), seed 001 eq. 8; the nondimensional ones follow seed 000 eq. 14 (U_ref the mean
# wing speed at r_2, c_ref the mean chord). The symmetric trim leaves four nonzero: X_u, Z_w,
# M_u and M_q (seed 000 Sec. IV).
units = {"Xu": "1/s", "Xw": "1/s", "Xq": "m/s", "Zu": "1/s", "Zw": "1/s", "Zq": "m/s",
         "Mu": "1/(m s)", "Mw": "1/(m s)", "Mq": "1/s"}
dim = result.derivatives.dimensional()
nd = result.derivatives.nondimensional()
ref = result.derivatives.reference()
print(f"{'':4s} {'dimensional':>12s}  {'unit':8s} {'nondimensional':>14s}")
for name in units:
    d, n = dim[name], nd[name]
    d, n = (0.0 if abs(d) < 1e-9 else d), (0.0 if abs(n) < 1e-9 else n)
    print(f"{name:4s} {d:12.4g}  {units[name]:8s} {n:14.5g}")
print(f"U_ref = {ref['U_ref']:.3f} m/s, c_ref = {1e3 * ref['c_ref']:.2f} mm, t_ref = {1e3 * ref['t_ref']:.2f} ms")

# %%
# The averaged system and its modes
# ---------------------------------
# The averaged matrix acts on (u, w, q, theta): the derivatives plus the rigid-body and gravity
# terms. Its eigenvalues are the modes of direct averaging; the Routh-Hurwitz first column
# gives the same verdict without them.
av = result.averaged
print("A (SI), rows du/dt, dw/dt, dq/dt, dtheta/dt:")
A = np.where(np.abs(av.matrix) < 1e-9, 0.0, av.matrix)     # round-off zeros of the symmetric trim
print(np.array2string(A, precision=4, suppress_small=True))
print(f"{'eigenvalue [1/s]':>24s} {'zeta':>6s} {'omega_n [rad/s]':>15s}  mode")
for mode in av.modes:
    lam = mode.eigenvalue
    print(f"{lam.real:+10.4f} {lam.imag:+10.4f}j {mode.damping_ratio:6.3f} {mode.natural_frequency:15.4g}  "
          f"{mode.motion} ({mode.response})")
column = ", ".join(f"{v:.4g}" for v in av.routh_hurwitz["routh_first_column"])
print(f"Routh-Hurwitz first column: {column} ->", "stable" if av.stable else "unstable")

# %%
# Every method side by side, and the verdict
# ------------------------------------------
# Rates are eigenvalues of the averaged systems or Floquet exponents log(mu)/T of the periodic
# ones [1/s]. The Floquet analysis of the true periodic orbit is the one theory trusts.
st = result.stability
for m in st.methods:
    rates = "no answer" if m.rates is None else ", ".join(f"{r.real:+.3f}{r.imag:+.3f}j" for r in m.rates)
    verdict = {True: "stable", False: "UNSTABLE", None: "-"}[m.stable]
    print(f"{m.label:46s} {verdict:9s} {rates}")
    if m.rates is None and m.note:
        print(f"{'':46s} ({m.note})")
print(f"vibrational pitch stiffness k_theta = {st.pitch_stiffness:.2f} 1/s^2 "
      f"(seed 001 eq. 10 closed form: {st.pitch_stiffness_closed_form:.2f} 1/s^2)")
print(f"flapping frequency / fastest averaged mode = {st.frequency_ratio:.1f}")
orbit = st.orbit
print("periodic orbit peak to peak: "
      f"u {orbit.peak_to_peak[0]:.4f} m/s, w {orbit.peak_to_peak[1]:.4f} m/s, "
      f"q {orbit.peak_to_peak[2]:.1f} rad/s, theta {np.degrees(orbit.peak_to_peak[3]):.2f} deg")
print()
print("Verdict:", st.verdict_text())

# %%
# The eigenvalues of each method
# ------------------------------
# A root-locus style view: every method's rates in the complex plane. Direct averaging,
# second-order averaging and Floquet about hover put all four in the left half-plane; the true
# orbit has one real exponent at +2.8 1/s (doubling in a quarter of a second): the body's
# wingbeat rocking (q by 23 rad/s peak to peak) destabilizes the hover orbit through the
# rigid-body terms -q w and q u.
styles = {"direct_averaging": ("s", "C0"), "second_order_hover": ("o", "C2"),
          "floquet_ltp_hover": ("D", "C1"), "floquet_periodic_orbit": ("^", "C3")}
fig, (ax_eig, ax_mu) = plt.subplots(1, 2, figsize=(10.5, 4.4), layout="constrained")
for m in st.methods:
    if m.key in styles and m.rates is not None:
        marker, color = styles[m.key]
        rates = np.asarray(m.rates)
        ax_eig.plot(rates.real, rates.imag, marker, color=color, ms=8, mfc="none", mew=1.6, label=m.label)
ax_eig.axvline(0.0, color="k", lw=0.8)
ax_eig.axhline(0.0, color="0.6", lw=0.5)
ax_eig.set_xlabel(r"Re $\lambda$ [1/s]")
ax_eig.set_ylabel(r"Im $\lambda$ [rad/s]")
ax_eig.set_title("hawkmoth at hover: eigenvalues / Floquet exponents")
ax_eig.legend(fontsize=7, loc="lower left")

# %%
# Floquet multipliers against the unit circle
# -------------------------------------------
# The multipliers mu = exp(lambda T) of the monodromy matrix: inside the unit circle is stable.
# About hover all four are inside; for the true orbit one leaves it (mu = 1.11 per wingbeat).
circle = np.linspace(0.0, 2.0 * np.pi, 400)
ax_mu.plot(np.cos(circle), np.sin(circle), color="0.4", lw=0.9)
for res, label, (marker, color) in ((st.ltp, "linear periodic system about hover", styles["floquet_ltp_hover"]),
                                    (st.orbit, "true periodic orbit (trusted)", styles["floquet_periodic_orbit"])):
    mu = np.asarray(res.multipliers)
    ax_mu.plot(mu.real, mu.imag, marker, color=color, ms=8, mfc="none", mew=1.6, label=label)
    print(f"{label}: |mu| = {np.array2string(np.abs(mu), precision=4)} "
          f"({res.steps} RK4 steps per period, T = {1e3 * res.period:.2f} ms)")
ax_mu.set_aspect("equal")
ax_mu.set_xlim(0.4, 1.25)
ax_mu.set_ylim(-0.42, 0.42)
ax_mu.set_xlabel(r"Re $\mu$")
ax_mu.set_ylabel(r"Im $\mu$")
ax_mu.set_title("Floquet multipliers and the unit circle")
ax_mu.legend(fontsize=7, loc="lower left")
plt.show()

# %%
# The same from the command line
# ------------------------------
# ``flapdyn analyze`` prints this report for the hawkmoth (``--json`` as one object,
# ``--third-order`` adds third-order averaging, which agrees with Floquet here).
