r"""Quasi-static pitch stability of a flapping wing in forward flight, blade element by blade
element: Taylor & Thomas (2002), "Animal flight dynamics II. Longitudinal stability in flapping
flight", J. theor. Biol. 214, 351-370 (seed 003), Sec. 4, eqs 5-25.

The question is the sign of dM/d(alpha_b), the change of the pitching moment about the centre of
gravity with the body angle of attack when the wing kinematics stay fixed to the body; negative
is statically stable. Hovering gives zero (first order); flapping at a forward speed multiplies
whatever the gliding geometry gives.

Element model (seed 003 Secs 4.2-4.5; rebuilt, the extracted text is garbled)
---------------------------------------------------------------------------
An element of one wing at radius r [m] (r_hat = r / R of the paper), chord c [m], width dr [m]
sees, in its chordwise plane (the plane normal to the wing's long axis), the oncoming flow u [m/s]
(the chordwise component of the flow due to forward flight) and the flow due to flapping,
v = r R Omega in the paper's notation [m/s] (Omega: the angular speed |phi'| [rad/s]). phi is the
included angle [rad] between the oncoming flow vector and the wing's flapping velocity (obtuse on
the downstroke, acute on the upstroke of seed 003's Fig. 5); the relative flow is their difference:

    V^2   = v^2 + u^2 - 2 v u cos(phi)                              (eq. 8)   [m^2/s^2]
    Q     = rho V^2 / 2,  F = Q a alpha_w c dr                        (eq. 7)   [Pa], [N]
    zeta  = atan2(u sin phi, v - u cos phi)                           (eq. 13)  [rad]
    dzeta/dphi = (v u cos phi - u^2) / V^2                            (eq. 15)  [1]
    dQ/dalpha_b = p rho v u sin phi                                   (eq. 10)  [Pa/rad]
    dalpha_w/dalpha_b = -e dzeta/dphi                                 (eq. 11)
    dgamma/dalpha_b   = -dzeta/dphi                                   (eq. 19)
    M_ac  = e Q C_Mac c^2 dr,  dM_ac/dalpha_b = e p rho v u sin(phi) C_Mac c^2 dr   (eqs 17-18)
    M_w   = F (x_w cos gamma + z_w sin gamma) + M_ac                   (eq. 5)   [N m]

zeta is the angle between the relative flow and the stroke plane (written with atan2, so that
it stays right when v < u cos phi near the root); a is the lift slope [1/rad]; alpha_w the angle
of attack, positive when the force F points to the upper side of the stroke plane; gamma the
forward inclination of F from the body's upward axis (-z); (x_w, z_w) the aerodynamic centre
relative to the centre of gravity in body axes (x forward, z down) [m]. Then

    dM_w/dalpha_b = cos(sigma) (rho/2) a c dr {
          (x_w cos g + z_w sin g) [e (u^2 - v u cos phi) + 2 p alpha_w v u sin phi]
        + (z_w cos g - x_w sin g) alpha_w (u^2 - v u cos phi)
        + e p C_Mac (2 c / a) v u sin phi }                                        (eqs 20-22)
      = cos(sigma) (rho/2) u^2 a c dr {
          (x_w cos g + z_w sin g) [e (1 - (r_hat/J) cos phi) + 2 p alpha_w (r_hat/J) sin phi]
        + (z_w cos g - x_w sin g) alpha_w (1 - (r_hat/J) cos phi)
        + e p C_Mac 2 c r_hat sin(phi) / (J a) }                                   (eq. 23)

with the advance ratio J = u / (R Omega) and r_hat / J = v / u, and the coefficient form

    dC_Mw/dalpha_b = dM_w/dalpha_b / ((rho/2) u^2 c^2 dr)                       (eq. 24) [1/rad]

Every term carries a factor u: hovering (u = 0) gives exactly zero (seed 003 Sec. 4.6). With v = 0
(gliding, 1/J = 0) the braces reduce to the fixed-wing result
dM/dalpha = Q a S (x cos g + z sin g) + Q C_L S (z cos g - x sin g), Q = rho u^2 / 2, S = c dr.

Two signs the paper fixes by its Fig. 6 are kept explicit: p = dphi/dalpha_b = +-1 and e = +-1,
the sense of the rotation from the incoming flow to the force (section nose-up sense; e = +1 when
it is body nose-up). Seed 003 draws both half-strokes with p = e = +1, which is eq. 23 exactly as
printed (``signs="paper"``). The geometry decides them: p = +1 when the oncoming flow arrives from
the side of the stroke plane that the flapping velocity turns towards nose-up (steep stroke
planes of birds and locusts on the downstroke), p = -1 on the other side (a horizontal,
hover-like stroke plane in slow flight, where a nose-up disturbance lowers the dynamic pressure on
the downstroke); e = -1 where the wing moves backwards fast enough that the flow meets it from
behind the body (the upstroke of an insect). The derivation: in the element's plane let theta_u,
theta_d be the directions of the oncoming flow and of the incoming relative flow, measured in the
body nose-up sense. A nose-up disturbance turns the oncoming flow by dtheta_u = -dalpha_b (the
wing and stroke plane are fixed to the body), so dphi/dalpha_b = -kappa with kappa = +1 when the
oncoming flow lies on the nose-up side of the flapping velocity; theta_d - theta_f = -kappa zeta
gives dtheta_d/dalpha_b = dzeta/dphi for either kappa, hence eqs 11 and 19 with the signs above.

Geometry from flapdyn (models/flight.py, aero/quasi_steady.py)
-------------------------------------------------------------
Body axes x forward, y right, z down; the right wing (the left one mirrors it and adds the same
pitching moment, so totals are twice the right wing). delta = beta + chi is the stroke plane's
nose-down tilt relative to the body (``FlightCondition.stroke_plane_tilt``), alpha_b = chi - gamma_c
the body angle of attack:

    e_s  = (cos delta, 0, sin delta)      downstroke direction at mid-stroke
    n_up = (sin delta, 0, -cos delta)     upper normal of the stroke plane
    e_r  = cos(phi_s) e_y + sin(phi_s) e_s          wing long axis, stroke angle phi_s(t)
    e_t  = cos(phi_s) e_s - sin(phi_s) e_y          chordwise direction of the downstroke
    wing velocity        r phi_s' e_t               (flapping speed v = r |phi_s'|, Omega = |phi_s'|)
    oncoming flow        W = -U (cos alpha_b, 0, sin alpha_b)   (air relative to the body)
    chord (LE direction) cos(eta) e_t + sin(eta) n_up            (flapdyn's wing pitch eta(t))

In the element's plane, with coordinates (a, b) along (e_t, n_up) (a body nose-up basis):
u_vec = -U (cos phi_s cos(delta - alpha_b), sin(delta - alpha_b)), u = |u_vec| (the spanwise
part U sin phi_s cos(delta - alpha_b) is dropped, as the paper does), v_f = (r phi_s', 0); phi is the
angle between u_vec and v_f; the incoming flow is d = (v_f - u_vec) / V; the force direction
L = e (-d_b, d_a) with e = sign(d_a), so that L . n_up >= 0; alpha_w = e * angle(d -> chord).
The section is drawn in the body x-z plane by turning the wing back to phi_s = 0 (e_t -> e_s), which
is the picture of the paper's Fig. 5: gamma = atan2(L_x, -L_z) with
L_x = L_a cos delta + L_b sin delta, L_z = L_a sin delta - L_b cos delta. The aerodynamic centre
sits at the quarter chord, (x0_hat - 1/4) c ahead of the hinge line along the chord, the wing
root at the hinge (x_h, 0, 0) (``Body.hinge_offset``, forward of the CG):

    x_w = x_h + (r sin phi_s + dx c cos eta cos phi_s) cos delta + dx c sin eta sin delta
    z_w =       (r sin phi_s + dx c cos eta cos phi_s) sin delta - dx c sin eta cos delta

(dx = x0_hat - 1/4; the same point as the centre of pressure of aero/quasi_steady.py). The sweep
sigma is the angle between the wing's long axis and the y axis, sigma = phi_s, and cos(sigma) =
e_r . e_y is exactly the rate at which a body pitch rotation turns the flow within the element's
plane, which is where the paper's cos(sigma) belongs in the derivative.

Approximations (the paper's): linear lift C_l = a alpha_w normal to the relative flow (no drag,
no stall; flapdyn's hover model uses the normal force 2 A sin alpha instead); the magnitude of
the chordwise oncoming flow held fixed under the disturbance; the swept section's force drawn in
the x-z plane. :func:`direct_pitch_derivative` differentiates the pitching moment about y of the
same elements in 3-D vectors (the chordwise flow recomputed, the force left in the element's
plane) by central differences; the two agree to round-off where phi_s = 0 and differ by
O(sin^2 phi_s) elsewhere, and the result reports both. Where it is computed, the verdict, M_alpha
and the neutral point follow the direct derivative (StaticStability.verdict_total): for a wide
stroke at an advance ratio near 1 the reduction can have the wrong sign (the desert locust at
3.5 m/s: eq. 23 +1.93e-5, direct -1.27e-5 N m/rad, chiefly because eq. 23 holds the chordwise
flow speed fixed; docs/forward-flight.md), and the verdict then says so.

Eq. 25 (Sec. 4.7), the pitch equilibrium F_w (x_w cos gamma + z_w sin gamma) + M_ac = 0 with the
force-weighted point of action: :func:`pitch_equilibrium` (PitchEquilibrium). The same question
asked of a flapdyn load model: :func:`load_model_pitch_derivative`.

Units: SI; angles [rad]; moments [N m]; derivatives per radian of alpha_b.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flapdyn.errors import InputError, require_number
from flapdyn.models.flight import FlightCondition
from flapdyn.models.kinematics import require_no_elevation
from flapdyn.models.wing import SPAN_NODES

SIGNS = ("geometry", "paper")
DIRECT_STEP = 1e-6          # [rad] central-difference step of direct_pitch_derivative


# --------------------------------------------------------------------------------------------
# eqs 8-19: one element (NumPy arrays broadcasting over (time, span))


def relative_speed(v, u, phi):
    """Speed of the relative flow at a blade element (seed 003 eq. 8).

    V = sqrt(v^2 + u^2 - 2 v u cos phi). Arrays broadcast.

    Parameters
    ----------
    v : array_like
        Flapping speed v = r R Omega [m/s].
    u : array_like
        Chordwise oncoming flow [m/s].
    phi : array_like
        Included angle between the oncoming flow and the flapping velocity [rad].

    Returns
    -------
    numpy.ndarray
        V [m/s].

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
    """
    return np.sqrt(np.maximum(v * v + u * u - 2.0 * v * u * np.cos(phi), 0.0))


def dynamic_pressure_derivative(rho, v, u, phi, dphi_dalpha=1.0):
    """dQ/dalpha_b = p rho v u sin(phi) (seed 003 eq. 10).

    Parameters
    ----------
    rho : float
        Air density [kg/m^3].
    v, u : array_like
        Flapping speed and chordwise oncoming flow [m/s].
    phi : array_like
        Included angle [rad].
    dphi_dalpha : float or array_like
        p = dphi/dalpha_b (+-1; +1 in the paper).

    Returns
    -------
    numpy.ndarray
        dQ/dalpha_b [Pa/rad].

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
    """
    return dphi_dalpha * rho * v * u * np.sin(phi)


def zeta_angle(v, u, phi):
    """Angle zeta between the relative flow and the stroke plane (seed 003 eq. 13).

    zeta = atan2(u sin phi, v - u cos phi): the paper's arctan, on the right branch.

    Parameters
    ----------
    v, u : array_like
        Flapping speed and chordwise oncoming flow [m/s].
    phi : array_like
        Included angle [rad].

    Returns
    -------
    numpy.ndarray
        zeta [rad].

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
    """
    return np.arctan2(u * np.sin(phi), v - u * np.cos(phi))


def zeta_derivative(v, u, phi):
    """dzeta/dphi = (v u cos phi - u^2) / V^2 (seed 003 eq. 15; zero where V = 0).

    Parameters
    ----------
    v, u : array_like
        Flapping speed and chordwise oncoming flow [m/s].
    phi : array_like
        Included angle [rad].

    Returns
    -------
    numpy.ndarray
        dzeta/dphi [-].

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
    """
    V2 = v * v + u * u - 2.0 * v * u * np.cos(phi)
    num = v * u * np.cos(phi) - u * u
    return np.divide(num, V2, out=np.zeros(np.broadcast(num, V2).shape), where=V2 > 0)


def element_force(rho, v, u, phi, a, alpha_w, c, dr):
    """Element force F = Q a alpha_w c dr with Q = rho V^2 / 2 (seed 003 eq. 7).

    Parameters
    ----------
    rho : float
        Air density [kg/m^3].
    v, u : array_like
        Flapping speed and chordwise oncoming flow [m/s].
    phi : array_like
        Included angle [rad].
    a : float
        Lift slope [1/rad].
    alpha_w : array_like
        Angle of attack [rad].
    c : array_like
        Chord [m].
    dr : array_like
        Element width [m].

    Returns
    -------
    numpy.ndarray
        F [N].

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
    """
    return 0.5 * rho * relative_speed(v, u, phi) ** 2 * a * alpha_w * c * dr


def element_force_derivative(rho, v, u, phi, a, alpha_w, c, dr, *, lift_side=1.0, dphi_dalpha=1.0):
    """dF/dalpha_b of an element (seed 003 eq. 16).

    dF/dalpha_b = (rho/2) a c dr [e (u^2 - v u cos phi) + 2 p alpha_w v u sin phi]; with e = p = 1
    this is (rho/2) u^2 a c dr [(r_hat/J)(2 alpha_w sin phi - cos phi) + 1].

    Parameters
    ----------
    rho : float
        Air density [kg/m^3].
    v, u : array_like
        Flapping speed and chordwise oncoming flow [m/s].
    phi : array_like
        Included angle [rad].
    a : float
        Lift slope [1/rad].
    alpha_w : array_like
        Angle of attack [rad].
    c : array_like
        Chord [m].
    dr : array_like
        Element width [m].
    lift_side : float or array_like
        e (+-1; +1 in the paper).
    dphi_dalpha : float or array_like
        p (+-1; +1 in the paper).

    Returns
    -------
    numpy.ndarray
        dF/dalpha_b [N/rad].

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
    """
    return 0.5 * rho * a * c * dr * (lift_side * (u * u - v * u * np.cos(phi))
                                     + 2.0 * dphi_dalpha * alpha_w * v * u * np.sin(phi))


def element_moment(rho, v, u, phi, a, alpha_w, c, dr, gamma, x_w, z_w, *, sigma=0.0, cm_ac=0.0, lift_side=1.0):
    """Element pitching moment M_w = cos(sigma) [F (x_w cos gamma + z_w sin gamma) + M_ac] (seed 003 eq. 5).

    M_ac = e Q C_Mac c^2 dr.

    Parameters
    ----------
    rho : float
        Air density [kg/m^3].
    v, u : array_like
        Flapping speed and chordwise oncoming flow [m/s].
    phi : array_like
        Included angle [rad].
    a : float
        Lift slope [1/rad].
    alpha_w : array_like
        Angle of attack [rad].
    c : array_like
        Chord [m].
    dr : array_like
        Element width [m].
    gamma : array_like
        Forward inclination of F from the body's up axis [rad].
    x_w, z_w : array_like
        Aerodynamic centre from the CG, body axes (x forward, z down) [m].
    sigma : float or array_like
        Sweep angle [rad].
    cm_ac : float
        Section moment coefficient C_Mac [-].
    lift_side : float or array_like
        e (+-1).

    Returns
    -------
    numpy.ndarray
        M_w [N m].

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
    """
    V2 = relative_speed(v, u, phi) ** 2
    F = 0.5 * rho * V2 * a * alpha_w * c * dr
    M_ac = lift_side * 0.5 * rho * V2 * cm_ac * c * c * dr
    return np.cos(sigma) * (F * (x_w * np.cos(gamma) + z_w * np.sin(gamma)) + M_ac)


def pitch_moment_derivative(rho, v, u, phi, a, alpha_w, c, dr, gamma, x_w, z_w, *, sigma=0.0, cm_ac=0.0,
                            lift_side=1.0, dphi_dalpha=1.0):
    """The element's dM_w/dalpha_b (seed 003 eqs 20-23; module docstring), finite at u = 0.

    All arguments broadcast.

    Parameters
    ----------
    rho : float
        Air density [kg/m^3].
    v : array_like
        Flapping speed v = r R Omega [m/s].
    u : array_like
        Chordwise oncoming flow [m/s].
    phi : array_like
        Included angle [rad].
    a : float
        Lift slope [1/rad].
    alpha_w : array_like
        Angle of attack [rad].
    c : array_like
        Chord [m].
    dr : array_like
        Element width [m].
    gamma : array_like
        Force inclination [rad].
    x_w, z_w : array_like
        Aerodynamic centre from the CG [m].
    sigma : float or array_like
        Sweep [rad].
    cm_ac : float
        C_Mac [-].
    lift_side : float or array_like
        e (+-1; the paper: +1).
    dphi_dalpha : float or array_like
        p (+-1; the paper: +1).

    Returns
    -------
    numpy.ndarray
        dM_w/dalpha_b [N m/rad].

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
    """
    cg, sg = np.cos(gamma), np.sin(gamma)
    arm_force = x_w * cg + z_w * sg            # moment arm of F
    arm_turn = z_w * cg - x_w * sg             # moment arm of F's rotation
    cp, sp = np.cos(phi), np.sin(phi)
    force_term = lift_side * (u * u - v * u * cp) + 2.0 * dphi_dalpha * alpha_w * v * u * sp
    turn_term = alpha_w * (u * u - v * u * cp)
    camber_term = lift_side * dphi_dalpha * cm_ac * (2.0 * c / a) * v * u * sp
    return np.cos(sigma) * 0.5 * rho * a * c * dr * (arm_force * force_term + arm_turn * turn_term + camber_term)


def pitch_moment_coefficient_derivative(r_hat, J, phi, a, alpha_w, c, gamma, x_w, z_w, *, sigma=0.0, cm_ac=0.0,
                                        lift_side=1.0, dphi_dalpha=1.0):
    """dC_Mw/dalpha_b = dM_w/dalpha_b / ((rho/2) u^2 c^2 dr) (seed 003 eq. 24).

    Parameters
    ----------
    r_hat : array_like
        r / R [-].
    J : array_like
        Advance ratio u / (R Omega) [-] (inf: gliding).
    phi : array_like
        Included angle [rad].
    a : float
        Lift slope [1/rad].
    alpha_w : array_like
        Angle of attack [rad].
    c : array_like
        Chord [m].
    gamma : array_like
        Force inclination [rad].
    x_w, z_w : array_like
        Aerodynamic centre from the CG [m].
    sigma : float or array_like
        Sweep [rad].
    cm_ac : float
        C_Mac [-].
    lift_side, dphi_dalpha : float or array_like
        e and p (+-1).

    Returns
    -------
    numpy.ndarray
        dC_Mw/dalpha_b [1/rad].

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
    """
    J = np.asarray(J, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(np.isinf(J), 0.0, np.asarray(r_hat, dtype=float) / J)
    cg, sg = np.cos(gamma), np.sin(gamma)
    cp, sp = np.cos(phi), np.sin(phi)
    return np.cos(sigma) * a * (
        (x_w * cg + z_w * sg) / c * (lift_side * (1.0 - k * cp) + 2.0 * dphi_dalpha * alpha_w * k * sp)
        + (z_w * cg - x_w * sg) / c * alpha_w * (1.0 - k * cp)
        + lift_side * dphi_dalpha * cm_ac * 2.0 * k * sp / a)


# --------------------------------------------------------------------------------------------
# the elements of a flyer


@dataclass(frozen=True)
class ElementArrays:
    """The seed-003 variables of every element of one wing (module docstring).

    Arrays are (nt, nr) (time, span) unless noted; SI units, angles in radians.

    Attributes
    ----------
    t : numpy.ndarray
        (nt,) times [s].
    time_weights : numpy.ndarray
        (nt,) cycle-mean weights (sum 1) [-].
    r : numpy.ndarray
        (nr,) radius [m].
    R : float
        Wing length [m].
    c : numpy.ndarray
        (nr,) chord [m].
    dr : numpy.ndarray
        (nr,) span quadrature weights [m].
    rho : float
        Air density [kg/m^3].
    lift_slope : float
        a [1/rad].
    v : numpy.ndarray
        Flapping speed r |phi_s'| [m/s].
    u : numpy.ndarray
        Chordwise oncoming flow [m/s].
    phi : numpy.ndarray
        Included angle [rad].
    alpha_w : numpy.ndarray
        Angle of attack [rad].
    gamma : numpy.ndarray
        Force inclination from the body's up axis [rad].
    sigma : numpy.ndarray
        Sweep [rad].
    x_w, z_w : numpy.ndarray
        Aerodynamic centre from the CG, body axes [m].
    lift_side : numpy.ndarray
        e (+-1).
    dphi_dalpha : numpy.ndarray
        p (+-1).
    downstroke : numpy.ndarray
        (nt,) True where phi_s' > 0.
    cm_ac : float
        C_Mac [-].
    omega : numpy.ndarray
        (nt,) |phi_s'| [rad/s].
    speed : float
        Flight speed U [m/s].
    """

    t: np.ndarray              # (nt,) times [s]
    time_weights: np.ndarray   # (nt,) cycle-mean weights (sum 1)
    r: np.ndarray              # (nr,) radius [m]
    R: float                   # wing length [m]
    c: np.ndarray              # (nr,) chord [m]
    dr: np.ndarray             # (nr,) span quadrature weights [m]
    rho: float
    lift_slope: float          # a [1/rad]
    v: np.ndarray              # flapping speed r |phi_s'| [m/s]
    u: np.ndarray              # chordwise oncoming flow [m/s]
    phi: np.ndarray            # included angle [rad]
    alpha_w: np.ndarray
    gamma: np.ndarray
    sigma: np.ndarray
    x_w: np.ndarray
    z_w: np.ndarray
    lift_side: np.ndarray      # e (+-1)
    dphi_dalpha: np.ndarray    # p (+-1)
    downstroke: np.ndarray     # (nt,) phi_s' > 0
    cm_ac: float = 0.0
    omega: np.ndarray = None   # (nt,) |phi_s'| [rad/s]
    speed: float = 0.0         # U [m/s]

    @property
    def advance_ratio(self) -> np.ndarray:
        """J = u / (R Omega) per element (inf where the wing stands still)."""
        tip = self.R * np.broadcast_to(self.omega[:, None], self.u.shape)
        return np.divide(self.u, tip, out=np.full(self.u.shape, np.inf), where=tip > 0)

    def derivative(self, *, x_shift: float = 0.0, z_shift: float = 0.0) -> np.ndarray:
        """dM_w/dalpha_b of every element of BOTH wings [N m/rad], shape (nt, nr), with every
        aerodynamic centre moved by (x_shift forward, z_shift down) [m]."""
        return 2.0 * pitch_moment_derivative(self.rho, self.v, self.u, self.phi, self.lift_slope, self.alpha_w,
                                             self.c, self.dr, self.gamma, self.x_w + x_shift, self.z_w + z_shift,
                                             sigma=self.sigma, cm_ac=self.cm_ac, lift_side=self.lift_side,
                                             dphi_dalpha=self.dphi_dalpha)

    def arm_gradients(self) -> tuple[float, float]:
        """d(total)/d(x_shift), d(total)/d(z_shift) [N m/rad per m]: the stroke-averaged total is
        linear in a common shift of all aerodynamic centres."""
        base = self.derivative()
        gx = (self.derivative(x_shift=1.0) - base).sum(axis=1) @ self.time_weights
        gz = (self.derivative(z_shift=1.0) - base).sum(axis=1) @ self.time_weights
        return float(gx), float(gz)

    def coefficient(self) -> np.ndarray:
        """Eq. 24 per element [1/rad] (NaN where u = 0)."""
        J = self.advance_ratio
        r_hat = np.broadcast_to(self.r / self.R, self.u.shape)
        out = pitch_moment_coefficient_derivative(r_hat, J, self.phi, self.lift_slope, self.alpha_w, self.c,
                                                  self.gamma, self.x_w, self.z_w, sigma=self.sigma,
                                                  cm_ac=self.cm_ac, lift_side=self.lift_side,
                                                  dphi_dalpha=self.dphi_dalpha)
        return np.where(self.u > 0, out, np.nan)

    def forces(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Element force F [N] (one wing) and its body-axis components F_x, F_z of the section
        drawn in the x-z plane (both wings) [N], shape (nt, nr)."""
        F = element_force(self.rho, self.v, self.u, self.phi, self.lift_slope, self.alpha_w, self.c, self.dr)
        return F, 2.0 * F * np.sin(self.gamma), -2.0 * F * np.cos(self.gamma)


def _plate_angle(a):
    """The angle of attack of a flat plate, [-pi/2, pi/2) [rad]: its lift depends on the flow's
    angle to the chord line, so reversed flow (the trailing edge first, near the root on the
    upstroke in forward flight) counts as the supplementary angle of the other sign, as
    C_L = A sin(2 alpha) of flapdyn's hover model has it."""
    return (a + 0.5 * np.pi) % np.pi - 0.5 * np.pi


def _section_geometry(phi_s, dphi_s, eta, r, c, *, speed, alpha_b, delta, x_h, dx):
    """The seed-003 angles and arms of elements at stroke angle phi_s, rate dphi_s, pitch eta
    (time arrays (nt, 1)) and radius r, chord c (span arrays (nr,)) (module docstring)."""
    cd, sd = math.cos(delta), math.sin(delta)
    cph, sph = np.cos(phi_s), np.sin(phi_s)
    ua = -speed * cph * math.cos(delta - alpha_b) * np.ones_like(r)
    ub = -speed * math.sin(delta - alpha_b) * np.ones_like(ua)
    vf = r * dphi_s                                       # along e_t
    da, db = vf - ua, -ub                                 # incoming flow d * V
    V = np.hypot(da, db)
    e = np.where(da >= 0.0, 1.0, -1.0)
    Vs = np.where(V > 0, V, 1.0)
    dna, dnb = np.where(V > 0, da / Vs, 1.0), np.where(V > 0, db / Vs, 0.0)     # unit incoming flow
    La, Lb = -e * dnb, e * dna
    ce, se = np.cos(eta), np.sin(eta)
    alpha_w = _plate_angle(e * np.arctan2(dna * se - dnb * ce, dna * ce + dnb * se))
    sgn_f = np.where(dphi_s >= 0.0, 1.0, -1.0)            # flapping direction along e_t
    phi = np.arctan2(np.abs(ub), sgn_f * ua)              # included angle between u_vec and v_f
    kappa = np.sign(sgn_f * ub)
    p = np.where(kappa == 0.0, 1.0, -kappa)
    Lx, Lz = La * cd + Lb * sd, La * sd - Lb * cd
    gamma = np.arctan2(Lx, -Lz)
    along = r * sph + dx * c * ce * cph
    x_w = x_h + along * cd + dx * c * se * sd
    z_w = along * sd - dx * c * se * cd
    u = np.hypot(ua, ub)
    sigma = np.broadcast_to(phi_s, u.shape)
    v = np.abs(vf)
    return dict(v=v, u=u, phi=phi, alpha_w=alpha_w, gamma=gamma, sigma=sigma, x_w=x_w, z_w=z_w,
                lift_side=e, dphi_dalpha=p)


def _flight_of(flyer, flight):
    if flight is None:
        flight = getattr(flyer, "flight", None) or FlightCondition()
    if not isinstance(flight, FlightCondition):
        raise InputError("flight", flight, "must be a flapdyn.models.flight.FlightCondition")
    return flight


def element_arrays(flyer, flight: FlightCondition | None = None, *, nodes_per_segment: int = 24,
                   span_nodes: int = SPAN_NODES, cm_ac: float = 0.0, lift_slope: float | None = None,
                   signs: str = "geometry") -> ElementArrays:
    """The seed-003 element variables of a flyer over one wingbeat at a flight condition.

    On the cycle's Gauss nodes (split at the stroke reversals and rotation edges) and the wing's
    span nodes.

    Parameters
    ----------
    flyer : Flyer
        The flyer (no elevation).
    flight : FlightCondition, optional
        Default ``flyer.flight``.
    nodes_per_segment : int
        Gauss nodes per smooth segment of the cycle.
    span_nodes : int
        Nodes along the span.
    cm_ac : float
        Section C_Mac [-] in [-2, 2] (0 for flapdyn's flat plates; cambered sections: negative).
    lift_slope : float, optional
        a [1/rad] in (0, 20); default ``flyer.wing.lift_slope`` (the 3-D corrected slope).
    signs : {"geometry", "paper"}
        p and e from the geometry, or p = e = 1 (eq. 23 as printed).

    Returns
    -------
    ElementArrays
        The element variables.

    Raises
    ------
    InputError
        For a ``flight`` that is not a FlightCondition, unknown ``signs``, ``cm_ac`` or
        ``lift_slope`` out of range, or kinematics with an elevation.

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Secs 4.2-4.5.
    """
    flight = _flight_of(flyer, flight)
    if signs not in SIGNS:
        raise InputError("signs", signs, "allowed: " + ", ".join(SIGNS))
    cm_ac = require_number("cm_ac", cm_ac, low=-2.0, high=2.0)
    a = float(flyer.wing.lift_slope if lift_slope is None
              else require_number("lift_slope", lift_slope, low=0.0, high=20.0, unit="1/rad"))
    kin = flyer.kinematics
    require_no_elevation(kin, "the seed-003 quasi-static pitch stability")
    t, wt = kin.cycle_quadrature(nodes_per_segment)
    ks = kin.evaluate(t)
    r, c, dr = flyer.wing.span_nodes(span_nodes)
    g = _section_geometry(ks.phi[:, None], ks.dphi[:, None], ks.eta[:, None], r, c, speed=flight.speed,
                          alpha_b=flight.body_angle_of_attack, delta=flight.stroke_plane_tilt,
                          x_h=flyer.body.hinge_offset, dx=flyer.body.cp_offset)
    if signs == "paper":
        g["lift_side"] = np.ones_like(g["u"])
        g["dphi_dalpha"] = np.ones_like(g["u"])
    return ElementArrays(t=t, time_weights=wt, r=np.asarray(r), R=flyer.wing.length, c=np.asarray(c),
                         dr=np.asarray(dr), rho=flyer.environment.air_density, lift_slope=a,
                         downstroke=ks.dphi > 0.0, cm_ac=cm_ac, omega=np.abs(ks.dphi), speed=flight.speed, **g)


def glide_arrays(elements: ElementArrays, flyer, flight: FlightCondition | None = None) -> ElementArrays:
    """The gliding comparison at the same speed (1/J = 0).

    The wings are held at their mean stroke angle, every span station at the mean angle of attack
    it has over the flapping downstroke (seed 003 Sec. 4.6: 'a blade element with the same position
    and angle of attack').

    Parameters
    ----------
    elements : ElementArrays
        The flapping elements (:func:`element_arrays`).
    flyer : Flyer
        The flyer.
    flight : FlightCondition, optional
        Default ``flyer.flight``.

    Returns
    -------
    ElementArrays
        The gliding elements.

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Sec. 4.6.
    """
    flight = _flight_of(flyer, flight)
    kin = flyer.kinematics
    require_no_elevation(kin, "the seed-003 quasi-static pitch stability")
    phi_mean = float(kin.evaluate(elements.t).phi @ elements.time_weights)
    w = elements.time_weights * elements.downstroke
    target = (w @ elements.alpha_w) / w.sum() if w.sum() > 0 else elements.alpha_w.mean(axis=0)
    delta, alpha_b, U = flight.stroke_plane_tilt, flight.body_angle_of_attack, flight.speed
    # incoming flow of a wing at rest: d = -u_vec / u; chord turned from it by e * alpha_w
    ua = -U * math.cos(phi_mean) * math.cos(delta - alpha_b)
    ub = -U * math.sin(delta - alpha_b)
    theta_d = math.atan2(-ub, -ua) if U > 0 else 0.0
    e = 1.0 if -ua >= 0 else -1.0
    eta = (theta_d + e * target)[None, :]
    phi_s = np.full((1, 1), phi_mean)
    g = _section_geometry(phi_s, np.zeros((1, 1)), eta, elements.r, elements.c, speed=U, alpha_b=alpha_b,
                          delta=delta, x_h=flyer.body.hinge_offset, dx=flyer.body.cp_offset)
    return ElementArrays(t=np.zeros(1), time_weights=np.ones(1), r=elements.r, R=elements.R, c=elements.c,
                         dr=elements.dr, rho=elements.rho, lift_slope=elements.lift_slope,
                         downstroke=np.ones(1, dtype=bool), cm_ac=elements.cm_ac, omega=np.zeros(1), speed=U, **g)


def direct_pitch_derivative(flyer, flight: FlightCondition | None = None, *, nodes_per_segment: int = 24,
                            span_nodes: int = SPAN_NODES, cm_ac: float = 0.0, lift_slope: float | None = None,
                            step: float = DIRECT_STEP, t=None, ac_shift: tuple[float, float] = (0.0, 0.0)):
    """Check of the paper's reduction: the direct dM/dalpha_b of the same elements.

    The pitching moment about y of the same elements (linear lift normal to the chordwise relative
    flow, C_Mac about the long axis), in 3-D vectors with the chordwise oncoming flow recomputed,
    differentiated in alpha_b by central differences.

    Parameters
    ----------
    flyer : Flyer
        The flyer.
    flight : FlightCondition, optional
        Default ``flyer.flight``.
    nodes_per_segment : int
        Gauss nodes per smooth segment of the cycle.
    span_nodes : int
        Nodes along the span.
    cm_ac : float
        Section C_Mac [-].
    lift_slope : float, optional
        a [1/rad]; default the wing's.
    step : float
        Central-difference step in alpha_b [rad].
    t : array_like, optional
        Times [s] to evaluate at (default the cycle's Gauss nodes).
    ac_shift : tuple of float
        (dx forward, dz down) [m] added to every aerodynamic centre.

    Returns
    -------
    t : numpy.ndarray
        Times (nt,) [s].
    time_weights : numpy.ndarray
        Cycle-mean weights (nt,) [-].
    derivative : numpy.ndarray
        dM/dalpha_b of both wings per element, (nt, nr) [N m/rad].
    """
    flight = _flight_of(flyer, flight)
    a = float(flyer.wing.lift_slope if lift_slope is None else lift_slope)
    kin = flyer.kinematics
    require_no_elevation(kin, "the seed-003 quasi-static pitch stability")
    if t is None:
        t, wt = kin.cycle_quadrature(nodes_per_segment)
    else:
        t = np.asarray(t, dtype=float)
        wt = np.full(t.shape, 1.0 / t.size)
    ks = kin.evaluate(t)
    r, c, dr = flyer.wing.span_nodes(span_nodes)
    args = dict(phi_s=ks.phi[:, None], dphi_s=ks.dphi[:, None], eta=ks.eta[:, None], r=np.asarray(r),
                c=np.asarray(c), dr=np.asarray(dr), speed=flight.speed, delta=flight.stroke_plane_tilt,
                x_h=flyer.body.hinge_offset, dx=flyer.body.cp_offset, rho=flyer.environment.air_density,
                a=a, cm_ac=cm_ac, shift=(float(ac_shift[0]), float(ac_shift[1])))
    ab = flight.body_angle_of_attack
    d = (_moment_3d(alpha_b=ab + step, **args) - _moment_3d(alpha_b=ab - step, **args)) / (2.0 * step)
    return t, wt, 2.0 * d


@dataclass(frozen=True)
class PitchEquilibrium:
    """Seed 003 eq. 25, F_w (x_w cos gamma + z_w sin gamma) + M_ac = 0, from cycle-mean element forces.

    The forces are those of both wings in body axes (the 3-D vectors of
    :func:`direct_pitch_derivative`). The flyer is in pitch equilibrium (for this element model)
    when ``residual`` vanishes.

    Attributes
    ----------
    force : float
        F_w = |mean force| [N].
    gamma : float
        Its forward inclination from the body's up axis (-z), tan gamma = F_x / (-F_z) [rad].
    x_w, z_w : float
        Point of action [m]: the aerodynamic centres weighted by the force component normal to each
        axis, x_w = sum x_i F_z,i / sum F_z,i, z_w = sum z_i F_x,i / sum F_x,i (cycle means).
    M_ac : float
        Mean pitching moment about (x_w, z_w) [N m] (the sum of the elements' moments about their own
        aerodynamic centres).
    residual : float
        The left side of eq. 25 [N m], equal to the cycle-mean pitching moment about the CG.
    mean_force_x, mean_force_z : float
        Cycle-mean force components in body axes [N].
    moment_scale : float
        F_w c_bar [N m]: what "vanishes" is measured against.

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Eq. 25.
    """

    force: float
    gamma: float
    x_w: float
    z_w: float
    M_ac: float
    residual: float
    mean_force_x: float
    mean_force_z: float
    moment_scale: float

    @property
    def arm(self) -> float:
        """x_w cos gamma + z_w sin gamma [m]: the moment arm of F_w about the CG."""
        return self.x_w * math.cos(self.gamma) + self.z_w * math.sin(self.gamma)

    @property
    def balanced(self) -> bool:
        """|residual| below 1e-3 F_w c_bar."""
        return abs(self.residual) <= 1e-3 * self.moment_scale

    def lines(self) -> list[str]:
        where = (("behind" if self.x_w < 0 else "ahead of") + " and " + ("above" if self.z_w < 0 else "below"))
        out = [f"F_w = {self.force:.4g} N inclined {math.degrees(self.gamma):+.4g} deg forward of the body's up axis, "
               f"acting at x_w = {1e3 * self.x_w:+.4g} mm, z_w = {1e3 * self.z_w:+.4g} mm ({where} the CG); "
               f"M_ac = {self.M_ac:+.4g} N m",
               f"F_w (x_w cos gamma + z_w sin gamma) + M_ac = {self.force:.4g} x {1e3 * self.arm:+.4g} mm "
               f"{self.M_ac:+.4g} = {self.residual:+.4g} N m ({self.residual / self.moment_scale:+.3g} F_w c_bar): "
               + ("in pitch equilibrium" if self.balanced else
                  "not in pitch equilibrium for this element model (" + ("nose-up" if self.residual > 0 else
                                                                        "nose-down") + " mean moment)")]
        if self.x_w < 0 and self.z_w < 0 and self.M_ac <= 0:
            out.append("with the force behind and above the CG (stabilizing), balance needs M_ac > 0 "
                       "(seed 003 Sec. 4.7); this M_ac is not positive")
        return out

    def as_dict(self) -> dict:
        return {"equation": "seed 003 eq. 25: F_w (x_w cos gamma + z_w sin gamma) + M_ac = 0",
                "F_w_N": self.force, "gamma_deg": math.degrees(self.gamma), "x_w_m": self.x_w, "z_w_m": self.z_w,
                "M_ac_N_m": self.M_ac, "arm_m": self.arm, "residual_N_m": self.residual,
                "residual_over_F_w_c_bar": self.residual / self.moment_scale if self.moment_scale else None,
                "balanced": self.balanced, "mean_force_x_N": self.mean_force_x, "mean_force_z_N": self.mean_force_z,
                "weights": "x_w weighted by the force component normal to x (F_z), z_w by that normal to z (F_x); "
                           "3-D element forces of both wings, cycle means"}


def pitch_equilibrium(flyer, flight: FlightCondition | None = None, *, nodes_per_segment: int = 24,
                      span_nodes: int = SPAN_NODES, cm_ac: float = 0.0, lift_slope: float | None = None,
                      ac_shift: tuple[float, float] = (0.0, 0.0)) -> PitchEquilibrium:
    """Seed 003 eq. 25 for a flyer at a flight condition.

    The mean force, its inclination, its point of action and the moment about it, of the same
    elements as :func:`direct_pitch_derivative` (linear lift a alpha_w normal to the chordwise
    relative flow).

    Parameters
    ----------
    flyer : Flyer
        The flyer.
    flight : FlightCondition, optional
        Default ``flyer.flight``.
    nodes_per_segment : int
        Gauss nodes per smooth segment of the cycle.
    span_nodes : int
        Nodes along the span.
    cm_ac : float
        Section C_Mac [-].
    lift_slope : float, optional
        a [1/rad]; default the wing's.
    ac_shift : tuple of float
        (dx forward, dz down) [m] added to every aerodynamic centre.

    Returns
    -------
    PitchEquilibrium
        Eq. 25's terms.

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Eq. 25.
    """
    flight = _flight_of(flyer, flight)
    a = float(flyer.wing.lift_slope if lift_slope is None else lift_slope)
    kin = flyer.kinematics
    require_no_elevation(kin, "the seed-003 quasi-static pitch stability")
    t, wt = kin.cycle_quadrature(nodes_per_segment)
    ks = kin.evaluate(t)
    r, c, dr = flyer.wing.span_nodes(span_nodes)
    F, pos, M_ac = _moment_3d(phi_s=ks.phi[:, None], dphi_s=ks.dphi[:, None], eta=ks.eta[:, None], r=np.asarray(r),
                              c=np.asarray(c), dr=np.asarray(dr), speed=flight.speed,
                              alpha_b=flight.body_angle_of_attack,
                              delta=flight.stroke_plane_tilt, x_h=flyer.body.hinge_offset, dx=flyer.body.cp_offset,
                              rho=flyer.environment.air_density, a=a, cm_ac=cm_ac,
                              shift=(float(ac_shift[0]), float(ac_shift[1])), parts=True)
    # both wings: the left wing mirrors the right (same x, z forces and positions, same M_y)
    return equilibrium_of_elements(F, pos, M_ac, wt, flyer.wing.mean_chord, wings=2.0)


def equilibrium_of_elements(forces, positions, moments_ac, weights, mean_chord: float, *,
                            wings: float = 1.0) -> PitchEquilibrium:
    """Seed 003 eq. 25 of element forces and positions.

    Parameters
    ----------
    forces : numpy.ndarray
        Element forces (nt, nr, 3) [N] in body axes (x forward, z down).
    positions : numpy.ndarray
        Their points of action from the CG (nt, nr, 3) [m].
    moments_ac : numpy.ndarray
        Moments about their aerodynamic centres (nt, nr) [N m] (y part, nose up).
    weights : numpy.ndarray
        Cycle-mean weights (nt,) [-].
    mean_chord : float
        c_bar [m] (for ``moment_scale``).
    wings : float
        Copies of the elements (2: a mirrored pair).

    Returns
    -------
    PitchEquilibrium
        Eq. 25's terms.
    """
    F, pos, wt = np.asarray(forces), np.asarray(positions), np.asarray(weights)
    mean = lambda v: wings * float(np.asarray(v).sum(axis=1) @ wt)            # noqa: E731
    Fx, Fz = mean(F[..., 0]), mean(F[..., 2])
    xFz, zFx = mean(pos[..., 0] * F[..., 2]), mean(pos[..., 2] * F[..., 0])
    Mac = mean(moments_ac)
    x_w = xFz / Fz if Fz else math.nan
    z_w = zFx / Fx if Fx else math.nan
    Fw = math.hypot(Fx, Fz)
    gamma = math.atan2(Fx, -Fz)
    residual = zFx - xFz + Mac          # = Fw (x_w cos g + z_w sin g) + M_ac, the mean moment about the CG
    return PitchEquilibrium(force=Fw, gamma=gamma, x_w=x_w, z_w=z_w, M_ac=Mac, residual=residual,
                            mean_force_x=Fx, mean_force_z=Fz, moment_scale=Fw * mean_chord)


def load_model_pitch_derivative(model, flight: FlightCondition | None = None, *, step: float = 1e-3,
                                nodes_per_segment: int = 24) -> float:
    """dM/dalpha_b of a flapdyn load model by central differences.

    The cycle-mean pitching moment at the body state (U cos alpha_b, U sin alpha_b, 0, theta0), the
    kinematics fixed to the body: the Taylor & Thomas question asked of the flyer's own
    aerodynamics; equal to I_y U (M_w cos alpha_b - M_u sin alpha_b) of its stability derivatives.

    Parameters
    ----------
    model : LoadModel
        A load model of the flyer (e.g. the quasi-steady model it is trimmed with).
    flight : FlightCondition, optional
        Default the model's flyer's.
    step : float
        Central-difference step in alpha_b [rad].
    nodes_per_segment : int
        Gauss nodes per smooth segment of the cycle.

    Returns
    -------
    float
        dM/dalpha_b [N m/rad].
    """
    flyer = model.flyer
    flight = _flight_of(flyer, flight)
    t, wt = flyer.kinematics.cycle_quadrature(nodes_per_segment)
    U, ab, th = flight.speed, flight.body_angle_of_attack, flight.body_angle
    chi = np.array([[U * math.cos(ab + s), U * math.sin(ab + s), 0.0, th] for s in (step, -step)])
    M = model.loads(chi, t).M @ wt
    return float((M[0] - M[1]) / (2.0 * step))


def _moment_3d(*, phi_s, dphi_s, eta, r, c, dr, speed, alpha_b, delta, x_h, dx, rho, a, cm_ac, shift=(0.0, 0.0),
               parts=False):
    """Pitching moment about y of each element of the right wing [N m], in body-axis vectors
    (parts=True: the element forces (nt, nr, 3) [N], aerodynamic centres (nt, nr, 3) [m] and
    moments about the aerodynamic centres, y part (nt, nr) [N m], instead)."""
    cd, sd = math.cos(delta), math.sin(delta)
    cph, sph = np.cos(phi_s), np.sin(phi_s)
    e_s = np.array([cd, 0.0, sd])
    n_up = np.array([sd, 0.0, -cd])
    e_y = np.array([0.0, 1.0, 0.0])
    e_r = cph[..., None] * e_y + sph[..., None] * e_s                  # (nt, 1, 3)
    e_t = cph[..., None] * e_s - sph[..., None] * e_y
    W = -speed * np.array([math.cos(alpha_b), 0.0, math.sin(alpha_b)])
    W_chord = W - np.sum(W * e_r, axis=-1, keepdims=True) * e_r          # chordwise oncoming flow
    v_f = (r * dphi_s)[..., None] * e_t                                 # (nt, nr, 3)
    rel = W_chord - v_f                                                 # air relative to the element
    V = np.linalg.norm(rel, axis=-1)
    d = -rel / np.where(V > 0, V, 1.0)[..., None]
    L = np.cross(e_r, d)
    L = L * np.where(np.sum(L * n_up, axis=-1) >= 0, 1.0, -1.0)[..., None]
    le = np.cos(eta)[..., None] * e_t + np.sin(eta)[..., None] * n_up
    alpha_w = _plate_angle(np.arctan2(np.sum(le * L, axis=-1), np.sum(le * d, axis=-1)))
    Q = 0.5 * rho * V * V
    F = (Q * a * alpha_w * c * dr)[..., None] * L
    pos = np.array([x_h + shift[0], 0.0, shift[1]]) + r[:, None] * e_r + (dx * c)[:, None] * le
    M = np.cross(pos, F)[..., 1]
    sense = np.cross(d, L)[..., 1]                                      # section nose-up axis, y part
    M_ac = Q * cm_ac * c * c * dr * sense
    if parts:
        return F, pos, M_ac
    return M + M_ac


# --------------------------------------------------------------------------------------------
# result


@dataclass
class StaticStability:
    """Quasi-static pitch stability of a flyer at one flight condition (seed 003 Sec. 4).

    Totals are stroke averages of both wings' dM/dalpha_b [N m/rad]; negative = statically stable;
    ``downstroke + upstroke == total``. The verdict (:meth:`verdict`, :attr:`stable`) follows the
    direct 3-D derivative where it was computed, else eq. 23.

    Attributes
    ----------
    flyer : str
        Flyer name.
    speed : float
        Flight speed U [m/s].
    body_angle_of_attack : float
        alpha_b [rad].
    stroke_plane_tilt : float
        delta, stroke plane turned nose-down from the body x axis [rad].
    frequency : float
        Flapping frequency [Hz].
    pitch_inertia : float
        I_y [kg m^2].
    mean_chord : float
        c_bar [m].
    wing_area : float
        S of one wing [m^2].
    signs : str
        "geometry" or "paper" (how p and e were set).
    t : numpy.ndarray
        (nt,) times [s].
    r : numpy.ndarray
        (nr,) radii [m].
    downstroke_mask : numpy.ndarray
        (nt,) True on the downstroke.
    element_derivative : numpy.ndarray
        (nt, nr) both wings, per element [N m/rad] (eq. 23).
    span_density : numpy.ndarray
        (nt, nr) per metre of span [N m/(rad m)].
    instantaneous : numpy.ndarray
        (nt,) span-integrated [N m/rad].
    total : float
        Stroke-averaged dM/dalpha_b by eq. 23 [N m/rad].
    downstroke, upstroke : float
        The half-strokes' shares of ``total`` [N m/rad].
    nondimensional : float
        total / (rho/2 U^2 (2 S) c_bar) [1/rad] (NaN at hover).
    glide_total : float
        dM/dalpha_b of the gliding comparison (:func:`glide_arrays`) [N m/rad].
    glide_nondimensional : float
        The same, nondimensional [1/rad].
    arm_gradient_x, arm_gradient_z : float
        d(total)/d(common shift of the aerodynamic centres) forward and down [N m/rad per m].
    neutral_point_x, neutral_point_z : float
        CG shift (forward, down) at which ``total`` would vanish [m].
    static_margin : float
        -neutral_point_x / c_bar [-] (positive: CG ahead of the neutral point).
    advance_ratio_min, advance_ratio_max : float
        Smallest and largest tip advance ratio J = u / (R Omega) over the cycle [-] (inf where none
        is finite).
    advance_ratio_mean : float
        U / (R mean Omega) [-].
    alpha_w_range : tuple of float
        Smallest and largest element angle of attack [rad].
    mean_force_x, mean_force_z : float
        Cycle-mean linear-lift element forces in body axes [N].
    direct_total : float or None
        Stroke-averaged direct 3-D derivative [N m/rad] (None: not computed).
    ac_shift : tuple of float
        (dx forward, dz down) added to every aerodynamic centre [m].
    notes : list of str
        Caveats in plain words.
    direct_downstroke, direct_upstroke : float or None
        Half-stroke shares of ``direct_total`` [N m/rad].
    direct_arm_gradient_x, direct_arm_gradient_z : float or None
        Arm gradients of ``direct_total`` [N m/rad per m].
    max_stroke_angle : float
        Largest |phi_s| over the stroke [rad] (the sweep of the reduction).
    equilibrium : PitchEquilibrium or None
        Eq. 25 (with the direct check).
    load_model_total : float or None
        The load model's own dM/dalpha_b [N m/rad] (:func:`load_model_pitch_derivative`).
    load_model_name : str
        Its name ("" if none).
    direct_instantaneous : numpy.ndarray or None
        (nt,) span-integrated direct derivative [N m/rad].

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Sec. 4, eqs 5-25.
    """

    flyer: str
    speed: float
    body_angle_of_attack: float
    stroke_plane_tilt: float
    frequency: float
    pitch_inertia: float
    mean_chord: float
    wing_area: float
    signs: str
    t: np.ndarray
    r: np.ndarray
    downstroke_mask: np.ndarray
    element_derivative: np.ndarray       # (nt, nr) both wings, per element [N m/rad]
    span_density: np.ndarray             # (nt, nr) per metre of span [N m/(rad m)]
    instantaneous: np.ndarray            # (nt,) span-integrated [N m/rad]
    total: float
    downstroke: float
    upstroke: float
    nondimensional: float
    glide_total: float
    glide_nondimensional: float
    arm_gradient_x: float
    arm_gradient_z: float
    neutral_point_x: float
    neutral_point_z: float
    static_margin: float
    advance_ratio_min: float
    advance_ratio_max: float
    advance_ratio_mean: float
    alpha_w_range: tuple[float, float]
    mean_force_x: float
    mean_force_z: float
    direct_total: float | None = None
    ac_shift: tuple[float, float] = (0.0, 0.0)
    notes: list[str] = field(default_factory=list)
    direct_downstroke: float | None = None
    direct_upstroke: float | None = None
    direct_arm_gradient_x: float | None = None
    direct_arm_gradient_z: float | None = None
    max_stroke_angle: float = 0.0        # max |phi_s| over the stroke [rad] (the sweep of the reduction)
    equilibrium: PitchEquilibrium | None = None
    load_model_total: float | None = None
    load_model_name: str = ""
    direct_instantaneous: np.ndarray | None = None   # (nt,) span-integrated direct derivative at t [N m/rad]

    @property
    def verdict_total(self) -> float:
        """The dM/dalpha_b [N m/rad] the verdict, M_alpha and the neutral point use: the direct 3-D
        derivative of the element model where it was computed (it keeps every term), else eq. 23."""
        return self.total if self.direct_total is None else self.direct_total

    @property
    def verdict_source(self) -> str:
        """Which derivative the verdict follows: eq. 23 or the direct 3-D derivative."""
        return "eq. 23 (the paper's reduction)" if self.direct_total is None else "the direct 3-D derivative"

    @property
    def reduction_agrees(self) -> bool | None:
        """Whether eq. 23 and the direct 3-D derivative have the same sign (None: no direct check)."""
        if self.direct_total is None:
            return None
        return bool(np.sign(self.total) == np.sign(self.direct_total))

    @property
    def M_alpha(self) -> float:
        """dM/dalpha_b / I_y [1/s^2] (seed 003 eq. 4), of verdict_total."""
        return self.verdict_total / self.pitch_inertia

    @property
    def stable(self) -> bool | None:
        """True when statically stable, False when unstable, None when neutral (hover); by
        verdict_total."""
        scale = float(np.sum(np.abs(self.instantaneous)) / max(self.instantaneous.size, 1))
        d = self.verdict_total
        if d == 0.0 or abs(d) <= 1e-12 * scale:
            return None
        return d < 0.0

    @property
    def verdict_neutral_point_x(self) -> float:
        """neutral_point_x [m] of verdict_total (the direct derivative's own arm gradient)."""
        if self.direct_total is None or self.direct_arm_gradient_x is None:
            return self.neutral_point_x
        return neutral_point(self.direct_total, self.direct_arm_gradient_x)

    @property
    def verdict_static_margin(self) -> float:
        """-verdict_neutral_point_x / c_bar [-] (positive: CG ahead of the neutral point)."""
        return -self.verdict_neutral_point_x / self.mean_chord

    def reduction_note(self) -> str:
        """Plain words on eq. 23 against the direct 3-D derivative ('' where there is no check)."""
        if self.direct_total is None:
            return ""
        amp = math.degrees(self.max_stroke_angle)
        why = ("the reduction holds the magnitude of the chordwise oncoming flow u fixed under the disturbance, "
               "turns the flow in the element's plane at the rate cos(sigma) and draws each swept section in the "
               "x-z plane, all exact only at stroke angle 0")
        if self.reduction_agrees:
            return (f"eq. 23 (the paper's reduction) gives {self.total:+.4g} N m/rad, the same sign as the direct 3-D "
                    f"derivative {self.direct_total:+.4g} ({why}; the stroke reaches {amp:.3g} deg)")
        down = "" if self.direct_downstroke is None else (
            f"between the downstroke ({self.direct_downstroke:+.3g}) and upstroke ({self.direct_upstroke:+.3g}) "
            "shares ")
        return (f"eq. 23 (the paper's reduction) gives {self.total:+.4g} N m/rad, the OPPOSITE sign of the direct 3-D "
                f"derivative {self.direct_total:+.4g} that this verdict follows: {why}; the stroke reaches "
                f"{amp:.3g} deg, and these O(sin^2 phi_s) terms outweigh the small difference {down}"
                "(docs/forward-flight.md)")

    @property
    def flapping_to_glide(self) -> float:
        """total / glide_total (NaN where the glide is neutral)."""
        return self.total / self.glide_total if self.glide_total else math.nan

    def verdict(self) -> str:
        """Plain words."""
        if self.speed == 0.0:
            return ("neutral to first order: at hover a pitch change does not change the flow over the wings "
                    "(seed 003 Sec. 4.6)")
        s = self.stable
        if s is None:
            return "neutral: the stroke-averaged dM/dalpha_b vanishes"
        word = "statically stable in pitch" if s else "statically unstable in pitch"
        glide = ("gliding with the same wing positions and angles of attack would be "
                 + ("stable" if self.glide_total < 0 else "unstable" if self.glide_total > 0 else "neutral"))
        src = "" if self.direct_total is None else ", the direct 3-D derivative of the element model"
        out = f"{word} (dM/dalpha_b = {self.verdict_total:.4g} N m/rad{src}); {glide}"
        if self.reduction_agrees is False:
            out += "; " + self.reduction_note()
        return out

    def with_ac_shift(self, x_shift: float = 0.0, z_shift: float = 0.0) -> float:
        """Stroke-averaged total [N m/rad] with every aerodynamic centre moved (x forward, z down) [m]
        from where this result has it."""
        return self.total + self.arm_gradient_x * x_shift + self.arm_gradient_z * z_shift

    def as_dict(self, arrays: bool = False) -> dict:
        out = {
            "flyer": self.flyer, "speed_m_s": self.speed,
            "body_angle_of_attack_deg": math.degrees(self.body_angle_of_attack),
            "stroke_plane_tilt_deg": math.degrees(self.stroke_plane_tilt), "frequency_hz": self.frequency,
            "signs": self.signs,
            "dM_dalpha_b_N_m_per_rad": self.total, "downstroke_N_m_per_rad": self.downstroke,
            "upstroke_N_m_per_rad": self.upstroke,
            "C_m_alpha_per_rad": self.nondimensional,
            "C_m_alpha_reference": "dM/dalpha_b / (rho/2 U^2 (2 S) c_bar), S one wing, c_bar = S/R",
            "glide_dM_dalpha_b_N_m_per_rad": self.glide_total, "glide_C_m_alpha_per_rad": self.glide_nondimensional,
            "flapping_to_glide": self.flapping_to_glide,
            "M_alpha_per_s2": self.M_alpha, "stable": self.stable, "verdict": self.verdict(),
            "advance_ratio": {"min": self.advance_ratio_min, "max": self.advance_ratio_max,
                              "mean": self.advance_ratio_mean, "definition": "J = u / (R |phi'|), u chordwise"},
            "alpha_w_range_deg": [math.degrees(x) for x in self.alpha_w_range],
            "arm_gradient_x_N_m_per_rad_per_m": self.arm_gradient_x,
            "arm_gradient_z_N_m_per_rad_per_m": self.arm_gradient_z,
            "neutral_point_x_m": self.neutral_point_x, "neutral_point_z_m": self.neutral_point_z,
            "static_margin": self.static_margin, "ac_shift_m": list(self.ac_shift),
            "mean_force_x_N": self.mean_force_x, "mean_force_z_N": self.mean_force_z,
            "direct_3d_dM_dalpha_b_N_m_per_rad": self.direct_total,
            "direct_3d_downstroke_N_m_per_rad": self.direct_downstroke,
            "direct_3d_upstroke_N_m_per_rad": self.direct_upstroke,
            "direct_3d_arm_gradient_x_N_m_per_rad_per_m": self.direct_arm_gradient_x,
            "direct_3d_arm_gradient_z_N_m_per_rad_per_m": self.direct_arm_gradient_z,
            "verdict_dM_dalpha_b_N_m_per_rad": self.verdict_total, "verdict_from": self.verdict_source,
            "eq23_agrees_with_direct_3d": self.reduction_agrees, "eq23_note": self.reduction_note(),
            "verdict_neutral_point_x_m": self.verdict_neutral_point_x,
            "verdict_static_margin": self.verdict_static_margin,
            "max_stroke_angle_deg": math.degrees(self.max_stroke_angle),
            "pitch_equilibrium": None if self.equilibrium is None else self.equilibrium.as_dict(),
            "load_model": None if self.load_model_total is None else {
                "name": self.load_model_name, "dM_dalpha_b_N_m_per_rad": self.load_model_total,
                "M_alpha_per_s2": self.load_model_total / self.pitch_inertia,
                "method": "central differences of the load model's cycle-mean pitching moment in alpha_b, "
                          "kinematics fixed to the body"},
            "notes": list(self.notes),
        }
        if arrays:
            if self.direct_instantaneous is not None:
                out["direct_3d_instantaneous_N_m_per_rad"] = self.direct_instantaneous.tolist()
            out.update({"t_s": self.t.tolist(), "r_m": self.r.tolist(),
                        "downstroke_mask": self.downstroke_mask.tolist(),
                        "instantaneous_N_m_per_rad": self.instantaneous.tolist(),
                        "span_density_N_m_per_rad_per_m": self.span_density.tolist()})
        return out


def neutral_point(total: float, gradient: float) -> float:
    """The common CG shift at which a stroke-averaged derivative vanishes.

    Solves total - s * gradient = 0: moving the CG by s moves every aerodynamic centre by -s.

    Parameters
    ----------
    total : float
        dM/dalpha_b [N m/rad].
    gradient : float
        Its arm gradient along the shift's axis [N m/rad per m].

    Returns
    -------
    float
        s [m] (along the axis of ``gradient``).
    """
    return total / gradient if gradient else math.nan


def static_pitch_stability(flyer, flight: FlightCondition | None = None, *, nodes_per_segment: int = 24,
                           span_nodes: int = SPAN_NODES, cm_ac: float = 0.0, lift_slope: float | None = None,
                           ac_shift: tuple[float, float] = (0.0, 0.0), signs: str = "geometry",
                           direct_check: bool = True, loads=None) -> StaticStability:
    """Taylor & Thomas (2002) quasi-static pitch stability of a flyer in forward flight.

    The sign of dM/dalpha_b with the wing kinematics fixed to the body, blade element by blade
    element (module docstring); negative is statically stable, hover is neutral to first order.
    The kinematics are used as given (no trim here).

    Parameters
    ----------
    flyer : Flyer
        The flyer (no elevation).
    flight : FlightCondition, optional
        Default ``flyer.flight``.
    nodes_per_segment : int
        Gauss nodes per smooth segment of the cycle.
    span_nodes : int
        Nodes along the span.
    cm_ac : float
        Section C_Mac [-] in [-2, 2].
    lift_slope : float, optional
        a [1/rad]; default ``flyer.wing.lift_slope``.
    ac_shift : tuple of float
        (dx forward, dz down) [m] added to every element's aerodynamic centre (the same as moving
        the CG by (-dx, -dz)); each in [-10, 10].
    signs : {"geometry", "paper"}
        p and e from the geometry, or p = e = 1 (eq. 23 as printed).
    direct_check : bool
        Also the direct 3-D derivative (and its arm gradients), which the verdict then follows
        (``StaticStability.verdict_total``), and eq. 25 (:func:`pitch_equilibrium`).
    loads : LoadModel, optional
        A load model of the flyer: its own dM/dalpha_b as well (:func:`load_model_pitch_derivative`).

    Returns
    -------
    StaticStability
        Totals, neutral points, static margin, the gliding comparison and notes.

    Raises
    ------
    InputError
        For an ``ac_shift``, ``cm_ac``, ``lift_slope`` or ``signs`` out of range, a ``flight`` that
        is not a FlightCondition, or kinematics with an elevation.

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Sec. 4, eqs 5-25.
    """
    flight = _flight_of(flyer, flight)
    dxs = require_number("ac_shift[0]", ac_shift[0], low=-10.0, high=10.0, unit="m")
    dzs = require_number("ac_shift[1]", ac_shift[1], low=-10.0, high=10.0, unit="m")
    el = element_arrays(flyer, flight, nodes_per_segment=nodes_per_segment, span_nodes=span_nodes, cm_ac=cm_ac,
                        lift_slope=lift_slope, signs=signs)
    if dxs or dzs:
        el = _shifted(el, dxs, dzs)
    d = el.derivative()
    inst = d.sum(axis=1)
    wt = el.time_weights
    total = float(inst @ wt)
    down = float((inst * el.downstroke) @ wt)
    up = float((inst * ~el.downstroke) @ wt)
    gx, gz = el.arm_gradients()
    glide = glide_arrays(el, flyer, flight)
    glide_total = float(glide.derivative().sum())
    S, cbar, rho, U = flyer.wing.area, flyer.wing.mean_chord, el.rho, flight.speed
    ref = 0.5 * rho * U * U * 2.0 * S * cbar
    J = el.advance_ratio
    tipJ = J[:, -1] if J.shape[1] else J
    tip_ok = np.isfinite(tipJ)
    omega_mean = float(el.omega @ wt)
    F, Fx, Fz = el.forces()
    notes = []
    if U == 0.0:
        notes.append("hover: every element term carries the oncoming flow u, so dM/dalpha_b = 0 exactly "
                     "(first-order neutral, seed 003 Sec. 4.6); the short period is undefined")
    big = float(np.sum((np.abs(el.alpha_w) > math.radians(45.0)) * wt[:, None] * el.dr[None, :])
                / (el.dr.sum() or 1.0))
    if big > 0.05 and U > 0:
        notes.append(f"{100 * big:.0f} % of the wing-time has |alpha_w| > 45 deg, where the linear lift of the "
                     "seed-003 model (C_l = a alpha_w) overstates the force")
    W = flyer.weight
    mean_x, mean_z = float(Fx.sum(axis=1) @ wt), float(Fz.sum(axis=1) @ wt)
    if U > 0 and (abs(mean_z + W) > 0.05 * W or abs(mean_x) > 0.05 * W):
        notes.append(f"the linear-lift element forces (X {mean_x:+.3g} N, Z {mean_z:+.3g} N against the "
                     f"weight {W:.3g} N) do not balance: the seed-003 model's lift law differs from the "
                     "quasi-steady model the flyer is trimmed with; read the signs, not the last digit")
    direct = d_down = d_up = dgx = dgz = equilibrium = None
    if direct_check and U > 0:
        def direct_of(shift):
            _, wt_d, dd = direct_pitch_derivative(flyer, flight, nodes_per_segment=nodes_per_segment,
                                                  span_nodes=span_nodes, cm_ac=cm_ac, lift_slope=lift_slope,
                                                  ac_shift=shift)
            return dd.sum(axis=1), wt_d
        inst_d, wt_d = direct_of((dxs, dzs))
        direct = float(inst_d @ wt_d)
        d_down, d_up = float((inst_d * el.downstroke) @ wt_d), float((inst_d * ~el.downstroke) @ wt_d)
        # the moment is linear in a common shift of the aerodynamic centres: exact unit differences
        dgx = float(direct_of((dxs + 1.0, dzs))[0] @ wt_d) - direct
        dgz = float(direct_of((dxs, dzs + 1.0))[0] @ wt_d) - direct
        equilibrium = pitch_equilibrium(flyer, flight, nodes_per_segment=nodes_per_segment, span_nodes=span_nodes,
                                        cm_ac=cm_ac, lift_slope=lift_slope, ac_shift=(dxs, dzs))
    load_total = None
    if loads is not None and U > 0:
        load_total = load_model_pitch_derivative(loads, flight, nodes_per_segment=nodes_per_segment)
    return StaticStability(
        flyer=flyer.name, speed=U, body_angle_of_attack=flight.body_angle_of_attack,
        stroke_plane_tilt=flight.stroke_plane_tilt, frequency=flyer.kinematics.frequency,
        pitch_inertia=flyer.body.pitch_inertia, mean_chord=cbar, wing_area=S, signs=signs,
        t=el.t, r=el.r, downstroke_mask=el.downstroke, element_derivative=d, span_density=d / el.dr[None, :],
        instantaneous=inst, total=total, downstroke=down, upstroke=up,
        nondimensional=total / ref if ref else math.nan, glide_total=glide_total,
        glide_nondimensional=glide_total / ref if ref else math.nan, arm_gradient_x=gx, arm_gradient_z=gz,
        neutral_point_x=neutral_point(total, gx), neutral_point_z=neutral_point(total, gz),
        static_margin=-neutral_point(total, gx) / cbar,
        advance_ratio_min=float(np.min(tipJ[tip_ok])) if tip_ok.any() else math.inf,
        advance_ratio_max=float(np.max(tipJ[tip_ok])) if tip_ok.any() else math.inf,
        advance_ratio_mean=U / (flyer.wing.length * omega_mean) if omega_mean > 0 else math.inf,
        alpha_w_range=(float(el.alpha_w.min()), float(el.alpha_w.max())),
        mean_force_x=mean_x, mean_force_z=mean_z,
        direct_total=direct, ac_shift=(dxs, dzs), notes=notes, direct_downstroke=d_down, direct_upstroke=d_up,
        direct_arm_gradient_x=dgx, direct_arm_gradient_z=dgz,
        max_stroke_angle=float(np.max(np.abs(flyer.kinematics.evaluate(el.t).phi))), equilibrium=equilibrium,
        load_model_total=load_total, load_model_name=getattr(loads, "name", "") if loads is not None else "",
        direct_instantaneous=None if direct is None else inst_d)


def _shifted(el: ElementArrays, dx: float, dz: float) -> ElementArrays:
    from dataclasses import replace

    return replace(el, x_w=el.x_w + dx, z_w=el.z_w + dz)
