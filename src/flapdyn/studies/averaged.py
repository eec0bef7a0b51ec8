"""The averaged, linearized hover dynamics of a flyer (seed 000 eqs 13-14, seed 001 eq. 2):
matrix, modes, the Routh-Hurwitz terms of seed 000 eq. 17, and the nondimensional matrix."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flapdyn.analysis.modes import Mode, modes, routh_first_column
from flapdyn.studies.derivatives import StabilityDerivatives
from flapdyn.systems.hover import STATE_NAMES


@dataclass(frozen=True)
class AveragedSystem:
    """The averaged, linearized hover dynamics of a flyer (seed 000 eqs 13-14, seed 001 eq. 2).

    Attributes
    ----------
    matrix : numpy.ndarray
        A (4, 4), state order u, w, q, theta [SI: 1/s, m/s, 1/(m s), m/s^2, ...].
    eigenvalues : numpy.ndarray
        eig(A) [1/s].
    modes : list of Mode
        The modes, named.
    nondimensional_matrix : numpy.ndarray
        A+ of seed 000 eq. 14 (eigenvalues lambda t_ref).
    routh_hurwitz : dict
        Characteristic polynomial, Routh first column and seed 000 eq. 17 terms.

    References
    ----------
    Taha, Hajj & Nayfeh 2014, J. Guid. Control Dyn. 37:970 (seed 000).
    """

    matrix: np.ndarray            # 4 x 4, state order u, w, q, theta (SI)
    eigenvalues: np.ndarray
    modes: list[Mode]
    nondimensional_matrix: np.ndarray
    routh_hurwitz: dict

    @property
    def stable(self) -> bool:
        """Every mode stable."""
        return all(m.stability == "stable" for m in self.modes)


def averaged_matrix(derivs: StabilityDerivatives) -> np.ndarray:
    """Jacobian of the averaged vector field at the trim state chi0 = (u0, w0, 0, theta0) (hover:
    zero): the derivatives plus the rigid-body terms -q w, q u and gravity at theta0."""
    g = derivs.flyer.environment.gravity
    u0, w0, _, theta0 = derivs.flyer.trim_state()
    A = np.zeros((4, 4))
    A[:3, :3] = derivs.mean
    A[0, 2] -= w0
    A[1, 2] += u0
    A[0, 3] = -g * np.cos(theta0)
    A[1, 3] = -g * np.sin(theta0)
    A[3, 2] = 1.0
    return A


def nondimensional_matrix(A: np.ndarray, derivs: StabilityDerivatives) -> np.ndarray:
    """Seed 000 eq. 14: A+ = t_ref D^-1 A D, D = diag(U_ref, U_ref, U_ref / c_ref, 1); its
    eigenvalues are lambda t_ref."""
    ref = derivs.reference()
    D = np.diag([ref["U_ref"], ref["U_ref"], ref["U_ref"] / ref["c_ref"], 1.0])
    return ref["t_ref"] * np.linalg.solve(D, A @ D)


def seed000_routh_terms(derivs: StabilityDerivatives) -> dict:
    """Seed 000 eq. 17 for the SFTC structure: with Xw = Xq = Zu = Zq = Mw = 0 the characteristic
    polynomial is (lambda - Zw)(lambda^3 - (Xu + Mq) lambda^2 + Xu Mq lambda + g Mu); stability needs
    -(Xu + Mq) > 0, Xu Mq + g Mu / (Xu + Mq) > 0 and g Mu > 0 (and Zw < 0). Dimensional values."""
    d = derivs.dimensional()
    g = derivs.flyer.environment.gravity
    Xu, Mq, Mu, Zw = d["Xu"], d["Mq"], d["Mu"], d["Zw"]
    big = max(abs(v) for v in d.values())
    applicable = all(abs(d[n]) <= 1e-9 * big for n in ("Xw", "Xq", "Zu", "Zq", "Mw"))
    second = Xu * Mq + g * Mu / (Xu + Mq) if Xu + Mq != 0 else math.nan    # no damping at all: undefined
    return {"applicable": applicable, "-(Xu+Mq)": -(Xu + Mq), "Xu*Mq+g*Mu/(Xu+Mq)": second, "g*Mu": g * Mu, "-Zw": -Zw}


def averaged_system(derivs: StabilityDerivatives) -> AveragedSystem:
    """The averaged linear system of a flyer from its cycle-averaged derivatives.

    Parameters
    ----------
    derivs : StabilityDerivatives
        The flyer's stability derivatives at its trim state.

    Returns
    -------
    AveragedSystem
        Matrix, eigenvalues [1/s], modes, nondimensional matrix and Routh-Hurwitz terms.

    References
    ----------
    Taha, Hajj & Nayfeh 2014, J. Guid. Control Dyn. 37:970 (seed 000), eqs 13-17.
    """
    A = averaged_matrix(derivs)
    ref = derivs.reference()
    scales = [ref["U_ref"], ref["U_ref"], ref["U_ref"] / ref["c_ref"], 1.0]
    ms = modes(A, STATE_NAMES, scales)
    poly = np.poly(A)
    rh = {"characteristic_polynomial": [float(c) for c in poly],
          "routh_first_column": [float(c) for c in routh_first_column(poly)],
          "seed000_eq17": seed000_routh_terms(derivs)}
    return AveragedSystem(matrix=A, eigenvalues=np.linalg.eigvals(A), modes=ms,
                          nondimensional_matrix=nondimensional_matrix(A, derivs), routh_hurwitz=rh)
