"""
=====================================================
The pendulum test rig: a flapping-frequency threshold
=====================================================

The Kiani thesis (seed 004, Secs. 4.3-4.5) tests vibrational stabilization on a two-degree-of-
freedom rig: a 13 g flapping mechanism pinned at the end of a 1.8 g rod. The rig is unstable at
12 Hz and stable at 18 Hz (threshold 15 Hz in Sec. 4.4), while a propeller replica with the same
mass, centre of gravity and thrust line is unstable at every voltage.

flapdyn models the rig from Lagrangian mechanics (state gamma, theta, gamma', theta': the rod
angle from the bottom and the body pitch), with the mechanism's wing as a quasi-steady
blade-element load model (Taha, Hajj & Nayfeh 2014), and runs on it the same three methods as
on a flyer: direct averaging, second-order averaging and Floquet analysis of the true periodic
orbit. The thesis gives only the masses and two static balances: the rod length, CG offset,
inertia, friction and the mechanism's wing are estimates, each marked in the rig file
(``docs/rig.md``), so the numbers below are those of the model with these estimates.
"""

# %%
# The rig file
# ------------
import matplotlib.pyplot as plt
import numpy as np

from flapdyn.models.rig import load_rig
from flapdyn.studies.rig import threshold_study

rig = load_rig("kiani_rig")
g = rig.geometry
print(f"body m = {1e3 * g.body_mass:g} g, rod {1e3 * g.rod_mass:g} g x {100 * g.rod_length:g} cm, "
      f"CG {1e3 * g.cg_offset:g} mm behind the pin, thrust line {1e3 * g.thrust_offset:.2f} mm above it, "
      f"inclined {np.degrees(g.thrust_inclination):+.2f} deg; I_b = {g.body_inertia:g} kg m^2")
for key in ("rig.rod_length", "rig.cg_offset", "rig.body_inertia"):
    source, note = rig.citations[key]
    print(f"  {key}: {note[:90]}...")

# %%
# A coarse frequency scan and the propeller
# -----------------------------------------
# Every method at 8 flapping frequencies from 8 to 22 Hz, each started from the previous
# equilibrium (continuation); sign changes of the growth rate are refined by brentq, so the
# thresholds do not depend on the grid. The propeller, a time-invariant drive, runs at six
# thrusts (as fractions of the pendulum weight), its verdict by the same Floquet code.
study = threshold_study(rig, frequencies=np.arange(8.0, 22.01, 2.0), thrust_fractions=np.linspace(0.1, 1.2, 6))
report = study.as_dict(rig)
scan = report["scan"]
print(f"{'f [Hz]':>7s} {'thrust [N]':>10s} {'gamma_e':>8s} {'theta_e':>8s} "
      f"{'direct':>8s} {'2nd ord':>8s} {'Floquet':>8s}")
for i, f in enumerate(scan["frequency_hz"]):
    print(f"{f:7.1f} {scan['mean_thrust_n'][i]:10.4f} {scan['gamma_deg'][i]:7.1f}d {scan['theta_deg'][i]:7.1f}d "
          f"{scan['growth_rate_direct'][i]:+8.3f} {scan['growth_rate_second_order'][i]:+8.3f} "
          f"{scan['growth_rate_floquet'][i]:+8.3f}")
print("(growth rates [1/s]: largest real part of the eigenvalues / Floquet exponents; < 0 stable)")
for method in ("direct", "second_order", "floquet"):
    lo, hi = report["threshold_hz"][method], report["stable_band_upper_hz"][method]
    band = "none" if lo is None else f"{lo:.2f} Hz" + ("" if hi is None else f" up to {hi:.2f} Hz")
    print(f"stable band by {method.replace('_', ' ')}: from {band}")

prop = report["propeller"]
print("propeller: gamma_e [deg] and Floquet growth rate [1/s]:",
      ", ".join(f"{ge:.1f}: {r:+.3f}" for ge, r in zip(prop["gamma_deg"], prop["growth_rate"])))
print(f"propeller stable at some thrust: {prop['stable']}; "
      f"its multipliers equal exp(eigenvalues T): {prop['multipliers_equal_exp_eigenvalues_T']}")

# %%
# Reading it: the model has a finite threshold between the thesis's unstable 12 Hz and its
# 15 Hz, and the three methods agree on it to a fraction of a hertz: the wingbeat shakes this
# 25 cm pendulum by millimetres, too little for a Kapitza-like stiffness. What stabilizes the
# model is the equilibrium the mean thrust selects. The stable band closes again near 16.4 Hz,
# where the pendulum approaches the top and gravity no longer stiffens it, so the model does
# not reproduce the stable 18 Hz case; and the propeller, compared at the same equilibrium angle,
# behaves like the flapping rig rather than being unstable everywhere. ``docs/rig.md`` shows
# that the mechanism's wing masses, not in the thesis, can change this verdict.

# %%
# Growth rate against frequency, and the propeller by equilibrium angle
# ---------------------------------------------------------------------
fig, (ax_f, ax_p) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
for method, label, style in (("direct", "direct averaging", "-o"), ("second_order", "second-order averaging", "--s"),
                             ("floquet", "Floquet (true orbit)", ":^")):
    line, = ax_f.plot(scan["frequency_hz"], scan[f"growth_rate_{method}"], style, ms=4, label=label)
    for edge in (report["threshold_hz"][method], report["stable_band_upper_hz"][method]):
        if edge is not None:
            ax_f.axvline(edge, color=line.get_color(), lw=0.6, alpha=0.6)
for obs in report["observations"]:
    if obs["drive"] == "flapping" and obs["frequency_hz"] is not None:
        ax_f.annotate("thesis: " + ("stable" if obs["stable"] else "unstable"), (obs["frequency_hz"], 0.0),
                      xytext=(0, 18), textcoords="offset points", ha="center", fontsize=7,
                      arrowprops={"arrowstyle": "->", "lw": 0.6})
ax_f.axhline(0.0, color="0.5", lw=0.8)
ax_f.set_xlabel("flapping frequency [Hz]")
ax_f.set_ylabel("growth rate [1/s] (< 0 stable)")
ax_f.set_title("flapping rig (kiani_rig)")
ax_f.legend(fontsize=8)

ax_p.plot(prop["gamma_deg"], prop["growth_rate"], "-o", ms=4, color="C3", label="propeller (time-invariant)")
ax_p.plot(scan["gamma_deg"], scan["growth_rate_floquet"], ":^", ms=4, color="C2", label="flapping, Floquet")
ax_p.axhline(0.0, color="0.5", lw=0.8)
ax_p.set_xlabel(r"equilibrium pendulum angle $\gamma_e$ [deg]")
ax_p.set_ylabel("growth rate [1/s]")
ax_p.set_title("propeller vs flapping, by equilibrium angle")
ax_p.legend(fontsize=8)
plt.show()

# %%
# ``flapdyn rig threshold --plot FILE.png`` runs the default, finer scan (8 to 22 Hz in 1 Hz
# steps, twelve propeller thrusts).
