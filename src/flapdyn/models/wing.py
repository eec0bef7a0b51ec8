"""Wing planform: chord laws, moments I_mn and the 3-D lift slope.

Chord laws are written in normalized form, c(r)/c_bar as a function of r_hat = r/R, so that the
mean of c/c_bar over r_hat in [0, 1] is 1 (S = R c_bar for one wing). References: Ellington
(1984) Phil. Trans. R. Soc. B 305:17-40 (beta law); Taha et al. (2020) Sci. Robot. 5:eabb1502,
eqs 11-13 (seed 001: beta, elliptic, triangular).
"""

from __future__ import annotations

import math
from functools import lru_cache
from dataclasses import dataclass, field

import numpy as np
from scipy.special import beta as beta_function

from flapdyn.errors import InputError
from flapdyn.models.flyer_schema import check_field
from flapdyn.numerics.quadrature import gauss_legendre

SPAN_NODES = 32  # default Gauss nodes along the span (see ChordLaw.span_quadrature)


@lru_cache(maxsize=32)
def _smoothstep_gauss(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes on [0, 1] mapped by the 7th-order smoothstep x = s^4(35-84s+70s^2-20s^3).

    The map clusters nodes at both ends (dx/ds ~ s^3 (1-s)^3), which tames the integrable
    root and tip singularities of the beta and elliptic chord laws: for the hawkmoth beta law,
    32 nodes integrate r^m c^n with n <= 2 to 1e-9 and n = 4 to 2e-7 relative.
    """
    s, w = gauss_legendre(n)
    s = 0.5 * (s + 1.0)
    w = 0.5 * w
    x = np.clip(s**4 * (35 - 84 * s + 70 * s**2 - 20 * s**3), 0.0, 1.0)   # round-off may overshoot 1 (NaN chords)
    wx = w * 140 * s**3 * (1 - s) ** 3
    x.flags.writeable = False
    wx.flags.writeable = False
    return x, wx


@dataclass(frozen=True)
class ChordLaw:
    """Base: normalized chord c/c_bar(r_hat); subclasses give the shape and exact moments."""

    name = "chord law"

    def chord(self, r_hat):
        """Normalized chord c/c_bar at r_hat in [0, 1]."""
        raise NotImplementedError

    def moment(self, m: int, n: int) -> float:
        """Integral over r_hat in [0, 1] of r_hat^m (c/c_bar)^n (dimensionless)."""
        x, w = self.span_quadrature(200)
        return float(np.sum(w * x**m * self.chord(x) ** n))

    def span_quadrature(self, n: int = SPAN_NODES) -> tuple[np.ndarray, np.ndarray]:
        """Nodes r_hat and weights on [0, 1] suited to this law."""
        return _smoothstep_gauss(n)

    def describe(self) -> str:
        return self.name

    def warnings(self) -> list[str]:
        """Plain-words caveats about this law (none for most laws)."""
        return []


@dataclass(frozen=True)
class EllingtonBeta(ChordLaw):
    """Ellington's beta-function chord law fitted to the first two moments of area r1, r2.

    c/c_bar = r^(nu-1) (1-r)^(gamma-1) / B(nu, gamma) with
    nu = r1 [r1 (1-r1)/(r2^2 - r1^2) - 1], gamma = (1-r1) [r1 (1-r1)/(r2^2 - r1^2) - 1]
    (Ellington 1984; seed 001 eq. 11, where the garbled "(-r)" is (1-r)).

    Attributes
    ----------
    r1 : float
        Nondimensional radius of the first moment of area, r1_hat [-].
    r2 : float
        Nondimensional radius of the second moment of area, r2_hat [-].

    Raises
    ------
    InputError
        If r1 or r2 is out of the schema's range, r2 <= r1, or r2 >= sqrt(r1) (no beta law).

    References
    ----------
    .. [1] Ellington, C. P. (1984). The aerodynamics of hovering insect flight. II. Morphological
       parameters. Phil. Trans. R. Soc. Lond. B 305, 17-40.
    .. [2] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502 (eq. 11).
    """

    r1: float
    r2: float
    name = "Ellington beta"

    def __post_init__(self):
        r1 = check_field("wing.r1", self.r1)
        r2 = check_field("wing.r2", self.r2)
        if r2 <= r1:
            raise InputError("wing.r2", r2, f"must be greater than wing.r1 = {r1:g} (r2 > r1 for any planform)")
        if r2 >= math.sqrt(r1):
            raise InputError("wing.r2", r2, f"must be below sqrt(r1) = {math.sqrt(r1):.4g} for a beta chord law")

    @property
    def shape(self) -> tuple[float, float]:
        k = self.r1 * (1 - self.r1) / (self.r2**2 - self.r1**2) - 1.0
        return self.r1 * k, (1 - self.r1) * k

    def chord(self, r_hat):
        nu, gamma = self.shape
        r_hat = np.asarray(r_hat, dtype=float)
        return r_hat ** (nu - 1) * (1 - r_hat) ** (gamma - 1) / beta_function(nu, gamma)

    def moment(self, m: int, n: int) -> float:
        nu, gamma = self.shape
        a, b = m + n * (nu - 1) + 1, n * (gamma - 1) + 1
        if a <= 0 or b <= 0:
            return math.inf   # r^(a-1) (1-r)^(b-1) is not integrable: the chord^n moment diverges
        return float(beta_function(a, b) / beta_function(nu, gamma) ** n)

    def describe(self) -> str:
        return f"Ellington beta (r1 = {self.r1:g}, r2 = {self.r2:g})"

    def warnings(self) -> list[str]:
        nu = self.shape[0]
        if nu <= 0.75:
            return [f"the beta chord law (r1 = {self.r1:g}, r2 = {self.r2:g}) has nu = {nu:.3g} <= 3/4: its root "
                    "singularity makes I_04 and the c^4 viscous pitch damping infinite; the value used is the "
                    "finite span quadrature, and this term is not converged"]
        return []


@dataclass(frozen=True)
class Elliptic(ChordLaw):
    """Elliptic chord, c/c_bar = (4/pi) sqrt(1 - r_hat^2) (seed 001 eq. 12)."""

    name = "elliptic"

    def chord(self, r_hat):
        r_hat = np.asarray(r_hat, dtype=float)
        return 4.0 / math.pi * np.sqrt(np.clip(1.0 - r_hat**2, 0.0, None))

    def moment(self, m: int, n: int) -> float:
        # int_0^1 r^m (1-r^2)^(n/2) dr = B((m+1)/2, n/2+1) / 2
        return float((4.0 / math.pi) ** n * 0.5 * beta_function((m + 1) / 2, n / 2 + 1))


@dataclass(frozen=True)
class Triangular(ChordLaw):
    """Triangular chord growing from root to tip, c/c_bar = 2 r_hat (seed 001 eq. 13, Weis-Fogh 1973)."""

    name = "triangular"

    def chord(self, r_hat):
        return 2.0 * np.asarray(r_hat, dtype=float)

    def moment(self, m: int, n: int) -> float:
        return 2.0**n / (m + n + 1)

    def span_quadrature(self, n: int = SPAN_NODES):
        s, w = gauss_legendre(n)
        return 0.5 * (s + 1.0), 0.5 * w


@dataclass(frozen=True)
class Tabulated(ChordLaw):
    """Chord given at stations r_hat (0..1, increasing) and linearly interpolated.

    ``chord_m`` are chords in metres; they are normalized by their own mean, so the table sets
    the shape and ``Wing.area`` sets the size (the table's own mean chord is ``table_mean_chord``).

    Attributes
    ----------
    r_hat : tuple of float
        Spanwise stations r/R [-], strictly increasing from 0 to 1.
    chord_m : tuple of float
        Chord at each station [m], >= 0 and not all zero.

    Raises
    ------
    InputError
        If the lists differ in length, have fewer than 2 stations, hold non-finite values, the
        stations do not increase from 0 to 1, or a chord is negative (or all are zero).
    """

    r_hat: tuple[float, ...]
    chord_m: tuple[float, ...]
    name = "tabulated"
    _norm: float = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        r = np.asarray(self.r_hat, dtype=float)
        c = np.asarray(self.chord_m, dtype=float)
        if r.ndim != 1 or r.size < 2 or r.size != c.size:
            raise InputError("wing.chord_table", f"{r.size} r_hat, {c.size} chord values",
                             "needs matching r_hat and chord lists with at least 2 stations")
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(c))):
            raise InputError("wing.chord_table", "NaN", "all stations and chords must be finite")
        if abs(r[0]) > 1e-12 or abs(r[-1] - 1.0) > 1e-12 or np.any(np.diff(r) <= 0):
            raise InputError("wing.chord_table.r_hat", list(self.r_hat), "must increase strictly from 0 to 1")
        if np.any(c < 0) or np.all(c == 0):
            raise InputError("wing.chord_table.chord", list(self.chord_m), "chords must be >= 0 and not all zero")
        object.__setattr__(self, "_norm", float(np.trapezoid(c, r)))

    @property
    def table_mean_chord(self) -> float:
        """Mean chord of the table itself [m]."""
        return self._norm

    def chord(self, r_hat):
        return np.interp(np.asarray(r_hat, dtype=float), self.r_hat, self.chord_m) / self._norm

    def span_quadrature(self, n: int = SPAN_NODES):
        # composite Gauss-Legendre: exact for the piecewise-polynomial integrands of a linear table
        per = max(4, int(math.ceil(n / (len(self.r_hat) - 1))))
        s, w = gauss_legendre(per)
        edges = np.asarray(self.r_hat, dtype=float)
        a, b = edges[:-1, None], edges[1:, None]
        x = (a + (b - a) * 0.5 * (s + 1.0)).ravel()
        wt = ((b - a) * 0.5 * w).ravel()
        return x, wt

    def moment(self, m: int, n: int) -> float:
        per = max(4, (m + n) // 2 + 2)
        x, w = Tabulated.span_quadrature(self, per * (len(self.r_hat) - 1))
        return float(np.sum(w * x**m * self.chord(x) ** n))


def lift_slope_3d(aspect_ratio: float, lift_slope_2d: float = 2 * math.pi) -> float:
    """3-D lift-curve slope from extended lifting-line theory [1/rad].

    C_La = pi AR / (1 + sqrt((pi AR / a0)^2 + 1)) (Taha, Hajj & Beran 2014; seed 000 eq. 2),
    with AR = R / c_bar for one wing.

    Parameters
    ----------
    aspect_ratio : float
        Aspect ratio AR = R^2 / S of one wing [-].
    lift_slope_2d : float
        2-D (section) lift-curve slope a0 [1/rad]; default 2 pi.

    Returns
    -------
    float
        3-D lift-curve slope C_La [1/rad].

    References
    ----------
    .. [1] Taha, H. E., Hajj, M. R. & Beran, P. S. (2014). State-space representation of the
       unsteady aerodynamics of flapping flight. Aerosp. Sci. Technol. (seed 000 ref. 23).
    .. [2] Taha, H. E., Hajj, M. R. & Nayfeh, A. H. (2014). Longitudinal flight dynamics of
       hovering MAVs/insects. J. Guid. Control Dyn. 37(3), 970-978 (eq. 2).
    """
    p = math.pi * aspect_ratio
    return p / (1.0 + math.sqrt((p / lift_slope_2d) ** 2 + 1.0))


@dataclass(frozen=True)
class Wing:
    """One wing (the flyer has two, mirror images).

    Attributes
    ----------
    length : float
        Wing length R [m].
    area : float
        Area S of one wing [m^2].
    chord_law : ChordLaw
        Normalized chord distribution c/c_bar(r/R).
    lift_slope_2d : float
        2-D lift-curve slope a0 [1/rad]; default 2 pi.
    lift_slope_override : float or None
        3-D lift slope C_La [1/rad] to use instead of extended lifting line
        (:func:`lift_slope_3d`); default None.

    Raises
    ------
    InputError
        If a value lies outside the flyer-file schema's range or ``chord_law`` is not a
        :class:`ChordLaw`.
    """

    length: float
    area: float
    chord_law: ChordLaw
    lift_slope_2d: float = 2 * math.pi
    lift_slope_override: float | None = None

    def __post_init__(self):
        check_field("wing.length", self.length)        # the flyer-file schema's ranges (models/flyer_schema.py)
        check_field("wing.area", self.area)
        check_field("wing.lift_slope_2d", self.lift_slope_2d)
        if self.lift_slope_override is not None:
            check_field("wing.lift_slope", self.lift_slope_override)
        if not isinstance(self.chord_law, ChordLaw):
            raise InputError("wing.chord_law", self.chord_law, "must be a ChordLaw")

    @property
    def mean_chord(self) -> float:
        """c_bar = S / R [m]."""
        return self.area / self.length

    @property
    def aspect_ratio(self) -> float:
        """AR = R^2 / S of one wing (= R / c_bar)."""
        return self.length**2 / self.area

    @property
    def lift_slope(self) -> float:
        """3-D lift slope C_La [1/rad]: the override if given, else extended lifting line."""
        if self.lift_slope_override is not None:
            return self.lift_slope_override
        return lift_slope_3d(self.aspect_ratio, self.lift_slope_2d)

    def chord(self, r):
        """Chord c(r) [m] at radius r [m]."""
        return self.mean_chord * self.chord_law.chord(np.asarray(r, dtype=float) / self.length)

    def area_moment(self, m: int, n: int) -> float:
        """I_mn = 2 int_0^R r^m c^n dr for both wings [m^(m+n+1)] (seed 000, seed 001 M&M)."""
        return 2.0 * self.length ** (m + 1) * self.mean_chord**n * self.chord_law.moment(m, n)

    def radius_of_moment(self, k: int) -> float:
        """Nondimensional radius of the k-th moment of area, r_k_hat = (I_k1 / (2 S R^k))^(1/k)."""
        return (self.area_moment(k, 1) / (2 * self.area * self.length**k)) ** (1.0 / k)

    def warnings(self) -> list[str]:
        """Caveats about the planform: the chord law's own, and a tabulated chord whose own mean
        differs from area / length (the table then gives only the shape)."""
        out = list(self.chord_law.warnings())
        if isinstance(self.chord_law, Tabulated):
            ratio = self.chord_law.table_mean_chord / self.mean_chord
            if abs(ratio - 1) > 0.02:
                out.append(f"the chord table's own mean chord is {100 * ratio:.0f} % of wing.area / wing.length; "
                           "the table sets only the shape and the area sets the size")
        return out

    def span_nodes(self, n: int = SPAN_NODES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Radii r [m], chords c [m] and quadrature weights [m] for spanwise integration of one wing
        (read-only arrays, kept on the wing: a frozen wing never changes them)."""
        cache = self.__dict__.setdefault("_span_nodes", {})
        if n not in cache:
            x, w = self.chord_law.span_quadrature(n)
            nodes = (x * self.length, self.mean_chord * self.chord_law.chord(x), w * self.length)
            for a in nodes:
                a.flags.writeable = False
            cache[n] = nodes
        return cache[n]
