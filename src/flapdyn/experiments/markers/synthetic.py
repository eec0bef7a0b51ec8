"""A synthetic moth for tests and examples: a flyer trimmed with a load model, a disturbance
simulated by flapdyn (studies/simulation.py), the five markers of setup.py placed on the moving
body and wing, noise and gaps added, written as a DLTdv8 flat file; with the truth it came from.

Geometry (lab axes X forward, Y to the left, Z up; the body moves in the X-Z plane): the body
axis x_b = (cos theta, 0, sin theta), z_b = (sin theta, 0, -cos theta) (down), the right wing on
y_b = -Y. Head and abdomen tip at +-``body_half_length`` along x_b from the centre of mass, the
wing base at the hinge (body.hinge_offset along x_b), the tip at R along the span, the trailing-
edge point at ``te_radius`` R, (1 - x0) chords behind the pitch axis (x0: the hinge's chord
fraction), with the span and chord directions of models/kinematics.py and aero/blade_element.py.
The centre of mass moves with the simulated u, w in body axes (integrated in the lab frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import CubicSpline

ROLE_ORDER = ("head", "tail", "wing_base", "trailing_edge", "wing_tip")    # DLTdv points 1..5


@dataclass(frozen=True)
class SyntheticMoth:
    """A synthetic marker record with its truth.

    Attributes
    ----------
    points : numpy.ndarray
        (frames, 5, 3) marker points [mm] with noise and NaN gaps.
    fps : float
        Frame rate [frames/s].
    truth : dict
        Per frame: ``t`` [s], ``theta`` [rad], ``V_x``, ``u``, ``w`` [m/s], ``q`` [rad/s].
    frequency_hz : float
        Wingbeat frequency [Hz].
    stroke_amplitude_deg : float
        Stroke amplitude [deg].
    model : LoadModel
        Load model of the trimmed flyer.
    disturbance : numpy.ndarray
        (4,) [u, w, q, theta] [m/s, m/s, rad/s, rad].
    noise_mm : float
        Standard deviation of the marker noise [mm].
    """

    points: np.ndarray
    fps: float
    truth: dict
    frequency_hz: float
    stroke_amplitude_deg: float
    model: object
    disturbance: np.ndarray
    noise_mm: float


def synthetic_moth(flyer="hawkmoth_sun", loads: str = "unsteady", *, q0_deg_s: float = -150.0, theta0_deg: float = 0.0,
                   cycles: int = 6, fps: float = 2000.0, noise_mm: float = 0.05, gaps: int = 3, gap_frames: int = 3,
                   body_half_length: float = 0.0225, te_radius: float = 0.7, seed: int = 0) -> SyntheticMoth:
    """A synthetic moth filmed after a disturbance (module docstring).

    Parameters
    ----------
    flyer : str
        Flyer name; default ``hawkmoth_sun``.
    loads : str
        Load model name (trimmed with its file's trim method); default ``unsteady``.
    q0_deg_s : float
        Pitch-rate disturbance [deg/s] (seed 001's cases are pitch-rate disturbances).
    theta0_deg : float
        Pitch disturbance [deg].
    cycles : int
        Wingbeats filmed.
    fps : float
        Frame rate [frames/s].
    noise_mm : float
        Standard deviation of the marker noise [mm].
    gaps : int
        Number of gaps (NaN runs) put into the markers.
    gap_frames : int
        Length of each gap [frames].
    body_half_length : float
        Head (and tail) distance from the centre of mass [m].
    te_radius : float
        Radius of the trailing-edge marker as a fraction of the wing length [-].
    seed : int
        Random seed.

    Returns
    -------
    SyntheticMoth
        The record and its truth.
    """
    model, d, ts, state = _simulated(flyer, loads, float(q0_deg_s), float(theta0_deg), int(cycles))
    f = model.flyer
    t = np.arange(int(math.floor(ts[-1] * fps)) + 1) / fps
    truth = {k: CubicSpline(ts, v)(t) for k, v in state.items()}
    th = truth["theta"]
    vx_lab = state["u"] * np.cos(state["theta"]) + state["w"] * np.sin(state["theta"])
    vz_lab = state["u"] * np.sin(state["theta"]) - state["w"] * np.cos(state["theta"])       # up
    cg = np.stack([CubicSpline(ts, cumulative_trapezoid(v, ts, initial=0.0))(t) for v in (vx_lab, vz_lab)], axis=1)
    truth["V_x"] = truth["u"] * np.cos(th) + truth["w"] * np.sin(th)
    truth["t"] = t
    pts = _markers(f, t, th, cg, body_half_length, te_radius) * 1e3
    rng = np.random.default_rng(seed)
    pts = pts + rng.normal(scale=noise_mm, size=pts.shape)
    for _ in range(gaps):
        k, start = rng.integers(1, 5), rng.integers(10, len(t) - 10 - gap_frames)
        pts[start:start + gap_frames, k] = np.nan
    return SyntheticMoth(pts, float(fps), truth, f.kinematics.frequency, math.degrees(f.kinematics.stroke.amplitude),
                         model, d, float(noise_mm))


@lru_cache(maxsize=8)
def _simulated(flyer: str, loads: str, q0_deg_s: float, theta0_deg: float, cycles: int):
    """(trimmed model, disturbance, times, states u, w, q, theta) of the simulated moth (kept: the
    tests film one simulation at several frame rates and noise levels)."""
    from flapdyn.aero.registry import load_model
    from flapdyn.models.species import load_flyer
    from flapdyn.studies.simulation import disturbance, simulate_flyer
    from flapdyn.studies.trim import trim

    tr = trim(load_model(load_flyer(flyer), loads), sensitivity=False)
    d = disturbance(0.0, 0.0, q0_deg_s, theta0_deg)
    ds = simulate_flyer(tr.model, d, cycles=cycles, steps_per_period=400, aero="full", averaged=False)
    return tr.model, d, ds["time"].values, {k: ds[k].values[0] for k in ("u", "w", "q", "theta")}


def _markers(flyer, t, theta, cg_xz, half, te_radius) -> np.ndarray:
    """(frames, 5, 3) marker positions [m] in the lab frame (module docstring)."""
    n = len(t)
    zeros = np.zeros(n)
    x = np.stack([np.cos(theta), zeros, np.sin(theta)], axis=1)
    z = np.stack([np.sin(theta), zeros, -np.cos(theta)], axis=1)
    y = np.tile([0.0, -1.0, 0.0], (n, 1))
    cg = np.stack([cg_xz[:, 0], zeros, cg_xz[:, 1]], axis=1)
    delta = flyer.flight.stroke_plane_tilt
    xs = math.cos(delta) * x + math.sin(delta) * z
    zs = -math.sin(delta) * x + math.cos(delta) * z
    ks = flyer.kinematics.evaluate(t)
    phi, eta = ks.phi, ks.eta
    el = np.zeros(n) if ks.theta is None else ks.theta
    col = lambda v: v[:, None]                                            # noqa: E731
    span = col(np.cos(el) * np.sin(phi)) * xs + col(np.cos(el) * np.cos(phi)) * y - col(np.sin(el)) * zs
    et = col(np.cos(phi)) * xs - col(np.sin(phi)) * y
    eth = -col(np.sin(el) * np.sin(phi)) * xs - col(np.sin(el) * np.cos(phi)) * y - col(np.cos(el)) * zs
    lead = col(np.cos(eta)) * et + col(np.sin(eta)) * eth
    R, x0 = flyer.wing.length, flyer.body.hinge_chord_fraction
    base = cg + flyer.body.hinge_offset * x
    r = te_radius * R
    te = base + r * span - (1.0 - x0) * float(flyer.wing.chord(r)) * lead
    return np.stack([cg + half * x, cg - half * x, base, te, base + R * span], axis=1)
