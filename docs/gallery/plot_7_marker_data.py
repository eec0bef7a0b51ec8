"""
===================================================
Marker data: from DLTdv points to restoring moments
===================================================

Taha, Kiani, Hedrick & Greeter (2020, *Sci. Robot.* 5:eabb1502, seed 001, Fig. 6) show
vibrational stabilization in real hawkmoths by feeding digitized marker trajectories through
their refined unsteady blade-element model: the body pitch and the horizontal speed V_x of the
centre of mass from the markers, the speed derivative M_Vx(t) by complex step along the measured
wing motion, and the averaged (mean M_Vx times mean V_x) against the vibrational (mean of
Delta M_Vx Delta V_x) restoring moments over the first wingbeat after a disturbance.

A recording is not shipped, so this example makes one: flapdyn's own simulated hawkmoth after a
-150 deg/s pitch-rate disturbance, five markers (head, abdomen tip, wing base, trailing edge, wing
tip) filmed at 2000 frames/s with 0.05 mm noise and a few gaps, written as a DLTdv8 ``xyzpts.csv``
file with its roles file. The pipeline then reads it as it would read a real one, and because the
truth is known every step can be checked.
"""

# %%
# Write a synthetic recording
# ---------------------------
# ``synthetic_moth`` simulates the trimmed ``hawkmoth_sun`` flyer (the seed-000 hawkmoth with
# smooth wing rotations) with the seed-001 ``unsteady`` load model and places the markers.
import os
import shutil
import tempfile

import matplotlib.pyplot as plt
import numpy as np

from flapdyn.experiments.markers.files import write_points
from flapdyn.experiments.markers.report import analyze_markers, stroke_sign_pattern
from flapdyn.experiments.markers.setup import read_setup
from flapdyn.experiments.markers.synthetic import synthetic_moth
from flapdyn.interfaces.markers_plots import figure_for_markers

moth = synthetic_moth()
print(f"{moth.points.shape[0]} frames x {moth.points.shape[1]} markers at {moth.fps:g} frames/s; "
      f"truth: f = {moth.frequency_hz:g} Hz, stroke amplitude {moth.stroke_amplitude_deg:g} deg, "
      f"q0 = {np.degrees(moth.disturbance[2]):+.0f} deg/s; noise {moth.noise_mm} mm; "
      f"{int(np.isnan(moth.points[:, :, 0]).sum())} missing marker-frames")

folder = tempfile.mkdtemp(prefix="flapdyn_markers_")
points_file = write_points(os.path.join(folder, "moth_xyzpts.csv"), moth.points)
roles_file = os.path.join(folder, "moth.roles.toml")
with open(roles_file, "w", encoding="utf-8") as fh:
    fh.write(f'fps = {moth.fps:g}\nlength_unit = "mm"\nvertical = "+Z"\ncg_fraction = 0.5\nmax_gap_frames = 5\n'
             "[roles]\nhead = 1\ntail = 2\nwing_base = 3\ntrailing_edge = 4\nwing_tip = 5\n")
with open(points_file, encoding="utf-8") as fh:
    print("file header:", fh.readline().strip()[:60], "...")

# %%
# Run the pipeline
# ----------------
# Gaps up to ``max_gap_frames`` are bridged, each coordinate is smoothed by a spline (penalty by
# generalized cross-validation) before differentiation, the body and wing angles and the
# wingbeats are found, and the loads, M_Vx(t) and the first-wingbeat budget are computed with the
# ``unsteady`` model on the ``hawkmoth_sun`` morphology.
report = analyze_markers(points_file, read_setup(roles_file))
summary = report.summary()
shutil.rmtree(folder)                                  # everything is in memory now
k = report.kinematics
print(f"wingbeat {summary['wingbeat']['frequency_hz']:.3f} Hz (truth {moth.frequency_hz:g} Hz), "
      f"{summary['wingbeat']['cycles']} whole cycles")
print(f"stroke amplitude {summary['wing']['stroke_amplitude_deg']:.2f} deg "
      f"(truth {moth.stroke_amplitude_deg:g} deg), "
      f"span {1e3 * summary['wing']['span_m']:.2f} mm ({100 * summary['wing']['span_over_model_R']:.2f} % of R)")
print(f"body pitch: mean {summary['body']['pitch_deg']['mean']:+.2f} deg, "
      f"peak to peak {summary['body']['pitch_deg']['peak_to_peak']:.2f} deg")
print(f"mean lift / weight {summary['lift_to_weight']:.3f} (seed 001: 1 +- 0.1)")
for note in summary["notes"]:
    print("note:", note)

# %%
# Against the truth
# -----------------
# The marker-derived pitch and horizontal speed against the simulation that made the file, frame
# by frame (the first and last ten frames, where the smoothing spline has one side only, are
# left out of the error).
frames = k.first_frame + np.arange(len(k.t))
theta_true = np.degrees(moth.truth["theta"][frames])
vx_true = moth.truth["V_x"][frames]
inner = slice(10, -10)
print(f"theta: rms error {np.sqrt(np.mean((np.degrees(k.theta) - theta_true)[inner] ** 2)):.3f} deg "
      f"over a {np.ptp(theta_true):.1f} deg range")
print(f"V_x:   rms error {1e3 * np.sqrt(np.mean((k.V_x - vx_true)[inner] ** 2)):.2f} mm/s "
      f"over a {1e3 * np.ptp(vx_true):.0f} mm/s range")

fig, (ax_th, ax_vx) = plt.subplots(1, 2, figsize=(11, 3.8), layout="constrained")
ax_th.plot(k.t, theta_true, color="0.6", lw=3, label="truth (simulation)")
ax_th.plot(k.t, np.degrees(k.theta), color="C0", lw=1, label="from the markers")
ax_th.set_xlabel("time [s]")
ax_th.set_ylabel(r"body pitch $\theta$ [deg]")
ax_th.legend(fontsize=8)
ax_vx.plot(k.t, vx_true, color="0.6", lw=3, label="truth (simulation)")
ax_vx.plot(k.t, k.V_x, color="C1", lw=1, label="from the markers")
ax_vx.set_xlabel("time [s]")
ax_vx.set_ylabel(r"horizontal speed $V_x$ [m/s]")
ax_vx.legend(fontsize=8)
plt.show()

# %%
# The restoring-moment budget (seed 001 Fig. 6)
# ---------------------------------------------
# Over the first wingbeat after the start, each moment term per unit I_y times T^2, over the
# disturbance q0 T (q0 the wingbeat's mean pitch rate); negative opposes the disturbance.
b = summary["budget"]
print(f"wingbeat {b['window_s'][0]:.4f} .. {b['window_s'][1]:.4f} s, q0 = {b['q0_deg_s']:+.1f} deg/s")
print(f"stiffness: averaged {b['averaged_stiffness']:+.4f}, vibrational {b['vibrational_stiffness']:+.4f}, "
      f"cross {b['stiffness_cross']:+.4f}, total {b['total_stiffness']:+.4f}")
print(f"damping:   averaged {b['averaged_damping']:+.4f}, vibrational {b['vibrational_damping']:+.4f}, "
      f"total {b['damping']:+.4f}")
print(f"correlation of Delta V_x with the signed stroke position: {b['synchronization']['corr_dV_signed_arm']:+.2f}")
print("sign pattern (Fig. 6 a-f):", {phase: (int(v["dV_x"]), int(v["stroke_position"]))
                                     for phase, v in stroke_sign_pattern(report).items()})

fig = figure_for_markers(report)
fig.suptitle(f"synthetic moth, DLTdv8 file: {summary['wingbeat']['frequency_hz']:.1f} Hz, "
             f"lift / weight {summary['lift_to_weight']:.3f}, loads unsteady (hawkmoth_sun)", fontsize=10)
plt.show()
