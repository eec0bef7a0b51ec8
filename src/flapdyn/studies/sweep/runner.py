"""Run a parameter study on dask.distributed and keep its results in a Zarr store.

``run_sweep(template, design, options, store)`` splits the design's points into chunks of
``chunk_size`` (default DEFAULT_CHUNK of the level, fewer where a study is small); each dask task
evaluates one chunk with one call of ``evaluate_points`` (array code over the chunk, not one task
per point). Results come back to the client, which writes them into the store (so a remote cluster
needs no shared file system) and marks the chunk as done in the ``chunk_done`` variable. The store
is created up front with every variable, so it opens at any time with ``xarray.open_zarr``
(unfinished points have status -1 and NaN), and an interrupted study (Ctrl-C, a killed process)
resumes where it stopped: the same call again recomputes only the chunks not marked done, after
checking that the stored flyer, options and design are the same (else an InputError says to pass
``overwrite``).

Execution: a ``LocalCluster`` of worker processes with one thread each (``workers`` of them,
default: the CPUs this process may use), or an existing cluster (``scheduler``: an address such
as ``tcp://10.0.0.5:8786``, a ``distributed.Client``, or the environment variable
DASK_SCHEDULER_ADDRESS). The template, options and evaluate function go to every worker once
(scattered); each task then carries only its chunk's parameter values. A task that raises
unexpectedly is retried point by point on the worker, so only the culprit point gets status 3;
a task that fails anyway (its worker died, after dask's own retries) is retried one point at a
time, and the point that fails again gets status 3 with the reason; the sweep goes on. A LocalCluster this function started is closed at the end, also on
Ctrl-C.

Writes: the store's Zarr chunks along ``point`` hold several tasks (about STORE_CHUNK_POINTS
points), so each file is written once; the client buffers finished tasks until their store chunk
is complete, or for at most ``flush_s`` seconds, and on Ctrl-C. A killed process loses at most the
buffered tasks, which a resume recomputes.

Safety (studies.sweep.store): before anything is written, the scheduler address (argument or
DASK_SCHEDULER_ADDRESS) is checked for its form, and a study whose store would not fit the free
disk, or whose client would not fit the memory, is refused with the estimate. One process writes
a store at a time (a lock file in the store folder; a stale one of a dead process on this host is
taken over). The store is created lazily (metadata, then the swept coordinates block by block,
then the ``flapdyn_sweep`` attribute; no data chunk until its points are done; every chunk written
gets its file) and is removed again if the run stops before any point is written. A resume first
checks every chunk marked done (metadata, files, decoding, status) and recomputes the damaged
ones, saying so in the notes. Variables and coordinates carry CF-1.10 attributes.

``open_sweep(store)`` gives the Dataset with the swept parameters as coordinates (a grid
unstacked to one dimension per parameter), after checking the store (a damaged one is one
InputError naming its damaged chunks); ``to_netcdf`` writes it with xarray's scipy engine.

dask, distributed, zarr and xarray are imported inside the functions (``flapdyn --help`` stays
fast).
"""

from __future__ import annotations

import hashlib
import json
import pickle
import math
import os
import shutil
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from flapdyn.aero.registry import load_model, register_load_model, user_model
from flapdyn.errors import InputError
from flapdyn.numerics.allocator import THRESHOLDS
from flapdyn.studies.sweep import store as cf
from flapdyn.studies.sweep.design import Design, design_from_dict
from flapdyn.studies.sweep.points import check_model_fields

STORE_FORMAT = 1
# points per task when run_sweep is not given chunk_size: the fastest measured per level on the
# 2-core machine (docs/sweeps.md). An averaged point is cheap (about 0.35 ms), so its chunks are
# large: the client's and the scheduler's work per task, on the same cores, is shared by more
# points (8192 points on 2 workers: 4700-4950 points/s in chunks of 512, 5100-5500 in chunks of
# 1024); a full point's batched Floquet analyses are fastest in chunks of about 64 (their arrays
# leave the cache beyond: 590-630 points/s at 64, 510 at 128).
DEFAULT_CHUNK = {"averaged": 1024, "full": 64}
STORE_CHUNK_POINTS = 4096       # target points per Zarr chunk along `point`
FLUSH_S = 10.0                  # longest a finished task waits in the client's buffer
CONNECT_TIMEOUT_S = 15         # to reach an existing scheduler
WORKER_WAIT_S = 60              # for its first workers
MAX_SINGLE_FAILURES = 3         # failed single-point retries after which a sweep stops retrying
COORD_WRITE_POINTS = 2**20      # swept coordinates are written in blocks of about this many points
SUMMARY_POINTS = 2**20          # the summary reads the store in blocks of about this many points
STATUS_MEANINGS = "-1 not computed yet, 0 ok, 1 trim failed, 2 invalid input, 3 numerical failure"
FAILED = {1: "trim failed", 2: "invalid input", 3: "numerical failure"}
METHOD_LABELS = {"direct": "direct averaging", "second": "second-order averaging",
                 "floquet_hover": "Floquet about hover", "floquet_orbit": "Floquet of the orbit"}


@dataclass
class SweepSummary:
    """What a :func:`run_sweep` call did, and what its store holds now.

    Counts are over the whole store (a resume counts the points of earlier runs too); timings
    and ``computed`` are this call's.

    Attributes
    ----------
    store, flyer, design, level : str
        The store's path, the flyer's name, the design's one-line description, the level.
    points, done, computed, ok : int
        Points of the design, with a result (any status), evaluated by this call, with status 0.
    failed : dict
        Status meaning ('trim failed', 'invalid input', 'numerical failure') -> count.
    chunk_size, chunks, chunks_computed, workers : int
        Points per task, tasks in all, tasks run by this call, workers used.
    elapsed_s, startup_s, compute_s : float
        Seconds: the whole call; cluster start or connection and worker warm-up; first task
        submitted to last result written.
    points_per_second : float
        ``computed / compute_s``.
    stable_fraction : dict
        Method -> fraction of the ok points it finds stable.
    failure_examples : list of dict
        Up to three failed points with their status, reason and parameter values.
    resumed : bool
        Whether the call continued an existing store.
    notes : list of str
        What the call noticed (a repaired store, another chunk size kept, worker versions, ...).
    """

    store: str
    flyer: str
    design: str
    level: str
    points: int
    done: int                       # points with a result (any status)
    computed: int                   # points evaluated in this run
    ok: int
    failed: dict                    # status meaning -> count
    chunk_size: int
    chunks: int
    chunks_computed: int
    workers: int
    elapsed_s: float                # the whole call: store, cluster start, compute, writes
    startup_s: float                # cluster start (or connection) and worker warm-up
    compute_s: float                # first task submitted to last result written
    points_per_second: float        # computed / compute_s
    stable_fraction: dict = field(default_factory=dict)   # method -> fraction of ok points found stable
    failure_examples: list = field(default_factory=list)
    resumed: bool = False
    notes: list = field(default_factory=list)

    @property
    def complete(self) -> bool:
        return self.done == self.points

    def as_dict(self) -> dict:
        out = asdict(self)
        out["complete"] = self.complete
        return _json_safe(out)


def _json_safe(obj):
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if hasattr(obj, "item"):
        return _json_safe(obj.item())
    return obj


# --------------------------------------------------------------------------- study identity

def options_dict(options) -> dict:
    d = asdict(options)
    if d.get("trim_for") is not None:
        d["trim_for"] = list(d["trim_for"])
    return d


def flyer_values(template) -> dict:
    """The template's resolved flat flyer values (file plus fixed overrides), JSON-able."""
    values = getattr(template, "_values", None)
    if values is None:
        return {"repr": repr(template.base)}
    return json.loads(json.dumps(values, sort_keys=True, default=repr))


def flyer_fingerprint(template) -> str:
    text = json.dumps(flyer_values(template), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True)


# --------------------------------------------------------------------------- worker side

def _worker_warmup():
    """Import the evaluation code on a worker (and prove the worker can): its flapdyn version and
    whether it runs with dask's small malloc trim threshold (slow for NumPy, see WORKER_MALLOC)."""
    import flapdyn
    import flapdyn.studies.sweep.evaluate  # noqa: F401

    slow = "MALLOC_TRIM_THRESHOLD_" in os.environ and "MALLOC_MMAP_THRESHOLD_" not in os.environ
    return {"version": flapdyn.__version__, "slow_malloc": slow}


def _failed_outputs(n: int, options, status: int, reason: str) -> dict:
    from flapdyn.studies.sweep.outputs import empty_outputs

    out = empty_outputs(n, options)
    out["status"][:] = status
    out["reason"][:] = reason[:200]
    return out


def _conform(out, n: int, options) -> dict:
    """The evaluate function's outputs with the expected names, shapes and dtypes (missing ones
    filled as failed); ValueError if something cannot be made to fit."""
    import numpy as np

    from flapdyn.studies.sweep.outputs import empty_outputs

    if not isinstance(out, dict):
        raise ValueError(f"evaluate returned {type(out).__name__}, not a dict of arrays")
    full = empty_outputs(n, options)
    for name, target in full.items():
        if name not in out:
            continue
        value = np.asarray(out[name])
        if value.shape != target.shape:
            raise ValueError(f"output {name} has shape {value.shape}, expected {target.shape}")
        full[name] = value.astype(target.dtype, copy=False)
    return full


def _models_to_send(template) -> tuple:
    """The study's load model when it is registered in this process only (not built in)."""
    cls = user_model(load_model(template.base).name)
    return () if cls is None else (cls,)


def _evaluate_task(payload, assignments: dict) -> dict:
    """One task: evaluate one chunk of points (vectorized), never raising for a bad point."""
    import warnings

    import numpy as np

    template, options, evaluate, models = payload
    for cls in models:                    # load models registered in the client's process, not only built in
        register_load_model(cls)
    n = len(next(iter(assignments.values())))
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        try:
            return _conform(evaluate(template, assignments, options), n, options)
        except Exception as exc:          # an unexpected failure of the batch: find the culprit point(s)
            if n == 1:
                return _failed_outputs(1, options, 3, f"evaluation raised {type(exc).__name__}: {exc}")
        parts = []
        for i in range(n):
            one = {k: v[i:i + 1] for k, v in assignments.items()}
            try:
                parts.append(_conform(evaluate(template, one, options), 1, options))
            except Exception as exc:
                parts.append(_failed_outputs(1, options, 3, f"evaluation raised {type(exc).__name__}: {exc}"))
        return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


# --------------------------------------------------------------------------- the store

def _read_attrs(path: Path) -> dict | None:
    """The group attributes of a Zarr store at ``path`` (v3 zarr.json or v2 .zattrs), or None."""
    for name, key in (("zarr.json", "attributes"), (".zattrs", None)):
        f = path / name
        if f.is_file():
            try:
                meta = json.loads(f.read_text())
            except (OSError, ValueError):
                return None
            return meta.get(key, {}) if key else meta
    return None


def _is_sweep_store(path: Path) -> bool:
    attrs = _read_attrs(path)
    return bool(attrs) and "flapdyn_sweep" in attrs


def _store_chunk(chunk_size: int, n: int) -> int:
    per = max(1, round(STORE_CHUNK_POINTS / chunk_size))
    n_tasks = -(-n // chunk_size)
    return chunk_size * max(1, min(per, n_tasks))


def _open_for_writing(path: Path, names=()):
    """(the store's group, its arrays ``names``), opened so that every chunk written gets its
    file, all-fill chunks too (then a missing chunk file of a done chunk is damage, not an empty
    chunk); zarr takes the setting when an array is opened."""
    import zarr

    with zarr.config.set({"array.write_empty_chunks": True}):
        group = zarr.open_group(str(path), mode="r+")
        return group, {name: group[name] for name in names}


def _write_coordinates(path: Path, design: Design, names, first: int = 0, last: int | None = None) -> None:
    """Write the swept coordinates of the points first..last-1 from the design, in blocks."""
    import zarr

    with zarr.config.set({"array.write_empty_chunks": True}):
        group = zarr.open_group(str(path), mode="r+")
        arrays = {p: group[p] for p in names}
        step = max(arrays[names[0]].chunks[0], COORD_WRITE_POINTS - COORD_WRITE_POINTS % arrays[names[0]].chunks[0])
        for a, b, values in design.blocks(step, first, last):
            for p, arr in arrays.items():
                arr[a:b] = values[p]


def _consolidate(path: Path) -> None:
    import warnings

    import zarr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # zarr: consolidated metadata is not in the v3 spec
        zarr.consolidate_metadata(str(path))


def _create_store(path: Path, template, design: Design, options, chunk_size: int) -> None:
    """Write the store's metadata (every variable, lazily: no data chunk is written until its
    points are done), then the swept coordinates block by block, then the ``flapdyn_sweep``
    attribute that makes it a store (a folder without it, e.g. from a process killed while
    creating it, is not one)."""
    import warnings

    import dask.array as da
    import numpy as np
    import xarray as xr

    import flapdyn
    from flapdyn.studies.sweep.outputs import TRAILING_COORDS, output_variables

    n = len(design)
    block = _store_chunk(chunk_size, n)
    n_tasks = -(-n // chunk_size)
    data_vars, encoding = {}, {}
    for name, var in output_variables(options).items():
        trailing = tuple(len(TRAILING_COORDS[d]) for d in var.dims)
        shape, chunks = (n,) + trailing, (block,) + trailing
        if var.dtype.startswith("U"):
            arr, fill = da.full(shape, "", dtype=np.dtypes.StringDType(), chunks=shape), ""
        elif var.dtype.startswith("f"):
            arr, fill = da.full(shape, np.nan, dtype=var.dtype, chunks=shape), None
        else:
            arr, fill = da.full(shape, -1, dtype=var.dtype, chunks=shape), -1
        long_name = f"status of the point ({STATUS_MEANINGS})" if name == "status" else None
        data_vars[name] = (("point",) + var.dims, arr, cf.variable_attrs(name, var, long_name=long_name))
        encoding[name] = {"chunks": chunks}
        if fill is not None:
            encoding[name]["fill_value"] = fill
    coords = {}
    used = {d for v in output_variables(options).values() for d in v.dims}
    for d in used:
        labels = TRAILING_COORDS[d]
        values = np.array(labels, dtype=object) if isinstance(labels[0], str) else np.asarray(labels)
        coords[d] = (d, values, cf.coordinate_attrs(d))
    for name in design.parameters:
        coords[name] = ("point", da.zeros(n, dtype="f8", chunks=n), cf.parameter_metadata(name))
        encoding[name] = {"chunks": (block,), "fill_value": np.nan}
    data_vars["chunk_done"] = (("sweep_chunk",), da.zeros(n_tasks, dtype="i1", chunks=n_tasks),
                               cf.variable_attrs("chunk_done", units="1", long_name=(
                                   f"0 not done, 1 evaluated, 2 task failed (its points have status 3); task chunk "
                                   f"k holds points k*{chunk_size} .. (k+1)*{chunk_size}-1")))
    encoding["chunk_done"] = {"chunks": (min(n_tasks, 65536),), "fill_value": 0}
    created = cf.now_iso()
    attrs = {"Conventions": cf.CONVENTIONS, "title": f"flapdyn sweep of {template.name}: {design.describe()}",
             "source": f"flapdyn {flapdyn.__version__} (flight dynamics of flapping flyers)",
             "history": f"{created} flapdyn {flapdyn.__version__}: created by {cf.command_line()}",
             "references": "docs/sweeps.md of flapdyn", "comment": "one point per design point; status says which "
             "points are computed (-1 not yet); chunk_done which tasks",
             "flyer": template.name, "flyer_source": template.source,
             "flyer_fingerprint": flyer_fingerprint(template), "flyer_values": _canonical(flyer_values(template)),
             "options": _canonical(options_dict(options)), "design": json.dumps(design.to_dict()),
             "design_kind": design.kind, "parameters": " ".join(design.parameters),
             "flapdyn_version": flapdyn.__version__, "n_points": n, "chunk_size": chunk_size,
             "store_chunk": block, "created": created, "date_created": created,
             "every_chunk_written": 1, "status_meanings": STATUS_MEANINGS, **load_model(template.base).attrs()}
    ds = xr.Dataset(data_vars, coords=coords, attrs=attrs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # zarr: consolidated metadata / string dtypes not in the v3 spec
        ds.to_zarr(str(path), mode="a", compute=False, encoding=encoding, consolidated=True)
    _write_coordinates(path, design, list(design.parameters))
    group, _ = _open_for_writing(path)
    group.attrs["flapdyn_sweep"] = STORE_FORMAT
    _consolidate(path)


def _check_same_study(path: Path, attrs: dict, template, design: Design, options) -> None:
    hint = "pass overwrite=True to replace it, or write to another store"
    if attrs.get("flapdyn_sweep") != STORE_FORMAT:
        raise InputError("store", str(path), f"was written by another flapdyn sweep format "
                         f"({attrs.get('flapdyn_sweep')}); {hint}")
    if attrs.get("flyer_fingerprint") != flyer_fingerprint(template):
        raise InputError("store", str(path), f"holds a study of another flyer ({attrs.get('flyer')} from "
                         f"{attrs.get('flyer_source')}, or other fixed values); {hint}")
    if json.loads(attrs.get("options", "null")) != json.loads(_canonical(options_dict(options))):
        raise InputError("store", str(path), f"holds a study with other options ({attrs.get('options')}); {hint}")
    if attrs.get("design") != json.dumps(design.to_dict()):     # key order matters: it is the point order
        stored = design_from_dict(json.loads(attrs["design"])) if attrs.get("design") else None
        if stored is None or stored != design:      # the same values written as a list or as a formula
            raise InputError("store", str(path), f"holds another design ({stored.describe() if stored else '?'}); "
                             f"{hint}")


def _check_target(path: Path) -> None:
    """Refuse a store path that is a file, or a folder that is neither empty nor a sweep store
    (nor one a flapdyn process was creating: it has a lock file), before writing anything there."""
    if path.exists() and not path.is_dir():
        raise InputError("store", str(path), "is a file, not a Zarr folder")
    if path.is_dir():
        holder = cf.lock_holder(path)
        if holder is not None and not _is_sweep_store(path):
            raise InputError("store", str(path), f"is being created by {cf.describe_holder(holder)}: one process "
                             "writes a store at a time; wait for it to finish, then run again")
        entries = cf.store_entries(path)
        has_lock = (path / cf.LOCK_NAME).exists()
        if entries and not _is_sweep_store(path) and not has_lock:
            raise InputError("store", str(path), "exists and is not a flapdyn sweep store; refusing to touch it: "
                             "choose another folder")


@dataclass
class _Prepared:
    resumed: bool
    chunk_size: int
    notes: list
    created: bool             # the store was made by this call (removed again if no point gets computed)


def _prepare_store(path: Path, template, design, options, chunk_size, resume, overwrite, took_over,
                   asked: bool = True) -> _Prepared:
    """Create or check the store (the caller holds its lock)."""
    notes = []
    entries = cf.store_entries(path)
    if entries and not _is_sweep_store(path):
        if not took_over:
            raise InputError("store", str(path), "exists and is not a flapdyn sweep store; refusing to touch it: "
                             "choose another folder")
        notes.append("the store was left half-made by a process that stopped while creating it: made it again")
        cf.clear_store(path)
        entries = []
    if entries and overwrite:
        cf.clear_store(path)
        entries = []
    if entries and not resume:
        raise InputError("store", str(path), "exists; pass overwrite=True (flapdyn sweep --overwrite) to replace it")
    if entries:
        attrs = _read_attrs(path)
        _check_same_study(path, attrs, template, design, options)
        stored = int(attrs["chunk_size"])
        if stored != chunk_size and asked:
            notes.append(f"resumed with the store's chunk size {stored} (asked {chunk_size})")
        return _Prepared(True, stored, notes, False)
    try:
        _create_store(path, template, design, options, chunk_size)
    except BaseException:
        cf.clear_store(path)
        raise
    return _Prepared(False, chunk_size, notes, True)


def _verify_and_repair(path: Path, design: Design, options, chunk_size: int):
    """Resume's check: (chunk_done with the damaged chunks set back to 0, notes). The chunks a
    damaged variable chunk or a status -1 makes suspect are recomputed: their chunk files are
    deleted, their status set to -1 and their tasks to not done; a removed variable gets its
    metadata back from the consolidated metadata; swept coordinates are written again."""
    import numpy as np

    from flapdyn.studies.sweep.outputs import output_variables

    attrs = _read_attrs(path) or {}
    n = len(design)
    store_chunk = int(attrs.get("store_chunk", _store_chunk(chunk_size, n)))
    outputs = list(output_variables(options))
    params = list(design.parameters)
    done, damage = cf.inspect_store(path, outputs, params, n=n, chunk_size=chunk_size, store_chunk=store_chunk,
                                    full=True, every_chunk_written=bool(attrs.get("every_chunk_written")))
    if not damage:
        return done, []
    t0 = time.perf_counter()
    n_tasks = len(done)
    per_block = max(1, store_chunk // chunk_size)
    n_blocks = -(-n // store_chunk)
    text = damage.describe(store_chunk, n)
    redo = set(damage.blocks(params))
    restored = []
    for name in damage.missing:
        _restore_metadata(path, name)
        restored.append(name)
        if name in outputs:
            redo.update(int(t) // per_block for t in np.flatnonzero(done > 0))
    _, arrays = _open_for_writing(path, set(damage.chunks) | {"status", "chunk_done"})
    for name, blocks in damage.chunks.items():
        arr = arrays[name]
        for b in blocks:
            cf_file = cf._chunk_file(path, name, arr, b)
            if cf_file.exists():
                cf_file.unlink()
    if "chunk_done" in damage.missing or damage.done_unreadable:
        arr = arrays["chunk_done"]
        step = arr.chunks[0]
        lost = range(-(-n_tasks // step)) if "chunk_done" in damage.missing else damage.done_unreadable
        for b in lost:
            f = cf._chunk_file(path, "chunk_done", arr, b)
            if f.exists():
                f.unlink()
            arr[b * step:min((b + 1) * step, n_tasks)] = done[b * step:min((b + 1) * step, n_tasks)]
    coords = {p for p in params if p in damage.missing or p in damage.chunks}
    for p in coords:
        blocks = range(n_blocks) if p in damage.missing else damage.chunks[p]
        for b in blocks:
            _write_coordinates(path, design, [p], b * store_chunk, (b + 1) * store_chunk)
    status, done_arr = arrays["status"], arrays["chunk_done"]
    points = 0
    for b in sorted(redo):
        lo, hi = b * per_block, min((b + 1) * per_block, n_tasks)
        done[lo:hi] = 0
        done_arr[lo:hi] = 0
        status[b * store_chunk:min((b + 1) * store_chunk, n)] = -1
        points += min((b + 1) * store_chunk, n) - b * store_chunk
    if restored:
        _consolidate(path)
    note = f"store check: {text}"
    if redo:
        note += f"; recomputing {len(redo)} store chunk{'s' if len(redo) != 1 else ''} ({points} points)"
    if coords:
        note += f"; wrote the swept coordinates {', '.join(sorted(coords))} again"
    if "chunk_done" in damage.missing or damage.done_unreadable:
        note += "; the tasks whose chunk_done was lost are computed again"
    return done, [note + f" ({time.perf_counter() - t0:.2g} s)"]


def _restore_metadata(path: Path, name: str) -> None:
    """Write a variable's zarr.json again from the store's consolidated metadata."""
    try:
        root = json.loads((path / "zarr.json").read_text())
        meta = root["consolidated_metadata"]["metadata"][name]
    except (OSError, ValueError, KeyError, TypeError):
        raise InputError("store", str(path), f"is damaged beyond repair: {name} has no metadata left (not even in "
                         "the consolidated metadata); pass overwrite=True to compute it again") from None
    folder = path / name
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir()
    (folder / "zarr.json").write_text(json.dumps(meta, indent=2))


def _discard_store(path: Path) -> None:
    """Remove what this call wrote into the store folder (its lock stays until released)."""
    import contextlib

    with contextlib.suppress(OSError):
        cf.clear_store(path)


class _Writer:
    """Buffers finished tasks on the client and writes them into the store, one store chunk at a
    time (or every ``flush_s`` seconds, and on ``flush()``), then marks them done. Memory: the
    buffered tasks and one counter per store chunk in progress (the tasks of a chunk still to come
    are counted from the sorted task list when its first task arrives)."""

    def __init__(self, path: Path, names, chunk_size: int, n_points: int, store_chunk: int, flush_s: float):
        self.group, arrays = _open_for_writing(path, list(names) + ["chunk_done"])
        self.done_array = arrays.pop("chunk_done")
        self.arrays = arrays
        self.cs, self.n = chunk_size, n_points
        self.per_block = max(1, store_chunk // chunk_size)
        self.flush_s = flush_s
        self.buffer = {}                 # task -> (mark, outputs)
        self.left_in_block = {}          # block -> tasks of this run not yet buffered
        self.todo = None
        self.last_flush = time.monotonic()
        self.points_written = 0

    def expect(self, tasks) -> None:
        import numpy as np

        self.todo = np.sort(np.asarray(tasks, dtype=np.int64))

    def _left(self, block: int) -> int:
        import numpy as np

        lo, hi = block * self.per_block, (block + 1) * self.per_block
        return int(np.searchsorted(self.todo, hi) - np.searchsorted(self.todo, lo))

    def add(self, task: int, mark: int, outputs: dict) -> None:
        self.buffer[task] = (mark, outputs)
        block = task // self.per_block
        left = self.left_in_block.get(block)
        if left is None:
            left = self._left(block)
        left -= 1
        if left <= 0:
            self.left_in_block.pop(block, None)
            self._write([t for t in self.buffer if t // self.per_block == block])
        else:
            self.left_in_block[block] = left
        if self.buffer and time.monotonic() - self.last_flush > self.flush_s:
            self.flush()

    def flush(self) -> None:
        self._write(list(self.buffer))
        self.last_flush = time.monotonic()

    def _write(self, tasks) -> None:
        import numpy as np

        tasks = sorted(tasks)
        runs, run = [], []
        for t in tasks:
            if run and t != run[-1] + 1:
                runs.append(run)
                run = []
            run.append(t)
        if run:
            runs.append(run)
        for run in runs:
            start, stop = run[0] * self.cs, min((run[-1] + 1) * self.cs, self.n)
            parts = [self.buffer[t][1] for t in run]
            for name, arr in self.arrays.items():
                value = parts[0][name] if len(parts) == 1 else np.concatenate([p[name] for p in parts])
                if name == "reason":
                    value = value.astype(object)
                arr[start:stop] = value
            marks = np.array([self.buffer[t][0] for t in run], dtype="i1")
            self.done_array[run[0]:run[-1] + 1] = marks
            self.points_written += stop - start
            for t in run:
                del self.buffer[t]


# --------------------------------------------------------------------------- the cluster

def _usable_cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _scheduler_source(scheduler):
    """(what to connect to, the name errors give it): a distributed.Client, an address checked
    for its form (from ``scheduler`` or else the environment variable DASK_SCHEDULER_ADDRESS, the
    same check and the same one-line error for both), or None for a LocalCluster."""
    if scheduler is not None and not isinstance(scheduler, str):
        from distributed import Client

        if isinstance(scheduler, Client):
            return scheduler, "scheduler"
        raise InputError("scheduler", scheduler, "an address such as tcp://host:8786 or a distributed.Client")
    if scheduler:
        return _check_address(scheduler.strip(), "scheduler"), "scheduler"
    env = os.environ.get("DASK_SCHEDULER_ADDRESS", "").strip()
    if env:
        return _check_address(env, "DASK_SCHEDULER_ADDRESS"), "DASK_SCHEDULER_ADDRESS"
    return None, "workers"


def _check_address(address: str, name: str) -> str:
    """A dask scheduler address (SCHEME://HOST:PORT; tcp:// if no scheme), or InputError."""
    from distributed.comm import registry
    from distributed.comm.addressing import parse_address, parse_host_port

    allowed = "not a dask scheduler address; allowed: [tcp://]HOST:PORT, e.g. tcp://10.0.0.5:8786"
    try:
        scheme, location = parse_address(address)
        if scheme not in ("inproc", "ucx"):
            registry.get_backend(scheme)
            host, port = parse_host_port(location)
            if not host or not 0 < int(port) < 65536:
                raise ValueError(address)
    except (ValueError, TypeError):
        raise InputError(name, address, allowed) from None
    return address


def _connect(source, name, workers):
    """(client, cluster or None, owns the client, address text)."""
    from distributed import Client

    if isinstance(source, Client):
        return source, None, False, str(source.scheduler.address)
    if source:
        try:
            client = Client(source, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(name, source, f"cannot connect to a dask scheduler there ({exc})") from None
        try:
            client.wait_for_workers(workers or 1, timeout=WORKER_WAIT_S)
        except TimeoutError:
            _close(client, None)
            raise InputError(name, source, f"fewer than {workers or 1} workers joined within "
                             f"{WORKER_WAIT_S} s") from None
        return client, None, True, source
    n = _usable_cpus() if workers is None else workers
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise InputError("workers", n, "allowed: an integer >= 1")
    cluster = start_local_cluster(n)
    client = Client(cluster, set_as_default=False)
    return client, cluster, True, cluster.scheduler_address


def connect_client(scheduler=None, workers: int | None = None):
    """A dask client made as sweeps make it, for other farms of tasks (e.g. surrogate runs).

    Parameters
    ----------
    scheduler : str or distributed.Client, optional
        As for :func:`run_sweep` (default: DASK_SCHEDULER_ADDRESS, else a LocalCluster).
    workers : int, optional
        Workers of the LocalCluster (default: one per usable CPU), or to wait for.

    Returns
    -------
    client : distributed.Client
    close : callable
        Closes what this call opened (nothing for a client passed in).

    Raises
    ------
    InputError
        If the address is malformed, cannot be reached, or too few workers join in time.
    """
    source, name = _scheduler_source(scheduler)
    client, cluster, owns, _ = _connect(source, name, workers)
    return client, ((lambda: _close(client, cluster)) if owns else (lambda: None))


# glibc malloc settings for the workers (numerics.allocator). dask's nanny starts workers with
# MALLOC_TRIM_THRESHOLD_ = 64 KiB, which also switches off glibc's adaptive mmap threshold: every
# array over 128 KiB is then mmapped and unmapped again, and evaluate_points ran 30 % (averaged) to
# 50 % (full) slower than in a plain process (measured on the 2-core machine, docs/sweeps.md).
WORKER_MALLOC = THRESHOLDS
# The worker's statistical profiler (a stack sample of the task thread every 10 ms, for the
# dashboard's profile page) and the event loop's 20 ms health tick take the GIL from the task:
# without them a task of 512 averaged points ran 5-10 % faster on the 2-core machine (docs/sweeps.md).
WORKER_CONFIG = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s"}


def start_local_cluster(n_workers: int | None = None, **kwargs):
    """A dask LocalCluster set up for sweeps; close it when done.

    ``n_workers`` processes with one thread each, no fixed dashboard port, quiet logs, worker
    malloc settings that do not slow NumPy down (WORKER_MALLOC), no worker profiler and a slow
    event-loop tick (WORKER_CONFIG), and SIGINT ignored in the workers (Ctrl-C goes to this
    process, which closes the cluster).

    Parameters
    ----------
    n_workers : int, optional
        Worker processes (default: one per usable CPU).
    **kwargs
        Passed to ``distributed.LocalCluster``.

    Returns
    -------
    distributed.LocalCluster
    """
    import logging
    import signal
    import threading

    import dask
    from distributed import LocalCluster

    env = {**dask.config.get("distributed.nanny.pre-spawn-environ", {}), **WORKER_MALLOC}
    options = {"n_workers": n_workers or _usable_cpus(), "threads_per_worker": 1, "processes": True,
               "dashboard_address": ":0", "silence_logs": logging.ERROR, **kwargs}
    # The workers are started with SIGINT ignored (they inherit it): Ctrl-C in a terminal reaches the
    # whole process group, and this process, not each worker, should handle it (close the cluster).
    restore = None
    if threading.current_thread() is threading.main_thread():
        restore = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with dask.config.set({"distributed.nanny.pre-spawn-environ": env, **WORKER_CONFIG}):
            cluster = LocalCluster(**options)
    finally:
        if restore is not None:
            signal.signal(signal.SIGINT, restore)
    from distributed import Client

    try:
        with Client(cluster, set_as_default=False) as client:    # also for workers the nanny restarts later
            client.register_plugin(_ignore_sigint_plugin(), name="flapdyn-ignore-sigint")
    except BaseException:
        cluster.close()
        raise
    return cluster


def _ignore_sigint_plugin():
    """A worker plugin that ignores SIGINT in the worker process (defined here so that importing
    this module does not import distributed)."""
    from distributed.diagnostics.plugin import WorkerPlugin

    class IgnoreSigint(WorkerPlugin):
        def setup(self, worker):
            import signal
            import threading

            if threading.current_thread() is threading.main_thread():
                signal.signal(signal.SIGINT, signal.SIG_IGN)

    return IgnoreSigint()


def _worker_notes(info: dict) -> list:
    import flapdyn

    notes = []
    versions = sorted({str(v.get("version")) for v in info.values() if isinstance(v, dict)})
    if versions and versions != [flapdyn.__version__]:
        notes.append(f"the workers run flapdyn {', '.join(versions)}, this process {flapdyn.__version__}")
    slow = sum(1 for v in info.values() if isinstance(v, dict) and v.get("slow_malloc"))
    if slow:
        notes.append(f"{slow} worker(s) run with dask's MALLOC_TRIM_THRESHOLD_ and no MALLOC_MMAP_THRESHOLD_, "
                     "which slows the evaluation by 30-50 %; see docs/sweeps.md (remote clusters)")
    return notes


def _n_workers(client) -> int:
    try:
        return len(client.scheduler_info(n_workers=-1)["workers"])
    except TypeError:
        return len(client.scheduler_info()["workers"])


# --------------------------------------------------------------------------- run

def run_sweep(template, design: Design, options, store, *, chunk_size: int | None = None, scheduler=None,
              workers: int | None = None, progress: bool = True, resume: bool = True, overwrite: bool = False,
              evaluate=None, callback=None, retry_failed: bool = True, flush_s: float = FLUSH_S,
              send: str = "scatter", netcdf=None) -> SweepSummary:
    """Run (or resume) a parameter study on dask.distributed into a Zarr store.

    The design's points are split into tasks of ``chunk_size`` points; each task evaluates its
    points as one batch (``evaluate_points``: trim, cycle-averaged derivatives, the averaged
    eigenvalues and, at level 'full', second-order averaging and both Floquet analyses). The
    client submits a bounded window of tasks (4 per worker), writes each result into the store
    as it arrives and marks its chunk done, so memory stays bounded for any number of points and
    an interrupted study resumes where it stopped.

    Parameters
    ----------
    template : FlyerTemplate
        The base flyer (file plus fixed overrides) that every point starts from.
    design : GridDesign, ZipDesign or RandomDesign
        The points: values of the swept flyer fields.
    options : SweepOptions
        Trim method and variable, level ('averaged' or 'full'), Floquet steps, aero form.
    store : str or path-like
        The Zarr folder of the results (created; or resumed, see ``resume``).
    chunk_size : int, optional
        Points per task. Default: ``DEFAULT_CHUNK[options.level]`` (1024 averaged, 64 full), made
        smaller where the study would give fewer than 4 tasks per worker
        (:func:`default_chunk_size`). A resume keeps the store's.
    scheduler : str or distributed.Client, optional
        An existing cluster: its address (``tcp://host:8786``) or a client. Default: the
        environment variable DASK_SCHEDULER_ADDRESS, else a LocalCluster started (and closed
        again) by this call.
    workers : int, optional
        Worker processes of the LocalCluster (one thread each; default: one per usable CPU);
        with ``scheduler``: how many workers to wait for.
    progress : bool, optional
        Show a progress bar on stderr (default True).
    resume : bool, optional
        Continue an existing store of the same study (default True); else an existing store is
        an error unless ``overwrite``.
    overwrite : bool, optional
        Replace an existing store (default False).
    evaluate : callable, optional
        The chunk function ``evaluate(template, assignments, options) -> dict of arrays``
        (default ``evaluate_points``; must be picklable).
    callback : callable, optional
        ``callback(task, summary_so_far)`` on the client after each finished task; raising
        KeyboardInterrupt there interrupts the sweep like Ctrl-C.
    retry_failed : bool, optional
        A resume also recomputes tasks that failed (``chunk_done`` = 2; default True).
    flush_s : float, optional
        Longest time [s] a finished task waits in the client's buffer before it is written.
    send : {'scatter', 'closure'}, optional
        Send the template to every worker once ('scatter', default) or pickle it with each task.
    netcdf : str or path-like, optional
        A NetCDF file the caller will export the study to: its memory and disk are checked up
        front with the store's.

    Returns
    -------
    SweepSummary
        Counts over the whole store (points done, ok, failed by reason, stable fractions),
        timings (``startup_s``, ``compute_s`` [s]) and ``points_per_second`` of this run.

    Raises
    ------
    InputError
        If an argument is invalid (chunk_size or workers < 1, a malformed scheduler address, a
        load-model parameter of another model), the store exists and holds another study (or
        ``resume`` is False), the store is locked by another process, the study does not fit the
        free disk or memory (store.estimate_sweep), or the cluster cannot be reached or its
        workers cannot import flapdyn. A bad point never raises: it gets a status (1 trim failed,
        2 invalid input, 3 numerical failure) and a reason.
    KeyboardInterrupt
        On Ctrl-C (or from ``callback``), after writing the finished tasks; the same call again
        resumes.

    See Also
    --------
    open_sweep : The store as an xarray Dataset.
    to_netcdf : Export a study to NetCDF.

    Notes
    -----
    Before anything is written the scheduler address is checked and the store's size estimated;
    one process writes a store at a time (a lock file). A resume first checks every chunk marked
    done and recomputes the damaged ones. A new store is removed again if the run stops before
    any point is written. The store's variables carry CF-1.10 attributes; docs/sweeps.md
    describes the outputs.

    Examples
    --------
    >>> import flapdyn
    >>> from flapdyn.studies.sweep import FlyerTemplate, SweepOptions
    >>> design = flapdyn.GridDesign({"kinematics.frequency": [20.0, 25.0, 30.0]})
    >>> summary = flapdyn.run_sweep(FlyerTemplate("hawkmoth"), design, SweepOptions(level="averaged"),
    ...                             "study.zarr", workers=2)          # doctest: +SKIP
    >>> ds = flapdyn.open_sweep("study.zarr")                         # doctest: +SKIP
    """
    from flapdyn.studies.sweep.evaluate import evaluate_points

    t_start = time.perf_counter()
    asked = chunk_size is not None
    if asked:
        chunk_size = _positive_int("chunk_size", chunk_size)
    if workers is not None:
        workers = _positive_int("workers", workers)
    if not isinstance(design, Design):
        raise InputError("design", type(design).__name__, "a GridDesign, ZipDesign or RandomDesign")
    evaluate = evaluate or evaluate_points
    check_model_fields(template, design.parameters)
    path = Path(store)
    source, source_name = _scheduler_source(scheduler)
    if not asked:
        chunk_size = default_chunk_size(options.level, len(design), workers if source else workers or _usable_cpus())
    _check_target(path)
    _check_size(path, design, options, chunk_size, workers, netcdf)
    lock = cf.StoreLock(path)
    with lock:
        prep = _prepare_store(path, template, design, options, chunk_size, resume, overwrite, bool(lock.notes), asked)
        notes = list(lock.notes) + prep.notes
        try:
            return _run_locked(path, template, design, options, prep, notes, source, source_name, workers,
                               progress, evaluate, callback, retry_failed, flush_s, send, t_start)
        except BaseException:
            if prep.created and not _any_done(path):       # nothing computed: leave no half-made store
                _discard_store(path)
            raise


def default_chunk_size(level: str, n_points: int, workers: int | None = None) -> int:
    """Points per task when run_sweep is not given ``chunk_size``.

    Parameters
    ----------
    level : {'averaged', 'full'}
        The study's level (SweepOptions.level).
    n_points : int
        Points of the design.
    workers : int, optional
        Workers expected (None: unknown, e.g. a remote cluster).

    Returns
    -------
    int
        DEFAULT_CHUNK[level], made smaller where the study would give fewer than 4 tasks per
        worker (so that the workers finish together).
    """
    base = DEFAULT_CHUNK.get(level, 256)
    if not workers:
        return base
    return max(1, min(base, -(-n_points // (4 * workers))))


def _any_done(path: Path) -> bool:
    """Whether the store marks any task done (False if it cannot be read)."""
    import numpy as np
    import zarr

    try:
        arr = zarr.open_group(str(path), mode="r")["chunk_done"]
        step = arr.chunks[0]
        return any(np.any(np.asarray(arr[a:a + step]) > 0) for a in range(0, arr.shape[0], step))
    except Exception:
        return False


def _check_size(path: Path, design, options, chunk_size, workers, netcdf) -> None:
    """Refuse a study that does not fit this machine (for a resume: its points still to compute)."""
    remaining, store_chunk = len(design), None
    attrs = _read_attrs(path) if path.is_dir() else None
    if attrs and "flapdyn_sweep" in attrs and int(attrs.get("n_points", -1)) == len(design):
        chunk_size = int(attrs.get("chunk_size", chunk_size))
        store_chunk = int(attrs.get("store_chunk", 0)) or None
        done = _done_tasks(path)
        if done is not None:
            remaining = max(0, len(design) - done * chunk_size)
    cf.estimate_sweep(design, options, path, chunk_size=chunk_size, workers=workers, remaining=remaining,
                      netcdf=netcdf, store_chunk=store_chunk or _store_chunk(chunk_size, len(design))).check()


def _done_tasks(path: Path):
    import numpy as np
    import zarr

    try:
        arr = zarr.open_group(str(path), mode="r")["chunk_done"]
        step = arr.chunks[0]
        return sum(int(np.count_nonzero(np.asarray(arr[a:a + step]) > 0)) for a in range(0, arr.shape[0], step))
    except Exception:
        return None


def _run_locked(path, template, design, options, prep, notes, source, source_name, workers, progress, evaluate,
                callback, retry_failed, flush_s, send, t_start) -> SweepSummary:
    """run_sweep once the store is locked and prepared."""
    import numpy as np
    import zarr

    from flapdyn.studies.sweep.outputs import output_variables

    chunk_size = prep.chunk_size
    n = len(design)
    n_tasks = -(-n // chunk_size)
    if prep.resumed:
        done, check_notes = _verify_and_repair(path, design, options, chunk_size)
        notes.extend(check_notes)
    else:
        done = np.zeros(n_tasks, dtype="i1")
    group = zarr.open_group(str(path), mode="r")
    store_chunk = int(group.attrs["store_chunk"])
    todo = np.flatnonzero((done == 0) | ((done == 2) & retry_failed)).astype(np.int64)
    names = list(output_variables(options))
    computed = chunks_computed = 0
    startup = compute = 0.0
    n_workers = 0
    if todo.size:
        writer = _Writer(path, names, chunk_size, n, store_chunk, flush_s)
        writer.expect(todo)
        t0 = time.perf_counter()
        client, cluster, owns, address = _connect(source, source_name, workers)
        bar = None
        try:
            try:
                info = client.run(_worker_warmup)
            except Exception as exc:
                raise InputError(source_name if source else "scheduler", address, f"a worker cannot import flapdyn "
                                 f"({type(exc).__name__}: {exc})") from None
            notes.extend(_worker_notes(info))
            n_workers = _n_workers(client)
            payload = (template, options, evaluate, _models_to_send(template))
            if send == "scatter":
                try:
                    payload = client.scatter(payload, broadcast=True, hash=False)
                except (ImportError, AttributeError, TypeError, pickle.PicklingError) as exc:
                    raise InputError("aero.model", template.base.aero.model, "the load model registered in this "
                                     f"process cannot be sent to the workers ({type(exc).__name__}: {exc}); make its "
                                     "module importable there (installed, or on their sys.path) or send it by value "
                                     "(cloudpickle.register_pickle_by_value(module))") from None
            startup = time.perf_counter() - t0
            from tqdm import tqdm

            last = n_tasks - 1
            todo_points = int(todo.size) * chunk_size - (chunk_size - (n - last * chunk_size) if todo[-1] == last else 0)
            bar = tqdm(total=n, initial=n - todo_points, unit="pt", desc="sweep", disable=not progress,
                       file=sys.stderr, smoothing=0.05, mininterval=0.5, dynamic_ncols=True)
            t1 = time.perf_counter()
            try:
                computed, chunks_computed = _execute(client, design, options, payload, todo, chunk_size, n,
                                                     n_workers, writer, bar, callback)
            finally:
                writer.flush()
                compute = time.perf_counter() - t1
        finally:
            if bar is not None:
                bar.close()
            if owns:
                _close(client, cluster)
    summary = _summarize(path, n, chunk_size, n_tasks, options)
    if computed:
        _add_history(path, f"computed {computed} points")
    summary.update(computed=computed, chunks_computed=chunks_computed, workers=n_workers, resumed=prep.resumed,
                   elapsed_s=time.perf_counter() - t_start, startup_s=startup, compute_s=compute,
                   points_per_second=computed / compute if compute > 0 else math.nan, notes=notes)
    if not todo.size and prep.resumed:
        notes.append("nothing left to compute: every chunk of the store is done")
    return SweepSummary(store=str(path), flyer=template.name, design=design.describe(), level=options.level,
                        **summary)


def _add_history(path: Path, what: str) -> None:
    """Append a line to the store's CF ``history``."""
    import flapdyn

    group, _ = _open_for_writing(path)
    history = str(group.attrs.get("history", "")).rstrip("\n")
    line = f"{cf.now_iso()} flapdyn {flapdyn.__version__}: {what} ({cf.command_line()})"
    group.attrs["history"] = f"{history}\n{line}" if history else line
    _consolidate(path)


def _positive_int(name, value) -> int:
    import numpy as np

    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InputError(name, value, "allowed: an integer >= 1")
    return int(value)


def _execute(client, design, options, payload, todo, chunk_size, n, n_workers, writer, bar, callback):
    """Submit the chunks (a bounded window of them at a time), hand each result to the writer.

    A chunk whose task fails (its worker died, or something outside evaluate raised) is retried
    point by point, one single-point task at a time, so that a point that kills its worker takes
    no innocent point with it; after MAX_SINGLE_FAILURES failed single points the remaining
    retries are given up (status 3 with the chunk's reason)."""
    from collections import deque

    from distributed import as_completed

    run_id = os.urandom(4).hex()
    window = max(4, 4 * max(n_workers, 1))
    queue = (int(t) for t in todo)
    inflight = {}                    # future key -> (task, j): j None for a chunk, else the point in it
    retry = {}                       # task -> {"out": outputs, "left": deque of j, "why": str, "failed": int}
    retry_order = deque()
    state = {"single_busy": False, "single_failures": 0, "computed": 0, "tasks": 0}
    ac = as_completed(with_results=True, raise_errors=False, loop=client.loop)

    def size_of(task):
        return min(chunk_size, n - task * chunk_size)

    def submit_chunk() -> None:
        task = next(queue, None)
        if task is None:
            return
        start = task * chunk_size
        assignments = design.chunk(start, start + size_of(task))
        fut = client.submit(_evaluate_task, payload, assignments, key=f"flapdyn-sweep-{run_id}-{task}")
        inflight[fut.key] = (task, None)
        ac.add(fut)

    def finish(task, mark, outputs) -> None:
        writer.add(task, mark, outputs)
        state["computed"] += size_of(task)
        state["tasks"] += 1
        bar.update(size_of(task))
        if callback is not None:
            callback(task, {"computed": state["computed"], "tasks": state["tasks"]})

    def submit_single() -> None:
        while retry_order and not state["single_busy"]:
            task = retry_order[0]
            r = retry[task]
            if state["single_failures"] >= MAX_SINGLE_FAILURES:
                r["left"].clear()
                r["failed"] += 1
            if not r["left"]:
                retry_order.popleft()
                del retry[task]
                finish(task, 2 if r["failed"] else 1, r["out"])
                continue
            j = r["left"][0]
            point = task * chunk_size + j
            fut = client.submit(_evaluate_task, payload, design.chunk(point, point + 1),
                                key=f"flapdyn-sweep-{run_id}-{task}-point-{j}")
            inflight[fut.key] = (task, j)
            ac.add(fut)
            state["single_busy"] = True

    try:
        for _ in range(window):
            submit_chunk()
        for fut, result in ac:
            task, j = inflight.pop(fut.key)
            ok = fut.status == "finished"
            if not ok:
                exc = result[1] if isinstance(result, tuple) and len(result) == 3 else result
                why = f"task failed ({type(exc).__name__}: {exc})"[:200]
            del fut
            if j is None:
                if ok:
                    finish(task, 1, result)
                elif size_of(task) == 1:
                    finish(task, 2, _failed_outputs(1, options, 3, why))
                else:
                    retry[task] = {"out": _failed_outputs(size_of(task), options, 3, why),
                                   "left": deque(range(size_of(task))), "why": why, "failed": 0}
                    retry_order.append(task)
                submit_chunk()
            else:
                r = retry[task]
                r["left"].popleft()
                if ok:
                    for name, value in result.items():
                        r["out"][name][j] = value[0]
                else:
                    r["out"]["reason"][j] = why
                    r["failed"] += 1
                    state["single_failures"] += 1
                state["single_busy"] = False
            del result
            submit_single()
    finally:
        left = list(ac.futures)
        ac.clear()
        if left:
            try:
                client.cancel(left, force=True)
            except Exception:        # the connection may be gone already (Ctrl-C, lost scheduler)
                pass
    return state["computed"], state["tasks"]


def _close(client, cluster) -> None:
    import contextlib
    import logging

    quiet = logging.getLogger("distributed")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)
    try:
        with contextlib.suppress(Exception):
            client.close(timeout=10)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=10)
    finally:
        quiet.setLevel(level)


def _summarize(path: Path, n: int, chunk_size: int, n_tasks: int, options) -> dict:
    """Counts over the whole store, read in blocks (the store is never loaded whole)."""
    import numpy as np
    import zarr

    g = zarr.open_group(str(path), mode="r")
    status_arr = g["status"]
    flags = {m: g[f"stable_{m}"] for m in METHOD_LABELS if f"stable_{m}" in g}
    step = max(status_arr.chunks[0], SUMMARY_POINTS - SUMMARY_POINTS % status_arr.chunks[0])
    done = ok = 0
    failed = dict.fromkeys(FAILED, 0)
    stable = {m: [0, 0] for m in flags}             # stable, answered
    bad = []
    for a in range(0, n, step):
        status = np.asarray(status_arr[a:a + step])
        done += int(np.count_nonzero(status >= 0))
        good = status == 0
        ok += int(good.sum())
        for s in FAILED:
            failed[s] += int(np.count_nonzero(status == s))
        if len(bad) < 3:
            bad.extend((a + np.flatnonzero(status > 0)[:3 - len(bad)]).tolist())
        if good.any():
            for m, arr in flags.items():
                flag = np.asarray(arr[a:a + step])[good]
                stable[m][0] += int(np.count_nonzero(flag == 1))
                stable[m][1] += int(np.count_nonzero(flag >= 0))
    fractions = {m: (s / k if k else math.nan) for m, (s, k) in stable.items()}
    examples = []
    if bad:
        params = [p for p in str(g.attrs.get("parameters", "")).split() if p]
        for i in bad:
            examples.append({"point": int(i), "status": int(status_arr[int(i)]), "reason": str(g["reason"][int(i)]),
                             **{p: float(g[p][int(i)]) for p in params}})
    return {"points": n, "done": done, "ok": ok, "failed": {FAILED[s]: c for s, c in failed.items()},
            "chunk_size": chunk_size, "chunks": n_tasks, "stable_fraction": fractions, "failure_examples": examples}


# --------------------------------------------------------------------------- reading

VERIFY = ("quick", "full", "none")


def _check_store(path: Path, attrs: dict, design: Design, full: bool) -> None:
    """InputError naming what is damaged, if anything is, for open_sweep and to_netcdf."""
    from flapdyn.studies.sweep.outputs import SweepOptions, output_variables

    try:
        opts = json.loads(attrs["options"])
        options = SweepOptions(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in opts.items()})
        n, chunk_size, store_chunk = int(attrs["n_points"]), int(attrs["chunk_size"]), int(attrs["store_chunk"])
    except (KeyError, ValueError, TypeError, InputError):
        return                                          # an older layout: nothing to check against
    _, damage = cf.inspect_store(path, list(output_variables(options)), list(design.parameters), n=n,
                                 chunk_size=chunk_size, store_chunk=store_chunk, full=full,
                                 every_chunk_written=bool(attrs.get("every_chunk_written")))
    if damage:
        holder = cf.lock_holder(path)
        busy = f" (it is being written by {cf.describe_holder(holder)}: try again when it is done)" if holder else ""
        raise InputError("store", str(path), f"is damaged: {damage.describe(store_chunk, n)}{busy}; run the same "
                         "sweep again to recompute them (a resume checks and repairs the store)")


def open_sweep(store, *, verify: str = "quick"):
    """Open a sweep store as an xarray Dataset (lazy, dask-backed).

    Parameters
    ----------
    store : str or path-like
        The Zarr folder written by :func:`run_sweep` (complete or not).
    verify : {'quick', 'full', 'none'}, optional
        'quick' (default) checks that every variable is there and that the chunks of the points
        marked done have their files; 'full' also decodes every such chunk; 'none' checks
        nothing.

    Returns
    -------
    xarray.Dataset
        Every output with its units and long name (CF-1.10 attributes). A grid is unstacked to
        one dimension per swept parameter (in the design's order, coordinates = the axis
        values); zipped and random designs lie along ``point`` with the parameters as
        coordinates. Points not computed yet have status -1 and NaN. Attributes include
        ``flyer``, ``options`` and ``design`` (JSON), ``flapdyn_version``, ``points_done`` and
        ``complete``.

    Raises
    ------
    InputError
        If ``store`` is not a flapdyn sweep store, ``verify`` is not one of the choices, or the
        store is damaged (one message naming the damaged variables and chunks; running the same
        sweep again repairs it).

    See Also
    --------
    run_sweep : Run or resume the study.
    to_netcdf : Export it to NetCDF.
    """
    import warnings

    import numpy as np
    import xarray as xr

    path = Path(store)
    if verify not in VERIFY:
        raise InputError("verify", verify, f"allowed: {', '.join(VERIFY)}")
    if not _is_sweep_store(path):
        raise InputError("store", str(path), "is not a flapdyn sweep store (no Zarr group with flapdyn_sweep attrs)")
    attrs = _read_attrs(path)
    design = design_from_dict(json.loads(attrs["design"]))
    if verify != "none":
        _check_store(path, attrs, design, full=verify == "full")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = xr.open_zarr(str(path), consolidated=True, chunks={})
    done = ds["chunk_done"].values
    ds = ds.drop_vars("chunk_done")
    attrs = dict(ds.attrs)
    attrs.setdefault("Conventions", cf.CONVENTIONS)
    chunk_size, n = int(attrs.get("chunk_size", 1)), ds.sizes["point"]
    finished = np.flatnonzero(done > 0)         # every point of a done task has its status (checked above)
    attrs["points_done"] = int(finished.size * chunk_size - (chunk_size * done.size - n if done.size and done[-1] > 0
                                                             else 0))
    attrs["complete"] = int(bool(done.size) and bool(np.all(done > 0)))
    if design.kind != "grid":
        ds = ds.assign_coords(point=("point", np.arange(ds.sizes["point"]), cf.coordinate_attrs("point")))
        ds.attrs = attrs
        return cf.apply_cf(ds, design.parameters)
    shape = design.shape
    out = {}
    for name, var in ds.data_vars.items():
        data = var.data.reshape(shape + var.shape[1:])
        out[name] = xr.Variable(design.parameters + var.dims[1:], data, var.attrs, var.encoding)
    coords = {p: (p, design.axis(p), ds[p].attrs) for p in design.parameters}
    coords.update({d: ds[d] for d in ds.dims if d != "point" and d in ds.coords})
    return cf.apply_cf(xr.Dataset(out, coords=coords, attrs=attrs), design.parameters)


def to_netcdf(store_or_dataset, path) -> str:
    """Write a study to NetCDF (xarray's scipy engine, NetCDF3).

    Strings become character arrays and 64-bit integers 32-bit (NetCDF3 has neither).

    Parameters
    ----------
    store_or_dataset : str, path-like or xarray.Dataset
        A sweep store (checked whole first, ``open_sweep(verify='full')``) or its Dataset.
    path : str or path-like
        The NetCDF file to write.

    Returns
    -------
    str
        The path written.

    Raises
    ------
    InputError
        If the store is damaged or cannot be read whole (never a file with silent NaN).
    """
    import warnings

    import numpy as np
    import xarray as xr

    if isinstance(store_or_dataset, xr.Dataset):
        ds, source = store_or_dataset, "dataset"
    else:
        ds, source = open_sweep(store_or_dataset, verify="full"), str(store_or_dataset)
    try:
        ds = ds.load()
    except Exception as exc:          # a chunk that decodes no more
        raise InputError("store", source, f"cannot be read whole ({type(exc).__name__}: "
                         f"{str(exc).splitlines()[0] if str(exc) else ''}); open_sweep(store, verify='full') names "
                         "the damaged chunks, a resume recomputes them") from None
    ds = ds.copy()
    for name in list(ds.variables):
        v = ds[name]
        if v.dtype.kind == "T" or (v.dtype.kind == "O"):
            ds[name] = v.astype(object) if name not in ds.dims else v
        elif v.dtype.kind in "iu" and v.dtype.itemsize == 8:
            ds[name] = v.astype("i4")
    if "point" in ds.coords and ds["point"].dtype.itemsize == 8:
        ds = ds.assign_coords(point=("point", ds["point"].values.astype("i4"), ds["point"].attrs))
    for name in list(ds.variables):               # CF: flag_values of the variable's own type
        attrs = ds[name].attrs
        if "flag_values" in attrs:
            attrs["flag_values"] = np.asarray(attrs["flag_values"], dtype=ds[name].dtype)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds.to_netcdf(str(path), engine="scipy")
    return str(path)
