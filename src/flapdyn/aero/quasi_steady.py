"""Quasi-steady blade-element loads of Taha, Hajj & Nayfeh (2014), seed 000, Sec. II.B-C.

Each wing section (radius r, chord c) moves with the stroke and the body. Its velocity
relative to still air, in the section plane spanned by the downstroke direction e_t and the
upward normal of the stroke plane, is

    v_t = U = r phi' + u cos(phi)                       (seed 000 eq. 3, first order)
    v_up = -w_eff,  w_eff = w - q (x_h + r sin(phi))    (induced angle alpha_i ~ w_eff / |U|)

and the chord (trailing to leading edge) points at the angle eta from e_t. The translational
(leading-edge-vortex) loads C_L = A sin 2a and C_D = 2 A sin^2 a add up to a force normal to
the chord, C_N = 2 A sin a, with no chordwise part; written with vectors,

    F_trans = -rho A c |v| (v . n) n,      n = (-sin eta, cos eta)

which is the seed's lift and drag at the exact angle of attack, signed correctly on both
half-strokes without sgn(U). Rotational lift is Kutta-Joukowski with the circulation
Gamma = pi c^2 (3/4 - x0_hat) (eta' + q cos phi), F_rot = rho Gamma (w_eff, U) (perpendicular to v).
All forces act at the quarter chord, x_cp = x_h + r sin phi + dx c cos(eta) cos(phi),
z_cp = -dx c sin(eta) (dx = x0_hat - 1/4), so M' = z_cp X' - x_cp Z' + tau_v cos(phi), with the
viscous rotational damping tau_v = -(pi/16) rho c^4 (mu1 f + mu2 |w_s|) w_s, w_s = eta' + q cos phi
(Berman & Wang 2007). Linearized in the body state, these are exactly the seed's Eqs. (6)-(7).

Inclined stroke plane (models/flight.py): the stroke plane is turned nose-down by delta relative to
the body, so the model above runs in the stroke-plane frame (e_s, n_dn) = body (x, z) turned by
delta: the body velocity enters as u_s = u cos(delta) + w sin(delta), w_s = w cos(delta) - u sin(delta),
the hinge sits at a_h = x_h cos(delta) along e_s and b_h = -x_h sin(delta) along n_dn (so pitch rate adds
q b_h to the chordwise and -q (a_h + r sin phi) to the normal velocity), and the forces are turned
back to body axes; the moment about y is the same in both frames. delta = 0 is the seed-000 model
exactly. The free stream of forward flight is the body state itself (chi = (u0, w0, q, theta) at
trim, Flyer.trim_state).

Elevation theta(t) (aero/blade_element.py for the geometry): the same section law on the section
plane (e_t, e_theta) with U, W = -v . e_theta and the spin eta' + phi' sin(theta) + q cos(theta)
cos(phi) in place of U, w_eff and eta' + q cos(phi); F_up becomes F_th along e_theta, the quarter
chord sits at (x_arm + dx c (cos eta cos phi - sin eta sin theta sin phi), z_arm - dx c sin(eta)
cos(theta)), tau_v projects with cos(theta) cos(phi), and the power is -sum (F_t r phi' cos(theta)
+ F_th r theta'). A wing on a cone (theta constant, hover) has U = r phi' cos(theta), W = 0: its
translational section forces are those of the flat stroke at r phi' cos(theta), so with no
rotational terms the lift and the power are cos^3(theta) times the flat wing's.

Loads are totals for both wings in body axes (x forward, z down, M nose up) [N, N, N m].
``QuasiSteadyModel`` is this model behind the load-model contract (aero/loads.py), registered as
``quasi_steady``; its parameters are mu1 and mu2 ([aero.quasi_steady] in a flyer file).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from flapdyn.aero.blade_element import (BladeElementModel, elevated, elevated_forces, frame_constants, span_moments,
                                        span_sum, stroke_plane_velocity)
from flapdyn.aero.loads import Loads, Parameter
from flapdyn.models.flyer import Flyer
from flapdyn.models.wing import SPAN_NODES
from flapdyn.numerics.complex_step import cs_abs, cs_hypot

TAHA_2014 = ("Taha, H. E., Hajj, M. R. & Nayfeh, A. H. (2014). Longitudinal flight dynamics of hovering "
             "MAVs/insects. J. Guid. Control Dyn. 37(3), 970-978 (seed 000), Sec. II.B-C")
BERMAN_WANG_2007 = ("Berman, G. J. & Wang, Z. J. (2007). Energy-minimizing kinematics in hovering insect flight. "
                    "J. Fluid Mech. 582, 153-168 (mu1 = mu2 = 0.2, as quoted in seed 000)")


class QuasiSteadyModel(BladeElementModel):
    """The seed-000 quasi-steady blade-element model behind the load-model contract.

    Translational (leading-edge-vortex) lift and drag, rotational lift and viscous rotational
    damping (module docstring), registered as ``quasi_steady``. Spanwise integration uses
    ``span_nodes`` nodes per wing (the chord law's own rule, models/wing.py).

    Parameters
    ----------
    flyer : Flyer
        The flyer the model is made for.
    parameters : mapping of str to float, optional
        ``mu1``, ``mu2`` [-]: the viscous rotational damping tau_v = -(pi/16) rho c^4
        (mu1 f + mu2 |w|) w (Berman & Wang 2007; default 0.2 each, as quoted in seed 000); they
        override the flyer file's ``[aero.quasi_steady]`` table.
    span_nodes : int
        Quadrature nodes along the span of one wing; default ``SPAN_NODES`` (32).

    Raises
    ------
    InputError
        If a parameter is unknown or out of range [0, 100].

    References
    ----------
    .. [1] Taha, H. E., Hajj, M. R. & Nayfeh, A. H. (2014). Longitudinal flight dynamics of
       hovering MAVs/insects. J. Guid. Control Dyn. 37(3), 970-978.
       Sec. II.B-C, eqs. (2)-(7).
    .. [2] Berman, G. J. & Wang, Z. J. (2007). Energy-minimizing kinematics in hovering insect
       flight. J. Fluid Mech. 582, 153-168.
    """

    name = "quasi_steady"
    title = "quasi-steady blade element, translational + rotational lift, viscous rotational damping"
    reference = TAHA_2014
    parameters = (
        Parameter("mu1", 0.2, 0.0, 100.0, "", "viscous rotational damping, frequency part: tau_v = -(pi/16) rho "
                  "c^4 (mu1 f + mu2 |w|) w", BERMAN_WANG_2007),
        Parameter("mu2", 0.2, 0.0, 100.0, "", "viscous rotational damping, pitch-rate part", BERMAN_WANG_2007),
    )
    requirements = ("any stroke, pitch and elevation law (the rotational terms use eta', which is zero for "
                    "instantaneous flips)")

    @staticmethod
    def constants(flyer: Flyer, values: dict) -> dict:
        return _constants(flyer, values)

    @staticmethod
    def span_loads(ks, span, constants: dict, chi, power: bool = False):
        r, c, w = span
        sections = _Sections(phi=ks.phi[..., None], dphi=ks.dphi[..., None], eta=ks.eta[..., None],
                             deta=ks.deta[..., None], r=r, c=c, weights=w, **constants)
        if ks.theta is not None:
            sections = sections._replace(theta=ks.theta[..., None], dtheta=ks.dtheta[..., None])
            return _elevated_loads(sections, chi, power)
        return _section_loads(sections, chi, power)


def quasi_steady_loads(flyer: Flyer, chi, t, *, span_nodes: int = SPAN_NODES, kinematics_state=None) -> Loads:
    """Loads of both wings by the quasi-steady model at body states chi and times t.

    Uses the flyer's ``[aero.quasi_steady]`` parameters (defaults otherwise). Vectorized over the
    batch, time and span.

    Parameters
    ----------
    flyer : Flyer
        The flyer.
    chi : array_like
        Body state (u, w, q, theta) [m/s, m/s, rad/s, rad], shape (..., 4); real or complex
        (complex step). theta does not enter the loads (still air); it is accepted so that every
        load model has the same signature.
    t : array_like
        Times [s], shape (nt,).
    span_nodes : int
        Quadrature nodes along the span of one wing.
    kinematics_state : KinematicState, optional
        The kinematics at ``t``, if already evaluated.

    Returns
    -------
    Loads
        X, Z [N] and M [N m] in body axes, arrays of shape (..., nt).

    References
    ----------
    .. [1] Taha, H. E., Hajj, M. R. & Nayfeh, A. H. (2014). Longitudinal flight dynamics of
       hovering MAVs/insects. J. Guid. Control Dyn. 37(3), 970-978.
       Sec. II.B-C.
    """
    model = QuasiSteadyModel(flyer, span_nodes=span_nodes)
    if kinematics_state is None:
        return model.loads(chi, t)
    return model.evaluate(np.asarray(chi)[..., None, :], kinematics_state)


class _Sections(NamedTuple):
    """Inputs of the section loads, shaped to broadcast against the state: kinematic arrays end in
    a span axis of length 1, span arrays and the span weights in (nr,); a batch adds leading axes
    (and the constants become arrays shaped like them)."""

    phi: np.ndarray
    dphi: np.ndarray
    eta: np.ndarray
    deta: np.ndarray
    r: np.ndarray
    c: np.ndarray
    weights: np.ndarray
    rho: float
    A: float
    a_h: float      # hinge along the stroke plane's downstroke direction [m]
    b_h: float      # hinge along the stroke plane's lower normal [m]
    cd: float       # cos(delta), delta = stroke plane tilt relative to the body
    sd: float       # sin(delta)
    dx: float
    rot: float
    mu1_f: float
    mu2: float
    theta: np.ndarray | None = None    # elevation [rad] and its rate [rad/s]; None: none
    dtheta: np.ndarray | None = None


def _constants(flyer: Flyer, values: dict) -> dict:
    return {**frame_constants(flyer), "A": flyer.lift_factor, "rot": np.pi * (0.75 - flyer.body.hinge_chord_fraction),
            "mu1_f": values["mu1"] * flyer.kinematics.frequency, "mu2": values["mu2"]}


def _section_loads(p: _Sections, chi, power: bool = False) -> Loads:
    """Blade-element loads summed over the span of both wings (module docstring) at states chi
    (..., 4) broadcasting against the kinematic arrays; with ``power`` the flapping power instead
    (QuasiSteadyModel.power).

    Only the translational force varies along the span in a way that does not factor: the
    rotational force is rho Gamma = g(r) omega(t) times the section velocity, the viscous torque
    k(r) times a function of t, and every arm is a + b r + d c(r) with a, b, d functions of t. So the
    span sums are weighted sums of three arrays (trans, U, w_eff) over (time, span), and the rest
    is arithmetic on (..., nt, 1): the same loads as summing each section's (F_x, F_z, M_y), to
    rounding."""
    u_b = chi[..., 0, None]
    w_b = chi[..., 1, None]
    q = chi[..., 2, None]
    flat = isinstance(p.sd, float) and p.sd == 0.0       # one flyer, stroke plane level with the body axes
    if flat:
        u, w = u_b, w_b
    else:
        u = u_b * p.cd + w_b * p.sd + q * p.b_h              # along the stroke plane, with the hinge's q-velocity
        w = w_b * p.cd - u_b * p.sd
    r, c, wt = p.r, p.c, p.weights
    cph, sph = np.cos(p.phi), np.sin(p.phi)
    ceta, seta = np.cos(p.eta), np.sin(p.eta)

    U = r * p.dphi + u * cph                                 # (..., nt, nr)
    w_eff = w - q * (p.a_h + r * sph)
    trans = cs_hypot(U, w_eff) * (U * seta + w_eff * ceta)   # force along n: -rho A c |v| (v . n), over rho A c
    omega = p.deta + q * cph                                 # section pitch rate (..., nt, 1)
    a = (p.rho * p.A * c) * wt                               # rho A c, with the span weights
    g = (p.rho * p.rot * c**2) * wt                          # rho Gamma / omega, with the span weights
    if power:                                                # -sum F_t r phi'
        trans_r, = span_moments(trans, (r * a,))
        w_eff_r, = span_moments(w_eff, (r * g,))
        return (-p.dphi * (omega * w_eff_r - seta * trans_r))[..., 0]
    trans_1, trans_r, trans_c = span_moments(trans, (a, r * a, c * a))
    U_1, U_r, U_c = span_moments(U, (g, r * g, c * g))
    w_eff_1, w_eff_c = span_moments(w_eff, (g, c * g))
    F_t = omega * w_eff_1 - seta * trans_1                   # sum of F_t = rho Gamma w_eff - trans sin(eta)
    cF_t = omega * w_eff_c - seta * trans_c                  # sum of c F_t
    F_up = ceta * trans_1 + omega * U_1                      # sum of F_up = trans cos(eta) + rho Gamma U, and of
    rF_up = ceta * trans_r + omega * U_r                     # r F_up and c F_up
    cF_up = ceta * trans_c + omega * U_c
    Fx = F_t * cph                                           # stroke-plane frame (e_s, n_dn)
    Fz = -F_up
    # M = sum z_cp F_x - x_cp F_z + tau_v, with z_cp = b_h - dx c sin(eta) and
    # x_cp = a_h + r sin(phi) + dx c cos(eta) cos(phi) (quarter chord)
    tau_v = np.sum((-np.pi / 16.0 * p.rho * c**4) * wt, axis=-1, keepdims=True) * (
        (p.mu1_f + p.mu2 * cs_abs(omega)) * omega * cph)
    My = (p.a_h * F_up + sph * rF_up + (p.dx * cph) * (ceta * cF_up - seta * cF_t)) + tau_v
    if not flat:                                             # back to body axes
        My = My + p.b_h * Fx
        Fx, Fz = Fx * p.cd - Fz * p.sd, Fx * p.sd + Fz * p.cd
    return Loads(Fx[..., 0], Fz[..., 0], My[..., 0])


def _elevated_loads(p: _Sections, chi, power: bool = False) -> Loads:
    """_section_loads with the elevation (module docstring): the same section law on (U, W, spin)."""
    u_s, w_s = stroke_plane_velocity(chi[..., 0, None], chi[..., 1, None], p.cd, p.sd)
    q = chi[..., 2, None]
    r, c = p.r, p.c
    g = elevated(p.phi, p.dphi, p.deta, p.theta, p.dtheta, r, p.a_h, p.b_h, u_s, w_s, q)
    ceta, seta = np.cos(p.eta), np.sin(p.eta)
    trans = (p.rho * p.A * c) * cs_hypot(g.U, g.W) * (g.U * seta + g.W * ceta)
    rho_gamma = (p.rho * p.rot * c**2) * g.spin
    F_t = rho_gamma * g.W - trans * seta                     # along e_t
    F_th = trans * ceta + rho_gamma * g.U                    # along e_theta
    if power:
        return span_sum(-(F_t * (r * p.dphi * g.cth) + F_th * (r * p.dtheta)), p.weights)
    Fx, Fz = elevated_forces(g, F_t, F_th)
    x_cp = g.x_arm + p.dx * c * (ceta * g.cph - seta * g.sth * g.sph)
    z_cp = g.z_arm - p.dx * c * seta * g.cth
    tau_v = (-np.pi / 16.0 * p.rho * c**4) * ((p.mu1_f + p.mu2 * cs_abs(g.spin)) * g.spin * g.cth * g.cph)
    My = z_cp * Fx - x_cp * Fz + tau_v
    Fx, Fz = Fx * p.cd - Fz * p.sd, Fx * p.sd + Fz * p.cd
    return Loads(*(span_sum(F, p.weights) for F in (Fx, Fz, My)))
