"""Rigid body of the flyer and the position of the wing hinge line relative to it."""

from __future__ import annotations

from dataclasses import dataclass

from flapdyn.models.flyer_schema import check_field


@dataclass(frozen=True)
class Body:
    """Body mass, pitch inertia and the position of the wing hinge line.

    Attributes
    ----------
    mass : float
        Body mass m [kg].
    pitch_inertia : float
        Pitch moment of inertia I_y about the centre of mass [kg m^2].
    hinge_offset : float
        x_h [m], distance from the centre of mass forward to the root of the wing hinge line
        along the body x axis (seed 000 Fig. 1; x_h = 0 for the symmetric trim). Default 0.
    hinge_chord_fraction : float
        x0_hat [-], pitch-axis (hinge) position on the chord from the leading edge as a fraction of
        chord. The centre of pressure sits at the quarter chord, so delta_x_hat = x0_hat - 1/4
        (seed 000; the default 0.3 gives delta_x_hat = 0.05 as in seed 001).

    Raises
    ------
    InputError
        If a value lies outside the flyer-file schema's range (models/flyer_schema.py).
    """

    mass: float
    pitch_inertia: float
    hinge_offset: float = 0.0
    hinge_chord_fraction: float = 0.3

    def __post_init__(self):
        for key, value in (("body.mass", self.mass), ("body.pitch_inertia", self.pitch_inertia),
                           ("body.hinge_offset", self.hinge_offset),
                           ("body.hinge_chord_fraction", self.hinge_chord_fraction)):
            check_field(key, value)          # the flyer-file schema's ranges (models/flyer_schema.py)

    @property
    def cp_offset(self) -> float:
        """delta_x_hat = x0_hat - 1/4: hinge behind the centre of pressure, in chords."""
        return self.hinge_chord_fraction - 0.25
