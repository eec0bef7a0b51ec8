"""The seed-004 pendulum rig model (systems/rig.py, models/rig.py): the Lagrange equations against an
independent Newton-Euler solution, energy conservation without drive and friction, the static
balances, the propeller's quasi-steady terms, and the cited rig file."""

import math
from dataclasses import replace

import numpy as np
import pytest

from flapdyn.analysis.simulation import simulate
from flapdyn.errors import InputError
from flapdyn.models.rig import RigGeometry, load_rig
from flapdyn.studies.rig import balance_equilibrium
from flapdyn.systems.rig import Drive, propeller_drive, propeller_slope, rig_energy, rig_rates, rig_system

GEO = RigGeometry(body_mass=0.013, rod_mass=0.0018, rod_length=0.25, cg_offset=0.02, thrust_offset=0.009,
                  thrust_inclination=math.radians(-5.0), body_inertia=3e-5, pivot_friction=1e-4, pin_friction=2e-5)


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def newton_euler(x, loads, geo):
    """gamma'', theta'' from free-body diagrams of the rod (about its pivot) and the body (CG motion
    and spin), with the pin force R on the body as two more unknowns: an independent derivation."""
    gam, th, gd, td = x
    L, m, mr, eg, g = geo.rod_length, geo.body_mass, geo.rod_mass, geo.cg_offset, geo.gravity
    F_T, F_N, M_P = loads
    e_r, e_t = np.array([math.sin(gam), -math.cos(gam)]), np.array([math.cos(gam), math.sin(gam)])
    b, n = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
    ax_ = th + geo.thrust_inclination
    force = F_T * np.array([math.cos(ax_), math.sin(ax_)]) + F_N * np.array([-math.sin(ax_), math.cos(ax_)])
    slip = geo.pin_friction * (td - gd)
    # unknowns z = (gamma'', theta'', Rx, Ry); a_P = L gamma'' e_t - L gamma'^2 e_r, a_cg = a_P - e_g (theta'' n - theta'^2 b)
    A, rhs = np.zeros((4, 4)), np.zeros(4)
    # rod about the pivot: (m_r L^2 / 3) gamma'' = -m_r g L/2 sin(gamma) + r_P x (-R) - c_gamma gamma' + slip
    A[0, 0] = mr * L * L / 3.0
    A[0, 2], A[0, 3] = -L * e_r[1], L * e_r[0]      # r_P x R = L (e_r0 Ry - e_r1 Rx), moved left
    rhs[0] = -mr * g * L / 2 * math.sin(gam) - geo.pivot_friction * gd + slip
    # body translation: m a_cg = R + force + m g
    for i in range(2):
        A[1 + i, 0] = m * L * e_t[i]
        A[1 + i, 1] = -m * eg * n[i]
        A[1 + i, 2 + i] = -1.0
        rhs[1 + i] = m * L * gd * gd * e_r[i] - m * eg * td * td * b[i] + force[i] - (m * g if i == 1 else 0.0)
    # body spin about its CG: I_b theta'' = (r_P - r_cg) x (R + force) + M_P - slip, r_P - r_cg = e_g b
    A[3, 1] = geo.body_inertia
    A[3, 2], A[3, 3] = eg * b[1], -eg * b[0]
    rhs[3] = _cross(eg * b, force) + M_P - slip
    return np.linalg.solve(A, rhs)[:2]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_lagrange_equations_equal_newton_euler(seed):
    rng = np.random.default_rng(seed)
    x = np.array([rng.uniform(0, 1.6), rng.uniform(0.2, 1.5), rng.normal(0, 2), rng.normal(0, 3)])
    loads = np.array([rng.uniform(0.02, 0.2), rng.normal(0, 0.05), rng.normal(0, 2e-3)])
    rates = rig_rates(x, loads, np.zeros((3, 3)), GEO)
    assert rates[:2] == pytest.approx(x[2:], rel=1e-15)
    assert rates[2:] == pytest.approx(newton_euler(x, loads, GEO), rel=1e-10)


def test_energy_is_conserved_without_thrust_and_friction():
    geo = replace(GEO, pivot_friction=0.0, pin_friction=0.0)
    zero = Drive(lambda t: (np.zeros((np.size(t), 3)), np.zeros((np.size(t), 3, 3))), 0.05, (), "none")
    x0 = np.array([1.2, 0.3, 0.0, 4.0])                 # a large swing, body spinning
    run = simulate(rig_system(geo, zero), x0, cycles=40, steps_per_period=40)   # 2 s, h = 1.25 ms
    energy = rig_energy(run.x[0], geo)
    swing = np.ptp(geo.pendulum_weight * geo.rod_length * np.cos(run.x[0, :, 0]))   # potential energy exchanged
    assert swing > 0.01 and np.ptp(energy) < 1e-7 * swing
    lossy = simulate(rig_system(GEO, zero), x0, cycles=40, steps_per_period=40).x[0]
    power = GEO.pivot_friction * lossy[:, 2] ** 2 + GEO.pin_friction * (lossy[:, 3] - lossy[:, 2]) ** 2
    dissipated = np.sum(0.5 * (power[1:] + power[:-1]) * 0.05 / 40)     # trapezoid of the friction power [J]
    assert rig_energy(lossy[0], GEO) - rig_energy(lossy[-1], GEO) == pytest.approx(dissipated, rel=1e-4)


def test_the_balances_zero_the_rates_and_reduce_to_the_thesis_where_the_thrust_is_perpendicular_to_the_rod():
    thrust = 0.1
    gam, th = balance_equilibrium(GEO, thrust)
    drive = propeller_drive(thrust, GEO, disk_radius=0.03, station=0.05)
    f0, G = drive.table(np.zeros(1))
    assert np.abs(rig_rates(np.array([gam, th, 0, 0]), f0[0], G[0], GEO)).max() < 1e-13
    # thesis: F_T = (m + m_rod/2) g sin(gamma_e), F_T e_T = m g e_g cos(theta_e), when gamma_e = theta_e + delta
    theta_e = math.radians(70.0)
    F = GEO.body_mass * GEO.gravity * GEO.cg_offset * math.cos(theta_e) / GEO.thrust_offset
    gamma_e = math.asin(F / GEO.pendulum_weight)
    perpendicular = replace(GEO, thrust_inclination=gamma_e - theta_e)
    assert balance_equilibrium(perpendicular, F) == pytest.approx((gamma_e, theta_e), abs=1e-10)
    f0, G = propeller_drive(F, perpendicular, 0.03, 0.05).table(np.zeros(1))
    assert np.abs(rig_rates(np.array([gamma_e, theta_e, 0, 0]), f0[0], G[0], perpendicular)).max() < 1e-13


def test_the_propeller_loads_follow_momentum_theory_and_its_geometry():
    T, R = 0.1, 0.03
    v_i = math.sqrt(T / (2 * 1.225 * math.pi * R * R))                 # hover induced velocity
    assert propeller_slope(T, R) == pytest.approx(T / (2 * v_i), rel=1e-12)
    f0, G = propeller_drive(T, GEO, R, station=0.05).table(np.zeros(1))
    k, e, xp = propeller_slope(T, R), GEO.thrust_offset, 0.05
    v = np.array([0.3, -0.2, 1.5])                                     # v_T, v_N [m/s], theta' [rad/s]
    F_T = T - k * (v[0] - e * v[2])                                    # inflow at the disk, e_T above the pin
    F_N = -k * (v[1] + xp * v[2])
    assert f0[0] + G[0] @ v == pytest.approx([F_T, F_N, -e * F_T + xp * F_N], rel=1e-12)


def test_the_rig_file_is_cited_and_its_estimates_reproduce_the_observed_equilibria():
    rig = load_rig()
    assert rig.geometry.body_mass == 0.013 and rig.geometry.rod_mass == 0.0018          # thesis Sec. 4.4
    for key, (source, note) in rig.citations.items():
        assert source in rig.sources and (source != "estimate" or note.startswith("estimate:")), key
    from flapdyn.studies.rig import mean_thrust, mechanism_drive
    for obs in [o for o in rig.observations if o.frequency is not None]:
        gam, th = balance_equilibrium(rig.geometry, mean_thrust(mechanism_drive(rig, obs.frequency)))
        # the least-squares fit's residuals (regression of the estimates): gamma 0.0, theta 2.3 / 0.8 deg
        assert abs(math.degrees(gam - obs.gamma)) < 0.1 and abs(math.degrees(th - obs.theta)) < 2.5


def test_bad_rig_files_give_one_line_naming_the_field(tmp_path):
    text = open(load_rig().origin).read()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('rod_length = { value = 0.25, source = "estimate", note = "estimate:',
                                'rod_length = { value = -0.25, source = "estimate", note = "estimate:'))
    (tmp_path / "kiani_mechanism.toml").write_text("")
    with pytest.raises(InputError, match=r"^rig.rod_length = -0.25: allowed > 0 m$"):
        load_rig(bad)
    bad.write_text(text.replace('note = "estimate: L = 25 cm', 'note = "L = 25 cm'))
    with pytest.raises(InputError, match=r"^rig.rod_length.note = .*must start with 'estimate:'$"):
        load_rig(bad)


def test_the_propeller_replica_takes_its_own_mounting_from_the_propeller_table(tmp_path):
    """Seed 004 mounts the propeller body in another orientation (Figs 4.19-4.20): [propeller] may
    give its own thrust inclination, offsets and inertia; the flapping rig keeps [rig]'s."""
    from flapdyn.studies.rig import flapping_rig, propeller_rig

    text = open(load_rig().origin).read()
    (tmp_path / "kiani_mechanism.toml").write_text(open(load_rig().mechanism_flyer).read())
    own = tmp_path / "own.toml"
    own.write_text(text.replace("[propeller]\n", '[propeller]\nthrust_inclination_deg = { value = 10.0, source = '
                                '"estimate", note = "estimate: a test mounting" }\n'))
    rig, plain = load_rig(own), load_rig()
    assert plain.propeller_rig_geometry == plain.geometry                 # no override: the same geometry
    assert rig.geometry == plain.geometry
    assert rig.propeller_rig_geometry.thrust_inclination == pytest.approx(math.radians(10.0), rel=1e-15)
    assert rig.citations["propeller.thrust_inclination_deg"][0] == "estimate"
    x = np.array([1.0, 0.8, 0.3, -0.2])
    # the propeller system turns its thrust by delta = 10 deg; the flapping system is unchanged
    f_own, f_plain = propeller_rig(rig, 0.05).rhs(x, np.zeros(1)), propeller_rig(plain, 0.05).rhs(x, np.zeros(1))
    assert not np.allclose(f_own, f_plain)
    assert np.array_equal(flapping_rig(rig, 15.0).rhs(x, np.zeros(1)), flapping_rig(plain, 15.0).rhs(x, np.zeros(1)))
    # its balance follows the replica's geometry: F_T cos(gamma - theta - delta) = W sin(gamma)
    gam, th = balance_equilibrium(rig.propeller_rig_geometry, 0.05)
    assert 0.05 * math.cos(gam - th - math.radians(10.0)) == pytest.approx(
        rig.geometry.pendulum_weight * math.sin(gam), rel=1e-9)
    own.write_text(text.replace("[propeller]\n", '[propeller]\nrod_length = { value = 0.3, source = "kiani" }\n'))
    with pytest.raises(InputError, match=r"^propeller.rod_length = .*allowed keys: disk_radius, station, cg_offset"):
        load_rig(own)


def test_the_mechanism_loads_are_the_flyer_model_turned_onto_the_thrust_axis_about_the_pin():
    from flapdyn.models.species import load_flyer
    from flapdyn.numerics.cycle_grid import CycleGrid
    from flapdyn.systems.rig import flapping_drive, mechanism_model

    rig = load_rig()
    model = mechanism_model(load_flyer(str(rig.mechanism_flyer)), 15.0, rig.geometry.thrust_offset)
    drive = flapping_drive(model)
    grid = CycleGrid.build(drive.period, drive.breakpoints, 24, 2)
    f0, G = drive.table(grid.t)
    X, Z, M = model.loads(np.zeros(4), grid.t)
    thrust = grid.mean(-Z)
    assert grid.mean(f0[:, 0]) == pytest.approx(thrust, rel=1e-12) and thrust > 0
    assert np.abs(grid.mean(f0[:, 1])) < 1e-12 * thrust                    # symmetric stroke: no mean normal force
    # the wing root e_T above the pin: the mean moment about the pin is -e_T F_T
    assert grid.mean(f0[:, 2]) == pytest.approx(-rig.geometry.thrust_offset * thrust, rel=1e-9)
    # axial inflow lowers the thrust, a normal speed meets the flapping counter-force (seed 000 X_u < 0)
    assert grid.mean(G[:, 0, 0]) < 0 and grid.mean(G[:, 1, 1]) < 0


def test_the_wings_inertial_reaction_is_the_second_derivative_of_their_centres():
    """F_N of two wings of mass m_w with centres at r_w: 2 m_w r_w d^2/dt^2 sin(phi) (against an
    independent central difference of sin(phi(t))), zero over the cycle, and no change of the
    direct-averaged verdict (it has no mean)."""
    from flapdyn.models.species import load_flyer
    from flapdyn.systems.rig import flapping_drive, mechanism_model
    from flapdyn.models.rig import load_rig
    from flapdyn.studies.rig import flapping_rig, rig_point

    rig = load_rig("kiani_rig")
    model = mechanism_model(load_flyer(str(rig.mechanism_flyer)), 18.0, rig.geometry.thrust_offset)
    mw, rw = 1.5e-3, 0.048
    T = model.flyer.kinematics.period
    t = np.linspace(0.0, T, 401)[:-1]
    bare, _ = flapping_drive(model).table(t)
    heavy, _ = flapping_drive(model, mw, rw).table(t)
    h = 1e-4 * T
    s = lambda x: np.sin(model.flyer.kinematics.evaluate(x).phi)          # noqa: E731
    expected = 2 * mw * rw * (s(t + h) - 2 * s(t) + s(t - h)) / h ** 2
    assert np.allclose(heavy[:, 1] - bare[:, 1], expected, rtol=1e-4, atol=1e-6 * np.ptp(expected))
    assert np.array_equal(heavy[:, [0, 2]], bare[:, [0, 2]])
    assert abs(np.mean(heavy[:, 1] - bare[:, 1])) < 1e-9 * np.ptp(expected)
    base = rig_point(flapping_rig(rig, 18.0)).growth_rate["direct"]
    from dataclasses import replace

    shaken = rig_point(flapping_rig(replace(rig, wing_inertia=(mw, rw)), 18.0)).growth_rate["direct"]
    assert shaken == pytest.approx(base, abs=1e-9)
