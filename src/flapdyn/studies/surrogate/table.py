"""The ``table`` force source: force histories from an external CFD solver or an experiment, read
from a documented CSV or NetCDF file (docs/surrogate-sources.md is the format's specification),
and ``write_table``, which exports any source's runs to the same format.

A table holds one or more runs. Each run has a constant perturbation (du, dw, dq) and a time
series of the loads Fx, Fz, My over at least one flapping cycle (in a CSV table the runs may
differ in length and time step; seed 002 Sec. 2.5 ran 23 of them per model). Attributes say,
with no guessing, in which axes (flapdyn: x forward, z down; seed002: x aft, z up; both with the pitch positive nose
up), in which frame (body axes, or global axes from which the body is pitched nose up by
``body_angle_deg``), in which units the numbers are, whether the perturbation is the body's
velocity or the inflow (its negative), about which point the moments are taken, the period and
the flyer's kinematic phase at the table's time zero. Every ambiguous attribute is required; a
missing one is refused in one line naming it.

On reading, everything is mapped ONCE to flapdyn's convention (SI, body axes x forward, z down,
M nose up, moments about the centre of mass, perturbation = the body's velocity). The last full
cycle of each run is resampled to the uniform phases of ``uniform_phase(samples)``:

- when the last cycle's samples are already at those phases (a table written by ``write_table``
  at the same ``samples``), they are returned as they are;
- otherwise by a least-squares Fourier series of h harmonics fitted to the last cycle's samples,
  h = min(``harmonics``, (n - 1) // 2, (samples - 1) // 2) for n samples in the cycle: the fit is
  exact for a band-limited history of up to h harmonics on any sampling that determines them, is
  the same Fourier kind of model the seed-002 surrogate fits to the histories (so resampling adds
  no other kind of error), and never aliases harmonics the output cannot hold (a cubic spline
  would add its own, non-Fourier, interpolation error and is not exact for any harmonic).
  ``harmonics`` (default: as many as the sampling allows) smooths noisy experimental data.

``TableSource.run(perturbations)`` returns the table's runs whose perturbation matches each
requested one (componentwise within ``rtol`` relative or ``atol`` absolute, in m/s and rad/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flapdyn.errors import InputError
from flapdyn.studies.surrogate.identify import fourier_basis
from flapdyn.studies.surrogate.sources import ForceHistories, ForceSource, check_perturbations, uniform_phase

FORMAT = "flapdyn-force-table"
VERSION = 1

# axes name -> (sign of the file's x, sign of the file's z) relative to flapdyn's body axes; the y axis
# (starboard) is the same in both, so the pitch moment and rate are positive nose up in both.
AXES = {"flapdyn": (1.0, 1.0), "seed002": (-1.0, -1.0)}
AXES_TEXT = "flapdyn (x forward, z down, pitch nose up) or seed002 (x aft, z up, pitch nose up)"
FRAMES = ("body", "global")
FRAME_TEXT = "body (body axes) or global (earth-fixed axes; the body is pitched nose up by body_angle_deg from them)"
PERTURBATIONS = ("body-velocity", "inflow")
PERTURBATION_TEXT = ("body-velocity (du, dw are the body's velocity change) or inflow (the air's velocity seen by "
                     "the body: minus that)")
FORCE_UNITS = {"N": 1.0, "mN": 1e-3}
MOMENT_UNITS = {"N m": 1.0, "mN m": 1e-3, "N mm": 1e-3, "mN mm": 1e-6}
VELOCITY_UNITS = {"m/s": 1.0, "mm/s": 1e-3, "U_ref": None}           # U_ref: du / U_ref, needs reference_speed
RATE_UNITS = {"rad/s": 1.0, "deg/s": math.pi / 180.0, "U_ref/C_m": None}  # dq C_m / U_ref, needs both references
TIME_COLUMNS = ("time", "t_over_T")            # seconds, or t / T
LOAD_COLUMNS = ("Fx", "Fz", "My")
PERTURBATION_COLUMNS = ("du", "dw", "dq")
MIN_SAMPLES = 8                                 # samples in the last cycle
PERIOD_TOLERANCE = 1e-3                         # relative, table period against the flyer's
ATTRIBUTE_KEYS = ("format", "version", "axes", "frame", "perturbation_frame", "body_angle_deg", "perturbation",
                  "force_units", "moment_units", "velocity_units", "rate_units", "reference_speed",
                  "reference_length", "period", "frequency", "phase_at_time_zero", "moment_point")


@dataclass(frozen=True)
class _Table:
    """What a file holds, before any conversion: ``attributes`` (str -> str or number), run
    ``labels`` (R,), per run its ``times`` (n_r,) in the time column's own unit and its ``loads``
    (n_r, 3), and ``perturbations`` (R, 3), all in the file's axes, frame and units;
    ``time_column`` is 'time' or 't_over_T'."""

    attributes: dict
    labels: list
    times: list
    time_column: str
    perturbations: np.ndarray
    loads: list


# ----------------------------------------------------------------------------------------------
# the conventions: one mapping each way

class Convention:
    """The attributes of a table that say how to read its numbers (module docstring), checked.

    ``to_flapdyn`` and ``from_flapdyn`` are the one mapping, and its inverse.

    Parameters
    ----------
    attributes : dict
        The table's attributes (axes, frame, perturbation, units, period, ...;
        docs/surrogate-sources.md).
    where : str
        The table's name, for the messages.

    Raises
    ------
    InputError
        Naming the attribute that is missing, unknown or out of range.
    """

    def __init__(self, attributes: dict, where: str):
        self.where = where
        a = attributes
        fmt = a.get("format", FORMAT)
        if fmt != FORMAT:
            raise InputError(f"{where}: attribute format", fmt, f"allowed: {FORMAT} (or leave it out)")
        version = a.get("version", VERSION)
        if _number_or_none(version) != VERSION:
            raise InputError(f"{where}: attribute version", version, f"allowed: {VERSION}")
        self.axes = self._choice(a, "axes", tuple(AXES), AXES_TEXT)
        self.frame = self._choice(a, "frame", FRAMES, FRAME_TEXT + " (the frame of the loads Fx, Fz, My)")
        self.perturbation_frame = self._choice(a, "perturbation_frame", FRAMES,
                                               FRAME_TEXT + " (the frame of the perturbation du, dw)")
        self.body_angle = 0.0
        if "global" in (self.frame, self.perturbation_frame):
            self.body_angle = math.radians(self._number(a, "body_angle_deg", low=-180.0, high=180.0,
                                                        text="the body's nose-up pitch from the global axes [deg], "
                                                             "needed when a frame is global"))
        self.perturbation = self._choice(a, "perturbation", PERTURBATIONS, PERTURBATION_TEXT)
        self.force_scale = FORCE_UNITS[self._choice(a, "force_units", tuple(FORCE_UNITS), "N or mN")]
        self.moment_scale = MOMENT_UNITS[self._choice(a, "moment_units", tuple(MOMENT_UNITS),
                                                      "N m, mN m, N mm or mN mm")]
        self.velocity_units = self._choice(a, "velocity_units", tuple(VELOCITY_UNITS),
                                           "m/s, mm/s or U_ref (du / U_ref, with reference_speed)")
        self.rate_units = self._choice(a, "rate_units", tuple(RATE_UNITS),
                                       "rad/s, deg/s or U_ref/C_m (dq C_m / U_ref, with reference_speed and "
                                       "reference_length)")
        self.reference_speed = self.reference_length = None
        if self.velocity_units == "U_ref" or self.rate_units == "U_ref/C_m":
            self.reference_speed = self._number(a, "reference_speed", low=0.0,
                                                text="U_ref [m/s] > 0, needed by dimensionless perturbations")
        if self.rate_units == "U_ref/C_m":
            self.reference_length = self._number(a, "reference_length", low=0.0,
                                                 text="C_m [m] > 0, needed by rate_units = U_ref/C_m")
        self.velocity_scale = (VELOCITY_UNITS[self.velocity_units] if self.velocity_units != "U_ref"
                               else self.reference_speed)
        self.rate_scale = (RATE_UNITS[self.rate_units] if self.rate_units != "U_ref/C_m"
                           else self.reference_speed / self.reference_length)
        if ("period" in a) == ("frequency" in a):
            raise InputError(f"{where}: attribute period", a.get("period", "missing"),
                             "give exactly one of period [s] and frequency [Hz]")
        if "period" in a:
            self.period = self._number(a, "period", low=0.0, text="the flapping period [s] > 0")
        else:
            self.period = 1.0 / self._number(a, "frequency", low=0.0, text="the flapping frequency [Hz] > 0")
        self.phase_at_time_zero = self._number(a, "phase_at_time_zero", low=None, high=None,
                                               text="the flyer's kinematic phase t/T at the table's time 0 "
                                                    "(0 when the run starts with the flyer's kinematics)")
        self.moment_point = self._point(a)

    # -- attribute checks
    def _missing(self, key, text):
        return InputError(f"{self.where}: attribute {key}", "missing", f"required: {text}")

    def _choice(self, a, key, allowed, text):
        if key not in a:
            raise self._missing(key, text)
        value = a[key]
        if value not in allowed:
            raise InputError(f"{self.where}: attribute {key}", value, f"allowed: {text}")
        return value

    def _number(self, a, key, low=None, high=None, text=""):
        if key not in a:
            raise self._missing(key, text)
        x = _number_or_none(a[key])
        if x is None or not math.isfinite(x) or (low is not None and x <= low) or (high is not None and x > high):
            raise InputError(f"{self.where}: attribute {key}", a[key], f"allowed: {text}")
        return x

    def _point(self, a):
        text = ("cg (moments about the centre of mass) or 'dx, dz': the point the moments are about, from the "
                "centre of mass along the table's body x and z axes [m]")
        if "moment_point" not in a:
            raise self._missing("moment_point", text)
        value = a["moment_point"]
        if value == "cg":
            return (0.0, 0.0)
        parts = [_number_or_none(s) for s in str(value).split(",")]
        if len(parts) != 2 or any(x is None or not math.isfinite(x) for x in parts):
            raise InputError(f"{self.where}: attribute moment_point", value, f"allowed: {text}")
        return (parts[0], parts[1])

    # -- the mapping
    def to_flapdyn(self, perturbations, loads):
        """File numbers -> flapdyn: (R, 3) perturbations [m/s, m/s, rad/s] and (..., 3) loads
        [N, N, N m] in body axes x forward, z down, moments about the centre of mass."""
        p = np.array(perturbations, dtype=float)
        F = np.array(loads, dtype=float)
        p[..., :2] *= self.velocity_scale
        p[..., 2] *= self.rate_scale
        if self.perturbation == "inflow":
            p[..., :2] *= -1.0
        if self.perturbation_frame == "global":
            p[..., 0], p[..., 1] = _to_body(p[..., 0], p[..., 1], self.body_angle)
        F[..., :2] *= self.force_scale
        F[..., 2] *= self.moment_scale
        if self.frame == "global":
            F[..., 0], F[..., 1] = _to_body(F[..., 0], F[..., 1], self.body_angle)
        dx, dz = self.moment_point                      # M_cg = M_P + (r_P - r_cg) x F, y part
        F[..., 2] += dz * F[..., 0] - dx * F[..., 1]
        sx, sz = AXES[self.axes]
        p[..., 0] *= sx
        p[..., 1] *= sz
        F[..., 0] *= sx
        F[..., 1] *= sz
        return p, F

    def from_flapdyn(self, perturbations, loads):
        """The inverse of ``to_flapdyn``."""
        p = np.array(perturbations, dtype=float)
        F = np.array(loads, dtype=float)
        sx, sz = AXES[self.axes]
        p[..., 0] *= sx
        p[..., 1] *= sz
        F[..., 0] *= sx
        F[..., 1] *= sz
        dx, dz = self.moment_point
        F[..., 2] -= dz * F[..., 0] - dx * F[..., 1]
        if self.frame == "global":
            F[..., 0], F[..., 1] = _to_body(F[..., 0], F[..., 1], -self.body_angle)
        F[..., :2] /= self.force_scale
        F[..., 2] /= self.moment_scale
        if self.perturbation_frame == "global":
            p[..., 0], p[..., 1] = _to_body(p[..., 0], p[..., 1], -self.body_angle)
        if self.perturbation == "inflow":
            p[..., :2] *= -1.0
        p[..., :2] /= self.velocity_scale
        p[..., 2] /= self.rate_scale
        return p, F


def _to_body(vx, vz, theta):
    """Components along global (x, z) -> body (x, z) of a body pitched nose up by theta [rad]
    about y (the same formula in flapdyn's and seed 002's axes, which differ by a half turn about y)."""
    c, s = math.cos(theta), math.sin(theta)
    return c * vx - s * vz, s * vx + c * vz


def _number_or_none(x):
    if isinstance(x, bool):
        return None
    if isinstance(x, (int, float, np.integer, np.floating)):
        return float(x)
    try:
        return float(str(x).strip())
    except ValueError:
        return None


# ----------------------------------------------------------------------------------------------
# reading

def read_table(path) -> _Table:
    """The raw contents of a CSV (.csv) or NetCDF (.nc, .cdf) table, checked for shape and numbers.

    The numbers are not yet converted to flapdyn's convention.

    Parameters
    ----------
    path : path-like
        The table file.

    Returns
    -------
    _Table
        Attributes, runs and columns as read.

    Raises
    ------
    InputError
        If the file cannot be read or its columns, runs or numbers are malformed.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("table", str(path), "no such file: a force table (.csv or .nc, docs/surrogate-sources.md)")
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return _read_csv(path)
    if suffix in (".nc", ".cdf", ".netcdf"):
        return _read_netcdf(path)
    raise InputError("table", str(path), "allowed: a .csv or .nc force table (docs/surrogate-sources.md)")


def _read_csv(path: Path) -> _Table:
    where = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError("table", where, f"cannot be read as UTF-8 text ({err.__class__.__name__})") from None
    attributes: dict = {}
    header = None
    rows = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            body = line.lstrip("#").strip()
            if "=" in body and header is None:
                key, _, value = body.partition("=")
                key, value = key.strip(), value.strip()
                if key in attributes:
                    raise InputError(f"{where} line {number}: attribute {key}", value, "given twice")
                attributes[key] = value
            continue
        cells = [c.strip() for c in line.split(",")]
        if header is None:
            header = cells
            if len(set(header)) != len(header):
                raise InputError(f"{where} line {number}: header", line, "column names must differ")
            continue
        if len(cells) != len(header):
            raise InputError(f"{where} line {number}", line, f"{len(header)} comma-separated cells, as in the header")
        rows.append((number, cells))
    if header is None:
        raise InputError(where, "no header", "a line of column names after the '# key = value' attributes "
                                            "(docs/surrogate-sources.md)")
    time_column = _time_column(where, header)
    needed = ("run", time_column) + PERTURBATION_COLUMNS + LOAD_COLUMNS
    for name in needed:
        if name not in header:
            raise InputError(f"{where}: column {name}", "missing",
                             f"required columns: {', '.join(needed)} (any order; others are ignored)")
    if not rows:
        raise InputError(where, "no rows", "at least one run of one cycle")
    index = {name: header.index(name) for name in needed}
    values = np.empty((len(rows), len(needed)))
    for i, (number, cells) in enumerate(rows):
        for j, name in enumerate(needed):
            x = _number_or_none(cells[index[name]])
            if x is None or not math.isfinite(x):
                raise InputError(f"{where} line {number} column {name}", cells[index[name]], "must be a finite number")
            values[i, j] = x
    run_ids = values[:, 0]
    labels = list(dict.fromkeys(run_ids.tolist()))
    for lab in labels:
        if lab != int(lab):
            raise InputError(f"{where}: column run", lab, "run labels must be integers")
    times, perts, loads = [], [], []
    for lab in labels:
        rows_of = np.flatnonzero(run_ids == lab)
        if np.any(np.diff(rows_of) != 1):
            raise InputError(f"{where}: column run", int(lab), "the rows of a run must be consecutive")
        block = values[rows_of]
        p = block[:, 2:5]
        if np.any(p != p[0]):
            bad = int(np.flatnonzero(np.any(p != p[0], axis=1))[0])
            raise InputError(f"{where} line {rows[rows_of[bad]][0]} columns du, dw, dq", p[bad].tolist(),
                             f"the perturbation must be constant within run {int(lab)} ({p[0].tolist()} on its "
                             "first row)")
        times.append(block[:, 1])
        perts.append(p[0])
        loads.append(block[:, 5:8])
    return _Table(attributes, [int(x) for x in labels], times, time_column, np.array(perts), loads)


def _time_column(where, names):
    present = [c for c in TIME_COLUMNS if c in names]
    if len(present) != 1:
        raise InputError(f"{where}: column time", present or "missing",
                         "exactly one of: time [s], t_over_T (t / T)")
    return present[0]


def _read_netcdf(path: Path) -> _Table:
    where = str(path)
    import xarray as xr

    try:
        ds = xr.open_dataset(path)
    except Exception as err:                       # noqa: BLE001 - any backend's complaint is one line
        raise InputError("table", where, f"not a readable NetCDF file ({err.__class__.__name__}: {err})") from None
    with ds:
        names = set(ds.variables)
        time_column = _time_column(where, names)
        needed = LOAD_COLUMNS + PERTURBATION_COLUMNS
        for name in needed:
            if name not in names:
                raise InputError(f"{where}: variable {name}", "missing",
                                 f"required variables: {', '.join(needed)} and time or t_over_T")
        for name in LOAD_COLUMNS:
            if ds[name].dims != ("run", "sample"):
                raise InputError(f"{where}: variable {name}", ds[name].dims, "dimensions ('run', 'sample')")
        for name in PERTURBATION_COLUMNS:
            if ds[name].dims != ("run",):
                raise InputError(f"{where}: variable {name}", ds[name].dims, "dimension ('run',)")
        tdims = ds[time_column].dims
        if tdims not in (("sample",), ("run", "sample")):
            raise InputError(f"{where}: variable {time_column}", tdims, "dimensions ('sample',) or ('run', 'sample')")
        R, n = ds.sizes["run"], ds.sizes["sample"]
        arrays = {}
        for name in LOAD_COLUMNS + PERTURBATION_COLUMNS + (time_column,):
            v = ds[name].values
            if not np.issubdtype(v.dtype, np.number):
                raise InputError(f"{where}: variable {name}", str(v.dtype), "must be numeric")
            v = v.astype(float)
            if not np.all(np.isfinite(v)):
                raise InputError(f"{where}: variable {name}", "NaN or inf", "every value must be a finite number")
            arrays[name] = v
        labels = ds["run"].values if "run" in ds.coords else np.arange(R)
        if not np.issubdtype(np.asarray(labels).dtype, np.integer):
            raise InputError(f"{where}: coordinate run", str(np.asarray(labels).dtype), "run labels must be integers")
        attributes = {k: (v.item() if isinstance(v, np.generic) else v) for k, v in ds.attrs.items()}
    times = list(np.broadcast_to(arrays[time_column], (R, n)))
    perts = np.stack([arrays[c] for c in PERTURBATION_COLUMNS], axis=-1)
    loads = list(np.stack([arrays[c] for c in LOAD_COLUMNS], axis=-1))
    return _Table(attributes, [int(x) for x in labels], times, time_column, perts, loads)


# ----------------------------------------------------------------------------------------------
# the source

class TableSource(ForceSource):
    """Force histories read from a table file (module docstring; docs/surrogate-sources.md).

    Parameters
    ----------
    path : path-like
        A .csv or .nc table.
    flyer : Flyer, optional
        The flyer the table's runs belong to; when given its period must match the table's within
        0.1 %.
    reference : array_like, optional
        The state chi_ref (4,) [m/s, m/s, rad/s, rad] the runs are perturbations about (recorded,
        not used: the table's loads are what they are).
    harmonics : int, optional
        The most harmonics of the resampling fit (default: as many as the sampling allows).
    rtol : float
        Relative tolerance of the perturbation match [-].
    atol : float
        Absolute tolerance of the perturbation match [m/s and rad/s].

    Raises
    ------
    InputError
        If the table is malformed, an attribute is missing, or the period does not match the flyer's.

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Sec. 2.5.
    """

    kind = "table"

    def __init__(self, path, flyer=None, *, reference=None, harmonics: int | None = None,
                 rtol: float = 1e-6, atol: float = 1e-9):
        super().__init__(flyer, reference)
        if harmonics is not None and (isinstance(harmonics, bool) or not isinstance(harmonics, (int, np.integer))
                                      or harmonics < 1):
            raise InputError("harmonics", harmonics, "an integer >= 1, or None for as many as the sampling allows")
        self.harmonics = None if harmonics is None else int(harmonics)
        self.rtol, self.atol = float(rtol), float(atol)
        self.path = Path(path)
        raw = read_table(self.path)
        where = str(self.path)
        self.convention = Convention(raw.attributes, where)
        self.attributes = dict(raw.attributes)
        self._period = self.convention.period
        if flyer is not None:
            T = flyer.kinematics.period
            if abs(self._period / T - 1.0) > PERIOD_TOLERANCE:
                key = "period" if "period" in raw.attributes else "frequency"
                raise InputError(f"{where}: attribute {key}", raw.attributes[key],
                                 f"must match the flyer's period {T:.6g} s ({1 / T:.6g} Hz) within "
                                 f"{100 * PERIOD_TOLERANCE:g} %")
        self.labels = raw.labels
        cycles = [t / self._period if raw.time_column == "time" else t for t in raw.times]
        self._windows = [_last_cycle(where, lab, tau) for lab, tau in zip(raw.labels, cycles)]
        self._phases = [(tau[w] + self.convention.phase_at_time_zero) % 1.0 for tau, w in zip(cycles, self._windows)]
        runs = [self.convention.to_flapdyn(p, F[w]) for p, F, w in zip(raw.perturbations, raw.loads, self._windows)]
        self._perturbations = p = np.array([r[0] for r in runs])
        self._loads = [r[1] for r in runs]
        for i in range(len(p)):
            same = np.flatnonzero(self._match(p[i]))
            if len(same) > 1:
                raise InputError(f"{where}: runs {[self.labels[j] for j in same]}", p[i].tolist(),
                                 "two runs with the same perturbation (du, dw, dq): keep one")

    @property
    def period(self) -> float:
        return self.flyer.kinematics.period if self.flyer is not None else self._period

    def perturbations(self) -> np.ndarray:
        """The (R, 3) perturbations [m/s, m/s, rad/s] the table holds, flapdyn body axes, in file order."""
        return self._perturbations.copy()

    def _match(self, p):
        return np.all(np.abs(self._perturbations - p) <= self.atol + self.rtol * np.abs(p), axis=1)

    def run(self, perturbations, samples: int = 200) -> ForceHistories:
        p = check_perturbations(perturbations)
        phase = uniform_phase(samples)
        picks, missing = [], []
        for row in p:
            hit = np.flatnonzero(self._match(row))
            if hit.size:
                picks.append(int(hit[0]))
            else:
                missing.append(row.tolist())
        if missing:
            held = "; ".join("(" + ", ".join(f"{x:.6g}" for x in q) + ")" for q in self._perturbations)
            raise InputError("perturbations", missing,
                             f"not in the table {self.path}, which holds (du, dw, dq) [m/s, m/s, rad/s] = {held} "
                             f"(a match: every component within {self.rtol:g} relative or {self.atol:g} absolute)")
        loads = np.empty((len(picks), samples, 3))
        notes = []
        for k, i in enumerate(picks):
            loads[k], how = _resample(self._phases[i], self._loads[i], phase, self.harmonics)
            notes.append(f"table {self.path.name} run {self.labels[i]}: {how}")
        return ForceHistories(self._perturbations[picks], phase, loads, self.period, tuple(notes))

    def describe(self) -> dict:
        return {"kind": self.kind, "path": str(self.path), "format": f"{FORMAT} {VERSION}",
                "attributes": {k: (v if isinstance(v, (int, float, str)) else str(v))
                               for k, v in self.attributes.items()},
                "runs": len(self.labels), "samples_in_last_cycle": [int(np.sum(w)) for w in self._windows],
                "harmonics": self.harmonics, "match": {"rtol": self.rtol, "atol": self.atol},
                "reference_state": self.reference.tolist()}


def _last_cycle(where, label, tau) -> np.ndarray:
    """Boolean mask of the samples of the last full cycle of one run, tau in cycles (t / T):
    [tau_end + dtau - 1, tau_end + dtau), dtau the median spacing (so a cycle given with both of its
    end points keeps only the later one)."""
    dtau = np.diff(tau)
    if tau.size < 2 or np.any(dtau <= 0):
        i = int(np.argmax(dtau <= 0)) if tau.size > 1 else 0
        raise InputError(f"{where}: run {label} t/T", tau[i:i + 2].tolist(),
                         f"times must increase strictly within a run (its samples {i} and {i + 1}, from 0)")
    step = float(np.median(dtau))
    cover = tau[-1] - tau[0] + step
    if cover < 1.0 - 1e-9:
        raise InputError(f"{where}: run {label} t/T", f"{cover:.6g} cycles",
                         "at least one full cycle (t_last - t_first + one time step >= the period)")
    window = tau >= tau[-1] + step - 1.0 - 1e-9
    if np.sum(window) < MIN_SAMPLES:
        raise InputError(f"{where}: run {label} t/T", f"{int(np.sum(window))} samples in the last cycle",
                         f"at least {MIN_SAMPLES} samples per cycle")
    return window


def _resample(phase_in, loads_in, phase_out, harmonics):
    """Loads (n, 3) at phases phase_in -> (samples, 3) at phase_out (module docstring), and a note."""
    n, M = len(phase_in), len(phase_out)
    k = np.rint(phase_in * M)
    if n == M and np.all(np.abs(phase_in * M - k) <= 1e-9 * M):      # at the output phases (mod 1)?
        slot = k.astype(int) % M
        if np.array_equal(np.sort(slot), np.arange(M)):
            out = np.empty_like(loads_in)
            out[slot] = loads_in
            return out, f"last cycle of {n} samples, as given"
    h = min((n - 1) // 2, (M - 1) // 2, harmonics if harmonics is not None else n)
    A = fourier_basis(phase_in, h)
    coef, _, rank, _ = np.linalg.lstsq(A, loads_in, rcond=None)
    if rank < A.shape[1]:
        raise InputError("table", f"{n} samples in the last cycle",
                         f"their phases do not determine a {h}-harmonic Fourier series: sample the cycle more evenly")
    rms = np.sqrt(np.mean((A @ coef - loads_in) ** 2, axis=0))
    return fourier_basis(phase_out, h) @ coef, (f"last cycle of {n} samples, Fourier fit of {h} harmonics (rms "
                                                f"residual X {rms[0]:.3g} N, Z {rms[1]:.3g} N, M {rms[2]:.3g} N m)")


# ----------------------------------------------------------------------------------------------
# writing

def write_table(histories: ForceHistories, path, *, axes: str = "flapdyn", frame: str = "body",
                perturbation_frame: str | None = None, body_angle_deg: float | None = None,
                perturbation: str = "body-velocity", force_units: str = "N", moment_units: str = "N m",
                velocity_units: str = "m/s", rate_units: str = "rad/s", reference_speed: float | None = None,
                reference_length: float | None = None, time: str = "t_over_T", phase_at_time_zero: float = 0.0,
                attributes: dict | None = None) -> Path:
    """Write a source's runs as a force table (docs/surrogate-sources.md).

    In the axes, frame and units asked for: CSV for a .csv path, NetCDF (xarray, scipy engine) for
    .nc. Moments are written about the centre of mass.

    Parameters
    ----------
    histories : ForceHistories
        The runs, in flapdyn's convention.
    path : path-like
        Output file.
    axes : {"flapdyn", "seed002"}
        flapdyn (x forward, z down) or seed002 (x aft, z up); pitch nose up in both.
    frame : {"body", "global"}
        Frame of the loads.
    perturbation_frame : {"body", "global"}, optional
        Frame of the perturbations; default ``frame``.
    body_angle_deg : float, optional
        Body pitch from the global axes [deg] (needed for a global frame).
    perturbation : {"body-velocity", "inflow"}
        Whether du, dw are the body's velocity change or the air's (its negative).
    force_units : {"N", "mN"}
        Unit of Fx, Fz.
    moment_units : {"N m", "mN m", "N mm", "mN mm"}
        Unit of My.
    velocity_units : {"m/s", "mm/s", "U_ref"}
        Unit of du, dw (U_ref needs ``reference_speed``).
    rate_units : {"rad/s", "deg/s", "U_ref/C_m"}
        Unit of dq (U_ref/C_m needs both references).
    reference_speed : float, optional
        U_ref [m/s].
    reference_length : float, optional
        C_m [m].
    time : {"t_over_T", "time"}
        Time column: t / T [-] or time [s].
    phase_at_time_zero : float
        The flyer's kinematic phase [-] at the file's time zero.
    attributes : dict, optional
        Free-text attributes (e.g. source = ...); identifiers as keys, one-line values.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    InputError
        For an unknown time column or a bad or reserved attribute.
    """
    path = Path(path)
    if time not in TIME_COLUMNS:
        raise InputError("time", time, "allowed: time [s] or t_over_T")
    attrs = {"format": FORMAT, "version": VERSION, "axes": axes, "frame": frame,
             "perturbation_frame": frame if perturbation_frame is None else perturbation_frame,
             "perturbation": perturbation, "force_units": force_units, "moment_units": moment_units,
             "velocity_units": velocity_units, "rate_units": rate_units, "period": float(histories.period),
             "phase_at_time_zero": float(phase_at_time_zero), "moment_point": "cg"}
    if body_angle_deg is not None:
        attrs["body_angle_deg"] = float(body_angle_deg)
    if reference_speed is not None:
        attrs["reference_speed"] = float(reference_speed)
    if reference_length is not None:
        attrs["reference_length"] = float(reference_length)
    for k, v in (attributes or {}).items():
        if k in ATTRIBUTE_KEYS:
            raise InputError(f"attributes.{k}", v, "a format attribute: pass it as its own argument")
        if not isinstance(k, str) or not k.isidentifier() or "\n" in str(v):
            raise InputError("attributes", k, "keys must be identifiers and values one line of text")
        attrs[k] = v
    convention = Convention(attrs, str(path))
    p, F = convention.from_flapdyn(histories.perturbations, histories.loads)
    tau = np.asarray(histories.phase, dtype=float) - float(phase_at_time_zero)
    t = tau * histories.period if time == "time" else tau
    suffix = path.suffix.lower()
    if suffix == ".csv":
        lines = [f"# {k} = {v}" for k, v in attrs.items()]
        lines.append(",".join(("run", time) + PERTURBATION_COLUMNS + LOAD_COLUMNS))
        for r in range(len(p)):
            pr = ",".join(repr(float(x)) for x in p[r])
            for k in range(len(t)):
                lines.append(f"{r},{float(t[k])!r},{pr}," + ",".join(repr(float(x)) for x in F[r, k]))
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    elif suffix in (".nc", ".cdf", ".netcdf"):
        import xarray as xr

        data = {name: (("run", "sample"), F[..., j]) for j, name in enumerate(LOAD_COLUMNS)}
        data.update({name: (("run",), p[:, j]) for j, name in enumerate(PERTURBATION_COLUMNS)})
        data[time] = (("sample",), t)
        ds = xr.Dataset(data, coords={"run": np.arange(len(p))}, attrs=attrs)
        ds.to_netcdf(path, engine="scipy")
    else:
        raise InputError("path", str(path), "allowed: a .csv or .nc file name")
    return path
