"""The runs of a surrogate design: computed by a force source, kept one file per run so that an
interrupted fit resumes where it stopped, and farmed on dask workers for sources that are slow
(a vortex-lattice run takes minutes) on the cluster the sweeps use (studies/sweep/runner.py:
a LocalCluster, or a scheduler address from --scheduler or DASK_SCHEDULER_ADDRESS).

A run file ``RUNS/run-<k>.nc`` holds the final-cycle loads of run k with its perturbation, the
number of samples and the source's description; a resume takes a file whose perturbation,
samples and source match and recomputes any other (saying so).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from flapdyn.errors import InputError
from flapdyn.studies.surrogate.sources import ForceHistories, check_perturbations


def run_design(source, perturbations, samples: int = 200, *, runs_dir=None, farm: bool | None = None,
               scheduler=None, workers: int | None = None, progress: bool = False) -> tuple[ForceHistories, list]:
    """Run every perturbation of a design by a force source, resumably.

    Parameters
    ----------
    source : ForceSource
        The force source.
    perturbations : array_like
        (R, 3) body perturbations (du, dw, dq) [m/s, m/s, rad/s].
    samples : int
        Samples per wingbeat of each run's final cycle.
    runs_dir : path-like, optional
        Keep each run there and resume from it (runs made with other settings are redone).
    farm : bool, optional
        One dask task per run (default: only for sources that say they are slow).
    scheduler : str, optional
        Dask scheduler address (default a LocalCluster, or DASK_SCHEDULER_ADDRESS).
    workers : int, optional
        Number of local dask workers.
    progress : bool
        Show a progress bar.

    Returns
    -------
    histories : ForceHistories
        Every run, in order.
    notes : list of str
        Notes (e.g. stale run files redone).

    Raises
    ------
    InputError
        If the perturbations are not finite (R, 3) or ``runs_dir`` is a file.
    """
    p = check_perturbations(perturbations)
    notes: list[str] = []
    done: dict[int, tuple] = {}
    folder = None if runs_dir is None else Path(runs_dir)
    signature = _signature(source, samples)
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        done, stale = _read_done(folder, p, signature)
        if stale:
            notes.append(f"recomputing {len(stale)} run file(s) made with other settings: {', '.join(stale)}")
        if done:
            notes.append(f"resumed: {len(done)} of {len(p)} runs were already in {folder}")
    todo = [k for k in range(len(p)) if k not in done]
    farm = getattr(source, "slow", False) if farm is None else farm
    if todo and not farm:
        h = source.run(p[todo], samples)
        for i, k in enumerate(todo):
            done[k] = (h.loads[i], h.notes[i], h.phase)
            _save(folder, k, p[k], h.phase, h.loads[i], h.notes[i], signature)
    elif todo:
        _farm(source, p, todo, samples, done, folder, signature, scheduler, workers, progress)
    phase = next(iter(done.values()))[2]
    loads = np.stack([done[k][0] for k in range(len(p))])
    return ForceHistories(p, phase, loads, source.period, tuple(done[k][1] for k in range(len(p)))), notes


def _one_run(source, perturbation, samples):
    h = source.run(perturbation[None, :], samples)
    return h.loads[0], h.notes[0], h.phase


def _farm(source, p, todo, samples, done, folder, signature, scheduler, workers, progress):
    from distributed import as_completed

    from flapdyn.studies.sweep.runner import connect_client

    client, close = connect_client(scheduler, workers)
    try:
        remote = client.scatter(source, broadcast=True)
        futures = {client.submit(_one_run, remote, p[k], samples, pure=False): k for k in todo}
        bar = _bar(len(todo), progress)
        for future in as_completed(list(futures), loop=client.loop):    # the client is not the default one
            k = futures[future]
            loads, note, phase = future.result()
            done[k] = (loads, note, phase)
            _save(folder, k, p[k], phase, loads, note, signature)
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
    finally:
        close()


def _bar(total, progress):
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="run", desc="surrogate runs")


def _signature(source, samples) -> str:
    return json.dumps({"source": source.describe(), "samples": int(samples)}, sort_keys=True, default=str)


def _save(folder, k, perturbation, phase, loads, note, signature) -> None:
    if folder is None:
        return
    import xarray as xr

    ds = xr.Dataset({"loads": (("sample", "output"), loads, {"units": "N or N m", "long_name": "X, Z, M over the "
                                                                      "final cycle, flapdyn body axes"}),
                     "perturbation": (("axis",), perturbation, {"units": "m/s, m/s, rad/s", "long_name": "du, dw, dq"}),
                     "phase": (("sample",), phase, {"units": "1", "long_name": "wingbeat phase t / T"})},
                    coords={"output": ["X", "Z", "M"], "axis": ["u", "w", "q"]},
                    attrs={"Conventions": "CF-1.10", "flapdyn_surrogate_run": 1, "run": int(k), "note": note,
                           "signature": signature})
    target = folder / f"run-{k:04d}.nc"
    tmp = folder / f".run-{k:04d}.{os.getpid()}.part.nc"
    ds.to_netcdf(tmp, engine="scipy")
    os.replace(tmp, target)


def _read_done(folder: Path, p, signature) -> tuple[dict, list]:
    import xarray as xr

    done, stale = {}, []
    for k in range(len(p)):
        path = folder / f"run-{k:04d}.nc"
        if not path.exists():
            continue
        try:
            with xr.open_dataset(path, engine="scipy") as ds:
                ok = (ds.attrs.get("signature") == signature
                      and np.allclose(ds["perturbation"].values, p[k], rtol=1e-12, atol=1e-15))
                if ok:
                    done[k] = (ds["loads"].values.copy(), str(ds.attrs.get("note", "")), ds["phase"].values.copy())
                else:
                    stale.append(path.name)
        except (OSError, ValueError, KeyError):
            stale.append(path.name)
    return done, stale


def check_runs_dir(path) -> Path:
    """A folder for run files: refused if it is a file.

    Parameters
    ----------
    path : path-like
        The folder (it need not exist).

    Returns
    -------
    pathlib.Path
        The folder.

    Raises
    ------
    InputError
        If ``path`` exists and is not a folder.
    """
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise InputError("--runs", str(path), "exists and is not a folder")
    return folder
