"""The points of a parameter study: which values the swept flyer fields take at each point.

Three designs, each over dotted flyer fields (``kinematics.frequency``, ``body.mass``, ...; see
``points.sweepable_fields``):

- ``GridDesign``: the product of one value list per parameter. Points are numbered in C order
  (the first parameter varies slowest, as ``itertools.product``), so the results reshape to one
  axis per parameter.
- ``ZipDesign``: equal-length value lists taken side by side (point i has the i-th value of
  every list).
- ``RandomDesign``: Monte-Carlo draws, ``Uniform(low, high)`` or ``TruncatedNormal(mean, sd,
  low, high)`` (scipy.stats.truncnorm by inverse CDF) per parameter, ``samples`` points, one
  integer ``seed``. The draws come in fixed blocks of ``block`` points, block b from
  ``numpy.random.SeedSequence(seed, spawn_key=(b,))`` (the b-th child of ``SeedSequence(seed)``),
  so the value of a point depends only on (seed, block, its index), never on how the points are
  chunked, which worker draws them or in which order; and a larger ``samples`` keeps the first
  points' values.

Every design knows its number of points (``len``), gives the assignments (parameter -> float
array) of any set of point indices, streams the parameter coordinates of all points in blocks
(``blocks``; ``coords`` gives them whole, for small designs), and round-trips through a JSON-able
dictionary (``to_dict`` / ``design_from_dict``), which the sweep store keeps to check that a
resumed study is the same one.

No design holds its points: a grid holds one value list per parameter, a zip its lists, a random
design its distributions (its draws come block by block). A ``START:STOP:NUM`` list of more than
LAZY_VALUES values is kept as its formula (``Linspace``: values by index, equal bit for bit to
``numpy.linspace``; JSON ``{"linspace": [START, STOP, NUM]}``), so that a 10^9-point grid costs a few
bytes until its points are asked for; shorter lists are plain arrays (JSON lists).

The text forms used by ``flapdyn sweep`` (``parse_grid``, ``parse_zip``, ``parse_random``):

- grid and zip values: ``FIELD=START:STOP:NUM`` (``numpy.linspace``, NUM >= 1) or
  ``FIELD=v1,v2,...`` (one value is a one-point list);
- random: ``FIELD=uniform:LOW:HIGH`` or ``FIELD=normal:MEAN:SD:LOW:HIGH``.

Values must be finite and bounds ordered; mistakes raise flapdyn.errors.InputError naming the
field, the value and what is allowed. Whether a value makes sense for the model (a negative
mass) is the model's business: such a point is evaluated and recorded as failed, with its reason.
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np

from flapdyn.errors import InputError
from flapdyn.studies.sweep.points import ALIASES, check_parameter

KINDS = ("grid", "zip", "random")
MAX_POINTS = 10**9          # a study's store holds every point: beyond this it is a typo, not a study
RANDOM_BLOCK = 4096         # points per random-draw block (part of a random design's identity)
LAZY_VALUES = 65536         # a START:STOP:NUM list longer than this is kept as its formula (Linspace)
_CACHE_BLOCKS = 4


class Linspace:
    """``numpy.linspace(start, stop, num)`` kept as its formula: ``len``, values by index
    (``take``, ``[...]``), equal bit for bit to numpy's (i * step + start, the last value stop),
    without building the array; ``numpy.asarray`` builds it."""

    def __init__(self, start: float, stop: float, num: int):
        self.start, self.stop, self.num = float(start), float(stop), int(num)
        if self.num < 1:
            raise ValueError("num must be >= 1")
        self.step = (self.stop - self.start) / (self.num - 1) if self.num > 1 else 0.0

    def __len__(self) -> int:
        return self.num

    @property
    def size(self) -> int:
        return self.num

    @property
    def nbytes(self) -> int:
        return 0

    def take(self, indices) -> np.ndarray:
        idx = np.asarray(indices, dtype=np.int64)
        if idx.size and (idx.min() < 0 or idx.max() >= self.num):
            raise IndexError(f"index out of range 0..{self.num - 1}")
        if self.num == 1:
            return np.full(idx.shape, self.start)
        y = idx.astype(np.float64).reshape(-1)
        if self.step == 0:
            y = y / (self.num - 1) * (self.stop - self.start)
        else:
            y *= self.step
        y += self.start
        y[idx.reshape(-1) == self.num - 1] = self.stop
        return y.reshape(idx.shape)

    def __getitem__(self, key):
        if isinstance(key, slice):
            return self.take(np.arange(*key.indices(self.num)))
        if isinstance(key, (int, np.integer)):
            k = int(key) + (self.num if key < 0 else 0)
            return float(self.take([k])[0])
        return self.take(key)

    def __array__(self, dtype=None, copy=None):
        out = np.linspace(self.start, self.stop, self.num)
        return out if dtype is None else out.astype(dtype)

    def min(self) -> float:
        return min(self.start, self.stop)

    def max(self) -> float:
        return max(self.start, self.stop)

    def distinct(self) -> bool:
        """Whether the num values are distinct in float64 (consecutive values further apart than
        the rounding of i * step + start)."""
        if self.num == 1:
            return True
        scale = max(abs(self.start), abs(self.stop), abs(self.step) * (self.num - 1))
        return abs(self.step) > 4 * float(np.spacing(scale))

    def to_json(self) -> dict:
        return {"linspace": [self.start, self.stop, self.num]}

    def __eq__(self, other) -> bool:
        return isinstance(other, Linspace) and (self.start, self.stop, self.num) == (other.start, other.stop, other.num)

    def __hash__(self):
        return hash((self.start, self.stop, self.num))

    def __repr__(self) -> str:
        return f"Linspace({self.start!r}, {self.stop!r}, {self.num})"


def _axis_json(values):
    return values.to_json() if isinstance(values, Linspace) else [float(x) for x in values]


def _axis_from_json(values):
    if isinstance(values, dict) and "linspace" in values:
        start, stop, num = values["linspace"]
        return Linspace(start, stop, num)
    return values


def _take(values, idx):
    return values.take(idx) if isinstance(values, Linspace) else values[idx]


def _same_values(a, b) -> bool:
    if isinstance(a, Linspace) and isinstance(b, Linspace):
        return a == b
    return len(a) == len(b) and np.array_equal(np.asarray(a), np.asarray(b))


def _field(flag: str | None, name: str) -> str:
    return f"{flag} {name}" if flag else name


def _check_names(names, flag: str | None) -> None:
    """Each name a sweepable field, no name twice, no two names setting the same flyer field."""
    if not names:
        raise InputError(flag or "design", "no parameters", "give at least one swept field")
    owner = {}
    for name in names:
        check_parameter_for(flag, name)
        for target in ALIASES.get(name, (name,)):
            if target in owner:
                other = owner[target]
                why = "given twice" if other == name else f"sets {target}, as {other} does"
                raise InputError(flag or "design", name, f"{why}; sweep each flyer field once")
            owner[target] = name


def _values_array(name: str, values, flag: str | None):
    if isinstance(values, Linspace):
        for what, x in (("START", values.start), ("STOP", values.stop)):
            if not math.isfinite(x):
                raise InputError(_field(flag, name), x, f"{what} must be a finite number")
        return values
    try:
        arr = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(_field(flag, name), values, "must be a list of numbers") from None
    if arr.size == 0:
        raise InputError(_field(flag, name), list(values), "give at least one value")
    bad = ~np.isfinite(arr)
    if bad.any():
        raise InputError(_field(flag, name), float(arr[bad][0]), "every value must be a finite number")
    return arr


class Design:
    """The points of a study (base class of GridDesign, ZipDesign and RandomDesign).

    A design holds value lists or distributions, never its points: ``len(design)`` points,
    numbered 0 .. len - 1, whose values come when asked (``assignments``, ``chunk``, ``blocks``).

    Attributes
    ----------
    kind : {'grid', 'zip', 'random'}
        The design's kind (the store's ``design_kind`` attribute).
    parameters : tuple of str
        The swept flyer fields (dotted keys of the flyer files), in order.
    """

    kind: str = ""
    parameters: tuple[str, ...] = ()

    def __len__(self) -> int:
        return self.n_points

    @property
    def n_points(self) -> int:
        raise NotImplementedError

    def assignments(self, indices) -> dict[str, np.ndarray]:
        """The parameter values at some points.

        Parameters
        ----------
        indices : array_like of int, slice or range
            Point indices (any order, repeats allowed).

        Returns
        -------
        dict of str to numpy.ndarray
            Parameter -> float values (one per index), in the units of the flyer field.

        Raises
        ------
        IndexError
            If an index lies outside 0 .. len - 1.
        """
        raise NotImplementedError

    def chunk(self, start: int, stop: int) -> dict[str, np.ndarray]:
        """``assignments`` of the points start .. stop - 1 (stop clipped to ``len``)."""
        return self.assignments(np.arange(start, min(stop, self.n_points)))

    def coords(self) -> dict[str, np.ndarray]:
        """Parameter -> values at every point (length ``len(self)``), built whole: for small
        designs; ``blocks`` streams them."""
        return self.assignments(np.arange(self.n_points))

    def blocks(self, size: int, start: int = 0, stop: int | None = None):
        """Yield (first, last + 1, assignments) for consecutive blocks of ``size`` points from
        ``start`` to ``stop`` (default: every point): the coordinates without building them whole."""
        stop = self.n_points if stop is None else min(stop, self.n_points)
        for first in range(start, stop, size):
            last = min(first + size, stop)
            yield first, last, self.chunk(first, last)

    def memory_bytes(self) -> int:
        """Bytes the design itself holds (value lists, random-draw cache), not its points."""
        return 0

    def to_dict(self) -> dict:
        """A JSON-able description that ``design_from_dict`` turns back into the same design."""
        raise NotImplementedError

    def describe(self) -> str:
        """One line for people: the kind, the parameters with their ranges, the number of points."""
        raise NotImplementedError

    def __eq__(self, other) -> bool:
        """The same points in the same order (a list and the Linspace of the same values are equal)."""
        if not isinstance(other, Design) or (self.kind, self.parameters) != (other.kind, other.parameters):
            return False
        if self.kind == "random":
            return self.to_dict() == other.to_dict()
        mine, theirs = self._lists(), other._lists()
        return all(_same_values(mine[k], theirs[k]) for k in self.parameters)

    def __hash__(self):
        return hash((self.kind, self.parameters, self.n_points))

    def _lists(self) -> dict:
        return {}

    def __repr__(self) -> str:
        return f"<{type(self).__name__}: {self.describe()}>"

    def _indices(self, indices) -> np.ndarray:
        if isinstance(indices, slice):
            indices = range(*indices.indices(self.n_points))
        idx = np.asarray(indices, dtype=np.int64).reshape(-1)
        if idx.size and (idx.min() < 0 or idx.max() >= self.n_points):
            raise IndexError(f"point index out of range 0..{self.n_points - 1}")
        return idx


class GridDesign(Design):
    """A full-factorial design: every combination of one value list per swept flyer field.

    Points are numbered in C order (the first parameter varies slowest, as
    ``itertools.product``), so a study's results reshape to one dimension per parameter
    (``open_sweep`` does it).

    Parameters
    ----------
    axes : dict
        Flyer field (dotted key, e.g. ``"kinematics.frequency"``; ``flapdyn sweep --list-fields``)
        -> its values: a sequence of finite floats in the field's units (SI; degrees for keys
        ending in ``_deg``), or ``{"linspace": [start, stop, num]}``. The values of one axis must
        be distinct.
    flag : str, optional
        The command-line option the axes came from, named in error messages.

    Attributes
    ----------
    axes : dict
        Parameter -> values (an array, or a ``Linspace`` for more than LAZY_VALUES values).
    parameters : tuple of str
        The swept fields, in the given order.
    shape : tuple of int
        Values per axis; ``len(design) == prod(shape)``.

    Raises
    ------
    InputError
        If a field is not a sweepable flyer field or is given twice, a value is not finite, an
        axis repeats a value or is empty, or the grid has more than MAX_POINTS (10^9) points.

    See Also
    --------
    ZipDesign : Value lists side by side.
    RandomDesign : Monte-Carlo draws.
    run_sweep : Run a study over a design.

    Examples
    --------
    >>> from flapdyn import GridDesign
    >>> d = GridDesign({"kinematics.frequency": [20.0, 25.0, 30.0], "body.hinge_chord_fraction": [0.2, 0.3]})
    >>> len(d), d.shape
    (6, (3, 2))
    >>> d.chunk(0, 2)["body.hinge_chord_fraction"]
    array([0.2, 0.3])
    """

    kind = "grid"

    def __init__(self, axes: dict, *, flag: str | None = None):
        names = list(axes)
        _check_names(names, flag)
        self.axes = {}
        for name in names:
            arr = _values_array(name, _axis_from_json(axes[name]), flag)
            if isinstance(arr, Linspace):
                if not arr.distinct():
                    raise InputError(_field(flag, name), f"{arr.start:g}:{arr.stop:g}:{arr.num}", "a grid axis needs "
                                     "distinct values (these are closer than float64 resolves); use fewer values")
            elif np.unique(arr).size != arr.size:
                dup = next(v for v in arr if np.count_nonzero(arr == v) > 1)
                raise InputError(_field(flag, name), float(dup), "a grid axis needs distinct values (this one is "
                                 "repeated); use a zip design for a list of points")
            self.axes[name] = arr
        self.parameters = tuple(names)
        self.shape = tuple(len(a) for a in self.axes.values())
        n = math.prod(self.shape)
        if n > MAX_POINTS:
            raise InputError(flag or "grid", " x ".join(map(str, self.shape)), f"{n} points; allowed at most "
                             f"{MAX_POINTS:.0e}")
        self._n = n

    @property
    def n_points(self) -> int:
        return self._n

    def assignments(self, indices) -> dict[str, np.ndarray]:
        idx = self._indices(indices)
        subs = np.unravel_index(idx, self.shape) if idx.size else [idx] * len(self.shape)
        return {name: _take(self.axes[name], s) for name, s in zip(self.parameters, subs)}

    def axis(self, name: str) -> np.ndarray:
        """The values of the axis of parameter ``name`` as a float array (a Linspace built)."""
        return np.asarray(self.axes[name], dtype=float)

    def memory_bytes(self) -> int:
        return sum(int(getattr(v, "nbytes", 0)) for v in self.axes.values())

    def _lists(self) -> dict:
        return self.axes

    def to_dict(self) -> dict:
        return {"kind": "grid", "axes": {k: _axis_json(v) for k, v in self.axes.items()}}

    def describe(self) -> str:
        parts = [f"{k} ({len(v)} value{'s' if len(v) != 1 else ''}, {_span(v)})" for k, v in self.axes.items()]
        return f"grid over {' x '.join(parts)} = {self.n_points} points"


class ZipDesign(Design):
    """Equal-length value lists taken side by side: point i has the i-th value of every list.

    Parameters
    ----------
    values : dict
        Flyer field -> values (a sequence of finite floats in the field's units, or
        ``{"linspace": [start, stop, num]}``); every list of the same length.
    flag : str, optional
        The command-line option the lists came from, named in error messages.

    Raises
    ------
    InputError
        If a field is not sweepable or is given twice, a value is not finite, or the lists
        differ in length.
    """

    kind = "zip"

    def __init__(self, values: dict, *, flag: str | None = None):
        names = list(values)
        _check_names(names, flag)
        self.values = {name: _values_array(name, _axis_from_json(values[name]), flag) for name in names}
        lengths = {name: len(v) for name, v in self.values.items()}
        if len(set(lengths.values())) > 1:
            first = names[0]
            other = next(n for n in names if lengths[n] != lengths[first])
            raise InputError(_field(flag, other), f"{lengths[other]} values",
                             f"zipped lists must have equal lengths ({first} has {lengths[first]})")
        self.parameters = tuple(names)
        self._n = lengths[names[0]]
        if self._n > MAX_POINTS:
            raise InputError(flag or "zip", self._n, f"allowed at most {MAX_POINTS:.0e} points")

    @property
    def n_points(self) -> int:
        return self._n

    def assignments(self, indices) -> dict[str, np.ndarray]:
        idx = self._indices(indices)
        return {k: _take(v, idx) for k, v in self.values.items()}

    def memory_bytes(self) -> int:
        return sum(int(getattr(v, "nbytes", 0)) for v in self.values.values())

    def _lists(self) -> dict:
        return self.values

    def to_dict(self) -> dict:
        return {"kind": "zip", "values": {k: _axis_json(v) for k, v in self.values.items()}}

    def describe(self) -> str:
        return f"zipped lists of {', '.join(self.parameters)} = {self.n_points} points"


class Uniform:
    """The uniform distribution on [low, high), for RandomDesign.

    Parameters
    ----------
    low, high : float
        Bounds, in the units of the swept field; finite, low < high.
    field : str, optional
        The name errors give.

    Raises
    ------
    InputError
        If a bound is not finite or low >= high.
    """

    name = "uniform"

    def __init__(self, low: float, high: float, *, field: str = "uniform"):
        self.low, self.high = _finite(field, "LOW", low), _finite(field, "HIGH", high)
        if not self.low < self.high:
            raise InputError(field, f"uniform:{self.low:g}:{self.high:g}", "allowed: LOW < HIGH")

    def ppf(self, u: np.ndarray) -> np.ndarray:
        return self.low + (self.high - self.low) * u

    def to_dict(self) -> dict:
        return {"distribution": "uniform", "low": self.low, "high": self.high}

    def describe(self) -> str:
        return f"uniform on [{self.low:g}, {self.high:g}]"


class TruncatedNormal:
    """The normal distribution N(mean, sd) truncated to [low, high], for RandomDesign.

    Drawn by inverse CDF (``scipy.stats.truncnorm.ppf``) of the design's uniforms.

    Parameters
    ----------
    mean, sd : float
        Mean and standard deviation of the untruncated normal, in the units of the field; sd > 0.
    low, high : float
        Truncation bounds; low < high, not more than about 38 sd into the tail.
    field : str, optional
        The name errors give.

    Raises
    ------
    InputError
        If a value is not finite, sd <= 0, low >= high, or the bounds lie too far in the tail.
    """

    name = "normal"

    def __init__(self, mean: float, sd: float, low: float, high: float, *, field: str = "normal"):
        self.mean, self.sd = _finite(field, "MEAN", mean), _finite(field, "SD", sd)
        self.low, self.high = _finite(field, "LOW", low), _finite(field, "HIGH", high)
        text = f"normal:{self.mean:g}:{self.sd:g}:{self.low:g}:{self.high:g}"
        if not self.sd > 0:
            raise InputError(field, text, "allowed: SD > 0")
        if not self.low < self.high:
            raise InputError(field, text, "allowed: LOW < HIGH")
        from scipy.stats import truncnorm

        a, b = (self.low - self.mean) / self.sd, (self.high - self.mean) / self.sd
        self._dist = truncnorm(a, b, loc=self.mean, scale=self.sd)
        if not math.isfinite(float(self._dist.ppf(0.5))):
            raise InputError(field, text, "the bounds lie too far in the tail of the normal (more than ~38 SD "
                             "from the mean): narrow SD or use uniform")

    def ppf(self, u: np.ndarray) -> np.ndarray:
        return np.clip(self._dist.ppf(u), self.low, self.high)

    def to_dict(self) -> dict:
        return {"distribution": "normal", "mean": self.mean, "sd": self.sd, "low": self.low, "high": self.high}

    def describe(self) -> str:
        return f"normal({self.mean:g}, {self.sd:g}) in [{self.low:g}, {self.high:g}]"

    def __getstate__(self):
        return {k: v for k, v in self.__dict__.items() if k != "_dist"}

    def __setstate__(self, state):
        self.__init__(state["mean"], state["sd"], state["low"], state["high"])


def distribution_from_dict(d: dict, field: str = "distribution"):
    kind = d.get("distribution")
    if kind == "uniform":
        return Uniform(d["low"], d["high"], field=field)
    if kind == "normal":
        return TruncatedNormal(d["mean"], d["sd"], d["low"], d["high"], field=field)
    raise InputError(field, kind, "allowed distributions: uniform, normal")


class RandomDesign(Design):
    """Monte-Carlo draws of the swept fields, reproducible whatever the chunking.

    Block b of ``block`` points is drawn from ``numpy.random.SeedSequence(seed, spawn_key=(b,))``:
    one uniform per parameter and point (parameters in the given order), mapped through the
    distribution's inverse CDF. A point's value depends only on (seed, block, its index).

    Parameters
    ----------
    distributions : dict
        Flyer field -> Uniform or TruncatedNormal.
    samples : int
        Number of points, 1 .. MAX_POINTS.
    seed : int, optional
        Seed >= 0 (default 0).
    block : int, optional
        Points per draw block (default RANDOM_BLOCK = 4096; part of the design's identity).
    flag : str, optional
        The command-line option the distributions came from, named in error messages.

    Raises
    ------
    InputError
        If a field is not sweepable or is given twice, a distribution is of another type, or
        samples, seed or block is out of range.
    """

    kind = "random"

    def __init__(self, distributions: dict, samples: int, seed: int = 0, *, block: int = RANDOM_BLOCK,
                 flag: str | None = None):
        names = list(distributions)
        _check_names(names, flag)
        for name, dist in distributions.items():
            if not isinstance(dist, (Uniform, TruncatedNormal)):
                raise InputError(_field(flag, name), dist, "must be a Uniform or TruncatedNormal distribution")
        self.distributions = dict(distributions)
        self.parameters = tuple(names)
        self.samples = _integer("samples", samples, 1, MAX_POINTS)
        self.seed = _integer("seed", seed, 0, 2**63 - 1)
        self.block = _integer("block", block, 1, 2**24)
        self._cache = OrderedDict()

    @property
    def n_points(self) -> int:
        return self.samples

    def _block(self, b: int) -> np.ndarray:
        """(parameters, block) values of block b."""
        got = self._cache.get(b)
        if got is not None:
            self._cache.move_to_end(b)
            return got
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(int(b),)))
        u = rng.random((len(self.parameters), self.block))
        values = np.stack([self.distributions[name].ppf(u[j]) for j, name in enumerate(self.parameters)])
        self._cache[b] = values
        while len(self._cache) > _CACHE_BLOCKS:
            self._cache.popitem(last=False)
        return values

    def assignments(self, indices) -> dict[str, np.ndarray]:
        idx = self._indices(indices)
        out = np.empty((len(self.parameters), idx.size))
        blocks = idx // self.block
        for b in np.unique(blocks):
            sel = blocks == b
            out[:, sel] = self._block(int(b))[:, idx[sel] - b * self.block]
        return {name: out[j] for j, name in enumerate(self.parameters)}

    def memory_bytes(self) -> int:
        return (_CACHE_BLOCKS + 2) * len(self.parameters) * self.block * 8

    def to_dict(self) -> dict:
        return {"kind": "random", "samples": self.samples, "seed": self.seed, "block": self.block,
                "distributions": {k: d.to_dict() for k, d in self.distributions.items()}}

    def describe(self) -> str:
        parts = [f"{k} {d.describe()}" for k, d in self.distributions.items()]
        return f"{self.samples} random points (seed {self.seed}): {'; '.join(parts)}"

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_cache"] = OrderedDict()
        return state


def design_from_dict(d: dict) -> Design:
    """The design that ``Design.to_dict`` described (as a sweep store keeps it).

    Raises
    ------
    InputError
        If the kind is unknown or the description is not valid.
    """
    if not isinstance(d, dict) or d.get("kind") not in KINDS:
        raise InputError("design", d.get("kind") if isinstance(d, dict) else d, f"allowed kinds: {', '.join(KINDS)}")
    if d["kind"] == "grid":
        return GridDesign(d["axes"])
    if d["kind"] == "zip":
        return ZipDesign(d["values"])
    return RandomDesign({k: distribution_from_dict(v, k) for k, v in d["distributions"].items()},
                        d["samples"], d["seed"], block=d.get("block", RANDOM_BLOCK))


# ----------------------------------------------------------------------------------- text forms

def _split_spec(spec: str, flag: str) -> tuple[str, str]:
    if not isinstance(spec, str) or "=" not in spec:
        raise InputError(flag, spec, "write FIELD=VALUES, e.g. kinematics.frequency=20:40:11")
    name, _, text = spec.partition("=")
    name, text = name.strip(), text.strip()
    if not name or not text:
        raise InputError(flag, spec, "write FIELD=VALUES, e.g. kinematics.frequency=20:40:11")
    return name, text


def _finite(field: str, what: str, value) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, f"{what} must be a number") from None
    if not math.isfinite(x):
        raise InputError(field, value, f"{what} must be a finite number")
    return x


def _integer(field: str, value, low: int, high: int) -> int:
    if isinstance(value, bool):
        raise InputError(field, value, f"allowed: an integer in [{low}, {high:g}]")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, f"allowed: an integer in [{low}, {high:g}]") from None
    if not math.isfinite(x) or x != int(x) or not low <= int(x) <= high:
        raise InputError(field, value, f"allowed: an integer in [{low}, {high:g}]")
    return int(value) if isinstance(value, (int, np.integer)) else int(x)


def parse_values(name: str, text: str, flag: str = "grid") -> np.ndarray:
    """``START:STOP:NUM`` (linspace) or ``v1,v2,...`` -> float array."""
    return np.asarray(parse_axis(name, text, flag), dtype=float)


def parse_axis(name: str, text: str, flag: str = "grid"):
    """As parse_values, but a ``START:STOP:NUM`` list of more than LAZY_VALUES values stays a
    Linspace (its formula) instead of an array."""
    field = _field(flag, name)
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise InputError(field, text, "allowed: START:STOP:NUM (linspace, NUM an integer >= 1) or v1,v2,...")
        start, stop = _finite(field, "START", parts[0]), _finite(field, "STOP", parts[1])
        num = _integer(field, parts[2].strip(), 1, MAX_POINTS)
        return Linspace(start, stop, num) if num > LAZY_VALUES else np.linspace(start, stop, num)
    items = [s.strip() for s in text.split(",")]
    if any(not s for s in items):
        raise InputError(field, text, "allowed: v1,v2,... (numbers separated by commas, no empty item) or "
                         "START:STOP:NUM")
    return np.array([_finite(field, "each value", s) for s in items])


def _parse_specs(specs, flag: str, parse) -> dict:
    """FIELD=TEXT specs -> {field: parse(field, text, flag)}, each field checked and given once."""
    values = {}
    for spec in specs:
        name, text = _split_spec(spec, flag)
        if name in values:
            raise InputError(_field(flag, name), spec, "given twice; sweep each field once")
        check_parameter_for(flag, name)
        values[name] = parse(name, text, flag)
    return values


def _parse_lists(specs, flag: str) -> dict:
    return _parse_specs(specs, flag, parse_axis)


def check_parameter_for(flag: str | None, name: str) -> None:
    try:
        check_parameter(name)
    except InputError as exc:
        raise InputError(_field(flag, "parameter") if flag else exc.field, name, exc.allowed) from None


def parse_grid(specs, flag: str = "grid") -> GridDesign:
    """``["kinematics.frequency=20:40:11", "body.hinge_chord_fraction=0.1,0.3,0.6"]`` -> GridDesign."""
    return GridDesign(_parse_lists(specs, flag), flag=flag)


def parse_zip(specs, flag: str = "zip") -> ZipDesign:
    """``["kinematics.frequency=20,26,30", "body.mass=0.0016,0.0017,0.0018"]`` -> ZipDesign."""
    return ZipDesign(_parse_lists(specs, flag), flag=flag)


def parse_distribution(name: str, text: str, flag: str = "random"):
    field = _field(flag, name)
    kind, _, rest = text.partition(":")
    parts = rest.split(":") if rest else []
    kind = kind.strip().lower()
    if kind == "uniform" and len(parts) == 2:
        return Uniform(_finite(field, "LOW", parts[0]), _finite(field, "HIGH", parts[1]), field=field)
    if kind == "normal" and len(parts) == 4:
        vals = [_finite(field, w, p) for w, p in zip(("MEAN", "SD", "LOW", "HIGH"), parts)]
        return TruncatedNormal(*vals, field=field)
    raise InputError(field, text, "allowed: uniform:LOW:HIGH or normal:MEAN:SD:LOW:HIGH")


def parse_random(specs, samples, seed=0, flag: str = "random") -> RandomDesign:
    """``["body.mass=normal:0.0016:0.0001:0.0012:0.002"]``, samples, seed -> RandomDesign."""
    dists = _parse_specs(specs, flag, parse_distribution)
    if samples is None:
        raise InputError("samples", None, "a random design needs the number of points, e.g. 1000")
    return RandomDesign(dists, samples, 0 if seed is None else seed, flag=flag)


def _span(v) -> str:
    return f"{v[0]:g}" if len(v) == 1 else f"{v.min():g}..{v.max():g}"
