"""A marker file end to end: read, kinematics, loads and budget; the summary (JSON) and the
time series (CF-1.10 NetCDF) of ``flapdyn markers``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flapdyn.analysis import signals
from flapdyn.experiments.markers.files import read_points
from flapdyn.experiments.markers.kinematics import measured_kinematics
from flapdyn.experiments.markers.moments import marker_flyer, marker_moments


@dataclass(frozen=True)
class MarkerReport:
    """Everything one marker file gave.

    Attributes
    ----------
    kinematics : MeasuredKinematics
        The measured kinematics.
    moments : MarkerMoments
        Loads, derivatives and budget.
    model : LoadModel
        The load model used.
    file : PointFile
        The file read.
    """

    kinematics: object
    moments: object
    model: object
    file: object

    def summary(self) -> dict:
        k, m, b = self.kinematics, self.moments, self.moments.budget
        theta = np.degrees(k.theta)
        R = self.model.flyer.wing.length
        return {
            "file": self.file.path, "layout": self.file.layout, "frames": len(k.t), "first_frame": k.first_frame,
            "wingbeat": {"frequency_hz": k.frequency_hz, "cycles": k.cycles,
                         "mid_downstrokes_s": k.boundaries.tolist()},
            "body": {"pitch_deg": {"mean": float(theta.mean()), "peak_to_peak": float(np.ptp(theta)),
                                   "min": float(theta.min()), "max": float(theta.max())},
                     "V_x_m_s": {"mean": float(k.V_x.mean()), "peak_to_peak": float(np.ptp(k.V_x))}},
            "wing": {"stroke_amplitude_deg": k.stroke_amplitude_deg, "span_m": float(np.median(k.span)),
                     "span_over_model_R": float(np.median(k.span) / R)},
            "lift_to_weight": m.lift_to_weight,
            "loads": self.model.describe(),
            "flyer": self.model.flyer.name,
            "budget": {"averaged_stiffness": b.terms["averaged_stiffness"],
                       "vibrational_stiffness": b.terms["vibrational_stiffness"],
                       "stiffness_cross": b.terms["stiffness_cross"], "total_stiffness": b.terms["total_stiffness"],
                       "damping": b.terms["total_damping"], "averaged_damping": b.terms["averaged_damping"],
                       "vibrational_damping": b.terms["vibrational_damping"],
                       "window_s": list(m.window), "q0_deg_s": b.disturbance["q0_deg_s"],
                       "normalization": "first-wingbeat mean of each moment term per unit I_y, times T^2, over the "
                                        "disturbance q0 T (q0: the wingbeat's mean pitch rate); negative opposes it",
                       "synchronization": {"corr_dV_signed_arm": b.synchronization.corr_dV_signed_arm,
                                           "phase_lag_dV_signed_arm_deg":
                                               b.synchronization.phase_lag_dV_signed_arm_deg}},
            "M_Vx_mean_1_m_s": float(np.mean(m.M_Vx)),
            "notes": list(k.notes) + list(b.notes),
        }

    def dataset(self):
        """theta, V_x, Delta V_x, the stroke position, M_Vx and the loads over time (CF-1.10)."""
        import xarray as xr

        import flapdyn

        k, m = self.kinematics, self.moments
        R, T = self.model.flyer.wing.length, k.period
        dv = signals.bandpass_split(k.t, k.V_x, k.frequency_hz).oscillatory
        var = lambda v, units, name: ("time", v, {"units": units, "long_name": name})   # noqa: E731
        return xr.Dataset(
            {"theta": var(k.theta, "rad", "body pitch, nose up"), "q": var(k.q, "rad/s", "pitch rate"),
             "u": var(k.u, "m/s", "centre-of-mass velocity along the body axis"),
             "w": var(k.w, "m/s", "centre-of-mass velocity along body z (down)"),
             "V_x": var(k.V_x, "m/s", "horizontal centre-of-mass speed along the heading"),
             "dV_x": var(dv, "m/s", "oscillatory part of V_x: band-pass 1.5-2.5 f, 8th order (seed 001)"),
             "stroke_position": var(k.tip_arm / R, "1", "wing-tip arm ahead of the centre of mass along the body "
                                    "axis, over R (seed 001 Fig. 6)"),
             "phi": var(k.angles["phi"], "rad", "stroke angle"), "eta": var(k.angles["eta"], "rad", "wing pitch"),
             "elevation": var(k.angles["elevation"], "rad", "wing elevation out of the stroke plane"),
             "M_Vx": var(m.M_Vx, "1/(m s)", "dM/dV_x per unit pitch inertia along the measured wing motion, body "
                         "at rest (complex step)"),
             "M_q": var(m.M_q, "1/s", "dM/dq per unit pitch inertia (complex step)"),
             "X": var(m.X, "N", "aerodynamic force along body x"), "Z": var(m.Z, "N", "aerodynamic force along "
                                                                              "body z (down)"),
             "M": var(m.M, "N m", "aerodynamic pitching moment about the centre of mass")},
            coords={"time": ("time", k.t, {"units": "s", "long_name": "time from the first frame kept"})},
            attrs={"Conventions": "CF-1.10", "title": "flapdyn markers: kinematics and moments from marker data",
                   "source": f"flapdyn {flapdyn.__version__}", "markers_file": self.file.path,
                   "wingbeat_frequency_hz": k.frequency_hz, "period_s": T, "flyer": self.model.flyer.name,
                   **self.model.attrs()})


def analyze_markers(path, setup, *, flyer="hawkmoth_sun", loads: str = "unsteady", start: float | None = None,
                    overrides: dict | None = None) -> MarkerReport:
    """Analyze a DLTdv marker file: kinematics, loads and the restoring-moment budget.

    Parameters
    ----------
    path : path-like
        DLTdv points file (flat CSV or sparse TSV).
    setup : MarkerSetup
        Roles, frame rate, unit and up axis.
    flyer : str or Flyer
        Flyer whose morphology the loads use; default ``hawkmoth_sun``.
    loads : str
        Load model name; default ``unsteady`` (seed 001's refined model).
    start : float, optional
        Time of the perturbation [s, from the first frame kept]; default the first frame.
    overrides : dict, optional
        Dotted flyer-file overrides (:func:`flapdyn.load_flyer`).

    Returns
    -------
    MarkerReport
        Kinematics, moments, model and file.

    Raises
    ------
    InputError
        For a bad file, setup, flyer or load model, or too short a record.

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Materials and Methods, "Processing of the moth experimental data"; Fig. 6.
    """
    from flapdyn.aero.registry import load_model
    from flapdyn.models.species import load_flyer

    file = read_points(path)
    morphology = load_flyer(flyer, overrides)
    kin = measured_kinematics(file, setup, morphology.flight.stroke_plane_tilt)
    model = load_model(marker_flyer(kin, morphology), loads)
    return MarkerReport(kin, marker_moments(kin, model, start), model, file)


def stroke_sign_pattern(report) -> dict:
    """Seed 001 Fig. 6 (a)-(f) over the first wingbeat: the sign of Delta V_x against the stroke position.

    Delta V_x is taken times -1 for a pitch-down disturbance, as the figure plots it; early and
    late in the downstroke and the upstroke (the first and last thirds of each half-stroke).

    Parameters
    ----------
    report : MarkerReport
        The analysis.

    Returns
    -------
    dict
        ``late_downstroke``, ``early_upstroke``, ``late_upstroke``, ``early_downstroke`` ->
        ``{"dV_x": +-1.0, "stroke_position": +-1.0, "downstroke": bool}`` (signs of the mean
        oscillatory Delta V_x and of the tip arm about its mean).

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Fig. 6.
    """
    k, m = report.kinematics, report.moments
    t0, t1 = m.window
    dv = signals.bandpass_split(k.t, k.V_x, k.frequency_hz).oscillatory
    sign = -1.0 if m.budget.disturbance["q0_deg_s"] < 0 else 1.0
    arm = k.tip_arm - np.mean(k.tip_arm[(k.t >= t0) & (k.t <= t1)])
    dphi = k.angles["dphi"]
    out = {}
    T = k.period
    # mid-downstroke at t0: the downstroke spans t0 - T/4 .. t0 + T/4, the upstroke t0 + T/4 .. t0 + 3T/4
    for name, a, b in (("late_downstroke", t0 + T / 12, t0 + T / 4), ("early_upstroke", t0 + T / 4, t0 + 5 * T / 12),
                       ("late_upstroke", t0 + 7 * T / 12, t0 + 3 * T / 4),
                       ("early_downstroke", t0 + 3 * T / 4, t0 + 11 * T / 12)):
        sel = (k.t >= a) & (k.t <= b)
        out[name] = {"dV_x": float(math.copysign(1, np.mean(sign * dv[sel]))),
                     "stroke_position": float(math.copysign(1, np.mean(arm[sel]))),
                     "downstroke": bool(np.mean(dphi[sel]) > 0)}
    return out
