"""A constant-coefficient flat-plate blade-element load model: the example of docs/python-api.md,
"Writing your own load model". One module plus its registration; nothing else in flapdyn changes.

Each wing section (radius r [m], chord c [m]) is a flat plate whose only aerodynamic force is
normal to it, at its quarter chord:

    F_N = (1/2) rho c |v|^2 C_N0 sin(alpha)                            [N/m]

with v [m/s] the section's velocity relative to still air and alpha the angle between v and the
chord. No rotational circulation, no added mass, no viscous pitch damping. This is the
translational part of the seed-000 quasi-steady model (its C_L = A sin 2a and C_D = 2 A sin^2 a
add up to C_N = 2 A sin a normal to the chord), so C_N0 = C_La gives its translational loads.

Geometry and body coupling as in aero/quasi_steady.py, stroke plane level with the body x axis
only: in the section plane spanned by the downstroke direction e_t and the stroke plane's upward
normal e_up, with the chord at eta from e_t,

    v = (U, -w_eff),   U = r phi' + u cos(phi),   w_eff = w - q (x_h + r sin(phi))
    n = (-sin(eta), cos(eta)),   F = F_N n = -(1/2) rho C_N0 c |v| (v . n) n

The force acts at the quarter chord, x_cp = x_h + r sin(phi) + dx c cos(eta) cos(phi) and
z_cp = -dx c sin(eta) (dx = x0_hat - 1/4, Body.cp_offset), so a section adds X' = F_t cos(phi),
Z' = -F_up and M' = z_cp X' - x_cp Z' in body axes (x forward, z down, M nose up). Summed over
the span of both wings: X, Z [N], M [N m].
"""

from __future__ import annotations

import math

import numpy as np

from flapdyn import InputError, LoadModel, Loads, register_load_model
from flapdyn.aero.loads import Parameter
from flapdyn.numerics.complex_step import cs_hypot


@register_load_model
class FlatPlateModel(LoadModel):
    """C_N = C_N0 sin(alpha) on every blade element (module docstring)."""

    name = "flat_plate"                       # [aero] model = "flat_plate", --loads flat_plate
    title = "flat-plate blade element, normal force C_N = C_N0 sin(alpha) only"
    reference = ("Taha, H. E., Hajj, M. R. & Nayfeh, A. H. (2014). J. Guid. Control Dyn. 37(3), 970-978 (seed 000), "
                 "Sec. II.B: its translational loads, C_L = A sin 2a and C_D = 2 A sin^2 a, as C_N = C_N0 sin a")
    parameters = (
        Parameter("c_n0", 2 * math.pi, 0.0, 20.0, "", "normal-force coefficient: C_N = c_n0 sin(alpha)",
                  "thin-aerofoil theory, dC_N/dalpha = 2 pi at alpha = 0 (2-D flat plate)", low_open=True),
    )
    requirements = "any stroke and pitch law; the stroke plane level with the body x axis"
    # kinematics_order = 1 (inherited): evaluate uses phi, phi' and eta, no accelerations

    def check_flyer(self, flyer) -> None:
        if flyer.flight.stroke_plane_tilt != 0.0:
            raise InputError("flight.stroke_plane_deg", math.degrees(flyer.flight.stroke_plane_angle),
                             f"the {self.name} load model needs the stroke plane level with the body x axis "
                             f"(stroke_plane_deg = -body_angle_deg = {0.0 - math.degrees(flyer.flight.body_angle):g})")

    def bind(self) -> None:
        f = self.flyer
        r, c, w = f.wing.span_nodes()                          # Gauss nodes of one wing [m, m, m]
        self._r, self._c, self._w = r, c, 2.0 * w              # weights x 2: both wings
        self._k = 0.5 * f.environment.air_density * self.values["c_n0"] * c     # (1/2) rho C_N0 c [kg/m^2]

    def _sections(self, chi, ks):
        """Normal force F_N [N/m] of every section and the geometry it needs; the span is the
        last axis, states and kinematics broadcast in front of it."""
        chi = np.asarray(chi)
        u, w, q = chi[..., 0, None], chi[..., 1, None], chi[..., 2, None]
        phi, dphi, eta = ks.phi[..., None], ks.dphi[..., None], ks.eta[..., None]
        x_arm = self.flyer.body.hinge_offset + self._r * np.sin(phi)
        U = self._r * dphi + u * np.cos(phi)
        w_eff = w - q * x_arm
        F_n = self._k * cs_hypot(U, w_eff) * (U * np.sin(eta) + w_eff * np.cos(eta))   # complex-safe |v|
        return F_n, phi, eta, x_arm

    def evaluate(self, chi, ks) -> Loads:
        F_n, phi, eta, x_arm = self._sections(chi, ks)
        X = -F_n * np.sin(eta) * np.cos(phi)                   # F_t cos(phi)
        Z = -F_n * np.cos(eta)                                 # -F_up
        dxc = self.flyer.body.cp_offset * self._c
        M = -dxc * np.sin(eta) * X - (x_arm + dxc * np.cos(eta) * np.cos(phi)) * Z
        return Loads(X @ self._w, Z @ self._w, M @ self._w)

    def power(self, chi, t) -> np.ndarray:
        """Aerodynamic power of flapping [W], both wings: P = -sum F_t r phi' (as QuasiSteadyModel.power)."""
        ks = self.kinematics(np.asarray(t, dtype=float))
        F_n, phi, eta, _ = self._sections(np.asarray(chi)[..., None, :], ks)
        return (F_n * np.sin(eta) * (self._r * ks.dphi[..., None])) @ self._w
