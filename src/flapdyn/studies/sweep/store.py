"""What keeps a sweep store safe and self-describing: one writer at a time (``StoreLock``), whether a
study fits this machine before anything is written (``estimate_sweep``), whether the chunks a
store says are done can really be read (``inspect_store``), and the CF-1.10 metadata of its
variables and coordinates (``variable_attrs``, ``coordinate_attrs``, ``parameter_metadata``).

- Lock: the file ``.flapdyn-lock`` inside the store folder, created with O_CREAT | O_EXCL (so one
  process wins), holds the writer's pid, host, start time and a token. A second process stops with
  an InputError naming the holder. A lock whose process is gone (same host: ``os.kill(pid, 0)``
  fails, or the pid now belongs to a process started later) is taken over, with a note; a lock of
  another host cannot be checked and is never taken over. Released on exit, Ctrl-C and errors (a
  context manager); a process killed with SIGKILL leaves a lock the next run takes over.
- Size: the store's bytes per point come from the output variables (their dtypes and trailing
  dimensions, uncompressed; a reason string is 4 bytes plus its text), the swept coordinates (8
  bytes each) and ``chunk_done``; they are compared with the free disk space at the store's folder
  (``shutil.disk_usage``), and the client's memory (its buffers, ``chunk_done`` and the task list,
  the design's own lists) with the memory available. A NetCDF export (optional) needs the whole
  study in memory and NetCDF3 keeps each variable under 4 GiB.
- Integrity: for every store chunk holding a task marked done, each output variable's chunk file
  exists (stores made since the check was added write every chunk; in older ones a missing chunk
  may be all fill values, so only ``status`` must be there), is not empty and decodes (``full``),
  and ``status`` of the done points is not -1; each variable's metadata is there; the swept
  coordinates are readable everywhere.

Nothing here imports zarr or psutil at module level.
"""

from __future__ import annotations

import json
import math
import os
import secrets
import shutil
import socket
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from flapdyn.errors import InputError

CONVENTIONS = "CF-1.10"
LOCK_NAME = ".flapdyn-lock"
CLIENT_BASE_BYTES = 300e6       # a client process with NumPy, xarray, zarr and distributed loaded (measured ~250 MB)
NETCDF3_VARIABLE_LIMIT = 4 * 2**30   # NetCDF3 64-bit offset format (xarray's scipy engine): bytes per variable
REASON_STORED_BYTES = 4         # a vlen-utf8 string: 4-byte length, plus its text (failed points only)
REASON_TEXT_BYTES = 200         # the longest reason (outputs: U200) in NetCDF character arrays

# ------------------------------------------------------------------------------------- CF metadata

# Swept flyer field -> (units, long_name). THE one place the units of a swept parameter come from:
# when the declarative flyer schema of models/ gives units and descriptions, make
# parameter_metadata() read them there and drop this table.
# the sweep names that are not flyer fields themselves (studies.sweep.points.ALIASES)
ALIAS_LONG_NAMES = {"kinematics.pitch.alpha_deg": "angle of attack alpha on both half-strokes"}
_UNITS = {"": "1", "-": "1", "deg": "degree", "degrees": "degree"}

# flag variables: name (or prefix*) -> (flag_values, flag_meanings)
FLAGS = {
    "status": ((-1, 0, 1, 2, 3), "not_computed_yet ok trim_failed invalid_input numerical_failure"),
    "trim_success": ((-1, 0, 1), "not_evaluated not_balanced balanced"),
    "floquet_converged": ((-1, 0, 1), "no_answer not_converged converged"),
    "verdict_stable": ((-1, 0, 1), "no_answer unstable stable"),
    "stable_*": ((-1, 0, 1), "no_answer unstable stable"),
    "chunk_done": ((0, 1, 2), "not_done evaluated task_failed"),
}
COORDINATES = {
    "derivative": ("1", "cycle-averaged stability derivative (force or moment by body state)"),
    "mode": ("1", "eigenvalue index, by decreasing real part"),
    "state": ("1", "longitudinal body state (u, w, q, theta)"),
    "point": ("1", "point index of the design"),
}


def cf_units(units: str) -> str:
    """A unit string as UDUNITS writes it ('' -> '1', 'deg' -> 'degree')."""
    return _UNITS.get(units.strip(), units.strip())


def parameter_metadata(name: str) -> dict:
    """``units`` and ``long_name`` of a swept flyer field (``kinematics.frequency`` -> Hz,
    ``body.mass`` -> kg, ``*_deg`` -> degree, ``aero.<model>.<parameter>`` -> the model's own)."""
    from flapdyn.models import flyer_schema

    field = flyer_schema.ALIASES.get(name, (name,))[0]
    spec = flyer_schema.FIELDS.get(field)
    if spec is not None:           # the flyer schema's unit and meaning (its first clause)
        units, long_name = cf_units(spec.unit), ALIAS_LONG_NAMES.get(name, spec.doc.split(";")[0])
    else:
        units, long_name = ("degree" if name.endswith("_deg") else "1"), name
        parts = name.split(".")
        if len(parts) == 3 and parts[0] == "aero":
            try:
                from flapdyn.aero.registry import load_model_class

                p = next(p for p in load_model_class(parts[1]).parameters if p.name == parts[2])
                units, long_name = cf_units(p.unit), p.description or name
            except (InputError, StopIteration, KeyError, ValueError):
                pass
    return {"units": units, "long_name": f"{long_name} (swept flyer field {name})"}


def _flags(name: str):
    if name in FLAGS:
        return FLAGS[name]
    return next((v for k, v in FLAGS.items() if k.endswith("*") and name.startswith(k[:-1])), None)


def variable_attrs(name: str, var=None, *, units: str | None = None, long_name: str | None = None) -> dict:
    """CF attributes of an output variable (an outputs.OutputVariable): units, long_name and, for
    flag variables, flag_values (a list; the variable's dtype in NetCDF) and flag_meanings."""
    attrs = {"units": cf_units(var.units if units is None else units),
             "long_name": var.long_name if long_name is None else long_name}
    flags = _flags(name)
    if flags is not None:
        attrs["units"] = "1"
        attrs["flag_values"] = list(flags[0])
        attrs["flag_meanings"] = flags[1]
    return attrs


def coordinate_attrs(name: str) -> dict:
    """CF attributes (units, long_name) of a trailing coordinate (derivative, mode, state, point)."""
    units, long_name = COORDINATES[name]
    return {"units": units, "long_name": long_name}


def apply_cf(ds, parameters=()):
    """Give every variable and coordinate of a sweep Dataset its CF attributes where it lacks them
    (stores made before they were written), and the global Conventions; in place, returns ds."""
    from flapdyn.studies.sweep.outputs import OUTPUTS

    for name in ds.variables:
        attrs = ds[name].attrs
        if name in parameters:
            want = parameter_metadata(name)
        elif name in COORDINATES:
            want = coordinate_attrs(name)
        elif name in OUTPUTS:
            want = variable_attrs(name, OUTPUTS[name])
        elif name == "chunk_done":
            want = variable_attrs(name, units="1", long_name="0 not done, 1 evaluated, 2 task failed")
        else:
            want = {"units": "1", "long_name": name}
        for key, value in want.items():
            if key not in attrs or (key == "units" and attrs[key] in _UNITS):
                attrs[key] = value
    ds.attrs.setdefault("Conventions", CONVENTIONS)
    return ds


def command_line() -> str:
    """What made this run: the flapdyn command line, or the script that called run_sweep."""
    import shlex

    argv0 = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "python"
    if argv0 in ("flapdyn", "__main__.py") or argv0.startswith("flapdyn"):
        return shlex.join(["flapdyn", *sys.argv[1:]])[:500]
    return f"flapdyn.studies.sweep.run_sweep (from {argv0})"


def now_iso() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


# -------------------------------------------------------------------------------------- the lock

def _proc_start(pid: int):
    """Start time of a process (clock ticks since boot, /proc/PID/stat field 22), or None."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
        return int(text.rsplit(")", 1)[1].split()[19])
    except (OSError, ValueError, IndexError):
        return None


def _read_lock(path: Path):
    try:
        text = path.read_text()
    except FileNotFoundError:
        return "gone"
    except OSError:
        return None
    try:
        data = json.loads(text)
    except ValueError:
        return None
    return data if isinstance(data, dict) and "pid" in data else None


def holder_alive(holder: dict):
    """True (running), False (its process is gone) or None (another host: cannot tell)."""
    if holder.get("host") != socket.gethostname():
        return None
    try:
        pid = int(holder["pid"])
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass                      # running, as another user
    except (OSError, ValueError, TypeError, OverflowError):
        return None
    recorded, now = holder.get("proc_start"), _proc_start(pid)
    if recorded is not None and now is not None and recorded != now:
        return False              # the pid was reused by a later process
    return True


def describe_holder(holder: dict) -> str:
    return f"process {holder.get('pid')} on {holder.get('host')}, started {holder.get('started')}"


class StoreLock:
    """An exclusive lock on a store folder: one process writes a store at a time.

    Use as ``with StoreLock(path) as lock``. The lock is a file in the folder naming this
    process; a stale one (of a dead process on this host) is taken over.

    Parameters
    ----------
    path : str or path-like
        The store folder (created if missing).

    Attributes
    ----------
    notes : list of str
        Says whether a stale lock was taken over.
    created_folder : bool
        Whether the folder was made by this lock.

    Raises
    ------
    InputError
        On entering, if the folder cannot be created or another live process holds the lock.
    """

    def __init__(self, path):
        self.path = Path(path)
        self.file = self.path / LOCK_NAME
        self.token = secrets.token_hex(8)
        self.notes: list[str] = []
        self.created_folder = False
        self.held = False

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()
        return False

    def acquire(self):
        existed = self.path.exists()
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError("store", str(self.path), f"cannot create the folder ({exc.strerror or exc})") from None
        self.created_folder = not existed
        info = {"pid": os.getpid(), "host": socket.gethostname(), "started": now_iso(),
                "proc_start": _proc_start(os.getpid()), "token": self.token, "command": command_line()}
        for _ in range(20):
            try:
                fd = os.open(self.file, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                if self._blocked():
                    continue
            except OSError as exc:
                self._forget_folder()
                raise InputError("store", str(self.path), f"cannot write there ({exc.strerror or exc})") from None
            else:
                with os.fdopen(fd, "w") as f:
                    json.dump(info, f)
                    f.flush()
                    os.fsync(f.fileno())
                self.held = True
                return self
        self._forget_folder()
        raise InputError("store", str(self.path), f"its lock file {self.file} keeps changing; is another sweep "
                         "starting on it?")

    def _blocked(self) -> bool:
        """The lock file exists: True to try again (it went away, or a stale one was taken over);
        raises InputError if another process holds it."""
        holder = _read_lock(self.file)
        for _ in range(20):                  # its creator may be between creating and writing it
            if holder is not None:
                break
            time.sleep(0.05)
            holder = _read_lock(self.file)
        if holder == "gone":
            return True
        if holder is None:
            self._forget_folder()
            raise InputError("store", str(self.path), f"has a lock file that cannot be read ({self.file}); if no "
                             "sweep is writing this store, delete that file")
        alive = holder_alive(holder)
        if alive is False:
            return self._take_over(holder)
        self._forget_folder()
        who = describe_holder(holder)
        if alive is None:
            raise InputError("store", str(self.path), f"is locked by {who}: one process writes a store at a time; "
                             f"wait for it to finish, or if it is no longer running delete {self.file}")
        mine = " (this process: another run on the same store is under way)" if holder.get("pid") == os.getpid() else ""
        raise InputError("store", str(self.path), f"is being written by {who}{mine}: one process writes a store at "
                         "a time; wait for it to finish or stop it, then run again")

    def _take_over(self, holder: dict) -> bool:
        aside = self.path / f"{LOCK_NAME}.stale-{os.getpid()}-{self.token}"
        try:
            os.rename(self.file, aside)
        except FileNotFoundError:
            return True
        again = _read_lock(aside)
        if isinstance(again, dict) and again.get("token") != holder.get("token"):
            # a live lock was made between reading the stale one and moving it: put it back
            try:
                os.link(aside, self.file)
            except OSError:
                pass
        try:
            os.unlink(aside)
        except OSError:
            pass
        if isinstance(again, dict) and again.get("token") == holder.get("token"):
            self.notes.append(f"took over the lock of {describe_holder(holder)}, which is no longer running")
        return True

    def release(self) -> None:
        if self.held:
            self.held = False
            holder = _read_lock(self.file)
            if isinstance(holder, dict) and holder.get("token") == self.token:
                try:
                    self.file.unlink()
                except OSError:
                    pass
        self._forget_folder()

    def _forget_folder(self) -> None:
        """Remove the folder this lock created if nothing else is in it."""
        if self.created_folder and not self.held:
            try:
                self.path.rmdir()
                self.created_folder = False
            except OSError:
                pass


def is_lock_file(name: str) -> bool:
    return name == LOCK_NAME or name.startswith(LOCK_NAME + ".")


def lock_holder(path):
    """The holder of a store's lock while its process runs (or cannot be checked), else None."""
    holder = _read_lock(Path(path) / LOCK_NAME)
    if isinstance(holder, dict) and holder_alive(holder) is not False:
        return holder
    return None


def store_entries(path: Path) -> list:
    """The folder's entries other than lock files."""
    return [p for p in path.iterdir() if not is_lock_file(p.name)]


def clear_store(path: Path) -> None:
    """Delete everything in the store folder but its lock files."""
    for p in store_entries(path):
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()


# ------------------------------------------------------------------------------------ the size

def _gb(x: float) -> str:
    return f"{x / 1e9:.3g} GB"


def _available_memory() -> int:
    try:
        import psutil

        avail = int(psutil.virtual_memory().available)
    except Exception:          # psutil comes with distributed; without it, /proc/meminfo
        avail = 0
        try:
            for line in Path("/proc/meminfo").read_text().splitlines():
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
        except OSError:
            return 2**62
    for limit, usage in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                         ("/sys/fs/cgroup/memory/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            cap = Path(limit).read_text().strip()
            if cap != "max" and int(cap) < 2**60:
                avail = min(avail, int(cap) - int(Path(usage).read_text()))
        except (OSError, ValueError):
            continue
    return avail


def _existing_folder(path: Path) -> Path:
    p = Path(os.path.abspath(path))
    while not p.exists() and p != p.parent:
        p = p.parent
    return p if p.is_dir() else p.parent


def output_sizes(options) -> dict:
    """Per output variable: (bytes per point in the store, bytes per point in memory)."""
    import numpy as np

    from flapdyn.studies.sweep.outputs import TRAILING_COORDS, output_variables

    out = {}
    for name, var in output_variables(options).items():
        trailing = math.prod(len(TRAILING_COORDS[d]) for d in var.dims)
        if var.dtype.startswith("U"):
            out[name] = (REASON_STORED_BYTES * trailing, np.dtype(var.dtype).itemsize * trailing)
        else:
            size = np.dtype(var.dtype).itemsize * trailing
            out[name] = (size, size)
    return out


@dataclass
class SizeEstimate:
    """What a study needs: store bytes (for the points still to compute) against the free disk
    space at the store's folder, the client's memory against the memory available, and (when a
    NetCDF export is planned) the export's memory, file size and largest variable."""

    points: int
    remaining: int
    variables: int
    parameters: int
    level: str
    bytes_per_point: float
    store_bytes: float
    folder: str
    free_disk: int
    client_bytes: float
    available_memory: int
    netcdf: str | None = None
    netcdf_bytes: float = 0.0
    netcdf_memory: float = 0.0
    netcdf_free: int = 0
    netcdf_largest: tuple = ("", 0.0)
    problems: list = field(default_factory=list)

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("points", "remaining", "bytes_per_point", "store_bytes", "folder",
                                              "free_disk", "client_bytes", "available_memory", "netcdf_bytes",
                                              "netcdf_memory", "problems")}

    def summary(self) -> str:
        text = (f"the store needs about {_gb(self.store_bytes)} ({self.bytes_per_point:.0f} bytes per point: "
                f"{self.variables} output variables at level {self.level}, {self.parameters} swept coordinate"
                f"{'s' if self.parameters != 1 else ''}, uncompressed"
                + (f"; {self.remaining} points left to compute" if self.remaining != self.points else "")
                + f") and {_gb(self.free_disk)} are free at {self.folder}; the client needs about "
                f"{_gb(self.client_bytes)} of memory ({_gb(self.available_memory)} available)")
        if self.netcdf:
            text += (f"; the NetCDF export needs about {_gb(self.netcdf_memory)} of memory and "
                     f"{_gb(self.netcdf_bytes)} of disk ({_gb(self.netcdf_free)} free)")
        return text

    def check(self) -> None:
        """InputError (one line, field ``design``) if the study does not fit this machine."""
        if self.problems:
            raise InputError("design", f"{self.points} points", f"too large for this machine ({'; '.join(self.problems)}):"
                             f" {self.summary()}; sweep fewer points, or write where there is room")


def estimate_sweep(design, options, store, *, chunk_size: int = 256, workers: int | None = None,
                   remaining: int | None = None, netcdf=None, store_chunk: int | None = None) -> SizeEstimate:
    """Estimate what running ``design`` into ``store`` needs; nothing is built or written.

    Parameters
    ----------
    design : Design
        The study's points.
    options : SweepOptions
        Its level (which outputs are stored).
    store : str or path-like
        The store folder (its nearest existing parent gives the free disk space).
    chunk_size : int, optional
        Points per task.
    workers : int, optional
        Workers (default: the CPUs); the client holds 4 tasks per worker in flight.
    remaining : int, optional
        Points still to compute (default: all).
    netcdf : str or path-like, optional
        A planned NetCDF export.
    store_chunk : int, optional
        Points per Zarr chunk (default: the runner's choice).

    Returns
    -------
    SizeEstimate
        Store bytes against the free disk [bytes], the client's memory against the available
        memory [bytes], the export's; ``check()`` raises InputError if something does not fit.
    """
    n = len(design)
    remaining = n if remaining is None else remaining
    sizes = output_sizes(options)
    n_params = len(design.parameters)
    stored = sum(s for s, _ in sizes.values())
    in_memory = sum(m for _, m in sizes.values())
    bpp = stored + 8 * n_params + 1 / chunk_size
    n_tasks = -(-n // chunk_size)
    window = 4 * max(workers or os.cpu_count() or 1, 1)
    if store_chunk is None:
        from flapdyn.studies.sweep.runner import _store_chunk

        store_chunk = _store_chunk(chunk_size, n)
    per_block = max(1, store_chunk // chunk_size)
    block_points = min(n, store_chunk)
    client = (CLIENT_BASE_BYTES + design.memory_bytes() + 9 * n_tasks
              + (window + per_block) * chunk_size * in_memory + 4 * block_points * (in_memory + 8 * n_params))
    folder = _existing_folder(Path(store))
    free = shutil.disk_usage(folder).free
    avail = _available_memory()
    est = SizeEstimate(points=n, remaining=remaining, variables=len(sizes), parameters=n_params, level=options.level,
                       bytes_per_point=bpp, store_bytes=bpp * remaining, folder=str(folder), free_disk=free,
                       client_bytes=client, available_memory=avail)
    if est.store_bytes > free:
        est.problems.append("not enough disk for the store")
    if netcdf is not None:
        numeric = {k: s for k, (s, _) in sizes.items() if k != "reason"}
        per_point = sum(numeric.values()) + 8 * n_params + 8 + REASON_TEXT_BYTES
        est.netcdf = str(netcdf)
        est.netcdf_bytes = per_point * n
        est.netcdf_memory = CLIENT_BASE_BYTES + 2 * n * (per_point + 64)     # loaded study + its char-array copy
        est.netcdf_free = shutil.disk_usage(_existing_folder(Path(netcdf))).free
        largest = max(numeric.items(), key=lambda kv: kv[1])
        est.netcdf_largest = (largest[0], largest[1] * n)
        if est.netcdf_bytes > est.netcdf_free:
            est.problems.append("not enough disk for the NetCDF file")
        if largest[1] * n >= NETCDF3_VARIABLE_LIMIT or REASON_TEXT_BYTES * n >= NETCDF3_VARIABLE_LIMIT:
            big = largest[0] if largest[1] >= REASON_TEXT_BYTES else "reason"
            est.problems.append(f"NetCDF3 holds at most 4 GiB per variable ({big} would not fit)")
        client = max(client, est.netcdf_memory)
    if client > avail:
        est.problems.append("not enough memory for the client" if client == est.client_bytes
                            else "not enough memory for the NetCDF export")
    return est


# ------------------------------------------------------------------------------- the integrity

@dataclass
class Damage:
    """What ``inspect_store`` found wrong: variables without readable metadata, store chunks of
    variables that are missing, empty or unreadable, store chunks whose done points still say
    status -1, and chunks of ``chunk_done`` that cannot be read."""

    missing: list = field(default_factory=list)
    chunks: dict = field(default_factory=dict)          # variable -> sorted store-chunk indices
    incomplete: list = field(default_factory=list)      # store-chunk indices
    done_unreadable: list = field(default_factory=list)  # chunk_done chunk indices
    why: dict = field(default_factory=dict)             # (variable, chunk) -> reason

    def __bool__(self) -> bool:
        return bool(self.missing or self.chunks or self.incomplete or self.done_unreadable)

    def add(self, name: str, block: int, why: str) -> None:
        blocks = self.chunks.setdefault(name, [])
        if block not in blocks:
            blocks.append(block)
            blocks.sort()
            self.why[(name, block)] = why

    def blocks(self, parameters=()) -> set:
        """Store chunks whose points must be computed again (not those of a swept coordinate only:
        coordinates are written again from the design)."""
        out = set(self.incomplete)
        for name, blocks in self.chunks.items():
            if name not in parameters:
                out.update(blocks)
        return out

    def describe(self, store_chunk: int, n: int, limit: int = 6) -> str:
        parts = []
        for name in self.missing:
            parts.append(f"{name} has no readable metadata (folder removed?)")
        items = [(name, b) for name, blocks in self.chunks.items() for b in blocks]
        for name, b in items[:limit]:
            parts.append(f"{name} chunk {b} (points {b * store_chunk}-{min((b + 1) * store_chunk, n) - 1}) "
                         f"{self.why.get((name, b), 'unreadable')}")
        if len(items) > limit:
            parts.append(f"and {len(items) - limit} more chunks")
        if self.incomplete:
            shown = ", ".join(map(str, self.incomplete[:limit])) + (" ..." if len(self.incomplete) > limit else "")
            parts.append(f"chunk{'s' if len(self.incomplete) > 1 else ''} {shown} marked done with points not "
                         "computed (status -1)")
        if self.done_unreadable:
            parts.append(f"chunk_done chunk{'s' if len(self.done_unreadable) > 1 else ''} "
                         f"{', '.join(map(str, self.done_unreadable))} unreadable")
        return "; ".join(parts)


def _short(exc: BaseException) -> str:
    text = str(exc).splitlines()[0] if str(exc) else ""
    return f"{type(exc).__name__}: {text}"[:120]


def _metadata_ok(path: Path, name: str, length: int) -> bool:
    try:
        meta = json.loads((path / name / "zarr.json").read_text())
        return meta.get("node_type") == "array" and int(meta["shape"][0]) == length
    except (OSError, ValueError, KeyError, TypeError, IndexError):
        pass
    try:                                                   # zarr v2
        meta = json.loads((path / name / ".zarray").read_text())
        return int(meta["shape"][0]) == length
    except (OSError, ValueError, KeyError, TypeError, IndexError):
        return False


def _chunk_file(path: Path, name: str, arr, block: int) -> Path:
    coords = (block,) + (0,) * (arr.ndim - 1)
    try:
        key = arr.metadata.encode_chunk_key(coords)
    except AttributeError:
        key = "c/" + "/".join(map(str, coords))
    return path / name / key


def read_blocks(arr, blocks, step: int, n: int, group: int = 16):
    """Yield (block, values or the exception) for the given store chunks of ``arr`` (along its
    first axis, ``step`` points each), reading ``group`` adjacent chunks per call."""
    blocks = sorted(blocks)
    i = 0
    while i < len(blocks):
        j = i
        while j + 1 < len(blocks) and blocks[j + 1] == blocks[j] + 1 and j + 1 - i < group:
            j += 1
        first, last = blocks[i], blocks[j]
        try:
            values = arr[first * step:min((last + 1) * step, n)]
        except Exception:             # one of them is bad: read them one by one
            for b in blocks[i:j + 1]:
                try:
                    yield b, arr[b * step:min((b + 1) * step, n)]
                except Exception as exc:
                    yield b, exc
        else:
            for b in blocks[i:j + 1]:
                yield b, values[(b - first) * step:(b - first + 1) * step]
        i = j + 1


def inspect_store(path, outputs, parameters, *, n: int, chunk_size: int, store_chunk: int, full: bool = True,
                  every_chunk_written: bool = False):
    """Check the chunks a sweep store marks done.

    Parameters
    ----------
    path : str or path-like
        The store.
    outputs, parameters : sequence of str
        The output variables and swept coordinates the store must have.
    n, chunk_size, store_chunk : int
        Points of the study, points per task, points per Zarr chunk.
    full : bool, optional
        Decode every chunk (default); else check metadata and that the files exist, not empty.
    every_chunk_written : bool, optional
        The store writes all-fill chunks too, so a missing chunk file is damage (else only a
        missing ``status`` chunk is).

    Returns
    -------
    done : numpy.ndarray
        The store's ``chunk_done`` (tasks in unreadable chunks of it counted as not done).
    damage : Damage
        What is wrong (false when nothing is).
    """
    import warnings

    import numpy as np
    import zarr

    path = Path(path)
    damage = Damage()
    n_tasks = -(-n // chunk_size)
    per_block = max(1, store_chunk // chunk_size)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        group = zarr.open_group(str(path), mode="r")
    done = np.zeros(n_tasks, dtype="i1")
    if not _metadata_ok(path, "chunk_done", n_tasks) or "chunk_done" not in group:
        damage.missing.append("chunk_done")
    else:
        arr = group["chunk_done"]
        step = arr.chunks[0]
        for b, values in read_blocks(arr, range(-(-n_tasks // step)), step, n_tasks):
            if isinstance(values, BaseException):
                damage.done_unreadable.append(b)
            else:
                done[b * step:b * step + len(values)] = values
    done_blocks = sorted({int(t) // per_block for t in np.flatnonzero(done > 0)})
    n_blocks = -(-n // store_chunk)
    for name in list(outputs) + list(parameters):
        if name not in group or not _metadata_ok(path, name, n):
            damage.missing.append(name)
            continue
        arr = group[name]
        blocks = done_blocks if name in outputs else range(n_blocks)
        must_exist = every_chunk_written or name == "status" or name in parameters
        readable = []
        for b in blocks:
            f = _chunk_file(path, name, arr, b)
            try:
                size = f.stat().st_size
            except OSError:
                if must_exist:
                    damage.add(name, b, "missing")
                continue
            if size == 0:
                damage.add(name, b, "empty (0 bytes)")
            else:
                readable.append(b)
        if full or name == "status":
            for b, values in read_blocks(arr, readable, store_chunk, n):
                if isinstance(values, BaseException):
                    damage.add(name, b, f"unreadable ({_short(values)})")
                elif name == "status":
                    tasks = np.arange(b * per_block, min((b + 1) * per_block, n_tasks))
                    marked = tasks[done[tasks] > 0]
                    for t in marked:
                        lo = (t - b * per_block) * chunk_size
                        if np.any(np.asarray(values[lo:lo + chunk_size]) < 0):
                            damage.incomplete.append(b)
                            break
    damage.incomplete = sorted(set(damage.incomplete))
    return done, damage
