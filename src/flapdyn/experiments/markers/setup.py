"""What a marker file needs besides the points: the frame rate, the length unit, which lab axis
points up, which DLTdv point is which marker, where the centre of mass lies, and how long a gap
may be filled. Given in a small TOML file (``--roles``) and/or command-line flags:

    fps = 2000                 # frames per second
    length_unit = "mm"         # m, cm or mm
    vertical = "+Z"            # the lab axis pointing up, against gravity: +X, -X, +Y, -Y, +Z, -Z
    cg_fraction = 0.5          # the centre of mass from the head (0) to the abdomen tip (1)
    max_gap_frames = 5         # longer runs of missing frames are refused
    [roles]                    # DLTdv point numbers (seed 001 fig. S1A: 1 head, 2 abdomen, 3-5 wing)
    head = 1
    tail = 2
    wing_base = 3
    trailing_edge = 4          # a trailing-edge point of the wing: gives the chord direction
    wing_tip = 5

The default roles follow seed 001's description (points 1-2 on the body, 3 the wing base, 4 and 5
on the wing); its fig. S1 layout itself is not in the text, nor the frame rate or the centre of
mass fraction, which is why they are settings.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from flapdyn.errors import InputError

ROLES = ("head", "tail", "wing_base", "trailing_edge", "wing_tip")
DEFAULT_ROLES = {"head": 1, "tail": 2, "wing_base": 3, "trailing_edge": 4, "wing_tip": 5}
UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}
AXES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")
KEYS = ("fps", "length_unit", "vertical", "cg_fraction", "max_gap_frames", "roles")


@dataclass(frozen=True)
class MarkerSetup:
    """How to read a marker file: frame rate, length unit, up axis, marker roles.

    Attributes
    ----------
    fps : float or None
        Frame rate [frames/s] in [10, 1e6] (None: give it when reading).
    length_unit : {"m", "cm", "mm"}
        Unit of the file's coordinates; default mm.
    vertical : {"+X", "-X", "+Y", "-Y", "+Z", "-Z"}
        The lab axis pointing up; default +Z.
    cg_fraction : float
        Centre of mass between head (0) and abdomen tip (1) [-]; default 0.5.
    max_gap_frames : int
        Longest gap filled [frames], 0 to 100; default 5.
    roles : dict
        Role (head, tail, wing_base, trailing_edge, wing_tip) -> DLTdv point number.

    Raises
    ------
    InputError
        Naming the setting that is out of range, unknown or missing.
    """

    fps: float | None = None
    length_unit: str = "mm"
    vertical: str = "+Z"
    cg_fraction: float = 0.5
    max_gap_frames: int = 5
    roles: dict = field(default_factory=lambda: dict(DEFAULT_ROLES))

    def __post_init__(self):
        if self.fps is not None and not (isinstance(self.fps, (int, float)) and math.isfinite(self.fps)
                                         and 10 <= self.fps <= 1e6):
            raise InputError("fps", self.fps, "allowed: frames per second in [10, 1e6]")
        if self.length_unit not in UNITS:
            raise InputError("length_unit", self.length_unit, f"allowed: {', '.join(UNITS)}")
        if self.vertical not in AXES:
            raise InputError("vertical", self.vertical, f"allowed: {', '.join(AXES)} (the lab axis pointing up)")
        if not (isinstance(self.cg_fraction, (int, float)) and 0 <= self.cg_fraction <= 1):
            raise InputError("cg_fraction", self.cg_fraction, "allowed: [0, 1], from the head (0) to the abdomen tip (1)")
        if isinstance(self.max_gap_frames, bool) or not isinstance(self.max_gap_frames, int) \
                or not 0 <= self.max_gap_frames <= 100:
            raise InputError("max_gap_frames", self.max_gap_frames, "allowed: an integer in [0, 100]")
        unknown = sorted(set(self.roles) - set(ROLES))
        if unknown:
            raise InputError(f"roles.{unknown[0]}", self.roles[unknown[0]], f"not a marker role; roles: {', '.join(ROLES)}")
        missing = [r for r in ROLES if r not in self.roles]
        if missing:
            raise InputError(f"roles.{missing[0]}", "missing", f"give every role: {', '.join(ROLES)}")
        for role, n in self.roles.items():
            if isinstance(n, bool) or not isinstance(n, int) or n < 1:
                raise InputError(f"roles.{role}", n, "a DLTdv point number (an integer >= 1)")
        if len(set(self.roles.values())) != len(ROLES):
            raise InputError("roles", self.roles, "each role needs its own point")

    @property
    def scale(self) -> float:
        """Metres per file unit."""
        return UNITS[self.length_unit]

    @property
    def up(self) -> tuple[int, float]:
        """(lab axis index, sign) of the up direction."""
        return "XYZ".index(self.vertical[1]), (1.0 if self.vertical[0] == "+" else -1.0)

    def with_values(self, **values) -> "MarkerSetup":
        """A copy with the given (not None) values, e.g. from command-line flags."""
        return replace(self, **{k: v for k, v in values.items() if v is not None})


def read_setup(path) -> MarkerSetup:
    """Read a roles TOML file (module docstring).

    Parameters
    ----------
    path : path-like
        The TOML file (keys: the :class:`MarkerSetup` fields).

    Returns
    -------
    MarkerSetup
        The setup.

    Raises
    ------
    InputError
        Naming the file and key if it does not exist, is not TOML, or a setting is invalid.
    """
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("--roles", str(p), "does not exist") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError("--roles", str(p), f"is not a readable TOML file ({exc})") from None
    unknown = sorted(set(data) - set(KEYS))
    if unknown:
        raise InputError(f"{p.name}: {unknown[0]}", data[unknown[0]], f"not a setting; allowed: {', '.join(KEYS)}")
    roles = {**DEFAULT_ROLES, **data.get("roles", {})}
    try:
        return MarkerSetup(**{**{k: v for k, v in data.items() if k != "roles"}, "roles": roles})
    except InputError as exc:
        raise InputError(f"{p.name}: {exc.field}", exc.value, exc.allowed) from None
