"""
=====================================
A force surrogate from a force source
=====================================

The hindwing paper (seed 002: the stability of a hovering *Agrius convolvuli* hawkmoth on forces
from CFD) does not couple the flow solver to the body. It runs the flapping wing at a few constant
perturbations of the body velocity (u, w, q), and fits the periodic force histories with a
surrogate (its eqs 5-6)::

    F_i(t; p) = F_ie(t) + sum_j C_ij(t) p_j + sum_j D_ij(t) p_j^2,   i = X, Z, M,  j = u, w, q,

each coefficient a Fourier series of order 10 in the wingbeat phase, with the dimensionless
perturbation p = (du/U_ref, dw/U_ref, dq C_m/U_ref). The surrogate then becomes a load model for
the 3-DoF body.

Here the force source is flapdyn's quasi-steady blade-element model (Taha, Hajj & Nayfeh 2014,
seed 000), so the surrogate can be checked against the model it was fitted to: on the narrow
design (``|p_u|, |p_w| <= 0.025``) its linear terms are the source's derivatives at the trim state.
A CFD table or a vortex-lattice solver plugs in as another source (``docs/surrogate-sources.md``).
"""

# %%
# Trim, run the design, fit
# -------------------------
# ``make_source`` wraps a load model as a force source; ``fit_surrogate`` runs it at the trim
# state and along one axis at a time (25 runs for the narrow design) and identifies the
# coefficients by least squares.
import json

import matplotlib.pyplot as plt
import numpy as np

import flapdyn
from flapdyn.aero.surrogate import SurrogateModel
from flapdyn.studies.surrogate.design import PerturbationDesign
from flapdyn.studies.surrogate.fit import fit_surrogate, make_source

trimmed = flapdyn.trim(flapdyn.load_flyer("hawkmoth"))
flyer = trimmed.flyer
print(f"hawkmoth trimmed at alpha = {trimmed.display_values()['alpha']:.3f} deg")

design = PerturbationDesign.preset("narrow")
surrogate, notes = fit_surrogate(make_source("quasi-steady", flyer), design)
fit = json.loads(surrogate.attrs["residuals"])
print(f"{fit['runs']} runs, Fourier order h = {surrogate.harmonics}, U_ref = {surrogate.u_ref:.3f} m/s, "
      f"C_m = {1e3 * surrogate.chord:.2f} mm")
print("identified range of p:",
      ", ".join(f"{axis} [{lo:+g}, {hi:+g}]" for axis, (lo, hi) in fit["identified_range"].items()))
print("worst residual (rms of history - surrogate over the rms of the trim run):",
      ", ".join(f"{k} {v:.2e}" for k, v in fit["worst_residual_rms"].items()))
for note in notes:
    print("note:", note)

# %%
# The surrogate as a load model
# -----------------------------
# ``SurrogateModel`` puts it behind the load-model contract, so ``flapdyn.analyze`` runs every
# method on it. It is analysed untrimmed (``trim="none"``): a re-trim would change the
# kinematics the surrogate was identified at. The quasi-steady model gets the same treatment.
model = SurrogateModel(flyer, surrogate=surrogate)
by_surrogate = flapdyn.analyze(model, trim="none")
by_source = flapdyn.analyze(flyer, trim="none")

units = {"Xu": "1/s", "Zw": "1/s", "Mu": "1/(m s)", "Mq": "1/s"}
ds, dq = by_surrogate.derivatives.dimensional(), by_source.derivatives.dimensional()
print(f"{'':4s} {'quasi-steady':>13s} {'surrogate':>11s} {'surr/qs - 1':>11s}")
for name, unit in units.items():
    print(f"{name:4s} {dq[name]:13.5g} {ds[name]:11.5g} {100 * (ds[name] / dq[name] - 1):+10.2f} %   [{unit}]")
for label, an in (("quasi-steady", by_source), ("surrogate", by_surrogate)):
    st = an.stability
    print(f"{label:13s} direct averaging {an.averaged.eigenvalues.real.max():+.4f} 1/s, "
          f"Floquet of the orbit {st.orbit.exponents.real.max():+.4f} 1/s, k_theta {st.pitch_stiffness:.3f} 1/s^2")
print("surrogate verdict:", by_surrogate.stability.verdict_text().split(";")[0])

# %%
# Histories and time-varying derivatives
# --------------------------------------
# Left: the trim run's pitching moment from the source (dots) and the surrogate's F_e(t).
# Right: the time-varying derivative M_u(t) = (1/I_y) dM/du along the wingbeat, from the
# quasi-steady model and from the surrogate model, both by complex step (for the surrogate this
# is its linear term C_Mu(t) / (U_ref I_y), plus the small quadratic term's slope at p = 0: none).
runs = surrogate.runs
ref_run = int(np.flatnonzero(runs["run_axis"].values == "reference")[0])
phase_runs = runs["sample_phase"].values
M_source = runs["run_history"].values[ref_run, :, 2]          # [N m]
phase = np.linspace(0.0, 1.0, 401)
M_fit = surrogate.series("equilibrium", phase)[:, 2]
print(f"trim run: mean M source {M_source.mean():+.3e} N m, surrogate {surrogate.equilibrium[2, 0, 0]:+.3e} N m; "
      f"peak |M| {np.abs(M_source).max():.3e} N m")

fig, (ax_m, ax_d) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
ax_m.plot(phase_runs[::4], 1e3 * M_source[::4], "o", ms=3, color="0.3", label="source (quasi-steady), trim run")
ax_m.plot(phase, 1e3 * M_fit, color="C3", label="surrogate $F_e(t)$, h = 10")
ax_m.set_xlabel("wingbeat phase t / T")
ax_m.set_ylabel("pitching moment M [mN m]")
ax_m.set_title("hawkmoth at trim: pitching moment over a wingbeat")
ax_m.legend(fontsize=8)

for label, an, style in (("quasi-steady (complex step)", by_source, "-"), ("surrogate", by_surrogate, "--")):
    d = an.derivatives
    ax_d.plot(d.t / flyer.kinematics.period, d.time_series("Mu"), style, label=label)
ax_d.axhline(dq["Mu"], color="0.5", lw=0.8, ls=":", label=f"cycle mean {dq['Mu']:.2f} 1/(m s)")
ax_d.set_xlabel("wingbeat phase t / T")
ax_d.set_ylabel(r"$M_u(t)$ [1/(m s)]")
ax_d.set_title("time-varying speed derivative")
ax_d.legend(fontsize=8)
plt.show()

# %%
# From the command line: ``flapdyn surrogate fit hawkmoth --source quasi-steady --out s.nc``
# writes the surrogate (NetCDF), and ``flapdyn analyze hawkmoth --loads surrogate:s.nc`` uses it.
