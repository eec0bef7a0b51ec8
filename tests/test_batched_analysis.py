"""The batch axis of the analysis layers: every batched result must equal the single-flyer
computation of the same point (batched trim, hover system in phase time, averaging, Floquet),
and the tabulated loads the integrators interpolate must equal direct evaluation."""

import numpy as np
import pytest

from flapdyn.aero.linearization import batch_derivative_series, derivative_series
from flapdyn.aero.loads import BatchedLoads
from flapdyn.aero.quasi_steady import QuasiSteadyModel, quasi_steady_loads
from flapdyn.analysis.averaging import averaging_terms
from flapdyn.numerics.cycle_grid import CycleGrid
from flapdyn.analysis.floquet import linear_floquet, periodic_orbit
from flapdyn.errors import InputError
from flapdyn.models.species import load_flyer
from flapdyn.studies.trim import trim, trim_batch
from flapdyn.systems.hover import TABLE_NODES, TABLE_SEGMENTS, hover_batch_system, hover_system

POINTS = [(26.3, 0.3), (40.0, 0.1), (60.0, 0.6)]


@pytest.fixture(scope="module")
def trimmed():
    return [trim(load_flyer("hawkmoth", {"kinematics.frequency": f, "body.hinge_chord_fraction": h}),
                 sensitivity=False).flyer for f, h in POINTS]


def test_batch_loads_equal_single_flyer_loads(trimmed):
    rng = np.random.default_rng(3)
    chi = rng.normal(scale=0.3, size=(len(trimmed), 5, 4))
    phase = np.linspace(0.0, 1.0, 37, endpoint=False)
    models = [QuasiSteadyModel(f) for f in trimmed]
    for batch in (QuasiSteadyModel.stack(models), BatchedLoads(models)):    # array code, and the generic form
        X, Z, M = batch.loads(chi, phase)
        for b, f in enumerate(trimmed):
            ref = quasi_steady_loads(f, chi[b], phase * f.kinematics.period)
            for got, want in zip((X[b], Z[b], M[b]), ref):
                np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * np.abs(want).max())
    g0, G = batch_derivative_series(trimmed, phase)
    g0_1, G_1 = derivative_series(trimmed[1], phase * trimmed[1].kinematics.period)
    np.testing.assert_array_equal(G[1], G_1)
    np.testing.assert_array_equal(g0[1], g0_1)


@pytest.mark.parametrize("kept", [False, True], ids=["one at a time", "blocks"])
def test_derivative_series_in_blocks_or_one_at_a_time_is_the_single_flyer_series(trimmed, monkeypatch, kept):
    """Blocks of BLOCK members where the process keeps its freed memory, one member at a time
    otherwise (numerics.allocator): per member the one-flyer series to the last bit either way;
    a scalar phase is one node."""
    import flapdyn.aero.linearization as lin

    monkeypatch.setattr(lin, "freed_memory_kept", lambda: kept)
    monkeypatch.setattr(lin, "BLOCK", 2)              # a block of two and a remainder of one
    phase = np.linspace(0.0, 1.0, 37, endpoint=False)
    g0, G = batch_derivative_series(trimmed, phase)
    for b, f in enumerate(trimmed):
        g0_1, G_1 = derivative_series(f, phase * f.kinematics.period)
        np.testing.assert_array_equal(G[b], G_1)
        np.testing.assert_array_equal(g0[b], g0_1)
    g0_s, G_s = batch_derivative_series(trimmed, 0.3)
    assert g0_s.shape == (3, 1, 3) and G_s.shape == (3, 1, 3, 3)
    np.testing.assert_array_equal(G_s, batch_derivative_series(trimmed, [0.3])[1])


def test_blocks_with_other_span_nodes_or_an_elevation_law(monkeypatch):
    """A tabulated chord law has 33 span nodes against the default 32: its block is evaluated
    member by member, and the averaged analysis of the pair is each flyer's own. A member with an
    elevation law runs the others on the elevation path at theta = 0: the same series to round-off."""
    import flapdyn.aero.linearization as lin
    from flapdyn.studies.stability import StabilityOptions, evaluate_stability

    monkeypatch.setattr(lin, "freed_memory_kept", lambda: True)
    plain = load_flyer("hawkmoth")
    table = load_flyer("hawkmoth", {"wing.chord_law": "tabulated", "wing.chord_table": {
        "r_hat": [0.0, 0.3, 0.7, 1.0], "chord": [0.02, 0.03, 0.025, 0.01]}})
    assert len(plain.wing.span_nodes()[0]) != len(table.wing.span_nodes()[0])
    options = StabilityOptions(level="averaged")
    pair = evaluate_stability([plain, table], options)
    for b, f in enumerate((plain, table)):
        alone = evaluate_stability([f], options)
        np.testing.assert_array_equal(pair.derivatives[b].G, alone.derivatives[0].G)
        np.testing.assert_array_equal(pair.first_order[b], alone.first_order[0])
    raised = load_flyer("hawkmoth", {"kinematics.elevation.mean_deg": 10.0, "kinematics.elevation.cos_deg": [5.0]})
    phase = np.linspace(0.0, 1.0, 24, endpoint=False)
    g0, G = batch_derivative_series([plain, raised], phase)
    for b, f in enumerate((plain, raised)):
        g0_1, G_1 = derivative_series(f, phase * f.kinematics.period)
        np.testing.assert_allclose(G[b], G_1, rtol=1e-14, atol=1e-14 * np.abs(G_1).max())
        np.testing.assert_allclose(g0[b], g0_1, rtol=1e-14, atol=1e-14 * np.abs(g0_1).max())
    assert np.abs(G[1] - G[0]).max() > 1e-3 * np.abs(G[0]).max()      # the elevation is in it


@pytest.mark.parametrize("overrides", [{}, {"kinematics.stroke.waveform": "triangular"},
                                       {"kinematics.pitch.rotation_fraction": 0.2}])
def test_interpolated_load_tables_equal_direct_evaluation(overrides):
    f = load_flyer("hawkmoth", overrides)
    k = f.kinematics
    grid = CycleGrid.build(k.period, k.breakpoints(), TABLE_NODES, TABLE_SEGMENTS)
    g0, G = derivative_series(f, grid.t)
    times = np.random.default_rng(0).uniform(0.0, k.period, 500)
    g0_d, G_d = derivative_series(f, times)
    assert np.abs(grid.interpolate(G, times) - G_d).max() < 1e-11 * np.abs(G_d).max()
    assert np.abs(grid.interpolate(g0, times) - g0_d).max() < 1e-11 * np.abs(g0_d).max()


def test_batched_averaging_and_floquet_equal_single_flyer_results(trimmed):
    system = hover_batch_system(trimmed)
    T = system.time_scale
    terms = averaging_terms(system, np.zeros((len(trimmed), 4)), system.cycle_grid())
    ltp, orbit = linear_floquet(system), periodic_orbit(system)
    assert ltp.exponents.shape == orbit.exponents.shape == (len(trimmed), 4)
    for b, f in enumerate(trimmed):
        single = hover_system(f)
        ref = averaging_terms(single, np.zeros(4), single.cycle_grid())
        np.testing.assert_allclose(terms.jacobian(2)[b] / T[b], ref.jacobian(2), atol=1e-11 * np.abs(ref.jacobian(2)).max())
        for batched, one in ((ltp, linear_floquet(single)), (orbit, periodic_orbit(single))):
            np.testing.assert_allclose(batched.exponents[b] / T[b], one.exponents, atol=1e-10)
            assert batched.converged[b] == one.converged
        np.testing.assert_allclose(orbit.mean[b], periodic_orbit(single).mean, atol=1e-12)


def test_batch_members_must_share_breakpoint_phases():
    flyers = [load_flyer("hawkmoth"), load_flyer("hawkmoth", {"kinematics.pitch.rotation_fraction": 0.2})]
    with pytest.raises(InputError, match="breakpoint phases"):
        hover_batch_system(flyers)


def test_trim_batch_equals_one_flyer_trims_and_words_failures_the_same():
    flyers = [load_flyer("hawkmoth", {"kinematics.frequency": f, "body.hinge_chord_fraction": h})
              for f in (12.0, 20.0, 26.3, 45.0, 90.0) for h in (0.1, 0.3)]
    flyers.append(load_flyer("hawkmoth", {"kinematics.pitch.rotation_fraction": 0.2}))
    flyers.append(load_flyer("hawkmoth", {"body.hinge_offset": 0.004}))          # sftc refuses x_h != 0
    batch = trim_batch(flyers)
    for f, got in zip(flyers[:-1], batch[:-1]):
        want = trim(f, sensitivity=False)
        assert got.success == want.success and got.reason == want.reason
        if want.success:
            assert abs(got.values["alpha"] - want.values["alpha"]) < 1e-12
            np.testing.assert_allclose(got.residual, want.residual, atol=1e-12)
    assert sum(r.success for r in batch[:-1]) >= 6 and not batch[0].success   # 12 Hz cannot lift the weight
    assert isinstance(batch[-1], InputError) and "hinge_offset" in str(batch[-1])


@pytest.mark.parametrize("variable", ["amplitude", "frequency"])
def test_trim_batch_for_amplitude_and_frequency(variable):
    flyers = [load_flyer("hawkmoth", {"kinematics.pitch.downstroke_deg": a,
                                      "kinematics.pitch.upstroke_deg": a}) for a in (15.0, 30.0, 40.0)]
    for f, got in zip(flyers, trim_batch(flyers, "sftc", variable)):
        want = trim(f, "sftc", variable, sensitivity=False)
        assert got.success and abs(got.values[variable] / want.values[variable] - 1) < 1e-12


def test_trim_batch_with_its_derivative_series_serves_the_averaged_analysis():
    """trim_batch(linearize=True) takes the exact scaling-law guess's mean loads from its derivative
    series and keeps the series: the same trims, the series of the trimmed model on its own
    quadrature, and the same averaged analysis as computing the series afresh."""
    from flapdyn.aero.linearization import derivative_series
    from flapdyn.studies.stability import StabilityOptions, evaluate_stability

    flyers = [load_flyer("hawkmoth", {"kinematics.frequency": f, "body.hinge_chord_fraction": h})
              for f, h in ((26.3, 0.3), (30.0, 0.6), (45.0, 0.1))]
    fused, plain = trim_batch(flyers, linearize=True), trim_batch(flyers)
    for a, b in zip(fused, plain):
        assert a.success and b.success and a.series is not None and b.series is None
        assert a.values["alpha"] == b.values["alpha"]
        np.testing.assert_allclose(a.mean_loads, b.mean_loads, rtol=1e-12, atol=1e-15)
        g0, G = derivative_series(a.model, a.model.flyer.kinematics.cycle_quadrature()[0])
        assert np.array_equal(a.series[0], g0) and np.array_equal(a.series[1], G)
    options = StabilityOptions(level="averaged")
    given = evaluate_stability([r.model for r in fused], options, [r.series for r in fused])
    fresh = evaluate_stability([r.model for r in plain], options)
    for d, e in zip(given.derivatives, fresh.derivatives):
        np.testing.assert_allclose(d.mean, e.mean, rtol=1e-12, atol=1e-12 * np.abs(e.mean).max())
    np.testing.assert_allclose(given.first_order, fresh.first_order, rtol=1e-12,
                               atol=1e-12 * np.abs(fresh.first_order).max())
