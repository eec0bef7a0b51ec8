"""Refined unsteady blade-element loads of Taha, Kiani, Hedrick & Greeter (2020), seed 001,
Materials and Methods, "Processing of the moth experimental data" (notes/seed001-refined-model.md).

Section loads per unit span in the wing frame [N/m, N/m, N m/m]:

    F_xw = -rho Gamma V_zw - F_v V_xw
    F_zw =  rho Gamma V_xw - F_v V_zw - m_a a_zw
    M_yw = (rho Gamma V_xw - F_v V_zw) c dx + (m_a/6) a_zw c - (pi/16) rho c^3 V_xw w - (pi/128) rho c^4 w'
    Gamma = -(1/4) c C_La sin(2 alpha) |V| + pi c^2 (1/2 - dx) w,   alpha = atan(V_zw / V_xw)
    F_v = (1/2) rho c C_D |V|,   C_D = C_D0 cos^2(alpha) + C_Dpi/2 sin^2(alpha),   m_a = (pi/4) rho c^2

with V = (V_xw, V_zw) [m/s] the velocity of the section's hinge point relative to the air, w [rad/s]
the section pitch rate, a_zw [m/s^2] the acceleration of the mid-chord point along z_w, c = c(r),
dx = x0_hat - 1/4 (Body.cp_offset), C_La = Wing.lift_slope (extended lifting line, as seed 000).
sin 2 alpha = 2 V_xw V_zw / |V|^2, cos^2 = V_xw^2 / |V|^2, sin^2 = V_zw^2 / |V|^2 (complex-step safe).

Conventions (the seed leaves them to its missing fig. S1B). In the section plane of the quasi-steady
model (aero/quasi_steady.py: e_t the downstroke direction, e_up the stroke plane's upper normal, the
chord at eta from e_t): x_w = (cos eta, sin eta) points along the chord to the leading edge, z_w =
(-sin eta, cos eta) is x_w turned by +90 deg in the pitch-up sense, and w, M_yw are positive in that
sense (right-handed about the spanwise axis out along the right wing), so w = eta' + q cos(phi).
Then alpha is minus the incidence (a wing moving forward nose up has V_zw < 0): the Kutta-Joukowski
force rho Gamma (-V_zw, V_xw) is the lift (1/2) rho c |V|^2 (C_La/2) sin(2 a) at incidence a on the
upper side of the motion on both half-strokes, -F_v V is drag against it, and the rotational part
pi c^2 (3/4 - x0_hat) w is the quasi-steady model's rotational circulation, so the circulatory lift of
the two models is the same. The normal force acts at the quarter chord, dx c ahead of the hinge.

Geometry and body coupling as in the quasi-steady model (stroke plane turned by delta, hinge at
(a_h, b_h), body state (u, w, q) as (u_s, w_s, q) in the stroke-plane frame):

    U = r phi' + (u_s + q b_h) cos(phi),   w_eff = w_s - q (a_h + r sin phi)
    V_xw = U cos(eta) - w_eff sin(eta),    V_zw = -U sin(eta) - w_eff cos(eta)

The accelerations are those of the flapping at the frozen body state (u, w, q constant in body axes,
the body frame turning at q). For the mid-chord point, d_m = (x0_hat - 1/2) c ahead of the hinge:

    a_zw = -r phi'' sin(eta) + d_m (eta'' + phi'^2 sin(eta) cos(eta))                  relative to the body
           + 2 q phi' cos(eta) (r cos(phi) - d_m cos(eta) sin(phi))                      Coriolis
           + q (u_s cos(eta) - w_s sin(eta) cos(phi))                                    turning body velocity
           + q^2 ((a_h + r sin phi) sin(eta) cos(phi) + b_h cos(eta) - d_m sin(eta) cos(eta) sin^2(phi))
    w' = eta'' - q phi' sin(phi)

Each section's force acts at its hinge point (arm (a_h + r sin phi, b_h) to the centre of mass) and
M_yw is projected on the body pitch axis (cos phi, as tau_v of the quasi-steady model); both wings
are twice one wing (span weights x 2); forces are turned back to body axes. Loads X, Z [N], M [N m].

Elevation theta(t) (aero/blade_element.py for U, W, the spin and the arms): V_xw = U cos(eta) -
W sin(eta), V_zw = -U sin(eta) - W cos(eta), w = spin = eta' + phi' sin(theta) + q cos(theta) cos(phi),
w' = eta'' + phi'' sin(theta) + phi' theta' cos(theta) - q (theta' sin(theta) cos(phi) + phi' cos(theta)
sin(phi)). In the wing frame (x_w, z_w, e_r) the body-relative rates are x_w' = s z_w - k e_r,
z_w' = -s x_w + l e_r, e_r' = k x_w - l z_w, with s = eta' + phi' sin(theta), k = phi' cos(theta)
cos(eta) + theta' sin(eta), l = phi' cos(theta) sin(eta) - theta' cos(eta); so the mid chord
P = h + r e_r + d_m x_w moves at v_rel = r k x_w + (d_m s - r l) z_w - d_m k e_r and

    a_zw = r k s + d_m s' - r l' + d_m k l                         relative to the body
           + 2 q (v_rel,z z_w,x - v_rel,x z_w,z)                   Coriolis
           + q (w_s z_w,x - u_s z_w,z)                             turning body velocity
           - q^2 (P_x z_w,x + P_z z_w,z)                           centripetal

(components along x_s and z_dn; z_w = (-sin eta cos phi - cos eta sin theta sin phi, ., -cos eta
cos theta)), which is the stroke-plane a_zw above at theta = 0. Forces act at the hinge point
(x_arm, z_arm), M_yw projects with cos(theta) cos(phi), the power is -sum (F_t r phi' cos(theta) +
F_th r theta').

Left out: the body's own accelerations (u', w', q' are not in the load-model contract). With them the
added-mass force would gain -m_a (a_body . z_w), which adds the wings' added mass to the body's
inertia: for hawkmoth_sun (pi/4) rho I_02 = 3.5e-5 kg for both wings, 2.1 % of the body mass normal
to the chord, 1.4 % in heave (cycle mean of m_a cos^2 eta), and 4.4 % of I_y in pitch (cycle mean of
m_a (x_h + r sin phi)^2 cos^2 eta). The chordwise added-mass force and the Munk moment of a plate are
not in the seed's model either; without the chordwise force the added mass of the pitch rotation
has a nonzero cycle mean (a lift of 0.31 of the weight for hawkmoth_sun at its file's kinematics).

Printed as is, unchecked (fig. S1B missing): (pi/16) in the pitch damping and m_a/6 in the added-mass
moment (Theodorsen's noncirculatory moment about a pitch axis at x0_hat has (1/2 - x0_hat) m_a a_zw c,
equal to m_a/6 only for x0_hat = 1/3, and -(pi/16)(3 - 4 x0_hat) rho c^3 V_xw w, equal to the seed's
only for x0_hat = 1/2; its apparent inertia -(pi/128) rho c^4 w' agrees for any axis). a_zw is read
literally, the acceleration of the point projected on z_w. The rate of the mid chord's V_zw (Kirchhoff's
normal added-mass force) would add the turning of z_w: -w V_xw (Theodorsen's noncirculatory lift
m_a V_xw w) and a flapping part that cancels the d_m phi'^2 term (mean lift of hawkmoth_sun 1.38
instead of 1.43 of the weight).

``UnsteadyModel`` is this model behind the load-model contract (aero/loads.py), registered as
``unsteady``; its parameters are cd_0 and cd_90 ([aero.unsteady] in a flyer file).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from flapdyn.aero.blade_element import (BladeElementModel, elevated, elevated_forces, frame_constants, span_sum,
                                        stroke_plane_velocity)
from flapdyn.aero.loads import Loads, Parameter, require_smooth_kinematics
from flapdyn.models.flyer import Flyer
from flapdyn.numerics.complex_step import cs_hypot

TAHA_2020 = ("Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control: a hidden "
             "stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502 (seed 001), Materials and Methods, "
             "Processing of the moth experimental data")
SEED001_REF64 = ("seed 001's value, from its reference 64, whose citation is not in the extracted seed text and "
                 "was not identified by searching; a candidate, recalled, not read: the two-coefficient drag fit of "
                 "Wang, Birch & Dickinson (2004), J. Exp. Biol. 207, 449-460")


class SectionLoads(NamedTuple):
    """Loads per unit span of one section in the wing frame (module docstring for the axes).

    Parameters
    ----------
    F_xw : numpy.ndarray
        Force along the chord x_w (toward the leading edge) [N/m].
    F_zw : numpy.ndarray
        Force along z_w, normal to the chord [N/m].
    M_yw : numpy.ndarray
        Pitching moment about the hinge, positive pitch-up [N m/m].
    """

    F_xw: np.ndarray
    F_zw: np.ndarray
    M_yw: np.ndarray


def section_loads(c, V_xw, V_zw, omega, a_zw, domega, *, rho: float, lift_slope: float, dx: float,
                  cd_0: float, cd_90: float) -> SectionLoads:
    """The seed-001 refined section loads per unit span (module docstring).

    Arrays broadcast against each other; complex-step safe.

    Parameters
    ----------
    c : array_like
        Chord [m].
    V_xw, V_zw : array_like
        Velocity of the section's hinge point relative to the air in the wing frame [m/s].
    omega : array_like
        Section pitch rate w [rad/s].
    a_zw : array_like
        Acceleration of the mid-chord point along z_w [m/s^2].
    domega : array_like
        Section pitch acceleration w' [rad/s^2].
    rho : float
        Air density [kg/m^3].
    lift_slope : float
        3-D lift-curve slope C_La [1/rad].
    dx : float
        Hinge behind the quarter chord, x0_hat - 1/4 [chords].
    cd_0 : float
        Drag coefficient at zero incidence C_D0 [-].
    cd_90 : float
        Drag coefficient normal to the flow C_Dpi/2 [-].

    Returns
    -------
    SectionLoads
        F_xw, F_zw [N/m] and M_yw [N m/m].

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Materials and Methods, "Processing of the moth experimental data".
    """
    m_a = 0.25 * math.pi * rho * c**2
    inv_speed = _inverse(cs_hypot(V_xw, V_zw))
    gamma = -0.5 * lift_slope * c * V_xw * V_zw * inv_speed + math.pi * (0.5 - dx) * c**2 * omega
    f_v = 0.5 * rho * c * (cd_0 * V_xw**2 + cd_90 * V_zw**2) * inv_speed       # (1/2) rho c C_D |V|
    normal = rho * gamma * V_xw - f_v * V_zw                                    # circulatory + drag, at c/4
    F_zw = normal - m_a * a_zw
    M_yw = (normal * (c * dx) + (m_a / 6.0) * a_zw * c - (math.pi / 16.0 * rho) * c**3 * V_xw * omega
            - (math.pi / 128.0 * rho) * c**4 * domega)
    return SectionLoads(-rho * gamma * V_zw - f_v * V_xw, F_zw, M_yw)


def _inverse(speed):
    """1 / |V|, and 0 where Re |V| = 0 (a section at rest, where every term it multiplies vanishes)."""
    rest = np.real(speed) == 0.0
    return np.where(rest, 0.0, 1.0 / np.where(rest, 1.0, speed))


class UnsteadyModel(BladeElementModel):
    """The seed-001 refined unsteady blade-element model behind the load-model contract.

    Translational and rotational circulation, C_D(alpha) drag, added mass, pitch damping and
    apparent inertia (module docstring), registered as ``unsteady``; it needs smooth kinematics
    (phi'' and eta''). Spanwise integration uses ``span_nodes`` nodes per wing (Wing.span_nodes;
    seed 001 used 50 equal sections).

    Parameters
    ----------
    flyer : Flyer
        The flyer the model is made for.
    parameters : mapping of str to float, optional
        ``cd_0`` (C_D0, default 0.07) and ``cd_90`` (C_Dpi/2, default 3.06) [-] of
        C_D = C_D0 cos^2 alpha + C_Dpi/2 sin^2 alpha; they override the flyer file's
        ``[aero.unsteady]`` table.
    span_nodes : int
        Quadrature nodes along the span of one wing; default ``SPAN_NODES`` (32).

    Raises
    ------
    InputError
        If a parameter is unknown or out of range [0, 10], or the stroke or pitch law is not
        smooth (triangular stroke, instantaneous flips).

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Materials and Methods, "Processing of the moth experimental data".
    """

    name = "unsteady"
    title = ("unsteady blade element: translational + rotational circulation, C_D(alpha) drag, added mass, "
             "pitch damping and apparent inertia")
    reference = TAHA_2020
    parameters = (
        Parameter("cd_0", 0.07, 0.0, 10.0, "", "drag coefficient at zero incidence, C_D0 of C_D = C_D0 cos^2 "
                  "alpha + C_Dpi/2 sin^2 alpha", SEED001_REF64),
        Parameter("cd_90", 3.06, 0.0, 10.0, "", "drag coefficient of the wing normal to the flow, C_Dpi/2",
                  SEED001_REF64),
    )
    kinematics_order = 2
    requirements = ("smooth stroke and pitch laws (harmonic or Fourier stroke; rotation phases with "
                    "rotation_fraction > 0 or the Fourier pitch law): the added mass and apparent inertia need "
                    "phi'' and eta''")

    def check_flyer(self, flyer) -> None:
        require_smooth_kinematics(self, flyer)

    @staticmethod
    def constants(flyer: Flyer, values: dict) -> dict:
        return _constants(flyer, values)

    @staticmethod
    def span_loads(ks, span, constants: dict, chi, power: bool = False):
        """The wing loads (or with ``power`` the flapping power, added mass included)."""
        p = _sections(ks, span, constants)
        return _wing_loads(p, chi, power) if p.theta is None else _elevated_loads(p, chi, power)


class _Sections(NamedTuple):
    """Inputs of the wing loads, shaped to broadcast against the state: kinematic arrays end in a
    span axis of length 1, span arrays and weights in (nr,); a batch adds leading axes."""

    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    eta: np.ndarray
    deta: np.ndarray
    ddeta: np.ndarray
    r: np.ndarray
    c: np.ndarray
    weights: np.ndarray
    rho: float
    lift_slope: float
    a_h: float      # hinge along the stroke plane's downstroke direction [m]
    b_h: float      # hinge along the stroke plane's lower normal [m]
    cd: float       # cos(delta), delta = stroke plane tilt relative to the body
    sd: float       # sin(delta)
    dx: float       # x0_hat - 1/4
    mid: float      # x0_hat - 1/2: mid chord ahead of the hinge, in chords
    cd_0: float
    cd_90: float
    theta: np.ndarray | None = None    # elevation [rad], its rate [rad/s] and acceleration [rad/s^2]; None: none
    dtheta: np.ndarray | None = None
    ddtheta: np.ndarray | None = None


def _constants(flyer: Flyer, values: dict) -> dict:
    return {**frame_constants(flyer), "lift_slope": flyer.wing.lift_slope, "mid": flyer.body.hinge_chord_fraction - 0.5,
            "cd_0": values["cd_0"], "cd_90": values["cd_90"]}


def _sections(ks, span, constants) -> _Sections:
    if ks.ddphi is None or ks.ddeta is None:
        raise ValueError("the unsteady load model needs phi'' and eta'': Kinematics.evaluate(t, order=2)")
    names = ("phi", "dphi", "ddphi", "eta", "deta", "ddeta")
    names += () if ks.theta is None else ("theta", "dtheta", "ddtheta")
    if ks.theta is not None and ks.ddtheta is None:
        raise ValueError("the unsteady load model needs theta'': Kinematics.evaluate(t, order=2)")
    kin = {k: getattr(ks, k)[..., None] for k in names}
    return _Sections(**kin, r=span[0], c=span[1], weights=span[2], **constants)


def _wing_loads(p: _Sections, chi, power: bool = False) -> Loads:
    """Section loads (module docstring) summed over the span of both wings at states chi (..., 4)
    broadcasting against the kinematic arrays; with ``power`` the flapping power instead."""
    u_b, w_b, q = chi[..., 0, None], chi[..., 1, None], chi[..., 2, None]
    flat = isinstance(p.sd, float) and p.sd == 0.0       # one flyer, stroke plane level with the body axes
    u, w = (u_b, w_b) if flat else (u_b * p.cd + w_b * p.sd, w_b * p.cd - u_b * p.sd)
    r, c, dphi = p.r, p.c, p.dphi
    cph, sph = np.cos(p.phi), np.sin(p.phi)
    ceta, seta = np.cos(p.eta), np.sin(p.eta)

    x_arm = p.a_h + r * sph
    U = r * dphi + (u if flat else u + q * p.b_h) * cph
    w_eff = w - q * x_arm
    d_m = p.mid * c
    a_zw = (d_m * (p.ddeta + dphi**2 * seta * ceta) - r * p.ddphi * seta
            + (2.0 * q * dphi) * ceta * (r * cph - d_m * ceta * sph)
            + q * (u * ceta - w * seta * cph)
            + (q * q) * (x_arm * seta * cph + p.b_h * ceta - d_m * seta * ceta * sph**2))
    F_xw, F_zw, M_yw = section_loads(c, U * ceta - w_eff * seta, -U * seta - w_eff * ceta, p.deta + q * cph, a_zw,
                                     p.ddeta - q * dphi * sph, rho=p.rho, lift_slope=p.lift_slope, dx=p.dx,
                                     cd_0=p.cd_0, cd_90=p.cd_90)
    F_t = F_xw * ceta - F_zw * seta                          # along the downstroke direction
    if power:
        return span_sum(-(F_t * (r * dphi)), p.weights)
    Fx = F_t * cph                                           # stroke-plane frame (e_s, n_dn)
    Fz = -(F_xw * seta + F_zw * ceta)
    My = M_yw * cph - x_arm * Fz if flat else M_yw * cph - x_arm * Fz + p.b_h * Fx
    if not flat:                                             # back to body axes
        Fx, Fz = Fx * p.cd - Fz * p.sd, Fx * p.sd + Fz * p.cd
    return Loads(*(span_sum(F, p.weights) for F in (Fx, Fz, My)))


def _elevated_loads(p: _Sections, chi, power: bool = False) -> Loads:
    """_wing_loads with the elevation (module docstring)."""
    u_s, w_s = stroke_plane_velocity(chi[..., 0, None], chi[..., 1, None], p.cd, p.sd)
    q = chi[..., 2, None]
    r, c, dphi, dth = p.r, p.c, p.dphi, p.dtheta
    g = elevated(p.phi, dphi, p.deta, p.theta, dth, r, p.a_h, p.b_h, u_s, w_s, q)
    ceta, seta = np.cos(p.eta), np.sin(p.eta)
    d_m = p.mid * c
    domega = (p.ddeta + p.ddphi * g.sth + dphi * dth * g.cth
              - q * (dth * g.sth * g.cph + dphi * g.cth * g.sph))
    F_xw, F_zw, M_yw = section_loads(c, g.U * ceta - g.W * seta, -g.U * seta - g.W * ceta, g.spin,
                                     _elevated_a_zw(p, g, ceta, seta, d_m, u_s, w_s, q), domega, rho=p.rho,
                                     lift_slope=p.lift_slope, dx=p.dx, cd_0=p.cd_0, cd_90=p.cd_90)
    F_t = F_xw * ceta - F_zw * seta                          # along e_t
    F_th = F_xw * seta + F_zw * ceta                         # along e_theta
    if power:
        return span_sum(-(F_t * (r * dphi * g.cth) + F_th * (r * dth)), p.weights)
    Fx, Fz = elevated_forces(g, F_t, F_th)
    My = M_yw * (g.cth * g.cph) - g.x_arm * Fz + g.z_arm * Fx
    Fx, Fz = Fx * p.cd - Fz * p.sd, Fx * p.sd + Fz * p.cd
    return Loads(*(span_sum(F, p.weights) for F in (Fx, Fz, My)))


def _elevated_a_zw(p: _Sections, g, ceta, seta, d_m, u_s, w_s, q):
    """Mid-chord acceleration along z_w with elevation (module docstring) [m/s^2]."""
    r, dphi, dth = p.r, p.dphi, p.dtheta
    s = p.deta + dphi * g.sth                                 # chord rate about e_r relative to the body
    k = dphi * g.cth * ceta + dth * seta
    l_ = dphi * g.cth * seta - dth * ceta
    ds = p.ddeta + p.ddphi * g.sth + dphi * dth * g.cth
    dl = (p.ddphi * g.cth * seta - dphi * dth * g.sth * seta + dphi * g.cth * ceta * p.deta
          - p.ddtheta * ceta + dth * seta * p.deta)
    x_x, x_z = ceta * g.cph - seta * g.sth * g.sph, -seta * g.cth      # x_w, z_w, e_r along x_s and z_dn
    z_x, z_z = -seta * g.cph - ceta * g.sth * g.sph, -ceta * g.cth
    er_x, er_z = g.cth * g.sph, -g.sth
    a, b = r * k, d_m * s - r * l_                                    # v_rel = a x_w + b z_w - d_m k e_r
    v_x = a * x_x + b * z_x - d_m * k * er_x
    v_z = a * x_z + b * z_z - d_m * k * er_z
    P_x, P_z = g.x_arm + d_m * x_x, g.z_arm + d_m * x_z
    return (r * k * s + d_m * ds - r * dl + d_m * k * l_
            + 2.0 * q * (v_z * z_x - v_x * z_z)
            + q * (w_s * z_x - u_s * z_z)
            - (q * q) * (P_x * z_x + P_z * z_z))
