"""The flight condition: flight speed and climb angle, and the attitude of the body and of the
stroke plane at trim. Hover with a horizontal stroke plane and a level body is the default,
which is the setup of seeds 000 and 001.

Conventions (earth axes X forward, Z down; body axes x forward, z down; angles in radians):

- speed U0 [m/s]: the body's speed relative to still air; climb_angle gamma: the flight path above
  the horizontal.
- body_angle chi: the body x axis above the horizontal at trim (nose up positive); it is the
  trim pitch theta0, so the body angle of attack is alpha_b = chi - gamma and the body velocity
  in body axes is (u0, w0) = U0 (cos alpha_b, sin alpha_b).
- stroke_plane_angle beta: the stroke plane's inclination to the horizontal, positive when the
  downstroke runs forward and down (beta = 90 deg: a vertical stroke with the downstroke going
  down), as biologists measure it (Ellington 1984).
- Relative to the body the stroke plane is turned nose-down by delta = beta + chi (the wing
  hinge and the stroke plane are fixed to the body): in body axes the downstroke direction at
  mid-stroke is e_s = (cos delta, 0, sin delta) and the stroke plane's upper normal (the lift
  side in hover) is n_up = (sin delta, 0, -cos delta). delta = 0 is the seed-000 hover model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flapdyn.models.flyer_schema import check_field


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


@dataclass(frozen=True)
class FlightCondition:
    """Flight speed, climb angle and the trim attitude of the body and the stroke plane.

    The default is hover with a horizontal stroke plane and a level body, the setup of seeds 000
    and 001. See the module docstring for the sign conventions.

    Attributes
    ----------
    speed : float
        U0 [m/s], the body's speed relative to still air; default 0 (hover).
    climb_angle : float
        gamma [rad], the flight path above the horizontal.
    body_angle : float
        chi [rad], the body x axis above the horizontal at trim (nose up positive); it is the trim
        pitch theta0.
    stroke_plane_angle : float
        beta [rad], the stroke plane's inclination to the horizontal, positive when the downstroke
        runs forward and down (Ellington 1984).

    Raises
    ------
    InputError
        If a value lies outside the flyer-file schema's range (models/flyer_schema.py; angles are
        checked in degrees).
    """
    speed: float = 0.0
    climb_angle: float = 0.0
    body_angle: float = 0.0
    stroke_plane_angle: float = 0.0

    def __post_init__(self):
        check_field("flight.speed", self.speed)        # the flyer-file schema's ranges (models/flyer_schema.py)
        for key, angle in (("flight.climb_angle_deg", self.climb_angle), ("flight.body_angle_deg", self.body_angle),
                           ("flight.stroke_plane_deg", self.stroke_plane_angle)):
            check_field(key, math.degrees(angle) if _is_number(angle) else angle)

    @property
    def hover(self) -> bool:
        """True when the flight speed is zero."""
        return self.speed == 0.0

    @property
    def body_angle_of_attack(self) -> float:
        """alpha_b = chi - gamma [rad]: the body x axis above the flight path."""
        return self.body_angle - self.climb_angle

    @property
    def stroke_plane_tilt(self) -> float:
        """delta = beta + chi [rad]: the stroke plane turned nose-down relative to the body x axis."""
        return self.stroke_plane_angle + self.body_angle

    def body_velocity(self) -> tuple[float, float]:
        """(u0, w0) [m/s]: the trim velocity of the body relative to the air, in body axes."""
        a = self.body_angle_of_attack
        return self.speed * math.cos(a), self.speed * math.sin(a)

    def describe(self) -> str:
        """One line describing the condition (speed [m/s] and angles [deg])."""
        if self.hover and not (self.body_angle or self.stroke_plane_angle):
            return "hover, horizontal stroke plane"
        text = "hover" if self.hover else f"{self.speed:g} m/s, climb {math.degrees(self.climb_angle):g} deg"
        return (f"{text}, body {math.degrees(self.body_angle):g} deg, stroke plane "
                f"{math.degrees(self.stroke_plane_angle):g} deg")
