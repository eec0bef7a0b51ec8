"""A flyer: wing, body, kinematics, air, flight condition and the load model its file names, plus
where its numbers come from."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from flapdyn.errors import InputError
from flapdyn.models.body import Body
from flapdyn.models.flight import FlightCondition
from flapdyn.models.flyer_schema import check_field, check_pitch_inertia
from flapdyn.models.kinematics import Kinematics
from flapdyn.models.wing import Wing


@dataclass(frozen=True)
class Environment:
    """The air and gravity a flyer flies in.

    Attributes
    ----------
    air_density : float
        Air density rho [kg/m^3]; default 1.225 (sea-level standard air).
    gravity : float
        Gravitational acceleration g [m/s^2]; default 9.81.

    Raises
    ------
    InputError
        If a value lies outside the flyer-file schema's range (models/flyer_schema.py).
    """

    air_density: float = 1.225
    gravity: float = 9.81

    def __post_init__(self):
        check_field("environment.air_density", self.air_density)
        check_field("environment.gravity", self.gravity)


@dataclass(frozen=True)
class AeroSetup:
    """Which load model a flyer's file names and the parameters it gives for load models.

    This is plain data: the aero layer validates the parameters when it builds a model
    (:func:`flapdyn.aero.registry.load_model`).

    Attributes
    ----------
    model : str
        Name of the load model (``[aero] model`` in the flyer file); default ``"quasi_steady"``,
        the seed-000 quasi-steady model.
    parameters : dict
        Parameter tables (``[aero.<model>]``): model name -> parameter name -> value [SI].

    Raises
    ------
    InputError
        If ``model`` is not a non-empty string.
    """

    model: str = "quasi_steady"
    parameters: dict = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.model, str) or not self.model:
            raise InputError("aero.model", self.model, "must be the name of a load model (flapdyn loads)")

    def with_parameters(self, model: str, values: dict) -> "AeroSetup":
        """A copy with ``values`` merged into the parameter table of ``model``.

        Parameters
        ----------
        model : str
            Load-model name whose table is updated (created if absent).
        values : dict
            Parameter name -> value [SI].

        Returns
        -------
        AeroSetup
            The new setup; this one is unchanged.
        """
        tables = {k: dict(v) for k, v in self.parameters.items()}
        tables.setdefault(model, {}).update(values)
        return replace(self, parameters=tables)


@dataclass(frozen=True)
class AnalysisDefaults:
    """How ``flapdyn analyze`` treats this flyer unless told otherwise.

    Attributes
    ----------
    trim : str
        Trim method: ``"sftc"`` (symmetric flapping, seed 000), ``"aftc"`` (asymmetric flapping)
        or ``"none"``; default ``"sftc"``.
    trim_for : tuple of str
        Variables the flyer's own trim method solves for; default ``("alpha",)``.
    """

    trim: str = "sftc"                 # 'sftc', 'aftc' or 'none'
    trim_for: tuple[str, ...] = ("alpha",)

    def variables(self, method: str) -> tuple[str, ...]:
        """The variables a ``method`` trim solves for by default.

        Parameters
        ----------
        method : str
            Trim method (``"sftc"``, ``"aftc"`` or ``"none"``).

        Returns
        -------
        tuple of str
            This flyer's ``trim_for`` when ``method`` is its own trim method, else the method's
            standard variables (``DEFAULT_TRIM_VARIABLES``).
        """
        return tuple(self.trim_for) if method == self.trim else DEFAULT_TRIM_VARIABLES[method]


# The variables each trim method solves for unless told otherwise: SFTC the pitch angle (seed 000),
# AFTC both half-stroke pitch angles and the stroke offset (seed 000, Taha et al. 2014, Sec. III.B).
DEFAULT_TRIM_VARIABLES = {"sftc": ("alpha",), "aftc": ("alpha_d", "alpha_u", "offset"), "none": ()}


@dataclass(frozen=True)
class Flyer:
    """Everything an analysis needs: wing, body, kinematics, air, flight condition and load model.

    Values are SI, angles in radians. Load a species or a user's TOML file with
    :func:`flapdyn.load_flyer` rather than building one by hand.

    Attributes
    ----------
    name : str
        Flyer name (the species file's name for bundled flyers).
    wing : Wing
        Planform of one wing.
    body : Body
        Mass, pitch inertia and hinge geometry.
    kinematics : Kinematics
        Flapping frequency and stroke, pitch and (optional) elevation laws.
    environment : Environment
        Air density [kg/m^3] and gravity [m/s^2].
    aero : AeroSetup
        The load model the file names and its parameters.
    defaults : AnalysisDefaults
        Default trim method and trim variables.
    description : str
        Free text.
    flight : FlightCondition
        Flight speed, climb, body and stroke-plane angles (hover by default).
    sources : dict
        Citation key -> reference text for the file's values (not compared for equality).

    Raises
    ------
    InputError
        If the pitch radius of gyration sqrt(I_y / m) is implausible against the wing length
        (flyer_schema.RADIUS_OF_GYRATION).
    """

    name: str
    wing: Wing
    body: Body
    kinematics: Kinematics
    environment: Environment = field(default_factory=Environment)
    aero: AeroSetup = field(default_factory=AeroSetup)
    defaults: AnalysisDefaults = field(default_factory=AnalysisDefaults)
    description: str = ""
    flight: FlightCondition = field(default_factory=FlightCondition)
    sources: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        """The pitch radius of gyration sqrt(I_y / m) against the wing length (a physical limit of
        the flyer-file schema, flyer_schema.RADIUS_OF_GYRATION)."""
        check_pitch_inertia(self.body.mass, self.body.pitch_inertia, self.wing.length)

    def replace(self, **changes) -> "Flyer":
        """A copy with the given fields replaced (``dataclasses.replace``).

        Parameters
        ----------
        **changes
            Field name -> new value.

        Returns
        -------
        Flyer
            The new flyer (validated again).
        """
        return replace(self, **changes)

    def with_pitch(self, pitch) -> "Flyer":
        """A copy with another pitch law (validated by its own checks). Neither the kinematics'
        check (the frequency) nor the flyer's (the pitch radius of gyration) looks at the pitch
        law, so both are copied without running them again: a trim's trials of the angle of attack
        make thousands of these.

        Parameters
        ----------
        pitch : PitchLaw
            The new pitch law.

        Returns
        -------
        Flyer
            The new flyer; ``replace(kinematics=replace(kinematics, pitch=pitch))`` gives an equal one.
        """
        kinematics = _copy_with(self.kinematics, pitch=pitch)
        return _copy_with(self, kinematics=kinematics)

    @property
    def weight(self) -> float:
        """m g [N]."""
        return self.body.mass * self.environment.gravity

    @property
    def lift_factor(self) -> float:
        """A = C_La / 2 of C_L = A sin 2 alpha (seed 000)."""
        return 0.5 * self.wing.lift_slope

    def k_factor(self, m: int, n: int) -> float:
        """K_mn = (1/2) rho A I_mn = (1/4) rho C_La I_mn [kg m^(m+n-2)] (seed 000; seed 001 M&M).

        Parameters
        ----------
        m, n : int
            Exponents of the wing's moment I_mn = integral of r^m c^n dr (``Wing.area_moment``).

        Returns
        -------
        float
            K_mn in SI units.
        """
        return 0.5 * self.environment.air_density * self.lift_factor * self.wing.area_moment(m, n)

    def reference_speed(self) -> float:
        """U_ref = mean wing speed at r2: 2 Phi_pp f r2 R = 4 Phi f r2_hat R [m/s] (Sun & Xiong 2005).

        Returns
        -------
        float
            Reference speed [m/s] (Phi = stroke amplitude [rad], f = frequency [Hz]).
        """
        return 4.0 * self.kinematics.stroke.amplitude * self.kinematics.frequency * self.wing.radius_of_moment(2) * self.wing.length

    def trim_state(self):
        """chi0 = (u0, w0, 0, theta0) [m/s, m/s, rad/s, rad]: the body state at trim.

        Returns
        -------
        numpy.ndarray
            Shape (4,), read-only, computed once per flyer (models/flight.py); zero at level hover.
        """
        cached = self.__dict__.get("_trim_state")
        if cached is None:
            import numpy as np

            u0, w0 = self.flight.body_velocity()
            cached = np.array([u0, w0, 0.0, self.flight.body_angle])
            cached.flags.writeable = False
            self.__dict__["_trim_state"] = cached
        return cached

    def summary(self) -> dict:
        """The flyer's numbers (SI, angles in degrees); ``elevation`` only when the kinematics have one."""
        w, b, k = self.wing, self.body, self.kinematics
        out = {
            "name": self.name,
            "wing_length_m": w.length,
            "wing_area_m2": w.area,
            "mean_chord_m": w.mean_chord,
            "aspect_ratio": w.aspect_ratio,
            "chord_law": w.chord_law.describe(),
            "lift_slope_per_rad": w.lift_slope,
            "mass_kg": b.mass,
            "pitch_inertia_kg_m2": b.pitch_inertia,
            "hinge_offset_m": b.hinge_offset,
            "hinge_chord_fraction": b.hinge_chord_fraction,
            "frequency_hz": k.frequency,
            "amplitude_deg": math.degrees(k.stroke.amplitude),
            "stroke_offset_deg": math.degrees(k.stroke.offset),
            "waveform": k.stroke.waveform,
            "pitch_law": k.pitch.describe(),
            "air_density": self.environment.air_density,
            "gravity": self.environment.gravity,
            "flight_speed_m_s": self.flight.speed,
            "climb_angle_deg": math.degrees(self.flight.climb_angle),
            "body_angle_deg": math.degrees(self.flight.body_angle),
            "stroke_plane_deg": math.degrees(self.flight.stroke_plane_angle),
        }
        if k.elevation is not None:
            out["elevation"] = k.elevation.describe()
        return out


def _copy_with(obj, **fields):
    """A shallow copy of a frozen dataclass with some fields set, without __init__ and its checks."""
    new = object.__new__(type(obj))
    new.__dict__.update(obj.__dict__)
    for name, value in fields.items():
        object.__setattr__(new, name, value)
    return new
