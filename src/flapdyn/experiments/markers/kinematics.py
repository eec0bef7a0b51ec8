"""Kinematics from markers (seed 001 Materials and Methods: points 1-2 give the body and its
centre of mass, 3-5 the wing; the wing's motion relative to its root is the flapping).

1. Gaps: runs of missing frames up to ``max_gap_frames`` inside the record are bridged by the
   smoothing spline below (fitted to the frames that are there) and reported; longer ones are
   refused with their frame range. Frames before every marker is seen, or after one is lost
   for good, are cut off (and reported).
2. Smoothing before differentiation: every coordinate of every marker gets SciPy's smoothing
   spline (``scipy.interpolate.make_smoothing_spline``, a cubic spline with the penalty chosen
   by generalized cross-validation, Wahba 1990), evaluated with its derivatives at every frame.
3. The body: the axis x_b from the abdomen tip (2) to the head (1); no roll or yaw is assumed
   (two body points fix no more), so z_b lies in the vertical plane through x_b, pointing down.
   Pitch theta = asin(x_b . up) (nose up positive); the centre of mass at ``cg_fraction`` from 1
   to 2; its velocity V in body axes (u along x_b, w along z_b) and its horizontal part along the
   heading, V_x; q = theta'.
4. The wing, in the flyer's stroke-plane frame (models/flight.py: the plane turned nose-down by
   delta from x_b; x_s at mid-downstroke, y_s toward the digitized wing, z_s down): the span
   s = tip - base gives the stroke angle phi = atan2(s . x_s, s . y_s) and the elevation
   asin(s . n_up / |s|); the chord's leading-edge direction (away from the trailing-edge point,
   across the span) gives the pitch eta from the local stroke direction toward the upper side
   (models/kinematics.py conventions; eta > 90 deg on the upstroke). Root motion drops out: only
   positions relative to the wing base enter. Derivatives of the angles: a quintic interpolating
   spline through the angles of the smoothed markers.
5. Wingbeats: mid-downstroke to mid-downstroke (seed 001 Fig. 6 caption): the upward crossings of
   phi through its mean; the frequency from the mean cycle; the stroke amplitude half the
   peak-to-peak of phi per cycle, averaged; the stroke position (seed 001 Fig. 6): the tip's
   arm ahead of the centre of mass along x_b.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import make_interp_spline, make_smoothing_spline

from flapdyn.errors import InputError
from flapdyn.models.kinematics import KinematicState

POINTS = ("head", "tail", "wing_base", "trailing_edge", "wing_tip")


@dataclass(frozen=True)
class MeasuredKinematics:
    """Body and wing kinematics measured from marker data, per frame.

    Attributes
    ----------
    t : numpy.ndarray
        (n,) time [s] from the first frame kept.
    theta : numpy.ndarray
        Body pitch [rad].
    q : numpy.ndarray
        Pitch rate [rad/s].
    u, w : numpy.ndarray
        Body-axes velocity [m/s].
    V_x : numpy.ndarray
        Horizontal velocity along the heading [m/s].
    angles : dict
        ``phi``, ``eta``, ``elevation`` [rad] and their first (``dphi``, ...) [rad/s] and second
        (``ddphi``, ...) [rad/s^2] derivatives.
    tip_arm : numpy.ndarray
        Stroke position: forward arm of the wing tip [m].
    span : numpy.ndarray
        Wing span length [m].
    boundaries : numpy.ndarray
        Wingbeat boundaries (mid-downstrokes) [s].
    frequency_hz : float
        Wingbeat frequency [Hz].
    stroke_amplitude_deg : float
        Stroke amplitude [deg].
    first_frame : int
        Index of the first frame kept.
    notes : tuple of str
        Gaps filled, frames cut, the smoothing.

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Materials and Methods, "Processing of the moth experimental data".
    """

    t: np.ndarray
    theta: np.ndarray
    q: np.ndarray
    u: np.ndarray
    w: np.ndarray
    V_x: np.ndarray
    angles: dict
    tip_arm: np.ndarray
    span: np.ndarray
    boundaries: np.ndarray
    frequency_hz: float
    stroke_amplitude_deg: float
    first_frame: int
    notes: tuple = field(default_factory=tuple)

    @property
    def period(self) -> float:
        return 1.0 / self.frequency_hz

    @property
    def cycles(self) -> int:
        return len(self.boundaries) - 1

    def kinematic_state(self) -> KinematicState:
        """The wing's measured motion as the load models take it (with accelerations and elevation)."""
        a = self.angles
        return KinematicState(a["phi"], a["dphi"], a["eta"], a["deta"], a["ddphi"], a["ddeta"],
                              a["elevation"], a["delevation"], a["ddelevation"])

    def body_states(self) -> np.ndarray:
        """(n, 4) measured (u, w, q, theta)."""
        return np.stack([self.u, self.w, self.q, self.theta], axis=-1)


def measured_kinematics(file, setup, stroke_plane_tilt: float = 0.0) -> MeasuredKinematics:
    """The kinematics of a DLTdv point file with a marker setup.

    Parameters
    ----------
    file : PointFile
        The points (files.py).
    setup : MarkerSetup
        Roles, frame rate, unit and up axis (setup.py).
    stroke_plane_tilt : float
        Stroke plane turned nose-down from the body axis [rad] (the flyer's
        ``flight.stroke_plane_tilt``); the wing angles are measured in it.

    Returns
    -------
    MeasuredKinematics
        Body and wing kinematics.

    Raises
    ------
    InputError
        Without a frame rate, with fewer than 8 complete frames, a gap longer than
        ``max_gap_frames``, or less than one whole wingbeat.
    """
    if setup.fps is None:
        raise InputError("fps", None, "give the frame rate: --fps N or fps = N in the roles file")
    raw = {role: file.point(setup.roles[role]) * setup.scale for role in POINTS}
    keep, notes = _usable_frames(raw, setup.max_gap_frames)
    t = (np.arange(keep.stop - keep.start)) / setup.fps
    smooth = {role: _smoothed(setup.fps, raw[role][keep]) for role in POINTS}
    notes.append("markers smoothed by scipy.interpolate.make_smoothing_spline per coordinate (penalty by GCV)")
    body = _body(smooth, setup)
    wing, span = _wing(smooth, body, stroke_plane_tilt)
    angles = {}
    for name, value in wing.items():
        spline = make_interp_spline(t, value, k=5)
        angles[name], angles[f"d{name}"], angles[f"dd{name}"] = value, spline(t, 1), spline(t, 2)
    theta_spline = make_interp_spline(t, body["theta"], k=5)
    boundaries = _mid_downstrokes(t, angles["phi"])
    f = (len(boundaries) - 1) / (boundaries[-1] - boundaries[0])
    amp = np.mean([0.5 * np.ptp(angles["phi"][(t >= a) & (t <= b)]) for a, b in zip(boundaries, boundaries[1:])])
    arm = np.einsum("ni,ni->n", smooth["wing_tip"][0] - body["cg"], body["x"])
    return MeasuredKinematics(t, body["theta"], theta_spline(t, 1), body["u"], body["w"], body["V_x"], angles, arm,
                              span, boundaries, float(f), math.degrees(amp), keep.start, tuple(notes))


def _usable_frames(raw: dict, max_gap: int) -> tuple[slice, list]:
    seen = np.all([np.all(np.isfinite(p), axis=1) for p in raw.values()], axis=0)
    if seen.sum() < 8:
        raise InputError("markers", f"{int(seen.sum())} frames", "fewer than 8 frames have every marker")
    first, last = int(np.argmax(seen)), len(seen) - int(np.argmax(seen[::-1]))
    notes = []
    if first or last < len(seen):
        notes.append(f"frames {first}..{last - 1} kept (every marker present at both ends), of 0..{len(seen) - 1}")
    for role, p in raw.items():
        ok = np.all(np.isfinite(p[first:last]), axis=1)
        for a, b in _runs(~ok):
            if b - a > max_gap:
                raise InputError(f"markers.{role}", f"frames {first + a}..{first + b - 1} missing",
                                 f"a gap of {b - a} frames; at most max_gap_frames = {max_gap} are filled: digitize "
                                 "it, or cut the record there")
            notes.append(f"{role}: frames {first + a}..{first + b - 1} filled by the smoothing spline")
    return slice(first, last), notes


def _runs(mask) -> list[tuple[int, int]]:
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return list(zip(edges[::2], edges[1::2]))


def _smoothed(fps: float, p) -> tuple[np.ndarray, np.ndarray]:
    """(positions, velocities) (n, 3) of one marker from its smoothing splines, fitted over the
    frame number (SciPy's GCV search for the penalty fails on abscissae in seconds: measured, the
    spline then flattens a wingbeat) and differentiated with d/dt = fps d/dframe."""
    k = np.arange(len(p), dtype=float)
    ok = np.all(np.isfinite(p), axis=1)
    splines = [make_smoothing_spline(k[ok], p[ok, i]) for i in range(3)]
    return np.stack([s(k) for s in splines], axis=1), fps * np.stack([s(k, 1) for s in splines], axis=1)


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _body(smooth: dict, setup) -> dict:
    axis, sign = setup.up
    up = np.zeros(3)
    up[axis] = sign
    (head, vhead), (tail, vtail) = smooth["head"], smooth["tail"]
    x = _unit(head - tail)
    f = setup.cg_fraction
    cg, v = head + f * (tail - head), vhead + f * (vtail - vhead)
    theta = np.arcsin(np.clip(x @ up, -1.0, 1.0))
    z = _unit(-(up - np.outer(x @ up, np.ones(3)) * x))                 # body z: down, in the vertical plane
    heading = _unit(x - np.outer(x @ up, up))
    return {"x": x, "z": z, "y": np.cross(z, x), "cg": cg, "theta": theta, "u": np.einsum("ni,ni->n", v, x),
            "w": np.einsum("ni,ni->n", v, z), "V_x": np.einsum("ni,ni->n", v, heading)}


def _wing(smooth: dict, body: dict, delta: float) -> tuple[dict, np.ndarray]:
    base = smooth["wing_base"][0]
    s = smooth["wing_tip"][0] - base
    span = np.linalg.norm(s, axis=1)
    e = s / span[:, None]
    side = 1.0 if np.mean(np.einsum("ni,ni->n", s, body["y"])) >= 0 else -1.0
    xs = math.cos(delta) * body["x"] + math.sin(delta) * body["z"]
    zs = -math.sin(delta) * body["x"] + math.cos(delta) * body["z"]
    ys = side * body["y"]
    dot = lambda a, b: np.einsum("ni,ni->n", a, b)                        # noqa: E731
    phi = np.arctan2(dot(e, xs), dot(e, ys))
    elev = np.arcsin(np.clip(-dot(e, zs), -1.0, 1.0))
    d = smooth["trailing_edge"][0] - base
    lead = -_unit(d - dot(d, e)[:, None] * e)                            # leading edge: away from the TE point
    c, sn, ce, se = np.cos(phi), np.sin(phi), np.cos(elev), np.sin(elev)
    et = c[:, None] * xs - sn[:, None] * ys
    eth = -(se * sn)[:, None] * xs - (se * c)[:, None] * ys - ce[:, None] * zs
    eta = np.unwrap(np.arctan2(dot(lead, eth), dot(lead, et)))
    return {"phi": np.unwrap(phi), "eta": eta, "elevation": elev}, span


def _mid_downstrokes(t, phi) -> np.ndarray:
    """Times of the upward crossings of phi through its mean (phi' > 0: mid-downstroke)."""
    x = phi - phi.mean()
    k = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    if len(k) < 2:
        raise InputError("markers", f"{len(k)} mid-downstroke(s)", "the record holds less than one whole wingbeat "
                         "(two mid-downstrokes are needed)")
    return t[k] - x[k] * (t[k + 1] - t[k]) / (x[k + 1] - x[k])
