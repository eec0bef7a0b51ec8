"""studies.sweep.runner on a real dask LocalCluster (worker processes): the numbers equal single-
point evaluations and `analyze`, interrupted sweeps resume without recomputing finished chunks, bad
points and failing tasks are recorded while the rest finishes, the scheduler address (argument or
DASK_SCHEDULER_ADDRESS) connects to a separately started cluster, the store opens in xarray and
round-trips through NetCDF."""

import functools
import json
import os
import sys
import uuid

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")
pytest.importorskip("zarr")
import cloudpickle  # noqa: E402  (comes with distributed)
import xarray as xr  # noqa: E402

from flapdyn.aero.loads import LoadModel, Loads  # noqa: E402
from flapdyn.aero.quasi_steady import QuasiSteadyModel  # noqa: E402
from flapdyn.aero.registry import register_load_model, unregister_load_model  # noqa: E402
from flapdyn.errors import InputError  # noqa: E402
from flapdyn.studies.sweep.design import GridDesign, RandomDesign, Uniform, ZipDesign  # noqa: E402
from flapdyn.studies.stability import sorted_rates  # noqa: E402
from flapdyn.studies.sweep.evaluate import evaluate_points  # noqa: E402
from flapdyn.studies.sweep.outputs import SweepOptions, output_variables  # noqa: E402
from sweep_oracle import evaluate_one_by_one  # noqa: E402
from flapdyn.studies.sweep.points import FlyerTemplate  # noqa: E402
from flapdyn.studies.sweep.runner import open_sweep, run_sweep, start_local_cluster, to_netcdf  # noqa: E402

# the workers unpickle this module's helper functions by value (the tests folder is not a package)
cloudpickle.register_pickle_by_value(sys.modules[__name__])

AVERAGED = SweepOptions(level="averaged")


@pytest.fixture(scope="module")
def cluster():
    """One cluster for the module, started apart from run_sweep: 2 worker processes, 1 thread each.
    A task whose worker dies is not retried (allowed-failures 0), so the crash test stays short."""
    import dask

    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        c = start_local_cluster(2)
    yield c
    c.close()


@pytest.fixture(scope="module")
def address(cluster):
    return cluster.scheduler_address


@pytest.fixture(scope="module")
def template():
    return FlyerTemplate("hawkmoth")


def store(tmp_path, name="s"):
    return tmp_path / f"{name}-{uuid.uuid4().hex[:6]}.zarr"


def read(path):
    return open_sweep(path).load()


# ------------------------------------------------------------------ helpers that run on the workers

def counting_evaluate(folder, template, assignments, options):
    """evaluate_points, leaving one file per call (per task) in ``folder``."""
    first = float(next(iter(assignments.values()))[0])
    with open(os.path.join(folder, uuid.uuid4().hex), "w") as f:
        f.write(f"{first!r} {len(next(iter(assignments.values())))}")
    return evaluate_points(template, assignments, options)


def raising_evaluate(template, assignments, options):
    """Raises for the whole batch if it contains the mass 0.00171 kg (with a non-ASCII message);
    evaluated alone, only that point raises."""
    if np.any(np.isclose(assignments["body.mass"], 0.00171)):
        raise RuntimeError("Λ₂ blew up at m = 1.71 g")
    return evaluate_points(template, assignments, options)


def crashing_evaluate(template, assignments, options):
    """Kills its worker process for the mass 0.00172 kg."""
    if np.any(np.isclose(assignments["body.mass"], 0.00172)):
        os._exit(3)
    return evaluate_points(template, assignments, options)


def count_calls(folder):
    return len(os.listdir(folder))


def assert_outputs_equal(ds_flat, reference, options, rtol=1e-8):
    for name, var in output_variables(options).items():
        got, want = np.asarray(ds_flat[name].values), np.asarray(reference[name])
        if var.dtype.startswith("f"):
            np.testing.assert_allclose(got, want, rtol=rtol, atol=1e-12, equal_nan=True, err_msg=name)
        elif var.dtype.startswith("U"):
            assert [str(x) for x in got] == [str(x) for x in want], name
        else:
            np.testing.assert_array_equal(got, want, err_msg=name)


# ------------------------------------------------------------------ the numbers

def test_sweep_equals_single_point_evaluation(tmp_path, template, address):
    values = {"kinematics.frequency": [21.0, 24.0, 26.3, 30.0, 35.0, 26.3, 40.0],
              "body.hinge_chord_fraction": [0.3, 0.1, 0.3, 0.6, 0.9, 0.5, 0.25]}
    design = ZipDesign(values)
    path = store(tmp_path)
    s = run_sweep(template, design, AVERAGED, path, chunk_size=2, scheduler=address, progress=False)
    assert (s.points, s.done, s.computed, s.chunks, s.chunks_computed, s.workers) == (7, 7, 7, 4, 4, 2)
    assert s.ok == 6 and s.failed["trim failed"] == 1          # 21 Hz cannot lift the hawkmoth
    ds = read(path)
    assert ds.sizes["point"] == 7 and list(ds["kinematics.frequency"].values) == values["kinematics.frequency"]
    reference = evaluate_one_by_one(template, {k: np.array(v) for k, v in values.items()}, AVERAGED)
    assert_outputs_equal(ds, reference, AVERAGED)
    # and each point alone through evaluate_points
    for i in (1, 4):
        one = evaluate_points(template, {k: np.array(v[i:i + 1]) for k, v in values.items()}, AVERAGED)
        np.testing.assert_allclose(ds["eig_direct_real"].values[i], one["eig_direct_real"][0], rtol=1e-8)
    assert s.stable_fraction["direct"] == pytest.approx(np.mean(reference["stable_direct"][reference["status"] == 0]))


def test_full_level_equals_analyze(tmp_path, template, address):
    from flapdyn.studies.report import analyze

    values = {"kinematics.frequency": [26.3, 32.0], "body.hinge_chord_fraction": [0.3, 0.45]}
    options = SweepOptions(level="full")
    path = store(tmp_path)
    s = run_sweep(template, ZipDesign(values), options, path, chunk_size=1, scheduler=address, progress=False)
    assert s.ok == 2 and set(s.stable_fraction) == {"direct", "second", "floquet_hover", "floquet_orbit"}
    ds = read(path)

    def rates(prefix, i):
        return ds[f"{prefix}_real"].values[i] + 1j * ds[f"{prefix}_imag"].values[i]

    def close(a, b):
        a, b = sorted_rates(np.asarray(a)), sorted_rates(np.asarray(b))
        np.testing.assert_allclose(a, b, rtol=1e-8, atol=1e-9 * np.abs(b).max())

    for i in range(2):
        an = analyze(template.flyer({k: v[i] for k, v in values.items()}))
        assert an.trim.success
        assert ds["alpha_m_deg"].values[i] == pytest.approx(an.trim.display_values()["alpha"], rel=1e-8)
        close(rates("eig_direct", i), an.averaged.eigenvalues)
        second = an.as_dict()["second_order"]
        close(rates("eig_second", i), [z["re"] + 1j * z["im"] for z in second["eigenvalues"]])
        assert ds["pitch_stiffness"].values[i] == pytest.approx(second["pitch_stiffness"], rel=1e-8)
        close(rates("floquet_hover", i), an.stability.ltp.exponents)
        close(rates("floquet_orbit", i), an.stability.orbit.exponents)
        assert ds["verdict_stable"].values[i] == int(bool(an.stability.trusted.stable))


# ------------------------------------------------------------------ resume

def test_interrupted_sweep_resumes_without_recomputing(tmp_path, template, address):
    design = GridDesign({"kinematics.frequency": np.linspace(24, 40, 6), "body.hinge_chord_fraction": [0.2, 0.4]})
    path = store(tmp_path)
    calls = tmp_path / "calls"
    calls.mkdir()
    evaluate = functools.partial(counting_evaluate, str(calls))

    def stop_after_two(task, progress):
        if progress["tasks"] == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(template, design, AVERAGED, path, chunk_size=2, scheduler=address, progress=False,
                  evaluate=evaluate, callback=stop_after_two, flush_s=0.0)
    import zarr

    done = np.asarray(zarr.open_group(str(path), mode="r")["chunk_done"][:])
    assert done.sum() == 2                       # the two finished chunks were written before stopping
    partial = open_sweep(path)
    assert partial.attrs["complete"] == 0 and partial.attrs["points_done"] == 4
    assert int((partial["status"] == -1).sum()) == 8           # the others: not computed yet

    for f in calls.iterdir():
        f.unlink()
    s = run_sweep(template, design, AVERAGED, path, chunk_size=2, scheduler=address, progress=False,
                  evaluate=evaluate)
    assert s.resumed and s.complete and s.chunks_computed == 4 and s.computed == 8
    assert count_calls(calls) == 4               # no finished chunk evaluated again
    coords = design.coords()
    reference = evaluate_one_by_one(template, coords, AVERAGED)
    flat = read(path).stack(point=design.parameters).transpose("point", ...)
    assert_outputs_equal(flat, reference, AVERAGED)

    # forget two chunks: exactly those are recomputed
    zarr.open_group(str(path), mode="r+")["chunk_done"][[1, 4]] = 0
    for f in calls.iterdir():
        f.unlink()
    s = run_sweep(template, design, AVERAGED, path, chunk_size=2, scheduler=address, progress=False,
                  evaluate=evaluate)
    assert s.chunks_computed == 2 and count_calls(calls) == 2
    starts = sorted(float(f.read_text().split()[0]) for f in calls.iterdir())
    assert starts == sorted([coords["kinematics.frequency"][2], coords["kinematics.frequency"][8]])

    # finished: nothing to do, no cluster needed
    s = run_sweep(template, design, AVERAGED, path, chunk_size=64, scheduler="tcp://unused:1", progress=False)
    assert s.computed == 0 and s.complete and s.chunk_size == 2


def test_resume_refuses_another_study(tmp_path, template, address):
    design = ZipDesign({"kinematics.frequency": [26.0, 30.0]})
    path = store(tmp_path)
    run_sweep(template, design, AVERAGED, path, scheduler=address, progress=False)
    others = [(FlyerTemplate("hawkmoth", {"body.mass": 0.0017}), design, AVERAGED, "another flyer"),
              (template, design, SweepOptions(level="averaged", trim="none"), "other options"),
              (template, ZipDesign({"kinematics.frequency": [26.0, 31.0]}), AVERAGED, "another design")]
    for tpl, des, opt, words in others:
        with pytest.raises(InputError, match=words) as err:
            run_sweep(tpl, des, opt, path, scheduler=address, progress=False)
        assert "overwrite" in str(err.value)
    with pytest.raises(InputError, match="exists"):
        run_sweep(template, design, AVERAGED, path, scheduler=address, progress=False, resume=False)
    s = run_sweep(template, ZipDesign({"kinematics.frequency": [26.0, 31.0]}), AVERAGED, path, scheduler=address,
                  progress=False, overwrite=True)
    assert s.computed == 2 and not s.resumed
    foreign = tmp_path / "not-a-sweep.zarr"
    foreign.mkdir()
    (foreign / "keep.txt").write_text("precious")
    with pytest.raises(InputError, match="not a flapdyn sweep store"):
        run_sweep(template, design, AVERAGED, foreign, scheduler=address, progress=False, overwrite=True)
    assert (foreign / "keep.txt").read_text() == "precious"


# ------------------------------------------------------------------ failures

def test_bad_points_are_recorded_and_the_rest_finishes(tmp_path, template, address):
    values = {"body.mass": [0.001648, -0.001, 0.001648, 0.0017, 0.001648],
              "kinematics.frequency": [26.3, 26.3, 5.0, 28.0, 30.0]}
    path = store(tmp_path)
    s = run_sweep(template, ZipDesign(values), AVERAGED, path, chunk_size=2, scheduler=address, progress=False)
    ds = read(path)
    assert list(ds["status"].values) == [0, 2, 1, 0, 0]
    assert "body.mass" in str(ds["reason"].values[1]) and "allowed" in str(ds["reason"].values[1])
    assert "frequency must be at least" in str(ds["reason"].values[2])
    assert np.isnan(ds["alpha_m_deg"].values[1]) and np.isfinite(ds["alpha_m_deg"].values[[0, 3, 4]]).all()
    assert (s.ok, s.failed["invalid input"], s.failed["trim failed"]) == (3, 1, 1)
    assert [e["point"] for e in s.failure_examples] == [1, 2]
    assert s.failure_examples[0]["body.mass"] == -0.001
    json.dumps(s.as_dict())


def test_a_raising_task_fails_only_its_culprit_point(tmp_path, template, address):
    values = {"body.mass": [0.00165, 0.00171, 0.00166, 0.00167]}
    path = store(tmp_path)
    s = run_sweep(template, ZipDesign(values), AVERAGED, path, chunk_size=2, scheduler=address, progress=False,
                  evaluate=raising_evaluate)
    ds = read(path)
    assert list(ds["status"].values) == [0, 3, 0, 0] and s.failed["numerical failure"] == 1
    assert str(ds["reason"].values[1]) == "evaluation raised RuntimeError: Λ₂ blew up at m = 1.71 g"
    # the non-ASCII reason survives NetCDF (scipy engine)
    nc = tmp_path / "raising.nc"
    to_netcdf(path, nc)
    back = xr.open_dataset(nc, engine="scipy").load()
    assert str(back["reason"].values[1]) == "evaluation raised RuntimeError: Λ₂ blew up at m = 1.71 g"
    assert list(back["status"].values) == [0, 3, 0, 0]


def test_a_dead_worker_fails_its_chunk_and_the_sweep_goes_on(tmp_path, template, address):
    values = {"body.mass": [0.00165, 0.00166, 0.00172, 0.00167, 0.00168, 0.00169]}
    path = store(tmp_path)
    s = run_sweep(template, ZipDesign(values), AVERAGED, path, chunk_size=2, scheduler=address, progress=False,
                  evaluate=crashing_evaluate, send="closure")
    ds = read(path)
    # the chunk (and any chunk that shared the dead worker) is retried point by point: only the
    # point that kills its worker fails
    assert list(ds["status"].values) == [0, 0, 3, 0, 0, 0]
    assert "task failed" in str(ds["reason"].values[2]) and "worker" in str(ds["reason"].values[2]).lower()
    assert s.done == 6 and s.complete and s.failed["numerical failure"] == 1
    import zarr

    assert list(zarr.open_group(str(path), mode="r")["chunk_done"][:]) == [1, 2, 1]    # 2: a resume retries it


# ------------------------------------------------------------------ scheduler, reading, NetCDF

def worker_settings(names):
    import signal

    return {k: os.environ.get(k) for k in names}, signal.getsignal(signal.SIGINT) == signal.SIG_IGN


def test_local_cluster_workers_get_fast_malloc_and_ignore_ctrl_c(cluster):
    """dask's MALLOC_TRIM_THRESHOLD_ alone slows NumPy by 30-50 %; Ctrl-C is the client's to handle."""
    import signal

    from flapdyn.studies.sweep.runner import WORKER_MALLOC

    with distributed.Client(cluster.scheduler_address, set_as_default=False) as client:
        got = client.run(worker_settings, list(WORKER_MALLOC))
    assert len(got) == 2 and all(env == WORKER_MALLOC and ignores for env, ignores in got.values())
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler      # restored here


def test_scheduler_address_from_the_environment(tmp_path, template, address, monkeypatch):
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", address)
    design = RandomDesign({"kinematics.frequency": Uniform(25.0, 35.0)}, samples=5, seed=11)
    path = store(tmp_path)
    s = run_sweep(template, design, AVERAGED, path, chunk_size=3, progress=False)
    assert s.workers == 2 and s.ok == 5
    ds = open_sweep(path)
    np.testing.assert_array_equal(ds["kinematics.frequency"].values, design.coords()["kinematics.frequency"])
    assert ds["point"].values.tolist() == list(range(5))
    # the plain xarray way opens it too
    flat = xr.open_zarr(path)
    assert flat.sizes["point"] == 5 and "chunk_done" in flat


def test_unreachable_scheduler_is_an_input_error(tmp_path, template, monkeypatch):
    from flapdyn.studies.sweep import runner

    monkeypatch.setattr(runner, "CONNECT_TIMEOUT_S", 1)
    path = store(tmp_path)
    with pytest.raises(InputError, match="^scheduler = 'tcp://127.0.0.1:9': cannot connect"):   # the CLI: --scheduler
        run_sweep(template, ZipDesign({"kinematics.frequency": [26.0]}), AVERAGED, path,
                  scheduler="tcp://127.0.0.1:9", progress=False)
    assert not path.exists()                          # no half-made store, no lock left behind


def test_open_sweep_unstacks_a_grid_and_netcdf_round_trips(tmp_path, template, address):
    design = GridDesign({"kinematics.frequency": [26.0, 30.0, 34.0], "body.hinge_chord_fraction": [0.2, 0.5]})
    path = store(tmp_path)
    run_sweep(template, design, AVERAGED, path, chunk_size=4, scheduler=address, progress=False)
    ds = open_sweep(path)
    assert ds["alpha_m_deg"].dims == ("kinematics.frequency", "body.hinge_chord_fraction")
    assert ds["derivatives"].dims == ("kinematics.frequency", "body.hinge_chord_fraction", "derivative")
    assert ds["eig_direct_real"].dims[-1] == "mode" and list(ds["mode"].values) == [0, 1, 2, 3]
    assert list(ds["derivative"].values)[:2] == ["Xu", "Xw"]
    assert ds["kinematics.frequency"].values.tolist() == [26.0, 30.0, 34.0]
    assert ds["alpha_m_deg"].attrs["units"] == "degree" and "angle of attack" in ds["alpha_m_deg"].attrs["long_name"]
    assert ds["eig_direct_real"].attrs["units"] == "1/s"
    assert json.loads(ds.attrs["design"]) == design.to_dict()
    assert json.loads(ds.attrs["options"])["level"] == "averaged"
    assert ds.attrs["flyer"] == "hawkmoth" and ds.attrs["flapdyn_version"] and ds.attrs["complete"] == 1
    one = evaluate_points(template, {"kinematics.frequency": np.array([30.0]),
                                     "body.hinge_chord_fraction": np.array([0.5])}, AVERAGED)
    got = ds["derivatives"].sel({"kinematics.frequency": 30.0, "body.hinge_chord_fraction": 0.5, "derivative": "Mu"})
    assert float(got) == pytest.approx(one["derivatives"][0, 6], rel=1e-10)

    nc = tmp_path / "grid.nc"
    to_netcdf(ds, nc)
    back = xr.open_dataset(nc, engine="scipy").load()
    loaded = ds.load()
    for name in loaded.data_vars:
        if loaded[name].dtype.kind == "f":
            np.testing.assert_array_equal(back[name].values, loaded[name].values)
        else:
            assert [str(x) for x in back[name].values.ravel()] == [str(x) for x in loaded[name].values.ravel()]
    assert list(back["derivative"].values) == list(loaded["derivative"].values)
    assert back.attrs["design"] == ds.attrs["design"]
    assert back["status"].dtype == np.int8


class _BoostedLoads(LoadModel):
    """A user's load model registered in this process only: the quasi-steady loads times 1.5."""

    name = "boosted_quasi_steady"
    title = "quasi-steady loads x 1.5"
    reference = "a test"

    def bind(self):
        self._inner = QuasiSteadyModel(self.flyer)

    def evaluate(self, chi, ks):
        return Loads(*(1.5 * v for v in self._inner.evaluate(chi, ks)))


@pytest.fixture
def boosted():
    yield register_load_model(_BoostedLoads)
    unregister_load_model(_BoostedLoads.name)


def test_a_model_registered_in_the_client_runs_on_the_workers(tmp_path, address, boosted):
    template = FlyerTemplate("hawkmoth", {"aero.model": "boosted_quasi_steady"})
    design = ZipDesign({"kinematics.frequency": [26.3, 30.0]})
    path = store(tmp_path)
    run_sweep(template, design, AVERAGED, path, chunk_size=2, scheduler=address, progress=False)
    ds = read(path)
    assert (ds["status"].values == 0).all() and ds.attrs["loads_model"] == "boosted_quasi_steady"
    # 1.5 times the loads balance the weight at sin(2 alpha) / 1.5 (constant pitch: mean lift ~ sin 2 alpha)
    plain = evaluate_points(FlyerTemplate("hawkmoth"), {"kinematics.frequency": np.array([26.3, 30.0])}, AVERAGED)
    ratio = np.sin(2 * np.radians(ds["alpha_m_deg"].values)) / np.sin(2 * np.radians(plain["alpha_m_deg"]))
    np.testing.assert_allclose(ratio, 1 / 1.5, rtol=1e-9)


SCRIPT_WITH_A_MODEL = '''
import numpy as np
from flapdyn.aero.loads import LoadModel, Loads
from flapdyn.aero.quasi_steady import QuasiSteadyModel
from flapdyn.aero.registry import register_load_model
from flapdyn.studies.sweep import FlyerTemplate, SweepOptions, ZipDesign, open_sweep, run_sweep


@register_load_model
class ScriptModel(LoadModel):
    name = "script_model"
    title = "quasi-steady loads x 1.2, defined in a script"
    reference = "a test"

    def bind(self):
        self._inner = QuasiSteadyModel(self.flyer)

    def evaluate(self, chi, ks):
        return Loads(*(1.2 * v for v in self._inner.evaluate(chi, ks)))


if __name__ == "__main__":
    import sys
    store = sys.argv[1]
    run_sweep(FlyerTemplate("hawkmoth", {"aero.model": "script_model"}), ZipDesign({"kinematics.frequency": [26.3, 30.0]}),
              SweepOptions(level="averaged"), store, chunk_size=1, workers=1, progress=False)
    print(open_sweep(store)["status"].values.tolist())
'''


def test_a_model_defined_in_the_script_that_runs_the_study_reaches_the_workers(tmp_path):
    """The worker processes import the script as __mp_main__ and register its model under that
    module; the client sends the same class as __main__.ScriptModel: one model, not a clash."""
    import subprocess

    script = tmp_path / "study.py"
    script.write_text(SCRIPT_WITH_A_MODEL)
    run = subprocess.run([sys.executable, str(script), str(tmp_path / "s.zarr")], capture_output=True, text=True,
                         timeout=120, cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.strip().splitlines()[-1] == "[0, 0]"


def test_a_parameter_of_a_model_the_study_does_not_use_is_refused(tmp_path):
    """Sweeping (or fixing) aero.unsteady.cd_90 while the points use the quasi-steady model would
    change nothing: one line before any point runs."""
    with pytest.raises(InputError, match="a parameter of the unsteady load model, but the study uses quasi_steady"):
        run_sweep(FlyerTemplate("hawkmoth_sun"), GridDesign({"aero.unsteady.cd_90": [2.0, 3.0]}), AVERAGED,
                  store(tmp_path), progress=False)
    with pytest.raises(InputError, match="aero.unsteady.cd_90 = 2"):
        run_sweep(FlyerTemplate("hawkmoth_sun", {"aero.unsteady.cd_90": 2.0}),
                  GridDesign({"kinematics.frequency": [25.0, 26.0]}), AVERAGED, store(tmp_path), progress=False)


# ------------------------------------------------------------------ one writer, no half-made stores

LOCK_FILE = ".flapdyn-lock"


def test_a_store_locked_by_another_process_is_refused_and_left_alone(tmp_path, template, address):
    import subprocess

    design = ZipDesign({"kinematics.frequency": [26.0, 30.0, 34.0]})
    path = store(tmp_path)
    run_sweep(template, design, AVERAGED, path, chunk_size=1, scheduler=address, progress=False)
    before = {p.name: p.stat().st_mtime_ns for p in path.rglob("*") if p.is_file()}
    zarr = pytest.importorskip("zarr")
    zarr.open_group(str(path), mode="r+")["chunk_done"][1] = 0          # a partial store: one chunk to resume
    hold = subprocess.Popen([sys.executable, "-c", "import sys; from flapdyn.studies.sweep.store import StoreLock; "
                             "StoreLock(sys.argv[1]).acquire(); print('locked', flush=True); sys.stdin.readline()",
                             str(path)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert hold.stdout.readline().strip() == "locked"
        with pytest.raises(InputError, match=f"is being written by process {hold.pid} on "):
            run_sweep(template, design, AVERAGED, path, chunk_size=1, scheduler=address, progress=False)
        with pytest.raises(InputError, match=f"is being written by process {hold.pid}"):
            run_sweep(template, design, AVERAGED, path, scheduler=address, progress=False, overwrite=True)
        assert np.asarray(zarr.open_group(str(path), mode="r")["chunk_done"][:]).tolist() == [1, 0, 1]
    finally:
        hold.kill()                                   # SIGKILL: its lock stays behind, stale
        hold.wait()
    s = run_sweep(template, design, AVERAGED, path, chunk_size=1, scheduler=address, progress=False)
    assert s.computed == 1 and s.complete                             # only the remaining chunk
    assert any(n.startswith(f"took over the lock of process {hold.pid} on ") for n in s.notes)
    assert not (path / LOCK_FILE).exists()
    assert set(before) <= {p.name for p in path.rglob("*") if p.is_file()}


def test_the_lock_is_released_on_ctrl_c_and_on_errors(tmp_path, template, address):
    design = ZipDesign({"kinematics.frequency": [26.0, 28.0, 30.0, 32.0]})
    path = store(tmp_path)

    def stop(task, progress):
        assert (path / LOCK_FILE).exists()                            # held while it runs
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(template, design, AVERAGED, path, chunk_size=1, scheduler=address, progress=False, callback=stop,
                  flush_s=0.0)
    assert not (path / LOCK_FILE).exists() and open_sweep(path).attrs["points_done"] >= 1
    with pytest.raises(InputError, match="another design"):
        run_sweep(template, ZipDesign({"kinematics.frequency": [1.0, 2.0]}), AVERAGED, path, progress=False,
                  scheduler=address)
    assert not (path / LOCK_FILE).exists()


def test_missing_workers_leave_no_store_and_a_resumed_store_stays(tmp_path, template, address, monkeypatch):
    from flapdyn.studies.sweep import runner

    design = ZipDesign({"kinematics.frequency": [26.0, 28.0]})
    monkeypatch.setattr(runner, "CONNECT_TIMEOUT_S", 1)
    monkeypatch.setattr(runner, "WORKER_WAIT_S", 1)
    path = store(tmp_path)                            # (a failed connection: test_unreachable_scheduler_...)
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", address)
    with pytest.raises(InputError, match=r"^DASK_SCHEDULER_ADDRESS = .*: fewer than 5 workers joined within 1 s"):
        run_sweep(template, design, AVERAGED, path, workers=5, progress=False)
    assert not path.exists()
    empty = store(tmp_path)
    empty.mkdir()                                     # a folder the user made: left as it was, empty
    with pytest.raises(InputError, match="fewer than 5 workers"):
        run_sweep(template, design, AVERAGED, empty, workers=5, progress=False)
    assert empty.is_dir() and not any(empty.iterdir())
    # a resumed store is kept as it was when its cluster fails
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS")
    run_sweep(template, design, AVERAGED, path, chunk_size=1, scheduler=address, progress=False)
    zarr = pytest.importorskip("zarr")
    zarr.open_group(str(path), mode="r+")["chunk_done"][0] = 0
    with pytest.raises(InputError, match="cannot connect"):
        run_sweep(template, design, AVERAGED, path, chunk_size=1, scheduler="tcp://127.0.0.1:9", progress=False)
    assert open_sweep(path).attrs["points_done"] == 1 and not (path / LOCK_FILE).exists()


# ------------------------------------------------------------------ damaged stores

def _chunk_files(path, name):
    return sorted(p for p in (path / name / "c").rglob("*") if p.is_file())


def test_damaged_chunks_are_named_on_open_and_recomputed_on_resume(tmp_path, template, address):
    """A data chunk truncated to 0 bytes, one overwritten with garbage, a variable folder removed,
    a status set back to -1 in a chunk marked done: open_sweep and to_netcdf name them in one line,
    a resume recomputes exactly the store chunks concerned and says so."""
    import shutil

    from flapdyn.studies.sweep import runner

    design = ZipDesign({"kinematics.frequency": list(np.linspace(25, 35, 12))})
    path = store(tmp_path)
    old = runner.STORE_CHUNK_POINTS
    runner.STORE_CHUNK_POINTS = 4                     # store chunks of 4 points: 0-3, 4-7, 8-11
    try:
        run_sweep(template, design, AVERAGED, path, chunk_size=2, scheduler=address, progress=False)
    finally:
        runner.STORE_CHUNK_POINTS = old
    good = read(path)
    assert [f.name for f in _chunk_files(path, "reason")] == ["0", "1", "2"]   # all-fill chunks have files too

    (path / "alpha_m_deg" / "c" / "1").write_bytes(b"")                      # truncated to 0 bytes
    with pytest.raises(InputError) as err:
        open_sweep(path)
    assert str(err.value) == (f"store = '{path}': is damaged: alpha_m_deg chunk 1 (points 4-7) empty (0 bytes); run "
                              "the same sweep again to recompute them (a resume checks and repairs the store)")
    with pytest.raises(InputError, match="alpha_m_deg chunk 1"):
        to_netcdf(path, tmp_path / "x.nc")
    assert not (tmp_path / "x.nc").exists()

    f = path / "derivatives" / "c" / "2" / "0"
    f.write_bytes(b"\x00garbage" * 20)                                       # corrupt, not empty
    with pytest.raises(InputError, match=r"derivatives chunk 2 \(points 8-11\) unreadable \(RuntimeError: Zstd"):
        open_sweep(path, verify="full")
    shutil.rmtree(path / "eig_direct_imag")                                  # a variable removed
    with pytest.raises(InputError, match="eig_direct_imag has no readable metadata"):
        open_sweep(path)

    calls = tmp_path / "calls"
    calls.mkdir()
    s = run_sweep(template, design, AVERAGED, path, chunk_size=2, scheduler=address, progress=False,
                  evaluate=functools.partial(counting_evaluate, str(calls)))
    # eig_direct_imag lost every chunk: all 6 tasks again; the notes say what was found
    assert s.computed == 12 and count_calls(calls) == 6 and s.complete
    note = next(n for n in s.notes if n.startswith("store check: "))
    assert "eig_direct_imag has no readable metadata" in note and "alpha_m_deg chunk 1 (points 4-7) empty" in note
    assert "derivatives chunk 2 (points 8-11) unreadable" in note and "recomputing 3 store chunks (12 points)" in note
    back = open_sweep(path, verify="full").load()
    assert_outputs_equal(back, {k: good[k].values for k in good.data_vars}, AVERAGED)

    # only the damaged store chunk is recomputed when that is all
    (path / "status" / "c" / "0").write_bytes(b"")
    zarr = pytest.importorskip("zarr")
    for f in calls.iterdir():
        f.unlink()
    s = run_sweep(template, design, AVERAGED, path, chunk_size=2, scheduler=address, progress=False,
                  evaluate=functools.partial(counting_evaluate, str(calls)))
    assert s.computed == 4 and count_calls(calls) == 2
    assert "status chunk 0 (points 0-3) empty" in next(n for n in s.notes if n.startswith("store check: "))
    # status -1 in a chunk marked done (points lost after they were marked): recomputed
    zarr.open_group(str(path), mode="r+")["status"][9] = -1
    s = run_sweep(template, design, AVERAGED, path, chunk_size=2, scheduler=address, progress=False)
    assert s.computed == 4 and "chunk 2 marked done with points not computed (status -1)" in " ".join(s.notes)
    assert_outputs_equal(read(path), {k: good[k].values for k in good.data_vars}, AVERAGED)
    # a damaged swept coordinate is written again from the design, nothing recomputed
    (path / "kinematics.frequency" / "c" / "1").write_bytes(b"")
    s = run_sweep(template, design, AVERAGED, path, chunk_size=2, scheduler=address, progress=False)
    assert s.computed == 0 and "wrote the swept coordinates kinematics.frequency again" in " ".join(s.notes)
    np.testing.assert_array_equal(read(path)["kinematics.frequency"].values, np.linspace(25, 35, 12))


# ------------------------------------------------------------------ CF conventions

def test_store_and_netcdf_follow_cf(tmp_path, template, address):
    design = GridDesign({"kinematics.frequency": [26.0, 30.0], "kinematics.pitch.alpha_deg": [30.0, 40.0]})
    path = store(tmp_path)
    run_sweep(template, design, AVERAGED, path, scheduler=address, progress=False)
    flat = xr.open_zarr(path)
    nc = tmp_path / "cf.nc"
    to_netcdf(path, nc)
    back = xr.open_dataset(nc, engine="scipy")
    for ds in (flat, open_sweep(path), back):
        assert ds.attrs["Conventions"] == "CF-1.10"
        for name in ds.variables:
            assert ds[name].attrs.get("units") and ds[name].attrs.get("long_name"), name
        assert ds["kinematics.frequency"].attrs["units"] == "Hz"
        assert ds["kinematics.pitch.alpha_deg"].attrs["units"] == "degree"
        assert "flapping frequency" in ds["kinematics.frequency"].attrs["long_name"]
        assert list(ds["status"].attrs["flag_values"]) == [-1, 0, 1, 2, 3]
        assert ds["status"].attrs["flag_meanings"] == "not_computed_yet ok trim_failed invalid_input numerical_failure"
        assert list(ds["stable_direct"].attrs["flag_values"]) == [-1, 0, 1]
        assert ds["alpha_m_deg"].attrs["units"] == "degree" and ds["lift_to_weight"].attrs["units"] == "1"
        assert ds.attrs["flapdyn_version"] and ds.attrs["created"] and ds.attrs["loads_model"] == "quasi_steady"
        assert json.loads(ds.attrs["loads_parameters"]) == {"mu1": 0.2, "mu2": 0.2}
        history = ds.attrs["history"].splitlines()
        assert len(history) == 2 and "created by" in history[0] and "computed 4 points" in history[1]
    assert back["status"].attrs["flag_values"].dtype == back["status"].dtype == np.int8
    assert flat["chunk_done"].attrs["flag_meanings"] == "not_done evaluated task_failed"


def test_the_default_chunk_size_is_the_levels_unless_the_study_is_small():
    from flapdyn.studies.sweep.runner import DEFAULT_CHUNK, default_chunk_size

    assert default_chunk_size("averaged", 10**6, 2) == DEFAULT_CHUNK["averaged"]
    assert default_chunk_size("full", 10**6, 2) == DEFAULT_CHUNK["full"]
    assert default_chunk_size("averaged", 2000, 2) == 250              # 4 tasks per worker at least
    assert default_chunk_size("full", 3, 2) == 1
    assert default_chunk_size("averaged", 10, None) == DEFAULT_CHUNK["averaged"]     # workers unknown
