"""The fast paths of the report (issue 16) compute the same numbers as the plain ones: the
pairwise monodromy product, the dense running-integral matrix, the one-call second derivatives,
the averaging terms reused as the equilibrium's start, the shooting reused for the orbit, the
condensed cyclic Newton solve, every RK4 step as a shooting node, the closed-form averaging of a
SplitField and the load tables given with the derivatives' quadrature."""

import numpy as np
import pytest

from flapdyn.analysis import floquet
from flapdyn.analysis.averaging import (_field_derivatives, averaged_equilibrium, averaging_terms,
                                        central_differences, field_and_jacobian)
from flapdyn.analysis.fixed_step import Segments, chain_product, rk4_segments, step_jacobians
from flapdyn.numerics.complex_step import probe, split
from flapdyn.numerics.cycle_grid import CycleGrid
from flapdyn.systems.hover import hover_batch_system, hover_system


def test_chain_product_is_the_ordered_product():
    rng = np.random.default_rng(0)
    for N in (1, 2, 7, 16, 33):
        Ms = rng.normal(size=(N, 3, 4, 4)) * 0.5
        ref = np.broadcast_to(np.eye(4), (3, 4, 4))
        for M in Ms:
            ref = M @ ref
        assert np.allclose(chain_product(Ms), ref, rtol=1e-12, atol=1e-12)


def test_cumulative_matrix_integrates_polynomials_exactly():
    grid = CycleGrid.build(2.0, (0.0, 0.7), 8, 3)
    f = np.stack([grid.t ** 3, np.cos(grid.t)], axis=1)
    exact = np.stack([grid.t ** 4 / 4, np.sin(grid.t)], axis=1)
    assert np.allclose(grid.cumulative(f), exact, atol=1e-12)
    assert np.allclose(grid.mean(f), (grid.weights[:, None] * f).sum(axis=0))


def test_second_derivatives_in_one_call_equal_one_state_at_a_time(hawkmoth_trimmed):
    for system, x in ((hover_system(hawkmoth_trimmed), np.array([0.1, -0.05, 0.7, 0.2])),
                      (hover_batch_system([hawkmoth_trimmed] * 2), np.array([[0.0, 0, 0, 0], [0.1, 0.2, 0.3, 0.4]]))):
        grid = system.cycle_grid()
        F, J, H = _field_derivatives(system, x, grid)
        F0, J0 = field_and_jacobian(system, x, grid)
        assert np.array_equal(F, F0) and np.array_equal(J, J0)
        assert np.array_equal(H, central_differences(lambda p: field_and_jacobian(system, p, grid)[1], x))


def test_equilibrium_started_from_given_terms_is_the_same(hawkmoth_trimmed):
    system = hover_batch_system([hawkmoth_trimmed])
    grid = system.cycle_grid()
    terms = averaging_terms(system, np.zeros((1, 4)), grid)
    a, b = averaged_equilibrium(system, 2, grid=grid), averaged_equilibrium(system, 2, grid=grid, start=terms)
    assert a[0].iterations == b[0].iterations and a[0].note == b[0].note
    assert np.array_equal(a[0].x, b[0].x)


def test_step_jacobians_chain_to_the_segment_sensitivities(hawkmoth_trimmed):
    system = hover_system(hawkmoth_trimmed)
    seg = Segments.build(system, 40, 1)
    f = system.sampler(seg.stage_times())
    x0 = np.array([[0.01, 0.1, 0.5, -0.02]])
    end, path = rk4_segments(f, probe(x0[None]), seg, record=True)
    states = np.stack([split(p)[0][0] for p in path[:-1]])            # (N, 1, n) along the trajectory
    ends, jac = step_jacobians(f, states, seg.bounds)
    assert np.allclose(chain_product(jac), split(end)[1][0], rtol=1e-12, atol=1e-13)


def test_reusing_the_last_shooting_gives_the_reshot_orbit(hawkmoth_trimmed, monkeypatch):
    system = hover_system(hawkmoth_trimmed)
    fast = floquet.periodic_orbit(system)
    monkeypatch.setattr(floquet, "REUSE_TOL", -1.0)                    # always shoot once more
    slow = floquet.periodic_orbit(system)
    assert fast.newton_iterations == slow.newton_iterations
    assert np.allclose(fast.monodromy, slow.monodromy, rtol=1e-10, atol=1e-12)
    assert np.allclose(fast.mean, slow.mean, rtol=1e-10, atol=1e-13)
    assert np.allclose(fast.peak_to_peak, slow.peak_to_peak, rtol=1e-10)
    assert fast.state0 == pytest.approx(slow.state0, rel=1e-12, abs=1e-14)


def _forward_flight_model():
    from flapdyn.models.species import load_flyer
    from flapdyn.studies.trim import trim

    return trim(load_flyer("hawkmoth", {"flight.speed": 1.0, "flight.body_angle_deg": 5.0}), "aftc").model


@pytest.mark.parametrize("where", ["hover", "forward"])
def test_variational_sampler_is_the_complex_step_of_the_sampler(hawkmoth_trimmed, where):
    """The hover system's real variational sampler (F and J v in the tangent layout) against the
    complex step of its sampler, at random states, for one flyer in physical time, a batch of one
    and a batch of two in phase time, at hover and in forward flight (u0, w0, theta0 != 0)."""
    from flapdyn.analysis.fixed_step import tangent_probe, tangent_split

    from flapdyn.aero.registry import as_load_model

    model = as_load_model(hawkmoth_trimmed) if where == "hover" else _forward_flight_model()
    heavier = model.for_flyer(model.flyer.replace(body=__import__("dataclasses").replace(
        model.flyer.body, mass=1.2 * model.flyer.body.mass)))
    rng = np.random.default_rng(3)
    for system in (hover_system(model), hover_batch_system([model]), hover_batch_system([model, heavier])):
        B = system.batch or 1
        times = np.sort(rng.uniform(0.0, system.period, 31))
        f, g = system.sampler(times), system.variational(times)
        x = rng.normal(size=(31, B, 4)) * [0.3, 0.3, 5.0, 0.6]
        k = np.arange(31)
        F, J = split(f(probe(x), k))
        X = tangent_probe(x)
        V = rng.normal(size=(31, B, 4, 4))
        X[..., 1:, :4] = V
        out = g(X, k)
        Fv, JV = tangent_split(out)
        assert np.allclose(Fv, F, rtol=1e-13, atol=1e-13 * np.abs(F).max())
        assert np.allclose(np.swapaxes(JV, -1, -2), np.einsum("sbij,sbkj->sbki", J, V), rtol=1e-12,
                           atol=1e-13 * np.abs(J).max())
        assert np.all(out[..., 4] == 0.0)
    assert hover_system(model, "full").variational(times) is None


def test_orbit_and_linear_floquet_by_the_variational_sampler_equal_the_complex_step(hawkmoth_trimmed):
    """Periodic orbit (plain and damped Newton) and linear Floquet with the real variational
    sampler against the same analyses by complex step (the system without it)."""
    from dataclasses import replace

    for system in (hover_batch_system([hawkmoth_trimmed]), hover_system(hawkmoth_trimmed)):
        plain = replace(system, sampler_factory=system.sampler_factory.sampler)      # no variational sampler
        assert plain.variational(np.array([0.0])) is None
        for damped in (False, True):
            fast, ref = floquet.periodic_orbit(system, damped=damped), floquet.periodic_orbit(plain, damped=damped)
            assert fast.newton_iterations == ref.newton_iterations
            assert np.allclose(fast.state0, ref.state0, rtol=1e-12, atol=1e-13)
            assert np.allclose(fast.monodromy, ref.monodromy, rtol=1e-11, atol=1e-13)
            assert np.allclose(fast.mean, ref.mean, rtol=1e-11, atol=1e-13)
        a, b = floquet.linear_floquet(system), floquet.linear_floquet(plain)
        assert np.allclose(a.monodromy, b.monodromy, rtol=1e-12, atol=1e-14)


def test_trim_reuses_its_trial_loads_and_the_density_hint(hawkmoth):
    """The symmetric trim keeps each trial's loads and the density sensitivity starts its
    closed form from 1.01 times the lift at 45 deg: the same trim as evaluating afresh."""
    from flapdyn.studies import trim as trim_module

    calls = []
    original = trim_module.mean_loads

    def counting(model, *args, **kwargs):
        calls.append(model)
        return original(model, *args, **kwargs)

    result = trim_module.trim(hawkmoth)
    fresh = trim_module.mean_loads(result.model)
    assert result.mean_loads == fresh
    bumped = result.model.for_flyer(result.flyer.replace(environment=__import__("dataclasses").replace(
        result.flyer.environment, air_density=1.01 * result.flyer.environment.air_density)))
    plain = trim_module._trim_sftc(bumped, result.solved_for)
    hinted = trim_module._trim_sftc(bumped, result.solved_for, 1.01 * trim_module._sftc_and_top45(
        result.model.for_flyer(hawkmoth), result.solved_for)[1])
    assert abs(hinted.values["alpha"] - plain.values["alpha"]) < 1e-14
    trim_module.mean_loads = counting
    try:
        trim_module.trim(hawkmoth)
    finally:
        trim_module.mean_loads = original
    assert len(calls) == 3        # 45 deg, the closed form's check (kept as the trim's loads), the bumped check


@pytest.mark.parametrize("S", [1, 2, 7, 10, 64])
def test_condensed_cyclic_solve_equals_the_dense_block_system(S):
    """Newton's multiple-shooting step by the prefix scan of the affine maps against a dense solve
    of the block-cyclic system sens_s dX_s - dX_{s+1} = -r_s written out in full. The segment maps
    are near the identity, as a period's RK4 steps are (the condensed solve loses accuracy in
    proportion to the growth of their products over the period)."""
    rng = np.random.default_rng(S)
    B, n = 3, 4
    sens = np.eye(n) + 0.3 / np.sqrt(S) * rng.normal(size=(S, B, n, n))
    r = rng.normal(size=(S, B, n))
    dX, ok = floquet._solve_cyclic(sens, r)
    assert ok.all()
    for b in range(B):
        J = np.zeros((S * n, S * n))
        for s in range(S):
            J[s * n:(s + 1) * n, s * n:(s + 1) * n] += sens[s, b]
            t = (s + 1) % S
            J[s * n:(s + 1) * n, t * n:(t + 1) * n] -= np.eye(n)
        ref = np.linalg.solve(J, -r[:, b].ravel()).reshape(S, n)
        assert np.allclose(dX[:, b], ref, rtol=1e-10, atol=1e-12)


def test_condensed_cyclic_solve_flags_a_singular_member():
    sens = np.broadcast_to(np.eye(2), (5, 2, 2, 2)).copy()      # member 0: M = I, I - M singular
    sens[:, 1] *= 0.5
    dX, ok = floquet._solve_cyclic(sens, np.ones((5, 2, 2)))
    assert not ok[0] and ok[1] and np.all(np.isnan(dX[:, 0])) and np.all(np.isfinite(dX[:, 1]))


def test_every_step_shooting_finds_the_orbit_of_ten_segments(hawkmoth_trimmed):
    """Every RK4 step a shooting node (the linearized hover system's default) against 10 segments:
    the same discrete RK4 orbit, so the same monodromy, cycle mean and start state."""
    for system in (hover_system(hawkmoth_trimmed), hover_batch_system([hawkmoth_trimmed] * 2)):
        every, ten = floquet.periodic_orbit(system), floquet.periodic_orbit(system, segments=floquet.SEGMENTS)
        assert np.all(every.converged) and np.all(ten.converged)
        assert np.allclose(every.monodromy, ten.monodromy, rtol=1e-10, atol=1e-12)
        assert np.allclose(every.state0, ten.state0, rtol=1e-10, atol=1e-13)
        assert np.allclose(every.mean, ten.mean, rtol=1e-10, atol=1e-13)
        assert np.allclose(every.peak_to_peak, ten.peak_to_peak, rtol=1e-10)


@pytest.mark.parametrize("where", ["hover", "forward"])
def test_split_field_averaging_equals_the_general_path(hawkmoth_trimmed, where):
    """Lambda_1, Lambda_2 and their Jacobians in closed form (SplitField) against the general
    path (the same system with the plain rhs) at random states, one flyer and batches: equal to
    round-off, d Lambda_2 / dx to the general path's central-difference error."""
    from dataclasses import replace

    from flapdyn.aero.registry import as_load_model

    model = as_load_model(hawkmoth_trimmed) if where == "hover" else _forward_flight_model()
    rng = np.random.default_rng(5)
    for system in (hover_system(model), hover_batch_system([model]), hover_batch_system([model, model])):
        plain = replace(system, rhs=system.rhs.rhs)
        assert system.split is not None and plain.split is None
        grid = system.cycle_grid()
        x = rng.normal(size=(system.batch or 1, 4)) * [0.3, 0.3, 3.0, 0.5]
        x = x if system.batch else x[0]
        a, b = averaging_terms(system, x, grid), averaging_terms(plain, x, grid)
        for name, tol in (("lambda1", 1e-13), ("lambda2", 1e-12), ("jacobian1", 1e-13), ("jacobian2", 1e-9)):
            got, ref = getattr(a, name), getattr(b, name)
            assert np.allclose(got, ref, rtol=tol, atol=tol * np.abs(ref).max()), name
    assert hover_system(model, "full").split is None


def test_load_tables_given_by_the_report_equal_the_systems_own(hawkmoth_trimmed):
    """The integrators' load tables computed with the derivatives' quadrature (one load-model call)
    give the linear Floquet analysis of the tables the system computes itself."""
    from flapdyn.aero.linearization import batch_derivative_series
    from flapdyn.systems.hover import load_table_grid, shared_breakpoint_phases

    table = load_table_grid(1.0, shared_breakpoint_phases([hawkmoth_trimmed])).t
    given = hover_batch_system([hawkmoth_trimmed], table_series=batch_derivative_series([hawkmoth_trimmed], table))
    own = hover_batch_system([hawkmoth_trimmed])
    assert np.array_equal(floquet.linear_floquet(given).monodromy, floquet.linear_floquet(own).monodromy)


def test_condensed_cyclic_solve_falls_back_to_dense_for_a_strongly_unstable_member():
    """Condensing loses accuracy as eps |M|: for a member with a multiplier of e^60 over the period
    the condensed step is solved densely instead, so both members' steps satisfy the cyclic system
    (checked against the dense block solve)."""
    rng = np.random.default_rng(7)
    S, n = 200, 4
    growth = np.diag([np.exp(60.0 / S), 1.0, np.exp(-1.0 / S), 1.0])
    sens = np.stack([np.broadcast_to(np.eye(n), (S, n, n)) + 0.01 * rng.normal(size=(S, n, n)),
                     np.broadcast_to(growth, (S, n, n)) + 0.01 * rng.normal(size=(S, n, n))], axis=1)
    r = rng.normal(size=(S, 2, n))
    dX, ok = floquet._solve_cyclic(sens, r)
    ref, ok_ref = floquet._dense_cyclic(sens, r)
    assert ok.all() and ok_ref.all()
    np.testing.assert_allclose(dX, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


def test_interpolation_matrices_follow_the_shape_of_the_times():
    grid = CycleGrid.build(1.0, (0.0, 0.5), 8, 2)
    times = np.array([[0.1, 0.6], [0.3, 0.9]])
    L, idx = grid.interpolation(times)
    assert L.shape == (2, 2, 8) and idx.shape == (2, 2) and not L.flags.writeable
    f = np.cos(2 * np.pi * grid.t)
    got = np.einsum("...j,...j->...", L, f.reshape(2, 8)[idx])
    assert np.allclose(got, np.cos(2 * np.pi * times), atol=1e-6)
