"""`flapdyn bench`: medians of named cases and their ratio to the plain way, timed in one run.

Cases
- hawkmoth_averaged: `analyze(hawkmoth)`: SFTC trim (with its density sensitivity), complex-step
  G(t), averaged matrix and modes. Plain way: plain_reference.averaged_eigenvalues (scalar loops,
  brentq trim, central differences).
- hawkmoth_full: `analyze(hawkmoth)` with higher-order averaging and both Floquet analyses.
  Plain way: plain_reference.full_report (Lambda_2 on a uniform grid by loops and finite
  differences, Floquet with scipy solve_ivp, the orbit by scipy fsolve on solve_ivp flows).
- hawkmoth_full_loads: the same report with the full nonlinear quasi-steady loads in the
  time-periodic system (--aero full). Plain way: plain_reference.model_report with the full loads
  (SciPy loops calling the full-loads right-hand side at every step).
- hawkmoth_sun_quasi_steady, hawkmoth_sun_unsteady: the whole report of the hawkmoth with the Sun
  et al. kinematics (AFTC trim, smooth pitch rotations), once per load model (aero/registry.py).
  Plain way: plain_reference.model_report (scipy least_squares trim on uniformly sampled mean
  loads, central differences, SciPy loops for Lambda_2 and both Floquet analyses).
- hawkmoth_simulate_40_cycles: 40 wingbeats after a 30 deg pitch disturbance, fixed-step RK4
  with the loads tabulated once per period. Plain way: the same RK4 steps with the right-hand
  side (and its loads) evaluated at every stage (plain_reference.plain_rk4), so both have the
  same accuracy.
- batch_1000_runs_10_cycles: 1000 disturbances as one batch; plain way the same RK4 one run at a
  time (timed on 5 runs, scaled by 200).
- loads_one_cycle: loads of the hawkmoth over one cycle for 4 body states. Plain way: the
  scalar loop over time steps and blade elements, for the same 4 states.
- surrogate_fit_23_runs: the seed-002 surrogate of the trimmed hawkmoth from the quasi-steady
  source on the seed's 23-run design (runs, Fourier fits, C and D, residuals). Plain way:
  plain_reference.surrogate_fit (scalar loops over runs, samples and blade elements, Fourier
  coefficients by explicit sums, 2 x 2 normal equations per coefficient).
- analyze_with_surrogate: `analyze` of the hawkmoth with --loads surrogate (the narrow fit; no
  trim: the surrogate holds at its kinematics): derivatives, Lambda_1, Lambda_2, both Floquet
  analyses. Plain way: plain_reference.model_report of the same model without its trim.
- sweep_trim_averaged: an 8192-point Monte-Carlo study of the hawkmoth (frequency and hinge drawn
  uniformly), trim + derivatives + Lambda_1 eigenvalues per point, on a dask LocalCluster with one
  worker per CPU (these two cases use every core; the cluster's start-up is not timed; the
  sweep's default chunk size, runner.DEFAULT_CHUNK). The same sweeps on a one-worker cluster,
  alternating with them, give the scaling from 1 worker to one per CPU; after them the largest
  resident memory (RSS, psutil) and peak RSS (getrusage) of a worker are printed. Plain way: the
  points one at a time in this process (each a batch of one through the same code, as `flapdyn
  analyze` evaluates a flyer), timed on 128 points and scaled.
- sweep_full: 2048 points of the same study with everything per point (trim, derivatives,
  Lambda_1 + Lambda_2, Floquet about hover and of the true orbit, verdict); plain way timed on 16
  points and scaled.
- The breakdown: each stage of hawkmoth_full timed on its own (trim, derivatives, direct and
  second-order averaging, linear Floquet, the periodic orbit) and the peak memory of one report,
  printed under the table whenever hawkmoth_full runs.
"""

from __future__ import annotations

import os
import platform
import statistics
import sys
import time

from flapdyn.interfaces.arguments import extra_missing

# name -> what it times (the table's last column and `flapdyn bench --help`; no NumPy import here)
CASES = {
    "hawkmoth_averaged": "trim + derivatives + averaged eigen-analysis of the hawkmoth",
    "hawkmoth_full": "the whole report: trim, derivatives, Lambda_1, Lambda_2, both Floquet analyses",
    "hawkmoth_full_loads": "the whole report with the full nonlinear loads in the time-periodic system (--aero full)",
    "hawkmoth_sun_quasi_steady": "the whole report of hawkmoth_sun (AFTC trim, Sun et al. rotations) with the "
                                 "quasi_steady load model",
    "hawkmoth_sun_unsteady": "the whole report of hawkmoth_sun (AFTC trim, Sun et al. rotations) with the unsteady "
                             "load model",
    "hawkmoth_simulate_40_cycles": "40 wingbeats of the trimmed hawkmoth after a 30 deg pitch disturbance (RK4, 100 "
                                   "steps per wingbeat)",
    "batch_1000_runs_10_cycles": "1000 random disturbances of the hawkmoth, 10 wingbeats each, one batch; plain way: "
                                 "the same RK4 one run at a time, timed on 5 runs and scaled to 1000",
    "loads_one_cycle": "loads over one cycle (the plain way's time steps) for 4 body states",
    "surrogate_fit_23_runs": "seed-002 surrogate of the trimmed hawkmoth from the quasi-steady source, 23 runs, "
                             "h = 10",
    "analyze_with_surrogate": "the whole report of the hawkmoth with its narrow quasi-steady surrogate as the load "
                              "model (trim none)",
    "sweep_trim_averaged": "8192-point Monte-Carlo study of the hawkmoth, level averaged, on a local dask cluster "
                           "(one worker per CPU; and one worker, for the scaling)",
    "sweep_full": "2048-point Monte-Carlo study of the hawkmoth, level full, on a local dask cluster (one worker per "
                  "CPU; and one worker, for the scaling)",
}
NEEDS_EXTRA = {"sweep_trim_averaged": "sweep", "sweep_full": "sweep"}   # case -> the extra it needs


def _median_time(fn, repeat: int) -> float:
    fn()  # warm-up (imports, caches)
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


def cases():
    """Every case of the bench, ready to time.

    Returns
    -------
    dict
        Case name (those of CASES, in order) -> (description, fast, plain[, scale, meta]):
        callables timing the array code and the plain way, ``scale`` the factor that turns the
        plain way's timed part into the whole job, ``meta`` e.g. {"points": N, "all_cores": True}.
    """
    import numpy as np

    from flapdyn.aero.quasi_steady import quasi_steady_loads
    from flapdyn.aero.registry import load_model, model_names
    from flapdyn.interfaces import plain_reference as plain
    from flapdyn.models.species import load_flyer
    from flapdyn.studies.report import analyze
    from flapdyn.analysis.floquet import periodic_orbit
    from flapdyn.analysis.simulation import simulate
    from flapdyn.studies.trim import trim
    from flapdyn.systems.hover import hover_system

    hawkmoth = load_flyer("hawkmoth")
    sun = load_flyer("hawkmoth_sun")
    trimmed = trim(hawkmoth, sensitivity=False).flyer
    system = hover_system(trimmed)
    x30 = periodic_orbit(system).state0 + np.array([0.0, 0.0, 0.0, np.radians(30.0)])
    batch = x30 + np.random.default_rng(0).normal(scale=[0.05, 0.05, 0.5, 0.1], size=(1000, 4))
    states = np.array([[0.0, 0.0, 0.0, 0.0], [0.1, 0.0, 0.0, 0.0], [0.0, 0.1, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
    t_uniform = (np.arange(plain.TIME_STEPS) + 0.5) * trimmed.kinematics.period / plain.TIME_STEPS

    table = {
        "hawkmoth_averaged": (
            CASES["hawkmoth_averaged"],
            lambda: analyze(hawkmoth, stability=False),
            lambda: plain.averaged_eigenvalues(hawkmoth)),
        "hawkmoth_full": (
            CASES["hawkmoth_full"],
            lambda: analyze(hawkmoth),
            lambda: plain.full_report(hawkmoth)),
        "hawkmoth_full_loads": (
            CASES["hawkmoth_full_loads"],
            lambda: analyze(hawkmoth, aero="full"),
            lambda: plain.model_report(trim(hawkmoth, sensitivity=False).model, aero="full")),
        **{f"hawkmoth_sun_{name}": (
            CASES[f"hawkmoth_sun_{name}"],
            (lambda m=model: analyze(m)),
            (lambda m=model: plain.model_report(m)))
           for name, model in ((n, load_model(sun, n)) for n in model_names() if n in LOAD_MODEL_CASES)},
        "hawkmoth_simulate_40_cycles": (
            CASES["hawkmoth_simulate_40_cycles"],
            lambda: simulate(system, x30, 40),
            lambda: plain.plain_rk4(system, x30, 40)),
        "batch_1000_runs_10_cycles": (
            CASES["batch_1000_runs_10_cycles"],
            lambda: simulate(system, batch, 10),
            lambda: [plain.plain_rk4(system, x, 10) for x in batch[:5]],
            200.0),
        "loads_one_cycle": (
            CASES["loads_one_cycle"].replace("the plain way's", str(plain.TIME_STEPS)),
            lambda: quasi_steady_loads(trimmed, states, t_uniform, span_nodes=plain.SPAN_ELEMENTS),
            lambda: [plain.mean_loads(trimmed, s) for s in states]),
    }
    table.update(surrogate_cases(trimmed))
    table.update(sweep_cases())
    return table


def surrogate_cases(trimmed) -> dict:
    """The two surrogate cases (module docstring) of the trimmed hawkmoth ``trimmed`` (a Flyer),
    as entries of :func:`cases`."""
    from flapdyn.aero.surrogate import SurrogateModel
    from flapdyn.interfaces import plain_reference as plain
    from flapdyn.studies.report import analyze
    from flapdyn.studies.surrogate.design import PerturbationDesign
    from flapdyn.studies.surrogate.fit import fit_surrogate, make_source

    seed = PerturbationDesign.preset("seed")
    narrow, _ = fit_surrogate(make_source("quasi-steady", trimmed), PerturbationDesign.preset("narrow"))
    model = SurrogateModel(trimmed, surrogate=narrow)
    return {
        "surrogate_fit_23_runs": (
            CASES["surrogate_fit_23_runs"],
            lambda: fit_surrogate(make_source("quasi-steady", trimmed), seed),
            lambda: plain.surrogate_fit(trimmed, seed.perturbations(trimmed))),
        "analyze_with_surrogate": (
            CASES["analyze_with_surrogate"],
            lambda: analyze(model, trim="none"),
            lambda: plain.model_report(model, trim=False)),
    }


LOAD_MODEL_CASES = ("quasi_steady", "unsteady")     # the built-in models get a report case each
# case -> (level, points, points of the plain way); chunks: the sweep's default for the level
SWEEPS = {"sweep_trim_averaged": ("averaged", 8192, 128), "sweep_full": ("full", 2048, 16)}


def sweep_cases() -> dict:
    """The two study benchmarks.

    Returns
    -------
    dict
        Case name -> (description, fast, plain, scale, meta): ``fast`` a :class:`_SweepCase`
        (``fast(workers)`` times one sweep on a LocalCluster of that many workers), ``plain``
        the points one at a time in this process, ``scale`` = points / plain points, and
        ``meta`` = {"points": N, "all_cores": True}.
    """
    out = {}
    for name, (level, points, plain_points) in SWEEPS.items():
        out[name] = (CASES[name],
                     _SweepCase(level, points), _PlainSweep(level, plain_points), points / plain_points,
                     {"points": points, "all_cores": True})
    return out


def _study(level, points):
    from flapdyn.studies.sweep.design import RandomDesign, Uniform
    from flapdyn.studies.sweep.outputs import SweepOptions
    from flapdyn.studies.sweep.points import FlyerTemplate

    design = RandomDesign({"kinematics.frequency": Uniform(25.0, 60.0), "body.hinge_chord_fraction": Uniform(0.2, 0.4)},
                          points, seed=1)
    return FlyerTemplate("hawkmoth"), design, SweepOptions(level=level)


def _worker_memory() -> dict:
    """On a dask worker: its resident memory now and its peak [bytes] (psutil, getrusage)."""
    import resource

    import psutil

    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * (1 if sys.platform == "darwin" else 1024)
    return {"rss": psutil.Process().memory_info().rss, "peak_rss": peak}


class _SweepCase:
    """Timed sweeps of one study: ``self(workers)`` runs it once on a LocalCluster of ``workers``
    processes (started at the first call for that count and kept for the repeats, the sweep's
    default chunk size) and returns the compute time [s] (cluster start-up excluded)."""

    def __init__(self, level, points):
        self.level, self.points, self.clusters = level, points, {}

    def client(self, workers: int):
        if workers not in self.clusters:
            import logging

            from distributed import Client

            from flapdyn.studies.sweep.runner import start_local_cluster

            # workers log nothing below CRITICAL: a worker's heartbeat racing the scheduler's close
            # at the end of a case is not the bench's output
            cluster = start_local_cluster(workers, silence_logs=logging.CRITICAL)
            self.clusters[workers] = (cluster, Client(cluster, set_as_default=False))
        return self.clusters[workers][1]

    def __call__(self, workers: int | None = None) -> float:
        import tempfile

        from flapdyn.studies.sweep.runner import run_sweep

        client = self.client(workers or os.cpu_count() or 1)
        template, design, options = _study(self.level, self.points)
        with tempfile.TemporaryDirectory() as tmp:
            summary = run_sweep(template, design, options, os.path.join(tmp, "bench.zarr"), scheduler=client,
                                progress=False)
        return summary.compute_s

    def worker_memory(self, workers: int) -> dict:
        """The largest resident memory and peak resident memory [bytes] over the workers."""
        info = self.client(workers).run(_worker_memory).values()
        return {k: max(v[k] for v in info) for k in ("rss", "peak_rss")}

    def close(self):
        import logging

        log = logging.getLogger("distributed")
        level = log.level
        log.setLevel(logging.ERROR)      # the scheduler's INFO lines on closing are not the bench's output
        try:
            for cluster, client in self.clusters.values():
                client.close()
                cluster.close()
        finally:
            log.setLevel(level)
        self.clusters = {}


class _PlainSweep:
    def __init__(self, level, points):
        self.level, self.points = level, points

    def __call__(self):
        from flapdyn.studies.sweep.evaluate import evaluate_points

        template, design, options = _study(self.level, self.points)
        values = design.assignments(range(self.points))
        for i in range(self.points):
            evaluate_points(template, {k: v[i:i + 1] for k, v in values.items()}, options)


def _pin_to_one_core() -> str:
    """Run on one CPU (the goals are stated for one core)."""
    if hasattr(os, "sched_setaffinity"):
        cpu = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        return f"pinned to CPU {cpu}"
    return "not pinned (no sched_setaffinity on this platform)"


def run_bench(repeat: int = 15, baseline_repeat: int = 3, only=None, one_core: bool = True) -> dict:
    """Time the cases against the plain way, in one run.

    Parameters
    ----------
    repeat : int, optional
        Timed runs per case (after one warm-up; the study cases use at most 3).
    baseline_repeat : int, optional
        Timed runs of each plain way.
    only : sequence of str, optional
        The cases to run (default: all; a case whose extra is missing is skipped).
    one_core : bool, optional
        Pin this process to one CPU with one BLAS thread (default True; the study cases lift
        the pinning for their clusters).

    Returns
    -------
    dict
        "machine" (python, numpy, cpus, cores used), "repeat", "baseline_repeat", "cases" (name
        -> median_s, plain_median_s [s], speedup_vs_plain; the study cases also points/s on 1
        worker and on one per CPU, the scaling, worker RSS [MiB]), "skipped" (name -> why) and,
        when hawkmoth_full runs, "breakdown" (stage medians [s], peak memory [MiB]).

    Raises
    ------
    InputError
        If ``only`` names an unknown case or one whose extra is not installed.
    """
    from threadpoolctl import threadpool_limits

    saved = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    pinning = _pin_to_one_core() if one_core else "all cores"
    try:
        # One BLAS thread on one core: OpenBLAS threads sharing a pinned CPU stall each other
        # (seen: the whole report at 67 ms instead of 33 ms).
        with threadpool_limits(limits=1 if one_core else None):
            return _run_cases(repeat, baseline_repeat, only, pinning)
    finally:
        if saved is not None:
            os.sched_setaffinity(0, saved)


def missing_extra(name: str) -> str | None:
    """The extra (e.g. 'sweep') that case ``name`` needs and this installation lacks, or None."""
    extra = NEEDS_EXTRA.get(name)
    return extra if extra and extra_missing(extra) else None


def check_cases(only) -> None:
    """InputError (one line) for an unknown case name in ``only``, or a named case whose extra is
    not installed."""
    from flapdyn.errors import InputError

    for name in only or ():
        if name not in CASES:
            raise InputError("--cases", name, f"known cases: {', '.join(CASES)}")
        extra = missing_extra(name)
        if extra:
            raise InputError("--cases", name, f"needs the {extra} extra: pip install 'flapdyn[{extra}]'")


def _run_cases(repeat, baseline_repeat, only, pinning) -> dict:
    import numpy as np

    check_cases(only)
    out = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count(), "cores_used": pinning,
                       "numpy": np.__version__, "processor": platform.machine()},
           "repeat": repeat, "baseline_repeat": baseline_repeat, "cases": {}, "skipped": {}}
    table = cases()
    if not only or "hawkmoth_full" in only:
        out["breakdown"] = report_breakdown(repeat)
    for name, (what, fast, baseline, *extra) in table.items():
        if only and name not in only:
            continue
        if missing_extra(name):
            out["skipped"][name] = f"needs the {missing_extra(name)} extra: pip install 'flapdyn[{missing_extra(name)}]'"
            continue
        scale = extra[0] if extra else 1.0
        meta = extra[1] if len(extra) > 1 else {}
        if meta.get("all_cores"):
            out["cases"][name] = _sweep_case(what, fast, baseline, scale, meta, min(repeat, 3), baseline_repeat)
            continue
        t_fast = _median_time(fast, repeat)
        t_plain = _median_time(baseline, baseline_repeat) * scale
        out["cases"][name] = {"description": what, "median_s": t_fast, "plain_median_s": t_plain,
                              "speedup_vs_plain": t_plain / t_fast}
    return out


def report_breakdown(repeat: int) -> dict:
    """Where the time of the hawkmoth's full report goes: the median [s] of each stage run on its
    own (the trim with its density sensitivity, the complex-step derivatives, direct averaging, the
    second-order averaged equilibrium, linear Floquet about hover, the periodic orbit by shooting),
    and the peak memory [MiB] Python allocates for one whole report (tracemalloc)."""
    import tracemalloc

    import numpy as np

    from flapdyn.analysis.averaging import averaged_equilibrium
    from flapdyn.analysis.floquet import linear_floquet, periodic_orbit
    from flapdyn.models.species import load_flyer
    from flapdyn.studies.averaged import averaged_system
    from flapdyn.studies.derivatives import complex_step_derivatives
    from flapdyn.studies.report import analyze
    from flapdyn.studies.trim import trim
    from flapdyn.systems.hover import hover_system

    hawkmoth = load_flyer("hawkmoth")
    model = trim(hawkmoth).model
    derivs = complex_step_derivatives(model)
    system = hover_system(model)
    stages = {"trim": lambda: trim(hawkmoth), "derivatives": lambda: complex_step_derivatives(model),
              "direct averaging": lambda: np.linalg.eigvals(averaged_system(derivs).matrix),
              "second-order equilibrium": lambda: averaged_equilibrium(system, order=2),
              "linear Floquet": lambda: linear_floquet(system), "periodic orbit": lambda: periodic_orbit(system)}
    out = {"stages_s": {k: _median_time(fn, repeat) for k, fn in stages.items()}}
    tracemalloc.start()
    analyze(hawkmoth)
    out["peak_memory_mib"] = tracemalloc.get_traced_memory()[1] / 2 ** 20
    tracemalloc.stop()
    return out


def _sweep_case(what, fast, baseline, scale, meta, repeat, baseline_repeat) -> dict:
    """A study case: every core for the clusters (the pinning is lifted meanwhile), the median
    compute time of ``repeat`` sweeps on one worker per CPU and, alternating with them (so that
    both see the same load), on one worker; the scaling is the ratio of the two throughputs. Then
    the workers' resident memory, and the plain way on the pinned core."""
    pinned = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    workers = os.cpu_count() or 1
    counts = (workers, 1) if workers > 1 else (1,)
    try:
        if pinned is not None:
            os.sched_setaffinity(0, range(workers))
        samples = {w: [] for w in counts}
        for w in counts:
            fast(w)                                    # start the cluster, warm the workers
        for _ in range(repeat):
            for w in counts:
                samples[w].append(fast(w))
        medians = {w: statistics.median(v) for w, v in samples.items()}
        memory = fast.worker_memory(workers)
    finally:
        fast.close()
        if pinned is not None:
            os.sched_setaffinity(0, pinned)
    t_fast = medians[workers]
    t_plain = _median_time(baseline, baseline_repeat) * scale
    points = meta["points"]
    out = {"description": what, "median_s": t_fast, "plain_median_s": t_plain, "speedup_vs_plain": t_plain / t_fast,
           "points": points, "points_per_second": points / t_fast, "plain_points_per_second": points / t_plain,
           "workers": workers, "worker_rss_mib": memory["rss"] / 2 ** 20,
           "worker_peak_rss_mib": memory["peak_rss"] / 2 ** 20}
    if workers > 1:
        out.update(median_1_worker_s=medians[1], points_per_second_1_worker=points / medians[1],
                   scaling=medians[1] / t_fast)
    return out


def render_bench(result: dict) -> str:
    """The text table of :func:`run_bench`'s result: per case the median [ms], the plain way's
    [ms] and the speedup; for studies also points/s, the scaling from 1 worker and the workers'
    resident memory; then the stage breakdown and the peak memory of one full report."""
    lines = [f"flapdyn bench (median of {result['repeat']} runs; plain way median of {result['baseline_repeat']}; "
             f"{result['machine']['cores_used']})",
             f"  {'case':<28} {'median':>10} {'plain way':>11} {'speedup':>9}  what"]
    for name, c in result["cases"].items():
        lines.append(f"  {name:<28} {c['median_s'] * 1e3:>8.2f} ms {c['plain_median_s'] * 1e3:>8.1f} ms "
                     f"{c['speedup_vs_plain']:>8.0f}x  {c['description']}")
        if "points_per_second" in c:
            lines.append(f"  {'':<28} {c['points_per_second']:>8.0f} points/s on {c['workers']} workers "
                         f"(plain way {c['plain_points_per_second']:.0f} points/s on one core)")
            if "scaling" in c:
                lines.append(f"  {'':<28} {c['points_per_second_1_worker']:>8.0f} points/s on 1 worker: scaling "
                             f"1 -> {c['workers']} workers {c['scaling']:.2f}x")
            lines.append(f"  {'':<28} worker resident memory {c['worker_rss_mib']:.0f} MiB "
                         f"(peak {c['worker_peak_rss_mib']:.0f} MiB, RSS)")
    for name, why in result.get("skipped", {}).items():
        lines.append(f"  {name:<28} skipped: {why}")
    b = result.get("breakdown")
    if b:
        lines.append("  hawkmoth_full, stage by stage (each run on its own): " + ", ".join(
            f"{k} {v * 1e3:.2f} ms" for k, v in b["stages_s"].items()))
        lines.append(f"  peak memory of one full report: {b['peak_memory_mib']:.1f} MiB (Python allocations, tracemalloc)")
    return "\n".join(lines) + "\n"
