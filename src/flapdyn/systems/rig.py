"""The 2-DOF pendulum rig of seed 004 (Kiani thesis Secs. 4.3-4.5) as a PeriodicSystem, state
x = (gamma, theta, gamma', theta') [rad, rad, rad/s, rad/s]: gamma the rod angle from the bottom
(hover at 90 deg), theta the body pitch from the horizontal (both absolute, so gravity and the
kinetic coupling take their simplest forms). Lagrange's equations (derivation in docs/rig.md) with
a = (m + m_rod/3) L^2, b = I_b + m e_g^2, c = m L e_g, W = (m + m_rod/2) g:

    a gamma'' - c sin(gamma - theta) theta'' + c cos(gamma - theta) theta'^2 + W L sin(gamma) = Q_gamma
    b theta'' - c sin(gamma - theta) gamma'' - c cos(gamma - theta) gamma'^2 - m g e_g cos(theta) = Q_theta

Q_gamma = L (F_T cos psi + F_N sin psi) - c_gamma gamma' + c_p (theta' - gamma'),
Q_theta = M_P - c_p (theta' - gamma'), psi = gamma - theta - delta: F_T along the drive's thrust
axis (the body axis turned nose-up by delta), F_N along its upward normal, M_P the drive's pitch
moment about the pin. A drive gives them as loads linear in the pin's velocity,
[F_T, F_N, M_P] = f0(t) + G(t) [v_T, v_N, theta'], v_T = L gamma' cos psi, v_N = L gamma' sin psi:
the flapping mechanism by a flapdyn load model of its wing linearized at rest (seed 001 eq. 8),
the propeller as constant thrust with quasi-steady velocity terms (the time-invariant member).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from flapdyn.aero.linearization import derivative_series
from flapdyn.aero.registry import as_load_model
from flapdyn.models.rig import RigGeometry
from flapdyn.systems.periodic import PeriodicSystem

STATE_NAMES = ("gamma", "theta", "gamma_dot", "theta_dot")
# flyer loads (X, Z, M) -> rig loads (F_T, F_N, M_P), and rig velocities (v_T, v_N, q) -> flyer (u, w, q):
# the mechanism flyer's -z is the thrust axis, its x the thrust axis's downward normal (same matrix both ways)
FLYER_TO_RIG = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Drive:
    """A rig drive: loads about the pin linear in the pin velocity.

    Attributes
    ----------
    table : callable
        ``table(t)`` -> (f0 (nt, 3) [N, N, N m], G (nt, 3, 3) [N s/m, N s/m, N m s]) at times t [s]:
        [F_T, F_N, M_P] = f0 + G [v_T, v_N, theta'].
    period : float
        Period [s].
    breakpoints : tuple of float
        Times in [0, period) where the loads are not smooth [s].
    name : str
        Name of the drive.
    """

    table: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    period: float
    breakpoints: tuple[float, ...]
    name: str


def mechanism_model(flyer, frequency: float, thrust_offset: float):
    """The load model of the mechanism flyer at a frequency, its wing root e_T above the pin.

    The flyer's x is the thrust axis's downward normal, so x_h = -e_T.

    Parameters
    ----------
    flyer : Flyer
        The mechanism's flyer.
    frequency : float
        Flapping frequency [Hz].
    thrust_offset : float
        e_T [m].

    Returns
    -------
    LoadModel
        The flyer's load model at that frequency and hinge offset.
    """
    flyer = flyer.replace(kinematics=replace(flyer.kinematics, frequency=float(frequency)),
                          body=replace(flyer.body, hinge_offset=-float(thrust_offset)))
    return as_load_model(flyer)


def flapping_drive(model, wing_mass: float = 0.0, wing_cm_radius: float = 0.0) -> Drive:
    """The mechanism's loads about the pin from a load model of its wing, plus the wings' inertia.

    The loads are linearized in the body velocity at rest (complex step, aero.linearization). The
    inertial reaction of the two flapping wings (``wing_mass`` each, centre of mass
    ``wing_cm_radius`` out along the span) is F_N = 2 m_w r_w (sin phi)'' at the wing root (the
    lateral parts cancel; it passes through the root, on the normal through the pin, so it has no
    moment about the pin). Zero mean: it leaves the averaged equilibria and direct averaging as they
    are, and acts through the vibration of the pin.

    Parameters
    ----------
    model : LoadModel or Flyer
        Load model of the mechanism's wing (a flyer stands for its file's model).
    wing_mass : float
        Mass of one wing m_w [kg].
    wing_cm_radius : float
        Radius of the wing's centre of mass r_w [m].

    Returns
    -------
    Drive
        The drive.

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Eq. 8 (linearized loads).
    .. [2] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
    """
    model = as_load_model(model)
    body, kin = model.flyer.body, model.flyer.kinematics
    per_unit = np.array([body.mass, body.mass, body.pitch_inertia])
    shake = 2.0 * float(wing_mass) * float(wing_cm_radius)

    def table(t):
        t = np.asarray(t, dtype=float)
        g0, G = derivative_series(model, t)
        f0 = (g0 * per_unit) @ FLYER_TO_RIG.T
        if shake:
            ks = kin.evaluate(t, order=2)
            f0[:, 1] += shake * (np.cos(ks.phi) * ks.ddphi - np.sin(ks.phi) * ks.dphi ** 2)
        return f0, FLYER_TO_RIG @ (G * per_unit[:, None]) @ FLYER_TO_RIG
    return Drive(table, kin.period, tuple(kin.breakpoints()), f"flapping {kin.frequency:g} Hz ({model.name})")


def propeller_slope(thrust: float, disk_radius: float, air_density: float = 1.225) -> float:
    """Quasi-steady thrust slope -dT/dV = T / (2 v_i) = sqrt(rho A T / 2) of a propeller disk.

    v_i is the momentum-theory induced velocity sqrt(T / (2 rho A)) of a disk of radius
    ``disk_radius`` (an estimate: the blade inflow held fixed); used for the axial and the normal
    (H-force) slope alike.

    Parameters
    ----------
    thrust : float
        Thrust T [N].
    disk_radius : float
        Disk radius [m].
    air_density : float
        rho [kg/m^3].

    Returns
    -------
    float
        Slope [N s/m].
    """
    return float(np.sqrt(air_density * np.pi * disk_radius ** 2 * thrust / 2.0))


def propeller_drive(thrust: float, geometry: RigGeometry, disk_radius: float, station: float,
                    period: float = 0.05) -> Drive:
    """Constant-thrust propeller drive with quasi-steady velocity terms (time-invariant).

    With k = propeller_slope(T0, disk_radius): F_T = T0 - k (v_T - e_T theta'),
    F_N = -k (v_N + x_p theta'), M_P = -e_T F_T + x_p F_N.

    Parameters
    ----------
    thrust : float
        T0 [N].
    geometry : RigGeometry
        The rig (its thrust offset e_T [m]).
    disk_radius : float
        Disk radius [m].
    station : float
        x_p, propeller ahead of the pin along the thrust axis [m].
    period : float
        Time base of the analyses [s] (the drive is time-invariant).

    Returns
    -------
    Drive
        The drive.
    """
    e, xp, k = geometry.thrust_offset, station, propeller_slope(thrust, disk_radius)
    f0 = np.array([thrust, 0.0, -e * thrust])
    forces = np.array([[-k, 0.0, k * e], [0.0, -k, -k * xp]])
    G = np.vstack([forces, -e * forces[0] + xp * forces[1]])

    def table(t):
        n = np.size(t)
        return np.broadcast_to(f0, (n, 3)), np.broadcast_to(G, (n, 3, 3))
    return Drive(table, float(period), (), f"propeller {thrust:.4g} N")


def rig_rates(x, f0, G, geo: RigGeometry):
    """State derivative of the rig, d/dt (gamma, theta, gamma', theta') (module docstring).

    Complex-step safe.

    Parameters
    ----------
    x : array_like
        States (..., 4) [rad, rad, rad/s, rad/s].
    f0 : array_like
        Drive loads (..., 3) [N, N, N m], broadcastable against ``x[..., 0]``.
    G : array_like
        Drive velocity gains (..., 3, 3) [N s/m, N s/m, N m s].
    geo : RigGeometry
        The rig.

    Returns
    -------
    numpy.ndarray
        (..., 4) [rad/s, rad/s, rad/s^2, rad/s^2].
    """
    gam, th, gd, td = x[..., 0], x[..., 1], x[..., 2], x[..., 3]
    L, m, eg = geo.rod_length, geo.body_mass, geo.cg_offset
    a = (m + geo.rod_mass / 3.0) * L * L
    b = geo.body_inertia + m * eg * eg
    c = m * L * eg
    psi = gam - th - geo.thrust_inclination
    v = np.stack(np.broadcast_arrays(L * gd * np.cos(psi), L * gd * np.sin(psi), td), axis=-1)
    loads = f0 + np.einsum("...ij,...j->...i", G, v)
    slip = geo.pin_friction * (td - gd)
    q_gam = L * (loads[..., 0] * np.cos(psi) + loads[..., 1] * np.sin(psi)) - geo.pivot_friction * gd + slip
    q_th = loads[..., 2] - slip
    s, co = np.sin(gam - th), np.cos(gam - th)
    f_gam = q_gam - c * co * td * td - geo.pendulum_weight * L * np.sin(gam)
    f_th = q_th + c * co * gd * gd + m * geo.gravity * eg * np.cos(th)
    det = a * b - (c * s) ** 2
    return np.stack(np.broadcast_arrays(gd, td, (b * f_gam + c * s * f_th) / det, (c * s * f_gam + a * f_th) / det),
                    axis=-1)


def rig_energy(x, geo: RigGeometry) -> np.ndarray:
    """Kinetic plus potential energy of the rig (pivot at zero height).

    Parameters
    ----------
    x : array_like
        States (..., 4) [rad, rad, rad/s, rad/s].
    geo : RigGeometry
        The rig.

    Returns
    -------
    numpy.ndarray
        Energy (...) [J].
    """
    gam, th, gd, td = (x[..., i] for i in range(4))
    L, m, eg = geo.rod_length, geo.body_mass, geo.cg_offset
    kinetic = 0.5 * ((m + geo.rod_mass / 3.0) * L * L * gd ** 2 + (geo.body_inertia + m * eg * eg) * td ** 2) \
        - m * L * eg * np.sin(gam - th) * gd * td
    return kinetic - geo.pendulum_weight * L * np.cos(gam) - m * geo.gravity * eg * np.sin(th)


def rig_system(geometry: RigGeometry, drive: Drive) -> PeriodicSystem:
    """The rig with a drive as a PeriodicSystem in physical time (period: the drive's).

    Parameters
    ----------
    geometry : RigGeometry
        The rig.
    drive : Drive
        Flapping mechanism or propeller.

    Returns
    -------
    PeriodicSystem
        State (gamma, theta, gamma', theta') [rad, rad, rad/s, rad/s].

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
       Secs. 4.3-4.5.
    """
    cache = {}

    def loads_at(t):
        t = np.asarray(t, dtype=float)
        key = (t.shape, t.tobytes())
        if key not in cache:
            cache.clear()
            cache[key] = drive.table(t)
        return cache[key]

    def rhs(x, t):
        f0, G = loads_at(t)
        return rig_rates(np.asarray(x)[..., None, :], f0, G, geometry)

    def sampler_factory(times):
        f0, G = drive.table(times)

        def f(x, k):
            shape = (len(k),) + (1,) * (x.ndim - 2)
            return rig_rates(x, f0[k].reshape(shape + (3,)), G[k].reshape(shape + (3, 3)), geometry)
        return f
    return PeriodicSystem(rhs=rhs, period=drive.period, state_names=STATE_NAMES, breakpoints=drive.breakpoints,
                          name=f"rig:{drive.name}", sampler_factory=sampler_factory, angles=(0, 1))
