"""The kinematic trim of seed 002 (Sec. 2.3, Table 2): the cycle-mean loads of a hovering flyer
balanced by three kinematic and body parameters, each taking one balance,

- the horizontal force by the feathering (pitch) centre: the mean of a Fourier pitch law, or for
  the piecewise law both angles of attack turned the same way (alpha_d + d, alpha_u - d);
- the vertical force (the weight) by the flapping frequency;
- the pitching moment by the position of the centre of mass, a post-processing shift of the
  moment (no new run of the source): with the hinge dx further forward of the centre of mass the
  moment about it is M' = M - dx Z (body axes, at q = 0 the forces do not depend on where the
  body's centre is), so dx = mean M / mean Z.

Seed 002 moves the centre of mass along its body z axis; flapdyn's body places the wing hinge
along the body x axis only (body.hinge_offset), so the moment balance moves it along x: the
same balance, another direction. The first two are solved together (scipy.optimize.root on the
two force balances of studies/trim.py), the third in closed form after them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import root

from flapdyn.aero.registry import as_load_model
from flapdyn.errors import InputError
from flapdyn.studies.trim import BALANCE_TOL, balance_residual, mean_loads

# seed 002 Table 2 (tuned kinematics) for the comparison: frequency [Hz], feathering centre [deg]
SEED_TABLE_2 = {"agrius_full": {"frequency_hz": 44.00, "feathering_deg": 11.86},
                "agrius_forewing": {"frequency_hz": 45.70, "feathering_deg": 10.66}}


@dataclass(frozen=True)
class KinematicTrim:
    """Outcome of seed 002's kinematic trim (Table 2).

    Attributes
    ----------
    flyer : Flyer
        The trimmed flyer.
    model : LoadModel
        Its load model.
    feathering_deg : float
        Solved feathering centre [deg] (sets mean F_X).
    frequency_hz : float
        Solved flapping frequency [Hz] (sets mean F_Z).
    hinge_offset_m : float
        Solved hinge offset x_h [m] (the CoM shift that sets mean T_Y).
    initial : dict
        The values before the trim.
    residual : tuple of float
        (forward force / W, (W - up) / W, M / (W R)) [-] after the trim, re-evaluated by the model.
    success : bool
        Whether the three balances hold.
    reason : str
        Why not, in plain words ("" on success).

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Sec. 2.3, Table 2.
    """

    flyer: object
    model: object
    feathering_deg: float
    frequency_hz: float
    hinge_offset_m: float
    initial: dict
    residual: tuple
    success: bool
    reason: str = ""

    def as_dict(self) -> dict:
        return {"feathering_deg": self.feathering_deg, "frequency_hz": self.frequency_hz,
                "hinge_offset_mm": 1e3 * self.hinge_offset_m, "initial": self.initial,
                "residual": list(self.residual), "success": self.success, "reason": self.reason}


def feathering_centre(flyer) -> float:
    """The feathering centre of a flyer's pitch law.

    Parameters
    ----------
    flyer : Flyer
        The flyer.

    Returns
    -------
    float
        The Fourier pitch law's mean, or for the piecewise law the mean of alpha_d and pi - alpha_u
        (the chord angle at mid-downstroke and mid-upstroke) [rad].

    Raises
    ------
    InputError
        For another pitch law.
    """
    pitch = flyer.kinematics.pitch
    if hasattr(pitch, "mean"):
        return pitch.mean
    if hasattr(pitch, "downstroke"):
        return 0.5 * (pitch.downstroke + math.pi - pitch.upstroke)
    raise InputError("kinematics.pitch.law", type(pitch).__name__, "the kinematic trim needs a Fourier or piecewise "
                     "pitch law")


def with_feathering(flyer, centre: float):
    """The flyer with its feathering centre moved, the pitch law's shape kept.

    Parameters
    ----------
    flyer : Flyer
        The flyer.
    centre : float
        New feathering centre [rad].

    Returns
    -------
    Flyer
        The new flyer.

    Raises
    ------
    InputError
        For a pitch law other than Fourier or piecewise.
    """
    k = flyer.kinematics
    pitch = k.pitch
    turn = centre - feathering_centre(flyer)
    if hasattr(pitch, "mean"):
        pitch = replace(pitch, mean=pitch.mean + turn)
    else:
        pitch = replace(pitch, downstroke=pitch.downstroke + turn, upstroke=pitch.upstroke - turn)
    return flyer.replace(kinematics=replace(k, pitch=pitch))


def kinematic_trim(subject) -> KinematicTrim:
    """Seed 002's trim of a hovering flyer (module docstring) with its load model.

    Mean F_X by the feathering centre, mean F_Z by the frequency, mean T_Y by the centre of mass
    (the hinge offset).

    Parameters
    ----------
    subject : LoadModel or Flyer
        A load model, or a flyer (its file's model).

    Returns
    -------
    KinematicTrim
        The trimmed flyer and model, the solved values and the residual.

    Raises
    ------
    InputError
        For forward flight or a pitch law other than Fourier or piecewise.

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Sec. 2.3, Table 2.
    """
    model = as_load_model(subject)
    flyer = model.flyer
    if not flyer.flight.hover:
        raise InputError("flight.speed", flyer.flight.speed, "the kinematic trim of seed 002 is a hover trim")
    initial = {"feathering_deg": math.degrees(feathering_centre(flyer)), "frequency_hz": flyer.kinematics.frequency,
               "hinge_offset_mm": 1e3 * flyer.body.hinge_offset}
    c0, f0 = feathering_centre(flyer), flyer.kinematics.frequency

    def trial(x):
        centre, freq = c0 + x[0], f0 * math.exp(x[1])          # log frequency: always positive
        new = with_feathering(flyer, centre)
        return model.for_flyer(new.replace(kinematics=replace(new.kinematics, frequency=freq)))

    def forces(x):
        m = trial(x)
        return np.array(balance_residual(m.flyer, mean_loads(m))[:2])

    sol = root(forces, np.zeros(2), method="hybr", options={"xtol": 1e-12})
    m = trial(sol.x)
    X, Z, M = mean_loads(m)
    dx = M / Z                                                   # M - dx Z = 0
    body = replace(m.flyer.body, hinge_offset=m.flyer.body.hinge_offset + dx)
    m = m.for_flyer(m.flyer.replace(body=body))
    res = balance_residual(m.flyer, mean_loads(m))
    worst = max(abs(r) for r in res)
    ok = worst < BALANCE_TOL                 # hybr may stop short of xtol with the balances already met
    reason = "" if ok else f"the balances stopped at a residual of {worst:.2e} ({' '.join(sol.message.split())})"
    return KinematicTrim(m.flyer, m, math.degrees(feathering_centre(m.flyer)), m.flyer.kinematics.frequency,
                         m.flyer.body.hinge_offset, initial, tuple(float(r) for r in res), ok, reason)


def trimmed_file_values(values: dict, kt: KinematicTrim) -> dict:
    """Flat dotted flyer-file values with the kinematic trim written in.

    Frequency, hinge offset and the pitch law's centre (Fourier: its mean; piecewise: both angles
    of attack).

    Parameters
    ----------
    values : dict
        Flat dotted flyer-file values.
    kt : KinematicTrim
        The trim.

    Returns
    -------
    dict
        The values of the trimmed flyer's file.
    """
    pitch = kt.flyer.kinematics.pitch
    out = {**values, "kinematics.frequency": kt.frequency_hz, "body.hinge_offset": kt.hinge_offset_m}
    if hasattr(pitch, "mean"):
        out["kinematics.pitch.mean_deg"] = kt.feathering_deg
    else:
        out["kinematics.pitch.downstroke_deg"] = math.degrees(pitch.downstroke)
        out["kinematics.pitch.upstroke_deg"] = math.degrees(pitch.upstroke)
    return out
