"""
========================================
A pitch disturbance of the hovering moth
========================================

What the eigenvalues predict, checked by integrating the nonlinear time-periodic equations of
motion of the trimmed hawkmoth (seed 001 eq. 1; Taha, Kiani, Hedrick & Greeter 2020, *Sci.
Robot.* 5:eabb1502, Fig. 2B). A nose-up pitch disturbance theta0 is added at t = 0 to the state
of the periodic orbit, the body's own periodic motion at the wingbeat, and the flyer is followed
for 30 wingbeats with the quasi-steady blade-element loads of Taha, Hajj & Nayfeh (2014, seed
000), linearized at the trim state.

Next to the full response the simulation integrates the two averaged systems from the same
initial state: direct averaging (Lambda_1, seed 000) and second-order averaging
(Lambda_1 + Lambda_2, seed 001). By chronological averaging they approximate the state at the
start of each wingbeat, x(kT). Whether they follow the full response is the question of the
example; the Floquet exponent of the true orbit (+2.83 1/s, ``flapdyn analyze``) says they will
not for long.
"""

# %%
# Trim and simulate
# -----------------
# ``simulate_flyer`` takes the trimmed load model and disturbances [u, w, q, theta] in SI;
# ``flapdyn.disturbance`` converts from m/s, deg/s and deg. Two runs: 1 deg (small enough to
# stay in the linear range and give a growth rate) and 5 deg.
import matplotlib.pyplot as plt
import numpy as np

import flapdyn
from flapdyn.interfaces import plots

moth = flapdyn.load_flyer("hawkmoth")
analysis = flapdyn.analyze(moth)
floquet_rate = analysis.stability.orbit.exponents.real.max()
print(f"trimmed at alpha = {analysis.trim.display_values()['alpha']:.2f} deg; "
      f"Floquet exponent of the true orbit {floquet_rate:+.3f} 1/s (doubles in {np.log(2) / floquet_rate:.3f} s)")

disturbances = [flapdyn.disturbance(theta0_deg=1.0), flapdyn.disturbance(theta0_deg=5.0)]
ds = flapdyn.simulate_flyer(analysis.model, disturbances, cycles=30)
T = ds.attrs["period_s"]
orbit0 = ds["orbit_state"].values           # x*(0) in SI: u, w [m/s], q [rad/s], theta [rad]
print(f"periodic orbit at t = 0: u {orbit0[0]:+.4f} m/s, w {orbit0[1]:+.4f} m/s, q {orbit0[2]:+.2f} rad/s, "
      f"theta {np.degrees(orbit0[3]):+.2f} deg (the disturbance is added to this state)")
print(f"{ds.sizes['run']} runs, {ds.sizes['time']} samples each over {30 * T:.3f} s (T = {1e3 * T:.2f} ms), "
      f"loads: {ds.attrs['loads_model']}")

# %%
# How each run went
# -----------------
# ``classify_runs`` reads the stroboscopic deviation from the orbit, x(kT) - x*(0) scaled by
# U_ref and c, and fits a growth rate where the deviation stays in the linear range.
for theta0, status in zip((1.0, 5.0), flapdyn.classify_runs(ds)):
    rate = "none" if not np.isfinite(status.growth_rate) else f"{status.growth_rate:+.3f} 1/s"
    print(f"theta0 = {theta0:g} deg: {status.status}; fitted growth rate {rate}")
    print(f"    {status.reason}")
    if not np.isfinite(status.growth_rate):
        print(f"    (no rate: {status.growth_rate_note})")

# %%
# The full response against the averaged prediction
# -------------------------------------------------
# State at the start of each wingbeat, x(kT), which is what averaging approximates, for the
# 5 deg run: full system, Lambda_1 and Lambda_1 + Lambda_2, theta in deg and u in m/s. At
# t = 0 theta is the orbit's theta*(0) plus the 5 deg.
run = 1
k = np.arange(0, 31, 5)
idx = np.searchsorted(ds["time"].values, k * T - 1e-12)
full_theta = np.degrees(ds["theta"].values[run, idx])
full_u = ds["u"].values[run, idx]
lam1 = ds["averaged_lambda1"].values[run][idx]        # (time, state) in SI
lam2 = ds["averaged_lambda2"].values[run][idx]
print(f"{'t [s]':>7s} {'theta full':>11s} {'Lambda1':>8s} {'Lambda1+2':>9s}   "
      f"{'u full':>8s} {'Lambda1':>8s} {'Lambda1+2':>9s}")
for j, kk in enumerate(k):
    print(f"{kk * T:7.3f} {full_theta[j]:10.2f}d {np.degrees(lam1[j, 3]):7.2f}d {np.degrees(lam2[j, 3]):8.2f}d   "
          f"{full_u[j]:8.4f} {lam1[j, 0]:8.4f} {lam2[j, 0]:9.4f}")

# %%
# Time histories
# --------------
# ``flapdyn.interfaces.plots.plot_time_history`` draws the full response (thin line), its
# per-wingbeat means (circles) and the averaged responses. The averaged systems predict a
# lightly damped pitch-surge oscillation; the full response drifts away nose-up and backward,
# at the Floquet rate of the orbit.
fig, axes = plt.subplots(2, 2, figsize=(11, 6.2), sharex=True, layout="constrained")
for col, r in enumerate((0, 1)):
    plots.plot_time_history(ds, ("theta", "u"), ax=axes[:, col], run=r, legend=(col == 1),
                            title=plots.disturbance_label(ds, r))
plt.show()

# %%
# The fitted growth rate of the 1 deg run against Floquet
# -------------------------------------------------------
# The 1 deg run stays in the linear range for most of the 30 wingbeats, so its deviation from
# the orbit grows at the orbit's leading Floquet exponent.
rates = flapdyn.classify_runs(ds)
fitted = rates[0].growth_rate
if np.isfinite(fitted):
    print(f"fitted {fitted:+.3f} 1/s against Floquet {floquet_rate:+.3f} 1/s "
          f"({100 * (fitted / floquet_rate - 1):+.1f} %)")
