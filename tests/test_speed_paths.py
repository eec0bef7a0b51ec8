"""The fast paths of the report (issue 16) compute the same numbers as the plain ones: the
pairwise monodromy product, the dense running-integral matrix, the one-call second derivatives,
the averaging terms reused as the equilibrium's start, and the shooting reused for the orbit."""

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
