"""Reduced-order longitudinal modes and the validity of a quasi-static (averaged) analysis:
Taylor & Thomas (2002), J. theor. Biol. 214, 351-370 (seed 003), Sec. 3.1.

- Phugoid (Lanchester: constant total energy, constant angle between velocity and x axis):
  T_p = pi sqrt(2) U0 / g [s]                                             (seed 003 eq. 2)
- Short period as a constrained pitch oscillation (constant speed, no vertical motion):
  T_sp = 2 pi / sqrt(-M_alpha) [s],  M_alpha = (dM/dalpha_b) / I_y [1/s^2]   (eqs 3-4)
  undefined when M_alpha >= 0 (no restoring moment: a statically neutral or unstable body does
  not oscillate, it diverges or drifts). For M_alpha > 0 the same constrained-pitch model
  diverges as exp(sqrt(M_alpha) t); its rate sqrt(M_alpha) / (2 pi) [Hz] takes the short period's
  place in the validity ratio (the |lambda| / 2 pi of the real root, as the eigenvalue form does).
- Validity: averaging over the wingbeat needs the wingbeat frequency f to be at least ten times
  the highest natural frequency of the body's motion (Bryson 1994, as seed 003 cites it). The
  indicator is f / max(natural frequencies [Hz]), from the two formulas above and, when the
  averaged system's eigenvalues are given, from |lambda| / (2 pi) of each eigenvalue.

Units: SI; frequencies in Hz; periods in s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from flapdyn.errors import require_number

VALIDITY_THRESHOLD = 10.0     # f / f_body needed for averaging (Bryson 1994, per seed 003)
TWO_PI = 2.0 * math.pi


def phugoid_period(speed: float, gravity: float = 9.81) -> float | None:
    """Lanchester's phugoid period T_p = pi sqrt(2) U0 / g (seed 003 eq. 2).

    Parameters
    ----------
    speed : float
        Flight speed U0 [m/s].
    gravity : float
        g [m/s^2].

    Returns
    -------
    float or None
        T_p [s]; None at hover (U0 = 0: no phugoid).

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Sec. 3.1, eq. 2.
    """
    U = require_number("speed", speed, low=0.0, high=1e4, low_open=False, unit="m/s")
    g = require_number("gravity", gravity, low=0.0, high=100.0, unit="m/s^2")
    return math.pi * math.sqrt(2.0) * U / g if U > 0 else None


def phugoid_frequency(speed: float, gravity: float = 9.81) -> float | None:
    """Phugoid frequency 1 / T_p = g / (pi sqrt(2) U0).

    Parameters
    ----------
    speed : float
        Flight speed U0 [m/s].
    gravity : float
        g [m/s^2].

    Returns
    -------
    float or None
        [Hz]; None at hover.
    """
    T = phugoid_period(speed, gravity)
    return 1.0 / T if T else None


def short_period(M_alpha: float) -> float | None:
    """Short period T_sp = 2 pi / sqrt(-M_alpha) of a constrained pitch oscillation (seed 003 eqs 3-4).

    Parameters
    ----------
    M_alpha : float
        (dM/dalpha_b) / I_y [1/s^2].

    Returns
    -------
    float or None
        T_sp [s]; None when M_alpha >= 0 (no restoring pitch stiffness, so no pitch oscillation).

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Sec. 3.1, eqs 3-4.
    """
    M = require_number("M_alpha", M_alpha, unit="1/s^2")
    return TWO_PI / math.sqrt(-M) if M < 0 else None


def short_period_frequency(M_alpha: float) -> float | None:
    """Short-period frequency sqrt(-M_alpha) / (2 pi).

    Parameters
    ----------
    M_alpha : float
        (dM/dalpha_b) / I_y [1/s^2].

    Returns
    -------
    float or None
        [Hz]; None when M_alpha >= 0.
    """
    T = short_period(M_alpha)
    return 1.0 / T if T else None


def eigen_frequencies(eigenvalues) -> list[float]:
    """Natural frequencies |lambda| / (2 pi) of eigenvalues (zeros dropped).

    Parameters
    ----------
    eigenvalues : array_like
        Eigenvalues [1/s] (complex).

    Returns
    -------
    list of float
        Frequencies [Hz].
    """
    out = []
    for lam in eigenvalues:
        f = abs(complex(lam)) / TWO_PI
        if f > 0 and math.isfinite(f):
            out.append(f)
    return out


def validity_ratio(wingbeat_frequency: float, body_frequencies) -> float | None:
    """Wingbeat frequency over the fastest body frequency, f / max(body_frequencies).

    Parameters
    ----------
    wingbeat_frequency : float
        f [Hz], > 0.
    body_frequencies : iterable of float or None
        Body-mode frequencies [Hz]; None, non-positive and non-finite entries are ignored.

    Returns
    -------
    float or None
        The ratio [-]; None when no body frequency is defined.

    Raises
    ------
    InputError
        If ``wingbeat_frequency`` is not a positive number.
    """
    f = require_number("wingbeat_frequency", wingbeat_frequency, low=0.0, unit="Hz")
    fs = [x for x in body_frequencies if x is not None and x > 0 and math.isfinite(x)]
    return f / max(fs) if fs else None


def validity_warning(ratio: float | None, *, source: str = "") -> str | None:
    """Plain-words warning when the wingbeat is less than ten times the fastest body mode.

    Averaging over the wingbeat needs at least ten (Bryson 1994, seed 003 Sec. 3.1).

    Parameters
    ----------
    ratio : float or None
        :func:`validity_ratio`.
    source : str
        What the ratio was formed from, named in the warning.

    Returns
    -------
    str or None
        The warning; None when the ratio is at least 10 or undefined.
    """
    if ratio is None or ratio >= VALIDITY_THRESHOLD:
        return None
    where = f" ({source})" if source else ""
    return (f"the wingbeat is only {ratio:.3g} times the fastest body mode{where}; averaging over the wingbeat "
            f"needs at least {VALIDITY_THRESHOLD:g} (Bryson 1994, seed 003 Sec. 3.1), so the quasi-static "
            "(averaged) results may be wrong: check them with the time-periodic (Floquet) analysis or a simulation")


@dataclass
class ReducedOrderModes:
    """Seed-003 Sec. 3.1 mode estimates and the validity of averaging at one flight condition.

    ``valid``: both given ratios >= 10 (None when neither can be formed).

    Attributes
    ----------
    speed : float
        Flight speed U0 [m/s].
    gravity : float
        g [m/s^2].
    wingbeat_frequency : float
        f [Hz].
    M_alpha : float or None
        (dM/dalpha_b) / I_y [1/s^2].
    phugoid_period : float or None
        T_p [s].
    phugoid_frequency : float or None
        [Hz].
    short_period : float or None
        T_sp [s].
    short_period_frequency : float or None
        [Hz].
    ratio_reduced_order : float or None
        f / max(phugoid, short-period (or pitch-divergence) frequency) [-].
    eigen_frequency_max : float or None
        Fastest |lambda| / 2 pi of the averaged eigenvalues [Hz] (None when not given).
    ratio_eigenvalues : float or None
        f / eigen_frequency_max [-].
    pitch_divergence_rate : float or None
        sqrt(M_alpha) [1/s] when M_alpha > 0 (the pitch diverges instead of oscillating).
    warnings : list of str
        Validity warnings.
    notes : list of str
        Notes in plain words.

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Sec. 3.1.
    """

    speed: float
    gravity: float
    wingbeat_frequency: float
    M_alpha: float | None
    phugoid_period: float | None
    phugoid_frequency: float | None
    short_period: float | None
    short_period_frequency: float | None
    ratio_reduced_order: float | None
    eigen_frequency_max: float | None = None
    ratio_eigenvalues: float | None = None
    pitch_divergence_rate: float | None = None
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def valid(self) -> bool | None:
        """Whether both given validity ratios are >= 10 (None when neither can be formed)."""
        ratios = [r for r in (self.ratio_reduced_order, self.ratio_eigenvalues) if r is not None]
        return None if not ratios else all(r >= VALIDITY_THRESHOLD for r in ratios)

    def as_dict(self) -> dict:
        return {"speed_m_s": self.speed, "gravity_m_s2": self.gravity, "wingbeat_frequency_hz": self.wingbeat_frequency,
                "M_alpha_per_s2": self.M_alpha, "phugoid_period_s": self.phugoid_period,
                "phugoid_frequency_hz": self.phugoid_frequency, "short_period_s": self.short_period,
                "short_period_frequency_hz": self.short_period_frequency,
                "ratio_reduced_order": self.ratio_reduced_order, "eigen_frequency_max_hz": self.eigen_frequency_max,
                "ratio_eigenvalues": self.ratio_eigenvalues, "pitch_divergence_rate_per_s": self.pitch_divergence_rate,
                "threshold": VALIDITY_THRESHOLD, "valid": self.valid,
                "warnings": list(self.warnings), "notes": list(self.notes)}

    def lines(self) -> list[str]:
        """A few plain lines for a terminal report."""
        def f(x, unit, fmt=".4g"):
            return "undefined" if x is None else f"{x:{fmt}} {unit}".rstrip()

        out = [f"phugoid (Lanchester, T_p = pi sqrt2 U0/g): period {f(self.phugoid_period, 's')}, "
               f"{f(self.phugoid_frequency, 'Hz')}",
               f"short period (2 pi / sqrt(-M_alpha), M_alpha = "
               f"{'undefined' if self.M_alpha is None else format(self.M_alpha, '.4g')} 1/s^2): "
               f"period {f(self.short_period, 's')}, {f(self.short_period_frequency, 'Hz')}"
               + ("" if self.pitch_divergence_rate is None else
                  f"; pitch divergence instead, rate {self.pitch_divergence_rate:.4g} 1/s "
                  f"(doubles in {math.log(2) / self.pitch_divergence_rate:.3g} s)"),
               f"validity f / f_body (need >= {VALIDITY_THRESHOLD:g}): reduced-order "
               f"{f(self.ratio_reduced_order, '', '.3g')}"
               + ("" if self.eigen_frequency_max is None else
                  f", averaged eigenvalues {f(self.ratio_eigenvalues, '', '.3g')} "
                  f"(fastest |lambda|/2pi = {self.eigen_frequency_max:.4g} Hz)")]
        out += [f"warning: {w}" for w in self.warnings]
        out += [f"note: {n}" for n in self.notes]
        return out


def reduced_order_modes(speed: float, wingbeat_frequency: float, *, gravity: float = 9.81,
                        M_alpha: float | None = None, eigenvalues=None) -> ReducedOrderModes:
    """Phugoid and short-period estimates and the validity indicators (module docstring).

    Parameters
    ----------
    speed : float
        Flight speed U0 [m/s].
    wingbeat_frequency : float
        f [Hz].
    gravity : float
        g [m/s^2].
    M_alpha : float, optional
        dM/dalpha_b / I_y [1/s^2] (e.g. ``StaticStability.M_alpha``).
    eigenvalues : array_like, optional
        Eigenvalues of the averaged system [1/s].

    Returns
    -------
    ReducedOrderModes
        Mode periods, frequencies and validity ratios.

    Raises
    ------
    InputError
        For a speed outside [0, 1e4] m/s or a wingbeat frequency outside (0, 1e5) Hz.

    References
    ----------
    .. [1] Taylor, G. K. & Thomas, A. L. R. (2002). Animal flight dynamics II. Longitudinal
       stability in flapping flight. J. Theor. Biol. 214, 351-370.
       Sec. 3.1.
    """
    U = require_number("speed", speed, low=0.0, high=1e4, low_open=False, unit="m/s")
    f = require_number("wingbeat_frequency", wingbeat_frequency, low=0.0, high=1e5, unit="Hz")
    Tp = phugoid_period(U, gravity)
    fp = 1.0 / Tp if Tp else None
    notes = []
    Tsp = fsp = div = None
    f_pitch = None
    if M_alpha is not None:
        Tsp = short_period(M_alpha)
        fsp = 1.0 / Tsp if Tsp else None
        f_pitch = fsp
        if Tsp is None:
            if M_alpha > 0:
                div = math.sqrt(M_alpha)
                f_pitch = div / TWO_PI
                notes.append("no short-period oscillation: M_alpha > 0, the pitch is statically unstable and "
                             "diverges; its rate sqrt(M_alpha)/(2 pi) is used in the validity ratio")
            else:
                notes.append("no short-period estimate: M_alpha = 0, no restoring pitch stiffness (statically "
                             "neutral)")
    if Tp is None:
        notes.append("no phugoid at hover: Lanchester's estimate needs a forward speed")
    ratio = validity_ratio(f, [fp, f_pitch])
    warnings = []
    w = validity_warning(ratio, source="reduced-order estimates")
    if w:
        warnings.append(w)
    f_eig = ratio_eig = None
    if eigenvalues is not None:
        freqs = eigen_frequencies(eigenvalues)
        if freqs:
            f_eig = max(freqs)
            ratio_eig = f / f_eig
            w = validity_warning(ratio_eig, source="averaged eigenvalues")
            if w:
                warnings.append(w)
    return ReducedOrderModes(speed=U, gravity=gravity, wingbeat_frequency=f, M_alpha=M_alpha, phugoid_period=Tp,
                             phugoid_frequency=fp, short_period=Tsp, short_period_frequency=fsp,
                             ratio_reduced_order=ratio, eigen_frequency_max=f_eig, ratio_eigenvalues=ratio_eig,
                             pitch_divergence_rate=div, warnings=warnings, notes=notes)
