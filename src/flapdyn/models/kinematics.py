"""Wing kinematics in the stroke plane: stroke angle phi(t), wing pitch eta(t) and, optionally,
elevation theta(t) out of the stroke plane.

Conventions (DESIGN.md): phi is positive forward; the downstroke is the half-stroke with
phi' > 0. eta is the chord angle measured from the downstroke direction, nose up; on the
upstroke the wing is flipped, eta = pi - alpha_u (seed 000 eq. 3).

Elevation (deviation) theta: the span axis's angle out of the stroke plane, positive toward the
stroke plane's upper normal n_up (the dorsal, lift side in hover). In the stroke-plane frame
(e_s the downstroke direction at mid-stroke, y out along the right wing, n_up) the span axis is
e_r = cos(theta) (sin(phi) e_s + cos(phi) y) + sin(theta) n_up, so phi is the azimuth about n_up
and theta the elevation of a point on a sphere about the hinge; eta turns the chord about e_r
from e_t = de_r/dphi / |de_r/dphi| (the local stroke direction) toward e_theta = de_r/dtheta.
An absent elevation (``Kinematics.elevation = None``, the default) is theta = 0 exactly, and the
load models then run their stroke-plane code unchanged. Seed 002 (Sec. 2.1, Fig. 3) gives its
hawkmoth's three angles -- positional, feathering, elevation -- as third-order Fourier series.

Stroke: phi(t) = phi0 + Phi * s(2 pi f t + psi) with a unit shape s of half peak-to-peak 1.
Sun et al. (2007) use phi0 - Phi cos(2 pi f t), i.e. the harmonic shape with psi = pi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from scipy.optimize import brentq

from flapdyn.errors import InputError
from flapdyn.models.flyer_schema import check_field, check_item
from flapdyn.numerics.quadrature import gauss_legendre

TWO_PI = 2.0 * math.pi


class KinematicState(NamedTuple):
    """Wing angles and their time derivatives at the requested times.

    The second derivatives are filled only when asked for (``Kinematics.evaluate(t, order=2)``),
    else None. The elevation theta, theta' (and theta'' at order 2) are None when the kinematics
    have no elevation (module docstring). All arrays have the shape of ``t``.

    Parameters
    ----------
    phi, dphi : numpy.ndarray
        Stroke angle phi [rad] and rate phi' [rad/s].
    eta, deta : numpy.ndarray
        Wing pitch eta [rad] (flipped convention on the upstroke) and rate eta' [rad/s].
    ddphi, ddeta : numpy.ndarray or None
        phi'' and eta'' [rad/s^2] (order 2 only).
    theta, dtheta, ddtheta : numpy.ndarray or None
        Elevation theta [rad], theta' [rad/s] and theta'' [rad/s^2] (None without elevation;
        theta'' only at order 2).
    """

    phi: np.ndarray
    dphi: np.ndarray
    eta: np.ndarray
    deta: np.ndarray
    ddphi: np.ndarray | None = None
    ddeta: np.ndarray | None = None
    theta: np.ndarray | None = None
    dtheta: np.ndarray | None = None
    ddtheta: np.ndarray | None = None


def with_zero_elevation(ks: KinematicState) -> KinematicState:
    """The state with theta = theta' = 0 (and theta'' = 0 where ddphi is given) if it has no elevation.

    A batch that mixes flyers with and without elevation then evaluates them all on the
    elevation path.

    Parameters
    ----------
    ks : KinematicState
        Evaluated kinematics.

    Returns
    -------
    KinematicState
        ``ks`` itself if it has an elevation, else a copy with zero elevation arrays.
    """
    if ks.theta is not None:
        return ks
    zero = np.zeros_like(ks.phi)
    return ks._replace(theta=zero, dtheta=zero, ddtheta=None if ks.ddphi is None else zero)


def require_no_elevation(kinematics: "Kinematics", what: str) -> None:
    """Refuse kinematics with an elevation for a method that assumes the wing stays in the stroke plane.

    Parameters
    ----------
    kinematics : Kinematics
        The flyer's kinematics.
    what : str
        The method, as the error message names it.

    Raises
    ------
    InputError
        Naming ``kinematics.elevation`` if ``kinematics.elevation`` is not None.
    """
    if kinematics.elevation is not None:
        raise InputError("kinematics.elevation", kinematics.elevation.describe(),
                         f"{what}: the wing must stay in the stroke plane (no elevation); remove the "
                         "[kinematics.elevation] table (or set it to zero), or use a blade-element load model "
                         "(quasi_steady, unsteady), which includes it")


def _check_stroke(amplitude: float, offset: float, phase: float) -> None:
    """The flyer-file schema's ranges (models/flyer_schema.py), in degrees."""
    for key, angle in (("kinematics.stroke.amplitude_deg", amplitude), ("kinematics.stroke.offset_deg", offset),
                       ("kinematics.stroke.phase_deg", phase)):
        check_field(key, _degrees(angle))


def _degrees(x):
    return math.degrees(x) if _is_num(x) else x


def _is_num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


@dataclass(frozen=True)
class StrokeLaw:
    """Base stroke law phi(t) = phi0 + Phi s(2 pi f t + psi) with a unit shape s.

    Attributes
    ----------
    amplitude : float
        Stroke amplitude Phi [rad] (half the peak-to-peak stroke).
    offset : float
        Mean stroke angle phi0 [rad]; default 0.
    phase : float
        Phase psi [rad]; default 0.

    Raises
    ------
    InputError
        If an angle lies outside the flyer-file schema's range (checked in degrees).
    """

    amplitude: float
    offset: float = 0.0
    phase: float = 0.0
    waveform = "stroke"

    def __post_init__(self):
        _check_stroke(self.amplitude, self.offset, self.phase)

    def shape(self, tau):
        """Unit shape s(tau) and ds/dtau."""
        raise NotImplementedError

    def curvature(self, tau):
        """d^2 s / dtau^2 of the unit shape."""
        raise NotImplementedError

    def shape_reversals(self) -> list[tuple[float, str]]:
        """Phases tau in [0, 2 pi) where the stroke reverses: 'front' ends a downstroke, 'back' an upstroke."""
        return [(0.0, "front"), (math.pi, "back")]

    def angle(self, t, frequency: float):
        """phi(t) [rad] and phi'(t) [rad/s]."""
        tau = TWO_PI * frequency * np.asarray(t, dtype=float) + self.phase
        s, ds = self.shape(tau)
        return self.offset + self.amplitude * s, self.amplitude * TWO_PI * frequency * ds

    def acceleration(self, t, frequency: float):
        """phi''(t) [rad/s^2]."""
        tau = TWO_PI * frequency * np.asarray(t, dtype=float) + self.phase
        return self.amplitude * (TWO_PI * frequency) ** 2 * self.curvature(tau)

    def with_amplitude(self, amplitude: float) -> "StrokeLaw":
        """A copy with amplitude Phi = ``amplitude`` [rad]."""
        return replace(self, amplitude=amplitude)

    def with_offset(self, offset: float) -> "StrokeLaw":
        """A copy with offset phi0 = ``offset`` [rad]."""
        return replace(self, offset=offset)

    def describe(self) -> str:
        """One line: waveform, amplitude and offset [deg]."""
        return (f"{self.waveform}, amplitude {math.degrees(self.amplitude):.4g} deg, "
                f"offset {math.degrees(self.offset):.4g} deg")


@dataclass(frozen=True)
class HarmonicStroke(StrokeLaw):
    """Harmonic stroke phi = phi0 + Phi cos(2 pi f t + psi).

    Attributes
    ----------
    amplitude : float
        Stroke amplitude Phi [rad].
    offset : float
        Mean stroke angle phi0 [rad]; default 0.
    phase : float
        Phase psi [rad]; default 0 (Sun et al. 2007's phi0 - Phi cos(2 pi f t) is psi = pi).
    """

    waveform = "harmonic"

    def shape(self, tau):
        return np.cos(tau), -np.sin(tau)

    def curvature(self, tau):
        return -np.cos(tau)


@dataclass(frozen=True)
class TriangularStroke(StrokeLaw):
    """Triangle-wave stroke with constant |phi'| = 4 Phi f and peak phi0 + Phi at 2 pi f t + psi = 0.

    Attributes
    ----------
    amplitude : float
        Stroke amplitude Phi [rad].
    offset : float
        Mean stroke angle phi0 [rad]; default 0.
    phase : float
        Phase psi [rad]; default 0.
    """

    waveform = "triangular"

    def shape(self, tau):
        c = np.cos(tau)
        s = (2.0 / math.pi) * np.arcsin(np.clip(c, -1.0, 1.0))
        ds = -(2.0 / math.pi) * np.sign(np.sin(tau))
        return s, ds

    def curvature(self, tau):
        """Zero between reversals; the impulses at the reversals are left out (the load models
        that need phi'' refuse this stroke)."""
        return np.zeros_like(tau)


@dataclass(frozen=True)
class FourierStroke(StrokeLaw):
    """Fourier-series stroke phi = phi0 + Phi s(tau), s = sum_k (a_k cos k tau + b_k sin k tau).

    The shape is normalized so that (max s - min s) / 2 = 1. Build it with
    :meth:`FourierStroke.from_series`.

    Attributes
    ----------
    amplitude : float
        Half the peak-to-peak stroke Phi [rad].
    offset : float
        Mean stroke angle phi0 [rad].
    phase : float
        Phase psi [rad] of tau = 2 pi f t + psi.
    cos_coeffs, sin_coeffs : tuple of float
        Normalized coefficients a_k, b_k [-] of harmonics k = 1, 2, ....
    """

    cos_coeffs: tuple[float, ...] = (1.0,)
    sin_coeffs: tuple[float, ...] = ()
    waveform = "fourier"

    @classmethod
    def from_series(cls, cos_deg, sin_deg, offset_deg=0.0, phase_deg=0.0) -> "FourierStroke":
        """Build the stroke from series coefficients of phi - phi0 in degrees.

        Parameters
        ----------
        cos_deg, sin_deg : sequence of float
            Cosine and sine coefficients [deg] of harmonics k = 1, 2, ....
        offset_deg : float
            Mean stroke angle phi0 [deg].
        phase_deg : float
            Phase psi [deg].

        Returns
        -------
        FourierStroke
            The normalized law (amplitude = half the peak-to-peak of the series [rad]).

        Raises
        ------
        InputError
            If a coefficient is out of range or all coefficients are zero.
        """
        a = [check_item("kinematics.stroke.cos_deg", i, v) for i, v in enumerate(cos_deg)]
        b = [check_item("kinematics.stroke.sin_deg", i, v) for i, v in enumerate(sin_deg)]
        if not any(a) and not any(b):
            raise InputError("kinematics.stroke.cos_deg", list(cos_deg), "a Fourier stroke needs a nonzero harmonic")
        tau = np.linspace(0, TWO_PI, 4097)
        raw = _fourier(tau, a, b)[0]
        half = 0.5 * (raw.max() - raw.min())
        amp = math.radians(half)
        return cls(amplitude=amp, offset=math.radians(offset_deg), phase=math.radians(phase_deg),
                   cos_coeffs=tuple(x / half for x in a), sin_coeffs=tuple(x / half for x in b))

    def shape(self, tau):
        return _fourier(tau, self.cos_coeffs, self.sin_coeffs)

    def curvature(self, tau):
        return _fourier_curvature(tau, self.cos_coeffs, self.sin_coeffs)

    def shape_reversals(self):
        return list(_fourier_reversals(self.cos_coeffs, self.sin_coeffs))


@lru_cache(maxsize=64)
def _fourier_reversals(a: tuple, b: tuple) -> tuple:
    """Zeros of ds/dtau of a Fourier shape in [0, 2 pi), with their kind (cached: evaluate() asks
    for them on every call)."""
    tau = np.linspace(0.0, TWO_PI, 2049)
    ds = _fourier(tau, a, b)[1]
    out = []
    for i in range(len(tau) - 1):
        if ds[i] == 0.0 or ds[i] * ds[i + 1] < 0:
            root = tau[i] if ds[i] == 0.0 else brentq(lambda x: float(_fourier(x, a, b)[1]), tau[i], tau[i + 1])
            out.append((float(root % TWO_PI), "front" if ds[i] > 0 or ds[i + 1] < 0 else "back"))
    return tuple(sorted(set(out)))


def _fourier(tau, a, b):
    tau = np.asarray(tau, dtype=float)
    s = np.zeros_like(tau)
    ds = np.zeros_like(tau)
    for k, ak in enumerate(a, start=1):
        s = s + ak * np.cos(k * tau)
        ds = ds - k * ak * np.sin(k * tau)
    for k, bk in enumerate(b, start=1):
        s = s + bk * np.sin(k * tau)
        ds = ds + k * bk * np.cos(k * tau)
    return s, ds


def _fourier_curvature(tau, a, b):
    """d^2/dtau^2 of sum_k (a_k cos k tau + b_k sin k tau)."""
    tau = np.asarray(tau, dtype=float)
    dds = np.zeros_like(tau)
    for k, ak in enumerate(a, start=1):
        dds = dds - k * k * ak * np.cos(k * tau)
    for k, bk in enumerate(b, start=1):
        dds = dds - k * k * bk * np.sin(k * tau)
    return dds


@dataclass(frozen=True)
class PitchLaw:
    """Base wing-pitch law."""

    def angle(self, t, frequency: float, reversals: list[tuple[float, str]]):
        """eta(t) [rad] and eta'(t) [rad/s]."""
        raise NotImplementedError

    def acceleration(self, t, frequency: float, reversals: list[tuple[float, str]]):
        """eta''(t) [rad/s^2]."""
        raise NotImplementedError

    def timing(self) -> tuple:
        """What sets this law's breakpoints (with the frequency and the stroke): laws with the same
        timing share them. The default, the law itself, is always safe."""
        return (self,)


@dataclass(frozen=True)
class PiecewisePitch(PitchLaw):
    """Constant angle of attack per half-stroke joined by rotation phases at the reversals.

    Rotation phases last rotation_fraction * T and are centred on each stroke reversal. During a
    rotation starting at t_r: eta = eta_before + d_eta [tau - sin(2 pi tau) / (2 pi)],
    tau = (t - t_r) / dt_r (Sun et al. 2007, as written in seed 000); d_eta takes the wing from
    alpha_d to pi - alpha_u at the front reversal and back at the rear one. So
    eta' = d_eta / dt_r (1 - cos 2 pi tau) and eta'' = d_eta / dt_r^2 2 pi sin(2 pi tau) inside a
    rotation, both zero outside (eta'' jumps at the rotation edges; eta' is continuous).
    rotation_fraction = 0 gives the piecewise-constant pitch of seed 000 Sec. IV (eta' = 0).

    Attributes
    ----------
    downstroke : float
        Downstroke angle of attack alpha_d [rad].
    upstroke : float
        Upstroke angle of attack alpha_u [rad] (eta = pi - alpha_u there).
    rotation_fraction : float
        Duration of each rotation as a fraction of the period T [-]; default 0 (instantaneous flip).

    Raises
    ------
    InputError
        If a value lies outside the flyer-file schema's range; when evaluated, if the stroke does not
        reverse exactly twice per cycle.

    References
    ----------
    .. [1] Taha, H. E., Hajj, M. R. & Nayfeh, A. H. (2014). Longitudinal flight dynamics of
       hovering MAVs/insects. J. Guid. Control Dyn. 37(3), 970-978.
    """

    downstroke: float
    upstroke: float
    rotation_fraction: float = 0.0

    def __post_init__(self):
        check_field("kinematics.pitch.downstroke_deg", _degrees(self.downstroke))
        check_field("kinematics.pitch.upstroke_deg", _degrees(self.upstroke))
        check_field("kinematics.pitch.rotation_fraction", self.rotation_fraction)

    @property
    def symmetric(self) -> bool:
        """True when alpha_d equals alpha_u."""
        return abs(self.downstroke - self.upstroke) < 1e-15

    def _reversal_times(self, reversals) -> tuple[float, float]:
        if len(reversals) != 2:
            raise InputError("kinematics.stroke", f"{len(reversals)} reversals per cycle",
                             "a piecewise pitch law needs exactly one downstroke and one upstroke per cycle")
        t_front, t_back = [tr for tr, _ in sorted(reversals, key=lambda x: x[1] != "front")]
        return t_front, t_back

    def angle(self, t, frequency, reversals):
        t_front, t_back = self._reversal_times(reversals)
        period = 1.0 / frequency
        t = np.asarray(t, dtype=float) % period
        eta_d, eta_u = self.downstroke, math.pi - self.upstroke
        # downstroke runs from t_back to t_front (mod T)
        in_down = ((t - t_back) % period) < ((t_front - t_back) % period)
        eta = np.where(in_down, eta_d, eta_u)
        deta = np.zeros_like(t)
        dt_r = self.rotation_fraction * period
        if dt_r > 0:
            for t_rev, before, after in ((t_front, eta_d, eta_u), (t_back, eta_u, eta_d)):
                start = t_rev - 0.5 * dt_r
                local = ((t - start) % period) / dt_r
                inside = local < 1.0
                d_eta = after - before
                eta = np.where(inside, before + d_eta * (local - np.sin(TWO_PI * local) / TWO_PI), eta)
                deta = np.where(inside, d_eta / dt_r * (1.0 - np.cos(TWO_PI * local)), deta)
        return eta, deta

    def acceleration(self, t, frequency, reversals):
        t_front, t_back = self._reversal_times(reversals)
        period = 1.0 / frequency
        t = np.asarray(t, dtype=float) % period
        eta_d, eta_u = self.downstroke, math.pi - self.upstroke
        ddeta = np.zeros_like(t)
        dt_r = self.rotation_fraction * period
        if dt_r > 0:
            for t_rev, d_eta in ((t_front, eta_u - eta_d), (t_back, eta_d - eta_u)):
                local = ((t - (t_rev - 0.5 * dt_r)) % period) / dt_r
                ddeta = np.where(local < 1.0, d_eta / dt_r**2 * TWO_PI * np.sin(TWO_PI * local), ddeta)
        return ddeta

    def timing(self) -> tuple:
        """The angles do not move the rotation phases (a subclass that moves them must override this)."""
        return (self.rotation_fraction,)

    def breakpoints(self, frequency, reversals) -> list[float]:
        """Rotation start and end times in [0, T) [s] (none without rotation phases)."""
        period = 1.0 / frequency
        dt_r = self.rotation_fraction * period
        if dt_r == 0:
            return []
        return [(tr + s * 0.5 * dt_r) % period for tr, _ in reversals for s in (-1.0, 1.0)]

    def describe(self) -> str:
        """One line: alpha_d, alpha_u [deg] and the rotation fraction."""
        text = (f"piecewise, alpha_d {math.degrees(self.downstroke):.4g} deg, "
                f"alpha_u {math.degrees(self.upstroke):.4g} deg")
        if self.rotation_fraction:
            text += f", rotation {self.rotation_fraction:g} T"
        return text


@dataclass(frozen=True)
class FourierPitch(PitchLaw):
    """Fourier-series wing pitch eta(t) = eta0 + sum_k (a_k cos k tau + b_k sin k tau).

    tau = 2 pi f t + psi; the flipped convention holds (eta > 90 deg on the upstroke).

    Attributes
    ----------
    mean : float
        Mean pitch eta0 [rad].
    cos_coeffs, sin_coeffs : tuple of float
        Coefficients a_k, b_k [rad] of harmonics k = 1, 2, ....
    phase : float
        Phase psi [rad]; default 0.

    Raises
    ------
    InputError
        If a value lies outside the flyer-file schema's range (checked in degrees).
    """

    mean: float
    cos_coeffs: tuple[float, ...] = ()
    sin_coeffs: tuple[float, ...] = ()
    phase: float = 0.0

    def __post_init__(self):
        check_field("kinematics.pitch.mean_deg", _degrees(self.mean))
        check_field("kinematics.pitch.phase_deg", _degrees(self.phase))
        for name, coeffs in (("cos_deg", self.cos_coeffs), ("sin_deg", self.sin_coeffs)):
            for i, c in enumerate(coeffs):
                check_item(f"kinematics.pitch.{name}", i, _degrees(c))

    def angle(self, t, frequency, reversals):
        tau = TWO_PI * frequency * np.asarray(t, dtype=float) + self.phase
        s, ds = _fourier(tau, self.cos_coeffs, self.sin_coeffs)
        return self.mean + s, TWO_PI * frequency * ds

    def acceleration(self, t, frequency, reversals):
        tau = TWO_PI * frequency * np.asarray(t, dtype=float) + self.phase
        return (TWO_PI * frequency) ** 2 * _fourier_curvature(tau, self.cos_coeffs, self.sin_coeffs)

    def timing(self) -> tuple:
        return ()

    def breakpoints(self, frequency, reversals):
        """None: a Fourier pitch law is smooth (empty list)."""
        return []

    def describe(self) -> str:
        """One line: mean pitch [deg] and the number of harmonics."""
        return f"Fourier, mean {math.degrees(self.mean):.4g} deg, {max(len(self.cos_coeffs), len(self.sin_coeffs))} harmonics"


@dataclass(frozen=True)
class FourierElevation:
    """Fourier-series elevation theta(t) = theta0 + sum_k (a_k cos k tau + b_k sin k tau).

    tau = 2 pi f t + psi [rad]. The elevation is out of the stroke plane, positive toward its upper
    normal (module docstring); a second harmonic traces a figure of eight in (phi, theta). Build it
    from a flyer file's [kinematics.elevation] table (models/species.py) or directly, in radians.
    Seed 002 (Sec. 2.1, Fig. 3) gives its hawkmoth's elevation this way.

    Attributes
    ----------
    mean : float
        Mean elevation theta0 [rad]; default 0.
    cos_coeffs, sin_coeffs : tuple of float
        Coefficients a_k, b_k [rad] of harmonics k = 1, 2, ....
    phase : float
        Phase psi [rad]; default 0.

    Raises
    ------
    InputError
        If a value lies outside the flyer-file schema's range (checked in degrees).

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
    """

    mean: float = 0.0
    cos_coeffs: tuple[float, ...] = ()
    sin_coeffs: tuple[float, ...] = ()
    phase: float = 0.0

    def __post_init__(self):
        check_field("kinematics.elevation.mean_deg", _degrees(self.mean))
        check_field("kinematics.elevation.phase_deg", _degrees(self.phase))
        for name, coeffs in (("cos_deg", self.cos_coeffs), ("sin_deg", self.sin_coeffs)):
            for i, c in enumerate(coeffs):
                check_item(f"kinematics.elevation.{name}", i, _degrees(c))

    def _tau(self, t, frequency):
        return TWO_PI * frequency * np.asarray(t, dtype=float) + self.phase

    def angle(self, t, frequency: float):
        """theta(t) [rad] and theta'(t) [rad/s]."""
        s, ds = _fourier(self._tau(t, frequency), self.cos_coeffs, self.sin_coeffs)
        return self.mean + s, TWO_PI * frequency * ds

    def acceleration(self, t, frequency: float):
        """theta''(t) [rad/s^2]."""
        return (TWO_PI * frequency) ** 2 * _fourier_curvature(self._tau(t, frequency), self.cos_coeffs, self.sin_coeffs)

    def describe(self) -> str:
        """One line: mean elevation [deg] and the number of harmonics."""
        return (f"Fourier, mean {math.degrees(self.mean):.4g} deg, "
                f"{max(len(self.cos_coeffs), len(self.sin_coeffs))} harmonics")


_TIMING: dict = {}           # breakpoints and cycle quadratures by timing (Kinematics.breakpoints)
_TIMING_SIZE = 4096


def _remember(key, value) -> None:
    """Keep a read-only value in _TIMING (oldest entries dropped past _TIMING_SIZE)."""
    for a in (value if isinstance(value, tuple) else (value,)):
        a.flags.writeable = False
    if len(_TIMING) >= _TIMING_SIZE:
        _TIMING.pop(next(iter(_TIMING)))
    _TIMING[key] = value


@dataclass(frozen=True)
class Kinematics:
    """Flapping frequency, stroke law, pitch law and (optionally) elevation law.

    The angles are in the stroke plane, which the flight condition tilts (models/flight.py).

    Attributes
    ----------
    frequency : float
        Flapping frequency f [Hz].
    stroke : StrokeLaw
        Stroke angle law phi(t) [rad].
    pitch : PitchLaw
        Wing pitch law eta(t) [rad].
    elevation : FourierElevation or None
        Elevation law theta(t) [rad]; default None (the wing stays in the stroke plane).

    Raises
    ------
    InputError
        If the frequency lies outside the flyer-file schema's range.
    """

    frequency: float
    stroke: StrokeLaw
    pitch: PitchLaw
    elevation: FourierElevation | None = None

    def __post_init__(self):
        check_field("kinematics.frequency", self.frequency)   # range and physical limit: flyer_schema

    @property
    def period(self) -> float:
        """Flapping period T = 1/f [s]."""
        return 1.0 / self.frequency

    def reversals(self) -> list[tuple[float, str]]:
        """Stroke reversal times in [0, T) [s] with their kind ('front' ends the downstroke)."""
        w = TWO_PI * self.frequency
        return sorted((((tau - self.stroke.phase) / w) % self.period, kind)
                      for tau, kind in self.stroke.shape_reversals())

    def evaluate(self, t, order: int = 1) -> KinematicState:
        """Angles and rates at times t; with order=2 also the second derivatives.

        The impulses of a triangular stroke's reversals and of instantaneous flips (rotation_fraction
        0) are not represented: their second derivatives are zero in between.

        Parameters
        ----------
        t : array_like
            Times [s].
        order : int
            1 (angles [rad] and rates [rad/s]) or 2 (also phi'', eta'', theta'' [rad/s^2]).

        Returns
        -------
        KinematicState
            The evaluated state, arrays of the shape of ``t``.

        Raises
        ------
        ValueError
            If ``order`` is not 1 or 2.
        InputError
            If a piecewise pitch law meets a stroke without exactly two reversals per cycle.
        """
        phi, dphi = self.stroke.angle(t, self.frequency)
        eta, deta = self.pitch.angle(t, self.frequency, self.reversals())
        if order not in (1, 2):
            raise ValueError(f"kinematics order {order!r}: 1 (angles and rates) or 2 (and accelerations)")
        second = {}
        if order == 2:
            second = {"ddphi": self.stroke.acceleration(t, self.frequency),
                      "ddeta": self.pitch.acceleration(t, self.frequency, self.reversals())}
        if self.elevation is None:
            return KinematicState(phi, dphi, eta, deta, **second)
        theta, dtheta = self.elevation.angle(t, self.frequency)
        if order == 2:
            second["ddtheta"] = self.elevation.acceleration(t, self.frequency)
        return KinematicState(phi, dphi, eta, deta, theta=theta, dtheta=dtheta, **second)

    def breakpoints(self) -> np.ndarray:
        """Times in [0, T) where the kinematics are not smooth (reversals, rotation edges); a
        read-only array, shared by kinematics with the same timing (a trim changes the angles of
        attack but not the breakpoints, and asks for them at every trial)."""
        key = ("breakpoints", self.frequency, self.stroke, type(self.pitch), self.pitch.timing())
        if key not in _TIMING:
            rev = self.reversals()
            pts = [tr for tr, _ in rev] + list(self.pitch.breakpoints(self.frequency, rev))
            rounded = np.round(np.asarray(pts, dtype=float) % self.period, 15).tolist()
            _remember(key, np.array(sorted(set(rounded)), dtype=float))     # np.unique, without its cost on few points
        return _TIMING[key]

    def cycle_quadrature(self, nodes_per_segment: int = 24) -> tuple[np.ndarray, np.ndarray]:
        """Gauss-Legendre nodes over one period, split at the breakpoints.

        Parameters
        ----------
        nodes_per_segment : int
            Gauss nodes between consecutive breakpoints.

        Returns
        -------
        t : numpy.ndarray
            Nodes in one period [s] (read-only).
        w : numpy.ndarray
            Weights [-] that sum to 1, so ``sum(w * f(t))`` is the cycle mean of f.
        """
        key = ("quadrature", self.frequency, self.stroke, type(self.pitch), self.pitch.timing(), nodes_per_segment)
        if key not in _TIMING:
            edges = self.breakpoints()
            edges = np.concatenate([edges, [edges[0] + self.period]]) if edges.size else np.array([0.0, self.period])
            s, w = gauss_legendre(nodes_per_segment)
            a, b = edges[:-1, None], edges[1:, None]
            t = (a + (b - a) * 0.5 * (s + 1.0)).ravel()
            wt = ((b - a) * 0.5 * w).ravel() / self.period
            _remember(key, (t, wt))
        return _TIMING[key]

    def replace(self, **changes) -> "Kinematics":
        """A copy with the given fields replaced (``dataclasses.replace``)."""
        return replace(self, **changes)

    def describe(self) -> str:
        """One line: frequency [Hz] and the stroke, pitch and elevation laws."""
        text = f"f {self.frequency:.4g} Hz; stroke {self.stroke.describe()}; pitch {self.pitch.describe()}"
        return text if self.elevation is None else f"{text}; elevation {self.elevation.describe()}"
