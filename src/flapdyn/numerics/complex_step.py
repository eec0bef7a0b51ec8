"""The complex step (Squire & Trapp 1998; Martins, Sturdza & Alonso 2003): for f analytic in x,
f(x + i h e_j) = f(x) + i h df/dx_j + O(h^2), so Im f / h is the derivative to machine precision
with no subtractive cancellation, and Re f is f(x) itself (the O(h^2) error vanishes in double
precision for h = 1e-30). One constant and one probe/split pair serve every layer (load
linearization, averaging, Floquet), plus complex-safe replacements for abs and hypot, which
branch on the real part so that the identity above still holds."""

from __future__ import annotations

import numpy as np

COMPLEX_STEP = 1e-30


def probe(x, columns=None, *, base: bool = True) -> np.ndarray:
    """Complex-step probes of the states x (..., n): (..., k, n) with row 0 equal to x (if
    ``base``) and the rows after it x + i h e_j for j in ``columns`` (default: all n)."""
    x = np.asarray(x)
    n = x.shape[-1]
    columns = range(n) if columns is None else columns
    steps = np.zeros((len(columns), n))
    steps[np.arange(len(columns)), list(columns)] = COMPLEX_STEP
    rows = np.vstack([np.zeros((1, n)), steps]) if base else steps
    return x[..., None, :] + 1j * rows


def split(values, *, base: bool = True, axis: int = -2) -> tuple[np.ndarray, np.ndarray]:
    """(value, jacobian) from a function evaluated at ``probe`` rows: ``values`` has the probe axis
    at ``axis`` and the function's outputs on the last axis (..., k, m); returns the value
    (..., m) (real part of the first row) and the Jacobian (..., m, k') with J[i, j] = d f_i /
    d x_j over the probed columns."""
    values = np.moveaxis(np.asarray(values), axis, -2)
    value = values[..., 0, :].real
    steps = values[..., 1:, :] if base else values
    return value, np.swapaxes(steps.imag / COMPLEX_STEP, -1, -2)


def cs_abs(x):
    """|x| with the derivative sign(Re x); for real input this is np.abs."""
    if not np.iscomplexobj(x):
        return np.abs(x)
    return np.where(x.real < 0, -x, x)


def cs_hypot(a, b):
    """sqrt(a^2 + b^2) for the complex step: real part hypot(Re a, Re b), imaginary part its
    first-order variation; 0 + 0i where both real parts vanish (the subgradient used at a
    stroke reversal, where every load that multiplies it vanishes too). From s = a^2 + b^2:
    Re s = (Re a)^2 + (Re b)^2 to the last bit (the O(h^2) parts of the squares fall below its
    rounding unless the speed is under 1e-22, where it is clipped at 0), and Im s / (2 |.|) is
    the variation. Written with sqrt, not np.hypot (several times slower; the loads' speeds are
    far from overflow)."""
    if not (np.iscomplexobj(a) or np.iscomplexobj(b)):
        return np.sqrt(a * a + b * b)
    with np.errstate(invalid="ignore", divide="ignore"):     # inf * inf in a complex square: as hypot, no warning
        s = np.asarray(a * a + b * b, dtype=complex)
        size = s.real                                # a view: Re s becomes the hypot in place
        np.sqrt(np.maximum(size, 0.0, out=size), out=size)
        twice = np.add(size, size, out=np.empty(size.shape))
        twice[twice == 0.0] = np.inf                 # zero speed: zero variation
        s.imag /= twice
    return s
