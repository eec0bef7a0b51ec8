"""
====================================
A frequency sweep and its root locus
====================================

How the hawkmoth's stability changes with its flapping frequency, in the style of the
parametric study of Taha, Hajj & Nayfeh (2014, *J. Guid. Control Dyn.* 37:970, seed 000,
Figs 3-4). At each frequency the flyer is re-trimmed (SFTC: the mean angle of attack is solved
for lift = weight), the cycle-averaged derivatives are computed by complex step and every
stability method of ``flapdyn analyze`` is run: direct averaging, second-order averaging (Taha
et al. 2020, seed 001) and Floquet analysis of the true periodic orbit.

Faster flapping needs a smaller angle of attack to carry the weight; the averaged eigenvalues
move with it, and the ratio of the flapping frequency to the body's modes, which averaging
relies on, grows.

``flapdyn sweep`` and ``flapdyn.run_sweep`` evaluate such designs on dask.distributed into a
resumable Zarr store. A few tens of points need no cluster: below the same batched evaluation
(``flapdyn.studies.stability.evaluate_stability``, array code over the batch) runs in this
process; the last cell runs the design through ``flapdyn.run_sweep`` as well and checks that the
two agree.
"""

# %%
# The design: 30 frequencies from 22 to 60 Hz
# -------------------------------------------
# ``trim_batch`` trims many flyers at once and returns a ``TrimResult`` (or the ``InputError``)
# for each; a frequency too low to lift the weight does not trim, and says why.
import matplotlib.pyplot as plt
import numpy as np

import flapdyn
from flapdyn.studies.stability import StabilityOptions, evaluate_stability
from flapdyn.studies.trim import trim_batch

frequencies = np.linspace(22.0, 60.0, 30)                       # [Hz]
flyers = [flapdyn.load_flyer("hawkmoth", {"kinematics.frequency": f}) for f in frequencies]
trims = trim_batch(flyers)
ok = np.array([not isinstance(tr, Exception) and tr.success for tr in trims])
for f, tr in zip(frequencies, trims):
    if isinstance(tr, Exception) or not tr.success:
        print(f"f = {f:.2f} Hz does not trim: {tr if isinstance(tr, Exception) else tr.reason}")
f_ok = frequencies[ok]
alpha = np.array([np.degrees(tr.values["alpha"]) for tr, good in zip(trims, ok) if good])
print(f"{ok.sum()} of {len(frequencies)} points trim; alpha_m from {alpha[0]:.2f} deg at {f_ok[0]:.2f} Hz "
      f"to {alpha[-1]:.2f} deg at {f_ok[-1]:.2f} Hz")

# %%
# Every method over the batch
# ---------------------------
# ``evaluate_stability`` takes the trimmed load models (flyers that differ in frequency share
# their breakpoint phases, so they batch) and returns a ``StabilityBatch``: rates (B, 4) [1/s]
# and stable flags (1 stable, 0 unstable, -1 no answer) per method.
batch = evaluate_stability([tr.model for tr, good in zip(trims, ok) if good], StabilityOptions(level="full"))
direct = batch.column("direct_averaging")
second = batch.column("second_order_hover")
orbit = batch.column("floquet_periodic_orbit")
lead = lambda col: np.nanmax(np.asarray(col.rates).real, axis=1)      # noqa: E731  largest real part [1/s]
print(f"{'f [Hz]':>7s} {'alpha_m':>8s} {'direct':>8s} {'2nd ord':>8s} {'orbit':>8s} {'k_theta':>9s} {'f/f_body':>8s}")
for i in range(0, len(f_ok), 4):
    print(f"{f_ok[i]:7.2f} {alpha[i]:7.2f}d {lead(direct)[i]:+8.3f} {lead(second)[i]:+8.3f} {lead(orbit)[i]:+8.3f} "
          f"{batch.pitch_stiffness[i]:9.2f} {batch.frequency_ratio[i]:8.1f}")
print("(largest real parts [1/s]; k_theta [1/s^2]; f/f_body: 2 pi f over the fastest averaged mode)")
for name, col in (("direct averaging", direct), ("second-order averaging", second), ("Floquet of the orbit", orbit)):
    stable = np.asarray(col.stable)
    print(f"{name}: stable at {np.sum(stable == 1)} of {len(stable)} frequencies")

# %%
# Root locus of direct averaging, and the growth rate by method
# -------------------------------------------------------------
# Left: the four eigenvalues of the averaged system at each frequency, coloured by frequency.
# Right: the largest real part by each method against frequency; above zero is unstable.
fig, (ax_loc, ax_rate) = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
rates = np.asarray(direct.rates)
for mode in range(rates.shape[1]):
    sc = ax_loc.scatter(rates[:, mode].real, rates[:, mode].imag, c=f_ok, cmap="viridis", s=18)
ax_loc.axvline(0.0, color="k", lw=0.8)
ax_loc.set_xlabel(r"Re $\lambda$ [1/s]")
ax_loc.set_ylabel(r"Im $\lambda$ [rad/s]")
ax_loc.set_title("direct averaging: root locus in f (alpha_m re-trimmed)")
fig.colorbar(sc, ax=ax_loc, label="flapping frequency f [Hz]")

for col, label, style in ((direct, "direct averaging", "s-"), (second, "second-order averaging", "o-"),
                          (orbit, "Floquet of the true orbit", "^-")):
    ax_rate.plot(f_ok, lead(col), style, ms=4, label=label)
ax_rate.axhline(0.0, color="k", lw=0.8)
ax_rate.set_xlabel("flapping frequency f [Hz]")
ax_rate.set_ylabel(r"max Re $\lambda$ [1/s]")
ax_rate.set_title("largest growth rate by method")
ax_rate.legend(fontsize=8)
plt.show()

# %%
# Reading it: along this line direct averaging stays (barely) stable, with the lightly damped
# pitch-surge pair creeping toward the imaginary axis as f rises and alpha_m falls; the pitch
# subsidence moves left, because the pitch damping M_q grows with the wing speed. So the fastest
# body mode grows with f and the frequency ratio f/f_body stays near 10, the limit below which
# averaging is not to be trusted (Taylor & Thomas 2002): faster flapping alone does not make
# averaging valid here. Second-order averaging turns unstable above about 27 Hz, and the true
# periodic orbit is unstable at every frequency.

# %%
# The same design on the sweep runner
# -----------------------------------
# ``flapdyn.run_sweep`` runs the design chunk by chunk on dask.distributed and writes a Zarr
# store (here in a temporary folder, on a one-thread in-process cluster: no worker processes,
# no network). ``level="averaged"`` (trim, derivatives, direct averaging: ten times cheaper
# than ``"full"``) is enough to check it against the batch above. On the command line the same
# study, at the full level, is
# ``flapdyn sweep --grid kinematics.frequency=22:60:30 --out freq.zarr --plot locus.png``.
import importlib.util
import os
import tempfile

if importlib.util.find_spec("distributed") and importlib.util.find_spec("zarr"):
    from distributed import Client, LocalCluster

    from flapdyn.studies.sweep import FlyerTemplate, SweepOptions

    with tempfile.TemporaryDirectory() as folder, \
            LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        design = flapdyn.GridDesign({"kinematics.frequency": frequencies})
        summary = flapdyn.run_sweep(FlyerTemplate("hawkmoth"), design, SweepOptions(level="averaged"),
                                    os.path.join(folder, "freq.zarr"), scheduler=client, progress=False)
        study = flapdyn.open_sweep(summary.store).load()
    print(f"run_sweep: {summary.points} points, {summary.ok} ok, failed {summary.failed}")
    same = np.allclose(study["leading_direct"].values[ok], lead(direct), rtol=1e-8, atol=1e-10)
    print(f"leading direct-averaging rate equal to the in-process batch: {same}")
    print(f"alpha_m at {frequencies[-1]:g} Hz: {study['alpha_m_deg'].values[-1]:.3f} deg")
else:
    print("dask.distributed / zarr not installed (pip install 'flapdyn[sweep]'): run_sweep skipped")
