"""`flapdyn bench`: the case list (help, descriptions) and the cases that need an optional extra
(skipped with the install line when it is missing, refused in one line when named)."""

import importlib.util

import pytest

from flapdyn.interfaces import bench
from flapdyn.interfaces.plain_reference import TIME_STEPS
from flapdyn.interfaces.cli import main


def _without_sweep_extra(monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name in ("distributed", "zarr") else real(name, *a))


def test_the_case_list_is_the_table_that_runs():
    """CASES (what --help and the table show) names exactly the cases that run, with their texts."""
    table = bench.cases()
    assert list(table) == list(bench.CASES)
    for name, (what, *_rest) in table.items():
        expected = bench.CASES[name].replace("the plain way's", str(TIME_STEPS))
        assert what == expected


def test_help_lists_every_case_and_the_extra_it_needs(capsys):
    with pytest.raises(SystemExit) as done:
        main(["bench", "--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    for name in bench.CASES:
        assert name in out
    assert out.count("[needs the sweep extra]") == len(bench.NEEDS_EXTRA) == 2


def test_a_named_case_without_its_extra_is_one_line(monkeypatch, capsys):
    _without_sweep_extra(monkeypatch)
    assert main(["bench", "--cases", "sweep_full", "--repeat", "1"]) == 2
    err = capsys.readouterr().err
    assert err == "flapdyn: error: --cases = 'sweep_full': needs the sweep extra: pip install 'flapdyn[sweep]'\n"


def test_all_cases_without_the_extra_skip_the_sweeps_and_say_why(monkeypatch):
    _without_sweep_extra(monkeypatch)
    ran = []
    fake = {name: (bench.CASES[name], lambda n=name: ran.append(n), lambda: None)
            for name in ("loads_one_cycle", "sweep_full")}
    monkeypatch.setattr(bench, "cases", lambda: fake)
    result = bench.run_bench(repeat=1, baseline_repeat=1, one_core=False)
    assert list(result["cases"]) == ["loads_one_cycle"] and "sweep_full" not in ran
    assert result["skipped"] == {"sweep_full": "needs the sweep extra: pip install 'flapdyn[sweep]'"}
    assert "sweep_full                   skipped: needs the sweep extra" in bench.render_bench(result)


def test_an_unknown_case_names_the_known_ones(capsys):
    assert main(["bench", "--cases", "hawkmoth_fast"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("flapdyn: error: --cases = 'hawkmoth_fast': known cases: hawkmoth_averaged, ")
    assert err.count("\n") == 1


def test_the_breakdown_is_printed_under_the_table():
    result = {"repeat": 3, "baseline_repeat": 1, "machine": {"cores_used": "pinned to CPU 0"}, "cases": {},
              "skipped": {}, "breakdown": {"stages_s": {"trim": 0.00091, "periodic orbit": 0.02107},
                                           "peak_memory_mib": 2.63}}
    text = bench.render_bench(result)
    assert "hawkmoth_full, stage by stage (each run on its own): trim 0.91 ms, periodic orbit 21.07 ms" in text
    assert "peak memory of one full report: 2.6 MiB" in text


class _FakeSweep:
    """Stands in for bench._SweepCase: a sweep 'takes' 1 s on one worker, 0.55 s on more."""

    def __init__(self):
        self.calls, self.closed = [], False

    def __call__(self, workers=None):
        self.calls.append(workers)
        return 1.0 if workers == 1 else 0.55

    def worker_memory(self, workers):
        return {"rss": 150 * 2 ** 20, "peak_rss": 200 * 2 ** 20}

    def close(self):
        self.closed = True


def test_a_sweep_case_reports_scaling_and_worker_memory_from_its_own_measurements(monkeypatch):
    """The scaling is the ratio of the throughputs measured in the run (one worker against one per
    CPU, alternating), the worker memory what the workers report; both are printed."""
    monkeypatch.setattr(bench.os, "cpu_count", lambda: 2)
    fake = _FakeSweep()
    c = bench._sweep_case("a study", fake, lambda: None, 10.0, {"points": 1000, "all_cores": True}, 3, 1)
    assert fake.closed and sorted(fake.calls) == [1] * 4 + [2] * 4          # warm-up + 3 repeats each
    assert fake.calls[2:] == [2, 1] * 3                                      # alternating after the warm-ups
    assert c["median_s"] == 0.55 and c["median_1_worker_s"] == 1.0
    assert c["points_per_second"] == pytest.approx(1000 / 0.55)
    assert c["points_per_second_1_worker"] == pytest.approx(1000.0)
    assert c["scaling"] == pytest.approx(c["points_per_second"] / c["points_per_second_1_worker"])
    assert (c["worker_rss_mib"], c["worker_peak_rss_mib"]) == (150.0, 200.0)
    text = bench.render_bench({"repeat": 3, "baseline_repeat": 1, "machine": {"cores_used": "all cores"},
                               "cases": {"sweep_full": c}, "skipped": {}})
    assert "1000 points/s on 1 worker: scaling 1 -> 2 workers 1.82x" in text
    assert "worker resident memory 150 MiB (peak 200 MiB, RSS)" in text


def test_a_worker_reports_its_resident_memory():
    m = bench._worker_memory()
    assert 0 < m["rss"] <= m["peak_rss"] * 1.01
