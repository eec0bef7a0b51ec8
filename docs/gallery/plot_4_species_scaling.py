"""
===================================================
Scaling of vibrational stabilization across species
===================================================

Taha, Kiani, Hedrick & Greeter (2020, *Sci. Robot.* 5:eabb1502, seed 001, Fig. 8) compare the
stability of hovering flyers from a 26 Hz hawkmoth to a 385 Hz parasitic wasp: direct averaging
(the time-invariant approximation of Taha, Hajj & Nayfeh 2014) against second-order averaging,
whose extra terms carry the vibrational stabilization of the wingbeat. The measure is the largest
real part of the eigenvalues divided by the flapping frequency, so flyers of every size share an
axis.

``flapdyn.run_scaling`` evaluates the shipped flyer files of the figure (SFTC trim of alpha,
hinge at the centre of mass, the quasi-steady blade-element loads of seed 000) and adds Floquet
analysis of the true periodic orbit, which the paper does not compute. Several files carry
recalled or estimated morphology (each says which in its citations), so the numbers are a
property of the model and these files, not a measurement.
"""

# %%
# Run the study
# -------------
# One in-process evaluation per flyer (too small a job for a cluster); the result is an xarray
# Dataset along ``flyer``. A flyer whose trim fails keeps its row with the reason.
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import NullFormatter, ScalarFormatter

import flapdyn

ds = flapdyn.run_scaling()
print(f"{ds.sizes['flyer']} flyers; loads: {ds.attrs['loads_model']} {ds.attrs['loads_parameters']}")

order = np.argsort(ds["frequency_hz"].values)
names = ds["flyer"].values[order]
f = ds["frequency_hz"].values[order]
alpha = ds["alpha_m_deg"].values[order]
direct = ds["leading_direct_over_f"].values[order]
second = ds["leading_second_over_f"].values[order]
orbit = ds["leading_floquet_orbit_over_f"].values[order]
ratio = ds["frequency_ratio"].values[order]
status = ds["status"].values[order]
reason = ds["reason"].values[order]

print(f"{'flyer':15s} {'f [Hz]':>7s} {'alpha_m':>8s} {'direct/f':>9s} {'2nd/f':>8s} {'orbit/f':>8s} {'f/f_body':>8s}")
for i, name in enumerate(names):
    if status[i] != 0:
        print(f"{name:15s} {f[i]:7.1f}  does not trim: {reason[i]}")
        continue
    print(f"{name:15s} {f[i]:7.1f} {alpha[i]:7.2f}d {direct[i]:+9.4f} {second[i]:+8.4f} {orbit[i]:+8.4f} "
          f"{ratio[i]:8.1f}")
print("(largest real part of the eigenvalues / Floquet exponents [1/s] over f [Hz]; above 0 unstable)")

# %%
# What to read off
# ----------------
# For the fast flyers (120-240 Hz) second-order averaging is less unstable than direct averaging:
# the vibrational terms stabilize, as the paper finds, and the gap shrinks as the frequency
# grows. There the wingbeat is 50-75 times the fastest body mode and Floquet of the true orbit
# stays close to second-order averaging (within 0.006 in rate / f) and a little more stable still. For
# the hawkmoth, hummingbird and cranefly the ratio is only 10-30 and the true orbit is far more
# unstable than either averaging order says.
faster = (f > 100) & (status == 0)
gain = direct[faster] - second[faster]
print(f"flyers above 100 Hz: second-order averaging lowers the leading rate / f by "
      f"{gain.min():.4f} to {gain.max():.4f} (direct minus second order); "
      f"|Floquet - second order| / f <= {np.max(np.abs(orbit[faster] - second[faster])):.4f}")
slow = (f < 100) & (status == 0)
print("flyers below 100 Hz: Floquet of the orbit minus second order, over f: "
      + ", ".join(f"{n} {d:+.3f}" for n, d in zip(names[slow], orbit[slow] - second[slow])))

# %%
# The scaling chart
# -----------------
# Left: the normalized leading rate by method, flyers in order of frequency (seed 001 Fig. 8 with
# the Floquet column added). Right: the averaging premise, the flapping frequency over the
# fastest averaged body mode, against the frequency; the dashed line is the factor of 10 below
# which averaging is not to be trusted (Taylor & Thomas 2002).
fig, (ax, ax_ratio) = plt.subplots(1, 2, figsize=(12, 4.4), width_ratios=(1.6, 1.0), layout="constrained")
x = np.arange(len(names))
for k, (values, label, marker, color) in enumerate(((direct, "direct averaging", "s", "C0"),
                                                    (second, "second-order averaging", "o", "C2"),
                                                    (orbit, "Floquet of the true orbit", "^", "C3"))):
    ax.plot(x + (k - 1) * 0.15, values, marker, color=color, ms=7, label=label)
for i in np.flatnonzero(status != 0):
    ax.annotate("does not\ntrim", (x[i], 0.0), ha="center", va="center", fontsize=7, color="0.4")
ax.axhline(0.0, color="k", lw=0.7)
ax.set_yscale("symlog", linthresh=0.005)
ax.set_xticks(x, [f"{n}\n{fv:g} Hz" for n, fv in zip(names, f)], fontsize=7)
ax.set_ylabel(r"max Re $\lambda$ / f  (symlog)")
ax.set_title("vibrational stabilization across species (seed 001 Fig. 8)", fontsize=10)
ax.legend(fontsize=8)

good = status == 0
ax_ratio.semilogx(f[good], ratio[good], "o", color="C4")
for j, (n, fv, rv) in enumerate(zip(names[good], f[good], ratio[good])):
    ax_ratio.annotate(n, (fv, rv), fontsize=7, xytext=(4, 4 if j % 2 else -10), textcoords="offset points")
ax_ratio.xaxis.set_major_formatter(ScalarFormatter())
ax_ratio.xaxis.set_minor_formatter(NullFormatter())
ax_ratio.set_xticks([25, 50, 100, 200])
ax_ratio.set_ylim(0.0, None)
ax_ratio.axhline(10.0, color="k", ls="--", lw=0.8)
ax_ratio.set_xlabel("flapping frequency f [Hz]")
ax_ratio.set_ylabel(r"2$\pi$f / fastest averaged |$\lambda$|")
ax_ratio.set_title("is the wingbeat fast enough to average?", fontsize=10)
plt.show()

# %%
# ``flapdyn study scaling --out DIR`` writes the same Dataset (NetCDF) and chart.
