"""What blade-element load models share: the wing's span nodes (both wings), per-flyer constants,
the loads summed over the span, and the batched form with array code over the batch axis.

A subclass of ``BladeElementModel`` sets the LoadModel class attributes and gives two functions:
``constants(flyer, values) -> dict`` of floats (what the sections need besides the kinematics and
the span) and ``span_loads(ks, span, constants, chi, power=False) -> Loads`` (or the flapping
power), which must broadcast: constants are floats for one flyer and arrays shaped (B, 1, ..., 1)
for a batch, the span arrays (r, c, weights) end in the span axis. The quasi-steady and the
unsteady model are the two built in (aero/quasi_steady.py, aero/unsteady.py).

Elevation (models/kinematics.py): with theta(t) the span axis leaves the stroke plane, e_r =
cos(theta) (sin phi, cos phi, 0) + sin(theta) n_up in the stroke-plane frame (x_s, y, z_dn), and a
section's plane is spanned by e_t = (cos phi, -sin phi, 0) and e_theta = (-sin theta sin phi,
-sin theta cos phi, -cos theta) (e_theta = n_up at theta = 0; e_t x e_theta = e_r). The pitch-axis
point at radius r sits at (x_arm, z_arm) = (a_h + r cos(theta) sin(phi), b_h - r sin(theta)) and
moves relative to the body at r phi' cos(theta) e_t + r theta' e_theta; the body adds
(u_s + q z_arm, w_s - q x_arm) in (x_s, z_dn). Projected on the section plane,

    U = v . e_t = r phi' cos(theta) + (u_s + q z_arm) cos(phi)
    W = -v . e_theta = (w_s - q x_arm) cos(theta) + (u_s + q z_arm) sin(theta) sin(phi) - r theta'

(the spanwise part is dropped, as in every blade-element model), and the chord turns about e_r at
spin = eta' + phi' sin(theta) + q cos(theta) cos(phi) (the frame (e_t, e_theta) itself turns about
e_r at phi' sin(theta), and e_r . y = cos(theta) cos(phi)). At theta = 0 these are the stroke-plane
model's U, w_eff and eta' + q cos(phi), so each model's section law runs on (U, W, spin) unchanged;
its forces F_t e_t + F_th e_theta are (F_t cos phi - F_th sin theta sin phi, -F_th cos theta) in
(x_s, z_dn), act at the arm of their point, and section moments about e_r project on the pitch
axis with cos(theta) cos(phi). When the kinematics have no elevation (ks.theta is None) the models
run their theta = 0 code, so every number without elevation is the one before elevation existed.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from flapdyn.aero.loads import BatchedLoads, LoadModel, Loads
from flapdyn.models.wing import SPAN_NODES


def frame_constants(flyer) -> dict:
    """What every blade-element model needs of the stroke-plane frame (models/flight.py): air
    density rho [kg/m^3], cd, sd = cos, sin of the tilt delta of the stroke plane from the body x
    axis, the hinge at a_h = x_h cos(delta) along the stroke plane and b_h = -x_h sin(delta) along
    its lower normal [m], and dx = x0_hat - 1/4, the hinge behind the quarter chord [chords]."""
    delta = flyer.flight.stroke_plane_tilt
    cd, sd = (1.0, 0.0) if delta == 0.0 else (math.cos(delta), math.sin(delta))
    x_h = flyer.body.hinge_offset
    return {"rho": flyer.environment.air_density, "a_h": x_h * cd, "b_h": -x_h * sd, "cd": cd, "sd": sd,
            "dx": flyer.body.cp_offset}


class Elevated(NamedTuple):
    """Section geometry with elevation (module docstring), arrays (..., nt, nr) [m, m/s, rad/s]."""

    cph: np.ndarray     # cos phi, sin phi, cos theta, sin theta
    sph: np.ndarray
    cth: np.ndarray
    sth: np.ndarray
    x_arm: np.ndarray   # pitch-axis point ahead of the centre of mass, along x_s [m]
    z_arm: np.ndarray   # and along z_dn [m]
    U: np.ndarray       # section velocity along e_t [m/s]
    W: np.ndarray       # minus the section velocity along e_theta [m/s]
    spin: np.ndarray    # chord rotation rate about e_r [rad/s]


def stroke_plane_velocity(u_b, w_b, cd, sd):
    """Body velocity (u_s, w_s) along the stroke plane's e_s and n_dn (module docstring of
    aero/quasi_steady.py) [m/s]."""
    return u_b * cd + w_b * sd, w_b * cd - u_b * sd


def elevated(phi, dphi, deta, theta, dtheta, r, a_h, b_h, u_s, w_s, q) -> Elevated:
    """The section geometry with elevation (module docstring); everything broadcasts."""
    cph, sph, cth, sth = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
    x_arm, z_arm = a_h + r * cth * sph, b_h - r * sth
    u_p, w_p = u_s + q * z_arm, w_s - q * x_arm
    U = r * dphi * cth + u_p * cph
    W = w_p * cth + u_p * sth * sph - r * dtheta
    return Elevated(cph, sph, cth, sth, x_arm, z_arm, U, W, deta + dphi * sth + q * cth * cph)


def elevated_forces(g: Elevated, F_t, F_th):
    """Section forces F_t e_t + F_th e_theta as (F_x, F_z) along x_s, z_dn [N/m]."""
    return F_t * g.cph - F_th * g.sth * g.sph, -F_th * g.cth


class BladeElementModel(LoadModel):
    """A load model integrated along the span on ``span_nodes`` nodes per wing (the wing's own
    rule, models/wing.py); subclasses give ``constants`` and ``span_loads`` (module docstring)."""

    def __init__(self, flyer, parameters=None, *, span_nodes: int = SPAN_NODES):
        self.span_nodes = span_nodes
        super().__init__(flyer, parameters)

    @staticmethod
    def constants(flyer, values: dict) -> dict:
        raise NotImplementedError

    @staticmethod
    def span_loads(ks, span, constants: dict, chi, power: bool = False):
        raise NotImplementedError

    def bind(self) -> None:
        self._constants = self.constants(self.flyer, self.values)
        if self.__dict__.get("_span_of") is not self.flyer.wing:      # a trim trial keeps the wing
            r, c, wr = self.flyer.wing.span_nodes(self.span_nodes)
            self._span, self._span_of = (r, c, 2.0 * wr), self.flyer.wing   # both wings

    def evaluate(self, chi, ks) -> Loads:
        return self.span_loads(ks, self._span, self._constants, np.asarray(chi))

    def power(self, chi, t) -> np.ndarray:
        """Aerodynamic power of flapping [W], both wings: the rate at which the wings work against
        the air along the stroke, P = -sum over sections of F_t r phi' (F_t: the section force along
        the downstroke direction, r phi': the section's flapping speed relative to the body; with an
        elevation -sum (F_t r phi' cos(theta) + F_th r theta'), module docstring). The
        power of the pitch rotation and of any body drag are not in it. chi (..., 4), t (nt,) ->
        (..., nt)."""
        ks = self.kinematics(np.asarray(t, dtype=float))
        return self.span_loads(ks, self._span, self._constants, np.asarray(chi)[..., None, :], power=True)

    @classmethod
    def stack(cls, models) -> BatchedLoads:
        """Array code over the batch where the members have as many span nodes; member by member
        otherwise (a tabulated chord law, another ``span_nodes``)."""
        if len({m._span[0].shape for m in models}) > 1:
            return BatchedLoads(models)
        return BladeElementBatch(models)


class BladeElementBatch(BatchedLoads):
    """B blade-element models of one class evaluated as one array computation: their constants
    and span nodes get the batch axis first (their span rules must have the same number of
    nodes)."""

    def __init__(self, models):
        super().__init__(models)
        names = list(self.models[0]._constants)
        table = np.array([[m._constants[k] for k in names] for m in self.models])
        self._table = {k: table[:, j] for j, k in enumerate(names)}
        self._span = tuple(np.stack([m._span[i] for m in self.models]) for i in range(3))
        self._shaped = {}

    def _shaped_for(self, ndim: int):
        """Constants (B, 1, ..., 1) and span arrays (B, 1, ..., nr) for states of rank ndim."""
        if ndim not in self._shaped:
            lead = (self.batch,) + (1,) * (ndim - 1)
            self._shaped[ndim] = ({k: v.reshape(lead + (1,)) for k, v in self._table.items()},
                                  tuple(a.reshape(lead + a.shape[-1:]) for a in self._span))
        return self._shaped[ndim]

    def evaluate(self, chi, ks) -> Loads:
        chi = np.asarray(chi)
        const, span = self._shaped_for(max(chi.ndim - 1, *(np.ndim(v) for v in ks if v is not None)))
        return self.models[0].span_loads(ks, span, const, chi)


def span_sum(F, weights):
    """Sum over the span axis (last) with the quadrature weights: a matrix-vector product, for one
    flyer or (batched weights (B, 1, ..., 1, nr), whose time axis is dropped) per member."""
    if weights.ndim == 1:
        return F @ weights
    return (F @ weights[..., 0, :, None])[..., 0]


def span_moments(F, weights) -> tuple:
    """span_sum of F with each of the weight arrays (shaped like the span weights), as arrays
    (..., 1) that broadcast against the kinematic arrays."""
    return tuple(span_sum(F, w)[..., None] for w in weights)
