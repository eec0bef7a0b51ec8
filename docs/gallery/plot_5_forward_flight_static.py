"""
============================================
Forward flight: quasi-static pitch stability
============================================

Taylor & Thomas (2002, *J. Theor. Biol.* 214:351, seed 003) ask whether a flapping flyer in
forward flight is statically stable in pitch: does the cycle-averaged pitching moment about the
centre of gravity oppose a change of the body angle of attack alpha_b while the wing kinematics
stay fixed to the body? They answer blade element by blade element (their eqs 5-24): each
element's force F = Q a alpha_w c dr changes with alpha_b through the dynamic pressure and the
angle of the relative flow, and every term carries the forward speed, so at hover the derivative
dM/dalpha_b vanishes (first-order neutral stability, their Sec. 4.6). Negative dM/dalpha_b is
statically stable.

The flyer is the shipped desert locust (*Schistocerca gregaria*) in level flight at 3.5 m/s,
after Weis-Fogh (1956) as seed 003 uses it, trimmed first with the quasi-steady blade-element
model of Taha, Hajj & Nayfeh (2014) by the asymmetric trim (AFTC). ``flapdyn static
desert_locust`` prints the same.
"""

# %%
# Trim the locust at its flight condition
# ---------------------------------------
# The file's trim solves the downstroke pitch alpha_d, the stroke offset and the frequency so
# that the cycle-mean loads balance weight and drag with no pitching moment.
import matplotlib.pyplot as plt
import numpy as np

import flapdyn
from flapdyn.models.flight import FlightCondition

locust = flapdyn.load_flyer("desert_locust")
fl = locust.flight
print(f"{locust.name}: U = {fl.speed:g} m/s, body angle {np.degrees(fl.body_angle):.1f} deg, "
      f"stroke plane {np.degrees(fl.stroke_plane_angle):.1f} deg to the horizontal "
      f"({np.degrees(fl.stroke_plane_tilt):.1f} deg to the body axis)")
tr = flapdyn.trim(locust)
print(f"trim {tr.method.upper()} of {', '.join(tr.solved_for)}: success = {tr.success}")
print("  " + ", ".join(f"{k} {v:.2f} {'Hz' if k == 'frequency' else 'deg'}" for k, v in tr.display_values().items()))
print(f"  mean lift / weight = {tr.lift_to_weight:.4f}")

# %%
# The quasi-static derivative
# ---------------------------
# ``static_pitch_stability`` returns the paper's reduction (eq. 23) and, as a 3-D check, the
# direct derivative of the same elements, which the verdict follows; ``loads=`` adds the trimmed
# load model's own dM/dalpha_b (central differences of its cycle-mean moment).
res = flapdyn.static_pitch_stability(tr.flyer, loads=tr.model)
print(f"advance ratio J = u / (R |phi'|): mean {res.advance_ratio_mean:.3f}; "
      f"largest stroke angle {np.degrees(res.max_stroke_angle):.1f} deg")
print(f"{'dM/dalpha_b [N m/rad]':34s} {'total':>11s} {'downstroke':>11s} {'upstroke':>11s}")
print(f"{'eq. 23 (Taylor & Thomas reduction)':34s} {res.total:+11.3e} {res.downstroke:+11.3e} {res.upstroke:+11.3e}")
print(f"{'direct 3-D derivative (verdict)':34s} {res.direct_total:+11.3e} {res.direct_downstroke:+11.3e} "
      f"{res.direct_upstroke:+11.3e}")
print(f"{'gliding, same wing positions':34s} {res.glide_total:+11.3e}")
print(f"{'quasi-steady load model':34s} {res.load_model_total:+11.3e}")
print(f"M_alpha = dM/dalpha_b / I_y = {res.M_alpha:+.2f} 1/s^2 (direct derivative)")
print(f"neutral point {1e3 * res.verdict_neutral_point_x:+.3f} mm ahead of the CG, static margin "
      f"{res.verdict_static_margin:+.4f} mean chords")
print("statically stable" if res.stable else "statically unstable", "by the verdict's derivative")
for note in res.notes:
    print("note:", note)

# %%
# Reading it: eq. 23 and the direct derivative disagree in sign. The reduction holds the
# chordwise flow speed fixed under the disturbance, turns the flow at cos(sigma) and draws every
# swept section in the x-z plane, all exact only at stroke angle 0; the trimmed locust's stroke
# reaches 74 deg (printed above) and its advance ratio is near 1, where the neglected terms weigh
# as much as the flapping ones. The downstroke stabilizes, the upstroke destabilizes, and the
# total is their small difference (``docs/forward-flight.md`` takes the three simplifications
# apart). The quasi-steady load model, with its rotational lift and saturating lift law, is
# unstable.

# %%
# A speed scan: first-order neutral at hover
# ------------------------------------------
# The trimmed kinematics held fixed while the flight speed changes (not re-trimmed: this shows
# the element model's dependence on U alone). Every term of eq. 23 carries the chordwise flow u,
# so the derivative vanishes at hover and grows from there (the direct check is computed only in
# forward flight).
speeds = np.linspace(0.0, 5.0, 11)                    # [m/s]
scan = [flapdyn.static_pitch_stability(tr.flyer, FlightCondition(speed=U, body_angle=fl.body_angle,
                                                                  stroke_plane_angle=fl.stroke_plane_angle))
        for U in speeds]
eq23 = np.array([r.total for r in scan])
direct = np.array([np.nan if r.direct_total is None else r.direct_total for r in scan])   # not computed at hover
print(f"{'U [m/s]':>8s} {'eq. 23':>11s} {'direct 3-D':>11s}   [N m/rad]")
for U, a, b in zip(speeds, eq23, direct):
    print(f"{U:8.2f} {a:+11.3e} " + (f"{b:+11.3e}" if np.isfinite(b) else f"{'(hover)':>11s}"))

# %%
# Over the wingbeat, and against speed
# ------------------------------------
# Left: the span-integrated derivative at each instant of the trimmed wingbeat, eq. 23 and
# direct, with the downstroke shaded and the stroke averages as horizontal lines. Right: the
# stroke averages against the flight speed.
T = 1.0 / res.frequency
phase = res.t / T
down = np.asarray(res.downstroke_mask, dtype=bool)
fig, (ax_t, ax_u) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
ax_t.fill_between(phase, 0, 1, where=down, transform=ax_t.get_xaxis_transform(), color="0.92", label="downstroke")
ax_t.plot(phase, res.instantaneous, color="C0", label="eq. 23")
ax_t.plot(phase, res.direct_instantaneous, color="C3", label="direct 3-D")
ax_t.axhline(res.total, color="C0", ls="--", lw=0.9, label="eq. 23, stroke average")
ax_t.axhline(res.direct_total, color="C3", ls=":", lw=1.4, label="direct, stroke average")
ax_t.axhline(0.0, color="k", lw=0.6)
ax_t.set_xlabel("wingbeat phase t / T")
ax_t.set_ylabel(r"d$M$/d$\alpha_b$ [N m/rad]  (< 0 stable)")
ax_t.set_title(f"desert locust at {fl.speed:g} m/s, trimmed")
ax_t.legend(fontsize=7)

ax_u.plot(speeds, eq23, "o-", color="C0", ms=4, label="eq. 23")
ax_u.plot(speeds, direct, "s-", color="C3", ms=4, label="direct 3-D")
ax_u.axhline(0.0, color="k", lw=0.6)
ax_u.axvline(fl.speed, color="0.6", lw=0.8, ls="--")
ax_u.set_xlabel("flight speed U [m/s] (kinematics of the 3.5 m/s trim)")
ax_u.set_ylabel(r"stroke-averaged d$M$/d$\alpha_b$ [N m/rad]")
ax_u.set_title("zero at hover (Taylor & Thomas Sec. 4.6)")
ax_u.legend(fontsize=8)
plt.show()
