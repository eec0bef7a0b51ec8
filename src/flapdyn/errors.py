"""One error type for user mistakes: it names the field, the value and what is allowed."""

from __future__ import annotations

import math


class InputError(ValueError):
    """A user-supplied value is out of its allowed range, of the wrong type, or unknown.

    ``str(err)`` is a single line: ``<field> = <value>: <allowed>``. A subclass of ValueError.

    Parameters
    ----------
    field : str
        The input's name, as the user wrote it (a dotted flyer-file key, a CLI option, ...).
    value : object
        The offending value (shown cut to 80 characters, 400 for a string).
    allowed : str
        What is allowed, in plain words.

    Attributes
    ----------
    field, value, allowed
        The arguments, as given.
    """

    def __init__(self, field: str, value, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {_show(value)}: {allowed}")


def _show(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    text = repr(value)
    limit = 400 if isinstance(value, str) else 80      # a path is shown whole; a long list is cut
    return text if len(text) <= limit else text[:limit - 3] + "..."


class NumericalFailure(RuntimeError):
    """A computation that could not finish for values inside the allowed ranges.

    For example an overflow or a solver that cannot continue: a reported result, with the stage
    and the reason. A subclass of RuntimeError; ``str(err)`` is ``<stage> failed numerically:
    <reason>``.

    Parameters
    ----------
    stage : str
        The computation that failed (e.g. "trim", "periodic orbit").
    reason : str
        Why, in plain words.

    Attributes
    ----------
    stage, reason
        The arguments, as given.
    """

    def __init__(self, stage: str, reason: str):
        self.stage = stage
        self.reason = reason
        super().__init__(f"{stage} failed numerically: {reason}")


def require_number(field: str, value, *, low=None, high=None, low_open=True, high_open=True,
                   unit: str = "") -> float:
    """Return ``value`` as a finite float inside (low, high); raise InputError otherwise.

    Parameters
    ----------
    field : str
        Name of the input, for the message.
    value : object
        The value to check (bool is refused).
    low, high : float, optional
        Bounds [``unit``]; None means unbounded on that side.
    low_open, high_open : bool
        Whether each bound is excluded; default True (open bounds).
    unit : str
        Unit named in the message.

    Returns
    -------
    float
        ``float(value)``.

    Raises
    ------
    InputError
        If ``value`` is not a real number, not finite, or outside the bounds.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(field, value, f"must be a number{_range_text(low, high, low_open, high_open, unit)}")
    x = float(value)
    if not math.isfinite(x):
        raise InputError(field, value, f"must be a finite number{_range_text(low, high, low_open, high_open, unit)}")
    bad_low = low is not None and (x <= low if low_open else x < low)
    bad_high = high is not None and (x >= high if high_open else x > high)
    if bad_low or bad_high:
        raise InputError(field, x, f"allowed{_range_text(low, high, low_open, high_open, unit)}")
    return x


def _range_text(low, high, low_open, high_open, unit) -> str:
    if low is None and high is None:
        return ""
    u = f" {unit}" if unit else ""
    if high is None:
        return f" {'>' if low_open else '>='} {low:g}{u}"
    if low is None:
        return f" {'<' if high_open else '<='} {high:g}{u}"
    lb = "(" if low_open else "["
    hb = ")" if high_open else "]"
    return f" in {lb}{low:g}, {high:g}{hb}{u}"
