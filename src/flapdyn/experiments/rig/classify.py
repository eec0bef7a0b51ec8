"""Classify a recorded or simulated rig response with the classes of seed 003 Fig. 2 (Taylor &
Thomas 2002): damped oscillation, monotonic damping, monotonic divergence, divergent oscillation.

The wingbeat is removed by a zero-phase low-pass filter on the samples resampled to their median
step; then an exponential envelope c + A e^(sigma t) cos(omega t + phi) and a monotonic
c + A e^(sigma t) are fitted by least squares; the oscillatory fit is kept when it explains the
response clearly better and shows at least one slow period. The growth rate sigma [1/s] gives the
sign. The thesis's camera loop samples at 17-20 Hz (<= 50 ms, seed 004 Sec. 4.2), below the
Nyquist rate of its 12-18 Hz wingbeat: the wingbeat aliases to |f_w - k f_s|, which a low-pass
removes only when that alias lies above the slow band ("sampling" in the result says which).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flapdyn.errors import InputError

CLASSES = ("damped oscillation", "monotonic damping", "monotonic divergence", "divergent oscillation")
CUTOFF_HZ = 3.0                 # low-pass cutoff: above the rig's ~1 Hz slow modes
OSCILLATION_GAIN = 0.5          # the oscillatory fit must leave < this fraction of the monotonic residual
WAVEFORM_SAMPLES = 10           # samples per wingbeat needed to resolve its waveform (not only its frequency)
LOG_COLUMNS = ("host_time_s", "device_time_ms", "gamma_deg", "theta_deg")   # the log of experiments/rig/log.py
REQUIRED_COLUMNS = {"host_time_s", "gamma_deg"}


@dataclass(frozen=True)
class Classification:
    """Class and growth rate of a rig response.

    Attributes
    ----------
    label : str
        One of ``CLASSES``: damped oscillation, monotonic damping, monotonic divergence, divergent
        oscillation.
    growth_rate : float
        sigma of the fitted envelope [1/s].
    frequency_hz : float or None
        Slow oscillation frequency [Hz] (None when monotonic).
    equilibrium : float
        Fitted equilibrium c [deg].
    residual : float
        rms of the fit [deg].
    sampling : dict
        What the sampling rate can and cannot resolve (:func:`sampling_limits`).

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
       Sec. 4.5.
    """
    label: str                  # one of CLASSES
    growth_rate: float          # sigma [1/s] of the envelope
    frequency_hz: float | None  # slow oscillation frequency (None when monotonic)
    equilibrium: float          # fitted c [input units, deg]
    residual: float             # rms of the fit [deg]
    sampling: dict              # what the sampling rate can and cannot resolve

    def as_dict(self) -> dict:
        return {"class": self.label, "growth_rate_1_s": self.growth_rate, "frequency_hz": self.frequency_hz,
                "equilibrium_deg": self.equilibrium, "residual_rms_deg": self.residual, "sampling": self.sampling}


def sampling_limits(rate_hz: float, wingbeat_hz: float | None = None, cutoff_hz: float = CUTOFF_HZ) -> dict:
    """What a sampling rate resolves: Nyquist frequency, the wingbeat's alias, whether the low-pass removes it.

    Parameters
    ----------
    rate_hz : float
        Sampling rate [Hz].
    wingbeat_hz : float, optional
        Wingbeat frequency [Hz].
    cutoff_hz : float
        Low-pass cutoff of the slow band [Hz].

    Returns
    -------
    dict
        ``rate_hz``, ``nyquist_hz``, ``slow_band_hz``, ``rate_needed_for_wingbeat_hz`` [Hz], and with
        a wingbeat ``wingbeat_alias_hz`` |f_w - k f_s| [Hz], ``wingbeat_removed``; ``note`` in words.
    """
    nyquist = 0.5 * rate_hz
    out = {"rate_hz": rate_hz, "nyquist_hz": nyquist, "slow_band_hz": min(cutoff_hz, nyquist),
           "rate_needed_for_wingbeat_hz": None if wingbeat_hz is None else WAVEFORM_SAMPLES * wingbeat_hz}
    if wingbeat_hz is None:
        out["note"] = (f"resolves the slow response up to {min(cutoff_hz, nyquist):.3g} Hz; a wingbeat above "
                       f"{nyquist:.3g} Hz aliases (give --wingbeat to check where)")
        return out
    alias = abs(wingbeat_hz - round(wingbeat_hz / rate_hz) * rate_hz)
    removable = alias > min(cutoff_hz, nyquist)
    out.update({"wingbeat_hz": wingbeat_hz, "wingbeat_alias_hz": alias, "wingbeat_removed": bool(removable)})
    resolved = "resolved" if wingbeat_hz < nyquist else f"not resolved (aliased to {alias:.3g} Hz)"
    out["note"] = (f"wingbeat {wingbeat_hz:g} Hz {resolved}; "
                   + ("its alias lies above the slow band and is filtered out" if removable else
                      "its alias falls in the slow band and cannot be separated from the body response")
                   + f"; resolving the wingbeat needs >= {WAVEFORM_SAMPLES * wingbeat_hz:g} Hz")
    return out


def _uniform(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    keep = np.isfinite(t) & np.isfinite(y)
    t, y = t[keep], y[keep]
    if len(t) < 12:
        raise InputError("log samples", len(t), "need >= 12 finite samples")
    order = np.argsort(t)
    t, y = t[order], y[order]
    dt = float(np.median(np.diff(t)))
    if not dt > 0:
        raise InputError("time", dt, "sample times must increase (median step > 0 s)")
    grid = np.arange(t[0], t[-1] + 0.5 * dt, dt)
    return grid, np.interp(grid, t, y), 1.0 / dt


def remove_wingbeat(y: np.ndarray, rate_hz: float, cutoff_hz: float = CUTOFF_HZ) -> np.ndarray:
    """Zero-phase 4th-order Butterworth low-pass of uniform samples.

    Nothing is done when the cutoff is at or above the Nyquist frequency.

    Parameters
    ----------
    y : numpy.ndarray
        Uniform samples (any unit).
    rate_hz : float
        Sampling rate [Hz].
    cutoff_hz : float
        Cutoff [Hz].

    Returns
    -------
    numpy.ndarray
        The filtered samples.
    """
    from scipy.signal import butter, sosfiltfilt

    if cutoff_hz >= 0.45 * rate_hz:
        return y
    sos = butter(4, cutoff_hz / (0.5 * rate_hz), output="sos")
    return sosfiltfilt(sos, y, padlen=min(3 * 9, len(y) - 1))


def _fit(model, t, y, p0):
    from scipy.optimize import least_squares

    fit = least_squares(lambda p: model(t, p) - y, p0, method="lm", max_nfev=4000)
    return fit.x, float(np.sqrt(np.mean(fit.fun ** 2)))


def _monotonic(t, p):
    return p[0] + p[1] * np.exp(p[2] * t)


def _oscillatory(t, p):
    return p[0] + p[1] * np.exp(p[2] * t) * np.cos(p[3] * t + p[4])


def _starts(t, y):
    """Start values: end level, log slope of the deviation, FFT peak of the detrended signal."""
    c = y[-max(3, len(y) // 10):].mean()
    dev = np.abs(y - c) + 1e-3
    half = len(t) // 2
    sigma = float(np.log(dev[half:].mean() / dev[:half].mean()) / max(t[half] - t[0], 1e-9))
    spec = np.abs(np.fft.rfft((y - np.polyval(np.polyfit(t, y, 1), t)) * np.hanning(len(y))))
    freqs = np.fft.rfftfreq(len(y), t[1] - t[0])
    peak = freqs[1 + int(np.argmax(spec[1:]))]
    return c, sigma, 2.0 * math.pi * peak


def classify_response(t, y, *, wingbeat_hz: float | None = None, cutoff_hz: float = CUTOFF_HZ) -> Classification:
    """Class and growth rate of a response sampled at times t (any spacing).

    The response is resampled uniformly, low-passed (:func:`remove_wingbeat`) and fitted by a
    monotonic and an oscillatory exponential; the better one (by ``OSCILLATION_GAIN``, with at least
    one period) decides.

    Parameters
    ----------
    t : array_like
        Sample times [s], increasing.
    y : array_like
        Response [deg] (at least 12 finite samples).
    wingbeat_hz : float, optional
        Wingbeat frequency [Hz], to report its aliasing.
    cutoff_hz : float
        Low-pass cutoff [Hz].

    Returns
    -------
    Classification
        Label, growth rate [1/s], frequency [Hz], equilibrium and residual [deg].

    Raises
    ------
    InputError
        With fewer than 12 finite samples or times that do not increase.
    """
    grid, values, rate = _uniform(np.asarray(t, dtype=float), np.asarray(y, dtype=float))
    slow = remove_wingbeat(values, rate, cutoff_hz)
    s = grid - grid[0]
    c, sigma, omega = _starts(s, slow)
    span = s[-1]
    mono = min((_fit(_monotonic, s, slow, [c0, slow[0] - c0, sg]) for c0, sg in
                ((c, sigma), (slow[0], abs(sigma) + 0.1), (slow[0], -abs(sigma) - 0.1))), key=lambda r: r[1])
    amp = 0.5 * np.ptp(slow[: max(4, len(slow) // 4)])
    osc = _fit(_oscillatory, s, slow, [c, amp, sigma, omega, 0.0])
    periods = abs(osc[0][3]) * span / (2.0 * math.pi)
    oscillating = osc[1] < OSCILLATION_GAIN * mono[1] and periods >= 1.0
    p, rms = osc if oscillating else mono
    growth = float(p[2])
    label = (CLASSES[3] if growth > 0 else CLASSES[0]) if oscillating else (CLASSES[2] if growth > 0 else CLASSES[1])
    freq = abs(float(p[3])) / (2.0 * math.pi) if oscillating else None
    return Classification(label, growth, freq, float(p[0]), rms, sampling_limits(rate, wingbeat_hz, cutoff_hz))


def read_log(path: str | Path, signal: str = "theta") -> tuple[np.ndarray, np.ndarray]:
    """Times and angle of an acquisition log CSV (host_time_s, device_time_ms, gamma_deg, theta_deg).

    Device times are used when every row has one and they only increase, host times otherwise; a
    partial last line, as a kill leaves, is dropped.

    Parameters
    ----------
    path : str or pathlib.Path
        The log.
    signal : {"theta", "gamma"}
        Which angle.

    Returns
    -------
    t : numpy.ndarray
        Times [s].
    y : numpy.ndarray
        Angle [deg].

    Raises
    ------
    InputError
        For an unknown signal, a missing file, a wrong header or an empty column.
    """
    if signal not in ("theta", "gamma"):
        raise InputError("signal", signal, "allowed: theta, gamma")
    path = Path(path)
    if not path.is_file():
        raise InputError("log", str(path), "must be an existing CSV file")
    text = path.read_text(encoding="utf-8")
    if text and not text.endswith("\n"):
        text = text[:text.rfind("\n") + 1]     # a log cut by a kill: its last, partial line is dropped
    reader = csv.DictReader(io.StringIO(text, newline=""))
    if reader.fieldnames is None or not REQUIRED_COLUMNS <= set(reader.fieldnames):
        raise InputError("log header", ",".join(reader.fieldnames or []), f"must hold {','.join(LOG_COLUMNS)}")
    rows = [r for r in reader if None not in r.values()]       # rows with every field

    def column(name, scale=1.0):
        return np.array([float(r[name]) * scale if r.get(name, "").strip() else np.nan for r in rows])
    device = column("device_time_ms", 1e-3)
    usable = len(rows) > 1 and np.all(np.isfinite(device)) and np.all(np.diff(device) > 0)   # a reset restarts them
    t = device if usable else column("host_time_s")
    y = column(f"{signal}_deg")
    if not np.any(np.isfinite(y)):
        raise InputError(f"{signal}_deg", "empty", "the log has no values in this column (try --signal gamma)")
    return t, y
