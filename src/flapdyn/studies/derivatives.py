"""Stability derivatives of a flyer at its trim state: time-varying G(t) by complex step of its load
model, cycle averages, and nondimensional values (seed 000 eqs 8 and 14; seed 001 eq. 8).

Dimensional derivatives are Jacobian entries per unit mass or inertia:
X_u = (1/m) dX/du [1/s], X_q = (1/m) dX/dq [m/s], M_u = (1/I_y) dM/du [1/(m s)], M_q [1/s], ...
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from flapdyn.aero.linearization import derivative_series
from flapdyn.aero.registry import as_load_model
from flapdyn.models.flyer import Flyer

FORCES = ("X", "Z", "M")
STATES = ("u", "w", "q")
NAMES = tuple(f + s for f in FORCES for s in STATES)   # Xu, Xw, Xq, Zu, ..., Mq
NONDIMENSIONAL_CONVENTION = (
    "seed 000 eq. 14 (Sun & Xiong 2005): U_ref = mean wing speed at r2 = 4 Phi f r2_hat R, "
    "c_ref = mean chord, t_ref = c_ref / U_ref; (X,Z)_{u,w}+ = m (X,Z)_{u,w} / (rho U_ref S), "
    "(X,Z)_q+ = m (X,Z)_q / (rho U_ref S c_ref), M_{u,w}+ = I_y M_{u,w} / (rho U_ref S c_ref), "
    "M_q+ = I_y M_q / (rho U_ref S c_ref^2), S = area of one wing")


@dataclass(frozen=True)
class StabilityDerivatives:
    """Time-varying stability derivatives G(t) and loads g0(t) on the cycle quadrature nodes.

    Dimensional derivatives are Jacobian entries per unit mass or inertia (seed 001 eq. 8):
    X_u = (1/m) dX/du [1/s], X_q = (1/m) dX/dq [m/s], M_u = (1/I_y) dM/du [1/(m s)], M_q [1/s].
    Cycle averages are the weighted means over the nodes; :meth:`nondimensional` follows seed 000
    eq. 14 (``NONDIMENSIONAL_CONVENTION``).

    Attributes
    ----------
    flyer : Flyer
        The (trimmed) flyer.
    t : numpy.ndarray
        Quadrature nodes over one cycle, shape (nt,) [s].
    weights : numpy.ndarray
        Averaging weights, shape (nt,), summing to 1 [-].
    g0 : numpy.ndarray
        Loads at the trim state, shape (nt, 3): X0/m, Z0/m [m/s^2], M0/I_y [1/s^2].
    G : numpy.ndarray
        Derivatives, shape (nt, 3, 3): rows X/m, Z/m, M/I_y; columns u, w, q (units above).

    References
    ----------
    .. [1] Taha, H. E., Hajj, M. R. & Nayfeh, A. H. (2014). Longitudinal flight dynamics of
       hovering MAVs/insects. J. Guid. Control Dyn. 37(3), 970-978.
       Eqs. 8 and 14.
    .. [2] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502.
       Eq. 8.
    """

    flyer: Flyer
    t: np.ndarray          # (nt,) [s]
    weights: np.ndarray    # (nt,), sum 1
    g0: np.ndarray         # (nt, 3): X0/m [m/s^2], Z0/m [m/s^2], M0/I_y [1/s^2]
    G: np.ndarray          # (nt, 3, 3): rows X/m, Z/m, M/I_y; columns u, w, q

    @cached_property
    def mean(self) -> np.ndarray:
        """Cycle-averaged 3 x 3 block [[Xu, Xw, Xq], [Zu, Zw, Zq], [Mu, Mw, Mq]] (dimensional units;
        computed once and read-only: G is not to be changed in place)."""
        mean = np.einsum("t,tij->ij", self.weights, self.G)
        mean.flags.writeable = False
        return mean

    @property
    def mean_g0(self) -> np.ndarray:
        """Cycle means of g0: (X0/m, Z0/m [m/s^2], M0/I_y [1/s^2])."""
        return self.weights @ self.g0

    def dimensional(self) -> dict:
        """Cycle-averaged derivatives by name (``Xu``, ``Xw``, ..., ``Mq``), dimensional.

        Returns
        -------
        dict
            Name -> value [1/s for Xu, Xw, Zu, Zw, Mq; m/s for Xq, Zq; 1/(m s) for Mu, Mw].
        """
        return dict(zip(NAMES, map(float, self.mean.ravel())))

    def time_series(self, name: str) -> np.ndarray:
        """One derivative over the cycle.

        Parameters
        ----------
        name : str
            ``Xu``, ``Xw``, ``Xq``, ``Zu``, ..., ``Mq``.

        Returns
        -------
        numpy.ndarray
            Shape (nt,), dimensional units as :meth:`dimensional`.
        """
        i, j = divmod(NAMES.index(name), 3)
        return self.G[:, i, j]

    def reference(self) -> dict:
        """Reference quantities of the nondimensionalization (seed 000 eq. 14).

        Returns
        -------
        dict
            ``U_ref`` [m/s] (mean wing speed at r2), ``c_ref`` [m] (mean chord), ``t_ref`` [s],
            ``m_plus``, ``Iy_plus`` and ``g_plus`` [-].
        """
        f = self.flyer
        U = f.reference_speed()
        c = f.wing.mean_chord
        rho, S = f.environment.air_density, f.wing.area
        return {"U_ref": U, "c_ref": c, "t_ref": c / U,
                "m_plus": f.body.mass / (rho * S * c), "Iy_plus": f.body.pitch_inertia / (rho * S * c**3),
                "g_plus": f.environment.gravity * c / U**2}

    def nondimensional(self) -> dict:
        """Cycle-averaged derivatives in the nondimensional form of seed 000 eq. 14.

        Returns
        -------
        dict
            Name -> value [-] (``NONDIMENSIONAL_CONVENTION``).
        """
        f = self.flyer
        ref = self.reference()
        rho, S, U, c = f.environment.air_density, f.wing.area, ref["U_ref"], ref["c_ref"]
        m, Iy = f.body.mass, f.body.pitch_inertia
        base = rho * U * S
        scale = {"u": 1.0, "w": 1.0, "q": c}
        out = {}
        for name, value in self.dimensional().items():
            force, state = name[0], name[1]
            mass = Iy / c if force == "M" else m
            out[name] = value * mass / (base * scale[state])
        return out


def complex_step_derivatives(model, nodes_per_segment: int = 24) -> StabilityDerivatives:
    """Stability derivatives of a load model at its trim state by complex step.

    G(t) and g0(t) on the cycle quadrature nodes (aero.linearization.derivative_series): each
    column of G is one complex-step derivative of the loads, exact to round-off.

    Parameters
    ----------
    model : LoadModel or Flyer
        A load model, or a flyer (its file's model); trim it first (:func:`flapdyn.trim`).
    nodes_per_segment : int
        Gauss nodes per smooth segment of the cycle (:meth:`Kinematics.cycle_quadrature`).

    Returns
    -------
    StabilityDerivatives
        G(t), g0(t), the nodes [s] and averaging weights.

    References
    ----------
    .. [1] Taha, H. E., Hajj, M. R. & Nayfeh, A. H. (2014). Longitudinal flight dynamics of
       hovering MAVs/insects. J. Guid. Control Dyn. 37(3), 970-978.
       Sec. III (complex-step derivatives), eq. 8.

    Examples
    --------
    >>> import flapdyn
    >>> trimmed = flapdyn.trim(flapdyn.load_flyer("hawkmoth"))
    >>> d = flapdyn.complex_step_derivatives(trimmed.model)
    >>> sorted(d.dimensional())[:3]
    ['Mq', 'Mu', 'Mw']
    """
    model = as_load_model(model)
    t, w = model.flyer.kinematics.cycle_quadrature(nodes_per_segment)
    g0, G = derivative_series(model, t)
    return StabilityDerivatives(model.flyer, t, w, g0, G)
