"""The 2-DOF pendulum test rig of seed 004 (Kiani thesis, Secs. 4.3-4.5) as cited data: a uniform
rod pinned at its top end, swinging by gamma from the bottom, carrying at its other end a body
pinned there and pitching by theta from the horizontal; the body's CG lies e_g behind the pin on
its axis, the drive's thrust line e_T above the pin. Loaded from a TOML file (data/rigs/) whose
values are ``{ value = ..., source = "key", note = "..." }`` tables; a value the thesis does not
give carries a note starting "estimate:" saying how it was chosen. SI units, except keys ending
in _deg.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from flapdyn.errors import InputError, require_number

GEOMETRY_FIELDS = {   # key: (lower bound, unit); all > 0 unless the bound says otherwise
    "body_mass": (0.0, "kg"), "rod_mass": (0.0, "kg"), "rod_length": (0.0, "m"), "cg_offset": (0.0, "m"),
    "thrust_offset": (0.0, "m"), "body_inertia": (0.0, "kg m^2"), "pivot_friction": (None, "N m s"),
    "pin_friction": (None, "N m s"), "gravity": (0.0, "m/s^2"), "thrust_inclination_deg": (-90.0, "deg"),
}
PROPELLER_FIELDS = {"disk_radius": "m", "station": "m"}
# the propeller replica's own mounting where it differs from the flapping rig's (seed 004 Figs 4.19-4.20:
# the propeller body sits on the arm in another orientation); absent keys take the [rig] values
PROPELLER_GEOMETRY = ("cg_offset", "thrust_offset", "thrust_inclination_deg", "body_inertia")
DRIVES = ("flapping", "propeller")


@dataclass(frozen=True)
class RigGeometry:
    """Masses, lengths and friction of the 2-DOF pendulum rig of seed 004 [SI].

    Attributes
    ----------
    body_mass : float
        m, body with its drive [kg].
    rod_mass : float
        m_rod, the uniform rod [kg].
    rod_length : float
        L, pivot to pin [m].
    cg_offset : float
        e_g, body CG behind the pin along the body axis [m].
    thrust_offset : float
        e_T, thrust line above the pin [m].
    thrust_inclination : float
        delta, thrust axis from the body axis, nose-up positive [rad].
    body_inertia : float
        I_b, body pitch inertia about its CG [kg m^2].
    pivot_friction : float
        c_gamma, viscous friction of the rod pivot [N m s].
    pin_friction : float
        c_p, viscous friction of the body pin [N m s].
    gravity : float
        g [m/s^2]; default 9.81.

    Raises
    ------
    InputError
        If a value is not a number or lies outside its range (lengths, masses, inertia and gravity
        > 0; frictions >= 0; thrust inclination in (-90, 90) deg).

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
    """

    body_mass: float            # m: body with its drive [kg]
    rod_mass: float             # m_rod: uniform rod [kg]
    rod_length: float           # L: pivot to pin [m]
    cg_offset: float            # e_g: body CG behind the pin, along the body axis [m]
    thrust_offset: float        # e_T: thrust line above the pin [m]
    thrust_inclination: float   # delta: thrust axis from the body axis, nose-up positive [rad]
    body_inertia: float         # I_b: body pitch inertia about its CG [kg m^2]
    pivot_friction: float       # c_gamma: viscous friction of the rod pivot [N m s]
    pin_friction: float         # c_p: viscous friction of the body pin [N m s]
    gravity: float = 9.81       # [m/s^2]

    def __post_init__(self):
        for key, (low, unit) in GEOMETRY_FIELDS.items():
            name = key.removesuffix("_deg")
            value = getattr(self, name)
            if key.endswith("_deg"):
                require_number(f"rig.{key}", math.degrees(value), low=low, high=90.0, unit=unit)
            else:
                require_number(f"rig.{key}", value, low=low or 0.0, low_open=low is not None, unit=unit)

    @property
    def pendulum_weight(self) -> float:
        """(m + m_rod / 2) g [N]: the weight whose moment about the pivot is W L sin(gamma)."""
        return (self.body_mass + 0.5 * self.rod_mass) * self.gravity

    @property
    def max_thrust(self) -> float:
        """m g e_g / e_T [N]: the largest mean thrust with a pitch balance (e_T F_T = m g e_g cos theta)."""
        return self.body_mass * self.gravity * self.cg_offset / self.thrust_offset


@dataclass(frozen=True)
class Observation:
    """One of the thesis's recorded rig cases (seed 004).

    Attributes
    ----------
    drive : str
        ``"flapping"`` or ``"propeller"``.
    frequency : float or None
        Flapping frequency [Hz] (None: not given).
    gamma : float or None
        Equilibrium pendulum angle [rad] (None: not given).
    theta : float or None
        Equilibrium body pitch [rad] (None: not given).
    stable : bool or None
        Whether the case was observed stable (None: not stated).
    source : str
        Key of the rig file's ``[sources]`` entry.
    note : str
        Free text.
    """

    drive: str                  # "flapping" or "propeller"
    frequency: float | None     # flapping frequency [Hz] (None: not given)
    gamma: float | None         # equilibrium pendulum angle [rad] (None: not given)
    theta: float | None         # equilibrium body pitch [rad]
    stable: bool | None
    source: str
    note: str = ""


@dataclass(frozen=True)
class RigFile:
    """A parsed rig file: geometry, the mechanism's flyer file, the propeller, the observations.

    Attributes
    ----------
    name : str
        Rig name (the file's ``name``, else its stem).
    geometry : RigGeometry
        Masses, lengths and friction [SI].
    mechanism_flyer : pathlib.Path
        Flyer file of the flapping mechanism (next to the rig file).
    propeller : dict
        ``disk_radius`` [m] and ``station`` [m] (ahead of the pin along the thrust axis).
    observations : tuple of Observation
        The recorded cases.
    sources : dict
        Citation key -> reference text.
    citations : dict
        Dotted key -> (source key, note).
    origin : str
        Path of the file that was read.
    wing_inertia : tuple of float
        (mechanism.wing_mass [kg] per wing, mechanism.wing_cm_radius [m]); (0, 0) when not given.
    propeller_geometry : RigGeometry or None
        The propeller replica's geometry where ``[propeller]`` gives its own cg_offset [m],
        thrust_offset [m], thrust_inclination_deg or body_inertia [kg m^2]; None: ``geometry``.
    """

    name: str
    geometry: RigGeometry
    mechanism_flyer: Path
    propeller: dict             # disk_radius [m], station [m] (ahead of the pin along the thrust axis)
    observations: tuple[Observation, ...]
    sources: dict
    citations: dict             # key -> (source, note)
    origin: str
    wing_inertia: tuple = (0.0, 0.0)   # mechanism.wing_mass [kg] per wing, mechanism.wing_cm_radius [m]
    propeller_geometry: RigGeometry | None = None   # the replica's mounting; None: as ``geometry``

    @property
    def propeller_rig_geometry(self) -> RigGeometry:
        """The propeller replica's geometry: ``geometry`` with the ``[propeller]`` overrides of
        cg_offset, thrust_offset, thrust_inclination_deg and body_inertia (seed 004 Figs 4.19-4.20)."""
        return self.propeller_geometry or self.geometry


def rig_data_dir() -> Path:
    """Folder of the rig files shipped with flapdyn (``flapdyn/data/rigs``).

    Returns
    -------
    pathlib.Path
        The folder.
    """
    return Path(str(resources.files("flapdyn") / "data" / "rigs"))


def _resolve(name_or_path: str | Path) -> Path:
    path = Path(name_or_path)
    if path.suffix != ".toml":
        path = rig_data_dir() / f"{path}.toml"
    if not path.is_file():
        raise InputError("rig file", str(name_or_path), "must be an existing .toml file or a shipped rig name "
                         f"({', '.join(p.stem for p in sorted(rig_data_dir().glob('*_rig.toml')))})")
    return path


def _cited(table: dict, key: str, sources: dict, citations: dict, prefix: str):
    """The value of a cited entry; its source must be listed and an estimate must say so."""
    entry = table.get(key)
    if not isinstance(entry, dict) or "value" not in entry:
        raise InputError(f"{prefix}.{key}", entry, "must be a table { value = ..., source = ... }")
    source, note = entry.get("source"), str(entry.get("note", ""))
    if source not in sources:
        raise InputError(f"{prefix}.{key}.source", source, f"must name an entry of [sources] ({', '.join(sources)})")
    if source == "estimate" and not note.startswith("estimate:"):
        raise InputError(f"{prefix}.{key}.note", note[:40], "an estimate's note must start with 'estimate:'")
    citations[f"{prefix}.{key}"] = (source, note)
    return entry["value"]


def _geometry(table: dict, sources: dict, citations: dict, overrides: dict | None = None,
              prefix: str = "propeller") -> RigGeometry:
    values = {k: _cited(table, k, sources, citations, "rig") for k in GEOMETRY_FIELDS}
    where = {k: "rig" for k in values}
    for k in PROPELLER_GEOMETRY:
        if overrides and k in overrides:
            values[k], where[k] = _cited(overrides, k, sources, citations, prefix), prefix
    for key, value in values.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"{where[key]}.{key}", value, "must be a number")
    values["thrust_inclination"] = math.radians(values.pop("thrust_inclination_deg"))
    return RigGeometry(**{k: float(v) for k, v in values.items()})


def _observation(entry: dict, sources: dict, i: int) -> Observation:
    where = f"observations[{i}]"
    if entry.get("drive") not in DRIVES:
        raise InputError(f"{where}.drive", entry.get("drive"), f"allowed: {', '.join(DRIVES)}")
    if entry.get("source") not in sources:
        raise InputError(f"{where}.source", entry.get("source"), "must name an entry of [sources]")
    angle = {k: (math.radians(entry[f"{k}_deg"]) if f"{k}_deg" in entry else None) for k in ("gamma", "theta")}
    return Observation(entry["drive"], entry.get("frequency"), angle["gamma"], angle["theta"], entry.get("stable"),
                       entry["source"], str(entry.get("note", "")))


def load_rig(name_or_path: str | Path = "kiani_rig") -> RigFile:
    """Read a rig file by shipped name or path.

    Parameters
    ----------
    name_or_path : str or path-like
        A shipped rig's name (default ``"kiani_rig"``) or the path of a ``.toml`` rig file. Values
        are cited tables ``{ value = ..., source = "key", note = "..." }``, SI except ``*_deg``.

    Returns
    -------
    RigFile
        The parsed, validated rig.

    Raises
    ------
    InputError
        One line naming the field: missing or invalid file, invalid TOML, an uncited value, an
        estimate whose note does not start with "estimate:", a value out of range, an unknown drive
        or a missing mechanism flyer file.

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
    """
    path = _resolve(name_or_path)
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise InputError("rig file", str(path), f"is not valid TOML ({exc})") from None
    sources = dict(raw.get("sources", {}))
    citations: dict = {}
    geometry = _geometry(raw.get("rig", {}), sources, citations)
    flyer = path.parent / str(_cited(raw.get("mechanism", {}), "flyer", sources, citations, "mechanism"))
    if not flyer.is_file():
        raise InputError("mechanism.flyer", str(flyer), "must be a flyer file next to the rig file")
    propeller = {k: float(_cited(raw.get("propeller", {}), k, sources, citations, "propeller"))
                 for k in PROPELLER_FIELDS}
    unknown = set(raw.get("propeller", {})) - set(PROPELLER_FIELDS) - set(PROPELLER_GEOMETRY)
    if unknown:
        raise InputError(f"propeller.{sorted(unknown)[0]}", "?", "allowed keys: " + ", ".join((*PROPELLER_FIELDS, *PROPELLER_GEOMETRY)))
    propeller_geometry = _geometry(raw.get("rig", {}), sources, citations, raw.get("propeller", {}))
    require_number("propeller.disk_radius", propeller["disk_radius"], low=0.0, unit="m")
    observations = tuple(_observation(e, sources, i) for i, e in enumerate(raw.get("observations", [])))
    mech = raw.get("mechanism", {})
    inertia = tuple(float(_cited(mech, k, sources, citations, "mechanism")) if k in mech else 0.0
                    for k in ("wing_mass", "wing_cm_radius"))
    for key, value in zip(("mechanism.wing_mass", "mechanism.wing_cm_radius"), inertia):
        require_number(key, value, low=0.0, low_open=False, unit="kg" if key.endswith("mass") else "m")
    return RigFile(str(raw.get("name", path.stem)), geometry, flyer, propeller, observations, sources, citations,
                   str(path), inertia, propeller_geometry)
