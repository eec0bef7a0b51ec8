"""The figure of `flapdyn markers` (seed 001 Fig. 6 for one recording): (A-C) Delta V_x (over
R/T; times -1 after a pitch-down disturbance, as the seed plots it) against the stroke position
(over R) over the first wingbeats, (D) the body pitch with the analysed wingbeat shaded, (E-F) the
averaged and vibrational stiffness and damping terms of the budget."""

from __future__ import annotations

import numpy as np

from flapdyn.analysis import signals
from flapdyn.interfaces.plots import lazy_pyplot


def figure_for_markers(report):
    plt = lazy_pyplot()
    k, m = report.kinematics, report.moments
    b = m.budget
    R, T = report.model.flyer.wing.length, k.period
    t0, _ = m.window
    fig = plt.figure(figsize=(11, 7), layout="constrained")
    grid = fig.add_gridspec(2, 2)
    ax_sync, ax_theta, ax_bars = fig.add_subplot(grid[0, :]), fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])
    dv = signals.bandpass_split(k.t, k.V_x, k.frequency_hz).oscillatory
    sign = -1.0 if b.disturbance["q0_deg_s"] < 0 else 1.0
    sel = (k.t >= t0) & (k.t <= t0 + 2 * T)
    s = (k.t[sel] - t0) / T
    arm = k.tip_arm[sel] - np.mean(k.tip_arm[sel])
    ax_arm = ax_sync.twinx()                # Delta V_x is a few % of R / T: its own scale
    ax_sync.plot(s, sign * dv[sel] / (R / T), color="tab:blue", label=("-" if sign < 0 else "") + "Delta V_x / (R / T)")
    ax_arm.plot(s, arm / R, "--", color="tab:orange", label="stroke position / R (tip ahead of the CG)")
    ax_sync.axhline(0.0, color="0.6", linewidth=0.6)
    ax_sync.set_ylabel(("-" if sign < 0 else "") + "Delta V_x / (R / T)", color="tab:blue")
    ax_arm.set_ylabel("stroke position / R", color="tab:orange")
    lim = np.max(np.abs(ax_sync.get_ylim()))
    ax_sync.set_ylim(-lim, lim)
    lim = np.max(np.abs(ax_arm.get_ylim()))
    ax_arm.set_ylim(-lim, lim)
    ax_sync.set_xlabel("t / T from the first mid-downstroke after the start")
    ax_arm.legend(fontsize=8, loc="lower right")
    ax_sync.set_title(f"synchronization (seed 001 Fig. 6A-C): corr with the signed stroke "
                      f"{b.synchronization.corr_dV_signed_arm:+.2f}", fontsize=10)
    ax_sync.legend(fontsize=8)
    ax_theta.plot(k.t, np.degrees(k.theta))
    ax_theta.axvspan(*m.window, color="0.85", label="analysed wingbeat")
    ax_theta.set_xlabel("time [s]")
    ax_theta.set_ylabel("body pitch theta [deg]")
    ax_theta.legend(fontsize=8)
    ax_theta.set_title("pitch (seed 001 Fig. 6D)", fontsize=10)
    names = ("averaged_stiffness", "vibrational_stiffness", "averaged_damping", "vibrational_damping")
    values = [b.terms[n] for n in names]
    ax_bars.bar(range(4), values, color=["tab:gray", "tab:blue", "tab:gray", "tab:orange"])
    ax_bars.set_xticks(range(4), ["M_Vx_bar V_x_bar", "<dM_Vx dV_x>", "M_q_bar q_bar", "<dM_q dq>"], fontsize=8)
    ax_bars.axhline(0.0, color="k", linewidth=0.6)
    ax_bars.set_ylabel("moment T^2 / (I_y q0 T)  (< 0: restoring)")
    ax_bars.set_title("first-wingbeat budget (seed 001 Fig. 6E-F)", fontsize=10)
    fig.suptitle(f"{report.file.path}: {k.frequency_hz:.4g} Hz, lift / weight {m.lift_to_weight:.3f}, "
                 f"loads {report.model.name} ({report.model.flyer.name})", fontsize=10)
    return fig
